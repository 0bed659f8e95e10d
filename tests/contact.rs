//! Unilateral wheel contact against closed-form flight, and the properties the law promises:
//! loads never below zero, a support off the ground carries nothing, free fall while every
//! support is off, switch times located exactly, and answers independent of the step size.

use mars_rover::model::units::G_MARS;
use mars_rover::model::{input, support, Contact, Coupling, FrontMount, Params, Rover, Solver};

fn unilateral(p: Params) -> Params {
    Params {
        contact: Contact::Unilateral,
        ..p
    }
}

/// A deterministic pseudo-random sequence in [0, 1) (xorshift), so the tests need no crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every support's static compression W_s / k_s.
fn static_compressions(p: &Params) -> [f64; 3] {
    let w = p.static_loads();
    [w[0] / p.k_r, w[1] / p.k_r, (w[2] + w[3]) / (2.0 * p.k_f)]
}

#[test]
fn a_dropped_rover_falls_freely_and_touches_down_when_the_closed_form_says() {
    // Dropped level from 5 cm above equilibrium: every support is off, y = y_0 - g t^2 / 2 until
    // the wheel with the largest static compression (the rear-right one) reaches the ground.
    let p = unilateral(Params {
        y_0: 0.05,
        ..Params::default()
    });
    let comp = static_compressions(&p);
    assert!(comp[1] > comp[0] && comp[0] > comp[2]);
    let t_touch = (2.0 * (p.y_0 - comp[1]) / p.g).sqrt();
    let mut r = Rover::new(p.clone()).unwrap();
    assert_eq!(r.contact_mask(), 0);
    // A grid of 1 ms steps, then the exact remainder to 1e-10 s short of the touchdown.
    let n = (t_touch / 0.001).floor() as usize;
    for _ in 0..n {
        r.step(0.001).unwrap();
    }
    let t = n as f64 * 0.001;
    let o = r.outputs();
    assert!((o.q[0] - (p.y_0 - 0.5 * p.g * t * t)).abs() < 1e-12);
    assert!((o.qd[0] + p.g * t).abs() < 1e-12);
    assert!((o.qdd[0] + p.g).abs() < 1e-12, "free fall: {}", o.qdd[0]);
    assert_eq!(o.q[1], 0.0);
    assert_eq!(o.loads, [0.0; 4]);
    assert!(o.lift_off && o.contact == [false; 3]);
    let mut before = r.clone();
    before.step(t_touch - t - 1e-10).unwrap();
    assert_eq!(before.contact_mask(), 0, "touched down too early");
    let mut after = r.clone();
    after.step(t_touch - t + 1e-10).unwrap();
    assert_eq!(after.contact_mask(), support::RR, "not down 1e-10 s after");
    // The impact: the damper's force jumps to c p' at once.
    let o = after.outputs();
    let v = p.g * t_touch;
    assert!(
        (o.loads[1] - p.c_r * v).abs() < 1e-6 * p.c_r * v,
        "{}",
        o.loads[1]
    );
    // Across the touchdown in one step the answer is the same as stepping to it.
    let mut across = r.clone();
    across.step(0.002).unwrap();
    let mut split = r.clone();
    split.step(t_touch - t).unwrap();
    split.step(t + 0.002 - t_touch).unwrap();
    let (a, b) = (across.state(), split.state());
    assert!((a - b).amax() < 1e-12, "{:e}", (a - b).amax());
}

/// A held road under every wheel, sampled every 10 ms: pushing and pulling jumps, some while a
/// wheel is in the air. Runs to 2 s with steps from `steps` and returns the states at the 10 ms
/// points.
fn sampled_road(
    p: &Params,
    ramps: bool,
    steps: &mut dyn FnMut() -> f64,
) -> (Vec<nalgebra::SVector<f64, 7>>, usize) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let road: Vec<[f64; 4]> = (0..200)
        .map(|_| std::array::from_fn(|_| 0.03 * (rng.next() - 0.5)))
        .collect();
    // With ramps: a first-order hold with a slope of its own at every point.
    let slopes: Vec<[f64; 4]> = (0..200)
        .map(|_| std::array::from_fn(|_| if ramps { 0.6 * (rng.next() - 0.5) } else { 0.0 }))
        .collect();
    let mut r = Rover::new(p.clone()).unwrap();
    let mut out = Vec::new();
    let mut airborne = 0;
    for (z, dz) in road.iter().zip(&slopes) {
        for (w, i) in [input::Z_RL, input::Z_RR, input::Z_FL, input::Z_FR]
            .iter()
            .enumerate()
        {
            r.set_input(*i, z[w]);
            if ramps {
                r.set_input_slope(*i, dz[w]);
            }
        }
        // Steps that land exactly on the next 10 ms point.
        let mut left = 0.01;
        while left > 0.0 {
            let h = steps().min(left);
            let h = if left - h < 1e-12 { left } else { h };
            r.step(h).unwrap();
            airborne += (r.contact_mask() != support::ALL) as usize;
            left -= h;
            if left < 1e-12 {
                left = 0.0;
            }
        }
        out.push(r.state());
    }
    (out, airborne)
}

