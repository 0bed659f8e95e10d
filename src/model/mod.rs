//! The ride model of the 0.4-scale rover: parameters, the linear system, its solvers and the
//! quantities derived from its state. Safe Rust, no FFI types: usable without the FMI layer.
//!
//! ```
//! use mars_rover::model::{Params, Rover};
//! let p = Params { y_0: 0.0124968, ..Params::default() };
//! let mut rover = Rover::new(p).unwrap();
//! for _ in 0..100 {
//!     rover.step(0.001).unwrap();
//! }
//! assert!(rover.outputs().q[0].abs() < 0.0124968);
//! ```

mod columns;
pub mod contact;
pub mod discrete;
pub mod exchange;
pub mod modal;
pub mod params;
mod quiet;
mod settle;
pub mod system;
pub mod validity;

pub use contact::ContactModel;
pub use discrete::{Cache, Discretisation};
pub use modal::Modal;
pub use params::{
    units, Contact, Coupling, FrontMount, ParamError, ParamRule, Params, Rule, Solver, RULES,
};
pub use system::{input, support, Outputs, System, VecU, VecX, NU, NX};

use std::fmt;

/// Why a step was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size is not a finite positive number.
    BadStep(f64),
    /// The state would become non-finite (an unstable parameter set or the euler solver beyond
    /// its stability limit); the state is left as it was before the step.
    NonFinite,
    /// The supports switched on and off without end inside one step (unilateral contact).
    Chattering,
    /// The euler solver would need more than [`MAX_EULER_STEPS`] internal steps (h /
    /// solver_step, given): a step must return in bounded time.
    TooManyEulerSteps(f64),
    /// Unilateral contact, exact solver: the step would be searched for switches in more than
    /// [`MAX_PIECES`] pieces (the number, given): a step must return in bounded time.
    TooManyPieces(f64),
}

/// The most pieces one unilateral exact step is searched in (each at most
/// [`contact::MAX_PIECE`]): a step of at most 200 s, about a second of arithmetic.
pub const MAX_PIECES: f64 = 1e5;

/// The most internal steps one euler step may take: about 0.1 s of arithmetic with unilateral
/// contact (a thousand seconds at DYNAMO's DT); a step must return in bounded time.
pub const MAX_EULER_STEPS: f64 = 1e6;

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::BadStep(h) => {
                write!(
                    f,
                    "step size {} must be finite and > 0",
                    crate::num::Num(*h)
                )
            }
            StepError::NonFinite => f.write_str("the state would become non-finite"),
            StepError::Chattering => f.write_str(
                "the wheels switched between ground and air without end inside the step",
            ),
            StepError::TooManyEulerSteps(n) => write!(
                f,
                "h / solver_step = {n:e} internal euler steps, more than {MAX_EULER_STEPS:e}"
            ),
            StepError::TooManyPieces(n) => write!(
                f,
                "under unilateral contact a step is searched for switches in pieces of at most \
                 {} s: this one would take {n:e}, more than {MAX_PIECES:e} (a step of at most {} s)",
                crate::num::Num(contact::MAX_PIECE),
                crate::num::Num(contact::MAX_PIECE * MAX_PIECES)
            ),
        }
    }
}

impl std::error::Error for StepError {}

/// One simulated vehicle: parameters, the shifted state xi = x - B1 u, the inputs and their
/// slopes, and the discretisation cache.
#[derive(Clone, Debug)]
pub struct Rover {
    // Shared with the FMU states saved from this rover (immutable once assembled).
    sys: std::sync::Arc<System>,
    xi: VecX,
    u: VecU,
    ud: VecU,
    // Whether the slope of input i was given since the last step (a new value without one holds it).
    ud_given: [bool; NU],
    // Whether any slope is nonzero: kept by the setters, so a step need not look.
    ramp: bool,
    modal: Modal,
    cache: Cache,
    // Unilateral contact: the systems of every contact state (None when bilateral).
    contact: Option<std::sync::Arc<ContactModel>>,
    // Unilateral contact: the inputs the state has taken up (those of the last communication
    // point); a change since is an ideal step, whose impulse depends on the state.
    u_cp: VecU,
    // Unilateral contact: how many switches the steps have located.
    switches: u64,
    // Unilateral contact: the contact state in force at the end of the last step, until an
    // input or slope is set (then it is decided afresh from the state).
    mask_end: Option<u8>,
    // Unilateral contact: what is left of a stretch proven free of switches. Every change of
    // the state, the inputs, their slopes or the parameters other than a step in it ends it
    // (sets its steps to 0), so a step need not compare states.
    quiet: Stretch,
}

