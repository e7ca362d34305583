//! Unstable modes of a finite particle configuration: the full `dN × dN` linearisation of the
//! solver's own pair forces ([`crate::scheme::forces`]) about the configuration, by the same
//! dual-number differentiation as [`super::linearised`], and its eigen-solve.
//!
//! Column `(j, b)` of the Jacobian `J = ∂a/∂x` seeds `x_j[b]` as a dual number; only the
//! particles within the scheme's reach of j (link distance 2, or 3 for the symmetrised MLS, 1
//! for a potential) can feel it, so only their accelerations are evaluated, and only the
//! summation densities of j and its neighbours are recomputed. The modes of `ẍ = J x` are
//! `x = u e^{st}` with `s² = −ω²`, `ω² ∈ eig(A)`, `A = −J`; growth rate `Re √(−ω²)`.
//!
//! Where the scheme conserves energy (SPH with summation density), `m_i J_ij` is the negative
//! Hessian of the energy and the mass-weighted `S = M^{1/2} A M^{−1/2}` is symmetric, with real
//! ω² and orthogonal modes: faer's tridiagonalisation and tridiagonal QR give every ω² and
//! inverse iteration the few wanted modes ([`crate::linalg::dense::lowest_symmetric_eigenpairs`]);
//! faer's self-adjoint decomposition is used when many are wanted. Otherwise (corrected SPH,
//! MLS) faer's general solver gives every ω² and inverse iteration on faer's Hessenberg form
//! the few wanted modes ([`crate::linalg::dense::Hessenberg`]), or faer's full decomposition
//! every mode when many are wanted; complex modes are turned to
//! [`crate::linalg::hessenberg_vectors::canonical_phase`] before their real part is drawn. The
//! choice is made by measuring the asymmetry of S.
//!
//! A periodic configuration's spectrum is the union of the lattice D(k) spectra over the
//! commensurate k (Bloch's theorem; checked in the tests to 1e-9).

use faer::{Mat, Side};
use num_complex::Complex64;
use num_dual::Dual64;
use rayon::prelude::*;

use super::dispersion::StabilityError;
use super::regions::Region;
use crate::lattice::Vec3;
use crate::linalg::dense::{Hessenberg, lowest_symmetric_eigenpairs};
use crate::linalg::hessenberg_vectors::canonical_phase;
use crate::scheme::forces::{Cloud, Interaction, Link};

/// Largest matrix order the dense path accepts (10 000 × 10 000 f64 is 800 MB; faer needs a few
/// copies): 2D configurations of 6000 particles.
pub const MAX_ORDER: usize = 12_000;

/// Both paths compute eigenvectors by inverse iteration when at most `order / FEW_MODES` are
/// wanted (`O(n²)` flops each, against faer's `O(n³)` for all of them), and take faer's full
/// decomposition otherwise.
pub const FEW_MODES: usize = 8;

/// Relative asymmetry of the mass-weighted matrix below which it is treated as symmetric
/// (round-off of the dual-number columns is ~1e-15 of the largest entry).
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// One mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeInfo {
    /// ω² (real part), units c²/h².
    pub omega2: f64,
    /// Its imaginary part (zero on the self-adjoint path).
    pub omega2_imag: f64,
    /// `Re √(−ω²)`.
    pub growth_rate: f64,
    /// Participation ratio `(Σ p_i)² / (N Σ p_i²)` of the particle amplitudes `p_i = |u_i|²`:
    /// 1 when every particle moves alike, 1/N for a single particle.
    pub participation: f64,
    /// Share of `Σ p_i` on the outer boundary's particles ([`super::regions`]).
    pub boundary_fraction: f64,
    /// Share of `Σ p_i` on the particles lining voids ([`super::regions`]).
    pub void_fraction: f64,
    /// Where the mode sits: the region whose share of `Σ p_i` exceeds its share of the
    /// particles by the largest factor (interior for a mode spread evenly).
    pub location: Region,
    /// The displacement of every particle (unit norm; real part for a complex mode).
    pub shape: Vec<Vec3>,
}

/// The spectrum's modes, most unstable first.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    /// Particles.
    pub n_particles: usize,
    /// `dN`.
    pub matrix_size: usize,
    /// True when the self-adjoint solver was used.
    pub self_adjoint: bool,
    /// The asymmetry `max|S − Sᵀ| / max|S|` of the mass-weighted matrix.
    pub asymmetry: f64,
    /// The `top` fastest-growing modes (largest `Re √(−ω²)`, then smallest `Re ω²`: for a
    /// self-adjoint scheme, the smallest ω²).
    pub modes: Vec<ModeInfo>,
    /// Every ω² (real parts), ascending.
    pub omega2: Vec<f64>,
}

