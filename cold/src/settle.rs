//! A proof that a linear motion under held inputs never brings a function of its state to zero:
//! the settling bound of unilateral contact's quiet stretches.
//!
//! With every support on the ground and the inputs u held, the shifted state moves as
//! xi' = A xi + B u, towards xi_e = -A^-1 B u when A is stable. Its distance e = xi + A^-1 B u
//! from there obeys e' = A e. For P > 0 with A^T P + P A < 0 (a Lyapunov function of A),
//! e^T P e never grows, so a function g = w + s . xi + s_u . u = g_inf + s . e stays within
//! |s . e| <= |R^-T s| |R e| (P = R^T R) of its final value g_inf = w + (s_u - s A^-1 B) u for
//! all time: if g_inf exceeds that, g never reaches zero, however long the inputs are held.
//!
//! States whose row and column of A are zero (the pinned axle's unused pin state) are constant:
//! they take no part, and a function that reads one is never proven.

// The linear algebra reads best with explicit indices, as it is written.
#![allow(clippy::needless_range_loop)]

use crate::columns::{axpy, product};

/// The settling bound of `F` functions of a state of `N` components and `M` inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Settled<const N: usize, const M: usize, const F: usize> {
    // e = xi + K u: K = A^-1 B by columns.
    k: [[f64; N]; M],
    // R (P = R^T R) by columns.
    r: [[f64; N]; N],
    // g_inf = w + G u: G by columns.
    g: [[f64; F]; M],
    w: [f64; F],
    // |R^-T s| of each function, with a relative margin of 1e-6 for the rounding of |R e|.
    reach: [f64; F],
    // What the rounding of g_inf and e can reach, per unit of the inputs' and the state's size
    // z = max(|xi_j| / D_j, |u_j| / D_u_j); and 1e-12 |w| for the rounding of w's sum.
    margin: [f64; F],
    wabs: [f64; F],
}

// Not generic: compiled here, for size (it runs once per parameter set).
impl Settled<7, 7, 6> {
    /// The bound of functions w + sx . xi + su . u (rows of sx and su) of the motion
    /// xi' = A xi + B u, with the state and input scales D and D_u of the caller's z; None
    /// where A has no Lyapunov function that can be verified (not stable, or too close to
    /// undamped for the rounding of its equation).
    #[inline(never)]
    pub fn new(
        a: &[[f64; 7]; 7],
        b: &[[f64; 7]; 7],
        sx: &[[f64; 7]; 6],
        su: &[[f64; 7]; 6],
        w: &[f64; 6],
        (dx, du): (&[f64; 7], &[f64; 7]),
    ) -> Option<Self> {
        const N: usize = 7;
        const M: usize = 7;
        const F: usize = 6;
        let active: Vec<usize> = (0..N)
            .filter(|&i| (0..N).any(|j| a[i][j] != 0.0 || a[j][i] != 0.0))
            .collect();
        let n = active.len();
        if n == 0 {
            return None;
        }
        // K on the active states (the others are constant: their rows of B must be zero).
        if (0..N).any(|i| !active.contains(&i) && b[i].iter().any(|&v| v != 0.0)) {
            return None;
        }
        let mut sys: Vec<Vec<f64>> = active
            .iter()
            .map(|&i| {
                let mut row: Vec<f64> = active.iter().map(|&j| a[i][j]).collect();
                row.extend_from_slice(&b[i]);
                row
            })
            .collect();
        let sol = solve(&mut sys, n)?;
        let mut k = [[0.0; N]; M];
        for (ii, &i) in active.iter().enumerate() {
            for j in 0..M {
                k[j][i] = sol[ii][j];
            }
        }
        // The Lyapunov equation A^T P + P A = -Q over the upper triangle of P, Q = diag(1/D^2).
        let idx = |i: usize, j: usize| {
            let (i, j) = (i.min(j), i.max(j));
            i * n - i * (i + 1) / 2 + j
        };
        let nu = n * (n + 1) / 2;
        let q: Vec<f64> = active.iter().map(|&i| 1.0 / (dx[i] * dx[i])).collect();
        let mut eq = vec![vec![0.0; nu + 1]; nu];
        for i in 0..n {
            for j in i..n {
                let row = &mut eq[idx(i, j)];
                for m in 0..n {
                    // (A^T P)_ij = sum_m A_mi P_mj, (P A)_ij = sum_m P_im A_mj.
                    row[idx(m, j)] += a[active[m]][active[i]];
                    row[idx(i, m)] += a[active[m]][active[j]];
                }
                row[nu] = if i == j { -q[i] } else { 0.0 };
            }
        }
        let p_up = solve(&mut eq, nu)?;
        let p = |i: usize, j: usize| p_up[idx(i, j)][0];
        let pm: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| p(i, j)).collect()).collect();
        let rm = cholesky(&pm)?;
        // Verified as computed: -(A^T P + P A) - Q / 2 must be positive definite.
        let d: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let lie: f64 = (0..n)
                            .map(|m| {
                                a[active[m]][active[i]] * pm[m][j]
                                    + pm[i][m] * a[active[m]][active[j]]
                            })
                            .sum();
                        -lie - if i == j { 0.5 * q[i] } else { 0.0 }
                    })
                    .collect()
            })
            .collect();
        cholesky(&d)?;
        let mut r = [[0.0; N]; N];
        for ii in 0..n {
            for jj in ii..n {
                r[active[jj]][active[ii]] = rm[ii][jj];
            }
        }
        // G = su - sx K, and the reach |R^-T s| (R^T y = s, forward) of each function.
        let mut g = [[0.0; F]; M];
        let mut reach = [0.0; F];
        let mut margin = [0.0; F];
        // The rounding of e = xi + K u: at most 1e-13 (D_j + sum |K_jm| D_u_m) of z per component.
        let de: Vec<f64> = active
            .iter()
            .map(|&i| 1e-13 * (dx[i] + (0..M).map(|m| k[m][i].abs() * du[m]).sum::<f64>()))
            .collect();
        // |R de| bounds what it can add to |R e|.
        let rde = (0..n)
            .map(|i| (i..n).map(|j| rm[i][j].abs() * de[j]).sum::<f64>().powi(2))
            .sum::<f64>()
            .sqrt();
        for f in 0..F {
            if (0..N).any(|i| !active.contains(&i) && sx[f][i] != 0.0) {
                return None;
            }
            for m in 0..M {
                g[m][f] = su[f][m] - (0..N).map(|i| sx[f][i] * k[m][i]).sum::<f64>();
            }
            let mut y = vec![0.0; n];
            for i in 0..n {
                let acc: f64 = (0..i).map(|m| rm[m][i] * y[m]).sum();
                y[i] = (sx[f][active[i]] - acc) / rm[i][i];
            }
            reach[f] = y.iter().map(|v| v * v).sum::<f64>().sqrt() * (1.0 + 1e-6);
            let gsize: f64 = (0..M).map(|m| g[m][f].abs() * du[m]).sum();
            let ssize: f64 = (0..N).map(|i| sx[f][i].abs() * dx[i]).sum::<f64>()
                + (0..M).map(|m| su[f][m].abs() * du[m]).sum::<f64>();
            margin[f] = 1e-12 * (gsize + ssize) + reach[f] * rde;
        }
        let all_finite = reach.iter().chain(&margin).all(|v| v.is_finite())
            && g.iter()
                .flatten()
                .chain(k.iter().flatten())
                .all(|v| v.is_finite());
        all_finite.then(|| Settled {
            k,
            r,
            g,
            w: *w,
            reach,
            margin,
            wabs: w.map(f64::abs),
        })
    }
}