/// What is left of a quiet stretch: no stretch when `steps` is 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Stretch {
    left: f64,
    steps: u32,
}

/// Unilateral contact: a stretch of motion on the ground proven free of switches
/// ([`ContactModel::quiet_for`]) from a state and the inputs then, while nothing is set. Part
/// of the saved state, so that a restored rover takes the steps the saved one would have.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuietRun {
    /// The state the last step in it left: a restored stretch goes on only from this state
    /// (and with every support down).
    pub xi: VecX,
    /// The time left of it.
    pub left: f64,
    /// The steps left of it: at most [`QUIET_STEPS`] in one, so that their rounding stays far
    /// below the proof's margins.
    pub steps: u32,
}

/// The most steps taken on one proof of a quiet stretch.
pub const QUIET_STEPS: u32 = 1000;

impl Rover {
    /// A rover at its initial state with all inputs zero.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        Self::with_inputs(params, VecU::zeros())
    }

    /// A rover at its initial state with the given inputs present from the start (so they cause
    /// no jump: the initial rates are the physical rates whatever the inputs are).
    pub fn with_inputs(params: Params, u: VecU) -> Result<Self, ParamError> {
        params.validate()?;
        let sys = System::new(&params);
        let contact = (params.contact == Contact::Unilateral)
            .then(|| std::sync::Arc::new(ContactModel::new(&params)));
        // Every parameter finite and in range, yet their ratios may not be numbers (a
        // subnormal inertia under real springs) or the rover may not stand on its wheels.
        validity::check(&params, &sys, contact.as_deref())?;
        let mut x = sys.initial_state(&u);
        if let Some(c) = &contact {
            // A compliant pair in the air at the start hangs on a mount that carries nothing.
            if params.front_mount == FrontMount::Compliant
                && c.mask(&x, &u, &VecU::zeros()) & support::F == 0
            {
                let stat = params.static_loads();
                x[system::YA] = x[0] + params.b * x[2] - (stat[2] + stat[3]) / params.k_2;
            }
        }
        let xi = sys.shifted(&x, &u);
        let modal = Modal::new(&sys);
        Ok(Rover {
            sys: std::sync::Arc::new(sys),
            xi,
            u,
            ud: VecU::zeros(),
            ud_given: [false; NU],
            ramp: false,
            modal,
            cache: Cache::default(),
            contact,
            u_cp: u,
            switches: 0,
            mask_end: None,
            quiet: Stretch::default(),
        })
    }

    /// The contact model (unilateral contact only).
    pub fn contact_model(&self) -> Option<&ContactModel> {
        self.contact.as_deref()
    }

    /// Unilateral contact: the physical state now, after the impulse of any input step since
    /// the last communication point.
    fn settled(&self, c: &ContactModel) -> VecX {
        let before = self.sys.physical(&self.xi, &self.u_cp);
        if self.u == self.u_cp {
            return before;
        }
        c.impulse(&before, &self.u_cp, &self.u)
    }

    /// The supports on the ground now (bits of [`support`]; all with bilateral contact).
    pub fn contact_mask(&self) -> u8 {
        match (&self.contact, self.mask_end) {
            (Some(_), Some(m)) => m,
            (Some(c), None) => c.mask(&self.settled(c), &self.u, &self.ud),
            (None, _) => support::ALL,
        }
    }

    /// The linear system in force now: the one of the present contact state.
    pub fn system_now(&self) -> &System {
        match &self.contact {
            Some(c) => c.system(self.contact_mask()),
            None => &self.sys,
        }
    }

    /// The parameters in force.
    pub fn params(&self) -> &Params {
        self.sys.params()
    }

    /// The assembled linear system.
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// The modal data of the parameters in force.
    pub fn modal(&self) -> &Modal {
        &self.modal
    }

    /// The current inputs (after a step with slopes: extrapolated to the end of the step).
    pub fn inputs(&self) -> &VecU {
        &self.u
    }

    /// The current input slopes.
    pub fn input_slopes(&self) -> &VecU {
        &self.ud
    }

    /// Sets input `i` (an index of [`input`]); a change is an ideal step that the dampers pass on
    /// as an impulse. Without a slope given since the last step the input is held from now on.
    pub fn set_input(&mut self, i: usize, value: f64) {
        self.u[i] = value;
        self.unsettle();
        if !self.ud_given[i] {
            self.ud[i] = 0.0;
            self.ramp = any_slope(&self.ud);
        }
    }

    /// Sets the slope of input `i` over the coming steps (first-order hold).
    pub fn set_input_slope(&mut self, i: usize, slope: f64) {
        self.ud[i] = slope;
        self.unsettle();
        self.ud_given[i] = true;
        self.ramp = any_slope(&self.ud);
    }

    /// The physical state x = [y, theta_x, theta_z, y', theta_x', theta_z', y_a].
    pub fn state(&self) -> VecX {
        match &self.contact {
            Some(c) => self.settled(c),
            None => self.sys.physical(&self.xi, &self.u),
        }
    }

    /// The roll and pitch angles [theta_x, theta_z] now (the shifted state's own: the inputs'
    /// shift moves only rates and the pin).
    #[inline]
    pub fn angles(&self) -> [f64; 2] {
        [self.xi[1], self.xi[2]]
    }

    /// Everything derived from the current state and inputs.
    pub fn outputs(&self) -> Outputs {
        match &self.contact {
            None => self
                .sys
                .outputs_shifted(&self.xi, &self.u, &self.ud, self.ramp),
            Some(c) => {
                let x = self.settled(c);
                let mask = self.contact_mask();
                let mut o = c.system(mask).outputs(&x, &self.u, &self.ud);
                for (s, bit) in contact::BITS.iter().enumerate() {
                    o.contact[s] = mask & bit != 0;
                }
                o.lift_off = mask != support::ALL;
                o
            }
        }
    }

    /// The time derivatives of the Real outputs (in the present contact state).
    pub fn output_rates(&self) -> system::VecY {
        let x = self.state();
        let sys = self.system_now();
        let mut r = sys.output_rates(&x, &self.u, &self.ud);
        if sys.mask != support::ALL {
            r += sys.out.cx * sys.bias;
        }
        r
    }

    /// Unilateral contact: how many switches between ground and air the steps have located.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// How many matrix exponentials have been computed (the cache's misses).
    pub fn exponentials(&self) -> u64 {
        self.cache.misses()
    }

    /// Replaces the parameters at a communication point, keeping the physical state continuous.
    /// Only the tunable parameters (wheel and mount springs and dampers) may differ: the caller
    /// decides what is tunable; this keeps x and recomputes what depends on the parameters.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        let sys = System::new(&params);
        let contact = self
            .contact
            .is_some()
            .then(|| std::sync::Arc::new(ContactModel::new(&params)));
        // A change that would make the rover unstable on its wheels is refused, the rover
        // unchanged.
        validity::check(&params, &sys, contact.as_deref())?;
        if self.contact.is_some() {
            // The state before the impulse of any pending input step, which the new parameters
            // will pass on.
            let x = self.sys.physical(&self.xi, &self.u_cp);
            self.xi = sys.shifted(&x, &self.u_cp);
            self.contact = contact;
        } else {
            let x = self.state();
            self.xi = sys.shifted(&x, &self.u);
        }
        self.modal = Modal::new(&sys);
        self.sys = std::sync::Arc::new(sys);
        self.cache.clear();
        self.unsettle();
        Ok(())
    }

    /// Advances the state by h with the inputs linear over the step (held where no slope was
    /// given); afterwards the inputs are extrapolated to the end of the step.
    // Always inlined: the FMU's step is this and a few checks, one function body.
    #[inline(always)]
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        // Two comparisons: NaN fails both.
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(StepError::BadStep(h));
        }
        if self.contact.is_some() {
            // Inside a stretch proven free of switches (nothing set since its last step): the
            // bilateral exact step; anything else, or a step that would not be finite, from
            // its start, out of line.
            if self.quiet.steps > 0 && self.quiet.left >= h && self.ground_step(h, true) {
                return Ok(());
            }
            return self.step_contact(h);
        }
        let advanced = match self.sys.params().solver {
            Solver::Exact => self.ground_step(h, false),
            Solver::Euler => {
                // A ramp's inputs at the end of the step, checked before the state moves.
                let u_end = if self.ramp {
                    let u = self.u + self.ud * h;
                    if !all_finite(&u) {
                        return Err(StepError::NonFinite);
                    }
                    Some(u)
                } else {
                    None
                };
                // h and solver_step are finite and > 0: n is a number (inf at worst).
                let n = h / self.sys.params().solver_step;
                if n > MAX_EULER_STEPS {
                    return Err(StepError::TooManyEulerSteps(n));
                }
                let xi = self.euler(h);
                let finite = all_finite(&xi);
                if finite {
                    self.xi = xi;
                    if let Some(u) = u_end {
                        self.u = u;
                    }
                    self.ud_given = [false; NU];
                }
                finite
            }
        };
        if !advanced {
            return Err(StepError::NonFinite);
        }
        Ok(())
    }

    /// The exact step of the system with every support on the ground (the rover's own):
    /// bilateral contact, or a step of a quiet stretch (`quiet`: one step of it is used up,
    /// and the state takes up the inputs at its end). False, nothing changed, if the inputs or
    /// the state at its end would not be finite.
    #[inline(always)]
    fn ground_step(&mut self, h: f64, quiet: bool) -> bool {
        let ramp = self.ramp;
        // A ramp's inputs at the end of the step, checked before the state moves.
        let u_end = if ramp {
            let u = self.u + self.ud * h;
            if !all_finite(&u) {
                return false;
            }
            Some(u)
        } else {
            None
        };
        let d = self.cache.get(&self.sys, h);
        // Held inputs (no slope) skip the ramp's third of the arithmetic.
        let advanced = if ramp {
            d.advance(&mut self.xi, &self.u, &self.ud)
        } else {
            d.advance_held(&mut self.xi, &self.u)
        };
        if !advanced {
            return false;
        }
        if let Some(u) = u_end {
            self.u = u;
            if quiet {
                self.u_cp = u;
            }
        }
        if quiet {
            self.quiet.left -= h;
            self.quiet.steps -= 1;
        }
        self.ud_given = [false; NU];
        true
    }

    /// Like [`Rover::step`], but under unilateral contact the step ends at the first change of
    /// the contact state inside it: returns the time reached (h when nothing switched, and
    /// always under bilateral contact). The inputs follow their slopes to that time.
    pub fn step_until_switch(&mut self, h: f64) -> Result<f64, StepError> {
        if self.contact.is_none() || !(h > 0.0 && h <= f64::MAX) {
            return self.step(h).map(|()| h);
        }
        // A quiet stretch has no switch to stop at.
        if self.quiet.steps > 0 && self.quiet.left >= h && self.ground_step(h, true) {
            return Ok(h);
        }
        if self.start_stretch(h) {
            return Ok(h);
        }
        self.step_pieces_until(h, true)
    }

    /// Unilateral contact: ends any quiet stretch and the contact state the last step left
    /// (the state, an input, a slope or the parameters changed: both are decided afresh).
    #[inline]
    fn unsettle(&mut self) {
        self.mask_end = None;
        self.quiet.steps = 0;
    }

    /// A step under unilateral contact from its start: the impulse of any input step, then a
    /// quiet stretch if one is proven from here, else the piecewise exact (or euler) motion
    /// with its switches.
    #[inline(never)]
    fn step_contact(&mut self, h: f64) -> Result<(), StepError> {
        if self.start_stretch(h) {
            return Ok(());
        }
        self.step_pieces(h)
    }

    /// Starts a quiet stretch with this step if the bound proves one from here (exact solver;
    /// after an input step, from the state its impulse leaves); false, nothing changed, if not.
    #[inline(always)]
    fn start_stretch(&mut self, h: f64) -> bool {
        let c = self.contact.as_deref().expect("unilateral");
        if self.sys.params().solver != Solver::Exact {
            return false;
        }
        // An input step since the last communication point: the stretch starts from the state
        // after its impulse (a pushing step's damper impulse; a drop passes none), which every
        // support then on the ground shares with the ground system.
        let xi = if self.u == self.u_cp {
            self.xi
        } else {
            c.shifted_after_step(&self.xi, &self.u_cp, &self.u)
        };
        let left = c.quiet_for(&xi, &self.u, &self.ud, self.ramp);
        // (The bound is never NaN: 0 where it proves nothing.)
        if left < h {
            return false;
        }
        let before = (self.quiet, self.xi, self.u_cp);
        self.quiet = Stretch {
            left,
            steps: QUIET_STEPS,
        };
        (self.xi, self.u_cp) = (xi, self.u);
        if self.ground_step(h, true) {
            self.mask_end = Some(support::ALL);
            return true;
        }
        // A step refused leaves everything as it was.
        (self.quiet, self.xi, self.u_cp) = before;
        false
    }

    /// The piecewise exact (or euler) step with its switches, after any input step's impulse.
    #[cold]
    #[inline(never)]
    fn step_pieces(&mut self, h: f64) -> Result<(), StepError> {
        self.step_pieces_until(h, false).map(|_| ())
    }

    /// [`Rover::step_pieces`], ending at the first change of the contact state with
    /// `stop_at_switch`; returns the time reached.
    fn step_pieces_until(&mut self, h: f64, stop_at_switch: bool) -> Result<f64, StepError> {
        // (A quiet step refuses inputs at its end that are not finite, and this refuses them.)
        let u_end = self.u + self.ud * h;
        if !all_finite(&u_end) {
            return Err(StepError::NonFinite);
        }
        let c = self.contact.as_deref().expect("unilateral");
        let mut x = self.settled(c);
        let (switches, mask, reached) = c.advance(
            &mut self.cache,
            &mut x,
            (&self.u, &self.ud),
            h,
            stop_at_switch,
        )?;
        // (A refused step leaves any stretch as it was, with everything else.)
        self.quiet.steps = 0;
        // The inputs where the step ended (bit for bit u_end when it ran to h).
        let u_end = if reached < h {
            self.u + self.ud * reached
        } else {
            u_end
        };
        self.switches += switches as u64;
        self.mask_end = Some(mask);
        self.u = u_end;
        self.u_cp = u_end;
        self.xi = self.sys.shifted(&x, &u_end);
        self.ud_given = [false; NU];
        Ok(reached)
    }

    /// DYNAMO's scheme: forward Euler at solver_step, the last internal step shortened so the
    /// step ends exactly at h.
    fn euler(&self, h: f64) -> VecX {
        let (n, rest) = euler_steps(h, self.sys.params().solver_step);
        let dt = self.sys.params().solver_step;
        let (a, b) = (&self.sys.a, &self.sys.b);
        let mut xi = self.xi;
        let mut t = 0.0;
        for k in 0..n {
            let u = self.u + self.ud * t;
            xi += euler_rate(a, b, &xi, &u) * dt;
            t = (k + 1) as f64 * dt;
        }
        if rest > 0.0 {
            let u = self.u + self.ud * t;
            xi += euler_rate(a, b, &xi, &u) * rest;
        }
        xi
    }
}

