"""Co-simulation scenario: the tyre rolling at Omega = 100 rad/s (28.5 m/s) on an ISO 8608
class B random road (fixed seed, faded in over the first 2 m), under a quarter car.

RingTire.fmu (road mode) and QuarterCar.fmu are co-simulated with the fmpy master of
python/ringtire/cosim.py (Jacobi by default); the road samples come from `ringtire road`, the
same realisation as the monolithic reference (`ringtire coupled --road random`). The script
prints the peaks and RMS values next to the monolithic ones and writes the time histories to
target/cosim/random_road.csv.

Run with ./scripts/cosim, or
    .venv/bin/python examples/cosim_random_road.py [--road-class B] [--seed 1] [--duration 2]
"""

import argparse
import sys

import numpy as np

import cosim_example as ex  # the examples' common part

rc = ex.rc


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--road-class", default="B", help="ISO 8608 class A-H (B)")
    ap.add_argument("--seed", type=int, default=1, help="road realisation (1)")


def describe_road(sc: rc.Scenario, run: rc.ScenarioRun) -> str:
    v, road = ex.SPEED, run.road
    return (f"road: ISO 8608 class {sc.road.road_class}, seed {sc.road.seed}, {v * sc.duration:.0f} m at "
            f"{v:.1f} m/s; height RMS {rms(road) * 1e3:.2f} mm, range {road.min() * 1e3:+.2f} .. "
            f"{road.max() * 1e3:+.2f} mm")


def main() -> int:
    args = ex.parse_args(__doc__, add_arguments, duration=2.0, csv_name="random_road.csv")
    ran = ex.run(args, rc.Road("random", road_class=args.road_class, seed=args.seed, fade=2.0), describe_road)
    if ran is None:
        return 1
    sc, run = ran
    hist, ref = run.cosim, run.reference
    for label, unit, a, b in (
        ("RMS hubFz - load", "N", rms(hist.hubFz - sc.load), rms(ref.hubFz - sc.load)),
        ("RMS bodyAcc", "m/s2", rms(hist.bodyAcc), rms(ref.bodyAcc)),
        ("RMS suspension travel", "mm", rms(hist.hubZ - hist.bodyZ) * 1e3, rms(ref.hubZ - ref.bodyZ) * 1e3),
    ):
        print(f"  {label + ' (' + unit + ')':24s} {a:14.4f} {b:12.4f} {(a / b - 1) * 100:+9.3f} %")
    return ex.write_csv(args, run)


if __name__ == "__main__":
    sys.exit(main())
