"""GADGET-style HDF5 snapshots and initial conditions (lucy.io.snapshot)."""

from __future__ import annotations

import os

import h5py
import numpy as np
import pytest

from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.io import load_snapshot, read_initial_conditions, read_snapshot, write_snapshot
from lucy.io import snapshot as snapmod
from lucy.state.particles import Particles

HEADER_SCALARS = (
    "Time", "Dimension", "BoxSize", "NumFilesPerSnapshot", "Redshift", "Omega0", "OmegaLambda",
    "HubbleParam", "Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge", "Flag_Metals",
    "Flag_DoublePrecision",
)  # fmt: skip
FIELD_ATTRS = {
    "Coordinates": "x", "Velocities": "v", "Masses": "m", "InternalEnergy": "u",
    "Density": "rho", "SmoothingLength": "h", "Pressure": "P", "Alpha": "alpha",
    "Acceleration": "a",
}  # fmt: skip
CONFIG = {
    "hydro": {"gamma": 1.4, "alpha": 1.0, "switch": True, "scheme": "grad-h"},
    "box": {"periodic": [True, False, False], "size": [2.0, 1.0, 1.0]},
    "output": {"every": 10, "fields": ["Density", "Pressure"], "dir": None},
    "name": "sod",
}


def make_particles(dim: int = 3, n: int = 64, seed: int = 0, size=(1.0, 1.0, 1.0)) -> Particles:
    """Random particles inside [0, size) with IDs in a random (non-sorted) order."""
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3)) * np.asarray(size)
    p = Particles(
        dim=dim,
        x=x,
        v=rng.normal(size=(n, 3)),
        m=rng.uniform(0.5, 1.5, n),
        u=rng.uniform(1.0, 2.0, n),
        h=rng.uniform(0.1, 0.2, n),
        ids=rng.permutation(n) + 1,
        rho=rng.uniform(1.0, 2.0, n),
        P=rng.uniform(1.0, 2.0, n),
        alpha=rng.uniform(0.1, 1.0, n),
        a=rng.normal(size=(n, 3)),
    )
    p.a[:, dim:] = 0.0
    return p


def make_box(dim: int = 3, size=(1.0, 1.0, 1.0), periodic=(True, True, True)) -> Box:
    return Box(dim=dim, size=np.asarray(size, dtype=float), periodic=periodic)


# ------------------------------------------------------------------------------------------
# round trips
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_round_trip_all_fields_sorted_by_ids(tmp_path, dim):
    p = make_particles(dim)
    before = p.copy()
    path = tmp_path / "snapshot_0001.hdf5"
    write_snapshot(path, p, make_box(dim), time=0.25)
    snap = read_snapshot(path)

    order = np.argsort(before.ids)
    assert snap.time == 0.25 and snap.dim == dim and snap.n == p.n
    assert snap.fields["ParticleIDs"].dtype == np.uint64
    np.testing.assert_array_equal(snap.fields["ParticleIDs"], np.arange(1, p.n + 1))
    for name, attr in FIELD_ATTRS.items():
        arr = snap.fields[name]
        assert arr.dtype == np.float64, name
        np.testing.assert_array_equal(arr, getattr(before, attr)[order], err_msg=name)
    for name in ("Coordinates", "Velocities", "Acceleration"):
        assert snap.fields[name].shape == (p.n, 3)
        assert not np.any(snap.fields[name][:, dim:])
    # the Particles object is untouched (same in-memory order)
    for name in before.array_names():
        np.testing.assert_array_equal(getattr(p, name), getattr(before, name), err_msg=name)


def test_to_particles_and_properties(tmp_path):
    p = make_particles(3)
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(3), time=1.0)
    snap = read_snapshot(path)
    q = snap.to_particles()
    order = np.argsort(p.ids)
    for name, attr in FIELD_ATTRS.items():
        np.testing.assert_array_equal(getattr(q, attr), getattr(p, attr)[order], err_msg=name)
    np.testing.assert_array_equal(q.ids, np.sort(p.ids))
    np.testing.assert_array_equal(snap.rho, p.rho[order])
    np.testing.assert_array_equal(snap.h, p.h[order])
    np.testing.assert_array_equal(snap.x, p.x[order])
    assert q.dim == 3


