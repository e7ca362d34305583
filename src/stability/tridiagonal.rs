//! Eigenvalues of a dense real symmetric matrix: the toolkit's faster path next to faer's
//! `self_adjoint_eigenvalues` (which `sphstab bench eigen` times both of).
//!
//! faer 0.24 reduces to tridiagonal form one column at a time with a fused rank-2-update and
//! matrix-vector product, which reads *and writes* the trailing triangle for every column, and
//! then runs an implicit QR with square roots on the tridiagonal. Two things are done here
//! instead, both as LAPACK does them (Anderson et al., LAPACK Users' Guide, 3rd ed., 1999):
//!
//! 1. **Blocked Householder tridiagonalisation** (`dsytrd`/`dlatrd`; Golub & Van Loan,
//!    *Matrix Computations*, 4th ed., §8.3.1 and §5.1.7): within a panel of [`PANEL`] columns
//!    the trailing matrix is only *read* by a symmetric matrix-vector product
//!    `w = τ (A − V Wᵀ − W Vᵀ) v`, `w ← w − ½ τ (wᵀv) v`, and the panel is applied once,
//!    `A ← A − V Wᵀ − W Vᵀ`, by faer's triangular matrix product (compute-bound). This halves
//!    the memory traffic of the memory-bound half of the work.
//! 2. **Root-free QL/QR** on the tridiagonal (Pal, Walker & Kahan; LAPACK `dsterf`), which
//!    works on the squares of the off-diagonal and takes no square root per rotation.
//!
//! [`Tridiagonal`] keeps the reduction's Householder reflectors, so that eigenvectors of the
//! tridiagonal ([`super::inverse_iteration`]) can be carried back to the matrix's.
//!
//! The reduction is orthogonal, so the eigenvalues are backward stable (errors of a few
//! ε‖A‖, checked against faer, closed forms and scipy in the tests).

use faer::linalg::evd::EvdError;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, MatRef, Par};

/// Columns per panel of the blocked reduction (LAPACK's `ilaenv` block size for `dsytrd`).
pub const PANEL: usize = 32;

/// Iterations allowed per eigenvalue in the QL/QR phase (LAPACK's `MAXIT`).
const MAX_ITERATIONS: usize = 30;

/// Eigenvalues of the symmetric `a` (only its lower triangle is read), ascending. `par` is the
/// parallelism of the panel updates. Non-finite entries, or a QL/QR that fails to converge in
/// 30 n iterations, give `EvdError::NoConvergence`.
pub fn symmetric_eigenvalues(a: MatRef<'_, f64>, par: Par) -> Result<Vec<f64>, EvdError> {
    let mut t = Tridiagonal::reduce(a, par)?;
    tridiagonal_eigenvalues(&mut t.d, &mut t.e)?;
    Ok(t.d)
}

/// The tridiagonal `T = Qᵀ A Q` of a symmetric `A` and the Householder reflectors whose product
/// is `Q = H₀ H₁ ⋯ H_{n−2}`, `H_c = I − τ_c v_c v_cᵀ` acting on rows `c+1..n`.
#[derive(Clone, Debug)]
pub struct Tridiagonal {
    /// Diagonal of `T`.
    pub d: Vec<f64>,
    /// Off-diagonal of `T`: `e[i]` couples rows `i` and `i + 1`.
    pub e: Vec<f64>,
    /// Column-major `n × n`: column `c` holds `v_c` in rows `c+1..n` (first entry 1).
    reflectors: Vec<f64>,
    /// `τ_c`.
    tau: Vec<f64>,
}

impl Tridiagonal {
    /// Reduces the symmetric `a` (lower triangle read) by the blocked Householder reduction;
    /// non-finite entries give `EvdError::NoConvergence`.
    pub fn reduce(a: MatRef<'_, f64>, par: Par) -> Result<Self, EvdError> {
        assert_eq!(a.nrows(), a.ncols(), "a symmetric matrix is square");
        let n = a.nrows();
        if (0..n).any(|j| (j..n).any(|i| !a[(i, j)].is_finite())) {
            return Err(EvdError::NoConvergence);
        }
        Ok(reduce(a, par))
    }

    /// Matrix order.
    pub fn order(&self) -> usize {
        self.d.len()
    }

