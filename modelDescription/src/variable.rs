//! The variable table's row type.

use crate::Interface;

/// FMI 2.0 `causality`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// `variability`, the same words in FMI 2.0 and 3.0 (the reader's too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    pub fn parse(s: &str) -> Option<Variability> {
        Some(match s {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// How the code reads and writes a variable of model `M`, with its type.
/// A variable without a setter cannot be set through FMI.
pub enum Access<M: Interface> {
    Real {
        unit: Option<&'static str>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
    /// String setters may refuse a value (e.g. a malformed way-point list)
    /// with the model's error, which says where the fault is.
    String {
        get: fn(&M) -> String,
        set: Option<StringSetter<M>>,
    },
}

/// A String variable's setter: the model refuses a value it cannot take
/// with its own error ([`Interface::Error`]), the reason its instance logs.
pub type StringSetter<M> = fn(&mut M, &str) -> Result<(), <M as Interface>::Error>;

/// The four FMI 2.0 scalar types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VariableType {
    pub fn as_str(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
            VariableType::String => "String",
        }
    }
}

/// Dependencies of an unknown in `ModelStructure`, by variable name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Deps {
    /// Attribute omitted: depends on every known.
    All,
    /// Depends on exactly these (empty: on none).
    On(&'static [&'static str]),
}

