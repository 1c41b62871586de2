//! One FMU instance: the FMI 2.0 Co-Simulation state machine, argument checks, set rules,
//! logging, FMU states. Safe Rust; the C boundary (`abi`) only converts pointers into slices
//! and options and calls in here.

use std::collections::HashMap;
use std::ffi::c_char;
use std::fmt::Display;
use std::sync::Mutex;

use crate::description::{BaseType, Causality, Initial, ModelDescription, ScalarVariable, Variability};
use crate::logging::{Context, Logger, Sink, status_category};
use crate::model::{Model, ModelError};
use crate::state::{self, DecodeError, FmiState, Setup, Snapshot};
use crate::store::{NumericBackup, Store};
use crate::types::{
    Out, Status, fmi2Boolean, fmi2CoSimulation, fmi2DoStepStatus, fmi2FMUstate, fmi2False, fmi2LastSuccessfulTime,
    fmi2PendingStatus, fmi2Real, fmi2Status, fmi2StatusKind, fmi2Terminated, fmi2True, fmi2Type,
};

use FmiState as S;

const I: u16 = S::Instantiated.bit();
const IM: u16 = S::InitializationMode.bit();
const SC: u16 = S::StepComplete.bit();
const SIP: u16 = S::StepInProgress.bit();
const SF: u16 = S::StepFailed.bit();
const SCN: u16 = S::StepCanceled.bit();
const T: u16 = S::Terminated.bit();
const E: u16 = S::Error.bit();
const F: u16 = S::Fatal.bit();
const ALIVE: u16 = I | IM | SC | SIP | SF | SCN | T;

/// The FMI functions that take an instance, with the states each is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Func {
    /// The C name.
    pub const fn name(self) -> &'static str {
        use Func::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            GetReal => "fmi2GetReal",
            GetInteger => "fmi2GetInteger",
            GetBoolean => "fmi2GetBoolean",
            GetString => "fmi2GetString",
            SetReal => "fmi2SetReal",
            SetInteger => "fmi2SetInteger",
            SetBoolean => "fmi2SetBoolean",
            SetString => "fmi2SetString",
            GetFMUstate => "fmi2GetFMUstate",
            SetFMUstate => "fmi2SetFMUstate",
            FreeFMUstate => "fmi2FreeFMUstate",
            SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            SerializeFMUstate => "fmi2SerializeFMUstate",
            DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states the function may be called in (after the Reference FMUs' masks; fmi2Error
    /// leaves the getters, fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance, plus the harmless
    /// fmi2SetDebugLogging and fmi2FreeFMUstate; fmi2Fatal leaves only fmi2FreeInstance).
    pub const fn mask(self) -> u16 {
        use Func::*;
        match self {
            SetDebugLogging | Reset | FreeFMUstate => ALIVE | E,
            FreeInstance => ALIVE | E | F,
            SetupExperiment | EnterInitializationMode => I,
            ExitInitializationMode => IM,
            Terminate => SC | SF,
            GetReal | GetInteger | GetBoolean | GetString => IM | SC | SF | SCN | T | E,
            SetReal | SetInteger | SetBoolean | SetString => I | IM | SC,
            GetFMUstate | SerializedFMUstateSize | SerializeFMUstate | DeSerializeFMUstate => {
                I | IM | SC | SF | SCN | T
            }
            SetFMUstate => I | IM | SC | SF | SCN | T | E,
            GetDirectionalDerivative => IM | SC | SF | SCN | T,
            SetRealInputDerivatives => I | IM | SC,
            GetRealOutputDerivatives => SC | SF | SCN | T | E,
            DoStep => SC,
            CancelStep => SIP,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => SC | SIP | SF | T,
        }
    }

    /// Whether the function may be called in a state.
    pub const fn allowed_in(self, s: FmiState) -> bool {
        self.mask() & s.bit() != 0
    }
}

/// The tolerance for comparing communication points: a few ULPs of the magnitudes involved.
pub fn time_tolerance(a: f64, b: f64, h: f64) -> f64 {
    16.0 * f64::EPSILON * a.abs().max(b.abs()).max(h.abs())
}

/// Model identifiers with a live instance, for `canBeInstantiatedOnlyOncePerProcess`.
static LIVE_SINGLETONS: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());

