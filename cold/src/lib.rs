//! The rover model's cold code, compiled for size: the workspace profile builds this crate at
//! `opt-level = "s"` while the model's step stays at 3. The level reaches the library through
//! fat LTO as the functions' `optsize` attribute, so code placed here stays compact in the FMU.
//!
//! The modules are the model's own files (`src/num.rs`, `src/model/params.rs`,
//! `src/model/system.rs`), compiled here and re-exported by `mars_rover` at their usual paths:
//! the parameters and their validation, the assembly of the linear system, the numbers of
//! messages. What a step runs of them (the outputs, the state shifts, accessors) is marked
//! `#[inline]` and so compiled into the step's code at opt-level 3.
//!
//! Only code that runs once per parameter set belongs here. The matrix exponential does not:
//! the unilateral contact law computes new ones when a wheel lands or lifts off, and built for
//! size it costs 2.7 times the instructions.

use nalgebra::{Complex, SMatrix, SVector};

// system.rs uses its axpy (the step's product is the model's own copy).
#[allow(dead_code)]
#[path = "../../src/model/columns.rs"]
mod columns;
#[path = "../../src/num.rs"]
pub mod num;
#[path = "../../src/model/params.rs"]
pub mod params;
pub mod quiet;
pub mod settle;
#[path = "../../src/model/system.rs"]
pub mod system;

/// The eigenvalues of a 7 x 7 matrix from its real Schur form (nalgebra's `Schur`, tolerance
/// `eps`); None if the iteration has not converged after `max_iter` sweeps.
// Out of line: the Schur iteration is to be compiled here, for size, not inlined into the model.
#[inline(never)]
pub fn eigenvalues7(
    a: &SMatrix<f64, 7, 7>,
    eps: f64,
    max_iter: usize,
) -> Option<SVector<Complex<f64>, 7>> {
    nalgebra::linalg::Schur::try_new(*a, eps, max_iter).map(|s| s.complex_eigenvalues())
}