/// Particles within link distance `depth` of j (j included).
pub(crate) fn within(links: &[Vec<Link>], j: usize, depth: usize) -> Vec<usize> {
    let mut seen = vec![j];
    let mut frontier = vec![j];
    for _ in 0..depth {
        let mut next = Vec::new();
        for &k in &frontier {
            for l in &links[k] {
                let i = l.j as usize;
                if !seen.contains(&i) {
                    seen.push(i);
                    next.push(i);
                }
            }
        }
        frontier = next;
    }
    seen
}

/// Column `(j, b)` of `A = −∂a/∂x`: the particles `i` within the scheme's reach of j and
/// `−∂a_i/∂x_j[b]` (its first `dim` components are rows `dim·i ..`).
pub type JacobianColumn = Vec<(usize, Vec3)>;

/// The columns of `A = −∂a/∂x` (order `dim · N`, column `dim·j + b`), each with only the
/// particles it reaches: what both the dense matrix and the sparse path
/// ([`super::sparse_modes`]) are built from.
pub fn jacobian_columns(
    inter: &Interaction,
    dim: usize,
    x: &[Vec3],
    m: &[f64],
    links: &[Vec<Link>],
) -> Result<Vec<JacobianColumn>, StabilityError> {
    let n = x.len();
    let depth = inter.reach();
    let base_cloud = Cloud { dim, x, m, links };
    let base_rho: Vec<f64> = match inter {
        Interaction::Continuum(c) => c.densities(&base_cloud)?,
        Interaction::Potential(_) | Interaction::TotalLagrangian(_) => Vec::new(),
    };
    (0..n * dim)
        .into_par_iter()
        .map(|col| {
            let (j, b) = (col / dim, col % dim);
            let continuum = match inter {
                Interaction::Continuum(c) => Some(&**c),
                Interaction::Potential(_) | Interaction::TotalLagrangian(_) => None,
            };
            let (xd, rho) = seeded(continuum, &base_rho, &base_cloud, j, b)?;
            let cloud = Cloud {
                dim,
                x: &xd,
                m,
                links,
            };
            let targets = within(links, j, depth);
            let a = inter.accelerations(&cloud, &rho, &targets)?;
            Ok(targets
                .into_iter()
                .zip(a)
                .map(|(i, ai)| (i, ai.map(|c| -c.eps)))
                .collect())
        })
        .collect()
}

/// The positions of `cloud` with `x_j[b]` seeded as `x + ε`, and the densities `base_rho`
/// with those of j and its neighbours summed again in the same dual arithmetic (what moving
/// `x_j` changes; none without a continuum): the state of column `(j, b)` of a Jacobian.
pub(crate) fn seeded(
    continuum: Option<&crate::scheme::forces::Continuum>,
    base_rho: &[f64],
    cloud: &Cloud<f64>,
    j: usize,
    b: usize,
) -> Result<(Vec<[Dual64; 3]>, Vec<Dual64>), crate::scheme::shape::ShapeError> {
    let mut xd: Vec<[Dual64; 3]> = cloud
        .x
        .iter()
        .map(|p| p.map(|c| Dual64::new(c, 0.0)))
        .collect();
    xd[j][b].eps = 1.0;
    let mut rho: Vec<Dual64> = base_rho.iter().map(|&r| Dual64::new(r, 0.0)).collect();
    if let Some(c) = continuum {
        let dual = Cloud {
            dim: cloud.dim,
            x: &xd,
            m: cloud.m,
            links: cloud.links,
        };
        for k in within(cloud.links, j, 1) {
            rho[k] = c.density_of(&dual, k)?;
        }
    }
    Ok((xd, rho))
}

/// `A = −∂a/∂x` of the configuration (order `dim · N`, row/column `dim·i + a`), dense.
pub fn dynamical_matrix(
    inter: &Interaction,
    dim: usize,
    x: &[Vec3],
    m: &[f64],
    links: &[Vec<Link>],
) -> Result<Mat<f64>, StabilityError> {
    let n = x.len();
    let columns = jacobian_columns(inter, dim, x, m, links)?;
    let mut out = Mat::<f64>::zeros(n * dim, n * dim);
    for (col, entries) in columns.iter().enumerate() {
        for (i, v) in entries {
            for a in 0..dim {
                out[(dim * i + a, col)] = v[a];
            }
        }
    }
    Ok(out)
}

