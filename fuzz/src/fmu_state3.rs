//! The FMI 3.0 run of the fmu_state target: fmi3DeserializeFMUState then fmi3SetFMUState on
//! damaged and crafted buffers, with the same input and properties as FMI 2.0's (see
//! `fmu_state.rs`), on states framed with the instantiation token.
//!
//! The scenario byte also picks, in co-simulation, whether the instance uses Event Mode (with
//! early return allowed): bit 0 of the byte divided by the number of scenarios. The scenarios
//! are FMI 2.0's, driven by FMI 3.0 calls; with Event Mode the instance leaves initialisation
//! in Event Mode (scenario 2), goes through fmi3UpdateDiscreteStates and fmi3EnterStepMode
//! before stepping, and scenario 6 ends in Event Mode at an input step. A refused call ends in
//! Terminated (FMI 3.0 has no Error state), so the reads compared after a refusal are those
//! Terminated allows.
//!
//! With flag 8 the buffer edited is the FMI 2.0 state of the same scenario, which an FMI 3.0
//! instance must refuse when intact (and the FMI 2.0 run takes the FMI 3.0 one the same way).

use crate::fmi3::Component;
use crate::fmu_state::{last_items, set_parameters, Scenario, Trail, SCENARIOS};
use crate::fsm::{Call3, Clock3, Iface, Kind, S};
use crate::host3::{ERROR, OK};
use crate::instance::{Instance, Integrator};
use crate::Fmu;

impl<M: Fmu> Scenario for Component<M> {
    const OTHER_ACCEPTED: &'static str = "an FMI 2.0 state accepted by an FMI 3.0 instance";
    fn iface_of(kind: Kind, k: u8) -> Iface {
        iface_of(kind, k)
    }
    fn other_good(kind: Kind, k: u8) -> Vec<u8> {
        crate::fmu_state::good::<crate::fmi2::Component<M>>(kind, k)
    }
    fn initialise(&self, start: f64) {
        assert_eq!(self.enter(start, None), OK);
    }
    fn drive(&self, k: u8) -> S {
        drive(self, k)
    }
    fn continuation(&self, s: S, t: f64) -> Vec<u64> {
        continuation(self, s, t)
    }
    fn vars(&self, s: S) -> Vec<u64> {
        vars(self, s)
    }
    fn machine_state(bytes: &[u8]) -> (S, f64) {
        machine_state(bytes)
    }
}

/// The FMI 3.0 interface of an input: model exchange, or co-simulation with Event Mode as the
/// scenario byte says.
pub fn iface_of(kind: Kind, k: u8) -> Iface {
    match kind {
        Kind::ModelExchange => Iface::ModelExchange,
        Kind::CoSimulation => Iface::CoSimulation {
            event_mode: (k / SCENARIOS) & 1 == 1,
        },
    }
}

