"""Several instances in one process share nothing.

All instances here are separate FMU2Slave objects on the same unzipped directory, so they
dlopen() the same shared library once: any state kept in globals of the library (caches,
last parameters, the logger, an error flag) would show up as one instance influencing the
other.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringtire_fmu import DAMPING, expect_fmi_error, run_inputs

H = 1e-3
N_STEPS = 100
OUTPUTS = ["hubFz", "hubFx", "baseU", "baseW", "energy"]


def sine(t: float) -> float:
    return 100.0 * math.sin(2.0 * math.pi * 80.0 * t)


def test_resting_instance_stays_exactly_at_rest_while_another_is_driven(fmus, load):
    driven = fmus.initialized(DAMPING, name="driven")
    resting = fmus.initialized(DAMPING, name="resting")
    rest0 = resting.get_reals(OUTPUTS)
    vr_fz = driven.vr["baseFz"]
    out_vrs = [driven.vr[n] for n in OUTPUTS]
    y_driven = np.empty((N_STEPS, len(OUTPUTS)))
    y_rest = np.empty((N_STEPS, len(OUTPUTS)))
    for k in range(N_STEPS):  # interleaved: driven step, resting step, driven step, ...
        t = k * H
        # As run_inputs does it: the value at t and the secant to t + H.
        driven.slave.setReal([vr_fz], [sine(t)])
        driven.slave.setRealInputDerivatives([vr_fz], [1], [(sine((k + 1) * H) - sine(t)) / H])
        driven.slave.doStep(t, H)
        resting.slave.doStep(t, H)
        y_driven[k] = driven.slave.getReal(out_vrs)
        y_rest[k] = resting.slave.getReal(out_vrs)

    # The driven instance moves: 100 N at 80 Hz gives a hub force swing of ~100 N.
    assert np.ptp(y_driven[:, 0]) > 100.0
    assert np.max(y_driven[:, 4]) > 0.0
    # The resting one stays in its stationary state: with zero input, the zero vibration
    # state is reproduced exactly by the integrator, so its outputs stay bit-identical to
    # their initial values; hubFz equals the load to round-off (staggered scheme; measured
    # exactly the load; bound 1e-14 relative = 25 pN, as for staticHubFz below) and the
    # vibration energy is exactly 0.
    assert np.all(y_rest == np.array(rest0)), "the resting instance moved"
    assert np.all(np.abs(y_rest[:, 0] - load) <= 1e-14 * load)
    assert np.all(y_rest[:, 4] == 0.0)

    # And the driven instance is unaffected by its neighbour: a third instance driven alone,
    # after the others are freed, reproduces it bit for bit.
    driven.free()
    resting.free()
    alone = fmus.initialized(DAMPING, name="alone")
    _, y_alone = run_inputs(alone, H, N_STEPS, {"baseFz": sine}, OUTPUTS)
    assert np.array_equal(y_alone[1:], y_driven)


def test_instances_with_different_loads_keep_their_own_stationary_state(fmus):
    loads = [1500.0, 2452.5, 4000.0]
    # Instantiate all first, set parameters and initialise in an interleaved order, then read
    # everything back: globals (e.g. a "last stationary state" cache) would leak here.
    insts = [fmus.new(f"load={f}") for f in loads]
    for inst in insts:
        inst.slave.setupExperiment(startTime=0.0)
    for inst, f in zip(insts, loads):
        inst.set({"load": f})
    for inst in insts:
        inst.slave.enterInitializationMode()
    for inst in reversed(insts):
        inst.slave.exitInitializationMode()
    results = [
        dict(zip(["staticHubFz", "staticBaseU", "verticalStiffness", "hubFz"],
                 inst.get_reals(["staticHubFz", "staticBaseU", "verticalStiffness", "hubFz"])))
        for inst in insts
    ]
    for f, r in zip(loads, results):
        # staticHubFz equals the instance's own load to round-off: measured 1.3e-15 relative
        # at 1500 N, exactly at 2452.5 N and 4000 N.  Bound 1e-14 (7.5x: another platform's
        # sin/cos of the node angles changes the round-off of the stationary solve).
        assert r["staticHubFz"] == pytest.approx(f, rel=1e-14)
        assert r["hubFz"] == pytest.approx(f, rel=1e-14)
    # Heavier load -> larger upward deflection of the base (baseU more negative); the
    # stationary states really differ (not one state shared by all).
    base_u = [r["staticBaseU"] for r in results]
    assert base_u[0] > base_u[1] > base_u[2]
    assert len({r["verticalStiffness"] for r in results}) == 3

    # Each equals an instance initialised alone with that load, bit for bit.
    for f, r in zip(loads, results):
        solo = fmus.initialized({"load": f}, name=f"solo {f}")
        assert solo.get_reals(["staticHubFz", "staticBaseU", "verticalStiffness"]) == [
            r["staticHubFz"], r["staticBaseU"], r["verticalStiffness"]
        ]


def test_error_in_one_instance_does_not_affect_another(fmus, load):
    bad = fmus.initialized(DAMPING, name="bad")
    good = fmus.initialized(DAMPING, name="good")
    expect_fmi_error(lambda: bad.slave.doStep(0.0, 0.0))
    # The error is logged by (and only by) the instance that had it, under its name.
    assert bad.log.errors() and all(r.instance == "bad" for r in bad.log.errors())
    assert good.log.errors() == []
    # The other instance keeps working normally.
    good.slave.setReal([good.vr["baseFz"]], [100.0])
    good.slave.doStep(0.0, H)
    assert good.get("hubFz") > load
    # The failed one is in its error state: stepping is refused until reset.
    expect_fmi_error(lambda: bad.slave.doStep(0.0, H))
