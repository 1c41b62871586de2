"""Wheel-centre inputs (hubX, hubZ) and the energy output.

Moving the wheel centre moves the far ends of all sidewall springs.  With the base loaded by
a prescribed force (not a road), a slow displacement d of the wheel centre therefore ends in
a rigid translation of the whole tyre by d: the hub force returns to the load, the base node
moves with the hub, and nothing is strained.
"""

from __future__ import annotations

import numpy as np
import pytest

from ringtire_fmu import DAMPING, run_inputs

H = 1e-4
DURATION = 0.5  # s
N_STEPS = int(round(DURATION / H))
D = 1e-3  # m, final wheel-centre displacement
RAMP = 0.05  # s


def ramp(t: float) -> float:
    return D * min(t / RAMP, 1.0)


@pytest.fixture(scope="module")
def translations(module_fmus):
    out = {}
    for name in ("hubZ", "hubX"):
        inst = module_fmus.initialized(DAMPING, name=name)
        static = inst.get_reals(["staticBaseU", "staticBaseW"])
        _, y = run_inputs(
            inst, H, N_STEPS, {name: ramp}, ["hubFz", "hubFx", "baseU", "baseW", "energy"]
        )
        out[name] = (static, y)
    return out


@pytest.mark.parametrize("name", ["hubZ", "hubX"])
def test_slow_wheel_centre_displacement_translates_the_tyre_rigidly(translations, load, name):
    (u0, w0), y = translations[name]
    hub_fz, hub_fx, base_u, base_w, _ = y[-1]
    # The ramp accelerates the tyre: the driven hub-force channel swings by ~53 N.
    driven = y[:, 0] - load if name == "hubZ" else y[:, 1]
    assert np.max(np.abs(driven)) > 10.0
    # 0.45 s after the ramp the transient has decayed (rate ~25 1/s).  Measured (worst of the
    # two directions): forces 1.5e-4 N (hubFx after hubX; 3e-6 of the transient's peak),
    # displacement along the motion 9.8e-8 relative (hubX), across it 1.8e-8 D (hubZ).
    # Bounds: 5e-4 N, 4e-7 relative, 1e-7 D.
    assert hub_fz == pytest.approx(load, abs=5e-4)
    assert hub_fx == pytest.approx(0.0, abs=5e-4)
    if name == "hubZ":
        # Up by D: the base node's radial displacement (positive outwards = down) is -D.
        assert base_u - u0 == pytest.approx(-D, rel=4e-7)
        assert base_w - w0 == pytest.approx(0.0, abs=1e-7 * D)
    else:
        # Forward by D: the tangential displacement (positive backwards) is -D.
        assert base_w - w0 == pytest.approx(-D, rel=4e-7)
        assert base_u - u0 == pytest.approx(0.0, abs=1e-7 * D)




@pytest.mark.parametrize("name", ["hubZ", "hubX"])
def test_energy_vanishes_after_a_rigid_translation(translations, name):
    _, y = translations[name]
    energy = y[-1, 4]
    # The tyre is at rest and unstrained (see the previous test): the vibration energy about
    # the (translated) stationary state is the decayed remainder of the ramp transient,
    # measured 4.2e-15 J (hubX; 3.3e-15 J for hubZ); bound 2e-14 J.  A strain of the size of
    # the translation would show at once: the sidewall springs, pi R (kR + kTheta) = 4.2e6 N/m,
    # stretched by D hold 2 J.
    assert energy < 2e-14, f"energy = {energy} J after a rigid translation by {D} m"


@pytest.fixture(scope="module")
def pulse_runs(module_fmus):
    """A 2 ms, 100 N base-force pulse, then free vibration for 0.2 s."""
    out = {}
    # Undamped (the FMU's default light damping switched off) to see the integrators' own energy
    # behaviour.
    undamped = {"alphaM": 0.0, "betaK": 0.0}
    for label, params in {"newmark": undamped, "generalised-alpha": {"integrator": 2, **undamped}}.items():
        inst = module_fmus.initialized(params, name=label)
        t, y = run_inputs(
            inst, H, 2000, {"baseFz": lambda t: 100.0 if t <= 2e-3 + 1e-12 else 0.0}, ["energy"]
        )
        free = t >= 2e-3 + H  # the input is zero over every step from here on
        out[label] = y[free, 0]
    return out


def test_undamped_newmark_keeps_the_vibration_energy(pulse_runs):
    energy = pulse_runs["newmark"]
    # The trapezoidal rule (beta = 1/4, gamma = 1/2) adds no numerical damping.  The
    # energy (v'Mv + u'Ku)/2 is not an exact invariant here (the follower pressure makes K
    # non-symmetric); measured: it stays within 1.2e-5 of its value over 0.2 s (about 50
    # periods of the 241 Hz mode), with no trend (+3.5e-6 at the end).  Bound 5e-5: any
    # numerical damping of the documented generalised-alpha kind (2.0 % here, below) or an
    # instability would fail.
    assert energy[0] > 1e-3
    spread = (energy.max() - energy.min()) / energy[0]
    assert spread < 5e-5, f"energy spread {spread:.3g} of its value in free vibration"


def test_generalised_alpha_dissipates_energy(pulse_runs):
    energy = pulse_runs["generalised-alpha"]
    # integrator = 2 (rhoInf = 0.9) damps numerically: measured loss 2.0 % over 0.2 s
    # (required: at least 0.5 %).
    assert energy[-1] < 0.995 * energy[0]
    # It never gets back to its initial energy: measured 7.4e-4 below it after one step and at
    # least 1.8e-4 below it afterwards, far above round-off, so no tolerance.
    assert energy[1:].max() < energy[0]
