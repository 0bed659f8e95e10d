//! The built FMU (`target/fmu/MarsRover/`, rebuilt by `cargo run --release -p fmu_build`) driven
//! through its C functions as an FMI 2.0 co-simulation master drives it.
//!
//! Every value that is checked is checked against a reference that does not come from the FMU
//! itself: closed-form solutions of the symmetric vehicle (whose vertical, roll and pitch motions
//! decouple into three damped oscillators), e^{A t} of the system assembled from the documented equations (docs/rover.md) for the
//! asymmetric default vehicle, an independent forward-Euler recursion, finite differences, the
//! same FMU run without the call under test, and the rules of the standard.
//!
//! Run with `cargo test --release --test fmi_host` after `cargo run --release -p fmu_build`
//! (MARS_ROVER_FMU_DIR points the tests at another unpacked FMU).

use fmi_hosts::host;
use fmi_hosts::host::{record, Callbacks, Fmu, Instance, Log, DISCARD, ERROR, OK};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::f64::consts::PI;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

// ---------------------------------------------------------------------------------------------
// Variables and constants of the interface (docs/variables.md, docs/rover.md)
// ---------------------------------------------------------------------------------------------

/// Every Real output and every input, in the order of the interface table (docs/variables.md).
use fmi_hosts::host::{INPUTS, REAL_OUTPUTS as OUTPUTS};

/// The physical state as outputs: displacements, then rates.
const STATE: [&str; 6] = [
    "y",
    "theta_x",
    "theta_z",
    "y_dot",
    "theta_x_dot",
    "theta_z_dot",
];

/// The initial-condition parameters matching [`STATE`].
const STATE_0: [&str; 6] = [
    "y_0",
    "theta_x_0",
    "theta_z_0",
    "y_dot_0",
    "theta_x_dot_0",
    "theta_z_dot_0",
];

/// The modal data (calculated parameters).
const MODAL: [&str; 6] = ["f_1", "f_2", "f_3", "zeta_1", "zeta_2", "zeta_3"];

/// fmi2StatusKind.
const DO_STEP_STATUS: c_int = 0;
const PENDING_STATUS: c_int = 1;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// The thesis run (its Figures 14 and 15): y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad.
const THESIS_RUN: [(&str, f64); 3] = [
    ("y_0", 0.041 * 0.3048),
    ("theta_x_0", 0.016),
    ("theta_z_0", 0.0293),
];

/// The documented defaults (docs/rover.md, "Parameters") used to check derived outputs.
const B_DEFAULT: f64 = 0.88265;
const A_DEFAULT: f64 = 0.56515;
const L1_DEFAULT: f64 = 0.5334;
const L2_DEFAULT: f64 = 0.5842;
/// The thesis's sprung weight w_r = 49 lbf.
const W_DEFAULT: f64 = 49.0 * 4.448_221_615_260_5;

// ---------------------------------------------------------------------------------------------
// Helpers: loading, status checks, stepping
// ---------------------------------------------------------------------------------------------

/// The unpacked FMU, loaded once per test.
fn load() -> Fmu {
    Fmu::load(&host::default_dir()).expect("load the built FMU (cargo run --release -p fmu_build)")
}

/// An instance with the right GUID and resource location, debug logging off.
fn instance<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    fmu.instantiate(name, false)
        .unwrap_or_else(|log| panic!("fmi2Instantiate {name}: {:?}", log.lock().unwrap()))
}

/// Asserts fmi2OK, showing the log otherwise.
fn ok(inst: &Instance, status: i32, what: &str) {
    assert_eq!(
        status,
        OK,
        "{what}: status {status}; log {:?}",
        inst.messages()
    );
}

/// Whether `msg` names `needle`: an identifier as a whole word, anything else as a substring.
fn mentions(msg: &str, needle: &str) -> bool {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    if needle.chars().all(ident) {
        msg.split(|c: char| !ident(c)).any(|w| w == needle)
    } else {
        msg.contains(needle)
    }
}

/// Runs `call`, which must return fmi2Error and log an fmi2Error message naming every needle;
/// returns the message.
fn refused(inst: &Instance, what: &str, needles: &[&str], call: impl FnOnce() -> i32) -> String {
    let mark = inst.messages().len();
    let status = call();
    let new = inst.messages()[mark..].to_vec();
    assert_eq!(
        status, ERROR,
        "{what}: expected fmi2Error, got {status}; log {new:?}"
    );
    new.iter()
        .find(|(s, _, m)| *s == ERROR && needles.iter().all(|n| mentions(m, n)))
        .unwrap_or_else(|| panic!("{what}: no fmi2Error message naming {needles:?}; log {new:?}"))
        .2
        .clone()
}

/// fmi2GetRealStatus(fmi2LastSuccessfulTime): the FMU's communication time.
fn time(inst: &Instance) -> f64 {
    let mut t = f64::NAN;
    let s = unsafe { (inst.fmu.f.get_real_status)(inst.c, LAST_SUCCESSFUL_TIME, &mut t) };
    ok(inst, s, "fmi2GetRealStatus(fmi2LastSuccessfulTime)");
    t
}

/// One communication step from the FMU's own time; checks that it lands on t + h bit for bit.
fn step(inst: &Instance, h: f64) -> f64 {
    let t = time(inst);
    ok(inst, inst.do_step(t, h), &format!("fmi2DoStep({t}, {h})"));
    let now = time(inst);
    assert_eq!(
        now.to_bits(),
        (t + h).to_bits(),
        "fmi2DoStep({t}, {h}) landed on {now}"
    );
    now
}

/// Steps to `target` with the step sizes `next_h` yields, the last one shortened to land on it.
fn run_to(inst: &Instance, target: f64, next_h: &mut impl FnMut() -> f64) {
    let mut t = time(inst);
    while target - t > 1e-12 {
        let h = next_h();
        let h = if target - t <= h * (1.0 + 1e-9) {
            target - t
        } else {
            h
        };
        t = step(inst, h);
    }
}

/// Steps to `target` with steps of `h` (the last one shortened).
fn step_to(inst: &Instance, target: f64, h: f64) {
    run_to(inst, target, &mut || h);
}

/// Sets Real start values (fmi2SetReal before fmi2EnterInitializationMode).
fn set_reals(inst: &Instance, values: &[(&str, f64)]) {
    let (names, vals): (Vec<&str>, Vec<f64>) = values.iter().copied().unzip();
    ok(
        inst,
        inst.set_real(&names, &vals),
        &format!("fmi2SetReal {names:?}"),
    );
}

/// An instance with the given start values, initialised at `t0` (stop time `stop`).
fn started<'a>(
    fmu: &'a Fmu,
    name: &str,
    t0: f64,
    stop: Option<f64>,
    reals: &[(&str, f64)],
    ints: &[(&str, i32)],
) -> Instance<'a> {
    let inst = instance(fmu, name);
    set_reals(&inst, reals);
    for &(n, v) in ints {
        ok(
            &inst,
            inst.set_integer(&[n], &[v]),
            &format!("fmi2SetInteger {n} = {v}"),
        );
    }
    ok(
        &inst,
        inst.setup(t0, stop),
        "fmi2SetupExperiment + fmi2EnterInitializationMode",
    );
    ok(&inst, inst.exit_init(), "fmi2ExitInitializationMode");
    inst
}

/// fmi2GetFMUstate that must succeed.
fn save(inst: &Instance) -> *mut c_void {
    let (s, st) = inst.get_state();
    ok(inst, s, "fmi2GetFMUstate");
    assert!(!st.is_null());
    st
}

/// fmi2SetFMUstate that must succeed.
fn restore(inst: &Instance, st: *mut c_void) {
    ok(inst, inst.set_state(st), "fmi2SetFMUstate");
}

/// The Real outputs after each of `n` steps of `h`.
fn trajectory(inst: &Instance, n: usize, h: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            step(inst, h);
            inst.reals(&OUTPUTS)
        })
        .collect()
}

/// The largest magnitude of each column.
fn peaks(rows: &[Vec<f64>]) -> Vec<f64> {
    let mut p = vec![0.0f64; rows[0].len()];
    for r in rows {
        for (p, x) in p.iter_mut().zip(r) {
            *p = p.max(x.abs());
        }
    }
    p
}

/// Asserts |got - want| <= rel * peak (+ a tiny absolute floor) for every entry.
fn assert_close(what: &str, names: &[&str], got: &[f64], want: &[f64], peak: &[f64], rel: f64) {
    for i in 0..got.len() {
        let tol = rel * peak[i] + 1e-15;
        let err = (got[i] - want[i]).abs();
        assert!(
            err <= tol,
            "{what}: {} = {:e}, reference {:e}, error {err:e} > {tol:e} ({rel:e} of peak {:e})",
            names[i],
            got[i],
            want[i],
            peak[i]
        );
    }
}

/// The largest error relative to the peak over all rows (for diagnostics in messages).
fn worst(got: &[Vec<f64>], want: &[Vec<f64>], peak: &[f64]) -> f64 {
    let mut w = 0.0f64;
    for (g, r) in got.iter().zip(want) {
        for i in 0..g.len() {
            if peak[i] > 0.0 {
                w = w.max((g[i] - r[i]).abs() / peak[i]);
            }
        }
    }
    w
}

// ---------------------------------------------------------------------------------------------
// Independent references: damped oscillators and the symmetric vehicle
// ---------------------------------------------------------------------------------------------

/// m x'' + c x' + k x = 0 with x(0) = x0, x'(0) = v0 (underdamped).
#[derive(Clone, Copy, Debug)]
struct Osc {
    m: f64,
    c: f64,
    k: f64,
    x0: f64,
    v0: f64,
}

impl Osc {
    /// x, x', x'' at t.
    fn at(&self, t: f64) -> [f64; 3] {
        let wn2 = self.k / self.m;
        let sigma = self.c / (2.0 * self.m);
        let wd = (wn2 - sigma * sigma).sqrt();
        let e = (-sigma * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (self.x0 * c + (self.v0 + sigma * self.x0) / wd * s);
        let v = e * (self.v0 * c - (wn2 * self.x0 + sigma * self.v0) / wd * s);
        [x, v, -(self.c * v + self.k * x) / self.m]
    }

    /// Undamped natural frequency, Hz.
    fn f(&self) -> f64 {
        (self.k / self.m).sqrt() / (2.0 * PI)
    }

    /// Damping ratio.
    fn zeta(&self) -> f64 {
        self.c / (2.0 * (self.k * self.m).sqrt())
    }

    /// One forward-Euler step of length dt (DYNAMO: every level from the previous rates).
    fn euler(&self, x: f64, v: f64, dt: f64) -> (f64, f64) {
        (x + dt * v, v + dt * (-(self.k * x + self.c * v) / self.m))
    }
}

/// A vehicle with l_1 = l_2 = l, a = b, k_r = k_f = k, c_r = c_f = c: vertical, roll and pitch
/// decouple (the coupling terms a (l_2 - l_1) and the (a - b) terms vanish), so each is a damped
/// oscillator:
///   m y'' + 4 c y' + 4 k y = 0,
///   I_xx theta_x'' + 2 l^2 c theta_x' + (2 l^2 k - m g h) theta_x = 0,
///   I_zz theta_z'' + 2 (a^2 + b^2) c theta_z' + (2 (a^2 + b^2) k - m g h) theta_z = 0.
#[derive(Clone, Copy, Debug)]
struct Sym {
    m: f64,
    ixx: f64,
    izz: f64,
    a: f64,
    l: f64,
    k: f64,
    c: f64,
    h: f64,
    g: f64,
}

const SYM: Sym = Sym {
    m: 30.0,
    ixx: 6.0,
    izz: 10.0,
    a: 0.7,
    l: 0.55,
    k: 5000.0,
    c: 40.0,
    h: 0.254,
    g: 9.81,
};

impl Sym {
    /// The parameter start values of this vehicle.
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("m_r", self.m),
            ("I_xx", self.ixx),
            ("I_zz", self.izz),
            ("a", self.a),
            ("b", self.a),
            ("l_1", self.l),
            ("l_2", self.l),
            ("h", self.h),
            ("g", self.g),
            ("k_r", self.k),
            ("k_f", self.k),
            ("c_r", self.c),
            ("c_f", self.c),
        ]
    }

    /// (mass or inertia, damping, stiffness) of the vertical, roll and pitch motions.
    fn modes(&self) -> [(f64, f64, f64); 3] {
        let wh = self.m * self.g * self.h;
        let (l2, ab2) = (
            2.0 * self.l * self.l,
            2.0 * (self.a * self.a + self.a * self.a),
        );
        [
            (self.m, 4.0 * self.c, 4.0 * self.k),
            (self.ixx, l2 * self.c, l2 * self.k - wh),
            (self.izz, ab2 * self.c, ab2 * self.k - wh),
        ]
    }

    /// The three oscillators from initial displacements and rates.
    fn oscillators(&self, q0: [f64; 3], qd0: [f64; 3]) -> [Osc; 3] {
        let m = self.modes();
        [0, 1, 2].map(|i| Osc {
            m: m[i].0,
            c: m[i].1,
            k: m[i].2,
            x0: q0[i],
            v0: qd0[i],
        })
    }

    /// Every Real output (OUTPUTS order) from the motion [q, q', q''] per DOF and the ground
    /// z, z' under [rl, rr, fl, fr], by docs/rover.md, "Wheels" and "Outputs" (pinned axle).
    fn outputs(&self, dof: [[f64; 3]; 3], z: [f64; 4], zd: [f64; 4]) -> Vec<f64> {
        let (a, l) = (self.a, self.l);
        let [y, tx, tz] = dof;
        let defl = |p: usize| {
            // Deflection of rl, rr, front pair (the derivative level p: 0 position, 1 rate).
            let zi = |i: usize| if p == 0 { z[i] } else { zd[i] };
            [
                y[p] + l * tx[p] - a * tz[p] - zi(0),
                y[p] - l * tx[p] - a * tz[p] - zi(1),
                y[p] + a * tz[p] - 0.5 * (zi(2) + zi(3)),
            ]
        };
        let (d, dd) = (defl(0), defl(1));
        let f = [0, 1, 2].map(|i| -(self.k * d[i] + self.c * dd[i]));
        let forces = [f[0], f[1], f[2], f[2]];
        let w4 = self.m * self.g / 4.0;
        let mut out = vec![
            y[0],
            y[1],
            y[2],
            tx[0],
            tx[1],
            tx[2],
            tz[0],
            tz[1],
            tz[2],
            y[0] + a * tz[0],
        ];
        out.extend(forces);
        out.extend(forces.map(|f| w4 + f));
        out
    }
}

