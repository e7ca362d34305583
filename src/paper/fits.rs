//! The paper's Figure 3: fits of a constant field on an irregular 1D particle set with an
//! interior void and two outer boundaries.
//!
//! Particles at nominal spacing Δx = 0.5 h on [0, 12], each moved by a uniform random ±0.2 Δx,
//! with none in the void (5.5 h, 6.7 h) (1.2 h wide, less than the support 2h, so every point
//! keeps neighbours on both sides), every particle with the nominal volume Δx (equal masses at
//! the nominal density). The field is σ ≡ 1.
//! - SPH: `σ̂(x) = Σ_J V_J σ_J W(x − x_J)` falls to about one half at the boundaries and dips at
//!   the void, where the kernel's support is not full;
//! - MLS (linear basis, [`crate::scheme::mls`]): `σ̂(x) = Σ_J φ_J(x) σ_J = 1` to round-off
//!   wherever the moment matrix is regular: it does not see the void or the boundaries.

use crate::kernel::{Kernel, KernelName};
use crate::random::uniform;
use crate::scheme::mls::{Sample, mls_values};
use crate::scheme::shape::ShapeError;

/// The void (units of h).
pub const VOID: (f64, f64) = (5.5, 6.7);

/// The particles and both fits on a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Fits {
    /// Particle positions.
    pub particles: Vec<f64>,
    /// `(x, σ̂_SPH(x))`.
    pub sph: Vec<(f64, f64)>,
    /// `(x, σ̂_MLS(x))`.
    pub mls: Vec<(f64, f64)>,
}

/// The particle positions (sorted).
pub fn particles(seed: u64) -> Vec<f64> {
    let dx = 0.5;
    let mut state = seed;
    (0..=24)
        .map(|j| j as f64 * dx + 0.2 * dx * uniform(&mut state))
        .filter(|&x| !(VOID.0..VOID.1).contains(&x))
        .collect()
}

/// Both fits of σ ≡ 1 on `n` grid points across the body.
pub fn fits(seed: u64, n: usize) -> Result<Fits, ShapeError> {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    let x = particles(seed);
    let v = vec![0.5; x.len()];
    let (lo, hi) = (x[0], x[x.len() - 1]);
    let mut sph = Vec::with_capacity(n);
    let mut mls = Vec::with_capacity(n);
    for i in 0..n {
        let at = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        let samples: Vec<Sample<f64>> = x
            .iter()
            .zip(&v)
            .filter(|(xj, _)| (at - **xj).abs() < kernel.support())
            .map(|(&xj, &vj)| {
                let d = at - xj;
                let (w, dw) = kernel.w_dw_real(d.abs(), 1.0);
                let g = if d != 0.0 { dw * d.signum() } else { 0.0 };
                Sample {
                    offset: [xj - at, 0.0, 0.0],
                    volume: vj,
                    w,
                    grad_w: [g, 0.0, 0.0],
                }
            })
            .collect();
        sph.push((at, samples.iter().map(|s| s.volume * s.w).sum()));
        mls.push((at, mls_values(1, 1.0, &samples, i)?.iter().sum()));
    }
    Ok(Fits {
        particles: x,
        sph,
        mls,
    })
}
