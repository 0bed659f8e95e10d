//! One FMI 3.0 instance of a model, co-simulation (with or without Event Mode) or model
//! exchange, called through the bodies of the exports (`mars_rover::fmi3::ffi` and the shared
//! `mars_rover::fmi::boundary`) with C pointers, as an importer calls the exports.

#![allow(clippy::missing_safety_doc)]

use crate::exchange::Array;
use crate::fsm::{Call3, Description, Iface, Kind, Ty, S};
use crate::host3::{record, Log};
use crate::instance::{Instance, Integrator, StateNames};
use crate::Fmu;
use mars_rover::fmi::boundary as b;
use mars_rover::fmi3::ffi as f;
use std::borrow::Cow;
use std::ffi::{c_char, c_void, CStr, CString};
use std::marker::PhantomData;
use std::sync::Mutex;

/// The arguments of fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange.
pub struct Args<'a> {
    pub name: Option<&'a CStr>,
    pub token: Option<&'a CStr>,
    pub resources: Option<&'a CStr>,
    /// The interface (co-simulation with its eventModeUsed, or model exchange).
    pub iface: Iface,
    /// earlyReturnAllowed (co-simulation).
    pub early_return: bool,
    /// nRequiredIntermediateVariables (co-simulation; the FMU provides none).
    pub required: usize,
    /// logMessage given (else NULL: the instance cannot report anything).
    pub logger: bool,
    pub logging: bool,
}

/// A live instance; freed (with every FMU state it still holds) on drop.
pub struct Component<M: Fmu> {
    pub c: *mut c_void,
    /// The interface it was made for.
    pub iface: Iface,
    /// Whether it was given a logMessage callback (else its refusals say nothing).
    pub logger: bool,
    pub log: Box<Log>,
    _m: PhantomData<M>,
}

/// The value references by the getter that serves them: Float64 (with `time`), Int32,
/// Int64 (the Enumerations), Boolean.
pub struct Slots {
    pub float64: Vec<u32>,
    pub int32: Vec<u32>,
    pub int64: Vec<u32>,
    pub boolean: Vec<u32>,
    /// The Float64 inputs.
    pub inputs: Vec<u32>,
    /// The continuous states' value references (nx of them) and the number of event
    /// indicators.
    pub states: Vec<u32>,
    pub indicators: usize,
}

/// The getter type of a variable: 0 Float64, 1 Int32, 2 Int64 (Enumeration), 3 Boolean, 4 for
/// a type the model has none of.
pub fn own_type(t: &Ty) -> usize {
    match t {
        Ty::Real => 0,
        Ty::Integer => 1,
        Ty::Enumeration(_) => 2,
        Ty::Boolean => 3,
        Ty::String => 4,
    }
}

fn make_slots(d: &Description) -> Slots {
    let of = |t: usize| {
        d.vars
            .iter()
            .filter(|v| own_type(&v.ty) == t)
            .map(|v| v.vr)
            .collect()
    };
    Slots {
        float64: of(0),
        int32: of(1),
        int64: of(2),
        boolean: of(3),
        inputs: d
            .vars
            .iter()
            .filter(|v| v.causality == "input" && v.ty == Ty::Real)
            .map(|v| v.vr)
            .collect(),
        states: d.states().iter().map(|v| v.vr).collect(),
        indicators: d.event_indicators,
    }
}

/// [`Slots`] of the model's FMI 3.0 description, computed once per model.
pub fn slots<M: Fmu>() -> &'static Slots {
    crate::per_model::<M, _>(|| make_slots(M::description3()))
}

/// The reference's call of a model-exchange array read.
pub fn array_call(a: Array) -> Call3 {
    match a {
        Array::Nominals => Call3::GetNominals,
        _ => Call3::GetStates,
    }
}

/// The FMI 3.0 name of a model-exchange array read.
pub fn array_name(a: Array) -> &'static str {
    match a {
        Array::States => "fmi3GetContinuousStates",
        Array::Indicators => "fmi3GetEventIndicators",
        Array::Derivatives => "fmi3GetContinuousStateDerivatives",
        Array::Nominals => "fmi3GetNominalsOfContinuousStates",
    }
}

/// The length a model declares of an array in its FMI 3.0 description (nx or ni).
pub fn array_len<M: Fmu>(a: Array) -> usize {
    let s = slots::<M>();
    if a == Array::Indicators {
        s.indicators
    } else {
        s.states.len()
    }
}

/// What fmi3DoStep answered: (status, eventHandlingNeeded, terminateSimulation, earlyReturn,
/// lastSuccessfulTime).
pub type StepAnswer = (i32, u8, u8, u8, f64);

