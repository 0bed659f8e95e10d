//! The workers and the reducers: runs of a plan on worker threads, each with one instance of
//! each FMU that it reuses from run to run (fmi2Reset), with buffers made once; the metrics
//! are folded at every communication point, no time series is kept unless asked.

use std::ffi::c_char;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use crate::fmi::{status_name, Instance, LogMessage, FATAL, WARNING};
use crate::md::Kind;
use crate::plan::{ByKind, Plan, PlannedTable, Scalar};
use crate::study::{Interpolation, MetricKind};

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// It reached the stop time; its metrics are valid.
    Ok,
    /// An FMU refused it: instantiation failed, or a call returned fmi2Discard, fmi2Error or
    /// fmi2Fatal (the message names the FMU and the call; the log holds what the FMUs said).
    Refused,
    /// It went over the study's time limit and was stopped.
    TimedOut,
    /// It was not run, or stopped, because the study was cancelled.
    Cancelled,
}

impl Status {
    /// ok, refused, timeout, cancelled.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Refused => "refused",
            Status::TimedOut => "timeout",
            Status::Cancelled => "cancelled",
        }
    }
}

/// The result of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub status: Status,
    /// Why a run that is not ok ended (empty when ok).
    pub message: String,
    /// For a run that is not ok: what each FMU logged during it (FMU name, message).
    pub log: Vec<(String, LogMessage)>,
    /// The metrics, in the plan's order (NaN unless ok).
    pub metrics: Vec<f64>,
    /// The series, row by row (`plan.series_names` a row), rows at t_0, t_every, ... (empty
    /// unless asked).
    pub series: Vec<f64>,
    /// The last communication point reached.
    pub time: f64,
}

impl RunResult {
    fn not_run(metrics: usize) -> RunResult {
        RunResult {
            status: Status::Cancelled,
            message: "not run: the study was cancelled".into(),
            log: Vec::new(),
            metrics: vec![f64::NAN; metrics],
            series: Vec::new(),
            time: f64::NAN,
        }
    }
}

/// What a caller may steer while a study runs.
#[derive(Default)]
pub struct Control<'a> {
    /// Set to stop: the runs under way stop at their next check, the others are not started.
    pub cancel: Option<&'a AtomicBool>,
    /// Counts the runs finished (for a progress bar polled by another thread).
    pub done: Option<&'a AtomicUsize>,
    /// Worker threads (default: the plan's).
    pub threads: Option<usize>,
}

/// Every how many communication points a run checks its time limit and the cancel flag.
const CHECK_EVERY: usize = 64;

struct Fail {
    fmu: usize,
    what: String,
    status: i32,
}

fn check(status: i32, fmu: usize, what: impl FnOnce() -> String) -> Result<(), Fail> {
    if (0..=WARNING).contains(&status) {
        Ok(())
    } else {
        Err(Fail {
            fmu,
            what: what(),
            status,
        })
    }
}

enum Stop {
    Fail(Fail),
    TimedOut(usize),
    Cancelled(usize),
}

impl From<Fail> for Stop {
    fn from(f: Fail) -> Stop {
        Stop::Fail(f)
    }
}

/// A worker's buffers for one FMU, made once.
#[derive(Default)]
struct Buffers {
    start_vr: ByKind<u32>,
    start_real: Vec<f64>,
    start_int: Vec<i32>,
    start_bool: Vec<i32>,
    start_str: Vec<*const c_char>,
    /// dst.real then the table inputs.
    set_real_vr: Vec<u32>,
    set_real: Vec<f64>,
    set_int: Vec<i32>,
    set_bool: Vec<i32>,
    obs_real: Vec<f64>,
    obs_int: Vec<i32>,
    obs_bool: Vec<i32>,
}

#[derive(Clone, Copy, Default)]
struct Acc {
    v: f64,
    count: u64,
}

