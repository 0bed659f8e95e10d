//! The rover as an FMI model: its variable table, units, enumerations, and the glue between
//! FMI values and [`crate::model::Rover`].

use crate::fmi2::serial::{Reader, Writer};
use crate::fmi2::{EventUpdate, Mode, Model};
use crate::model::exchange::MeRate;
use crate::model::validity::SMALL_ANGLE;
use crate::model::{
    Contact, Coupling, FrontMount, Outputs, Params, QuietRun, Rover, RoverState, Solver, VecU,
    VecX, NU, NX, QUIET_STEPS,
};
use crate::variables::Causality::{self, CalculatedParameter, Input, Local, Output, Parameter};
use crate::variables::Initial::{Calculated, Exact};
use crate::variables::Variability::{Continuous, Discrete, Fixed, Tunable};
use crate::variables::{text, Access, DisplayUnit, EnumItem, EnumType, ModelInfo, Unit, Variable};
use std::sync::OnceLock;

/// The rover behind the FMI layer: the parameters as set, the inputs set before
/// initialisation, and the simulated rover once the parameters were accepted.
#[derive(Clone, Debug)]
pub struct RoverFmu {
    params: Params,
    // Inputs and slopes set before fmi2ExitInitializationMode: present from the start.
    staged_u: VecU,
    staged_ud: VecU,
    rover: Option<Rover>,
    // Before initialisation: the rover must be rebuilt from params and the staged inputs.
    stale: bool,
    initialized: bool,
    // After initialisation: a tunable parameter was set; it acts from the next step.
    pending: bool,
    out: Outputs,
    out_valid: bool,
    // Bilateral contact: whether a negative wheel load was reported in this run.
    warned: bool,
    // Whether an angle beyond the small-angle limit was reported in this run.
    angle_warned: bool,
    // A warning for the FMI logger, taken by the layer after the step.
    warning: Option<String>,
    // The interface and mode (model exchange: inputs are continuous signals between events).
    mode: Mode,
    // Model exchange: the right-hand side kept through Continuous-Time Mode (cleared on every
    // mode change and new rover, as only there may the parameters or contact state change).
    me_rate: MeRate,
}

/// A refused step's message.
#[cold]
#[inline(never)]
fn refused(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl RoverFmu {
    fn with_params(params: Params) -> Self {
        RoverFmu {
            params,
            staged_u: VecU::zeros(),
            staged_ud: VecU::zeros(),
            rover: None,
            stale: true,
            initialized: false,
            pending: false,
            out: Outputs::default(),
            out_valid: false,
            warned: false,
            angle_warned: false,
            warning: None,
            mode: Mode::CoSimulation,
            me_rate: MeRate::default(),
        }
    }

    /// Bilateral contact: the first wheel load of the run below zero that the outputs show is
    /// reported once (the linear model pulls at the ground there; unilateral contact models it).
    #[cold]
    #[inline(never)]
    fn report_negative_load(&mut self) {
        const WHEELS: [&str; 4] = ["rear-left", "rear-right", "front-left", "front-right"];
        self.warned = true;
        let wheel = self.out.loads.iter().position(|&l| l < 0.0).unwrap_or(0);
        let load = self.out.loads[wheel];
        self.warning = Some(format!(
            "the {} wheel's load is {} N, below zero: the wheel would leave the ground, and the \
             linear (bilateral) model pulls it to the ground instead; contact = unilateral \
             (2) models wheels that push only",
            WHEELS[wheel],
            crate::num::Num(load)
        ));
    }

    /// The first time the roll or pitch angle exceeds [`SMALL_ANGLE`] in a run it is reported
    /// once: the model's small-angle linearisation stops holding there.
    #[cold]
    #[inline(never)]
    fn report_large_angle(&mut self, time: f64, [roll, pitch]: [f64; 2]) {
        use crate::num::Num;
        self.angle_warned = true;
        let (what, name, angle) = if roll.abs() > SMALL_ANGLE {
            ("roll", "theta_x", roll)
        } else {
            ("pitch", "theta_z", pitch)
        };
        self.warning = Some(format!(
            "at t = {} s the {what} angle {name} = {} rad ({} deg) is beyond {} rad: the model \
             is linear in the angles (sin theta = theta, off by 0.7 % at 0.2 rad and more \
             beyond), so its results are approximate from here on; they go on (reported once)",
            Num(time),
            Num(angle),
            Num(angle.to_degrees()),
            Num(SMALL_ANGLE)
        ));
    }

    fn touch(&mut self) {
        if self.initialized {
            self.pending = true;
        } else {
            self.stale = true;
        }
    }

    fn input(&self, i: usize) -> f64 {
        match (&self.rover, self.initialized) {
            (Some(r), true) => r.inputs()[i],
            _ => self.staged_u[i],
        }
    }

    /// The slope of input i in force: what the next step uses (before initialisation, the
    /// slope staged for the first step).
    fn slope(&self, i: usize) -> f64 {
        match (&self.rover, self.initialized) {
            (Some(r), true) => r.input_slopes()[i],
            _ => self.staged_ud[i],
        }
    }

    /// Sets the slope of input i over the coming step: fmi2SetRealInputDerivatives and the
    /// ground rates zdot_* both come here, so whichever was given last holds.
    fn set_slope(&mut self, i: usize, v: f64) {
        if self.initialized {
            if let Some(r) = self.rover.as_mut() {
                match self.mode {
                    Mode::CoSimulation => r.set_input_slope(i, v),
                    // Model exchange: the ground's rate now (what is read depends on it; the
                    // states do not), the contact state frozen between events.
                    Mode::Event => r.me_set_input_rate(i, v, false),
                    Mode::ContinuousTime => r.me_set_input_rate(i, v, true),
                }
            }
            self.out_valid = false;
        } else {
            self.staged_ud[i] = v;
            self.stale = true;
        }
    }

    // Hinted: the setters of the inputs call it, on the master's SetReal path.
    #[inline]
    fn set_input(&mut self, i: usize, v: f64) {
        // The rate kept for model exchange was made for the inputs before.
        self.me_rate.clear();
        if self.initialized {
            if let Some(r) = self.rover.as_mut() {
                match self.mode {
                    Mode::CoSimulation => r.set_input(i, v),
                    Mode::Event => r.me_set_input_at_event(i, v),
                    Mode::ContinuousTime => r.me_set_input(i, v),
                }
            }
            self.out_valid = false;
        } else {
            self.staged_u[i] = v;
            self.stale = true;
        }
    }

    /// The derivatives but for the usual call of [`Model::derivatives`]: in Continuous-Time
    /// Mode through (and making) the rate kept, elsewhere afresh.
    #[inline(never)]
    fn derivatives_made(&mut self, out: &mut [f64]) -> Result<(), String> {
        match &self.rover {
            Some(r) => {
                match <&mut [f64; NX]>::try_from(&mut *out) {
                    Ok(out) if self.mode == Mode::ContinuousTime => {
                        r.me_derivatives_cached(&mut self.me_rate, out)
                    }
                    _ => r.me_derivatives_into(out),
                }
                Ok(())
            }
            None => Err(refused("the model is not initialised")),
        }
    }

    /// A step after a change of tunable parameters: they act from this step on, and invalid
    /// ones refuse the step. A copy keeps the rover as it was if the step itself then fails.
    #[cold]
    #[inline(never)]
    fn step_with_new_params(&mut self, h: f64) -> Result<(), String> {
        let rover = self.rover.as_mut().ok_or("the model is not initialised")?;
        let mut r = rover.clone();
        r.set_params(self.params.clone())
            .map_err(|e| e.to_string())?;
        r.step(h).map_err(|e| e.to_string())?;
        *rover = r;
        self.pending = false;
        self.out_valid = false;
        Ok(())
    }

    fn build(&self) -> Result<Rover, String> {
        let mut r =
            Rover::with_inputs(self.params.clone(), self.staged_u).map_err(|e| e.to_string())?;
        // Finite parameters and inputs whose products overflow (an input of 1e300 m) would
        // start the rover from a state that is not a number.
        if !r.dynamic_state().xi.iter().all(|v| v.is_finite()) {
            return Err(
                "the initial state would not be finite (the inputs' start values are too large \
                 for the parameters)"
                    .into(),
            );
        }
        for i in 0..NU {
            if self.staged_ud[i] != 0.0 {
                r.set_input_slope(i, self.staged_ud[i]);
            }
        }
        Ok(r)
    }

    fn rover(&self) -> Result<&Rover, String> {
        self.rover
            .as_ref()
            .ok_or_else(|| "the model is not initialised".to_string())
    }

    /// Model exchange: continuous state i (0 before initialisation has built the rover).
    fn me_state(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.me_state()[i])
    }

    /// Model exchange: the derivative of continuous state i.
    fn me_derivative(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.me_derivatives()[i])
    }

    /// Model exchange: event indicator i, the switching function the contact law watches (N);
    /// 1 (no event) before the rover is built.
    fn event_indicator(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(1.0, |r| r.event_indicators()[i])
    }

    fn modal_f(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.modal().f[i])
    }

    fn modal_zeta(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.modal().zeta[i])
    }
}

