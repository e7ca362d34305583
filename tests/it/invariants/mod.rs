//! Property tests (proptest) of the invariants of the discretised equations and of their linear
//! stability analysis, over random kernels, lattices, spacings, stresses, wavevectors and
//! jittered particle sets (issue 8, item 2):
//!
//! 1. momentum: the symmetric schemes' net force `Σ m_i a_i` vanishes to round-off on any
//!    particle set; the corrected and MLS schemes' does not;
//! 2. `D(k)`: even in k, periodic in the reciprocal lattice, zero at k = 0, equal (matrix and
//!    eigenvalues) to a brute-force lattice sum written here; the dual-number linearisation of
//!    SPH is Hermitian with the closed form's real eigenvalues;
//! 3. Euclidean invariance: translating an open cloud leaves every acceleration unchanged,
//!    rotating it rotates them; `D(Qk) = Q D(k) Qᵀ` for the lattice's point group;
//! 4. analysis = solver: central differences of the solver's accelerations on a periodic block
//!    with a seeded Bloch mode give the closed-form `D(k)` of SPH (entries and eigenvalues),
//!    and the dual-number `D(k)` of the corrected and MLS schemes.
//!
//! Expected values come from the invariants themselves or from sums written here (own primitive
//! vectors of docs/conventions.md, own shells, own reciprocal vectors); every tolerance is a
//! round-off or truncation bound stated next to it. Units and conventions are those of
//! docs/conventions.md: h = c = 1, σ > 0 in tension, q = Δx/h, m = Δx^d, k in units of 1/Δx.
//!
//! Cases come from a fixed proptest seed, so every run tests the same points, and failures
//! write no regression file (they print their shrunk input). Case counts are set per property
//! (`config(n)`); the whole file's 4400 cases run in 11–15 s (two test threads; 13 s with one)
//! in release mode on the shared 2-core development machine at load ≈ 2, over half of it in
//! the dual-number linearisations.

// Index loops mirror the matrix formulas (D_ab, Q_ab, J_ab) they implement.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::Rng;
use common::lattice::{
    cubic_point_group, dispersion, dot, frobenius, kernel, max_diff, nalgebra_eigenvalues, norm,
    primitive, reciprocal, shell,
};
use num_complex::Complex64;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::RngSeed;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{ArtificialStress, ArtificialViscosity, DensityForm, MomentumName};
use sphstab::solver::lattice_block::{Mode, periodic_block};
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::simulation::{Simulation, links_of};
use sphstab::stability::dispersion::Sym3;
use sphstab::stability::eigen::eigenvalues_faer;
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};

mod analysis_and_solver;
mod dynamical_matrix;
mod rigid_motions;

const EPS: f64 = f64::EPSILON;
const TAU: f64 = std::f64::consts::TAU;

// ---------------------------------------------------------------------------------------------
// Shared helpers
// ---------------------------------------------------------------------------------------------

/// `cases` cases from a fixed seed, no regression file.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x1a5_8002),
        ..ProptestConfig::with_cases(cases)
    }
}

fn kernel_names() -> impl Strategy<Value = KernelName> {
    prop::sample::select(KernelName::ALL.to_vec())
}

fn lattice_names() -> impl Strategy<Value = LatticeName> {
    prop::sample::select(LatticeName::ALL.to_vec())
}

fn momentum_forms() -> impl Strategy<Value = MomentumName> {
    prop::sample::select(vec![MomentumName::Symmetric, MomentumName::Paper])
}

fn density_forms() -> impl Strategy<Value = DensityForm> {
    prop::sample::select(vec![DensityForm::Summation, DensityForm::Continuity])
}

/// A wavevector with the components past the dimension zeroed.
fn in_dim(k: [f64; 3], dim: usize) -> Vec3 {
    std::array::from_fn(|a| if a < dim { k[a] } else { 0.0 })
}

/// Spacing `q = Δx/h` at the fraction `u ∈ [0, 1)` of the range used for particle sets in
/// `dim` dimensions (h/Δx from 0.7 to 2.5): in 3D from 0.9 up, so that a neighbourhood holds
/// at most ≈ 160 particles and a block ≈ 500 (the symmetrised MLS costs n² per particle).
fn spacing_for(dim: usize, u: f64) -> f64 {
    let (lo, hi) = match dim {
        1 => (0.4, 1.4),
        2 => (0.5, 1.3),
        _ => (0.9, 1.3),
    };
    lo + u * (hi - lo)
}

// ---------------------------------------------------------------------------------------------
// Lattice sums over the own lattice description (docs/conventions.md; tests/common/lattice.rs)
// ---------------------------------------------------------------------------------------------

