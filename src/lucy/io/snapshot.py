"""GADGET-style HDF5 snapshots and initial-condition files.

Layout (a user-facing contract; the names follow GADGET/SWIFT so that yt and pynbody read the
files as GADGET-HDF5 snapshots):

``/Header`` (attributes)
    ``Time``, ``Dimension``, ``BoxSize`` (a scalar for a cubic box, else 3 edge lengths),
    ``Periodic`` (3 ints), ``NumPart_ThisFile``, ``NumPart_Total``, ``NumPart_Total_HighWord``
    (6 counts each, one per type: gas 0, boundary 2, sink 3),
    ``MassTable`` (zeros: masses are per particle), ``NumFilesPerSnapshot``, ``Redshift``,
    ``Omega0``, ``OmegaLambda``, ``HubbleParam`` and the ``Flag_*`` attributes.
``/PartType0`` (gas; datasets, one row per particle, sorted by ``ParticleIDs``; always written)
    ``Coordinates`` (N, 3) [L], ``Velocities`` (N, 3) [L/T], ``Masses`` [M],
    ``InternalEnergy`` [L^2/T^2] (specific), ``Density`` [M/L^d], ``SmoothingLength`` [L],
    ``Pressure`` [M L^(2-d)/T^2], ``ParticleIDs`` (uint64), ``Alpha`` [1],
    ``Acceleration`` (N, 3) [L/T^2] and any ``extra`` arrays.
``/PartType2`` (boundary particles; only when there are any; sorted by ``ParticleIDs``)
    ``Coordinates``, ``Velocities``, ``Masses``, ``Density``, ``SmoothingLength``, ``Pressure``,
    ``ParticleIDs`` and any ``extra`` arrays (their boundary rows).
``/PartType3`` (sinks; only when there are any; sorted by ``ParticleIDs``; SWIFT's names)
    ``Coordinates`` (N, 3) [L], ``Velocities`` (N, 3) [L/T], ``Masses`` [M], ``ParticleIDs``,
    ``Spin`` (N, 3) [M L^2/T] (accreted angular momentum), ``FormationTime`` [T],
    ``AccretionRadius`` [L], ``Softening`` [L].
``/HydroScheme`` (attributes, as SWIFT writes them)
    ``Kernel function`` (SWIFT's kernel name), ``Kernel gamma`` (SWIFT's H/h: support radius over
    SWIFT's smoothing length), ``Kernel support ratio`` (lucy's R = H/h: lucy's h is Phantom's,
    R = 2 for the cubic spline) and ``Dimension``. One SWIFT h = R / gamma lucy h.
``/Parameters`` (attributes)
    the resolved config, one attribute ``section.key`` per entry, plus ``lucy_config``: the
    whole config as a JSON string (exact round trips).
``/Units`` (attributes; only when units are given)
    SWIFT's ``Unit length in cgs (U_L)`` ... and GADGET's ``UnitLength_in_cm`` ... (pynbody reads
    the latter). The datasets then also carry EAGLE-style ``VarDescription`` /
    ``CGSConversionFactor`` / ``aexp-scale-exponent`` / ``h-scale-exponent`` attributes, from
    which pynbody assigns physical units.

Positions live in [0, BoxSize) on periodic axes (the GADGET convention); unused axes of 1D/2D
runs are zero. All floating-point data are float64.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.physics.kernels import KERNELS, SUPPORT, canonical_name
from lucy.state import sinks as sinkmod
from lucy.state import types
from lucy.state.particles import Particles
from lucy.state.sinks import Sinks

GAS = types.group(types.GAS)
CONFIG_ATTR = "lucy_config"
DEFAULT_KERNEL = "cubic"  # lucy's default [hydro] kernel
_GROUP_RE = re.compile(r"PartType(\d+)")

# dataset name -> Particles attribute, in the order they are written
_DATASETS = {
    "Coordinates": "x",
    "Velocities": "v",
    "Masses": "m",
    "InternalEnergy": "u",
    "Density": "rho",
    "SmoothingLength": "h",
    "Pressure": "P",
    "ParticleIDs": "ids",
    "Alpha": "alpha",
    "Acceleration": "a",
}
# /PartType2 (boundary rows): the hydro state their gas neighbours see
_BOUNDARY_DATASETS = {
    k: _DATASETS[k]
    for k in (
        "Coordinates",
        "Velocities",
        "Masses",
        "InternalEnergy",
        "Density",
        "SmoothingLength",
        "Pressure",
        "ParticleIDs",
    )
}
_ROW_DATASETS = {types.GAS: _DATASETS, types.BOUNDARY: _BOUNDARY_DATASETS}

# SWIFT's kernel_name and kernel_gamma = H/h in 1D, 2D, 3D (SWIFT src/kernel_hydro.h; h = 2 sigma,
# sigma^2 = <r^2>/d: Dehnen & Aly 2012, Table 1). SWIFT has no 1D Wendland kernels: lucy's
# (Wendland psi_{3,k}) get the same definition, integrated numerically.
_SWIFT_KERNELS = {
    "cubic": ("Cubic spline (M4)", (1.732051, 1.778002, 1.825742)),
    "quartic": ("Quartic spline (M5)", (1.936492, 1.977173, 2.018932)),
    "quintic": ("Quintic spline (M6)", (2.121321, 2.158131, 2.195775)),
    "wendland-c2": ("Wendland C2", (1.620185, 1.897367, 1.936492)),
    "wendland-c4": ("Wendland C4", (1.936492, 2.171239, 2.207940)),
    "wendland-c6": ("Wendland C6", (2.207940, 2.415230, 2.449490)),
}

# SWIFT's names in /Units, and GADGET's (read by pynbody's GADGET-HDF5 loader)
_SWIFT_UNITS = {
    "length": "Unit length in cgs (U_L)",
    "mass": "Unit mass in cgs (U_M)",
    "time": "Unit time in cgs (U_t)",
}
_GADGET_UNITS = {"length": "UnitLength_in_cm", "mass": "UnitMass_in_g", "time": "UnitTime_in_s"}
_GADGET_PARAMETERS = ("BoxSize", "Omega0", "OmegaLambda", "HubbleParam", "Time_GYR")
_GYR_IN_S = 3.15576e16  # Julian gigayear [s]


def _dimensions(name: str, dim: int) -> tuple[int, int, int] | None:
    """Exponents (length, mass, time) of a standard dataset in ``dim`` dimensions."""
    table = {
        "Coordinates": (1, 0, 0),
        "SmoothingLength": (1, 0, 0),
        "Velocities": (1, 0, -1),
        "Acceleration": (1, 0, -2),
        "Masses": (0, 1, 0),
        "InternalEnergy": (2, 0, -2),
        "Density": (-dim, 1, 0),
        "Pressure": (2 - dim, 1, -2),
        "Alpha": (0, 0, 0),
        "ParticleIDs": (0, 0, 0),
        "Spin": (2, 1, -1),
        "FormationTime": (0, 0, 1),
        "AccretionRadius": (1, 0, 0),
        "Softening": (1, 0, 0),
    }
    return table.get(name)


# ------------------------------------------------------------------------------------------
# writing
# ------------------------------------------------------------------------------------------
def write_snapshot(
    path: str | os.PathLike,
    particles: Particles,
    box: Box,
    time: float,
    parameters: dict | None = None,
    units: dict | None = None,
    extra: dict[str, np.ndarray] | None = None,
    *,
    sinks: Sinks | None = None,
    kernel: str | None = None,
) -> None:
    """Write a GADGET-style HDF5 snapshot atomically.

    Args:
      path: the snapshot file; it appears (or is replaced) only once it is complete.
      particles: the SPH rows; gas rows go to ``/PartType0``, boundary rows to ``/PartType2``,
        each sorted by ``ids``; ``particles`` is not modified.
      box: the simulation box (``BoxSize``, ``Periodic``, ``Dimension``).
      time: simulation time [T] (code units).
      parameters: the resolved config, a nested dict of sections (``/Parameters``).
      units: cgs values of the code units, keys ``length`` [cm], ``mass`` [g], ``time`` [s]
        (``/Units``); None writes no ``/Units`` group.
      extra: more per-particle arrays (name -> length-N array in the in-memory order of
        ``particles``), written to the group of each row's type.
      sinks: sink particles, written to ``/PartType3`` when there is at least one.
      kernel: the kernel name for ``/HydroScheme``; None takes ``parameters["hydro"]["kernel"]``,
        else lucy's default (cubic).
    """
    path = Path(path)
    groups = _row_datasets(particles, extra)
    if sinks is not None and sinks.n > 0:
        groups[types.SINK] = _sink_datasets(sinks)
    hydro = _hydro_scheme(_kernel_name(kernel, parameters), box.dim)
    units = _check_units(units)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            counts = {t: len(data["ParticleIDs"]) for t, data in groups.items()}
            _write_header(f, counts, box, time)
            for t, data in groups.items():
                _write_particles(f, types.group(t), data, particles.dim, units)
            _write_parameters(f, parameters or {}, _gadget_parameters(box, time, units))
            _write_attrs(f, "HydroScheme", hydro)
            if units is not None:
                _write_units(f, units)
            f.flush()
        _fsync_path(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def _row_datasets(particles: Particles, extra: Mapping | None) -> dict[int, dict[str, np.ndarray]]:
    """The arrays of each row type present, rows sorted by ParticleIDs (copies; ``particles``
    untouched). Gas (/PartType0) is always there, even without rows."""
    n = particles.n
    extra = {name: np.asarray(arr) for name, arr in (extra or {}).items()}
    for name, arr in extra.items():
        if name in _DATASETS or "/" in name:
            raise ValueError(f"extra dataset name {name!r} clashes with a standard one")
        if arr.shape[:1] != (n,):
            raise ValueError(f"extra dataset {name!r} has shape {arr.shape}, need ({n}, ...)")
    if particles.all_gas:
        rows_of = {types.GAS: None}  # every row: no gather
    else:
        unknown = sorted(set(np.unique(particles.ptype).tolist()) - set(_ROW_DATASETS))
        if unknown:
            raise ValueError(f"rows of particle type {unknown} cannot be written")
        rows_of = {t: np.flatnonzero(particles.ptype == t) for t in _ROW_DATASETS}
        rows_of = {t: r for t, r in rows_of.items() if t == types.GAS or len(r)}
    out = {}
    for t, rows in rows_of.items():
        ids = particles.ids if rows is None else particles.ids[rows]
        order = np.argsort(ids, kind="stable")
        if rows is not None:
            order = rows[order]
        data = {}
        for name, attr in _ROW_DATASETS[t].items():
            arr = getattr(particles, attr)[order]
            data[name] = arr.astype(np.uint64 if name == "ParticleIDs" else np.float64)
        for name, arr in extra.items():
            data[name] = arr[order].astype(np.float64) if arr.dtype.kind == "f" else arr[order]
        out[t] = data
    return out


def _sink_datasets(sinks: Sinks) -> dict[str, np.ndarray]:
    """/PartType3 (SWIFT's names, ``lucy.state.sinks.DATASETS``), sorted by ParticleIDs."""
    order = np.argsort(sinks.ids, kind="stable")
    return {
        name: getattr(sinks, attr)[order].astype(np.uint64 if attr == "ids" else np.float64)
        for attr, name in sinkmod.DATASETS.items()
    }


def _kernel_name(kernel: str | None, parameters: Mapping | None) -> str:
    """The canonical kernel name: ``kernel``, else [hydro] kernel of the config, else cubic."""
    if kernel is None:
        hydro = (parameters or {}).get("hydro")
        kernel = hydro.get("kernel") if isinstance(hydro, Mapping) else None
    if kernel is None:
        return DEFAULT_KERNEL
    try:
        return canonical_name(str(kernel))
    except KeyError:
        raise ValueError(f"unknown kernel {kernel!r} (choose from {', '.join(KERNELS)})") from None


def kernel_gamma(kernel: str, dim: int) -> float:
    """SWIFT's ``Kernel gamma`` = H/h (support radius over SWIFT's smoothing length)."""
    return _SWIFT_KERNELS[canonical_name(kernel)][1][int(dim) - 1]


def _hydro_scheme(kernel: str, dim: int) -> dict[str, object]:
    """/HydroScheme attributes: SWIFT's kernel description plus lucy's support ratio."""
    return {
        "Kernel function": _SWIFT_KERNELS[kernel][0],
        "Kernel gamma": np.float64(kernel_gamma(kernel, dim)),
        "Kernel support ratio": np.float64(SUPPORT[KERNELS[kernel]]),
        "Dimension": np.int32(dim),
    }


def _write_attrs(f: h5py.File, name: str, attrs: Mapping) -> None:
    g = f.create_group(name)
    for key, value in attrs.items():
        g.attrs[key] = value


def _box_size_attr(box: Box) -> float | np.ndarray:
    """BoxSize: a scalar when the used edges are equal (as GADGET writes it), else 3 edges."""
    used = box.size[: box.dim]
    if np.all(used == used[0]):
        return np.float64(used[0])
    size = np.full(3, used.max())
    size[: box.dim] = used
    return size


def _write_header(f: h5py.File, numpart: Mapping[int, int], box: Box, time: float) -> None:
    counts = np.zeros(types.NTYPES, dtype=np.uint64)
    for t, n in numpart.items():
        counts[t] = n
    h = f.create_group("Header")
    h.attrs["Time"] = np.float64(time)
    h.attrs["Dimension"] = np.int32(box.dim)
    h.attrs["BoxSize"] = _box_size_attr(box)
    if np.any(box.lo != 0.0):
        h.attrs["BoxLo"] = box.lo.astype(np.float64)
    h.attrs["Periodic"] = box.periodic.astype(np.int32)
    h.attrs["NumPart_ThisFile"] = counts.astype(np.uint32)
    h.attrs["NumPart_Total"] = (counts & 0xFFFFFFFF).astype(np.uint32)
    h.attrs["NumPart_Total_HighWord"] = (counts >> np.uint64(32)).astype(np.uint32)
    h.attrs["MassTable"] = np.zeros(types.NTYPES, dtype=np.float64)
    h.attrs["NumFilesPerSnapshot"] = np.int32(1)
    h.attrs["Redshift"] = np.float64(0.0)
    h.attrs["Omega0"] = np.float64(0.0)
    h.attrs["OmegaLambda"] = np.float64(0.0)
    h.attrs["HubbleParam"] = np.float64(1.0)
    for flag in ("Sfr", "Cooling", "Feedback", "StellarAge", "Metals"):
        h.attrs[f"Flag_{flag}"] = np.int32(0)
    h.attrs["Flag_DoublePrecision"] = np.int32(1)


def _write_particles(f: h5py.File, name: str, data: Mapping, dim: int, units: dict | None) -> None:
    g = f.create_group(name)
    for key, arr in data.items():
        ds = g.create_dataset(key, data=arr)
        dims = _dimensions(key, dim)
        if units is not None and dims is not None:
            _write_dataset_units(ds, dims, units)


def _write_dataset_units(ds: h5py.Dataset, dims: tuple[int, int, int], units: dict) -> None:
    """EAGLE-style unit attributes (pynbody derives the array's physical units from them)."""
    parts = []
    for sym, power in zip(("U_L", "U_M", "U_T"), dims, strict=True):
        if power == 1:
            parts.append(sym)
        elif power != 0:
            parts.append(f"{sym}^{power}")
    cgs = units["length"] ** dims[0] * units["mass"] ** dims[1] * units["time"] ** dims[2]
    # pynbody's parser wants text after the last exponent, hence the bracketed suffix
    ds.attrs["VarDescription"] = f"{ds.name.rsplit('/', 1)[-1]}: {' '.join(parts) or '1'} [cgs]"
    ds.attrs["CGSConversionFactor"] = np.float64(cgs)
    ds.attrs["aexp-scale-exponent"] = np.float64(0.0)
    ds.attrs["h-scale-exponent"] = np.float64(0.0)


def _gadget_parameters(box: Box, time: float, units: dict | None) -> dict[str, object]:
    """GADGET-4-style entries of /Parameters that pynbody reads from there, not the header.

    With a non-empty /Parameters group pynbody takes ``BoxSize``, the cosmology (here: none)
    and ``Time_GYR`` (the time in Gyr, only known with units) from it.
    """
    out: dict[str, object] = {
        "BoxSize": _box_size_attr(box),
        "Omega0": np.float64(0.0),
        "OmegaLambda": np.float64(0.0),
        "HubbleParam": np.float64(1.0),
    }
    if units is not None:
        out["Time_GYR"] = np.float64(time * units["time"] / _GYR_IN_S)
    return out


def _write_parameters(f: h5py.File, parameters: Mapping, gadget: Mapping) -> None:
    g = f.create_group("Parameters")
    for key, value in gadget.items():
        g.attrs[key] = value
    for key, value in _flatten(parameters).items():
        attr = _attr_value(value)
        if attr is not None:
            g.attrs[key] = attr
    g.attrs[CONFIG_ATTR] = json.dumps(parameters, default=_json_default, sort_keys=True)


def _flatten(d: Mapping, prefix: str = "") -> dict[str, object]:
    """{"hydro": {"gamma": 1.4}} -> {"hydro.gamma": 1.4} (any depth)."""
    out: dict[str, object] = {}
    for key, value in d.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _attr_value(value: object):
    """An HDF5-attribute form of a config value; None to skip it; JSON text as a fallback."""
    if value is None:
        return None
    if isinstance(value, str):
        return value
    if isinstance(value, bool | int | float | np.generic):
        return np.asarray(value)[()]
    if isinstance(value, np.ndarray | Sequence) and len(value) > 0:
        items = list(value)
        if all(isinstance(v, str) for v in items):
            return np.array(items, dtype=h5py.string_dtype())
        if all(isinstance(v, bool | int | float | np.generic) for v in items):
            return np.asarray(items)
    return json.dumps(value, default=_json_default)


def _json_default(obj: object):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"cannot store {type(obj).__name__} {obj!r} in the snapshot config")


