//! The reference model of the FMI 2.0 state machines, co-simulation (section 4.2.4) and model
//! exchange (section 3.2.3), and of the FMI 3.0 ones (sections 2.3, 3.2, 4.2: [`Iface`],
//! [`Call3`]), that the robustness tests and the fuzz targets (fuzz/) predict the FMU's answers
//! with: which calls each state allows, where each call leads, which variable of a model
//! description may be set when, and which times fmi2SetTime (fmi3SetTime) may set. It reads the
//! facts of the variables from modelDescription.xml, as a master does, not from the FMU's
//! variable table.

/// The interface an instance was made for (fmi2Type).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// fmi2ModelExchange.
    ModelExchange,
    /// fmi2CoSimulation.
    CoSimulation,
}

impl Kind {
    /// fmi2Type's value.
    pub fn fmi_type(self) -> i32 {
        match self {
            Kind::ModelExchange => 0,
            Kind::CoSimulation => 1,
        }
    }
}

/// The states of both machines (fmi2Fatal ends an instance and is never predicted). `Step`
/// is co-simulation's; `Event` and `Continuous` (Event Mode, Continuous-Time Mode) are model
/// exchange's; the others are shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum S {
    /// Instantiated: after instantiation or a reset.
    Instantiated,
    /// Initialization Mode.
    Init,
    /// Co-simulation: stepping (FMI 3.0: Step Mode).
    Step,
    /// Event Mode.
    Event,
    /// Continuous-Time Mode.
    Continuous,
    /// Terminated.
    Terminated,
    /// Error: after a call answered fmi2Error (FMI 3.0 enters Terminated instead).
    Error,
}

/// The calls, grouped by the states that allow them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// fmi2SetupExperiment.
    SetupExperiment,
    /// fmi2EnterInitializationMode.
    EnterInit,
    /// fmi2ExitInitializationMode.
    ExitInit,
    /// fmi2Terminate.
    Terminate,
    /// fmi2Reset.
    Reset,
    /// fmi2GetReal/Integer/Boolean/String, fmi2GetDirectionalDerivative.
    Get,
    /// fmi2SetReal/Integer/Boolean/String (which variables: [`Var::settable_in`]).
    Set,
    /// fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate, the serialization calls.
    FmuState,
    /// fmi2SetDebugLogging.
    SetDebugLogging,
    // Co-simulation only.
    /// fmi2DoStep (and fmi2CancelStep, which is never allowed: steps are synchronous).
    DoStep,
    /// fmi2SetRealInputDerivatives.
    SetInputDerivatives,
    /// fmi2GetRealOutputDerivatives.
    GetOutputDerivatives,
    /// fmi2GetStatus, fmi2GetRealStatus and the other status queries.
    Status,
    // Model exchange only.
    /// fmi2EnterEventMode.
    EnterEvent,
    /// fmi2SetTime.
    SetTime,
    /// fmi2NewDiscreteStates.
    NewDiscrete,
    /// fmi2EnterContinuousTimeMode.
    EnterContinuous,
    /// fmi2SetContinuousStates.
    SetStates,
    /// fmi2CompletedIntegratorStep.
    CompletedStep,
    /// fmi2GetContinuousStates, fmi2GetEventIndicators.
    GetStates,
    /// fmi2GetDerivatives.
    GetDerivatives,
    /// fmi2GetNominalsOfContinuousStates.
    GetNominals,
}

impl Call {
    /// The interface the call belongs to; None for the calls both have. An instance of the
    /// other interface refuses it with fmi2Error.
    pub fn interface(self) -> Option<Kind> {
        use Call::*;
        match self {
            DoStep | SetInputDerivatives | GetOutputDerivatives | Status => {
                Some(Kind::CoSimulation)
            }
            EnterEvent | SetTime | NewDiscrete | EnterContinuous | SetStates | CompletedStep
            | GetStates | GetDerivatives | GetNominals => Some(Kind::ModelExchange),
            _ => None,
        }
    }
}

