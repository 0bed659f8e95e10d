//! The ride model against references derived independently of it: the Appendix A listing, the
//! thesis's own run, closed-form solutions, the characteristic equation.

use mars_rover::model::units::{FT, IN, LBF, SLUG};
use mars_rover::model::{
    input, Contact, Coupling, FrontMount, Params, Rover, Solver, System, VecU, VecX,
};
use nalgebra::{Complex, Matrix3};

/// The thesis run of Figures 14 and 15: y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad,
/// on the thesis's own model (its coupling, bilateral contact): the comparisons with the thesis
/// need it, and the other tests from this release rely on its linear wheels (unilateral, the
/// release starts with the front pair in the air: tests/contact.rs).
fn thesis_run() -> Params {
    Params {
        y_0: 0.041 * FT,
        theta_x_0: 0.016,
        theta_z_0: 0.0293,
        ..Params::thesis()
    }
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / y.abs().max(f64::MIN_POSITIVE)
}

/// Steps the rover to each instant in turn with steps of at most h (the last one shortened).
fn run_to(rover: &mut Rover, t: &mut f64, t_end: f64, h: f64) {
    while *t < t_end {
        let step = if t_end - *t < h * (1.0 + 1e-12) {
            t_end - *t
        } else {
            h
        };
        rover.step(step).unwrap();
        *t = if step == t_end - *t { t_end } else { *t + step };
    }
}

#[test]
fn thesis_system_equals_the_appendix_a_listing() {
    // The listing's constants (ft, slug, lbf) in SI, then its formulas verbatim.
    let (c1, k1, mr) = (2.0 * LBF / FT, 298.0 * LBF / FT, 1.52 * SLUG);
    let (a, b) = (22.25 / 12.0 * FT, 34.75 / 12.0 * FT);
    let (l1, l2) = (21.0 / 12.0 * FT, 23.0 / 12.0 * FT);
    let (ixx, izz) = (3.73 * SLUG * FT * FT, 6.67 * SLUG * FT * FT);
    let (wr, h) = (49.0 * LBF, 10.0 / 12.0 * FT);
    let a11 = -4.0 * c1 / mr;
    let a12 = -4.0 * k1 / mr;
    let b11 = (l1 - l2) * c1 / mr;
    let b12 = (l1 - l2) * k1 / mr;
    let c11 = 2.0 * (a - b) * c1 / mr;
    let c12 = 2.0 * (a - b) * k1 / mr;
    let a21 = (l1 - l2) * c1 / ixx;
    let a22 = (l1 - l2) * k1 / ixx;
    let b21 = -(l1 * l1 + l2 * l2) * c1 / ixx;
    let b22 = -((l1 * l1 + l2 * l2) * k1 / ixx) + (wr * h / ixx);
    let a31 = (a - b) * 2.0 * c1 / izz;
    let a32 = (a - b) * 2.0 * k1 / izz;
    let c31 = -(a * a + b * b) * 2.0 * c1 / izz;
    let c32 = -((a * a + b * b) * 2.0 * k1 / izz) + (wr * h / izz);
    // State order [Y1, R1, P1, Y2, R2, P2]: displacement columns 0..3, rate columns 3..6.
    let listing = [
        [a12, b12, c12, a11, b11, c11],
        [a22, b22, 0.0, a21, b21, 0.0],
        [a32, 0.0, c32, a31, 0.0, c31],
    ];
    // The listing is the thesis's own model (no roll-pitch cross terms).
    let sys = System::new(&Params::thesis());
    for (i, row) in listing.iter().enumerate() {
        for (j, &want) in row.iter().enumerate() {
            let got = sys.a[(3 + i, j)];
            if want == 0.0 {
                assert_eq!(got, 0.0, "A[{},{}]", 3 + i, j);
            } else {
                assert!(
                    rel(got, want) < 1e-12,
                    "A[{},{}] = {got}, listing {want}",
                    3 + i,
                    j
                );
            }
        }
    }
    // Y1DOT = Y2 etc.
    for i in 0..3 {
        assert_eq!(sys.a[(i, 3 + i)], 1.0);
    }
}

