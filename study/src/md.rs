//! An FMI 2.0 modelDescription.xml as far as a co-simulation master needs it: the version, the
//! GUID, the co-simulation capabilities, and every scalar variable with its type, causality,
//! variability, start value and range (its own, or its declared type's).

use std::collections::HashMap;

use crate::xml::{walk, Node};

/// The base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    fn from_element(name: &str) -> Option<VarType> {
        Some(match name {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }

    /// The element name (Real, Integer, ...).
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }

    /// The C type the FMI functions pass it as (an Enumeration is an fmi2Integer).
    pub(crate) fn kind(self) -> Kind {
        match self {
            VarType::Real => Kind::Real,
            VarType::Integer | VarType::Enumeration => Kind::Integer,
            VarType::Boolean => Kind::Boolean,
            VarType::String => Kind::String,
        }
    }
}

/// The four kinds of fmi2Get/fmi2Set functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

/// One ScalarVariable.
#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub ty: VarType,
    /// parameter, calculatedParameter, input, output, local, independent.
    pub causality: String,
    /// constant, fixed, tunable, discrete, continuous.
    pub variability: String,
    /// exact, approx, calculated, or none given.
    pub initial: Option<String>,
    pub start: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// An Enumeration's item values (of its declared type).
    pub items: Option<Vec<i64>>,
    /// The line of the ScalarVariable in modelDescription.xml.
    pub line: usize,
}

impl Variable {
    /// Whether a master may set a start value before initialisation: not a constant, and a
    /// parameter, an input, or a variable with initial exact or approx (FMI 2.0, 3.2.2).
    pub fn settable(&self) -> bool {
        self.variability != "constant"
            && (matches!(self.causality.as_str(), "parameter" | "input")
                || matches!(self.initial.as_deref(), Some("exact" | "approx")))
    }
}

/// The co-simulation element.
#[derive(Clone, Debug)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_handle_variable_communication_step_size: bool,
}

/// A parsed modelDescription.xml.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub co_simulation: Option<CoSimulation>,
    pub variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
}

#[derive(Default, Clone)]
struct SimpleType {
    ty: Option<VarType>,
    min: Option<f64>,
    max: Option<f64>,
    items: Vec<i64>,
}

fn flag(v: Option<&str>) -> bool {
    v == Some("true")
}

fn number(v: Option<&str>, what: &str, line: usize) -> Result<Option<f64>, String> {
    v.map(|s| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("line {line}: {what}=\"{s}\" is not a number"))
    })
    .transpose()
}