/// The mass-weighted `S = M^{1/2} A M^{−1/2}` (entry (r, c) times `√(m_{r/dim} / m_{c/dim})`),
/// symmetric where the scheme is self-adjoint, and similar to `A` (the same ω²) always.
pub fn mass_weighted_matrix(a: &Mat<f64>, dim: usize, m: &[f64]) -> Mat<f64> {
    let w = |r: usize| m[r / dim].sqrt();
    Mat::<f64>::from_fn(a.nrows(), a.ncols(), |r, c| w(r) * a[(r, c)] / w(c))
}

/// The modes of `A` for particles of masses `m` in dimension `dim`, the `top` most unstable
/// first; `regions[i]` is where particle i sits ([`super::regions::regions`]).
pub fn modes(
    a: &Mat<f64>,
    dim: usize,
    m: &[f64],
    regions: &[Region],
    top: usize,
) -> Result<Modes, StabilityError> {
    let order = a.nrows();
    let n = order / dim;
    let mut s = mass_weighted_matrix(a, dim, m);
    let (mut asym, mut scale) = (0.0f64, 0.0f64);
    for r in 0..order {
        for c in 0..order {
            asym = asym.max((s[(r, c)] - s[(c, r)]).abs());
            scale = scale.max(s[(r, c)].abs());
        }
    }
    let asymmetry = if scale > 0.0 { asym / scale } else { 0.0 };
    let self_adjoint = asymmetry <= SYMMETRY_TOLERANCE;
    // (ω², ω² imaginary, displacement per particle): the mass-weighted eigenvector v gives
    // the displacement u = M^{−1/2} v.
    let mut all: Vec<(f64, f64, Option<f64>, Vec<Vec3>)> = Vec::with_capacity(order);
    let shape_of = |col: &dyn Fn(usize) -> f64| displacement(col, dim, m);
    let wanted = order.min(top.max(1));
    if self_adjoint {
        // (S + Sᵀ)/2 in place: no second n × n copy (1.2 GB at the dense limit).
        for c in 0..order {
            for r in c + 1..order {
                let v = 0.5 * (s[(r, c)] + s[(c, r)]);
                s[(r, c)] = v;
                s[(c, r)] = v;
            }
        }
        let sym = s;
        if wanted <= order / FEW_MODES {
            // Every ω² from faer's tridiagonal, and only the wanted eigenvectors (inverse
            // iteration, carried back through the reflectors).
            let (vals, u) =
                lowest_symmetric_eigenpairs(sym, wanted, faer::get_global_parallelism())?;
            for k in 0..wanted {
                all.push((vals[k], 0.0, None, shape_of(&|r| u[(r, k)])));
            }
            return Ok(finish(n, order, true, asymmetry, all, vals, regions));
        }
        let evd = sym.self_adjoint_eigen(Side::Lower)?;
        let (u, vals) = (evd.U(), evd.S());
        for k in 0..wanted {
            all.push((vals[k], 0.0, None, shape_of(&|r| u[(r, k)])));
        }
        let omega2: Vec<f64> = (0..order).map(|k| vals[k]).collect();
        return Ok(finish(n, order, true, asymmetry, all, omega2, regions));
    }
    // (the wanted ω², their eigenvectors, every ω²)
    let (chosen, vectors, vals) = if wanted <= order / FEW_MODES {
        // Every ω² from faer's general solver, and only the wanted eigenvectors (inverse
        // iteration on faer's Hessenberg form, carried back through its reflectors).
        let par = faer::get_global_parallelism();
        let vals: Vec<Complex64> = s.eigenvalues()?;
        let chosen: Vec<Complex64> = by_growth_rate(&vals)[..wanted]
            .iter()
            .map(|&k| vals[k])
            .collect();
        let vectors = Hessenberg::reduce(s, par)?.eigenvectors(&chosen, par)?;
        (chosen, vectors, vals)
    } else {
        let evd = s.eigen()?;
        let (u, vals) = (evd.U(), evd.S());
        let vals: Vec<Complex64> = (0..order).map(|k| vals[k]).collect();
        let idx = &by_growth_rate(&vals)[..wanted];
        let vectors = idx
            .iter()
            .map(|&k| {
                let mut v: Vec<Complex64> = (0..order).map(|r| u[(r, k)]).collect();
                canonical_phase(&mut v);
                v
            })
            .collect();
        (idx.iter().map(|&k| vals[k]).collect(), vectors, vals)
    };
    for (lambda, v) in chosen.iter().zip(&vectors) {
        all.push((lambda.re, lambda.im, None, shape_of(&|r| v[r].re)));
    }
    let mut omega2: Vec<f64> = vals.iter().map(|z| z.re).collect();
    omega2.sort_by(f64::total_cmp);
    Ok(finish(n, order, false, asymmetry, all, omega2, regions))
}

