"""Misuse of the FMI API is answered with fmi2Error and a log message, never a crash.

For each kind of misuse: the call returns fmi2Error (fmpy raises FMICallException with
``.status == 3``) or fmi2Instantiate returns NULL; the logger callback receives an error
message that names the function and the problem; and afterwards ``fmi2Reset`` brings the
instance back to Instantiated with its start values, so that a normal run (setup,
initialisation, a few steps) reproduces, bit for bit, the same run on a fresh instance.
Errors must be logged even though every instance here is created with loggingOn = false.
"""

from __future__ import annotations

import ctypes
import math
import re

import numpy as np
import pytest
from fmpy.fmi2 import fmi2CoSimulation, fmi2Error, fmi2OK

from ringtire_fmu import Instance, LogCapture, expect_fmi_error, run_inputs

H = 1e-3
N_STEPS = 5
OUTPUTS = ["hubFz", "hubFx", "baseU", "baseW", "energy"]
UNKNOWN_VR = 9999


def normal_run(inst):
    """setupExperiment, initialisation with start values, 5 steps of a 100 N base step."""
    inst.initialize()
    calculated = inst.get_reals(["staticHubFz", "staticBaseU", "verticalStiffness"])
    _, y = run_inputs(inst, H, N_STEPS, {"baseFz": lambda t: 100.0}, OUTPUTS)
    return calculated, y


@pytest.fixture(scope="module")
def reference(module_fmus):
    """The normal run on a fresh instance."""
    return normal_run(module_fmus.new("reference"))


def assert_recovers(inst, reference, load):
    """fmi2Reset returns to Instantiated with start values; a normal run works again."""
    inst.log.clear()
    inst.slave.reset()
    calculated, y = normal_run(inst)
    assert inst.log.errors() == [], inst.log.error_text()
    assert inst.get("load") == load  # the start value, whatever was set before the reset
    assert calculated == reference[0]
    assert np.array_equal(y, reference[1]), "run after reset differs from a fresh instance"


def assert_logged(inst, function, *fragments):
    """An error-status message from `function` containing all fragments was logged."""
    errors = inst.log.errors()
    text = inst.log.error_text()
    assert errors, f"no error was logged (log: {inst.log.text()!r})"
    assert all(r.status == fmi2Error and r.category == "logStatusError" for r in errors), text
    matching = [r for r in errors if r.message.startswith(function)]
    assert matching, f"no error message from {function}: {text}"
    for fragment in fragments:
        assert any(fragment.lower() in r.message.lower() for r in matching), (
            f"{fragment!r} not in the {function} error message(s): {text}"
        )
    return matching


# ------------------------------------------------------------------------------------------
# Call sequence


def test_do_step_before_initialisation(fmus, reference, load):
    inst = fmus.new("early")
    expect_fmi_error(lambda: inst.slave.doStep(0.0, H))
    assert_logged(inst, "fmi2DoStep", "illegal call sequence", "Instantiated")
    assert_recovers(inst, reference, load)


def test_do_step_in_initialisation_mode(fmus, reference, load):
    inst = fmus.new("in-init")
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    expect_fmi_error(lambda: inst.slave.doStep(0.0, H))
    assert_logged(inst, "fmi2DoStep", "illegal call sequence", "InitializationMode")
    assert_recovers(inst, reference, load)


def test_only_get_set_state_reset_free_are_allowed_after_an_error(fmus, reference, load):
    inst = fmus.new("after-error")
    inst.initialize()
    expect_fmi_error(lambda: inst.slave.doStep(0.0, -H))
    inst.log.clear()
    inst.get("hubFz")  # Get* is allowed in the Error state
    assert inst.log.errors() == []
    expect_fmi_error(lambda: inst.slave.doStep(0.0, H))
    assert_logged(inst, "fmi2DoStep", "illegal call sequence", "Error")
    assert_recovers(inst, reference, load)