struct SingletonGuard(&'static str);

impl SingletonGuard {
    fn acquire(id: &'static str) -> Option<SingletonGuard> {
        let mut live = LIVE_SINGLETONS.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if live.contains(&id) {
            None
        } else {
            live.push(id);
            Some(SingletonGuard(id))
        }
    }
}

impl Drop for SingletonGuard {
    fn drop(&mut self) {
        let mut live = LIVE_SINGLETONS.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        live.retain(|x| *x != self.0);
    }
}

/// The arguments of `fmi2Instantiate`, converted from C.
pub(crate) struct InstantiateArgs {
    pub name: Option<String>,
    pub fmu_type: fmi2Type,
    pub guid: Option<String>,
    pub resource_location: Option<String>,
    pub logging_on: bool,
}

/// Early-return helper: checks the state mask.
macro_rules! guard {
    ($self:ident, $f:expr) => {
        if let Err(s) = $self.enter($f) {
            return s;
        }
    };
}

/// Unwraps an optional argument or fails naming it.
macro_rules! arg {
    ($self:ident, $f:expr, $opt:expr, $name:literal) => {
        match $opt {
            Some(x) => x,
            None => {
                return $self.fail($f, Status::Error, concat!("argument ", $name, " must not be NULL or misaligned"))
            }
        }
    };
}

/// An FMU instance.
pub struct Instance<M: Model> {
    desc: &'static ModelDescription,
    guid: String,
    name: String,
    resource_location: Option<String>,
    logger: Logger,
    state: FmiState,
    time: f64,
    setup: Setup,
    fixed_step: Option<f64>,
    store: Store,
    model: M,
    dirty: bool,
    /// Whether the model's state changed since [`Model::DEFERRED_OUTPUTS`] were last written.
    deferred_stale: bool,
    terminated: bool,
    backup: NumericBackup,
    snapshots: HashMap<usize, Box<Snapshot<M>>>,
    _singleton: Option<SingletonGuard>,
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate`. Logs the reason and returns `None` on a NULL or empty instance name,
    /// a wrong fmuType, a wrong GUID, an invalid description or a second instance of a
    /// once-per-process model.
    pub(crate) fn instantiate(args: InstantiateArgs, sink: Option<Sink>) -> Option<Instance<M>> {
        let desc = M::description();
        let logger = Logger::new(desc, sink, args.logging_on);
        let refuse = |msg: String| {
            logger.emit(Status::Error, "logStatusError", &format!("fmi2Instantiate: {msg}"));
            None
        };
        let name = match args.name {
            Some(n) if !n.is_empty() => n,
            Some(_) => return refuse("instanceName must not be empty".into()),
            None => return refuse("instanceName must not be NULL".into()),
        };
        if args.fmu_type != fmi2CoSimulation {
            return refuse(format!(
                "fmuType is {} but {} is a Co-Simulation FMU only (fmi2CoSimulation = 1)",
                args.fmu_type, desc.model_identifier
            ));
        }
        if let Err(e) = desc.validate() {
            return refuse(format!("the model description of {} is invalid: {e}", desc.model_identifier));
        }
        let guid = desc.guid();
        match &args.guid {
            None => return refuse("fmuGUID must not be NULL".into()),
            Some(g) if *g != guid => {
                return refuse(format!(
                    "wrong GUID {g}: this binary of {} has GUID {guid} (the modelDescription.xml does not belong to this binary)",
                    desc.model_identifier
                ));
            }
            Some(_) => {}
        }
        let singleton = if desc.capabilities.can_be_instantiated_only_once_per_process {
            match SingletonGuard::acquire(desc.model_identifier) {
                Some(g) => Some(g),
                None => {
                    return refuse(format!(
                        "{} can be instantiated only once per process (canBeInstantiatedOnlyOncePerProcess=\"true\") and an instance exists",
                        desc.model_identifier
                    ));
                }
            }
        } else {
            None
        };
        Some(Instance {
            desc,
            guid,
            name,
            resource_location: args.resource_location,
            logger,
            state: S::Instantiated,
            time: 0.0,
            setup: Setup::NONE,
            fixed_step: None,
            store: Store::new(desc),
            model: M::new(),
            dirty: true,
            deferred_stale: true,
            terminated: false,
            backup: NumericBackup::default(),
            snapshots: HashMap::new(),
            _singleton: singleton,
        })
    }

    /// The current state.
    #[cfg(test)]
    pub fn state(&self) -> FmiState {
        self.state
    }

    /// The time of the last communication point.
    #[cfg(test)]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of live FMU-state snapshots.
    #[cfg(test)]
    pub fn snapshot_count(&self) -> usize {
        self.snapshots.len()
    }

    /// Logs `function: message` with a status, entering Error or Fatal as the status demands
    /// (Fatal is never left), and returns the status.
    fn fail(&mut self, f: Func, status: Status, msg: impl Display) -> Status {
        self.logger.emit(status, status_category(status), &format!("{}: {msg}", f.name()));
        match status {
            Status::Fatal => self.state = S::Fatal,
            Status::Error if self.state != S::Fatal => self.state = S::Error,
            _ => {}
        }
        status
    }

    fn enter(&mut self, f: Func) -> Result<(), Status> {
        if f.allowed_in(self.state) {
            Ok(())
        } else {
            let allowed: Vec<String> = [
                S::Instantiated,
                S::InitializationMode,
                S::StepComplete,
                S::StepInProgress,
                S::StepFailed,
                S::StepCanceled,
                S::Terminated,
                S::Error,
                S::Fatal,
            ]
            .into_iter()
            .filter(|s| f.allowed_in(*s))
            .map(|s| s.to_string())
            .collect();
            let msg = format!(
                "illegal call sequence: not allowed in state {} (allowed in: {})",
                self.state,
                allowed.join(", ")
            );
            Err(self.fail(f, Status::Error, msg))
        }
    }

    /// Reports a model error. `discard_ok`: whether fmi2Discard is a legal answer of `f`
    /// (otherwise it becomes fmi2Error).
    fn model_failed(&mut self, f: Func, e: ModelError, discard_ok: bool) -> Status {
        let status = match e.status() {
            Status::Discard if !discard_ok => Status::Error,
            Status::Ok | Status::Warning | Status::Pending => Status::Error,
            s => s,
        };
        self.fail(f, status, e.message())
    }

    /// Called by the C boundary when a panic was caught: the instance becomes Fatal.
    pub(crate) fn on_panic(&mut self, f: Func, message: &str) {
        self.fail(
            f,
            Status::Fatal,
            format!("the model panicked: {message}; the instance is unusable, only fmi2FreeInstance may be called"),
        );
    }

    /// fmi2Error with `msg` unless the capability `supported` holds.
    fn require(&mut self, f: Func, supported: bool, msg: &str) -> Result<(), Status> {
        if supported { Ok(()) } else { Err(self.fail(f, Status::Error, msg)) }
    }

    fn ok_or_warning(warned: bool) -> Status {
        if warned { Status::Warning } else { Status::Ok }
    }

    /// Runs `update_outputs` if a set changed something since the last update.
    fn refresh(&mut self, f: Func) -> Result<Status, Status> {
        if !self.dirty || !matches!(self.state, S::InitializationMode | S::StepComplete | S::Terminated) {
            return Ok(Status::Ok);
        }
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        let r = self.model.update_outputs(&mut self.store, &mut ctx);
        let warned = ctx.warned();
        match r {
            Ok(()) => {
                self.dirty = false;
                self.deferred_stale = true;
                Ok(Self::ok_or_warning(warned))
            }
            Err(e) => Err(self.model_failed(f, e, false)),
        }
    }

    /// Writes the model's deferred outputs if its state changed since they were written.
    fn settle_deferred(&mut self, f: Func) -> Result<Status, Status> {
        if !self.deferred_stale || M::DEFERRED_OUTPUTS.is_empty() {
            return Ok(Status::Ok);
        }
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        let r = self.model.deferred_outputs(&mut self.store, &mut ctx);
        let warned = ctx.warned();
        match r {
            Ok(()) => {
                self.deferred_stale = false;
                Ok(Self::ok_or_warning(warned))
            }
            Err(e) => Err(self.model_failed(f, e, false)),
        }
    }

    // ---------------------------------------------------------------------------------------
    // Lifecycle

    /// `fmi2SetDebugLogging`. `categories` is `None` for a NULL array, an element is `None` for
    /// a NULL string.
    pub fn set_debug_logging(&mut self, on: bool, categories: Option<&[Option<String>]>) -> Status {
        const FN: Func = Func::SetDebugLogging;
        guard!(self, FN);
        let cats = arg!(self, FN, categories, "categories[]");
        let mut names = Vec::with_capacity(cats.len());
        for (i, c) in cats.iter().enumerate() {
            match c {
                Some(c) => names.push(c.as_str()),
                None => return self.fail(FN, Status::Error, format!("categories[{i}] is NULL")),
            }
        }
        match self.logger.set_debug_logging(on, &names) {
            Ok(()) => Status::Ok,
            Err(bad) => {
                let known: Vec<&str> = self.desc.all_log_categories().map(|c| c.name).collect();
                self.fail(
                    FN,
                    Status::Error,
                    format!("unknown log category \"{bad}\" (this FMU has: {})", known.join(", ")),
                )
            }
        }
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Status {
        const FN: Func = Func::SetupExperiment;
        guard!(self, FN);
        if !start_time.is_finite() {
            return self.fail(FN, Status::Error, format!("startTime must be finite, but is {start_time}"));
        }
        if let Some(stop) = stop_time
            && (!stop.is_finite() || stop < start_time)
        {
            return self.fail(
                FN,
                Status::Error,
                format!("stopTime {stop} must be finite and not before startTime {start_time}"),
            );
        }
        if let Some(tol) = tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            return self.fail(FN, Status::Error, format!("tolerance must be finite and > 0, but is {tol}"));
        }
        self.setup = Setup { start_time, stop_time, tolerance };
        self.time = start_time;
        self.store.set_time(start_time);
        Status::Ok
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        guard!(self, Func::EnterInitializationMode);
        self.state = S::InitializationMode;
        self.dirty = true;
        Status::Ok
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const FN: Func = Func::ExitInitializationMode;
        guard!(self, FN);
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        let r = self.model.exit_initialization_mode(&mut self.store, &mut ctx);
        let warned = ctx.warned();
        self.deferred_stale = true;
        match r {
            Ok(()) => {
                self.dirty = false;
                self.state = S::StepComplete;
                Self::ok_or_warning(warned)
            }
            Err(e) => self.model_failed(FN, e, false),
        }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        guard!(self, Func::Terminate);
        self.state = S::Terminated;
        Status::Ok
    }

    /// `fmi2Reset`: back to Instantiated with start values and a fresh model. Logging settings
    /// and FMU states survive.
    pub fn reset(&mut self) -> Status {
        guard!(self, Func::Reset);
        self.model = M::new();
        self.deferred_stale = true;
        self.store.reset_to_start_values();
        self.store.set_time(0.0);
        self.time = 0.0;
        self.setup = Setup::NONE;
        self.fixed_step = None;
        self.dirty = true;
        self.terminated = false;
        self.state = S::Instantiated;
        Status::Ok
    }

    /// `fmi2FreeInstance` (the caller drops the instance afterwards).
    pub fn free_instance(&mut self) -> Status {
        guard!(self, Func::FreeInstance);
        Status::Ok
    }

    // ---------------------------------------------------------------------------------------
    // Getters and setters

    fn unknown_vr(&mut self, f: Func, base: BaseType, vr: u32) -> Status {
        self.fail(
            f,
            Status::Error,
            format!(
                "unknown value reference {vr}: {} has no {} variable with it",
                self.desc.model_identifier,
                base.as_str()
            ),
        )
    }

    fn get_values<V: Copy>(
        &mut self,
        f: Func,
        base: BaseType,
        vrs: Option<&[u32]>,
        out: Option<Out<'_, V>>,
        read: impl Fn(&Store, usize) -> V,
    ) -> Status {
        guard!(self, f);
        let vrs = arg!(self, f, vrs, "vr[]");
        let mut out = arg!(self, f, out, "value[]");
        if vrs.is_empty() {
            return Status::Ok;
        }
        if let Some(vr) = vrs.iter().find(|vr| self.store.slot(base, **vr).is_none()) {
            return self.unknown_vr(f, base, *vr);
        }
        let mut status = match self.refresh(f) {
            Ok(s) => s,
            Err(s) => return s,
        };
        if base == BaseType::Real && self.deferred_stale && vrs.iter().any(|vr| M::DEFERRED_OUTPUTS.contains(vr)) {
            match self.settle_deferred(f) {
                Ok(Status::Ok) => {}
                Ok(s) => status = s,
                Err(s) => return s,
            }
        }
        for (i, vr) in vrs.iter().enumerate().take(out.len()) {
            let slot = self.store.slot(base, *vr).expect("checked above");
            out.set(i, read(&self.store, slot));
        }
        status
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: Option<&[u32]>, out: Option<Out<'_, f64>>) -> Status {
        self.get_values(Func::GetReal, BaseType::Real, vrs, out, Store::real_at)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vrs: Option<&[u32]>, out: Option<Out<'_, i32>>) -> Status {
        self.get_values(Func::GetInteger, BaseType::Integer, vrs, out, Store::integer_at)
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vrs: Option<&[u32]>, out: Option<Out<'_, fmi2Boolean>>) -> Status {
        self.get_values(Func::GetBoolean, BaseType::Boolean, vrs, out, |s, i| {
            if s.boolean_at(i) { fmi2True } else { fmi2False }
        })
    }

    /// `fmi2GetString`: the pointers stay valid until the value changes (a set, a step, a
    /// reset, an FMU state restored) or the instance is freed.
    pub fn get_string(&mut self, vrs: Option<&[u32]>, out: Option<Out<'_, *const c_char>>) -> Status {
        self.get_values(Func::GetString, BaseType::String, vrs, out, |s, i| s.string_at(i).as_ptr())
    }

    /// Why a variable cannot be set now, if it cannot.
    fn set_refusal(&self, v: &ScalarVariable) -> Option<String> {
        let why = match v.causality {
            Causality::Independent => "it is the independent variable".to_string(),
            _ if v.variability == Variability::Constant => "it is a constant".to_string(),
            Causality::Input => return None,
            c => match v.effective_initial() {
                Some(Initial::Exact) => {
                    if self.state == S::StepComplete
                        && !(c == Causality::Parameter && v.variability == Variability::Tunable)
                    {
                        format!(
                            "a {} {} can only be set in Instantiated or InitializationMode (only inputs and tunable parameters can be set after initialization)",
                            v.variability.as_str(),
                            c.as_str()
                        )
                    } else {
                        return None;
                    }
                }
                Some(Initial::Approx) => {
                    if self.state == S::Instantiated {
                        return None;
                    }
                    "a variable with initial=\"approx\" can only be set in Instantiated".to_string()
                }
                _ => format!("it is computed by the FMU (causality=\"{}\", initial=\"calculated\")", c.as_str()),
            },
        };
        Some(format!("cannot set variable \"{}\" (vr {}) in state {}: {why}", v.name, v.value_reference, self.state))
    }

    fn set_values<V>(
        &mut self,
        f: Func,
        base: BaseType,
        vrs: Option<&[u32]>,
        values: Option<&[V]>,
        check: impl Fn(&ModelDescription, &ScalarVariable, usize, &V) -> Result<(), String>,
        write: impl Fn(&mut Store, usize, &V),
    ) -> Status {
        guard!(self, f);
        let vrs = arg!(self, f, vrs, "vr[]");
        let values = arg!(self, f, values, "value[]");
        // Check everything first: a refused call changes nothing.
        let mut parameter = false;
        for (i, (vr, value)) in vrs.iter().zip(values).enumerate() {
            let Some(slot) = self.store.slot(base, *vr) else {
                return self.unknown_vr(f, base, *vr);
            };
            let var = self.store.variable_of_slot(base, slot);
            if let Some(why) = self.set_refusal(var) {
                return self.fail(f, Status::Error, why);
            }
            if let Err(why) = check(self.desc, var, i, value) {
                return self.fail(f, Status::Error, why);
            }
            parameter |= var.causality != Causality::Input;
        }
        for (vr, value) in vrs.iter().zip(values) {
            let slot = self.store.slot(base, *vr).expect("checked above");
            write(&mut self.store, slot, value);
        }
        if !vrs.is_empty() {
            self.dirty = true;
            if parameter {
                self.store.bump_parameter_revision();
            }
        }
        Status::Ok
    }

    /// `fmi2SetReal`: NaN, infinities (the models of this layer work with finite values) and
    /// values outside `[min, max]` are refused.
    pub fn set_real(&mut self, vrs: Option<&[u32]>, values: Option<&[f64]>) -> Status {
        self.set_values(
            Func::SetReal,
            BaseType::Real,
            vrs,
            values,
            |desc, var, _, x| {
                let (lo, hi) = desc.effective_real_bounds(var);
                let range = || {
                    format!(
                        "[min, max] = [{}, {}]",
                        lo.map_or("-inf".into(), |v| v.to_string()),
                        hi.map_or("inf".into(), |v| v.to_string())
                    )
                };
                if !x.is_finite() {
                    let what = if x.is_nan() { "is not a number" } else { "is not finite" };
                    return Err(format!(
                        "value {x} for variable \"{}\" (vr {}) {what} (allowed: finite values in {})",
                        var.name,
                        var.value_reference,
                        range()
                    ));
                }
                if lo.is_some_and(|lo| *x < lo) || hi.is_some_and(|hi| *x > hi) {
                    return Err(format!(
                        "value {x} for variable \"{}\" (vr {}) is outside its range {}",
                        var.name,
                        var.value_reference,
                        range()
                    ));
                }
                Ok(())
            },
            |s, slot, x| s.set_real_at(slot, *x),
        )
    }

    /// `fmi2SetInteger`: values outside `[min, max]` are refused.
    pub fn set_integer(&mut self, vrs: Option<&[u32]>, values: Option<&[i32]>) -> Status {
        self.set_values(
            Func::SetInteger,
            BaseType::Integer,
            vrs,
            values,
            |_, var, _, x| {
                if let crate::description::VarType::Integer { min, max, .. } = var.kind
                    && (min.is_some_and(|lo| *x < lo) || max.is_some_and(|hi| *x > hi))
                {
                    return Err(format!(
                        "value {x} for variable \"{}\" (vr {}) is outside its range [min, max] = [{}, {}]",
                        var.name,
                        var.value_reference,
                        min.map_or("-inf".into(), |v| v.to_string()),
                        max.map_or("inf".into(), |v| v.to_string())
                    ));
                }
                Ok(())
            },
            |s, slot, x| s.set_integer_at(slot, *x),
        )
    }

    /// `fmi2SetBoolean` (any non-zero value is true).
    pub fn set_boolean(&mut self, vrs: Option<&[u32]>, values: Option<&[fmi2Boolean]>) -> Status {
        self.set_values(
            Func::SetBoolean,
            BaseType::Boolean,
            vrs,
            values,
            |_, _, _, _| Ok(()),
            |s, slot, x| s.set_boolean_at(slot, *x != fmi2False),
        )
    }

    /// `fmi2SetString`; an element is `None` for a NULL pointer.
    pub fn set_string(&mut self, vrs: Option<&[u32]>, values: Option<&[Option<String>]>) -> Status {
        self.set_values(
            Func::SetString,
            BaseType::String,
            vrs,
            values,
            |_, _, i, x| match x {
                Some(_) => Ok(()),
                None => Err(format!("value[{i}] is NULL")),
            },
            |s, slot, x| s.set_string_at(slot, x.as_deref().unwrap_or("")),
        )
    }

    // ---------------------------------------------------------------------------------------
    // Co-Simulation

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, tc: f64, h: f64) -> Status {
        const FN: Func = Func::DoStep;
        guard!(self, FN);
        if !(h.is_finite() && h > 0.0) {
            return self.fail(FN, Status::Error, format!("communicationStepSize must be finite and > 0, but is {h}"));
        }
        if !tc.is_finite() {
            return self.fail(FN, Status::Error, format!("currentCommunicationPoint must be finite, but is {tc}"));
        }
        let tol = time_tolerance(self.time, tc, h);
        if (tc - self.time).abs() > tol {
            return self.fail(
                FN,
                Status::Error,
                format!(
                    "currentCommunicationPoint {tc} is not the end of the previous communication step, {} (difference {:e}, tolerance {tol:e})",
                    self.time,
                    tc - self.time
                ),
            );
        }
        let end = tc + h;
        if let Some(stop) = self.setup.stop_time
            && end > stop + time_tolerance(end, stop, h)
        {
            return self.fail(FN, Status::Error, format!("the step from {tc} to {end} ends after stopTime {stop}"));
        }
        if !self.desc.capabilities.can_handle_variable_communication_step_size {
            match self.fixed_step {
                Some(h0) if (h - h0).abs() > time_tolerance(h, h0, 0.0) => {
                    return self.fail(
                        FN,
                        Status::Error,
                        format!(
                            "communicationStepSize {h} differs from the first step size {h0} (canHandleVariableCommunicationStepSize=\"false\")"
                        ),
                    );
                }
                Some(_) => {}
                None => self.fixed_step = Some(h),
            }
        }
        self.store.save_numeric(&mut self.backup);
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), tc);
        let r = self.model.do_step(&mut self.store, tc, h, &mut ctx);
        let warned = ctx.warned();
        match r {
            Ok(()) => {
                self.time = end;
                self.store.set_time(end);
                self.store.clear_derivatives();
                self.dirty = false;
                self.deferred_stale = true;
                Self::ok_or_warning(warned)
            }
            Err(e) => {
                self.store.restore_numeric(&self.backup);
                if e.status() == Status::Discard {
                    self.state = S::StepFailed;
                    self.terminated = e.terminates();
                }
                self.model_failed(FN, e, true)
            }
        }
    }

    /// `fmi2CancelStep`: never legal (steps are synchronous).
    pub fn cancel_step(&mut self) -> Status {
        const FN: Func = Func::CancelStep;
        if FN.allowed_in(self.state) {
            return Status::Ok;
        }
        if self.state == S::Fatal {
            guard!(self, FN);
        }
        let msg = format!(
            "can only be called while fmi2DoStep is pending (after it returned fmi2Pending); this FMU completes every step synchronously (state {})",
            self.state
        );
        self.fail(FN, Status::Error, msg)
    }

    /// `fmi2SetRealInputDerivatives`: the first and second time derivatives of continuous Real
    /// inputs at the current communication point, for the next step only (a step forgets them);
    /// the outputs are brought up to date at the next get, as after `fmi2SetReal`.
    /// Higher orders are accepted and not used. Refused (fmi2Error, nothing changed) without
    /// `canInterpolateInputs`, for a variable that is not a continuous Real input, an order
    /// below 1 or a value that is not finite.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: Option<&[u32]>,
        orders: Option<&[i32]>,
        values: Option<&[f64]>,
    ) -> Status {
        const FN: Func = Func::SetRealInputDerivatives;
        guard!(self, FN);
        if let Err(s) = self.require(
            FN,
            self.desc.capabilities.can_interpolate_inputs,
            "not supported: this FMU cannot interpolate inputs (canInterpolateInputs=\"false\")",
        ) {
            return s;
        }
        let vrs = arg!(self, FN, vrs, "vr[]");
        let orders = arg!(self, FN, orders, "order[]");
        let values = arg!(self, FN, values, "value[]");
        for ((vr, order), x) in vrs.iter().zip(orders).zip(values) {
            let Some(slot) = self.store.slot(BaseType::Real, *vr) else {
                return self.unknown_vr(FN, BaseType::Real, *vr);
            };
            let var = self.store.variable_of_slot(BaseType::Real, slot);
            if var.causality != Causality::Input || var.variability != Variability::Continuous {
                let msg = format!(
                    "variable \"{}\" (vr {vr}) is not a continuous Real input: only those have input derivatives",
                    var.name
                );
                return self.fail(FN, Status::Error, msg);
            }
            if *order < 1 {
                let msg =
                    format!("order {order} for variable \"{}\" (vr {vr}) is outside the allowed range >= 1", var.name);
                return self.fail(FN, Status::Error, msg);
            }
            if !x.is_finite() {
                let msg = format!(
                    "derivative of order {order} = {x} for variable \"{}\" (vr {vr}) is not finite (allowed: finite values)",
                    var.name
                );
                return self.fail(FN, Status::Error, msg);
            }
        }
        for ((vr, order), x) in vrs.iter().zip(orders).zip(values) {
            if *order <= 2 {
                let slot = self.store.slot(BaseType::Real, *vr).expect("checked above");
                self.store.set_real_derivative_at(slot, *order as usize, *x);
            }
        }
        // Outputs may depend on the inputs' rates (a damper driven by an input): the next get
        // brings them up to date.
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    /// `fmi2GetRealOutputDerivatives`: time derivatives of Real outputs at the current time, up
    /// to `maxOutputDerivativeOrder`, from [`Model::output_derivative`].
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: Option<&[u32]>,
        orders: Option<&[i32]>,
        out: Option<Out<'_, f64>>,
    ) -> Status {
        const FN: Func = Func::GetRealOutputDerivatives;
        guard!(self, FN);
        let max = self.desc.capabilities.max_output_derivative_order;
        let msg = "not supported: this FMU does not compute output derivatives (maxOutputDerivativeOrder=\"0\")";
        if let Err(s) = self.require(FN, max > 0, msg) {
            return s;
        }
        let vrs = arg!(self, FN, vrs, "vr[]");
        let orders = arg!(self, FN, orders, "order[]");
        let mut out = arg!(self, FN, out, "value[]");
        for (vr, order) in vrs.iter().zip(orders) {
            let Some(slot) = self.store.slot(BaseType::Real, *vr) else {
                return self.unknown_vr(FN, BaseType::Real, *vr);
            };
            let var = self.store.variable_of_slot(BaseType::Real, slot);
            if var.causality != Causality::Output {
                let msg = format!("variable \"{}\" (vr {vr}) is not an output", var.name);
                return self.fail(FN, Status::Error, msg);
            }
            if *order < 1 || *order as u32 > max {
                let msg = format!(
                    "order {order} for output \"{}\" (vr {vr}) is outside the allowed range [1, {max}] (maxOutputDerivativeOrder)",
                    var.name
                );
                return self.fail(FN, Status::Error, msg);
            }
        }
        let mut status = match self.refresh(FN) {
            Ok(s) => s,
            Err(s) => return s,
        };
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        for (i, (vr, order)) in vrs.iter().zip(orders).enumerate().take(out.len()) {
            match self.model.output_derivative(&self.store, *vr, *order as u32, &mut ctx) {
                Ok(x) => out.set(i, x),
                Err(e) => return self.model_failed(FN, e, false),
            }
        }
        if ctx.warned() {
            status = Status::Warning;
        }
        status
    }

    /// `fmi2GetDirectionalDerivative`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        dv_known: Option<&[f64]>,
        dv_unknown: Option<Out<'_, f64>>,
    ) -> Status {
        const FN: Func = Func::GetDirectionalDerivative;
        guard!(self, FN);
        if let Err(s) = self.require(FN, self.desc.capabilities.provides_directional_derivative, "not supported: this FMU does not provide directional derivatives (providesDirectionalDerivative=\"false\")") {
            return s;
        }
        let unknowns = arg!(self, FN, unknowns, "vUnknown_ref[]");
        let knowns = arg!(self, FN, knowns, "vKnown_ref[]");
        let dv_known = arg!(self, FN, dv_known, "dvKnown[]");
        let mut dv_unknown = arg!(self, FN, dv_unknown, "dvUnknown[]");
        if let Some(vr) = unknowns.iter().chain(knowns).find(|vr| self.store.slot(BaseType::Real, **vr).is_none()) {
            return self.unknown_vr(FN, BaseType::Real, *vr);
        }
        let status = match self.refresh(FN) {
            Ok(s) => s,
            Err(s) => return s,
        };
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        let mut result = vec![0.0; unknowns.len()];
        let r = self.model.directional_derivative(&mut self.store, unknowns, knowns, dv_known, &mut result, &mut ctx);
        let warned = ctx.warned();
        match r {
            Ok(()) => {
                dv_unknown.copy_from(&result);
                status.max(Self::ok_or_warning(warned))
            }
            Err(e) => self.model_failed(FN, e, false),
        }
    }

    #[allow(non_upper_case_globals)]
    fn status_unavailable(&mut self, f: Func, kind: fmi2StatusKind) -> Status {
        let what = match kind {
            fmi2DoStepStatus => "fmi2DoStepStatus",
            fmi2PendingStatus => "fmi2PendingStatus",
            fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
            fmi2Terminated => "fmi2Terminated",
            k => {
                return self.fail(f, Status::Error, format!("unknown fmi2StatusKind {k}"));
            }
        };
        self.fail(
            f,
            Status::Discard,
            format!(
                "{what} is not available through this function (fmi2DoStepStatus and fmi2PendingStatus only exist while fmi2DoStep is pending, which never happens here; use fmi2GetRealStatus for fmi2LastSuccessfulTime and fmi2GetBooleanStatus for fmi2Terminated)"
            ),
        )
    }

    /// The `fmi2Get*Status` functions: `known` is the one status kind the function answers, with
    /// its value; any other kind is unavailable.
    fn status<V>(
        &mut self,
        f: Func,
        kind: fmi2StatusKind,
        out: Option<Out<'_, V>>,
        known: Option<(fmi2StatusKind, V)>,
    ) -> Status {
        guard!(self, f);
        let mut out = arg!(self, f, out, "value");
        match known {
            Some((k, value)) if k == kind => {
                out.set(0, value);
                Status::Ok
            }
            _ => self.status_unavailable(f, kind),
        }
    }

    /// `fmi2GetStatus`.
    pub fn get_status(&mut self, kind: fmi2StatusKind, out: Option<Out<'_, fmi2Status>>) -> Status {
        self.status(Func::GetStatus, kind, out, None)
    }

    /// `fmi2GetRealStatus`: fmi2LastSuccessfulTime is the end of the last successful step.
    pub fn get_real_status(&mut self, kind: fmi2StatusKind, out: Option<Out<'_, fmi2Real>>) -> Status {
        self.status(Func::GetRealStatus, kind, out, Some((fmi2LastSuccessfulTime, self.time)))
    }

    /// `fmi2GetIntegerStatus`: no integer status exists.
    pub fn get_integer_status(&mut self, kind: fmi2StatusKind, out: Option<Out<'_, i32>>) -> Status {
        self.status(Func::GetIntegerStatus, kind, out, None)
    }

    /// `fmi2GetBooleanStatus`: fmi2Terminated tells whether the model asked to end the
    /// simulation.
    pub fn get_boolean_status(&mut self, kind: fmi2StatusKind, out: Option<Out<'_, fmi2Boolean>>) -> Status {
        let terminated = if self.terminated { fmi2True } else { fmi2False };
        self.status(Func::GetBooleanStatus, kind, out, Some((fmi2Terminated, terminated)))
    }

    /// `fmi2GetStringStatus`: fmi2PendingStatus only exists while a step is pending.
    pub fn get_string_status(&mut self, kind: fmi2StatusKind, out: Option<Out<'_, *const c_char>>) -> Status {
        self.status(Func::GetStringStatus, kind, out, None)
    }

    // ---------------------------------------------------------------------------------------
    // FMU state

    fn check_capability(&mut self, f: Func, serialize: bool) -> Result<(), Status> {
        let caps = self.desc.capabilities;
        self.require(f, caps.can_get_and_set_fmu_state, "not supported: canGetAndSetFMUstate=\"false\"")?;
        self.require(f, !serialize || caps.can_serialize_fmu_state, "not supported: canSerializeFMUstate=\"false\"")
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            time: self.time,
            setup: self.setup,
            fixed_step: self.fixed_step,
            dirty: self.dirty,
            terminated: self.terminated,
            store: self.store.clone(),
            model: self.model.clone(),
            bytes: None,
        }
    }

    fn unknown_state(&mut self, f: Func, handle: fmi2FMUstate) -> Status {
        self.fail(f, Status::Error, format!("FMUstate {handle:p} was not created by this instance or has been freed"))
    }

    /// Stores a snapshot behind `*slot`: a new one if `*slot` is NULL, else overwriting the
    /// snapshot it points to.
    fn store_snapshot(&mut self, f: Func, slot: &mut fmi2FMUstate, snap: Snapshot<M>) -> Status {
        if slot.is_null() {
            let mut b = Box::new(snap);
            let handle: fmi2FMUstate = (&mut *b as *mut Snapshot<M>).cast();
            self.snapshots.insert(handle.addr(), b);
            *slot = handle;
            Status::Ok
        } else {
            match self.snapshots.get_mut(&slot.addr()) {
                Some(existing) => {
                    **existing = snap;
                    Status::Ok
                }
                None => self.unknown_state(f, *slot),
            }
        }
    }

    /// `fmi2GetFMUstate`.
    pub fn get_fmu_state(&mut self, slot: Option<&mut fmi2FMUstate>) -> Status {
        const FN: Func = Func::GetFMUstate;
        guard!(self, FN);
        if let Err(s) = self.check_capability(FN, false) {
            return s;
        }
        let slot = arg!(self, FN, slot, "FMUstate");
        // The snapshot's store is complete: a restored state has its deferred outputs.
        let status = match self.settle_deferred(FN) {
            Ok(s) => s,
            Err(s) => return s,
        };
        let snap = self.snapshot();
        let stored = self.store_snapshot(FN, slot, snap);
        if stored == Status::Ok { status } else { stored }
    }

    /// `fmi2SetFMUstate`: restores everything, including the FMI state the snapshot was taken
    /// in (so it also revives an instance in the Error state).
    pub fn set_fmu_state(&mut self, handle: fmi2FMUstate) -> Status {
        const FN: Func = Func::SetFMUstate;
        guard!(self, FN);
        if let Err(s) = self.check_capability(FN, false) {
            return s;
        }
        if handle.is_null() {
            return self.fail(FN, Status::Error, "argument FMUstate must not be NULL");
        }
        let Some(snap) = self.snapshots.get(&handle.addr()) else {
            return self.unknown_state(FN, handle);
        };
        let Snapshot { state, time, setup, fixed_step, dirty, terminated, store, model, bytes: _ } = &**snap;
        self.state = *state;
        self.time = *time;
        self.setup = *setup;
        self.fixed_step = *fixed_step;
        self.dirty = *dirty;
        self.terminated = *terminated;
        self.store.clone_from(store);
        self.model.clone_from(model);
        self.deferred_stale = false;
        Status::Ok
    }

    /// `fmi2FreeFMUstate`: frees `*slot` (NULL is a no-op) and sets it to NULL.
    pub fn free_fmu_state(&mut self, slot: Option<&mut fmi2FMUstate>) -> Status {
        const FN: Func = Func::FreeFMUstate;
        guard!(self, FN);
        let slot = arg!(self, FN, slot, "FMUstate");
        if slot.is_null() {
            return Status::Ok;
        }
        if self.snapshots.remove(&slot.addr()).is_none() {
            return self.unknown_state(FN, *slot);
        }
        *slot = std::ptr::null_mut();
        Status::Ok
    }

    fn serialized(&mut self, f: Func, handle: fmi2FMUstate) -> Result<&[u8], Status> {
        if handle.is_null() {
            return Err(self.fail(f, Status::Error, "argument FMUstate must not be NULL"));
        }
        if !self.snapshots.contains_key(&handle.addr()) {
            return Err(self.unknown_state(f, handle));
        }
        let guid = &self.guid;
        let snap = self.snapshots.get_mut(&handle.addr()).expect("checked above");
        if snap.bytes.is_none() {
            snap.bytes = Some(state::encode(snap, guid));
        }
        Ok(snap.bytes.as_deref().expect("just computed"))
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_fmu_state_size(&mut self, handle: fmi2FMUstate, size: Option<Out<'_, usize>>) -> Status {
        const FN: Func = Func::SerializedFMUstateSize;
        guard!(self, FN);
        if let Err(s) = self.check_capability(FN, true) {
            return s;
        }
        let mut size = arg!(self, FN, size, "size");
        match self.serialized(FN, handle) {
            Ok(b) => {
                size.set(0, b.len());
                Status::Ok
            }
            Err(s) => s,
        }
    }

    /// `fmi2SerializeFMUstate`: `buffer` must be exactly `fmi2SerializedFMUstateSize` long.
    pub fn serialize_fmu_state(&mut self, handle: fmi2FMUstate, buffer: Option<Out<'_, u8>>) -> Status {
        const FN: Func = Func::SerializeFMUstate;
        guard!(self, FN);
        if let Err(s) = self.check_capability(FN, true) {
            return s;
        }
        let mut buffer = arg!(self, FN, buffer, "serializedState[]");
        let bytes = match self.serialized(FN, handle) {
            Ok(b) => b,
            Err(s) => return s,
        };
        if bytes.len() != buffer.len() {
            let msg = format!(
                "size is {} but the serialized FMU state has {} bytes (see fmi2SerializedFMUstateSize)",
                buffer.len(),
                bytes.len()
            );
            return self.fail(FN, Status::Error, msg);
        }
        buffer.copy_from(bytes);
        Status::Ok
    }

    /// `fmi2DeSerializeFMUstate`: a new snapshot if `*slot` is NULL, else overwrites it.
    pub fn deserialize_fmu_state(&mut self, bytes: Option<&[u8]>, slot: Option<&mut fmi2FMUstate>) -> Status {
        const FN: Func = Func::DeSerializeFMUstate;
        guard!(self, FN);
        if let Err(s) = self.check_capability(FN, true) {
            return s;
        }
        let bytes = arg!(self, FN, bytes, "serializedState[]");
        let slot = arg!(self, FN, slot, "FMUstate");
        if !slot.is_null() && !self.snapshots.contains_key(&slot.addr()) {
            return self.unknown_state(FN, *slot);
        }
        let mut ctx = Context::new(&self.logger, &self.name, self.resource_location.as_deref(), self.time);
        let r = state::decode::<M>(bytes, self.desc, &self.guid, &mut ctx);
        match r {
            Ok(snap) => self.store_snapshot(FN, slot, snap),
            Err(DecodeError::Format(m)) => self.fail(FN, Status::Error, m),
            Err(DecodeError::Model(e)) => self.model_failed(FN, e, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{Causality as C, LogCategory, ScalarVariable, Variability as V};
    use std::cell::RefCell;
    use std::rc::Rc;

    // A first-order lag y' = (u - y) / tau, integrated exactly over each step; `rate` = 1/tau
    // is a calculated parameter; `n` counts steps; `gain` is tunable; `fail_at` makes a step
    // starting at or after it fail (Discard, or Error when negative).
    static VARS: &[ScalarVariable] = &[
        ScalarVariable::real("tau", 0, C::Parameter, V::Fixed).start(0.5).min(1e-6),
        ScalarVariable::real("u", 1, C::Input, V::Continuous).start(1.0).min(-10.0).max(10.0),
        ScalarVariable::real("y", 2, C::Output, V::Continuous).depends_on(&[]).initially_depends_on(&[3, 4]),
        ScalarVariable::real("y0", 3, C::Parameter, V::Fixed).start(0.0),
        ScalarVariable::real("gain", 4, C::Parameter, V::Tunable).start(1.0),
        ScalarVariable::real("rate", 5, C::CalculatedParameter, V::Fixed),
        ScalarVariable::real("fail_at", 6, C::Parameter, V::Fixed).start(1e300),
        ScalarVariable::integer("n", 0, C::Output, V::Discrete),
        ScalarVariable::string("label", 0, C::Parameter, V::Fixed).start_string("lag"),
        ScalarVariable::boolean("hold", 0, C::Input, V::Discrete).start_boolean(false),
        ScalarVariable::real("k", 7, C::Local, V::Constant).start(3.0),
    ];
    static DESC: ModelDescription =
        ModelDescription::new("Lag", "Lag", VARS).log_categories(&[LogCategory::new("logModel", "model")]);

    #[derive(Clone, Debug)]
    struct Lag {
        y: f64,
        n: i32,
    }

    impl Lag {
        fn publish(&self, v: &mut Store) {
            v.set_real(2, v.real(4) * self.y);
            v.set_integer(0, self.n);
        }
    }

    impl Model for Lag {
        fn description() -> &'static ModelDescription {
            &DESC
        }
        fn new() -> Self {
            Lag { y: 0.0, n: 0 }
        }
        fn exit_initialization_mode(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
            self.y = v.real(3);
            v.set_real(5, 1.0 / v.real(0));
            self.publish(v);
            ctx.log("logModel", Status::Ok, "initialized");
            Ok(())
        }
        fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            if v.real(4) < 0.0 {
                return Err(ModelError::error("negative gain"));
            }
            v.set_real(5, 1.0 / v.real(0));
            self.publish(v);
            Ok(())
        }
        fn do_step(&mut self, v: &mut Store, t: f64, h: f64, ctx: &mut Context<'_>) -> Result<(), ModelError> {
            let fail_at = v.real(6);
            // Scribble on an output before failing: the layer must undo it.
            v.set_real(2, -99.0);
            if t >= fail_at.abs() {
                return Err(if fail_at > 0.0 {
                    ModelError::discard("step rejected")
                } else {
                    ModelError::terminate("stop requested")
                });
            }
            if v.real(1) > 5.0 {
                ctx.log("logModel", Status::Warning, "large input");
            }
            if !v.boolean(0) {
                let a = (-h / v.real(0)).exp();
                self.y = v.real(1) + (self.y - v.real(1)) * a;
            }
            self.n += 1;
            self.publish(v);
            Ok(())
        }
        fn save_state(&self, out: &mut Vec<u8>) {
            out.extend_from_slice(&self.y.to_bits().to_le_bytes());
            out.extend_from_slice(&self.n.to_le_bytes());
        }
        fn restore_state(_: &Store, b: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
            if b.len() != 12 {
                return Err(ModelError::error("bad payload"));
            }
            Ok(Lag {
                y: f64::from_le_bytes(b[..8].try_into().unwrap()),
                n: i32::from_le_bytes(b[8..].try_into().unwrap()),
            })
        }
    }

    type Log = Rc<RefCell<Vec<(Status, String, String)>>>;

    fn o<T>(x: &mut [T]) -> Option<Out<'_, T>> {
        Some(Out::from(x))
    }

    fn o1<T>(x: &mut T) -> Option<Out<'_, T>> {
        Some(Out::from(x))
    }

    fn new_instance(logging_on: bool) -> (Instance<Lag>, Log) {
        let log: Log = Rc::default();
        let l2 = Rc::clone(&log);
        let sink: Sink = Box::new(move |s, c, m| l2.borrow_mut().push((s, c.into(), m.into())));
        let inst = Instance::<Lag>::instantiate(
            InstantiateArgs {
                name: Some("lag1".into()),
                fmu_type: fmi2CoSimulation,
                guid: Some(DESC.guid()),
                resource_location: None,
                logging_on,
            },
            Some(sink),
        )
        .expect("instantiate");
        (inst, log)
    }

    fn last(log: &Log) -> String {
        log.borrow().last().map(|x| x.2.clone()).unwrap_or_default()
    }

    fn ready() -> (Instance<Lag>, Log) {
        let (mut i, log) = new_instance(false);
        assert_eq!(i.setup_experiment(None, 0.0, Some(10.0)), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, log)
    }

    fn y(i: &mut Instance<Lag>) -> f64 {
        let mut out = [0.0];
        assert_eq!(i.get_real(Some(&[2]), o(&mut out)), Status::Ok);
        out[0]
    }

    #[test]
    fn masks_match_the_reference_fmus() {
        assert!(Func::DoStep.allowed_in(S::StepComplete));
        assert!(!Func::DoStep.allowed_in(S::StepFailed));
        assert!(Func::GetReal.allowed_in(S::Error));
        assert!(!Func::GetReal.allowed_in(S::Instantiated));
        assert!(Func::SetFMUstate.allowed_in(S::Error));
        assert!(!Func::GetFMUstate.allowed_in(S::Error));
        assert!(Func::Reset.allowed_in(S::Error) && !Func::Reset.allowed_in(S::Fatal));
        assert!(Func::FreeInstance.allowed_in(S::Fatal));
        for f in [Func::GetReal, Func::SetReal, Func::Reset, Func::SetFMUstate, Func::DoStep] {
            assert!(!f.allowed_in(S::Fatal), "{f:?}");
        }
        assert!(Func::GetBooleanStatus.allowed_in(S::StepFailed));
        assert!(Func::Terminate.allowed_in(S::StepFailed));
    }

    #[test]
    fn instantiate_refusals_are_logged() {
        let try_with = |name: Option<&str>, ty, guid: Option<String>| {
            let log: Log = Rc::default();
            let l2 = Rc::clone(&log);
            let sink: Sink = Box::new(move |s, c, m| l2.borrow_mut().push((s, c.into(), m.into())));
            let r = Instance::<Lag>::instantiate(
                InstantiateArgs {
                    name: name.map(Into::into),
                    fmu_type: ty,
                    guid,
                    resource_location: None,
                    logging_on: false,
                },
                Some(sink),
            );
            (r.is_some(), last(&log))
        };
        let g = Some(DESC.guid());
        assert!(try_with(Some("a"), fmi2CoSimulation, g.clone()).0);
        let (ok, msg) = try_with(Some("a"), fmi2CoSimulation, Some("{nope}".into()));
        assert!(!ok && msg.contains("wrong GUID {nope}"), "{msg}");
        let (ok, msg) = try_with(None, fmi2CoSimulation, g.clone());
        assert!(!ok && msg.contains("instanceName must not be NULL"), "{msg}");
        let (ok, msg) = try_with(Some(""), fmi2CoSimulation, g.clone());
        assert!(!ok && msg.contains("instanceName must not be empty"), "{msg}");
        let (ok, msg) = try_with(Some("a"), 0, g.clone());
        assert!(!ok && msg.contains("fmuType is 0"), "{msg}");
        let (ok, msg) = try_with(Some("a"), fmi2CoSimulation, None);
        assert!(!ok && msg.contains("fmuGUID must not be NULL"), "{msg}");
    }

    #[test]
    fn a_normal_run_matches_the_closed_form() {
        let (mut i, log) = ready();
        assert_eq!(y(&mut i), 0.0);
        let mut rate = [0.0];
        assert_eq!(i.get_real(Some(&[5]), o(&mut rate)), Status::Ok);
        assert_eq!(rate[0], 2.0);
        let h = 0.1;
        for k in 0..10 {
            assert_eq!(i.do_step(k as f64 * h, h), Status::Ok);
        }
        let expected = 1.0 - (-1.0f64 / 0.5).exp();
        assert!((y(&mut i) - expected).abs() < 1e-12);
        let mut n = [0];
        assert_eq!(i.get_integer(Some(&[0]), o(&mut n)), Status::Ok);
        assert_eq!(n[0], 10);
        assert!((i.time() - 1.0).abs() < 1e-12);
        assert!(log.borrow().is_empty(), "logging is off and nothing failed: {:?}", log.borrow());
        assert_eq!(i.terminate(), Status::Ok);
        assert_eq!(i.state(), S::Terminated);
        assert!((y(&mut i) - expected).abs() < 1e-12, "getters work after terminate");
    }

    #[test]
    fn debug_messages_follow_logging_on() {
        let (mut i, log) = new_instance(true);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        assert_eq!(log.borrow()[0], (Status::Ok, "logModel".into(), "initialized".into()));
    }

    #[test]
    fn illegal_sequences_name_function_and_state() {
        let (mut i, log) = new_instance(false);
        assert_eq!(i.do_step(0.0, 0.1), Status::Error);
        assert!(
            last(&log).starts_with("fmi2DoStep: illegal call sequence: not allowed in state Instantiated"),
            "{}",
            last(&log)
        );
        assert_eq!(i.state(), S::Error);
        // In Error: getters are allowed (nothing to refresh), most else is not.
        assert_eq!(i.enter_initialization_mode(), Status::Error);
        assert!(last(&log).contains("not allowed in state Error"));
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.state(), S::Instantiated);
        assert_eq!(i.exit_initialization_mode(), Status::Error);
        assert!(last(&log).starts_with("fmi2ExitInitializationMode: illegal call sequence"));
    }

    #[test]
    fn set_rules() {
        let (mut i, log) = new_instance(false);
        // Instantiated: parameters and inputs yes, outputs/calculated/constants never.
        assert_eq!(i.set_real(Some(&[0, 1]), Some(&[0.25, 2.0])), Status::Ok);
        for (vr, what) in [
            (2, "it is computed by the FMU (causality=\"output\""),
            (5, "it is computed by the FMU (causality=\"calculatedParameter\""),
            (7, "it is a constant"),
        ] {
            let (mut j, log) = new_instance(false);
            assert_eq!(j.set_real(Some(&[vr]), Some(&[1.0])), Status::Error);
            assert!(last(&log).contains(what), "{}", last(&log));
            assert_eq!(j.state(), S::Error);
        }
        i.enter_initialization_mode();
        assert_eq!(i.set_real(Some(&[0]), Some(&[0.5])), Status::Ok);
        i.exit_initialization_mode();
        // StepComplete: fixed parameter refused, tunable accepted, input accepted.
        assert_eq!(i.set_real(Some(&[4]), Some(&[2.0])), Status::Ok);
        assert_eq!(i.set_real(Some(&[1]), Some(&[3.0])), Status::Ok);
        assert_eq!(y(&mut i), 0.0);
        assert_eq!(i.set_real(Some(&[0]), Some(&[1.0])), Status::Error);
        assert!(
            last(&log).contains("cannot set variable \"tau\" (vr 0) in state StepComplete: a fixed parameter can only be set in Instantiated or InitializationMode"),
            "{}",
            last(&log)
        );
    }

    #[test]
    fn set_is_atomic_and_checks_values() {
        let (mut i, log) = ready();
        assert_eq!(i.set_real(Some(&[1, 1]), Some(&[2.0, f64::NAN])), Status::Error);
        assert_eq!(
            last(&log),
            "fmi2SetReal: value NaN for variable \"u\" (vr 1) is not a number (allowed: finite values in [min, max] = [-10, 10])"
        );
        let (mut i, log) = ready();
        assert_eq!(i.set_real(Some(&[1]), Some(&[f64::NEG_INFINITY])), Status::Error);
        assert_eq!(
            last(&log),
            "fmi2SetReal: value -inf for variable \"u\" (vr 1) is not finite (allowed: finite values in [min, max] = [-10, 10])"
        );
        let (mut i, log) = ready();
        assert_eq!(i.set_real(Some(&[1, 99]), Some(&[2.0, 1.0])), Status::Error);
        assert_eq!(last(&log), "fmi2SetReal: unknown value reference 99: Lag has no Real variable with it");
        // The first value of the refused call was not applied.
        let mut u = [0.0];
        assert_eq!(i.get_real(Some(&[1]), o(&mut u)), Status::Ok);
        assert_eq!(u[0], 1.0);
        let (mut i, log) = ready();
        assert_eq!(i.set_real(Some(&[1]), Some(&[11.0])), Status::Error);
        assert_eq!(
            last(&log),
            "fmi2SetReal: value 11 for variable \"u\" (vr 1) is outside its range [min, max] = [-10, 10]"
        );
        let (mut i, log) = ready();
        assert_eq!(i.set_string(Some(&[0]), Some(&[None])), Status::Error);
        assert!(last(&log).contains("not allowed in state") || last(&log).contains("cannot set"), "{}", last(&log));
        let (mut i, log) = new_instance(false);
        assert_eq!(i.set_string(Some(&[0]), Some(&[None])), Status::Error);
        assert_eq!(last(&log), "fmi2SetString: value[0] is NULL");
        let (mut i, _) = new_instance(false);
        assert_eq!(i.set_string(Some(&[0]), Some(&[Some("new".into())])), Status::Ok);
        i.enter_initialization_mode();
        let mut p = [std::ptr::null()];
        assert_eq!(i.get_string(Some(&[0]), o(&mut p)), Status::Ok);
        assert_eq!(i.store.string(0), "new");
        assert_eq!(p[0], i.store.string_at(0).as_ptr());
    }

    #[test]
    fn null_arguments_and_empty_calls() {
        let (mut i, log) = ready();
        assert_eq!(i.get_real(Some(&[]), o(&mut [])), Status::Ok);
        assert_eq!(i.set_real(Some(&[]), Some(&[])), Status::Ok);
        assert_eq!(i.get_real(None, o(&mut [0.0])), Status::Error);
        assert_eq!(last(&log), "fmi2GetReal: argument vr[] must not be NULL or misaligned");
    }

    // A counter n (n' = 1 per step) with a deferred output sq = n^2 whose computations are
    // counted, for the deferred-output protocol.
    static SQ_VARS: &[ScalarVariable] = &[
        ScalarVariable::real("n", 0, C::Output, V::Continuous).depends_on(&[]),
        ScalarVariable::real("sq", 1, C::Output, V::Continuous).depends_on(&[]),
    ];
    static SQ_DESC: ModelDescription = ModelDescription::new("Sq", "Sq", SQ_VARS);

    #[derive(Clone, Debug)]
    struct Sq {
        n: f64,
        computed: std::sync::Arc<std::sync::atomic::AtomicU32>,
    }

    impl Model for Sq {
        const DEFERRED_OUTPUTS: &'static [u32] = &[1];
        fn description() -> &'static ModelDescription {
            &SQ_DESC
        }
        fn new() -> Self {
            Sq { n: 0.0, computed: Default::default() }
        }
        fn exit_initialization_mode(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            v.set_real(0, self.n);
            Ok(())
        }
        fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            v.set_real(0, self.n);
            Ok(())
        }
        fn do_step(&mut self, v: &mut Store, _: f64, _: f64, _: &mut Context<'_>) -> Result<(), ModelError> {
            self.n += 1.0;
            v.set_real(0, self.n);
            Ok(())
        }
        fn deferred_outputs(&self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            self.computed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            v.set_real(1, self.n * self.n);
            Ok(())
        }
        fn save_state(&self, out: &mut Vec<u8>) {
            out.extend_from_slice(&self.n.to_le_bytes());
        }
        fn restore_state(_: &Store, b: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
            Ok(Sq {
                n: f64::from_le_bytes(b.try_into().map_err(|_| ModelError::error("bad payload"))?),
                computed: Default::default(),
            })
        }
    }

    #[test]
    fn deferred_outputs_are_computed_when_read_once_per_state_and_kept_in_fmu_states() {
        let mut i = Instance::<Sq>::instantiate(
            InstantiateArgs {
                name: Some("sq".into()),
                fmu_type: fmi2CoSimulation,
                guid: Some(SQ_DESC.guid()),
                resource_location: None,
                logging_on: false,
            },
            None,
        )
        .expect("instantiate");
        let computed = std::sync::Arc::clone(&i.model.computed);
        let computed = move || computed.load(std::sync::atomic::Ordering::Relaxed);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        let get = |i: &mut Instance<Sq>, vr: u32| {
            let mut out = [0.0];
            assert_eq!(i.get_real(Some(&[vr]), o(&mut out)), Status::Ok);
            out[0]
        };
        // Steps that nobody reads sq after compute nothing; reading n alone computes nothing.
        for k in 0..5 {
            assert_eq!(i.do_step(f64::from(k), 1.0), Status::Ok);
            assert_eq!(get(&mut i, 0), f64::from(k + 1));
        }
        assert_eq!(computed(), 0);
        // Read: computed once for this state, however often it is read.
        assert_eq!(get(&mut i, 1), 25.0);
        assert_eq!(get(&mut i, 1), 25.0);
        assert_eq!(computed(), 1);
        assert_eq!(i.do_step(5.0, 1.0), Status::Ok);
        assert_eq!(get(&mut i, 1), 36.0);
        assert_eq!(computed(), 2);
        // An FMU state taken after unread steps holds the value of its own state.
        assert_eq!(i.do_step(6.0, 1.0), Status::Ok);
        let mut slot: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.get_fmu_state(Some(&mut slot)), Status::Ok);
        assert_eq!(computed(), 3, "computed for the snapshot");
        assert_eq!(i.do_step(7.0, 1.0), Status::Ok);
        assert_eq!(get(&mut i, 1), 64.0);
        assert_eq!(i.set_fmu_state(slot), Status::Ok);
        assert_eq!(get(&mut i, 1), 49.0, "the restored state's value");
        assert_eq!(i.free_fmu_state(Some(&mut slot)), Status::Ok);
    }

    #[test]
    fn lazy_update_after_set() {
        let (mut i, _) = ready();
        i.do_step(0.0, 0.1);
        let y1 = y(&mut i);
        assert_eq!(i.set_real(Some(&[4]), Some(&[2.0])), Status::Ok);
        assert_eq!(y(&mut i), 2.0 * y1, "the get refreshed the outputs");
        assert_eq!(i.set_real(Some(&[4]), Some(&[-1.0])), Status::Ok);
        let mut out = [0.0];
        assert_eq!(i.get_real(Some(&[2]), o(&mut out)), Status::Error);
        assert_eq!(i.state(), S::Error);
    }

    #[test]
    fn step_checks() {
        let (mut i, log) = ready();
        assert_eq!(i.do_step(0.0, 0.0), Status::Error);
        assert_eq!(last(&log), "fmi2DoStep: communicationStepSize must be finite and > 0, but is 0");
        let (mut i, log) = ready();
        assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
        assert!(last(&log).contains("but is NaN"));
        let (mut i, log) = ready();
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        assert_eq!(i.do_step(0.2, 0.1), Status::Error);
        assert!(
            last(&log).starts_with(
                "fmi2DoStep: currentCommunicationPoint 0.2 is not the end of the previous communication step, 0.1"
            ),
            "{}",
            last(&log)
        );
        // A few ULPs of drift are accepted: the importer computes k * h while the layer's time
        // is the previous point + h, which round differently.
        let (mut i, log) = ready();
        let mut differed = false;
        for k in 0..500 {
            let tc = k as f64 * 0.01;
            differed |= tc != i.time();
            assert_eq!(i.do_step(tc, 0.01), Status::Ok, "k = {k}");
        }
        assert!(differed, "the test should exercise rounding differences");
        let drifted = f64::from_bits(i.time().to_bits() + 3);
        assert_eq!(i.do_step(drifted, 0.01), Status::Ok);
        assert_eq!(i.do_step(i.time() + 1e-9, 0.01), Status::Error);
        assert!(last(&log).contains("is not the end of the previous communication step"));
        // Stop time.
        let (mut i, log) = ready();
        assert_eq!(i.do_step(0.0, 10.0), Status::Ok);
        let (mut i2, _) = ready();
        assert_eq!(i2.do_step(0.0, 10.0 + 1e-15), Status::Ok, "within tolerance of stopTime");
        assert_eq!(i.do_step(10.0, 0.5), Status::Error);
        assert!(last(&log).contains("ends after stopTime 10"), "{}", last(&log));
    }

    #[test]
    fn discard_and_terminate() {
        let (mut i, log) = new_instance(false);
        i.set_real(Some(&[6]), Some(&[0.25]));
        i.setup_experiment(None, 0.0, None);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        assert_eq!(i.do_step(0.0, 0.2), Status::Ok);
        let y_ok = y(&mut i);
        assert_eq!(i.do_step(0.2, 0.2), Status::Ok);
        let y_ok2 = y(&mut i);
        assert_ne!(y_ok, y_ok2);
        assert_eq!(i.do_step(0.4, 0.2), Status::Discard);
        assert_eq!(last(&log), "fmi2DoStep: step rejected");
        assert_eq!(i.state(), S::StepFailed);
        assert_eq!(y(&mut i), y_ok2, "the scribbled output was undone");
        let mut t = 0.0;
        assert_eq!(i.get_real_status(fmi2LastSuccessfulTime, o1(&mut t)), Status::Ok);
        assert!((t - 0.4).abs() < 1e-15);
        let mut b = 7;
        assert_eq!(i.get_boolean_status(fmi2Terminated, o1(&mut b)), Status::Ok);
        assert_eq!(b, fmi2False);
        assert_eq!(i.do_step(0.4, 0.1), Status::Error, "no step after a discard");

        let (mut i, _) = new_instance(false);
        i.set_real(Some(&[6]), Some(&[-0.1]));
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        i.do_step(0.0, 0.1);
        assert_eq!(i.do_step(0.1, 0.1), Status::Discard);
        assert_eq!(i.get_boolean_status(fmi2Terminated, o1(&mut b)), Status::Ok);
        assert_eq!(b, fmi2True);
        assert_eq!(i.terminate(), Status::Ok);
    }

    #[test]
    fn warnings_propagate() {
        let (mut i, log) = ready();
        i.set_real(Some(&[1]), Some(&[6.0]));
        assert_eq!(i.do_step(0.0, 0.1), Status::Warning);
        assert!(log.borrow().is_empty(), "warnings are reported only when enabled");
        i.set_debug_logging(true, Some(&[Some("logModel".into())]));
        assert_eq!(i.do_step(0.1, 0.1), Status::Warning);
        assert_eq!(last(&log), "large input");
    }

    #[test]
    fn status_functions() {
        let (mut i, log) = ready();
        let mut s = 0;
        assert_eq!(i.get_status(fmi2DoStepStatus, o1(&mut s)), Status::Discard);
        assert!(last(&log).starts_with("fmi2GetStatus: fmi2DoStepStatus is not available"));
        assert_eq!(i.state(), S::StepComplete, "a discard leaves the state alone");
        let mut r = 0.0;
        assert_eq!(i.get_real_status(99, o1(&mut r)), Status::Error);
        assert_eq!(last(&log), "fmi2GetRealStatus: unknown fmi2StatusKind 99");
        let (mut i, _) = ready();
        assert_eq!(i.get_real_status(fmi2LastSuccessfulTime, None), Status::Error);
        let (mut i, _) = ready();
        let mut p = std::ptr::null();
        assert_eq!(i.get_string_status(fmi2PendingStatus, o1(&mut p)), Status::Discard);
        let mut n = 0;
        assert_eq!(i.get_integer_status(fmi2DoStepStatus, o1(&mut n)), Status::Discard);
    }

    #[test]
    fn unsupported_functions() {
        for (f, needle) in [
            (0, "canInterpolateInputs"),
            (1, "maxOutputDerivativeOrder"),
            (2, "providesDirectionalDerivative"),
            (3, "this FMU completes every step synchronously"),
        ] {
            let (mut i, log) = ready();
            let s = match f {
                0 => i.set_real_input_derivatives(Some(&[1]), Some(&[1]), Some(&[0.5])),
                1 => i.get_real_output_derivatives(Some(&[2]), Some(&[1]), o(&mut [0.0])),
                2 => i.get_directional_derivative(Some(&[]), Some(&[]), Some(&[]), o(&mut [])),
                _ => i.cancel_step(),
            };
            assert_eq!(s, Status::Error);
            assert!(last(&log).contains(needle), "{}", last(&log));
        }
    }

    #[test]
    fn debug_logging_rejects_unknown_categories() {
        let (mut i, log) = ready();
        assert_eq!(i.set_debug_logging(true, Some(&[Some("logNope".into())])), Status::Error);
        assert!(
            last(&log).starts_with(
                "fmi2SetDebugLogging: unknown log category \"logNope\" (this FMU has: logModel, logStatusWarning"
            ),
            "{}",
            last(&log)
        );
        let (mut i, log) = ready();
        assert_eq!(i.set_debug_logging(true, None), Status::Error);
        assert_eq!(last(&log), "fmi2SetDebugLogging: argument categories[] must not be NULL or misaligned");
        let (mut i, _) = ready();
        assert_eq!(i.set_debug_logging(true, Some(&[])), Status::Ok);
        assert!(i.logger.is_enabled("logModel"));
        assert_eq!(i.set_debug_logging(false, Some(&[])), Status::Ok);
        assert!(!i.logger.is_enabled("logModel"));
    }

    #[test]
    fn fmu_state_rewinds_bit_for_bit() {
        let (mut i, _) = ready();
        i.do_step(0.0, 0.1);
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.get_fmu_state(Some(&mut st)), Status::Ok);
        assert!(!st.is_null());
        let run = |i: &mut Instance<Lag>| {
            let mut ys = vec![];
            for k in 1..6 {
                i.set_real(Some(&[1]), Some(&[k as f64 * 0.3]));
                assert_eq!(i.do_step(k as f64 * 0.1, 0.1), Status::Ok);
                ys.push(y(i).to_bits());
            }
            ys
        };
        let first = run(&mut i);
        assert_eq!(i.set_fmu_state(st), Status::Ok);
        assert!((i.time() - 0.1).abs() < 1e-15);
        assert_eq!(run(&mut i), first);

        // Serialize, deserialize into a new slot and into the same slot, and rewind again.
        let mut size = 0;
        assert_eq!(i.serialized_fmu_state_size(st, o1(&mut size)), Status::Ok);
        let mut buf = vec![0u8; size];
        assert_eq!(i.serialize_fmu_state(st, o(&mut buf)), Status::Ok);
        let mut st2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.deserialize_fmu_state(Some(&buf), Some(&mut st2)), Status::Ok);
        assert_ne!(st2, st);
        assert_eq!(i.snapshot_count(), 2);
        let mut same = st;
        assert_eq!(i.deserialize_fmu_state(Some(&buf), Some(&mut same)), Status::Ok);
        assert_eq!(same, st);
        assert_eq!(i.set_fmu_state(st2), Status::Ok);
        assert_eq!(run(&mut i), first);

        // A too-small buffer and a corrupted one.
        let (mut j, log) = ready();
        let mut s3: fmi2FMUstate = std::ptr::null_mut();
        j.get_fmu_state(Some(&mut s3));
        assert_eq!(j.serialize_fmu_state(s3, o(&mut buf[..10])), Status::Error);
        assert!(
            last(&log).starts_with("fmi2SerializeFMUstate: size is 10 but the serialized FMU state has"),
            "{}",
            last(&log)
        );
        let (mut j, log) = ready();
        buf[40] ^= 1;
        let mut s4: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(j.deserialize_fmu_state(Some(&buf), Some(&mut s4)), Status::Error);
        assert_eq!(last(&log), "fmi2DeSerializeFMUstate: checksum mismatch: the serialized FMU state is corrupted");
        assert!(s4.is_null());

        // Free: NULL afterwards, unknown handles refused.
        assert_eq!(i.free_fmu_state(Some(&mut st2)), Status::Ok);
        assert!(st2.is_null());
        assert_eq!(i.free_fmu_state(Some(&mut st2)), Status::Ok, "freeing NULL is a no-op");
        let mut bogus = 0x1234usize as fmi2FMUstate;
        let (mut k, log) = ready();
        assert_eq!(k.free_fmu_state(Some(&mut bogus)), Status::Error);
        assert!(last(&log).contains("was not created by this instance"));
        let (mut k, _) = ready();
        assert_eq!(k.set_fmu_state(st), Status::Error, "another instance's state is refused");
    }

    #[test]
    fn set_fmu_state_revives_an_errored_instance() {
        let (mut i, _) = ready();
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        i.get_fmu_state(Some(&mut st));
        assert_eq!(i.do_step(5.0, 0.1), Status::Error);
        assert_eq!(i.state(), S::Error);
        let mut dummy: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.get_fmu_state(Some(&mut dummy)), Status::Error);
        assert_eq!(i.set_fmu_state(st), Status::Ok);
        assert_eq!(i.state(), S::StepComplete);
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    }

    #[test]
    fn reset_restores_start_values() {
        let (mut i, _) = ready();
        i.set_real(Some(&[1]), Some(&[3.0]));
        i.do_step(0.0, 0.5);
        assert_ne!(y(&mut i), 0.0);
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.state(), S::Instantiated);
        assert_eq!(i.time(), 0.0);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        assert_eq!(y(&mut i), 0.0);
        let mut u = [0.0];
        i.get_real(Some(&[1]), o(&mut u));
        assert_eq!(u[0], 1.0);
        let mut n = [9];
        i.get_integer(Some(&[0]), o(&mut n));
        assert_eq!(n[0], 0);
    }

    #[test]
    fn fatal_is_final() {
        let (mut i, log) = ready();
        i.on_panic(Func::DoStep, "boom");
        assert_eq!(i.state(), S::Fatal);
        assert!(last(&log).starts_with("fmi2DoStep: the model panicked: boom"));
        assert_eq!(log.borrow().last().unwrap().0, Status::Fatal);
        assert_eq!(i.reset(), Status::Error);
        assert_eq!(i.state(), S::Fatal, "an illegal call does not downgrade Fatal to Error");
        let mut out = [0.0];
        assert_eq!(i.get_real(Some(&[2]), o(&mut out)), Status::Error);
        assert_eq!(i.free_instance(), Status::Ok);
    }

    // A model that uses the capability flags the layer honours.
    static SINGLE_VARS: &[ScalarVariable] = &[
        ScalarVariable::real("u", 0, C::Input, V::Continuous).start(1.0),
        ScalarVariable::real("y", 1, C::Output, V::Continuous).depends_on(&[0]),
    ];
    static SINGLE: ModelDescription = ModelDescription::new("Single", "Single", SINGLE_VARS).capabilities(
        crate::description::CoSimulationCapabilities {
            can_be_instantiated_only_once_per_process: true,
            can_handle_variable_communication_step_size: false,
            can_get_and_set_fmu_state: false,
            can_serialize_fmu_state: false,
            provides_directional_derivative: true,
            ..crate::description::CoSimulationCapabilities::DEFAULT
        },
    );

    #[derive(Clone)]
    struct Single;

    impl Model for Single {
        fn description() -> &'static ModelDescription {
            &SINGLE
        }
        fn new() -> Self {
            Single
        }
        fn exit_initialization_mode(&mut self, v: &mut Store, c: &mut Context<'_>) -> Result<(), ModelError> {
            self.update_outputs(v, c)
        }
        fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            v.set_real(1, 2.0 * v.real(0));
            Ok(())
        }
        fn do_step(&mut self, v: &mut Store, _: f64, _: f64, c: &mut Context<'_>) -> Result<(), ModelError> {
            self.update_outputs(v, c)
        }
        fn save_state(&self, _: &mut Vec<u8>) {}
        fn restore_state(_: &Store, _: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
            Ok(Single)
        }
        fn directional_derivative(
            &mut self,
            _: &mut Store,
            unknowns: &[u32],
            knowns: &[u32],
            dv_known: &[f64],
            dv_unknown: &mut [f64],
            _: &mut Context<'_>,
        ) -> Result<(), ModelError> {
            for (i, u) in unknowns.iter().enumerate() {
                dv_unknown[i] =
                    knowns.iter().zip(dv_known).map(|(k, dk)| if (*u, *k) == (1, 0) { 2.0 * dk } else { 0.0 }).sum();
            }
            Ok(())
        }
    }

    fn single() -> (Option<Instance<Single>>, Log) {
        let log: Log = Rc::default();
        let l2 = Rc::clone(&log);
        let sink: Sink = Box::new(move |s, c, m| l2.borrow_mut().push((s, c.into(), m.into())));
        let i = Instance::<Single>::instantiate(
            InstantiateArgs {
                name: Some("single".into()),
                fmu_type: fmi2CoSimulation,
                guid: Some(SINGLE.guid()),
                resource_location: None,
                logging_on: false,
            },
            Some(sink),
        );
        (i, log)
    }

    /// The only test that instantiates `Single` (the once-per-process slot is global).
    #[test]
    fn capability_flags_are_honoured() {
        let (first, ilog) = single();
        let mut i = first.expect("the first instance");
        let (second, log) = single();
        assert!(second.is_none());
        assert!(
            last(&log).starts_with("fmi2Instantiate: Single can be instantiated only once per process"),
            "{}",
            last(&log)
        );

        // Directional derivatives are provided by the model.
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        let mut dy = [0.0];
        assert_eq!(i.get_directional_derivative(Some(&[1]), Some(&[0]), Some(&[0.5]), o(&mut dy)), Status::Ok);
        assert_eq!(dy[0], 1.0);
        assert_eq!(i.get_directional_derivative(Some(&[7]), Some(&[0]), Some(&[0.5]), o(&mut dy)), Status::Error);
        assert_eq!(
            last(&ilog),
            "fmi2GetDirectionalDerivative: unknown value reference 7: Single has no Real variable with it"
        );

        // canHandleVariableCommunicationStepSize = false: the first step size is the only one.
        i.reset();
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        assert_eq!(i.do_step(0.1, 0.1), Status::Ok);
        assert_eq!(i.do_step(0.2, 0.2), Status::Error);
        assert_eq!(
            last(&ilog),
            "fmi2DoStep: communicationStepSize 0.2 differs from the first step size 0.1 (canHandleVariableCommunicationStepSize=\"false\")"
        );

        // canGetAndSetFMUstate = false.
        i.reset();
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.get_fmu_state(Some(&mut st)), Status::Error);
        assert!(st.is_null());
        assert_eq!(last(&ilog), "fmi2GetFMUstate: not supported: canGetAndSetFMUstate=\"false\"");

        drop(i);
        let (third, _) = single();
        assert!(third.is_some(), "freeing the instance releases the slot");
    }

    #[test]
    fn time_tolerance_scales() {
        assert!(time_tolerance(1e6, 1e6, 0.1) > 1e-9);
        assert!(time_tolerance(0.0, 0.0, 1e-3) < 1e-17);
    }

    // An integrator y' = u of an input that can be interpolated: u(tau) = u + u' tau over a
    // step (u' set with fmi2SetRealInputDerivatives, 0 if not), y exact; dy/dt = u at the end.
    static RAMP_VARS: &[ScalarVariable] = &[
        ScalarVariable::real("u", 0, C::Input, V::Continuous).start(0.0),
        ScalarVariable::real("y", 1, C::Output, V::Continuous).depends_on(&[]).initially_depends_on(&[]),
        ScalarVariable::real("p", 2, C::Parameter, V::Fixed).start(0.0),
    ];
    static RAMP: ModelDescription =
        ModelDescription::new("Ramp", "Ramp", RAMP_VARS).capabilities(crate::description::CoSimulationCapabilities {
            can_interpolate_inputs: true,
            max_output_derivative_order: 1,
            ..crate::description::CoSimulationCapabilities::DEFAULT
        });

    #[derive(Clone, Debug)]
    struct Ramp {
        y: f64,
        u_end: f64,
    }

    impl Model for Ramp {
        fn description() -> &'static ModelDescription {
            &RAMP
        }
        fn new() -> Self {
            Ramp { y: 0.0, u_end: 0.0 }
        }
        fn exit_initialization_mode(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            v.set_real(1, self.y);
            Ok(())
        }
        fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            v.set_real(1, self.y);
            Ok(())
        }
        fn do_step(&mut self, v: &mut Store, _: f64, h: f64, _: &mut Context<'_>) -> Result<(), ModelError> {
            let (u, du) = (v.real(0), v.real_derivative(0, 1).unwrap_or(0.0));
            assert!(v.real_derivative(0, 3).is_none());
            self.y += u * h + 0.5 * du * h * h;
            self.u_end = u + du * h;
            v.set_real(1, self.y);
            Ok(())
        }
        fn output_derivative(&self, _: &Store, vr: u32, _: u32, _: &mut Context<'_>) -> Result<f64, ModelError> {
            assert_eq!(vr, 1);
            Ok(self.u_end)
        }
        fn save_state(&self, out: &mut Vec<u8>) {
            out.extend_from_slice(&self.y.to_bits().to_le_bytes());
            out.extend_from_slice(&self.u_end.to_bits().to_le_bytes());
        }
        fn restore_state(_: &Store, b: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
            let f = |i: usize| f64::from_le_bytes(b[8 * i..8 * i + 8].try_into().unwrap());
            Ok(Ramp { y: f(0), u_end: f(1) })
        }
    }

    fn ramp() -> (Instance<Ramp>, Log) {
        let log: Log = Rc::default();
        let l2 = Rc::clone(&log);
        let sink: Sink = Box::new(move |s, c, m| l2.borrow_mut().push((s, c.into(), m.into())));
        let mut i = Instance::<Ramp>::instantiate(
            InstantiateArgs {
                name: Some("ramp".into()),
                fmu_type: fmi2CoSimulation,
                guid: Some(RAMP.guid()),
                resource_location: None,
                logging_on: false,
            },
            Some(sink),
        )
        .expect("instantiate");
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, log)
    }

    fn ramp_y(i: &mut Instance<Ramp>) -> f64 {
        let mut y = 0.0;
        assert_eq!(i.get_real(Some(&[1]), o1(&mut y)), Status::Ok);
        y
    }

    /// Input derivatives reach the next step only (the integral of a ramp is exact: u h +
    /// u' h^2 / 2), and the output derivative is the model's.
    #[test]
    fn input_derivatives_apply_to_the_next_step_only() {
        let (mut i, _) = ramp();
        assert_eq!(i.set_real(Some(&[0]), Some(&[2.0])), Status::Ok);
        // Order 3 is accepted and not used.
        assert_eq!(i.set_real_input_derivatives(Some(&[0, 0]), Some(&[1, 3]), Some(&[4.0, 9.0])), Status::Ok);
        assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
        assert_eq!(ramp_y(&mut i), 2.0 * 0.5 + 0.5 * 4.0 * 0.25);
        let mut dy = 0.0;
        assert_eq!(i.get_real_output_derivatives(Some(&[1]), Some(&[1]), o1(&mut dy)), Status::Ok);
        assert_eq!(dy, 4.0);
        // The next step holds u (the derivative was forgotten).
        assert_eq!(i.do_step(0.5, 0.5), Status::Ok);
        assert_eq!(ramp_y(&mut i), 1.5 + 2.0 * 0.5);
    }

    #[test]
    fn input_derivative_refusals_change_nothing() {
        for (vr, order, x, needle) in [
            (1, 1, 1.0, "is not a continuous Real input"),
            (2, 1, 1.0, "is not a continuous Real input"),
            (0, 0, 1.0, "order 0"),
            (0, 1, f64::NAN, "is not finite"),
            (9, 1, 1.0, "unknown value reference 9"),
        ] {
            let (mut i, log) = ramp();
            // A valid element first: a refused call must not set it either.
            let s = i.set_real_input_derivatives(Some(&[0, vr]), Some(&[1, order]), Some(&[5.0, x]));
            assert_eq!(s, Status::Error);
            assert!(last(&log).contains(needle), "{}", last(&log));
            assert_eq!(i.store.real_derivative(0, 1), None, "a refused call set a derivative");
        }
        for (vr, order, needle) in [(1, 2, "outside the allowed range [1, 1]"), (0, 1, "is not an output")] {
            let (mut i, log) = ramp();
            let mut x = 0.0;
            assert_eq!(i.get_real_output_derivatives(Some(&[vr]), Some(&[order]), o1(&mut x)), Status::Error);
            assert!(last(&log).contains(needle), "{}", last(&log));
        }
    }

    /// An FMU state taken after setting a derivative carries it.
    #[test]
    fn fmu_states_carry_the_input_derivatives() {
        let (mut i, _) = ramp();
        assert_eq!(i.set_real(Some(&[0]), Some(&[1.0])), Status::Ok);
        assert_eq!(i.set_real_input_derivatives(Some(&[0]), Some(&[1]), Some(&[3.0])), Status::Ok);
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.get_fmu_state(Some(&mut st)), Status::Ok);
        let mut size = 0usize;
        assert_eq!(i.serialized_fmu_state_size(st, o1(&mut size)), Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(i.serialize_fmu_state(st, o(&mut bytes)), Status::Ok);
        assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
        let first = ramp_y(&mut i);
        assert_eq!(first, 1.0 + 1.5);
        assert_eq!(i.set_fmu_state(st), Status::Ok);
        assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
        assert_eq!(ramp_y(&mut i), first);
        let mut back: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(i.deserialize_fmu_state(Some(&bytes), Some(&mut back)), Status::Ok);
        assert_eq!(i.set_fmu_state(back), Status::Ok);
        assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
        assert_eq!(ramp_y(&mut i), first);
        assert_eq!(i.free_fmu_state(Some(&mut st)), Status::Ok);
        assert_eq!(i.free_fmu_state(Some(&mut back)), Status::Ok);
    }
}
