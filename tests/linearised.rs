//! The linearised dynamical matrix (exact dual-number differentiation of the pair forces)
//! against the closed form, finite differences, and the known thresholds.

use num_complex::Complex64;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::scheme::MomentumName;
use sphstab::scheme::shape::ShapeScheme;
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice, growth_rate};

/// Largest entry difference of the linearised and closed-form D(k), relative to the largest
/// entry of the closed form at k and at a generic wavevector (D can vanish at k itself, e.g.
/// the cubic spline's chain at q = 1/2 and k = π, where the odd shells' W'' cancel).
fn relative_difference(
    lin: &LinearisedDispersion,
    closed: &LatticeDispersion,
    k: &Vec3,
    s: f64,
) -> f64 {
    let dim = lin.dim();
    let generic: Vec3 = std::array::from_fn(|a| if a < dim { 0.7 + 0.3 * a as f64 } else { 0.0 });
    let d = closed.modal(k).at_stress(s);
    let dg = closed.modal(&generic).at_stress(s);
    let l = lin.matrix(k);
    let mut scale: f64 = 0.0;
    let mut diff: f64 = 0.0;
    for i in 0..dim {
        for j in 0..dim {
            scale = scale.max(d[i][j].abs()).max(dg[i][j].abs());
            diff = diff.max((l[i][j] - Complex64::new(d[i][j], 0.0)).norm());
        }
    }
    diff / scale
}

#[test]
fn sph_linearised_equals_closed_form() {
    let cases: &[(LatticeName, &[f64], &[Vec3])] = &[
        (
            LatticeName::Chain,
            &[0.5, 0.8, 1.0, 1.3],
            &[[0.7, 0.0, 0.0], [std::f64::consts::PI, 0.0, 0.0]],
        ),
        (
            LatticeName::Square,
            &[0.5, 0.9, 1.2],
            &[
                [0.9, 0.4, 0.0],
                [std::f64::consts::PI, std::f64::consts::PI, 0.0],
            ],
        ),
        (LatticeName::Hexagonal, &[1.0], &[[1.1, -0.6, 0.0]]),
        (LatticeName::Bcc, &[1.0], &[[0.5, 1.2, -0.7]]),
    ];
    let kernels = [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
        KernelName::Gaussian,
    ];
    let mut worst: f64 = 0.0;
    for (lat, spacings, ks) in cases {
        let lattice = Lattice::new(*lat);
        for name in kernels {
            let kernel = Kernel::new(name, lattice.dim()).unwrap();
            for &q in *spacings {
                let closed = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
                for s in [-0.3, 0.0, 0.4] {
                    for form in [MomentumName::Symmetric, MomentumName::Paper] {
                        let choice = SchemeChoice {
                            momentum: form,
                            ..SchemeChoice::default()
                        };
                        let lin = LinearisedDispersion::continuum(&kernel, &lattice, q, s, choice)
                            .unwrap();
                        assert!((lin.rho0() - closed.rho0()).abs() <= 1e-14 * closed.rho0());
                        for k in *ks {
                            let e = relative_difference(&lin, &closed, k, s);
                            worst = worst.max(e);
                            assert!(e < 1e-9, "{name} {lat} q={q} s={s} {form:?} k={k:?}: {e:e}");
                        }
                    }
                }
            }
        }
    }
    eprintln!("worst relative difference {worst:e}");
}
