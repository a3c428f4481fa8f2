"""Run configuration: TOML -> validated, frozen dataclasses.

Every error raises :class:`lucy.errors.InputError` with one line naming the file, the key and the
value. Unknown sections and keys, wrong types and out-of-range values are errors. Parameter names
follow Phantom/SWIFT where one exists (hfact, alpha, beta, alpha_u, courant = C_cour, ...).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lucy.errors import InputError
from lucy.geometry import GeometryConfig, parse_gauges, parse_geometry
from lucy.physics.kernels import KERNELS, canonical_name
from lucy.physics.moorings.spec import MooringsConfig, parse_moorings
from lucy.physics.water.spec import (
    DampingConfig,
    WavemakerConfig,
    parse_damping,
    parse_wavemaker,
)

EXAMPLES_DIR = Path(__file__).parent / "examples"


# -- sections ------------------------------------------------------------------------------
@dataclass(frozen=True)
class BoxConfig:
    """``[box]``: ``periodic`` is a bool (all used axes) or a per-axis list; unset: the setup's or
    the IC file header's choice."""

    periodic: bool | list[bool] | None = None
    # health check of open (non-periodic) axes: particles must stay within open_extent box
    # lengths about the box centre (1 = the box itself); 0: no bound
    open_extent: float = 0.0


@dataclass(frozen=True)
class HydroConfig:
    """``[hydro]``: equation of state, kernel and SPH formulation."""

    gamma: float = 5.0 / 3.0  # adiabatic index (ideal gas)
    eos: str = "ideal"  # "ideal" | "isothermal" | "barotropic"
    cs: float = 1.0  # isothermal sound speed [L/T]
    # barotropic: P = cs^2 rho below the first threshold, P ~ rho^gamma_k above rho_k (g/cm^3,
    # through [units]); "bbb03": Bate, Bonnell & Bromm 2003 (7/5 from 1e-13); "phantom":
    # Phantom's eos_barotropic (1.4 from 1e-14, 1.1 from 1e-10, 5/3 from 1e-3, 1.1 from 1e-1);
    # barotropic_rho / barotropic_gamma (same length) replace the form's segments
    barotropic: str = "bbb03"
    barotropic_rho: list[float] = field(default_factory=list)
    barotropic_gamma: list[float] = field(default_factory=list)
    kernel: str = "cubic"  # see lucy.physics.kernels.KERNELS (aliases M4, M5, M6, C2, C4, C6)
    hfact: float = 1.2  # h = hfact (m/rho)^(1/d)
    h_mode: str = "grad-h"  # "grad-h" | "evolve" | "fixed"
    density: str = "summation"  # "summation" | "continuity"
    energy: str = "benz"  # "benz" | "symmetric"
    h_tolerance: float = 1e-4  # relative tolerance of h in the h-rho iteration (tolh)
    h_max_iterations: int = 50
    h_min: float = 0.0  # health check: stop when some h < h_min [L] (0: off)
    h_max: float = math.inf  # health check: stop when some h > h_max [L] (inf: off)


@dataclass(frozen=True)
class ViscosityConfig:
    """``[viscosity]``: artificial viscosity (Monaghan & Gingold 1983 by default)."""

    alpha: float = 1.0  # constant value, or the initial value with a time-dependent switch
    beta: float = 2.0
    switch: str = "none"  # none | balsara | morris-monaghan | cullen-dehnen (+balsara)
    form: str = "monaghan-gingold"  # "monaghan-gingold" | "monaghan97" | "gadget2"
    indicator: str = "ddivv"  # cullen-dehnen's shock indicator: ddivv | div-a-hydro
    alpha_min: float = 0.0  # bounds of the time-dependent alpha
    alpha_max: float = 1.0
    decay: float = 0.1  # sigma: decay time tau = h / (sigma c)


@dataclass(frozen=True)
class ConductivityConfig:
    """``[conductivity]``: artificial conductivity (Price 2008); 0 switches it off."""

    alpha_u: float = 0.0


@dataclass(frozen=True)
class TimeConfig:
    """``[time]``: end time, timestep criteria and the integrator."""

    t_end: float = 0.0  # required, > 0
    courant: float = 0.3  # C_cour
    force: float = 0.25  # C_force
    integrator: str = "leapfrog"  # "leapfrog" (kick-drift-kick) | "rk2"
    stepping: str = "global"  # "global" | "individual" (block timesteps)
    limiter_bins: int = 2  # individual: neighbours' steps differ by at most 2^limiter_bins
    dt_max: float = math.inf
    dt_min: float = 0.0  # 0: 1e-12 t_end
    max_steps: int = 0  # 0: unlimited


