//! The study description: which FMUs, how they are connected, the communication step and stop
//! time, the start values common to every run, tables for unconnected inputs, the metrics, and
//! the runs (start values by `fmu.variable` name). Every item remembers where it came from
//! (file and line) for the messages of the plan.
//!
//! Sources: a study file in TOML ([`Study::from_toml_file`]), the OSP system structure it may
//! name (`system = "..."`, [`Study::add_osp_system`]), a CSV of runs ([`Runs::from_csv_file`]),
//! or the fields filled in by a program (the Python binding).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::xml::{walk, Lines, Node};

/// Where an item of the study came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Origin {
    /// The file (as given), or what stands for it ("the runs argument").
    pub file: String,
    /// 1-based line, if known.
    pub line: Option<usize>,
}

impl Origin {
    /// An origin with a line.
    pub fn at(file: impl Into<String>, line: usize) -> Origin {
        Origin {
            file: file.into(),
            line: Some(line),
        }
    }

    /// An origin without a line.
    pub fn of(file: impl Into<String>) -> Origin {
        Origin {
            file: file.into(),
            line: None,
        }
    }
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{} line {l}", self.file),
            None => write!(f, "{}", self.file),
        }
    }
}

/// A value as given, before the plan converts it to the variable's type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    /// A string value of a String variable, as typed (TOML, OSP `<String>`).
    String(String),
    /// Text to be read as the variable's type (a CSV cell).
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "\"{s}\""),
            Value::Text(s) => write!(f, "{s}"),
        }
    }
}

/// `fmu.variable`.
#[derive(Clone, Debug, PartialEq)]
pub struct VarRef {
    pub fmu: String,
    pub variable: String,
}

impl VarRef {
    /// Splits `fmu.variable` at the first dot (variable names may hold dots, FMU names not).
    pub fn parse(s: &str) -> Result<VarRef, String> {
        match s.split_once('.') {
            Some((f, v)) if !f.is_empty() && !v.is_empty() => Ok(VarRef {
                fmu: f.to_string(),
                variable: v.to_string(),
            }),
            _ => Err(format!("\"{s}\" is not of the form fmu.variable")),
        }
    }
}

impl fmt::Display for VarRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.fmu, self.variable)
    }
}

/// An FMU of the study: its name in the study and its archive (.fmu) or unpacked directory.
#[derive(Clone, Debug)]
pub struct FmuSpec {
    pub name: String,
    pub path: PathBuf,
    pub origin: Origin,
}

/// An output of one FMU feeding an input of another.
#[derive(Clone, Debug)]
pub struct Connection {
    pub from: VarRef,
    pub to: VarRef,
    pub origin: Origin,
}

/// A start value.
#[derive(Clone, Debug)]
pub struct Assignment {
    pub var: VarRef,
    pub value: Value,
    pub origin: Origin,
}

/// How an input table is read between its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear between the points.
    Linear,
    /// Each point's value held until the next point.
    Hold,
}

/// A Real input that no connection drives, given as a table of time and value. Before the
/// first point the first value holds, after the last the last.
#[derive(Clone, Debug)]
pub struct InputTable {
    pub var: VarRef,
    pub time: Vec<f64>,
    pub value: Vec<f64>,
    pub interpolation: Interpolation,
    pub origin: Origin,
}

/// What a metric folds over the communication points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MetricKind {
    Max,
    Min,
    /// The largest absolute value.
    MaxAbs,
    /// sqrt(sum v^2 / count).
    Rms,
    /// sum v / count.
    Mean,
    /// The value at the stop time.
    Final,
    /// h times the number of communication points t_1..t_n where a Boolean output is true.
    TimeTrue,
    /// Likewise where it is false.
    TimeFalse,
}

