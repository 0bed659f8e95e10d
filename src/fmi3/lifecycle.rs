//! The FMI 3.0 exports of an instance's life cycle: the three instantiate functions,
//! Initialization Mode with the experiment, Step Mode, Configuration Mode (refused).

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{self, c_str, call, Instantiation, LogFn, Logger};
use crate::fmi::instance::{Api, CsOptions, Kind, Status};
use crate::fmi::model::Model;
use std::ffi::c_void;

fn logger_of(log: fmi3LogMessageCallback) -> LogFn {
    log.map_or(LogFn::Silent, LogFn::Fmi3)
}

/// fmi3InstantiateModelExchange.
pub unsafe fn instantiate_model_exchange<M: Model>(
    name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: *mut c_void,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let args = Instantiation {
        api: Api::Fmi3,
        function: "fmi3InstantiateModelExchange",
        log: logger_of(log),
        env: env as usize,
        name,
        token,
        resources: resource_path,
        logging_on: logging_on != 0,
    };
    // SAFETY: the importer's strings (FMI contract), checked there.
    unsafe { boundary::instantiate::<M>(args, |_| Ok((Kind::ModelExchange, CsOptions::default()))) }
}

/// fmi3InstantiateCoSimulation: with eventModeUsed the instance uses Event Mode, with
/// earlyReturnAllowed a step may end at a contact switch. Intermediate update is not
/// provided, so no intermediate variables can be required.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    env: *mut c_void,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let args = Instantiation {
        api: Api::Fmi3,
        function: "fmi3InstantiateCoSimulation",
        log: logger_of(log),
        env: env as usize,
        name,
        token,
        resources: resource_path,
        logging_on: logging_on != 0,
    };
    // SAFETY: the importer's strings (FMI contract), checked there.
    unsafe {
        boundary::instantiate::<M>(args, |_| {
            if n_required > 0 {
                return Err(format!(
                    "nRequiredIntermediateVariables = {n_required} (at {required:p}), but the FMU provides no intermediate update (providesIntermediateUpdate = false)"
                ));
            }
            Ok((
                Kind::CoSimulation,
                CsOptions {
                    event_mode_used: event_mode_used != 0,
                    early_return_allowed: early_return_allowed != 0,
                },
            ))
        })
    }
}

/// fmi3InstantiateScheduledExecution: not offered; NULL, with the reason logged.
pub unsafe fn instantiate_scheduled_execution(
    name: fmi3String,
    env: *mut c_void,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = std::panic::catch_unwind(|| {
        let shown = match unsafe { c_str(name) } {
            Some(Ok(n)) => n.to_string(),
            _ => "?".to_string(),
        };
        let l = Logger {
            f: logger_of(log),
            env: env as usize,
            name: std::ffi::CString::new(shown).unwrap_or_default(),
        };
        l.log(
            Status::Error,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: the FMU does not offer Scheduled Execution (only Model Exchange and Co-Simulation)",
        );
    });
    std::ptr::null_mut()
}

/// fmi3EnterInitializationMode (the tolerance is not used: the model's solution is exact).
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: f64,
    start: f64,
    stop_defined: fmi3Boolean,
    stop: f64,
) -> fmi3Status {
    call!(M, c, "fmi3EnterInitializationMode", |h| h
        .inst
        .enter_initialization_mode_at(
            start,
            (stop_defined != 0).then_some(stop)
        ))
}

/// fmi3EnterStepMode.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    call!(M, c, "fmi3EnterStepMode", |h| h.inst.enter_step_mode())
}

/// fmi3EnterConfigurationMode, fmi3ExitConfigurationMode.
pub unsafe fn configuration_mode<M: Model>(c: fmi3Instance, function: &'static str) -> fmi3Status {
    // SAFETY: c is checked by with_instance.
    unsafe { boundary::with_instance::<M>(c, function, |h| h.inst.configuration_mode(function)) }
}
