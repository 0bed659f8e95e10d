//! One FMU instance: the standard's state machines and what each call does to an instance.
//! Safe Rust: the export layer (`ffi.rs`, `boundary.rs`) has already turned every pointer into
//! a checked slice or string. By concern:
//!
//! - here: the instance, its machine states and its life cycle (instantiation, setup,
//!   initialization, terminate, reset);
//! - `allowed.rs`: which calls each state allows (the standard's state tables), and the checks;
//! - `log.rs`: log categories, failures and their status, tracing, FMI 3.0's names;
//! - `values.rs`: get and set through the variable table;
//! - `derivatives.rs`: input and output derivatives, directional and adjoint derivatives;
//! - `step.rs`: co-simulation steps and status;
//! - `exchange.rs`: the model-exchange state machine (time, states, events);
//! - `snapshot.rs`: FMU states, taken, restored and serialized;
//! - `fmi3.rs`: what FMI 3.0 adds (its typed get and set, Step Mode, early return).

pub mod allowed;
mod derivatives;
mod exchange;
mod fmi3;
mod log;
mod snapshot;
mod step;
mod values;
pub use exchange::EventInfo;
pub use fmi3::StepEnd;
use log::CAT_CALLS;
pub use log::{discard, error, error_verbatim, CallResult, Failure, LogSink, LOG_CATEGORIES};
use step::step_limit;

use super::model::{Mode, Model};
use crate::num::Num;
use crate::variables::BaseType;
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
    // The call under way logged a warning: it returns fmi2Warning (whatever the logging
    // switches say).
    warned: bool,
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
            warned: false,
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
        // An initial state already beyond the model's limits is reported at once.
        self.watch("fmi2ExitInitializationMode");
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
}
