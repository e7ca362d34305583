//! The three-particle line in tension (the paper's section 2 in miniature).
//!
//! Particles at −Δx, 0, +Δx (Δx = h, cubic spline, unit reference density), the outer two held
//! fixed, all at the same constant stress σ0 (a linear equation of state with c = 0), the
//! middle one displaced by δ = 0.01 Δx at rest and integrated by leapfrog under the scheme's
//! pair forces ([`crate::scheme::forces`]). For SPH the force on the middle particle is
//! `F = 2σ0 V² [W'(Δx + δ) − W'(Δx − δ)] ≈ 4σ0 V² W''(Δx) δ`: with W''(Δx) > 0 (past the
//! inflection 2h/3) it pushes the particle further in tension, so it runs to its neighbour; in
//! compression it restores. MLS sees no force from a uniform stress at all (Σ_J ∇φ_J = 0): the
//! particle stays where it was put.

use crate::kernel::{Kernel, KernelName};
use crate::scheme::forces::{Cloud, Continuum, Interaction, Link};
use crate::scheme::shape::{ShapeError, ShapeScheme};
use crate::scheme::{LinearEos, MomentumName};

/// The initial displacement of the middle particle (units of Δx = h).
pub const DISPLACEMENT: f64 = 0.01;
/// The time step (units h/c).
pub const DT: f64 = 0.01;

/// The middle particle's position over time, `(t, x)`.
pub fn three_particles(
    scheme: ShapeScheme,
    sigma0: f64,
    t_end: f64,
) -> Result<Vec<(f64, f64)>, ShapeError> {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    let inter = Interaction::Continuum(Box::new(Continuum {
        kernel,
        h: 1.0,
        eos: LinearEos {
            c: 0.0,
            rho0: 1.0,
            sigma0,
        },
        momentum: MomentumName::Symmetric,
        scheme,
        artificial_stress: None,
        reference: None,
        grad_h: None,
    }));
    let Interaction::Continuum(c) = &inter else {
        unreachable!("built above")
    };
    let m = [1.0; 3];
    let all = |j: u32| Link { j, shift: [0.0; 3] };
    let links = vec![
        vec![all(1), all(2)],
        vec![all(0), all(2)],
        vec![all(0), all(1)],
    ];
    let mut x = [[-1.0, 0.0, 0.0], [DISPLACEMENT, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let accel = |x: &[[f64; 3]; 3]| -> Result<f64, ShapeError> {
        let cloud = Cloud {
            dim: 1,
            x,
            m: &m,
            links: &links,
        };
        let rho = c.densities(&cloud)?;
        Ok(inter.accelerations(&cloud, &rho, &[1])?[0][0])
    };
    let steps = (t_end / DT).round() as usize;
    let mut v = 0.0;
    let mut a = accel(&x)?;
    let mut out = vec![(0.0, x[1][0])];
    for s in 1..=steps {
        v += 0.5 * DT * a;
        x[1][0] += DT * v;
        a = accel(&x)?;
        v += 0.5 * DT * a;
        out.push((s as f64 * DT, x[1][0]));
        // Stop once it has joined a neighbour (a pair closer than a tenth of the spacing).
        if 1.0 - x[1][0].abs() < 0.1 {
            break;
        }
    }
    Ok(out)
}
