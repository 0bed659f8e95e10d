//! Every declared variable of both FMUs (MarsRover, Terrain), read and written through its own
//! type's getter and setter in every state of both FMI 2.0 state machines, co-simulation and
//! model exchange, as a host that records all variables does. The expected answer of each call
//! comes from the reference model of the state machines (hosts/src/fsm.rs, which the
//! robustness tests and the fuzz targets predict with too) and the description, not from the
//! FMU: a call the state and the variable allow answers fmi2OK and a set value reads back; any
//! other call answers fmi2Error and changes no value. No call may answer fmi2Fatal.
//!
//! Run with `cargo test --release --test every_variable` after `cargo run --release -p fmu_build`.

use fmi_hosts::fsm::{Call, Clock, Description, Kind, Ty, Var, S};
use fmi_hosts::host;
use fmi_hosts::host::{Fmu, Instance, ERROR, FATAL, OK};
use std::ffi::c_void;

fn rover() -> Fmu {
    Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

fn terrain() -> Fmu {
    Fmu::load(&host::default_dir().with_file_name("Terrain"))
        .expect("the built Terrain FMU (cargo run --release -p fmu_build)")
}

/// A value of a variable: a number as f64 (Integers and Booleans exactly representable).
type Value = f64;

/// The getters and setters this test calls, by slot of the value-reference space ([`Ty::slot`]);
/// both FMUs declare no String.
const SLOTS: [(usize, &str); 3] = [(0, "Real"), (1, "Integer"), (2, "Boolean")];

fn slot_name(slot: usize) -> &'static str {
    SLOTS[slot].1
}

/// Raw calls by value reference through the getter or setter of one slot.
fn get(inst: &Instance, slot: usize, vr: u32) -> (i32, Value) {
    let f = &inst.fmu.f;
    unsafe {
        match slot {
            0 => {
                let mut v = f64::NAN;
                ((f.get_real)(inst.c, &vr, 1, &mut v), v)
            }
            1 => {
                let mut v = 0;
                ((f.get_integer)(inst.c, &vr, 1, &mut v), v as f64)
            }
            2 => {
                let mut v = 0;
                ((f.get_boolean)(inst.c, &vr, 1, &mut v), v as f64)
            }
            _ => panic!("slot {slot}"),
        }
    }
}

fn set(inst: &Instance, slot: usize, vr: u32, x: Value) -> i32 {
    let f = &inst.fmu.f;
    unsafe {
        match slot {
            0 => (f.set_real)(inst.c, &vr, 1, &x),
            1 => (f.set_integer)(inst.c, &vr, 1, &(x as i32)),
            2 => (f.set_boolean)(inst.c, &vr, 1, &(x as i32)),
            _ => panic!("slot {slot}"),
        }
    }
}

/// An instance of one interface with the reference state it is in.
struct Run<'a> {
    inst: Instance<'a>,
    kind: Kind,
    s: S,
}

impl Run<'_> {
    /// Checks that the reference allows `call` in the current state and that it answered
    /// fmi2OK, and follows it to the next state.
    fn ok(&mut self, call: Call, status: i32) {
        assert!(
            self.s.allows(self.kind, call),
            "{:?} in {:?}: the path takes a call the reference refuses",
            call,
            self.s
        );
        assert_eq!(
            status,
            OK,
            "{:?} in {:?}: {}",
            call,
            self.s,
            self.inst.last_message()
        );
        self.s = self.s.after(self.kind, call, status);
    }

    /// A call the current state refuses (fmi2ExitInitializationMode outside Initialization
    /// Mode): fmi2Error, into the state the reference predicts for it.
    fn refused(&mut self) {
        assert!(!self.s.allows(self.kind, Call::ExitInit), "{:?}", self.s);
        let status = self.inst.exit_init();
        assert_eq!(status, ERROR, "fmi2ExitInitializationMode in {:?}", self.s);
        self.s = self.s.after(self.kind, Call::ExitInit, status);
    }
}

