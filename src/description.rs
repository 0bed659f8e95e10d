//! modelDescription.xml and documentation/index.html, generated from a model's variable table
//! (serde structs written with quick-xml), and the GUID, a hash of the description's content.
//!
//! The ModelStructure's dependencies are measured, not declared: the model is probed through
//! its own table (start values, inputs, getters) in each of its structural variants, so they
//! cannot drift from the code.

use crate::fmi2::instance::LOG_CATEGORIES;
use crate::fmi2::serial::fnv1a64;
use crate::fmi2::{Mode, Model};
use crate::variables::{Access, BaseType, Causality, Initial, Variability, Variable};
use serde::Serialize;

pub mod dependencies;
pub mod fmi3;
pub use dependencies::{Dependencies, DependencyKind};

/// A ModelStructure unknown (its table index) with the knowns it depends on (table indices).
pub(crate) type Unknown = (usize, Vec<(usize, DependencyKind)>);

/// The root element, shared by both versions: the attributes they have in common, with the
/// version's own interface elements, variables and structure. The children stand in the order
/// both schemas give them.
#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
pub(crate) struct Fmd<V, S> {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    pub model_name: &'static str,
    /// FMI 2.0.
    #[serde(rename = "@guid", skip_serializing_if = "Option::is_none")]
    pub guid: Option<String>,
    /// FMI 3.0.
    #[serde(
        rename = "@instantiationToken",
        skip_serializing_if = "Option::is_none"
    )]
    pub token: Option<String>,
    #[serde(rename = "@description")]
    pub description: &'static str,
    #[serde(rename = "@author")]
    pub author: &'static str,
    #[serde(rename = "@version")]
    pub version: &'static str,
    #[serde(rename = "@copyright")]
    pub copyright: &'static str,
    #[serde(rename = "@license")]
    pub license: &'static str,
    #[serde(rename = "@generationTool")]
    pub generation_tool: String,
    #[serde(
        rename = "@generationDateAndTime",
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    pub naming: &'static str,
    /// FMI 2.0 (FMI 3.0 lists the event indicators in its ModelStructure).
    #[serde(
        rename = "@numberOfEventIndicators",
        skip_serializing_if = "Option::is_none"
    )]
    pub event_indicators: Option<usize>,
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Attributes,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Attributes,
    #[serde(rename = "UnitDefinitions")]
    pub units: UnitDefs,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    pub type_definitions: Option<TypeDefs>,
    #[serde(rename = "LogCategories")]
    pub log_categories: LogCats,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    pub variables: V,
    #[serde(rename = "ModelStructure")]
    pub structure: S,
}

/// An element with attributes only, given as (name, value): the interface elements, whose
/// capability flags differ between the versions.
pub(crate) struct Attributes(pub Vec<(&'static str, String)>);

impl Serialize for Attributes {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Attributes", self.0.len())?;
        for (name, value) in &self.0 {
            st.serialize_field(name, value)?;
        }
        st.end()
    }
}

impl Attributes {
    /// `modelIdentifier` and then the flags, each `(attribute, value)`.
    pub(crate) fn interface(id: &str, flags: &[(&'static str, &dyn ToString)]) -> Self {
        let mut a = vec![("@modelIdentifier", id.to_string())];
        a.extend(flags.iter().map(|(n, v)| (*n, v.to_string())));
        Attributes(a)
    }
}

/// TypeDefinitions (FMI 3.0: the switches' EnumerationTypes).
#[derive(Serialize)]
pub(crate) struct TypeDefs {
    #[serde(rename = "EnumerationType")]
    pub enumerations: Vec<EnumerationTypeX>,
}

/// An EnumerationType with its Items.
#[derive(Serialize)]
pub(crate) struct EnumerationTypeX {
    #[serde(rename = "@name")]
    pub name: &'static str,
    #[serde(rename = "Item")]
    pub items: Vec<ItemX>,
}

/// An Item of an EnumerationType.
#[derive(Serialize)]
pub(crate) struct ItemX {
    #[serde(rename = "@name")]
    pub name: &'static str,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description")]
    pub description: &'static str,
}

#[derive(Serialize)]
pub(crate) struct UnitDefs {
    #[serde(rename = "Unit")]
    units: Vec<UnitX>,
}

#[derive(Serialize)]
struct UnitX {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnitX,
    #[serde(rename = "DisplayUnit")]
    display: Vec<DisplayUnitX>,
}

#[derive(Serialize)]
struct BaseUnitX {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none")]
    a: Option<i32>,
    #[serde(rename = "@K", skip_serializing_if = "Option::is_none")]
    k: Option<i32>,
    #[serde(rename = "@mol", skip_serializing_if = "Option::is_none")]
    mol: Option<i32>,
    #[serde(rename = "@cd", skip_serializing_if = "Option::is_none")]
    cd: Option<i32>,
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    rad: Option<i32>,
}

#[derive(Serialize)]
struct DisplayUnitX {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: f64,
    #[serde(rename = "@offset", skip_serializing_if = "is_zero")]
    offset: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

#[derive(Serialize)]
pub(crate) struct LogCats {
    #[serde(rename = "Category")]
    pub categories: Vec<CategoryX>,
}

#[derive(Serialize)]
pub(crate) struct CategoryX {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    pub description: String,
}

#[derive(Serialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariableX>,
}

#[derive(Serialize)]
struct ScalarVariableX {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<RealX>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerX>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<BooleanX>,
}

#[derive(Serialize)]
struct RealX {
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    derivative: Option<usize>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
}

#[derive(Serialize)]
struct IntegerX {
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<i32>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<i32>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i32>,
}

#[derive(Serialize)]
struct BooleanX {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<bool>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: UnknownList,
    #[serde(rename = "Derivatives", skip_serializing_if = "UnknownList::is_empty")]
    derivatives: UnknownList,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: UnknownList,
}

#[derive(Serialize)]
struct UnknownList {
    #[serde(rename = "Unknown")]
    unknowns: Vec<UnknownX>,
}

impl UnknownList {
    fn is_empty(&self) -> bool {
        self.unknowns.is_empty()
    }
}

/// One unknown of a ModelStructure list: FMI 2.0 names it by its index in ModelVariables
/// (`index`), FMI 3.0 by its value reference (`valueReference`).
pub(crate) struct UnknownX {
    pub key: &'static str,
    pub id: usize,
    pub dependencies: String,
    pub kinds: String,
}

impl Serialize for UnknownX {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Unknown", 3)?;
        st.serialize_field(self.key, &self.id)?;
        st.serialize_field("@dependencies", &self.dependencies)?;
        st.serialize_field("@dependenciesKind", &self.kinds)?;
        st.end()
    }
}

impl UnknownX {
    /// The unknown `id` (after `key`) with its dependencies, each known named by `known`.
    pub(crate) fn new(
        key: &'static str,
        id: usize,
        deps: &[(usize, DependencyKind)],
        known: impl Fn(usize) -> usize,
    ) -> Self {
        let join = |f: &dyn Fn(&(usize, DependencyKind)) -> String| {
            deps.iter().map(f).collect::<Vec<_>>().join(" ")
        };
        UnknownX {
            key,
            id,
            dependencies: join(&|(k, _)| known(*k).to_string()),
            kinds: join(&|(_, kind)| kind.name().to_string()),
        }
    }
}

pub(crate) fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

pub(crate) fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Calculated => "calculated",
    }
}