@pytest.mark.parametrize(
    "name, value",
    [("load", 3000.0), ("E", 3e9), ("maxStep", 1e-3), ("nodes", 64), ("nonlinear", False)],
)
def test_setting_a_fixed_parameter_after_initialisation(fmus, reference, load, name, value):
    inst = fmus.new(f"set-{name}")
    inst.initialize()
    inst.slave.doStep(0.0, H)
    before = inst.get(name)
    expect_fmi_error(lambda: inst.set({name: value}))
    assert_logged(inst, "fmi2Set", f'"{name}"', "fixed parameter")
    assert inst.get(name) == before  # the value was not taken
    assert_recovers(inst, reference, load)


def test_wrong_guid_fails_to_instantiate(fmus, model_description, reference, load):
    wrong = "{00000000-0000-0000-0000-000000000000}"
    slave = fmus.slave("wrong-guid", guid=wrong)
    log = LogCapture()
    try:
        with pytest.raises(Exception, match="Failed to instantiate"):  # fmi2Instantiate -> NULL
            slave.instantiate(callbacks=log.callbacks)
        assert not slave.component
        errors = log.errors()
        assert errors, "no error logged for the wrong GUID"
        message = errors[0].message
        assert message.startswith("fmi2Instantiate")
        assert "wrong GUID" in message and wrong in message and model_description.guid in message
        assert errors[0].instance == "wrong-guid"
        # "Recovery": the same library instantiates fine with the right GUID.
        slave.guid = model_description.guid
        slave.instantiate(callbacks=log.callbacks)
        assert slave.component
        inst = Instance(slave=slave, log=log, vr=fmus.vr, types=fmus.types)
        calculated, y = normal_run(inst)
        assert calculated == reference[0] and np.array_equal(y, reference[1])
    finally:
        if slave.component:
            slave.freeInstance()
        else:
            slave.freeLibrary()


def test_instantiate_rejects_other_bad_arguments(fmus, model_description):
    slave = fmus.slave("bad-args")
    log = LogCapture()
    guid = model_description.guid.encode()
    location = b"file:///nonexistent"
    try:
        cases = [
            ("fmuType ModelExchange", (b"x", 0, guid, location, ctypes.byref(log.callbacks), 0, 0),
             "Co-Simulation"),
            ("NULL instanceName", (None, fmi2CoSimulation, guid, location,
                                   ctypes.byref(log.callbacks), 0, 0), "instanceName"),
            ("NULL GUID", (b"x", fmi2CoSimulation, None, location,
                           ctypes.byref(log.callbacks), 0, 0), "GUID"),
        ]
        for label, args, fragment in cases:
            log.clear()
            assert not slave.fmi2Instantiate(*args), label
            assert any(fragment in r.message for r in log.errors()), (label, log.text())
        # NULL callbacks: nothing can be logged, but the answer is NULL, not a crash.
        assert not slave.fmi2Instantiate(b"x", fmi2CoSimulation, guid, location, None, 0, 0)
    finally:
        slave.freeLibrary()


# ------------------------------------------------------------------------------------------
# NULL pointers through the raw C functions (fmpy binds them with ctypes argtypes)


def _vr(*refs):
    return (ctypes.c_uint * len(refs))(*refs)


def _state_slot():
    return ctypes.c_void_p()


