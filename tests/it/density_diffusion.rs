//! δ-SPH density diffusion: the pair term against a hand-written one, the state-space analysis
//! against the discrete closed forms on the chain and their long-wave limits (docs/schemes.md,
//! "δ-SPH"), the growth it brings in tension against the characteristic cubic, the solver's
//! measured damping against the analysis, and the CLI's flags.

use std::f64::consts::PI;

use sphstab::confirm::damping::{Damped, DampingSpec, confirm_damping};
use sphstab::integrator::IntegratorName;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::scheme::{DensityDiffusion, DiffusionForm};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::linearised::SchemeChoice;
use sphstab::stability::state_space::StateSpaceDispersion;

use crate::common::binary::{sphstab, sphstab_json};
use crate::common::{Rng, cloud, open_links};

/// The 1D cubic spline of docs/conventions.md written out here (support 2h, σ₁ = 2/3):
/// `W(q)` and `W'(q)`, h = 1.
fn cubic(q: f64) -> (f64, f64) {
    let s = 2.0 / 3.0;
    let q = q.abs();
    if q < 1.0 {
        (
            s * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
            s * (-3.0 * q + 2.25 * q * q),
        )
    } else if q < 2.0 {
        let t = 2.0 - q;
        (s * 0.25 * t * t * t, -s * 0.75 * t * t)
    } else {
        (0.0, 0.0)
    }
}

/// The chain's lattice sums at spacing q and wavenumber k (units 1/Δx), h = c = 1, from the
/// formula above: `ρ0 = m Σ_n W(nq)`, `V = m/ρ0`, the Brookshaw sum
/// `L = V Σ_{n≠0} 4 sin²(kn/2) (−W'(|n|q)/(|n|q))`, `g = Σ_{n≠0} sin(kn) W'(|n|q) sign n`, and
/// the renormalisation `G = V Σ_{n≠0} (−W'(|n|q)) |n|q`.
struct ChainSums {
    v: f64,
    l: f64,
    g: f64,
    big_g: f64,
}

fn chain_sums(q: f64, k: f64) -> ChainSums {
    let m = q;
    let nmax = (2.0 / q).ceil() as i64 + 1;
    let rho0: f64 = m * (-nmax..=nmax).map(|n| cubic(n as f64 * q).0).sum::<f64>();
    let v = m / rho0;
    let (mut l, mut g, mut big_g) = (0.0, 0.0, 0.0);
    for n in 1..=nmax {
        let r = n as f64 * q;
        let dw = cubic(r).1;
        let s = (0.5 * k * n as f64).sin();
        l += 2.0 * v * 4.0 * s * s * (-dw / r);
        g += 2.0 * (k * n as f64).sin() * dw;
        big_g += 2.0 * v * (-dw) * r;
    }
    ChainSums { v, l, g, big_g }
}

/// The δ-SPH rate's κ(k) (`δρ̇ ⊃ −κ δρ`) on the chain: Molteni `δL`, Antuono
/// `δ(L − V² g²/G)` (docs/schemes.md derives both).
fn kappa(form: DiffusionForm, delta: f64, q: f64, k: f64) -> f64 {
    let c = chain_sums(q, k);
    match form {
        DiffusionForm::Molteni => delta * c.l,
        DiffusionForm::Antuono => delta * (c.l - c.v * c.v * c.g * c.g / c.big_g),
    }
}

fn analysis(
    kernel: KernelName,
    lattice: LatticeName,
    q: f64,
    s: f64,
    dd: DensityDiffusion,
) -> StateSpaceDispersion {
    let l = Lattice::new(lattice);
    let k = Kernel::new(kernel, l.dim()).unwrap();
    StateSpaceDispersion::continuum(&k, &l, q, s, SchemeChoice::default(), Some(dd)).unwrap()
}

