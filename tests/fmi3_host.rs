//! The FMI 3.0 FMUs (MarsRover-fmi3, Terrain-fmi3) through a native host: every export is
//! there, co-simulation and model exchange agree with the FMI 2.0 FMUs bit for bit (the same
//! core), the ground's rates through `zdot_*` give what fmi2SetRealInputDerivatives gives, the
//! Enumerations go through Int64, an early return ends a step at a contact switch, FMU states
//! and Jacobians, and every refused call says why and changes nothing.
//!
//! Run with `cargo test --release --test fmi3_host` after `cargo run --release -p fmu_build`.

use fmi_hosts::host;
use fmi_hosts::host3::{default_dir3, Fmu3, Inst3, DISCARD, ERROR, OK};
use std::ffi::c_void;

fn rover3() -> Fmu3 {
    Fmu3::load(&default_dir3("MarsRover"))
        .expect("the built FMU (cargo run --release -p fmu_build)")
}

fn terrain3() -> Fmu3 {
    Fmu3::load(&default_dir3("Terrain")).expect("the built FMU (cargo run --release -p fmu_build)")
}

fn rover2() -> host::Fmu {
    host::Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

const OUT: [&str; 9] = [
    "y",
    "theta_x",
    "theta_z",
    "y_dot",
    "y_ddot",
    "theta_z_ddot",
    "F_rl",
    "N_fr",
    "y_a",
];

/// Every function of the FMI 3.0 headers (fmi3FunctionTypes.h), exported by both libraries.
const ALL: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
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
    "fmi3GetBinary",
    "fmi3GetClock",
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
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

#[test]
fn every_fmi3_function_is_exported_and_the_version_is_3_0() {
    for fmu in [rover3(), terrain3()] {
        for f in ALL {
            assert!(fmu.has(f), "{f} missing in {}", fmu.dir.display());
        }
        // No FMI 2.0 function in an FMI 3.0 library.
        assert!(!fmu.has("fmi2Instantiate"));
        let v: unsafe extern "C" fn() -> *const std::ffi::c_char = fmu.sym("fmi3GetVersion");
        assert_eq!(unsafe { std::ffi::CStr::from_ptr(v()) }.to_str(), Ok("3.0"));
    }
}

/// A rover run through FMI 2.0 and FMI 3.0 co-simulation with the same inputs: a rear-left
/// step, then a ramp under the front pair given as a slope (fmi2SetRealInputDerivatives in
/// FMI 2.0, zdot_* in FMI 3.0), variable steps.
fn run_both(params: &[(&str, f64)], switches: &[(&str, i32)]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let (f2, f3) = (rover2(), rover3());
    let a = f2.instantiate("fmi2", false).unwrap();
    let b = f3.cs("fmi3", false, false).unwrap();
    let names: Vec<&str> = params.iter().map(|p| p.0).collect();
    let values: Vec<f64> = params.iter().map(|p| p.1).collect();
    assert_eq!(a.set_real(&names, &values), OK);
    assert_eq!(b.set(params), OK);
    for &(n, v) in switches {
        assert_eq!(a.set_integer(&[n], &[v]), OK);
        assert_eq!(b.set_enum(&[(n, v as i64)]), OK, "{:?}", b.messages());
    }
    assert_eq!(a.init(0.0), OK);
    assert_eq!(b.init(0.0), OK);
    let (mut ra, mut rb) = (vec![], vec![]);
    let mut t = 0.0;
    for k in 0..400 {
        if k == 20 {
            assert_eq!(a.set_real(&["z_rl"], &[0.02]), OK);
            assert_eq!(b.set(&[("z_rl", 0.02)]), OK);
        }
        if (100..200).contains(&k) {
            // The front pair rises at 0.1 m/s.
            let z = 0.1 * (t - 0.1f64).max(0.0);
            assert_eq!(a.set_real(&["z_fl", "z_fr"], &[z, z]), OK);
            assert_eq!(a.set_input_derivatives(&["z_fl", "z_fr"], &[0.1, 0.1]), OK);
            assert_eq!(
                b.set(&[("z_fl", z), ("z_fr", z), ("zdot_fl", 0.1), ("zdot_fr", 0.1)]),
                OK
            );
        }
        if k == 200 {
            assert_eq!(a.set_input_derivatives(&["z_fl", "z_fr"], &[0.0, 0.0]), OK);
            assert_eq!(b.set(&[("zdot_fl", 0.0), ("zdot_fr", 0.0)]), OK);
        }
        let h = if k % 3 == 0 { 0.0013 } else { 0.001 };
        assert_eq!(a.do_step(t, h), OK);
        let (s, ev, early, last) = b.step(t, h);
        assert_eq!((s, ev, early), (OK, false, false), "{:?}", b.messages());
        t += h;
        assert_eq!(last, t);
        ra.push(a.reals(&OUT));
        rb.push(b.get(&OUT));
    }
    (ra, rb)
}

#[test]
fn co_simulation_equals_fmi2_bit_for_bit_and_zdot_is_the_input_derivative() {
    for (params, switches) in [
        (vec![], vec![]),
        // The switches off their defaults: the thesis's own model (its coupling needs the
        // bilateral law), the compliant mount; unilateral contact on Mars (wheels leave the
        // ground).
        (vec![("k_r", 8000.0)], vec![("coupling", 1), ("contact", 1)]),
        (vec![], vec![("front_mount", 2)]),
        (vec![("g", 3.71)], vec![("contact", 2)]),
    ] {
        let (a, b) = run_both(&params, &switches);
        let peak = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 1e-3, "the run moves ({peak})");
        assert_eq!(a, b, "{params:?} {switches:?}");
    }
}

