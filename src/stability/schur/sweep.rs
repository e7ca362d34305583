//! One multishift QR sweep: a tightly packed chain of `ns/2` small (3×3) bulges, one per pair of
//! shifts, introduced at the top of the active block and chased off its bottom (Braman, Byers &
//! Mathias, Part I, SIAM J. Matrix Anal. Appl. 23 (2002) 929–947; LAPACK's `dlaqr5` from release 3.10, whose
//! bulges sit two rows apart).
//!
//! The chain moves `2 nbmps` columns per step. Within a step the reflectors touch only a
//! `kdu × kdu` window on the diagonal (`kdu = 4 nbmps`); they are applied there one by one
//! and accumulated into the orthogonal `U`, which then updates the rows to the window's right
//! and the columns above it (and `Z`) by matrix products: most of a sweep's flops are level 3.
//!
//! Indices in this file are 1-based, as in the paper's and LAPACK's description, so that the
//! chain's bookkeeping (which bulges exist at which column) reads as published; they are
//! converted where the matrix is touched.

use faer::Par;

use super::small::{SAFE_MIN, ULP, reflect_columns, reflector};
use super::{Square, multiply_left, multiply_right};

/// The scaled first column of `(H − s₁)(H − s₂)` for the 2×2 (`order` 2) or 3×3 block of `h` at
/// 1-based `(p, p)`, for the conjugate or real pair `(re₁, im₁), (re₂, im₂)` (`dlaqr1`).
fn first_column(h: &Square, p: isize, order: usize, s: [f64; 4]) -> [f64; 3] {
    let at = |i: isize, j: isize| h[((p + i - 2) as usize, (p + j - 2) as usize)];
    let [sr1, si1, sr2, si2] = s;
    let (h11, h21, h12, h22) = (at(1, 1), at(2, 1), at(1, 2), at(2, 2));
    if order == 2 {
        let scale = (h11 - sr2).abs() + si2.abs() + h21.abs();
        if scale == 0.0 {
            return [0.0; 3];
        }
        let h21s = h21 / scale;
        return [
            h21s * h12 + (h11 - sr1) * ((h11 - sr2) / scale) - si1 * (si2 / scale),
            h21s * (h11 + h22 - sr1 - sr2),
            0.0,
        ];
    }
    let h31 = at(3, 1);
    let scale = (h11 - sr2).abs() + si2.abs() + h21.abs() + h31.abs();
    if scale == 0.0 {
        return [0.0; 3];
    }
    let (h21s, h31s) = (h21 / scale, h31 / scale);
    [
        (h11 - sr1) * ((h11 - sr2) / scale) - si1 * (si2 / scale)
            + at(1, 2) * h21s
            + at(1, 3) * h31s,
        h21s * (h11 + h22 - sr1 - sr2) + at(2, 3) * h31s,
        h31s * (h11 + at(3, 3) - sr1 - sr2) + h21s * at(3, 2),
    ]
}

/// A reflector `(τ, v₂, v₃)` of order 3 (or 2, `v₃ = 0`) mapping `x` onto `e₁`.
fn reflector_of(x: [f64; 3], order: usize) -> [f64; 3] {
    let mut w = [x[1], x[2]];
    let (tau, _) = reflector(x[0], &mut w[..order - 1]);
    [tau, w[0], if order == 3 { w[1] } else { 0.0 }]
}

