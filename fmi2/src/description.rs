//! The static model description: the one source of truth for a model's variables.
//!
//! Everything here is `const`-constructible so that an FMU crate can write its description as a
//! `static`. Builders are `const fn`; a builder applied to the wrong base type (for example
//! [`ScalarVariable::start`] on an Integer) panics, which in a `static` is a compile error.
//!
//! ```
//! use fmi2_cs::description::*;
//! static VARS: &[ScalarVariable] = &[
//!     ScalarVariable::real("k", 0, Causality::Parameter, Variability::Fixed).start(2.0),
//!     ScalarVariable::real("u", 1, Causality::Input, Variability::Continuous).start(0.0),
//!     ScalarVariable::real("y", 2, Causality::Output, Variability::Continuous)
//!         .depends_on(&[1])
//!         .initially_depends_on(&[0, 1]),
//! ];
//! static DESC: ModelDescription = ModelDescription::new("Gain", "Gain", VARS);
//! assert!(DESC.validate().is_ok());
//! ```

use std::fmt::{self, Write as _};

/// Const builder methods that each set one field (wrapped in `Some` for an optional one).
macro_rules! setters {
    (@set Some $v:expr) => { Some($v) };
    (@set $v:expr) => { $v };
    ($($(#[$doc:meta])* $f:ident: $t:ty => $field:ident $(= $some:ident)?;)*) => {$(
        $(#[$doc])*
        pub const fn $f(mut self, value: $t) -> Self {
            self.$field = setters!(@set $($some)? value);
            self
        }
    )*};
}

/// Const builder methods of [`ScalarVariable`] that set an attribute of one base type's
/// [`VarType`]; a model description that sets it on another type is a bug (a panic at compile
/// time, since the descriptions are constants).
macro_rules! kind_setters {
    ($($(#[$doc:meta])* $f:ident: $t:ty => $kind:ident.$field:ident;)*) => {$(
        $(#[$doc])*
        pub const fn $f(mut self, value: $t) -> Self {
            match &mut self.kind {
                VarType::$kind { $field, .. } => *$field = Some(value),
                _ => panic!(concat!("ScalarVariable::", stringify!($f), " is for ", stringify!($kind), " variables")),
            }
            self
        }
    )*};
}

/// `causality` of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// An independent parameter, set by the importer.
    Parameter,
    /// A parameter computed by the FMU from other parameters.
    CalculatedParameter,
    /// An input.
    Input,
    /// An output.
    Output,
    /// A local variable (exposed for inspection).
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    /// The XML spelling.
    pub const fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// `variability` of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changes only when set by the importer between steps.
    Tunable,
    /// Changes only at events.
    Discrete,
    /// Changes continuously (Real only).
    Continuous,
}

impl Variability {
    /// The XML spelling.
    pub const fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// `initial` of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// Initialized with the start value.
    Exact,
    /// Iteration variable starting at the start value.
    Approx,
    /// Computed by the FMU during initialization.
    Calculated,
}

impl Initial {
    /// The XML spelling.
    pub const fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The base type of a variable and its type-specific attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VarType {
    /// `<Real>`.
    Real {
        /// `start`.
        start: Option<f64>,
        /// `unit` (must be in the unit definitions).
        unit: Option<&'static str>,
        /// `declaredType` (must be in the type definitions).
        declared_type: Option<&'static str>,
        /// `min`.
        min: Option<f64>,
        /// `max`.
        max: Option<f64>,
        /// `nominal`.
        nominal: Option<f64>,
    },
    /// `<Integer>`.
    Integer {
        /// `start`.
        start: Option<i32>,
        /// `min`.
        min: Option<i32>,
        /// `max`.
        max: Option<i32>,
    },
    /// `<Boolean>`.
    Boolean {
        /// `start`.
        start: Option<bool>,
    },
    /// `<String>`.
    String {
        /// `start`.
        start: Option<&'static str>,
    },
}

/// The four base types, for value-reference spaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
}

impl BaseType {
    /// The XML element name.
    pub const fn as_str(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

impl VarType {
    /// The base type.
    pub const fn base(&self) -> BaseType {
        match self {
            VarType::Real { .. } => BaseType::Real,
            VarType::Integer { .. } => BaseType::Integer,
            VarType::Boolean { .. } => BaseType::Boolean,
            VarType::String { .. } => BaseType::String,
        }
    }

    /// Whether a start value is given.
    pub const fn has_start(&self) -> bool {
        match self {
            VarType::Real { start, .. } => start.is_some(),
            VarType::Integer { start, .. } => start.is_some(),
            VarType::Boolean { start } => start.is_some(),
            VarType::String { start } => start.is_some(),
        }
    }
}

/// A `<ScalarVariable>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarVariable {
    /// `name`.
    pub name: &'static str,
    /// `valueReference` (unique per base type).
    pub value_reference: u32,
    /// `description`.
    pub description: Option<&'static str>,
    /// `causality`.
    pub causality: Causality,
    /// `variability`.
    pub variability: Variability,
    /// `initial`; `None` means the standard's default for the causality/variability.
    pub initial: Option<Initial>,
    /// Type and type-specific attributes.
    pub kind: VarType,
    /// Outputs only: the `dependencies` of its `<ModelStructure><Outputs>` entry, as value
    /// references of inputs (or the independent variable). `Some(&[])` = depends on nothing,
    /// `None` = attribute omitted (depends on everything).
    pub dependencies: Option<&'static [u32]>,
    /// Initial unknowns only (outputs with initial approx/calculated, calculated parameters): the
    /// `dependencies` of its `<InitialUnknowns>` entry, as value references of inputs, the
    /// independent variable or variables with initial exact (such as parameters).
    pub initial_dependencies: Option<&'static [u32]>,
}

impl ScalarVariable {
    const fn base(name: &'static str, vr: u32, causality: Causality, variability: Variability, kind: VarType) -> Self {
        ScalarVariable {
            name,
            value_reference: vr,
            description: None,
            causality,
            variability,
            initial: None,
            kind,
            dependencies: None,
            initial_dependencies: None,
        }
    }

    /// A Real variable without start, unit or bounds.
    pub const fn real(name: &'static str, vr: u32, causality: Causality, variability: Variability) -> Self {
        Self::base(
            name,
            vr,
            causality,
            variability,
            VarType::Real { start: None, unit: None, declared_type: None, min: None, max: None, nominal: None },
        )
    }

    /// An Integer variable without start or bounds.
    pub const fn integer(name: &'static str, vr: u32, causality: Causality, variability: Variability) -> Self {
        Self::base(name, vr, causality, variability, VarType::Integer { start: None, min: None, max: None })
    }

    /// A Boolean variable without start.
    pub const fn boolean(name: &'static str, vr: u32, causality: Causality, variability: Variability) -> Self {
        Self::base(name, vr, causality, variability, VarType::Boolean { start: None })
    }

    /// A String variable without start.
    pub const fn string(name: &'static str, vr: u32, causality: Causality, variability: Variability) -> Self {
        Self::base(name, vr, causality, variability, VarType::String { start: None })
    }

    setters! {
        /// Sets `description`.
        description: &'static str => description = Some;
        /// Sets `initial`.
        initial: Initial => initial = Some;
    }

    kind_setters! {
        /// Sets the Real `start`.
        start: f64 => Real.start;
        /// Sets the Real `unit`.
        unit: &'static str => Real.unit;
        /// Sets the Real `declaredType`.
        declared_type: &'static str => Real.declared_type;
        /// Sets the Real `min`.
        min: f64 => Real.min;
        /// Sets the Real `max`.
        max: f64 => Real.max;
        /// Sets the Real `nominal`.
        nominal: f64 => Real.nominal;
        /// Sets the Integer `start`.
        start_integer: i32 => Integer.start;
        /// Sets the Integer `min`.
        min_integer: i32 => Integer.min;
        /// Sets the Integer `max`.
        max_integer: i32 => Integer.max;
        /// Sets the Boolean `start`.
        start_boolean: bool => Boolean.start;
        /// Sets the String `start`.
        start_string: &'static str => String.start;
    }

    setters! {
        /// Sets the `<Outputs>` dependencies (value references of inputs).
        depends_on: &'static [u32] => dependencies = Some;
        /// Sets the `<InitialUnknowns>` dependencies (value references of inputs and of variables
        /// with initial exact).
        initially_depends_on: &'static [u32] => initial_dependencies = Some;
    }

    /// The effective `initial`: the given one, or the standard's default (`None` for inputs and
    /// the independent variable, which have no `initial`).
    pub const fn effective_initial(&self) -> Option<Initial> {
        match self.initial {
            Some(i) => Some(i),
            None => {
                let allowed = allowed_initials(self.causality, self.variability);
                if allowed.is_empty() { None } else { Some(allowed[0]) }
            }
        }
    }

    /// Whether the variable belongs in `<ModelStructure><InitialUnknowns>`: outputs with initial
    /// approx or calculated, and calculated parameters.
    pub const fn is_initial_unknown(&self) -> bool {
        match self.causality {
            Causality::CalculatedParameter => true,
            Causality::Output => matches!(self.effective_initial(), Some(Initial::Approx) | Some(Initial::Calculated)),
            _ => false,
        }
    }
}

/// The `initial` values legal for a causality/variability combination (FMI 2.0 section 2.2.7),
/// default first. Empty when `initial` must be absent (inputs, independent) or the combination
/// itself is illegal.
pub const fn allowed_initials(c: Causality, v: Variability) -> &'static [Initial] {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => &[I::Exact],
        (C::CalculatedParameter, V::Fixed | V::Tunable) => &[I::Calculated, I::Approx],
        (C::Output, V::Constant) | (C::Local, V::Constant) => &[I::Exact],
        (C::Local, V::Fixed | V::Tunable) => &[I::Calculated, I::Approx],
        (C::Output | C::Local, V::Discrete | V::Continuous) => &[I::Calculated, I::Exact, I::Approx],
        _ => &[],
    }
}

/// Whether a causality/variability combination is legal (FMI 2.0 section 2.2.7).
pub const fn legal_combination(c: Causality, v: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (c, v),
        (C::Parameter | C::CalculatedParameter, V::Fixed | V::Tunable)
            | (C::Input, V::Discrete | V::Continuous)
            | (C::Output, V::Constant | V::Discrete | V::Continuous)
            | (C::Local, _)
            | (C::Independent, V::Continuous)
    )
}

/// SI base-unit exponents, factor and offset of a unit (`<BaseUnit>`):
/// `value_SI = factor * value + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    /// Exponent of kilogram.
    pub kg: i32,
    /// Exponent of metre.
    pub m: i32,
    /// Exponent of second.
    pub s: i32,
    /// Exponent of ampere.
    pub a: i32,
    /// Exponent of kelvin.
    pub k: i32,
    /// Exponent of mole.
    pub mol: i32,
    /// Exponent of candela.
    pub cd: i32,
    /// Exponent of radian.
    pub rad: i32,
    /// `factor`.
    pub factor: f64,
    /// `offset`.
    pub offset: f64,
}