    /// `x ← Q x`: an eigenvector of `T` becomes the matching eigenvector of `A` (the reflectors
    /// applied last to first, `2n²` flops).
    pub fn back_transform(&self, x: &mut [f64]) {
        let n = self.order();
        assert_eq!(x.len(), n);
        for c in (0..n.saturating_sub(1)).rev() {
            let v = &self.reflectors[c * n + c + 1..(c + 1) * n];
            let tail = &mut x[c + 1..];
            let s = self.tau[c] * v.iter().zip(tail.iter()).map(|(a, b)| a * b).sum::<f64>();
            tail.iter_mut().zip(v).for_each(|(x, v)| *x -= s * v);
        }
    }
}

/// The blocked reduction behind [`Tridiagonal::reduce`] (input already checked finite).
fn reduce(a: MatRef<'_, f64>, par: Par) -> Tridiagonal {
    let n = a.nrows();
    let mut d = vec![0.0; n];
    let mut e = vec![0.0; n.saturating_sub(1)];
    let mut tau = vec![0.0; n.saturating_sub(1)];
    if n == 0 {
        return Tridiagonal {
            d,
            e,
            reflectors: Vec::new(),
            tau,
        };
    }
    // Column-major copy of the lower triangle; entry (i, j) at i + j n.
    let mut w = vec![0.0; n * n];
    for j in 0..n {
        for i in j..n {
            w[i + j * n] = a[(i, j)];
        }
    }
    let mut panel_w = vec![0.0; n * PANEL];
    let mut y = vec![0.0; n];
    let mut t = vec![0.0; 2 * PANEL];
    let mut k = 0;
    while k + 1 < n {
        let nb = PANEL.min(n - 1 - k);
        reduce_panel(
            &mut w,
            n,
            k,
            nb,
            &mut panel_w,
            &mut y,
            &mut t,
            Output {
                d: &mut d,
                e: &mut e,
                tau: &mut tau,
            },
        );
        let rest = k + nb;
        if rest < n {
            // A(rest.., rest..) −= V Wᵀ + W Vᵀ on the lower triangle, V the panel's
            // Householder vectors (columns k..rest of w) and W the panel's w vectors.
            let m = n - rest;
            let ld = n;
            let (left, right) = w.split_at_mut(rest * n);
            let v = MatRef::from_column_major_slice_with_stride(&left[k * n + rest..], m, nb, ld);
            let pw = MatRef::from_column_major_slice_with_stride(&panel_w[nb..], m, nb, n);
            let dst = MatMut::from_column_major_slice_with_stride_mut(&mut right[rest..], m, m, ld);
            syr2k_lower(dst, v, pw, par);
        }
        k = rest;
    }
    d[n - 1] = w[(n - 1) * (n + 1)];
    Tridiagonal {
        d,
        e,
        reflectors: w,
        tau,
    }
}

/// Where a panel writes the tridiagonal and the reflectors' τ.
struct Output<'a> {
    d: &'a mut [f64],
    e: &'a mut [f64],
    tau: &'a mut [f64],
}

/// `dst ← dst − V Wᵀ − W Vᵀ` on the lower triangle of `dst`.
fn syr2k_lower(mut dst: MatMut<'_, f64>, v: MatRef<'_, f64>, pw: MatRef<'_, f64>, par: Par) {
    for (l, r) in [(v, pw), (pw, v)] {
        triangular::matmul(
            dst.rb_mut(),
            BlockStructure::TriangularLower,
            Accum::Add,
            l,
            BlockStructure::Rectangular,
            r.transpose(),
            BlockStructure::Rectangular,
            -1.0,
            par,
        );
    }
}

