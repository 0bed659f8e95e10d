//! Model exchange through the C interface of the built libraries: the state machine, the
//! states and their derivatives against the co-simulation and finite differences, the events of
//! the contact law and the terrain's time events, bad calls, FMU states.

use fmi_hosts::host;
use fmi_hosts::host::{Fmu, Instance, ERROR, OK};

const NX: usize = 7;
const NZ: usize = 6;

fn rover() -> Fmu {
    Fmu::load(&host::default_dir()).expect("build the FMU first: cargo run --release -p fmu_build")
}

fn terrain() -> Fmu {
    let dir = host::default_dir().with_file_name("Terrain");
    Fmu::load(&dir).expect("the terrain FMU")
}

/// A model-exchange instance with the given parameters, in Continuous-Time Mode at t = 0.
fn me<'a>(fmu: &'a Fmu, ints: &[(&str, i32)], reals: &[(&str, f64)]) -> Instance<'a> {
    let i = fmu.instantiate_me("me", false).unwrap();
    assert_eq!(i.setup(0.0, None), OK);
    set(&i, ints, reals);
    assert_eq!(i.exit_init(), OK, "{}", i.last_message());
    assert_eq!(i.new_discrete().0, OK);
    assert_eq!(i.enter_continuous(), OK);
    i
}

/// The same, co-simulation, ready to step.
fn cs<'a>(fmu: &'a Fmu, ints: &[(&str, i32)], reals: &[(&str, f64)]) -> Instance<'a> {
    let i = fmu.instantiate("cs", false).unwrap();
    assert_eq!(i.setup(0.0, None), OK);
    set(&i, ints, reals);
    assert_eq!(i.exit_init(), OK, "{}", i.last_message());
    i
}

fn set(i: &Instance, ints: &[(&str, i32)], reals: &[(&str, f64)]) {
    for (n, v) in ints {
        assert_eq!(i.set_integer(&[n], &[*v]), OK, "{n}");
    }
    for (n, v) in reals {
        assert_eq!(i.set_real(&[n], &[*v]), OK, "{n}");
    }
}

const RATES: [&str; 6] = [
    "y",
    "theta_x",
    "theta_z",
    "y_dot",
    "theta_x_dot",
    "theta_z_dot",
];