/// At zero stress the chain's state space splits into the neutral displacement (λ = 0) and the
/// damped oscillator `λ² + κλ + ω0² = 0`, `ω0² = D(k)` (docs/schemes.md): the acoustic pair's
/// damping rate is κ/2 and its frequency `√(ω0² − κ²/4)`, or two real rates where overdamped. κ from the hand sums above, ω0² from
/// the closed-form `D(k)` (a second method: lattice sums, not dual numbers). The eigen-solve of
/// a 3 × 3 matrix with entries of order 1 errs by ~1e-15 absolute; relative to Γ ≥ 1e-4 that is
/// 1e-11, and 1e-9 leaves room for the sums' round-off.
#[test]
fn the_chain_damping_is_half_the_diffusion_rate_for_both_forms() {
    let lattice = Lattice::new(LatticeName::Chain);
    let kern = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    for form in [DiffusionForm::Molteni, DiffusionForm::Antuono] {
        for &q in &[0.4, 0.7, 1.0] {
            let dd = DensityDiffusion { delta: 0.1, form };
            let an = analysis(KernelName::CubicSpline, LatticeName::Chain, q, 0.0, dd);
            let closed = LatticeDispersion::new(&kern, &lattice, q).unwrap();
            for &k in &[0.3, 1.0, 2.0, 2.9] {
                let kap = kappa(form, 0.1, q, k);
                let w0 = closed.modal(&[k, 0.0, 0.0]).at_stress(0.0)[0][0];
                let modes = an.modes(&[k, 0.0, 0.0]).unwrap();
                // λ² + κλ + ω0² = 0: underdamped (rates κ/2, frequency √(ω0² − κ²/4)) or,
                // where κ/2 > ω0 (short waves at small q), overdamped (two real rates).
                let disc = w0 - 0.25 * kap * kap;
                let mut want: Vec<(f64, f64)> = if disc > 0.0 {
                    vec![(0.5 * kap, disc.sqrt()), (0.5 * kap, disc.sqrt())]
                } else {
                    let r = (-disc).sqrt();
                    vec![(0.5 * kap - r, 0.0), (0.5 * kap + r, 0.0)]
                };
                want.push((0.0, 0.0));
                want.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (m, (rate, freq)) in modes.iter().zip(&want) {
                    let tol = 1e-9 * kap;
                    assert!(
                        (m.damping_rate - rate).abs() < tol,
                        "{form} q {q} k {k}: {modes:?} vs {want:?}"
                    );
                    assert!(
                        (m.frequency - freq).abs() < 1e-9 * w0.sqrt(),
                        "{form} q {q} k {k}: {modes:?} vs {want:?}"
                    );
                }
            }
        }
    }
}

/// The long-wave limits derived in docs/schemes.md: Molteni `Γ = (δ/2)(k² − M₂k⁴/4) c h`,
/// Antuono `Γ = (3/8) δ M₂ k⁴ c h³` (d = 1), with `M₂ = ∫x²W dx = 1/3` for the cubic spline
/// (the variance of four unit boxes convolved, 4/12), k in 1/h. At h/Δx = 4 the lattice sums
/// of the C² piecewise-cubic kernel differ from the integrals by the Euler–Maclaurin term
/// `B₄ q⁴/4! · [W‴]`, about 1e-5 relative; the next terms of the expansions are relative
/// `O(k²M₂)` ≈ 3e-4 for Antuono at kh = 0.03 and `O(k⁴)` ≈ 1e-7 for Molteni. Tolerances: 1e-4
/// (Molteni) and 2e-3 (Antuono).
#[test]
fn the_long_wave_damping_has_its_closed_form_limits() {
    let q = 0.25;
    let m2 = 1.0 / 3.0;
    let delta = 0.1;
    for &kh in &[0.01, 0.03] {
        let k = kh * q;
        let mol = analysis(
            KernelName::CubicSpline,
            LatticeName::Chain,
            q,
            0.0,
            DensityDiffusion {
                delta,
                form: DiffusionForm::Molteni,
            },
        );
        let g = wave_damping(&mol, k);
        let expect = 0.5 * delta * (kh * kh - m2 * kh.powi(4) / 4.0);
        assert!(
            (g - expect).abs() < 1e-4 * expect,
            "Molteni kh {kh}: {g} vs {expect}"
        );
        let ant = analysis(
            KernelName::CubicSpline,
            LatticeName::Chain,
            q,
            0.0,
            DensityDiffusion {
                delta,
                form: DiffusionForm::Antuono,
            },
        );
        let g = wave_damping(&ant, k);
        let expect = 3.0 / 8.0 * delta * m2 * kh.powi(4);
        assert!(
            (g - expect).abs() < 2e-3 * expect,
            "Antuono kh {kh}: {g} vs {expect}"
        );
    }
}

fn wave_damping(an: &StateSpaceDispersion, k: f64) -> f64 {
    let modes = an.modes(&[k, 0.0, 0.0]).unwrap();
    let wave: Vec<f64> = modes
        .iter()
        .filter(|m| m.frequency > 0.0)
        .map(|m| m.damping_rate)
        .collect();
    assert_eq!(wave.len(), 2, "{modes:?}");
    wave[0]
}