impl ModelDescription {
    /// Parses the text of a modelDescription.xml (of any FMI version: the version is checked
    /// by the plan, which names the FMU).
    pub fn parse(text: &str) -> Result<ModelDescription, String> {
        let mut md = ModelDescription {
            fmi_version: String::new(),
            model_name: String::new(),
            guid: String::new(),
            co_simulation: None,
            variables: Vec::new(),
            by_name: HashMap::new(),
        };
        let mut root = false;
        let mut types: HashMap<String, SimpleType> = HashMap::new();
        let mut path: Vec<String> = Vec::new();
        let mut simple: Option<(String, SimpleType)> = None;
        let mut var: Option<Variable> = None;
        let mut declared: Option<String> = None;
        walk(text, |node| {
            match node {
                Node::Open(e) => {
                    let parent = path.last().map(String::as_str);
                    match (parent, e.name.as_str()) {
                        (None, "fmiModelDescription") => {
                            root = true;
                            md.fmi_version = e.attr("fmiVersion").unwrap_or("").to_string();
                            md.model_name = e.attr("modelName").unwrap_or("").to_string();
                            md.guid = e
                                .attr("guid")
                                .or_else(|| e.attr("instantiationToken"))
                                .unwrap_or("")
                                .to_string();
                        }
                        (Some("fmiModelDescription"), "CoSimulation") => {
                            md.co_simulation = Some(CoSimulation {
                                model_identifier: e
                                    .attr("modelIdentifier")
                                    .unwrap_or("")
                                    .to_string(),
                                can_be_instantiated_only_once_per_process: flag(
                                    e.attr("canBeInstantiatedOnlyOncePerProcess"),
                                ),
                                can_handle_variable_communication_step_size: flag(
                                    e.attr("canHandleVariableCommunicationStepSize"),
                                ),
                            })
                        }
                        (Some("TypeDefinitions"), "SimpleType") => {
                            simple = Some((
                                e.attr("name").unwrap_or("").to_string(),
                                SimpleType::default(),
                            ))
                        }
                        (Some("SimpleType"), t) => {
                            if let (Some((_, st)), Some(ty)) =
                                (simple.as_mut(), VarType::from_element(t))
                            {
                                st.ty = Some(ty);
                                st.min = number(e.attr("min"), "min", e.line)?;
                                st.max = number(e.attr("max"), "max", e.line)?;
                            }
                        }
                        (Some("Enumeration"), "Item") if simple.is_some() => {
                            if let Some(v) = e.attr("value") {
                                let v = v.trim().parse::<i64>().map_err(|_| {
                                    format!("line {}: Item value=\"{v}\" is not an integer", e.line)
                                })?;
                                simple.as_mut().unwrap().1.items.push(v);
                            }
                        }
                        (Some("ModelVariables"), "ScalarVariable") => {
                            let name = e.attr("name").ok_or_else(|| {
                                format!("line {}: a ScalarVariable without a name", e.line)
                            })?;
                            let vr = e.attr("valueReference").ok_or_else(|| {
                                format!("line {}: {name} has no valueReference", e.line)
                            })?;
                            let vr = vr.trim().parse::<u32>().map_err(|_| {
                                format!("line {}: {name}: valueReference=\"{vr}\" is not an unsigned integer", e.line)
                            })?;
                            var = Some(Variable {
                                name: name.to_string(),
                                value_reference: vr,
                                ty: VarType::Real,
                                causality: e.attr("causality").unwrap_or("local").to_string(),
                                variability: e
                                    .attr("variability")
                                    .unwrap_or("continuous")
                                    .to_string(),
                                initial: e.attr("initial").map(str::to_string),
                                start: None,
                                min: None,
                                max: None,
                                items: None,
                                line: e.line,
                            });
                            declared = None;
                        }
                        (Some("ScalarVariable"), t) => {
                            if let (Some(v), Some(ty)) = (var.as_mut(), VarType::from_element(t)) {
                                v.ty = ty;
                                v.start = e.attr("start").map(str::to_string);
                                v.min = number(e.attr("min"), "min", e.line)?;
                                v.max = number(e.attr("max"), "max", e.line)?;
                                declared = e.attr("declaredType").map(str::to_string);
                            }
                        }
                        _ => {}
                    }
                    path.push(e.name.clone());
                }
                Node::Close(name) => {
                    path.pop();
                    match name {
                        "SimpleType" => {
                            if let Some((n, st)) = simple.take() {
                                types.insert(n, st);
                            }
                        }
                        "ScalarVariable" => {
                            if let Some(mut v) = var.take() {
                                if let Some(t) = declared.take().and_then(|d| types.get(&d)) {
                                    v.min = v.min.or(t.min);
                                    v.max = v.max.or(t.max);
                                    if v.ty == VarType::Enumeration && !t.items.is_empty() {
                                        v.items = Some(t.items.clone());
                                    }
                                }
                                if md
                                    .by_name
                                    .insert(v.name.clone(), md.variables.len())
                                    .is_some()
                                {
                                    return Err(format!(
                                        "line {}: a second variable named {}",
                                        v.line, v.name
                                    ));
                                }
                                md.variables.push(v);
                            }
                        }
                        _ => {}
                    }
                }
            }
            Ok(())
        })?;
        if !root {
            return Err("no fmiModelDescription element".into());
        }
        Ok(md)
    }

    /// A variable by name.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }
}
