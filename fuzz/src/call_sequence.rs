//! Call sequences decoded from the input, each answer checked against the reference state
//! machine (tests/common/fsm.rs) and the variables of the model description.
//!
//! Every byte group is one call: fmi2Instantiate with random arguments (the interface of
//! the input's mode byte, sometimes another fmi2Type), fmi2FreeInstance, setup,
//! initialisation, steps with random sizes and communication points, gets and sets of random
//! value references with random values, the status queries, output and directional
//! derivatives, FMU states (get, overwrite, set, free, serialize, deserialize of intact,
//! damaged and other-interface buffers, foreign pointers), reset, terminate, logging
//! categories, the model-exchange calls (fmi2SetTime with random times, the event iteration,
//! continuous states, derivatives, event indicators and nominals with right and wrong
//! lengths), and calls with a NULL instance or NULL arrays. Calls of either interface go to an
//! instance of either: the other's are refused.
//!
//! The reference predicts each answer exactly, except where the model judges a value (a
//! parameter or input set to an arbitrary finite number, or an integer parameter changed,
//! or continuous states set to arbitrary finite values, may make initialisation, a read, a
//! step or an event update fail): after such a set, until a reset or the restore of a state
//! saved before it, those calls may answer fmi2OK or fmi2Error, and the reference follows the
//! answer. An fmi2Fatal, a crash or a leak is always a failure.

use crate::exchange::Array;
use crate::fmi2::{Args, Callback, Component};
use crate::fsm::{Call, Clock, Description, Kind, Query, Ty, Var, S};
use crate::host::{ERROR, OK};
use crate::instance::{Instance, Integrator};
use crate::{Bytes, Fmu, Harness};
use mars_rover::fmi2::ffi as f;
use std::ffi::{c_void, CString};
use std::fmt::Debug;

/// The target.
pub struct Target;

/// The reference's view of the instance.
#[derive(Clone, Copy, Debug)]
struct Ref {
    s: S,
    clock: Clock,
    stop: Option<f64>,
    /// A value was set that the model judges: see the module documentation.
    judged: bool,
}

impl Ref {
    fn fresh() -> Ref {
        Ref {
            s: S::Instantiated,
            clock: Clock::FRESH,
            stop: None,
            judged: false,
        }
    }
}

/// n values of continuous states, any of them as [`real`] draws it, and whether the model
/// judges any.
pub(crate) fn values(r: &mut Bytes, n: usize) -> (Vec<f64>, bool) {
    let mut judged = false;
    let x = (0..n)
        .map(|_| {
            let (x, j) = real(r, None);
            judged |= j;
            x
        })
        .collect();
    (x, judged)
}

/// An array length for a model's n: mostly n, sometimes another (0 among them).
pub(crate) fn length(r: &mut Bytes, n: usize) -> usize {
    match r.below(8) {
        0 => n + 1 + r.below(3),
        1 => n.saturating_sub(1),
        2 => 0,
        _ => n,
    }
}

/// Up to three log categories, and whether all of them are known.
pub(crate) fn categories(r: &mut Bytes) -> (Vec<CString>, bool) {
    let n = r.below(4);
    let cats: Vec<&str> = (0..n)
        .map(|_| CATEGORIES[r.below(CATEGORIES.len())])
        .collect();
    let known = cats.iter().all(|c| CATEGORIES[..6].contains(c));
    let c = cats.iter().map(|&s| CString::new(s).unwrap()).collect();
    (c, known)
}

/// What the reference expects of a call (in either version).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Expect {
    Is(i32),
    /// OK or Error: the model judges.
    OkOrError,
}

impl Expect {
    /// OK if the call is allowed (the state allows it and its arguments are valid), else
    /// Error; either if the model judges it.
    pub(crate) fn of(allowed: bool, judged: bool) -> Expect {
        if !allowed {
            Expect::Is(ERROR)
        } else if judged {
            Expect::OkOrError
        } else {
            Expect::Is(OK)
        }
    }
}

/// Checks an answer of instance c against the expectation (the reference `now` for the
/// messages), and that a refusal said why, naming the function.
pub(crate) fn judge(c: &impl Instance, now: &impl Debug, what: &str, expected: Expect, got: i32) {
    match expected {
        Expect::Is(e) => assert_eq!(got, e, "{what} in {now:?}: {}", c.last_message()),
        Expect::OkOrError => assert!(
            got == OK || got == ERROR,
            "{what} in {now:?}: {got}: {}",
            c.last_message()
        ),
    }
    c.assert_refusal_logged(what, got);
}

