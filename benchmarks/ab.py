"""Two versions of lucy side by side: runs in worker processes that take turns (lockstep).

    python benchmarks/ab.py --a /path/to/old/src --b src sedov [--n 64] [--t-end 0.1] [--turns 50]
    python benchmarks/ab.py --a /path/to/old/src --b src step [--n 64] [--rounds 8] [--k 3]

Each tree (a ``src`` folder holding ``lucy``; e.g. a ``git worktree`` of an older commit) gets
its own worker processes (PYTHONPATH set to it; each compiles or loads its kernels on a tiny
run first, untimed), so that two codes, which cannot share one
interpreter, still meet the host's slow and fast spells alike (this machine is shared: its speed
drifts by up to 2x over minutes). Only the worker whose turn it is runs; its wall and CPU time
are counted while it has the turn.

``sedov``: the built-in 3D Sedov blast (n^3 particles, to --t-end) with global and with
individual steps (``--stepping``: one of them only) for each tree: four runs taking turns at
--turns marks of simulated time, as ``benchmarks/sedov.py --lockstep`` does for one tree;
prints each run's wall time, steps and energy error, the speed-up of individual over global
steps for each tree, and b / a.

``step``: the 64^3 jittered periodic box of ``benchmarks/throughput.py`` (its ``make_sim``), two
untimed steps, then --rounds rounds of --k steps of each tree in turn: particle-updates/s.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import json, sys, time
import numba
numba.set_num_threads(int(sys.argv[1]))
try:
    from lucy.run.simulation import Simulation
except ImportError:  # (lucy before the particle-types layout)
    from lucy.simulation import Simulation
import lucy
kind = sys.argv[2]
args = json.loads(sys.argv[3])
def warm(config, overrides):
    # the numba compile (or cache load) on a tiny run first, outside the timing
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        w = Simulation.from_config(config, overrides=[*overrides, f"output.dir={tmp}"])
        w.run(progress=False, quiet=True)
if kind == "sedov":
    small = [o for o in args["overrides"] if not o.startswith(("initial_conditions.n=",
             "time.t_end=", "output.dt="))]
    warm("sedov", [*small, "initial_conditions.n=8", "time.t_end=0.01", "output.dt=0.01"])
    sim = Simulation.from_config("sedov", overrides=args["overrides"])
    sim.initialise()
    e0 = sim.energies()["e_total"]
else:
    # benchmarks/throughput.py's make_sim (written out: its import path is the new layout's)
    import tempfile
    import numpy as np
    warm("uniform", ["initial_conditions.dim=3", "initial_conditions.n=12",
                     "initial_conditions.lattice=cubic", "initial_conditions.jitter=0.35",
                     "time.t_end=0.01", "time.max_steps=4"])
    n = args["n"]
    cfg = {
        "initial_conditions": {"setup": "uniform", "dim": 3, "n": n, "lattice": "cubic",
                               "jitter": 0.35, "seed": 1},
        "time": {"t_end": 1.0},
        "output": {"dir": tempfile.mkdtemp(prefix="lucy-bench-")},
    }
    sim = Simulation.from_config(cfg)
    rng = np.random.default_rng(1)
    p = sim.particles
    cs = np.sqrt(5.0 / 3.0 * 2.0 / 3.0 * p.u.mean())
    p.v[:, :3] = 0.3 * cs * rng.normal(size=(p.n, 3))
    sim.initialise()
    for _ in range(2):
        sim.step(sim.timestep())
print(json.dumps({"ready": lucy.__file__}), flush=True)
t_end = sim.config.time.t_end
for line in sys.stdin:
    cmd = json.loads(line)
    w0, c0 = time.perf_counter(), time.process_time()
    if kind == "sedov":
        # the steps of Simulation.run without output: land on t_end exactly
        while sim.time < cmd["t"] * (1 - 1e-12):
            dt = sim.timestep()
            land = sim.time + dt >= t_end * (1 - 1e-12)
            if land:
                dt = t_end - sim.time
            sim.step(dt)
            if land:
                sim.time = float(t_end)
    else:
        for _ in range(cmd["k"]):
            sim.step(sim.timestep())
    out = {"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0,
           "steps": sim.step_count, "time": sim.time, "n": sim.particles.n}
    if kind == "sedov" and sim.time >= t_end * (1 - 1e-12):
        sim._sync_positions() if hasattr(sim, "_sync_positions") else None
        out["energy_error"] = sim.energies()["e_total"] / e0 - 1.0
        out["updates"] = int(sim.particle_updates)
    print(json.dumps(out), flush=True)
"""


