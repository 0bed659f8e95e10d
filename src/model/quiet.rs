//! Unilateral contact's quiet stretches: proofs that no support leaves the ground for a time,
//! from the state at a stretch's start. The proofs' data are computed once per parameter set;
//! the proof itself ([`Quiet::horizon`]) runs in the step.

use super::columns::axpy;
use super::settle::Settled;
use super::system::{System, VecU, VecX, NU, NX};

/// Number of supports.
const NS: usize = 3;

/// One support: its deflection d = row . x - sel . u (section 2's geometry; the compliant
/// mount's pair at the axle pin), rate k, damping c and static load w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    /// The deflection's row of x.
    pub row: [f64; NX],
    /// Its input selection.
    pub sel: [f64; NU],
    /// The support's rate, N/m.
    pub k: f64,
    /// Its damping, N s/m.
    pub c: f64,
    /// Its static load, N.
    pub w: f64,
}

/// A proof that no support leaves the ground for a time, from the state at its start: the
/// six switching functions of every support on the ground are g = s . z + w with
/// z = [xi, u, u'] (xi the shifted state of that system), and z' = M z with
/// M = [[A, B, 0], [0, 0, I], [0, 0, 0]] (xi' = A xi + B u, inputs linear in time). In the
/// norm |z| = max_j |z_j| / D_j (D > 0 any scaling), with mu >= 0 at least the logarithmic
/// norm of M in it (so |e^{M r}| <= e^{mu r} for r >= 0) and the dual norm |v|* = sum_j |v_j| D_j:
///   |g(t) - g(0)| = |int_0^t (s M) e^{M r} z(0) dr| <= |s M|* |z(0)| (e^{mu t} - 1) / mu.
/// For t <= T that is at most (e^{mu T} - 1) / mu (T at mu = 0), so g stays above zero
/// through the whole time T if g(0) exceeds that bound: nothing can switch, exactly, whatever the cubic would say.
#[derive(Clone, Debug, PartialEq)]
pub struct Quiet {
    // The six switching functions [spring, total] per support, by columns of xi, u, u'.
    sx: Cols<NX>,
    su: Cols<NU>,
    sd: Cols<NU>,
    w: [f64; 2 * NS],
    // 1 / D of xi, u and u'.
    inv_x: [f64; NX],
    inv_u: [f64; NU],
    inv_d: [f64; NU],
    // mu, and |s M|* and |s|* (the latter for the rounding of g(0)) of each function.
    mu: f64,
    rate: [f64; 2 * NS],
    size: [f64; 2 * NS],
    // The bound for all time under held inputs, where one is verified (see Settled).
    settled: Option<Settled<NX, NU, { 2 * NS }>>,
}

/// Columns of the six switching functions, 16-byte aligned (a column is three pairs), so that
/// the proof's products take their pairs as aligned memory operands.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(16))]
struct Cols<const C: usize>([[f64; 2 * NS]; C]);