/// One sweep with the shifts `(sr, si)` (pairs of reals or conjugates; an even count ≥ 2 is
/// used) on the active block `ktop..=kbot` (0-based) of the upper Hessenberg `h`. `want_t`:
/// update all of `h` (else only the active block); `z`: accumulate the transformation.
pub(super) fn sweep(
    h: &mut Square,
    mut z: Option<&mut Square>,
    want_t: bool,
    (ktop, kbot): (usize, usize),
    (sr, si): (&[f64], &[f64]),
    par: Par,
) {
    let n = h.n as isize;
    let (ktop, kbot) = (ktop as isize + 1, kbot as isize + 1);
    if ktop >= kbot || sr.len() < 2 {
        return;
    }
    let (mut sr, mut si) = (sr.to_vec(), si.to_vec());
    // Pairs: real with real, conjugate with conjugate.
    let mut i = 0;
    while i + 2 < sr.len() {
        if si[i] != -si[i + 1] {
            sr[i..=i + 2].rotate_left(1);
            si[i..=i + 2].rotate_left(1);
        }
        i += 2;
    }
    let ns = sr.len() - sr.len() % 2;
    let pair = |m: isize| {
        let i = 2 * (m - 1) as usize;
        [sr[i], si[i], sr[i + 1], si[i + 1]]
    };
    let small = SAFE_MIN * (n as f64 / ULP);
    let ld = h.n;
    let ix = move |i: isize, j: isize| (i - 1) as usize + (j - 1) as usize * ld;
    if ktop + 2 <= kbot {
        h.data[ix(ktop + 2, ktop)] = 0.0;
    }
    let nbmps = (ns / 2) as isize;
    let kdu = 4 * nbmps;
    let mut v = vec![[0.0_f64; 3]; nbmps as usize];
    let vm = |m: isize| (m - 1) as usize;
    let mut u = Accumulator::new(kdu as usize);
    let mut incol = ktop - 2 * nbmps + 1;
    while incol <= kbot - 2 {
        let ndcol = incol + kdu;
        // Rows from which the right updates start, columns where the left ones stop.
        let jtop = ktop.max(incol);
        let jbot = ndcol.min(kbot);
        u.reset();
        for krcol in incol..=(incol + 2 * nbmps - 1).min(kbot - 2) {
            let mtop = 1.max((ktop - krcol) / 2 + 1);
            let mbot = nbmps.min((kbot - krcol - 1) / 2);
            let m22 = mbot + 1;
            let bmp22 = mbot < nbmps && krcol + 2 * (m22 - 1) == kbot - 2;

            if bmp22 {
                // A 2×2 reflector for the bulge squeezed against the bottom, applied at once.
                let k = krcol + 2 * (m22 - 1);
                if k == ktop - 1 {
                    v[vm(m22)] = reflector_of(first_column(h, k + 1, 2, pair(m22)), 2);
                } else {
                    let mut w = [h.data[ix(k + 2, k)]];
                    let (tau, beta) = reflector(h.data[ix(k + 1, k)], &mut w);
                    v[vm(m22)] = [tau, w[0], 0.0];
                    h.data[ix(k + 1, k)] = beta;
                    h.data[ix(k + 2, k)] = 0.0;
                }
                let [tau, v2, _] = v[vm(m22)];
                let rows = (jtop - 1) as usize..kbot.min(k + 3) as usize;
                reflect_columns(h, k as usize, rows, tau, &[1.0, v2]);
                for j in k + 1..=jbot {
                    let c = &mut h.data[ix(k + 1, j)..ix(k + 1, j) + 2];
                    let sum = tau * (c[0] + v2 * c[1]);
                    c[0] -= sum;
                    c[1] -= sum * v2;
                }
                if k >= ktop && negligible_in_chase(h, k, ktop, kbot, small, &ix) {
                    h.data[ix(k + 1, k)] = 0.0;
                }
                u.reflect((k - incol) as usize, tau, &[1.0, v2]);
            }

            // The chain of 3×3 reflectors, bottom bulge first.
            for m in (mtop..=mbot).rev() {
                let k = krcol + 2 * (m - 1);
                if k == ktop - 1 {
                    v[vm(m)] = reflector_of(first_column(h, ktop, 3, pair(m)), 3);
                } else {
                    // The delayed right update of the row below the bulge by its previous
                    // reflector (the row's first two entries were zero).
                    let [tau, v2, v3] = v[vm(m)];
                    let refsum = tau * v3 * h.data[ix(k + 3, k + 2)];
                    h.data[ix(k + 3, k)] = -refsum;
                    h.data[ix(k + 3, k + 1)] = -refsum * v2;
                    h.data[ix(k + 3, k + 2)] -= refsum * v3;
                    let column = [
                        h.data[ix(k + 1, k)],
                        h.data[ix(k + 2, k)],
                        h.data[ix(k + 3, k)],
                    ];
                    let mut w = [column[1], column[2]];
                    let (tau, beta) = reflector(column[0], &mut w);
                    v[vm(m)] = [tau, w[0], w[1]];
                    let collapsed = h.data[ix(k + 3, k)] == 0.0
                        && h.data[ix(k + 3, k + 1)] == 0.0
                        && h.data[ix(k + 3, k + 2)] != 0.0;
                    let mut fresh_kept = false;
                    if collapsed {
                        // The bulge collapsed (vigilant deflation or underflow): try a fresh
                        // one from the shifts, kept only if its fill is negligible.
                        let fresh = reflector_of(first_column(h, k + 1, 3, pair(m)), 3);
                        let refsum =
                            fresh[0] * (h.data[ix(k + 1, k)] + fresh[1] * h.data[ix(k + 2, k)]);
                        let fill = (h.data[ix(k + 2, k)] - refsum * fresh[1]).abs()
                            + (refsum * fresh[2]).abs();
                        let near = h.data[ix(k, k)].abs()
                            + h.data[ix(k + 1, k + 1)].abs()
                            + h.data[ix(k + 2, k + 2)].abs();
                        if fill <= ULP * near {
                            h.data[ix(k + 1, k)] -= refsum;
                            v[vm(m)] = fresh;
                            fresh_kept = true;
                        }
                    }
                    if !fresh_kept {
                        h.data[ix(k + 1, k)] = beta;
                    }
                    h.data[ix(k + 2, k)] = 0.0;
                    h.data[ix(k + 3, k)] = 0.0;
                }
                // From the right within the window (the row below waits, see above), and from
                // the left on the next column, which the deflation check reads.
                let [tau, v2, v3] = v[vm(m)];
                let rows = (jtop - 1) as usize..kbot.min(k + 3) as usize;
                reflect_columns(h, k as usize, rows, tau, &[1.0, v2, v3]);
                let c = &mut h.data[ix(k + 1, k + 1)..ix(k + 1, k + 1) + 3];
                let sum = tau * (c[0] + v2 * c[1] + v3 * c[2]);
                c[0] -= sum;
                c[1] -= sum * v2;
                c[2] -= sum * v3;
                if k >= ktop && negligible_in_chase(h, k, ktop, kbot, small, &ix) {
                    h.data[ix(k + 1, k)] = 0.0;
                }
            }

            // The rest of the left updates within the window, bottom bulge first.
            for m in (mtop..=mbot).rev() {
                let k = krcol + 2 * (m - 1);
                let [tau, v2, v3] = v[vm(m)];
                for j in ktop.max(k + 2)..=jbot {
                    let c = &mut h.data[ix(k + 1, j)..ix(k + 1, j) + 3];
                    let sum = tau * (c[0] + v2 * c[1] + v3 * c[2]);
                    c[0] -= sum;
                    c[1] -= sum * v2;
                    c[2] -= sum * v3;
                }
            }
            for m in (mtop..=mbot).rev() {
                let k = krcol + 2 * (m - 1);
                let [tau, v2, v3] = v[vm(m)];
                u.reflect((k - incol) as usize, tau, &[1.0, v2, v3]);
            }
        }

        // U on the far-from-diagonal part of h (and on z).
        let (jtop, jbot) = if want_t { (1, n) } else { (ktop, kbot) };
        let k1 = (ktop - incol).max(1);
        let nu = (kdu - (ndcol - kbot).max(0)) - k1 + 1;
        let uw = u.m.view(
            (k1 - 1) as usize,
            (k1 - 1) as usize,
            nu as usize,
            nu as usize,
        );
        let first = (incol + k1 - 1) as usize;
        multiply_left(h, first, ndcol.min(kbot) as usize..jbot as usize, uw, par);
        multiply_right(
            h,
            (jtop - 1) as usize..(ktop.max(incol) - 1) as usize,
            first,
            uw,
            par,
        );
        if let Some(z) = z.as_deref_mut() {
            let rows = z.n;
            multiply_right(z, 0..rows, first, uw, par);
        }
        incol += 2 * nbmps;
    }
}