#[test]
fn the_answer_does_not_depend_on_the_communication_step() {
    for p in [
        unilateral(Params {
            g: G_MARS,
            ..Params::default()
        }),
        unilateral(Params {
            coupling: Coupling::Full,
            front_mount: FrontMount::Compliant,
            ..Params::default()
        }),
    ] {
        for ramps in [false, true] {
            let (fine, airborne) = sampled_road(&p, ramps, &mut || 0.001);
            // Wheels in the air at a good part of the 1 ms points.
            assert!(airborne > 200, "{airborne}");
            let (coarse, _) = sampled_road(&p, ramps, &mut || 0.01);
            let mut rng = Rng(12345);
            let (random, _) = sampled_road(&p, ramps, &mut || 0.0001 + 0.006 * rng.next());
            let peak = fine.iter().map(|x| x.amax()).fold(0.0, f64::max);
            let worst = fine
                .iter()
                .zip(&coarse)
                .map(|(a, b)| (a - b).amax())
                .fold(0.0, f64::max);
            println!(
            "ramps {ramps}: airborne at {airborne} of 2000 points, peak {peak:.4e}, 1 ms vs 10 ms {worst:.2e}"
        );
            for (k, ((a, b), c)) in fine.iter().zip(&coarse).zip(&random).enumerate() {
                assert!(
                    (a - b).amax() < 1e-9 * peak,
                    "10 ms at {k}: {:e}",
                    (a - b).amax()
                );
                assert!(
                    (a - c).amax() < 1e-9 * peak,
                    "random at {k}: {:e}",
                    (a - c).amax()
                );
            }
        }
    }
}

#[test]
fn loads_never_pull_and_a_support_off_the_ground_carries_nothing() {
    let p = unilateral(Params {
        g: G_MARS,
        ..Params::default()
    });
    let mut rng = Rng(7);
    let mut r = Rover::new(p.clone()).unwrap();
    let (mut off, mut flights) = (0usize, 0usize);
    for k in 0..2000 {
        // A rough road with slopes: first-order hold between 1 ms points.
        if k % 10 == 0 {
            for i in 0..4 {
                r.set_input(i, 0.02 * (rng.next() - 0.5));
            }
        }
        for i in 0..4 {
            r.set_input_slope(i, 2.0 * (rng.next() - 0.5));
        }
        r.step(0.001).unwrap();
        let o = r.outputs();
        let stat = p.static_loads();
        for w in 0..4 {
            assert!(o.loads[w] >= 0.0, "load {w} = {} at step {k}", o.loads[w]);
            let s = [0, 1, 2, 2][w];
            if !o.contact[s] {
                assert_eq!(o.loads[w], 0.0);
                assert!((o.forces[w] + stat[w]).abs() < 1e-12 * stat[w].max(1.0));
                off += 1;
            }
        }
        if o.contact == [false; 3] {
            flights += 1;
            assert!((o.qdd[0] + p.g).abs() < 1e-12, "y'' = {}", o.qdd[0]);
        }
    }
    assert!(off > 100, "the road lifted no wheel ({off})");
    println!("wheel-steps off the ground {off}, all off {flights}");
}

#[test]
fn bilateral_and_unilateral_agree_while_every_wheel_stays_down() {
    // A small held step on Earth: no support leaves the ground, the laws are the same linear
    // system (the unilateral one integrates it by the same exact map).
    for solver in [Solver::Exact, Solver::Euler] {
        let p = Params {
            solver,
            ..Params::default()
        };
        let mut a = Rover::new(p.clone()).unwrap();
        let mut b = Rover::new(unilateral(p)).unwrap();
        a.set_input(input::Z_FL, 0.002);
        b.set_input(input::Z_FL, 0.002);
        for _ in 0..500 {
            a.step(0.001).unwrap();
            b.step(0.001).unwrap();
            assert_eq!(b.contact_mask(), support::ALL);
            let (x, y) = (a.state(), b.state());
            assert!((x - y).amax() < 1e-13, "{:e}", (x - y).amax());
        }
    }
}

