//! Exact discretisation of the shifted system xi' = A xi + B u with u linear over a step, and a
//! small cache of discretisations keyed by the step size.

use super::columns::{axpy, product};
use super::system::{MatX, MatXU, System, VecU, VecX, NU, NX};
use nalgebra::SMatrix;
use std::sync::Arc;

const NAUG: usize = NX + 2 * NU;

/// Rows of a stored column: NX padded to whole pairs of f64, so that every column operation is
/// packed SSE2 arithmetic (a 7-row column leaves a scalar tail and costs shuffles).
const ROWS: usize = 8;

/// A map's columns, padded to 8 rows (the padding 0) and 16-byte aligned, so that its pairs
/// are aligned memory operands.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
struct Columns<const C: usize>([[f64; ROWS]; C]);

impl<const C: usize> Columns<C> {
    fn of(m: &SMatrix<f64, NX, C>) -> Self {
        Columns(std::array::from_fn(|j| {
            std::array::from_fn(|i| if i < NX { m[(i, j)] } else { 0.0 })
        }))
    }

    fn matrix(&self) -> SMatrix<f64, NX, C> {
        SMatrix::from_fn(|i, j| self.0[j][i])
    }
}

/// The exact map of one step of length h: xi(h) = phi xi(0) + gamma0 u(0) + gamma1 u',
/// stored by columns (the order in which a step uses them).
#[derive(Clone, Debug, PartialEq)]
pub struct Discretisation {
    phi: Columns<NX>,
    gamma0: Columns<NU>,
    gamma1: Columns<NU>,
}

impl Discretisation {
    /// One matrix exponential of the augmented block matrix [[A h, B h, 0], [0, 0, I h], [0, 0, 0]].
    // Out of line: called from several places, and large (the library stays small).
    #[inline(never)]
    pub fn new(sys: &System, h: f64) -> Self {
        let mut m = SMatrix::<f64, NAUG, NAUG>::zeros();
        m.fixed_view_mut::<NX, NX>(0, 0).copy_from(&(sys.a * h));
        m.fixed_view_mut::<NX, NU>(0, NX).copy_from(&(sys.b * h));
        for i in 0..NU {
            m[(NX + i, NX + NU + i)] = h;
        }
        // nalgebra's exp squares ceil(log2 |m^k|) times (k up to 10): a power that overflows
        // (parameters many orders of magnitude off) would make that never end. Such a map is
        // all NaN instead, and the step that uses it is refused as not finite. Real vehicles
        // stay below |A h| = 1e12 or so.
        let e = if m.norm() < 1e30 {
            m.exp()
        } else {
            SMatrix::<f64, NAUG, NAUG>::from_element(f64::NAN)
        };
        Discretisation {
            phi: Columns::of(&e.fixed_view::<NX, NX>(0, 0).into_owned()),
            gamma0: Columns::of(&e.fixed_view::<NX, NU>(0, NX).into_owned()),
            gamma1: Columns::of(&e.fixed_view::<NX, NU>(0, NX + NU).into_owned()),
        }
    }

    /// e^{A h}.
    pub fn phi(&self) -> MatX {
        self.phi.matrix()
    }

    /// The integral of e^{A (h - s)} B over the step.
    pub fn gamma0(&self) -> MatXU {
        self.gamma0.matrix()
    }

    /// The integral of e^{A (h - s)} B s over the step (the ramp's response).
    pub fn gamma1(&self) -> MatXU {
        self.gamma1.matrix()
    }

    /// Advances a shifted state by one step with the input held at u. Returns false, and
    /// leaves xi as it was, if the new state would not be finite.
    #[inline]
    pub fn advance_held(&self, xi: &mut VecX, u: &VecU) -> bool {
        let mut gu = product(&self.gamma0.0, &u.data.0[0]);
        self.finish(xi, &mut gu)
    }

    /// Advances a shifted state by one step from input u with slope ud. Returns false, and
    /// leaves xi as it was, if the new state would not be finite.
    #[inline]
    pub fn advance(&self, xi: &mut VecX, u: &VecU, ud: &VecU) -> bool {
        let mut gu = product(&self.gamma0.0, &u.data.0[0]);
        axpy(&mut gu, &self.gamma1.0, &ud.data.0[0]);
        self.finish(xi, &mut gu)
    }