/// In 2D the diffusion along k sees the same Brookshaw sum: on the square lattice at k along
/// x, Molteni's long-wave rate is `(δ/2) k²` to the same orders (the transverse pair is
/// undamped and undriven at zero stress, so four of the five modes are neutral or the wave).
#[test]
fn the_square_lattice_long_wave_damping_is_delta_k2_over_2() {
    let q = 0.25;
    let kh = 0.02;
    let an = analysis(
        KernelName::CubicSpline,
        LatticeName::Square,
        q,
        0.0,
        DensityDiffusion {
            delta: 0.1,
            form: DiffusionForm::Molteni,
        },
    );
    let modes = an.modes(&[kh * q, 0.0, 0.0]).unwrap();
    let wave: Vec<f64> = modes
        .iter()
        .filter(|m| m.frequency > 1e-3)
        .map(|m| m.damping_rate)
        .collect();
    assert_eq!(wave.len(), 2, "{modes:?}");
    let expect = 0.05 * kh * kh;
    // The 2D lattice sums at h/Δx = 4 match the integrals to ~1e-5 as in 1D; the k⁴ term is
    // relative M₂k²/(4·2) ≈ 1e-4 with M₂ ≈ 0.3 in 2D: tolerance 5e-4.
    assert!(
        (wave[0] - expect).abs() < 5e-4 * expect,
        "{} vs {expect}",
        wave[0]
    );
}

/// In tension the diffusion turns the continuity equation's neutral density mode into a
/// growing one: on the chain the state space is the cubic
/// `λ³ + κλ² + D λ − s M₂ κ = 0` (docs/schemes.md), with `D = (1 + 2s)M₁ − sM₂` and `M₁`, `M₂`
/// the closed form's lattice sums and κ the hand sum. Its constant term is negative for
/// s M₂ > 0, so it has a positive real root. Each eigenvalue of the analysis must be a root to
/// round-off (residual relative to the sum of the terms' moduli below 1e-12), and one must be
/// real and positive.
#[test]
fn tension_with_diffusion_grows_the_density_mode_as_the_cubic_says() {
    let q = 0.7;
    let s = 0.3;
    let kern = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let closed = LatticeDispersion::new(&kern, &Lattice::new(LatticeName::Chain), q).unwrap();
    for form in [DiffusionForm::Molteni, DiffusionForm::Antuono] {
        let dd = DensityDiffusion { delta: 0.1, form };
        let an = analysis(KernelName::CubicSpline, LatticeName::Chain, q, s, dd);
        for &k in &[0.5, 1.5, 2.5] {
            let modal = closed.modal(&[k, 0.0, 0.0]);
            let (m1, m2) = (modal.m1[0][0], modal.m2[0][0]);
            let d = (1.0 + 2.0 * s) * m1 - s * m2;
            let kap = kappa(form, 0.1, q, k);
            let a = an.matrix(&[k, 0.0, 0.0]);
            let lambdas = a.eigenvalues().unwrap();
            assert_eq!(lambdas.len(), 3);
            for l in &lambdas {
                let p = l * l * l + l * l * kap + l * d - s * m2 * kap;
                let scale = l.norm().powi(3)
                    + kap * l.norm_sqr()
                    + d.abs() * l.norm()
                    + (s * m2 * kap).abs();
                assert!(
                    p.norm() < 1e-12 * scale,
                    "{form} k {k}: λ {l} residual {}",
                    p.norm()
                );
            }
            assert!(s * m2 > 0.0, "tension with W″ > 0 curvature sum at k {k}");
            let growing = lambdas
                .iter()
                .filter(|l| l.re > 0.0 && l.im.abs() < 1e-12)
                .count();
            assert_eq!(growing, 1, "{form} k {k}: {lambdas:?}");
        }
    }
}

