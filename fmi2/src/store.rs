//! The values of all variables of an instance, laid out from the description.

use std::ffi::{CStr, CString};
use std::sync::Arc;

use crate::description::{BaseType, ModelDescription, ScalarVariable, VarType};

/// Maps value references of one base type to slots.
#[derive(Debug)]
enum Lookup {
    /// `table[vr]` is the slot, `u32::MAX` for none (used when value references are compact).
    Dense(Vec<u32>),
    /// Sorted `(vr, slot)` pairs, for sparse value references.
    Sorted(Vec<(u32, u32)>),
}

impl Lookup {
    fn build(vrs: &[u32]) -> Lookup {
        let max = vrs.iter().copied().max().unwrap_or(0) as usize;
        if max <= 4 * vrs.len() + 64 {
            let mut t = vec![u32::MAX; if vrs.is_empty() { 0 } else { max + 1 }];
            for (slot, vr) in vrs.iter().enumerate() {
                t[*vr as usize] = slot as u32;
            }
            Lookup::Dense(t)
        } else {
            let mut v: Vec<(u32, u32)> = vrs.iter().enumerate().map(|(slot, vr)| (*vr, slot as u32)).collect();
            v.sort_unstable();
            Lookup::Sorted(v)
        }
    }

    #[inline]
    fn get(&self, vr: u32) -> Option<usize> {
        match self {
            Lookup::Dense(t) => match t.get(vr as usize) {
                Some(&s) if s != u32::MAX => Some(s as usize),
                _ => None,
            },
            Lookup::Sorted(v) => v.binary_search_by_key(&vr, |(k, _)| *k).ok().map(|i| v[i].1 as usize),
        }
    }
}

/// The slots of one base type.
#[derive(Debug)]
struct TypeLayout {
    lookup: Lookup,
    /// Index into `ModelDescription::variables` of each slot.
    var_of_slot: Vec<usize>,
}

impl TypeLayout {
    fn build(desc: &ModelDescription, base: BaseType) -> TypeLayout {
        // If a value reference is (invalidly) duplicated, the first variable wins.
        let mut var_of_slot = Vec::new();
        let mut vrs = Vec::new();
        for (i, v) in desc.variables.iter().enumerate() {
            if v.kind.base() == base && !vrs.contains(&v.value_reference) {
                var_of_slot.push(i);
                vrs.push(v.value_reference);
            }
        }
        TypeLayout { lookup: Lookup::build(&vrs), var_of_slot }
    }
}

#[derive(Debug)]
struct Layout {
    desc: &'static ModelDescription,
    /// The Real slot of the independent variable, if there is one.
    time_slot: Option<usize>,
    real: TypeLayout,
    integer: TypeLayout,
    boolean: TypeLayout,
    string: TypeLayout,
}

/// The current values of every variable of an instance: parameters, inputs, outputs and locals
/// of the four base types, addressed by value reference.
///
/// Getters and setters do no allocation (except [`Store::set_string`]); looking up a value
/// reference is an array index (or a binary search when the references are sparse). Accessing
/// a value reference that the description does not declare for that base type is a bug in the
/// model and panics (which the FMI layer reports as fmi2Fatal); use the `try_` variants to probe.
#[derive(Clone, Debug)]
pub struct Store {
    layout: Arc<Layout>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<CString>,
    /// The first and second time derivatives of each Real set by
    /// `fmi2SetRealInputDerivatives` for the next step (NaN: not set).
    derivatives: Vec<[f64; 2]>,
    parameter_revision: u64,
}

/// A copy of the numeric values, to undo a failed step without allocating.
#[derive(Clone, Debug, Default)]
pub(crate) struct NumericBackup {
    reals: Vec<f64>,
    derivatives: Vec<[f64; 2]>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
}

pub(crate) fn to_cstring_lossy(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NULs were replaced")
}

/// The typed accessors of [`Store`] for a base type stored by value: get and set (which panic
/// for a value reference the description does not have: a model bug) and `try_` get.
macro_rules! scalar_accessors {
    ($($base:ident $t:ty, $values:ident: $get:ident, $set:ident, $try_get:ident;)*) => {$(
        #[doc = concat!("The value of a ", stringify!($base), " variable. Panics if there is none with this value reference.")]
        #[inline]
        #[track_caller]
        pub fn $get(&self, vr: u32) -> $t {
            self.$values[self.slot_or_panic(BaseType::$base, vr)]
        }

        #[doc = concat!("Sets a ", stringify!($base), " variable. Panics if there is none with this value reference.")]
        #[inline]
        #[track_caller]
        pub fn $set(&mut self, vr: u32, value: $t) {
            let s = self.slot_or_panic(BaseType::$base, vr);
            self.$values[s] = value;
        }

        #[doc = concat!("The value of a ", stringify!($base), " variable, if there is one with this value reference.")]
        #[inline]
        pub fn $try_get(&self, vr: u32) -> Option<$t> {
            self.slot(BaseType::$base, vr).map(|s| self.$values[s])
        }
    )*};
}

