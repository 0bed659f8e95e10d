//! Robustness of the C boundary, through the built library as a host sees it: random call
//! sequences against a reference model of the state machine, mutated FMU states, a long run,
//! instances on threads, and injected panics. Each test prints its figures (`--nocapture`).

use fmi_hosts::fsm::{Call, Clock, Description, Kind, Query, Var, S};
use fmi_hosts::host::{Fmu, Instance, ERROR, FATAL, OK, WARNING};
use fmi_hosts::random::{fnv1a64, value_for, Rng};
use fmi_hosts::{fsm, host, random};
use std::ffi::c_void;

fn fmu() -> Fmu {
    Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

const OUTPUTS: [&str; 5] = ["y", "theta_x_dot", "F_rr", "N_fl", "y_a"];

/// A base type other than v's that declares no variable of v's value reference, if any.
fn wrong_slot(v: &Var, d: &Description, rng: &mut Rng) -> Option<usize> {
    let others: Vec<usize> = (0..3)
        .filter(|&k| k != v.ty.slot() && d.lookup(k, v.vr).is_none())
        .collect();
    (!others.is_empty()).then(|| others[rng.below(others.len() as u64) as usize])
}

/// One value through the getter of a slot (Real, Integer, Boolean).
unsafe fn get_one(inst: &Instance, slot: usize, vr: u32) -> (i32, f64) {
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
            _ => {
                let mut v = 0;
                ((f.get_boolean)(inst.c, &vr, 1, &mut v), v as f64)
            }
        }
    }
}

/// One value through the setter of a slot.
unsafe fn set_one(inst: &Instance, slot: usize, vr: u32, x: f64) -> i32 {
    let f = &inst.fmu.f;
    unsafe {
        match slot {
            0 => (f.set_real)(inst.c, &vr, 1, &x),
            1 => (f.set_integer)(inst.c, &vr, 1, &(x as i32)),
            _ => (f.set_boolean)(inst.c, &vr, 1, &(x as i32)),
        }
    }
}

#[test]
fn random_call_sequences_get_the_answers_of_the_state_machine() {
    let rover = fmu();
    let terrain =
        Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("the built Terrain FMU");
    for (fmu, name, out, seed) in [
        (&rover, "MarsRover", "y", 0x9e37_79b9_7f4a_7c15),
        (&terrain, "Terrain", "z_fl", 0x2545_f491_4f6c_dd1d),
    ] {
        for kind in [Kind::CoSimulation, Kind::ModelExchange] {
            random_calls(fmu, name, kind, out, seed ^ kind.fmi_type() as u64);
        }
    }
}

/// The calls of the random sequences: those of both interfaces on an instance of either.
const OPS: u64 = 33;

/// A random call for an instance of interface `kind`: one of the other interface's calls
/// (refused) one time in eight that it is drawn, so that the instance spends its time in its
/// own states.
fn draw(kind: Kind, rng: &mut Rng) -> u64 {
    loop {
        let op = rng.below(OPS);
        let foreign = match kind {
            Kind::CoSimulation => (20..=31).contains(&op),
            Kind::ModelExchange => matches!(op, 3..=5 | 17 | 32),
        };
        if !foreign || rng.below(8) == 0 {
            return op;
        }
    }
}

/// A call that moves the machine on from state s (or out of the Error state), so that every
/// state is visited often.
fn onward(s: S, kind: Kind, saved: bool, rng: &mut Rng) -> u64 {
    match (s, kind) {
        (S::Instantiated, _) => rng.below(2),
        (S::Init, _) => 2,
        // Restoring a saved state (which may itself be one saved in the Error state) or a reset.
        (S::Error, _) if saved && rng.below(2) == 0 => 16,
        (S::Error | S::Terminated, _) => 14,
        // Into Continuous-Time Mode, or an event.
        (S::Event, Kind::ModelExchange) => [21, 22, 22, 23][rng.below(4) as usize],
        (S::Continuous, Kind::ModelExchange) => [20, 24, 25, 26][rng.below(4) as usize],
        _ => draw(kind, rng),
    }
}

