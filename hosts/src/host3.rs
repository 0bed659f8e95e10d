//! A minimal native FMI 3.0 importer for the tests (and fmu_build's load check): loads an
//! unpacked FMU's library with libloading, reads the description's variables, and calls the
//! exports by name with their C signatures. Log messages are recorded per instance.

use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// fmi3OK.
pub const OK: i32 = 0;
/// fmi3Warning.
pub const WARNING: i32 = 1;
/// fmi3Discard.
pub const DISCARD: i32 = 2;
/// fmi3Error.
pub const ERROR: i32 = 3;
/// fmi3Fatal.
pub const FATAL: i32 = 4;

/// The recorded messages of an instance: (status, category, message).
pub type Log = Mutex<Vec<(i32, String, String)>>;

/// fmi3LogMessageCallback that records into the Log behind the environment pointer.
///
/// # Safety
///
/// `env` points to a live [`Log`]; `cat` and `msg` are null or NUL-terminated strings.
pub unsafe extern "C" fn record(
    env: *mut c_void,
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
    log.lock().unwrap().push((status, s(cat), s(msg)));
}

type LogCb = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// A loaded FMI 3.0 FMU.
pub struct Fmu3 {
    lib: libloading::Library,
    /// The instantiation token of the description.
    pub token: String,
    /// The unpacked FMU.
    pub dir: PathBuf,
    /// name -> (value reference, type element: Float64, Int32, Enumeration, Boolean, ...).
    pub vars: HashMap<String, (u32, String)>,
    /// The description.
    pub xml: String,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

impl Fmu3 {
    /// Loads `binaries/x86_64-linux/<id>.so` of an unpacked FMU (or another build of it).
    pub fn load_with(dir: &Path, library: Option<&Path>) -> Result<Fmu3, String> {
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml"))
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let root = xml
            .find("<fmiModelDescription")
            .ok_or("no fmiModelDescription")?;
        let token = attr(&xml[root..], "instantiationToken").ok_or("no instantiationToken")?;
        let cs = xml.find("<CoSimulation").ok_or("no CoSimulation")?;
        let id = attr(&xml[cs..], "modelIdentifier").ok_or("no modelIdentifier")?;
        let mut vars = HashMap::new();
        let mv = xml.find("<ModelVariables").ok_or("no ModelVariables")?;
        let end = xml
            .find("</ModelVariables>")
            .ok_or("no ModelVariables end")?;
        for chunk in xml[mv..end].split('<').skip(1) {
            let ty = chunk.split([' ', '>', '/']).next().unwrap_or("");
            if ty.is_empty() || ty.starts_with('/') || ty == "ModelVariables" || ty == "Dimension" {
                continue;
            }
            if let (Some(name), Some(vr)) = (attr(chunk, "name"), attr(chunk, "valueReference")) {
                let vr: u32 = vr.parse().map_err(|e| format!("{e}"))?;
                vars.insert(name, (vr, ty.to_string()));
            }
        }
        let so = library.map_or_else(
            || dir.join("binaries/x86_64-linux").join(format!("{id}.so")),
            Path::to_path_buf,
        );
        let lib = unsafe { libloading::Library::new(&so) }
            .map_err(|e| format!("{}: {e}", so.display()))?;
        Ok(Fmu3 {
            lib,
            token,
            dir: dir.to_path_buf(),
            vars,
            xml,
        })
    }

    /// Loads an unpacked FMU.
    pub fn load(dir: &Path) -> Result<Fmu3, String> {
        Self::load_with(dir, None)
    }

    /// An export by name, as the function type T.
    pub fn sym<T: Copy>(&self, name: &str) -> T {
        unsafe {
            *self
                .lib
                .get::<T>(name.as_bytes())
                .unwrap_or_else(|e| panic!("{name}: {e}"))
        }
    }

    /// Whether the library exports `name`.
    pub fn has(&self, name: &str) -> bool {
        unsafe { self.lib.get::<*const c_void>(name.as_bytes()).is_ok() }
    }

    /// The value reference of a variable.
    pub fn vr(&self, name: &str) -> u32 {
        self.vars
            .get(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .0
    }

    /// A co-simulation instance (eventModeUsed, earlyReturnAllowed as given).
    pub fn cs(
        &self,
        name: &str,
        event_mode: bool,
        early_return: bool,
    ) -> Result<Inst3<'_>, Box<Log>> {
        self.cs_with(name, &self.token.clone(), event_mode, early_return)
    }

