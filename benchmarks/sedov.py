"""3D Sedov-Taylor blast: global against individual (block) timesteps.

    python benchmarks/sedov.py [--n 64] [--t-end 0.1] [--threads 2] [--events] [--repeat K]
                               [--stepping both|global|individual]

Runs the built-in ``sedov`` problem (gamma = 5/3, E = 1, rho = 1, hcp lattice of ~n^3 particles)
to t_end twice, with ``time.stepping = "global"`` and ``"individual"``, and prints for each the
wall and CPU time, steps, particle-updates (single-particle density + force evaluations), the
updates per second, and the shock-radius error against Sedov-Taylor (``lucy.verify.sedov``:
R_fit, the kernel-smoothed self-similar profile fitted to the particles; R_mass, the radius of
the shocked mass; also the peak- and half-height radii) and the total-energy error. The numba
compile is done on a tiny run first. ``--events``: the block events of the individual run by
their number of active particles (events, updates, wall time, time per update, list builds).
``--repeat K``: K runs of each, interleaved, and the median wall and CPU times (this machine is
shared: its speed drifts by 10-20% between runs).

``--lockstep K``: each pair's two runs side by side in two threads of this process, taking
turns: a run advances until its simulated time reaches the next of K marks (t_end j / K), then
waits for the other, and its wall and CPU time are counted only while it has the turn (its own
steps, snapshots and checkpoints: set-up and the shock-radius fit excluded, as in the runs one
after the other). Both runs then cross every stage of the blast within seconds of each other,
so that the host's slow and fast spells (up to 2x over minutes here) hit both alike: run one
after the other, the global run (minutes) and the individual one (under a minute) meet
different spells, and the speed-ups of three pairs spread by 14-47% (2026-12-21/22: 3.61-5.32,
3.99-5.15, 4.55-5.19 in three sets; in lockstep 4.45-4.64 and 4.45-5.15).

``--processes`` (with ``--lockstep``): each run in a worker process of its own instead, as a
run alone is. In one process libgomp counts the threads of both OpenMP teams, finds more of
them than CPUs and throttles its spin-wait, so that a parallel region that follows some serial
work waits for a futex wake-up (``benchmarks/omp_regions.py``: ~40 us a region against ~3 us
with one team, on this 2-core host); the block-step run has the more such regions. Measured
2026-12-24 15:09-15:19 UTC (64^3, the same code): 4.73, 4.74, 4.80x in worker processes, 4.63x
in one process next (the individual run 19.9 s in both, the global one 95.6 s against 92.0 s).
A whole block-step run alone is not measurably slowed by an idle second team
(``omp_regions.py --sedov 64``, 2026-12-24: medians 29.8 s with one team, 26.8 s with two; the
runs 22.6-47.5 s on this host).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

#: the classes of --events: block events with active particles in [lo, hi)
EVENT_BINS = (0, 1000, 5000, 20000, 65000, 10**12)


class Lockstep:
    """Runs in threads of one process taking turns at marks of simulated time (``--lockstep``);
    each one's wall and CPU time counted while it has the turn."""

    def __init__(self, names: tuple[str, ...], t_end: float, turns: int) -> None:
        self.cond = threading.Condition()
        self.names = names
        self.turn = names[0]
        self.done: set[str] = set()
        self.dt = t_end / turns
        self.mark = dict.fromkeys(names, self.dt)
        self.wall = dict.fromkeys(names, 0.0)
        self.cpu = dict.fromkeys(names, 0.0)
        self._t0 = (0.0, 0.0)

    def acquire(self, name: str) -> None:
        with self.cond:
            self.cond.wait_for(lambda: self.turn == name)
        self._t0 = (time.perf_counter(), time.process_time())

    def pause(self, name: str) -> None:
        # stop counting (still holding the turn)
        self.wall[name] += time.perf_counter() - self._t0[0]
        self.cpu[name] += time.process_time() - self._t0[1]

    def release(self, name: str, finished: bool = False) -> None:
        # (after pause)
        with self.cond:
            if finished:
                self.done.add(name)
            others = [k for k in self.names if k != name and k not in self.done]
            self.turn = others[0] if others else name
            self.cond.notify_all()

    def before_step(self, name: str, t: float) -> None:
        # at a mark: the turn to the other run (while it has not finished)
        if t < self.mark[name] * (1.0 - 1e-12):
            return
        while self.mark[name] <= t * (1.0 + 1e-12):
            self.mark[name] += self.dt
        if len(self.done) + 1 < len(self.names):
            self.pause(name)
            self.release(name)
            self.acquire(name)


