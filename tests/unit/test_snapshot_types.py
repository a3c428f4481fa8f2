"""Snapshots and initial conditions with several particle types (gas 0, boundary 2, sink 3),
and the SWIFT-style /HydroScheme group (lucy.io.snapshot)."""

from __future__ import annotations

import argparse

import h5py
import numpy as np
import pytest

from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.io import (
    kernel_gamma,
    load_snapshot,
    read_initial_conditions,
    read_initial_state,
    read_snapshot,
    write_snapshot,
)
from lucy.physics.kernels import KERNELS, get_kernel
from lucy.state import sinks as sinkmod
from lucy.state import types
from lucy.state.particles import Particles
from lucy.state.sinks import Sinks

UNITS = {"length": 3.0856775814913673e21, "mass": 1.98841e43, "time": 3.0856775814913673e16}
GAS_DATASETS = {
    "Coordinates": "x", "Velocities": "v", "Masses": "m", "InternalEnergy": "u",
    "Density": "rho", "SmoothingLength": "h", "Pressure": "P", "ParticleIDs": "ids",
    "Alpha": "alpha", "Acceleration": "a",
}  # fmt: skip
BOUNDARY_DATASETS = {
    "Coordinates": "x", "Velocities": "v", "Masses": "m", "ParticleIDs": "ids", "Density": "rho",
    "Pressure": "P", "SmoothingLength": "h", "InternalEnergy": "u",
}  # fmt: skip
SINK_DATASETS = {v: k for k, v in sinkmod.DATASETS.items()}  # dataset -> Sinks attribute
N_GAS, N_BOUND, N_SINK = 20, 12, 3


def make_mixed(dim: int = 3, seed: int = 0) -> Particles:
    """Gas and boundary rows interleaved in memory, IDs in a random order across both."""
    rng = np.random.default_rng(seed)
    n = N_GAS + N_BOUND
    ptype = np.array([types.GAS] * N_GAS + [types.BOUNDARY] * N_BOUND, dtype=np.int8)
    p = Particles(
        dim=dim,
        x=rng.random((n, 3)),
        v=rng.normal(size=(n, 3)),
        m=rng.uniform(0.5, 1.5, n),
        u=rng.uniform(1.0, 2.0, n),
        h=rng.uniform(0.1, 0.2, n),
        ids=rng.permutation(n) + 1,
        rho=rng.uniform(1.0, 2.0, n),
        P=rng.uniform(1.0, 2.0, n),
        alpha=rng.uniform(0.1, 1.0, n),
        a=rng.normal(size=(n, 3)),
        ptype=rng.permutation(ptype),
    )
    p.a[:, dim:] = 0.0
    return p


def make_sinks(dim: int = 3, seed: int = 1) -> Sinks:
    rng = np.random.default_rng(seed)
    x = rng.random((N_SINK, 3))
    x[:, dim:] = 0.0
    return Sinks(
        x=x,
        v=rng.normal(size=(N_SINK, 3)) * (np.arange(3) < dim),
        m=rng.uniform(1.0, 2.0, N_SINK),
        ids=np.array([102, 100, 101], dtype=np.uint64),
        spin=rng.normal(size=(N_SINK, 3)),
        t_form=rng.uniform(0.0, 1.0, N_SINK),
        h_acc=rng.uniform(0.01, 0.02, N_SINK),
        eps=rng.uniform(0.001, 0.002, N_SINK),
    )


def make_box(dim: int = 3) -> Box:
    return Box(dim=dim, size=np.ones(3), periodic=[True, True, True])


def rows_of(p: Particles, ptype: int) -> np.ndarray:
    """The rows of a type, sorted by ID (the order of its snapshot group)."""
    rows = np.flatnonzero(p.ptype == ptype)
    return rows[np.argsort(p.ids[rows])]


def gas_only(p: Particles) -> Particles:
    rows = np.flatnonzero(p.ptype == types.GAS)
    kw = {name: getattr(p, name)[rows] for name in p.array_names()}
    return Particles(dim=p.dim, **kw)


