//! Aggressive early deflation (Braman, Byers & Mathias, "The multishift QR algorithm. Part II:
//! aggressive early deflation", SIAM J. Matrix Anal. Appl. 23 (2002) 948–973; LAPACK's
//! `dlaqr3`).
//!
//! The trailing `w × w` window of the active block is reduced to real Schur form `T = Vᵀ W V`.
//! The window's coupling to the rest, the single entry `s = h[kwtop, kwtop−1]`, becomes the
//! spike `s Vᵀ e₁`; each trailing eigenvalue whose spike entries are negligible next to it is
//! deflated, the others are moved to the top of the window. The undeflated part is returned to
//! Hessenberg form, and its eigenvalues are the shifts of the next sweep.

use faer::Par;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_right_in_place_scratch,
    apply_block_householder_sequence_on_the_right_in_place_with_conj,
    apply_block_householder_sequence_transpose_on_the_left_in_place_scratch,
    apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj,
};
use faer::{Conj, Mat};

use super::reorder::{block_order, move_block_up};
use super::small::{SAFE_MIN, ULP, double_shift_qr, reflector, standardise_at};
use super::{NMIN, Square, multiply_left, multiply_right, multishift_qr};

/// What one deflation step found.
pub(super) struct Deflated {
    /// Eigenvalues of the window left in the active block, stored (as shifts) in `wr`, `wi`
    /// just above the deflated ones.
    pub undeflated: usize,
    /// Eigenvalues deflated at the bottom of the active block (stored in `wr`, `wi`).
    pub deflated: usize,
}

/// Aggressive early deflation on the window of order `nw` at the bottom of the active block
/// `ktop..=kbot` of `h`. `want_t`, `z`: as in [`multishift_qr`]. With `recursive`, windows of
/// order above [`NMIN`] are reduced to Schur form by the multishift QR (without recursive
/// deflation itself, LAPACK's `dlaqr4`); otherwise by the double-shift QR.
#[allow(clippy::too_many_arguments)]
pub(super) fn aggressive_early_deflation(
    h: &mut Square,
    z: Option<&mut Square>,
    want_t: bool,
    (ktop, kbot): (usize, usize),
    nw: usize,
    (wr, wi): (&mut [f64], &mut [f64]),
    recursive: bool,
    par: Par,
) -> Deflated {
    let n = h.n;
    let small = SAFE_MIN * (n as f64 / ULP);
    let jw = nw.min(kbot - ktop + 1);
    let kwtop = kbot + 1 - jw;
    let s = if kwtop == ktop {
        0.0
    } else {
        h[(kwtop, kwtop - 1)]
    };
    if jw == 1 {
        wr[kwtop] = h[(kwtop, kwtop)];
        wi[kwtop] = 0.0;
        if s.abs() <= small.max(ULP * h[(kwtop, kwtop)].abs()) {
            if kwtop > ktop {
                h[(kwtop, kwtop - 1)] = 0.0;
            }
            return Deflated {
                undeflated: 0,
                deflated: 1,
            };
        }
        return Deflated {
            undeflated: 1,
            deflated: 0,
        };
    }
    let mut t = Square::hessenberg_part(h.view(kwtop, kwtop, jw, jw));
    let mut v = Square::identity(jw);
    let (wr_w, wi_w) = (&mut wr[kwtop..=kbot], &mut wi[kwtop..=kbot]);
    let unconverged = if recursive && jw > NMIN {
        multishift_qr(&mut t, Some(&mut v), true, 0, jw, (wr_w, wi_w), false, par)
    } else {
        double_shift_qr(&mut t, Some(&mut v), true, 0, jw, wr_w, wi_w)
    };
    for j in 0..jw {
        for i in j + 2..jw {
            t[(i, j)] = 0.0;
        }
    }

    // Deflation tests from the bottom; undeflatable blocks move up to `ilst`.
    let mut ns = jw;
    let mut ilst = unconverged;
    while ilst < ns {
        let order = if ns >= 2 && t[(ns - 1, ns - 2)] != 0.0 {
            2
        } else {
            1
        };
        if ns < ilst + order {
            break;
        }
        let start = ns - order;
        let (spike, scale) = if order == 1 {
            ((s * v[(0, ns - 1)]).abs(), t[(ns - 1, ns - 1)].abs())
        } else {
            (
                (s * v[(0, ns - 1)]).abs().max((s * v[(0, ns - 2)]).abs()),
                t[(ns - 1, ns - 1)].abs()
                    + t[(ns - 1, ns - 2)].abs().sqrt() * t[(ns - 2, ns - 1)].abs().sqrt(),
            )
        };
        let scale = if scale == 0.0 { s.abs() } else { scale };
        if spike <= small.max(ULP * scale) {
            ns -= order;
        } else {
            move_block_up(&mut t, &mut v, start, ilst);
            ilst += order;
        }
    }
    let s = if ns == 0 { 0.0 } else { s };

    // The window's eigenvalues, in their (reordered) places.
    let mut i = jw;
    while i > unconverged {
        if i - 1 == unconverged || block_order(&t, i - 2) == 1 {
            wr[kwtop + i - 1] = t[(i - 1, i - 1)];
            wi[kwtop + i - 1] = 0.0;
            i -= 1;
        } else {
            let e = standardise_at(&t, i - 2).eigenvalues;
            (wr[kwtop + i - 2], wi[kwtop + i - 2]) = e[0];
            (wr[kwtop + i - 1], wi[kwtop + i - 1]) = e[1];
            i -= 2;
        }
    }

    if ns < jw || s == 0.0 {
        if ns > 1 && s != 0.0 {
            reflect_spike(&mut t, &mut v, ns);
            back_to_hessenberg(&mut t, &mut v, ns, par);
        }
        if kwtop > 0 {
            h[(kwtop, kwtop - 1)] = s * v[(0, 0)];
        }
        for j in 0..jw {
            for i in 0..(j + 2).min(jw) {
                h[(kwtop + i, kwtop + j)] = t[(i, j)];
            }
        }
        // The window's transformation on the rest of h and on z.
        let top = if want_t { 0 } else { ktop };
        multiply_right(h, top..kwtop, kwtop, v.view(0, 0, jw, jw), par);
        if want_t && kbot + 1 < n {
            multiply_left(h, kwtop, kbot + 1..n, v.view(0, 0, jw, jw), par);
        }
        if let Some(z) = z {
            let rows = z.n;
            multiply_right(z, 0..rows, kwtop, v.view(0, 0, jw, jw), par);
        }
    }
    Deflated {
        undeflated: ns - unconverged,
        deflated: jw - ns,
    }
}

