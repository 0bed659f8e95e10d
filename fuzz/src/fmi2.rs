//! One FMI 2.0 instance of a model, co-simulation or model exchange, called through the
//! boundary functions of `mars_rover::fmi2::ffi` with C pointers, as a master calls the
//! exports (the model-exchange calls are in `exchange.rs`).

#![allow(clippy::missing_safety_doc)]

use crate::fsm::{Call, Description, Kind, Ty, S};
use crate::host::{record, Callbacks, Log};
use crate::instance::{Instance, StateNames};
use crate::Fmu;
use mars_rover::fmi2::ffi::{self as f, fmi2CallbackFunctions};
use std::borrow::Cow;
use std::ffi::{c_char, c_void, CStr, CString};
use std::marker::PhantomData;
use std::sync::Mutex;

/// What fmi2Instantiate gets as its callbacks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Callback {
    /// A logger that records into the instance's log.
    Logger,
    /// A struct without a logger.
    NoLogger,
    /// A NULL pointer.
    Null,
}

/// The arguments of fmi2Instantiate.
pub struct Args<'a> {
    pub name: Option<&'a CStr>,
    pub fmu_type: i32,
    pub guid: Option<&'a CStr>,
    pub resources: Option<&'a CStr>,
    pub callbacks: Callback,
    pub logging: bool,
}

/// A live instance; freed (with every FMU state it still holds) on drop.
pub struct Component<M: Fmu> {
    pub c: *mut c_void,
    /// The interface it was made for.
    pub kind: Kind,
    pub log: Box<Log>,
    _cb: Box<Callbacks>,
    _m: PhantomData<M>,
}

/// The callback struct for a log; it must outlive the instance.
fn callbacks(log: &Log, kind: Callback) -> Box<Callbacks> {
    Box::new(Callbacks {
        logger: (kind == Callback::Logger).then_some(record as _),
        allocate: None,
        free: None,
        step_finished: None,
        env: log as *const Log as *mut c_void,
    })
}

impl<M: Fmu> Component<M> {
    /// fmi2Instantiate with any arguments: the instance, or None and the log of the attempt.
    pub fn instantiate(a: &Args) -> Result<Self, Box<Log>> {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let cb = callbacks(&log, a.callbacks);
        let functions = if a.callbacks == Callback::Null {
            std::ptr::null()
        } else {
            &*cb as *const Callbacks as *const fmi2CallbackFunctions
        };
        let p = |s: Option<&CStr>| s.map_or(std::ptr::null(), CStr::as_ptr);
        let c = unsafe {
            f::instantiate::<M>(
                p(a.name),
                a.fmu_type,
                p(a.guid),
                p(a.resources),
                functions,
                0,
                a.logging as i32,
            )
        };
        if c.is_null() {
            return Err(log);
        }
        let kind = match a.fmu_type {
            0 => Kind::ModelExchange,
            _ => Kind::CoSimulation,
        };
        Ok(Component {
            c,
            kind,
            log,
            _cb: cb,
            _m: PhantomData,
        })
    }

