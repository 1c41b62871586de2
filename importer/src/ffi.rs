//! The importer's side of the C boundary, and the only `unsafe` code of the crate: the table of
//! an FMU's `fmi2*` functions (linked into the binary, [`linked!`](crate::linked), or resolved
//! with dlopen/dlsym, [`Functions::load`]), the loggers handed to the FMU, and the calls of an
//! [`Instance`].
//!
//! Every call is sound by construction on the importer's side: an array passed is NULL or has
//! at least the count it is passed with (checked by [`array`] and [`out_array`]), a string is
//! NULL or NUL-terminated and lives for the call, an output is NULL or a valid local. What is
//! left is the FMU's side of the FMI 2.0 contract: what the tests check.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::fmt;
use std::ptr;
use std::sync::{Mutex, PoisonError};

use fmi2_cs::types::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2FMUstate, fmi2False,
    fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2True, fmi2Type, fmi2ValueReference,
};

use crate::values::{InstantiateArgs, Logger, Message, status};
use fmi2_cs::Status;

/// The FMI 2.0 Co-Simulation functions, one row each: the symbol, its C parameter types and its
/// result (names of `fmi2_cs::types`, resolved where `$callback` uses them). Invokes
/// `$crate::$callback!` with `($args)` followed by the rows.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_symbols {
    ($callback:ident!($($args:tt)*)) => {
        $crate::$callback! { ($($args)*)
            fmi2GetTypesPlatform() -> fmi2String;
            fmi2GetVersion() -> fmi2String;
            fmi2SetDebugLogging(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
            fmi2Instantiate(
                fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean
            ) -> fmi2Component;
            fmi2FreeInstance(fmi2Component);
            fmi2SetupExperiment(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode(fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode(fmi2Component) -> fmi2Status;
            fmi2Terminate(fmi2Component) -> fmi2Status;
            fmi2Reset(fmi2Component) -> fmi2Status;
            fmi2GetReal(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
            fmi2SetReal(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
            fmi2SetInteger(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
            fmi2SetString(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate(fmi2Component, fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
            fmi2DeSerializeFMUstate(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const fmi2Real,
                *mut fmi2Real
            ) -> fmi2Status;
            fmi2SetRealInputDerivatives(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real
            ) -> fmi2Status;
            fmi2GetRealOutputDerivatives(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real
            ) -> fmi2Status;
            fmi2DoStep(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
            fmi2CancelStep(fmi2Component) -> fmi2Status;
            fmi2GetStatus(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
        }
    };
}

/// The rows of [`__fmi2_symbols!`] as the [`Table`] struct and its dlsym resolver.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_table {
    (() $($sym:ident($($arg:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        /// The C function pointers of one FMU, one per FMI 2.0 function, named as the symbols.
        /// Only [`Functions::from_table`] turns one into [`Functions`].
        #[doc(hidden)]
        #[allow(non_snake_case)]
        #[derive(Clone, Copy)]
        pub struct Table {
            $(
                #[doc = concat!("`", stringify!($sym), "`.")]
                pub $sym: unsafe extern "C" fn($($arg),*) $(-> $ret)?,
            )*
        }

        /// Every function of the table from the library `handle`, or the first symbol missing.
        ///
        /// # Safety
        /// `handle` is a live dlopen handle of an FMI 2.0 FMU's binary, whose `fmi2*` symbols are
        /// the standard's functions with the standard's C types.
        #[cfg(unix)]
        unsafe fn resolve(handle: *mut c_void) -> Result<Table, String> {
            Ok(Table {$(
                $sym: {
                    let name = concat!(stringify!($sym), "\0");
                    // SAFETY: a live handle and a NUL-terminated name.
                    let p = unsafe { libc::dlsym(handle, name.as_ptr().cast::<c_char>()) };
                    if p.is_null() {
                        return Err(format!("the library has no symbol {}", stringify!($sym)));
                    }
                    // SAFETY: per the contract the symbol is this FMI function, whose C type is
                    // the row's; a function pointer and a data pointer have the same size on
                    // the platforms dlsym serves.
                    unsafe { std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p) }
                },
            )*})
        }
    };
}

/// The rows of [`__fmi2_symbols!`] as a [`Table`] of the items of the module `$fmu`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_linked {
    (($fmu:ident) $($sym:ident($($arg:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        $crate::Table { $($sym: $fmu::$sym,)* }
    };
}

__fmi2_symbols!(__fmi2_table!());

/// The [`Functions`] of the FMU whose `fmi2*` functions are items of the module `path`: `crate`
/// for the ones `fmi2_cs::export_fmi2!` emitted into the calling crate, or the crate that emitted
/// them (`linked!(ringtire_cdylib)`). A constant expression.
///
/// The items must be one FMU's FMI 2.0 functions, as `export_fmi2!` emits them: the compiler
/// checks their signatures, the standard is their contract.
#[macro_export]
macro_rules! linked {
    ($($path:ident)::+) => {{
        use $($path)::+ as fmu;
        #[allow(unsafe_code)]
        const FUNCTIONS: $crate::Functions =
            // SAFETY: the table holds the `fmi2*` items of `fmu`, one FMU's FMI 2.0 functions by
            // this macro's contract, with the rows' C types (checked by the compiler). Linked
            // into the binary, they stay valid for the whole process.
            unsafe { $crate::Functions::from_table($crate::__fmi2_symbols!(__fmi2_linked!(fmu))) };
        FUNCTIONS
    }};
}

/// The `fmi2*` functions of one FMU: the symbols linked into this binary ([`linked!`]), or those
/// of a shared library ([`Functions::load`]). Either way they stay valid for the rest of the
/// process (a loaded library is never unloaded), so `Functions` is `Copy` and an [`Instance`]
/// holds its own copy.
#[derive(Clone, Copy)]
pub struct Functions(Table);

impl fmt::Debug for Functions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Functions").field("fmi2Instantiate", &(self.0.fmi2Instantiate as *const c_void)).finish()
    }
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

/// The text of a string the FMU returned with `s`: copied right away (FMI 2.0 keeps it valid
/// only until the next call), `None` for NULL or after a failed call.
///
/// # Safety
/// If `s` is fmi2OK or fmi2Warning, `p` is NULL or a NUL-terminated string the FMU returned.
unsafe fn returned_text(s: Status, p: fmi2String) -> Option<String> {
    // SAFETY: the contract; after a failed call the FMU may have written nothing, so `p` is
    // not read.
    if s <= Status::Warning { unsafe { text(p) } } else { None }
}

/// The pointer of an input array of at least `n` elements, NULL for `None`.
fn array<T>(a: Option<&[T]>, n: usize) -> *const T {
    a.map_or(ptr::null(), |s| {
        assert!(s.len() >= n, "an array shorter than its count would be undefined behaviour");
        s.as_ptr()
    })
}

/// The pointer of an output array of at least `n` elements, NULL for `None`.
fn out_array<T>(a: Option<&mut [T]>, n: usize) -> *mut T {
    a.map_or(ptr::null_mut(), |s| {
        assert!(s.len() >= n, "an array shorter than its count would be undefined behaviour");
        s.as_mut_ptr()
    })
}

/// The pointer of a single output, NULL for `None`.
fn out<T>(a: Option<&mut T>) -> *mut T {
    a.map_or(ptr::null_mut(), ptr::from_mut)
}

/// Pointers to the strings of `strings` (NULL for `None`), or `None`.
fn string_pointers(strings: Option<&[Option<CString>]>) -> Option<Vec<fmi2String>> {
    strings.map(|ss| ss.iter().map(|s| s.as_ref().map_or(ptr::null(), |s| s.as_ptr())).collect())
}

fn boolean(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

// ---------------------------------------------------------------------------------------------
// The loggers.

unsafe extern "C" {
    /// `c/logger.c`: `void rt_logger(void *env, const char *instance, int status,
    /// const char *category, const char *message, ...)`.
    fn rt_logger(env: *mut c_void, instance: fmi2String, status: c_int, category: fmi2String, message: fmi2String, ...);
}

type RecordFn = extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String);

/// The logger's environment (componentEnvironment), laid out as `struct rt_env` in
/// `c/logger.c`: the recorder and its context, the instance's log.
#[repr(C)]
struct Env {
    record: RecordFn,
    ctx: *mut c_void,
}

/// Records one message into the log `ctx`.
extern "C" fn record(
    ctx: *mut c_void,
    instance: fmi2String,
    status_raw: c_int,
    category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: the FMU passes NUL-terminated strings (or NULL) valid for the duration of the
    // logger call (FMI 2.0), and both loggers forward them (the C one the message formatted
    // into its own buffer) within that call.
    let (instance, category, message) = unsafe { (text(instance), text(category), text(message)) };
    let m = Message {
        status: status(status_raw),
        category: category.unwrap_or_else(|| "(NULL category)".into()),
        text: message.unwrap_or_else(|| "(NULL message)".into()),
        instance: instance.unwrap_or_else(|| "(NULL instance name)".into()),
    };
    // SAFETY: `ctx` is the `Mutex<Vec<Message>>` boxed in the `Instance` (or in
    // `Functions::instantiate` until the instance exists), which outlives every call of the FMU
    // that can log: it is dropped only after fmi2FreeInstance returned.
    let log = unsafe { &*ctx.cast::<Mutex<Vec<Message>>>() };
    log.lock().unwrap_or_else(PoisonError::into_inner).push(m);
}

/// [`Logger::Verbatim`]: the message as the FMU passed it, without reading variadic arguments.
///
/// # Safety
/// `env` is NULL or the `Env` of a live instance; the strings are as for [`record`].
unsafe extern "C" fn verbatim(
    env: *mut c_void,
    instance: fmi2String,
    status: c_int,
    category: fmi2String,
    message: fmi2String,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: per the contract, a live `Env`.
    let env = unsafe { &*env.cast::<Env>() };
    (env.record)(env.ctx, instance, status, category, message);
}

type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String);
type Variadic = unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String, ...);

/// The `fmi2CallbackFunctions.logger` of `kind`.
fn logger(kind: Logger) -> fmi2CallbackLogger {
    match kind {
        Logger::Printf => Some(rt_logger),
        // SAFETY: what every ctypes-based importer (fmpy) does: a non-variadic callback behind
        // the variadic type. Called with exactly the five fixed arguments and no variadic one (as
        // fmi2_cs always calls its logger), the call passes them on the C ABIs of the supported
        // targets (x86-64 System V and Windows, AArch64) exactly as a non-variadic call does.
        Logger::Verbatim => Some(unsafe { std::mem::transmute::<Fixed, Variadic>(verbatim) }),
        Logger::Null => None,
    }
}

// ---------------------------------------------------------------------------------------------
// The functions without an instance.

impl Functions {
    /// The table as [`Functions`].
    ///
    /// # Safety
    /// Every pointer of `table` is the FMI 2.0 function of its name of one FMU, valid for the
    /// rest of the process.
    #[doc(hidden)]
    pub const unsafe fn from_table(table: Table) -> Functions {
        Functions(table)
    }

    /// The functions of the shared library `library` (dlopen, then dlsym of every `fmi2*`
    /// symbol). The library stays loaded for the rest of the process. It must be an FMI 2.0
    /// FMU's binary: its initialisers run, and its functions are trusted to have the standard's
    /// C types (the standard's contract is what the tests check).
    #[cfg(unix)]
    pub fn load(library: &std::path::Path) -> Result<Functions, String> {
        use std::os::unix::ffi::OsStrExt;
        let path = CString::new(library.as_os_str().as_bytes()).map_err(|e| format!("{}: {e}", library.display()))?;
        // SAFETY: a NUL-terminated path; loading an FMU binary is this function's contract.
        let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            // SAFETY: dlerror returns NULL or a NUL-terminated message valid until the next
            // dl* call of this thread; it is copied at once.
            let why = unsafe { text(libc::dlerror()) }.unwrap_or_default();
            return Err(format!("dlopen {}: {why}", library.display()));
        }
        // SAFETY: a live handle (never closed) of an FMU binary, by this function's contract.
        unsafe { resolve(handle) }.map(Functions).map_err(|e| format!("{}: {e}", library.display()))
    }

    /// `fmi2GetTypesPlatform`.
    pub fn types_platform(&self) -> String {
        // SAFETY: no argument; the FMU returns a static NUL-terminated string.
        unsafe { text((self.0.fmi2GetTypesPlatform)()) }.expect("fmi2GetTypesPlatform returned NULL")
    }

    /// `fmi2GetVersion`.
    pub fn version(&self) -> String {
        // SAFETY: no argument; the FMU returns a static NUL-terminated string.
        unsafe { text((self.0.fmi2GetVersion)()) }.expect("fmi2GetVersion returned NULL")
    }

    /// `fmi2Instantiate` with any arguments: the instance, or on NULL the messages logged.
    pub fn instantiate(&self, args: &InstantiateArgs) -> Result<Instance, Vec<Message>> {
        let log: Box<Mutex<Vec<Message>>> = Box::default();
        let mut env = Box::new(Env { record, ctx: ptr::from_ref(&*log).cast_mut().cast::<c_void>() });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: logger(args.logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::from_mut(&mut *env).cast::<c_void>(),
        });
        let cstr = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        let fp = if args.functions { ptr::from_ref(&*callbacks) } else { ptr::null() };
        // SAFETY: the strings are NULL or NUL-terminated and live for the call; `fp` is NULL or
        // points to callbacks whose logger and environment (`env`, `log`) are boxed and owned
        // by the returned `Instance`, so they stay valid until fmi2FreeInstance (on drop).
        let c = unsafe {
            (self.0.fmi2Instantiate)(
                cstr(&args.name),
                args.fmu_type,
                cstr(&args.guid),
                cstr(&args.resource_location),
                fp,
                fmi2False,
                boolean(args.logging_on),
            )
        };
        if c.is_null() {
            return Err(std::mem::take(&mut *log.lock().unwrap_or_else(PoisonError::into_inner)));
        }
        let name = args.name.as_ref().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Ok(Instance { f: self.0, c, name, log, _env: env, _callbacks: callbacks })
    }

    /// Calls every function that takes an instance with a NULL `fmi2Component`: each must
    /// return fmi2Error (or nothing, for fmi2FreeInstance) without touching anything.
    pub fn call_everything_with_a_null_component(&self) -> Vec<(&'static str, Status)> {
        let f = &self.0;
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
            (f.fmi2FreeInstance)(c);
            vec![
                ("fmi2SetDebugLogging", status((f.fmi2SetDebugLogging)(c, fmi2True, 0, ptr::null()))),
                ("fmi2SetupExperiment", status((f.fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0))),
                ("fmi2EnterInitializationMode", status((f.fmi2EnterInitializationMode)(c))),
                ("fmi2ExitInitializationMode", status((f.fmi2ExitInitializationMode)(c))),
                ("fmi2Terminate", status((f.fmi2Terminate)(c))),
                ("fmi2Reset", status((f.fmi2Reset)(c))),
                ("fmi2GetReal", status((f.fmi2GetReal)(c, vr.as_ptr(), 1, &mut x))),
                ("fmi2GetInteger", status((f.fmi2GetInteger)(c, vr.as_ptr(), 1, &mut i))),
                ("fmi2GetBoolean", status((f.fmi2GetBoolean)(c, vr.as_ptr(), 1, &mut i))),
                ("fmi2GetString", status((f.fmi2GetString)(c, vr.as_ptr(), 1, &mut t))),
                ("fmi2SetReal", status((f.fmi2SetReal)(c, vr.as_ptr(), 1, &x))),
                ("fmi2SetInteger", status((f.fmi2SetInteger)(c, vr.as_ptr(), 1, &i))),
                ("fmi2SetBoolean", status((f.fmi2SetBoolean)(c, vr.as_ptr(), 1, &i))),
                ("fmi2SetString", status((f.fmi2SetString)(c, vr.as_ptr(), 1, &t))),
                ("fmi2GetFMUstate", status((f.fmi2GetFMUstate)(c, &mut slot))),
                ("fmi2SetFMUstate", status((f.fmi2SetFMUstate)(c, slot))),
                ("fmi2FreeFMUstate", status((f.fmi2FreeFMUstate)(c, &mut slot))),
                ("fmi2SerializedFMUstateSize", status((f.fmi2SerializedFMUstateSize)(c, slot, &mut size))),
                ("fmi2SerializeFMUstate", status((f.fmi2SerializeFMUstate)(c, slot, out_bytes.as_mut_ptr(), 8))),
                ("fmi2DeSerializeFMUstate", status((f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), 8, &mut slot))),
                (
                    "fmi2GetDirectionalDerivative",
                    status((f.fmi2GetDirectionalDerivative)(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &y, &mut x)),
                ),
                ("fmi2SetRealInputDerivatives", status((f.fmi2SetRealInputDerivatives)(c, vr.as_ptr(), 1, &i, &x))),
                (
                    "fmi2GetRealOutputDerivatives",
                    status((f.fmi2GetRealOutputDerivatives)(c, vr.as_ptr(), 1, &i, &mut x)),
                ),
                ("fmi2DoStep", status((f.fmi2DoStep)(c, 0.0, 1e-4, fmi2True))),
                ("fmi2CancelStep", status((f.fmi2CancelStep)(c))),
                ("fmi2GetStatus", status((f.fmi2GetStatus)(c, 0, &mut s))),
                ("fmi2GetRealStatus", status((f.fmi2GetRealStatus)(c, 2, &mut x))),
                ("fmi2GetIntegerStatus", status((f.fmi2GetIntegerStatus)(c, 0, &mut i))),
                ("fmi2GetBooleanStatus", status((f.fmi2GetBooleanStatus)(c, 3, &mut i))),
                ("fmi2GetStringStatus", status((f.fmi2GetStringStatus)(c, 0, &mut t))),
            ]
        }
    }
}

// ---------------------------------------------------------------------------------------------
// An instance.

/// An FMU instance with its own log, freed (fmi2FreeInstance) on drop or by [`Instance::free`].
///
/// Each method is one FMI call and returns its [`Status`] (checked to be one of the standard's:
/// anything else panics). The `*_raw` methods pass NULL for `None` and the count given, the
/// misuse an FMU must refuse.
pub struct Instance {
    f: Table,
    c: fmi2Component,
    name: String,
    log: Box<Mutex<Vec<Message>>>,
    _env: Box<Env>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: FMI 2.0 lets an instance be used from any thread as long as no two calls on it run at
// the same time. `Instance` is not `Sync` (it holds raw pointers), so its `&self` methods never
// run concurrently; the log it shares with the FMU's logger is a Mutex.
unsafe impl Send for Instance {}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance").field("name", &self.name).field("component", &self.c).finish()
    }
}

/// The typed get and set calls of one base type.
macro_rules! get_set {
    ($ty:ty, $unwritten:expr, $get:ident, $get_raw:ident, $set:ident, $set_raw:ident, $fget:ident, $fset:ident) => {
        #[doc = concat!("`", stringify!($fget), "` of `vrs`: the status and the values (", stringify!($unwritten), " where the FMU wrote none).")]
        pub fn $get(&self, vrs: &[u32]) -> (Status, Vec<$ty>) {
            let mut v = vec![$unwritten; vrs.len()];
            let s = self.$get_raw(Some(vrs), Some(&mut v), vrs.len());
            (s, v)
        }

        #[doc = concat!("`", stringify!($fget), "` with NULL for `None` and the count `n`.")]
        pub fn $get_raw(&self, vrs: Option<&[u32]>, values: Option<&mut [$ty]>, n: usize) -> Status {
            let (vp, op) = (array(vrs, n), out_array(values, n));
            // SAFETY: a live instance; each array is NULL or has at least `n` elements, and no
            // other reference to them exists during the call.
            status(unsafe { (self.f.$fget)(self.c, vp, n, op) })
        }

        #[doc = concat!("`", stringify!($fset), "` of `vrs` to `values`.")]
        pub fn $set(&self, vrs: &[u32], values: &[$ty]) -> Status {
            assert_eq!(vrs.len(), values.len());
            self.$set_raw(Some(vrs), Some(values), vrs.len())
        }

        #[doc = concat!("`", stringify!($fset), "` with NULL for `None` and the count `n`.")]
        pub fn $set_raw(&self, vrs: Option<&[u32]>, values: Option<&[$ty]>, n: usize) -> Status {
            let (vp, xp) = (array(vrs, n), array(values, n));
            // SAFETY: a live instance; each array is NULL or has at least `n` elements.
            status(unsafe { (self.f.$fset)(self.c, vp, n, xp) })
        }
    };
}

/// The status queries with a value of a C type.
macro_rules! status_query {
    ($($name:ident, $f:ident, $ty:ty;)*) => {$(
        #[doc = concat!("`", stringify!($f), "` for `kind` into `value` (`None`: a NULL pointer).")]
        pub fn $name(&self, kind: fmi2StatusKind, value: Option<&mut $ty>) -> Status {
            let p = out(value);
            // SAFETY: a live instance; `p` is NULL or a valid output.
            status(unsafe { (self.f.$f)(self.c, kind, p) })
        }
    )*};
}

impl Instance {
    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The messages logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.log.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// The messages logged so far (and clears them).
    pub fn take_messages(&self) -> Vec<Message> {
        std::mem::take(&mut *self.log.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// `fmi2FreeInstance`, then every message not taken yet (including those of the free).
    pub fn free(mut self) -> Vec<Message> {
        self.free_instance();
        self.take_messages()
    }

    /// `fmi2FreeInstance`, once.
    fn free_instance(&mut self) {
        if !self.c.is_null() {
            // SAFETY: `self.c` is live and not used after this (it is set to NULL); the
            // callbacks it may log through are freed only after this call returned.
            unsafe { (self.f.fmi2FreeInstance)(self.c) };
            self.c = ptr::null_mut();
        }
    }

    /// `fmi2SetDebugLogging` with the given categories (`None`: a NULL array, an element
    /// `None`: a NULL string) and count.
    pub fn set_debug_logging_raw(&self, on: bool, categories: Option<&[Option<CString>]>, n: usize) -> Status {
        let ptrs = string_pointers(categories);
        let p = array(ptrs.as_deref(), n);
        // SAFETY: a live instance; the array is NULL or has `n` pointers, each NULL or a
        // NUL-terminated string that lives for the call.
        status(unsafe { (self.f.fmi2SetDebugLogging)(self.c, boolean(on), n, p) })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        let (td, t) = (boolean(tolerance.is_some()), tolerance.unwrap_or(0.0));
        let (sd, s) = (boolean(stop.is_some()), stop.unwrap_or(0.0));
        // SAFETY: a live instance; no pointer argument.
        status(unsafe { (self.f.fmi2SetupExperiment)(self.c, td, t, start, sd, s) })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { (self.f.fmi2EnterInitializationMode)(self.c) })
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { (self.f.fmi2ExitInitializationMode)(self.c) })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { (self.f.fmi2Terminate)(self.c) })
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { (self.f.fmi2Reset)(self.c) })
    }

    get_set!(f64, f64::NAN, get_real, get_real_raw, set_real, set_real_raw, fmi2GetReal, fmi2SetReal);
    get_set!(i32, i32::MIN, get_integer, get_integer_raw, set_integer, set_integer_raw, fmi2GetInteger, fmi2SetInteger);
    get_set!(
        fmi2Boolean,
        -1,
        get_boolean,
        get_boolean_raw,
        set_boolean,
        set_boolean_raw,
        fmi2GetBoolean,
        fmi2SetBoolean
    );

    /// `fmi2GetReal` with the value references read from `vr_bytes` (`n` native-endian `u32`
    /// from its first byte, whatever that byte's alignment: the way to pass a misaligned array).
    pub fn get_real_from_bytes(&self, vr_bytes: &[u8], n: usize, values: Option<&mut [f64]>) -> Status {
        assert!(vr_bytes.len() >= 4 * n, "fewer bytes than the count's value references");
        let (vp, op) = (vr_bytes.as_ptr().cast::<fmi2ValueReference>(), out_array(values, n));
        // SAFETY: a live instance; `vp` covers `4 n` readable bytes (an FMU must check the
        // alignment before reading them as `u32`), `op` is NULL or has `n` elements.
        status(unsafe { (self.f.fmi2GetReal)(self.c, vp, n, op) })
    }

    /// `fmi2GetString` (`out` false: a NULL value array): the status and the strings, copied
    /// right after the call as FMI 2.0 asks (`None` for a NULL string; empty after a failure).
    pub fn get_string_raw(&self, vrs: Option<&[u32]>, out: bool, n: usize) -> (Status, Vec<Option<String>>) {
        let mut ptrs: Vec<fmi2String> = vec![ptr::null(); n];
        let op = if out { ptrs.as_mut_ptr() } else { ptr::null_mut() };
        let vp = array(vrs, n);
        // SAFETY: a live instance; `vp` is NULL or has `n` elements, `op` NULL or `n` slots.
        let s = status(unsafe { (self.f.fmi2GetString)(self.c, vp, n, op) });
        let texts = if s <= Status::Warning {
            // SAFETY: after a successful call the FMU wrote `n` NUL-terminated strings (or
            // NULL), valid until the next call on this instance; they are copied now.
            ptrs.iter().map(|p| unsafe { returned_text(s, *p) }).collect()
        } else {
            vec![]
        };
        (s, texts)
    }

    /// `fmi2SetString` with NULL for `None` (the array or an element) and the count `n`.
    pub fn set_string_raw(&self, vrs: Option<&[u32]>, values: Option<&[Option<CString>]>, n: usize) -> Status {
        let ptrs = string_pointers(values);
        let (vp, xp) = (array(vrs, n), array(ptrs.as_deref(), n));
        // SAFETY: a live instance; arrays NULL or of `n` elements, strings NULL or
        // NUL-terminated, all living for the call.
        status(unsafe { (self.f.fmi2SetString)(self.c, vp, n, xp) })
    }

    /// `fmi2DoStep` (noSetFMUStatePriorToCurrentPoint true).
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        // SAFETY: a live instance; no pointer argument.
        status(unsafe { (self.f.fmi2DoStep)(self.c, t, h, fmi2True) })
    }

    /// `fmi2CancelStep`.
    pub fn cancel_step(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { (self.f.fmi2CancelStep)(self.c) })
    }

    /// `fmi2GetFMUstate` into `slot` (`None`: a NULL pointer to the slot).
    pub fn get_fmu_state(&self, slot: Option<&mut fmi2FMUstate>) -> Status {
        let p = out(slot);
        // SAFETY: a live instance; `p` is NULL or points to an initialised `fmi2FMUstate`
        // (any value: the FMU only compares it with its own states).
        status(unsafe { (self.f.fmi2GetFMUstate)(self.c, p) })
    }

    /// `fmi2SetFMUstate` (any handle value: an FMU never dereferences one it did not make).
    pub fn set_fmu_state(&self, state: &fmi2FMUstate) -> Status {
        // SAFETY: a live instance; the handle is only compared, never dereferenced.
        status(unsafe { (self.f.fmi2SetFMUstate)(self.c, *state) })
    }

    /// `fmi2FreeFMUstate` of `*slot` (`None`: a NULL pointer to the slot).
    pub fn free_fmu_state(&self, slot: Option<&mut fmi2FMUstate>) -> Status {
        let p = out(slot);
        // SAFETY: a live instance; `p` is NULL or points to an initialised `fmi2FMUstate`.
        status(unsafe { (self.f.fmi2FreeFMUstate)(self.c, p) })
    }

    /// `fmi2SerializedFMUstateSize` (`None`: a NULL size pointer).
    pub fn serialized_size(&self, state: &fmi2FMUstate, size: Option<&mut usize>) -> Status {
        let p = out(size);
        // SAFETY: a live instance; `p` is NULL or a valid `size_t`; the handle is only compared.
        status(unsafe { (self.f.fmi2SerializedFMUstateSize)(self.c, *state, p) })
    }

    /// `fmi2SerializeFMUstate` into `buffer` (`None`: NULL) with the count `n`.
    pub fn serialize_raw(&self, state: &fmi2FMUstate, buffer: Option<&mut [u8]>, n: usize) -> Status {
        let p = out_array(buffer, n).cast::<fmi2Byte>();
        // SAFETY: a live instance; `p` is NULL or `n` writable bytes (u8 and c_char have the
        // same layout).
        status(unsafe { (self.f.fmi2SerializeFMUstate)(self.c, *state, p, n) })
    }

    /// `fmi2DeSerializeFMUstate` of the first `n` bytes of `bytes` (`None`: NULL) into `*slot`
    /// (`None`: a NULL pointer to the slot).
    pub fn deserialize_raw(&self, bytes: Option<&[u8]>, n: usize, slot: Option<&mut fmi2FMUstate>) -> Status {
        let (bp, sp) = (array(bytes, n).cast::<fmi2Byte>(), out(slot));
        // SAFETY: a live instance; `bp` is NULL or `n` readable bytes, `sp` NULL or a valid
        // slot holding any handle value (only compared).
        status(unsafe { (self.f.fmi2DeSerializeFMUstate)(self.c, bp, n, sp) })
    }

    status_query! {
        get_status, fmi2GetStatus, fmi2Status;
        get_real_status, fmi2GetRealStatus, fmi2Real;
        get_integer_status, fmi2GetIntegerStatus, fmi2Integer;
        get_boolean_status, fmi2GetBooleanStatus, fmi2Boolean;
    }

    /// `fmi2GetStringStatus` for `kind` (`out` false: a NULL pointer): the status and the
    /// string, copied at once (`None` for NULL or after a failure).
    pub fn get_string_status(&self, kind: fmi2StatusKind, out: bool) -> (Status, Option<String>) {
        let mut t: fmi2String = ptr::null();
        let p = if out { ptr::from_mut(&mut t) } else { ptr::null_mut() };
        // SAFETY: a live instance; `p` is NULL or a valid local.
        let s = status(unsafe { (self.f.fmi2GetStringStatus)(self.c, kind, p) });
        // SAFETY: after a successful call `t` is NULL or the FMU's NUL-terminated string.
        (s, unsafe { returned_text(s, t) })
    }

    /// `fmi2GetDirectionalDerivative` with NULL for `None` arrays.
    pub fn get_directional_derivative_raw(
        &self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        dv_known: Option<&[f64]>,
        dv_unknown: Option<&mut [f64]>,
        n_unknown: usize,
        n_known: usize,
    ) -> Status {
        let (u, k) = (array(unknowns, n_unknown), array(knowns, n_known));
        let (dk, du) = (array(dv_known, n_known), out_array(dv_unknown, n_unknown));
        // SAFETY: a live instance; each array NULL or of at least its count.
        status(unsafe { (self.f.fmi2GetDirectionalDerivative)(self.c, u, n_unknown, k, n_known, dk, du) })
    }

    /// `fmi2SetRealInputDerivatives` of `vrs` with the derivative `orders` and `values`.
    pub fn set_real_input_derivatives(&self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        let n = vrs.len();
        let (vp, op, xp) = (array(Some(vrs), n), array(Some(orders), n), array(Some(values), n));
        // SAFETY: a live instance; all arrays have at least `n` elements.
        status(unsafe { (self.f.fmi2SetRealInputDerivatives)(self.c, vp, n, op, xp) })
    }

    /// `fmi2GetRealOutputDerivatives` of `vrs` with the derivative `orders` into `values`.
    pub fn get_real_output_derivatives(&self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        let n = vrs.len();
        let (vp, op, xp) = (array(Some(vrs), n), array(Some(orders), n), out_array(Some(values), n));
        // SAFETY: a live instance; all arrays have at least `n` elements.
        status(unsafe { (self.f.fmi2GetRealOutputDerivatives)(self.c, vp, n, op, xp) })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.free_instance();
    }
}
