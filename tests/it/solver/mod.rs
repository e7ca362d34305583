//! Claims about the explicit particle solver (`sphstab::solver`) and the confirmation of the
//! analysis by it (`sphstab::confirm`).
//!
//! Expected values come from independent derivations, never from the code under test:
//! - conservation laws of the discrete equations (pairwise antisymmetric, central forces; the
//!   leapfrog's exact conservation of linear and angular momentum for such forces);
//! - the leapfrog's closed forms: its invariant `v² + ω²(1 − ω²Δt²/4)u²` for a harmonic mode
//!   (energy error bound and Δt² scaling) and its growth factor `λ = x + √(x² − 1)`,
//!   `x = 1 + γ²Δt²/2` for an unstable one;
//! - lattice sums written here (summation density and dynamical matrix `D(k)` of
//!   docs/conventions.md) and an O(N²) brute-force SPH right-hand side (minimum-image pairs,
//!   summation or continuity density, symmetric or EQ 11 momentum equation) written here.
//!
//! Units and conventions are those of docs/conventions.md: h = c = 1, σ > 0 in tension, q = Δx/h,
//! m = Δx^d, k in units of 1/Δx. Randomness is a fixed-seed SplitMix64, so every run tests the same
//! points.

// Index loops mirror the formulas (D_ab, components of x_i − x_j) they implement.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{PI, TAU};

use proptest::prelude::*;
use sphstab::confirm::{ConfirmError, ConfirmResult, ConfirmSpec, confirm};
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{ArtificialViscosity, DensityForm, LinearEos, MomentumName};
use sphstab::solver::lattice_block::{Mode, periodic_block};
use sphstab::solver::model::{EffectCounts, Model, NonFinite, StepError};
use sphstab::solver::neighbours::{NeighbourList, VerletList};
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::rhs as fluid;
use sphstab::solver::simulation::{Simulation, acceleration};
use sphstab::stability::dispersion::LatticeDispersion;

const EPS: f64 = f64::EPSILON;

// ---------------------------------------------------------------------------------------------
// Shared helpers
// ---------------------------------------------------------------------------------------------

use crate::common::Rng;

mod block_modes;
mod confirmation;
mod determinism;
mod energy;
mod named_forms;
mod neighbour_search;
mod non_finite;

fn kernel(name: KernelName, dim: usize) -> Kernel {
    Kernel::new(name, dim).expect("valid kernel and dimension")
}

