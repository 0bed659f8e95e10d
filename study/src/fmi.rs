//! The FMI 2.0 co-simulation C API over libloading: the one place of this crate with `unsafe`.
//!
//! A [`Library`] is an FMU's shared library with the functions a co-simulation master calls;
//! an `Instance` is one fmi2Component with its callbacks and the log of the messages its
//! FMU sent through the logger.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::path::Path;
use std::sync::Mutex;

/// fmi2Status values.
pub const OK: i32 = 0;
/// fmi2Warning.
pub const WARNING: i32 = 1;
/// fmi2Discard.
pub const DISCARD: i32 = 2;
/// fmi2Error.
pub const ERROR: i32 = 3;
/// fmi2Fatal.
pub const FATAL: i32 = 4;
/// fmi2Pending.
pub const PENDING: i32 = 5;

/// The name of an fmi2Status.
pub fn status_name(s: i32) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "an unknown status",
    }
}

type C = *mut c_void;
/// The logger as this crate defines it: FMI 2.0 declares it variadic (a printf format and its
/// arguments); a callback of fixed arguments reads the format, which it records as the text.
type Logger = unsafe extern "C" fn(C, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
pub(crate) struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(C, c_int)>,
    env: C,
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    unsafe { free(p) }
}

/// One message an FMU sent through the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct LogMessage {
    /// The fmi2Status it came with.
    pub status: i32,
    pub category: String,
    /// The message (the FMU's format string; "%%" read as "%").
    pub text: String,
}

/// The messages of one instance.
pub(crate) type Log = Mutex<Vec<LogMessage>>;

unsafe extern "C" fn record(
    env: C,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let m = LogMessage {
        status,
        category: text(category),
        text: text(message).replace("%%", "%"),
    };
    if let Ok(mut l) = log.lock() {
        l.push(m);
    }
}

macro_rules! functions {
    ($($field:ident : $sym:literal : $ty:ty),* $(,)?) => {
        /// The FMU's co-simulation functions.
        pub(crate) struct Functions { $(pub(crate) $field: $ty,)* }
        impl Functions {
            /// # Safety
            /// The library must export these symbols with these signatures (FMI 2.0).
            unsafe fn load(lib: &libloading::Library) -> Result<Self, String> {
                Ok(Functions { $($field: *unsafe { lib.get::<$ty>($sym) }.map_err(|_| format!("the library exports no {}", String::from_utf8_lossy($sym)))?,)* })
            }
        }
    };
}

functions! {
    get_version: b"fmi2GetVersion": unsafe extern "C" fn() -> *const c_char,
    get_types_platform: b"fmi2GetTypesPlatform": unsafe extern "C" fn() -> *const c_char,
    instantiate: b"fmi2Instantiate": unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> C,
    free_instance: b"fmi2FreeInstance": unsafe extern "C" fn(C),
    setup_experiment: b"fmi2SetupExperiment": unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: b"fmi2EnterInitializationMode": unsafe extern "C" fn(C) -> c_int,
    exit_initialization_mode: b"fmi2ExitInitializationMode": unsafe extern "C" fn(C) -> c_int,
    terminate: b"fmi2Terminate": unsafe extern "C" fn(C) -> c_int,
    reset: b"fmi2Reset": unsafe extern "C" fn(C) -> c_int,
    get_real: b"fmi2GetReal": unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> c_int,
    get_integer: b"fmi2GetInteger": unsafe extern "C" fn(C, *const u32, usize, *mut c_int) -> c_int,
    get_boolean: b"fmi2GetBoolean": unsafe extern "C" fn(C, *const u32, usize, *mut c_int) -> c_int,
    set_real: b"fmi2SetReal": unsafe extern "C" fn(C, *const u32, usize, *const f64) -> c_int,
    set_integer: b"fmi2SetInteger": unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int,
    set_boolean: b"fmi2SetBoolean": unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int,
    set_string: b"fmi2SetString": unsafe extern "C" fn(C, *const u32, usize, *const *const c_char) -> c_int,
    do_step: b"fmi2DoStep": unsafe extern "C" fn(C, f64, f64, c_int) -> c_int,
}

/// An FMU's shared library, loaded once and shared by every worker.
pub struct Library {
    pub(crate) f: Functions,
    _lib: libloading::Library,
}