impl S {
    /// The states a host can bring an instance of interface `k` to, in the order it reaches
    /// them (Fatal needs a failure of the FMU itself).
    pub fn of(k: Kind) -> &'static [S] {
        use S::*;
        match k {
            Kind::CoSimulation => &[Instantiated, Init, Step, Terminated, Error],
            Kind::ModelExchange => &[Instantiated, Init, Event, Continuous, Terminated, Error],
        }
    }

    /// Whether the state allows the call in an instance of interface `k`.
    pub fn allows(self, k: Kind, c: Call) -> bool {
        c.interface().is_none_or(|i| i == k) && self.in_table(c)
    }

    /// The state tables of both interfaces (a call of one interface is never reached in the
    /// states only the other has).
    fn in_table(self, c: Call) -> bool {
        use Call::*;
        use S::*;
        match c {
            SetupExperiment | EnterInit => self == Instantiated,
            ExitInit => self == Init,
            DoStep => self == Step,
            Terminate => matches!(self, Step | Event | Continuous),
            Get => matches!(self, Init | Step | Event | Continuous | Terminated | Error),
            Set => matches!(self, Instantiated | Init | Step | Event | Continuous),
            SetInputDerivatives => matches!(self, Instantiated | Init | Step),
            GetOutputDerivatives => matches!(self, Step | Terminated | Error),
            Status => matches!(self, Step | Terminated),
            Reset | FmuState | SetDebugLogging => true,
            EnterEvent | SetTime => matches!(self, Event | Continuous),
            NewDiscrete | EnterContinuous => self == Event,
            SetStates | CompletedStep => self == Continuous,
            GetStates => matches!(self, Init | Event | Continuous | Terminated | Error),
            GetDerivatives => matches!(self, Event | Continuous | Terminated | Error),
            GetNominals => matches!(self, Instantiated | Event | Continuous | Terminated | Error),
        }
    }

    /// The state after the call answered `status` in an instance of interface `k`
    /// (fmi2SetFMUstate's target state is the saved one: the caller knows it).
    pub fn after(self, k: Kind, c: Call, status: i32) -> S {
        match status {
            // fmi2OK, fmi2Warning, fmi2Discard: the call took effect (or changed nothing).
            0..=2 => match c {
                Call::EnterInit => S::Init,
                Call::ExitInit => match k {
                    Kind::CoSimulation => S::Step,
                    Kind::ModelExchange => S::Event,
                },
                Call::EnterEvent => S::Event,
                Call::EnterContinuous => S::Continuous,
                Call::Terminate => S::Terminated,
                Call::Reset => S::Instantiated,
                _ => self,
            },
            _ => S::Error,
        }
    }
}

/// The status codes the answers below compare (the same in FMI 2.0 and 3.0).
const OK: i32 = 0;
const WARNING: i32 = 1;

impl Call {
    /// Whether the call may answer fmi2Warning where the reference predicts fmi2OK: after it
    /// the model checks its state against its limits (the end of initialisation, a step, a
    /// completed integrator step, an event update), and the first roll or pitch angle beyond
    /// the small-angle limit in a run is reported so, the call having done what fmi2OK says.
    pub fn may_warn(self) -> bool {
        matches!(
            self,
            Call::ExitInit | Call::DoStep | Call::CompletedStep | Call::NewDiscrete
        )
    }
}

impl Call3 {
    /// As [`Call::may_warn`], for FMI 3.0.
    pub fn may_warn(self) -> bool {
        matches!(
            self,
            Call3::ExitInit | Call3::DoStep | Call3::CompletedStep | Call3::UpdateDiscrete
        )
    }
}

impl S {
    /// Whether `got` is the answer the reference predicts (`predicted`) to call `c` in this
    /// state of an instance of interface `k`: that answer, or fmi2Warning for an fmi2OK of a
    /// call the state allows and that may warn ([`Call::may_warn`]).
    pub fn answers(self, k: Kind, c: Call, predicted: i32, got: i32) -> bool {
        got == predicted || (predicted == OK && got == WARNING && c.may_warn() && self.allows(k, c))
    }

    /// As [`S::answers`], for FMI 3.0 call `c` in interface `i`.
    pub fn answers3(self, i: Iface, c: Call3, predicted: i32, got: i32) -> bool {
        got == predicted
            || (predicted == OK && got == WARNING && c.may_warn() && self.allows3(i, c))
    }
}

