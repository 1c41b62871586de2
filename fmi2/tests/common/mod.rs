//! An importer's view of an FMU whose `fmi2*` functions were emitted into this test binary by
//! `export_fmi2!`: C strings, a C-callable logger collecting messages per instance (through the
//! componentEnvironment pointer), and thin wrappers that return statuses.
#![allow(dead_code)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr;
use std::sync::Mutex;

use fmi2_cs::types::*;

/// One logger call.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// Where the logger of one instance writes.
#[derive(Default)]
pub struct Collector {
    pub records: Mutex<Vec<Record>>,
}

/// The logger as an importer that does not read variadic arguments (like fmpy's ctypes
/// callback) would write it.
unsafe extern "C" fn rust_logger(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: the layer passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the `Collector` we passed as componentEnvironment; it outlives the
    // instance (see `Fmu`).
    let collector = unsafe { &*env.cast::<Collector>() };
    collector.records.lock().unwrap().push(Record {
        instance: s(instance),
        status,
        category: s(category),
        message: s(message),
    });
}

type Fixed = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);
type Variadic = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

/// `rust_logger` as the variadic `fmi2CallbackLogger`.
pub fn logger() -> fmi2CallbackLogger {
    // SAFETY: this is what every ctypes-based importer (fmpy) does: a non-variadic callback
    // behind the variadic type. The layer always calls it with exactly the five fixed arguments
    // and no variadic argument; on the C ABIs this crate targets (x86-64 System V and Windows,
    // AArch64) such a call passes the fixed arguments exactly as a non-variadic call does. The
    // `c_logger_test` in ffi_lag.rs exercises a genuinely variadic C logger instead.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(rust_logger) })
}

/// An instance with its own log.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Collector>,
}

pub struct InstantiateArgs<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: fmi2Type,
    pub guid: Option<&'a str>,
    pub logging_on: bool,
    pub with_logger: bool,
    pub with_callbacks: bool,
}

impl<'a> InstantiateArgs<'a> {
    pub fn new(name: &'a str, guid: &'a str) -> Self {
        InstantiateArgs {
            name: Some(name),
            fmu_type: fmi2CoSimulation,
            guid: Some(guid),
            logging_on: false,
            with_logger: true,
            with_callbacks: true,
        }
    }
}

fn cstr(s: Option<&str>) -> Option<CString> {
    s.map(|s| CString::new(s).unwrap())
}

fn ptr_of(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(ptr::null(), |s| s.as_ptr())
}

/// Calls `fmi2Instantiate`; returns the component (maybe NULL) and the log.
pub fn instantiate(args: InstantiateArgs<'_>) -> (fmi2Component, Box<Collector>) {
    let log = Box::<Collector>::default();
    let functions = fmi2CallbackFunctions {
        logger: if args.with_logger { logger() } else { None },
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: (&*log as *const Collector).cast_mut().cast::<c_void>(),
    };
    let name = cstr(args.name);
    let guid = cstr(args.guid);
    let resources = CString::new("file:///tmp/resources").unwrap();
    // SAFETY: all strings are NUL-terminated or NULL and live across the call; `functions`
    // lives across the call (the layer copies it); the Collector is boxed and outlives the
    // instance because `Fmu` frees the instance before dropping the box.
    let c = unsafe {
        crate::fmi2Instantiate(
            ptr_of(&name),
            args.fmu_type,
            ptr_of(&guid),
            resources.as_ptr(),
            if args.with_callbacks { &functions } else { ptr::null() },
            fmi2False,
            if args.logging_on { fmi2True } else { fmi2False },
        )
    };
    (c, log)
}

impl Fmu {
    pub fn new(name: &str, guid: &str, logging_on: bool) -> Fmu {
        let mut a = InstantiateArgs::new(name, guid);
        a.logging_on = logging_on;
        let (c, log) = instantiate(a);
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", log.records.lock().unwrap());
        Fmu { c, log }
    }

