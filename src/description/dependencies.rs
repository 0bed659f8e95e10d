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

/// The text [`Dependencies::parse`] reads (and [`Dependencies::encode`] writes).
impl std::fmt::Display for Dependencies {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, vr) in self.unknowns().enumerate() {
            write!(f, "{}{vr}:", if i > 0 { ";" } else { "" })?;
            for (j, (k, kind)) in self.of(vr).unwrap_or(&[]).iter().enumerate() {
                write!(f, "{}{k}.{}", if j > 0 { "," } else { "" }, kind.code())?;
            }
        }
        Ok(())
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
    // Always inlined, and the branch taken outside the initialiser: with `embedded` a
    // constant, the measuring branch is dead code and the shipped library carries no probing.
    #[inline(always)]
    pub fn cached<M: Model>(
        cell: &'static std::sync::OnceLock<Dependencies>,
        embedded: Option<&'static str>,
    ) -> &'static Dependencies {
        match embedded {
            Some(t) => cell.get_or_init(|| Self::parse(t).expect("the embedded table parses")),
            None => cell.get_or_init(|| {
                Self::parse(&Self::encode::<M>()).expect("the measured dependency table parses")
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rover::RoverFmu;
    use crate::terrain::TerrainFmu;

    #[test]
    fn kinds_keep_their_fmi3_codes() {
        use DependencyKind::*;
        for (kind, code) in [
            (Independent, 0),
            (Constant, 1),
            (Fixed, 2),
            (Tunable, 3),
            (Discrete, 4),
            (Dependent, 5),
        ] {
            assert_eq!(kind.code(), code);
            assert_eq!(DependencyKind::from_code(code), Some(kind));
        }
        assert_eq!(DependencyKind::from_code(6), None);
    }

    /// The text encodes the table and reads back to the same table, for both models.
    fn round_trip<M: Model>() {
        let text = Dependencies::encode::<M>();
        let d = Dependencies::parse(&text).expect("parses");
        assert_eq!(d.to_string(), text);
        assert_eq!(
            Dependencies::parse(&d.to_string()).unwrap().to_string(),
            text
        );
        assert_eq!(M::dependencies().to_string(), text);
    }

    #[test]
    fn encode_and_parse_round_trip() {
        round_trip::<RoverFmu>();
        round_trip::<TerrainFmu>();
    }

    #[test]
    fn parse_reads_what_it_is_given() {
        let d = Dependencies::parse("3:;7:1.1,4.5;10:7.3").unwrap();
        assert_eq!(d.of(3), Some(&[][..]));
        assert_eq!(
            d.of(7),
            Some(
                &[
                    (1, DependencyKind::Constant),
                    (4, DependencyKind::Dependent)
                ][..]
            )
        );
        assert_eq!(d.of(10), Some(&[(7, DependencyKind::Tunable)][..]));
        assert_eq!(d.of(4), None);
        assert_eq!(d.unknowns().collect::<Vec<_>>(), [3, 7, 10]);
        assert_eq!(Dependencies::parse("").unwrap().unknowns().count(), 0);
        for bad in [
            "7", "7:1", "7:1.6", "7:x.1", "x:1.1", "7:;3:", "7:;7:", "7:1.1;",
        ] {
            let parsed = Dependencies::parse(bad).map(|d| d.to_string());
            if bad == "7:1.1;" {
                // A trailing separator is an empty entry, skipped.
                assert_eq!(parsed.as_deref(), Ok("7:1.1"));
            } else {
                assert!(parsed.is_err(), "{bad} parsed as {parsed:?}");
            }
        }
    }

    /// The (valueReference, dependencies, dependenciesKind) of the elements `tag` of an FMI 3.0
    /// ModelStructure.
    fn listed(xml: &str, tag: &str) -> Vec<(u32, Vec<(u32, DependencyKind)>)> {
        let attr = |e: &str, name: &str| -> String {
            let at = e.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
            e[at..at + e[at..].find('"').unwrap()].to_string()
        };
        let names = [
            "independent",
            "constant",
            "fixed",
            "tunable",
            "discrete",
            "dependent",
        ];
        xml.split(&format!("<{tag} "))
            .skip(1)
            .map(|e| {
                let e = &format!(" {}", &e[..e.find("/>").unwrap()]);
                let deps = attr(e, "dependencies");
                let kinds = attr(e, "dependenciesKind");
                let pairs = deps
                    .split_whitespace()
                    .zip(kinds.split_whitespace())
                    .map(|(k, kind)| {
                        let code = names.iter().position(|n| *n == kind).unwrap() as u8;
                        (k.parse().unwrap(), DependencyKind::from_code(code).unwrap())
                    })
                    .collect();
                (attr(e, "valueReference").parse().unwrap(), pairs)
            })
            .collect()
    }

    /// `of` answers for exactly the unknowns of the description's ModelStructure, with the
    /// dependencies it lists: those after initialisation where an unknown is listed twice.
    fn of_agrees_with_the_description<M: Model>() {
        let xml = crate::description::fmi3::model_description::<M>();
        let d = M::dependencies();
        let mut seen = vec![];
        for tag in ["Output", "ContinuousStateDerivative", "EventIndicator"] {
            for (vr, deps) in listed(&xml, tag) {
                assert_eq!(d.of(vr), Some(&deps[..]), "{tag} {vr}");
                seen.push(vr);
            }
        }
        for (vr, deps) in listed(&xml, "InitialUnknown") {
            if !seen.contains(&vr) {
                assert_eq!(d.of(vr), Some(&deps[..]), "InitialUnknown {vr}");
                seen.push(vr);
            }
        }
        seen.sort_unstable();
        assert_eq!(d.unknowns().collect::<Vec<_>>(), seen);
    }

    #[test]
    fn of_agrees_with_the_generated_description() {
        of_agrees_with_the_description::<RoverFmu>();
        of_agrees_with_the_description::<TerrainFmu>();
    }

    #[test]
    fn dependencies_follow_the_physics() {
        let vr = |name: &str| {
            RoverFmu::variables()
                .iter()
                .find(|v| v.name == name)
                .unwrap()
                .vr
        };
        let knowns = |name: &str| -> Vec<u32> {
            let d = RoverFmu::dependencies().of(vr(name)).unwrap();
            d.iter().map(|p| p.0).collect()
        };
        // The displacements are states: no known of their own after initialisation.
        for name in ["y", "theta_x", "theta_z"] {
            assert_eq!(knowns(name), [], "{name}");
        }
        // The rear-left spring is compressed by its own ground only (and the body's states);
        // its total load adds the damper, so the ground's rate under it.
        let spring = knowns("switch_spring_rl");
        assert!(spring.contains(&vr("z_rl")) && spring.contains(&vr("y")));
        for other in ["z_rr", "z_fl", "z_fr", "zdot_rl", "F_y"] {
            assert!(!spring.contains(&vr(other)), "{other}");
        }
        let load = knowns("switch_load_rl");
        assert!(load.contains(&vr("zdot_rl")) && !load.contains(&vr("zdot_rr")));
        // The rover is time-invariant; the terrain moves with the time alone.
        let time = crate::description::fmi3::time_value_reference::<RoverFmu>();
        assert!(RoverFmu::dependencies()
            .unknowns()
            .all(|u| RoverFmu::dependencies()
                .of(u)
                .unwrap()
                .iter()
                .all(|p| p.0 != time)));
        let time = crate::description::fmi3::time_value_reference::<TerrainFmu>();
        for v in TerrainFmu::variables()
            .iter()
            .filter(|v| v.causality == crate::variables::Causality::Output)
        {
            assert_eq!(
                TerrainFmu::dependencies().of(v.vr),
                Some(&[(time, DependencyKind::Dependent)][..]),
                "{}",
                v.name
            );
        }
    }
}
