//! fmi_study._native: the study runner for Python. The Python package (fmi_study) writes the
//! study as TOML and passes the runs as a 2-D float64 array (NaN: not set); the runs go on the
//! runner's threads while this thread, attached to Python only between waits, reports progress
//! and watches for Ctrl-C (which stops the runs under way and returns the finished ones).

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use fmi_study::{Control, Origin, Plan, RunRow, Runs, Study, Value, VarRef};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    _native,
    StudyError,
    PyValueError,
    "A study refused before any run."
);

/// Runs a study: `toml` (a study file's text, read as if it were `path`), the run columns
/// (`fmu.variable` names), the runs' values (runs x columns, NaN for a value not set) and their
/// labels. Returns a dict: status (int32: 0 ok, 1 refused, 2 timeout, 3 cancelled), metrics
/// (runs x metrics), metric_names, messages (one per run, with the FMUs' log of a run not ok),
/// series (runs x points x variables, or None), series_names, times (of the series' points),
/// interrupted (whether Ctrl-C stopped the study).
#[pyfunction]
#[pyo3(signature = (toml, path, columns, values, labels, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    toml: &str,
    path: &str,
    columns: Vec<String>,
    values: PyReadonlyArray2<'py, f64>,
    labels: Vec<String>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let study =
        Study::from_toml(toml, Path::new(path)).map_err(|e| StudyError::new_err(e.to_string()))?;
    let shape = values.shape();
    let (nrun, ncol) = (shape[0], shape[1]);
    if ncol != columns.len() || labels.len() != nrun {
        return Err(PyValueError::new_err(format!(
            "{nrun} x {ncol} values for {} columns and {} labels",
            columns.len(),
            labels.len()
        )));
    }
    let mut runs = Runs::default();
    for c in &columns {
        let v = VarRef::parse(c)
            .map_err(|e| StudyError::new_err(format!("the runs' column {c}: {e}")))?;
        runs.columns
            .push((v, Origin::of(format!("the runs' column {c}"))));
    }
    let a = values.as_array();
    for (i, label) in labels.iter().enumerate() {
        runs.rows.push(RunRow {
            label: label.clone(),
            origin: Origin::of(format!("the runs' row {label}")),
            cells: (0..ncol)
                .map(|j| {
                    let x = a[[i, j]];
                    (!x.is_nan()).then_some(Value::Real(x))
                })
                .collect(),
        });
    }
    let plan = Plan::new(&study, Some(&runs)).map_err(|e| StudyError::new_err(e.to_string()))?;
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let mut interrupted = false;
    let results = std::thread::scope(|s| -> PyResult<_> {
        let worker = s.spawn(|| {
            plan.run(&Control {
                cancel: Some(&cancel),
                done: Some(&done),
                threads,
            })
        });
        let mut reported = 0;
        let mut failure = None;
        loop {
            let finished = py.detach(|| {
                for _ in 0..10 {
                    if worker.is_finished() {
                        return true;
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
                false
            });
            let n = done.load(Ordering::Relaxed);
            if let Some(cb) = &progress {
                if n != reported && failure.is_none() {
                    reported = n;
                    if let Err(e) = cb.call1((n,)) {
                        // Ctrl-C while the callback ran is Ctrl-C all the same.
                        cancel.store(true, Ordering::Relaxed);
                        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                            interrupted = true;
                        } else {
                            failure = Some(e);
                        }
                    }
                }
            }
            if finished {
                break;
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                    interrupted = true;
                } else if failure.is_none() {
                    failure = Some(e);
                }
            }
        }
        let joined = py.detach(|| worker.join());
        if let Some(e) = failure {
            return Err(e);
        }
        joined.map_err(|_| PyValueError::new_err("a worker of the study runner panicked"))
    })?;
    let nm = plan.metric_names.len();
    let status: Vec<i32> = results
        .iter()
        .map(|r| match r.status {
            fmi_study::Status::Ok => 0,
            fmi_study::Status::Refused => 1,
            fmi_study::Status::TimedOut => 2,
            fmi_study::Status::Cancelled => 3,
        })
        .collect();
    let metrics: Vec<f64> = results
        .iter()
        .flat_map(|r| r.metrics.iter().copied())
        .collect();
    let messages: Vec<String> = results
        .iter()
        .map(|r| {
            let mut m = r.message.clone();
            for (fmu, l) in &r.log {
                m.push_str(&format!("\n{fmu} [{}]: {}", l.category, l.text));
            }
            m
        })
        .collect();
    let out = PyDict::new(py);
    out.set_item("status", PyArray1::from_vec(py, status))?;
    out.set_item(
        "metrics",
        PyArray1::from_vec(py, metrics).reshape([nrun, nm])?,
    )?;
    out.set_item("metric_names", plan.metric_names.clone())?;
    out.set_item("messages", messages)?;
    let nv = plan.series_names.len();
    if nv > 0 {
        let every = plan.series_every();
        let points = plan.steps / every + 1;
        let mut flat = Vec::with_capacity(nrun * points * nv);
        for r in &results {
            let mut s = r.series.clone();
            s.resize(points * nv, f64::NAN);
            flat.extend(s);
        }
        out.set_item(
            "series",
            PyArray1::from_vec(py, flat).reshape([nrun, points, nv])?,
        )?;
        let times: Vec<f64> = (0..points).map(|j| plan.time(j * every)).collect();
        out.set_item("times", PyArray1::from_vec(py, times))?;
    } else {
        out.set_item("series", py.None())?;
        out.set_item("times", py.None())?;
    }
    out.set_item("series_names", plan.series_names.clone())?;
    out.set_item("interrupted", interrupted)?;
    Ok(out)
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("StudyError", m.py().get_type::<StudyError>())?;
    Ok(())
}
