//! Robustness of the FMI 3.0 boundary, through the built libraries as a native FMI 3.0 host sees
//! them: random call sequences against the reference FMI 3.0 state machines
//! (hosts/src/fsm.rs), mutated serialized FMU states, and a panic injected into every export
//! that takes an instance. Each test prints its figures (`--nocapture`).
//!
//! Run with `cargo test --release --test robustness3` after `cargo run --release -p fmu_build`
//! (and, for the panics, the test-only build of tests/run_all.sh).

use fmi_hosts::fsm::{Call3, Clock3, Description, Iface, Ty, Var, S};
use fmi_hosts::host3::{default_dir3, Fmu3, Inst3, ERROR, FATAL, OK, WARNING};
use fmi_hosts::random::{fnv1a64, value_for, Rng};
use fmi_hosts::{host3, random};
use std::ffi::{c_char, c_int, c_void};

type Unary = unsafe extern "C" fn(*mut c_void) -> c_int;
type GetF64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> c_int;
type SetF64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const f64, usize) -> c_int;
type GetI32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut i32, usize) -> c_int;
type SetI32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i32, usize) -> c_int;
type GetI64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut i64, usize) -> c_int;
type SetI64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i64, usize) -> c_int;
type GetU8 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut u8, usize) -> c_int;
type SetU8 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const u8, usize) -> c_int;
type GetF32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f32, usize) -> c_int;
type Array = unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int;
type Jacobian = unsafe extern "C" fn(
    *mut c_void,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> c_int;

/// The exports the random sequences call, looked up once.
struct F3 {
    enter_init: unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> c_int,
    exit_init: Unary,
    terminate: Unary,
    reset: Unary,
    enter_event: Unary,
    enter_continuous: Unary,
    enter_step: Unary,
    absent: [(&'static str, Unary); 3],
    get_f64: GetF64,
    set_f64: SetF64,
    get_i32: GetI32,
    set_i32: SetI32,
    get_i64: GetI64,
    set_i64: SetI64,
    get_bool: GetU8,
    set_bool: SetU8,
    get_f32: GetF32,
    get_state: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    set_state: unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int,
    free_state: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    debug_logging: unsafe extern "C" fn(*mut c_void, u8, usize, *const *const c_char) -> c_int,
    n_dependencies: unsafe extern "C" fn(*mut c_void, u32, *mut usize) -> c_int,
    dependencies: unsafe extern "C" fn(
        *mut c_void,
        u32,
        *mut usize,
        *mut u32,
        *mut usize,
        *mut c_int,
        usize,
    ) -> c_int,
    directional: Jacobian,
    adjoint: Jacobian,
    update: unsafe extern "C" fn(
        *mut c_void,
        *mut u8,
        *mut u8,
        *mut u8,
        *mut u8,
        *mut u8,
        *mut f64,
    ) -> c_int,
    completed: unsafe extern "C" fn(*mut c_void, u8, *mut u8, *mut u8) -> c_int,
    set_time: unsafe extern "C" fn(*mut c_void, f64) -> c_int,
    set_states: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> c_int,
    states: Array,
    derivatives: Array,
    indicators: Array,
    nominals: Array,
    n_states: unsafe extern "C" fn(*mut c_void, *mut usize) -> c_int,
    n_indicators: unsafe extern "C" fn(*mut c_void, *mut usize) -> c_int,
    do_step: unsafe extern "C" fn(
        *mut c_void,
        f64,
        f64,
        u8,
        *mut u8,
        *mut u8,
        *mut u8,
        *mut f64,
    ) -> c_int,
    output_derivatives:
        unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i32, *mut f64, usize) -> c_int,
}

impl F3 {
    fn of(f: &Fmu3) -> F3 {
        F3 {
            enter_init: f.sym("fmi3EnterInitializationMode"),
            exit_init: f.sym("fmi3ExitInitializationMode"),
            terminate: f.sym("fmi3Terminate"),
            reset: f.sym("fmi3Reset"),
            enter_event: f.sym("fmi3EnterEventMode"),
            enter_continuous: f.sym("fmi3EnterContinuousTimeMode"),
            enter_step: f.sym("fmi3EnterStepMode"),
            absent: [
                "fmi3EnterConfigurationMode",
                "fmi3ExitConfigurationMode",
                "fmi3EvaluateDiscreteStates",
            ]
            .map(|n| (n, f.sym(n))),
            get_f64: f.sym("fmi3GetFloat64"),
            set_f64: f.sym("fmi3SetFloat64"),
            get_i32: f.sym("fmi3GetInt32"),
            set_i32: f.sym("fmi3SetInt32"),
            get_i64: f.sym("fmi3GetInt64"),
            set_i64: f.sym("fmi3SetInt64"),
            get_bool: f.sym("fmi3GetBoolean"),
            set_bool: f.sym("fmi3SetBoolean"),
            get_f32: f.sym("fmi3GetFloat32"),
            get_state: f.sym("fmi3GetFMUState"),
            set_state: f.sym("fmi3SetFMUState"),
            free_state: f.sym("fmi3FreeFMUState"),
            debug_logging: f.sym("fmi3SetDebugLogging"),
            n_dependencies: f.sym("fmi3GetNumberOfVariableDependencies"),
            dependencies: f.sym("fmi3GetVariableDependencies"),
            directional: f.sym("fmi3GetDirectionalDerivative"),
            adjoint: f.sym("fmi3GetAdjointDerivative"),
            update: f.sym("fmi3UpdateDiscreteStates"),
            completed: f.sym("fmi3CompletedIntegratorStep"),
            set_time: f.sym("fmi3SetTime"),
            set_states: f.sym("fmi3SetContinuousStates"),
            states: f.sym("fmi3GetContinuousStates"),
            derivatives: f.sym("fmi3GetContinuousStateDerivatives"),
            indicators: f.sym("fmi3GetEventIndicators"),
            nominals: f.sym("fmi3GetNominalsOfContinuousStates"),
            n_states: f.sym("fmi3GetNumberOfContinuousStates"),
            n_indicators: f.sym("fmi3GetNumberOfEventIndicators"),
            do_step: f.sym("fmi3DoStep"),
            output_derivatives: f.sym("fmi3GetOutputDerivatives"),
        }
    }
}

fn rover3() -> Fmu3 {
    Fmu3::load(&default_dir3("MarsRover"))
        .expect("the built FMU (cargo run --release -p fmu_build)")
}

fn terrain3() -> Fmu3 {
    Fmu3::load(&default_dir3("Terrain")).expect("the built FMU (cargo run --release -p fmu_build)")
}

/// An instance of interface `i` (co-simulation with event mode also allows early return).
fn make<'a>(fmu: &'a Fmu3, i: Iface, name: &str) -> Inst3<'a> {
    match i {
        Iface::ModelExchange => fmu.me(name),
        Iface::CoSimulation { event_mode } => fmu.cs(name, event_mode, event_mode),
    }
    .unwrap_or_else(|log| panic!("{name}: {:?}", log.lock().unwrap()))
}

/// The getter of a variable's own FMI 3.0 type: 0 Float64, 1 Int32, 2 Int64 (the
/// Enumerations), 3 Boolean.
fn own_type(v: &Var) -> usize {
    match v.ty {
        Ty::Real => 0,
        Ty::Integer => 1,
        Ty::Enumeration(_) => 2,
        _ => 3,
    }
}