def run(
    n: int, t_end: float, stepping: str, events: bool = False, lock: Lockstep | None = None
) -> dict:
    from lucy.run.simulation import Simulation
    from lucy.setups import sedov
    from lucy.verify.sedov import measure

    if lock is not None:
        lock.acquire(stepping)
    out = tempfile.mkdtemp(prefix="lucy-sedov-")
    sim = Simulation.from_config(
        "sedov",
        overrides=[
            f"initial_conditions.n={n}",
            f"time.t_end={t_end}",
            f"output.dt={t_end}",
            f"time.stepping={stepping}",
        ],
        outdir=out,
    )
    log = []
    if events and stepping == "individual":
        block_event = sim.integrator.event

        def timed(s) -> None:
            t, nb = time.perf_counter(), s.n_rebuilds
            block_event(s)
            log.append((len(s.active), time.perf_counter() - t, s.n_rebuilds - nb))

        sim.integrator.event = timed
    if lock is not None:
        step = sim.step

        def stepped(dt: float) -> None:
            lock.before_step(stepping, sim.time)
            step(dt)

        sim.step = stepped
        lock.acquire(stepping)  # (the clock from here: the set-up not counted)
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        summary = sim.run(progress=False, quiet=True)
    finally:
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        if lock is not None:
            lock.pause(stepping)
            wall, cpu = lock.wall[stepping], lock.cpu[stepping]
        # (the snapshots and checkpoints of a 64^3 run take ~0.6 GB)
        shutil.rmtree(out, ignore_errors=True)
    p = sim.particles
    try:
        m = measure(
            sim, sedov.Params(**sim.config.initial_conditions.params), 3, sim.config.hydro.kernel
        )
    finally:
        if lock is not None:
            lock.release(stepping, finished=True)
    return {
        "stepping": stepping,
        "N": p.n,
        "wall": wall,
        "cpu": cpu,
        "steps": sim.step_count,
        "updates": sim.particle_updates,
        "rebuilds": sim.n_rebuilds,
        "woken": sim.n_woken,
        "dE": summary["energy_drift"],
        **{k.replace("err_", "R_"): v for k, v in m.items() if k.startswith("err_")},
        "events": log,
    }


class PipeTurns:
    """``Lockstep`` for a run in a worker process (``--processes``): the parent gives the turn by
    a line on stdin; the run gives it back at each mark by a line on stdout."""

    def __init__(self, name: str, t_end: float, turns: int) -> None:
        self.dt = t_end / turns
        self.mark = self.dt
        self.wall = {name: 0.0}
        self.cpu = {name: 0.0}
        self.holding = False
        self._t0 = (0.0, 0.0)

    def acquire(self, name: str) -> None:
        if not self.holding:
            sys.stdin.readline()
            self.holding = True
        self._t0 = (time.perf_counter(), time.process_time())

    def pause(self, name: str) -> None:
        self.wall[name] += time.perf_counter() - self._t0[0]
        self.cpu[name] += time.process_time() - self._t0[1]

    def release(self, name: str, finished: bool = False) -> None:
        if self.holding and not finished:
            print(json.dumps({"turn": name}), flush=True)
            self.holding = False

    def before_step(self, name: str, t: float) -> None:
        if t < self.mark * (1.0 - 1e-12):
            return
        while self.mark <= t * (1.0 + 1e-12):
            self.mark += self.dt
        self.pause(name)
        self.release(name)
        self.acquire(name)


def worker(args) -> None:
    """One run of a process-lockstep pair (``--worker KIND``): compiled, then ready; the run
    takes its turns from the parent; its result last, as JSON."""
    import numba

    numba.set_num_threads(args.threads)
    run(8, 0.01, args.worker)  # compile
    print(json.dumps({"ready": args.worker}), flush=True)
    lock = PipeTurns(args.worker, args.t_end, args.lockstep)
    res = run(args.n, args.t_end, args.worker, args.events, lock)
    print(json.dumps({"result": res}), flush=True)


def pair_processes(args, kinds: tuple[str, ...]) -> list[dict]:
    """The runs of ``kinds`` side by side, each in a worker process, taking turns in that
    order (``--processes``)."""
    procs = {}
    for k in kinds:
        cmd = [sys.executable, __file__, "--worker", k, "--n", str(args.n), "--t-end"]
        cmd += [str(args.t_end), "--threads", str(args.threads), "--lockstep", str(args.lockstep)]
        cmd += ["--events"] if args.events else []
        procs[k] = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        json.loads(procs[k].stdout.readline())  # (ready)
    res: dict[str, dict] = {}
    while len(res) < len(kinds):
        for k in kinds:
            if k in res:
                continue
            procs[k].stdin.write("go\n")
            procs[k].stdin.flush()
            line = procs[k].stdout.readline()
            if not line:
                raise RuntimeError(f"the {k} run's worker ended without its result")
            msg = json.loads(line)
            if "result" in msg:
                res[k] = msg["result"]
                procs[k].wait()
    return [res[k] for k in kinds]