const fn exps(kg: i32, m: i32, s: i32, rad: i32) -> [i32; 8] {
    [kg, m, s, 0, 0, 0, 0, rad]
}

const fn du(name: &'static str, factor: f64) -> DisplayUnit {
    DisplayUnit {
        name,
        factor,
        offset: 0.0,
    }
}

use crate::model::units::{FT, IN, LBF, SLUG};
const DEG: f64 = 180.0 / std::f64::consts::PI;

static UNITS: [Unit; 15] = [
    Unit {
        name: "kg",
        base: exps(1, 0, 0, 0),
        display: &[du("slug", 1.0 / SLUG)],
    },
    Unit {
        name: "kg.m2",
        base: exps(1, 2, 0, 0),
        display: &[du("slug.ft2", 1.0 / (SLUG * FT * FT))],
    },
    Unit {
        name: "m",
        base: exps(0, 1, 0, 0),
        display: &[du("ft", 1.0 / FT), du("in", 1.0 / IN)],
    },
    Unit {
        name: "m/s",
        base: exps(0, 1, -1, 0),
        display: &[du("ft/s", 1.0 / FT), du("in/s", 1.0 / IN)],
    },
    Unit {
        name: "m/s2",
        base: exps(0, 1, -2, 0),
        display: &[du("ft/s2", 1.0 / FT), du("g_n", 1.0 / 9.80665)],
    },
    Unit {
        name: "s",
        base: exps(0, 0, 1, 0),
        display: &[du("ms", 1000.0)],
    },
    Unit {
        name: "N",
        base: exps(1, 1, -2, 0),
        display: &[du("lbf", 1.0 / LBF)],
    },
    Unit {
        name: "N.m",
        base: exps(1, 2, -2, 0),
        display: &[du("lbf.ft", 1.0 / (LBF * FT))],
    },
    Unit {
        name: "N/m",
        base: exps(1, 0, -2, 0),
        display: &[du("lbf/ft", FT / LBF), du("lbf/in", IN / LBF)],
    },
    Unit {
        name: "N.s/m",
        base: exps(1, 0, -1, 0),
        display: &[du("lbf.s/ft", FT / LBF)],
    },
    Unit {
        name: "rad",
        base: exps(0, 0, 0, 1),
        display: &[du("deg", DEG)],
    },
    Unit {
        name: "rad/s",
        base: exps(0, 0, -1, 1),
        display: &[du("deg/s", DEG)],
    },
    Unit {
        name: "rad/s2",
        base: exps(0, 0, -2, 1),
        display: &[du("deg/s2", DEG)],
    },
    Unit {
        name: "Hz",
        base: exps(0, 0, -1, 0),
        display: &[du("cps", 1.0)],
    },
    Unit {
        name: "1",
        base: exps(0, 0, 0, 0),
        display: &[du("%", 100.0)],
    },
];

/// The values of the `FrontMount` switch.
static FRONT_MOUNT: EnumType = EnumType {
    name: "FrontMount",
    items: &[
        EnumItem {
            name: "pinned",
            value: 1,
            description: text!("Front axle pin-jointed to the frame (the thesis model)"),
        },
        EnumItem {
            name: "compliant",
            value: 2,
            description: text!("Spring k_2 and damper c_2 between frame and axle (Appendix B)"),
        },
    ],
};

/// The values of the `Coupling` switch.
static COUPLING: EnumType = EnumType {
    name: "Coupling",
    items: &[
        EnumItem {
            name: "thesis",
            value: 1,
            description: text!("Equations (15) of the thesis: no roll-pitch cross terms"),
        },
        EnumItem {
            name: "full",
            value: 2,
            description: text!(
                "Consistent four-wheel geometry with the rear pair's roll-pitch coupling"
            ),
        },
    ],
};

/// The values of the `Solver` switch.
static SOLVER: EnumType = EnumType {
    name: "Solver",
    items: &[
        EnumItem {
            name: "exact",
            value: 1,
            description: text!("Exact discrete map (matrix exponential), any step size"),
        },
        EnumItem {
            name: "euler",
            value: 2,
            description: text!("DYNAMO's forward Euler at solver_step (reproduces the thesis)"),
        },
    ],
};

/// The values of the `Contact` switch.
static CONTACT: EnumType = EnumType {
    name: "Contact",
    items: &[
        EnumItem {
            name: "bilateral",
            value: 1,
            description: text!("The thesis's linear wheels: a wheel whose load would fall below zero pulls at the ground"),
        },
        EnumItem {
            name: "unilateral",
            value: 2,
            description: text!("Wheels push and never pull: a support leaves the ground when its load reaches zero and touches down again"),
        },
    ],
};