struct Worker<'p> {
    plan: &'p Plan,
    inst: Vec<Option<Instance<'p>>>,
    /// Whether an instance has run since it was made (the next run resets it first).
    used: Vec<bool>,
    bufs: Vec<Buffers>,
    src_real: Vec<f64>,
    src_int: Vec<i32>,
    src_bool: Vec<i32>,
    observed: Vec<f64>,
    cursors: Vec<usize>,
    acc: Vec<Acc>,
}

fn table_value(tab: &PlannedTable, cursor: &mut usize, t: f64) -> f64 {
    let (tm, v) = (&tab.time, &tab.value);
    let last = tm.len() - 1;
    if t <= tm[0] || t.is_nan() {
        return v[0];
    }
    if t >= tm[last] {
        return v[last];
    }
    while *cursor + 1 < last && tm[*cursor + 1] <= t {
        *cursor += 1;
    }
    let i = *cursor;
    match tab.interpolation {
        Interpolation::Hold => v[i],
        Interpolation::Linear => v[i] + (v[i + 1] - v[i]) * ((t - tm[i]) / (tm[i + 1] - tm[i])),
    }
}

impl<'p> Worker<'p> {
    fn new(plan: &'p Plan) -> Worker<'p> {
        let bufs = plan
            .fmus
            .iter()
            .map(|f| {
                let cap = |k: Kind| f.start.get(k).len();
                let mut set_real_vr = f.dst.real.clone();
                set_real_vr.extend(f.tables.iter().map(|&t| plan.tables[t].vr));
                Buffers {
                    start_vr: ByKind {
                        real: Vec::with_capacity(cap(Kind::Real)),
                        integer: Vec::with_capacity(cap(Kind::Integer)),
                        boolean: Vec::with_capacity(cap(Kind::Boolean)),
                        string: Vec::with_capacity(cap(Kind::String)),
                    },
                    start_real: Vec::with_capacity(cap(Kind::Real)),
                    start_int: Vec::with_capacity(cap(Kind::Integer)),
                    start_bool: Vec::with_capacity(cap(Kind::Boolean)),
                    start_str: Vec::with_capacity(cap(Kind::String)),
                    set_real: vec![0.0; set_real_vr.len()],
                    set_real_vr,
                    set_int: vec![0; f.dst.integer.len()],
                    set_bool: vec![0; f.dst.boolean.len()],
                    obs_real: vec![0.0; f.obs.real.len()],
                    obs_int: vec![0; f.obs.integer.len()],
                    obs_bool: vec![0; f.obs.boolean.len()],
                }
            })
            .collect();
        Worker {
            plan,
            inst: plan.fmus.iter().map(|_| None).collect(),
            used: vec![false; plan.fmus.len()],
            bufs,
            src_real: vec![0.0; plan.src_len[0]],
            src_int: vec![0; plan.src_len[1]],
            src_bool: vec![0; plan.src_len[2]],
            observed: vec![0.0; plan.observed],
            cursors: vec![0; plan.tables.len()],
            acc: vec![Acc::default(); plan.metrics.len()],
        }
    }

    /// A fresh or reset instance of FMU i.
    fn prepare(&mut self, i: usize) -> Result<(), Fail> {
        let f = &self.plan.fmus[i];
        if self.used[i] {
            let s = self.inst[i].as_ref().map_or(FATAL, |c| c.reset());
            self.used[i] = false;
            if check(s, i, String::new).is_err() {
                if let Some(c) = self.inst[i].as_mut() {
                    c.leak = s == FATAL;
                }
                self.inst[i] = None;
            }
        }
        if self.inst[i].is_none() {
            match f
                .lib
                .instantiate(&f.name, &f.guid, &f.resources, self.plan.debug_logging)
            {
                Ok(c) => self.inst[i] = Some(c),
                Err(log) => {
                    return Err(Fail {
                        fmu: i,
                        what: format!("fmi2Instantiate returned NULL{}", log_note(&log)),
                        status: -1,
                    })
                }
            }
        }
        self.used[i] = true;
        Ok(())
    }

    fn instance(&self, i: usize) -> &Instance<'p> {
        self.inst[i]
            .as_ref()
            .expect("an instance prepared for the run")
    }

