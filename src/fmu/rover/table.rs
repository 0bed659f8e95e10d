//! The rover's variable table: its units, the switches' enumerations, the model facts and
//! every variable with its value reference, causality, start value and accessors into
//! [`RoverFmu`], the one source of modelDescription.xml, the documentation and the FMI
//! layer's checks.

use super::RoverFmu;
use crate::model::units::{FT, IN, LBF, SLUG};
use crate::model::{Contact, Coupling, FrontMount, Solver, NU, NX};
use crate::variables::Causality::{CalculatedParameter, Input, Local, Output, Parameter};
use crate::variables::Initial::{Calculated, Exact};
use crate::variables::Variability::{Continuous, Discrete, Fixed, Tunable};
use crate::variables::{text, Access, DisplayUnit, EnumItem, EnumType, ModelInfo, Unit, Variable};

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

pub(super) static INFO: ModelInfo = ModelInfo {
    model_name: "MarsRover",
    description: text!("Ride dynamics (vertical, roll, pitch) of RPI's 0.4-scale Mars Roving Vehicle on four elastic wheels (Ryder, 1973)"),
    author: "MarsRover FMU project",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "MarsRover FMU project",
    license: "MIT",
    units: &UNITS,
    default_experiment: (0.0, 2.0, 0.001),
    documentation: include_str!("../../../docs/rover.md"),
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
pub(super) static STATES: [(&str, &str); NX] = [
    ("y", "der(y)"),
    ("theta_x", "der(theta_x)"),
    ("theta_z", "der(theta_z)"),
    ("s_y_dot", "der(s_y_dot)"),
    ("s_theta_x_dot", "der(s_theta_x_dot)"),
    ("s_theta_z_dot", "der(s_theta_z_dot)"),
    ("s_y_a", "der(s_y_a)"),
];

/// Table index of the first input, and of the first Real output (outputs follow in
/// [`crate::model::Outputs::to_vector`] order).
pub(super) const IN0: usize = 25;
pub(super) const OUT0: usize = IN0 + NU;
/// Table index of the first ground rate, zdot_rl (the rates follow the order of z_rl..z_fr):
/// after the outputs, the modes, the contact switch and flags, so the earlier references stay.
pub(super) const ZD0: usize = OUT0 + 19 + 6 + 4;
/// The ground rates: one per wheel input.
pub(super) const N_ZD: usize = 4;
/// Table index of the first model-exchange state and derivative variable.
pub(super) const ME0: usize = ZD0 + N_ZD;
/// Table index of the first event indicator (model exchange's switching functions).
pub(super) const EV0: usize = ME0 + 4 + NX;
pub(super) const N_VARS: usize = EV0 + crate::model::exchange::NZ;

/// The event indicators' variables, in the order of the event-indicator vector.
pub(super) static EVENT_INDICATORS: [&str; crate::model::exchange::NZ] = [
    VARS[EV0].name,
    VARS[EV0 + 1].name,
    VARS[EV0 + 2].name,
    VARS[EV0 + 3].name,
    VARS[EV0 + 4].name,
    VARS[EV0 + 5].name,
];

pub(super) static VARS: [Variable<RoverFmu>; N_VARS] = [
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
pub(super) fn ground_rate_of(var: usize) -> Option<usize> {
    var.checked_sub(ZD0).filter(|&i| i < N_ZD)
}

/// The row of a Real output in [`crate::model::Outputs::to_vector`].
pub(super) fn output_row(var: usize) -> Result<usize, String> {
    var.checked_sub(OUT0)
        .filter(|&r| r < crate::model::system::NY)
        .ok_or_else(|| format!("'{}' has no derivative (not a Real output)", VARS[var].name))
}
