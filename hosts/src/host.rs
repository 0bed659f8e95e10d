//! A small native FMI 2.0 host (co-simulation and model exchange) over libloading: loads an
//! unpacked FMU, reads the value references from its modelDescription.xml, and calls the C
//! functions as a master does.

use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// fmi2OK.
pub const OK: i32 = 0;
/// fmi2Warning.
pub const WARNING: i32 = 1;
/// fmi2Discard.
pub const DISCARD: i32 = 2;
/// fmi2Error.
pub const ERROR: i32 = 3;
/// fmi2Fatal.
pub const FATAL: i32 = 4;

type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Callbacks {
    /// logger.
    pub logger: Option<Logger>,
    /// allocateMemory.
    pub allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory.
    pub free: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished.
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    /// componentEnvironment, the logger's first argument.
    pub env: *mut c_void,
}

/// One logged message: status, category, text.
pub type Log = Mutex<Vec<(i32, String, String)>>;

/// The text of the last message of a log (empty if none).
pub fn last_message(log: &Log) -> String {
    log.lock()
        .unwrap()
        .last()
        .map(|m| m.2.clone())
        .unwrap_or_default()
}

/// Every Real output of the interface (docs/variables.md), in its order.
pub const REAL_OUTPUTS: [&str; 18] = [
    "y",
    "y_dot",
    "y_ddot",
    "theta_x",
    "theta_x_dot",
    "theta_x_ddot",
    "theta_z",
    "theta_z_dot",
    "theta_z_ddot",
    "y_a",
    "F_rl",
    "F_rr",
    "F_fl",
    "F_fr",
    "N_rl",
    "N_rr",
    "N_fl",
    "N_fr",
];

/// Every input of the interface contract, in its order.
pub const INPUTS: [&str; 7] = ["z_rl", "z_rr", "z_fl", "z_fr", "F_y", "M_x", "M_z"];

/// The logger callback: records each message into the `Log` behind `env`. The FMU calls the
/// logger with its message as the format (every '%' doubled) and no further arguments, so a
/// fixed-argument callback reads all there is.
///
/// # Safety
///
/// `env` points to a live [`Log`]; `cat` and `msg` are null or NUL-terminated strings.
pub unsafe extern "C" fn record(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    cat: *const c_char,
    msg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    log.lock()
        .unwrap()
        .push((status, s(cat), s(msg).replace("%%", "%")));
}

