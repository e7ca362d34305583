//! Uniform particle lattices and their neighbour shells (docs/conventions.md, "Lattices").
//!
//! Primitive vectors, rescaled so that every lattice has unit volume per particle (so that
//! `Δx = (volume per particle)^(1/d)` is the length unit of a lattice in units of Δx):
//! - chain: (1); square: (1,0), (0,1); hexagonal: (1,0), (1/2, √3/2), scaled by (2/√3)^(1/2);
//! - sc: the unit vectors; bcc: ½(−1,1,1), ½(1,−1,1), ½(1,1,−1), scaled by 2^(1/3);
//!   fcc: ½(0,1,1), ½(1,0,1), ½(1,1,0), scaled by 4^(1/3) (cubic axes along x, y, z).
//!
//! Reciprocal vectors `b_i` satisfy `a_i · b_j = 2π δ_ij`.

use std::fmt;
use std::str::FromStr;

/// A 3-vector; lattices of lower dimension leave the trailing components zero.
pub type Vec3 = [f64; 3];

/// The lattices of docs/conventions.md, by their CLI names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LatticeName {
    /// 1D chain.
    Chain,
    /// 2D square.
    Square,
    /// 2D hexagonal (triangular).
    Hexagonal,
    /// 3D simple cubic.
    Sc,
    /// 3D body-centred cubic.
    Bcc,
    /// 3D face-centred cubic.
    Fcc,
}

impl LatticeName {
    /// Every lattice.
    pub const ALL: [LatticeName; 6] = [
        LatticeName::Chain,
        LatticeName::Square,
        LatticeName::Hexagonal,
        LatticeName::Sc,
        LatticeName::Bcc,
        LatticeName::Fcc,
    ];

    /// The CLI name.
    pub fn as_str(self) -> &'static str {
        match self {
            LatticeName::Chain => "chain",
            LatticeName::Square => "square",
            LatticeName::Hexagonal => "hexagonal",
            LatticeName::Sc => "sc",
            LatticeName::Bcc => "bcc",
            LatticeName::Fcc => "fcc",
        }
    }

    /// The dimension.
    pub fn dim(self) -> usize {
        match self {
            LatticeName::Chain => 1,
            LatticeName::Square | LatticeName::Hexagonal => 2,
            _ => 3,
        }
    }
}

impl fmt::Display for LatticeName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An unknown lattice name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown lattice '{name}' (valid: chain, square, hexagonal, sc, bcc, fcc)")]
pub struct UnknownLattice {
    /// The name given.
    pub name: String,
}

impl FromStr for LatticeName {
    type Err = UnknownLattice;
    fn from_str(s: &str) -> Result<Self, UnknownLattice> {
        LatticeName::ALL
            .into_iter()
            .find(|l| l.as_str() == s)
            .ok_or_else(|| UnknownLattice {
                name: s.to_string(),
            })
    }
}

/// A lattice with unit volume per particle: primitive and reciprocal vectors.
#[derive(Clone, Debug)]
pub struct Lattice {
    name: LatticeName,
    primitive: Vec<Vec3>,
    reciprocal: Vec<Vec3>,
}

fn scaled(v: &[Vec3], s: f64) -> Vec<Vec3> {
    v.iter().map(|a| a.map(|x| x * s)).collect()
}

impl Lattice {
    /// The lattice `name`.
    pub fn new(name: LatticeName) -> Self {
        let h = 0.5;
        let primitive = match name {
            LatticeName::Chain => vec![[1.0, 0.0, 0.0]],
            LatticeName::Square => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            LatticeName::Hexagonal => scaled(
                &[[1.0, 0.0, 0.0], [0.5, 3f64.sqrt() / 2.0, 0.0]],
                (2.0 / 3f64.sqrt()).sqrt(),
            ),
            LatticeName::Sc => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            LatticeName::Bcc => scaled(&[[-h, h, h], [h, -h, h], [h, h, -h]], 2f64.cbrt()),
            LatticeName::Fcc => scaled(&[[0.0, h, h], [h, 0.0, h], [h, h, 0.0]], 4f64.cbrt()),
        };
        let reciprocal = reciprocal(&primitive);
        Lattice {
            name,
            primitive,
            reciprocal,
        }
    }