#[test]
fn enumerations_are_int64_and_other_types_are_refused_naming_the_variable() {
    let f = rover3();
    let i = f.cs("enums", false, false).unwrap();
    // The defaults: pinned, full, exact, unilateral.
    let (s, v) = i.get_enum(&["front_mount", "coupling", "solver", "contact"]);
    assert_eq!((s, v), (OK, vec![1, 2, 1, 2]));
    assert_eq!(i.set_enum(&[("contact", 3)]), ERROR);
    assert!(
        i.last_error().contains("contact = 3 is not one of"),
        "{}",
        i.last_error()
    );
    // Refused calls change nothing (the instance is in the Error state: restore by reset).
    assert_eq!(i.unary("fmi3Reset"), OK);
    assert_eq!(i.set_enum(&[("contact", i64::MAX)]), ERROR);
    assert!(
        i.last_error().contains("out of the range"),
        "{}",
        i.last_error()
    );
    assert_eq!(i.unary("fmi3Reset"), OK);
    assert_eq!(i.get_enum(&["contact"]), (OK, vec![2]));
    // An Enumeration through Int32 and a Float64 through Int64: refused, naming the type.
    type GetI32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut i32, usize) -> i32;
    let g32: GetI32 = f.sym("fmi3GetInt32");
    let mut out = [0i32; 1];
    let vr = [f.vr("contact")];
    assert_eq!(
        unsafe { g32(i.c, vr.as_ptr(), 1, out.as_mut_ptr(), 1) },
        ERROR
    );
    assert!(
        i.last_error()
            .contains("is the Enumeration (Int64) 'contact', not an Int32"),
        "{}",
        i.last_error()
    );
    assert_eq!(i.unary("fmi3Reset"), OK);
    let (s, _) = i.get_enum(&["k_r"]);
    assert_eq!(s, ERROR);
    assert!(i.last_error().contains("'k_r'"), "{}", i.last_error());
    assert_eq!(i.unary("fmi3Reset"), OK);
    // The types the model has none of.
    type GetF32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f32, usize) -> i32;
    let g: GetF32 = f.sym("fmi3GetFloat32");
    let mut x = [0f32];
    let vr = [f.vr("k_r")];
    assert_eq!(unsafe { g(i.c, vr.as_ptr(), 1, x.as_mut_ptr(), 1) }, ERROR);
    assert!(
        i.last_error().contains("fmi3GetFloat32: value reference")
            && i.last_error()
                .contains("is the Float64 'k_r', not a Float32"),
        "{}",
        i.last_error()
    );
    assert_eq!(i.unary("fmi3Reset"), OK);
    // nValues must match the scalars.
    type GetF = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> i32;
    let g: GetF = f.sym("fmi3GetFloat64");
    let mut y = [0.0; 2];
    assert_eq!(unsafe { g(i.c, vr.as_ptr(), 1, y.as_mut_ptr(), 2) }, ERROR);
    assert!(i.last_error().contains("nValues = 2"), "{}", i.last_error());
    // Terrain's seed is an Int32.
    let t = terrain3();
    let ti = t.cs("seed", false, false).unwrap();
    let vr = [t.vr("seed")];
    let mut seed = [0i32];
    assert_eq!(
        unsafe { t.sym::<GetI32>("fmi3GetInt32")(ti.c, vr.as_ptr(), 1, seed.as_mut_ptr(), 1) },
        OK
    );
    let (s, _) = ti.get_enum(&["seed"]);
    assert_eq!(s, ERROR);
    assert!(
        ti.last_error()
            .contains("is the Int32 'seed', not an Int64"),
        "{}",
        ti.last_error()
    );
}

