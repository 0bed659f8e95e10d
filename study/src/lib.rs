//! fmi_study: many runs of a system of FMI 2.0 co-simulation FMUs, in parallel, at the speed
//! of the FMUs.
//!
//! An FMI importer over libloading (it serves any FMI 2.0 co-simulation FMU), in four layers:
//!
//! 1. the study description ([`Study`], [`Runs`]): the FMUs, their connections, the
//!    communication step and stop time, start values common to every run, tables for inputs
//!    no connection drives, the metrics, and the runs (start values by `fmu.variable` name for
//!    any FMU), read from a TOML study file, an OSP system structure and a CSV of runs, or
//!    filled in by a program;
//! 2. the [`Plan`]: the study checked against each FMU's modelDescription.xml before any run
//!    (names, causality, types, ranges, connections, FMI version and kind), every problem
//!    named with the file and line it came from;
//! 3. the workers ([`Plan::run`]): threads each with one instance of each FMU, reused from run
//!    to run through fmi2Reset, with buffers made once (no allocation per step);
//! 4. the reducers: metrics (max, min, max |.|, RMS, mean, final value, time with a Boolean
//!    true or false) folded at each communication point, and decimated time series on request.
//!
//! # The calls of a run
//!
//! The FMUs are called in the study's order (a system file's simulators first, then the
//! study's `[[fmu]]` entries). With t_k = t_0 + k h (computed so, never accumulated) and n
//! steps to t_n, a run makes exactly these calls, so that any master making the same calls in
//! the same order gets the same numbers, bit for bit, whatever the number of threads:
//!
//! 1. for each FMU: fmi2Instantiate on the worker's first run (co-simulation, not visible,
//!    loggingOn = the study's `debug_logging`), else fmi2Reset; fmi2SetupExperiment(no
//!    tolerance, t_0, stop time t_n); its start values, the study's with the run's in their
//!    place: one fmi2SetReal, fmi2SetInteger, fmi2SetBoolean, fmi2SetString each (a kind with
//!    no value is skipped), in increasing value reference; fmi2EnterInitializationMode;
//! 2. the exchange at t_0 (below), in initialization mode;
//! 3. for each FMU: fmi2ExitInitializationMode;
//! 4. the observation at t_0 (below);
//! 5. for k = 1..n: for each FMU fmi2DoStep(t_{k-1}, h, noSetFMUStatePriorToCurrentPoint =
//!    true); the exchange at t_k; the observation at t_k;
//! 6. for each FMU: fmi2Terminate.
//!
//! The exchange at t: for each FMU, one fmi2GetReal (fmi2GetInteger, fmi2GetBoolean) of the
//! outputs that feed connections, in the order of their first connection; then for each FMU,
//! one fmi2SetReal of its connected Real inputs (in connection order) followed by its table
//! inputs at t (in table order), one fmi2SetInteger and one fmi2SetBoolean of its connected
//! inputs of those kinds. The observation at t_k: for each FMU, one fmi2GetReal (Integer,
//! Boolean) of the variables the metrics and series read, in the order they are first named
//! (metrics, then series); the metrics fold the values. Calls with nothing to pass are not
//! made.
//!
//! A table input at t: before the first point the first value, after the last the last,
//! between points t_i <= t < t_{i+1} the value v_i (hold) or v_i + (v_{i+1} - v_i) ((t - t_i) /
//! (t_{i+1} - t_i)) (linear).
//!
//! The metrics over the n + 1 points t_0..t_n: max, min and max_abs (NaN once a NaN is seen),
//! rms = sqrt(s2 / (n + 1)) and mean = s / (n + 1) with s and s2 summed in order from 0.0, final
//! = the value at t_n; time_true (time_false) = h times the number of the points t_1..t_n at
//! which the Boolean is true (false). Integer and Boolean outputs are read as numbers (true =
//! 1).
//!
//! A call returning fmi2Discard, fmi2Error or fmi2Fatal ends the run as refused, with the
//! FMUs' messages; the instance is freed (after fmi2Fatal, left alone) and the next run makes
//! a new one. A run past the study's time limit (checked every 64 communication points) is
//! stopped and reported; the other runs go on.

pub mod fmi;
pub mod md;
pub mod plan;
pub mod run;
pub mod study;
mod xml;

pub use fmi::LogMessage;
pub use md::{ModelDescription, VarType, Variable};
pub use plan::Plan;
pub use run::{Control, RunResult, Status};
pub use study::{
    Assignment, Connection, FmuSpec, InputTable, Interpolation, Metric, MetricKind, Origin,
    Problems, RunRow, Runs, Series, Study, Value, VarRef,
};

/// The metrics (and a status column) of every run as CSV: `run` (the run's label: the line of
/// the CSV of runs), the run columns as given, `status`, each metric (shortest text that reads
/// back to the same f64), and `message`.
pub fn results_csv(
    plan: &Plan,
    runs: &Runs,
    results: &[RunResult],
    out: impl std::io::Write,
) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec!["run".to_string()];
    header.extend(plan.column_names());
    header.push("status".into());
    header.extend(plan.metric_names.iter().cloned());
    header.push("message".into());
    w.write_record(&header).map_err(|e| e.to_string())?;
    for (i, res) in results.iter().enumerate() {
        let mut rec = vec![plan.run_labels.get(i).cloned().unwrap_or_default()];
        let row = runs.rows.get(i);
        for c in 0..plan.column_names().len() {
            rec.push(row.and_then(|r| r.cells.get(c).cloned().flatten()).map_or(
                String::new(),
                |v| match v {
                    Value::Text(s) | Value::String(s) => s,
                    other => other.to_string(),
                },
            ));
        }
        rec.push(res.status.name().into());
        rec.extend(res.metrics.iter().map(|x| format!("{x:?}")));
        let mut message = res.message.clone();
        for (fmu, m) in &res.log {
            message.push_str(&format!(" | {fmu} [{}] {}", m.category, m.text));
        }
        rec.push(message);
        w.write_record(&rec).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}
