//! A scene's initial state as a configuration for the modes ([`modes_of`]): the scene layer
//! reads it, since it sits above the analysis.
//!
//! [`modes_of`]: crate::stability::modes::modes_of

use std::path::Path;

use super::{Scene, SceneError};
use crate::scheme::shape::ShapeScheme;
use crate::stability::modes::{Configuration, ModesError, check_size, in_file};

fn scene_error(e: SceneError) -> ModesError {
    ModesError::Scene(e.to_string())
}

/// A scene file's initial state (its kernel, material and scheme; `scheme` overrides the
/// scene's). Fluids only: an elastic solid's deviatoric stress is a state of its own, which
/// the linearisation of positions does not cover. `top`: the modes asked for, refused early
/// when the configuration is too large for them ([`check_size`]).
pub fn modes_configuration(
    path: &Path,
    scheme: Option<ShapeScheme>,
    top: usize,
) -> Result<Configuration, ModesError> {
    let scene = Scene::load(path).map_err(scene_error)?;
    check_size(scene.dim(), scene.particle_count(), top).map_err(|e| in_file(path, e))?;
    let mut running = scene.start()?;
    if let Some(s) = scheme {
        running.sim.model.scheme = s;
    }
    if running.sim.model.elastic.is_some() {
        return Err(ModesError::ElasticScene {
            file: path.display().to_string(),
        });
    }
    Ok(Configuration::of(&running.sim))
}
