//! The rover's equations for an importer's own solver (model exchange).
//!
//! The continuous state is s = x - B1 u in the contact state m in force: the physical state less
//! the dampers' response to the ground displacement. Its rate, s' = A x + B0 u + bias with
//! x = s + B1 u, needs no input rate, so a solver integrates exactly what the exact map of a
//! co-simulation step integrates without ever being given u', and an ideal input step (s held)
//! moves the rates by B1 du: the dampers' impulse. The input rates u' (the ground rates) enter
//! only what is read, not what is integrated: accelerations, forces and the total loads.
//!
//! With unilateral contact the six event indicators are the supports' switching functions
//! (spring load and total load, in newtons); the contact state is frozen between events and
//! decided afresh at each, where an input step passes the same impulse as at a co-simulation
//! communication point. With bilateral contact the indicators are constant and never cross.

use super::columns::axpy;
use super::contact::{self, NS};
use super::system::{support, System, VecU, VecX, NU, NX};
use super::Rover;

/// The number of event indicators: two switching functions per support, in every variant.
pub const NZ: usize = 2 * NS;

/// The nominal magnitudes of the continuous states (m, rad, m/s, rad/s, m), for the importer's
/// error control: the thesis's 0.01 m release and the rates it produces.
pub const NOMINALS: [f64; NX] = [0.01, 0.01, 0.01, 0.1, 0.1, 0.1, 0.01];

/// Rows of a padded column: 7 rounded up to whole SSE2 pairs.
const ROWS: usize = 8;

/// A column padded to 8 rows (the padding 0), 16-byte aligned: its axpy is whole pairs.
#[derive(Clone, Copy, Default)]
#[repr(C, align(16))]
struct Col([f64; ROWS]);

/// Rows 3..7 of a padded column, 16-byte aligned.
#[derive(Clone, Copy, Default)]
#[repr(C, align(16))]
struct Low([f64; 4]);

/// The inputs' share of the rate, c = bias + B u, summed column by column.
#[inline(always)]
fn forcing(sys: &System, u: &VecU) -> [f64; NX] {
    let mut c = sys.bias.data.0[0];
    axpy(&mut c, &sys.b.data.0, &u.data.0[0]);
    c
}

/// The right-hand side of one contact state for the inputs it was made with, kept across the
/// evaluations of Continuous-Time Mode (see [`Rover::me_derivatives_cached`]).
#[derive(Clone, Copy, Default)]
#[repr(C)]
pub struct MeRate {
    // A by columns.
    a: [Col; NX],
    // bias + B u.
    c: Col,
    // Rows 3..7 of A's columns (two whole pairs each), for `kinematic`.
    low: [Low; NX],
    // A's top rows are [0 I 0].
    kinematic: bool,
    // The inputs (bits) and contact state it was made for; valid: made at all.
    u: [u64; NU],
    mask: u8,
    valid: bool,
    // Valid for a bilateral rover: used without a look at the key.
    ready: bool,
}

impl MeRate {
    /// Forgets what was kept: the next evaluation makes it again.
    #[inline]
    pub fn clear(&mut self) {
        self.valid = false;
        self.ready = false;
    }

    /// Made for a bilateral rover and not cleared since: [`Rover::me_derivatives_ready`]
    /// applies.
    #[inline(always)]
    pub fn is_ready(&self) -> bool {
        self.ready
    }

    /// Whether it was made for inputs u (bit for bit).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn made_for(&self, u: &VecU) -> bool {
        let u = &u.data.0[0];
        let mut d = 0;
        for i in 0..NU {
            d |= u[i].to_bits() ^ self.u[i];
        }
        d == 0
    }

    /// s' = c + A s into `out`: the inputs' share c first, then A s column by column. Out of
    /// line: inlined into the export, the vectoriser mixes the columns into shuffles that cost
    /// half as much again.
    #[inline(never)]
    // Explicit indices, as in the model's other products (see `columns`).
    #[allow(clippy::needless_range_loop)]
    fn eval(&self, s: &[f64; NX], out: &mut [f64; NX]) {
        let c = &self.c.0;
        if self.kinematic {
            // The displacements' rows are the rates (A's top rows [0 I 0]): c + the rate, the
            // column sum without its zeros (the same value; a zero's sign aside).
            let mut lo = [c[3], c[4], c[5], c[6]];
            for j in 0..NX {
                for i in 0..4 {
                    lo[i] += self.low[j].0[i] * s[j];
                }
            }
            out[0] = c[0] + s[3];
            out[1] = c[1] + s[4];
            out[2] = c[2] + s[5];
            out[3..].copy_from_slice(&lo);
            return;
        }
        let mut acc = *c;
        for j in 0..NX {
            for i in 0..ROWS {
                acc[i] += self.a[j].0[i] * s[j];
            }
        }
        out.copy_from_slice(&acc[..NX]);
    }

    // Out of line: made once per contact state and inputs in Continuous-Time Mode (and for
    // each evaluation elsewhere).
    #[inline(never)]
    fn make(&mut self, sys: &System, u: &VecU, mask: u8) {
        for j in 0..NX {
            self.a[j].0[..NX].copy_from_slice(&sys.a.data.0[j]);
            self.a[j].0[NX..].fill(0.0);
        }
        self.c.0[..NX].copy_from_slice(&forcing(sys, u));
        self.c.0[NX..].fill(0.0);
        for j in 0..NX {
            self.low[j].0.copy_from_slice(&self.a[j].0[3..NX]);
        }
        // The top rows [0 I 0]: the displacements' rates are the rate states (always so in
        // the rover's equations; checked, the full sum otherwise).
        self.kinematic =
            (0..3).all(|i| (0..NX).all(|j| sys.a[(i, j)] == if j == i + 3 { 1.0 } else { 0.0 }));
        self.u = u.data.0[0].map(f64::to_bits);
        self.mask = mask;
        self.valid = true;
    }
}

