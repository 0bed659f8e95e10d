//! Vehicle parameters, their thesis defaults and their validation (one rule table, [`RULES`],
//! that both [`Params::validate`] and the generated documentation read).

use std::fmt;

/// Exact conversion factors from the thesis's customary units to SI.
pub mod units {
    /// One foot in metres.
    pub const FT: f64 = 0.3048;
    /// One inch in metres.
    pub const IN: f64 = 0.0254;
    /// One pound-force in newtons.
    pub const LBF: f64 = 4.448_221_615_260_5;
    /// One slug (lbf s^2 / ft) in kilograms.
    pub const SLUG: f64 = LBF / FT;
    /// Standard Earth gravity, m/s^2.
    pub const G_EARTH: f64 = 9.806_65;
    /// Mars surface gravity, m/s^2.
    pub const G_MARS: f64 = 3.720_76;
}

/// How the roll and pitch equations are coupled (docs/rover.md, "Coupling").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    /// Equations (15) of the thesis, the Appendix A listing: no roll-pitch cross terms.
    Thesis = 1,
    /// The consistent four-wheel geometry with the rear pair's roll-pitch coupling.
    Full = 2,
}

/// How the front axle is joined to the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrontMount {
    /// Pin joint at the axle centre (the thesis model).
    Pinned = 1,
    /// Spring k_2 and damper c_2 in series with the front wheels (Appendix B).
    Compliant = 2,
}

/// The time integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// The exact discrete map of the linear system (matrix exponential).
    Exact = 1,
    /// DYNAMO's forward Euler with internal step `solver_step`.
    Euler = 2,
}

/// How the wheels meet the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// The thesis's linear model: a wheel whose load would fall below zero pulls at the ground.
    Bilateral = 1,
    /// Wheels push and never pull: a support whose compression or load reaches zero leaves the
    /// ground and touches down again when both are positive.
    Unilateral = 2,
}

macro_rules! enum_from_i32 {
    ($t:ty { $($v:expr => $name:ident),* }) => {
        impl $t {
            /// The enumeration's value from its FMI integer, if it is one.
            pub fn from_i32(v: i32) -> Option<Self> {
                match v { $($v => Some(Self::$name),)* _ => None }
            }
            /// The enumeration's name as written in the variable table.
            pub fn name(self) -> &'static str {
                match self { $(Self::$name => stringify!($name),)* }
            }
        }
    };
}
enum_from_i32!(Coupling { 1 => Thesis, 2 => Full });
enum_from_i32!(FrontMount { 1 => Pinned, 2 => Compliant });
enum_from_i32!(Solver { 1 => Exact, 2 => Euler });
enum_from_i32!(Contact { 1 => Bilateral, 2 => Unilateral });

/// Every parameter of the ride model, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Sprung (rolling) mass, kg.
    pub m_r: f64,
    /// Roll inertia about the roll axis, kg m^2.
    pub i_xx: f64,
    /// Pitch inertia about the pitch axis, kg m^2.
    pub i_zz: f64,
    /// c.g. to rear axle, m (the rear axle is behind the c.g.).
    pub a: f64,
    /// c.g. to front axle, m.
    pub b: f64,
    /// c.g. to the rear-right wheel, lateral, m.
    pub l_1: f64,
    /// c.g. to the rear-left wheel, lateral, m.
    pub l_2: f64,
    /// c.g. height above the roll and pitch axes, m.
    pub h: f64,
    /// Gravity, m/s^2.
    pub g: f64,
    /// Rear wheel rate, per wheel, N/m.
    pub k_r: f64,
    /// Front wheel rate, per wheel, N/m.
    pub k_f: f64,
    /// Rear wheel damping, per wheel, N s/m.
    pub c_r: f64,
    /// Front wheel damping, per wheel, N s/m.
    pub c_f: f64,
    /// Front mount spring (compliant mount only), N/m.
    pub k_2: f64,
    /// Front mount damper (compliant mount only), N s/m.
    pub c_2: f64,
    /// Front axle joint.
    pub front_mount: FrontMount,
    /// Roll-pitch coupling variant.
    pub coupling: Coupling,
    /// Integration scheme.
    pub solver: Solver,
    /// Wheel-ground contact law.
    pub contact: Contact,
    /// Internal step of the euler solver, s.
    pub solver_step: f64,
    /// Initial vertical displacement, m.
    pub y_0: f64,
    /// Initial roll angle, rad.
    pub theta_x_0: f64,
    /// Initial pitch angle, rad.
    pub theta_z_0: f64,
    /// Initial vertical velocity, m/s.
    pub y_dot_0: f64,
    /// Initial roll rate, rad/s.
    pub theta_x_dot_0: f64,
    /// Initial pitch rate, rad/s.
    pub theta_z_dot_0: f64,
}

