//! The C boundary, called by the functions that [`crate::export_fmi2!`] emits. The only module
//! with `unsafe`: it turns the importer's pointers into references, slices and strings, and
//! catches every panic so that nothing unwinds into C. All policy lives in safe code.
//!
//! Every function here has the contract of the FMI 2.0 function of the same name: `c` is NULL
//! or a pointer returned by [`instantiate`] for the same model and not yet freed; array
//! arguments are NULL or point to at least the given number of valid elements; strings are NULL
//! or NUL-terminated. NULL arrays with a non-zero count and NULL output pointers are answered
//! with fmi2Error, as are misaligned arrays.
#![allow(unsafe_code)]

use std::any::Any;
use std::ffi::{CStr, c_char, c_void};
use std::mem::MaybeUninit;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use crate::instance::{Func, Instance, InstantiateArgs};
use crate::logging::{Sink, escape_percent};
use crate::model::Model;
use crate::store::to_cstring_lossy;
use crate::types::*;

/// What `fmi2Component` points to.
#[repr(C)]
struct Handle<M: Model> {
    /// [`MAGIC`] while the instance is alive, to catch gross misuse (a pointer that is not an
    /// instance of this library).
    magic: u64,
    inst: Instance<M>,
}

const MAGIC: u64 = u64::from_le_bytes(*b"fmi2csIN");

/// Compile-time check used by [`crate::export_fmi2!`].
pub const fn assert_model<M: Model>() {}

/// The instance behind `c`, or `None` for NULL or a pointer that is not an instance.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate::<M>`] that was not freed, and no other
/// reference to that instance is alive during `'a` (FMI forbids concurrent calls on one
/// instance).
unsafe fn instance<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() || !c.cast::<Handle<M>>().is_aligned() {
        return None;
    }
    // SAFETY: per the contract `c` points to a live, aligned `Handle<M>`, whose first field is
    // the `u64` magic (`repr(C)`), so reading it is a read of initialized memory we own.
    let magic = unsafe { ptr::read(c.cast::<u64>()) };
    if magic != MAGIC {
        return None;
    }
    // SAFETY: same contract; the importer makes no concurrent call on this instance, so this is
    // the only reference to it for the duration of the call.
    Some(unsafe { &mut (*c.cast::<Handle<M>>()).inst })
}

fn fits<T>(n: usize) -> bool {
    n <= isize::MAX as usize / std::mem::size_of::<T>().max(1)
}

/// A write-only output array: the importer may pass uninitialized memory, so it is seen as
/// `MaybeUninit` and only ever written with initialized values.
pub(crate) struct Out<'a, T>(&'a mut [MaybeUninit<T>]);

impl<T> Out<'_, T> {
    /// Number of elements.
    pub(crate) fn len(&self) -> usize {
        self.0.len()
    }

    /// Writes element `i` (panics if out of bounds).
    pub(crate) fn set(&mut self, i: usize, value: T) {
        self.0[i].write(value);
    }
}

impl<T: Copy> Out<'_, T> {
    /// Writes `values` to the first `values.len()` elements.
    pub(crate) fn copy_from(&mut self, values: &[T]) {
        for (o, v) in self.0.iter_mut().zip(values) {
            o.write(*v);
        }
    }
}

impl<'a, T> From<&'a mut [T]> for Out<'a, T> {
    fn from(s: &'a mut [T]) -> Self {
        // SAFETY: `MaybeUninit<T>` has the size, alignment and layout of `T`, so the cast keeps
        // the slice's length and validity. Through `Out` only initialized values are written
        // (`set`, `copy_from`), so the referent stays initialized for its owner.
        Out(unsafe { &mut *(std::ptr::from_mut::<[T]>(s) as *mut [MaybeUninit<T>]) })
    }
}

impl<'a, T> From<&'a mut T> for Out<'a, T> {
    fn from(x: &'a mut T) -> Self {
        Out::from(std::slice::from_mut(x))
    }
}