    /// A co-simulation instance with any token.
    pub fn cs_with(
        &self,
        name: &str,
        token: &str,
        event_mode: bool,
        early_return: bool,
    ) -> Result<Inst3<'_>, Box<Log>> {
        type F = unsafe extern "C" fn(
            *const c_char,
            *const c_char,
            *const c_char,
            u8,
            u8,
            u8,
            u8,
            *const u32,
            usize,
            *mut c_void,
            Option<LogCb>,
            *mut c_void,
        ) -> *mut c_void;
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let (n, t, r) = (
            CString::new(name).unwrap(),
            CString::new(token).unwrap(),
            CString::new(format!("{}/resources/", self.dir.display())).unwrap(),
        );
        let f: F = self.sym("fmi3InstantiateCoSimulation");
        let c = unsafe {
            f(
                n.as_ptr(),
                t.as_ptr(),
                r.as_ptr(),
                0,
                1,
                event_mode as u8,
                early_return as u8,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(record),
                std::ptr::null_mut(),
            )
        };
        if c.is_null() {
            return Err(log);
        }
        Ok(Inst3 { fmu: self, c, log })
    }

    /// A model-exchange instance.
    pub fn me(&self, name: &str) -> Result<Inst3<'_>, Box<Log>> {
        type F = unsafe extern "C" fn(
            *const c_char,
            *const c_char,
            *const c_char,
            u8,
            u8,
            *mut c_void,
            Option<LogCb>,
        ) -> *mut c_void;
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let (n, t) = (
            CString::new(name).unwrap(),
            CString::new(self.token.clone()).unwrap(),
        );
        let f: F = self.sym("fmi3InstantiateModelExchange");
        let c = unsafe {
            f(
                n.as_ptr(),
                t.as_ptr(),
                std::ptr::null(),
                0,
                1,
                &*log as *const Log as *mut c_void,
                Some(record),
            )
        };
        if c.is_null() {
            return Err(log);
        }
        Ok(Inst3 { fmu: self, c, log })
    }
}

/// An instance; freed on drop.
pub struct Inst3<'a> {
    /// The FMU.
    pub fmu: &'a Fmu3,
    /// fmi3Instance.
    pub c: *mut c_void,
    /// Its messages.
    pub log: Box<Log>,
}

type Unary = unsafe extern "C" fn(*mut c_void) -> c_int;
type GetF = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> c_int;
type SetF = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const f64, usize) -> c_int;
type GetI64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut i64, usize) -> c_int;
type SetI64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i64, usize) -> c_int;

