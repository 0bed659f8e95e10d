//! The C boundary: the FMI 2.0 types, one panic-and-pointer boundary that every export goes
//! through, and the generic bodies of the exports that [`crate::export_fmi2!`] declares.
//!
//! The only `unsafe` code of the crate is here: it turns the C arguments into checked slices
//! and strings, then hands them to [`Instance`], which is safe Rust.

#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use super::instance::{
    error, CallResult, EventInfo, Failure, Instance, Kind, LogSink, Snapshot, State, Status,
};
use super::model::Model;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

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

/// The logger: printf-like. The FMU passes each message as the format with every '%' doubled
/// and no further arguments, so a message is never read as a format, and a host that prints the
/// format without formatting it still shows the message.
pub type fmi2CallbackLogger =
    unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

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

/// Marks a live instance, so that a freed or foreign pointer is refused where it can be seen.
const LIVE: u64 = 0x4d52_4650_4d55_0001;
const DEAD: u64 = 0xdead_dead_dead_dead;

/// What the C side holds: the instance and the FMU states it handed out.
pub struct Handle<M: Model> {
    magic: u64,
    inst: Instance<M>,
    // FMU states given out by this instance and not yet freed: a pointer is used only if it is
    // one of them.
    states: Vec<*mut Snapshot<M>>,
}

struct Logger {
    f: fmi2CallbackLogger,
    env: usize,
    name: CString,
}

impl Logger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let cat = CString::new(category).unwrap_or_default();
        // Interior NULs cannot cross into C: show them.
        let msg = CString::new(message.replace('\0', "\\0").replace('%', "%%")).unwrap_or_default();
        // SAFETY: f is the environment's logger; every string is NUL-terminated and outlives
        // the call; the format has no conversion (only "%%"), so it reads no further argument.
        unsafe {
            (self.f)(
                self.env as *mut c_void,
                self.name.as_ptr(),
                status as c_int,
                cat.as_ptr(),
                msg.as_ptr(),
            )
        }
    }
}

/// A C string argument: None for NULL; Err for invalid UTF-8.
unsafe fn c_str<'a>(p: fmi2String) -> Option<Result<&'a str, std::str::Utf8Error>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the caller passes a NUL-terminated string (FMI contract).
        Some(unsafe { CStr::from_ptr(p) }.to_str())
    }
}

/// The refusal of an array argument (out of line: the usual call carries none of it).
#[cold]
#[inline(never)]
fn bad_array(function: &str, what: &str, n: usize, null: bool) -> Failure {
    if null {
        error(format!("{function}: {what} is NULL with n = {n}"))
    } else {
        error(format!("{function}: n = {n} is not a valid array length"))
    }
}

/// A checked input array: NULL is fine only when n = 0.
unsafe fn slice<'a, T>(
    p: *const T,
    n: usize,
    function: &str,
    what: &str,
) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(bad_array(function, what, n, p.is_null()));
    }
    // SAFETY: non-null, length checked; the FMI contract gives n readable elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A checked output array.
unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    function: &str,
    what: &str,
) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(bad_array(function, what, n, p.is_null()));
    }
    // SAFETY: non-null, length checked; the FMI contract gives n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A test build can make any export panic, to show that no panic crosses the boundary: an
/// instance named "panic:<function>" panics inside that function.
#[cfg(feature = "panic-injection")]
fn inject_panic(name: &str, function: &str) {
    if name.strip_prefix("panic:") == Some(function) {
        panic!("injected panic in {function}");
    }
}
#[cfg(not(feature = "panic-injection"))]
#[inline(always)]
fn inject_panic(_: &str, _: &str) {}