/// Folds the spike `V[0, 0..ns]` onto its first entry by one reflector `P`:
/// `T[0..ns, :] ← P T[0..ns, :]`, `T[:, 0..ns] ← T P`, `V[:, 0..ns] ← V P`; T's leading block
/// is then full and is reduced back by [`back_to_hessenberg`].
fn reflect_spike(t: &mut Square, v: &mut Square, ns: usize) {
    let jw = t.n;
    let mut w: Vec<f64> = (0..ns).map(|j| v[(0, j)]).collect();
    let (tau, _) = reflector(w[0], &mut w[1..]);
    w[0] = 1.0;
    // Left: rows 0..ns of every column.
    for j in 0..jw {
        let col = &mut t.data[j * jw..j * jw + ns];
        let sum = tau * col.iter().zip(&w).map(|(x, y)| x * y).sum::<f64>();
        col.iter_mut().zip(&w).for_each(|(x, y)| *x -= sum * y);
    }
    // Right: columns 0..ns of T (rows 0..ns) and of V (every row).
    for (m, rows) in [(&mut *t, ns), (&mut *v, jw)] {
        let mut acc = vec![0.0; rows];
        for (j, &wj) in w.iter().enumerate() {
            let col = &m.data[j * jw..j * jw + rows];
            acc.iter_mut().zip(col).for_each(|(a, x)| *a += x * wj);
        }
        for (j, &wj) in w.iter().enumerate() {
            let col = &mut m.data[j * jw..j * jw + rows];
            col.iter_mut()
                .zip(&acc)
                .for_each(|(x, a)| *x -= tau * a * wj);
        }
    }
}

/// Reduces `T[0..ns, 0..ns]` (full after [`reflect_spike`]) to Hessenberg form by faer's
/// blocked reduction `Qᵀ T Q`, `Q = diag(1, Q₁)`, carrying `Q₁ᵀ` to the rows `1..ns` of the
/// deflated columns `ns..` and `Q₁` to `V[:, 1..ns]`.
fn back_to_hessenberg(t: &mut Square, v: &mut Square, ns: usize, par: Par) {
    let jw = t.n;
    let block =
        faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(ns - 1, ns - 1);
    let mut a = Mat::<f64>::from_fn(ns, ns, |i, j| t[(i, j)]);
    let mut householder = Mat::<f64>::zeros(block, ns - 1);
    let mut memory = MemBuffer::new(StackReq::any_of(&[
        hessenberg_in_place_scratch::<f64>(ns, block, par, Default::default()),
        apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<f64>(
            ns - 1,
            block,
            jw - ns,
        ),
        apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(ns - 1, block, jw),
    ]));
    let stack = MemStack::new(&mut memory);
    hessenberg_in_place(
        a.as_mut(),
        householder.as_mut(),
        par,
        stack,
        Default::default(),
    );
    let basis = a.as_ref().submatrix(1, 0, ns - 1, ns - 1);
    if jw > ns {
        let mut rest = Mat::<f64>::from_fn(ns - 1, jw - ns, |i, j| t[(1 + i, ns + j)]);
        apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
            basis,
            householder.as_ref(),
            Conj::No,
            rest.as_mut(),
            par,
            stack,
        );
        for j in 0..jw - ns {
            for i in 0..ns - 1 {
                t[(1 + i, ns + j)] = rest[(i, j)];
            }
        }
    }
    apply_block_householder_sequence_on_the_right_in_place_with_conj(
        basis,
        householder.as_ref(),
        Conj::No,
        v.view_mut(0, 1, jw, ns - 1),
        par,
        stack,
    );
    for j in 0..ns {
        for i in 0..ns {
            t[(i, j)] = if i <= j + 1 { a[(i, j)] } else { 0.0 };
        }
    }
}
