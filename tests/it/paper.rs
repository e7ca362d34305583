//! The paper's claims of sections 3 to 5, as the `reproduce` studies compute them.

use sphstab::paper::balloon::balloon;
use sphstab::paper::fits::fits;
use sphstab::paper::momentum::{MomentumSpec, run_momentum};
use sphstab::paper::three_particles::{DISPLACEMENT, three_particles};
use sphstab::scheme::shape::ShapeScheme;

/// Figure 3: the MLS fit of σ ≡ 1 is 1 to round-off everywhere on the body (it reproduces
/// constants exactly; 1e-12 covers the sums of ~10 terms); the SPH fit is within 10 % of 1 at
/// interior points away from the void and the ends (the jitter's ripple reaches 8 %), falls
/// to about 2/3 at the ends (half a kernel, plus the particles near the edge) and below 1/2
/// in the void.
#[test]
fn figure_3_mls_fits_a_constant_exactly_where_sph_falls_off() {
    let f = fits(1, 601).unwrap();
    for &(x, m) in &f.mls {
        assert!((m - 1.0).abs() < 1e-12, "MLS at {x}: {m}");
    }
    let at = |x0: f64| {
        f.sph
            .iter()
            .min_by(|a, b| (a.0 - x0).abs().total_cmp(&(b.0 - x0).abs()))
            .unwrap()
            .1
    };
    for x in [2.0, 3.0, 9.0, 10.0] {
        assert!((at(x) - 1.0).abs() < 0.1, "SPH at {x}: {}", at(x));
    }
    let (first, last) = (f.sph[0].1, f.sph[f.sph.len() - 1].1);
    assert!(first < 0.75 && last < 0.75, "ends {first}, {last}");
    assert!(at(6.0) < 0.5, "void {}", at(6.0));
}

/// The gas balloon: at t = 0 every SPH surface particle accelerates outward, while the MLS
/// accelerations are zero to round-off (below 1e-12 of SPH's; observed 4e-15); over t = 10 the
/// SPH balloon expands (rms radius × > 1.2) and the MLS one does not move (1e-10).
#[test]
fn the_mls_balloon_does_not_see_its_surface() {
    let sph = balloon(ShapeScheme::Sph, 10.0).unwrap();
    let mls = balloon(ShapeScheme::Mls, 10.0).unwrap();
    assert!(sph.min_outward_acceleration > 0.0, "{sph:?}");
    assert!(mls.surface_acceleration < 1e-12 * sph.surface_acceleration);
    assert!(mls.interior_acceleration < 1e-12 * sph.surface_acceleration);
    let (rs, rm) = (sph.radius.last().unwrap().1, mls.radius.last().unwrap().1);
    assert!(rs > 1.2, "sph radius {rs}");
    assert!((rm - 1.0).abs() < 1e-10, "mls radius {rm}");
}

/// Three particles: in tension the displaced middle particle runs to its neighbour (SPH and
/// the symmetrised MLS, within t = 40); in compression it oscillates about the centre with its
/// initial amplitude (leapfrog energy error only: within 2 %); under MLS a uniform stress exerts
/// no force, so it stays where it was put (1e-12).
#[test]
fn the_middle_of_three_particles_joins_a_neighbour_in_tension() {
    for scheme in [ShapeScheme::Sph, ShapeScheme::SymmetrisedMls] {
        let path = three_particles(scheme, 0.1, 40.0).unwrap();
        let (t, x) = *path.last().unwrap();
        assert!(x > 0.9 && t < 40.0, "{scheme}: x = {x} at t = {t}");
    }
    let path = three_particles(ShapeScheme::Sph, -0.1, 40.0).unwrap();
    let max = path.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let min = path.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(
        max < 1.02 * DISPLACEMENT && min < -0.98 * DISPLACEMENT,
        "{max} {min}"
    );
    let path = three_particles(ShapeScheme::Mls, 0.1, 40.0).unwrap();
    assert!(path.iter().all(|p| (p.1 - DISPLACEMENT).abs() < 1e-12));
}

/// Momentum: sph and symmetrised MLS conserve it to round-off at every jitter (1e-13 of
/// Σm|v|: 50 steps of sums of ~10⁴ terms); corrected SPH and MLS do not once jittered (> 1e-6;
/// observed 3e-4 to 1e-2), their drift grows from jitter 0.05 to 0.3, and on the unjittered
/// periodic block all four conserve it (1e-13), though the density bump already breaks the
/// pairwise law of the two non-conservative ones.
#[test]
fn only_the_symmetric_schemes_conserve_momentum() {
    let drift = |scheme, jitter| {
        run_momentum(&MomentumSpec {
            scheme,
            dim: 2,
            jitter,
            steps: 50,
            seed: 1,
            free: false,
            diffusion: None,
            transport: None,
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
        })
        .unwrap()
    };
    for scheme in ShapeScheme::ALL {
        let r0 = drift(scheme, 0.0);
        assert!(
            r0.relative_momentum_drift < 1e-13,
            "{scheme} unjittered: {r0:?}"
        );
        let (a, b) = (drift(scheme, 0.05), drift(scheme, 0.3));
        if scheme.conserves_momentum() {
            assert!(b.relative_momentum_drift < 1e-13, "{scheme}: {b:?}");
            assert!(b.relative_newton_defect < 1e-14, "{scheme}: {b:?}");
        } else {
            assert!(a.relative_momentum_drift > 1e-6, "{scheme}: {a:?}");
            assert!(
                b.relative_momentum_drift > a.relative_momentum_drift,
                "{scheme}"
            );
            assert!(b.relative_newton_defect > 1e-6);
        }
    }
}