impl BaseUnit {
    /// Dimensionless, factor 1, offset 0.
    pub const ONE: BaseUnit =
        BaseUnit { kg: 0, m: 0, s: 0, a: 0, k: 0, mol: 0, cd: 0, rad: 0, factor: 1.0, offset: 0.0 };

    setters! {
        /// Sets the kilogram exponent.
        kg: i32 => kg;
        /// Sets the metre exponent.
        m: i32 => m;
        /// Sets the second exponent.
        s: i32 => s;
        /// Sets the ampere exponent.
        a: i32 => a;
        /// Sets the kelvin exponent.
        k: i32 => k;
        /// Sets the mole exponent.
        mol: i32 => mol;
        /// Sets the candela exponent.
        cd: i32 => cd;
        /// Sets the radian exponent.
        rad: i32 => rad;
        /// Sets the factor.
        factor: f64 => factor;
        /// Sets the offset.
        offset: f64 => offset;
    }

    /// The eight exponents with their XML attribute names.
    pub const fn exponents(&self) -> [(&'static str, i32); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }
}

/// A `<Unit>` of `<UnitDefinitions>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDefinition {
    /// `name`, e.g. `"N/m"`.
    pub name: &'static str,
    /// `<BaseUnit>`; `None` omits the element (relation to SI unknown).
    pub base: Option<BaseUnit>,
}

impl UnitDefinition {
    /// A unit with the given SI relation.
    pub const fn new(name: &'static str, base: BaseUnit) -> Self {
        UnitDefinition { name, base: Some(base) }
    }

    /// A unit without `<BaseUnit>`.
    pub const fn opaque(name: &'static str) -> Self {
        UnitDefinition { name, base: None }
    }
}

/// A Real `<SimpleType>` of `<TypeDefinitions>` (only Real declared types are supported).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TypeDefinition {
    /// `name`.
    pub name: &'static str,
    /// `description`.
    pub description: Option<&'static str>,
    /// `quantity`.
    pub quantity: Option<&'static str>,
    /// `unit`.
    pub unit: Option<&'static str>,
    /// `min`.
    pub min: Option<f64>,
    /// `max`.
    pub max: Option<f64>,
    /// `nominal`.
    pub nominal: Option<f64>,
}

impl TypeDefinition {
    /// A Real type with only a name.
    pub const fn real(name: &'static str) -> Self {
        TypeDefinition { name, description: None, quantity: None, unit: None, min: None, max: None, nominal: None }
    }

    setters! {
        /// Sets `description`.
        description: &'static str => description = Some;
        /// Sets `quantity`.
        quantity: &'static str => quantity = Some;
        /// Sets `unit`.
        unit: &'static str => unit = Some;
        /// Sets `min`.
        min: f64 => min = Some;
        /// Sets `max`.
        max: f64 => max = Some;
        /// Sets `nominal`.
        nominal: f64 => nominal = Some;
    }
}

/// A `<Category>` of `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// `name`.
    pub name: &'static str,
    /// `description`.
    pub description: Option<&'static str>,
}

impl LogCategory {
    /// A category.
    pub const fn new(name: &'static str, description: &'static str) -> Self {
        LogCategory { name, description: Some(description) }
    }
}

/// The log categories the layer itself uses, appended to the model's in the XML and accepted by
/// `fmi2SetDebugLogging`. `logAll` switches every category.
pub const LAYER_LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory::new("logStatusWarning", "Messages with status fmi2Warning (reported when enabled)"),
    LogCategory::new("logStatusDiscard", "Messages with status fmi2Discard (always reported)"),
    LogCategory::new("logStatusError", "Messages with status fmi2Error (always reported)"),
    LogCategory::new("logStatusFatal", "Messages with status fmi2Fatal (always reported)"),
    LogCategory::new("logAll", "Enables or disables all categories at once"),
];

/// `<DefaultExperiment>`; every field optional.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`.
    pub step_size: Option<f64>,
}