impl<const N: usize, const M: usize, const F: usize> Settled<N, M, F> {
    /// Whether no function can reach zero from state xi under the inputs u held for ever; z
    /// the caller's size of xi and u (max |xi_j| / D_j, |u_j| / D_u_j). False for a NaN.
    #[inline]
    pub fn holds(&self, xi: &[f64; N], u: &[f64; M], z: f64) -> bool {
        let mut e = *xi;
        axpy(&mut e, &self.k, u);
        let re = product(&self.r, &e);
        let dist = re.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut g = self.w;
        axpy(&mut g, &self.g, u);
        let mut holds = true;
        for f in 0..F {
            // Also false for a NaN (or an infinite distance).
            holds &= g[f] - self.margin[f] * z - 1e-12 * self.wabs[f] > self.reach[f] * dist;
        }
        holds
    }
}

/// Solves the n x n system in the first n columns of `m` for its further columns (Gaussian
/// elimination with partial pivoting); None if singular.
fn solve(m: &mut [Vec<f64>], n: usize) -> Option<Vec<Vec<f64>>> {
    let cols = m[0].len();
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[piv][c] == 0.0 || m[piv][c].is_nan() {
            return None;
        }
        m.swap(c, piv);
        for i in c + 1..n {
            let f = m[i][c] / m[c][c];
            if f != 0.0 {
                for j in c..cols {
                    m[i][j] -= f * m[c][j];
                }
            }
        }
    }
    let mut x = vec![vec![0.0; cols - n]; n];
    for i in (0..n).rev() {
        for j in n..cols {
            let acc: f64 = (i + 1..n).map(|k| m[i][k] * x[k][j - n]).sum();
            x[i][j - n] = (m[i][j] - acc) / m[i][i];
        }
    }
    x.iter().flatten().all(|v| v.is_finite()).then_some(x)
}

/// The upper-triangular R with R^T R = p; None unless p is (numerically) positive definite.
fn cholesky(p: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = p.len();
    let mut r = vec![vec![0.0; n]; n];
    for i in 0..n {
        let d = p[i][i] - (0..i).map(|k| r[k][i] * r[k][i]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        r[i][i] = d.sqrt();
        for j in i + 1..n {
            r[i][j] = (p[i][j] - (0..i).map(|k| r[k][i] * r[k][j]).sum::<f64>()) / r[i][i];
        }
    }
    Some(r)
}