/// One value through the getter of type `t` (4: Float32, a type the model has none of).
unsafe fn get_one(f: &F3, c: *mut c_void, t: usize, vr: u32) -> (i32, f64) {
    unsafe {
        match t {
            0 => {
                let mut v = f64::NAN;
                ((f.get_f64)(c, &vr, 1, &mut v, 1), v)
            }
            1 => {
                let mut v = 0;
                ((f.get_i32)(c, &vr, 1, &mut v, 1), v as f64)
            }
            2 => {
                let mut v = 0;
                ((f.get_i64)(c, &vr, 1, &mut v, 1), v as f64)
            }
            3 => {
                let mut v = 7;
                let st = (f.get_bool)(c, &vr, 1, &mut v, 1);
                assert!(st != OK || v <= 1, "fmi3Boolean {v}");
                (st, v as f64)
            }
            _ => {
                let mut v = 0.0f32;
                ((f.get_f32)(c, &vr, 1, &mut v, 1), v as f64)
            }
        }
    }
}

/// One value through the setter of type `t`.
unsafe fn set_one(f: &F3, c: *mut c_void, t: usize, vr: u32, x: f64) -> i32 {
    unsafe {
        match t {
            0 => (f.set_f64)(c, &vr, 1, &x, 1),
            1 => (f.set_i32)(c, &vr, 1, &(x as i32), 1),
            2 => (f.set_i64)(c, &vr, 1, &(x as i64), 1),
            _ => (f.set_bool)(c, &vr, 1, &(x as u8), 1),
        }
    }
}

/// The calls of the random sequences (those of both interfaces on an instance of either).
const OPS: u64 = 36;

/// Where the FMU answers a call that the standard does not list for the state, as FMI 2.0
/// allows it or as it harms nothing: fmi3EnterEventMode and fmi3SetTime in model exchange's
/// Event Mode; fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators outside
/// model exchange's Instantiated and Event Mode. Such calls are not drawn, so that every drawn
/// call has the standard's answer. (Neither are sets of the continuous states by fmi3SetFloat64
/// in model exchange, which the FMU refuses: fmi3SetContinuousStates sets them.)
fn lenient(s: S, i: Iface, c: Call3) -> bool {
    match c {
        Call3::EnterEvent | Call3::SetTime => i == Iface::ModelExchange && s == S::Event,
        Call3::Counts => !s.allows3(i, c),
        _ => false,
    }
}

/// The call of op, for the draws.
fn call_of(op: u64) -> Call3 {
    use Call3::*;
    match op {
        0 => EnterInit,
        1 => ExitInit,
        2 => Terminate,
        3 => Reset,
        4..=6 => Get,
        7..=10 => Set,
        11..=14 => Anywhere,
        15 => Jacobian,
        16 => EnterEvent,
        17 => UpdateDiscrete,
        18 => EnterContinuous,
        19 | 20 => SetTime,
        36 | 37 => Set,
        21 => SetStates,
        22 => CompletedStep,
        23..=25 => GetStates,
        26 => GetNominals,
        27 => Counts,
        28..=30 | 38 => DoStep,
        31 => EnterStep,
        32 => GetOutputDerivatives,
        33 => Absent,
        _ => Anywhere,
    }
}

/// A call that moves the machine on from state s, so that every state is visited often.
fn onward(s: S, i: Iface, saved: bool, rng: &mut Rng) -> u64 {
    match (s, i) {
        (S::Instantiated, _) => [0, 0, 0, 36, 37][rng.below(5) as usize],
        (S::Init, _) => 1,
        (S::Terminated, _) if saved && rng.below(2) == 0 => 12,
        (S::Terminated, _) => 3,
        (S::Event, Iface::ModelExchange) => [17, 17, 18][rng.below(3) as usize],
        (S::Continuous, _) => [16, 19, 21, 22, 22][rng.below(5) as usize],
        (S::Event, _) => [17, 31, 31][rng.below(3) as usize],
        (S::Step, Iface::CoSimulation { event_mode: true }) => {
            [16, 38, 38, 38][rng.below(4) as usize]
        }
        _ => 38,
    }
}