/// A slice from a C array, `Some(&[])` for `n == 0` (whatever `p` is), `None` for NULL or a
/// misaligned pointer.
///
/// # Safety
/// If `n > 0` and `p` is non-NULL and aligned, `p` points to `n` initialized `T` that are not
/// written during `'a`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() || !p.is_aligned() || !fits::<T>(n) {
        return None;
    }
    // SAFETY: non-NULL, aligned, and by the contract valid for `n` reads during `'a`; the size
    // fits in `isize` (checked above).
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A write-only output array from a C array; `Some` of an empty one for `n == 0`, `None` for
/// NULL or misaligned.
///
/// # Safety
/// If `n > 0` and `p` is non-NULL and aligned, `p` points to `n` writable `T` (initialized or
/// not) not otherwise accessed during `'a`.
unsafe fn out_array<'a, T>(p: *mut T, n: usize) -> Option<Out<'a, T>> {
    if n == 0 {
        return Some(Out(&mut []));
    }
    if p.is_null() || !p.is_aligned() || !fits::<T>(n) {
        return None;
    }
    // SAFETY: non-NULL, aligned, valid for `n` writes and unaliased during the call by the
    // contract; `MaybeUninit<T>` has the layout of `T` and makes no claim about the contents.
    Some(Out(unsafe { std::slice::from_raw_parts_mut(p.cast::<MaybeUninit<T>>(), n) }))
}

/// A write-only single output, `None` for NULL or misaligned.
///
/// # Safety
/// If non-NULL and aligned, `p` points to a writable `T` not otherwise accessed during `'a`.
unsafe fn out<'a, T>(p: *mut T) -> Option<Out<'a, T>> {
    // SAFETY: forwarded contract, for one element.
    unsafe { out_array(p, 1) }
}

/// An in/out single value (read, then possibly written), `None` for NULL or misaligned.
///
/// # Safety
/// If non-NULL and aligned, `p` points to an initialized, writable `T` not otherwise accessed
/// during `'a`.
unsafe fn inout<'a, T>(p: *mut T) -> Option<&'a mut T> {
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; initialized, valid and unaliased by the contract.
    Some(unsafe { &mut *p })
}

/// A C string as UTF-8 (invalid sequences become U+FFFD), `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the call.
unsafe fn c_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the contract.
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// An array of C strings, `None` for a NULL array with `n > 0`.
///
/// # Safety
/// As [`slice`] for the array, and each element as [`c_string`].
unsafe fn c_strings(p: *const fmi2String, n: usize) -> Option<Vec<Option<String>>> {
    // SAFETY: forwarded contract.
    let ptrs = unsafe { slice(p, n) }?;
    // SAFETY: each element is NULL or a NUL-terminated string by the contract.
    Some(ptrs.iter().map(|s| unsafe { c_string(*s) }).collect())
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(a panic without a message)".to_owned()
    }
}

/// Runs `body` on the instance, turning a panic into fmi2Fatal with its message in the log.
fn guarded<M: Model>(
    inst: &mut Instance<M>,
    f: Func,
    body: impl FnOnce(&mut Instance<M>) -> crate::Status,
) -> fmi2Status {
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => s.raw(),
        Err(payload) => {
            let msg = panic_message(&*payload);
            let _ = catch_unwind(AssertUnwindSafe(|| inst.on_panic(f, &msg)));
            // Dropping a panic payload can itself panic; never let that escape.
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            fmi2Fatal
        }
    }
}

/// Looks up the instance and runs `body` guarded; fmi2Error for an invalid `c`.
///
/// # Safety
/// As [`instance`].
unsafe fn with<M: Model>(
    c: fmi2Component,
    f: Func,
    body: impl FnOnce(&mut Instance<M>) -> crate::Status,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    match unsafe { instance::<M>(c) } {
        Some(inst) => guarded(inst, f, body),
        None => fmi2Error,
    }
}

type LoggerFn = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

fn c_sink(logger: LoggerFn, env: fmi2ComponentEnvironment, instance_name: &str) -> Sink {
    let name = to_cstring_lossy(instance_name);
    Box::new(move |status, category, message| {
        let cat = to_cstring_lossy(category);
        let msg = to_cstring_lossy(&escape_percent(message));
        // SAFETY: `logger` and `env` come from the importer's fmi2CallbackFunctions, which FMI
        // 2.0 requires to stay valid for the lifetime of the instance and callable with these
        // five arguments. Every string is NUL-terminated and outlives the call. No variadic
        // argument is passed, and every '%' of the message is doubled, so a printf-style logger
        // reads no argument (and a non-variadic logger, like fmpy's, gets exactly five).
        unsafe { logger(env, name.as_ptr(), status.raw(), cat.as_ptr(), msg.as_ptr()) }
    })
}