static INFO: ModelInfo = ModelInfo {
    model_name: "MarsRover",
    description: text!("Ride dynamics (vertical, roll, pitch) of RPI's 0.4-scale Mars Roving Vehicle on four elastic wheels (Ryder, 1973)"),
    author: "MarsRover FMU project",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "MarsRover FMU project",
    license: "MIT",
    units: &UNITS,
    default_experiment: (0.0, 2.0, 0.001),
    documentation: include_str!("../docs/rover.md"),
};

macro_rules! param {
    ($vr:expr, $name:literal, $var:expr, $unit:expr, $disp:expr, $field:ident, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Parameter,
            variability: $var,
            initial: Exact,
            unit: Some($unit),
            display_unit: $disp,
            description: text!($desc),
            access: Access::Real(
                |m| m.params.$field,
                Some(|m, v| {
                    m.params.$field = v;
                    m.touch();
                }),
            ),
            depends_like: &[],
        }
    };
}

macro_rules! enum_param {
    ($vr:expr, $name:literal, $ty:ident, $t:ident, $field:ident, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Parameter,
            variability: Fixed,
            initial: Exact,
            unit: None,
            display_unit: None,
            description: text!($desc),
            access: Access::Enumeration(
                &$ty,
                |m| m.params.$field as i32,
                Some(|m, v| {
                    if let Some(x) = $t::from_i32(v) {
                        m.params.$field = x;
                        m.touch();
                    }
                }),
            ),
            depends_like: &[],
        }
    };
}

macro_rules! input {
    ($vr:expr, $name:literal, $unit:literal, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Input,
            variability: Continuous,
            initial: Exact,
            unit: Some($unit),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.input($i), Some(|m, v| m.set_input($i, v))),
            depends_like: &[],
        }
    };
}

macro_rules! ground_rate {
    ($vr:expr, $name:literal, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Input,
            variability: Continuous,
            initial: Exact,
            unit: Some("m/s"),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.slope($i), Some(|m, v| m.set_slope($i, v))),
            depends_like: &[],
        }
    };
}

macro_rules! output {
    ($vr:expr, $name:literal, $unit:literal, |$o:ident| $e:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Output,
            variability: Continuous,
            initial: Calculated,
            unit: Some($unit),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(
                |m| {
                    let $o = &m.out;
                    $e
                },
                None,
            ),
            depends_like: &[],
        }
    };
}

macro_rules! modal {
    ($vr:expr, $name:literal, $unit:literal, $f:ident, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: CalculatedParameter,
            variability: Tunable,
            initial: Calculated,
            unit: Some($unit),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.$f($i), None),
            depends_like: &[],
        }
    };
}

macro_rules! contact {
    ($vr:expr, $name:literal, $s:expr, $like:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Output,
            variability: Discrete,
            initial: Calculated,
            unit: None,
            display_unit: None,
            description: text!($desc),
            access: Access::Boolean(|m| m.out.contact[$s], None),
            // A support's flag follows its own load's sign.
            depends_like: $like,
        }
    };
}

/// A model-exchange variable (causality local): continuous state i (`me_state`) or its
/// derivative (`me_derivative`).
macro_rules! local {
    ($vr:expr, $name:literal, $unit:literal, $get:ident, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Local,
            variability: Continuous,
            initial: Calculated,
            unit: Some($unit),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.$get($i), None),
            depends_like: &[],
        }
    };
}

/// Model exchange: the continuous states (state, derivative), in state-vector order.
static STATES: [(&str, &str); NX] = [
    ("y", "der(y)"),
    ("theta_x", "der(theta_x)"),
    ("theta_z", "der(theta_z)"),
    ("s_y_dot", "der(s_y_dot)"),
    ("s_theta_x_dot", "der(s_theta_x_dot)"),
    ("s_theta_z_dot", "der(s_theta_z_dot)"),
    ("s_y_a", "der(s_y_a)"),
];

/// Table index of the first input, and of the first Real output (outputs follow in
/// [`Outputs::to_vector`] order).
const IN0: usize = 25;
const OUT0: usize = IN0 + NU;
/// Table index of the first ground rate, zdot_rl (the rates follow the order of z_rl..z_fr):
/// after the outputs, the modes, the contact switch and flags, so the earlier references stay.
const ZD0: usize = OUT0 + 19 + 6 + 4;
/// The ground rates: one per wheel input.
const N_ZD: usize = 4;
/// Table index of the first model-exchange state and derivative variable.
const ME0: usize = ZD0 + N_ZD;
/// Table index of the first event indicator (model exchange's switching functions).
const EV0: usize = ME0 + 4 + NX;
const N_VARS: usize = EV0 + crate::model::exchange::NZ;

/// The event indicators' variables, in the order of the event-indicator vector.
static EVENT_INDICATORS: [&str; crate::model::exchange::NZ] = [
    VARS[EV0].name,
    VARS[EV0 + 1].name,
    VARS[EV0 + 2].name,
    VARS[EV0 + 3].name,
    VARS[EV0 + 4].name,
    VARS[EV0 + 5].name,
];

