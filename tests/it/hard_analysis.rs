//! Numerically hard cases of the analysis, each against an independent high-precision
//! reference: very many neighbours (h/Δx = 8 in 3D, tens of thousands of lattice terms) against
//! double-double sums; spacings exactly on the kernels' breakpoints and at the edge of the
//! support, and stresses from 0 to |s| = 10, against exact rational arithmetic.
//! (k → 0 and the leapfrog at ωΔt = 2 are in tests/it/stability/ (long_waves, leapfrog_steps).)

use num_rational::BigRational;
use num_traits::ToPrimitive;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::poly::{Piecewise, Rational};
use sphstab::stability::dispersion::{LatticeDispersion, Modal, Sym3};

/// A double-double number `hi + lo` (|lo| ≤ ulp(hi)/2): about 106 bits, from error-free
/// transformations (Knuth's two-sum, the fused multiply-add product; Dekker 1971).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The rational `x` to double-double (hi rounded, lo the rounded remainder).
    fn from_rational(x: &Rational) -> Dd {
        let hi = x.to_f64().unwrap();
        let rest = x - BigRational::from_float(hi).unwrap();
        Dd {
            hi,
            lo: rest.to_f64().unwrap(),
        }
    }

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd {
            hi: s,
            lo: (a - (s - bb)) + (b - bb),
        }
    }

    fn normalised(hi: f64, lo: f64) -> Dd {
        let s = hi + lo;
        Dd {
            hi: s,
            lo: lo - (s - hi),
        }
    }

    fn add(self, o: Dd) -> Dd {
        let s = Dd::two_sum(self.hi, o.hi);
        let t = Dd::two_sum(self.lo, o.lo);
        let u = Dd::normalised(s.hi, s.lo + t.hi);
        Dd::normalised(u.hi, u.lo + t.lo)
    }

    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p) + (self.hi * o.lo + self.lo * o.hi);
        Dd::normalised(p, e)
    }

    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.hi / o.hi;
        Dd::normalised(q1, q2).add(Dd::from(q3))
    }

    /// One Newton step on the f64 root doubles its 53 bits.
    fn sqrt(self) -> Dd {
        let s = Dd::from(self.hi.sqrt());
        s.add(self.sub(s.mul(s)).div(s.add(s)))
    }

    fn abs(self) -> Dd {
        if self.hi < 0.0 { self.neg() } else { self }
    }
}

/// A kernel derivative's pieces with double-double Taylor coefficients about both ends of
/// each piece (exact rationals rounded to double-double), evaluated by Horner's rule about the
/// nearer end as the library does, so that values near the support keep their relative
/// accuracy (an expansion in powers of q loses ~50 of double-double's 106 bits at q = 3 − 10⁻¹²).
struct DdPiecewise {
    /// `(lo, hi, coefficients about lo, coefficients about hi)`, constant first.
    pieces: Vec<(f64, f64, Vec<Dd>, Vec<Dd>)>,
}

/// A value and the scale of its f64 evaluation error: `Σ|cᵢ||t|ⁱ` (Horner's condition, Higham
/// eq. 5.3) plus `r |p'(r)|` (the rounding of r itself).
#[derive(Clone, Copy)]
struct Valued {
    v: Dd,
    scale: f64,
}

impl DdPiecewise {
    fn new(p: &Piecewise) -> Self {
        let about = |poly: &sphstab::poly::Poly, x0: &Rational| -> Vec<Dd> {
            poly.taylor_at(x0)
                .coeffs()
                .iter()
                .map(Dd::from_rational)
                .collect()
        };
        DdPiecewise {
            pieces: p
                .pieces()
                .map(|piece| {
                    (
                        piece.lo.to_f64().unwrap(),
                        piece.hi.to_f64().unwrap(),
                        about(piece.poly, piece.lo),
                        about(piece.poly, piece.hi),
                    )
                })
                .collect(),
        }
    }

