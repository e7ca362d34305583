//! Eigenvalues of a dense real general matrix: the toolkit's blocked Hessenberg reduction
//! (`reduction`) followed by its small-bulge multishift QR with aggressive early deflation
//! (Braman, Byers & Mathias, "The multishift QR algorithm. Part I: maintaining well-focused
//! shifts and level 3 performance" and "Part II: aggressive early deflation", SIAM J. Matrix
//! Anal. Appl. 23 (2002) 929–947 and 948–973; LAPACK's `dhseqr`/`dlaqr0`), and eigenvectors of
//! chosen eigenvalues by inverse iteration on the Hessenberg form ([`HessenbergForm`]).
//!
//! Why not faer's own QR: faer 0.24's aggressive early deflation computes the Schur form of every
//! deflation window with the unblocked double-shift QR however large the window is (192 at
//! n = 4000, where that alone costs about 1 s), and its QR is crate-private, so it cannot be
//! called on a matrix already reduced. Here windows above [`NMIN`] are reduced by the blocked
//! multishift QR itself, as LAPACK's `dlaqr3` does, and `sphstab bench eigen` times the result
//! against LAPACK.
//!
//! The pieces: `reduction` (the blocked reduction to Hessenberg form, on the matrix–vector
//! product of `matvec`), `small` (reflectors, the standard 2×2 form, the double-shift QR),
//! `reorder` (swapping Schur blocks), `deflation` (the aggressive early deflation), `sweep`
//! (the chase of a chain of small bulges with its far-from-diagonal updates as matrix products)
//! and `vectors` (the inverse iteration). All transformations are orthogonal, so the
//! eigenvalues are backward stable: each is an exact eigenvalue of `A + E` with
//! `‖E‖ = O(ε ‖A‖)`.

mod deflation;
mod matvec;
mod reduction;
mod reorder;
mod small;
mod sweep;
mod vectors;

pub use reduction::hessenberg_reduction;
pub use vectors::canonical_phase;

use std::ops::{Index, IndexMut, Range};

use faer::linalg::evd::EvdError;
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par};
use num_complex::Complex64;

use deflation::aggressive_early_deflation;
use small::{double_shift_qr, standardise, standardise_at};

/// Below this order the double-shift QR is used (LAPACK's `NMIN`, `iparmq` ISPEC 12).
pub const NMIN: usize = 75;
/// Deflation steps without progress before the window grows (LAPACK's `KEXNW`).
const WINDOW_GROWTH_AFTER: usize = 5;
/// Steps without deflation between exceptional shifts (LAPACK's `KEXSH`).
const EXCEPTIONAL_EVERY: usize = 6;
/// Percentage of the window that must deflate for the next sweep to be skipped (LAPACK's
/// `NIBBLE`).
const NIBBLE: usize = 14;
/// Columns (rows) per matrix product of the far-from-diagonal updates.
const PANEL: usize = 512;

/// Every eigenvalue of the real square `a`, in no particular order (complex pairs adjacent).
/// `par` is the parallelism of the reduction and of the matrix products. Non-finite entries, or
/// a QR that does not converge, give `EvdError::NoConvergence`.
pub fn general_eigenvalues(a: MatRef<'_, f64>, par: Par) -> Result<Vec<Complex64>, EvdError> {
    HessenbergForm::reduce(a, par)?.eigenvalues(par)
}

/// A real square matrix reduced to Hessenberg form, `A = Q H Qᵀ` ([`hessenberg_reduction`]),
/// kept for its eigenvalues and the eigenvectors of chosen ones.
pub struct HessenbergForm {
    /// `H` in the upper Hessenberg part, the reflectors of `Q` below it.
    reduced: Square,
    tau: Vec<f64>,
}

