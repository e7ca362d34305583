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

// ---------------------------------------------------------------------------------------------
// 2. Energy
// ---------------------------------------------------------------------------------------------

/// The energy scene: an 8 × 8 periodic square block at q = 1.1 (cubic spline) under compression
/// s = −0.1, every particle displaced by ±0.01 Δx and moving at ±0.01 c. At this spacing every
/// commensurate mode of the block is stable (checked with own lattice sums in the tests).
const ENERGY_CELLS: usize = 8;
const ENERGY_Q: f64 = 1.1;
const ENERGY_S: f64 = -0.1;

/// `(E(0), E(t_n) − E(0) for n = 1..steps, kinetic-energy range)` of the energy scene, with
/// `E = Σ ½m|v|² + Σ m e(ρ)` (summation density, symmetric form).
fn energy_history(dt: f64, steps: usize) -> (f64, Vec<f64>, f64) {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, ENERGY_Q);
    let mut rng = Rng(5);
    let (p, dom) = jittered_square(ENERGY_CELLS, ENERGY_Q, 0.01, 0.01, true, rho0, &mut rng);
    let m = model(
        kern,
        rho0,
        ENERGY_S,
        DensityForm::Summation,
        MomentumName::Symmetric,
    );
    let mut sim = Simulation::new(p, dom, m).expect("finite");
    let e = |sim: &Simulation| sim.kinetic_energy() + sim.internal_energy();
    let e0 = e(&sim);
    let (mut kmin, mut kmax) = (f64::INFINITY, 0.0f64);
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        sim.step(dt).expect("finite");
        out.push(e(&sim) - e0);
        let k = sim.kinetic_energy();
        (kmin, kmax) = (kmin.min(k), kmax.max(k));
    }
    (e0, out, kmax - kmin)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, b| a.max(b.abs()))
}

/// ω_max of the energy scene's block, from own lattice sums (and a check that it is stable).
fn energy_scene_omega_max() -> f64 {
    let kern = kernel(KernelName::CubicSpline, 2);
    let (lo, hi) = block_spectrum(&kern, 2, ENERGY_Q, ENERGY_CELLS, ENERGY_S);
    // k = 0 (translation) gives exactly 0; every other commensurate mode must not grow.
    assert!(
        lo >= -1e-12,
        "the energy scene must be stable: min ω² = {lo}"
    );
    hi.sqrt()
}

/// The leapfrog's energy error bound. For one harmonic mode of frequency ω, kick-drift-kick
/// conserves `Q = ½v² + ½ω²(1 − ω²Δt²/4)u²` exactly (at full steps), so the energy
/// `E = ½v² + ½ω²u² = Q + ⅛ω⁴Δt²u²` moves within `[Q, Q(1 + r)]`, `r = (ωΔt/2)²/(1 − (ωΔt/2)²)`.
/// Summed over the modes of the (nearly linear) perturbation, `|E(t) − E(0)| ≤ r(ω_max) E`, where
/// E is the perturbation's energy: the lattice at rest has e(ρ0) = 0 and the first-order part of
/// `Σ m e(ρ)` vanishes (`Σ_i δρ_i = 0` for pairwise sums), so E(0) itself is that energy. The
/// displacements are 1 % of Δx, so anharmonic corrections are O(1 %): a factor 1.2 covers them.
#[test]
fn leapfrog_keeps_the_energy_of_a_stable_compressed_block_within_its_harmonic_bound_over_1e4_steps()
{
    let wmax = energy_scene_omega_max();
    let dt = 0.3 / wmax;
    let (e0, history, ke_range) = energy_history(dt, 10_000);
    let half = (0.5 * wmax * dt).powi(2);
    let bound = 1.2 * half / (1.0 - half) * e0;
    let worst = max_abs(&history);
    let late = max_abs(&history[5000..]);
    let early = max_abs(&history[..5000]);
    eprintln!(
        "energy: ω_max = {wmax:.4}, Δt = {dt:.4}, E0 = {e0:.4e}, max |ΔE| = {worst:.3e} \
         ({:.2e} of E0), bound {bound:.3e}; first half {early:.3e}, second half {late:.3e}",
        worst / e0
    );
    // The lattice at rest has zero energy (to round-off), so E0 is the perturbation's.
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, ENERGY_Q);
    let (p, dom) = jittered_square(ENERGY_CELLS, ENERGY_Q, 0.0, 0.0, true, rho0, &mut Rng(5));
    let m = model(
        kern,
        rho0,
        ENERGY_S,
        DensityForm::Summation,
        MomentumName::Symmetric,
    );
    let rest = Simulation::new(p, dom, m).expect("finite");
    let e_rest = rest.kinetic_energy() + rest.internal_energy();
    assert!(e_rest.abs() < 1e-9 * e0, "lattice at rest: E = {e_rest:e}");
    // The scene is dynamic: kinetic and internal energy exchange far more than the error.
    assert!(
        ke_range > 0.2 * e0,
        "kinetic energy range {ke_range:e} of E0 = {e0:e}"
    );
    assert!(
        worst < bound,
        "max |ΔE| = {worst:e} exceeds the bound {bound:e}"
    );
    // No secular drift: a symplectic step's error stays bounded (a drifting error would grow
    // by a factor ≈ 2 from the first half of the run to the second).
    assert!(late < 1.5 * early, "late {late:e} vs early {early:e}");
}

/// Δt² scaling of the energy error. Halving Δt divides the amplitude of every mode's energy
/// oscillation `⅛ω⁴Δt²u²` by 4, up to its relative `O((ωΔt)²/4)` correction (≤ 4 % at
/// ω_max Δt = 0.4) and the shift of the oscillation phases over the window, `ω³Δt²T/24` ≤ 0.2
/// rad here (T = 75 steps of the larger Δt), which moves a maximum by O(phase²) ≈ 4 %. The ratio
/// of the maximal errors must therefore lie in 4 (1 ± 0.1) = [3.6, 4.4]; a first-order scheme
/// would give 2.
#[test]
fn leapfrog_energy_error_scales_as_the_square_of_the_step() {
    let wmax = energy_scene_omega_max();
    let mut errors = Vec::new();
    for (f, steps) in [(0.4, 75), (0.2, 150), (0.1, 300)] {
        let (_, history, _) = energy_history(f / wmax, steps);
        errors.push(max_abs(&history));
    }
    let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
    eprintln!("energy error at ω_maxΔt = 0.4, 0.2, 0.1: {errors:?}; ratios {ratios:.3?}");
    for r in ratios {
        assert!(
            (3.6..=4.4).contains(&r),
            "energy error ratio {r} for Δt → Δt/2"
        );
    }
}

/// The energy scene with continuity density: the density starts as the summation density of
/// the jittered block (so the states equal the summation scene's at t = 0).
fn continuity_energy_scene() -> Simulation {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, ENERGY_Q);
    let (p, dom) = jittered_square(ENERGY_CELLS, ENERGY_Q, 0.01, 0.01, true, rho0, &mut Rng(5));
    let summed = model(
        kern.clone(),
        rho0,
        ENERGY_S,
        DensityForm::Summation,
        MomentumName::Symmetric,
    );
    let start = Simulation::new(p, dom, summed).expect("finite");
    let m = model(
        kern,
        rho0,
        ENERGY_S,
        DensityForm::Continuity,
        MomentumName::Symmetric,
    );
    Simulation::new(start.particles, start.domain, m).expect("finite")
}