def _check_units(units: Mapping | None) -> dict | None:
    if units is None:
        return None
    out = {}
    for key in ("length", "mass", "time"):
        value = float(units[key]) if key in units else float("nan")
        if not np.isfinite(value) or value <= 0.0:
            raise ValueError(f"units[{key!r}] must be a positive cgs value, got {units.get(key)!r}")
        out[key] = value
    return out


def _write_units(f: h5py.File, units: Mapping) -> None:
    g = f.create_group("Units")
    for key in ("length", "mass", "time"):
        g.attrs[_SWIFT_UNITS[key]] = np.float64(units[key])
    g.attrs["Unit current in cgs (U_I)"] = np.float64(1.0)
    g.attrs["Unit temperature in cgs (U_T)"] = np.float64(1.0)
    for key in ("length", "mass", "time"):
        g.attrs[_GADGET_UNITS[key]] = np.float64(units[key])
    velocity = units["length"] / units["time"]
    g.attrs["UnitVelocity_in_cm_per_s"] = np.float64(velocity)
    g.attrs["UnitEnergy_in_cgs"] = np.float64(units["mass"] * velocity**2)


def _fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(directory: Path) -> None:
    """Make the rename durable (best effort: not every platform can fsync a directory)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# ------------------------------------------------------------------------------------------
# reading snapshots
# ------------------------------------------------------------------------------------------
@dataclass
class Snapshot:
    """A snapshot read back from disk.

    ``fields`` maps the /PartType0 (gas) dataset names to arrays in file order (sorted by
    ParticleIDs for files lucy wrote; empty without a gas group); ``types`` maps each particle
    type whose /PartTypeN group is present to its datasets (``types[0] is fields``); ``sinks``
    holds /PartType3 (None without that group). Units are the code units of the run.
    """

    time: float
    dim: int
    box: Box
    fields: dict[str, np.ndarray]
    parameters: dict = field(default_factory=dict)
    units: dict | None = None
    path: str = ""
    header: dict = field(default_factory=dict)
    types: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)
    sinks: Sinks | None = None

    def __post_init__(self) -> None:
        if not self.types and self.fields:
            self.types = {types.GAS: self.fields}

    @property
    def n(self) -> int:
        """The number of gas particles."""
        return self.count(types.GAS)

    def count(self, ptype: int) -> int:
        """Rows of the /PartType{ptype} group (0 when absent)."""
        data = self.fields if ptype == types.GAS else self.types.get(ptype, {})
        for name in ("Coordinates", "Masses", "ParticleIDs"):
            if name in data:
                return len(data[name])
        return 0

    @property
    def x(self) -> np.ndarray:
        return self._get("Coordinates", 3)

    @property
    def v(self) -> np.ndarray:
        return self._get("Velocities", 3)

    @property
    def m(self) -> np.ndarray:
        return self._get("Masses")

    @property
    def u(self) -> np.ndarray:
        return self._get("InternalEnergy")

    @property
    def rho(self) -> np.ndarray:
        return self._get("Density")

    @property
    def h(self) -> np.ndarray:
        return self._get("SmoothingLength")

    @property
    def P(self) -> np.ndarray:
        return self._get("Pressure")

    @property
    def alpha(self) -> np.ndarray:
        return self._get("Alpha")

    @property
    def ids(self) -> np.ndarray:
        if "ParticleIDs" in self.fields:
            return self.fields["ParticleIDs"]
        return np.arange(1, self.n + 1, dtype=np.uint64)

    def _get(self, name: str, width: int = 1) -> np.ndarray:
        if name in self.fields:
            return self.fields[name]
        return np.zeros((self.n, width) if width > 1 else self.n)

    def to_particles(self) -> Particles:
        """The gas as a Particles object in file order; fields absent from the file are zero."""
        kw = {}
        for name, attr in _DATASETS.items():
            if name in self.fields and attr not in ("x", "v", "m", "u", "h", "ids"):
                kw[attr] = np.array(self.fields[name], dtype=np.float64)
        return Particles(
            dim=self.dim, x=self.x, v=self.v, m=self.m, u=self.u, h=self.h, ids=self.ids, **kw
        )

    def unit_base(self) -> dict | None:
        """GADGET unit names (cgs) for ``yt.load(path, unit_base=...)``; None without units."""
        if self.units is None:
            return None
        return {
            "UnitLength_in_cm": self.units["length"],
            "UnitMass_in_g": self.units["mass"],
            "UnitVelocity_in_cm_per_s": self.units["length"] / self.units["time"],
        }


def read_snapshot(path: str | os.PathLike) -> Snapshot:
    """Read a snapshot written by :func:`write_snapshot` (or a compatible GADGET-HDF5 file).

    Raises the underlying OSError/KeyError for missing or malformed files; see
    :func:`load_snapshot` for the user-facing variant.
    """
    with h5py.File(path, "r") as f:
        header = {k: _py(v) for k, v in f["Header"].attrs.items()}
        groups = {}
        for name, g in f.items():
            t = _type_of(name)
            if t is not None and isinstance(g, h5py.Group):
                groups[t] = {k: ds[()] for k, ds in g.items() if isinstance(ds, h5py.Dataset)}
        parameters = _read_parameters(f["Parameters"]) if "Parameters" in f else {}
        units = _read_units(f["Units"]) if "Units" in f else None
    groups = dict(sorted(groups.items()))
    dim = int(header.get("Dimension", 3))
    box = Box(
        dim=dim,
        size=_box_size(header["BoxSize"]),
        periodic=np.asarray(header.get("Periodic", np.zeros(3)), dtype=bool),
        lo=np.asarray(header.get("BoxLo", np.zeros(3)), dtype=np.float64),
    )
    return Snapshot(
        time=float(header.get("Time", 0.0)),
        dim=dim,
        box=box,
        fields=groups.get(types.GAS, {}),
        parameters=parameters,
        units=units,
        path=os.fspath(path),
        header=header,
        types=groups,
        sinks=_sinks_from(groups[types.SINK]) if types.SINK in groups else None,
    )


def _type_of(name: str) -> int | None:
    """``PartType3`` -> 3; None for any other name."""
    match = _GROUP_RE.fullmatch(name)
    return int(match.group(1)) if match else None


def _sinks_from(data: Mapping[str, np.ndarray]) -> Sinks:
    """Sinks from the /PartType3 datasets (missing ones zero; IDs 1..N when absent)."""
    n = next((len(data[k]) for k in ("Masses", "Coordinates") if k in data), 0)
    kw = {}
    for attr, name in sinkmod.DATASETS.items():
        if name in data:
            arr = np.asarray(data[name])
            kw[attr] = _as_vec3(arr) if attr in ("x", "v", "spin") else arr
        elif attr == "ids":
            kw[attr] = np.arange(1, n + 1, dtype=np.uint64)
        else:
            kw[attr] = np.zeros((n, 3)) if attr in ("x", "v", "spin") else np.zeros(n)
    return Sinks(**kw)


def load_snapshot(path: str | os.PathLike) -> Snapshot:
    """Read a snapshot; a missing, non-HDF5 or malformed file raises :class:`InputError`."""
    file = os.fspath(path)
    _check_readable(path, "snapshot")
    try:
        with h5py.File(path, "r") as f:
            header, groups = _require_groups(f, file)
            if "BoxSize" not in header.attrs:
                raise InputError("missing attribute", file=file, key="/Header/BoxSize")
            for name, g in groups.items():
                if not isinstance(g.get("Coordinates"), h5py.Dataset):
                    raise InputError("missing dataset", file=file, key=f"/{name}/Coordinates")
        return read_snapshot(path)
    except (OSError, KeyError, ValueError) as exc:
        raise InputError(f"cannot read snapshot: {exc}", file=file) from exc


def _py(value):
    """numpy scalars -> Python scalars, 1-element arrays -> scalars, bytes -> str."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return value.item() if value.size == 1 and value.ndim > 0 else value
    if isinstance(value, np.generic):
        return value.item()
    return value


