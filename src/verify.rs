//! `sphstab verify --scipy` (feature `scipy`): every kind of eigen-solve and root finding the
//! toolkit does, recomputed by scipy/numpy ([`crate::oracle`]) on the same inputs.
//!
//! Discrepancies are relative to the largest eigenvalue modulus of each matrix (eigenvalues
//! are determined to about ε‖A‖ by backward-stable solvers, so a matrix's small eigenvalues
//! are compared at the matrix's scale). Tolerances: 1e-10 self-adjoint, 1e-8 general (LAPACK's
//! and faer's QR iterations converge to different round-off on non-normal matrices), 1e-9 for
//! polynomial roots (numpy's companion-matrix roots lose a few digits on clustered roots; the
//! toolkit's are exact isolations).

use faer::{Mat, Side};
use num_complex::Complex64;
use serde::Serialize;

use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::linalg::dense::lowest_symmetric_eigenpairs;
use crate::oracle::{self, OracleError};
use crate::poly::to_f64;
use crate::scheme::shape::ShapeScheme;
use crate::stability::configuration::{dynamical_matrix, mass_weighted_matrix};
use crate::stability::dispersion::{LatticeDispersion, Sym3};
use crate::stability::eigen::eigenvalues_faer;
use crate::stability::leapfrog::{amplification_matrix, stable_dt};
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::sparse_modes::sparse_modes;
use crate::studies::Check;

/// One family of comparisons against the oracle, with its largest discrepancy (JSON keys are a
/// contract of `sphstab verify --format json`). [`Comparison::row`] is its row of a
/// verification table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// What was compared.
    pub check: String,
    /// How many matrices (or polynomials).
    pub cases: usize,
    /// The largest discrepancy, relative as in the module docs.
    pub max_discrepancy: f64,
    /// The tolerance.
    pub tolerance: f64,
    /// `max_discrepancy <= tolerance`.
    pub pass: bool,
}

impl Comparison {
    /// The comparison as a verification row: the largest discrepancy at most the tolerance.
    pub fn row(&self) -> Check {
        Check::at_most(
            format!("{} ({} cases)", self.check, self.cases),
            self.max_discrepancy,
            self.tolerance,
        )
    }
}

fn check(name: &str, cases: usize, worst: f64, tol: f64) -> Comparison {
    Comparison {
        check: name.into(),
        cases,
        max_discrepancy: worst,
        tolerance: tol,
        pass: worst <= tol,
    }
}