static VARS: [Variable<RoverFmu>; N_VARS] = [
    param!(0, "m_r", Fixed, "kg", Some("slug"), m_r, "Sprung (rolling) mass"),
    param!(1, "I_xx", Fixed, "kg.m2", Some("slug.ft2"), i_xx, "Roll inertia about the roll axis"),
    param!(2, "I_zz", Fixed, "kg.m2", Some("slug.ft2"), i_zz, "Pitch inertia about the pitch axis"),
    param!(3, "a", Fixed, "m", Some("in"), a, "c.g. to rear axle (the rear axle is behind the c.g.)"),
    param!(4, "b", Fixed, "m", Some("in"), b, "c.g. to front axle"),
    param!(5, "l_1", Fixed, "m", Some("in"), l_1, "c.g. to the rear-right wheel, lateral"),
    param!(6, "l_2", Fixed, "m", Some("in"), l_2, "c.g. to the rear-left wheel, lateral"),
    param!(7, "h", Fixed, "m", Some("in"), h, "c.g. height above the roll and pitch axes"),
    param!(8, "g", Fixed, "m/s2", None, g, "Gravity (default: the thesis's w_r/m_r = 49 lbf / 1.52 slug)"),
    param!(9, "k_r", Tunable, "N/m", Some("lbf/ft"), k_r, "Rear wheel rate, per wheel"),
    param!(10, "k_f", Tunable, "N/m", Some("lbf/ft"), k_f, "Front wheel rate, per wheel"),
    param!(11, "c_r", Tunable, "N.s/m", Some("lbf.s/ft"), c_r, "Rear wheel damping, per wheel"),
    param!(12, "c_f", Tunable, "N.s/m", Some("lbf.s/ft"), c_f, "Front wheel damping, per wheel"),
    param!(13, "k_2", Tunable, "N/m", Some("lbf/ft"), k_2, "Front mount spring (front_mount = compliant only)"),
    param!(14, "c_2", Tunable, "N.s/m", Some("lbf.s/ft"), c_2, "Front mount damper (front_mount = compliant only)"),
    enum_param!(15, "front_mount", FRONT_MOUNT, FrontMount, front_mount, "Front axle joint"),
    enum_param!(16, "coupling", COUPLING, Coupling, coupling, "Roll-pitch coupling of the equations of motion"),
    enum_param!(17, "solver", SOLVER, Solver, solver, "Integration scheme"),
    param!(18, "solver_step", Fixed, "s", None, solver_step, "Internal step of the euler solver (DYNAMO's DT)"),
    param!(19, "y_0", Fixed, "m", Some("ft"), y_0, "Initial vertical displacement of the c.g."),
    param!(20, "theta_x_0", Fixed, "rad", None, theta_x_0, "Initial roll angle"),
    param!(21, "theta_z_0", Fixed, "rad", None, theta_z_0, "Initial pitch angle"),
    param!(22, "y_dot_0", Fixed, "m/s", None, y_dot_0, "Initial vertical velocity"),
    param!(23, "theta_x_dot_0", Fixed, "rad/s", None, theta_x_dot_0, "Initial roll rate"),
    param!(24, "theta_z_dot_0", Fixed, "rad/s", None, theta_z_dot_0, "Initial pitch rate"),
    input!(25, "z_rl", "m", 0, "Ground displacement under the rear-left wheel, positive up"),
    input!(26, "z_rr", "m", 1, "Ground displacement under the rear-right wheel, positive up"),
    input!(27, "z_fl", "m", 2, "Ground displacement under the front-left wheel, positive up"),
    input!(28, "z_fr", "m", 3, "Ground displacement under the front-right wheel, positive up"),
    input!(29, "F_y", "N", 4, "External vertical force on the sprung mass, positive up"),
    input!(30, "M_x", "N.m", 5, "External roll moment (positive: right side down)"),
    input!(31, "M_z", "N.m", 6, "External pitch moment (positive: nose up)"),
    output!(32, "y", "m", |o| o.q[0], "Vertical displacement of the c.g. from static equilibrium, positive up"),
    output!(33, "y_dot", "m/s", |o| o.qd[0], "Vertical velocity of the c.g."),
    output!(34, "y_ddot", "m/s2", |o| o.qdd[0], "Vertical acceleration of the c.g."),
    output!(35, "theta_x", "rad", |o| o.q[1], "Roll angle, positive right side down"),
    output!(36, "theta_x_dot", "rad/s", |o| o.qd[1], "Roll rate"),
    output!(37, "theta_x_ddot", "rad/s2", |o| o.qdd[1], "Roll acceleration"),
    output!(38, "theta_z", "rad", |o| o.q[2], "Pitch angle, positive nose up"),
    output!(39, "theta_z_dot", "rad/s", |o| o.qd[2], "Pitch rate"),
    output!(40, "theta_z_ddot", "rad/s2", |o| o.qdd[2], "Pitch acceleration"),
    output!(41, "y_a", "m", |o| o.y_a, "Front axle pin displacement (y + b theta_z when pinned)"),
    output!(42, "F_rl", "N", |o| o.forces[0], "Dynamic force of the rear-left wheel on the body, positive up"),
    output!(43, "F_rr", "N", |o| o.forces[1], "Dynamic force of the rear-right wheel on the body, positive up"),
    output!(44, "F_fl", "N", |o| o.forces[2], "Dynamic force of the front-left wheel on the body, positive up"),
    output!(45, "F_fr", "N", |o| o.forces[3], "Dynamic force of the front-right wheel on the body, positive up"),
    output!(46, "N_rl", "N", |o| o.loads[0], "Total load of the rear-left wheel: static share plus dynamic force"),
    output!(47, "N_rr", "N", |o| o.loads[1], "Total load of the rear-right wheel: static share plus dynamic force"),
    output!(48, "N_fl", "N", |o| o.loads[2], "Total load of the front-left wheel: static share plus dynamic force"),
    output!(49, "N_fr", "N", |o| o.loads[3], "Total load of the front-right wheel: static share plus dynamic force"),
    Variable {
        name: "lift_off",
        vr: 50,
        causality: Output,
        variability: Discrete,
        initial: Calculated,
        unit: None,
        display_unit: None,
        description: text!("Bilateral: true while any wheel load is below zero (the linear model goes on as if the wheel pulled); unilateral: true while any support is off the ground"),
        access: Access::Boolean(|m| m.out.lift_off, None),
        depends_like: &["N_rl", "N_rr", "N_fl", "N_fr"],
    },
    modal!(51, "f_1", "Hz", modal_f, 0, "Undamped natural frequency of the lowest vibration mode"),
    modal!(52, "f_2", "Hz", modal_f, 1, "Undamped natural frequency of the second vibration mode"),
    modal!(53, "f_3", "Hz", modal_f, 2, "Undamped natural frequency of the highest vibration mode"),
    modal!(54, "zeta_1", "1", modal_zeta, 0, "Damping ratio of the mode of f_1"),
    modal!(55, "zeta_2", "1", modal_zeta, 1, "Damping ratio of the mode of f_2"),
    modal!(56, "zeta_3", "1", modal_zeta, 2, "Damping ratio of the mode of f_3"),
    enum_param!(57, "contact", CONTACT, Contact, contact, "Wheel-ground contact law"),
    contact!(58, "contact_rl", 0, &["N_rl"], "True while the rear-left wheel is on the ground (always true when bilateral)"),
    contact!(59, "contact_rr", 1, &["N_rr"], "True while the rear-right wheel is on the ground (always true when bilateral)"),
    contact!(60, "contact_f", 2, &["N_fl", "N_fr"], "True while the front pair is on the ground (always true when bilateral)"),
    ground_rate!(61, "zdot_rl", 0, "Ground rate under the rear-left wheel: the slope of z_rl over the coming step (as fmi2SetRealInputDerivatives of z_rl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities"),
    ground_rate!(62, "zdot_rr", 1, "Ground rate under the rear-right wheel: the slope of z_rr over the coming step (as fmi2SetRealInputDerivatives of z_rr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities"),
    ground_rate!(63, "zdot_fl", 2, "Ground rate under the front-left wheel: the slope of z_fl over the coming step (as fmi2SetRealInputDerivatives of z_fl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities"),
    ground_rate!(64, "zdot_fr", 3, "Ground rate under the front-right wheel: the slope of z_fr over the coming step (as fmi2SetRealInputDerivatives of z_fr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities"),
    local!(65, "s_y_dot", "m/s", me_state, 3, "Model-exchange state: y_dot less the dampers' response to the ground displacement (M^-1 C_w u of the supports on the ground); an ideal ground step leaves it unchanged, so the dampers' impulse appears in y_dot"),
    local!(66, "s_theta_x_dot", "rad/s", me_state, 4, "Model-exchange state: theta_x_dot less the dampers' response to the ground displacement"),
    local!(67, "s_theta_z_dot", "rad/s", me_state, 5, "Model-exchange state: theta_z_dot less the dampers' response to the ground displacement"),
    local!(68, "s_y_a", "m", me_state, 6, "Model-exchange state: the compliant mount's axle pin y_a less its damper's response to the front ground displacement (inert, zero, when pinned)"),
    local!(69, "der(y)", "m/s", me_derivative, 0, "Rate of the state y (equals y_dot)"),
    local!(70, "der(theta_x)", "rad/s", me_derivative, 1, "Rate of the state theta_x (equals theta_x_dot)"),
    local!(71, "der(theta_z)", "rad/s", me_derivative, 2, "Rate of the state theta_z (equals theta_z_dot)"),
    local!(72, "der(s_y_dot)", "m/s2", me_derivative, 3, "Rate of the state s_y_dot"),
    local!(73, "der(s_theta_x_dot)", "rad/s2", me_derivative, 4, "Rate of the state s_theta_x_dot"),
    local!(74, "der(s_theta_z_dot)", "rad/s2", me_derivative, 5, "Rate of the state s_theta_z_dot"),
    local!(75, "der(s_y_a)", "m/s", me_derivative, 6, "Rate of the state s_y_a"),
    local!(76, "switch_spring_rl", "N", event_indicator, 0, "Event indicator (unilateral contact): the rear-left wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rl are both positive (constant 1 when bilateral)"),
    local!(77, "switch_load_rl", "N", event_indicator, 1, "Event indicator (unilateral contact): the rear-left wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rl are both positive (constant 1 when bilateral)"),
    local!(78, "switch_spring_rr", "N", event_indicator, 2, "Event indicator (unilateral contact): the rear-right wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rr are both positive (constant 1 when bilateral)"),
    local!(79, "switch_load_rr", "N", event_indicator, 3, "Event indicator (unilateral contact): the rear-right wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rr are both positive (constant 1 when bilateral)"),
    local!(80, "switch_spring_f", "N", event_indicator, 4, "Event indicator (unilateral contact): the front pair's spring load (both front wheels, through the axle pin), its static share less its spring rate times its compression from static; the pair is on the ground while this and switch_load_f are both positive (constant 1 when bilateral)"),
    local!(81, "switch_load_f", "N", event_indicator, 5, "Event indicator (unilateral contact): the front pair's total load, spring and damper; the pair is on the ground while this and switch_spring_f are both positive (constant 1 when bilateral)"),
];

