//! Runs the ride model (no FMI layer) for a scenario given as name=value arguments and prints
//! the outputs at every communication point as CSV. Used by the Python tests to compare the
//! model with an independent scipy solution.
//!
//! ```text
//! simulate coupling=thesis contact=bilateral y_0=0.0125 h=0.0137 t_end=2 z_rr=step:0.5:0.01 z_fl=sined:0.005:3
//! ```
//! Inputs: `const:V`, `step:T0:V`, `ramp:SLOPE` (with its slope), `sine:AMP:HZ` (sampled and
//! held), `sined:AMP:HZ` (sampled with its slope).

use mars_rover::model::{Contact, Coupling, FrontMount, Params, Rover, Solver, VecU, NU};
use std::f64::consts::PI;

const INPUTS: [&str; NU] = ["z_rl", "z_rr", "z_fl", "z_fr", "F_y", "M_x", "M_z"];

#[derive(Clone, Copy)]
enum Signal {
    Zero,
    Const(f64),
    Step(f64, f64),
    Ramp(f64),
    Sine(f64, f64, bool),
}

impl Signal {
    fn parse(s: &str) -> Result<Signal, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let num = |i: usize| -> Result<f64, String> {
            parts
                .get(i)
                .ok_or(format!("{s}: missing field"))?
                .parse()
                .map_err(|e| format!("{s}: {e}"))
        };
        Ok(match parts[0] {
            "const" => Signal::Const(num(1)?),
            "step" => Signal::Step(num(1)?, num(2)?),
            "ramp" => Signal::Ramp(num(1)?),
            "sine" => Signal::Sine(num(1)?, num(2)?, false),
            "sined" => Signal::Sine(num(1)?, num(2)?, true),
            other => return Err(format!("unknown input kind {other}")),
        })
    }

    /// Value at t, and the slope to hand to the model (None: held).
    fn at(self, t: f64) -> (f64, Option<f64>) {
        match self {
            Signal::Zero => (0.0, None),
            Signal::Const(v) => (v, None),
            // Within a rounding error of t0 the step has happened.
            Signal::Step(t0, v) => (if t >= t0 - 1e-9 { v } else { 0.0 }, None),
            Signal::Ramp(s) => (s * t, Some(s)),
            Signal::Sine(a, f, d) => {
                let w = 2.0 * PI * f;
                (a * (w * t).sin(), d.then(|| a * w * (w * t).cos()))
            }
        }
    }
}

const USAGE: &str = "\
Usage: simulate [NAME=VALUE ...]

Runs the ride model (the Rust library, no FMI layer) and prints the outputs at every
communication point as CSV on stdout.

  PARAMETER=X      a Real parameter of the FMU by its name (m_r, k_r, y_0, ...; not the
                   c.g. height h: here h is the step)
  coupling=thesis|full, contact=bilateral|unilateral, front_mount=pinned|compliant,
  solver=exact|euler (the defaults are full and unilateral; the thesis's model is
  coupling=thesis contact=bilateral)
  h=H              communication step, s (0.001)
  t_end=T          stop time, s (2)
  INPUT=SIGNAL     z_rl, z_rr, z_fl, z_fr, F_y, M_x, M_z, with SIGNAL one of
                   const:V, step:T0:V, ramp:SLOPE (with its slope),
                   sine:AMP:HZ (sampled and held), sined:AMP:HZ (sampled with its slope)

Example: simulate coupling=thesis contact=bilateral y_0=0.0125 h=0.0137 t_end=2 z_rr=step:0.5:0.01

Options:
  -h, --help       print this help
";

