//! fmi2DoStep, fmi2CancelStep and the co-simulation status queries.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::call;
use crate::fmi::instance::error;
use crate::fmi::model::Model;
use std::ffi::c_int;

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
