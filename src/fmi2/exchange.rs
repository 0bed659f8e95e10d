//! FMI 2.0 model exchange's own exports: fmi2NewDiscreteStates, fmi2CompletedIntegratorStep.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::call;
use crate::fmi::instance::{error, EventInfo};
use crate::fmi::model::Model;

/// fmi2NewDiscreteStates.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    call!(M, c, "fmi2NewDiscreteStates", |h| {
        // SAFETY: checked for NULL; the master's struct (FMI contract).
        let info = unsafe { info.as_mut() }
            .ok_or_else(|| error("fmi2NewDiscreteStates: fmi2eventInfo is NULL"))?;
        let e: EventInfo = h.inst.new_discrete_states()?;
        *info = fmi2EventInfo {
            new_discrete_states_needed: e.new_discrete_states_needed as fmi2Boolean,
            terminate_simulation: e.terminate_simulation as fmi2Boolean,
            nominals_of_continuous_states_changed: e.nominals_changed as fmi2Boolean,
            values_of_continuous_states_changed: e.values_changed as fmi2Boolean,
            next_event_time_defined: e.next_event_time.is_some() as fmi2Boolean,
            next_event_time: e.next_event_time.unwrap_or(0.0),
        };
        Ok(())
    })
}

/// fmi2CompletedIntegratorStep.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    call!(M, c, "fmi2CompletedIntegratorStep", |h| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return Err(error(
                "fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is NULL",
            ));
        }
        let (event, stop) = h.inst.completed_integrator_step()?;
        // SAFETY: checked for NULL; the master's variables (FMI contract).
        unsafe {
            *enter_event_mode = event as fmi2Boolean;
            *terminate = stop as fmi2Boolean;
        }
        Ok(())
    })
}