/// Largest distance from each of `a` to its nearest in `b` (and back), over the scale.
fn spectrum_distance(a: &[Complex64], b: &[Complex64]) -> f64 {
    let scale = a.iter().chain(b).map(|z| z.norm()).fold(1e-300, f64::max);
    let one = |x: &[Complex64], y: &[Complex64]| {
        x.iter()
            .map(|z| {
                y.iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    one(a, b).max(one(b, a)) / scale
}

fn real(v: &[f64]) -> Vec<Complex64> {
    v.iter().map(|&x| Complex64::new(x, 0.0)).collect()
}

fn faer_general(m: &Mat<f64>) -> Vec<Complex64> {
    m.eigenvalues().unwrap_or_default()
}

/// The leading `dim × dim` block of a [`Sym3`] as a faer matrix.
fn mat_of(d: &Sym3, dim: usize) -> Mat<f64> {
    Mat::from_fn(dim, dim, |i, j| d[i][j])
}

/// The lattice dynamical matrices the maps solve: three kernels, three lattices, two stresses,
/// three wavevectors each, with their dimension.
fn dynamical(self_adjoint: &mut Vec<(Sym3, usize)>) {
    let cases: [(LatticeName, f64, [Vec3; 3]); 3] = [
        (
            LatticeName::Square,
            0.9,
            [[0.7, 0.3, 0.0], [3.1, 0.0, 0.0], [2.0, 2.5, 0.0]],
        ),
        (
            LatticeName::Hexagonal,
            1.1,
            [[0.5, 1.5, 0.0], [2.2, -0.4, 0.0], [1.0, 1.0, 0.0]],
        ),
        (
            LatticeName::Bcc,
            1.0,
            [[0.4, 1.1, -0.6], [3.0, 0.1, 0.2], [1.5, 1.5, 1.5]],
        ),
    ];
    for (lat, q, ks) in cases {
        let lattice = Lattice::new(lat);
        for name in [
            KernelName::CubicSpline,
            KernelName::WendlandC2,
            KernelName::QuinticSpline,
        ] {
            let k = Kernel::new(name, lattice.dim()).expect("1..=3");
            let disp = LatticeDispersion::new(&k, &lattice, q).expect("valid spacing");
            for kv in &ks {
                for s in [-0.3, 0.4] {
                    let d = disp.modal(kv).at_stress(s);
                    self_adjoint.push((d, lattice.dim()));
                }
            }
        }
    }
}

/// Runs every check.
pub fn verify() -> Result<Vec<Comparison>, OracleError> {
    let mut out = Vec::new();
    // 1. Closed-form lattice D(k): faer's self-adjoint solver (the toolkit's) against eigvalsh.
    let mut sym = Vec::new();
    dynamical(&mut sym);
    let mut worst = 0.0f64;
    for (d, dim) in &sym {
        let m = mat_of(d, *dim);
        let ours = eigenvalues_faer(d, *dim).map_err(|e| OracleError::Call(e.to_string()))?;
        worst = worst.max(spectrum_distance(
            &real(&ours),
            &real(&oracle::eigvalsh(&m)?),
        ));
    }
    out.push(check("lattice D(k), self-adjoint", sym.len(), worst, 1e-10));
    // 2. Linearised D(k) of the non-conservative schemes (square lattice): general.
    let lattice = Lattice::new(LatticeName::Square);
    let k2 = Kernel::new(KernelName::CubicSpline, 2).expect("2D");
    let mut worst = 0.0f64;
    let mut n = 0;
    for scheme in [
        ShapeScheme::Corrected,
        ShapeScheme::Mls,
        ShapeScheme::SymmetrisedMls,
    ] {
        for (q, s) in [(0.8, 0.3), (1.2, -0.2)] {
            let choice = SchemeChoice {
                scheme,
                ..SchemeChoice::default()
            };
            let lin = LinearisedDispersion::continuum(&k2, &lattice, q, s, choice)
                .map_err(|e| OracleError::Call(e.to_string()))?;
            for kv in [[0.9, 0.4, 0.0], [2.5, 1.0, 0.0]] {
                let d = lin.matrix(&kv);
                let m = Mat::from_fn(2, 2, |i, j| d[i][j].re);
                worst = worst.max(spectrum_distance(&faer_general(&m), &oracle::eigvals(&m)?));
                n += 1;
            }
        }
    }
    out.push(check(
        "linearised D(k) of corrected/MLS schemes, general",
        n,
        worst,
        1e-8,
    ));
    // 3. Leapfrog amplification matrices, up to 0.999 of the stability limit (nearly
    //    defective: the eigenvalue pair closes on −1) and past it.
    let mut worst = 0.0f64;
    let mut n = 0;
    for (d, _) in sym.iter().filter(|(_, dim)| *dim == 2) {
        let w2max = oracle::eigvalsh(&mat_of(d, 2))?
            .into_iter()
            .fold(0.0, f64::max);
        let Some(limit) = stable_dt(w2max) else {
            continue;
        };
        for frac in [0.1, 0.5, 0.9, 0.999, 1.05] {
            let a = amplification_matrix(d, 2, frac * limit);
            worst = worst.max(spectrum_distance(&faer_general(&a), &oracle::eigvals(&a)?));
            n += 1;
        }
    }
    out.push(check(
        "leapfrog amplification (to 0.999 of the limit), general",
        n,
        worst,
        1e-8,
    ));
    // 4. Finite-configuration matrices: a jittered periodic block, SPH (mass-weighted,
    //    symmetric) and corrected SPH (general).
    let [
        sym_worst,
        gen_worst,
        toolkit_worst,
        shape_worst,
        sparse_worst,
    ] = configuration_checks()?;
    out.push(check(
        "finite configuration, SPH, self-adjoint",
        1,
        sym_worst,
        1e-10,
    ));
    out.push(check(
        "finite configuration, corrected SPH, general",
        1,
        gen_worst,
        1e-8,
    ));
    // 5. The few-modes path's eigenvalues (`linalg::dense`: faer's tridiagonalisation and
    //    tridiagonal QR) on random symmetric matrices around faer's block sizes, a graded one,
    //    and the configuration matrix of family 4.
    let mut worst = toolkit_worst;
    let mut state = 41u64;
    let orders = [1usize, 2, 31, 32, 33, 65, 200, 400];
    for (i, &n) in orders.iter().enumerate() {
        let m = Mat::<f64>::from_fn(n, n, |_, _| crate::random::uniform(&mut state));
        // The last matrix is graded: rows and columns scaled over eight decades.
        let g = |r: usize| {
            if i + 1 == orders.len() {
                10f64.powf(-8.0 * r as f64 / n as f64)
            } else {
                1.0
            }
        };
        let a = Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]) * g(r) * g(c));
        let (ours, _) = lowest_symmetric_eigenpairs(a.clone(), 0, faer::Par::Seq)
            .map_err(|_| OracleError::Call("the tridiagonal path did not converge".into()))?;
        worst = worst.max(spectrum_distance(
            &real(&ours),
            &real(&oracle::eigvalsh(&a)?),
        ));
    }
    out.push(check(
        "dense symmetric, tridiagonal path of modes, self-adjoint",
        orders.len() + 1,
        worst,
        1e-10,
    ));
    // 6. The few-modes path (`linalg::inverse_iteration`): the eigenvectors of the lowest
    //    eigenvalues against scipy's eigh, on the configuration matrix of family 4 and random
    //    symmetric matrices around the panel width.
    let mut worst = shape_worst;
    for n in [3usize, 32, 33, 65, 200] {
        let m = Mat::<f64>::from_fn(n, n, |_, _| crate::random::uniform(&mut state));
        let a = Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]));
        worst = worst.max(mode_shape_distance(&a, n.min(MODE_SHAPES))?);
    }
    out.push(check(
        "lowest eigenvectors, inverse iteration vs eigh, self-adjoint",
        6,
        worst,
        1e-10,
    ));
    // 7. The sparse path (`stability::sparse_modes`): the lowest ω² of the configuration of
    //    family 4 and of a free body against eigvalsh on the dense mass-weighted matrix.
    out.push(check(
        "lowest ω², sparse path vs eigvalsh, self-adjoint",
        2,
        sparse_worst.max(free_body_sparse_check()?),
        1e-10,
    ));
    // 8. Kernel polynomials: the exact real roots of every piece of W'' against numpy.roots.
    let mut worst = 0.0f64;
    let mut n = 0;
    for name in KernelName::ALL
        .into_iter()
        .filter(|k| *k != KernelName::Gaussian)
    {
        let k = Kernel::new(name, 1).expect("1D");
        for piece in k.exact(2).pieces() {
            let coeffs: Vec<f64> = piece.poly.coeffs().iter().rev().map(to_f64).collect();
            if coeffs.len() < 2 {
                continue;
            }
            let (lo, hi) = (to_f64(piece.lo), to_f64(piece.hi));
            let ours: Vec<f64> = k
                .exact(2)
                .roots()
                .iter()
                .map(|r| r.value())
                .filter(|&r| r > lo && r < hi)
                .collect();
            let theirs: Vec<f64> = oracle::roots(&coeffs)?
                .into_iter()
                .filter(|z| z.im.abs() < 1e-7 && z.re > lo + 1e-9 && z.re < hi - 1e-9)
                .map(|z| z.re)
                .collect();
            for r in &ours {
                let d = theirs
                    .iter()
                    .map(|t| (t - r).abs())
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d / r.abs().max(1.0));
                n += 1;
            }
        }
    }
    out.push(check(
        "kernel W'' roots (exact isolation) vs numpy.roots",
        n,
        worst,
        1e-9,
    ));
    Ok(out)
}

