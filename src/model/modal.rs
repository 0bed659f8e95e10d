//! Modal data of the linear system: natural frequency and damping ratio of each vibration mode.

use super::system::System;
use nalgebra::linalg::Schur;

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
        let eig = Schur::try_new(sys.a, f64::EPSILON, 10_000).map(|s| s.complex_eigenvalues());
        let mut modes: Vec<(f64, f64)> = eig
            .iter()
            .flat_map(|e| e.iter())
            .filter(|l| l.im > 0.0)
            .map(|l| {
                let mag = l.norm();
                (mag / (2.0 * std::f64::consts::PI), -l.re / mag)
            })
            .collect();
        modes.sort_by(|a, b| a.0.total_cmp(&b.0));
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