    /// The start values of run r for FMU i: the study's, with the run's in their place, each
    /// kind in one call in increasing value reference.
    fn set_start(&mut self, i: usize, r: usize) -> Result<(), Fail> {
        let plan = self.plan;
        let f = &plan.fmus[i];
        let ncol = plan.columns.len();
        let row = &plan.cells[r * ncol..(r + 1) * ncol];
        let b = &mut self.bufs[i];
        for k in [Kind::Real, Kind::Integer, Kind::Boolean, Kind::String] {
            b.start_vr.of(k).clear();
        }
        b.start_real.clear();
        b.start_int.clear();
        b.start_bool.clear();
        b.start_str.clear();
        for k in [Kind::Real, Kind::Integer, Kind::Boolean, Kind::String] {
            for slot in f.start.get(k) {
                let v = slot.column.and_then(|c| row[c]).or(slot.common);
                let Some(v) = v else { continue };
                b.start_vr.of(k).push(slot.vr);
                match v {
                    Scalar::Real(x) => b.start_real.push(x),
                    Scalar::Integer(x) => b.start_int.push(x),
                    Scalar::Boolean(x) => b.start_bool.push(x as i32),
                    Scalar::String(s) => b.start_str.push(plan.strings[s].as_ptr()),
                }
            }
        }
        let c = self.inst[i].as_ref().expect("prepared");
        let b = &self.bufs[i];
        if !b.start_real.is_empty() {
            check(c.set_real(&b.start_vr.real, &b.start_real), i, || {
                "fmi2SetReal of the start values".into()
            })?;
        }
        if !b.start_int.is_empty() {
            check(c.set_integer(&b.start_vr.integer, &b.start_int), i, || {
                "fmi2SetInteger of the start values".into()
            })?;
        }
        if !b.start_bool.is_empty() {
            check(c.set_boolean(&b.start_vr.boolean, &b.start_bool), i, || {
                "fmi2SetBoolean of the start values".into()
            })?;
        }
        if !b.start_str.is_empty() {
            check(c.set_string(&b.start_vr.string, &b.start_str), i, || {
                "fmi2SetString of the start values".into()
            })?;
        }
        Ok(())
    }

    /// At a communication point t: every FMU's connection sources read (each kind in one
    /// call), then every FMU's connected and table inputs set.
    fn exchange(&mut self, t: f64) -> Result<(), Fail> {
        let plan = self.plan;
        for (i, f) in plan.fmus.iter().enumerate() {
            let c = self.inst[i].as_ref().expect("prepared");
            if !f.src.real.is_empty() {
                let o = f.src_offset[0];
                let out = &mut self.src_real[o..o + f.src.real.len()];
                check(c.get_real(&f.src.real, out), i, || {
                    format!("fmi2GetReal of the connection sources at t = {t}")
                })?;
            }
            if !f.src.integer.is_empty() {
                let o = f.src_offset[1];
                let out = &mut self.src_int[o..o + f.src.integer.len()];
                check(c.get_integer(&f.src.integer, out), i, || {
                    format!("fmi2GetInteger of the connection sources at t = {t}")
                })?;
            }
            if !f.src.boolean.is_empty() {
                let o = f.src_offset[2];
                let out = &mut self.src_bool[o..o + f.src.boolean.len()];
                check(c.get_boolean(&f.src.boolean, out), i, || {
                    format!("fmi2GetBoolean of the connection sources at t = {t}")
                })?;
            }
        }
        for (i, f) in plan.fmus.iter().enumerate() {
            let b = &mut self.bufs[i];
            let nd = f.dst_from.real.len();
            for (v, &from) in b.set_real[..nd].iter_mut().zip(&f.dst_from.real) {
                *v = self.src_real[from];
            }
            for (v, &t_i) in b.set_real[nd..].iter_mut().zip(&f.tables) {
                *v = table_value(&plan.tables[t_i], &mut self.cursors[t_i], t);
            }
            for (v, &from) in b.set_int.iter_mut().zip(&f.dst_from.integer) {
                *v = self.src_int[from];
            }
            for (v, &from) in b.set_bool.iter_mut().zip(&f.dst_from.boolean) {
                *v = self.src_bool[from];
            }
            let c = self.inst[i].as_ref().expect("prepared");
            if !b.set_real.is_empty() {
                check(c.set_real(&b.set_real_vr, &b.set_real), i, || {
                    format!("fmi2SetReal of the inputs at t = {t}")
                })?;
            }
            if !b.set_int.is_empty() {
                check(c.set_integer(&f.dst.integer, &b.set_int), i, || {
                    format!("fmi2SetInteger of the inputs at t = {t}")
                })?;
            }
            if !b.set_bool.is_empty() {
                check(c.set_boolean(&f.dst.boolean, &b.set_bool), i, || {
                    format!("fmi2SetBoolean of the inputs at t = {t}")
                })?;
            }
        }
        Ok(())
    }