/// Eigenvectors compared per matrix in [`mode_shape_distance`].
const MODE_SHAPES: usize = 8;

/// The toolkit's eigenvectors of the `count` lowest eigenvalues of the symmetric `a` against
/// scipy's: the largest `‖x − ±y‖₂ · gap / ‖A‖` over the modes separated from the rest of the
/// spectrum by `gap > 10⁻⁸ ‖A‖` (`‖x − ±y‖₂ = 2 sin(θ/2)`, θ the angle between them). By the
/// Davis–Kahan theorem `sin θ ≤ ‖r‖₂ / gap` for a residual `r`, so a backward-stable pair
/// keeps this measure at the relative residuals, a few `n ε`, whatever the gap.
fn mode_shape_distance(a: &Mat<f64>, count: usize) -> Result<f64, OracleError> {
    let (values, u) = lowest_symmetric_eigenpairs(a.clone(), count, faer::Par::Seq)
        .map_err(|_| OracleError::Call("inverse iteration did not converge".into()))?;
    let ours: Vec<Vec<f64>> = (0..count)
        .map(|k| (0..a.nrows()).map(|r| u[(r, k)]).collect())
        .collect();
    let (_, theirs) = oracle::eigh_lowest(a, count)?;
    let norm = values.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
    let mut worst = 0.0f64;
    for (k, (x, y)) in ours.iter().zip(&theirs).enumerate() {
        let gap = values
            .iter()
            .enumerate()
            .filter(|&(m, _)| m != k)
            .map(|(_, v)| (v - values[k]).abs())
            .fold(f64::INFINITY, f64::min);
        if gap <= 1e-8 * norm {
            continue;
        }
        let sign = x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>().signum();
        let distance = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - sign * q).powi(2))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(distance * gap.min(norm) / norm);
    }
    Ok(worst)
}

