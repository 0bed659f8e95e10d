//! modelDescription.xml and documentation/index.html, generated from a model's variable table
//! (serde structs written with quick-xml), and the GUID, a hash of the description's content.
//!
//! Here what the two FMI versions' descriptions share: the root element, units, log
//! categories, the default experiment, the content hash. [`fmi2`] and [`fmi3`] write each
//! version's own, with the ModelStructure that `probe` measures; [`documentation`] writes
//! the documentation, [`dependencies`] the dependency table's text.

use crate::fmi::dependencies::DependencyKind;
use crate::fmi::instance::LOG_CATEGORIES;
use crate::fmi::model::Model;
use crate::fmi::serial::fnv1a64;
use crate::variables::{Causality, Initial, Variability, Variable};
use serde::Serialize;

pub mod dependencies;
pub mod documentation;
pub mod fmi2;
pub mod fmi3;
pub(crate) mod probe;

pub use documentation::{documentation_html, interface_markdown, markdown_to_html};
pub use fmi2::{guid, model_description, model_description_dated, model_description_with_guid};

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

/// A variable's description; a switch's names its values ("Joint: 1 = pinned, 2 = compliant").
pub fn variable_description<M>(v: &Variable<M>) -> String {
    match v.access.enumeration() {
        Some(e) => format!("{}: {}", v.description, e.value_names()),
        None => v.description.to_string(),
    }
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