    /// At communication point k: the observed variables read (each FMU, each kind in one
    /// call) and folded into the metrics (and the series).
    fn observe(&mut self, k: usize, series: &mut Vec<f64>) -> Result<(), Fail> {
        let plan = self.plan;
        for (i, f) in plan.fmus.iter().enumerate() {
            let c = self.inst[i].as_ref().expect("prepared");
            let b = &mut self.bufs[i];
            if !f.obs.real.is_empty() {
                check(c.get_real(&f.obs.real, &mut b.obs_real), i, || {
                    format!(
                        "fmi2GetReal of the observed variables at t = {}",
                        plan.time(k)
                    )
                })?;
                for (&s, &v) in f.obs_slot.real.iter().zip(&b.obs_real) {
                    self.observed[s] = v;
                }
            }
            if !f.obs.integer.is_empty() {
                check(c.get_integer(&f.obs.integer, &mut b.obs_int), i, || {
                    format!(
                        "fmi2GetInteger of the observed variables at t = {}",
                        plan.time(k)
                    )
                })?;
                for (&s, &v) in f.obs_slot.integer.iter().zip(&b.obs_int) {
                    self.observed[s] = v as f64;
                }
            }
            if !f.obs.boolean.is_empty() {
                check(c.get_boolean(&f.obs.boolean, &mut b.obs_bool), i, || {
                    format!(
                        "fmi2GetBoolean of the observed variables at t = {}",
                        plan.time(k)
                    )
                })?;
                for (&s, &v) in f.obs_slot.boolean.iter().zip(&b.obs_bool) {
                    self.observed[s] = (v != 0) as i32 as f64;
                }
            }
        }
        for (m, a) in plan.metrics.iter().zip(self.acc.iter_mut()) {
            let x = self.observed[m.slot];
            match m.kind {
                MetricKind::Max => {
                    if k == 0 || (!a.v.is_nan() && (x.is_nan() || x > a.v)) {
                        a.v = x
                    }
                }
                MetricKind::Min => {
                    if k == 0 || (!a.v.is_nan() && (x.is_nan() || x < a.v)) {
                        a.v = x
                    }
                }
                MetricKind::MaxAbs => {
                    let y = x.abs();
                    if k == 0 || (!a.v.is_nan() && (y.is_nan() || y > a.v)) {
                        a.v = y
                    }
                }
                MetricKind::Rms => a.v += x * x,
                MetricKind::Mean => a.v += x,
                MetricKind::Final => a.v = x,
                MetricKind::TimeTrue => a.count += (k >= 1 && x != 0.0) as u64,
                MetricKind::TimeFalse => a.count += (k >= 1 && x == 0.0) as u64,
            }
        }
        if let Some((slots, every)) = &plan.series {
            if k.is_multiple_of(*every) {
                series.extend(slots.iter().map(|&s| self.observed[s]));
            }
        }
        Ok(())
    }

