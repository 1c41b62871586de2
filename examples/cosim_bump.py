"""Co-simulation scenario: the tyre rolling at Omega = 100 rad/s (28.5 m/s) over a 10 mm,
0.2 m long (1 - cos) bump, under a quarter car.

RingTire.fmu (road mode) and QuarterCar.fmu are co-simulated with the fmpy master of
python/ringtire/cosim.py (Jacobi by default); the script prints the peaks next to those of the
monolithic reference (`ringtire coupled`, the same system integrated as one), the body and
wheel-hop modes estimated from the free response after the bump next to the eigenvalues, and
writes the time histories to target/cosim/bump.csv.

Run with ./scripts/cosim (which builds the FMUs, the CLI and the Python environment first), or
    .venv/bin/python examples/cosim_bump.py [--height 0.01] [--step 1e-4] [--scheme gauss-seidel] [--derivatives]
"""

import argparse
import sys

import cosim_example as ex  # the examples' common part

rc = ex.rc


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--height", type=float, default=0.01, help="bump height, m (0.01)")
    ap.add_argument("--length", type=float, default=0.2, help="bump length, m (0.2)")


def main() -> int:
    args = ex.parse_args(__doc__, add_arguments, duration=3.0, csv_name="bump.csv")
    v = ex.SPEED

    def describe_road(sc: rc.Scenario, run: rc.ScenarioRun) -> str:
        return (f"road: {args.height * 1e3:g} mm x {args.length:g} m bump at 1 m, speed {v:.1f} m/s "
                f"(on the bump {1.0 / v * 1e3:.1f}-{(1.0 + args.length) / v * 1e3:.1f} ms)")

    road = rc.Road("bump", bump_height=args.height, bump_length=args.length, bump_start=1.0)
    ran = ex.run(args, road, describe_road)
    if ran is None:
        return 1
    _, run = ran
    t_free = (1.0 + args.length) / v + 0.008
    if args.duration >= t_free + 2.0:
        print("  modes (matrix pencil of the free response)  co-simulation    eigenvalue")
        for label, est, eig in zip(("body", "wheel hop"), rc.body_and_wheel_hop_modes(run.cosim, t_free),
                                   run.summary["modes"]):
            print(f"  {label:10s} frequency (Hz)       {est.frequency_hz:16.4f} {eig['frequency_hz']:13.4f}"
                  f"  ({est.frequency_hz / eig['frequency_hz'] - 1:+.3%})")
            print(f"  {label:10s} damping ratio        {est.damping_ratio:16.4f} {eig['damping_ratio']:13.4f}"
                  f"  ({est.damping_ratio / eig['damping_ratio'] - 1:+.2%})")
    return ex.write_csv(args, run)


if __name__ == "__main__":
    sys.exit(main())
