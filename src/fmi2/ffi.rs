//! The FMI 2.0 C boundary: its types, the bodies of the exports that only FMI 2.0 has, and
//! [`crate::export_fmi2!`], which declares all 44 exports. What FMI 2.0 and 3.0 share (the panic
//! and pointer boundary, FMU states, the model-exchange arrays) is [`crate::fmi::boundary`]'s,
//! re-exported here.
//!
//! Unsafe code lives only in these boundary modules: they turn the C arguments into checked
//! slices and strings, then hand them to [`Instance`](crate::fmi::instance::Instance), which is
//! safe Rust.

#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::fmi::boundary::{self, call, slice, slice_mut, Instantiation, LogFn};
pub use crate::fmi::boundary::{
    deserialize_fmu_state, enter_continuous_time_mode, enter_event_mode, exit_initialization_mode,
    free_fmu_state, free_instance, get_continuous_states, get_derivatives, get_event_indicators,
    get_fmu_state, get_nominals_of_continuous_states, reset, resource_path, serialize_fmu_state,
    serialized_fmu_state_size, set_continuous_states, set_fmu_state, set_time, terminate, Handle,
};
use crate::fmi::instance::{error, Api, EventInfo, Kind};
use crate::fmi::model::Model;
use std::ffi::{c_char, c_int, c_void};

/// fmi2Component.
pub type fmi2Component = *mut c_void;
/// fmi2FMUstate.
pub type fmi2FMUstate = *mut c_void;
/// fmi2Status.
pub type fmi2Status = c_int;
/// fmi2Boolean.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2ValueReference.
pub type fmi2ValueReference = u32;

/// The logger (see [`boundary::Fmi2Logger`]).
pub type fmi2CallbackLogger = boundary::Fmi2Logger;

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// The logger.
    pub logger: Option<fmi2CallbackLogger>,
    /// Unused: the FMU allocates with Rust's allocator (canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// Unused, as above.
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Unused: steps are never asynchronous.
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}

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

macro_rules! getter {
    ($fn:ident, $name:literal, $t:ty, $method:ident) => {
        #[doc = concat!("fmi2", $name, ".")]
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const u32,
            n: usize,
            value: *mut $t,
        ) -> fmi2Status {
            call!(M, c, $name, |h| {
                let vr = unsafe { slice(vr, n, $name, "vr[]") }?;
                let out = unsafe { slice_mut(value, n, $name, "value[]") }?;
                h.inst.$method(vr, out)
            })
        }
    };
}
macro_rules! setter {
    ($fn:ident, $name:literal, $t:ty, $method:ident) => {
        #[doc = concat!("fmi2", $name, ".")]
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const u32,
            n: usize,
            value: *const $t,
        ) -> fmi2Status {
            call!(M, c, $name, |h| {
                let vr = unsafe { slice(vr, n, $name, "vr[]") }?;
                let v = unsafe { slice(value, n, $name, "value[]") }?;
                h.inst.$method(vr, v)
            })
        }
    };
}
getter!(get_real, "fmi2GetReal", f64, get_real);
getter!(get_integer, "fmi2GetInteger", c_int, get_integer);
getter!(get_boolean, "fmi2GetBoolean", fmi2Boolean, get_boolean);
setter!(set_real, "fmi2SetReal", f64, set_real);
setter!(set_integer, "fmi2SetInteger", c_int, set_integer);
setter!(set_boolean, "fmi2SetBoolean", fmi2Boolean, set_boolean);

/// fmi2GetString: the model has no String variables.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call!(M, c, "fmi2GetString", |h| {
        h.inst
            .require("fmi2GetString", super::instance::allowed::GET)?;
        let vr = unsafe { slice(vr, n, "fmi2GetString", "vr[]") }?;
        let _ = unsafe { slice_mut(value, n, "fmi2GetString", "value[]") }?;
        match vr.first() {
            Some(v) => Err(error(format!(
                "fmi2GetString: unknown value reference {v} (the model has no String variables)"
            ))),
            None => Ok(()),
        }
    })
}