/// A status query of co-simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Query {
    /// fmi2GetStatus.
    Status,
    /// fmi2GetRealStatus.
    Real,
    /// fmi2GetIntegerStatus.
    Integer,
    /// fmi2GetBooleanStatus.
    Boolean,
    /// fmi2GetStringStatus.
    String,
}

impl Query {
    /// The answer to a query of status kind `kind` where the state allows it: fmi2OK for the
    /// two the FMU reports (fmi2LastSuccessfulTime as a Real, fmi2Terminated as a Boolean),
    /// fmi2Discard for every other (steps are never asynchronous).
    pub fn answer(self, kind: i32) -> i32 {
        match (self, kind) {
            (Query::Real, 2) | (Query::Boolean, 3) => 0,
            _ => 2,
        }
    }
}

/// The times the reference follows: the instance's time and, in model exchange, the earliest
/// time fmi2SetTime may set (the time of initialisation, of the last fmi2NewDiscreteStates or
/// fmi2CompletedIntegratorStep, of a restored state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// The instance's time.
    pub t: f64,
    /// Model exchange: the earliest time fmi2SetTime may set.
    pub earliest: f64,
}

impl Clock {
    /// After fmi2Instantiate or fmi2Reset.
    pub const FRESH: Clock = Clock {
        t: 0.0,
        earliest: f64::NEG_INFINITY,
    };

    /// Whether `t` is a valid argument of fmi2SetTime: finite and not before the earliest.
    pub fn settable(&self, t: f64) -> bool {
        t.is_finite() && t >= self.earliest
    }

    /// The clock after call `c` answered fmi2OK; `to` is the time it set (fmi2SetupExperiment's
    /// start, fmi2SetTime's time, the end of fmi2DoStep's step), ignored for the others.
    pub fn after(self, c: Call, to: f64) -> Clock {
        match c {
            Call::SetupExperiment | Call::SetTime | Call::DoStep => Clock { t: to, ..self },
            Call::ExitInit | Call::NewDiscrete | Call::CompletedStep => Clock {
                earliest: self.t,
                ..self
            },
            Call::Reset => Clock::FRESH,
            _ => self,
        }
    }

    /// The clock of a restored FMU state saved at this clock: its time, which is also the
    /// earliest fmi2SetTime may set.
    pub fn restored(self) -> Clock {
        Clock {
            t: self.t,
            earliest: self.t,
        }
    }
}

/// A variable's base type as a master sees it in the description.
#[derive(Clone, Debug, PartialEq)]
pub enum Ty {
    /// Real.
    Real,
    /// Integer.
    Integer,
    /// Boolean.
    Boolean,
    /// String.
    String,
    /// With the values of its type's items.
    Enumeration(Vec<i32>),
}

impl Ty {
    /// The slot of the value-reference space: fmi2GetInteger serves Integer and Enumeration.
    pub fn slot(&self) -> usize {
        match self {
            Ty::Real => 0,
            Ty::Integer | Ty::Enumeration(_) => 1,
            Ty::Boolean => 2,
            Ty::String => 3,
        }
    }
}

/// One ScalarVariable of the description.
#[derive(Clone, Debug)]
pub struct Var {
    /// The name attribute.
    pub name: String,
    /// The valueReference attribute.
    pub vr: u32,
    /// The type element.
    pub ty: Ty,
    /// The causality attribute (its default, local, where there is none).
    pub causality: String,
    /// The variability attribute (its default, continuous, where there is none).
    pub variability: String,
    /// The start attribute, where there is one.
    pub start: Option<String>,
    /// The initial attribute, where there is one.
    pub initial: Option<String>,
    /// The 1-based index (in the description's order) of the state this Real is the
    /// derivative of, where it is one.
    pub derivative: Option<usize>,
}