fn norm(a: &Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The lattice points `n ∈ ℤ^dim \ {0}` with `q|n| < support` (chain or square lattice).
fn lattice_shell(dim: usize, q: f64, support: f64) -> Vec<[i64; 2]> {
    let nmax = (support / q).ceil() as i64 + 1;
    let ny = if dim > 1 { nmax } else { 0 };
    let mut out = Vec::new();
    for a in -nmax..=nmax {
        for b in -ny..=ny {
            let r = q * ((a * a + b * b) as f64).sqrt();
            if (a, b) != (0, 0) && r < support {
                out.push([a, b]);
            }
        }
    }
    out
}

/// Own summation density of the uniform chain/square lattice, self term included:
/// `ρ0 = m (W(0) + Σ_R W(|R|))`, `m = q^d`.
fn lattice_rho0(kern: &Kernel, dim: usize, q: f64) -> f64 {
    let m = q.powi(dim as i32);
    let sum: f64 = lattice_shell(dim, q, kern.support())
        .iter()
        .map(|n| {
            kern.radial(q * ((n[0] * n[0] + n[1] * n[1]) as f64).sqrt(), 1.0)
                .w
        })
        .sum();
    m * (kern.radial(0.0, 1.0).w + sum)
}

/// Own dynamical matrix of docs/conventions.md's linearisation (chain d = 1, square d = 2), full
/// lattice sums: `D = (1 + 2s) μ² g gᵀ − 4 s μ Σ_R H(R) sin²(k·n/2)`, `g = Σ_R sin(k·n) ∇W(R)`,
/// `μ = m/ρ0`, `H = W'' r̂r̂ᵀ + (W'/r)(I − r̂r̂ᵀ)`, k in units of 1/Δx.
fn own_dynamical(kern: &Kernel, dim: usize, q: f64, k: &Vec3, s: f64) -> [[f64; 2]; 2] {
    let mu = q.powi(dim as i32) / lattice_rho0(kern, dim, q);
    let mut g = [0.0; 2];
    let mut hs = [[0.0; 2]; 2];
    for n in lattice_shell(dim, q, kern.support()) {
        let x = [q * n[0] as f64, q * n[1] as f64];
        let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
        let v = kern.radial(r, 1.0);
        let phase = k[0] * n[0] as f64 + k[1] * n[1] as f64;
        let half = (0.5 * phase).sin();
        for a in 0..dim {
            g[a] += phase.sin() * v.dw * x[a] / r;
            for b in 0..dim {
                let nn = x[a] * x[b] / (r * r);
                let id = if a == b { 1.0 } else { 0.0 };
                hs[a][b] += (v.d2w * nn + v.dw / r * (id - nn)) * half * half;
            }
        }
    }
    let mut d = [[0.0; 2]; 2];
    for a in 0..dim {
        for b in 0..dim {
            d[a][b] = (1.0 + 2.0 * s) * mu * mu * g[a] * g[b] - 4.0 * s * mu * hs[a][b];
        }
    }
    d
}

/// Eigenvalues (ascending) of the leading `dim × dim` block of a symmetric 2 × 2 matrix.
fn eig2(d: &[[f64; 2]; 2], dim: usize) -> Vec<f64> {
    if dim == 1 {
        return vec![d[0][0]];
    }
    let (m, p) = (0.5 * (d[0][0] + d[1][1]), 0.5 * (d[0][0] - d[1][1]));
    let r = (p * p + d[0][1] * d[0][1]).sqrt();
    vec![m - r, m + r]
}

/// Commensurate wavevectors `2π m/n` per axis of an `n`-cell block (k = 0 included).
fn block_ks(dim: usize, n: usize) -> Vec<Vec3> {
    let ny = if dim > 1 { n } else { 1 };
    let mut out = Vec::new();
    for a in 0..n {
        for b in 0..ny {
            out.push([TAU * a as f64 / n as f64, TAU * b as f64 / n as f64, 0.0]);
        }
    }
    out
}

/// `(min ω², max ω²)` over the commensurate modes of an `n`-cell block (own lattice sums).
fn block_spectrum(kern: &Kernel, dim: usize, q: f64, n: usize, s: f64) -> (f64, f64) {
    block_ks(dim, n)
        .iter()
        .flat_map(|k| eig2(&own_dynamical(kern, dim, q, k, s), dim))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
            (lo.min(w), hi.max(w))
        })
}

/// The fluid model of docs/conventions.md: h = 1, c = 1, `σ0 = s ρ0`.
fn model(kern: Kernel, rho0: f64, s: f64, density: DensityForm, momentum: MomentumName) -> Model {
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: s * rho0,
    };
    Model {
        momentum,
        ..Model::fluid(kern, 1.0, eos, density)
    }
}

/// An `n × n` square block at spacing q, every particle displaced by a uniform random
/// `±jitter·q` per axis and given a uniform random velocity `±speed` per axis; mass `q²`,
/// density `ρ0 (1 ± 5 %)` at random (used as given by continuity density only). The box is
/// `[0, nq)²`, periodic or open.
fn jittered_square(
    n: usize,
    q: f64,
    jitter: f64,
    speed: f64,
    periodic: bool,
    rho0: f64,
    rng: &mut Rng,
) -> (Particles, Domain) {
    let domain = Domain {
        dim: 2,
        length: [n as f64 * q, n as f64 * q, 0.0],
        periodic: [periodic, periodic, false],
    };
    let mut p = Particles::empty(2);
    for iy in 0..n {
        for ix in 0..n {
            let mut x = [
                (ix as f64 + 0.5 + rng.range(-jitter, jitter)) * q,
                (iy as f64 + 0.5 + rng.range(-jitter, jitter)) * q,
                0.0,
            ];
            domain.wrap(&mut x);
            p.x.push(x);
            p.v.push([rng.range(-speed, speed), rng.range(-speed, speed), 0.0]);
            p.m.push(q * q);
            p.rho.push(rho0 * rng.range(0.95, 1.05));
            p.sigma.push(0.0);
        }
    }
    (p, domain)
}

// ---------------------------------------------------------------------------------------------
// Own brute-force SPH right-hand side
// ---------------------------------------------------------------------------------------------