@dataclass(frozen=True)
class OutputConfig:
    """``[output]``: where and how often to write snapshots."""

    dir: str = "output"
    dt: float = 0.0  # snapshot interval; 0: t_end / 10
    energy_every: int = 1  # write a row of energy.csv every this many steps
    checkpoint_every: float = 30.0  # wall-clock minutes between checkpoints (0: snapshots only)
    checkpoint_every_steps: int = 0  # also every this many steps (0: off; for tests)
    bodies_every: int = 10  # floating bodies: a row of bodies.csv every this many steps
    # [[output.gauge]]: water's pressure probes and height gauges (``lucy.geometry.parse_gauges``)
    gauge: list[dict[str, Any]] = field(default_factory=list)


@dataclass(frozen=True)
class NeighbourConfig:
    """``[neighbours]``: Verlet skin of the reused neighbour lists (fraction of the support)."""

    # default: 0.15 with global timesteps (fastest per step), 0.3 with individual ones, where
    # a rebuild of every list, forced by the few fastest particles, outweighs longer lists
    skin: float | None = None


@dataclass(frozen=True)
class UnitsConfig:
    """``[units]``: the code units in cgs (labels of snapshots and renders; lucy is unit-free).

    Give ``length`` [cm], ``mass`` [g] and ``time`` [s]; or ``G = 1`` (code units in which
    Newton's G is that number) and two of the three, the third following from
    G = 6.674e-8 cm^3 g^-1 s^-2. Nothing given: no units (no ``/Units`` in snapshots)."""

    length: float | None = None
    mass: float | None = None
    time: float | None = None
    G: float | None = None


@dataclass(frozen=True)
class ExternalConfig:
    """``[external]``: external forces (``lucy.physics.external``): a constant body force
    ``gravity`` [L/T^2] (three components) and a softened point mass ``point_mass`` [M] at
    ``point_position`` [L] with Plummer softening ``point_softening`` [L]; ``G`` in code units."""

    gravity: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    point_mass: float = 0.0
    point_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    point_softening: float = 0.0
    G: float = 1.0


@dataclass(frozen=True)
class GravityConfig:
    """``[gravity]``: self-gravity of the gas (``lucy.physics.gravity``): an octree with
    Barnes-Hut opening angle ``theta`` (0 < theta < 1), Newton's ``G`` in code units, and
    ``softening = "kernel"`` (each particle softened by its own smoothing length with the SPH
    kernel, Price & Monaghan 2007; the only choice for now), with its grad-h term (``gradh``,
    PM07 eq. 27, when h comes from the grad-h density; off only to measure what it does). Open
    boxes, or boxes periodic on all three axes (Barnes-Hut + Ewald correction). ``method``:
    "fmm" (the tree; the default), or "direct" (the O(N^2) sum, open boxes: every pair force
    central, so that angular momentum is conserved to round-off too; for N up to ~2e4)."""

    enabled: bool = False
    G: float = 1.0
    theta: float = 0.5
    softening: str = "kernel"
    gradh: bool = True
    method: str = "fmm"


@dataclass(frozen=True)
class SinksConfig:
    """``[sinks]``: sink particles (``lucy.physics.sinks``; Phantom's names): created from gas
    denser than ``rho_crit`` (g/cm^3 through ``[units]``; code units without) farther than
    ``r_crit`` [L] (0: 2 h_acc) from every sink when ``icreate_sinks``; accretion radius
    ``h_acc`` [L] (required), gas inside ``f_acc`` h_acc accreted at once; kernel softening of
    the sink-gas (``h_soft_sinkgas``) and sink-sink (``h_soft_sinksink``) gravity [L], 0:
    Newton. Needs ``[gravity]`` and the leapfrog (global or block steps)."""

    enabled: bool = False
    icreate_sinks: bool = True
    rho_crit: float = 1e-10
    r_crit: float = 0.0
    h_acc: float = 0.0
    f_acc: float = 0.8
    h_soft_sinkgas: float = 0.0
    h_soft_sinksink: float = 0.0


@dataclass(frozen=True)
class WaterConfig:
    """``[water]``: free-surface water, weakly compressible SPH (``lucy.physics.water``;
    DualSPHysics' names): the Tait EOS (rho0, gamma, c0 = ``coefsound`` sqrt(g ``hswl``) or
    ``cs0``), h = ``coefh`` sqrt(d) dp, artificial viscosity ``visco`` (Monaghan 1992), density
    diffusion ``density_dt`` (none | molteni | fourtakas) of coefficient ``density_dt_value``,
    the walls ``boundary`` (dbc | adami) with ``slip`` (no-slip | free-slip: with DBC, no
    viscosity between fluid and wall rows, DualSPHysics' ViscoBoundFactor = 0),
    the timestep's ``cfl``. Gravity: ``[external] gravity``."""

    enabled: bool = False
    rho0: float = 1000.0
    gamma: float = 7.0
    coefsound: float = 20.0
    cs0: float = 0.0  # 0: coefsound sqrt(g hswl)
    hswl: float = 0.0  # 0: the depth of the fluid
    coefh: float = 1.2
    visco: float = 0.1  # (DualSPHysics CaseDambreak: a still tank settles, 0.01 does not)
    density_dt: str = "fourtakas"
    density_dt_value: float = 0.1
    boundary: str = "dbc"
    slip: str = "no-slip"
    cfl: float = 0.2


