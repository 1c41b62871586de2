//! The fuzz harness: bytes in, a sequence of FMI calls on up to three RingTire instances out,
//! with the FMU's promises checked after every call. A broken promise panics, which libFuzzer
//! reports as a crash (and `tests/fuzz_corpus.rs` as a failed test):
//!
//! - every call returns a valid `fmi2Status`, never fmi2Fatal (the layer's answer to a panic
//!   inside the model) and never fmi2Pending;
//! - every fmi2Error or fmi2Discard comes with at least one logged message of that severity;
//! - every message is non-empty text for the right instance name, printed through a variadic
//!   printf-style logger (an undoubled `%` would be caught here);
//! - a Real read with fmi2OK or fmi2Warning is finite (never a NaN reported as OK);
//! - after fmi2Reset, a normal initialisation succeeds and the hub force equals the load
//!   (to 1e-10 relative), whatever happened before (the `Recover` operation).
//!
//! Arguments are arbitrary: value references (the model's or any `u32`), values from a table
//! of hostile ones (NaN, ±inf, ±f64::MAX, subnormals, 0, -0, huge, tiny) or raw bits, step
//! sizes and communication points, NULL pointers and counts that disagree with them, FMU-state
//! handles (own, freed, other instances', arbitrary integers) and serialized states (own,
//! truncated, bit-flipped, spliced with fuzzer bytes, or raw bytes).
//!
//! Three concessions to speed, so that an execution takes milliseconds, not minutes: an
//! in-range `nodes` is mapped into 8..=24, an in-range `maxStep` below 1e-5 s is raised to it,
//! and a communication step between 1e-2 s and 1e12 s is shortened to 1e-2 s (longer ones are
//! passed on: they exceed the sub-step limit and must be refused). Out-of-range values of all
//! three are passed unchanged, so the validation is fuzzed in full.

use std::ffi::CString;

use fmi2_cs::types::{fmi2CoSimulation, fmi2FMUstate, fmi2LastSuccessfulTime};
use fmi2_cs::{BaseType, VarType};
use ringtire_fmu::DESCRIPTION;
use ringtire_fmu::variables::{integer as vi, real as vr};

use crate::{Instance, Message, RINGTIRE, Status};

/// Hostile and typical Real values.
const REALS: [f64; 32] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-4,
    1e-3,
    5e-5,
    0.5,
    0.3,
    100.0,
    ringtire::spec::LOAD.default,
    1e4,
    -1e4,
    1e7,
    1e8,
    1e12,
    1e13,
    1e-9,
    1e-12,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    f64::NAN,
    -f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::EPSILON,
    0.285,
    2.6611e9,
];

/// Hostile and typical Integer values.
const INTEGERS: [i32; 12] = [0, 1, 2, 3, -1, 7, 8, 16, 128, 65536, i32::MAX, i32::MIN];

/// Reads the fuzzer's bytes; past the end everything is zero.
struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }

    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | (u64::from(self.u32()) << 32)
    }

    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Mostly a value of [`REALS`], sometimes raw bits.
    fn real(&mut self) -> f64 {
        let tag = self.u8();
        if tag < 224 { REALS[usize::from(tag) % REALS.len()] } else { f64::from_bits(self.u64()) }
    }

    fn integer(&mut self) -> i32 {
        let tag = self.u8();
        if tag < 224 { INTEGERS[usize::from(tag) % INTEGERS.len()] } else { self.u32() as i32 }
    }

    /// A count 0..=4, or (rarely) up to 64.
    fn count(&mut self) -> usize {
        let b = self.u8();
        if b < 250 { usize::from(b % 5) } else { usize::from(b % 65) }
    }

    /// Up to `max` bytes.
    fn bytes(&mut self, max: usize) -> Vec<u8> {
        let n = usize::from(self.u8()).min(max);
        (0..n).map(|_| self.u8()).collect()
    }

    /// A string: a log category, a short one, one with a NUL cut, or fuzzer bytes.
    fn string(&mut self) -> Option<CString> {
        let tag = self.u8();
        let s: Vec<u8> = match tag % 6 {
            0 => return None,
            1 => b"logInit".to_vec(),
            2 => b"logAll".to_vec(),
            3 => b"%s%n%d%%".to_vec(),
            4 => Vec::new(),
            _ => self.bytes(32),
        };
        let s: Vec<u8> = s.into_iter().filter(|b| *b != 0).collect();
        Some(CString::new(s).expect("NULs removed"))
    }
}

