//! Unilateral wheel contact: wheels that push and never pull.
//!
//! Each support (the rear-left wheel, the rear-right wheel, the front pair) is on the ground
//! while both its spring load k p (p the compression from the spring's free length) and its
//! total load N = k p + c p' are positive. Between switches the system is one of eight linear
//! systems (one per contact state), integrated exactly; every switch inside a step is located
//! in time (Hermite prediction, then safeguarded Newton on the exact solution), so the answer
//! does not depend on the communication step.
//!
//! The contact state is a function of the physical state, the inputs and their slopes: the
//! load's sign does not depend on which system moves the state (for the pinned wheels p' is the
//! body's rate against the ground's; for the compliant mount's massless axle the in-contact and
//! in-the-air loads have the same sign), so it is decided afresh wherever it is needed.

use super::discrete::{Cache, Discretisation};
use super::params::{FrontMount, Params, Solver};
pub use super::quiet::QUIET_MAX;
use super::quiet::{Quiet, Support};
use super::system::{input, support, System, VecU, VecX, NU, NX, YA};
use super::StepError;

/// Number of supports.
pub const NS: usize = 3;
/// The supports' bits in a contact mask, in the order rear-left, rear-right, front pair.
pub const BITS: [u8; NS] = [support::RL, support::RR, support::F];
/// Names of the supports, for messages.
pub const NAMES: [&str; NS] = ["rear-left wheel", "rear-right wheel", "front pair"];

/// The longest stretch of a step searched for switches at once, in seconds: short against the
/// vehicle's periods (its highest mode is under 10 Hz), so a load that dips below zero and
/// recovers inside a step is seen by the Hermite test.
pub const MAX_PIECE: f64 = 0.002;
// More switches than this in one step is a chattering parameter set, refused.
const MAX_SWITCHES: u32 = 10_000;
// Switches of one switching function in quick succession (each within SLIDE_WINDOW of the one
// before) beyond which its support slides (held off for the rest of the step). Bounces are far
// apart against the window; a sliding contact is driven back across at once.
const SLIDING: u32 = 4;
const SLIDE_WINDOW: f64 = 1e-6;
// Switch times are located to this, in seconds.
const TIME_TOL: f64 = 1e-13;

/// The two switching functions of every support, [spring load, total load] in newtons, and
/// their time derivatives.
pub type Switching = [[f64; 2]; NS];

/// The systems of every contact state and the supports' data.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactModel {
    systems: Vec<System>,
    supports: [Support; NS],
    // Each support's row times B1 of the ground system (its deflection's share of the inputs).
    row_b1: [[f64; NU]; NS],
    quiet: Quiet,
}

impl ContactModel {
    /// The eight systems of a parameter set (assumed validated), by contact mask.
    pub fn new(p: &Params) -> Self {
        let systems: Vec<System> = (0..8u8).map(|m| System::with_contact(p, m)).collect();
        let stat = p.static_loads();
        let mut rl = Support {
            row: [0.0; NX],
            sel: [0.0; NU],
            k: p.k_r,
            c: p.c_r,
            w: stat[0],
        };
        rl.row[..3].copy_from_slice(&[1.0, p.l_2, -p.a]);
        rl.sel[input::Z_RL] = 1.0;
        let mut rr = Support {
            w: stat[1],
            row: [0.0; NX],
            sel: [0.0; NU],
            ..rl
        };
        rr.row[..3].copy_from_slice(&[1.0, -p.l_1, -p.a]);
        rr.sel[input::Z_RR] = 1.0;
        let mut f = Support {
            row: [0.0; NX],
            sel: [0.0; NU],
            k: 2.0 * p.k_f,
            c: 2.0 * p.c_f,
            w: stat[2] + stat[3],
        };
        match p.front_mount {
            FrontMount::Pinned => f.row[..3].copy_from_slice(&[1.0, 0.0, p.b]),
            FrontMount::Compliant => f.row[YA] = 1.0,
        }
        f.sel[input::Z_FL] = 0.5;
        f.sel[input::Z_FR] = 0.5;
        let supports = [rl, rr, f];
        let quiet = Quiet::new(&systems[support::ALL as usize], &supports);
        let b1 = &systems[support::ALL as usize].b1;
        let row_b1 = supports
            .map(|sp| std::array::from_fn(|j| (0..NX).map(|i| sp.row[i] * b1[(i, j)]).sum()));
        ContactModel {
            systems,
            supports,
            row_b1,
            quiet,
        }
    }

