//! The reference model of the FMI 2.0 co-simulation state machine (FMI 2.0, section 4.2.4)
//! that the robustness tests and the fuzz targets (fuzz/) predict the FMU's answers with: which
//! calls each state allows, where each call leads, and which variable of a model description
//! may be set when. It reads the facts of the variables from modelDescription.xml, as a master
//! does, not from the FMU's variable table. Included with `#[path]`; no dependencies.

#![allow(dead_code)]

/// The co-simulation states (fmi2Fatal ends an instance and is never predicted).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum S {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

/// The calls, grouped by the states that allow them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetupExperiment,
    EnterInit,
    ExitInit,
    DoStep,
    Terminate,
    Reset,
    /// fmi2GetReal/Integer/Boolean/String, fmi2GetDirectionalDerivative.
    Get,
    /// fmi2SetReal/Integer/Boolean/String, fmi2SetRealInputDerivatives.
    Set,
    GetOutputDerivatives,
    /// fmi2GetStatus, fmi2GetRealStatus and the other status queries.
    Status,
    /// fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate, the serialization calls.
    FmuState,
    SetDebugLogging,
}

impl S {
    /// Whether the state allows the call.
    pub fn allows(self, c: Call) -> bool {
        use Call::*;
        use S::*;
        match c {
            SetupExperiment | EnterInit => self == Instantiated,
            ExitInit => self == Init,
            DoStep | Terminate => self == Step,
            Get => matches!(self, Init | Step | Terminated | Error),
            Set => matches!(self, Instantiated | Init | Step),
            GetOutputDerivatives => matches!(self, Step | Terminated | Error),
            Status => matches!(self, Step | Terminated),
            Reset | FmuState | SetDebugLogging => true,
        }
    }

    /// The state after the call answered `status` (fmi2SetFMUstate's target state is the
    /// saved one: the caller knows it).
    pub fn after(self, c: Call, status: i32) -> S {
        match status {
            // fmi2OK, fmi2Warning, fmi2Discard: the call took effect (or changed nothing).
            0..=2 => match c {
                Call::EnterInit => S::Init,
                Call::ExitInit => S::Step,
                Call::Terminate => S::Terminated,
                Call::Reset => S::Instantiated,
                _ => self,
            },
            _ => S::Error,
        }
    }
}

/// A variable's base type as a master sees it in the description.
#[derive(Clone, Debug, PartialEq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
    /// With the values of its type's items.
    Enumeration(Vec<i32>),
}

impl Ty {
    /// The slot of the value-reference space: fmi2GetInteger serves Integer and Enumeration.
    pub fn slot(&self) -> usize {
        match self {
            Ty::Real => 0,
            Ty::Integer | Ty::Enumeration(_) => 1,
            Ty::Boolean => 2,
            Ty::String => 3,
        }
    }
}

/// One ScalarVariable of the description.
#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub causality: String,
    pub variability: String,
    /// The start attribute, where there is one.
    pub start: Option<String>,
}

impl Var {
    /// Whether a set of this variable is allowed in state `s` (FMI 2.0, section 4.2.4:
    /// inputs and tunable parameters whenever sets are; fixed parameters before the end of
    /// initialisation; outputs and calculated parameters never).
    pub fn settable_in(&self, s: S) -> bool {
        s.allows(Call::Set)
            && match self.causality.as_str() {
                "input" => true,
                "parameter" if self.variability == "tunable" => true,
                "parameter" => matches!(s, S::Instantiated | S::Init),
                _ => false,
            }
    }

    /// Whether fmi2SetRealInputDerivatives takes this variable: a Real input, except the ground
    /// rates zdot_* of the interface, which are themselves the slopes of z_* and take no
    /// derivative (the model uses no second derivative of the ground).
    pub fn takes_input_derivative(&self) -> bool {
        self.causality == "input" && self.ty == Ty::Real && !self.name.starts_with("zdot_")
    }
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

/// The variables of a modelDescription.xml.
pub struct Description {
    pub guid: String,
    pub vars: Vec<Var>,
}

impl Description {
    /// Reads the GUID, the enumeration types and the variables.
    pub fn parse(xml: &str) -> Description {
        let root = xml
            .find("<fmiModelDescription")
            .expect("fmiModelDescription");
        let guid = attr(&xml[root..], "guid").expect("guid");
        let mut types: Vec<(String, Vec<i32>)> = vec![];
        for chunk in xml.split("<SimpleType").skip(1) {
            let chunk = &chunk[..chunk.find("</SimpleType>").unwrap_or(chunk.len())];
            let name = attr(chunk, "name").expect("SimpleType name");
            let items = chunk
                .split("<Item")
                .skip(1)
                .map(|it| attr(it, "value").expect("item value").parse().unwrap())
                .collect();
            types.push((name, items));
        }
        let mut vars = vec![];
        for chunk in xml.split("<ScalarVariable").skip(1) {
            let chunk = &chunk[..chunk.find("</ScalarVariable>").unwrap_or(chunk.len())];
            let head = &chunk[..chunk.find('>').unwrap_or(chunk.len())];
            let element = ["Real", "Integer", "Boolean", "Enumeration", "String"]
                .into_iter()
                .find(|t| chunk.contains(&format!("<{t}")))
                .expect("variable type");
            let body = &chunk[chunk.find(&format!("<{element}")).unwrap()..];
            let ty = match element {
                "Real" => Ty::Real,
                // A switch: an Integer with min and max, its values named in the description
                // (FMI 2.0 Enumerations are ignored by libcosim); the values it takes.
                "Integer" => match (attr(body, "min"), attr(body, "max")) {
                    (Some(lo), Some(hi)) => Ty::Enumeration(
                        (lo.parse().expect("min")..=hi.parse().expect("max")).collect(),
                    ),
                    _ => Ty::Integer,
                },
                "Boolean" => Ty::Boolean,
                "String" => Ty::String,
                _ => {
                    let declared = attr(body, "declaredType").expect("declaredType");
                    let items = types
                        .iter()
                        .find(|t| t.0 == declared)
                        .expect("declared enumeration type")
                        .1
                        .clone();
                    Ty::Enumeration(items)
                }
            };
            vars.push(Var {
                name: attr(head, "name").expect("name"),
                vr: attr(head, "valueReference")
                    .expect("valueReference")
                    .parse()
                    .expect("valueReference"),
                ty,
                causality: attr(head, "causality").unwrap_or_else(|| "local".into()),
                variability: attr(head, "variability").unwrap_or_else(|| "continuous".into()),
                start: attr(body, "start"),
            });
        }
        Description { guid, vars }
    }

    /// The variable a value reference denotes for calls of the given slot (see [`Ty::slot`]).
    pub fn lookup(&self, slot: usize, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| v.ty.slot() == slot && v.vr == vr)
    }

    /// The variable of a name.
    pub fn by_name(&self, name: &str) -> &Var {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// The variables of one slot.
    pub fn of_slot(&self, slot: usize) -> Vec<&Var> {
        self.vars.iter().filter(|v| v.ty.slot() == slot).collect()
    }
}
