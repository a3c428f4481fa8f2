"""Runs with several particle types: gas and boundary rows, sinks apart from them."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from conftest import lattice_box

from lucy.cli import main
from lucy.io import read_snapshot, write_snapshot
from lucy.run.simulation import Simulation
from lucy.state import types
from lucy.state.sinks import Sinks


def _ic(path, internal_energy=True):
    # a 2D periodic gas box (jittered lattice, random motion); the rows of the bottom fifth
    # are boundary particles at rest; one sink
    p, box = lattice_box(2, 16, jitter=0.2, seed=3)
    rng = np.random.default_rng(5)
    p.v[:, :2] = 0.1 * rng.normal(size=(p.n, 2))
    wall = p.x[:, 1] < 0.2
    p.ptype[wall] = types.BOUNDARY
    p.v[wall] = 0.0
    sinks = Sinks(
        x=[[0.5, 0.5, 0.0]], v=[[0.1, 0.0, 0.0]], m=[0.01], ids=[10_000], h_acc=[0.05],
        eps=[0.05], t_form=[0.0], spin=[[0.0, 0.0, 1e-4]],
    )  # fmt: skip
    write_snapshot(path, p, box, 0.0, sinks=sinks)
    if not internal_energy:
        with h5py.File(path, "r+") as f:
            del f["PartType0/InternalEnergy"]
    return p, wall


def _config(tmp_path, ic, stepping="global"):
    cfg = tmp_path / "run.toml"
    cfg.write_text(
        f'[initial_conditions]\nfile = "{ic}"\n[hydro]\ngamma = 1.4\n'
        f'[time]\nt_end = 0.05\nstepping = "{stepping}"\n[output]\ndt = 0.025\n'
    )
    return cfg


def test_boundary_rows_are_in_the_lists_but_not_integrated(tmp_path):
    ic = tmp_path / "ic.hdf5"
    p0, wall = _ic(ic)
    sim = Simulation.from_config(str(_config(tmp_path, ic)), outdir=tmp_path / "out")
    assert sim.particles.count(types.BOUNDARY) == int(wall.sum()) > 0
    assert sim.sinks.n == 1
    sim.run(quiet=True)
    snap = read_snapshot(tmp_path / "out" / "snapshot_0002.hdf5")
    assert snap.count(types.GAS) == int((~wall).sum())
    assert snap.count(types.BOUNDARY) == int(wall.sum())
    bnd = snap.types[types.BOUNDARY]
    order = np.argsort(p0.ids[wall])
    # not moved, with a density from their neighbours
    assert np.array_equal(bnd["Coordinates"], p0.x[wall][order])
    assert np.all(bnd["Velocities"] == 0.0)
    assert np.all(np.isfinite(bnd["Density"])) and np.all(bnd["Density"] > 0.5)
    # the gas moved, and felt the boundary rows (they are in its neighbour lists)
    gas = snap.fields
    assert not np.array_equal(gas["Coordinates"], p0.x[~wall][np.argsort(p0.ids[~wall])])
    assert np.all(np.abs(gas["Density"] - 1.0) < 0.3)
    # the sink is carried and written with SWIFT's names
    assert snap.sinks is not None and snap.sinks.n == 1
    assert snap.sinks.m[0] == 0.01 and snap.sinks.ids[0] == 10_000
    with h5py.File(tmp_path / "out" / "snapshot_0002.hdf5", "r") as f:
        num = f["Header"].attrs["NumPart_ThisFile"]
        assert list(num[:4]) == [int((~wall).sum()), 0, int(wall.sum()), 1]
        assert f["HydroScheme"].attrs["Kernel gamma"] == pytest.approx(1.778002, abs=1e-6)


def test_sinks_and_types_survive_a_checkpoint(tmp_path):
    ic = tmp_path / "ic.hdf5"
    _ic(ic)
    sim = Simulation.from_config(str(_config(tmp_path, ic)), outdir=tmp_path / "out")
    sim.run(quiet=True)
    back = Simulation.from_checkpoint(tmp_path / "out")
    assert np.array_equal(back.particles.ptype, sim.particles.ptype)
    for name in sim.sinks.array_names():
        assert np.array_equal(getattr(back.sinks, name), getattr(sim.sinks, name)), name


def test_individual_steps_with_boundary_rows_are_refused(tmp_path, capsys):
    ic = tmp_path / "ic.hdf5"
    _ic(ic)
    code = main(["run", str(_config(tmp_path, ic, "individual")), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "[time] stepping" in err and "boundary" in err


def test_gas_without_internal_energy_is_refused_with_an_ideal_gas(tmp_path, capsys):
    ic = tmp_path / "ic.hdf5"
    _ic(ic, internal_energy=False)
    code = main(["run", str(_config(tmp_path, ic)), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "/PartType0/InternalEnergy" in err and str(ic) in err
    assert not (tmp_path / "o" / "snapshot_0000.hdf5").exists()
    # an isothermal run needs no u
    cfg = _config(tmp_path, ic)
    cfg.write_text(cfg.read_text().replace("gamma = 1.4", 'eos = "isothermal"\ncs = 1.0'))
    assert main(["run", str(cfg), "--out", str(tmp_path / "iso"), "--quiet"]) == 0