    /// The value at `r` (zero outside the support). Comparing `r.hi` with the breakpoints
    /// decides the piece; within an ulp of a breakpoint the pieces agree (every kernel here
    /// is at least C²).
    fn eval(&self, r: Dd) -> Valued {
        let Some((lo, hi, c_lo, c_hi)) = self
            .pieces
            .iter()
            .find(|(lo, hi, ..)| *lo <= r.hi && r.hi < *hi)
        else {
            return Valued {
                v: Dd::ZERO,
                scale: 0.0,
            };
        };
        let (x0, c) = if r.hi - lo <= hi - r.hi {
            (*lo, c_lo)
        } else {
            (*hi, c_hi)
        };
        let t = r.sub(Dd::from(x0));
        let v = c.iter().rev().fold(Dd::ZERO, |acc, &ci| acc.mul(t).add(ci));
        let ta = t.hi.abs();
        let horner = c.iter().rev().fold(0.0, |acc, ci| acc * ta + ci.hi.abs());
        let slope = c
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (i, ci)| acc * ta + i as f64 * ci.hi.abs());
        Valued {
            v,
            scale: horner + r.hi * slope,
        }
    }
}

/// `e^{iπm/32}` for m = 0..64 in double-double: `cos(π/32)` by four half-angle steps from
/// `cos(π/2) = 0` (`cos(θ/2) = √((1 + cos θ)/2)`, `sin(θ/2) = sin θ / (2 cos(θ/2))`), then
/// complex powers.
fn half_angle_table() -> Vec<(Dd, Dd)> {
    let (mut c, mut s) = (Dd::ZERO, Dd::from(1.0));
    // The quarter turns are exact, as the library's `sin_cos_pi` makes them.
    let exact = |m: usize| match m {
        0 => Some((1.0, 0.0)),
        16 => Some((0.0, 1.0)),
        32 => Some((-1.0, 0.0)),
        48 => Some((0.0, -1.0)),
        _ => None,
    };
    for _ in 0..4 {
        let c_half = Dd::from(1.0).add(c).mul(Dd::from(0.5)).sqrt();
        s = s.div(c_half.add(c_half));
        c = c_half;
    }
    let mut table = vec![(Dd::from(1.0), Dd::ZERO)];
    for m in 1..64 {
        let (re, im) = table[m - 1];
        table.push(match exact(m) {
            Some((re, im)) => (Dd::from(re), Dd::from(im)),
            None => (re.mul(c).sub(im.mul(s)), re.mul(s).add(im.mul(c))),
        });
    }
    table
}

/// `(sin φ, sin²(φ/2))` for the phase `φ = πj/16` from the half angle `e^{iπj/32}`.
fn phase(table: &[(Dd, Dd)], j: i64) -> (Dd, Dd) {
    let (c, s) = table[j.rem_euclid(64) as usize];
    (Dd::from(2.0).mul(s).mul(c), s.mul(s))
}

/// `M₁` and `M₂` in double-double with two scales of each entry's f64 round-off: `Σ|terms|`
/// (`_abs`, the summation's), and the same with each kernel factor replaced by its evaluation
/// scale (`_cond`, [`Valued`]: what bounds the terms themselves near an interior root).
struct Reference {
    m1: [[Dd; 3]; 3],
    m2: [[Dd; 3]; 3],
    m1_abs: Sym3,
    m2_abs: Sym3,
    m1_cond: Sym3,
    m2_cond: Sym3,
}

/// The lattices with unit primitive vectors: chain, square, simple cubic.
fn hypercubic(dim: usize) -> LatticeName {
    [LatticeName::Chain, LatticeName::Square, LatticeName::Sc][dim - 1]
}

