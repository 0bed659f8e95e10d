//! One FMU instance: the standard's state machines (co-simulation here, model exchange in
//! `instance/exchange.rs`), logging with categories, value dispatch through the variable table, FMU
//! states. Safe Rust: the export layer (`ffi.rs`) has already turned every pointer into a
//! checked slice or string.

mod exchange;
mod fmi3;
pub use exchange::EventInfo;
pub use fmi3::StepEnd;

use super::model::{Mode, Model};
use super::serial::{self, Reader, Writer};
use crate::num::Num;
use crate::variables::{text, Access, BaseType, Causality, Variability, Variable};
use std::borrow::Cow;
use std::fmt;

/// The FMI version an instance speaks. The core writes its messages in FMI 2.0's names; an FMI
/// 3.0 instance logs them in its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl Api {
    /// The version this build's C exports speak (feature `fmi3`).
    pub const EXPORTED: Api = if cfg!(feature = "fmi3") {
        Api::Fmi3
    } else {
        Api::Fmi2
    };
}

/// FMI 2.0 names whose FMI 3.0 counterpart is not the same name with the other prefix.
const FMI3_NAMES: [(&str, &str); 16] = [
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
    ("fmi2ModelExchange", "fmi3InstantiateModelExchange"),
    ("fmi2CoSimulation", "fmi3InstantiateCoSimulation"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt64"),
    ("fmi2SetInteger", "fmi3SetInt64"),
];

impl Api {
    /// `text` (a function name or a message naming functions in FMI 2.0's names) in this
    /// version's names: each whole name `fmi2...` is replaced by its FMI 3.0 counterpart.
    pub fn translate(self, text: &str) -> Cow<'_, str> {
        if self == Api::Fmi2 {
            return Cow::Borrowed(text);
        }
        // By bytes: the names are ASCII, so every cut below falls on a character boundary
        // (and no substring search is compiled in).
        let b = text.as_bytes();
        let mut out: Option<String> = None;
        let (mut copied, mut i) = (0, 0);
        while i + 4 <= b.len() {
            if &b[i..i + 4] != b"fmi2" {
                i += 1;
                continue;
            }
            let end = i
                + 4
                + b[i + 4..]
                    .iter()
                    .take_while(|c| c.is_ascii_alphanumeric())
                    .count();
            let name = &text[i..end];
            let o = out.get_or_insert_with(|| String::with_capacity(text.len() + 16));
            o.push_str(&text[copied..i]);
            match FMI3_NAMES.iter().find(|(a, _)| *a == name) {
                Some((_, n)) => o.push_str(n),
                None => {
                    o.push_str("fmi3");
                    o.push_str(&name[4..]);
                }
            }
            (copied, i) = (end, end);
        }
        match out {
            None => Cow::Borrowed(text),
            Some(mut o) => {
                o.push_str(&text[copied..]);
                Cow::Owned(o)
            }
        }
    }
}

/// What an FMI 3.0 co-simulation instance was instantiated with (FMI 2.0: both false).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CsOptions {
    /// eventModeUsed: the importer handles events in Event Mode.
    pub event_mode_used: bool,
    /// earlyReturnAllowed: a step may end before its end time, at an event.
    pub early_return_allowed: bool,
}

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
}

/// The interface an instance was made for (fmi2Type).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// fmi2ModelExchange.
    ModelExchange = 0,
    /// fmi2CoSimulation.
    CoSimulation = 1,
}

impl Kind {
    /// fmi2Type's value, if it is one.
    pub fn from_fmi(t: i32) -> Option<Kind> {
        match t {
            0 => Some(Kind::ModelExchange),
            1 => Some(Kind::CoSimulation),
            _ => None,
        }
    }
}

/// The states of the co-simulation and model-exchange state machines (FMI 2.0, sections 4.2.4
/// and 3.2.3), as bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 2,
    /// Ready for fmi2DoStep.
    StepComplete = 4,
    /// After fmi2Terminate.
    Terminated = 8,
    /// After a call returned fmi2Error: only restore, reset, free and reads are allowed.
    Error = 16,
    /// After fmi2Fatal: only free is allowed.
    Fatal = 32,
    /// Model exchange: Event Mode (also right after initialisation).
    EventMode = 64,
    /// Model exchange: Continuous-Time Mode.
    ContinuousTimeMode = 128,
}

impl State {
    fn from_u8(v: u8) -> Option<State> {
        [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::Terminated,
            State::Error,
            State::EventMode,
            State::ContinuousTimeMode,
        ]
        .into_iter()
        .find(|s| *s as u8 == v)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// Which calls each state allows (the allowed-call masks of the standard's state tables).
pub mod allowed {
    use super::State::*;
    const fn m(states: &[super::State]) -> u8 {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i] as u8;
            i += 1;
        }
        bits
    }
    /// Everything but Fatal.
    pub const ANY: u8 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
        EventMode,
        ContinuousTimeMode,
    ]);
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const INSTANTIATED: u8 = m(&[Instantiated]);
    /// fmi2ExitInitializationMode.
    pub const INIT: u8 = m(&[InitializationMode]);
    /// fmi2DoStep.
    pub const STEP: u8 = m(&[StepComplete]);
    /// fmi2Terminate.
    pub const TERMINATE: u8 = m(&[StepComplete, EventMode, ContinuousTimeMode]);
    /// fmi2GetXXX, fmi2GetDirectionalDerivative.
    pub const GET: u8 = m(&[
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
        EventMode,
        ContinuousTimeMode,
    ]);
    /// fmi2SetReal (fmi2SetInteger/Boolean: not in Continuous-Time Mode).
    pub const SET: u8 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        EventMode,
        ContinuousTimeMode,
    ]);
    /// fmi2SetRealInputDerivatives (co-simulation).
    pub const INPUT_DERIVATIVES: u8 = m(&[Instantiated, InitializationMode, StepComplete]);
    /// fmi2NewDiscreteStates, fmi2EnterContinuousTimeMode.
    pub const EVENT: u8 = m(&[EventMode]);
    /// fmi2SetContinuousStates, fmi2CompletedIntegratorStep.
    pub const CONTINUOUS: u8 = m(&[ContinuousTimeMode]);
    /// fmi2EnterEventMode, fmi2SetTime.
    pub const EVENT_OR_CONTINUOUS: u8 = m(&[EventMode, ContinuousTimeMode]);
    /// fmi2GetContinuousStates, fmi2GetEventIndicators.
    pub const STATES: u8 = m(&[
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ]);
    /// fmi2GetDerivatives.
    pub const DERIVATIVES: u8 = m(&[EventMode, ContinuousTimeMode, Terminated, Error]);
    /// fmi2GetNominalsOfContinuousStates.
    pub const NOMINALS: u8 = m(&[
        Instantiated,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ]);
    /// fmi2GetRealOutputDerivatives.
    pub const OUTPUT_DERIVATIVES: u8 = m(&[StepComplete, Terminated, Error]);
    /// fmi2GetStatus and friends.
    pub const STATUS: u8 = m(&[StepComplete, Terminated]);
}