/// The wheel input whose slope the ground rate at table index `var` is, if it is one.
fn ground_rate_of(var: usize) -> Option<usize> {
    var.checked_sub(ZD0).filter(|&i| i < N_ZD)
}

/// The row of a Real output in [`Outputs::to_vector`].
fn output_row(var: usize) -> Result<usize, String> {
    var.checked_sub(OUT0)
        .filter(|&r| r < crate::model::system::NY)
        .ok_or_else(|| format!("'{}' has no derivative (not a Real output)", VARS[var].name))
}

fn write_params(out: &mut Vec<u8>, p: &Params) {
    let tmp = RoverFmu::with_params(p.clone());
    for v in VARS.iter().filter(|v| v.causality == Parameter) {
        match v.access {
            Access::Real(get, _) => Writer(out).f64(get(&tmp)),
            Access::Enumeration(_, get, _) | Access::Integer(get, _) => Writer(out).i32(get(&tmp)),
            Access::Boolean(..) => {}
        }
    }
}

fn read_params(r: &mut Reader) -> Result<Params, String> {
    let mut tmp = RoverFmu::with_params(Params::default());
    for v in VARS.iter().filter(|v| v.causality == Parameter) {
        match v.access {
            Access::Real(_, Some(set)) => set(&mut tmp, r.f64()?),
            Access::Enumeration(ty, _, Some(set)) => {
                let x = r.i32()?;
                if !ty.contains(x) {
                    return Err(format!("invalid {} = {x} in the state", v.name));
                }
                set(&mut tmp, x);
            }
            _ => {}
        }
    }
    Ok(tmp.params)
}

fn write_vec<const N: usize>(w: &mut Writer, v: &nalgebra::SVector<f64, N>) {
    for x in v.iter() {
        w.f64(*x);
    }
}

fn read_vec<const N: usize>(r: &mut Reader) -> Result<nalgebra::SVector<f64, N>, String> {
    let mut v = nalgebra::SVector::<f64, N>::zeros();
    for x in v.iter_mut() {
        *x = r.f64()?;
        if !x.is_finite() {
            return Err("non-finite value in the state".into());
        }
    }
    Ok(v)
}