impl MetricKind {
    /// The kind by its name in a study (max, min, max_abs, rms, mean, final, time_true,
    /// time_false).
    pub fn parse(s: &str) -> Option<MetricKind> {
        Some(match s {
            "max" => MetricKind::Max,
            "min" => MetricKind::Min,
            "max_abs" => MetricKind::MaxAbs,
            "rms" => MetricKind::Rms,
            "mean" => MetricKind::Mean,
            "final" => MetricKind::Final,
            "time_true" => MetricKind::TimeTrue,
            "time_false" => MetricKind::TimeFalse,
            _ => return None,
        })
    }

    /// The name of the kind.
    pub fn name(self) -> &'static str {
        match self {
            MetricKind::Max => "max",
            MetricKind::Min => "min",
            MetricKind::MaxAbs => "max_abs",
            MetricKind::Rms => "rms",
            MetricKind::Mean => "mean",
            MetricKind::Final => "final",
            MetricKind::TimeTrue => "time_true",
            MetricKind::TimeFalse => "time_false",
        }
    }
}

/// The names of the metric kinds, for messages.
pub const METRIC_KINDS: &str = "max, min, max_abs, rms, mean, final, time_true, time_false";

/// One metric of each run.
#[derive(Clone, Debug)]
pub struct Metric {
    /// Its column in the results.
    pub name: String,
    pub var: VarRef,
    pub kind: MetricKind,
    pub origin: Origin,
}

/// Decimated time series: the variables at every `every`-th communication point (t_0 first).
#[derive(Clone, Debug)]
pub struct Series {
    pub variables: Vec<(VarRef, Origin)>,
    pub every: usize,
}

/// A whole study but its runs.
#[derive(Clone, Debug, Default)]
pub struct Study {
    pub fmus: Vec<FmuSpec>,
    pub connections: Vec<Connection>,
    pub start_time: Option<f64>,
    pub step: Option<f64>,
    pub stop_time: Option<f64>,
    /// Where the times were given (for the messages about them).
    pub times_origin: Origin,
    /// Start values of every run, in order (a later one of the same variable wins).
    pub start: Vec<Assignment>,
    pub inputs: Vec<InputTable>,
    pub metrics: Vec<Metric>,
    pub series: Option<Series>,
    /// Wall-clock seconds a run may take; it is stopped and reported when over.
    pub time_limit: Option<f64>,
    /// Worker threads (default: the available parallelism).
    pub threads: Option<usize>,
    /// loggingOn of fmi2Instantiate (off by default: the FMUs' error messages are usually
    /// logged regardless).
    pub debug_logging: bool,
    /// Runs given in the study file itself.
    pub runs: Option<Runs>,
}

/// The runs: one row of start values per run, columns named `fmu.variable`; an empty cell
/// leaves the variable at the study's start value (or the FMU's).
#[derive(Clone, Debug, Default)]
pub struct Runs {
    pub columns: Vec<(VarRef, Origin)>,
    pub rows: Vec<RunRow>,
}

/// One run.
#[derive(Clone, Debug, Default)]
pub struct RunRow {
    /// What the run is called in messages and results (the CSV's line number, or an index).
    pub label: String,
    pub origin: Origin,
    pub cells: Vec<Option<Value>>,
}

