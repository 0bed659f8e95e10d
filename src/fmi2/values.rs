//! The FMI 2.0 getters and setters (Real, Integer, Boolean through the instance; String
//! refused: the model has none).

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{call, slice, slice_mut};
use crate::fmi::instance::error;
use crate::fmi::model::Model;
use std::ffi::c_int;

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
