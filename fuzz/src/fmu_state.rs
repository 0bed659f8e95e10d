//! fmi2DeSerializeFMUstate then fmi2SetFMUstate on damaged and crafted buffers.
//!
//! Input (after the mode byte, which picks the model and the interface): flags, a scenario,
//! then edits. The scenario drives an instance into one of the machine states: in
//! co-simulation instantiated with parameters set, initialising, stepping, after many steps,
//! terminated, after an fmi2Error, with another structural variant; in model exchange
//! instantiated, initialising, in Event Mode after initialisation, in Continuous-Time Mode
//! after many integrator steps, terminated, after an fmi2Error, and in Event Mode at an input
//! step of another structural variant. Its serialized state is the intact buffer. The edits damage a copy (truncate,
//! flip, overwrite a float, insert, delete), or, with flag 4, the rest of the input is the
//! buffer itself. With flag 2 the checksum is made right again (FNV-1a, written here from its
//! definition), so that the fuzzer also reaches the payload's checks. With flag 8 the buffer
//! edited is the FMI 3.0 state of the same scenario (framed with the instantiation token),
//! which must be refused when intact.
//!
//! The FMI 3.0 run (mode bit 2) is in `fmu_state3.rs`.
//!
//! Properties: never a crash or leak; a refused buffer returns fmi2Error and no state, names
//! the function, and leaves every variable as it was, and the instance continues exactly as
//! the original after restoring its saved state; an accepted intact buffer continues bit for
//! bit as the original instance that was never saved and restored; any accepted buffer is
//! complete: its state serialized again and restored in a third instance continues the same.

use crate::fmi2::Component;
use crate::fsm::{Call, Clock, Kind, Ty, S};
use crate::host::{ERROR, OK};
use crate::instance::{Common, Instance, Integrator, Reference, StepCall};
use crate::{Bytes, Fmu, Harness};
use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::ffi::c_void;

/// The target.
pub struct Target;

/// Number of scenarios.
pub const SCENARIOS: u8 = 7;

/// A scenario's original: its serialized state, machine state and time, what it shows, how it
/// continues, and an instance that holds it as a saved FMU state (kept across inputs, so that
/// an input costs a restore instead of an initialisation).
struct Original<C> {
    good: Vec<u8>,
    state: S,
    time: f64,
    vars: Vec<u64>,
    continuation: Vec<u64>,
    a: C,
    saved: *mut c_void,
}

/// What the target does in each FMI version's own calls (this file for FMI 2.0,
/// `fmu_state3.rs` for FMI 3.0); the originals and the properties are the same for both.
pub(crate) trait Scenario: Instance {
    /// The message for the other version's intact state accepted.
    const OTHER_ACCEPTED: &'static str;
    /// The interface of an input of interface `kind` and scenario byte k.
    fn iface_of(kind: Kind, k: u8) -> Self::Iface;
    /// The other version's intact state of scenario k (for flag 8).
    fn other_good(kind: Kind, k: u8) -> Vec<u8>;
    /// Into Initialization Mode from time `start` (without a stop time).
    fn initialise(&self, start: f64);
    /// Drives a fresh instance through scenario k (from 2 on: see [`scenario`]); returns the
    /// machine state it ends in.
    fn drive(&self, k: u8) -> S;
    /// What the instance does next from machine state s at time t, with every status and
    /// output, bit for bit.
    fn continuation(&self, s: S, t: f64) -> Vec<u64>;
    /// The variables alone (empty where s allows no reads): the reads that both s and the
    /// state a refusal leaves the instance in allow, so that the two can be compared.
    fn vars(&self, s: S) -> Vec<u64>;
    /// The machine state and time of a serialized state that the FMU accepted.
    fn machine_state(bytes: &[u8]) -> (S, f64);
}

