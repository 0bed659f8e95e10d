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

use super::columns::{axpy, product};
use super::system::{MatX, MatXU};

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

impl Settled<7, 7, 6> {
    /// The bound of functions w + s . [xi, u, u'] (rows of s; the slopes' columns unused) of
    /// the motion xi' = A xi + B u, with the scales dz of xi and u (the caller's z); None where A
    /// has no Lyapunov function that can be verified (not stable, or too close to undamped for
    /// the rounding of its equation).
    pub fn new(
        am: &MatX,
        bm: &MatXU,
        s: &[[f64; 21]; 6],
        w: &[f64; 6],
        dz: &[f64; 21],
    ) -> Option<Self> {
        const N: usize = 7;
        const M: usize = 7;
        const F: usize = 6;
        let a: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| am[(i, j)]));
        let b: [[f64; M]; N] = std::array::from_fn(|i| std::array::from_fn(|j| bm[(i, j)]));
        let sx: [[f64; N]; F] = std::array::from_fn(|f| std::array::from_fn(|j| s[f][j]));
        let su: [[f64; M]; F] = std::array::from_fn(|f| std::array::from_fn(|j| s[f][N + j]));
        let (dx, du) = (&dz[..N], &dz[N..N + M]);
        // The active states (act[..n]); an inactive one is constant: its row of B must be zero
        // and no function may read it.
        let mut act = [0usize; N];
        let mut n = 0;
        for i in 0..N {
            let mut used = false;
            for j in 0..N {
                used |= a[i][j] != 0.0 || a[j][i] != 0.0;
            }
            if used {
                act[n] = i;
                n += 1;
            } else {
                for j in 0..M {
                    if b[i][j] != 0.0 {
                        return None;
                    }
                }
                for row in &sx {
                    if row[i] != 0.0 {
                        return None;
                    }
                }
            }
        }
        // K = A^-1 B on the active states.
        let mut m = [[0.0; LU]; LN];
        for ii in 0..n {
            for jj in 0..n {
                m[ii][jj] = a[act[ii]][act[jj]];
            }
            for j in 0..M {
                m[ii][n + j] = b[act[ii]][j];
            }
        }
        solve(&mut m, n, n + M)?;
        let mut k = [[0.0; N]; M];
        for ii in 0..n {
            for j in 0..M {
                k[j][act[ii]] = m[ii][n + j];
            }
        }
        // The Lyapunov equation A^T P + P A = -Q over the upper triangle of P, Q = diag(1/D^2):
        // (A^T P + P A)_ij = sum_m A_mi P_mj + P_im A_mj.
        let idx = |i: usize, j: usize| {
            let (i, j) = if i <= j { (i, j) } else { (j, i) };
            i * n - i * (i + 1) / 2 + j
        };
        let nu = n * (n + 1) / 2;
        let mut q = [0.0; N];
        for ii in 0..n {
            q[ii] = 1.0 / (dx[act[ii]] * dx[act[ii]]);
        }
        let mut eq = [[0.0; LU]; LN];
        for i in 0..n {
            for j in i..n {
                let row = &mut eq[idx(i, j)];
                for mm in 0..n {
                    row[idx(mm, j)] += a[act[mm]][act[i]];
                    row[idx(i, mm)] += a[act[mm]][act[j]];
                }
                row[nu] = if i == j { -q[i] } else { 0.0 };
            }
        }
        solve(&mut eq, nu, nu + 1)?;
        let mut p = [[0.0; N]; N];
        for i in 0..n {
            for j in 0..n {
                p[i][j] = eq[idx(i, j)][nu];
            }
        }
        let rm = cholesky(&p, n)?;
        // Verified as computed: -(A^T P + P A) - Q / 2 must be positive definite.
        let mut d = [[0.0; N]; N];
        for i in 0..n {
            for j in 0..n {
                let mut lie = 0.0;
                for mm in 0..n {
                    lie += a[act[mm]][act[i]] * p[mm][j] + p[i][mm] * a[act[mm]][act[j]];
                }
                d[i][j] = -lie - if i == j { 0.5 * q[i] } else { 0.0 };
            }
        }
        cholesky(&d, n)?;
        let mut r = [[0.0; N]; N];
        for ii in 0..n {
            for jj in ii..n {
                r[act[jj]][act[ii]] = rm[ii][jj];
            }
        }
        // The rounding of e = xi + K u: at most 1e-13 (D_j + sum |K_jm| D_u_m) of z per
        // component; |R de| bounds what it can add to |R e|.
        let mut de = [0.0; N];
        for ii in 0..n {
            let mut v = dx[act[ii]];
            for j in 0..M {
                v += k[j][act[ii]].abs() * du[j];
            }
            de[ii] = 1e-13 * v;
        }
        let mut rde = 0.0;
        for i in 0..n {
            let mut v = 0.0;
            for j in i..n {
                v += rm[i][j].abs() * de[j];
            }
            rde += v * v;
        }
        let rde = rde.sqrt();
        // G = su - sx K, and the reach |R^-T s| (R^T y = s, forward) of each function.
        let mut g = [[0.0; F]; M];
        let mut reach = [0.0; F];
        let mut margin = [0.0; F];
        for f in 0..F {
            let mut size = 0.0;
            for j in 0..M {
                let mut v = su[f][j];
                for i in 0..N {
                    v -= sx[f][i] * k[j][i];
                }
                g[j][f] = v;
                size += (v.abs() + su[f][j].abs()) * du[j];
            }
            for i in 0..N {
                size += sx[f][i].abs() * dx[i];
            }
            let mut y = [0.0; N];
            let mut len = 0.0;
            for i in 0..n {
                let mut acc = sx[f][act[i]];
                for mm in 0..i {
                    acc -= rm[mm][i] * y[mm];
                }
                y[i] = acc / rm[i][i];
                len += y[i] * y[i];
            }
            reach[f] = len.sqrt() * (1.0 + 1e-6);
            margin[f] = 1e-12 * size + reach[f] * rde;
            if !(reach[f].is_finite() && margin[f].is_finite()) {
                return None;
            }
        }
        Some(Settled {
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
        let mut dist = 0.0;
        for v in re {
            dist += v * v;
        }
        let dist = dist.sqrt();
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

// The work arrays: the Lyapunov equation's 28 unknowns (7 states) and its right-hand side.
const LN: usize = 28;
const LU: usize = 29;

/// Solves the n x n system in the first n columns of `m` for its columns n..cols (Gaussian
/// elimination with partial pivoting), leaving the solution there; None if singular or not
/// finite.
fn solve(m: &mut [[f64; LU]; LN], n: usize, cols: usize) -> Option<()> {
    for c in 0..n {
        let mut piv = c;
        for i in c + 1..n {
            if m[i][c].abs() > m[piv][c].abs() {
                piv = i;
            }
        }
        if m[piv][c] == 0.0 || m[piv][c].is_nan() {
            return None;
        }
        m.swap(c, piv);
        for i in c + 1..n {
            let f = m[i][c] / m[c][c];
            for j in c..cols {
                m[i][j] -= f * m[c][j];
            }
        }
    }
    for i in (0..n).rev() {
        for j in n..cols {
            let mut v = m[i][j];
            for kk in i + 1..n {
                v -= m[i][kk] * m[kk][j];
            }
            v /= m[i][i];
            if !v.is_finite() {
                return None;
            }
            m[i][j] = v;
        }
    }
    Some(())
}

/// The upper-triangular R with R^T R = p (its leading n x n block); None unless p is
/// (numerically) positive definite.
fn cholesky(p: &[[f64; 7]; 7], n: usize) -> Option<[[f64; 7]; 7]> {
    let mut r = [[0.0; 7]; 7];
    for i in 0..n {
        let mut d = p[i][i];
        for kk in 0..i {
            d -= r[kk][i] * r[kk][i];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        r[i][i] = d.sqrt();
        for j in i + 1..n {
            let mut v = p[i][j];
            for kk in 0..i {
                v -= r[kk][i] * r[kk][j];
            }
            r[i][j] = v / r[i][i];
        }
    }
    Some(r)
}
