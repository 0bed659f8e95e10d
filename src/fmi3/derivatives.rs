//! The FMI 3.0 derivatives: directional and adjoint derivatives, output derivatives.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use super::values::arrays;
use crate::fmi::boundary::{self, call, slice, slice_mut};
use crate::fmi::instance::{error, Instance};
use crate::fmi::model::Model;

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