/// One row of the table: a scalar variable.
pub struct Variable<M: Interface> {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` where FMI 2.0 forbids the attribute (inputs) or it is implied.
    pub initial: Option<Initial>,
    pub access: Access<M>,
    /// For outputs: the inputs they depend on directly (feedthrough).
    pub output_deps: Deps,
    /// For initial unknowns: the knowns they are computed from.
    pub initial_deps: Deps,
    /// For a Real: the closed range [min, max] of its values (`min` and
    /// `max` in the description); the FMI layer refuses a value outside.
    pub range: Option<(f64, f64)>,
}

/// The constructors of the settable Real rows (a parameter, an input),
/// one line each, with the causality, variability and `initial` of their
/// role.
macro_rules! settable_real {
    ($($(#[$doc:meta])* $fn:ident: $causality:expr, $variability:expr, $initial:expr;)*) => {$(
        $(#[$doc])*
        pub const fn $fn(
            name: &'static str,
            vr: u32,
            unit: Option<&'static str>,
            description: &'static str,
            get: fn(&M) -> f64,
            set: fn(&mut M, f64),
        ) -> Self {
            let access = Access::Real { unit, get, set: Some(set) };
            Self::row(name, vr, description, $causality, $variability, $initial, access)
        }
    )*};
}

/// The constructors of the Integer and Boolean rows, one line each: an
/// output the model computes (no setter), an input or a parameter (with
/// one), with the causality, variability and `initial` of their role.
macro_rules! discrete {
    ($($(#[$doc:meta])* $fn:ident: $variant:ident $t:ty, $role:ident;)*) => {$(
        discrete!(@ $(#[$doc])* $fn, $variant, $t, $role);
    )*};
    (@ $(#[$doc:meta])* $fn:ident, $variant:ident, $t:ty, output) => {
        $(#[$doc])*
        pub const fn $fn(name: &'static str, vr: u32, description: &'static str, get: fn(&M) -> $t) -> Self {
            let access = Access::$variant { get, set: None };
            Self::row(name, vr, description, Causality::Output, Variability::Discrete, Some(Initial::Calculated), access)
        }
    };
    (@ $(#[$doc:meta])* $fn:ident, $variant:ident, $t:ty, input) => {
        discrete!(@@ $(#[$doc])* $fn, $variant, $t, Causality::Input, Variability::Discrete, None);
    };
    (@ $(#[$doc:meta])* $fn:ident, $variant:ident, $t:ty, parameter) => {
        discrete!(@@ $(#[$doc])* $fn, $variant, $t, Causality::Parameter, Variability::Fixed, Some(Initial::Exact));
    };
    (@@ $(#[$doc:meta])* $fn:ident, $variant:ident, $t:ty, $causality:expr, $variability:expr, $initial:expr) => {
        $(#[$doc])*
        pub const fn $fn(
            name: &'static str,
            vr: u32,
            description: &'static str,
            get: fn(&M) -> $t,
            set: fn(&mut M, $t),
        ) -> Self {
            let access = Access::$variant { get, set: Some(set) };
            Self::row(name, vr, description, $causality, $variability, $initial, access)
        }
    };
}

impl<M: Interface> Variable<M> {
    pub fn var_type(&self) -> VariableType {
        match self.access {
            Access::Real { .. } => VariableType::Real,
            Access::Integer { .. } => VariableType::Integer,
            Access::Boolean { .. } => VariableType::Boolean,
            Access::String { .. } => VariableType::String,
        }
    }

    pub fn unit(&self) -> Option<&'static str> {
        match self.access {
            Access::Real { unit, .. } => unit,
            _ => None,
        }
    }

    pub fn is_settable(&self) -> bool {
        match &self.access {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
            Access::String { set, .. } => set.is_some(),
        }
    }

    /// The effective `initial` (FMI 2.0 defaults applied), used for the
    /// start-value rule and the `InitialUnknowns` set.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial.or(match (self.causality, self.variability) {
            (Causality::Input, _) => None,
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) | (Causality::Local, _) => Some(Initial::Calculated),
        })
    }

    /// Whether the XML carries a `start` value (FMI 2.0: inputs, and
    /// initial exact or approx; never initial calculated).
    pub fn has_start(&self) -> bool {
        self.causality == Causality::Input
            || matches!(self.effective_initial(), Some(Initial::Exact) | Some(Initial::Approx))
    }

    /// Whether the variable belongs to `ModelStructure/InitialUnknowns`
    /// (FMI 2.0, section 2.2.8, for Co-Simulation).
    pub fn is_initial_unknown(&self) -> bool {
        (self.causality == Causality::Output
            && matches!(self.effective_initial(), Some(Initial::Approx) | Some(Initial::Calculated)))
            || self.causality == Causality::CalculatedParameter
    }
}

/// Constructors that keep a model's table short and readable.
impl<M: Interface> Variable<M> {
    const fn row(
        name: &'static str,
        value_reference: u32,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        access: Access<M>,
    ) -> Self {
        Variable {
            name,
            value_reference,
            description,
            causality,
            variability,
            initial,
            access,
            output_deps: Deps::All,
            initial_deps: Deps::All,
            range: None,
        }
    }

    settable_real! {
        /// A fixed Real parameter (`initial="exact"`).
        real_parameter: Causality::Parameter, Variability::Fixed, Some(Initial::Exact);
        /// A continuous Real input (no `initial`, start from `Default`).
        real_input: Causality::Input, Variability::Continuous, None;
    }

    /// A continuous Real output computed by the model (`initial="calculated"`).
    pub const fn real_output(
        name: &'static str,
        vr: u32,
        unit: Option<&'static str>,
        description: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        let access = Access::Real { unit, get, set: None };
        Self::row(name, vr, description, Causality::Output, Variability::Continuous, Some(Initial::Calculated), access)
    }

    discrete! {
        /// A discrete Integer output (`initial="calculated"`).
        integer_output: Integer i32, output;
        /// A discrete Boolean output (`initial="calculated"`).
        boolean_output: Boolean bool, output;
        /// A discrete Integer input (no `initial`, start from `Default`).
        integer_input: Integer i32, input;
        /// A discrete Boolean input (no `initial`, start from `Default`).
        boolean_input: Boolean bool, input;
        /// A fixed Integer parameter.
        integer_parameter: Integer i32, parameter;
        /// A fixed Boolean parameter.
        boolean_parameter: Boolean bool, parameter;
    }

    /// A fixed String parameter whose setter may refuse a value.
    pub const fn string_parameter(
        name: &'static str,
        vr: u32,
        description: &'static str,
        get: fn(&M) -> String,
        set: StringSetter<M>,
    ) -> Self {
        let access = Access::String { get, set: Some(set) };
        Self::row(name, vr, description, Causality::Parameter, Variability::Fixed, Some(Initial::Exact), access)
    }

    /// Give a Real the range [min, max] of its values.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.range = Some((min, max));
        self
    }

    /// Make a parameter tunable (settable in step mode).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Declare the inputs an output depends on directly.
    pub const fn output_deps(mut self, deps: Deps) -> Self {
        self.output_deps = deps;
        self
    }

    /// Declare the knowns an initial unknown is computed from.
    pub const fn initial_deps(mut self, deps: Deps) -> Self {
        self.initial_deps = deps;
        self
    }
}