// ---------------------------------------------------------------------------------------------
// The TOML file.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    system: Option<Spanned<String>>,
    #[serde(default)]
    fmu: Vec<RawFmu>,
    #[serde(default)]
    connection: Vec<RawConnection>,
    start_time: Option<f64>,
    step: Option<f64>,
    stop_time: Option<Spanned<f64>>,
    time_limit: Option<f64>,
    threads: Option<usize>,
    debug_logging: Option<bool>,
    #[serde(default)]
    start: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    input: Vec<RawInput>,
    #[serde(default)]
    metric: Vec<RawMetric>,
    series: Option<RawSeries>,
    #[serde(default)]
    run: Vec<BTreeMap<Spanned<String>, Spanned<toml::Value>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFmu {
    name: Spanned<String>,
    path: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConnection {
    from: Spanned<String>,
    to: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInput {
    variable: Spanned<String>,
    time: Vec<f64>,
    value: Vec<f64>,
    interpolation: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMetric {
    name: Option<String>,
    variable: Spanned<String>,
    kind: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSeries {
    variables: Vec<Spanned<String>>,
    every: Option<usize>,
}

fn toml_value(v: &toml::Value) -> Result<Value, String> {
    Ok(match v {
        toml::Value::Float(x) => Value::Real(*x),
        toml::Value::Integer(i) => Value::Integer(*i),
        toml::Value::Boolean(b) => Value::Boolean(*b),
        toml::Value::String(s) => Value::String(s.clone()),
        other => return Err(format!("{other:?} is not a number, a Boolean or a string")),
    })
}

/// A list of problems, each "where: what".
#[derive(Clone, Debug, PartialEq)]
pub struct Problems(pub Vec<String>);

impl fmt::Display for Problems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Problems {}

impl From<String> for Problems {
    fn from(s: String) -> Problems {
        Problems(vec![s])
    }
}

fn resolve(base: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

impl Study {
    /// Reads a study file (TOML). Paths in it are relative to its directory; a `system` file
    /// is read too (its FMUs, connections, initial values and times come first, the study's
    /// own entries after them: an `[[fmu]]` of a system's simulator name replaces its path).
    pub fn from_toml_file(path: &Path) -> Result<Study, Problems> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the study file: {e}", path.display()))?;
        Study::from_toml(&text, path)
    }

    /// Parses the text of a study file named `path` (for messages and relative paths).
    pub fn from_toml(text: &str, path: &Path) -> Result<Study, Problems> {
        let file = path.display().to_string();
        let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let raw: RawStudy = toml::from_str(text).map_err(|e| {
            format!(
                "{file}: {}",
                e.to_string().trim_end().replace('\n', "\n    ")
            )
        })?;
        let lines = Lines::new(text);
        let at = |span: std::ops::Range<usize>| Origin::at(file.clone(), lines.line(span.start));
        let mut problems = Vec::new();
        let mut study = Study::default();
        if let Some(sys) = &raw.system {
            let p = resolve(&base, sys.get_ref());
            if let Err(e) = study.add_osp_system(&p) {
                problems.extend(
                    e.0.into_iter()
                        .map(|m| format!("{} (named at {}): {m}", p.display(), at(sys.span()))),
                );
            }
        }
        for f in &raw.fmu {
            let origin = at(f.name.span());
            let path = resolve(&base, &f.path);
            match study.fmus.iter_mut().find(|g| &g.name == f.name.get_ref()) {
                Some(g) => {
                    g.path = path;
                    g.origin = origin;
                }
                None => study.fmus.push(FmuSpec {
                    name: f.name.get_ref().clone(),
                    path,
                    origin,
                }),
            }
        }
        let var = |s: &Spanned<String>, problems: &mut Vec<String>| match VarRef::parse(s.get_ref())
        {
            Ok(v) => Some(v),
            Err(e) => {
                problems.push(format!("{}: {e}", at(s.span())));
                None
            }
        };
        for c in &raw.connection {
            let origin = at(c.from.span());
            let to = Spanned::new(c.from.span(), c.to.clone());
            if let (Some(from), Some(to)) = (var(&c.from, &mut problems), var(&to, &mut problems)) {
                study.connections.push(Connection { from, to, origin });
            }
        }
        if raw.start_time.is_some() || raw.step.is_some() || raw.stop_time.is_some() {
            study.times_origin = raw
                .stop_time
                .as_ref()
                .map_or_else(|| Origin::of(file.clone()), |s| at(s.span()));
        }
        study.start_time = raw.start_time.or(study.start_time);
        study.step = raw.step.or(study.step);
        study.stop_time = raw.stop_time.map(|s| *s.get_ref()).or(study.stop_time);
        study.time_limit = raw.time_limit;
        study.threads = raw.threads;
        study.debug_logging = raw.debug_logging.unwrap_or(false);
        let mut start: Vec<_> = raw.start.iter().collect();
        start.sort_by_key(|(k, _)| k.span().start);
        for (k, v) in start {
            let Some(var) = var(k, &mut problems) else {
                continue;
            };
            match toml_value(v.get_ref()) {
                Ok(value) => study.start.push(Assignment {
                    var,
                    value,
                    origin: at(k.span()),
                }),
                Err(e) => problems.push(format!("{}: {}: {e}", at(v.span()), k.get_ref())),
            }
        }
        for t in &raw.input {
            let Some(v) = var(&t.variable, &mut problems) else {
                continue;
            };
            let interpolation = match t.interpolation.as_deref() {
                None | Some("linear") => Interpolation::Linear,
                Some("hold") => Interpolation::Hold,
                Some(o) => {
                    problems.push(format!(
                        "{}: input {}: interpolation \"{o}\" is neither \"linear\" nor \"hold\"",
                        at(t.variable.span()),
                        t.variable.get_ref()
                    ));
                    continue;
                }
            };
            study.inputs.push(InputTable {
                var: v,
                time: t.time.clone(),
                value: t.value.clone(),
                interpolation,
                origin: at(t.variable.span()),
            });
        }
        for m in &raw.metric {
            let origin = at(m.variable.span());
            let Some(v) = var(&m.variable, &mut problems) else {
                continue;
            };
            let Some(kind) = MetricKind::parse(&m.kind) else {
                problems.push(format!(
                    "{origin}: metric of {}: kind \"{}\" is none of {METRIC_KINDS}",
                    m.variable.get_ref(),
                    m.kind
                ));
                continue;
            };
            let name = m
                .name
                .clone()
                .unwrap_or_else(|| format!("{}:{}", v, kind.name()));
            study.metrics.push(Metric {
                name,
                var: v,
                kind,
                origin,
            });
        }
        if let Some(s) = &raw.series {
            let mut vars = Vec::new();
            for n in &s.variables {
                if let Some(v) = var(n, &mut problems) {
                    vars.push((v, at(n.span())));
                }
            }
            study.series = Some(Series {
                variables: vars,
                every: s.every.unwrap_or(1),
            });
        }
        if !raw.run.is_empty() {
            let mut runs = Runs::default();
            for (i, r) in raw.run.iter().enumerate() {
                let mut entries: Vec<_> = r.iter().collect();
                entries.sort_by_key(|(k, _)| k.span().start);
                let origin = entries
                    .first()
                    .map_or_else(|| Origin::of(file.clone()), |(k, _)| at(k.span()));
                let mut row = RunRow {
                    label: format!("{}", i + 1),
                    origin,
                    cells: vec![None; runs.columns.len()],
                };
                for (k, v) in entries {
                    let Some(var) = var(k, &mut problems) else {
                        continue;
                    };
                    let col = match runs.columns.iter().position(|(c, _)| *c == var) {
                        Some(c) => c,
                        None => {
                            runs.columns.push((var, at(k.span())));
                            row.cells.push(None);
                            runs.columns.len() - 1
                        }
                    };
                    match toml_value(v.get_ref()) {
                        Ok(value) => row.cells[col] = Some(value),
                        Err(e) => problems.push(format!("{}: {}: {e}", at(v.span()), k.get_ref())),
                    }
                }
                runs.rows.push(row);
            }
            let n = runs.columns.len();
            for r in &mut runs.rows {
                r.cells.resize(n, None);
            }
            study.runs = Some(runs);
        }
        if problems.is_empty() {
            Ok(study)
        } else {
            Err(Problems(problems))
        }
    }

    /// Adds an OSP system structure (OspSystemStructure.xml): its simulators as FMUs (sources
    /// relative to the file), its variable connections, its initial values as start values, and
    /// its StartTime and BaseStepSize.
    pub fn add_osp_system(&mut self, path: &Path) -> Result<(), Problems> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read it: {e}"))?;
        let file = path.display().to_string();
        let base = path.parent().unwrap_or(Path::new(""));
        let mut problems = Vec::new();
        let mut stack: Vec<String> = Vec::new();
        let mut simulator: Option<String> = None;
        let mut initial: Option<(String, usize)> = None;
        let mut conn: Vec<(VarRef, usize)> = Vec::new();
        let mut start_time = None;
        let mut step = None;
        let mut time_line = 0;
        let mut root = false;
        walk(&text, |node| {
            match node {
                Node::Open(e) => {
                    let parent = stack.last().map(String::as_str);
                    match (parent, e.name.as_str()) {
                        (None, "OspSystemStructure") => root = true,
                        (Some("Simulators"), "Simulator") => {
                            let name = e.attr("name").unwrap_or("").to_string();
                            match e.attr("source") {
                                Some(src) => self.fmus.push(FmuSpec {
                                    name: name.clone(),
                                    path: resolve(base, src),
                                    origin: Origin::at(file.clone(), e.line),
                                }),
                                None => problems.push(format!(
                                    "line {}: simulator {name} has no source",
                                    e.line
                                )),
                            }
                            simulator = Some(name);
                        }
                        (Some("InitialValues"), "InitialValue") => {
                            initial = e.attr("variable").map(|v| (v.to_string(), e.line));
                        }
                        (Some("InitialValue"), t) => {
                            if let (Some(sim), Some((var, line))) = (&simulator, &initial) {
                                let v = e.attr("value").unwrap_or("");
                                let value = match t {
                                    "Real" => v.trim().parse().map(Value::Real).ok(),
                                    "Integer" => v.trim().parse().map(Value::Integer).ok(),
                                    "Boolean" => match v.trim() {
                                        "true" | "1" => Some(Value::Boolean(true)),
                                        "false" | "0" => Some(Value::Boolean(false)),
                                        _ => None,
                                    },
                                    "String" => Some(Value::String(v.to_string())),
                                    _ => None,
                                };
                                match value {
                                    Some(value) => self.start.push(Assignment {
                                        var: VarRef {
                                            fmu: sim.clone(),
                                            variable: var.clone(),
                                        },
                                        value,
                                        origin: Origin::at(file.clone(), *line),
                                    }),
                                    None => problems.push(format!(
                                        "line {}: {sim}.{var}: <{t} value=\"{v}\"/> is not a value of that type",
                                        e.line
                                    )),
                                }
                            }
                        }
                        (Some("VariableConnection"), "Variable") => {
                            let sim = e.attr("simulator").unwrap_or("").to_string();
                            let name = e.attr("name").unwrap_or("").to_string();
                            conn.push((
                                VarRef {
                                    fmu: sim,
                                    variable: name,
                                },
                                e.line,
                            ));
                        }
                        (Some("OspSystemStructure"), "StartTime" | "BaseStepSize") => {
                            time_line = e.line;
                        }
                        (Some("Connections"), other)
                            if other != "VariableConnection" =>
                        {
                            problems.push(format!(
                                "line {}: {other}: only VariableConnection is supported",
                                e.line
                            ));
                        }
                        _ => {}
                    }
                    stack.push(e.name.clone());
                }
                Node::Close(name) => {
                    stack.pop();
                    match name {
                        "Simulator" => simulator = None,
                        "InitialValue" => initial = None,
                        "VariableConnection" => {
                            if conn.len() == 2 {
                                let (to, _) = conn.pop().unwrap();
                                let (from, line) = conn.pop().unwrap();
                                self.connections.push(Connection {
                                    from,
                                    to,
                                    origin: Origin::at(file.clone(), line),
                                });
                            } else {
                                problems.push(format!(
                                    "a VariableConnection of {} variables, not 2",
                                    conn.len()
                                ));
                            }
                            conn.clear();
                        }
                        _ => {}
                    }
                }
            }
            Ok(())
        })
        .map_err(|e| Problems(vec![e]))?;
        // The two times are element texts, which the walk does not report: read them apart.
        for (tag, slot) in [("StartTime", &mut start_time), ("BaseStepSize", &mut step)] {
            if let Some(v) = element_text(&text, tag) {
                match v.trim().parse::<f64>() {
                    Ok(x) => *slot = Some(x),
                    Err(_) => {
                        problems.push(format!("line {time_line}: {tag} \"{v}\" is not a number"))
                    }
                }
            }
        }
        if !root {
            problems.push("no OspSystemStructure element".into());
        }
        if start_time.is_some() || step.is_some() {
            self.times_origin = Origin::of(file.clone());
        }
        self.start_time = start_time.or(self.start_time);
        self.step = step.or(self.step);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(Problems(problems))
        }
    }
}

/// The text of the first `<tag>...</tag>` (or a prefixed `<x:tag>`), if any.
fn element_text<'a>(text: &'a str, tag: &str) -> Option<&'a str> {
    let open = format!("{tag}>");
    let mut from = 0;
    while let Some(i) = text[from..].find(&open) {
        let at = from + i;
        let before = &text[..at];
        let lt = before.rfind('<')?;
        let name = &text[lt + 1..at];
        if !name.starts_with('/') && (name.is_empty() || name.ends_with(':')) {
            let start = at + open.len();
            let end = text[start..].find('<')? + start;
            return Some(&text[start..end]);
        }
        from = at + open.len();
    }
    None
}