/// Own minimum image: positions lie in `[0, L)` on periodic axes, so `x_i − x_j ∈ (−L, L)` and
/// one shift by L brings it into `[−L/2, L/2]`.
fn own_separation(dom: &Domain, xi: &Vec3, xj: &Vec3) -> Vec3 {
    let mut d = [0.0; 3];
    for a in 0..dom.dim {
        let l = dom.length[a];
        let mut s = xi[a] - xj[a];
        if dom.periodic[a] {
            if s > 0.5 * l {
                s -= l;
            } else if s < -0.5 * l {
                s += l;
            }
        }
        d[a] = s;
    }
    d
}

/// Every ordered pair `(i, j ≠ i)` with `|x_i − x_j| < radius`, by trying them all:
/// per particle, `(j, x_i − x_j, |x_i − x_j|)` in increasing j.
fn brute_pairs(x: &[Vec3], dom: &Domain, radius: f64) -> Vec<Vec<(usize, Vec3, f64)>> {
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| j != i)
                .filter_map(|j| {
                    let d = own_separation(dom, &x[i], &x[j]);
                    let r = norm(&d);
                    (r < radius).then_some((j, d, r))
                })
                .collect()
        })
        .collect()
}

/// Own summation density, self term included.
fn brute_density(p: &Particles, dom: &Domain, kern: &Kernel) -> Vec<f64> {
    let pairs = brute_pairs(&p.x, dom, kern.support());
    (0..p.len())
        .map(|i| {
            p.m[i] * kern.radial(0.0, 1.0).w
                + pairs[i]
                    .iter()
                    .map(|&(j, _, r)| p.m[j] * kern.radial(r, 1.0).w)
                    .sum::<f64>()
        })
        .collect()
}

/// Own continuity rate `Σ_j m_j (v_i − v_j)·∇_i W_ij`.
fn brute_continuity(p: &Particles, dom: &Domain, kern: &Kernel) -> Vec<f64> {
    let pairs = brute_pairs(&p.x, dom, kern.support());
    (0..p.len())
        .map(|i| {
            pairs[i]
                .iter()
                .map(|&(j, d, r)| {
                    let dv: f64 = (0..3).map(|a| (p.v[i][a] - p.v[j][a]) * d[a]).sum();
                    p.m[j] * kern.radial(r, 1.0).dw / r * dv
                })
                .sum()
        })
        .collect()
}

/// Own acceleration from the given densities, with `σ = σ0 − c²(ρ − ρ0)` and the pair factor
/// `σ_i/ρ_i² + σ_j/ρ_j²` (symmetric) or `(σ_i + σ_j)/(ρ_i ρ_j)` (EQ 11); also returns, per
/// particle, `Σ_j |m_j F_ij ∇W_ij|` (the scale of its round-off).
fn brute_acceleration(
    p: &Particles,
    rho: &[f64],
    dom: &Domain,
    m: &Model,
    form: MomentumName,
) -> (Vec<Vec3>, Vec<f64>) {
    let c2 = m.eos.c * m.eos.c;
    let sigma: Vec<f64> = rho
        .iter()
        .map(|r| m.eos.sigma0 - c2 * (r - m.eos.rho0))
        .collect();
    let pairs = brute_pairs(&p.x, dom, m.kernel.support());
    let mut acc = vec![[0.0; 3]; p.len()];
    let mut scale = vec![0.0; p.len()];
    for i in 0..p.len() {
        for &(j, d, r) in &pairs[i] {
            let f = match form {
                MomentumName::Symmetric => {
                    sigma[i] / (rho[i] * rho[i]) + sigma[j] / (rho[j] * rho[j])
                }
                MomentumName::Paper => (sigma[i] + sigma[j]) / (rho[i] * rho[j]),
            };
            let t = p.m[j] * f * m.kernel.radial(r, 1.0).dw / r;
            for a in 0..3 {
                acc[i][a] += t * d[a];
            }
            scale[i] += (t * r).abs();
        }
    }
    (acc, scale)
}

// ---------------------------------------------------------------------------------------------
// 1. Conservation of linear and angular momentum
// ---------------------------------------------------------------------------------------------

/// Steps of the conservation runs, and their step: the unit-spacing square lattice has
/// ω_max ≈ 1.1 (own lattice sums), so ω_max Δt ≈ 0.06, far inside the leapfrog's limit of 2.
/// (Conservation does not depend on accuracy: it holds for any step that stays finite.)
const CONSERVATION_STEPS: usize = 1000;
const CONSERVATION_DT: f64 = 0.05;

