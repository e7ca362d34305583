//! What only the whole scene tells, checked after every value is in range and before
//! anything is allocated: the size (lattice cells, particles, neighbours, pairs, steps), the
//! periodic box against the kernel support, the seeded mode against the box, and keys that
//! only mean something with another.

use std::ops::Range;

use toml::Spanned;

use super::build::{Material, Scene, Step};
use super::error::SceneError;
use super::geometry::Geometry;
use super::parse::Validator;
use super::schema::SceneFile;
use super::{MAX_BODY_CELLS, MAX_NEIGHBOURS, MAX_PAIRS, MAX_PARTICLES, MAX_STEPS};
use crate::solver::lattice_block::Mode;
use crate::solver::output::num;

/// Where a message about the block's size points: `lattice.cells`, else `lattice.name`.
fn block_key(raw: &SceneFile) -> Range<usize> {
    raw.lattice
        .cells
        .as_ref()
        .map_or(raw.lattice.name.span(), |c| c.span())
}

impl Validator<'_> {
    /// The limits of [`scene`](Scene) as `raw` describes it (module doc).
    pub(super) fn limits(&self, scene: &Scene, raw: &SceneFile) -> Result<(), SceneError> {
        let count = scene.checked_particles(self, raw)?;
        let support = scene.kernel().support();
        scene.checked_neighbours(self, raw, count, support)?;
        scene.checked_steps(self, raw)?;
        scene.checked_block(self, raw, support)?;
        scene.checked_companions(self, raw, support)
    }
}

impl Scene {
    /// The particle count, bounded: the lattice cells covering the bodies before any site is
    /// generated, then the sites.
    fn checked_particles(&self, v: &Validator, raw: &SceneFile) -> Result<usize, SceneError> {
        let where_ = block_key(raw);
        if let Geometry::Bodies(bodies) = &self.geometry {
            let mut total = 0u64;
            for (i, b) in bodies.iter().enumerate() {
                total = total.saturating_add(self.body_cells(b).unwrap_or(u64::MAX));
                if total > MAX_BODY_CELLS {
                    return Err(v.at(
                        raw.body[i].span(),
                        format!(
                            "body[{i}]: the bodies up to and including this one span more than {MAX_BODY_CELLS} lattice cells of side lattice.dx (smaller bodies or a larger lattice.dx)"
                        ),
                    ));
                }
            }
        }
        let count = self.particle_count();
        if count > MAX_PARTICLES {
            let what = if raw.body.is_empty() {
                "lattice.cells gives"
            } else {
                "the bodies hold"
            };
            return Err(v.at(
                where_,
                format!("{what} {count} particles; the limit is {MAX_PARTICLES}"),
            ));
        }
        if count == 0 {
            return Err(v.at(
                where_,
                "the bodies contain no lattice site (larger bodies or a smaller lattice.dx)".into(),
            ));
        }
        Ok(count)
    }

    /// Neighbours per particle, V_d (R/q)^d, and pairs, before any neighbour list is built.
    fn checked_neighbours(
        &self,
        v: &Validator,
        raw: &SceneFile,
        count: usize,
        support: f64,
    ) -> Result<(), SceneError> {
        let dim = self.dim();
        let where_ = block_key(raw);
        let spacing_key = match (&raw.lattice.spacing, &raw.lattice.h_over_dx) {
            (Some(q), _) => ("lattice.spacing", q.span()),
            (_, Some(r)) => ("lattice.h_over_dx", r.span()),
            _ => ("lattice", raw.lattice.name.span()),
        };
        let ball = [2.0, std::f64::consts::PI, 4.0 * std::f64::consts::PI / 3.0][dim - 1];
        let neighbours = ball * (support / self.spacing).powi(dim as i32);
        if neighbours > MAX_NEIGHBOURS {
            // The bound, a little inside so that the value shown is accepted.
            let q_min = support * (ball / MAX_NEIGHBOURS).powf(1.0 / dim as f64) * (1.0 + 1e-3);
            let expected = if spacing_key.0 == "lattice.h_over_dx" {
                format!("h_over_dx <= {:.4}", 1.0 / q_min)
            } else {
                format!("spacing >= {:.4e}", q_min)
            };
            return Err(v.at(
                spacing_key.1,
                format!(
                    "{}: spacing Δx/h = {} puts about {neighbours:.2e} lattice sites within the kernel support {support} h, more than the limit {MAX_NEIGHBOURS:e} (expected {expected})",
                    spacing_key.0,
                    num(self.spacing),
                ),
            ));
        }
        let pairs = count as f64 * neighbours.min(count as f64 - 1.0);
        if pairs > MAX_PAIRS {
            return Err(v.at(
                where_,
                format!(
                    "{count} particles with about {neighbours:.0} neighbours each make {pairs:.2e} neighbour pairs, more than the limit {MAX_PAIRS:e} (fewer particles or a larger spacing Δx/h)"
                ),
            ));
        }
        Ok(())
    }

