//! Claims about the linear stability analysis (`sphstab::stability`): the closed-form dynamical
//! matrix `D(k) = (1 + 2s) M₁ − s M₂`, its eigen-solves, the leapfrog amplification, the chain's
//! symbolic form, onset intervals and critical stresses, k-sample sets and growth maps.
//!
//! Expected values come from independent derivations, never from the code under test:
//! - a second method: the SPH equations written out here for a finite periodic block of particles
//!   (summation density with self term, linear equation of state with background stress,
//!   symmetric momentum equation or the paper's EQ 11 form, minimum-image pair search), their
//!   force-constant matrix by finite differences, and its Bloch transform;
//! - lattice sums written here over the tests' own lattices (primitive vectors from
//!   docs/conventions.md and shell enumeration, tests/common/lattice.rs);
//! - hand derivations (worked in the comments), Poisson summation of the cubic B-spline's Fourier
//!   transform, closed-form leapfrog roots, brute-force bisections over the stress.
//!
//! Units and conventions are those of docs/conventions.md: h = c = 1, σ > 0 in tension, q = Δx/h,
//! m = Δx^d, k in units of 1/Δx.

// Index loops mirror the matrix formulas (D_ij, Φ_(i,a),(j,b)) they implement.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{PI, TAU};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::common;

use common::Rng;
use common::lattice::{
    cubic_point_group, dispersion, dot, frobenius, kernel, max_abs, max_diff, nalgebra_eigenvalues,
    norm, shell,
};
use proptest::prelude::*;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::poly::{Rational, int, rat, to_f64};
use sphstab::stability::dispersion::{LatticeDispersion, Sym3};
use sphstab::stability::eigen::{self, Branch};
use sphstab::stability::{ksamples, leapfrog, map, onset, symbolic};

const EPS: f64 = f64::EPSILON;

// ---------------------------------------------------------------------------------------------
// Shared helpers
// ---------------------------------------------------------------------------------------------

fn polynomial_kernels() -> impl Iterator<Item = KernelName> {
    KernelName::ALL
        .into_iter()
        .filter(|k| *k != KernelName::Gaussian)
}

fn faer_eigenvalues(a: &Sym3, d: usize) -> Vec<f64> {
    let mut e = eigen::eigenvalues_faer(a, d).expect("faer converges");
    e.sort_by(f64::total_cmp);
    e
}

// ---------------------------------------------------------------------------------------------
// Lattice sums over the own lattice description (docs/conventions.md; tests/common/lattice.rs)
// ---------------------------------------------------------------------------------------------

/// One lattice vector's data for the sums: `R` (units of Δx), `∇W`, `∇∇W`.
struct Term {
    r: Vec3,
    grad: Vec3,
    hess: Sym3,
}

/// Lattice sums of `kernel` on `lattice` at spacing q, computed here from docs/conventions.md's
/// definitions: `m = q^d`, `ρ0 = m (W(0) + Σ_R W(|R| q))`.
struct Sums {
    dim: usize,
    mor: f64,
    rho0: f64,
    r_max: f64,
    terms: Vec<Term>,
}

fn sums(kern: &Kernel, l: LatticeName, q: f64) -> Sums {
    let d = l.dim();
    let mut w = kern.radial(0.0, 1.0).w;
    let mut terms = Vec::new();
    let mut r_max: f64 = 0.0;
    for r in shell(l, kern.support() / q) {
        let x = r.map(|c| c * q);
        let dist = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let v = kern.radial(dist, 1.0);
        w += v.w;
        let n = x.map(|c| c / dist);
        let mut hess = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                let id = if i == j { 1.0 } else { 0.0 };
                hess[i][j] = v.d2w * n[i] * n[j] + v.dw / dist * (id - n[i] * n[j]);
            }
        }
        r_max = r_max.max(dist / q);
        terms.push(Term {
            r,
            grad: n.map(|c| c * v.dw),
            hess,
        });
    }
    let m = q.powi(d as i32);
    Sums {
        dim: d,
        mor: m / (m * w),
        rho0: m * w,
        r_max,
        terms,
    }
}

impl Sums {
    /// A bound on the magnitude of the terms summed into `D(k)`: `(1+2|s|) M₁` and `|s| M₂`
    /// with every term replaced by its absolute value (the scale of their rounding errors).
    fn abs_scale(&self, k: &Vec3, s: f64) -> f64 {
        let (mut g, mut h) = (0.0, 0.0);
        for t in &self.terms {
            let ph = dot(k, &t.r);
            g += norm(&t.grad) * ph.sin().abs();
            h += max_abs(&t.hess, self.dim) * (0.5 * ph).sin().powi(2);
        }
        (1.0 + 2.0 * s.abs()) * self.mor * self.mor * g * g + s.abs() * 4.0 * self.mor * h
    }

    /// The k → 0 limit of `q² D(k)/|k|²` along the unit direction `n` (expand `sin x ≈ x`,
    /// `sin²(x/2) ≈ x²/4` in the doc's `D = (1+2s)(m/ρ0)² g gᵀ − 4s(m/ρ0) Σ H sin²(k·R/2)`):
    /// `q² [(1+2s)(m/ρ0)² (G n)(G n)ᵀ − s (m/ρ0) Σ_R H(R)(n·R)²]`, `G n = Σ_R (n·R) ∇W(R)`.
    /// Returns the limit and the magnitude of its terms (for rounding bounds).
    fn long_wave(&self, n: &Vec3, s: f64, q: f64) -> (Sym3, f64) {
        let d = self.dim;
        let mut g = [0.0; 3];
        let mut h = [[0.0; 3]; 3];
        let (mut gabs, mut habs) = (0.0, 0.0);
        for t in &self.terms {
            let p = dot(n, &t.r);
            for i in 0..d {
                g[i] += p * t.grad[i];
                for j in 0..d {
                    h[i][j] += p * p * t.hess[i][j];
                }
            }
            gabs += (p * norm(&t.grad)).abs();
            habs += p * p * max_abs(&t.hess, d);
        }
        let mut c = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                c[i][j] = q
                    * q
                    * ((1.0 + 2.0 * s) * self.mor * self.mor * g[i] * g[j]
                        - s * self.mor * h[i][j]);
            }
        }
        let scale = q
            * q
            * ((1.0 + 2.0 * s.abs()) * self.mor * self.mor * gabs * gabs
                + s.abs() * self.mor * habs);
        (c, scale)
    }
}

// ---------------------------------------------------------------------------------------------
// The second method: SPH on a finite periodic block, linearised by finite differences
// ---------------------------------------------------------------------------------------------

/// The two momentum equations of docs/conventions.md.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Form {
    /// `a_i = Σ_j m (σ_i/ρ_i² + σ_j/ρ_j²) ∇_i W_ij`.
    Symmetric,
    /// The paper's EQ 11: `a_i = Σ_j m (σ_i + σ_j)/(ρ_i ρ_j) ∇_i W_ij`.
    Paper,
}

/// `n^d` particles of a chain, square or sc lattice at spacing q in a periodic box of side n q.
struct Block {
    dim: usize,
    n: usize,
    q: f64,
    cells: Vec<[i64; 3]>,
}

impl Block {
    fn new(dim: usize, n: usize, q: f64) -> Self {
        let n_i = n as i64;
        let (ny, nz) = (if dim > 1 { n_i } else { 1 }, if dim > 2 { n_i } else { 1 });
        let mut cells = Vec::new();
        for a in 0..n_i {
            for b in 0..ny {
                for c in 0..nz {
                    cells.push([a, b, c]);
                }
            }
        }
        Block { dim, n, q, cells }
    }

    fn side(&self) -> f64 {
        self.n as f64 * self.q
    }

    fn positions(&self) -> Vec<Vec3> {
        self.cells
            .iter()
            .map(|c| c.map(|x| x as f64 * self.q))
            .collect()
    }

    /// Minimum-image pairs inside the support: `(i, j, r_ij = x_i − x_j, |r_ij|, W, W')`.
    #[allow(clippy::type_complexity)]
    fn pairs(&self, kern: &Kernel, x: &[Vec3]) -> Vec<(usize, usize, Vec3, f64, f64, f64)> {
        let l = self.side();
        let mut out = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let mut d = [0.0; 3];
                for c in 0..self.dim {
                    let v = x[i][c] - x[j][c];
                    d[c] = v - l * (v / l).round();
                }
                let r = norm(&d);
                if r < kern.support() {
                    let v = kern.radial(r, 1.0);
                    out.push((i, j, d, r, v.w, v.dw));
                }
            }
        }
        out
    }

    /// Summation densities, self term included.
    fn densities(&self, kern: &Kernel, x: &[Vec3]) -> Vec<f64> {
        let m = self.q.powi(self.dim as i32);
        let mut rho = vec![m * kern.radial(0.0, 1.0).w; x.len()];
        for (i, j, _, _, w, _) in self.pairs(kern, x) {
            rho[i] += m * w;
            rho[j] += m * w;
        }
        rho
    }

    /// Accelerations with `σ_i = σ0 − c²(ρ_i − ρ0)`, `σ0 = s ρ0 c²`.
    fn accelerations(&self, kern: &Kernel, x: &[Vec3], s: f64, rho0: f64, form: Form) -> Vec<Vec3> {
        let m = self.q.powi(self.dim as i32);
        let pairs = self.pairs(kern, x);
        let mut rho = vec![m * kern.radial(0.0, 1.0).w; x.len()];
        for &(i, j, _, _, w, _) in &pairs {
            rho[i] += m * w;
            rho[j] += m * w;
        }
        let sigma: Vec<f64> = rho.iter().map(|r| s * rho0 - (r - rho0)).collect();
        let mut acc = vec![[0.0; 3]; x.len()];
        for &(i, j, d, r, _, dw) in &pairs {
            let f = match form {
                Form::Symmetric => sigma[i] / (rho[i] * rho[i]) + sigma[j] / (rho[j] * rho[j]),
                Form::Paper => (sigma[i] + sigma[j]) / (rho[i] * rho[j]),
            };
            // ∇_i W_ij = W'(r) r̂_ij and ∇_j W_ji = −∇_i W_ij.
            for c in 0..self.dim {
                let t = m * f * dw * d[c] / r;
                acc[i][c] += t;
                acc[j][c] -= t;
            }
        }
        acc
    }

    /// The force constants `Φ[(i,a)][(j,b)] = ∂a_{i,a}/∂u_{j,b}` by central differences with steps
    /// h, 2h, 4h combined as `(8 D(h) − 6 D(2h) + D(4h))/3`, which cancels the O(h) and O(h²)
    /// error terms. (The O(h) term is there when a neighbour sits exactly on a kernel breakpoint:
    /// the acceleration is then only C¹ in u, with one-sided second derivatives.)
    fn force_constants(&self, kern: &Kernel, s: f64, form: Form, h: f64) -> Vec<Vec<f64>> {
        let x0 = self.positions();
        let rho0 = self.densities(kern, &x0)[0];
        let (d, p) = (self.dim, x0.len());
        let mut phi = vec![vec![0.0; p * d]; p * d];
        for j in 0..p {
            for b in 0..d {
                let central = |step: f64| -> Vec<f64> {
                    let mut x = x0.clone();
                    x[j][b] += step;
                    let ap = self.accelerations(kern, &x, s, rho0, form);
                    x[j][b] -= 2.0 * step;
                    let am = self.accelerations(kern, &x, s, rho0, form);
                    (0..p * d)
                        .map(|r| (ap[r / d][r % d] - am[r / d][r % d]) / (2.0 * step))
                        .collect()
                };
                let (e1, e2, e4) = (central(h), central(2.0 * h), central(4.0 * h));
                for r in 0..p * d {
                    phi[r][j * d + b] = (8.0 * e1[r] - 6.0 * e2[r] + e4[r]) / 3.0;
                }
            }
        }
        phi
    }

    /// Bloch transform of row particle i: `D(k) = −Σ_j Φ_ij e^{i k·(n_j − n_i)}` (from
    /// `ü_i = Σ_j Φ_ij u_j` with `u_j = U e^{i k·n_j}` and `ü = −D U`); real and imaginary parts.
    fn bloch(&self, phi: &[Vec<f64>], i: usize, k: &Vec3) -> (Sym3, Sym3) {
        let d = self.dim;
        let (mut re, mut im) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
        let ni = self.cells[i];
        for (j, nj) in self.cells.iter().enumerate() {
            let phase: f64 = (0..d).map(|c| k[c] * (nj[c] - ni[c]) as f64).sum();
            let (sn, cs) = phase.sin_cos();
            for a in 0..d {
                for b in 0..d {
                    let f = phi[i * d + a][j * d + b];
                    re[a][b] -= f * cs;
                    im[a][b] -= f * sn;
                }
            }
        }
        (re, im)
    }
}