impl DefaultExperiment {
    /// Nothing specified.
    pub const NONE: DefaultExperiment =
        DefaultExperiment { start_time: None, stop_time: None, tolerance: None, step_size: None };
}

/// The highest `maxOutputDerivativeOrder` the layer accepts.
pub const MAX_OUTPUT_DERIVATIVE_ORDER: u32 = 2;

/// The `<CoSimulation>` capability flags.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoSimulationCapabilities {
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`; when false the layer rejects a step size that
    /// differs from the first one.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`; when true the layer accepts `fmi2SetRealInputDerivatives` for
    /// continuous Real inputs and hands orders 1 and 2 to the model through
    /// [`Store::real_derivative`](crate::Store::real_derivative).
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder` (at most [`MAX_OUTPUT_DERIVATIVE_ORDER`]); when > 0 the layer
    /// answers `fmi2GetRealOutputDerivatives` through `Model::output_derivative`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (sic, as in the standard; the layer supports only `false`).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`; when true the layer refuses a second live instance.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions` (true: the layer never calls allocateMemory).
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`; when false the FMU-state functions answer fmi2Error.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`; when false the serialization functions answer fmi2Error.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`; when true `Model::directional_derivative` is called.
    pub provides_directional_derivative: bool,
}

impl CoSimulationCapabilities {
    /// What the layer provides for every model.
    pub const DEFAULT: CoSimulationCapabilities = CoSimulationCapabilities {
        needs_execution_tool: false,
        can_handle_variable_communication_step_size: true,
        can_interpolate_inputs: false,
        max_output_derivative_order: 0,
        can_run_asynchronuously: false,
        can_be_instantiated_only_once_per_process: false,
        can_not_use_memory_management_functions: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
    };
}

impl Default for CoSimulationCapabilities {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// `variableNamingConvention`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NamingConvention {
    /// `flat`: any name without CR, LF or TAB.
    Flat,
    /// `structured`: `a.b[1,2]`, `der(x)`, `'quoted name'`.
    Structured,
}

impl NamingConvention {
    /// The XML spelling.
    pub const fn as_str(self) -> &'static str {
        match self {
            NamingConvention::Flat => "flat",
            NamingConvention::Structured => "structured",
        }
    }
}

/// A model description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelDescription {
    /// `modelName`.
    pub model_name: &'static str,
    /// `modelIdentifier` (a C identifier: the shared library's file name).
    pub model_identifier: &'static str,
    /// `description`.
    pub description: Option<&'static str>,
    /// `author`.
    pub author: Option<&'static str>,
    /// `version`.
    pub version: Option<&'static str>,
    /// `copyright`.
    pub copyright: Option<&'static str>,
    /// `license`.
    pub license: Option<&'static str>,
    /// `generationTool`.
    pub generation_tool: Option<&'static str>,
    /// `variableNamingConvention`.
    pub naming_convention: NamingConvention,
    /// `<UnitDefinitions>`.
    pub units: &'static [UnitDefinition],
    /// `<TypeDefinitions>`.
    pub types: &'static [TypeDefinition],
    /// The model's own `<LogCategories>` (the layer appends [`LAYER_LOG_CATEGORIES`]).
    pub log_categories: &'static [LogCategory],
    /// `<DefaultExperiment>`; omitted when every field is `None`.
    pub default_experiment: DefaultExperiment,
    /// `<CoSimulation>` flags.
    pub capabilities: CoSimulationCapabilities,
    /// `<ModelVariables>`, in order (the XML indices are positions + 1).
    pub variables: &'static [ScalarVariable],
}

impl ModelDescription {
    /// A description with the given names and variables and defaults for the rest
    /// (structured naming, default capabilities, no units, types, categories or experiment).
    pub const fn new(
        model_name: &'static str,
        model_identifier: &'static str,
        variables: &'static [ScalarVariable],
    ) -> Self {
        ModelDescription {
            model_name,
            model_identifier,
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: Some(concat!("fmi2-cs ", env!("CARGO_PKG_VERSION"))),
            naming_convention: NamingConvention::Structured,
            units: &[],
            types: &[],
            log_categories: &[],
            default_experiment: DefaultExperiment::NONE,
            capabilities: CoSimulationCapabilities::DEFAULT,
            variables,
        }
    }