def assert_one_line(exc: pytest.ExceptionInfo, *needles: str) -> str:
    msg = str(exc.value)
    assert "\n" not in msg, msg
    for needle in needles:
        assert needle in msg, (needle, msg)
    assert exc.value.exit_code == 2
    return msg


# ------------------------------------------------------------------------------------------
# writing and reading snapshots
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_round_trip_gas_boundary_sinks(tmp_path, dim):
    p, sinks = make_mixed(dim), make_sinks(dim)
    before, sinks_before = p.copy(), Sinks.from_state(sinks.state())
    path = tmp_path / "snapshot_0001.hdf5"
    write_snapshot(path, p, make_box(dim), time=0.5, units=UNITS, sinks=sinks)

    with h5py.File(path, "r") as f:
        assert {"PartType0", "PartType2", "PartType3", "HydroScheme"} <= set(f)
        assert set(f["PartType2"]) == set(BOUNDARY_DATASETS)
        assert set(f["PartType3"]) == set(SINK_DATASETS)
        h = f["Header"].attrs
        for name in ("NumPart_ThisFile", "NumPart_Total"):
            np.testing.assert_array_equal(h[name], [N_GAS, 0, N_BOUND, N_SINK, 0, 0])
            assert h[name].dtype == np.uint32
        np.testing.assert_array_equal(h["NumPart_Total_HighWord"], np.zeros(6))
        assert f["PartType3/Spin"].attrs["VarDescription"] == "Spin: U_L^2 U_M U_T^-1 [cgs]"

    snap = read_snapshot(path)
    assert set(snap.types) == {0, 2, 3} and snap.fields is snap.types[0]
    assert snap.n == N_GAS and snap.count(2) == N_BOUND and snap.count(3) == N_SINK
    for ptype, datasets in ((types.GAS, GAS_DATASETS), (types.BOUNDARY, BOUNDARY_DATASETS)):
        rows = rows_of(before, ptype)
        assert set(snap.types[ptype]) == set(datasets)
        for name, attr in datasets.items():
            arr = snap.types[ptype][name]
            assert arr.dtype == (np.uint64 if name == "ParticleIDs" else np.float64), name
            np.testing.assert_array_equal(arr, getattr(before, attr)[rows], err_msg=name)
    order = np.argsort(sinks_before.ids)
    for name, attr in SINK_DATASETS.items():
        want = getattr(sinks_before, attr)[order]
        np.testing.assert_array_equal(snap.types[3][name], want, err_msg=name)
        np.testing.assert_array_equal(getattr(snap.sinks, attr), want, err_msg=name)
    assert snap.sinks.ids.dtype == np.uint64
    # the inputs are untouched
    for name in before.array_names():
        np.testing.assert_array_equal(getattr(p, name), getattr(before, name), err_msg=name)
    for name, arr in sinks_before.state().items():
        np.testing.assert_array_equal(getattr(sinks, name), arr, err_msg=name)


def test_gas_group_is_the_same_with_other_types(tmp_path):
    """The gas of a mixed snapshot is written exactly as a gas-only snapshot writes it."""
    p = make_mixed(3)
    mixed, alone = tmp_path / "mixed.hdf5", tmp_path / "gas.hdf5"
    extra = {"HealthFlag": np.arange(p.n) % 3}
    write_snapshot(mixed, p, make_box(), 0.5, units=UNITS, extra=extra, sinks=make_sinks())
    gas = gas_only(p)
    extra_gas = {"HealthFlag": extra["HealthFlag"][p.ptype == types.GAS]}
    write_snapshot(alone, gas, make_box(), 0.5, units=UNITS, extra=extra_gas)
    with h5py.File(mixed, "r") as a, h5py.File(alone, "r") as b:
        assert set(b) == {"Header", "PartType0", "Parameters", "HydroScheme", "Units"}
        assert set(a["PartType0"]) == set(b["PartType0"])
        for name, ds in b["PartType0"].items():
            other = a["PartType0"][name]
            assert other.dtype == ds.dtype and other[()].tobytes() == ds[()].tobytes(), name
            assert dict(other.attrs) == dict(ds.attrs), name
        for key, value in b["Header"].attrs.items():
            if not key.startswith("NumPart"):
                np.testing.assert_array_equal(a["Header"].attrs[key], value, err_msg=key)
        np.testing.assert_array_equal(b["Header"].attrs["NumPart_Total"], [N_GAS, 0, 0, 0, 0, 0])
        # extra arrays follow the rows of each type
        rows = rows_of(p, types.BOUNDARY)
        np.testing.assert_array_equal(a["PartType2/HealthFlag"], extra["HealthFlag"][rows])