/// Mars, unilateral: the rover dropped from 5 cm above its static equilibrium leaves the
/// ground at once (all supports off) and lands. Returns the instance after init.
fn dropped<'a>(f: &'a Fmu3, event_mode: bool, early: bool) -> Inst3<'a> {
    let i = f.cs("drop", event_mode, early).unwrap();
    assert_eq!(i.set(&[("g", 3.71), ("y_0", 0.05)]), OK);
    assert_eq!(i.set_enum(&[("contact", 2)]), OK);
    assert_eq!(i.init(0.0), OK, "{:?}", i.messages());
    i
}

#[test]
fn an_early_return_ends_the_step_at_the_contact_switch() {
    let f = rover3();
    // Without early return: one step of 1 s, no event reported, as FMI 2.0 does it.
    let plain = dropped(&f, false, false);
    let (s, ev, early, last) = plain.step(0.0, 1.0);
    assert_eq!((s, ev, early, last), (OK, false, false, 1.0));
    // With early return and event mode: the step ends where a support switches.
    let i = dropped(&f, true, true);
    assert_eq!(i.unary("fmi3EnterStepMode"), OK);
    let mut t = 0.0;
    let mut switches = vec![];
    while t < 1.0 && switches.len() < 40 {
        let (s, ev, early, last) = i.step(t, 1.0 - t);
        assert_eq!(s, OK, "{:?}", i.messages());
        assert!(last > t && last <= 1.0);
        if early {
            assert!(ev, "event mode used: the switch is to be handled");
            assert!(last < 1.0);
            switches.push(last);
            // Event Mode: a step there is refused; update, then back to Step Mode.
            assert_eq!(i.unary("fmi3EnterEventMode"), OK);
            let (s, _, _, _) = i.step(last, 0.1);
            assert_eq!(s, ERROR);
            assert!(
                i.last_error().contains("not allowed in state EventMode"),
                "{}",
                i.last_error()
            );
            return check_switches(&f, &switches);
        }
        t = last;
    }
    check_switches(&f, &switches);
}