    fn run(&mut self, r: usize, control: &Control) -> RunResult {
        let plan = self.plan;
        for a in &mut self.acc {
            *a = Acc::default();
        }
        for c in &mut self.cursors {
            *c = 0;
        }
        let mut series = Vec::new();
        if let Some((slots, every)) = &plan.series {
            series.reserve_exact((plan.steps / every + 1) * slots.len());
        }
        let began = Instant::now();
        let mut reached = 0;
        let outcome = self.steps(r, control, began, &mut series, &mut reached);
        let mut log = Vec::new();
        let (status, message) = match outcome {
            Ok(()) => (Status::Ok, String::new()),
            Err(stop) => {
                for (i, c) in self.inst.iter().enumerate() {
                    if let Some(c) = c {
                        log.extend(
                            c.take_log()
                                .into_iter()
                                .map(|m| (plan.fmus[i].name.clone(), m)),
                        );
                    }
                }
                match stop {
                    Stop::Fail(f) => {
                        let name = &plan.fmus[f.fmu].name;
                        if f.status >= 0 {
                            // Freed (or, after fmi2Fatal, left alone); the next run makes a new one.
                            if let Some(c) = self.inst[f.fmu].as_mut() {
                                c.leak = f.status == FATAL;
                            }
                            self.inst[f.fmu] = None;
                            (Status::Refused, format!("{name}: {} returned {}", f.what, status_name(f.status)))
                        } else {
                            (Status::Refused, format!("{name}: {}", f.what))
                        }
                    }
                    Stop::TimedOut(k) => (
                        Status::TimedOut,
                        format!(
                            "stopped at t = {} (communication point {k} of {}) after {:.3} s: over the time limit of {} s",
                            plan.time(k),
                            plan.steps,
                            began.elapsed().as_secs_f64(),
                            plan.time_limit.map_or(0.0, |d| d.as_secs_f64())
                        ),
                    ),
                    Stop::Cancelled(k) => (
                        Status::Cancelled,
                        format!("stopped at t = {}: the study was cancelled", plan.time(k)),
                    ),
                }
            }
        };
        let count = (plan.steps + 1) as f64;
        let metrics = if status == Status::Ok {
            plan.metrics
                .iter()
                .zip(&self.acc)
                .map(|(m, a)| match m.kind {
                    MetricKind::Rms => (a.v / count).sqrt(),
                    MetricKind::Mean => a.v / count,
                    MetricKind::TimeTrue | MetricKind::TimeFalse => a.count as f64 * plan.step,
                    _ => a.v,
                })
                .collect()
        } else {
            vec![f64::NAN; plan.metrics.len()]
        };
        RunResult {
            status,
            message,
            log,
            metrics,
            series,
            time: plan.time(reached),
        }
    }

    fn steps(
        &mut self,
        r: usize,
        control: &Control,
        began: Instant,
        series: &mut Vec<f64>,
        reached: &mut usize,
    ) -> Result<(), Stop> {
        let plan = self.plan;
        let nf = plan.fmus.len();
        let (t0, h, n) = (plan.start_time, plan.step, plan.steps);
        let stop = plan.time(n);
        for i in 0..nf {
            self.prepare(i)?;
            let c = self.instance(i);
            c.clear_log();
            check(c.setup_experiment(t0, stop), i, || {
                "fmi2SetupExperiment".into()
            })?;
            self.set_start(i, r)?;
            check(self.instance(i).enter_initialization_mode(), i, || {
                "fmi2EnterInitializationMode".into()
            })?;
        }
        self.exchange(t0)?;
        for i in 0..nf {
            check(self.instance(i).exit_initialization_mode(), i, || {
                "fmi2ExitInitializationMode".into()
            })?;
        }
        self.observe(0, series)?;
        for k in 1..=n {
            let t = plan.time(k - 1);
            for i in 0..nf {
                let s = self.instance(i).do_step(t, h);
                check(s, i, || format!("fmi2DoStep(t = {t}, h = {h})"))?;
            }
            *reached = k;
            self.exchange(plan.time(k))?;
            self.observe(k, series)?;
            if k.is_multiple_of(CHECK_EVERY) {
                if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return Err(Stop::Cancelled(k));
                }
                if plan.time_limit.is_some_and(|l| began.elapsed() > l) {
                    return Err(Stop::TimedOut(k));
                }
            }
        }
        for i in 0..nf {
            check(self.instance(i).terminate(), i, || "fmi2Terminate".into())?;
        }
        Ok(())
    }
}