def test_no_sinks_no_sink_group(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_mixed(), make_box(), 0.0, sinks=Sinks())
    with h5py.File(path, "r") as f:
        assert "PartType3" not in f and "PartType2" in f
        np.testing.assert_array_equal(f["Header"].attrs["NumPart_Total"], [20, 0, 12, 0, 0, 0])
    snap = read_snapshot(path)
    assert snap.sinks is None and set(snap.types) == {0, 2}


def test_boundary_only_snapshot_keeps_an_empty_gas_group(tmp_path):
    p = make_mixed()
    p.ptype[:] = types.BOUNDARY
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(), 0.0)
    snap = load_snapshot(path)
    assert snap.n == 0 and snap.count(types.BOUNDARY) == p.n
    assert snap.x.shape == (0, 3) and snap.m.shape == (0,)


def test_load_snapshot_without_gas_group(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_mixed(), make_box(), 0.0, sinks=make_sinks())
    with h5py.File(path, "a") as f:
        del f["PartType0"]
    snap = load_snapshot(path)
    assert snap.n == 0 and snap.fields == {} and snap.sinks.n == N_SINK
    with h5py.File(path, "a") as f:
        del f["PartType3/Coordinates"]
    with pytest.raises(InputError) as exc:
        load_snapshot(path)
    assert_one_line(exc, "s.hdf5", "/PartType3/Coordinates", "missing")


def test_unknown_row_type_is_refused(tmp_path):
    p = make_mixed()
    p.ptype[0] = 4
    with pytest.raises(ValueError, match="type"):
        write_snapshot(tmp_path / "s.hdf5", p, make_box(), 0.0)
    assert not list(tmp_path.iterdir())


def test_snapshot_with_types_is_a_valid_ic(tmp_path):
    p, sinks = make_mixed(2), make_sinks(2)
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(2), 0.0, sinks=sinks)
    q, box, s = read_initial_state(path)
    rows = np.concatenate([rows_of(p, types.GAS), rows_of(p, types.BOUNDARY)])
    np.testing.assert_array_equal(q.ptype, p.ptype[rows])
    for attr in ("x", "v", "m", "u", "h", "ids", "alpha"):
        want = getattr(p, attr)[rows]
        if attr == "alpha":
            want = np.where(p.ptype[rows] == types.GAS, want, 0.0)  # not in /PartType2
        np.testing.assert_array_equal(getattr(q, attr), want, err_msg=attr)
    order = np.argsort(sinks.ids)
    for attr, arr in sinks.state().items():
        np.testing.assert_array_equal(getattr(s, attr), arr[order], err_msg=attr)
    assert box.dim == 2


def test_info_reports_types_and_sinks(tmp_path, capsys):
    from lucy.cli import info

    path = tmp_path / "s.hdf5"
    sinks = make_sinks()
    write_snapshot(path, make_mixed(), make_box(), 0.0, sinks=sinks)
    assert info.run(argparse.Namespace(snapshot=str(path))) == 0
    out = capsys.readouterr().out
    assert f"N = {N_GAS}" in out
    assert "particle types: gas (PartType0) 20, boundary (PartType2) 12, sink (PartType3) 3" in out
    assert f"sinks: N = 3   total mass {sinks.m.sum():.6g}" in out
    write_snapshot(path, gas_only(make_mixed()), make_box(), 0.0)
    assert info.run(argparse.Namespace(snapshot=str(path))) == 0
    out = capsys.readouterr().out
    assert "particle types" not in out and "sinks" not in out and f"N = {N_GAS}" in out