#[test]
fn thesis_run_peak_ratio_and_the_rise_between_the_fourth_and_fifth_peaks() {
    // DYNAMO: euler, DT = 0.001 s, printed every 0.02 s, 1.0 s long.
    let p = Params {
        solver: Solver::Euler,
        solver_step: 0.001,
        ..thesis_run()
    };
    let mut rover = Rover::new(p).unwrap();
    let mut y = vec![rover.outputs().q[0]];
    for _ in 0..50 {
        rover.step(0.02).unwrap();
        y.push(rover.outputs().q[0]);
    }
    // Peaks on the print grid: the initial value and the local maxima after it.
    let mut peaks = vec![y[0]];
    for k in 1..y.len() - 1 {
        if y[k] > y[k - 1] && y[k] >= y[k + 1] && y[k] > 0.0 {
            peaks.push(y[k]);
        }
    }
    assert!(peaks.len() >= 5, "peaks {peaks:?}");
    let ratio = peaks[0] / peaks[1];
    // The thesis: "the mathematical model predicts ... Xn/Xn+1 = 2.1".
    assert!((ratio - 2.1).abs() < 0.05, "ratio {ratio}");
    // "The mathematical model correctly predicts the increase in amplitude between the fourth
    // and fifth peaks."
    assert!(peaks[4] > peaks[3] * 1.2, "peaks {peaks:?}");
    // The predicted vertical period of about 0.2 s.
    let t_peaks: Vec<f64> = (1..y.len() - 1)
        .filter(|&k| y[k] > y[k - 1] && y[k] >= y[k + 1] && y[k] > 0.0)
        .map(|k| k as f64 * 0.02)
        .collect();
    assert!(
        (t_peaks[0] - 0.2).abs() < 0.021,
        "first return at {}",
        t_peaks[0]
    );
}

#[test]
fn euler_on_the_dynamo_grid_is_the_listing_recurrence() {
    // The listing's level equations: every level from the rates of the previous instant.
    let p = Params {
        solver: Solver::Euler,
        ..thesis_run()
    };
    let sys = System::new(&p);
    let mut x = sys.initial_state(&VecU::zeros());
    let mut rover = Rover::new(p).unwrap();
    for _ in 0..1000 {
        x += sys.a * x * 0.001;
    }
    rover.step(1.0).unwrap();
    let s = rover.state();
    for i in 0..6 {
        assert!(
            (s[i] - x[i]).abs() <= 1e-15 + 1e-12 * x[i].abs(),
            "state {i}"
        );
    }
}

/// A symmetric vehicle (l_1 = l_2, a = b) whose vertical motion is a single degree of freedom:
/// m y'' + 4 c y' + 4 k y = 4 k z + 4 c z'.
fn sdof() -> Params {
    Params {
        l_1: 0.55,
        l_2: 0.55,
        a: 0.7,
        b: 0.7,
        ..Params::default()
    }
}

/// The damped oscillator e'' + 2 zeta w e' + w^2 e = 0 from e0, v0.
fn damped(e0: f64, v0: f64, w: f64, zeta: f64, t: f64) -> f64 {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let s = zeta * w;
    (-s * t).exp() * (e0 * (wd * t).cos() + (v0 + s * e0) / wd * (wd * t).sin())
}