def test_to_particles_missing_fields_are_zero(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(2), make_box(2), time=0.0)
    with h5py.File(path, "a") as f:
        for name in ("Density", "Pressure", "Velocities", "Alpha"):
            del f["PartType0"][name]
    q = read_snapshot(path).to_particles()
    assert not np.any(q.rho) and not np.any(q.P) and not np.any(q.v) and not np.any(q.alpha)


def test_header_attributes(tmp_path):
    p = make_particles(3, n=10)
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(3, periodic=(True, False, True)), time=0.5)
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        for name in HEADER_SCALARS:
            assert np.shape(h[name]) == (), name
        assert h["Flag_DoublePrecision"] == 1 and h["NumFilesPerSnapshot"] == 1
        assert h["Redshift"] == 0.0 and h["HubbleParam"] == 1.0
        assert h["Omega0"] == 0.0 and h["OmegaLambda"] == 0.0
        np.testing.assert_array_equal(h["NumPart_ThisFile"], [10, 0, 0, 0, 0, 0])
        np.testing.assert_array_equal(h["NumPart_Total"], [10, 0, 0, 0, 0, 0])
        np.testing.assert_array_equal(h["NumPart_Total_HighWord"], np.zeros(6))
        assert h["NumPart_Total"].dtype == np.uint32
        np.testing.assert_array_equal(h["MassTable"], np.zeros(6))
        np.testing.assert_array_equal(h["Periodic"], [1, 0, 1])
        assert h["Periodic"].dtype.kind == "i"


@pytest.mark.parametrize(
    ("dim", "size", "expected"),
    [
        (3, (2.0, 2.0, 2.0), 2.0),
        (1, (2.0, 7.0, 0.0), 2.0),
        (2, (1.5, 1.5, 9.0), 1.5),
        (3, (1.0, 2.0, 3.0), [1.0, 2.0, 3.0]),
        (2, (1.0, 2.0, 0.0), [1.0, 2.0, 2.0]),
    ],
)
def test_box_size_attribute(tmp_path, dim, size, expected):
    path = tmp_path / "s.hdf5"
    p = make_particles(dim, size=(size[0], size[1] or 1.0, size[2] or 1.0))
    write_snapshot(path, p, make_box(dim, size=size), time=0.0)
    with h5py.File(path, "r") as f:
        box_size = f["Header"].attrs["BoxSize"]
    assert np.shape(box_size) == np.shape(expected)
    np.testing.assert_array_equal(box_size, expected)
    snap = read_snapshot(path)
    np.testing.assert_array_equal(snap.box.size[:dim], np.asarray(size)[:dim])
    np.testing.assert_array_equal(snap.box.periodic[:dim], True)


def test_parameters_round_trip(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=0.0, parameters=CONFIG)
    assert read_snapshot(path).parameters == CONFIG
    with h5py.File(path, "r") as f:
        a = f["Parameters"].attrs
        assert a["hydro.gamma"] == 1.4 and np.shape(a["hydro.gamma"]) == ()
        assert a["hydro.switch"] == True  # noqa: E712 (numpy bool)
        assert a["hydro.scheme"] == "grad-h"
        assert a["output.every"] == 10
        np.testing.assert_array_equal(a["box.periodic"], [True, False, False])
        np.testing.assert_array_equal(a["box.size"], [2.0, 1.0, 1.0])
        assert [s.decode() if isinstance(s, bytes) else s for s in a["output.fields"]] == [
            "Density",
            "Pressure",
        ]
        assert "output.dir" not in a
        assert a["name"] == "sod"
        assert "lucy_config" in a


def test_parameters_from_attributes_without_lucy_config(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=0.0, parameters=CONFIG)
    with h5py.File(path, "a") as f:
        del f["Parameters"].attrs["lucy_config"]
    params = read_snapshot(path).parameters
    assert params["hydro"] == CONFIG["hydro"]
    assert params["box"] == CONFIG["box"]
    assert params["output"] == {"every": 10, "fields": ["Density", "Pressure"]}