/// The one boundary of every export that takes an instance: checks the pointer, runs the body
/// under catch_unwind, logs and records the result. A panic becomes fmi2Fatal.
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Handle<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return Status::Error as fmi2Status;
    }
    let h = c as *mut Handle<M>;
    // SAFETY: c is what fmi2Instantiate returned (FMI contract); the magic catches a freed one
    // as long as its memory was not reused.
    let handle = unsafe { &mut *h };
    if handle.magic != LIVE {
        return Status::Error as fmi2Status;
    }
    if handle.inst.state == State::Fatal {
        return Status::Fatal as fmi2Status;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        inject_panic(handle.inst.name(), function);
        handle.inst.trace_call(function);
        body(handle)
    }));
    // SAFETY: as above; the closure's borrow has ended.
    let handle = unsafe { &mut *h };
    match result {
        Ok(r) => handle.inst.finish(function, r) as fmi2Status,
        Err(p) => {
            let what = panic_message(&*p);
            let f = Failure {
                status: Status::Fatal,
                message: format!("internal error (panic): {what}"),
            };
            // Logging itself must not unwind into C either.
            let _ = catch_unwind(AssertUnwindSafe(|| handle.inst.finish(function, Err(f))));
            handle.inst.state = State::Fatal;
            Status::Fatal as fmi2Status
        }
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Like [`with_instance`] for functions that return no status: a panic is swallowed.
unsafe fn quietly<R>(default: R, body: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(default)
}

/// Parses a resourceLocation URI into a path: file:///p, file:/p, file:////p, file://localhost/p,
/// percent-encoded, with or without a trailing slash.
pub fn resource_path(uri: &str) -> Result<String, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resourceLocation '{uri}' is not a file: URI"))?;
    // An authority may follow "//": empty (file:///p), localhost, or none (file:////p).
    let rest = match rest.strip_prefix("//") {
        Some(r) => r.strip_prefix("localhost").unwrap_or(r),
        None => rest,
    };
    let b = rest.as_bytes();
    let mut bytes = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                // Two hex digits exactly: from_str_radix alone would also take a sign ("%+1").
                .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("resourceLocation '{uri}' has an invalid percent escape"))?;
            bytes.push(hex);
            i += 3;
        } else {
            bytes.push(b[i]);
            i += 1;
        }
    }
    let mut path =
        String::from_utf8(bytes).map_err(|_| format!("resourceLocation '{uri}' is not UTF-8"))?;
    // Collapse the leading slashes of the four-slash form; keep one.
    while path.starts_with("//") {
        path.remove(0);
    }
    if path.is_empty() {
        return Err(format!("resourceLocation '{uri}' has no path"));
    }
    Ok(path)
}

/// fmi2Instantiate.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: checked for NULL; the struct is the environment's (FMI contract). What the
    // instance needs of it is copied. Without a logger nothing could be reported: refused.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(f) = functions.logger else {
        return std::ptr::null_mut();
    };
    let env = functions.component_environment as usize;
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = match unsafe { c_str(instance_name) } {
            Some(Ok(n)) if !n.is_empty() => n.to_string(),
            other => {
                let why = match other {
                    None => "instanceName is NULL",
                    Some(Err(_)) => "instanceName is not UTF-8",
                    _ => "instanceName is empty",
                };
                let l = Logger {
                    f,
                    env,
                    name: c"?".to_owned(),
                };
                l.log(
                    Status::Error,
                    "logStatusError",
                    &format!("fmi2Instantiate: {why}"),
                );
                return None;
            }
        };
        let logger = Logger {
            f,
            env,
            name: CString::new(name.clone()).unwrap_or_default(),
        };
        inject_panic(&name, "fmi2Instantiate");
        let fail = |msg: String| {
            logger.log(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            None
        };
        let Some(kind) = Kind::from_fmi(fmu_type) else {
            return fail(format!(
                "fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            ));
        };
        match unsafe { c_str(guid) } {
            Some(Ok(g)) if g == M::guid() => {}
            Some(Ok(g)) => {
                return fail(format!(
                    "GUID '{g}' does not match this FMU's GUID {}",
                    M::guid()
                ))
            }
            Some(Err(_)) => return fail("fmuGUID is not UTF-8".into()),
            None => return fail("fmuGUID is NULL".into()),
        }
        // The model needs no resources: a location is checked for form and otherwise unused.
        let resources = match unsafe { c_str(resource_location) } {
            Some(Ok(uri)) if !uri.is_empty() => match resource_path(uri) {
                Ok(p) => format!("resources at {p}"),
                Err(e) => format!("{e} (ignored: the model needs no resources)"),
            },
            _ => "no resourceLocation given (the model needs no resources)".into(),
        };
        let logger = std::sync::Arc::new(logger);
        let sink_logger = logger.clone();
        let sink: LogSink = Box::new(move |s, c, m| sink_logger.log(s, c, m));
        let inst = Instance::<M>::new(name, kind, sink, logging_on != 0);
        inst.trace(|| format!("fmi2Instantiate: {resources}"));
        let handle = Box::new(Handle {
            magic: LIVE,
            inst,
            states: Vec::new(),
        });
        Some(Box::into_raw(handle) as fmi2Component)
    }));
    match r {
        Ok(c) => c.unwrap_or(std::ptr::null_mut()),
        Err(p) => {
            let what = panic_message(&*p);
            let _ = catch_unwind(|| {
                let l = Logger {
                    f,
                    env,
                    name: c"?".into(),
                };
                l.log(
                    Status::Error,
                    "logStatusError",
                    &format!("fmi2Instantiate: internal error (panic): {what}"),
                );
            });
            std::ptr::null_mut()
        }
    }
}