// The assembly reads best with explicit indices, as the bound is written.
#[allow(clippy::needless_range_loop)]
impl Quiet {
    /// The proof's data for the system with every support on the ground.
    pub fn new(sys: &System, supports: &[Support; NS]) -> Self {
        // The functions, from x = xi + B1 u and x' = A xi + B u + B1 u' (every support on the
        // ground: no constant forcing).
        let mut s = [[0.0; NX + 2 * NU]; 2 * NS];
        let mut w = [0.0; 2 * NS];
        for (k, sp) in supports.iter().enumerate() {
            let row = VecX::from_column_slice(&sp.row);
            // d = row . xi + (row B1 - sel) u.
            let du = row.transpose() * sys.b1;
            // d' = row A xi + row B u + (row B1 - sel) u'.
            let ra = row.transpose() * sys.a;
            let rb = row.transpose() * sys.b;
            let (mut d, mut d1) = ([0.0; NX + 2 * NU], [0.0; NX + 2 * NU]);
            for j in 0..NX {
                d[j] = sp.row[j];
                d1[j] = ra[j];
            }
            for j in 0..NU {
                d[NX + j] = du[j] - sp.sel[j];
                d1[NX + j] = rb[j];
                d1[NX + NU + j] = du[j] - sp.sel[j];
            }
            for j in 0..NX + 2 * NU {
                s[2 * k][j] = -sp.k * d[j];
                s[2 * k + 1][j] = -sp.k * d[j] - sp.c * d1[j];
            }
            w[2 * k] = sp.w;
            w[2 * k + 1] = sp.w;
        }
        // M, over z = [xi, u, u'].
        const NZ: usize = NX + 2 * NU;
        let mut m = [[0.0; NZ]; NZ];
        for i in 0..NX {
            for j in 0..NX {
                m[i][j] = sys.a[(i, j)];
            }
            for j in 0..NU {
                m[i][NX + j] = sys.b[(i, j)];
            }
        }
        for j in 0..NU {
            m[NX + j][NX + NU + j] = 1.0;
        }
        // The scaling: positions 1, rates omega; an input as the position that moves the rates
        // as much as a ground height of 1 does (a force: the force of a unit deflection), its
        // slope omega times that. Any scaling gives a valid bound; the omega kept is the one of
        // the tightest bound over 10 ms for a state of every component at its scale.
        let col = |j: usize| (3..6).map(|i| sys.b0[(i, j)].abs()).fold(0.0, f64::max);
        let ground = (0..4).map(col).fold(0.0, f64::max);
        let scaling = |omega: f64| -> [f64; NZ] {
            let mut dz = [1.0; NZ];
            for d in &mut dz[3..6] {
                *d = omega;
            }
            for j in 0..NU {
                let du = if col(j) > 0.0 && ground > 0.0 {
                    ground / col(j)
                } else {
                    1.0
                };
                dz[NX + j] = du;
                dz[NX + NU + j] = omega * du;
            }
            dz
        };
        // The logarithmic norm of M in that norm (|e^{M r}| <= e^{mu r}, Lozinskii), not
        // below 0: mu = max_i (M_ii + sum_{j != i} |M_ij| D_j / D_i).
        let log_norm = |dz: &[f64; NZ]| -> f64 {
            (0..NZ)
                .map(|i| {
                    m[i][i]
                        + (0..NZ)
                            .filter(|&j| j != i)
                            .map(|j| m[i][j].abs() * dz[j])
                            .sum::<f64>()
                            / dz[i]
                })
                .fold(0.0, f64::max)
        };
        // |s M| of each function, once for every scaling tried.
        let sm: [[f64; NZ]; 2 * NS] = std::array::from_fn(|f| {
            std::array::from_fn(|j| (0..NZ).map(|i| s[f][i] * m[i][j]).sum::<f64>().abs())
        });
        let rates = |dz: &[f64; NZ]| -> [f64; 2 * NS] {
            std::array::from_fn(|f| (0..NZ).map(|j| sm[f][j] * dz[j]).sum())
        };
        let (mut tightest, mut best, mut dz) = (f64::INFINITY, f64::INFINITY, [1.0; NZ]);
        for e in -40..=80 {
            let d = scaling(2f64.powf(e as f64 / 4.0));
            let mu = log_norm(&d);
            let r = rates(&d);
            let h = 1e-2;
            let bound = (0..2 * NS)
                .map(|f| r[f] * h * (1.0 + 0.72 * mu * h) / w[f])
                .fold(0.0, f64::max);
            if bound < tightest {
                (tightest, best, dz) = (bound, mu, d);
            }
        }
        let rate = rates(&dz);
        let size: [f64; 2 * NS] =
            std::array::from_fn(|f| (0..NZ).map(|j| s[f][j].abs() * dz[j]).sum());
        let cols = |off: usize| -> [[f64; 2 * NS]; NU] {
            std::array::from_fn(|j| std::array::from_fn(|f| s[f][off + j]))
        };
        // The proof assumes no constant forcing (true with every support on the ground).
        if sys
            .bias
            .iter()
            .chain(&sys.state_offset)
            .chain(&sys.input_bias)
            .any(|&v| v != 0.0)
        {
            best = f64::INFINITY;
        }
        // The same functions' bound for all time under held inputs (none without a finite mu:
        // then there is constant forcing, or the scaling failed).
        let settled = if best.is_finite() {
            Settled::new(&sys.a, &sys.b, &s, &w, &dz)
        } else {
            None
        };
        Quiet {
            settled,
            sx: Cols(std::array::from_fn(|j| std::array::from_fn(|f| s[f][j]))),
            su: Cols(cols(NX)),
            sd: Cols(cols(NX + NU)),
            w,
            inv_x: std::array::from_fn(|j| 1.0 / dz[j]),
            inv_u: std::array::from_fn(|j| 1.0 / dz[NX + j]),
            inv_d: std::array::from_fn(|j| 1.0 / dz[NX + NU + j]),
            mu: best,
            rate,
            size,
        }
    }

