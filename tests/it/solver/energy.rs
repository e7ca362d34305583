//! Energy.

use super::*;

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