/// A new instance of interface `kind` brought to state `target` along the way a master takes:
/// inputs off zero (so that every output moves), initialisation, a few steps (co-simulation's
/// fmi2DoStep; model exchange's explicit Euler steps with the event iteration), then the call
/// into the target state. The reference follows every call and must arrive at `target`.
fn instance_in<'a>(fmu: &'a Fmu, d: &Description, kind: Kind, target: S) -> Run<'a> {
    let inst = fmu
        .instantiate_with(
            &format!("every_variable_{kind:?}_{target:?}"),
            &fmu.guid,
            Some(&fmu.resource_uri()),
            kind.fmi_type(),
            false,
        )
        .unwrap_or_else(|_| panic!("{kind:?} instance"));
    let mut r = Run {
        inst,
        kind,
        s: S::Instantiated,
    };
    for (k, v) in d.vars.iter().filter(|v| v.causality == "input").enumerate() {
        let st = set(&r.inst, v.ty.slot(), v.vr, 0.001 * (k + 1) as f64);
        r.ok(Call::Set, st);
    }
    if target == S::Instantiated {
        return r;
    }
    let st = unsafe { (fmu.f.setup_experiment)(r.inst.c, 0, 0.0, 0.0, 1, 10.0) };
    r.ok(Call::SetupExperiment, st);
    let st = unsafe { (fmu.f.enter_initialization_mode)(r.inst.c) };
    r.ok(Call::EnterInit, st);
    if target == S::Init {
        return r;
    }
    let st = r.inst.exit_init();
    r.ok(Call::ExitInit, st);
    match kind {
        Kind::CoSimulation => {
            for k in 0..7 {
                let st = r.inst.do_step(k as f64 * 0.1, 0.1);
                r.ok(Call::DoStep, st);
            }
        }
        Kind::ModelExchange => me_steps(&mut r, d, target),
    }
    match target {
        S::Terminated => {
            let st = r.inst.terminate();
            r.ok(Call::Terminate, st);
        }
        S::Error => r.refused(),
        _ => {}
    }
    assert_eq!(r.s, target, "{kind:?}: the path ends in {:?}", r.s);
    r
}

/// Model exchange from Event Mode right after initialisation: the event iteration, ten explicit
/// Euler steps of 1 ms in Continuous-Time Mode (with an event iteration wherever
/// fmi2CompletedIntegratorStep asks for one), and back into Event Mode unless the target is
/// Continuous-Time Mode.
fn me_steps(r: &mut Run, d: &Description, target: S) {
    let nx = d.states().len();
    let mut clock = Clock::FRESH.after(Call::ExitInit, 0.0);
    let event_iteration = |r: &mut Run| {
        let (st, _) = r.inst.new_discrete();
        r.ok(Call::NewDiscrete, st);
        let st = r.inst.enter_continuous();
        r.ok(Call::EnterContinuous, st);
    };
    event_iteration(r);
    let h = 1e-3;
    for _ in 0..10 {
        let (st, x) = r.inst.states(nx);
        r.ok(Call::GetStates, st);
        let (st, dx) = r.inst.derivatives(nx);
        r.ok(Call::GetDerivatives, st);
        let t = clock.t + h;
        assert!(clock.settable(t));
        let st = r.inst.set_time(t);
        r.ok(Call::SetTime, st);
        clock = clock.after(Call::SetTime, t);
        let x: Vec<f64> = x.iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
        let st = r.inst.set_states(&x);
        r.ok(Call::SetStates, st);
        let (st, enter_event, terminate) = r.inst.completed_step();
        r.ok(Call::CompletedStep, st);
        clock = clock.after(Call::CompletedStep, t);
        assert!(
            !terminate,
            "fmi2CompletedIntegratorStep asks to terminate at {t}"
        );
        if enter_event {
            let st = r.inst.enter_event();
            r.ok(Call::EnterEvent, st);
            event_iteration(r);
        }
    }
    if target != S::Continuous {
        let st = r.inst.enter_event();
        r.ok(Call::EnterEvent, st);
    }
}

