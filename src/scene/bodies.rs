//! The particles' arrangement in a scene file: a lattice block (`lattice.cells`, with
//! `boundary.periodic`) or `[[body]]` tables, each a shape with the keys it takes and no other.

use toml::Spanned;

use super::error::SceneError;
use super::geometry::{Body, Geometry, Shape};
use super::parse::Validator;
use super::schema::{BodySection, SceneFile};

impl Validator<'_> {
    /// The block or the bodies of `raw`, in `dim` dimensions.
    pub(super) fn geometry(&self, raw: &SceneFile, dim: usize) -> Result<Geometry, SceneError> {
        let lat = &raw.lattice;
        match (&lat.cells, raw.body.is_empty()) {
            (Some(cells), true) => {
                let v = cells.get_ref();
                if v.len() != dim || v.iter().any(|&c| !(1..=100_000).contains(&c)) {
                    return Err(self.at(
                        cells.span(),
                        format!(
                            "lattice.cells = {v:?}: expected {dim} integers in 1..=100000 for the {} lattice",
                            lat.name.get_ref()
                        ),
                    ));
                }
                let periodic = match &raw.boundary.periodic {
                    None => std::array::from_fn(|a| a < dim),
                    Some(p) if p.get_ref().len() == dim => {
                        std::array::from_fn(|a| p.get_ref().get(a).copied().unwrap_or(false))
                    }
                    Some(p) => {
                        return Err(self.at(
                            p.span(),
                            format!("boundary.periodic: expected {dim} booleans, one per axis"),
                        ));
                    }
                };
                Ok(Geometry::Block {
                    cells: std::array::from_fn(|a| v.get(a).map_or(1, |&c| c as usize)),
                    periodic,
                })
            }
            (None, false) => {
                if let Some(p) = &raw.boundary.periodic {
                    return Err(self.at(
                        p.span(),
                        "boundary.periodic: bodies have free boundaries (periodic axes need a lattice block, lattice.cells)".into(),
                    ));
                }
                raw.body
                    .iter()
                    .enumerate()
                    .map(|(i, b)| self.body(b, i, dim))
                    .collect::<Result<_, _>>()
                    .map(Geometry::Bodies)
            }
            (Some(cells), false) => Err(self.at(
                cells.span(),
                "lattice.cells: give either a lattice block (lattice.cells) or bodies ([[body]]), not both".into(),
            )),
            (None, true) => Err(self.at(
                lat.name.span(),
                "lattice: give lattice.cells for a periodic block, or [[body]] tables".into(),
            )),
        }
    }

    fn body(&self, b: &Spanned<BodySection>, i: usize, dim: usize) -> Result<Body, SceneError> {
        let span = b.span();
        let b = b.get_ref();
        let key = |k: &str| format!("body[{i}].{k}");
        let missing = |k: &str| {
            self.at(
                span.clone(),
                format!("{}: required for shape {}", key(k), b.shape.get_ref()),
            )
        };
        let length = |v: &Option<Spanned<f64>>, k: &str| -> Result<f64, SceneError> {
            let v = v.as_ref().ok_or_else(|| missing(k))?;
            self.number(v, &key(k), |x| x > 0.0 && x <= 1e9, "a length in (0, 1e9]")
        };
        let point = |v: &Option<Spanned<Vec<f64>>>, k: &str, n: usize| {
            let v = v.as_ref().ok_or_else(|| missing(k))?;
            self.vector(v, &key(k), n, 1e9, "length units")
        };
        // Keys a shape does not take are refused rather than ignored.
        let unused = |present: &[(&str, bool)]| -> Result<(), SceneError> {
            match present.iter().find(|(_, p)| *p) {
                Some((k, _)) => Err(self.at(
                    span.clone(),
                    format!("{}: not a key of shape {}", key(k), b.shape.get_ref()),
                )),
                None => Ok(()),
            }
        };
        // The keys of round shapes, which boxes and bars do not take.
        let round_keys = [
            ("centre", b.centre.is_some()),
            ("radius", b.radius.is_some()),
            ("inner_radius", b.inner_radius.is_some()),
            ("outer_radius", b.outer_radius.is_some()),
        ];
        let shape = match b.shape.get_ref().as_str() {
            "box" => {
                unused(&round_keys)?;
                let (lo, hi) = (point(&b.lo, "lo", dim)?, point(&b.hi, "hi", dim)?);
                if (0..dim).any(|a| hi[a] <= lo[a]) {
                    return Err(
                        self.at(span, format!("{}: must exceed lo on every axis", key("hi")))
                    );
                }
                Shape::Box { lo, hi }
            }
            "bar" => {
                if dim != 1 {
                    return Err(self.at(
                        b.shape.span(),
                        format!(
                            "{}: a bar needs a 1D lattice (chain); use box",
                            key("shape")
                        ),
                    ));
                }
                unused(&round_keys)?;
                let (lo, hi) = (point(&b.lo, "lo", 1)?[0], point(&b.hi, "hi", 1)?[0]);
                if hi <= lo {
                    return Err(self.at(span, format!("{}: must exceed lo", key("hi"))));
                }
                Shape::Bar { lo, hi }
            }
            "disc" | "ring" if dim == 1 => {
                return Err(self.at(
                    b.shape.span(),
                    format!(
                        "{}: {} needs a 2D or 3D lattice",
                        key("shape"),
                        b.shape.get_ref()
                    ),
                ));
            }
            "disc" => {
                unused(&[
                    ("lo", b.lo.is_some()),
                    ("hi", b.hi.is_some()),
                    ("inner_radius", b.inner_radius.is_some()),
                    ("outer_radius", b.outer_radius.is_some()),
                ])?;
                Shape::Disc {
                    centre: point(&b.centre, "centre", dim)?,
                    radius: length(&b.radius, "radius")?,
                }
            }
            "ring" => {
                unused(&[
                    ("lo", b.lo.is_some()),
                    ("hi", b.hi.is_some()),
                    ("radius", b.radius.is_some()),
                ])?;
                let inner = length(&b.inner_radius, "inner_radius")?;
                let outer = length(&b.outer_radius, "outer_radius")?;
                if outer <= inner {
                    return Err(self.at(
                        span,
                        format!("{}: must exceed inner_radius", key("outer_radius")),
                    ));
                }
                Shape::Ring {
                    centre: point(&b.centre, "centre", dim)?,
                    inner,
                    outer,
                }
            }
            other => {
                return Err(self.at(
                    b.shape.span(),
                    format!(
                        "{}: unknown shape '{other}' (expected box, bar, disc or ring)",
                        key("shape")
                    ),
                ));
            }
        };
        let velocity = match &b.velocity {
            None => [0.0; 3],
            Some(v) => self.vector(v, &key("velocity"), dim, 1e9, "velocity units")?,
        };
        Ok(Body { shape, velocity })
    }
}