/// A live instance and what the reference knows of it.
struct Live<M: Fmu> {
    c: Component<M>,
    /// The instance's interface.
    kind: Kind,
    r: Ref,
    /// FMU states handed out, with the reference of the moment they were taken.
    states: Vec<(*mut c_void, Ref)>,
    /// Serialized states, with the reference of the state they hold.
    blobs: Vec<(Vec<u8>, Ref)>,
}

/// Step sizes: plausible, tiny, zero, negative, not finite, huge.
pub(crate) const STEPS: [f64; 12] = [
    0.01,
    0.001,
    0.05,
    1e-7,
    0.25,
    0.0,
    -0.01,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -0.0,
];
/// Times: plausible, negative, far, not finite.
pub(crate) const TIMES: [f64; 6] = [0.0, 1.5, -3.0, 100.0, f64::NAN, f64::INFINITY];
/// Log categories: the six that the FMU knows, then two it does not.
pub(crate) const CATEGORIES: [&str; 8] = [
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logCalls",
    "logAll",
    "logEvents",
    "",
];

/// A value reference: mostly one of the description's (of any type), sometimes any.
pub(crate) fn vr(r: &mut Bytes, d: &Description) -> u32 {
    match r.below(8) {
        0 => r.u32(),
        1 => r.u8() as u32,
        _ => d.vars[r.below(d.vars.len())].vr,
    }
}

/// A Real value for variable v (if known): plausible (judged = false), any finite, or not
/// finite.
pub(crate) fn real(r: &mut Bytes, v: Option<&Var>) -> (f64, bool) {
    match r.below(8) {
        0 => (r.f64(), true),
        1 => (
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][r.below(3)],
            true,
        ),
        _ => {
            let start: f64 = v
                .and_then(|v| v.start.as_deref())
                .and_then(|s| s.parse().ok())
                .unwrap_or(0.0);
            let x = if v.is_some_and(|v| v.causality == "parameter") && start != 0.0 {
                start * (0.5 + 1.5 * r.unit())
            } else {
                0.02 * (r.unit() - 0.5)
            };
            (x, false)
        }
    }
}

impl<M: Fmu> Live<M> {
    /// Checks an answer against the expectation and moves the reference on.
    fn check(&mut self, call: Call, what: &str, expected: Expect, got: i32) {
        judge(&self.c, &self.r, what, expected, got);
        self.r.s = self.r.s.after(self.kind, call, got);
    }

    /// Moves the reference's clock on after a call that answered fmi2OK (see [`Clock::after`]).
    fn tick(&mut self, call: Call, got: i32, to: f64) {
        if got == OK {
            self.r.clock = self.r.clock.after(call, to);
        }
    }

    /// fmi2OK if the state allows the call and its arguments are valid, else fmi2Error;
    /// either if the model judges it.
    fn expect(&self, call: Call, valid: bool, judged: bool) -> Expect {
        Expect::of(
            self.r.s.allows(self.kind, call) && valid,
            judged && self.r.judged,
        )
    }

    fn step(&mut self, r: &mut Bytes) {
        let h = match r.below(3) {
            0 => STEPS[r.below(STEPS.len())],
            1 => 1e-4 + 0.05 * r.unit(),
            _ => 0.01,
        };
        let t = self.r.clock.t;
        let cp = match r.below(8) {
            0 => t + 0.01,
            1 => t - 0.01,
            2 => f64::NAN,
            _ => t,
        };
        let end = cp + h;
        let args = h.is_finite() && h > 0.0 && cp == t;
        // A communication point off by less than the rounding of the step's end cannot be
        // told from the FMU's time (the FMU allows a few ulps of the largest of them).
        let blurred = h.is_finite() && h > 0.0 && (cp - t).abs() <= 1e-9 * h.max(t.abs());
        // Near the stop time the FMU allows a few ulps: a step that ends there may go either way.
        let (past, near) = match self.r.stop {
            Some(stop) => (end > stop, (end - stop).abs() <= 1e-9 * stop.abs().max(1.0)),
            None => (false, false),
        };
        let mut e = self.expect(Call::DoStep, args && !past, true);
        // A huge step: the model may find no finite solution.
        if (args || blurred) && (near || h > 1.0) && self.r.s.allows(self.kind, Call::DoStep) {
            e = Expect::OkOrError;
        }
        let got = self.c.do_step(cp, h);
        assert!(
            e == Expect::Is(got) || e == Expect::OkOrError && (got == OK || got == ERROR),
            "fmi2DoStep({cp}, {h}) in {:?}: {got}, expected {e:?}: {}",
            self.r,
            self.c.last_message()
        );
        self.check(Call::DoStep, "fmi2DoStep", e, got);
        self.tick(Call::DoStep, got, end);
    }