impl<M: Fmu> Component<M> {
    /// fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange with any arguments: the
    /// instance, or the log of the attempt.
    pub fn instantiate(a: &Args) -> Result<Self, Box<Log>> {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let p = |s: Option<&CStr>| s.map_or(std::ptr::null(), CStr::as_ptr);
        let env = &*log as *const Log as *mut c_void;
        let cb = a.logger.then_some(record as b::Fmi3Logger);
        let required = [0u32; 4];
        let c = unsafe {
            match a.iface {
                Iface::ModelExchange => f::instantiate_model_exchange::<M>(
                    p(a.name),
                    p(a.token),
                    p(a.resources),
                    0,
                    a.logging as u8,
                    env,
                    cb,
                ),
                Iface::CoSimulation { event_mode } => f::instantiate_co_simulation::<M>(
                    p(a.name),
                    p(a.token),
                    p(a.resources),
                    0,
                    a.logging as u8,
                    event_mode as u8,
                    a.early_return as u8,
                    required.as_ptr(),
                    a.required,
                    env,
                    cb,
                    None,
                ),
            }
        };
        if c.is_null() {
            return Err(log);
        }
        Ok(Component {
            c,
            iface: a.iface,
            logger: a.logger,
            log,
            _m: PhantomData,
        })
    }

    /// An instance of interface `iface` with the right token, a resource path and a logger
    /// (early return allowed exactly where Event Mode is used).
    pub fn new(name: &str, iface: Iface) -> Self {
        let name = CString::new(name).unwrap();
        let token = CString::new(M::description3().guid.as_str()).unwrap();
        Self::instantiate(&Args {
            name: Some(&name),
            token: Some(&token),
            resources: Some(c"/tmp/resources/"),
            iface,
            early_return: iface == Iface::CoSimulation { event_mode: true },
            required: 0,
            logger: true,
            logging: false,
        })
        .unwrap_or_else(|log| panic!("fmi3 instantiation failed: {:?}", log.lock().unwrap()))
    }

    /// The interface in FMI 2.0's terms (the kind of its FMU states).
    pub fn kind(&self) -> Kind {
        match self.iface {
            Iface::ModelExchange => Kind::ModelExchange,
            Iface::CoSimulation { .. } => Kind::CoSimulation,
        }
    }