/// fmi2FreeInstance: also frees the FMU states the master did not free.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    unsafe {
        quietly((), || {
            if c.is_null() {
                return;
            }
            let h = c as *mut Handle<M>;
            if (*h).magic != LIVE {
                return;
            }
            (*h).magic = DEAD;
            // SAFETY: created by Box::into_raw in instantiate; marked dead before it is dropped.
            let handle = Box::from_raw(h);
            for s in &handle.states {
                drop(Box::from_raw(*s));
            }
        })
    }
}

macro_rules! call {
    ($m:ty, $c:expr, $name:literal, |$h:ident| $body:expr) => {{
        let body = |$h: &mut Handle<$m>| $body;
        // SAFETY: c is checked by with_instance; the body does its own pointer checks.
        unsafe { with_instance::<$m>($c, $name, body) }
    }};
}

/// fmi2SetDebugLogging.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    call!(M, c, "fmi2SetDebugLogging", |h| {
        let ptrs = unsafe { slice(cats, n, "fmi2SetDebugLogging", "categories") }?;
        let mut names = Vec::with_capacity(n);
        for (i, &p) in ptrs.iter().enumerate() {
            match unsafe { c_str(p) } {
                Some(Ok(s)) => names.push(s),
                _ => {
                    return Err(error(format!(
                        "fmi2SetDebugLogging: categories[{i}] is NULL or not UTF-8"
                    )))
                }
            }
        }
        h.inst.set_debug_logging(on != 0, &names)
    })
}

/// fmi2SetupExperiment.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tol_defined: fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    call!(M, c, "fmi2SetupExperiment", |h| h
        .inst
        .setup_experiment(start, (stop_defined != 0).then_some(stop)))
}

/// fmi2EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2EnterInitializationMode", |h| h
        .inst
        .enter_initialization_mode())
}

/// fmi2ExitInitializationMode.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2ExitInitializationMode", |h| h
        .inst
        .exit_initialization_mode())
}

/// fmi2Terminate.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2Terminate", |h| h.inst.terminate())
}

/// fmi2Reset.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2Reset", |h| h.inst.reset())
}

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

/// Looks up an FMU state pointer among those this instance handed out.
fn owned<M: Model>(
    h: &Handle<M>,
    s: fmi2FMUstate,
    function: &str,
) -> Result<*mut Snapshot<M>, Failure> {
    let p = s as *mut Snapshot<M>;
    if s.is_null() {
        return Err(error(format!("{function}: FMUstate is NULL")));
    }
    if !h.states.contains(&p) {
        return Err(error(format!(
            "{function}: FMUstate {s:p} was not created by this instance or was freed"
        )));
    }
    Ok(p)
}

