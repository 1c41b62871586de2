"""Validation of the packaged FMU and a plain run of its default experiment with fmpy."""

from __future__ import annotations

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu



def test_validate_fmu_reports_no_problems(fmu_path):
    # fmpy checks the modelDescription.xml against the FMI 2.0 schema, the variable names,
    # the ModelStructure, start values, causality/variability combinations and units.
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


def test_model_description_declares_the_documented_interface(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    cs = md.coSimulation
    assert cs.modelIdentifier == "RingTire"
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canHandleVariableCommunicationStepSize
    assert not cs.canBeInstantiatedOnlyOncePerProcess
    by_name = {v.name: v for v in md.modelVariables}
    assert [n for n, v in by_name.items() if v.causality == "input"] == [
        "baseFx", "baseFz", "hubX", "hubZ", "roadZ",
    ]
    assert [n for n, v in by_name.items() if v.causality == "output"] == [
        "hubFx", "hubFz", "baseU", "baseW", "energy", "contactForce",
        "hubMy", "loadedRadius", "deflection", "contactLength", "distance",
    ]
    # Inputs are values at the communication point (FMI timing), interpolated with the
    # derivatives a master sets; first derivatives of outputs are available.
    assert cs.canInterpolateInputs and cs.maxOutputDerivativeOrder == 1
    # Direct feedthrough where the physics has it: the sidewall springs' far ends move with the
    # wheel centre (hub forces, energy), the contact force is load + baseFz or the road spring's.
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert deps == {
        "hubFx": ["hubX", "hubZ"], "hubFz": ["hubX", "hubZ"], "baseU": [], "baseW": [],
        "energy": ["hubX", "hubZ"], "contactForce": ["baseFz", "roadZ"],
        "hubMy": [], "loadedRadius": ["hubX", "hubZ"], "deflection": ["hubX", "hubZ"],
        "contactLength": [], "distance": [],
    }, deps
    # fmpy keeps the attributes of DefaultExperiment as strings.
    assert float(md.defaultExperiment.startTime) == 0.0
    assert float(md.defaultExperiment.stopTime) == 0.1
    assert float(md.defaultExperiment.stepSize) == 1e-4


def test_default_experiment_stays_at_rest_with_sane_calculated_parameters(fmu_path, load):
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    result = simulate_fmu(
        str(fmu_path),
        output=[
            "hubFz", "hubFx", "energy", "staticHubFz", "newtonIterations",
            "newtonResidual", "verticalStiffness", "longitudinalStiffness",
        ],
        logger=logger,
    )
    errors = [m for m in messages if m[0] >= 3]
    assert errors == [], f"FMU logged errors: {errors}"
    t = result["time"]
    # Default experiment: 0 .. 0.1 s, output every stepSize = 1e-4 s -> 1001 samples.  fmpy's
    # clock ends at exactly 0.1 (measured); 1e-14 s would cover 1000 additions of 1e-4 s
    # (a missing step is 1e-4 s).
    assert t[0] == 0.0
    assert np.isclose(t[-1], 0.1, rtol=0, atol=1e-14), f"run ended at t = {t[-1]}"
    assert len(t) == 1001

    # With no input the tyre stays in its stationary state.  The staggered scheme balances
    # hub and load forces to round-off: measured exactly the load at every sample; bound
    # 1e-14 relative (25 pN), the round-off of the stationary solve as in test_instances.py
    # (the brief's acceptance bound, 1e-6 relative, is met by far).
    hub_fz = result["hubFz"]
    assert np.all(np.abs(hub_fz - load) <= 1e-14 * load), (
        f"hubFz deviates from load by up to {np.max(np.abs(hub_fz - load))} N"
    )
    # At rest the vibration energy about the stationary state is zero and hubFx vanishes
    # (measured 1.9e-16 of the load, 0.5 pN: round-off of the sum of the sidewall forces;
    # bound 1e-15).
    assert np.all(result["energy"] == 0.0)
    assert np.all(np.abs(result["hubFx"]) <= 1e-15 * load)

    # Calculated parameters: the stationary wheel-centre force equals the load to round-off
    # for the staggered scheme (measured exactly; bound 1e-14 relative = 25 pN, as above);
    # Newton needed at least one iteration (the ring is loaded, so the undeformed state is not
    # a solution) and reached a tiny relative residual (measured 4.2e-13, below Newton's own
    # tolerance 1e-12; bound 2e-12); the loaded rotating tyre is stiff in both directions.
    static_hub_fz = result["staticHubFz"][-1]
    assert abs(static_hub_fz - load) <= 1e-14 * load, f"staticHubFz = {static_hub_fz!r}"
    assert result["newtonIterations"][-1] > 0
    assert 0.0 <= result["newtonResidual"][-1] < 2e-12
    k_z = result["verticalStiffness"][-1]
    k_x = result["longitudinalStiffness"][-1]
    assert np.isfinite(k_z) and k_z > 0
    assert np.isfinite(k_x) and k_x > 0
    # Calculated parameters are fixed: constant over the run.
    for name in ("staticHubFz", "newtonIterations", "verticalStiffness"):
        assert np.all(result[name] == result[name][0]), f"{name} changed during the run"