impl Var {
    /// Whether a set of this variable is allowed in state `s` (FMI 2.0, sections 4.2.4 and
    /// 3.2.3: inputs whenever sets are, but in Continuous-Time Mode only the continuous Real
    /// ones, as discrete variables change at events only (no fmi2SetInteger/Boolean/String
    /// there); tunable parameters in every state that allows sets but Continuous-Time Mode;
    /// fixed parameters before the end of initialisation; outputs, calculated parameters,
    /// states and derivatives never).
    pub fn settable_in(&self, s: S) -> bool {
        s.in_table(Call::Set)
            && match self.causality.as_str() {
                "input" => {
                    s != S::Continuous || (self.ty == Ty::Real && self.variability == "continuous")
                }
                "parameter" if self.variability == "tunable" => s != S::Continuous,
                "parameter" => matches!(s, S::Instantiated | S::Init),
                _ => false,
            }
    }

    /// Whether fmi2SetRealInputDerivatives takes this variable: a Real input, except the ground
    /// rates zdot_* of the interface, which are themselves the slopes of z_* and take no
    /// derivative (the model uses no second derivative of the ground).
    pub fn takes_input_derivative(&self) -> bool {
        self.causality == "input" && self.ty == Ty::Real && !self.name.starts_with("zdot_")
    }
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

/// The variables of a modelDescription.xml.
pub struct Description {
    /// The guid attribute (FMI 3.0: the instantiationToken).
    pub guid: String,
    /// The variables, in the description's order.
    pub vars: Vec<Var>,
    /// numberOfEventIndicators (model exchange's ni).
    pub event_indicators: usize,
}

impl Description {
    /// Reads the GUID, the enumeration types and the variables.
    pub fn parse(xml: &str) -> Description {
        let root = xml
            .find("<fmiModelDescription")
            .expect("fmiModelDescription");
        let guid = attr(&xml[root..], "guid").expect("guid");
        let event_indicators = attr(&xml[root..], "numberOfEventIndicators")
            .map_or(0, |n| n.parse().expect("numberOfEventIndicators"));
        let mut types: Vec<(String, Vec<i32>)> = vec![];
        for chunk in xml.split("<SimpleType").skip(1) {
            let chunk = &chunk[..chunk.find("</SimpleType>").unwrap_or(chunk.len())];
            let name = attr(chunk, "name").expect("SimpleType name");
            let items = chunk
                .split("<Item")
                .skip(1)
                .map(|it| attr(it, "value").expect("item value").parse().unwrap())
                .collect();
            types.push((name, items));
        }
        let mut vars = vec![];
        for chunk in xml.split("<ScalarVariable").skip(1) {
            let chunk = &chunk[..chunk.find("</ScalarVariable>").unwrap_or(chunk.len())];
            let head = &chunk[..chunk.find('>').unwrap_or(chunk.len())];
            let element = ["Real", "Integer", "Boolean", "Enumeration", "String"]
                .into_iter()
                .find(|t| chunk.contains(&format!("<{t}")))
                .expect("variable type");
            let body = &chunk[chunk.find(&format!("<{element}")).unwrap()..];
            let ty = match element {
                "Real" => Ty::Real,
                // A switch: an Integer with min and max, its values named in the description
                // (FMI 2.0 Enumerations are ignored by libcosim); the values it takes.
                "Integer" => match (attr(body, "min"), attr(body, "max")) {
                    (Some(lo), Some(hi)) => Ty::Enumeration(
                        (lo.parse().expect("min")..=hi.parse().expect("max")).collect(),
                    ),
                    _ => Ty::Integer,
                },
                "Boolean" => Ty::Boolean,
                "String" => Ty::String,
                _ => {
                    let declared = attr(body, "declaredType").expect("declaredType");
                    let items = types
                        .iter()
                        .find(|t| t.0 == declared)
                        .expect("declared enumeration type")
                        .1
                        .clone();
                    Ty::Enumeration(items)
                }
            };
            vars.push(Var {
                name: attr(head, "name").expect("name"),
                vr: attr(head, "valueReference")
                    .expect("valueReference")
                    .parse()
                    .expect("valueReference"),
                ty,
                causality: attr(head, "causality").unwrap_or_else(|| "local".into()),
                variability: attr(head, "variability").unwrap_or_else(|| "continuous".into()),
                start: attr(body, "start"),
                initial: attr(body, "initial").or_else(|| attr(head, "initial")),
                derivative: attr(body, "derivative").map(|i| i.parse().expect("derivative")),
            });
        }
        Description {
            guid,
            vars,
            event_indicators,
        }
    }

