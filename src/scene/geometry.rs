//! Shapes, bodies and the lattice sites they hold: a body is its lattice anchored at the
//! shape's lower corner, cut to the shape; a block is whole conventional cells.

use super::MAX_BODY_CELLS;
use super::build::Scene;
use crate::lattice::Vec3;
use crate::solver::lattice_block::{Block, periodic_block};

/// A body's shape (lengths in the scene's length unit).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The half-open box `lo ≤ x < hi` (any dimension).
    Box {
        /// Lower corner.
        lo: Vec3,
        /// Upper corner.
        hi: Vec3,
    },
    /// The bar `lo ≤ x < hi` of a 1D scene.
    Bar {
        /// Left end.
        lo: f64,
        /// Right end.
        hi: f64,
    },
    /// `|x − centre| < radius` (a disc in 2D, a ball in 3D).
    Disc {
        /// Centre.
        centre: Vec3,
        /// Radius.
        radius: f64,
    },
    /// `inner ≤ |x − centre| < outer` (a ring in 2D, a shell in 3D).
    Ring {
        /// Centre.
        centre: Vec3,
        /// Inner radius.
        inner: f64,
        /// Outer radius.
        outer: f64,
    },
}

/// A body: a shape cut from the scene's lattice, moving with a uniform velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The shape.
    pub shape: Shape,
    /// Initial velocity.
    pub velocity: Vec3,
}

/// The particles' arrangement.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A block of conventional lattice cells, periodic on the axes `periodic` names.
    Block {
        /// Cells per axis.
        cells: [usize; 3],
        /// Periodicity per axis.
        periodic: [bool; 3],
    },
    /// Bodies with free boundaries.
    Bodies(Vec<Body>),
}

impl Scene {
    /// The number of particles the scene creates (without allocating them).
    pub fn particle_count(&self) -> usize {
        match &self.geometry {
            Geometry::Block { cells, .. } => {
                let per_cell = self.lattice.sites_per_cell();
                cells.iter().product::<usize>().saturating_mul(per_cell)
            }
            Geometry::Bodies(bodies) => bodies.iter().map(|b| self.body_sites(b).len()).sum(),
        }
    }

    /// A body's extent from its lower corner (length units).
    fn body_extent(&self, body: &Body) -> Vec3 {
        match body.shape {
            Shape::Box { lo, hi } => std::array::from_fn(|a| hi[a] - lo[a]),
            Shape::Bar { lo, hi } => [hi - lo, 0.0, 0.0],
            Shape::Disc { radius, .. } => [2.0 * radius; 3],
            Shape::Ring { outer, .. } => [2.0 * outer; 3],
        }
    }

    /// Conventional cells per axis covering `extent` (saturating: a huge extent gives
    /// `usize::MAX`, refused by [`Scene::body_cells`]).
    fn body_axes(&self, extent: &Vec3) -> [usize; 3] {
        let (side, _) = self.lattice.conventional_cell();
        std::array::from_fn(|a| {
            if a < self.dim() {
                ((extent[a] / (side[a] * self.dx)).ceil() as usize).saturating_add(1)
            } else {
                1
            }
        })
    }

    /// The conventional cells covering a body, `None` past `u64::MAX`.
    pub(super) fn body_cells(&self, body: &Body) -> Option<u64> {
        self.body_axes(&self.body_extent(body))
            .iter()
            .try_fold(1u64, |acc, &c| acc.checked_mul(c as u64))
    }

    /// The periodic block of a block scene (units: Δx = dx).
    pub(super) fn block(&self) -> Block {
        let Geometry::Block { cells, periodic } = &self.geometry else {
            unreachable!("block() is only called for block scenes")
        };
        let mut b = periodic_block(self.lattice, *cells, self.dx);
        b.domain.periodic = *periodic;
        b
    }

    /// A body's lattice sites: the lattice anchored at the shape's lower corner (`lo`, or
    /// `centre − outer radius` per axis, as PySPH's `mgrid[-r:r:dx]`), kept where the shape
    /// contains them.
    pub(super) fn body_sites(&self, body: &Body) -> Vec<Vec3> {
        let dim = self.dim();
        // Extent from the lower corner, the reference point sites are placed from, its offset
        // from the lower corner (round shapes: the outer radius), and the shape's test on the
        // squared distance from the reference point.
        type Inside = Box<dyn Fn(f64) -> bool>;
        let (extent, centre, offset, inside): (Vec3, Vec3, f64, Inside) = match body.shape {
            Shape::Box { lo, hi } => (
                std::array::from_fn(|a| hi[a] - lo[a]),
                lo,
                0.0,
                Box::new(|_| true),
            ),
            Shape::Bar { lo, hi } => ([hi - lo, 0.0, 0.0], [lo, 0.0, 0.0], 0.0, Box::new(|_| true)),
            Shape::Disc { centre, radius } => (
                [2.0 * radius; 3],
                centre,
                radius,
                Box::new(move |d2| d2 < radius * radius),
            ),
            Shape::Ring {
                centre,
                inner,
                outer,
            } => (
                [2.0 * outer; 3],
                centre,
                outer,
                Box::new(move |d2| inner * inner <= d2 && d2 < outer * outer),
            ),
        };
        // Enough conventional cells to cover the extent; sites past it are dropped.
        let cells = self.body_axes(&extent);
        if self.body_cells(body).is_none_or(|n| n > MAX_BODY_CELLS) {
            return Vec::new();
        }
        let block = periodic_block(self.lattice, cells, self.dx);
        block
            .sites
            .iter()
            .filter_map(|s| {
                // Coordinates relative to the centre (round shapes) or the lower corner (boxes).
                let rel: Vec3 = std::array::from_fn(|a| if a < dim { s[a] - offset } else { 0.0 });
                let within = (0..dim).all(|a| s[a] < extent[a]);
                let d2: f64 = rel.iter().map(|x| x * x).sum();
                (within && inside(d2)).then(|| {
                    std::array::from_fn(|a| if a < dim { centre[a] + rel[a] } else { 0.0 })
                })
            })
            .collect()
    }
}