impl Params {
    /// The thesis's own model of the vehicle: the defaults with `coupling = thesis` and
    /// `contact = bilateral`, the equations of the Appendix A listing.
    pub fn thesis() -> Self {
        Params {
            coupling: Coupling::Thesis,
            contact: Contact::Bilateral,
            ..Params::default()
        }
    }
}

impl Default for Params {
    /// The 0.4-scale vehicle as the thesis measured and ran it (Appendix A listing), written as
    /// the SI decimals of the exact conversions (so the description prints them as they are
    /// written here; the tests check each against its customary value times the conversion
    /// factor), with the physically consistent equations: the full roll-pitch coupling and
    /// wheels that push only ([`Params::thesis`] is the thesis's own model).
    fn default() -> Self {
        Params {
            // 1.52 slug
            m_r: 22.18273246455367,
            // 3.73 and 6.67 slug ft^2
            i_xx: 5.057200947276123,
            i_zz: 9.043305715370439,
            // 22.25, 34.75, 21.0, 23.0 and 10.0 in
            a: 0.56515,
            b: 0.88265,
            l_1: 0.5334,
            l_2: 0.5842,
            h: 0.254,
            // The listing's sprung weight w_r = 49 lbf on m_r = 1.52 slug.
            g: 9.825789473684212,
            // 298 lbf/ft and 2.0 lbf s/ft per wheel
            k_r: 4348.983075287496,
            k_f: 4348.983075287496,
            c_r: 29.187805874412724,
            c_f: 29.187805874412724,
            // A stiff rubber mount: about ten times the front pair's rate, lightly damped.
            k_2: 40_000.0,
            c_2: 200.0,
            front_mount: FrontMount::Pinned,
            coupling: Coupling::Full,
            solver: Solver::Exact,
            contact: Contact::Unilateral,
            solver_step: 0.001,
            y_0: 0.0,
            theta_x_0: 0.0,
            theta_z_0: 0.0,
            y_dot_0: 0.0,
            theta_x_dot_0: 0.0,
            theta_z_dot_0: 0.0,
        }
    }
}

/// The rule a parameter breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// The value is NaN or infinite.
    Finite,
    /// The value must be strictly positive.
    Positive,
    /// The value must not be negative.
    NonNegative,
    /// With the compliant mount the massless axle needs damping (c_2 + 2 c_f > 0) to be a state.
    AxleDamping,
    /// With the compliant mount and unilateral contact the mount needs damping (c_2 > 0): with
    /// the front pair in the air the axle would be algebraic.
    AirborneAxleDamping,
    /// With the other parameters the value makes the equations of motion overflow (a mass or
    /// inertia many orders of magnitude below the springs and dampers it carries).
    Scale,
    /// `coupling = thesis` with `contact = unilateral`: the thesis's dropped cross terms make
    /// the equations with a support off the ground gain energy.
    ThesisCouplingUnilateral,
    /// The rear wheels' roll stiffness k_r (l_1^2 + l_2^2) is not above the destabilising
    /// moment m_r g h: the rover tips over sideways.
    RollTipsOver,
    /// The wheels' pitch stiffness (2 k_r a^2 + the front pair's b^2) is not above m_r g h:
    /// the rover tips over forwards or backwards.
    PitchTipsOver,
    /// A mode of the rover on its wheels is undamped (a damping of zero): it never settles.
    Undamped,
    /// The rover on its wheels has a mode that does not decay (an eigenvalue of the system
    /// with every wheel on the ground has a real part >= 0).
    Unstable,
}