impl std::fmt::Debug for MeRate {
    // What is kept is derived from the rover: not part of the model's state.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("MeRate")
    }
}

impl Rover {
    /// Model exchange: the B1 of the contact state in force.
    fn me_b1(&self) -> &super::system::MatXU {
        &self.system_now().b1
    }

    /// Model exchange: the continuous state s = x - B1 u of the contact state in force.
    pub fn me_state(&self) -> VecX {
        match &self.contact {
            // Bilateral: s is the shifted state the rover keeps.
            None => self.xi,
            Some(_) => self.state() - self.me_b1() * self.u,
        }
    }

    /// Model exchange: sets the continuous state (the contact state stays as it is).
    pub fn set_me_state(&mut self, s: &VecX) {
        self.set_me_state_from(s.as_slice());
    }

    /// [`Rover::set_me_state`] from a slice of 7.
    #[inline(always)]
    pub fn set_me_state_from(&mut self, s: &[f64]) {
        match (&self.contact, <&[f64; NX]>::try_from(s)) {
            // Bilateral: s is the shifted state itself (no input step is ever pending).
            (None, Ok(s)) => self.xi.data.0[0] = *s,
            _ => self.set_me_state_unilateral(s),
        }
    }

    // Out of line: the physical state of the contact state in force.
    #[inline(never)]
    fn set_me_state_unilateral(&mut self, s: &[f64]) {
        if self.contact.is_none() {
            self.xi.as_mut_slice().copy_from_slice(s);
            return;
        }
        let x = VecX::from_column_slice(s) + self.me_b1() * self.u;
        self.set_physical(&x);
    }

    /// Puts the physical state x with the present inputs (no input step pending).
    fn set_physical(&mut self, x: &VecX) {
        self.xi = self.sys.shifted(x, &self.u);
        self.u_cp = self.u;
        self.quiet.steps = 0;
    }

    /// Model exchange: the rate of the continuous state, s' = A x + B0 u + bias of the contact
    /// state in force.
    pub fn me_derivatives(&self) -> VecX {
        let mut out = VecX::zeros();
        self.me_derivatives_into(out.as_mut_slice());
        out
    }

    /// [`Rover::me_derivatives`] into a slice of 7, summed as [`Rover::me_derivatives_cached`]
    /// sums them (the same bits).
    #[inline]
    pub fn me_derivatives_into(&self, out: &mut [f64]) {
        let mut rate = MeRate::default();
        rate.make(self.system_now(), &self.u, 0);
        let mut d = [0.0; NX];
        rate.eval(&self.me_state_rows(), &mut d);
        out[..NX].copy_from_slice(&d);
    }

    /// The continuous state s as an array.
    #[inline(always)]
    fn me_state_rows(&self) -> [f64; NX] {
        match &self.contact {
            // Bilateral: s is the shifted state the rover keeps.
            None => self.xi.data.0[0],
            Some(_) => self.me_state().data.0[0],
        }
    }

    /// [`Rover::me_derivatives_into`] for Continuous-Time Mode, where the contact state and the
    /// parameters stay as they are between events: `rate` keeps A by padded columns and c for
    /// the contact state and inputs it was made for (made again when either differs), so an
    /// evaluation is A s alone (its 4 lower rows: the upper 3 are the rate states). The caller
    /// clears `rate` whenever the rover may have changed otherwise (a mode change, an input
    /// set, new parameters, a new rover).
    #[inline]
    pub fn me_derivatives_cached(&self, rate: &mut MeRate, out: &mut [f64; NX]) {
        if rate.ready {
            self.me_derivatives_ready(rate, out);
        } else {
            self.me_derivatives_making(rate, out);
        }
    }

    /// [`Rover::me_derivatives_cached`] once `rate` is ready ([`MeRate::is_ready`]: made for
    /// this bilateral rover and its inputs, and not cleared since).
    #[inline(always)]
    pub fn me_derivatives_ready(&self, rate: &mut MeRate, out: &mut [f64; NX]) {
        debug_assert!(self.contact.is_none() && rate.made_for(&self.u));
        rate.eval(&self.xi.data.0[0], out);
    }

