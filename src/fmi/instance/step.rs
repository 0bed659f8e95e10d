//! Co-simulation steps: fmi2DoStep (and FMI 3.0's with early return), the checks of its
//! arguments, and the co-simulation status queries.

use super::{allowed, discard, error, CallResult, Failure, Instance, Kind, CAT_CALLS};
use crate::fmi::model::Model;
use crate::num::Num;

/// A step the model refused.
#[cold]
#[inline(never)]
fn step_failed(t: f64, e: String) -> Failure {
    error(format!("fmi2DoStep: at t = {}: {e}", Num(t)))
}

/// The end a step may reach without the exact check.
pub(super) fn step_limit(stop: Option<f64>) -> f64 {
    stop.map_or(f64::INFINITY, |s| s + 64.0 * f64::EPSILON * s.abs())
}

impl<M: Model> Instance<M> {
    #[cold]
    #[inline(never)]
    fn trace_step(&self, current: f64, h: f64) {
        self.trace_now(|| {
            format!(
                "fmi2DoStep: currentCommunicationPoint = {}, communicationStepSize = {}",
                Num(current),
                Num(h)
            )
        });
    }

    /// fmi2DoStep: lands exactly on currentCommunicationPoint + h.
    pub fn do_step(&mut self, current: f64, h: f64) -> CallResult {
        self.step_to::<false>(current, h).map(|_| ())
    }

    /// fmi2DoStep's body. With `EARLY` (FMI 3.0, earlyReturnAllowed) the model may end the
    /// step at an event inside it: the result says whether it did (the time is then the
    /// event's).
    #[inline(always)]
    pub(super) fn step_to<const EARLY: bool>(
        &mut self,
        current: f64,
        h: f64,
    ) -> Result<bool, Failure> {
        let function = "fmi2DoStep";
        self.require(function, allowed::STEP)?;
        // (A model-exchange instance never reaches StepComplete: the mask refuses it and says so.)
        let t = self.now.time;
        let end = current + h;
        // The usual call passes in four comparisons (any with NaN is false): the time exactly
        // the FMU's, h > 0, the end finite and short of the stop time by more than its
        // rounding. Anything else takes the exact (cold) check, which says what is wrong; so no
        // model sees a step size that is not finite and > 0.
        if !(current == t && h > 0.0 && end <= self.now.step_limit && end < f64::INFINITY) {
            self.check_step(current, h)?;
        }
        if self.categories[CAT_CALLS] {
            self.trace_step(current, h);
        }
        // Model::do_step leaves the model as it was when it refuses a step; a step size it
        // refuses (not finite and > 0) is reported as the argument it is.
        let r = if EARLY {
            self.now.model.do_step_until_event(current, h)
        } else {
            self.now.model.do_step(current, h).map(|()| h)
        };
        match r {
            Err(e) => {
                return Err(self
                    .check_step(current, h)
                    .err()
                    .unwrap_or_else(|| step_failed(t, e)))
            }
            Ok(reached) if EARLY && reached < h => {
                self.now.time = current + reached;
                self.watch(function);
                return Ok(true);
            }
            Ok(_) => {}
        }
        self.now.time = end;
        self.watch(function);
        Ok(false)
    }

    /// fmi2DoStep's arguments, exactly: a few ulps of slack on the time and the stop time, as
    /// masters accumulate time by sums.
    #[cold]
    #[inline(never)]
    fn check_step(&self, current: f64, h: f64) -> CallResult {
        let function = "fmi2DoStep";
        let t = self.now.time;
        if !(h.is_finite() && h > 0.0) {
            return Err(error(format!(
                "{function}: communicationStepSize = {} must be finite and > 0",
                Num(h)
            )));
        }
        if !current.is_finite() {
            return Err(error(format!(
                "{function}: currentCommunicationPoint = {} is not finite",
                Num(current)
            )));
        }
        let tol = 64.0 * f64::EPSILON * t.abs().max(current.abs()).max(h).max(1e-300);
        if (current - t).abs() > tol {
            let what = if current > t { "a gap" } else { "an overlap" };
            return Err(error(format!(
                "{function}: currentCommunicationPoint = {} does not match the FMU's time {} ({what} of {} s)",
                Num(current),
                Num(t),
                Num((current - t).abs())
            )));
        }
        let end = current + h;
        if !end.is_finite() {
            return Err(error(format!(
                "{function}: currentCommunicationPoint + communicationStepSize = {} + {} is not finite",
                Num(current),
                Num(h)
            )));
        }
        if let Some(stop) = self.now.stop_time {
            if end > stop + 64.0 * f64::EPSILON * stop.abs().max(h) {
                return Err(error(format!(
                    "{function}: a step to {} passes the stopTime {}",
                    Num(end),
                    Num(stop)
                )));
            }
        }
        Ok(())
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime; other kinds are fmi2Discard.
    pub fn get_real_status(&mut self, kind: i32, out: &mut f64) -> CallResult {
        self.require_kind("fmi2GetRealStatus", Kind::CoSimulation)?;
        self.require("fmi2GetRealStatus", allowed::STATUS)?;
        if kind == 2 {
            // A refused step does not move the time: it is the last successful one.
            *out = self.now.time;
            Ok(())
        } else {
            Err(discard(format!(
                "fmi2GetRealStatus: status kind {kind} has no Real value"
            )))
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated (the slave never asks to end early).
    pub fn get_boolean_status(&mut self, kind: i32, out: &mut i32) -> CallResult {
        self.require_kind("fmi2GetBooleanStatus", Kind::CoSimulation)?;
        self.require("fmi2GetBooleanStatus", allowed::STATUS)?;
        if kind == 3 {
            *out = 0;
            Ok(())
        } else {
            Err(discard(format!(
                "fmi2GetBooleanStatus: status kind {kind} has no Boolean value"
            )))
        }
    }

    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: steps are never asynchronous,
    /// so there is no pending status to report: fmi2Discard, as the standard prescribes for a
    /// status the slave cannot give.
    pub fn get_other_status(&mut self, function: &str, kind: i32) -> CallResult {
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::STATUS)?;
        Err(discard(format!(
            "{function}: status kind {kind} is not available (fmi2DoStep never returns fmi2Pending)"
        )))
    }
}