/// 100,000 random calls on an instance of one FMU and interface, drawing the variables from all
/// declared ones and the calls from both interfaces (one of the other interface's calls one
/// time in eight it is drawn), each answer as the FMI 3.0 reference predicts; `out` is a
/// Float64 output (fmi3GetOutputDerivatives, the Jacobians' unknown).
fn random_calls(fmu: &Fmu3, name: &str, i: Iface, out: &str, seed: u64) {
    let d = Description::parse3(&fmu.xml);
    let vars = &d.vars;
    let f = F3::of(fmu);
    let inst = make(fmu, i, "random");
    let c = inst.c;
    // A state of another interface: refused (and, being fmi3Error, ends in Terminated).
    let foreign = {
        let other = match i {
            Iface::ModelExchange => make(fmu, Iface::CoSimulation { event_mode: false }, "other"),
            Iface::CoSimulation { event_mode: false } => {
                // A co-simulation state saved in Event Mode, which this instance does not use.
                let o = make(fmu, Iface::CoSimulation { event_mode: true }, "other");
                assert_eq!(o.init(0.0), OK);
                o
            }
            Iface::CoSimulation { .. } => make(fmu, Iface::ModelExchange, "other"),
        };
        let p = other.save();
        other.serialize(p)
    };
    let states: Vec<usize> = d
        .vars
        .iter()
        .filter_map(|v| v.derivative.map(|k| k - 1))
        .collect();
    let (nx, ni) = (states.len(), d.event_indicators);
    let vr_out = fmu.vr(out);
    let input = vars.iter().find(|v| v.causality == "input").map(|v| v.vr);
    let index = |name: &str| vars.iter().position(|v| v.name == name);
    let drop = index("y_0").zip(index("contact"));
    let mut rng = Rng(seed);
    let mut s = S::Instantiated;
    let mut clock = Clock3::FRESH;
    // eventHandlingNeeded from the last step: the importer enters Event Mode next.
    let mut pending_event = false;
    let mut saved: Vec<(*mut c_void, S, Clock3)> = vec![];
    let (mut got_read, mut got_set) = (vec![0usize; vars.len()], vec![0usize; vars.len()]);
    let calls = 100_000;
    let mut counts = [0usize; 5];
    let (mut early, mut skipped) = (0usize, 0usize);
    let mut visits = std::collections::HashMap::new();
    let count = |rng: &mut Rng, n: usize| match rng.below(8) {
        0 => n + 1,
        1 if n > 0 => n - 1,
        _ => n,
    };
    let mut n = 0;
    while n < calls {
        let mut op = rng.below(OPS);
        // (Out of Terminated more often: most of its calls are refused.)
        if rng.below(3) == 0 || (s == S::Terminated && rng.below(2) == 0) {
            op = onward(s, i, !saved.is_empty(), &mut rng);
        }
        // Calls of the other interface, or of what the FMU does not have, one time in eight.
        let other = match i {
            Iface::ModelExchange => matches!(op, 28..=32),
            Iface::CoSimulation { .. } => matches!(op, 18..=27),
        };
        if (other || op == 33) && rng.below(8) != 0 {
            continue;
        }
        if matches!(op, 12 | 13) && saved.is_empty() {
            op = 11;
        }
        if pending_event && matches!(op, 28..=30 | 38) {
            op = 16;
        }
        let mut call = call_of(op);
        if lenient(s, i, call) {
            skipped += 1;
            continue;
        }
        *visits.entry(s).or_insert(0usize) += 1;
        let x = rng.unit();
        let mut valid = true;
        let mut to = clock.t;
        let mut restores = None;
        let got;
        unsafe {
            match op {
                0 => {
                    // A valid start mostly; sometimes one that is not finite, or a stop before it.
                    let how = rng.below(8);
                    let (start, stop) = match how {
                        0 => (f64::NAN, None),
                        1 => (0.0, Some(-1.0)),
                        2 => (0.0, Some(1e9)),
                        _ => (0.0, None),
                    };
                    valid = how >= 2;
                    got =
                        (f.enter_init)(c, 0, 0.0, start, stop.is_some() as u8, stop.unwrap_or(0.0));
                    to = start;
                }
                1 => got = (f.exit_init)(c),
                2 => got = (f.terminate)(c),
                3 => got = (f.reset)(c),
                4..=6 => {
                    // A variable's own getter; sometimes another type's, which refuses it.
                    let k = rng.below(vars.len() as u64) as usize;
                    let v = &vars[k];
                    let own = own_type(v);
                    let t = if rng.below(4) == 0 {
                        (own + 1 + rng.below(4) as usize) % 5
                    } else {
                        own
                    };
                    let (st, value) = get_one(&f, c, t, v.vr);
                    valid = t == own;
                    got = st;
                    if got == OK {
                        got_read[k] += 1;
                        assert!(value.is_finite(), "call {n}: {} = {value}", v.name);
                        if v.name == "time" {
                            assert_eq!(value, clock.t, "call {n}: time");
                        }
                    }
                }
                7..=10 | 36 | 37 => {
                    // A random variable; or (36, 37) the rover 2 cm above its equilibrium (1.2 cm above touching the ground), or
                    // its unilateral contact: together it leaves the ground and lands (contact
                    // switches inside steps, early returns).
                    let k = match (op, drop) {
                        (36, Some((y0, _))) => y0,
                        (37, Some((_, contact))) => contact,
                        _ => rng.below(vars.len() as u64) as usize,
                    };
                    let v = &vars[k];
                    let own = own_type(v);
                    let mut bad = rng.below(4) == 0;
                    if op >= 36 && drop.is_some() {
                        bad = false;
                    }
                    let (t, x) = match value_for(v, bad, &mut rng) {
                        Some(_) if op == 36 && drop.is_some() => (own, 0.02),
                        Some(_) if op == 37 && drop.is_some() => (own, 2.0),
                        Some(x) => (own, x),
                        None if own == 1 => {
                            // An Int32 outside a 32-bit range is not expressible; another type.
                            (2, 1.0)
                        }
                        None => {
                            bad = false;
                            (own, value_for(v, false, &mut rng).unwrap_or(1.0))
                        }
                    };
                    let state = states.contains(&k);
                    if state && matches!(s, S::Event | S::Continuous) && i == Iface::ModelExchange {
                        // The standard lets model exchange set the continuous states in Event
                        // and Continuous-Time Mode; the FMU refuses (they are set with
                        // fmi3SetContinuousStates): not drawn.
                        skipped += 1;
                        continue;
                    }
                    valid = v.settable_in3(s, i, state) && !bad && t == own;
                    got = set_one(&f, c, t, v.vr, x);
                    if got == OK {
                        got_set[k] += 1;
                    }
                }
                11 => {
                    let mut p = std::ptr::null_mut();
                    got = (f.get_state)(c, &mut p);
                    if got == OK {
                        saved.push((p, s, clock));
                    }
                }
                12 => {
                    let (p, ps, pc) = saved[rng.below(saved.len() as u64) as usize];
                    got = (f.set_state)(c, p);
                    restores = Some((ps, pc));
                }
                13 => {
                    // Through the serialized bytes and a fresh state.
                    let (p, ps, pc) = saved[rng.below(saved.len() as u64) as usize];
                    let bytes = inst.serialize(p);
                    let (st, q) = inst.deserialize(&bytes);
                    assert_eq!(st, OK, "call {n}");
                    saved.push((q, ps, pc));
                    got = (f.set_state)(c, q);
                    restores = Some((ps, pc));
                }
                14 => {
                    let (st, q) = inst.deserialize(&foreign);
                    assert!(q.is_null(), "call {n}: a state for a foreign buffer");
                    valid = false;
                    got = st;
                }
                15 => {
                    // An output by an input (the Terrain has none: no knowns), directional or
                    // adjoint; sometimes a seed that is not finite.
                    let u = [vr_out];
                    let k: Vec<u32> = input.into_iter().collect();
                    let nan = !k.is_empty() && rng.below(8) == 0;
                    let seed = [if nan { f64::NAN } else { 1.0 }];
                    let mut r = [0.0];
                    let adjoint = rng.below(2) == 0;
                    let (ns, nr) = if adjoint { (1, k.len()) } else { (k.len(), 1) };
                    got = (if adjoint { f.adjoint } else { f.directional })(
                        c,
                        u.as_ptr(),
                        1,
                        k.as_ptr(),
                        k.len(),
                        seed.as_ptr(),
                        ns,
                        r.as_mut_ptr(),
                        nr,
                    );
                    valid = !nan;
                }
                16 => {
                    got = (f.enter_event)(c);
                    if got == OK {
                        pending_event = false;
                    }
                }
                17 => {
                    let mut b = [9u8; 5];
                    let mut next = f64::NAN;
                    got = (f.update)(
                        c, &mut b[0], &mut b[1], &mut b[2], &mut b[3], &mut b[4], &mut next,
                    );
                    if got == OK || got == WARNING {
                        assert_eq!(
                            (b[0], b[1], b[2]),
                            (0, 0, 0),
                            "call {n}: one update settles the model, no stop, fixed nominals"
                        );
                        assert!(b[3] <= 1 && b[4] <= 1);
                    }
                }
                18 => got = (f.enter_continuous)(c),
                19 | 20 => {
                    // Forward mostly; sometimes back: before the earliest, to it, or between
                    // it and now (past the last completed step); or not finite.
                    let earliest = clock.earliest();
                    let t = match rng.below(8) {
                        0 => earliest - 0.01 * x - 1e-9,
                        1 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.below(3) as usize],
                        2 if earliest.is_finite() => earliest,
                        3 if earliest.is_finite() => earliest + x * (clock.t - earliest),
                        _ => clock.t + 0.01 * x,
                    };
                    valid = clock.settable(t);
                    got = (f.set_time)(c, t);
                    to = t;
                }
                21 => {
                    let m = count(&mut rng, nx);
                    let mut xs: Vec<f64> = (0..m).map(|_| 0.01 * (rng.unit() - 0.5)).collect();
                    let nan = m > 0 && rng.below(8) == 0;
                    if nan {
                        let k = rng.below(m as u64) as usize;
                        xs[k] = f64::NAN;
                    }
                    valid = m == nx && !nan;
                    got = (f.set_states)(c, xs.as_ptr(), m);
                }
                22 => {
                    let (mut e, mut t) = (7u8, 7u8);
                    got = (f.completed)(c, 1, &mut e, &mut t);
                    if got == OK || got == WARNING {
                        assert_eq!((e, t), (0, 0), "call {n}: no step event, no stop");
                    }
                }
                23..=26 => {
                    let which = op - 23;
                    let expected = if which == 2 { ni } else { nx };
                    let m = count(&mut rng, expected);
                    let mut v = vec![f64::NAN; m];
                    let g = [f.states, f.derivatives, f.indicators, f.nominals][which as usize];
                    got = g(c, v.as_mut_ptr(), m);
                    valid = m == expected;
                    if got == OK {
                        assert!(v.iter().all(|x| x.is_finite()), "call {n}: {v:?}");
                        if which == 3 {
                            assert!(v.iter().all(|&x| x > 0.0), "call {n}: nominals {v:?}");
                        }
                    }
                }
                27 => {
                    let mut k = 99;
                    let states = rng.below(2) == 0;
                    got = (if states { f.n_states } else { f.n_indicators })(c, &mut k);
                    if got == OK {
                        assert_eq!(k, if states { nx } else { ni }, "call {n}");
                    }
                }
                28..=30 | 38 => {
                    // Valid steps mostly (always for 38, the onward step); sometimes a bad size
                    // or a gap.
                    let how = if op == 38 { 4 } else { rng.below(6) };
                    let h = match how {
                        0 => -x,
                        1 => 0.0,
                        2 => f64::NAN,
                        _ => 1e-4 + 0.05 * x,
                    };
                    let cp = if how == 3 { clock.t + 0.01 } else { clock.t };
                    valid = how >= 4;
                    let (mut ev, mut term, mut er, mut last) = (9u8, 9u8, 9u8, f64::NAN);
                    got = (f.do_step)(c, cp, h, 0, &mut ev, &mut term, &mut er, &mut last);
                    to = cp + h;
                    if got == OK || got == WARNING {
                        assert_eq!(term, 0, "call {n}: terminateSimulation");
                        let event_mode = i == Iface::CoSimulation { event_mode: true };
                        if er == 1 {
                            // Only where early return is allowed, inside the step, with an event
                            // to handle where Event Mode is used.
                            assert!(event_mode, "call {n}: an early return not allowed");
                            assert!(
                                last >= cp && last < cp + h,
                                "call {n}: {last} in [{cp}, {})",
                                cp + h
                            );
                            assert_eq!(ev, 1, "call {n}: an early return at an event");
                            early += 1;
                            to = last;
                            pending_event = true;
                        } else {
                            assert_eq!((er, ev, last), (0, 0, cp + h), "call {n}");
                        }
                    } else {
                        // A refused step leaves the time where it was.
                        assert_eq!(
                            last, clock.t,
                            "call {n}: lastSuccessfulTime of a refused step"
                        );
                    }
                }
                31 => got = (f.enter_step)(c),
                32 => {
                    let (vr, order) = ([vr_out], [1]);
                    let mut v = [0.0];
                    got = (f.output_derivatives)(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        v.as_mut_ptr(),
                        1,
                    );
                }
                33 => {
                    // Configuration Mode, fmi3EvaluateDiscreteStates; the accessors of the
                    // types the model has none of, for a declared variable; the clock
                    // functions.
                    let which = rng.below(3 + ABSENT_ACCESSORS.len() as u64 + 1) as usize;
                    if which < 3 {
                        got = (f.absent[which].1)(c);
                    } else if which < 3 + ABSENT_ACCESSORS.len() {
                        let (name, k) = ABSENT_ACCESSORS[which - 3];
                        let vr = [vars[rng.below(vars.len() as u64) as usize].vr];
                        got = call_with_one(fmu, c, name, k, &vr);
                    } else {
                        let (k, names) =
                            CLOCK_TIMING[rng.below(CLOCK_TIMING.len() as u64) as usize];
                        let name = names[rng.below(names.len() as u64) as usize];
                        got = call_with_zeros(fmu, c, name, k);
                    }
                }
                34 => {
                    // Every category off (no categories: all of them).
                    got = (f.debug_logging)(c, 0, 0, std::ptr::null());
                }
                _ => {
                    // Dependencies of a declared variable, or of an unknown value reference.
                    let unknown = rng.below(8) == 0;
                    let vr = if unknown {
                        10_000
                    } else {
                        vars[rng.below(vars.len() as u64) as usize].vr
                    };
                    let mut k = 0;
                    valid = !unknown;
                    got = (f.n_dependencies)(c, vr, &mut k);
                    if got == OK {
                        // And the dependencies themselves: declared variables, known kinds.
                        let (mut e, mut iv, mut ei, mut kinds) = (
                            vec![9usize; k],
                            vec![0u32; k],
                            vec![9usize; k],
                            vec![-1i32; k],
                        );
                        let st = (f.dependencies)(
                            c,
                            vr,
                            e.as_mut_ptr(),
                            iv.as_mut_ptr(),
                            ei.as_mut_ptr(),
                            kinds.as_mut_ptr(),
                            k,
                        );
                        assert_eq!(st, OK, "call {n}: {}", inst.last_error());
                        assert!(e.iter().chain(&ei).all(|&x| x == 0), "call {n}: scalars");
                        assert!(
                            iv.iter().all(|&w| vars.iter().any(|v| v.vr == w)),
                            "call {n}: {iv:?}"
                        );
                        // fmi3DependencyKind: independent 0, constant 1, fixed 2, tunable 3,
                        // discrete 4, dependent 5.
                        assert!(
                            kinds.iter().all(|&x| (0..=5).contains(&x)),
                            "call {n}: {kinds:?}"
                        );
                    }
                }
            }
        }
        if op == 14 {
            call = Call3::Anywhere;
        }
        let expected = if s.allows3(i, call) && valid {
            OK
        } else {
            ERROR
        };
        assert!(
            s.answers3(i, call, expected, got),
            "{name} ({i:?}), call {n}: op {op} ({call:?}) in state {s:?}: {got}, expected \
             {expected}: {}",
            inst.last_error()
        );
        counts[got as usize] += 1;
        match restores {
            Some((ps, pc)) if got == OK => (s, clock) = (ps, pc.restored()),
            _ => {
                s = s.after3(i, call, got);
                // (fmi3Warning: a step that did what fmi3OK says and reported a large angle.)
                if got == OK || got == WARNING {
                    clock = clock.after(call, to);
                }
            }
        }
        if s != S::Step {
            pending_event = false;
        }
        n += 1;
    }
    for (mut p, _, _) in saved {
        assert_eq!(unsafe { (f.free_state)(c, &mut p) }, OK);
    }
    for (k, v) in vars.iter().enumerate() {
        assert!(got_read[k] > 0, "{name}: {} was never read", v.name);
        let settable = matches!(v.causality.as_str(), "parameter" | "input");
        assert_eq!(
            got_set[k] > 0,
            settable,
            "{name}: {} set {} times",
            v.name,
            got_set[k]
        );
    }
    if drop.is_some() && i == (Iface::CoSimulation { event_mode: true }) {
        assert!(
            early > 0,
            "{name}: no step of the dropped rover returned early"
        );
    }
    for st in i.states() {
        assert!(
            visits.get(st).is_some_and(|&k| k > 100),
            "{name} ({i:?}): {st:?} visited {visits:?}"
        );
    }
    println!(
        "random FMI 3.0 calls on {name} ({i:?}): {calls} made, all answered as the reference \
         state machine predicts (OK {}, Error {}); {early} early returns; {skipped} draws the \
         FMU answers beyond the standard not made; each of its {} variables read {} to {} times; \
         calls in each state: {}",
        counts[0],
        counts[3],
        vars.len(),
        got_read.iter().min().unwrap(),
        got_read.iter().max().unwrap(),
        i.states()
            .iter()
            .map(|st| format!("{st:?} {}", visits.get(st).copied().unwrap_or(0)))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

const IFACES: [Iface; 3] = [
    Iface::CoSimulation { event_mode: false },
    Iface::CoSimulation { event_mode: true },
    Iface::ModelExchange,
];

#[test]
fn random_fmi3_call_sequences_get_the_answers_of_the_state_machine() {
    let (rover, terrain) = (rover3(), terrain3());
    for (fmu, name, out, seed) in [
        (&rover, "MarsRover", "y", 0x9e37_79b9_7f4a_7c15u64),
        (&terrain, "Terrain", "z_fl", 0x2545_f491_4f6c_dd1d),
    ] {
        for (k, i) in IFACES.into_iter().enumerate() {
            random_calls(fmu, name, i, out, seed ^ (k as u64 + 1));
        }
    }
}

/// The outputs the continuations compare.
const OUTPUTS: [&str; 6] = ["y", "theta_x_dot", "F_rr", "N_fl", "y_a", "time"];

/// A co-simulation continuation: 20 steps of 10 ms from where the instance is (from Event
/// Mode into Step Mode first), the outputs after each.
fn cs_continuation(inst: &Inst3, names: &[&str], event: bool) -> Vec<f64> {
    let mut out = vec![];
    if event {
        assert_eq!(inst.update().0, OK);
        assert_eq!(inst.unary("fmi3EnterStepMode"), OK);
    }
    for _ in 0..20 {
        let t = inst.get(&["time"])[0];
        let (st, ev, early, last) = inst.step(t, 0.01);
        assert_eq!((st, ev, early), (OK, false, false), "{}", inst.last_error());
        assert_eq!(last, t + 0.01);
        out.extend(inst.get(names));
    }
    out
}

/// A model-exchange continuation as an integrator drives it (from Event Mode into
/// Continuous-Time Mode first): states, derivatives, event indicators and outputs of 20
/// explicit Euler steps of 10 ms.
fn me_continuation(inst: &Inst3, event: bool) -> Vec<f64> {
    let mut out = vec![];
    if event {
        let (st, changed, _) = inst.update();
        assert_eq!(st, OK, "{}", inst.last_error());
        out.push(changed as u8 as f64);
        assert_eq!(inst.unary("fmi3EnterContinuousTimeMode"), OK);
    }
    let t0 = inst.get(&["time"])[0];
    let (mut e, mut stop) = (9u8, 9u8);
    let completed: unsafe extern "C" fn(*mut c_void, u8, *mut u8, *mut u8) -> c_int =
        inst.fmu.sym("fmi3CompletedIntegratorStep");
    for k in 1..=20 {
        let (st, mut x) = inst.array("fmi3GetContinuousStates", 7);
        assert_eq!(st, OK, "{}", inst.last_error());
        let (st, dx) = inst.array("fmi3GetContinuousStateDerivatives", 7);
        assert_eq!(st, OK, "{}", inst.last_error());
        let (st, z) = inst.array("fmi3GetEventIndicators", 6);
        assert_eq!(st, OK, "{}", inst.last_error());
        out.extend(x.iter().chain(&dx).chain(&z));
        out.extend(inst.get(&OUTPUTS));
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        assert_eq!(inst.set_time(t0 + k as f64 * 0.01), OK);
        assert_eq!(inst.set_states(&x), OK);
        assert_eq!(unsafe { completed(inst.c, 1, &mut e, &mut stop) }, OK);
        assert_eq!((e, stop), (0, 0));
    }
    out
}

/// 100,000 mutations of `good`, the serialization of `before` (a state of `inst`): each one
/// refused with no state handed out (fmi3Error), or intact and accepted; the state `before`
/// still restores the same continuation in the instance after all of them, and the intact
/// bytes the same in a second instance. Returns (refused, intact).
fn mutations(
    inst: &Inst3,
    other: &Inst3,
    before: *mut c_void,
    good: &[u8],
    continuation: &dyn Fn(&Inst3) -> Vec<f64>,
    seed: u64,
) -> (usize, usize) {
    let free: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int =
        inst.fmu.sym("fmi3FreeFMUState");
    assert_eq!(inst.restore(before), OK);
    let reference = continuation(inst);
    let (refused, intact) = random::deserialize_mutations(
        good,
        seed,
        (OK, ERROR),
        |_| {},
        |b| inst.deserialize(b),
        |mut s| assert_eq!(unsafe { free(inst.c, &mut s) }, OK),
    );
    // fmi3Error put the instance in Terminated; the standard's way on is to restore a state.
    assert_eq!(inst.restore(before), OK);
    assert_eq!(continuation(inst), reference);
    let (st, s) = other.deserialize(good);
    assert_eq!(st, OK);
    assert_eq!(other.restore(s), OK);
    assert_eq!(continuation(other), reference);
    (refused, intact)
}

#[test]
fn mutated_fmi3_states_are_refused_unless_intact_and_the_intact_continue_bit_for_bit() {
    let fmu = rover3();
    let start = |inst: &Inst3, contact: i64| {
        let enter: unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> c_int =
            inst.fmu.sym("fmi3EnterInitializationMode");
        assert_eq!(unsafe { enter(inst.c, 0, 0.0, 0.0, 0, 0.0) }, OK);
        assert_eq!(inst.set_enum(&[("contact", contact)]), OK);
        assert_eq!(
            inst.set(&[("y_0", 0.01), ("theta_z_0", 0.02), ("z_rr", 0.005)]),
            OK
        );
        assert_eq!(inst.unary("fmi3ExitInitializationMode"), OK);
    };
    let mut figures = vec![];
    let mut seed = 42;
    // Co-simulation, without and with Event Mode: a state after 37 steps; with Event Mode also
    // one saved in Event Mode at an input step. Without Event Mode under the default,
    // unilateral contact (the front pair starts in the air); with it under the bilateral law,
    // set explicitly: these fixed steps take no early return at a contact switch.
    for event_mode in [false, true] {
        let cs = fmu.cs("mutations", event_mode, event_mode).unwrap();
        let other = fmu.cs("restored", event_mode, event_mode).unwrap();
        start(&cs, if event_mode { 1 } else { 2 });
        if event_mode {
            assert_eq!(cs.update().0, OK);
            assert_eq!(cs.unary("fmi3EnterStepMode"), OK);
        }
        for k in 0..37 {
            let st = cs.step(k as f64 * 0.01, 0.01).0;
            assert_eq!(
                st,
                OK,
                "event mode {event_mode}, step {k}: {}",
                cs.last_error()
            );
        }
        let modes: &[&str] = if event_mode {
            &["Step Mode", "Event Mode"]
        } else {
            &["Step Mode"]
        };
        for &mode in modes {
            if mode == "Event Mode" {
                assert_eq!(cs.unary("fmi3EnterEventMode"), OK);
                assert_eq!(cs.set(&[("z_fl", 0.004)]), OK);
            }
            let before = cs.save();
            let good = cs.serialize(before);
            let event = mode == "Event Mode";
            let (refused, intact) = mutations(
                &cs,
                &other,
                before,
                &good,
                &|i| cs_continuation(i, &OUTPUTS, event),
                seed,
            );
            seed += 1;
            figures.push(format!(
                "co-simulation{} in {mode}: {refused} refused, {intact} intact and accepted",
                if event_mode { " with Event Mode" } else { "" }
            ));
        }
    }
    // Model exchange: in Continuous-Time Mode after 37 integrator steps, and in Event Mode at
    // an input step after them. The bilateral law, set explicitly: these explicit Euler steps
    // watch no event indicator, and under unilateral contact the front pair, in the air at the
    // start, would stay so and the rover pitch over past the small-angle limit.
    let me = fmu.me("mutations").unwrap();
    let other = fmu.me("restored").unwrap();
    start(&me, 1);
    let run = me_continuation(&me, true);
    assert!(run.iter().all(|v| v.is_finite()));
    for k in 21..=37 {
        let (_, mut x) = me.array("fmi3GetContinuousStates", 7);
        let (_, dx) = me.array("fmi3GetContinuousStateDerivatives", 7);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += 0.01 * dx;
        }
        assert_eq!(me.set_time(k as f64 * 0.01), OK);
        assert_eq!(me.set_states(&x), OK);
    }
    for mode in ["Continuous-Time Mode", "Event Mode"] {
        if mode == "Event Mode" {
            assert_eq!(me.unary("fmi3EnterEventMode"), OK);
            assert_eq!(me.set(&[("z_fl", 0.004)]), OK);
        }
        let before = me.save();
        let good = me.serialize(before);
        let event = mode == "Event Mode";
        let (refused, intact) = mutations(
            &me,
            &other,
            before,
            &good,
            &|i| me_continuation(i, event),
            seed,
        );
        seed += 1;
        figures.push(format!(
            "model exchange in {mode}: {refused} refused, {intact} intact and accepted"
        ));
    }
    // The terrain in co-simulation.
    let terrain = terrain3();
    let t = terrain.cs("mutations", false, false).unwrap();
    let other = terrain.cs("restored", false, false).unwrap();
    assert_eq!(t.init(0.0), OK);
    for k in 0..37 {
        assert_eq!(t.step(k as f64 * 0.01, 0.01).0, OK);
    }
    let before = t.save();
    let good = t.serialize(before);
    let (refused, intact) = mutations(
        &t,
        &other,
        before,
        &good,
        &|i| cs_continuation(i, &["z_fl", "z_rr", "x", "zdot_fr", "time"], false),
        seed,
    );
    figures.push(format!(
        "Terrain co-simulation: {refused} refused, {intact} intact and accepted"
    ));
    println!(
        "serialized FMI 3.0 state mutations, 100000 cases each: {}; 0 crashes; each instance then \
         continued bit for bit from the state saved before, and a second one from the intact bytes",
        figures.join("; ")
    );
}