    // Out of line: unilateral contact, or the first evaluation for these inputs.
    #[inline(never)]
    fn me_derivatives_making(&self, rate: &mut MeRate, out: &mut [f64; NX]) {
        let mask = match (&self.contact, self.mask_end) {
            (None, _) => support::ALL,
            (Some(_), Some(m)) => m,
            // Not frozen (never so in Continuous-Time Mode): nothing to keep.
            (Some(_), None) => return self.me_derivatives_into(out),
        };
        if !(rate.valid && rate.mask == mask && rate.made_for(&self.u)) {
            rate.make(self.system_now(), &self.u, mask);
            // Bilateral: s is the rover's own state, and nothing but a clear changes the rest.
            rate.ready = self.contact.is_none();
        }
        rate.eval(&self.me_state_rows(), out);
    }

    /// Model exchange: d(s')/d(s) and d(s')/d(u) of the contact state in force (the exact
    /// Jacobian: A, and A B1 + B0).
    pub fn me_jacobian(&self) -> (super::system::MatX, super::system::MatXU) {
        let sys = self.system_now();
        (sys.a, sys.b)
    }

    /// Model exchange: the event indicators. Unilateral: [spring load, total load] of the
    /// rear-left, rear-right and front supports (N), evaluated in the frozen contact state;
    /// bilateral: constant 1 (no events).
    pub fn event_indicators(&self) -> [f64; NZ] {
        let mut z = [1.0; NZ];
        if let Some(c) = &self.contact {
            let (g, _) = c.switching(self.contact_mask(), &self.state(), &self.u, &self.ud);
            for s in 0..NS {
                z[2 * s] = g[s][0];
                z[2 * s + 1] = g[s][1];
            }
        }
        z
    }

    /// Model exchange, continuous-time mode: sets input i as a continuous signal (the state s
    /// held, the contact state frozen).
    pub fn me_set_input(&mut self, i: usize, value: f64) {
        let s = self.me_state();
        self.u[i] = value;
        self.u_cp[i] = value;
        self.set_me_state(&s);
    }

    /// Model exchange: sets the rate of input i (the ground rates), which only what is read
    /// depends on; `frozen`: in continuous-time mode (the contact state stays).
    pub fn me_set_input_rate(&mut self, i: usize, value: f64, frozen: bool) {
        self.ud[i] = value;
        self.ramp = super::any_slope(&self.ud);
        self.quiet.steps = 0;
        if !frozen {
            self.mask_end = None;
        }
    }

    /// Model exchange, event mode: sets input i; a jump is an ideal step whose impulse is
    /// passed on at [`Rover::me_event`], as at a communication point.
    pub fn me_set_input_at_event(&mut self, i: usize, value: f64) {
        self.u[i] = value;
        self.unsettle();
    }

    /// Model exchange: freezes the contact state as the present state gives it (at the end of
    /// initialisation and of every event).
    pub fn me_freeze(&mut self) {
        if let Some(c) = self.contact.clone() {
            let x = self.settled(&c);
            let mask = self.decide(&c, &x);
            self.set_physical(&x);
            self.mask_end = Some(mask);
        } else {
            // Bilateral: an input step at an event holds s = xi (the impulse B1 du).
            self.u_cp = self.u;
        }
    }

    /// Model exchange: the event update. Passes on the impulse of any input step since the
    /// event began, then decides the contact state from the state's switching functions (a
    /// function within rounding of zero is taken on the side its rate heads to: the importer
    /// stops at the crossing it located, not past it). Returns whether the continuous state s
    /// changed (an impulse, or a new contact state, whose s = x - B1 u differs).
    pub fn me_event(&mut self) -> bool {
        let before = self.me_state_held();
        self.me_freeze();
        before != self.me_state()
    }

    /// The continuous state as the importer holds it during an event: that of the last frozen
    /// contact state with the inputs it last integrated.
    pub fn me_state_held(&self) -> VecX {
        let x = self.sys.physical(&self.xi, &self.u_cp);
        let b1 = match (&self.contact, self.mask_end) {
            (Some(c), Some(m)) => &c.system(m).b1,
            (Some(c), None) => &c.system(c.mask(&x, &self.u_cp, &self.ud)).b1,
            (None, _) => &self.sys.b1,
        };
        x - b1 * self.u_cp
    }

    /// The contact state of physical state x, a switching function within rounding of zero
    /// taken on the side its rate heads to.
    fn decide(&self, c: &contact::ContactModel, x: &VecX) -> u8 {
        // The rates under the contact state the crossing happened in.
        let before = self
            .mask_end
            .unwrap_or_else(|| c.mask(x, &self.u, &self.ud));
        let (g, dg) = c.switching(before, x, &self.u, &self.ud);
        let scale = self.sys.params().static_loads().iter().sum::<f64>().abs();
        let tol = 1e-9 * scale.max(1e-300);
        let mut mask = 0;
        for (s, bit) in contact::BITS.iter().enumerate() {
            let on = |f: usize| {
                if g[s][f].abs() <= tol {
                    dg[s][f] > 0.0
                } else {
                    g[s][f] > 0.0
                }
            };
            if on(0) && on(1) {
                mask |= bit;
            }
        }
        mask
    }

    /// The input rates in force (model exchange: the ground rates as set).
    pub fn me_input_rates(&self) -> &VecU {
        &self.ud
    }
}
