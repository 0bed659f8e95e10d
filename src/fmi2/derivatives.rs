//! The FMI 2.0 derivatives: directional derivatives, input derivatives set and output
//! derivatives read (co-simulation).

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{call, slice, slice_mut};
use crate::fmi::model::Model;
use std::ffi::c_int;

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