/// A value read as f64 (enumerations and Booleans as numbers).
fn read<M: Model>(m: &M, v: &Variable<M>) -> f64 {
    match v.access {
        Access::Real(g, _) => g(m),
        Access::Boolean(g, _) => g(m) as i32 as f64,
        Access::Enumeration(_, g, _) | Access::Integer(g, _) => g(m) as f64,
    }
}

fn write<M: Model>(m: &mut M, v: &Variable<M>, x: f64) {
    match v.access {
        Access::Real(_, Some(s)) => s(m, x),
        Access::Enumeration(_, _, Some(s)) | Access::Integer(_, Some(s)) => s(m, x as i32),
        Access::Boolean(_, Some(s)) => s(m, x != 0.0),
        _ => panic!("{} is not settable", v.name),
    }
}

fn by_name<M: Model>(name: &str) -> &'static Variable<M> {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// A perturbed value of a known: enumerations switch to another item; numbers move by a
/// relative and an absolute part (so a zero moves too, and lengths stay positive).
fn perturbed<M: Model>(v: &Variable<M>, x: f64, scale: f64) -> f64 {
    match v.access {
        Access::Enumeration(e, _, _) => e
            .items
            .iter()
            .map(|i| i.value as f64)
            .find(|&i| i != x)
            .unwrap_or(x),
        _ => x * (1.0 + 0.5 * scale) + 0.01 * scale,
    }
}

fn updated<M: Model>(mut m: M) -> M {
    m.update()
        .unwrap_or_else(|e| panic!("dependency probe refused: {e}"));
    m
}

