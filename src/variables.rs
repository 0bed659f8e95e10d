//! The variable table: one description of every FMI variable of a model (name, value
//! reference, type, causality, variability, initial, unit, description) and how it reads from
//! and writes to the model. modelDescription.xml, the HTML documentation and the get/set
//! dispatch of the FMI layer are all produced from it.

/// A text of the table that only the description and the documentation show (what a variable,
/// an enumeration item or the model is): "" in a shipped library (feature `single-version`),
/// which writes neither (fmu_build gives it the identities computed from the full texts).
macro_rules! text {
    ($s:expr) => {
        if cfg!(feature = "single-version") {
            ""
        } else {
            $s
        }
    };
}
pub(crate) use text;

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before the run (start value), possibly tunable between steps.
    Parameter,
    /// Computed from the parameters.
    CalculatedParameter,
    /// Set by the master at communication points.
    Input,
    /// Computed by the model.
    Output,
    /// Internal: the continuous states and their derivatives (model exchange).
    Local,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialisation.
    Fixed,
    /// May change at communication points (parameters set by the master).
    Tunable,
    /// Changes only at discrete instants.
    Discrete,
    /// Changes continuously.
    Continuous,
}

/// FMI 2.0 initial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is used as given.
    Exact,
    /// The value is computed during initialisation.
    Calculated,
}

/// How a variable reads from and writes to the model `M` (None: not settable).
pub enum Access<M> {
    /// A Real.
    Real(fn(&M) -> f64, Option<fn(&mut M, f64)>),
    /// An Integer.
    Integer(fn(&M) -> i32, Option<fn(&mut M, i32)>),
    /// A Boolean.
    Boolean(fn(&M) -> bool, Option<fn(&mut M, bool)>),
    /// A switch: an Integer whose values are the items of an enumeration type. Set values
    /// are checked against its items before the setter is called. FMI 2.0 declares it an
    /// Integer with `min`, `max` and the items named in its description (libcosim ignores FMI
    /// 2.0 Enumerations); the items are kept here for a layer that declares Enumerations.
    Enumeration(&'static EnumType, fn(&M) -> i32, Option<fn(&mut M, i32)>),
}

/// A variable's getter and, if it can be set, its setter.
pub type Accessors<M, T> = (fn(&M) -> T, Option<fn(&mut M, T)>);

impl<M> Access<M> {
    /// The getter and setter of a Real.
    pub fn real(&self) -> Option<Accessors<M, f64>> {
        match *self {
            Access::Real(g, s) => Some((g, s)),
            _ => None,
        }
    }

    /// The getter and setter of an Integer or a switch (read and set as fmi2Integer).
    pub fn integer(&self) -> Option<Accessors<M, i32>> {
        match *self {
            Access::Integer(g, s) | Access::Enumeration(_, g, s) => Some((g, s)),
            _ => None,
        }
    }

    /// The getter and setter of a Boolean.
    pub fn boolean(&self) -> Option<Accessors<M, bool>> {
        match *self {
            Access::Boolean(g, s) => Some((g, s)),
            _ => None,
        }
    }

    /// The enumeration type of a switch.
    pub fn enumeration(&self) -> Option<&'static EnumType> {
        match *self {
            Access::Enumeration(e, ..) => Some(e),
            _ => None,
        }
    }
}

/// The FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    /// fmi2Real.
    Real,
    /// fmi2Integer (switches are read and set as integers).
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// One FMI variable.
pub struct Variable<M> {
    /// The name, as scripts and system structures address it.
    pub name: &'static str,
    /// The value reference (unique per base type).
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial.
    pub initial: Initial,
    /// The unit (a name of [`ModelInfo::units`]), for Reals.
    pub unit: Option<&'static str>,
    /// The display unit a tool should show by default.
    pub display_unit: Option<&'static str>,
    /// What it means.
    pub description: &'static str,
    /// How to read and write it.
    pub access: Access<M>,
    /// For a derived discrete output (a Boolean of Reals): the variables whose dependencies it
    /// shares, since a threshold cannot be probed by small perturbations.
    pub depends_like: &'static [&'static str],
}

impl<M> Variable<M> {
    /// The FMI base type through which the variable is read and written.
    pub fn base_type(&self) -> BaseType {
        match self.access {
            Access::Real(..) => BaseType::Real,
            Access::Boolean(..) => BaseType::Boolean,
            Access::Integer(..) | Access::Enumeration(..) => BaseType::Integer,
        }
    }

    /// Whether the variable has a start value in the description (parameters and inputs).
    pub fn has_start(&self) -> bool {
        self.initial == Initial::Exact
    }
}

/// A display unit: value_in_display_unit = factor * value_in_unit + offset.
#[derive(Clone, Copy, Debug)]
pub struct DisplayUnit {
    /// Its name.
    pub name: &'static str,
    /// The factor.
    pub factor: f64,
    /// The offset.
    pub offset: f64,
}

/// A unit with its exponents of the SI base units and its display units.
#[derive(Clone, Copy, Debug)]
pub struct Unit {
    /// Its name, as variables refer to it.
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub base: [i32; 8],
    /// Display units.
    pub display: &'static [DisplayUnit],
}

/// One item of an enumeration type.
#[derive(Clone, Copy, Debug)]
pub struct EnumItem {
    /// Its name.
    pub name: &'static str,
    /// Its integer value.
    pub value: i32,
    /// What it means.
    pub description: &'static str,
}

/// An enumeration type.
#[derive(Clone, Copy, Debug)]
pub struct EnumType {
    /// The type name variables refer to.
    pub name: &'static str,
    /// Its items.
    pub items: &'static [EnumItem],
}

impl EnumType {
    /// Whether v is the value of one of the items.
    pub fn contains(&self, v: i32) -> bool {
        self.items.iter().any(|i| i.value == v)
    }

    /// The smallest and the largest value of the items (FMI 2.0's `min` and `max`).
    pub fn range(&self) -> (i32, i32) {
        let values = self.items.iter().map(|i| i.value);
        (values.clone().min().unwrap_or(0), values.max().unwrap_or(0))
    }

    /// The values with their names, "1 = pinned, 2 = compliant".
    pub fn value_names(&self) -> String {
        let items: Vec<String> = self
            .items
            .iter()
            .map(|i| format!("{} = {}", i.value, i.name))
            .collect();
        items.join(", ")
    }
}

/// Static facts about a model: what the description and the documentation say besides the
/// variables.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// The model name (and the FMU's modelIdentifier).
    pub model_name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Author.
    pub author: &'static str,
    /// Version of the model.
    pub version: &'static str,
    /// Copyright notice.
    pub copyright: &'static str,
    /// License.
    pub license: &'static str,
    /// Units.
    pub units: &'static [Unit],
    /// Default experiment: start, stop, step.
    pub default_experiment: (f64, f64, f64),
    /// The model's documentation in Markdown (quick start, physics: docs/ in the repository),
    /// rendered into documentation/index.html.
    pub documentation: &'static str,
}