/// [`Reference`] (σ-free: `M₁`, `M₂` are invariant under a rescaling of the kernel) on the
/// hypercubic lattice of dimension `dim` at spacing q, summed over every lattice vector in
/// double-double, at the wavevector `k = (π/16)(c₀, c₁, c₂)`/Δx with integer c (phase
/// `k·R = (π/16) Σ cᵢnᵢ`). `x = n q` is exact in double-double, `r` correct to ~10⁻³².
fn reference(kernel: &Kernel, dim: usize, q: f64, c: [i64; 3]) -> Reference {
    let f = [0, 1, 2].map(|k| DdPiecewise::new(kernel.exact(k)));
    let support = kernel.exact(0).end().to_f64().unwrap();
    let reach = (support / q).floor() as i64;
    let span = |axis: usize| if axis < dim { -reach..=reach } else { 0..=0 };
    let table = half_angle_table();
    let mut wsum = f[0].eval(Dd::ZERO).v;
    let mut g = [Dd::ZERO; 3];
    let mut h = [[Dd::ZERO; 3]; 3];
    let (mut g_abs, mut g_cond) = ([0.0; 3], [0.0; 3]);
    let (mut h_abs, mut h_cond) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for n0 in span(0) {
        for n1 in span(1) {
            for n2 in span(2) {
                let n = [n0, n1, n2];
                if n == [0, 0, 0] {
                    continue;
                }
                let x = n.map(|ni| Dd::from(ni as f64).mul(Dd::from(q)));
                let r2 = x.iter().fold(Dd::ZERO, |acc, xi| acc.add(xi.mul(*xi)));
                let r = r2.sqrt();
                if r.hi >= support {
                    continue;
                }
                let (w, dw, d2w) = (f[0].eval(r), f[1].eval(r), f[2].eval(r));
                wsum = wsum.add(w.v);
                // The half shell: first nonzero coordinate positive.
                if n.iter().find(|&&v| v != 0).is_some_and(|&v| v < 0) {
                    continue;
                }
                let (sn, s2) = phase(&table, c[0] * n0 + c[1] * n1 + c[2] * n2);
                let dw_r = dw.v.div(r);
                let dw_r_scale = dw.scale / r.hi;
                for i in 0..dim {
                    let gi = sn.mul(dw_r).mul(x[i]);
                    g[i] = g[i].add(gi);
                    g_abs[i] += gi.abs().hi;
                    g_cond[i] += sn.hi.abs() * dw_r_scale * x[i].hi.abs();
                    for j in 0..dim {
                        let nn = x[i].mul(x[j]).div(r2);
                        let id = Dd::from(if i == j { 1.0 } else { 0.0 });
                        let t = s2.mul(d2w.v.mul(nn).add(dw_r.mul(id.sub(nn))));
                        h[i][j] = h[i][j].add(t);
                        h_abs[i][j] += t.abs().hi;
                        h_cond[i][j] +=
                            s2.hi * (d2w.scale * nn.hi.abs() + dw_r_scale * id.sub(nn).hi.abs());
                    }
                }
            }
        }
    }
    let mor = Dd::from(1.0).div(wsum);
    let mut out = Reference {
        m1: [[Dd::ZERO; 3]; 3],
        m2: [[Dd::ZERO; 3]; 3],
        m1_abs: [[0.0; 3]; 3],
        m2_abs: [[0.0; 3]; 3],
        m1_cond: [[0.0; 3]; 3],
        m2_cond: [[0.0; 3]; 3],
    };
    for i in 0..3 {
        for j in 0..3 {
            out.m1[i][j] = Dd::from(4.0).mul(mor).mul(mor).mul(g[i]).mul(g[j]);
            out.m2[i][j] = Dd::from(8.0).mul(mor).mul(h[i][j]);
            out.m1_abs[i][j] = 4.0 * mor.hi * mor.hi * g_abs[i] * g_abs[j];
            out.m2_abs[i][j] = 8.0 * mor.hi * h_abs[i][j];
            out.m1_cond[i][j] = 4.0 * mor.hi * mor.hi * g_cond[i] * g_cond[j];
            out.m2_cond[i][j] = 8.0 * mor.hi * h_cond[i][j];
        }
    }
    out
}

/// Largest `|library − reference| / scale` over the entries (both must vanish where the scale
/// does).
fn scaled_error(lib: &Sym3, reference: &[[Dd; 3]; 3], scale: &Sym3) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let diff = Dd::from(lib[i][j]).sub(reference[i][j]).hi.abs();
            if scale[i][j] > 0.0 {
                worst = worst.max(diff / scale[i][j]);
            } else {
                assert_eq!(diff, 0.0, "entry ({i},{j}) should vanish");
            }
        }
    }
    worst
}

