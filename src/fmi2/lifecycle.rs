//! The FMI 2.0 exports of an instance's life cycle that only FMI 2.0 has: fmi2Instantiate,
//! fmi2SetDebugLogging, fmi2SetupExperiment, fmi2EnterInitializationMode.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{self, call, Instantiation, LogFn};
use crate::fmi::instance::{Api, Kind};
use crate::fmi::model::Model;
use std::ffi::c_int;

/// fmi2Instantiate.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: checked for NULL; the struct is the environment's (FMI contract). What the
    // instance needs of it is copied. Without a logger nothing could be reported: refused.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(f) = functions.logger else {
        return std::ptr::null_mut();
    };
    let args = Instantiation {
        api: Api::Fmi2,
        function: "fmi2Instantiate",
        log: LogFn::Fmi2(f),
        env: functions.component_environment as usize,
        name: instance_name,
        token: guid,
        resources: resource_location,
        logging_on: logging_on != 0,
    };
    // SAFETY: the strings are the environment's (FMI contract), checked there.
    unsafe {
        boundary::instantiate::<M>(args, |_| match Kind::from_fmi(fmu_type) {
            Some(kind) => Ok((kind, Default::default())),
            None => Err(format!(
                "fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            )),
        })
    }
}

/// fmi2SetDebugLogging.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the environment's arguments (FMI contract), checked there.
    unsafe { boundary::set_debug_logging::<M>(c, on != 0, n, cats) }
}

/// fmi2SetupExperiment.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tol_defined: fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    call!(M, c, "fmi2SetupExperiment", |h| h
        .inst
        .setup_experiment(start, (stop_defined != 0).then_some(stop)))
}

/// fmi2EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2EnterInitializationMode", |h| h
        .inst
        .enter_initialization_mode())
}