/// Own specific internal energy of the linear equation of state:
/// `e(ρ) = ∫_{ρ0}^{ρ} p/ρ'² dρ'` with `p = −σ = (p0 − c²ρ0) + c²ρ`,
/// i.e. `(p0 − c²ρ0)(1/ρ0 − 1/ρ) + c² ln(ρ/ρ0)`.
fn own_internal_energy(eos: &LinearEos, rho: f64) -> f64 {
    let (p0, c2) = (-eos.sigma0, eos.c * eos.c);
    (p0 - c2 * eos.rho0) * (1.0 / eos.rho0 - 1.0 / rho) + c2 * (rho / eos.rho0).ln()
}

/// Own kick-drift-kick with continuity density whose density update is centred in time:
/// `ρ¹ = ρ⁰ + Δt ρ̇(x^{½}, v^{½})`, `x^{½} = x⁰ + ½Δt v^{½}` (the midpoint rule for the drift
/// sub-flow `ẋ = v, ρ̇ = R(x, v)` at frozen v). Returns max |E(t) − E(0)| over `steps` steps.
fn own_centred_continuity_energy_error(dt: f64, steps: usize) -> f64 {
    let sim = continuity_energy_scene();
    let (mut p, dom, m) = (sim.particles, sim.domain, sim.model);
    let energy = |p: &Particles| -> f64 {
        (0..p.len())
            .map(|i| {
                let kinetic = 0.5 * norm(&p.v[i]).powi(2);
                p.m[i] * (kinetic + own_internal_energy(&m.eos, p.rho[i]))
            })
            .sum()
    };
    let e0 = energy(&p);
    let mut a = brute_acceleration(&p, &p.rho, &dom, &m, MomentumName::Symmetric).0;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        for (v, ai) in p.v.iter_mut().zip(&a) {
            for c in 0..3 {
                v[c] += 0.5 * dt * ai[c];
            }
        }
        let mut mid = p.clone();
        for (x, v) in mid.x.iter_mut().zip(&p.v) {
            for c in 0..3 {
                x[c] += 0.5 * dt * v[c];
            }
            dom.wrap(x);
        }
        let rate = brute_continuity(&mid, &dom, &m.kernel);
        for (r, d) in p.rho.iter_mut().zip(rate) {
            *r += dt * d;
        }
        for (x, v) in p.x.iter_mut().zip(&p.v) {
            for c in 0..3 {
                x[c] += dt * v[c];
            }
            dom.wrap(x);
        }
        a = brute_acceleration(&p, &p.rho, &dom, &m, MomentumName::Symmetric).0;
        for (v, ai) in p.v.iter_mut().zip(&a) {
            for c in 0..3 {
                v[c] += 0.5 * dt * ai[c];
            }
        }
        worst = worst.max((energy(&p) - e0).abs());
    }
    worst
}