/// The first switch time, checked against fine steps of the FMI 2.0-equivalent run (no early
/// return): the contact flags change in the fine step that contains it.
fn check_switches(f: &Fmu3, switches: &[f64]) {
    assert!(!switches.is_empty(), "the dropped rover lands within 1 s");
    let t_s = switches[0];
    let fine = dropped(f, false, false);
    type GetB = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut u8, usize) -> i32;
    let gb: GetB = f.sym("fmi3GetBoolean");
    let vrs = [f.vr("contact_rl"), f.vr("contact_rr"), f.vr("contact_f")];
    let flags = |i: &Inst3| {
        let mut b = [0u8; 3];
        assert_eq!(unsafe { gb(i.c, vrs.as_ptr(), 3, b.as_mut_ptr(), 3) }, OK);
        b
    };
    let before = flags(&fine);
    let h = 1e-4;
    let mut t = 0.0;
    while flags(&fine) == before {
        assert_eq!(fine.step(t, h).0, OK);
        t += h;
        assert!(t < 1.0, "no switch in the fine run");
    }
    assert!(
        t_s > t - h - 1e-9 && t_s <= t + 1e-9,
        "early return at {t_s}, the fine run switches in ({}, {t}]",
        t - h
    );
}

#[test]
fn model_exchange_equals_fmi2_and_the_counts_are_the_descriptions() {
    let (f2, f3) = (rover2(), rover3());
    let a = f2.instantiate_me("me2", false).unwrap();
    let b = f3.me("me3").unwrap();
    type Count = unsafe extern "C" fn(*mut c_void, *mut usize) -> i32;
    let mut nx = 0;
    let mut nz = 0;
    assert_eq!(
        unsafe { f3.sym::<Count>("fmi3GetNumberOfContinuousStates")(b.c, &mut nx) },
        OK
    );
    assert_eq!(
        unsafe { f3.sym::<Count>("fmi3GetNumberOfEventIndicators")(b.c, &mut nz) },
        OK
    );
    assert_eq!(nx, f3.xml.matches("<ContinuousStateDerivative").count());
    assert_eq!(nz, f3.xml.matches("<EventIndicator").count());
    assert_eq!((nx, nz), (7, 6));
    assert_eq!(a.init_me(0.0), OK);
    assert_eq!(b.init(0.0), OK);
    let (s, _, _) = b.update();
    assert_eq!(s, OK);
    assert_eq!(b.unary("fmi3EnterContinuousTimeMode"), OK);
    let x: Vec<f64> = (0..nx).map(|k| 1e-3 * (k as f64 + 1.0)).collect();
    for (t, z) in [(0.1, 0.01), (0.2, -0.02)] {
        assert_eq!(a.set_time(t), OK);
        assert_eq!(b.set_time(t), OK);
        assert_eq!(a.set_real(&["z_rl", "zdot_rl"], &[z, 0.3]), OK);
        assert_eq!(b.set(&[("z_rl", z), ("zdot_rl", 0.3)]), OK);
        assert_eq!(a.set_states(&x), OK);
        assert_eq!(b.set_states(&x), OK);
        let (_, d2) = a.derivatives(nx);
        let (s, d3) = b.array("fmi3GetContinuousStateDerivatives", nx);
        assert_eq!(s, OK);
        assert!(d2.iter().any(|v| *v != 0.0));
        assert_eq!(d2, d3);
        assert_eq!(a.indicators(nz).1, b.array("fmi3GetEventIndicators", nz).1);
        assert_eq!(a.reals(&OUT), b.get(&OUT));
    }
    // A wrong count is refused naming it.
    let (s, _) = b.array("fmi3GetContinuousStates", nx + 1);
    assert_eq!(s, ERROR);
    assert!(
        b.last_error().contains("fmi3GetContinuousStates: nx = 8"),
        "{}",
        b.last_error()
    );
}