    setters! {
        /// Sets `description`.
        description: &'static str => description = Some;
        /// Sets `author`.
        author: &'static str => author = Some;
        /// Sets `version`.
        version: &'static str => version = Some;
        /// Sets `copyright`.
        copyright: &'static str => copyright = Some;
        /// Sets `license`.
        license: &'static str => license = Some;
        /// Sets `generationTool`.
        generation_tool: &'static str => generation_tool = Some;
        /// Sets `variableNamingConvention`.
        naming_convention: NamingConvention => naming_convention;
        /// Sets `<UnitDefinitions>`.
        units: &'static [UnitDefinition] => units;
        /// Sets `<TypeDefinitions>`.
        types: &'static [TypeDefinition] => types;
        /// Sets the model's log categories.
        log_categories: &'static [LogCategory] => log_categories;
        /// Sets `<DefaultExperiment>`.
        default_experiment: DefaultExperiment => default_experiment;
        /// Sets the capability flags.
        capabilities: CoSimulationCapabilities => capabilities;
    }
    /// Every log category an instance accepts: the model's, then the layer's.
    pub fn all_log_categories(&self) -> impl Iterator<Item = &'static LogCategory> + use<> {
        self.log_categories.iter().chain(LAYER_LOG_CATEGORIES.iter())
    }

    /// The variable with a base type and value reference.
    pub fn variable(&self, base: BaseType, vr: u32) -> Option<&'static ScalarVariable> {
        self.variables.iter().find(|v| v.kind.base() == base && v.value_reference == vr)
    }

    /// The variable with a name.
    pub fn variable_by_name(&self, name: &str) -> Option<&'static ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The 1-based `<ModelVariables>` index of a variable of this description.
    pub fn index_of(&self, var: &ScalarVariable) -> Option<usize> {
        self.variables.iter().position(|v| core::ptr::eq(v, var)).map(|i| i + 1)
    }

    /// A declared type by name.
    pub fn type_definition(&self, name: &str) -> Option<&'static TypeDefinition> {
        self.types.iter().find(|t| t.name == name)
    }

    /// The effective unit of a Real variable (its own, else its declared type's).
    pub fn effective_unit(&self, var: &ScalarVariable) -> Option<&'static str> {
        match var.kind {
            VarType::Real { unit, declared_type, .. } => {
                unit.or_else(|| declared_type.and_then(|t| self.type_definition(t)?.unit))
            }
            _ => None,
        }
    }

    /// The effective `(min, max)` of a Real variable (its own, else its declared type's).
    pub fn effective_real_bounds(&self, var: &ScalarVariable) -> (Option<f64>, Option<f64>) {
        match var.kind {
            VarType::Real { min, max, declared_type, .. } => {
                let t = declared_type.and_then(|t| self.type_definition(t));
                (min.or_else(|| t.and_then(|t| t.min)), max.or_else(|| t.and_then(|t| t.max)))
            }
            _ => (None, None),
        }
    }

    /// The variables that a dependency of `var` may refer to, resolved from a value reference.
    /// Value references are unique only per base type, so a reference that matches knowns of two
    /// base types is ambiguous.
    fn resolve_known(&self, vr: u32, initial: bool, of: &ScalarVariable) -> Result<&'static ScalarVariable, String> {
        let knowns: Vec<&'static ScalarVariable> = self
            .variables
            .iter()
            .filter(|v| v.value_reference == vr && !core::ptr::eq(*v, of))
            .filter(|v| {
                matches!(v.causality, Causality::Input | Causality::Independent)
                    || (initial && v.effective_initial() == Some(Initial::Exact))
            })
            .collect();
        match knowns.as_slice() {
            [one] => Ok(one),
            [] => Err(if initial {
                format!(
                    "initial dependency on value reference {vr}, which is not an input, the independent variable or a variable with initial=\"exact\""
                )
            } else {
                format!("dependency on value reference {vr}, which is not an input or the independent variable")
            }),
            many => Err(format!(
                "dependency on value reference {vr} is ambiguous: {}",
                many.iter()
                    .map(|v| format!("\"{}\" ({})", v.name, v.kind.base().as_str()))
                    .collect::<Vec<_>>()
                    .join(" and ")
            )),
        }
    }

    /// The dependencies of an unknown as sorted 1-based indices (`None` if omitted). Assumes a
    /// valid description (unresolvable references are dropped).
    pub fn dependency_indices(&self, var: &ScalarVariable, initial: bool) -> Option<Vec<usize>> {
        let list = if initial { var.initial_dependencies } else { var.dependencies }?;
        let mut idx: Vec<usize> = list
            .iter()
            .filter_map(|vr| self.resolve_known(*vr, initial, var).ok())
            .filter_map(|v| self.index_of(v))
            .collect();
        idx.sort_unstable();
        idx.dedup();
        Some(idx)
    }

    /// Checks the description against the FMI 2.0 rules and the layer's limits. Returns every
    /// problem found, each naming its variable where there is one.
    pub fn validate(&self) -> Result<(), ValidationErrors> {
        let mut errs = Vec::new();
        let mut top = |msg: String| errs.push(ValidationError::new(None, msg));

        if self.model_name.is_empty() {
            top("modelName is empty".into());
        }
        if !is_c_identifier(self.model_identifier) {
            top(format!(
                "modelIdentifier \"{}\" is not a C identifier ([A-Za-z_][A-Za-z0-9_]*)",
                self.model_identifier
            ));
        }
        for (what, text) in [
            ("modelName", Some(self.model_name)),
            ("description", self.description),
            ("author", self.author),
            ("version", self.version),
            ("copyright", self.copyright),
            ("license", self.license),
            ("generationTool", self.generation_tool),
        ] {
            if let Some(t) = text.filter(|t| has_forbidden_xml_char(t)) {
                top(format!("{what} {t:?} contains a character XML 1.0 cannot carry"));
            }
        }
        let caps = &self.capabilities;
        if caps.max_output_derivative_order > MAX_OUTPUT_DERIVATIVE_ORDER {
            top(format!(
                "maxOutputDerivativeOrder = {} is outside the range fmi2-cs supports, [0, {MAX_OUTPUT_DERIVATIVE_ORDER}]",
                caps.max_output_derivative_order
            ));
        }
        if caps.can_run_asynchronuously {
            top("canRunAsynchronuously=true is not supported by fmi2-cs".into());
        }
        if caps.can_serialize_fmu_state && !caps.can_get_and_set_fmu_state {
            top("canSerializeFMUstate=true requires canGetAndSetFMUstate=true".into());
        }
        let de = &self.default_experiment;
        for (what, v) in [
            ("startTime", de.start_time),
            ("stopTime", de.stop_time),
            ("tolerance", de.tolerance),
            ("stepSize", de.step_size),
        ] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                top(format!("DefaultExperiment {what}={v} is not finite"));
            }
        }
        if let (Some(a), Some(b)) = (de.start_time, de.stop_time)
            && b < a
        {
            top(format!("DefaultExperiment stopTime={b} is before startTime={a}"));
        }
        if let Some(t) = de.tolerance.filter(|t| *t <= 0.0) {
            top(format!("DefaultExperiment tolerance={t} must be > 0"));
        }
        if let Some(h) = de.step_size.filter(|h| *h <= 0.0) {
            top(format!("DefaultExperiment stepSize={h} must be > 0"));
        }

        // Units, types and log categories.
        for (i, u) in self.units.iter().enumerate() {
            if u.name.is_empty() || has_forbidden_xml_char(u.name) {
                top(format!("unit #{} has an empty or unprintable name", i + 1));
            }
            if self.units[..i].iter().any(|o| o.name == u.name) {
                top(format!("unit \"{}\" is defined twice", u.name));
            }
            if let Some(b) = u.base
                && (!b.factor.is_finite() || b.factor == 0.0 || !b.offset.is_finite())
            {
                top(format!(
                    "unit \"{}\" has factor={} offset={} (factor must be finite and non-zero, offset finite)",
                    u.name, b.factor, b.offset
                ));
            }
        }
        for (i, t) in self.types.iter().enumerate() {
            if t.name.is_empty() || has_forbidden_xml_char(t.name) {
                top(format!("type #{} has an empty or unprintable name", i + 1));
            }
            if self.types[..i].iter().any(|o| o.name == t.name) {
                top(format!("type \"{}\" is defined twice", t.name));
            }
            if let Some(u) = t.unit.filter(|u| !self.units.iter().any(|d| d.name == *u)) {
                top(format!("type \"{}\" uses unit \"{u}\", which is not in UnitDefinitions", t.name));
            }
            check_real_bounds(t.min, t.max, None, t.nominal, |m| top(format!("type \"{}\": {m}", t.name)));
        }
        for (i, c) in self.log_categories.iter().enumerate() {
            if c.name.is_empty() || has_forbidden_xml_char(c.name) {
                top(format!("log category #{} has an empty or unprintable name", i + 1));
            }
            if self.log_categories[..i].iter().any(|o| o.name == c.name) {
                top(format!("log category \"{}\" is listed twice", c.name));
            }
            if LAYER_LOG_CATEGORIES.iter().any(|l| l.name == c.name) {
                top(format!("log category \"{}\" is reserved by the fmi2-cs layer", c.name));
            }
        }

        // Variables.
        let mut independents = 0;
        for (i, v) in self.variables.iter().enumerate() {
            let mut err = |msg: String| errs.push(ValidationError::new(Some(v.name), msg));
            if v.name.is_empty() {
                err(format!("variable #{} has an empty name", i + 1));
            } else if let Err(why) = check_name(v.name, self.naming_convention) {
                err(format!(
                    "is not a legal name for variableNamingConvention=\"{}\": {why}",
                    self.naming_convention.as_str()
                ));
            }
            if let Some(d) = v.description.filter(|d| has_forbidden_xml_char(d)) {
                err(format!("description {d:?} contains a character XML 1.0 cannot carry"));
            }
            if self.variables[..i].iter().any(|o| o.name == v.name) {
                err("name is not unique".into());
            }
            if let Some(o) = self.variables[..i]
                .iter()
                .find(|o| o.kind.base() == v.kind.base() && o.value_reference == v.value_reference)
            {
                err(format!(
                    "{} value reference {} is already used by \"{}\"",
                    v.kind.base().as_str(),
                    v.value_reference,
                    o.name
                ));
            }
            let legal = legal_combination(v.causality, v.variability);
            if !legal {
                err(format!(
                    "causality=\"{}\" with variability=\"{}\" is not allowed",
                    v.causality.as_str(),
                    v.variability.as_str()
                ));
            }
            if v.variability == Variability::Continuous && v.kind.base() != BaseType::Real {
                err(format!("is of type {} and cannot have variability=\"continuous\"", v.kind.base().as_str()));
            }
            let allowed = allowed_initials(v.causality, v.variability);
            match v.initial {
                Some(init) if matches!(v.causality, Causality::Input | Causality::Independent) => err(format!(
                    "causality=\"{}\" must not define initial (it has initial=\"{}\")",
                    v.causality.as_str(),
                    init.as_str()
                )),
                Some(init) if legal && !allowed.contains(&init) => err(format!(
                    "initial=\"{}\" is not allowed with causality=\"{}\" and variability=\"{}\"",
                    init.as_str(),
                    v.causality.as_str(),
                    v.variability.as_str()
                )),
                _ => {}
            }
            let init = v.effective_initial();
            let needs_start = matches!(init, Some(Initial::Exact | Initial::Approx)) || v.causality == Causality::Input;
            let forbids_start = init == Some(Initial::Calculated) || v.causality == Causality::Independent;
            if needs_start && !v.kind.has_start() {
                err(format!(
                    "needs a start value (causality=\"{}\", initial=\"{}\")",
                    v.causality.as_str(),
                    init.map_or("none", Initial::as_str)
                ));
            }
            if forbids_start && v.kind.has_start() {
                err(format!(
                    "must not have a start value (causality=\"{}\", initial=\"{}\")",
                    v.causality.as_str(),
                    init.map_or("none", Initial::as_str)
                ));
            }
            if v.causality == Causality::Independent {
                independents += 1;
                if v.kind.base() != BaseType::Real {
                    err("the independent variable must be a Real".into());
                }
            }
            match v.kind {
                VarType::Real { start, unit, declared_type, nominal, .. } => {
                    if let Some(u) = unit.filter(|u| !self.units.iter().any(|d| d.name == *u)) {
                        err(format!("unit \"{u}\" is not in UnitDefinitions"));
                    }
                    if let Some(t) = declared_type.filter(|t| self.type_definition(t).is_none()) {
                        err(format!("declaredType \"{t}\" is not in TypeDefinitions"));
                    }
                    let (emin, emax) = self.effective_real_bounds(v);
                    check_real_bounds(emin, emax, start, nominal, &mut err);
                }
                VarType::Integer { start, min, max } => {
                    if let (Some(lo), Some(hi)) = (min, max)
                        && lo > hi
                    {
                        err(format!("min={lo} is greater than max={hi}"));
                    }
                    if let Some(s) = start
                        && (min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi))
                    {
                        err(format!("start={s} is outside [{}, {}]", fmt_opt_i(min, "-inf"), fmt_opt_i(max, "inf")));
                    }
                }
                VarType::Boolean { .. } => {}
                VarType::String { start } => {
                    if let Some(s) = start.filter(|s| s.contains('\0') || has_forbidden_xml_char(s)) {
                        err(format!("start {s:?} contains a character XML 1.0 cannot carry"));
                    }
                }
            }

            // ModelStructure dependencies.
            if let Some(deps) = v.dependencies {
                if v.causality != Causality::Output {
                    err("only outputs can have (Outputs) dependencies".into());
                } else {
                    check_deps(self, v, deps, false, &mut err);
                }
            }
            if let Some(deps) = v.initial_dependencies {
                if !v.is_initial_unknown() {
                    err(
                        "only initial unknowns (outputs with initial approx/calculated, calculated parameters) can have initial dependencies"
                            .into(),
                    );
                } else {
                    check_deps(self, v, deps, true, &mut err);
                }
            }
        }
        if independents > 1 {
            errs.push(ValidationError::new(
                None,
                format!("{independents} variables have causality=\"independent\"; at most one is allowed"),
            ));
        }

        if errs.is_empty() { Ok(()) } else { Err(ValidationErrors(errs)) }
    }

    /// The GUID: a 128-bit FNV-1a hash of a canonical text of the whole description, formatted
    /// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`. Deterministic; any change of a variable, unit,
    /// flag or name changes it.
    pub fn guid(&self) -> String {
        let h = fnv1a_128(self.canonical_text().as_bytes());
        let hex = format!("{h:032x}");
        format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
    }

    /// The canonical text the GUID is computed from (floats as their bit patterns, so the text
    /// depends on no formatting routine).
    pub fn canonical_text(&self) -> String {
        // Display wrappers rather than helper Strings: one allocation for the whole text.
        struct S<'a>(Option<&'a str>);
        impl fmt::Display for S<'_> {
            fn fmt(&self, w: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self.0 {
                    Some(t) => write!(w, "{}:{t}", t.len()),
                    None => w.write_str("-"),
                }
            }
        }
        struct F(Option<f64>);
        impl fmt::Display for F {
            fn fmt(&self, w: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self.0 {
                    Some(x) => write!(w, "{:016x}", x.to_bits()),
                    None => w.write_str("-"),
                }
            }
        }
        struct L<'a>(Option<&'a [u32]>);
        impl fmt::Display for L<'_> {
            fn fmt(&self, w: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self.0 {
                    Some(d) => write!(w, "{d:?}"),
                    None => w.write_str("-"),
                }
            }
        }
        let mut out = String::with_capacity(256 * (self.variables.len() + self.units.len() + self.types.len() + 4));
        let w = &mut out;
        let _ = writeln!(w, "fmi2-cs canonical description v1");
        let _ = writeln!(
            w,
            "model {} {} {} {} {} {} {} {} {}",
            S(Some(self.model_name)),
            S(Some(self.model_identifier)),
            S(self.description),
            S(self.author),
            S(self.version),
            S(self.copyright),
            S(self.license),
            S(self.generation_tool),
            self.naming_convention.as_str()
        );
        let c = &self.capabilities;
        let _ = writeln!(
            w,
            "caps {} {} {} {} {} {} {} {} {} {}",
            c.needs_execution_tool,
            c.can_handle_variable_communication_step_size,
            c.can_interpolate_inputs,
            c.max_output_derivative_order,
            c.can_run_asynchronuously,
            c.can_be_instantiated_only_once_per_process,
            c.can_not_use_memory_management_functions,
            c.can_get_and_set_fmu_state,
            c.can_serialize_fmu_state,
            c.provides_directional_derivative
        );
        let de = &self.default_experiment;
        let _ =
            writeln!(w, "experiment {} {} {} {}", F(de.start_time), F(de.stop_time), F(de.tolerance), F(de.step_size));
        for u in self.units {
            let _ = write!(w, "unit {}", S(Some(u.name)));
            if let Some(b) = u.base {
                for (n, e) in b.exponents() {
                    let _ = write!(w, " {n}={e}");
                }
                let _ = write!(w, " {} {}", F(Some(b.factor)), F(Some(b.offset)));
            }
            let _ = writeln!(w);
        }
        for t in self.types {
            let _ = writeln!(
                w,
                "type {} {} {} {} {} {} {}",
                S(Some(t.name)),
                S(t.description),
                S(t.quantity),
                S(t.unit),
                F(t.min),
                F(t.max),
                F(t.nominal)
            );
        }
        for cat in self.log_categories {
            let _ = writeln!(w, "category {} {}", S(Some(cat.name)), S(cat.description));
        }
        for v in self.variables {
            let _ = write!(
                w,
                "var {} {} {} {} {} {} ",
                S(Some(v.name)),
                v.value_reference,
                S(v.description),
                v.causality.as_str(),
                v.variability.as_str(),
                v.initial.map_or("-", Initial::as_str)
            );
            let _ = match v.kind {
                VarType::Real { start, unit, declared_type, min, max, nominal } => {
                    write!(w, "Real {} {} {} {} {} {}", F(start), S(unit), S(declared_type), F(min), F(max), F(nominal))
                }
                VarType::Integer { start, min, max } => {
                    write!(w, "Integer {start:?} {min:?} {max:?}")
                }
                VarType::Boolean { start } => write!(w, "Boolean {start:?}"),
                VarType::String { start } => write!(w, "String {}", S(start)),
            };
            let _ = writeln!(w, " deps {} init {}", L(v.dependencies), L(v.initial_dependencies));
        }
        out
    }
}

