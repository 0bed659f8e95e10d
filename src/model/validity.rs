//! The checks of a parameter set that need its assembled system, not one parameter alone: the
//! equations must be finite numbers, and the rover standing on its wheels must be stable.

use super::contact::ContactModel;
use super::params::{FrontMount, ParamError, Params, Rule, RULES};
use super::system::{System, NU, NX};
use nalgebra::{Complex, SMatrix};

/// The largest roll or pitch angle the small-angle model describes, rad (11.5 degrees): sin
/// theta differs from theta by 0.7 % there. Beyond it the FMU warns once and goes on.
pub const SMALL_ANGLE: f64 = 0.2;

/// The rules of the assembled system as (the parameter a refusal names first, rule), for the
/// documentation; [`check`] names the parameter that fits the case.
pub static SYSTEM_RULES: &[(&str, Rule)] = &[
    ("m_r", Rule::Scale),
    ("h", Rule::RollTipsOver),
    ("h", Rule::PitchTipsOver),
    ("c_r", Rule::Undamped),
    ("h", Rule::Unstable),
];

/// Checks the system with every wheel on the ground (`sys`) and, under unilateral contact,
/// those of every contact state: every matrix entry finite, and the rover on its wheels
/// asymptotically stable (every eigenvalue's real part below zero). The first broken rule is
/// returned, naming the parameter that causes it where the cause is a known one.
// Out of line: runs once per parameter set.
#[inline(never)]
pub fn check(p: &Params, sys: &System, contact: Option<&ContactModel>) -> Result<(), ParamError> {
    if let Some(row) = overflowing_row(sys) {
        return Err(refusal(p, divisor(row), Rule::Scale));
    }
    if let Some(c) = contact {
        // (The airborne compliant pair's row divides by c_2 alone.)
        if let Some(row) = (0..8).find_map(|m| overflowing_row(c.system(m))) {
            return Err(refusal(p, divisor(row), Rule::Scale));
        }
    }
    let Some(eig) = spectrum(sys) else {
        return Err(refusal(p, divisor(stiffest_row(sys)), Rule::Scale));
    };
    // An undamped mode's eigenvalues come out with real parts of rounding size: a real part
    // within 1e-10 of the spectrum's scale counts as zero.
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let resolved = 1e-10 * scale;
    if eig.iter().all(|l| l.re < -resolved) {
        return Ok(());
    }
    if let Some(e) = tipping(p) {
        return Err(e);
    }
    // Modes ten orders of magnitude apart (a mass of 1e-300 kg on real springs): the
    // arithmetic cannot tell whether the slow ones decay, and no step resolves both.
    if eig.iter().any(|l| l.norm() < resolved) {
        return Err(refusal(p, divisor(stiffest_row(sys)), Rule::Scale));
    }
    Err(if p.c_r == 0.0 {
        refusal(p, "c_r", Rule::Undamped)
    } else if p.c_f == 0.0 {
        refusal(p, "c_f", Rule::Undamped)
    } else {
        refusal(p, "h", Rule::Unstable)
    })
}

/// The weight's moment m_r g h above the springs' in roll or pitch: the rover tips over.
fn tipping(p: &Params) -> Option<ParamError> {
    let wh = p.weight() * p.h;
    let roll = p.k_r * (p.l_1 * p.l_1 + p.l_2 * p.l_2);
    // The front pair's rate at the frame: in series with the mount when it is compliant.
    let front = match p.front_mount {
        FrontMount::Pinned => 2.0 * p.k_f,
        FrontMount::Compliant => 2.0 * p.k_f * p.k_2 / (2.0 * p.k_f + p.k_2),
    };
    let pitch = 2.0 * p.k_r * p.a * p.a + front * p.b * p.b;
    // (The parameters are finite, so are these: <= is the negation of >.)
    if roll <= wh {
        let name = if p.k_r == 0.0 { "k_r" } else { "h" };
        Some(refusal(p, name, Rule::RollTipsOver))
    } else if pitch <= wh {
        let name = if front == 0.0 { "k_f" } else { "h" };
        Some(refusal(p, name, Rule::PitchTipsOver))
    } else {
        None
    }
}

