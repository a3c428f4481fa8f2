"""Sink particles: point masses kept apart from the SPH rows (Phantom's ``xyzmh_ptmass``;
Bate, Bonnell & Price 1995). A small structure of arrays; empty unless a run makes sinks.

Fields follow SWIFT's /PartType3 names in snapshots: Coordinates (x), Velocities (v), Masses
(m), ParticleIDs (ids), Spin (spin: the angular momentum accreted about the sink), FormationTime
(t_form), AccretionRadius (h_acc); ``eps`` is the gravitational softening length.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

#: snapshot dataset name of each field (SWIFT's /PartType3 layout)
DATASETS = {
    "x": "Coordinates",
    "v": "Velocities",
    "m": "Masses",
    "ids": "ParticleIDs",
    "spin": "Spin",
    "t_form": "FormationTime",
    "h_acc": "AccretionRadius",
    "eps": "Softening",
}


def _vec(n: int) -> np.ndarray:
    return np.zeros((n, 3))


@dataclass
class Sinks:
    """``n`` sink particles (vectors (n, 3), unused axes zero in 1D/2D)."""

    x: np.ndarray = field(default_factory=lambda: _vec(0))
    v: np.ndarray = field(default_factory=lambda: _vec(0))
    m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.uint64))
    spin: np.ndarray = field(default_factory=lambda: _vec(0))
    t_form: np.ndarray = field(default_factory=lambda: np.zeros(0))
    h_acc: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eps: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        n = len(self.m)
        for f in fields(self):
            arr = np.asarray(getattr(self, f.name))
            dtype = np.uint64 if f.name == "ids" else np.float64
            arr = np.ascontiguousarray(arr, dtype=dtype)
            if f.name in ("x", "v", "spin"):
                arr = arr.reshape(n, 3)
            elif len(arr) != n:
                raise ValueError(f"sink field {f.name} has {len(arr)} rows, not {n}")
            setattr(self, f.name, arr.copy())

    @property
    def n(self) -> int:
        return len(self.m)

    def array_names(self) -> list[str]:
        return [f.name for f in fields(self)]

    def state(self) -> dict[str, np.ndarray]:
        """Every array (checkpoints)."""
        return {name: getattr(self, name) for name in self.array_names()}

    @classmethod
    def from_state(cls, d: dict[str, np.ndarray]) -> Sinks:
        return cls(**{k: np.asarray(v) for k, v in d.items()})
