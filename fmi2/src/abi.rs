//! The C boundary, and the only module with `unsafe`. [`crate::export_fmi2!`] emits every
//! `fmi2*` symbol from the one table in that macro: each row is an FMI function's C signature
//! and its call into the safe layer (`Instance`), with the pointers turned into slices, options
//! and strings by the helpers here. The instance lookup, the panic guard (nothing unwinds into
//! C) and the logging of a caught panic are done once, in [`with`]. All policy lives in safe
//! code.
//!
//! Every exported function has the contract of the FMI 2.0 function of the same name: `c` is
//! NULL or a pointer returned by `fmi2Instantiate` for the same model and not yet freed; array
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

/// Emits every `fmi2*` symbol of the FMI 2.0 common and Co-Simulation C API for a
/// [`Model`](crate::Model). Invoke it exactly once, at the top level of a `cdylib` crate:
///
/// ```ignore
/// fmi2_cs::export_fmi2!(MyModel);
/// ```
///
/// The layer itself defines no `#[no_mangle]` symbol, so several FMU crates can depend on it.
/// Each row of the table below is one FMI function: its C arguments after the instance `c`,
/// the [`Func`](crate::Func) whose state mask applies, and the call into the safe layer.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        type __Fmi2ExportedModel = $model;
        pub use __fmi2_exports::*;

        /// The `fmi2*` symbols (re-exported at the crate root).
        #[doc(hidden)]
        mod __fmi2_exports {
            use super::__Fmi2ExportedModel as ExportedModel;
            use $crate::Func;
            use $crate::abi::*;
            use $crate::types::*;

            /// FMI 2.0 `fmi2GetTypesPlatform`: `"default"`.
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::core::ffi::c_char {
                TYPES_PLATFORM.as_ptr()
            }

            /// FMI 2.0 `fmi2GetVersion`: `"2.0"`.
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::core::ffi::c_char {
                FMI_VERSION.as_ptr()
            }

            /// FMI 2.0 `fmi2Instantiate`.
            ///
            /// # Safety
            /// The FMI 2.0 contract for the arguments.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: fmi2String,
                fmu_type: fmi2Type,
                fmu_guid: fmi2String,
                fmu_resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions,
                _visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                let (name, guid, resources) = (instance_name, fmu_guid, fmu_resource_location);
                // SAFETY: the importer upholds the FMI 2.0 contract (see `instantiate`).
                unsafe { instantiate::<ExportedModel>(name, fmu_type, guid, resources, functions, logging_on) }
            }

            /// FMI 2.0 `fmi2FreeInstance`.
            ///
            /// # Safety
            /// The FMI 2.0 contract for the arguments; `c` is not used again.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: the importer upholds the FMI 2.0 contract (see `free_instance`).
                unsafe { free_instance::<ExportedModel>(c) }
            }

            $crate::__fmi2_functions! {
                fmi2SetDebugLogging(on: fmi2Boolean, n: usize, categories: *const fmi2String) => SetDebugLogging
                    |i| i.set_debug_logging(on != fmi2False, c_strings(categories, n).as_deref());
                fmi2SetupExperiment(
                    tolerance_defined: fmi2Boolean,
                    tolerance: fmi2Real,
                    start_time: fmi2Real,
                    stop_time_defined: fmi2Boolean,
                    stop_time: fmi2Real
                ) => SetupExperiment |i| i.setup_experiment(
                    (tolerance_defined != fmi2False).then_some(tolerance),
                    start_time,
                    (stop_time_defined != fmi2False).then_some(stop_time),
                );
                fmi2EnterInitializationMode() => EnterInitializationMode |i| i.enter_initialization_mode();
                fmi2ExitInitializationMode() => ExitInitializationMode |i| i.exit_initialization_mode();
                fmi2Terminate() => Terminate |i| i.terminate();
                fmi2Reset() => Reset |i| i.reset();
                fmi2GetReal(vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Real) => GetReal
                    |i| i.get_real(slice(vr, n), out_array(value, n));
                fmi2GetInteger(vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Integer) => GetInteger
                    |i| i.get_integer(slice(vr, n), out_array(value, n));
                fmi2GetBoolean(vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Boolean) => GetBoolean
                    |i| i.get_boolean(slice(vr, n), out_array(value, n));
                fmi2GetString(vr: *const fmi2ValueReference, n: usize, value: *mut fmi2String) => GetString
                    |i| i.get_string(slice(vr, n), out_array(value, n));
                fmi2SetReal(vr: *const fmi2ValueReference, n: usize, value: *const fmi2Real) => SetReal
                    |i| i.set_real(slice(vr, n), slice(value, n));
                fmi2SetInteger(vr: *const fmi2ValueReference, n: usize, value: *const fmi2Integer) => SetInteger
                    |i| i.set_integer(slice(vr, n), slice(value, n));
                fmi2SetBoolean(vr: *const fmi2ValueReference, n: usize, value: *const fmi2Boolean) => SetBoolean
                    |i| i.set_boolean(slice(vr, n), slice(value, n));
                fmi2SetString(vr: *const fmi2ValueReference, n: usize, value: *const fmi2String) => SetString
                    |i| i.set_string(slice(vr, n), c_strings(value, n).as_deref());
                fmi2GetFMUstate(state: *mut fmi2FMUstate) => GetFMUstate |i| i.get_fmu_state(inout(state));
                // The handle is only compared with the instance's own states, never dereferenced.
                fmi2SetFMUstate(state: fmi2FMUstate) => SetFMUstate |i| i.set_fmu_state(state);
                fmi2FreeFMUstate(state: *mut fmi2FMUstate) => FreeFMUstate |i| i.free_fmu_state(inout(state));
                fmi2SerializedFMUstateSize(state: fmi2FMUstate, size: *mut usize) => SerializedFMUstateSize
                    |i| i.serialized_fmu_state_size(state, out(size));
                // fmi2Byte is c_char: the same size and alignment as u8.
                fmi2SerializeFMUstate(state: fmi2FMUstate, buffer: *mut fmi2Byte, size: usize) => SerializeFMUstate
                    |i| i.serialize_fmu_state(state, out_array(buffer.cast::<u8>(), size));
                fmi2DeSerializeFMUstate(buffer: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate)
                    => DeSerializeFMUstate |i| i.deserialize_fmu_state(slice(buffer.cast::<u8>(), size), inout(state));
                fmi2GetDirectionalDerivative(
                    unknowns: *const fmi2ValueReference,
                    n_unknown: usize,
                    knowns: *const fmi2ValueReference,
                    n_known: usize,
                    dv_known: *const fmi2Real,
                    dv_unknown: *mut fmi2Real
                ) => GetDirectionalDerivative |i| i.get_directional_derivative(
                    slice(unknowns, n_unknown),
                    slice(knowns, n_known),
                    slice(dv_known, n_known),
                    out_array(dv_unknown, n_unknown),
                );
                fmi2SetRealInputDerivatives(
                    vr: *const fmi2ValueReference,
                    n: usize,
                    order: *const fmi2Integer,
                    value: *const fmi2Real
                ) => SetRealInputDerivatives
                    |i| i.set_real_input_derivatives(slice(vr, n), slice(order, n), slice(value, n));
                fmi2GetRealOutputDerivatives(
                    vr: *const fmi2ValueReference,
                    n: usize,
                    order: *const fmi2Integer,
                    value: *mut fmi2Real
                ) => GetRealOutputDerivatives
                    |i| i.get_real_output_derivatives(slice(vr, n), slice(order, n), out_array(value, n));
                fmi2DoStep(t: fmi2Real, h: fmi2Real, _no_set_prior_state: fmi2Boolean) => DoStep |i| i.do_step(t, h);
                fmi2CancelStep() => CancelStep |i| i.cancel_step();
                fmi2GetStatus(kind: fmi2StatusKind, value: *mut fmi2Status) => GetStatus
                    |i| i.get_status(kind, out(value));
                fmi2GetRealStatus(kind: fmi2StatusKind, value: *mut fmi2Real) => GetRealStatus
                    |i| i.get_real_status(kind, out(value));
                fmi2GetIntegerStatus(kind: fmi2StatusKind, value: *mut fmi2Integer) => GetIntegerStatus
                    |i| i.get_integer_status(kind, out(value));
                fmi2GetBooleanStatus(kind: fmi2StatusKind, value: *mut fmi2Boolean) => GetBooleanStatus
                    |i| i.get_boolean_status(kind, out(value));
                fmi2GetStringStatus(kind: fmi2StatusKind, value: *mut fmi2String) => GetStringStatus
                    |i| i.get_string_status(kind, out(value));
            }
        }
    };
}

