"""lucy's snapshots load in yt and pynbody as GADGET-HDF5 files (skipped when not installed)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from lucy.domain.box import Box
from lucy.io import read_snapshot, write_snapshot
from lucy.state.particles import Particles

UNITS = {"length": 3.0856775814913673e21, "mass": 1.98841e43, "time": 3.0856775814913673e16}
N1 = 8


def _lattice_snapshot(path, units=None):
    """An 8^3 lattice in a periodic box of side 2 with random densities and permuted IDs."""
    rng = np.random.default_rng(42)
    g = (np.arange(N1) + 0.5) * (2.0 / N1)
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    n = len(x)
    p = Particles(
        dim=3,
        x=x,
        v=rng.normal(size=(n, 3)),
        m=np.full(n, 8.0 / n),
        u=rng.uniform(1.0, 2.0, n),
        h=np.full(n, 0.5),
        ids=rng.permutation(n) + 1,
        rho=rng.uniform(0.5, 1.5, n),
    )
    box = Box(dim=3, size=np.full(3, 2.0), periodic=[True, True, True])
    write_snapshot(path, p, box, time=0.75, parameters={"hydro": {"gamma": 5 / 3}}, units=units)
    return read_snapshot(path)


@pytest.fixture
def snap(tmp_path):
    return _lattice_snapshot(tmp_path / "snapshot_0000.hdf5")


@pytest.fixture
def snap_units(tmp_path):
    return _lattice_snapshot(tmp_path / "snapshot_0000.hdf5", units=UNITS)


def _sorted_by(ids, *arrays):
    order = np.argsort(np.asarray(ids))
    return [np.asarray(a)[order] for a in arrays]


# ------------------------------------------------------------------------------------------
# yt
# ------------------------------------------------------------------------------------------
def _yt():
    yt = pytest.importorskip("yt", reason="yt is not installed (pip install yt)")
    yt.set_log_level(40)
    return yt


def test_yt_reads_positions_and_densities(snap):
    yt = _yt()
    ds = yt.load(snap.path)
    assert type(ds).__name__ == "GadgetHDF5Dataset"
    np.testing.assert_allclose(ds.domain_left_edge.to("code_length").d, 0.0)
    np.testing.assert_allclose(ds.domain_right_edge.to("code_length").d, 2.0)
    assert float(ds.current_time.to("code_time")) == pytest.approx(0.75)
    ad = ds.all_data()
    x, rho, h = _sorted_by(
        ad["PartType0", "ParticleIDs"],
        ad["PartType0", "Coordinates"].to("code_length"),
        ad["PartType0", "Density"].to("code_mass/code_length**3"),
        ad["PartType0", "SmoothingLength"].to("code_length"),
    )
    np.testing.assert_allclose(x, snap.x, rtol=1e-12)
    np.testing.assert_allclose(rho, snap.rho, rtol=1e-12)
    np.testing.assert_allclose(h, snap.h, rtol=1e-12)


def test_yt_with_unit_base_gives_cgs(snap_units):
    yt = _yt()
    ds = yt.load(snap_units.path, unit_base=snap_units.unit_base())
    ad = ds.all_data()
    x, rho = _sorted_by(
        ad["PartType0", "ParticleIDs"],
        ad["PartType0", "Coordinates"].to("cm"),
        ad["PartType0", "Density"].to("g/cm**3"),
    )
    np.testing.assert_allclose(x, snap_units.x * UNITS["length"], rtol=1e-10)
    np.testing.assert_allclose(
        rho, snap_units.rho * UNITS["mass"] / UNITS["length"] ** 3, rtol=1e-10
    )


# ------------------------------------------------------------------------------------------
# pynbody
# ------------------------------------------------------------------------------------------
def _pynbody():
    return pytest.importorskip("pynbody", reason="pynbody is not installed (pip install pynbody)")


def test_pynbody_reads_positions_and_densities_cleanly(snap_units):
    pynbody = _pynbody()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = pynbody.load(snap_units.path)
        gas = s.gas
        x, rho, h, m = _sorted_by(gas["iord"], gas["pos"], gas["rho"], gas["smooth"], gas["mass"])
        rho_cgs = gas["rho"].in_units("g cm**-3")
        boxsize = float(s.properties["boxsize"].in_units("cm"))
        time = float(s.properties["time"].in_units("s"))
    assert type(s).__name__ == "GadgetHDFSnap"
    assert not [w for w in caught if "pynbody" in (w.filename or "")], [
        str(w.message) for w in caught
    ]
    assert len(gas) == N1**3
    np.testing.assert_allclose(x, snap_units.x, rtol=1e-12)
    np.testing.assert_allclose(rho, snap_units.rho, rtol=1e-12)
    np.testing.assert_allclose(h, snap_units.h, rtol=1e-12)
    np.testing.assert_allclose(m, snap_units.m, rtol=1e-12)
    (rho_cgs,) = _sorted_by(gas["iord"], rho_cgs)
    np.testing.assert_allclose(
        rho_cgs, snap_units.rho * UNITS["mass"] / UNITS["length"] ** 3, rtol=1e-6
    )
    assert boxsize == pytest.approx(2.0 * UNITS["length"], rel=1e-6)
    assert time == pytest.approx(0.75 * UNITS["time"], rel=1e-6)


def test_pynbody_reads_unit_free_snapshot(snap):
    pynbody = _pynbody()
    with warnings.catch_warnings():
        # without /Units pynbody warns and assumes GADGET's default units; numbers are unchanged
        warnings.simplefilter("ignore")
        s = pynbody.load(snap.path)
        x, rho = _sorted_by(s.gas["iord"], s.gas["pos"], s.gas["rho"])
    np.testing.assert_allclose(x, snap.x, rtol=1e-12)
    np.testing.assert_allclose(rho, snap.rho, rtol=1e-12)