macro_rules! functions {
    ($($field:ident : $sym:literal : $ty:ty),* $(,)?) => {
        /// The FMU's functions.
        pub struct Functions { $(#[doc = concat!("`", $sym, "`.")] pub $field: $ty,)* }
        impl Functions {
            unsafe fn load(lib: &libloading::Library) -> Result<Self, String> {
                Ok(Functions { $($field: *unsafe { lib.get::<$ty>($sym.as_bytes()) }.map_err(|e| format!("{}: {e}", $sym))?,)* })
            }
        }
    };
}

type C = *mut c_void;
functions! {
    get_types_platform: "fmi2GetTypesPlatform": unsafe extern "C" fn() -> *const c_char,
    get_version: "fmi2GetVersion": unsafe extern "C" fn() -> *const c_char,
    set_debug_logging: "fmi2SetDebugLogging": unsafe extern "C" fn(C, c_int, usize, *const *const c_char) -> c_int,
    instantiate: "fmi2Instantiate": unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> C,
    free_instance: "fmi2FreeInstance": unsafe extern "C" fn(C),
    setup_experiment: "fmi2SetupExperiment": unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: "fmi2EnterInitializationMode": unsafe extern "C" fn(C) -> c_int,
    exit_initialization_mode: "fmi2ExitInitializationMode": unsafe extern "C" fn(C) -> c_int,
    terminate: "fmi2Terminate": unsafe extern "C" fn(C) -> c_int,
    reset: "fmi2Reset": unsafe extern "C" fn(C) -> c_int,
    get_real: "fmi2GetReal": unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> c_int,
    get_integer: "fmi2GetInteger": unsafe extern "C" fn(C, *const u32, usize, *mut c_int) -> c_int,
    get_boolean: "fmi2GetBoolean": unsafe extern "C" fn(C, *const u32, usize, *mut c_int) -> c_int,
    get_string: "fmi2GetString": unsafe extern "C" fn(C, *const u32, usize, *mut *const c_char) -> c_int,
    set_real: "fmi2SetReal": unsafe extern "C" fn(C, *const u32, usize, *const f64) -> c_int,
    set_integer: "fmi2SetInteger": unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int,
    set_boolean: "fmi2SetBoolean": unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int,
    set_string: "fmi2SetString": unsafe extern "C" fn(C, *const u32, usize, *const *const c_char) -> c_int,
    get_fmu_state: "fmi2GetFMUstate": unsafe extern "C" fn(C, *mut C) -> c_int,
    set_fmu_state: "fmi2SetFMUstate": unsafe extern "C" fn(C, C) -> c_int,
    free_fmu_state: "fmi2FreeFMUstate": unsafe extern "C" fn(C, *mut C) -> c_int,
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize": unsafe extern "C" fn(C, C, *mut usize) -> c_int,
    serialize_fmu_state: "fmi2SerializeFMUstate": unsafe extern "C" fn(C, C, *mut u8, usize) -> c_int,
    deserialize_fmu_state: "fmi2DeSerializeFMUstate": unsafe extern "C" fn(C, *const u8, usize, *mut C) -> c_int,
    get_directional_derivative: "fmi2GetDirectionalDerivative": unsafe extern "C" fn(C, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> c_int,
    set_real_input_derivatives: "fmi2SetRealInputDerivatives": unsafe extern "C" fn(C, *const u32, usize, *const c_int, *const f64) -> c_int,
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives": unsafe extern "C" fn(C, *const u32, usize, *const c_int, *mut f64) -> c_int,
    do_step: "fmi2DoStep": unsafe extern "C" fn(C, f64, f64, c_int) -> c_int,
    cancel_step: "fmi2CancelStep": unsafe extern "C" fn(C) -> c_int,
    get_status: "fmi2GetStatus": unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int,
    get_real_status: "fmi2GetRealStatus": unsafe extern "C" fn(C, c_int, *mut f64) -> c_int,
    get_integer_status: "fmi2GetIntegerStatus": unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int,
    get_boolean_status: "fmi2GetBooleanStatus": unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int,
    get_string_status: "fmi2GetStringStatus": unsafe extern "C" fn(C, c_int, *mut *const c_char) -> c_int,
    enter_event_mode: "fmi2EnterEventMode": unsafe extern "C" fn(C) -> c_int,
    new_discrete_states: "fmi2NewDiscreteStates": unsafe extern "C" fn(C, *mut EventInfo) -> c_int,
    enter_continuous_time_mode: "fmi2EnterContinuousTimeMode": unsafe extern "C" fn(C) -> c_int,
    completed_integrator_step: "fmi2CompletedIntegratorStep": unsafe extern "C" fn(C, c_int, *mut c_int, *mut c_int) -> c_int,
    set_time: "fmi2SetTime": unsafe extern "C" fn(C, f64) -> c_int,
    set_continuous_states: "fmi2SetContinuousStates": unsafe extern "C" fn(C, *const f64, usize) -> c_int,
    get_derivatives: "fmi2GetDerivatives": unsafe extern "C" fn(C, *mut f64, usize) -> c_int,
    get_event_indicators: "fmi2GetEventIndicators": unsafe extern "C" fn(C, *mut f64, usize) -> c_int,
    get_continuous_states: "fmi2GetContinuousStates": unsafe extern "C" fn(C, *mut f64, usize) -> c_int,
    get_nominals_of_continuous_states: "fmi2GetNominalsOfContinuousStates": unsafe extern "C" fn(C, *mut f64, usize) -> c_int,
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: c_int,
    /// terminateSimulation.
    pub terminate_simulation: c_int,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: c_int,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: c_int,
    /// nextEventTimeDefined.
    pub next_event_time_defined: c_int,
    /// nextEventTime.
    pub next_event_time: f64,
}

/// A loaded FMU.
pub struct Fmu {
    /// The library's functions.
    pub f: Functions,
    /// The description's guid.
    pub guid: String,
    /// The unpacked FMU.
    pub dir: PathBuf,
    /// Variable name -> (value reference, type element name).
    pub vars: HashMap<String, (u32, String)>,
    /// The modelDescription.xml text.
    pub xml: String,
    _lib: libloading::Library,
}

/// The unpacked FMU that fmu_build leaves beside the archive (MARS_ROVER_FMU_DIR overrides).
pub fn default_dir() -> PathBuf {
    if let Ok(d) = std::env::var("MARS_ROVER_FMU_DIR") {
        return PathBuf::from(d);
    }
    crate::repository().join("target/fmu/MarsRover")
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

impl Fmu {
    /// Loads `binaries/linux64/<id>.so` of an unpacked FMU.
    pub fn load(dir: &Path) -> Result<Fmu, String> {
        Self::load_with(dir, None)
    }

    /// Loads an unpacked FMU's description with another build of its library (a test build).
    pub fn load_with(dir: &Path, library: Option<&Path>) -> Result<Fmu, String> {
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml"))
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let root = xml
            .find("<fmiModelDescription")
            .ok_or("no fmiModelDescription")?;
        let guid = attr(&xml[root..], "guid").ok_or("no guid")?;
        let cs = xml.find("<CoSimulation").ok_or("no CoSimulation")?;
        let id = attr(&xml[cs..], "modelIdentifier").ok_or("no modelIdentifier")?;
        let mut vars = HashMap::new();
        for chunk in xml.split("<ScalarVariable").skip(1) {
            let name = attr(chunk, "name").ok_or("variable without name")?;
            let vr: u32 = attr(chunk, "valueReference")
                .ok_or("no valueReference")?
                .parse()
                .map_err(|e| format!("{e}"))?;
            let ty = ["Real", "Integer", "Boolean", "Enumeration", "String"]
                .iter()
                .find(|t| chunk.contains(&format!("<{t}")))
                .ok_or("variable without type")?
                .to_string();
            vars.insert(name, (vr, ty));
        }
        let so = library.map_or_else(
            || dir.join("binaries/linux64").join(format!("{id}.so")),
            Path::to_path_buf,
        );
        let lib = unsafe { libloading::Library::new(&so) }
            .map_err(|e| format!("{}: {e}", so.display()))?;
        let f = unsafe { Functions::load(&lib) }?;
        Ok(Fmu {
            f,
            guid,
            dir: dir.to_path_buf(),
            vars,
            xml,
            _lib: lib,
        })
    }

    /// The value reference of a variable.
    pub fn vr(&self, name: &str) -> u32 {
        self.vars
            .get(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .0
    }

    /// Value references of several variables.
    pub fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.vr(n)).collect()
    }

    /// file:// URI of the resources folder.
    pub fn resource_uri(&self) -> String {
        format!("file://{}/resources", self.dir.display())
    }

    /// A co-simulation instance with the right GUID.
    pub fn instantiate(&self, name: &str, logging: bool) -> Result<Instance<'_>, Box<Log>> {
        self.instantiate_with(name, &self.guid, Some(&self.resource_uri()), 1, logging)
    }

    /// A model-exchange instance with the right GUID.
    pub fn instantiate_me(&self, name: &str, logging: bool) -> Result<Instance<'_>, Box<Log>> {
        self.instantiate_with(name, &self.guid, Some(&self.resource_uri()), 0, logging)
    }

    /// An instance with any arguments; on failure the log of the attempt.
    pub fn instantiate_with(
        &self,
        name: &str,
        guid: &str,
        res: Option<&str>,
        ty: i32,
        logging: bool,
    ) -> Result<Instance<'_>, Box<Log>> {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let cb = Box::new(Callbacks {
            logger: Some(record),
            allocate: None,
            free: None,
            step_finished: None,
            env: &*log as *const Log as *mut c_void,
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = res.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (self.f.instantiate)(
                name.as_ptr(),
                ty,
                guid.as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*cb,
                0,
                logging as c_int,
            )
        };
        if c.is_null() {
            return Err(log);
        }
        Ok(Instance {
            fmu: self,
            c,
            log,
            _cb: cb,
        })
    }
}

