"""``ringtire-sweep``: check a sweep spec, or run it on Dask.

    ringtire-sweep check study.toml
    ringtire-sweep run study.toml --out results/ [--scheduler tcp://host:8786] [--resume]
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
    args = ap.parse_args(argv)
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
                        workers=args.workers)
    except FileExistsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0 if summary["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