impl HessenbergForm {
    /// Reduces `a`; non-finite entries give `EvdError::NoConvergence`.
    pub fn reduce(a: MatRef<'_, f64>, par: Par) -> Result<Self, EvdError> {
        check_square_and_finite(a)?;
        let n = a.nrows();
        let mut reduced = Square::zeros(n);
        reduced.view_mut(0, 0, n, n).copy_from(a);
        let tau = hessenberg_reduction(reduced.view_mut(0, 0, n, n), par);
        Ok(HessenbergForm { reduced, tau })
    }

    /// Every eigenvalue, by the multishift QR on a copy of `H`.
    pub fn eigenvalues(&self, par: Par) -> Result<Vec<Complex64>, EvdError> {
        let n = self.reduced.n;
        eigenvalues_of(
            &mut Square::hessenberg_part(self.reduced.view(0, 0, n, n)),
            par,
        )
    }

    /// Unit right eigenvectors `x` (`A x = λ x`) for the eigenvalues `lambdas` (e.g. some of
    /// [`HessenbergForm::eigenvalues`]): inverse iteration on `H` (module `vectors`), carried
    /// back by `Q`, each turned by [`canonical_phase`]. A failed iteration gives
    /// `EvdError::NoConvergence`.
    pub fn eigenvectors(&self, lambdas: &[Complex64]) -> Result<Vec<Vec<Complex64>>, EvdError> {
        let mut vectors = vectors::hessenberg_eigenvectors(&self.reduced, lambdas)?;
        for x in &mut vectors {
            self.back_transform(x);
            canonical_phase(x);
        }
        Ok(vectors)
    }

    /// `x ← Q x = H₀ (H₁ (⋯ H_{n−3} x))`, `H_c = I − τ_c v_c v_cᵀ`.
    fn back_transform(&self, x: &mut [Complex64]) {
        let n = self.reduced.n;
        for c in (0..n.saturating_sub(2)).rev() {
            let tail = &self.reduced.data[c * n + c + 2..(c + 1) * n];
            let dot = x[c + 1]
                + tail
                    .iter()
                    .zip(&x[c + 2..])
                    .map(|(v, x)| x * v)
                    .sum::<Complex64>();
            let step = dot * self.tau[c];
            x[c + 1] -= step;
            for (xi, v) in x[c + 2..].iter_mut().zip(tail) {
                *xi -= step * v;
            }
        }
    }
}

/// Every eigenvalue of the upper Hessenberg `h` (entries below the subdiagonal are not read):
/// [`general_eigenvalues`] without the reduction.
pub fn hessenberg_eigenvalues(h: MatRef<'_, f64>, par: Par) -> Result<Vec<Complex64>, EvdError> {
    check_square_and_finite(h)?;
    eigenvalues_of(&mut Square::hessenberg_part(h), par)
}

fn check_square_and_finite(a: MatRef<'_, f64>) -> Result<(), EvdError> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "eigenvalues of a square matrix only");
    if (0..n).any(|j| (0..n).any(|i| !a[(i, j)].is_finite())) {
        return Err(EvdError::NoConvergence);
    }
    Ok(())
}

/// The multishift QR on the whole of the Hessenberg `h`, eigenvalues only.
fn eigenvalues_of(h: &mut Square, par: Par) -> Result<Vec<Complex64>, EvdError> {
    let n = h.n;
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    if multishift_qr(h, None, false, 0, n, (&mut wr, &mut wi), true, par) > 0 {
        return Err(EvdError::NoConvergence);
    }
    Ok(wr
        .into_iter()
        .zip(wi)
        .map(|(re, im)| Complex64::new(re, im))
        .collect())
}

/// A column-major square matrix (leading dimension = order), indexed `(row, column)` from 0.
pub(super) struct Square {
    data: Vec<f64>,
    n: usize,
}

impl Square {
    fn zeros(n: usize) -> Self {
        Square {
            data: vec![0.0; n * n],
            n,
        }
    }

    fn identity(n: usize) -> Self {
        let mut m = Square::zeros(n);
        (0..n).for_each(|i| m[(i, i)] = 1.0);
        m
    }

