//! Call sequences decoded from the input, each answer checked against the reference state
//! machine (tests/common/fsm.rs) and the variables of the model description: one driver
//! ([`Live`]) for both FMI versions, with what differs in a version's [`Version`] (this file's
//! for FMI 2.0, `call_sequence3.rs`'s for FMI 3.0).
//!
//! Every byte group is one call, as the version's table of calls ([`Version::ops`]) maps the
//! byte that picks it. In FMI 2.0: fmi2Instantiate with random arguments (the interface of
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
//! saved before it, those calls may answer OK or Error, and the reference follows the
//! answer. A Fatal, a crash or a leak is always a failure.

use crate::exchange::Array;
use crate::fmi2::{Args, Callback, Component};
use crate::fsm::{Call, Clock, Description, Kind, Query, Ty, Var, S};
use crate::host::{Log, ERROR, OK};
use crate::instance::{Common, Instance, Integrator, Reference};
use crate::{Bytes, Fmu, Harness};
use mars_rover::fmi2::ffi as f;
use std::ffi::{c_char, c_void, CString};
use std::fmt::Debug;

/// The target.
pub struct Target;

impl Harness for Target {
    fn run<M: Fmu>(kind: Kind, data: &[u8]) {
        sequence::<Component<M>>(kind, data)
    }

    fn run3<M: Fmu>(kind: Kind, data: &[u8]) {
        sequence::<crate::fmi3::Component<M>>(kind, data)
    }
}

/// The calls of an input, at most 256: on a live instance its next call (after one that
/// freed it, which also frees the states not freed, none), else [`Version::open`]'s.
fn sequence<C: Version>(kind: Kind, data: &[u8]) {
    let mut r = Bytes(data);
    let mut live: Option<Live<C>> = None;
    for _ in 0..256 {
        if r.is_empty() {
            break;
        }
        match live.as_mut() {
            Some(l) => {
                if !l.call(&mut r) {
                    live = None;
                }
            }
            None => live = C::open(kind, &mut r),
        }
    }
}

/// A call of a sequence, as a version's tables list them: the calls both versions make the
/// same way, and the version's own ([`Version::own`]).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op<O> {
    /// fmi2SetupExperiment, fmi3EnterInitializationMode: a start time and a stop time.
    Start,
    ExitInit,
    Step,
    /// One of the FMU-state calls ([`Live::fmu_state`]).
    FmuState,
    Terminate,
    Reset,
    Logging,
    /// The instance freed.
    Free,
    EnterEvent,
    EnterContinuous,
    CompletedStep,
    SetTime,
    SetStates,
    /// An array read: of the one given, or of one of those the input picks.
    Read(&'static [Array]),
    /// One of the model-exchange calls ([`Version::EXCHANGE`]).
    Exchange,
    Own(O),
}

/// The calls of a version's reference.
pub(crate) type CallOf<C> = <<C as Version>::Clock as Reference>::Call;

/// What the driver needs of an FMI version: implemented by its component (FMI 2.0's
/// [`Component`] here, FMI 3.0's in `call_sequence3.rs`).
pub(crate) trait Version: Integrator {
    /// The reference's clock, with the version's calls.
    type Clock: Reference<Iface = Self::Iface>;
    /// The calls of the version's own.
    type Own: Copy + Debug;
    /// The model-exchange calls that [`Op::Exchange`] picks from.
    const EXCHANGE: &'static [Op<Self::Own>];
    /// The name of the call that sets the start and stop times ([`Op::Start`]).
    const START: &'static str;
    /// Whether the step has out-pointers (one step in 32 passes NULL ones), as FMI 3.0's has.
    const STEP_OUTPUTS: bool = false;
    /// Whether the times the set-time call is given include one between the earliest and now,
    /// as FMI 3.0's are (its earliest moves with the completed steps).
    const BETWEEN: bool = false;

    /// The calls an instance of interface i picks from.
    fn ops(i: Self::Iface) -> &'static [Op<Self::Own>];
    /// The call without an instance: an instantiation (of interface `kind`), or a call that
    /// gives none.
    fn open(kind: Kind, r: &mut Bytes) -> Option<Live<Self>>;
    /// A call of the version's own.
    fn own(l: &mut Live<Self>, op: Self::Own, r: &mut Bytes);
    /// Sets the start and stop times (more of its arguments from the input).
    fn start(&self, r: &mut Bytes, start: f64, stop: Option<f64>) -> i32;
    /// A step of h from communication point cp (NULL out-pointers when `null`), with the
    /// checks of what it reports besides its status: (status, the time it reached, whether
    /// it returned early at an event).
    fn do_step(l: &Live<Self>, cp: f64, h: f64, null: bool) -> (i32, f64, bool);
    /// The reference's call of an array read, and the function's name.
    fn array_call(a: Array) -> (CallOf<Self>, &'static str);
    /// An intact serialized state that the instance must refuse (of another interface or
    /// version), as the input chooses.
    fn foreign(&self, r: &mut Bytes) -> Vec<u8>;
    /// Whether the FMU answers the call in machine state s beyond what the standard
    /// defines: then it is not made.
    fn beyond_standard(_: Self::Iface, _: S, _: Common) -> bool {
        false
    }
}

/// The reference's view of an instance.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ref<K> {
    pub s: S,
    pub clock: K,
    pub stop: Option<f64>,
    /// A value was set that the model judges: see the module documentation.
    pub judged: bool,
    /// The last step returned early at an event: the importer enters Event Mode next.
    pub pending_event: bool,
}