def _box_size(value) -> np.ndarray:
    size = np.asarray(value, dtype=np.float64).reshape(-1)
    return np.full(3, size[0]) if size.size == 1 else size.reshape(3)


def _read_parameters(g: h5py.Group) -> dict:
    if CONFIG_ATTR in g.attrs:
        return json.loads(_py(g.attrs[CONFIG_ATTR]))
    out: dict = {}
    for key, value in g.attrs.items():
        if key in _GADGET_PARAMETERS:
            continue
        *sections, leaf = key.split(".")
        node = out
        for s in sections:
            node = node.setdefault(s, {})
        value = _py(value)
        node[leaf] = value.tolist() if isinstance(value, np.ndarray) else value
    return out


def _read_units(g: h5py.Group) -> dict | None:
    out = {}
    for key in ("length", "mass", "time"):
        for name in (_SWIFT_UNITS[key], _GADGET_UNITS[key]):
            if name in g.attrs:
                out[key] = float(_py(g.attrs[name]))
                break
    return out if len(out) == 3 else None


# ------------------------------------------------------------------------------------------
# reading and validating initial conditions
# ------------------------------------------------------------------------------------------
_Rule = tuple[str, Callable, str]  # (dataset, op(values, 0) True where bad, what is wanted)
_MASS_RULE: _Rule = ("Masses", np.less_equal, "> 0")
_SPH_RULES = (
    _MASS_RULE,
    ("SmoothingLength", np.less, ">= 0"),
    ("InternalEnergy", np.less, ">= 0"),
)


