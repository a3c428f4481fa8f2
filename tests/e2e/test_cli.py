"""The command line: `lucy run`, `lucy examples`, and one-line exit-2 errors for bad input."""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np
import pytest

from lucy.cli import main


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def _assert_one_line_error(code, err, *needles):
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


def _write_config(tmp_path, text, name="run.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD = """
[initial_conditions]
setup = "sod"
n = 64
[hydro]
gamma = 1.4
[time]
t_end = 0.01
[output]
dt = 0.01
"""


def test_examples_lists_builtins(capsys):
    code, out, _ = _run(["examples"], capsys)
    assert code == 0
    for name in ("sod", "sedov", "uniform"):
        assert name in out


def test_run_small_config(tmp_path, capsys):
    cfg = _write_config(tmp_path, GOOD)
    out_dir = tmp_path / "out"
    code, out, err = _run(["run", str(cfg), "--out", str(out_dir), "--quiet"], capsys)
    assert code == 0, err
    assert (out_dir / "snapshot_0000.hdf5").is_file()
    assert (out_dir / "snapshot_0001.hdf5").is_file()
    assert (out_dir / "sod.png").is_file()
    rows = (out_dir / "energy.csv").read_text().splitlines()
    assert rows[0] == "time,step,dt,e_kin,e_therm,e_pot,e_total,px,py,pz"
    assert len(rows) > 3
    assert not list(out_dir.glob(".*tmp*"))  # no temporary files left


def test_set_overrides_and_parameters_recorded(tmp_path, capsys):
    cfg = _write_config(tmp_path, GOOD)
    code, _, err = _run(
        [
            "run",
            str(cfg),
            "--out",
            str(tmp_path / "o"),
            "--quiet",
            "--set",
            "hydro.kernel=quintic",
            "--set",
            "hydro.hfact=1.0",
        ],
        capsys,
    )
    assert code == 0, err
    with h5py.File(tmp_path / "o" / "snapshot_0001.hdf5") as f:
        assert f["Parameters"].attrs["hydro.kernel"] == "quintic"
        assert f["Parameters"].attrs["hydro.hfact"] == 1.0


@pytest.mark.parametrize(
    "text,needles",
    [
        ("[time\nt_end = 1", ["malformed TOML"]),
        (GOOD + "\n[viscosity]\nalpah = 1.0\n", ["[viscosity] alpah", "unknown key"]),
        (GOOD.replace("gamma = 1.4", 'gamma = "1.4"'), ["[hydro] gamma", "'1.4'"]),
        (GOOD.replace("gamma = 1.4", "gamma = true"), ["[hydro] gamma"]),
        (GOOD.replace("gamma = 1.4", "gamma = 0.9"), ["[hydro] gamma", "0.9"]),
        (GOOD.replace("gamma = 1.4", 'kernel = "gauss"'), ["[hydro] kernel", "gauss"]),
        (GOOD.replace('setup = "sod"', 'setup = "sodd"'), ["[initial_conditions] setup", "sodd"]),
        (GOOD.replace("n = 64", "nn = 64"), ["[initial_conditions] nn"]),
        (GOOD.replace("n = 64", "n = -3"), ["[initial_conditions] n", "-3"]),
        (GOOD + "\n[grvity]\nG = 1\n", ["[grvity]", "unknown section"]),
        (GOOD.replace("t_end = 0.01", ""), ["[time] t_end", "required"]),
        (
            GOOD.replace('setup = "sod"', 'setup = "sod"\nfile = "ic.hdf5"'),
            ["[initial_conditions]"],
        ),
    ],
)
def test_bad_config(tmp_path, capsys, text, needles):
    cfg = _write_config(tmp_path, text)
    out_dir = tmp_path / "out"
    code, _, err = _run(["run", str(cfg), "--out", str(out_dir)], capsys)
    _assert_one_line_error(code, err, "run.toml", *needles)
    assert not out_dir.exists()  # nothing written


def test_bad_set_value(tmp_path, capsys):
    cfg = _write_config(tmp_path, GOOD)
    code, _, err = _run(["run", str(cfg), "--set", "time.courant=2"], capsys)
    _assert_one_line_error(code, err, "--set", "[time] courant", "2")
    code, _, err = _run(["run", str(cfg), "--set", "courant"], capsys)
    _assert_one_line_error(code, err, "--set")


def test_missing_config_and_bad_command_line(tmp_path, capsys):
    code, _, err = _run(["run", str(tmp_path / "nope.toml")], capsys)
    _assert_one_line_error(code, err, "nope.toml", "not found")
    code, _, err = _run(["run", "no-such-example"], capsys)
    _assert_one_line_error(code, err, "no-such-example")
    code, _, err = _run(["run", "sod", "--frobnicate"], capsys)
    _assert_one_line_error(code, err, "--frobnicate")


# -- bad initial-condition files --------------------------------------------------------------
def _ic(path, n=8, dim=3, **changes):
    rng = np.random.default_rng(0)
    data = {
        "Coordinates": rng.random((n, 3)),
        "Velocities": np.zeros((n, 3)),
        "Masses": np.full(n, 1.0 / max(n, 1)),
        "InternalEnergy": np.ones(n),
        "SmoothingLength": np.full(n, 0.3),
        "ParticleIDs": np.arange(1, n + 1, dtype=np.uint64),
    }
    header = {
        "Dimension": dim,
        "BoxSize": 1.0,
        "Periodic": np.array([1, 1, 1]),
        "NumPart_ThisFile": np.array([n, 0, 0, 0, 0, 0]),
    }
    for k, v in changes.items():
        if k in header:
            header[k] = v
        elif v is None:
            data.pop(k)
        else:
            data[k] = v
    with h5py.File(path, "w") as f:
        g = f.create_group("Header")
        for k, v in header.items():
            g.attrs[k] = v
        p = f.create_group("PartType0")
        for k, v in data.items():
            p.create_dataset(k, data=v)
    return path


def _ic_config(tmp_path, ic_path):
    return _write_config(
        tmp_path,
        f"""
[initial_conditions]
file = "{ic_path}"
[time]
t_end = 0.01
""",
    )


def _nan_coords():
    x = np.random.default_rng(0).random((8, 3))
    x[5, 1] = np.nan
    return x


@pytest.mark.parametrize(
    "changes,needles",
    [
        ({"Coordinates": _nan_coords()}, ["Coordinates", "5"]),
        ({"Masses": np.array([0.1, 0.1, -0.1, 0.1, 0.1, 0.1, 0.1, 0.1])}, ["Masses", "2"]),
        ({"SmoothingLength": np.array([0.3] * 7 + [-1.0])}, ["SmoothingLength"]),
        ({"Masses": np.full(5, 0.1)}, ["Masses", "5", "8"]),
        ({"Dimension": 4}, ["Dimension", "4"]),
        ({"Coordinates": None}, ["Coordinates"]),
    ],
)
def test_bad_ic_file(tmp_path, capsys, changes, needles):
    ic = _ic(tmp_path / "ic.hdf5", **changes)
    cfg = _ic_config(tmp_path, ic)
    code, _, err = _run(["run", str(cfg), "--out", str(tmp_path / "out")], capsys)
    _assert_one_line_error(code, err, "ic.hdf5", *needles)
    assert not (tmp_path / "out").exists()


def test_zero_particles_and_missing_ic(tmp_path, capsys):
    ic = _ic(tmp_path / "ic.hdf5", n=0, NumPart_ThisFile=np.zeros(6, dtype=int))
    code, _, err = _run(["run", str(_ic_config(tmp_path, ic))], capsys)
    _assert_one_line_error(code, err, "ic.hdf5")
    code, _, err = _run(["run", str(_ic_config(tmp_path, tmp_path / "missing.hdf5"))], capsys)
    _assert_one_line_error(code, err, "missing.hdf5")
    (tmp_path / "junk.hdf5").write_text("not hdf5")
    code, _, err = _run(["run", str(_ic_config(tmp_path, tmp_path / "junk.hdf5"))], capsys)
    _assert_one_line_error(code, err, "junk.hdf5")


def test_good_ic_file_runs(tmp_path, capsys):
    """A valid IC file without h: lucy estimates h and runs (periodic box from the header)."""
    from lucy.setups.lattices import make_lattice

    n = 6**3
    x = make_lattice("cubic", 3, (6, 6, 6), np.ones(3))
    ic = _ic(
        tmp_path / "ic.hdf5",
        n=n,
        Coordinates=x,
        Velocities=np.zeros((n, 3)),
        Masses=np.full(n, 1.0 / n),
        InternalEnergy=np.ones(n),
        SmoothingLength=None,
        ParticleIDs=np.arange(1, n + 1, dtype=np.uint64),
        NumPart_ThisFile=np.array([n, 0, 0, 0, 0, 0]),
    )
    cfg = _ic_config(tmp_path, ic)
    code, _, err = _run(["run", str(cfg), "--out", str(tmp_path / "out"), "--quiet"], capsys)
    assert code == 0, err
    import lucy

    snap = lucy.load_snapshot(tmp_path / "out" / "snapshot_0001.hdf5")
    assert np.allclose(snap.rho, 1.0, rtol=0.02)
    assert np.abs(snap.v).max() < 1e-10  # a lattice at rest stays at rest


@pytest.mark.slow
def test_console_script_end_to_end(tmp_path):
    """`python -m lucy run sod` in a fresh process: snapshots, sod.png, L1 printed."""
    r = subprocess.run(
        [sys.executable, "-m", "lucy", "run", "sod", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert "L1(rho)" in r.stdout
    assert (tmp_path / "sod.png").is_file()
    assert (tmp_path / "snapshot_0010.hdf5").is_file()
