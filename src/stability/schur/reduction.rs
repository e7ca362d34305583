//! Blocked reduction of a real square matrix to upper Hessenberg form, `A = Q H Qᵀ` (LAPACK's
//! `dgehrd` with the panel factorisation `dlahr2` of Quintana-Ortí & van de Geijn, "Improving
//! the performance of reduction to Hessenberg form", ACM TOMS 32 (2006) 180–194).
//!
//! `Q = H₀ H₁ ⋯ H_{n−3}` with `H_c = I − τ_c v_c v_cᵀ`, where `v_c` is zero in rows `0..=c`, one
//! in row `c + 1`, and chosen so that `H_c` annihilates column `c` below its subdiagonal. Columns
//! are taken [`BLOCK`] at a time. Within a panel starting at column `p` the trailing matrix is
//! left as it was, and the panel's block reflector `I − V T Vᵀ` is gathered with
//! `Y = A V T` (rows `p + 1..n`); column `c` of the panel is brought up to date just before its
//! reflector is formed,
//!
//! `b ← (I − V T Vᵀ)ᵀ (b − Y V[c, :]ᵀ)`,
//!
//! and `Y`'s new column is `y = τ (A[:, c+1..] v − Y (Vᵀ v))`, one product of the trailing matrix
//! with a vector ([`matrix_vector`]). After the panel the whole trailing matrix is updated by
//! matrix products, `A ← A − Y Vᵀ` from the right and `A ← A − V Tᵀ (Vᵀ A)` from the left.
//!
//! Why not faer's reduction: it is the same algorithm, but its product with a vector streams
//! the trailing matrix at 12–13 GB/s at n = 4000 on this project's machine against 22 GB/s for
//! [`matrix_vector`], and that product is two thirds of the reduction's time.

use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Col, ColMut, ColRef, Mat, MatMut, MatRef, Par};

use super::matvec::matrix_vector;
use super::small::reflector;

/// Columns per panel (LAPACK's `dgehrd` default).
const BLOCK: usize = 32;

/// Reduces the square `a` (unit row stride) to upper Hessenberg form in place: `H` in the upper
/// Hessenberg part and the reflector vectors `v_c` (rows `c + 2..n`) below it. Returns the
/// reflectors' `τ_c`, `c = 0..n − 1` (the last is 0). `par` is the parallelism of the matrix
/// products.
pub fn hessenberg_reduction(mut a: MatMut<'_, f64>, par: Par) -> Vec<f64> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "Hessenberg reduction of a square matrix only");
    assert_eq!(
        a.row_stride(),
        1,
        "Hessenberg reduction of a column-major matrix only"
    );
    let mut tau = vec![0.0; n.saturating_sub(1)];
    if n < 3 {
        return tau;
    }
    let mut work = Workspace::new(n, BLOCK.min(n - 2));
    let mut p = 0;
    while p < n - 2 {
        let width = BLOCK.min(n - 2 - p);
        reduce_panel(a.rb_mut(), p, width, &mut work, &mut tau[p..p + width], par);
        update_trailing(a.rb_mut(), p, width, &mut work, par);
        p += width;
    }
    tau
}

/// Buffers of one panel: `V` (rows `p + 1..n` in rows `0..n − p − 1`, unit lower trapezoidal),
/// `Y` (rows as `A`), the upper triangular `T`, and scratch.
struct Workspace {
    v: Mat<f64>,
    y: Mat<f64>,
    t: Mat<f64>,
    product: Mat<f64>,
    wide: Mat<f64>,
    short: [Col<f64>; 2],
}

impl Workspace {
    fn new(n: usize, block: usize) -> Self {
        Workspace {
            v: Mat::zeros(n, block),
            y: Mat::zeros(n, block),
            t: Mat::zeros(block, block),
            product: Mat::zeros(n, block),
            wide: Mat::zeros(block, n),
            short: [Col::zeros(block), Col::zeros(block)],
        }
    }
}