@dataclass(frozen=True)
class _GroupSpec:
    """The IC datasets lucy reads from one /PartTypeN group (Coordinates, Masses required)."""

    ptype: int
    vectors: tuple[str, ...]  # (N, 3), or (N, dim) / (N,) in 1D, zero-padded to (N, 3)
    scalars: tuple[str, ...]  # (N,)
    rules: tuple[_Rule, ...]
    vec3_only: tuple[str, ...] = ()  # vectors that must be (N, 3) in any dimension

    @property
    def name(self) -> str:
        return types.group(self.ptype)


_SPH_VECTORS = ("Coordinates", "Velocities")
_SPH_SCALARS = ("Masses", "InternalEnergy", "SmoothingLength", "Alpha")
_IC_GROUPS = (
    _GroupSpec(types.GAS, _SPH_VECTORS, _SPH_SCALARS, _SPH_RULES),
    _GroupSpec(types.BOUNDARY, _SPH_VECTORS, _SPH_SCALARS, _SPH_RULES),
    _GroupSpec(
        types.SINK,
        ("Coordinates", "Velocities", "Spin"),
        ("Masses", "FormationTime", "AccretionRadius", "Softening"),
        (_MASS_RULE, ("AccretionRadius", np.less, ">= 0"), ("Softening", np.less, ">= 0")),
        vec3_only=("Spin",),
    ),
)