/// The value references of each base type in the description.
fn refs(base: BaseType) -> Vec<u32> {
    DESCRIPTION.variables.iter().filter(|v| v.kind.base() == base).map(|v| v.value_reference).collect()
}

/// An instance slot.
struct Slot {
    inst: Instance,
    /// Every FMU-state handle this instance returned (some freed since: they must be refused).
    states: Vec<fmi2FMUstate>,
    /// The end of the last successful step as the harness saw it (NaN: ask the FMU).
    time: f64,
}

/// The harness state of one execution.
/// What a run did: the evidence that a harness exercised the FMU (a harness that stopped
/// calling it would still keep every promise).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Instances created.
    pub instances: usize,
    /// fmi2Instantiate calls refused (with a wrong argument).
    pub refused_instantiations: usize,
    /// FMI calls on instances, by returned status (fmi2OK .. fmi2Pending).
    pub statuses: [usize; 6],
    /// Calls of every function with a NULL component.
    pub null_component_rounds: usize,
}

impl Stats {
    /// FMI calls on instances.
    pub fn calls(&self) -> usize {
        self.statuses.iter().sum()
    }

    /// Adds another run's counts.
    pub fn add(&mut self, o: &Stats) {
        self.instances += o.instances;
        self.refused_instantiations += o.refused_instantiations;
        self.null_component_rounds += o.null_component_rounds;
        for (a, b) in self.statuses.iter_mut().zip(o.statuses) {
            *a += b;
        }
    }
}

struct Harness<'a> {
    stats: Stats,
    r: Reader<'a>,
    slots: [Option<Slot>; 3],
    blobs: Vec<Vec<u8>>,
    reals: Vec<u32>,
    integers: Vec<u32>,
    booleans: Vec<u32>,
    strings: Vec<u32>,
    counter: usize,
}

/// Checks the promises for a call on `slot` that returned `s` with the messages `log`.
fn check(what: &str, name: &str, s: Status, log: &[Message]) {
    assert!(s != Status::Fatal, "{what} returned fmi2Fatal (a panic in the FMU): {log:#?}");
    assert!(s != Status::Pending, "{what} returned fmi2Pending (steps are synchronous): {log:#?}");
    if s == Status::Error || s == Status::Discard {
        assert!(
            log.iter().any(|m| m.status >= s),
            "{what} returned {s:?} without a message of that severity: {log:#?}"
        );
    }
    for m in log {
        assert!(!m.text.trim().is_empty(), "{what}: an empty message: {m:?}");
        assert_eq!(m.instance, name, "{what}: a message for another instance name: {m:?}");
    }
}

