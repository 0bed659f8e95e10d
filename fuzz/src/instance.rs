//! What the targets do the same way with an instance of either FMI version ([`crate::fmi2`],
//! [`crate::fmi3`]): its log, the calls that both versions' exports forward to one body of
//! `mars_rover::fmi::boundary` (the FMU states, the mode changes without arguments, reset,
//! terminate), in model exchange an integrator's step; and how the targets follow either
//! version's reference machine (tests/common/fsm.rs) through [`Reference`].

use crate::exchange::Array;
use crate::fsm::{Call, Call3, Clock, Clock3, Description, Iface, Kind, S};
use crate::host::{Log, ERROR, OK, WARNING};
use mars_rover::fmi::boundary as b;
use std::borrow::Cow;

/// The status of a call after which the model checks its state against its limits (exit from
/// initialisation, a step, a completed integrator step, an event update): fmi2Warning there
/// means that an angle passed the small-angle limit, once per run, and the call did what fmi2OK
/// says; the targets' machines take it as fmi2OK (the warning itself is tested by the native
/// tests).
pub fn warning_as_ok(status: i32) -> i32 {
    if status == WARNING {
        OK
    } else {
        status
    }
}
use std::ffi::{c_char, c_void};
use std::fmt::Debug;

/// The names of the FMU-state functions of a version, for the checks' messages.
pub struct StateNames {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    /// What the family of calls is called (for a check of several of them).
    pub family: &'static str,
}

