//! Total Lagrangian SPH (Bonet & Lok 1999; Ganzenmüller 2015): the deformation gradient exact
//! for affine motions, the forces as the negative gradient of the energy Σ V Ψ(F) summed by
//! hand, momentum conservation of the pair forces with hourglass control, and the dual-number
//! linearisation of the scheme's own code against the closed form of docs/schemes.md ("Total
//! Lagrangian SPH"), its long-wave limit and its zero-energy modes.

use num_dual::Dual64;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::scheme::Elastic;
use sphstab::scheme::forces::{Cloud, Interaction, Link};
use sphstab::scheme::total_lagrangian::{Constitutive, Reference, TotalLagrangian, lame};
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};
use sphstab::stability::total_lagrangian::{
    ModeKind, TotalLagrangianChoice, TotalLagrangianDispersion,
};
use std::sync::Arc;

/// A jittered 2D block of `n × n` particles at spacing `dx` (deterministic jitter of 0.15 Δx),
/// volumes Δx², every pair within `radius` linked.
fn block(n: usize, dx: f64, radius: f64) -> (Vec<[f64; 3]>, Vec<f64>, Vec<Vec<Link>>) {
    let x: Vec<[f64; 3]> = (0..n * n)
        .map(|t| {
            let (i, j, f) = (t / n, t % n, t as f64);
            [
                i as f64 * dx + 0.15 * dx * (1.7 * f).sin(),
                j as f64 * dx + 0.15 * dx * (2.3 * f + 0.5).cos(),
                0.0,
            ]
        })
        .collect();
    let links = (0..x.len())
        .map(|a| {
            (0..x.len())
                .filter(|&b| {
                    let d = ((x[a][0] - x[b][0]).powi(2) + (x[a][1] - x[b][1]).powi(2)).sqrt();
                    b != a && d < radius
                })
                .map(|b| Link {
                    j: b as u32,
                    shift: [0.0; 3],
                })
                .collect()
        })
        .collect();
    (x, vec![dx * dx; n * n], links)
}

const STEEL: Elastic = Elastic {
    youngs_modulus: 2.0,
    poisson_ratio: 0.3,
};

fn scheme(law: Constitutive, hourglass: f64, reference: Reference) -> TotalLagrangian {
    TotalLagrangian {
        elastic: STEEL,
        law,
        hourglass,
        reference: Arc::new(reference),
    }
}

/// The block deformed by a smooth non-affine map (so F varies and ε ≠ 0).
fn deformed(x: &[[f64; 3]]) -> Vec<[f64; 3]> {
    x.iter()
        .map(|p| {
            [
                1.05 * p[0] + 0.1 * p[1] + 0.02 * (p[1] * 1.3).sin(),
                -0.04 * p[0] + 0.97 * p[1] + 0.03 * (p[0] * 0.9).cos(),
                0.0,
            ]
        })
        .collect()
}

/// F of an affine motion x = A X + b is A at every particle, boundary ones included (the
/// corrected gradient reproduces linear fields exactly): to 1e-12, round-off of sums of ~30
/// terms of size 1.
#[test]
fn deformation_gradient_is_exact_for_affine_motions() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let (x, v, links) = block(7, 0.5, 1.0 * 2.0);
    let reference = Reference::new(2, x.clone(), v.clone(), links.clone(), &kernel, 1.0).unwrap();
    let tl = scheme(Constitutive::SaintVenantKirchhoff, 0.0, reference);
    let a = [[1.1, 0.3], [-0.2, 0.9]];
    let moved: Vec<[f64; 3]> = x
        .iter()
        .map(|p| {
            [
                a[0][0] * p[0] + a[0][1] * p[1] + 0.7,
                a[1][0] * p[0] + a[1][1] * p[1] - 0.4,
                0.0,
            ]
        })
        .collect();
    let cloud = Cloud {
        dim: 2,
        x: &moved,
        m: &v,
        links: &links,
    };
    for i in 0..x.len() {
        let f = tl.deformation_gradient(&cloud, i);
        for r in 0..2 {
            for c in 0..2 {
                assert!(
                    (f[r][c] - a[r][c]).abs() < 1e-12,
                    "particle {i}: F[{r}][{c}] = {} against {}",
                    f[r][c],
                    a[r][c]
                );
            }
        }
    }
}