    /// xi = phi xi + the input part gu. The input part is summed apart from phi xi, so that
    /// only phi xi lies on the step-to-step dependency chain. The finiteness test sums all
    /// eight rows (the padding is 0): that keeps the padding row in use, so the arithmetic
    /// stays in whole pairs; a sum is finite only if every term is.
    #[inline(always)]
    fn finish(&self, xi: &mut VecX, gu: &mut [f64; ROWS]) -> bool {
        let px = product(&self.phi.0, &xi.data.0[0]);
        for (g, p) in gu.iter_mut().zip(&px) {
            *g += p;
        }
        let x = gu;
        let sum = ((x[0] + x[2]) + (x[4] + x[6])) + ((x[1] + x[3]) + (x[5] + x[7]));
        let finite = sum.is_finite();
        if finite {
            xi.data.0[0].copy_from_slice(&x[..NX]);
        }
        finite
    }
}

/// How many step sizes the cache keeps: enough for a master that alternates between a regular
/// step and a shortened one, or a few step sizes of a multi-rate system.
pub const CACHE_SLOTS: usize = 4;

/// A cache slot: (step size bits, contact mask), last use, the map.
type Slot = ((u64, u8), u64, Arc<Discretisation>);

/// Discretisations of the most recently used step sizes, least recently used evicted first.
#[derive(Clone, Debug, Default)]
pub struct Cache {
    // (key, last use, map); the key is the step size's bits and the contact mask. Shared with
    // the FMU states saved from this cache, so a saved state copies four pointers, not four maps.
    slots: [Option<Slot>; CACHE_SLOTS],
    clock: u64,
    misses: u64,
    // The slot of the last lookup.
    last: usize,
}

impl Cache {
    /// The discretisation for step h, computed once per step size while it stays in the cache.
    #[inline]
    pub fn get(&mut self, sys: &System, h: f64) -> &Discretisation {
        let key = (h.to_bits(), sys.mask);
        // The usual case, the step size of the last lookup, costs one comparison: the slot in
        // use needs no time stamp, as it is the most recent by definition.
        let idx = match &self.slots[self.last] {
            Some((k, _, _)) if *k == key => self.last,
            _ => self.switch(sys, key),
        };
        &self.slots[idx].as_ref().expect("slot filled").2
    }

    // Another step size: stamps the slot left, then finds or fills the slot for this one.
    #[cold]
    #[inline(never)]
    fn switch(&mut self, sys: &System, key: (u64, u8)) -> usize {
        self.clock += 1;
        if let Some(s) = self.slots[self.last].as_mut() {
            s.1 = self.clock;
        }
        self.clock += 1;
        let clock = self.clock;
        let found = self
            .slots
            .iter()
            .position(|s| matches!(s, Some((k, _, _)) if *k == key));
        let idx = match found {
            Some(i) => i,
            None => {
                self.misses += 1;
                let victim = (0..CACHE_SLOTS)
                    .min_by_key(|&i| self.slots[i].as_ref().map_or(0, |s| s.1))
                    .unwrap_or(0);
                let d = Discretisation::new(sys, f64::from_bits(key.0));
                // The evicted map's block is reused unless a saved state still shares it: no
                // allocation once the cache is full.
                let slot = &mut self.slots[victim];
                match slot.as_mut().and_then(|(_, _, b)| Arc::get_mut(b)) {
                    Some(b) => {
                        *b = d;
                        slot.as_mut().expect("filled").0 = key;
                    }
                    None => *slot = Some((key, clock, Arc::new(d))),
                }
                victim
            }
        };
        self.last = idx;
        self.slots[idx].as_mut().expect("slot filled above").1 = clock;
        idx
    }

    /// Forgets every discretisation (the system changed).
    pub fn clear(&mut self) {
        self.slots = Default::default();
    }

    /// How many matrix exponentials the cache has computed so far.
    pub fn misses(&self) -> u64 {
        self.misses
    }
}
