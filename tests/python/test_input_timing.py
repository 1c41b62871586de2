"""Input timing as FMI 2.0 defines it: the value set before ``fmi2DoStep(t, h)`` is the input at
t; over the step the FMU follows the derivatives a master sets, or its ``inputExtrapolation``.

The reference is the library's own integrator driven by the exact signal at the same step
(``ringtire frf --time-step``: average-acceleration Newmark, the signal's values at every step's
end), so that the integrator's period error cancels and what remains is the FMU's treatment of
the input.  For that rule (one internal step per communication step, h = maxStep) the forcing of
a step enters only through the mean of its end values, (f_n+ + f_{n+1}-) / 2, which gives closed
forms: with the end value p_{n+1} = P(z^-1) x_n of the extrapolation, the FMU's response is the
reference's times R = (1 + P(z^-1)) / (1 + z), z = e^{i omega h}:

- held (P = 1): R = 2 / (1 + z), the sample-and-hold delay (phase -omega h / 2) and the amplitude
  1 / cos(omega h / 2);
- quadratic (P = 1 + nabla + nabla^2, the default): R = 1 + i (omega h)^3 / 2 + ...;
- first derivatives x'_n given, x'' from their change: R = 1 + 5 i (omega h)^3 / 24 + ...
  (exactly: p = 1 + i omega h + i omega h (1 - 1 / z) / 2 for x = e^{i omega t});
  secant slopes (x_{n+1} - x_n) / h: R = 1 exactly (the reference's own interpolation).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from ringtire_fmu import ringtire_json

H = 1e-4  # s: communication step = maxStep
DURATION = 2.0  # s: the slowest excited mode (decay rate betaK omega^2 / 2 >= 5 1/s) settles
FIT = 0.2  # s: the steady state is fitted over the whole periods in the last FIT seconds
DAMPING = {"alphaM": 0.0, "betaK": 3e-5, "maxStep": H}
FREQUENCIES = (50.0, 150.0, 350.0)
HOLD, LINEAR, QUADRATIC = 1, 2, 3


def fit(t: np.ndarray, y: np.ndarray, f: float) -> complex:
    """Complex amplitude A of y ~ Re(A e^{i omega t}) + c over whole periods at the end."""
    w = 2.0 * math.pi * f
    keep = t > t[-1] - math.floor(FIT * f) / f - 1e-9
    basis = np.column_stack([np.cos(w * t[keep]), np.sin(w * t[keep]), np.ones(keep.sum())])
    (a, b, _), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
    return complex(a, -b)


@pytest.fixture(scope="module")
def reference(cli_path):
    """Hub force per unit base force of the library integrator driven by the exact cosine."""
    out = {}
    for f in FREQUENCIES:
        p = ringtire_json("frf", "--f-min", repr(f), "--f-max", repr(f), "--df", "1", "--alpha-m", "0",
                          "--beta-k", repr(DAMPING["betaK"]), "--time-step", repr(H))[0]
        out[f] = p["zz_abs"] * np.exp(1j * math.radians(p["zz_phase_deg"]))
    return out


@pytest.fixture(scope="module")
def frf(cli_path):
    """The frequency-domain response (no integrator error), for the report."""
    out = {}
    for f in FREQUENCIES:
        p = ringtire_json("frf", "--f-min", repr(f), "--f-max", repr(f), "--df", "1", "--alpha-m", "0",
                          "--beta-k", repr(DAMPING["betaK"]))[0]
        out[f] = p["zz_abs"] * np.exp(1j * math.radians(p["zz_phase_deg"]))
    return out


def simulate_values(fmu_path, f: float, extrapolation: int) -> complex:
    """fmpy's simulate_fmu with an input table (values only): the standard master."""
    n = int(round(DURATION / H))
    t = H * np.arange(n + 1)
    signal = np.array(list(zip(t, np.cos(2 * math.pi * f * t))), dtype=[("time", float), ("baseFz", float)])
    r = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=DURATION, step_size=H, output_interval=H,
                     input=signal, start_values={**DAMPING, "inputExtrapolation": extrapolation},
                     output=["hubFz"])
    return fit(r["time"], r["hubFz"], f)


def predicted(f: float, extrapolation: int) -> complex:
    z = np.exp(2j * math.pi * f * H)
    nabla = 1 - 1 / z
    p = {HOLD: 1.0, LINEAR: 1 + nabla, QUADRATIC: 1 + nabla + nabla ** 2}[extrapolation]
    return (1 + p) / (1 + z)


def report(label: str, f: float, ratio: complex, limit_deg: float) -> str:
    return (f"{label} {f:g} Hz: amplitude {100 * (abs(ratio) - 1):+.3f} %, phase "
            f"{math.degrees(np.angle(ratio)):+.3f} deg (limit {limit_deg:.2f} deg)")