    /// The upper Hessenberg part of the square `a` (zeros below the subdiagonal).
    fn hessenberg_part(a: MatRef<'_, f64>) -> Self {
        let n = a.nrows();
        let mut m = Square::zeros(n);
        for j in 0..n {
            for i in 0..(j + 2).min(n) {
                m[(i, j)] = a[(i, j)];
            }
        }
        m
    }

    fn view(&self, r: usize, c: usize, rows: usize, cols: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice_with_stride(
            &self.data[r + c * self.n..],
            rows,
            cols,
            self.n,
        )
    }

    fn view_mut(&mut self, r: usize, c: usize, rows: usize, cols: usize) -> MatMut<'_, f64> {
        let n = self.n;
        MatMut::from_column_major_slice_with_stride_mut(&mut self.data[r + c * n..], rows, cols, n)
    }

    /// Columns `c` and `c + 1` over `rows`, both mutable.
    fn two_columns(&mut self, c: usize, rows: Range<usize>) -> (&mut [f64], &mut [f64]) {
        let n = self.n;
        let (x, y) = self.data[c * n..(c + 2) * n].split_at_mut(n);
        (&mut x[rows.clone()], &mut y[rows])
    }
}

impl Index<(usize, usize)> for Square {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.data[i + j * self.n]
    }
}

impl IndexMut<(usize, usize)> for Square {
    #[inline]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.data[i + j * self.n]
    }
}

/// `M[rows, c..c+k] ← M[rows, c..c+k] U` for the `k × k` `u`, in panels of [`PANEL`] rows.
fn multiply_right(m: &mut Square, rows: Range<usize>, c: usize, u: MatRef<'_, f64>, par: Par) {
    let k = u.nrows();
    let mut product = Mat::<f64>::zeros(PANEL.min(rows.len()), k);
    for start in rows.clone().step_by(PANEL) {
        let len = PANEL.min(rows.end - start);
        let mut out = product.as_mut().subrows_mut(0, len);
        matmul(
            out.rb_mut(),
            Accum::Replace,
            m.view(start, c, len, k),
            u,
            1.0,
            par,
        );
        m.view_mut(start, c, len, k).copy_from(out.rb());
    }
}

/// `M[r..r+k, cols] ← Uᵀ M[r..r+k, cols]` for the `k × k` `u`, in panels of [`PANEL`] columns.
fn multiply_left(m: &mut Square, r: usize, cols: Range<usize>, u: MatRef<'_, f64>, par: Par) {
    let k = u.nrows();
    let mut product = Mat::<f64>::zeros(k, PANEL.min(cols.len()));
    for start in cols.clone().step_by(PANEL) {
        let len = PANEL.min(cols.end - start);
        let mut out = product.as_mut().subcols_mut(0, len);
        matmul(
            out.rb_mut(),
            Accum::Replace,
            u.transpose(),
            m.view(r, start, k, len),
            1.0,
            par,
        );
        m.view_mut(r, start, k, len).copy_from(out.rb());
    }
}

/// Shifts per sweep for an active block of order `nh` (LAPACK's `iparmq`, ISPEC 15), even.
fn shift_count(nh: usize) -> usize {
    let ns = match nh {
        0..30 => 2,
        30..60 => 4,
        60..150 => 10,
        150..590 => 10.max(nh / ((nh as f64).log2().round() as usize)),
        590..3000 => 64,
        3000..6000 => 128,
        _ => 256,
    };
    (ns - ns % 2).max(2)
}

/// Deflation window for an active block of order `nh` (LAPACK's `iparmq`, ISPEC 13).
fn deflation_window(nh: usize) -> usize {
    let ns = shift_count(nh);
    if nh <= 500 { ns } else { 3 * ns / 2 }
}

