//! The C boundary both FMI versions share: one panic-and-pointer boundary that every export
//! goes through ([`with_instance`]), checked arrays and strings, the loggers, and the bodies of
//! the exports whose C signatures FMI 2.0 and 3.0 have in common (FMU states, the
//! model-exchange arrays, time and mode changes). [`crate::fmi2::ffi`] and [`crate::fmi3::ffi`]
//! declare the exports on top of it.
//!
//! Every body names its function in FMI 2.0's vocabulary; an FMI 3.0 instance logs it in its
//! own ([`super::instance::Api`]).

#![allow(clippy::missing_safety_doc)]

use super::instance::{
    error, Api, CallResult, CsOptions, Failure, Instance, Kind, LogSink, Snapshot, State, Status,
};
use super::model::Model;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// An instance pointer (Component, fmi3Instance).
pub type Component = *mut c_void;
/// An FMU state pointer (FmuState, fmi3FMUState).
pub type FmuState = *mut c_void;
/// A status (CStatus, fmi3Status: the same values).
pub type CStatus = c_int;

/// FMI 2.0's logger: printf-like. The FMU passes each message as the format with every '%'
/// doubled and no further arguments, so a message is never read as a format, and a host that
/// prints the format without formatting it still shows the message.
pub type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
/// FMI 3.0's logMessage: (instanceEnvironment, status, category, message), not a format.
pub type Fmi3Logger = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The environment's logging callback.
#[derive(Clone, Copy)]
pub enum LogFn {
    /// FMI 2.0's logger.
    Fmi2(Fmi2Logger),
    /// FMI 3.0's logMessage.
    Fmi3(Fmi3Logger),
    /// FMI 3.0 with logMessage NULL: nothing can be reported.
    Silent,
}

/// Marks a live instance, so that a freed or foreign pointer is refused where it can be seen.
const LIVE: u64 = 0x4d52_4650_4d55_0001;
const DEAD: u64 = 0xdead_dead_dead_dead;

/// What the C side holds: the instance and the FMU states it handed out.
pub struct Handle<M: Model> {
    magic: u64,
    /// The instance.
    pub inst: Instance<M>,
    // FMU states given out by this instance and not yet freed: a pointer is used only if it is
    // one of them.
    states: Vec<*mut Snapshot<M>>,
}

impl<M: Model> Handle<M> {
    /// A new instance as the C side holds it.
    pub fn boxed(inst: Instance<M>) -> Component {
        Box::into_raw(Box::new(Handle {
            magic: LIVE,
            inst,
            states: Vec::new(),
        })) as Component
    }
}

/// Where an instance's messages go: the callback, its environment and the instance name.
pub struct Logger {
    /// The callback.
    pub f: LogFn,
    /// instanceEnvironment / componentEnvironment, passed back.
    pub env: usize,
    /// The instance name (FMI 2.0's logger takes it).
    pub name: CString,
}

impl Logger {
    /// Sends one message.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let cat = CString::new(category).unwrap_or_default();
        // Interior NULs cannot cross into C: show them.
        let text = message.replace('\0', "\\0");
        match self.f {
            LogFn::Fmi2(f) => {
                let msg = CString::new(text.replace('%', "%%")).unwrap_or_default();
                // SAFETY: f is the environment's logger; every string is NUL-terminated and
                // outlives the call; the format has no conversion (only "%%"), so it reads no
                // further argument.
                unsafe {
                    f(
                        self.env as *mut c_void,
                        self.name.as_ptr(),
                        status as c_int,
                        cat.as_ptr(),
                        msg.as_ptr(),
                    )
                }
            }
            LogFn::Fmi3(f) => {
                let msg = CString::new(text).unwrap_or_default();
                // SAFETY: f is the environment's logMessage; the strings are NUL-terminated
                // and outlive the call.
                unsafe {
                    f(
                        self.env as *mut c_void,
                        status as c_int,
                        cat.as_ptr(),
                        msg.as_ptr(),
                    )
                }
            }
            LogFn::Silent => {}
        }
    }
}