    /// The number of steps of a CFL run, bounded from below.
    fn checked_steps(&self, v: &Validator, raw: &SceneFile) -> Result<(), SceneError> {
        let dim = self.dim();
        if let Step::Cfl(cfl) = self.step {
            // Every step is at most cfl·h/c (the signal term of the CFL step, velocities
            // aside), so the run takes at least end·c/(cfl·h) steps.
            let c = match self.material {
                Material::Fluid { sound_speed } => sound_speed,
                Material::Solid(e) => e.wave_speed(dim, self.density),
            };
            let steps = self.end * c / (cfl * self.h());
            if steps > MAX_STEPS {
                return Err(v.at(
                    raw.time.end.span(),
                    format!(
                        "time.end = {} with time.cfl = {} takes at least {steps:.3e} steps (Δt <= cfl·h/c = {}), more than {MAX_STEPS:e}",
                        num(self.end),
                        num(cfl),
                        num(cfl * self.h() / c)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The periodic box against the kernel support, and the seeded mode against the box.
    fn checked_block(
        &self,
        v: &Validator,
        raw: &SceneFile,
        support: f64,
    ) -> Result<(), SceneError> {
        let dim = self.dim();
        let where_ = block_key(raw);
        // The block is built once for the box and mode checks (not for bodies).
        let block = matches!(self.geometry, Geometry::Block { .. }).then(|| self.block());
        if let (Geometry::Block { periodic, .. }, Some(block)) = (&self.geometry, &block) {
            let too_short = (0..dim)
                .find(|&a| periodic[a] && block.domain.length[a] <= 2.0 * support * self.h());
            if let Some(a) = too_short {
                return Err(v.at(
                    where_,
                    format!(
                        "lattice.cells: the periodic box is {:.4} h long on axis {a}, not longer than twice the kernel support {support} h (more cells or a larger spacing)",
                        block.domain.length[a] / self.h()
                    ),
                ));
            }
        }
        if let Some(m) = &raw.initial.mode {
            let Geometry::Block { periodic, .. } = &self.geometry else {
                return Err(v.at(
                    m.span(),
                    "initial.mode: a seeded mode needs a periodic lattice block".into(),
                ));
            };
            let probe = Mode {
                k: self.mode.expect("parsed"),
                e: [1.0, 0.0, 0.0],
                dx: self.dx,
            };
            let fits = block.as_ref().is_some_and(|b| probe.fits(&b.domain));
            if !periodic.iter().take(dim).all(|&p| p) || !fits {
                return Err(v.at(
                    m.span(),
                    format!(
                        "initial.mode = {:?} does not fit the periodic box (k·L/2π must be an integer on every axis, all axes periodic)",
                        m.get_ref()
                    ),
                ));
            }
            let known = match self.material {
                Material::Fluid { .. } => true,
                Material::Solid(_) => dim == 1,
            };
            if self.grow && !known {
                return Err(v.at(
                    m.span(),
                    "initial.grow: the growing eigenmode is known for fluids and 1D bars only"
                        .into(),
                ));
            }
        }
        Ok(())
    }

    /// Keys that only mean something together with another, and artificial stress's W(Δx) > 0.
    fn checked_companions(
        &self,
        v: &Validator,
        raw: &SceneFile,
        support: f64,
    ) -> Result<(), SceneError> {
        // Keys that only mean something together with another.
        let init = &raw.initial;
        let lonely = [
            (
                "initial.grow",
                init.grow.as_ref().map(Spanned::span),
                "initial.mode",
                self.mode.is_some(),
            ),
            (
                "initial.amplitude",
                init.amplitude.as_ref().map(Spanned::span),
                "initial.mode",
                self.mode.is_some(),
            ),
            (
                "initial.seed",
                init.seed.as_ref().map(Spanned::span),
                "initial.jitter > 0",
                self.jitter > 0.0,
            ),
        ];
        for (key, span, needs, with) in lonely {
            if let (Some(span), false) = (span, with) {
                return Err(v.at(
                    span,
                    format!("{key}: only with {needs} (it has no effect without it)"),
                ));
            }
        }
        if self.artificial_stress.is_some() && self.spacing >= support {
            return Err(v.at(
                raw.lattice.name.span(),
                format!(
                    "effects.artificial_stress needs W(Δx) > 0: spacing Δx/h = {} must be below the kernel support {support}",
                    num(self.spacing)
                ),
            ));
        }
        Ok(())
    }
}