NULL_POINTER_CALLS = {
    "fmi2GetReal(vr=NULL, nvr=1, value=NULL)":
        (lambda s, c: s.fmi2GetReal(c, None, 1, None), "fmi2GetReal", "vr[]"),
    "fmi2GetReal(value=NULL)":
        (lambda s, c: s.fmi2GetReal(c, _vr(31), 1, None), "fmi2GetReal", "value[]"),
    "fmi2SetReal(vr=NULL, nvr=1, value=NULL)":
        (lambda s, c: s.fmi2SetReal(c, None, 1, None), "fmi2SetReal", "vr[]"),
    "fmi2SetReal(value=NULL)":
        (lambda s, c: s.fmi2SetReal(c, _vr(21), 1, None), "fmi2SetReal", "value[]"),
    "fmi2GetInteger(value=NULL)":
        (lambda s, c: s.fmi2GetInteger(c, _vr(50), 1, None), "fmi2GetInteger", "value[]"),
    "fmi2GetBoolean(vr=NULL)":
        (lambda s, c: s.fmi2GetBoolean(c, None, 1, (ctypes.c_int * 1)()), "fmi2GetBoolean", "vr[]"),
    "fmi2GetFMUstate(FMUstate=NULL)":
        (lambda s, c: s.fmi2GetFMUstate(c, None), "fmi2GetFMUstate", "FMUstate"),
    "fmi2SetFMUstate(FMUstate=NULL)":
        (lambda s, c: s.fmi2SetFMUstate(c, None), "fmi2SetFMUstate", "FMUstate"),
    "fmi2SerializedFMUstateSize(size=NULL)":
        (lambda s, c: s.fmi2SerializedFMUstateSize(c, s.getFMUstate(), None),
         "fmi2SerializedFMUstateSize", "size"),
    "fmi2DeSerializeFMUstate(serializedState=NULL)":
        (lambda s, c: s.fmi2DeSerializeFMUstate(c, None, 100, ctypes.byref(_state_slot())),
         "fmi2DeSerializeFMUstate", "NULL"),
    "fmi2SetDebugLogging(categories=NULL)":
        (lambda s, c: s.fmi2SetDebugLogging(c, 1, 1, None), "fmi2SetDebugLogging", "categories"),
    "fmi2GetStatus(value=NULL)":
        (lambda s, c: s.fmi2GetStatus(c, 0, None), "fmi2GetStatus", "value"),
    "fmi2GetRealStatus(value=NULL)":
        (lambda s, c: s.fmi2GetRealStatus(c, 2, None), "fmi2GetRealStatus", "value"),
}


@pytest.mark.parametrize("call", list(NULL_POINTER_CALLS), ids=list(NULL_POINTER_CALLS))
def test_null_pointer_arguments_are_rejected(fmus, reference, load, call):
    func, function, fragment = NULL_POINTER_CALLS[call]
    inst = fmus.new("null")
    inst.initialize()
    inst.log.clear()
    expect_fmi_error(lambda: func(inst.slave, inst.slave.component))
    assert_logged(inst, function, fragment, "NULL")
    assert_recovers(inst, reference, load)


def test_zero_length_arrays_may_be_null(fmus):
    """nvr == 0 with NULL arrays is a valid no-op (fmi2OK, nothing logged, state unchanged)."""
    inst = fmus.new("nvr0")
    inst.initialize()
    s, c = inst.slave, inst.slave.component
    inst.log.clear()
    for name in ("Real", "Integer", "Boolean", "String"):
        assert getattr(s, f"fmi2Get{name}")(c, None, 0, None) == fmi2OK
        assert getattr(s, f"fmi2Set{name}")(c, None, 0, None) == fmi2OK
    assert inst.log.errors() == []
    s.doStep(0.0, H)  # still in StepComplete, not in Error
    assert inst.log.errors() == []


def test_null_component_is_rejected_without_crash(fmus, load):
    inst = fmus.new("bystander")
    inst.initialize()
    s = inst.slave
    value = (ctypes.c_double * 1)()
    # There is no instance to log through, so only the status can be checked; the calls
    # must not crash and must not touch other instances.
    expect_fmi_error(lambda: s.fmi2DoStep(None, 0.0, H, 1))
    expect_fmi_error(lambda: s.fmi2GetReal(None, _vr(31), 1, value))
    expect_fmi_error(lambda: s.fmi2SetReal(None, _vr(21), 1, value))
    expect_fmi_error(lambda: s.fmi2Reset(None))
    s.fmi2FreeInstance(None)  # a no-op by the standard
    assert inst.log.errors() == []
    s.doStep(0.0, H)
    assert inst.get("hubFz") == load  # no input: still at rest


# ------------------------------------------------------------------------------------------
# Unknown value references, bad step sizes, non-finite inputs


UNKNOWN_VR_CALLS = {
    "getReal": lambda i: i.slave.getReal([UNKNOWN_VR]),
    "setReal": lambda i: i.slave.setReal([UNKNOWN_VR], [1.0]),
    "getInteger": lambda i: i.slave.getInteger([UNKNOWN_VR]),
    "setInteger": lambda i: i.slave.setInteger([UNKNOWN_VR], [1]),
    "getBoolean": lambda i: i.slave.getBoolean([UNKNOWN_VR]),
    "setBoolean": lambda i: i.slave.setBoolean([UNKNOWN_VR], [True]),
    "getString": lambda i: i.slave.getString([UNKNOWN_VR]),
}