impl Rule {
    /// Whether a value keeps the rule on its own (every rule implies finiteness);
    /// [`Rule::AxleDamping`], [`Rule::AirborneAxleDamping`] and
    /// [`Rule::ThesisCouplingUnilateral`] also need the other parameters: see
    /// [`Params::validate`]; the rules of the assembled system (stability, scale) are checked
    /// by the model when it is built.
    pub fn admits(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Rule::Finite
                | Rule::AxleDamping
                | Rule::AirborneAxleDamping
                | Rule::Scale
                | Rule::ThesisCouplingUnilateral
                | Rule::RollTipsOver
                | Rule::PitchTipsOver
                | Rule::Undamped
                | Rule::Unstable => true,
                Rule::Positive => value > 0.0,
                Rule::NonNegative => value >= 0.0,
            }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Rule::Finite => "must be finite",
            Rule::Positive => "must be > 0",
            Rule::NonNegative => "must be >= 0",
            Rule::AxleDamping => {
                "with front_mount = compliant, c_2 + 2 c_f must be > 0 (the massless axle needs damping)"
            }
            Rule::AirborneAxleDamping => {
                "with front_mount = compliant and contact = unilateral, c_2 must be > 0 (with the front pair in the air the massless axle hangs on the mount's damper)"
            }
            Rule::Scale => {
                "makes the equations of motion overflow or underflow with the other parameters (the ratios of the springs and dampers to it, or the modes they give, are not finite numbers)"
            }
            Rule::ThesisCouplingUnilateral => {
                "(thesis) is refused with contact = unilateral (2): the thesis's coupling drops the rear wheels' roll-pitch cross terms, which with a wheel off the ground makes the equations gain energy (the rover can climb without bound); set coupling = 2 (full), or contact = 1 (bilateral) for the thesis's own model"
            }
            Rule::RollTipsOver => {
                "makes the rover tip over sideways: the rear wheels' roll stiffness k_r (l_1^2 + l_2^2) is not above the destabilising moment m_r g h of the sprung weight, so the equilibrium on its wheels is unstable (lower h or stiffen the wheels)"
            }
            Rule::PitchTipsOver => {
                "makes the rover tip over in pitch: the wheels' pitch stiffness 2 k_r a^2 + (front pair's rate) b^2 is not above the destabilising moment m_r g h of the sprung weight, so the equilibrium on its wheels is unstable (lower h or stiffen the wheels)"
            }
            Rule::Undamped => {
                "leaves a mode of the rover on its wheels undamped: it would never settle (an eigenvalue with a real part of zero); give the wheels some damping"
            }
            Rule::Unstable => {
                "makes the rover on its wheels unstable: the system with every wheel on the ground has an eigenvalue with a real part >= 0"
            }
        })
    }
}

/// One validity rule of the table: a parameter (by its name in the FMU's variable table), how
/// to read it, its rule, and whether it applies only with the compliant front mount.
#[derive(Clone, Copy, Debug)]
pub struct ParamRule {
    /// The parameter's name.
    pub name: &'static str,
    /// Reads its value.
    pub value: fn(&Params) -> f64,
    /// The rule.
    pub rule: Rule,
    /// Checked only with `front_mount = compliant`.
    pub compliant_only: bool,
}

impl ParamRule {
    /// The rule as a user reads it, e.g. "m_r must be > 0" or "with front_mount = compliant:
    /// k_2 must be > 0".
    pub fn text(&self) -> String {
        match (self.rule, self.compliant_only) {
            (r @ (Rule::AxleDamping | Rule::AirborneAxleDamping), _) => r.to_string(),
            (r @ Rule::ThesisCouplingUnilateral, _) => format!("coupling = 1 {r}"),
            (rule, true) => format!("with front_mount = compliant, {} {rule}", self.name),
            (rule, false) => format!("{} {rule}", self.name),
        }
    }
}

macro_rules! rules {
    ($($name:literal $get:tt $rule:ident $($compliant:ident)?),* $(,)?) => {
        /// Every validity rule of the parameters, in the order they are checked.
        pub static RULES: &[ParamRule] = &[$(ParamRule {
            name: $name,
            value: rules!(@get $get),
            rule: Rule::$rule,
            compliant_only: rules!(@c $($compliant)?),
        }),*];
    };
    (@get $field:ident) => { |p| p.$field };
    (@get { $value:expr }) => { $value };
    (@c) => { false };
    (@c compliant) => { true };
}