    /// How long from now, at least, no support can leave the ground: from the shifted state
    /// xi (of the system with every support on the ground) with inputs u + ud t (`ramp`: ud
    /// is not zero), the time over which a bound proves every switching function positive
    /// (0 if it proves nothing). Over that time the motion is the bilateral system's, and a
    /// step within it is that system's exact step, without pieces or switching functions.
    #[inline]
    pub fn quiet_for(&self, xi: &VecX, u: &VecU, ud: &VecU, ramp: bool) -> f64 {
        self.quiet.horizon(xi, u, ud, ramp)
    }

    /// The system of a contact mask.
    pub fn system(&self, mask: u8) -> &System {
        &self.systems[mask as usize]
    }

    /// The switching functions at a physical state under the system of `mask`, with their
    /// time derivatives (inputs linear in time).
    // Out of line: called from several places, and large (the library stays small).
    #[inline(never)]
    pub fn switching(&self, mask: u8, x: &VecX, u: &VecU, ud: &VecU) -> (Switching, Switching) {
        let sys = self.system(mask);
        let xd = sys.a * x + sys.b0 * u + sys.b1 * ud + sys.bias;
        let xdd = sys.a * xd + sys.b0 * ud;
        let mut g = [[0.0; 2]; NS];
        let mut dg = [[0.0; 2]; NS];
        for (s, sp) in self.supports.iter().enumerate() {
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
            let d = dot(&sp.row, x.as_slice()) - dot(&sp.sel, u.as_slice());
            let d1 = dot(&sp.row, xd.as_slice()) - dot(&sp.sel, ud.as_slice());
            let d2 = dot(&sp.row, xdd.as_slice());
            g[s] = [sp.w - sp.k * d, sp.w - sp.k * d - sp.c * d1];
            dg[s] = [-sp.k * d1, -sp.k * d1 - sp.c * d2];
        }
        (g, dg)
    }

    /// The contact state at a physical state: a support is on the ground while its spring load
    /// and its total load are both positive (exactly zero counts as off).
    pub fn mask(&self, x: &VecX, u: &VecU, ud: &VecU) -> u8 {
        let (g, _) = self.switching(support::ALL, x, u, ud);
        mask_of(&signs_of(&g))
    }

    /// The physical state after the ideal input step u_before -> u at a communication point:
    /// a support's damper passes on the part of a pushing jump made while it is compressed,
    /// c min(dz, p after the jump); a pulling jump passes nothing.
    pub fn impulse(&self, x: &VecX, u_before: &VecU, u: &VecU) -> VecX {
        let b1 = &self.system(support::ALL).b1;
        x + b1
            * self.jump(&(u - u_before), u, |s| {
                dot(&self.supports[s].row, x.as_slice())
            })
    }

    /// The ground system's shifted state after an input step from `u_before` to `u` at shifted
    /// state xi: [`ContactModel::impulse`]'s jump, without forming the physical state
    /// (xi + B1 (jump + u_before - u)).
    #[inline]
    pub fn shifted_after_step(&self, xi: &VecX, u_before: &VecU, u: &VecU) -> VecX {
        let sys = self.system(support::ALL);
        let du = u - u_before;
        // Each deflection as impulse() reads it from x = xi + B1 u_before.
        let jump = self.jump(&du, u, |s| {
            dot(&self.supports[s].row, xi.as_slice()) + dot(&self.row_b1[s], u_before.as_slice())
        });
        xi + sys.b1 * (jump - du)
    }

    /// The inputs' part of an input step du (to u) that the supports' dampers pass on, from
    /// each support's deflection `deflection(s)` = row . x just before it.
    #[inline]
    fn jump(&self, du: &VecU, u: &VecU, deflection: impl Fn(usize) -> f64) -> VecU {
        let mut jump = VecU::zeros();
        for (s, sp) in self.supports.iter().enumerate() {
            let dz = dot(&sp.sel, du.as_slice());
            // Only a pushing jump (NaN-safe: a NaN jump passes nothing).
            if dz.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            // The compression after the jump, read before the body (or the pin) moves.
            let spring = sp.w - sp.k * (deflection(s) - dot(&sp.sel, u.as_slice()));
            let p_after = if sp.k > 0.0 {
                spring / sp.k
            } else if spring > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            if p_after > 0.0 {
                let amount = dz.min(p_after);
                for (j, &sel) in sp.sel.iter().enumerate() {
                    if sel != 0.0 {
                        jump[j] = amount;
                    }
                }
            }
        }
        jump
    }

