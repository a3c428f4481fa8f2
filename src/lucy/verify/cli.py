"""``lucy verify [--quick] [--out DIR] [--only P,...] [--scheme NAME] [--compare-schemes]``

Runs the verification battery and writes ``DIR/report.md`` and ``DIR/report.html``; exit code 0
when every problem passes its bounds, 1 when one fails (or crashes).
"""

from __future__ import annotations

from pathlib import Path

from lucy.errors import InputError


def configure(parser) -> None:
    from lucy.verify.base import SCHEMES
    from lucy.verify.battery import PROBLEMS

    parser.add_argument(
        "--quick",
        action="store_true",
        help="smallest resolutions only (about 5 minutes on 2 cores)",
    )
    parser.add_argument("--out", default="verify-report", help="output directory")
    parser.add_argument(
        "--only", default="", help=f"comma-separated subset of: {', '.join(PROBLEMS)}"
    )
    parser.add_argument(
        "--scheme",
        default="default",
        choices=list(SCHEMES),
        help="dissipation scheme (config overrides) for the battery",
    )
    parser.add_argument(
        "--compare-schemes",
        action="store_true",
        help="also run Sod, Sedov 2D, Gresho and KH with every scheme",
    )


def run(args) -> int:
    from lucy.verify.battery import PROBLEMS, compare_schemes, run_battery
    from lucy.verify.report import write_report

    only = [s.strip() for s in args.only.split(",") if s.strip()]
    for key in only:
        if key not in PROBLEMS:
            raise InputError(
                f"unknown problem (choose from {', '.join(PROBLEMS)})", file="--only", value=key
            )
    level = "quick" if args.quick else "full"
    out = Path(args.out)
    import time

    t0 = time.perf_counter()
    results = run_battery(out, level=level, only=only or None, scheme=args.scheme)
    if args.compare_schemes:
        lines = compare_schemes(out)
        from lucy.verify.base import SCHEME_TEXT

        write_report(
            results,
            out,
            level,
            f"{args.scheme} ({SCHEME_TEXT[args.scheme]})",
            time.perf_counter() - t0,
            comparison=lines,
        )
    npass = sum(r.passed for r in results)
    print(f"lucy verify: {npass} of {len(results)} problems pass; report: {out / 'report.md'}")
    return 0 if npass == len(results) else 1