/// fmi2SetString: the model has no String variables.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call!(M, c, "fmi2SetString", |h| {
        h.inst
            .require("fmi2SetString", super::instance::allowed::SET)?;
        let vr = unsafe { slice(vr, n, "fmi2SetString", "vr[]") }?;
        let _ = unsafe { slice(value, n, "fmi2SetString", "value[]") }?;
        match vr.first() {
            Some(v) => Err(error(format!(
                "fmi2SetString: unknown value reference {v} (the model has no String variables)"
            ))),
            None => Ok(()),
        }
    })
}

/// fmi2GetDirectionalDerivative.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const u32,
    n_unknown: usize,
    known: *const u32,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    call!(M, c, "fmi2GetDirectionalDerivative", |h| {
        let u = unsafe { slice(unknown, n_unknown, F, "vUnknown_ref[]") }?;
        let k = unsafe { slice(known, n_known, F, "vKnown_ref[]") }?;
        let dk = unsafe { slice(dv_known, n_known, F, "dvKnown[]") }?;
        let du = unsafe { slice_mut(dv_unknown, n_unknown, F, "dvUnknown[]") }?;
        h.inst.get_directional_derivative(u, k, dk, du)
    })
}

/// fmi2SetRealInputDerivatives.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    order: *const c_int,
    value: *const f64,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    call!(M, c, "fmi2SetRealInputDerivatives", |h| {
        let vr = unsafe { slice(vr, n, F, "vr[]") }?;
        let o = unsafe { slice(order, n, F, "order[]") }?;
        let v = unsafe { slice(value, n, F, "value[]") }?;
        h.inst.set_real_input_derivatives(vr, o, v)
    })
}

/// fmi2GetRealOutputDerivatives.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    order: *const c_int,
    value: *mut f64,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    call!(M, c, "fmi2GetRealOutputDerivatives", |h| {
        let vr = unsafe { slice(vr, n, F, "vr[]") }?;
        let o = unsafe { slice(order, n, F, "order[]") }?;
        let v = unsafe { slice_mut(value, n, F, "value[]") }?;
        h.inst.get_real_output_derivatives(vr, o, v)
    })
}

/// fmi2DoStep.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current: f64,
    h_step: f64,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    call!(M, c, "fmi2DoStep", |h| h.inst.do_step(current, h_step))
}

/// fmi2CancelStep: steps are never asynchronous, so there is never one to cancel.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2CancelStep", |h| {
        h.inst.require("fmi2CancelStep", 0)?;
        Ok(())
    })
}

/// fmi2GetStatus.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: c_int, value: *mut c_int) -> fmi2Status {
    call!(M, c, "fmi2GetStatus", |h| {
        if value.is_null() {
            return Err(error("fmi2GetStatus: value is NULL"));
        }
        h.inst.get_other_status("fmi2GetStatus", kind)
    })
}

/// fmi2GetRealStatus.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> fmi2Status {
    call!(M, c, "fmi2GetRealStatus", |h| {
        // SAFETY: checked for NULL.
        let v =
            unsafe { value.as_mut() }.ok_or_else(|| error("fmi2GetRealStatus: value is NULL"))?;
        h.inst.get_real_status(kind, v)
    })
}

/// fmi2GetIntegerStatus.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut c_int,
) -> fmi2Status {
    call!(M, c, "fmi2GetIntegerStatus", |h| {
        if value.is_null() {
            return Err(error("fmi2GetIntegerStatus: value is NULL"));
        }
        h.inst.get_other_status("fmi2GetIntegerStatus", kind)
    })
}

/// fmi2GetBooleanStatus.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call!(M, c, "fmi2GetBooleanStatus", |h| {
        // SAFETY: checked for NULL.
        let v = unsafe { value.as_mut() }
            .ok_or_else(|| error("fmi2GetBooleanStatus: value is NULL"))?;
        h.inst.get_boolean_status(kind, v)
    })
}

/// fmi2GetStringStatus.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2String,
) -> fmi2Status {
    call!(M, c, "fmi2GetStringStatus", |h| {
        if value.is_null() {
            return Err(error("fmi2GetStringStatus: value is NULL"));
        }
        h.inst.get_other_status("fmi2GetStringStatus", kind)
    })
}

