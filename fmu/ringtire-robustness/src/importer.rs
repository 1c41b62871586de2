//! An in-process FMI 2.0 importer over the `fmi2*` functions that `RingTire.so` exports (linked
//! here as the `ringtire-cdylib` rlib, so the code under test is exactly the exported code).
//!
//! It plays the simulator: a C logger (`c/logger.c`, variadic and printf-formatting, as
//! simulators have it) records every message per instance, and each call is checked for the
//! FMI contract the FMU promises: a status in `fmi2OK..=fmi2Pending`. The `*_raw` methods pass
//! NULL pointers and counts that disagree with them, the misuse the FMU must refuse; they are
//! sound by construction (a non-NULL array always has at least the count it is passed with).
//!
//! This module and the fuzz harness are the only `unsafe` code of the crate: the importer's
//! side of the C boundary.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr;
use std::sync::Mutex;

use fmi2_cs::types::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2FMUstate, fmi2False, fmi2Status,
    fmi2StatusKind, fmi2String, fmi2True, fmi2Type,
};
use ringtire_cdylib as so;

pub use fmi2_cs::Status;

/// One message the FMU logged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Message {
    /// The status it was logged with.
    pub status: Status,
    /// Its category.
    pub category: String,
    /// The text, after printf formatting by the C logger.
    pub text: String,
    /// The instance name the FMU passed.
    pub instance: String,
}

/// The status of an `fmi2Status` value; panics (a bug of the FMU) on a value outside the enum.
pub fn status(raw: fmi2Status) -> Status {
    Status::from_raw(raw).unwrap_or_else(|| panic!("the FMU returned fmi2Status {raw}, which is not an fmi2Status"))
}

unsafe extern "C" {
    /// `c/logger.c`: `void rt_logger(void *env, const char *instance, int status,
    /// const char *category, const char *message, ...)`.
    fn rt_logger(env: *mut c_void, instance: fmi2String, status: c_int, category: fmi2String, message: fmi2String, ...);
}

type RecordFn = extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String);

/// The logger's environment, laid out as `struct rt_env` in `c/logger.c`.
#[repr(C)]
struct Env {
    record: RecordFn,
    ctx: *mut c_void,
}

/// Lossy UTF-8 of a C string, `None` for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string valid for the call.
unsafe fn text(p: fmi2String) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the contract.
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

extern "C" fn record(
    ctx: *mut c_void,
    instance: fmi2String,
    status_raw: c_int,
    category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: the FMU passes NUL-terminated strings (or NULL) valid for the duration of the
    // logger call (FMI 2.0), and `c/logger.c` forwards them (the message formatted into its
    // own buffer) within that call.
    let (instance, category, message) = unsafe { (text(instance), text(category), text(message)) };
    let m = Message {
        status: status(status_raw),
        category: category.unwrap_or_else(|| "(NULL category)".into()),
        text: message.unwrap_or_else(|| "(NULL message)".into()),
        instance: instance.unwrap_or_else(|| "(NULL instance name)".into()),
    };
    // SAFETY: `ctx` is the `Mutex<Vec<Message>>` boxed in the `Instance` (or in
    // `instantiate_raw` until the instance exists), which outlives every call of the FMU that
    // can log: it is dropped only after fmi2FreeInstance returned.
    let log = unsafe { &*ctx.cast::<Mutex<Vec<Message>>>() };
    log.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(m);
}

/// The arguments of [`Instance::instantiate_raw`].
#[derive(Clone, Debug)]
pub struct InstantiateArgs {
    /// `instanceName` (`None`: NULL).
    pub name: Option<CString>,
    /// `fmuType`.
    pub fmu_type: fmi2Type,
    /// `fmuGUID` (`None`: NULL).
    pub guid: Option<CString>,
    /// `fmuResourceLocation` (`None`: NULL).
    pub resource_location: Option<CString>,
    /// Whether `functions` is passed at all (`false`: NULL).
    pub functions: bool,
    /// Whether `functions->logger` is the C logger (`false`: NULL).
    pub logger: bool,
    /// `loggingOn`.
    pub logging_on: bool,
}