impl Harness<'_> {
    fn vr(&mut self, base: BaseType) -> u32 {
        let list = match base {
            BaseType::Real => &self.reals,
            BaseType::Integer => &self.integers,
            BaseType::Boolean => &self.booleans,
            BaseType::String => &self.strings,
        };
        let b = self.r.u8();
        if b < 240 && !list.is_empty() { list[usize::from(b) % list.len()] } else { self.r.u32() }
    }

    fn vrs(&mut self, base: BaseType, n: usize) -> Vec<u32> {
        (0..n).map(|_| self.vr(base)).collect()
    }

    /// With probability 1/16 NULL, else `Some(a)`.
    fn maybe_null<T>(&mut self, a: T) -> Option<T> {
        if self.r.u8().is_multiple_of(16) { None } else { Some(a) }
    }

    fn instantiate(&mut self, k: usize) {
        self.slots[k] = None;
        self.counter += 1;
        let name = format!("fuzz{}", self.counter);
        let mut args = RINGTIRE.args(&name);
        let tag = self.r.u8();
        // Mostly valid; sometimes one argument wrong.
        match tag % 16 {
            0 => args.name = None,
            1 => args.name = Some(CString::default()),
            2 => args.fmu_type = i32::from(self.r.u8()) - 1,
            3 => args.guid = None,
            4 => args.guid = Some(c"{00000000-0000-0000-0000-000000000000}".to_owned()),
            5 => args.resource_location = None,
            6 => args.functions = false,
            _ => {}
        }
        args.logging_on = self.r.bool();
        // A NULL resource location is allowed (the model reads no resources).
        let valid = match tag % 16 {
            2 => args.fmu_type == fmi2CoSimulation,
            5 => true,
            t => t >= 7,
        };
        match RINGTIRE.instantiate_raw(&args) {
            Ok(inst) => {
                assert!(valid, "instantiated with {args:?}");
                self.stats.instances += 1;
                self.slots[k] = Some(Slot { inst, states: Vec::new(), time: 0.0 });
            }
            Err(log) => {
                assert!(!valid, "a valid fmi2Instantiate failed: {log:#?}");
                self.stats.refused_instantiations += 1;
                if args.functions {
                    assert!(log.iter().any(|m| m.status == Status::Error), "refused without a message");
                }
            }
        }
    }

    /// The value `x` for `vr`, with the speed concessions of the module documentation.
    fn tame_real(vr: u32, x: f64) -> f64 {
        if vr == vr::MAX_STEP && (1e-9..1e-5).contains(&x) { 1e-5 } else { x }
    }

    fn tame_integer(vr: u32, x: i32) -> i32 {
        if vr == vi::NODES && (8..=65536).contains(&x) { 8 + x % 17 } else { x }
    }

    fn tame_step(h: f64) -> f64 {
        if h > 1e-2 && h < 1e12 { 1e-2 } else { h }
    }

    /// One operation on slot `k`.
    fn call(&mut self, k: usize, op: u8) {
        let Some(mut slot) = self.slots[k].take() else {
            return;
        };
        let name = slot.inst.name().to_owned();
        let (what, s): (&str, Status) = match op {
            0 => ("fmi2SetupExperiment", {
                let tol = if self.r.bool() { Some(self.r.real()) } else { None };
                let start = if self.r.bool() { 0.0 } else { self.r.real() };
                let stop = if self.r.bool() { Some(self.r.real()) } else { None };
                let s = slot.inst.setup_experiment(tol, start, stop);
                if s <= Status::Warning {
                    slot.time = start;
                }
                s
            }),
            1 => ("fmi2EnterInitializationMode", slot.inst.enter_initialization_mode()),
            2 => ("fmi2ExitInitializationMode", slot.inst.exit_initialization_mode()),
            3 => ("fmi2Terminate", slot.inst.terminate()),
            4 => ("fmi2Reset", {
                slot.time = 0.0;
                slot.inst.reset()
            }),
            5 => ("fmi2SetReal", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Real, n);
                let xs: Vec<f64> = vrs.iter().map(|v| Self::tame_real(*v, self.r.real())).collect();
                let (a, b) = (self.maybe_null(&vrs[..]), self.maybe_null(&xs[..]));
                slot.inst.set_real_raw(a, b, n)
            }),
            6 => ("fmi2SetInteger", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Integer, n);
                let xs: Vec<i32> = vrs.iter().map(|v| Self::tame_integer(*v, self.r.integer())).collect();
                let (a, b) = (self.maybe_null(&vrs[..]), self.maybe_null(&xs[..]));
                slot.inst.set_integer_raw(a, b, n)
            }),
            7 => ("fmi2SetBoolean", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Boolean, n);
                let xs: Vec<i32> = (0..n).map(|_| self.r.integer()).collect();
                let (a, b) = (self.maybe_null(&vrs[..]), self.maybe_null(&xs[..]));
                slot.inst.set_boolean_raw(a, b, n)
            }),
            8 => ("fmi2SetString", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::String, n);
                let xs: Vec<Option<CString>> = (0..n).map(|_| self.r.string()).collect();
                let (a, b) = (self.maybe_null(&vrs[..]), self.maybe_null(&xs[..]));
                slot.inst.set_string_raw(a, b, n)
            }),
            9 => ("fmi2GetReal", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Real, n);
                let mut out = vec![0.0; n];
                let a = self.maybe_null(&vrs[..]);
                let null_out = self.r.u8().is_multiple_of(16);
                let s = slot.inst.get_real_raw(a, if null_out { None } else { Some(&mut out) }, n);
                if s <= Status::Warning && !null_out {
                    for (v, x) in vrs.iter().zip(&out) {
                        assert!(x.is_finite(), "fmi2GetReal returned {x} for value reference {v} with {s:?}");
                    }
                }
                s
            }),
            10 => ("fmi2GetInteger", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Integer, n);
                let mut out = vec![0; n];
                let a = self.maybe_null(&vrs[..]);
                slot.inst.get_integer_raw(a, Some(&mut out), n)
            }),
            11 => ("fmi2GetBoolean", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Boolean, n);
                let mut out = vec![0; n];
                let a = self.maybe_null(&vrs[..]);
                let s = slot.inst.get_boolean_raw(a, Some(&mut out), n);
                if s <= Status::Warning {
                    assert!(out.iter().all(|b| *b == 0 || *b == 1), "fmi2GetBoolean wrote {out:?}");
                }
                s
            }),
            12 => ("fmi2GetString", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::String, n);
                let a = self.maybe_null(&vrs[..]);
                let out = !self.r.u8().is_multiple_of(16);
                slot.inst.get_string_raw(a, out, n).0
            }),
            13 => ("fmi2DoStep", {
                if slot.time.is_nan() {
                    let (s, t) = slot.inst.real_status(fmi2LastSuccessfulTime);
                    check("fmi2GetRealStatus", &name, s, &slot.inst.take_messages());
                    slot.time = if s <= Status::Warning { t } else { 0.0 };
                }
                let tc = if self.r.u8() < 224 { slot.time } else { self.r.real() };
                let h = if self.r.u8() < 224 {
                    [1e-4, 1e-3, 5e-5, 2.5e-4][usize::from(self.r.u8() % 4)]
                } else {
                    Self::tame_step(self.r.real())
                };
                let s = slot.inst.do_step(tc, h);
                if s <= Status::Warning {
                    slot.time = tc + h;
                }
                s
            }),
            14 => ("fmi2GetFMUstate", {
                let mut h: fmi2FMUstate = if self.r.bool() || slot.states.is_empty() {
                    std::ptr::null_mut()
                } else {
                    slot.states[usize::from(self.r.u8()) % slot.states.len()]
                };
                let null_slot = self.r.u8().is_multiple_of(16);
                let s = slot.inst.get_fmu_state(if null_slot { None } else { Some(&mut h) });
                if s <= Status::Warning && !h.is_null() && !slot.states.contains(&h) {
                    slot.states.push(h);
                }
                s
            }),
            15 => ("fmi2SetFMUstate", {
                let h = self.handle(&slot);
                slot.time = f64::NAN;
                slot.inst.set_fmu_state(&h)
            }),
            16 => ("fmi2FreeFMUstate", {
                let mut h = self.handle(&slot);
                let null_slot = self.r.u8().is_multiple_of(16);
                slot.inst.free_fmu_state(if null_slot { None } else { Some(&mut h) })
            }),
            17 => ("fmi2SerializeFMUstate", {
                let h = self.handle(&slot);
                let mut n = 0usize;
                let s = slot.inst.serialized_size(&h, if self.r.u8().is_multiple_of(16) { None } else { Some(&mut n) });
                if s > Status::Warning {
                    s
                } else {
                    let wrong = self.r.u8().is_multiple_of(8);
                    let len = if wrong { n.saturating_sub(1 + usize::from(self.r.u8())) } else { n };
                    let mut buf = vec![0u8; len];
                    let s = slot.inst.serialize_raw(&h, Some(&mut buf), len);
                    if s <= Status::Warning {
                        assert!(!wrong || len == n, "a wrong buffer size was accepted");
                        if self.blobs.len() < 8 {
                            self.blobs.push(buf);
                        }
                    }
                    s
                }
            }),
            18 => ("fmi2DeSerializeFMUstate", {
                let bytes = self.blob();
                let mut h: fmi2FMUstate =
                    if self.r.bool() || slot.states.is_empty() { std::ptr::null_mut() } else { self.handle(&slot) };
                let null_bytes = self.r.u8().is_multiple_of(16);
                let s =
                    slot.inst.deserialize_raw(if null_bytes { None } else { Some(&bytes) }, bytes.len(), Some(&mut h));
                if s <= Status::Warning && !h.is_null() && !slot.states.contains(&h) {
                    slot.states.push(h);
                }
                s
            }),
            19 => ("fmi2Get*Status", {
                let kind = i32::from(self.r.u8() % 6) - 1;
                let out = !self.r.u8().is_multiple_of(16);
                let all = slot.inst.get_statuses(kind, out);
                // Report the most severe; all are checked for Fatal/Pending.
                all.into_iter().max().expect("five statuses")
            }),
            20 => ("fmi2SetDebugLogging", {
                let n = self.r.count();
                let cats: Vec<Option<CString>> = (0..n).map(|_| self.r.string()).collect();
                let on = self.r.bool();
                let a = self.maybe_null(&cats[..]);
                slot.inst.set_debug_logging_raw(on, a, n)
            }),
            21 => ("fmi2GetDirectionalDerivative", {
                let (nu, nk) = (self.r.count(), self.r.count());
                let u = self.vrs(BaseType::Real, nu);
                let kn = self.vrs(BaseType::Real, nk);
                let dk: Vec<f64> = (0..nk).map(|_| self.r.real()).collect();
                let mut du = vec![0.0; nu];
                slot.inst.get_directional_derivative_raw(Some(&u), Some(&kn), Some(&dk), Some(&mut du), nu, nk)
            }),
            22 => ("fmi2*RealInputDerivatives", {
                let n = self.r.count();
                let vrs = self.vrs(BaseType::Real, n);
                let (order, mut values) = (vec![1; n], vec![0.0; n]);
                let set = slot.inst.set_real_input_derivatives(&vrs, &order, &values);
                set.max(slot.inst.get_real_output_derivatives(&vrs, &order, &mut values))
            }),
            23 => ("fmi2CancelStep", slot.inst.cancel_step()),
            _ => ("Recover", {
                let s = slot.inst.reset();
                check("fmi2Reset", &name, s, &slot.inst.take_messages());
                assert_eq!(s, Status::Ok, "fmi2Reset failed");
                self.recover(&mut slot);
                slot.time = 0.0;
                Status::Ok
            }),
        };
        let log = slot.inst.take_messages();
        check(what, &name, s, &log);
        self.stats.statuses[s as usize] += 1;
        self.slots[k] = Some(slot);
    }

    /// After fmi2Reset: a normal initialisation works and balances the load.
    fn recover(&mut self, slot: &mut Slot) {
        crate::assert_initialises(&mut slot.inst, 16, "Recover");
    }

    /// A state handle: own (live or freed), another instance's, NULL, or any integer.
    fn handle(&mut self, slot: &Slot) -> fmi2FMUstate {
        let tag = self.r.u8();
        match tag % 8 {
            0 => std::ptr::null_mut(),
            1 => std::ptr::without_provenance_mut(self.r.u64() as usize),
            2 => {
                let other: Vec<fmi2FMUstate> =
                    self.slots.iter().flatten().flat_map(|s| s.states.iter().copied()).collect();
                if other.is_empty() { std::ptr::null_mut() } else { other[usize::from(self.r.u8()) % other.len()] }
            }
            _ if !slot.states.is_empty() => slot.states[usize::from(self.r.u8()) % slot.states.len()],
            _ => std::ptr::null_mut(),
        }
    }

    /// Bytes to deserialize: a saved blob as is, truncated, bit-flipped or spliced, or raw.
    fn blob(&mut self) -> Vec<u8> {
        let tag = self.r.u8();
        if self.blobs.is_empty() || tag.is_multiple_of(8) {
            return self.r.bytes(255);
        }
        let mut b = self.blobs[usize::from(self.r.u8()) % self.blobs.len()].clone();
        match tag % 8 {
            1 => {
                let n = (self.r.u32() as usize) % (b.len() + 1);
                b.truncate(n);
            }
            2 | 3 => {
                for _ in 0..=(self.r.u8() % 4) {
                    let bit = (self.r.u32() as usize) % (8 * b.len().max(1));
                    if let Some(x) = b.get_mut(bit / 8) {
                        *x ^= 1 << (bit % 8);
                    }
                }
            }
            4 => {
                let at = (self.r.u32() as usize) % (b.len() + 1);
                let extra = self.r.bytes(16);
                b.splice(at..at, extra);
            }
            _ => {}
        }
        b
    }
}

/// Runs the calls encoded in `data`; panics on a broken promise. Returns what it did.
pub fn run(data: &[u8]) -> Stats {
    let mut h = Harness {
        stats: Stats::default(),
        r: Reader { data, pos: 0 },
        slots: [None, None, None],
        blobs: Vec::new(),
        reals: refs(BaseType::Real),
        integers: refs(BaseType::Integer),
        booleans: refs(BaseType::Boolean),
        strings: refs(BaseType::String),
        counter: 0,
    };
    // Sanity of the table the harness draws from.
    debug_assert!(DESCRIPTION.variables.iter().all(|v| !matches!(v.kind, VarType::String { .. })));
    let mut ops = 0;
    while !h.r.done() && ops < 256 {
        ops += 1;
        let b = h.r.u8();
        let k = usize::from(b >> 6) % 3;
        match b & 0x3f {
            0..=2 => h.instantiate(k),
            3 => h.slots[k] = None,
            4 => {
                for (what, s) in RINGTIRE.functions.call_everything_with_a_null_component() {
                    assert_eq!(s, Status::Error, "{what} with a NULL component");
                }
                h.stats.null_component_rounds += 1;
            }
            op => {
                h.call(k, (op - 5) % 25);
            }
        }
    }
    h.stats
}