impl<M: Fmu> Scenario for Component<M> {
    const OTHER_ACCEPTED: &'static str = "an FMI 3.0 state accepted by an FMI 2.0 instance";
    fn iface_of(kind: Kind, _: u8) -> Kind {
        kind
    }
    fn other_good(kind: Kind, k: u8) -> Vec<u8> {
        good::<crate::fmi3::Component<M>>(kind, k)
    }
    fn initialise(&self, start: f64) {
        assert_eq!(self.setup(start, None), OK);
        assert_eq!(self.enter(), OK);
    }
    fn drive(&self, k: u8) -> S {
        drive(self, k)
    }
    fn continuation(&self, s: S, t: f64) -> Vec<u64> {
        continuation(self, s, t)
    }
    fn vars(&self, s: S) -> Vec<u64> {
        vars(self, s).unwrap_or_default()
    }
    fn machine_state(bytes: &[u8]) -> (S, f64) {
        machine_state(bytes)
    }
}

/// Setup and Initialization Mode from t = 0 (with a stop time, if given).
fn init<M: Fmu>(c: &Component<M>, stop: Option<f64>) {
    assert_eq!(c.setup(0.0, stop), OK);
    assert_eq!(c.enter(), OK);
}

/// Drives a fresh instance through scenario k; returns the machine state it ends in. The
/// first two scenarios (before initialisation ends) are the same for both versions and
/// interfaces; the version drives the others ([`Scenario::drive`]).
fn scenario<C: Scenario>(c: &C, k: u8) -> S {
    match k % SCENARIOS {
        0 => {
            set_parameters(c);
            S::Instantiated
        }
        1 => {
            c.initialise(0.5);
            set_parameters(c);
            S::Init
        }
        _ => c.drive(k),
    }
}

/// Scenario k from 2 on.
fn drive<M: Fmu>(c: &Component<M>, k: u8) -> S {
    if c.kind == Kind::ModelExchange {
        return drive_exchange(c, k);
    }
    let steps = |c: &Component<M>, n: usize| {
        for k in 0..n {
            assert_eq!(c.drive_inputs(k), OK);
            assert_eq!(c.do_step(k as f64 * 0.01, 0.01), OK, "{}", c.last_message());
        }
    };
    match k % SCENARIOS {
        2 => {
            init(c, None);
            assert_eq!(c.exit(), OK);
            steps(c, 1);
            S::Step
        }
        3 => {
            init(c, None);
            set_parameters(c);
            assert_eq!(c.exit(), OK, "{}", c.last_message());
            steps(c, 37);
            S::Step
        }
        4 => {
            init(c, None);
            assert_eq!(c.exit(), OK);
            steps(c, 5);
            assert_eq!(c.terminate(), OK);
            S::Terminated
        }
        5 => {
            init(c, None);
            assert_eq!(c.exit(), OK);
            steps(c, 3);
            // A gap: fmi2Error, the machine in the Error state.
            assert_eq!(c.do_step(1.0, 0.01), ERROR);
            S::Error
        }
        _ => {
            init(c, Some(10.0));
            last_items(c);
            assert_eq!(c.exit(), OK, "{}", c.last_message());
            steps(c, 12);
            S::Step
        }
    }
}

/// Sets every Real parameter a quarter above its start value (0.01 for a start of 0).
pub(crate) fn set_parameters<C: Instance>(c: &C) {
    for v in C::description()
        .vars
        .iter()
        .filter(|v| v.causality == "parameter")
    {
        if v.ty == Ty::Real {
            let start: f64 = v.start.as_deref().unwrap_or("0").parse().unwrap();
            let x = if start == 0.0 { 0.01 } else { start * 1.25 };
            assert_eq!(c.set_floats(&[v.vr], &[x]), OK, "{}", v.name);
        }
    }
}

/// Every enumeration parameter at its last item: the other structural variants.
pub(crate) fn last_items<C: Instance>(c: &C) {
    for v in &C::description().vars {
        if let (Ty::Enumeration(items), "parameter") = (&v.ty, v.causality.as_str()) {
            let last = *items.last().unwrap() as i64;
            assert_eq!(c.set_item(v.vr, last), OK, "{}", v.name);
        }
    }
}