// ---------------------------------------------------------------------------------------------
// Raw instantiation (NULL arguments)
// ---------------------------------------------------------------------------------------------

/// fmi2Instantiate with any argument NULL; whether an instance was created (it is freed) and
/// what was logged.
fn try_instantiate(
    fmu: &Fmu,
    name: Option<&str>,
    fmu_type: c_int,
    guid: Option<&str>,
    with_callbacks: bool,
) -> (bool, Vec<(i32, String, String)>) {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let cb = Callbacks {
        logger: Some(record),
        allocate: None,
        free: None,
        step_finished: None,
        env: &*log as *const Log as *mut c_void,
    };
    let cstr = |s: Option<&str>| s.map(|s| CString::new(s).unwrap());
    let (name, guid, res) = (cstr(name), cstr(guid), cstr(Some(&fmu.resource_uri())));
    let p = |s: &Option<CString>| s.as_ref().map_or(null(), |s| s.as_ptr());
    let cb_ptr: *const Callbacks = if with_callbacks { &cb } else { null() };
    let c = unsafe { (fmu.f.instantiate)(p(&name), fmu_type, p(&guid), p(&res), cb_ptr, 0, 0) };
    let created = !c.is_null();
    if created {
        unsafe { (fmu.f.free_instance)(c) };
    }
    let messages = log.lock().unwrap().clone();
    (created, messages)
}

// ---------------------------------------------------------------------------------------------
// 1. Lifecycle and every exported function
// ---------------------------------------------------------------------------------------------

/// The whole life of an instance as the standard's state machine prescribes: types platform and
/// version; debug logging with a category list (an unknown category is an fmi2Error naming it);
/// setupExperiment(0, 2), initialization, a doStep loop to 2.0, every output read; the status
/// functions (last successful time, terminated = false, the others fmi2Discard); fmi2CancelStep
/// with no step in progress is an fmi2Error; terminate, reset, the same run again bit for bit;
/// free. The outputs at 2.0 satisfy the documented identities (docs/rover.md: y_a = y + b theta_z when pinned,
/// N = static share + F, F_fl = F_fr), with the static shares from the documented defaults.
#[test]
fn lifecycle_runs_twice_identically_and_every_function_answers() {
    let fmu = load();
    let f = &fmu.f;
    let platform = unsafe { CStr::from_ptr((f.get_types_platform)()) };
    assert_eq!(platform.to_str().unwrap(), "default");
    let version = unsafe { CStr::from_ptr((f.get_version)()) };
    assert_eq!(version.to_str().unwrap(), "2.0");

    let inst = instance(&fmu, "lifecycle");
    // A category list of known categories is accepted.
    let cats = [c"logStatusDiscard", c"logStatusWarning"].map(|c| c.as_ptr());
    let s = unsafe { (f.set_debug_logging)(inst.c, 1, cats.len(), cats.as_ptr()) };
    ok(
        &inst,
        s,
        "fmi2SetDebugLogging(logStatusDiscard, logStatusWarning)",
    );
    // An unknown one is an error that names it; fmi2Reset leaves the Error state.
    let bad = [c"logStatusDiscard", c"logNoSuchCategory"].map(|c| c.as_ptr());
    refused(
        &inst,
        "fmi2SetDebugLogging(unknown)",
        &["logNoSuchCategory"],
        || unsafe { (f.set_debug_logging)(inst.c, 1, bad.len(), bad.as_ptr()) },
    );
    ok(&inst, inst.reset(), "fmi2Reset after fmi2Error");
    let s = unsafe { (f.set_debug_logging)(inst.c, 1, cats.len(), cats.as_ptr()) };
    ok(&inst, s, "fmi2SetDebugLogging after reset");

    let run = |label: &str| -> (Vec<f64>, f64) {
        set_reals(&inst, &THESIS_RUN);
        let s = unsafe { (f.setup_experiment)(inst.c, 0, 0.0, 0.0, 1, 2.0) };
        ok(&inst, s, "fmi2SetupExperiment(start 0, stop 2)");
        ok(
            &inst,
            unsafe { (f.enter_initialization_mode)(inst.c) },
            "enter init",
        );
        // Outputs are readable in initialization mode: the initial displacement.
        assert_eq!(
            inst.reals(&["y"])[0],
            0.041 * 0.3048,
            "{label}: y in initialization mode"
        );
        ok(
            &inst,
            unsafe { (f.exit_initialization_mode)(inst.c) },
            "exit init",
        );
        let h = 0.01;
        for i in 0..200 {
            let t = i as f64 * h;
            ok(
                &inst,
                inst.do_step(t, h),
                &format!("{label}: fmi2DoStep({t}, {h})"),
            );
        }
        let t_end = time(&inst);
        assert_eq!(
            t_end.to_bits(),
            (199.0 * h + h).to_bits(),
            "{label}: last successful time"
        );
        assert!((t_end - 2.0).abs() < 1e-14);
        (inst.reals(&OUTPUTS), t_end)
    };

    let (first, _) = run("first run");
    assert!(first.iter().all(|v| v.is_finite()), "{first:?}");
    let o = |n: &str| first[OUTPUTS.iter().position(|x| *x == n).unwrap()];
    // y_a = y + b theta_z (pinned), F_fl = F_fr, N = static share + F (docs/rover.md, "Outputs").
    assert!((o("y_a") - (o("y") + B_DEFAULT * o("theta_z"))).abs() < 1e-15);
    assert_eq!(o("F_fl"), o("F_fr"));
    let rear = W_DEFAULT * B_DEFAULT / (A_DEFAULT + B_DEFAULT);
    let front = W_DEFAULT * A_DEFAULT / (A_DEFAULT + B_DEFAULT);
    let l12 = L1_DEFAULT + L2_DEFAULT;
    let shares = [
        rear * L1_DEFAULT / l12,
        rear * L2_DEFAULT / l12,
        front / 2.0,
        front / 2.0,
    ];
    for (i, w) in ["rl", "rr", "fl", "fr"].iter().enumerate() {
        let n = o(&format!("N_{w}")) - o(&format!("F_{w}"));
        assert!(
            (n - shares[i]).abs() < 1e-9,
            "static share of {w}: {n} vs {}",
            shares[i]
        );
    }
    // The motion has decayed but not vanished after 2 s.
    assert!(o("y").abs() < 0.041 * 0.3048 && o("y") != 0.0);

    // The other getters: enumerations at their defaults (pinned, full, exact, unilateral), the
    // Booleans, Strings with n = 0.
    let (s, e) = inst.get_integer(&["front_mount", "coupling", "solver", "contact"]);
    ok(&inst, s, "fmi2GetInteger");
    assert_eq!(e, vec![1, 2, 1, 2]);
    let (s, flags) = inst.get_boolean(&["lift_off", "contact_rl", "contact_rr", "contact_f"]);
    ok(&inst, s, "fmi2GetBoolean");
    let loads: Vec<f64> = ["N_rl", "N_rr", "N_fl", "N_fr"]
        .iter()
        .map(|n| o(n))
        .collect();
    // Unilateral contact: no load below zero; lift_off while a support is off the ground.
    assert!(loads.iter().all(|&n| n >= 0.0), "{loads:?}");
    assert_eq!(flags[0], flags[1..].iter().any(|&on| !on), "{flags:?}");
    let mut strings: [*const c_char; 1] = [null()];
    ok(
        &inst,
        unsafe { (f.get_string)(inst.c, null(), 0, strings.as_mut_ptr()) },
        "GetString n=0",
    );
    ok(
        &inst,
        unsafe { (f.set_string)(inst.c, null(), 0, null()) },
        "SetString n = 0",
    );
    ok(
        &inst,
        unsafe { (f.set_boolean)(inst.c, null(), 0, null()) },
        "SetBoolean n = 0",
    );

    // Status functions.
    let mut b: c_int = 7;
    ok(
        &inst,
        unsafe { (f.get_boolean_status)(inst.c, TERMINATED, &mut b) },
        "fmi2Terminated",
    );
    assert_eq!(b, 0, "fmi2GetBooleanStatus(fmi2Terminated)");
    let mark = inst.messages().len();
    let mut st: c_int = 0;
    assert_eq!(
        unsafe { (f.get_status)(inst.c, DO_STEP_STATUS, &mut st) },
        DISCARD
    );
    let mut i: c_int = 0;
    assert_eq!(
        unsafe { (f.get_integer_status)(inst.c, DO_STEP_STATUS, &mut i) },
        DISCARD
    );
    let mut sp: *const c_char = null();
    assert_eq!(
        unsafe { (f.get_string_status)(inst.c, PENDING_STATUS, &mut sp) },
        DISCARD
    );
    // logStatusDiscard is on: the three fmi2Discard results were logged in that category.
    let discards: Vec<_> = inst.messages()[mark..]
        .iter()
        .filter(|m| m.0 == DISCARD && m.1 == "logStatusDiscard")
        .cloned()
        .collect();
    assert_eq!(discards.len(), 3, "{:?}", inst.messages());
    // fmi2CancelStep without a pending step: fmi2Error; the state from before recovers.
    let before = save(&inst);
    refused(&inst, "fmi2CancelStep", &["fmi2CancelStep"], || unsafe {
        (f.cancel_step)(inst.c)
    });
    restore(&inst, before);
    ok(&inst, inst.free_state(before), "fmi2FreeFMUstate");

    ok(&inst, unsafe { (f.terminate)(inst.c) }, "fmi2Terminate");
    // Outputs and status stay readable after terminate.
    assert_eq!(inst.reals(&OUTPUTS), first);
    ok(
        &inst,
        unsafe { (f.get_boolean_status)(inst.c, TERMINATED, &mut b) },
        "status",
    );
    // Stepping after terminate is not allowed; fmi2Reset leaves both Terminated and Error.
    let t_end = time(&inst);
    refused(
        &inst,
        "fmi2DoStep after fmi2Terminate",
        &["fmi2DoStep", "Terminated"],
        || inst.do_step(t_end, 0.01),
    );
    ok(&inst, unsafe { (f.reset)(inst.c) }, "fmi2Reset");
    let (second, _) = run("after reset");
    assert_eq!(second, first, "the run after fmi2Reset differs");
    ok(&inst, inst.terminate(), "fmi2Terminate");
    drop(inst); // fmi2FreeInstance
}

/// Debug logging categories (the description's LogCategories): logStatusDiscard is logged
/// only while its category is on, by a list (loggingOn = true with the category, then false
/// with it) and by nCategories = 0 (all on, all off).
#[test]
fn debug_logging_categories_switch_messages() {
    let fmu = load();
    let f = &fmu.f;
    let inst = started(&fmu, "logging", 0.0, None, &[], &[]);
    let discards = |label: &str| -> usize {
        let mark = inst.messages().len();
        let mut st: c_int = 0;
        let s = unsafe { (f.get_status)(inst.c, DO_STEP_STATUS, &mut st) };
        assert_eq!(s, DISCARD, "{label}");
        inst.messages()[mark..]
            .iter()
            .filter(|m| m.0 == DISCARD && m.1 == "logStatusDiscard")
            .count()
    };
    assert_eq!(discards("logging off at instantiation"), 0);
    let cat = [c"logStatusDiscard".as_ptr()];
    ok(
        &inst,
        unsafe { (f.set_debug_logging)(inst.c, 1, 1, cat.as_ptr()) },
        "on [discard]",
    );
    assert_eq!(discards("logStatusDiscard on"), 1);
    ok(
        &inst,
        unsafe { (f.set_debug_logging)(inst.c, 0, 1, cat.as_ptr()) },
        "off [discard]",
    );
    assert_eq!(discards("logStatusDiscard off"), 0);
    ok(
        &inst,
        unsafe { (f.set_debug_logging)(inst.c, 1, 0, null()) },
        "all on",
    );
    assert_eq!(discards("all categories on"), 1);
    ok(
        &inst,
        unsafe { (f.set_debug_logging)(inst.c, 0, 0, null()) },
        "all off",
    );
    assert_eq!(discards("all categories off"), 0);
    // A NULL entry in the category list is refused.
    let with_null = [c"logCalls".as_ptr(), null()];
    refused(
        &inst,
        "fmi2SetDebugLogging(NULL category)",
        &["categories"],
        || unsafe { (f.set_debug_logging)(inst.c, 1, 2, with_null.as_ptr()) },
    );
}

