//! The model-exchange calls of a [`Component`]: time, continuous states, derivatives, event
//! indicators, nominals and the event iteration, through the boundary functions of
//! `mars_rover::fmi2::ffi` with C pointers.

use crate::fmi2::Component;
use crate::fsm::Call;
use crate::host::EventInfo;
use crate::instance::Integrator;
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
    /// fmi2NewDiscreteStates into `info` (NULL for None).
    pub fn new_discrete(&self, info: Option<&mut EventInfo>) -> i32 {
        let p = info.map_or(std::ptr::null_mut(), |e| {
            e as *mut EventInfo as *mut fmi2EventInfo
        });
        crate::instance::warning_as_ok(unsafe { f::new_discrete_states::<M>(self.c, p) })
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
        (crate::instance::warning_as_ok(s), e, t)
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
}

impl<M: Fmu> Integrator for Component<M> {
    fn completed(&self, null: bool) -> (i32, u64, u64) {
        let (s, e, t) = self.completed_step(null);
        (s, e as u64, t as u64)
    }
    fn array_len(a: Array) -> usize {
        a.len::<M>()
    }
}