/// Every structural variant the model takes: (coupling, front_mount, contact); the thesis's
/// coupling with unilateral contact is refused (tests/validity.rs).
fn variants() -> Vec<Vec<(&'static str, i32)>> {
    let mut v = vec![];
    for coupling in [1, 2] {
        for mount in [1, 2] {
            for contact in [1, 2] {
                if (coupling, contact) == (1, 2) {
                    continue;
                }
                v.push(vec![
                    ("coupling", coupling),
                    ("front_mount", mount),
                    ("contact", contact),
                ]);
            }
        }
    }
    v
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// The derivatives of the states are the rates of the co-simulation's exact solution: a short
/// co-simulation step, differenced, equals them (central difference, so to h^2).
#[test]
fn derivatives_are_the_rates_of_the_exact_solution() {
    let fmu = rover();
    // Inputs set before initialisation are present from the start: no impulse in either.
    let reals = [
        ("y_0", 0.01),
        ("theta_x_0", 0.01),
        ("theta_z_0", -0.02),
        ("z_rl", 0.003),
        ("z_fl", -0.002),
        ("F_y", 5.0),
    ];
    for ints in variants() {
        let m = me(&fmu, &ints, &reals);
        let (_, d) = m.derivatives(NX);
        // der(y) .. der(theta_z) are the physical rates, outputs of the model.
        let (_, x0) = m.get_real(&RATES);
        for k in 0..3 {
            assert!((d[k] - x0[3 + k]).abs() <= 1e-15 * x0[3 + k].abs().max(1.0));
        }
        // The co-simulation's exact solution after h and 2h, differenced to second order.
        let h = 1e-5;
        let run = |step: f64| {
            let c = cs(&fmu, &ints, &reals);
            assert_eq!(c.do_step(0.0, step), OK);
            c.get_real(&RATES).1
        };
        let (a, b) = (run(h), run(2.0 * h));
        let scale = max_abs(&d[..6]).max(1e-3);
        for k in 0..6 {
            let fd = (-3.0 * x0[k] + 4.0 * a[k] - b[k]) / (2.0 * h);
            let exact = if k < 3 { d[k] } else { rates_derivative(&m, k) };
            assert!(
                (fd - exact).abs() <= 1e-6 * scale,
                "{ints:?} state {}: fd {fd} vs {exact}",
                RATES[k]
            );
        }
    }
}

/// The physical accelerations (y_ddot ..), read as outputs: with the ground still (no ground
/// rates given) they are the rates of the physical rates.
fn rates_derivative(m: &Instance, k: usize) -> f64 {
    let names = ["y_ddot", "theta_x_ddot", "theta_z_ddot"];
    m.get_real(&[names[k - 3]]).1[0]
}

/// The Jacobian of fmi2GetDirectionalDerivative against finite differences of
/// fmi2GetDerivatives and of the outputs, in every variant (relative 1e-6).
#[test]
fn the_jacobian_matches_finite_differences_in_every_variant() {
    let fmu = rover();
    let reals = [("y_0", 0.01), ("theta_z_0", 0.02), ("theta_x_dot_0", 0.1)];
    let states = [
        "y",
        "theta_x",
        "theta_z",
        "s_y_dot",
        "s_theta_x_dot",
        "s_theta_z_dot",
        "s_y_a",
    ];
    let ders = [
        "der(y)",
        "der(theta_x)",
        "der(theta_z)",
        "der(s_y_dot)",
        "der(s_theta_x_dot)",
        "der(s_theta_z_dot)",
        "der(s_y_a)",
    ];
    let inputs = ["z_rl", "z_rr", "z_fl", "z_fr", "F_y", "M_x", "M_z"];
    let outs = ["y_dot", "theta_z_dot", "y_a", "F_fl", "N_rl"];
    let mut checked = 0;
    let variants = variants();
    for ints in &variants {
        let m = me(&fmu, ints, &reals);
        let (_, x0) = m.states(NX);
        let unknowns: Vec<&str> = ders.iter().chain(&outs).copied().collect();
        let read = |m: &Instance| {
            let (_, mut v) = m.derivatives(NX);
            v.extend(m.get_real(&outs).1);
            v
        };
        let f0 = read(&m);
        let scale = max_abs(&f0).max(1.0);
        for (j, known) in states.iter().chain(&inputs).enumerate() {
            let (st, jac) = m.directional(&unknowns, &[known], &[1.0]);
            assert_eq!(st, OK, "{}", m.last_message());
            // A central difference of the linear map: exact up to rounding.
            let d = 1e-6;
            let eval = |delta: f64| {
                if j < NX {
                    let mut x = x0.clone();
                    x[j] += delta;
                    assert_eq!(m.set_states(&x), OK);
                } else {
                    assert_eq!(m.set_real(&[known], &[delta]), OK);
                }
                let v = read(&m);
                if j < NX {
                    assert_eq!(m.set_states(&x0), OK);
                } else {
                    assert_eq!(m.set_real(&[known], &[0.0]), OK);
                }
                v
            };
            let (hi, lo) = (eval(d), eval(-d));
            for r in 0..unknowns.len() {
                let fd = (hi[r] - lo[r]) / (2.0 * d);
                assert!(
                    (fd - jac[r]).abs() <= 1e-6 * scale.max(jac[r].abs()),
                    "{ints:?}: d {} / d {known}: {} vs fd {fd}",
                    unknowns[r],
                    jac[r]
                );
                checked += 1;
            }
        }
    }
    println!(
        "{checked} Jacobian entries against central differences, {} variants",
        variants.len()
    );
}

/// An input step at an event gives the same state as at a co-simulation communication point
/// (the dampers' impulse), bilateral and unilateral, pushing and pulling jumps; the bilateral
/// front step also against its closed form 2 c_f dz / m_r.
#[test]
fn an_input_step_at_an_event_is_the_co_simulation_step() {
    let fmu = rover();
    let reals = [("y_0", -0.004), ("theta_z_0", 0.003), ("g", 3.71)];
    for contact in [1, 2] {
        for dz in [0.01, -0.01, -0.05] {
            let ints = [("contact", contact)];
            let m = me(&fmu, &ints, &reals);
            let c = cs(&fmu, &ints, &reals);
            let before = m.get_real(&["y_dot"]).1[0];
            assert_eq!(m.enter_event(), OK);
            assert_eq!(m.set_real(&["z_fl", "z_fr"], &[dz, dz]), OK);
            let (st, e) = m.new_discrete();
            assert_eq!(st, OK);
            assert_eq!(m.enter_continuous(), OK);
            assert_eq!(c.set_real(&["z_fl", "z_fr"], &[dz, dz]), OK);
            let names = [
                "y",
                "y_dot",
                "theta_z",
                "theta_z_dot",
                "N_fl",
                "N_rl",
                "y_ddot",
            ];
            let (a, b) = (m.get_real(&names).1, c.get_real(&names).1);
            for k in 0..names.len() {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-12 * b[k].abs().max(1.0),
                    "contact {contact}, dz {dz}: {} ME {} vs CS {}",
                    names[k],
                    a[k],
                    b[k]
                );
            }
            let (_, flags_me) = m.get_boolean(&["contact_rl", "contact_rr", "contact_f"]);
            let (_, flags_cs) = c.get_boolean(&["contact_rl", "contact_rr", "contact_f"]);
            assert_eq!(flags_me, flags_cs);
            if contact == 1 {
                // The states hold through the jump; only the rates move.
                assert_eq!(e.values_changed, 0);
                let p = c.get_real(&["c_f", "m_r"]).1;
                let jump = a[1] - before;
                let closed = 2.0 * p[0] * dz / p[1];
                assert!(
                    (jump - closed).abs() <= 1e-12 * closed.abs(),
                    "{jump} vs {closed}"
                );
            }
        }
    }
}

