//! Every declared variable of both FMUs (MarsRover, Terrain), read and written through its own
//! type's getter and setter in every state of the co-simulation state machine, as a host that
//! records all variables does. The expected answer of each call comes from the standard's
//! rules (FMI 2.0, section 4.2.4 and the causality/variability table), not from the FMU: a call
//! the state and the variable allow answers fmi2OK and a set value reads back; any other call
//! answers fmi2Error and changes no value. No call may answer fmi2Fatal.
//!
//! Run with `cargo test --release --test every_variable` after `cargo run --release -p fmu_build`.

#[path = "common/host.rs"]
mod host;

use host::{Declared, Fmu, Instance, ERROR, FATAL, OK};
use std::ffi::c_void;

/// The states a host can bring an instance to (Fatal needs a failure of the FMU itself).
#[derive(Clone, Copy, Debug, PartialEq)]
enum S {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

const STATES: [S; 5] = [S::Instantiated, S::Init, S::Step, S::Terminated, S::Error];

fn rover() -> Fmu {
    Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

fn terrain() -> Fmu {
    Fmu::load(&host::default_dir().with_file_name("Terrain"))
        .expect("the built Terrain FMU (cargo run --release -p fmu_build)")
}

/// fmi2GetXXX is allowed in these states.
fn get_allowed(s: S) -> bool {
    matches!(s, S::Init | S::Step | S::Terminated | S::Error)
}

/// Whether the standard lets a host set variable v in state s.
fn set_allowed(v: &Declared, s: S) -> bool {
    let before_init_end = matches!(s, S::Instantiated | S::Init);
    match (v.causality.as_str(), v.variability.as_str()) {
        ("input", _) | ("parameter", "tunable") => before_init_end || s == S::Step,
        ("parameter", _) => before_init_end,
        _ => false,
    }
}

/// A value of v's type: a number as f64 (Integers and Booleans exactly representable).
type Value = f64;

/// Raw calls by value reference through one type's getter or setter.
fn get(inst: &Instance, ty: &str, vr: u32) -> (i32, Value) {
    let f = &inst.fmu.f;
    unsafe {
        match ty {
            "Real" => {
                let mut v = f64::NAN;
                ((f.get_real)(inst.c, &vr, 1, &mut v), v)
            }
            "Integer" => {
                let mut v = 0;
                ((f.get_integer)(inst.c, &vr, 1, &mut v), v as f64)
            }
            "Boolean" => {
                let mut v = 0;
                ((f.get_boolean)(inst.c, &vr, 1, &mut v), v as f64)
            }
            _ => panic!("type {ty}"),
        }
    }
}

fn set(inst: &Instance, ty: &str, vr: u32, x: Value) -> i32 {
    let f = &inst.fmu.f;
    unsafe {
        match ty {
            "Real" => (f.set_real)(inst.c, &vr, 1, &x),
            "Integer" => (f.set_integer)(inst.c, &vr, 1, &(x as i32)),
            "Boolean" => (f.set_boolean)(inst.c, &vr, 1, &(x as i32)),
            _ => panic!("type {ty}"),
        }
    }
}

/// Every variable's value, by one multi-valued call per type (in the description's order).
/// Where the state allows no reads (Instantiated), it reads them in the Error state a refused
/// call leads to, and restores the state: the values are the model's either way.
fn read_all(inst: &Instance, vars: &[Declared], s: S) -> Vec<Value> {
    let mut restore = None;
    if !get_allowed(s) {
        let (st, p) = inst.get_state();
        assert_eq!(st, OK);
        // fmi2DoStep is not allowed before initialisation: fmi2Error, into the Error state.
        assert_eq!(inst.do_step(0.0, 0.01), ERROR);
        restore = Some(p);
    }
    let mut out = vec![f64::NAN; vars.len()];
    for ty in ["Real", "Integer", "Boolean"] {
        let idx: Vec<usize> = (0..vars.len()).filter(|&i| vars[i].ty == ty).collect();
        let vrs: Vec<u32> = idx.iter().map(|&i| vars[i].vr).collect();
        let f = &inst.fmu.f;
        let st = unsafe {
            match ty {
                "Real" => {
                    let mut v = vec![f64::NAN; vrs.len()];
                    let st = (f.get_real)(inst.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                    idx.iter().zip(v).for_each(|(&i, x)| out[i] = x);
                    st
                }
                _ => {
                    let mut v = vec![0; vrs.len()];
                    let g = if ty == "Integer" {
                        f.get_integer
                    } else {
                        f.get_boolean
                    };
                    let st = g(inst.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                    idx.iter().zip(v).for_each(|(&i, x)| out[i] = x as f64);
                    st
                }
            }
        };
        assert_eq!(
            st,
            OK,
            "reading every {ty} in {s:?}: {}",
            inst.last_message()
        );
    }
    if let Some(p) = restore {
        assert_eq!(inst.set_state(p), OK);
        assert_eq!(inst.free_state(p), OK);
    }
    out
}

/// A new instance brought to state s along the way a master takes (inputs and a parameter set,
/// a few steps for the later states).
fn instance_in<'a>(fmu: &'a Fmu, vars: &[Declared], s: S) -> Instance<'a> {
    let inst = fmu
        .instantiate(&format!("every_variable_{s:?}"), false)
        .unwrap();
    // Inputs off zero, so that every output moves.
    for (k, v) in vars.iter().filter(|v| v.causality == "input").enumerate() {
        assert_eq!(set(&inst, &v.ty, v.vr, 0.001 * (k + 1) as f64), OK);
    }
    if s == S::Instantiated {
        return inst;
    }
    assert_eq!(inst.setup(0.0, Some(10.0)), OK);
    if s == S::Init {
        return inst;
    }
    assert_eq!(inst.exit_init(), OK);
    for k in 0..7 {
        assert_eq!(
            inst.do_step(k as f64 * 0.1, 0.1),
            OK,
            "{}",
            inst.last_message()
        );
    }
    match s {
        S::Terminated => assert_eq!(inst.terminate(), OK),
        // A step that does not start at the FMU's time: fmi2Error.
        S::Error => assert_eq!(inst.do_step(5.0, 0.1), ERROR),
        _ => {}
    }
    inst
}

/// A value the setter should accept for v (near its current value x, valid for every
/// parameter rule), and one it must refuse (None if its type has none).
fn values_for(v: &Declared, x: Value) -> (Value, Option<Value>) {
    match v.ty.as_str() {
        "Real" => (x * 1.02 + if x == 0.0 { 1e-3 } else { 0.0 }, Some(f64::NAN)),
        "Integer" => match (v.min, v.max) {
            (Some(lo), Some(hi)) => {
                let other = if x as i64 == lo { lo + 1 } else { lo };
                (other as f64, Some((hi + 1) as f64))
            }
            _ => (x + 1.0, None),
        },
        _ => (if x == 0.0 { 1.0 } else { 0.0 }, None),
    }
}

/// The other base types whose getters and setters must refuse v's value reference (those that
/// declare no variable of that reference).
fn other_types<'a>(
    v: &'a Declared,
    vars: &'a [Declared],
) -> impl Iterator<Item = &'static str> + 'a {
    ["Real", "Integer", "Boolean"]
        .into_iter()
        .filter(move |t| *t != v.ty && !vars.iter().any(|w| w.ty == *t && w.vr == v.vr))
}

struct Tally {
    calls: usize,
    ok: usize,
    refused: usize,
}

/// Checks one call's status against the rule, never Fatal; after a refusal, that no value
/// changed, and puts the instance back into the state saved in p.
#[allow(clippy::too_many_arguments)]
fn check(
    inst: &Instance,
    vars: &[Declared],
    s: S,
    p: *mut c_void,
    before: &[Value],
    what: &str,
    status: i32,
    allowed: bool,
    tally: &mut Tally,
) {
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
        // The instance is in the Error state now, where reads are allowed.
        let after = read_all(inst, vars, S::Error);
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

fn every_variable_in_every_state(fmu: &Fmu) -> Tally {
    let vars = fmu.declared();
    assert!(vars
        .iter()
        .all(|v| ["Real", "Integer", "Boolean"].contains(&v.ty.as_str())));
    let mut tally = Tally {
        calls: 0,
        ok: 0,
        refused: 0,
    };
    for s in STATES {
        // Where sets are allowed at all, a refusal names the variable.
        let setting_state = matches!(s, S::Instantiated | S::Init | S::Step);
        let inst = instance_in(fmu, &vars, s);
        let (st, p) = inst.get_state();
        assert_eq!(st, OK);
        let before = read_all(&inst, &vars, s);
        assert!(before.iter().all(|x| x.is_finite()), "{s:?}: {before:?}");
        for (i, v) in vars.iter().enumerate() {
            // Its own getter: the value of the multi-valued read.
            let (status, x) = get(&inst, &v.ty, v.vr);
            let what = format!("{} {}: get", fmu_name(fmu), v.name);
            if status == OK {
                assert_eq!(x.to_bits(), before[i].to_bits(), "{what} in {s:?}");
            }
            check(
                &inst,
                &vars,
                s,
                p,
                &before,
                &what,
                status,
                get_allowed(s),
                &mut tally,
            );

            // Its own setter with a valid value: it reads back.
            let (good, bad) = values_for(v, before[i]);
            let what = format!("{} {} = {good}", fmu_name(fmu), v.name);
            let status = set(&inst, &v.ty, v.vr, good);
            if status == OK {
                let after = read_all(&inst, &vars, s);
                assert_eq!(after[i], good, "{what} in {s:?} does not read back");
            } else if setting_state {
                assert!(
                    inst.last_message().contains(&v.name),
                    "{what} in {s:?}: the message does not name the variable: {}",
                    inst.last_message()
                );
            }
            check(
                &inst,
                &vars,
                s,
                p,
                &before,
                &what,
                status,
                set_allowed(v, s),
                &mut tally,
            );

            // A value the type or the range refuses, in every state.
            if let Some(bad) = bad {
                let what = format!("{} {} = {bad}", fmu_name(fmu), v.name);
                let status = set(&inst, &v.ty, v.vr, bad);
                assert!(
                    !setting_state || inst.last_message().contains(&v.name),
                    "{what} in {s:?}: the message does not name the variable: {}",
                    inst.last_message()
                );
                check(
                    &inst, &vars, s, p, &before, &what, status, false, &mut tally,
                );
            }

            // The getters and setters of the other types do not know its value reference.
            for t in other_types(v, &vars) {
                let what = format!(
                    "{} {} (vr {}) through the {t} getter",
                    fmu_name(fmu),
                    v.name,
                    v.vr
                );
                let (status, _) = get(&inst, t, v.vr);
                check(
                    &inst, &vars, s, p, &before, &what, status, false, &mut tally,
                );
                let what = format!(
                    "{} {} (vr {}) through the {t} setter",
                    fmu_name(fmu),
                    v.name,
                    v.vr
                );
                let status = set(&inst, t, v.vr, 1.0);
                check(
                    &inst, &vars, s, p, &before, &what, status, false, &mut tally,
                );
            }
        }
        assert_eq!(inst.free_state(p), OK);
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

#[test]
fn every_variable_of_the_rover_in_every_state() {
    let fmu = rover();
    let t = every_variable_in_every_state(&fmu);
    println!(
        "MarsRover: {} variables in 5 states, {} calls: {} answered fmi2OK as the standard allows, {} refused with fmi2Error and nothing changed, none fmi2Fatal",
        fmu.declared().len(),
        t.calls,
        t.ok,
        t.refused
    );
}

#[test]
fn every_variable_of_the_terrain_in_every_state() {
    let fmu = terrain();
    let t = every_variable_in_every_state(&fmu);
    println!(
        "Terrain: {} variables in 5 states, {} calls: {} answered fmi2OK as the standard allows, {} refused with fmi2Error and nothing changed, none fmi2Fatal",
        fmu.declared().len(),
        t.calls,
        t.ok,
        t.refused
    );
}

/// The case: a recorder reads Terrain's Integer `seed` (and every other Integer) with
/// fmi2GetInteger; the values are the start values of the description.
#[test]
fn terrain_integers_read_their_start_values() {
    let fmu = terrain();
    let vars = fmu.declared();
    let ints: Vec<&Declared> = vars.iter().filter(|v| v.ty == "Integer").collect();
    assert!(ints.iter().any(|v| v.name == "seed"));
    let inst = fmu.instantiate("seed", false).unwrap();
    assert_eq!(inst.init(0.0), OK);
    let names: Vec<&str> = ints.iter().map(|v| v.name.as_str()).collect();
    let (st, got) = inst.get_integer(&names);
    assert_eq!(st, OK, "{}", inst.last_message());
    let want: Vec<i32> = ints
        .iter()
        .map(|v| v.start_value().unwrap() as i32)
        .collect();
    assert_eq!(got, want, "{names:?}");
}