/// A live instance of a model in one of the FMI versions.
pub trait Instance: Sized + 'static {
    /// The interface it was made for (FMI 2.0's `Kind`, FMI 3.0's `Iface`).
    type Iface: Copy + PartialEq + std::fmt::Debug + 'static;
    /// The FMU-state functions' names.
    const STATE: StateNames;
    /// "fmi2" or "fmi3": the prefix of the version's statuses and functions.
    const PREFIX: &'static str;
    /// The model the instance runs.
    type Model: crate::Fmu;

    /// The instance pointer the exports take.
    fn component(&self) -> *mut c_void;

    /// An instance of interface `iface` with the right identity and a resource location.
    fn make(name: &str, iface: Self::Iface) -> Self;
    /// The interface it was made for.
    fn iface(&self) -> Self::Iface;
    /// The messages it logged.
    fn log(&self) -> &Log;
    /// Whether it was given a logger (else its refusals cannot say anything).
    fn has_logger(&self) -> bool {
        true
    }

    // The FMU-state calls: the same body of the boundary in both versions (the instance
    // knows its version's names).
    fn get_state(&self, p: &mut *mut c_void) -> i32 {
        unsafe { b::get_fmu_state::<Self::Model>(self.component(), p) }
    }
    fn set_state(&self, p: *mut c_void) -> i32 {
        unsafe { b::set_fmu_state::<Self::Model>(self.component(), p) }
    }
    fn free_state(&self, p: &mut *mut c_void) -> i32 {
        unsafe { b::free_fmu_state::<Self::Model>(self.component(), p) }
    }
    /// The size of a serialized state into `n`.
    fn state_size(&self, p: *mut c_void, n: &mut usize) -> i32 {
        unsafe { b::serialized_fmu_state_size::<Self::Model>(self.component(), p, n) }
    }
    /// Serializes a state into `buf` (of the size [`Self::state_size`] gave).
    fn serialize_into(&self, p: *mut c_void, buf: &mut [u8]) -> i32 {
        let (c, n) = (self.component(), buf.len());
        unsafe { b::serialize_fmu_state::<Self::Model>(c, p, buf.as_mut_ptr(), n) }
    }
    /// Deserializes bytes into a new state: (status, state).
    fn deserialize(&self, bytes: &[u8]) -> (i32, *mut c_void) {
        let mut s: *mut c_void = std::ptr::null_mut();
        let (c, n) = (self.component(), bytes.len());
        let st = unsafe { b::deserialize_fmu_state::<Self::Model>(c, bytes.as_ptr(), n, &mut s) };
        (st, s)
    }
    /// With a NULL out-pointer: the state getter (`which` 0), the freeing (1) or the
    /// deserialization of one byte (else).
    fn null_out_pointer(&self, which: usize) -> i32 {
        let (c, null) = (self.component(), std::ptr::null_mut());
        unsafe {
            match which {
                0 => b::get_fmu_state::<Self::Model>(c, null),
                1 => b::free_fmu_state::<Self::Model>(c, null),
                _ => b::deserialize_fmu_state::<Self::Model>(c, [1u8].as_ptr(), 1, null),
            }
        }
    }

    // The calls without arguments that both versions have.
    fn exit(&self) -> i32 {
        warning_as_ok(unsafe { b::exit_initialization_mode::<Self::Model>(self.component()) })
    }
    fn terminate(&self) -> i32 {
        unsafe { b::terminate::<Self::Model>(self.component()) }
    }
    fn reset(&self) -> i32 {
        unsafe { b::reset::<Self::Model>(self.component()) }
    }
    fn enter_event(&self) -> i32 {
        unsafe { b::enter_event_mode::<Self::Model>(self.component()) }
    }
    fn enter_continuous(&self) -> i32 {
        unsafe { b::enter_continuous_time_mode::<Self::Model>(self.component()) }
    }

    /// The model's description in this version.
    fn description() -> &'static Description;
    /// Sets an Enumeration variable to an item.
    fn set_item(&self, vr: u32, item: i64) -> i32;
    /// The value references of the Real (Float64) inputs.
    fn inputs() -> Cow<'static, [u32]>;
    /// Sets Real (Float64) variables.
    fn set_floats(&self, vr: &[u32], v: &[f64]) -> i32;
    /// fmi2SetDebugLogging, fmi3SetDebugLogging.
    fn set_debug_logging(&self, on: bool, categories: &[*const c_char]) -> i32;

    /// Sets every input to a small value of step k (nothing for a model without inputs).
    fn drive_inputs(&self, k: usize) -> i32 {
        let inputs = Self::inputs();
        let v: Vec<f64> = (0..inputs.len())
            .map(|j| 0.003 * ((k * 7 + j * 3) as f64 * 0.37).sin())
            .collect();
        self.set_floats(&inputs, &v)
    }

    /// The size, then the serialization of a state.
    fn serialize(&self, p: *mut c_void) -> Result<Vec<u8>, i32> {
        let mut n = 0usize;
        let st = self.state_size(p, &mut n);
        if st != OK {
            return Err(st);
        }
        let mut buf = vec![0u8; n];
        let st = self.serialize_into(p, &mut buf);
        if st != OK {
            return Err(st);
        }
        Ok(buf)
    }

    /// The serialized state of the instance as it is now (the state stays with it).
    fn saved(&self) -> Vec<u8> {
        let mut p = std::ptr::null_mut();
        assert_eq!(self.get_state(&mut p), OK);
        self.serialize(p).unwrap()
    }

    /// The text of the last message logged.
    fn last_message(&self) -> String {
        crate::host::last_message(self.log())
    }

    /// Asserts that a refused call said why, in a message that names the function (where the
    /// instance has a logger).
    fn assert_refusal_logged(&self, function: &str, status: i32) {
        if status == ERROR && self.has_logger() {
            let log = self.log().lock().unwrap();
            let last = log
                .last()
                .unwrap_or_else(|| panic!("an {}Error without a message", Self::PREFIX));
            assert_eq!(last.0, ERROR, "{last:?}");
            assert!(
                last.2.contains(function),
                "{function}: the message does not name it: {}",
                last.2
            );
        }
    }
}

/// A call of an integrator's step ([`Integrator::euler_step`]), in its order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepCall {
    SetInputs,
    GetStates,
    GetDerivatives,
    SetTime,
    SetStates,
    CompletedStep,
}

impl StepCall {
    /// The call both versions' references know it as.
    pub fn common(self) -> Common {
        match self {
            StepCall::SetInputs => Common::Set,
            StepCall::GetStates => Common::GetStates,
            StepCall::GetDerivatives => Common::GetDerivatives,
            StepCall::SetTime => Common::SetTime,
            StepCall::SetStates => Common::SetStates,
            StepCall::CompletedStep => Common::CompletedStep,
        }
    }
}