/// The logging categories, in the order of the description's LogCategories.
pub const LOG_CATEGORIES: [(&str, &str); 6] = [
    ("logStatusWarning", text!("Calls that return fmi2Warning")),
    ("logStatusDiscard", text!("Calls that return fmi2Discard")),
    (
        "logStatusError",
        text!("Calls that return fmi2Error (always logged)"),
    ),
    (
        "logStatusFatal",
        text!("Calls that return fmi2Fatal (always logged)"),
    ),
    (
        "logCalls",
        text!("Every FMI call by name; fmi2DoStep with its communication point and step size"),
    ),
    ("logAll", text!("All of the above")),
];
const CAT_WARNING: usize = 0;
const CAT_DISCARD: usize = 1;
const CAT_ERROR: usize = 2;
const CAT_FATAL: usize = 3;
const CAT_CALLS: usize = 4;

/// A refused or failed call: its status (Warning .. Fatal) and the message to log.
#[derive(Debug)]
pub struct Failure {
    /// The status to return.
    pub status: Status,
    /// What to log.
    pub message: String,
    /// The message quotes the importer's text (a name it passed): logged as it is, after the
    /// function's name in the instance's version, so that FMI 3.0's renaming of FMI 2.0 names
    /// never alters what the importer gave.
    pub verbatim: bool,
}

/// The result of an FMI call before it reaches C.
pub type CallResult = Result<(), Failure>;

/// fmi2Error with a message.
pub fn error(message: impl Into<String>) -> Failure {
    Failure {
        status: Status::Error,
        message: message.into(),
        verbatim: false,
    }
}

/// fmi2Error with a message that quotes the importer's text (see [`Failure::verbatim`]); it
/// does not start with the function's name.
pub fn error_verbatim(message: impl Into<String>) -> Failure {
    Failure {
        verbatim: true,
        ..error(message)
    }
}

/// fmi2Discard with a message.
pub fn discard(message: impl Into<String>) -> Failure {
    Failure {
        status: Status::Discard,
        message: message.into(),
        verbatim: false,
    }
}

/// Where log messages go: the callback the environment gave, already wrapped by the export
/// layer. Arguments: status, category, message.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// A saved FMU state: the model and everything of the instance that a continuation needs.
#[derive(Clone)]
pub struct Snapshot<M> {
    model: M,
    kind: Kind,
    state: State,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    // Where a step may end without the exact check: the stop time plus its rounding, or
    // infinity without one (derived from stop_time).
    step_limit: f64,
}

/// The known index of FMI 3.0's independent variable `time` in a Jacobian (not a table index).
const TIME: usize = usize::MAX;

/// A step the model refused.
#[cold]
#[inline(never)]
fn step_failed(t: f64, e: String) -> Failure {
    error(format!("fmi2DoStep: at t = {}: {e}", Num(t)))
}

/// The end a step may reach without the exact check.
fn step_limit(stop: Option<f64>) -> f64 {
    stop.map_or(f64::INFINITY, |s| s + 64.0 * f64::EPSILON * s.abs())
}

impl<M: Model> Snapshot<M> {
    fn fresh(model: M, kind: Kind) -> Self {
        Snapshot {
            model,
            kind,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            step_limit: f64::INFINITY,
        }
    }

    /// Writes the payload: the machine state, the times, then the model's bytes with their
    /// length in front (filled in after them).
    fn write_payload(&self, out: &mut Vec<u8>) {
        let mut w = Writer(out);
        w.u8(self.state as u8);
        w.u8(self.kind as u8);
        w.f64(self.time);
        w.f64(self.start_time);
        w.u8(self.stop_time.is_some() as u8);
        w.f64(self.stop_time.unwrap_or(0.0));
        // fmi2LastSuccessfulTime, which is always the time (a refused step does not move it);
        // kept in the format.
        w.f64(self.time);
        w.bytes_with(|out| self.model.serialize(out));
    }

