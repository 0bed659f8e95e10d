//! The dependencies of a model's unknowns, by value reference, as the FMI 3.0 layer answers
//! fmi3GetVariableDependencies: the same table as the description's ModelStructure.
//!
//! The description layer measures them ([`crate::description::dependencies`]) and fmu_build
//! embeds their text at compile time, where this module's const parser reads it into static
//! arrays ([`embedded_dependencies!`](crate::embedded_dependencies)): the library carries the
//! table, not a parser, and a host that unloads it leaves no heap block behind.

use std::borrow::Cow;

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
    pub const fn from_code(code: u8) -> Option<Self> {
        use DependencyKind::*;
        match code {
            0 => Some(Independent),
            1 => Some(Constant),
            2 => Some(Fixed),
            3 => Some(Tunable),
            4 => Some(Discrete),
            5 => Some(Dependent),
            _ => None,
        }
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

/// One unknown: its value reference and the range of its pairs.
type Unknown = (u32, u16, u16);
/// One (known, kind) pair.
type Pair = (u32, DependencyKind);

/// Every unknown of the FMI 3.0 ModelStructure (outputs, continuous-state derivatives, event
/// indicators, initial unknowns) with the knowns it depends on, by value reference. An unknown
/// in several lists has the dependencies of its Output, ContinuousStateDerivative or
/// EventIndicator entry (those after initialisation), not those of its InitialUnknown entry.
#[derive(Clone)]
pub struct Dependencies {
    /// (unknown's value reference, first pair, end of its pairs), sorted by value reference.
    unknowns: Cow<'static, [Unknown]>,
    pairs: Cow<'static, [Pair]>,
}

impl std::fmt::Debug for Dependencies {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map()
            .entries(self.unknowns().map(|vr| (vr, self.of(vr).unwrap_or(&[]))))
            .finish()
    }
}

/// The text [`Dependencies::parse`] reads (what the description layer's measuring writes).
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
    pub fn of(&self, vr: u32) -> Option<&[Pair]> {
        let i = self.unknowns.binary_search_by_key(&vr, |e| e.0).ok()?;
        let (_, start, end) = self.unknowns[i];
        Some(&self.pairs[start as usize..end as usize])
    }

    /// The unknowns' value references, ascending.
    pub fn unknowns(&self) -> impl Iterator<Item = u32> + '_ {
        self.unknowns.iter().map(|e| e.0)
    }

    /// A table of static arrays (what [`embedded_dependencies!`](crate::embedded_dependencies)
    /// makes).
    pub const fn new(unknowns: &'static [Unknown], pairs: &'static [Pair]) -> Self {
        Dependencies {
            unknowns: Cow::Borrowed(unknowns),
            pairs: Cow::Borrowed(pairs),
        }
    }

    /// The table from its text (`vr:known.kind,...;...`), in arrays of its own.
    pub fn parse(text: &str) -> Result<Self, &'static str> {
        let (n_unknowns, n_pairs) = scan(text.as_bytes(), &mut [], &mut [])?;
        let mut unknowns = vec![(0, 0, 0); n_unknowns];
        let mut pairs = vec![(0, DependencyKind::Independent); n_pairs];
        scan(text.as_bytes(), &mut unknowns, &mut pairs)?;
        Ok(Dependencies {
            unknowns: Cow::Owned(unknowns),
            pairs: Cow::Owned(pairs),
        })
    }
}

/// A decimal number at `b[i..]`, up to the next separator: (value, index after it).
const fn number(b: &[u8], mut i: usize) -> Result<(u32, usize), &'static str> {
    let start = i;
    let mut v: u32 = 0;
    while i < b.len() && b[i].is_ascii_digit() {
        v = match v.checked_mul(10) {
            Some(x) => match x.checked_add((b[i] - b'0') as u32) {
                Some(y) => y,
                None => return Err("dependency table: a number out of range"),
            },
            None => return Err("dependency table: a number out of range"),
        };
        i += 1;
    }
    if i == start {
        return Err("dependency table: a number expected");
    }
    Ok((v, i))
}

/// Reads `vr:known.kind,known.kind;...` (empty entries skipped), writing the unknowns and the
/// pairs into the arrays as far as they reach; returns how many of each the text has. With
/// empty arrays it only counts (const: embedded tables are read at compile time).
const fn scan(
    b: &[u8],
    unknowns: &mut [Unknown],
    pairs: &mut [Pair],
) -> Result<(usize, usize), &'static str> {
    let (mut nu, mut np, mut i) = (0usize, 0usize, 0usize);
    let mut last: Option<u32> = None;
    while i < b.len() {
        if b[i] == b';' {
            i += 1;
            continue;
        }
        let (vr, j) = match number(b, i) {
            Ok(r) => r,
            Err(e) => return Err(e),
        };
        if j >= b.len() || b[j] != b':' {
            return Err("dependency table: an unknown without ':'");
        }
        if let Some(l) = last {
            if l >= vr {
                return Err("dependency table: unknowns out of order");
            }
        }
        last = Some(vr);
        i = j + 1;
        let first = np;
        while i < b.len() && b[i] != b';' {
            if b[i] == b',' {
                i += 1;
                continue;
            }
            let (k, j) = match number(b, i) {
                Ok(r) => r,
                Err(e) => return Err(e),
            };
            if j >= b.len() || b[j] != b'.' {
                return Err("dependency table: a known without '.kind'");
            }
            let (code, j) = match number(b, j + 1) {
                Ok(r) => r,
                Err(e) => return Err(e),
            };
            let kind = match DependencyKind::from_code(if code < 256 { code as u8 } else { 255 }) {
                Some(kind) => kind,
                None => return Err("dependency table: an unknown dependency kind"),
            };
            if j < b.len() && b[j] != b',' && b[j] != b';' {
                return Err("dependency table: a pair not followed by ',' or ';'");
            }
            if np < pairs.len() {
                pairs[np] = (k, kind);
            }
            np += 1;
            i = j;
        }
        if np > u16::MAX as usize {
            return Err("dependency table: too many dependencies");
        }
        if nu < unknowns.len() {
            unknowns[nu] = (vr, first as u16, np as u16);
        }
        nu += 1;
    }
    Ok((nu, np))
}

/// The counts of an embedded table's unknowns and pairs (compile time).
pub const fn counts(text: &str) -> (usize, usize) {
    match scan(text.as_bytes(), &mut [], &mut []) {
        Ok(n) => n,
        Err(e) => panic!("{}", e),
    }
}

/// An embedded table's arrays, of the sizes [`counts`] gives (compile time).
pub const fn arrays<const U: usize, const P: usize>(text: &str) -> ([Unknown; U], [Pair; P]) {
    let mut u = [(0, 0, 0); U];
    let mut p = [(0, DependencyKind::Independent); P];
    if let Err(e) = scan(text.as_bytes(), &mut u, &mut p) {
        panic!("{}", e);
    }
    (u, p)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