#[test]
fn exact_solver_matches_the_analytic_single_degree_of_freedom_oscillator() {
    // Every wheel stays on the ground (its deflection stays below its static one): the same
    // oscillator under both contact laws; the thesis's coupling takes the bilateral law.
    for (coupling, contact) in [
        (Coupling::Thesis, Contact::Bilateral),
        (Coupling::Full, Contact::Bilateral),
        (Coupling::Full, Contact::Unilateral),
    ] {
        let p = Params {
            y_0: 0.01,
            y_dot_0: -0.05,
            coupling,
            contact,
            ..sdof()
        };
        let (m, k, c) = (p.m_r, p.k_r, p.c_r);
        let w = (4.0 * k / m).sqrt();
        let zeta = 4.0 * c / (2.0 * (4.0 * k * m).sqrt());
        let mut rover = Rover::new(p).unwrap();
        let mut worst: f64 = 0.0;
        for n in 1..=200 {
            rover.step(0.01).unwrap();
            let want = damped(0.01, -0.05, w, zeta, n as f64 * 0.01);
            worst = worst.max((rover.outputs().q[0] - want).abs());
            assert!(rover.outputs().q[1].abs() < 1e-15 && rover.outputs().q[2].abs() < 1e-15);
        }
        assert!(
            worst < 1e-9 * 0.01,
            "{coupling:?} {contact:?}: worst error {worst}"
        );
    }
}

#[test]
fn an_input_step_is_the_dampers_impulse() {
    // All four wheels lifted by dz at t = 0+: the body velocity jumps by 4 c dz / m, then the
    // deflection e = y - dz rings down from e(0) = -dz. Its first overshoot (about 1.5 cm)
    // passes the wheels' static deflection (1.25 cm): linear wheels, the bilateral law, set
    // explicitly (unilateral, the rover hops there).
    let p = Params {
        contact: Contact::Bilateral,
        ..sdof()
    };
    let (m, k, c) = (p.m_r, p.k_r, p.c_r);
    let (w, zeta) = ((4.0 * k / m).sqrt(), 4.0 * c / (2.0 * (4.0 * k * m).sqrt()));
    let dz = 0.02;
    let mut rover = Rover::new(p).unwrap();
    for i in [input::Z_RL, input::Z_RR, input::Z_FL, input::Z_FR] {
        rover.set_input(i, dz);
    }
    let v0 = 4.0 * c * dz / m;
    assert!(rel(rover.outputs().qd[0], v0) < 1e-12);
    for n in 1..=100 {
        rover.step(0.02).unwrap();
        let want = dz + damped(-dz, v0, w, zeta, n as f64 * 0.02);
        assert!(
            (rover.outputs().q[0] - want).abs() < 1e-9 * dz,
            "t = {}",
            n as f64 * 0.02
        );
    }
}

#[test]
fn a_ramped_input_with_its_slope_matches_the_analytic_response() {
    // z = s t on all wheels: e = y - s t obeys m e'' + 4c e' + 4k e = -4 c s + 4 c s - m * 0 ...
    // precisely: m y'' + 4c (y' - s) + 4k (y - s t) = 0, so e = y - s t + c s / k ... solve:
    // the particular solution is y_p = s t, since 4c(s - s) + 4k(st - st) = 0: y - s t rings down
    // from e(0) = 0, e'(0) = -s.
    let p = sdof();
    let (m, k, c) = (p.m_r, p.k_r, p.c_r);
    let (w, zeta) = ((4.0 * k / m).sqrt(), 4.0 * c / (2.0 * (4.0 * k * m).sqrt()));
    let s = 0.03;
    let mut rover = Rover::new(p).unwrap();
    let mut t = 0.0;
    for n in 0..150 {
        for i in [input::Z_RL, input::Z_RR, input::Z_FL, input::Z_FR] {
            rover.set_input(i, s * t);
            rover.set_input_slope(i, s);
        }
        // Vary the step: the map is exact for any of them.
        let h = [0.004, 0.013, 0.0071][n % 3];
        rover.step(h).unwrap();
        t += h;
        let want = s * t + damped(0.0, -s, w, zeta, t);
        assert!((rover.outputs().q[0] - want).abs() < 1e-9 * s, "t = {t}");
        // Outputs after the step use the extrapolated input.
        assert!(rel(rover.inputs()[input::Z_FL], s * t) < 1e-12);
    }
}