/// A change of one byte of the payload with the checksum made right again is refused for what
/// it says (here: a machine state that is none), not only for a wrong checksum.
#[test]
fn a_re_summed_fmi3_state_with_an_invalid_machine_state_is_refused() {
    let fmu = rover3();
    let cs = fmu.cs("resum", false, false).unwrap();
    assert_eq!(cs.init(0.0), OK);
    let s = cs.save();
    let good = cs.serialize(s);
    // The frame: magic, version, identifier and token with their lengths, the payload length;
    // then the machine state.
    let id_len = u64::from_le_bytes(good[16..24].try_into().unwrap()) as usize;
    let token_at = 24 + id_len;
    let token_len = u64::from_le_bytes(good[token_at..token_at + 8].try_into().unwrap()) as usize;
    assert_eq!(
        &good[token_at + 8..token_at + 8 + token_len],
        fmu.token.as_bytes()
    );
    let state_at = token_at + 8 + token_len + 8;
    let mut b = good.clone();
    b[state_at] = 3;
    let n = b.len() - 8;
    let sum = fnv1a64(&b[..n]);
    b[n..].copy_from_slice(&sum.to_le_bytes());
    let (st, p) = cs.deserialize(&b);
    assert_eq!((st, p.is_null()), (ERROR, true));
    assert!(
        cs.last_error().contains("invalid machine state 3"),
        "{}",
        cs.last_error()
    );
    assert_eq!(cs.restore(s), OK);
}

