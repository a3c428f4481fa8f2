"""Health checks (exit 3 + emergency snapshot), unwritable output (exit 2), disk full (exit 1)."""

from __future__ import annotations

import errno
import os

import h5py
import numpy as np
import pytest

from lucy.cli import main
from lucy.errors import HealthError
from lucy.io import read_snapshot
from lucy.run.simulation import Simulation

CONFIG = """
[initial_conditions]
setup = "sod"
n = 64
[hydro]
gamma = 1.4
[time]
t_end = 0.02
[output]
dt = 0.005
"""


@pytest.fixture
def cfg(tmp_path):
    p = tmp_path / "run.toml"
    p.write_text(CONFIG)
    return p


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return code, lines[0]


def _poison(monkeypatch, at_step, name, index, value):
    """Make Simulation.step set particles.<name>[index] = value after step ``at_step``; returns
    a dict that receives the ParticleID of that particle."""
    original = Simulation.step
    seen = {}

    def step(self, dt):
        original(self, dt)
        if self.step_count == at_step:
            getattr(self.particles, name)[index] = value
            seen["id"] = int(self.particles.ids[index])

    monkeypatch.setattr(Simulation, "step", step)
    return seen


@pytest.mark.parametrize(
    "name,value,needle", [("u", np.nan, "non-finite u"), ("u", -1.0, "negative internal energy")]
)
def test_bad_value_stops_with_exit_3_and_crash_snapshot(
    tmp_path, capsys, monkeypatch, cfg, name, value, needle
):
    seen = _poison(monkeypatch, 3, name, 7, value)
    out = tmp_path / "out"
    code, line = _run(capsys, "run", cfg, "--out", out, "--quiet")
    assert code == 3
    assert needle in line and f"particle ID {seen['id']} " in line and "t = " in line
    crash = out / "crash_0003.hdf5"
    assert str(crash) in line
    snap = read_snapshot(crash)
    flagged = snap.ids[snap.fields["HealthFlag"] == 1]
    assert flagged.tolist() == [seen["id"]]
    u = snap.u[snap.ids == seen["id"]][0]
    assert np.isnan(u) if np.isnan(value) else u == value


def test_nan_in_any_array_is_caught(tmp_path, monkeypatch, cfg):
    seen = _poison(monkeypatch, 2, "a", 11, np.inf)
    sim = Simulation.from_config(str(cfg), outdir=tmp_path / "o")
    with pytest.raises(HealthError) as info:
        sim.run(quiet=True)
    assert f"non-finite a for particle ID {seen['id']} at t = " in str(info.value)
    assert info.value.exit_code == 3