/// Finite-difference step. Round-off of the acceleration is ε_a ≈ 1e-15 (a few ulps of
/// Σ|m F ∇W| ≈ 1..10); the combination above amplifies it by (8/3 + 2/2 + 1/12)/h ≈ 3.75/h,
/// i.e. ≈ 4e-11 at h = 1e-4, while its truncation error is O(h³ ∂⁴a) ≈ 1e-12 × (∂⁴a ≲ 1e2).
/// Measured worst discrepancy over every case below: 6.6e-11 of max(1, max|D|) (1.3e-10
/// absolute); plain central differences at h = 1e-4 leave 2e-9 where neighbours sit on
/// breakpoints (the O(h) term).
const FD_STEP: f64 = 1e-4;

/// Tolerance relative to max(1, max|D|): fifteen times the worst measured discrepancy, far below
/// any real modelling error (a missing self term changes D by ~10 %, a factor in M₂ by O(1)).
const FD_TOL: f64 = 1e-9;

/// The Gaussian is cut off at r = 3, where W jumps by e⁻⁹: a neighbour within 1e-3 of the cut
/// would be crossed by the finite-difference steps. Such spacings are not tested with it.
fn clear_of_gaussian_cut(name: KernelName, l: LatticeName, q: f64) -> bool {
    name != KernelName::Gaussian
        || shell(l, 3.5 / q)
            .iter()
            .all(|r| (norm(r) * q - 3.0).abs() > 1e-3)
}

/// Compares the Bloch-transformed force constants of a periodic block with
/// `LatticeDispersion::modal(k).at_stress(s)` at every commensurate k = 2π n/N, for every row
/// particle; returns the worst discrepancy relative to max(1, max|D|).
fn check_block(
    lattice: LatticeName,
    n: usize,
    cases: &[(KernelName, f64)],
    stresses: &[f64],
    form: Form,
) -> f64 {
    let dim = lattice.dim();
    let mut worst: f64 = 0.0;
    let mut tested = 0;
    for &(name, q) in cases {
        let kern = kernel(name, dim);
        let block = Block::new(dim, n, q);
        // Minimum image is exact only if the support (plus the steps) fits in half the box.
        assert!(
            block.side() / 2.0 > kern.support() + 0.1,
            "{name} q={q}: box too small"
        );
        assert!(clear_of_gaussian_cut(name, lattice, q));
        let disp = dispersion(&kern, lattice, q);
        let rho0 = block.densities(&kern, &block.positions())[0];
        assert!(
            (rho0 - disp.rho0()).abs() <= 1e-14 * rho0,
            "{name} q={q}: block density {rho0} vs lattice {}",
            disp.rho0()
        );
        let n_i = n as i64;
        let ranges = |on: bool| if on { 0..n_i } else { 0..1 };
        for &s in stresses {
            let phi = block.force_constants(&kern, s, form, FD_STEP);
            for a in ranges(true) {
                for b in ranges(dim > 1) {
                    for c in ranges(dim > 2) {
                        let k = [a, b, c].map(|x| TAU * x as f64 / n as f64);
                        let expected = disp.modal(&k).at_stress(s);
                        let scale = max_abs(&expected, dim).max(1.0);
                        for i in 0..block.cells.len() {
                            let (re, im) = block.bloch(&phi, i, &k);
                            let err = max_diff(&re, &expected, dim).max(max_abs(&im, dim));
                            assert!(
                                err <= FD_TOL * scale,
                                "{lattice} {name} q={q} s={s} k={k:?} row {i}: finite differences \
                                 {re:?} (imaginary {im:?}) vs modal {expected:?}"
                            );
                            worst = worst.max(err / scale);
                            if i == 0 {
                                // Weyl: eigenvalues move by at most ‖ΔD‖₂ ≤ d·max|ΔD_ij|.
                                let fd = nalgebra_eigenvalues(&re, dim);
                                let an = faer_eigenvalues(&expected, dim);
                                for (x, y) in fd.iter().zip(&an) {
                                    assert!(
                                        (x - y).abs() <= dim as f64 * FD_TOL * scale,
                                        "{lattice} {name} q={q} s={s} k={k:?}: ω² {fd:?} vs {an:?}"
                                    );
                                }
                            }
                        }
                    }
                }
            }
            tested += 1;
        }
    }
    assert!(tested > 0);
    worst
}

/// Spacings with neighbours exactly on breakpoints: q = 1 (cubic spline r = 1, 2; quintic r = 1,
/// 2, 3), q = 2/3 (cubic r = 2/3·3 = 2), q = 1/2 (quartic r = 1/2, 3/2, 5/2; cubic r = 1, 2).
const CHAIN_SPACINGS: [f64; 5] = [0.5, 2.0 / 3.0, 0.8, 1.0, 1.3];
const STRESSES: [f64; 3] = [-0.3, 0.0, 0.2];

fn chain_cases() -> Vec<(KernelName, f64)> {
    KernelName::ALL
        .into_iter()
        .flat_map(|k| CHAIN_SPACINGS.map(|q| (k, q)))
        .filter(|&(k, q)| clear_of_gaussian_cut(k, LatticeName::Chain, q))
        .collect()
}

fn square_cases(n: usize, spacings: &[f64]) -> Vec<(KernelName, f64)> {
    KernelName::ALL
        .into_iter()
        .flat_map(|k| spacings.iter().map(move |&q| (k, q)))
        .filter(|&(k, q)| {
            n as f64 * q / 2.0 > kernel(k, 2).support() + 0.1
                && clear_of_gaussian_cut(k, LatticeName::Square, q)
        })
        .collect()
}

#[test]
fn finite_differences_of_a_periodic_chain_reproduce_the_dynamical_matrix() {
    let worst = check_block(
        LatticeName::Chain,
        24,
        &chain_cases(),
        &STRESSES,
        Form::Symmetric,
    );
    assert!(worst > 0.0, "the comparison is not vacuous");
}

#[test]
fn finite_differences_of_a_periodic_square_block_reproduce_the_dynamical_matrix() {
    let cases = square_cases(8, &[2.0 / 3.0, 0.8, 1.0]);
    assert!(cases.len() >= 15, "{cases:?}");
    check_block(LatticeName::Square, 8, &cases, &STRESSES, Form::Symmetric);
}

#[test]
fn finite_differences_of_a_periodic_simple_cubic_block_reproduce_the_dynamical_matrix() {
    // 4³ particles at q = 1.1 (half box 2.2 > support 2 + 0.1) for the support-2 kernels, and
    // 5³ at q = 1 for the cubic spline, whose neighbours then sit on r = 1 and r = 2.
    let support_two = [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::WendlandC4,
        KernelName::WendlandC6,
    ];
    let cases: Vec<_> = support_two.iter().map(|&k| (k, 1.1)).collect();
    check_block(LatticeName::Sc, 4, &cases, &STRESSES, Form::Symmetric);
    check_block(
        LatticeName::Sc,
        5,
        &[(KernelName::CubicSpline, 1.0)],
        &STRESSES,
        Form::Symmetric,
    );
}

#[test]
fn the_papers_eq11_form_has_the_same_dynamical_matrix_on_the_chain() {
    check_block(
        LatticeName::Chain,
        24,
        &chain_cases(),
        &STRESSES,
        Form::Paper,
    );
}

#[test]
fn the_papers_eq11_form_has_the_same_dynamical_matrix_on_the_square_lattice() {
    let cases: Vec<_> = square_cases(8, &[0.8, 1.0])
        .into_iter()
        .filter(|(k, _)| {
            matches!(
                k,
                KernelName::CubicSpline | KernelName::QuinticSpline | KernelName::WendlandC4
            )
        })
        .collect();
    assert_eq!(cases.len(), 6);
    check_block(LatticeName::Square, 8, &cases, &STRESSES, Form::Paper);
}

#[test]
fn the_two_momentum_forms_differ_away_from_the_uniform_state() {
    // Control for the two tests above: the forms coincide only to first order, so the second
    // method really evaluates two different equations. A 1 % random displacement changes the
    // accelerations of the EQ 11 form relative to the symmetric one at second order, ≈ 1e-4 of
    // their size — many orders above the 1e-15 rounding of either.
    let kern = kernel(KernelName::CubicSpline, 1);
    let block = Block::new(1, 24, 0.8);
    let mut x = block.positions();
    let rho0 = block.densities(&kern, &x)[0];
    let mut rng = Rng(7);
    for p in &mut x {
        p[0] += 0.01 * 0.8 * rng.range(-1.0, 1.0);
    }
    let a = block.accelerations(&kern, &x, 0.2, rho0, Form::Symmetric);
    let b = block.accelerations(&kern, &x, 0.2, rho0, Form::Paper);
    let diff = a
        .iter()
        .zip(&b)
        .map(|(u, v)| (u[0] - v[0]).abs())
        .fold(0.0, f64::max);
    let size = a.iter().map(|u| u[0].abs()).fold(0.0, f64::max);
    assert!(
        diff > 1e-8 * size && diff < 1e-2 * size,
        "diff {diff} size {size}"
    );
}

// ---------------------------------------------------------------------------------------------
// Long-wavelength limit
// ---------------------------------------------------------------------------------------------

/// `q² D(k)/|k|²` at `k = kn n` (n a unit vector): ω²/|k_phys|² with k_phys = k/q.
fn scaled_d(disp: &LatticeDispersion, n: &Vec3, kn: f64, s: f64, q: f64) -> Sym3 {
    let k = n.map(|c| c * kn);
    let d = disp.modal(&k).at_stress(s);
    d.map(|row| row.map(|x| x * q * q / (kn * kn)))
}

/// Hard case k → 0: at kΔx = 1e-8, D(k)/|k|² equals the long-wave limit of the independent
/// lattice moments to 1e-12 of its size on every lattice, kernel and stress. The truncation of
/// the expansion is (kR)²/3 ≈ 1e-16 here, so what is tested is the cancellation: a 1 − cos(k·R)
/// form would lose all digits (1 − cos 1e-8 is 0 in f64), the half-angle form 2 sin²(k·R/2) none.
#[test]
fn omega2_over_k2_at_k_dx_1e_minus_8_is_the_long_wave_limit_to_1e_minus_12() {
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let n: Vec3 = match dim {
            1 => [1.0, 0.0, 0.0],
            2 => [0.6, 0.8, 0.0],
            _ => [2.0 / 7.0, 3.0 / 7.0, 6.0 / 7.0],
        };
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.5, 1.3] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                for s in STRESSES {
                    let (limit, _) = own.long_wave(&n, s, q);
                    let d8 = scaled_d(&disp, &n, 1e-8, s, q);
                    let err = max_diff(&d8, &limit, dim) / max_abs(&limit, dim);
                    assert!(
                        err <= 1e-12,
                        "{lattice} {name} q={q} s={s}: relative {err:e}"
                    );
                }
            }
        }
    }
}