@dataclass
class _GroupData:
    spec: _GroupSpec
    n: int
    data: dict[str, np.ndarray]


def read_initial_state(
    path: str | os.PathLike,
    periodic_override: Sequence | None = None,
    *,
    needs_internal_energy: bool = False,
) -> tuple[Particles, Box, Sinks]:
    """Read and validate a GADGET-style HDF5 initial-conditions file of several types.

    Groups: ``/PartType0`` (gas) and ``/PartType2`` (boundary) become the rows of one
    Particles (``ptype`` set; gas first, then boundary, each in file order); ``/PartType3``
    becomes the Sinks (file order). At least one of them, with at least one row in all.

    Required: ``/Header`` with ``BoxSize``; ``Coordinates`` and ``Masses`` in each group.
    Optional (zero when absent): ``Velocities``, ``InternalEnergy``, ``SmoothingLength`` (0 means
    "estimate it"), ``Alpha`` (gas, boundary); ``Velocities``, ``Spin``, ``FormationTime``,
    ``AccretionRadius``, ``Softening`` (sinks); ``ParticleIDs`` (unique across all types; a
    group without them is numbered on from the largest ID in the file, gas-only: 1..N);
    ``Dimension`` (3 when absent); ``Periodic`` (all False when absent).

    Args:
      path: the IC file.
      periodic_override: per-axis periodicity from the config (length 3; an entry None keeps
        the header's value); it replaces the header's ``Periodic``.
      needs_internal_energy: refuse gas without ``InternalEnergy`` (an ideal-gas EOS) instead
        of starting it at u = 0.

    Returns:
      (particles, box, sinks).

    Raises:
      InputError: one line naming the file, the dataset (with its group) or attribute and the
        bad value.
    """
    file = os.fspath(path)
    _check_readable(path, "initial-conditions")
    try:
        with h5py.File(path, "r") as f:
            header, present = _require_ic_groups(f, file)
            dim = _read_dimension(header, file)
            rows = {t: _group_rows(g, _spec(t), file) for t, g in present.items()}
            if sum(rows.values()) == 0:
                key = f"/{types.group(next(iter(rows)))}/Coordinates"
                raise InputError("no particles", file=file, key=key, value=0)
            groups = {
                t: _read_ic_datasets(g, _spec(t), rows[t], dim, file, needs_internal_energy)
                for t, g in present.items()
            }
            size = _read_box_size(header, dim, file)
            periodic = _read_periodic(header, periodic_override, file)
    except OSError as exc:
        raise InputError(f"cannot read HDF5 file: {exc}", file=file) from exc
    box = Box(dim=dim, size=size, periodic=periodic)
    for g in groups.values():
        _check_values(g, file)
        _check_inside_box(g.data["Coordinates"], box, file, g.spec.name)
    ids = _particle_ids(groups, file)
    return _particles(groups, ids, dim), box, _sinks(groups.get(types.SINK), ids, dim)


