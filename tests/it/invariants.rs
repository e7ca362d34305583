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

// ---------------------------------------------------------------------------------------------
// 2. D(k): symmetry, periodicity, reality
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(1024))]

    /// `D(−k) = D(k)` (g is odd in k, so g gᵀ is even, and sin² is even; the crate negates the
    /// sines exactly, so 4 ε of the terms' magnitude is ample), `D(k + G) = D(k)` for a
    /// reciprocal lattice vector G (every phase moves by a multiple of 2π; tolerance
    /// [`shell_tolerance`] at |k| + |G|), and `D(0) = 0` exactly (every phase is exactly zero:
    /// a uniform translation exerts no force).
    #[test]
    fn dynamical_matrix_is_even_periodic_in_the_reciprocal_lattice_and_zero_at_k_zero(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        n in prop::array::uniform3(-2i32..=2),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let d = disp.modal(&k).at_stress(s);
        let minus = disp.modal(&k.map(|c| -c)).at_stress(s);
        prop_assert!(
            max_diff(&d, &minus, dim) <= 4.0 * EPS * own.scale,
            "{name} {lattice} q={q} k={k:?}: D(k) {d:?} vs D(−k) {minus:?}"
        );
        let b = reciprocal(&primitive(lattice));
        let mut g = [0.0; 3];
        for (ni, bi) in n.iter().zip(&b) {
            for c in 0..3 {
                g[c] += f64::from(*ni) * bi[c];
            }
        }
        let kg: Vec3 = std::array::from_fn(|c| k[c] + g[c]);
        let shifted = disp.modal(&kg).at_stress(s);
        let own_g = own_dynamical(&kern, lattice, q, &kg, s);
        let scale = if own.scale >= own_g.scale { &own } else { &own_g };
        let tol = shell_tolerance(scale, norm(&k) + norm(&g), dim);
        prop_assert!(
            max_diff(&d, &shifted, dim) <= tol,
            "{name} {lattice} q={q} k={k:?} G={g:?}: {d:?} vs {shifted:?} (tol {tol:e})"
        );
        let zero = disp.modal(&[0.0; 3]).at_stress(s);
        prop_assert!(zero.iter().flatten().all(|&x| x == 0.0), "D(0) = {zero:?}");
    }

    /// The crate's `D(k)` (half shell, phases by products of half-angle exponentials) equals
    /// the full-shell sum written here (direct sines) to [`shell_tolerance`], and its
    /// eigenvalues (faer's self-adjoint solver: real by construction) equal nalgebra's of the
    /// own matrix to `d · tol + 16 d ε ‖D‖_F` (Weyl: symmetric perturbations move eigenvalues
    /// by at most their spectral norm ≤ d max|ΔD_ab|; both solvers are backward stable).
    #[test]
    fn dynamical_matrix_and_its_eigenvalues_equal_an_independent_lattice_sum(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let d = disp.modal(&k).at_stress(s);
        prop_assert_eq!(disp.neighbours(), own.terms);
        let tol = shell_tolerance(&own, norm(&k), dim);
        prop_assert!(
            max_diff(&d, &own.d, dim) <= tol,
            "{name} {lattice} q={q} s={s} k={k:?}: {d:?} vs own {:?} (tol {tol:e})", own.d
        );
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        let e_own = nalgebra_eigenvalues(&own.d, dim);
        let tol_e = dim as f64 * (tol + 16.0 * EPS * frobenius(&d, dim));
        for (x, y) in e.iter().zip(&e_own) {
            prop_assert!((x - y).abs() <= tol_e, "ω² {e:?} vs own {e_own:?}");
        }
    }
}

/// Spacings for the dual-number linearisation: its patch reaches 2R, so in 3D from q = 1
/// (≈ 900 sites) to keep a case under a second.
fn linearised_spacing(dim: usize, u: f64) -> f64 {
    if dim == 3 { 1.0 + 0.5 * u } else { 0.5 + u }
}

/// `Σ_j max|J_0j|`: the magnitude of the linearisation's Jacobian blocks.
fn block_magnitude(lin: &LinearisedDispersion) -> f64 {
    lin.blocks()
        .iter()
        .map(|b| b.j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())))
        .sum()
}