    /// The variable a value reference denotes for calls of the given slot (see [`Ty::slot`]).
    pub fn lookup(&self, slot: usize, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| v.ty.slot() == slot && v.vr == vr)
    }

    /// The variable of a name.
    pub fn by_name(&self, name: &str) -> &Var {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// The continuous states of model exchange, in the order of their derivatives (the
    /// order of the state vector); their number is nx.
    pub fn states(&self) -> Vec<&Var> {
        self.vars
            .iter()
            .filter_map(|v| v.derivative.map(|i| &self.vars[i - 1]))
            .collect()
    }

    /// The derivatives of the continuous states, in their order.
    pub fn derivatives(&self) -> Vec<&Var> {
        self.vars
            .iter()
            .filter(|v| v.derivative.is_some())
            .collect()
    }

    /// The variables of one slot.
    pub fn of_slot(&self, slot: usize) -> Vec<&Var> {
        self.vars.iter().filter(|v| v.ty.slot() == slot).collect()
    }
}

// ---------------------------------------------------------------------------------------------
// FMI 3.0 (sections 2.3, 3.2 and 4.2 of the standard): its own state tables on the same states
// and clock. There is no Error state: a call that returns fmi3Error puts the instance in
// Terminated ("If any function called in super state FMU State Settable returns fmi3Error, the
// FMU enters state Terminated"). Co-simulation with eventModeUsed has Event Mode too.

/// An FMI 3.0 interface: model exchange, or co-simulation with or without eventModeUsed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Iface {
    /// Model exchange.
    ModelExchange,
    /// Co-simulation.
    CoSimulation {
        /// eventModeUsed.
        event_mode: bool,
    },
}

impl Iface {
    /// The states a host can bring an instance of this interface to.
    pub fn states(self) -> &'static [S] {
        use S::*;
        match self {
            Iface::ModelExchange => &[Instantiated, Init, Event, Continuous, Terminated],
            Iface::CoSimulation { event_mode: true } => {
                &[Instantiated, Init, Event, Step, Terminated]
            }
            Iface::CoSimulation { event_mode: false } => &[Instantiated, Init, Step, Terminated],
        }
    }
}

/// The FMI 3.0 calls, grouped by the states that allow them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call3 {
    /// fmi3EnterInitializationMode.
    EnterInit,
    /// fmi3ExitInitializationMode.
    ExitInit,
    /// fmi3Terminate.
    Terminate,
    /// fmi3Reset.
    Reset,
    /// fmi3Get{Float64, Int32, Int64, Boolean} (and the types the model has none of).
    Get,
    /// fmi3Set{...} (which variables: [`Var::settable_in3`]).
    Set,
    /// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
    Jacobian,
    /// The FMU-state functions, fmi3SetDebugLogging, the variable dependencies: every state.
    Anywhere,
    // Model exchange.
    /// fmi3EnterEventMode.
    EnterEvent,
    /// fmi3UpdateDiscreteStates.
    UpdateDiscrete,
    /// fmi3EnterContinuousTimeMode.
    EnterContinuous,
    /// fmi3SetTime.
    SetTime,
    /// fmi3SetContinuousStates.
    SetStates,
    /// fmi3CompletedIntegratorStep.
    CompletedStep,
    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators.
    GetStates,
    /// fmi3GetNominalsOfContinuousStates.
    GetNominals,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    Counts,
    // Co-simulation.
    /// fmi3DoStep.
    DoStep,
    /// fmi3EnterStepMode.
    EnterStep,
    /// fmi3GetOutputDerivatives.
    GetOutputDerivatives,
    /// Functions of what the FMU does not have (Configuration Mode: no structural parameters;
    /// clocks; fmi3EvaluateDiscreteStates: providesEvaluateDiscreteStates = false): never
    /// allowed.
    Absent,
}