/// fmi2GetFMUstate: a new state, or the given one overwritten.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call!(M, c, "fmi2GetFMUstate", |h| {
        if state.is_null() {
            return Err(error("fmi2GetFMUstate: FMUstate is NULL"));
        }
        let snap = h.inst.get_state()?;
        // SAFETY: non-null pointer to the master's fmi2FMUstate variable.
        let current = unsafe { *state };
        if !current.is_null() && h.states.contains(&(current as *mut Snapshot<M>)) {
            unsafe { *(current as *mut Snapshot<M>) = snap };
        } else {
            let p = Box::into_raw(Box::new(snap));
            h.states.push(p);
            unsafe { *state = p as fmi2FMUstate };
        }
        Ok(())
    })
}

/// fmi2SetFMUstate.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    call!(M, c, "fmi2SetFMUstate", |h| {
        let p = owned(h, state, "fmi2SetFMUstate")?;
        // SAFETY: p is a live state of this instance.
        let snap = unsafe { &*p };
        h.inst.set_state(snap)
    })
}

/// fmi2FreeFMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call!(M, c, "fmi2FreeFMUstate", |h| {
        h.inst
            .require("fmi2FreeFMUstate", super::instance::allowed::ANY)?;
        if state.is_null() {
            return Err(error("fmi2FreeFMUstate: FMUstate is NULL"));
        }
        // SAFETY: non-null pointer to the master's variable.
        let s = unsafe { *state };
        if s.is_null() {
            return Ok(()); // freeing nothing is harmless
        }
        let p = owned(h, s, "fmi2FreeFMUstate")?;
        h.states.retain(|q| *q != p);
        // SAFETY: p came from Box::into_raw and is no longer listed.
        drop(unsafe { Box::from_raw(p) });
        unsafe { *state = std::ptr::null_mut() };
        Ok(())
    })
}

/// fmi2SerializedFMUstateSize.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call!(M, c, "fmi2SerializedFMUstateSize", |h| {
        h.inst
            .require("fmi2SerializedFMUstateSize", super::instance::allowed::ANY)?;
        let p = owned(h, state, "fmi2SerializedFMUstateSize")?;
        if size.is_null() {
            return Err(error("fmi2SerializedFMUstateSize: size is NULL"));
        }
        // SAFETY: p is live; size is non-null.
        unsafe { *size = (*p).serialize().len() };
        Ok(())
    })
}

/// fmi2SerializeFMUstate: size must be what fmi2SerializedFMUstateSize said.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    buf: *mut u8,
    size: usize,
) -> fmi2Status {
    call!(M, c, "fmi2SerializeFMUstate", |h| {
        h.inst
            .require("fmi2SerializeFMUstate", super::instance::allowed::ANY)?;
        let p = owned(h, state, "fmi2SerializeFMUstate")?;
        // SAFETY: p is live.
        let bytes = unsafe { (*p).serialize() };
        if size != bytes.len() {
            return Err(error(format!(
                "fmi2SerializeFMUstate: size = {size}, but the state takes {} bytes (fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        let out = unsafe { slice_mut(buf, size, "fmi2SerializeFMUstate", "serializedState") }?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// fmi2DeSerializeFMUstate: a damaged, foreign or future buffer is refused and changes nothing.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    buf: *const u8,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call!(M, c, "fmi2DeSerializeFMUstate", |h| {
        h.inst
            .require("fmi2DeSerializeFMUstate", super::instance::allowed::ANY)?;
        if state.is_null() {
            return Err(error("fmi2DeSerializeFMUstate: FMUstate is NULL"));
        }
        let bytes = unsafe { slice(buf, size, "fmi2DeSerializeFMUstate", "serializedState") }?;
        let snap = Snapshot::<M>::deserialize(bytes)
            .map_err(|e| error(format!("fmi2DeSerializeFMUstate: {e}")))?;
        h.inst.check_kind("fmi2DeSerializeFMUstate", &snap)?;
        // SAFETY: non-null pointer to the master's variable.
        let current = unsafe { *state };
        if !current.is_null() && h.states.contains(&(current as *mut Snapshot<M>)) {
            unsafe { *(current as *mut Snapshot<M>) = snap };
        } else {
            let p = Box::into_raw(Box::new(snap));
            h.states.push(p);
            unsafe { *state = p as fmi2FMUstate };
        }
        Ok(())
    })
}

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

/// fmi2SetTime.
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: f64) -> fmi2Status {
    call!(M, c, "fmi2SetTime", |h| h.inst.set_time(t))
}

/// fmi2SetContinuousStates.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const f64,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    call!(M, c, "fmi2SetContinuousStates", |h| {
        let x = unsafe { slice(x, nx, F, "x[]") }?;
        h.inst.set_continuous_states(x)
    })
}

