"""Built-in initial conditions. Each setup module has a ``Params`` dataclass (its config keys
under ``[initial_conditions]``), ``build(params, hydro) -> (Particles, Box)`` and optionally
``analyse(sim, outdir) -> dict`` run after ``lucy run`` (plots against the exact solution)."""

from __future__ import annotations

from types import ModuleType

from . import gresho, kh, noh, sedov, sod, soundwave, uniform

SETUPS: dict[str, ModuleType] = {
    "sod": sod,
    "sedov": sedov,
    "uniform": uniform,
    "gresho": gresho,
    "kh": kh,
    "noh": noh,
    "soundwave": soundwave,
}