impl Store {
    /// A store for a description, filled with the start values (0, false or "" where a variable
    /// has no start value).
    pub fn new(desc: &'static ModelDescription) -> Store {
        let real = TypeLayout::build(desc, BaseType::Real);
        let time_slot = real
            .var_of_slot
            .iter()
            .position(|i| desc.variables[*i].causality == crate::description::Causality::Independent);
        let layout = Layout {
            desc,
            time_slot,
            real,
            integer: TypeLayout::build(desc, BaseType::Integer),
            boolean: TypeLayout::build(desc, BaseType::Boolean),
            string: TypeLayout::build(desc, BaseType::String),
        };
        let mut s = Store {
            reals: vec![0.0; layout.real.var_of_slot.len()],
            integers: vec![0; layout.integer.var_of_slot.len()],
            booleans: vec![false; layout.boolean.var_of_slot.len()],
            strings: vec![CString::default(); layout.string.var_of_slot.len()],
            derivatives: vec![[f64::NAN; 2]; layout.real.var_of_slot.len()],
            layout: Arc::new(layout),
            parameter_revision: 0,
        };
        s.reset_to_start_values();
        s
    }

    /// Puts every variable back to its start value.
    pub fn reset_to_start_values(&mut self) {
        let layout = Arc::clone(&self.layout);
        let vars = layout.desc.variables;
        for (slot, i) in layout.real.var_of_slot.iter().enumerate() {
            if let VarType::Real { start, .. } = vars[*i].kind {
                self.reals[slot] = start.unwrap_or(0.0);
            }
        }
        for (slot, i) in layout.integer.var_of_slot.iter().enumerate() {
            if let VarType::Integer { start, .. } = vars[*i].kind {
                self.integers[slot] = start.unwrap_or(0);
            }
        }
        for (slot, i) in layout.boolean.var_of_slot.iter().enumerate() {
            if let VarType::Boolean { start } = vars[*i].kind {
                self.booleans[slot] = start.unwrap_or(false);
            }
        }
        for (slot, i) in layout.string.var_of_slot.iter().enumerate() {
            if let VarType::String { start } = vars[*i].kind {
                self.strings[slot] = to_cstring_lossy(start.unwrap_or(""));
            }
        }
        self.clear_derivatives();
        self.parameter_revision = self.parameter_revision.wrapping_add(1);
    }

    /// The `order`-th (1 or 2) time derivative of the Real input `vr` set by
    /// `fmi2SetRealInputDerivatives` since the last step, if any. Panics like [`Store::real`]
    /// for an undeclared `vr`.
    pub fn real_derivative(&self, vr: u32, order: usize) -> Option<f64> {
        let slot = self.slot(BaseType::Real, vr).unwrap_or_else(|| panic!("no Real variable with vr {vr}"));
        let x = *self.derivatives[slot].get(order.wrapping_sub(1))?;
        (!x.is_nan()).then_some(x)
    }

    pub(crate) fn set_real_derivative_at(&mut self, slot: usize, order: usize, x: f64) {
        self.derivatives[slot][order - 1] = x;
    }

    /// Forgets the input derivatives (after a step: they concern the step from where they
    /// were set).
    pub(crate) fn clear_derivatives(&mut self) {
        self.derivatives.iter_mut().for_each(|d| *d = [f64::NAN; 2]);
    }

    pub(crate) fn derivatives(&self) -> &[[f64; 2]] {
        &self.derivatives
    }