/// A refusal naming parameter `name` with its value.
fn refusal(p: &Params, name: &'static str, rule: Rule) -> ParamError {
    let value = RULES
        .iter()
        .find(|r| r.name == name)
        .map_or(f64::NAN, |r| (r.value)(p));
    ParamError { name, value, rule }
}

/// The parameter that divides row `row` of the state matrix: a mass or an inertia for the
/// rates, the mount's damping for the pin.
fn divisor(row: usize) -> &'static str {
    match row {
        3 => "m_r",
        4 => "I_xx",
        5 => "I_zz",
        _ => "c_2",
    }
}

/// The rate row with the largest entry: where the ratios are most extreme.
fn stiffest_row(sys: &System) -> usize {
    let size = |i: usize| (0..NX).map(|j| sys.a[(i, j)].abs()).fold(0.0, f64::max);
    (3..NX).fold(3, |best, i| if size(i) > size(best) { i } else { best })
}

/// The first row of a system's matrices with an entry that is not finite.
fn overflowing_row(sys: &System) -> Option<usize> {
    (0..NX).find(|&i| {
        !((0..NX).all(|j| sys.a[(i, j)].is_finite())
            && (0..NU).all(|j| sys.b0[(i, j)].is_finite() && sys.b1[(i, j)].is_finite()))
    })
}

