//! The thesis's release experiment (Figures 14 and 15) through the built FMU, printed beside
//! the thesis's numbers: a native master over [`crate::host`]. Used by `fmu_build --demo` and
//! `examples/native_master.rs`. It runs the thesis's own model, set explicitly: its equations
//! (`coupling = 1`) and its linear wheels (`contact = 1`; the default unilateral wheels would
//! start this release with the front pair in the air).

use crate::host;
use std::path::Path;

/// The thesis's release experiment (Figures 14, 15) through the built FMU, beside the thesis.
pub fn demo(dir: &Path) -> Result<(), String> {
    let fmu = host::Fmu::load(dir)?;
    let run = |solver: i32| -> Result<Vec<[f64; 4]>, String> {
        let inst = fmu
            .instantiate("demo", false)
            .map_err(|_| "instantiate failed")?;
        inst.setup(0.0, Some(1.0));
        inst.set_real(
            &["y_0", "theta_x_0", "theta_z_0"],
            &[0.041 * 0.3048, 0.016, 0.0293],
        );
        inst.set_integer(&["solver", "coupling", "contact"], &[solver, 1, 1]);
        if inst.exit_init() != host::OK {
            return Err(format!("{:?}", inst.messages()));
        }
        let mut rows = vec![];
        for k in 0..=50 {
            let t = k as f64 * 0.02;
            let v = inst.reals(&["y", "theta_x", "theta_z"]);
            rows.push([t, v[0], v[1], v[2]]);
            if k < 50 && inst.do_step(t, 0.02) != host::OK {
                return Err(format!("{:?}", inst.messages()));
            }
        }
        Ok(rows)
    };
    let euler = run(2)?;
    let exact = run(1)?;
    let peaks = |col: usize, rows: &[[f64; 4]]| -> Vec<(f64, f64)> {
        let mut p = vec![(rows[0][0], rows[0][col])];
        for k in 1..rows.len() - 1 {
            let (a, b, c) = (rows[k - 1][col], rows[k][col], rows[k + 1][col]);
            if b > a && b >= c && b > 0.0 {
                p.push((rows[k][0], b));
            }
        }
        p
    };
    let inst = fmu
        .instantiate("modes", false)
        .map_err(|_| "instantiate failed")?;
    inst.setup(0.0, None);
    inst.set_integer(&["coupling", "contact"], &[1, 1]);
    if inst.exit_init() != host::OK {
        return Err(format!("{:?}", inst.messages()));
    }
    let modes = inst.reals(&["f_1", "f_2", "f_3", "zeta_1", "zeta_2", "zeta_3"]);
    println!(
        "\nThe thesis's run through {}: y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad",
        dir.display()
    );
    println!("(DYNAMO euler, DT = 0.001 s, printed every 0.02 s; the thesis's own model:");
    println!(" coupling = 1 (thesis), contact = 1 (bilateral))\n");
    println!("   t [s]     y [ft]  theta_x [rad]  theta_z [rad]   | exact y [ft]");
    for (e, x) in euler.iter().zip(&exact).step_by(5) {
        println!(
            "  {:5.2}  {:9.5}  {:13.5}  {:13.5}   | {:9.5}",
            e[0],
            e[1] / 0.3048,
            e[2],
            e[3],
            x[1] / 0.3048
        );
    }
    let py = peaks(1, &euler);
    let pr = peaks(2, &euler);
    let pp = peaks(3, &euler);
    println!("\n                                      computed   thesis");
    println!(
        "  ratio of first two vertical peaks   {:8.2}   2.1",
        py[0].1 / py[1].1
    );
    println!(
        "  vertical period (first return) [s]  {:8.2}   0.2",
        py[1].0 - py[0].0
    );
    println!(
        "  pitch period (first return) [s]     {:8.2}   0.2",
        pp[1].0 - pp[0].0
    );
    println!(
        "  roll period (first return) [s]      {:8.2}   0.24 (stated in the prose; the listing does not give it)",
        pr[1].0 - pr[0].0
    );
    println!(
        "  4th -> 5th vertical peak [ft]       {:.4} -> {:.4}   rises (\"correctly predicts the increase\")",
        py[3].1 / 0.3048,
        py[4].1 / 0.3048
    );
    println!(
        "\n  modes: f = {:.3}, {:.3}, {:.3} Hz; zeta = {:.3}, {:.3}, {:.3}",
        modes[0], modes[1], modes[2], modes[3], modes[4], modes[5]
    );
    Ok(())
}
