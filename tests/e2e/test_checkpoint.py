"""Checkpoints and resuming: bitwise-identical continuation, SIGTERM/SIGINT, corrupt files."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from lucy.cli import main
from lucy.io.checkpoint import (
    CheckpointError,
    list_checkpoints,
    load_latest,
    read_checkpoint,
    read_step,
    write_checkpoint,
)
from lucy.run import simulation
from lucy.run.simulation import Simulation

# 1D Sod in the doubled periodic tube: ~140 particles, several hundred steps, Morton reorders
# and neighbour-list rebuilds along the way
CONFIG = """
[initial_conditions]
setup = "sod"
n = 60
[hydro]
gamma = 1.4
[time]
t_end = {t_end}
[output]
dt = {dt}
checkpoint_every_steps = {every}
"""


def _config(tmp_path, t_end=0.3, dt=0.05, every=25, name="run.toml"):
    p = tmp_path / name
    p.write_text(CONFIG.format(t_end=t_end, dt=dt, every=every))
    return p


def _lucy(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "lucy", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def _assert_same_snapshot(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        ga, gb = fa["PartType0"], fb["PartType0"]
        assert sorted(ga) == sorted(gb)
        for name in ga:
            x, y = ga[name][()], gb[name][()]
            assert x.dtype == y.dtype, name
            assert np.array_equal(x, y), f"{a.name}: {name} differs"
        assert fa["Header"].attrs["Time"] == fb["Header"].attrs["Time"]


def _assert_same_run(ref_dir, run_dir):
    snaps = sorted(p.name for p in ref_dir.glob("snapshot_*.hdf5"))
    assert snaps == sorted(p.name for p in run_dir.glob("snapshot_*.hdf5"))
    for name in snaps:
        _assert_same_snapshot(ref_dir / name, run_dir / name)
    assert (ref_dir / "energy.csv").read_text() == (run_dir / "energy.csv").read_text()


def _one_line(err):
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.slow
def test_sigterm_then_resume_is_bitwise_identical(tmp_path):
    """Kill `lucy run` with SIGTERM after its first checkpoint, resume, compare every dataset
    of every snapshot (and energy.csv) with an uninterrupted run."""
    cfg = _config(tmp_path, t_end=1.0, dt=0.125, every=20)
    ref, run = tmp_path / "ref", tmp_path / "run"
    # the runs compared use the same compiled code: on an empty numba cache the first process
    # compiles its own, which rounds differently from the cached code (lucy.jit), so warm it
    warm = _lucy(
        "run", _config(tmp_path, t_end=0.01, name="w.toml"), "--out", tmp_path / "w", "--quiet"
    )
    assert warm.communicate(timeout=600) and warm.returncode == 0
    r = _lucy("run", cfg, "--out", ref, "--quiet")
    out, err = r.communicate(timeout=600)
    assert r.returncode == 0, err
    steps_ref = int((ref / "energy.csv").read_text().splitlines()[-1].split(",")[1])

    proc = _lucy("run", cfg, "--out", run, "--quiet")
    deadline = time.monotonic() + 300

    def started():  # a checkpoint after step 0 (there is one with snapshot 0 as well)
        return any(read_step(p) > 0 for p in list_checkpoints(run))

    while not started() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 143, err
    line = _one_line(err)
    assert "SIGTERM" in line and "checkpoint" in line and "resume" in line
    ck = read_checkpoint(list_checkpoints(run)[0])
    assert 0 < ck.meta["step"] < steps_ref  # stopped mid-way
    assert not list(run.glob(".*tmp*"))

    r = _lucy("run", cfg, "--out", run, "--resume", "--quiet")
    out, err = r.communicate(timeout=600)
    assert r.returncode == 0, err
    _assert_same_run(ref, run)


@pytest.fixture
def reference(tmp_path):
    """An uninterrupted in-process run of the small config (the reference results)."""
    cfg = _config(tmp_path, every=10)
    ref = tmp_path / "ref"
    Simulation.from_config(str(cfg), outdir=ref).run(quiet=True)
    return cfg, ref


def test_truncated_checkpoint_falls_back_to_previous(tmp_path, capsys, reference):
    cfg, ref = reference
    run = tmp_path / "run"
    code = main(["run", str(cfg), "--out", str(run), "--quiet", "--set", "time.max_steps=45"])
    assert code == 0
    cks = list_checkpoints(run)
    assert len(cks) == 2  # the newest two are kept
    newest, previous = cks
    data = newest.read_bytes()
    newest.write_bytes(data[: len(data) // 2])  # truncated, as by a crash mid-write
    capsys.readouterr()
    code = main(["resume", str(run), "--quiet", "--set", "time.max_steps=0"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "warning" in err and newest.name in err and previous.name in err
    _assert_same_run(ref, run)
    assert (run / (newest.name + ".corrupt")).exists()  # quarantined, not picked again


def test_checksum_detects_modified_data(tmp_path, reference):
    cfg, ref = reference
    path = list_checkpoints(ref)[0]
    read_checkpoint(path)  # valid
    with h5py.File(path, "r+") as f:
        ds = f["state/particles/u"]
        u = ds[()]
        u[3] = np.nextafter(u[3], np.inf)  # one ulp in one value
        ds[...] = u
    with pytest.raises(CheckpointError, match="checksum"):
        read_checkpoint(path)
    (tmp_path / "junk.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(CheckpointError):
        read_checkpoint(tmp_path / "junk.h5")


def test_resume_refuses_a_different_physics_config(tmp_path, capsys, reference):
    cfg, ref = reference
    code = main(["run", str(cfg), "--out", str(ref), "--resume", "--set", "hydro.gamma=1.6"])
    line = _one_line(capsys.readouterr().err)
    assert code == 2
    assert "[hydro] gamma" in line and "1.6" in line and "checkpoint" in line
    # output cadence and step limits may change
    code = main(["run", str(cfg), "--out", str(ref), "--resume", "--quiet",
                 "--set", "output.checkpoint_every=5"])  # fmt: skip
    assert code == 0


def test_checkpoint_of_another_format_version_is_refused(tmp_path, capsys, reference):
    # the checkpoints of 5cf54a6 and before are version 2 (no particle types, no e_pot): a
    # resume names the version and exits 2, the file is left as it is (not quarantined)
    from lucy.io import checkpoint as ckmod

    cfg, ref = reference
    newest = list_checkpoints(ref)[0]
    with h5py.File(newest, "r+") as f:
        assert int(f.attrs["version"]) == ckmod.VERSION == 3
        f.attrs["version"] = np.int32(2)
    code = main(["resume", str(ref), "--quiet"])
    line = _one_line(capsys.readouterr().err)
    assert code == 2
    assert "format version 2" in line and "reads version 3" in line and newest.name in line
    assert newest.is_file() and not (ref / (newest.name + ".corrupt")).exists()


def test_resume_without_checkpoint_is_an_input_error(tmp_path, capsys):
    cfg = _config(tmp_path)
    code = main(["run", str(cfg), "--out", str(tmp_path / "empty"), "--resume"])
    line = _one_line(capsys.readouterr().err)
    assert code == 2 and "no checkpoint" in line
    code = main(["resume", str(tmp_path / "nowhere")])
    assert code == 2 and "no checkpoint" in _one_line(capsys.readouterr().err)


def test_state_dict_round_trip_is_complete(tmp_path):
    """state_dict -> checkpoint -> load_state_dict restores every entry exactly."""
    cfg = _config(tmp_path)
    sim = Simulation.from_config(str(cfg), outdir=tmp_path / "a", overrides=["time.max_steps=7"])
    sim.run(quiet=True)
    state = sim.state_dict()
    for key in ("particles/x", "particles/ids", "nlist/x0", "nlist/built", "time",
                "step_count", "next_output", "_t_eval", "n_rebuilds", "balsara"):  # fmt: skip
        assert key in state, key
    assert "nlist/idx" not in state  # (the lists' entries are made again on loading)
    path = write_checkpoint(tmp_path / "c.h5", state, sim.config.to_dict())
    back = Simulation.from_checkpoint(path)
    again = back.state_dict()
    assert sorted(again) == sorted(state)
    for key, value in state.items():
        got = again[key]
        if isinstance(value, np.ndarray):
            assert got.dtype == value.dtype and np.array_equal(got, value), key
        else:
            assert type(got) is type(value) and got == value, key
    assert back.outdir == tmp_path
    a, b = sim.nlist, back.nlist
    for i in np.flatnonzero(a.built):
        assert np.array_equal(a.neighbours_of(i), b.neighbours_of(i)), i  # the same order


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["lists made again", "entries saved"])
def test_block_step_run_resumes_bitwise_from_lists_made_again(tmp_path, layout):
    """A Sedov blast with block steps, saved at a step where its lazy lists were made both
    ways (some with the big particles of the hot bubble searched apart, some not: the order
    of a list near a big one differs), and made with the particles not re-sorted for their
    build (``NeighbourList.order``), loaded (the lists made again from their build's
    positions and radii) and run on, across builds with and without a re-sort: every array
    bitwise as in the uninterrupted run. So too
    from the layout of older checkpoints (the lists' entries saved, not how they were made),
    loaded and saved again (the entries kept until the next build)."""
    over = ["initial_conditions.n=24", "time.t_end=0.05", "output.dt=0.05"]
    ref = Simulation.from_config(
        "sedov", outdir=tmp_path / "ref", overrides=over + ["time.stepping=individual"]
    )
    ref.initialise()
    for _ in range(400):
        ref.step(ref.timestep())
        apart = ref.nlist.made_apart[ref.nlist.built]
        if apart.any() and not apart.all() and len(ref.nlist.order):
            break
    assert apart.any() and not apart.all() and len(ref.nlist.order)
    path = ref.write_checkpoint(tmp_path / "mid.h5")
    builds = ref.n_rebuilds
    if layout == "entries saved":
        state = ref.state_dict()
        del state["nlist/made_apart"]
        state["nlist/idx"] = ref.nlist.idx[: int(ref.nlist.used[0])]
        state["nlist/span"] = ref.nlist.span
        old = Simulation.from_config(
            "sedov", outdir=tmp_path / "old", overrides=over + ["time.stepping=individual"]
        )
        old.load_state_dict(state)
        assert "nlist/idx" in old.state_dict()
        path = old.write_checkpoint(tmp_path / "again.h5")
    back = Simulation.from_checkpoint(path)
    for _ in range(60):
        ref.step(ref.timestep())
        back.step(back.timestep())
    assert back.time == ref.time and back.n_rebuilds == ref.n_rebuilds
    assert ref.n_rebuilds - builds >= simulation.SORT_EVERY  # (a re-sort among them)
    for name in ("x", "v", "u", "h", "rho", "ids"):
        assert np.array_equal(getattr(back.particles, name), getattr(ref.particles, name)), name


@pytest.mark.slow
def test_block_step_state_without_the_div_v_rate_resumes(tmp_path):
    """A block-step state saved before aux/ddivv_eval existed loads with a zero rate (the next
    prediction of h first order) and the run goes on."""
    cfg = _config(tmp_path)
    over = ["time.max_steps=9", "time.stepping=individual"]
    sim = Simulation.from_config(str(cfg), outdir=tmp_path / "a", overrides=over)
    sim.run(quiet=True)
    state = sim.state_dict()
    assert np.any(state.pop("aux/ddivv_eval") != 0.0)
    back = Simulation.from_config(str(cfg), outdir=tmp_path / "b", overrides=over)
    back.load_state_dict(state)
    assert np.array_equal(back.aux["ddivv_eval"], np.zeros(back.particles.n))
    for _ in range(5):
        back.step(back.timestep())
    assert np.all(np.isfinite(back.particles.h))


@pytest.mark.parametrize("stepping", ["global", "individual"])
def test_state_with_lists_of_an_older_layout_resumes(tmp_path, stepping):
    """Neighbour lists saved without the big-particle fields (before they existed) are made
    again at the next step, and the run goes on as the uninterrupted one does."""
    cfg = _config(tmp_path)
    over = ["time.max_steps=6", f"time.stepping={stepping}"]
    sim = Simulation.from_config(str(cfg), outdir=tmp_path / "a", overrides=over)
    sim.run(quiet=True)
    state = sim.state_dict()
    for key in [k for k in state if k.startswith(("nlist/big_", "nlist/cov_"))]:
        del state[key]
    back = Simulation.from_config(str(cfg), outdir=tmp_path / "b", overrides=over)
    back.load_state_dict(state)
    assert back.nlist is None
    for _ in range(4):
        back.step(back.timestep())
        sim.step(sim.timestep())
    assert back.nlist is not None and back.time == sim.time
    for name in ("rho", "u"):
        a = np.sort(getattr(back.particles, name))
        b = np.sort(getattr(sim.particles, name))
        assert np.allclose(a, b, rtol=1e-10, atol=0.0), name


def test_sigint_checkpoints_and_second_signal_stops_at_once(tmp_path, capsys, monkeypatch):
    cfg = _config(tmp_path, every=0)
    out = tmp_path / "out"
    original = Simulation.step

    def step(self, dt):
        original(self, dt)
        if self.step_count == 5:
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(Simulation, "step", step)
    code = main(["run", str(cfg), "--out", str(out), "--quiet"])
    line = _one_line(capsys.readouterr().err)
    assert code == 130 and "SIGINT" in line and "step 5" in line
    assert [p.name for p in list_checkpoints(out)] == [
        "checkpoint_000005.h5",  # at the signal
        "checkpoint_000000.h5",  # with snapshot 0
    ]
    assert load_latest(out).state["step_count"] == 5

    # a second signal during the checkpoint write stops at once and leaves no partial file
    from lucy.io import checkpoint as ckmod

    real = ckmod._as_array
    out2 = tmp_path / "out2"

    def slow(value):  # signal again once the temporary checkpoint file exists
        if list(out2.glob(".checkpoint_*.tmp-*")):
            os.kill(os.getpid(), signal.SIGINT)
        return real(value)

    monkeypatch.setattr(ckmod, "_as_array", slow)
    code = main(["run", str(cfg), "--out", str(out2), "--quiet"])
    err = capsys.readouterr().err
    assert code == 130 and "Traceback" not in err
    assert not list_checkpoints(out2) and not list(out2.glob(".*tmp*"))
    assert (out2 / "snapshot_0000.hdf5").is_file()


def test_wall_clock_checkpoints_keep_the_newest_two(tmp_path):
    cfg = _config(tmp_path, every=0)
    out = tmp_path / "out"
    over = ["output.checkpoint_every=1e-9", "time.max_steps=6"]  # minutes: every step
    Simulation.from_config(str(cfg), outdir=out, overrides=over).run(quiet=True)
    assert [read_step(p) for p in list_checkpoints(out)] == [6, 5]
    # a fresh run in the same directory replaces the old run's checkpoints
    over = ["output.checkpoint_every=0", "time.max_steps=2"]
    Simulation.from_config(str(cfg), outdir=out, overrides=over).run(quiet=True)
    assert [read_step(p) for p in list_checkpoints(out)] == [2, 0]