/// The eigenvalues of the state matrix without the pinned axle's unused pin state (its row and
/// column are zero: a constant, no mode); None if they are not finite numbers or the iteration
/// does not converge (ratios of the parameters beyond what the arithmetic holds).
fn spectrum(sys: &System) -> Option<Vec<Complex<f64>>> {
    const EPS: f64 = f64::EPSILON;
    const ITERATIONS: usize = 10_000;
    let eig: Vec<Complex<f64>> = if sys.params().front_mount == FrontMount::Pinned {
        let a: SMatrix<f64, 6, 6> = sys.a.fixed_view::<6, 6>(0, 0).into_owned();
        let s = nalgebra::linalg::Schur::try_new(a, EPS, ITERATIONS)?;
        s.complex_eigenvalues().iter().copied().collect()
    } else {
        let s = nalgebra::linalg::Schur::try_new(sys.a, EPS, ITERATIONS)?;
        s.complex_eigenvalues().iter().copied().collect()
    };
    eig.iter()
        .all(|l| l.re.is_finite() && l.im.is_finite())
        .then_some(eig)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Contact, Coupling, Rover};

    /// Whether the static stiffness of the rover on its wheels, K = sum k g g^T minus the
    /// weight's moment m_r g h on roll and pitch (pinned axle), is positive definite: Sylvester's
    /// criterion on its leading minors, written out from the geometry, not from the model.
    fn statically_stable(p: &Params) -> bool {
        let wheels = [
            ([1.0, p.l_2, -p.a], p.k_r),
            ([1.0, -p.l_1, -p.a], p.k_r),
            ([1.0, 0.0, p.b], 2.0 * p.k_f),
        ];
        let mut k = [[0.0; 3]; 3];
        for (g, kw) in wheels {
            for i in 0..3 {
                for j in 0..3 {
                    k[i][j] += kw * g[i] * g[j];
                }
            }
        }
        if p.coupling == Coupling::Thesis {
            k[1][2] = 0.0;
            k[2][1] = 0.0;
        }
        let wh = p.m_r * p.g * p.h;
        k[1][1] -= wh;
        k[2][2] -= wh;
        let m2 = k[0][0] * k[1][1] - k[0][1] * k[1][0];
        let m3 = k[0][0] * (k[1][1] * k[2][2] - k[1][2] * k[2][1])
            - k[0][1] * (k[1][0] * k[2][2] - k[1][2] * k[2][0])
            + k[0][2] * (k[1][0] * k[2][1] - k[1][1] * k[2][0]);
        k[0][0] > 0.0 && m2 > 0.0 && m3 > 0.0
    }

    #[test]
    fn a_rover_on_its_wheels_is_accepted_exactly_while_it_is_statically_stable() {
        // With damping on every wheel the rover settles exactly when its static stiffness is
        // positive definite: the refusal follows Sylvester's criterion across the tipping
        // height, in both couplings and contact laws.
        for (coupling, contact) in [
            (Coupling::Full, Contact::Unilateral),
            (Coupling::Full, Contact::Bilateral),
            (Coupling::Thesis, Contact::Bilateral),
        ] {
            let mut accepted = 0;
            for i in 0..60 {
                let h = 0.5 + 0.25 * i as f64;
                let p = Params {
                    h,
                    coupling,
                    contact,
                    ..Params::default()
                };
                let stable = statically_stable(&p);
                match Rover::new(p) {
                    Ok(_) => {
                        assert!(stable, "h = {h} accepted");
                        accepted += 1;
                    }
                    Err(e) => {
                        assert!(!stable, "h = {h} refused: {e}");
                        assert_eq!((e.name, e.value, e.rule), ("h", h, Rule::RollTipsOver));
                    }
                }
            }
            // The roll stiffness k_r (l_1^2 + l_2^2) = 2,721 N m/rad holds m_r g h up to h of
            // about 12.5 m: both sides of it were tried.
            assert!((40..55).contains(&accepted), "{accepted}");
        }
    }

    #[test]
    fn twenty_metres_up_the_rover_tips_over_and_the_message_says_so() {
        let e = Rover::new(Params {
            h: 20.0,
            ..Params::default()
        })
        .unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("parameter h = 20 makes the rover tip over sideways"),
            "{text}"
        );
        assert!(text.contains("m_r g h"), "{text}");
    }

    #[test]
    fn a_pitch_stiffness_below_the_weight_moment_is_named() {
        // Rear axle 0.3 m behind the c.g. and no front springs: pitch 2 k_r a^2 = 783 N m/rad
        // against m_r g h = 1,744 N m at h = 8 m, while the roll stiffness 2,721 holds.
        let p = Params {
            a: 0.3,
            k_f: 0.0,
            h: 8.0,
            ..Params::default()
        };
        let e = Rover::new(p).unwrap_err();
        assert_eq!((e.name, e.rule), ("k_f", Rule::PitchTipsOver));
    }

    #[test]
    fn an_undamped_rover_is_refused_naming_the_damping() {
        let p = Params {
            c_r: 0.0,
            c_f: 0.0,
            ..Params::default()
        };
        let e = Rover::new(p).unwrap_err();
        assert_eq!((e.name, e.value, e.rule), ("c_r", 0.0, Rule::Undamped));
        // A little damping is enough.
        assert!(Rover::new(Params {
            c_r: 1e-3,
            c_f: 1e-3,
            ..Params::default()
        })
        .is_ok());
    }

    #[test]
    fn ratios_beyond_the_arithmetic_are_refused_when_the_rover_is_built() {
        // k_r / m_r = 4e303 is a number, but the modes it gives are not: refused now, not at
        // the first step.
        for (name, p) in [
            (
                "m_r",
                Params {
                    m_r: 1e-300,
                    ..Params::default()
                },
            ),
            (
                "m_r",
                Params {
                    m_r: 1e-300,
                    ..Params::thesis()
                },
            ),
            (
                "I_zz",
                Params {
                    i_zz: 1e-305,
                    ..Params::default()
                },
            ),
        ] {
            let e = Rover::new(p).unwrap_err();
            assert_eq!((e.name, e.rule), (name, Rule::Scale), "{e}");
        }
    }

    #[test]
    fn a_tunable_change_that_makes_the_rover_unstable_is_refused_and_changes_nothing() {
        let mut r = Rover::new(Params {
            y_0: 0.01,
            ..Params::default()
        })
        .unwrap();
        r.step(0.01).unwrap();
        let before = (r.state(), r.params().clone(), *r.modal());
        // k_r (l_1^2 + l_2^2) = 31 N m/rad against m_r g h = 55 N m.
        let soft = Params {
            k_r: 50.0,
            ..r.params().clone()
        };
        let e = r.set_params(soft).unwrap_err();
        assert_eq!((e.name, e.rule), ("h", Rule::RollTipsOver));
        assert_eq!((r.state(), r.params().clone(), *r.modal()), before);
    }
}