#[test]
fn long_wavelength_limit_of_omega2_over_k2_matches_independent_lattice_moments() {
    let mut worst_rel: f64 = 0.0;
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let mut directions: Vec<Vec3> = vec![[1.0, 0.0, 0.0]];
        match dim {
            2 => directions.push([0.6, 0.8, 0.0]),
            3 => directions.push([2.0 / 7.0, 3.0 / 7.0, 6.0 / 7.0]),
            _ => {}
        }
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.6, 0.9, 1.3] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                assert!((own.rho0 - disp.rho0()).abs() <= 1e-14 * own.rho0);
                for n in &directions {
                    for s in STRESSES {
                        let (limit, scale) = own.long_wave(n, s, q);
                        // Rounding: each sum of N terms errs by ≤ N ε Σ|terms| (γ_N).
                        let round = (own.terms.len() as f64 + 16.0) * EPS * scale;
                        // Truncation of the expansion at k: sin x = x(1 − θx²/6) and
                        // sin²(x/2) = (x²/4)(1 − θ'x²/12) with 0 ≤ θ, θ' ≤ 1, x = k·R ≤ k R_max,
                        // so ggᵀ errs by ≤ (kR_max)²/3 of its size and the M₂ sum by ≤ /12.
                        let trunc = |kn: f64| scale * (kn * own.r_max).powi(2) / 3.0;
                        let d6 = scaled_d(&disp, n, 1e-6, s, q);
                        let err6 = max_diff(&d6, &limit, dim);
                        assert!(
                            err6 <= trunc(1e-6) + round,
                            "{lattice} {name} q={q} s={s} n={n:?}: {d6:?} vs {limit:?}"
                        );
                        worst_rel = worst_rel.max(err6 / max_abs(&limit, dim));
                        // kΔx = 1e-4: differs from the limit by at most the O(k²) bound.
                        let d4 = scaled_d(&disp, n, 1e-4, s, q);
                        assert!(max_diff(&d4, &limit, dim) <= trunc(1e-4) + round);
                        assert!(max_diff(&d4, &d6, dim) <= trunc(1e-4) + trunc(1e-6) + 2.0 * round);
                        // Richardson from 1e-4 and 2e-4 removes the k² term; the k⁴ remainder is
                        // ≤ 4 · (x⁴/120·2 + x⁴/36 + x⁴/360) ≤ 0.2 (k R_max)⁴ of the scale at 2e-4.
                        let d2 = scaled_d(&disp, n, 2e-4, s, q);
                        let mut rich = [[0.0; 3]; 3];
                        for i in 0..dim {
                            for j in 0..dim {
                                rich[i][j] = (4.0 * d4[i][j] - d2[i][j]) / 3.0;
                            }
                        }
                        // Rounding: (4 + 1)/3 of the bound at one k.
                        let r4 = 0.2 * scale * (2e-4 * own.r_max).powi(4);
                        assert!(
                            max_diff(&rich, &limit, dim) <= r4 + 2.0 * round,
                            "{lattice} {name} q={q} s={s}: Richardson {rich:?} vs {limit:?}"
                        );
                        // The sound speed: the largest eigenvalue of the limit (nalgebra) equals
                        // ω²/|k_phys|² of the crate's eigen-solve at kΔx = 1e-6 (Weyl bound).
                        let c2 = *nalgebra_eigenvalues(&limit, dim).last().unwrap();
                        let crate_c2 = *faer_eigenvalues(&d6, dim).last().unwrap();
                        assert!(
                            (crate_c2 - c2).abs()
                                <= dim as f64 * (trunc(1e-6) + round) + 8.0 * EPS * scale,
                            "{lattice} {name} q={q} s={s}: c_eff² {crate_c2} vs {c2}"
                        );
                        assert!(c2 > 0.0 || s != 0.0);
                    }
                }
            }
        }
    }
    // Measured: 3.3e-12 relative at kΔx = 1e-6 (the O(k²) term, (kR_max)² ≤ 2.5e-11).
    assert!(worst_rel < 1e-11, "worst relative deviation {worst_rel}");
}

/// The 1D cubic spline with h = 1 is the cubic B-spline with unit knots, the fourfold
/// convolution of the unit box, so `Ŵ(ω) = S(u)⁴` with `u = ω/2`, `S = sin u / u`.
/// Returns `(Ŵ, ω Ŵ'(ω))` (note `ω d/dω = u d/du`).
fn bspline_hat(omega: f64) -> (f64, f64) {
    let u = 0.5 * omega;
    let s = u.sin() / u;
    let s1 = (u * u.cos() - u.sin()) / (u * u);
    (s.powi(4), u * 4.0 * s.powi(3) * s1)
}

/// ω²/|k_phys|² as k → 0 on the cubic spline chain at zero stress, by Poisson summation:
/// `q Σ_n f(nq) = Σ_m f̂(2πm/q)`. With `m/ρ0 = q/ρ0`, `ρ0 = Σ_m Ŵ(ω_m)` and
/// `g/k → Σ_n n W_x(nq) = q⁻² Σ_m φ̂(ω_m)`, `φ(x) = x W_x(x)`, `φ̂ = −(Ŵ + ω Ŵ')`, the limit
/// `q² (m/ρ0)² (g/k)²` is `(Σ_m φ̂(ω_m))² / (Σ_m Ŵ(ω_m))²`. Terms decay as m⁻³; the tail past
/// |m| = 20000 is below 4 (q/π)³ / 20000² ≈ 1e-12.
fn poisson_c2(q: f64) -> f64 {
    let (mut dens, mut phi) = (1.0, -1.0);
    for m in (1..=20000).rev() {
        let (w, dw) = bspline_hat(TAU * m as f64 / q);
        dens += 2.0 * w;
        phi -= 2.0 * (w + dw);
    }
    (phi / dens).powi(2)
}

/// A-priori bound on `|c_eff² − 1|` from the same Poisson sums: `|S| ≤ 1/u`,
/// `|S'| ≤ 1/u + 1/u²`, so `|Ŵ| ≤ u⁻⁴`, `|ωŴ'| ≤ 4(1/u³ + 1/u⁴)` at `u = π|m|/q`.
fn poisson_bound(q: f64) -> f64 {
    let (mut e_d, mut e_p) = (0.0, 0.0);
    for m in 1..=20000 {
        let u = PI * m as f64 / q;
        e_d += 2.0 / u.powi(4);
        e_p += 2.0 * (1.0 / u.powi(4) + 4.0 * (1.0 / u.powi(3) + 1.0 / u.powi(4)));
    }
    (1.0 + e_p).powi(2) / (1.0 - e_d).powi(2) - 1.0
}

#[test]
fn cubic_spline_chain_sound_speed_is_exactly_one_at_spacings_one_over_an_integer() {
    // At q = 1/M every alias ω_m = 2πmM sits on a fourfold zero of Ŵ = sinc⁴(ω/2), so the
    // Poisson sums are exact: ρ0 = 1 and c_eff = c = 1 whatever the stress (the M₂ moment
    // Σ x² W'' also aliases only onto zeros of ω²Ŵ and its derivatives).
    let kern = kernel(KernelName::CubicSpline, 1);
    for q in [1.0, 0.5, 0.25, 0.2] {
        let disp = dispersion(&kern, LatticeName::Chain, q);
        let own = sums(&kern, LatticeName::Chain, q);
        assert!(
            (disp.rho0() - 1.0).abs() < 1e-15,
            "q={q}: ρ0 = {}",
            disp.rho0()
        );
        for s in STRESSES {
            let c2 = scaled_d(&disp, &[1.0, 0.0, 0.0], 1e-6, s, q)[0][0];
            let (_, scale) = own.long_wave(&[1.0, 0.0, 0.0], s, q);
            let bound = scale * (1e-6 * own.r_max).powi(2) / 3.0 + 64.0 * EPS * scale;
            assert!((c2 - 1.0).abs() <= bound, "q={q} s={s}: c_eff² = {c2}");
        }
    }
}

#[test]
fn cubic_spline_chain_sound_speed_approaches_one_as_spacing_shrinks() {
    // Away from q = 1/M the deviation is the Poisson alias of Ŵ at 2π/q: O(q³) at zero stress.
    // Measured: c_eff − 1 = −2.75e-4 at q = 0.15 (bound 2.1e-3 on c_eff²), −2.7e-12 at q = 0.25
    // (the O(k²) truncation at kΔx = 1e-6 only).
    let kern = kernel(KernelName::CubicSpline, 1);
    let n = [1.0, 0.0, 0.0];
    let mut previous_bound = f64::INFINITY;
    for q in [0.3, 0.15, 0.11, 0.07, 0.045] {
        let disp = dispersion(&kern, LatticeName::Chain, q);
        let c2 = scaled_d(&disp, &n, 1e-6, 0.0, q)[0][0];
        let own = sums(&kern, LatticeName::Chain, q);
        let (_, scale) = own.long_wave(&n, 0.0, q);
        // Crate vs Poisson: truncation at k = 1e-6 and rounding of ~2/q terms, plus 1e-12 for
        // the Poisson tail.
        let tol = scale * (1e-6 * own.r_max).powi(2) / 3.0 + 64.0 * EPS * scale + 1e-12;
        let expected = poisson_c2(q);
        // The lattice moments written here have no k-truncation: they must match Poisson to
        // the Poisson tail plus rounding.
        let moments = own.long_wave(&n, 0.0, q).0[0][0];
        assert!(
            (moments - expected).abs() <= 1e-12 + 64.0 * EPS * scale,
            "q={q}: {moments} vs {expected}"
        );
        assert!(
            (c2 - expected).abs() <= tol,
            "q={q}: {c2} vs Poisson {expected}"
        );
        let bound = poisson_bound(q);
        assert!(
            (c2 - 1.0).abs() <= bound,
            "q={q}: |c_eff² − 1| = {} > {bound}",
            (c2 - 1.0).abs()
        );
        assert!(bound < previous_bound, "the bound shrinks with q");
        previous_bound = bound;
        if q == 0.15 {
            assert!((c2.sqrt() - 1.0).abs() < 1e-3 && (c2.sqrt() - 1.0).abs() > 1e-5);
        }
    }
    assert!(previous_bound < 1e-4);
    let c = dispersion(&kern, LatticeName::Chain, 0.25);
    let c2 = scaled_d(&c, &n, 1e-6, 0.0, 0.25)[0][0];
    assert!(
        (c2.sqrt() - 1.0).abs() < 1e-10,
        "q = 0.25: c_eff = {}",
        c2.sqrt()
    );
}

// ---------------------------------------------------------------------------------------------
// Zero stress
// ---------------------------------------------------------------------------------------------

/// Wavevectors for sweeps: the map's k-samples plus random points of the cube [−π, π]^d.
fn sweep_ks(lattice: LatticeName, rng: &mut Rng) -> Vec<Vec3> {
    let l = Lattice::new(lattice);
    let mut ks = ksamples::k_samples(&l, 4);
    for _ in 0..20 {
        let mut k = [0.0; 3];
        for c in k.iter_mut().take(l.dim()) {
            *c = rng.range(-PI, PI);
        }
        ks.push(k);
    }
    ks
}

