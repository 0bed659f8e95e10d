//! FMI 3.0 model exchange's own exports: discrete-state updates and the integrator's steps,
//! the counts of states and event indicators.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{self, call};
use crate::fmi::instance::{error, CallResult};
use crate::fmi::model::Model;

/// Writes an output flag, refusing NULL.
unsafe fn flag(function: &str, what: &str, p: *mut fmi3Boolean, v: bool) -> CallResult {
    // SAFETY: checked for NULL; the importer's variable (FMI contract).
    match unsafe { p.as_mut() } {
        Some(p) => {
            *p = v as u8;
            Ok(())
        }
        None => Err(error(format!("{function}: {what} is NULL"))),
    }
}

/// fmi3EvaluateDiscreteStates: the model has no discrete states to evaluate outside an event
/// iteration (providesEvaluateDiscreteStates = false).
pub unsafe fn evaluate_discrete_states<M: Model>(c: fmi3Instance) -> fmi3Status {
    call!(M, c, "fmi3EvaluateDiscreteStates", |h| {
        h.inst.not_provided(
        "fmi3EvaluateDiscreteStates",
        "the FMU does not provide it (providesEvaluateDiscreteStates = false): use fmi3UpdateDiscreteStates in Event Mode"
    )
    })
}

/// fmi3UpdateDiscreteStates.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    needs_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_defined: *mut fmi3Boolean,
    next_time: *mut f64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    call!(M, c, "fmi3UpdateDiscreteStates", |h| {
        if [
            needs_update,
            terminate,
            nominals_changed,
            values_changed,
            next_defined,
        ]
        .iter()
        .any(|p| p.is_null())
            || next_time.is_null()
        {
            return Err(error(format!("{F}: an output argument is NULL")));
        }
        let e = h.inst.new_discrete_states()?;
        // SAFETY: every pointer checked for NULL above (the importer's variables).
        unsafe {
            flag(
                F,
                "discreteStatesNeedUpdate",
                needs_update,
                e.new_discrete_states_needed,
            )?;
            flag(F, "terminateSimulation", terminate, e.terminate_simulation)?;
            flag(
                F,
                "nominalsOfContinuousStatesChanged",
                nominals_changed,
                e.nominals_changed,
            )?;
            flag(
                F,
                "valuesOfContinuousStatesChanged",
                values_changed,
                e.values_changed,
            )?;
            flag(
                F,
                "nextEventTimeDefined",
                next_defined,
                e.next_event_time.is_some(),
            )?;
            *next_time = e.next_event_time.unwrap_or(0.0);
        }
        Ok(())
    })
}

/// fmi3CompletedIntegratorStep.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi3Instance,
    _no_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    call!(M, c, "fmi3CompletedIntegratorStep", |h| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return Err(error(format!(
                "{F}: enterEventMode or terminateSimulation is NULL"
            )));
        }
        let (event, stop) = h.inst.completed_integrator_step()?;
        unsafe {
            flag(F, "enterEventMode", enter_event_mode, event)?;
            flag(F, "terminateSimulation", terminate, stop)
        }
    })
}

/// fmi3GetNumberOfContinuousStates (`states`) and fmi3GetNumberOfEventIndicators.
pub unsafe fn get_number_of<M: Model>(c: fmi3Instance, states: bool, n: *mut usize) -> fmi3Status {
    let f: &'static str = if states {
        "fmi3GetNumberOfContinuousStates"
    } else {
        "fmi3GetNumberOfEventIndicators"
    };
    let body = |h: &mut boundary::Handle<M>| {
        let (nx, nz) = h.inst.counts(f)?;
        // SAFETY: checked for NULL; the importer's variable.
        let n = unsafe { n.as_mut() }.ok_or_else(|| error(format!("{f}: the count is NULL")))?;
        *n = if states { nx } else { nz };
        Ok(())
    };
    // SAFETY: c is checked by with_instance.
    unsafe { boundary::with_instance::<M>(c, f, body) }
}