fn probe_base<M: Model>(
    probe: &[(&'static str, f64)],
    tweak: impl Fn(&Variable<M>) -> Option<f64>,
) -> M {
    let mut m = M::new();
    for v in M::variables() {
        // Distinct non-zero inputs and initial values, so that no dependency hides behind a
        // zero (a damper behind a zero rate, say).
        let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
        if settable && v.base_type() == BaseType::Real && read(&m, v) == 0.0 {
            write(&mut m, v, 1e-3 * (1.0 + 0.1 * v.vr as f64));
        }
    }
    for (name, x) in probe {
        write(&mut m, by_name::<M>(name), *x);
    }
    for v in M::variables() {
        if let Some(x) = tweak(v) {
            write(&mut m, v, x);
        }
    }
    m
}

struct Sensitivity {
    depends: bool,
    linear: bool,
    slope: f64,
}

/// How unknown `u` of `base` responds to known `k` (perturbed by `deltas`), after `prepare`.
fn sensitivity<M: Model>(
    base: &M,
    u: &Variable<M>,
    k: &Variable<M>,
    deltas: &[f64],
    prepare: &dyn Fn(M) -> M,
) -> Sensitivity {
    let x0 = read(base, k);
    let f0 = read(base, u);
    let mut values = vec![f0];
    let mut slopes = vec![];
    // An enumeration is tried at every other item; numbers at the given offsets.
    let trials: Vec<f64> = match k.access {
        Access::Enumeration(e, _, _) => e
            .items
            .iter()
            .map(|i| i.value as f64)
            .filter(|&v| v != x0)
            .collect(),
        _ => deltas.iter().map(|d| x0 + d).collect(),
    };
    for x in trials {
        let mut m = base.clone();
        write(&mut m, k, x);
        // A switch's other item may make a set the model refuses (coupling = thesis with
        // unilateral contact): nothing depends on it there.
        if matches!(k.access, Access::Enumeration(..)) && m.update().is_err() {
            continue;
        }
        let m = prepare(m);
        let f = read(&m, u);
        values.push(f);
        slopes.push((f - f0) / (x - x0));
    }
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let depends = values.iter().any(|v| (v - f0).abs() > 1e-10 * scale);
    let real = matches!(k.access, Access::Real(..)) && matches!(u.access, Access::Real(..));
    let s0 = slopes.first().copied().unwrap_or(0.0);
    let linear = real
        && slopes
            .iter()
            .all(|s| (s - s0).abs() <= 1e-7 * s0.abs().max(1e-300));
    Sensitivity {
        depends,
        linear,
        slope: s0,
    }
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The 1-based index of the state whose derivative is the variable `name`, if it is one.
pub(crate) fn derivative_of<M: Model>(name: &str) -> Option<usize> {
    let (state, _) = M::states().iter().find(|s| s.1 == name)?;
    Some(M::variables().iter().position(|v| v.name == *state)? + 1)
}

/// The table index of continuous state j.
pub(crate) fn state_index<M: Model>(j: usize) -> usize {
    let name = M::states()[j].0;
    M::variables()
        .iter()
        .position(|v| v.name == name)
        .expect("a state of the table")
}

/// How unknown `u` of `base` (in Continuous-Time Mode) responds to continuous state j.
fn state_sensitivity<M: Model>(base: &M, u: &Variable<M>, j: usize, deltas: &[f64]) -> Sensitivity {
    let mut x = vec![0.0; M::states().len()];
    base.continuous_states(&mut x);
    let x0 = x[j];
    let f0 = read(base, u);
    let mut values = vec![f0];
    let mut slopes = vec![];
    for d in deltas {
        let mut m = base.clone();
        x[j] = x0 + d * 1e-2;
        m.set_continuous_states(&x);
        let f = read(&updated(m), u);
        values.push(f);
        slopes.push((f - f0) / (x[j] - x0));
    }
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let depends = values.iter().any(|v| (v - f0).abs() > 1e-10 * scale);
    let s0 = slopes[0];
    let linear = slopes
        .iter()
        .all(|s| (s - s0).abs() <= 1e-7 * s0.abs().max(1e-300));
    Sensitivity {
        depends,
        linear,
        slope: s0,
    }
}

/// A known of the ModelStructure: an input, or (model exchange) a continuous state.
#[derive(Clone, Copy)]
enum Known {
    Input(usize),
    State(usize),
}

/// The Outputs' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn output_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    // An output that is a state is a known itself: it depends on nothing.
    let states: Vec<usize> = (0..M::states().len()).map(state_index::<M>).collect();
    let outputs: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Output)
        .collect();
    let deps = unknown_dependencies::<M>(&outputs);
    deps.into_iter()
        .map(|(o, d)| (o, if states.contains(&o) { vec![] } else { d }))
        .collect()
}

/// The Derivatives' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn derivative_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    let derivatives: Vec<usize> = M::states()
        .iter()
        .map(|(_, d)| {
            vars.iter()
                .position(|v| v.name == *d)
                .expect("a derivative")
        })
        .collect();
    unknown_dependencies::<M>(&derivatives)
}

/// The table indices of the event indicators, in the order of the event-indicator vector.
pub(crate) fn event_indicator_indices<M: Model>() -> Vec<usize> {
    M::event_indicator_variables()
        .iter()
        .map(|name| {
            M::variables()
                .iter()
                .position(|v| v.name == *name)
                .expect("an event indicator of the table")
        })
        .collect()
}

/// The event indicators' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn event_indicator_dependencies<M: Model>() -> Vec<Unknown> {
    unknown_dependencies::<M>(&event_indicator_indices::<M>())
}

/// `m` initialised at time 0 and in Continuous-Time Mode, its values current.
fn continuous_time<M: Model>(mut m: M) -> M {
    m.set_mode(Mode::Event);
    m.exit_initialization(0.0)
        .unwrap_or_else(|e| panic!("dependency probe refused: {e}"));
    m.set_mode(Mode::ContinuousTime);
    updated(m)
}

/// Which of `unknowns` depend on the time itself (FMI 3.0's independent variable, a known
/// there), in Continuous-Time Mode with the states and inputs held.
pub(crate) fn time_dependent<M: Model>(unknowns: &[usize]) -> Vec<bool> {
    let vars = M::variables();
    let mut depends = vec![false; unknowns.len()];
    for probe in M::dependency_probes() {
        let base = continuous_time(probe_base::<M>(&probe, |_| None));
        for t in [0.25, 0.5, 1.0] {
            let mut m = base.clone();
            m.set_time(t);
            let m = updated(m);
            for (d, &u) in depends.iter_mut().zip(unknowns) {
                let (a, b) = (read(&base, &vars[u]), read(&m, &vars[u]));
                *d |= (a - b).abs() > 1e-10 * a.abs().max(b.abs());
            }
        }
    }
    depends
}