rules! {
    "m_r" m_r Positive,
    "I_xx" i_xx Positive,
    "I_zz" i_zz Positive,
    "a" a Positive,
    "b" b Positive,
    "l_1" l_1 Positive,
    "l_2" l_2 Positive,
    "h" h Positive,
    "g" g NonNegative,
    "k_r" k_r NonNegative,
    "k_f" k_f NonNegative,
    "c_r" c_r NonNegative,
    "c_f" c_f NonNegative,
    "k_2" k_2 NonNegative,
    "c_2" c_2 NonNegative,
    "solver_step" solver_step Positive,
    "y_0" y_0 Finite,
    "theta_x_0" theta_x_0 Finite,
    "theta_z_0" theta_z_0 Finite,
    "y_dot_0" y_dot_0 Finite,
    "theta_x_dot_0" theta_x_dot_0 Finite,
    "theta_z_dot_0" theta_z_dot_0 Finite,
    // The mount's spring and the axle's damping make y_a a well-posed first-order state.
    "k_2" k_2 Positive compliant,
    "c_2" c_2 AxleDamping compliant,
    "c_2" c_2 AirborneAxleDamping compliant,
    // (The switch's FMI integer, for the message.)
    "coupling" { |p| p.coupling as i32 as f64 } ThesisCouplingUnilateral,
}

/// A parameter that breaks a rule: its name (as in the FMU's variable table), value and the rule.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name.
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: Rule,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let value = crate::num::Num(self.value);
        write!(f, "parameter {} = {value} {}", self.name, self.rule)
    }
}

impl std::error::Error for ParamError {}