def read_initial_conditions(
    path: str | os.PathLike, periodic_override: Sequence | None = None
) -> tuple[Particles, Box]:
    """Read and validate a GADGET-style HDF5 initial-conditions file: the (particles, box) of
    :func:`read_initial_state` (gas and boundary rows; sinks are left out)."""
    particles, box, _ = read_initial_state(path, periodic_override)
    return particles, box


def _spec(ptype: int) -> _GroupSpec:
    return next(s for s in _IC_GROUPS if s.ptype == ptype)


def _check_readable(path: str | os.PathLike, what: str) -> None:
    file = os.fspath(path)
    if not os.path.exists(file):
        raise InputError(f"{what} file not found", file=file)
    if not os.path.isfile(file):
        raise InputError(f"{what} path is not a regular file", file=file)
    try:
        ok = h5py.is_hdf5(file)
    except OSError as exc:
        raise InputError(f"cannot open {what} file: {exc}", file=file) from exc
    if not ok:
        raise InputError(f"{what} file is not an HDF5 file", file=file)


def _require_groups(f: h5py.File, file: str) -> tuple[h5py.Group, dict[str, h5py.Group]]:
    """/Header and every /PartTypeN group (at least one)."""
    if not isinstance(f.get("Header"), h5py.Group):
        raise InputError("missing group", file=file, key="/Header")
    groups = {
        name: g for name, g in f.items() if _type_of(name) is not None and isinstance(g, h5py.Group)
    }
    if not groups:
        raise InputError("missing group", file=file, key=f"/{GAS}")
    return f["Header"], groups


def _require_ic_groups(f: h5py.File, file: str) -> tuple[h5py.Group, dict[int, h5py.Group]]:
    """/Header and the groups lucy reads (PartType0, 2, 3; at least one), in type order."""
    if not isinstance(f.get("Header"), h5py.Group):
        raise InputError("missing group", file=file, key="/Header")
    present = {}
    for spec in _IC_GROUPS:
        g = f.get(spec.name)
        if g is None:
            continue
        if not isinstance(g, h5py.Group):
            raise InputError("is not a group", file=file, key=f"/{spec.name}")
        present[spec.ptype] = g
    if not present:
        names = ", ".join(f"/{s.name}" for s in _IC_GROUPS[1:])
        raise InputError(f"missing group (nor any of {names})", file=file, key=f"/{GAS}")
    return f["Header"], present


