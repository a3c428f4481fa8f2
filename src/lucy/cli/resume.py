"""``lucy resume DIR``: continue a run from the newest valid checkpoint in DIR.

The config stored in the checkpoint is used (``lucy run CONFIG --resume`` instead checks a
config against it). A truncated or corrupted newest checkpoint is skipped with a warning on
stderr and the previous one used.
"""

from __future__ import annotations

import argparse


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", help="output directory of the run (holds checkpoint_*.h5)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="change a key that does not affect the physics (e.g. time.max_steps=0)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def run(args) -> int:
    from lucy.cli import _run_sim
    from lucy.run.simulation import Simulation

    sim = Simulation.from_checkpoint(args.dir, outdir=args.dir, overrides=args.set)
    return _run_sim(sim, args.quiet)
