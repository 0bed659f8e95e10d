//! The FMI 3.0 C boundary: its types and [`crate::export_fmi3!`], which declares every FMI 3.0
//! function as a forward to its body. The bodies of the exports whose signatures only FMI 3.0
//! has are in the layer's files by concern (`lifecycle.rs`, `values.rs`, `derivatives.rs`,
//! `dependencies.rs`, `exchange.rs`, `step.rs`, `clocks.rs`), re-exported here; the rest goes
//! through [`crate::fmi::boundary`], shared with FMI 2.0. All of them run inside the boundary's
//! panic guard and reach the same [`Instance`](crate::fmi::instance::Instance).
//!
//! fmi3Boolean arguments are read as bytes (any nonzero byte is true), so that no value a
//! caller passes is an invalid Rust `bool`.

#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::fmi::boundary::Fmi3Logger;
use std::ffi::{c_char, c_int, c_void};

// The bodies, by concern; the exports below forward to them by these paths.
pub use super::clocks::*;
pub use super::dependencies::*;
pub use super::derivatives::*;
pub use super::exchange::*;
pub use super::lifecycle::*;
pub use super::step::*;
pub use super::values::*;

/// fmi3Instance.
pub type fmi3Instance = *mut c_void;
/// fmi3FMUState.
pub type fmi3FMUState = *mut c_void;
/// fmi3Status.
pub type fmi3Status = c_int;
/// fmi3Boolean as the boundary reads it: a byte.
pub type fmi3Boolean = u8;
/// fmi3String.
pub type fmi3String = *const c_char;
/// fmi3ValueReference.
pub type fmi3ValueReference = u32;
/// fmi3LogMessageCallback.
pub type fmi3LogMessageCallback = Option<Fmi3Logger>;
/// fmi3IntermediateUpdateCallback (unused: the FMU provides no intermediate update).
pub type fmi3IntermediateUpdateCallback =
    Option<unsafe extern "C" fn(*mut c_void, f64, u8, u8, u8, u8, *mut u8, *mut f64)>;

