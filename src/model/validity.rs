//! The checks of a parameter set that need its assembled system, not one parameter alone: the
//! equations must be finite numbers, and the rover standing on its wheels must be stable.

use super::contact::ContactModel;
use super::params::{FrontMount, ParamError, Params, Rule, RULES};
use super::system::{System, NU, NX};
use nalgebra::{Complex, SMatrix};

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
    if eig.iter().all(|l| l.re < -1e-10 * scale) {
        return Ok(());
    }
    Err(cause(p))
}

/// Why a system on its wheels does not decay: the weight's moment above the springs' in roll
/// or pitch, an undamped wheel pair, or (no known cause) the eigenvalues themselves.
fn cause(p: &Params) -> ParamError {
    let wh = p.weight() * p.h;
    let roll = p.k_r * (p.l_1 * p.l_1 + p.l_2 * p.l_2);
    // The front pair's rate at the frame: in series with the mount when it is compliant.
    let front = match p.front_mount {
        FrontMount::Pinned => 2.0 * p.k_f,
        FrontMount::Compliant => 2.0 * p.k_f * p.k_2 / (2.0 * p.k_f + p.k_2),
    };
    let pitch = 2.0 * p.k_r * p.a * p.a + front * p.b * p.b;
    let (name, rule) = if !(roll > wh) {
        (if p.k_r == 0.0 { "k_r" } else { "h" }, Rule::RollTipsOver)
    } else if !(pitch > wh) {
        (if front == 0.0 { "k_f" } else { "h" }, Rule::PitchTipsOver)
    } else if p.c_r == 0.0 {
        ("c_r", Rule::Undamped)
    } else if p.c_f == 0.0 {
        ("c_f", Rule::Undamped)
    } else {
        ("h", Rule::Unstable)
    };
    refusal(p, name, rule)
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
