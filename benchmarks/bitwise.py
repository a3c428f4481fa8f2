"""Pure hydrodynamics bit for bit: the final snapshots of four runs, against a reference.

    python benchmarks/bitwise.py --save ref.npz      # with the reference code (e.g. 5cf54a6)
    python benchmarks/bitwise.py --compare ref.npz   # with this code: every array equal?

The runs (the acceptance of the particle-types issue): Sod 1D (the default config), Sedov 3D
16^3 to t = 0.02 with global and with individual steps, Kelvin-Helmholtz 2D 32^2 to t = 0.1
with Cullen-Dehnen + conductivity. Each run is made twice, in processes of their own, and the
second one kept, so that both codes compare numba's cached kernels whatever the state of the
cache before (see ``lucy.jit``: freshly compiled and cached code round differently at ~1e-15,
up to ~1e-10 in the accelerations at the end of the Sod run). Every dataset of /PartType0 of
the last snapshot is compared with ``np.array_equal`` (bit for bit, NaN never expected); exit
code 1 on any difference.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

RUNS = {
    "sod": ("sod", []),
    "sedov-global": (
        "sedov",
        ["initial_conditions.n=16", "time.t_end=0.02", "output.dt=0.01"],
    ),
    "sedov-individual": (
        "sedov",
        [
            "initial_conditions.n=16",
            "time.t_end=0.02",
            "output.dt=0.01",
            "time.stepping=individual",
        ],
    ),
    "kh": (
        "kh",
        [
            "initial_conditions.n=32",
            "time.t_end=0.1",
            "output.dt=0.05",
            "viscosity.switch=cullen-dehnen",
            "conductivity.alpha_u=1.0",
        ],
    ),
}


RUN = """
import sys
import lucy
config, out, *overrides = sys.argv[1:]
sim = lucy.Simulation.from_config(config, overrides=[*overrides, f"output.dir={out}"])
sim.run(progress=False, quiet=True)
"""


def final_arrays(name: str, config: str, overrides: list[str], out: Path) -> dict:
    arrays = {}
    for rep in range(2):
        # each run in a process of its own: the second loads every kernel from numba's cache
        # (which the first filled, if it was empty), whatever state the cache was in before
        d = out / f"{name}-{rep}"
        subprocess.run([sys.executable, "-c", RUN, config, str(d), *overrides], check=True)
    last = sorted(d.glob("snapshot_*.hdf5"))[-1]
    with h5py.File(last, "r") as f:
        for group in f:
            if not group.startswith("PartType"):
                continue
            for key, ds in f[group].items():
                arrays[f"{name}/{group}/{key}"] = ds[()]
        arrays[f"{name}/time"] = np.array(f["Header"].attrs["Time"])
    return arrays


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--save", type=Path)
    g.add_argument("--compare", type=Path)
    ap.add_argument("--only", nargs="*", default=list(RUNS))
    args = ap.parse_args(argv)
    import lucy

    print(f"lucy from {Path(lucy.__file__).parent}")
    arrays = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.only:
            config, overrides = RUNS[name]
            arrays.update(final_arrays(name, config, overrides, Path(tmp)))
    if args.save:
        np.savez(args.save, **arrays)
        print(f"saved {len(arrays)} arrays to {args.save}")
        return 0
    ref = np.load(args.compare)
    bad = 0
    for name in args.only:
        keys = sorted(k for k in ref.files if k.startswith(name + "/"))
        same = [k for k in keys if k in arrays and np.array_equal(ref[k], arrays[k])]
        differ = [k for k in keys if k not in same]
        print(
            f"{name}: {len(same)} of {len(keys)} arrays equal bit for bit"
            + (f"; differ: {', '.join(differ)}" if differ else "")
        )
        for k in differ:
            if k in arrays and ref[k].shape == arrays[k].shape and ref[k].dtype.kind == "f":
                print(f"  {k}: max |diff| {np.max(np.abs(ref[k] - arrays[k])):.3e}")
        bad += len(differ)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
