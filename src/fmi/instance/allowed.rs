//! Which calls each state allows: the allowed-call masks of the standard's state tables
//! (FMI 2.0, sections 4.2.4 and 3.2.3; FMI 3.0, section 4.2), one bit per [`State`], and the
//! checks of a call against them.

use super::State::{self, *};
use super::{error, CallResult, Failure, Instance, Kind};
use crate::fmi::model::Model;

const fn m(states: &[State]) -> u8 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i] as u8;
        i += 1;
    }
    bits
}
/// Everything but Fatal.
pub const ANY: u8 = m(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// fmi2SetupExperiment, fmi2EnterInitializationMode.
pub const INSTANTIATED: u8 = m(&[Instantiated]);
/// fmi2ExitInitializationMode.
pub const INIT: u8 = m(&[InitializationMode]);
/// fmi2DoStep.
pub const STEP: u8 = m(&[StepComplete]);
/// fmi2Terminate.
pub const TERMINATE: u8 = m(&[StepComplete, EventMode, ContinuousTimeMode]);
/// fmi2GetXXX, fmi2GetDirectionalDerivative.
pub const GET: u8 = m(&[
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// fmi2SetReal (fmi2SetInteger/Boolean: not in Continuous-Time Mode).
pub const SET: u8 = m(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
]);
/// fmi2SetRealInputDerivatives (co-simulation).
pub const INPUT_DERIVATIVES: u8 = m(&[Instantiated, InitializationMode, StepComplete]);
/// fmi2NewDiscreteStates, fmi2EnterContinuousTimeMode.
pub const EVENT: u8 = m(&[EventMode]);
/// fmi2SetContinuousStates, fmi2CompletedIntegratorStep.
pub const CONTINUOUS: u8 = m(&[ContinuousTimeMode]);
/// fmi2EnterEventMode, fmi2SetTime.
pub const EVENT_OR_CONTINUOUS: u8 = m(&[EventMode, ContinuousTimeMode]);
/// fmi2GetContinuousStates, fmi2GetEventIndicators.
pub const STATES: u8 = m(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// fmi2GetDerivatives.
pub const DERIVATIVES: u8 = m(&[EventMode, ContinuousTimeMode, Terminated, Error]);
/// fmi2GetNominalsOfContinuousStates.
pub const NOMINALS: u8 = m(&[
    Instantiated,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// fmi2GetRealOutputDerivatives.
pub const OUTPUT_DERIVATIVES: u8 = m(&[StepComplete, Terminated, Error]);
/// fmi2GetStatus and friends.
pub const STATUS: u8 = m(&[StepComplete, Terminated]);

impl<M: Model> Instance<M> {
    /// Refuses a call the current state does not allow.
    #[inline]
    pub fn require(&self, function: &str, mask: u8) -> CallResult {
        if self.state as u8 & mask == 0 {
            return Err(self.not_allowed(function, mask));
        }
        Ok(())
    }

    /// Refuses a function of the other interface.
    #[inline]
    pub fn require_kind(&self, function: &str, kind: Kind) -> CallResult {
        if self.kind != kind {
            let mask = match kind {
                Kind::CoSimulation => State::StepComplete as u8,
                Kind::ModelExchange => State::EventMode as u8,
            };
            return Err(self.not_allowed(function, mask));
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn not_allowed(&self, function: &str, mask: u8) -> Failure {
        // A function of the other interface says so.
        let cs = State::StepComplete as u8;
        let me = State::EventMode as u8 | State::ContinuousTimeMode as u8;
        let other = match self.kind {
            Kind::ModelExchange if mask & cs != 0 && mask & me == 0 => Some("co-simulation"),
            Kind::CoSimulation if mask & me != 0 && mask & cs == 0 => Some("model-exchange"),
            _ => None,
        };
        if let Some(other) = other {
            return error(format!(
                "{function} is a {other} function; this instance is {}",
                match self.kind {
                    Kind::ModelExchange => "model exchange (fmi2ModelExchange)",
                    Kind::CoSimulation => "co-simulation (fmi2CoSimulation)",
                }
            ));
        }
        let hint = if self.state == State::Error {
            " (after fmi2Error only fmi2SetFMUstate, fmi2Reset, fmi2FreeInstance and reads are allowed)"
        } else {
            ""
        };
        error(format!(
            "{function} is not allowed in state {}{hint}",
            self.state
        ))
    }
}