class Worker:
    def __init__(self, name: str, tree: Path, threads: int, kind: str, args: dict) -> None:
        env = dict(os.environ, PYTHONPATH=str(tree))
        self.name = name
        self.p = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(threads), kind, json.dumps(args)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        ready = json.loads(self.p.stdout.readline())
        print(f"{name}: lucy from {Path(ready['ready']).parent}", flush=True)
        self.wall = self.cpu = 0.0
        self.last: dict = {}

    def ask(self, cmd: dict) -> dict:
        self.p.stdin.write(json.dumps(cmd) + "\n")
        self.p.stdin.flush()
        out = json.loads(self.p.stdout.readline())
        self.wall += out["wall"]
        self.cpu += out["cpu"]
        self.last = out
        return out

    def close(self) -> None:
        self.p.stdin.close()
        self.p.wait()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a", type=Path, required=True, help="src folder of version a")
    ap.add_argument("--b", type=Path, required=True, help="src folder of version b")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("kind", choices=("sedov", "step"))
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--turns", type=int, default=50)
    ap.add_argument("--stepping", choices=("both", "global", "individual"), default="both")
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--k", type=int, default=3)
    args = ap.parse_args(argv)
    trees = {"a": args.a.resolve(), "b": args.b.resolve()}
    import llvmlite.binding as llvm

    print(f"host CPU {llvm.get_host_cpu_name()}, {args.threads} threads", flush=True)
    if args.kind == "sedov":
        workers = []
        for t in ("a", "b"):
            for stepping in ("global", "individual"):
                if args.stepping not in ("both", stepping):
                    continue
                over = [
                    f"initial_conditions.n={args.n}",
                    f"time.t_end={args.t_end}",
                    f"output.dt={args.t_end}",
                    f"time.stepping={stepping}",
                ]
                workers.append(
                    Worker(f"{t}-{stepping}", trees[t], args.threads, "sedov", {"overrides": over})
                )
        for j in range(1, args.turns + 1):
            for w in workers:
                w.ask({"t": args.t_end * j / args.turns})
        res = {w.name: w for w in workers}
        for w in workers:
            last = w.last
            print(
                f"{w.name:14s} wall {w.wall:8.2f} s  cpu {w.cpu:8.2f} s  steps {last['steps']:5d}"
                f"  updates {last.get('updates', 0):.3e}  energy error "
                f"{last.get('energy_error', float('nan')):+.3e}"
            )
        if args.stepping == "both":
            for t in ("a", "b"):
                s = res[f"{t}-global"].wall / res[f"{t}-individual"].wall
                print(f"{t}: speed-up of individual over global steps {s:.2f}x")
        for stepping in ("global", "individual"):
            if args.stepping not in ("both", stepping):
                continue
            r = res[f"b-{stepping}"].wall / res[f"a-{stepping}"].wall
            print(f"b / a wall, {stepping}: {r:.3f}")
    else:
        workers = [Worker(t, trees[t], args.threads, "step", {"n": args.n}) for t in ("a", "b")]
        for _ in range(args.rounds):
            for w in workers:
                w.ask({"k": args.k})
        for w in workers:
            steps = args.rounds * args.k
            rate = steps * w.last["n"] / w.wall
            print(f"{w.name}: {steps} steps, wall {w.wall:.2f} s, {rate:.3e} particle-updates/s")
        print(f"b / a wall: {workers[1].wall / workers[0].wall:.3f}")
    for w in workers:
        w.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
