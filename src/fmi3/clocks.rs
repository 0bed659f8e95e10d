//! The FMI 3.0 clock functions: the model has no clocks, so each is refused with the reason.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{self, slice};
use crate::fmi::model::Model;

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
