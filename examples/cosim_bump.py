"""Co-simulation scenario: the tyre rolling at Omega = 100 rad/s (28.5 m/s) over a 10 mm,
0.2 m long (1 - cos) bump, under a quarter car.

RingTire.fmu (road mode) and QuarterCar.fmu are co-simulated with the fmpy master of
python/ringtire_cosim.py (Jacobi by default); the script prints the peaks next to those of the
monolithic reference (`ringtire coupled`, the same system integrated as one), the body and
wheel-hop modes estimated from the free response after the bump next to the eigenvalues, and
writes the time histories to target/cosim/bump.csv.

Run with ./scripts/cosim (which builds the FMUs, the CLI and the Python environment first), or
    .venv/bin/python examples/cosim_bump.py [--height 0.01] [--step 1e-4] [--scheme gauss-seidel] [--derivatives]
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import ringtire_cosim as rc  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--height", type=float, default=0.01, help="bump height, m (0.01)")
    ap.add_argument("--length", type=float, default=0.2, help="bump length, m (0.2)")
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time, s (3)")
    ap.add_argument("--step", type=float, default=1e-4, help="communication step, s (1e-4)")
    ap.add_argument("--scheme", choices=["jacobi", "gauss-seidel"], default="jacobi")
    ap.add_argument("--derivatives", action="store_true",
                    help="also set the input derivatives (road secant, partners' output derivatives)")
    ap.add_argument("--csv", type=Path, default=ROOT / "target" / "cosim" / "bump.csv")
    args = ap.parse_args()

    sc = rc.Scenario(
        road=rc.Road("bump", bump_height=args.height, bump_length=args.length, bump_start=1.0),
        duration=args.duration,
        tyre={"Omega": 100.0},  # the FMU's default light damping of the ring stays on
    )
    try:
        run = rc.run_scenario(sc, args.step, scheme=args.scheme, derivatives=args.derivatives)
    except (rc.MissingArtefactError, rc.CosimError, RuntimeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    road, hist, ref, summary, wall = run.road, run.cosim, run.reference, run.summary, run.wall_s

    v = 100.0 * 0.285
    print(f"RingTire + QuarterCar co-simulation (fmpy, {args.scheme}{', derivatives' if args.derivatives else ''}), h = {args.step:g} s, "
          f"{sc.steps(args.step)} steps in {wall:.2f} s")
    print(f"road: {args.height * 1e3:g} mm x {args.length:g} m bump at 1 m, speed {v:.1f} m/s "
          f"(on the bump {1.0 / v * 1e3:.1f}-{(1.0 + args.length) / v * 1e3:.1f} ms)")
    print(rc.format_summary(hist, ref, sc.load))
    t_free = (1.0 + args.length) / v + 0.008
    if args.duration >= t_free + 2.0:
        print("  modes (matrix pencil of the free response)  co-simulation    eigenvalue")
        for label, est, eig in zip(("body", "wheel hop"), rc.body_and_wheel_hop_modes(hist, t_free),
                                   summary["modes"]):
            print(f"  {label:10s} frequency (Hz)       {est.frequency_hz:16.4f} {eig['frequency_hz']:13.4f}"
                  f"  ({est.frequency_hz / eig['frequency_hz'] - 1:+.3%})")
            print(f"  {label:10s} damping ratio        {est.damping_ratio:16.4f} {eig['damping_ratio']:13.4f}"
                  f"  ({est.damping_ratio / eig['damping_ratio'] - 1:+.2%})")
    path = hist.to_csv(args.csv)
    print(f"time histories ({', '.join(rc.COLUMNS)}) written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