    /// The lattice's name.
    pub fn name(&self) -> LatticeName {
        self.name
    }

    /// The dimension.
    pub fn dim(&self) -> usize {
        self.primitive.len()
    }

    /// Primitive vectors (units of Δx).
    pub fn primitive(&self) -> &[Vec3] {
        &self.primitive
    }

    /// Reciprocal vectors `b_i` with `a_i · b_j = 2π δ_ij` (units of 1/Δx).
    pub fn reciprocal(&self) -> &[Vec3] {
        &self.reciprocal
    }

    /// Every lattice vector `R ≠ 0` with `|R| < radius` (units of Δx), one of each pair `±R`
    /// (the one whose first non-zero integer coordinate is positive), in a deterministic order.
    pub fn half_shell(&self, radius: f64) -> Vec<Vec3> {
        self.half_shell_indexed(radius)
            .into_iter()
            .map(|p| p.r)
            .collect()
    }

    /// [`Self::half_shell`] with the integer coordinates `n` of each `R = Σ nᵢ aᵢ`.
    pub fn half_shell_indexed(&self, radius: f64) -> Vec<ShellPoint> {
        let d = self.dim();
        // |n_i| = |b_i · R| / 2π ≤ |b_i| |R| / 2π bounds the integer coordinates.
        let bound: Vec<i64> = self
            .reciprocal
            .iter()
            .map(|b| (norm(b) * radius / std::f64::consts::TAU).ceil() as i64)
            .collect();
        let mut out = Vec::new();
        let mut n = vec![0i64; d];
        visit(&bound, 0, &mut n, &mut |n| {
            if n.iter().find(|&&x| x != 0).is_none_or(|&x| x < 0) {
                return;
            }
            let mut r = [0.0; 3];
            let mut idx = [0i32; 3];
            for (i, (ni, a)) in n.iter().zip(&self.primitive).enumerate() {
                idx[i] = *ni as i32;
                for c in 0..3 {
                    r[c] += *ni as f64 * a[c];
                }
            }
            if norm(&r) < radius {
                out.push(ShellPoint { n: idx, r });
            }
        });
        out
    }
}

/// A lattice vector with its integer coordinates in the primitive basis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellPoint {
    /// Integer coordinates (trailing zeros below dimension 3).
    pub n: [i32; 3],
    /// The vector (units of Δx).
    pub r: Vec3,
}

/// Visits every integer vector with `|n_i| ≤ bound_i`.
fn visit(bound: &[i64], i: usize, n: &mut Vec<i64>, f: &mut impl FnMut(&[i64])) {
    if i == bound.len() {
        f(n);
        return;
    }
    for x in -bound[i]..=bound[i] {
        n[i] = x;
        visit(bound, i + 1, n, f);
    }
}

/// Euclidean norm.
pub fn norm(v: &Vec3) -> f64 {
    dot(v, v).sqrt()
}

/// Dot product.
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Reciprocal vectors of 1, 2 or 3 primitive vectors in their own span.
fn reciprocal(a: &[Vec3]) -> Vec<Vec3> {
    let tau = std::f64::consts::TAU;
    match a.len() {
        1 => vec![[tau / a[0][0], 0.0, 0.0]],
        2 => {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            vec![
                [tau * a[1][1] / det, -tau * a[1][0] / det, 0.0],
                [-tau * a[0][1] / det, tau * a[0][0] / det, 0.0],
            ]
        }
        _ => {
            let cross = |u: &Vec3, v: &Vec3| {
                [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ]
            };
            let vol = dot(&a[0], &cross(&a[1], &a[2]));
            [(1, 2), (2, 0), (0, 1)]
                .iter()
                .map(|&(i, j)| cross(&a[i], &a[j]).map(|x| tau * x / vol))
                .collect()
        }
    }
}
