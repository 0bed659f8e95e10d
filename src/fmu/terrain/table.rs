//! The terrain's variable table: its units, the switches' enumerations, the model facts and
//! every variable with its value reference, causality, start value and accessors into
//! [`TerrainFmu`].

use super::{Profile, TerrainFmu, Tracks};
use crate::variables::Causality::{Output, Parameter};
use crate::variables::Initial::{Calculated, Exact};
use crate::variables::Variability::{Continuous, Fixed};
use crate::variables::{text, Access, DisplayUnit, EnumItem, EnumType, ModelInfo, Unit, Variable};

static UNITS: [Unit; 2] = [
    Unit {
        name: "m",
        base: [0, 1, 0, 0, 0, 0, 0, 0],
        display: &[
            DisplayUnit {
                name: "mm",
                factor: 1000.0,
                offset: 0.0,
            },
            DisplayUnit {
                name: "in",
                factor: 1.0 / 0.0254,
                offset: 0.0,
            },
        ],
    },
    Unit {
        name: "m/s",
        base: [0, 1, -1, 0, 0, 0, 0, 0],
        display: &[DisplayUnit {
            name: "km/h",
            factor: 3.6,
            offset: 0.0,
        }],
    },
];

/// The values of the `Profile` switch.
static PROFILE: EnumType = EnumType {
    name: "Profile",
    items: &[
        EnumItem {
            name: "flat",
            value: 1,
            description: text!("Level ground"),
        },
        EnumItem {
            name: "step",
            value: 2,
            description: text!("A step of height at feature_start"),
        },
        EnumItem {
            name: "bump",
            value: 3,
            description: text!("A half-sine bump of height and length from feature_start"),
        },
        EnumItem {
            name: "washboard",
            value: 4,
            description: text!(
                "A sinusoid of amplitude height and wavelength length from feature_start"
            ),
        },
        EnumItem {
            name: "random",
            value: 5,
            description: text!("A random road of ISO 8608 class road_class from seed"),
        },
    ],
};

/// The values of the `RoadClass` switch.
static ROAD_CLASS: EnumType = EnumType {
    name: "RoadClass",
    items: &[
        EnumItem {
            name: "A",
            value: 1,
            description: text!("ISO 8608 class A, Gd(0.1/m) = 16e-6 m^3"),
        },
        EnumItem {
            name: "B",
            value: 2,
            description: text!("ISO 8608 class B, 64e-6 m^3"),
        },
        EnumItem {
            name: "C",
            value: 3,
            description: text!("ISO 8608 class C, 256e-6 m^3"),
        },
        EnumItem {
            name: "D",
            value: 4,
            description: text!("ISO 8608 class D, 1024e-6 m^3"),
        },
        EnumItem {
            name: "E",
            value: 5,
            description: text!("ISO 8608 class E, 4096e-6 m^3"),
        },
        EnumItem {
            name: "F",
            value: 6,
            description: text!("ISO 8608 class F, 16384e-6 m^3"),
        },
        EnumItem {
            name: "G",
            value: 7,
            description: text!("ISO 8608 class G, 65536e-6 m^3"),
        },
        EnumItem {
            name: "H",
            value: 8,
            description: text!("ISO 8608 class H, 262144e-6 m^3"),
        },
    ],
};

/// The values of the `Tracks` switch.
static TRACKS: EnumType = EnumType {
    name: "Tracks",
    items: &[
        EnumItem {
            name: "both",
            value: 1,
            description: text!("Both tracks see the profile"),
        },
        EnumItem {
            name: "left",
            value: 2,
            description: text!("Only the left track"),
        },
        EnumItem {
            name: "right",
            value: 3,
            description: text!("Only the right track"),
        },
        EnumItem {
            name: "independent",
            value: 4,
            description: text!("Random road: independent left and right realisations"),
        },
    ],
};

pub(super) static INFO: ModelInfo = ModelInfo {
    model_name: "Terrain",
    description: text!("Ground displacement under the four wheels of a vehicle moving at constant speed (step, bump, washboard, ISO 8608 random road)"),
    author: "MarsRover FMU project",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "MarsRover FMU project",
    license: "MIT",
    units: &UNITS,
    default_experiment: (0.0, 2.0, 0.001),
    documentation: include_str!("../../../docs/terrain.md"),
};

macro_rules! real {
    ($vr:expr, $name:literal, $unit:literal, $field:ident, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Parameter,
            variability: Fixed,
            initial: Exact,
            unit: Some($unit),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.p.$field, Some(|m, v| m.p.$field = v)),
            depends_like: &[],
        }
    };
}

macro_rules! wheel {
    ($vr:expr, $name:literal, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Output,
            variability: Continuous,
            initial: Calculated,
            unit: Some("m"),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.z($i), None),
            depends_like: &[],
        }
    };
}

macro_rules! rate {
    ($vr:expr, $name:literal, $i:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Output,
            variability: Continuous,
            initial: Calculated,
            unit: Some("m/s"),
            display_unit: None,
            description: text!($desc),
            access: Access::Real(|m| m.zdot($i), None),
            depends_like: &[],
        }
    };
}

