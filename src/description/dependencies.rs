//! The measured dependencies of a model's unknowns, by value reference, as the FMI 3.0 layer
//! answers fmi3GetVariableDependencies: the same table as the description's ModelStructure.
//!
//! fmu_build measures them (the probing of [`super`]) and embeds their text
//! ([`Dependencies::encode`]) at compile time, so the library only parses it
//! ([`Dependencies::parse`]). The table lives in fixed arrays: a host that unloads the library
//! leaves no heap block behind.

use crate::fmi2::Model;

/// How an unknown depends on a known, ordered by generality, with the fmi3DependencyKind codes
/// (FMI 2.0's dependenciesKind uses the same names, without `independent`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum DependencyKind {
    /// The unknown does not depend on the known.
    Independent = 0,
    /// c v with c a constant.
    Constant = 1,
    /// p v with p depending on fixed parameters.
    Fixed = 2,
    /// p v with p depending on tunable parameters.
    Tunable = 3,
    /// d v with d changing at events.
    Discrete = 4,
    /// No particular structure.
    Dependent = 5,
}

impl DependencyKind {
    /// The fmi3DependencyKind code.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The kind of an fmi3DependencyKind code.
    pub fn from_code(code: u8) -> Option<Self> {
        use DependencyKind::*;
        [Independent, Constant, Fixed, Tunable, Discrete, Dependent]
            .get(code as usize)
            .copied()
    }

    /// Its name in a description's dependenciesKind.
    pub fn name(self) -> &'static str {
        match self {
            DependencyKind::Independent => "independent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
            DependencyKind::Discrete => "discrete",
            DependencyKind::Dependent => "dependent",
        }
    }
}

/// The most unknowns a table holds.
const MAX_UNKNOWNS: usize = 256;
/// The most (unknown, known) pairs a table holds.
const MAX_PAIRS: usize = 4096;

/// Every unknown of the FMI 3.0 ModelStructure (outputs, continuous-state derivatives, event
/// indicators, initial unknowns) with the knowns it depends on, by value reference. An unknown
/// in several lists has the dependencies of its Output, ContinuousStateDerivative or
/// EventIndicator entry (those after initialisation), not those of its InitialUnknown entry.
#[derive(Clone)]
pub struct Dependencies {
    /// (unknown's value reference, first pair, end of its pairs), sorted by value reference.
    unknowns: [(u32, u16, u16); MAX_UNKNOWNS],
    n_unknowns: usize,
    pairs: [(u32, DependencyKind); MAX_PAIRS],
    n_pairs: usize,
}

impl std::fmt::Debug for Dependencies {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map()
            .entries(self.unknowns().map(|vr| (vr, self.of(vr).unwrap_or(&[]))))
            .finish()
    }
}

impl Dependencies {
    /// The knowns the unknown `vr` depends on, with their kinds, in ascending value reference
    /// (empty: it depends on none); None if `vr` is not an unknown of the ModelStructure.
    pub fn of(&self, vr: u32) -> Option<&[(u32, DependencyKind)]> {
        let u = &self.unknowns[..self.n_unknowns];
        let i = u.binary_search_by_key(&vr, |e| e.0).ok()?;
        let (_, start, end) = u[i];
        Some(&self.pairs[start as usize..end as usize])
    }

    /// The unknowns' value references, ascending.
    pub fn unknowns(&self) -> impl Iterator<Item = u32> + '_ {
        self.unknowns[..self.n_unknowns].iter().map(|e| e.0)
    }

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

    /// The table from [`Dependencies::encode`]'s text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut d = Dependencies {
            unknowns: [(0, 0, 0); MAX_UNKNOWNS],
            n_unknowns: 0,
            pairs: [(0, DependencyKind::Independent); MAX_PAIRS],
            n_pairs: 0,
        };
        let bad = |what: &str| format!("dependency table: {what}");
        for entry in text.split(';').filter(|e| !e.is_empty()) {
            let (vr, deps) = entry.split_once(':').ok_or_else(|| bad(entry))?;
            let vr: u32 = vr.parse().map_err(|_| bad(entry))?;
            if d.n_unknowns > 0 && d.unknowns[d.n_unknowns - 1].0 >= vr {
                return Err(bad("unknowns out of order"));
            }
            if d.n_unknowns == MAX_UNKNOWNS {
                return Err(bad("too many unknowns"));
            }
            let start = d.n_pairs;
            for pair in deps.split(',').filter(|p| !p.is_empty()) {
                let (k, kind) = pair.split_once('.').ok_or_else(|| bad(pair))?;
                let k: u32 = k.parse().map_err(|_| bad(pair))?;
                let kind = kind
                    .parse()
                    .ok()
                    .and_then(DependencyKind::from_code)
                    .ok_or_else(|| bad(pair))?;
                if d.n_pairs == MAX_PAIRS {
                    return Err(bad("too many dependencies"));
                }
                d.pairs[d.n_pairs] = (k, kind);
                d.n_pairs += 1;
            }
            d.unknowns[d.n_unknowns] = (vr, start as u16, d.n_pairs as u16);
            d.n_unknowns += 1;
        }
        Ok(d)
    }

    /// Model M's table: the one fmu_build embedded (`embedded`), or else measured once.
    pub fn cached<M: Model>(
        cell: &'static std::sync::OnceLock<Dependencies>,
        embedded: Option<&'static str>,
    ) -> &'static Dependencies {
        cell.get_or_init(|| {
            let text = match embedded {
                Some(t) => std::borrow::Cow::Borrowed(t),
                None => std::borrow::Cow::Owned(Self::encode::<M>()),
            };
            Self::parse(&text).expect("the measured dependency table parses")
        })
    }
}