/// Own `D(k) = (1 + 2s) μ² g gᵀ − 4 s μ Σ_R H(R) sin²(k·R/2)` over the full shell, with
/// `g = Σ_R sin(k·R) ∇W(R)`, `μ = m/ρ0 = 1/(W(0) + Σ_R W(|R|q))`, `H = ∇∇W`; and the scales of
/// its rounding.
struct OwnD {
    d: Sym3,
    /// The same sum with every term by its absolute value, `(1 + 2|s|) μ² (Σ|sin||∇W|)² +
    /// 4|s| μ Σ max|H| sin²`: the scale of the rounding of D(k).
    scale: f64,
    /// The k-independent bound of `scale` (every sine replaced by one).
    scale0: f64,
    /// Number of shell vectors.
    terms: usize,
    /// Largest |R| in the shell, units of Δx.
    r_max: f64,
}

fn own_dynamical(kern: &Kernel, l: LatticeName, q: f64, k: &Vec3, s: f64) -> OwnD {
    let dim = l.dim();
    let shell = shell(l, kern.support() / q);
    let mut wsum = kern.radial(0.0, 1.0).w;
    let (mut g, mut h) = ([0.0; 3], [[0.0; 3]; 3]);
    let (mut g_abs, mut h_abs, mut g0, mut h0) = (0.0, 0.0, 0.0, 0.0);
    let mut r_max: f64 = 0.0;
    for r in &shell {
        let x = r.map(|c| c * q);
        let dist = norm(&x);
        let v = kern.radial(dist, 1.0);
        wsum += v.w;
        let phase = dot(k, r);
        let (sn, half) = (phase.sin(), (0.5 * phase).sin().powi(2));
        let n = x.map(|c| c / dist);
        let mut hess_max: f64 = 0.0;
        for a in 0..dim {
            g[a] += sn * v.dw * n[a];
            for b in 0..dim {
                let id = if a == b { 1.0 } else { 0.0 };
                let hab = v.d2w * n[a] * n[b] + v.dw / dist * (id - n[a] * n[b]);
                h[a][b] += hab * half;
                hess_max = hess_max.max(hab.abs());
            }
        }
        g_abs += sn.abs() * v.dw.abs();
        h_abs += half * hess_max;
        g0 += v.dw.abs();
        h0 += hess_max;
        r_max = r_max.max(norm(r));
    }
    let mu = 1.0 / wsum;
    let mut d = [[0.0; 3]; 3];
    for a in 0..dim {
        for b in 0..dim {
            d[a][b] = (1.0 + 2.0 * s) * mu * mu * g[a] * g[b] - 4.0 * s * mu * h[a][b];
        }
    }
    let sa = s.abs();
    OwnD {
        d,
        scale: (1.0 + 2.0 * sa) * mu * mu * g_abs * g_abs + 4.0 * sa * mu * h_abs,
        scale0: (1.0 + 2.0 * sa) * mu * mu * g0 * g0 + 4.0 * sa * mu * h0,
        terms: shell.len(),
        r_max,
    }
}

/// The round-off bound of a D(k) summed over the shell in another order, with its phases
/// rounded differently: each of the N terms errs by a few ε relative plus its phase error
/// (`ε (1 + |k||R|)` per primitive step, ≤ 8d of them along R), the sums by N ε of their
/// terms' magnitude, all times the magnitude `scale` of the terms (4 for the two sides and the
/// products).
fn shell_tolerance(own: &OwnD, k_norm: f64, dim: usize) -> f64 {
    4.0 * EPS
        * own.scale.max(f64::MIN_POSITIVE)
        * (own.terms as f64 + 8.0 * dim as f64 * (1.0 + k_norm * own.r_max))
}

/// Orthogonal matrices of the lattice's point group: the chain's reflection, the square's
/// dihedral group D4 (exact entries), the hexagonal D6, the 48 signed permutations of the
/// cubic lattices.
fn point_group(l: LatticeName) -> Vec<Sym3> {
    let planar = |n: usize, cos_sin: &dyn Fn(usize) -> (f64, f64)| {
        let mut out = Vec::new();
        for m in 0..n {
            let (c, s) = cos_sin(m);
            let rot = [[c, -s, 0.0], [s, c, 0.0], [0.0; 3]];
            // Rotation, and rotation after the reflection y → −y.
            out.push(rot);
            out.push([[c, s, 0.0], [s, -c, 0.0], [0.0; 3]]);
        }
        out
    };
    let r3 = 3f64.sqrt() / 2.0;
    match l {
        LatticeName::Chain => vec![
            [[1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]],
            [[-1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]],
        ],
        LatticeName::Square => planar(4, &|m| {
            [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][m]
        }),
        LatticeName::Hexagonal => planar(6, &|m| {
            [
                (1.0, 0.0),
                (0.5, r3),
                (-0.5, r3),
                (-1.0, 0.0),
                (-0.5, -r3),
                (0.5, -r3),
            ][m]
        }),
        _ => cubic_point_group(),
    }
}

