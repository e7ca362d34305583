//! The modes of a finite configuration under a first-order scheme: the transport velocity
//! (positions and velocities, `U̇ = V + T U`, `V̇ = −A U`) and δ-SPH density diffusion
//! (positions, velocities and densities). Both matrices are assembled from dual-number columns
//! of the schemes' own terms ([`crate::scheme::transport`], [`crate::scheme::continuity`],
//! [`crate::scheme::forces`]) about the configuration at rest, with its summation densities;
//! the eigen-solve is faer's general decomposition of the whole matrix (dense; the problems are
//! not self-adjoint). On a periodic block their spectra are the unions of the lattice
//! problems' (`stability::transport`, `stability::state_space`) over the commensurate k.

use faer::Mat;
use num_complex::Complex64;
use num_dual::Dual64;
use rayon::prelude::*;

use super::configuration::{Modes, displacement, finish, seeded, within};
use super::dispersion::StabilityError;
use super::regions::Region;
use crate::lattice::Vec3;
use crate::linalg::hessenberg_vectors::canonical_phase;
use crate::scheme::continuity::{DensityDiffusion, continuity_rate};
use crate::scheme::forces::{Cloud, Continuum, Interaction, Link};
use crate::scheme::shape::ShapeError;
use crate::scheme::transport::TransportVelocity;

/// Dense columns into a matrix: column `col` holds `(row, value)` pairs.
fn assemble(rows: usize, columns: &[Vec<(usize, f64)>]) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(rows, columns.len());
    for (col, entries) in columns.iter().enumerate() {
        for &(r, v) in entries {
            out[(r, col)] = v;
        }
    }
    out
}

/// `T = (Δt/2) ∂â/∂x` of the configuration (order `dim · N`): the transport velocity's drift
/// correction differentiated by dual numbers, with the summation densities of `densities` in
/// the same arithmetic. Column `(j, b)` reaches the particles within two links of j.
pub fn transport_matrix(
    tv: &TransportVelocity,
    densities: &Continuum,
    dt: f64,
    dim: usize,
    x: &[Vec3],
    m: &[f64],
    links: &[Vec<Link>],
) -> Result<Mat<f64>, ShapeError> {
    let n = x.len();
    let base = Cloud { dim, x, m, links };
    let base_rho = densities.densities(&base)?;
    let columns: Vec<Vec<(usize, f64)>> = (0..n * dim)
        .into_par_iter()
        .map(|col| -> Result<Vec<(usize, f64)>, ShapeError> {
            let (j, b) = (col / dim, col % dim);
            let (xd, rho) = seeded(Some(densities), &base_rho, &base, j, b)?;
            let cloud = Cloud {
                dim,
                x: &xd,
                m,
                links,
            };
            let targets = within(links, j, 2);
            let a = tv.acceleration(&cloud, &rho, &densities.kernel, densities.h, &targets);
            Ok(targets
                .into_iter()
                .zip(a)
                .flat_map(|(i, ai)| (0..dim).map(move |c| (dim * i + c, 0.5 * dt * ai[c].eps)))
                .collect())
        })
        .collect::<Result<_, _>>()?;
    Ok(assemble(n * dim, &columns))
}

