//! The model-exchange calls of a [`Component`]: time, continuous states, derivatives, event
//! indicators, nominals and the event iteration, through the boundary functions of
//! `mars_rover::fmi2::ffi` with C pointers.

use crate::fmi2::Component;
use crate::fsm::Call;
use crate::host::EventInfo;
use crate::Fmu;
use mars_rover::fmi2::ffi::{self as f, fmi2EventInfo};

/// nx and ni of a model, as its description declares them.
pub fn counts<M: Fmu>() -> (usize, usize) {
    *crate::per_model::<M, (usize, usize)>(|| {
        let d = M::description();
        (d.states().len(), d.event_indicators)
    })
}

/// A model-exchange array read: fmi2GetContinuousStates, fmi2GetEventIndicators,
/// fmi2GetDerivatives or fmi2GetNominalsOfContinuousStates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Array {
    States,
    Indicators,
    Derivatives,
    Nominals,
}

impl Array {
    /// All four, in the order [`Component::observe`] reads them.
    pub const ALL: [Array; 4] = [
        Array::States,
        Array::Indicators,
        Array::Derivatives,
        Array::Nominals,
    ];

    /// The reference's call.
    pub fn call(self) -> Call {
        match self {
            Array::States | Array::Indicators => Call::GetStates,
            Array::Derivatives => Call::GetDerivatives,
            Array::Nominals => Call::GetNominals,
        }
    }

    /// The function's name.
    pub fn name(self) -> &'static str {
        match self {
            Array::States => "fmi2GetContinuousStates",
            Array::Indicators => "fmi2GetEventIndicators",
            Array::Derivatives => "fmi2GetDerivatives",
            Array::Nominals => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The length the model declares (nx or ni).
    pub fn len<M: Fmu>(self) -> usize {
        let (nx, ni) = counts::<M>();
        if self == Array::Indicators {
            ni
        } else {
            nx
        }
    }
}

impl<M: Fmu> Component<M> {
    pub fn set_time(&self, t: f64) -> i32 {
        unsafe { f::set_time::<M>(self.c, t) }
    }
    pub fn enter_event(&self) -> i32 {
        unsafe { f::enter_event_mode::<M>(self.c) }
    }
    pub fn enter_continuous(&self) -> i32 {
        unsafe { f::enter_continuous_time_mode::<M>(self.c) }
    }
    /// fmi2NewDiscreteStates into `info` (NULL for None).
    pub fn new_discrete(&self, info: Option<&mut EventInfo>) -> i32 {
        let p = info.map_or(std::ptr::null_mut(), |e| {
            e as *mut EventInfo as *mut fmi2EventInfo
        });
        unsafe { f::new_discrete_states::<M>(self.c, p) }
    }
    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation); NULL
    /// out-pointers when `null`.
    pub fn completed_step(&self, null: bool) -> (i32, i32, i32) {
        let (mut e, mut t) = (7, 7);
        let (pe, pt) = if null {
            (std::ptr::null_mut(), std::ptr::null_mut())
        } else {
            (&mut e as *mut i32, &mut t as *mut i32)
        };
        let s = unsafe { f::completed_integrator_step::<M>(self.c, 1, pe, pt) };
        (s, e, t)
    }
    /// fmi2SetContinuousStates of `x` (a NULL array of `n` when `x` is None).
    pub fn set_states(&self, x: Option<&[f64]>, n: usize) -> i32 {
        let p = x.map_or(std::ptr::null(), <[f64]>::as_ptr);
        unsafe { f::set_continuous_states::<M>(self.c, p, n) }
    }
    /// One of the array reads into `out` (a NULL array of `n` when `out` is None).
    pub fn read(&self, a: Array, out: Option<&mut [f64]>, n: usize) -> i32 {
        let p = out.map_or(std::ptr::null_mut(), <[f64]>::as_mut_ptr);
        unsafe {
            match a {
                Array::States => f::get_continuous_states::<M>(self.c, p, n),
                Array::Indicators => f::get_event_indicators::<M>(self.c, p, n),
                Array::Derivatives => f::get_derivatives::<M>(self.c, p, n),
                Array::Nominals => f::get_nominals_of_continuous_states::<M>(self.c, p, n),
            }
        }
    }
    /// One of the array reads at the model's length: (status, values).
    pub fn array(&self, a: Array) -> (i32, Vec<f64>) {
        let n = a.len::<M>();
        let mut v = vec![f64::NAN; n];
        let s = self.read(a, Some(&mut v), n);
        (s, v)
    }

    /// The model-exchange arrays that `allowed` lets through, with their statuses, by bits
    /// (nothing for a co-simulation instance).
    pub fn observe_exchange(&self, allowed: &impl Fn(Call) -> bool) -> Vec<u64> {
        let mut out = vec![];
        if self.kind != crate::fsm::Kind::ModelExchange {
            return out;
        }
        for a in Array::ALL {
            if allowed(a.call()) {
                let (s, v) = self.array(a);
                out.push(s as u64);
                out.extend(crate::bits(&v));
            }
        }
        out
    }

    /// One explicit Euler step of 10 ms of the continuous states to time `t`, as an
    /// integrator takes it (inputs of step k first): the statuses of its calls.
    pub fn integrate(&self, k: usize, t: f64) -> Vec<i32> {
        let mut st = vec![self.drive_inputs(k)];
        let (s, mut x) = self.array(Array::States);
        st.push(s);
        let (s, dx) = self.array(Array::Derivatives);
        st.push(s);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        st.push(self.set_time(t));
        st.push(self.set_states(Some(&x), x.len()));
        st.push(self.completed_step(false).0);
        st
    }
}
