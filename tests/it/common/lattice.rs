//! The tests' own description of docs/conventions.md's lattices, independent of `sphstab::lattice`,
//! and small helpers on 3 × 3 blocks (shared by tests/it/stability/ and tests/it/invariants/).

use std::f64::consts::TAU;

use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::stability::dispersion::{LatticeDispersion, Sym3};

pub fn kernel(name: KernelName, dim: usize) -> Kernel {
    Kernel::new(name, dim).expect("valid kernel and dimension")
}

pub fn dispersion(kern: &Kernel, lattice: LatticeName, q: f64) -> LatticeDispersion {
    LatticeDispersion::new(kern, &Lattice::new(lattice), q).expect("valid spacing")
}

pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn norm(a: &Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// Largest entry magnitude of the leading `d × d` block.
pub fn max_abs(a: &Sym3, d: usize) -> f64 {
    (0..d)
        .flat_map(|i| (0..d).map(move |j| a[i][j].abs()))
        .fold(0.0, f64::max)
}

/// Largest entry difference of the leading `d × d` blocks.
pub fn max_diff(a: &Sym3, b: &Sym3, d: usize) -> f64 {
    (0..d)
        .flat_map(|i| (0..d).map(move |j| (i, j)))
        .fold(0.0, |m, (i, j)| m.max((a[i][j] - b[i][j]).abs()))
}

/// Frobenius norm of the leading `d × d` block.
pub fn frobenius(a: &Sym3, d: usize) -> f64 {
    (0..d)
        .flat_map(|i| (0..d).map(move |j| a[i][j] * a[i][j]))
        .sum::<f64>()
        .sqrt()
}

/// Eigenvalues of the symmetric part of the leading `d × d` block, ascending, by nalgebra
/// (independent of the crate's solvers).
pub fn nalgebra_eigenvalues(a: &Sym3, d: usize) -> Vec<f64> {
    let m = nalgebra::DMatrix::from_fn(d, d, |i, j| 0.5 * (a[i][j] + a[j][i]));
    let mut e: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

/// docs/conventions.md's primitive vectors, rescaled here to unit volume per particle (|det| = 1).
pub fn primitive(l: LatticeName) -> Vec<Vec3> {
    let r3 = 3f64.sqrt();
    let raw: Vec<Vec3> = match l {
        LatticeName::Chain => vec![[1.0, 0.0, 0.0]],
        LatticeName::Square => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        LatticeName::Hexagonal => vec![[1.0, 0.0, 0.0], [0.5, r3 / 2.0, 0.0]],
        LatticeName::Sc => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        LatticeName::Bcc => vec![[-0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.5, 0.5, -0.5]],
        LatticeName::Fcc => vec![[0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]],
    };
    let d = raw.len();
    let m = nalgebra::DMatrix::from_fn(d, d, |i, j| raw[i][j]);
    let scale = m.determinant().abs().powf(-1.0 / d as f64);
    raw.iter().map(|v| v.map(|x| x * scale)).collect()
}

/// Reciprocal vectors `b_j` with `a_i · b_j = 2π δ_ij`: the columns of `2π A⁻¹` for the matrix
/// `A` whose rows are the primitive vectors.
pub fn reciprocal(a: &[Vec3]) -> Vec<Vec3> {
    let d = a.len();
    let m = nalgebra::DMatrix::from_fn(d, d, |i, j| a[i][j]);
    let inv = m.try_inverse().expect("primitive vectors are independent");
    (0..d)
        .map(|j| std::array::from_fn(|c| if c < d { TAU * inv[(c, j)] } else { 0.0 }))
        .collect()
}

/// Every lattice vector `R ≠ 0` (both of each ±R) with `|R| < radius`, units of Δx, by trying
/// every integer vector with `|n_i| ≤ |b_i| radius / 2π` (the bound `|n_i| = |b_i·R|/2π`).
pub fn shell(l: LatticeName, radius: f64) -> Vec<Vec3> {
    let a = primitive(l);
    let b = reciprocal(&a);
    let bound: Vec<i64> = b
        .iter()
        .map(|bi| (norm(bi) * radius / TAU).ceil() as i64)
        .collect();
    let range = |i: usize| {
        let m = bound.get(i).copied().unwrap_or(0);
        -m..=m
    };
    let mut out = Vec::new();
    for n0 in range(0) {
        for n1 in range(1) {
            for n2 in range(2) {
                let n = [n0, n1, n2];
                if n == [0, 0, 0] {
                    continue;
                }
                let mut r = [0.0; 3];
                for (ni, ai) in n.iter().zip(&a) {
                    for c in 0..3 {
                        r[c] += *ni as f64 * ai[c];
                    }
                }
                if norm(&r) < radius {
                    out.push(r);
                }
            }
        }
    }
    out
}

/// The 48 orthogonal matrices of the cubic point group O_h: every signed permutation matrix
/// (the point group of sc, bcc and fcc).
pub fn cubic_point_group() -> Vec<Sym3> {
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = Vec::new();
    for p in perms {
        for signs in 0..8 {
            let mut m = [[0.0; 3]; 3];
            for i in 0..3 {
                m[i][p[i]] = if signs >> i & 1 == 1 { -1.0 } else { 1.0 };
            }
            out.push(m);
        }
    }
    out
}