/// The pair term against a hand-written loop on a jittered open chain (every particle with
/// its own density): Molteni `D_i = δhc Σ_j 2(ρ_j − ρ_i)(−W'(r)/r) V_j`, and Antuono's 1D
/// renormalised gradient `⟨ρ'⟩_i = Σ_j (ρ_j − ρ_i) W'_ij V_j / Σ_j V_j W'_ij (x_j − x_i)` with
/// `W'_ij = W'(r) sign(x_i − x_j)`. Same formulas, separate code; agreement to 1e-13 relative.
#[test]
fn the_pair_term_is_the_hand_written_one() {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let mut rng = Rng::new(7);
    let n = 24;
    let q = 0.6;
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| [i as f64 * q + 0.2 * q * (rng.uniform() - 0.5), 0.0, 0.0])
        .collect();
    let m: Vec<f64> = (0..n).map(|_| q * (1.0 + 0.1 * rng.uniform())).collect();
    let rho: Vec<f64> = (0..n).map(|_| 1.0 + 0.05 * (rng.uniform() - 0.5)).collect();
    let links = open_links(&x, 2.0);
    let c = cloud(1, &x, &m, &links);
    let (delta, h, cs) = (0.1, 1.0, 1.3);
    let grad_w = |i: usize, j: usize| {
        let d = x[i][0] - x[j][0];
        cubic(d).1 * d.signum()
    };
    let targets: Vec<usize> = (0..n).collect();
    let grad: Vec<f64> = (0..n)
        .map(|i| {
            let (mut num, mut den) = (0.0, 0.0);
            for l in &links[i] {
                let j = l.j as usize;
                let vj = m[j] / rho[j];
                num += (rho[j] - rho[i]) * grad_w(i, j) * vj;
                den += vj * grad_w(i, j) * (x[j][0] - x[i][0]);
            }
            num / den
        })
        .collect();
    for form in [DiffusionForm::Molteni, DiffusionForm::Antuono] {
        let dd = DensityDiffusion { delta, form };
        let got = dd.rates(&c, &rho, &kernel, h, cs, &targets).unwrap();
        for i in 0..n {
            let (mut want, mut scale) = (0.0, 0.0);
            for l in &links[i] {
                let j = l.j as usize;
                let r = (x[i][0] - x[j][0]).abs();
                let vj = m[j] / rho[j];
                let mut term = 2.0 * (rho[j] - rho[i]) * (-cubic(r).1 / r) * vj;
                if form == DiffusionForm::Antuono {
                    term -= (grad[i] + grad[j]) * grad_w(i, j) * vj;
                }
                want += term;
                scale += term.abs();
            }
            want *= delta * h * cs;
            scale *= delta * h * cs;
            // Each term agrees to a few ulps; the sum to 1e-13 of the terms' moduli.
            assert!(
                (got[i] - want).abs() <= 1e-13 * scale,
                "{form} particle {i}: {} vs {want}",
                got[i]
            );
        }
    }
}

/// The solver's damping of a seeded acoustic wave against the analysis (the 1 %):
/// 32 particles, both forms, two wavelengths. The run's own errors are the leapfrog's
/// O((ωΔt)²) ≈ 4e-4 of the rate at ωΔt ≤ 0.02 and amplitude-squared nonlinearity (1e-14):
/// the 1 % bound has a margin of twenty.
#[test]
fn the_solver_damps_the_seeded_wave_at_the_predicted_rate() {
    for (form, wave) in [(DiffusionForm::Molteni, 1), (DiffusionForm::Antuono, 4)] {
        let r = confirm_damping(&DampingSpec {
            kernel: KernelName::CubicSpline,
            spacing: 0.5,
            cells: 32,
            wave,
            scheme: Damped::Diffusion(DensityDiffusion { delta: 0.1, form }),
            dt: None,
            integrator: IntegratorName::KickDriftKick,
        })
        .unwrap();
        assert!(r.predicted_damping_rate > 0.0);
        assert!(r.relative_error < 0.01, "{form}: {r:?}");
        assert!((r.k - 2.0 * PI * wave as f64 / 32.0).abs() < 1e-15);
    }
}