impl Model for RoverFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn parameter_rules() -> Vec<(&'static str, String)> {
        let system = crate::model::validity::SYSTEM_RULES
            .iter()
            .map(|&(name, rule)| (name, format!("{name} {rule}")));
        crate::model::RULES
            .iter()
            .map(|r| (r.name, r.text()))
            .chain(system)
            .collect()
    }

    fn variables() -> &'static [Variable<Self>] {
        &VARS
    }

    fn guid() -> &'static str {
        static GUID: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::cached_guid::<Self>(&GUID, option_env!("MARSROVER_GUID"))
    }

    fn instantiation_token() -> &'static str {
        static TOKEN: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::fmi3::cached_token::<Self>(&TOKEN, option_env!("MARSROVER_TOKEN"))
    }

    fn dependencies() -> &'static crate::description::Dependencies {
        crate::embedded_dependencies!("MARSROVER_DEPENDENCIES")
    }

    fn dependency_probes() -> Vec<Vec<(&'static str, f64)>> {
        // The defaults (full coupling, unilateral contact: the event indicators are its
        // switching functions), then the bilateral variants of both couplings.
        let bilateral = |coupling: f64| vec![("coupling", coupling), ("contact", 1.0)];
        let compliant = |mut v: Vec<(&'static str, f64)>| {
            v.push(("front_mount", 2.0));
            v
        };
        vec![
            vec![],
            compliant(vec![]),
            bilateral(1.0),
            bilateral(2.0),
            compliant(bilateral(1.0)),
            compliant(bilateral(2.0)),
        ]
    }

    fn new() -> Self {
        RoverFmu::with_params(Params::default())
    }

    fn update(&mut self) -> Result<(), String> {
        if !self.initialized && (self.stale || self.rover.is_none()) {
            self.rover = Some(self.build()?);
            self.stale = false;
            self.out_valid = false;
        }
        if !self.out_valid {
            self.out = self.rover()?.outputs();
            self.out_valid = true;
            // Where the loads are computed anyway: the step itself carries no check.
            if !self.warned && self.out.lift_off && self.params.contact == Contact::Bilateral {
                self.report_negative_load();
            }
        }
        Ok(())
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        let mut r = self.build()?;
        if self.mode != Mode::CoSimulation {
            // Model exchange starts in Event Mode with its contact state decided.
            r.me_freeze();
        }
        self.rover = Some(r);
        self.me_rate.clear();
        self.stale = false;
        self.initialized = true;
        self.out_valid = false;
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, _current_time: f64, h: f64) -> Result<(), String> {
        if self.pending {
            return self.step_with_new_params(h);
        }
        // The messages are made out of line: the usual step carries none of it.
        match self.rover.as_mut().map(|r| r.step(h)) {
            Some(Ok(())) => {
                self.out_valid = false;
                Ok(())
            }
            Some(Err(e)) => Err(refused(e)),
            None => Err(refused("the model is not initialised")),
        }
    }

    fn do_step_until_event(&mut self, current_time: f64, h: f64) -> Result<f64, String> {
        if self.pending {
            // A tunable parameter set since the last step: the step applies it first, with
            // nothing ending it early (the rare path).
            // (Not through do_step: its one caller keeps it inlined into the layer's step.)
            let _ = current_time;
            return self.step_with_new_params(h).map(|()| h);
        }
        match self.rover.as_mut().map(|r| r.step_until_switch(h)) {
            Some(Ok(reached)) => {
                self.out_valid = false;
                Ok(reached)
            }
            Some(Err(e)) => Err(refused(e)),
            None => Err(refused("the model is not initialised")),
        }
    }

    #[inline]
    fn take_warning(&mut self) -> Option<String> {
        self.warning.take()
    }

    #[inline]
    fn watch(&mut self, time: f64) {
        if let (false, Some(r)) = (self.angle_warned, &self.rover) {
            let [roll, pitch] = r.angles();
            if roll.abs() > SMALL_ANGLE || pitch.abs() > SMALL_ANGLE {
                self.report_large_angle(time, [roll, pitch]);
            }
        }
    }

    fn input_derivative_exists(&self, var: usize) -> Result<(), String> {
        if let Some(i) = ground_rate_of(var) {
            let z = VARS[IN0 + i].name;
            return Err(format!(
                "'{}' is itself the slope of {z} (set it with fmi2SetReal, or give the slope of \
                 {z} here): the model uses no second derivative of the ground",
                VARS[var].name
            ));
        }
        var.checked_sub(IN0)
            .filter(|&i| i < NU)
            .map(|_| ())
            .ok_or_else(|| format!("'{}' is not an input", VARS[var].name))
    }

    fn set_input_derivative(&mut self, var: usize, value: f64) -> Result<(), String> {
        self.input_derivative_exists(var)?;
        if self.initialized && self.rover.is_none() {
            return Err("the model is not initialised".into());
        }
        self.set_slope(var - IN0, value);
        Ok(())
    }

    fn output_derivative_exists(&self, var: usize) -> Result<(), String> {
        output_row(var).map(|_| ())
    }

    fn output_derivative(&mut self, var: usize) -> Result<f64, String> {
        let row = output_row(var)?;
        Ok(self.rover()?.output_rates()[row])
    }

    fn partial_derivative(&mut self, unknown: usize, known: usize) -> Result<f64, String> {
        let state = |i: usize| STATES.iter().position(|s| s.0 == VARS[i].name);
        let derivative = STATES.iter().position(|s| s.1 == VARS[unknown].name);
        if VARS[unknown].causality == CalculatedParameter {
            return Ok(0.0); // the modes depend on neither inputs nor states
        }
        if let Some(j) = state(known) {
            // x = s + B1 u: the outputs move with the states through cx; the derivatives by A.
            let r = self.rover()?;
            if let Some(row) = derivative {
                return Ok(r.me_jacobian().0[(row, j)]);
            }
            let row = unknown
                .checked_sub(OUT0)
                .filter(|&r| r < crate::model::system::NY)
                .ok_or_else(|| format!("'{}' is not a Real output", VARS[unknown].name))?;
            return Ok(r.system_now().out.cx[(row, j)]);
        }
        // A ground rate is the slope of its wheel input: its column is that of u'.
        let rate = ground_rate_of(known);
        let col = rate
            .or_else(|| known.checked_sub(IN0).filter(|&i| i < NU))
            .ok_or("known is not an input")?;
        if let Some(row) = derivative {
            // The states' rates take no input rate.
            let b = self.rover()?.me_jacobian().1;
            return Ok(if rate.is_some() { 0.0 } else { b[(row, col)] });
        }
        let row = unknown
            .checked_sub(OUT0)
            .filter(|&r| r < crate::model::system::NY);
        let row = row.ok_or_else(|| format!("'{}' is not a Real output", VARS[unknown].name))?;
        let sys = self.rover()?.system_now();
        if rate.is_some() {
            // The outputs take u' through dd alone, in initialisation and after it.
            return Ok(sys.out.dd[(row, col)]);
        }
        let d = if self.initialized {
            sys.feedthrough()
        } else {
            sys.initial_feedthrough()
        };
        Ok(d[(row, col)])
    }

    fn states() -> &'static [(&'static str, &'static str)] {
        &STATES
    }

    fn event_indicator_count() -> usize {
        crate::model::exchange::NZ
    }

    fn event_indicator_variables() -> &'static [&'static str] {
        &EVENT_INDICATORS
    }

    fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
        self.me_rate.clear();
    }

    fn set_time(&mut self, _t: f64) {
        // Time-invariant: the equations do not depend on the time.
    }

    fn continuous_states(&self, out: &mut [f64]) {
        match &self.rover {
            Some(r) => out.copy_from_slice(r.me_state().as_slice()),
            None => out.fill(0.0),
        }
    }

    #[inline(always)]
    fn set_continuous_states(&mut self, x: &[f64]) {
        if let Some(r) = self.rover.as_mut() {
            r.set_me_state_from(x);
            self.out_valid = false;
        }
    }

    #[inline(always)]
    fn derivatives(&mut self, out: &mut [f64]) -> Result<(), String> {
        // The integrator's usual call: the rate kept since the last clear (only Continuous-Time
        // Mode makes it; every mode change and input set clears it).
        if let (Some(r), true, Ok(out)) = (
            &self.rover,
            self.me_rate.is_ready(),
            <&mut [f64; NX]>::try_from(&mut *out),
        ) {
            r.me_derivatives_ready(&mut self.me_rate, out);
            return Ok(());
        }
        self.derivatives_made(out)
    }

    fn event_indicators(&mut self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(&self.rover()?.event_indicators());
        Ok(())
    }

    fn nominals(&self, out: &mut [f64]) {
        out.copy_from_slice(&crate::model::exchange::NOMINALS);
    }

    fn event_update(&mut self) -> Result<EventUpdate, String> {
        self.me_rate.clear();
        let rover = self.rover.as_mut().ok_or("the model is not initialised")?;
        let before = rover.me_state_held();
        if self.pending {
            // Tunable parameters set in Event Mode act from here on (x kept, so s may move).
            let mut r = rover.clone();
            r.set_params(self.params.clone())
                .map_err(|e| e.to_string())?;
            *rover = r;
            self.pending = false;
        }
        rover.me_freeze();
        let states_changed = before != rover.me_state();
        self.out_valid = false;
        Ok(EventUpdate {
            states_changed,
            next_time: None,
        })
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        write_params(out, &self.params);
        let mut w = Writer(out);
        w.u8(self.initialized as u8);
        w.u8(self.pending as u8);
        // Which warnings were given: bit 0 a negative wheel load, bit 1 a large angle.
        w.u8(self.warned as u8 | (self.angle_warned as u8) << 1);
        write_vec(&mut w, &self.staged_u);
        write_vec(&mut w, &self.staged_ud);
        match (&self.rover, self.initialized) {
            (Some(r), true) => {
                w.u8(1);
                let s = r.dynamic_state();
                write_vec(&mut w, &s.xi);
                write_vec(&mut w, &s.u);
                write_vec(&mut w, &s.ud);
                for g in s.ud_given {
                    w.u8(g as u8);
                }
                write_vec(&mut w, &s.u_cp);
                w.u8(s.mask_end.unwrap_or(u8::MAX));
                write_vec(&mut w, &s.quiet.xi);
                w.f64(s.quiet.left);
                w.i32(s.quiet.steps as i32);
                write_params(out, r.params());
            }
            _ => w.u8(0),
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let params = read_params(&mut r)?;
        let mut m = RoverFmu::with_params(params);
        m.initialized = r.bool()?;
        m.pending = r.bool()?;
        let warned = r.u8()?;
        if warned > 3 {
            return Err(format!("invalid warning flags {warned}"));
        }
        (m.warned, m.angle_warned) = (warned & 1 != 0, warned & 2 != 0);
        m.staged_u = read_vec(&mut r)?;
        m.staged_ud = read_vec(&mut r)?;
        let has_rover = r.bool()?;
        // serialize writes the rover exactly when initialised: an uninitialised state with one
        // would restore outputs that its own serialization then drops.
        if has_rover && !m.initialized {
            return Err("an uninitialised state with a rover".into());
        }
        if has_rover {
            let xi: VecX = read_vec::<NX>(&mut r)?;
            let u = read_vec(&mut r)?;
            let ud = read_vec(&mut r)?;
            let mut ud_given = [false; NU];
            for g in ud_given.iter_mut() {
                *g = r.bool()?;
            }
            let u_cp = read_vec(&mut r)?;
            let mask_end = match r.u8()? {
                u8::MAX => None,
                m if m <= crate::model::support::ALL => Some(m),
                m => return Err(format!("invalid contact state {m} in the state")),
            };
            let (xi_q, left, steps) = (read_vec(&mut r)?, r.f64()?, r.i32()?);
            // A proof covers at most QUIET_MAX seconds and QUIET_STEPS steps.
            let max = crate::model::contact::QUIET_MAX;
            if !(left >= 0.0 && left <= max && (0..=QUIET_STEPS as i32).contains(&steps)) {
                return Err("invalid quiet stretch in the state".into());
            }
            let quiet = QuietRun {
                xi: xi_q,
                left,
                steps: steps as u32,
            };
            let active = read_params(&mut r)?;
            let rover = Rover::from_state(
                active,
                RoverState {
                    xi,
                    u,
                    ud,
                    ud_given,
                    u_cp,
                    mask_end,
                    quiet,
                },
            )
            .map_err(|e| format!("invalid parameters in the state: {e}"))?;
            m.rover = Some(rover);
            m.stale = false;
        }
        if m.initialized && m.rover.is_none() {
            return Err("an initialised state without its rover".into());
        }
        r.finish()?;
        Ok(m)
    }
}

