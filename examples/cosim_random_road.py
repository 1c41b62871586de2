"""Co-simulation scenario: the tyre rolling at Omega = 100 rad/s (28.5 m/s) on an ISO 8608
class B random road (fixed seed, faded in over the first 2 m), under a quarter car.

RingTire.fmu (road mode) and QuarterCar.fmu are co-simulated with the fmpy master of
python/ringtire_cosim.py (Jacobi by default); the road samples come from `ringtire road`, the
same realisation as the monolithic reference (`ringtire coupled --road random`). The script
prints the peaks and RMS values next to the monolithic ones and writes the time histories to
target/cosim/random_road.csv.

Run with ./scripts/cosim, or
    .venv/bin/python examples/cosim_random_road.py [--road-class B] [--seed 1] [--duration 2]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import ringtire_cosim as rc  # noqa: E402


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--road-class", default="B", help="ISO 8608 class A-H (B)")
    ap.add_argument("--seed", type=int, default=1, help="road realisation (1)")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated time, s (2)")
    ap.add_argument("--step", type=float, default=1e-4, help="communication step, s (1e-4)")
    ap.add_argument("--scheme", choices=["jacobi", "gauss-seidel"], default="jacobi")
    ap.add_argument("--derivatives", action="store_true",
                    help="also set the input derivatives (road secant, partners' output derivatives)")
    ap.add_argument("--csv", type=Path, default=ROOT / "target" / "cosim" / "random_road.csv")
    args = ap.parse_args()

    sc = rc.Scenario(
        road=rc.Road("random", road_class=args.road_class, seed=args.seed, fade=2.0),
        duration=args.duration,
        tyre={"Omega": 100.0},  # the FMU's default light damping of the ring stays on
    )
    try:
        run = rc.run_scenario(sc, args.step, scheme=args.scheme, derivatives=args.derivatives)
    except (rc.MissingArtefactError, rc.CosimError, RuntimeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    road, hist, ref, wall = run.road, run.cosim, run.reference, run.wall_s

    v = 100.0 * 0.285
    print(f"RingTire + QuarterCar co-simulation (fmpy, {args.scheme}{', derivatives' if args.derivatives else ''}), h = {args.step:g} s, "
          f"{sc.steps(args.step)} steps in {wall:.2f} s")
    print(f"road: ISO 8608 class {sc.road.road_class}, seed {sc.road.seed}, {v * args.duration:.0f} m at "
          f"{v:.1f} m/s; height RMS {rms(road) * 1e3:.2f} mm, range {road.min() * 1e3:+.2f} .. "
          f"{road.max() * 1e3:+.2f} mm")
    print(rc.format_summary(hist, ref, sc.load))
    for label, unit, a, b in (
        ("RMS hubFz - load", "N", rms(hist.hubFz - sc.load), rms(ref.hubFz - sc.load)),
        ("RMS bodyAcc", "m/s2", rms(hist.bodyAcc), rms(ref.bodyAcc)),
        ("RMS suspension travel", "mm", rms(hist.hubZ - hist.bodyZ) * 1e3, rms(ref.hubZ - ref.bodyZ) * 1e3),
    ):
        print(f"  {label + ' (' + unit + ')':24s} {a:14.4f} {b:12.4f} {(a / b - 1) * 100:+9.3f} %")
    path = hist.to_csv(args.csv)
    print(f"time histories ({', '.join(rc.COLUMNS)}) written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
