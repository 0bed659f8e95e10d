//! study-bench: the runner's throughput on the README's bump study.
//!
//!     cargo run --release -p fmi_study --bin study-bench -- [--runs N] [--threads 1,2]
//!         [--stop SECONDS] [--grid N] [--fmu-dir DIR]
//!
//! Terrain.fmu -> MarsRover.fmu as system/OspSystemStructure.xml connects them (a 2 cm bump at
//! 1.2 m/s, Mars gravity g = 3.72076), contact = 2 (unilateral), coupling = 2 (full), 3 s at
//! 1 ms, over a 100 x 100 grid of k_f (2000..8000 N/m) by c_f (10..120 N s/m); metrics: peak
//! |y''|, least front-left load, time with a wheel in the air (--grid N: an N x N grid over the
//! same ranges). --runs N takes the first N points of the grid (all of it by default); the study runs once per thread count and the runs/s of
//! each are printed (wall clock, and per second of the process's CPU time, which other loads
//! of a shared machine disturb less), with a check that the metrics are the same bits on every
//! thread count.

use std::path::PathBuf;
use std::time::Instant;

use fmi_study::{Control, Plan, RunRow, Runs, Status, Study, Value, VarRef};

fn main() {
    let mut runs = usize::MAX;
    let mut threads = vec![1usize, 2];
    let mut stop = 3.0f64;
    let mut n = 100usize;
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut fmu_dir = repo.join("target/fmu");
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let v = it.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--runs" => runs = v.parse().expect("--runs N"),
            "--threads" => {
                threads = v
                    .split(',')
                    .map(|t| t.parse().expect("--threads 1,2"))
                    .collect()
            }
            "--stop" => stop = v.parse().expect("--stop SECONDS"),
            "--grid" => n = v.parse().expect("--grid N"),
            "--fmu-dir" => fmu_dir = v.into(),
            _ => panic!("unknown option {a}"),
        }
    }
    let toml = format!(
        r#"system = "{system}"
stop_time = {stop:?}

[[fmu]]
name = "terrain"
path = "{dir}/Terrain.fmu"

[[fmu]]
name = "rover"
path = "{dir}/MarsRover.fmu"

[start]
"rover.contact" = 2
"rover.coupling" = 2

[[metric]]
name = "peak_y_ddot"
variable = "rover.y_ddot"
kind = "max_abs"

[[metric]]
name = "least_N_fl"
variable = "rover.N_fl"
kind = "min"

[[metric]]
name = "air_time"
variable = "rover.lift_off"
kind = "time_true"
"#,
        system = repo.join("system/OspSystemStructure.xml").display(),
        dir = fmu_dir.display()
    );
    let study =
        Study::from_toml(&toml, &repo.join("bench-study.toml")).unwrap_or_else(|e| panic!("{e}"));
    let column = |name: &str| (VarRef::parse(name).unwrap(), fmi_study::Origin::of("grid"));
    let mut table = Runs {
        columns: vec![column("rover.k_f"), column("rover.c_f")],
        rows: Vec::new(),
    };
    'grid: for i in 0..n {
        for j in 0..n {
            if table.rows.len() == runs {
                break 'grid;
            }
            let k = 2000.0 + 6000.0 * i as f64 / (n - 1) as f64;
            let c = 10.0 + 110.0 * j as f64 / (n - 1) as f64;
            table.rows.push(RunRow {
                label: format!("{}", table.rows.len() + 1),
                origin: fmi_study::Origin::of("grid"),
                cells: vec![Some(Value::Real(k)), Some(Value::Real(c))],
            });
        }
    }
    let plan = Plan::new(&study, Some(&table)).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "bump study: {} runs of {} steps ({stop} s at {} s), Terrain -> MarsRover, contact 2, coupling 2",
        plan.runs(),
        plan.steps,
        plan.step
    );
    let mut first: Option<Vec<u64>> = None;
    let mut base = None;
    for &t in &threads {
        let cpu0 = cpu_seconds();
        let t0 = Instant::now();
        let res = plan.run(&Control {
            threads: Some(t),
            ..Default::default()
        });
        let secs = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let bad = res.iter().filter(|r| r.status != Status::Ok).count();
        assert_eq!(bad, 0, "{bad} runs not ok");
        let bits: Vec<u64> = res
            .iter()
            .flat_map(|r| r.metrics.iter().map(|x| x.to_bits()))
            .collect();
        match &first {
            None => first = Some(bits),
            Some(b) => assert!(*b == bits, "the metrics differ between thread counts"),
        }
        let rate = res.len() as f64 / secs;
        let speedup = base.map_or(String::new(), |b: f64| {
            format!(", {:.2}x the first", rate / b)
        });
        base.get_or_insert(rate);
        println!(
            "  {t} thread(s): {secs:.3} s, {rate:.1} runs/s{speedup}; {cpu:.2} CPU s: {:.1} runs per CPU second, {:.2} us of CPU per step of the system",
            res.len() as f64 / cpu,
            1e6 * cpu / (res.len() * plan.steps) as f64
        );
    }
    println!("  the metrics are the same bits on every thread count");
}

/// The process's user and system time (every thread's, those that ended too), from
/// /proc/self/stat, in seconds (its clock ticks are USER_HZ = 100 on Linux).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name (which may hold spaces) in parentheses.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // utime and stime are the 14th and 15th fields of the line, the 12th and 13th after ')'.
    (ticks(11) + ticks(12)) / 100.0
}
