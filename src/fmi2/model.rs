//! What a model must offer to be exported as an FMI 2.0 co-simulation FMU.

use crate::variables::{ModelInfo, Variable};

/// A model behind the FMI layer. Values are read and written through the variable table; the
/// layer checks states, pointers, value references, causality and enumeration ranges before it
/// calls any of these, and reports every `Err` through the FMI logger.
pub trait Model: Clone + Send + Sized + 'static {
    /// Static facts: name, units, enumerations, default experiment, documentation.
    fn info() -> &'static ModelInfo;
    /// The variable table.
    fn variables() -> &'static [Variable<Self>];
    /// The parameters' validity rules as a user reads them, (parameter name, rule), from the
    /// table the model's validation checks: for the documentation.
    fn parameter_rules() -> Vec<(&'static str, String)>;
    /// The GUID of the model description (derived from its content, computed once).
    fn guid() -> &'static str;
    /// Start-value assignments (by variable name) that cover the model's structural variants,
    /// for the dependency analysis of the description; the first is usually empty (defaults).
    fn dependency_probes() -> Vec<Vec<(&'static str, f64)>>;

    /// A fresh instance with every start value.
    fn new() -> Self;
    /// Makes every value a getter reads current (after sets, in any mode).
    fn update(&mut self) -> Result<(), String>;
    /// Validates the parameters and computes the initial state at the start time.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String>;
    /// Advances by h > 0 (the layer has checked h and the communication point). On `Err` the
    /// model must be left exactly as it was (the layer does not copy it: no allocation per step).
    fn do_step(&mut self, current_time: f64, h: f64) -> Result<(), String>;
    /// A warning the last successful step raised, for the logger (the step still succeeds).
    fn take_warning(&mut self) -> Option<String> {
        None
    }
    /// Whether the input at table index `var` takes a first derivative (checked for every
    /// argument before any is set, so that a refused call changes nothing).
    fn input_derivative_exists(&self, var: usize) -> Result<(), String>;
    /// Sets the first derivative of the input at table index `var` (checked to be an input).
    fn set_input_derivative(&mut self, var: usize, value: f64) -> Result<(), String>;
    /// Whether the Real output at table index `var` has a first derivative (checked before any
    /// derivative is written).
    fn output_derivative_exists(&self, var: usize) -> Result<(), String>;
    /// The first time derivative of the Real output at table index `var`.
    fn output_derivative(&mut self, var: usize) -> Result<f64, String>;
    /// d(unknown)/d(known) for table indices of an output or calculated parameter and an
    /// input, at the current point.
    fn partial_derivative(&mut self, unknown: usize, known: usize) -> Result<f64, String>;
    /// Appends the complete state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds an instance from [`Model::serialize`]'s bytes, validating them.
    fn deserialize(bytes: &[u8]) -> Result<Self, String>;
}