@pytest.mark.parametrize("extrapolation", [HOLD, QUADRATIC])
def test_values_only_through_simulate_fmu(fmu_path, reference, frf, extrapolation):
    lines = []
    for f in FREQUENCIES:
        got = simulate_values(fmu_path, f, extrapolation) / reference[f]
        want = predicted(f, extrapolation)
        omega_h = 2 * math.pi * f * H
        limit = math.degrees(omega_h / 2) + 0.5
        lines.append(report(f"inputExtrapolation={extrapolation}", f, got, limit)
                     + f"; closed form {100 * (abs(want) - 1):+.3f} %, {math.degrees(np.angle(want)):+.3f} deg"
                     + f"; vs frf {100 * (abs(got * reference[f] / frf[f]) - 1):+.3f} %, "
                     f"{math.degrees(np.angle(got * reference[f] / frf[f])):+.3f} deg")
        # The closed form, to round-off: measured at most 8.8e-13 (amplitude) and 5.8e-11 deg
        # (phase) over both extrapolations and the three frequencies, the round-off of 2e4
        # steps of the FMU against as many of the reference.  Bounds 5e-12 and 5e-10 deg
        # (6x, 9x: another platform's sin/cos, in the stationary solve and the input samples,
        # changes that round-off).
        assert abs(abs(got) - abs(want)) <= 5e-12, "\n".join(lines)
        assert abs(math.degrees(np.angle(got / want))) <= 5e-10, "\n".join(lines)
        if extrapolation == QUADRATIC:
            # The acceptance criterion of issue 12, not an error estimate: the sample-and-hold
            # allowance omega h / 2 + 0.5 deg (1.4 .. 6.8 deg) and 0.5 %.  Measured phase
            # +0.0009 .. +0.297 deg (the closed form (omega h)^3 / 2, checked tightly above),
            # amplitude +4.9e-7 .. +1.17e-3.
            assert abs(math.degrees(np.angle(got))) <= limit, "\n".join(lines)
            assert abs(abs(got) - 1) <= 0.005, "\n".join(lines)
    print("\n".join(lines))


def run_with_derivatives(fmus, f: float, kind: str) -> complex:
    """A master that sets the value and its first derivative: the true one (-omega sin), or
    the secant to the next communication point."""
    inst = fmus.initialized({k: v for k, v in DAMPING.items()}, name=f"{kind}-{f}")
    s, vr = inst.slave, inst.vr["baseFz"]
    w = 2 * math.pi * f
    n = int(round(DURATION / H))
    t = H * np.arange(n + 1)
    y = np.empty(n + 1)
    for k in range(n + 1):
        s.setReal([vr], [math.cos(w * t[k])])
        y[k] = inst.get("hubFz")
        if k == n:
            break
        d = -w * math.sin(w * t[k]) if kind == "true" else (math.cos(w * t[k + 1]) - math.cos(w * t[k])) / H
        s.setRealInputDerivatives([vr], [1], [d])
        s.doStep(t[k], H)
    inst.free()
    return fit(t, y, f)


@pytest.mark.parametrize("kind", ["true", "secant"])
def test_first_derivatives(fmus, reference, kind):
    lines = []
    for f in FREQUENCIES:
        got = run_with_derivatives(fmus, f, kind) / reference[f]
        omega_h = 2 * math.pi * f * H
        if kind == "true":
            # End value x + x' h + x'' h^2 / 2 with x'' = (x'_n - x'_{n-1}) / h, for x = e^{i w t}.
            z = np.exp(1j * omega_h)
            p = 1 + 1j * omega_h + 0.5j * omega_h * (1 - 1 / z)
            want = (1 + p) / (1 + z)
        else:
            want = 1.0
        lines.append(report(f"{kind} derivatives", f, got, 0.5))
        # The acceptance criterion (0.5 deg, 0.5 %), not an error estimate: measured at most
        # 0.126 deg and 2.9e-4 (true derivatives at 350 Hz; secants: 6e-11 deg, 7e-13).
        assert abs(math.degrees(np.angle(got))) <= 0.5 and abs(abs(got) - 1) <= 0.005, "\n".join(lines)
        # The closed form: measured 8.1e-8 (amplitude) and 4.0e-5 deg (phase) for the true
        # derivatives at 150 Hz, where in 200 of the 2e4 steps the true derivative carries the
        # previous value onto the current one within SECANT_MATCH (1e-6, in
        # src/dynamics/sampled.rs): the FMU takes it for a secant and follows a line (x'' = 0)
        # over the next step.  Round-off elsewhere (at most 1.3e-12 and 6.1e-11 deg).  Bounds
        # 3e-7 and 1.5e-4 deg.
        assert abs(math.degrees(np.angle(got / want))) <= 1.5e-4, "\n".join(lines)
        assert abs(abs(got) - abs(want)) <= 3e-7, "\n".join(lines)
    print("\n".join(lines))


