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
    # Common communication points: every 10th fine point.
    assert np.allclose(t_fine[::RATIO], t_coarse, rtol=0, atol=1e-12)
    after = t_coarse >= STARTUP
    diff = np.max(np.abs(y_fine[::RATIO][after] - y_coarse[after]))
    amplitude = np.max(np.abs(y_fine[::RATIO][after]))
    # The only difference between the runs is that the coarse run interpolates the sine
    # linearly over 1e-3 s: that lowers its mean over a step by (2 pi f h)^2 / 12 = 0.13 %
    # of the amplitude at 20 Hz (the response is quasi-static, |H| ~ 1).  Acceptance bound 1 %
    # of the amplitude (a one-step input delay would give ~12 %).
    assert amplitude == pytest.approx(AMPLITUDE, rel=0.05)
    assert diff <= 0.01 * amplitude, (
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
        # The fit leaves only the decayed start-up transient (~2e-3 N rms) and, for the
        # coarse run, the piecewise-linear forcing ripple: a clean sine.
        assert residual <= 0.005 * amplitude
        gains[h] = complex_gain(amplitude, phase)
        lines.append(
            f"h = {h:g} s: |H| = {amplitude / AMPLITUDE:.6f}, phase = {phase:.5f} deg, "
            f"rms residual {residual:.2g} N, |H - H_frf| / |H_frf| = "
            f"{abs(gains[h] - h_frf) / abs(h_frf):.2e}"
        )
    print("\n".join(lines))
    # Both steady states agree with each other and with the FRF of the CLI (same physics
    # core, same damping) within 1 %, compared as complex gains: 1 % covers amplitude and
    # phase together (1 % ~ 0.57 deg).  Expected: ~2e-7 at h = 1e-4 s (integrator error
    # (2 pi f dt)^2 / 12 ~ 1e-5 ... 1e-7 at 20 Hz) and ~0.13 % at h = 1e-3 s (input
    # interpolation, see above).  A one-step input delay would be 360 f h = 7.2 deg = 12.6 %.
    assert abs(gains[FINE] - gains[COARSE]) <= 0.01 * abs(gains[FINE]), "\n".join(lines)
    for h in runs:
        assert abs(gains[h] - h_frf) <= 0.01 * abs(h_frf), "\n".join(lines)
        assert abs(gains[h]) == pytest.approx(frf_20hz["zz_abs"], rel=0.01)
