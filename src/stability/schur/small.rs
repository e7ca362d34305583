//! The small pieces of the Hessenberg QR: Householder reflectors of order ≤ 3, the
//! standardisation of a 2×2 block, plane rotations, and the double-shift (Francis) QR for small
//! active blocks (LAPACK's `dlarfg`, `dlanv2` and `dlahqr`: Anderson et al., LAPACK Users'
//! Guide, 3rd ed., 1999; the deflation criterion of Ahues & Tisseur, LAPACK Working Note 122,
//! 1997).

use super::Square;

/// Unit roundoff as LAPACK's `dlamch('P')`.
pub(super) const ULP: f64 = f64::EPSILON;
/// Smallest normal number (`dlamch('S')`).
pub(super) const SAFE_MIN: f64 = f64::MIN_POSITIVE;
/// Iterations between exceptional shifts in the double-shift QR (LAPACK's `KEXSH`).
const EXCEPTIONAL_EVERY: usize = 10;

/// The Householder reflector `H = I − τ [1; w][1; w]ᵀ` with `H [α; x] = [β; 0]`: returns
/// `(τ, β)` and overwrites `x` with `w` (`dlarfg`; `τ = 0`, `β = α` when `x = 0`). The norm is
/// a plain square root of the sum of squares where no square can overflow or underflow, and
/// a chain of `hypot` otherwise.
pub(super) fn reflector(alpha: f64, x: &mut [f64]) -> (f64, f64) {
    const SAFE: std::ops::RangeInclusive<f64> = 1e-150..=1e150;
    let squares = x.iter().map(|v| v * v).sum::<f64>() + alpha * alpha;
    let plain = x
        .iter()
        .chain([&alpha])
        .all(|v| *v == 0.0 || SAFE.contains(&v.abs()));
    let xnorm_zero = x.iter().all(|v| *v == 0.0);
    if xnorm_zero {
        return (0.0, alpha);
    }
    let norm = if plain {
        squares.sqrt()
    } else {
        x.iter().fold(alpha.abs(), |s, &v| s.hypot(v))
    };
    let beta = -norm.copysign(alpha);
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    x.iter_mut().for_each(|v| *v *= scale);
    (tau, beta)
}

/// The Schur factorisation of a real 2×2 block, `[a b; c d] = [cs −sn; sn cs] [a' b'; c' d']
/// [cs sn; −sn cs]`, in standard form: `c' = 0` (real eigenvalues `a'`, `d'`) or `a' = d'`
/// with `b' c' < 0` (the pair `a' ± i √(|b'| |c'|)`) (`dlanv2`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Standard2x2 {
    /// The standardised block `[a, b, c, d]`.
    pub block: [f64; 4],
    /// Eigenvalues `(re, im)`, the one with the positive imaginary part first.
    pub eigenvalues: [(f64, f64); 2],
    /// The rotation `(cs, sn)`.
    pub rotation: (f64, f64),
}

/// Standardises `[a b; c d]` (see [`Standard2x2`]).
pub(super) fn standardise(a: f64, b: f64, c: f64, d: f64) -> Standard2x2 {
    const MULTPL: f64 = 4.0;
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let (mut cs, mut sn);
    if c == 0.0 {
        (cs, sn) = (1.0, 0.0);
    } else if b == 0.0 {
        // Swap rows and columns.
        (cs, sn) = (0.0, 1.0);
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
        (cs, sn) = (1.0, 0.0);
    } else {
        let temp = a - d;
        let p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let z = p / scale * p + bcmax / scale * bcmis;
        if z >= MULTPL * ULP {
            // Real eigenvalues: make the block upper triangular.
            let z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= bcmax / z * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or nearly equal real eigenvalues: make the diagonal equal.
            let sigma = b + c;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * sigma.signum();
            let (aa, bb) = (a * cs + b * sn, -a * sn + b * cs);
            let (cc, dd) = (c * cs + d * sn, -c * sn + d * cs);
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let mean = 0.5 * (a + d);
            a = mean;
            d = mean;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues after all: reduce to upper triangular.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        let p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = mean + p;
                        d = mean - p;
                        b -= c;
                        c = 0.0;
                        let (cs1, sn1) = (sab * tau, sac * tau);
                        (cs, sn) = (cs * cs1 - sn * sn1, cs * sn1 + sn * cs1);
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    (cs, sn) = (-sn, cs);
                }
            }
        }
    }
    let im = if c == 0.0 {
        0.0
    } else {
        b.abs().sqrt() * c.abs().sqrt()
    };
    Standard2x2 {
        block: [a, b, c, d],
        eigenvalues: [(a, im), (d, -im)],
        rotation: (cs, sn),
    }
}