    /// An instance of interface `kind` with the right GUID and a resource location.
    pub fn new(name: &str, kind: Kind) -> Self {
        let name = CString::new(name).unwrap();
        let guid = CString::new(M::description().guid.as_str()).unwrap();
        Self::instantiate(&Args {
            name: Some(&name),
            fmu_type: kind.fmi_type(),
            guid: Some(&guid),
            resources: Some(c"file:///tmp/resources"),
            callbacks: Callback::Logger,
            logging: false,
        })
        .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {:?}", log.lock().unwrap()))
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> i32 {
        unsafe {
            f::setup_experiment::<M>(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> i32 {
        unsafe { f::enter_initialization_mode::<M>(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        crate::instance::warning_as_ok(unsafe { f::do_step::<M>(self.c, t, h, 1) })
    }
    pub fn get_real(&self, vr: &[u32], out: &mut [f64]) -> i32 {
        unsafe { f::get_real::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }
    pub fn get_integer(&self, vr: &[u32], out: &mut [i32]) -> i32 {
        unsafe { f::get_integer::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }
    pub fn get_boolean(&self, vr: &[u32], out: &mut [i32]) -> i32 {
        unsafe { f::get_boolean::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> i32 {
        unsafe { f::set_real::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> i32 {
        unsafe { f::set_integer::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_boolean(&self, vr: &[u32], v: &[i32]) -> i32 {
        unsafe { f::set_boolean::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn real_status(&self, kind: i32) -> (i32, f64) {
        let mut v = f64::NAN;
        let s = unsafe { f::get_real_status::<M>(self.c, kind, &mut v) };
        (s, v)
    }

    /// Every variable's value (floats, integers and booleans by bits) with the status of each
    /// read, where the state allows reads, and in model exchange the states, derivatives, event
    /// indicators and nominals it allows: what an instance shows a master.
    pub fn observe(&self, s: S) -> Vec<u64> {
        self.observe_where(|c| s.allows(self.kind, c))
    }

    /// [`Self::observe`] with the reads that `allowed` lets through.
    pub fn observe_where(&self, allowed: impl Fn(Call) -> bool) -> Vec<u64> {
        let mut out = self.observe_exchange(&allowed);
        if !allowed(Call::Get) {
            return out;
        }
        let slots = slots_of::<M>();
        let (r, i, b) = &*slots;
        let mut vr = vec![0.0; r.len()];
        out.push(self.get_real(r, &mut vr) as u64);
        out.extend(crate::bits(&vr));
        let mut vi = vec![0; i.len()];
        out.push(self.get_integer(i, &mut vi) as u64);
        out.extend(vi.iter().map(|&x| x as u64));
        let mut vb = vec![0; b.len()];
        out.push(self.get_boolean(b, &mut vb) as u64);
        out.extend(vb.iter().map(|&x| x as u64));
        if allowed(Call::Status) {
            let (st, t) = self.real_status(2);
            out.push(st as u64);
            out.push(t.to_bits());
        }
        out
    }
}

impl<M: Fmu> Instance for Component<M> {
    type Iface = Kind;
    const STATE: StateNames = StateNames {
        get: "fmi2GetFMUstate",
        set: "fmi2SetFMUstate",
        free: "fmi2FreeFMUstate",
        size: "fmi2Serialize",
        serialize: "fmi2SerializeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
        family: "FMUstate",
    };
    const PREFIX: &'static str = "fmi2";
    type Model = M;

    fn component(&self) -> *mut c_void {
        self.c
    }
    fn make(name: &str, kind: Kind) -> Self {
        Self::new(name, kind)
    }
    fn iface(&self) -> Kind {
        self.kind
    }
    fn log(&self) -> &Log {
        &self.log
    }
    fn description() -> &'static Description {
        M::description()
    }
    fn set_item(&self, vr: u32, item: i64) -> i32 {
        self.set_integer(&[vr], &[item as i32])
    }
    fn inputs() -> Cow<'static, [u32]> {
        Cow::Owned(inputs(M::description()))
    }
    fn set_floats(&self, vr: &[u32], v: &[f64]) -> i32 {
        self.set_real(vr, v)
    }
    fn set_debug_logging(&self, on: bool, cats: &[*const c_char]) -> i32 {
        unsafe { f::set_debug_logging::<M>(self.c, on as i32, cats.len(), cats.as_ptr()) }
    }
}

impl<M: Fmu> Drop for Component<M> {
    fn drop(&mut self) {
        unsafe { f::free_instance::<M>(self.c) }
    }
}

/// The value references of the Real, Integer (with Enumeration) and Boolean variables.
pub fn slots(d: &Description) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let of = |k| d.of_slot(k).iter().map(|v| v.vr).collect();
    (of(0), of(1), of(2))
}

/// [`slots`] of the model's description, computed once per thread and model.
fn slots_of<M: Fmu>() -> std::rc::Rc<(Vec<u32>, Vec<u32>, Vec<u32>)> {
    use std::any::TypeId;
    use std::cell::RefCell;
    use std::rc::Rc;
    type Slots = Rc<(Vec<u32>, Vec<u32>, Vec<u32>)>;
    thread_local! {
        static CACHE: RefCell<Vec<(TypeId, Slots)>> = const { RefCell::new(Vec::new()) };
    }
    CACHE.with(|c| {
        let mut c = c.borrow_mut();
        if let Some(e) = c.iter().find(|e| e.0 == TypeId::of::<M>()) {
            return e.1.clone();
        }
        let s = Rc::new(slots(M::description()));
        c.push((TypeId::of::<M>(), s.clone()));
        s
    })
}

/// The value references of the Real inputs.
pub fn inputs(d: &Description) -> Vec<u32> {
    d.vars
        .iter()
        .filter(|v| v.causality == "input" && v.ty == Ty::Real)
        .map(|v| v.vr)
        .collect()
}