/// The category logCalls, which the description declares as "Every FMI call with its main
/// arguments": with it on, fmi2DoStep and fmi2SetReal are traced in that category.
#[test]
fn log_calls_category_traces_calls() {
    let fmu = load();
    let inst = started(&fmu, "trace", 0.0, None, &[], &[]);
    let cat = [c"logCalls".as_ptr()];
    let s = unsafe { (fmu.f.set_debug_logging)(inst.c, 1, 1, cat.as_ptr()) };
    ok(&inst, s, "fmi2SetDebugLogging(on, logCalls)");
    let mark = inst.messages().len();
    ok(&inst, inst.set_real(&["z_rl"], &[0.01]), "fmi2SetReal");
    step(&inst, 0.01);
    let calls: Vec<_> = inst.messages()[mark..]
        .iter()
        .filter(|m| m.1 == "logCalls")
        .map(|m| m.2.clone())
        .collect();
    for function in ["fmi2SetReal", "fmi2DoStep"] {
        assert!(
            calls.iter().any(|m| m.contains(function)),
            "logCalls is on but {function} was not traced; logCalls messages: {calls:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Start values of every kind against closed form
// ---------------------------------------------------------------------------------------------

/// The initial conditions of the closed-form checks.
const Q0: [f64; 3] = [0.01, 0.02, -0.015];
const QD0: [f64; 3] = [0.05, -0.1, 0.2];

/// The symmetric vehicle with the initial conditions [`Q0`], [`QD0`].
fn sym_start() -> Vec<(&'static str, f64)> {
    let mut p = SYM.params();
    for i in 0..3 {
        p.push((STATE_0[i], Q0[i]));
        p.push((STATE_0[3 + i], QD0[i]));
    }
    p
}

/// Start values of every parameter kind take effect: fixed Reals (m_r, I_xx, I_zz, a, b, l_1,
/// l_2, h, g), tunable Reals (k_r, k_f, c_r, c_f), enumerations (coupling, solver by
/// fmi2SetInteger) and the six initial conditions. The symmetric vehicle's three decoupled
/// oscillators give every Real output in closed form at t = 0.5, 1, 2 (to 1e-9 of each output's
/// peak), with both couplings (the coupling terms vanish when l_1 = l_2); lift_off agrees with
/// the closed-form loads; f_1..f_3 are the undamped frequencies sqrt(K/M)/2pi ascending, the
/// vertical one sqrt(4k/m)/2pi, with zeta = C/(2 sqrt(K M)), to 1e-9.
#[test]
fn start_values_give_the_closed_form_symmetric_vehicle() {
    let fmu = load();
    let start = sym_start();
    let osc = SYM.oscillators(Q0, QD0);
    let reference = |t: f64| SYM.outputs(osc.map(|o| o.at(t)), [0.0; 4], [0.0; 4]);
    let grid: Vec<Vec<f64>> = (0..=2000).map(|i| reference(i as f64 * 1e-3)).collect();
    let peak = peaks(&grid);

    for coupling in [1, 2] {
        // The closed form is that of linear wheels, and these initial conditions take a wheel
        // load below zero (lift_off is checked): the bilateral law, set explicitly.
        let inst = started(
            &fmu,
            "sym",
            0.0,
            Some(2.0),
            &start,
            &[("coupling", coupling), ("contact", 1)],
        );
        let (s, e) = inst.get_integer(&["coupling", "solver", "front_mount", "contact"]);
        ok(&inst, s, "fmi2GetInteger");
        assert_eq!(e, vec![coupling, 1, 1, 1]);
        assert_eq!(inst.reals(&["m_r", "k_r"]), vec![SYM.m, SYM.k]);
        // Modal data: one mode per oscillator, ascending.
        let mut modes: Vec<(f64, f64)> = osc.iter().map(|o| (o.f(), o.zeta())).collect();
        modes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let modal = inst.reals(&MODAL);
        for i in 0..3 {
            let (f, z) = modes[i];
            assert!(
                (modal[i] - f).abs() <= 1e-9 * f,
                "f_{}: {} vs {f}",
                i + 1,
                modal[i]
            );
            assert!(
                (modal[3 + i] - z).abs() <= 1e-9 * z,
                "zeta_{}: {} vs {z}",
                i + 1,
                modal[3 + i]
            );
        }
        let f_vertical = (4.0 * SYM.k / SYM.m).sqrt() / (2.0 * PI);
        let zeta_vertical = 4.0 * SYM.c / (2.0 * (4.0 * SYM.k * SYM.m).sqrt());
        let j = (0..3)
            .find(|&i| (modal[i] - f_vertical).abs() <= 1e-9 * f_vertical)
            .unwrap_or_else(|| panic!("no f_i equals the vertical {f_vertical}: {modal:?}"));
        assert!((modal[3 + j] - zeta_vertical).abs() <= 1e-9 * zeta_vertical);

        for t in [0.5, 1.0, 2.0] {
            step_to(&inst, t, 0.01);
            let got = inst.reals(&OUTPUTS);
            let want = reference(t);
            assert_close(
                &format!("coupling {coupling}, t = {t}"),
                &OUTPUTS,
                &got,
                &want,
                &peak,
                1e-9,
            );
            let loads = &want[14..18];
            if loads.iter().all(|n| n.abs() > 1e-6) {
                let (s, lift) = inst.get_boolean(&["lift_off"]);
                ok(&inst, s, "fmi2GetBoolean");
                assert_eq!(
                    lift[0],
                    loads.iter().any(|&n| n < 0.0),
                    "lift_off at {t}: {loads:?}"
                );
            }
        }
    }
}

/// The thesis's vehicle in SI (docs/rover.md, "Parameters"), for references built from the documented equations alone.
const M_R: f64 = 22.18273246455367;
const I_XX: f64 = 5.057200947276123;
const I_ZZ: f64 = 9.043305715370439;
const H: f64 = 0.254;
const G: f64 = 9.825789473684212;
const K_WHEEL: f64 = 4348.983075287496;
const C_WHEEL: f64 = 29.187805874412724;

/// The free motion x' = A x, x = [q, q'], of the documented equations for the default vehicle
/// (pinned axle), assembled from the wheel geometry: K = sum k g g^T - w_r h on the roll and
/// pitch diagonal, C = sum c g g^T; the thesis coupling drops the roll-pitch entries of both.
fn default_system(coupling: i32) -> SMatrix<f64, 6, 6> {
    let (a, b, l1, l2) = (A_DEFAULT, B_DEFAULT, L1_DEFAULT, L2_DEFAULT);
    let wheels = [
        ([1.0, l2, -a], K_WHEEL, C_WHEEL),
        ([1.0, -l1, -a], K_WHEEL, C_WHEEL),
        ([1.0, 0.0, b], 2.0 * K_WHEEL, 2.0 * C_WHEEL),
    ];
    let (mut k, mut c) = (Matrix3::<f64>::zeros(), Matrix3::<f64>::zeros());
    for (g, kw, cw) in wheels {
        let g = Vector3::from(g);
        k += g * g.transpose() * kw;
        c += g * g.transpose() * cw;
    }
    k[(1, 1)] -= M_R * G * H;
    k[(2, 2)] -= M_R * G * H;
    if coupling == 1 {
        for m in [&mut k, &mut c] {
            m[(1, 2)] = 0.0;
            m[(2, 1)] = 0.0;
        }
    }
    let minv = Matrix3::from_diagonal(&Vector3::new(1.0 / M_R, 1.0 / I_XX, 1.0 / I_ZZ));
    let mut sys = SMatrix::<f64, 6, 6>::zeros();
    sys.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&Matrix3::identity());
    sys.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-minv * k));
    sys.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-minv * c));
    sys
}

/// coupling (fmi2SetInteger) acts on the default, asymmetric vehicle (l_1 != l_2, a != b) as
/// The documentation prescribes (docs/rover.md, "Coupling"): for both couplings the thesis run's free motion equals
/// e^{A t} x0 of the system assembled from the documented equations (to 1e-9 of the peak at t = 0.5, 1, 2), the
/// modal data are the damped eigenvalue pairs of A (f = |lambda|/2pi, zeta = -Re/|lambda|,
/// ascending, to 1e-9), and the two couplings give measurably different motions.
#[test]
fn coupling_start_value_follows_model_md_on_the_asymmetric_vehicle() {
    let fmu = load();
    let x0 = SVector::<f64, 6>::from([
        THESIS_RUN[0].1,
        THESIS_RUN[1].1,
        THESIS_RUN[2].1,
        0.0,
        0.0,
        0.0,
    ]);
    let mut at_one = Vec::new();
    for coupling in [1, 2] {
        let sys = default_system(coupling);
        let free = |t: f64| -> Vec<f64> { ((sys * t).exp() * x0).iter().copied().collect() };
        let peak = peaks(&(0..=200).map(|i| free(i as f64 * 0.01)).collect::<Vec<_>>());
        let mut modes: Vec<(f64, f64)> = sys
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| (l.norm() / (2.0 * PI), -l.re / l.norm()))
            .collect();
        modes.sort_by(|x, y| x.0.total_cmp(&y.0));
        assert_eq!(modes.len(), 3, "three vibration modes: {modes:?}");

        // e^{A t} is the motion on linear wheels, and the thesis release takes the front loads
        // below zero at once: the bilateral law, set explicitly (with coupling = 1 it is the
        // thesis's own model).
        let inst = started(
            &fmu,
            "coupling",
            0.0,
            Some(2.0),
            &THESIS_RUN,
            &[("coupling", coupling), ("contact", 1)],
        );
        let modal = inst.reals(&MODAL);
        for (i, (f, z)) in modes.iter().enumerate() {
            assert!(
                (modal[i] - f).abs() <= 1e-9 * f,
                "coupling {coupling}: f_{} = {} vs {f}",
                i + 1,
                modal[i]
            );
            assert!(
                (modal[3 + i] - z).abs() <= 1e-9 * z,
                "coupling {coupling}: zeta_{} = {} vs {z}",
                i + 1,
                modal[3 + i]
            );
        }
        for t in [0.5, 1.0, 2.0] {
            step_to(&inst, t, 0.01);
            let got = inst.reals(&STATE);
            let what = format!("coupling {coupling}, t = {t}");
            assert_close(&what, &STATE, &got, &free(t), &peak, 1e-9);
            if t == 1.0 {
                at_one.push((got, peak.clone()));
            }
        }
    }
    let ((x1, p1), (x2, _)) = (&at_one[0], &at_one[1]);
    let diff = (0..6)
        .map(|i| (x1[i] - x2[i]).abs() / p1[i])
        .fold(0.0, f64::max);
    assert!(diff > 1e-6, "coupling = full changed nothing ({diff:e})");
}

/// The communication steps from `t0` to each target with steps of `h`, the last one before a
/// target shortened to land on it (times accumulated as the FMU does, t + h).
fn plan(t0: f64, targets: &[f64], h: f64) -> Vec<Vec<f64>> {
    let mut t = t0;
    targets
        .iter()
        .map(|&target| {
            let mut steps = Vec::new();
            while target - t > 1e-12 {
                let hh = if target - t <= h * (1.0 + 1e-9) {
                    target - t
                } else {
                    h
                };
                steps.push(hh);
                t += hh;
            }
            steps
        })
        .collect()
}

