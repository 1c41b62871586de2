"""The hub force for a 20 Hz base-force sine does not depend on the communication step.

baseFz(t) = A sin(2 pi f t) with A = 100 N, f = 20 Hz, light damping, run for 0.5 s with
communication steps h = 1e-4 s and h = 1e-3 s; maxStep stays at its default 1e-4 s, so the
1e-3 s steps are split into 10 internal steps over which the FMU interpolates the input
linearly.

The master (``run_inputs``) sets the value s(t) before ``doStep(t, h)`` and the secant
(s(t + h) - s(t)) / h as its derivative, so the FMU follows the sine linearly between
communication points at either step; values-only masters and their phase are the subject of
``test_input_timing.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringtire_fmu import ALPHA_M, BETA_K, DAMPING, fit_sine, ringtire_frf, run_inputs

AMPLITUDE = 100.0  # N
FREQUENCY = 20.0  # Hz
DURATION = 0.5  # s
FINE, COARSE = 1e-4, 1e-3  # s
RATIO = int(round(COARSE / FINE))
# Start-up: the sine starts with a slope, which excites the 241 Hz mode (decay time constant
# ~36 ms) and the other modes (decay rates >= alphaM/2 = 5 1/s, but barely excited); the
# residual about the steady sine is ~0.45 N at 0.1 s, 0.03 N at 0.2 s and 2e-3 N at 0.3 s.
STARTUP = 0.1  # s, for the point-by-point comparison (which compares two transients alike)
STEADY_FROM = 0.3  # s, for the steady-state fit (4 whole periods from 0.3 to 0.5 s)


def interpolation_loss(h: float) -> float:
    """Relative loss of the mean over a step of a sine of FREQUENCY interpolated linearly
    between points h apart: (2 pi f h)^2 / 12 (1.3e-3 for h = 1e-3 s at 20 Hz)."""
    return (2.0 * math.pi * FREQUENCY * h) ** 2 / 12.0


def signal(t: float) -> float:
    return AMPLITUDE * math.sin(2.0 * math.pi * FREQUENCY * t)


@pytest.fixture(scope="module")
def runs(module_fmus, load):
    out = {}
    for h in (FINE, COARSE):
        inst = module_fmus.initialized(DAMPING, name=f"h={h}")
        assert inst.get("maxStep") == 1e-4  # the default internal step in both runs
        t, y = run_inputs(inst, h, int(round(DURATION / h)), {"baseFz": signal}, ["hubFz"])
        out[h] = (t, y[:, 0] - load)
    return out


@pytest.fixture(scope="module")
def frf_20hz(cli_path):
    point = ringtire_frf(FREQUENCY, FREQUENCY, 1.0, alpha_m=ALPHA_M, beta_k=BETA_K)[0]
    assert point["frequency_hz"] == FREQUENCY
    return point


def complex_gain(amplitude, phase_deg):
    return amplitude / AMPLITUDE * np.exp(1j * math.radians(phase_deg))


def test_hub_force_independent_of_communication_step(runs):
    t_fine, y_fine = runs[FINE]
    t_coarse, y_coarse = runs[COARSE]
    # Common communication points: every 10th fine point.  Each grid rounds t = k h twice
    # (h, then k h): at most 0.5 ulp(h) k + 0.5 ulp(t) = 9e-17 s at 0.5 s, so the grids agree
    # within 2e-16 s (measured 5.6e-17 s).
    assert np.allclose(t_fine[::RATIO], t_coarse, rtol=0, atol=2e-16)
    after = t_coarse >= STARTUP
    diff = np.max(np.abs(y_fine[::RATIO][after] - y_coarse[after]))
    amplitude = np.max(np.abs(y_fine[::RATIO][after]))
    # The only difference between the runs is that the coarse run interpolates the sine
    # linearly over 1e-3 s: that lowers its mean over a step by (2 pi f h)^2 / 12 = 0.13 %
    # of the amplitude at 20 Hz (the response is quasi-static, |H| ~ 1).  Measured 0.1297 %;
    # bound three times the closed form, 0.39 % (a one-step input delay would give ~12 %).
    # The quasi-static amplitude: |H(20 Hz)| = 1.0064, measured +0.60 %; bound 2 %.
    assert amplitude == pytest.approx(AMPLITUDE, rel=0.02)
    assert diff <= 3.0 * interpolation_loss(COARSE) * amplitude, (
        f"max |hubFz(h=1e-4) - hubFz(h=1e-3)| = {diff:.4g} N = {100 * diff / amplitude:.3f} % "
        "of the amplitude"
    )
    print(f"max difference after {STARTUP} s: {diff:.4g} N = {100 * diff / amplitude:.4f} %")


def test_steady_state_amplitude_and_phase_match_frf_for_both_steps(runs, frf_20hz):
    h_frf = complex_gain(frf_20hz["zz_abs"] * AMPLITUDE, frf_20hz["zz_phase_deg"])
    gains = {}
    lines = [f"ringtire frf 20 Hz: |H| = {abs(h_frf):.6f}, phase = {frf_20hz['zz_phase_deg']:.5f} deg"]
    for h, (t, y) in runs.items():
        steady = t >= STEADY_FROM - 1e-12
        amplitude, phase, residual = fit_sine(t[steady], y[steady], FREQUENCY)
        # The fit leaves only the decayed start-up transient and, for the coarse run, the
        # piecewise-linear forcing ripple: a clean sine.  Measured 3.9e-4 N rms = 3.9e-6 of
        # the amplitude at either step; bound 1.5e-5.
        assert residual <= 1.5e-5 * amplitude
        gains[h] = complex_gain(amplitude, phase)
        lines.append(
            f"h = {h:g} s: |H| = {amplitude / AMPLITUDE:.6f}, phase = {phase:.5f} deg, "
            f"rms residual {residual:.2g} N, |H - H_frf| / |H_frf| = "
            f"{abs(gains[h] - h_frf) / abs(h_frf):.2e}"
        )
    print("\n".join(lines))
    # Both steady states agree with each other and with the FRF of the CLI (same physics
    # core, same damping), compared as complex gains (amplitude and phase together).
    # Measured: 2.0e-7 at h = 1e-4 s (the integrator's own error at 20 Hz, far below the
    # modes); bound 1e-6.  1.297e-3 at h = 1e-3 s (the input interpolation, see above, closed
    # form 1.316e-3); bound three times the closed form.  A one-step input delay would be
    # 360 f h = 7.2 deg = 12.6 %.
    bound = {FINE: 1e-6, COARSE: 3.0 * interpolation_loss(COARSE)}
    assert abs(gains[FINE] - gains[COARSE]) <= bound[COARSE] * abs(gains[FINE]), "\n".join(lines)
    for h in runs:
        assert abs(gains[h] - h_frf) <= bound[h] * abs(h_frf), "\n".join(lines)
        assert abs(gains[h]) == pytest.approx(frf_20hz["zz_abs"], rel=bound[h])