/// 100,000 random calls on an instance of one FMU and interface, drawing the variables of the
/// reads and writes from all its declared variables and the calls from both interfaces, each
/// answer predicted by the reference state machine (hosts/src/fsm.rs); `out` is a Real
/// output for fmi2GetRealOutputDerivatives.
fn random_calls(fmu: &Fmu, name: &str, kind: Kind, out: &str, seed: u64) {
    let d = Description::parse(&fmu.xml);
    let vars = &d.vars;
    let make = |k: Kind, n: &str| match k {
        Kind::CoSimulation => fmu.instantiate(n, false),
        Kind::ModelExchange => fmu.instantiate_me(n, false),
    };
    let inst = make(kind, "random").unwrap();
    // A state saved by an instance of the other interface: refused.
    let foreign = {
        let other = make(
            match kind {
                Kind::CoSimulation => Kind::ModelExchange,
                Kind::ModelExchange => Kind::CoSimulation,
            },
            "other",
        )
        .unwrap();
        let (_, p) = other.get_state();
        other.serialize(p).unwrap()
    };
    let (nx, ni) = (d.states().len(), d.event_indicators);
    let f = &fmu.f;
    let c = inst.c;
    let mut rng = Rng(seed);
    let mut s = S::Instantiated;
    let mut clock = Clock::FRESH;
    // FMU states saved by the sequence, with the reference state and clock they hold.
    let mut saved: Vec<(*mut c_void, S, Clock)> = vec![];
    let vr_out = fmu.vr(out);
    // How often each variable was read and set with its own type.
    let (mut got_read, mut got_set) = (vec![0usize; vars.len()], vec![0usize; vars.len()]);
    let calls = 100_000;
    let mut counts = [0usize; 5];
    // How often each state was visited.
    let mut visits = std::collections::HashMap::new();
    for n in 0..calls {
        *visits.entry(s).or_insert(0usize) += 1;
        let mut op = draw(kind, &mut rng);
        // (Out of the Error state more often: its calls are mostly refused.)
        if rng.below(3) == 0 || (s == S::Error && rng.below(2) == 0) {
            op = onward(s, kind, !saved.is_empty(), &mut rng);
        }
        if matches!(op, 16 | 18) && saved.is_empty() {
            op = 32;
        }
        let x = rng.unit();
        // The call, whether its arguments are valid, its answer then, and the time it sets.
        let (call, valid, got);
        let mut answer = OK;
        let mut to = clock.t;
        // fmi2SetFMUstate: the state and clock it restores.
        let mut restores = None;
        // An array length: right mostly, sometimes one too many or too few.
        let count = |rng: &mut Rng, n: usize| match rng.below(8) {
            0 => n + 1,
            1 if n > 0 => n - 1,
            _ => n,
        };
        unsafe {
            match op {
                0 => {
                    call = Call::SetupExperiment;
                    valid = true;
                    got = (f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0);
                    to = 0.0;
                }
                1 => {
                    call = Call::EnterInit;
                    valid = true;
                    got = (f.enter_initialization_mode)(c);
                }
                2 => {
                    call = Call::ExitInit;
                    valid = true;
                    got = (f.exit_initialization_mode)(c);
                }
                3..=5 => {
                    // Valid steps mostly; sometimes a bad size or a gap.
                    let how = rng.below(6);
                    let h = match how {
                        0 => -x,
                        1 => 0.0,
                        2 => f64::NAN,
                        _ => 1e-4 + 0.05 * x,
                    };
                    let cp = if how == 3 { clock.t + 0.01 } else { clock.t };
                    call = Call::DoStep;
                    valid = how >= 4;
                    got = (f.do_step)(c, cp, h, 1);
                    to = cp + h;
                }
                6..=8 => {
                    // A variable's own getter; sometimes another type's, which does not know
                    // its value reference.
                    let i = rng.below(vars.len() as u64) as usize;
                    let v = &vars[i];
                    let wrong = if rng.below(4) == 0 {
                        wrong_slot(v, &d, &mut rng)
                    } else {
                        None
                    };
                    let (st, value) = get_one(&inst, wrong.unwrap_or(v.ty.slot()), v.vr);
                    call = Call::Get;
                    valid = wrong.is_none();
                    got = st;
                    if got == OK {
                        got_read[i] += 1;
                        assert!(value.is_finite(), "call {n}: {} = {value}", v.name);
                    }
                }
                9..=12 => {
                    // A variable's own setter with a value the model accepts, or a refused
                    // one (not finite, out of a switch's range), or another type's setter.
                    let i = rng.below(vars.len() as u64) as usize;
                    let v = &vars[i];
                    let mut bad = rng.below(4) == 0;
                    let (slot, x) = match value_for(v, bad, &mut rng) {
                        Some(x) => (v.ty.slot(), x),
                        None => match wrong_slot(v, &d, &mut rng) {
                            Some(k) => (k, 1.0),
                            // No other type is free at its value reference: a valid value.
                            None => {
                                bad = false;
                                (v.ty.slot(), value_for(v, false, &mut rng).unwrap_or(1.0))
                            }
                        },
                    };
                    call = Call::Set;
                    valid = v.settable_in(s) && !bad && slot == v.ty.slot();
                    got = set_one(&inst, slot, v.vr, x);
                    if got == OK {
                        got_set[i] += 1;
                    }
                }
                13 => {
                    call = Call::Terminate;
                    valid = true;
                    got = (f.terminate)(c);
                }
                14 => {
                    call = Call::Reset;
                    valid = true;
                    got = (f.reset)(c);
                }
                15 => {
                    let mut p: *mut c_void = std::ptr::null_mut();
                    call = Call::FmuState;
                    valid = true;
                    got = (f.get_fmu_state)(c, &mut p);
                    if got == OK {
                        saved.push((p, s, clock));
                    }
                }
                16 if !saved.is_empty() => {
                    let (p, ps, pc) = saved[rng.below(saved.len() as u64) as usize];
                    call = Call::FmuState;
                    valid = true;
                    got = (f.set_fmu_state)(c, p);
                    restores = Some((ps, pc));
                }
                17 => {
                    let mut v = 0.0;
                    let query = rng.below(2) as i32 * 2; // DoStepStatus (0) or LastSuccessfulTime (2)
                    call = Call::Status;
                    valid = true;
                    answer = Query::Real.answer(query);
                    got = (f.get_real_status)(c, query, &mut v);
                    if got == OK {
                        assert_eq!(v, clock.t, "call {n}: last successful time");
                    }
                }
                18 if !saved.is_empty() => {
                    // Serialize a saved state and restore it through a fresh buffer.
                    let (p, ps, pc) = saved[rng.below(saved.len() as u64) as usize];
                    let bytes = inst.serialize(p).expect("serialize");
                    let (st, q) = inst.deserialize(&bytes);
                    assert_eq!(st, OK, "call {n}");
                    saved.push((q, ps, pc));
                    call = Call::FmuState;
                    valid = true;
                    got = (f.set_fmu_state)(c, q);
                    restores = Some((ps, pc));
                }
                19 => {
                    let (st, q) = inst.deserialize(&foreign);
                    assert!(q.is_null(), "call {n}: a state for a foreign buffer");
                    call = Call::FmuState;
                    valid = false;
                    got = st;
                }
                20 => {
                    call = Call::EnterEvent;
                    valid = true;
                    got = (f.enter_event_mode)(c);
                }
                21 => {
                    let mut e = host::EventInfo::default();
                    call = Call::NewDiscrete;
                    valid = true;
                    got = (f.new_discrete_states)(c, &mut e);
                    if got == OK || got == WARNING {
                        assert_eq!(
                            (e.new_discrete_states_needed, e.terminate_simulation),
                            (0, 0),
                            "call {n}: one event update settles the model"
                        );
                    }
                }
                22 => {
                    call = Call::EnterContinuous;
                    valid = true;
                    got = (f.enter_continuous_time_mode)(c);
                }
                23 | 24 => {
                    // Forward mostly; sometimes back before the earliest, or not finite.
                    let t = match rng.below(8) {
                        0 => clock.earliest - 0.01 * x - 1e-9,
                        1 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.below(3) as usize],
                        2 if clock.earliest.is_finite() => clock.earliest,
                        _ => clock.t + 0.01 * x,
                    };
                    call = Call::SetTime;
                    valid = clock.settable(t);
                    got = (f.set_time)(c, t);
                    to = t;
                }
                25 => {
                    let (mut e, mut t) = (7, 7);
                    call = Call::CompletedStep;
                    valid = true;
                    got = (f.completed_integrator_step)(c, 1, &mut e, &mut t);
                    if got == OK || got == WARNING {
                        assert_eq!((e, t), (0, 0), "call {n}: no step event, no stop");
                    }
                }
                26 | 27 => {
                    // Small states, sometimes a NaN one, sometimes the wrong count.
                    let m = count(&mut rng, nx);
                    let mut xs: Vec<f64> = (0..m).map(|_| 0.01 * (rng.unit() - 0.5)).collect();
                    let nan = m > 0 && rng.below(8) == 0;
                    if nan {
                        let k = rng.below(m as u64) as usize;
                        xs[k] = f64::NAN;
                    }
                    call = Call::SetStates;
                    valid = m == nx && !nan;
                    got = (f.set_continuous_states)(c, xs.as_ptr(), m);
                }
                28..=31 => {
                    // The model-exchange reads, with the right count or a wrong one.
                    let which = op - 28;
                    let expected = if which == 1 { ni } else { nx };
                    let m = count(&mut rng, expected);
                    let mut out = vec![f64::NAN; m];
                    let p = out.as_mut_ptr();
                    (call, got) = match which {
                        0 => (Call::GetStates, (f.get_continuous_states)(c, p, m)),
                        1 => (Call::GetStates, (f.get_event_indicators)(c, p, m)),
                        2 => (Call::GetDerivatives, (f.get_derivatives)(c, p, m)),
                        _ => (
                            Call::GetNominals,
                            (f.get_nominals_of_continuous_states)(c, p, m),
                        ),
                    };
                    valid = m == expected;
                    if got == OK {
                        assert!(out.iter().all(|v| v.is_finite()), "call {n}: {out:?}");
                        if which == 3 {
                            assert!(out.iter().all(|&v| v > 0.0), "call {n}: nominals {out:?}");
                        }
                    }
                }
                _ => {
                    let vr = [vr_out];
                    let mut v = [0.0];
                    let order = [1];
                    call = Call::GetOutputDerivatives;
                    valid = true;
                    got = (f.get_real_output_derivatives)(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        v.as_mut_ptr(),
                    );
                }
            }
        }
        let expected = if s.allows(kind, call) && valid {
            answer
        } else {
            ERROR
        };
        assert!(
            s.answers(kind, call, expected, got),
            "{name} ({kind:?}), call {n}: op {op} ({call:?}) in state {s:?}: {got}, expected \
             {expected}: {}",
            inst.last_message()
        );
        counts[got as usize] += 1;
        match restores {
            Some((ps, pc)) if got == OK => (s, clock) = (ps, pc.restored()),
            _ => {
                s = s.after(kind, call, got);
                // (fmi2Warning: a step that did what fmi2OK says and reported a large angle.)
                if got == OK || got == WARNING {
                    clock = clock.after(call, to);
                }
            }
        }
    }
    for (p, _, _) in saved {
        assert_eq!(inst.free_state(p), OK);
    }
    // Every variable was read, and every one a host may set was set.
    for (i, v) in vars.iter().enumerate() {
        assert!(got_read[i] > 0, "{name}: {} was never read", v.name);
        let settable = matches!(v.causality.as_str(), "parameter" | "input");
        assert_eq!(
            got_set[i] > 0,
            settable,
            "{name}: {} set {} times",
            v.name,
            got_set[i]
        );
    }
    // Every state of the interface was visited.
    let states: &[S] = match kind {
        Kind::CoSimulation => &[S::Instantiated, S::Init, S::Step, S::Terminated, S::Error],
        Kind::ModelExchange => &[
            S::Instantiated,
            S::Init,
            S::Event,
            S::Continuous,
            S::Terminated,
            S::Error,
        ],
    };
    for st in states {
        assert!(
            visits.get(st).is_some_and(|&k| k > 100),
            "{name} ({kind:?}): {st:?} visited {visits:?}"
        );
    }
    println!(
        "random FMI calls on {name} ({kind:?}): {calls} tried, all answered as the reference \
         state machine predicts (OK {}, Discard {}, Error {}); each of its {} variables read {} \
         to {} times; calls made in each state: {}",
        counts[0],
        counts[2],
        counts[3],
        vars.len(),
        got_read.iter().min().unwrap(),
        got_read.iter().max().unwrap(),
        states
            .iter()
            .map(|st| format!("{st:?} {}", visits.get(st).copied().unwrap_or(0)))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// A state serialized mid-run, and the outputs of continuing from it.
fn continuation(inst: &Instance, n: usize) -> Vec<f64> {
    let mut out = vec![];
    for _ in 0..n {
        let mut time = 0.0;
        unsafe { (inst.fmu.f.get_real_status)(inst.c, 2, &mut time) };
        assert_eq!(inst.do_step(time, 0.01), OK);
        out.extend(inst.reals(&OUTPUTS));
    }
    out
}

/// A model-exchange continuation from time t0, as an integrator drives it: time, states,
/// derivatives, event indicators and outputs of 20 explicit Euler steps of 10 ms.
fn me_continuation(inst: &Instance, t0: f64) -> Vec<f64> {
    let mut out = vec![];
    for k in 1..=20 {
        let (st, mut x) = inst.states(7);
        assert_eq!(st, OK, "{}", inst.last_message());
        let (st, dx) = inst.derivatives(7);
        assert_eq!(st, OK, "{}", inst.last_message());
        let (st, z) = inst.indicators(6);
        assert_eq!(st, OK, "{}", inst.last_message());
        out.extend(x.iter().chain(&dx).chain(&z));
        out.extend(inst.reals(&OUTPUTS));
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        assert_eq!(inst.set_time(t0 + k as f64 * 0.01), OK);
        assert_eq!(inst.set_states(&x), OK);
        assert_eq!(inst.completed_step(), (OK, false, false));
    }
    out
}

/// 100,000 mutations of `good`, the serialization of `before` (a state of `inst`): each one
/// refused with no state handed out, or intact and accepted; after all of them the instance
/// continues exactly as before, and so does a second instance restored from `good`.
/// Returns (refused, intact).
fn mutations(
    inst: &Instance,
    other: &Instance,
    before: *mut c_void,
    good: &[u8],
    continuation: &dyn Fn(&Instance) -> Vec<f64>,
    seed: u64,
) -> (usize, usize) {
    let reference = continuation(inst);
    let (refused, intact) = random::deserialize_mutations(
        good,
        seed,
        (OK, ERROR),
        |n| assert_eq!(inst.set_state(before), OK, "case {n}"),
        |b| inst.deserialize(b),
        |s| assert_eq!(inst.free_state(s), OK),
    );
    // The instance still continues exactly as before any of it (the standard's way on after
    // fmi2Error: restore the state saved before).
    assert_eq!(inst.set_state(before), OK);
    assert_eq!(continuation(inst), reference);
    // The intact buffer restores the same continuation in a second instance.
    let (st, s) = other.deserialize(good);
    assert_eq!(st, OK);
    assert_eq!(other.set_state(s), OK);
    assert_eq!(continuation(other), reference);
    (refused, intact)
}

#[test]
fn mutated_serialized_states_are_refused_unless_intact() {
    let fmu = fmu();
    let start = |inst: &Instance, contact: i32| {
        inst.setup(0.0, None);
        inst.set_integer(&["contact"], &[contact]);
        inst.set_real(&["y_0", "theta_z_0", "z_rr"], &[0.01, 0.02, 0.005]);
        assert_eq!(inst.exit_init(), OK);
    };
    // Co-simulation (the default, unilateral contact; the front pair starts in the air): a
    // state after 37 steps.
    let cs = fmu.instantiate("mutations", false).unwrap();
    start(&cs, 2);
    for k in 0..37 {
        assert_eq!(cs.do_step(k as f64 * 0.01, 0.01), OK);
    }
    let (_, before) = cs.get_state();
    let good = cs.serialize(before).unwrap();
    let other = fmu.instantiate("restored", false).unwrap();
    let (refused, intact) = mutations(&cs, &other, before, &good, &|i| continuation(i, 20), 42);
    println!(
        "serialized-state mutations (co-simulation): 100000 cases, {refused} refused, {intact} \
         intact and accepted, 0 crashes; the instance then continued bit for bit"
    );
    // Model exchange: states saved in Continuous-Time Mode after 37 integrator steps, and in
    // Event Mode at an input step after them. The bilateral law, set explicitly: these explicit
    // Euler steps watch no event indicator, and under unilateral contact the front pair, in the
    // air at the start, would stay so and the rover pitch over past the small-angle limit.
    let me = fmu.instantiate_me("mutations", false).unwrap();
    start(&me, 1);
    assert_eq!(me.new_discrete().0, OK);
    assert_eq!(me.enter_continuous(), OK);
    let t0 = 0.37;
    let run = me_continuation(&me, 0.0);
    assert!(run.iter().all(|v| v.is_finite()));
    for k in 21..=37 {
        let (_, mut x) = me.states(7);
        let (_, dx) = me.derivatives(7);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        assert_eq!(me.set_time(k as f64 * 0.01), OK);
        assert_eq!(me.set_states(&x), OK);
        assert_eq!(me.completed_step().0, OK);
    }
    let other = fmu.instantiate_me("restored", false).unwrap();
    let mut figures = vec![];
    for (mode, seed) in [("Continuous-Time Mode", 43), ("Event Mode", 44)] {
        if mode == "Event Mode" {
            assert_eq!(me.enter_event(), OK);
            assert_eq!(me.set_real(&["z_fl"], &[0.004]), OK);
            assert_eq!(me.new_discrete().0, OK);
        }
        let (_, before) = me.get_state();
        let good = me.serialize(before).unwrap();
        let event = mode == "Event Mode";
        let (refused, intact) = mutations(
            &me,
            &other,
            before,
            &good,
            &|i| {
                // From Event Mode on into Continuous-Time Mode first.
                let mut out = vec![];
                if event {
                    let (st, e) = i.new_discrete();
                    assert_eq!(st, OK);
                    out.push(e.values_changed as f64);
                    assert_eq!(i.enter_continuous(), OK);
                }
                out.extend(me_continuation(i, t0));
                out
            },
            seed,
        );
        figures.push(format!(
            "in {mode}: {refused} refused, {intact} intact and accepted"
        ));
        assert_eq!(me.set_state(before), OK);
    }
    // A state of the other interface is refused by each.
    let (_, p) = me.get_state();
    let me_bytes = me.serialize(p).unwrap();
    let (st, q) = cs.deserialize(&me_bytes);
    assert_eq!(
        (st, q.is_null()),
        (ERROR, true),
        "a model-exchange state in co-simulation"
    );
    assert!(
        cs.last_message().contains("ModelExchange"),
        "{}",
        cs.last_message()
    );
    let (st, q) = me.deserialize(&good);
    assert_eq!(
        (st, q.is_null()),
        (ERROR, true),
        "a co-simulation state in model exchange"
    );
    println!(
        "serialized-state mutations (model exchange): 100000 cases each {}, 0 crashes; the \
         instance then continued bit for bit; a state of the other interface was refused by each",
        figures.join(", ")
    );
}

#[test]
fn ten_million_steps_stay_finite_and_bounded_and_reset_repeats_them_bit_for_bit() {
    let fmu = fmu();
    let inst = fmu.instantiate("long", false).unwrap();
    let run = |inst: &Instance| -> (Vec<f64>, f64) {
        inst.setup(0.0, None);
        inst.set_real(&["y_0", "theta_x_0", "theta_z_0"], &[0.0125, 0.016, 0.0293]);
        assert_eq!(inst.exit_init(), OK);
        let vr = inst.fmu.vrs(&["z_fl", "z_rr"]);
        let out = inst.fmu.vrs(&["y", "theta_x", "theta_z"]);
        let mut v = [0.0; 3];
        let mut peak: f64 = 0.0;
        let h = 0.001;
        for k in 0..10_000_000u64 {
            let t = k as f64 * h;
            // A washboard under the front-left wheel and a slower one at the rear right.
            let z = [
                0.005 * (2.0 * std::f64::consts::PI * 3.0 * t).sin(),
                0.003 * (t * 1.7).sin(),
            ];
            unsafe {
                assert_eq!(
                    (inst.fmu.f.set_real)(inst.c, vr.as_ptr(), 2, z.as_ptr()),
                    OK
                );
                assert_eq!((inst.fmu.f.do_step)(inst.c, t, h, 1), OK);
                if k % 1000 == 0 {
                    assert_eq!(
                        (inst.fmu.f.get_real)(inst.c, out.as_ptr(), 3, v.as_mut_ptr()),
                        OK
                    );
                    peak = peak.max(v[0].abs());
                    assert!(v.iter().all(|x| x.is_finite()), "step {k}: {v:?}");
                }
            }
        }
        (
            inst.reals(&["y", "y_dot", "theta_x", "theta_z", "F_fl", "N_rr"]),
            peak,
        )
    };
    let (first, peak) = run(&inst);
    // Bounded: a stable linear system driven by 5 mm never wanders past a few times the
    // initial displacement.
    assert!(peak < 0.05, "peak |y| {peak}");
    assert_eq!(inst.reset(), OK);
    let (second, _) = run(&inst);
    assert_eq!(first, second);
    println!("10,000,000 steps: finite, peak |y| = {peak:.5} m; after fmi2Reset the same run is bit-identical");
}

#[test]
fn eight_instances_on_eight_threads_equal_sequential_runs() {
    let fmu = fmu();
    let run = |fmu: &Fmu, k: usize| -> Vec<f64> {
        let inst = fmu.instantiate(&format!("thread{k}"), false).unwrap();
        inst.setup(0.0, None);
        inst.set_real(&["k_r", "y_0"], &[3000.0 + 250.0 * k as f64, 0.01]);
        if k % 2 == 1 {
            inst.set_integer(&["coupling"], &[2]);
        }
        assert_eq!(inst.exit_init(), OK);
        let mut out = vec![];
        for n in 0..20_000 {
            let t = n as f64 * 0.001;
            inst.set_real(&["z_fl"], &[0.004 * (20.0 * t).sin()]);
            assert_eq!(inst.do_step(t, 0.001), OK);
            if n % 100 == 0 {
                out.extend(inst.reals(&OUTPUTS));
            }
        }
        out
    };
    let sequential: Vec<Vec<f64>> = (0..8).map(|k| run(&fmu, k)).collect();
    let parallel: Vec<Vec<f64>> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..8)
            .map(|k| {
                let fmu = &fmu;
                sc.spawn(move || run(fmu, k))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(sequential, parallel);
    assert_ne!(sequential[0], sequential[2], "the instances differ in k_r");
    println!("8 instances on 8 threads: bit-identical to sequential runs");
}

/// The test build with the panic-injection feature (tests/run_all.sh builds it).
fn panic_fmu() -> Fmu {
    let lib = random::panic_library("MARS_ROVER_PANIC_SO", "panic-injection", "panic-injection");
    Fmu::load_with(&host::default_dir(), Some(&lib)).unwrap()
}

#[test]
fn a_panic_in_any_export_becomes_fmi2fatal_and_never_crosses_the_boundary() {
    let fmu = panic_fmu();
    // fmi2Instantiate: a null instance, with the panic logged.
    let err = fmu
        .instantiate("panic:fmi2Instantiate", true)
        .err()
        .expect("null instance");
    assert!(
        err.lock()
            .unwrap()
            .iter()
            .any(|m| m.0 == host::ERROR && m.2.contains("injected panic")),
        "{:?}",
        err.lock().unwrap()
    );
    // Every export that takes an instance; the panic is injected before any argument is used.
    type Call = unsafe fn(&Instance) -> i32;
    let calls: [(&str, Call); 42] = [
        ("fmi2SetDebugLogging", |i| unsafe {
            (i.fmu.f.set_debug_logging)(i.c, 1, 0, std::ptr::null())
        }),
        ("fmi2SetupExperiment", |i| i.setup(0.0, None)),
        ("fmi2EnterInitializationMode", |i| i.setup(0.0, None)),
        ("fmi2ExitInitializationMode", |i| i.init(0.0)),
        ("fmi2Terminate", |i| i.terminate()),
        ("fmi2Reset", |i| i.reset()),
        ("fmi2GetReal", |i| i.get_real(&["y"]).0),
        ("fmi2GetInteger", |i| i.get_integer(&["coupling"]).0),
        ("fmi2GetBoolean", |i| i.get_boolean(&["lift_off"]).0),
        ("fmi2GetString", |i| unsafe {
            (i.fmu.f.get_string)(i.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        ("fmi2SetReal", |i| i.set_real(&["z_fl"], &[0.01])),
        ("fmi2SetInteger", |i| i.set_integer(&["coupling"], &[2])),
        ("fmi2SetBoolean", |i| unsafe {
            (i.fmu.f.set_boolean)(i.c, std::ptr::null(), 0, std::ptr::null())
        }),
        ("fmi2SetString", |i| unsafe {
            (i.fmu.f.set_string)(i.c, std::ptr::null(), 0, std::ptr::null())
        }),
        ("fmi2GetFMUstate", |i| i.get_state().0),
        ("fmi2SetFMUstate", |i| i.set_state(std::ptr::null_mut())),
        ("fmi2FreeFMUstate", |i| i.free_state(std::ptr::null_mut())),
        ("fmi2SerializedFMUstateSize", |i| unsafe {
            (i.fmu.f.serialized_fmu_state_size)(i.c, std::ptr::null_mut(), std::ptr::null_mut())
        }),
        ("fmi2SerializeFMUstate", |i| unsafe {
            (i.fmu.f.serialize_fmu_state)(i.c, std::ptr::null_mut(), std::ptr::null_mut(), 0)
        }),
        ("fmi2DeSerializeFMUstate", |i| i.deserialize(&[1, 2, 3]).0),
        ("fmi2GetDirectionalDerivative", |i| {
            i.directional(&["y_dot"], &["z_fl"], &[1.0]).0
        }),
        ("fmi2SetRealInputDerivatives", |i| {
            i.set_input_derivatives(&["z_fl"], &[1.0])
        }),
        ("fmi2GetRealOutputDerivatives", |i| {
            i.output_derivatives(&["y"]).0
        }),
        ("fmi2DoStep", |i| i.do_step(0.0, 0.01)),
        ("fmi2CancelStep", |i| unsafe { (i.fmu.f.cancel_step)(i.c) }),
        ("fmi2GetStatus", |i| unsafe {
            (i.fmu.f.get_status)(i.c, 0, &mut 0)
        }),
        ("fmi2GetRealStatus", |i| unsafe {
            (i.fmu.f.get_real_status)(i.c, 2, &mut 0.0)
        }),
        ("fmi2GetIntegerStatus", |i| unsafe {
            (i.fmu.f.get_integer_status)(i.c, 0, &mut 0)
        }),
        ("fmi2GetBooleanStatus", |i| unsafe {
            (i.fmu.f.get_boolean_status)(i.c, 3, &mut 0)
        }),
        ("fmi2GetStringStatus", |i| unsafe {
            (i.fmu.f.get_string_status)(i.c, 1, &mut std::ptr::null())
        }),
        ("fmi2EnterEventMode", |i| i.enter_event()),
        ("fmi2NewDiscreteStates", |i| i.new_discrete().0),
        ("fmi2EnterContinuousTimeMode", |i| i.enter_continuous()),
        ("fmi2CompletedIntegratorStep", |i| i.completed_step().0),
        ("fmi2SetTime", |i| i.set_time(0.0)),
        ("fmi2SetContinuousStates", |i| i.set_states(&[0.0; 7])),
        ("fmi2GetDerivatives", |i| i.derivatives(7).0),
        ("fmi2GetEventIndicators", |i| i.indicators(6).0),
        ("fmi2GetContinuousStates", |i| i.states(7).0),
        ("fmi2GetNominalsOfContinuousStates", |i| i.nominals(7).0),
        // A second round on the main paths, after a normal start.
        ("fmi2DoStep", |i| {
            let _ = i.init(0.0);
            i.do_step(0.0, 0.01)
        }),
        ("fmi2GetReal", |i| {
            let _ = i.init(0.0);
            i.get_real(&["y"]).0
        }),
    ];
    for (name, call) in calls {
        let inst = fmu.instantiate(&format!("panic:{name}"), false).unwrap();
        assert_eq!(unsafe { call(&inst) }, FATAL, "{name}");
        assert!(
            inst.messages()
                .iter()
                .any(|m| m.0 == FATAL && m.2.contains("injected panic")),
            "{name}: {:?}",
            inst.messages()
        );
        // Fatal is final: every later call answers fmi2Fatal; freeing still works.
        assert_eq!(inst.do_step(0.0, 0.01), FATAL);
        assert_eq!(inst.get_real(&["y"]).0, FATAL);
    }
    // An instance that does not ask for a panic works normally in the same build.
    let ok = fmu.instantiate("plain", false).unwrap();
    assert_eq!(ok.init(0.0), OK);
    assert_eq!(ok.do_step(0.0, 0.01), OK);
    println!(
        "injected panics: fmi2Instantiate and {} calls of the {} exports that take an instance: \
         each became fmi2Fatal (or a null instance) with the panic logged; the host went on",
        calls.len(),
        40 // all 44 exports but fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate, fmi2FreeInstance
    );
}

#[test]
fn foreign_and_future_version_states_are_refused_with_a_reason() {
    let rover = fmu();
    let terrain =
        Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("the built Terrain FMU");
    let r = rover.instantiate("rover", false).unwrap();
    assert_eq!(r.init(0.0), OK);
    let t = terrain.instantiate("terrain", false).unwrap();
    assert_eq!(t.init(0.0), OK);
    let (_, ts) = t.get_state();
    let terrain_bytes = t.serialize(ts).unwrap();
    let (_, rs) = r.get_state();
    let good = r.serialize(rs).unwrap();

    // A terrain state offered to the rover.
    let (st, s) = r.deserialize(&terrain_bytes);
    assert_eq!(st, ERROR);
    assert!(s.is_null());
    assert!(
        r.last_message().contains("model 'Terrain'"),
        "{}",
        r.last_message()
    );
    assert_eq!(r.set_state(rs), OK);

    // The same bytes with a later format version and a valid checksum.
    let mut future = good.clone();
    future[8..16].copy_from_slice(&3u64.to_le_bytes());
    let n = future.len() - 8;
    let sum = fnv1a64(&future[..n]);
    future[n..].copy_from_slice(&sum.to_le_bytes());
    let (st, s) = r.deserialize(&future);
    assert_eq!(st, ERROR);
    assert!(s.is_null());
    assert!(
        r.last_message().contains("version 3"),
        "{}",
        r.last_message()
    );
    assert_eq!(r.set_state(rs), OK);

    // Our own checksum matches the FMU's: the intact buffer, re-summed, is accepted.
    let mut same = good.clone();
    let sum = fnv1a64(&same[..n]);
    same[n..].copy_from_slice(&sum.to_le_bytes());
    assert_eq!(same, good);
    let (st, s) = r.deserialize(&same);
    assert_eq!(st, OK);
    assert_eq!(r.free_state(s), OK);
}
/// answered fmi2Fatal.
#[test]
fn the_terrain_seed_reads_back_through_fmi2_get_integer() {
    let terrain =
        Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("the built Terrain FMU");
    let t = terrain.instantiate("seed", false).unwrap();
    assert_eq!(t.setup(0.0, None), OK);
    assert_eq!(
        t.get_integer(&["seed"]),
        (OK, vec![1]),
        "{}",
        t.last_message()
    );
    assert_eq!(t.set_integer(&["seed", "profile"], &[987_654, 5]), OK);
    assert_eq!(t.get_integer(&["seed", "profile"]), (OK, vec![987_654, 5]));
    assert_eq!(t.exit_init(), OK);
    assert_eq!(t.do_step(0.0, 0.01), OK);
    assert_eq!(t.get_integer(&["profile", "seed"]), (OK, vec![5, 987_654]));
}

/// Found by the FMU-state fuzzer (fuzz/): an initialised rover state with its `initialized`
/// flag cleared (checksum made right) was accepted; the instance then showed the outputs of
/// the carried rover, which its own serialization dropped, so a state saved from it continued
/// differently. Such a state is refused now.
#[test]
fn an_uninitialised_rover_state_that_carries_a_rover_is_refused() {
    let fmu = fmu();
    let d = fsm::Description::parse(&fmu.xml);
    let inst = fmu.instantiate("flag", false).unwrap();
    let (_, fresh) = inst.get_state();
    let fresh = inst.serialize(fresh).unwrap();
    inst.setup(0.0, None);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
    let (_, s) = inst.get_state();
    let good = inst.serialize(s).unwrap();
    // The frame (magic, version, identifier, GUID, payload length), the instance's part of
    // the payload (machine state, interface, times, stop flag, the model's length), then the model's
    // parameters (Real 8 bytes, Integer and Enumeration 4) and its `initialized` byte.
    let id_len = u64::from_le_bytes(good[16..24].try_into().unwrap()) as usize;
    let guid_at = 24 + id_len;
    let guid_len = u64::from_le_bytes(good[guid_at..guid_at + 8].try_into().unwrap()) as usize;
    let model_at = guid_at + 8 + guid_len + 8 + 35 + 8;
    let params: usize = d
        .vars
        .iter()
        .filter(|v| v.causality == "parameter")
        .map(|v| if v.ty == fsm::Ty::Real { 8 } else { 4 })
        .sum();
    let flag = model_at + params;
    assert_eq!((fresh[flag], good[flag]), (0, 1), "the initialized byte");
    let mut b = good.clone();
    b[flag] = 0;
    let n = b.len() - 8;
    let sum = fnv1a64(&b[..n]);
    b[n..].copy_from_slice(&sum.to_le_bytes());
    let (st, p) = inst.deserialize(&b);
    assert_eq!(st, ERROR, "accepted an uninitialised state with a rover");
    assert!(p.is_null());
    assert!(
        inst.last_message()
            .contains("uninitialised state with a rover"),
        "{}",
        inst.last_message()
    );
    assert_eq!(inst.set_state(s), OK);
}

/// Found by the call-sequence fuzzer (fuzz/): the terrain accepted fmi2DoStep with h = 0 or
/// h < 0 (the layer's fast path leaves the step size to the model, and the terrain did not
/// check it), moving its time backwards. Both models refuse it now, naming the argument.
#[test]
fn a_step_size_of_zero_or_less_is_refused_by_both_models() {
    let rover = fmu();
    let terrain =
        Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("the built Terrain FMU");
    for f in [&rover, &terrain] {
        let inst = f.instantiate("h", false).unwrap();
        assert_eq!(inst.init(0.0), OK);
        assert_eq!(inst.do_step(0.0, 0.01), OK);
        let (_, saved) = inst.get_state();
        for h in [0.0, -0.0, -0.01, -1e300] {
            assert_eq!(inst.do_step(0.01, h), ERROR, "h = {h}");
            assert!(
                inst.last_message().contains("communicationStepSize"),
                "{}",
                inst.last_message()
            );
            assert_eq!(inst.set_state(saved), OK);
            let mut t = f64::NAN;
            unsafe { (f.f.get_real_status)(inst.c, 2, &mut t) };
            assert_eq!(t, 0.01, "the time after a refused step of {h}");
        }
        assert_eq!(inst.free_state(saved), OK);
    }
}

/// Found by the string-argument fuzzer (fuzz/): a resourceLocation with "%+1" was decoded as
/// the byte 0x01 (u8::from_str_radix takes a sign); a percent escape is two hex digits.
#[test]
fn a_percent_escape_is_two_hex_digits() {
    let fmu = fmu();
    for (uri, path) in [
        ("file:///a%2Fb%20c", Some("/a/b c")),
        ("file:///a%+1b", None),
        ("file:///a%-1b", None),
        ("file:///a%1", None),
    ] {
        let inst = fmu
            .instantiate_with("res", &fmu.guid, Some(uri), 1, true)
            .unwrap();
        let first = inst.messages()[0].2.clone();
        match path {
            Some(p) => assert_eq!(first, format!("fmi2Instantiate: resources at {p}")),
            None => assert!(first.contains("invalid percent escape"), "{uri}: {first}"),
        }
    }
}

/// Found by the FMU-state fuzzer (fuzz/): a parameter many orders of magnitude off (a
/// subnormal number in a crafted state) made the eigenvalue iteration of the modal data run
/// forever inside fmi2GetReal, and the matrix exponential of a step square without end.
/// Extreme finite parameters now get an answer from every read and step, whatever it is.
#[test]
fn extreme_parameters_get_an_answer_from_every_read() {
    let fmu = fmu();
    let d = fsm::Description::parse(&fmu.xml);
    let reals: Vec<&str> = d
        .vars
        .iter()
        .filter(|v| v.ty == fsm::Ty::Real && v.causality != "input")
        .map(|v| v.name.as_str())
        .collect();
    let params: Vec<&str> = d
        .vars
        .iter()
        .filter(|v| v.ty == fsm::Ty::Real && v.causality == "parameter")
        .map(|v| v.name.as_str())
        .collect();
    let started = std::time::Instant::now();
    let mut answers = [0usize; 5];
    for p in &params {
        for x in [5e-324, 1.5e-320, 1e-300, 1e300, f64::MAX, -1e300] {
            let inst = fmu.instantiate("extreme", false).unwrap();
            assert_eq!(inst.setup(0.0, None), OK);
            assert_eq!(inst.set_real(&[p], &[x]), OK, "{p} = {x}");
            let (st, _) = inst.get_real(&reals);
            assert!(st == OK || st == ERROR, "{p} = {x}: {st}");
            answers[st as usize] += 1;
            // fmi2Warning, where initialisation or the step left a roll or pitch angle beyond
            // the small-angle limit (0.2 rad): an answer too.
            let beyond = || {
                inst.reals(&["theta_x", "theta_z"])
                    .iter()
                    .any(|a| a.abs() > 0.2)
            };
            // And a step: its matrix exponential squared without end for an overflowing norm.
            let st = inst.exit_init();
            assert!(
                st == OK || st == ERROR || (st == WARNING && beyond()),
                "{p} = {x}: fmi2ExitInitializationMode {st}"
            );
            if st != ERROR {
                let st = inst.do_step(0.0, 0.01);
                assert!(
                    st == OK || st == ERROR || (st == WARNING && beyond()),
                    "{p} = {x}: step {st}"
                );
                answers[st as usize] += 1;
            }
        }
    }
    println!(
        "extreme parameters: {} reads and the steps after them answered in {:.2} s (OK {}, \
         Warning {}, Error {})",
        params.len() * 6,
        started.elapsed().as_secs_f64(),
        answers[0],
        answers[1],
        answers[3]
    );
}

/// Found by the FMU-state fuzzer (fuzz/): the euler solver with a tiny solver_step took
/// h / solver_step internal steps, so a step of 10 ms at solver_step = 1e-300 never returned.
/// A step that would take more than 10^6 internal steps is refused, naming solver_step, under
/// either contact law. (At 10^7 a unilateral euler step at solver_step = 1e-9 took about 18 s
/// in the instrumented fuzz build, and the FMU-state target timed out on it.)
#[test]
fn an_euler_step_of_unbounded_work_is_refused() {
    let fmu = fmu();
    for contact in [1, 2] {
        let euler = |name: &str, dt: f64| {
            let inst = fmu.instantiate(name, false).unwrap();
            assert_eq!(inst.setup(0.0, None), OK);
            assert_eq!(inst.set_integer(&["solver", "contact"], &[2, contact]), OK);
            assert_eq!(inst.set_real(&["solver_step"], &[dt]), OK);
            assert_eq!(inst.exit_init(), OK, "{}", inst.last_message());
            inst
        };
        // Just past the bound (10 ms at 9.99e-9 s is 1.001e6 internal steps), and far past it.
        for dt in [1e-300, 9.99e-9] {
            let inst = euler("euler", dt);
            let y = inst.get_real(&["y"]).1;
            assert_eq!(inst.do_step(0.0, 0.01), ERROR);
            assert!(
                inst.last_message().contains("solver_step"),
                "{}",
                inst.last_message()
            );
            assert_eq!(inst.get_real(&["y"]).1, y, "contact {contact}");
        }
        // Within the bound the step runs: 10 ms at 1.0001e-8 s is 999,901 internal steps.
        let ok = euler("euler-ok", 1.0001e-8);
        assert_eq!(ok.do_step(0.0, 0.01), OK, "{}", ok.last_message());
    }
}