@dataclass(frozen=True)
class ICConfig:
    """``[initial_conditions]``: ``file`` (HDF5) or ``setup`` plus the setup's own keys."""

    file: str | None = None
    setup: str | None = None
    params: dict[str, Any] = field(default_factory=dict)  # resolved setup keys


@dataclass(frozen=True)
class Config:
    """The whole, validated run configuration."""

    initial_conditions: ICConfig
    box: BoxConfig = BoxConfig()
    hydro: HydroConfig = HydroConfig()
    viscosity: ViscosityConfig = ViscosityConfig()
    conductivity: ConductivityConfig = ConductivityConfig()
    time: TimeConfig = TimeConfig()
    output: OutputConfig = OutputConfig()
    neighbours: NeighbourConfig = NeighbourConfig()
    units: UnitsConfig = UnitsConfig()
    external: ExternalConfig = ExternalConfig()
    gravity: GravityConfig = GravityConfig()
    sinks: SinksConfig = SinksConfig()
    water: WaterConfig = WaterConfig()
    geometry: GeometryConfig = GeometryConfig()
    moorings: MooringsConfig = MooringsConfig()  # (lucy.physics.moorings.spec)
    wavemaker: WavemakerConfig = WavemakerConfig()  # (lucy.physics.water.spec)
    damping: DampingConfig = DampingConfig()
    source: str = "<config>"  # file the config came from

    def density_unit(self) -> float | None:
        """The code unit of density in g/cm^3 (mass / length^3 of ``[units]``), or None."""
        u = resolve_units(self)
        return None if u is None else u["mass"] / u["length"] ** 3

    def barotropic_segments(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(thresholds in code units, adiabatic indices) of the barotropic EOS."""
        hy = self.hydro
        rho, gam = BAROTROPIC_FORMS[hy.barotropic]
        if hy.barotropic_rho:
            rho, gam = hy.barotropic_rho, hy.barotropic_gamma
        unit = self.density_unit()
        return tuple(float(r) / unit for r in rho), tuple(float(g) for g in gam)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested dict of the resolved values (for /Parameters and checkpoints)."""
        out: dict[str, dict[str, Any]] = {}
        for f in dataclasses.fields(self):
            if f.name == "source":
                continue
            sec = getattr(self, f.name)
            d = {k: v for k, v in dataclasses.asdict(sec).items() if v is not None}
            if f.name in _OPTIONAL and sec == type(sec)():
                continue  # (not used: the parameters of a gas run as before)
            if f.name == "output" and not d.get("gauge"):
                d.pop("gauge", None)
            if f.name == "initial_conditions":
                d = {k: v for k, v in d.items() if k != "params"}
                d.update(sec.params)
            out[f.name] = {
                k: (v if not isinstance(v, float) or math.isfinite(v) else str(v))
                for k, v in d.items()
            }
        return out


#: the sections left out of ``to_dict`` when not used (a gas run's parameters as before)
_OPTIONAL = ("water", "geometry", "moorings", "wavemaker", "damping")

SECTIONS: dict[str, type] = {
    "box": BoxConfig,
    "hydro": HydroConfig,
    "viscosity": ViscosityConfig,
    "conductivity": ConductivityConfig,
    "time": TimeConfig,
    "output": OutputConfig,
    "neighbours": NeighbourConfig,
    "units": UnitsConfig,
    "external": ExternalConfig,
    "gravity": GravityConfig,
    "sinks": SinksConfig,
    "water": WaterConfig,
}

CHOICES: dict[tuple[str, str], tuple[str, ...]] = {
    ("hydro", "eos"): ("ideal", "isothermal", "barotropic"),
    ("hydro", "barotropic"): ("bbb03", "phantom"),
    ("hydro", "h_mode"): ("grad-h", "evolve", "fixed"),
    ("hydro", "density"): ("summation", "continuity"),
    ("hydro", "energy"): ("benz", "symmetric"),
    ("viscosity", "switch"): (
        "none",
        "balsara",
        "morris-monaghan",
        "cullen-dehnen",
        "morris-monaghan+balsara",
        "cullen-dehnen+balsara",
    ),
    ("viscosity", "form"): ("monaghan-gingold", "monaghan97", "gadget2"),
    ("viscosity", "indicator"): ("ddivv", "div-a-hydro"),
    ("time", "integrator"): ("leapfrog", "rk2"),
    ("time", "stepping"): ("global", "individual"),
    ("gravity", "softening"): ("kernel",),
    ("gravity", "method"): ("fmm", "direct"),
    ("water", "density_dt"): ("none", "molteni", "fourtakas"),
    ("water", "boundary"): ("dbc", "adami"),
    ("water", "slip"): ("no-slip", "free-slip"),
}

# (section, key) -> (predicate, description)
RANGES: dict[tuple[str, str], tuple[typing.Callable[[Any], bool], str]] = {
    ("hydro", "gamma"): (lambda v: v > 1.0, "must be > 1"),
    ("hydro", "cs"): (lambda v: v > 0.0, "must be > 0"),
    ("hydro", "hfact"): (lambda v: 0.5 <= v <= 3.0, "must lie in [0.5, 3]"),
    ("hydro", "h_tolerance"): (lambda v: 0.0 < v < 0.1, "must lie in (0, 0.1)"),
    ("hydro", "h_max_iterations"): (lambda v: v >= 1, "must be >= 1"),
    ("viscosity", "alpha"): (lambda v: v >= 0.0, "must be >= 0"),
    ("viscosity", "beta"): (lambda v: v >= 0.0, "must be >= 0"),
    ("viscosity", "alpha_min"): (lambda v: v >= 0.0, "must be >= 0"),
    ("viscosity", "alpha_max"): (lambda v: v > 0.0, "must be > 0"),
    ("viscosity", "decay"): (lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]"),
    ("conductivity", "alpha_u"): (lambda v: v >= 0.0, "must be >= 0"),
    ("time", "t_end"): (lambda v: v > 0.0, "must be > 0"),
    ("time", "courant"): (lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]"),
    ("time", "force"): (lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]"),
    ("time", "dt_max"): (lambda v: v > 0.0, "must be > 0"),
    ("time", "dt_min"): (lambda v: v >= 0.0, "must be >= 0"),
    ("time", "max_steps"): (lambda v: v >= 0, "must be >= 0"),
    ("time", "limiter_bins"): (lambda v: 0 <= v <= 10, "must lie in [0, 10] (0: no limiter)"),
    ("output", "dt"): (lambda v: v >= 0.0, "must be >= 0"),
    ("output", "energy_every"): (lambda v: v >= 1, "must be >= 1"),
    ("output", "bodies_every"): (lambda v: v >= 1, "must be >= 1"),
    ("neighbours", "skin"): (lambda v: 0.0 <= v <= 1.0, "must lie in [0, 1]"),
    ("box", "open_extent"): (lambda v: v == 0.0 or v >= 1.0, "must be 0 (off) or >= 1"),
    ("hydro", "h_min"): (lambda v: v >= 0.0, "must be >= 0"),
    ("hydro", "h_max"): (lambda v: v > 0.0, "must be > 0"),
    ("output", "checkpoint_every"): (lambda v: v >= 0.0, "must be >= 0"),
    ("output", "checkpoint_every_steps"): (lambda v: v >= 0, "must be >= 0"),
    ("units", "length"): (lambda v: 0.0 < v < math.inf, "must be > 0 (cm)"),
    ("units", "mass"): (lambda v: 0.0 < v < math.inf, "must be > 0 (g)"),
    ("units", "time"): (lambda v: 0.0 < v < math.inf, "must be > 0 (s)"),
    ("units", "G"): (lambda v: 0.0 < v < math.inf, "must be > 0"),
    ("gravity", "G"): (lambda v: 0.0 < v < math.inf, "must be > 0"),
    ("gravity", "theta"): (lambda v: 0.0 < v < 1.0, "must lie in (0, 1)"),
    ("sinks", "rho_crit"): (lambda v: 0.0 < v < math.inf, "must be > 0"),
    ("sinks", "r_crit"): (lambda v: 0.0 <= v < math.inf, "must be >= 0 (0: 2 h_acc)"),
    # (0: unset, the default: refused when sinks are enabled, _check_sinks)
    ("sinks", "h_acc"): (lambda v: 0.0 <= v < math.inf, "must be > 0"),
    ("sinks", "f_acc"): (lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]"),
    ("sinks", "h_soft_sinkgas"): (lambda v: 0.0 <= v < math.inf, "must be >= 0"),
    ("sinks", "h_soft_sinksink"): (lambda v: 0.0 <= v < math.inf, "must be >= 0"),
    ("water", "rho0"): (lambda v: 0.0 < v < math.inf, "must be > 0"),
    ("water", "gamma"): (lambda v: 1.0 <= v <= 10.0, "must lie in [1, 10]"),
    ("water", "coefsound"): (lambda v: 0.0 < v < math.inf, "must be > 0"),
    ("water", "cs0"): (lambda v: 0.0 <= v < math.inf, "must be >= 0 (0: from coefsound)"),
    ("water", "hswl"): (lambda v: 0.0 <= v < math.inf, "must be >= 0 (0: the fluid's depth)"),
    ("water", "coefh"): (lambda v: 0.5 <= v <= 3.0, "must lie in [0.5, 3]"),
    ("water", "visco"): (lambda v: 0.0 <= v <= 1.0, "must lie in [0, 1]"),
    ("water", "density_dt_value"): (lambda v: 0.0 <= v <= 1.0, "must lie in [0, 1]"),
    ("water", "cfl"): (lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]"),
}

#: the barotropic EOS forms: (thresholds [g/cm^3], adiabatic index above each)
BAROTROPIC_FORMS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "bbb03": ((1e-13,), (1.4,)),  # Bate, Bonnell & Bromm 2003, sec. 2
    "phantom": ((1e-14, 1e-10, 1e-3, 1e-1), (1.4, 1.1, 5.0 / 3.0, 1.1)),  # eos_barotropic.f90
}