/// Reduces columns `p..p + width` (`dlahr2`): forms their reflectors, `V`, `T` and `Y = A V T`,
/// and brings the panel's own rows `p + 1..n` up to date.
fn reduce_panel(
    mut a: MatMut<'_, f64>,
    p: usize,
    width: usize,
    w: &mut Workspace,
    tau: &mut [f64],
    par: Par,
) {
    let n = a.nrows();
    let m = n - p - 1;
    for j in 0..width {
        let c = p + j;
        if j > 0 {
            // b ← b − Y V[c, :]ᵀ, then b ← b − V Tᵀ Vᵀ b (s = Vᵀ b, r = Tᵀ s).
            let v = w.v.as_ref().submatrix(0, 0, m, j);
            let mut b = a.rb_mut().col_mut(c).subrows_mut(p + 1, m);
            let y = w.y.as_ref().submatrix(p + 1, 0, m, j);
            let v_c = w.v.as_ref().row(j - 1).subcols(0, j).transpose();
            product(b.rb_mut(), Accum::Add, y, v_c, -1.0);
            let [s, r] = &mut w.short;
            let (mut s, mut r) = (s.subrows_mut(0, j), r.subrows_mut(0, j));
            product(s.rb_mut(), Accum::Replace, v.transpose(), b.rb(), 1.0);
            let t = w.t.as_ref().submatrix(0, 0, j, j);
            product(r.rb_mut(), Accum::Replace, t.transpose(), s.rb(), 1.0);
            product(b, Accum::Add, v, r.rb(), -1.0);
        }
        let column = a.rb_mut().col_mut(c).subrows_mut(c + 1, n - c - 1);
        let column = column
            .try_as_col_major_mut()
            .expect("unit row stride")
            .as_slice_mut();
        let (head, tail) = column.split_first_mut().expect("c ≤ n − 3");
        let (tau_c, beta) = reflector(*head, tail);
        *head = beta;
        tau[j] = tau_c;
        let mut v_j = w.v.col_mut(j).subrows_mut(0, m);
        v_j.rb_mut().subrows_mut(0, j).fill(0.0);
        v_j[j] = 1.0;
        v_j.rb_mut()
            .subrows_mut(j + 1, m - j - 1)
            .copy_from(faer::ColRef::from_slice(tail));

        // y = τ (A[p+1.., c+1..] v − Y (Vᵀ v)) and T[..j, j] = −τ T (Vᵀ v), with s = Vᵀ v.
        let (y_before, y_rest) = w.y.as_mut().split_at_col_mut(j);
        let mut y_j = y_rest.col_mut(0).subrows_mut(p + 1, m);
        let v = w.v.as_ref().submatrix(0, 0, m, j + 1);
        let v_j = v.col(j);
        matrix_vector(
            a.rb().submatrix(p + 1, c + 1, m, m - j),
            v_j.subrows(j, m - j),
            y_j.rb_mut(),
        );
        let [s, _] = &mut w.short;
        let mut s = s.subrows_mut(0, j);
        product(
            s.rb_mut(),
            Accum::Replace,
            v.subcols(0, j).transpose(),
            v_j,
            1.0,
        );
        let y_before = y_before.rb().submatrix(p + 1, 0, m, j);
        product(y_j.rb_mut(), Accum::Add, y_before, s.rb(), -1.0);
        y_j.iter_mut().for_each(|x| *x *= tau_c);
        let (t_before, t_rest) = w.t.as_mut().split_at_col_mut(j);
        let mut t_j = t_rest.col_mut(0);
        let t_before = t_before.rb().submatrix(0, 0, j, j);
        product(
            t_j.rb_mut().subrows_mut(0, j),
            Accum::Replace,
            t_before,
            s.rb(),
            -tau_c,
        );
        t_j[j] = tau_c;
    }
    // Y's rows 0..=p: A[0..=p, p+1..] V T.
    let v = w.v.as_ref().submatrix(0, 0, m, width);
    let mut av = w.product.as_mut().submatrix_mut(0, 0, p + 1, width);
    let a_top = a.rb().submatrix(0, p + 1, p + 1, m);
    matmul(av.rb_mut(), Accum::Replace, a_top, v, 1.0, par);
    let t = w.t.as_ref().submatrix(0, 0, width, width);
    let y_top = w.y.as_mut().submatrix_mut(0, 0, p + 1, width);
    matmul(y_top, Accum::Replace, av.rb(), t, 1.0, par);
}

/// `dst ← alpha a x` (`Accum::Replace`) or `dst + alpha a x` (`Accum::Add`) for the panel's
/// small products, one thread.
fn product(dst: ColMut<'_, f64>, accum: Accum, a: MatRef<'_, f64>, x: ColRef<'_, f64>, alpha: f64) {
    matmul(dst.as_mat_mut(), accum, a, x.as_mat(), alpha, Par::Seq);
}

/// Applies the panel's block reflector to everything [`reduce_panel`] left: rows `0..=p` of the
/// panel's columns and the whole trailing matrix from the right (`A ← A − Y Vᵀ`), then the
/// trailing rows `p + 1..n` from the left (`A ← A − (V Tᵀ)(Vᵀ A)`).
fn update_trailing(mut a: MatMut<'_, f64>, p: usize, width: usize, w: &mut Workspace, par: Par) {
    let n = a.nrows();
    let m = n - p - 1;
    let trailing = n - p - width;
    let v = w.v.as_ref().submatrix(0, 0, m, width);
    let y = w.y.as_ref().subcols(0, width);
    let top = a.rb_mut().submatrix_mut(0, p + 1, p + 1, width - 1);
    let y_top = y.subrows(0, p + 1);
    matmul(
        top,
        Accum::Add,
        y_top,
        v.subrows(0, width - 1).transpose(),
        -1.0,
        par,
    );
    let right = a.rb_mut().submatrix_mut(0, p + width, n, trailing);
    matmul(
        right,
        Accum::Add,
        y,
        v.subrows(width - 1, trailing).transpose(),
        -1.0,
        par,
    );

    let t = w.t.as_ref().submatrix(0, 0, width, width);
    let mut vt = w.product.as_mut().submatrix_mut(0, 0, m, width);
    matmul(vt.rb_mut(), Accum::Replace, v, t.transpose(), 1.0, par);
    let mut vta = w.wide.as_mut().submatrix_mut(0, 0, width, trailing);
    let left = a.rb().submatrix(p + 1, p + width, m, trailing);
    matmul(vta.rb_mut(), Accum::Replace, v.transpose(), left, 1.0, par);
    let left = a.rb_mut().submatrix_mut(p + 1, p + width, m, trailing);
    matmul(left, Accum::Add, vt.rb(), vta.rb(), -1.0, par);
}