/// With continuity density the symmetric form still conserves `E = Σ ½m|v|² + Σ m e(ρ)` in
/// continuous time (`Σ m v·a = −Σ m (p/ρ²) ρ̇` pair by pair), so a second-order step keeps the
/// error O(Δt²) and bounded, as the own centred variant does (below). (A first-order density
/// update, `ρ̇(xⁿ, v^{½})` alone, leaves an error `½Δt² v·∇ρ̇` per step of fixed sign, so E
/// drifts secularly and its error halves, not quarters, with Δt.) Same window as the summation
/// scaling test.
///
/// The solver updates the density with the
/// trapezoid `½Δt(ρ̇(xⁿ, v^{½}) + ρ̇(xⁿ⁺¹, v^{½}))`, second order like the midpoint rule of the
/// own variant, so the claim tested is the Δt² scaling of both, in the same window and band
/// [3.6, 4.4] as the summation test (same justification), and agreement of the two errors
/// within a factor 2: the two rules differ only in their O(Δt³) local error constants (the
/// trapezoid's is −2 times the midpoint's for the drift sub-flow), while a first-order update
/// would exceed the second-order error by a growing factor and halve with Δt.
#[test]
fn with_continuity_density_the_energy_error_scales_as_the_square_of_the_step() {
    let wmax = energy_scene_omega_max();
    let mut solver = Vec::new();
    let mut own = Vec::new();
    for (f, steps) in [(0.4, 75), (0.2, 150), (0.1, 300)] {
        let dt = f / wmax;
        let mut sim = continuity_energy_scene();
        // Own energy, from own e(ρ), on the solver's state.
        let energy = |sim: &Simulation| -> f64 {
            let p = &sim.particles;
            (0..p.len())
                .map(|i| {
                    p.m[i]
                        * (0.5 * norm(&p.v[i]).powi(2)
                            + own_internal_energy(&sim.model.eos, p.rho[i]))
                })
                .sum()
        };
        let e0 = energy(&sim);
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            sim.step(dt).expect("finite");
            worst = worst.max((energy(&sim) - e0).abs());
        }
        solver.push(worst);
        own.push(own_centred_continuity_energy_error(dt, steps));
    }
    let ratios = [solver[0] / solver[1], solver[1] / solver[2]];
    let own_ratios = [own[0] / own[1], own[1] / own[2]];
    eprintln!(
        "continuity energy error at ω_maxΔt = 0.4, 0.2, 0.1: solver {solver:?} (ratios \
         {ratios:.3?}), own centred {own:?} (ratios {own_ratios:.3?})"
    );
    for r in ratios.into_iter().chain(own_ratios) {
        assert!(
            (3.6..=4.4).contains(&r),
            "energy error ratio {r} for Δt → Δt/2"
        );
    }
    for (s, o) in solver.iter().zip(&own) {
        let f = s / o;
        assert!(
            (0.5..=2.0).contains(&f),
            "solver error {s:e} vs own centred {o:e}: factor {f}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Confirmation of the analysis: growth rates and onset
// ---------------------------------------------------------------------------------------------

/// Own growth rate of the fastest commensurate mode of the block: `√(−min ω²)`.
fn own_block_gamma(kern: KernelName, dim: usize, q: f64, cells: usize, s: f64) -> f64 {
    let (lo, _) = block_spectrum(&kernel(kern, dim), dim, q, cells, s);
    (-lo).max(0.0).sqrt()
}

/// The leapfrog's growth rate `ln λ / Δt`, `λ = x + √(x² − 1)`, `x = 1 + γ²Δt²/2`.
fn own_leapfrog_rate(gamma: f64, dt: f64) -> f64 {
    let x = 1.0 + 0.5 * gamma * gamma * dt * dt;
    (x + (x * x - 1.0).sqrt()).ln() / dt
}

/// Under tension s = 0.2 at q = 1.1 the blocks are tensile-unstable. The default step is
/// `0.05/max(γ, ω_max)`, so the leapfrog's own relative deviation is `γ²Δt²/24 ≤ 1.04e-4` and the
/// fit's window spans ≈ 6.6 e-folds: with the start-up transient and the other modes (seeded at
/// round-off) the error stays far under 1 %, the claim's tolerance (the analysis' rate is the
/// semi-discrete one; 1 % is what the claim states for "matches"). The predicted γ must be the own lattice sums' to
/// 1e-12 relative: both sum the same ≲ 50 shells of f64 terms (≈ 1e-15 each) and
/// differ only in summation order and kernel path (≤ 1e-14 relative), amplified by the
/// cancellation in ω² = (1 + 2s)a − s b by at most ~100 here.
#[test]
fn growth_rates_in_a_periodic_chain_and_square_block_match_the_analysis_within_one_percent() {
    let (q, s) = (1.1, 0.2);
    for kern in [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
    ] {
        for (lattice, cells) in [(LatticeName::Chain, 20), (LatticeName::Square, 10)] {
            let r: ConfirmResult =
                confirm(&ConfirmSpec::fluid(kern, lattice, q, cells), s).expect("confirm runs");
            let own = own_block_gamma(kern, lattice.dim(), q, cells, s);
            let err = r.relative_error.expect("an unstable mode");
            eprintln!(
                "{kern:?} {lattice:?}: γ predicted {:.6} (own {own:.6}), measured {:.6}, \
                 error {err:.2e}, {} steps",
                r.predicted_growth_rate, r.measured_growth_rate, r.steps
            );
            assert!(
                own > 0.0,
                "{kern:?} {lattice:?}: the block must be unstable"
            );
            assert!(
                (r.predicted_growth_rate - own).abs() <= 1e-12 * own,
                "{kern:?} {lattice:?}: predicted {} vs own {own}",
                r.predicted_growth_rate
            );
            assert!(err < 1e-2, "{kern:?} {lattice:?}: relative error {err:e}");
        }
    }
}

/// With an explicit step the solver grows the mode at the leapfrog's `ln λ/Δt`, not at γ. The
/// fit reproduces it to 1e-4: the seeded state differs from the leapfrog's growing eigenvector
/// by O(γ²Δt²), which excites the decaying partner `λ⁻¹` that has decayed by `λ⁻²ⁿ` ≤ e⁻²·⁸ at
/// the window's start (4 A0) and keeps falling, and nonlinear terms are (1e-4)² small. The
/// deviation γ − ln λ/Δt = γ³Δt²/24 (1 + O(γ²Δt²)) then scales with Δt²: the measured ratio
/// between γΔt = 0.4 and 0.2 must be the closed form's (≈ 3.95) to 3 %. The deviations are
/// ≈ 6.6e-3 γ and 1.7e-3 γ, so 3 % on their ratio requires the fit to be good to ≈ 4e-5 at
/// γΔt = 0.2, tighter than the 1e-4 of the first claim: the claim's budget, not a consequence.
/// The step must keep the stable modes inside the leapfrog's limit ω_max Δt < 2 (asserted).
#[test]
fn measured_growth_is_the_leapfrogs_time_discrete_rate_and_its_error_shrinks_as_dt_squared() {
    let (q, s, cells) = (1.1, 0.2, 20);
    let kern = KernelName::CubicSpline;
    let gamma = own_block_gamma(kern, 1, q, cells, s);
    let (_, w2max) = block_spectrum(&kernel(kern, 1), 1, q, cells, s);
    let mut deviation = Vec::new();
    let mut closed = Vec::new();
    for gdt in [0.4, 0.2] {
        let dt = gdt / gamma;
        // The stable modes must stay within the leapfrog's limit ω Δt < 2.
        assert!(w2max.sqrt() * dt < 2.0, "ω_max Δt = {}", w2max.sqrt() * dt);
        let spec = ConfirmSpec {
            dt: Some(dt),
            ..ConfirmSpec::fluid(kern, LatticeName::Chain, q, cells)
        };
        let r = confirm(&spec, s).expect("confirm runs");
        let leap = own_leapfrog_rate(gamma, dt);
        let rel = (r.measured_growth_rate - leap).abs() / leap;
        eprintln!(
            "γΔt = {gdt}: γ = {gamma:.6}, ln λ/Δt = {leap:.6}, measured {:.6} (rel. {rel:.2e})",
            r.measured_growth_rate
        );
        assert!(rel < 1e-4, "γΔt = {gdt}: measured vs ln λ/Δt: {rel:e}");
        deviation.push(gamma - r.measured_growth_rate);
        closed.push(gamma - leap);
    }
    let (measured, expected) = (deviation[0] / deviation[1], closed[0] / closed[1]);
    eprintln!("deviation ratio: measured {measured:.4}, closed form {expected:.4}");
    assert!(
        (measured / expected - 1.0).abs() < 0.03,
        "deviation ratio {measured} vs {expected}"
    );
}

/// On the chain at fixed k, `ω² = (1 + 2s) a − s b` is linear in s, so `γ² = s(b − 2a) − a`
/// and the onset is `s* = a/(b − 2a)` (checked against own lattice sums to 1e-10, a sum of a
/// few f64 shells with one cancellation). At the default step the measured γ² carries the
/// leapfrog's relative deviation `−γ²Δt²/12 ≤ 2e-4` and the fit's error: a deviation of the
/// same relative size at every point only rescales the line and leaves its zero in place, so
/// the onset moves by the spread of the relative errors over the 0.1 s* lever arm, ≲ 1e-2 s*
/// even if they spread by 1e-3. 2 % is the claim's budget.
#[test]
fn simulated_onset_of_the_cubic_spline_chain_is_within_two_percent_of_the_predicted_stress() {
    let (q, cells) = (0.6, 20);
    let k = TAU * 9.0 / cells as f64;
    assert!((k - 0.9 * PI).abs() < 1e-15);
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = LatticeDispersion::new(&kern, &Lattice::new(LatticeName::Chain), q).expect("sums");
    let (a, b) = disp.chain_modal(k);
    let predicted = a / (b - 2.0 * a);
    // Own onset from own lattice sums: D(s) = D(0) + s (D(1) − D(0)).
    let d0 = own_dynamical(&kern, 1, q, &[k, 0.0, 0.0], 0.0)[0][0];
    let d1 = own_dynamical(&kern, 1, q, &[k, 0.0, 0.0], 1.0)[0][0];
    let own = -d0 / (d1 - d0);
    assert!(
        (predicted - own).abs() <= 1e-10 * own.abs(),
        "analysis onset {predicted} vs own {own}"
    );
    let spec = ConfirmSpec {
        mode: Some([k, 0.0, 0.0]),
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, q, cells)
    };
    let points: Vec<(f64, f64)> = [1.1, 1.25, 1.5, 2.0]
        .iter()
        .map(|f| {
            let s = f * predicted;
            let r = confirm(&spec, s).expect("confirm runs");
            assert!(r.measured_growth_rate > 0.0, "s = {s}: no growth measured");
            (s, r.measured_growth_rate.powi(2))
        })
        .collect();
    let n = points.len() as f64;
    let ms = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mg = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - ms) * (p.1 - mg)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - ms).powi(2)).sum();
    let slope = sxy / sxx;
    let onset = ms - mg / slope;
    let rel = (onset - predicted).abs() / predicted.abs();
    eprintln!(
        "chain onset: predicted s* = {predicted:.6} (own {own:.6}), simulated {onset:.6}, \
         error {rel:.2e}; slope {slope:.5} vs b − 2a = {:.5}",
        b - 2.0 * a
    );
    assert!(predicted > 0.0, "onset in tension expected: {predicted}");
    assert!(rel < 0.02, "simulated onset {onset} vs {predicted}");
}