    /// fmi3EnterInitializationMode from `start` (with a stop time, if given).
    pub fn enter(&self, start: f64, stop: Option<f64>) -> i32 {
        unsafe {
            f::enter_initialization_mode::<M>(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as u8,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_step(&self) -> i32 {
        unsafe { f::enter_step_mode::<M>(self.c) }
    }
    /// fmi3UpdateDiscreteStates: (status, the five flags, nextEventTime); NULL out-pointers
    /// when `null`.
    pub fn update(&self, null: bool) -> (i32, [u8; 5], f64) {
        let mut o = [9u8; 5];
        let mut t = f64::NAN;
        let [a, bb, c, d, e] = &mut o;
        let s = unsafe {
            if null {
                f::update_discrete_states::<M>(self.c, a, std::ptr::null_mut(), c, d, e, &mut t)
            } else {
                f::update_discrete_states::<M>(self.c, a, bb, c, d, e, &mut t)
            }
        };
        (crate::instance::warning_as_ok(s), o, t)
    }
    /// fmi3DoStep (NULL out-pointers when `null`).
    pub fn do_step(&self, t: f64, h: f64, null: bool) -> StepAnswer {
        let (mut ev, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe {
            if null {
                f::do_step::<M>(
                    self.c,
                    t,
                    h,
                    0,
                    &mut ev,
                    &mut term,
                    std::ptr::null_mut(),
                    &mut last,
                )
            } else {
                f::do_step::<M>(self.c, t, h, 0, &mut ev, &mut term, &mut early, &mut last)
            }
        };
        (crate::instance::warning_as_ok(s), ev, term, early, last)
    }
    pub fn get_f64(&self, vr: &[u32], out: &mut [f64]) -> i32 {
        unsafe { f::get_float64::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()) }
    }
    pub fn set_f64(&self, vr: &[u32], v: &[f64]) -> i32 {
        unsafe { f::set_float64::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) }
    }
    pub fn get_i32(&self, vr: &[u32], out: &mut [i32]) -> i32 {
        unsafe { f::get_int32::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()) }
    }
    pub fn get_i64(&self, vr: &[u32], out: &mut [i64]) -> i32 {
        unsafe { f::get_int64::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()) }
    }
    pub fn set_i64(&self, vr: &[u32], v: &[i64]) -> i32 {
        unsafe { f::set_int64::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) }
    }
    pub fn get_bool(&self, vr: &[u32], out: &mut [u8]) -> i32 {
        unsafe { f::get_boolean::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()) }
    }
    /// fmi3CompletedIntegratorStep: (status, enterEventMode, terminateSimulation); NULL
    /// out-pointers when `null`.
    pub fn completed_step(&self, null: bool) -> (i32, u8, u8) {
        let (mut e, mut t) = (7u8, 7u8);
        let s = unsafe {
            if null {
                f::completed_integrator_step::<M>(self.c, 1, std::ptr::null_mut(), &mut t)
            } else {
                f::completed_integrator_step::<M>(self.c, 1, &mut e, &mut t)
            }
        };
        (crate::instance::warning_as_ok(s), e, t)
    }

    /// Every variable's value through its own getter (floats by bits), with the status of
    /// each read, where the state allows reads, and in model exchange the states,
    /// derivatives, event indicators and nominals it allows: what an instance shows.
    pub fn observe(&self, s: S) -> Vec<u64> {
        self.observe_where(|c| s.allows3(self.iface, c))
    }

    /// [`Self::observe`] with the reads that `allowed` lets through.
    pub fn observe_where(&self, allowed: impl Fn(Call3) -> bool) -> Vec<u64> {
        let mut out = vec![];
        if self.iface == Iface::ModelExchange {
            for a in Array::ALL {
                if allowed(array_call(a)) {
                    let (s, v) = self.array(a);
                    out.push(s as u64);
                    out.extend(crate::bits(&v));
                }
            }
        }
        if !allowed(Call3::Get) {
            return out;
        }
        let sl = slots::<M>();
        let mut v = vec![0.0; sl.float64.len()];
        out.push(self.get_f64(&sl.float64, &mut v) as u64);
        out.extend(crate::bits(&v));
        let mut v = vec![0; sl.int32.len()];
        out.push(self.get_i32(&sl.int32, &mut v) as u64);
        out.extend(v.iter().map(|&x| x as u64));
        let mut v = vec![0; sl.int64.len()];
        out.push(self.get_i64(&sl.int64, &mut v) as u64);
        out.extend(v.iter().map(|&x| x as u64));
        let mut v = vec![0; sl.boolean.len()];
        out.push(self.get_bool(&sl.boolean, &mut v) as u64);
        out.extend(v.iter().map(|&x| x as u64));
        out
    }
}

impl<M: Fmu> Instance for Component<M> {
    type Iface = Iface;
    const STATE: StateNames = StateNames {
        get: "fmi3GetFMUState",
        set: "fmi3SetFMUState",
        free: "fmi3FreeFMUState",
        size: "fmi3SerializedFMUStateSize",
        serialize: "fmi3SerializeFMUState",
        deserialize: "fmi3DeserializeFMUState",
        family: "FMUState",
    };
    const PREFIX: &'static str = "fmi3";
    type Model = M;

    fn component(&self) -> *mut c_void {
        self.c
    }
    fn make(name: &str, iface: Iface) -> Self {
        Self::new(name, iface)
    }
    fn iface(&self) -> Iface {
        self.iface
    }
    fn log(&self) -> &Log {
        &self.log
    }
    fn has_logger(&self) -> bool {
        self.logger
    }
    fn description() -> &'static Description {
        M::description3()
    }
    fn set_item(&self, vr: u32, item: i64) -> i32 {
        self.set_i64(&[vr], &[item])
    }
    fn inputs() -> Cow<'static, [u32]> {
        Cow::Borrowed(&slots::<M>().inputs)
    }
    fn set_floats(&self, vr: &[u32], v: &[f64]) -> i32 {
        self.set_f64(vr, v)
    }
    fn set_debug_logging(&self, on: bool, cats: &[*const c_char]) -> i32 {
        unsafe { b::set_debug_logging::<M>(self.c, on, cats.len(), cats.as_ptr()) }
    }
}

impl<M: Fmu> Integrator for Component<M> {
    fn completed(&self, null: bool) -> (i32, u64, u64) {
        let (s, e, t) = self.completed_step(null);
        (s, e as u64, t as u64)
    }
    fn array_len(a: Array) -> usize {
        array_len::<M>(a)
    }
}

impl<M: Fmu> Drop for Component<M> {
    fn drop(&mut self) {
        unsafe { b::free_instance::<M>(self.c) }
    }
}