/// The orthogonal `U` of one chase step, with the rows each column can be non-zero in, so
/// that a reflector is applied only where its columns hold something (identity at the start;
/// a reflector makes its columns' row ranges their union).
struct Accumulator {
    m: Square,
    rows: Vec<(usize, usize)>,
}

impl Accumulator {
    fn new(k: usize) -> Self {
        Accumulator {
            m: Square::zeros(k),
            rows: (0..k).map(|j| (j, j + 1)).collect(),
        }
    }

    fn reset(&mut self) {
        let k = self.m.n;
        self.m.data.fill(0.0);
        for j in 0..k {
            self.m[(j, j)] = 1.0;
            self.rows[j] = (j, j + 1);
        }
    }

    /// `U[:, c..c+w.len()] ← U[:, c..] (I − τ w wᵀ)`.
    fn reflect(&mut self, c: usize, tau: f64, w: &[f64]) {
        let span = &mut self.rows[c..c + w.len()];
        let lo = span.iter().map(|r| r.0).min().unwrap_or(0);
        let hi = span.iter().map(|r| r.1).max().unwrap_or(0);
        span.iter_mut().for_each(|r| *r = (lo, hi));
        reflect_columns(&mut self.m, c, lo..hi, tau, w);
    }
}

/// Whether the chase may zero `h[k+1, k]` (1-based): negligible next to the diagonal and by the
/// Ahues–Tisseur test, with a wider neighbourhood when the diagonal is zero (`dlaqr5`).
fn negligible_in_chase(
    h: &Square,
    k: isize,
    ktop: isize,
    kbot: isize,
    small: f64,
    ix: &impl Fn(isize, isize) -> usize,
) -> bool {
    let at = |i: isize, j: isize| h.data[ix(i, j)];
    let sub = at(k + 1, k).abs();
    if sub == 0.0 {
        return false;
    }
    let mut tst1 = at(k, k).abs() + at(k + 1, k + 1).abs();
    if tst1 == 0.0 {
        for d in 1..=3 {
            if k >= ktop + d {
                tst1 += at(k, k - d).abs();
            }
        }
        for d in 2..=4 {
            if k <= kbot - d {
                tst1 += at(k + d, k + 1).abs();
            }
        }
    }
    if sub > small.max(ULP * tst1) {
        return false;
    }
    let sup = at(k, k + 1).abs();
    let (h12, h21) = (sub.max(sup), sub.min(sup));
    let diff = (at(k, k) - at(k + 1, k + 1)).abs();
    let (h11, h22) = (
        at(k + 1, k + 1).abs().max(diff),
        at(k + 1, k + 1).abs().min(diff),
    );
    let scl = h11 + h12;
    let tst2 = h22 * (h11 / scl);
    tst2 == 0.0 || h21 * (h12 / scl) <= small.max(ULP * tst2)
}