/// Bound on the momentum drift per 1000 steps relative to `Σ m|v|`. Every kick adds
/// `Σ_i m_i Δt/2 a_i`, whose pair terms cancel exactly in exact arithmetic (F_ij = F_ji,
/// ∇_i W_ij = −∇_j W_ji); what remains is the rounding of `v += Δt/2 a` (≤ ε|v_i| per particle)
/// and of the pair sums, a random walk of ≈ √(2000 kicks) ε / √N ≈ 1e-15 relative. 1e-13 is
/// the budget the claim states. The control in [`momentum_drift`] shows that a pair factor that
/// is not symmetric in i, j (`2σ_i/ρ_i²`) leaves a net force of ≳ 1e-4 of the pair terms on the same
/// state, i.e. a drift ~1e10 times the budget.
const MOMENTUM_TOL: f64 = 1e-13;

/// `|Σ m_i a_i| / Σ m_i s_i`, with `s_i = Σ_j |m_j F_ij ∇W_ij|` the magnitude of i's pair terms.
fn net_force(p: &Particles, a: &[Vec3], s: &[f64]) -> f64 {
    let mut f = [0.0; 3];
    for (ai, m) in a.iter().zip(&p.m) {
        for c in 0..3 {
            f[c] += m * ai[c];
        }
    }
    norm(&f) / p.m.iter().zip(s).map(|(m, s)| m * s).sum::<f64>()
}

/// Own acceleration with the one-sided pair factor `F_ij = 2σ_i/ρ_i²` (the symmetric form with
/// j's term replaced by i's): consistent, but not antisymmetric, so it does not conserve momentum.
fn one_sided_acceleration(p: &Particles, dom: &Domain, m: &Model) -> Vec<Vec3> {
    let c2 = m.eos.c * m.eos.c;
    let pairs = brute_pairs(&p.x, dom, m.kernel.support());
    (0..p.len())
        .map(|i| {
            let sigma = m.eos.sigma0 - c2 * (p.rho[i] - m.eos.rho0);
            let mut a = [0.0; 3];
            for &(j, d, r) in &pairs[i] {
                let t =
                    p.m[j] * 2.0 * sigma / (p.rho[i] * p.rho[i]) * m.kernel.radial(r, 1.0).dw / r;
                for c in 0..3 {
                    a[c] += t * d[c];
                }
            }
            a
        })
        .collect()
}

fn momentum_drift(periodic: bool, form: MomentumName, density: DensityForm, seed: u64) -> f64 {
    let (q, s) = (1.0, -0.05);
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let mut rng = Rng(seed);
    let (p, dom) = jittered_square(12, q, 0.1, 0.05, periodic, rho0, &mut rng);
    let mut sim = Simulation::new(p, dom, model(kern, rho0, s, density, form)).expect("finite");
    let p0 = sim.momentum();
    let mut worst: f64 = 0.0;
    for _ in 0..CONSERVATION_STEPS {
        sim.step(CONSERVATION_DT).expect("finite");
        let p = sim.momentum();
        let scale: f64 = sim
            .particles
            .v
            .iter()
            .zip(&sim.particles.m)
            .map(|(v, m)| m * norm(v))
            .sum();
        let dp = norm(&[p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]]);
        worst = worst.max(dp / scale);
    }
    // The jitter must have produced real forces: the run is not a trivial free drift.
    let spread = sim
        .particles
        .rho
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    assert!(
        spread.1 - spread.0 > 0.01 * rho0,
        "density spread {spread:?} too small"
    );
    // Control: on the final state the solver's forces sum to zero to round-off, a one-sided
    // pair factor's do not.
    let p = &sim.particles;
    // Each a_i carries ≤ ~n_i ε s_i of rounding (n_i ≈ 12 pair terms): 1e-14 ≈ 45 ε of Σ m s.
    let (_, scale) = brute_acceleration(p, &p.rho, &sim.domain, &sim.model, form);
    let net = net_force(
        p,
        &acceleration(p, sim.pairs(), &sim.model, &mut EffectCounts::default())
            .expect("sph has no shape error"),
        &scale,
    );
    let control = one_sided_acceleration(p, &sim.domain, &sim.model);
    let one_sided = net_force(p, &control, &scale);
    eprintln!("  net force / Σ m s: solver {net:.1e}, one-sided control {one_sided:.1e}");
    assert!(net < 1e-14, "net force {net:e}");
    assert!(
        one_sided > 1e-4,
        "control: one-sided pair factor gives {one_sided:e}"
    );
    worst
}