    /// A value-reference list of up to 4 and whether every one is of `slot` and passes
    /// `ok`.
    fn vrs(&self, r: &mut Bytes, ok: impl Fn(&Var) -> bool, slot: usize) -> (Vec<u32>, bool) {
        let d = M::description();
        let n = r.below(5);
        let vrs: Vec<u32> = (0..n).map(|_| vr(r, d)).collect();
        let valid = vrs.iter().all(|&v| d.lookup(slot, v).is_some_and(&ok));
        (vrs, valid)
    }

    fn get(&mut self, r: &mut Bytes) {
        let slot = r.below(3);
        let (vrs, valid) = self.vrs(r, |_| true, slot);
        let null = r.below(16) == 0 && !vrs.is_empty();
        let e = if null {
            Expect::Is(ERROR)
        } else {
            self.expect(Call::Get, valid, !vrs.is_empty())
        };
        let mut out = vec![0u64; vrs.len()];
        let p = |x: &[u32]| if null { std::ptr::null() } else { x.as_ptr() };
        let (got, what) = unsafe {
            match slot {
                0 => (
                    f::get_real::<M>(self.c.c, p(&vrs), vrs.len(), out.as_mut_ptr().cast()),
                    "fmi2GetReal",
                ),
                1 => (
                    f::get_integer::<M>(self.c.c, p(&vrs), vrs.len(), out.as_mut_ptr().cast()),
                    "fmi2GetInteger",
                ),
                _ => (
                    f::get_boolean::<M>(self.c.c, p(&vrs), vrs.len(), out.as_mut_ptr().cast()),
                    "fmi2GetBoolean",
                ),
            }
        };
        self.check(Call::Get, what, e, got);
        if got == OK && slot == 0 && !self.r.judged {
            let v: Vec<f64> = out.iter().map(|&b| f64::from_bits(b)).collect();
            assert!(v.iter().all(|x| x.is_finite()), "fmi2GetReal: {v:?}");
        }
    }

    fn set(&mut self, r: &mut Bytes) {
        let d = M::description();
        let s = self.r.s;
        let slot = r.below(3);
        let (vrs, known) = self.vrs(r, |v| v.settable_in(s), slot);
        let mut judged = false;
        let (got, what, valid) = match slot {
            0 => {
                let mut finite = true;
                let v: Vec<f64> = vrs
                    .iter()
                    .map(|&x| {
                        let (x, j) = real(r, d.lookup(0, x));
                        finite &= x.is_finite();
                        judged |= j;
                        x
                    })
                    .collect();
                (self.c.set_real(&vrs, &v), "fmi2SetReal", finite)
            }
            1 => {
                let mut in_range = true;
                let v: Vec<i32> = vrs
                    .iter()
                    .map(|&x| {
                        let var = d.lookup(1, x);
                        let v = match (r.below(4), var.map(|v| &v.ty)) {
                            (0, _) | (_, None | Some(Ty::Integer)) => r.u32() as i32,
                            (_, Some(Ty::Enumeration(items))) => items[r.below(items.len())],
                            _ => unreachable!("slot 1"),
                        };
                        if let Some(var) = var {
                            if let Ty::Enumeration(items) = &var.ty {
                                in_range &= items.contains(&v);
                            }
                            // Another structure or road: the model judges it.
                            judged |= var.start.as_deref() != Some(v.to_string().as_str());
                        }
                        v
                    })
                    .collect();
                (self.c.set_integer(&vrs, &v), "fmi2SetInteger", in_range)
            }
            _ => {
                let v: Vec<i32> = vrs.iter().map(|_| r.u8() as i32).collect();
                judged = true;
                (self.c.set_boolean(&vrs, &v), "fmi2SetBoolean", true)
            }
        };
        let e = self.expect(Call::Set, known && valid, false);
        self.check(Call::Set, what, e, got);
        if got == OK && judged && !vrs.is_empty() {
            self.r.judged = true;
        }
    }