    pub fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }

    pub fn messages(&self) -> Vec<String> {
        self.records().into_iter().map(|r| r.message).collect()
    }

    pub fn last(&self) -> String {
        self.messages().pop().unwrap_or_default()
    }

    pub fn last_record(&self) -> Record {
        self.records().pop().expect("no log record")
    }

    pub fn clear_log(&self) {
        self.log.records.lock().unwrap().clear();
    }

    // SAFETY (for every wrapper below): `self.c` is a live instance of this binary's FMU, and
    // every array passed has the length given as its count.

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: see above.
        unsafe {
            crate::fmi2SetupExperiment(
                self.c,
                fmi2False,
                0.0,
                start,
                if stop.is_some() { fmi2True } else { fmi2False },
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2ExitInitializationMode(self.c) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2DoStep(self.c, t, h, fmi2True) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2Terminate(self.c) }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2Reset(self.c) }
    }

    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), v.len());
        // SAFETY: see above.
        unsafe { crate::fmi2SetReal(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get_real(&self, vr: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vr.len()];
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetReal(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    /// One Real, asserting fmi2OK.
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, fmi2OK, "fmi2GetReal({vr}): {:?}", self.messages());
        v[0]
    }

    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2SetInteger(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get_integer(&self, vr: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vr.len()];
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetInteger(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn set_boolean(&self, vr: &[u32], v: &[c_int]) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2SetBoolean(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get_boolean(&self, vr: &[u32]) -> (fmi2Status, Vec<c_int>) {
        let mut v = vec![-1; vr.len()];
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetBoolean(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn set_string(&self, vr: &[u32], v: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = v.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: see above; the strings live across the call.
        unsafe { crate::fmi2SetString(self.c, vr.as_ptr(), vr.len(), ptrs.as_ptr()) }
    }

    pub fn get_string(&self, vr: &[u32]) -> (fmi2Status, Vec<String>) {
        let mut v: Vec<*const c_char> = vec![ptr::null(); vr.len()];
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetString(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        let strings = v
            .iter()
            .map(|p| {
                if p.is_null() {
                    "<NULL>".into()
                } else {
                    // SAFETY: the FMU returned NUL-terminated strings valid until the next call.
                    unsafe { CStr::from_ptr(*p) }.to_string_lossy().into_owned()
                }
            })
            .collect();
        (s, strings)
    }

    pub fn get_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see above; `state` is NULL or a state of this instance.
        unsafe { crate::fmi2GetFMUstate(self.c, state) }
    }

    pub fn set_fmu_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2SetFMUstate(self.c, state) }
    }

    pub fn free_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see above.
        unsafe { crate::fmi2FreeFMUstate(self.c, state) }
    }

    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: see above.
        let s = unsafe { crate::fmi2SerializedFMUstateSize(self.c, state, &mut size) };
        if s != fmi2OK {
            return (s, vec![]);
        }
        let mut buf = vec![0u8; size];
        // SAFETY: see above; `buf` has `size` bytes.
        let s = unsafe { crate::fmi2SerializeFMUstate(self.c, state, buf.as_mut_ptr().cast::<c_char>(), size) };
        (s, buf)
    }

    pub fn deserialize(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see above; `bytes` has `bytes.len()` bytes.
        unsafe { crate::fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast::<c_char>(), bytes.len(), state) }
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: see above; the strings live across the call.
        unsafe {
            crate::fmi2SetDebugLogging(
                self.c,
                if on { fmi2True } else { fmi2False },
                ptrs.len(),
                if ptrs.is_empty() { ptr::null() } else { ptrs.as_ptr() },
            )
        }
    }

    pub fn real_status(&self, kind: fmi2StatusKind) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetRealStatus(self.c, kind, &mut v) };
        (s, v)
    }

    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, c_int) {
        let mut v = -1;
        // SAFETY: see above.
        let s = unsafe { crate::fmi2GetBooleanStatus(self.c, kind, &mut v) };
        (s, v)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: `self.c` is a live instance, freed exactly once here; the Collector box it
        // logs to is dropped after this.
        unsafe { crate::fmi2FreeInstance(self.c) }
    }
}