impl Library {
    /// Loads a library and its FMI 2.0 co-simulation functions; checks that fmi2GetVersion
    /// says "2.0" and fmi2GetTypesPlatform "default".
    pub fn load(path: &Path) -> Result<Library, String> {
        // SAFETY: loading a library runs its initialisers; an FMU's library is meant to be
        // loaded by a master, which is what this is.
        let lib = unsafe { libloading::Library::new(path) }.map_err(|e| e.to_string())?;
        // SAFETY: the symbols are the FMI 2.0 functions, with FMI 2.0's C signatures.
        let f = unsafe { Functions::load(&lib) }?;
        let text = |p: *const c_char| {
            if p.is_null() {
                String::from("(null)")
            } else {
                // SAFETY: FMI 2.0: a static NUL-terminated string.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        // SAFETY: both take no argument and return a static string.
        let version = text(unsafe { (f.get_version)() });
        if version != "2.0" {
            return Err(format!("fmi2GetVersion returns \"{version}\", not \"2.0\""));
        }
        let platform = text(unsafe { (f.get_types_platform)() });
        if platform != "default" {
            return Err(format!(
                "fmi2GetTypesPlatform returns \"{platform}\", not \"default\""
            ));
        }
        Ok(Library { f, _lib: lib })
    }

    /// A co-simulation instance (fmi2Instantiate with fmi2CoSimulation, not visible); on
    /// failure the messages the FMU logged.
    pub(crate) fn instantiate(
        &self,
        name: &str,
        guid: &str,
        resources: &str,
        logging: bool,
    ) -> Result<Instance<'_>, Vec<LogMessage>> {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(Callbacks {
            logger: Some(record),
            allocate: Some(allocate),
            free: Some(release),
            step_finished: None,
            env: &*log as *const Log as C,
        });
        let cstr = |s: &str| CString::new(s.replace('\0', "")).unwrap_or_default();
        let (name, guid, resources) = (cstr(name), cstr(guid), cstr(resources));
        // SAFETY: the strings and callbacks outlive the call; the callbacks (and the log they
        // point to) live as long as the instance, which owns them.
        let c = unsafe {
            (self.f.instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                logging as c_int,
            )
        };
        if c.is_null() {
            return Err(take(&log));
        }
        Ok(Instance {
            f: &self.f,
            c,
            log: ManuallyDrop::new(log),
            callbacks: ManuallyDrop::new(callbacks),
            leak: false,
        })
    }
}

fn take(log: &Log) -> Vec<LogMessage> {
    log.lock()
        .map(|mut l| std::mem::take(&mut *l))
        .unwrap_or_default()
}

/// One fmi2Component; freed on drop (unless an fmi2Fatal forbade any further call).
pub(crate) struct Instance<'a> {
    f: &'a Functions,
    c: C,
    log: ManuallyDrop<Box<Log>>,
    callbacks: ManuallyDrop<Box<Callbacks>>,
    /// After fmi2Fatal no function of the FMU may be called, not even fmi2FreeInstance: the
    /// component and its callbacks (whose address the FMU may keep) are left as they are.
    pub leak: bool,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if !self.leak {
            // SAFETY: a live component of this library, freed once; then nothing refers to
            // its callbacks and log any more, which are dropped once.
            unsafe {
                (self.f.free_instance)(self.c);
                ManuallyDrop::drop(&mut self.callbacks);
                ManuallyDrop::drop(&mut self.log);
            }
        }
    }
}

// The calls below pass slices whose lengths are the counts the FMU reads or writes; a
// component is only used by the thread that made it.
impl Instance<'_> {
    /// The messages logged since the last call, taken out of the log.
    pub fn take_log(&self) -> Vec<LogMessage> {
        take(&self.log)
    }

    /// Forgets the messages logged so far.
    pub fn clear_log(&self) {
        if let Ok(mut l) = self.log.lock() {
            l.clear();
        }
    }

    pub fn setup_experiment(&self, start: f64, stop: f64) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.setup_experiment)(self.c, 0, 0.0, start, 1, stop) }
    }

    pub fn enter_initialization_mode(&self) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.enter_initialization_mode)(self.c) }
    }

    pub fn exit_initialization_mode(&self) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.exit_initialization_mode)(self.c) }
    }

    pub fn terminate(&self) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.terminate)(self.c) }
    }

    pub fn reset(&self) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.reset)(self.c) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: a live component.
        unsafe { (self.f.do_step)(self.c, t, h, 1) }
    }

    pub fn get_real(&self, vr: &[u32], out: &mut [f64]) -> i32 {
        debug_assert_eq!(vr.len(), out.len());
        // SAFETY: vr.len() values read from vr and written to out.
        unsafe { (self.f.get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    pub fn get_integer(&self, vr: &[u32], out: &mut [i32]) -> i32 {
        debug_assert_eq!(vr.len(), out.len());
        // SAFETY: as get_real.
        unsafe { (self.f.get_integer)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    pub fn get_boolean(&self, vr: &[u32], out: &mut [i32]) -> i32 {
        debug_assert_eq!(vr.len(), out.len());
        // SAFETY: as get_real.
        unsafe { (self.f.get_boolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> i32 {
        debug_assert_eq!(vr.len(), v.len());
        // SAFETY: vr.len() values read from vr and v.
        unsafe { (self.f.set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> i32 {
        debug_assert_eq!(vr.len(), v.len());
        // SAFETY: as set_real.
        unsafe { (self.f.set_integer)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn set_boolean(&self, vr: &[u32], v: &[i32]) -> i32 {
        debug_assert_eq!(vr.len(), v.len());
        // SAFETY: as set_real.
        unsafe { (self.f.set_boolean)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn set_string(&self, vr: &[u32], v: &[*const c_char]) -> i32 {
        debug_assert_eq!(vr.len(), v.len());
        // SAFETY: as set_real; the strings are NUL-terminated and outlive the call.
        unsafe { (self.f.set_string)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
}
