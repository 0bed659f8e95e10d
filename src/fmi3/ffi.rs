//! The FMI 3.0 C boundary: its types, the bodies of the exports whose signatures only FMI 3.0
//! has, and [`crate::export_fmi3!`], which declares every FMI 3.0 function. The rest goes
//! through [`crate::fmi::boundary`], shared with FMI 2.0, to the same
//! [`Instance`].
//!
//! fmi3Boolean arguments are read as bytes (any nonzero byte is true), so that no value a
//! caller passes is an invalid Rust `bool`.

#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::fmi::boundary::{
    self, c_str, call, slice, slice_mut, Fmi3Logger, Instantiation, LogFn, Logger,
};
use crate::fmi::instance::{error, Api, CallResult, CsOptions, Instance, Kind, Status, StepEnd};
use crate::fmi::model::Model;
use std::ffi::{c_char, c_int, c_void};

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

/// The checked value-reference and value arrays of a get or set call.
macro_rules! arrays {
    ($name:expr, $vr:expr, $nvr:expr, $v:expr, $nv:expr, $slice:ident) => {{
        let vr = unsafe { slice($vr, $nvr, $name, "valueReferences[]") }?;
        Instance::<M>::check_value_count($name, $nvr, $nv)?;
        let v = unsafe { $slice($v, $nv, $name, "values[]") }?;
        (vr, v)
    }};
}

macro_rules! getter3 {
    ($fn:ident, $name:literal, $t:ty, |$h:ident, $vr:ident, $out:ident| $body:expr) => {
        #[doc = concat!($name, ".")]
        pub unsafe fn $fn<M: Model>(
            c: fmi3Instance,
            vr: *const u32,
            nvr: usize,
            values: *mut $t,
            nv: usize,
        ) -> fmi3Status {
            call!(M, c, $name, |$h| {
                let ($vr, $out) = arrays!($name, vr, nvr, values, nv, slice_mut);
                $body
            })
        }
    };
}
macro_rules! setter3 {
    ($fn:ident, $name:literal, $t:ty, |$h:ident, $vr:ident, $v:ident| $body:expr) => {
        #[doc = concat!($name, ".")]
        pub unsafe fn $fn<M: Model>(
            c: fmi3Instance,
            vr: *const u32,
            nvr: usize,
            values: *const $t,
            nv: usize,
        ) -> fmi3Status {
            call!(M, c, $name, |$h| {
                let ($vr, $v) = arrays!($name, vr, nvr, values, nv, slice);
                $body
            })
        }
    };
}

getter3!(get_float64, "fmi3GetFloat64", f64, |h, vr, out| h
    .inst
    .get_float64(vr, out));
setter3!(set_float64, "fmi3SetFloat64", f64, |h, vr, v| h
    .inst
    .set_float64(vr, v));
getter3!(get_int32, "fmi3GetInt32", i32, |h, vr, out| h.inst.get_int(
    "fmi3GetInt32",
    vr,
    out,
    false
));
setter3!(set_int32, "fmi3SetInt32", i32, |h, vr, v| h.inst.set_int(
    "fmi3SetInt32",
    vr,
    v,
    false
));
getter3!(get_int64, "fmi3GetInt64", i64, |h, vr, out| h.inst.get_int(
    "fmi3GetInt64",
    vr,
    out,
    true
));
setter3!(set_int64, "fmi3SetInt64", i64, |h, vr, v| h.inst.set_int(
    "fmi3SetInt64",
    vr,
    v,
    true
));
getter3!(get_boolean, "fmi3GetBoolean", fmi3Boolean, |h, vr, out| {
    // Read as bools into a copy: the importer's array is bytes.
    let mut b = vec![false; out.len()];
    h.inst.get_bool(vr, &mut b)?;
    for (o, x) in out.iter_mut().zip(b) {
        *o = x as u8;
    }
    Ok(())
});
setter3!(set_boolean, "fmi3SetBoolean", fmi3Boolean, |h, vr, v| {
    let b: Vec<bool> = v.iter().map(|&x| x != 0).collect();
    h.inst.set_bool(vr, &b)
});