@pytest.mark.parametrize("extrapolation, overshoot, dip", [(HOLD, 0.0, 1.0), (LINEAR, 1.0, 1.0), (QUADRATIC, 2.0, 0.0)])
def test_a_step_in_base_fz_from_simulate_fmu(fmu_path, load, extrapolation, overshoot, dip):
    """The force applied over each step, seen in contactForce = load + baseFz as applied at the
    communication points after each step: held, it never leaves [0, F]; extrapolated, it
    overshoots over the step after the jump by the documented amount (F, 2 F) and reaches F
    again two steps later (quadratic: after a dip to 0 at the end of the second)."""
    step = 100.0
    table = np.array([(0.0, 0.0), (0.01, 0.0), (0.01, step), (0.02, step)],
                     dtype=[("time", float), ("baseFz", float)])
    r = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=0.02, step_size=H, output_interval=H,
                     input=table, start_values={"inputExtrapolation": extrapolation}, output=["contactForce"])
    applied = r["contactForce"] - load
    # Measured: the overshoot 1.2e-14 off (quadratic: its weights see simulate_fmu's step
    # sizes t_{k+1} - t_k, which jitter by ~1e-14 relative), everything else exact; bounds
    # 5e-14 of the step.
    assert np.max(applied) == pytest.approx(step * (1 + overshoot), rel=5e-14)
    first = int(np.argmax(applied > 0.5 * step)) if overshoot == 0 else int(np.argmax(applied > step + 1e-9))
    after = applied[first:]
    assert np.min(after[:2]) == pytest.approx(step * dip, abs=5e-14 * step)
    assert np.all(np.abs(after[2:] - step) <= 5e-14 * step), after[:5]
    assert np.all(np.abs(applied[:first]) <= 5e-14 * step)


def test_hub_force_follows_the_wheel_centre_at_once(fmus, load):
    """hubFz depends on hubZ through the sidewall springs (ModelStructure): right after
    fmi2SetReal(hubZ = d) at a communication point, hubFz changes by -pi R (kR + kTheta) d (the
    linear springs' far ends moved with the ring still; betaK = 0, so that no damper impulse
    moves the ring), hubFx by the same for hubX, and the outputs declared independent of hubZ
    do not change.

    Measured: the changes match -pi R (kR + kTheta) d to 4.4e-16 relative, the others are 0 to
    3e-18 of the load.  Bounds at round-off: 5e-13 relative for the 4.2 N changes (4 ulp of a
    2.5 kN hubFz, 4.5e-13 N each) and 1e-15 of the load (about 5 ulp of it) for the others."""
    inst = fmus.initialized({"alphaM": 10.0, "betaK": 0.0})
    r_, k_r, k_t = (inst.get(n) for n in ("R", "kR", "kTheta"))
    stiffness = math.pi * r_ * (k_r + k_t)
    s = inst.slave
    s.doStep(0.0, H)
    names = ["hubFx", "hubFz", "baseU", "baseW"]
    before = dict(zip(names, inst.get_reals(names)))
    d = 1e-4
    s.setReal([inst.vr["hubZ"]], [d])
    after = dict(zip(names, inst.get_reals(names)))
    assert after["hubFz"] - before["hubFz"] == pytest.approx(-stiffness * d, rel=5e-13)
    assert (after["baseU"], after["baseW"]) == (before["baseU"], before["baseW"])
    assert after["hubFx"] == pytest.approx(before["hubFx"], abs=1e-15 * load)
    s.setReal([inst.vr["hubZ"], inst.vr["hubX"]], [0.0, d])
    again = dict(zip(names, inst.get_reals(names)))
    assert again["hubFz"] == pytest.approx(before["hubFz"], abs=1e-15 * load)
    assert again["hubFx"] - before["hubFx"] == pytest.approx(-stiffness * d, rel=5e-13)


def test_output_derivatives_are_the_trapezoidal_rates(fmus):
    """Newmark's average acceleration moves u by h (v_n + v_{n+1}) / 2 exactly, so the first
    derivatives the FMU gives (of baseU and of hubFz, for a base force drive) average, over each
    step, to the change of the output divided by h, to round-off."""
    inst = fmus.initialized({"alphaM": 10.0, "betaK": 2e-5})
    s = inst.slave
    names = ["baseU", "hubFz"]
    vrs = [inst.vr[n] for n in names]
    w = 2 * math.pi * 120.0
    y, dy = [], []
    for k in range(200):
        t = k * H
        s.setReal([inst.vr["baseFz"]], [100.0 * math.sin(w * t)])
        s.setRealInputDerivatives([inst.vr["baseFz"]], [1], [(100.0 * math.sin(w * (t + H)) - 100.0 * math.sin(w * t)) / H])
        y.append(inst.get_reals(names))
        dy.append(s.getRealOutputDerivatives(vrs, [1, 1]))
        s.doStep(t, H)
    y, dy = np.array(y), np.array(dy)
    secant = np.diff(y, axis=0) / H
    mean = 0.5 * (dy[1:] + dy[:-1])
    scale = np.max(np.abs(dy), axis=0)
    # Measured 3.0e-14 (baseU) and 4.0e-14 (hubFz) of the largest rate: the round-off of the
    # secant (one ulp of hubFz over h is 4.5e-9 N/s); bound 2e-13.
    assert np.all(np.abs(secant - mean) <= 2e-13 * scale), np.max(np.abs(secant - mean) / scale, axis=0)