/// A call that both versions make, for its reference call in each ([`Common::calls`]).
#[derive(Clone, Copy, Debug)]
pub enum Common {
    Start,
    ExitInit,
    DoStep,
    Terminate,
    Reset,
    FmuState,
    Logging,
    EnterEvent,
    EnterContinuous,
    SetTime,
    SetStates,
    CompletedStep,
    /// Sets of variables.
    Set,
    /// The continuous states read (and in FMI 3.0 the event indicators).
    GetStates,
    GetDerivatives,
}

impl Common {
    /// The reference's call in FMI 2.0 and in FMI 3.0, and the function's name after the
    /// version's prefix where the call sequences name it so (the start's names differ, the
    /// FMU-state calls are named by [`Instance::STATE`], the sets and reads by their types).
    pub fn calls(self) -> (Call, Call3, &'static str) {
        match self {
            Common::Start => (Call::SetupExperiment, Call3::EnterInit, ""),
            Common::ExitInit => (Call::ExitInit, Call3::ExitInit, "ExitInitializationMode"),
            Common::DoStep => (Call::DoStep, Call3::DoStep, "DoStep"),
            Common::Terminate => (Call::Terminate, Call3::Terminate, "Terminate"),
            Common::Reset => (Call::Reset, Call3::Reset, "Reset"),
            Common::FmuState => (Call::FmuState, Call3::Anywhere, ""),
            Common::Logging => (Call::SetDebugLogging, Call3::Anywhere, "SetDebugLogging"),
            Common::EnterEvent => (Call::EnterEvent, Call3::EnterEvent, "EnterEventMode"),
            Common::EnterContinuous => (
                Call::EnterContinuous,
                Call3::EnterContinuous,
                "EnterContinuousTimeMode",
            ),
            Common::SetTime => (Call::SetTime, Call3::SetTime, "SetTime"),
            Common::SetStates => (Call::SetStates, Call3::SetStates, "SetContinuousStates"),
            Common::CompletedStep => (
                Call::CompletedStep,
                Call3::CompletedStep,
                "CompletedIntegratorStep",
            ),
            Common::Set => (Call::Set, Call3::Set, ""),
            Common::GetStates => (Call::GetStates, Call3::GetStates, ""),
            Common::GetDerivatives => (Call::GetDerivatives, Call3::GetStates, ""),
        }
    }
}

/// A version's reference machine as the targets follow it: its clock (FMI 2.0's [`Clock`],
/// FMI 3.0's [`Clock3`]) with the machine's calls and interfaces.
pub trait Reference: Copy + Debug {
    type Call: Copy + Debug;
    type Iface: Copy + PartialEq + Debug;
    /// After instantiation or reset.
    const FRESH: Self;
    /// The version's call of a call both make.
    fn of(c: Common) -> Self::Call;
    /// Whether machine state s of an instance of interface i allows the call.
    fn allows(s: S, i: Self::Iface, c: Self::Call) -> bool;
    /// The machine state after the call answered `status`.
    fn state_after(s: S, i: Self::Iface, c: Self::Call, status: i32) -> S;
    /// The clock after the call answered OK, `to` the time it set.
    fn after(self, c: Self::Call, to: f64) -> Self;
    /// The clock of a restored FMU state saved at this clock.
    fn restored(self) -> Self;
    /// The instance's time.
    fn now(&self) -> f64;
    /// The earliest time fmi2SetTime (fmi3SetTime) may set.
    fn earliest(&self) -> f64;
}

impl Reference for Clock {
    type Call = Call;
    type Iface = Kind;
    const FRESH: Clock = Clock::FRESH;
    fn of(c: Common) -> Call {
        c.calls().0
    }
    fn allows(s: S, k: Kind, c: Call) -> bool {
        s.allows(k, c)
    }
    fn state_after(s: S, k: Kind, c: Call, status: i32) -> S {
        s.after(k, c, status)
    }
    fn after(self, c: Call, to: f64) -> Clock {
        Clock::after(self, c, to)
    }
    fn restored(self) -> Clock {
        Clock::restored(self)
    }
    fn now(&self) -> f64 {
        self.t
    }
    fn earliest(&self) -> f64 {
        self.earliest
    }
}