impl S {
    /// Whether state `self` of an instance of interface `i` allows FMI 3.0 call `c`.
    pub fn allows3(self, i: Iface, c: Call3) -> bool {
        use Call3::*;
        use S::*;
        let me = i == Iface::ModelExchange;
        let cs = !me;
        let ev = i == Iface::CoSimulation { event_mode: true };
        match c {
            EnterInit => self == Instantiated,
            ExitInit => self == Init,
            // The super state Initialized.
            Terminate => matches!(self, Event | Continuous | Step),
            Reset | Anywhere => true,
            Get => self != Error,
            Set => matches!(self, Instantiated | Init | Event | Continuous | Step),
            Jacobian => matches!(self, Init | Event | Continuous | Step | Terminated),
            EnterEvent => (me && self == Continuous) || (ev && self == Step),
            UpdateDiscrete => (me || ev) && self == Event,
            EnterContinuous => me && self == Event,
            SetTime | SetStates | CompletedStep => me && self == Continuous,
            GetStates | GetNominals => me && matches!(self, Init | Event | Continuous | Terminated),
            Counts => me && matches!(self, Instantiated | Event),
            DoStep => cs && self == Step,
            EnterStep => ev && self == Event,
            GetOutputDerivatives => cs && matches!(self, Step | Terminated),
            Absent => false,
        }
    }

    /// The state after FMI 3.0 call `c` answered `status` (fmi3SetFMUState's target is the
    /// saved state: the caller knows it). fmi3Error leads to Terminated.
    pub fn after3(self, i: Iface, c: Call3, status: i32) -> S {
        match status {
            0..=2 => match c {
                Call3::EnterInit => S::Init,
                Call3::ExitInit => match i {
                    Iface::CoSimulation { event_mode: false } => S::Step,
                    _ => S::Event,
                },
                Call3::EnterEvent => S::Event,
                Call3::EnterContinuous => S::Continuous,
                Call3::EnterStep => S::Step,
                Call3::Terminate => S::Terminated,
                Call3::Reset => S::Instantiated,
                _ => self,
            },
            _ => S::Terminated,
        }
    }
}

/// The times of the FMI 3.0 reference: the instance's time, and what fmi3SetTime may not go
/// back before (section 3.2.1): the start time, the time of the last fmi3EnterEventMode (or of
/// entering Event Mode at the end of initialisation), the time of the second last
/// fmi3CompletedIntegratorStep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock3 {
    /// The instance's time.
    pub t: f64,
    /// The start time (of fmi3EnterInitializationMode).
    pub start: f64,
    /// The time of the last fmi3EnterEventMode, or of Event Mode entered at the end of initialisation.
    pub event: f64,
    /// The times of the last and the second last fmi3CompletedIntegratorStep.
    pub steps: [f64; 2],
}

impl Clock3 {
    /// After instantiation or fmi3Reset.
    pub const FRESH: Clock3 = Clock3 {
        t: 0.0,
        start: f64::NEG_INFINITY,
        event: f64::NEG_INFINITY,
        steps: [f64::NEG_INFINITY; 2],
    };

    /// The earliest time fmi3SetTime may set.
    pub fn earliest(&self) -> f64 {
        self.start.max(self.event).max(self.steps[1])
    }

    /// Whether `t` is a valid argument of fmi3SetTime.
    pub fn settable(&self, t: f64) -> bool {
        t.is_finite() && t >= self.earliest()
    }

    /// The clock after call `c` answered fmi3OK; `to` is the time it set
    /// (fmi3EnterInitializationMode's start, fmi3SetTime's time, where fmi3DoStep ended).
    pub fn after(self, c: Call3, to: f64) -> Clock3 {
        match c {
            Call3::EnterInit => Clock3 {
                t: to,
                start: to,
                ..self
            },
            Call3::SetTime | Call3::DoStep => Clock3 { t: to, ..self },
            // (The completed steps that count are those since the last event: one before it
            // cannot take fmi3SetTime back past the event.)
            Call3::ExitInit | Call3::EnterEvent => Clock3 {
                event: self.t,
                steps: [f64::NEG_INFINITY; 2],
                ..self
            },
            Call3::CompletedStep => Clock3 {
                steps: [self.t, self.steps[0]],
                ..self
            },
            Call3::Reset => Clock3::FRESH,
            _ => self,
        }
    }

    /// The clock of a restored FMU state saved at this clock: the standard leaves open what it
    /// may go back to; the reference takes the restored time itself (nothing before it).
    pub fn restored(self) -> Clock3 {
        Clock3 {
            t: self.t,
            start: self.t,
            event: self.t,
            steps: [self.t; 2],
        }
    }
}