def test_yt_reads_every_type(tmp_path):
    yt = pytest.importorskip("yt", reason="yt is not installed (pip install yt)")
    yt.set_log_level(40)
    p, sinks = make_mixed(), make_sinks()
    path = tmp_path / "snapshot_0000.hdf5"
    write_snapshot(path, p, make_box(), 0.0, sinks=sinks)
    ds = yt.load(str(path))
    assert type(ds).__name__ == "GadgetHDF5Dataset"
    ad = ds.all_data()
    assert len(ad["PartType0", "Masses"]) == N_GAS
    np.testing.assert_allclose(np.sort(ad["PartType2", "Masses"].d), np.sort(p.m[p.ptype == 2]))
    np.testing.assert_allclose(np.sort(ad["PartType3", "Masses"].d), np.sort(sinks.m))


# ------------------------------------------------------------------------------------------
# /HydroScheme
# ------------------------------------------------------------------------------------------
# SWIFT src/kernel_hydro.h (kernel_name, kernel_gamma); 1D Wendland: not in SWIFT
SWIFT = {
    ("cubic", 3): ("Cubic spline (M4)", 1.825742),
    ("cubic", 2): ("Cubic spline (M4)", 1.778002),
    ("cubic", 1): ("Cubic spline (M4)", 1.732051),
    ("quartic", 3): ("Quartic spline (M5)", 2.018932),
    ("quartic", 1): ("Quartic spline (M5)", 1.936492),
    ("quintic", 3): ("Quintic spline (M6)", 2.195775),
    ("quintic", 2): ("Quintic spline (M6)", 2.158131),
    ("wendland-c2", 3): ("Wendland C2", 1.936492),
    ("wendland-c4", 2): ("Wendland C4", 2.171239),
    ("wendland-c6", 3): ("Wendland C6", 2.449490),
}


@pytest.mark.parametrize(("kernel", "dim"), list(SWIFT), ids=[f"{k}-{d}d" for k, d in SWIFT])
def test_hydro_scheme_attributes(tmp_path, kernel, dim):
    path = tmp_path / "s.hdf5"
    params = {"hydro": {"kernel": kernel}}
    write_snapshot(path, gas_only(make_mixed(dim)), make_box(dim), 0.0, parameters=params)
    with h5py.File(path, "r") as f:
        a = f["HydroScheme"].attrs
        name, gamma = SWIFT[kernel, dim]
        assert a["Kernel function"] == name
        assert a["Kernel gamma"] == gamma and np.shape(a["Kernel gamma"]) == ()
        assert a["Kernel support ratio"] == get_kernel(kernel, dim).support
        assert a["Dimension"] == dim


@pytest.mark.parametrize("kernel", list(KERNELS))
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_gamma_is_support_over_twice_sigma(kernel, dim):
    """gamma = H / h with SWIFT's h = 2 sigma, sigma^2 = <r^2>/d over the kernel (Dehnen & Aly
    2012): lucy's kernels reproduce SWIFT's table (its float rounding: 2e-6)."""
    k = get_kernel(kernel, dim)
    nodes, weights = np.polynomial.legendre.leggauss(32)
    edges = np.linspace(0.0, k.support, 41)  # piecewise polynomials: exact on these pieces
    num = den = 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        q = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        f = 0.5 * (b - a) * weights * k.w(q) * q ** (dim - 1)
        num += np.sum(f * q * q)
        den += np.sum(f)
    sigma = np.sqrt(num / den / dim)
    assert kernel_gamma(kernel, dim) == pytest.approx(k.support / (2.0 * sigma), rel=2e-6)


def test_one_swift_h_in_lucy_h():
    """Cubic spline in 3D: SWIFT's h = H / gamma = (2 / 1.825742) lucy h."""
    assert 2.0 / kernel_gamma("cubic", 3) == pytest.approx(1.0954, abs=1e-4)