@pytest.mark.parametrize(
    "name,value", [("u", np.nan), ("rho", -1.0), ("v", np.inf), ("a", np.nan), ("omega", np.inf)]
)
def test_block_steps_check_the_rows_an_event_changed(tmp_path, monkeypatch, cfg, name, value):
    """With individual timesteps the checks read only the particles the event changed (the
    active ones, and the predicted state of their neighbours); a bad value there is caught and
    named."""
    original = Simulation.step
    seen = {}

    def step(self, dt):
        original(self, dt)
        if self.step_count == 3:
            rows = self._work if name in Simulation.PREDICTED else self.active
            i = int(rows[len(rows) // 2])
            getattr(self.particles, name)[i] = value
            seen["id"] = int(self.particles.ids[i])

    monkeypatch.setattr(Simulation, "step", step)
    sim = Simulation.from_config(
        str(cfg), overrides=["time.stepping=individual"], outdir=tmp_path / "o"
    )
    with pytest.raises(HealthError) as info:
        sim.run(quiet=True)
    assert f"particle ID {seen['id']} at t = " in str(info.value)
    assert info.value.exit_code == 3


def test_timestep_collapse(tmp_path, capsys, cfg):
    out = tmp_path / "out"
    code, line = _run(capsys, "run", cfg, "--out", out, "--set", "time.dt_min=0.5", "--quiet")
    assert code == 3
    assert "timestep" in line and "dt_min = 0.5" in line and "particle ID" in line
    assert (out / "crash_0000.hdf5").is_file()
    with h5py.File(out / "crash_0000.hdf5") as f:
        assert int(f["PartType0/HealthFlag"][()].sum()) == 1  # the limiting particle


def test_smoothing_length_bound(tmp_path, capsys, cfg):
    out = tmp_path / "out"
    code, line = _run(capsys, "run", cfg, "--out", out, "--set", "hydro.h_max=0.02", "--quiet")
    assert code == 3 and "h_max = 0.02" in line and "particle IDs" in line
    assert (out / "crash_0000.hdf5").is_file()


def test_particle_leaving_an_open_box(tmp_path, capsys, cfg):
    out = tmp_path / "out"
    code, line = _run(capsys, "run", cfg, "--out", out, "--quiet",
                      "--set", "box.periodic=false", "--set", "box.open_extent=1.0")  # fmt: skip
    assert code == 3 and "left the open box" in line and "particle ID" in line
    assert list(out.glob("crash_*.hdf5"))
    # without the bound, the same run goes on
    code = main(["run", str(cfg), "--out", str(tmp_path / "free"), "--quiet",
                 "--set", "box.periodic=false", "--set", "time.t_end=0.005"])  # fmt: skip
    assert code == 0


def test_bad_health_keys_are_input_errors(tmp_path, capsys, cfg):
    code, line = _run(capsys, "run", cfg, "--set", "box.open_extent=0.5")
    assert code == 2 and "[box] open_extent" in line
    code, line = _run(capsys, "run", cfg, "--set", "hydro.h_min=-1")
    assert code == 2 and "[hydro] h_min" in line


def test_unwritable_output_dir(tmp_path, capsys, cfg):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    code, line = _run(capsys, "run", cfg, "--out", blocker / "sub")
    assert code == 2 and str(blocker / "sub") in line and "not writable" in line
    if os.geteuid() != 0:  # root writes into read-only directories
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        try:
            code, line = _run(capsys, "run", cfg, "--out", ro)
            assert code == 2 and "not writable" in line
            assert not list(ro.iterdir())
        finally:
            ro.chmod(0o700)


def test_disk_full_mid_run(tmp_path, capsys, monkeypatch, cfg):
    """ENOSPC while writing snapshot 2: exit 1, one line, no partial file, earlier files intact,
    and the run can be resumed once there is space again."""
    from lucy.io import snapshot as snapmod

    real = snapmod._write_particles
    calls = {"n": 0}

    def full(*args, **kw):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*args, **kw)

    monkeypatch.setattr(snapmod, "_write_particles", full)
    out = tmp_path / "out"
    code, line = _run(capsys, "run", cfg, "--out", out, "--quiet")
    assert code == 1
    assert "snapshot_0002.hdf5" in line and "disk full" in line
    assert not (out / "snapshot_0002.hdf5").exists()
    assert not list(out.glob(".*tmp*"))
    assert read_snapshot(out / "snapshot_0001.hdf5").n > 0
    rows = (out / "energy.csv").read_text().splitlines()
    assert all(len(r.split(",")) == 10 for r in rows)

    monkeypatch.setattr(snapmod, "_write_particles", real)
    code = main(["run", str(cfg), "--out", str(out), "--quiet", "--resume"])
    assert code == 0
    assert (out / "snapshot_0004.hdf5").is_file()


def test_no_false_alarm_from_the_flags_of_inactive_particles(tmp_path):
    """With block steps the density flags only the active particles: a stale NEED_LIST left on
    an inactive one (a list rebuild re-sorts the particles, not the flags) must not send the
    density into rebuild after rebuild until it gives up (found on Sedov 64^3 at t = 0.0039)."""
    from lucy.physics.hydro import density as dens

    sim = Simulation.from_config(
        "sedov",
        overrides=[
            "initial_conditions.n=12",
            "time.stepping=individual",
            "time.t_end=0.01",
            "output.dt=0.01",
        ],
        outdir=tmp_path,
    )
    sim.initialise()
    sim.step(sim.timestep())
    inactive = np.flatnonzero(~sim.aux["is_active"])
    assert 0 < len(inactive) < sim.particles.n
    rebuilds = sim.n_rebuilds
    sim._flag[inactive[0]] = dens.NEED_LIST
    sim.compute_density()
    assert sim.n_rebuilds == rebuilds  # no list was outgrown: nothing to rebuild
    assert np.all(sim._flag[sim.active] == dens.OK)


@pytest.mark.parametrize("nrows", [7, 5000])  # one pass on one thread, and on the threads
def test_rows_stats_of_several_arrays_at_once(nrows):
    """The health check's (sum, min, max) over the rows of a block event, for every array in
    one pass, equal numpy's; a NaN in a checked row makes its sum NaN, one elsewhere does not."""
    from lucy.state.particles import rows_stats

    rng = np.random.default_rng(3)
    n = 20000
    arrays = [rng.normal(size=n), rng.normal(size=(n, 3)), rng.uniform(1, 2, size=n)]
    rows = np.sort(rng.choice(n, nrows, replace=False)).astype(np.int64)
    arrays[2][rows[nrows // 2]] = np.nan
    outside = np.setdiff1d(np.arange(n), rows)[0]
    arrays[0][outside] = np.nan
    got = rows_stats(arrays, rows)
    for arr, (s, lo, hi) in zip(arrays[:2], got[:2], strict=True):
        sel = arr[rows]
        assert s == pytest.approx(sel.sum(), rel=1e-12, abs=1e-9)
        assert (lo, hi) == (sel.min(), sel.max())
    assert np.isnan(got[2][0])
    assert rows_stats([], rows) == []