/// The dependencies of `unknowns` on the inputs and continuous states in Continuous-Time Mode
/// (where an input is a continuous signal with the states held, the same map as an input set at
/// a co-simulation communication point), with their kinds.
fn unknown_dependencies<M: Model>(unknowns: &[usize]) -> Vec<Unknown> {
    let vars = M::variables();
    let outputs = unknowns;
    let mut knowns: Vec<(usize, Known)> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Input)
        .map(|i| (i, Known::Input(i)))
        .collect();
    knowns.extend((0..M::states().len()).map(|j| (state_index::<M>(j), Known::State(j))));
    knowns.sort_by_key(|k| k.0);
    let inputs: Vec<usize> = knowns.iter().map(|k| k.0).collect();
    let init = continuous_time::<M>;
    let sens = |base: &M, o: usize, b: usize, deltas: &[f64]| match knowns[b].1 {
        Known::Input(k) => sensitivity(base, &vars[o], &vars[k], deltas, &updated),
        Known::State(j) => state_sensitivity(base, &vars[o], j, deltas),
    };
    let scaled = |var: Variability| {
        move |v: &Variable<M>| {
            (v.causality == Causality::Parameter
                && v.variability == var
                && v.base_type() == BaseType::Real)
                .then(|| perturbed(v, read(&M::new(), v), 1.0))
        }
    };
    let mut deps: Vec<Vec<Option<DependencyKind>>> = vec![vec![None; inputs.len()]; outputs.len()];
    let mut slopes: Vec<Vec<Option<f64>>> = vec![vec![None; inputs.len()]; outputs.len()];
    let deltas = [1.0, 2.0, -1.0];
    for probe in M::dependency_probes() {
        let base = init(probe_base::<M>(&probe, |_| None));
        let tuned = init(probe_base::<M>(&probe, scaled(Variability::Tunable)));
        let fixed = init(probe_base::<M>(&probe, scaled(Variability::Fixed)));
        for (a, &o) in outputs.iter().enumerate() {
            for b in 0..inputs.len() {
                let s = sens(&base, o, b, &deltas);
                if !s.depends {
                    continue;
                }
                let kind = if !s.linear {
                    DependencyKind::Dependent
                } else if !same(s.slope, sens(&tuned, o, b, &deltas).slope) {
                    DependencyKind::Tunable
                } else if !same(s.slope, sens(&fixed, o, b, &deltas).slope) {
                    DependencyKind::Fixed
                } else {
                    DependencyKind::Constant
                };
                // A slope that differs between structural variants depends on a fixed parameter.
                let kind = match slopes[a][b] {
                    Some(prev) if !same(prev, s.slope) => kind.max(DependencyKind::Fixed),
                    _ => kind,
                };
                slopes[a][b] = Some(s.slope);
                deps[a][b] = Some(deps[a][b].map_or(kind, |d| d.max(kind)));
            }
        }
    }
    outputs
        .iter()
        .zip(deps)
        .map(|(&o, d)| {
            (
                o,
                inputs
                    .iter()
                    .zip(d)
                    .filter_map(|(&k, d)| d.map(|d| (k, d)))
                    .collect(),
            )
        })
        .collect()
}

/// The InitialUnknowns' dependencies on the knowns of initialisation (inputs and parameters).
pub(crate) fn initial_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    // Calculated outputs, calculated parameters, and the states and state derivatives that are
    // calculated: not the other locals (the event indicators), which both versions leave out.
    let state_or_derivative =
        |name: &str| M::states().iter().any(|(s, d)| *s == name || *d == name);
    let unknowns: Vec<usize> = (0..vars.len())
        .filter(|&i| {
            let v = &vars[i];
            v.causality == Causality::CalculatedParameter
                || (v.initial == Initial::Calculated
                    && (v.causality == Causality::Output
                        || (v.causality == Causality::Local && state_or_derivative(v.name))))
        })
        .collect();
    let knowns: Vec<usize> = (0..vars.len())
        .filter(|&i| matches!(vars[i].causality, Causality::Input | Causality::Parameter))
        .collect();
    let mut deps: Vec<Vec<Option<DependencyKind>>> = vec![vec![None; knowns.len()]; unknowns.len()];
    let deltas = [0.5, 1.0];
    for probe in M::dependency_probes() {
        let base = updated(probe_base::<M>(&probe, |_| None));
        for (b, &k) in knowns.iter().enumerate() {
            // The same known against a base where every other Real known moved: a slope that
            // stays is a constant factor.
            let moved = updated(probe_base::<M>(&probe, |v| {
                let i = vars
                    .iter()
                    .position(|w| std::ptr::eq(w, v))
                    .expect("own table");
                (i != k && knowns.contains(&i) && v.base_type() == BaseType::Real)
                    .then(|| perturbed(v, read(&M::new(), v), 0.6))
            }));
            for (a, &u) in unknowns.iter().enumerate() {
                let s = sensitivity(&base, &vars[u], &vars[k], &deltas, &updated);
                if !s.depends {
                    continue;
                }
                let constant = s.linear && {
                    let t = sensitivity(&moved, &vars[u], &vars[k], &deltas, &updated);
                    t.linear && same(s.slope, t.slope)
                };
                let kind = if constant {
                    DependencyKind::Constant
                } else {
                    DependencyKind::Dependent
                };
                deps[a][b] = Some(deps[a][b].map_or(kind, |d| d.max(kind)));
            }
        }
    }
    unknowns
        .iter()
        .zip(deps)
        .map(|(&u, d)| {
            (
                u,
                knowns
                    .iter()
                    .zip(d)
                    .filter_map(|(&k, d)| d.map(|d| (k, d)))
                    .collect(),
            )
        })
        .collect()
}

/// Gives each derived Boolean the union of the dependencies of the variables it is derived
/// from, as "dependent".
pub(crate) fn derived<M: Model>(mut deps: Vec<Unknown>) -> Vec<Unknown> {
    let vars = M::variables();
    let lookup = deps.clone();
    for (u, d) in deps.iter_mut() {
        let like = vars[*u].depends_like;
        if like.is_empty() {
            continue;
        }
        let mut ks: Vec<usize> = lookup
            .iter()
            .filter(|(i, _)| like.contains(&vars[*i].name))
            .flat_map(|(_, d)| d.iter().map(|(k, _)| *k))
            .collect();
        ks.sort_unstable();
        ks.dedup();
        *d = ks
            .into_iter()
            .map(|k| (k, DependencyKind::Dependent))
            .collect();
    }
    deps
}