/// The CLI: `damping_rate` has 2d + 1 entries; diffusion without continuity density, a form
/// without δ and a δ out of range are refused with exit 2, naming the flag.
#[test]
fn the_cli_reports_damping_and_refuses_bad_combinations() {
    let j = sphstab_json(&[
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--lattice",
        "square",
        "--spacing",
        "0.5",
        "--k",
        "0.3,0.1",
        "--density",
        "continuity",
        "--density-diffusion",
        "0.1",
        "--format",
        "json",
    ]);
    assert_eq!(j["damping_rate"].as_array().unwrap().len(), 5);
    assert_eq!(j["diffusion_form"], "antuono");
    assert_eq!(j["density_diffusion"], 0.1);
    for (args, needle) in [
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--k",
                "1",
                "--density-diffusion",
                "0.1",
            ],
            "--density continuity",
        ),
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--k",
                "1",
                "--diffusion-form",
                "molteni",
            ],
            "--density-diffusion",
        ),
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--k",
                "1",
                "--density",
                "continuity",
                "--density-diffusion",
                "2",
            ],
            "[0, 1]",
        ),
        (
            vec![
                "confirm",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--density",
                "continuity",
                "--density-diffusion",
                "0.1",
                "--cells",
                "8",
                "--wave",
                "4",
            ],
            "--wave 4",
        ),
    ] {
        let out = sphstab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A scene that names `effects.density_diffusion` runs it: the diffusion pass runs once per
/// rate evaluation (two per kick-drift-kick step), the seeded wave's density decays faster
/// than without it (the only difference between the runs), and momentum stays at round-off.
#[test]
fn a_scene_with_density_diffusion_runs_the_term() {
    let scene = |extra: &str| {
        format!(
            "kernel = \"cubic-spline\"\n[lattice]\nname = \"chain\"\ncells = [32]\nspacing = 0.5\n\n\
             [material]\nstress = 0.0\n\n[initial]\nmode = [0.7853981633974483]\namplitude = 1e-4\n\n\
             [effects]\ndensity = \"continuity\"\n{extra}\n[time]\ndt = 0.02\nend = 4.0\n"
        )
    };
    let run = |text: &str| {
        let s = sphstab::scene::Scene::parse(text, "dd.toml").unwrap();
        let mut r = s.start().unwrap();
        let p0 = r.sim.momentum();
        let rho0 = r.sim.particles.rho.clone();
        while r.sim.time < 4.0 - 1e-9 {
            r.sim.step(0.02).unwrap();
        }
        let p1 = r.sim.momentum();
        let spread = |rho: &[f64]| {
            let m = rho.iter().sum::<f64>() / rho.len() as f64;
            rho.iter().map(|x| (x - m).abs()).fold(0.0, f64::max)
        };
        (
            r.sim.counts,
            spread(&rho0),
            spread(&r.sim.particles.rho),
            (0..3).map(|c| (p1[c] - p0[c]).abs()).fold(0.0, f64::max) / r.sim.momentum_scale(),
        )
    };
    let (c_plain, _, plain, _) = run(&scene(""));
    let (c, start, diffused, drift) = run(&scene(
        "density_diffusion = { delta = 0.5, form = \"molteni\" }\n",
    ));
    assert_eq!(c_plain.density_diffusion, 0);
    assert_eq!(c.density_diffusion, 2 * 200);
    assert!(start > 0.0);
    // At kΔx = π/4, h/Δx = 2, δ = 0.5 the analysis gives Γ = 0.504 c/h (`sphstab dispersion`),
    // so over t = 4 the wave's density falls by e^{-2}; require at least 5 % below the
    // undamped run (whose wave only oscillates).
    assert!(
        diffused < 0.95 * plain,
        "diffused {diffused} vs plain {plain}"
    );
    assert!(drift < 1e-13, "momentum drift {drift}");
}

/// `sphstab modes --density-diffusion` on a periodic chain block: by Bloch's theorem its
/// first-order spectrum is the union of the lattice state space's over the commensurate k. The
/// block's matrix comes from dual-number columns on the configuration, the lattice's from the
/// Bloch sums of the patch (the same terms, assembled differently): the fastest rate to 1e-9
/// (dense eigen-solves of order 3N = 72, entries of order one), in tension (where the
/// diffusion adds growth) for both forms.
#[test]
fn the_modes_of_a_periodic_block_are_the_lattice_state_space() {
    use sphstab::stability::modes::{
        LatticeBlock, ModesOptions, SolvePath, from_lattice_block, modes_of,
    };
    let (q, cells, s) = (0.7, 24, 0.3);
    for form in [DiffusionForm::Molteni, DiffusionForm::Antuono] {
        let dd = DensityDiffusion { delta: 0.1, form };
        let mut conf = from_lattice_block(&LatticeBlock {
            lattice: LatticeName::Chain,
            kernel: KernelName::CubicSpline,
            spacing: q,
            stress: s,
            cells,
            scheme: None,
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
            total_lagrangian: Default::default(),
        })
        .unwrap();
        conf.diffusion = Some(dd);
        let r = modes_of(
            &conf,
            &ModesOptions {
                top: 2,
                path: SolvePath::Auto,
            },
            &sphstab::progress::Silent,
        )
        .unwrap();
        let an = analysis(KernelName::CubicSpline, LatticeName::Chain, q, s, dd);
        let want = (1..cells)
            .map(|n| {
                let k = 2.0 * PI * n as f64 / cells as f64;
                an.growth_rate(&[k, 0.0, 0.0]).unwrap()
            })
            .fold(0.0f64, f64::max);
        let got = r.modes.modes[0].growth_rate;
        assert!(want > 0.0);
        assert!(
            (got - want).abs() < 1e-9 * want.max(1.0),
            "{form}: {got} vs {want}"
        );
    }
}