    /// The identity a state of FMI version `api` is framed with: the GUID (FMI 2.0) or the
    /// instantiation token (FMI 3.0), so that neither FMU takes the other's states.
    fn identity(api: Api) -> &'static str {
        match api {
            Api::Fmi2 => M::guid(),
            Api::Fmi3 => M::instantiation_token(),
        }
    }

    /// The framed bytes of fmi2SerializeFMUstate (fmi3SerializeFMUState for `api` FMI 3.0),
    /// in one allocation.
    pub fn serialize(&self, api: Api) -> Vec<u8> {
        // Room for this model's payload (803 bytes framed for the rover): one allocation.
        serial::frame_with(M::info().model_name, Self::identity(api), 1024, |out| {
            self.write_payload(out)
        })
    }

    /// Parses and validates fmi2DeSerializeFMUstate's bytes (fmi3DeserializeFMUState's for
    /// `api` FMI 3.0).
    pub fn deserialize(buf: &[u8], api: Api) -> Result<Self, String> {
        let payload = serial::unframe(M::info().model_name, Self::identity(api), buf)?;
        let mut r = Reader::new(payload);
        let state = r.u8()?;
        let state = State::from_u8(state).ok_or(format!("invalid machine state {state}"))?;
        let kind = match r.u8()? {
            0 => Kind::ModelExchange,
            1 => Kind::CoSimulation,
            k => return Err(format!("invalid interface {k}")),
        };
        let foreign = match kind {
            Kind::ModelExchange => State::StepComplete,
            Kind::CoSimulation => State::ContinuousTimeMode,
        };
        // (Co-simulation reaches Event Mode in FMI 3.0 with eventModeUsed: checked against the
        // instance it is restored into.)
        if state == foreign {
            return Err(format!("machine state {state} in a {kind:?} state"));
        }
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let last_successful_time = r.f64()?;
        if !(time.is_finite()
            && start_time.is_finite()
            && stop.is_finite()
            && last_successful_time.is_finite())
        {
            return Err("non-finite time in the state".into());
        }
        let mut model = M::deserialize(r.bytes()?)?;
        model.set_mode(mode_of(kind, state));
        r.finish()?;
        if last_successful_time != time {
            return Err(format!(
                "last successful time {} differs from the time {}",
                Num(last_successful_time),
                Num(time)
            ));
        }
        let stop_time = has_stop.then_some(stop);
        Ok(Snapshot {
            model,
            kind,
            state,
            time,
            start_time,
            stop_time,
            step_limit: step_limit(stop_time),
        })
    }
}

/// The mode a model is in for an instance of `kind` in machine state `state`.
fn mode_of(kind: Kind, state: State) -> Mode {
    match (kind, state) {
        (Kind::CoSimulation, _) => Mode::CoSimulation,
        (Kind::ModelExchange, State::ContinuousTimeMode) => Mode::ContinuousTime,
        (Kind::ModelExchange, _) => Mode::Event,
    }
}

/// An FMU instance.
pub struct Instance<M: Model> {
    name: String,
    kind: Kind,
    log: LogSink,
    logging_on: bool,
    categories: [bool; LOG_CATEGORIES.len()],
    /// Where the machine is.
    pub state: State,
    now: Snapshot<M>,
    // Table index of each value reference, per base type (dense value references).
    lookup: [Vec<Option<u16>>; 3],
    // Model exchange: the table indices of the states and of their derivatives.
    states: Vec<(usize, usize)>,
    // Model exchange: the earliest time fmi2SetTime may set (the last event or completed step).
    earliest: f64,
    // FMI 3.0 model exchange: the time of the last fmi3CompletedIntegratorStep since the last
    // event, which becomes the earliest at the next one (FMI 3.0 allows going back to the
    // second last completed step).
    last_step: f64,
    api: Api,
    cs: CsOptions,
    // FMI 3.0's independent variable `time` (not a table variable).
    time_vr: u32,
}

fn type_slot(t: BaseType) -> usize {
    match t {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
    }
}

impl<M: Model> Instance<M> {
    /// A new instance of `kind` in state Instantiated with every start value.
    pub fn new(name: String, kind: Kind, log: LogSink, logging_on: bool) -> Self {
        let mut lookup: [Vec<Option<u16>>; 3] = Default::default();
        for (i, v) in M::variables().iter().enumerate() {
            let l = &mut lookup[type_slot(v.base_type())];
            let vr = v.vr as usize;
            if l.len() <= vr {
                l.resize(vr + 1, None);
            }
            l[vr] = Some(i as u16);
        }
        let index = |name: &str| {
            M::variables()
                .iter()
                .position(|v| v.name == name)
                .expect("a state or derivative of the model's table")
        };
        let states = M::states()
            .iter()
            .map(|(s, d)| (index(s), index(d)))
            .collect();
        let mut inst = Instance {
            name,
            kind,
            log,
            logging_on,
            categories: [logging_on; LOG_CATEGORIES.len()],
            state: State::Instantiated,
            now: Snapshot::fresh(M::new(), kind),
            lookup,
            states,
            earliest: f64::NEG_INFINITY,
            last_step: f64::NEG_INFINITY,
            api: Api::Fmi2,
            cs: CsOptions::default(),
            time_vr: fmi3::time_reference::<M>(),
        };
        inst.enter(State::Instantiated);
        inst
    }

    /// The interface the instance was made for.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Sets the FMI version the instance speaks and its co-simulation options (at
    /// instantiation).
    pub fn configure(&mut self, api: Api, cs: CsOptions) {
        debug_assert!(!cfg!(feature = "single-version") || api == Api::EXPORTED);
        self.api = api;
        self.cs = cs;
    }

    /// The FMI version the instance speaks. A shipped library (feature `single-version`)
    /// exports one version, so every instance speaks it: a constant, with which the other
    /// version's names and paths fold away at compile time.
    pub fn api(&self) -> Api {
        if cfg!(feature = "single-version") {
            Api::EXPORTED
        } else {
            self.api
        }
    }