fn unknown_list(deps: Vec<Unknown>) -> UnknownList {
    UnknownList {
        unknowns: deps
            .into_iter()
            .map(|(i, d)| UnknownX::new("@index", i + 1, &d, |k| k + 1))
            .collect(),
    }
}

/// A variable's description; a switch's names its values ("Joint: 1 = pinned, 2 = compliant").
pub fn variable_description<M>(v: &Variable<M>) -> String {
    match v.access.enumeration() {
        Some(e) => format!("{}: {}", v.description, e.value_names()),
        None => v.description.to_string(),
    }
}

/// The description with the given GUID.
pub fn model_description_with_guid<M: Model>(guid: &str) -> String {
    description_xml::<M>(guid, None)
}

/// The description as the FMU carries it: with `generationDateAndTime` at `epoch` (seconds since
/// 1970 UTC, the commit time), the same GUID as the undated description (the GUID follows the
/// content, not the time).
pub fn model_description_dated<M: Model>(epoch: Option<i64>) -> String {
    description_xml::<M>(M::guid(), epoch.map(date_time_utc))
}

/// `epoch` (seconds since 1970-01-01T00:00:00Z) as an xs:dateTime in UTC, `YYYY-MM-DDThh:mm:ssZ`.
pub fn date_time_utc(epoch: i64) -> String {
    let (days, secs) = (epoch.div_euclid(86_400), epoch.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (proleptic Gregorian, 400-year eras of 146097 days).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs % 3600 / 60,
        secs % 60
    )
}

fn description_xml<M: Model>(guid: &str, date: Option<String>) -> String {
    let start = M::new();
    let variables = M::variables()
        .iter()
        .map(|v| {
            let has_start = v.has_start();
            let mut sv = ScalarVariableX {
                name: v.name,
                vr: v.vr,
                description: variable_description(v),
                causality: causality_name(v.causality),
                variability: variability_name(v.variability),
                // FMI 2.0 allows no initial attribute on inputs (their start value is used).
                initial: (v.causality != Causality::Input).then(|| initial_name(v.initial)),
                real: None,
                integer: None,
                boolean: None,
            };
            match v.access {
                Access::Real(g, _) => {
                    sv.real = Some(RealX {
                        derivative: derivative_of::<M>(v.name),
                        unit: v.unit,
                        display_unit: v.display_unit,
                        start: has_start.then(|| g(&start)),
                    })
                }
                // FMI 2.0 declares a switch an Integer with its range (libcosim ignores
                // Enumerations); its description names the values.
                Access::Integer(g, _) | Access::Enumeration(_, g, _) => {
                    let range = v.access.enumeration().map(|e| e.range());
                    sv.integer = Some(IntegerX {
                        min: range.map(|r| r.0),
                        max: range.map(|r| r.1),
                        start: has_start.then(|| g(&start)),
                    })
                }
                Access::Boolean(g, _) => {
                    sv.boolean = Some(BooleanX {
                        start: has_start.then(|| g(&start)),
                    })
                }
            }
            sv
        })
        .collect();
    let name = M::info().model_name;
    let mut fmd = root::<M, _, _>(
        "2.0",
        date,
        Attributes::interface(
            name,
            &[
                ("@needsExecutionTool", &false),
                ("@completedIntegratorStepNotNeeded", &true),
                ("@canBeInstantiatedOnlyOncePerProcess", &false),
                ("@canNotUseMemoryManagementFunctions", &true),
                ("@canGetAndSetFMUstate", &true),
                ("@canSerializeFMUstate", &true),
                ("@providesDirectionalDerivative", &true),
            ],
        ),
        Attributes::interface(
            name,
            &[
                ("@needsExecutionTool", &false),
                ("@canHandleVariableCommunicationStepSize", &true),
                ("@canInterpolateInputs", &true),
                ("@maxOutputDerivativeOrder", &1),
                ("@canRunAsynchronuously", &false),
                ("@canBeInstantiatedOnlyOncePerProcess", &false),
                ("@canNotUseMemoryManagementFunctions", &true),
                ("@canGetAndSetFMUstate", &true),
                ("@canSerializeFMUstate", &true),
                ("@providesDirectionalDerivative", &true),
            ],
        ),
        ModelVariables { variables },
        ModelStructure {
            outputs: unknown_list(derived::<M>(output_dependencies::<M>())),
            derivatives: unknown_list(derivative_dependencies::<M>()),
            initial_unknowns: unknown_list(derived::<M>(initial_dependencies::<M>())),
        },
    );
    fmd.guid = Some(guid.to_string());
    fmd.event_indicators = Some(M::event_indicator_count());
    to_xml(&fmd)
}

