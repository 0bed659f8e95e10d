//! The FMI 2.0 modelDescription.xml: ScalarVariables with their Real, Integer and Boolean
//! elements, the ModelStructure by index in ModelVariables (Outputs, Derivatives,
//! InitialUnknowns), and the GUID, a hash of the description's content.

use super::probe::{
    derivative_dependencies, derivative_of, derived, initial_dependencies, output_dependencies,
    Unknown,
};
use super::{
    causality_name, content_hash, date_time_utc, initial_name, root, to_xml, variability_name,
    variable_description, Attributes, UnknownX, PLACEHOLDER,
};
use crate::fmi::model::Model;
use crate::variables::{Access, Causality};
use serde::Serialize;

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

fn unknown_list(deps: Vec<Unknown>) -> UnknownList {
    UnknownList {
        unknowns: deps
            .into_iter()
            .map(|(i, d)| UnknownX::new("@index", i + 1, &d, |k| k + 1))
            .collect(),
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

/// The GUID: a hash of the description written with a placeholder in its place.
pub fn guid<M: Model>() -> String {
    content_hash(&model_description_with_guid::<M>(PLACEHOLDER))
}

/// modelDescription.xml.
pub fn model_description<M: Model>() -> String {
    model_description_with_guid::<M>(M::guid())
}