/// [`standardise`] of the 2×2 block of `m` at `(p, p)`.
pub(super) fn standardise_at(m: &Square, p: usize) -> Standard2x2 {
    standardise(m[(p, p)], m[(p, p + 1)], m[(p + 1, p)], m[(p + 1, p + 1)])
}

/// Applies the plane rotation `(x, y) ← (cs x + sn y, cs y − sn x)` elementwise (`drot`).
pub(super) fn rotate(x: &mut [f64], y: &mut [f64], (cs, sn): (f64, f64)) {
    for (x, y) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*x, *y);
        *x = cs * a + sn * b;
        *y = cs * b - sn * a;
    }
}

/// Rotates rows `r` and `r + 1` of `m` over the columns `cols`.
pub(super) fn rotate_rows(m: &mut Square, r: usize, cols: std::ops::Range<usize>, g: (f64, f64)) {
    for j in cols {
        let (a, b) = (m[(r, j)], m[(r + 1, j)]);
        m[(r, j)] = g.0 * a + g.1 * b;
        m[(r + 1, j)] = g.0 * b - g.1 * a;
    }
}

/// Rotates columns `c` and `c + 1` of `m` over the rows `rows`.
pub(super) fn rotate_columns(
    m: &mut Square,
    c: usize,
    rows: std::ops::Range<usize>,
    g: (f64, f64),
) {
    let (x, y) = m.two_columns(c, rows);
    rotate(x, y, g);
}

/// Writes the standardised 2×2 block at `(p, p)` of the quasi-triangular `t` back, with its
/// rotation applied to the rest of the rows `p, p+1` (columns `p+2..cols_end`) and columns
/// (rows `rows_start..p`), and to the columns `p, p+1` of `z`; returns its eigenvalues.
pub(super) fn standardise_in_place(
    t: &mut Square,
    z: Option<&mut Square>,
    p: usize,
    rows_start: usize,
    cols_end: usize,
) -> [(f64, f64); 2] {
    let s = standardise_at(t, p);
    t[(p, p)] = s.block[0];
    t[(p, p + 1)] = s.block[1];
    t[(p + 1, p)] = s.block[2];
    t[(p + 1, p + 1)] = s.block[3];
    if cols_end > p + 2 {
        rotate_rows(t, p, p + 2..cols_end, s.rotation);
    }
    if p > rows_start {
        rotate_columns(t, p, rows_start..p, s.rotation);
    }
    if let Some(z) = z {
        let n = z.n;
        rotate_columns(z, p, 0..n, s.rotation);
    }
    s.eigenvalues
}

/// Applies the reflector `I − τ [1; v₂; v₃][1; v₂; v₃]ᵀ` (or its order-2 form when `v.len()`
/// is 2) from the right to the columns `c..c+v.len()` of `m` over `rows`.
pub(super) fn reflect_columns(
    m: &mut Square,
    c: usize,
    rows: std::ops::Range<usize>,
    tau: f64,
    v: &[f64],
) {
    let ld = m.n;
    let (first, rest) = m.data[c * ld..].split_at_mut(ld);
    let (second, rest) = rest.split_at_mut(ld);
    let (x, y) = (&mut first[rows.clone()], &mut second[rows.clone()]);
    if v.len() == 3 {
        let w = &mut rest[rows.start..rows.end];
        for ((x, y), w) in x.iter_mut().zip(y.iter_mut()).zip(w.iter_mut()) {
            let sum = tau * (*x + v[1] * *y + v[2] * *w);
            *x -= sum;
            *y -= sum * v[1];
            *w -= sum * v[2];
        }
    } else {
        for (x, y) in x.iter_mut().zip(y.iter_mut()) {
            let sum = tau * (*x + v[1] * *y);
            *x -= sum;
            *y -= sum * v[1];
        }
    }
}

