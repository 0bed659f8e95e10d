//! The measured dependency table of a model ([`Dependencies`], the fmi core's type): its text,
//! which fmu_build embeds, and the table a model answers fmi3GetVariableDependencies with.
//!
//! The dependencies are those of the FMI 3.0 ModelStructure ([`super::fmi3`]), measured by
//! probing the model through its own table ([`super`]).

use crate::fmi::dependencies::Dependencies;
use crate::fmi::model::Model;

/// The measured dependencies of model M as text (what fmu_build embeds through
/// MARSROVER_DEPENDENCIES / TERRAIN_DEPENDENCIES): `vr:known.kind,known.kind;...`, the
/// unknowns ascending, each kind its fmi3DependencyKind code.
pub fn encode<M: Model>() -> String {
    super::fmi3::structure_by_vr::<M>()
        .iter()
        .map(|(vr, deps)| {
            let d: Vec<String> = deps
                .iter()
                .map(|(k, kind)| format!("{k}.{}", kind.code()))
                .collect();
            format!("{vr}:{}", d.join(","))
        })
        .collect::<Vec<_>>()
        .join(";")
}

/// Model M's table: the one fmu_build embedded, or else measured once.
pub fn cached<M: Model>(
    measured: &'static std::sync::OnceLock<Dependencies>,
    embedded: Option<Dependencies>,
) -> &'static Dependencies {
    match embedded {
        Some(d) => measured.get_or_init(|| d),
        None => measured.get_or_init(|| {
            Dependencies::parse(&encode::<M>()).expect("the measured dependency table parses")
        }),
    }
}

/// Model M's `fn dependencies()`: the table fmu_build embedded through the environment
/// variable `$var`, read at compile time into static arrays, or else measured once.
#[macro_export]
#[doc(hidden)]
macro_rules! embedded_dependencies {
    ($var:literal) => {{
        use $crate::fmi::dependencies as d;
        const TEXT: Option<&str> = option_env!($var);
        const N: (usize, usize) = match TEXT {
            Some(t) => d::counts(t),
            None => (0, 0),
        };
        static ARRAYS: ([(u32, u16, u16); N.0], [(u32, d::DependencyKind); N.1]) = match TEXT {
            Some(t) => d::arrays(t),
            None => d::arrays(""),
        };
        static TABLE: std::sync::OnceLock<d::Dependencies> = std::sync::OnceLock::new();
        let embedded = match TEXT {
            Some(_) => Some(d::Dependencies::new(&ARRAYS.0, &ARRAYS.1)),
            None => None,
        };
        $crate::description::dependencies::cached::<Self>(&TABLE, embedded)
    }};
}