/// Modes the sparse path is checked on, per configuration.
const SPARSE_MODES: usize = 8;

/// The sparse path's `SPARSE_MODES` lowest ω² against the lowest of scipy's `eigvalsh` of the
/// dense symmetrised mass-weighted matrix `sym`, relative to the largest |eigenvalue|.
fn sparse_distance(
    inter: &crate::scheme::forces::Interaction,
    x: &[crate::lattice::Vec3],
    m: &[f64],
    links: &[Vec<crate::scheme::forces::Link>],
    sym: &Mat<f64>,
) -> Result<f64, OracleError> {
    let regions = crate::stability::regions::regions(x, links);
    let cloud = crate::scheme::forces::Cloud {
        dim: 2,
        x,
        m,
        links,
    };
    let (sparse, _) = sparse_modes(inter, cloud, &regions, SPARSE_MODES, &|_, _| {})
        .map_err(|e| OracleError::Call(e.to_string()))?;
    let mut theirs = oracle::eigvalsh(sym)?;
    theirs.sort_by(f64::total_cmp);
    let scale = theirs.iter().fold(1e-300_f64, |a, b| a.max(b.abs()));
    Ok(sparse
        .omega2
        .iter()
        .zip(&theirs)
        .fold(0.0f64, |w, (a, b)| w.max((a - b).abs()))
        / scale)
}

/// `(S + Sᵀ)/2`.
fn symmetrised(s: &Mat<f64>) -> Mat<f64> {
    Mat::<f64>::from_fn(s.nrows(), s.ncols(), |r, c| 0.5 * (s[(r, c)] + s[(c, r)]))
}