    /// Moves the machine to `state`, telling the model its mode.
    fn enter(&mut self, state: State) {
        self.state = state;
        self.now.model.set_mode(mode_of(self.kind, state));
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model (for tests and the description's dependency analysis).
    pub fn model(&self) -> &M {
        &self.now.model
    }

    /// The communication time.
    pub fn time(&self) -> f64 {
        self.now.time
    }

    /// Logs a message if its category is on; errors and fatal errors always.
    pub fn log(&self, status: Status, message: &str) {
        self.log_as_is(status, &self.api().translate(message))
    }

    /// [`Instance::log`] of a message already in the instance's version's names (or quoting the
    /// importer's text), without renaming.
    fn log_as_is(&self, status: Status, message: &str) {
        let cat = match status {
            Status::Ok => CAT_CALLS,
            Status::Warning => CAT_WARNING,
            Status::Discard => CAT_DISCARD,
            Status::Error => CAT_ERROR,
            Status::Fatal => CAT_FATAL,
        };
        let always = matches!(status, Status::Error | Status::Fatal);
        if always || (self.logging_on && self.categories[cat]) {
            (self.log)(status, LOG_CATEGORIES[cat].0, message);
        }
    }

    /// Traces a call (category logCalls).
    #[inline]
    pub fn trace(&self, what: impl FnOnce() -> String) {
        // logging_on is set exactly when some category is on.
        if self.categories[CAT_CALLS] {
            self.trace_now(what);
        }
    }

    /// [`Instance::trace`] of a message already in the instance's version's names that quotes
    /// the importer's text (the resource location of an instantiation): not renamed.
    pub fn trace_verbatim(&self, what: impl FnOnce() -> String) {
        if self.categories[CAT_CALLS] {
            (self.log)(Status::Ok, LOG_CATEGORIES[CAT_CALLS].0, &what());
        }
    }

    /// Traces a call by its name (category logCalls).
    #[inline]
    pub fn trace_call(&self, function: &'static str) {
        if self.categories[CAT_CALLS] {
            self.trace_now(|| function.to_string());
        }
    }

    // Out of line, so that a call without tracing carries none of the formatting.
    #[cold]
    #[inline(never)]
    fn trace_now(&self, what: impl FnOnce() -> String) {
        (self.log)(
            Status::Ok,
            LOG_CATEGORIES[CAT_CALLS].0,
            &self.api().translate(&what()),
        );
    }

    #[cold]
    #[inline(never)]
    fn trace_step(&self, current: f64, h: f64) {
        self.trace_now(|| {
            format!(
                "fmi2DoStep: currentCommunicationPoint = {}, communicationStepSize = {}",
                Num(current),
                Num(h)
            )
        });
    }

    /// Turns a call's result into its status: logs a failure, and enters the Error state on
    /// fmi2Error (the standard allows only restore, reset, free and reads after it).
    #[inline]
    pub fn finish(&mut self, function: &str, r: CallResult) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(f) => self.fail(function, f),
        }
    }

    // Out of line: the successful call's path stays short.
    #[cold]
    #[inline(never)]
    fn fail(&mut self, function: &str, f: Failure) -> Status {
        // Most messages already say which function they come from (in either version's
        // names: an FMI 3.0 export may run a body that names its FMI 2.0 counterpart).
        let function = self.api().translate(function);
        if f.verbatim {
            self.log_as_is(f.status, &format!("{function}: {}", f.message));
        } else {
            let message = self.api().translate(&f.message);
            if message.starts_with(&*function) {
                self.log_as_is(f.status, &message);
            } else {
                self.log_as_is(f.status, &format!("{function}: {message}"));
            }
        }
        match f.status {
            Status::Error => self.state = State::Error,
            Status::Fatal => self.state = State::Fatal,
            _ => {}
        }
        f.status
    }

    /// Refuses a call the current state does not allow.
    #[inline]
    pub fn require(&self, function: &str, mask: u8) -> CallResult {
        if self.state as u8 & mask == 0 {
            return Err(self.not_allowed(function, mask));
        }
        Ok(())
    }