/// The root element with what both versions share (model facts, units, log categories,
/// default experiment); the caller sets its identifier (GUID or instantiation token) and what
/// else is its version's own.
pub(crate) fn root<M: Model, V, S>(
    fmi_version: &'static str,
    date: Option<String>,
    model_exchange: Attributes,
    co_simulation: Attributes,
    variables: V,
    structure: S,
) -> Fmd<V, S> {
    let info = M::info();
    let nz = |x: i32| (x != 0).then_some(x);
    Fmd {
        fmi_version,
        model_name: info.model_name,
        guid: None,
        token: None,
        description: info.description,
        author: info.author,
        version: info.version,
        copyright: info.copyright,
        license: info.license,
        generation_tool: format!(
            "{} fmu_build {}",
            info.model_name,
            env!("CARGO_PKG_VERSION")
        ),
        generation_date_and_time: date,
        naming: "flat",
        event_indicators: None,
        model_exchange,
        co_simulation,
        units: UnitDefs {
            units: info
                .units
                .iter()
                .map(|u| UnitX {
                    name: u.name,
                    base: BaseUnitX {
                        kg: nz(u.base[0]),
                        m: nz(u.base[1]),
                        s: nz(u.base[2]),
                        a: nz(u.base[3]),
                        k: nz(u.base[4]),
                        mol: nz(u.base[5]),
                        cd: nz(u.base[6]),
                        rad: nz(u.base[7]),
                    },
                    display: u
                        .display
                        .iter()
                        .map(|d| DisplayUnitX {
                            name: d.name,
                            factor: d.factor,
                            offset: d.offset,
                        })
                        .collect(),
                })
                .collect(),
        },
        type_definitions: None,
        log_categories: LogCats {
            categories: LOG_CATEGORIES
                .iter()
                .map(|&(name, description)| CategoryX {
                    name,
                    description: description.to_string(),
                })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: info.default_experiment.0,
            stop: info.default_experiment.1,
            step: info.default_experiment.2,
        },
        variables,
        structure,
    }
}

/// The XML text of a description, indented by two spaces.
pub(crate) fn to_xml(fmd: &impl Serialize) -> String {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut xml);
    ser.indent(' ', 2);
    fmd.serialize(ser).expect("the description serialises");
    xml.push('\n');
    xml
}

/// The GUID of model M for its `guid()`: the one fmu_build embedded at compile time (so the
/// shipped library carries no description generator: with a constant `embedded` the rest is
/// dead code), or else computed once from the description. Kept in a fixed array, so no heap
/// block is left behind when a host unloads the library.
// Always inlined, as are the functions below: with `embedded` a constant the computing branch
// is dead code and the shipped library carries no description generator.
#[inline(always)]
pub fn cached_guid<M: Model>(
    cell: &'static std::sync::OnceLock<[u8; 38]>,
    embedded: Option<&'static str>,
) -> &'static str {
    cached_hash(cell, embedded, guid::<M>)
}

/// [`cached_guid`] for any identifier of the GUID's format, computed by `compute`.
#[inline(always)]
pub(crate) fn cached_hash(
    cell: &'static std::sync::OnceLock<[u8; 38]>,
    embedded: Option<&'static str>,
    compute: fn() -> String,
) -> &'static str {
    if let Some(g) = embedded {
        return g;
    }
    let bytes = cell.get_or_init(|| {
        compute()
            .as_bytes()
            .try_into()
            .expect("a GUID has 38 characters")
    });
    std::str::from_utf8(bytes).expect("ASCII")
}