/// A C string argument: None for NULL; Err for invalid UTF-8.
pub unsafe fn c_str<'a>(p: *const c_char) -> Option<Result<&'a str, std::str::Utf8Error>> {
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
pub fn bad_array(function: &str, what: &str, n: usize, null: bool) -> Failure {
    if null {
        error(format!("{function}: {what} is NULL with n = {n}"))
    } else {
        error(format!("{function}: n = {n} is not a valid array length"))
    }
}

/// A checked input array: NULL is fine only when n = 0.
// (Hinted, as slice_mut: every get and set call checks its arrays.)
#[inline]
pub unsafe fn slice<'a, T>(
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
#[inline]
pub unsafe fn slice_mut<'a, T>(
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
/// The function is named as the instance's FMI version names it.
#[cfg(feature = "panic-injection")]
pub fn inject_panic(name: &str, function: &str, api: super::instance::Api) {
    let function = api.translate(function);
    if name.strip_prefix("panic:") == Some(&*function) {
        panic!("injected panic in {function}");
    }
}
#[cfg(not(feature = "panic-injection"))]
#[inline(always)]
pub fn inject_panic(_: &str, _: &str, _: super::instance::Api) {}

/// The one boundary of every export that takes an instance: checks the pointer, runs the body
/// under catch_unwind, logs and records the result. A panic becomes fmi2Fatal.
pub unsafe fn with_instance<M: Model>(
    c: Component,
    function: &'static str,
    body: impl FnOnce(&mut Handle<M>) -> CallResult,
) -> CStatus {
    if c.is_null() {
        return Status::Error as CStatus;
    }
    let h = c as *mut Handle<M>;
    // SAFETY: c is what fmi2Instantiate returned (FMI contract); the magic catches a freed one
    // as long as its memory was not reused.
    let handle = unsafe { &mut *h };
    if handle.magic != LIVE {
        return Status::Error as CStatus;
    }
    if handle.inst.state == State::Fatal {
        return Status::Fatal as CStatus;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        inject_panic(handle.inst.name(), function, handle.inst.api());
        handle.inst.trace_call(function);
        body(handle)
    }));
    // SAFETY: as above; the closure's borrow has ended.
    let handle = unsafe { &mut *h };
    match result {
        Ok(r) => handle.inst.finish(function, r) as CStatus,
        Err(p) => panicked(handle, function, p),
    }
}

/// A panic inside an export: logged, and the instance is Fatal.
#[cold]
#[inline(never)]
fn panicked<M: Model>(
    handle: &mut Handle<M>,
    function: &str,
    p: Box<dyn std::any::Any + Send>,
) -> CStatus {
    let what = panic_message(&*p);
    let f = Failure {
        status: Status::Fatal,
        message: format!("internal error (panic): {what}"),
        verbatim: false,
    };
    // Logging itself must not unwind into C either.
    let _ = catch_unwind(AssertUnwindSafe(|| handle.inst.finish(function, Err(f))));
    handle.inst.state = State::Fatal;
    Status::Fatal as CStatus
}

/// The usual call of a right-hand-side export (fmi2SetTime, fmi2SetContinuousStates,
/// fmi2GetDerivatives): a live instance whose `body` accepts the call does it here, under
/// catch_unwind, without the general bookkeeping of [`with_instance`] (an accepted call logs
/// nothing and changes no machine state). None: the body declined, having changed nothing (a
/// NULL or foreign instance, another state, tracing on, an argument it would refuse), and the
/// caller takes the full path, which checks and reports everything as before.
#[inline(always)]
unsafe fn usual<M: Model>(
    c: Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<M>) -> bool,
) -> Option<CStatus> {
    if c.is_null() {
        return None;
    }
    let h = c as *mut Handle<M>;
    // SAFETY: as in with_instance.
    let handle = unsafe { &mut *h };
    if handle.magic != LIVE {
        return None;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut handle.inst))) {
        Ok(true) => Some(Status::Ok as CStatus),
        Ok(false) => None,
        // SAFETY: as above; the closure's borrow has ended.
        Err(p) => Some(panicked(unsafe { &mut *h }, function, p)),
    }
}