#[test]
fn adjoint_derivatives_are_the_transposed_directional_ones() {
    let f = rover3();
    let i = f.cs("jac", false, false).unwrap();
    assert_eq!(i.init(0.0), OK);
    assert_eq!(i.set(&[("z_rl", 0.01)]), OK);
    assert_eq!(i.step(0.0, 0.05).0, OK);
    let unknowns: Vec<u32> = ["y_ddot", "F_rl", "N_fr", "theta_x_ddot"]
        .iter()
        .map(|n| f.vr(n))
        .collect();
    let knowns: Vec<u32> = ["z_rl", "z_fr", "F_y", "zdot_fl"]
        .iter()
        .map(|n| f.vr(n))
        .collect();
    type Jac = unsafe extern "C" fn(
        *mut c_void,
        *const u32,
        usize,
        *const u32,
        usize,
        *const f64,
        usize,
        *mut f64,
        usize,
    ) -> i32;
    let dir: Jac = f.sym("fmi3GetDirectionalDerivative");
    let adj: Jac = f.sym("fmi3GetAdjointDerivative");
    let (nu, nk) = (unknowns.len(), knowns.len());
    let mut j = vec![vec![0.0; nk]; nu];
    for c in 0..nk {
        let mut seed = vec![0.0; nk];
        seed[c] = 1.0;
        let mut out = vec![0.0; nu];
        let s = unsafe {
            dir(
                i.c,
                unknowns.as_ptr(),
                nu,
                knowns.as_ptr(),
                nk,
                seed.as_ptr(),
                nk,
                out.as_mut_ptr(),
                nu,
            )
        };
        assert_eq!(s, OK, "{:?}", i.messages());
        for r in 0..nu {
            j[r][c] = out[r];
        }
    }
    assert!(
        j.iter().flatten().any(|v| v.abs() > 1.0),
        "a Jacobian that is not zero"
    );
    for r in 0..nu {
        let mut seed = vec![0.0; nu];
        seed[r] = 1.0;
        let mut out = vec![0.0; nk];
        let s = unsafe {
            adj(
                i.c,
                unknowns.as_ptr(),
                nu,
                knowns.as_ptr(),
                nk,
                seed.as_ptr(),
                nu,
                out.as_mut_ptr(),
                nk,
            )
        };
        assert_eq!(s, OK);
        assert_eq!(out, j[r], "row {r}");
    }
    // Seed and sensitivity lengths are checked.
    let seed = vec![1.0; nk];
    let mut out = vec![0.0; nu];
    let s = unsafe {
        adj(
            i.c,
            unknowns.as_ptr(),
            nu,
            knowns.as_ptr(),
            nk,
            seed.as_ptr(),
            nk + 1,
            out.as_mut_ptr(),
            nk,
        )
    };
    assert_eq!(s, ERROR);
    assert!(i.last_error().contains("nSeed"), "{}", i.last_error());
}