/// Round-off bound of an entry of `D_lin(k)` (and of its distance from the closed form):
/// `D_lin` sums the N blocks with weights of modulus ≤ 2 (≤ 2 N ε Σ_j max|J_0j| of rounding),
/// each block exact to a few dozen ε of the magnitude of its terms, which the blocks' own
/// magnitude and the closed form's k-independent term magnitude `scale0` bound; the closed
/// form errs by ≤ 4 N ε scale0 ([`shell_tolerance`]). Together, with margin:
/// `4 (N + 64) ε (Σ_j max|J_0j| + scale0)`.
fn linearised_round_off(lin: &LinearisedDispersion, scale0: f64) -> f64 {
    4.0 * (lin.blocks().len() + 64) as f64 * EPS * (block_magnitude(lin) + scale0)
}

proptest! {
    #![proptest_config(config(48))]

    /// The exact (dual-number) linearisation of the solver's SPH pair forces, a complex
    /// `D_lin(k) = Σ_j J_0j (2 sin²(k·R_j/2) − i sin(k·R_j))`, on every lattice and both
    /// momentum forms: Hermitian (the SPH forces derive from an energy, so `J_0j` is
    /// symmetric, and every lattice here is centrosymmetric, so `J_0j` is the same at ±R and
    /// the sine part cancels), equal to the closed form, and with real eigenvalues equal to
    /// the closed form's. Tolerance [`linearised_round_off`]; the eigenvalues of the
    /// (round-off) non-symmetric `D_lin` lie within `‖D_lin − D‖₂ ≤ d max|ΔD_ab|` of the
    /// symmetric closed form's (Bauer–Fike for a normal matrix), plus faer's backward error
    /// `64 ε ‖D‖_F`. Measured: differences ≤ 8 ε (Σ_j max|J_0j| + scale0), Hermiticity
    /// defects 100 times smaller.
    #[test]
    fn linearised_sph_matrix_is_hermitian_with_the_closed_forms_real_eigenvalues(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        momentum in momentum_forms(),
    ) {
        let dim = lattice.dim();
        let q = linearised_spacing(dim, u);
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let choice = SchemeChoice { momentum, ..SchemeChoice::default() };
        let lin = LinearisedDispersion::continuum(&kern, &Lattice::new(lattice), q, s, choice)
            .expect("sph linearises");
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let tol = linearised_round_off(&lin, own.scale0);
        let dl = lin.matrix(&k);
        let d = disp.modal(&k).at_stress(s);
        let (mut herm, mut diff) = (0.0f64, 0.0f64);
        for a in 0..dim {
            for b in 0..dim {
                herm = herm.max((dl[a][b] - dl[b][a].conj()).norm()).max(dl[a][b].im.abs());
                diff = diff.max((dl[a][b] - Complex64::new(d[a][b], 0.0)).norm());
            }
        }
        prop_assert!(herm <= tol, "{name} {lattice} q={q} k={k:?}: D_lin {dl:?} not Hermitian");
        prop_assert!(diff <= tol, "{name} {lattice} q={q} k={k:?}: D_lin {dl:?} vs {d:?}");
        let w = lin.omega2(&k).expect("faer converges");
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        let tol_e = dim as f64 * tol + 64.0 * EPS * frobenius(&d, dim);
        for (x, y) in w.iter().zip(&e) {
            prop_assert!(x.im.abs() <= tol_e && (x.re - y).abs() <= tol_e, "ω² {w:?} vs {e:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Rotation and translation invariance
// ---------------------------------------------------------------------------------------------

/// A first-order bound on how far the solver's SPH accelerations move when every separation
/// `x_i − x_j` is perturbed by at most `η` (Euclidean) and the neighbour sums are taken in
/// another order. With `a_i = Σ_j m_j F_ij W'(r_ij) r̂_ij`:
/// - the direction and radial factor `W' r̂` move by `≤ max(|W''|, |W'|/r) η`;
/// - each density by `≤ Dρ_k η`, `Dρ_k = Σ_l m_l |W'(r_kl)|` (summation density), and `F_ij`
///   by `≤ G_i δρ_i + G_j δρ_j` with `G_k ≥ |∂F_ij/∂ρ_k|`: `(c² + 2|σ_k|/ρ_k)/ρ_k²` for the
///   symmetric form, `c²/(ρ_iρ_j) + |F_ij|/ρ_k` for EQ 11 (σ = σ0 − c²(ρ − ρ0));
/// - another summation order changes `a_i` by `≤ 2 n_i ε Σ_j |t_ij|` and each density by
///   `≤ 2 n_k ε ρ_k`; each term carries ≤ 16 ε of its own rounding.
///
/// Returns, per particle, `(K_i, R_i)`: `|δa_i| ≤ K_i η + R_i`.
fn sensitivity(sim: &Simulation) -> Vec<(f64, f64)> {
    let p = &sim.particles;
    let nl = sim.neighbours();
    let kern = &sim.model.kernel;
    let c2 = sim.model.eos.c * sim.model.eos.c;
    let radial = |r: f64| kern.radial(r, sim.model.h);
    let d_rho: Vec<f64> = (0..p.len())
        .map(|k| {
            nl.of(k)
                .iter()
                .map(|n| p.m[n.j as usize] * radial(n.r()).dw.abs())
                .sum()
        })
        .collect();
    let counts: Vec<f64> = (0..p.len()).map(|k| nl.of(k).len() as f64).collect();
    (0..p.len())
        .map(|i| {
            let (mut k_i, mut r_i) = (0.0, 0.0);
            for n in nl.of(i) {
                let j = n.j as usize;
                let (si, sj, ri, rj) = (p.sigma[i], p.sigma[j], p.rho[i], p.rho[j]);
                let (f, gi, gj) = match sim.model.momentum {
                    MomentumName::Symmetric => (
                        (si / (ri * ri) + sj / (rj * rj)).abs(),
                        (c2 + 2.0 * si.abs() / ri) / (ri * ri),
                        (c2 + 2.0 * sj.abs() / rj) / (rj * rj),
                    ),
                    MomentumName::Paper => {
                        let f = ((si + sj) / (ri * rj)).abs();
                        (f, c2 / (ri * rj) + f / ri, c2 / (ri * rj) + f / rj)
                    }
                };
                let r = n.r();
                let v = radial(r);
                let mj = p.m[j];
                k_i += mj
                    * (f * v.d2w.abs().max(v.dw.abs() / r)
                        + v.dw.abs() * (gi * d_rho[i] + gj * d_rho[j]));
                r_i += 2.0
                    * EPS
                    * mj
                    * v.dw.abs()
                    * ((counts[i] + 16.0) * f + gi * counts[i] * ri + gj * counts[j] * rj);
            }
            (k_i, r_i)
        })
        .collect()
}

/// A random unit quaternion's rotation matrix (3D), a random angle's (2D), or the reflection
/// x → −x (1D, the only non-trivial orthogonal map of the line).
fn random_rotation(dim: usize, v: [f64; 4]) -> Sym3 {
    match dim {
        1 => [[-1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]],
        2 => {
            let (s, c) = (std::f64::consts::PI * v[0]).sin_cos();
            [[c, -s, 0.0], [s, c, 0.0], [0.0; 3]]
        }
        _ => {
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let [w, x, y, z] = v.map(|c| c / n);
            [
                [
                    1.0 - 2.0 * (y * y + z * z),
                    2.0 * (x * y - w * z),
                    2.0 * (x * z + w * y),
                ],
                [
                    2.0 * (x * y + w * z),
                    1.0 - 2.0 * (x * x + z * z),
                    2.0 * (y * z - w * x),
                ],
                [
                    2.0 * (x * z - w * y),
                    2.0 * (y * z + w * x),
                    1.0 - 2.0 * (x * x + y * y),
                ],
            ]
        }
    }
}

/// An open jittered cloud and the SPH simulation on it.
#[allow(clippy::too_many_arguments)]
fn open_sph(
    name: KernelName,
    lattice: LatticeName,
    u: f64,
    s: f64,
    density: DensityForm,
    momentum: MomentumName,
    jitter: f64,
    seed: u64,
) -> (Simulation, f64) {
    let dim = lattice.dim();
    let q = spacing_for(dim, u);
    let kern = kernel(name, dim);
    let rho0 = dispersion(&kern, lattice, q).rho0();
    let (p, dom) = jittered_block(
        lattice,
        q,
        kern.support(),
        jitter,
        false,
        rho0,
        &mut Rng(seed),
    );
    let m = model(&kern, rho0, s, ShapeScheme::Sph, density, momentum);
    (Simulation::new(p, dom, m).expect("finite"), q)
}

/// Restarts the simulation with the positions mapped by `f` (velocities and densities kept).
fn moved(sim: &Simulation, f: impl Fn(&Vec3) -> Vec3) -> Simulation {
    let mut p = sim.particles.clone();
    for x in &mut p.x {
        *x = f(x);
    }
    Simulation::new(p, sim.domain.clone(), sim.model.clone()).expect("finite")
}

fn max_extent(p: &Particles) -> f64 {
    p.x.iter().map(norm).fold(0.0, f64::max)
}

fn max_pair_distance(sim: &Simulation) -> f64 {
    let nl = sim.neighbours();
    (0..sim.particles.len())
        .flat_map(|i| nl.of(i).iter().map(|n| n.r()))
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(config(256))]

    /// Translating an open jittered cloud (random kernel, lattice, spacing, stress, momentum
    /// and density form) by a random vector t (|t| up to 20 h) leaves every acceleration
    /// unchanged. The translated separations `fl(x_i + t) − fl(x_j + t)` differ from
    /// `x_i − x_j` by at most `η = 2√d ε (X + |t| + r_max)` (X the largest |x|), so
    /// `|Δa_i| ≤ 2 (K_i η + R_i)` ([`sensitivity`]; its first-order bound, doubled for
    /// margin). Measured: ≤ 1/60 of it. Fails for any term that uses positions rather than
    /// separations.
    #[test]
    fn accelerations_are_unchanged_by_translating_an_open_cloud(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        jitter in 0.02f64..0.2,
        t in prop::array::uniform3(-20.0f64..20.0),
        seed in any::<u64>(),
    ) {
        let (sim, q) = open_sph(name, lattice, u, s, density, momentum, jitter, seed);
        let dim = lattice.dim();
        let t = in_dim(t, dim);
        let shifted = moved(&sim, |x| std::array::from_fn(|c| x[c] + t[c]));
        let eta = 2.0 * (dim as f64).sqrt() * EPS
            * (max_extent(&sim.particles) + norm(&t) + max_pair_distance(&sim));
        let bound = sensitivity(&sim);
        for (i, (a, b)) in sim.accelerations().iter().zip(shifted.accelerations()).enumerate() {
            let d: Vec3 = std::array::from_fn(|c| a[c] - b[c]);
            let tol = 2.0 * (bound[i].0 * eta + bound[i].1);
            prop_assert!(
                norm(&d) <= tol,
                "{name} {lattice} q={q} t={t:?} particle {i}: {a:?} vs {b:?} (tol {tol:e})"
            );
        }
    }

    /// Rotating an open jittered cloud about the origin by a random rotation Q (a random unit
    /// quaternion in 3D) rotates every acceleration: `a_i(Qx) = Q a_i(x)`. The rotated
    /// separations differ from `Q(x_i − x_j)` by at most `η = 2√d (d + 10) ε (X + r_max)` (the
    /// products of `Q x` and Q's own rounding, `|QQᵀ − I| ≤ 10 ε`), so
    /// `|a_i(Qx) − Q a_i(x)| ≤ 2 (K_i η + R_i) + 4 d ε |a_i|` ([`sensitivity`], doubled; the
    /// last term for the product `Q a_i`). Measured: ≤ 1/100 of it. Fails for any term that is
    /// not isotropic (a kernel of a non-Euclidean distance, a component mixed up).
    #[test]
    fn accelerations_rotate_with_an_open_cloud(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        jitter in 0.02f64..0.2,
        v in prop::array::uniform4(-1.0f64..1.0),
        seed in any::<u64>(),
    ) {
        let dim = lattice.dim();
        prop_assume!(v.iter().map(|x| x * x).sum::<f64>() > 0.01);
        let (sim, q) = open_sph(name, lattice, u, s, density, momentum, jitter, seed);
        let rot = random_rotation(dim, v);
        let rotated = moved(&sim, |x| mat_vec(&rot, x, dim));
        let eta = 2.0 * (dim as f64).sqrt() * (dim as f64 + 10.0) * EPS
            * (max_extent(&sim.particles) + max_pair_distance(&sim));
        let bound = sensitivity(&sim);
        for (i, (a, b)) in sim.accelerations().iter().zip(rotated.accelerations()).enumerate() {
            let qa = mat_vec(&rot, a, dim);
            let d: Vec3 = std::array::from_fn(|c| qa[c] - b[c]);
            let tol = 2.0 * (bound[i].0 * eta + bound[i].1) + 4.0 * dim as f64 * EPS * norm(a);
            prop_assert!(
                norm(&d) <= tol,
                "{name} {lattice} q={q} Q={rot:?} particle {i}: Q a = {qa:?} vs {b:?} \
                 (tol {tol:e})"
            );
        }
    }
}

proptest! {
    #![proptest_config(config(1024))]

    /// `D(Qk) = Q D(k) Qᵀ` for every Q of the lattice's point group (the shell maps onto
    /// itself), to [`shell_tolerance`]: the two sides sum the same terms in other orders, with
    /// phases rounded differently (Q is irrational on the hexagonal lattice).
    #[test]
    fn dynamical_matrix_is_covariant_under_the_lattice_point_group(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        element in any::<Index>(),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let group = point_group(lattice);
        let qm = group[element.index(group.len())];
        let d = disp.modal(&k).at_stress(s);
        let qk = mat_vec(&qm, &k, dim);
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
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let tol = 2.0 * shell_tolerance(&own, norm(&k), dim);
        prop_assert!(
            max_diff(&dq, &rot, dim) <= tol,
            "{name} {lattice} q={q} k={k:?} Q={qm:?}: {dq:?} vs {rot:?} (tol {tol:e})"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Analysis = solver
// ---------------------------------------------------------------------------------------------

/// Interior breakpoints and support of each kernel's radial function (docs/conventions.md's table;
/// the Gaussian's truncation at 3h, where W jumps by e⁻⁹).
fn breakpoints(name: KernelName) -> &'static [f64] {
    match name {
        KernelName::CubicSpline => &[1.0, 2.0],
        KernelName::QuarticSpline => &[0.5, 1.5, 2.5],
        KernelName::QuinticSpline => &[1.0, 2.0, 3.0],
        KernelName::Gaussian => &[3.0],
        _ => &[2.0],
    }
}

/// The smallest distance of a lattice pair distance `|R| q` from a breakpoint.
fn breakpoint_clearance(name: KernelName, lattice: LatticeName, q: f64) -> f64 {
    let support = *breakpoints(name).last().expect("a support");
    shell(lattice, (support + 0.5) / q)
        .iter()
        .flat_map(|r| {
            breakpoints(name)
                .iter()
                .map(move |b| (norm(r) * q - b).abs())
        })
        .fold(f64::INFINITY, f64::min)
}

/// Amplitude δ of the seeded mode, relative to Δx.
const FD_STEP: f64 = 1e-5;

/// The response of the solver's accelerations to the mode, `∂a_j/∂δ` at δ = 0 for every
/// particle j of the block, by central differences `C(h) = (a_j(+h) − a_j(−h))/(2h)` at
/// h = δ and 2δ combined as `(4 C(δ) − C(2δ))/3`, which cancels the O(δ²) truncation term
/// (large for the MLS schemes, whose matrix inverses have large third derivatives: their plain
/// central differences at δ = 1e-5 Δx err by up to 3e-8 of the Jacobian's magnitude, falling
/// as δ² down to δ ≈ 3e-6 Δx, where round-off takes over). What remains is O(δ⁴) and the
/// round-off of the accelerations amplified by `(4/3 + 1/6)/δ ≈ 1.5/δ`.
fn mode_response(
    m: &sphstab::solver::model::Model,
    lattice: LatticeName,
    cells: [usize; 3],
    q: f64,
    mode: &Mode,
) -> (Vec<Vec3>, Vec<Vec3>) {
    let accel = |amp: f64| {
        let mut block = periodic_block(lattice, cells, q);
        mode.seed(&mut block, amp, 0.0);
        let sim = Simulation::new(block.particles, block.domain, m.clone()).expect("finite");
        sim.accelerations().to_vec()
    };
    let central = |h: f64| -> Vec<Vec3> {
        let (plus, minus) = (accel(h), accel(-h));
        plus.iter()
            .zip(&minus)
            .map(|(p, n)| std::array::from_fn(|c| (p[c] - n[c]) / (2.0 * h)))
            .collect()
    };
    let delta = FD_STEP * q;
    let (c1, c2) = (central(delta), central(2.0 * delta));
    let fd = c1
        .iter()
        .zip(&c2)
        .map(|(a, b)| std::array::from_fn(|c| (4.0 * a[c] - b[c]) / 3.0))
        .collect();
    (fd, periodic_block(lattice, cells, q).sites)
}

/// Round-off of the response: each acceleration sums ≲ 160 pair terms (≤ n ε of their
/// magnitude) and the combination divides by ≈ δ/1.5, so the response errs by at most
/// `1.5 n ε / δ ≈ 5e-9` of the magnitude of the acceleration's terms per unit displacement
/// (errors of one sign throughout; √n times less typically); the O(δ⁴) truncation is far below.
const RESPONSE_TOL: f64 = 5e-9;

/// A wavevector of the block `cells` commensurate with its box, `k_a = 2π m_a / (n_a side_a)`
/// (units of 1/Δx) with `m_a` drawn by `wave`.
fn commensurate(lattice: LatticeName, cells: [usize; 3], wave: &[Index]) -> Vec3 {
    let (side, _) = lattice.conventional_cell();
    std::array::from_fn(|a| {
        if a < lattice.dim() {
            TAU * wave[a].index(cells[a]) as f64 / (cells[a] as f64 * side[a])
        } else {
            0.0
        }
    })
}

/// Checks the response of the solver (model `m`) to the standing modes `δ e_b cos(k·R_j)`,
/// b = 1..d, against `−D e_b cos(k·R_j)` at every particle, to `tol`; returns the matrix
/// recovered from the responses by projection on the mode, `−Σ_j φ_j ∂a_j/∂δ / Σ_j φ_j²`.
fn check_response(
    m: &sphstab::solver::model::Model,
    lattice: LatticeName,
    cells: [usize; 3],
    q: f64,
    k: Vec3,
    d: &Sym3,
    tol: f64,
) -> Result<Sym3, TestCaseError> {
    let dim = lattice.dim();
    let mut recovered = [[0.0; 3]; 3];
    for b in 0..dim {
        let mut e = [0.0; 3];
        e[b] = 1.0;
        let mode = Mode { k, e, dx: q };
        prop_assert!(mode.fits(&periodic_block(lattice, cells, q).domain));
        let (fd, sites) = mode_response(m, lattice, cells, q, &mode);
        let (mut num, mut den) = ([0.0; 3], 0.0);
        for (f, site) in fd.iter().zip(&sites) {
            let phi = mode.shape(site);
            for a in 0..dim {
                let r = f[a] + d[a][b] * phi;
                prop_assert!(
                    r.abs() <= tol,
                    "{lattice} q={q} k={k:?} column {b} at {site:?}: response {f:?} vs \
                     −D e φ = {:?} (tol {tol:e})",
                    (0..dim).map(|c| -d[c][b] * phi).collect::<Vec<_>>()
                );
                num[a] -= phi * f[a];
            }
            den += phi * phi;
        }
        for a in 0..dim {
            recovered[a][b] = num[a] / den;
        }
    }
    Ok(recovered)
}

proptest! {
    #![proptest_config(config(128))]

    /// For a random kernel, lattice (every one, through its conventional cells), spacing with
    /// the lattice's pair distances clear of the kernel's breakpoints, stress, momentum form
    /// and a wavevector commensurate with a periodic block, the solver's SPH accelerations
    /// respond to the standing Bloch mode `u_j = δ e_b cos(k·R_j)` as `−D(k) e_b cos(k·R_j)`
    /// at every particle (D real and even in k), and the matrix recovered from the response
    /// has the closed form's eigenvalues (Weyl: within d × the entries' bound). Tolerance
    /// [`RESPONSE_TOL`] of the closed form's k-independent term magnitude `scale0`; measured
    /// ≤ 3e-11 of it. Pair distances stay 1e-3 h (≫ 2δ) clear of every breakpoint, where the
    /// accelerations are only C¹ in the amplitude (discontinuous at the Gaussian's cut).
    /// Fails for a wrong factor or term anywhere in D(k) or the solver (a missing self term
    /// changes D by ~10 %).
    #[test]
    fn solver_accelerations_on_a_periodic_block_give_the_dynamical_matrix(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        momentum in momentum_forms(),
        wave in prop::array::uniform3(any::<Index>()),
    ) {
        let dim = lattice.dim();
        let q = spacing_for(dim, u).max(0.6);
        let kern = kernel(name, dim);
        prop_assume!(breakpoint_clearance(name, lattice, q) > 1e-3);
        let disp = dispersion(&kern, lattice, q);
        let cells = cells_for(lattice, q, kern.support());
        let k = commensurate(lattice, cells, &wave);
        let d = disp.modal(&k).at_stress(s);
        let tol = RESPONSE_TOL * own_dynamical(&kern, lattice, q, &k, s).scale0;
        let m = model(&kern, disp.rho0(), s, ShapeScheme::Sph, DensityForm::Summation, momentum);
        let recovered = check_response(&m, lattice, cells, q, k, &d, tol)?;
        let e_fd = nalgebra_eigenvalues(&recovered, dim);
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        for (x, y) in e_fd.iter().zip(&e) {
            prop_assert!(
                (x - y).abs() <= dim as f64 * tol,
                "{name} {lattice} q={q} s={s} k={k:?}: ω² {e_fd:?} vs {e:?}"
            );
        }
    }

    /// The same for the shape-function schemes (corrected SPH, MLS, symmetrised MLS), whose
    /// analysis is the dual-number linearisation of the generic pair forces that the solver
    /// runs: on the chain and the square lattice, the response to the standing mode is
    /// `−Re D_lin(k) e_b cos(k·R_j)`, and `Im D_lin` vanishes to round-off (both lattices are
    /// centrosymmetric; [`linearised_round_off`]). D_lin need not be symmetric here, so the
    /// columns are compared, not eigenvalues. Tolerance [`RESPONSE_TOL`] of the Jacobian
    /// blocks' magnitude `Σ_j max|J_0j|` (the scale of the acceleration's terms per unit
    /// displacement); measured ≤ 2.5e-10 of it (plain central differences without the δ²
    /// cancellation: 3e-8).
    #[test]
    fn solver_accelerations_of_the_shape_function_schemes_give_their_linearised_matrix(
        name in kernel_names(),
        square in any::<bool>(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        scheme in prop::sample::select(vec![
            ShapeScheme::Corrected,
            ShapeScheme::Mls,
            ShapeScheme::SymmetrisedMls,
        ]),
        momentum in momentum_forms(),
        wave in prop::array::uniform2(any::<Index>()),
    ) {
        let lattice = if square { LatticeName::Square } else { LatticeName::Chain };
        let dim = lattice.dim();
        let q = 0.7 + 0.6 * u;
        let kern = kernel(name, dim);
        prop_assume!(breakpoint_clearance(name, lattice, q) > 1e-3);
        let choice = SchemeChoice { scheme, momentum, artificial_stress: None };
        let lin = LinearisedDispersion::continuum(&kern, &Lattice::new(lattice), q, s, choice)
            .expect("the scheme linearises");
        let cells = cells_for(lattice, q, kern.support());
        let k = commensurate(lattice, cells, &wave);
        let dl = lin.matrix(&k);
        let round_off = linearised_round_off(&lin, 0.0);
        let mut d = [[0.0; 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                prop_assert!(
                    dl[a][b].im.abs() <= round_off,
                    "{name} {lattice} q={q} {scheme} k={k:?}: Im D_lin = {dl:?}"
                );
                d[a][b] = dl[a][b].re;
            }
        }
        let tol = RESPONSE_TOL * block_magnitude(&lin);
        let m = model(&kern, lin.rho0(), s, scheme, DensityForm::Summation, momentum);
        check_response(&m, lattice, cells, q, k, &d, tol)?;
    }
}