    /// Advances the physical state x by h with inputs u + ud t, switching supports on and off
    /// as they meet and leave the ground. Returns the number of switches, the contact state
    /// in force at the end and the time reached: h, or with `stop_at_switch` the time of the
    /// first switch (the exact solver locates it; euler's internal steps have no event
    /// location and always reach h). On an error x is left as it was.
    pub fn advance(
        &self,
        cache: &mut Cache,
        x: &mut VecX,
        (u, ud): (&VecU, &VecU),
        h: f64,
        stop_at_switch: bool,
    ) -> Result<(u32, u8, f64), StepError> {
        let p = self.system(support::ALL).params();
        match p.solver {
            Solver::Exact => self.advance_exact(cache, x, u, ud, h, stop_at_switch),
            Solver::Euler => {
                // Bounded work, as for the bilateral euler step.
                let n = h / p.solver_step;
                if n > super::MAX_EULER_STEPS {
                    return Err(StepError::TooManyEulerSteps(n));
                }
                let y = self.euler(x, u, ud, h, p.solver_step);
                if !y.iter().all(|v| v.is_finite()) {
                    return Err(StepError::NonFinite);
                }
                *x = y;
                Ok((0, self.mask(x, &(u + ud * h), ud), h))
            }
        }
    }

    /// DYNAMO's forward Euler with the law applied at every internal step from the state at
    /// its start (no event location).
    fn euler(&self, x0: &VecX, u0: &VecU, ud: &VecU, h: f64, dt: f64) -> VecX {
        let (n, rest) = super::euler_steps(h, dt);
        let mut x = *x0;
        let mut t = 0.0;
        let go = |x: &mut VecX, t: f64, len: f64| {
            let u = u0 + ud * t;
            let sys = self.system(self.mask(x, &u, ud));
            *x += (sys.a * *x + sys.b0 * u + sys.b1 * ud + sys.bias) * len;
        };
        for k in 0..n {
            go(&mut x, t, dt);
            t = (k + 1) as f64 * dt;
        }
        if rest > 0.0 {
            go(&mut x, t, rest);
        }
        x
    }