def test_hydro_scheme_kernel_sources(tmp_path):
    path = tmp_path / "s.hdf5"
    p = gas_only(make_mixed())

    def kernel_function(**kw):
        write_snapshot(path, p, make_box(), 0.0, **kw)
        with h5py.File(path, "r") as f:
            return f["HydroScheme"].attrs["Kernel function"]

    assert kernel_function() == "Cubic spline (M4)"  # lucy's default
    assert kernel_function(parameters={"name": "x"}) == "Cubic spline (M4)"
    assert kernel_function(parameters={"hydro": {"kernel": "M6"}}) == "Quintic spline (M6)"
    quartic = kernel_function(parameters={"hydro": {"kernel": "quintic"}}, kernel="quartic")
    assert quartic == "Quartic spline (M5)"
    with pytest.raises(ValueError, match="unknown kernel"):
        kernel_function(kernel="gaussian")


# ------------------------------------------------------------------------------------------
# initial conditions with several types
# ------------------------------------------------------------------------------------------
N_IC = {types.GAS: 6, types.BOUNDARY: 4, types.SINK: 2}


def ic_groups() -> dict[int, dict[str, np.ndarray]]:
    """The datasets of a valid 3D IC file: gas, boundary and sinks in a periodic unit box."""
    rng = np.random.default_rng(5)
    out = {}
    first = 1
    for t, n in N_IC.items():
        out[t] = {
            "Coordinates": rng.random((n, 3)),
            "Velocities": rng.normal(size=(n, 3)),
            "Masses": rng.uniform(0.5, 1.0, n),
            "ParticleIDs": np.arange(first, first + n, dtype=np.uint64)[::-1].copy(),
        }
        first += n
    out[types.GAS].update(InternalEnergy=np.ones(6), SmoothingLength=np.full(6, 0.3))
    out[types.BOUNDARY].update(SmoothingLength=np.full(4, 0.2))
    out[types.SINK].update(
        Spin=rng.normal(size=(2, 3)),
        FormationTime=np.array([0.0, 0.5]),
        AccretionRadius=np.array([0.01, 0.02]),
        Softening=np.array([0.001, 0.002]),
    )
    return out


def write_ic(path, groups=None, replace=None, drop=(), header=None):
    """An IC file of ``groups`` (default: ``ic_groups()``); ``replace`` maps (type, dataset) to
    a new array, ``drop`` lists (type, dataset) pairs or whole types to leave out."""
    groups = ic_groups() if groups is None else groups
    for (t, name), arr in (replace or {}).items():
        groups[t][name] = arr
    hdr = {"BoxSize": 1.0, "Dimension": 3, "Periodic": np.array([1, 1, 1], dtype=np.int32)}
    hdr.update(header or {})
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        for k, v in hdr.items():
            h.attrs[k] = v
        for t, data in groups.items():
            if t in drop:
                continue
            g = f.create_group(types.group(t))
            for name, arr in data.items():
                if (t, name) not in drop:
                    g.create_dataset(name, data=arr)
    return path


def test_ic_all_types(tmp_path):
    data = ic_groups()
    p, box, s = read_initial_state(write_ic(tmp_path / "ic.hdf5"))
    g, b, k = data[types.GAS], data[types.BOUNDARY], data[types.SINK]
    assert p.n == 10 and s.n == 2 and box.dim == 3
    np.testing.assert_array_equal(p.ptype, [0] * 6 + [2] * 4)
    np.testing.assert_array_equal(p.x, np.concatenate([g["Coordinates"], b["Coordinates"]]))
    np.testing.assert_array_equal(p.ids, np.concatenate([g["ParticleIDs"], b["ParticleIDs"]]))
    np.testing.assert_array_equal(p.u, [1.0] * 6 + [0.0] * 4)
    np.testing.assert_array_equal(p.h, [0.3] * 6 + [0.2] * 4)
    for name, attr in SINK_DATASETS.items():
        np.testing.assert_array_equal(getattr(s, attr), k[name], err_msg=name)
    q, box2 = read_initial_conditions(tmp_path / "ic.hdf5")
    np.testing.assert_array_equal(q.ids, p.ids)
    np.testing.assert_array_equal(box2.size, box.size)