#[test]
fn variable_dependencies_are_the_model_structure() {
    let f = rover3();
    let i = f.cs("deps", false, false).unwrap();
    type N = unsafe extern "C" fn(*mut c_void, u32, *mut usize) -> i32;
    type D = unsafe extern "C" fn(
        *mut c_void,
        u32,
        *mut usize,
        *mut u32,
        *mut usize,
        *mut i32,
        usize,
    ) -> i32;
    let n: N = f.sym("fmi3GetNumberOfVariableDependencies");
    let d: D = f.sym("fmi3GetVariableDependencies");
    let ms = &f.xml[f.xml.find("<ModelStructure").unwrap()..];
    let mut checked = 0;
    for tag in ms
        .split('<')
        .filter(|t| t.starts_with("Output ") || t.starts_with("ContinuousStateDerivative "))
    {
        let attr = |k: &str| -> Option<String> {
            let key = format!(" {k}=\"");
            let s = tag.find(&key)? + key.len();
            Some(tag[s..s + tag[s..].find('"')?].to_string())
        };
        let vr: u32 = attr("valueReference").unwrap().parse().unwrap();
        let listed: Vec<u32> = attr("dependencies")
            .map(|s| s.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .unwrap_or_default();
        let mut k = 0;
        assert_eq!(unsafe { n(i.c, vr, &mut k) }, OK);
        assert_eq!(k, listed.len(), "vr {vr}");
        let (mut e, mut iv, mut ei, mut kinds) = (vec![9; k], vec![0; k], vec![9; k], vec![-1; k]);
        assert_eq!(
            unsafe {
                d(
                    i.c,
                    vr,
                    e.as_mut_ptr(),
                    iv.as_mut_ptr(),
                    ei.as_mut_ptr(),
                    kinds.as_mut_ptr(),
                    k,
                )
            },
            OK
        );
        assert_eq!(iv, listed, "vr {vr}");
        assert!(kinds.iter().all(|&x| (0..=5).contains(&x)));
        assert!(e.iter().chain(&ei).all(|&x| x == 0));
        checked += 1;
    }
    assert!(checked >= 20, "{checked} unknowns");
    let mut k = 0;
    assert_eq!(unsafe { n(i.c, 999_999, &mut k) }, ERROR);
    assert!(i.last_error().contains("unknown value reference 999999"));
}

#[test]
fn fmu_states_continue_bit_for_bit_and_foreign_or_damaged_ones_are_refused() {
    let f = rover3();
    let i = f.cs("states", true, true).unwrap();
    assert_eq!(i.set_enum(&[("contact", 2)]), OK);
    assert_eq!(i.init(0.0), OK);
    assert_eq!(i.unary("fmi3EnterStepMode"), OK);
    assert_eq!(i.set(&[("z_fl", 0.03)]), OK);
    let mut t = 0.0;
    for _ in 0..30 {
        t = i.step(t, 0.01).3;
    }
    let s = i.save();
    let bytes = i.serialize(s);
    let mut t1 = t;
    let mut first = vec![];
    for _ in 0..50 {
        t1 = i.step(t1, 0.01).3;
        first.push(i.get(&OUT));
    }
    // Restore the saved state into another instance (deserialized) and continue.
    let j = f.cs("restored", true, true).unwrap();
    let (st, s2) = j.deserialize(&bytes);
    assert_eq!(st, OK, "{:?}", j.messages());
    assert_eq!(j.restore(s2), OK);
    let mut t2 = t;
    let mut second = vec![];
    for _ in 0..50 {
        t2 = j.step(t2, 0.01).3;
        second.push(j.get(&OUT));
    }
    assert_eq!(first, second);
    // A state saved in Step Mode goes into an instance without event mode too.
    let k = f.cs("plain", false, false).unwrap();
    let (st, _) = k.deserialize(&bytes);
    assert_eq!(st, OK);
    // An FMI 2.0 state is refused (another description), and so is any damaged byte.
    let f2 = rover2();
    let a = f2.instantiate("fmi2", false).unwrap();
    assert_eq!(a.init(0.0), OK);
    let (_, s) = a.get_state();
    let b2 = a.serialize(s).unwrap();
    let (st, _) = j.deserialize(&b2);
    assert_eq!(st, ERROR);
    assert_eq!(j.unary("fmi3Reset"), OK);
    let mut refused = 0;
    for p in 0..bytes.len() {
        for bit in [0x01u8, 0x80] {
            let mut m = bytes.clone();
            m[p] ^= bit;
            let (st, _) = k.deserialize(&m);
            if st == ERROR {
                refused += 1;
                assert_eq!(k.unary("fmi3Reset"), OK);
            }
        }
    }
    assert_eq!(refused, 2 * bytes.len(), "every flipped bit is refused");
}

#[test]
fn refused_calls_say_why() {
    let f = rover3();
    // A wrong token, scheduled execution: NULL with the reason logged.
    let e = f
        .cs_with(
            "bad",
            "{00000000-0000-0000-0000-000000000000}",
            false,
            false,
        )
        .err()
        .unwrap();
    assert!(format!("{:?}", e.lock().unwrap()).contains("instantiationToken"));
    let i = f.cs("calls", false, false).unwrap();
    // Step Mode functions before initialisation; configuration mode; evaluate discrete states.
    assert_eq!(i.step(0.0, 0.1).0, ERROR);
    assert!(
        i.last_error()
            .contains("fmi3DoStep is not allowed in state Instantiated"),
        "{}",
        i.last_error()
    );
    assert_eq!(i.unary("fmi3Reset"), OK);
    assert_eq!(i.unary("fmi3EnterConfigurationMode"), ERROR);
    assert!(i.last_error().contains("no structural parameters"));
    assert_eq!(i.unary("fmi3Reset"), OK);
    // In FMI 3.0 the start values can be read in Instantiated.
    assert_eq!(i.get(&["k_r"]), vec![4348.983075287496]);
    // Event Mode is refused without eventModeUsed.
    assert_eq!(i.init(0.0), OK);
    assert_eq!(i.unary("fmi3EnterEventMode"), ERROR);
    assert!(
        i.last_error().contains("fmi3EnterEventMode"),
        "{}",
        i.last_error()
    );
    assert_eq!(i.unary("fmi3Reset"), OK);
    // NaN and a step past the stop time.
    assert_eq!(i.init(0.0), OK);
    assert_eq!(i.set(&[("z_rl", f64::NAN)]), ERROR);
    assert!(
        i.last_error().contains("z_rl = NaN is not finite"),
        "{}",
        i.last_error()
    );
    // A model-exchange call on a co-simulation instance.
    assert_eq!(i.unary("fmi3Reset"), OK);
    assert_eq!(i.init(0.0), OK);
    assert_eq!(i.set_time(0.5), ERROR);
    assert!(
        i.last_error()
            .contains("fmi3SetTime is a model-exchange function"),
        "{}",
        i.last_error()
    );
    // The messages are FMI 3.0's names only.
    for m in i.messages() {
        assert!(!m.contains("fmi2"), "{m}");
    }
    let _ = DISCARD;
}

#[test]
fn a_null_log_message_callback_is_allowed() {
    let f = rover3();
    type F = unsafe extern "C" fn(
        *const std::ffi::c_char,
        *const std::ffi::c_char,
        *const std::ffi::c_char,
        u8,
        u8,
        u8,
        u8,
        *const u32,
        usize,
        *mut c_void,
        *mut c_void,
        *mut c_void,
    ) -> *mut c_void;
    let inst: F = f.sym("fmi3InstantiateCoSimulation");
    let name = std::ffi::CString::new("quiet").unwrap();
    let token = std::ffi::CString::new(f.token.clone()).unwrap();
    let c = unsafe {
        inst(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        )
    };
    assert!(!c.is_null());
    let step: unsafe extern "C" fn(
        *mut c_void,
        f64,
        f64,
        u8,
        *mut u8,
        *mut u8,
        *mut u8,
        *mut f64,
    ) -> i32 = f.sym("fmi3DoStep");
    let (mut a, mut b, mut e, mut l) = (0, 0, 0, 0.0);
    // A refused call with nobody to tell: still an error, no crash.
    assert_eq!(
        unsafe { step(c, 0.0, 1.0, 0, &mut a, &mut b, &mut e, &mut l) },
        ERROR
    );
    let free: unsafe extern "C" fn(*mut c_void) = f.sym("fmi3FreeInstance");
    unsafe { free(c) };
}

#[test]
fn states_are_settable_one_by_one_in_continuous_time_mode_and_declared_reinit() {
    let f = rover3();
    // Every state may be re-initialised by the FMU at an event (the contact switches): declared.
    for s in [
        "y",
        "theta_x",
        "theta_z",
        "s_y_dot",
        "s_theta_x_dot",
        "s_theta_z_dot",
        "s_y_a",
    ] {
        let tag = f
            .xml
            .split('<')
            .find(|t| t.contains(&format!("name=\"{s}\"")))
            .unwrap();
        assert!(tag.contains("reinit=\"true\""), "{s}: {tag}");
    }
    let a = f.me("by_vector").unwrap();
    let b = f.me("by_name").unwrap();
    for i in [&a, &b] {
        assert_eq!(i.init(0.0), OK);
        assert_eq!(i.update().0, OK);
        assert_eq!(i.unary("fmi3EnterContinuousTimeMode"), OK);
        assert_eq!(i.set_time(0.01), OK);
    }
    let (_, mut x) = a.array("fmi3GetContinuousStates", 7);
    x[0] = 0.004;
    x[4] = -0.02;
    assert_eq!(a.set_states(&x), OK);
    // The same through fmi3SetFloat64, with an input in the same call.
    assert_eq!(a.set(&[("z_rl", 0.003)]), OK);
    assert_eq!(
        b.set(&[("y", 0.004), ("z_rl", 0.003), ("s_theta_x_dot", -0.02)]),
        OK,
        "{:?}",
        b.messages()
    );
    assert_eq!(
        a.array("fmi3GetContinuousStates", 7),
        b.array("fmi3GetContinuousStates", 7)
    );
    let (s, d) = b.array("fmi3GetContinuousStateDerivatives", 7);
    assert_eq!(s, OK);
    assert_eq!(a.array("fmi3GetContinuousStateDerivatives", 7).1, d);
    // A refused value changes nothing.
    let before = b.array("fmi3GetContinuousStates", 7);
    assert_eq!(b.set(&[("y", 0.5), ("z_rl", f64::NAN)]), ERROR);
    assert_eq!(b.array("fmi3GetContinuousStates", 7), before);
    // In Event Mode the states are not set one by one (they are reinit).
    assert_eq!(a.unary("fmi3EnterEventMode"), OK);
    assert_eq!(a.set(&[("y", 0.001)]), ERROR);
    assert!(a.last_error().contains("'y'"), "{}", a.last_error());
}

#[test]
fn output_derivatives_equal_fmi2s() {
    let (f2, f3) = (rover2(), rover3());
    let a = f2.instantiate("od2", false).unwrap();
    let b = f3.cs("od3", false, false).unwrap();
    assert_eq!(a.init(0.0), OK);
    assert_eq!(b.init(0.0), OK);
    assert_eq!(a.set_real(&["z_fl"], &[0.02]), OK);
    assert_eq!(b.set(&[("z_fl", 0.02)]), OK);
    assert_eq!(a.do_step(0.0, 0.013), OK);
    assert_eq!(b.step(0.0, 0.013).0, OK);
    let names = ["y", "y_dot", "theta_z", "F_fl", "N_rr"];
    let (s, d2) = a.output_derivatives(&names);
    assert_eq!(s, OK);
    let vrs: Vec<u32> = names.iter().map(|n| f3.vr(n)).collect();
    let orders = vec![1i32; names.len()];
    let mut d3 = vec![0.0; names.len()];
    type OD =
        unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i32, *mut f64, usize) -> i32;
    let od: OD = f3.sym("fmi3GetOutputDerivatives");
    let s = unsafe {
        od(
            b.c,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            d3.as_mut_ptr(),
            d3.len(),
        )
    };
    assert_eq!(s, OK, "{:?}", b.messages());
    assert!(d2.iter().any(|v| v.abs() > 1e-6));
    assert_eq!(d2, d3);
    // Order 2 is refused, naming the variable.
    let orders2 = vec![2i32; names.len()];
    let s = unsafe {
        od(
            b.c,
            vrs.as_ptr(),
            vrs.len(),
            orders2.as_ptr(),
            d3.as_mut_ptr(),
            d3.len(),
        )
    };
    assert_eq!(s, ERROR);
    assert!(
        b.last_error().contains("order 2 for 'y'"),
        "{}",
        b.last_error()
    );
}
