//! The model's limits through the FMUs' C API, in FMI 2.0 and FMI 3.0: a parameter set the
//! linear model does not describe is refused at initialisation (or, for a tunable change, at
//! the next step) with fmi2Error and a message naming the cause, whether or not logging is on;
//! the first angle beyond the small-angle limit is warned about once, with fmi2Warning.
//!
//! Run with `cargo test --release --test validity` after `cargo run --release -p fmu_build`.

use fmi_hosts::host::{self, Fmu, ERROR, OK, WARNING};
use fmi_hosts::host3::{default_dir3, Fmu3};

fn rover() -> Fmu {
    Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

fn rover3() -> Fmu3 {
    Fmu3::load(&default_dir3("MarsRover"))
        .expect("the built FMU (cargo run --release -p fmu_build)")
}

/// Start values of a parameter set to refuse, the words its message must hold.
struct Case {
    reals: &'static [(&'static str, f64)],
    ints: &'static [(&'static str, i32)],
    words: &'static [&'static str],
}

const REFUSED: [Case; 4] = [
    // The thesis's coupling with wheels that push only: refused, saying why and what to set.
    Case {
        reals: &[],
        ints: &[("coupling", 1)],
        words: &[
            "coupling",
            "contact = unilateral",
            "gain energy",
            "set coupling = 2",
        ],
    },
    // A c.g. 20 m up tips the rover over sideways.
    Case {
        reals: &[("h", 20.0)],
        ints: &[],
        words: &["h = 20", "tip over sideways", "m_r g h"],
    },
    // Ratios beyond the arithmetic: refused now, not at the first step.
    Case {
        reals: &[("m_r", 1e-300)],
        ints: &[],
        words: &["m_r = 1e-300", "overflow or underflow"],
    },
    // No damping: a mode that never settles.
    Case {
        reals: &[("c_r", 0.0), ("c_f", 0.0)],
        ints: &[],
        words: &["c_r = 0", "undamped"],
    },
];

#[test]
fn fmi2_refuses_sets_outside_the_model_at_initialisation_with_or_without_logging() {
    let fmu = rover();
    for case in &REFUSED {
        for logging in [true, false] {
            for me in [false, true] {
                let inst = if me {
                    fmu.instantiate_me("refused", logging)
                } else {
                    fmu.instantiate("refused", logging)
                }
                .unwrap();
                for &(n, v) in case.reals {
                    assert_eq!(inst.set_real(&[n], &[v]), OK, "{n}");
                }
                for &(n, v) in case.ints {
                    assert_eq!(inst.set_integer(&[n], &[v]), OK, "{n}");
                }
                assert_eq!(inst.setup(0.0, None), OK);
                assert_eq!(inst.exit_init(), ERROR, "{:?}", case.words);
                // (An error is logged whatever the switches say.)
                let msg = inst.last_message();
                assert!(msg.starts_with("fmi2ExitInitializationMode"), "{msg}");
                for w in case.words {
                    assert!(msg.contains(w), "{w:?} not in {msg}");
                }
            }
        }
    }
}

#[test]
fn fmi3_refuses_the_same_sets_at_initialisation() {
    let fmu = rover3();
    for case in &REFUSED {
        for early in [false, true] {
            let inst = fmu.cs("refused", false, early).unwrap();
            for &(n, v) in case.reals {
                assert_eq!(inst.set(&[(n, v)]), OK, "{n}");
            }
            for &(n, v) in case.ints {
                assert_eq!(inst.set_enum(&[(n, v as i64)]), OK, "{n}");
            }
            assert_eq!(inst.init(0.0), ERROR, "{:?}", case.words);
            let msg = inst.last_error();
            assert!(msg.starts_with("fmi3ExitInitializationMode"), "{msg}");
            for w in case.words {
                assert!(msg.contains(w), "{w:?} not in {msg}");
            }
        }
    }
}

#[test]
fn a_tunable_change_that_tips_the_rover_over_refuses_the_next_step_and_keeps_the_state() {
    let fmu = rover();
    let inst = fmu.instantiate("soft", true).unwrap();
    assert_eq!(inst.set_real(&["y_0"], &[0.01]), OK);
    assert_eq!(inst.init(0.0), OK);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
    let names = ["y", "theta_x", "theta_z", "y_dot", "f_1"];
    let before = inst.reals(&names);
    // k_r (l_1^2 + l_2^2) = 31 N m/rad against m_r g h = 55 N m.
    assert_eq!(inst.set_real(&["k_r"], &[50.0]), OK);
    assert_eq!(inst.do_step(0.01, 0.01), ERROR);
    let msg = inst.last_message();
    assert!(
        msg.contains("tip over sideways") && msg.contains("at t = 0.01"),
        "{msg}"
    );
    assert_eq!(inst.get_real(&names), (OK, before));
}

/// The warnings a run logged.
fn warnings(log: &[(i32, String, String)]) -> Vec<String> {
    log.iter()
        .filter(|m| m.0 == WARNING)
        .map(|m| m.2.clone())
        .collect()
}