/// The causality of the variable named `name`, if there is one (for tests and tools).
pub fn causality_of(name: &str) -> Option<Causality> {
    VARS.iter().find(|v| v.name == name).map(|v| v.causality)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_layout_matches_the_index_constants() {
        assert_eq!(VARS[IN0].name, "z_rl");
        assert_eq!(VARS[OUT0].name, "y");
        assert_eq!(VARS[OUT0 + 9].name, "y_a");
        assert_eq!(VARS[OUT0 + 17].name, "N_fr");
        assert_eq!(VARS[EV0].name, "switch_spring_rl");
        assert_eq!(VARS[N_VARS - 1].name, "switch_load_f");
        for i in 0..N_ZD {
            // zdot_rl..zdot_fr beside z_rl..z_fr, same unit over time.
            assert_eq!(
                VARS[ZD0 + i].name,
                format!("zdot_{}", &VARS[IN0 + i].name[2..])
            );
            assert_eq!(VARS[ZD0 + i].unit, Some("m/s"));
        }
        for (i, v) in VARS.iter().enumerate() {
            assert_eq!(v.vr as usize, i, "{}", v.name);
        }
        let mut names: Vec<&str> = VARS.iter().map(|v| v.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), VARS.len());
    }

    #[test]
    fn event_indicator_variables_read_the_switching_functions() {
        assert_eq!(EVENT_INDICATORS.len(), RoverFmu::event_indicator_count());
        for contact in [Contact::Bilateral, Contact::Unilateral] {
            let mut m = RoverFmu::new();
            m.params.contact = contact;
            // Displaced and at rest (every wheel still on the ground): no damper force, so each
            // support's spring load and total load are its wheel loads, which the outputs
            // compute apart.
            set(&mut m, "y_0", 0.002);
            set(&mut m, "theta_z_0", 0.001);
            m.exit_initialization(0.0).unwrap();
            let mut z = [0.0; crate::model::exchange::NZ];
            m.event_indicators(&mut z).unwrap();
            for (name, want) in EVENT_INDICATORS.iter().zip(z) {
                assert_eq!(get(&mut m, name).to_bits(), want.to_bits(), "{name}");
            }
            assert!(m.out.contact.iter().all(|&c| c));
            let loads = [
                get(&mut m, "N_rl"),
                get(&mut m, "N_rr"),
                get(&mut m, "N_fl") + get(&mut m, "N_fr"),
            ];
            for (s, load) in loads.into_iter().enumerate() {
                for k in 0..2 {
                    let want = if contact == Contact::Bilateral {
                        1.0
                    } else {
                        load
                    };
                    let g = z[2 * s + k];
                    assert!(
                        (g - want).abs() <= 1e-9 * want.abs(),
                        "{contact:?} {s} {k}: {g} {want}"
                    );
                }
            }
        }
    }

    /// Sets a Real through its table row, as fmi2SetReal does.
    fn set(m: &mut RoverFmu, name: &str, v: f64) {
        let var = VARS.iter().find(|v| v.name == name).unwrap();
        (var.access.real().unwrap().1.unwrap())(m, v);
    }

    fn get(m: &mut RoverFmu, name: &str) -> f64 {
        m.update().unwrap();
        let var = VARS.iter().find(|v| v.name == name).unwrap();
        (var.access.real().unwrap().0)(m)
    }

    fn slope_call(m: &mut RoverFmu, wheel: usize, v: f64) {
        m.set_input_derivative(IN0 + wheel, v).unwrap();
    }

    /// Every Real output after a step of h from a rover set up by `calls`, and z_fl at the end
    /// (the input extrapolated by the slope the step used).
    fn after_step(calls: impl Fn(&mut RoverFmu)) -> (Vec<f64>, f64) {
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 0.01).unwrap();
        calls(&mut m);
        m.do_step(0.01, 0.01).unwrap();
        m.update().unwrap();
        let z = get(&mut m, "z_fl");
        (m.out.to_vector().iter().copied().collect(), z)
    }

    #[test]
    fn a_ground_rate_is_the_slope_whichever_was_given_last_in_any_order_with_the_value() {
        let (v, s, h) = (0.01, 0.3, 0.01);
        // The slope given as fmi2SetRealInputDerivatives after the value: the reference.
        let (want, z) = after_step(|m| {
            set(m, "z_fl", v);
            slope_call(m, 2, s);
        });
        assert_eq!(z, v + s * h);
        let same = |calls: &dyn Fn(&mut RoverFmu), what: &str| {
            let (got, z_end) = after_step(calls);
            assert_eq!(got, want, "{what}");
            assert_eq!(z_end, v + s * h, "{what}");
        };
        same(
            &|m| {
                set(m, "z_fl", v);
                set(m, "zdot_fl", s);
            },
            "value, then zdot",
        );
        same(
            &|m| {
                set(m, "zdot_fl", s);
                set(m, "z_fl", v);
            },
            "zdot, then value",
        );
        same(
            &|m| {
                slope_call(m, 2, s);
                set(m, "z_fl", v);
            },
            "input derivative, then value",
        );
        same(
            &|m| {
                set(m, "zdot_fl", -5.0);
                slope_call(m, 2, s);
                set(m, "z_fl", v);
            },
            "zdot, then the input derivative: the latter holds",
        );
        same(
            &|m| {
                slope_call(m, 2, -5.0);
                set(m, "z_fl", v);
                set(m, "zdot_fl", s);
            },
            "the input derivative, then zdot: the latter holds",
        );
        // No slope given: held; reading zdot shows the slope in force.
        let (held, z_end) = after_step(|m| set(m, "z_fl", v));
        assert_eq!(z_end, v);
        assert_ne!(held, want);
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        set(&mut m, "zdot_fl", s);
        set(&mut m, "z_fl", v);
        assert_eq!(get(&mut m, "zdot_fl"), s);
        m.do_step(0.0, h).unwrap();
        // Nothing set after the step: the ramp goes on, and zdot reads it.
        assert_eq!(get(&mut m, "zdot_fl"), s);
        assert_eq!(get(&mut m, "z_fl"), v + s * h);
        // A value alone in the next interval: held again.
        set(&mut m, "z_fl", v);
        assert_eq!(get(&mut m, "zdot_fl"), 0.0);
        m.do_step(h, h).unwrap();
        assert_eq!(get(&mut m, "z_fl"), v);
    }

    #[test]
    fn ground_rates_set_before_initialisation_act_on_the_first_step() {
        let run = |by_rate: bool| {
            let mut m = RoverFmu::new();
            set(&mut m, "z_rr", 0.004);
            if by_rate {
                set(&mut m, "zdot_rr", -0.2);
            } else {
                slope_call(&mut m, 1, -0.2);
            }
            let before = get(&mut m, "y_ddot");
            assert_eq!(get(&mut m, "zdot_rr"), -0.2);
            m.exit_initialization(0.0).unwrap();
            m.do_step(0.0, 0.02).unwrap();
            m.update().unwrap();
            (before, m.out.to_vector())
        };
        assert_eq!(run(true), run(false));
    }

    #[test]
    fn an_input_derivative_of_a_ground_rate_is_refused_and_changes_nothing() {
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        set(&mut m, "zdot_fr", 0.1);
        let e = m.input_derivative_exists(ZD0 + 3).unwrap_err();
        assert!(
            e.contains("zdot_fr") && e.contains("second derivative"),
            "{e}"
        );
        assert!(m.set_input_derivative(ZD0 + 3, 7.0).is_err());
        assert_eq!(get(&mut m, "zdot_fr"), 0.1);
        assert!(m.input_derivative_exists(IN0 + 3).is_ok());
    }

    #[test]
    fn serialization_round_trips_bit_for_bit() {
        let mut m = RoverFmu::new();
        m.params.y_0 = 0.01;
        m.set_input(1, 0.02);
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 0.013).unwrap();
        m.params.k_r = 5000.0;
        m.touch();
        let mut bytes = Vec::new();
        m.serialize(&mut bytes);
        let mut n = RoverFmu::deserialize(&bytes).unwrap();
        for _ in 0..5 {
            m.do_step(0.0, 0.01).unwrap();
            n.do_step(0.0, 0.01).unwrap();
        }
        m.update().unwrap();
        n.update().unwrap();
        assert_eq!(m.out.to_vector(), n.out.to_vector());
        assert_eq!(m.rover.unwrap().params().k_r, 5000.0);
    }

    /// Unilateral contact inside a stretch proven free of switches: the saved state carries
    /// what is left of it, so the restored rover takes the same steps.
    #[test]
    fn a_quiet_stretch_survives_serialization() {
        let mut m = RoverFmu::new();
        m.params.contact = Contact::Unilateral;
        m.set_input(0, 0.01);
        m.exit_initialization(0.0).unwrap();
        for _ in 0..3 {
            m.do_step(0.0, 0.001).unwrap();
        }
        let quiet = m.rover.as_ref().unwrap().dynamic_state().quiet;
        assert!(quiet.steps > 0 && quiet.left > 0.0, "{quiet:?}");
        let mut bytes = Vec::new();
        m.serialize(&mut bytes);
        let mut n = RoverFmu::deserialize(&bytes).unwrap();
        assert_eq!(n.rover.as_ref().unwrap().dynamic_state().quiet, quiet);
        for _ in 0..50 {
            m.do_step(0.0, 0.001).unwrap();
            n.do_step(0.0, 0.001).unwrap();
        }
        m.update().unwrap();
        n.update().unwrap();
        assert_eq!(m.out.to_vector(), n.out.to_vector());
    }
}
