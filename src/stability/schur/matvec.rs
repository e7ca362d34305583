//! The product `y = A x` of a column-major matrix and a vector: the memory-bound step that takes
//! most of the Hessenberg reduction's time (one product with the trailing matrix per column,
//! `n³/3` matrix entries streamed in all).
//!
//! On x86-64 with AVX-512 the product runs eight columns at a time, each eight-row slice of `y`
//! taking eight fused multiply-adds from eight column streams, and every column stream is
//! prefetched [`PREFETCH`] entries ahead. Measured on this project's machine at n = 4000
//! (one thread, the matrix resident in the last-level cache), that streams 22 GB/s against
//! 12–13 GB/s for faer's product and 14 GB/s for OpenBLAS's `dgemv`; at n = 2000–3000 all three
//! stream 23–28 GB/s. Elsewhere the product is faer's.

use faer::linalg::matmul::matmul;
use faer::reborrow::ReborrowMut;
use faer::{Accum, ColMut, ColRef, MatRef, Par};

/// Prefetch distance along each column, in entries (1 KiB): the best of 0, 64, 128 and 256 at
/// n = 4000 on this project's machine.
#[cfg(target_arch = "x86_64")]
const PREFETCH: usize = 128;

/// `y ← A x` for `a` with unit row stride, `x` of length `a.ncols()` and `y` of length
/// `a.nrows()`. The sum over columns is taken in column order within each group of eight and
/// group by group, so the result agrees with any other ordering to `O(ε n ‖A‖ ‖x‖)`.
pub(super) fn matrix_vector(a: MatRef<'_, f64>, x: ColRef<'_, f64>, mut y: ColMut<'_, f64>) {
    assert_eq!((a.nrows(), a.ncols()), (y.nrows(), x.nrows()));
    #[cfg(target_arch = "x86_64")]
    if let (Some(a), Some(x), Some(y)) = (
        a.try_as_col_major(),
        x.try_as_col_major(),
        y.rb_mut().try_as_col_major_mut(),
    ) && std::arch::is_x86_feature_detected!("avx512f")
    {
        let columns: Vec<&[f64]> = (0..a.ncols()).map(|j| a.col(j).as_slice()).collect();
        // SAFETY: AVX-512F was detected at run time just above.
        unsafe { avx512::matrix_vector(&columns, x.as_slice(), y.as_slice_mut()) };
        return;
    }
    matmul(y.as_mat_mut(), Accum::Replace, a, x.as_mat(), 1.0, Par::Seq);
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::PREFETCH;
    use std::arch::x86_64::{
        __m512d, _MM_HINT_T0, _mm_prefetch, _mm512_fmadd_pd, _mm512_loadu_pd, _mm512_set1_pd,
        _mm512_storeu_pd,
    };

    /// Columns per pass over `y`.
    const GROUP: usize = 8;
    /// Entries per AVX-512 register.
    const LANES: usize = 8;

    /// `y ← Σ_j columns[j] x[j]`, every column of length `y.len()`.
    #[target_feature(enable = "avx512f")]
    pub(super) fn matrix_vector(columns: &[&[f64]], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        let mut groups = columns.chunks_exact(GROUP);
        let mut j = 0;
        for group in groups.by_ref() {
            let group: &[&[f64]; GROUP] = group.try_into().expect("chunks_exact gives GROUP");
            add_columns(group, &x[j..j + GROUP], y);
            j += GROUP;
        }
        for (column, &xj) in groups.remainder().iter().zip(&x[j..]) {
            add_columns(&[*column], &[xj], y);
        }
    }

    /// `y ← y + Σ_k columns[k] x[k]` for `K` columns, `LANES` rows at a time, each column
    /// stream prefetched `PREFETCH` entries ahead. The rows before the first column's first
    /// 64-byte boundary are done one by one, so that its vector loads (and those of every
    /// column, when the leading dimension is a multiple of eight) do not straddle cache lines.
    #[target_feature(enable = "avx512f")]
    fn add_columns<const K: usize>(columns: &[&[f64]; K], x: &[f64], y: &mut [f64]) {
        let m = y.len();
        let head = columns[0].as_ptr().align_offset(64).min(m);
        let body = head..head + (m - head) / LANES * LANES;
        let xs: [__m512d; K] = std::array::from_fn(|k| _mm512_set1_pd(x[k]));
        for i in body.clone().step_by(LANES) {
            // SAFETY: every column has length m and i + LANES ≤ body.end ≤ m, so each
            // unaligned load and the store cover entries inside the slices; a prefetch never
            // faults, and its address is formed with wrapping arithmetic.
            unsafe {
                let mut acc = _mm512_loadu_pd(y.as_ptr().add(i));
                for k in 0..K {
                    let column = columns[k].as_ptr();
                    _mm_prefetch::<_MM_HINT_T0>(column.wrapping_add(i + PREFETCH).cast());
                    acc = _mm512_fmadd_pd(_mm512_loadu_pd(column.add(i)), xs[k], acc);
                }
                _mm512_storeu_pd(y.as_mut_ptr().add(i), acc);
            }
        }
        for row in (0..head).chain(body.end..m) {
            y[row] = (0..K).fold(y[row], |s, k| columns[k][row].mul_add(x[k], s));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Col, Mat};

    /// Every shape class of the kernel (fewer than eight rows or columns, remainders of both,
    /// a strided submatrix) against faer's product, to `4 n ε Σ_j |a_ij x_j|` per entry: each
    /// order of summation errs by at most `(n − 1) ε Σ_j |a_ij x_j|` (Higham, Accuracy and
    /// Stability of Numerical Algorithms, 2nd ed., §3.1), so two orders differ by at most twice
    /// that, and the bound leaves a further factor 2.
    #[test]
    fn the_product_agrees_with_faer_for_every_remainder() {
        let mut state = 7u64;
        let big = Mat::from_fn(70, 70, |_, _| crate::random::uniform(&mut state) - 0.5);
        for (m, n) in [
            (1, 1),
            (7, 3),
            (8, 8),
            (9, 17),
            (64, 64),
            (61, 59),
            (70, 70),
        ] {
            let a = big.as_ref().submatrix(70 - m, 70 - n, m, n);
            let x = Col::from_fn(n, |_| crate::random::uniform(&mut state) - 0.5);
            let mut ours = Col::<f64>::from_fn(m, |_| f64::NAN);
            matrix_vector(a, x.as_ref(), ours.as_mut());
            let mut theirs = Col::<f64>::zeros(m);
            matmul(
                theirs.as_mut().as_mat_mut(),
                Accum::Replace,
                a,
                x.as_mat(),
                1.0,
                Par::Seq,
            );
            for i in 0..m {
                let scale: f64 = (0..n).map(|j| (a[(i, j)] * x[j]).abs()).sum();
                let tolerance = 4.0 * n as f64 * f64::EPSILON * scale;
                assert!(
                    (ours[i] - theirs[i]).abs() <= tolerance,
                    "{m}×{n}, row {i}: {} vs {}",
                    ours[i],
                    theirs[i]
                );
            }
        }
    }
}