fn polynomial_kernels() -> impl Iterator<Item = KernelName> {
    KernelName::ALL
        .into_iter()
        .filter(|n| *n != KernelName::Gaussian)
}

fn wavevector(c: [i64; 3]) -> [f64; 3] {
    c.map(|ci| ci as f64 * std::f64::consts::PI / 16.0)
}

#[test]
fn lattice_sums_at_h_over_dx_8_in_3d_match_a_double_double_sum_to_round_off() {
    // h/Δx = 8 on the simple cubic lattice: 17 070 lattice terms for support 2h, 33 370 for
    // 2.5h and 57 746 for 3h.
    let q = 1.0 / 8.0;
    let lattice = Lattice::new(LatticeName::Sc);
    let ks: [[i64; 3]; 5] = [[1, 0, 0], [2, 1, 0], [3, 2, 1], [8, 8, 0], [16, 16, 16]];
    for name in polynomial_kernels() {
        let kernel = Kernel::new(name, 3).unwrap();
        let disp = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
        for c in ks {
            let Modal { m1, m2, .. } = disp.modal(&wavevector(c));
            let r = reference(&kernel, 3, q, c);
            let e1 = scaled_error(&m1, &r.m1, &r.m1_abs);
            let e2 = scaled_error(&m2, &r.m2, &r.m2_abs);
            println!(
                "{name} k = {c:?}·π/16: {} terms, error/Σ|terms| M1 {e1:.2e} M2 {e2:.2e}",
                disp.neighbours()
            );
            // Round-off budget: each term carries a few ulps from the kernel pieces (the
            // expanded Wendland polynomials cancel near the support) and the half-angle
            // phases; the compensated sum adds about ε. Measured: at most 8ε in M₁ and 13ε in
            // M₂, so 24ε ≈ 5.3e-15. A plain running sum fails this: it gave 53ε in M₁ (from
            // ρ0's 1.7·10⁴ positive terms, squared in (m/ρ0)²), and can reach (n−1)ε.
            let tol = 24.0 * f64::EPSILON;
            assert!(
                e1 <= tol && e2 <= tol,
                "{name} k = {c:?}·π/16: M1 error {e1:.2e}, M2 error {e2:.2e} of Σ|terms| > {tol:.1e}"
            );
        }
    }
}

/// Spacings that put lattice vectors exactly on a breakpoint of the kernel's pieces: `b/n` for
/// every interior breakpoint and the support `b`, n = 1..=3 (e.g. 1, 1/2, 1/3, 2, 2/3 for the
/// cubic spline), rounded to f64 (the reference then sums at the rounded q).
fn breakpoint_spacings(kernel: &Kernel) -> Vec<f64> {
    let mut q: Vec<f64> = kernel
        .exact(0)
        .breaks()
        .iter()
        .skip(1)
        .flat_map(|b| (1..=3).map(move |n| b.to_f64().unwrap() / f64::from(n)))
        .filter(|&q| q >= 0.3)
        .collect();
    q.sort_by(f64::total_cmp);
    q.dedup();
    q
}

/// Stresses from −10 to 10 through 0 and the smallest subnormal.
const STRESSES: [f64; 9] = [-10.0, -1.0, -1e-300, 0.0, 5e-324, 1e-300, 0.1, 1.0, 10.0];