impl InstantiateArgs {
    /// A correct instantiation of RingTire named `name`.
    pub fn ringtire(name: &str) -> Self {
        InstantiateArgs {
            name: Some(CString::new(name).expect("no NUL in the name")),
            fmu_type: fmi2CoSimulation,
            guid: Some(CString::new(ringtire_fmu::DESCRIPTION.guid()).expect("GUID without NUL")),
            resource_location: Some(c"file:///tmp/ringtire/resources".to_owned()),
            functions: true,
            logger: true,
            logging_on: false,
        }
    }
}

/// A RingTire instance, freed (fmi2FreeInstance) on drop.
pub struct Instance {
    c: fmi2Component,
    name: String,
    log: Box<Mutex<Vec<Message>>>,
    _env: Box<Env>,
    _functions: Box<fmi2CallbackFunctions>,
}

// SAFETY: FMI 2.0 allows an instance to be used from any thread as long as no two calls on it
// run at the same time; every method takes `&mut self`, so that holds. The logger's state is a
// Mutex, and RingTire keeps no thread-local state.
unsafe impl Send for Instance {}

fn vr_ptr<T>(a: Option<&[T]>, n: usize) -> *const T {
    match a {
        Some(s) => {
            assert!(s.len() >= n, "an array shorter than its count would be undefined behaviour");
            s.as_ptr()
        }
        None => ptr::null(),
    }
}

fn out_ptr<T>(a: Option<&mut [T]>, n: usize) -> *mut T {
    match a {
        Some(s) => {
            assert!(s.len() >= n, "an array shorter than its count would be undefined behaviour");
            s.as_mut_ptr()
        }
        None => ptr::null_mut(),
    }
}

fn opt_ptr<T>(a: Option<&mut T>) -> *mut T {
    a.map_or(ptr::null_mut(), ptr::from_mut)
}

/// A typed value array for the `*_raw` get and set calls.
macro_rules! get_set {
    ($get:ident, $get_raw:ident, $set:ident, $set_raw:ident, $ty:ty, $fget:ident, $fset:ident) => {
        /// `fmi2Get*` of `vrs`: the status and the values.
        pub fn $get(&mut self, vrs: &[u32]) -> (Status, Vec<$ty>) {
            let mut v = vec![<$ty>::default(); vrs.len()];
            let s = self.$get_raw(Some(vrs), Some(&mut v), vrs.len());
            (s, v)
        }

        /// `fmi2Get*` with NULL for `None` and the count `n`.
        pub fn $get_raw(&mut self, vrs: Option<&[u32]>, out: Option<&mut [$ty]>, n: usize) -> Status {
            let (vp, op) = (vr_ptr(vrs, n), out_ptr(out, n));
            // SAFETY: `self.c` is a live instance of this library; each array is NULL or has at
            // least `n` elements (checked by `vr_ptr`/`out_ptr`), and no other reference to them
            // exists during the call.
            status(unsafe { so::$fget(self.c, vp, n, op) })
        }

        /// `fmi2Set*` of `vrs` to `values`.
        pub fn $set(&mut self, vrs: &[u32], values: &[$ty]) -> Status {
            assert_eq!(vrs.len(), values.len());
            self.$set_raw(Some(vrs), Some(values), vrs.len())
        }

        /// `fmi2Set*` with NULL for `None` and the count `n`.
        pub fn $set_raw(&mut self, vrs: Option<&[u32]>, values: Option<&[$ty]>, n: usize) -> Status {
            let (vp, xp) = (vr_ptr(vrs, n), vr_ptr(values, n));
            // SAFETY: as for the get: a live instance, arrays NULL or of at least `n` elements.
            status(unsafe { so::$fset(self.c, vp, n, xp) })
        }
    };
}

impl Instance {
    /// `fmi2Instantiate` of RingTire with the right GUID.
    pub fn new(name: &str, logging_on: bool) -> Result<Instance, Vec<Message>> {
        Self::instantiate_raw(&InstantiateArgs { logging_on, ..InstantiateArgs::ringtire(name) })
    }