/// On the square lattice the fluid's onset is exactly s = 0: at the zone boundary k = (π, 0)
/// every `sin(k·x_j)` vanishes, so the density term M1(k) = 0 and `D(k) = −s M2(k)` — both
/// branches are linear through zero (checked here on own lattice sums), and the transverse one
/// is unstable for s > 0. The sweep across it must find the simulated onset within 2 % of the
/// swept span of zero (the relative target has no meaning at zero).
#[test]
fn the_square_lattice_fluid_goes_unstable_at_zero_stress_in_analysis_and_simulation() {
    let (q, cells) = (1.2, 10);
    let kern = kernel(KernelName::CubicSpline, 2);
    let k = [PI, 0.0, 0.0];
    let d0 = own_dynamical(&kern, 2, q, &k, 0.0);
    let d1 = own_dynamical(&kern, 2, q, &k, 1.0);
    assert!(
        d0.iter().flatten().all(|x| x.abs() < 1e-12),
        "D(π, 0) at s = 0: {d0:?}"
    );
    assert!(
        d1[1][1] < 0.0,
        "the transverse branch must soften in tension: {d1:?}"
    );
    let (lo, hi) = (-0.02, 0.05);
    let sw = sphstab::confirm::sweep_stress(
        &ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Square, q, cells),
        &[lo, 0.0, 0.01, 0.02, 0.035, hi],
    )
    .expect("runs");
    let (p, s) = (
        sw.predicted_onset.expect("an onset in the sweep"),
        sw.simulated_onset.expect("a simulated onset"),
    );
    assert!(p.abs() < 1e-12, "predicted {p}");
    assert!(
        (s - p).abs() < 0.02 * (hi - lo),
        "simulated {s}, predicted {p}"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Neighbour search
// ---------------------------------------------------------------------------------------------

/// Compares the list with the brute-force search: same neighbours in the same (increasing j)
/// set, separations and distances equal to round-off (both form `x_i − x_j` with one image
/// shift, so they differ by at most a few ulps of the box length).
fn assert_neighbours_match(p: &Particles, dom: &Domain, radius: f64) {
    let nl = NeighbourList::build(p, dom, radius);
    let brute = brute_pairs(&p.x, dom, radius);
    let scale = dom.length.iter().fold(radius, |a, &b| a.max(b));
    let tol = 4.0 * EPS * scale;
    let mut total = 0;
    for (i, want) in brute.iter().enumerate() {
        let mut got: Vec<_> = nl.of(i).to_vec();
        got.sort_by_key(|n| n.j);
        let got_j: Vec<usize> = got.iter().map(|n| n.j as usize).collect();
        let want_j: Vec<usize> = want.iter().map(|w| w.0).collect();
        assert_eq!(got_j, want_j, "neighbours of particle {i}");
        for (g, w) in got.iter().zip(want) {
            for c in 0..3 {
                assert!((g.dx[c] - w.1[c]).abs() <= tol, "dx of ({i}, {})", w.0);
            }
            assert!((g.r() - w.2).abs() <= tol, "r of ({i}, {})", w.0);
        }
        total += want.len();
    }
    assert_eq!(nl.pairs(), total);
}

/// The Verlet list after many small moves equals a fresh brute-force search every step: the
/// same pairs within the support, separations to round-off (tolerance as above), and kernel
/// values `W(r)`, `W'(r)/r` to 1e-14 relative (the same f64 evaluation of the same r up to a
/// few ulps of r); the skin saves rebuilds (fewer than one per five steps here) but never a pair.
#[test]
fn the_verlet_list_equals_a_fresh_search_after_every_move() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let h = 0.5;
    let radius = kern.support() * h;
    for periodic in [true, false] {
        let dom = Domain {
            dim: 2,
            length: [6.0, 5.0, 0.0],
            periodic: [periodic, periodic, false],
        };
        let mut rng = Rng(77);
        let mut p = random_particles(2, &dom, 300, &mut rng);
        let v: Vec<Vec3> = (0..p.len())
            .map(|_| [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0])
            .collect();
        let mut verlet = VerletList::new(&p, &dom, &kern, h);
        let steps = 200;
        for _ in 0..steps {
            for (x, vi) in p.x.iter_mut().zip(&v) {
                x[0] += 0.002 * vi[0];
                x[1] += 0.002 * vi[1];
                dom.wrap(x);
            }
            verlet.update(&p, &dom, &kern, h);
            let nl = verlet.list().full();
            let brute = brute_pairs(&p.x, &dom, radius);
            let tol = 4.0 * EPS * 6.0;
            for (i, want) in brute.iter().enumerate() {
                let mut got: Vec<_> = nl.of(i).to_vec();
                got.sort_by_key(|n| n.j);
                let got_j: Vec<usize> = got.iter().map(|n| n.j as usize).collect();
                let want_j: Vec<usize> = want.iter().map(|w| w.0).collect();
                assert_eq!(got_j, want_j, "neighbours of particle {i}");
                for (g, w) in got.iter().zip(want) {
                    assert!((g.r() - w.2).abs() <= tol, "r of ({i}, {})", w.0);
                    for c in 0..2 {
                        assert!((g.dx[c] - w.1[c]).abs() <= tol);
                    }
                    let rv = kern.radial(w.2, h);
                    assert!((g.w - rv.w).abs() <= 1e-14 * rv.w.abs().max(1e-300) + 1e-300);
                    let dwr = rv.dw / w.2;
                    assert!(
                        (g.dwr - dwr).abs() <= 1e-13 * dwr.abs(),
                        "{} vs {dwr}",
                        g.dwr
                    );
                }
            }
        }
        assert!(verlet.skin() > 0.0);
        assert!(
            verlet.rebuilds() > 1 && verlet.rebuilds() < steps / 5,
            "{} rebuilds in {steps} steps",
            verlet.rebuilds()
        );
    }
}

fn random_particles(dim: usize, dom: &Domain, n: usize, rng: &mut Rng) -> Particles {
    let x: Vec<Vec3> = (0..n)
        .map(|_| {
            std::array::from_fn(|a| {
                if a < dim {
                    rng.range(0.0, dom.length[a])
                } else {
                    0.0
                }
            })
        })
        .collect();
    Particles {
        dim,
        v: vec![[0.0; 3]; n],
        m: vec![1.0; n],
        rho: vec![1.0; n],
        sigma: vec![0.0; n],
        dev: Vec::new(),
        x,
    }
}

/// 100 cases from a fixed seed (the same points every run, as the SplitMix64 scenes), with no
/// regression file written (failures print their minimal input).
fn neighbour_config() -> ProptestConfig {
    ProptestConfig {
        cases: 100,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0f11),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(neighbour_config())]


    #[test]
    fn neighbour_list_equals_a_brute_force_minimum_image_search(
        dim in 1usize..=3,
        periodic in proptest::array::uniform3(any::<bool>()),
        sides in proptest::array::uniform3(2.05f64..8.0),
        radius in 0.3f64..1.5,
        n in 0usize..=60,
        seed in any::<u64>(),
    ) {
        let dom = Domain {
            dim,
            length: std::array::from_fn(|a| if a < dim { sides[a] * radius } else { 0.0 }),
            periodic: std::array::from_fn(|a| a < dim && periodic[a]),
        };
        let p = random_particles(dim, &dom, n, &mut Rng(seed));
        assert_neighbours_match(&p, &dom, radius);
    }
}