    /// Refuses a function of the other interface.
    #[inline]
    pub fn require_kind(&self, function: &str, kind: Kind) -> CallResult {
        if self.kind != kind {
            let mask = match kind {
                Kind::CoSimulation => State::StepComplete as u8,
                Kind::ModelExchange => State::EventMode as u8,
            };
            return Err(self.not_allowed(function, mask));
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn not_allowed(&self, function: &str, mask: u8) -> Failure {
        // A function of the other interface says so.
        let cs = State::StepComplete as u8;
        let me = State::EventMode as u8 | State::ContinuousTimeMode as u8;
        let other = match self.kind {
            Kind::ModelExchange if mask & cs != 0 && mask & me == 0 => Some("co-simulation"),
            Kind::CoSimulation if mask & me != 0 && mask & cs == 0 => Some("model-exchange"),
            _ => None,
        };
        if let Some(other) = other {
            return error(format!(
                "{function} is a {other} function; this instance is {}",
                match self.kind {
                    Kind::ModelExchange => "model exchange (fmi2ModelExchange)",
                    Kind::CoSimulation => "co-simulation (fmi2CoSimulation)",
                }
            ));
        }
        let hint = if self.state == State::Error {
            " (after fmi2Error only fmi2SetFMUstate, fmi2Reset, fmi2FreeInstance and reads are allowed)"
        } else {
            ""
        };
        error(format!(
            "{function} is not allowed in state {}{hint}",
            self.state
        ))
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        self.require("fmi2SetDebugLogging", allowed::ANY)?;
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    // (The importer's text: not renamed.)
                    return Err(error_verbatim(format!(
                        "unknown log category '{c}' (categories: {})",
                        known.join(", ")
                    )));
                }
            }
        }
        self.logging_on = on || self.categories.iter().any(|&c| c);
        if idx.is_empty() {
            self.categories = [on; LOG_CATEGORIES.len()];
        } else {
            for i in idx {
                if i == LOG_CATEGORIES.len() - 1 {
                    self.categories = [on; LOG_CATEGORIES.len()];
                } else {
                    self.categories[i] = on;
                }
            }
        }
        self.logging_on = self.categories.iter().any(|&c| c);
        Ok(())
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        self.require("fmi2SetupExperiment", allowed::INSTANTIATED)?;
        if !start.is_finite() {
            return Err(error(format!("startTime = {} must be finite", Num(start))));
        }
        if let Some(s) = stop {
            if !(s.is_finite() && s >= start) {
                return Err(error(format!(
                    "stopTime = {} must be finite and >= startTime = {}",
                    Num(s),
                    Num(start)
                )));
            }
        }
        self.now.start_time = start;
        self.now.time = start;
        self.now.stop_time = stop;
        self.now.step_limit = step_limit(stop);
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.require("fmi2EnterInitializationMode", allowed::INSTANTIATED)?;
        self.state = State::InitializationMode;
        Ok(())
    }

    /// fmi2ExitInitializationMode: the parameters are validated here.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.require("fmi2ExitInitializationMode", allowed::INIT)?;
        // On a refusal the model is left as it was, so a corrected parameter can be retried
        // after restoring a state or resetting.
        let mut model = self.now.model.clone();
        model.exit_initialization(self.now.time).map_err(error)?;
        self.now.model = model;
        match self.kind {
            // FMI 3.0 co-simulation with eventModeUsed starts in Event Mode.
            Kind::CoSimulation if self.cs.event_mode_used => self.enter(State::EventMode),
            Kind::CoSimulation => self.enter(State::StepComplete),
            Kind::ModelExchange => self.exit_to_event_mode()?,
        }
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> CallResult {
        self.require("fmi2Terminate", allowed::TERMINATE)?;
        self.enter(State::Terminated);
        Ok(())
    }

    /// fmi2Reset: back to the freshly instantiated instance (start values, time, caches).
    pub fn reset(&mut self) -> CallResult {
        self.require("fmi2Reset", allowed::ANY)?;
        self.now = Snapshot::fresh(M::new(), self.kind);
        self.enter(State::Instantiated);
        self.earliest = f64::NEG_INFINITY;
        self.last_step = f64::NEG_INFINITY;
        Ok(())
    }

    #[inline]
    fn index(&self, function: &str, t: BaseType, vr: u32) -> Result<usize, Failure> {
        match self.lookup[type_slot(t)].get(vr as usize) {
            Some(Some(i)) => Ok(*i as usize),
            _ => Err(self.bad_reference(function, t, vr)),
        }
    }

    /// The message for a value reference that is not one of base type t.
    #[cold]
    #[inline(never)]
    fn bad_reference(&self, function: &str, t: BaseType, vr: u32) -> Failure {
        let other = M::variables().iter().find(|v| v.vr == vr);
        // What the call reads or writes: FMI 3.0 names it in the function (fmi3GetInt8, ...).
        let wanted = match self.api() {
            Api::Fmi2 => format!("{t:?}"),
            Api::Fmi3 => function.get(7..).unwrap_or("").to_string(),
        };
        error(match other {
            Some(v) => format!(
                "{function}: value reference {vr} is the {} '{}', not a {wanted}",
                self.type_name(v),
                v.name
            ),
            None => format!("{function}: unknown value reference {vr}"),
        })
    }

    /// A variable's type as this FMI version declares it.
    fn type_name(&self, v: &Variable<M>) -> &'static str {
        match (self.api(), v.base_type(), v.access.enumeration().is_some()) {
            (Api::Fmi2, BaseType::Real, _) => "Real",
            (Api::Fmi2, BaseType::Integer, _) => "Integer",
            (_, BaseType::Boolean, _) => "Boolean",
            (Api::Fmi3, BaseType::Real, _) => "Float64",
            (Api::Fmi3, BaseType::Integer, true) => "Enumeration (Int64)",
            (Api::Fmi3, BaseType::Integer, false) => "Int32",
        }
    }

    fn prepare_read(&mut self, function: &str) -> CallResult {
        self.now
            .model
            .update()
            .map_err(|e| error(format!("{function}: {e}")))?;
        if let Some(w) = self.now.model.take_warning() {
            self.log(Status::Warning, &format!("{function}: {w}"));
        }
        Ok(())
    }

    /// Where values may be read: FMI 3.0 also reads the start values in Instantiated.
    #[inline]
    fn get_mask(&self) -> u8 {
        match self.api() {
            Api::Fmi2 => allowed::GET,
            Api::Fmi3 => allowed::GET | State::Instantiated as u8,
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get(vrs, out, "fmi2GetReal", BaseType::Real, |a, m| {
            a.real().map(|(g, _)| g(m))
        })
    }

    /// fmi2GetInteger (Integers and switches).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get(vrs, out, "fmi2GetInteger", BaseType::Integer, |a, m| {
            a.integer().map(|(g, _)| g(m))
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get(vrs, out, "fmi2GetBoolean", BaseType::Boolean, |a, m| {
            a.boolean().map(|(g, _)| g(m) as i32)
        })
    }

    /// Reads through the table. `read` gives None for an access of another base type, which
    /// the lookup by base type excludes; it is still answered as an error, never a panic.
    fn get<T: Copy>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        function: &str,
        t: BaseType,
        read: impl Fn(&Access<M>, &M) -> Option<T>,
    ) -> CallResult {
        self.require(function, self.get_mask())?;
        if vrs.is_empty() {
            return Ok(());
        }
        // Every reference is checked before anything is written.
        for &vr in vrs {
            self.index(function, t, vr)?;
        }
        self.prepare_read(function)?;
        let vars = M::variables();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let v = &vars[self.index(function, t, vr)?];
            *o = read(&v.access, &self.now.model).ok_or_else(|| {
                error(format!(
                    "{function}: '{}' cannot be read as a {t:?} (internal error)",
                    v.name
                ))
            })?;
        }
        Ok(())
    }

    /// Checks that variable `i` may be set now.
    fn check_settable(&self, function: &str, i: usize) -> CallResult {
        let v = &M::variables()[i];
        let before_init = matches!(self.state, State::Instantiated | State::InitializationMode);
        let settable_now = match (v.causality, v.variability) {
            (Causality::Input, _) => true,
            // Tunable: between steps, or in Event Mode (not while the importer integrates).
            (Causality::Parameter, Variability::Tunable) => self.state != State::ContinuousTimeMode,
            (Causality::Parameter, _) => before_init,
            _ => false,
        };
        if settable_now {
            return Ok(());
        }
        Err(error(match v.causality {
            Causality::Output => format!("{function}: '{}' is an output and cannot be set", v.name),
            Causality::CalculatedParameter => {
                format!("{function}: '{}' is a calculated parameter and cannot be set", v.name)
            }
            Causality::Local => format!(
                "{function}: '{}' is a local variable (a continuous state, a state derivative or an event indicator) and cannot be set (fmi2SetContinuousStates sets the states)",
                v.name
            ),
            Causality::Parameter if v.variability == Variability::Tunable => format!(
                "{function}: '{}' is a tunable parameter and can be set in Event Mode, not in Continuous-Time Mode",
                v.name
            ),
            _ => format!(
                "{function}: '{}' is a fixed parameter and can only be set before fmi2ExitInitializationMode",
                v.name
            ),
        }))
    }

    /// Checks every (value reference, value) pair of a set call before any is set, so that a
    /// refused call changes nothing; then sets them. `setter` gives the variable's setter (None
    /// for an access of another base type, which the lookup excludes, or a read-only one),
    /// `convert` turns the C value into its argument. No allocation: lookups are O(1).
    #[allow(clippy::too_many_arguments)]
    fn set_checked<T: Copy, S>(
        &mut self,
        function: &str,
        t: BaseType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Variable<M>, T) -> Result<(), String>,
        setter: impl Fn(&Access<M>) -> Option<fn(&mut M, S)>,
        convert: impl Fn(T) -> S,
    ) -> CallResult {
        self.require(function, allowed::SET)?;
        let vars = M::variables();
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.index(function, t, vr)?;
            self.check_settable(function, i)?;
            if setter(&vars[i].access).is_none() {
                return Err(error(format!(
                    "{function}: '{}' cannot be set as a {t:?} (internal error)",
                    vars[i].name
                )));
            }
            check(&vars[i], x).map_err(|e| error(format!("{function}: {e}")))?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.index(function, t, vr)?;
            if let Some(set) = setter(&vars[i].access) {
                set(&mut self.now.model, convert(x));
            }
        }
        Ok(())
    }

    /// fmi2SetReal: non-finite values are refused.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_real_named("fmi2SetReal", vrs, values)
    }

    /// Sets Reals (fmi2SetReal, fmi3SetFloat64).
    fn set_real_named(&mut self, function: &str, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_checked(
            function,
            BaseType::Real,
            vrs,
            values,
            |v, x| {
                if x.is_finite() {
                    Ok(())
                } else {
                    Err(format!("{} = {} is not finite", v.name, Num(x)))
                }
            },
            |a| a.real().and_then(|(_, s)| s),
            |x| x,
        )
    }

    /// fmi2SetInteger (Integers and switches): a value that is none of a switch's items is
    /// refused with the items it may take.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_integer_checked("fmi2SetInteger", vrs, values, i64::from)
    }

    /// Sets integers given as any integer type (`wide` widens them): a value outside the
    /// variable's 32-bit range or none of a switch's items is refused.
    fn set_integer_checked<T: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        wide: impl Fn(T) -> i64,
    ) -> CallResult {
        self.set_checked(
            function,
            BaseType::Integer,
            vrs,
            values,
            |v, x| {
                let x = wide(x);
                let Ok(n) = i32::try_from(x) else {
                    return Err(format!(
                        "{} = {x} is out of the range of a 32-bit integer",
                        v.name
                    ));
                };
                match v.access.enumeration() {
                    Some(e) if !e.contains(n) => Err(format!(
                        "{} = {x} is not one of {}",
                        v.name,
                        e.value_names()
                    )),
                    _ => Ok(()),
                }
            },
            |a| a.integer().and_then(|(_, s)| s),
            // Checked above to fit.
            |x| wide(x) as i32,
        )
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_boolean_checked("fmi2SetBoolean", vrs, values, |x| x != 0)
    }

    /// Sets Booleans given as any type (`truth` reads them).
    fn set_boolean_checked<T: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        truth: impl Fn(T) -> bool,
    ) -> CallResult {
        self.set_checked(
            function,
            BaseType::Boolean,
            vrs,
            values,
            |_, _| Ok(()),
            |a| a.boolean().and_then(|(_, s)| s),
            truth,
        )
    }

    /// fmi2SetRealInputDerivatives (order 1 only).
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        let function = "fmi2SetRealInputDerivatives";
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::INPUT_DERIVATIVES)?;
        let vars = M::variables();
        let mut idx = Vec::with_capacity(vrs.len());
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let i = self.index(function, BaseType::Real, vr)?;
            if vars[i].causality != Causality::Input {
                return Err(error(format!(
                    "{function}: '{}' is not an input",
                    vars[i].name
                )));
            }
            if order != 1 {
                return Err(error(format!(
                    "{function}: order {order} for '{}': only order 1 is supported",
                    vars[i].name
                )));
            }
            self.now
                .model
                .input_derivative_exists(i)
                .map_err(|e| error(format!("{function}: {e}")))?;
            if !x.is_finite() {
                return Err(error(format!(
                    "{function}: derivative of {} = {} is not finite",
                    vars[i].name,
                    Num(x)
                )));
            }
            idx.push(i);
        }
        // Every argument was checked above, so the model accepts each one.
        for (i, &x) in idx.into_iter().zip(values) {
            self.now
                .model
                .set_input_derivative(i, x)
                .map_err(|e| error(format!("{function}: {e}")))?;
        }
        Ok(())
    }

    /// fmi2GetRealOutputDerivatives (order 1 only).
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetRealOutputDerivatives";
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::OUTPUT_DERIVATIVES)?;
        let vars = M::variables();
        let mut idx = Vec::with_capacity(vrs.len());
        for (&vr, &order) in vrs.iter().zip(orders) {
            let i = self.index(function, BaseType::Real, vr)?;
            if vars[i].causality != Causality::Output {
                return Err(error(format!(
                    "{function}: '{}' is not an output",
                    vars[i].name
                )));
            }
            if order != 1 {
                return Err(error(format!(
                    "{function}: order {order} for '{}': maxOutputDerivativeOrder is 1",
                    vars[i].name
                )));
            }
            idx.push(i);
        }
        self.prepare_read(function)?;
        let mut values = Vec::with_capacity(idx.len());
        for i in idx {
            values.push(
                self.now
                    .model
                    .output_derivative(i)
                    .map_err(|e| error(format!("{function}: {e}")))?,
            );
        }
        out[..values.len()].copy_from_slice(&values);
        Ok(())
    }

    /// fmi2GetDirectionalDerivative: unknowns are outputs, calculated parameters or (model
    /// exchange) state derivatives. Knowns are the inputs and (model exchange) the continuous
    /// states (exact, from the model's linear map), and in Initialization Mode also the
    /// Real parameters (their start values are knowns there): a Richardson-extrapolated central
    /// difference through the model, exact up to rounding where the dependence is linear (the
    /// initial values) and to about 1e-9 relative otherwise.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetDirectionalDerivative";
        self.jacobian_product(function, unknowns, knowns, dv_known, dv_unknown, false)
    }

    /// fmi3GetAdjointDerivative: `sensitivity[j] = sum over i of seed[i] d(unknown i)/d(known j)`,
    /// with the unknowns and knowns of [`Instance::get_directional_derivative`].
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult {
        let function = "fmi3GetAdjointDerivative";
        self.jacobian_product(function, unknowns, knowns, seed, sensitivity, true)
    }

    /// The Jacobian of unknowns by knowns times the seed (directional: seed per known, result
    /// per unknown) or the seed times it (adjoint: seed per unknown, result per known).
    fn jacobian_product(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> CallResult {
        self.require(function, allowed::GET)?;
        let vars = M::variables();
        let mut ui = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            let i = self.index(function, BaseType::Real, vr)?;
            let derivative =
                self.kind == Kind::ModelExchange && self.states.iter().any(|s| s.1 == i);
            if !(derivative
                || matches!(
                    vars[i].causality,
                    Causality::Output | Causality::CalculatedParameter
                ))
            {
                return Err(error(format!(
                    "{function}: unknown '{}' is not an output, calculated parameter{}",
                    vars[i].name,
                    match self.kind {
                        Kind::ModelExchange => " or state derivative",
                        Kind::CoSimulation => " (state derivatives are unknowns in model exchange)",
                    }
                )));
            }
            ui.push(i);
        }
        let init = self.state == State::InitializationMode;
        let mut ki = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            // FMI 3.0's independent variable: a known of what depends on it (the terrain).
            if self.api() == Api::Fmi3 && vr == self.time_vr {
                ki.push(TIME);
                continue;
            }
            let i = self.index(function, BaseType::Real, vr)?;
            let state = self.kind == Kind::ModelExchange && self.states.iter().any(|s| s.0 == i);
            let ok = match vars[i].causality {
                Causality::Input => true,
                Causality::Parameter => init,
                _ => state,
            };
            if !ok {
                return Err(error(format!(
                    "{function}: known '{}' is not an input{}{}",
                    vars[i].name,
                    match self.kind {
                        Kind::ModelExchange => " or continuous state",
                        Kind::CoSimulation => "",
                    },
                    if init {
                        " or a parameter"
                    } else {
                        " (parameters are knowns in Initialization Mode only)"
                    }
                )));
            }
            ki.push(i);
        }
        // The seed runs along the knowns (directional) or the unknowns (adjoint).
        let seeded = if adjoint { &ui } else { &ki };
        for (&i, &dv) in seeded.iter().zip(seed) {
            if !dv.is_finite() {
                return Err(error(format!(
                    "{function}: {} for '{}' = {} is not finite",
                    match self.api() {
                        Api::Fmi2 => "dvKnown",
                        Api::Fmi3 => "seed",
                    },
                    if i == TIME { "time" } else { vars[i].name },
                    Num(dv)
                )));
            }
        }
        self.prepare_read(function)?;
        let mut result = vec![0.0; if adjoint { ki.len() } else { ui.len() }];
        for (r, &u) in ui.iter().enumerate() {
            for (c, &k) in ki.iter().enumerate() {
                let d = if k == TIME {
                    self.now.model.time_partial(u)
                } else if vars[k].causality == Causality::Parameter {
                    self.parameter_derivative(u, k)
                } else {
                    self.now.model.partial_derivative(u, k)
                };
                let d = d.map_err(|e| error(format!("{function}: {e}")))?;
                if adjoint {
                    result[c] += seed[r] * d;
                } else {
                    result[r] += d * seed[c];
                }
            }
        }
        out[..result.len()].copy_from_slice(&result);
        Ok(())
    }

    /// d(unknown)/d(parameter) in Initialization Mode by central differences on copies of the
    /// model, extrapolated (Richardson) from steps d and d/2.
    fn parameter_derivative(&self, u: usize, k: usize) -> Result<f64, String> {
        let vars = M::variables();
        let (Access::Real(get_k, Some(set_k)), Access::Real(get_u, _)) =
            (&vars[k].access, &vars[u].access)
        else {
            return Err(format!("'{}' is not a Real parameter", vars[k].name));
        };
        let x0 = get_k(&self.now.model);
        let value = |x: f64| -> Result<f64, String> {
            let mut m = self.now.model.clone();
            set_k(&mut m, x);
            m.update()?;
            Ok(get_u(&m))
        };
        let d = 1e-4 * x0.abs().max(1e-3);
        // Divided by the difference of the values actually set, so that a linear dependence
        // comes out exact.
        let central = |d: f64| -> Result<f64, String> {
            let (hi, lo) = (x0 + d, x0 - d);
            Ok((value(hi)? - value(lo)?) / (hi - lo))
        };
        let (a, b) = (central(d)?, central(d / 2.0)?);
        Ok((4.0 * b - a) / 3.0)
    }

    /// fmi2DoStep: lands exactly on currentCommunicationPoint + h.
    pub fn do_step(&mut self, current: f64, h: f64) -> CallResult {
        self.step_to::<false>(current, h).map(|_| ())
    }

    /// fmi2DoStep's body. With `EARLY` (FMI 3.0, earlyReturnAllowed) the model may end the
    /// step at an event inside it: the result says whether it did (the time is then the
    /// event's).
    #[inline(always)]
    fn step_to<const EARLY: bool>(&mut self, current: f64, h: f64) -> Result<bool, Failure> {
        let function = "fmi2DoStep";
        self.require(function, allowed::STEP)?;
        // (A model-exchange instance never reaches StepComplete: the mask refuses it and says so.)
        let t = self.now.time;
        let end = current + h;
        // The usual call passes in four comparisons (any with NaN is false): the time exactly
        // the FMU's, h > 0, the end finite and short of the stop time by more than its
        // rounding. Anything else takes the exact (cold) check, which says what is wrong; so no
        // model sees a step size that is not finite and > 0.
        if !(current == t && h > 0.0 && end <= self.now.step_limit && end < f64::INFINITY) {
            self.check_step(current, h)?;
        }
        if self.categories[CAT_CALLS] {
            self.trace_step(current, h);
        }
        // Model::do_step leaves the model as it was when it refuses a step; a step size it
        // refuses (not finite and > 0) is reported as the argument it is.
        let r = if EARLY {
            self.now.model.do_step_until_event(current, h)
        } else {
            self.now.model.do_step(current, h).map(|()| h)
        };
        match r {
            Err(e) => {
                return Err(self
                    .check_step(current, h)
                    .err()
                    .unwrap_or_else(|| step_failed(t, e)))
            }
            Ok(reached) if EARLY && reached < h => {
                self.now.time = current + reached;
                return Ok(true);
            }
            Ok(_) => {}
        }
        self.now.time = end;
        Ok(false)
    }

    /// fmi2DoStep's arguments, exactly: a few ulps of slack on the time and the stop time, as
    /// masters accumulate time by sums.
    #[cold]
    #[inline(never)]
    fn check_step(&self, current: f64, h: f64) -> CallResult {
        let function = "fmi2DoStep";
        let t = self.now.time;
        if !(h.is_finite() && h > 0.0) {
            return Err(error(format!(
                "{function}: communicationStepSize = {} must be finite and > 0",
                Num(h)
            )));
        }
        if !current.is_finite() {
            return Err(error(format!(
                "{function}: currentCommunicationPoint = {} is not finite",
                Num(current)
            )));
        }
        let tol = 64.0 * f64::EPSILON * t.abs().max(current.abs()).max(h).max(1e-300);
        if (current - t).abs() > tol {
            let what = if current > t { "a gap" } else { "an overlap" };
            return Err(error(format!(
                "{function}: currentCommunicationPoint = {} does not match the FMU's time {} ({what} of {} s)",
                Num(current),
                Num(t),
                Num((current - t).abs())
            )));
        }
        let end = current + h;
        if !end.is_finite() {
            return Err(error(format!(
                "{function}: currentCommunicationPoint + communicationStepSize = {} + {} is not finite",
                Num(current),
                Num(h)
            )));
        }
        if let Some(stop) = self.now.stop_time {
            if end > stop + 64.0 * f64::EPSILON * stop.abs().max(h) {
                return Err(error(format!(
                    "{function}: a step to {} passes the stopTime {}",
                    Num(end),
                    Num(stop)
                )));
            }
        }
        Ok(())
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime; other kinds are fmi2Discard.
    pub fn get_real_status(&mut self, kind: i32, out: &mut f64) -> CallResult {
        self.require_kind("fmi2GetRealStatus", Kind::CoSimulation)?;
        self.require("fmi2GetRealStatus", allowed::STATUS)?;
        if kind == 2 {
            // A refused step does not move the time: it is the last successful one.
            *out = self.now.time;
            Ok(())
        } else {
            Err(discard(format!(
                "fmi2GetRealStatus: status kind {kind} has no Real value"
            )))
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated (the slave never asks to end early).
    pub fn get_boolean_status(&mut self, kind: i32, out: &mut i32) -> CallResult {
        self.require_kind("fmi2GetBooleanStatus", Kind::CoSimulation)?;
        self.require("fmi2GetBooleanStatus", allowed::STATUS)?;
        if kind == 3 {
            *out = 0;
            Ok(())
        } else {
            Err(discard(format!(
                "fmi2GetBooleanStatus: status kind {kind} has no Boolean value"
            )))
        }
    }

    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: steps are never asynchronous,
    /// so there is no pending status to report: fmi2Discard, as the standard prescribes for a
    /// status the slave cannot give.
    pub fn get_other_status(&mut self, function: &str, kind: i32) -> CallResult {
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::STATUS)?;
        Err(discard(format!(
            "{function}: status kind {kind} is not available (fmi2DoStep never returns fmi2Pending)"
        )))
    }

    /// Refuses a state of the other interface.
    pub fn check_kind(&self, function: &str, s: &Snapshot<M>) -> CallResult {
        if s.kind != self.kind {
            return Err(error(format!(
                "{function}: the state was saved from a {:?} instance; this one is {:?}",
                s.kind, self.kind
            )));
        }
        if s.kind == Kind::CoSimulation && s.state == State::EventMode && !self.cs.event_mode_used {
            return Err(error(format!(
                "{function}: the state was saved in Event Mode; this co-simulation instance does not use Event Mode (eventModeUsed)"
            )));
        }
        Ok(())
    }

    /// fmi2GetFMUstate: a copy of the instance's state.
    pub fn get_state(&self) -> Result<Snapshot<M>, Failure> {
        self.require("fmi2GetFMUstate", allowed::ANY)?;
        let mut s = self.now.clone();
        s.state = self.state;
        Ok(s)
    }

    /// fmi2SetFMUstate: restores a copy (also out of the Error state).
    pub fn set_state(&mut self, s: &Snapshot<M>) -> CallResult {
        self.require("fmi2SetFMUstate", allowed::ANY)?;
        self.check_kind("fmi2SetFMUstate", s)?;
        self.now = s.clone();
        self.enter(s.state);
        self.earliest = s.time;
        self.last_step = f64::NEG_INFINITY;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Api;

    /// Whole names are translated, the rest of the text is kept byte for byte.
    #[test]
    fn fmi3_messages_name_fmi3_functions() {
        let cases = [
            ("fmi2DoStep: h = 0", "fmi3DoStep: h = 0"),
            (
                "after fmi2Error only fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance",
                "after fmi3Error only fmi3SetFMUState, fmi3Reset and fmi3FreeInstance",
            ),
            ("fmi2GetReal(vr 3)", "fmi3GetFloat64(vr 3)"),
            ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
            ("no name here", "no name here"),
            ("fmi2", "fmi3"),
            ("fmi", "fmi"),
            ("é fmi2SetIntegerü, fmi2Get", "é fmi3SetInt64ü, fmi3Get"),
            ("xfmi2CoSimulation.", "xfmi3InstantiateCoSimulation."),
        ];
        for (fmi2, fmi3) in cases {
            assert_eq!(Api::Fmi3.translate(fmi2), fmi3);
            assert_eq!(Api::Fmi2.translate(fmi2), fmi2);
        }
    }
}
