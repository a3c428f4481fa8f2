"""lucy: smoothed particle hydrodynamics in Python, compiled with numba.

Quick start::

    import lucy
    sim = lucy.Simulation.from_config("sod")   # a built-in example, or a TOML path
    sim.run()
    snap = lucy.load_snapshot("output/snapshot_0010.hdf5")
    img = lucy.render(snap, "column_density", projection="z", pixels=512)   # an array

``lucy.render`` is the function :func:`lucy.analysis.render.render_any` (a snapshot or
particle arrays to an image array); the rendering module is ``lucy.analysis.render``.
"""

from __future__ import annotations

from lucy.analysis.render import render_any as render  # binds lucy.analysis.render to the function
from lucy.analysis.render import render_snapshot
from lucy.config import Config, load_config
from lucy.domain.box import Box
from lucy.errors import HealthError, InputError, LucyError
from lucy.io import Snapshot, load_snapshot, read_initial_conditions, write_snapshot
from lucy.physics import gravity  # lucy.gravity.accelerations / direct on plain arrays
from lucy.physics.kernels import Kernel, get_kernel
from lucy.run.simulation import Simulation
from lucy.setups import SETUPS  # noqa: F401  (registers the built-in setups with the config layer)
from lucy.state.particles import Particles

__version__ = "0.1.0"

__all__ = [
    "Box",
    "Config",
    "HealthError",
    "InputError",
    "Kernel",
    "LucyError",
    "Particles",
    "Simulation",
    "Snapshot",
    "get_kernel",
    "gravity",
    "load_config",
    "load_snapshot",
    "read_initial_conditions",
    "render",
    "render_snapshot",
    "write_snapshot",
]