/// The text of a panic's payload.
pub fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Like [`with_instance`] for functions that return no status: a panic is swallowed.
pub unsafe fn quietly<R>(default: R, body: impl FnOnce() -> R) -> R {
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

/// fmi2FreeInstance: also frees the FMU states the master did not free.
pub unsafe fn free_instance<M: Model>(c: Component) {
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

/// Runs an export's body through [`with_instance`]: `call!(M, c, "fmi2Name", |h| body)`.
macro_rules! call {
    ($m:ty, $c:expr, $name:literal, |$h:ident| $body:expr) => {{
        let body = |$h: &mut $crate::fmi::boundary::Handle<$m>| $body;
        // SAFETY: c is checked by with_instance; the body does its own pointer checks.
        unsafe { $crate::fmi::boundary::with_instance::<$m>($c, $name, body) }
    }};
}
pub(crate) use call;

/// fmi2ExitInitializationMode.
pub unsafe fn exit_initialization_mode<M: Model>(c: Component) -> CStatus {
    call!(M, c, "fmi2ExitInitializationMode", |h| h
        .inst
        .exit_initialization_mode())
}

/// fmi2Terminate.
pub unsafe fn terminate<M: Model>(c: Component) -> CStatus {
    call!(M, c, "fmi2Terminate", |h| h.inst.terminate())
}

/// fmi2Reset.
pub unsafe fn reset<M: Model>(c: Component) -> CStatus {
    call!(M, c, "fmi2Reset", |h| h.inst.reset())
}

/// Looks up an FMU state pointer among those this instance handed out.
pub fn owned<M: Model>(
    h: &Handle<M>,
    s: FmuState,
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
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> CStatus {
    call!(M, c, "fmi2GetFMUstate", |h| {
        if state.is_null() {
            return Err(error("fmi2GetFMUstate: FMUstate is NULL"));
        }
        let snap = h.inst.get_state()?;
        // SAFETY: non-null pointer to the master's FmuState variable.
        let current = unsafe { *state };
        if !current.is_null() && h.states.contains(&(current as *mut Snapshot<M>)) {
            unsafe { *(current as *mut Snapshot<M>) = snap };
        } else {
            let p = Box::into_raw(Box::new(snap));
            h.states.push(p);
            unsafe { *state = p as FmuState };
        }
        Ok(())
    })
}

/// fmi2SetFMUstate.
pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> CStatus {
    call!(M, c, "fmi2SetFMUstate", |h| {
        let p = owned(h, state, "fmi2SetFMUstate")?;
        // SAFETY: p is a live state of this instance.
        let snap = unsafe { &*p };
        h.inst.set_state(snap)
    })
}

/// fmi2FreeFMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> CStatus {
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
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> CStatus {
    call!(M, c, "fmi2SerializedFMUstateSize", |h| {
        h.inst
            .require("fmi2SerializedFMUstateSize", super::instance::allowed::ANY)?;
        let p = owned(h, state, "fmi2SerializedFMUstateSize")?;
        if size.is_null() {
            return Err(error("fmi2SerializedFMUstateSize: size is NULL"));
        }
        // SAFETY: p is live; size is non-null.
        unsafe { *size = (*p).serialize(h.inst.api()).len() };
        Ok(())
    })
}

/// fmi2SerializeFMUstate: size must be what fmi2SerializedFMUstateSize said.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    buf: *mut u8,
    size: usize,
) -> CStatus {
    call!(M, c, "fmi2SerializeFMUstate", |h| {
        h.inst
            .require("fmi2SerializeFMUstate", super::instance::allowed::ANY)?;
        let p = owned(h, state, "fmi2SerializeFMUstate")?;
        // SAFETY: p is live.
        let bytes = unsafe { (*p).serialize(h.inst.api()) };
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
    c: Component,
    buf: *const u8,
    size: usize,
    state: *mut FmuState,
) -> CStatus {
    call!(M, c, "fmi2DeSerializeFMUstate", |h| {
        h.inst
            .require("fmi2DeSerializeFMUstate", super::instance::allowed::ANY)?;
        if state.is_null() {
            return Err(error("fmi2DeSerializeFMUstate: FMUstate is NULL"));
        }
        let bytes = unsafe { slice(buf, size, "fmi2DeSerializeFMUstate", "serializedState") }?;
        let snap = Snapshot::<M>::deserialize(bytes, h.inst.api())
            .map_err(|e| error(format!("fmi2DeSerializeFMUstate: {e}")))?;
        h.inst.check_kind("fmi2DeSerializeFMUstate", &snap)?;
        // SAFETY: non-null pointer to the master's variable.
        let current = unsafe { *state };
        if !current.is_null() && h.states.contains(&(current as *mut Snapshot<M>)) {
            unsafe { *(current as *mut Snapshot<M>) = snap };
        } else {
            let p = Box::into_raw(Box::new(snap));
            h.states.push(p);
            unsafe { *state = p as FmuState };
        }
        Ok(())
    })
}
/// fmi2SetTime.
pub unsafe fn set_time<M: Model>(c: Component, t: f64) -> CStatus {
    let usual = unsafe { usual::<M>(c, "fmi2SetTime", |i| i.set_time_usual(t)) };
    match usual {
        Some(s) => s,
        None => unsafe { set_time_checked::<M>(c, t) },
    }
}

// Out of line: every refusal, traced call or other state.
#[cold]
#[inline(never)]
unsafe fn set_time_checked<M: Model>(c: Component, t: f64) -> CStatus {
    call!(M, c, "fmi2SetTime", |h| h.inst.set_time(t))
}

/// fmi2SetContinuousStates.
pub unsafe fn set_continuous_states<M: Model>(c: Component, x: *const f64, nx: usize) -> CStatus {
    const F: &str = "fmi2SetContinuousStates";
    // (M::states() is a constant: the count check compiles to one comparison.)
    if nx == M::states().len() && nx != 0 && !x.is_null() {
        let usual = unsafe {
            usual::<M>(c, F, |i| {
                // SAFETY: non-null, the model's count of states (FMI contract: nx values).
                i.set_continuous_states_usual(std::slice::from_raw_parts(x, nx))
            })
        };
        if let Some(s) = usual {
            return s;
        }
    }
    unsafe { set_continuous_states_checked::<M>(c, x, nx) }
}

// Out of line: every refusal, traced call or other state.
#[cold]
#[inline(never)]
unsafe fn set_continuous_states_checked<M: Model>(
    c: Component,
    x: *const f64,
    nx: usize,
) -> CStatus {
    const F: &str = "fmi2SetContinuousStates";
    call!(M, c, "fmi2SetContinuousStates", |h| {
        let x = unsafe { slice(x, nx, F, "x[]") }?;
        h.inst.set_continuous_states(x)
    })
}

/// fmi2EnterEventMode.
pub unsafe fn enter_event_mode<M: Model>(c: Component) -> CStatus {
    call!(M, c, "fmi2EnterEventMode", |h| h.inst.enter_event_mode())
}
/// fmi2EnterContinuousTimeMode.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: Component) -> CStatus {
    call!(M, c, "fmi2EnterContinuousTimeMode", |h| h
        .inst
        .enter_continuous_time_mode())
}
macro_rules! me_array {
    ($fn:ident, $name:literal, $what:literal, $method:ident) => {
        #[doc = concat!($name, ".")]
        pub unsafe fn $fn<M: Model>(c: Component, out: *mut f64, n: usize) -> CStatus {
            call!(M, c, $name, |h| {
                let out = unsafe { slice_mut(out, n, $name, $what) }?;
                h.inst.$method(out)
            })
        }
    };
}
// Out of line: every refusal, traced call or other state.
#[cold]
#[inline(never)]
unsafe fn get_derivatives_checked<M: Model>(c: Component, out: *mut f64, nx: usize) -> CStatus {
    call!(M, c, "fmi2GetDerivatives", |h| {
        let out = unsafe { slice_mut(out, nx, "fmi2GetDerivatives", "derivatives[]") }?;
        h.inst.get_derivatives(out)
    })
}

/// fmi2GetDerivatives.
pub unsafe fn get_derivatives<M: Model>(c: Component, out: *mut f64, nx: usize) -> CStatus {
    if nx == M::states().len() && nx != 0 && !out.is_null() {
        let usual = unsafe {
            usual::<M>(c, "fmi2GetDerivatives", |i| {
                // SAFETY: non-null, the model's count of states (FMI contract: nx values).
                i.get_derivatives_usual(std::slice::from_raw_parts_mut(out, nx))
            })
        };
        if let Some(s) = usual {
            return s;
        }
    }
    unsafe { get_derivatives_checked::<M>(c, out, nx) }
}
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
/// The arguments every instantiate function has (fmi2Instantiate,
/// fmi3InstantiateModelExchange, fmi3InstantiateCoSimulation).
pub struct Instantiation {
    /// The FMI version of the call.
    pub api: Api,
    /// The function, as the version names it (for messages and panic injection).
    pub function: &'static str,
    /// The environment's logging callback.
    pub log: LogFn,
    /// Passed back to the logger.
    pub env: usize,
    /// instanceName.
    pub name: *const c_char,
    /// fmuGUID / instantiationToken.
    pub token: *const c_char,
    /// resourceLocation (a file: URI, FMI 2.0) / resourcePath (a path, FMI 3.0).
    pub resources: *const c_char,
    /// loggingOn.
    pub logging_on: bool,
}

/// The shared body of the instantiate functions: checks the instance name, the GUID or
/// instantiation token and the resource location, then makes the instance, whose interface
/// and options `interface` decides (or refuses, with the reason). NULL on any refusal, which
/// is logged; a panic is caught and logged too.
pub unsafe fn instantiate<M: Model>(
    a: Instantiation,
    interface: impl FnOnce(&Logger) -> Result<(Kind, CsOptions), String>,
) -> Component {
    let (function, f, env) = (a.function, a.log, a.env);
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = match unsafe { c_str(a.name) } {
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
                    &format!("{function}: {why}"),
                );
                return None;
            }
        };
        let logger = Logger {
            f,
            env,
            name: CString::new(name.clone()).unwrap_or_default(),
        };
        inject_panic(&name, function, a.api);
        let fail = |msg: String| {
            logger.log(
                Status::Error,
                "logStatusError",
                &format!("{function}: {msg}"),
            );
            None
        };
        let (kind, options) = match interface(&logger) {
            Ok(k) => k,
            Err(e) => return fail(e),
        };
        let (what, called, expected) = match a.api {
            Api::Fmi2 => ("fmuGUID", "GUID", M::guid()),
            Api::Fmi3 => (
                "instantiationToken",
                "instantiationToken",
                M::instantiation_token(),
            ),
        };
        match unsafe { c_str(a.token) } {
            Some(Ok(g)) if g == expected => {}
            Some(Ok(g)) => {
                return fail(format!(
                    "{called} '{g}' does not match this FMU's {called} {expected}"
                ))
            }
            Some(Err(_)) => return fail(format!("{what} is not UTF-8")),
            None => return fail(format!("{what} is NULL")),
        }
        // The model needs no resources: a location is checked for form and otherwise unused.
        let argument = match a.api {
            Api::Fmi2 => "resourceLocation",
            Api::Fmi3 => "resourcePath",
        };
        let resources = match (a.api, unsafe { c_str(a.resources) }) {
            (Api::Fmi2, Some(Ok(uri))) if !uri.is_empty() => match resource_path(uri) {
                Ok(p) => format!("resources at {p}"),
                Err(e) => format!("{e} (ignored: the model needs no resources)"),
            },
            (Api::Fmi3, Some(Ok(path))) if !path.is_empty() => format!("resources at {path}"),
            (_, Some(Err(_))) => {
                format!("{argument} is not UTF-8 (ignored: the model needs no resources)")
            }
            _ => format!("no {argument} given (the model needs no resources)"),
        };
        let logger = std::sync::Arc::new(logger);
        let sink_logger = logger.clone();
        let sink: LogSink = Box::new(move |s, c, m| sink_logger.log(s, c, m));
        let mut inst = Instance::<M>::new(name, kind, sink, a.logging_on);
        inst.configure(a.api, options);
        // (`function` is the version's name; the location is the importer's text: not renamed.)
        inst.trace_verbatim(|| format!("{function}: {resources}"));
        Some(Handle::boxed(inst))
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
                    &format!("{function}: internal error (panic): {what}"),
                );
            });
            std::ptr::null_mut()
        }
    }
}

/// fmi2SetDebugLogging, fmi3SetDebugLogging.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: bool,
    n: usize,
    cats: *const *const c_char,
) -> CStatus {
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
        h.inst.set_debug_logging(on, &names)
    })
}

/// Declares the exports that take only the instance (for [`crate::export_fmi2!`] and
/// [`crate::export_fmi3!`]): `name => |c| body`, the body run with `c` the instance pointer.
#[doc(hidden)]
#[macro_export]
macro_rules! instance_exports {
    ($($name:ident => |$c:ident| $body:expr),* $(,)?) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($c: *mut std::ffi::c_void) -> std::ffi::c_int {
                unsafe { $body }
            }
        )*
    };
}