    fn advance_exact(
        &self,
        cache: &mut Cache,
        x: &mut VecX,
        u0: &VecU,
        ud: &VecU,
        h: f64,
        stop_at_switch: bool,
    ) -> Result<(u32, u8, f64), StepError> {
        let n = (h / MAX_PIECE).ceil().max(1.0);
        if n > super::MAX_PIECES {
            return Err(StepError::TooManyPieces(n));
        }
        let dt = h / n;
        let n = n as u64;
        let mut xc = *x;
        let mut t = 0.0;
        // The switching functions' signs do not depend on the system they are evaluated under,
        // their rates do: the start's evaluation is reused when its system is the one in force.
        let (g, dg) = self.switching(support::ALL, &xc, u0, ud);
        let mut signs = signs_of(&g);
        let mut here = Some((support::ALL, g, dg));
        let mut switches = 0u32;
        // A sliding contact: under the thesis coupling a support's load rate can jump at its
        // switch, so that the load, at zero, is driven back across from both sides. After a few
        // switches of one function in a step its support is held off the ground for the rest
        // of the step (its load stays zero, never below), and decided afresh at the next
        // communication point.
        let mut count = [0u32; 2 * NS];
        let mut last = [f64::NEG_INFINITY; 2 * NS];
        let mut held_off = 0u8;
        for k in 0..n {
            let t_end = if k + 1 == n { h } else { (k + 1) as f64 * dt };
            loop {
                let mask = mask_of(&signs) & !held_off;
                let sys = self.system(mask);
                let ut = u0 + ud * t;
                let len = t_end - t;
                let x_end = if t == k as f64 * dt && len == dt {
                    propagate_with(cache.get(sys, dt), sys, &xc, &ut, ud, len)
                } else {
                    propagate(sys, &xc, &ut, ud, len)
                };
                if !x_end.iter().all(|v| v.is_finite()) {
                    return Err(StepError::NonFinite);
                }
                let (g0, d0) = match here.take() {
                    Some((m, g, d)) if m == mask => (g, d),
                    _ => self.switching(mask, &xc, &ut, ud),
                };
                let (g1, d1) = self.switching(mask, &x_end, &(u0 + ud * t_end), ud);
                let mut first: Option<(f64, usize, VecX)> = None;
                for s in (0..NS).filter(|&s| held_off & BITS[s] == 0) {
                    for f in 0..2 {
                        let found = self.crossing(
                            (mask, s, f, signs[s][f]),
                            (&xc, &ut, ud),
                            [g0[s][f], d0[s][f], g1[s][f], d1[s][f]],
                            len,
                            first.as_ref().map_or(f64::INFINITY, |c| c.0),
                        );
                        if let Some((tau, xt)) = found {
                            first = Some((tau, 2 * s + f, xt));
                        }
                    }
                }
                match first {
                    None => {
                        xc = x_end;
                        t = t_end;
                        here = Some((mask, g1, d1));
                        break;
                    }
                    Some((tau, i, xt)) => {
                        xc = xt;
                        t += tau;
                        let before = mask_of(&signs) & !held_off;
                        signs[i / 2][i % 2] = !signs[i / 2][i % 2];
                        // Only crossings in quick succession count towards a slide.
                        count[i] = if t - last[i] <= SLIDE_WINDOW {
                            count[i] + 1
                        } else {
                            1
                        };
                        last[i] = t;
                        if count[i] > SLIDING && mask_of(&signs) & BITS[i / 2] == 0 {
                            held_off |= BITS[i / 2];
                        }
                        switches += 1;
                        if switches > MAX_SWITCHES {
                            return Err(StepError::Chattering);
                        }
                        // An early stop is for a change of the contact state (a crossing of
                        // one of a support's two functions may leave it as it was).
                        let after = mask_of(&signs) & !held_off;
                        if stop_at_switch && after != before {
                            *x = xc;
                            return Ok((switches, after, t));
                        }
                    }
                }
            }
        }
        *x = xc;
        Ok((switches, mask_of(&signs) & !held_off, h))
    }

    /// The first time in (0, before) at which switching function (s, f) leaves the side
    /// `positive` it is on, from the piece's start state; with the exact state there. `ends` are
    /// its value and rate at the start and at `len`.
    fn crossing(
        &self,
        (mask, s, f, positive): (u8, usize, usize, bool),
        (x0, u0, ud): (&VecX, &VecU, &VecU),
        [g0, d0, g1, d1]: [f64; 4],
        len: f64,
        before: f64,
    ) -> Option<(f64, VecX)> {
        let side = |g: f64| (g > 0.0) == positive;
        // At the start the function is on its side by definition (it may sit at zero, having
        // just crossed).
        let g0 = if side(g0) { g0 } else { 0.0 };
        // Both ends well on the side: the cubic stays there (|h10|, |h11| <= 4/27 bound the
        // rate terms of the Hermite basis), the usual case, decided without the cubic.
        if side(g1) && g0.abs().min(g1.abs()) > 4.0 / 27.0 * (d0.abs() + d1.abs()) * len {
            return None;
        }
        let cubic = Hermite::new(g0, d0, g1, d1, len);
        let sys = self.system(mask);
        let eval = |tau: f64| -> (f64, f64, VecX) {
            let xt = propagate(sys, x0, u0, ud, tau);
            let (g, dg) = self.switching(mask, &xt, &(u0 + ud * tau), ud);
            (g[s][f], dg[s][f], xt)
        };
        // Bracket [a, b]: on the side at a, off it at b.
        let (a, b, guess) = if !side(g1) {
            let guess = cubic.first_exit(positive).unwrap_or(0.5 * len);
            (0.0, len, guess)
        } else {
            // Both ends on the side: a dip inside is possible only where the cubic leaves it.
            let exit = cubic.first_exit(positive)?;
            let deepest = cubic.extremum_after(exit).min(len);
            let (g, _, _) = eval(deepest);
            if side(g) {
                return None;
            }
            (0.0, deepest, exit.min(deepest))
        };
        if a >= before {
            return None;
        }
        let (mut a, mut b, mut tau) = (a, b, guess.clamp(a, b));
        let mut last: Option<(f64, VecX)> = None;
        for _ in 0..200 {
            let (g, dg, xt) = eval(tau);
            let on = side(g);
            if on {
                a = tau;
            } else {
                b = tau;
                last = Some((tau, xt));
            }
            if b - a <= TIME_TOL {
                break;
            }
            // Newton, aimed a little past the root towards the other end of the bracket, so
            // that once it has converged the next evaluation closes the bracket.
            let nudge = if on { 0.25 } else { -0.25 } * TIME_TOL;
            let newton = tau - g / dg + nudge;
            tau = if newton > a && newton < b && newton.is_finite() {
                newton
            } else {
                0.5 * (a + b)
            };
        }
        // The state just past the crossing: at b, where the function is off its side.
        let (tb, xb) = match last {
            Some((tl, xl)) if tl == b => (tl, xl),
            _ => {
                let (_, _, xt) = eval(b);
                (b, xt)
            }
        };
        (tb < before).then_some((tb, xb))
    }
}

