//! What a model description says, the same for FMI 2.0 and 3.0: the
//! model, its interfaces, its variables (every type, arrays with their
//! dimensions) and its structure, as the reader ([`super::description`])
//! builds it from the validated document.

use super::tree::Pos;
use std::fmt;

/// A variable's type. FMI 2.0's Real is [`VarType::Float64`], its Integer
/// [`VarType::Int32`]; its Enumeration is moved as an Int32, FMI 3.0's as
/// an Int64.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum VarType {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
    Clock,
}

impl VarType {
    /// The element name of FMI 3.0 (`Float64`, ...).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            VarType::Float32 => "Float32",
            VarType::Float64 => "Float64",
            VarType::Int8 => "Int8",
            VarType::UInt8 => "UInt8",
            VarType::Int16 => "Int16",
            VarType::UInt16 => "UInt16",
            VarType::Int32 => "Int32",
            VarType::UInt32 => "UInt32",
            VarType::Int64 => "Int64",
            VarType::UInt64 => "UInt64",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Binary => "Binary",
            VarType::Enumeration => "Enumeration",
            VarType::Clock => "Clock",
        }
    }

    /// The type's name in its standard: FMI 2.0 says Real and Integer.
    pub fn name(self, fmi3: bool) -> &'static str {
        match (fmi3, self) {
            (false, VarType::Float64) => "Real",
            (false, VarType::Int32) => "Integer",
            _ => self.fmi3_name(),
        }
    }

    /// The type of an FMI 3.0 variable element (`Float64` → Float64).
    pub fn from_fmi3(element: &str) -> Option<VarType> {
        ALL.iter().copied().find(|t| t.fmi3_name() == element)
    }

    /// Numbers: the floats and integers (not Boolean, Enumeration).
    pub fn is_float(self) -> bool {
        matches!(self, VarType::Float32 | VarType::Float64)
    }

    pub fn is_integer(self) -> bool {
        matches!(
            self,
            VarType::Int8
                | VarType::UInt8
                | VarType::Int16
                | VarType::UInt16
                | VarType::Int32
                | VarType::UInt32
                | VarType::Int64
                | VarType::UInt64
                | VarType::Enumeration
        )
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.fmi3_name())
    }
}

/// Every type, in the order of the standard's table of types.
pub const ALL: [VarType; 15] = [
    VarType::Float32,
    VarType::Float64,
    VarType::Int8,
    VarType::UInt8,
    VarType::Int16,
    VarType::UInt16,
    VarType::Int32,
    VarType::UInt32,
    VarType::Int64,
    VarType::UInt64,
    VarType::Boolean,
    VarType::String,
    VarType::Binary,
    VarType::Enumeration,
    VarType::Clock,
];

/// Causality, the same words in FMI 2.0 and 3.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    pub fn parse(s: &str) -> Option<Causality> {
        Some(match s {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "structuralParameter" => Causality::StructuralParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// Variability, the same words in FMI 2.0 and 3.0 and on both sides: the
/// writer's own.
pub use crate::variable::Variability;

/// One dimension of an array variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    Fixed(u64),
    /// The value of a structural parameter (or constant) with this value
    /// reference.
    Variable(u32),
}

/// A variable as its model description declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `exact`, `approx` or `calculated`, if given.
    pub initial: Option<String>,
    pub description: String,
    pub declared_type: Option<String>,
    /// Its unit, or its declared type's.
    pub unit: Option<String>,
    /// Each element's start value as text (FMI 3.0 lists them space
    /// separated; a String's or Binary's `<Start>` elements, one each);
    /// empty if none is given.
    pub start: Vec<String>,
    /// Empty for a scalar.
    pub dimensions: Vec<Dimension>,
    /// The variable whose derivative this one is: FMI 2.0's index (from 1)
    /// turned into a value reference, FMI 3.0's value reference.
    pub derivative: Option<u32>,
    /// FMI 3.0: the clocks it belongs to (value references).
    pub clocks: Vec<u32>,
    /// FMI 3.0's `<Alias>`: the index of the variable this one names
    /// again (the same value reference, its own name and description).
    pub alias_of: Option<usize>,
    pub at: Pos,
}