def _read_dimension(header: h5py.Group, file: str) -> int:
    if "Dimension" not in header.attrs:
        return 3
    raw = _py(header.attrs["Dimension"])
    ok = isinstance(raw, int | float) and not isinstance(raw, bool) and raw in (1, 2, 3)
    if not ok:
        raise InputError("must be 1, 2 or 3", file=file, key="/Header/Dimension", value=raw)
    return int(raw)


def _group_rows(g: h5py.Group, spec: _GroupSpec, file: str) -> int:
    """The rows of a group (of its Coordinates), once Coordinates and Masses are there."""
    for name in ("Coordinates", "Masses"):
        if not isinstance(g.get(name), h5py.Dataset):
            raise InputError("missing required dataset", file=file, key=f"/{spec.name}/{name}")
    return g["Coordinates"].shape[0] if g["Coordinates"].ndim > 0 else 0


def _read_ic_datasets(
    g: h5py.Group, spec: _GroupSpec, n: int, dim: int, file: str, needs_u: bool
) -> _GroupData:
    """The datasets of one group that are present, checked for shape and lengths."""
    if needs_u and spec.ptype == types.GAS and n > 0 and "InternalEnergy" not in g:
        msg = (
            "missing: the ideal-gas equation of state needs the specific internal energy of "
            'every gas particle (or set [hydro] eos = "isothermal")'
        )
        raise InputError(msg, file=file, key=f"/{spec.name}/InternalEnergy")
    data = {}
    for name in (*spec.vectors, *spec.scalars, "ParticleIDs"):
        ds = g.get(name)
        if ds is None:
            continue
        key = f"/{spec.name}/{name}"
        if not isinstance(ds, h5py.Dataset):
            raise InputError("is not a dataset", file=file, key=key)
        _check_shape(ds, key, n, dim, file, name in spec.vectors, name in spec.vec3_only)
        arr = _numeric(ds, key, file)
        data[name] = _as_vec3(arr) if name in spec.vectors else arr
    return _GroupData(spec, n, data)


def _as_vec3(arr: np.ndarray) -> np.ndarray:
    """(N,), (N, d) -> (N, 3), zero-padded."""
    arr = arr[:, None] if arr.ndim == 1 else arr
    out = np.zeros((len(arr), 3))
    out[:, : arr.shape[1]] = arr
    return out


def _check_shape(
    ds: h5py.Dataset, key: str, n: int, dim: int, file: str, vector: bool, vec3: bool
) -> None:
    rows = ds.shape[0] if ds.ndim > 0 else 0
    if rows != n:
        msg = f"has {rows} rows but Coordinates has {n}"
        raise InputError(msg, file=file, key=key, value=ds.shape)
    if vec3:
        ok = ds.ndim == 2 and ds.shape[1] == 3
        want = f"({n}, 3)"
    elif vector:
        ok = (ds.ndim == 2 and ds.shape[1] in (3, dim)) or (ds.ndim == 1 and dim == 1)
        want = f"({n}, 3)" if dim == 3 else f"({n}, 3) or ({n}, {dim})"
    else:
        ok = ds.ndim == 1
        want = f"({n},)"
    if not ok:
        raise InputError(f"shape must be {want}", file=file, key=key, value=ds.shape)


def _numeric(ds: h5py.Dataset, key: str, file: str) -> np.ndarray:
    if ds.dtype.kind not in "iuf":
        raise InputError("must be numeric", file=file, key=key, value=str(ds.dtype))
    arr = ds[()]
    return arr if key.endswith("/ParticleIDs") else arr.astype(np.float64)


def _first_bad(bad: np.ndarray) -> int | None:
    """First particle index (row) where ``bad`` is True, or None."""
    rows = bad.reshape(len(bad), -1).any(axis=1)
    return int(np.argmax(rows)) if rows.any() else None


def _check_values(g: _GroupData, file: str) -> None:
    for name, arr in g.data.items():
        i = _first_bad(~np.isfinite(arr)) if arr.dtype.kind == "f" else None
        if i is not None:
            msg = f"non-finite value at particle index {i}"
            raise InputError(msg, file=file, key=f"/{g.spec.name}/{name}", value=_row(arr, i))
    for name, op, want in g.spec.rules:
        if name in g.data:
            i = _first_bad(op(g.data[name], 0.0))
            if i is not None:
                msg = f"must be {want}; first bad particle index {i}"
                key = f"/{g.spec.name}/{name}"
                raise InputError(msg, file=file, key=key, value=float(g.data[name][i]))


def _row(arr: np.ndarray, i: int):
    row = arr[i]
    return row.tolist() if isinstance(row, np.ndarray) else float(row)


def _read_box_size(header: h5py.Group, dim: int, file: str) -> np.ndarray:
    key = "/Header/BoxSize"
    if "BoxSize" not in header.attrs:
        raise InputError("missing attribute", file=file, key=key)
    raw = header.attrs["BoxSize"]
    arr = np.asarray(raw)
    if arr.dtype.kind not in "iuf" or arr.size not in (1, 3):
        value = _py(raw)
        value = value.tolist() if isinstance(value, np.ndarray) else value
        raise InputError("must be a number or 3 numbers", file=file, key=key, value=value)
    size = _box_size(arr)
    used = size[:dim]
    if not np.all(np.isfinite(used) & (used > 0.0)):
        msg = f"used edge lengths (first {dim}) must be finite and > 0"
        raise InputError(msg, file=file, key=key, value=size.tolist())
    return size


