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

mod chain_onset;
mod chain_tension;
mod leapfrog_steps;
mod long_waves;
mod samples_and_maps;
mod small_eigen;
mod symbolic_chain;
mod symmetry;
mod zero_stress;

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