/// Scenario k of a model-exchange instance.
fn drive_exchange<M: Fmu>(c: &Component<M>, k: u8) -> S {
    // Out of initialisation through the event iteration into Continuous-Time Mode.
    let start = |c: &Component<M>| {
        assert_eq!(c.exit(), OK, "{}", c.last_message());
        assert_eq!(c.new_discrete(Some(&mut Default::default())), OK);
        assert_eq!(c.enter_continuous(), OK);
    };
    let steps = |c: &Component<M>, n: usize| {
        for k in 0..n {
            let st = c.integrate(k, (k + 1) as f64 * 0.01);
            assert!(st.iter().all(|&s| s == OK), "{st:?}: {}", c.last_message());
        }
    };
    match k % SCENARIOS {
        2 => {
            init(c, None);
            assert_eq!(c.exit(), OK);
            S::Event
        }
        3 => {
            init(c, None);
            set_parameters(c);
            start(c);
            steps(c, 37);
            S::Continuous
        }
        4 => {
            init(c, None);
            start(c);
            steps(c, 5);
            assert_eq!(c.terminate(), OK);
            S::Terminated
        }
        5 => {
            init(c, None);
            start(c);
            steps(c, 3);
            // Time going back: fmi2Error, the machine in the Error state.
            assert_eq!(c.set_time(0.0), ERROR);
            S::Error
        }
        _ => {
            init(c, Some(10.0));
            last_items(c);
            start(c);
            steps(c, 12);
            // An input step at an event.
            assert_eq!(c.enter_event(), OK);
            assert_eq!(c.drive_inputs(1000), OK);
            S::Event
        }
    }
}

/// What the instance does next from machine state s at time t: reads, input sets and steps
/// (co-simulation) or the event iteration and integrator steps (model exchange), with every
/// status, bit for bit.
fn continuation<M: Fmu>(c: &Component<M>, s: S, t: f64) -> Vec<u64> {
    if c.kind == Kind::ModelExchange {
        return continuation_exchange(c, s, t);
    }
    continuation_cs(c, s)
}

/// [`continuation`] in model exchange: out of initialisation, through the event iteration,
/// then four integrator steps of 10 ms from t, whatever the state allows.
fn continuation_exchange<M: Fmu>(c: &Component<M>, s: S, t: f64) -> Vec<u64> {
    let mut tr = Trail::<Clock>::start(c, s, c.observe(s));
    if tr.s == S::Event {
        let mut e = Default::default();
        tr.push(Call::NewDiscrete, c.new_discrete(Some(&mut e)));
        tr.out.push(e.values_changed as u64);
        tr.push(Call::EnterContinuous, c.enter_continuous());
    }
    for n in 0..4 {
        // Each call of the step, as far as the state allows (the others are refused).
        let t = t + (n + 1) as f64 * 0.01;
        c.euler_step(Some(100 + n), t, |call, st| tr.step(call, st));
        tr.out.extend(c.observe(tr.s));
    }
    tr.out
}

/// A continuation's record: every status and output, and the machine state that the statuses
/// lead to in the version's reference (K, its clock).
pub(crate) struct Trail<K: Reference> {
    pub out: Vec<u64>,
    pub s: S,
    iface: K::Iface,
}

impl<K: Reference> Trail<K> {
    /// The continuation of instance c from machine state s, after what it shows (`shown`):
    /// out of initialisation first.
    pub fn start<C: Instance<Iface = K::Iface>>(c: &C, s: S, shown: Vec<u64>) -> Self {
        let mut tr = Trail {
            out: shown,
            s,
            iface: c.iface(),
        };
        if s == S::Init {
            tr.push(K::of(Common::ExitInit), c.exit());
        }
        tr
    }

    /// A call's status, and the machine state after it.
    pub fn push(&mut self, call: K::Call, st: i32) {
        self.out.push(st as u64);
        self.s = K::state_after(self.s, self.iface, call, st);
    }

    /// A call of an integrator's step ([`Integrator::euler_step`]).
    pub fn step(&mut self, call: StepCall, st: i32) {
        self.push(K::of(call.common()), st)
    }
}