#[test]
fn the_state_is_independent_of_the_step_size() {
    let scenario = |p: Params, h: f64| {
        let mut rover = Rover::new(p).unwrap();
        // A held wheel input and a ramped pitch moment from t = 0.
        rover.set_input(input::Z_RR, 0.01);
        rover.set_input_slope(input::M_Z, 2.0);
        let mut t = 0.0;
        let mut states = vec![];
        for t_end in [0.5, 1.0, 1.5, 2.0] {
            run_to(&mut rover, &mut t, t_end, h);
            states.push(rover.state());
            // Keep the moment ramping: re-give its value with the same slope.
            rover.set_input(input::M_Z, 2.0 * t_end);
            rover.set_input_slope(input::M_Z, 2.0);
        }
        states
    };
    for (coupling, front_mount) in [
        (Coupling::Thesis, FrontMount::Pinned),
        (Coupling::Full, FrontMount::Pinned),
        (Coupling::Full, FrontMount::Compliant),
    ] {
        let p = Params {
            coupling,
            front_mount,
            ..thesis_run()
        };
        let reference = scenario(p.clone(), 0.001);
        let peak = reference
            .iter()
            .flat_map(|s| s.iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        for h in [0.0137, 0.1, 0.5] {
            for (a, b) in scenario(p.clone(), h).iter().zip(&reference) {
                let d = (a - b).amax();
                assert!(
                    d < 1e-12 * peak,
                    "{coupling:?} {front_mount:?} h = {h}: {d:e} of {peak}"
                );
            }
        }
    }
}

#[test]
fn the_step_size_cache_keeps_recent_step_sizes() {
    let mut rover = Rover::new(thesis_run()).unwrap();
    for _ in 0..10 {
        rover.step(0.001).unwrap();
        rover.step(0.0005).unwrap();
    }
    assert_eq!(rover.exponentials(), 2);
    for h in [0.002, 0.003, 0.001] {
        rover.step(h).unwrap();
    }
    // 0.001 came back after two others: still cached (four slots).
    assert_eq!(rover.exponentials(), 4);
    // Two more evict the least recently used, 0.0005, which then costs one exponential again.
    for h in [0.004, 0.005, 0.001, 0.0005] {
        rover.step(h).unwrap();
    }
    assert_eq!(rover.exponentials(), 7);
    // A size in long use stays the most recent one: a new size evicts the oldest other size
    // (0.004), not it.
    let mut rover = Rover::new(thesis_run()).unwrap();
    for h in [0.004, 0.005, 0.0005, 0.001] {
        rover.step(h).unwrap();
    }
    for _ in 0..100 {
        rover.step(0.001).unwrap();
    }
    rover.step(0.002).unwrap();
    assert_eq!(rover.exponentials(), 5);
    for h in [0.001, 0.005, 0.0005, 0.002] {
        rover.step(h).unwrap();
    }
    assert_eq!(rover.exponentials(), 5);
    rover.step(0.004).unwrap();
    assert_eq!(rover.exponentials(), 6);
}

#[test]
fn the_compliant_mount_tends_to_the_pinned_axle_and_stays_stable() {
    let base = Params {
        coupling: Coupling::Full,
        ..thesis_run()
    };
    let run = |p: Params| {
        let mut rover = Rover::new(p).unwrap();
        rover.set_input(input::Z_FL, 0.01);
        let mut out = vec![];
        for _ in 0..200 {
            rover.step(0.01).unwrap();
            out.push(rover.state());
        }
        out
    };
    let pinned = run(base.clone());
    let peak = pinned
        .iter()
        .flat_map(|s| s.iter().take(6).map(|v| v.abs()))
        .fold(0.0, f64::max);
    let mut diffs = vec![];
    for k_2 in [1e6, 1e8, 1e10, 1e12] {
        let p = Params {
            front_mount: FrontMount::Compliant,
            k_2,
            c_2: k_2 / 1000.0,
            ..base.clone()
        };
        let d = run(p)
            .iter()
            .zip(&pinned)
            .map(|(a, b)| (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        diffs.push(d / peak);
    }
    for w in diffs.windows(2) {
        // Two decades of k_2, two decades less difference.
        let ratio = w[0] / w[1];
        assert!((50.0..200.0).contains(&ratio), "diffs {diffs:?}");
    }
    assert!(diffs[3] < 1e-7, "diffs {diffs:?}");
    eprintln!("compliant - pinned, relative to the peak: {diffs:?}");
}

#[test]
fn a_uniform_lift_ends_level_at_the_lift() {
    for coupling in [Coupling::Thesis, Coupling::Full] {
        for front_mount in [FrontMount::Pinned, FrontMount::Compliant] {
            let p = Params {
                coupling,
                front_mount,
                ..thesis_run()
            };
            let mut rover = Rover::new(p).unwrap();
            for i in [input::Z_RL, input::Z_RR, input::Z_FL, input::Z_FR] {
                rover.set_input(i, 0.05);
            }
            rover.step(30.0).unwrap();
            let o = rover.outputs();
            assert!(
                (o.q[0] - 0.05).abs() < 1e-12,
                "{coupling:?} {front_mount:?} y {}",
                o.q[0]
            );
            assert!(o.q[1].abs() < 1e-12 && o.q[2].abs() < 1e-12);
            assert!((o.y_a - 0.05).abs() < 1e-12);
            assert!(o.forces.iter().all(|f| f.abs() < 1e-8));
        }
    }
}

#[test]
fn modes_solve_the_characteristic_equation_of_the_listing() {
    // det(lambda^2 I - lambda R - D) = 0 with R, D the listing's rate and displacement
    // coefficients: independent of the first-order assembly and of the eigen solver. The
    // listing is the thesis's own model (no roll-pitch cross terms).
    let p = Params::thesis();
    let (m, c, k) = (p.m_r, p.c_r, p.k_r);
    let (a, b, l1, l2) = (p.a, p.b, p.l_1, p.l_2);
    let wh = p.m_r * p.g * p.h;
    let disp = Matrix3::new(
        -4.0 * k / m,
        (l1 - l2) * k / m,
        2.0 * (a - b) * k / m,
        (l1 - l2) * k / p.i_xx,
        -(l1 * l1 + l2 * l2) * k / p.i_xx + wh / p.i_xx,
        0.0,
        2.0 * (a - b) * k / p.i_zz,
        0.0,
        -2.0 * (a * a + b * b) * k / p.i_zz + wh / p.i_zz,
    );
    let rate = disp.zip_map(
        &Matrix3::new(c / k, c / k, c / k, c / k, c / k, 0.0, c / k, 0.0, c / k),
        |d, r| d * r,
    );
    // The wh terms are displacement-only: take them back out of the rate matrix.
    let mut rate = rate;
    rate[(1, 1)] = -(l1 * l1 + l2 * l2) * c / p.i_xx;
    rate[(2, 2)] = -2.0 * (a * a + b * b) * c / p.i_zz;
    let modal = Rover::new(p).unwrap().modal().to_owned();
    assert!(modal.f.windows(2).all(|w| w[0] < w[1]), "{modal:?}");
    for i in 0..3 {
        let w = 2.0 * std::f64::consts::PI * modal.f[i];
        let z = modal.zeta[i];
        assert!(z > 0.0 && z < 1.0);
        let lam = Complex::new(-z * w, w * (1.0 - z * z).sqrt());
        let ch = Matrix3::from_fn(|r, s| {
            let id = if r == s {
                Complex::new(1.0, 0.0)
            } else {
                Complex::new(0.0, 0.0)
            };
            id * lam * lam - lam * rate[(r, s)] - Complex::new(disp[(r, s)], 0.0)
        });
        let scale = w.powi(6);
        assert!(
            ch.determinant().norm() < 1e-10 * scale,
            "mode {i}: det {}",
            ch.determinant()
        );
    }
    // The vertical-pitch modes near the thesis's 0.2 s period (5 Hz), the roll mode lower.
    assert!(modal.f[2] > 4.0 && modal.f[2] < 7.0, "{modal:?}");
}

#[test]
fn equation_17_single_axle_frequencies() {
    // The thesis's equation (17): f = sqrt(k g / w) / 2 pi for one wheel under its static load,
    // with the large-load rate 414 lbf/ft: 4.34 cps rear (36 lb axle), 6.74 cps front (15 lb).
    let k = 414.0 * LBF / FT;
    let g = 32.174 * FT;
    let f = |axle_lbf: f64| (k * g / (axle_lbf / 2.0 * LBF)).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(rel(f(36.0), 4.34) < 0.01, "rear {}", f(36.0));
    assert!(rel(f(15.0), 6.74) < 0.01, "front {}", f(15.0));
    let _ = IN;
}

#[test]
fn outputs_from_the_shifted_state_equal_those_of_the_physical_state() {
    // Every variant, with and without input slopes: y = cx xi + (cx B1 + du) u + dd u' + y0
    // against cx x + du u + dd u' + y0 of the physical state x = xi + B1 u.
    for coupling in [Coupling::Thesis, Coupling::Full] {
        for front_mount in [FrontMount::Pinned, FrontMount::Compliant] {
            let sys = System::new(&Params {
                coupling,
                front_mount,
                ..Params::default()
            });
            let xi =
                VecX::from_fn(|i, _| 0.01 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
            let u = VecU::from_fn(|i, _| 0.003 * (i as f64 - 2.5));
            for ud in [VecU::zeros(), VecU::from_fn(|i, _| 0.02 * (i as f64 - 3.0))] {
                let ramp = ud.iter().any(|&s| s != 0.0);
                let a = sys.outputs_shifted(&xi, &u, &ud, ramp).to_vector();
                let b = sys.outputs(&sys.physical(&xi, &u), &u, &ud).to_vector();
                for k in 0..a.len() {
                    let scale = b[k].abs().max(1e-3);
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-12 * scale,
                        "{coupling:?} {front_mount:?} ramp {ramp}: output {k}: {} vs {}",
                        a[k],
                        b[k]
                    );
                }
            }
        }
    }
}

// Found by fuzzing: each parameter finite and in range, their ratio not (a subnormal inertia
// under real springs). The rover is refused, naming the inertia, under both contact laws.
#[test]
fn parameters_whose_ratios_overflow_are_refused() {
    use mars_rover::model::{Contact, Rule};
    for contact in [Contact::Bilateral, Contact::Unilateral] {
        for (name, p) in [
            (
                "I_zz",
                Params {
                    i_zz: 1.8e-322,
                    ..Params::default()
                },
            ),
            (
                "I_xx",
                Params {
                    i_xx: 1e-310,
                    ..Params::default()
                },
            ),
            (
                "m_r",
                Params {
                    m_r: 1e-310,
                    ..Params::default()
                },
            ),
        ] {
            let e = Rover::new(Params { contact, ..p }).unwrap_err();
            assert_eq!((e.name, e.rule), (name, Rule::Scale), "{contact:?}");
            assert!(e.to_string().contains("overflow"), "{e}");
        }
    }
    // The airborne compliant pair divides by c_2 alone: a subnormal c_2 overflows there only.
    let p = Params {
        front_mount: FrontMount::Compliant,
        contact: Contact::Unilateral,
        c_2: 1e-320,
        ..Params::default()
    };
    assert_eq!(Rover::new(p.clone()).unwrap_err().name, "c_2");
    assert!(Rover::new(Params {
        contact: Contact::Bilateral,
        ..p
    })
    .is_ok());
}
