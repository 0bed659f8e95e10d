//! The plan: a study checked against each FMU's modelDescription.xml before any run, with
//! every name resolved to a value reference and every value converted to its variable's type.
//! Whatever is wrong is reported at once, each problem naming where it came from (file and
//! line), the variable and the FMU.

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use crate::fmi::Library;
use crate::md::{Kind, ModelDescription, VarType, Variable};
use crate::study::{
    Interpolation, MetricKind, Origin, Problems, RunRow, Runs, Study, Value, VarRef,
};

/// The most problems reported at once (the rest are counted).
const MAX_PROBLEMS: usize = 50;

/// A value converted to its variable's C type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Scalar {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    /// An index into the plan's strings.
    String(usize),
}

/// A directory an FMU was unpacked into (removed when dropped), or the FMU's own directory.
#[derive(Debug)]
pub(crate) struct Unpacked {
    pub dir: PathBuf,
    temporary: bool,
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        if self.temporary {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn unpack(path: &Path) -> Result<Unpacked, String> {
    if path.is_dir() {
        return Ok(Unpacked {
            dir: path.to_path_buf(),
            temporary: false,
        });
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open it: {e}"))?;
    let mut archive =
        zip::ZipArchive::new(file).map_err(|e| format!("not a zip archive (an .fmu): {e}"))?;
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let stem = path
        .file_stem()
        .map_or_else(|| "fmu".into(), |s| s.to_string_lossy().into_owned());
    let dir = std::env::temp_dir().join(format!(
        "fmi_study-{}-{}-{stem}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ));
    let unpacked = Unpacked {
        dir: dir.clone(),
        temporary: true,
    };
    archive
        .extract(&dir)
        .map_err(|e| format!("cannot unpack it into {}: {e}", dir.display()))?;
    Ok(unpacked)
}

/// The file URI of a directory (RFC 3986: unreserved characters and '/' as they are).
fn file_uri(dir: &Path) -> String {
    let abs = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let mut s = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

/// One start-value slot of an FMU: a value reference, the study's common value if any, and
/// the column of the runs that sets it, if any.
#[derive(Clone, Debug)]
pub(crate) struct StartSlot {
    pub vr: u32,
    pub common: Option<Scalar>,
    pub column: Option<usize>,
}

/// Value references by kind.
#[derive(Clone, Debug)]
pub(crate) struct ByKind<T> {
    pub real: Vec<T>,
    pub integer: Vec<T>,
    pub boolean: Vec<T>,
    pub string: Vec<T>,
}

impl<T> Default for ByKind<T> {
    fn default() -> Self {
        ByKind {
            real: Vec::new(),
            integer: Vec::new(),
            boolean: Vec::new(),
            string: Vec::new(),
        }
    }
}

impl<T> ByKind<T> {
    pub fn get(&self, k: Kind) -> &[T] {
        match k {
            Kind::Real => &self.real,
            Kind::Integer => &self.integer,
            Kind::Boolean => &self.boolean,
            Kind::String => &self.string,
        }
    }

    pub fn of(&mut self, k: Kind) -> &mut Vec<T> {
        match k {
            Kind::Real => &mut self.real,
            Kind::Integer => &mut self.integer,
            Kind::Boolean => &mut self.boolean,
            Kind::String => &mut self.string,
        }
    }
}

/// An FMU of the plan.
pub(crate) struct PlannedFmu {
    pub name: String,
    pub guid: String,
    pub resources: String,
    /// Declared before `unpacked`: the library is unloaded before its directory goes.
    pub lib: Library,
    pub _unpacked: Unpacked,
    /// Start values, each kind sorted by value reference.
    pub start: ByKind<StartSlot>,
    /// Connection sources read at each communication point, by kind; their values go to the
    /// plan-wide source buffers at `src_offset`.
    pub src: ByKind<u32>,
    /// Real, Integer, Boolean.
    pub src_offset: [usize; 3],
    /// Connected inputs set at each communication point: value reference and the index of
    /// the source value (in the plan-wide buffer of its kind). Real ones are followed by the
    /// table inputs in `tables`.
    pub dst: ByKind<u32>,
    pub dst_from: ByKind<usize>,
    /// Indices into the plan's tables, whose inputs follow `dst.real` in the fmi2SetReal call.
    pub tables: Vec<usize>,
    /// Observed variables (metrics, series) by kind, and their slot in the observed values.
    pub obs: ByKind<u32>,
    pub obs_slot: ByKind<usize>,
}

/// A table input, resolved.
#[derive(Clone, Debug)]
pub(crate) struct PlannedTable {
    pub vr: u32,
    pub time: Vec<f64>,
    pub value: Vec<f64>,
    pub interpolation: Interpolation,
}

/// A metric, resolved.
#[derive(Clone, Debug)]
pub(crate) struct PlannedMetric {
    pub kind: MetricKind,
    pub slot: usize,
}

/// A run column: which FMU and kind it sets (its slot is found through `StartSlot::column`).
#[derive(Clone, Debug)]
pub(crate) struct PlannedColumn {
    pub name: String,
}

/// A checked study, ready to run.
pub struct Plan {
    pub(crate) fmus: Vec<PlannedFmu>,
    /// t_0.
    pub start_time: f64,
    /// h.
    pub step: f64,
    /// n: the runs go from t_0 to t_n = t_0 + n h.
    pub steps: usize,
    pub(crate) tables: Vec<PlannedTable>,
    pub(crate) metrics: Vec<PlannedMetric>,
    /// The metrics' names, in order (the result's columns).
    pub metric_names: Vec<String>,
    /// Observed variables' count (metric and series slots).
    pub(crate) observed: usize,
    /// Series: the observed slots recorded, and every how many points.
    pub(crate) series: Option<(Vec<usize>, usize)>,
    /// The series' variable names.
    pub series_names: Vec<String>,
    pub(crate) strings: Vec<CString>,
    pub(crate) columns: Vec<PlannedColumn>,
    /// Run cells, row-major (`columns.len()` a row).
    pub(crate) cells: Vec<Option<Scalar>>,
    /// Each run's label and origin.
    pub run_labels: Vec<String>,
    /// The source buffers' sizes: Real, Integer, Boolean.
    pub(crate) src_len: [usize; 3],
    /// Worker threads.
    pub threads: usize,
    pub(crate) time_limit: Option<Duration>,
    pub(crate) debug_logging: bool,
}

impl Plan {
    /// The number of runs.
    pub fn runs(&self) -> usize {
        self.run_labels.len()
    }

    /// The names of the run columns (`fmu.variable`).
    pub fn column_names(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.name.clone()).collect()
    }

    /// The time of communication point k: t_0 + k h (computed so, not accumulated).
    pub fn time(&self, k: usize) -> f64 {
        self.start_time + k as f64 * self.step
    }

    /// Every how many communication points the series records (1 without a series).
    pub fn series_every(&self) -> usize {
        self.series.as_ref().map_or(1, |s| s.1)
    }

    /// The FMUs' names, in the order the runner calls them.
    pub fn fmu_names(&self) -> Vec<String> {
        self.fmus.iter().map(|f| f.name.clone()).collect()
    }
}

struct Checker {
    problems: Vec<String>,
    more: usize,
}

impl Checker {
    fn push(&mut self, p: String) {
        if self.problems.len() < MAX_PROBLEMS {
            self.problems.push(p);
        } else {
            self.more += 1;
        }
    }
}

/// What is known of an FMU while planning.
struct Loaded {
    name: String,
    path: PathBuf,
    md: ModelDescription,
    lib: Library,
    unpacked: Unpacked,
}

fn describe(fmu: &Loaded) -> String {
    format!("FMU {} ({})", fmu.name, fmu.path.display())
}

/// A value converted to a variable's type and checked against its range.
fn convert(value: &Value, var: &Variable, strings: &mut Vec<CString>) -> Result<Scalar, String> {
    let ty = var.ty.name();
    let wrong = |what: &str| format!("{value} is {what}, not a value of this {ty} variable");
    let scalar = match var.ty {
        VarType::Real => Scalar::Real(match value {
            Value::Real(x) => *x,
            Value::Integer(i) => *i as f64,
            Value::Text(s) => s
                .parse::<f64>()
                .map_err(|_| format!("\"{s}\" is not a number (the variable is a Real)"))?,
            Value::Boolean(_) => return Err(wrong("a Boolean")),
            Value::String(_) => return Err(wrong("a string")),
        }),
        VarType::Integer | VarType::Enumeration => {
            let i: i64 = match value {
                Value::Integer(i) => *i,
                Value::Real(x) if x.fract() == 0.0 && x.abs() <= 2f64.powi(53) => *x as i64,
                Value::Real(_) => return Err(wrong("not a whole number")),
                Value::Text(s) => match s.parse::<i64>() {
                    Ok(i) => i,
                    Err(_) => match s.parse::<f64>() {
                        Ok(x) if x.fract() == 0.0 && x.abs() <= 2f64.powi(53) => x as i64,
                        Ok(_) => return Err(wrong("not a whole number")),
                        Err(_) => {
                            return Err(format!(
                                "\"{s}\" is not a whole number (the variable is an {ty})"
                            ))
                        }
                    },
                },
                Value::Boolean(_) => return Err(wrong("a Boolean")),
                Value::String(_) => return Err(wrong("a string")),
            };
            let i = i32::try_from(i)
                .map_err(|_| format!("{value} does not fit the 32 bits of an fmi2Integer"))?;
            if let Some(items) = &var.items {
                if !items.contains(&(i as i64)) {
                    return Err(format!(
                        "{value} is none of the enumeration's values {items:?}"
                    ));
                }
            }
            Scalar::Integer(i)
        }
        VarType::Boolean => Scalar::Boolean(match value {
            Value::Boolean(b) => *b,
            Value::Integer(0) => false,
            Value::Integer(1) => true,
            Value::Real(x) if *x == 0.0 => false,
            Value::Real(x) if *x == 1.0 => true,
            Value::Text(s) => match s.as_str() {
                "true" | "True" | "TRUE" | "1" => true,
                "false" | "False" | "FALSE" | "0" => false,
                _ => return Err(format!("\"{s}\" is not a Boolean (true, false, 1 or 0)")),
            },
            _ => return Err(wrong("not a Boolean")),
        }),
        VarType::String => {
            let s = match value {
                Value::String(s) | Value::Text(s) => s.clone(),
                _ => return Err(wrong("not a string")),
            };
            let c = CString::new(s).map_err(|_| "a string with a NUL character".to_string())?;
            strings.push(c);
            Scalar::String(strings.len() - 1)
        }
    };
    let x = match scalar {
        Scalar::Real(x) => x,
        Scalar::Integer(i) => i as f64,
        _ => return Ok(scalar),
    };
    let below = var.min.is_some_and(|m| x < m || x.is_nan());
    let above = var.max.is_some_and(|m| x > m || x.is_nan());
    if below || above {
        let range = match (var.min, var.max) {
            (Some(a), Some(b)) => format!("[{a}, {b}]"),
            (Some(a), None) => format!("[{a}, inf)"),
            (None, Some(b)) => format!("(-inf, {b}]"),
            (None, None) => unreachable!(),
        };
        return Err(format!("{value} is outside the variable's range {range}"));
    }
    Ok(scalar)
}

impl Plan {
    /// Checks a study and its runs (`runs` replaces the study's own runs if given) against the
    /// FMUs, loading their libraries; nothing is instantiated yet.
    pub fn new(study: &Study, runs: Option<&Runs>) -> Result<Plan, Problems> {
        let mut ck = Checker {
            problems: Vec::new(),
            more: 0,
        };
        let plan = Plan::check(study, runs, &mut ck);
        if ck.more > 0 {
            ck.problems
                .push(format!("... and {} more problems", ck.more));
        }
        match plan {
            Some(p) if ck.problems.is_empty() => Ok(p),
            _ => Err(Problems(ck.problems)),
        }
    }

    fn check(study: &Study, runs: Option<&Runs>, ck: &mut Checker) -> Option<Plan> {
        let empty = Runs::default();
        let runs = runs.or(study.runs.as_ref()).unwrap_or(&empty);
        // The FMUs.
        let mut loaded: Vec<Option<Loaded>> = Vec::new();
        if study.fmus.is_empty() {
            ck.push("the study names no FMU (a system file or [[fmu]] entries)".into());
        }
        for (i, f) in study.fmus.iter().enumerate() {
            let at = &f.origin;
            let what = format!("FMU {} ({})", f.name, f.path.display());
            if f.name.is_empty() || f.name.contains('.') {
                ck.push(format!(
                    "{at}: {what}: an FMU's name must be non-empty and without a dot"
                ));
            }
            if study.fmus[..i].iter().any(|g| g.name == f.name) {
                ck.push(format!("{at}: {what}: a second FMU named {}", f.name));
            }
            loaded.push(load(f, ck));
        }
        let find = |v: &VarRef| -> Result<(usize, &Loaded, &Variable), String> {
            let Some(i) = study.fmus.iter().position(|f| f.name == v.fmu) else {
                let names: Vec<_> = study.fmus.iter().map(|f| f.name.as_str()).collect();
                return Err(format!(
                    "{v}: no FMU named {} (the study's FMUs: {})",
                    v.fmu,
                    names.join(", ")
                ));
            };
            // An FMU that could not be loaded has been reported already.
            let Some(l) = &loaded[i] else {
                return Err(String::new());
            };
            match l.md.variable(&v.variable) {
                Some(var) => Ok((i, l, var)),
                None => Err(format!(
                    "{v}: {} has no variable named {}",
                    describe(l),
                    v.variable
                )),
            }
        };
        let report = |ck: &mut Checker, at: &Origin, e: String| {
            if !e.is_empty() {
                ck.push(format!("{at}: {e}"));
            }
        };

        // Connections.
        let n = study.fmus.len();
        let mut src: Vec<ByKind<u32>> = (0..n).map(|_| ByKind::default()).collect();
        let mut dst: Vec<ByKind<(u32, usize, usize)>> = (0..n).map(|_| ByKind::default()).collect();
        // inputs driven: (fmu, vr) -> origin
        let mut driven: Vec<(usize, u32, Origin, String)> = Vec::new();
        for c in &study.connections {
            let at = &c.origin;
            let (from, to) = match (find(&c.from), find(&c.to)) {
                (Ok(a), Ok(b)) => (a, b),
                (a, b) => {
                    for e in [a.err(), b.err()].into_iter().flatten() {
                        report(ck, at, e);
                    }
                    continue;
                }
            };
            let (fi, fl, fv) = from;
            let (ti, tl, tv) = to;
            let mut bad = false;
            if fv.causality != "output" {
                ck.push(format!(
                    "{at}: connection {} -> {}: {} of {} is not an output (causality {})",
                    c.from,
                    c.to,
                    fv.name,
                    describe(fl),
                    fv.causality
                ));
                bad = true;
            }
            if tv.causality != "input" {
                ck.push(format!(
                    "{at}: connection {} -> {}: {} of {} is not an input (causality {})",
                    c.from,
                    c.to,
                    tv.name,
                    describe(tl),
                    tv.causality
                ));
                bad = true;
            }
            if fv.ty.kind() != tv.ty.kind() {
                ck.push(format!(
                    "{at}: connection {} -> {}: the types differ: {} of {} is a {}, {} of {} a {}",
                    c.from,
                    c.to,
                    fv.name,
                    describe(fl),
                    fv.ty.name(),
                    tv.name,
                    describe(tl),
                    tv.ty.name()
                ));
                bad = true;
            } else if fv.ty == VarType::String {
                ck.push(format!(
                    "{at}: connection {} -> {}: String connections are not supported",
                    c.from, c.to
                ));
                bad = true;
            }
            if let Some((_, _, o, by)) = driven
                .iter()
                .find(|(i, vr, _, _)| *i == ti && *vr == tv.value_reference)
            {
                ck.push(format!(
                    "{at}: connection {} -> {}: {} is driven already, by {by} ({o})",
                    c.from, c.to, c.to
                ));
                bad = true;
            }
            if bad {
                continue;
            }
            driven.push((ti, tv.value_reference, at.clone(), c.from.to_string()));
            let kind = fv.ty.kind();
            let s = src[fi].of(kind);
            let pos = match s.iter().position(|&vr| vr == fv.value_reference) {
                Some(p) => p,
                None => {
                    s.push(fv.value_reference);
                    s.len() - 1
                }
            };
            dst[ti].of(kind).push((tv.value_reference, fi, pos));
        }

        // Input tables.
        let mut tables = Vec::new();
        let mut fmu_tables: Vec<Vec<usize>> = vec![Vec::new(); n];
        for t in &study.inputs {
            let at = &t.origin;
            let (i, l, v) = match find(&t.var) {
                Ok(x) => x,
                Err(e) => {
                    report(ck, at, e);
                    continue;
                }
            };
            let mut problems = Vec::new();
            if v.causality != "input" {
                problems.push(format!("not an input (causality {})", v.causality));
            }
            if v.ty != VarType::Real {
                problems.push(format!(
                    "a table drives Real inputs only, and this is a {}",
                    v.ty.name()
                ));
            }
            if let Some((_, _, o, by)) = driven
                .iter()
                .find(|(f, vr, _, _)| *f == i && *vr == v.value_reference)
            {
                problems.push(format!("driven already, by {by} ({o})"));
            }
            if t.time.is_empty() || t.time.len() != t.value.len() {
                problems.push(format!(
                    "{} times and {} values (the same number, at least one, is needed)",
                    t.time.len(),
                    t.value.len()
                ));
            }
            if t.time.windows(2).any(|w| w[1] <= w[0]) || t.time.iter().any(|x| !x.is_finite()) {
                problems.push("the times must be finite and increasing".into());
            }
            if !problems.is_empty() {
                for p in problems {
                    ck.push(format!(
                        "{at}: input table of {}: {} of {}: {p}",
                        t.var,
                        v.name,
                        describe(l)
                    ));
                }
                continue;
            }
            driven.push((i, v.value_reference, at.clone(), "an input table".into()));
            fmu_tables[i].push(tables.len());
            tables.push(PlannedTable {
                vr: v.value_reference,
                time: t.time.clone(),
                value: t.value.clone(),
                interpolation: t.interpolation,
            });
        }

        // Start values: common ones, then the run columns.
        let mut strings = Vec::new();
        let mut start: Vec<ByKind<StartSlot>> = (0..n).map(|_| ByKind::default()).collect();
        let settable = |v: &Variable, l: &Loaded, fi: usize| -> Result<(), String> {
            if !v.settable() {
                return Err(format!(
                    "{} of {} has no start value to set (causality {}, variability {}{})",
                    v.name,
                    describe(l),
                    v.causality,
                    v.variability,
                    v.initial
                        .as_ref()
                        .map_or(String::new(), |i| format!(", initial {i}"))
                ));
            }
            if let Some((_, _, o, by)) = driven
                .iter()
                .find(|(f, vr, _, _)| *f == fi && *vr == v.value_reference)
            {
                return Err(format!(
                    "{} of {} is driven by {by} ({o}): it takes no start value",
                    v.name,
                    describe(l)
                ));
            }
            Ok(())
        };
        for a in &study.start {
            let at = &a.origin;
            let (i, l, v) = match find(&a.var) {
                Ok(x) => x,
                Err(e) => {
                    report(ck, at, e);
                    continue;
                }
            };
            if let Err(e) = settable(v, l, i) {
                ck.push(format!("{at}: {}: {e}", a.var));
                continue;
            }
            match convert(&a.value, v, &mut strings) {
                Ok(s) => {
                    let slots = start[i].of(v.ty.kind());
                    match slots.iter_mut().find(|s| s.vr == v.value_reference) {
                        Some(slot) => slot.common = Some(s),
                        None => slots.push(StartSlot {
                            vr: v.value_reference,
                            common: Some(s),
                            column: None,
                        }),
                    }
                }
                Err(e) => ck.push(format!(
                    "{at}: {} = {}: {e} ({} of {})",
                    a.var,
                    a.value,
                    v.name,
                    describe(l)
                )),
            }
        }
        let mut columns = Vec::new();
        let mut column_vars: Vec<Option<&Variable>> = Vec::new();
        for (c, (var, at)) in runs.columns.iter().enumerate() {
            columns.push(PlannedColumn {
                name: var.to_string(),
            });
            let (i, l, v) = match find(var) {
                Ok(x) => x,
                Err(e) => {
                    report(ck, at, e);
                    column_vars.push(None);
                    continue;
                }
            };
            if let Err(e) = settable(v, l, i) {
                ck.push(format!("{at}: column {var}: {e}"));
                column_vars.push(None);
                continue;
            }
            let slots = start[i].of(v.ty.kind());
            match slots.iter_mut().find(|s| s.vr == v.value_reference) {
                Some(slot) if slot.column.is_some() => {
                    ck.push(format!("{at}: column {var}: a second column of the same variable (value reference {})", v.value_reference));
                    column_vars.push(None);
                    continue;
                }
                Some(slot) => slot.column = Some(c),
                None => slots.push(StartSlot {
                    vr: v.value_reference,
                    common: None,
                    column: Some(c),
                }),
            }
            column_vars.push(Some(v));
        }
        for s in &mut start {
            for k in [&mut s.real, &mut s.integer, &mut s.boolean, &mut s.string] {
                k.sort_by_key(|s| s.vr);
            }
        }
        let ncol = runs.columns.len();
        let mut cells = Vec::with_capacity(runs.rows.len() * ncol);
        let mut run_labels = Vec::with_capacity(runs.rows.len());
        for RunRow {
            label,
            origin,
            cells: row,
        } in &runs.rows
        {
            run_labels.push(label.clone());
            for (c, cell) in row.iter().enumerate().take(ncol) {
                let (Some(value), Some(Some(v))) = (cell, column_vars.get(c)) else {
                    cells.push(None);
                    continue;
                };
                match convert(value, v, &mut strings) {
                    Ok(s) => cells.push(Some(s)),
                    Err(e) => {
                        let l = loaded[study
                            .fmus
                            .iter()
                            .position(|f| f.name == runs.columns[c].0.fmu)
                            .unwrap()]
                        .as_ref()
                        .unwrap();
                        ck.push(format!(
                            "{origin}: {} = {value}: {e} ({} of {})",
                            runs.columns[c].0,
                            v.name,
                            describe(l)
                        ));
                        cells.push(None);
                    }
                }
            }
            for _ in row.len()..ncol {
                cells.push(None);
            }
        }

        // Observed variables: metrics, then series.
        let mut obs: Vec<ByKind<(u32, usize)>> = (0..n).map(|_| ByKind::default()).collect();
        let mut observed: Vec<(usize, u32)> = Vec::new();
        let mut observe = |i: usize, v: &Variable| -> usize {
            if let Some(p) = observed
                .iter()
                .position(|&(f, vr)| f == i && vr == v.value_reference)
            {
                return p;
            }
            observed.push((i, v.value_reference));
            obs[i]
                .of(v.ty.kind())
                .push((v.value_reference, observed.len() - 1));
            observed.len() - 1
        };
        let mut metrics = Vec::new();
        let mut metric_names: Vec<String> = Vec::new();
        for m in &study.metrics {
            let at = &m.origin;
            if metric_names.contains(&m.name) {
                ck.push(format!("{at}: a second metric named {}", m.name));
            }
            metric_names.push(m.name.clone());
            let (i, l, v) = match find(&m.var) {
                Ok(x) => x,
                Err(e) => {
                    report(ck, at, e);
                    continue;
                }
            };
            let boolean = matches!(m.kind, MetricKind::TimeTrue | MetricKind::TimeFalse);
            if boolean && v.ty != VarType::Boolean {
                ck.push(format!(
                    "{at}: metric {} ({}) of {}: {} of {} is a {}, not a Boolean",
                    m.name,
                    m.kind.name(),
                    m.var,
                    v.name,
                    describe(l),
                    v.ty.name()
                ));
                continue;
            }
            if v.ty == VarType::String {
                ck.push(format!(
                    "{at}: metric {} of {}: {} of {} is a String",
                    m.name,
                    m.var,
                    v.name,
                    describe(l)
                ));
                continue;
            }
            let slot = observe(i, v);
            metrics.push(PlannedMetric { kind: m.kind, slot });
        }
        let mut series = None;
        let mut series_names = Vec::new();
        if let Some(s) = &study.series {
            let mut slots = Vec::new();
            for (var, at) in &s.variables {
                match find(var) {
                    Ok((_, l, v)) if v.ty == VarType::String => ck.push(format!(
                        "{at}: series of {var}: {} of {} is a String",
                        v.name,
                        describe(l)
                    )),
                    Ok((i, _, v)) => {
                        slots.push(observe(i, v));
                        series_names.push(var.to_string());
                    }
                    Err(e) => report(ck, at, e),
                }
            }
            if s.every == 0 {
                ck.push("series: every must be at least 1".into());
            }
            series = Some((slots, s.every.max(1)));
        }

        // Times.
        let at = &study.times_origin;
        let start_time = study.start_time.unwrap_or(0.0);
        let mut steps = 0;
        let step = study.step.unwrap_or(f64::NAN);
        match (study.step, study.stop_time) {
            (None, _) => ck.push(format!(
                "{at}: no communication step (step, or the system's BaseStepSize)"
            )),
            (_, None) => ck.push(format!("{at}: no stop_time")),
            (Some(h), Some(stop)) => {
                if !(h > 0.0 && h.is_finite()) {
                    ck.push(format!("{at}: the step {h} is not a positive number"));
                } else if !(stop > start_time && stop.is_finite() && start_time.is_finite()) {
                    ck.push(format!(
                        "{at}: the stop time {stop} is not after the start time {start_time}"
                    ));
                } else {
                    let k = ((stop - start_time) / h).round();
                    if (start_time + k * h - stop).abs() > 1e-9 * stop.abs().max(h) {
                        ck.push(format!(
                            "{at}: the stop time {stop} is not the start time {start_time} plus a whole number of steps {h}"
                        ));
                    } else if k > 1e12 {
                        ck.push(format!("{at}: {k} steps are too many"));
                    } else {
                        steps = k as usize;
                    }
                }
            }
        }
        if let Some(limit) = study.time_limit {
            if !(limit > 0.0 && limit.is_finite()) {
                ck.push(format!(
                    "time_limit {limit} is not a positive number of seconds"
                ));
            }
        }
        let once = loaded.iter().flatten().any(|l| {
            l.md.co_simulation
                .as_ref()
                .is_some_and(|c| c.can_be_instantiated_only_once_per_process)
        });
        let mut threads = study
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1);
        if once {
            threads = 1;
        }
        if !ck.problems.is_empty() || ck.more > 0 || loaded.iter().any(Option::is_none) {
            return None;
        }

        // Source buffers: each FMU's sources at an offset, by kind.
        let mut src_len = [0usize; 3];
        let mut offsets: Vec<[usize; 3]> = Vec::new();
        for s in &src {
            let mut o = [0usize; 3];
            for (j, len) in [s.real.len(), s.integer.len(), s.boolean.len()]
                .into_iter()
                .enumerate()
            {
                o[j] = src_len[j];
                src_len[j] += len;
            }
            offsets.push(o);
        }
        // Each connected input's source as an index into the plan-wide buffer of its kind.
        let dst_index: Vec<ByKind<(u32, usize)>> = dst
            .iter()
            .map(|d| {
                let mut out = ByKind::default();
                for k in [Kind::Real, Kind::Integer, Kind::Boolean] {
                    for &(vr, from, pos) in d.get(k) {
                        out.of(k).push((vr, offsets[from][kind_index(k)] + pos));
                    }
                }
                out
            })
            .collect();
        let fmus = loaded
            .into_iter()
            .flatten()
            .enumerate()
            .map(|(i, l)| {
                let mut p = PlannedFmu {
                    resources: file_uri(&l.unpacked.dir.join("resources")),
                    name: l.name,
                    guid: l.md.guid.clone(),
                    lib: l.lib,
                    _unpacked: l.unpacked,
                    start: std::mem::take(&mut start[i]),
                    src: std::mem::take(&mut src[i]),
                    src_offset: offsets[i],
                    dst: ByKind::default(),
                    dst_from: ByKind::default(),
                    tables: std::mem::take(&mut fmu_tables[i]),
                    obs: ByKind::default(),
                    obs_slot: ByKind::default(),
                };
                for k in [Kind::Real, Kind::Integer, Kind::Boolean] {
                    for &(vr, from) in dst_index[i].get(k).iter() {
                        p.dst.of(k).push(vr);
                        p.dst_from.of(k).push(from);
                    }
                    for &(vr, slot) in obs[i].get(k).iter() {
                        p.obs.of(k).push(vr);
                        p.obs_slot.of(k).push(slot);
                    }
                }
                p
            })
            .collect();
        Some(Plan {
            fmus,
            start_time,
            step,
            steps,
            tables,
            metrics,
            metric_names,
            observed: observed.len(),
            series,
            series_names,
            strings,
            columns,
            cells,
            run_labels,
            src_len,
            threads,
            time_limit: study.time_limit.map(Duration::from_secs_f64),
            debug_logging: study.debug_logging,
        })
    }
}

fn load(f: &crate::study::FmuSpec, ck: &mut Checker) -> Option<Loaded> {
    let at = &f.origin;
    let what = format!("FMU {} ({})", f.name, f.path.display());
    let unpacked = match unpack(&f.path) {
        Ok(u) => u,
        Err(e) => {
            ck.push(format!("{at}: {what}: {e}"));
            return None;
        }
    };
    let md_path = unpacked.dir.join("modelDescription.xml");
    let text = match std::fs::read_to_string(&md_path) {
        Ok(t) => t,
        Err(e) => {
            ck.push(format!("{at}: {what}: no modelDescription.xml: {e}"));
            return None;
        }
    };
    let md = match ModelDescription::parse(&text) {
        Ok(m) => m,
        Err(e) => {
            ck.push(format!("{at}: {what}: modelDescription.xml {e}"));
            return None;
        }
    };
    if md.fmi_version != "2.0" {
        ck.push(format!(
            "{at}: {what}: fmiVersion is \"{}\": not an FMI 2.0 FMU",
            md.fmi_version
        ));
        return None;
    }
    let Some(cs) = &md.co_simulation else {
        ck.push(format!(
            "{at}: {what}: modelDescription.xml has no CoSimulation element: not a co-simulation FMU"
        ));
        return None;
    };
    let so = unpacked
        .dir
        .join("binaries/linux64")
        .join(format!("{}.so", cs.model_identifier));
    let lib = match Library::load(&so) {
        Ok(l) => l,
        Err(e) => {
            ck.push(format!(
                "{at}: {what}: its library binaries/linux64/{}.so: {e}",
                cs.model_identifier
            ));
            return None;
        }
    };
    Some(Loaded {
        name: f.name.clone(),
        path: f.path.clone(),
        md,
        lib,
        unpacked,
    })
}

/// The index of a kind in the [Real, Integer, Boolean] arrays.
pub(crate) fn kind_index(k: Kind) -> usize {
    match k {
        Kind::Real => 0,
        Kind::Integer => 1,
        Kind::Boolean | Kind::String => 2,
    }
}