def test_units_group(tmp_path):
    units = {"length": 3.0857e21, "mass": 1.989e43, "time": 3.0857e16}
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=0.0, units=units)
    with h5py.File(path, "r") as f:
        a = f["Units"].attrs
        assert a["Unit length in cgs (U_L)"] == units["length"]
        assert a["Unit mass in cgs (U_M)"] == units["mass"]
        assert a["Unit time in cgs (U_t)"] == units["time"]
        assert a["Unit current in cgs (U_I)"] == 1.0
        assert a["Unit temperature in cgs (U_T)"] == 1.0
        rho = f["PartType0/Density"].attrs
        assert rho["CGSConversionFactor"] == pytest.approx(units["mass"] / units["length"] ** 3)
    snap = read_snapshot(path)
    assert snap.units == units
    assert snap.unit_base()["UnitVelocity_in_cm_per_s"] == pytest.approx(1e5)


def test_no_units_group_without_units(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=0.0)
    with h5py.File(path, "r") as f:
        assert "Units" not in f
    assert read_snapshot(path).units is None


def test_extra_arrays_follow_the_id_order(tmp_path):
    p = make_particles()
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(), time=0.0, extra={"Temperature": p.ids * 10.0})
    snap = read_snapshot(path)
    np.testing.assert_array_equal(snap.fields["Temperature"], np.arange(1, p.n + 1) * 10.0)
    with pytest.raises(ValueError, match="shape"):
        write_snapshot(path, p, make_box(), time=0.0, extra={"T": np.ones(p.n + 1)})
    with pytest.raises(ValueError, match="clashes"):
        write_snapshot(path, p, make_box(), time=0.0, extra={"Density": np.ones(p.n)})


def test_overwrite_replaces_file(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=1.0)
    write_snapshot(path, make_particles(), make_box(), time=2.0)
    assert read_snapshot(path).time == 2.0
    assert os.listdir(tmp_path) == ["s.hdf5"]


# ------------------------------------------------------------------------------------------
# atomic writes
# ------------------------------------------------------------------------------------------
def _boom(*args, **kwargs):
    raise RuntimeError("injected failure")


def test_failed_write_keeps_previous_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "snapshot_0001.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=1.0)
    original = path.read_bytes()
    monkeypatch.setattr(snapmod, "_write_particles", _boom)
    with pytest.raises(RuntimeError, match="injected"):
        write_snapshot(path, make_particles(seed=1), make_box(), time=2.0)
    assert os.listdir(tmp_path) == ["snapshot_0001.hdf5"]
    assert path.read_bytes() == original
    assert read_snapshot(path).time == 1.0


def test_failed_fresh_write_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(snapmod, "_write_parameters", _boom)
    with pytest.raises(RuntimeError):
        write_snapshot(tmp_path / "s.hdf5", make_particles(), make_box(), time=0.0)
    assert os.listdir(tmp_path) == []


def test_failure_at_rename_leaves_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=1.0)
    monkeypatch.setattr(snapmod.os, "replace", _boom)
    with pytest.raises(RuntimeError):
        write_snapshot(path, make_particles(), make_box(), time=2.0)
    assert os.listdir(tmp_path) == ["s.hdf5"]
    assert read_snapshot(path).time == 1.0


# ------------------------------------------------------------------------------------------
# load_snapshot
# ------------------------------------------------------------------------------------------
def assert_one_line(exc: pytest.ExceptionInfo, *needles: str) -> str:
    msg = str(exc.value)
    assert "\n" not in msg, msg
    for needle in needles:
        assert needle in msg, (needle, msg)
    return msg


def test_load_snapshot_errors(tmp_path):
    with pytest.raises(InputError) as exc:
        load_snapshot(tmp_path / "nope.hdf5")
    assert_one_line(exc, "nope.hdf5", "not found")
    bad = tmp_path / "bad.hdf5"
    bad.write_text("not hdf5\n")
    with pytest.raises(InputError) as exc:
        load_snapshot(bad)
    assert_one_line(exc, "bad.hdf5", "not an HDF5")
    with h5py.File(tmp_path / "empty.hdf5", "w"):
        pass
    with pytest.raises(InputError) as exc:
        load_snapshot(tmp_path / "empty.hdf5")
    assert_one_line(exc, "empty.hdf5", "Header")


