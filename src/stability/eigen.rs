//! Eigen-solves of the dynamical matrix: faer's self-adjoint solver, and closed-form fast paths
//! for d ≤ 3 (checked against faer in the tests), plus the classification of branches.

use faer::{Mat, Side};

use super::dispersion::{Modal, StabilityError, Sym3};
use crate::lattice::{Vec3, dot, norm};

/// Eigenvalues of the leading `dim × dim` block of a symmetric matrix, ascending, by faer.
pub fn eigenvalues_faer(a: &Sym3, dim: usize) -> Result<Vec<f64>, StabilityError> {
    let m = Mat::<f64>::from_fn(dim, dim, |i, j| a[i][j]);
    Ok(m.self_adjoint_eigenvalues(Side::Lower)?)
}

/// Eigenvalues of the leading `dim × dim` block, ascending, by fixed-size fast paths.
///
/// 2 × 2: [`eigenvalues_2x2`], closed form and free of cancellation. 3 × 3: nalgebra's
/// fixed-size symmetric solver (tridiagonalisation and implicit QR, backward stable: every
/// eigenvalue within a few ulps of ‖A‖, which matters for the rank-one D(k) at zero stress whose
/// two transverse zeros a closed-form cubic would resolve only to √ε‖A‖).
pub fn eigenvalues_small(a: &Sym3, dim: usize) -> [f64; 3] {
    match dim {
        1 => [a[0][0], f64::NAN, f64::NAN],
        2 => {
            let (small, big) = eigenvalues_2x2(a[0][0], a[0][1], a[1][1]);
            [small, big, f64::NAN]
        }
        _ => {
            // A diagonal D(k) (wavevectors along the cubic axes) is returned exactly.
            let mut v = if a[0][1] == 0.0 && a[0][2] == 0.0 && a[1][2] == 0.0 {
                [a[0][0], a[1][1], a[2][2]]
            } else {
                let e = nalgebra::Matrix3::from_fn(|i, j| a[i][j]).symmetric_eigenvalues();
                [e[0], e[1], e[2]]
            };
            v.sort_by(f64::total_cmp);
            v
        }
    }
}

/// Eigenvalues `(small, big)` of the symmetric `[[a, b], [b, c]]`: the root of larger
/// magnitude from `(a+c)/2 ± √(((a−c)/2)² + b²)`, which has no cancellation, and the other as
/// `det / that root`. (`√(x² + y²)` rather than `hypot`: entries of D(k) are bounded by
/// ~10⁶ c²/h² for any admissible spacing, far from overflow, and the map's inner loop
/// vectorises.)
#[inline]
pub fn eigenvalues_2x2(a: f64, b: f64, c: f64) -> (f64, f64) {
    let mean = 0.5 * (a + c);
    let half = 0.5 * (a - c);
    let rad = (half * half + b * b).sqrt();
    let det = a * c - b * b;
    if mean >= 0.0 {
        let big = mean + rad;
        (if big == 0.0 { 0.0 } else { det / big }, big)
    } else {
        let small = mean - rad;
        (small, det / small)
    }
}

/// The unit eigenvector of `[[a, b], [b, c]]` for its eigenvalue `l` (`small`: the smaller
/// one): `(b, l − a)` and `(l − c, b)` both solve `(A − l)e = 0`; the longer is taken, and a
/// diagonal matrix gives the coordinate axis of that eigenvalue.
pub fn eigenvector_2x2(a: f64, b: f64, c: f64, l: f64, small: bool) -> [f64; 2] {
    let (u, v) = ([b, l - a], [l - c, b]);
    let (nu, nv) = (u[0].hypot(u[1]), v[0].hypot(v[1]));
    match (nu.max(nv) > 0.0, nu >= nv) {
        (false, _) if small == (a <= c) => [1.0, 0.0],
        (false, _) => [0.0, 1.0],
        (true, true) => [u[0] / nu, u[1] / nu],
        (true, false) => [v[0] / nv, v[1] / nv],
    }
}

/// The smaller eigenvalue of `[[a, b], [b, c]]` ([`eigenvalues_2x2`]).
#[inline]
pub fn min_eigenvalue_2x2(a: f64, b: f64, c: f64) -> f64 {
    eigenvalues_2x2(a, b, c).0
}

/// Which branches of `D(k)` to keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Branch {
    /// Every branch.
    All,
    /// The branch whose polarisation is most nearly along k (pairing, sound).
    Longitudinal,
    /// The other branches (shear-like; zone-boundary instabilities of perfect lattices).
    Transverse,
}

/// The smallest eigenvalue of `D` among the branches kept; `None` if no branch is kept (the
/// transverse branch of a chain). The longitudinal branch is the eigenvector with the largest
/// `|e·k̂|`.
pub fn min_eigenvalue(d: &Sym3, dim: usize, k: &Vec3, branch: Branch) -> Option<f64> {
    if branch == Branch::All || dim == 1 {
        return match (branch, dim) {
            (Branch::Transverse, 1) => None,
            _ => Some(eigenvalues_small(d, dim)[0]),
        };
    }
    let kn = norm(k);
    let along = |e: &[f64]| {
        let v: Vec3 = std::array::from_fn(|i| e.get(i).copied().unwrap_or(0.0));
        if kn > 0.0 {
            (dot(&v, k) / kn).abs()
        } else {
            0.0
        }
    };
    // (eigenvalue, |e·k̂|) per branch, from nalgebra's fixed-size symmetric solver.
    let branches: Vec<(f64, f64)> = if dim == 2 {
        // Closed form: (b, λ − a) and (λ − c, b) both solve (D − λ)e = 0; take the longer.
        let (a, b, c) = (d[0][0], d[0][1], d[1][1]);
        let (small, big) = eigenvalues_2x2(a, b, c);
        [(small, true), (big, false)]
            .into_iter()
            .map(|(l, is_small)| (l, along(&eigenvector_2x2(a, b, c, l, is_small))))
            .collect()
    } else {
        let e = nalgebra::Matrix3::from_fn(|i, j| d[i][j]).symmetric_eigen();
        (0..3)
            .map(|c| (e.eigenvalues[c], along(e.eigenvectors.column(c).as_slice())))
            .collect()
    };
    let longitudinal = (0..dim).max_by(|&a, &b| branches[a].1.total_cmp(&branches[b].1))?;
    (0..dim)
        .filter(|&c| (c == longitudinal) == (branch == Branch::Longitudinal))
        .map(|c| branches[c].0)
        .min_by(f64::total_cmp)
}

/// `D(k)` eigenvalues ascending, by faer, for a modal decomposition at stress `s`.
pub fn omega2(modal: &Modal, s: f64) -> Result<Vec<f64>, StabilityError> {
    eigenvalues_faer(&modal.at_stress(s), modal.dim)
}

/// The semi-discrete growth rate `γ = √max(0, −ω²_min)` from the smallest eigenvalue.
pub fn growth_rate(omega2_min: f64) -> f64 {
    (-omega2_min).max(0.0).sqrt()
}