/// `fmi2GetTypesPlatform`.
pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

/// `fmi2GetVersion`.
pub fn get_version() -> *const c_char {
    FMI_VERSION.as_ptr()
}

/// `fmi2Instantiate`.
///
/// # Safety
/// See the module documentation; `functions` is NULL or points to an `fmi2CallbackFunctions`
/// whose logger (if not NULL) and environment stay valid until `fmi2FreeInstance`.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    // SAFETY: non-NULL and, by the contract, pointing to an fmi2CallbackFunctions; it is copied
    // (unaligned read: nothing is assumed about how the importer allocated it).
    let cb = unsafe { ptr::read_unaligned(functions) };
    // SAFETY: the three strings are NULL or NUL-terminated by the contract.
    let (name, guid, resource_location) =
        unsafe { (c_string(instance_name), c_string(guid), c_string(resource_location)) };
    let env = cb.componentEnvironment;
    let logger = cb.logger;
    let log_name = name.clone().unwrap_or_default();
    let result = catch_unwind(AssertUnwindSafe(|| {
        let sink = logger.map(|l| c_sink(l, env, &log_name));
        let args = InstantiateArgs { name, fmu_type, guid, resource_location, logging_on: logging_on != fmi2False };
        Instance::<M>::instantiate(args, sink)
            .map(|inst| Box::into_raw(Box::new(Handle { magic: MAGIC, inst })).cast::<c_void>())
    }));
    match result {
        Ok(Some(c)) => c,
        Ok(None) => ptr::null_mut(),
        Err(payload) => {
            let msg = panic_message(&*payload);
            let _ = catch_unwind(AssertUnwindSafe(|| {
                if let Some(l) = logger {
                    c_sink(l, env, &log_name)(
                        crate::Status::Fatal,
                        "logStatusFatal",
                        &format!("fmi2Instantiate: the model panicked: {msg}"),
                    );
                }
            }));
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// See the module documentation; `c` is not used again.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return;
    };
    let _ = guarded(inst, Func::FreeInstance, |i| i.free_instance());
    // SAFETY: `c` is a live `Handle<M>` created by `Box::into_raw` in `instantiate::<M>`, the
    // reference `inst` is no longer used, and the importer does not use `c` after this call.
    let mut handle = unsafe { Box::from_raw(c.cast::<Handle<M>>()) };
    handle.magic = 0;
    let _ = catch_unwind(AssertUnwindSafe(move || drop(handle)));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `categories` is NULL or an array of `n` strings by the contract.
    let cats = unsafe { c_strings(categories, n) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetDebugLogging, |i| i.set_debug_logging(logging_on != fmi2False, cats.as_deref())) }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let tol = (tolerance_defined != fmi2False).then_some(tolerance);
    let stop = (stop_time_defined != fmi2False).then_some(stop_time);
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetupExperiment, |i| i.setup_experiment(tol, start_time, stop)) }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::EnterInitializationMode, |i| i.enter_initialization_mode()) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::ExitInitializationMode, |i| i.exit_initialization_mode()) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::Terminate, |i| i.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::Reset, |i| i.reset()) }
}

/// `fmi2GetReal`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), out_array(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetReal, |i| i.get_real(vr, value)) }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), out_array(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetInteger, |i| i.get_integer(vr, value)) }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), out_array(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetBoolean, |i| i.get_boolean(vr, value)) }
}

/// `fmi2GetString`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), out_array(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetString, |i| i.get_string(vr, value)) }
}

/// `fmi2SetReal`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), slice(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetReal, |i| i.set_real(vr, value)) }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), slice(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetInteger, |i| i.set_integer(vr, value)) }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or arrays of `nvr` elements by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), slice(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetBoolean, |i| i.set_boolean(vr, value)) }
}

/// `fmi2SetString`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` is NULL or an array of `nvr` references, `value` NULL or an array of `nvr`
    // strings, each NULL or NUL-terminated, by the contract.
    let (vr, value) = unsafe { (slice(vr, nvr), c_strings(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetString, |i| i.set_string(vr, value.as_deref())) }
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// See the module documentation; `state` is NULL or points to an `fmi2FMUstate` that is NULL
/// or a state of this instance.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `state` is NULL or a valid pointer to an initialized fmi2FMUstate by the
    // contract.
    let state = unsafe { inout(state) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetFMUstate, |i| i.get_fmu_state(state)) }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// See the module documentation. (`state` is only compared with the instance's own states,