/// fmi2EnterEventMode.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2EnterEventMode", |h| h.inst.enter_event_mode())
}

/// fmi2NewDiscreteStates.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    call!(M, c, "fmi2NewDiscreteStates", |h| {
        // SAFETY: checked for NULL; the master's struct (FMI contract).
        let info = unsafe { info.as_mut() }
            .ok_or_else(|| error("fmi2NewDiscreteStates: fmi2eventInfo is NULL"))?;
        let e: EventInfo = h.inst.new_discrete_states()?;
        *info = fmi2EventInfo {
            new_discrete_states_needed: e.new_discrete_states_needed as fmi2Boolean,
            terminate_simulation: e.terminate_simulation as fmi2Boolean,
            nominals_of_continuous_states_changed: e.nominals_changed as fmi2Boolean,
            values_of_continuous_states_changed: e.values_changed as fmi2Boolean,
            next_event_time_defined: e.next_event_time.is_some() as fmi2Boolean,
            next_event_time: e.next_event_time.unwrap_or(0.0),
        };
        Ok(())
    })
}

/// fmi2EnterContinuousTimeMode.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call!(M, c, "fmi2EnterContinuousTimeMode", |h| h
        .inst
        .enter_continuous_time_mode())
}

/// fmi2CompletedIntegratorStep.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    call!(M, c, "fmi2CompletedIntegratorStep", |h| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return Err(error(
                "fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is NULL",
            ));
        }
        let (event, stop) = h.inst.completed_integrator_step()?;
        // SAFETY: checked for NULL; the master's variables (FMI contract).
        unsafe {
            *enter_event_mode = event as fmi2Boolean;
            *terminate = stop as fmi2Boolean;
        }
        Ok(())
    })
}

macro_rules! me_array {
    ($fn:ident, $name:literal, $what:literal, $method:ident) => {
        #[doc = concat!($name, ".")]
        pub unsafe fn $fn<M: Model>(c: fmi2Component, out: *mut f64, n: usize) -> fmi2Status {
            call!(M, c, $name, |h| {
                let out = unsafe { slice_mut(out, n, $name, $what) }?;
                h.inst.$method(out)
            })
        }
    };
}
me_array!(
    get_derivatives,
    "fmi2GetDerivatives",
    "derivatives[]",
    get_derivatives
);
me_array!(
    get_event_indicators,
    "fmi2GetEventIndicators",
    "eventIndicators[]",
    get_event_indicators
);
me_array!(
    get_continuous_states,
    "fmi2GetContinuousStates",
    "x[]",
    get_continuous_states
);
me_array!(
    get_nominals_of_continuous_states,
    "fmi2GetNominalsOfContinuousStates",
    "x_nominal[]",
    get_nominals
);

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
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::enter_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::exit_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { f::terminate::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { f::reset::<M>(c) }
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
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { f::cancel_step::<M>(c) }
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
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::enter_event_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                unsafe { f::new_discrete_states::<M>(c, info) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::enter_continuous_time_mode::<M>(c) }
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