/// One panel of `dlatrd` (lower): columns `k..k+nb` of the order-`n` matrix `w` are reduced,
/// their Householder vectors `v` left in place below the subdiagonal (unit first entry stored
/// explicitly), and the matching `w` vectors written to `pw` (rows offset by `k`, leading
/// dimension `n`), so that the trailing matrix is `A − V Wᵀ − W Vᵀ`.
#[allow(clippy::too_many_arguments)]
fn reduce_panel(
    w: &mut [f64],
    n: usize,
    k: usize,
    nb: usize,
    pw: &mut [f64],
    y: &mut [f64],
    t: &mut [f64],
    out: Output<'_>,
) {
    let Output { d, e, tau: taus } = out;
    for i in 0..nb {
        let c = k + i;
        let (left, right) = w.split_at_mut(c * n);
        let (col, trailing) = right.split_at_mut(n);
        if i > 0 {
            // A(c.., c) −= V(c.., ..i) W(c, ..i)ᵀ + W(c.., ..i) V(c, ..i)ᵀ.
            let m = n - c;
            let v = MatRef::from_column_major_slice_with_stride(&left[k * n + c..], m, i, n);
            let wv = MatRef::from_column_major_slice_with_stride(&pw[c - k..], m, i, n);
            let mut dst = MatMut::from_column_major_slice_with_stride_mut(&mut col[c..], m, 1, n);
            matmul(
                dst.rb_mut(),
                Accum::Add,
                v,
                wv.row(0).transpose().as_mat(),
                -1.0,
                Par::Seq,
            );
            matmul(
                dst.rb_mut(),
                Accum::Add,
                wv,
                v.row(0).transpose().as_mat(),
                -1.0,
                Par::Seq,
            );
        }
        d[c] = col[c];
        // Householder reflector H = I − τ v vᵀ with H x = β e₁ for x = A(c+1.., c) (dlarfg).
        let alpha = col[c + 1];
        let xnorm = norm2(&col[c + 2..]);
        let tau = if xnorm == 0.0 {
            e[c] = alpha;
            0.0
        } else {
            let beta = -alpha.hypot(xnorm).copysign(alpha);
            let scale = 1.0 / (alpha - beta);
            col[c + 2..].iter_mut().for_each(|x| *x *= scale);
            e[c] = beta;
            (beta - alpha) / beta
        };
        taus[c] = tau;
        col[c + 1] = 1.0;
        let m = n - c - 1;
        let v = &col[c + 1..];
        // y = A(c+1.., c+1..) v from the trailing triangle (not yet updated by this panel).
        let y = &mut y[..m];
        y.fill(0.0);
        symv_lower(&trailing[c + 1..], n, m, v, y);
        if i > 0 {
            // y −= V (Wᵀ v) + W (Vᵀ v), over the panel's earlier columns.
            let vp = MatRef::from_column_major_slice_with_stride(&left[k * n + c + 1..], m, i, n);
            let wp = MatRef::from_column_major_slice_with_stride(&pw[c + 1 - k..], m, i, n);
            let vcol = MatRef::from_column_major_slice_with_stride(v, m, 1, m);
            let (tw, tv) = t.split_at_mut(PANEL);
            let mut tw = MatMut::from_column_major_slice_with_stride_mut(&mut tw[..i], i, 1, i);
            let mut tv = MatMut::from_column_major_slice_with_stride_mut(&mut tv[..i], i, 1, i);
            matmul(
                tw.rb_mut(),
                Accum::Replace,
                wp.transpose(),
                vcol,
                1.0,
                Par::Seq,
            );
            matmul(
                tv.rb_mut(),
                Accum::Replace,
                vp.transpose(),
                vcol,
                1.0,
                Par::Seq,
            );
            let mut ym = MatMut::from_column_major_slice_with_stride_mut(y, m, 1, m);
            matmul(ym.rb_mut(), Accum::Add, vp, tw.rb(), -1.0, Par::Seq);
            matmul(ym.rb_mut(), Accum::Add, wp, tv.rb(), -1.0, Par::Seq);
        }
        // w = τ y − ½ τ² (yᵀ v) v.
        let out = &mut pw[i * n + c + 1 - k..i * n + n - k];
        let yv: f64 = y.iter().zip(v).map(|(a, b)| a * b).sum();
        let shift = -0.5 * tau * tau * yv;
        for ((o, yi), vi) in out.iter_mut().zip(y.iter()).zip(v) {
            *o = tau * yi + shift * vi;
        }
    }
}

/// ‖x‖₂ scaled against overflow and underflow (as `dnrm2`).
fn norm2(x: &[f64]) -> f64 {
    let big = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    let s: f64 = x.iter().map(|v| (v / big) * (v / big)).sum();
    big * s.sqrt()
}

/// `y += A v` for the symmetric order-`m` matrix whose lower triangle starts at `a[0]`
/// (column-major, leading dimension `ld`). Columns are taken four at a time: one pass over the
/// rows below their diagonal block does the four axpys into `y` and the four dot products with
/// `v`, so the triangle is read once, `y` is loaded and stored once per four columns, and four
/// streams of `a` are in flight. The row loop is runtime-dispatched to AVX-512 or AVX2 with FMA
/// where the CPU has them.
fn symv_lower(a: &[f64], ld: usize, m: usize, v: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (and so FMA), checked just above.
            return unsafe { symv_avx512(a, ld, m, v, y) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { symv_avx2(a, ld, m, v, y) };
        }
    }
    symv_columns::<SCALAR>(a, ld, m, v, y);
}