/// The placeholder a description is hashed with in place of its own identifier.
pub(crate) const PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// A hash of `content` in the GUID's format, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub(crate) fn content_hash(content: &str) -> String {
    let a = fnv1a64(content.as_bytes());
    let b = fnv1a64(format!("{content}#").as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The GUID: a hash of the description written with a placeholder in its place.
pub fn guid<M: Model>() -> String {
    content_hash(&model_description_with_guid::<M>(PLACEHOLDER))
}

/// modelDescription.xml.
pub fn model_description<M: Model>() -> String {
    model_description_with_guid::<M>(M::guid())
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A variable's start value as the documentation shows it: SI, with the display unit's value
/// where there is one, and a switch's value with its name. Empty without a start value.
fn start_text<M: Model>(v: &Variable<M>) -> String {
    if !v.has_start() {
        return String::new();
    }
    let info = M::info();
    let start = M::new();
    match v.access {
        Access::Real(g, _) => {
            let x = g(&start);
            let disp = v
                .display_unit
                .and_then(|d| {
                    info.units
                        .iter()
                        .find(|u| Some(u.name) == v.unit)?
                        .display
                        .iter()
                        .find(|x| x.name == d)
                })
                .map(|d| format!(" ({} {})", round_sig(d.factor * x + d.offset, 6), d.name))
                .unwrap_or_default();
            format!("{x}{disp}")
        }
        Access::Boolean(g, _) => g(&start).to_string(),
        Access::Integer(g, _) => g(&start).to_string(),
        Access::Enumeration(ty, g, _) => {
            let x = g(&start);
            let name = ty
                .items
                .iter()
                .find(|i| i.value == x)
                .map_or("", |i| i.name);
            format!("{x} ({name})")
        }
    }
}

/// A variable's type as modelDescription.xml declares it (tests/docs.rs checks the two agree),
/// and the values it takes where they are restricted (a switch's named values).
fn type_text<M: Model>(v: &Variable<M>) -> (&'static str, String) {
    match v.access {
        Access::Real(..) => ("Real", String::new()),
        Access::Integer(..) => ("Integer", String::new()),
        Access::Boolean(..) => ("Boolean", String::new()),
        Access::Enumeration(e, _, _) => {
            // FMI 2.0 declares a switch as an Integer with min and max (libcosim ignores
            // Enumerations); its values are named here.
            let items: Vec<String> = e
                .items
                .iter()
                .map(|i| format!("{} = {}", i.value, i.name))
                .collect();
            ("Integer", items.join(", "))
        }
    }
}

/// The rules a parameter must keep, joined.
fn rules_of(rules: &[(&'static str, String)], name: &str) -> String {
    rules
        .iter()
        .filter(|(n, _)| *n == name)
        .map(|(_, r)| r.as_str())
        .collect::<Vec<_>>()
        .join("; ")
}

/// A switch: its name and its (value, name, meaning) items.
type Switch = (&'static str, Vec<(i32, &'static str, &'static str)>);

/// The named values of every switch (what each value means).
fn switch_items<M: Model>() -> Vec<Switch> {
    M::variables()
        .iter()
        .filter_map(|v| match v.access {
            Access::Enumeration(e, _, _) => Some((
                v.name,
                e.items
                    .iter()
                    .map(|i| (i.value, i.name, i.description))
                    .collect(),
            )),
            _ => None,
        })
        .collect()
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// Model M's interface in Markdown: every variable (name, type, unit, causality, variability,
/// start, values, validity rule, meaning), what each switch value means, and every validity
/// rule. Generated from the variable table and the rule table, so it cannot drift.
pub fn interface_markdown<M: Model>() -> String {
    let info = M::info();
    let rules = M::parameter_rules();
    let mut out = format!(
        "## {name}\n\n{desc}.\n\nFMI 2.0 and FMI 3.0, co-simulation and model exchange, modelIdentifier \
`{name}`, default experiment {} s to {} s, step {} s. The switches are Integers in FMI 2.0 and \
Enumerations (the same values) in FMI 3.0.\n\n",
        info.default_experiment.0,
        info.default_experiment.1,
        info.default_experiment.2,
        name = info.model_name,
        desc = info.description,
    );
    out.push_str(
        "| name | vr | type | unit | causality | variability | start | values | valid when | meaning |\n\
|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in M::variables() {
        let (ty, values) = type_text(v);
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            v.name,
            v.vr,
            ty,
            v.unit.unwrap_or(""),
            causality_name(v.causality),
            variability_name(v.variability),
            md_cell(&start_text(v)),
            md_cell(&values),
            md_cell(&rules_of(&rules, v.name)),
            md_cell(v.description)
        ));
    }
    let switches = switch_items::<M>();
    if !switches.is_empty() {
        out.push_str(
            "\n### Switches\n\nParameters whose values are named; set them by their number (any \
other value is refused with fmi2Error, naming the variable).\n\n",
        );
        for (name, items) in switches {
            out.push_str(&format!("- `{name}`:\n"));
            for (value, item, desc) in items {
                out.push_str(&format!("  - {value} = `{item}`: {desc}\n"));
            }
        }
    }
    out.push_str(
        "\n### Validity rules\n\nChecked at fmi2ExitInitializationMode and, for a tunable \
parameter set later, at the next fmi2DoStep; a broken rule is refused with fmi2Error and a \
message naming the parameter, and nothing changes.\n\n",
    );
    for (_, text) in &rules {
        out.push_str(&format!("- {text}\n"));
    }
    out
}

/// docs/variables.md: the interface of both FMUs (checked in; a test fails when it is stale).
pub fn variables_markdown() -> String {
    format!(
        "# Variables of MarsRover.fmu and Terrain.fmu\n\n\
Generated by `cargo run --release -p fmu_build` from the variable tables (`src/rover.rs`, \
`src/terrain.rs`) and the validity rules (`src/model/params.rs`, `src/terrain.rs`); do not edit \
by hand. Units are SI; a start value in parentheses is the same value in the display unit (the \
thesis's customary unit). The physics is in `docs/rover.md` and `docs/terrain.md`.\n\n{}\n{}",
        interface_markdown::<crate::rover::RoverFmu>(),
        interface_markdown::<crate::terrain::TerrainFmu>()
    )
}

/// Inline Markdown: `code`, **bold**, *italic*, [text](url), backslash escapes; the rest escaped.
fn md_inline(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        let closing = |pat: &str, from: usize| rest[from..].find(pat).map(|i| i + from);
        if c == '\\' && rest.len() > 1 {
            let next = rest[1..].chars().next().expect("non-empty");
            out.push_str(&esc(&next.to_string()));
            rest = &rest[1 + next.len_utf8()..];
            continue;
        } else if c == '`' {
            if let Some(e) = closing("`", 1) {
                out.push_str(&format!("<code>{}</code>", esc(&rest[1..e])));
                rest = &rest[e + 1..];
                continue;
            }
        } else if rest.starts_with("**") {
            if let Some(e) = closing("**", 2) {
                out.push_str(&format!("<b>{}</b>", md_inline(&rest[2..e])));
                rest = &rest[e + 2..];
                continue;
            }
        } else if c == '*' {
            if let Some(e) = closing("*", 1) {
                out.push_str(&format!("<i>{}</i>", md_inline(&rest[1..e])));
                rest = &rest[e + 1..];
                continue;
            }
        } else if c == '[' {
            if let Some(m) = closing("](", 1) {
                if let Some(e) = closing(")", m) {
                    out.push_str(&format!(
                        "<a href=\"{}\">{}</a>",
                        esc(&rest[m + 2..e]),
                        md_inline(&rest[1..m])
                    ));
                    rest = &rest[e + 1..];
                    continue;
                }
            }
        }
        out.push_str(&esc(&c.to_string()));
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// docs/vehicle.svg, the drawing docs/rover.md shows: index.html carries it inline.
const VEHICLE_SVG: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/vehicle.svg"));

/// The Markdown the project's documentation is written in, as HTML: headings, paragraphs,
/// fenced code blocks, bullet lists (two levels), tables and inline markup; the image line
/// `![...](vehicle.svg)` is the drawing itself.
pub fn markdown_to_html(md: &str) -> String {
    let mut out = String::new();
    let mut lines = md.lines().peekable();
    let mut para: Vec<&str> = vec![];
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if !para.is_empty() {
            out.push_str(&format!("<p>{}</p>\n", md_inline(&para.join(" "))));
            para.clear();
        }
    };
    while let Some(line) = lines.next() {
        let t = line.trim_end();
        if t.starts_with("```") {
            flush(&mut para, &mut out);
            out.push_str("<pre>");
            for l in lines.by_ref() {
                if l.trim_end().starts_with("```") {
                    break;
                }
                out.push_str(&esc(l));
                out.push('\n');
            }
            out.push_str("</pre>\n");
        } else if let Some(h) = ["#### ", "### ", "## ", "# "]
            .iter()
            .find(|h| t.starts_with(*h))
        {
            flush(&mut para, &mut out);
            let level = h.len() - 1;
            out.push_str(&format!(
                "<h{level}>{}</h{level}>\n",
                md_inline(&t[h.len()..])
            ));
        } else if t.starts_with('|') {
            flush(&mut para, &mut out);
            out.push_str("<table>\n");
            let mut row = 0;
            let mut next = Some(t);
            while let Some(r) = next {
                let cells = table_cells(r);
                if !cells
                    .iter()
                    .all(|c| c.trim().chars().all(|c| c == '-' || c == ':'))
                {
                    let tag = if row == 0 { "th" } else { "td" };
                    out.push_str("<tr>");
                    for c in cells {
                        out.push_str(&format!("<{tag}>{}</{tag}>", md_inline(c.trim())));
                    }
                    out.push_str("</tr>\n");
                }
                row += 1;
                next = lines.next_if(|l| l.starts_with('|'));
            }
            out.push_str("</table>\n");
        } else if let Some(first) = t.strip_prefix("- ") {
            flush(&mut para, &mut out);
            out.push_str("<ul>\n");
            let mut item = first.to_string();
            let mut sub: Vec<String> = vec![];
            loop {
                match lines.peek().map(|l| l.trim_end()) {
                    Some(l) if l.starts_with("  - ") => sub.push(l["  - ".len()..].to_string()),
                    Some(l) if l.starts_with("    ") && !sub.is_empty() => {
                        let last = sub.last_mut().expect("non-empty");
                        last.push(' ');
                        last.push_str(l.trim());
                    }
                    Some(l) if l.starts_with("  ") && !l.trim().is_empty() => {
                        item.push(' ');
                        item.push_str(l.trim());
                    }
                    Some(l) if l.starts_with("- ") => {
                        out.push_str(&list_item(&item, &sub));
                        item = l["- ".len()..].to_string();
                        sub.clear();
                    }
                    _ => break,
                }
                lines.next();
            }
            out.push_str(&list_item(&item, &sub));
            out.push_str("</ul>\n");
        } else if t.is_empty() {
            flush(&mut para, &mut out);
        } else if t.starts_with("![") && t.ends_with("](vehicle.svg)") {
            flush(&mut para, &mut out);
            out.push_str(&format!("<p>{VEHICLE_SVG}</p>\n"));
        } else {
            para.push(t);
        }
    }
    flush(&mut para, &mut out);
    out
}

/// The cells of a table row `| a | b |`, split at every `|` not escaped as `\|`.
fn table_cells(row: &str) -> Vec<&str> {
    let row = row.trim().trim_start_matches('|');
    let row = row.strip_suffix('|').unwrap_or(row);
    let mut cells = vec![];
    let (mut start, mut escaped) = (0, false);
    for (i, c) in row.char_indices() {
        if c == '|' && !escaped {
            cells.push(&row[start..i]);
            start = i + 1;
        }
        escaped = c == '\\';
    }
    cells.push(&row[start..]);
    cells
}

fn list_item(item: &str, sub: &[String]) -> String {
    let mut s = format!("<li>{}", md_inline(item));
    if !sub.is_empty() {
        s.push_str("<ul>");
        for x in sub {
            s.push_str(&format!("<li>{}</li>", md_inline(x)));
        }
        s.push_str("</ul>");
    }
    s.push_str("</li>\n");
    s
}

/// documentation/index.html: the model's documentation (quick start, physics: the same
/// Markdown as docs/ in the repository) and its interface table and validity rules, generated
/// from the same tables as modelDescription.xml.
pub fn documentation_html<M: Model>() -> String {
    let info = M::info();
    let body = markdown_to_html(&interface_markdown::<M>());
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n\
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}\
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:0.2em 0.5em;vertical-align:top}}\
pre{{background:#f4f4f4;padding:0.5em}}</style>\n</head>\n<body>\n\
<p>FMI 2.0 and FMI 3.0, co-simulation and model exchange, model version {version}, GUID (FMI 2.0) \
<code>{guid}</code>, instantiationToken (FMI 3.0) <code>{token}</code>, license {license}.</p>\n\
{doc}\n<h1>Variables</h1>\n{body}</body>\n</html>\n",
        name = esc(info.model_name),
        version = esc(info.version),
        guid = esc(M::guid()),
        token = esc(M::instantiation_token()),
        license = esc(info.license),
        doc = markdown_to_html(info.documentation),
    )
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(p);
    (x * f).round() / f
}