/// The strain energy density of SVK, `Ψ = λ/2 (tr E)² + μ E:E`, and of geometrically linear
/// Hooke, `Ψ = λ/2 (tr ε)² + μ ε:ε`, written out here (not the library's P).
fn energy_density(law: Constitutive, f: &[[Dual64; 3]; 3]) -> Dual64 {
    let (lambda, mu) = lame(&STEEL);
    let mut e = [[Dual64::from(0.0); 2]; 2];
    for a in 0..2 {
        for b in 0..2 {
            e[a][b] = match law {
                Constitutive::SaintVenantKirchhoff => {
                    (f[0][a] * f[0][b] + f[1][a] * f[1][b]) * 0.5 - if a == b { 0.5 } else { 0.0 }
                }
                Constitutive::Hooke => (f[a][b] + f[b][a]) * 0.5 - if a == b { 1.0 } else { 0.0 },
            };
        }
    }
    let tr = e[0][0] + e[1][1];
    let ee = e[0][0] * e[0][0] + e[0][1] * e[0][1] + e[1][0] * e[1][0] + e[1][1] * e[1][1];
    tr * tr * (0.5 * lambda) + ee * mu
}

/// Without hourglass control the force on each particle is `−∂/∂x_k Σ_i V_i Ψ(F_i)`, the
/// energy summed by hand from the library's F and the Ψ above, differentiated with dual
/// numbers: to 1e-11 relative (round-off of the two assemblies).
#[test]
fn forces_are_the_negative_gradient_of_the_strain_energy() {
    let kernel = Kernel::new(KernelName::WendlandC2, 2).unwrap();
    let (x, v, links) = block(6, 0.5, 2.0);
    for law in [Constitutive::SaintVenantKirchhoff, Constitutive::Hooke] {
        let reference =
            Reference::new(2, x.clone(), v.clone(), links.clone(), &kernel, 1.0).unwrap();
        let tl = scheme(law, 0.0, reference);
        let now = deformed(&x);
        let cloud = Cloud {
            dim: 2,
            x: &now,
            m: &v,
            links: &links,
        };
        let targets: Vec<usize> = (0..x.len()).collect();
        let inter = Interaction::TotalLagrangian(Box::new(tl.clone()));
        let forces = inter.forces(&cloud, &[], &targets).unwrap();
        let scale = forces
            .iter()
            .flat_map(|f| f.total())
            .fold(0.0f64, |m, c| m.max(c.abs()));
        for k in [0, 8, 14, 21, 35] {
            for b in 0..2 {
                let mut xd: Vec<[Dual64; 3]> = now.iter().map(|p| p.map(Dual64::from)).collect();
                xd[k][b].eps = 1.0;
                let dual = Cloud {
                    dim: 2,
                    x: &xd,
                    m: &v,
                    links: &links,
                };
                let energy = (0..x.len()).fold(Dual64::from(0.0), |acc, i| {
                    acc + energy_density(law, &tl.deformation_gradient(&dual, i)) * v[i]
                });
                let f = forces[k].total()[b];
                assert!(
                    (f + energy.eps).abs() < 1e-11 * scale,
                    "{law}: particle {k} axis {b}: force {f} against −∂E/∂x {}",
                    -energy.eps
                );
            }
        }
    }
}