/// The test build with panic injection and FMI 3.0 (tests/run_all.sh builds it).
fn panic_fmu() -> Fmu3 {
    let lib = random::panic_library(
        "MARS_ROVER_PANIC3_SO",
        "panic-injection-fmi3",
        "panic-injection,fmi3",
    );
    Fmu3::load_with(&default_dir3("MarsRover"), Some(&lib)).unwrap()
}

/// The FMI 3.0 exports that take an instance, by the number of integer or pointer arguments
/// after it (the C types all pass in integer registers); the ones with a double argument are
/// called on their own below. The panic is injected before any argument is used, so every one
/// is called with zeros and NULLs.
const BY_ARITY: [(usize, &[&str]); 9] = [
    (
        0,
        &[
            "fmi3ExitInitializationMode",
            "fmi3EnterEventMode",
            "fmi3Terminate",
            "fmi3Reset",
            "fmi3EnterConfigurationMode",
            "fmi3ExitConfigurationMode",
            "fmi3EvaluateDiscreteStates",
            "fmi3EnterContinuousTimeMode",
            "fmi3EnterStepMode",
        ],
    ),
    (
        1,
        &[
            "fmi3GetFMUState",
            "fmi3SetFMUState",
            "fmi3FreeFMUState",
            "fmi3GetNumberOfEventIndicators",
            "fmi3GetNumberOfContinuousStates",
        ],
    ),
    (
        2,
        &[
            "fmi3SerializedFMUStateSize",
            "fmi3GetNumberOfVariableDependencies",
            "fmi3SetContinuousStates",
            "fmi3GetContinuousStateDerivatives",
            "fmi3GetEventIndicators",
            "fmi3GetContinuousStates",
            "fmi3GetNominalsOfContinuousStates",
        ],
    ),
    (
        3,
        &[
            "fmi3SetDebugLogging",
            "fmi3SerializeFMUState",
            "fmi3DeserializeFMUState",
            "fmi3GetClock",
            "fmi3SetClock",
            "fmi3GetShiftDecimal",
            "fmi3SetIntervalDecimal",
            "fmi3SetShiftDecimal",
            "fmi3CompletedIntegratorStep",
        ],
    ),
    (
        4,
        &[
            "fmi3GetFloat32",
            "fmi3GetFloat64",
            "fmi3GetInt8",
            "fmi3GetUInt8",
            "fmi3GetInt16",
            "fmi3GetUInt16",
            "fmi3GetInt32",
            "fmi3GetUInt32",
            "fmi3GetInt64",
            "fmi3GetUInt64",
            "fmi3GetBoolean",
            "fmi3GetString",
            "fmi3SetFloat32",
            "fmi3SetFloat64",
            "fmi3SetInt8",
            "fmi3SetUInt8",
            "fmi3SetInt16",
            "fmi3SetUInt16",
            "fmi3SetInt32",
            "fmi3SetUInt32",
            "fmi3SetInt64",
            "fmi3SetUInt64",
            "fmi3SetBoolean",
            "fmi3SetString",
            "fmi3GetIntervalDecimal",
            "fmi3GetShiftFraction",
            "fmi3SetIntervalFraction",
            "fmi3SetShiftFraction",
        ],
    ),
    (
        5,
        &[
            "fmi3GetBinary",
            "fmi3SetBinary",
            "fmi3GetIntervalFraction",
            "fmi3GetOutputDerivatives",
        ],
    ),
    (
        6,
        &["fmi3GetVariableDependencies", "fmi3UpdateDiscreteStates"],
    ),
    (7, &[]),
    (
        8,
        &["fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"],
    ),
];