/// [`continuation`] in co-simulation.
fn continuation_cs<M: Fmu>(c: &Component<M>, mut s: S) -> Vec<u64> {
    let k = Kind::CoSimulation;
    let mut out = c.observe(s);
    for n in 0..4 {
        if s.allows(k, Call::Set) {
            let st = c.drive_inputs(100 + n);
            out.push(st as u64);
            s = s.after(k, Call::Set, st);
        }
        let t = if s.allows(k, Call::Status) {
            c.real_status(2).1
        } else {
            0.0
        };
        let st = c.do_step(t, 0.01);
        out.push(st as u64);
        s = s.after(k, Call::DoStep, st);
        out.extend(c.observe(s));
    }
    out
}

/// The variables alone, where the state allows reads: those reads (and in model exchange
/// the arrays) that both s and the Error state allow, so that a refusal, which leaves the
/// instance in the Error state, can be compared with the state before it.
fn vars<M: Fmu>(c: &Component<M>, s: S) -> Option<Vec<u64>> {
    s.allows(c.kind, Call::Get)
        .then(|| c.observe_where(|call| s.allows(c.kind, call) && S::Error.allows(c.kind, call)))
}

/// Runs `f` on scenario k's original of interface `iface`, made on first use.
fn with_original<C: Scenario, R>(iface: C::Iface, k: u8, f: impl FnOnce(&Original<C>) -> R) -> R {
    // The originals made so far, by version and model, scenario and interface.
    type Cache = RefCell<Vec<(TypeId, u8, Box<dyn Any>)>>;
    thread_local! {
        static CACHE: Cache = const { RefCell::new(Vec::new()) };
    }
    let k = k % SCENARIOS;
    let id = TypeId::of::<C>();
    CACHE.with(|cache| {
        let mut cache = cache.borrow_mut();
        let i = match cache.iter().position(|e| {
            e.0 == id
                && e.1 == k
                && e.2
                    .downcast_ref::<Original<C>>()
                    .is_some_and(|o| o.a.iface() == iface)
        }) {
            Some(i) => i,
            None => {
                cache.push((id, k, Box::new(make_original::<C>(iface, k))));
                cache.len() - 1
            }
        };
        f(cache[i].2.downcast_ref().unwrap())
    })
}

fn make_original<C: Scenario>(iface: C::Iface, k: u8) -> Original<C> {
    let a = C::make("original", iface);
    let state = scenario(&a, k);
    let mut saved = std::ptr::null_mut();
    assert_eq!(a.get_state(&mut saved), OK);
    let good = a.serialize(saved).unwrap();
    let (s, time) = C::machine_state(&good);
    assert_eq!(s, state, "the machine state of the serialized state");
    let vars = a.vars(state);
    // The original continues without ever being saved or restored.
    let reference = a.continuation(state, time);
    // The saved state (which keeps the discretisations the scenario computed, so that an input
    // costs no matrix exponential) continues the same.
    assert_eq!(a.set_state(saved), OK);
    assert_eq!(a.continuation(state, time), reference);
    Original {
        good,
        state,
        time,
        vars,
        continuation: reference,
        a,
        saved,
    }
}