/// a . b.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Whether each switching function is positive.
fn signs_of(g: &Switching) -> [[bool; 2]; NS] {
    g.map(|s| s.map(|v| v > 0.0))
}

/// The contact mask of the switching functions' signs.
fn mask_of(signs: &[[bool; 2]; NS]) -> u8 {
    let mut m = 0;
    for (s, bit) in BITS.iter().enumerate() {
        if signs[s][0] && signs[s][1] {
            m |= bit;
        }
    }
    m
}

/// The physical state after len under one system, by a fresh exact discretisation.
fn propagate(sys: &System, x: &VecX, u: &VecU, ud: &VecU, len: f64) -> VecX {
    if len <= 0.0 {
        return *x;
    }
    propagate_with(&Discretisation::new(sys, len), sys, x, u, ud, len)
}

/// The physical state after len under one system with its discretisation d of that length.
fn propagate_with(
    d: &Discretisation,
    sys: &System,
    x: &VecX,
    u: &VecU,
    ud: &VecU,
    len: f64,
) -> VecX {
    // The constant forcing through the input and state offsets of the system (its loads and
    // the airborne pin's offset), so the map needs no column of its own.
    let mut xi = sys.shifted(x, u) + sys.state_offset;
    if !d.advance(&mut xi, &(u + sys.input_bias), ud) {
        return VecX::repeat(f64::NAN);
    }
    sys.physical(&(xi - sys.state_offset), &(u + ud * len))
}

/// The cubic Hermite interpolant of a function from its values and rates at 0 and len.
struct Hermite {
    c: [f64; 4],
    len: f64,
}

impl Hermite {
    fn new(g0: f64, d0: f64, g1: f64, d1: f64, len: f64) -> Self {
        // In s = t / len: H(s) = g0 + m0 s + (3 (g1 - g0) - 2 m0 - m1) s^2 + (2 (g0 - g1) + m0 + m1) s^3.
        let (m0, m1) = (d0 * len, d1 * len);
        Hermite {
            c: [
                g0,
                m0,
                3.0 * (g1 - g0) - 2.0 * m0 - m1,
                2.0 * (g0 - g1) + m0 + m1,
            ],
            len,
        }
    }

    fn at(&self, s: f64) -> f64 {
        let c = &self.c;
        ((c[3] * s + c[2]) * s + c[1]) * s + c[0]
    }