/// The getters and setters of the types the model has no variables of (Float32, the 8-, 16-
/// and unsigned 32- and 64-bit integers, String): one body for all of them, out of line, the
/// values' element type entering only as its size. The arrays are checked, then the call is
/// refused naming the first value reference.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
unsafe fn absent_type<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    set: bool,
    vr: *const u32,
    nvr: usize,
    values: *const u8,
    nv: usize,
    size: usize,
) -> fmi3Status {
    let body = |h: &mut boundary::Handle<M>| {
        let vr = unsafe { slice(vr, nvr, function, "valueReferences[]") }?;
        Instance::<M>::check_value_count(function, nvr, nv)?;
        if nv > 0 && (values.is_null() || nv > isize::MAX as usize / size) {
            return Err(boundary::bad_array(
                function,
                "values[]",
                nv,
                values.is_null(),
            ));
        }
        h.inst.refuse_type(function, vr, set)
    };
    // SAFETY: c is checked by with_instance; the body checks its own pointers.
    unsafe { boundary::with_instance::<M>(c, function, body) }
}

macro_rules! absent_type {
    ($get:ident, $get_name:literal, $set:ident, $set_name:literal, $t:ty) => {
        #[doc = concat!($get_name, ": the model has no variables of its type.")]
        pub unsafe fn $get<M: Model>(
            c: fmi3Instance,
            vr: *const u32,
            nvr: usize,
            values: *mut $t,
            nv: usize,
        ) -> fmi3Status {
            let size = std::mem::size_of::<$t>();
            // SAFETY: the importer's arrays, checked there.
            unsafe { absent_type::<M>(c, $get_name, false, vr, nvr, values as *const u8, nv, size) }
        }
        #[doc = concat!($set_name, ": the model has no variables of its type.")]
        pub unsafe fn $set<M: Model>(
            c: fmi3Instance,
            vr: *const u32,
            nvr: usize,
            values: *const $t,
            nv: usize,
        ) -> fmi3Status {
            let size = std::mem::size_of::<$t>();
            // SAFETY: as above.
            unsafe { absent_type::<M>(c, $set_name, true, vr, nvr, values as *const u8, nv, size) }
        }
    };
}
absent_type!(
    get_float32,
    "fmi3GetFloat32",
    set_float32,
    "fmi3SetFloat32",
    f32
);
absent_type!(get_int8, "fmi3GetInt8", set_int8, "fmi3SetInt8", i8);
absent_type!(get_uint8, "fmi3GetUInt8", set_uint8, "fmi3SetUInt8", u8);
absent_type!(get_int16, "fmi3GetInt16", set_int16, "fmi3SetInt16", i16);
absent_type!(
    get_uint16,
    "fmi3GetUInt16",
    set_uint16,
    "fmi3SetUInt16",
    u16
);
absent_type!(
    get_uint32,
    "fmi3GetUInt32",
    set_uint32,
    "fmi3SetUInt32",
    u32
);
absent_type!(
    get_uint64,
    "fmi3GetUInt64",
    set_uint64,
    "fmi3SetUInt64",
    u64
);
absent_type!(
    get_string,
    "fmi3GetString",
    set_string,
    "fmi3SetString",
    fmi3String
);

/// fmi3GetBinary: the model has no Binary variables.
pub unsafe fn get_binary<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    sizes: *mut usize,
    values: *mut *const u8,
    nv: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBinary";
    call!(M, c, "fmi3GetBinary", |h| {
        let (vr, _) = arrays!(F, vr, nvr, values, nv, slice_mut);
        let _ = unsafe { slice_mut(sizes, nv, F, "valueSizes[]") }?;
        h.inst.refuse_type(F, vr, false)
    })
}

/// fmi3SetBinary: the model has no Binary variables.
pub unsafe fn set_binary<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    sizes: *const usize,
    values: *const *const u8,
    nv: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBinary";
    call!(M, c, "fmi3SetBinary", |h| {
        let (vr, _) = arrays!(F, vr, nvr, values, nv, slice);
        let _ = unsafe { slice(sizes, nv, F, "valueSizes[]") }?;
        h.inst.refuse_type(F, vr, true)
    })
}

/// fmi3GetClock, fmi3SetClock: the model has no clocks.
pub unsafe fn clock<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    vr: *const u32,
    nvr: usize,
) -> fmi3Status {
    let body = |h: &mut boundary::Handle<M>| {
        let vr = unsafe { slice(vr, nvr, function, "valueReferences[]") }?;
        h.inst
            .refuse_type(function, vr, function.starts_with("fmi3Set"))
    };
    // SAFETY: c is checked by with_instance; the body checks its own pointers.
    unsafe { boundary::with_instance::<M>(c, function, body) }
}

