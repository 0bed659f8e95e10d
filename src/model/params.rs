//! Vehicle parameters, their thesis defaults (model.md section 6) and their validation.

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

/// How the roll and pitch equations are coupled (model.md section 2).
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

impl Default for Params {
    /// The 0.4-scale vehicle as the thesis ran it (Appendix A listing), written as the SI decimals
    /// of the exact conversions (so the description prints them as they are written here); the
    /// tests check each against its customary value times the conversion factor.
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
            coupling: Coupling::Thesis,
            solver: Solver::Exact,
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
        })
    }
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
        write!(f, "parameter {} = {} {}", self.name, self.value, self.rule)
    }
}

impl std::error::Error for ParamError {}

impl Params {
    /// Checks every rule; the first broken one is returned, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        use Rule::*;
        let checks: [(&'static str, f64, Rule); 22] = [
            ("m_r", self.m_r, Positive),
            ("I_xx", self.i_xx, Positive),
            ("I_zz", self.i_zz, Positive),
            ("a", self.a, Positive),
            ("b", self.b, Positive),
            ("l_1", self.l_1, Positive),
            ("l_2", self.l_2, Positive),
            ("h", self.h, Positive),
            ("g", self.g, NonNegative),
            ("k_r", self.k_r, NonNegative),
            ("k_f", self.k_f, NonNegative),
            ("c_r", self.c_r, NonNegative),
            ("c_f", self.c_f, NonNegative),
            ("k_2", self.k_2, NonNegative),
            ("c_2", self.c_2, NonNegative),
            ("solver_step", self.solver_step, Positive),
            ("y_0", self.y_0, Finite),
            ("theta_x_0", self.theta_x_0, Finite),
            ("theta_z_0", self.theta_z_0, Finite),
            ("y_dot_0", self.y_dot_0, Finite),
            ("theta_x_dot_0", self.theta_x_dot_0, Finite),
            ("theta_z_dot_0", self.theta_z_dot_0, Finite),
        ];
        for (name, value, rule) in checks {
            let broken = !value.is_finite()
                || match rule {
                    Positive => value <= 0.0,
                    NonNegative => value < 0.0,
                    _ => false,
                };
            if broken {
                let rule = if value.is_finite() { rule } else { Finite };
                return Err(ParamError { name, value, rule });
            }
        }
        if self.front_mount == FrontMount::Compliant {
            if self.k_2 <= 0.0 {
                return Err(ParamError {
                    name: "k_2",
                    value: self.k_2,
                    rule: Positive,
                });
            }
            if self.c_2 + 2.0 * self.c_f <= 0.0 {
                return Err(ParamError {
                    name: "c_2",
                    value: self.c_2,
                    rule: AxleDamping,
                });
            }
        }
        Ok(())
    }

    /// The sprung weight m_r g, N.
    pub fn weight(&self) -> f64 {
        self.m_r * self.g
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