impl Reference for Clock3 {
    type Call = Call3;
    type Iface = Iface;
    const FRESH: Clock3 = Clock3::FRESH;
    fn of(c: Common) -> Call3 {
        c.calls().1
    }
    fn allows(s: S, i: Iface, c: Call3) -> bool {
        s.allows3(i, c)
    }
    fn state_after(s: S, i: Iface, c: Call3, status: i32) -> S {
        s.after3(i, c, status)
    }
    fn after(self, c: Call3, to: f64) -> Clock3 {
        Clock3::after(self, c, to)
    }
    fn restored(self) -> Clock3 {
        Clock3::restored(self)
    }
    fn now(&self) -> f64 {
        self.t
    }
    fn earliest(&self) -> f64 {
        Clock3::earliest(self)
    }
}

/// The model-exchange calls an integrator makes, in either version.
pub trait Integrator: Instance {
    /// The completed integrator step: (status, enterEventMode, terminateSimulation); NULL
    /// out-pointers when `null`.
    fn completed(&self, null: bool) -> (i32, u64, u64);
    /// The length the model declares of an array (nx or ni).
    fn array_len(a: Array) -> usize;

    /// fmi2SetTime / fmi3SetTime (one body in the boundary for both versions).
    fn set_time(&self, t: f64) -> i32 {
        unsafe { b::set_time::<Self::Model>(self.component(), t) }
    }
    /// Sets the continuous states to `x` (a NULL array of `n` when `x` is None).
    fn set_states(&self, x: Option<&[f64]>, n: usize) -> i32 {
        let p = x.map_or(std::ptr::null(), <[f64]>::as_ptr);
        unsafe { b::set_continuous_states::<Self::Model>(self.component(), p, n) }
    }
    /// One of the array reads into `out` (a NULL array of `n` when `out` is None).
    fn read(&self, a: Array, out: Option<&mut [f64]>, n: usize) -> i32 {
        let p = out.map_or(std::ptr::null_mut(), <[f64]>::as_mut_ptr);
        let c = self.component();
        unsafe {
            match a {
                Array::States => b::get_continuous_states::<Self::Model>(c, p, n),
                Array::Indicators => b::get_event_indicators::<Self::Model>(c, p, n),
                Array::Derivatives => b::get_derivatives::<Self::Model>(c, p, n),
                Array::Nominals => b::get_nominals_of_continuous_states::<Self::Model>(c, p, n),
            }
        }
    }

    /// One of the array reads at the model's length: (status, values).
    fn array(&self, a: Array) -> (i32, Vec<f64>) {
        let n = Self::array_len(a);
        let mut v = vec![f64::NAN; n];
        let s = self.read(a, Some(&mut v), n);
        (s, v)
    }

    /// One explicit Euler step of 10 ms of the continuous states to time `t`, as an
    /// integrator takes it (the inputs of step k first, if given): each call with its status
    /// to `each`; the completed step's flags (enterEventMode, terminateSimulation).
    fn euler_step(
        &self,
        k: Option<usize>,
        t: f64,
        mut each: impl FnMut(StepCall, i32),
    ) -> [u64; 2] {
        if let Some(k) = k {
            each(StepCall::SetInputs, self.drive_inputs(k));
        }
        let (s, mut x) = self.array(Array::States);
        each(StepCall::GetStates, s);
        let (s, dx) = self.array(Array::Derivatives);
        each(StepCall::GetDerivatives, s);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        each(StepCall::SetTime, self.set_time(t));
        each(StepCall::SetStates, self.set_states(Some(&x), x.len()));
        let (s, event, stop) = self.completed(false);
        each(StepCall::CompletedStep, s);
        [event, stop]
    }

    /// [`Self::euler_step`] with inputs of step k: the statuses of its calls.
    fn integrate(&self, k: usize, t: f64) -> Vec<i32> {
        let mut st = vec![];
        self.euler_step(Some(k), t, |_, s| st.push(s));
        st
    }
}