/// The clock interval and shift functions (fmi3GetIntervalDecimal and the others): the model
/// has no clocks.
pub unsafe fn clock_timing<M: Model>(c: fmi3Instance, function: &'static str) -> fmi3Status {
    // SAFETY: c is checked by with_instance.
    unsafe {
        boundary::with_instance::<M>(c, function, |h| {
            h.inst.not_provided(function, "the model has no clocks")
        })
    }
}

/// fmi3GetNumberOfVariableDependencies.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: fmi3Instance,
    vr: u32,
    n: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    call!(M, c, "fmi3GetNumberOfVariableDependencies", |h| {
        h.inst.any_variable(F, vr)?;
        let deps = M::dependencies().of(vr).unwrap_or(&[]);
        // SAFETY: checked for NULL; the importer's variable.
        let n =
            unsafe { n.as_mut() }.ok_or_else(|| error(format!("{F}: nDependencies is NULL")))?;
        *n = deps.len();
        Ok(())
    })
}

/// fmi3GetVariableDependencies: every variable is a scalar (element indices 0).
pub unsafe fn get_variable_dependencies<M: Model>(
    c: fmi3Instance,
    dependent: u32,
    element_of_dependent: *mut usize,
    independents: *mut u32,
    element_of_independents: *mut usize,
    kinds: *mut c_int,
    n: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    call!(M, c, "fmi3GetVariableDependencies", |h| {
        h.inst.any_variable(F, dependent)?;
        let deps = M::dependencies().of(dependent).unwrap_or(&[]);
        if n != deps.len() {
            return Err(error(format!(
                "{F}: nDependencies = {n}, but value reference {dependent} has {} (fmi3GetNumberOfVariableDependencies)",
                deps.len()
            )));
        }
        let e = unsafe { slice_mut(element_of_dependent, n, F, "elementIndicesOfDependent[]") }?;
        let iv = unsafe { slice_mut(independents, n, F, "independents[]") }?;
        let ei = unsafe {
            slice_mut(
                element_of_independents,
                n,
                F,
                "elementIndicesOfIndependents[]",
            )
        }?;
        let k = unsafe { slice_mut(kinds, n, F, "dependencyKinds[]") }?;
        for (j, &(vr, kind)) in deps.iter().enumerate() {
            e[j] = 0;
            iv[j] = vr;
            ei[j] = 0;
            k[j] = kind.code() as c_int;
        }
        Ok(())
    })
}

/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative: nSeed and nSensitivity must be
/// the knowns' and unknowns' counts (or the other way round for the adjoint).
#[allow(clippy::too_many_arguments)]
pub unsafe fn jacobian<M: Model>(
    c: fmi3Instance,
    adjoint: bool,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    let f: &'static str = if adjoint {
        "fmi3GetAdjointDerivative"
    } else {
        "fmi3GetDirectionalDerivative"
    };
    let body = |h: &mut boundary::Handle<M>| {
        let (seeds, outs) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != seeds || n_sensitivity != outs {
            return Err(error(format!(
                "{f}: nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but {} unknowns and {} knowns need {seeds} and {outs}",
                n_unknowns, n_knowns
            )));
        }
        let u = unsafe { slice(unknowns, n_unknowns, f, "unknowns[]") }?;
        let k = unsafe { slice(knowns, n_knowns, f, "knowns[]") }?;
        let s = unsafe { slice(seed, n_seed, f, "seed[]") }?;
        let out = unsafe { slice_mut(sensitivity, n_sensitivity, f, "sensitivity[]") }?;
        if adjoint {
            h.inst.get_adjoint_derivative(u, k, s, out)
        } else {
            h.inst.get_directional_derivative(u, k, s, out)
        }
    };
    // SAFETY: c is checked by with_instance; the body checks its own pointers.
    unsafe { boundary::with_instance::<M>(c, f, body) }
}

/// fmi3EnterConfigurationMode, fmi3ExitConfigurationMode.
pub unsafe fn configuration_mode<M: Model>(c: fmi3Instance, function: &'static str) -> fmi3Status {
    // SAFETY: c is checked by with_instance.
    unsafe { boundary::with_instance::<M>(c, function, |h| h.inst.configuration_mode(function)) }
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

/// fmi3GetOutputDerivatives.
pub unsafe fn get_output_derivatives<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    orders: *const i32,
    values: *mut f64,
    nv: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetOutputDerivatives";
    call!(M, c, "fmi3GetOutputDerivatives", |h| {
        let (vr, v) = arrays!(F, vr, nvr, values, nv, slice_mut);
        let o = unsafe { slice(orders, nvr, F, "orders[]") }?;
        h.inst.get_real_output_derivatives(vr, o, v)
    })
}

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
