//! Exact discretisation of the shifted system xi' = A xi + B u with u linear over a step, and a
//! small cache of discretisations keyed by the step size.

use super::columns::{axpy, product};
use super::system::{MatX, MatXU, System, VecU, VecX, NU, NX};
use nalgebra::SMatrix;
use std::sync::Arc;

/// Rows of a stored column: NX padded to whole pairs of f64, so that every column operation is
/// packed SSE2 arithmetic (a 7-row column leaves a scalar tail and costs shuffles).
const ROWS: usize = 8;

/// A map's columns, padded to 8 rows (the padding 0) and 16-byte aligned, so that its pairs
/// are aligned memory operands.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
struct Columns<const C: usize>([[f64; ROWS]; C]);

impl<const C: usize> Columns<C> {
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
    /// The exponential of the augmented block matrix M = [[A h, B h, 0], [0, 0, I h], [0, 0, 0]],
    /// [[phi, gamma0, gamma1], [0, I, I h], [0, 0, I]], computed by its blocks: scaling and
    /// squaring, with the blocks at h / 2^s (|A h|_1 / 2^s <= 1/2) from their Taylor series
    /// (truncated below 1e-19 of their size), then s squarings of the block matrix.
    // Out of line: called from several places (the library stays small). The block algebra
    // reads best with explicit indices.
    #[inline(never)]
    #[allow(clippy::needless_range_loop)]
    pub fn new(sys: &System, h: f64) -> Self {
        let mut x: Square = std::array::from_fn(|j| pad(|i| sys.a[(i, j)] * h));
        let mut g0: [[f64; ROWS]; NU] = std::array::from_fn(|j| pad(|i| sys.b[(i, j)] * h));
        // A power that overflows (parameters many orders of magnitude off) would take many
        // squarings for nothing: such a map is all NaN instead, and the step that uses it is
        // refused as not finite. Real vehicles stay below |A h| = 1e12 or so.
        let (mut frob, mut norm) = ((NU as f64) * h * h, 0.0f64);
        for j in 0..NX {
            let mut col = 0.0;
            for i in 0..NX {
                frob += x[j][i] * x[j][i] + g0[j][i] * g0[j][i];
                col += x[j][i].abs();
            }
            norm = norm.max(col);
        }
        if frob.is_nan() || frob >= 1e60 {
            let nan = Columns([[f64::NAN; ROWS]; NU]);
            return Discretisation {
                phi: Columns([[f64::NAN; ROWS]; NX]),
                gamma0: nan,
                gamma1: nan,
            };
        }
        let (mut squarings, mut scale) = (0u32, 1.0);
        while norm * scale > 0.5 {
            scale *= 0.5;
            squarings += 1;
        }
        let mut tau = h * scale;
        for j in 0..NX {
            for i in 0..ROWS {
                x[j][i] *= scale;
                g0[j][i] *= scale;
            }
        }
        // s2 = sum_k X^k / (k + 2)!, s1 = I + X s2, phi = I + X s1 (|X| <= 1/2: the terms past
        // k = 14 are below 0.5^15 / 17! = 1e-19).
        const DEGREE: usize = 14;
        let mut inv_fact = [1.0; DEGREE + 3];
        for k in 1..DEGREE + 3 {
            inv_fact[k] = inv_fact[k - 1] / k as f64;
        }
        let mut s2 = [[0.0; ROWS]; NX];
        lmul(&x, &mut s2, inv_fact[DEGREE + 2]);
        for k in (0..DEGREE).rev() {
            lmul(&x, &mut s2, inv_fact[k + 2]);
        }
        let mut s1 = s2;
        lmul(&x, &mut s1, 1.0);
        let mut phi = s1;
        lmul(&x, &mut phi, 1.0);
        let mut g1 = g0;
        lmul(&s2, &mut g1, 0.0);
        lmul(&s1, &mut g0, 0.0);
        for j in 0..NU {
            for i in 0..ROWS {
                g1[j][i] *= tau;
            }
        }
        for _ in 0..squarings {
            // E(2 tau) = E(tau)^2: phi^2, phi g0 + g0, phi g1 + tau g0 + g1.
            let (mut pg0, mut pg1, mut p2) = (g0, g1, phi);
            lmul(&phi, &mut pg1, 0.0);
            lmul(&phi, &mut pg0, 0.0);
            lmul(&phi, &mut p2, 0.0);
            for j in 0..NU {
                for i in 0..ROWS {
                    g1[j][i] += pg1[j][i] + tau * g0[j][i];
                    g0[j][i] += pg0[j][i];
                }
            }
            phi = p2;
            tau *= 2.0;
        }
        Discretisation {
            phi: Columns(phi),
            gamma0: Columns(g0),
            gamma1: Columns(g1),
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

/// A state-sized square matrix by padded columns.
type Square = [[f64; ROWS]; NX];

// The step's input matrices are square too (lmul takes both).
const _: () = assert!(NU == NX);

/// A padded column from its entries.
fn pad(f: impl Fn(usize) -> f64) -> [f64; ROWS] {
    std::array::from_fn(|i| if i < NX { f(i) } else { 0.0 })
}

/// b = a b + d I of a square a and a state-sized square b (the matrices of a step are NX
/// by NX = NU).
#[inline(never)]
#[allow(clippy::needless_range_loop)]
fn lmul(a: &Square, b: &mut Square, d: f64) {
    let mut c = [[0.0; ROWS]; NX];
    for j in 0..NX {
        for k in 0..NX {
            for i in 0..ROWS {
                c[j][i] += a[k][i] * b[j][k];
            }
        }
        c[j][j] += d;
    }
    *b = c;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::{Coupling, FrontMount, Params};

    // The block exponential equals nalgebra's Pade exponential of the whole augmented matrix
    // (a second algorithm) in every variant, from steps far below the vehicle's periods to
    // far above them (many squarings), to rounding: 2e-15 (1 + h / 1 ms) of each block's size.
    #[test]
    fn the_block_exponential_is_the_augmented_matrix_exponential() {
        const NAUG: usize = NX + 2 * NU;
        for front_mount in [FrontMount::Pinned, FrontMount::Compliant] {
            for coupling in [Coupling::Thesis, Coupling::Full] {
                let p = Params {
                    front_mount,
                    coupling,
                    ..Params::default()
                };
                let sys = System::new(&p);
                for h in [1e-6, 1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0] {
                    let mut m = SMatrix::<f64, NAUG, NAUG>::zeros();
                    m.fixed_view_mut::<NX, NX>(0, 0).copy_from(&(sys.a * h));
                    m.fixed_view_mut::<NX, NU>(0, NX).copy_from(&(sys.b * h));
                    for i in 0..NU {
                        m[(NX + i, NX + NU + i)] = h;
                    }
                    let e = m.exp();
                    let d = Discretisation::new(&sys, h);
                    let blocks = [
                        (
                            d.phi().as_slice().to_vec(),
                            e.fixed_view::<NX, NX>(0, 0)
                                .into_owned()
                                .as_slice()
                                .to_vec(),
                        ),
                        (
                            d.gamma0().as_slice().to_vec(),
                            e.fixed_view::<NX, NU>(0, NX)
                                .into_owned()
                                .as_slice()
                                .to_vec(),
                        ),
                        (
                            d.gamma1().as_slice().to_vec(),
                            e.fixed_view::<NX, NU>(0, NX + NU)
                                .into_owned()
                                .as_slice()
                                .to_vec(),
                        ),
                    ];
                    for (k, (ours, pade)) in blocks.iter().enumerate() {
                        let size = pade.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                        let err = ours
                            .iter()
                            .zip(pade)
                            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                        // Both squarings' rounding grows with h: at 1 ms they agree to 5e-16.
                        let tol = 2e-15 * (1.0 + h / 1e-3);
                        assert!(err <= tol * size, "{front_mount:?} {coupling:?} h {h}: block {k} off by {err:e} of {size:e}");
                    }
                }
            }
        }
    }
}
