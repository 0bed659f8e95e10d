//! What a model must offer to be exported as an FMI 2.0 FMU (co-simulation and model
//! exchange).

use crate::variables::{ModelInfo, Variable};

/// Which interface and mode the instance is in, as far as the model's setters care: in
/// co-simulation an input set is a value at a communication point; in model exchange it is a
/// continuous signal in continuous-time mode and may jump in event mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Co-simulation (and any instance before initialisation ends).
    CoSimulation,
    /// Model exchange, event mode (and initialisation).
    Event,
    /// Model exchange, continuous-time mode.
    ContinuousTime,
}

/// What an event update reports (fmi2NewDiscreteStates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventUpdate {
    /// The continuous states changed (the importer must read them again).
    pub states_changed: bool,
    /// The next time event, if there is one.
    pub next_time: Option<f64>,
}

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
    /// The instantiationToken of the FMI 3.0 description (derived from its content, like the
    /// GUID, computed once).
    fn instantiation_token() -> &'static str;
    /// The measured dependencies of the FMI 3.0 ModelStructure's unknowns, by value reference
    /// (fmi3GetVariableDependencies), computed once.
    fn dependencies() -> &'static crate::fmi::dependencies::Dependencies;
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
    /// Like [`Model::do_step`], but the step may end early at an event inside it (a contact
    /// switch): returns how far it went (h when it ran to its end). For co-simulation
    /// importers that allow an early return (FMI 3.0).
    fn do_step_until_event(&mut self, current_time: f64, h: f64) -> Result<f64, String> {
        self.do_step(current_time, h).map(|()| h)
    }
    /// A warning the last successful step raised, for the logger (the step still succeeds).
    fn take_warning(&mut self) -> Option<String> {
        None
    }
    /// Checks the state against the model's limits once it has advanced to `time` (a
    /// co-simulation step, a completed integrator step, an event update): what is beyond them
    /// becomes a warning for [`Model::take_warning`], and the results go on.
    fn watch(&mut self, _time: f64) {}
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
    /// d(unknown)/d(known) for table indices of an output, calculated parameter or state
    /// derivative and an input or continuous state, at the current point.
    fn partial_derivative(&mut self, unknown: usize, known: usize) -> Result<f64, String>;
    /// The partial derivative of an unknown (table index) with respect to the time at fixed
    /// states and inputs: zero for a time-invariant model (FMI 3.0 lists `time` as a known of
    /// what depends on it).
    fn time_partial(&mut self, _unknown: usize) -> Result<f64, String> {
        Ok(0.0)
    }
    /// Model exchange: the continuous states as (state variable, derivative variable) names, in
    /// the order of the state vector (a fixed length for every variant).
    fn states() -> &'static [(&'static str, &'static str)];
    /// Model exchange: the number of event indicators (the same for every variant).
    fn event_indicator_count() -> usize;
    /// The table's variables (names) that are the event indicators, in the order of
    /// [`Model::event_indicators`] (FMI 3.0 lists them in its ModelStructure).
    fn event_indicator_variables() -> &'static [&'static str];
    /// Tells the model the interface and mode it is in (see [`Mode`]).
    fn set_mode(&mut self, mode: Mode);
    /// Model exchange: the time of what is read next (time-varying models; the layer has
    /// checked it is finite and does not go back).
    fn set_time(&mut self, t: f64);
    /// Model exchange: the continuous states (length checked by the layer).
    fn continuous_states(&self, out: &mut [f64]);
    /// Model exchange: sets the continuous states (checked finite, length checked).
    fn set_continuous_states(&mut self, x: &[f64]);
    /// Model exchange: the states' time derivatives.
    fn derivatives(&mut self, out: &mut [f64]) -> Result<(), String>;
    /// Model exchange: the event indicators.
    fn event_indicators(&mut self, out: &mut [f64]) -> Result<(), String>;
    /// Model exchange: the states' nominal magnitudes.
    fn nominals(&self, out: &mut [f64]);
    /// Model exchange: the event update at the current time (fmi2NewDiscreteStates), also at
    /// the end of initialisation; on `Err` the model is left as it was.
    fn event_update(&mut self) -> Result<EventUpdate, String>;
    /// Appends the complete state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds an instance from [`Model::serialize`]'s bytes, validating them.
    fn deserialize(bytes: &[u8]) -> Result<Self, String>;
}
