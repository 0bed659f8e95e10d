//! fmi3GetNumberOfVariableDependencies and fmi3GetVariableDependencies, from the model's
//! dependency table.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{call, slice_mut};
use crate::fmi::instance::error;
use crate::fmi::model::Model;
use std::ffi::c_int;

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
