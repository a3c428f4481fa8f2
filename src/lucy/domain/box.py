"""Simulation box: extent, per-axis periodicity, wrapping and the minimum image."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange


@dataclass
class Box:
    """An axis-aligned box [lo, lo + size) in ``dim`` dimensions.

    ``periodic[k]`` says whether axis k wraps; axes k >= dim are unused (size ignored).
    Units: length.
    """

    dim: int
    size: np.ndarray  # (3,) edge lengths
    periodic: np.ndarray  # (3,) bool
    lo: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        self.size = np.asarray(self.size, dtype=np.float64).reshape(3).copy()
        self.periodic = np.asarray(self.periodic, dtype=np.bool_).reshape(3).copy()
        self.lo = np.asarray(self.lo, dtype=np.float64).reshape(3).copy()
        # unused axes never wrap
        self.periodic[self.dim :] = False

    @property
    def hi(self) -> np.ndarray:
        return self.lo + self.size

    @property
    def volume(self) -> float:
        return float(np.prod(self.size[: self.dim]))

    @property
    def periodic_lengths(self) -> np.ndarray:
        """Per-axis period as used by the hot loops: L on periodic axes, 0 elsewhere."""
        return np.where(self.periodic, self.size, 0.0).astype(np.float64)

    def wrap(self, x: np.ndarray) -> None:
        """Wrap positions (N, 3) into [lo, lo + size) on periodic axes, in place."""
        if any(self.periodic[: self.dim]):
            _wrap(x, self.lo, self.periodic_lengths, self.dim)

    def drift(self, x: np.ndarray, v: np.ndarray, dt: float) -> None:
        """x += dt v, wrapped into the box on periodic axes, in place (one pass)."""
        _drift_wrap(x, v, dt, self.lo, self.periodic_lengths, self.dim)

    def minimum_image(self, dx: np.ndarray) -> np.ndarray:
        """Separation vectors (..., 3) mapped to the nearest periodic image (copy)."""
        dx = np.array(dx, dtype=np.float64)
        for k in range(self.dim):
            if self.periodic[k]:
                L = self.size[k]
                dx[..., k] -= L * np.round(dx[..., k] / L)
        return dx


@njit(cache=True, inline="always")
def _wrap_value(x, lo, size):
    # y = (x - lo) mod size, as numpy's floor-mod (fmod, then shifted to the sign of size);
    # a result of exactly size (tiny negative y) becomes 0. The common case (inside) first:
    # a plain branch, no fmod (5x faster than a select that evaluates both)
    y = x - lo
    if y >= 0.0 and y < size:
        return y + lo
    r = np.fmod(y, size)
    if r < 0.0:
        r += size
    if r >= size:
        r -= size
    return r + lo


@njit(cache=True, parallel=True)
def _wrap(x, lo, period, dim):
    # every periodic axis (period > 0) of every particle, in one pass
    for a in prange(x.shape[0]):
        for k in range(dim):
            if period[k] > 0.0:
                x[a, k] = _wrap_value(x[a, k], lo[k], period[k])


@njit(cache=True, parallel=True)
def _drift_wrap(x, v, dt, lo, period, dim):
    for a in prange(x.shape[0]):
        for k in range(3):
            y = x[a, k] + dt * v[a, k]
            if k < dim and period[k] > 0.0:
                y = _wrap_value(y, lo[k], period[k])
            x[a, k] = y