fn check_deps(desc: &ModelDescription, v: &ScalarVariable, deps: &[u32], initial: bool, err: &mut impl FnMut(String)) {
    for (k, vr) in deps.iter().enumerate() {
        if deps[..k].contains(vr) {
            err(format!("lists dependency {vr} twice"));
            continue;
        }
        if let Err(m) = desc.resolve_known(*vr, initial, v) {
            err(m);
        }
    }
}

fn check_real_bounds(
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
    nominal: Option<f64>,
    mut err: impl FnMut(String),
) {
    for (what, x) in [("min", min), ("max", max), ("start", start)] {
        if x.is_some_and(f64::is_nan) {
            err(format!("{what} is NaN"));
        }
    }
    if let Some(n) = nominal.filter(|n| !n.is_finite() || *n == 0.0) {
        err(format!("nominal={n} must be finite and non-zero"));
    }
    if let (Some(lo), Some(hi)) = (min, max)
        && lo > hi
    {
        err(format!("min={lo} is greater than max={hi}"));
    }
    if let Some(s) = start.filter(|s| !s.is_nan())
        && (min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi))
    {
        err(format!("start={s} is outside [{}, {}]", fmt_opt_f(min, "-inf"), fmt_opt_f(max, "inf")));
    }
}

fn fmt_opt_f(x: Option<f64>, none: &str) -> String {
    x.map_or(none.into(), |x| x.to_string())
}