impl Runs {
    /// Reads a CSV of runs: a header of `fmu.variable` names, then one run per line; each run
    /// is labelled with its line number.
    pub fn from_csv_file(path: &Path) -> Result<Runs, Problems> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the runs: {e}", path.display()))?;
        Runs::from_csv(&text, &path.display().to_string())
    }

    /// Parses CSV text whose messages name `file`.
    pub fn from_csv(text: &str, file: &str) -> Result<Runs, Problems> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let mut problems = Vec::new();
        let headers = reader
            .headers()
            .map_err(|e| format!("{file}: {e}"))?
            .clone();
        // Lines from byte offsets (the reader's own line count is off after "\r\n").
        let lines = Lines::new(text);
        // (a record read after "\r\n" may start at the "\n": the line is that of the first
        // byte that is not a line end)
        let line_of = |p: Option<&csv::Position>| {
            p.map_or(0, |p| {
                let at = p.byte() as usize;
                let skip = text.as_bytes()[at.min(text.len())..]
                    .iter()
                    .take_while(|&&b| b == b'\r' || b == b'\n')
                    .count();
                lines.line(at + skip)
            })
        };
        // The header: the first line that is neither empty nor a comment.
        let header_line = text
            .lines()
            .position(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .map_or(1, |i| i + 1);
        let mut runs = Runs::default();
        for (i, h) in headers.iter().enumerate() {
            match VarRef::parse(h) {
                Ok(v) => {
                    if runs.columns.iter().any(|(c, _)| *c == v) {
                        problems.push(format!(
                            "{file} line {header_line}: column {h} appears twice"
                        ));
                    }
                    runs.columns.push((v, Origin::at(file, header_line)));
                }
                Err(e) => {
                    problems.push(format!("{file} line {header_line}: column {}: {e}", i + 1))
                }
            }
        }
        for rec in reader.records() {
            let rec = match rec {
                Ok(r) => r,
                Err(e) => {
                    let line = line_of(e.position());
                    problems.push(format!("{file} line {line}: {e}"));
                    continue;
                }
            };
            let line = line_of(rec.position());
            if rec.len() != runs.columns.len() {
                problems.push(format!(
                    "{file} line {line}: {} fields, the header has {}",
                    rec.len(),
                    runs.columns.len()
                ));
                continue;
            }
            runs.rows.push(RunRow {
                label: line.to_string(),
                origin: Origin::at(file, line),
                cells: rec
                    .iter()
                    .map(|c| (!c.is_empty()).then(|| Value::Text(c.to_string())))
                    .collect(),
            });
        }
        if problems.is_empty() {
            Ok(runs)
        } else {
            Err(Problems(problems))
        }
    }
}