/// The pair forces with hourglass control are antisymmetric, `F_ij = −F_ji`, so momentum is
/// conserved pair by pair: to 1e-14 of the largest pair force.
#[test]
fn pair_forces_with_hourglass_control_are_antisymmetric() {
    let kernel = Kernel::new(KernelName::QuinticSpline, 2).unwrap();
    let (x, v, links) = block(6, 0.6, 3.0);
    let reference = Reference::new(2, x.clone(), v.clone(), links.clone(), &kernel, 1.0).unwrap();
    let tl = scheme(Constitutive::SaintVenantKirchhoff, 10.0, reference);
    let now = deformed(&x);
    let cloud = Cloud {
        dim: 2,
        x: &now,
        m: &v,
        links: &links,
    };
    let targets: Vec<usize> = (0..x.len()).collect();
    let pairs = tl.pair_forces(&cloud, &targets);
    let scale = pairs
        .iter()
        .flatten()
        .flatten()
        .fold(0.0f64, |m, c| m.max(c.abs()));
    assert!(scale > 0.0);
    let mut total = [0.0; 2];
    for (i, row) in pairs.iter().enumerate() {
        for (l, f) in links[i].iter().zip(row) {
            let j = l.j as usize;
            let back = links[j].iter().position(|b| b.j as usize == i).unwrap();
            for c in 0..2 {
                assert!((f[c] + pairs[j][back][c]).abs() < 1e-14 * scale);
                total[c] += f[c];
            }
        }
    }
    assert!(total.iter().all(|t| t.abs() < 1e-12 * scale), "{total:?}");
}

fn choice(law: Constitutive, hourglass: f64) -> TotalLagrangianChoice {
    TotalLagrangianChoice {
        law,
        poisson_ratio: 0.3,
        hourglass,
    }
}

