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
pub mod discrete;
pub mod modal;
pub mod params;
pub mod system;

pub use discrete::{Cache, Discretisation};
pub use modal::Modal;
pub use params::{units, Coupling, FrontMount, ParamError, Params, Rule, Solver};
pub use system::{input, Outputs, System, VecU, VecX, NU, NX};

use std::fmt;

/// Why a step was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size is not a finite positive number.
    BadStep(f64),
    /// The state would become non-finite (an unstable parameter set or the euler solver beyond
    /// its stability limit); the state is left as it was before the step.
    NonFinite,
    /// The euler solver would need more than [`MAX_EULER_STEPS`] internal steps (h /
    /// solver_step, given): a step must return in bounded time.
    TooManyEulerSteps(f64),
}

/// The most internal steps one euler step may take (about a second of arithmetic).
pub const MAX_EULER_STEPS: f64 = 1e7;

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::BadStep(h) => write!(f, "step size {h} must be finite and > 0"),
            StepError::NonFinite => f.write_str("the state would become non-finite"),
            StepError::TooManyEulerSteps(n) => write!(
                f,
                "h / solver_step = {n:e} internal euler steps, more than {MAX_EULER_STEPS:e}"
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
}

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
        let xi = sys.shifted(&sys.initial_state(&u), &u);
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
        })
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
        if !self.ud_given[i] {
            self.ud[i] = 0.0;
            self.ramp = any_slope(&self.ud);
        }
    }

    /// Sets the slope of input `i` over the coming steps (first-order hold).
    pub fn set_input_slope(&mut self, i: usize, slope: f64) {
        self.ud[i] = slope;
        self.ud_given[i] = true;
        self.ramp = any_slope(&self.ud);
    }

    /// The physical state x = [y, theta_x, theta_z, y', theta_x', theta_z', y_a].
    pub fn state(&self) -> VecX {
        self.sys.physical(&self.xi, &self.u)
    }

    /// Everything derived from the current state and inputs.
    pub fn outputs(&self) -> Outputs {
        self.sys
            .outputs_shifted(&self.xi, &self.u, &self.ud, self.ramp)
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
        let x = self.state();
        let sys = System::new(&params);
        self.xi = sys.shifted(&x, &self.u);
        self.modal = Modal::new(&sys);
        self.sys = std::sync::Arc::new(sys);
        self.cache.clear();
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
        let ramp = self.ramp;
        // A ramp's inputs at the end of the step, checked before the state moves.
        let u_end = if ramp {
            let u = self.u + self.ud * h;
            if !all_finite(&u) {
                return Err(StepError::NonFinite);
            }
            Some(u)
        } else {
            None
        };
        let advanced = match self.sys.params().solver {
            Solver::Exact => {
                let d = self.cache.get(&self.sys, h);
                // Held inputs (no slope) skip the ramp's third of the arithmetic.
                if ramp {
                    d.advance(&mut self.xi, &self.u, &self.ud)
                } else {
                    d.advance_held(&mut self.xi, &self.u)
                }
            }
            Solver::Euler => {
                // h and solver_step are finite and > 0: n is a number (inf at worst).
                let n = h / self.sys.params().solver_step;
                if n > MAX_EULER_STEPS {
                    return Err(StepError::TooManyEulerSteps(n));
                }
                let xi = self.euler(h);
                let finite = all_finite(&xi);
                if finite {
                    self.xi = xi;
                }
                finite
            }
        };
        if !advanced {
            return Err(StepError::NonFinite);
        }
        if let Some(u) = u_end {
            self.u = u;
        }
        self.ud_given = [false; NU];
        Ok(())
    }

    /// DYNAMO's scheme: forward Euler at solver_step, the last internal step shortened so the
    /// step ends exactly at h.
    fn euler(&self, h: f64) -> VecX {
        let dt = self.sys.params().solver_step;
        let ratio = h / dt;
        let nearest = ratio.round();
        // A step that is a whole number of internal steps up to rounding takes exactly that many.
        let (n, rest) = if (ratio - nearest).abs() <= 1e-9 * ratio.max(1.0) {
            (nearest as u64, 0.0)
        } else {
            let n = ratio.floor();
            (n as u64, h - n * dt)
        };
        let (a, b) = (&self.sys.a, &self.sys.b);
        let mut xi = self.xi;
        let mut t = 0.0;
        for k in 0..n {
            let u = self.u + self.ud * t;
            xi += (a * xi + b * u) * dt;
            t = (k + 1) as f64 * dt;
        }
        if rest > 0.0 {
            let u = self.u + self.ud * t;
            xi += (a * xi + b * u) * rest;
        }
        xi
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
}

impl Rover {
    /// The dynamic state, for saving.
    pub fn dynamic_state(&self) -> RoverState {
        RoverState {
            xi: self.xi,
            u: self.u,
            ud: self.ud,
            ud_given: self.ud_given,
        }
    }

    /// A rover with saved parameters and dynamic state; the discretisations are recomputed on
    /// demand, so the continuation is bit for bit the one the saved rover would have made.
    pub fn from_state(params: Params, s: RoverState) -> Result<Self, ParamError> {
        let mut r = Rover::new(params)?;
        r.xi = s.xi;
        r.u = s.u;
        r.ud = s.ud;
        r.ud_given = s.ud_given;
        r.ramp = any_slope(&s.ud);
        Ok(r)
    }
}