def test_ic_without_gas(tmp_path):
    p, _, s = read_initial_state(write_ic(tmp_path / "ic.hdf5", drop=(types.GAS,)))
    assert p.n == 4 and p.count(types.BOUNDARY) == 4 and s.n == 2
    p, _, s = read_initial_state(
        write_ic(tmp_path / "ic.hdf5", drop=(types.GAS, types.BOUNDARY)),
        needs_internal_energy=True,
    )
    assert p.n == 0 and s.n == 2


def test_ic_gas_only_has_no_sinks(tmp_path):
    path = write_ic(tmp_path / "ic.hdf5", drop=(types.BOUNDARY, types.SINK))
    p, _, s = read_initial_state(path)
    assert p.all_gas and p.n == 6 and s.n == 0


def test_ic_ids_numbered_on_where_absent(tmp_path):
    drop = ((types.BOUNDARY, "ParticleIDs"), (types.SINK, "ParticleIDs"))
    p, _, s = read_initial_state(write_ic(tmp_path / "ic.hdf5", drop=drop))
    np.testing.assert_array_equal(p.ids, [6, 5, 4, 3, 2, 1, 7, 8, 9, 10])
    np.testing.assert_array_equal(s.ids, [11, 12])
    drop = tuple((t, "ParticleIDs") for t in N_IC)
    p, _, s = read_initial_state(write_ic(tmp_path / "ic.hdf5", drop=drop))
    np.testing.assert_array_equal(np.concatenate([p.ids, s.ids]), np.arange(1, 13))


def _with(t, name, index, value):
    arr = ic_groups()[t][name].copy()
    arr[index] = value
    return {(t, name): arr}