    /// `fmi2Instantiate` with any arguments; on NULL the messages logged.
    pub fn instantiate_raw(args: &InstantiateArgs) -> Result<Instance, Vec<Message>> {
        let log: Box<Mutex<Vec<Message>>> = Box::default();
        let mut env = Box::new(Env { record, ctx: ptr::from_ref(&*log).cast_mut().cast::<c_void>() });
        let functions = Box::new(fmi2CallbackFunctions {
            logger: if args.logger { Some(rt_logger) } else { None },
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::from_mut(&mut *env).cast::<c_void>(),
        });
        let cstr = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        let fp = if args.functions { ptr::from_ref(&*functions) } else { ptr::null() };
        let on = if args.logging_on { fmi2True } else { fmi2False };
        // SAFETY: the strings are NULL or NUL-terminated and live for the call; `fp` is NULL or
        // points to callbacks whose logger and environment (`env`, `log`) are boxed and owned
        // by the returned `Instance`, so they stay valid until fmi2FreeInstance (on drop).
        let c = unsafe {
            so::fmi2Instantiate(
                cstr(&args.name),
                args.fmu_type,
                cstr(&args.guid),
                cstr(&args.resource_location),
                fp,
                fmi2False,
                on,
            )
        };
        if c.is_null() {
            let messages = std::mem::take(&mut *log.lock().unwrap_or_else(std::sync::PoisonError::into_inner));
            return Err(messages);
        }
        let name = args.name.as_ref().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Ok(Instance { c, name, log, _env: env, _functions: functions })
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The messages logged so far (and clears them).
    pub fn take_messages(&mut self) -> Vec<Message> {
        std::mem::take(&mut *self.log.lock().unwrap_or_else(std::sync::PoisonError::into_inner))
    }

    /// The messages logged so far, concatenated, one per line (and clears them).
    pub fn take_log(&mut self) -> String {
        self.take_messages().iter().map(|m| format!("[{:?} {}] {}\n", m.status, m.category, m.text)).collect()
    }

    /// `fmi2SetDebugLogging` with the given categories (`None`: a NULL array) and count.
    pub fn set_debug_logging_raw(&mut self, on: bool, categories: Option<&[Option<CString>]>, n: usize) -> Status {
        let ptrs: Option<Vec<fmi2String>> =
            categories.map(|cs| cs.iter().map(|c| c.as_ref().map_or(ptr::null(), |c| c.as_ptr())).collect());
        let p = vr_ptr(ptrs.as_deref(), n);
        // SAFETY: a live instance; the array is NULL or has `n` pointers, each NULL or a
        // NUL-terminated string that lives for the call.
        status(unsafe { so::fmi2SetDebugLogging(self.c, if on { fmi2True } else { fmi2False }, n, p) })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        let b = |o: Option<f64>| if o.is_some() { fmi2True } else { fmi2False };
        // SAFETY: a live instance; no pointer arguments.
        status(unsafe {
            so::fmi2SetupExperiment(self.c, b(tolerance), tolerance.unwrap_or(0.0), start, b(stop), stop.unwrap_or(0.0))
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { so::fmi2EnterInitializationMode(self.c) })
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { so::fmi2ExitInitializationMode(self.c) })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { so::fmi2Terminate(self.c) })
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { so::fmi2Reset(self.c) })
    }

    get_set!(get_real, get_real_raw, set_real, set_real_raw, f64, fmi2GetReal, fmi2SetReal);
    get_set!(get_integer, get_integer_raw, set_integer, set_integer_raw, i32, fmi2GetInteger, fmi2SetInteger);
    get_set!(get_boolean, get_boolean_raw, set_boolean, set_boolean_raw, fmi2Boolean, fmi2GetBoolean, fmi2SetBoolean);

    /// `fmi2GetString`: the status and the strings (copied right after the call, as FMI 2.0
    /// asks; `None` for a NULL string).
    pub fn get_string_raw(&mut self, vrs: Option<&[u32]>, out: bool, n: usize) -> (Status, Vec<Option<String>>) {
        let mut ptrs: Vec<fmi2String> = vec![ptr::null(); n];
        let op = if out { ptrs.as_mut_ptr() } else { ptr::null_mut() };
        let vp = vr_ptr(vrs, n);
        // SAFETY: a live instance; `vrs` is NULL or has `n` elements, `op` NULL or `n` slots.
        let s = status(unsafe { so::fmi2GetString(self.c, vp, n, op) });
        // SAFETY: after a successful call the FMU wrote `n` NUL-terminated strings (or NULL)
        // that stay valid until the next call on this instance; they are copied now.
        let texts = if s <= Status::Warning { ptrs.iter().map(|p| unsafe { text(*p) }).collect() } else { vec![] };
        (s, texts)
    }

    /// `fmi2SetString` with NULL for `None` (the array or an element) and the count `n`.
    pub fn set_string_raw(&mut self, vrs: Option<&[u32]>, values: Option<&[Option<CString>]>, n: usize) -> Status {
        let ptrs: Option<Vec<fmi2String>> =
            values.map(|vs| vs.iter().map(|v| v.as_ref().map_or(ptr::null(), |v| v.as_ptr())).collect());
        let (vp, xp) = (vr_ptr(vrs, n), vr_ptr(ptrs.as_deref(), n));
        // SAFETY: a live instance; arrays NULL or of `n` elements, strings NULL or
        // NUL-terminated, all living for the call.
        status(unsafe { so::fmi2SetString(self.c, vp, n, xp) })
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        // SAFETY: a live instance; no pointer arguments.
        status(unsafe { so::fmi2DoStep(self.c, t, h, fmi2True) })
    }

    /// `fmi2CancelStep`.
    pub fn cancel_step(&mut self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { so::fmi2CancelStep(self.c) })
    }

    /// `fmi2GetFMUstate` into `slot` (`None`: a NULL pointer to the slot).
    pub fn get_fmu_state(&mut self, slot: Option<&mut fmi2FMUstate>) -> Status {
        let p = opt_ptr(slot);
        // SAFETY: a live instance; `p` is NULL or points to an initialised `fmi2FMUstate`
        // (any value: the FMU only compares it with its own states).
        status(unsafe { so::fmi2GetFMUstate(self.c, p) })
    }

    /// `fmi2SetFMUstate` (any handle value: the FMU never dereferences one it did not make).
    pub fn set_fmu_state(&mut self, state: &fmi2FMUstate) -> Status {
        // SAFETY: a live instance; the handle is only compared, never dereferenced.
        status(unsafe { so::fmi2SetFMUstate(self.c, *state) })
    }

    /// `fmi2FreeFMUstate` of `*slot` (`None`: a NULL pointer to the slot).
    pub fn free_fmu_state(&mut self, slot: Option<&mut fmi2FMUstate>) -> Status {
        let p = opt_ptr(slot);
        // SAFETY: a live instance; `p` is NULL or points to an initialised `fmi2FMUstate`.
        status(unsafe { so::fmi2FreeFMUstate(self.c, p) })
    }

    /// `fmi2SerializedFMUstateSize` (`None`: a NULL size pointer).
    pub fn serialized_size(&mut self, state: &fmi2FMUstate, size: Option<&mut usize>) -> Status {
        let p = opt_ptr(size);
        // SAFETY: a live instance; `p` is NULL or a valid `size_t`; the handle is only compared.
        status(unsafe { so::fmi2SerializedFMUstateSize(self.c, *state, p) })
    }

    /// `fmi2SerializeFMUstate` into `buffer` (`None`: NULL) with the count `n`.
    pub fn serialize_raw(&mut self, state: &fmi2FMUstate, buffer: Option<&mut [u8]>, n: usize) -> Status {
        let p = out_ptr(buffer, n).cast::<c_char>();
        // SAFETY: a live instance; `p` is NULL or `n` writable bytes (u8 and c_char have the
        // same layout).
        status(unsafe { so::fmi2SerializeFMUstate(self.c, *state, p, n) })
    }

    /// Serialises `state` the way importers do (size, then bytes).
    pub fn serialize(&mut self, state: &fmi2FMUstate) -> Result<Vec<u8>, Status> {
        let mut n = 0usize;
        match self.serialized_size(state, Some(&mut n)) {
            s if s > Status::Warning => return Err(s),
            _ => {}
        }
        let mut buf = vec![0u8; n];
        match self.serialize_raw(state, Some(&mut buf), n) {
            s if s > Status::Warning => Err(s),
            _ => Ok(buf),
        }
    }

    /// `fmi2DeSerializeFMUstate` of the first `n` bytes of `bytes` (`None`: NULL) into `*slot`.
    pub fn deserialize_raw(&mut self, bytes: Option<&[u8]>, n: usize, slot: Option<&mut fmi2FMUstate>) -> Status {
        let bp = vr_ptr(bytes, n).cast::<c_char>();
        let sp = opt_ptr(slot);
        // SAFETY: a live instance; `bp` is NULL or `n` readable bytes, `sp` NULL or a valid
        // slot holding any handle value (only compared).
        status(unsafe { so::fmi2DeSerializeFMUstate(self.c, bp, n, sp) })
    }

    /// Deserialises `bytes` into a new state: the handle or the status.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<fmi2FMUstate, Status> {
        let mut slot: fmi2FMUstate = ptr::null_mut();
        match self.deserialize_raw(Some(bytes), bytes.len(), Some(&mut slot)) {
            s if s > Status::Warning => Err(s),
            _ => Ok(slot),
        }
    }

    /// `fmi2GetStatus` and friends for `kind`, `out` false passing NULL: the five statuses of
    /// (status, real, integer, boolean, string) and the values they wrote.
    pub fn get_statuses(&mut self, kind: fmi2StatusKind, out: bool) -> [Status; 5] {
        let (mut s, mut r, mut i, mut b, mut t): (fmi2Status, f64, i32, fmi2Boolean, fmi2String) =
            (0, 0.0, 0, 0, ptr::null());
        fn o<T>(out: bool, p: &mut T) -> *mut T {
            if out { p } else { ptr::null_mut() }
        }
        // SAFETY: a live instance; every output pointer is NULL or a valid local.
        unsafe {
            [
                status(so::fmi2GetStatus(self.c, kind, o(out, &mut s))),
                status(so::fmi2GetRealStatus(self.c, kind, o(out, &mut r))),
                status(so::fmi2GetIntegerStatus(self.c, kind, o(out, &mut i))),
                status(so::fmi2GetBooleanStatus(self.c, kind, o(out, &mut b))),
                status(so::fmi2GetStringStatus(self.c, kind, o(out, &mut t))),
            ]
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: the time of the last communication point.
    pub fn last_successful_time(&mut self, t: &mut f64) -> Status {
        // SAFETY: a live instance; `t` is a valid `fmi2Real`.
        status(unsafe { so::fmi2GetRealStatus(self.c, fmi2_cs::types::fmi2LastSuccessfulTime, t) })
    }

    /// `fmi2GetDirectionalDerivative` with NULL for `None` arrays.
    pub fn get_directional_derivative_raw(
        &mut self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        dv_known: Option<&[f64]>,
        dv_unknown: Option<&mut [f64]>,
        n_unknown: usize,
        n_known: usize,
    ) -> Status {
        let (u, k, dk, du) = (
            vr_ptr(unknowns, n_unknown),
            vr_ptr(knowns, n_known),
            vr_ptr(dv_known, n_known),
            out_ptr(dv_unknown, n_unknown),
        );
        // SAFETY: a live instance; each array NULL or of at least its count.
        status(unsafe { so::fmi2GetDirectionalDerivative(self.c, u, n_unknown, k, n_known, dk, du) })
    }

    /// `fmi2SetRealInputDerivatives` and `fmi2GetRealOutputDerivatives` of `vrs` (order 1).
    pub fn input_output_derivatives(&mut self, vrs: &[u32]) -> [Status; 2] {
        let order = vec![1; vrs.len()];
        let mut values = vec![0.0; vrs.len()];
        // SAFETY: a live instance; all arrays have `vrs.len()` elements.
        unsafe {
            [
                status(so::fmi2SetRealInputDerivatives(
                    self.c,
                    vrs.as_ptr(),
                    vrs.len(),
                    order.as_ptr(),
                    values.as_ptr(),
                )),
                status(so::fmi2GetRealOutputDerivatives(
                    self.c,
                    vrs.as_ptr(),
                    vrs.len(),
                    order.as_ptr(),
                    values.as_mut_ptr(),
                )),
            ]
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `self.c` is live and not used after this; the callbacks it may log through
        // are freed only after this call returns (fields drop after `drop`).
        unsafe { so::fmi2FreeInstance(self.c) }
    }
}

/// Calls every function that takes an instance with a NULL `fmi2Component`: each must return
/// fmi2Error (or nothing, for fmi2FreeInstance) without touching anything.
pub fn call_everything_with_a_null_component() -> Vec<(&'static str, Status)> {
    let c: fmi2Component = ptr::null_mut();
    let mut slot: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let mut x = 0.0f64;
    let y = 0.0f64;
    let mut i = 0i32;
    let mut s: fmi2Status = 0;
    let mut t: fmi2String = ptr::null();
    let vr = [0u32];
    let bytes = [0 as c_char; 8];
    let mut out_bytes = [0 as c_char; 8];
    // SAFETY: a NULL component with valid (local) arrays and outputs; the FMU must return
    // before touching anything.
    unsafe {
        so::fmi2FreeInstance(c);
        vec![
            ("fmi2SetDebugLogging", status(so::fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()))),
            ("fmi2SetupExperiment", status(so::fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0))),
            ("fmi2EnterInitializationMode", status(so::fmi2EnterInitializationMode(c))),
            ("fmi2ExitInitializationMode", status(so::fmi2ExitInitializationMode(c))),
            ("fmi2Terminate", status(so::fmi2Terminate(c))),
            ("fmi2Reset", status(so::fmi2Reset(c))),
            ("fmi2GetReal", status(so::fmi2GetReal(c, vr.as_ptr(), 1, &mut x))),
            ("fmi2GetInteger", status(so::fmi2GetInteger(c, vr.as_ptr(), 1, &mut i))),
            ("fmi2GetBoolean", status(so::fmi2GetBoolean(c, vr.as_ptr(), 1, &mut i))),
            ("fmi2GetString", status(so::fmi2GetString(c, vr.as_ptr(), 1, &mut t))),
            ("fmi2SetReal", status(so::fmi2SetReal(c, vr.as_ptr(), 1, &x))),
            ("fmi2SetInteger", status(so::fmi2SetInteger(c, vr.as_ptr(), 1, &i))),
            ("fmi2SetBoolean", status(so::fmi2SetBoolean(c, vr.as_ptr(), 1, &i))),
            ("fmi2SetString", status(so::fmi2SetString(c, vr.as_ptr(), 1, &t))),
            ("fmi2GetFMUstate", status(so::fmi2GetFMUstate(c, &mut slot))),
            ("fmi2SetFMUstate", status(so::fmi2SetFMUstate(c, slot))),
            ("fmi2FreeFMUstate", status(so::fmi2FreeFMUstate(c, &mut slot))),
            ("fmi2SerializedFMUstateSize", status(so::fmi2SerializedFMUstateSize(c, slot, &mut size))),
            ("fmi2SerializeFMUstate", status(so::fmi2SerializeFMUstate(c, slot, out_bytes.as_mut_ptr(), 8))),
            ("fmi2DeSerializeFMUstate", status(so::fmi2DeSerializeFMUstate(c, bytes.as_ptr(), 8, &mut slot))),
            (
                "fmi2GetDirectionalDerivative",
                status(so::fmi2GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &y, &mut x)),
            ),
            ("fmi2SetRealInputDerivatives", status(so::fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, &i, &x))),
            ("fmi2GetRealOutputDerivatives", status(so::fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, &i, &mut x))),
            ("fmi2DoStep", status(so::fmi2DoStep(c, 0.0, 1e-4, fmi2True))),
            ("fmi2CancelStep", status(so::fmi2CancelStep(c))),
            ("fmi2GetStatus", status(so::fmi2GetStatus(c, 0, &mut s))),
            ("fmi2GetRealStatus", status(so::fmi2GetRealStatus(c, 2, &mut x))),
            ("fmi2GetIntegerStatus", status(so::fmi2GetIntegerStatus(c, 0, &mut i))),
            ("fmi2GetBooleanStatus", status(so::fmi2GetBooleanStatus(c, 3, &mut i))),
            ("fmi2GetStringStatus", status(so::fmi2GetStringStatus(c, 0, &mut t))),
        ]
    }
}
