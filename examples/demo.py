"""A short demonstration of RingTire.fmu with fmpy: the loaded, rolling tyre hit by a 5 ms
contact-force pulse at its base; prints the stationary state and the wheel-centre response and
writes the time histories to ringtire_demo.csv in the output directory (target/demo by default).

Run with ./scripts/demo (which builds the FMU and the Python environment first); options:
--amplitude N (the pulse's peak force, 1000 N), --stop-time S (0.2 s), --out DIR (target/demo).
"""

import argparse
import pathlib
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[1]
FMU = ROOT / "target" / "fmu" / "RingTire.fmu"


def arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], prog="scripts/demo")
    parser.add_argument("--amplitude", type=float, default=1000.0, metavar="N",
                        help="peak force of the half-sine pulse at the base, N (default 1000)")
    parser.add_argument("--stop-time", type=float, default=0.2, metavar="S",
                        help="end of the simulation, s (default 0.2; the pulse is at 20-25 ms)")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target" / "demo", metavar="DIR",
                        help="directory for ringtire_demo.csv (default target/demo, created if missing)")
    args = parser.parse_args(argv)
    if not (abs(args.amplitude) <= 1e5):
        parser.error(f"--amplitude {args.amplitude} N is outside the allowed range [-1e5, 1e5] N")
    if not (0.05 <= args.stop_time <= 10.0):
        parser.error(f"--stop-time {args.stop_time} s is outside the allowed range [0.05, 10] s")
    return args


def main(argv=None) -> int:
    args = arguments(argv)
    if not FMU.is_file():
        print(f"{FMU} not found: run ./scripts/demo (or cargo run -p fmu-build --release)", file=sys.stderr)
        return 1
    md = read_model_description(str(FMU))
    print(f"{md.modelName} {md.version}: {md.description}")
    print(f"FMI {md.fmiVersion} co-simulation, {len(md.modelVariables)} variables, GUID {md.guid}")

    # A half-sine pulse, 5 ms long, at t = 20 ms, on top of the 2452.5 N load; every other
    # input of the FMU held at zero.
    h = 1e-4
    t = np.arange(0.0, args.stop_time + h / 2, h)
    pulse = np.where((t >= 0.02) & (t <= 0.025), args.amplitude * np.sin(np.pi * (t - 0.02) / 0.005), 0.0)
    names = ["time"] + [v.name for v in md.modelVariables if v.causality == "input"]
    columns = [t] + [pulse if n == "baseFz" else np.zeros_like(t) for n in names[1:]]
    signal = np.array(list(zip(*columns)), dtype=[(n, np.float64) for n in names])
    start = {"alphaM": 10.0, "betaK": 2e-5}  # light damping (the paper's model has none)
    outputs = ["hubFx", "hubFz", "baseU", "baseW", "energy"]
    calculated = ["staticBaseU", "staticHubFz", "verticalStiffness", "longitudinalStiffness", "newtonIterations"]
    res = simulate_fmu(str(FMU), start_time=0.0, stop_time=args.stop_time, step_size=h, output_interval=h,
                       start_values=start, input=signal, output=outputs + calculated)

    load = 2452.5
    print("\nStationary state (paper load case: 2.5 bar, 100 rad/s, 250 kg, 128 nodes)")
    print(f"  base radial displacement  {res['staticBaseU'][0] * 1e3:9.4f} mm")
    print(f"  wheel-centre force        {res['staticHubFz'][0]:9.3f} N (load {load} N)")
    print(f"  contact stiffness         {res['verticalStiffness'][0] / 1e3:9.1f} kN/m vertical, "
          f"{res['longitudinalStiffness'][0] / 1e3:.1f} kN/m longitudinal")
    print(f"  Newton iterations         {res['newtonIterations'][0]}")

    dyn = res["hubFz"] - load
    k = int(np.argmax(np.abs(dyn)))
    print(f"\nResponse to the {args.amplitude:g} N pulse")
    print(f"  peak dynamic wheel-centre force {dyn[k]:+9.2f} N at t = {res['time'][k] * 1e3:.1f} ms")
    print(f"  peak longitudinal force          {np.max(np.abs(res['hubFx'])):9.2f} N (rotation couples x and z)")
    tail = dyn[res["time"] > 0.03]
    spec = np.abs(np.fft.rfft(tail * np.hanning(len(tail))))
    freqs = np.fft.rfftfreq(len(tail), res["time"][1] - res["time"][0])
    band = (freqs > 20) & (freqs < 500)
    peaks = [i for i in np.nonzero(band)[0][1:-1] if spec[i] >= spec[i - 1] and spec[i] >= spec[i + 1]]
    top = sorted(peaks, key=lambda i: -spec[i])[:3]
    print("  ringing at                       " + ", ".join(f"{freqs[i]:.0f} Hz" for i in sorted(top)))
    print(f"  energy left at 0.2 s            {res['energy'][-1]:.3e} J (peak {np.max(res['energy']):.3e} J)")

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "ringtire_demo.csv"
    cols = ["time"] + outputs
    np.savetxt(csv, np.column_stack([res[c] for c in cols]), delimiter=",", header=",".join(cols), comments="")
    print(f"\nTime histories written to {csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