impl<K: Reference> Ref<K> {
    fn fresh() -> Self {
        Ref {
            s: S::Instantiated,
            clock: K::FRESH,
            stop: None,
            judged: false,
            pending_event: false,
        }
    }
}

/// A live instance and what the reference knows of it.
pub(crate) struct Live<C: Version> {
    pub c: C,
    /// earlyReturnAllowed (FMI 3.0 co-simulation).
    pub early: bool,
    pub r: Ref<C::Clock>,
    /// FMU states handed out, with the reference of the moment they were taken.
    states: Vec<(*mut c_void, Ref<C::Clock>)>,
    /// Serialized states, with the reference of the state they hold.
    blobs: Vec<(Vec<u8>, Ref<C::Clock>)>,
}

impl<C: Version> Live<C> {
    pub fn new(c: C, early: bool) -> Self {
        Live {
            c,
            early,
            r: Ref::fresh(),
            states: vec![],
            blobs: vec![],
        }
    }

    /// The instance's interface.
    pub fn iface(&self) -> C::Iface {
        self.c.iface()
    }

    /// The function's name of a call both versions make.
    fn name(c: Common) -> String {
        format!("{}{}", C::PREFIX, c.calls().2)
    }

    /// Checks an answer against the expectation and moves the reference on.
    pub fn check(&mut self, call: CallOf<C>, what: &str, expected: Expect, got: i32) {
        judge(&self.c, &self.r, what, expected, got);
        self.r.s = C::Clock::state_after(self.r.s, self.iface(), call, got);
        if self.r.s != S::Step {
            self.r.pending_event = false;
        }
    }

    /// Moves the reference's clock on after a call that answered OK.
    pub fn tick(&mut self, call: CallOf<C>, got: i32, to: f64) {
        if got == OK {
            self.r.clock = self.r.clock.after(call, to);
        }
    }

    /// Whether the state allows the call.
    pub fn allows(&self, call: CallOf<C>) -> bool {
        C::Clock::allows(self.r.s, self.iface(), call)
    }

    /// OK if the state allows the call and its arguments are valid, else Error; either if
    /// the model judges it.
    pub fn expect(&self, call: CallOf<C>, valid: bool, judged: bool) -> Expect {
        Expect::of(self.allows(call) && valid, judged && self.r.judged)
    }

    /// A call without arguments, checked (`judged`: the model may refuse it after a value it
    /// judges).
    pub fn plain(&mut self, call: CallOf<C>, what: &str, judged: bool, f: impl FnOnce(&C) -> i32) {
        let e = self.expect(call, true, judged);
        let got = f(&self.c);
        self.check(call, what, e, got);
        self.tick(call, got, 0.0);
    }

    /// [`Self::plain`] of a call both versions make.
    fn common(&mut self, c: Common, judged: bool, f: impl FnOnce(&C) -> i32) {
        self.plain(C::Clock::of(c), &Self::name(c), judged, f)
    }

    /// One call; false when the instance was freed.
    fn call(&mut self, r: &mut Bytes) -> bool {
        let ops = C::ops(self.iface());
        self.op(ops[r.below(ops.len())], r)
    }

    fn op(&mut self, op: Op<C::Own>, r: &mut Bytes) -> bool {
        match op {
            Op::Start => self.start(r),
            Op::ExitInit => self.common(Common::ExitInit, true, C::exit),
            Op::Step => self.step(r),
            Op::FmuState => self.fmu_state(r),
            Op::Terminate => self.common(Common::Terminate, false, C::terminate),
            Op::Reset => {
                let got = self.c.reset();
                let call = C::Clock::of(Common::Reset);
                self.check(call, &Self::name(Common::Reset), Expect::Is(OK), got);
                self.r = Ref::fresh();
            }
            Op::Logging => self.logging(r),
            Op::Free => return false,
            Op::EnterEvent => self.enter_event(),
            Op::EnterContinuous => self.common(Common::EnterContinuous, false, C::enter_continuous),
            Op::CompletedStep => self.completed_step(r),
            Op::SetTime => self.set_time(r),
            Op::SetStates => self.set_states(r),
            Op::Read(arrays) => {
                let a = match arrays {
                    [a] => *a,
                    _ => arrays[r.below(arrays.len())],
                };
                self.read(a, r)
            }
            Op::Exchange => return self.op(C::EXCHANGE[r.below(C::EXCHANGE.len())], r),
            Op::Own(o) => C::own(self, o, r),
        }
        true
    }