fn mat_vec(m: &Sym3, v: &Vec3, dim: usize) -> Vec3 {
    std::array::from_fn(|i| {
        if i < dim {
            (0..dim).map(|j| m[i][j] * v[j]).sum()
        } else {
            0.0
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Particle sets
// ---------------------------------------------------------------------------------------------

/// Conventional cells per axis such that half the box exceeds the support by 0.1 h (the
/// minimum image is then exact for every pair within the support).
fn cells_for(lattice: LatticeName, q: f64, support: f64) -> [usize; 3] {
    let (side, _) = lattice.conventional_cell();
    std::array::from_fn(|a| {
        if a < lattice.dim() {
            ((2.0 * support + 0.2) / (side[a] * q)).ceil() as usize
        } else {
            1
        }
    })
}

/// A block of `lattice` at spacing q, periodic or open, every particle displaced by a uniform
/// random `±jitter·q` per axis and given a random velocity `±0.05` per axis and a density
/// `ρ0 (1 ± 5 %)` (used as given by continuity density only); mass `q^d`.
fn jittered_block(
    lattice: LatticeName,
    q: f64,
    support: f64,
    jitter: f64,
    periodic: bool,
    rho0: f64,
    rng: &mut Rng,
) -> (Particles, Domain) {
    let dim = lattice.dim();
    let mut block = periodic_block(lattice, cells_for(lattice, q, support), q);
    block.domain.periodic = std::array::from_fn(|a| periodic && a < dim);
    let p = &mut block.particles;
    for ((x, v), rho) in p.x.iter_mut().zip(p.v.iter_mut()).zip(p.rho.iter_mut()) {
        for a in 0..dim {
            x[a] += jitter * q * rng.uniform();
            v[a] = 0.05 * rng.uniform();
        }
        block.domain.wrap(x);
        *rho = rho0 * (1.0 + 0.05 * rng.uniform());
    }
    (block.particles, block.domain)
}

/// The fluid model of docs/conventions.md's units with the given kernel, background, scheme and
/// forms.
fn model(
    kern: &Kernel,
    rho0: f64,
    s: f64,
    scheme: ShapeScheme,
    density: DensityForm,
    momentum: MomentumName,
) -> sphstab::solver::model::Model {
    let mut m = common::fluid_model(kern.clone(), rho0, s, scheme);
    m.density = density;
    m.momentum = momentum;
    m
}

// ---------------------------------------------------------------------------------------------
// 1. Momentum conservation
// ---------------------------------------------------------------------------------------------

/// The net force and the scales of its round-off.
struct Balance {
    /// `|Σ_i m_i a_i|`.
    net: f64,
    /// `Σ_I (Σ_J |F_IJ| + |S_I|)`: the magnitude of every pair and self force (the generic pair
    /// forces of `scheme::forces`, for sph the solver's own pair terms, artificial stress
    /// included) plus the artificial viscosity's `m_i m_j |Π_ij ∇_i W_ij|`.
    scale: f64,
    /// Largest neighbour count.
    n_max: usize,
    /// Particles.
    n: usize,
}

impl Balance {
    /// Round-off bound of `|Σ m_i a_i|` when the pair forces are antisymmetric: the two
    /// forces of a pair are the same factors multiplied in another order (≤ 8 ε relative
    /// each, the division by m_i and the multiplication back included), `a_i` sums `n_i` of
    /// them (≤ n_i ε Σ_j|F_ij| / m_i), and the net sums N of the `m_i a_i` (≤ N ε Σ_i m_i |a_i|
    /// ≤ N ε scale): `(n_max + N + 8) ε scale`.
    fn round_off(&self) -> f64 {
        (self.n_max + self.n + 8) as f64 * EPS * self.scale
    }
}

fn momentum_balance(sim: &Simulation) -> Balance {
    let p = &sim.particles;
    let nl = sim.neighbours();
    let links = links_of(p, &nl);
    let cloud = p.cloud(&links);
    let all: Vec<usize> = (0..p.len()).collect();
    let forces = sim
        .model
        .interaction()
        .forces(&cloud, &p.rho, &all)
        .expect("well-posed shape functions");
    let mut scale: f64 = forces
        .iter()
        .map(|f| f.pairs.iter().map(norm).sum::<f64>() + norm(&f.own))
        .sum();
    if let Some(av) = sim.model.viscosity {
        let c = sim.model.sound_speed();
        for i in 0..p.len() {
            for n in nl.of(i) {
                let j = n.j as usize;
                let dv: Vec3 = std::array::from_fn(|a| p.v[i][a] - p.v[j][a]);
                let pi = av.pi(&n.dx, n.r2(), &dv, 0.5 * (p.rho[i] + p.rho[j]), c, 1.0);
                scale += p.m[i] * p.m[j] * (pi * n.dwr).abs() * n.r();
            }
        }
    }
    let mut net = [0.0; 3];
    for (a, m) in sim.accelerations().iter().zip(&p.m) {
        for c in 0..3 {
            net[c] += m * a[c];
        }
    }
    Balance {
        net: norm(&net),
        scale,
        n_max: (0..p.len()).map(|i| nl.of(i).len()).max().unwrap_or(0),
        n: p.len(),
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// SPH with the symmetric or the EQ 11 momentum form, summation or continuity density,
    /// optional artificial viscosity and artificial stress, and the symmetrised MLS: every
    /// pair force is antisymmetric, so the net force is zero to round-off
    /// ([`Balance::round_off`]) on a jittered particle set (every lattice, jitter up to
    /// ±0.2 Δx, random velocities for the viscosity), periodic or open. Measured: ≤ 1/30 of
    /// the bound (≤ 1e-16 of the scale). Fails for any pair factor that is not symmetric in i
    /// and j (`2σ_i/ρ_i²` leaves ≳ 1e-4 of the scale, tests/it/solver/) or an area vector that
    /// is not antisymmetrised (next property).
    #[test]
    fn symmetric_schemes_conserve_linear_momentum_to_round_off_on_jittered_particle_sets(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        symmetrised_mls in any::<bool>(),
        periodic in any::<bool>(),
        viscosity in proptest::option::of((0.0f64..1.0, 0.0f64..2.0)),
        artificial_stress in proptest::option::of((0.1f64..0.5, 2i32..=6)),
        jitter in 0.02f64..0.2,
        seed in any::<u64>(),
    ) {
        let dim = lattice.dim();
        let q = spacing_for(dim, u);
        let kern = kernel(name, dim);
        let rho0 = dispersion(&kern, lattice, q).rho0();
        let (p, dom) =
            jittered_block(lattice, q, kern.support(), jitter, periodic, rho0, &mut Rng(seed));
        let scheme = if symmetrised_mls { ShapeScheme::SymmetrisedMls } else { ShapeScheme::Sph };
        let mut m = model(&kern, rho0, s, scheme, density, momentum);
        if scheme == ShapeScheme::Sph {
            m.viscosity = viscosity.map(|(alpha, beta)| ArtificialViscosity { alpha, beta });
            m.artificial_stress = artificial_stress
                .map(|(epsilon, n)| ArtificialStress { epsilon, n, spacing: q });
        }
        let sim = Simulation::new(p, dom, m).expect("a well-posed particle set");
        let b = momentum_balance(&sim);
        prop_assert!(b.scale > 0.0);
        prop_assert!(
            b.net <= b.round_off(),
            "{name} {lattice} q={q} {scheme} {density:?} {momentum:?}: net force {:e} > {:e} \
             (scale {:e})",
            b.net, b.round_off(), b.scale
        );
    }

    /// The corrected SPH and the MLS schemes are not conservative: `B_I ≠ B_J` and
    /// `Â_IJ ≠ −Â_JI` on a distorted set (jitter from ±0.05 Δx), so the net force exceeds the
    /// round-off bound of the conservative schemes by far: by more than 1e3 asserted, by more
    /// than 1e7 measured (the net force is ≥ 1.7e-6 of the scale, typically 1e-3; for MLS
    /// only the stress variations contribute, since `Σ_J Â_IJ = 0` cancels the background).
    #[test]
    fn corrected_and_mls_schemes_do_not_conserve_momentum_on_jittered_particle_sets(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        mls in any::<bool>(),
        periodic in any::<bool>(),
        jitter in 0.05f64..0.2,
        seed in any::<u64>(),
    ) {
        let dim = lattice.dim();
        let q = spacing_for(dim, u);
        let kern = kernel(name, dim);
        let rho0 = dispersion(&kern, lattice, q).rho0();
        let (p, dom) =
            jittered_block(lattice, q, kern.support(), jitter, periodic, rho0, &mut Rng(seed));
        let scheme = if mls { ShapeScheme::Mls } else { ShapeScheme::Corrected };
        let sim = Simulation::new(p, dom, model(&kern, rho0, s, scheme, density, momentum))
            .expect("a well-posed particle set");
        let b = momentum_balance(&sim);
        prop_assert!(
            b.net > 1e3 * b.round_off(),
            "{name} {lattice} q={q} {scheme}: net force {:e} vs round-off {:e}",
            b.net, b.round_off()
        );
    }
}