fn fmt_opt_i(x: Option<i32>, none: &str) -> String {
    x.map_or(none.into(), |x| x.to_string())
}

/// One problem found by [`ModelDescription::validate`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidationError {
    /// The variable concerned, if any.
    pub variable: Option<&'static str>,
    /// What is wrong.
    pub message: String,
}

impl ValidationError {
    fn new(variable: Option<&'static str>, message: String) -> Self {
        ValidationError { variable, message }
    }
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.variable {
            Some(v) => write!(f, "variable \"{v}\": {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// Every problem found by [`ModelDescription::validate`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidationErrors(pub Vec<ValidationError>);

impl ValidationErrors {
    /// Whether any problem concerns `variable` and contains `needle`.
    pub fn mentions(&self, variable: Option<&str>, needle: &str) -> bool {
        self.0.iter().any(|e| e.variable == variable && e.message.contains(needle))
    }
}

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ValidationErrors {}

/// 128-bit FNV-1a.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    bytes.iter().fold(OFFSET, |h, b| (h ^ u128::from(*b)).wrapping_mul(PRIME))
}

/// 64-bit FNV-1a.
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf29ce484222325;
    const PRIME: u64 = 0x100000001b3;
    bytes.iter().fold(OFFSET, |h, b| (h ^ u64::from(*b)).wrapping_mul(PRIME))
}

fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c == '_' || c.is_ascii_alphabetic())
        && chars.all(|c| c == '_' || c.is_ascii_alphanumeric())
}

/// Characters XML 1.0 cannot carry (C0 controls other than TAB, LF, CR, and NUL).
fn has_forbidden_xml_char(s: &str) -> bool {
    s.chars().any(|c| (c < ' ' && !matches!(c, '\t' | '\n' | '\r')) || c == '\u{FFFE}' || c == '\u{FFFF}')
}

/// Checks a variable name against a naming convention (FMI 2.0 section 2.2.9).
pub fn check_name(name: &str, convention: NamingConvention) -> Result<(), String> {
    match convention {
        NamingConvention::Flat => {
            if let Some(c) = name.chars().find(|c| matches!(c, '\r' | '\n' | '\t')) {
                Err(format!("contains the control character {c:?}"))
            } else if has_forbidden_xml_char(name) {
                Err("contains a control character".into())
            } else {
                Ok(())
            }
        }
        NamingConvention::Structured => StructuredName::new(name).parse(),
    }
}

/// Recursive-descent parser of the `structured` naming grammar:
/// `name := identifier | "der(" identifier ["," unsignedInteger] ")"`,
/// `identifier := bname [arrayIndices] {"." bname [arrayIndices]}`,
/// `bname := nondigit {digit|nondigit} | qname`, `arrayIndices := "[" uint {"," uint} "]"`.
struct StructuredName<'a> {
    s: &'a [u8],
    pos: usize,
}