@pytest.mark.parametrize("call", list(UNKNOWN_VR_CALLS))
def test_unknown_value_reference(fmus, reference, load, call):
    inst = fmus.new(f"vr-{call}")
    inst.initialize()
    expect_fmi_error(lambda: UNKNOWN_VR_CALLS[call](inst))
    function = "fmi2" + call[0].upper() + call[1:]
    assert_logged(inst, function, f"unknown value reference {UNKNOWN_VR}")
    assert_recovers(inst, reference, load)


def test_value_reference_of_another_type(fmus, reference, load):
    # vr 50 is the Integer "nodes": there is no Real variable with it.
    inst = fmus.new("vr-type")
    inst.initialize()
    expect_fmi_error(lambda: inst.slave.getReal([inst.vr["nodes"]]))
    assert_logged(inst, "fmi2GetReal", "unknown value reference 50", "Real")
    assert_recovers(inst, reference, load)


@pytest.mark.parametrize("h", [0.0, -1e-3, math.nan, math.inf], ids=["0", "negative", "nan", "inf"])
def test_non_positive_or_non_finite_step_size(fmus, reference, load, h):
    inst = fmus.new("bad-h")
    inst.initialize()
    inst.slave.doStep(0.0, H)
    expect_fmi_error(lambda: inst.slave.doStep(H, h))
    assert_logged(inst, "fmi2DoStep", "communicationStepSize", "finite and > 0")
    assert_recovers(inst, reference, load)


def test_communication_point_not_at_the_end_of_the_previous_step(fmus, reference, load):
    inst = fmus.new("gap")
    inst.initialize()
    inst.slave.doStep(0.0, H)
    expect_fmi_error(lambda: inst.slave.doStep(5 * H, H))
    assert_logged(inst, "fmi2DoStep", "currentCommunicationPoint", "previous communication step")
    assert_recovers(inst, reference, load)


@pytest.mark.parametrize("name", ["baseFx", "baseFz", "hubX", "hubZ"])
def test_nan_input_is_rejected(fmus, reference, load, name):
    inst = fmus.new(f"nan-{name}")
    inst.initialize()
    expect_fmi_error(lambda: inst.set({name: math.nan}))
    assert_logged(inst, "fmi2SetReal", f'"{name}"', "not a number")
    assert_recovers(inst, reference, load)


@pytest.mark.parametrize("value", [math.inf, -math.inf], ids=["+inf", "-inf"])
def test_infinite_input_is_rejected(fmus, reference, load, value):
    inst = fmus.new("inf")
    inst.initialize()
    expect_fmi_error(lambda: inst.set({"baseFz": value}))
    assert_logged(inst, "fmi2SetReal", '"baseFz"', "not finite")
    assert_recovers(inst, reference, load)


@pytest.mark.parametrize("force", [1e7, 1e160], ids=["1e7 N", "1e160 N"])
def test_a_force_outside_the_linear_range_is_refused_and_the_state_kept(fmus, reference, load, force):
    # 1e7 N would push the base by ~15 m: outside the model's range (R/2), so the step is refused
    # and the instance keeps its last good state (outputs unchanged) instead of integrating
    # nonsense (or overflowing to NaN for 1e160 N).
    inst = fmus.new("too-large")
    inst.initialize()
    inst.set({"baseFz": 100.0})
    inst.slave.doStep(0.0, H)
    before = inst.get_reals(OUTPUTS)
    inst.set({"baseFz": force})
    expect_fmi_error(lambda: inst.slave.doStep(H, H))
    assert_logged(inst, "fmi2DoStep", "exceeds R/2")
    after = inst.get_reals(OUTPUTS)
    assert np.all(np.isfinite(after)) and after == before
    assert_recovers(inst, reference, load)