/// Axes with one or two cells (periodic boxes of 2.05–2.9 radii, open extents below two radii
/// or particles in one plane) visit every cell of the axis, without repeats.
#[test]
fn neighbour_list_equals_a_brute_force_minimum_image_search_in_boxes_with_fewer_than_three_cells_per_axis()
 {
    let cases: [(usize, Vec3, [bool; 3]); 6] = [
        (1, [2.05, 0.0, 0.0], [true, false, false]),
        (1, [1.5, 0.0, 0.0], [false, false, false]),
        (2, [2.05, 2.9, 0.0], [true, true, false]),
        (2, [2.5, 0.7, 0.0], [true, false, false]),
        (3, [2.05, 2.5, 2.9], [true, true, true]),
        (3, [0.5, 2.2, 5.0], [false, true, true]),
    ];
    for (c, (dim, length, periodic)) in cases.into_iter().enumerate() {
        let dom = Domain {
            dim,
            length,
            periodic,
        };
        for n in [0, 1, 2, 17, 60] {
            let p = random_particles(dim, &dom, n, &mut Rng(100 + c as u64));
            assert_neighbours_match(&p, &dom, 1.0);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Non-finite states
// ---------------------------------------------------------------------------------------------

fn small_scene(density: DensityForm, momentum: MomentumName) -> Simulation {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    let (p, dom) = jittered_square(8, 1.0, 0.1, 0.02, true, rho0, &mut Rng(31));
    Simulation::new(p, dom, model(kern, rho0, -0.05, density, momentum)).expect("finite")
}

/// Own scan of a state in the solver's documented order (per particle: position, velocity,
/// density): the first non-finite quantity. A non-finite acceleration always shows up in the
/// velocity after the closing kick, so it need not be seen directly.
fn own_first_non_finite(p: &Particles) -> Option<(usize, &'static str)> {
    (0..p.len()).find_map(|i| {
        if !p.x[i].iter().all(|c| c.is_finite()) {
            Some((i, "position"))
        } else if !p.v[i].iter().all(|c| c.is_finite()) {
            Some((i, "velocity"))
        } else if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
            Some((i, "density"))
        } else {
            None
        }
    })
}

/// A NaN velocity stops the step in which it is drifted, with an error naming that step, its
/// time and the first non-finite particle and quantity (own scan of the stopped state). With
/// summation density that is the particle given the NaN, by its position: the drift puts the
/// NaN there first, its NaN separations fail `r < R` so it has no neighbours and contaminates no
/// one, and positions are checked first. With continuity density the NaN also enters its
/// neighbours' density rates (then their stresses and their neighbours' accelerations), so the
/// first reported particle may be a lower-index neighbour.
#[test]
fn a_nan_velocity_stops_the_run_with_an_error_naming_step_particle_and_quantity() {
    let dt = 0.05;
    for density in [DensityForm::Summation, DensityForm::Continuity] {
        let mut sim = small_scene(density, MomentumName::Symmetric);
        for _ in 0..3 {
            sim.step(dt).expect("finite");
        }
        sim.particles.v[7][1] = f64::NAN;
        let StepError::NonFinite(err) = sim.step(dt).expect_err("a NaN must stop the run") else {
            panic!("a NaN must stop the run as non-finite");
        };
        eprintln!("{density:?}: {err}");
        let (particle, quantity) =
            own_first_non_finite(&sim.particles).expect("the stopped state is non-finite");
        assert_eq!(
            (err.step, err.particle, err.quantity),
            (4, particle, quantity),
            "{density:?}"
        );
        if density == DensityForm::Summation {
            assert_eq!((particle, quantity), (7, "position"));
        }
        assert!((err.time - 4.0 * dt).abs() < 1e-15, "time {}", err.time);
        let text = err.to_string();
        for part in [
            quantity.to_string(),
            format!("particle {particle}"),
            "step 4".to_string(),
        ] {
            assert!(text.contains(&part), "{text:?} lacks {part:?}");
        }
    }
}

#[test]
fn a_nan_in_the_initial_state_is_refused_at_step_zero() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    let (mut p, dom) = jittered_square(8, 1.0, 0.1, 0.02, true, rho0, &mut Rng(32));
    p.v[3][0] = f64::NAN;
    let m = model(
        kern,
        rho0,
        -0.05,
        DensityForm::Summation,
        MomentumName::Symmetric,
    );
    let StepError::NonFinite(err) = Simulation::new(p, dom, m).expect_err("NaN must be refused")
    else {
        panic!("NaN must be refused as non-finite");
    };
    assert_eq!(
        err,
        NonFinite {
            step: 0,
            time: 0.0,
            particle: 3,
            quantity: "velocity"
        }
    );
}

// ---------------------------------------------------------------------------------------------
// 6. Determinism
// ---------------------------------------------------------------------------------------------

/// Every bit of a state: positions, velocities, densities, stresses.
fn state_bits(p: &Particles) -> Vec<u64> {
    let vecs = p.x.iter().chain(&p.v).flat_map(|a| a.iter());
    vecs.chain(&p.rho)
        .chain(&p.sigma)
        .map(|x| x.to_bits())
        .collect()
}

/// Every parallel pass maps particles independently and sums each particle's pairs in list
/// order, and the list's order is fixed: the state is bit for bit the same for any pool. The
/// block has 256 particles, so rayon does split the passes among the threads.
#[test]
fn runs_are_bit_identical_when_repeated_and_for_any_number_of_threads() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    for (density, momentum) in [
        (DensityForm::Summation, MomentumName::Symmetric),
        (DensityForm::Continuity, MomentumName::Paper),
    ] {
        // 40 × 40 particles: four chunks of rows, so both phases of the pair sums and their
        // far terms (the periodic images) take part.
        let run = || {
            let (p, dom) = jittered_square(40, 1.0, 0.1, 0.02, true, rho0, &mut Rng(33));
            let m = model(kern.clone(), rho0, -0.05, density, momentum);
            let mut sim = Simulation::new(p, dom, m).expect("finite");
            for _ in 0..50 {
                sim.step(0.05).expect("finite");
            }
            state_bits(&sim.particles)
        };
        let reference = run();
        assert!(run() == reference, "{density:?}: a repeated run differs");
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            assert!(
                pool.install(run) == reference,
                "{density:?}: the run differs with {threads} threads"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 7. The named density and momentum forms
// ---------------------------------------------------------------------------------------------

/// Own kick-drift-kick step from the brute-force right-hand side: returns `(x¹, v¹, ρ¹)`.
fn own_step(p0: &Particles, dom: &Domain, m: &Model, form: MomentumName, dt: f64) -> Particles {
    let (a0, _) = brute_acceleration(p0, &p0.rho, dom, m, form);
    let mut half = p0.clone();
    for (v, a) in half.v.iter_mut().zip(&a0) {
        for c in 0..3 {
            v[c] += 0.5 * dt * a[c];
        }
    }
    let mut p1 = half.clone();
    for (x, v) in p1.x.iter_mut().zip(&half.v) {
        for c in 0..3 {
            x[c] += dt * v[c];
        }
        dom.wrap(x);
    }
    p1.rho = match m.density {
        DensityForm::Summation => brute_density(&p1, dom, &m.kernel),
        DensityForm::Continuity => {
            let start = brute_continuity(&half, dom, &m.kernel);
            let end = brute_continuity(&p1, dom, &m.kernel);
            (0..p0.len())
                .map(|i| p0.rho[i] + 0.5 * dt * (start[i] + end[i]))
                .collect()
        }
    };
    let (a1, _) = brute_acceleration(&p1, &p1.rho, dom, m, form);
    for (v, a) in p1.v.iter_mut().zip(&a1) {
        for c in 0..3 {
            v[c] += 0.5 * dt * a[c];
        }
    }
    p1
}

/// Largest relative difference of densities, and of velocities relative to `|v| + Δt a_scale`.
fn differences(
    a: &Particles,
    b: &Particles,
    dom: &Domain,
    scale: &[f64],
    dt: f64,
) -> (f64, f64, f64) {
    let (mut drho, mut dv, mut dx) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..a.len() {
        drho = drho.max((a.rho[i] - b.rho[i]).abs() / b.rho[i]);
        let d: Vec3 = std::array::from_fn(|c| a.v[i][c] - b.v[i][c]);
        dv = dv.max(norm(&d) / (norm(&b.v[i]) + dt * scale[i]));
        dx = dx.max(norm(&own_separation(dom, &a.x[i], &b.x[i])));
    }
    (drho, dv, dx)
}

/// Tolerances of the comparison with the own step: density, velocity and position agree to
/// 1e-12 relative. The solver and the brute force sum the same ≲ 20 pair terms per particle in
/// different order, with kernel values through different paths (≤ 1e-14 relative each): a few
/// 1e-14 of the terms' magnitude, which 1e-12 covers with margin. The other form, or the other
/// density rule, differs by the 5 % density scatter times the stress, ≳ 1e-3 relative.
const FORM_TOL: f64 = 1e-12;

fn check_named_forms(density: DensityForm) {
    let dt = 0.05;
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        let kern = kernel(KernelName::CubicSpline, 2);
        let rho0 = lattice_rho0(&kern, 2, 1.0);
        let (given, dom) = jittered_square(10, 1.0, 0.1, 0.05, true, rho0, &mut Rng(41));
        let m = model(kern.clone(), rho0, -0.05, density, form);
        let sim0 = Simulation::new(given.clone(), dom.clone(), m.clone()).expect("finite");
        let mut start = given.clone();
        let summed = brute_density(&given, &dom, &kern);
        let (drho_given, drho_summed) = (0..given.len()).fold((0.0f64, 0.0f64), |(a, b), i| {
            let r = sim0.particles.rho[i];
            (
                a.max((r - given.rho[i]).abs() / r),
                b.max((r - summed[i]).abs() / r),
            )
        });
        match density {
            DensityForm::Summation => {
                // The given density is discarded for the summed one.
                assert!(
                    drho_summed < FORM_TOL,
                    "{form:?}: ρ⁰ vs own sum {drho_summed:e}"
                );
                assert!(drho_given > 1e-2, "{form:?}: ρ⁰ kept the given density");
                start.rho = summed.clone();
            }
            DensityForm::Continuity => {
                assert_eq!(
                    sim0.particles.rho, given.rho,
                    "{form:?}: ρ⁰ must be the given one"
                );
                assert!(drho_summed > 1e-2, "{form:?}: ρ⁰ was summed");
            }
        }
        // The solver's initial accelerations are the named form's, not the other's.
        let other = match form {
            MomentumName::Symmetric => MomentumName::Paper,
            MomentumName::Paper => MomentumName::Symmetric,
        };
        let a_solver = acceleration(
            &sim0.particles,
            sim0.pairs(),
            &sim0.model,
            &mut EffectCounts::default(),
        )
        .expect("sph has no shape error");
        let (a_own, scale) = brute_acceleration(&start, &start.rho, &dom, &m, form);
        let (a_other, _) = brute_acceleration(&start, &start.rho, &dom, &m, other);
        let rel = |x: &[Vec3], y: &[Vec3]| {
            (0..x.len()).fold(0.0f64, |w, i| {
                let d: Vec3 = std::array::from_fn(|c| x[i][c] - y[i][c]);
                w.max(norm(&d) / scale[i])
            })
        };
        let (same, diff) = (rel(&a_solver, &a_own), rel(&a_solver, &a_other));
        assert!(same < FORM_TOL, "{density:?} {form:?}: a vs own {same:e}");
        assert!(
            diff > 1e-3,
            "{density:?} {form:?}: a vs other form only {diff:e}"
        );
        // One step equals the own step of the named density rule and momentum form.
        let mut sim = sim0.clone();
        sim.step(dt).expect("finite");
        let own = own_step(&start, &dom, &m, form, dt);
        let (drho, dv, dx) = differences(&sim.particles, &own, &dom, &scale, dt);
        eprintln!(
            "{density:?} {form:?}: vs own step: ρ {drho:.1e}, v {dv:.1e}, x {dx:.1e}; \
             a vs other form {diff:.1e}"
        );
        assert!(drho < FORM_TOL && dv < FORM_TOL && dx < FORM_TOL * 10.0);
        // Controls: the other density rule and the other form give a different step.
        let swapped = Model {
            density: match density {
                DensityForm::Summation => DensityForm::Continuity,
                DensityForm::Continuity => DensityForm::Summation,
            },
            ..m.clone()
        };
        let (drho_rule, _, _) = differences(
            &sim.particles,
            &own_step(&start, &dom, &swapped, form, dt),
            &dom,
            &scale,
            dt,
        );
        let (_, dv_form, _) = differences(
            &sim.particles,
            &own_step(&start, &dom, &m, other, dt),
            &dom,
            &scale,
            dt,
        );
        eprintln!(
            "{density:?} {form:?}: other density rule differs by {drho_rule:.1e} in ρ, \
             other form by {dv_form:.1e} in v"
        );
        match density {
            // Continuity keeps the given 5 % scatter, which the summed density of x¹ lacks.
            DensityForm::Continuity => assert!(
                drho_rule > 1e-2,
                "{form:?}: summed density differs by only {drho_rule:e}"
            ),
            // Integrating from the summed ρ⁰ misses the sum by the trapezoid's O(Δt³) local
            // error only (≈ 2e-8 here): 1e-9, 1000 × the round-off tolerance, separates the
            // two; and over many steps the density stays the sum of the current positions.
            DensityForm::Summation => {
                for _ in 0..20 {
                    sim.step(dt).expect("finite");
                }
                let summed = brute_density(&sim.particles, &dom, &kern);
                let worst = (0..summed.len()).fold(0.0f64, |w, i| {
                    w.max((sim.particles.rho[i] - summed[i]).abs() / summed[i])
                });
                assert!(
                    worst < FORM_TOL,
                    "{form:?}: ρ after 21 steps vs own sum {worst:e}"
                );
                assert!(
                    drho_rule > 1e3 * FORM_TOL,
                    "{form:?}: the integrated density differs by only {drho_rule:e}"
                );
            }
        }
        assert!(
            dv_form > 1e-4,
            "{density:?} {form:?}: other form differs by only {dv_form:e}"
        );
    }
}

#[test]
fn summation_density_is_recomputed_and_never_integrated_and_the_named_form_alone_is_used() {
    check_named_forms(DensityForm::Summation);
}

#[test]
fn continuity_density_is_integrated_and_not_summed_and_the_named_form_alone_is_used() {
    check_named_forms(DensityForm::Continuity);
}

// ---------------------------------------------------------------------------------------------
// 8. Modes on a block
// ---------------------------------------------------------------------------------------------

/// Seeding `A0 cos(k·R) e` and projecting back returns A0 up to the rounding of the
/// displacements (each ≤ 2 ulps of the box length after wrap and minimum image), i.e.
/// `|ΔA| ≤ 4εL Σ|φ|/Σφ²`; an orthogonal commensurate mode reads zero to the same bound.
#[test]
fn mode_amplitude_reads_back_the_seeded_amplitude() {
    let q = 1.1;
    for (lattice, k, k_other) in [
        (
            LatticeName::Chain,
            [TAU * 3.0 / 10.0, 0.0, 0.0],
            [TAU * 4.0 / 10.0, 0.0, 0.0],
        ),
        (
            LatticeName::Square,
            [TAU * 3.0 / 10.0, TAU / 10.0, 0.0],
            [TAU * 2.0 / 10.0, TAU / 10.0, 0.0],
        ),
        (
            LatticeName::Sc,
            [TAU * 3.0 / 10.0, 0.0, TAU * 5.0 / 10.0],
            [0.0, TAU * 3.0 / 10.0, TAU * 5.0 / 10.0],
        ),
    ] {
        let dim = lattice.dim();
        let mut block = periodic_block(lattice, [10; 3], q);
        let raw = match dim {
            1 => [1.0, 0.0, 0.0],
            2 => [0.6, 0.8, 0.0],
            _ => [0.6, 0.8, 0.3],
        };
        let e: Vec3 = std::array::from_fn(|c| raw[c] / norm(&raw));
        let mode = Mode { k, e, dx: q };
        let other = Mode {
            k: k_other,
            e,
            dx: q,
        };
        let (a0, rate) = (1e-3 * q, 0.7);
        mode.seed(&mut block, a0, rate);
        let phis: Vec<f64> = block.sites.iter().map(|s| mode.shape(s)).collect();
        let l = block.domain.length.iter().fold(0.0f64, |a, &b| a.max(b));
        let bound = 4.0 * EPS * l * phis.iter().map(|p| p.abs()).sum::<f64>()
            / phis.iter().map(|p| p * p).sum::<f64>();
        let a = mode.amplitude(&block.particles, &block.domain, &block.sites);
        let a_other = other.amplitude(&block.particles, &block.domain, &block.sites);
        eprintln!(
            "{lattice:?}: A = {a:e} (A0 = {a0:e}), orthogonal mode {a_other:.1e}, bound {bound:.1e}"
        );
        assert!((a - a0).abs() <= bound, "{lattice:?}: A = {a} vs {a0}");
        assert!(
            a_other.abs() <= bound,
            "{lattice:?}: orthogonal mode reads {a_other}"
        );
        // The velocities are rate · A0 φ e.
        for (v, phi) in block.particles.v.iter().zip(&phis) {
            for c in 0..3 {
                assert!((v[c] - rate * a0 * phi * e[c]).abs() <= EPS * rate * a0);
            }
        }
    }
}

/// A mode fits a periodic block when `k N/2π` is an integer on every axis (N cells of side
/// Δx): 0.9π on 20 cells is 9 turns, on 10 cells 4.5. `confirm` must refuse a mode that does
/// not fit rather than seed a discontinuous one.
#[test]
fn mode_fits_only_commensurate_wavevectors_and_confirm_refuses_the_others() {
    let q = 1.1;
    let block = periodic_block(LatticeName::Square, [10; 3], q);
    let fits = |k: Vec3| {
        Mode {
            k,
            e: [1.0, 0.0, 0.0],
            dx: q,
        }
        .fits(&block.domain)
    };
    assert!(fits([TAU * 3.0 / 10.0, TAU / 10.0, 0.0]));
    assert!(fits([0.0, TAU * 9.0 / 10.0, 0.0]));
    assert!(!fits([TAU * 3.5 / 10.0, 0.0, 0.0]));
    assert!(!fits([TAU * 3.0 / 10.0, 0.9 * PI, 0.0]));
    let chain = periodic_block(LatticeName::Chain, [20; 3], q);
    let fits_chain = |k: f64| {
        Mode {
            k: [k, 0.0, 0.0],
            e: [1.0, 0.0, 0.0],
            dx: q,
        }
        .fits(&chain.domain)
    };
    assert!(fits_chain(0.9 * PI));
    assert!(!fits_chain(0.95 * PI));
    let k = [0.95 * PI, 0.0, 0.0];
    let spec = ConfirmSpec {
        mode: Some(k),
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, q, 20)
    };
    match confirm(&spec, 0.2) {
        Err(ConfirmError::ModeDoesNotFit { k: got, cells }) => {
            assert_eq!((got, cells), (k, 20));
        }
        other => panic!("expected ModeDoesNotFit, got {other:?}"),
    }
}

/// Monaghan's Π for one approaching pair, by hand: `Π = (−α c μ + β μ²)/ρ̄` with
/// `μ = h v·x/(r² + 0.01h²)`, and zero for a receding pair.
#[test]
fn artificial_viscosity_acts_only_on_approaching_pairs_with_monaghans_pi() {
    let av = ArtificialViscosity {
        alpha: 1.0,
        beta: 2.0,
    };
    let (dx, dv) = ([0.8, 0.0, 0.0], [-0.3, 0.0, 0.0]);
    // α = 1, β = 2, c = 1, h = 1, ρ̄ = 1.1.
    let mu: f64 = (0.8 * -0.3) / (0.64 + 0.01);
    let expected = (-mu + 2.0 * mu * mu) / 1.1;
    let got = av.pi(&dx, 0.64, &dv, 1.1, 1.0, 1.0);
    // The same four operations in another order: a few ulps.
    assert!(
        (got - expected).abs() <= 4.0 * f64::EPSILON * expected.abs(),
        "{got} vs {expected}"
    );
    assert!(expected > 0.0);
    assert_eq!(
        av.pi(&dx, 0.64, &[0.3, 0.0, 0.0], 1.1, 1.0, 1.0),
        0.0,
        "receding pairs"
    );
}

/// With viscosity named, momentum is still conserved to round-off (Π_ij is symmetric, ∇W
/// antisymmetric), and the mechanical energy E = kinetic + internal falls below that of the same
/// run without viscosity (dE/dt = −½ Σ m_i m_j Π_ij v_ij·∇_i W_ij ≤ 0 in continuous time).
#[test]
fn artificial_viscosity_conserves_momentum_and_removes_mechanical_energy() {
    let (q, s) = (1.0, -0.05);
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let run = |viscosity: Option<ArtificialViscosity>| {
        let mut rng = Rng(11);
        let (p, dom) = jittered_square(10, q, 0.05, 0.05, true, rho0, &mut rng);
        let m = Model {
            viscosity,
            ..model(
                kern.clone(),
                rho0,
                s,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(p, dom, m).expect("finite");
        let scale: f64 = sim
            .particles
            .v
            .iter()
            .zip(&sim.particles.m)
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1]).sqrt())
            .sum();
        let (p0, e0) = (sim.momentum(), sim.kinetic_energy() + sim.internal_energy());
        for _ in 0..300 {
            sim.step(0.02).expect("finite");
        }
        let p1 = sim.momentum();
        let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt() / scale;
        (drift, e0, sim.kinetic_energy() + sim.internal_energy())
    };
    let (drift_av, e0, e_av) = run(Some(ArtificialViscosity {
        alpha: 1.0,
        beta: 2.0,
    }));
    let (_, e0_plain, e_plain) = run(None);
    assert_eq!(e0, e0_plain, "same initial state");
    // 300 steps of sums of exactly cancelling pair terms: a few hundred ulps of Σ m|v|.
    assert!(drift_av < 1e-13, "momentum drift {drift_av:e}");
    // Without viscosity the leapfrog keeps E within a small bounded error; with it E must fall
    // by much more than that error.
    let plain_err = (e_plain - e0).abs();
    assert!(
        e_av < e0 - 10.0 * plain_err,
        "E: {e0} → {e_av} (without viscosity {e_plain})"
    );
}