/// solver = euler (fmi2SetInteger 2) integrates by DYNAMO's forward Euler at solver_step (the
/// default 1 ms, and a start value of 0.5 ms), a communication step that is not a multiple of
/// solver_step ending with one shorter internal step: equal to an independent Euler recursion of
/// the three oscillators to 1e-12 of the peak at t = 0.5, 1, 2 (communication steps of 0.01 and
/// of 0.0137), and measurably different from the exact solution (the start value acted).
#[test]
fn euler_solver_start_value_matches_an_independent_euler_recursion() {
    let fmu = load();
    let osc = SYM.oscillators(Q0, QD0);
    let exact = |t: f64| -> Vec<f64> { (0..6).map(|i| osc[i % 3].at(t)[i / 3]).collect() };
    let peak = peaks(
        &(0..=2000)
            .map(|i| exact(i as f64 * 1e-3))
            .collect::<Vec<_>>(),
    );
    let targets = [0.5, 1.0, 2.0];
    for (h, dt) in [(0.01, 0.001), (0.0137, 0.0005)] {
        let mut start = sym_start();
        if dt != 0.001 {
            start.push(("solver_step", dt));
        }
        // The recursion is that of linear wheels, and these initial conditions take a wheel
        // load below zero: the bilateral law, set explicitly (coupling at its default, full).
        let ints = [("solver", 2), ("contact", 1)];
        let inst = started(&fmu, "euler", 0.0, Some(2.0), &start, &ints);
        let (s, e) = inst.get_integer(&["solver", "coupling", "contact"]);
        ok(&inst, s, "fmi2GetInteger");
        assert_eq!(e, vec![2, 2, 1]);
        let mut xv: Vec<(f64, f64)> = (0..3).map(|i| (Q0[i], QD0[i])).collect();
        for (&t, steps) in targets.iter().zip(plan(0.0, &targets, h)) {
            for hh in steps {
                // Whole internal steps of dt, then the rest (none when h is a multiple of dt).
                let ratio = hh / dt;
                let (n, rest) = if (ratio - ratio.round()).abs() <= 1e-9 * ratio.max(1.0) {
                    (ratio.round() as usize, 0.0)
                } else {
                    (ratio.floor() as usize, hh - ratio.floor() * dt)
                };
                let internal = std::iter::repeat_n(dt, n).chain((rest > 0.0).then_some(rest));
                for d in internal {
                    for (i, o) in osc.iter().enumerate() {
                        xv[i] = o.euler(xv[i].0, xv[i].1, d);
                    }
                }
                step(&inst, hh);
            }
            let got = inst.reals(&STATE);
            let want: Vec<f64> = (0..6)
                .map(|i| if i < 3 { xv[i].0 } else { xv[i - 3].1 })
                .collect();
            let what = format!("euler (h = {h}, solver_step = {dt}) at t = {t}");
            assert_close(&what, &STATE, &got, &want, &peak, 1e-12);
            let ex = exact(t);
            let diff = (0..6)
                .map(|i| (got[i] - ex[i]).abs() / peak[i])
                .fold(0.0, f64::max);
            assert!(
                diff > 1e-6,
                "{what}: equals the exact solution ({diff:e}): solver ignored"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Tunable change mid-run; fixed parameters and outputs refused after initialization
// ---------------------------------------------------------------------------------------------

/// k_r and c_r changed at t = 1.0: from then on the trajectory equals that of a fresh instance
/// started at t = 1.0 from the physical state read at t = 1.0 with the new values (to 1e-12 of
/// each output's peak, every 10 ms to 2.0), and the modal data follow the change.
#[test]
fn tunable_change_mid_run_equals_a_fresh_start_from_the_same_state() {
    let fmu = load();
    let (k_new, c_new) = (6000.0, 45.0);
    let a = started(&fmu, "tuned", 0.0, Some(2.0), &THESIS_RUN, &[]);
    step_to(&a, 1.0, 0.01);
    let x1 = a.reals(&STATE);
    let modal_before = a.reals(&MODAL);
    ok(
        &a,
        a.set_real(&["k_r", "c_r"], &[k_new, c_new]),
        "fmi2SetReal k_r, c_r at t = 1",
    );
    assert_eq!(a.reals(&["k_r", "c_r"]), vec![k_new, c_new]);
    let mut start: Vec<(&str, f64)> = STATE_0.iter().copied().zip(x1.iter().copied()).collect();
    start.extend([("k_r", k_new), ("c_r", c_new)]);
    let b = started(&fmu, "fresh", 1.0, Some(2.0), &start, &[]);
    assert_eq!(
        b.reals(&STATE),
        x1,
        "the fresh instance starts from the state at 1.0"
    );
    let ta = trajectory(&a, 100, 0.01);
    let tb = trajectory(&b, 100, 0.01);
    let peak = peaks(&tb);
    let w = worst(&ta, &tb, &peak);
    for (i, (ra, rb)) in ta.iter().zip(&tb).enumerate() {
        let what = format!("t = 1 + {} * 0.01 (worst {w:e})", i + 1);
        assert_close(&what, &OUTPUTS, ra, rb, &peak, 1e-12);
    }
    let (ma, mb) = (a.reals(&MODAL), b.reals(&MODAL));
    assert_close("modal data after the change", &MODAL, &ma, &mb, &mb, 1e-12);
    assert!(
        ma[..3] != modal_before[..3],
        "the modal data did not follow k_r"
    );
}

/// After initialization a fixed parameter (m_r), an output (y) and a calculated parameter (f_1)
/// are refused with fmi2Error
/// naming them; the instance is then in the Error state (fmi2DoStep is refused), and
/// fmi2SetFMUstate with a state saved before the bad call recovers it: the run then continues
/// bit for bit like one that never saw the bad call.
#[test]
fn fixed_parameter_or_output_set_after_init_is_an_error_recovered_by_set_fmu_state() {
    let fmu = load();
    let reference = started(&fmu, "reference", 0.0, Some(2.0), &THESIS_RUN, &[]);
    step_to(&reference, 0.5, 0.01);
    let want = trajectory(&reference, 50, 0.01);

    for (name, value) in [("m_r", 25.0), ("y", 0.0), ("f_1", 1.0)] {
        let inst = started(&fmu, "bad set", 0.0, Some(2.0), &THESIS_RUN, &[]);
        step_to(&inst, 0.5, 0.01);
        let saved = save(&inst);
        refused(&inst, &format!("fmi2SetReal {name}"), &[name], || {
            inst.set_real(&[name], &[value])
        });
        let t = 0.5;
        refused(
            &inst,
            "fmi2DoStep in the Error state",
            &["fmi2DoStep"],
            || inst.do_step(t, 0.01),
        );
        restore(&inst, saved);
        let got = trajectory(&inst, 50, 0.01);
        assert!(
            got == want,
            "after {name}: the recovered run differs from the reference"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Variable communication step sizes
// ---------------------------------------------------------------------------------------------

/// Start values of the step-size and state tests: the thesis run with held inputs present
/// from the start.
fn busy_start() -> Vec<(&'static str, f64)> {
    let mut s = THESIS_RUN.to_vec();
    s.extend([("z_rl", 0.005), ("M_x", 2.0), ("F_y", -3.0)]);
    s
}

/// Steps of 0.001, 0.0137, 0.1 and an irregular sequence (each run shortening a step to land
/// on every 0.1 s instant) give the same outputs at those instants to 1e-12 of the peak; every
/// step lands on t + h bit for bit (fmi2GetRealStatus(fmi2LastSuccessfulTime)).
#[test]
fn variable_step_sizes_reach_the_same_states() {
    let fmu = load();
    let targets: Vec<f64> = (1..=20).map(|i| i as f64 * 0.1).collect();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let irregular = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let r = (seed >> 11) as f64 / (1u64 << 53) as f64;
        0.0003 + 0.07 * r * r
    };
    let mut runs: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut steppers: Vec<Box<dyn FnMut() -> f64>> = vec![
        Box::new(|| 0.001),
        Box::new(|| 0.0137),
        Box::new(|| 0.1),
        Box::new(irregular),
    ];
    for next in steppers.iter_mut() {
        let inst = started(&fmu, "steps", 0.0, Some(2.0), &busy_start(), &[]);
        let mut samples = Vec::new();
        for &t in &targets {
            run_to(&inst, t, next);
            assert!((time(&inst) - t).abs() < 1e-12);
            samples.push(inst.reals(&OUTPUTS));
        }
        runs.push(samples);
    }
    let all: Vec<Vec<f64>> = runs.iter().flatten().cloned().collect();
    let peak = peaks(&all);
    let labels = ["0.0137", "0.1", "irregular"];
    for (label, run) in labels.iter().zip(&runs[1..]) {
        let w = worst(run, &runs[0], &peak);
        for (i, (got, want)) in run.iter().zip(&runs[0]).enumerate() {
            let what = format!("steps {label} vs 0.001 at t = {} (worst {w:e})", targets[i]);
            assert_close(&what, &OUTPUTS, got, want, &peak, 1e-12);
        }
    }
}

/// The communication point (at t = 1.5) must be the FMU's time: off by 1e-6 either way is an fmi2Error
/// (a gap, an overlap), 1 ulp off is accepted; a step past stopTime is an fmi2Error; h = 0,
/// h < 0, NaN and inf are fmi2Errors whose message names communicationStepSize. Each refusal
/// is recovered by fmi2SetFMUstate, and the run then equals one that never saw them.
#[test]
fn communication_points_and_step_sizes_are_checked() {
    let fmu = load();
    let reference = started(&fmu, "reference", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&reference, 1.5, 0.01);
    let want = trajectory(&reference, 10, 0.01);

    let inst = started(&fmu, "checked", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&inst, 1.5, 0.01);
    let t = time(&inst);
    let saved = save(&inst);
    let h = 0.01;
    refused(
        &inst,
        "gap of 1e-6",
        &["currentCommunicationPoint", "gap"],
        || inst.do_step(t + 1e-6, h),
    );
    restore(&inst, saved);
    refused(
        &inst,
        "overlap of 1e-6",
        &["currentCommunicationPoint", "overlap"],
        || inst.do_step(t - 1e-6, h),
    );
    restore(&inst, saved);
    refused(&inst, "past stopTime", &["stopTime"], || {
        inst.do_step(t, 1.5)
    });
    restore(&inst, saved);
    for bad in [0.0, -0.01, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        refused(
            &inst,
            &format!("h = {bad}"),
            &["communicationStepSize"],
            || inst.do_step(t, bad),
        );
        restore(&inst, saved);
    }
    // A step that ends exactly on stopTime is fine (checked on a copy of the state).
    ok(&inst, inst.do_step(t, 2.0 - t), "a step onto stopTime");
    restore(&inst, saved);
    let got = trajectory(&inst, 10, 0.01);
    assert!(
        got == want,
        "the run after the refused steps differs from the reference"
    );

    // One ulp off (both ways) is accepted, and the step lands on that point + h.
    for up in [true, false] {
        restore(&inst, saved);
        let off = if up { t.next_up() } else { t.next_down() };
        // t and t + h share a binade, so landing on t + h instead would show.
        assert_ne!((off + h).to_bits(), (t + h).to_bits());
        ok(
            &inst,
            inst.do_step(off, h),
            &format!("communication point {off:e} (1 ulp off)"),
        );
        assert_eq!(time(&inst).to_bits(), (off + h).to_bits());
    }
}

// ---------------------------------------------------------------------------------------------
// 5. FMU states
// ---------------------------------------------------------------------------------------------

/// The outputs and lift_off after each of n steps of h.
fn trajectory_with_flag(inst: &Instance, n: usize, h: f64) -> Vec<(Vec<f64>, bool)> {
    (0..n)
        .map(|_| {
            step(inst, h);
            let (s, b) = inst.get_boolean(&["lift_off"]);
            ok(inst, s, "fmi2GetBoolean");
            (inst.reals(&OUTPUTS), b[0])
        })
        .collect()
}

/// fmi2GetFMUstate / fmi2SetFMUstate give an identical continuation (==), including a pending
/// tunable change, a changed input and an input slope; serializing and deserializing the state
/// gives the same continuation in the same instance and in a second, freshly instantiated one
/// (with the time restored); fmi2FreeFMUstate frees and sets the pointer to NULL. Under both
/// contact laws (unilateral, the default, also saves its contact state and what it has proven
/// of the coming steps).
#[test]
fn fmu_states_and_serialization_continue_identically() {
    let fmu = load();
    for contact in [1, 2] {
        states_continue_identically(&fmu, contact);
    }
}

fn states_continue_identically(fmu: &Fmu, contact: i32) {
    let ints = [("contact", contact)];
    let a = started(fmu, "states", 0.0, Some(2.0), &busy_start(), &ints);
    step_to(&a, 0.5, 0.01);
    ok(
        &a,
        a.set_real(&["k_r", "z_rr"], &[5000.0, 0.01]),
        "pending tunable and a new input",
    );
    ok(
        &a,
        a.set_input_derivatives(&["z_fl"], &[0.1]),
        "an input slope",
    );
    let t0 = time(&a);
    let s = save(&a);
    let want = trajectory_with_flag(&a, 50, 0.01);

    restore(&a, s);
    assert_eq!(time(&a), t0);
    assert!(trajectory_with_flag(&a, 50, 0.01) == want, "get/set state");

    let bytes = a.serialize(s).expect("serialize");
    let (st, s2) = a.deserialize(&bytes);
    ok(&a, st, "fmi2DeSerializeFMUstate (same instance)");
    restore(&a, s2);
    assert_eq!(time(&a), t0);
    assert!(
        trajectory_with_flag(&a, 50, 0.01) == want,
        "deserialized in the same instance"
    );
    assert_eq!(
        a.serialize(s2).expect("serialize again"),
        bytes,
        "contact {contact}: serialization is stable"
    );

    let b = instance(fmu, "second");
    let (st, s3) = b.deserialize(&bytes);
    ok(&b, st, "fmi2DeSerializeFMUstate (second instance)");
    restore(&b, s3);
    assert_eq!(time(&b), t0);
    assert!(
        trajectory_with_flag(&b, 50, 0.01) == want,
        "deserialized in a second instance"
    );

    // fmi2FreeFMUstate sets the pointer to NULL; a NULL state is then harmless to free.
    let mut p = s2;
    ok(
        &a,
        unsafe { (fmu.f.free_fmu_state)(a.c, &mut p) },
        "fmi2FreeFMUstate",
    );
    assert!(
        p.is_null(),
        "fmi2FreeFMUstate did not set the state to NULL"
    );
    ok(
        &a,
        unsafe { (fmu.f.free_fmu_state)(a.c, &mut p) },
        "fmi2FreeFMUstate(NULL state)",
    );
    ok(&a, a.free_state(s), "fmi2FreeFMUstate");
    ok(&b, b.free_state(s3), "fmi2FreeFMUstate");
}

/// Damaged serialized states are refused with fmi2Error and a message, without a crash: a
/// truncated buffer, every single flipped byte, a wrong size (too long, too short), an empty
/// and a NULL buffer; fmi2SerializeFMUstate with a wrong size; fmi2SetFMUstate with a pointer
/// the FMU never handed out and with a freed one. After each refusal a saved state recovers the
/// instance and its run equals the undisturbed one.
#[test]
fn damaged_states_and_foreign_pointers_are_refused() {
    let fmu = load();
    let inst = started(&fmu, "damage", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&inst, 0.3, 0.01);
    let s = save(&inst);
    let bytes = inst.serialize(s).expect("serialize");
    let want = trajectory(&inst, 5, 0.01);
    let n = bytes.len();
    let deser = |buf: *const u8, size: usize| -> i32 {
        let mut out: *mut c_void = null_mut();
        let st = unsafe { (fmu.f.deserialize_fmu_state)(inst.c, buf, size, &mut out) };
        assert!(
            out.is_null() || st == OK,
            "a refused buffer produced a state"
        );
        st
    };
    let any: [&str; 0] = [];
    for cut in [n - 1, n - 8, n / 2, 20, 8, 1] {
        refused(&inst, &format!("truncated to {cut} of {n}"), &any, || {
            deser(bytes.as_ptr(), cut)
        });
        restore(&inst, s);
    }
    for i in 0..n {
        let mut flipped = bytes.clone();
        flipped[i] ^= 0x04;
        refused(&inst, &format!("byte {i} flipped"), &any, || {
            deser(flipped.as_ptr(), n)
        });
        restore(&inst, s);
    }
    let mut longer = bytes.clone();
    longer.extend([0u8; 8]);
    refused(&inst, "size given too large", &any, || {
        deser(longer.as_ptr(), n + 8)
    });
    restore(&inst, s);
    refused(&inst, "size 0", &any, || deser(bytes.as_ptr(), 0));
    restore(&inst, s);
    refused(&inst, "NULL buffer", &any, || deser(null(), n));
    restore(&inst, s);
    let mut out = vec![0u8; n + 1];
    refused(
        &inst,
        "fmi2SerializeFMUstate with a wrong size",
        &["size"],
        || unsafe { (fmu.f.serialize_fmu_state)(inst.c, s, out.as_mut_ptr(), n - 1) },
    );
    restore(&inst, s);
    refused(
        &inst,
        "fmi2SerializeFMUstate with size + 1",
        &["size"],
        || unsafe { (fmu.f.serialize_fmu_state)(inst.c, s, out.as_mut_ptr(), n + 1) },
    );
    restore(&inst, s);
    // Every refusal logged a message.
    assert!(
        inst.messages()
            .iter()
            .filter(|m| m.0 == ERROR && !m.2.is_empty())
            .count()
            > n
    );

    let mut fake = [0u64; 64];
    let never: *mut c_void = fake.as_mut_ptr().cast();
    refused(
        &inst,
        "fmi2SetFMUstate(never handed out)",
        &["FMUstate"],
        || inst.set_state(never),
    );
    restore(&inst, s);
    refused(&inst, "fmi2SetFMUstate(NULL)", &["FMUstate"], || {
        inst.set_state(null_mut())
    });
    restore(&inst, s);
    let gone = save(&inst);
    ok(&inst, inst.free_state(gone), "fmi2FreeFMUstate");
    refused(&inst, "fmi2SetFMUstate(freed)", &["FMUstate"], || {
        inst.set_state(gone)
    });
    refused(
        &inst,
        "fmi2FreeFMUstate(never handed out)",
        &["FMUstate"],
        || inst.free_state(never),
    );
    restore(&inst, s);
    assert!(
        fake.iter().all(|&w| w == 0),
        "the FMU wrote through a foreign pointer"
    );
    assert!(
        trajectory(&inst, 5, 0.01) == want,
        "the recovered run differs"
    );
}

// ---------------------------------------------------------------------------------------------
// 6. Directional derivatives
// ---------------------------------------------------------------------------------------------

/// The perturbation of each input for finite differences (m for the ground, N and N.m).
const DELTA: [f64; 7] = [1e-3, 1e-3, 1e-3, 1e-3, 10.0, 1.0, 1.0];

/// The ground rates (inputs, the slopes of z_rl..z_fr) and their perturbations, m/s.
const RATES: [&str; 4] = ["zdot_rl", "zdot_rr", "zdot_fl", "zdot_fr"];
const RATE_DELTA: [f64; 4] = [0.01; 4];

/// d(outputs)/d(input j), columns by input, from fmi2GetDirectionalDerivative with unit seeds.
fn jacobian(inst: &Instance) -> Vec<Vec<f64>> {
    jacobian_of(inst, &INPUTS)
}

/// d(outputs)/d(known), columns by known, from fmi2GetDirectionalDerivative with unit seeds.
fn jacobian_of(inst: &Instance, knowns: &[&str]) -> Vec<Vec<f64>> {
    knowns
        .iter()
        .map(|k| {
            let (s, col) = inst.directional(&OUTPUTS, &[k], &[1.0]);
            ok(
                inst,
                s,
                &format!("fmi2GetDirectionalDerivative(outputs, {k})"),
            );
            col
        })
        .collect()
}

/// Finite differences: set input + delta, read the outputs, undo by `undo` (restore a state or
/// set the input back).
fn fd_jacobian(inst: &Instance, undo_by_state: bool) -> Vec<Vec<f64>> {
    fd_columns(inst, &INPUTS, &DELTA, undo_by_state)
}

/// Finite differences through fmi2SetReal of each known (+ its delta), undone as above.
fn fd_columns(
    inst: &Instance,
    knowns: &[&str],
    deltas: &[f64],
    undo_by_state: bool,
) -> Vec<Vec<f64>> {
    let base = inst.reals(&OUTPUTS);
    let u = inst.reals(knowns);
    (0..knowns.len())
        .map(|j| {
            let st = undo_by_state.then(|| save(inst));
            ok(
                inst,
                inst.set_real(&[knowns[j]], &[u[j] + deltas[j]]),
                "perturb",
            );
            let out = inst.reals(&OUTPUTS);
            match st {
                Some(st) => {
                    restore(inst, st);
                    ok(inst, inst.free_state(st), "fmi2FreeFMUstate");
                }
                None => ok(inst, inst.set_real(&[knowns[j]], &[u[j]]), "unperturb"),
            }
            assert_eq!(
                inst.reals(&OUTPUTS),
                base,
                "undoing the perturbation of {}",
                knowns[j]
            );
            out.iter()
                .zip(&base)
                .map(|(o, b)| (o - b) / deltas[j])
                .collect()
        })
        .collect()
}

/// Columns (one per known) of directional derivatives and finite differences agree to 1e-6
/// relative (with a floor of 1e-9 of the column's largest entry for zeros).
fn assert_jacobians_agree(what: &str, knowns: &[&str], dd: &[Vec<f64>], fd: &[Vec<f64>]) {
    for (j, (dc, fc)) in dd.iter().zip(fd).enumerate() {
        let scale = fc.iter().chain(dc).fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..OUTPUTS.len() {
            let tol = 1e-6 * dc[i].abs().max(fc[i].abs()) + 1e-9 * scale;
            assert!(
                (dc[i] - fc[i]).abs() <= tol,
                "{what}: d{}/d{} = {:e}, finite difference {:e}",
                OUTPUTS[i],
                knowns[j],
                dc[i],
                fc[i]
            );
        }
    }
}

/// Directional derivatives of every Real output w.r.t. every input agree with finite
/// differences of the FMU's own outputs (to 1e-6 relative): at a communication point mid-run
/// (state saved and restored around each perturbation), and in initialization mode, for the
/// pinned and the compliant front mount, under both contact laws (unilateral: the thesis
/// release starts with the front pair in the air, so initialization mode has it there); a seed
/// vector over all inputs gives the combination of the columns; calculated parameters do not
/// depend on inputs.
#[test]
fn directional_derivatives_match_finite_differences() {
    let fmu = load();
    for (contact, mount) in [(1, 1), (1, 2), (2, 1), (2, 2)] {
        let mut start = busy_start();
        start.extend([("z_fl", 0.002), ("M_z", -1.0)]);
        let ints = [("front_mount", mount), ("contact", contact)];
        let inst = started(&fmu, "jac", 0.0, Some(2.0), &start, &ints);
        step_to(&inst, 0.37, 0.01);
        let dd = jacobian(&inst);
        let fd = fd_jacobian(&inst, true);
        let what = format!("contact {contact}, mount {mount}");
        assert_jacobians_agree(&format!("{what}, mid-run"), &INPUTS, &dd, &fd);
        assert!(dd.iter().flatten().any(|&x| x != 0.0));

        // A seed over all inputs is the combination of the columns.
        let seed = [1.0, -2.0, 0.5, 3.0, 0.01, -0.2, 0.3];
        let (s, comb) = inst.directional(&OUTPUTS, &INPUTS, &seed);
        ok(&inst, s, "fmi2GetDirectionalDerivative(seed)");
        for i in 0..OUTPUTS.len() {
            let want: f64 = (0..7).map(|j| fd[j][i] * seed[j]).sum();
            let scale: f64 = (0..7).map(|j| (fd[j][i] * seed[j]).abs()).sum();
            assert!(
                (comb[i] - want).abs() <= 1e-6 * scale + 1e-12,
                "{}: seeded",
                OUTPUTS[i]
            );
        }
        let (s, modal) = inst.directional(&MODAL, &INPUTS, &seed);
        ok(&inst, s, "fmi2GetDirectionalDerivative(modal)");
        assert_eq!(modal, vec![0.0; 6]);

        // Initialization mode.
        let init = instance(&fmu, "jac init");
        set_reals(&init, &start);
        ok(
            &init,
            init.set_integer(&["front_mount", "contact"], &[mount, contact]),
            "front_mount, contact",
        );
        ok(&init, init.setup(0.0, Some(2.0)), "setup + enter init");
        // The initial rates are the start values whatever the inputs (docs/rover.md).
        assert_eq!(init.reals(&STATE[3..]), vec![0.0; 3]);
        let dd = jacobian(&init);
        let fd = fd_jacobian(&init, false);
        assert_jacobians_agree(&format!("{what}, initialization mode"), &INPUTS, &dd, &fd);
        ok(&init, init.exit_init(), "exit init");
    }
}

/// The ground rates zdot_* as knowns: fmi2GetDirectionalDerivative agrees with finite
/// differences through fmi2SetReal of zdot_* (to 1e-6 relative) mid-run and in Initialization
/// Mode for both front mounts, and under unilateral contact with a wheel in the air (whose rate
/// then reaches nothing); the positions and velocities do not depend on them, the accelerations
/// and loads do, by the dampers: d N_fl / d zdot_fl = d N_fr / d zdot_fl = c_f / 2 (pinned: the
/// front pair shares its force on the pin).
#[test]
fn ground_rates_as_knowns_give_the_exact_feedthrough_of_the_slopes() {
    let fmu = load();
    for mount in [1, 2] {
        let mut start = busy_start();
        start.extend([("z_fl", 0.002), ("zdot_rr", 0.05)]);
        let inst = started(
            &fmu,
            "rates",
            0.0,
            Some(2.0),
            &start,
            &[("front_mount", mount)],
        );
        step_to(&inst, 0.37, 0.01);
        set_reals(&inst, &[("z_rl", 0.001), ("zdot_fl", -0.1)]);
        let dd = jacobian_of(&inst, &RATES);
        let fd = fd_columns(&inst, &RATES, &RATE_DELTA, true);
        assert_jacobians_agree(&format!("mount {mount}, mid-run"), &RATES, &dd, &fd);
        let at = |name: &str| OUTPUTS.iter().position(|&o| o == name).unwrap();
        for (j, col) in dd.iter().enumerate() {
            for (i, o) in OUTPUTS.iter().enumerate() {
                if STATE.contains(o) || *o == "y_a" {
                    assert_eq!(col[i], 0.0, "d{o}/d{}", RATES[j]);
                }
            }
            // Each wheel's own damper: its force, and the vertical acceleration.
            let wheel = &RATES[j][5..];
            assert!(col[at(&format!("F_{wheel}"))] > 0.0, "{}", RATES[j]);
            assert!(col[at("y_ddot")] > 0.0, "{}", RATES[j]);
        }
        if mount == 1 {
            // The pinned front axle pivots on its pin: each front wheel carries half the pair's
            // force, so half of each front damper's.
            let c_f = inst.reals(&["c_f"])[0];
            for wheel in ["N_fl", "N_fr"] {
                let d = dd[2][at(wheel)];
                assert!((d - c_f / 2.0).abs() <= 1e-12 * c_f, "{wheel}: {d}");
            }
        }

        let init = instance(&fmu, "rates init");
        set_reals(&init, &start);
        ok(
            &init,
            init.set_integer(&["front_mount"], &[mount]),
            "front_mount",
        );
        ok(&init, init.setup(0.0, Some(2.0)), "setup + enter init");
        let dd = jacobian_of(&init, &RATES);
        let fd = fd_columns(&init, &RATES, &RATE_DELTA, false);
        assert_jacobians_agree(
            &format!("mount {mount}, initialization mode"),
            &RATES,
            &dd,
            &fd,
        );
        ok(&init, init.exit_init(), "exit init");
    }

    let c = started(&fmu, "rates unilateral", 0.0, None, &[], &[("contact", 2)]);
    ok(&c, c.set_real(&["z_rl"], &[-0.05]), "a hole");
    step_to(&c, 0.05, 0.01);
    let (_, f) = c.get_boolean(&["contact_rl", "contact_rr", "contact_f"]);
    assert_eq!(f, [false, true, true]);
    let dd = jacobian_of(&c, &RATES);
    let fd = fd_columns(&c, &RATES, &RATE_DELTA, true);
    assert_jacobians_agree("unilateral, rear-left off", &RATES, &dd, &fd);
    assert!(dd[0].iter().all(|&d| d == 0.0), "d/dzdot_rl {:?}", dd[0]);
    assert!(dd[1].iter().any(|&d| d != 0.0));
}

/// One interval's calls through the C interface: a value, a ground rate, an input derivative.
#[derive(Clone, Copy)]
enum Give {
    Value(f64),
    Rate(f64),
    Derivative(f64),
}

/// A rover stepped once, then given `calls` for z_fl and stepped again (h = 0.01,
/// under `contact`): every Real output, zdot_fl and z_fl after that step.
fn after_interval(fmu: &Fmu, contact: i32, calls: &[Give]) -> Vec<f64> {
    let inst = started(
        fmu,
        "orderings",
        0.0,
        None,
        &[("y_0", 0.004)],
        &[("contact", contact)],
    );
    step(&inst, 0.01);
    for &c in calls {
        let s = match c {
            Give::Value(v) => inst.set_real(&["z_fl"], &[v]),
            Give::Rate(v) => inst.set_real(&["zdot_fl"], &[v]),
            Give::Derivative(v) => inst.set_input_derivatives(&["z_fl"], &[v]),
        };
        ok(&inst, s, "a call of the interval");
    }
    step(&inst, 0.01);
    let mut out = inst.reals(&OUTPUTS);
    out.extend(inst.reals(&["zdot_fl", "z_fl"]));
    out
}

/// Through the C interface, for both contact laws: zdot_fl and fmi2SetRealInputDerivatives of
/// z_fl are the same slope, whichever was given last in the interval holds, in any order
/// relative to the value (bit for bit the same step); a value with no slope in its interval is
/// held, also after an interval that had one.
#[test]
fn ground_rate_and_input_derivative_whichever_was_given_last_holds() {
    use Give::*;
    let fmu = load();
    let (v, s) = (0.003, 0.25);
    for contact in [1, 2] {
        let want = after_interval(&fmu, contact, &[Value(v), Derivative(s)]);
        let n = want.len();
        assert_eq!(want[n - 2..], [s, v + s * 0.01], "contact {contact}");
        for calls in [
            &[Value(v), Rate(s)][..],
            &[Rate(s), Value(v)],
            &[Derivative(s), Value(v)],
            &[Rate(-4.0), Derivative(s), Value(v)],
            &[Derivative(-4.0), Value(v), Rate(s)],
            &[Rate(-4.0), Value(v), Rate(s)],
        ] {
            assert!(
                after_interval(&fmu, contact, calls) == want,
                "contact {contact}: the slope given last must hold"
            );
        }
        // No slope in the interval: held.
        let held = after_interval(&fmu, contact, &[Value(v)]);
        assert_eq!(held[n - 2..], [0.0, v], "contact {contact}");
        assert!(held != want);
    }
    // A slope in one interval, only a value in the next: held again.
    let inst = started(&fmu, "held again", 0.0, None, &[], &[]);
    set_reals(&inst, &[("z_fl", v), ("zdot_fl", s)]);
    step(&inst, 0.01);
    assert_eq!(inst.reals(&["z_fl", "zdot_fl"]), [v + s * 0.01, s]);
    set_reals(&inst, &[("z_fl", v)]);
    assert_eq!(inst.reals(&["zdot_fl"]), [0.0]);
    step(&inst, 0.01);
    assert_eq!(inst.reals(&["z_fl", "zdot_fl"]), [v, 0.0]);
}

/// fmi2SetRealInputDerivatives on a ground rate is refused with fmi2Error naming it (the model
/// uses no second derivative of the ground), and changes nothing, not even the slope of a z_*
/// given before it in the same call; the slope set through zdot_* stays in force.
#[test]
fn input_derivatives_of_ground_rates_are_refused_and_change_nothing() {
    let fmu = load();
    let inst = started(&fmu, "no second derivative", 0.0, None, &[], &[]);
    step_to(&inst, 0.1, 0.01);
    set_reals(&inst, &[("z_fl", 0.003), ("zdot_fl", 0.2), ("z_rr", 0.001)]);
    let names = ["zdot_fl", "zdot_rr", "y_ddot", "N_rr", "N_fl"];
    let before = inst.reals(&names);
    let st = save(&inst);
    for call in [&["zdot_fl"][..], &["z_rr", "zdot_fr"][..]] {
        let bad = *call.last().unwrap();
        let msg = refused(
            &inst,
            &format!("{call:?}"),
            &[bad, "second derivative"],
            || inst.set_input_derivatives(call, &vec![1.5; call.len()]),
        );
        assert!(msg.starts_with("fmi2SetRealInputDerivatives"), "{msg}");
        // Reads are allowed in the Error state: nothing moved.
        assert_eq!(inst.reals(&names), before, "{call:?}");
        restore(&inst, st);
    }
    ok(&inst, inst.free_state(st), "fmi2FreeFMUstate");
    // The slope set through zdot_fl is the one the step takes.
    let t = time(&inst);
    ok(&inst, inst.do_step(t, 0.01), "step");
    let z = inst.reals(&["z_fl"])[0];
    assert!((z - (0.003 + 0.2 * 0.01)).abs() < 1e-15, "{z}");
}

/// In Initialization Mode the knowns of the InitialUnknowns are the variables their
/// ModelStructure dependencies list, parameters with initial = "exact" among them (the
/// description lists y_0 for y, k_r for y_ddot, ...; FMI 2.0 section 2.1.9: v_known are the Real
/// variables that change their value in the actual Mode). fmi2GetDirectionalDerivative with a
/// parameter as known agrees with finite differences of the outputs (set the parameter
/// + delta, read, set it back); dy/dy_0 = 1 exactly.
#[test]
fn directional_derivatives_in_initialization_mode_accept_parameter_knowns() {
    let fmu = load();
    let init = instance(&fmu, "jac params");
    set_reals(&init, &busy_start());
    ok(&init, init.setup(0.0, Some(2.0)), "setup + enter init");
    let base = init.reals(&OUTPUTS);
    for (known, delta) in [
        ("y_0", 1e-4),
        ("theta_z_0", 1e-4),
        ("y_dot_0", 1e-3),
        ("k_r", 1.0),
    ] {
        let (s, dd) = init.directional(&OUTPUTS, &[known], &[1.0]);
        assert_eq!(
            s,
            OK,
            "fmi2GetDirectionalDerivative(InitialUnknowns, {known}) in Initialization Mode: {:?}",
            init.messages().last()
        );
        let p = init.reals(&[known])[0];
        set_reals(&init, &[(known, p + delta)]);
        let out = init.reals(&OUTPUTS);
        set_reals(&init, &[(known, p)]);
        let fd: Vec<f64> = out
            .iter()
            .zip(&base)
            .map(|(o, b)| (o - b) / delta)
            .collect();
        assert_jacobians_agree(
            &format!("d/d{known} in initialization mode"),
            &[known],
            &[dd],
            &[fd],
        );
    }
    let (_, d) = init.directional(&["y"], &["y_0"], &[1.0]);
    assert_eq!(d, vec![1.0]);
}

// ---------------------------------------------------------------------------------------------
// 7. Output derivatives
// ---------------------------------------------------------------------------------------------

/// fmi2GetRealOutputDerivatives (order 1) of every Real output agrees with central finite
/// differences over tiny steps (+-1e-5 s) with held inputs, to 1e-5 relative, for both front
/// mounts; order 2 is beyond maxOutputDerivativeOrder = 1: fmi2Error naming the order.
#[test]
fn output_derivatives_match_central_differences() {
    let fmu = load();
    let d = 1e-5;
    for mount in [1, 2] {
        let inst = started(
            &fmu,
            "der",
            0.0,
            Some(2.0),
            &busy_start(),
            &[("front_mount", mount)],
        );
        step_to(&inst, 0.7 - d, 0.01);
        let before = inst.reals(&OUTPUTS);
        step(&inst, d);
        let (s, der) = inst.output_derivatives(&OUTPUTS);
        ok(&inst, s, "fmi2GetRealOutputDerivatives");
        let mid = inst.reals(&OUTPUTS);
        step(&inst, d);
        let after = inst.reals(&OUTPUTS);
        for i in 0..OUTPUTS.len() {
            let fd = (after[i] - before[i]) / (2.0 * d);
            let tol = 1e-5 * fd.abs().max(der[i].abs()) + 1e-9 * mid[i].abs();
            assert!(
                (der[i] - fd).abs() <= tol,
                "mount {mount}: d{}/dt = {:e}, central difference {fd:e}",
                OUTPUTS[i],
                der[i]
            );
        }
        let vr = fmu.vrs(&["y"]);
        let order = [2];
        let mut v = [f64::NAN];
        refused(&inst, "order 2", &["order", "2"], || unsafe {
            (fmu.f.get_real_output_derivatives)(
                inst.c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                v.as_mut_ptr(),
            )
        });
    }
}

// ---------------------------------------------------------------------------------------------
// 8. Input derivatives
// ---------------------------------------------------------------------------------------------

/// A ramp given as value and first derivative at every communication point.
fn ramp_step(inst: &Instance, names: &[&str], slope: f64, h: f64) {
    let t = time(inst);
    let n = names.len();
    ok(
        inst,
        inst.set_real(names, &vec![slope * t; n]),
        "ramp value",
    );
    ok(
        inst,
        inst.set_input_derivatives(names, &vec![slope; n]),
        "ramp slope",
    );
    step(inst, h);
}

/// A ramp on z_fl given as value plus derivative at every communication point: with steps of
/// 0.01 and of 0.05 the outputs agree at every 0.05 s to 1e-12 of the peak (first-order hold
/// of a ramp is exact).
#[test]
fn ramp_inputs_are_exact_for_any_step_size() {
    let fmu = load();
    let s = 0.08;
    let mut runs = Vec::new();
    for (h, every) in [(0.01, 5), (0.05, 1)] {
        let inst = started(&fmu, "ramp", 0.0, Some(2.0), &THESIS_RUN, &[]);
        let mut samples = Vec::new();
        for i in 1..=40 * every {
            ramp_step(&inst, &["z_fl"], s, h);
            if i % every == 0 {
                samples.push(inst.reals(&OUTPUTS));
            }
        }
        // After a ramp step the input reads as extrapolated to the end of the step.
        assert!((inst.reals(&["z_fl"])[0] - s * 2.0).abs() < 1e-15);
        runs.push(samples);
    }
    let peak = peaks(&runs[0]);
    let w = worst(&runs[0], &runs[1], &peak);
    for (i, (a, b)) in runs[0].iter().zip(&runs[1]).enumerate() {
        let what = format!(
            "ramp, steps 0.01 vs 0.05 at t = {} (worst {w:e})",
            (i + 1) as f64 * 0.05
        );
        assert_close(&what, &OUTPUTS, a, b, &peak, 1e-12);
    }
}

/// A ramp z = s t under all four wheels of the symmetric vehicle (values and derivatives given
/// at every step) is the closed form y = s t + e, where m e'' + 4 c e' + 4 k e = 0 rings down
/// from e(0) = 0, e'(0) = -s; every Real output agrees to 1e-12 of its peak. At t = 1 the values
/// are set again without derivatives: the input is held from then on (the wheel forces lose the
/// damper term c s at once, and the motion is the oscillator about the held ground).
#[test]
fn ramp_and_hold_on_all_wheels_follow_the_closed_form() {
    let fmu = load();
    let s = 0.05;
    let wheels = ["z_rl", "z_rr", "z_fl", "z_fr"];
    let inst = started(&fmu, "ramp4", 0.0, Some(2.0), &SYM.params(), &[]);
    let [m, c, k] = [SYM.m, 4.0 * SYM.c, 4.0 * SYM.k];
    let e = Osc {
        m,
        c,
        k,
        x0: 0.0,
        v0: -s,
    };
    let ramp = |t: f64| {
        let [x, v, a] = e.at(t);
        SYM.outputs(
            [[s * t + x, s + v, a], [0.0; 3], [0.0; 3]],
            [s * t; 4],
            [s; 4],
        )
    };
    let t1 = 1.0;
    let [x1, v1, _] = e.at(t1);
    let w = Osc {
        m,
        c,
        k,
        x0: x1,
        v0: s + v1,
    };
    let hold = |t: f64| {
        let [x, v, a] = w.at(t - t1);
        SYM.outputs(
            [[s * t1 + x, v, a], [0.0; 3], [0.0; 3]],
            [s * t1; 4],
            [0.0; 4],
        )
    };
    let grid: Vec<Vec<f64>> = (0..=200)
        .map(|i| i as f64 * 0.01)
        .map(|t| if t <= t1 { ramp(t) } else { hold(t) })
        .collect();
    let peak = peaks(&grid);
    for i in 1..=100 {
        ramp_step(&inst, &wheels, s, 0.01);
        if i % 10 == 0 {
            let t = time(&inst);
            assert_close(
                &format!("ramp at {t}"),
                &OUTPUTS,
                &inst.reals(&OUTPUTS),
                &ramp(t),
                &peak,
                1e-12,
            );
        }
    }
    let t = time(&inst);
    ok(
        &inst,
        inst.set_real(&wheels, &[s * t; 4]),
        "values again, no derivative",
    );
    assert_close(
        "just held",
        &OUTPUTS,
        &inst.reals(&OUTPUTS),
        &hold(t),
        &peak,
        1e-12,
    );
    for i in 1..=100 {
        step(&inst, 0.01);
        if i % 10 == 0 {
            let t = time(&inst);
            assert_close(
                &format!("held at {t}"),
                &OUTPUTS,
                &inst.reals(&OUTPUTS),
                &hold(t),
                &peak,
                1e-12,
            );
        }
    }
    assert!(
        (inst.reals(&["z_fl"])[0] - s * t1).abs() < 1e-15,
        "the held input moved"
    );
}

// ---------------------------------------------------------------------------------------------
// 9. Bad arguments
// ---------------------------------------------------------------------------------------------

/// A refused call: what it is, what its message must name, the call.
type BadCall<'a> = (&'static str, &'static str, Box<dyn Fn() -> i32 + 'a>);

/// Bad arguments are fmi2Errors with a message naming the argument or variable, never a crash:
/// NULL vr or value arrays with n > 0 (every getter and setter, input and output derivatives,
/// directional derivatives), an unknown value reference, a Boolean's value reference through
/// fmi2GetReal, NaN and inf through fmi2SetReal (naming the variable), NULL status value
/// pointers. n = 0 with NULL arrays is fmi2OK. Each refusal is recovered by fmi2SetFMUstate and
/// the run then equals one that never saw the bad calls.
#[test]
fn bad_arguments_are_refused_with_a_message() {
    let fmu = load();
    let f = &fmu.f;
    let reference = started(&fmu, "reference", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&reference, 0.2, 0.01);
    let want = trajectory(&reference, 10, 0.01);

    let inst = started(&fmu, "bad args", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&inst, 0.2, 0.01);
    let s = save(&inst);
    let c = inst.c;
    let vr = fmu.vrs(&["y", "y_dot"]);
    let in_vr = fmu.vrs(&["z_rl", "z_rr"]);
    let mut out = [0.0f64; 2];
    let mut iout = [0 as c_int; 2];
    let (op, ip) = (out.as_mut_ptr(), iout.as_mut_ptr());
    let vals = [0.0f64; 2];
    let ivals = [1 as c_int; 2];
    let orders = [1 as c_int; 2];
    let calls: Vec<BadCall> = vec![
        (
            "fmi2GetReal(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.get_real)(c, null(), 2, op) }),
        ),
        (
            "fmi2GetReal(value NULL)",
            "value",
            Box::new(|| unsafe { (f.get_real)(c, vr.as_ptr(), 2, null_mut()) }),
        ),
        (
            "fmi2SetReal(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.set_real)(c, null(), 2, vals.as_ptr()) }),
        ),
        (
            "fmi2SetReal(value NULL)",
            "value",
            Box::new(|| unsafe { (f.set_real)(c, in_vr.as_ptr(), 2, null()) }),
        ),
        (
            "fmi2GetInteger(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.get_integer)(c, null(), 1, ip) }),
        ),
        (
            "fmi2SetInteger(value NULL)",
            "value",
            Box::new(|| unsafe { (f.set_integer)(c, in_vr.as_ptr(), 1, null()) }),
        ),
        (
            "fmi2GetBoolean(value NULL)",
            "value",
            Box::new(|| unsafe { (f.get_boolean)(c, vr.as_ptr(), 1, null_mut()) }),
        ),
        (
            "fmi2SetBoolean(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.set_boolean)(c, null(), 1, ivals.as_ptr()) }),
        ),
        (
            "fmi2GetString(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.get_string)(c, null(), 1, null_mut()) }),
        ),
        (
            "fmi2SetString(vr NULL)",
            "vr",
            Box::new(|| unsafe { (f.set_string)(c, null(), 1, null()) }),
        ),
        (
            "fmi2SetRealInputDerivatives(order NULL)",
            "order",
            Box::new(|| unsafe {
                (f.set_real_input_derivatives)(c, in_vr.as_ptr(), 2, null(), vals.as_ptr())
            }),
        ),
        (
            "fmi2SetRealInputDerivatives(value NULL)",
            "value",
            Box::new(|| unsafe {
                (f.set_real_input_derivatives)(c, in_vr.as_ptr(), 2, orders.as_ptr(), null())
            }),
        ),
        (
            "fmi2GetRealOutputDerivatives(vr NULL)",
            "vr",
            Box::new(|| unsafe {
                (f.get_real_output_derivatives)(c, null(), 2, orders.as_ptr(), op)
            }),
        ),
        (
            "fmi2GetDirectionalDerivative(dvKnown NULL)",
            "dvKnown",
            Box::new(|| unsafe {
                (f.get_directional_derivative)(c, vr.as_ptr(), 2, in_vr.as_ptr(), 2, null(), op)
            }),
        ),
        (
            "fmi2GetDirectionalDerivative(dvUnknown NULL)",
            "dvUnknown",
            Box::new(|| unsafe {
                (f.get_directional_derivative)(
                    c,
                    vr.as_ptr(),
                    2,
                    in_vr.as_ptr(),
                    2,
                    vals.as_ptr(),
                    null_mut(),
                )
            }),
        ),
        (
            "fmi2GetReal(unknown vr 9999)",
            "9999",
            Box::new(|| unsafe { (f.get_real)(c, [9999u32].as_ptr(), 1, op) }),
        ),
        (
            "fmi2GetReal(lift_off)",
            "lift_off",
            Box::new(|| unsafe { (f.get_real)(c, [fmu.vr("lift_off")].as_ptr(), 1, op) }),
        ),
        (
            "fmi2SetReal(z_rl = NaN)",
            "z_rl",
            Box::new(|| inst.set_real(&["z_rl"], &[f64::NAN])),
        ),
        (
            "fmi2SetReal(z_rr = inf)",
            "z_rr",
            Box::new(|| inst.set_real(&["z_rr"], &[f64::INFINITY])),
        ),
        (
            "fmi2SetReal(k_r = -inf)",
            "k_r",
            Box::new(|| inst.set_real(&["k_r"], &[f64::NEG_INFINITY])),
        ),
        (
            "fmi2SetReal(c_f = NaN)",
            "c_f",
            Box::new(|| inst.set_real(&["c_f"], &[f64::NAN])),
        ),
        (
            "fmi2SetRealInputDerivatives(z_fl' = NaN)",
            "z_fl",
            Box::new(|| inst.set_input_derivatives(&["z_fl"], &[f64::NAN])),
        ),
        (
            "fmi2GetRealStatus(value NULL)",
            "value",
            Box::new(|| unsafe { (f.get_real_status)(c, LAST_SUCCESSFUL_TIME, null_mut()) }),
        ),
        (
            "fmi2GetBooleanStatus(value NULL)",
            "value",
            Box::new(|| unsafe { (f.get_boolean_status)(c, TERMINATED, null_mut()) }),
        ),
        (
            "fmi2GetFMUstate(NULL)",
            "FMUstate",
            Box::new(|| unsafe { (f.get_fmu_state)(c, null_mut()) }),
        ),
        (
            "fmi2SerializedFMUstateSize(size NULL)",
            "size",
            Box::new(|| unsafe { (f.serialized_fmu_state_size)(c, s, null_mut()) }),
        ),
    ];
    for (what, needle, call) in &calls {
        refused(&inst, what, &[*needle], call);
        restore(&inst, s);
    }

    // n = 0 with NULL arrays: fmi2OK everywhere, nothing changes.
    let y_before = inst.reals(&OUTPUTS);
    let zero: Vec<(&str, i32)> = unsafe {
        vec![
            ("fmi2GetReal", (f.get_real)(c, null(), 0, null_mut())),
            ("fmi2SetReal", (f.set_real)(c, null(), 0, null())),
            ("fmi2GetInteger", (f.get_integer)(c, null(), 0, null_mut())),
            ("fmi2SetInteger", (f.set_integer)(c, null(), 0, null())),
            ("fmi2GetBoolean", (f.get_boolean)(c, null(), 0, null_mut())),
            ("fmi2SetBoolean", (f.set_boolean)(c, null(), 0, null())),
            ("fmi2GetString", (f.get_string)(c, null(), 0, null_mut())),
            ("fmi2SetString", (f.set_string)(c, null(), 0, null())),
            (
                "fmi2SetRealInputDerivatives",
                (f.set_real_input_derivatives)(c, null(), 0, null(), null()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (f.get_real_output_derivatives)(c, null(), 0, null(), null_mut()),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (f.get_directional_derivative)(c, null(), 0, null(), 0, null(), null_mut()),
            ),
        ]
    };
    for (what, st) in zero {
        ok(&inst, st, &format!("{what} with n = 0 and NULL arrays"));
    }
    assert_eq!(inst.reals(&OUTPUTS), y_before);
    assert!(
        trajectory(&inst, 10, 0.01) == want,
        "the run after the refused calls differs"
    );
    ok(&inst, inst.free_state(s), "fmi2FreeFMUstate");
}

/// An enumeration value outside its items (coupling = 7, solver = 0, front_mount = -1) is an
/// fmi2Error naming the variable; after fmi2Reset the instance initialises with valid values.
#[test]
fn enumeration_values_out_of_range_are_refused() {
    let fmu = load();
    let inst = instance(&fmu, "enum");
    for (name, v) in [("coupling", 7), ("solver", 0), ("front_mount", -1)] {
        refused(&inst, &format!("{name} = {v}"), &[name], || {
            inst.set_integer(&[name], &[v])
        });
        ok(&inst, inst.reset(), "fmi2Reset");
    }
    ok(&inst, inst.set_integer(&["coupling"], &[2]), "coupling = 2");
    ok(&inst, inst.init(0.0), "init");
    let (s, e) = inst.get_integer(&["coupling", "solver", "front_mount"]);
    ok(&inst, s, "fmi2GetInteger");
    assert_eq!(e, vec![2, 1, 1]);
}

/// An fmi2Instantiate case: what it is, instance name, fmuType, GUID, what the log must name.
type InstantiateCase<'a> = (&'a str, Option<&'a str>, c_int, Option<&'a str>, &'a str);

/// fmi2Instantiate refuses a wrong GUID, a NULL GUID, an empty or NULL instance name and
/// fmuType = fmi2ModelExchange (0) with NULL and a logged message naming the problem; NULL
/// callbacks give NULL without a crash; the valid arguments give an instance.
#[test]
fn instantiate_refuses_bad_arguments() {
    let fmu = load();
    let guid = fmu.guid.clone();
    let cases: [InstantiateCase; 5] = [
        (
            "wrong GUID",
            Some("rover"),
            1,
            Some("{00000000-0000-0000-0000-000000000000}"),
            "GUID",
        ),
        ("NULL GUID", Some("rover"), 1, None, "fmuGUID"),
        (
            "empty instance name",
            Some(""),
            1,
            Some(&guid),
            "instanceName",
        ),
        ("NULL instance name", None, 1, Some(&guid), "instanceName"),
        (
            "fmuType = 2 (neither interface)",
            Some("rover"),
            2,
            Some(&guid),
            "fmuType",
        ),
    ];
    for (what, name, ty, g, needle) in cases {
        let (created, log) = try_instantiate(&fmu, name, ty, g, true);
        assert!(!created, "{what}: an instance was created");
        assert!(
            log.iter().any(|m| m.0 == ERROR && mentions(&m.2, needle)),
            "{what}: no logged error naming {needle}: {log:?}"
        );
    }
    let (created, _) = try_instantiate(&fmu, Some("rover"), 1, Some(&guid), false);
    assert!(!created, "NULL callbacks: an instance was created");
    let (created, log) = try_instantiate(&fmu, Some("rover"), 1, Some(&guid), true);
    assert!(created, "valid arguments: {log:?}");
}

/// resourceLocation in the forms masters use (file:///p, file:/p, file:////p,
/// file://localhost/p, a trailing slash, percent-encoded characters) and NULL all give an
/// instance that initialises and steps.
#[test]
fn resource_location_forms_are_accepted() {
    let fmu = load();
    let p = format!("{}/resources", fmu.dir.display());
    assert!(p.starts_with('/'));
    let encoded = p.replace('M', "%4D");
    // Each form with the path it denotes (RFC 8089; percent escapes decoded).
    let forms: Vec<(Option<String>, Option<String>)> = vec![
        (Some(format!("file://{p}")), Some(p.clone())),
        (Some(format!("file:{p}")), Some(p.clone())),
        (Some(format!("file:///{p}")), Some(p.clone())),
        (Some(format!("file://localhost{p}")), Some(p.clone())),
        (Some(format!("file://{p}/")), Some(format!("{p}/"))),
        (Some(format!("file://{encoded}")), Some(p.clone())),
        (
            Some("file:///tmp/with%20space/resources".to_string()),
            Some("/tmp/with space/resources".to_string()),
        ),
        (None, None),
    ];
    for (res, path) in forms {
        let inst = fmu
            .instantiate_with("res", &fmu.guid, res.as_deref(), 1, true)
            .unwrap_or_else(|log| panic!("resourceLocation {res:?}: {:?}", log.lock().unwrap()));
        if let Some(path) = path {
            // With logging on the instance reports the location it decoded.
            let log = inst.messages();
            assert!(
                log.iter()
                    .any(|m| m.2.contains(&format!("resources at {path}"))),
                "resourceLocation {res:?} not decoded to {path}: {log:?}"
            );
        }
        ok(&inst, inst.init(0.0), &format!("init with {res:?}"));
        step(&inst, 0.01);
    }
}

// ---------------------------------------------------------------------------------------------
// 10. Invalid parameters
// ---------------------------------------------------------------------------------------------

/// Invalid parameters are reported by fmi2ExitInitializationMode with fmi2Error naming the
/// parameter and its rule (k_r = -1: ">= 0"; I_zz = 0 and m_r = -2: "> 0"); after fmi2Reset the
/// instance initialises with valid values.
#[test]
fn invalid_parameters_are_reported_at_exit_initialization() {
    let fmu = load();
    let inst = instance(&fmu, "invalid");
    for (name, v, rule) in [
        ("k_r", -1.0, ">= 0"),
        ("I_zz", 0.0, "> 0"),
        ("m_r", -2.0, "> 0"),
    ] {
        set_reals(&inst, &[(name, v)]);
        ok(&inst, inst.setup(0.0, Some(2.0)), "setup + enter init");
        refused(&inst, &format!("{name} = {v}"), &[name, rule], || {
            inst.exit_init()
        });
        ok(&inst, inst.reset(), "fmi2Reset");
    }
    ok(&inst, inst.init(0.0), "init with the defaults");
    step(&inst, 0.01);
}

/// A tunable made invalid mid-run (c_f = -5) makes the next fmi2DoStep an fmi2Error naming c_f;
/// the state is unchanged (the outputs read in the Error state are those before the step), and
/// restoring the state saved before the bad value continues bit for bit like a run that never
/// saw it.
#[test]
fn invalid_tunable_mid_run_refuses_the_step_and_keeps_the_state() {
    let fmu = load();
    let reference = started(&fmu, "reference", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&reference, 0.5, 0.01);
    let want = trajectory(&reference, 30, 0.01);

    let inst = started(&fmu, "c_f", 0.0, Some(2.0), &busy_start(), &[]);
    step_to(&inst, 0.5, 0.01);
    let saved = save(&inst);
    let before = inst.reals(&OUTPUTS);
    ok(
        &inst,
        inst.set_real(&["c_f"], &[-5.0]),
        "fmi2SetReal c_f = -5 (checked at the step)",
    );
    let t = time(&inst);
    refused(&inst, "fmi2DoStep with c_f = -5", &["c_f"], || {
        inst.do_step(t, 0.01)
    });
    assert_eq!(
        inst.reals(&OUTPUTS),
        before,
        "the refused step changed the state"
    );
    restore(&inst, saved);
    assert_eq!(time(&inst), t);
    assert!(
        trajectory(&inst, 30, 0.01) == want,
        "the recovered run differs"
    );
}

// ---------------------------------------------------------------------------------------------
// 11. Independent instances
// ---------------------------------------------------------------------------------------------

/// Real and Integer start values of an instance.
type Start = (Vec<(&'static str, f64)>, Vec<(&'static str, i32)>);

/// Two instances in one process with different parameters and inputs are independent:
/// stepping them interleaved (with an input change and a tunable change on one of them) gives
/// bit for bit the results of running each alone.
#[test]
fn two_instances_are_independent() {
    let fmu = load();
    let mut sym = sym_start();
    sym.push(("z_fl", 0.01));
    let configs: [Start; 2] = [
        (busy_start(), vec![]),
        (sym, vec![("coupling", 2), ("front_mount", 2)]),
    ];
    let drive = |inst: &Instance, i: usize, k: usize| {
        if k == 40 {
            let (name, v) = if i == 0 {
                ("z_rr", -0.004)
            } else {
                ("k_r", 4000.0)
            };
            ok(inst, inst.set_real(&[name], &[v]), "mid-run change");
        }
        step(inst, 0.01);
        inst.reals(&OUTPUTS)
    };
    let alone: Vec<Vec<Vec<f64>>> = (0..2)
        .map(|i| {
            let inst = started(&fmu, "alone", 0.0, Some(2.0), &configs[i].0, &configs[i].1);
            (0..100).map(|k| drive(&inst, i, k)).collect()
        })
        .collect();
    let a = started(&fmu, "A", 0.0, Some(2.0), &configs[0].0, &configs[0].1);
    let b = started(&fmu, "B", 0.0, Some(2.0), &configs[1].0, &configs[1].1);
    let mut both = [Vec::new(), Vec::new()];
    for k in 0..100 {
        both[1].push(drive(&b, 1, k));
        both[0].push(drive(&a, 0, k));
    }
    assert!(
        both[0] == alone[0],
        "instance A interleaved differs from A alone"
    );
    assert!(
        both[1] == alone[1],
        "instance B interleaved differs from B alone"
    );
    assert!(alone[0] != alone[1]);
}

/// Unilateral contact through the FMU: the thesis release starts with the front pair in the
/// air (contact_f false, its loads exactly zero, lift_off true); no load is ever below zero;
/// a state saved in flight, serialized and restored in a second instance continues bit for bit;
/// the directional derivatives are those of the present contact state (finite differences of
/// pushing perturbations, which the dampers pass on while a wheel is down).
#[test]
fn unilateral_contact_through_the_fmu() {
    let fmu = load();
    let a = started(
        &fmu,
        "unilateral",
        0.0,
        None,
        &THESIS_RUN,
        &[("contact", 2)],
    );
    let (s, flags) = a.get_boolean(&["contact_rl", "contact_rr", "contact_f", "lift_off"]);
    ok(&a, s, "fmi2GetBoolean");
    assert_eq!(flags, [true, true, false, true]);
    assert_eq!(a.reals(&["N_fl", "N_fr"]), [0.0, 0.0]);
    let mut flights = 0;
    for _ in 0..100 {
        step(&a, 0.002);
        let n = a.reals(&["N_rl", "N_rr", "N_fl", "N_fr"]);
        assert!(n.iter().all(|&l| l >= 0.0), "{n:?}");
        let (_, f) = a.get_boolean(&["contact_f"]);
        flights += (!f[0]) as usize;
    }
    assert!(flights > 0);
    let st = save(&a);
    let bytes = a.serialize(st).expect("serialize");
    let want = trajectory_with_flag(&a, 100, 0.003);
    let b = instance(&fmu, "restored");
    let (s, st2) = b.deserialize(&bytes);
    ok(&b, s, "fmi2DeSerializeFMUstate");
    restore(&b, st2);
    assert!(trajectory_with_flag(&b, 100, 0.003) == want, "restored run");
    ok(&a, a.free_state(st), "free");
    ok(&b, b.free_state(st2), "free");

    // Mid-run with the rear-left wheel in a hole (off the ground), the others down.
    let c = started(&fmu, "jacobian", 0.0, None, &[], &[("contact", 2)]);
    ok(&c, c.set_real(&["z_rl"], &[-0.05]), "a hole");
    step_to(&c, 0.05, 0.01);
    let (_, f) = c.get_boolean(&["contact_rl", "contact_rr", "contact_f"]);
    assert_eq!(f, [false, true, true]);
    let dd = jacobian(&c);
    let fd = fd_jacobian(&c, true);
    assert_jacobians_agree("unilateral, rear-left off", &INPUTS, &dd, &fd);
    // The wheel in the air passes nothing of its ground's motion.
    let col = &dd[0];
    assert!(col.iter().all(|&d| d == 0.0), "d/dz_rl {col:?}");
}

/// Under bilateral contact (set explicitly: the default is unilateral) a wheel load below zero
/// in the outputs a master reads is reported once per run as a warning (logStatusWarning)
/// naming the wheel and the unilateral law; the calls are fmi2OK.
#[test]
fn bilateral_contact_warns_once_when_a_wheel_would_lift_off() {
    let fmu = load();
    let inst = fmu.instantiate("warn", true).expect("instantiate");
    let bilateral = |inst: &Instance| {
        ok(inst, inst.set_integer(&["contact"], &[1]), "contact = 1");
    };
    set_reals(&inst, &THESIS_RUN);
    bilateral(&inst);
    ok(&inst, inst.init(0.0), "init");
    for _ in 0..200 {
        step(&inst, 0.001);
        let (s, _) = inst.get_real(&["N_fl"]);
        ok(&inst, s, "fmi2GetReal");
    }
    let warnings: Vec<_> = inst
        .messages()
        .into_iter()
        .filter(|(s, _, _)| *s == host::WARNING)
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let (_, cat, msg) = &warnings[0];
    assert_eq!(cat, "logStatusWarning");
    assert!(
        msg.contains("front-left wheel") && msg.contains("contact = unilateral"),
        "{msg}"
    );
    ok(&inst, inst.reset(), "reset");
    set_reals(&inst, &THESIS_RUN);
    bilateral(&inst);
    ok(&inst, inst.init(0.0), "init");
    step(&inst, 0.001);
    inst.reals(&["N_fl"]);
    let n = inst
        .messages()
        .iter()
        .filter(|(s, _, _)| *s == host::WARNING)
        .count();
    assert_eq!(n, 2, "a new run warns again");
}

/// The contact switch's bad values: out of range is refused where it is set; a compliant
/// mount without mount damping is refused under unilateral contact at
/// fmi2ExitInitializationMode, naming the parameters; the defaults then run.
#[test]
fn contact_values_the_law_cannot_take_are_refused() {
    let fmu = load();
    let inst = instance(&fmu, "contact");
    refused(&inst, "contact = 3", &["contact"], || {
        inst.set_integer(&["contact"], &[3])
    });
    // Unchanged: the default, unilateral.
    assert_eq!(inst.get_integer(&["contact"]).1, [2]);
    ok(&inst, inst.reset(), "reset after the error");
    ok(
        &inst,
        inst.set_integer(&["contact", "front_mount"], &[2, 2]),
        "set",
    );
    set_reals(&inst, &[("c_2", 0.0)]);
    ok(&inst, inst.setup(0.0, None), "setup");
    refused(
        &inst,
        "compliant, unilateral, c_2 = 0",
        &["c_2", "front_mount", "contact", "unilateral"],
        || inst.exit_init(),
    );
    ok(&inst, inst.reset(), "reset");
    ok(&inst, inst.init(0.0), "init with the defaults");
    step(&inst, 0.01);
}

/// Found by fuzzing (FMI 3.0 call_sequence): parameters each finite and in range whose ratios
/// overflow (a subnormal I_zz under real springs) were accepted at fmi2ExitInitializationMode
/// and started the rover from a state that was not a number (its FMU state then could not be
/// read back). Refused there, naming the parameter, under both contact laws; an input start
/// value too large for the parameters likewise; after fmi2Reset the defaults run.
#[test]
fn parameters_whose_ratios_overflow_are_refused_at_initialisation() {
    let fmu = load();
    for (contact, what) in [(1, "bilateral"), (2, "unilateral")] {
        let inst = instance(&fmu, "overflow");
        ok(&inst, inst.set_integer(&["contact"], &[contact]), "contact");
        set_reals(&inst, &[("k_r", 2174.491537643748), ("I_zz", 1.8e-322)]);
        ok(&inst, inst.setup(0.0, None), "setup");
        refused(&inst, what, &["I_zz", "overflow"], || inst.exit_init());
        ok(&inst, inst.reset(), "reset");
        ok(&inst, inst.init(0.0), "init with the defaults");
        step(&inst, 0.01);
    }
    let inst = instance(&fmu, "overflow");
    set_reals(&inst, &[("z_rl", 1e306), ("c_r", 1e6)]);
    ok(&inst, inst.setup(0.0, None), "setup");
    refused(&inst, "huge input", &["initial state", "inputs"], || {
        inst.exit_init()
    });
}

/// Found by fuzzing (FMI 3.0 call_sequence): a terrain state saved before initialisation,
/// holding a parameter set out of its range (checked only at fmi2ExitInitializationMode), was
/// refused by fmi2DeSerializeFMUstate: the FMU could not read back its own state. It is read
/// back as it was, and initialising from it refuses the value as the original would; a state
/// saved after initialisation still has valid parameters.
#[test]
fn a_terrain_state_saved_before_initialisation_reads_back_with_what_was_set() {
    let fmu = Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("Terrain FMU");
    let inst = instance(&fmu, "staged");
    set_reals(&inst, &[("fade_in_length", -2.9567110888727804e-195)]);
    let (st, s) = inst.get_state();
    ok(&inst, st, "fmi2GetFMUstate");
    let bytes = inst.serialize(s).expect("fmi2SerializeFMUstate");
    let (st, restored) = inst.deserialize(&bytes);
    ok(&inst, st, "fmi2DeSerializeFMUstate of the staged state");
    ok(&inst, inst.set_state(restored), "fmi2SetFMUstate");
    ok(&inst, inst.setup(0.0, None), "setup");
    // The value restored is the one set (the message prints it).
    refused(
        &inst,
        "staged fade_in_length",
        &["fade_in_length", "-2.95671108887e-195"],
        || inst.exit_init(),
    );
    for p in [s, restored] {
        ok(&inst, inst.free_state(p), "fmi2FreeFMUstate");
    }
}