def test_load_snapshot_reads(tmp_path):
    path = tmp_path / "s.hdf5"
    write_snapshot(path, make_particles(), make_box(), time=3.0)
    assert load_snapshot(path).time == 3.0


# ------------------------------------------------------------------------------------------
# initial conditions
# ------------------------------------------------------------------------------------------
N_IC = 8


def ic_arrays() -> dict[str, np.ndarray]:
    """The datasets of a valid 3D IC file in a periodic unit box."""
    rng = np.random.default_rng(3)
    return {
        "Coordinates": rng.random((N_IC, 3)),
        "Velocities": np.zeros((N_IC, 3)),
        "Masses": np.full(N_IC, 1.0 / N_IC),
        "InternalEnergy": np.ones(N_IC),
        "SmoothingLength": np.full(N_IC, 0.3),
        "ParticleIDs": np.arange(1, N_IC + 1, dtype=np.uint64),
    }


def write_ic(path, header=None, datasets=None, drop=()):
    """A valid IC file, with header attributes / datasets replaced or dropped."""
    hdr = {"BoxSize": 1.0, "Dimension": 3, "Periodic": np.array([1, 1, 1], dtype=np.int32)}
    data = ic_arrays()
    hdr.update(header or {})
    data.update(datasets or {})
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        for k, v in hdr.items():
            if k not in drop:
                h.attrs[k] = v
        g = f.create_group("PartType0")
        for k, v in data.items():
            if k not in drop:
                g.create_dataset(k, data=v)
    return path


def with_value(name, index, value):
    """{name: the valid array with one entry replaced}."""
    arr = ic_arrays()[name]
    arr[index] = value
    return {name: arr}


def test_ic_valid_minimal(tmp_path):
    path = write_ic(
        tmp_path / "ic.hdf5",
        drop=("SmoothingLength", "Velocities", "InternalEnergy", "ParticleIDs", "Dimension"),
    )
    p, box = read_initial_conditions(path)
    assert p.dim == 3 and p.n == N_IC
    assert not np.any(p.h) and not np.any(p.v) and not np.any(p.u)
    np.testing.assert_array_equal(p.ids, np.arange(1, N_IC + 1))
    np.testing.assert_array_equal(box.periodic, True)
    np.testing.assert_array_equal(box.size, 1.0)


def test_ic_keeps_values_and_file_order(tmp_path):
    ids = np.array([5, 3, 8, 1, 2, 7, 6, 4], dtype=np.uint64)
    path = write_ic(tmp_path / "ic.hdf5", datasets={"ParticleIDs": ids})
    p, _ = read_initial_conditions(path)
    np.testing.assert_array_equal(p.ids, ids)
    np.testing.assert_array_equal(p.h, 0.3)
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(p.x, f["PartType0/Coordinates"][()])


def test_snapshot_is_a_valid_ic(tmp_path):
    p = make_particles(2, size=(1.0, 2.0, 1.0))
    path = tmp_path / "s.hdf5"
    write_snapshot(path, p, make_box(2, size=(1.0, 2.0, 0.0)), time=0.0)
    q, box = read_initial_conditions(path)
    order = np.argsort(p.ids)
    np.testing.assert_array_equal(q.x, p.x[order])
    np.testing.assert_array_equal(q.alpha, p.alpha[order])
    assert box.dim == 2 and box.size[1] == 2.0


def test_ic_1d_and_2d_layouts(tmp_path):
    x1 = np.linspace(0.05, 1.95, N_IC)
    path = write_ic(
        tmp_path / "ic1.hdf5",
        header={"Dimension": 1, "BoxSize": np.array([2.0, 0.0, 0.0])},
        datasets={"Coordinates": x1, "Velocities": np.ones((N_IC, 1))},
    )
    p, box = read_initial_conditions(path)
    assert p.dim == 1 and box.size[0] == 2.0
    np.testing.assert_array_equal(p.x[:, 0], x1)
    np.testing.assert_array_equal(p.v[:, 0], 1.0)
    path = write_ic(
        tmp_path / "ic2.hdf5",
        header={"Dimension": 2},
        datasets={"Coordinates": np.random.default_rng(0).random((N_IC, 2))},
    )
    p, box = read_initial_conditions(path)
    assert p.dim == 2 and not np.any(p.x[:, 2])


