"""``lucy plot``: a profile of a snapshot (with the exact solution where the setup has one), or
the conservation of energy and momentum over a run from ``energy.csv``.

    lucy plot output/sod/snapshot_0010.hdf5 x density            # + exact Riemann solution
    lucy plot output/sedov/snapshot_0005.hdf5 r pressure          # + Sedov-Taylor solution
    lucy plot output/sod/energy.csv                                # or: lucy plot output/sod

Axes: x, y, z, r (distance from the box centre), vx, vy, vz, vr (radial velocity), speed,
density, u, pressure, h, alpha, m, or a /PartType0 dataset name. The exact solution is read from
the snapshot's /Parameters (``--exact auto``, the default); ``--exact none`` leaves it out.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from lucy.errors import InputError

#: axis name -> (label, dataset, component); component: None scalar, 0-2 vector component
_FIELDS = {
    "density": ("density $\\rho$", "Density", None),
    "rho": ("density $\\rho$", "Density", None),
    "u": ("internal energy $u$", "InternalEnergy", None),
    "pressure": ("pressure $P$", "Pressure", None),
    "p": ("pressure $P$", "Pressure", None),
    "h": ("smoothing length $h$", "SmoothingLength", None),
    "alpha": ("viscosity $\\alpha$", "Alpha", None),
    "m": ("mass $m$", "Masses", None),
    "x": ("x", "Coordinates", 0),
    "y": ("y", "Coordinates", 1),
    "z": ("z", "Coordinates", 2),
    "vx": ("velocity $v_x$", "Velocities", 0),
    "vy": ("velocity $v_y$", "Velocities", 1),
    "vz": ("velocity $v_z$", "Velocities", 2),
}
#: canonical name of an axis for the exact solutions
_CANON = {"rho": "density", "p": "pressure"}


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", help="a snapshot, an energy.csv, or a run's output directory")
    parser.add_argument("xaxis", nargs="?", help="x axis (default: r for Sedov, else x)")
    parser.add_argument("yaxis", nargs="?", default="density", help="y axis (default density)")
    parser.add_argument(
        "--exact",
        default="auto",
        choices=["auto", "none", "sod", "sedov"],
        help="overlay an exact solution (auto: the snapshot's setup, if it has one)",
    )
    parser.add_argument("--logy", action="store_true", help="logarithmic y axis")
    parser.add_argument("-o", "--output", help="PNG to write")


def column(snap, name: str) -> tuple[np.ndarray, str]:
    """(values, label) of an axis name for a snapshot; InputError for an unknown one."""
    key = name.lower()
    if key in ("r", "vr", "speed"):
        d = snap.dim
        centre = snap.box.lo[:d] + 0.5 * snap.box.size[:d]
        dx = snap.x[:, :d] - centre
        r = np.linalg.norm(dx, axis=1)
        if key == "r":
            return r, "radius r"
        if key == "speed":
            return np.linalg.norm(snap.v, axis=1), "speed |v|"
        vr = np.einsum("ij,ij->i", snap.v[:, :d], dx) / np.maximum(r, 1e-300)
        return vr, "radial velocity $v_r$"
    if key in _FIELDS:
        label, ds, comp = _FIELDS[key]
    elif name in snap.fields:
        label, ds, comp = name, name, None
    else:
        known = ", ".join(sorted(set(_FIELDS) | {"r", "vr", "speed"}))
        raise InputError(f"unknown quantity (choose from {known}, or a dataset)",
                         file=snap.path, key="plot axis", value=name)  # fmt: skip
    if ds not in snap.fields:
        raise InputError("the snapshot has no such dataset", file=snap.path, key=ds, value=name)
    arr = np.asarray(snap.fields[ds], dtype=np.float64)
    return (arr if comp is None else arr[:, comp]), label


def _setup_params(snap, module):
    ic = dict((snap.parameters or {}).get("initial_conditions", {}))
    names = {f.name for f in dataclasses.fields(module.Params)}
    return module.Params(**{k: v for k, v in ic.items() if k in names})


def exact_curve(snap, setup: str, xname: str, yname: str):
    """(xs, ys, selection mask, note) of the exact solution, or None where it does not apply."""
    params = snap.parameters or {}
    gamma = float(params.get("hydro", {}).get("gamma", 5.0 / 3.0))
    x, y = xname.lower(), _CANON.get(yname.lower(), yname.lower())
    if setup == "sod":
        from lucy.analytic import exact_riemann
        from lucy.setups import sod

        p = _setup_params(snap, sod)
        which = {"density": 0, "vx": 1, "pressure": 2, "u": 3}
        if x != "x" or y not in which:
            return None
        xs = np.linspace(0.5 * p.length, 1.5 * p.length, 2000)
        ex = exact_riemann(xs, snap.time, p.rho_l, p.v_l, p.P_l, p.rho_r, p.v_r, p.P_r, gamma,
                           x0=p.length)  # fmt: skip
        return xs, ex[which[y]], sod.tube1(snap.x, p), "tube 1"
    if setup == "sedov":
        from lucy.analytic import sedov_profile
        from lucy.setups import sedov

        p = _setup_params(snap, sedov)
        which = {"density": 0, "vr": 1, "pressure": 2}
        if x != "r" or y not in which or snap.time <= 0.0:
            return None
        rs = np.linspace(0.0, 0.5 * p.size, 1000)
        ex = sedov_profile(rs, snap.time, p.E, p.rho, gamma, snap.dim)
        return rs, ex[which[y]], None, "Sedov-Taylor"
    return None


def _save(fig, path: Path) -> Path:
    from lucy.cli.render import save_atomic

    def save(tmp, fmt):
        fig.savefig(tmp, dpi=120, format=fmt, bbox_inches="tight")

    return save_atomic(save, path)


def _figure(nrows: int = 1, ncols: int = 1, size=(7.0, 4.5)):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def plot_profile(snap, xname, yname, exact="auto", logy=False, output=None) -> Path:
    """A profile of ``yname`` against ``xname`` (PNG), with the exact solution overlaid."""
    setup = (snap.parameters or {}).get("initial_conditions", {}).get("setup")
    xv, xl = column(snap, xname)
    yv, yl = column(snap, yname)
    curve = None
    if exact != "none":
        want = setup if exact == "auto" else exact
        if exact != "auto" and setup != exact:
            raise InputError(f"the snapshot's setup is {setup!r}, not {exact!r}",
                             file=snap.path, key="--exact", value=exact)  # fmt: skip
        if want in ("sod", "sedov"):
            curve = exact_curve(snap, want, xname, yname)
            if curve is None and exact != "auto":
                raise InputError(f"no exact {exact} solution for {yname} against {xname}",
                                 file=snap.path, key="--exact", value=exact)  # fmt: skip
    fig, axes = _figure()
    ax = axes[0, 0]
    sel = slice(None)
    note = ""
    if curve is not None and curve[2] is not None:
        sel = curve[2]
        note = f" ({curve[3]})"
    step = max(1, int(np.size(xv[sel])) // 50000)
    ax.plot(xv[sel][::step], yv[sel][::step], ".", ms=2, color="C0",
            label=f"lucy (N = {snap.n}){note}")  # fmt: skip
    if curve is not None:
        ax.plot(curve[0], curve[1], "-", color="k", lw=1.2, label=f"exact ({curve[3]})")
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    if logy:
        ax.set_yscale("log")
    ax.legend(fontsize=8)
    title = f"{setup or Path(snap.path).name}: t = {snap.time:.4g} (dim = {snap.dim})"
    ax.set_title(title)
    if output is None:
        p = Path(snap.path)
        output = p.with_name(f"{p.stem}_{yname.lower()}_vs_{xname.lower()}.png")
    return _save(fig, Path(output))


def plot_energy(path, output=None) -> tuple[Path, float]:
    """Energies, their relative drift and the momentum change over time from ``energy.csv``.

    Returns (png path, final relative drift of the total energy)."""
    from lucy.io.energy import read_energy_csv

    d = read_energy_csv(path)
    t = d["time"]
    fig, axes = _figure(3, 1, size=(7.0, 8.0))
    ax = axes[0, 0]
    for key, lab in (
        ("e_kin", "kinetic"),
        ("e_therm", "thermal"),
        ("e_pot", "potential"),
        ("e_total", "total"),
    ):
        if key in d:
            ax.plot(t, d[key], label=lab)
    ax.set_ylabel("energy")
    ax.legend(fontsize=8)
    e0 = d["e_total"][0]
    drift = (d["e_total"] - e0) / max(abs(e0), 1e-300)
    axes[1, 0].plot(t, drift, color="C3")
    axes[1, 0].set_ylabel(r"$(E - E_0) / |E_0|$")
    axes[1, 0].axhline(0.0, color="k", lw=0.5)
    for k, key in enumerate(("px", "py", "pz")):
        if key in d:
            axes[2, 0].plot(t, d[key] - d[key][0], label=f"$\\Delta p_{'xyz'[k]}$")
    axes[2, 0].set_ylabel("momentum change")
    axes[2, 0].set_xlabel("time")
    axes[2, 0].legend(fontsize=8)
    axes[0, 0].set_title(f"{path}: conservation ({len(t)} rows)")
    fig.tight_layout()
    out = Path(output) if output else Path(path).with_name("energy.png")
    return _save(fig, out), float(drift[-1])


def run(args) -> int:
    src = Path(args.source)
    if src.is_dir():
        src = src / "energy.csv"
    if src.suffix.lower() == ".csv":
        if args.xaxis is not None:
            raise InputError("an energy log takes no axes", file=str(src), value=args.xaxis)
        out, drift = plot_energy(src, args.output)
        print(f"lucy: energy conservation of {src}: final relative drift {drift:.3e} -> {out}")
        return 0
    from lucy.io import load_snapshot

    snap = load_snapshot(src)
    setup = (snap.parameters or {}).get("initial_conditions", {}).get("setup")
    xname = args.xaxis or ("r" if setup == "sedov" else "x")
    out = plot_profile(snap, xname, args.yaxis, args.exact, args.logy, args.output)
    print(f"lucy: {args.yaxis} against {xname} of {src} -> {out}")
    return 0
