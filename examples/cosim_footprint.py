"""RingTire (the footprint contact, contact = 3) under QuarterCar over the sample roads shipped
in RingTire.fmu's resources/: the cleat road (10 x 20 mm cleats at 2 m and 7 m) or the ISO 8608
class B road, co-simulated by the fmpy master of python/ringtire/cosim.py (Jacobi), the tyre
reading the road file itself; then the same with the road fed by the master (road = 8): the
master reads the OpenCRG file with pyopencrg (an independent reader) and answers the tyre's one
height query per step at roadQueryX ahead. Prints the peaks of hubFz and bodyAcc of both, at two
communication steps, next to the monolithic reference (`ringtire coupled --footprint-road`, the
same system integrated as one).

Run, after building the FMUs (./scripts/demo or cargo run -p fmu-build --release):
    .venv/bin/python examples/cosim_footprint.py [--road cleat-road.crg] [--speed 40] [--steps 1e-4,5e-5]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import pyopencrg
from fmpy import extract

from ringtire import cosim as rc

ROOT = Path(__file__).resolve().parents[1]

R = 0.285  # m


def fed_road(scenario: rc.Scenario, step: float, path: Path, query_x: float, speed: float) -> np.ndarray:
    """The master's answers: the road file's height (pyopencrg, averaged over the tyre's 0.085 m
    width as the FMU does) at distance + roadQueryX at every communication point."""
    road = pyopencrg.read(str(path))
    band = np.linspace(-0.0425, 0.0425, 3)
    s = speed * step * np.arange(scenario.steps(step) + 1) + query_x
    z = np.array([np.mean(road.uv_to_z(np.full(3, min(x, road.u[-1])), band)) for x in s])
    return z


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--road", default="cleat-road.crg", help="cleat-road.crg or iso8608-class-b.crg")
    ap.add_argument("--speed", type=float, default=40.0, help="km/h (40)")
    ap.add_argument("--duration", type=float, default=1.0, help="s (1.0)")
    ap.add_argument("--steps", default="1e-4,5e-5", help="communication steps, s (1e-4,5e-5)")
    args = ap.parse_args()
    v = args.speed / 3.6
    crg_path = Path(extract(str(rc.RINGTIRE_FMU))) / "resources" / args.road
    tyre = {"contact": 3, "Omega": v / R, "road": 7, "roadFile": args.road}
    file_road = rc.Scenario(road=rc.Road("flat"), duration=args.duration, tyre=tyre)
    fed = file_road.with_(tyre={**tyre, "road": 8, "roadHeight": 0.02})
    # The monolithic reference reads the same file (an absolute path for the command line).
    reference = file_road.with_(tyre={**tyre, "roadFile": str(crg_path)})
    print(f"{args.road} at {args.speed:g} km/h, {args.duration:g} s, RingTire (footprint) + QuarterCar, fmpy Jacobi")
    print(f"{'h s':>8} {'road':>12} {'peak hubFz N':>13} {'min hubFz N':>12} {'peak |bodyAcc| m/s2':>20}")
    for h in (float(x) for x in args.steps.split(",")):
        n = file_road.steps(h)
        a = rc.run_fmpy(file_road, h, road=np.zeros(n + 1))
        # roadQueryX for these parameters: from the FMU, read once in initialisation.
        model = rc.load_fmu(rc.RINGTIRE_FMU)
        slave = rc._Slave(model, "query")
        try:
            slave.initialize(fed.tyre_parameters())
            query_x = slave.slave.getReal(slave.vrs(["roadQueryX"]))[0]
        finally:
            slave.close()
        b = rc.run_fmpy(fed, h, road=fed_road(fed, h, crg_path, query_x, v))
        mono, _ = rc.monolithic(reference, h)
        for label, hist in (("file", a), ("master-fed", b), ("monolithic", mono)):
            print(f"{h:8.0e} {label:>12} {hist.hubFz.max():13.1f} {hist.hubFz.min():12.1f} "
                  f"{np.max(np.abs(hist.bodyAcc)):20.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