/// [`sparse_distance`] on a free 12 × 9 body in tension (cubic spline, h = 1.3 Δx).
fn free_body_sparse_check() -> Result<f64, OracleError> {
    use crate::scene::Scene;
    use crate::solver::simulation::links_of;
    let text = "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\n\
                h_over_dx = 1.3\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\n\
                hi = [12.0, 9.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n\
                [time]\ndt = 0.02\nend = 1.0\n";
    let call = |e: &dyn std::fmt::Display| OracleError::Call(e.to_string());
    let scene = Scene::parse(text, "free.toml").map_err(|e| call(&e))?;
    let sim = scene.start().map_err(|e| call(&e))?.sim;
    let p = &sim.particles;
    let links = links_of(p, &sim.neighbours());
    let inter = sim.model.interaction();
    let a = dynamical_matrix(&inter, 2, &p.x, &p.m, &links).map_err(|e| call(&e))?;
    let sym = symmetrised(&mass_weighted_matrix(&a, 2, &p.m));
    sparse_distance(&inter, &p.x, &p.m, &links, &sym)
}

/// Worst discrepancies on the configuration matrix: faer self-adjoint, faer general (corrected
/// SPH), the few-modes path's eigenvalues (self-adjoint), its lowest eigenvectors, and the
/// sparse path's lowest ω².
fn configuration_checks() -> Result<[f64; 5], OracleError> {
    use crate::solver::lattice_block::periodic_block;
    use crate::solver::neighbours::NeighbourList;
    use crate::solver::simulation::links_of;
    let kernel = Kernel::new(KernelName::CubicSpline, 2).expect("2D");
    let mut block = periodic_block(LatticeName::Square, [6, 6, 1], 0.9);
    let mut state = 3u64;
    for x in &mut block.particles.x {
        for c in x.iter_mut().take(2) {
            *c += 0.1 * 0.9 * crate::random::uniform(&mut state);
        }
        block.domain.wrap(x);
    }
    let nl = NeighbourList::build_for(&block.particles, &block.domain, &kernel, 1.0);
    let links = links_of(&block.particles, &nl);
    let p = &block.particles;
    let mut worsts = [0.0f64; 5];
    for (slot, scheme) in [ShapeScheme::Sph, ShapeScheme::Corrected]
        .into_iter()
        .enumerate()
    {
        let eos = crate::scheme::LinearEos {
            c: 1.0,
            rho0: 1.0,
            sigma0: 0.2,
        };
        let model = crate::solver::model::Model {
            scheme,
            ..crate::solver::model::Model::fluid(
                kernel.clone(),
                1.0,
                eos,
                crate::scheme::DensityForm::Summation,
            )
        };
        let a = dynamical_matrix(&model.interaction(), 2, &p.x, &p.m, &links)
            .map_err(|e| OracleError::Call(e.to_string()))?;
        let s = mass_weighted_matrix(&a, 2, &p.m);
        worsts[slot] = if slot == 0 {
            let sym = symmetrised(&s);
            let ours = sym
                .self_adjoint_eigenvalues(Side::Lower)
                .map_err(|_| OracleError::Call("faer did not converge".into()))?;
            let theirs = real(&oracle::eigvalsh(&sym)?);
            let (few, _) = lowest_symmetric_eigenpairs(sym.clone(), 0, faer::Par::Seq)
                .map_err(|_| OracleError::Call("the tridiagonal path did not converge".into()))?;
            worsts[2] = spectrum_distance(&real(&few), &theirs);
            worsts[3] = mode_shape_distance(&sym, MODE_SHAPES)?;
            worsts[4] = sparse_distance(&model.interaction(), &p.x, &p.m, &links, &sym)?;
            spectrum_distance(&real(&ours), &theirs)
        } else {
            let theirs = oracle::eigvals(&s)?;
            spectrum_distance(&faer_general(&s), &theirs)
        };
    }
    Ok(worsts)
}
