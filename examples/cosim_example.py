"""The common part of the co-simulation examples (cosim_bump.py, cosim_random_road.py): the
options, the run of a scenario with the fmpy master of python/ringtire/cosim.py next to the
monolithic reference, the report of the peaks and the CSV of the time histories.

Not a script: the examples import it. They run in .venv, where the package ringtire
(python/ringtire) is installed by scripts/setup-env.sh.
"""

import argparse
import sys
from pathlib import Path
from typing import Callable, Optional, Tuple

from ringtire import cosim as rc

ROOT = Path(__file__).resolve().parents[1]

#: The rotation speed of the tyre in the examples, rad/s.
OMEGA = 100.0
#: The road speed Omega R, m/s (R = 0.285 m, the FMU's default).
SPEED = OMEGA * 0.285


def parse_args(doc: str, add_arguments: Callable[[argparse.ArgumentParser], None], duration: float,
               csv_name: str) -> argparse.Namespace:
    """The command line of an example described by `doc`: its own options (`add_arguments`), then
    the common ones, the simulated time (`duration` s by default), the communication step, the
    co-simulation scheme and the CSV file (target/cosim/`csv_name` by default)."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    add_arguments(ap)
    ap.add_argument("--duration", type=float, default=duration, help=f"simulated time, s ({duration:g})")
    ap.add_argument("--step", type=float, default=1e-4, help="communication step, s (1e-4)")
    ap.add_argument("--scheme", choices=["jacobi", "gauss-seidel"], default="jacobi")
    ap.add_argument("--derivatives", action="store_true",
                    help="also set the input derivatives (road secant, partners' output derivatives)")
    ap.add_argument("--csv", type=Path, default=ROOT / "target" / "cosim" / csv_name)
    return ap.parse_args()


def run(args: argparse.Namespace, road: rc.Road,
        describe_road: Callable[[rc.Scenario, rc.ScenarioRun], str]
        ) -> Optional[Tuple[rc.Scenario, rc.ScenarioRun]]:
    """Co-simulates the tyre at `OMEGA` on `road` under the quarter car with the options `args`
    and prints the run, the road (`describe_road`) and the peaks next to the monolithic ones.
    None, with the error on stderr, if the scenario cannot run."""
    sc = rc.Scenario(
        road=road,
        duration=args.duration,
        tyre={"Omega": OMEGA},  # the FMU's default light damping of the ring stays on
    )
    try:
        result = rc.run_scenario(sc, args.step, scheme=args.scheme, derivatives=args.derivatives)
    except (rc.MissingArtefactError, rc.CosimError, RuntimeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return None
    print(f"RingTire + QuarterCar co-simulation (fmpy, {args.scheme}{', derivatives' if args.derivatives else ''}), h = {args.step:g} s, "
          f"{sc.steps(args.step)} steps in {result.wall_s:.2f} s")
    print(describe_road(sc, result))
    print(rc.format_summary(result.cosim, result.reference, sc.load))
    return sc, result


def write_csv(args: argparse.Namespace, result: rc.ScenarioRun) -> int:
    """Writes the co-simulated time histories to `args.csv` and says so; the exit status 0."""
    path = result.cosim.to_csv(args.csv)
    print(f"time histories ({', '.join(rc.COLUMNS)}) written to {path}")
    return 0