    /// The first time in (0, len] at which the cubic is off the side `positive`.
    fn first_exit(&self, positive: bool) -> Option<f64> {
        let off = |s: f64| (self.at(s) > 0.0) != positive;
        const N: usize = 32;
        let mut lo = 0.0;
        for k in 1..=N {
            let s = k as f64 / N as f64;
            if off(s) {
                let mut hi = s;
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if off(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(hi * self.len);
            }
            lo = s;
        }
        None
    }

    /// The cubic's extremum after time t (its deepest point past a crossing), or len.
    fn extremum_after(&self, t: f64) -> f64 {
        let c = &self.c;
        let s0 = t / self.len;
        // H'(s) = c1 + 2 c2 s + 3 c3 s^2 = 0.
        let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
        let mut roots = [f64::NAN; 2];
        if qa.abs() > 1e-300 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let r = disc.sqrt();
                roots = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)];
            }
        } else if qb.abs() > 1e-300 {
            roots[0] = -qc / qb;
        }
        roots
            .iter()
            .copied()
            .filter(|&s| s > s0 && s < 1.0)
            .fold(1.0f64, f64::min)
            * self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Coupling;

    /// A deterministic sequence in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    fn models() -> Vec<ContactModel> {
        let mut v = Vec::new();
        for front_mount in [FrontMount::Pinned, FrontMount::Compliant] {
            for coupling in [Coupling::Thesis, Coupling::Full] {
                for g in [9.80665, 3.711] {
                    let p = Params {
                        front_mount,
                        coupling,
                        g,
                        ..Params::default()
                    };
                    v.push(ContactModel::new(&p));
                }
            }
        }
        v
    }

    // Over the whole time the bound proves quiet, the exact solution sampled densely keeps all
    // six switching functions positive; and the bound is not vacuous: it proves stretches of
    // milliseconds over which the loads come within a fraction of zero.
    #[test]
    fn the_quiet_bound_holds_on_the_exact_solution() {
        let mut r = Lcg(11);
        let (mut passed, mut close) = (0, 0);
        for c in models() {
            let sys = c.system(support::ALL);
            let w: Vec<f64> = c.supports.iter().map(|s| s.w).collect();
            for case in 0..240 {
                // Amplitudes from far inside the bound to far outside it.
                let a = 10f64.powf(-4.0 + 3.0 * (case % 40) as f64 / 40.0);
                let x0 = VecX::from_fn(|i, _| a * r.next() * if i >= 3 { 30.0 } else { 1.0 });
                let u = VecU::from_fn(|i, _| if i < 4 { a * r.next() } else { 0.0 });
                let ramp = case % 2 == 1;
                let ud = if ramp {
                    VecU::from_fn(|i, _| if i < 4 { 30.0 * a * r.next() } else { 0.0 })
                } else {
                    VecU::zeros()
                };
                let xi = sys.shifted(&x0, &u);
                let t = c.quiet_for(&xi, &u, &ud, ramp);
                if t < 1e-3 {
                    continue;
                }
                passed += 1;
                let mut least = f64::INFINITY;
                for k in 0..=100 {
                    let tau = t * k as f64 / 100.0;
                    let xt = propagate(sys, &x0, &u, &ud, tau);
                    let (g, _) = c.switching(support::ALL, &xt, &(u + ud * tau), &ud);
                    for (s, pair) in g.iter().enumerate() {
                        for (f, &v) in pair.iter().enumerate() {
                            assert!(v > 0.0, "case {case}: g[{s}][{f}] = {v} at {tau} of {t}");
                            least = least.min(v / w[s]);
                        }
                    }
                }
                if least < 0.8 {
                    close += 1;
                }
            }
        }
        assert!(
            passed > 300,
            "{passed} states proven quiet for 1 ms or more"
        );
        assert!(
            close > 10,
            "{close} proven within 80% of a static load of zero"
        );
    }

    // Without a finite mu and a settling bound (no bound) nothing is proven, however still the
    // state; with the settling bound alone a state at rest is proven for the longest stretch.
    #[test]
    fn no_bound_proves_nothing() {
        let mut c = ContactModel::new(&Params::default());
        let (xi, u) = (VecX::repeat(1e-6), VecU::repeat(1e-6));
        assert_eq!(c.quiet_for(&xi, &u, &VecU::zeros(), false), QUIET_MAX);
        c.quiet.drop_bounds(true, false);
        assert_eq!(c.quiet_for(&xi, &u, &VecU::zeros(), false), QUIET_MAX);
        c.quiet.drop_bounds(false, true);
        assert_eq!(c.quiet_for(&xi, &u, &VecU::zeros(), false), 0.0);
    }

    // The shifted state after an input step is that of the impulse's physical state, whether
    // the step pushes, pulls, lands a support or not (to rounding).
    #[test]
    fn the_shift_after_an_input_step_is_the_impulse() {
        let mut r = Lcg(5);
        for c in models() {
            let sys = c.system(support::ALL);
            for _ in 0..200 {
                let x = VecX::from_fn(|i, _| 0.01 * r.next() * if i >= 3 { 10.0 } else { 1.0 });
                let u0 = VecU::from_fn(|i, _| if i < 4 { 0.02 * r.next() } else { 0.0 });
                let u = u0 + VecU::from_fn(|i, _| if i < 4 { 0.01 * r.next() } else { 0.0 });
                let xi = sys.shifted(&x, &u0);
                let direct = c.shifted_after_step(&xi, &u0, &u);
                let by_impulse = sys.shifted(&c.impulse(&sys.physical(&xi, &u0), &u0, &u), &u);
                let err = (direct - by_impulse).amax();
                assert!(err <= 1e-15 * (1.0 + by_impulse.amax()), "off by {err:e}");
            }
        }
    }

    // The settling bound: every model has one; a state it proves keeps all six switching
    // functions positive along the exact motion under the held inputs (sampled every 1 ms for
    // 5 s, five times the longest stretch), and it proves states that come close to zero.
    #[test]
    fn the_settling_bound_holds_for_ever() {
        let mut r = Lcg(23);
        let (mut proven, mut refused, mut closest) = (0, 0, f64::INFINITY);
        for c in models() {
            assert!(c.quiet.settles());
            let sys = c.system(support::ALL);
            let w: Vec<f64> = c.supports.iter().map(|s| s.w).collect();
            let step = Discretisation::new(sys, 1e-3);
            for case in 0..60 {
                // Displacements from the equilibrium of the held inputs, small to large.
                let a = 10f64.powf(-5.0 + 3.0 * (case % 20) as f64 / 20.0);
                let u = VecU::from_fn(|i, _| if i < 4 { 0.02 * r.next() } else { 0.0 });
                // At rest on them (30 s of motion from the initial state), then displaced.
                let mut xi = sys.shifted(&sys.initial_state(&u), &u);
                for _ in 0..30_000 {
                    assert!(step.advance_held(&mut xi, &u));
                }
                xi += VecX::from_fn(|i, _| a * r.next() * if i >= 3 { 10.0 } else { 1.0 });
                if c.quiet_for(&xi, &u, &VecU::zeros(), false) < QUIET_MAX {
                    refused += 1;
                    continue;
                }
                proven += 1;
                for _ in 0..5000 {
                    assert!(step.advance_held(&mut xi, &u));
                    let x = sys.physical(&xi, &u);
                    let (g, _) = c.switching(support::ALL, &x, &u, &VecU::zeros());
                    for (s, pair) in g.iter().enumerate() {
                        for &v in pair {
                            assert!(v > 0.0, "case {case}: a switching function at {v}");
                            closest = closest.min(v / w[s]);
                        }
                    }
                }
            }
        }
        // (Measured: 360 of 480 proven; the closest approach 0.19 of a static load.)
        assert!(
            proven > 250 && refused > 60,
            "{proven} proven, {refused} refused"
        );
        assert!(
            closest < 0.4,
            "closest approach {closest} of the static load"
        );
    }

    // A quiet step is the piecewise exact step (no switch in either), to rounding: at 1 ms on
    // every model, and at 2.5 ms (two pieces) where the bound proves it (the pinned axle).
    #[test]
    fn the_quiet_step_is_the_piecewise_step() {
        let mut long = 0;
        for c in models() {
            let sys = c.system(support::ALL);
            let u = VecU::from_column_slice(&[0.01, 0.012, 0.008, 0.011, 0.0, 0.0, 0.0]);
            let ud = VecU::from_column_slice(&[0.02, -0.01, 0.0, 0.03, 0.0, 0.0, 0.0]);
            let mut x = sys.initial_state(&u);
            x[3] = 0.01;
            for h in [1e-3, 2.5e-3] {
                let mut xi = sys.shifted(&x, &u);
                if c.quiet_for(&xi, &u, &ud, true) < h {
                    assert!(h > 1e-3, "not quiet at h = {h}");
                    continue;
                }
                long += usize::from(h > 1e-3);
                assert!(Cache::default().get(sys, h).advance(&mut xi, &u, &ud));
                let quiet = sys.physical(&xi, &(u + ud * h));
                let mut y = x;
                let (n, mask, _) = c
                    .advance(&mut Cache::default(), &mut y, (&u, &ud), h, false)
                    .unwrap();
                assert_eq!((n, mask), (0, support::ALL));
                let err = (quiet - y).amax() / y.amax();
                assert!(err < 1e-12, "h {h}: relative difference {err}");
            }
        }
        assert!(long >= 4, "{long} quiet steps of 2.5 ms");
    }
}