#[test]
fn dynamical_matrix_on_breakpoint_spacings_and_stresses_up_to_10_matches_double_double() {
    let ks: [[i64; 3]; 3] = [[1, 0, 0], [5, 3, 0], [16, 16, 16]];
    let (mut cases, mut worst) = (0, 0.0f64);
    for dim in 1..=3 {
        let lattice = Lattice::new(hypercubic(dim));
        for name in polynomial_kernels() {
            let kernel = Kernel::new(name, dim).unwrap();
            for q in breakpoint_spacings(&kernel) {
                let disp = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
                for c in ks {
                    let modal = disp.modal(&wavevector(c));
                    let r = reference(&kernel, dim, q, c);
                    for s in STRESSES {
                        // D = (1 + 2s) M₁ − s M₂ with the entrywise scale of its round-off.
                        let mut d = [[Dd::ZERO; 3]; 3];
                        let mut scale = [[0.0; 3]; 3];
                        for i in 0..3 {
                            for j in 0..3 {
                                d[i][j] = Dd::from(1.0 + 2.0 * s)
                                    .mul(r.m1[i][j])
                                    .sub(Dd::from(s).mul(r.m2[i][j]));
                                scale[i][j] = (1.0 + 2.0 * s).abs() * r.m1_cond[i][j]
                                    + s.abs() * r.m2_cond[i][j];
                            }
                        }
                        let lib = modal.at_stress(s);
                        assert!(lib.iter().flatten().all(|x| x.is_finite()));
                        let e = scaled_error(&lib, &d, &scale);
                        // The scale is the terms' evaluation condition (Horner's a-priori
                        // bound is γ₂ₙ ≈ 2nε of it, n ≤ 12 coefficients, a worst case that
                        // assumes every rounding aligned); the measured worst is 0.3ε, so 4ε
                        // leaves 13× and still fails a lost or doubled lattice vector on the
                        // breakpoint shell (O(1) of the scale unless its W'' vanishes there).
                        assert!(
                            e <= 4.0 * f64::EPSILON,
                            "{name} {}D q = {q} k = {c:?}·π/16 s = {s}: error {e:.2e} of the scale",
                            dim
                        );
                        cases += 1;
                        worst = worst.max(e);
                    }
                }
            }
        }
    }
    println!(
        "{cases} cases, worst error {:.1}ε of the scale",
        worst / f64::EPSILON
    );
}

#[test]
fn at_the_edge_of_the_support_the_dynamical_matrix_keeps_full_relative_accuracy() {
    // Nearest neighbours at q = R(1 − 2⁻ᵖ) just inside the support R: every kernel value there
    // is a power of the gap δ = R 2⁻ᵖ, tiny but exact in the pieces' expansion about R. Only
    // the axis neighbours are inside (√2 q > R), so each entry of D is one product with no
    // cancellation and must be accurate relative to itself: 32ε (the terms' ulps). Expanded in
    // powers of q the same pieces would lose everything: ε·Σ|cᵢ|Rⁱ/δ³ ≫ 1 for p = 20.
    for dim in 1..=3 {
        let lattice = Lattice::new(hypercubic(dim));
        for name in polynomial_kernels() {
            let kernel = Kernel::new(name, dim).unwrap();
            let support = kernel.support();
            for p in [10, 20, 40] {
                let q = support * (1.0 - 2f64.powi(-p));
                let disp = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
                assert_eq!(disp.neighbours(), 2 * dim, "{name} q = {q}");
                for c in [[1, 0, 0], [5, 3, 1]] {
                    let modal = disp.modal(&wavevector(c));
                    let r = reference(&kernel, dim, q, c);
                    for (lib, reference, part) in
                        [(&modal.m1, &r.m1, "M1"), (&modal.m2, &r.m2, "M2")]
                    {
                        for i in 0..dim {
                            let want = reference[i][i];
                            if want.hi == 0.0 {
                                // g ⊥ axis i (k along another axis): zero in both.
                                assert_eq!(lib[i][i], 0.0, "{name} {dim}D {part}[{i}][{i}]");
                                continue;
                            }
                            let rel = Dd::from(lib[i][i]).sub(want).hi.abs() / want.hi.abs();
                            assert!(
                                rel <= 32.0 * f64::EPSILON,
                                "{name} {dim}D q = R(1 − 2^-{p}) k = {c:?}·π/16: {part}[{i}][{i}] \
                                 = {:e}, reference {:e}, relative error {rel:.2e}",
                                lib[i][i],
                                want.hi
                            );
                        }
                    }
                }
            }
        }
    }
}
