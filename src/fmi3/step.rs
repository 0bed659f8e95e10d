//! fmi3DoStep: a co-simulation step that may end early at an event.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::call;
use crate::fmi::instance::{error, StepEnd};
use crate::fmi::model::Model;

/// fmi3DoStep.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    current: f64,
    h_step: f64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut f64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    call!(M, c, "fmi3DoStep", |h| {
        // One test for the four output pointers (no branch per pointer on the usual path).
        if event_handling_needed.is_null()
            | terminate.is_null()
            | early_return.is_null()
            | last_successful_time.is_null()
        {
            return Err(error(format!(
                "{F}: eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL"
            )));
        }
        let r = h.inst.do_step_fmi3(current, h_step);
        // A refused step leaves the time where it was: that is the last successful time.
        let e = match r {
            Ok(e) => e,
            Err(_) => StepEnd {
                last_successful_time: h.inst.time(),
                ..StepEnd::default()
            },
        };
        // SAFETY: every pointer checked for NULL above (the importer's variables).
        unsafe {
            *event_handling_needed = e.event_handling_needed as u8;
            *terminate = 0;
            *early_return = e.early_return as u8;
            *last_successful_time = e.last_successful_time;
        }
        r.map(|_| ())
    })
}