/// The first-order matrix of δ-SPH about the configuration at rest with its summation
/// densities: `Y = (x, v, ρ)` (order `2dN + N`), `ẋ = v`, `v̇ = a(x, ρ)` (the pair forces of
/// `inter` with the densities as state), `ρ̇ = Σ_j m_j (v_i − v_j)·∇_i W_ij + D_i(x, ρ)`.
/// Column `(j, b)` of the positions reaches two links (the diffusion's renormalised gradients
/// at the neighbours; the forces' reach at fixed densities is within it), of the velocities
/// one, of the densities two.
pub fn diffusion_matrix(
    inter: &Interaction,
    dd: &DensityDiffusion,
    dim: usize,
    x: &[Vec3],
    m: &[f64],
    links: &[Vec<Link>],
) -> Result<Mat<f64>, StabilityError> {
    let Interaction::Continuum(c) = inter else {
        return Err(StabilityError::NotSelfAdjoint {
            asymmetry: f64::INFINITY,
        });
    };
    let n = x.len();
    let order = 2 * dim * n + n;
    let base_rho = c.densities(&Cloud { dim, x, m, links })?;
    let columns: Vec<Vec<(usize, f64)>> = (0..order)
        .into_par_iter()
        .map(|col| -> Result<Vec<(usize, f64)>, StabilityError> {
            let mut xd: Vec<[Dual64; 3]> =
                x.iter().map(|p| p.map(|v| Dual64::new(v, 0.0))).collect();
            let mut vd: Vec<[Dual64; 3]> = vec![[Dual64::new(0.0, 0.0); 3]; n];
            let mut rho: Vec<Dual64> = base_rho.iter().map(|&r| Dual64::new(r, 0.0)).collect();
            let (j, what) = if col < dim * n {
                (col / dim, 0)
            } else if col < 2 * dim * n {
                ((col - dim * n) / dim, 1)
            } else {
                (col - 2 * dim * n, 2)
            };
            match what {
                0 => xd[j][col % dim].eps = 1.0,
                1 => vd[j][(col - dim * n) % dim].eps = 1.0,
                _ => rho[j].eps = 1.0,
            }
            let cloud = Cloud {
                dim,
                x: &xd,
                m,
                links,
            };
            let mut out = Vec::new();
            if what == 1 {
                // ẋ = v: the identity block.
                out.push((col - dim * n, 1.0));
            }
            let targets = within(links, j, inter.reach().max(2));
            if what != 1 {
                let a = inter.accelerations(&cloud, &rho, &targets)?;
                for (&i, ai) in targets.iter().zip(&a) {
                    for (k, ak) in ai.iter().enumerate().take(dim) {
                        out.push((dim * n + dim * i + k, ak.eps));
                    }
                }
            }
            let rates = dd.rates(&cloud, &rho, &c.kernel, c.h, c.eos.c, &targets)?;
            for (&i, d) in targets.iter().zip(&rates) {
                let cont = continuity_rate(&cloud, &vd, &c.kernel, c.h, i);
                out.push((2 * dim * n + i, d.eps + cont.eps));
            }
            Ok(out)
        })
        .collect::<Result<_, _>>()?;
    Ok(assemble(order, &columns))
}

/// `[[T, I], [−A, 0]]` from the dynamical matrix `A = −∂a/∂x` (with the summation density's
/// response) and the transport block `T`.
pub fn transport_first_order(a: &Mat<f64>, t: &Mat<f64>) -> Mat<f64> {
    let order = a.nrows();
    Mat::<f64>::from_fn(2 * order, 2 * order, |r, c| match (r < order, c < order) {
        (true, true) => t[(r, c)],
        (true, false) => f64::from(u8::from(c - order == r)),
        (false, true) => -a[(r - order, c)],
        (false, false) => 0.0,
    })
}

/// The modes of `Ẏ = F Y` whose first `dim · N` components are the positions: every eigenvalue
/// λ of F by faer's general decomposition, the `top` with the largest `Re λ` first. Each mode
/// reports `ω² = −λ²` and the growth rate `max(0, Re λ)`; its displacement is the position part
/// of the eigenvector (turned to [`canonical_phase`], real part, unit norm). The matrix size and
/// asymmetry reported are F's.
pub fn first_order_modes(
    f: &Mat<f64>,
    dim: usize,
    n: usize,
    regions: &[Region],
    top: usize,
) -> Result<Modes, StabilityError> {
    let size = f.nrows();
    let (mut asym, mut scale) = (0.0f64, 0.0f64);
    for r in 0..size {
        for c in 0..size {
            asym = asym.max((f[(r, c)] - f[(c, r)]).abs());
            scale = scale.max(f[(r, c)].abs());
        }
    }
    let evd = f.eigen()?;
    let (u, vals) = (evd.U(), evd.S());
    let lambda: Vec<Complex64> = (0..size).map(|k| vals[k]).collect();
    let mut idx: Vec<usize> = (0..size).collect();
    idx.sort_by(|&x, &y| lambda[y].re.total_cmp(&lambda[x].re));
    let ones = vec![1.0; n];
    let all: Vec<(f64, f64, Option<f64>, Vec<Vec3>)> = idx[..size.min(top.max(1))]
        .iter()
        .map(|&k| {
            let mut v: Vec<Complex64> = (0..dim * n).map(|r| u[(r, k)]).collect();
            canonical_phase(&mut v);
            let w2 = -(lambda[k] * lambda[k]);
            let shape = displacement(&|r| v[r].re, dim, &ones);
            (w2.re, w2.im, Some(lambda[k].re.max(0.0)), shape)
        })
        .collect();
    let mut omega2: Vec<f64> = lambda.iter().map(|l| -(l * l).re).collect();
    omega2.sort_by(f64::total_cmp);
    let asymmetry = if scale > 0.0 { asym / scale } else { 0.0 };
    Ok(finish(n, size, false, asymmetry, all, omega2, regions))
}