/// Columns per pass of [`symv_lower`].
const BLOCK: usize = 4;
const PREFETCH: usize = 64;

/// Row-loop kinds of [`symv_columns`].
const SCALAR: u8 = 0;
const AVX512: u8 = 1;
const AVX2: u8 = 2;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn symv_avx512(a: &[f64], ld: usize, m: usize, v: &[f64], y: &mut [f64]) {
    symv_columns::<AVX512>(a, ld, m, v, y);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn symv_avx2(a: &[f64], ld: usize, m: usize, v: &[f64], y: &mut [f64]) {
    symv_columns::<AVX2>(a, ld, m, v, y);
}

/// The column blocking of [`symv_lower`]; `ISA` picks the row loop (inlined into the
/// target-feature wrappers above, so the intrinsics run only where the CPU has them).
#[inline(always)]
fn symv_columns<const ISA: u8>(a: &[f64], ld: usize, m: usize, v: &[f64], y: &mut [f64]) {
    let mut j0 = 0;
    while j0 + BLOCK <= m {
        // The diagonal block.
        for j in j0..j0 + BLOCK {
            let col = &a[j * ld..];
            y[j] += col[j] * v[j];
            for r in j + 1..j0 + BLOCK {
                y[r] += col[r] * v[j];
                y[j] += col[r] * v[r];
            }
        }
        let r0 = j0 + BLOCK;
        let cols: [&[f64]; BLOCK] =
            std::array::from_fn(|c| &a[(j0 + c) * ld + r0..(j0 + c) * ld + m]);
        let vs: [f64; BLOCK] = std::array::from_fn(|c| v[j0 + c]);
        let (x, ys) = (&v[r0..m], &mut y[r0..m]);
        let dots = match ISA {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: reached only from symv_avx512, whose CPU check passed.
            AVX512 => unsafe { rows_avx512(cols, vs, x, ys) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: reached only from symv_avx2, whose CPU check passed.
            AVX2 => unsafe { rows_avx2(cols, vs, x, ys) },
            _ => rows_scalar(cols, vs, x, ys),
        };
        for (c, dot) in dots.iter().enumerate() {
            y[j0 + c] += dot;
        }
        j0 = r0;
    }
    for j in j0..m {
        let col = &a[j * ld..j * ld + m];
        y[j] += col[j] * v[j];
        let [dot] = rows_scalar([&col[j + 1..]], [v[j]], &v[j + 1..m], &mut y[j + 1..m]);
        y[j] += dot;
    }
}

/// `y += Σ_c v_c cols_c` and the dots `cols_c · x`, without SIMD intrinsics.
fn rows_scalar<const N: usize>(
    cols: [&[f64]; N],
    vs: [f64; N],
    x: &[f64],
    y: &mut [f64],
) -> [f64; N] {
    let mut dots = [0.0; N];
    for (r, (yr, xr)) in y.iter_mut().zip(x).enumerate() {
        for c in 0..N {
            *yr += cols[c][r] * vs[c];
            dots[c] += cols[c][r] * xr;
        }
    }
    dots
}

/// [`rows_scalar`] for four columns with AVX-512: eight rows per step, the scalar loop for the
/// last `len mod 8`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn rows_avx512(cols: [&[f64]; BLOCK], vs: [f64; BLOCK], x: &[f64], y: &mut [f64]) -> [f64; BLOCK] {
    use std::arch::x86_64::*;
    let n = y.len();
    let lanes = n / 8 * 8;
    let s: [__m512d; BLOCK] = std::array::from_fn(|c| _mm512_set1_pd(vs[c]));
    let mut acc = [_mm512_setzero_pd(); BLOCK];
    for r in (0..lanes).step_by(8) {
        // SAFETY: r + 8 ≤ lanes ≤ n, the length of y, x and every column.
        unsafe {
            let xv = _mm512_loadu_pd(x.as_ptr().add(r));
            let mut yv = _mm512_loadu_pd(y.as_ptr().add(r));
            for c in 0..BLOCK {
                _mm_prefetch::<_MM_HINT_T0>(
                    cols[c].as_ptr().wrapping_add(r + PREFETCH) as *const i8
                );
                let ac = _mm512_loadu_pd(cols[c].as_ptr().add(r));
                yv = _mm512_fmadd_pd(ac, s[c], yv);
                acc[c] = _mm512_fmadd_pd(ac, xv, acc[c]);
            }
            _mm512_storeu_pd(y.as_mut_ptr().add(r), yv);
        }
    }
    let tail = rows_scalar(
        cols.map(|col| &col[lanes..]),
        vs,
        &x[lanes..],
        &mut y[lanes..],
    );
    std::array::from_fn(|c| _mm512_reduce_add_pd(acc[c]) + tail[c])
}

/// [`rows_avx512`] with AVX2: four rows per step.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn rows_avx2(cols: [&[f64]; BLOCK], vs: [f64; BLOCK], x: &[f64], y: &mut [f64]) -> [f64; BLOCK] {
    use std::arch::x86_64::*;
    let n = y.len();
    let lanes = n / 4 * 4;
    let s: [__m256d; BLOCK] = std::array::from_fn(|c| _mm256_set1_pd(vs[c]));
    let mut acc = [_mm256_setzero_pd(); BLOCK];
    for r in (0..lanes).step_by(4) {
        // SAFETY: r + 4 ≤ lanes ≤ n, the length of y, x and every column.
        unsafe {
            let xv = _mm256_loadu_pd(x.as_ptr().add(r));
            let mut yv = _mm256_loadu_pd(y.as_ptr().add(r));
            for c in 0..BLOCK {
                let ac = _mm256_loadu_pd(cols[c].as_ptr().add(r));
                yv = _mm256_fmadd_pd(ac, s[c], yv);
                acc[c] = _mm256_fmadd_pd(ac, xv, acc[c]);
            }
            _mm256_storeu_pd(y.as_mut_ptr().add(r), yv);
        }
    }
    let tail = rows_scalar(
        cols.map(|col| &col[lanes..]),
        vs,
        &x[lanes..],
        &mut y[lanes..],
    );
    std::array::from_fn(|c| {
        let mut lane = [0.0; 4];
        // SAFETY: lane holds four f64.
        unsafe { _mm256_storeu_pd(lane.as_mut_ptr(), acc[c]) };
        (lane[0] + lane[2]) + (lane[1] + lane[3]) + tail[c]
    })
}