/// FNV-1a 64 (the state format's checksum), from its definition.
fn fnv1a64(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The buffer an input describes.
pub(crate) fn buffer(good: &[u8], flags: u8, r: &mut Bytes) -> Vec<u8> {
    let mut b = if flags & 4 != 0 {
        r.rest().to_vec()
    } else {
        let mut b = good.to_vec();
        for _ in 0..16 {
            if r.is_empty() {
                break;
            }
            let op = r.below(6);
            let at = r.u16() as usize;
            match op {
                0 => b.truncate(at % (b.len() + 1)),
                1 if !b.is_empty() => {
                    let i = at % b.len();
                    b[i] ^= r.u8();
                }
                2 if b.len() >= 8 => {
                    let i = at % (b.len() - 7);
                    b[i..i + 8].copy_from_slice(&r.f64().to_le_bytes());
                }
                3 => {
                    let i = at % (b.len() + 1);
                    b.insert(i, r.u8());
                }
                4 if !b.is_empty() => {
                    b.remove(at % b.len());
                }
                _ if !b.is_empty() => {
                    let i = at % b.len();
                    b[i] = r.u8();
                }
                _ => {}
            }
        }
        b
    };
    if flags & 2 != 0 && b.len() >= 8 {
        let n = b.len() - 8;
        let sum = fnv1a64(&b[..n]);
        b[n..].copy_from_slice(&sum.to_le_bytes());
    }
    b
}

/// The intact state of scenario k (for the other version's flag 8).
pub(crate) fn good<C: Scenario>(kind: Kind, k: u8) -> Vec<u8> {
    with_original::<C, _>(C::iface_of(kind, k), k, |o| o.good.clone())
}

/// One input in version C: flags, a scenario, then the buffer's edits.
pub(crate) fn run<C: Scenario>(kind: Kind, data: &[u8]) {
    let mut r = Bytes(data);
    let flags = r.u8();
    let k = r.u8();
    let other = (flags & 8 != 0).then(|| C::other_good(kind, k));
    with_original::<C, _>(C::iface_of(kind, k), k, |o| {
        let base = other.as_deref().unwrap_or(&o.good);
        let buf = buffer(base, flags, &mut r);
        let refused = check(o, &buf);
        if other.as_deref() == Some(&buf[..]) {
            assert!(refused, "{}", C::OTHER_ACCEPTED);
        }
    })
}

impl Harness for Target {
    fn run<M: Fmu>(kind: Kind, data: &[u8]) {
        run::<Component<M>>(kind, data)
    }

    fn run3<M: Fmu>(kind: Kind, data: &[u8]) {
        run::<crate::fmi3::Component<M>>(kind, data)
    }
}

/// The properties for one buffer; whether it was refused.
fn check<C: Scenario>(o: &Original<C>, buf: &[u8]) -> bool {
    let a = &o.a;
    a.log().lock().unwrap().clear();
    assert_eq!(a.set_state(o.saved), OK);
    assert_eq!(a.vars(o.state), o.vars);

    let (st, mut s) = a.deserialize(buf);
    if st != OK {
        assert_eq!(st, ERROR);
        assert!(s.is_null(), "a state was handed out for a refused buffer");
        a.assert_refusal_logged(C::STATE.deserialize, st);
        // Every variable as before (the reads that both its state and a refusal's allow).
        assert_eq!(a.vars(o.state), o.vars);
        // The standard's way on: restore the saved state; it continues as the original.
        assert_eq!(a.set_state(o.saved), OK);
        assert_eq!(a.continuation(o.state, o.time), o.continuation);
        true
    } else {
        assert!(!s.is_null());
        assert_eq!(a.set_state(s), OK);
        // The machine state is the buffer's: read it back from a fresh serialization.
        let mut p = std::ptr::null_mut();
        assert_eq!(a.get_state(&mut p), OK);
        let again = a.serialize(p).unwrap();
        assert_eq!(a.free_state(&mut p), OK);
        let (state, time) = C::machine_state(&again);
        let ours = a.continuation(state, time);
        if buf == o.good {
            assert_eq!(
                ours, o.continuation,
                "the intact state continues differently"
            );
        }
        // Complete: the state serialized again continues the same in another instance.
        let c = C::make("c", a.iface());
        let (st, q) = c.deserialize(&again);
        assert_eq!(st, OK, "{}", c.last_message());
        assert_eq!(c.set_state(q), OK);
        assert_eq!(
            c.continuation(state, time),
            ours,
            "a restored state is incomplete"
        );
        assert_eq!(a.free_state(&mut s), OK);
        false
    }
}

/// The machine state and time of a serialized state that the FMU accepted: the frame's
/// payload starts with the state's bit, the interface and the time (see the FMU's state
/// format).
pub(crate) fn machine_state(bytes: &[u8]) -> (S, f64) {
    // The frame: magic (8), version (8), model identifier and GUID (each u64 length + bytes),
    // payload length (8), then the payload.
    let mut at = 16;
    for _ in 0..2 {
        let n = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        at += 8 + n;
    }
    let s = match bytes[at + 8] {
        1 => S::Instantiated,
        2 => S::Init,
        4 => S::Step,
        8 => S::Terminated,
        16 => S::Error,
        64 => S::Event,
        128 => S::Continuous,
        b => panic!("accepted a state with machine state {b}"),
    };
    let time = f64::from_le_bytes(bytes[at + 10..at + 18].try_into().unwrap());
    (s, time)
}
