//! The model-exchange state machine (FMI 2.0, section 3.2.3) of an [`Instance`]: time, the
//! continuous states, their derivatives, event indicators and event iteration. The calls it
//! shares with co-simulation (values, FMU states, derivatives of outputs) are the instance's.

use super::{allowed, error, Api, CallResult, Failure, Instance, Kind, State, CAT_CALLS};
use crate::fmi::model::Model;
use crate::num::Num;

/// fmi2EventInfo, as the layer reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    /// Another event iteration is needed (never: one update settles the model).
    pub new_discrete_states_needed: bool,
    /// The model asks to end the simulation (never).
    pub terminate_simulation: bool,
    /// The nominals changed (never: they are fixed).
    pub nominals_changed: bool,
    /// The continuous states changed: the importer must read them again.
    pub values_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    /// fmi2ExitInitializationMode of a model-exchange instance: into Event Mode.
    pub(super) fn exit_to_event_mode(&mut self) -> CallResult {
        self.enter(State::EventMode);
        self.settle();
        Ok(())
    }

    /// The states that allow fmi2GetDerivatives or fmi2GetNominalsOfContinuousStates (`fmi2`):
    /// FMI 3.0 allows fmi3GetContinuousStateDerivatives and fmi3GetNominalsOfContinuousStates
    /// where it allows fmi3GetContinuousStates (also in Initialization Mode; the nominals not
    /// in Instantiated).
    #[inline]
    fn fmi3_or(&self, fmi2: u8) -> u8 {
        match self.api() {
            Api::Fmi2 => fmi2,
            Api::Fmi3 => allowed::STATES,
        }
    }

    /// At an event: fmi2SetTime may not go back before now, and no integrator step has been
    /// completed since.
    fn settle(&mut self) {
        self.earliest = self.now.time;
        self.last_step = f64::NEG_INFINITY;
    }

    fn me_call(&self, function: &str, mask: u8) -> CallResult {
        self.require_kind(function, Kind::ModelExchange)?;
        self.require(function, mask)
    }

    /// Checks an array length against the model's count.
    #[inline(always)]
    fn count(function: &str, what: &str, n: usize, expected: usize) -> CallResult {
        if n != expected {
            return Err(Self::miscount(function, what, n, expected));
        }
        Ok(())
    }

    // Out of line: the usual call carries none of the message.
    #[cold]
    #[inline(never)]
    fn miscount(function: &str, what: &str, n: usize, expected: usize) -> Failure {
        error(format!(
            "{function}: {what} = {n}, but the model has {expected}"
        ))
    }

    /// Before the end of initialisation (and after an fmi2Error, which may come before it) the
    /// model is built on a read; in Event and Continuous-Time Mode it exists, and the states'
    /// calls need none of the outputs a read prepares (a right-hand side costs the arithmetic
    /// of the derivatives alone).
    #[inline]
    fn built(&mut self, function: &str) -> CallResult {
        if matches!(self.state, State::InitializationMode | State::Error) {
            self.prepare_read(function)?;
        }
        Ok(())
    }

    /// fmi2EnterEventMode; in FMI 3.0 co-simulation with eventModeUsed also from Step Mode.
    pub fn enter_event_mode(&mut self) -> CallResult {
        let function = "fmi2EnterEventMode";
        if self.cs.event_mode_used {
            self.require(function, allowed::STEP)?;
        } else {
            self.me_call(function, allowed::EVENT_OR_CONTINUOUS)?;
            // FMI 3.0: fmi3SetTime may not go back before the last fmi3EnterEventMode (even
            // when Event Mode is left without fmi3UpdateDiscreteStates).
            if self.api() == Api::Fmi3 {
                self.settle();
            }
        }
        self.enter(State::EventMode);
        Ok(())
    }

    /// fmi2NewDiscreteStates: the model's event update at the current time.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Failure> {
        let function = "fmi2NewDiscreteStates";
        if self.cs.event_mode_used {
            // Co-simulation in Event Mode (FMI 3.0): the step already handled what happened
            // inside it; nothing is left to update.
            self.require(function, allowed::EVENT)?;
            return Ok(EventInfo::default());
        }
        self.me_call(function, allowed::EVENT)?;
        let u = self
            .now
            .model
            .event_update()
            .map_err(|e| error(format!("{function}: at t = {}: {e}", Num(self.now.time))))?;
        self.settle();
        self.watch(function);
        Ok(EventInfo {
            values_changed: u.states_changed,
            next_event_time: u.next_time,
            ..EventInfo::default()
        })
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.me_call("fmi2EnterContinuousTimeMode", allowed::EVENT)?;
        self.enter(State::ContinuousTimeMode);
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: the model needs no step events; the time reached becomes
    /// the earliest that fmi2SetTime may set (FMI 3.0: at the next completed step). Returns
    /// (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Failure> {
        self.me_call("fmi2CompletedIntegratorStep", allowed::CONTINUOUS)?;
        match self.api() {
            Api::Fmi2 => self.earliest = self.now.time,
            // FMI 3.0: back to the second last completed step (or the last event, if later).
            Api::Fmi3 => {
                self.earliest = self.earliest.max(self.last_step);
                self.last_step = self.now.time;
            }
        }
        self.watch("fmi2CompletedIntegratorStep");
        Ok((false, false))
    }

    /// Whether a model-exchange call allowed in the states of `mask` may take its usual path
    /// (see [`crate::fmi::boundary`]): the instance is model exchange in one of them and calls
    /// are not traced. (A test build that injects panics always takes the full path.)
    #[inline(always)]
    pub(crate) fn usual(&self, mask: u8) -> bool {
        // Only model exchange reaches Continuous-Time Mode (co-simulation in FMI 3.0 may be in
        // Event Mode): the kind needs no look for a mask without Event Mode.
        let me = mask & State::EventMode as u8 == 0 || self.kind == Kind::ModelExchange;
        !cfg!(feature = "panic-injection")
            && me
            && self.state as u8 & mask != 0
            && !self.categories[CAT_CALLS]
    }

    /// [`Instance::set_time`]'s usual call: false (nothing done) for anything it would refuse.
    #[inline(always)]
    pub(crate) fn set_time_usual(&mut self, t: f64) -> bool {
        if !(self.usual(allowed::EVENT_OR_CONTINUOUS) && t.is_finite() && t >= self.earliest) {
            return false;
        }
        self.now.time = t;
        self.now.model.set_time(t);
        true
    }

    /// [`Instance::set_continuous_states`]'s usual call: false (nothing done) for anything it
    /// would refuse.
    #[inline(always)]
    pub(crate) fn set_continuous_states_usual(&mut self, x: &[f64]) -> bool {
        if !(self.usual(allowed::CONTINUOUS)
            && x.len() == M::states().len()
            && x.iter().sum::<f64>().is_finite())
        {
            return false;
        }
        self.now.model.set_continuous_states(x);
        true
    }

    /// [`Instance::get_derivatives`]'s usual call (Event or Continuous-Time Mode, where the
    /// model is built): false for anything it would refuse, which the full call then reports.
    #[inline(always)]
    pub(crate) fn get_derivatives_usual(&mut self, out: &mut [f64]) -> bool {
        self.usual(allowed::EVENT_OR_CONTINUOUS)
            && out.len() == M::states().len()
            && self.now.model.derivatives(out).is_ok()
    }

    /// fmi2SetTime: finite, and not before the last event or completed integrator step.
    pub fn set_time(&mut self, t: f64) -> CallResult {
        let function = "fmi2SetTime";
        self.me_call(function, allowed::EVENT_OR_CONTINUOUS)?;
        if !t.is_finite() {
            return Err(error(format!(
                "{function}: time = {} is not finite",
                Num(t)
            )));
        }
        if t < self.earliest {
            return Err(error(format!(
                "{function}: time = {} goes back before {}, the last event or completed integrator step",
                Num(t),
                Num(self.earliest)
            )));
        }
        self.now.time = t;
        self.now.model.set_time(t);
        Ok(())
    }

    /// fmi2SetContinuousStates: every value finite.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        let function = "fmi2SetContinuousStates";
        self.me_call(function, allowed::CONTINUOUS)?;
        Self::count(function, "nx", x.len(), self.states.len())?;
        // One test for all: a sum is finite only if every term is (finite states near 1e308,
        // whose sum overflows, are refused too).
        if !x.iter().sum::<f64>().is_finite() {
            return Err(self.not_finite(function, x));
        }
        self.now.model.set_continuous_states(x);
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn not_finite(&self, function: &str, x: &[f64]) -> Failure {
        let vars = M::variables();
        let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
        error(format!(
            "{function}: x[{i}] ('{}') = {} is not finite{}",
            vars[self.states[i].0].name,
            Num(x[i]),
            if x[i].is_finite() {
                " (the states' sum overflows)"
            } else {
                ""
            }
        ))
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> CallResult {
        let function = "fmi2GetContinuousStates";
        self.me_call(function, allowed::STATES)?;
        Self::count(function, "nx", out.len(), self.states.len())?;
        self.built(function)?;
        self.now.model.continuous_states(out);
        Ok(())
    }

    /// fmi2GetDerivatives.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> CallResult {
        let function = "fmi2GetDerivatives";
        self.me_call(function, self.fmi3_or(allowed::DERIVATIVES))?;
        Self::count(function, "nx", out.len(), self.states.len())?;
        self.built(function)?;
        self.now
            .model
            .derivatives(out)
            .map_err(|e| error(format!("{function}: {e}")))
    }

    /// fmi2GetEventIndicators.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> CallResult {
        let function = "fmi2GetEventIndicators";
        self.me_call(function, allowed::STATES)?;
        Self::count(function, "ni", out.len(), M::event_indicator_count())?;
        self.built(function)?;
        self.now
            .model
            .event_indicators(out)
            .map_err(|e| error(format!("{function}: {e}")))
    }

    /// fmi2GetNominalsOfContinuousStates.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> CallResult {
        let function = "fmi2GetNominalsOfContinuousStates";
        self.me_call(function, self.fmi3_or(allowed::NOMINALS))?;
        Self::count(function, "nx", out.len(), self.states.len())?;
        self.now.model.nominals(out);
        Ok(())
    }
}
