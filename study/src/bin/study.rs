//! study: runs a study of FMI 2.0 co-simulation FMUs from the command line.
//!
//!     study STUDY.toml [--runs RUNS.csv] [--out METRICS.csv] [--threads N] [--series DIR]
//!                      [--quiet]
//!
//! STUDY.toml describes the system (or names an OspSystemStructure.xml), the times, the start
//! values of every run, the metrics; RUNS.csv has one run per line, each column a
//! `fmu.variable` start value (an empty cell: the study's value). The metrics of every run go to
//! METRICS.csv (default: standard output), one line per run with its status; with --series,
//! each run's decimated series goes to `DIR/run-<line>.csv`. Bad input is refused before any run,
//! each problem on a line of its own naming the file and line it came from (exit status 2).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicUsize;

use fmi_study::{results_csv, Control, Plan, Runs, Status, Study};

struct Args {
    study: PathBuf,
    runs: Option<PathBuf>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    series: Option<PathBuf>,
    quiet: bool,
}

const USAGE: &str = "usage: study STUDY.toml [--runs RUNS.csv] [--out METRICS.csv] [--threads N] [--series DIR] [--quiet]";

fn args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut study = None;
    let mut a = Args {
        study: PathBuf::new(),
        runs: None,
        out: None,
        threads: None,
        series: None,
        quiet: false,
    };
    while let Some(s) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match s.as_str() {
            "--runs" => a.runs = Some(value("--runs")?.into()),
            "--out" => a.out = Some(value("--out")?.into()),
            "--series" => a.series = Some(value("--series")?.into()),
            "--threads" => {
                let v = value("--threads")?;
                a.threads = Some(
                    v.parse()
                        .ok()
                        .filter(|&n| n > 0)
                        .ok_or(format!("--threads {v}: not a positive whole number"))?,
                )
            }
            "--quiet" => a.quiet = true,
            "-h" | "--help" => return Err(String::new()),
            o if o.starts_with('-') => return Err(format!("unknown option {o}")),
            o if study.is_none() => study = Some(PathBuf::from(o)),
            o => return Err(format!("one study file only ({o})")),
        }
    }
    a.study = study.ok_or("no study file")?;
    Ok(a)
}

fn main() -> ExitCode {
    let a = match args() {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("study: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(if e.is_empty() { 0 } else { 2 });
        }
    };
    let refused = |e: fmi_study::Problems| {
        eprintln!("study: refused before any run:");
        for p in &e.0 {
            eprintln!("  {p}");
        }
        ExitCode::from(2)
    };
    let mut study = match Study::from_toml_file(&a.study) {
        Ok(s) => s,
        Err(e) => return refused(e),
    };
    let runs = match &a.runs {
        Some(p) => match Runs::from_csv_file(p) {
            Ok(r) => r,
            Err(e) => return refused(e),
        },
        None => study.runs.take().unwrap_or_else(|| Runs {
            columns: Vec::new(),
            rows: vec![fmi_study::RunRow {
                label: "1".into(),
                ..Default::default()
            }],
        }),
    };
    if a.threads.is_some() {
        study.threads = a.threads;
    }
    let plan = match Plan::new(&study, Some(&runs)) {
        Ok(p) => p,
        Err(e) => return refused(e),
    };
    let done = AtomicUsize::new(0);
    let t = std::time::Instant::now();
    let results = plan.run(&Control {
        done: Some(&done),
        ..Default::default()
    });
    let secs = t.elapsed().as_secs_f64();
    let out: Box<dyn Write> = match &a.out {
        Some(p) => match std::fs::File::create(p) {
            Ok(f) => Box::new(std::io::BufWriter::new(f)),
            Err(e) => {
                eprintln!("study: {}: {e}", p.display());
                return ExitCode::from(1);
            }
        },
        None => Box::new(std::io::stdout().lock()),
    };
    if let Err(e) = results_csv(&plan, &runs, &results, out) {
        eprintln!("study: writing the metrics: {e}");
        return ExitCode::from(1);
    }
    if let Some(dir) = &a.series {
        if let Err(e) = write_series(&plan, &results, dir) {
            eprintln!("study: writing the series: {e}");
            return ExitCode::from(1);
        }
    }
    let bad = results.iter().filter(|r| r.status != Status::Ok).count();
    if !a.quiet {
        eprintln!(
            "study: {} runs ({} not ok) of {} steps each in {secs:.3} s on {} threads: {:.1} runs/s",
            results.len(),
            bad,
            plan.steps,
            plan.threads.min(results.len().max(1)),
            results.len() as f64 / secs
        );
        for (label, r) in plan.run_labels.iter().zip(&results) {
            if r.status != Status::Ok {
                eprintln!("  run {label}: {}: {}", r.status.name(), r.message);
                for (fmu, m) in &r.log {
                    eprintln!("    {fmu} [{}]: {}", m.category, m.text);
                }
            }
        }
    }
    ExitCode::SUCCESS
}

fn write_series(
    plan: &Plan,
    results: &[fmi_study::RunResult],
    dir: &PathBuf,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let names = &plan.series_names;
    let every = plan_every(plan);
    for (label, r) in plan.run_labels.iter().zip(results) {
        let p = dir.join(format!("run-{label}.csv"));
        let mut w = csv::Writer::from_path(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let mut header = vec!["time".to_string()];
        header.extend(names.iter().cloned());
        w.write_record(&header).map_err(|e| e.to_string())?;
        for (j, row) in r.series.chunks(names.len().max(1)).enumerate() {
            let mut rec = vec![format!("{:?}", plan.time(j * every))];
            rec.extend(row.iter().map(|x| format!("{x:?}")));
            w.write_record(&rec).map_err(|e| e.to_string())?;
        }
        w.flush().map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn plan_every(plan: &Plan) -> usize {
    plan.series_every()
}
