//! Numbers in the FMUs' messages read as a user wrote them: a time reached by adding steps, a
//! gap of a rounded difference or a value computed by sums prints without float noise
//! (`0.3`, not `0.30000000000000004`; `0.01 s`, not `9.999999999999998e-3 s`).
//!
//! Run with `cargo test --release --test messages` after `cargo run --release -p fmu_build`.

use fmi_hosts::host;
use fmi_hosts::host::{Fmu, Instance, ERROR, OK};

fn rover() -> Fmu {
    Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)")
}

fn terrain() -> Fmu {
    Fmu::load(&host::default_dir().with_file_name("Terrain")).expect("the built Terrain FMU")
}

/// The message of a refused call, which must contain every needle and no float noise.
fn refusal(inst: &Instance, status: i32, needles: &[&str]) -> String {
    assert_eq!(status, ERROR, "{}", inst.last_message());
    let msg = inst.last_message();
    for n in needles {
        assert!(msg.contains(n), "{n:?} not in {msg:?}");
    }
    // No run of 0s or 9s that rounding leaves behind.
    for noise in ["0000000", "9999999"] {
        assert!(!msg.contains(noise), "float noise in {msg:?}");
    }
    msg
}

#[test]
fn step_messages_print_the_times_as_set() {
    let fmu = rover();
    let inst = fmu.instantiate("messages", false).unwrap();
    assert_eq!(inst.setup(0.0, Some(0.5)), OK);
    assert_eq!(inst.exit_init(), OK);
    // Three steps of 0.1 end at 0.30000000000000004.
    let mut t = 0.0;
    for _ in 0..3 {
        assert_eq!(inst.do_step(t, 0.1), OK);
        t += 0.1;
    }
    assert_ne!(t, 0.3);
    let (_, saved) = inst.get_state();
    // A gap of 0.31 - t = 0.009999999999999953.
    let gap = inst.do_step(0.31, 0.1);
    let msg = refusal(&inst, gap, &["0.31", "time 0.3 ", "a gap of 0.01 s"]);
    println!("{msg}");
    assert_eq!(inst.set_state(saved), OK);
    let overlap = inst.do_step(0.29, 0.1);
    refusal(&inst, overlap, &["an overlap of 0.01 s"]);
    assert_eq!(inst.set_state(saved), OK);
    let past = inst.do_step(t, 0.1 + 0.2);
    let msg = refusal(&inst, past, &["a step to 0.6 passes the stopTime 0.5"]);
    println!("{msg}");
    assert_eq!(inst.set_state(saved), OK);
    let bad = inst.do_step(t, -(0.1 + 0.2));
    refusal(
        &inst,
        bad,
        &["communicationStepSize = -0.3 must be finite and > 0"],
    );
    assert_eq!(inst.free_state(saved), OK);
}

#[test]
fn parameter_and_argument_messages_print_the_values_as_set() {
    let fmu = rover();
    let inst = fmu.instantiate("messages", false).unwrap();
    assert_eq!(inst.set_real(&["k_r"], &[-(0.1 + 0.2)]), OK);
    assert_eq!(inst.setup(0.0, None), OK);
    let st = inst.exit_init();
    let msg = refusal(&inst, st, &["k_r = -0.3 must be >= 0"]);
    println!("{msg}");
    assert_eq!(inst.reset(), OK);
    let st = unsafe { (fmu.f.setup_experiment)(inst.c, 0, 0.0, 0.1 + 0.2, 1, 0.1) };
    refusal(
        &inst,
        st,
        &["stopTime = 0.1 must be finite and >= startTime = 0.3"],
    );

    let fmu = terrain();
    let inst = fmu.instantiate("messages", false).unwrap();
    assert_eq!(inst.set_real(&["fade_in_length"], &[-(0.1 + 0.2)]), OK);
    assert_eq!(inst.setup(0.0, None), OK);
    let st = inst.exit_init();
    let msg = refusal(&inst, st, &["fade_in_length = -0.3 must be >= 0"]);
    println!("{msg}");
}

#[test]
fn a_switch_out_of_range_names_its_values() {
    let fmu = terrain();
    let inst = fmu.instantiate("messages", false).unwrap();
    let st = inst.set_integer(&["profile"], &[6]);
    let msg = refusal(
        &inst,
        st,
        &["profile = 6 is not one of 1 = flat, 2 = step, 3 = bump, 4 = washboard, 5 = random"],
    );
    println!("{msg}");
    // Nothing changed: read in the Error state the refusal led to, it is still the bump.
    assert_eq!(inst.get_integer(&["profile"]), (OK, vec![3]));
}