/// Indices of `vals` (ω²), fastest-growing first; among equal rates (every stable mode's is 0),
/// lowest Re ω², then lowest Im ω².
fn by_growth_rate(vals: &[Complex64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..vals.len()).collect();
    idx.sort_by(|&x, &y| {
        growth_rate(vals[y].re, vals[y].im)
            .total_cmp(&growth_rate(vals[x].re, vals[x].im))
            .then(vals[x].re.total_cmp(&vals[y].re))
            .then(vals[x].im.total_cmp(&vals[y].im))
    });
    idx
}

/// The growth rate `Re √(−ω²)` of `ω² = re + i·im` (principal root: never negative).
fn growth_rate(re: f64, im: f64) -> f64 {
    (-num_complex::Complex64::new(re, im)).sqrt().re.max(0.0)
}

/// The displacement `u = M^{−1/2} v` of every particle, scaled to unit norm, from the
/// mass-weighted eigenvector `v` (component `col(dim·i + c)`).
pub(crate) fn displacement(col: &dyn Fn(usize) -> f64, dim: usize, m: &[f64]) -> Vec<Vec3> {
    let mut u: Vec<Vec3> = m
        .iter()
        .enumerate()
        .map(|(i, mi)| {
            let w = mi.sqrt();
            std::array::from_fn(|c| if c < dim { col(dim * i + c) / w } else { 0.0 })
        })
        .collect();
    let norm = u.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 {
        for x in u.iter_mut().flatten() {
            *x /= norm;
        }
    }
    u
}

/// The report of the modes `all` (ω², its imaginary part, the growth rate where it is not
/// `Re √(−ω²)` (a first-order problem's `Re λ`), displacement), most unstable first,
/// with their participation and where they sit (`regions`, one per particle).
pub(crate) fn finish(
    n: usize,
    order: usize,
    self_adjoint: bool,
    asymmetry: f64,
    all: Vec<(f64, f64, Option<f64>, Vec<Vec3>)>,
    omega2: Vec<f64>,
    regions: &[Region],
) -> Modes {
    let mut members = [0usize; 3];
    for r in regions {
        members[r.index()] += 1;
    }
    let modes = all
        .into_iter()
        .map(|(re, im, rate, shape)| {
            let p: Vec<f64> = shape
                .iter()
                .map(|u| u.iter().map(|c| c * c).sum())
                .collect();
            let total: f64 = p.iter().sum();
            let sq: f64 = p.iter().map(|x| x * x).sum();
            // Folds from +0 (an empty f64 sum is −0).
            let mut on = [0.0f64; 3];
            for (x, r) in p.iter().zip(regions) {
                on[r.index()] += x;
            }
            let share = |r: Region| {
                if total > 0.0 {
                    on[r.index()] / total
                } else {
                    0.0
                }
            };
            // Share of the amplitude over share of the particles; the first of the largest.
            let concentration = |r: Region| {
                if members[r.index()] == 0 {
                    0.0
                } else {
                    share(r) * n as f64 / members[r.index()] as f64
                }
            };
            let location = Region::ALL.into_iter().fold(Region::Interior, |best, r| {
                if concentration(r) > concentration(best) {
                    r
                } else {
                    best
                }
            });
            ModeInfo {
                omega2: re,
                omega2_imag: im,
                growth_rate: rate.unwrap_or_else(|| growth_rate(re, im)),
                participation: if sq > 0.0 {
                    total * total / (n as f64 * sq)
                } else {
                    0.0
                },
                boundary_fraction: share(Region::Boundary),
                void_fraction: share(Region::Void),
                location,
                shape,
            }
        })
        .collect();
    Modes {
        n_particles: n,
        matrix_size: order,
        self_adjoint,
        asymmetry,
        modes,
        omega2,
    }
}