def test_ic_periodic_override(tmp_path):
    x = np.full((N_IC, 3), 0.5)
    x[0, 1] = 1.5  # outside on axis 1
    path = write_ic(
        tmp_path / "ic.hdf5", header={"Periodic": [1, 0, 1]}, datasets={"Coordinates": x}
    )
    _, box = read_initial_conditions(path)
    np.testing.assert_array_equal(box.periodic, [True, False, True])
    _, box = read_initial_conditions(path, periodic_override=[False, None, False])
    np.testing.assert_array_equal(box.periodic, [False, False, False])
    with pytest.raises(InputError) as exc:
        read_initial_conditions(path, periodic_override=[True, True, True])
    assert_one_line(exc, "ic.hdf5", "Coordinates", "particle 0", "axis 1")


def test_ic_without_periodic_is_not_periodic(tmp_path):
    x = np.full((N_IC, 3), 3.0)
    path = write_ic(tmp_path / "ic.hdf5", datasets={"Coordinates": x}, drop=("Periodic",))
    _, box = read_initial_conditions(path)
    assert not box.periodic.any()


def test_ic_missing_file(tmp_path):
    with pytest.raises(InputError) as exc:
        read_initial_conditions(tmp_path / "missing_ic.hdf5")
    assert_one_line(exc, "missing_ic.hdf5", "not found")


def test_ic_not_hdf5(tmp_path):
    path = tmp_path / "ic.txt"
    path.write_text("x y z\n1 2 3\n")
    with pytest.raises(InputError) as exc:
        read_initial_conditions(path)
    assert_one_line(exc, "ic.txt", "not an HDF5")


def _header_only(path):
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs["BoxSize"] = 1.0
    return path


def _gas_only(path):
    with h5py.File(path, "w") as f:
        f.create_group("PartType0").create_dataset("Masses", data=np.ones(3))
    return path


@pytest.mark.parametrize(("make", "key"), [(_header_only, "/PartType0"), (_gas_only, "/Header")])
def test_ic_missing_groups(tmp_path, make, key):
    path = make(tmp_path / "ic.hdf5")
    with pytest.raises(InputError) as exc:
        read_initial_conditions(path)
    assert_one_line(exc, "ic.hdf5", key, "missing")