/// Eigenvalues of the symmetric tridiagonal (`d`, `e`) into `d`, ascending; `e` is destroyed.
///
/// LAPACK `dsterf`: the matrix is split where `|e_i| ≤ ε √|d_i| √|d_{i+1}|`; each block is
/// scaled by a power of two into a safe range, and iterated by the Pal–Walker–Kahan root-free
/// QL (or QR, if the block's last diagonal entry is the smaller in magnitude) with Wilkinson's
/// shift, on the squared off-diagonal; 2 × 2 blocks are solved in closed form (`eig_2x2`).
pub fn tridiagonal_eigenvalues(d: &mut [f64], e: &mut [f64]) -> Result<(), EvdError> {
    let n = d.len();
    assert_eq!(e.len(), n.saturating_sub(1));
    let eps = f64::EPSILON * 0.5;
    let eps2 = eps * eps;
    let max_iterations = MAX_ITERATIONS * n;
    let mut iterations = 0;
    let mut l1 = 0;
    while l1 < n {
        if l1 > 0 {
            e[l1 - 1] = 0.0;
        }
        let mut m = l1;
        while m + 1 < n {
            if e[m].abs() <= d[m].abs().sqrt() * d[m + 1].abs().sqrt() * eps {
                e[m] = 0.0;
                break;
            }
            m += 1;
        }
        let (lsv, lendsv) = (l1, m);
        l1 = m + 1;
        if lendsv == lsv {
            continue;
        }
        let block_d = &mut d[lsv..=lendsv];
        let block_e = &mut e[lsv..lendsv];
        let scale = block_scale(block_d, block_e);
        let Some(scale) = scale else { continue };
        block_d.iter_mut().for_each(|x| *x *= scale);
        block_e
            .iter_mut()
            .for_each(|x| *x = (*x * scale) * (*x * scale));
        let converged = root_free_ql(block_d, block_e, eps2, &mut iterations, max_iterations);
        let inv = 1.0 / scale;
        block_d.iter_mut().for_each(|x| *x *= inv);
        if !converged {
            return Err(EvdError::NoConvergence);
        }
    }
    d.sort_by(f64::total_cmp);
    Ok(())
}