/// The rate A x + B u of an internal euler step, out of line: inlined into the loop of a
/// library compiled alone it costs about 28 more instructions a step (examples/bench, euler).
#[inline(never)]
fn euler_rate(a: &system::MatX, b: &system::MatXU, x: &VecX, u: &VecU) -> VecX {
    a * x + b * u
}

/// DYNAMO's internal steps of a step h: n steps of dt and a shorter rest (0 when h is a whole
/// number of internal steps up to rounding, which then takes exactly that many).
fn euler_steps(h: f64, dt: f64) -> (u64, f64) {
    let ratio = h / dt;
    let nearest = ratio.round();
    if (ratio - nearest).abs() <= 1e-9 * ratio.max(1.0) {
        (nearest as u64, 0.0)
    } else {
        let n = ratio.floor();
        (n as u64, h - n * dt)
    }
}

/// Whether some input has a nonzero slope (the ramp path of a step).
fn any_slope(ud: &VecU) -> bool {
    ud.iter().any(|&s| s != 0.0)
}

/// Whether every entry is finite, in one test: a sum is finite only if every term is (a NaN or
/// an infinity propagates; finite terms overflow only near 1e308, which is refused too). Summed
/// as a tree, so the additions do not wait on each other.
#[inline]
fn all_finite(v: &VecX) -> bool {
    (((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + v[6])).is_finite()
}

/// The complete dynamic state of a [`Rover`] besides its parameters, for FMU states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverState {
    /// The shifted state xi = x - B1 u.
    pub xi: VecX,
    /// The inputs.
    pub u: VecU,
    /// The input slopes.
    pub ud: VecU,
    /// Which slopes were given since the last step.
    pub ud_given: [bool; NU],
    /// The inputs of the last communication point (unilateral contact: a change since is an
    /// ideal step still to pass on).
    pub u_cp: VecU,
    /// The contact state in force at the end of the last step, if no input was set since.
    pub mask_end: Option<u8>,
    /// What is left of a stretch proven free of switches (unilateral contact).
    pub quiet: QuietRun,
}