/// never dereferenced.)
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetFMUstate, |i| i.set_fmu_state(state)) }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// See the module documentation; `state` is NULL or a valid pointer to an `fmi2FMUstate`.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `state` is NULL or a valid pointer to an initialized fmi2FMUstate by the
    // contract.
    let state = unsafe { inout(state) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::FreeFMUstate, |i| i.free_fmu_state(state)) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// See the module documentation; `size` is NULL or a valid pointer.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `size` is NULL or a valid pointer by the contract.
    let size = unsafe { out(size) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SerializedFMUstateSize, |i| i.serialized_fmu_state_size(state, size)) }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// See the module documentation; `buffer` is NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `buffer` is NULL or `size` writable bytes by the contract (u8 and c_char have the
    // same size and alignment).
    let buffer = unsafe { out_array(buffer.cast::<u8>(), size) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SerializeFMUstate, |i| i.serialize_fmu_state(state, buffer)) }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// See the module documentation; `buffer` is NULL or `size` readable bytes, `state` NULL or a
/// valid pointer to an `fmi2FMUstate` that is NULL or a state of this instance.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `buffer` is NULL or `size` readable bytes, `state` NULL or valid, by the contract.
    let (buffer, state) = unsafe { (slice(buffer.cast::<u8>(), size), inout(state)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::DeSerializeFMUstate, |i| i.deserialize_fmu_state(buffer, state)) }
}

/// `fmi2GetDirectionalDerivative`.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknown: usize,
    knowns: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: each array is NULL or has the given number of elements by the contract.
    let (u, k, dk, du) = unsafe {
        (slice(unknowns, n_unknown), slice(knowns, n_known), slice(dv_known, n_known), out_array(dv_unknown, n_unknown))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetDirectionalDerivative, |i| i.get_directional_derivative(u, k, dk, du)) }
}

/// `fmi2SetRealInputDerivatives`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: each array is NULL or has `nvr` elements by the contract.
    let (vr, order, value) = unsafe { (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::SetRealInputDerivatives, |i| i.set_real_input_derivatives(vr, order, value)) }
}

/// `fmi2GetRealOutputDerivatives`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: each array is NULL or has `nvr` elements by the contract.
    let (vr, order, value) = unsafe { (slice(vr, nvr), slice(order, nvr), out_array(value, nvr)) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetRealOutputDerivatives, |i| i.get_real_output_derivatives(vr, order, value)) }
}

/// `fmi2DoStep`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::DoStep, |i| i.do_step(current_communication_point, communication_step_size)) }
}

/// `fmi2CancelStep`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::CancelStep, |i| i.cancel_step()) }
}

/// `fmi2GetStatus`.
///
/// # Safety
/// See the module documentation; `value` is NULL or a valid pointer.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: `value` is NULL or valid by the contract.
    let value = unsafe { out(value) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetStatus, |i| i.get_status(kind, value)) }
}

/// `fmi2GetRealStatus`.
///
/// # Safety
/// See the module documentation; `value` is NULL or a valid pointer.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: `value` is NULL or valid by the contract.
    let value = unsafe { out(value) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetRealStatus, |i| i.get_real_status(kind, value)) }
}

/// `fmi2GetIntegerStatus`.
///
/// # Safety
/// See the module documentation; `value` is NULL or a valid pointer.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `value` is NULL or valid by the contract.
    let value = unsafe { out(value) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetIntegerStatus, |i| i.get_integer_status(kind, value)) }
}

/// `fmi2GetBooleanStatus`.
///
/// # Safety
/// See the module documentation; `value` is NULL or a valid pointer.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `value` is NULL or valid by the contract.
    let value = unsafe { out(value) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetBooleanStatus, |i| i.get_boolean_status(kind, value)) }
}

/// `fmi2GetStringStatus`.
///
/// # Safety
/// See the module documentation; `value` is NULL or a valid pointer.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `value` is NULL or valid by the contract.
    let value = unsafe { out(value) };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, Func::GetStringStatus, |i| i.get_string_status(kind, value)) }
}
