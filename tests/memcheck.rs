//! Memory: 100,000 instantiate/free cycles with constant resident memory, then a full lifecycle
//! with its error paths under valgrind memcheck: no errors, nothing definitely or indirectly
//! lost. A plain main (harness = false) that re-runs itself under valgrind.

use fmi_hosts::host;
use fmi_hosts::host::{Fmu, Instance, OK};
use std::process::Command;

fn rss_kib() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4
}

/// A full lifecycle that also walks through the error paths and FMU states.
fn lifecycle(fmu: &Fmu) {
    let inst: Instance = fmu.instantiate("memcheck", true).expect("instance");
    assert_eq!(inst.setup(0.0, Some(1.0)), OK);
    inst.set_real(&["y_0", "z_fl"], &[0.01, 0.002]);
    inst.set_integer(&["front_mount"], &[2]);
    assert_eq!(inst.exit_init(), OK);
    let (_, saved) = inst.get_state();
    for k in 0..50 {
        let t = k as f64 * 0.01;
        inst.set_real(&["z_rr"], &[0.001 * k as f64]);
        inst.set_input_derivatives(&["z_rr"], &[0.1]);
        assert_eq!(inst.do_step(t, 0.01), OK);
        let _ = inst.reals(&["y", "F_fl", "N_rr", "f_1"]);
        let _ = inst.output_derivatives(&["y", "theta_z"]);
        let _ = inst.directional(&["y_dot", "F_rr"], &["z_rr"], &[1.0]);
    }
    // Error paths: each refused, logged, and recovered from a saved state.
    let _ = inst.set_real(&["m_r"], &[1.0]);
    assert_eq!(inst.set_state(saved), OK);
    let _ = inst.do_step(0.5, -1.0);
    assert_eq!(inst.set_state(saved), OK);
    let bytes = inst.serialize(saved).expect("serialize");
    let (_, copy) = inst.deserialize(&bytes);
    let (st, none) = inst.deserialize(&bytes[..bytes.len() / 2]);
    assert!(st != OK && none.is_null());
    assert_eq!(inst.set_state(copy), OK);
    assert_eq!(inst.free_state(copy), OK);
    // One state is left for fmi2FreeInstance to free.
    let _ = inst.get_state();
    let _ = fmu.instantiate_with("", &fmu.guid, None, 1, false);
    let _ = fmu.instantiate_with("wrong", "{bad}", None, 1, false);
    let _ = fmu.instantiate_with("me", &fmu.guid, None, 0, false);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.reset(), OK);
    let _ = inst.free_state(saved);
}

fn main() {
    let fmu =
        Fmu::load(&host::default_dir()).expect("the built FMU (cargo run --release -p fmu_build)");
    if std::env::args().any(|a| a == "--child") {
        lifecycle(&fmu);
        return;
    }
    // 100,000 instantiate/initialise/free cycles: resident memory stays flat.
    let cycle = || {
        let i = fmu.instantiate("cycle", false).unwrap();
        assert_eq!(i.init(0.0), OK);
    };
    for _ in 0..10_000 {
        cycle();
    }
    let after_10k = rss_kib();
    for _ in 0..90_000 {
        cycle();
    }
    let after_100k = rss_kib();
    let growth = after_100k as i64 - after_10k as i64;
    println!("100,000 instantiate/init/free cycles: resident {after_10k} KiB after 10,000, {after_100k} KiB after 100,000 ({growth:+} KiB)");
    assert!(growth < 256, "resident memory grew by {growth} KiB");

    let exe = std::env::current_exe().unwrap();
    let out = Command::new("valgrind")
        .args([
            "--tool=memcheck",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect",
            "--error-exitcode=9",
        ])
        .arg(&exe)
        .arg("--child")
        .output()
        .expect("valgrind (tests/run_all.sh installs it)");
    let log = String::from_utf8_lossy(&out.stderr);
    let line = |key: &str| {
        log.lines()
            .find(|l| l.contains(key))
            .map(|l| l.split("== ").nth(1).unwrap_or(l).trim().to_string())
            .unwrap_or_default()
    };
    let summary = line("ERROR SUMMARY");
    let definitely = line("definitely lost");
    let indirectly = line("indirectly lost");
    println!("valgrind memcheck, lifecycle with error paths: {summary}");
    println!(
        "  {}",
        if definitely.is_empty() {
            "definitely lost: 0 bytes (no leak summary: all heap blocks were freed)".to_string()
        } else {
            definitely.clone()
        }
    );
    if !indirectly.is_empty() {
        println!("  {indirectly}");
    }
    if !out.status.success() || !summary.starts_with("ERROR SUMMARY: 0 errors") {
        eprintln!("{log}");
        panic!("valgrind found errors (exit {:?})", out.status.code());
    }
    for l in [&definitely, &indirectly] {
        assert!(l.is_empty() || l.contains(": 0 bytes"), "{l}");
    }
    println!("memcheck: 2 passed, 0 failed");
}
