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
use super::system::{input, support, System, VecU, VecX, NU, NX, YA};
use super::StepError;

/// Number of supports.
pub const NS: usize = 3;
/// The supports' bits in a contact mask, in the order rear-left, rear-right, front pair.
pub const BITS: [u8; NS] = [support::RL, support::RR, support::F];
/// Names of the supports, for messages.
pub const NAMES: [&str; NS] = ["rear-left wheel", "rear-right wheel", "front pair"];

// The longest stretch of a step searched for switches at once: short against the vehicle's
// periods (its highest mode is under 10 Hz), so a load that dips below zero and recovers inside
// a step is seen by the Hermite test.
const MAX_PIECE: f64 = 0.002;
// More switches than this in one step is a chattering parameter set, refused.
const MAX_SWITCHES: u32 = 10_000;
// Switches of one switching function in one step beyond which its support slides (held off).
const SLIDING: u32 = 4;
// Switch times are located to this, in seconds.
const TIME_TOL: f64 = 1e-13;

/// One support: its deflection d = row . x - sel . u (section 2's geometry; the compliant
/// mount's pair at the axle pin), rate k, damping c and static load w.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Support {
    row: [f64; NX],
    sel: [f64; NU],
    k: f64,
    c: f64,
    w: f64,
}

/// The two switching functions of every support, [spring load, total load] in newtons, and
/// their time derivatives.
pub type Switching = [[f64; 2]; NS];

/// The systems of every contact state and the supports' data.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactModel {
    systems: Vec<System>,
    supports: [Support; NS],
}

impl ContactModel {
    /// The eight systems of a parameter set (assumed validated), by contact mask.
    pub fn new(p: &Params) -> Self {
        let systems = (0..8u8).map(|m| System::with_contact(p, m)).collect();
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
        ContactModel {
            systems,
            supports: [rl, rr, f],
        }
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
        let mut jump = VecU::zeros();
        for sp in &self.supports {
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
            let dz = dot(&sp.sel, (u - u_before).as_slice());
            // Only a pushing jump (NaN-safe: a NaN jump passes nothing).
            if dz.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            // The compression after the jump, read before the body (or the pin) moves.
            let spring = sp.w - sp.k * (dot(&sp.row, x.as_slice()) - dot(&sp.sel, u.as_slice()));
            let p_after = if sp.k > 0.0 {
                spring / sp.k
            } else if spring > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            if p_after > 0.0 {
                let amount = dz.min(p_after);
                for (j, &s) in sp.sel.iter().enumerate() {
                    if s != 0.0 {
                        jump[j] = amount;
                    }
                }
            }
        }
        x + b1 * jump
    }

    /// Advances the physical state x by h with inputs u + ud t, switching supports on and off
    /// as they meet and leave the ground. Returns the number of switches and the contact state
    /// in force at the end of the step; on an error x is left as it was.
    pub fn advance(
        &self,
        cache: &mut Cache,
        x: &mut VecX,
        (u, ud): (&VecU, &VecU),
        h: f64,
    ) -> Result<(u32, u8), StepError> {
        let p = self.system(support::ALL).params();
        match p.solver {
            Solver::Exact => self.advance_exact(cache, x, u, ud, h),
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
                Ok((0, self.mask(x, &(u + ud * h), ud)))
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
    ) -> Result<(u32, u8), StepError> {
        let n = (h / MAX_PIECE).ceil().max(1.0);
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
                        signs[i / 2][i % 2] = !signs[i / 2][i % 2];
                        count[i] += 1;
                        if count[i] > SLIDING && mask_of(&signs) & BITS[i / 2] == 0 {
                            held_off |= BITS[i / 2];
                        }
                        switches += 1;
                        if switches > MAX_SWITCHES {
                            return Err(StepError::Chattering);
                        }
                    }
                }
            }
        }
        *x = xc;
        Ok((switches, mask_of(&signs) & !held_off))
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