/// The rows of [`export_fmi2!`]: one `extern "C"` function per row, taking the instance `c`
/// and the listed arguments, answering fmi2Error for an invalid `c` and fmi2Fatal for a panic.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_functions {
    ($($name:ident($($arg:ident: $ty:ty),* $(,)?) => $func:ident |$i:ident| $call:expr;)*) => {$(
        #[doc = concat!("FMI 2.0 `", stringify!($name), "`.\n\n# Safety\nThe FMI 2.0 contract for the arguments.")]
        #[unsafe(no_mangle)]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract of this function (see the
            // module documentation of `fmi2_cs::abi`): `c` is NULL or a live instance of the model,
            // each array is NULL or holds the count passed with it (read-only for inputs,
            // writable for outputs, unaliased during the call), each string is NULL or
            // NUL-terminated, each single output is NULL or writable. Those are the contracts of
            // `with`, `slice`, `out_array`, `out`, `inout` and `c_strings`.
            unsafe { with::<ExportedModel>(c, Func::$func, |$i| $call) }
        }
    )*};
}

/// What `fmi2Component` points to.
#[repr(C)]
struct Handle<M: Model> {
    /// [`MAGIC`] while the instance is alive, to catch gross misuse (a pointer that is not an
    /// instance of this library).
    magic: u64,
    inst: Instance<M>,
}

