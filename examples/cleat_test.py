"""The fixed-axle cleat test (SAE J2730 style) through RingTire.fmu: the tyre stands on a flat
road under its load (contact = 3, the footprint), the axle is held there, and the road carries a
10 mm high, 20 mm long cleat under it at 20, 40 and 60 km/h. Draws the forces and the moment on
the wheel centre, hub Fx, Fz and My, against the road position (target/cleat/cleat_test.svg,
drawn here without a plotting package) and writes them to target/cleat/cleat_test.csv.

The same runs as `ringtire cleat` (the library): tests/python/test_footprint_fmu.py checks that
they agree to 1e-9. Run, after building the FMU (./scripts/demo or cargo run -p fmu-build --release):
    .venv/bin/python examples/cleat_test.py [--speeds 20,40,60] [--road-file cleat-road.crg]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "target" / "fmu" / "RingTire.fmu"
R = 0.285  # m, the FMU's default free radius
OUTPUTS = ["hubFx", "hubFz", "hubMy", "distance", "contactLength"]


def run(unzip: str, md, speed_kmh: float, road: dict, h: float, duration: float) -> np.ndarray:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="RingTire", instanceName="cleat")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        params = {"contact": 3, "Omega": speed_kmh / 3.6 / R, "maxStep": h, **road}
        for name, value in params.items():
            setter = {"Real": fmu.setReal, "Integer": fmu.setInteger, "String": fmu.setString}[types[name]]
            setter([vr[name]], [value if types[name] != "Integer" else int(value)])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        n = int(round(duration / h))
        out = np.empty((n + 1, len(OUTPUTS)))
        refs = [vr[o] for o in OUTPUTS]
        for k in range(n + 1):
            out[k] = fmu.getReal(refs)
            if k < n:
                fmu.doStep(k * h, h)
        return out
    finally:
        fmu.terminate()
        fmu.freeInstance()


def svg(panels, path: Path) -> None:
    """Panels of (title, unit, [(label, x, y)]) stacked, as an SVG file."""
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
    w, ph, left, top = 760, 220, 70, 30
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{top + len(panels) * (ph + 40)}" '
             'font-family="sans-serif" font-size="12">']
    for i, (title, unit, curves) in enumerate(panels):
        y0 = top + i * (ph + 40)
        xs = np.concatenate([c[1] for c in curves])
        ys = np.concatenate([c[2] for c in curves])
        (xa, xb), (ya, yb) = (xs.min(), xs.max()), (ys.min(), ys.max())
        yb = yb if yb > ya else ya + 1.0
        sx = lambda x: left + (x - xa) / (xb - xa) * (w - left - 20)  # noqa: E731
        sy = lambda y: y0 + ph - (y - ya) / (yb - ya) * ph  # noqa: E731
        parts.append(f'<rect x="{left}" y="{y0}" width="{w - left - 20}" height="{ph}" fill="none" stroke="#888"/>')
        parts.append(f'<text x="{left}" y="{y0 - 8}">{title} ({unit}): {ya:.4g} to {yb:.4g}</text>')
        for j, (label, x, y) in enumerate(curves):
            pts = " ".join(f"{sx(a):.1f},{sy(b):.1f}" for a, b in zip(x, y))
            parts.append(f'<polyline points="{pts}" fill="none" stroke="{colours[j % 4]}" stroke-width="1.2"/>')
            parts.append(f'<text x="{w - 150}" y="{y0 + 16 + 14 * j}" fill="{colours[j % 4]}">{label}</text>')
        parts.append(f'<text x="{left}" y="{y0 + ph + 16}">road position of the wheel centre, m: '
                     f'{xa:.3g} to {xb:.3g}</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts) + "\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speeds", default="20,40,60", help="km/h, comma-separated (20,40,60)")
    ap.add_argument("--road-file", help="a road file instead of the built-in cleat (e.g. cleat-road.crg, "
                    "relative to the FMU's resources/)")
    ap.add_argument("--distance", type=float, default=0.7, help="road travelled, m (0.7)")
    ap.add_argument("--step", type=float, default=1e-4, help="communication step = maxStep, s (1e-4)")
    ap.add_argument("--out", type=Path, default=ROOT / "target" / "cleat")
    args = ap.parse_args()
    if not FMU.is_file():
        print(f"{FMU} not found: build it with `cargo run -p fmu-build --release`", file=sys.stderr)
        return 1
    road = ({"road": 7, "roadFile": args.road_file} if args.road_file else
            {"road": 2, "roadHeight": 0.01, "roadFeatureLength": 0.02, "roadStart": 0.3})
    unzip = extract(str(FMU))
    md = read_model_description(unzip)
    speeds = [float(v) for v in args.speeds.split(",")]
    runs = {v: run(unzip, md, v, road, args.step, args.distance / (v / 3.6)) for v in speeds}
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "cleat_test.csv", "w") as f:
        f.write("speed_kmh,distance_m,hubFx_N,hubFz_N,hubMy_Nm,contactLength_m\n")
        for v, r in runs.items():
            for row in r:
                f.write(f"{v:g},{row[3]:.9e},{row[0]:.9e},{row[1]:.9e},{row[2]:.9e},{row[4]:.9e}\n")
    print(f"{'km/h':>6} {'Fz peak N':>10} {'dFz N':>8} {'Fx min N':>9} {'Fx max N':>9} {'My min N m':>11} {'My max N m':>11}")
    for v, r in runs.items():
        print(f"{v:6g} {r[:, 1].max():10.1f} {r[:, 1].max() - r[0, 1]:8.1f} {r[:, 0].min():9.1f} "
              f"{r[:, 0].max():9.1f} {r[:, 2].min():11.2f} {r[:, 2].max():11.2f}")
    panels = [(name, unit, [(f"{v:g} km/h", r[:, 3], r[:, k]) for v, r in runs.items()])
              for k, name, unit in [(0, "hub Fx", "N"), (1, "hub Fz", "N"), (2, "hub My", "N m")]]
    svg(panels, args.out / "cleat_test.svg")
    print(f"wrote {args.out / 'cleat_test.csv'} and {args.out / 'cleat_test.svg'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
