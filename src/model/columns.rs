//! Matrix-vector products over matrices stored by columns in fixed-size arrays, one axpy per
//! column: with an even column length the compiler makes them packed SSE2 arithmetic. The
//! per-step arithmetic of the model (the discrete update, the outputs) is these.
//!
//! The loops use explicit indices: their zipped-iterator form compiles to about twice the
//! instructions.

/// acc += M v, M given by its C columns of R rows.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn axpy<const R: usize, const C: usize>(
    acc: &mut [f64; R],
    m: &[[f64; R]; C],
    v: &[f64; C],
) {
    for j in 0..C {
        for i in 0..R {
            acc[i] += m[j][i] * v[j];
        }
    }
}

/// M v, started from the first column (not from zeros, which would cost an addition a row).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn product<const R: usize, const C: usize>(m: &[[f64; R]; C], v: &[f64; C]) -> [f64; R] {
    let mut acc: [f64; R] = std::array::from_fn(|i| m[0][i] * v[0]);
    for j in 1..C {
        for i in 0..R {
            acc[i] += m[j][i] * v[j];
        }
    }
    acc
}
