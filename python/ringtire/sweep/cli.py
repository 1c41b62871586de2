"""``ringtire-sweep``: check a sweep spec, or run it on Dask.

    ringtire-sweep check study.toml
    ringtire-sweep run study.toml --out results/ [--scheduler tcp://host:8786] [--resume]
    ringtire-sweep plot peak.hubFz --out results/ --x tyre.Omega [--by road.road_class] --to peak.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from .spec import SpecError, load


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="ringtire-sweep", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    check = sub.add_parser("check", help="read and check a spec, print its runs' count")
    check.add_argument("spec", type=Path)
    run = sub.add_parser("run", help="run a spec's runs on Dask, the results as Parquet parts in --out")
    run.add_argument("spec", type=Path)
    run.add_argument("--out", type=Path, required=True, help="folder of the results (part-*.parquet)")
    run.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    run.add_argument("--workers", type=int, default=0, help="LocalCluster worker processes (default: cores)")
    run.add_argument("--chunk", type=int, default=0, help="runs per task (default: about 4 tasks per worker)")
    run.add_argument("--resume", action="store_true", help="run only the runs the parts in --out do not hold")
    run.add_argument("--no-reuse", action="store_true",
                     help="create the FMU instances anew for every run (default: reuse them, restore states)")
    run.add_argument("--series", action="store_true",
                     help="also keep every run's time series (the Parquet dataset --out/series, long format)")
    pl = sub.add_parser("plot", help="draw a metric against a factor (lines per level of another)")
    pl.add_argument("metric", help="a metric column, e.g. peak.hubFz or wheel_load_coefficient")
    pl.add_argument("--out", type=Path, required=True, help="the sweep's results folder")
    pl.add_argument("--x", required=True, help="the factor on the x axis, e.g. tyre.Omega")
    pl.add_argument("--by", help="a second factor: one line per level")
    pl.add_argument("--to", type=Path, required=True, help="the picture, .png or .svg")
    args = ap.parse_args(argv)
    if args.command == "plot":
        from .plot import plot

        try:
            plot(args.out, args.metric, args.x, args.to, args.by)
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"{args.to}: {args.metric} against {args.x}" + (f" by {args.by}" if args.by else ""))
        return 0
    try:
        spec = load(args.spec)
    except SpecError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.command == "check":
        print(f"{args.spec}: {len(spec.runs())} runs ({spec.design}), metrics {', '.join(spec.metrics)}")
        return 0
    from .engine import sweep

    try:
        summary = sweep(spec, args.out, scheduler=args.scheduler, resume=args.resume, chunk=args.chunk,
                        workers=args.workers, series=args.series, reuse=not args.no_reuse)
    except (FileExistsError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0 if summary["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