    pub(crate) fn derivatives_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.derivatives
    }

    /// The description the store was laid out from.
    pub fn description(&self) -> &'static ModelDescription {
        self.layout.desc
    }

    /// A counter that changes whenever the importer sets a variable that is not an input (a
    /// parameter, tunable or not) or the store is reset or restored. A model that caches values
    /// derived from parameters can compare it with the revision it computed them at.
    pub fn parameter_revision(&self) -> u64 {
        self.parameter_revision
    }

    /// Writes the current time into the independent variable, if the model has one.
    pub(crate) fn set_time(&mut self, t: f64) {
        if let Some(s) = self.layout.time_slot {
            self.reals[s] = t;
        }
    }

    pub(crate) fn bump_parameter_revision(&mut self) {
        self.parameter_revision = self.parameter_revision.wrapping_add(1);
    }

    pub(crate) fn set_parameter_revision(&mut self, r: u64) {
        self.parameter_revision = r;
    }

    fn type_layout(&self, base: BaseType) -> &TypeLayout {
        match base {
            BaseType::Real => &self.layout.real,
            BaseType::Integer => &self.layout.integer,
            BaseType::Boolean => &self.layout.boolean,
            BaseType::String => &self.layout.string,
        }
    }

    /// The slot of a value reference of a base type.
    #[inline]
    pub(crate) fn slot(&self, base: BaseType, vr: u32) -> Option<usize> {
        self.type_layout(base).lookup.get(vr)
    }

    /// The variable stored in a slot.
    pub(crate) fn variable_of_slot(&self, base: BaseType, slot: usize) -> &'static ScalarVariable {
        &self.layout.desc.variables[self.type_layout(base).var_of_slot[slot]]
    }

    /// The variable with a base type and value reference, if the description has it.
    pub fn variable(&self, base: BaseType, vr: u32) -> Option<&'static ScalarVariable> {
        self.slot(base, vr).map(|s| self.variable_of_slot(base, s))
    }

    #[cold]
    #[track_caller]
    fn missing(&self, base: BaseType, vr: u32) -> ! {
        panic!(
            "model {}: there is no {} variable with value reference {vr}",
            self.layout.desc.model_identifier,
            base.as_str()
        )
    }

    #[inline]
    #[track_caller]
    fn slot_or_panic(&self, base: BaseType, vr: u32) -> usize {
        match self.slot(base, vr) {
            Some(s) => s,
            None => self.missing(base, vr),
        }
    }

    scalar_accessors! {
        Real f64, reals: real, set_real, try_real;
        Integer i32, integers: integer, set_integer, try_integer;
        Boolean bool, booleans: boolean, set_boolean, try_boolean;
    }

    /// The value of a String variable. Panics if there is none with this value reference.
    #[track_caller]
    pub fn string(&self, vr: u32) -> &str {
        self.strings[self.slot_or_panic(BaseType::String, vr)].to_str().expect("strings are stored as UTF-8")
    }

    /// Sets a String variable (a NUL character becomes U+FFFD). Panics if there is none with
    /// this value reference.
    #[track_caller]
    pub fn set_string(&mut self, vr: u32, value: &str) {
        let s = self.slot_or_panic(BaseType::String, vr);
        self.strings[s] = to_cstring_lossy(value);
    }

    /// The value of a String variable, if there is one with this value reference.
    pub fn try_string(&self, vr: u32) -> Option<&str> {
        self.slot(BaseType::String, vr).map(|s| self.strings[s].to_str().expect("strings are stored as UTF-8"))
    }

    // Slot access for the layer.
    pub(crate) fn real_at(&self, slot: usize) -> f64 {
        self.reals[slot]
    }
    pub(crate) fn set_real_at(&mut self, slot: usize, v: f64) {
        self.reals[slot] = v;
    }
    pub(crate) fn integer_at(&self, slot: usize) -> i32 {
        self.integers[slot]
    }
    pub(crate) fn set_integer_at(&mut self, slot: usize, v: i32) {
        self.integers[slot] = v;
    }
    pub(crate) fn boolean_at(&self, slot: usize) -> bool {
        self.booleans[slot]
    }
    pub(crate) fn set_boolean_at(&mut self, slot: usize, v: bool) {
        self.booleans[slot] = v;
    }
    pub(crate) fn string_at(&self, slot: usize) -> &CStr {
        &self.strings[slot]
    }
    pub(crate) fn set_string_at(&mut self, slot: usize, v: &str) {
        self.strings[slot] = to_cstring_lossy(v);
    }

    // Whole-array access for serialization.
    pub(crate) fn reals(&self) -> &[f64] {
        &self.reals
    }
    pub(crate) fn integers(&self) -> &[i32] {
        &self.integers
    }
    pub(crate) fn booleans(&self) -> &[bool] {
        &self.booleans
    }
    pub(crate) fn strings(&self) -> &[CString] {
        &self.strings
    }
    pub(crate) fn reals_mut(&mut self) -> &mut [f64] {
        &mut self.reals
    }
    pub(crate) fn integers_mut(&mut self) -> &mut [i32] {
        &mut self.integers
    }
    pub(crate) fn booleans_mut(&mut self) -> &mut [bool] {
        &mut self.booleans
    }
    pub(crate) fn strings_mut(&mut self) -> &mut [CString] {
        &mut self.strings
    }

    /// Copies the numeric values into `b` (reusing its buffers).
    pub(crate) fn save_numeric(&self, b: &mut NumericBackup) {
        b.reals.clear();
        b.reals.extend_from_slice(&self.reals);
        b.derivatives.clear();
        b.derivatives.extend_from_slice(&self.derivatives);
        b.integers.clear();
        b.integers.extend_from_slice(&self.integers);
        b.booleans.clear();
        b.booleans.extend_from_slice(&self.booleans);
    }

    /// Restores the numeric values saved by [`Store::save_numeric`].
    pub(crate) fn restore_numeric(&mut self, b: &NumericBackup) {
        self.reals.copy_from_slice(&b.reals);
        self.derivatives.copy_from_slice(&b.derivatives);
        self.integers.copy_from_slice(&b.integers);
        self.booleans.copy_from_slice(&b.booleans);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{Causality as C, Variability as V, *};

    static VARS: &[ScalarVariable] = &[
        ScalarVariable::real("a", 3, C::Parameter, V::Fixed).start(1.5),
        ScalarVariable::real("b", 0, C::Output, V::Continuous),
        ScalarVariable::integer("i", 3, C::Parameter, V::Fixed).start_integer(-4),
        ScalarVariable::boolean("f", 9, C::Input, V::Discrete).start_boolean(true),
        ScalarVariable::string("s", 1, C::Parameter, V::Fixed).start_string("hi"),
        // A sparse value reference forces the sorted lookup for Integers.
        ScalarVariable::integer("j", 1_000_000, C::Output, V::Discrete),
    ];
    static DESC: ModelDescription = ModelDescription::new("S", "S", VARS);

    #[test]
    fn start_values_and_typed_access() {
        let mut s = Store::new(&DESC);
        assert_eq!(s.real(3), 1.5);
        assert_eq!(s.real(0), 0.0);
        assert_eq!(s.integer(3), -4);
        assert_eq!(s.integer(1_000_000), 0);
        assert!(s.boolean(9));
        assert_eq!(s.string(1), "hi");
        s.set_real(0, 2.0);
        s.set_integer(1_000_000, 7);
        s.set_boolean(9, false);
        s.set_string(1, "a\0b");
        assert_eq!(s.real(0), 2.0);
        assert_eq!(s.integer(1_000_000), 7);
        assert!(!s.boolean(9));
        assert_eq!(s.string(1), "a\u{FFFD}b");
        assert_eq!(s.try_real(1), None, "value 1 is a String reference, not a Real");
        assert_eq!(s.try_integer(2), None);
        assert_eq!(s.variable(BaseType::Real, 3).unwrap().name, "a");
        s.reset_to_start_values();
        assert_eq!(s.real(0), 0.0);
        assert_eq!(s.string(1), "hi");
        s.set_time(5.0);
        assert_eq!((s.real(0), s.real(3)), (0.0, 1.5), "no independent variable: no effect");
    }

    #[test]
    fn time_goes_to_the_independent_variable() {
        static V: &[ScalarVariable] = &[
            ScalarVariable::real("p", 0, C::Parameter, V::Fixed).start(1.0),
            ScalarVariable::real("time", 1, C::Independent, V::Continuous),
        ];
        static D: ModelDescription = ModelDescription::new("T", "T", V);
        let mut s = Store::new(&D);
        s.set_time(2.5);
        assert_eq!((s.real(0), s.real(1)), (1.0, 2.5));
    }

    #[test]
    #[should_panic(expected = "there is no Real variable with value reference 5")]
    fn unknown_value_reference_panics() {
        Store::new(&DESC).real(5);
    }

    #[test]
    fn numeric_backup_restores() {
        let mut s = Store::new(&DESC);
        let mut b = NumericBackup::default();
        s.save_numeric(&mut b);
        s.set_real(3, 9.0);
        s.set_integer(3, 9);
        s.set_boolean(9, false);
        s.restore_numeric(&b);
        assert_eq!((s.real(3), s.integer(3), s.boolean(9)), (1.5, -4, true));
    }

    #[test]
    fn lookups() {
        let d = Lookup::build(&[2, 0, 5]);
        assert!(matches!(d, Lookup::Dense(_)));
        assert_eq!((d.get(0), d.get(2), d.get(5), d.get(1), d.get(99)), (Some(1), Some(0), Some(2), None, None));
        let s = Lookup::build(&[7, 4_000_000_000, 3]);
        assert!(matches!(s, Lookup::Sorted(_)));
        assert_eq!((s.get(7), s.get(4_000_000_000), s.get(3), s.get(4)), (Some(0), Some(1), Some(2), None));
        assert_eq!(Lookup::build(&[]).get(0), None);
    }
}