impl Var {
    /// Whether an FMI 3.0 set of this variable (`state`: a continuous state) is allowed in
    /// state `s` of interface `i` (sections 2.3 and 3.2: in Instantiated the variables with initial exact or approx; in
    /// Initialization Mode those with initial exact and the inputs; in Event and Step Mode the
    /// inputs and tunable parameters, and in model exchange the continuous states; in
    /// Continuous-Time Mode the continuous inputs and the continuous states).
    pub fn settable_in3(&self, s: S, i: Iface, state: bool) -> bool {
        let input = self.causality == "input";
        let tunable = self.causality == "parameter" && self.variability == "tunable";
        let me_state = i == Iface::ModelExchange && state;
        let initial = self.initial.as_deref();
        match s {
            S::Instantiated => {
                matches!(initial, Some("exact" | "approx")) && self.variability != "constant"
            }
            S::Init => initial == Some("exact") || input,
            S::Event | S::Step => input || tunable || me_state,
            S::Continuous => (input && self.variability == "continuous") || me_state,
            _ => false,
        }
    }
}

impl Description {
    /// Reads an FMI 3.0 description: the instantiation token (as `guid`), the variables
    /// (Float64 as Real, Int32 as Integer, Enumeration with its type's items, Boolean), each
    /// derivative's state (as the 1-based index of [`Var::derivative`]), the event indicators.
    pub fn parse3(xml: &str) -> Description {
        let root = xml
            .find("<fmiModelDescription")
            .expect("fmiModelDescription");
        let guid = attr(&xml[root..], "instantiationToken").expect("instantiationToken");
        let mut types: Vec<(String, Vec<i32>)> = vec![];
        for chunk in xml.split("<EnumerationType").skip(1) {
            let chunk = &chunk[..chunk.find("</EnumerationType>").unwrap_or(chunk.len())];
            let name = attr(chunk, "name").expect("EnumerationType name");
            let items = chunk
                .split("<Item")
                .skip(1)
                .map(|it| attr(it, "value").expect("item value").parse().unwrap())
                .collect();
            types.push((name, items));
        }
        let mv = xml.find("<ModelVariables>").expect("ModelVariables");
        let end = xml.find("</ModelVariables>").expect("ModelVariables end");
        let mut vars = vec![];
        let mut derivative_of = vec![];
        for chunk in xml[mv..end].split('<').skip(1) {
            let element = chunk.split([' ', '>', '/']).next().unwrap_or("");
            let ty = match element {
                "Float64" => Ty::Real,
                "Int32" => Ty::Integer,
                "Boolean" => Ty::Boolean,
                "String" => Ty::String,
                "Enumeration" => {
                    let declared = attr(chunk, "declaredType").expect("declaredType");
                    Ty::Enumeration(
                        types
                            .iter()
                            .find(|t| t.0 == declared)
                            .expect("declared enumeration type")
                            .1
                            .clone(),
                    )
                }
                _ => continue,
            };
            derivative_of
                .push(attr(chunk, "derivative").map(|v| v.parse::<u32>().expect("derivative")));
            vars.push(Var {
                name: attr(chunk, "name").expect("name"),
                vr: attr(chunk, "valueReference")
                    .expect("valueReference")
                    .parse()
                    .expect("valueReference"),
                ty,
                causality: attr(chunk, "causality").unwrap_or_else(|| "local".into()),
                variability: attr(chunk, "variability").unwrap_or_else(|| {
                    if element == "Float64" {
                        "continuous"
                    } else {
                        "discrete"
                    }
                    .into()
                }),
                start: attr(chunk, "start"),
                initial: attr(chunk, "initial"),
                derivative: None,
            });
        }
        for (k, d) in derivative_of.into_iter().enumerate() {
            vars[k].derivative = d.map(|vr| {
                1 + vars
                    .iter()
                    .position(|v| v.vr == vr && v.ty == Ty::Real)
                    .expect("the derivative's state")
            });
        }
        let event_indicators = xml.matches("<EventIndicator ").count();
        Description {
            guid,
            vars,
            event_indicators,
        }
    }
}