def pair(n: int, t_end: float, kinds: tuple[str, ...], events: bool, turns: int) -> list[dict]:
    """The runs of ``kinds`` side by side in threads of this process (``Lockstep``), in that
    order."""
    lock = Lockstep(kinds, t_end, turns)
    res: dict[str, dict] = {}
    err: list[BaseException] = []

    def work(kind: str) -> None:
        try:
            res[kind] = run(n, t_end, kind, events, lock)
        except BaseException as exc:  # (re-raised below; the other run finishes alone)
            err.append(exc)
            lock.release(kind, finished=True)

    threads = [threading.Thread(target=work, args=(k,)) for k in kinds]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if err:
        raise err[0]
    return [res[k] for k in kinds]


def print_events(log: list) -> None:
    """Block events by active count: where the time of a block-step run goes."""
    print("  active particles   events   updates   wall (s)   us/update   with a list build")
    for lo, hi in zip(EVENT_BINS[:-1], EVENT_BINS[1:], strict=True):
        rows = [e for e in log if lo <= e[0] < hi]
        upd = sum(e[0] for e in rows)
        wall = sum(e[1] for e in rows)
        label = f"[{lo}, {hi})" if hi < EVENT_BINS[-1] else f">= {lo}"
        print(
            f"  {label:>16s} {len(rows):8d} {upd:9.3g} {wall:10.2f} "
            f"{1e6 * wall / max(upd, 1):11.2f} {sum(e[2] > 0 for e in rows):19d}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--events", action="store_true", help="time the individual run's events")
    ap.add_argument(
        "--repeat", type=int, default=1, help="runs of each, interleaved (the median is reported)"
    )
    ap.add_argument("--stepping", choices=("both", "global", "individual"), default="both")
    ap.add_argument(
        "--lockstep",
        type=int,
        default=0,
        metavar="K",
        help="each pair's runs side by side, taking turns at K marks of simulated time",
    )
    ap.add_argument(
        "--processes", action="store_true", help="--lockstep with each run in a worker process"
    )
    ap.add_argument("--worker", choices=("global", "individual"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args)
        return
    import numba

    import lucy

    numba.set_num_threads(args.threads)
    run(8, 0.01, "global")  # compile
    run(8, 0.01, "individual")
    print(
        f"lucy {lucy.__version__}, numba {numba.__version__}, {numba.get_num_threads()} "
        f"threads; 3D Sedov n = {args.n}, t_end = {args.t_end}"
    )
    kinds = ("global", "individual") if args.stepping == "both" else (args.stepping,)
    if args.lockstep and len(kinds) == 2:
        where = "worker processes" if args.processes else "threads of this process"
        print(
            f"lockstep: the two runs of each pair taking turns at {args.lockstep} marks, in {where}"
        )
        if args.processes:
            runs = [pair_processes(args, kinds) for _ in range(args.repeat)]
        else:
            runs = [
                pair(args.n, args.t_end, kinds, args.events, args.lockstep)
                for _ in range(args.repeat)
            ]
    else:
        # interleaved (g, i, g, i, ...): a shared machine's drifts hit both alike
        runs = [
            [run(args.n, args.t_end, s, args.events) for s in kinds] for _ in range(args.repeat)
        ]
    rows = []
    for j, kind in enumerate(kinds):
        each = sorted((r[j] for r in runs), key=lambda r: r["wall"])
        med = dict(each[len(each) // 2])
        if len(each) > 1:
            print(f"{kind:>10s}: walls " + ", ".join(f"{r['wall']:.1f}" for r in each) + " s")
            med["wall"] = float(np.median([r["wall"] for r in each]))
            med["cpu"] = float(np.median([r["cpu"] for r in each]))
        rows.append(med)
    for r in rows:
        errs = ", ".join(f"{k} {100 * r[k]:+.2f}%" for k in r if k.startswith("R_"))
        print(
            f"{r['stepping']:>10s}: N = {r['N']}, {r['steps']} steps, wall {r['wall']:.1f} s, "
            f"CPU {r['cpu']:.1f} s, {r['updates']:.3g} particle-updates "
            f"({r['updates'] / r['wall']:.3g}/s), {r['rebuilds']} list builds, "
            f"{r['woken']} woken; shock radius: {errs}; energy error {r['dE']:+.2e}"
        )
    if args.events and kinds[-1] == "individual":
        print_events(rows[-1]["events"])
    if len(rows) < 2:
        return
    g, i = rows
    print(
        f"individual / global: wall time x{i['wall'] / g['wall']:.3f} "
        f"(speed-up {g['wall'] / i['wall']:.2f}), updates x{i['updates'] / g['updates']:.3f}"
    )
    if len(runs) > 1:
        # each pair ran back to back: its ratio is the least touched by the machine's drifts
        pairs = sorted(r[0]["wall"] / r[1]["wall"] for r in runs)
        print(
            "speed-up of each interleaved pair: "
            + ", ".join(f"{x:.2f}" for x in pairs)
            + f" (median {float(np.median(pairs)):.2f})"
        )


if __name__ == "__main__":
    main()