#[test]
fn the_first_angle_beyond_the_small_angle_limit_is_warned_about_once() {
    // A roll moment of 1,500 N m rolls the rover (the weight's share of roll stiffness aside,
    // 1,500 / 2,666 N m/rad = 0.56 rad on its wheels): theta_x crosses 0.2 rad within the run.
    let fmu = rover();
    for logging in [true, false] {
        let inst = fmu.instantiate("roll", logging).unwrap();
        assert_eq!(inst.init(0.0), OK);
        assert_eq!(inst.set_real(&["M_x"], &[1500.0]), OK);
        let (mut t, h) = (0.0, 0.001);
        let mut statuses = vec![];
        let mut crossed = None;
        for _ in 0..500 {
            let s = inst.do_step(t, h);
            t += h;
            let roll = inst.reals(&["theta_x"])[0];
            if crossed.is_none() && roll.abs() > 0.2 {
                crossed = Some((t, roll));
            }
            statuses.push(s);
        }
        let (t_cross, roll) = crossed.expect("the roll crosses 0.2 rad");
        // fmi2Warning from the step that crossed, and from no other.
        let warned: Vec<usize> = (0..statuses.len())
            .filter(|&i| statuses[i] == WARNING)
            .collect();
        assert_eq!(warned.len(), 1, "{statuses:?}");
        assert!(statuses.iter().all(|&s| s == OK || s == WARNING));
        assert!(((warned[0] + 1) as f64 * h - t_cross).abs() < 1e-9);
        let log = inst.messages();
        if logging {
            let w = warnings(&log);
            assert_eq!(w.len(), 1, "{w:?}");
            let t_text = format!("at t = {} s", host_num(t_cross));
            assert!(w[0].starts_with("fmi2DoStep: "), "{}", w[0]);
            assert!(w[0].contains(&t_text), "{t_text:?} not in {}", w[0]);
            assert!(
                w[0].contains(&format!("theta_x = {} rad", host_num(roll))),
                "{}",
                w[0]
            );
            assert!(w[0].contains("beyond 0.2 rad"), "{}", w[0]);
        } else {
            assert!(warnings(&log).is_empty());
        }
    }
}

#[test]
fn model_exchange_and_fmi3_warn_about_the_angle_too() {
    // Started beyond the limit: fmi2ExitInitializationMode warns (model exchange, FMI 2.0;
    // co-simulation, FMI 3.0), and nothing after it does.
    let fmu = rover();
    let inst = fmu.instantiate_me("me", true).unwrap();
    assert_eq!(inst.set_real(&["theta_x_0"], &[0.25]), OK);
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.exit_init(), WARNING);
    assert_eq!(inst.new_discrete().0, OK);
    assert_eq!(inst.enter_continuous(), OK);
    assert_eq!(inst.set_time(0.001), OK);
    assert_eq!(inst.completed_step().0, OK);
    let w = warnings(&inst.messages());
    assert_eq!(w.len(), 1, "{w:?}");
    let want = "fmi2ExitInitializationMode: at t = 0 s the roll angle theta_x = 0.25 rad";
    assert!(w[0].starts_with(want), "{}", w[0]);

    let fmu3 = rover3();
    let inst = fmu3.cs("fmi3", false, false).unwrap();
    assert_eq!(inst.set(&[("theta_z_0", -0.3)]), OK);
    assert_eq!(inst.init(0.0), WARNING);
    assert_eq!(inst.step(0.0, 0.001).0, OK);
    let msgs = inst.messages();
    let w: Vec<&String> = msgs
        .iter()
        .filter(|m| m.contains("beyond 0.2 rad"))
        .collect();
    assert_eq!(w.len(), 1, "{msgs:?}");
    let want = "fmi3ExitInitializationMode: at t = 0 s the pitch angle theta_z = -0.3 rad";
    assert!(w[0].starts_with(want), "{}", w[0]);

    // A crossing inside model exchange's integration: the completed integrator step warns.
    let inst = fmu.instantiate_me("me-crossing", true).unwrap();
    assert_eq!(inst.set_real(&["theta_x_0"], &[0.19]), OK);
    assert_eq!(inst.init_me(0.0), OK);
    let (_, mut x) = inst.states(7);
    x[1] = 0.21;
    assert_eq!(inst.set_time(0.002), OK);
    assert_eq!(inst.set_states(&x), OK);
    assert_eq!(inst.completed_step().0, WARNING);
    assert_eq!(inst.completed_step().0, OK);
    let w = warnings(&inst.messages());
    assert_eq!(w.len(), 1, "{w:?}");
    let want = "fmi2CompletedIntegratorStep: at t = 0.002 s the roll angle theta_x = 0.21 rad";
    assert!(w[0].starts_with(want), "{}", w[0]);
}

/// A number as the FMU's messages print it.
fn host_num(x: f64) -> String {
    mars_rover::num::Num(x).to_string()
}