#[test]
fn symmetric_sph_conserves_linear_momentum_to_round_off_on_a_jittered_periodic_body() {
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        for density in [DensityForm::Summation, DensityForm::Continuity] {
            let drift = momentum_drift(true, form, density, 11);
            eprintln!("periodic {form:?} {density:?}: max |ΔP|/Σm|v| = {drift:.2e}");
            assert!(
                drift < MOMENTUM_TOL,
                "{form:?} {density:?}: drift {drift:e}"
            );
        }
    }
}

#[test]
fn symmetric_sph_conserves_linear_momentum_to_round_off_on_a_jittered_open_body() {
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        for density in [DensityForm::Summation, DensityForm::Continuity] {
            let drift = momentum_drift(false, form, density, 12);
            eprintln!("open {form:?} {density:?}: max |ΔP|/Σm|v| = {drift:.2e}");
            assert!(
                drift < MOMENTUM_TOL,
                "{form:?} {density:?}: drift {drift:e}"
            );
        }
    }
}

/// Bound on the angular-momentum drift per 1000 steps relative to `Σ m |x − c||v|`. Central pair
/// forces exert no torque, and the leapfrog conserves `Σ m x × v` exactly: a kick changes v
/// along the pair forces at fixed x (torque-free), a drift moves x along v (x × v unchanged).
/// What remains is rounding of the updates of x (≤ ε|x|) and v (≤ ε|v|), a random walk of
/// ≈ √2000 ε ≈ 1e-14 at worst per particle and ≈ 1e-15 for the sum: 1e-13 is the claim's budget.
const ANGULAR_TOL: f64 = 1e-13;

#[test]
fn a_fluid_body_with_open_boundaries_conserves_angular_momentum_about_its_centre() {
    let (q, s, n) = (1.0, -0.05, 12);
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        let mut rng = Rng(21);
        let (mut p, dom) = jittered_square(n, q, 0.1, 0.02, false, rho0, &mut rng);
        // A rigid rotation Ω = 0.05 about the centre on top of the random velocities.
        let c = [0.5 * n as f64 * q, 0.5 * n as f64 * q];
        for (x, v) in p.x.iter().zip(p.v.iter_mut()) {
            v[0] -= 0.05 * (x[1] - c[1]);
            v[1] += 0.05 * (x[0] - c[0]);
        }
        let own_l = |p: &Particles| -> (f64, f64) {
            p.x.iter()
                .zip(&p.v)
                .zip(&p.m)
                .fold((0.0, 0.0), |(l, sc), ((x, v), m)| {
                    let (rx, ry) = (x[0] - c[0], x[1] - c[1]);
                    (
                        l + m * (rx * v[1] - ry * v[0]),
                        sc + m * (rx * rx + ry * ry).sqrt() * norm(v),
                    )
                })
        };
        let sim_model = model(kern.clone(), rho0, s, DensityForm::Summation, form);
        let mut sim = Simulation::new(p, dom, sim_model).expect("finite");
        let (l0, _) = own_l(&sim.particles);
        let lz0 = sim.angular_momentum()[2];
        let (mut worst, mut worst_origin) = (0.0f64, 0.0f64);
        for _ in 0..CONSERVATION_STEPS {
            sim.step(CONSERVATION_DT).expect("finite");
            let (l, scale) = own_l(&sim.particles);
            worst = worst.max((l - l0).abs() / scale);
            // The solver's own diagnostic, about the origin: scale Σ m |x||v|.
            let origin_scale: f64 = sim
                .particles
                .x
                .iter()
                .zip(&sim.particles.v)
                .zip(&sim.particles.m)
                .map(|((x, v), m)| m * norm(x) * norm(v))
                .sum();
            worst_origin = worst_origin.max((sim.angular_momentum()[2] - lz0).abs() / origin_scale);
        }
        eprintln!(
            "angular momentum {form:?}: L0 = {l0:.4}, max |ΔL|/Σm|x−c||v| = {worst:.2e}, \
             solver's L_z about the origin: {worst_origin:.2e}"
        );
        assert!(l0.abs() > 1.0, "the body must rotate: L0 = {l0}");
        assert!(worst < ANGULAR_TOL, "{form:?}: ΔL {worst:e}");
        assert!(
            worst_origin < ANGULAR_TOL,
            "{form:?}: ΔL about origin {worst_origin:e}"
        );
    }
}