    /// The longest time T (at most [`QUIET_MAX`]) for which the bound proves every switching
    /// function positive throughout [0, T], or 0.
    #[inline]
    pub fn horizon(&self, xi: &VecX, u: &VecU, ud: &VecU, ramp: bool) -> f64 {
        let (x, u, ud) = (&xi.data.0[0], &u.data.0[0], &ud.data.0[0]);
        // z = max_j |z_j| / D_j by a plain comparison (one instruction, where f64::max also
        // handles NaN): a NaN in the state or inputs makes every g NaN whatever z is.
        let wider = |a: f64, b: f64| if b > a { b } else { a };
        let mut z = 0.0f64;
        for j in 0..NX {
            z = wider(z, x[j].abs() * self.inv_x[j]);
        }
        for j in 0..NU {
            z = wider(z, u[j].abs() * self.inv_u[j]);
        }
        // Held inputs and a motion settled enough that no load can reach zero however long
        // they are held: the longest stretch at once.
        if !ramp {
            if let Some(s) = &self.settled {
                if s.holds(x, u, z) {
                    return QUIET_MAX;
                }
            }
        }
        let mut g = self.w;
        axpy(&mut g, &self.sx.0, x);
        axpy(&mut g, &self.su.0, u);
        if ramp {
            axpy(&mut g, &self.sd.0, ud);
            for j in 0..NU {
                z = wider(z, ud[j].abs() * self.inv_d[j]);
            }
        }
        // The largest phi = (e^{mu T} - 1) / mu with g > (rate phi + 1e-12 size) z +
        // 1e-12 |w| for every function (the margins: the rounding of g, 1e-12 of its terms'
        // size, far above 16 ulps). Nothing not finite passes: a NaN makes every g NaN (the
        // sums do not drop it), an infinity makes z and the products infinite.
        let mut phi = f64::INFINITY;
        for f in 0..2 * NS {
            let room = g[f] - 1e-12 * (self.size[f] * z + self.w[f].abs());
            let rate = self.rate[f] * z;
            // Also false for a NaN.
            if !(room > 0.0 && rate < f64::INFINITY) {
                return 0.0;
            }
            if room < phi * rate {
                phi = room / rate;
            }
        }
        // T from phi, with a margin of 1e-6 for the rounding of both.
        let phi = phi * (1.0 - 1e-6);
        let t = if self.mu > 0.0 {
            (self.mu * phi).ln_1p() / self.mu
        } else {
            phi
        };
        // An infinite mu (no bound) makes t NaN, which min would turn into QUIET_MAX.
        if t.is_nan() {
            return 0.0;
        }
        t.min(QUIET_MAX)
    }
}

/// The longest time proven quiet at once, in seconds, so that the rounding of the steps taken
/// within it (against the exact solution the proof is about) stays far below its margins.
pub const QUIET_MAX: f64 = 1.0;

// For the tests: what is proven without each proof.
#[cfg(test)]
impl Quiet {
    /// Drops the proofs.
    pub fn drop_bounds(&mut self, log_norm: bool, settling: bool) {
        if log_norm {
            self.mu = f64::INFINITY;
        }
        if settling {
            self.settled = None;
        }
    }

    /// Whether the settling bound exists.
    pub fn settles(&self) -> bool {
        self.settled.is_some()
    }
}
