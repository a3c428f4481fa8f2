"""The communicator: every global reduction of a run goes through ``sim.comm``."""

from __future__ import annotations

import numpy as np
import pytest

from lucy.domain.comm import SerialComm
from lucy.run.simulation import Simulation


def test_serial_reductions_are_the_local_values():
    c = SerialComm()
    assert (c.rank, c.size) == (0, 1)
    assert c.min(2.5) == 2.5 and c.max(-1.0) == -1.0
    x = np.array([1.0, 2.0, 3.0])
    assert c.sum(x) is x
    assert c.stats(1.0, -2.0, 3.0) == (1.0, -2.0, 3.0)
    assert c.any(True) and not c.any(False)
    assert c.halo_rows(np.zeros((4, 3)), np.ones(4)) == 0


class TwoRanks(SerialComm):
    """A stand-in for two ranks holding identical copies: sums double, min/max unchanged,
    and every call is counted."""

    size = 2

    def __init__(self):
        self.calls = {"min": 0, "max": 0, "sum": 0, "stats": 0, "any": 0, "halo_rows": 0}

    def min(self, x):
        self.calls["min"] += 1
        return 0.5 * x  # (another rank with half the step)

    def max(self, x):
        self.calls["max"] += 1
        return x

    def sum(self, x):
        self.calls["sum"] += 1
        return 2.0 * x

    def stats(self, s, lo, hi):
        self.calls["stats"] += 1
        return 2.0 * s, lo, hi

    def any(self, flag):
        self.calls["any"] += 1
        return bool(flag)

    def halo_rows(self, x, radius):
        self.calls["halo_rows"] += 1
        return 0


@pytest.mark.parametrize("stepping", ["global", "individual"])
def test_the_run_reduces_through_the_communicator(tmp_path, stepping):
    over = ["initial_conditions.n=8", f"time.stepping={stepping}", f"output.dir={tmp_path}"]
    sim = Simulation.from_config("sedov", overrides=["time.t_end=0.01", "output.dt=0.01", *over])
    ref = Simulation.from_config("sedov", overrides=["time.t_end=0.01", "output.dt=0.01", *over])
    sim.comm = TwoRanks()
    ref.initialise()
    sim.initialise()
    # the timestep is the minimum over the ranks: half the local one here
    assert sim.timestep() == pytest.approx(0.5 * ref.timestep(), rel=1e-14)
    # the energies and momenta are sums over the ranks: twice the local ones
    e, e_ref = sim.energies(), ref.energies()
    for k in ("e_kin", "e_therm", "e_total"):
        assert e[k] == pytest.approx(2.0 * e_ref[k], rel=1e-14)
    sim.check_health()
    sim.rebuild_neighbours()
    sim.step(sim.timestep())
    calls = sim.comm.calls
    assert calls["min"] >= 1 and calls["sum"] >= 1 and calls["stats"] >= 3
    assert calls["halo_rows"] >= 1 and calls["max"] >= 1
