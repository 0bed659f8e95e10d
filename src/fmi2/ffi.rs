//! The FMI 2.0 C boundary: its types and [`crate::export_fmi2!`], which declares all 44 exports,
//! each a forward to its body. The bodies of the exports that only FMI 2.0 has are in the
//! layer's files by concern (`lifecycle.rs`, `values.rs`, `derivatives.rs`, `step.rs`,
//! `exchange.rs`); what FMI 2.0 and 3.0 share (the panic and pointer boundary, FMU states, the
//! model-exchange arrays) is [`crate::fmi::boundary`]'s. Both are re-exported here.
//!
//! Unsafe code lives only in these boundary modules: they turn the C arguments into checked
//! slices and strings, then hand them to [`Instance`](crate::fmi::instance::Instance), which is
//! safe Rust.

#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::fmi::boundary;
pub use crate::fmi::boundary::{
    deserialize_fmu_state, enter_continuous_time_mode, enter_event_mode, exit_initialization_mode,
    free_fmu_state, free_instance, get_continuous_states, get_derivatives, get_event_indicators,
    get_fmu_state, get_nominals_of_continuous_states, reset, resource_path, serialize_fmu_state,
    serialized_fmu_state_size, set_continuous_states, set_fmu_state, set_time, terminate, Handle,
};
use std::ffi::{c_char, c_int, c_void};

// The bodies, by concern; the exports below forward to them by these paths.
pub use super::derivatives::*;
pub use super::exchange::*;
pub use super::lifecycle::*;
pub use super::step::*;
pub use super::values::*;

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