/// An instance; freed on drop.
pub struct Instance<'a> {
    /// The FMU.
    pub fmu: &'a Fmu,
    /// fmi2Component.
    pub c: *mut c_void,
    /// Its messages.
    pub log: Box<Log>,
    _cb: Box<Callbacks>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.f.free_instance)(self.c) }
    }
}

// The FMU-state pointers are handed back to the FMU, which checks them (the robustness tests
// pass foreign ones on purpose): calling with any pointer is the FMU's test, not unsafe here.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
impl<'a> Instance<'a> {
    /// setupExperiment, enterInitializationMode.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> i32 {
        let s = unsafe {
            (self.fmu.f.setup_experiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        };
        if s != OK {
            return s;
        }
        unsafe { (self.fmu.f.enter_initialization_mode)(self.c) }
    }

    /// exitInitializationMode.
    pub fn exit_init(&self) -> i32 {
        unsafe { (self.fmu.f.exit_initialization_mode)(self.c) }
    }

    /// Model exchange: fmi2SetTime.
    pub fn set_time(&self, t: f64) -> i32 {
        unsafe { (self.fmu.f.set_time)(self.c, t) }
    }

    /// Model exchange: fmi2SetContinuousStates.
    pub fn set_states(&self, x: &[f64]) -> i32 {
        unsafe { (self.fmu.f.set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }

    /// Model exchange: fmi2GetContinuousStates of n states.
    pub fn states(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s = unsafe { (self.fmu.f.get_continuous_states)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// Model exchange: fmi2GetDerivatives of n states.
    pub fn derivatives(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s = unsafe { (self.fmu.f.get_derivatives)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// Model exchange: fmi2GetEventIndicators, n of them.
    pub fn indicators(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s = unsafe { (self.fmu.f.get_event_indicators)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// Model exchange: fmi2GetNominalsOfContinuousStates of n states.
    pub fn nominals(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s =
            unsafe { (self.fmu.f.get_nominals_of_continuous_states)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// Model exchange: fmi2EnterEventMode.
    pub fn enter_event(&self) -> i32 {
        unsafe { (self.fmu.f.enter_event_mode)(self.c) }
    }

    /// Model exchange: fmi2NewDiscreteStates.
    pub fn new_discrete(&self) -> (i32, EventInfo) {
        let mut e = EventInfo::default();
        let s = unsafe { (self.fmu.f.new_discrete_states)(self.c, &mut e) };
        (s, e)
    }

    /// Model exchange: fmi2EnterContinuousTimeMode.
    pub fn enter_continuous(&self) -> i32 {
        unsafe { (self.fmu.f.enter_continuous_time_mode)(self.c) }
    }

    /// Model exchange: fmi2CompletedIntegratorStep: (status, enterEventMode, terminate).
    pub fn completed_step(&self) -> (i32, bool, bool) {
        let (mut e, mut t) = (7, 7);
        let s = unsafe { (self.fmu.f.completed_integrator_step)(self.c, 1, &mut e, &mut t) };
        (s, e != 0, t != 0)
    }

    /// Model exchange: setup, initialisation, the event iteration, into Continuous-Time Mode.
    pub fn init_me(&self, start: f64) -> i32 {
        for s in [
            self.init(start),
            self.new_discrete().0,
            self.enter_continuous(),
        ] {
            if s != OK {
                return s;
            }
        }
        OK
    }

    /// setup + exit: ready to step at `start`.
    pub fn init(&self, start: f64) -> i32 {
        let s = self.setup(start, None);
        if s != OK {
            return s;
        }
        self.exit_init()
    }

    /// fmi2SetReal of named variables.
    pub fn set_real(&self, names: &[&str], values: &[f64]) -> i32 {
        assert_eq!(names.len(), values.len());
        let vr = self.fmu.vrs(names);
        unsafe { (self.fmu.f.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// fmi2SetInteger of named variables.
    pub fn set_integer(&self, names: &[&str], values: &[i32]) -> i32 {
        let vr = self.fmu.vrs(names);
        unsafe { (self.fmu.f.set_integer)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// fmi2GetReal of named variables.
    pub fn get_real(&self, names: &[&str]) -> (i32, Vec<f64>) {
        let vr = self.fmu.vrs(names);
        let mut v = vec![f64::NAN; vr.len()];
        let s = unsafe { (self.fmu.f.get_real)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    /// get_real that must succeed.
    pub fn reals(&self, names: &[&str]) -> Vec<f64> {
        let (s, v) = self.get_real(names);
        assert_eq!(s, OK, "fmi2GetReal {names:?}: {:?}", self.messages());
        v
    }

    /// fmi2GetBoolean of named variables.
    pub fn get_boolean(&self, names: &[&str]) -> (i32, Vec<bool>) {
        let vr = self.fmu.vrs(names);
        let mut v = vec![0; vr.len()];
        let s = unsafe { (self.fmu.f.get_boolean)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2GetInteger of named variables.
    pub fn get_integer(&self, names: &[&str]) -> (i32, Vec<i32>) {
        let vr = self.fmu.vrs(names);
        let mut v = vec![0; vr.len()];
        let s = unsafe { (self.fmu.f.get_integer)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    /// fmi2SetRealInputDerivatives: the first derivatives of named inputs.
    pub fn set_input_derivatives(&self, names: &[&str], values: &[f64]) -> i32 {
        let vr = self.fmu.vrs(names);
        let order = vec![1; vr.len()];
        unsafe {
            (self.fmu.f.set_real_input_derivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                values.as_ptr(),
            )
        }
    }

    /// fmi2GetRealOutputDerivatives: the first derivatives of named outputs.
    pub fn output_derivatives(&self, names: &[&str]) -> (i32, Vec<f64>) {
        let vr = self.fmu.vrs(names);
        let order = vec![1; vr.len()];
        let mut v = vec![f64::NAN; vr.len()];
        let s = unsafe {
            (self.fmu.f.get_real_output_derivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                v.as_mut_ptr(),
            )
        };
        (s, v)
    }

    /// fmi2GetDirectionalDerivative: the unknowns' change for the change `dv` of the knowns.
    pub fn directional(&self, unknowns: &[&str], knowns: &[&str], dv: &[f64]) -> (i32, Vec<f64>) {
        let u = self.fmu.vrs(unknowns);
        let k = self.fmu.vrs(knowns);
        let mut out = vec![f64::NAN; u.len()];
        let s = unsafe {
            (self.fmu.f.get_directional_derivative)(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                dv.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }

    /// fmi2DoStep from `t` by `h` (noSetFMUStatePriorToCurrentPoint = fmi2True).
    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        unsafe { (self.fmu.f.do_step)(self.c, t, h, 1) }
    }

    /// fmi2Reset.
    pub fn reset(&self) -> i32 {
        unsafe { (self.fmu.f.reset)(self.c) }
    }

    /// fmi2Terminate.
    pub fn terminate(&self) -> i32 {
        unsafe { (self.fmu.f.terminate)(self.c) }
    }

    /// fmi2GetFMUstate into a new state: (status, state).
    pub fn get_state(&self) -> (i32, *mut c_void) {
        let mut s: *mut c_void = std::ptr::null_mut();
        let st = unsafe { (self.fmu.f.get_fmu_state)(self.c, &mut s) };
        (st, s)
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&self, s: *mut c_void) -> i32 {
        unsafe { (self.fmu.f.set_fmu_state)(self.c, s) }
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&self, mut s: *mut c_void) -> i32 {
        unsafe { (self.fmu.f.free_fmu_state)(self.c, &mut s) }
    }

    /// Serializes a state into bytes.
    pub fn serialize(&self, s: *mut c_void) -> Result<Vec<u8>, i32> {
        let mut n = 0usize;
        let st = unsafe { (self.fmu.f.serialized_fmu_state_size)(self.c, s, &mut n) };
        if st != OK {
            return Err(st);
        }
        let mut buf = vec![0u8; n];
        let st = unsafe { (self.fmu.f.serialize_fmu_state)(self.c, s, buf.as_mut_ptr(), n) };
        if st != OK {
            return Err(st);
        }
        Ok(buf)
    }

    /// Deserializes bytes into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (i32, *mut c_void) {
        let mut s: *mut c_void = std::ptr::null_mut();
        let st = unsafe {
            (self.fmu.f.deserialize_fmu_state)(self.c, bytes.as_ptr(), bytes.len(), &mut s)
        };
        (st, s)
    }

    /// Everything logged so far.
    pub fn messages(&self) -> Vec<(i32, String, String)> {
        self.log.lock().unwrap().clone()
    }

    /// The text of the last message.
    pub fn last_message(&self) -> String {
        last_message(&self.log)
    }
}

/// A variable as modelDescription.xml declares it.
#[derive(Clone, Debug)]
pub struct Declared {
    /// The name attribute.
    pub name: String,
    /// The valueReference attribute.
    pub vr: u32,
    /// Real, Integer, Boolean (or another element name).
    pub ty: String,
    /// The causality attribute (its default, local, where there is none).
    pub causality: String,
    /// The variability attribute (its default, continuous, where there is none).
    pub variability: String,
    /// The start value as written, if any.
    pub start: Option<String>,
    /// An Integer's declared minimum, if any.
    pub min: Option<i64>,
    /// An Integer's declared maximum, if any.
    pub max: Option<i64>,
}

impl Declared {
    /// The start value as a number (Booleans as 0/1), if any.
    pub fn start_value(&self) -> Option<f64> {
        let s = self.start.as_deref()?;
        match s {
            "true" => Some(1.0),
            "false" => Some(0.0),
            _ => s.parse().ok(),
        }
    }
}

impl Fmu {
    /// Every ScalarVariable of the description, in its order.
    pub fn declared(&self) -> Vec<Declared> {
        self.xml
            .split("<ScalarVariable")
            .skip(1)
            .map(|chunk| {
                let chunk = &chunk[..chunk.find("</ScalarVariable>").unwrap_or(chunk.len())];
                let ty = ["Real", "Integer", "Boolean", "Enumeration", "String"]
                    .iter()
                    .find(|t| chunk.contains(&format!("<{t}")))
                    .expect("variable without type")
                    .to_string();
                let elem = &chunk[chunk.find(&format!("<{ty}")).unwrap()..];
                let num = |a: &str| attr(elem, a).map(|v| v.parse().expect("an integer"));
                Declared {
                    name: attr(chunk, "name").expect("name"),
                    vr: attr(chunk, "valueReference")
                        .expect("valueReference")
                        .parse()
                        .expect("a number"),
                    causality: attr(chunk, "causality").unwrap_or_else(|| "local".into()),
                    variability: attr(chunk, "variability").unwrap_or_else(|| "continuous".into()),
                    start: attr(elem, "start"),
                    min: num("min"),
                    max: num("max"),
                    ty,
                }
            })
            .collect()
    }
}