/// Unilateral contact: the event indicators are the supports' spring and total loads (the
/// rear-left total load is N_rl while on the ground), an indicator crossing zero switches the
/// contact state at the event, and bilateral indicators are constant.
#[test]
fn the_event_indicators_are_the_switching_functions() {
    let fmu = rover();
    let bil = me(&fmu, &[("contact", 1)], &[("y_0", 0.05)]);
    assert_eq!(bil.indicators(NZ).1, vec![1.0; NZ]);
    let m = me(&fmu, &[("contact", 2)], &[("g", 3.71)]);
    let (_, z) = m.indicators(NZ);
    let n = m.get_real(&["N_rl", "N_rr", "N_fl", "N_fr"]).1;
    assert!((z[1] - n[0]).abs() <= 1e-12 * n[0]);
    assert!((z[3] - n[1]).abs() <= 1e-12 * n[1]);
    assert!((z[5] - (n[2] + n[3])).abs() <= 1e-12 * n[2]);
    // Lift the body: with y = +5 cm every support is off; the indicators say so, and at the
    // event the contact state follows, the states re-expressed (reported changed).
    let (_, mut x) = m.states(NX);
    x[0] = 0.05;
    assert_eq!(m.set_states(&x), OK);
    let (_, z) = m.indicators(NZ);
    assert!(z.iter().all(|&v| v < 0.0), "{z:?}");
    assert_eq!(
        m.get_boolean(&["contact_f"]).1,
        vec![true],
        "frozen until the event"
    );
    assert_eq!(m.enter_event(), OK);
    let (st, e) = m.new_discrete();
    assert_eq!(st, OK);
    assert_eq!(e.new_discrete_states_needed, 0);
    assert_eq!(
        m.get_boolean(&["contact_rl", "contact_rr", "contact_f"]).1,
        vec![false, false, false]
    );
    let _ = e;
    // In free flight the body falls freely: y'' = -g.
    assert_eq!(m.enter_continuous(), OK);
    let (_, d) = m.derivatives(NX);
    assert!((d[3] + 3.71).abs() <= 1e-12, "{d:?}");
}