/// A uniform body force on a lattice at rest and without stress: no pair force arises (the
/// lattice moves rigidly), so every velocity is exactly `g t` (the leapfrog integrates a constant
/// acceleration exactly) and the total momentum is `M g t`, to round-off.
#[test]
fn a_body_force_accelerates_the_whole_body_uniformly() {
    let q = 0.9;
    let kern = kernel(KernelName::WendlandC2, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let block = sphstab::solver::lattice_block::periodic_block(LatticeName::Square, [8, 8, 1], q);
    let g = [0.01, -0.02, 0.0];
    let m = Model {
        body_force: Some(g),
        scheme: ShapeScheme::Sph,
        potential: None,
        ..model(
            kern,
            rho0,
            0.0,
            DensityForm::Summation,
            MomentumName::Symmetric,
        )
    };
    let mut sim = Simulation::new(block.particles, block.domain, m).expect("finite");
    let (dt, steps) = (0.05, 100);
    for _ in 0..steps {
        sim.step(dt).expect("finite");
    }
    let t = dt * steps as f64;
    let mass: f64 = sim.particles.m.iter().sum();
    // Pair forces of a perfect lattice cancel to round-off (~1e-16 per step of the O(1) sums).
    for v in &sim.particles.v {
        for c in 0..2 {
            assert!(
                (v[c] - g[c] * t).abs() < 1e-12,
                "v = {v:?}, g t = {:?}",
                [g[0] * t, g[1] * t]
            );
        }
    }
    let p = sim.momentum();
    for c in 0..2 {
        assert!((p[c] - mass * g[c] * t).abs() < 1e-12 * mass, "P = {p:?}");
    }
}

/// XSPH changes nothing in a uniform flow (every `v_j − v_i` vanishes), and its
/// mass-weighted correction sums to zero in any flow (antisymmetric pair terms), so the centre
/// of mass still drifts with the momentum.
#[test]
fn xsph_leaves_a_uniform_flow_unchanged_and_keeps_the_centre_of_mass_drift() {
    let q = 1.0;
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let run = |xsph: Option<f64>| {
        let mut block =
            sphstab::solver::lattice_block::periodic_block(LatticeName::Square, [8, 8, 1], q);
        for v in &mut block.particles.v {
            *v = [0.03, 0.01, 0.0];
        }
        let m = Model {
            xsph,
            ..model(
                kern.clone(),
                rho0,
                -0.05,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(block.particles, block.domain, m).expect("finite");
        for _ in 0..50 {
            sim.step(0.05).expect("finite");
        }
        sim.particles.x
    };
    // The lattice's pair forces cancel only to round-off (positions wrap), so the flow stays
    // uniform to ~1e-16 and the XSPH correction is of that size: positions agree to 1e-12.
    let (with, without) = (run(Some(0.5)), run(None));
    let worst = with
        .iter()
        .zip(&without)
        .flat_map(|(a, b)| (0..2).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "uniform flow moved differently by {worst:e}");
    // A random flow: Σ_i m_i δv_i = 0 to round-off, while the corrections themselves are not zero.
    let mut rng = Rng(3);
    let (mut p, dom) = jittered_square(10, q, 0.05, 0.05, true, rho0, &mut rng);
    let nl = sphstab::solver::neighbours::NeighbourList::build_for(&p, &dom, &kern, 1.0);
    p.rho = fluid::summation_density(
        &p,
        &nl,
        &model(
            kern.clone(),
            rho0,
            0.0,
            DensityForm::Summation,
            MomentumName::Symmetric,
        ),
    );
    let corr = fluid::xsph_correction(&p, &nl, 0.5);
    let mut total = [0.0; 3];
    let mut size = 0.0;
    for (c, m) in corr.iter().zip(&p.m) {
        for k in 0..3 {
            total[k] += m * c[k];
            size += (m * c[k]).abs();
        }
    }
    assert!(size > 1e-4, "the corrections are not trivially zero");
    // And the drift uses them: one step moves each particle by Δt·δv_i more than without XSPH.
    let one_step = |xsph: Option<f64>| {
        let m = Model {
            xsph,
            ..model(
                kern.clone(),
                rho0,
                0.0,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(p.clone(), dom.clone(), m.clone()).expect("finite");
        // The drift uses the half-step velocities v + ½Δt a.
        let a = acceleration(
            &sim.particles,
            sim.pairs(),
            &m,
            &mut EffectCounts::default(),
        )
        .expect("sph has no shape error");
        let mut half = sim.particles.clone();
        for (v, ai) in half.v.iter_mut().zip(&a) {
            for k in 0..3 {
                v[k] += 0.005 * ai[k];
            }
        }
        let c = fluid::xsph_correction(&half, &sim.neighbours(), 0.5);
        sim.step(0.01).expect("finite");
        (sim.particles.x, c)
    };
    let ((xa, corr_start), (xb, _)) = (one_step(Some(0.5)), one_step(None));
    for ((a, b), c) in xa.iter().zip(&xb).zip(&corr_start) {
        for k in 0..2 {
            // Both runs share the first kick; the difference is Δt·δv(v½) up to the round-off
            // of positions of size ~10 (1e-14).
            let d = dom.separation(a, b)[k];
            let want = 0.01 * c[k];
            assert!((d - want).abs() <= 1e-13, "{d} vs {want}");
        }
    }
    // Sums of exactly cancelling pairs: a few ulps of the summed magnitudes.
    assert!(
        total.iter().all(|t| f64::abs(*t) < 1e-14 * size),
        "{total:?} of {size}"
    );
}