def test_a_large_vibration_is_reported_with_a_warning(fmus):
    # 20 kN on the 664 kN/m contact stiffness deflects the base by ~30 mm (> 0.05 R = 14 mm) but
    # stays inside R/2: the step is done, with one warning that the linearisation loses
    # accuracy.
    inst = fmus.new("large", logging_on=True)
    inst.initialize()
    inst.log.clear()
    for k in range(200):
        inst.set({"baseFz": 2e4})
        inst.slave.doStep(k * H, H)
    warnings = [r for r in inst.log.records if r.category == "logStatusWarning"]
    assert len(warnings) == 1, inst.log.text()
    assert "vibration amplitude" in warnings[0].message and "0.05 R" in warnings[0].message
    assert np.all(np.isfinite(inst.get_reals(OUTPUTS)))


# ------------------------------------------------------------------------------------------
# Stationary solve that cannot converge


def test_unconvergeable_load_fails_initialisation_with_diagnostics(fmus, reference, load):
    inst = fmus.new("overload")
    inst.slave.setupExperiment(startTime=0.0)
    inst.set({"load": 1e7})  # 4000 x the paper's load: the ring would fold through the hub
    inst.slave.enterInitializationMode()
    expect_fmi_error(lambda: inst.slave.exitInitializationMode())
    (record, *_) = assert_logged(inst, "fmi2ExitInitializationMode", "load fraction", "residual")
    message = record.message
    fraction = re.search(r"load fraction ([0-9.eE+-]+)", message)
    residual = re.search(r"residual ([0-9.eE+-]+)", message)
    assert fraction and residual, message
    # The continuation got somewhere but not to the full load.
    assert 0.0 < float(fraction.group(1)) < 1.0, message
    assert math.isfinite(float(residual.group(1))), message
    # Doing anything but Get*/Reset/Free is refused now.
    expect_fmi_error(lambda: inst.slave.doStep(0.0, H))
    assert_recovers(inst, reference, load)


# ------------------------------------------------------------------------------------------
# Input and output derivatives (canInterpolateInputs, maxOutputDerivativeOrder = 1)

DERIVATIVE_MISUSE = {
    "input derivative of a parameter": (lambda i: i.slave.setRealInputDerivatives([i.vr["load"]], [1], [1.0]),
                                        "fmi2SetRealInputDerivatives", "load", "not a continuous Real input"),
    "input derivative of an output": (lambda i: i.slave.setRealInputDerivatives([i.vr["hubFz"]], [1], [1.0]),
                                      "fmi2SetRealInputDerivatives", "hubFz", "not a continuous Real input"),
    "input derivative of order 0": (lambda i: i.slave.setRealInputDerivatives([i.vr["baseFz"]], [0], [1.0]),
                                    "fmi2SetRealInputDerivatives", "order 0", ">= 1"),
    "NaN input derivative": (lambda i: i.slave.setRealInputDerivatives([i.vr["baseFz"]], [1], [math.nan]),
                             "fmi2SetRealInputDerivatives", "baseFz", "not finite"),
    "output derivative of order 2": (lambda i: i.slave.getRealOutputDerivatives([i.vr["hubFz"]], [2]),
                                     "fmi2GetRealOutputDerivatives", "hubFz", "[1, 1]"),
    "output derivative of an input": (lambda i: i.slave.getRealOutputDerivatives([i.vr["baseFz"]], [1]),
                                      "fmi2GetRealOutputDerivatives", "baseFz", "not an output"),
    "output derivative the model does not give": (lambda i: i.slave.getRealOutputDerivatives([i.vr["energy"]], [1]),
                                                  "fmi2GetRealOutputDerivatives", "hubFx, hubFz, baseU and baseW"),
}


@pytest.mark.parametrize("case", list(DERIVATIVE_MISUSE))
def test_derivative_misuse_is_refused_by_name(fmus, reference, load, case):
    call, function, *fragments = DERIVATIVE_MISUSE[case]
    inst = fmus.new(case.replace(" ", "-"), logging_on=True)
    inst.initialize()
    expect_fmi_error(lambda: call(inst))
    assert_logged(inst, function, *fragments)
    assert_recovers(inst, reference, load)