    fn start(&mut self, r: &mut Bytes) {
        let start = TIMES[r.below(TIMES.len())];
        let stop = match r.below(3) {
            0 => None,
            1 => Some(start + 0.5 + r.unit()),
            _ => Some(TIMES[r.below(TIMES.len())]),
        };
        let valid = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start);
        let call = C::Clock::of(Common::Start);
        let e = self.expect(call, valid, false);
        let got = self.c.start(r, start, stop);
        self.check(call, C::START, e, got);
        self.tick(call, got, start);
        if got == OK {
            self.r.stop = stop;
        }
    }

    fn step(&mut self, r: &mut Bytes) {
        if self.r.pending_event {
            // The importer handles the event first (a step now is not drawn).
            return self.enter_event();
        }
        let h = match r.below(3) {
            0 => STEPS[r.below(STEPS.len())],
            1 => 1e-4 + 0.05 * r.unit(),
            _ => 0.01,
        };
        let t = self.r.clock.now();
        let cp = match r.below(8) {
            0 => t + 0.01,
            1 => t - 0.01,
            2 => f64::NAN,
            _ => t,
        };
        let null = C::STEP_OUTPUTS && r.below(32) == 0;
        let end = cp + h;
        let args = h.is_finite() && h > 0.0 && cp == t && !null;
        // A communication point off by less than the rounding of the step's end cannot be
        // told from the FMU's time (the FMU allows a few ulps of the largest of them).
        let blurred = h.is_finite() && h > 0.0 && (cp - t).abs() <= 1e-9 * h.max(t.abs());
        // Near the stop time the FMU allows a few ulps: a step that ends there may go either way.
        let (past, near) = match self.r.stop {
            Some(stop) => (end > stop, (end - stop).abs() <= 1e-9 * stop.abs().max(1.0)),
            None => (false, false),
        };
        let call = C::Clock::of(Common::DoStep);
        let mut e = self.expect(call, args && !past, true);
        // A huge step: the model may find no finite solution.
        if (args || blurred && !null) && (near || h > 1.0) && self.allows(call) {
            e = Expect::OkOrError;
        }
        // A blurred communication point: the FMU may take it for the instance's time.
        if blurred && !args && !null && self.allows(call) {
            e = Expect::OkOrError;
        }
        let (got, to, event) = C::do_step(self, cp, h, null);
        let what = Self::name(Common::DoStep);
        assert!(
            e == Expect::Is(got) || e == Expect::OkOrError && (got == OK || got == ERROR),
            "{what}({cp}, {h}) in {:?}: {got}, expected {e:?}: {}",
            self.r,
            self.c.last_message()
        );
        self.check(call, &what, e, got);
        self.tick(call, got, to);
        if got == OK && event {
            self.r.pending_event = true;
        }
    }

    fn enter_event(&mut self) {
        if !C::beyond_standard(self.iface(), self.r.s, Common::EnterEvent) {
            self.common(Common::EnterEvent, false, C::enter_event)
        }
    }

    fn logging(&mut self, r: &mut Bytes) {
        let (c, known) = categories(r);
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        let on = r.below(2) == 1;
        let got = self.c.set_debug_logging(on, &p);
        let call = C::Clock::of(Common::Logging);
        let e = self.expect(call, known, false);
        self.check(call, &Self::name(Common::Logging), e, got);
    }

    fn completed_step(&mut self, r: &mut Bytes) {
        let null = r.below(16) == 0;
        let call = C::Clock::of(Common::CompletedStep);
        let e = self.expect(call, !null, false);
        let (got, event, stop) = self.c.completed(null);
        self.check(call, &Self::name(Common::CompletedStep), e, got);
        self.tick(call, got, 0.0);
        if got == OK {
            assert_eq!((event, stop), (0, 0), "no step event, no stop");
        }
    }

    fn set_time(&mut self, r: &mut Bytes) {
        if C::beyond_standard(self.iface(), self.r.s, Common::SetTime) {
            return;
        }
        let clock = self.r.clock;
        let (now, earliest) = (clock.now(), clock.earliest());
        let t = match r.below(8) {
            0 => TIMES[r.below(TIMES.len())],
            1 => r.f64(),
            2 => earliest,
            3 => now - 0.01 * r.unit(),
            4 => f64::NEG_INFINITY,
            5 if C::BETWEEN && earliest.is_finite() => earliest + r.unit() * (now - earliest),
            _ => now + 0.05 * r.unit(),
        };
        let call = C::Clock::of(Common::SetTime);
        let e = self.expect(call, t.is_finite() && t >= earliest, false);
        let got = self.c.set_time(t);
        self.check(call, &Self::name(Common::SetTime), e, got);
        self.tick(call, got, t);
    }

    fn set_states(&mut self, r: &mut Bytes) {
        let nx = C::array_len(Array::States);
        let n = length(r, nx);
        let null = n > 0 && r.below(16) == 0;
        let (x, judged) = values(r, n);
        let finite = x.iter().all(|x| x.is_finite());
        let call = C::Clock::of(Common::SetStates);
        let e = self.expect(call, n == nx && !null && finite, false);
        let got = self.c.set_states((!null).then_some(&x), n);
        self.check(call, &Self::name(Common::SetStates), e, got);
        if got == OK && judged {
            self.r.judged = true;
        }
    }

    fn read(&mut self, a: Array, r: &mut Bytes) {
        let (call, what) = C::array_call(a);
        let len = C::array_len(a);
        let n = length(r, len);
        let null = n > 0 && r.below(16) == 0;
        let mut out = vec![f64::NAN; n];
        // The nominals are fixed; the others are brought up to date by the model.
        let judged = a != Array::Nominals;
        let e = self.expect(call, n == len && !null, judged);
        let got = self.c.read(a, (!null).then_some(&mut out), n);
        self.check(call, what, e, got);
        if got == OK && !self.r.judged {
            assert!(out.iter().all(|x| x.is_finite()), "{what}: {out:?}");
        }
        if got == OK && a == Array::Nominals {
            assert!(out.iter().all(|&x| x > 0.0), "nominals {out:?}");
        }
    }

    /// Checks the answer of an FMU-state call against `expected` and moves the reference on.
    fn check_state(&mut self, what: &str, expected: i32, got: i32) {
        self.check(
            C::Clock::of(Common::FmuState),
            what,
            Expect::Is(expected),
            got,
        );
    }

    /// One FMU-state call: get (new or overwriting), set, free, serialize, deserialize
    /// (intact, damaged or foreign), pointers never handed out, NULL out-pointers.
    fn fmu_state(&mut self, r: &mut Bytes) {
        let names = C::STATE;
        let pick = |r: &mut Bytes, n: usize| (n > 0).then(|| r.below(n));
        match r.below(7) {
            0 => {
                // A new state, or one handed out before overwritten.
                let over = pick(r, self.states.len()).filter(|_| r.below(2) == 0);
                let mut p = over.map_or(std::ptr::null_mut(), |i| self.states[i].0);
                let got = self.c.get_state(&mut p);
                self.check_state(names.get, OK, got);
                match over {
                    Some(i) => {
                        assert_eq!(p, self.states[i].0, "overwritten in place");
                        self.states[i].1 = self.r;
                    }
                    None => self.states.push((p, self.r)),
                }
            }
            1 => {
                if let Some(i) = pick(r, self.states.len()) {
                    let (p, saved) = self.states[i];
                    let got = self.c.set_state(p);
                    self.check_state(names.set, OK, got);
                    self.r = Ref {
                        clock: saved.clock.restored(),
                        ..saved
                    };
                }
            }
            2 => {
                if let Some(i) = pick(r, self.states.len()) {
                    let mut p = self.states.swap_remove(i).0;
                    let got = self.c.free_state(&mut p);
                    self.check_state(names.free, OK, got);
                    assert!(p.is_null());
                }
            }
            3 => {
                if let Some(i) = pick(r, self.states.len()) {
                    let (p, saved) = self.states[i];
                    let b = self.c.serialize(p).expect(names.serialize);
                    self.blobs.push((b, saved));
                }
            }
            4 if r.below(8) == 0 => {
                // A state of another interface or version, intact: refused.
                let b = self.c.foreign(r);
                let (got, p) = self.c.deserialize(&b);
                assert!(p.is_null());
                self.check_state(names.deserialize, ERROR, got);
            }
            4 => {
                if let Some(i) = pick(r, self.blobs.len()) {
                    let (mut b, saved) = self.blobs[i].clone();
                    let damaged = r.below(3) == 0 && !b.is_empty();
                    if damaged {
                        let at = r.u16() as usize % b.len();
                        b[at] ^= 1 << r.below(8);
                    }
                    let (got, p) = self.c.deserialize(&b);
                    self.check_state(names.deserialize, if damaged { ERROR } else { OK }, got);
                    if got == OK {
                        self.states.push((p, saved));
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
                    0 => (self.c.set_state(foreign), names.set),
                    1 => (self.c.serialize(foreign).err().unwrap_or(OK), names.size),
                    _ => {
                        let mut p = foreign;
                        let got = self.c.free_state(&mut p);
                        if foreign.is_null() {
                            // Freeing a NULL state is harmless.
                            self.check_state(names.free, OK, got);
                            return;
                        }
                        (got, names.free)
                    }
                };
                self.check_state(what, ERROR, got);
            }
            _ => {
                // NULL out-pointers.
                let got = self.c.null_out_pointer(r.below(3));
                self.check_state(names.family, ERROR, got);
            }
        }
    }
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
fn judge(c: &impl Instance, now: &impl Debug, what: &str, expected: Expect, got: i32) {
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

/// Step sizes: plausible, tiny, zero, negative, not finite, huge.
const STEPS: [f64; 12] = [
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
const TIMES: [f64; 6] = [0.0, 1.5, -3.0, 100.0, f64::NAN, f64::INFINITY];
/// Log categories: the six that the FMU knows, then two it does not.
const CATEGORIES: [&str; 8] = [
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logCalls",
    "logAll",
    "logEvents",
    "",
];

/// Up to three log categories, and whether all of them are known.
fn categories(r: &mut Bytes) -> (Vec<CString>, bool) {
    let n = r.below(4);
    let cats: Vec<&str> = (0..n)
        .map(|_| CATEGORIES[r.below(CATEGORIES.len())])
        .collect();
    let known = cats.iter().all(|c| CATEGORIES[..6].contains(c));
    let c = cats.iter().map(|&s| CString::new(s).unwrap()).collect();
    (c, known)
}

/// An array length for a model's n: mostly n, sometimes another (0 among them).
fn length(r: &mut Bytes, n: usize) -> usize {
    match r.below(8) {
        0 => n + 1 + r.below(3),
        1 => n.saturating_sub(1),
        2 => 0,
        _ => n,
    }
}

/// A value reference: mostly one of the description's (of any type), sometimes any.
pub(crate) fn vr(r: &mut Bytes, d: &Description) -> u32 {
    match r.below(8) {
        0 => r.u32(),
        1 => r.u8() as u32,
        _ => d.vars[r.below(d.vars.len())].vr,
    }
}

/// Up to `max` value references ([`vr`]).
pub(crate) fn vrs(r: &mut Bytes, d: &Description, max: usize) -> Vec<u32> {
    let n = r.below(max + 1);
    (0..n).map(|_| vr(r, d)).collect()
}

/// A Real value for variable v (if known): plausible (judged = false), any finite, or not
/// finite.
fn real(r: &mut Bytes, v: Option<&Var>) -> (f64, bool) {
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

/// A [`real`] for each of the variables (None where unknown): the values, whether all are
/// finite, and whether the model judges any.
pub(crate) fn reals<'a>(
    r: &mut Bytes,
    vars: impl Iterator<Item = Option<&'a Var>>,
) -> (Vec<f64>, bool, bool) {
    let (mut finite, mut judged) = (true, false);
    let x = vars
        .map(|v| {
            let (x, j) = real(r, v);
            finite &= x.is_finite();
            judged |= j;
            x
        })
        .collect();
    (x, finite, judged)
}

/// n values of continuous states, any of them as [`real`] draws it, and whether the model
/// judges any.
fn values(r: &mut Bytes, n: usize) -> (Vec<f64>, bool) {
    let (x, _, judged) = reals(r, (0..n).map(|_| None));
    (x, judged)
}

/// An integer value for variable v (if known; `wide`: for an Int64 setter): any, an item of
/// its Enumeration, or a small one; with whether it is in the Enumeration's range and whether
/// the model judges it (another structure or road than the start's).
pub(crate) fn integer(r: &mut Bytes, v: Option<&Var>, wide: bool) -> (i64, bool, bool) {
    let x = match (r.below(4), v.map(|v| &v.ty)) {
        (0, _) | (_, None | Some(Ty::Integer)) => r.u32() as i32 as i64,
        (1, _) if wide => r.u32() as i64 * 3,
        (_, Some(Ty::Enumeration(items))) => items[r.below(items.len())] as i64,
        _ => r.u8() as i64,
    };
    let Some(v) = v else {
        return (x, true, false);
    };
    let in_range = match &v.ty {
        Ty::Enumeration(items) => i32::try_from(x).is_ok_and(|x| items.contains(&x)),
        _ => true,
    };
    (
        x,
        in_range,
        v.start.as_deref() != Some(x.to_string().as_str()),
    )
}

/// The derivative orders of n output or input derivatives (mostly 1, sometimes 2), and
/// whether all are 1.
pub(crate) fn orders(r: &mut Bytes, n: usize) -> (Vec<i32>, bool) {
    let order: Vec<i32> = (0..n).map(|_| 1 + (r.below(8) == 0) as i32).collect();
    let first = order.iter().all(|&o| o == 1);
    (order, first)
}

/// Whether v may be an unknown of a directional derivative: an output or calculated
/// parameter, in model exchange (`me`) also a state derivative.
pub(crate) fn unknown(v: &Var, me: bool) -> bool {
    matches!(v.causality.as_str(), "output" | "calculatedParameter")
        || (me && v.derivative.is_some())
}

/// Whether v may be a known of a directional derivative: an input, in Initialization Mode
/// (`init`) also a parameter, in model exchange (`me`) also a continuous state (`state`).
pub(crate) fn known(v: &Var, init: bool, me: bool, state: bool) -> bool {
    v.causality == "input" || (init && v.causality == "parameter") || (me && state)
}

/// Asserts that a read of Float64 values (by bits) gave finite ones: the values.
pub(crate) fn finite(what: &str, bits: &[u64]) -> Vec<f64> {
    let v: Vec<f64> = bits.iter().map(|&b| f64::from_bits(b)).collect();
    assert!(v.iter().all(|x| x.is_finite()), "{what}: {v:?}");
    v
}

/// An instance name and a GUID (instantiation token) from the input: mostly a valid name and
/// the right one, sometimes an empty name, NULL, invalid UTF-8, a wrong GUID or one of
/// `others`; with whether both are valid.
pub(crate) fn identity(
    r: &mut Bytes,
    guid: &str,
    others: &[&str],
) -> (Option<CString>, Option<CString>, bool) {
    let bad_utf8 = CString::new(vec![0xc3u8, 0x28]).unwrap();
    let mut wrong = guid.to_string();
    wrong.pop();
    let text = |s: &str| Some(CString::new(s).unwrap());
    let names = vec![
        text(&format!("i{}", r.u8())),
        text(""),
        None,
        Some(bad_utf8.clone()),
    ];
    let mut guids = vec![text(guid), text(&wrong), None, Some(bad_utf8)];
    guids.extend(others.iter().map(|&s| text(s)));
    // Mostly the first (valid) one, else any of the others.
    let mut pick = |mut v: Vec<Option<CString>>| {
        let i = if r.below(4) == 0 {
            1 + r.below(v.len() - 1)
        } else {
            0
        };
        v.swap_remove(i)
    };
    let (name, given) = (pick(names), pick(guids));
    let valid = name
        .as_ref()
        .is_some_and(|n| n.to_str().is_ok_and(|s| !s.is_empty()))
        && given.as_ref().is_some_and(|g| g.to_str() == Ok(guid));
    (name, given, valid)
}

/// Checks an instantiation's outcome against the validity of its arguments: an instance
/// exactly for valid ones; for others one message that names `function` where there is a
/// logger, else none.
pub(crate) fn instantiated<C>(
    got: Result<C, Box<Log>>,
    valid: bool,
    logger: bool,
    function: &str,
) -> Option<C> {
    match got {
        Ok(c) => {
            assert!(valid, "an instance for invalid arguments");
            Some(c)
        }
        Err(log) => {
            let log = log.lock().unwrap();
            assert!(!valid, "no instance for valid arguments: {log:?}");
            if logger {
                assert_eq!(log.len(), 1, "{log:?}");
                assert!(log[0].2.starts_with(&format!("{function}: ")), "{log:?}");
            } else {
                assert!(log.is_empty(), "{log:?}");
            }
            None
        }
    }
}

/// The FMI 2.0 calls of its own.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Own2 {
    /// fmi2EnterInitializationMode.
    Enter,
    Get,
    Set,
    /// Output, input and directional derivatives.
    Derivatives,
    /// The status queries.
    Status,
    /// fmi2CancelStep.
    Cancel,
    /// fmi2NewDiscreteStates.
    NewDiscrete,
}

/// The FMI 2.0 calls, by the byte that picks them (co-simulation picks from the first 18).
#[rustfmt::skip]
const OPS2: [Op<Own2>; 24] = {
    use Op::*;
    use Own2::*;
    [
        // 0-8
        Start, Own(Enter), ExitInit, Step, Step, Own(Get), Own(Set), Own(Set), Own(Derivatives),
        // 9-16
        Own(Status), FmuState, FmuState, Terminate, Reset, Logging, Own(Cancel), Free,
        // 17-23: model exchange picks its own calls more often.
        Exchange, Exchange, Exchange, Exchange, Exchange, Exchange, Exchange,
    ]
};

/// The FMI 2.0 model-exchange calls, by the byte that picks them.
#[rustfmt::skip]
const EXCHANGE2: [Op<Own2>; 10] = {
    use Op::*;
    [
        // 0-6
        EnterEvent, Own(Own2::NewDiscrete), EnterContinuous, CompletedStep, SetTime, SetTime,
        SetStates,
        // 7-9
        Read(&[Array::States]), Read(&[Array::Indicators]),
        Read(&[Array::Nominals, Array::Derivatives]),
    ]
};

impl<M: Fmu> Version for Component<M> {
    type Clock = Clock;
    type Own = Own2;
    const EXCHANGE: &'static [Op<Own2>] = &EXCHANGE2;
    const START: &'static str = "fmi2SetupExperiment";

    fn ops(k: Kind) -> &'static [Op<Own2>] {
        match k {
            Kind::CoSimulation => &OPS2[..18],
            Kind::ModelExchange => &OPS2,
        }
    }

    fn open(kind: Kind, r: &mut Bytes) -> Option<Live<Self>> {
        match r.below(4) {
            0 => {
                null_instance::<M>(r);
                None
            }
            _ => instantiate::<M>(kind, r).map(|c| Live::new(c, false)),
        }
    }

    fn own(l: &mut Live<Self>, op: Own2, r: &mut Bytes) {
        match op {
            Own2::Enter => l.plain(
                Call::EnterInit,
                "fmi2EnterInitializationMode",
                false,
                Component::enter,
            ),
            Own2::Get => l.get(r),
            Own2::Set => l.set(r),
            Own2::Derivatives => l.derivatives(r),
            Own2::Status => l.status(r),
            Own2::Cancel => {
                let got = unsafe { f::cancel_step::<M>(l.c.c) };
                l.check(Call::DoStep, "fmi2CancelStep", Expect::Is(ERROR), got);
            }
            Own2::NewDiscrete => {
                let null = r.below(16) == 0;
                let mut info = crate::host::EventInfo::default();
                let e = l.expect(Call::NewDiscrete, !null, true);
                let got = l.c.new_discrete((!null).then_some(&mut info));
                l.check(Call::NewDiscrete, "fmi2NewDiscreteStates", e, got);
                l.tick(Call::NewDiscrete, got, 0.0);
                if got == OK {
                    assert_eq!(
                        (info.new_discrete_states_needed, info.terminate_simulation),
                        (0, 0),
                        "one event update settles the model"
                    );
                }
            }
        }
    }

    fn start(&self, _: &mut Bytes, start: f64, stop: Option<f64>) -> i32 {
        self.setup(start, stop)
    }

    fn do_step(l: &Live<Self>, cp: f64, h: f64, _: bool) -> (i32, f64, bool) {
        (l.c.do_step(cp, h), cp + h, false)
    }

    fn array_call(a: Array) -> (Call, &'static str) {
        (a.call(), a.name())
    }

    /// A state of the other interface (of a fresh instance: the same for every input).
    fn foreign(&self, _: &mut Bytes) -> Vec<u8> {
        let other = match self.kind {
            Kind::CoSimulation => Kind::ModelExchange,
            Kind::ModelExchange => Kind::CoSimulation,
        };
        Component::<M>::new("foreign", other).saved()
    }
}

impl<M: Fmu> Live<Component<M>> {
    /// A value-reference list of up to 4 and whether every one is of `slot` and passes
    /// `ok`.
    fn slot_vrs(&self, r: &mut Bytes, ok: impl Fn(&Var) -> bool, slot: usize) -> (Vec<u32>, bool) {
        let d = M::description();
        let vrs = vrs(r, d, 4);
        let valid = vrs.iter().all(|&v| d.lookup(slot, v).is_some_and(&ok));
        (vrs, valid)
    }

    fn get(&mut self, r: &mut Bytes) {
        let slot = r.below(3);
        let (vrs, valid) = self.slot_vrs(r, |_| true, slot);
        let null = r.below(16) == 0 && !vrs.is_empty();
        let e = if null {
            Expect::Is(ERROR)
        } else {
            self.expect(Call::Get, valid, !vrs.is_empty())
        };
        let mut out = vec![0u64; vrs.len()];
        let p = if null { std::ptr::null() } else { vrs.as_ptr() };
        let (c, n, o) = (self.c.c, vrs.len(), out.as_mut_ptr());
        let (got, what) = unsafe {
            match slot {
                0 => (f::get_real::<M>(c, p, n, o.cast()), "fmi2GetReal"),
                1 => (f::get_integer::<M>(c, p, n, o.cast()), "fmi2GetInteger"),
                _ => (f::get_boolean::<M>(c, p, n, o.cast()), "fmi2GetBoolean"),
            }
        };
        self.check(Call::Get, what, e, got);
        if got == OK && slot == 0 && !self.r.judged {
            finite(what, &out);
        }
    }

    fn set(&mut self, r: &mut Bytes) {
        let d = M::description();
        let s = self.r.s;
        let slot = r.below(3);
        let (vrs, known) = self.slot_vrs(r, |v| v.settable_in(s), slot);
        let mut judged = false;
        let (got, what, valid) = match slot {
            0 => {
                let (v, finite, j) = reals(r, vrs.iter().map(|&x| d.lookup(0, x)));
                judged = j;
                (self.c.set_real(&vrs, &v), "fmi2SetReal", finite)
            }
            1 => {
                let mut in_range = true;
                let v: Vec<i32> = vrs
                    .iter()
                    .map(|&x| {
                        let (v, ok, j) = integer(r, d.lookup(1, x), false);
                        in_range &= ok;
                        judged |= j;
                        v as i32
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
        let init = self.r.s == S::Init;
        let c = self.c.c;
        match r.below(3) {
            0 => {
                let (vrs, valid) = self.slot_vrs(r, |v| v.causality == "output", 0);
                let (order, first) = orders(r, vrs.len());
                // The model's outputs are brought up to date even for an empty list.
                let e = self.expect(Call::GetOutputDerivatives, valid && first, true);
                let mut out = vec![0.0; vrs.len()];
                let (v, n, o) = (vrs.as_ptr(), vrs.len(), order.as_ptr());
                let got =
                    unsafe { f::get_real_output_derivatives::<M>(c, v, n, o, out.as_mut_ptr()) };
                let what = "fmi2GetRealOutputDerivatives";
                self.check(Call::GetOutputDerivatives, what, e, got);
            }
            1 => {
                let (vrs, valid) = self.slot_vrs(r, |v| v.takes_input_derivative(), 0);
                let (order, first) = orders(r, vrs.len());
                let (dv, finite, _) = reals(r, vrs.iter().map(|_| None));
                let e = self.expect(Call::SetInputDerivatives, valid && first && finite, false);
                let (v, n, o) = (vrs.as_ptr(), vrs.len(), order.as_ptr());
                let got = unsafe { f::set_real_input_derivatives::<M>(c, v, n, o, dv.as_ptr()) };
                let what = "fmi2SetRealInputDerivatives";
                self.check(Call::SetInputDerivatives, what, e, got);
            }
            _ => {
                // In model exchange the state derivatives are unknowns too, and the
                // continuous states knowns.
                let me = self.c.kind == Kind::ModelExchange;
                let states = M::description().states();
                let is_state = |v: &Var| states.iter().any(|s| s.vr == v.vr);
                let (unknowns, u_ok) = self.slot_vrs(r, |v| unknown(v, me), 0);
                let (knowns, k_ok) = self.slot_vrs(r, |v| known(v, init, me, is_state(v)), 0);
                let (dv, finite, _) = reals(r, knowns.iter().map(|_| None));
                let e = self.expect(Call::Get, u_ok && k_ok && finite, true);
                let mut out = vec![0.0; unknowns.len()];
                let (u, nu) = (unknowns.as_ptr(), unknowns.len());
                let (k, nk) = (knowns.as_ptr(), knowns.len());
                let (dv, o) = (dv.as_ptr(), out.as_mut_ptr());
                let got = unsafe { f::get_directional_derivative::<M>(c, u, nu, k, nk, dv, o) };
                self.check(Call::Get, "fmi2GetDirectionalDerivative", e, got);
            }
        }
    }

    fn status(&mut self, r: &mut Bytes) {
        let kind = r.below(5) as i32;
        let allowed = self.allows(Call::Status);
        let c = self.c.c;
        let (got, query, what) = unsafe {
            match r.below(5) {
                0 => {
                    let mut v = f64::NAN;
                    let got = f::get_real_status::<M>(c, kind, &mut v);
                    if got == OK {
                        let t = self.r.clock.t;
                        assert_eq!(v.to_bits(), t.to_bits(), "last successful time");
                    }
                    (got, Query::Real, "fmi2GetRealStatus")
                }
                1 => {
                    let mut v = 7;
                    let got = f::get_boolean_status::<M>(c, kind, &mut v);
                    if got == OK {
                        assert_eq!(v, 0, "fmi2Terminated");
                    }
                    (got, Query::Boolean, "fmi2GetBooleanStatus")
                }
                2 => (
                    f::get_integer_status::<M>(c, kind, &mut 0),
                    Query::Integer,
                    "fmi2GetIntegerStatus",
                ),
                3 => (
                    f::get_string_status::<M>(c, kind, &mut std::ptr::null()),
                    Query::String,
                    "fmi2GetStringStatus",
                ),
                _ => (
                    f::get_status::<M>(c, kind, &mut 0),
                    Query::Status,
                    "fmi2GetStatus",
                ),
            }
        };
        let e = Expect::Is(if allowed { query.answer(kind) } else { ERROR });
        self.check(Call::Status, what, e, got);
    }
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
    let (name, guid, identity) = identity(r, &M::description().guid, &[]);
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
    let logger = callbacks == Callback::Logger;
    let got = Component::<M>::instantiate(&Args {
        name: name.as_deref(),
        fmu_type,
        guid: guid.as_deref(),
        resources,
        callbacks,
        logging,
    });
    let valid = identity && matches!(fmu_type, 0 | 1) && logger;
    instantiated(got, valid, logger, "fmi2Instantiate")
}