/// Bad calls are refused with a message and change nothing: wrong mode, functions of the other
/// interface, NULL arrays, counts that do not match, NaN states, time going back.
#[test]
fn bad_model_exchange_calls_are_refused_and_change_nothing() {
    let fmu = rover();
    let fresh = || me(&fmu, &[], &[("y_0", 0.01)]);
    type Bad = fn(&Instance) -> i32;
    let cases: [(&str, Bad, &str); 9] = [
        ("nx too small", |i| i.states(NX - 1).0, "nx"),
        (
            "derivatives nx too large",
            |i| i.derivatives(NX + 1).0,
            "nx",
        ),
        ("ni wrong", |i| i.indicators(NZ - 1).0, "ni"),
        (
            "NaN state",
            |i| i.set_states(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
            "x[1]",
        ),
        (
            "time going back",
            |i| {
                assert_eq!(i.set_time(1.0), OK);
                assert_eq!(i.completed_step().0, OK);
                i.set_time(0.5)
            },
            "goes back",
        ),
        ("infinite time", |i| i.set_time(f64::INFINITY), "not finite"),
        (
            "NewDiscreteStates in Continuous-Time Mode",
            |i| i.new_discrete().0,
            "not allowed",
        ),
        (
            "fmi2DoStep on model exchange",
            |i| i.do_step(0.0, 0.01),
            "co-simulation function",
        ),
        (
            "NULL derivatives",
            |i| unsafe { (i.fmu.f.get_derivatives)(i.c, std::ptr::null_mut(), NX) },
            "NULL",
        ),
    ];
    for (what, call, needle) in cases {
        let i = fresh();
        let (_, x) = i.states(NX);
        assert_eq!(call(&i), ERROR, "{what}");
        assert!(
            i.last_message().contains(needle),
            "{what}: {}",
            i.last_message()
        );
        // After fmi2Error the values are as they were (reads are allowed).
        assert_eq!(i.states(NX).1, x, "{what}");
    }
    // A model-exchange function on a co-simulation instance says so.
    let c = cs(&fmu, &[], &[]);
    assert_eq!(c.set_time(0.1), ERROR);
    assert!(
        c.last_message().contains("model-exchange function"),
        "{}",
        c.last_message()
    );
}

/// FMU states in model exchange: saved in Continuous-Time Mode, restored, serialized into a
/// second instance, they continue bit for bit; a model-exchange state is refused by a
/// co-simulation instance.
#[test]
fn fmu_states_in_model_exchange() {
    let fmu = rover();
    let ints = [("contact", 2), ("coupling", 2)];
    let reals = [("y_0", 0.02), ("g", 3.71)];
    let a = me(&fmu, &ints, &reals);
    let (_, mut x) = a.states(NX);
    x[3] = 0.3;
    assert_eq!(a.set_time(0.25), OK);
    assert_eq!(a.set_states(&x), OK);
    let (_, s) = a.get_state();
    let bytes = a.serialize(s).unwrap();
    let reference = (
        a.derivatives(NX).1,
        a.indicators(NZ).1,
        a.get_real(&RATES).1,
    );
    // Move on, then restore.
    x[0] = 0.1;
    assert_eq!(a.set_states(&x), OK);
    assert_eq!(a.set_state(s), OK);
    assert_eq!(
        (
            a.derivatives(NX).1,
            a.indicators(NZ).1,
            a.get_real(&RATES).1
        ),
        reference
    );
    let b = fmu.instantiate_me("b", false).unwrap();
    let (st, q) = b.deserialize(&bytes);
    assert_eq!(st, OK, "{}", b.last_message());
    assert_eq!(b.set_state(q), OK);
    assert_eq!(
        (
            b.derivatives(NX).1,
            b.indicators(NZ).1,
            b.get_real(&RATES).1
        ),
        reference
    );
    // Still in Continuous-Time Mode, at the saved time: the time may not go back before it.
    assert_eq!(b.set_time(0.2), ERROR);
    let c = fmu.instantiate("c", false).unwrap();
    assert_eq!(c.deserialize(&bytes).0, ERROR);
    assert!(
        c.last_message().contains("ModelExchange"),
        "{}",
        c.last_message()
    );
}

/// The terrain in model exchange: a time event where the step reaches each axle, the values
/// before it up to the event and after it from the event on.
#[test]
fn the_terrain_schedules_time_events_at_its_steps() {
    let fmu = terrain();
    let t = fmu.instantiate_me("terrain", false).unwrap();
    assert_eq!(t.setup(0.0, None), OK);
    let height = 0.02;
    assert_eq!(t.set_integer(&["profile"], &[2]), OK);
    assert_eq!(
        t.set_real(&["height", "feature_start", "speed"], &[height, 0.5, 1.0]),
        OK
    );
    assert_eq!(t.exit_init(), OK);
    let (st, e) = t.new_discrete();
    assert_eq!(st, OK);
    assert_eq!(e.next_event_time_defined, 1);
    assert_eq!(e.next_event_time, 0.5);
    assert_eq!(t.enter_continuous(), OK);
    assert_eq!(t.set_time(0.5), OK);
    assert_eq!(t.get_real(&["z_fl"]).1[0], 0.0, "the value before the step");
    assert_eq!(t.enter_event(), OK);
    let (_, e) = t.new_discrete();
    assert_eq!(
        t.get_real(&["z_fl"]).1[0],
        height,
        "the value after the step"
    );
    // The rear axle reaches it one wheelbase later.
    let wheelbase = t.get_real(&["wheelbase"]).1[0];
    assert_eq!(e.next_event_time_defined, 1);
    assert!((e.next_event_time - (0.5 + wheelbase)).abs() <= 1e-15);
    assert_eq!(t.enter_continuous(), OK);
    assert_eq!(t.set_time(e.next_event_time), OK);
    assert_eq!(t.get_real(&["z_rl"]).1[0], 0.0);
    assert_eq!(t.enter_event(), OK);
    let (_, e) = t.new_discrete();
    assert_eq!(t.get_real(&["z_rl"]).1[0], height);
    assert_eq!(e.next_event_time_defined, 0, "no further breakpoint");
    // No states: fmi2GetDerivatives of none is fine.
    assert_eq!(t.enter_continuous(), OK);
    assert_eq!(t.derivatives(0).0, OK);
}

/// Found by the random call test: after an fmi2Error in Initialization Mode (the model not yet
/// initialised) the reads the Error state allows, the event indicators and states among them,
/// answered "the model is not initialised"; they read the model built from the start values.
#[test]
fn reads_in_the_error_state_before_initialisation_ends() {
    let fmu = rover();
    let i = fmu.instantiate_me("error", false).unwrap();
    assert_eq!(i.setup(0.0, None), OK);
    assert_eq!(i.set_real(&["y_0"], &[0.01]), OK);
    // fmi2SetTime is not allowed in Initialization Mode: fmi2Error, the Error state.
    assert_eq!(i.set_time(0.0), ERROR);
    let (st, x) = i.states(NX);
    assert_eq!(st, OK, "{}", i.last_message());
    assert_eq!(x[0], 0.01);
    // The default, unilateral contact: the switching functions of the body raised by y_0 at
    // rest, each support's static share (docs/rover.md, "Outputs") less its rate times y_0, the
    // spring load and the total load alike (no damper force at rest).
    let (st, z) = i.indicators(NZ);
    assert_eq!(st, OK, "{}", i.last_message());
    let (a, b, l_1, l_2) = (0.56515, 0.88265, 0.5334, 0.5842);
    let (w, k) = (
        49.0 * 4.448_221_615_260_5,
        298.0 * 4.448_221_615_260_5 / 0.3048,
    );
    let rear = w * b / (a + b);
    let want = [
        rear * l_1 / (l_1 + l_2) - k * 0.01,
        rear * l_2 / (l_1 + l_2) - k * 0.01,
        w * a / (a + b) - 2.0 * k * 0.01,
    ];
    for (j, zj) in z.iter().enumerate() {
        assert!(
            (zj - want[j / 2]).abs() <= 1e-9 * w,
            "indicator {j}: {z:?} vs {want:?}"
        );
    }
    let (st, d) = i.derivatives(NX);
    assert_eq!(st, OK, "{}", i.last_message());
    assert_eq!(d[0], 0.0, "released at rest");
    assert!(d[3] < 0.0, "the spring pulls the raised body down: {d:?}");
}