impl<'a> StructuredName<'a> {
    fn new(s: &'a str) -> Self {
        StructuredName { s: s.as_bytes(), pos: 0 }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.pos).copied()
    }

    fn eat(&mut self, b: u8) -> bool {
        if self.peek() == Some(b) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn fail<T>(&self, what: &str) -> Result<T, String> {
        Err(format!("{what} at position {}", self.pos + 1))
    }

    fn parse(mut self) -> Result<(), String> {
        if self.s.starts_with(b"der(") {
            self.pos = 4;
            self.identifier()?;
            if self.eat(b',') {
                self.uint()?;
            }
            if !self.eat(b')') {
                return self.fail("expected ')'");
            }
        } else {
            self.identifier()?;
        }
        if self.pos != self.s.len() {
            return self.fail("unexpected character");
        }
        Ok(())
    }

    fn identifier(&mut self) -> Result<(), String> {
        loop {
            self.bname()?;
            if self.peek() == Some(b'[') {
                self.array_indices()?;
            }
            if !self.eat(b'.') {
                return Ok(());
            }
        }
    }

    fn bname(&mut self) -> Result<(), String> {
        match self.peek() {
            Some(b'\'') => self.qname(),
            Some(c) if c == b'_' || c.is_ascii_alphabetic() => {
                while self.peek().is_some_and(|c| c == b'_' || c.is_ascii_alphanumeric()) {
                    self.pos += 1;
                }
                Ok(())
            }
            _ => self.fail("expected a name (letter, '_' or quoted name)"),
        }
    }

    fn qname(&mut self) -> Result<(), String> {
        self.pos += 1; // opening quote
        let start = self.pos;
        loop {
            match self.peek() {
                None => return self.fail("unterminated quoted name"),
                Some(b'\'') => break,
                Some(b'\\') => {
                    self.pos += 1;
                    match self.peek() {
                        Some(b'\'' | b'"' | b'?' | b'\\' | b'a' | b'b' | b'f' | b'n' | b'r' | b't' | b'v') => {
                            self.pos += 1
                        }
                        _ => return self.fail("invalid escape in quoted name"),
                    }
                }
                Some(c) if c.is_ascii_alphanumeric() || b"_!#$%&()*+,-./:;<>=?@[]^{}|~ ".contains(&c) => self.pos += 1,
                Some(_) => return self.fail("character not allowed in a quoted name"),
            }
        }
        if self.pos == start {
            return self.fail("empty quoted name");
        }
        self.pos += 1; // closing quote
        Ok(())
    }

    fn array_indices(&mut self) -> Result<(), String> {
        self.pos += 1; // '['
        loop {
            self.uint()?;
            if self.eat(b']') {
                return Ok(());
            }
            if !self.eat(b',') {
                return self.fail("expected ',' or ']'");
            }
        }
    }

    fn uint(&mut self) -> Result<(), String> {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        if self.pos == start { self.fail("expected an unsigned integer") } else { Ok(()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Causality as C;
    use Variability as V;

    static UNITS: &[UnitDefinition] = &[
        UnitDefinition::new("s", BaseUnit::ONE.s(1)),
        UnitDefinition::new("m", BaseUnit::ONE.m(1)),
        UnitDefinition::new("mm", BaseUnit::ONE.m(1).factor(0.001)),
    ];
    static TYPES: &[TypeDefinition] = &[TypeDefinition::real("Length").unit("m").min(0.0)];

    static GOOD_VARS: &[ScalarVariable] = &[
        ScalarVariable::real("time", 0, C::Independent, V::Continuous).unit("s"),
        ScalarVariable::real("tau", 1, C::Parameter, V::Fixed).start(0.5).unit("s").min(1e-9),
        ScalarVariable::real("u", 2, C::Input, V::Continuous).start(0.0),
        ScalarVariable::real("y", 3, C::Output, V::Continuous).unit("m").depends_on(&[]).initially_depends_on(&[1, 2]),
        ScalarVariable::real("rate", 4, C::CalculatedParameter, V::Fixed).initially_depends_on(&[1]),
        ScalarVariable::real("len", 5, C::Parameter, V::Tunable).declared_type("Length").start(1.0),
        ScalarVariable::integer("n", 0, C::Parameter, V::Fixed).start_integer(3).min_integer(1).max_integer(10),
        ScalarVariable::boolean("on", 0, C::Input, V::Discrete).start_boolean(true),
        ScalarVariable::string("label", 0, C::Parameter, V::Fixed).start_string("x"),
    ];

    const GOOD: ModelDescription = ModelDescription::new("Good", "Good", GOOD_VARS)
        .units(UNITS)
        .types(TYPES)
        .log_categories(&[LogCategory::new("logModel", "model messages")]);

    fn with_vars(vars: &'static [ScalarVariable]) -> ModelDescription {
        ModelDescription { variables: vars, ..GOOD }
    }

    fn errors(d: &ModelDescription) -> ValidationErrors {
        d.validate().expect_err("description should be rejected")
    }

    #[test]
    fn a_good_description_validates() {
        GOOD.validate().unwrap();
    }

    #[test]
    fn default_initials_follow_the_table() {
        let v = |c, va| ScalarVariable::real("x", 0, c, va).effective_initial();
        assert_eq!(v(C::Parameter, V::Fixed), Some(Initial::Exact));
        assert_eq!(v(C::CalculatedParameter, V::Tunable), Some(Initial::Calculated));
        assert_eq!(v(C::Output, V::Continuous), Some(Initial::Calculated));
        assert_eq!(v(C::Output, V::Constant), Some(Initial::Exact));
        assert_eq!(v(C::Local, V::Fixed), Some(Initial::Calculated));
        assert_eq!(v(C::Input, V::Continuous), None);
        assert_eq!(v(C::Independent, V::Continuous), None);
        assert!(!legal_combination(C::Parameter, V::Continuous));
        assert!(!legal_combination(C::Input, V::Fixed));
        assert!(!legal_combination(C::Independent, V::Discrete));
        assert!(legal_combination(C::Local, V::Constant));
    }

    #[test]
    fn duplicate_names_are_rejected() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("a", 0, C::Parameter, V::Fixed).start(1.0),
            ScalarVariable::real("a", 1, C::Parameter, V::Fixed).start(1.0),
        ];
        assert!(errors(&with_vars(VARS)).mentions(Some("a"), "not unique"));
    }

    #[test]
    fn duplicate_value_references_per_base_type_are_rejected() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("a", 7, C::Parameter, V::Fixed).start(1.0),
            ScalarVariable::integer("i", 7, C::Parameter, V::Fixed).start_integer(1),
            ScalarVariable::real("b", 7, C::Parameter, V::Fixed).start(1.0),
        ];
        let e = errors(&with_vars(VARS));
        assert!(e.mentions(Some("b"), "Real value reference 7 is already used by \"a\""));
        // The Integer with the same number is fine: another value-reference space.
        assert!(!e.0.iter().any(|x| x.variable == Some("i")));
    }

    #[test]
    fn illegal_causality_variability_is_rejected() {
        static VARS: &[ScalarVariable] = &[ScalarVariable::real("p", 0, C::Parameter, V::Continuous).start(1.0)];
        assert!(
            errors(&with_vars(VARS))
                .mentions(Some("p"), "causality=\"parameter\" with variability=\"continuous\" is not allowed")
        );
        static VARS2: &[ScalarVariable] = &[ScalarVariable::integer("k", 0, C::Output, V::Continuous)];
        assert!(errors(&with_vars(VARS2)).mentions(Some("k"), "cannot have variability"));
    }

    #[test]
    fn illegal_initial_is_rejected() {
        static VARS: &[ScalarVariable] =
            &[ScalarVariable::real("p", 0, C::Parameter, V::Fixed).initial(Initial::Calculated)];
        assert!(errors(&with_vars(VARS)).mentions(Some("p"), "initial=\"calculated\" is not allowed"));
        static VARS2: &[ScalarVariable] =
            &[ScalarVariable::real("u", 0, C::Input, V::Continuous).start(0.0).initial(Initial::Exact)];
        assert!(errors(&with_vars(VARS2)).mentions(Some("u"), "must not define initial"));
    }

    #[test]
    fn start_rules_are_enforced() {
        static MISSING: &[ScalarVariable] = &[
            ScalarVariable::real("p", 0, C::Parameter, V::Fixed),
            ScalarVariable::real("u", 1, C::Input, V::Continuous),
            ScalarVariable::real("a", 2, C::Output, V::Continuous).initial(Initial::Approx),
        ];
        let e = errors(&with_vars(MISSING));
        for n in ["p", "u", "a"] {
            assert!(e.mentions(Some(n), "needs a start value"), "{n}: {e}");
        }
        static FORBIDDEN: &[ScalarVariable] = &[
            ScalarVariable::real("y", 0, C::Output, V::Continuous).start(1.0),
            ScalarVariable::real("t", 1, C::Independent, V::Continuous).start(0.0),
        ];
        let e = errors(&with_vars(FORBIDDEN));
        assert!(e.mentions(Some("y"), "must not have a start value"));
        assert!(e.mentions(Some("t"), "must not have a start value"));
    }

    #[test]
    fn bounds_are_enforced() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("a", 0, C::Parameter, V::Fixed).start(5.0).min(0.0).max(1.0),
            ScalarVariable::real("b", 1, C::Parameter, V::Fixed).start(0.5).min(1.0).max(0.0),
            ScalarVariable::integer("i", 0, C::Parameter, V::Fixed).start_integer(-1).min_integer(0),
            // The declared type Length has min 0.
            ScalarVariable::real("l", 2, C::Parameter, V::Fixed).declared_type("Length").start(-1.0),
            ScalarVariable::real("n", 3, C::Parameter, V::Fixed).start(1.0).nominal(0.0),
        ];
        let e = errors(&with_vars(VARS));
        assert!(e.mentions(Some("a"), "start=5 is outside [0, 1]"), "{e}");
        assert!(e.mentions(Some("b"), "min=1 is greater than max=0"), "{e}");
        assert!(e.mentions(Some("i"), "start=-1 is outside [0, inf]"), "{e}");
        assert!(e.mentions(Some("l"), "start=-1 is outside [0, inf]"), "{e}");
        assert!(e.mentions(Some("n"), "nominal=0"), "{e}");
    }

    #[test]
    fn units_and_types_must_be_defined() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("a", 0, C::Parameter, V::Fixed).start(1.0).unit("furlong"),
            ScalarVariable::real("b", 1, C::Parameter, V::Fixed).start(1.0).declared_type("Nope"),
        ];
        let e = errors(&with_vars(VARS));
        assert!(e.mentions(Some("a"), "unit \"furlong\" is not in UnitDefinitions"));
        assert!(e.mentions(Some("b"), "declaredType \"Nope\" is not in TypeDefinitions"));
        let d = ModelDescription { types: const { &[TypeDefinition::real("T").unit("parsec")] }, ..GOOD };
        assert!(errors(&d).mentions(None, "type \"T\" uses unit \"parsec\""));
        let d = ModelDescription {
            units: const { &[UnitDefinition::opaque("m"), UnitDefinition::opaque("m")] },
            types: &[],
            variables: &[],
            ..GOOD
        };
        assert!(errors(&d).mentions(None, "unit \"m\" is defined twice"));
    }

    #[test]
    fn dependencies_must_refer_to_knowns() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("p", 0, C::Parameter, V::Fixed).start(1.0),
            ScalarVariable::real("u", 1, C::Input, V::Continuous).start(0.0),
            ScalarVariable::real("y", 2, C::Output, V::Continuous).depends_on(&[0]),
            ScalarVariable::real("z", 3, C::Output, V::Continuous).depends_on(&[1, 1]),
            ScalarVariable::real("w", 4, C::Output, V::Continuous).initially_depends_on(&[99]),
            ScalarVariable::real("q", 5, C::Parameter, V::Fixed).start(1.0).depends_on(&[1]),
            ScalarVariable::real("c", 6, C::CalculatedParameter, V::Fixed).initially_depends_on(&[0]),
        ];
        let e = errors(&with_vars(VARS));
        assert!(e.mentions(Some("y"), "value reference 0, which is not an input"), "{e}");
        assert!(e.mentions(Some("z"), "lists dependency 1 twice"), "{e}");
        assert!(e.mentions(Some("w"), "initial dependency on value reference 99"), "{e}");
        assert!(e.mentions(Some("q"), "only outputs can have"), "{e}");
        assert!(!e.0.iter().any(|x| x.variable == Some("c")), "{e}");
    }

    #[test]
    fn ambiguous_dependencies_are_rejected() {
        static VARS: &[ScalarVariable] = &[
            ScalarVariable::real("u", 0, C::Input, V::Continuous).start(0.0),
            ScalarVariable::integer("k", 0, C::Input, V::Discrete).start_integer(0),
            ScalarVariable::real("y", 1, C::Output, V::Continuous).depends_on(&[0]),
        ];
        assert!(errors(&with_vars(VARS)).mentions(Some("y"), "ambiguous"));
    }

    #[test]
    fn structured_names_are_checked() {
        for ok in ["a", "a.b", "a[1]", "a[1,2].b_3", "der(x)", "der(a.b,2)", "'a b%'", "_x"] {
            check_name(ok, NamingConvention::Structured).unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
        for bad in ["1a", "a..b", "a[]", "a[x]", "der(x", "a b", "''", "a-b", "a.", "'x"] {
            assert!(check_name(bad, NamingConvention::Structured).is_err(), "{bad} should be rejected");
        }
        assert!(check_name("a b-c", NamingConvention::Flat).is_ok());
        assert!(check_name("a\tb", NamingConvention::Flat).is_err());
        static VARS: &[ScalarVariable] = &[ScalarVariable::real("2x", 0, C::Parameter, V::Fixed).start(1.0)];
        assert!(errors(&with_vars(VARS)).mentions(Some("2x"), "not a legal name"));
    }

    #[test]
    fn description_level_rules() {
        let d = ModelDescription { model_identifier: "bad id", ..GOOD };
        assert!(errors(&d).mentions(None, "not a C identifier"));
        let d = ModelDescription { log_categories: const { &[LogCategory::new("logStatusError", "mine")] }, ..GOOD };
        assert!(errors(&d).mentions(None, "reserved by the fmi2-cs layer"));
        let d = GOOD.capabilities(CoSimulationCapabilities {
            max_output_derivative_order: 3,
            ..CoSimulationCapabilities::DEFAULT
        });
        assert!(errors(&d).mentions(None, "maxOutputDerivativeOrder = 3 is outside"));
        let d = GOOD.default_experiment(DefaultExperiment {
            start_time: Some(2.0),
            stop_time: Some(1.0),
            ..DefaultExperiment::NONE
        });
        assert!(errors(&d).mentions(None, "stopTime=1 is before startTime=2"));
        static TWO_T: &[ScalarVariable] = &[
            ScalarVariable::real("t1", 0, C::Independent, V::Continuous),
            ScalarVariable::real("t2", 1, C::Independent, V::Continuous),
        ];
        assert!(errors(&with_vars(TWO_T)).mentions(None, "at most one is allowed"));
    }

    #[test]
    fn guid_is_deterministic_and_sensitive() {
        let g = GOOD.guid();
        assert_eq!(g, GOOD.guid());
        assert_eq!(g.len(), 38);
        let bytes = g.as_bytes();
        assert_eq!((bytes[0], bytes[37]), (b'{', b'}'));
        for i in [9, 14, 19, 24] {
            assert_eq!(bytes[i], b'-', "{g}");
        }
        assert!(g[1..37].chars().all(|c| c == '-' || c.is_ascii_hexdigit() && !c.is_ascii_uppercase()));

        // Every single-field change of a variable changes the GUID.
        let base = GOOD_VARS[1];
        let variants = [
            base.start(0.25),
            base.min(0.0),
            base.unit("m"),
            base.description("x"),
            ScalarVariable { value_reference: 42, ..base },
            ScalarVariable { name: "tau2", ..base },
            ScalarVariable { variability: V::Tunable, ..base },
        ];
        let mut seen = vec![g.clone()];
        for v in variants {
            let vars: &'static [ScalarVariable] = Box::leak(
                GOOD_VARS
                    .iter()
                    .enumerate()
                    .map(|(i, x)| if i == 1 { v } else { *x })
                    .collect::<Vec<_>>()
                    .into_boxed_slice(),
            );
            let g2 = with_vars(vars).guid();
            assert!(!seen.contains(&g2), "{v:?} did not change the GUID");
            seen.push(g2);
        }
        let other_id = ModelDescription { model_identifier: "Other", ..GOOD };
        assert_ne!(other_id.guid(), g);
        let other_caps = GOOD.capabilities(CoSimulationCapabilities {
            can_serialize_fmu_state: false,
            ..CoSimulationCapabilities::DEFAULT
        });
        assert_ne!(other_caps.guid(), g);
    }

    #[test]
    fn fnv_reference_values() {
        // Published FNV-1a test vectors.
        assert_eq!(fnv1a_64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a_64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn dependency_indices_are_sorted_one_based() {
        let y = GOOD.variable_by_name("y").unwrap();
        assert_eq!(GOOD.dependency_indices(y, false), Some(vec![]));
        assert_eq!(GOOD.dependency_indices(y, true), Some(vec![2, 3]));
        let tau = GOOD.variable_by_name("tau").unwrap();
        assert_eq!(GOOD.dependency_indices(tau, true), None);
        assert_eq!(GOOD.index_of(tau), Some(2));
    }
}
