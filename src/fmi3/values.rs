//! The FMI 3.0 getters and setters: the types the model has (Float64, Int32, Int64 for the
//! enumerations, Boolean) through the instance, and those it has not (Float32, the other
//! integers, String, Binary) refused with one body.

#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use crate::fmi::boundary::{self, call, slice, slice_mut};
use crate::fmi::instance::Instance;
use crate::fmi::model::Model;

/// The checked value-reference and value arrays of a get or set call.
macro_rules! arrays {
    ($name:expr, $vr:expr, $nvr:expr, $v:expr, $nv:expr, $slice:ident) => {{
        let vr = unsafe { slice($vr, $nvr, $name, "valueReferences[]") }?;
        Instance::<M>::check_value_count($name, $nvr, $nv)?;
        let v = unsafe { $slice($v, $nv, $name, "values[]") }?;
        (vr, v)
    }};
}

pub(super) use arrays;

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