impl Rover {
    /// The dynamic state, for saving.
    pub fn dynamic_state(&self) -> RoverState {
        RoverState {
            xi: self.xi,
            u: self.u,
            ud: self.ud,
            ud_given: self.ud_given,
            u_cp: self.u_cp,
            mask_end: self.mask_end,
            quiet: QuietRun {
                xi: self.xi,
                // (A stretch ended by a set keeps no time: a restored rover writes the same.)
                left: if self.quiet.steps > 0 {
                    self.quiet.left
                } else {
                    0.0
                },
                steps: self.quiet.steps,
            },
        }
    }

    /// A rover with saved parameters and dynamic state; the discretisations are recomputed on
    /// demand, so the continuation is bit for bit the one the saved rover would have made (a
    /// stretch proven free of switches included).
    pub fn from_state(params: Params, s: RoverState) -> Result<Self, ParamError> {
        let mut r = Rover::new(params)?;
        r.xi = s.xi;
        r.u = s.u;
        r.ud = s.ud;
        r.ud_given = s.ud_given;
        r.u_cp = s.u_cp;
        r.mask_end = s.mask_end;
        // A stretch goes on only from the state its last step left, every support down.
        if r.contact.is_some() && s.mask_end == Some(support::ALL) && s.quiet.xi == s.xi {
            r.quiet = Stretch {
                left: s.quiet.left,
                steps: s.quiet.steps,
            };
        }
        r.ramp = any_slope(&s.ud);
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unilateral rover at rest on 1 cm wheel inputs, 3 steps into a quiet stretch.
    fn in_a_stretch() -> Rover {
        let mut u = VecU::zeros();
        u.rows_mut(0, 4).fill(0.01);
        let p = Params {
            contact: Contact::Unilateral,
            ..Params::default()
        };
        let mut r = Rover::with_inputs(p, u).unwrap();
        for _ in 0..3 {
            r.step(0.001).unwrap();
        }
        let q = r.dynamic_state().quiet;
        assert!(q.steps == QUIET_STEPS - 3 && q.left > 0.0, "{q:?}");
        r
    }

    // Whatever could change the state or the inputs between steps ends the stretch, even when
    // it sets what was there: a stretch continues only from the state its last step left.
    #[test]
    fn anything_set_ends_a_quiet_stretch() {
        type Setter = (&'static str, fn(&mut Rover));
        let setters: [Setter; 7] = [
            ("set_input", |r| r.set_input(0, r.inputs()[0])),
            ("set_input_slope", |r| r.set_input_slope(1, 0.0)),
            ("set_params", |r| r.set_params(r.params().clone()).unwrap()),
            ("set_me_state", |r| r.set_me_state(&r.me_state())),
            ("me_set_input_rate", |r| r.me_set_input_rate(2, 0.0, true)),
            ("me_set_input_at_event", |r| {
                r.me_set_input_at_event(3, 0.01)
            }),
            ("me_freeze", |r| r.me_freeze()),
        ];
        for (name, set) in setters {
            let mut r = in_a_stretch();
            set(&mut r);
            assert_eq!(r.dynamic_state().quiet.steps, 0, "{name}");
            // The next step starts afresh: a new proof, all of its steps left but this one.
            r.step(0.001).unwrap();
            assert_eq!(r.dynamic_state().quiet.steps, QUIET_STEPS - 1, "{name}");
        }
    }

    // A saved stretch goes on after a restore only with the state its last step left and
    // every support down (what the saved state says of it), steps and time left as saved.
    #[test]
    fn a_restored_stretch_goes_on_only_from_its_own_state() {
        let r = in_a_stretch();
        let s = r.dynamic_state();
        let p = r.params().clone();
        assert_eq!(Rover::from_state(p.clone(), s).unwrap().dynamic_state(), s);
        let mut other = s;
        other.quiet.xi[3] += 1e-9;
        assert_eq!(Rover::from_state(p.clone(), other).unwrap().quiet.steps, 0);
        let mut other = s;
        other.mask_end = None;
        assert_eq!(Rover::from_state(p.clone(), other).unwrap().quiet.steps, 0);
        // Bilateral: no stretch whatever the state says.
        let b = Params {
            contact: Contact::Bilateral,
            ..p
        };
        assert_eq!(Rover::from_state(b, s).unwrap().quiet.steps, 0);
    }
}