fn main() {
    if std::env::args().any(|a| a == "-h" || a == "--help") {
        print!("{USAGE}");
        return;
    }
    if let Err(e) = run() {
        eprintln!("simulate: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let mut p = Params::default();
    let (mut t_end, mut h) = (2.0, 0.001);
    let mut signals = [Signal::Zero; NU];
    for arg in std::env::args().skip(1) {
        let (name, value) = arg
            .split_once('=')
            .ok_or(format!("{arg}: expected name=value"))?;
        if let Some(i) = INPUTS.iter().position(|n| *n == name) {
            signals[i] = Signal::parse(value)?;
            continue;
        }
        let x = || value.parse::<f64>().map_err(|e| format!("{name}: {e}"));
        match name {
            "coupling" => {
                p.coupling = match value {
                    "thesis" => Coupling::Thesis,
                    "full" => Coupling::Full,
                    _ => return Err(format!("coupling: {value}")),
                }
            }
            "contact" => {
                p.contact = match value {
                    "bilateral" => Contact::Bilateral,
                    "unilateral" => Contact::Unilateral,
                    _ => return Err(format!("contact: {value}")),
                }
            }
            "front_mount" => {
                p.front_mount = match value {
                    "pinned" => FrontMount::Pinned,
                    "compliant" => FrontMount::Compliant,
                    _ => return Err(format!("front_mount: {value}")),
                }
            }
            "solver" => {
                p.solver = match value {
                    "exact" => Solver::Exact,
                    "euler" => Solver::Euler,
                    _ => return Err(format!("solver: {value}")),
                }
            }
            "t_end" => t_end = x()?,
            "h" => h = x()?,
            _ => *param_mut(&mut p, name).ok_or(format!("unknown name {name}"))? = x()?,
        }
    }
    let mut u0 = VecU::zeros();
    for (i, s) in signals.iter().enumerate() {
        u0[i] = s.at(0.0).0;
    }
    let mut rover = Rover::with_inputs(p, u0).map_err(|e| e.to_string())?;
    println!(
        "t,y,y_dot,y_ddot,theta_x,theta_x_dot,theta_x_ddot,theta_z,theta_z_dot,theta_z_ddot,y_a,\
         F_rl,F_rr,F_fl,F_fr,N_rl,N_rr,N_fl,N_fr"
    );
    let mut k = 0u64;
    let mut t = 0.0;
    loop {
        for (i, s) in signals.iter().enumerate() {
            let (v, slope) = s.at(t);
            rover.set_input(i, v);
            if let Some(d) = slope {
                rover.set_input_slope(i, d);
            }
        }
        let o = rover.outputs();
        let mut row = vec![t];
        for i in 0..3 {
            row.extend([o.q[i], o.qd[i], o.qdd[i]]);
        }
        row.push(o.y_a);
        row.extend(o.forces);
        row.extend(o.loads);
        let line: Vec<String> = row.iter().map(|v| format!("{v:.16e}")).collect();
        println!("{}", line.join(","));
        if t >= t_end - 1e-12 * t_end.max(1.0) {
            break;
        }
        // Communication points on the grid k h; the last step is shortened to land on t_end.
        let next = ((k + 1) as f64 * h).min(t_end);
        let next = if t_end - next < 1e-12 * t_end.max(1.0) {
            t_end
        } else {
            next
        };
        rover.step(next - t).map_err(|e| e.to_string())?;
        k += 1;
        t = next;
    }
    Ok(())
}

fn param_mut<'a>(p: &'a mut Params, name: &str) -> Option<&'a mut f64> {
    Some(match name {
        "m_r" => &mut p.m_r,
        "I_xx" => &mut p.i_xx,
        "I_zz" => &mut p.i_zz,
        "a" => &mut p.a,
        "b" => &mut p.b,
        "l_1" => &mut p.l_1,
        "l_2" => &mut p.l_2,
        "h" => &mut p.h,
        "g" => &mut p.g,
        "k_r" => &mut p.k_r,
        "k_f" => &mut p.k_f,
        "c_r" => &mut p.c_r,
        "c_f" => &mut p.c_f,
        "k_2" => &mut p.k_2,
        "c_2" => &mut p.c_2,
        "solver_step" => &mut p.solver_step,
        "y_0" => &mut p.y_0,
        "theta_x_0" => &mut p.theta_x_0,
        "theta_z_0" => &mut p.theta_z_0,
        "y_dot_0" => &mut p.y_dot_0,
        "theta_x_dot_0" => &mut p.theta_x_dot_0,
        "theta_z_dot_0" => &mut p.theta_z_dot_0,
        _ => return None,
    })
}
