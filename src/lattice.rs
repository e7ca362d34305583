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

/// A 3 × 3 matrix, row-major, stored full: a stress or velocity-gradient tensor, a dynamical
/// matrix D(k). In dimension d < 3 the rows and columns past d are zero. The one small-matrix
/// type of the crate (the solver's tensors, the analysis' symmetric D(k)).
pub type Mat3 = [[f64; 3]; 3];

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
            LatticeName::Sc | LatticeName::Bcc | LatticeName::Fcc => 3,
        }
    }

    /// Sites of the conventional (rectangular) cell of [`Self::conventional_cell`]: 1 for
    /// chain, square and sc, 2 for hexagonal and bcc, 4 for fcc.
    pub fn sites_per_cell(self) -> usize {
        match self {
            LatticeName::Chain | LatticeName::Square | LatticeName::Sc => 1,
            LatticeName::Hexagonal | LatticeName::Bcc => 2,
            LatticeName::Fcc => 4,
        }
    }

    /// The conventional cell's side lengths and sites (units of Δx, unit volume per site as
    /// the primitive vectors of [`Lattice::new`]): chain, square, sc one site; hexagonal the
    /// rectangle (1, √3) with sites (0, 0), (½, √3/2), scaled by (2/√3)^½; bcc the cube with
    /// (0,0,0), (½,½,½), scaled by 2^⅓; fcc the cube with (0,0,0), (0,½,½), (½,0,½), (½,½,0),
    /// scaled by 4^⅓.
    pub fn conventional_cell(self) -> (Vec3, Vec<Vec3>) {
        let h = 0.5;
        match self {
            LatticeName::Chain => ([1.0, 0.0, 0.0], vec![[0.0; 3]]),
            LatticeName::Square => ([1.0, 1.0, 0.0], vec![[0.0; 3]]),
            LatticeName::Sc => ([1.0; 3], vec![[0.0; 3]]),
            LatticeName::Hexagonal => {
                let s = (2.0 / 3f64.sqrt()).sqrt();
                let r3 = 3f64.sqrt();
                ([s, s * r3, 0.0], vec![[0.0; 3], [h * s, h * r3 * s, 0.0]])
            }
            LatticeName::Bcc => {
                let s = 2f64.cbrt();
                ([s; 3], vec![[0.0; 3], [h * s; 3]])
            }
            LatticeName::Fcc => {
                let s = 4f64.cbrt();
                (
                    [s; 3],
                    vec![
                        [0.0; 3],
                        [0.0, h * s, h * s],
                        [h * s, 0.0, h * s],
                        [h * s, h * s, 0.0],
                    ],
                )
            }
        }
    }

    /// The volume V_d of the unit ball in the lattice's dimension: 2, π, 4π/3.
    pub fn unit_ball_volume(self) -> f64 {
        match self {
            LatticeName::Chain => 2.0,
            LatticeName::Square | LatticeName::Hexagonal => std::f64::consts::PI,
            LatticeName::Sc | LatticeName::Bcc | LatticeName::Fcc => {
                4.0 * std::f64::consts::PI / 3.0
            }
        }
    }

    /// About how many sites lie within `radius` (units of h) of a site at spacing q = Δx/h:
    /// the ball's volume over the volume per site Δx^d, `V_d (radius/q)^d`.
    pub fn sites_within(self, radius: f64, spacing: f64) -> f64 {
        self.unit_ball_volume() * (radius / spacing).powi(self.dim() as i32)
    }

    /// The spacing at which [`Self::sites_within`] `radius` is `sites`:
    /// `radius (V_d / sites)^(1/d)`.
    pub fn spacing_for_sites(self, radius: f64, sites: f64) -> f64 {
        radius * (self.unit_ball_volume() / sites).powf(1.0 / self.dim() as f64)
    }

    /// The k-sample grid of the lattice's maps ([`crate::stability::ksamples`]).
    pub fn k_grid(self) -> KGrid {
        match self {
            LatticeName::Chain => KGrid::Line,
            LatticeName::Square | LatticeName::Sc => KGrid::Cube,
            LatticeName::Hexagonal | LatticeName::Bcc | LatticeName::Fcc => KGrid::Cell,
        }
    }

    /// The number of wavevectors of the k-sample set of resolution `n` (saturating): N on the
    /// chain, (N+1)^d − 1 on square and sc, (2N)^d − 1 on hexagonal, bcc and fcc.
    pub fn k_sample_count(self, n: u32) -> u64 {
        let n = u64::from(n);
        let d = self.dim() as u32;
        match self.k_grid() {
            KGrid::Line => n,
            KGrid::Cube => (n + 1).saturating_pow(d).saturating_sub(1),
            KGrid::Cell => (2 * n).saturating_pow(d).saturating_sub(1),
        }
    }
}

/// The shape of a lattice's k-sample set at resolution N (units of 1/Δx).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KGrid {
    /// `k_j = π j/N`, `j = 1..N` (the chain's half zone).
    Line,
    /// Every Cartesian component `π j/N`, `j = 0..N`, without `k = 0`: the irreducible
    /// wedge's bounding cube of a cubic lattice (square, sc).
    Cube,
    /// `k = Σ_i (j_i/2N) b_i`, `j_i = 0..2N−1`, without `k = 0`: the whole reciprocal cell
    /// (hexagonal, bcc, fcc, whose zone a cube does not reduce).
    Cell,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conventional_cells_hold_their_sites_at_unit_volume_per_site() {
        for name in LatticeName::ALL {
            let (side, sites) = name.conventional_cell();
            assert_eq!(sites.len(), name.sites_per_cell(), "{name}");
            let volume: f64 = side[..name.dim()].iter().product();
            assert!(
                (volume - sites.len() as f64).abs() < 1e-12,
                "{name}: cell volume {volume} for {} sites",
                sites.len()
            );
        }
    }

    #[test]
    fn the_neighbour_estimate_inverts() {
        for name in LatticeName::ALL {
            let q = name.spacing_for_sites(2.0, 1e5);
            assert!(
                (name.sites_within(2.0, q) / 1e5 - 1.0).abs() < 1e-12,
                "{name}"
            );
        }
        // V_1 = 2: a chain at q = 1 has 2 R sites within R.
        assert_eq!(LatticeName::Chain.sites_within(3.0, 1.0), 6.0);
    }
}