/// Scenario k from 2 on; returns the machine state it ends in. The scenarios are the same in
/// both interfaces, with steps of 10 ms of each: fmi3DoStep, or the integrator's calls.
fn drive<M: Fmu>(c: &Component<M>, k: u8) -> S {
    // The scenarios step on a fixed grid, which an early return at a contact switch (Event
    // Mode allows them; contact = unilateral is the rover's default) would leave: there the
    // wheels are bilateral.
    if c.iface == (Iface::CoSimulation { event_mode: true }) {
        let d = <Component<M> as Instance>::description();
        if let Some(v) = d.vars.iter().find(|v| v.name == "contact") {
            assert_eq!(c.set_item(v.vr, 1), OK, "{}", c.last_message());
        }
    }
    let exchange = c.iface == Iface::ModelExchange;
    // Whether initialisation ends in Event Mode.
    let events = exchange || c.iface == Iface::CoSimulation { event_mode: true };
    let running = if exchange { S::Continuous } else { S::Step };
    // Out of initialisation (through the event iteration where Event Mode is used) into
    // Continuous-Time or Step Mode.
    let start = |c: &Component<M>| {
        assert_eq!(c.exit(), OK, "{}", c.last_message());
        if events {
            assert_eq!(c.update(false).0, OK);
            if exchange {
                assert_eq!(c.enter_continuous(), OK);
            } else {
                assert_eq!(c.enter_step(), OK);
            }
        }
    };
    let steps = |c: &Component<M>, n: usize| {
        for k in 0..n {
            if exchange {
                let st = c.integrate(k, (k + 1) as f64 * 0.01);
                assert!(st.iter().all(|&s| s == OK), "{st:?}: {}", c.last_message());
            } else {
                assert_eq!(c.drive_inputs(k), OK);
                let t = k as f64 * 0.01;
                let (st, ev, _, early, _) = c.do_step(t, 0.01, false);
                assert_eq!((st, ev, early), (OK, 0, 0), "{}", c.last_message());
            }
        }
    };
    match k % SCENARIOS {
        2 if events => {
            assert_eq!(c.enter(0.0, None), OK);
            assert_eq!(c.exit(), OK);
            S::Event
        }
        2 => {
            assert_eq!(c.enter(0.0, None), OK);
            start(c);
            steps(c, 1);
            S::Step
        }
        3 => {
            assert_eq!(c.enter(0.0, None), OK);
            set_parameters(c);
            start(c);
            steps(c, 37);
            running
        }
        4 => {
            assert_eq!(c.enter(0.0, None), OK);
            start(c);
            steps(c, 5);
            assert_eq!(c.terminate(), OK);
            S::Terminated
        }
        5 => {
            assert_eq!(c.enter(0.0, None), OK);
            start(c);
            steps(c, 3);
            // fmi3Error, the machine in Terminated: in model exchange time going back past
            // the second last completed step, in co-simulation a gap.
            let st = if exchange {
                c.set_time(0.0)
            } else {
                c.do_step(1.0, 0.01, false).0
            };
            assert_eq!(st, ERROR);
            S::Terminated
        }
        _ => {
            assert_eq!(c.enter(0.0, Some(10.0)), OK);
            last_items(c);
            start(c);
            steps(c, 12);
            if events {
                // An input step at an event.
                assert_eq!(c.enter_event(), OK);
                assert_eq!(c.drive_inputs(1000), OK);
                return S::Event;
            }
            S::Step
        }
    }
}

/// What the instance does next from machine state s at time t, with every status and output,
/// bit for bit: in co-simulation out of initialisation (and Event Mode) and four steps of 10 ms
/// with input sets; in model exchange out of initialisation, through the event iteration,
/// then four integrator steps of 10 ms.
fn continuation<M: Fmu>(c: &Component<M>, s: S, t: f64) -> Vec<u64> {
    let i = c.iface;
    let mut tr = Trail::<Clock3>::start(c, s, c.observe(s));
    if tr.s == S::Event {
        let (st, flags, next) = c.update(false);
        tr.push(Call3::UpdateDiscrete, st);
        tr.out.extend(flags.iter().map(|&b| b as u64));
        tr.out.push(next.to_bits());
        if i == Iface::ModelExchange {
            tr.push(Call3::EnterContinuous, c.enter_continuous());
        } else {
            tr.push(Call3::EnterStep, c.enter_step());
        }
    }
    let mut t = t;
    for n in 0..4 {
        if tr.s.allows3(i, Call3::Set) {
            tr.push(Call3::Set, c.drive_inputs(100 + n));
        }
        if i == Iface::ModelExchange {
            let to = t + (n + 1) as f64 * 0.01;
            let flags = c.euler_step(None, to, |call, st| tr.step(call, st));
            tr.out.extend(flags);
        } else {
            let (st, ev, term, early, last) = c.do_step(t, 0.01, false);
            tr.push(Call3::DoStep, st);
            tr.out
                .extend([ev as u64, term as u64, early as u64, last.to_bits()]);
            t = last;
        }
        tr.out.extend(c.observe(tr.s));
    }
    tr.out
}

/// The reads that both s and Terminated (where a refusal leaves the instance) allow.
fn vars<M: Fmu>(c: &Component<M>, s: S) -> Vec<u64> {
    c.observe_where(|call| s.allows3(c.iface, call) && S::Terminated.allows3(c.iface, call))
}

/// The machine state (in the FMI 3.0 reference's terms: the Error bit is Terminated) and time
/// of a serialized state that the FMU accepted.
fn machine_state(bytes: &[u8]) -> (S, f64) {
    let (s, t) = crate::fmu_state::machine_state(bytes);
    (if s == S::Error { S::Terminated } else { s }, t)
}
