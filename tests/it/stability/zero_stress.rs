//! Zero stress.

use super::*;

/// Wavevectors for sweeps: the map's k-samples plus random points of the cube [−π, π]^d.
pub(super) fn sweep_ks(lattice: LatticeName, rng: &mut Rng) -> Vec<Vec3> {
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
            diffusion: None,
            transport: None,
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
            total_lagrangian: None,
        };
        let cells = map::growth_map(&spec, &sphstab::progress::Silent).unwrap();
        // Round-off level: √(16 ε ‖D‖) with ‖D‖ ≲ 20 is ≈ 2e-7.
        for c in &cells {
            assert!(c.growth_rate < 2e-7, "{lattice} {c:?}");
        }
    }
}