const MAGIC: u64 = u64::from_le_bytes(*b"fmi2csIN");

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
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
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
pub unsafe fn out_array<'a, T>(p: *mut T, n: usize) -> Option<Out<'a, T>> {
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
pub unsafe fn out<'a, T>(p: *mut T) -> Option<Out<'a, T>> {
    // SAFETY: forwarded contract, for one element.
    unsafe { out_array(p, 1) }
}

/// An in/out single value (read, then possibly written), `None` for NULL or misaligned.
///
/// # Safety
/// If non-NULL and aligned, `p` points to an initialized, writable `T` not otherwise accessed
/// during `'a`.
pub unsafe fn inout<'a, T>(p: *mut T) -> Option<&'a mut T> {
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
pub unsafe fn c_strings(p: *const fmi2String, n: usize) -> Option<Vec<Option<String>>> {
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

/// Runs `body`; a panic becomes `Err` with its message (dropping the payload, which can itself
/// panic, is guarded too).
fn catch<R>(body: impl FnOnce() -> R) -> Result<R, String> {
    catch_unwind(AssertUnwindSafe(body)).map_err(|payload| {
        let msg = panic_message(&*payload);
        let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
        msg
    })
}

/// Runs `body` on the instance; a panic becomes fmi2Fatal, with its message in the log and the
/// instance in the Fatal state.
fn guarded<M: Model>(inst: &mut Instance<M>, f: Func, body: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    match catch(|| body(&mut *inst)) {
        Ok(s) => s.raw(),
        Err(msg) => {
            let _ = catch(|| inst.on_panic(f, &msg));
            fmi2Fatal
        }
    }
}

/// The one entry of every function that takes an instance: looks up `c` (fmi2Error if it is
/// not an instance) and runs `body` on it, [guarded](guarded).
///
/// # Safety
/// `c` is NULL or a pointer returned by `fmi2Instantiate` for `M` that was not freed, and no
/// other call on that instance runs concurrently. `body` may call the pointer helpers of this
/// module; their contracts are the caller's.
pub unsafe fn with<M: Model>(c: fmi2Component, f: Func, body: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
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

/// `fmi2Instantiate` (the `visible` argument is ignored: there is no user interface).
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
    let (env, logger) = (cb.componentEnvironment, cb.logger);
    let log_name = name.clone().unwrap_or_default();
    let result = catch(|| {
        let sink = logger.map(|l| c_sink(l, env, &log_name));
        let args = InstantiateArgs { name, fmu_type, guid, resource_location, logging_on: logging_on != fmi2False };
        Instance::<M>::instantiate(args, sink)
            .map_or(ptr::null_mut(), |inst| Box::into_raw(Box::new(Handle { magic: MAGIC, inst })).cast::<c_void>())
    });
    result.unwrap_or_else(|msg| {
        let _ = catch(|| {
            if let Some(l) = logger {
                let text = format!("fmi2Instantiate: the model panicked: {msg}");
                c_sink(l, env, &log_name)(Status::Fatal, "logStatusFatal", &text);
            }
        });
        ptr::null_mut()
    })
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
    let _ = catch(move || drop(handle));
}