/// Declares every FMI 3.0 export for one model type. Use it once per shared library.
#[macro_export]
macro_rules! export_fmi3 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod fmi3_exports {
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::fmi::boundary as b;
            use $crate::fmi3::ffi::{
                self as f, fmi3Boolean, fmi3FMUState, fmi3Instance, fmi3IntermediateUpdateCallback,
                fmi3LogMessageCallback, fmi3Status, fmi3String,
            };
            type M = $m;
            type Vr = *const u32;
            $crate::instance_exports!(
                fmi3ExitInitializationMode => |c| b::exit_initialization_mode::<M>(c),
                fmi3EnterEventMode => |c| b::enter_event_mode::<M>(c),
                fmi3Terminate => |c| b::terminate::<M>(c),
                fmi3Reset => |c| b::reset::<M>(c),
                fmi3EnterConfigurationMode => |c| f::configuration_mode::<M>(c, "fmi3EnterConfigurationMode"),
                fmi3ExitConfigurationMode => |c| f::configuration_mode::<M>(c, "fmi3ExitConfigurationMode"),
                fmi3EvaluateDiscreteStates => |c| f::evaluate_discrete_states::<M>(c),
                fmi3EnterContinuousTimeMode => |c| b::enter_continuous_time_mode::<M>(c),
                fmi3EnterStepMode => |c| f::enter_step_mode::<M>(c),
            );

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                c"3.0".as_ptr()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                unsafe { b::set_debug_logging::<M>(c, on != 0, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: fmi3Boolean,
                logging: fmi3Boolean,
                env: *mut c_void,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                unsafe {
                    f::instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: fmi3Boolean,
                logging: fmi3Boolean,
                event_mode: fmi3Boolean,
                early_return: fmi3Boolean,
                required: Vr,
                n_required: usize,
                env: *mut c_void,
                log: fmi3LogMessageCallback,
                update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                unsafe {
                    f::instantiate_co_simulation::<M>(
                        name,
                        token,
                        res,
                        visible,
                        logging,
                        event_mode,
                        early_return,
                        required,
                        n_required,
                        env,
                        log,
                        update,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                _logging: fmi3Boolean,
                env: *mut c_void,
                log: fmi3LogMessageCallback,
                _clock_update: *mut c_void,
                _lock: *mut c_void,
                _unlock: *mut c_void,
            ) -> fmi3Instance {
                unsafe { f::instantiate_scheduled_execution(name, env, log) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                unsafe { b::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                td: fmi3Boolean,
                tol: f64,
                start: f64,
                sd: fmi3Boolean,
                stop: f64,
            ) -> fmi3Status {
                unsafe { f::enter_initialization_mode::<M>(c, td, tol, start, sd, stop) }
            }
            $crate::fmi3_accessors!(
                fmi3GetFloat64 fmi3SetFloat64 get_float64 set_float64 f64,
                fmi3GetFloat32 fmi3SetFloat32 get_float32 set_float32 f32,
                fmi3GetInt8 fmi3SetInt8 get_int8 set_int8 i8,
                fmi3GetUInt8 fmi3SetUInt8 get_uint8 set_uint8 u8,
                fmi3GetInt16 fmi3SetInt16 get_int16 set_int16 i16,
                fmi3GetUInt16 fmi3SetUInt16 get_uint16 set_uint16 u16,
                fmi3GetInt32 fmi3SetInt32 get_int32 set_int32 i32,
                fmi3GetUInt32 fmi3SetUInt32 get_uint32 set_uint32 u32,
                fmi3GetInt64 fmi3SetInt64 get_int64 set_int64 i64,
                fmi3GetUInt64 fmi3SetUInt64 get_uint64 set_uint64 u64,
                fmi3GetBoolean fmi3SetBoolean get_boolean set_boolean fmi3Boolean,
                fmi3GetString fmi3SetString get_string set_string fmi3String
            );
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                sizes: *mut usize,
                v: *mut *const u8,
                nv: usize,
            ) -> fmi3Status {
                unsafe { f::get_binary::<M>(c, vr, nvr, sizes, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                sizes: *const usize,
                v: *const *const u8,
                nv: usize,
            ) -> fmi3Status {
                unsafe { f::set_binary::<M>(c, vr, nvr, sizes, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                _v: *mut fmi3Boolean,
            ) -> fmi3Status {
                unsafe { f::clock::<M>(c, "fmi3GetClock", vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                _v: *const fmi3Boolean,
            ) -> fmi3Status {
                unsafe { f::clock::<M>(c, "fmi3SetClock", vr, nvr) }
            }
            $crate::fmi3_clock_exports!(
                fmi3GetIntervalDecimal(Vr, usize, *mut f64, *mut c_int),
                fmi3GetIntervalFraction(Vr, usize, *mut u64, *mut u64, *mut c_int),
                fmi3GetShiftDecimal(Vr, usize, *mut f64),
                fmi3GetShiftFraction(Vr, usize, *mut u64, *mut u64),
                fmi3SetIntervalDecimal(Vr, usize, *const f64),
                fmi3SetIntervalFraction(Vr, usize, *const u64, *const u64),
                fmi3SetShiftDecimal(Vr, usize, *const f64),
                fmi3SetShiftFraction(Vr, usize, *const u64, *const u64),
                fmi3ActivateModelPartition(u32, f64),
            );
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                vr: u32,
                n: *mut usize,
            ) -> fmi3Status {
                unsafe { f::get_number_of_variable_dependencies::<M>(c, vr, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                dependent: u32,
                e: *mut usize,
                independents: *mut u32,
                ei: *mut usize,
                kinds: *mut c_int,
                n: usize,
            ) -> fmi3Status {
                unsafe { f::get_variable_dependencies::<M>(c, dependent, e, independents, ei, kinds, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { b::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
            ) -> fmi3Status {
                unsafe { b::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { b::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                unsafe { b::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                buf: *mut u8,
                size: usize,
            ) -> fmi3Status {
                unsafe { b::serialize_fmu_state::<M>(c, s, buf, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                buf: *const u8,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { b::deserialize_fmu_state::<M>(c, buf, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                u: Vr,
                nu: usize,
                k: Vr,
                nk: usize,
                seed: *const f64,
                ns: usize,
                out: *mut f64,
                no: usize,
            ) -> fmi3Status {
                unsafe { f::jacobian::<M>(c, false, u, nu, k, nk, seed, ns, out, no) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                u: Vr,
                nu: usize,
                k: Vr,
                nk: usize,
                seed: *const f64,
                ns: usize,
                out: *mut f64,
                no: usize,
            ) -> fmi3Status {
                unsafe { f::jacobian::<M>(c, true, u, nu, k, nk, seed, ns, out, no) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                needs_update: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                nominals: *mut fmi3Boolean,
                values: *mut fmi3Boolean,
                next_defined: *mut fmi3Boolean,
                next: *mut f64,
            ) -> fmi3Status {
                unsafe {
                    f::update_discrete_states::<M>(
                        c,
                        needs_update,
                        terminate,
                        nominals,
                        values,
                        next_defined,
                        next,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                np: fmi3Boolean,
                event: *mut fmi3Boolean,
                stop: *mut fmi3Boolean,
            ) -> fmi3Status {
                unsafe { f::completed_integrator_step::<M>(c, np, event, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: f64) -> fmi3Status {
                unsafe { b::set_time::<M>(c, t) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                x: *const f64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { b::set_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                dx: *mut f64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { b::get_derivatives::<M>(c, dx, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                z: *mut f64,
                nz: usize,
            ) -> fmi3Status {
                unsafe { b::get_event_indicators::<M>(c, z, nz) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                x: *mut f64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { b::get_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                x: *mut f64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { b::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: fmi3Instance,
                n: *mut usize,
            ) -> fmi3Status {
                unsafe { f::get_number_of::<M>(c, false, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: fmi3Instance,
                n: *mut usize,
            ) -> fmi3Status {
                unsafe { f::get_number_of::<M>(c, true, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                orders: *const i32,
                v: *mut f64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { f::get_output_derivatives::<M>(c, vr, nvr, orders, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: f64,
                h: f64,
                np: fmi3Boolean,
                event: *mut fmi3Boolean,
                stop: *mut fmi3Boolean,
                early: *mut fmi3Boolean,
                last: *mut f64,
            ) -> fmi3Status {
                unsafe { f::do_step::<M>(c, t, h, np, event, stop, early, last) }
            }
        }
    };
}

/// The typed getters and setters of [`crate::export_fmi3!`]: (C names, body names, type) per
/// type.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_accessors {
    ($($get:ident $set:ident $gf:ident $sf:ident $t:ty),*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $get(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut $t,
                nv: usize,
            ) -> fmi3Status {
                unsafe { f::$gf::<M>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn $set(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const $t,
                nv: usize,
            ) -> fmi3Status {
                unsafe { f::$sf::<M>(c, vr, nvr, v, nv) }
            }
        )*
    };
}

/// The clock and model-partition functions of [`crate::export_fmi3!`] (the model has no clocks):
/// each refused with the reason, its other arguments unused.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_clock_exports {
    ($($name:ident($($t:ty),*)),* $(,)?) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: fmi3Instance, $(_: $t),*) -> fmi3Status {
                unsafe { f::clock_timing::<M>(c, stringify!($name)) }
            }
        )*
    };
}