fn log_note(log: &[LogMessage]) -> String {
    match log.last() {
        Some(m) => format!(" (the FMU logged: {})", m.text),
        None => String::new(),
    }
}

impl Plan {
    /// Runs every run of the plan; the results in the runs' order.
    pub fn run(&self, control: &Control) -> Vec<RunResult> {
        self.run_range(0..self.runs(), control)
    }

    /// Runs the runs `range` (a chunk of the plan's runs) on the worker threads, each taking
    /// the next run not yet taken; the results in the runs' order. A run's numbers do not
    /// depend on the thread that ran it nor on how many threads there are: each starts from a
    /// fresh or reset instance and makes the same calls.
    pub fn run_range(&self, range: Range<usize>, control: &Control) -> Vec<RunResult> {
        let range = range.start.min(self.runs())..range.end.min(self.runs());
        let total = range.len();
        let threads = control
            .threads
            .unwrap_or(self.threads)
            .clamp(1, total.max(1));
        let next = AtomicUsize::new(range.start);
        let work = || {
            let mut w = Worker::new(self);
            let mut out = Vec::new();
            loop {
                if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    break;
                }
                let r = next.fetch_add(1, Ordering::Relaxed);
                if r >= range.end {
                    break;
                }
                out.push((r, w.run(r, control)));
                if let Some(d) = control.done {
                    d.fetch_add(1, Ordering::Relaxed);
                }
            }
            out
        };
        let parts: Vec<Vec<(usize, RunResult)>> = if threads == 1 {
            vec![work()]
        } else {
            std::thread::scope(|s| {
                let handles: Vec<_> = (0..threads).map(|_| s.spawn(work)).collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_default())
                    .collect()
            })
        };
        let mut results: Vec<Option<RunResult>> = (0..total).map(|_| None).collect();
        for (r, res) in parts.into_iter().flatten() {
            results[r - range.start] = Some(res);
        }
        results
            .into_iter()
            .map(|r| r.unwrap_or_else(|| RunResult::not_run(self.metrics.len())))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(interpolation: Interpolation) -> PlannedTable {
        PlannedTable {
            vr: 0,
            time: vec![1.0, 2.0, 4.0],
            value: vec![10.0, 20.0, -20.0],
            interpolation,
        }
    }

    #[test]
    fn a_table_holds_its_ends_and_interpolates_between_its_points() {
        let lin = table(Interpolation::Linear);
        let hold = table(Interpolation::Hold);
        let mut c = 0;
        let at = |t: &PlannedTable, c: &mut usize, x: f64| table_value(t, c, x);
        assert_eq!(at(&lin, &mut c, 0.0), 10.0);
        assert_eq!(at(&lin, &mut c, 1.5), 15.0);
        assert_eq!(at(&lin, &mut c, 2.0), 20.0);
        assert_eq!(at(&lin, &mut c, 3.0), 0.0);
        assert_eq!(at(&lin, &mut c, 4.0), -20.0);
        assert_eq!(at(&lin, &mut c, 9.0), -20.0);
        let mut c = 0;
        assert_eq!(at(&hold, &mut c, 1.5), 10.0);
        assert_eq!(at(&hold, &mut c, 3.9), 20.0);
        assert_eq!(at(&hold, &mut c, 4.0), -20.0);
    }
}