/// Calls export `name` of arity `k` (see [`BY_ARITY`]) with zeros.
unsafe fn call_with_zeros(fmu: &Fmu3, c: *mut c_void, name: &str, k: usize) -> c_int {
    type P = *mut c_void;
    let z = std::ptr::null_mut::<c_void>();
    unsafe {
        match k {
            0 => fmu.sym::<unsafe extern "C" fn(P) -> c_int>(name)(c),
            1 => fmu.sym::<unsafe extern "C" fn(P, P) -> c_int>(name)(c, z),
            2 => fmu.sym::<unsafe extern "C" fn(P, P, P) -> c_int>(name)(c, z, z),
            3 => fmu.sym::<unsafe extern "C" fn(P, P, P, P) -> c_int>(name)(c, z, z, z),
            4 => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P) -> c_int>(name)(c, z, z, z, z),
            5 => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P, P) -> c_int>(name)(c, z, z, z, z, z),
            6 => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P, P, P) -> c_int>(name)(
                c, z, z, z, z, z, z,
            ),
            _ => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P, P, P, P, P) -> c_int>(name)(
                c, z, z, z, z, z, z, z, z,
            ),
        }
    }
}

/// The accessors of the types the model has none of, by arity (4: value references, their
/// count, the values, their count; 5: fmi3GetBinary/fmi3SetBinary with the sizes; 3: the
/// clocks, without a count of values).
const ABSENT_ACCESSORS: [(&str, usize); 20] = [
    ("fmi3GetInt8", 4),
    ("fmi3GetUInt8", 4),
    ("fmi3GetInt16", 4),
    ("fmi3GetUInt16", 4),
    ("fmi3GetUInt32", 4),
    ("fmi3GetUInt64", 4),
    ("fmi3GetString", 4),
    ("fmi3SetFloat32", 4),
    ("fmi3SetInt8", 4),
    ("fmi3SetUInt8", 4),
    ("fmi3SetInt16", 4),
    ("fmi3SetUInt16", 4),
    ("fmi3SetUInt32", 4),
    ("fmi3SetUInt64", 4),
    ("fmi3SetString", 4),
    ("fmi3GetBinary", 5),
    ("fmi3SetBinary", 5),
    ("fmi3GetClock", 3),
    ("fmi3SetClock", 3),
    ("fmi3GetFloat32", 4),
];