#[test]
fn a_pulling_jump_passes_no_impulse_and_a_pushing_one_only_its_compressed_part() {
    let p = unilateral(Params::default());
    let comp = static_compressions(&p);
    // A 5 cm hole under the rear-left wheel: deeper than its compression, the wheel leaves the
    // ground at once with no impulse, so the body's rates stay zero.
    let mut r = Rover::new(p.clone()).unwrap();
    r.set_input(input::Z_RL, -0.05);
    assert_eq!(r.state().rows(3, 3).amax(), 0.0);
    assert_eq!(r.contact_mask(), support::ALL & !support::RL);
    // A wheel in the air (a 5 cm hole) that a 6 cm rise puts back on the ground: only the part
    // of the rise made in contact is passed on, c (dz - gap) with gap the height above ground.
    let mut q = r.clone();
    q.step(0.001).unwrap();
    let x0 = q.state();
    let mut bil = Rover::new(Params::default()).unwrap();
    let gap = -(comp[0] - (x0[0] + p.l_2 * x0[1] - p.a * x0[2] + 0.05));
    assert!(gap > 0.0);
    q.set_input(input::Z_RL, 0.01);
    let dv = q.state() - x0;
    bil.set_input(input::Z_RL, 0.06 - gap);
    let dv_lin = bil.state() - Rover::new(Params::default()).unwrap().state();
    assert!((dv - dv_lin).amax() < 1e-12, "{:e}", (dv - dv_lin).amax());
}

#[test]
fn the_thesis_release_starts_with_the_front_wheels_in_the_air() {
    let p = unilateral(Params {
        y_0: 0.0124968,
        theta_x_0: 0.016,
        theta_z_0: 0.0293,
        ..Params::default()
    });
    let r = Rover::new(p).unwrap();
    assert_eq!(r.contact_mask() & support::F, 0);
    let o = r.outputs();
    assert_eq!((o.loads[2], o.loads[3]), (0.0, 0.0));
}

#[test]
fn euler_applies_the_law_at_every_internal_step() {
    // Dropped from 5 cm with every support off: DYNAMO's forward Euler of free fall,
    // y_n = y_0 - g dt^2 n (n - 1) / 2, v_n = -g dt n, exactly what the recursion gives, until a
    // wheel's compression turns positive at the start of an internal step.
    let p = unilateral(Params {
        y_0: 0.05,
        solver: Solver::Euler,
        ..Params::default()
    });
    let dt = p.solver_step;
    let mut r = Rover::new(p.clone()).unwrap();
    let (mut y, mut v) = (p.y_0, 0.0);
    for n in 1..=60 {
        r.step(dt).unwrap();
        // The independent recursion: every level from the rates of the previous instant.
        let y_next = y + dt * v;
        v -= p.g * dt;
        y = y_next;
        let o = r.outputs();
        assert!((o.q[0] - y).abs() < 1e-15, "step {n}: {} vs {y}", o.q[0]);
        assert!((o.qd[0] - v).abs() < 1e-15, "step {n}");
        let nf = n as f64;
        assert!((y - (p.y_0 - p.g * dt * dt * nf * (nf - 1.0) / 2.0)).abs() < 1e-14);
    }
    assert_eq!(r.contact_mask(), 0);
    // Later the wheels land and the rover comes to rest on them, never pulling.
    for _ in 0..3000 {
        r.step(dt).unwrap();
        assert!(r.outputs().loads.iter().all(|&l| l >= 0.0));
    }
    assert_eq!(r.contact_mask(), support::ALL);
}

#[test]
fn output_rates_are_those_of_the_present_contact_state() {
    // The rear-left wheel in a hole (off the ground), the others down, ground ramps under the
    // front: the output rates against Richardson-extrapolated forward differences of the
    // outputs along the exact motion.
    let p = unilateral(Params::default());
    let mut r = Rover::new(p).unwrap();
    r.set_input(input::Z_RL, -0.05);
    for _ in 0..30 {
        r.step(0.001).unwrap();
    }
    r.set_input_slope(input::Z_FL, 0.05);
    r.set_input_slope(input::Z_FR, 0.02);
    assert_eq!(r.contact_mask(), support::ALL & !support::RL);
    let rates = r.output_rates();
    let y0 = r.outputs().to_vector();
    let diff = |d: f64| {
        let mut q = r.clone();
        q.step(d).unwrap();
        (q.outputs().to_vector() - y0) / d
    };
    let (d1, d2) = (diff(1e-5), diff(5e-6));
    let fd = 2.0 * d2 - d1;
    for i in 0..rates.len() {
        let scale = rates[i].abs().max(fd[i].abs()).max(1e-3);
        assert!(
            (rates[i] - fd[i]).abs() < 1e-5 * scale,
            "row {i}: {} vs {}",
            rates[i],
            fd[i]
        );
    }
}