ZERO = {"Coordinates": np.zeros((0, 3)), "Masses": np.zeros(0)}
BAD_CASES = {
    "no Coordinates": (dict(drop=("Coordinates",)), ["Coordinates", "missing"]),
    "no Masses": (dict(drop=("Masses",)), ["Masses", "missing"]),
    "Dimension 4": (dict(header={"Dimension": 4}), ["Dimension", "4"]),
    "Dimension 0": (dict(header={"Dimension": 0}), ["Dimension", "0"]),
    "Dimension 2.5": (dict(header={"Dimension": 2.5}), ["Dimension", "2.5"]),
    "zero particles": (dict(datasets=ZERO), ["Coordinates", "no particles"]),
    "short Masses": (dict(datasets={"Masses": np.ones(N_IC - 1)}), ["Masses", "7", "8"]),
    "long InternalEnergy": (
        dict(datasets={"InternalEnergy": np.ones(N_IC + 2)}),
        ["InternalEnergy", "10", "8"],
    ),
    "short IDs": (
        dict(datasets={"ParticleIDs": np.arange(N_IC - 2)}),
        ["ParticleIDs", "6", "8"],
    ),
    "Coordinates (N,2) in 3D": (
        dict(datasets={"Coordinates": np.zeros((N_IC, 2))}),
        ["Coordinates", "shape", "(8, 2)"],
    ),
    "Velocities (N,4)": (dict(datasets={"Velocities": np.zeros((N_IC, 4))}), ["Velocities"]),
    "Masses (N,2)": (dict(datasets={"Masses": np.ones((N_IC, 2))}), ["Masses", "shape"]),
    "NaN Coordinates": (
        dict(datasets=with_value("Coordinates", (5, 1), np.nan)),
        ["Coordinates", "index 5"],
    ),
    "inf Velocities": (
        dict(datasets=with_value("Velocities", (2, 0), np.inf)),
        ["Velocities", "index 2"],
    ),
    "NaN Masses": (dict(datasets=with_value("Masses", 4, np.nan)), ["Masses", "index 4"]),
    "inf InternalEnergy": (
        dict(datasets=with_value("InternalEnergy", 7, -np.inf)),
        ["InternalEnergy", "index 7"],
    ),
    "NaN SmoothingLength": (
        dict(datasets=with_value("SmoothingLength", 0, np.nan)),
        ["SmoothingLength", "index 0"],
    ),
    "zero mass": (dict(datasets=with_value("Masses", 3, 0.0)), ["Masses", "index 3", "0.0"]),
    "negative mass": (dict(datasets=with_value("Masses", 6, -1.0)), ["Masses", "index 6", "-1"]),
    "negative h": (
        dict(datasets=with_value("SmoothingLength", 1, -0.5)),
        ["SmoothingLength", "index 1", "-0.5"],
    ),
    "negative u": (
        dict(datasets=with_value("InternalEnergy", 2, -3.0)),
        ["InternalEnergy", "index 2", "-3"],
    ),
    "no BoxSize": (dict(drop=("BoxSize",)), ["BoxSize", "missing"]),
    "zero BoxSize": (dict(header={"BoxSize": 0.0}), ["BoxSize", "0.0"]),
    "negative BoxSize entry": (dict(header={"BoxSize": [1.0, -1.0, 1.0]}), ["BoxSize", "-1"]),
    "2-vector BoxSize": (dict(header={"BoxSize": [1.0, 1.0]}), ["BoxSize"]),
    "string BoxSize": (dict(header={"BoxSize": "big"}), ["BoxSize", "big"]),
    "NaN BoxSize": (dict(header={"BoxSize": np.nan}), ["BoxSize", "nan"]),
    "bad Periodic": (dict(header={"Periodic": [1, 2, 0]}), ["Periodic", "2"]),
    "x = BoxSize": (
        dict(datasets=with_value("Coordinates", (4, 2), 1.0)),
        ["Coordinates", "particle 4", "axis 2", "1.0"],
    ),
    "x < 0": (
        dict(datasets=with_value("Coordinates", (3, 0), -1e-9)),
        ["Coordinates", "particle 3", "axis 0"],
    ),
    "duplicate IDs": (
        dict(datasets={"ParticleIDs": np.array([1, 2, 3, 4, 5, 3, 7, 8], dtype=np.uint64)}),
        ["ParticleIDs", "duplicate", "2", "5"],
    ),
    "negative IDs": (
        dict(datasets={"ParticleIDs": np.array([1, 2, 3, -4, 5, 6, 7, 8])}),
        ["ParticleIDs", "-4"],
    ),
    "non-integer IDs": (
        dict(datasets={"ParticleIDs": np.arange(N_IC) + 0.5}),
        ["ParticleIDs", "0.5"],
    ),
    "string dataset": (
        dict(datasets={"Masses": np.array([b"a"] * N_IC)}),
        ["Masses", "numeric"],
    ),
}


@pytest.mark.parametrize("case", list(BAD_CASES), ids=list(BAD_CASES))
def test_ic_validation_errors(tmp_path, case):
    kwargs, needles = BAD_CASES[case]
    path = write_ic(tmp_path / "bad_ic.hdf5", **kwargs)
    with pytest.raises(InputError) as exc:
        read_initial_conditions(path)
    assert_one_line(exc, "bad_ic.hdf5", *needles)
    assert exc.value.exit_code == 2


def test_ic_2d_box_unused_entries_may_be_zero(tmp_path):
    x = np.random.default_rng(1).random((N_IC, 3))
    x[:, 2] = 0.0
    path = write_ic(
        tmp_path / "ic.hdf5",
        header={"Dimension": 2, "BoxSize": [1.0, 1.0, 0.0]},
        datasets={"Coordinates": x},
    )
    p, box = read_initial_conditions(path)
    assert box.dim == 2 and box.volume == 1.0
