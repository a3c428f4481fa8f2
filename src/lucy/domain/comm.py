"""The communicator: every global reduction of a run goes through one of these.

Serial today (one domain holds every particle): each reduction returns its argument. An MPI
communicator (mpi4py's ``allreduce`` with MIN, MAX, SUM) will have the same methods, and the
neighbour search appends the rows that other domains send (``halo_rows``) at one place,
``Simulation.rebuild_neighbours``.
"""

from __future__ import annotations

import numpy as np


class SerialComm:
    """One rank: reductions are the identity."""

    rank = 0
    size = 1

    def min(self, x: float) -> float:
        """The least of every rank's ``x``."""
        return x

    def max(self, x: float) -> float:
        """The largest of every rank's ``x``."""
        return x

    def sum(self, x: np.ndarray) -> np.ndarray:
        """Every rank's ``x`` (an array of totals) added element by element, in rank order."""
        return x

    def stats(self, s: float, lo: float, hi: float) -> tuple[float, float, float]:
        """(sum, min, max) of every rank's (sum, min, max)."""
        return s, lo, hi

    def any(self, flag: bool) -> bool:
        """Whether some rank's ``flag`` is set."""
        return bool(flag)

    def halo_rows(self, x: np.ndarray, radius: np.ndarray) -> int:
        """Rows of other domains within ``radius`` of this one's, to append to the neighbour
        search (none with one rank); returns how many were appended."""
        return 0