const SWEEP_SPACINGS: [f64; 5] = [0.45, 0.7, 1.0, 1.35, 1.8];

#[test]
fn without_background_stress_no_mode_grows() {
    // At s = 0, D = M₁ = (m/ρ0)² g gᵀ is positive semi-definite. faer's solver is backward
    // stable: its eigenvalues are those of D + E with ‖E‖ ≤ c d ε ‖D‖; c d = 16 is generous
    // (measured: 5e-16 ‖D‖).
    let mut rng = Rng(11);
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in SWEEP_SPACINGS {
                let disp = dispersion(&kern, lattice, q);
                for k in sweep_ks(lattice, &mut rng) {
                    let d = disp.modal(&k).at_stress(0.0);
                    let bound = 16.0 * EPS * frobenius(&d, dim);
                    let e = eigen::omega2(&disp.modal(&k), 0.0).unwrap();
                    assert!(e[0] >= -bound, "{lattice} {name} q={q} k={k:?}: ω² {e:?}");
                    assert!(eigen::growth_rate(e[0]) <= bound.sqrt());
                }
            }
        }
    }
}

#[test]
fn without_background_stress_transverse_branches_have_zero_frequency() {
    // Rank one: every eigenvalue but the largest is 0 and the largest is tr D = (m/ρ0)²|g|².
    let mut rng = Rng(12);
    for lattice in [
        LatticeName::Square,
        LatticeName::Hexagonal,
        LatticeName::Sc,
        LatticeName::Bcc,
        LatticeName::Fcc,
    ] {
        let dim = lattice.dim();
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in SWEEP_SPACINGS {
                let disp = dispersion(&kern, lattice, q);
                for k in sweep_ks(lattice, &mut rng) {
                    let d = disp.modal(&k).at_stress(0.0);
                    let bound = 16.0 * EPS * frobenius(&d, dim);
                    let e = faer_eigenvalues(&d, dim);
                    for x in &e[..dim - 1] {
                        assert!(x.abs() <= bound, "{lattice} {name} q={q} k={k:?}: {e:?}");
                    }
                    let trace: f64 = (0..dim).map(|i| d[i][i]).sum();
                    assert!((e[dim - 1] - trace).abs() <= bound);
                    if dim == 2 {
                        // The 2 × 2 fast path is also exact to rounding here.
                        let f = eigen::eigenvalues_small(&d, 2);
                        assert!(
                            f[0].abs() <= bound && (f[1] - trace).abs() <= bound,
                            "{f:?}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn small_eigenvalue_fast_path_keeps_zero_stress_transverse_branches_neutral_in_3d() {
    let mut rng = Rng(13);
    let mut worst: f64 = 0.0;
    for lattice in [LatticeName::Sc, LatticeName::Bcc, LatticeName::Fcc] {
        for name in [KernelName::CubicSpline, KernelName::WendlandC4] {
            let kern = kernel(name, 3);
            for q in [0.7, 1.0] {
                let disp = dispersion(&kern, lattice, q);
                for k in sweep_ks(lattice, &mut rng) {
                    let d = disp.modal(&k).at_stress(0.0);
                    let f = eigen::eigenvalues_small(&d, 3);
                    let scale = frobenius(&d, 3);
                    worst = worst.max(f[0].abs().max(f[1].abs()) / scale);
                }
            }
        }
    }
    // The doc promises "no more than a few ulps of r"; 16 ε is generous.
    assert!(worst <= 16.0 * EPS, "worst transverse |ω²|/‖D‖ = {worst:e}");
}

#[test]
fn growth_map_reports_no_growth_without_background_stress_on_3d_lattices() {
    for lattice in [LatticeName::Sc, LatticeName::Bcc, LatticeName::Fcc] {
        let spec = map::MapSpec {
            kernels: vec![KernelName::CubicSpline, KernelName::WendlandC2],
            lattice,
            spacings: vec![0.7, 1.0, 1.35],
            stresses: vec![0.0],
            k_samples: 6,
            branch: Branch::All,
        };
        let cells = map::growth_map(&spec, &sphstab::progress::Silent).unwrap();
        // Round-off level: √(16 ε ‖D‖) with ‖D‖ ≲ 20 is ≈ 2e-7.
        for c in &cells {
            assert!(c.growth_rate < 2e-7, "{lattice} {c:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Consistency and symmetry of D(k)
// ---------------------------------------------------------------------------------------------

#[test]
fn chain_modal_equals_the_general_modal_in_one_dimension() {
    // Same sums in the same order; allow two ulps for a reassociated product.
    let mut rng = Rng(21);
    for name in KernelName::ALL {
        let kern = kernel(name, 1);
        for q in [0.3, 0.5, 2.0 / 3.0, 1.0, 1.45, 2.2] {
            let disp = dispersion(&kern, LatticeName::Chain, q);
            for _ in 0..50 {
                let k = rng.range(-PI, PI);
                let (a, b) = disp.chain_modal(k);
                let m = disp.modal(&[k, 0.0, 0.0]);
                assert!(
                    (a - m.m1[0][0]).abs() <= 2.0 * EPS * a.abs(),
                    "{name} q={q} k={k}"
                );
                assert!(
                    (b - m.m2[0][0]).abs() <= 2.0 * EPS * b.abs(),
                    "{name} q={q} k={k}"
                );
                assert_eq!(m.dim, 1);
            }
        }
    }
}

#[test]
fn dynamical_matrix_is_symmetric_and_even_in_k() {
    // g is odd in k (so g gᵀ is even) and sin² is even; every operation is exact under k → −k
    // and the Hessians are built symmetric, so 4 ε of the term scale is ample.
    let mut rng = Rng(22);
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.7, 1.1] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                for k in sweep_ks(lattice, &mut rng) {
                    for s in STRESSES {
                        let d = disp.modal(&k).at_stress(s);
                        let tol = 4.0 * EPS * own.abs_scale(&k, s);
                        for i in 0..dim {
                            for j in 0..dim {
                                assert!((d[i][j] - d[j][i]).abs() <= tol);
                            }
                        }
                        let minus = disp.modal(&k.map(|c| -c)).at_stress(s);
                        assert!(max_diff(&d, &minus, dim) <= tol, "{lattice} {name} k={k:?}");
                    }
                }
            }
        }
    }
}

/// Orthogonal matrices of a point group (generators suffice, but all 48 cubic ones are cheap).
fn point_group(lattice: LatticeName) -> Vec<Sym3> {
    let (c, s) = (0.5, 3f64.sqrt() / 2.0);
    match lattice {
        LatticeName::Chain => vec![[[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]],
        LatticeName::Square => vec![
            [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]],
            [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0; 3]],
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]],
        ],
        LatticeName::Hexagonal => vec![
            [[c, -s, 0.0], [s, c, 0.0], [0.0; 3]],
            [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0; 3]],
            [[-c, -s, 0.0], [s, -c, 0.0], [0.0; 3]],
        ],
        _ => cubic_point_group(),
    }
}

#[test]
fn dynamical_matrix_is_invariant_under_the_lattice_point_group() {
    // D(Qk) = Q D(k) Qᵀ, so the eigenvalues at k and Qk agree. The two sides sum the same terms
    // in different orders, with phases rounded differently when Q is irrational (hexagonal):
    // each term errs by ≤ ε(1 + |k| R_max) relative and the sums by ≤ N ε Σ|terms|.
    let mut rng = Rng(23);
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let group = point_group(lattice);
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.7, 1.1] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                let ks: Vec<Vec3> = sweep_ks(lattice, &mut rng).into_iter().take(8).collect();
                for k in &ks {
                    for s in [-0.3, 0.2] {
                        let d = disp.modal(k).at_stress(s);
                        let tol = 4.0
                            * (own.terms.len() as f64 + 8.0 * (1.0 + norm(k) * own.r_max))
                            * EPS
                            * own.abs_scale(k, s);
                        let e = faer_eigenvalues(&d, dim);
                        for qm in &group {
                            let mut qk = [0.0; 3];
                            for i in 0..dim {
                                qk[i] = (0..dim).map(|j| qm[i][j] * k[j]).sum();
                            }
                            let dq = disp.modal(&qk).at_stress(s);
                            let mut rot = [[0.0; 3]; 3];
                            for i in 0..dim {
                                for j in 0..dim {
                                    for a in 0..dim {
                                        for b in 0..dim {
                                            rot[i][j] += qm[i][a] * d[a][b] * qm[j][b];
                                        }
                                    }
                                }
                            }
                            assert!(
                                max_diff(&dq, &rot, dim) <= tol,
                                "{lattice} {name} q={q} k={k:?} Q={qm:?}: {dq:?} vs {rot:?}"
                            );
                            let eq = faer_eigenvalues(&dq, dim);
                            for (x, y) in e.iter().zip(&eq) {
                                assert!(
                                    (x - y).abs()
                                        <= dim as f64 * tol + 16.0 * EPS * frobenius(&d, dim)
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tensile instability on the chain
// ---------------------------------------------------------------------------------------------

/// The cubic spline in 1D written out from docs/conventions.md: W = (2/3) f.
fn cubic_w(q: f64) -> (f64, f64, f64) {
    let s = 2.0 / 3.0;
    if q < 1.0 {
        (
            s * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
            s * (-3.0 * q + 2.25 * q * q),
            s * (-3.0 + 4.5 * q),
        )
    } else if q < 2.0 {
        let t = 2.0 - q;
        (s * 0.25 * t * t * t, -s * 0.75 * t * t, s * 1.5 * t)
    } else {
        (0.0, 0.0, 0.0)
    }
}

/// Growth rate of the chain from a uniform scan of `n` wavenumbers in (0, π], and the k of
/// the fastest mode.
fn chain_growth(disp: &LatticeDispersion, s: f64, n: usize) -> (f64, f64) {
    let mut best = (0.0, f64::INFINITY);
    for j in 1..=n {
        let k = PI * j as f64 / n as f64;
        let w2 = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
        if w2 < best.1 {
            best = (k, w2);
        }
    }
    (eigen::growth_rate(best.1), best.0)
}

#[test]
fn cubic_spline_chain_at_unit_spacing_follows_the_hand_derived_dispersion() {
    // q = 1: W(0) = 2/3, W(1) = 1/6, W'(1) = −1/2, W''(1) = 1, W(2) = W'(2) = W''(2) = 0, so
    // m/ρ0 = 1/(2/3 + 2/6) = 1, a = (2 W'(1) sin k)² = sin²k, b = 8 W''(1) sin²(k/2) = 4(1 − cos k)
    // and ω² = (1 + 2s) sin²k − 4s(1 − cos k). Terms are O(1): 16 ε absolute.
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = dispersion(&kern, LatticeName::Chain, 1.0);
    for j in 0..=64 {
        let k = PI * j as f64 / 64.0;
        for s in [-0.45, -0.1, 0.0, 0.2, 1.0] {
            let expected = (1.0 + 2.0 * s) * k.sin().powi(2) - 4.0 * s * (1.0 - k.cos());
            let got = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
            assert!(
                (got - expected).abs() <= 16.0 * EPS,
                "k={k} s={s}: {got} vs {expected}"
            );
        }
    }
}

#[test]
fn cubic_spline_chain_at_unit_spacing_is_unstable_in_tension_and_stable_in_compression() {
    // From ω² = (1 + 2s)(1 − cos²k) − 4s(1 − cos k), concave in cos k: its minimum over the zone
    // is at cos k = −1, ω²(π) = −8s. So every s > 0 grows at γ = √(8s) and −1/2 < s ≤ 0 is
    // stable (both terms ≥ 0).
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = dispersion(&kern, LatticeName::Chain, 1.0);
    for s in [0.01, 0.2, 1.0] {
        let (gamma, k) = chain_growth(&disp, s, 1000);
        assert!(
            (gamma - (8.0 * s).sqrt()).abs() <= 1e-12,
            "s={s}: γ = {gamma}"
        );
        assert_eq!(k, PI, "the fastest mode is the zone boundary");
    }
    for s in [-0.45, -0.3, -0.1] {
        for j in 1..=1000 {
            let k = PI * j as f64 / 1000.0;
            let w2 = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
            // Round-off of O(1) terms: 16 ε.
            assert!(w2 >= -16.0 * EPS, "s={s} k={k}: ω² = {w2}");
        }
    }
}

#[test]
fn nearest_neighbour_chain_is_unstable_exactly_when_stress_times_curvature_is_positive() {
    // For support/2 ≤ q < support only the neighbour at q interacts: a = (m/ρ0)²(2W'(q) sin k)²,
    // b = 8(m/ρ0) W''(q) sin²(k/2), m/ρ0 = 1/(W(0) + 2W(q)). At k = π, a = 0 and
    // ω²(π) = −8 s W''(q)/(W(0) + 2W(q)). For s > −1/2, ω² = (1+2s)a − s b with a ≥ 0, so a mode
    // grows iff −s b(k) < 0 somewhere, i.e. iff s W''(q) > 0 (worst at k = π).
    let mut checked = 0;
    for name in KernelName::ALL {
        let kern = kernel(name, 1);
        let (lo, hi) = (kern.support() / 2.0, kern.support());
        for i in 1..20 {
            let q = lo + (hi - lo) * i as f64 / 20.0;
            let v = kern.radial(q, 1.0);
            if v.d2w.abs() < 1e-6 {
                continue;
            }
            let disp = dispersion(&kern, LatticeName::Chain, q);
            let w0 = kern.radial(0.0, 1.0).w;
            for s in [-0.4, -0.1, 0.1, 0.4] {
                let closed = -8.0 * s * v.d2w / (w0 + 2.0 * v.w);
                let got = eigen::omega2(&disp.modal(&[PI, 0.0, 0.0]), s).unwrap()[0];
                // a(π) ≈ (sin π ≈ 1.2e-16)² is negligible; rounding of O(1) terms.
                assert!(
                    (got - closed).abs() <= 1e-14 * (1.0 + closed.abs()),
                    "{name} q={q}"
                );
                let (gamma, _) = chain_growth(&disp, s, 256);
                let unstable = s * v.d2w > 0.0;
                // Stable modes have ω² ≥ −(rounding ≈ 1e-15): γ ≤ 1e-7. Unstable ones have
                // γ ≥ √|closed| ≥ √(8·0.1·1e-6/2) ≈ 6e-4.
                assert_eq!(gamma > 1e-7, unstable, "{name} q={q} s={s}: γ = {gamma}");
                if unstable {
                    assert!((gamma - closed.abs().sqrt()).abs() <= 1e-7 * gamma);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 400);
    // The cubic spline with its closed form written out by hand (not through `Kernel`):
    // W(0) = 2/3, W(q) = (2−q)³/6, W''(q) = 2 − q on [1, 2).
    let kern = kernel(KernelName::CubicSpline, 1);
    for q in [1.1, 1.5, 1.9] {
        let (w, _, d2w) = cubic_w(q);
        assert!((d2w - (2.0 - q)).abs() < 1e-15);
        let disp = dispersion(&kern, LatticeName::Chain, q);
        for s in [-0.3, 0.2] {
            let closed = -8.0 * s * (2.0 - q) / (2.0 / 3.0 + (2.0 - q).powi(3) / 3.0);
            assert!((2.0 * w - (2.0 - q).powi(3) / 3.0).abs() < 1e-15);
            let got = eigen::omega2(&disp.modal(&[PI, 0.0, 0.0]), s).unwrap()[0];
            assert!(
                (got - closed).abs() <= 1e-14,
                "q={q} s={s}: {got} vs {closed}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Leapfrog
// ---------------------------------------------------------------------------------------------

/// A symmetric D with eigenvalues `w2` (length = dim) in a fixed random orthonormal basis.
fn with_spectrum(w2: &[f64], rng: &mut Rng) -> Sym3 {
    let d = w2.len();
    // Gram–Schmidt on random vectors.
    let mut basis: Vec<Vec3> = Vec::new();
    while basis.len() < d {
        let mut v = [0.0; 3];
        for c in v.iter_mut().take(d) {
            *c = rng.range(-1.0, 1.0);
        }
        for b in &basis {
            let p = dot(&v, b);
            for c in 0..3 {
                v[c] -= p * b[c];
            }
        }
        let n = norm(&v);
        if n > 0.1 {
            basis.push(v.map(|c| c / n));
        }
    }
    let mut m = [[0.0; 3]; 3];
    for (l, b) in w2.iter().zip(&basis) {
        for i in 0..d {
            for j in 0..d {
                m[i][j] += l * b[i] * b[j];
            }
        }
    }
    m
}

/// The moduli of the roots of `λ² − 2βλ + 1 = 0`, β = 1 − ω²Δt²/2, descending.
fn leapfrog_roots(w2: f64, dt: f64) -> [f64; 2] {
    let beta = 1.0 - 0.5 * w2 * dt * dt;
    if beta.abs() <= 1.0 {
        [1.0, 1.0]
    } else {
        let big = beta.abs() + (beta * beta - 1.0).sqrt();
        [big, 1.0 / big]
    }
}

#[test]
fn leapfrog_is_neutral_below_the_step_limit_and_grows_above_it() {
    // For 0 < ωΔt < 2 the pair λ = e^{±iθ}, cos θ = 1 − ω²Δt²/2, is simple and separated by
    // 2 sin θ ≥ 0.3 here (ωΔt ∈ [0.3, 1.9]); faer's general solve then errs by ≈ ε‖A‖/sin θ
    // ≲ 1e-14. Tolerance 1e-12.
    let mut rng = Rng(31);
    for dim in 1..=3 {
        for _ in 0..20 {
            let w2: Vec<f64> = (0..dim).map(|_| rng.range(0.1, 10.0)).collect();
            let wmax = w2.iter().copied().fold(0.0, f64::max).sqrt();
            let wmin = w2.iter().copied().fold(f64::INFINITY, f64::min).sqrt();
            let d = with_spectrum(&w2, &mut rng);
            for x in [0.3, 1.0, 1.9] {
                let dt = x / wmax;
                if wmin * dt < 0.3 {
                    continue;
                }
                let m = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
                assert_eq!(m.len(), 2 * dim);
                for r in &m {
                    assert!((r - 1.0).abs() <= 1e-12, "ω² {w2:?} Δt {dt}: {m:?}");
                }
            }
            // Past the limit of the stiffest mode the largest modulus is |β| + √(β² − 1).
            for x in [2.1, 3.0, 5.0] {
                let dt = x / wmax;
                let m = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
                let expected = leapfrog_roots(wmax * wmax, dt)[0];
                assert!(m[0] > 1.0 && (m[0] - expected).abs() <= 1e-12 * expected);
            }
            // stable_dt is 2/ω of the stiffest mode: just inside it is neutral, just outside not.
            let limit = leapfrog::stable_dt(wmax * wmax).unwrap();
            assert!((limit - 2.0 / wmax).abs() <= 4.0 * EPS * limit);
            let inside = leapfrog::amplification_moduli(&d, dim, 0.999 * limit).unwrap();
            let outside = leapfrog::amplification_moduli(&d, dim, 1.001 * limit).unwrap();
            // Inside, θ = 2 asin(0.999) is 0.09 from π: error ≲ ε/0.09 ≪ 1e-10.
            assert!((inside[0] - 1.0).abs() <= 1e-10, "{inside:?}");
            assert!(outside[0] > 1.0 + 0.05, "{outside:?}");
        }
    }
    assert_eq!(leapfrog::stable_dt(0.0), None);
    assert_eq!(leapfrog::stable_dt(-1.0), None);
}

/// Hard case: the leapfrog exactly at its stability limit ωΔt = 2, where the pair λ = e^{±iθ}
/// coalesces into the defective double root λ = −1 (a Jordan block). D = diag(1, 1/4, 4) and
/// Δt = 1 put the stiffest mode exactly at ωΔt = 2 in binary. A defective pair perturbed by
/// round-off δ ≈ ε‖A‖ (‖A‖ ≤ 8) splits by √δ ≈ 6e-8: the moduli are finite and within 1e-7 of 1.
/// The powers then grow linearly, not exponentially: with ω²Δt² = 4 a step is U' = −U + ΔtV,
/// V' = −V, so from (U, V) = (0, 1) it gives U_n = (−1)ⁿ⁺¹ n, V_n = (−1)ⁿ exactly (small
/// integers: no rounding at all), which the iterated matrix must reproduce bit for bit.
#[test]
fn leapfrog_at_exactly_omega_dt_2_is_marginal_with_linear_growth() {
    for dim in 1..=3 {
        let mut d = [[0.0; 3]; 3];
        let w2 = [4.0, 1.0, 0.25];
        for (i, w) in w2.iter().take(dim).enumerate() {
            d[i][i] = *w;
        }
        let m = leapfrog::amplification_moduli(&d, dim, 1.0).unwrap();
        assert_eq!(m.len(), 2 * dim);
        for r in &m {
            assert!(r.is_finite() && (r - 1.0).abs() <= 1e-7, "dim {dim}: {m:?}");
        }
        let a = leapfrog::amplification_matrix(&d, dim, 1.0);
        // The stiffest mode's (U, V) = (0, 1): n steps of the matrix.
        let (mut u, mut v) = (0.0f64, 1.0f64);
        for n in 1..=1000u32 {
            (u, v) = (
                a[(0, 0)] * u + a[(0, dim)] * v,
                a[(dim, 0)] * u + a[(dim, dim)] * v,
            );
            let sign = if n % 2 == 1 { 1.0 } else { -1.0 };
            assert_eq!((u, v), (sign * f64::from(n), -sign), "step {n}");
        }
    }
}

#[test]
fn leapfrog_growth_per_step_converges_to_exp_gamma_dt_at_second_order() {
    // For ω² = −γ²: λ = 1 + x + √(2x + x²), x = γ²Δt²/2, i.e. ln λ = arccosh(1 + x)
    // = 2 asinh(γΔt/2), so ln|λ|/Δt = γ − γ³Δt²/24 + 3γ⁵Δt⁴/640 − …, an alternating series with
    // decreasing terms for γΔt < 1: the error after the Δt² term is below 3γ⁵Δt⁴/640.
    // Rounding: λ and 1/λ are 2γΔt apart, so faer's λ errs by ≈ ε/(γΔt), ln λ/Δt by
    // ε/(γΔt²) ≤ 1e-12 for the steps used.
    for gamma in [0.5, 1.0, 2.0] {
        let d: Sym3 = [[-gamma * gamma, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        let mut previous: Option<f64> = None;
        for dt in [0.2, 0.1, 0.05, 0.025].map(|x| x / gamma) {
            let rho = leapfrog::amplification_moduli(&d, 1, dt).unwrap()[0];
            let err = rho.ln() / dt - gamma;
            let leading = -gamma.powi(3) * dt * dt / 24.0;
            let next = 3.0 * gamma.powi(5) * dt.powi(4) / 640.0;
            assert!(
                (err - leading).abs() <= next + 1e-12,
                "γ={gamma} Δt={dt}: {err} vs {leading}"
            );
            assert!((rho - (gamma * dt).exp()).abs() <= (gamma * dt).powi(3) / 24.0 * rho + 1e-12);
            if let Some(p) = previous {
                let ratio = p / err;
                assert!(
                    (ratio - 4.0).abs() < 0.05,
                    "second order: error ratio {ratio}"
                );
            }
            previous = Some(err);
        }
    }
}

#[test]
fn leapfrog_amplification_eigenvalues_are_the_roots_of_the_characteristic_quadratic() {
    // Per eigenvalue ω² of D, the pair of roots of λ² − 2(1 − ω²Δt²/2)λ + 1 = 0. Cases with
    // |β| within 1e-2 of 1 (a double root, where eigenvalues are only √ε-conditioned) are
    // excluded; elsewhere faer's moduli agree to 1e-11 of the largest.
    let mut rng = Rng(32);
    let mut cases = 0;
    for dim in 1..=3 {
        for _ in 0..60 {
            let w2: Vec<f64> = (0..dim).map(|_| rng.range(-4.0, 9.0)).collect();
            let dt = rng.range(0.05, 1.5);
            let betas: Vec<f64> = w2.iter().map(|w| 1.0 - 0.5 * w * dt * dt).collect();
            if betas.iter().any(|b| (b.abs() - 1.0).abs() < 1e-2) {
                continue;
            }
            let d = with_spectrum(&w2, &mut rng);
            let got = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
            let mut expected: Vec<f64> = w2.iter().flat_map(|&w| leapfrog_roots(w, dt)).collect();
            expected.sort_by(|a, b| b.total_cmp(a));
            for (g, e) in got.iter().zip(&expected) {
                assert!(
                    (g - e).abs() <= 1e-11 * expected[0],
                    "ω² {w2:?} Δt {dt}: {got:?} vs {expected:?}"
                );
            }
            // The complex eigenvalues themselves (phases too): β ± √(β² − 1), or β ± i√(1 − β²),
            // matched greedily to faer's general solve of the amplification matrix.
            let mut solved: Vec<(f64, f64)> = leapfrog::amplification_matrix(&d, dim, dt)
                .eigenvalues()
                .unwrap()
                .iter()
                .map(|z| (z.re, z.im))
                .collect();
            for beta in &betas {
                let roots = if beta.abs() > 1.0 {
                    let r = (beta * beta - 1.0).sqrt();
                    [(beta + r, 0.0), (beta - r, 0.0)]
                } else {
                    let r = (1.0 - beta * beta).sqrt();
                    [(*beta, r), (*beta, -r)]
                };
                for (re, im) in roots {
                    let dist = |z: &(f64, f64)| (z.0 - re).hypot(z.1 - im);
                    let (at, best) = solved
                        .iter()
                        .enumerate()
                        .min_by(|a, b| dist(a.1).total_cmp(&dist(b.1)))
                        .map(|(i, z)| (i, dist(z)))
                        .unwrap();
                    assert!(
                        best <= 1e-11 * expected[0],
                        "ω² {w2:?} Δt {dt}: root ({re}, {im}) vs {solved:?}"
                    );
                    solved.remove(at);
                }
            }
            cases += 1;
        }
    }
    assert!(cases > 100);
    // A physical mode: the cubic spline chain at q = 1 under s = 0.2, k = π has ω² = −1.6.
    let kern = kernel(KernelName::CubicSpline, 1);
    let d = dispersion(&kern, LatticeName::Chain, 1.0)
        .modal(&[PI, 0.0, 0.0])
        .at_stress(0.2);
    let got = leapfrog::amplification_moduli(&d, 1, 0.1).unwrap()[0];
    assert!((got - leapfrog_roots(-1.6, 0.1)[0]).abs() <= 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Eigen fast paths against faer
// ---------------------------------------------------------------------------------------------

fn sym2(a: f64, b: f64, c: f64) -> Sym3 {
    [[a, b, 0.0], [b, c, 0.0], [0.0; 3]]
}

fn sym3(v: [f64; 6]) -> Sym3 {
    [[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    // 2 × 2: the larger-magnitude root is mean ± hypot (relative error a few ε), the other
    // det/that (det errs by ≤ 2ε|a||c| + ε b², so by ≤ 3ε‖A‖_F² / ‖A‖_F). faer adds c·2·ε‖A‖.
    // Tolerance 8 ε ‖A‖_F.
    #[test]
    fn small_eigenvalues_of_random_symmetric_2x2_match_faer(
        a in -1.0f64..1.0, b in -1.0f64..1.0, c in -1.0f64..1.0, e in -20i32..20,
    ) {
        let sc = 2f64.powi(e);
        let m = sym2(a * sc, b * sc, c * sc);
        let small = eigen::eigenvalues_small(&m, 2);
        let faer = faer_eigenvalues(&m, 2);
        let tol = 8.0 * EPS * frobenius(&m, 2);
        prop_assert!(small[0] <= small[1]);
        for i in 0..2 {
            prop_assert!((small[i] - faer[i]).abs() <= tol, "{:?} vs {:?}", small, faer);
        }
    }

    // 3 × 3 (Smith's trigonometric method): an error δ in cos 3φ moves φ by δ/(3 sin 3φ), and
    // sin 3φ ∝ Π gaps / r³, so to first order an eigenvalue errs by ≈ ε r²/gap. Tolerance
    // 32 ε ‖A‖_F (1 + ‖A‖_F/gap_min), gap_min the smallest separation of faer's eigenvalues.
    #[test]
    fn small_eigenvalues_of_random_symmetric_3x3_match_faer(
        v in prop::array::uniform6(-1.0f64..1.0), e in -20i32..20,
    ) {
        let sc = 2f64.powi(e);
        let m = sym3(v.map(|x| x * sc));
        let small = eigen::eigenvalues_small(&m, 3);
        let faer = faer_eigenvalues(&m, 3);
        let norm_a = frobenius(&m, 3);
        let gap = (faer[1] - faer[0]).min(faer[2] - faer[1]);
        let tol = 32.0 * EPS * norm_a * (1.0 + norm_a / gap);
        prop_assert!(small[0] <= small[1] && small[1] <= small[2]);
        for i in 0..3 {
            prop_assert!((small[i] - faer[i]).abs() <= tol, "{:?} vs {:?}", small, faer);
        }
    }

    // Diagonal input takes the exact path: the sorted diagonal.
    #[test]
    fn small_eigenvalues_of_diagonal_3x3_are_the_sorted_diagonal(d in prop::array::uniform3(-1.0f64..1.0)) {
        let m = sym3([d[0], d[1], d[2], 0.0, 0.0, 0.0]);
        let mut sorted = d;
        sorted.sort_by(f64::total_cmp);
        prop_assert_eq!(eigen::eigenvalues_small(&m, 3), sorted);
    }
}

// ---------------------------------------------------------------------------------------------
// Symbolic chain dispersion
// ---------------------------------------------------------------------------------------------

/// Interior breakpoints and support of each polynomial kernel's shape (docs/conventions.md's
/// table).
fn breakpoints(name: KernelName) -> Vec<Rational> {
    match name {
        KernelName::CubicSpline => vec![int(1), int(2)],
        KernelName::QuarticSpline => vec![rat(1, 2), rat(3, 2), rat(5, 2)],
        KernelName::QuinticSpline => vec![int(1), int(2), int(3)],
        KernelName::WendlandC2
        | KernelName::WendlandC4
        | KernelName::WendlandC6
        | KernelName::WendlandC8
        | KernelName::Wendland { .. } => vec![int(2)],
        KernelName::Gaussian | KernelName::File(_) => unreachable!(),
    }
}

#[test]
fn symbolic_interval_ends_are_the_nearest_breakpoint_fractions() {
    // lo = max{b/n ≤ q}, hi = min{b/n > q} over breakpoints b and n ≥ 1 (none past the support).
    // (2/3 is left out: see the ignored test below.)
    let spacings = [
        rat(1, 5),
        rat(3, 10),
        rat(1, 2),
        rat(4, 5),
        rat(1, 1),
        rat(6, 5),
        rat(7, 4),
        rat(11, 5),
        rat(27, 10),
        rat(16, 5),
    ];
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let bps = breakpoints(name);
        for q in &spacings {
            let mut lo = int(0);
            let mut hi: Option<Rational> = None;
            for b in &bps {
                for n in 1..200 {
                    let c = b / int(n);
                    if &c <= q && c > lo {
                        lo = c.clone();
                    }
                    if &c > q && hi.as_ref().is_none_or(|h| &c < h) {
                        hi = Some(c);
                    }
                }
            }
            let cd = symbolic::chain_dispersion(&kern, to_f64(q)).unwrap();
            assert_eq!(cd.lo, lo, "{name} q={q}");
            assert_eq!(cd.hi, hi, "{name} q={q}");
        }
    }
    let cubic = kernel(KernelName::CubicSpline, 1);
    let cd = symbolic::chain_dispersion(&cubic, 0.8).unwrap();
    assert_eq!((cd.lo, cd.hi), (rat(2, 3), Some(int(1))));
    assert!(symbolic::chain_dispersion(&kernel(KernelName::Gaussian, 1), 1.0).is_err());
}

#[test]
fn symbolic_interval_of_the_spacing_two_thirds_starts_at_two_thirds() {
    // 2/3 is the simplest rational that rounds to the f64 2.0/3.0 (the doc's definition).
    assert_eq!(to_f64(&rat(2, 3)), 2.0 / 3.0);
    assert_eq!(sphstab::poly::rational_near(2.0 / 3.0), rat(2, 3));
    let cd = symbolic::chain_dispersion(&kernel(KernelName::CubicSpline, 1), 2.0 / 3.0).unwrap();
    assert_eq!((cd.lo, cd.hi), (rat(2, 3), Some(int(1))));
}

/// Horner's a-priori bound for a polynomial with f64 coefficients c_i at x:
/// `|p̂(x) − p(x)| ≤ γ_{2n} Σ|c_i||x|^i` (Higham eq. 5.3), plus the rounding of the c_i.
fn horner_bound(p: &sphstab::poly::Poly, x: f64) -> f64 {
    let c = p.coeffs();
    let sum: f64 = c
        .iter()
        .enumerate()
        .map(|(i, ci)| to_f64(ci).abs() * x.abs().powi(i as i32))
        .sum();
    (2.0 * c.len() as f64 + 2.0) * EPS * sum
}

#[test]
fn symbolic_chain_dispersion_matches_the_lattice_sums_across_its_interval() {
    // ω² = (1 + 2s) G²/F² − s H/F with G = Σ A_n sin nk, H = Σ B_n sin²(nk/2). The tolerance
    // propagates the Horner bounds δF, δG, δH to first order, plus 16 ε of the term scale for
    // the lattice-sum side. Measured worst: 1.2e-12 absolute (Wendland C6, large coefficients).
    let mut rng = Rng(41);
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        for q0 in [0.3, 0.55, 0.8, 1.2, 1.7, 2.2] {
            let cd = symbolic::chain_dispersion(&kern, q0).unwrap();
            let lo = to_f64(&cd.lo);
            let hi = cd.hi.as_ref().map_or(lo + 1.0, to_f64);
            for _ in 0..40 {
                let q = rng.range(lo, hi);
                let (s, k) = (rng.range(-0.5, 0.5), rng.range(0.0, PI));
                let disp = dispersion(&kern, LatticeName::Chain, q);
                let (a, b) = disp.chain_modal(k);
                let expected = (1.0 + 2.0 * s) * a - s * b;
                let got = cd.omega2(q, s, k);
                let ev = |p: &sphstab::poly::Poly| -> f64 {
                    p.coeffs()
                        .iter()
                        .rev()
                        .fold(0.0, |acc, c| acc * q + to_f64(c))
                };
                let f = ev(&cd.density);
                let g: f64 = cd
                    .slope
                    .iter()
                    .enumerate()
                    .map(|(i, p)| ev(p) * ((i + 1) as f64 * k).sin())
                    .sum();
                let h: f64 = cd
                    .curvature
                    .iter()
                    .enumerate()
                    .map(|(i, p)| ev(p) * (0.5 * (i + 1) as f64 * k).sin().powi(2))
                    .sum();
                let df = horner_bound(&cd.density, q);
                let dg: f64 =
                    cd.slope.iter().map(|p| horner_bound(p, q)).sum::<f64>() + 8.0 * EPS * g.abs();
                let dh: f64 = cd.curvature.iter().map(|p| horner_bound(p, q)).sum::<f64>()
                    + 8.0 * EPS * h.abs();
                let sym_bound = (1.0 + 2.0 * s.abs())
                    * (2.0 * g.abs() * dg / (f * f) + 2.0 * g * g * df / f.powi(3))
                    + s.abs() * (dh / f + h.abs() * df / (f * f));
                let own = sums(&kern, LatticeName::Chain, q);
                let tol = 2.0 * sym_bound + 16.0 * EPS * own.abs_scale(&[k, 0.0, 0.0], s) + 1e-300;
                assert!(
                    (got - expected).abs() <= tol,
                    "{name} q={q} in [{}, {:?}) s={s} k={k}: {got} vs {expected} (tol {tol:e})",
                    cd.lo,
                    cd.hi
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Onset of instability on the chain
// ---------------------------------------------------------------------------------------------

#[test]
fn cubic_spline_tension_onset_interval_is_exactly_two_thirds_to_two() {
    // Σ_{n odd} f''(nq) with f'' = −3 + 9x/2 (x < 1), 3(2 − x)/2 (1 ≤ x < 2):
    // on (1/2, 2/3) it is f''(q) + f''(3q) = −3 + 9q/2 + 3 − 9q/2 ≡ 0 (no interval either way);
    // on [2/3, 1) only f''(q) = −3 + 9q/2 > 0 for q > 2/3; on [1, 2) f''(q) = 3(2 − q)/2 > 0.
    let cubic = kernel(KernelName::CubicSpline, 1);
    let iv = onset::onset_intervals(&cubic, 0.5, 2.0);
    assert_eq!(iv.tension.len(), 1, "{:?}", iv.tension);
    let (a, b) = &iv.tension[0];
    assert_eq!(a.as_exact(), Some(&rat(2, 3)));
    assert_eq!(b.as_exact(), Some(&int(2)));
    assert!(iv.compression.is_empty(), "{:?}", iv.compression);
}

/// `(a(k), b(k), b_abs(k))` on the chain from sums written here: `a = (m/ρ0)²(2 Σ W'(nq) sin nk)²`,
/// `b = 8 (m/ρ0) Σ W''(nq) sin²(nk/2)`, and `b` with |W''| (its rounding scale).
fn chain_ab(kern: &Kernel, q: f64, k: f64) -> (f64, f64, f64) {
    let mut w = kern.radial(0.0, 1.0).w;
    let (mut g, mut b, mut b_abs) = (0.0, 0.0, 0.0);
    let mut n = 1;
    while (n as f64) * q < kern.support() {
        let v = kern.radial(n as f64 * q, 1.0);
        w += 2.0 * v.w;
        g += v.dw * (n as f64 * k).sin();
        let s2 = (0.5 * n as f64 * k).sin().powi(2);
        b += v.d2w * s2;
        b_abs += v.d2w.abs() * s2;
        n += 1;
    }
    let mor = 1.0 / w;
    (4.0 * mor * mor * g * g, 8.0 * mor * b, 8.0 * mor * b_abs)
}

/// Brute-force critical stress of one sign: bisection over s of "some k of the set has
/// ω²(k, s) < −τ", τ = 64 ε ((1 + 2|s|) a + |s| b_abs) the rounding of ω² at that k (so modes
/// whose ω² is only rounding never count). The k-set: 4096 uniform points of (0, π] (π
/// included), 61 log-spaced points in [1e-7, 1e-3] (for onsets in the long-wavelength limit),
/// then 2001 points within one grid step of the first unstable k. The unstable set in s is a
/// half-line (ω² is linear in s), so bisection applies; it runs to adjacent floats.
///
/// Accuracy: for an interior minimum of a/(b − 2a) at k*, a grid of step δ errs by
/// ≤ |h''|δ²/8 ≈ 1e-13 |h''| after the zoom (δ ≈ 8e-7); in the k → 0 limit h = L + O(k²) errs by
/// O(1e-14); the threshold shifts s by τ/|b − 2a| ≈ 1e-14 relative. Hence 1e-8 is safe — except
/// where the critical mode is the k → π limit of a 0/0 ratio (b's zone-boundary sum cancelling
/// exactly), which no floating-point scan resolves; such spacings are not used here.
fn brute_critical_stress(kern: &Kernel, q: f64, sign: f64) -> Option<f64> {
    let n1 = 4096;
    let mut ks: Vec<f64> = (1..=n1).map(|j| PI * j as f64 / n1 as f64).collect();
    ks.extend((0..=60).map(|j| 10f64.powf(-7.0 + 4.0 * j as f64 / 60.0)));
    let table = |ks: &[f64]| -> Vec<(f64, f64, f64, f64)> {
        ks.iter()
            .map(|&k| {
                let (a, b, ba) = chain_ab(kern, q, k);
                (k, a, b, ba)
            })
            .collect()
    };
    let unstable_at = |t: &[(f64, f64, f64, f64)], s: f64| -> Option<f64> {
        let mut best = (0.0, 0.0);
        for &(k, a, b, ba) in t {
            let w2 = (1.0 + 2.0 * s) * a - s * b;
            let margin = w2 + 64.0 * EPS * ((1.0 + 2.0 * s.abs()) * a + s.abs() * ba);
            if margin < best.1 {
                best = (k, margin);
            }
        }
        (best.1 < 0.0).then_some(best.0)
    };
    let bisect = |t: &[(f64, f64, f64, f64)]| -> Option<(f64, f64)> {
        let far = sign * 1e6;
        unstable_at(t, far)?;
        let (mut stable, mut unstable) = (0.0f64, far);
        loop {
            let mid = 0.5 * (stable + unstable);
            if mid == stable || mid == unstable {
                break;
            }
            if unstable_at(t, mid).is_some() {
                unstable = mid;
            } else {
                stable = mid;
            }
        }
        Some((unstable, unstable_at(t, unstable).expect("unstable end")))
    };
    let (_, k1) = bisect(&table(&ks))?;
    let step = (PI / n1 as f64).min(k1);
    ks.extend(
        (0..=2000)
            .map(|j| k1 - step + 2.0 * step * j as f64 / 2000.0)
            .filter(|&k| k > 0.0 && k <= PI),
    );
    bisect(&table(&ks)).map(|(s, _)| s)
}

#[test]
fn critical_tension_vanishes_inside_the_exact_tension_intervals() {
    // Inside an interval b(π) > 0 and a(π) = 0, so any s > 0 grows: s_t = 0 up to rounding
    // (a(π) = (m/ρ0)²(2Σ W' sin nπ)² ≈ 1e-33 with sin nπ ≈ n·1.2e-16).
    let mut checked = 0;
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let iv = onset::onset_intervals(&kern, 0.5, kern.support());
        assert!(!iv.tension.is_empty());
        for (a, b) in &iv.tension {
            let (lo, hi) = (a.value(), b.value());
            for i in 1..10 {
                let q = lo + (hi - lo) * i as f64 / 10.0;
                let c = onset::critical_stress(&kern, q).unwrap();
                let st = c.tension.expect("unstable in tension");
                assert!((0.0..1e-12).contains(&st), "{name} q={q}: s_t = {st}");
                let brute = brute_critical_stress(&kern, q, 1.0).unwrap();
                assert!(brute < 1e-12, "{name} q={q}: brute force s_t = {brute}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 54);
}

#[test]
fn critical_tension_is_positive_outside_the_exact_tension_intervals() {
    // Spacings in [1/2, support + 1/2] at least 0.02 from every interval end (s_t → 0
    // continuously at an end, like (q − end)^p: at 1e-3 past 1/2 the quintic spline's is 1e-14).
    // Past the support nothing interacts (None).
    let mut checked = 0;
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let (lo, hi) = (0.5, kern.support() + 0.5);
        let iv = onset::onset_intervals(&kern, 0.4, hi + 0.1);
        for i in 0..=120 {
            let q = lo + (hi - lo) * i as f64 / 120.0 + 1e-3;
            let near_or_inside = iv
                .tension
                .iter()
                .any(|(a, b)| q > a.value() - 0.02 && q < b.value() + 0.02);
            if near_or_inside {
                continue;
            }
            let c = onset::critical_stress(&kern, q).unwrap();
            if let Some(st) = c.tension {
                assert!(
                    st > 1e-12,
                    "{name} q={q}: s_t = {st} outside {:?}",
                    iv.tension
                );
            } else {
                assert!(
                    q >= kern.support(),
                    "{name} q={q}: no tension onset inside the support"
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn critical_stress_matches_a_brute_force_bisection_over_stress() {
    // Spacings whose critical modes are resolved (interior minima, zone boundary with b(π) ≠ 0,
    // or no onset): quartic spline at 0.36..0.46 has interior tension minima at k ≈ 1.9–2.1.
    let cases = [
        (KernelName::QuarticSpline, 0.3623),
        (KernelName::QuarticSpline, 0.4123),
        (KernelName::QuarticSpline, 0.4623),
        (KernelName::CubicSpline, 0.9123),
        (KernelName::CubicSpline, 1.3123),
        (KernelName::CubicSpline, 1.7123),
        (KernelName::QuinticSpline, 0.9123),
        (KernelName::QuinticSpline, 1.5123),
        (KernelName::WendlandC2, 0.8123),
        (KernelName::WendlandC2, 1.4123),
        (KernelName::WendlandC6, 0.7123),
        (KernelName::WendlandC6, 1.2123),
    ];
    let mut nontrivial = 0;
    for (name, q) in cases {
        let kern = kernel(name, 1);
        let c = onset::critical_stress(&kern, q).unwrap();
        for (sign, got) in [(1.0, c.tension), (-1.0, c.compression)] {
            let brute = brute_critical_stress(&kern, q, sign);
            match (got, brute) {
                (Some(x), Some(y)) => {
                    assert!(
                        (x - y).abs() <= 1e-8 * y.abs().max(1.0),
                        "{name} q={q} sign {sign}: {x} vs brute {y}"
                    );
                    if y.abs() > 1e-6 {
                        nontrivial += 1;
                    }
                }
                (None, None) => {}
                _ => panic!("{name} q={q} sign {sign}: crate {got:?} vs brute {brute:?}"),
            }
        }
    }
    assert_eq!(
        nontrivial, 3,
        "the quartic cases have s_t ≈ 7.8e-5, 3.0e-3, 6.6e-3"
    );
}

/// `m/ρ0` and the k → 0 moments `A0 = lim a/k² = 4(m/ρ0)²(Σ n W'(nq))²`,
/// `B0 = lim b/k² = 2 (m/ρ0) Σ n² W''(nq)` on the chain.
fn chain_moments(kern: &Kernel, q: f64) -> (f64, f64, f64) {
    let mut w = kern.radial(0.0, 1.0).w;
    let (mut g, mut b) = (0.0, 0.0);
    let mut n = 1;
    while (n as f64) * q < kern.support() {
        let v = kern.radial(n as f64 * q, 1.0);
        let x = n as f64;
        w += 2.0 * v.w;
        g += v.dw * x;
        b += v.d2w * x * x;
        n += 1;
    }
    let mor = 1.0 / w;
    (mor, 4.0 * mor * mor * g * g, 2.0 * mor * b)
}

#[test]
fn critical_compression_is_the_long_wavelength_limit_where_sound_speed_vanishes_first() {
    // s_c = sup over k of a/(b − 2a) on b < 2a, here approached as k → 0, where
    // a/(b − 2a) → A0/(B0 − 2A0): the stress at which c_eff² = (1 + 2s)A0 − s B0 vanishes.
    let cases = [
        (KernelName::CubicSpline, 0.7123),
        (KernelName::CubicSpline, 0.8123),
        (KernelName::QuinticSpline, 0.6623),
        (KernelName::WendlandC2, 1.0123),
        (KernelName::WendlandC2, 1.1623),
        (KernelName::WendlandC4, 0.8623),
    ];
    for (name, q) in cases {
        let kern = kernel(name, 1);
        let (_, a0, b0) = chain_moments(&kern, q);
        let limit = a0 / (b0 - 2.0 * a0);
        let brute = brute_critical_stress(&kern, q, -1.0).unwrap();
        assert!(
            (brute - limit).abs() <= 1e-8 * limit.abs(),
            "{name} q={q}: brute {brute} vs limit {limit}"
        );
        let got = onset::critical_stress(&kern, q)
            .unwrap()
            .compression
            .unwrap();
        assert!(
            (got - limit).abs() <= 1e-8 * limit.abs(),
            "{name} q={q}: {got} vs limit {limit}"
        );
    }
}

#[test]
fn critical_compression_is_none_where_the_cubic_spline_chain_resists_any_compression() {
    let cubic = kernel(KernelName::CubicSpline, 1);
    // (At q = 0.65 compression past s ≈ −6.09 does destabilise: the long-wavelength sound speed
    // vanishes there, which `critical_compression_is_the_long_wavelength_limit…` covers.)
    for q in [0.55, 0.6] {
        assert_eq!(brute_critical_stress(&cubic, q, -1.0), None, "q={q}");
        // Direct check at s = −0.45 (well past the reported −1/2 + ε): ω² ≥ −rounding everywhere.
        for j in 1..=4096 {
            let k = PI * j as f64 / 4096.0;
            let (a, b, ba) = chain_ab(&cubic, q, k);
            let s: f64 = -0.45;
            let w2 = (1.0 + 2.0 * s) * a - s * b;
            assert!(
                w2 >= -64.0 * EPS * ((1.0 + 2.0 * s.abs()) * a + s.abs() * ba),
                "q={q} k={k}"
            );
        }
        let got = onset::critical_stress(&cubic, q).unwrap().compression;
        assert_eq!(got, None, "q={q}");
    }
}

#[test]
fn critical_tension_of_the_cubic_spline_chain_below_two_thirds_is_the_zone_boundary_limit() {
    // On (1/2, 2/3) the neighbours are q, 2q, 3q and f''(q) + f''(3q) ≡ 0, so with k = π − ε:
    // g = Σ(−1)^{n+1} W'(nq) sin nε ≈ ε A, A = Σ(−1)^{n+1} n W'(nq) = (2/3)·3(1−2q)² = 2x²,
    // b = 8(m/ρ0) Σ(−1)^n W''(nq) sin²(nε/2) ≈ 2(m/ρ0) ε² C, C = Σ(−1)^n n² W''(nq)
    // = (2/3)(−f''(q) + 4f''(2q) − 9f''(3q)) = (2/3)·12(2q − 1) = 8x, x = 2q − 1. So
    // a/(b − 2a) → 2(m/ρ0)A²/(C − 4(m/ρ0)A²) = μx³/(1 − 2μx³), μ = m/ρ0, approached from above.
    let cubic = kernel(KernelName::CubicSpline, 1);
    for q in [0.51, 0.55, 0.6, 0.65] {
        let (mu, _, _) = chain_moments(&cubic, q);
        let x: f64 = 2.0 * q - 1.0;
        let limit = mu * x.powi(3) / (1.0 - 2.0 * mu * x.powi(3));
        // The limit from the cancellation-free sums above, at ε = 1e-6 (O(ε²) from the limit).
        let eps = 1e-6;
        let (mut g, mut b) = (0.0, 0.0);
        for n in 1..=3 {
            let (_, dw, d2w) = cubic_w(n as f64 * q);
            let sg = if n % 2 == 1 { 1.0 } else { -1.0 };
            g += sg * dw * (n as f64 * eps).sin();
            b -= sg * d2w * (0.5 * n as f64 * eps).sin().powi(2);
        }
        let (a, b) = (4.0 * mu * mu * g * g, 8.0 * mu * b);
        let near = a / (b - 2.0 * a);
        assert!(
            near >= limit && near - limit <= 1e-9 * limit,
            "q={q}: {near} vs {limit}"
        );
        // No other k does better (brute force, which cannot get closer than ~1e-4 to π).
        let brute = brute_critical_stress(&cubic, q, 1.0).unwrap();
        assert!(
            brute >= limit * (1.0 - 1e-12) && brute <= limit * (1.0 + 1e-4),
            "q={q}: {brute}"
        );
        let got = onset::critical_stress(&cubic, q).unwrap().tension.unwrap();
        assert!(
            (got - limit).abs() <= 1e-8 * limit,
            "q={q}: {got} vs {limit}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// k-samples and maps
// ---------------------------------------------------------------------------------------------

#[test]
fn k_sample_counts_are_as_documented_and_exclude_zero() {
    for n in [1usize, 2, 5, 8] {
        for lattice in LatticeName::ALL {
            let l = Lattice::new(lattice);
            let d = l.dim() as u32;
            let ks = ksamples::k_samples(&l, n);
            let expected = match lattice {
                LatticeName::Chain => n,
                LatticeName::Square | LatticeName::Sc => (n + 1).pow(d) - 1,
                _ => (2 * n).pow(d) - 1,
            };
            assert_eq!(ks.len(), expected, "{lattice} N={n}");
            for k in &ks {
                assert!(norm(k) > 1e-12, "{lattice} N={n}: k = 0 sampled");
                for c in &k[l.dim()..] {
                    assert_eq!(*c, 0.0);
                }
            }
            for (i, a) in ks.iter().enumerate() {
                for b in &ks[..i] {
                    assert!(
                        norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]]) > 1e-9,
                        "{lattice}: duplicate"
                    );
                }
            }
        }
        let chain = ksamples::k_samples(&Lattice::new(LatticeName::Chain), n);
        assert_eq!(chain.last().unwrap()[0], PI, "the zone boundary is sampled");
    }
}

#[test]
fn growth_map_equals_a_direct_per_cell_computation_in_kernel_spacing_stress_order() {
    // Direct: per cell, the smallest ω² over the k-samples from `modal(k).at_stress(s)` (and its
    // largest growth rate). The 3D map evaluates exactly this, so the cells agree to the last
    // bit. The chain map takes the lower envelope of the lines a + s(2a − b) and the square map
    // evaluates the entries as M₁ + s(2M₁ − M₂): the same numbers rounded differently, so there
    // the cells agree to the rounding of the entries, 8 ε of (1+2|s|)|M₁| + |s||M₂| per entry,
    // plus the eigenvalue's 8 ε ‖D‖ (Weyl).
    let kernels = vec![KernelName::CubicSpline, KernelName::WendlandC2];
    let spacings = vec![0.7, 1.0, 1.4];
    let stresses = vec![-0.3, 0.0, 0.2];
    for lattice in [LatticeName::Chain, LatticeName::Square, LatticeName::Sc] {
        let spec = map::MapSpec {
            kernels: kernels.clone(),
            lattice,
            spacings: spacings.clone(),
            stresses: stresses.clone(),
            k_samples: 5,
            branch: Branch::All,
        };
        let ticks = AtomicUsize::new(0);
        let last = AtomicUsize::new(0);
        let cells = map::growth_map(&spec, &|done: u64, total: Option<u64>| {
            ticks.fetch_add(1, Ordering::Relaxed);
            last.fetch_max(done as usize, Ordering::Relaxed);
            assert_eq!(total, Some(6), "the total is the (kernel, spacing) rows");
        })
        .unwrap();
        assert_eq!(
            (ticks.load(Ordering::Relaxed), last.load(Ordering::Relaxed)),
            (6, 6),
            "one report per (kernel, spacing) row, counting up to every row"
        );
        assert_eq!(cells.len(), 18);
        let l = Lattice::new(lattice);
        let dim = l.dim();
        let ks = ksamples::k_samples(&l, 5);
        assert_eq!(map::mode_evaluations(&spec), ks.len() * 18);
        let mut i = 0;
        for &name in &kernels {
            let kern = kernel(name, dim);
            for &q in &spacings {
                let disp = dispersion(&kern, lattice, q);
                for &s in &stresses {
                    let cell = &cells[i];
                    assert_eq!(
                        (cell.kernel, cell.spacing, cell.stress),
                        (name, q, s),
                        "order at {i}"
                    );
                    let mut w2_min = f64::INFINITY;
                    let mut gamma_max: f64 = 0.0;
                    let mut tol: f64 = 0.0;
                    for k in &ks {
                        let m = disp.modal(k);
                        let d = m.at_stress(s);
                        let w2 = eigen::min_eigenvalue(&d, dim, k, Branch::All).unwrap();
                        let entries = (1.0 + 2.0 * s.abs()) * max_abs(&m.m1, dim)
                            + s.abs() * max_abs(&m.m2, dim);
                        tol = tol.max(8.0 * EPS * (entries * dim as f64 + frobenius(&d, dim)));
                        w2_min = w2_min.min(w2);
                        gamma_max = gamma_max.max(eigen::growth_rate(w2));
                    }
                    if dim == 3 {
                        assert_eq!(cell.omega2_min, w2_min, "{lattice} {cell:?}");
                        assert_eq!(cell.growth_rate, gamma_max, "{lattice} {cell:?}");
                    } else {
                        assert!(
                            (cell.omega2_min - w2_min).abs() <= tol,
                            "{lattice} {cell:?} vs {w2_min}"
                        );
                        assert!(
                            (cell.growth_rate.powi(2) - gamma_max.powi(2)).abs() <= tol,
                            "{lattice} {cell:?}"
                        );
                    }
                    // The reported k is a sample at which the direct ω² is that minimum.
                    assert!(ks.contains(&cell.k));
                    let at = eigen::min_eigenvalue(
                        &disp.modal(&cell.k).at_stress(s),
                        dim,
                        &cell.k,
                        Branch::All,
                    )
                    .unwrap();
                    assert!(
                        (at - w2_min).abs() <= tol,
                        "{lattice} {cell:?}: ω²(k) = {at}"
                    );
                    i += 1;
                }
            }
        }
        // Tension on the cubic spline at q = 1 grows (chain: γ = √(8·0.2) exactly at k = π).
        let c = cells
            .iter()
            .find(|c| c.kernel == KernelName::CubicSpline && c.spacing == 1.0 && c.stress == 0.2)
            .unwrap();
        assert!(c.growth_rate > 0.5, "{c:?}");
        if dim == 1 {
            assert!((c.growth_rate - 1.6f64.sqrt()).abs() < 1e-12 && c.k[0] == PI);
        }
    }
}
