//! Modal data of the linear system: natural frequency and damping ratio of each vibration mode.

use super::system::System;
use nalgebra::{Complex, SMatrix, SVector};

/// The three vibration modes, ascending in frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modal {
    /// Undamped natural frequencies |lambda| / (2 pi), Hz.
    pub f: [f64; 3],
    /// Damping ratios -Re(lambda) / |lambda|.
    pub zeta: [f64; 3],
}

impl Modal {
    /// From the complex eigenvalue pairs of the state matrix, as damp() reports them. Real
    /// eigenvalues (the compliant mount's pole, the pinned model's unused pin state, overdamped
    /// motion) are no vibration mode; a mode without a complex pair is reported as f = 0, zeta = 1.
    /// The eigenvalue iteration is bounded: for parameters many orders of magnitude off (a
    /// mass of 1e-300 kg) it may not converge, and then no mode is reported rather than the
    /// call never returning.
    pub fn new(sys: &System) -> Self {
        let eig = eigenvalues7(&sys.a, f64::EPSILON, 10_000);
        let mut modes: Vec<(f64, f64)> = eig
            .iter()
            .flat_map(|e| e.iter())
            .filter(|l| l.im > 0.0)
            .map(|l| {
                let mag = l.norm();
                (mag / (2.0 * std::f64::consts::PI), -l.re / mag)
            })
            .collect();
        // Ascending in frequency: an insertion sort, stable as sort_by is, for the three modes
        // at most (a general sort would add 7 KB of code to the library).
        for i in 1..modes.len() {
            let mut j = i;
            while j > 0 && modes[j - 1].0.total_cmp(&modes[j].0).is_gt() {
                modes.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut m = Modal {
            f: [0.0; 3],
            zeta: [1.0; 3],
        };
        let missing = 3usize.saturating_sub(modes.len());
        for (i, (f, z)) in modes.into_iter().take(3).enumerate() {
            m.f[i + missing] = f;
            m.zeta[i + missing] = z;
        }
        m
    }
}

/// The eigenvalues of a 7 x 7 matrix from its real Schur form (nalgebra's `Schur`, tolerance
/// `eps`); None if the iteration has not converged after `max_iter` sweeps.
// Out of line: the Schur iteration is to be compiled here, for size, not inlined into the model.
#[inline(never)]
fn eigenvalues7(
    a: &SMatrix<f64, 7, 7>,
    eps: f64,
    max_iter: usize,
) -> Option<SVector<Complex<f64>, 7>> {
    nalgebra::linalg::Schur::try_new(*a, eps, max_iter).map(|s| s.complex_eigenvalues())
}