/// Every variable's value, by one multi-valued call per slot (in the description's order).
/// Where the state allows no reads (Instantiated), it reads them in the Error state a refused
/// call leads to, and restores the state: the values are the model's either way.
fn read_all(r: &Run, vars: &[Var], s: S) -> Vec<Value> {
    let inst = &r.inst;
    let mut restore = None;
    if !s.allows(r.kind, Call::Get) {
        let (st, p) = inst.get_state();
        assert_eq!(st, OK);
        assert!(!s.allows(r.kind, Call::ExitInit));
        assert_eq!(inst.exit_init(), ERROR);
        let now = s.after(r.kind, Call::ExitInit, ERROR);
        assert!(now.allows(r.kind, Call::Get), "{now:?}");
        restore = Some(p);
    }
    let mut out = vec![f64::NAN; vars.len()];
    for (slot, name) in SLOTS {
        let idx: Vec<usize> = (0..vars.len())
            .filter(|&i| vars[i].ty.slot() == slot)
            .collect();
        let vrs: Vec<u32> = idx.iter().map(|&i| vars[i].vr).collect();
        let f = &inst.fmu.f;
        let st = unsafe {
            if slot == 0 {
                let mut v = vec![f64::NAN; vrs.len()];
                let st = (f.get_real)(inst.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                idx.iter().zip(v).for_each(|(&i, x)| out[i] = x);
                st
            } else {
                let mut v = vec![0; vrs.len()];
                let g = if slot == 1 {
                    f.get_integer
                } else {
                    f.get_boolean
                };
                let st = g(inst.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                idx.iter().zip(v).for_each(|(&i, x)| out[i] = x as f64);
                st
            }
        };
        assert_eq!(
            st,
            OK,
            "reading every {name} in {s:?}: {}",
            inst.last_message()
        );
    }
    if let Some(p) = restore {
        assert_eq!(inst.set_state(p), OK);
        assert_eq!(inst.free_state(p), OK);
    }
    out
}

/// A value the setter should accept for v (near its current value x, valid for every
/// parameter rule), and one it must refuse (None if its type has none).
fn values_for(v: &Var, x: Value) -> (Value, Option<Value>) {
    match &v.ty {
        Ty::Real => (x * 1.02 + if x == 0.0 { 1e-3 } else { 0.0 }, Some(f64::NAN)),
        // A switch: another of its values, and one past the largest.
        Ty::Enumeration(items) => {
            let other = items
                .iter()
                .find(|&&i| i as f64 != x)
                .expect("a second value");
            let past = items.iter().max().unwrap() + 1;
            (*other as f64, Some(past as f64))
        }
        Ty::Integer => (x + 1.0, None),
        Ty::Boolean => (if x == 0.0 { 1.0 } else { 0.0 }, None),
        Ty::String => panic!("{}: a String", v.name),
    }
}

/// Whether setting variable `i` to `x` where the variables hold `values` makes a set of the
/// rover's switches that the model refuses (coupling = 1, the thesis's, with contact = 2,
/// unilateral): the setter takes it, but initialisation and every read until it is set right
/// again answer fmi2Error, so it is no value to read back.
fn refused_together(vars: &[Var], values: &[Value], i: usize, x: Value) -> bool {
    let value = |name: &str| {
        let k = vars.iter().position(|v| v.name == name)?;
        Some(if k == i { x } else { values[k] })
    };
    value("coupling") == Some(1.0) && value("contact") == Some(2.0)
}

/// The other slots whose getters and setters must refuse v's value reference (those that
/// declare no variable of that reference).
fn other_slots<'a>(v: &'a Var, d: &'a Description) -> impl Iterator<Item = usize> + 'a {
    SLOTS
        .into_iter()
        .map(|(slot, _)| slot)
        .filter(move |&slot| slot != v.ty.slot() && d.lookup(slot, v.vr).is_none())
}

/// The counts of one FMU and interface.
#[derive(Default)]
struct Tally {
    states: usize,
    calls: usize,
    ok: usize,
    refused: usize,
}

/// Checks one call's status against the reference, never Fatal; after a refusal, that no
/// value changed; and puts the instance back into the state saved in p.
#[allow(clippy::too_many_arguments)]
fn check(
    r: &Run,
    vars: &[Var],
    p: *mut c_void,
    before: &[Value],
    call: Call,
    what: &str,
    status: i32,
    allowed: bool,
    tally: &mut Tally,
) {
    let (inst, s) = (&r.inst, r.s);
    tally.calls += 1;
    assert_ne!(
        status,
        FATAL,
        "{what} in {s:?}: fmi2Fatal: {}",
        inst.last_message()
    );
    let expected = if allowed { OK } else { ERROR };
    assert_eq!(status, expected, "{what} in {s:?}: {}", inst.last_message());
    if status == OK {
        tally.ok += 1;
    } else {
        tally.refused += 1;
        let now = s.after(r.kind, call, status);
        let after = read_all(r, vars, now);
        for (i, (a, b)) in after.iter().zip(before).enumerate() {
            assert!(
                a.to_bits() == b.to_bits(),
                "{what} in {s:?} was refused but changed {} from {b} to {a}",
                vars[i].name
            );
        }
    }
    assert_eq!(inst.set_state(p), OK);
}

fn every_variable_in_every_state(fmu: &Fmu, kind: Kind) -> Tally {
    let d = Description::parse(&fmu.xml);
    let vars = &d.vars;
    assert!(vars.iter().all(|v| v.ty != Ty::String));
    let name = fmu_name(fmu);
    let mut tally = Tally::default();
    for &target in S::of(kind) {
        tally.states += 1;
        let r = instance_in(fmu, &d, kind, target);
        let s = r.s;
        // Where sets are allowed at all, a refusal names the variable.
        let setting_state = s.allows(kind, Call::Set);
        let (st, p) = r.inst.get_state();
        assert_eq!(st, OK);
        let before = read_all(&r, vars, s);
        assert!(before.iter().all(|x| x.is_finite()), "{s:?}: {before:?}");
        for (i, v) in vars.iter().enumerate() {
            let slot = v.ty.slot();
            // Its own getter: the value of the multi-valued read.
            let (status, x) = get(&r.inst, slot, v.vr);
            let what = format!("{name} {kind:?} {}: get", v.name);
            if status == OK {
                assert_eq!(x.to_bits(), before[i].to_bits(), "{what} in {s:?}");
            }
            let allowed = s.allows(kind, Call::Get);
            check(
                &r,
                vars,
                p,
                &before,
                Call::Get,
                &what,
                status,
                allowed,
                &mut tally,
            );

            // Its own setter with a valid value: it reads back.
            let (mut good, bad) = values_for(v, before[i]);
            if refused_together(vars, &before, i, good) {
                // The only value valid with the other switches is the one it has.
                good = before[i];
            }
            let what = format!("{name} {kind:?} {} = {good}", v.name);
            let status = set(&r.inst, slot, v.vr, good);
            if status == OK {
                let after = read_all(&r, vars, s);
                assert_eq!(after[i], good, "{what} in {s:?} does not read back");
            } else if setting_state {
                assert!(
                    r.inst.last_message().contains(&v.name),
                    "{what} in {s:?}: the message does not name the variable: {}",
                    r.inst.last_message()
                );
            }
            let allowed = v.settable_in(s);
            check(
                &r,
                vars,
                p,
                &before,
                Call::Set,
                &what,
                status,
                allowed,
                &mut tally,
            );

            // A value the type or the range refuses, in every state.
            if let Some(bad) = bad {
                let what = format!("{name} {kind:?} {} = {bad}", v.name);
                let status = set(&r.inst, slot, v.vr, bad);
                assert!(
                    !setting_state || r.inst.last_message().contains(&v.name),
                    "{what} in {s:?}: the message does not name the variable: {}",
                    r.inst.last_message()
                );
                check(
                    &r,
                    vars,
                    p,
                    &before,
                    Call::Set,
                    &what,
                    status,
                    false,
                    &mut tally,
                );
            }

            // The getters and setters of the other slots do not know its value reference.
            for other in other_slots(v, &d) {
                let t = slot_name(other);
                let what = format!(
                    "{name} {kind:?} {} (vr {}) through the {t} getter",
                    v.name, v.vr
                );
                let (status, _) = get(&r.inst, other, v.vr);
                check(
                    &r,
                    vars,
                    p,
                    &before,
                    Call::Get,
                    &what,
                    status,
                    false,
                    &mut tally,
                );
                let what = format!(
                    "{name} {kind:?} {} (vr {}) through the {t} setter",
                    v.name, v.vr
                );
                let status = set(&r.inst, other, v.vr, 1.0);
                check(
                    &r,
                    vars,
                    p,
                    &before,
                    Call::Set,
                    &what,
                    status,
                    false,
                    &mut tally,
                );
            }
        }
        assert_eq!(r.inst.free_state(p), OK);
    }
    tally
}

fn fmu_name(fmu: &Fmu) -> &'static str {
    if fmu.dir.ends_with("Terrain") {
        "Terrain"
    } else {
        "MarsRover"
    }
}

/// Runs one FMU and interface and prints its counts.
fn run(fmu: &Fmu, kind: Kind) {
    let t = every_variable_in_every_state(fmu, kind);
    let interface = match kind {
        Kind::CoSimulation => "co-simulation",
        Kind::ModelExchange => "model exchange",
    };
    println!(
        "{} {interface}: {} variables in {} states, {} calls: {} answered fmi2OK as the standard allows, {} refused with fmi2Error and nothing changed, none fmi2Fatal",
        fmu_name(fmu),
        Description::parse(&fmu.xml).vars.len(),
        t.states,
        t.calls,
        t.ok,
        t.refused
    );
}

#[test]
fn every_variable_of_the_rover_in_every_co_simulation_state() {
    run(&rover(), Kind::CoSimulation);
}

#[test]
fn every_variable_of_the_rover_in_every_model_exchange_state() {
    run(&rover(), Kind::ModelExchange);
}

#[test]
fn every_variable_of_the_terrain_in_every_co_simulation_state() {
    run(&terrain(), Kind::CoSimulation);
}

#[test]
fn every_variable_of_the_terrain_in_every_model_exchange_state() {
    run(&terrain(), Kind::ModelExchange);
}

/// A recorder reads Terrain's Integer `seed` (and every other Integer) with fmi2GetInteger; the
/// values are the start values of the description.
#[test]
fn terrain_integers_read_their_start_values() {
    let fmu = terrain();
    let d = Description::parse(&fmu.xml);
    let ints = d.of_slot(1);
    assert!(ints.iter().any(|v| v.name == "seed"));
    let inst = fmu.instantiate("seed", false).unwrap();
    assert_eq!(inst.init(0.0), OK);
    let names: Vec<&str> = ints.iter().map(|v| v.name.as_str()).collect();
    let (st, got) = inst.get_integer(&names);
    assert_eq!(st, OK, "{}", inst.last_message());
    let want: Vec<i32> = ints
        .iter()
        .map(|v| {
            v.start
                .as_deref()
                .expect("start")
                .parse()
                .expect("an integer")
        })
        .collect();
    assert_eq!(got, want, "{names:?}");
}