/// The multishift QR with aggressive early deflation (LAPACK's `dlaqr0`; with `recursive` =
/// false, `dlaqr4`) on the active block `ilo..ihi` of the upper Hessenberg `h`: eigenvalues into
/// `wr`, `wi` (indexed like `h`'s rows). `want_t` keeps all of `h` updated to the real Schur
/// form; the transformation is accumulated into `z`'s columns. Returns the number of
/// eigenvalues at the top of the block that did not converge (0 on success).
#[allow(clippy::too_many_arguments)]
fn multishift_qr(
    h: &mut Square,
    mut z: Option<&mut Square>,
    want_t: bool,
    ilo: usize,
    ihi: usize,
    (wr, wi): (&mut [f64], &mut [f64]),
    recursive: bool,
    par: Par,
) -> usize {
    let n = h.n;
    let nh = ihi - ilo;
    if nh < NMIN {
        return double_shift_qr(h, z, want_t, ilo, ihi, wr, wi);
    }
    let nw_max = (n - 1) / 3;
    let ns_max = {
        let s = (n - 3) / 6;
        (s - s % 2).max(2)
    };
    let nsr = {
        let s = shift_count(nh).min(ns_max).min(nh - 1);
        (s - s % 2).max(2)
    };
    let nwr = deflation_window(nh).max(2).min(nh).min(nw_max);
    let max_iterations = 30.max(2 * EXCEPTIONAL_EVERY) * nh.max(10);
    let mut kend = ihi; // the active block ends before kend
    let mut since_deflation = 1;
    let mut ndec: isize = -1;
    let mut nw = nwr;
    for _ in 0..max_iterations {
        if kend <= ilo {
            return 0;
        }
        let kbot = kend - 1;
        let mut ktop = kbot;
        while ktop > ilo && h[(ktop, ktop - 1)] != 0.0 {
            ktop -= 1;
        }
        let nh = kbot - ktop + 1;
        let nw_upper = nh.min(nw_max);
        nw = if since_deflation < WINDOW_GROWTH_AFTER {
            nw_upper.min(nwr)
        } else {
            nw_upper.min(2 * nw)
        };
        if nw < nw_max {
            if nw + 1 >= nh {
                nw = nh;
            } else {
                let kwtop = kbot + 1 - nw;
                if h[(kwtop, kwtop - 1)].abs() > h[(kwtop - 1, kwtop - 2)].abs() {
                    nw += 1;
                }
            }
        }
        if since_deflation < WINDOW_GROWTH_AFTER {
            ndec = -1;
        } else if ndec >= 0 || nw >= nw_upper {
            ndec += 1;
            if (nw as isize) - ndec < 2 {
                ndec = 0;
            }
            nw = (nw as isize - ndec) as usize;
        }
        let found = aggressive_early_deflation(
            h,
            z.as_deref_mut(),
            want_t,
            (ktop, kbot),
            nw,
            (&mut *wr, &mut *wi),
            recursive,
            par,
        );
        kend -= found.deflated;
        if found.deflated == 0
            || (100 * found.deflated <= nw * NIBBLE && kend - ktop > NMIN.min(nw_max))
        {
            let kbot = kend - 1;
            let ks = kend - found.undeflated;
            let mut ns = ns_max.min(nsr).min(2.max(kbot - ktop));
            ns -= ns % 2;
            let ks = if since_deflation.is_multiple_of(EXCEPTIONAL_EVERY) {
                exceptional_shifts(h, ktop, kbot, ns, wr, wi)
            } else {
                select_shifts(h, kbot, ns, ks, wr, wi, par)
            };
            if kbot + 1 - ks == 2 && wi[kbot] == 0.0 {
                // Two real shifts: use the one nearer h[kbot, kbot] twice.
                let d = h[(kbot, kbot)];
                if (wr[kbot] - d).abs() < (wr[kbot - 1] - d).abs() {
                    wr[kbot - 1] = wr[kbot];
                } else {
                    wr[kbot] = wr[kbot - 1];
                }
            }
            let ns = ns.min(kbot + 1 - ks);
            let ns = ns - ns % 2;
            let ks = kbot + 1 - ns;
            sweep::sweep(
                h,
                z.as_deref_mut(),
                want_t,
                (ktop, kbot),
                (&wr[ks..=kbot], &wi[ks..=kbot]),
                par,
            );
        }
        since_deflation = if found.deflated > 0 {
            1
        } else {
            since_deflation + 1
        };
    }
    kend - ilo
}