/// The dual-number linearisation of the scheme's code equals the closed form D(k) derived by
/// hand from the energy (docs/schemes.md) on the chain, square, hexagonal and sc lattices, for
/// both laws, three stresses and with and without hourglass control: to 1e-10 of max|D|
/// (round-off of the blocks' sum).
#[test]
fn closed_form_matches_the_linearisation() {
    let cases = [
        (
            LatticeName::Chain,
            KernelName::CubicSpline,
            0.5,
            vec![[0.7, 0.0, 0.0], [3.0, 0.0, 0.0]],
        ),
        (
            LatticeName::Chain,
            KernelName::QuinticSpline,
            0.9,
            vec![[2.1, 0.0, 0.0]],
        ),
        (
            LatticeName::Square,
            KernelName::WendlandC2,
            0.6,
            vec![[0.9, 0.4, 0.0], [3.1, 1.7, 0.0]],
        ),
        (
            LatticeName::Hexagonal,
            KernelName::CubicSpline,
            0.8,
            vec![[1.3, -0.6, 0.0]],
        ),
        (
            LatticeName::Sc,
            KernelName::CubicSpline,
            1.0,
            vec![[0.8, 2.2, -1.1]],
        ),
    ];
    for (lat, name, q, ks) in cases {
        let lattice = Lattice::new(lat);
        let kernel = Kernel::new(name, lattice.dim()).unwrap();
        for law in [Constitutive::SaintVenantKirchhoff, Constitutive::Hooke] {
            for s in [-0.05, 0.0, 0.1] {
                for alpha in [0.0, 5.0] {
                    let c = choice(law, alpha);
                    let lin =
                        LinearisedDispersion::total_lagrangian(&kernel, &lattice, q, s, c).unwrap();
                    let closed =
                        TotalLagrangianDispersion::new(&kernel, &lattice, q, s, c).unwrap();
                    for k in &ks {
                        let (a, b) = (lin.matrix(k), closed.matrix(k));
                        let scale = b.iter().flatten().fold(1e-3f64, |m, x| m.max(x.abs()));
                        for r in 0..lattice.dim() {
                            for col in 0..lattice.dim() {
                                let diff = (a[r][col].re - b[r][col]).abs() + a[r][col].im.abs();
                                assert!(
                                    diff < 1e-10 * scale,
                                    "{lat:?} {name:?} {law} s={s} α={alpha} k={k:?}: D[{r}][{col}] \
                                     linearised {} closed form {}",
                                    a[r][col],
                                    b[r][col]
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Long waves travel at the continuum's speeds: ω²/(k/q)² → λ_L + 2μ = 1 (longitudinal) and
/// μ = (1 − 2ν)/(2(1 − ν)) (transverse) at zero stress, in the linearised scheme; O(k²)
/// corrections at k = 1e-3 are below 1e-5.
#[test]
fn long_waves_have_the_continuum_speeds() {
    let lattice = Lattice::new(LatticeName::Square);
    let kernel = Kernel::new(KernelName::QuinticSpline, 2).unwrap();
    let q = 0.7;
    let nu: f64 = 0.3;
    let lin = LinearisedDispersion::total_lagrangian(
        &kernel,
        &lattice,
        q,
        0.0,
        choice(Constitutive::SaintVenantKirchhoff, 3.0),
    )
    .unwrap();
    let k = 1e-3;
    let w = lin.omega2(&[k, 0.0, 0.0]).unwrap();
    let kk = (k / q).powi(2);
    let transverse = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
    assert!((w[0].re / kk - transverse).abs() < 1e-5, "{}", w[0].re / kk);
    assert!((w[1].re / kk - 1.0).abs() < 1e-5, "{}", w[1].re / kk);
}

/// At the chain's zone boundary the deformation gradient does not see the mode (γ(π) = 0 for
/// every kernel and spacing): a neutral zero-energy mode. Hourglass control gives it
/// ω² = 4αEV Σ_{n odd} W(nq)/(nq)² (docs/schemes.md), summed here from the kernel.
#[test]
fn zone_boundary_mode_is_neutral_until_hourglass_control() {
    let lattice = Lattice::new(LatticeName::Chain);
    let k = [std::f64::consts::PI, 0.0, 0.0];
    for name in [
        KernelName::CubicSpline,
        KernelName::QuinticSpline,
        KernelName::WendlandC4,
    ] {
        let kernel = Kernel::new(name, 1).unwrap();
        for q in [0.4, 0.75, 1.1] {
            for s in [-0.1, 0.0, 0.2] {
                let free = LinearisedDispersion::total_lagrangian(
                    &kernel,
                    &lattice,
                    q,
                    s,
                    choice(Constitutive::SaintVenantKirchhoff, 0.0),
                )
                .unwrap();
                let w = free.omega2(&k).unwrap();
                let floor = free.omega2_roundoff();
                assert_eq!(ModeKind::of(w[0].re, w[0].im, floor), ModeKind::Neutral);
                let alpha = 2.0;
                let held = LinearisedDispersion::total_lagrangian(
                    &kernel,
                    &lattice,
                    q,
                    s,
                    choice(Constitutive::SaintVenantKirchhoff, alpha),
                )
                .unwrap();
                let w = held.omega2(&k).unwrap();
                let mut sum = 0.0;
                let mut n = 1;
                while (n as f64) * q < kernel.support() {
                    sum += kernel.w_at(n as f64 * q, 1.0) / (n as f64 * q).powi(2);
                    n += 2;
                }
                let expected = 4.0 * alpha * 1.0 * q * sum;
                assert_eq!(
                    ModeKind::of(w[0].re, w[0].im, held.omega2_roundoff()),
                    ModeKind::Oscillating
                );
                assert!(
                    (w[0].re - expected).abs() < 1e-10 * expected,
                    "{name:?} q={q} s={s}: ω² {} against {expected}",
                    w[0].re
                );
            }
        }
    }
}

/// Where Eulerian SPH is unstable in tension (the cubic chain at q = 1, s = 0.1 grows at
/// √0.8 c/h, docs/conventions.md), total Lagrangian SPH is not: every ω² over the zone is ≥ 0.
#[test]
fn tension_that_breaks_eulerian_sph_leaves_total_lagrangian_stable() {
    let lattice = Lattice::new(LatticeName::Chain);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let euler =
        LinearisedDispersion::continuum(&kernel, &lattice, 1.0, 0.1, SchemeChoice::default())
            .unwrap();
    let k = [std::f64::consts::PI, 0.0, 0.0];
    let g = euler.growth_rate(&euler.omega2(&k).unwrap());
    assert!((g - 0.8f64.sqrt()).abs() < 1e-10, "{g}");
    let tl = LinearisedDispersion::total_lagrangian(
        &kernel,
        &lattice,
        1.0,
        0.1,
        choice(Constitutive::SaintVenantKirchhoff, 0.0),
    )
    .unwrap();
    for i in 1..=64 {
        let k = [std::f64::consts::PI * i as f64 / 64.0, 0.0, 0.0];
        let w = tl.omega2(&k).unwrap();
        assert_eq!(tl.growth_rate(&w), 0.0, "k = {}", k[0]);
    }
}

/// A scene with `scheme = "total-lagrangian"` runs the reference taken at t = 0: the strain
/// energy starts at zero (F = I exactly) and the run of the bar pulled apart keeps
/// momentum; the effects it does not take are refused naming their key.
#[test]
fn scenes_take_total_lagrangian() {
    use sphstab::scene::Scene;
    let text = include_str!("../../analysis/scenes/bar_pull_tl_hourglass.toml")
        .replace("end = 200.0", "end = 2.0");
    let scene = Scene::parse(&text, "bar.toml").unwrap();
    let mut run = scene.start().unwrap();
    let tl = run
        .sim
        .model
        .total_lagrangian
        .clone()
        .expect("total Lagrangian model");
    assert_eq!(tl.hourglass, 5.0);
    assert!(run.sim.model.elastic.is_none(), "no Eulerian stress rate");
    assert!(
        run.sim.internal_energy().abs() < 1e-20,
        "{}",
        run.sim.internal_energy()
    );
    let p0 = run.sim.momentum();
    for _ in 0..40 {
        run.sim.step(0.05).unwrap();
    }
    let p1 = run.sim.momentum();
    assert!((p1[0] - p0[0]).abs() < 1e-13 * run.sim.momentum_scale());
    assert!(run.sim.internal_energy() > 0.0, "the bar is strained");
    for (find, replace, key) in [
        (
            "hourglass = 5.0",
            "hourglass = 5.0\nxsph = 0.5",
            "effects.scheme",
        ),
        ("hourglass = 5.0", "hourglass = 500.0", "effects.hourglass"),
        ("scheme = \"total-lagrangian\"\n", "", "effects.hourglass"),
    ] {
        let bad = text.replace(find, replace);
        let e = Scene::parse(&bad, "bad.toml").expect_err(replace);
        assert!(e.message.contains(key), "{replace}: {}", e.message);
    }
    let fluid = include_str!("../../analysis/scenes/chain_tension.toml").replace(
        "momentum = \"symmetric\"",
        "momentum = \"symmetric\"\nscheme = \"total-lagrangian\"",
    );
    let e = Scene::parse(&fluid, "fluid.toml").expect_err("a fluid");
    assert!(e.message.contains("effects.scheme"), "{}", e.message);
}

/// `map --scheme total-lagrangian`: no tension cell grows, the compression cells grow exactly
/// where SVK's transverse modulus `c_⊥ = S0 + λ²μ` (2D, plane strain, hand-computed here from
/// the stretch that gives the stress) is negative, and the sweep's shard text round-trips.
#[test]
fn total_lagrangian_map_grows_only_where_the_material_does() {
    use sphstab::stability::eigen::Branch;
    use sphstab::stability::map::growth_map;
    use sphstab::stability::shard::MapSweep;
    use sphstab::stability::sweep::Sweep;
    let sweep = MapSweep {
        kernels: vec![KernelName::CubicSpline, KernelName::WendlandC4],
        lattice: LatticeName::Square,
        spacing: Sweep::spacing("0.5:1.2:4").unwrap(),
        stress: Sweep::stress("-0.45:0.45:7").unwrap(),
        k_samples: 8,
        branch: Branch::All,
        diffusion: None,
        transport: None,
        smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: Some(TotalLagrangianChoice::default()),
    };
    assert_eq!(MapSweep::parse(&sweep.text()).unwrap(), sweep);
    let cells = growth_map(&sweep.spec(), &sphstab::progress::Silent).unwrap();
    // ν = 0.25, λ_L + 2μ = 1: λ_L = μ = 1/3; in-plane equibiaxial S0 = (4/3)(λ² − 1)/2 = s.
    let (lambda, mu) = (1.0 / 3.0, 1.0 / 3.0);
    for c in &cells {
        let l2 = 1.0 + 2.0 * c.stress / (2.0 * lambda + 2.0 * mu);
        let perp = c.stress + l2 * mu;
        assert_eq!(c.growth_rate > 0.0, perp < 0.0, "{c:?}");
        if c.stress > 0.0 {
            assert_eq!(c.growth_rate, 0.0);
        }
    }
}

/// One line and exit code 2 for the flags total Lagrangian SPH does not take or their values
/// out of range.
#[test]
fn cli_refuses_total_lagrangian_misuse() {
    let base = ["--kernel", "cubic-spline", "--spacing", "1", "--k", "1"];
    let cases: [&[&str]; 6] = [
        &["--hourglass", "1"],
        &["--scheme", "total-lagrangian", "--viscosity", "1"],
        &["--scheme", "total-lagrangian", "--poisson-ratio", "0.6"],
        &["--scheme", "total-lagrangian", "--hourglass", "-1"],
        &["--scheme", "total-lagrangian", "--stress", "-0.5"],
        &["--scheme", "total-lagrangian", "--density", "continuity"],
    ];
    for extra in cases {
        let args: Vec<&str> = ["dispersion"]
            .iter()
            .chain(&base)
            .chain(extra)
            .copied()
            .collect();
        let o = crate::common::binary::sphstab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    let o = crate::common::binary::sphstab(&[
        "confirm",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--lattice",
        "sc",
        "--scheme",
        "total-lagrangian",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// The modes of a real configuration: a periodic 8 × 8 square block stretched to s = 0.2 has
/// exactly the zero modes the closed form predicts, the 2 translations (k = 0) and the 2
/// polarisations of each of the 3 zero-energy points (π, 0), (0, π), (π, π) where every
/// sin(k·R) vanishes: 8. Hourglass control leaves the 2 translations. Zero: |ω²| below 1e-10
/// of the largest (the dual-number Jacobian is exact to round-off).
#[test]
fn modes_of_a_stretched_block_count_the_zero_energy_modes() {
    use faer::Side;
    use sphstab::stability::configuration::dynamical_matrix;
    use sphstab::stability::modes::input::{LatticeBlock, from_lattice_block};
    for (hourglass, zeros) in [(0.0, 8), (2.0, 2)] {
        let conf = from_lattice_block(&LatticeBlock {
            lattice: LatticeName::Square,
            kernel: KernelName::CubicSpline,
            spacing: 0.7,
            stress: 0.2,
            cells: 8,
            scheme: Some(sphstab::scheme::shape::ShapeScheme::TotalLagrangian),
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
            total_lagrangian: choice(Constitutive::SaintVenantKirchhoff, hourglass),
        })
        .unwrap();
        let a = dynamical_matrix(&conf.interaction, 2, &conf.x, &conf.m, &conf.links).unwrap();
        let sym =
            faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        let w = sym.self_adjoint_eigenvalues(Side::Lower).unwrap();
        let top = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let found = w.iter().filter(|x| x.abs() < 1e-10 * top).count();
        assert_eq!(found, zeros, "hourglass {hourglass}: {:?}", &w[..10]);
        assert!(
            w.iter().all(|&x| x > -1e-10 * top),
            "no growing mode in tension"
        );
    }
}
