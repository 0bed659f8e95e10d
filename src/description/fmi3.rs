//! The FMI 3.0 modelDescription.xml, from the same variable table as the FMI 2.0 one and with
//! the same measured dependencies, units, log categories and default experiment ([`super`]);
//! what is FMI 3.0's own is here: the typed variables (Float64, Int32, Boolean, Enumeration with
//! its EnumerationType), the independent variable `time`, the interface elements' capability
//! flags, and a ModelStructure by value reference that lists the event indicators.

use super::probe::{
    derivative_dependencies, derivative_of, derived, event_indicator_dependencies,
    initial_dependencies, output_dependencies, time_dependent, Unknown,
};
use super::{
    causality_name, content_hash, initial_name, root, to_xml, variability_name, Attributes,
    EnumerationTypeX, ItemX, TypeDefs, UnknownX, PLACEHOLDER,
};
use crate::fmi::dependencies::DependencyKind;
use crate::fmi::model::Model;
use crate::variables::{Access, Variable};
use serde::Serialize;

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "$value")]
    variables: Vec<VariableX>,
}

/// A variable: its element is its type.
#[derive(Serialize)]
enum VariableX {
    Float64(Attributes),
    Int32(Attributes),
    Boolean(Attributes),
    Enumeration(Attributes),
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Output")]
    outputs: Vec<UnknownX>,
    #[serde(rename = "ContinuousStateDerivative")]
    derivatives: Vec<UnknownX>,
    #[serde(rename = "InitialUnknown")]
    initial_unknowns: Vec<UnknownX>,
    #[serde(rename = "EventIndicator")]
    event_indicators: Vec<UnknownX>,
}

/// The measured ModelStructure, by table index.
struct Structure {
    outputs: Vec<Unknown>,
    derivatives: Vec<Unknown>,
    event_indicators: Vec<Unknown>,
    initial_unknowns: Vec<Unknown>,
}

/// The known `time` among an unknown's dependencies (it has no table index).
const TIME: usize = usize::MAX;

/// The value reference of table index `i`, or of `time`.
fn vr_of<M: Model>(i: usize) -> u32 {
    match i {
        TIME => time_value_reference::<M>(),
        _ => M::variables()[i].vr,
    }
}

fn structure<M: Model>() -> Structure {
    // After initialisation the time is a known too: an unknown that moves with it (the
    // terrain under the moving rover) lists it.
    let with_time = |mut deps: Vec<Unknown>| {
        let unknowns: Vec<usize> = deps.iter().map(|d| d.0).collect();
        for (d, t) in deps.iter_mut().zip(time_dependent::<M>(&unknowns)) {
            if t {
                d.1.push((TIME, DependencyKind::Dependent));
            }
        }
        deps
    };
    Structure {
        outputs: with_time(derived::<M>(output_dependencies::<M>())),
        derivatives: with_time(derivative_dependencies::<M>()),
        event_indicators: with_time(event_indicator_dependencies::<M>()),
        // At the start time the initial values do not depend on it (the models start where
        // their parameters put them).
        initial_unknowns: derived::<M>(initial_dependencies::<M>()),
    }
}

/// The value reference of the independent variable `time`, which FMI 3.0 requires and the
/// table does not hold (the models are time-invariant or take the time from the layer): the
/// one after the table's highest.
pub fn time_value_reference<M: Model>() -> u32 {
    M::variables().iter().map(|v| v.vr + 1).max().unwrap_or(0)
}

/// Every unknown of the ModelStructure with its dependencies, by value reference, ascending;
/// an unknown that is also an InitialUnknown keeps its dependencies after initialisation.
pub(crate) fn structure_by_vr<M: Model>() -> Vec<(u32, Vec<(u32, DependencyKind)>)> {
    let vars = M::variables();
    let s = structure::<M>();
    let mut out: Vec<(u32, Vec<_>)> = vec![];
    let lists = [
        s.outputs,
        s.derivatives,
        s.event_indicators,
        s.initial_unknowns,
    ];
    for (u, deps) in lists.into_iter().flatten() {
        let vr = vars[u].vr;
        if out.iter().any(|(w, _)| *w == vr) {
            continue;
        }
        let mut d: Vec<_> = deps
            .iter()
            .map(|&(k, kind)| (vr_of::<M>(k), kind))
            .collect();
        d.sort_unstable();
        out.push((vr, d));
    }
    out.sort_by_key(|e| e.0);
    out
}

/// A variable's element: name, value reference, causality, variability, initial, and what its
/// type takes (unit, display unit, start, derivative; an enumeration's declared type).
fn variable<M: Model>(v: &Variable<M>, start: &M) -> VariableX {
    let mut a = vec![
        ("@name", v.name.to_string()),
        ("@valueReference", v.vr.to_string()),
        ("@description", v.description.to_string()),
        ("@causality", causality_name(v.causality).to_string()),
        ("@variability", variability_name(v.variability).to_string()),
        // FMI 3.0 gives inputs initial="exact" too.
        ("@initial", initial_name(v.initial).to_string()),
    ];
    let mut push = |name: &'static str, value: Option<String>| {
        if let Some(x) = value {
            a.push((name, x));
        }
    };
    let given = v.has_start();
    let element: fn(Attributes) -> VariableX = match v.access {
        Access::Real(g, _) => {
            push("@unit", v.unit.map(str::to_string));
            push("@displayUnit", v.display_unit.map(str::to_string));
            push("@start", given.then(|| g(start).to_string()));
            // FMI 3.0 names a state by its value reference.
            let state = derivative_of::<M>(v.name).map(|i| M::variables()[i - 1].vr);
            push("@derivative", state.map(|vr| vr.to_string()));
            // A model with events may re-initialise its states there (the rover's contact
            // switches change the rate states): declared, so no importer sets them in Event Mode.
            let is_state = M::states().iter().any(|(s, _)| *s == v.name);
            push(
                "@reinit",
                (is_state && M::event_indicator_count() > 0).then(|| "true".to_string()),
            );
            VariableX::Float64
        }
        Access::Integer(g, _) => {
            push("@start", given.then(|| g(start).to_string()));
            VariableX::Int32
        }
        Access::Boolean(g, _) => {
            push("@start", given.then(|| g(start).to_string()));
            VariableX::Boolean
        }
        Access::Enumeration(e, g, _) => {
            push("@declaredType", Some(e.name.to_string()));
            push("@start", given.then(|| g(start).to_string()));
            VariableX::Enumeration
        }
    };
    element(Attributes(a))
}