/// A power of two that brings the block's largest entry near 1 (exact, so no rounding), or
/// `None` for a zero block.
fn block_scale(d: &[f64], e: &[f64]) -> Option<f64> {
    let big = d.iter().chain(e).fold(0.0_f64, |m, x| m.max(x.abs()));
    (big > 0.0).then(|| 2.0_f64.powi(-big.log2().round() as i32))
}

/// Root-free QL/QR on one unreduced block (`e` holds squared off-diagonals); false if the
/// iteration budget runs out.
fn root_free_ql(
    d: &mut [f64],
    e2: &mut [f64],
    eps2: f64,
    iterations: &mut usize,
    max_iterations: usize,
) -> bool {
    let last = d.len() as isize - 1;
    let (mut l, lend): (isize, isize) = if d[last as usize].abs() < d[0].abs() {
        (last, 0)
    } else {
        (0, last)
    };
    // Signed indices: the QR sweep counts down past the block's first row.
    let at = |i: isize| i as usize;
    if lend >= l {
        // QL: deflate from the top.
        while l <= lend {
            let mut m = l;
            while m < lend {
                if e2[at(m)].abs() <= eps2 * (d[at(m)] * d[at(m + 1)]).abs() {
                    break;
                }
                m += 1;
            }
            if m < lend {
                e2[at(m)] = 0.0;
            }
            let p = d[at(l)];
            if m == l {
                l += 1;
                continue;
            }
            if m == l + 1 {
                let (rt1, rt2) = eig_2x2(d[at(l)], e2[at(l)].sqrt(), d[at(l + 1)]);
                d[at(l)] = rt1;
                d[at(l + 1)] = rt2;
                e2[at(l)] = 0.0;
                l += 2;
                continue;
            }
            if *iterations == max_iterations {
                return false;
            }
            *iterations += 1;
            let rte = e2[at(l)].sqrt();
            let sigma = wilkinson_shift(p, d[at(l + 1)], rte);
            let (mut c, mut s) = (1.0, 0.0);
            let mut gamma = d[at(m)] - sigma;
            let mut p = gamma * gamma;
            for i in (l..m).rev() {
                let bb = e2[at(i)];
                let r = p + bb;
                if i != m - 1 {
                    e2[at(i + 1)] = s * r;
                }
                let oldc = c;
                // 1/c = r/p is divided out alongside c, off the recurrence's critical path
                // (dsterf's p = γ²/c waits for c: two divisions in series per rotation).
                let inv_c = r / p;
                c = p / r;
                s = bb / r;
                let oldgam = gamma;
                let alpha = d[at(i)];
                gamma = c * (alpha - sigma) - s * oldgam;
                d[at(i + 1)] = oldgam + (alpha - gamma);
                p = if c != 0.0 {
                    gamma * gamma * inv_c
                } else {
                    oldc * bb
                };
            }
            e2[at(l)] = s * p;
            d[at(l)] = sigma + gamma;
        }
    } else {
        // QR: deflate from the bottom.
        while l >= lend {
            let mut m = l;
            while m > lend {
                if e2[at(m - 1)].abs() <= eps2 * (d[at(m)] * d[at(m - 1)]).abs() {
                    break;
                }
                m -= 1;
            }
            if m > lend {
                e2[at(m - 1)] = 0.0;
            }
            let p = d[at(l)];
            if m == l {
                l -= 1;
                continue;
            }
            if m == l - 1 {
                let (rt1, rt2) = eig_2x2(d[at(l)], e2[at(l - 1)].sqrt(), d[at(l - 1)]);
                d[at(l)] = rt1;
                d[at(l - 1)] = rt2;
                e2[at(l - 1)] = 0.0;
                l -= 2;
                continue;
            }
            if *iterations == max_iterations {
                return false;
            }
            *iterations += 1;
            let rte = e2[at(l - 1)].sqrt();
            let sigma = wilkinson_shift(p, d[at(l - 1)], rte);
            let (mut c, mut s) = (1.0, 0.0);
            let mut gamma = d[at(m)] - sigma;
            let mut p = gamma * gamma;
            for i in m..l {
                let bb = e2[at(i)];
                let r = p + bb;
                if i != m {
                    e2[at(i - 1)] = s * r;
                }
                let oldc = c;
                // 1/c = r/p is divided out alongside c, off the recurrence's critical path
                // (dsterf's p = γ²/c waits for c: two divisions in series per rotation).
                let inv_c = r / p;
                c = p / r;
                s = bb / r;
                let oldgam = gamma;
                let alpha = d[at(i + 1)];
                gamma = c * (alpha - sigma) - s * oldgam;
                d[at(i)] = oldgam + (alpha - gamma);
                p = if c != 0.0 {
                    gamma * gamma * inv_c
                } else {
                    oldc * bb
                };
            }
            e2[at(l - 1)] = s * p;
            d[at(l)] = sigma + gamma;
        }
    }
    true
}