#: Newton's constant [cm^3 g^-1 s^-2] (CODATA 2018)
G_CGS = 6.67430e-8


# -- type checking ---------------------------------------------------------------------------
def _type_name(tp: Any) -> str:
    if isinstance(tp, type):
        return {
            "float": "a number",
            "int": "an integer",
            "bool": "true/false",
            "str": "a string",
        }.get(tp.__name__, tp.__name__)
    return str(tp).replace("typing.", "")


def check_value(value: Any, tp: Any) -> tuple[bool, Any]:
    """(ok, converted) for a TOML value against a field annotation (float accepts ints; bool is
    never a number)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for sub in typing.get_args(tp):
            if sub is type(None):
                continue
            ok, conv = check_value(value, sub)
            if ok:
                return True, conv
        return False, None
    if origin is list:
        (sub,) = typing.get_args(tp)
        if not isinstance(value, list):
            return False, None
        out = []
        for item in value:
            ok, conv = check_value(item, sub)
            if not ok:
                return False, None
            out.append(conv)
        return True, out
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False, None
        return True, float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            return False, None
        return True, value
    if tp is bool:
        return isinstance(value, bool), value
    if tp is str:
        return isinstance(value, str), value
    return False, None


def _describe(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(s) for s in typing.get_args(tp) if s is not type(None))
    if origin is list:
        return f"a list of {_describe(typing.get_args(tp)[0])}"
    return _type_name(tp)


def build_section(cls: type, raw: dict[str, Any], section: str, source: str) -> Any:
    """Validate ``raw`` (one TOML table) against dataclass ``cls``; return an instance."""
    if not isinstance(raw, dict):
        raise InputError("must be a table", file=source, key=f"[{section}]", value=raw)
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.init and f.name != "params"}
    kwargs: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in names:
            known = ", ".join(sorted(names))
            raise InputError(
                f"unknown key (known: {known})", file=source, key=f"[{section}] {key}", value=value
            )
        ok, conv = check_value(value, hints[key])
        if not ok:
            raise InputError(
                f"must be {_describe(hints[key])}",
                file=source,
                key=f"[{section}] {key}",
                value=value,
            )
        if (section, key) in CHOICES:
            choices = CHOICES[(section, key)]
            if conv not in choices:
                raise InputError(
                    f"must be one of {', '.join(choices)}",
                    file=source,
                    key=f"[{section}] {key}",
                    value=value,
                )
        if (section, key) in RANGES:
            pred, desc = RANGES[(section, key)]
            if not pred(conv) or (isinstance(conv, float) and math.isnan(conv)):
                raise InputError(desc, file=source, key=f"[{section}] {key}", value=value)
        kwargs[key] = conv
    return cls(**kwargs)


# -- top level -------------------------------------------------------------------------------
def example_path(name: str) -> Path | None:
    """Path of a built-in example config by name (``sod`` -> examples/sod.toml), or None."""
    p = EXAMPLES_DIR / f"{name}.toml"
    return p if p.is_file() else None


def list_examples() -> list[tuple[str, str]]:
    """(name, first comment line) of every built-in example."""
    out = []
    for p in sorted(EXAMPLES_DIR.glob("*.toml")):
        first = ""
        for line in p.read_text().splitlines():
            if line.startswith("#"):
                first = line.lstrip("# ").strip()
                break
        out.append((p.stem, first))
    return out


def parse_override(text: str) -> tuple[str, str, Any]:
    """``section.key=value`` -> (section, key, value); the value is parsed as TOML, and taken as
    a plain string if that fails (so ``hydro.kernel=quintic`` works unquoted)."""
    if "=" not in text:
        raise InputError("expected section.key=value", file="--set", value=text)
    lhs, rhs = text.split("=", 1)
    lhs = lhs.strip()
    if lhs.count(".") != 1 or not all(lhs.split(".")):
        raise InputError("expected section.key=value", file="--set", value=text)
    section, key = lhs.split(".")
    rhs = rhs.strip()
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs
    return section, key, value


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; InputError (exit 2) for a missing, unreadable or malformed file."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InputError("config file not found", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read config: {exc}", file=str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"malformed TOML: {exc}", file=str(path)) from None


def resolve_config_path(config: str | Path) -> Path:
    """A TOML path, or the name of a built-in example."""
    p = Path(config)
    if p.is_file():
        return p
    if p.suffix == "" and (ex := example_path(str(config))) is not None:
        return ex
    if p.suffix == "" and not p.exists():
        names = ", ".join(n for n, _ in list_examples())
        raise InputError(
            f"no such config file or built-in example (examples: {names})", file=str(config)
        )
    raise InputError("config file not found", file=str(config))


def load_config(
    config: str | Path | dict, overrides: list[str] | None = None, source: str | None = None
) -> Config:
    """Validated :class:`Config` from a TOML path, an example name or a nested dict, with
    ``section.key=value`` overrides applied on top."""
    if isinstance(config, dict):
        raw = {k: (dict(v) if isinstance(v, dict) else v) for k, v in config.items()}
        src = source or "<dict>"
        base_dir = Path.cwd()
    else:
        path = resolve_config_path(config)
        raw = load_toml(path)
        src = source or str(config)
        base_dir = path.parent
    over_keys: set[tuple[str, str]] = set()
    for text in overrides or []:
        section, key, value = parse_override(text)
        table = raw.setdefault(section, {})
        if not isinstance(table, dict):
            raise InputError("is not a table", file="--set", key=section, value=text)
        table[key] = value
        over_keys.add((section, key))
    return _build(raw, src, base_dir, over_keys)


#: the built-in setups' config tables: name -> the dataclass of its ``[initial_conditions]``
#: keys; each setup registers itself (``register_setup``, from ``lucy.setups``), so that this
#: module imports no setup (setups import config types: no cycle)
SETUP_PARAMS: dict[str, type] = {}


def register_setup(name: str, params: type) -> None:
    """Make ``setup = name`` a valid ``[initial_conditions]`` with the keys of ``params``."""
    SETUP_PARAMS[name] = params


def _build(raw: dict[str, Any], src: str, base_dir: Path, over: set[tuple[str, str]]) -> Config:
    SETUPS = SETUP_PARAMS  # (filled when ``lucy`` is imported: see lucy/__init__.py)

    def source_of(section: str, key: str | None = None) -> str:
        if key is not None and (section, key) in over:
            return "--set"
        return src

    known = set(SECTIONS) | {"initial_conditions", *_OPTIONAL}
    for name, table in raw.items():
        if name not in known:
            raise InputError(
                f"unknown section (known: {', '.join(sorted(known))})", file=src, key=f"[{name}]"
            )
        if not isinstance(table, dict):
            raise InputError("must be a table", file=source_of(name), key=f"[{name}]", value=table)
    sections: dict[str, Any] = {}
    gauges = raw.get("output", {}).pop("gauge", None) if "output" in raw else None
    for name, cls in SECTIONS.items():
        table = raw.get(name, {})
        # validate overridden keys with "--set" as their source
        for key in list(table):
            if (name, key) in over:
                build_section(cls, {key: table[key]}, name, "--set")
        sections[name] = build_section(cls, table, name, src)

    if gauges is not None:
        sections["output"] = dataclasses.replace(
            sections["output"], gauge=parse_gauges(gauges, src)
        )
    sections["geometry"] = parse_geometry(raw.get("geometry", {}), src)
    sections["moorings"] = parse_moorings(raw.get("moorings", {}), src)
    sections["wavemaker"] = parse_wavemaker(raw.get("wavemaker", {}), src)
    sections["damping"] = parse_damping(raw.get("damping", {}), src)
    if sections["moorings"].enabled:
        from lucy.physics.moorings.lines import require_moordyn

        require_moordyn(src)  # (exit 2 naming the extra to install)
    hydro: HydroConfig = sections["hydro"]
    if sections["water"].enabled and "kernel" not in raw.get("hydro", {}):
        # (water: Wendland C2 unless a kernel is given, DualSPHysics' default)
        hydro = dataclasses.replace(hydro, kernel="wendland-c2")
    try:
        kname = canonical_name(hydro.kernel)
    except KeyError:
        raise InputError(
            f"unknown kernel (choose from {', '.join(KERNELS)})",
            file=source_of("hydro", "kernel"),
            key="[hydro] kernel",
            value=hydro.kernel,
        ) from None
    sections["hydro"] = dataclasses.replace(hydro, kernel=kname)
    if hydro.density == "continuity" and hydro.h_mode == "grad-h":
        raise InputError(
            'density = "continuity" needs h_mode = "evolve" or "fixed"',
            file=src,
            key="[hydro] h_mode",
            value=hydro.h_mode,
        )

    visc: ViscosityConfig = sections["viscosity"]
    if visc.alpha_min > visc.alpha_max:
        raise InputError(
            "alpha_min must not exceed alpha_max",
            file=src,
            key="[viscosity] alpha_min",
            value=visc.alpha_min,
        )

    tcfg: TimeConfig = sections["time"]
    if "t_end" not in raw.get("time", {}):
        raise InputError("is required", file=src, key="[time] t_end")
    if tcfg.stepping == "individual":
        bad = [
            (k, v, want)
            for k, v, want in (
                ("[time] integrator", tcfg.integrator, "leapfrog"),
                ("[hydro] h_mode", hydro.h_mode, "grad-h"),
                ("[hydro] density", hydro.density, "summation"),
            )
            if v != want
        ]
        if bad:
            key, value, want = bad[0]
            raise InputError(
                f'individual timesteps need {want} (set [time] stepping = "global" for the others)',
                file=src,
                key=key,
                value=value,
            )
        out = sections["output"]
        dt_out = out.dt or tcfg.t_end / 10.0
        k = tcfg.t_end / dt_out
        if abs(k - round(k)) > 1e-9 * max(k, 1.0):
            raise InputError(
                "individual timesteps need t_end to be a multiple of [output] dt",
                file=src,
                key="[output] dt",
                value=out.dt,
            )

    ext: ExternalConfig = sections["external"]
    for key in ("gravity", "point_position"):
        vec = getattr(ext, key)
        if len(vec) != 3:
            raise InputError(
                "must be a list of 3 numbers",
                file=source_of("external", key),
                key=f"[external] {key}",
                value=vec,
            )
    for key in ("point_mass", "point_softening"):
        if getattr(ext, key) < 0.0:
            raise InputError(
                "must be >= 0",
                file=source_of("external", key),
                key=f"[external] {key}",
                value=getattr(ext, key),
            )
    if ext.G <= 0.0:
        raise InputError(
            "must be > 0", file=source_of("external", "G"), key="[external] G", value=ext.G
        )

    ic_raw = dict(raw.get("initial_conditions", {}))
    ic_src = src
    if "file" in ic_raw and "setup" in ic_raw:
        raise InputError(
            "give either file or setup, not both",
            file=ic_src,
            key="[initial_conditions]",
            value=sorted(ic_raw),
        )
    if "file" in ic_raw:
        f = ic_raw.pop("file")
        if not isinstance(f, str):
            raise InputError(
                "must be a string",
                file=source_of("initial_conditions", "file"),
                key="[initial_conditions] file",
                value=f,
            )
        if ic_raw:
            k = sorted(ic_raw)[0]
            raise InputError(
                "unknown key (an IC file takes no setup keys)",
                file=ic_src,
                key=f"[initial_conditions] {k}",
                value=ic_raw[k],
            )
        fpath = Path(f)
        if not fpath.is_absolute():
            fpath = base_dir / fpath
        ic = ICConfig(file=str(fpath))
    elif "setup" in ic_raw:
        name = ic_raw.pop("setup")
        if name not in SETUPS:
            raise InputError(
                f"unknown setup (choose from {', '.join(sorted(SETUPS))})",
                file=source_of("initial_conditions", "setup"),
                key="[initial_conditions] setup",
                value=name,
            )
        params = build_section(SETUPS[name], ic_raw, "initial_conditions", ic_src)
        ic = ICConfig(setup=name, params=dataclasses.asdict(params))
    else:
        raise InputError("needs either file or setup", file=src, key="[initial_conditions]")
    del tcfg
    hy = sections["hydro"]
    if hy.h_min > 0.0 and hy.h_min >= hy.h_max:
        raise InputError("h_min must be below h_max", file=src, key="[hydro] h_min", value=hy.h_min)
    cfg = Config(initial_conditions=ic, source=src, **sections)
    resolve_units(cfg)  # validates the [units] combination
    if hy.eos == "barotropic":
        _check_barotropic(cfg, source_of)
    _check_sinks(cfg, raw.get("sinks", {}), source_of)
    return cfg


def _check_sinks(cfg: Config, table: dict[str, Any], source_of) -> None:
    """InputError for sinks without self-gravity, without h_acc, or with steps they lack."""
    sk = cfg.sinks
    # the keys given other than their defaults (a checkpoint's config holds every key)
    given = sorted(k for k in table if getattr(sk, k) != getattr(SinksConfig(), k))
    if not given:
        return
    key = "enabled" if sk.enabled else given[0]
    if not cfg.gravity.enabled:
        raise InputError(
            "sinks need self-gravity ([gravity] enabled = true)",
            file=source_of("sinks", key),
            key=f"[sinks] {key}",
            value=table[key],
        )
    if not sk.enabled:
        return
    if sk.h_acc <= 0.0:
        raise InputError(
            "must be > 0 (the accretion radius is required)",
            file=source_of("sinks", "h_acc"),
            key="[sinks] h_acc",
            value=sk.h_acc,
        )
    tc = cfg.time
    if tc.integrator != "leapfrog":
        raise InputError(
            'sinks need the leapfrog (global or block steps; set [time] integrator = "leapfrog")',
            file=source_of("time", "integrator"),
            key="[time] integrator",
            value=tc.integrator,
        )


def _check_barotropic(cfg: Config, source_of) -> None:
    """InputError for a barotropic EOS without [units] or with bad segments."""
    hy = cfg.hydro
    if cfg.density_unit() is None:
        raise InputError(
            "the barotropic EOS has its thresholds in g/cm^3: set [units] (e.g. G = 1 and two "
            "of length, mass, time)",
            file=source_of("hydro", "eos"),
            key="[hydro] eos",
            value=hy.eos,
        )
    rho, gam = hy.barotropic_rho, hy.barotropic_gamma
    if len(rho) != len(gam):
        raise InputError(
            f"needs as many entries as barotropic_rho ({len(rho)})",
            file=source_of("hydro", "barotropic_gamma"),
            key="[hydro] barotropic_gamma",
            value=gam,
        )
    for k, r in enumerate(rho):
        if not (r > 0.0 and math.isfinite(r)) or (k and r <= rho[k - 1]):
            raise InputError(
                "must be positive and increasing (g/cm^3)",
                file=source_of("hydro", "barotropic_rho"),
                key="[hydro] barotropic_rho",
                value=rho,
            )
    if any(not (g >= 1.0 and math.isfinite(g)) for g in gam):
        raise InputError(
            "must be >= 1",
            file=source_of("hydro", "barotropic_gamma"),
            key="[hydro] barotropic_gamma",
            value=gam,
        )


def resolve_units(cfg: Config) -> dict[str, float] | None:
    """The code units in cgs, ``{"length": cm, "mass": g, "time": s}``, or None (no units).

    With ``G`` set, exactly two of length/mass/time are needed and the third follows from
    G_code = G_cgs M T^2 / L^3. Without ``G`` all three (or none) are needed."""
    u = cfg.units
    given = {k: getattr(u, k) for k in ("length", "mass", "time") if getattr(u, k) is not None}
    if u.G is None:
        if not given:
            return None
        if len(given) != 3:
            missing = sorted({"length", "mass", "time"} - set(given))[0]
            raise InputError(
                "give length, mass and time (cgs), or G and two of them",
                file=cfg.source,
                key=f"[units] {missing}",
            )
        return dict(given)
    if len(given) != 2:
        raise InputError(
            "with G, give exactly two of length, mass and time",
            file=cfg.source,
            key="[units] G",
            value=u.G,
        )
    G = u.G / G_CGS  # = M T^2 / L^3
    if "length" not in given:
        given["length"] = (given["mass"] * given["time"] ** 2 / G) ** (1.0 / 3.0)
    elif "mass" not in given:
        given["mass"] = G * given["length"] ** 3 / given["time"] ** 2
    else:
        given["time"] = math.sqrt(G * given["length"] ** 3 / given["mass"])
    return {k: float(given[k]) for k in ("length", "mass", "time")}


def config_from_dict(
    d: dict[str, Any], source: str = "<checkpoint>", overrides: list[str] | None = None
) -> Config:
    """Rebuild a :class:`Config` from :meth:`Config.to_dict` output (e.g. stored in a checkpoint
    or a snapshot's ``/Parameters``): the strings "inf", "-inf" and "nan" that ``to_dict`` writes
    for non-finite numbers are turned back into floats. ``overrides`` as for
    :func:`load_config`."""
    raw: dict[str, Any] = {}
    for name, table in d.items():
        if not isinstance(table, dict):
            raw[name] = table
            continue
        cls = SECTIONS.get(name)
        hints = typing.get_type_hints(cls) if cls is not None else {}
        out = {}
        for key, value in table.items():
            if isinstance(value, str) and value in ("inf", "-inf", "nan") and key in hints:
                ok, _ = check_value(1.0, hints[key])
                if ok:
                    value = float(value)
            out[key] = value
        raw[name] = out
    return load_config(raw, overrides, source=source)