/// Table index of the first wheel output (z_rl..z_fr, then x).
pub(super) const OUT0: usize = 10;
/// Table index of the first ground rate (zdot_rl..zdot_fr, after fade_in_length).
pub(super) const RATE0: usize = 16;

pub(super) static VARS: [Variable<TerrainFmu>; 20] = [
    real!(0, "speed", "m/s", speed, "Vehicle speed"),
    real!(
        1,
        "wheelbase",
        "m",
        wheelbase,
        "Distance from the front to the rear axle (a + b of the rover)"
    ),
    real!(
        2,
        "x_start",
        "m",
        x_start,
        "Position of the front axle at the start time"
    ),
    Variable {
        name: "profile",
        vr: 3,
        causality: Parameter,
        variability: Fixed,
        initial: Exact,
        unit: None,
        display_unit: None,
        description: text!("Road profile"),
        access: Access::Enumeration(
            &PROFILE,
            |m| m.p.profile as i32,
            Some(|m, v| {
                m.p.profile = match v {
                    1 => Profile::Flat,
                    2 => Profile::Step,
                    3 => Profile::Bump,
                    4 => Profile::Washboard,
                    _ => Profile::Random,
                }
            }),
        ),
        depends_like: &[],
    },
    real!(
        4,
        "height",
        "m",
        height,
        "Step height, bump height or washboard amplitude"
    ),
    real!(
        5,
        "length",
        "m",
        length,
        "Bump length or washboard wavelength"
    ),
    real!(
        6,
        "feature_start",
        "m",
        feature_start,
        "Where the step, bump or washboard begins"
    ),
    Variable {
        name: "road_class",
        vr: 7,
        causality: Parameter,
        variability: Fixed,
        initial: Exact,
        unit: None,
        display_unit: None,
        description: text!("ISO 8608 road class of the random road"),
        access: Access::Enumeration(
            &ROAD_CLASS,
            |m| m.p.road_class,
            Some(|m, v| m.p.road_class = v),
        ),
        depends_like: &[],
    },
    Variable {
        name: "seed",
        vr: 8,
        causality: Parameter,
        variability: Fixed,
        initial: Exact,
        unit: None,
        display_unit: None,
        description: text!("Seed of the random road (the same seed gives the same road)"),
        access: Access::Integer(|m| m.p.seed, Some(|m, v| m.p.seed = v)),
        depends_like: &[],
    },
    Variable {
        name: "tracks",
        vr: 9,
        causality: Parameter,
        variability: Fixed,
        initial: Exact,
        unit: None,
        display_unit: None,
        description: text!("Which wheel tracks carry the profile"),
        access: Access::Enumeration(
            &TRACKS,
            |m| m.p.tracks as i32,
            Some(|m, v| {
                m.p.tracks = match v {
                    1 => Tracks::Both,
                    2 => Tracks::Left,
                    3 => Tracks::Right,
                    _ => Tracks::Independent,
                }
            }),
        ),
        depends_like: &[],
    },
    wheel!(
        10,
        "z_rl",
        0,
        "Ground displacement under the rear-left wheel, positive up"
    ),
    wheel!(
        11,
        "z_rr",
        1,
        "Ground displacement under the rear-right wheel, positive up"
    ),
    wheel!(
        12,
        "z_fl",
        2,
        "Ground displacement under the front-left wheel, positive up"
    ),
    wheel!(
        13,
        "z_fr",
        3,
        "Ground displacement under the front-right wheel, positive up"
    ),
    Variable {
        name: "x",
        vr: 14,
        causality: Output,
        variability: Continuous,
        initial: Calculated,
        unit: Some("m"),
        display_unit: None,
        description: text!("Position of the front axle"),
        access: Access::Real(|m| m.p.x_start + m.p.speed * (m.time - m.start_time), None),
        depends_like: &[],
    },
    // Last in the table, so that the value references and indices before it stay.
    real!(
        15,
        "fade_in_length",
        "m",
        fade_in_length,
        "Random road: the length after x_start over which the road fades in from zero (a smoothstep window, so the road and its slope are zero under all four wheels at the start); 0: no fade. The other profiles are zero before feature_start"
    ),
    rate!(
        16,
        "zdot_rl",
        0,
        "Ground rate under the rear-left wheel: the exact time derivative of z_rl (for the rover's zdot_rl)"
    ),
    rate!(
        17,
        "zdot_rr",
        1,
        "Ground rate under the rear-right wheel: the exact time derivative of z_rr (for the rover's zdot_rr)"
    ),
    rate!(
        18,
        "zdot_fl",
        2,
        "Ground rate under the front-left wheel: the exact time derivative of z_fl (for the rover's zdot_fl)"
    ),
    rate!(
        19,
        "zdot_fr",
        3,
        "Ground rate under the front-right wheel: the exact time derivative of z_fr (for the rover's zdot_fr)"
    ),
];