/// fmi2EventInfo.
#[repr(C)]
pub struct fmi2EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: fmi2Boolean,
    /// terminateSimulation.
    pub terminate_simulation: fmi2Boolean,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_of_continuous_states_changed: fmi2Boolean,
    /// valuesOfContinuousStatesChanged.
    pub values_of_continuous_states_changed: fmi2Boolean,
    /// nextEventTimeDefined.
    pub next_event_time_defined: fmi2Boolean,
    /// nextEventTime.
    pub next_event_time: f64,
}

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

/// Declares every FMI 2.0 export (common, co-simulation and model exchange: all 44) for one
/// model type. Use it once per shared library.
#[macro_export]
macro_rules! export_fmi2 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi2_exports {
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::fmi2::ffi::{
                self as f, fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo,
                fmi2FMUstate, fmi2Status, fmi2String,
            };
            type M = $m;
            $crate::instance_exports!(
                fmi2EnterInitializationMode => |c| f::enter_initialization_mode::<M>(c),
                fmi2ExitInitializationMode => |c| f::exit_initialization_mode::<M>(c),
                fmi2Terminate => |c| f::terminate::<M>(c),
                fmi2Reset => |c| f::reset::<M>(c),
                fmi2CancelStep => |c| f::cancel_step::<M>(c),
                fmi2EnterEventMode => |c| f::enter_event_mode::<M>(c),
                fmi2EnterContinuousTimeMode => |c| f::enter_continuous_time_mode::<M>(c),
            );

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                c"default".as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                c"2.0".as_ptr()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: c_int,
                guid: fmi2String,
                res: fmi2String,
                cb: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { f::instantiate::<M>(name, ty, guid, res, cb, visible, logging) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { f::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { f::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: f64,
                start: f64,
                sd: fmi2Boolean,
                stop: f64,
            ) -> fmi2Status {
                unsafe { f::setup_experiment::<M>(c, td, tol, start, sd, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut f64,
            ) -> fmi2Status {
                unsafe { f::get_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut c_int,
            ) -> fmi2Status {
                unsafe { f::get_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { f::get_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const f64,
            ) -> fmi2Status {
                unsafe { f::set_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> fmi2Status {
                unsafe { f::set_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { f::set_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { f::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { f::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { f::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { f::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                buf: *mut u8,
                size: usize,
            ) -> fmi2Status {
                unsafe { f::serialize_fmu_state::<M>(c, s, buf, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                buf: *const u8,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { f::deserialize_fmu_state::<M>(c, buf, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const u32,
                nu: usize,
                k: *const u32,
                nk: usize,
                dk: *const f64,
                du: *mut f64,
            ) -> fmi2Status {
                unsafe { f::get_directional_derivative::<M>(c, u, nu, k, nk, dk, du) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *const f64,
            ) -> fmi2Status {
                unsafe { f::set_real_input_derivatives::<M>(c, vr, n, o, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *mut f64,
            ) -> fmi2Status {
                unsafe { f::get_real_output_derivatives::<M>(c, vr, n, o, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: f64,
                h: f64,
                np: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::do_step::<M>(c, t, h, np) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut f64,
            ) -> fmi2Status {
                unsafe { f::get_real_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                unsafe { f::get_integer_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::get_boolean_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { f::get_string_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                unsafe { f::new_discrete_states::<M>(c, info) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                np: fmi2Boolean,
                event: *mut fmi2Boolean,
                stop: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::completed_integrator_step::<M>(c, np, event, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: f64) -> fmi2Status {
                unsafe { f::set_time::<M>(c, t) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const f64,
                nx: usize,
            ) -> fmi2Status {
                unsafe { f::set_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut f64,
                nx: usize,
            ) -> fmi2Status {
                unsafe { f::get_derivatives::<M>(c, dx, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut f64,
                ni: usize,
            ) -> fmi2Status {
                unsafe { f::get_event_indicators::<M>(c, z, ni) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                nx: usize,
            ) -> fmi2Status {
                unsafe { f::get_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                nx: usize,
            ) -> fmi2Status {
                unsafe { f::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
        }
    };
}