/// Exceptional shifts for the `ns` trailing rows of the active block (after steps without
/// deflation): the eigenvalues of `[a b; c a]` built from the subdiagonal (`dlaqr0`); returns
/// where they start.
fn exceptional_shifts(
    h: &Square,
    ktop: usize,
    kbot: usize,
    ns: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> usize {
    let ks = kbot + 1 - ns;
    let mut i = kbot;
    while i >= (ks + 1).max(ktop + 2) {
        let ss = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
        let aa = 0.75 * ss + h[(i, i)];
        let e = standardise(aa, ss, -0.4375 * ss, aa).eigenvalues;
        (wr[i - 1], wi[i - 1]) = e[0];
        (wr[i], wi[i]) = e[1];
        i -= 2;
    }
    if ks == ktop {
        wr[ks + 1] = h[(ks + 1, ks + 1)];
        wi[ks + 1] = 0.0;
        wr[ks] = wr[ks + 1];
        wi[ks] = wi[ks + 1];
    }
    ks
}

/// The shifts of the next sweep from those the deflation left at `ks..=kbot` (more from the
/// trailing `ns × ns` block when it left at most `ns/2`): sorted by decreasing magnitude, so the
/// smallest come last and are used first, then paired (real with real, conjugates together);
/// returns where they start.
#[allow(clippy::too_many_arguments)]
fn select_shifts(
    h: &Square,
    kbot: usize,
    ns: usize,
    ks: usize,
    wr: &mut [f64],
    wi: &mut [f64],
    par: Par,
) -> usize {
    let mut ks = ks;
    if kbot + 1 - ks <= ns / 2 {
        ks = kbot + 1 - ns;
        let mut w = Square::hessenberg_part(h.view(ks, ks, ns, ns));
        let (wr_s, wi_s) = (&mut wr[ks..=kbot], &mut wi[ks..=kbot]);
        let unconverged = if ns > NMIN {
            multishift_qr(&mut w, None, false, 0, ns, (wr_s, wi_s), false, par)
        } else {
            double_shift_qr(&mut w, None, false, 0, ns, wr_s, wi_s)
        };
        ks += unconverged;
        if ks >= kbot {
            let e = standardise_at(h, kbot - 1).eigenvalues;
            (wr[kbot - 1], wi[kbot - 1]) = e[0];
            (wr[kbot], wi[kbot]) = e[1];
            ks = kbot - 1;
        }
    }
    if kbot + 1 - ks > ns {
        // Bubble sort by decreasing |re| + |im| (stable for conjugate pairs).
        let magnitude = |i: usize, wr: &[f64], wi: &[f64]| wr[i].abs() + wi[i].abs();
        let mut k = kbot;
        while k > ks {
            let mut sorted = true;
            for i in ks..k {
                if magnitude(i, wr, wi) < magnitude(i + 1, wr, wi) {
                    sorted = false;
                    wr.swap(i, i + 1);
                    wi.swap(i, i + 1);
                }
            }
            if sorted {
                break;
            }
            k -= 1;
        }
    }
    // Pair the shifts, assuming conjugates are already adjacent.
    let mut i = kbot;
    while i >= ks + 2 {
        if wi[i] != -wi[i - 1] {
            wr[i - 2..=i].rotate_right(1);
            wi[i - 2..=i].rotate_right(1);
        }
        i -= 2;
    }
    ks
}