impl Params {
    /// Checks every rule of [`RULES`]; the first broken one is returned, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let compliant = self.front_mount == FrontMount::Compliant;
        for r in RULES.iter().filter(|r| compliant || !r.compliant_only) {
            let value = (r.value)(self);
            let axle_damped = match r.rule {
                Rule::AxleDamping => self.c_2 + 2.0 * self.c_f > 0.0,
                Rule::AirborneAxleDamping => self.contact != Contact::Unilateral || self.c_2 > 0.0,
                Rule::ThesisCouplingUnilateral => {
                    self.coupling != Coupling::Thesis || self.contact != Contact::Unilateral
                }
                _ => true,
            };
            if !(r.rule.admits(value) && axle_damped) {
                let rule = if value.is_finite() {
                    r.rule
                } else {
                    Rule::Finite
                };
                return Err(ParamError {
                    name: r.name,
                    value,
                    rule,
                });
            }
        }
        Ok(())
    }

    /// The sprung weight m_r g, N.
    pub fn weight(&self) -> f64 {
        self.m_r * self.g
    }

    /// The static loads of the supports in `mask` (bits of the system's `support` module: 1
    /// rear-left, 2 rear-right, 4 the front pair), N: the whole weight m_r g when every support
    /// is on the ground (exactly, not as a sum of shares), none when no support is.
    pub fn supported_weight(&self, mask: u8) -> f64 {
        if mask & 7 == 7 {
            return self.weight();
        }
        let [rl, rr, fl, fr] = self.static_loads();
        [(1, rl), (2, rr), (4, fl + fr)]
            .iter()
            .filter(|(bit, _)| mask & bit != 0)
            .map(|(_, w)| w)
            .sum()
    }

    /// Static wheel loads [rl, rr, fl, fr], N: the rear pair carries W b/(a+b), split by the moment
    /// balance about the roll axis; the front wheels share W a/(a+b) equally.
    pub fn static_loads(&self) -> [f64; 4] {
        let w = self.weight();
        let rear = w * self.b / (self.a + self.b);
        let front = w * self.a / (self.a + self.b);
        let rr = rear * self.l_2 / (self.l_1 + self.l_2);
        let rl = rear * self.l_1 / (self.l_1 + self.l_2);
        [rl, rr, front / 2.0, front / 2.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_exact_conversions_of_the_thesis_values() {
        use units::*;
        let p = Params::default();
        // Each SI decimal is the customary value times the exact factor, to the last bit or two
        // (22.25 * 0.0254 rounds to the double below 0.56515).
        let close = |x: f64, y: f64| (x - y).abs() <= 4.0 * f64::EPSILON * y.abs();
        assert!(close(p.m_r, 1.52 * SLUG));
        assert!(close(p.i_xx, 3.73 * SLUG * FT * FT));
        assert!(close(p.i_zz, 6.67 * SLUG * FT * FT));
        assert!(close(p.a, 22.25 * IN) && close(p.b, 34.75 * IN));
        assert!(close(p.l_1, 21.0 * IN) && close(p.l_2, 23.0 * IN) && close(p.h, 10.0 * IN));
        assert!(close(p.g, 49.0 * LBF / (1.52 * SLUG)));
        assert!(close(p.k_r, 298.0 * LBF / FT) && p.k_f == p.k_r);
        assert!(close(p.c_r, 2.0 * LBF / FT) && p.c_f == p.c_r);
        // ... and the decimals themselves, not the products' roundings.
        assert_eq!((p.a, p.b, p.l_2), (0.56515, 0.88265, 0.5842));
        assert!(p.validate().is_ok());
    }

    #[test]
    fn validation_names_the_parameter_and_rule() {
        let p = Params {
            i_zz: 0.0,
            ..Params::default()
        };
        let e = p.validate().unwrap_err();
        assert_eq!((e.name, e.rule), ("I_zz", Rule::Positive));
        let p = Params {
            c_f: -1.0,
            ..Params::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "c_f");
        let p = Params {
            k_r: f64::NAN,
            ..Params::default()
        };
        assert_eq!(p.validate().unwrap_err().rule, Rule::Finite);
        let p = Params {
            y_0: f64::INFINITY,
            ..Params::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "y_0");
        let p = Params {
            solver_step: 0.0,
            ..Params::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "solver_step");
        // k_2 = 0 is harmless while pinned, an error when compliant.
        let p = Params {
            k_2: 0.0,
            ..Params::default()
        };
        assert!(p.validate().is_ok());
        let p = Params {
            front_mount: FrontMount::Compliant,
            ..p
        };
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "parameter k_2 = 0 must be > 0"
        );
        let p = Params {
            front_mount: FrontMount::Compliant,
            c_2: 0.0,
            c_f: 0.0,
            ..Params::default()
        };
        assert_eq!(p.validate().unwrap_err().rule, Rule::AxleDamping);
    }

    #[test]
    fn every_rule_of_the_table_refuses_its_bad_values() {
        // A value breaking each rule, written into the field through the variable-table name.
        let set = |p: &mut Params, name: &str, v: f64| match name {
            "m_r" => p.m_r = v,
            "I_xx" => p.i_xx = v,
            "I_zz" => p.i_zz = v,
            "a" => p.a = v,
            "b" => p.b = v,
            "l_1" => p.l_1 = v,
            "l_2" => p.l_2 = v,
            "h" => p.h = v,
            "g" => p.g = v,
            "k_r" => p.k_r = v,
            "k_f" => p.k_f = v,
            "c_r" => p.c_r = v,
            "c_f" => p.c_f = v,
            "k_2" => p.k_2 = v,
            "c_2" => p.c_2 = v,
            "solver_step" => p.solver_step = v,
            "y_0" => p.y_0 = v,
            "theta_x_0" => p.theta_x_0 = v,
            "theta_z_0" => p.theta_z_0 = v,
            "y_dot_0" => p.y_dot_0 = v,
            "theta_x_dot_0" => p.theta_x_dot_0 = v,
            "theta_z_dot_0" => p.theta_z_dot_0 = v,
            _ => panic!("no parameter {name}"),
        };
        for r in RULES.iter().filter(|r| {
            !matches!(
                r.rule,
                Rule::AxleDamping | Rule::AirborneAxleDamping | Rule::ThesisCouplingUnilateral
            )
        }) {
            let bad: &[f64] = match r.rule {
                Rule::Positive => &[0.0, -1.0, f64::NAN],
                Rule::NonNegative => &[-1e-9, f64::NEG_INFINITY],
                _ => &[f64::NAN, f64::INFINITY],
            };
            for &v in bad {
                let mut p = Params::default();
                if r.compliant_only {
                    p.front_mount = FrontMount::Compliant;
                }
                set(&mut p, r.name, v);
                let e = p.validate().unwrap_err();
                assert_eq!(e.name, r.name, "{} = {v}", r.name);
                // The read-back goes through the table's own accessor.
                assert!((r.value)(&p).to_bits() == v.to_bits());
            }
            // The boundary value a NonNegative rule allows.
            if r.rule == Rule::NonNegative {
                let mut p = Params::default();
                set(&mut p, r.name, 0.0);
                assert!(p.validate().is_ok(), "{} = 0", r.name);
            }
        }
        assert_eq!(
            RULES.iter().map(|r| r.text()).collect::<Vec<_>>()[0],
            "m_r must be > 0"
        );
        let n = RULES.len();
        assert_eq!(RULES[n - 3].text(), Rule::AxleDamping.to_string());
        assert_eq!(RULES[n - 2].text(), Rule::AirborneAxleDamping.to_string());
        assert!(RULES[n - 1]
            .text()
            .starts_with("coupling = 1 (thesis) is refused"));
        // The mount damping needed in the air under unilateral contact only.
        let mut p = Params {
            front_mount: FrontMount::Compliant,
            c_2: 0.0,
            ..Params::thesis()
        };
        assert!(p.validate().is_ok());
        p.contact = Contact::Unilateral;
        assert_eq!(p.validate().unwrap_err().rule, Rule::AirborneAxleDamping);
    }

    #[test]
    fn the_thesis_coupling_is_refused_with_unilateral_contact_only() {
        // The defaults are the consistent model; the thesis's own is the other pair.
        let p = Params::default();
        assert_eq!(
            (p.coupling, p.contact),
            (Coupling::Full, Contact::Unilateral)
        );
        assert!(p.validate().is_ok());
        let t = Params::thesis();
        assert_eq!(
            (t.coupling, t.contact),
            (Coupling::Thesis, Contact::Bilateral)
        );
        assert!(t.validate().is_ok());
        let full_bilateral = Params {
            contact: Contact::Bilateral,
            ..Params::default()
        };
        assert!(full_bilateral.validate().is_ok());
        let bad = Params {
            coupling: Coupling::Thesis,
            ..Params::default()
        };
        let e = bad.validate().unwrap_err();
        assert_eq!(
            (e.name, e.value, e.rule),
            ("coupling", 1.0, Rule::ThesisCouplingUnilateral)
        );
        let text = e.to_string();
        assert!(
            text.starts_with(
                "parameter coupling = 1 (thesis) is refused with contact = unilateral"
            ),
            "{text}"
        );
        assert!(
            text.contains("gain energy") && text.contains("set coupling = 2"),
            "{text}"
        );
    }

    #[test]
    fn supported_weight_sums_the_static_loads_of_the_supports_down() {
        let p = Params::default();
        let [rl, rr, fl, fr] = p.static_loads();
        assert_eq!(p.supported_weight(7), p.weight());
        assert_eq!(p.supported_weight(0), 0.0);
        assert_eq!(p.supported_weight(1), rl);
        assert_eq!(p.supported_weight(2), rr);
        assert_eq!(p.supported_weight(4), fl + fr);
        assert_eq!(p.supported_weight(3), rl + rr);
        assert!((p.supported_weight(5) + rr - p.weight()).abs() < 1e-12 * p.weight());
    }

    #[test]
    fn static_loads_balance_weight_and_moments() {
        let p = Params::default();
        let [rl, rr, fl, fr] = p.static_loads();
        let w = p.weight();
        assert!((rl + rr + fl + fr - w).abs() < 1e-12 * w);
        // Pitch moment about the c.g.: rear pair behind (a), front ahead (b).
        assert!(((rl + rr) * p.a - (fl + fr) * p.b).abs() < 1e-12 * w);
        // Roll moment about the c.g.: rear-right at l_1 to the right, rear-left at l_2 to the left.
        assert!((rr * p.l_1 - rl * p.l_2).abs() < 1e-12 * w);
        // The thesis's w_r = 49 lbf.
        assert!((w / units::LBF - 49.0).abs() < 1e-12);
    }
}