def _read_periodic(header: h5py.Group, override: Sequence | None, file: str) -> np.ndarray:
    periodic = np.zeros(3, dtype=bool)
    if "Periodic" in header.attrs:
        raw = np.asarray(header.attrs["Periodic"]).reshape(-1)
        if raw.size == 1:
            raw = np.repeat(raw, 3)
        if raw.size != 3 or raw.dtype.kind not in "biu" or not np.all((raw == 0) | (raw == 1)):
            raise InputError(
                "must be 3 values 0/1", file=file, key="/Header/Periodic", value=raw.tolist()
            )
        periodic = raw.astype(bool)
    if override is not None:
        if len(override) != 3:
            raise ValueError(f"periodic_override must have 3 entries, got {override!r}")
        periodic = np.array(
            [p if o is None else bool(o) for p, o in zip(periodic, override, strict=True)]
        )
    return periodic


def _check_inside_box(x: np.ndarray, box: Box, file: str, group: str = GAS) -> None:
    """Positions on periodic axes must lie in [0, BoxSize) (the GADGET convention)."""
    for k in range(box.dim):
        if not box.periodic[k]:
            continue
        xk = x[:, k]
        i = _first_bad((xk < 0.0) | (xk >= box.size[k]))
        if i is not None:
            where = f"[0, {float(box.size[k])!r}) on periodic axis {k} ({'xyz'[k]})"
            msg = f"particle {i} lies outside {where}"
            raise InputError(msg, file=file, key=f"/{group}/Coordinates", value=float(xk[i]))


def _particle_ids(groups: Mapping[int, _GroupData], file: str) -> dict[int, np.ndarray]:
    """The uint64 IDs of each group, checked (integer, >= 0) and unique across all groups; a
    group without ParticleIDs is numbered on from the largest ID given (from 1 if none)."""
    out: dict[int, np.ndarray] = {}
    for t, g in groups.items():
        ids = g.data.get("ParticleIDs")
        if ids is None:
            continue
        key = f"/{g.spec.name}/ParticleIDs"
        if ids.dtype.kind == "f":
            i = _first_bad(ids != np.round(ids))
            if i is not None:
                msg = f"non-integer ID at particle index {i}"
                raise InputError(msg, file=file, key=key, value=float(ids[i]))
        i = _first_bad(ids < 0)
        if i is not None:
            msg = f"negative ID at particle index {i}"
            raise InputError(msg, file=file, key=key, value=ids[i].item())
        out[t] = ids.astype(np.uint64)
    start = max((int(ids.max()) for ids in out.values() if len(ids)), default=0) + 1
    for t, g in groups.items():
        if t not in out:
            out[t] = np.arange(start, start + g.n, dtype=np.uint64)
            start += g.n
    out = {t: out[t] for t in groups}
    _check_unique(groups, out, file)
    return out


def _check_unique(
    groups: Mapping[int, _GroupData], ids: Mapping[int, np.ndarray], file: str
) -> None:
    """The first duplicate (smallest ID) names both places; the later one is the key."""
    every = np.concatenate(list(ids.values()))
    owner = np.concatenate([np.full(len(v), t) for t, v in ids.items()])
    index = np.concatenate([np.arange(len(v)) for v in ids.values()])
    order = np.argsort(every, kind="stable")
    dup = np.flatnonzero(every[order][1:] == every[order][:-1])
    if not dup.size:
        return
    a, b = order[dup[0]], order[dup[0] + 1]  # a before b in type, then file order
    (ta, i), (tb, j) = (int(owner[a]), int(index[a])), (int(owner[b]), int(index[b]))
    value = int(every[a])
    if ta == tb:
        msg = f"duplicate ID at particle indices {i} and {j}"
    else:
        msg = (
            f"duplicate ID at particle index {j}, also at /{types.group(ta)}/ParticleIDs index {i}"
        )
    raise InputError(msg, file=file, key=f"/{groups[tb].spec.name}/ParticleIDs", value=value)


def _particles(
    groups: Mapping[int, _GroupData], ids: Mapping[int, np.ndarray], dim: int
) -> Particles:
    """Gas then boundary rows (file order each) as one Particles; absent datasets zero."""
    rows = [groups[t] for t in types.ROW_TYPES if t in groups]

    def cat(name: str, width: int = 0) -> np.ndarray:
        parts = [g.data.get(name, np.zeros((g.n, width) if width else g.n)) for g in rows]
        parts.append(np.zeros((0, width) if width else 0))  # no rows at all: an empty array
        return np.concatenate(parts)

    has_alpha = any("Alpha" in g.data for g in rows)
    return Particles(
        dim=dim,
        x=cat("Coordinates", 3),
        v=cat("Velocities", 3),
        m=cat("Masses"),
        u=cat("InternalEnergy"),
        h=cat("SmoothingLength"),
        ids=np.concatenate([ids[g.spec.ptype] for g in rows] + [np.zeros(0, np.uint64)]),
        alpha=cat("Alpha") if has_alpha else None,
        ptype=np.concatenate(
            [np.full(g.n, g.spec.ptype, np.int8) for g in rows] + [np.zeros(0, np.int8)]
        ),
    )


def _sinks(g: _GroupData | None, ids: Mapping[int, np.ndarray], dim: int) -> Sinks:
    """The /PartType3 group as Sinks, file order (unused axes of x and v zero, as Particles)."""
    if g is None:
        return Sinks()
    kw = {}
    for attr, name in sinkmod.DATASETS.items():
        if attr == "ids":
            kw[attr] = ids[types.SINK]
        elif attr in ("x", "v", "spin"):
            kw[attr] = g.data.get(name, np.zeros((g.n, 3)))
        else:
            kw[attr] = g.data.get(name, np.zeros(g.n))
    sinks = Sinks(**kw)
    sinks.x[:, dim:] = 0.0
    sinks.v[:, dim:] = 0.0
    return sinks