    fn derivatives(&mut self, r: &mut Bytes) {
        let d = M::description();
        let init = self.r.s == S::Init;
        match r.below(3) {
            0 => {
                let (vrs, valid) = self.vrs(r, |v| v.causality == "output", 0);
                let order: Vec<i32> = vrs.iter().map(|_| 1 + (r.below(8) == 0) as i32).collect();
                let valid = valid && order.iter().all(|&o| o == 1);
                // The model's outputs are brought up to date even for an empty list.
                let e = self.expect(Call::GetOutputDerivatives, valid, true);
                let mut out = vec![0.0; vrs.len()];
                let got = unsafe {
                    f::get_real_output_derivatives::<M>(
                        self.c.c,
                        vrs.as_ptr(),
                        vrs.len(),
                        order.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                self.check(
                    Call::GetOutputDerivatives,
                    "fmi2GetRealOutputDerivatives",
                    e,
                    got,
                );
            }
            1 => {
                let (vrs, valid) = self.vrs(r, |v| v.takes_input_derivative(), 0);
                let order: Vec<i32> = vrs.iter().map(|_| 1 + (r.below(8) == 0) as i32).collect();
                let v: Vec<f64> = vrs.iter().map(|_| real(r, None).0).collect();
                let valid =
                    valid && order.iter().all(|&o| o == 1) && v.iter().all(|x| x.is_finite());
                let e = self.expect(Call::SetInputDerivatives, valid, false);
                let got = unsafe {
                    f::set_real_input_derivatives::<M>(
                        self.c.c,
                        vrs.as_ptr(),
                        vrs.len(),
                        order.as_ptr(),
                        v.as_ptr(),
                    )
                };
                self.check(
                    Call::SetInputDerivatives,
                    "fmi2SetRealInputDerivatives",
                    e,
                    got,
                );
            }
            _ => {
                // In model exchange the state derivatives are unknowns too, and the
                // continuous states knowns.
                let me = self.kind == Kind::ModelExchange;
                let states = d.states();
                let (unknowns, u_ok) = self.vrs(
                    r,
                    |v| {
                        matches!(v.causality.as_str(), "output" | "calculatedParameter")
                            || (me && v.derivative.is_some())
                    },
                    0,
                );
                let (knowns, k_ok) = self.vrs(
                    r,
                    |v| {
                        v.causality == "input"
                            || (init && v.causality == "parameter")
                            || (me && states.iter().any(|s| s.vr == v.vr))
                    },
                    0,
                );
                let dv: Vec<f64> = knowns.iter().map(|_| real(r, None).0).collect();
                let valid = u_ok && k_ok && dv.iter().all(|x| x.is_finite());
                let e = self.expect(Call::Get, valid, true);
                let mut out = vec![0.0; unknowns.len()];
                let got = unsafe {
                    f::get_directional_derivative::<M>(
                        self.c.c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        dv.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                self.check(Call::Get, "fmi2GetDirectionalDerivative", e, got);
            }
        }
    }

    fn status(&mut self, r: &mut Bytes) {
        let kind = r.below(5) as i32;
        let allowed = self.r.s.allows(self.kind, Call::Status);
        let (got, query, what) = unsafe {
            match r.below(5) {
                0 => {
                    let mut v = f64::NAN;
                    let got = f::get_real_status::<M>(self.c.c, kind, &mut v);
                    if got == OK {
                        let t = self.r.clock.t;
                        assert_eq!(v.to_bits(), t.to_bits(), "last successful time");
                    }
                    (got, Query::Real, "fmi2GetRealStatus")
                }
                1 => {
                    let mut v = 7;
                    let got = f::get_boolean_status::<M>(self.c.c, kind, &mut v);
                    if got == OK {
                        assert_eq!(v, 0, "fmi2Terminated");
                    }
                    (got, Query::Boolean, "fmi2GetBooleanStatus")
                }
                2 => (
                    f::get_integer_status::<M>(self.c.c, kind, &mut 0),
                    Query::Integer,
                    "fmi2GetIntegerStatus",
                ),
                3 => (
                    f::get_string_status::<M>(self.c.c, kind, &mut std::ptr::null()),
                    Query::String,
                    "fmi2GetStringStatus",
                ),
                _ => (
                    f::get_status::<M>(self.c.c, kind, &mut 0),
                    Query::Status,
                    "fmi2GetStatus",
                ),
            }
        };
        let e = Expect::Is(if allowed { query.answer(kind) } else { ERROR });
        self.check(Call::Status, what, e, got);
    }

    fn logging(&mut self, r: &mut Bytes) {
        let (c, known) = categories(r);
        let p: Vec<*const i8> = c.iter().map(|s| s.as_ptr()).collect();
        let on = r.below(2) as i32;
        let got = unsafe { f::set_debug_logging::<M>(self.c.c, on, p.len(), p.as_ptr()) };
        let e = self.expect(Call::SetDebugLogging, known, false);
        self.check(Call::SetDebugLogging, "fmi2SetDebugLogging", e, got);
    }

    /// One call; false when the instance was freed.
    fn call(&mut self, r: &mut Bytes) -> bool {
        // Model exchange draws its own calls more often (ops 17 to 23).
        let op = r.below(match self.kind {
            Kind::CoSimulation => 18,
            Kind::ModelExchange => 24,
        });
        match op {
            0 => {
                let (start, stop) = (TIMES[r.below(TIMES.len())], r.below(3));
                let stop = match stop {
                    0 => None,
                    1 => Some(start + 0.5 + r.unit()),
                    _ => Some(TIMES[r.below(TIMES.len())]),
                };
                let valid = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start);
                let e = self.expect(Call::SetupExperiment, valid, false);
                let got = self.c.setup(start, stop);
                self.check(Call::SetupExperiment, "fmi2SetupExperiment", e, got);
                self.tick(Call::SetupExperiment, got, start);
                if got == OK {
                    self.r.stop = stop;
                }
            }
            1 => {
                let e = self.expect(Call::EnterInit, true, false);
                let got = self.c.enter();
                self.check(Call::EnterInit, "fmi2EnterInitializationMode", e, got);
            }
            2 => {
                let e = self.expect(Call::ExitInit, true, true);
                let got = self.c.exit();
                self.check(Call::ExitInit, "fmi2ExitInitializationMode", e, got);
                self.tick(Call::ExitInit, got, 0.0);
            }
            3 | 4 => self.step(r),
            5 => self.get(r),
            6 | 7 => self.set(r),
            8 => self.derivatives(r),
            9 => self.status(r),
            10 | 11 => fmu_state(self, r),
            12 => {
                let e = self.expect(Call::Terminate, true, false);
                let got = self.c.terminate();
                self.check(Call::Terminate, "fmi2Terminate", e, got);
            }
            13 => {
                let got = self.c.reset();
                self.check(Call::Reset, "fmi2Reset", Expect::Is(OK), got);
                self.r = Ref::fresh();
            }
            14 => self.logging(r),
            15 => {
                let got = unsafe { f::cancel_step::<M>(self.c.c) };
                self.check(Call::DoStep, "fmi2CancelStep", Expect::Is(ERROR), got);
            }
            16 => return false,
            _ => self.exchange(r),
        }
        true
    }

    /// A model-exchange call.
    fn exchange(&mut self, r: &mut Bytes) {
        let (nx, _) = crate::exchange::counts::<M>();
        match r.below(10) {
            0 => {
                let e = self.expect(Call::EnterEvent, true, false);
                let got = self.c.enter_event();
                self.check(Call::EnterEvent, "fmi2EnterEventMode", e, got);
            }
            1 => {
                let null = r.below(16) == 0;
                let mut info = crate::host::EventInfo::default();
                let e = self.expect(Call::NewDiscrete, !null, true);
                let got = self.c.new_discrete((!null).then_some(&mut info));
                self.check(Call::NewDiscrete, "fmi2NewDiscreteStates", e, got);
                self.tick(Call::NewDiscrete, got, 0.0);
                if got == OK {
                    assert_eq!(
                        (info.new_discrete_states_needed, info.terminate_simulation),
                        (0, 0),
                        "one event update settles the model"
                    );
                }
            }
            2 => {
                let e = self.expect(Call::EnterContinuous, true, false);
                let got = self.c.enter_continuous();
                self.check(Call::EnterContinuous, "fmi2EnterContinuousTimeMode", e, got);
            }
            3 => {
                let null = r.below(16) == 0;
                let e = self.expect(Call::CompletedStep, !null, false);
                let (got, event, stop) = self.c.completed_step(null);
                self.check(Call::CompletedStep, "fmi2CompletedIntegratorStep", e, got);
                self.tick(Call::CompletedStep, got, 0.0);
                if got == OK {
                    assert_eq!((event, stop), (0, 0), "no step event, no stop");
                }
            }
            4 | 5 => {
                let clock = self.r.clock;
                let t = match r.below(8) {
                    0 => TIMES[r.below(TIMES.len())],
                    1 => r.f64(),
                    2 => clock.earliest,
                    3 => clock.t - 0.01 * r.unit(),
                    4 => f64::NEG_INFINITY,
                    _ => clock.t + 0.05 * r.unit(),
                };
                let e = self.expect(Call::SetTime, clock.settable(t), false);
                let got = self.c.set_time(t);
                self.check(Call::SetTime, "fmi2SetTime", e, got);
                self.tick(Call::SetTime, got, t);
            }
            6 => {
                let n = length(r, nx);
                let null = n > 0 && r.below(16) == 0;
                let (x, judged) = values(r, n);
                let finite = x.iter().all(|x| x.is_finite());
                let e = self.expect(Call::SetStates, n == nx && !null && finite, false);
                let got = self.c.set_states((!null).then_some(&x), n);
                self.check(Call::SetStates, "fmi2SetContinuousStates", e, got);
                if got == OK && judged {
                    self.r.judged = true;
                }
            }
            k => {
                let a = Array::ALL[k - 7 + (k == 9 && r.below(2) == 0) as usize];
                let n = length(r, a.len::<M>());
                let null = n > 0 && r.below(16) == 0;
                let mut out = vec![f64::NAN; n];
                // The nominals are fixed; the others are brought up to date by the model.
                let judged = a != Array::Nominals;
                let e = self.expect(a.call(), n == a.len::<M>() && !null, judged);
                let got = self.c.read(a, (!null).then_some(&mut out), n);
                self.check(a.call(), a.name(), e, got);
                if got == OK && !self.r.judged {
                    assert!(out.iter().all(|x| x.is_finite()), "{}: {out:?}", a.name());
                }
                if got == OK && a == Array::Nominals {
                    assert!(out.iter().all(|&x| x > 0.0), "nominals {out:?}");
                }
            }
        }
    }
}

/// What the FMU-state calls of a sequence ([`fmu_state`]) need of a live instance, in
/// either version (this file's `Live` for FMI 2.0, `call_sequence3.rs`'s for FMI 3.0).
pub(crate) trait StateSequence {
    type C: Instance;
    /// The reference's view of the instance.
    type R: Copy;
    fn c(&self) -> &Self::C;
    /// The reference now.
    fn now(&self) -> Self::R;
    /// Moves the reference to that of a state restored, taken at `saved`.
    fn restore(&mut self, saved: Self::R);
    /// FMU states handed out, with the reference of the moment they were taken.
    fn states(&mut self) -> &mut Vec<(*mut c_void, Self::R)>;
    /// Serialized states, with the reference of the state they hold.
    fn blobs(&mut self) -> &mut Vec<(Vec<u8>, Self::R)>;
    /// Checks the answer of an FMU-state call against `expected` and moves the reference on.
    fn check_state(&mut self, what: &str, expected: i32, got: i32);
    /// An intact serialized state that the instance must refuse (of another interface or
    /// version), as the input chooses.
    fn foreign(&self, r: &mut Bytes) -> Vec<u8>;
}

/// The accessors of [`StateSequence`] for a `Live` of either version: its fields `c`, `r`,
/// `states` and `blobs`, and its `Ref`, whose clock restores.
macro_rules! live_accessors {
    () => {
        fn c(&self) -> &Self::C {
            &self.c
        }
        fn now(&self) -> Self::R {
            self.r
        }
        fn restore(&mut self, saved: Self::R) {
            self.r = Ref {
                clock: saved.clock.restored(),
                ..saved
            };
        }
        fn states(&mut self) -> &mut Vec<(*mut c_void, Self::R)> {
            &mut self.states
        }
        fn blobs(&mut self) -> &mut Vec<(Vec<u8>, Self::R)> {
            &mut self.blobs
        }
    };
}
pub(crate) use live_accessors;

/// One FMU-state call of a sequence: get (new or overwriting), set, free, serialize,
/// deserialize (intact, damaged or foreign), pointers never handed out, NULL out-pointers.
pub(crate) fn fmu_state<L: StateSequence>(l: &mut L, r: &mut Bytes) {
    let names = <L::C as Instance>::STATE;
    let pick = |r: &mut Bytes, n: usize| (n > 0).then(|| r.below(n));
    match r.below(7) {
        0 => {
            // A new state, or one handed out before overwritten.
            let over = pick(r, l.states().len()).filter(|_| r.below(2) == 0);
            let mut p = over.map_or(std::ptr::null_mut(), |i| l.states()[i].0);
            let got = l.c().get_state(&mut p);
            l.check_state(names.get, OK, got);
            let now = l.now();
            match over {
                Some(i) => {
                    assert_eq!(p, l.states()[i].0, "overwritten in place");
                    l.states()[i].1 = now;
                }
                None => l.states().push((p, now)),
            }
        }
        1 => {
            if let Some(i) = pick(r, l.states().len()) {
                let (p, saved) = l.states()[i];
                let got = l.c().set_state(p);
                l.check_state(names.set, OK, got);
                l.restore(saved);
            }
        }
        2 => {
            if let Some(i) = pick(r, l.states().len()) {
                let mut p = l.states().swap_remove(i).0;
                let got = l.c().free_state(&mut p);
                l.check_state(names.free, OK, got);
                assert!(p.is_null());
            }
        }
        3 => {
            if let Some(i) = pick(r, l.states().len()) {
                let (p, saved) = l.states()[i];
                let b = l.c().serialize(p).expect(names.serialize);
                l.blobs().push((b, saved));
            }
        }
        4 if r.below(8) == 0 => {
            // A state of another interface or version, intact: refused.
            let b = l.foreign(r);
            let (got, p) = l.c().deserialize(&b);
            assert!(p.is_null());
            l.check_state(names.deserialize, ERROR, got);
        }
        4 => {
            if let Some(i) = pick(r, l.blobs().len()) {
                let (mut b, saved) = l.blobs()[i].clone();
                let damaged = r.below(3) == 0 && !b.is_empty();
                if damaged {
                    let at = r.u16() as usize % b.len();
                    b[at] ^= 1 << r.below(8);
                }
                let (got, p) = l.c().deserialize(&b);
                l.check_state(names.deserialize, if damaged { ERROR } else { OK }, got);
                if got == OK {
                    l.states().push((p, saved));
                } else {
                    assert!(p.is_null());
                }
            }
        }
        5 => {
            // Pointers the instance never handed out, or NULL.
            let mut local = 0u64;
            let foreign = if r.below(2) == 0 {
                std::ptr::null_mut()
            } else {
                &mut local as *mut u64 as *mut c_void
            };
            let (got, what) = match r.below(3) {
                0 => (l.c().set_state(foreign), names.set),
                1 => (l.c().serialize(foreign).err().unwrap_or(OK), names.size),
                _ => {
                    let mut p = foreign;
                    let got = l.c().free_state(&mut p);
                    if foreign.is_null() {
                        // Freeing a NULL state is harmless.
                        l.check_state(names.free, OK, got);
                        return;
                    }
                    (got, names.free)
                }
            };
            l.check_state(what, ERROR, got);
        }
        _ => {
            // NULL out-pointers.
            let got = l.c().null_out_pointer(r.below(3));
            l.check_state(names.family, ERROR, got);
        }
    }
}

impl<M: Fmu> StateSequence for Live<M> {
    type C = Component<M>;
    type R = Ref;
    live_accessors!();
    fn check_state(&mut self, what: &str, expected: i32, got: i32) {
        self.check(Call::FmuState, what, Expect::Is(expected), got);
    }
    /// A state of the other interface.
    fn foreign(&self, _: &mut Bytes) -> Vec<u8> {
        let other = match self.kind {
            Kind::CoSimulation => Kind::ModelExchange,
            Kind::ModelExchange => Kind::CoSimulation,
        };
        foreign::<M>(other)
    }
}

/// The serialized state of a fresh instance of interface `kind` (the same for every input).
fn foreign<M: Fmu>(kind: Kind) -> Vec<u8> {
    Component::<M>::new("foreign", kind).saved()
}

/// Calls with a NULL instance: fmi2Error (nothing to log to), or nothing for the functions
/// without a status.
fn null_instance<M: Fmu>(r: &mut Bytes) {
    let c = std::ptr::null_mut();
    let got = unsafe {
        match r.below(9) {
            0 => f::do_step::<M>(c, 0.0, 0.01, 1),
            1 => f::get_real::<M>(c, std::ptr::null(), 0, std::ptr::null_mut()),
            2 => f::reset::<M>(c),
            3 => f::set_fmu_state::<M>(c, std::ptr::null_mut()),
            4 => f::enter_initialization_mode::<M>(c),
            5 => f::set_time::<M>(c, 0.0),
            6 => f::get_derivatives::<M>(c, std::ptr::null_mut(), 0),
            7 => f::enter_event_mode::<M>(c),
            _ => {
                f::free_instance::<M>(c);
                ERROR
            }
        }
    };
    assert_eq!(got, ERROR, "a call with a NULL instance");
}

/// fmi2Instantiate (mostly of interface `kind`) with arguments from the input, checked
/// against what they allow.
fn instantiate<M: Fmu>(kind: Kind, r: &mut Bytes) -> Option<Component<M>> {
    let d = M::description();
    let bad_utf8 = CString::new(vec![0xc3u8, 0x28]).unwrap();
    let names = [
        Some(CString::new(format!("i{}", r.u8())).unwrap()),
        Some(CString::new("").unwrap()),
        None,
        Some(bad_utf8.clone()),
    ];
    let name = &names[if r.below(4) == 0 { 1 + r.below(3) } else { 0 }];
    let mut wrong = d.guid.clone();
    wrong.pop();
    let guids = [
        Some(CString::new(d.guid.as_str()).unwrap()),
        Some(CString::new(wrong).unwrap()),
        None,
        Some(bad_utf8),
    ];
    let guid = &guids[if r.below(4) == 0 { 1 + r.below(3) } else { 0 }];
    let fmu_type = if r.below(8) == 0 {
        r.u8() as i32 - 2
    } else {
        kind.fmi_type()
    };
    let resources = [
        Some(c"file:///tmp/r"),
        Some(c"file:/x/%zz"),
        Some(c"http://host/r"),
        None,
        Some(c""),
        Some(c"file:////a%2Fb/"),
    ][r.below(6)];
    let callbacks = match r.below(16) {
        0 => Callback::Null,
        1 => Callback::NoLogger,
        _ => Callback::Logger,
    };
    let logging = r.below(2) == 1;
    let valid_name = name
        .as_ref()
        .is_some_and(|n| n.to_str().is_ok_and(|s| !s.is_empty()));
    let valid = valid_name
        && guid.as_ref().is_some_and(|g| g.to_str() == Ok(&d.guid))
        && matches!(fmu_type, 0 | 1)
        && callbacks == Callback::Logger;
    let got = Component::<M>::instantiate(&Args {
        name: name.as_deref(),
        fmu_type,
        guid: guid.as_deref(),
        resources,
        callbacks,
        logging,
    });
    match got {
        Ok(c) => {
            assert!(valid, "an instance for invalid arguments");
            Some(c)
        }
        Err(log) => {
            assert!(
                !valid,
                "no instance for valid arguments: {:?}",
                log.lock().unwrap()
            );
            if callbacks == Callback::Logger {
                let log = log.lock().unwrap();
                assert_eq!(log.len(), 1, "{log:?}");
                assert!(log[0].2.starts_with("fmi2Instantiate: "), "{log:?}");
            }
            None
        }
    }
}

/// The calls of an input, at most 256: on a live instance its next call (`call`: false when
/// it freed the instance, which also frees the states not freed), else `start`'s (a live
/// instance, or none after a call without one).
pub(crate) fn sequence<L>(
    data: &[u8],
    call: impl Fn(&mut L, &mut Bytes) -> bool,
    start: impl Fn(&mut Bytes) -> Option<L>,
) {
    let mut r = Bytes(data);
    let mut live: Option<L> = None;
    for _ in 0..256 {
        if r.is_empty() {
            break;
        }
        match live.as_mut() {
            Some(l) => {
                if !call(l, &mut r) {
                    live = None;
                }
            }
            None => live = start(&mut r),
        }
    }
}

impl Harness for Target {
    fn run<M: Fmu>(kind: Kind, data: &[u8]) {
        sequence(data, Live::<M>::call, |r| match r.below(4) {
            0 => {
                null_instance::<M>(r);
                None
            }
            _ => instantiate::<M>(kind, r).map(|c| Live {
                kind: c.kind,
                c,
                r: Ref::fresh(),
                states: vec![],
                blobs: vec![],
            }),
        })
    }

    fn run3<M: Fmu>(kind: Kind, data: &[u8]) {
        crate::call_sequence3::run::<M>(kind, data)
    }
}