#[test]
fn one_long_step_through_many_bounces_is_the_fine_run() {
    // Dropped on Mars from 5 cm: the supports leave and meet the ground several times in the
    // first second (genuine bounces, far apart). One step of 1 s must locate every one of them
    // as 1000 steps of 1 ms do; crossings of one function spread over the step are no slide.
    let p = unilateral(Params {
        g: G_MARS,
        y_0: 0.05,
        ..Params::default()
    });
    let mut fine = Rover::new(p.clone()).unwrap();
    for _ in 0..1000 {
        fine.step(0.001).unwrap();
    }
    let mut long = Rover::new(p).unwrap();
    long.step(1.0).unwrap();
    assert!(long.switches() >= 10, "{} switches", long.switches());
    let (a, b) = (fine.state(), long.state());
    let peak = 0.05;
    println!(
        "1 s step: {} switches, |x(1 s) - fine| = {:.2e}",
        long.switches(),
        (a - b).amax()
    );
    assert!((a - b).amax() < 1e-9 * peak, "{:e}", (a - b).amax());
    assert_eq!(fine.contact_mask(), long.contact_mask());
}

#[test]
fn a_step_beyond_the_piece_limit_is_refused_at_once_and_changes_nothing() {
    // Found by fuzzing (an fmi3DoStep of a huge h under unilateral contact searched its
    // 2 ms pieces for minutes). A step may take at most MAX_PIECES pieces: 200 s. Beyond that
    // it is refused before any work, the rover unchanged; up to it, it is the fine run.
    use mars_rover::model::{StepError, MAX_PIECES};
    let p = unilateral(Params {
        g: G_MARS,
        y_0: 0.05,
        ..Params::default()
    });
    let mut r = Rover::new(p.clone()).unwrap();
    r.step(0.013).unwrap();
    let before = r.dynamic_state();
    for h in [200.5, 1e6, 1e300] {
        match r.step(h) {
            Err(StepError::TooManyPieces(n)) => assert!(n > MAX_PIECES, "{n}"),
            other => panic!("h = {h}: {other:?}"),
        }
        assert_eq!(r.dynamic_state(), before, "h = {h}");
    }
    let msg = StepError::TooManyPieces(5e302).to_string();
    assert!(msg.contains("at most 200 s"), "{msg}");
    // The longest allowed step is taken, and it is the run of 1 s steps to 1e-9 of the drop.
    let mut long = r.clone();
    long.step(200.0).unwrap();
    for _ in 0..200 {
        r.step(1.0).unwrap();
    }
    let err = (long.state() - r.state()).amax();
    assert!(err < 1e-9 * 0.05, "{err:e}");
}

#[test]
fn in_flight_the_body_falls_at_g_and_turns_at_constant_rates() {
    // Thrown up 20 cm above equilibrium, tilted and turning: with every support off no
    // reaction acts, so y = y_0 + v t - g t^2 / 2 and each angle is theta_0 + omega t until the
    // first wheel lands (the reaction moments m_r g h theta of the supports vanish with them;
    // kept, they would make the tilt grow like cosh(sqrt(m_r g h / I) t)).
    for g in [G_MARS, Params::default().g] {
        for solver in [Solver::Exact, Solver::Euler] {
            let p = Params {
                g,
                solver,
                y_0: 0.2,
                y_dot_0: 0.3,
                theta_x_0: 0.01,
                theta_z_0: -0.02,
                theta_x_dot_0: 0.05,
                theta_z_dot_0: -0.04,
                ..Params::default()
            };
            let mut r = Rover::new(p.clone()).unwrap();
            assert_eq!(r.contact_mask(), 0);
            let mut t = 0.0;
            for _ in 0..150 {
                r.step(0.001).unwrap();
                t += 0.001;
                if r.contact_mask() != 0 {
                    break;
                }
                let o = r.outputs();
                // (Forward euler at dt sums the rates of the instants before: g t (t - dt) / 2.)
                let lag = if solver == Solver::Euler {
                    p.solver_step
                } else {
                    0.0
                };
                let y = p.y_0 + p.y_dot_0 * t - 0.5 * g * t * (t - lag);
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * (1.0 + b.abs());
                assert!(close(o.q[0], y), "{solver:?} t = {t}: y {} vs {y}", o.q[0]);
                assert!(close(o.qd[0], p.y_dot_0 - g * t), "{solver:?} t = {t}");
                assert!(close(o.qdd[0], -g), "{solver:?} t = {t}: {}", o.qdd[0]);
                assert!(
                    close(o.q[1], p.theta_x_0 + p.theta_x_dot_0 * t),
                    "{solver:?} t = {t}"
                );
                assert!(
                    close(o.q[2], p.theta_z_0 + p.theta_z_dot_0 * t),
                    "{solver:?} t = {t}"
                );
                assert!(close(o.qd[1], p.theta_x_dot_0) && close(o.qd[2], p.theta_z_dot_0));
                assert!(
                    o.qdd[1].abs() < 1e-12 && o.qdd[2].abs() < 1e-12,
                    "{:?}",
                    o.qdd
                );
                assert_eq!(o.loads, [0.0; 4]);
            }
            assert!(t > 0.1, "{solver:?}: landed at {t}");
        }
    }
}