impl Variable {
    pub fn is_array(&self) -> bool {
        !self.dimensions.is_empty()
    }
}

/// An entry of `ModelStructure`: a variable (its index in the variables)
/// and what it depends on directly (`None`: on every known).
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub variable: usize,
    pub dependencies: Option<Vec<usize>>,
    /// Its element (`<Unknown>`, `<Output>`, …).
    pub at: Pos,
}

/// One interface the FMU offers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InterfaceInfo {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate` (FMI 2.0) / `canSerializeFMUState` (3.0).
    pub can_serialize_fmu_state: bool,
    /// FMI 3.0 Co-Simulation.
    pub has_event_mode: bool,
    pub provides_intermediate_update: bool,
    /// FMI 2.0 ME: `completedIntegratorStepNotNeeded`; FMI 3.0:
    /// `needsCompletedIntegratorStep`.
    pub needs_completed_integrator_step: bool,
    /// FMI 3.0 Co-Simulation: the FMU's own fixed step, if it has one.
    pub fixed_internal_step_size: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// An enumeration type's items: name and value.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationType {
    pub name: String,
    pub items: Vec<(String, i64)>,
}

/// The model description of an FMU, FMI 2.0 or 3.0.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `2.0`, `3.0`, as the file says.
    pub fmi_version: String,
    pub fmi3: bool,
    pub model_name: String,
    pub description: String,
    pub generation_tool: String,
    /// FMI 2.0's `guid`, FMI 3.0's `instantiationToken`.
    pub token: String,
    pub co_simulation: Option<InterfaceInfo>,
    pub model_exchange: Option<InterfaceInfo>,
    pub scheduled_execution: Option<InterfaceInfo>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<Variable>,
    pub enumerations: Vec<EnumerationType>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    /// FMI 3.0's `EventIndicator`s (variables); FMI 2.0 gives only their
    /// number ([`ModelDescription::event_indicator_count`]).
    pub event_indicators: Vec<Unknown>,
    /// FMI 2.0's `numberOfEventIndicators`.
    pub number_of_event_indicators: Option<usize>,
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn by_value_reference(&self, ty_of: VarType, vr: u32) -> Option<&Variable> {
        self.variables.iter().find(|v| v.value_reference == vr && v.ty == ty_of)
    }

    /// The elements of a variable, its dimensions taken from their start
    /// values or from `size_of` (the current value of a structural
    /// parameter by value reference, if the caller knows better).
    pub fn elements(&self, v: &Variable, size_of: &dyn Fn(u32) -> Option<u64>) -> u64 {
        self.sizes(v, size_of).iter().product()
    }

    /// The size of each dimension of a variable (empty for a scalar), as
    /// [`ModelDescription::elements`] takes them.
    pub fn sizes(&self, v: &Variable, size_of: &dyn Fn(u32) -> Option<u64>) -> Vec<u64> {
        v.dimensions
            .iter()
            .map(|d| match d {
                Dimension::Fixed(n) => *n,
                Dimension::Variable(vr) => size_of(*vr).unwrap_or_else(|| self.start_size(*vr)),
            })
            .collect()
    }

    /// A structural parameter's start value, as a size.
    fn start_size(&self, vr: u32) -> u64 {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.ty.is_integer())
            .and_then(|v| v.start.first())
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or(0)
    }

    /// The number of continuous states: the elements of every state
    /// derivative.
    pub fn continuous_states(&self) -> usize {
        self.derivatives.iter().map(|d| self.elements(&self.variables[d.variable], &|_| None) as usize).sum()
    }

    /// The number of event indicators.
    pub fn event_indicator_count(&self) -> usize {
        match self.number_of_event_indicators {
            Some(n) => n,
            None => self
                .event_indicators
                .iter()
                .map(|e| self.elements(&self.variables[e.variable], &|_| None) as usize)
                .sum(),
        }
    }

    /// The interface's information, by kind.
    pub fn interface(&self, model_exchange: bool) -> Option<&InterfaceInfo> {
        if model_exchange {
            self.model_exchange.as_ref()
        } else {
            self.co_simulation.as_ref()
        }
    }
}