/// The clock interval and shift functions and fmi3ActivateModelPartition (none uses its
/// arguments: the model has no clocks), by arity as in [`BY_ARITY`].
const CLOCK_TIMING: [(usize, &[&str]); 3] = [
    (
        3,
        &[
            "fmi3GetShiftDecimal",
            "fmi3SetIntervalDecimal",
            "fmi3SetShiftDecimal",
        ],
    ),
    (
        4,
        &[
            "fmi3GetIntervalDecimal",
            "fmi3GetShiftFraction",
            "fmi3SetIntervalFraction",
            "fmi3SetShiftFraction",
        ],
    ),
    (5, &["fmi3GetIntervalFraction"]),
];

/// Calls accessor `name` of arity `k` (see [`ABSENT_ACCESSORS`]) for one value reference, with
/// room for one value of any type.
unsafe fn call_with_one(fmu: &Fmu3, c: *mut c_void, name: &str, k: usize, vr: &[u32; 1]) -> c_int {
    type P = *mut c_void;
    let mut room = [0u64; 2];
    let mut sizes = [0usize; 1];
    let (v, r, n) = (vr.as_ptr() as P, room.as_mut_ptr() as P, 1usize as P);
    unsafe {
        match k {
            3 => fmu.sym::<unsafe extern "C" fn(P, P, P, P) -> c_int>(name)(c, v, n, r),
            4 => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P) -> c_int>(name)(c, v, n, r, n),
            _ => fmu.sym::<unsafe extern "C" fn(P, P, P, P, P, P) -> c_int>(name)(
                c,
                v,
                n,
                sizes.as_mut_ptr() as P,
                r,
                n,
            ),
        }
    }
}

/// A call of one export on an instance.
type Export<'a> = Box<dyn Fn(*mut c_void) -> c_int + 'a>;

#[test]
fn a_panic_in_any_fmi3_export_becomes_fmi3fatal_and_never_crosses_the_boundary() {
    let fmu = panic_fmu();
    // The instantiation functions: a null instance, with the panic logged.
    for (function, log) in [
        (
            "fmi3InstantiateCoSimulation",
            fmu.cs("panic:fmi3InstantiateCoSimulation", true, true)
                .err(),
        ),
        (
            "fmi3InstantiateModelExchange",
            fmu.me("panic:fmi3InstantiateModelExchange").err(),
        ),
    ] {
        let log = log.unwrap_or_else(|| panic!("{function}: an instance"));
        let log = log.lock().unwrap();
        assert!(
            log.iter().any(|m| m.0 == ERROR
                && m.2.contains("injected panic in ")
                && m.2.contains(function)),
            "{function}: {log:?}"
        );
    }
    type P = *mut c_void;
    let z = std::ptr::null_mut::<c_void>();
    let f = &fmu;
    let mut calls: Vec<(&str, Export)> = vec![];
    for (k, names) in BY_ARITY {
        for &name in names {
            calls.push((
                name,
                Box::new(move |c| unsafe { call_with_zeros(f, c, name, k) }),
            ));
        }
    }
    calls.push((
        "fmi3EnterInitializationMode",
        Box::new(move |c| unsafe {
            f.sym::<unsafe extern "C" fn(P, u8, f64, f64, u8, f64) -> c_int>(
                "fmi3EnterInitializationMode",
            )(c, 0, 0.0, 0.0, 0, 0.0)
        }),
    ));
    calls.push((
        "fmi3SetTime",
        Box::new(move |c| unsafe {
            f.sym::<unsafe extern "C" fn(P, f64) -> c_int>("fmi3SetTime")(c, 0.0)
        }),
    ));
    calls.push((
        "fmi3ActivateModelPartition",
        Box::new(move |c| unsafe {
            f.sym::<unsafe extern "C" fn(P, u32, f64) -> c_int>("fmi3ActivateModelPartition")(
                c, 0, 0.0,
            )
        }),
    ));
    calls.push((
        "fmi3DoStep",
        Box::new(move |c| unsafe {
            f.sym::<unsafe extern "C" fn(P, f64, f64, u8, P, P, P, P) -> c_int>("fmi3DoStep")(
                c, 0.0, 0.01, 0, z, z, z, z,
            )
        }),
    ));
    // Every export of the headers but fmi3GetVersion, the three instantiations and
    // fmi3FreeInstance, once.
    let mut names: Vec<&str> = calls.iter().map(|c| c.0).collect();
    names.sort();
    names.dedup();
    assert_eq!((names.len(), calls.len()), (70, 70));
    for (name, call) in &calls {
        for me in [false, true] {
            let inst = if me {
                fmu.me(&format!("panic:{name}"))
            } else {
                fmu.cs(&format!("panic:{name}"), true, true)
            }
            .unwrap();
            assert_eq!(call(inst.c), FATAL, "{name}");
            assert!(
                inst.log.lock().unwrap().iter().any(|m| m.0 == FATAL
                    && m.2 == format!("{name}: internal error (panic): injected panic in {name}")),
                "{name}: {:?}",
                inst.log.lock().unwrap()
            );
            // Fatal is final: every later call answers fmi3Fatal; freeing (on drop) still works.
            assert_eq!(inst.unary("fmi3Reset"), FATAL);
            let mut t = [0.0];
            let get: GetF64 = fmu.sym("fmi3GetFloat64");
            assert_eq!(unsafe { get(inst.c, &0, 1, t.as_mut_ptr(), 1) }, FATAL);
        }
    }
    // An instance that does not ask for a panic works normally in the same build.
    let ok = fmu.cs("plain", false, false).unwrap();
    assert_eq!(ok.init(0.0), OK);
    assert_eq!(ok.step(0.0, 0.01).0, OK);
    println!(
        "injected FMI 3.0 panics: fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange \
         gave a null instance with the panic logged; each of the {} exports that take an \
         instance, in a co-simulation and a model-exchange instance, answered fmi3Fatal with the \
         panic logged, and fmi3Fatal after it; the host went on",
        calls.len()
    );
}

/// Found by the random FMI 3.0 sequences: fmi3GetNumberOfVariableDependencies and
/// fmi3GetVariableDependencies refused the independent variable `time`, which the description
/// declares, as an unknown value reference. It depends on nothing.
#[test]
fn the_independent_variable_has_no_dependencies() {
    for fmu in [rover3(), terrain3()] {
        let inst = fmu.cs("deps", false, false).unwrap();
        let time = fmu.vr("time");
        let count: unsafe extern "C" fn(*mut c_void, u32, *mut usize) -> c_int =
            fmu.sym("fmi3GetNumberOfVariableDependencies");
        let deps: unsafe extern "C" fn(
            *mut c_void,
            u32,
            *mut usize,
            *mut u32,
            *mut usize,
            *mut c_int,
            usize,
        ) -> c_int = fmu.sym("fmi3GetVariableDependencies");
        let mut n = 99;
        assert_eq!(
            unsafe { count(inst.c, time, &mut n) },
            OK,
            "{}",
            inst.last_error()
        );
        assert_eq!(n, 0);
        let mut e = [0usize; 1];
        let mut v = [0u32; 1];
        let mut k = [0i32; 1];
        let (pe, pv, pk) = (e.as_mut_ptr(), v.as_mut_ptr(), k.as_mut_ptr());
        assert_eq!(unsafe { deps(inst.c, time, pe, pv, pe, pk, 0) }, OK);
        // A value reference that is none is still refused.
        assert_eq!(unsafe { count(inst.c, time + 1, &mut n) }, ERROR);
        assert!(inst
            .last_error()
            .contains(&format!("unknown value reference {}", time + 1)));
    }
}