/// The switches' enumeration types, each once, in the order the table first uses them.
fn type_definitions<M: Model>() -> Option<TypeDefs> {
    let mut enumerations: Vec<EnumerationTypeX> = vec![];
    for e in M::variables().iter().filter_map(|v| v.access.enumeration()) {
        if enumerations.iter().any(|t| t.name == e.name) {
            continue;
        }
        enumerations.push(EnumerationTypeX {
            name: e.name,
            items: e
                .items
                .iter()
                .map(|i| ItemX {
                    name: i.name,
                    value: i.value,
                    description: i.description,
                })
                .collect(),
        });
    }
    (!enumerations.is_empty()).then_some(TypeDefs { enumerations })
}

fn description_xml<M: Model>(token: &str, date: Option<String>) -> String {
    let vars = M::variables();
    let start = M::new();
    let time = VariableX::Float64(Attributes(vec![
        ("@name", "time".to_string()),
        ("@valueReference", time_value_reference::<M>().to_string()),
        ("@description", "Simulation time".to_string()),
        ("@causality", "independent".to_string()),
        ("@variability", "continuous".to_string()),
    ]));
    let mut variables = vec![time];
    variables.extend(vars.iter().map(|v| variable(v, &start)));
    let s = structure::<M>();
    let unknowns = |deps: &[Unknown]| -> Vec<UnknownX> {
        let vr = |i: usize| vr_of::<M>(i) as usize;
        deps.iter()
            .map(|(u, d)| UnknownX::new("@valueReference", vr(*u), d, vr))
            .collect()
    };
    // The state capabilities both interfaces share; a model with event indicators (the rover's
    // contact switches) may end a co-simulation step early at an event.
    let state: [(&'static str, &dyn ToString); 6] = [
        ("@needsExecutionTool", &false),
        ("@canBeInstantiatedOnlyOncePerProcess", &false),
        ("@canGetAndSetFMUState", &true),
        ("@canSerializeFMUState", &true),
        ("@providesDirectionalDerivatives", &true),
        ("@providesAdjointDerivatives", &true),
    ];
    let early = M::event_indicator_count() > 0;
    let mut me: Vec<(&'static str, &dyn ToString)> = state.to_vec();
    me.push(("@needsCompletedIntegratorStep", &false));
    let mut cs = state.to_vec();
    cs.extend::<[(&'static str, &dyn ToString); 6]>([
        ("@canHandleVariableCommunicationStepSize", &true),
        ("@maxOutputDerivativeOrder", &1),
        ("@hasEventMode", &true),
        ("@mightReturnEarlyFromDoStep", &early),
        ("@providesIntermediateUpdate", &false),
        ("@canReturnEarlyAfterIntermediateUpdate", &false),
    ]);
    let id = M::info().model_name;
    let mut fmd = root::<M, _, _>(
        "3.0",
        date,
        Attributes::interface(id, &me),
        Attributes::interface(id, &cs),
        ModelVariables { variables },
        ModelStructure {
            outputs: unknowns(&s.outputs),
            derivatives: unknowns(&s.derivatives),
            initial_unknowns: unknowns(&s.initial_unknowns),
            event_indicators: unknowns(&s.event_indicators),
        },
    );
    // The layers share their log categories; their texts name the FMI 2.0 status codes.
    for c in &mut fmd.log_categories.categories {
        c.description = c.description.replace("fmi2", "fmi3");
    }
    fmd.token = Some(token.to_string());
    fmd.type_definitions = type_definitions::<M>();
    to_xml(&fmd)
}

/// The FMI 3.0 modelDescription.xml (undated: the checked-in copy).
pub fn model_description<M: Model>() -> String {
    description_xml::<M>(M::instantiation_token(), None)
}

/// The FMI 3.0 description as the FMU carries it: with `generationDateAndTime` at `epoch`
/// (seconds since 1970 UTC, the commit time), the same token as the undated description.
pub fn model_description_dated<M: Model>(epoch: Option<i64>) -> String {
    description_xml::<M>(M::instantiation_token(), epoch.map(super::date_time_utc))
}

/// The instantiationToken: a hash of the FMI 3.0 description written with a placeholder in its
/// place, in the GUID's format (it differs from the GUID, whose description differs).
pub fn token<M: Model>() -> String {
    content_hash(&description_xml::<M>(PLACEHOLDER, None))
}

/// The instantiation token of model M for its `instantiation_token()`: the one fmu_build
/// embedded at compile time, or else computed once (see [`super::cached_guid`]).
#[inline(always)]
pub fn cached_token<M: Model>(
    cell: &'static std::sync::OnceLock<[u8; 38]>,
    embedded: Option<&'static str>,
) -> &'static str {
    super::cached_hash(cell, embedded, token::<M>)
}