/// Applies the same reflector as [`reflect_columns`] from the left to the rows `r..r+v.len()`
/// of `m` over `cols`.
pub(super) fn reflect_rows(
    m: &mut Square,
    r: usize,
    cols: std::ops::Range<usize>,
    tau: f64,
    v: &[f64],
) {
    let ld = m.n;
    for j in cols {
        let col = &mut m.data[j * ld + r..j * ld + r + v.len()];
        let sum = tau
            * col
                .iter()
                .zip(v)
                .enumerate()
                .map(|(i, (x, w))| if i == 0 { *x } else { x * w })
                .sum::<f64>();
        col[0] -= sum;
        for (x, w) in col.iter_mut().zip(v).skip(1) {
            *x -= sum * w;
        }
    }
}

/// The double-shift QR (Francis; LAPACK's `dlahqr`) on the active block `lo..hi` of the upper
/// Hessenberg `h`: eigenvalues into `wr[lo..hi]`, `wi[lo..hi]` (complex pairs adjacent, positive
/// imaginary part first). With `want_t` the whole of `h` is updated to the real Schur form
/// (otherwise only what the eigenvalues need); the orthogonal factor is accumulated into `z`'s
/// columns. Returns how many eigenvalues at the top of the block did not converge in
/// `30 max(10, hi − lo)` iterations (0 on success; those rows keep a Hessenberg block).
pub(super) fn double_shift_qr(
    h: &mut Square,
    mut z: Option<&mut Square>,
    want_t: bool,
    lo: usize,
    hi: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> usize {
    let n = h.n;
    if lo >= hi {
        return 0;
    }
    if lo + 1 == hi {
        wr[lo] = h[(lo, lo)];
        wi[lo] = 0.0;
        return 0;
    }
    for j in lo..hi.saturating_sub(3) {
        h[(j + 2, j)] = 0.0;
        h[(j + 3, j)] = 0.0;
    }
    if lo + 3 <= hi {
        h[(hi - 1, hi - 3)] = 0.0;
    }
    let nh = hi - lo;
    let small = SAFE_MIN * (nh as f64 / ULP);
    // Rows/columns the transformations are applied to.
    let (mut i1, mut i2) = (0, n);
    let max_iterations = 30 * nh.max(10);
    let mut since_deflation = 0;
    let mut i = hi - 1;
    loop {
        let mut l = lo;
        let mut converged = false;
        for _ in 0..=max_iterations {
            let mut k = i;
            while k > l {
                if negligible_subdiagonal(h, k, lo, hi, small) {
                    break;
                }
                k -= 1;
            }
            l = k;
            if l > lo {
                h[(l, l - 1)] = 0.0;
            }
            if l + 1 >= i {
                converged = true;
                break;
            }
            since_deflation += 1;
            if !want_t {
                i1 = l;
                i2 = i + 1;
            }
            let shifts = francis_shifts(h, l, i, since_deflation);
            let (m, v) = two_small_subdiagonals(h, l, i, shifts);
            let mut v = v;
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for (r, x) in v.iter_mut().enumerate().take(nr) {
                        *x = h[(k + r, k - 1)];
                    }
                }
                let (tau, beta) = reflector(v[0], &mut v[1..nr]);
                if k > m {
                    h[(k, k - 1)] = beta;
                    h[(k + 1, k - 1)] = 0.0;
                    if k + 1 < i {
                        h[(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    // Not H(k, k−1) = −H(k, k−1): this survives an underflowed v (dlahqr).
                    h[(k, k - 1)] *= 1.0 - tau;
                }
                let w = [1.0, v[1], v[2]];
                reflect_rows(h, k, k..i2, tau, &w[..nr]);
                reflect_columns(h, k, i1..(k + 4).min(i + 1), tau, &w[..nr]);
                if let Some(z) = z.as_deref_mut() {
                    let rows = z.n;
                    reflect_columns(z, k, 0..rows, tau, &w[..nr]);
                }
            }
        }
        if !converged {
            return i + 1 - lo;
        }
        if l == i {
            wr[i] = h[(i, i)];
            wi[i] = 0.0;
        } else {
            let (rows_start, cols_end) = if want_t { (0, n) } else { (i - 1, i + 1) };
            let e = standardise_in_place(h, z.as_deref_mut(), i - 1, rows_start, cols_end);
            (wr[i - 1], wi[i - 1]) = e[0];
            (wr[i], wi[i]) = e[1];
        }
        since_deflation = 0;
        if l <= lo {
            return 0;
        }
        i = l - 1;
    }
}

/// Whether `h[k, k−1]` may be set to zero: below `small`, or small next to its neighbours on
/// the diagonal and, by the Ahues–Tisseur test, harmless to the eigenvalues of the 2×2 block
/// at `k − 1` (`lo..hi` is the active block).
pub(super) fn negligible_subdiagonal(
    h: &Square,
    k: usize,
    lo: usize,
    hi: usize,
    small: f64,
) -> bool {
    let sub = h[(k, k - 1)].abs();
    if sub <= small {
        return true;
    }
    let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
    if tst == 0.0 {
        if k >= lo + 2 {
            tst += h[(k - 1, k - 2)].abs();
        }
        if k + 1 < hi {
            tst += h[(k + 1, k)].abs();
        }
    }
    if sub > ULP * tst {
        return false;
    }
    let sup = h[(k - 1, k)].abs();
    let (ab, ba) = (sub.max(sup), sub.min(sup));
    let diff = (h[(k - 1, k - 1)] - h[(k, k)]).abs();
    let (aa, bb) = (h[(k, k)].abs().max(diff), h[(k, k)].abs().min(diff));
    let s = aa + ab;
    ba * (ab / s) <= small.max(ULP * (bb * (aa / s)))
}

/// A double shift `(re₁, im₁, re₂, im₂)` for the active block `l..=i`: the eigenvalues of the
/// trailing 2×2 (two equal real shifts, at the eigenvalue nearer `h[i, i]`, if they are real),
/// or an exceptional shift every [`EXCEPTIONAL_EVERY`] iterations without deflation.
fn francis_shifts(h: &Square, l: usize, i: usize, since_deflation: usize) -> [f64; 4] {
    let (h11, h12, h21, h22) = if since_deflation.is_multiple_of(2 * EXCEPTIONAL_EVERY) {
        let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
        let a = 0.75 * s + h[(i, i)];
        (a, -0.4375 * s, s, a)
    } else if since_deflation.is_multiple_of(EXCEPTIONAL_EVERY) {
        let s = h[(l + 1, l)].abs() + h[(l + 2, l + 1)].abs();
        let a = 0.75 * s + h[(l, l)];
        (a, -0.4375 * s, s, a)
    } else {
        (h[(i - 1, i - 1)], h[(i - 1, i)], h[(i, i - 1)], h[(i, i)])
    };
    let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
    if s == 0.0 {
        return [0.0; 4];
    }
    let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
    let tr = 0.5 * (h11 + h22);
    let det = (h11 - tr) * (h22 - tr) - h12 * h21;
    let disc = det.abs().sqrt();
    if det >= 0.0 {
        [tr * s, disc * s, tr * s, -disc * s]
    } else {
        let (a, b) = (tr + disc, tr - disc);
        let r = if (a - h22).abs() <= (b - h22).abs() {
            a * s
        } else {
            b * s
        };
        [r, 0.0, r, 0.0]
    }
}

/// Where the double-shift step may start (the lowest `m` in `l..=i−2` whose two subdiagonals
/// make the step's first reflector negligible above it), with the scaled first column of
/// `(H − s₁)(H − s₂)` at row `m`.
fn two_small_subdiagonals(h: &Square, l: usize, i: usize, s: [f64; 4]) -> (usize, [f64; 3]) {
    let [rt1r, rt1i, rt2r, rt2i] = s;
    let mut m = i - 2;
    loop {
        let h21 = h[(m + 1, m)];
        let scale = (h[(m, m)] - rt2r).abs() + rt2i.abs() + h21.abs();
        let h21s = h21 / scale;
        let mut v = [
            h21s * h[(m, m + 1)] + (h[(m, m)] - rt1r) * ((h[(m, m)] - rt2r) / scale)
                - rt1i * (rt2i / scale),
            h21s * (h[(m, m)] + h[(m + 1, m + 1)] - rt1r - rt2r),
            h21s * h[(m + 2, m + 1)],
        ];
        let norm = v[0].abs() + v[1].abs() + v[2].abs();
        v.iter_mut().for_each(|x| *x /= norm);
        if m == l {
            return (m, v);
        }
        let h00 = h[(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
        let h11 =
            v[0].abs() * (h[(m - 1, m - 1)].abs() + h[(m, m)].abs() + h[(m + 1, m + 1)].abs());
        if h00 <= ULP * h11 {
            return (m, v);
        }
        m -= 1;
    }
}