// The FMU-state pointers are handed back to the FMU, which checks them (the robustness tests
// pass foreign ones on purpose): calling with any pointer is the FMU's test, not unsafe here.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
impl Inst3<'_> {
    /// A call of one of the functions that take only the instance.
    pub fn unary(&self, name: &str) -> i32 {
        let f: Unary = self.fmu.sym(name);
        unsafe { f(self.c) }
    }

    /// fmi3EnterInitializationMode (no stop time) and fmi3ExitInitializationMode.
    pub fn init(&self, start: f64) -> i32 {
        let f: unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> c_int =
            self.fmu.sym("fmi3EnterInitializationMode");
        let s = unsafe { f(self.c, 0, 0.0, start, 0, 0.0) };
        if s != OK {
            return s;
        }
        self.unary("fmi3ExitInitializationMode")
    }

    /// fmi3GetFloat64 of named variables.
    pub fn get(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![0.0; vrs.len()];
        let f: GetF = self.fmu.sym("fmi3GetFloat64");
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        assert_eq!(s, OK, "fmi3GetFloat64 {names:?}: {:?}", self.messages());
        out
    }

    /// fmi3SetFloat64 of named variables; the status.
    pub fn set(&self, values: &[(&str, f64)]) -> i32 {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<f64> = values.iter().map(|x| x.1).collect();
        let f: SetF = self.fmu.sym("fmi3SetFloat64");
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }

    /// fmi3GetInt64 of named variables (the Enumerations).
    pub fn get_enum(&self, names: &[&str]) -> (i32, Vec<i64>) {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![0; vrs.len()];
        let f: GetI64 = self.fmu.sym("fmi3GetInt64");
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        (s, out)
    }

    /// fmi3SetInt64 of named variables; the status.
    pub fn set_enum(&self, values: &[(&str, i64)]) -> i32 {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<i64> = values.iter().map(|x| x.1).collect();
        let f: SetI64 = self.fmu.sym("fmi3SetInt64");
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }

    /// fmi3DoStep: (status, eventHandlingNeeded, earlyReturn, lastSuccessfulTime).
    pub fn step(&self, t: f64, h: f64) -> (i32, bool, bool, f64) {
        let f: unsafe extern "C" fn(
            *mut c_void,
            f64,
            f64,
            u8,
            *mut u8,
            *mut u8,
            *mut u8,
            *mut f64,
        ) -> c_int = self.fmu.sym("fmi3DoStep");
        let (mut ev, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe { f(self.c, t, h, 0, &mut ev, &mut term, &mut early, &mut last) };
        assert_eq!(term, 0, "terminateSimulation");
        (s, ev != 0, early != 0, last)
    }

    /// fmi3UpdateDiscreteStates: (status, valuesOfContinuousStatesChanged, nextEventTime).
    pub fn update(&self) -> (i32, bool, Option<f64>) {
        let f: unsafe extern "C" fn(
            *mut c_void,
            *mut u8,
            *mut u8,
            *mut u8,
            *mut u8,
            *mut u8,
            *mut f64,
        ) -> c_int = self.fmu.sym("fmi3UpdateDiscreteStates");
        let (mut a, mut b, mut c, mut d, mut e, mut t) = (0u8, 0u8, 0u8, 0u8, 0u8, 0.0);
        let s = unsafe { f(self.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut t) };
        (s, d != 0, (e != 0).then_some(t))
    }

    /// An array call (fmi3GetContinuousStates and the others with (instance, double[], n)).
    pub fn array(&self, name: &str, n: usize) -> (i32, Vec<f64>) {
        let f: unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int = self.fmu.sym(name);
        let mut out = vec![0.0; n];
        let s = unsafe { f(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }

    /// fmi3SetContinuousStates.
    pub fn set_states(&self, x: &[f64]) -> i32 {
        let f: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> c_int =
            self.fmu.sym("fmi3SetContinuousStates");
        unsafe { f(self.c, x.as_ptr(), x.len()) }
    }

    /// fmi3SetTime.
    pub fn set_time(&self, t: f64) -> i32 {
        let f: unsafe extern "C" fn(*mut c_void, f64) -> c_int = self.fmu.sym("fmi3SetTime");
        unsafe { f(self.c, t) }
    }

    /// fmi3GetFMUState.
    pub fn save(&self) -> *mut c_void {
        let f: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int =
            self.fmu.sym("fmi3GetFMUState");
        let mut s = std::ptr::null_mut();
        assert_eq!(unsafe { f(self.c, &mut s) }, OK);
        s
    }

    /// fmi3SetFMUState.
    pub fn restore(&self, s: *mut c_void) -> i32 {
        let f: unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int =
            self.fmu.sym("fmi3SetFMUState");
        unsafe { f(self.c, s) }
    }

    /// fmi3SerializedFMUStateSize and fmi3SerializeFMUState.
    pub fn serialize(&self, s: *mut c_void) -> Vec<u8> {
        let size: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int =
            self.fmu.sym("fmi3SerializedFMUStateSize");
        let ser: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut u8, usize) -> c_int =
            self.fmu.sym("fmi3SerializeFMUState");
        let mut n = 0;
        assert_eq!(unsafe { size(self.c, s, &mut n) }, OK);
        let mut buf = vec![0u8; n];
        assert_eq!(unsafe { ser(self.c, s, buf.as_mut_ptr(), n) }, OK);
        buf
    }

    /// fmi3DeserializeFMUState: (status, state).
    pub fn deserialize(&self, buf: &[u8]) -> (i32, *mut c_void) {
        let f: unsafe extern "C" fn(*mut c_void, *const u8, usize, *mut *mut c_void) -> c_int =
            self.fmu.sym("fmi3DeserializeFMUState");
        let mut s = std::ptr::null_mut();
        let st = unsafe { f(self.c, buf.as_ptr(), buf.len(), &mut s) };
        (st, s)
    }

    /// The recorded messages.
    pub fn messages(&self) -> Vec<String> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.2.clone())
            .collect()
    }

    /// The last error message (status >= Error).
    pub fn last_error(&self) -> String {
        self.log
            .lock()
            .unwrap()
            .iter()
            .rev()
            .find(|m| m.0 >= ERROR)
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }
}

impl Drop for Inst3<'_> {
    fn drop(&mut self) {
        let f: unsafe extern "C" fn(*mut c_void) = self.fmu.sym("fmi3FreeInstance");
        unsafe { f(self.c) };
    }
}

/// The unpacked FMI 3.0 FMU of model `id` (MarsRover, Terrain): `target/fmu/<id>-fmi3` beside
/// the FMI 2.0 one (MARS_ROVER_FMU_DIR moves both).
pub fn default_dir3(id: &str) -> PathBuf {
    let fmu2 = match std::env::var("MARS_ROVER_FMU_DIR") {
        Ok(d) => PathBuf::from(d),
        Err(_) => crate::repository().join("target/fmu/MarsRover"),
    };
    fmu2.with_file_name(format!("{id}-fmi3"))
}