/// Found by the random FMI 3.0 sequences: fmi3GetContinuousStateDerivatives and
/// fmi3GetNominalsOfContinuousStates were refused in Initialization Mode (FMI 2.0's table),
/// where FMI 3.0 allows them, and the nominals were answered in Instantiated, where FMI 3.0
/// does not. In Initialization Mode the derivatives are those of the initial state: der(y) is
/// y_dot, der(theta_x) is theta_x_dot, der(theta_z) is theta_z_dot.
#[test]
fn derivatives_and_nominals_answer_in_initialization_mode() {
    let fmu = rover3();
    let me = fmu.me("init").unwrap();
    let (st, _) = me.array("fmi3GetNominalsOfContinuousStates", 7);
    assert_eq!(st, ERROR, "nominals in Instantiated");
    assert!(
        me.last_error()
            .contains("not allowed in state Instantiated"),
        "{}",
        me.last_error()
    );
    assert_eq!(me.unary("fmi3Reset"), OK);
    let enter: unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> c_int =
        fmu.sym("fmi3EnterInitializationMode");
    assert_eq!(unsafe { enter(me.c, 0, 0.0, 0.0, 0, 0.0) }, OK);
    // Moving: an initial roll and pitch rate.
    assert_eq!(
        me.set(&[
            ("y_0", 0.01),
            ("theta_x_dot_0", 0.3),
            ("theta_z_dot_0", -0.2)
        ]),
        OK
    );
    let (st, dx) = me.array("fmi3GetContinuousStateDerivatives", 7);
    assert_eq!(st, OK, "{}", me.last_error());
    let rates = me.get(&["y_dot", "theta_x_dot", "theta_z_dot"]);
    assert_eq!(&dx[..3], &rates[..]);
    assert_eq!(&rates[1..], &[0.3, -0.2]);
    let (st, nominals) = me.array("fmi3GetNominalsOfContinuousStates", 7);
    assert_eq!(st, OK, "{}", me.last_error());
    assert!(nominals.iter().all(|&v| v > 0.0));
    // The same as in Event Mode after initialisation.
    assert_eq!(me.unary("fmi3ExitInitializationMode"), OK);
    assert_eq!(me.array("fmi3GetContinuousStateDerivatives", 7), (OK, dx));
    assert_eq!(
        me.array("fmi3GetNominalsOfContinuousStates", 7),
        (OK, nominals)
    );
}

/// Found by the random FMI 3.0 sequences: after fmi3EnterEventMode and
/// fmi3EnterContinuousTimeMode without fmi3UpdateDiscreteStates in between, fmi3SetTime
/// accepted a time before the event, which FMI 3.0 forbids (the time may not go back before
/// the last fmi3EnterEventMode).
#[test]
fn set_time_does_not_go_back_before_the_last_event_mode() {
    for fmu in [rover3(), terrain3()] {
        let me = fmu.me("event").unwrap();
        assert_eq!(me.init(0.0), OK);
        assert_eq!(me.update().0, OK);
        assert_eq!(me.unary("fmi3EnterContinuousTimeMode"), OK);
        assert_eq!(me.set_time(0.5), OK);
        assert_eq!(me.unary("fmi3EnterEventMode"), OK);
        assert_eq!(me.unary("fmi3EnterContinuousTimeMode"), OK);
        assert_eq!(me.set_time(0.4), ERROR);
        assert!(
            me.last_error().contains("goes back before 0.5"),
            "{}",
            me.last_error()
        );
    }
}

/// Found by the random FMI 3.0 sequences: fmi3SetTime refused going back to between the
/// second last and the last fmi3CompletedIntegratorStep, which FMI 3.0 allows (section 3.2.1:
/// not before the start time, the last fmi3EnterEventMode, the second last completed step).
#[test]
fn set_time_may_go_back_to_the_second_last_completed_step() {
    let fmu = rover3();
    let completed: unsafe extern "C" fn(*mut c_void, u8, *mut u8, *mut u8) -> c_int =
        fmu.sym("fmi3CompletedIntegratorStep");
    let continuous = |name: &str| {
        let me = fmu.me(name).unwrap();
        assert_eq!(me.init(0.0), OK);
        assert_eq!(me.update().0, OK);
        assert_eq!(me.unary("fmi3EnterContinuousTimeMode"), OK);
        me
    };
    let complete = |me: &Inst3, t: f64| {
        assert_eq!(me.set_time(t), OK, "{}", me.last_error());
        let (mut e, mut stop) = (9, 9);
        assert_eq!(unsafe { completed(me.c, 1, &mut e, &mut stop) }, OK);
    };
    let me = continuous("back");
    complete(&me, 0.1);
    complete(&me, 0.2);
    // Back to 0.15, between the second last (0.1) and the last (0.2) completed step; not
    // before 0.1.
    assert_eq!(me.set_time(0.15), OK, "{}", me.last_error());
    assert_eq!(me.get(&["time"]), [0.15]);
    assert_eq!(me.set_time(0.1), OK);
    assert_eq!(me.set_time(0.09), ERROR);
    assert!(
        me.last_error().contains("goes back before 0.1"),
        "{}",
        me.last_error()
    );
    // The completed steps before an event no longer count after it: not before the event.
    let me = continuous("event");
    complete(&me, 0.1);
    complete(&me, 0.2);
    assert_eq!(me.set_time(0.15), OK);
    assert_eq!(me.unary("fmi3EnterEventMode"), OK);
    assert_eq!(me.update().0, OK);
    assert_eq!(me.unary("fmi3EnterContinuousTimeMode"), OK);
    complete(&me, 0.17);
    assert_eq!(me.set_time(0.16), OK, "{}", me.last_error());
    assert_eq!(me.set_time(0.149), ERROR);
    assert!(
        me.last_error().contains("goes back before 0.15"),
        "{}",
        me.last_error()
    );
}

/// Found by the string_args fuzz target (fuzz/): an FMI 3.0 instance renamed FMI 2.0 names
/// inside the importer's own text in its messages: the resource path it reports
/// ("/t/fmi2Instantiate" as "/t/fmi3Instantiate") and an unknown log category. The importer's
/// text is shown as it was given.
#[test]
fn messages_show_the_importers_text_as_given() {
    type Logger = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
    type Instantiate = unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        u8,
        u8,
        *mut c_void,
        Option<Logger>,
    ) -> *mut c_void;
    for fmu in [rover3(), terrain3()] {
        let log: Box<host3::Log> = Box::default();
        let name = c"renamed";
        let token = std::ffi::CString::new(fmu.token.clone()).unwrap();
        let path = "/t/fmi2Instantiate/fmi2GetReal";
        let res = std::ffi::CString::new(path).unwrap();
        let instantiate: Instantiate = fmu.sym("fmi3InstantiateModelExchange");
        let c = unsafe {
            instantiate(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                0,
                1,
                &*log as *const host3::Log as *mut c_void,
                Some(host3::record),
            )
        };
        assert!(!c.is_null(), "{:?}", log.lock().unwrap());
        let inst = Inst3 { fmu: &fmu, c, log };
        assert_eq!(
            inst.messages()[0],
            format!("fmi3InstantiateModelExchange: resources at {path}")
        );
        let category = c"fmi2GetReal";
        let set: unsafe extern "C" fn(*mut c_void, u8, usize, *const *const c_char) -> c_int =
            fmu.sym("fmi3SetDebugLogging");
        assert_eq!(unsafe { set(inst.c, 1, 1, &category.as_ptr()) }, ERROR);
        let e = inst.last_error();
        assert!(
            e.starts_with("fmi3SetDebugLogging: unknown log category 'fmi2GetReal' (categories: "),
            "{e}"
        );
    }
}