B, S = types.BOUNDARY, types.SINK
BAD = {
    "boundary no Coordinates": (dict(drop=((B, "Coordinates"),)), "/PartType2/Coordinates"),
    "boundary no Masses": (dict(drop=((B, "Masses"),)), "/PartType2/Masses"),
    "sink no Masses": (dict(drop=((S, "Masses"),)), "/PartType3/Masses"),
    "sink no Coordinates": (dict(drop=((S, "Coordinates"),)), "/PartType3/Coordinates"),
    "boundary short Masses": (dict(replace={(B, "Masses"): np.ones(3)}), "/PartType2/Masses"),
    "sink Masses (N,2)": (dict(replace={(S, "Masses"): np.ones((2, 2))}), "/PartType3/Masses"),
    "sink Spin (N,2)": (dict(replace={(S, "Spin"): np.ones((2, 2))}), "/PartType3/Spin"),
    "sink long Softening": (
        dict(replace={(S, "Softening"): np.ones(5)}),
        "/PartType3/Softening",
    ),
    "boundary Velocities (N,4)": (
        dict(replace={(B, "Velocities"): np.zeros((4, 4))}),
        "/PartType2/Velocities",
    ),
    "boundary NaN Coordinates": (
        dict(replace=_with(B, "Coordinates", (2, 1), np.nan)),
        "/PartType2/Coordinates",
    ),
    "sink NaN Masses": (dict(replace=_with(S, "Masses", 1, np.nan)), "/PartType3/Masses"),
    "sink inf Spin": (dict(replace=_with(S, "Spin", (0, 2), np.inf)), "/PartType3/Spin"),
    "sink NaN FormationTime": (
        dict(replace=_with(S, "FormationTime", 0, np.nan)),
        "/PartType3/FormationTime",
    ),
    "boundary zero mass": (dict(replace=_with(B, "Masses", 3, 0.0)), "/PartType2/Masses"),
    "sink negative mass": (dict(replace=_with(S, "Masses", 0, -1.0)), "/PartType3/Masses"),
    "boundary negative h": (
        dict(replace=_with(B, "SmoothingLength", 0, -0.1)),
        "/PartType2/SmoothingLength",
    ),
    "sink negative AccretionRadius": (
        dict(replace=_with(S, "AccretionRadius", 1, -0.01)),
        "/PartType3/AccretionRadius",
    ),
    "sink negative Softening": (
        dict(replace=_with(S, "Softening", 0, -1.0)),
        "/PartType3/Softening",
    ),
    "boundary outside the box": (
        dict(replace=_with(B, "Coordinates", (1, 0), 1.5)),
        "/PartType2/Coordinates",
    ),
    "sink outside the box": (
        dict(replace=_with(S, "Coordinates", (0, 2), -0.1)),
        "/PartType3/Coordinates",
    ),
    "sink string dataset": (
        dict(replace={(S, "Masses"): np.array([b"a", b"b"])}),
        "/PartType3/Masses",
    ),
    "boundary negative IDs": (
        dict(replace={(B, "ParticleIDs"): np.array([7, -8, 9, 10])}),
        "/PartType2/ParticleIDs",
    ),
    "sink non-integer IDs": (
        dict(replace={(S, "ParticleIDs"): np.array([11.5, 12.0])}),
        "/PartType3/ParticleIDs",
    ),
    "duplicate IDs in boundary": (
        dict(replace={(B, "ParticleIDs"): np.array([7, 8, 7, 10], dtype=np.uint64)}),
        "/PartType2/ParticleIDs",
    ),
    "gas ID again in boundary": (
        dict(replace={(B, "ParticleIDs"): np.array([7, 8, 3, 10], dtype=np.uint64)}),
        "/PartType2/ParticleIDs",
    ),
    "gas ID again in sinks": (
        dict(replace={(S, "ParticleIDs"): np.array([11, 1], dtype=np.uint64)}),
        "/PartType3/ParticleIDs",
    ),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_ic_validation_errors_name_the_group(tmp_path, case):
    kwargs, key = BAD[case]
    path = write_ic(tmp_path / "bad_ic.hdf5", **kwargs)
    with pytest.raises(InputError) as exc:
        read_initial_state(path)
    assert_one_line(exc, "bad_ic.hdf5", key)
    assert exc.value.key == key


def test_ic_duplicate_across_types_names_both(tmp_path):
    ids = np.array([7, 8, 3, 10], dtype=np.uint64)
    path = write_ic(tmp_path / "ic.hdf5", replace={(B, "ParticleIDs"): ids})
    with pytest.raises(InputError) as exc:
        read_initial_state(path)
    assert_one_line(exc, "/PartType2/ParticleIDs", "index 2", "/PartType0/ParticleIDs index 3")
    assert exc.value.value == 3


def test_ic_no_rows_in_any_group(tmp_path):
    empty = {t: {"Coordinates": np.zeros((0, 3)), "Masses": np.zeros(0)} for t in (B, S)}
    with pytest.raises(InputError) as exc:
        read_initial_state(write_ic(tmp_path / "ic.hdf5", groups=empty))
    assert_one_line(exc, "ic.hdf5", "/PartType2/Coordinates", "no particles")


def test_ic_no_particle_group(tmp_path):
    with pytest.raises(InputError) as exc:
        read_initial_state(write_ic(tmp_path / "ic.hdf5", drop=(0, 2, 3)))
    assert_one_line(exc, "ic.hdf5", "/PartType0", "missing", "/PartType2", "/PartType3")


def test_ideal_gas_needs_internal_energy(tmp_path):
    path = write_ic(tmp_path / "ic.hdf5", drop=((types.GAS, "InternalEnergy"),))
    with pytest.raises(InputError) as exc:
        read_initial_state(path, needs_internal_energy=True)
    assert_one_line(exc, "ic.hdf5", "/PartType0/InternalEnergy", "ideal-gas")
    assert exc.value.file == str(path) and exc.value.key == "/PartType0/InternalEnergy"
    p, _, _ = read_initial_state(path)  # needs_internal_energy=False: u = 0
    assert p.n == 10 and not np.any(p.u)
    p, _ = read_initial_conditions(path)
    assert not np.any(p.u)
    p, _, _ = read_initial_state(write_ic(tmp_path / "ok.hdf5"), needs_internal_energy=True)
    np.testing.assert_array_equal(p.u[:6], 1.0)