/// Wilkinson's shift for the leading 2 × 2 `[[p, rte], [rte, next]]`: its eigenvalue nearer `p`
/// (`dsterf`'s form, `σ = p − rte / (g + sign(g) √(g² + 1))`, `g = (next − p) / 2 rte`).
fn wilkinson_shift(p: f64, next: f64, rte: f64) -> f64 {
    let g = (next - p) / (2.0 * rte);
    let r = g.hypot(1.0);
    p - rte / (g + r.copysign(g))
}

/// Eigenvalues of `[[a, b], [b, c]]`, the larger in magnitude first, without cancellation
/// (LAPACK `dlae2`): the other is `det / rt1`, written as `(acmx / rt1) acmn − (b / rt1) b`.
fn eig_2x2(a: f64, b: f64, c: f64) -> (f64, f64) {
    let sm = a + c;
    let adf = (a - c).abs();
    let ab = (2.0 * b).abs();
    let (acmx, acmn) = if a.abs() > c.abs() { (a, c) } else { (c, a) };
    let rt = if adf > ab {
        adf * (1.0 + (ab / adf).powi(2)).sqrt()
    } else if adf < ab {
        ab * (1.0 + (adf / ab).powi(2)).sqrt()
    } else {
        ab * std::f64::consts::SQRT_2
    };
    if sm == 0.0 {
        return (0.5 * rt, -0.5 * rt);
    }
    let rt1 = 0.5 * (sm + rt.copysign(sm));
    (rt1, (acmx / rt1) * acmn - (b / rt1) * b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row loop the CPU can run gives `y + A v` of a dense product, for orders around
    /// the column block and the SIMD widths. Tolerance: each entry is a sum of m products of
    /// numbers in [−1, 1], so orderings differ by at most m ε.
    #[test]
    fn symv_variants_match_the_dense_product() {
        let mut state = 9u64;
        let mut uniform = || crate::random::uniform(&mut state);
        for m in [1usize, 3, 4, 5, 8, 9, 13, 37, 64, 101] {
            let ld = m + 3;
            let mut a = vec![0.0; ld * m];
            for j in 0..m {
                for i in j..m {
                    a[i + j * ld] = uniform();
                }
            }
            let v: Vec<f64> = (0..m).map(|_| uniform()).collect();
            let y0: Vec<f64> = (0..m).map(|_| uniform()).collect();
            let at = |i: usize, j: usize| a[i.max(j) + i.min(j) * ld];
            let exact: Vec<f64> = (0..m)
                .map(|i| y0[i] + (0..m).map(|j| at(i, j) * v[j]).sum::<f64>())
                .collect();
            let mut runs = vec![("scalar", {
                let mut y = y0.clone();
                symv_columns::<SCALAR>(&a, ld, m, &v, &mut y);
                y
            })];
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx512f") {
                    let mut y = y0.clone();
                    // SAFETY: the CPU has AVX-512F, checked just above.
                    unsafe { symv_avx512(&a, ld, m, &v, &mut y) };
                    runs.push(("avx512", y));
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    let mut y = y0.clone();
                    // SAFETY: the CPU has AVX2 and FMA, checked just above.
                    unsafe { symv_avx2(&a, ld, m, &v, &mut y) };
                    runs.push(("avx2", y));
                }
            }
            for (name, y) in runs {
                for (got, want) in y.iter().zip(&exact) {
                    assert!(
                        (got - want).abs() <= m as f64 * f64::EPSILON * 4.0,
                        "{name}, m = {m}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
