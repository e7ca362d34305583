//! `analysis/paper.toml`: the parameters of the studies of the paper's sections 3 to 5, one
//! table per study.

use serde::Deserialize;

use super::{StudyError, StudyOptions};

/// The file, under [`StudyOptions::analysis`].
pub const FILE: &str = "paper.toml";

/// The path the reports name (relative to the crate).
pub const SHOWN: &str = "analysis/paper.toml";

/// `analysis/paper.toml`: one table per study.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperConfig {
    /// [`super::momentum`].
    pub momentum: MomentumConfig,
    /// [`super::fits`].
    pub fits: FitsConfig,
    /// [`super::balloon`].
    pub balloon: BalloonConfig,
    /// [`super::three_particles`].
    pub three_particles: ThreeConfig,
    /// [`super::scheme_maps`].
    pub map_schemes: SchemeMapsConfig,
    /// [`super::lj_chain`].
    pub lj_chain: ChainConfig,
    /// [`super::free_body`].
    pub free_body_modes: FreeBodyConfig,
}

/// Free square bodies in tension.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeBodyConfig {
    /// Sides (particles per axis), ascending.
    pub sides: Vec<usize>,
    /// Stress s.
    pub stress: f64,
}

/// The momentum study: a periodic jittered block.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentumConfig {
    /// Dimension, 1..=3.
    pub dim: usize,
    /// Jitters J (Δx).
    pub jitters: Vec<f64>,
    /// Steps of Δt = 0.1.
    pub steps: u64,
    /// RNG seed of the jitter.
    pub seed: u64,
}

/// The paper's Figure 3.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitsConfig {
    /// RNG seed of the irregular particles.
    pub seed: u64,
    /// Points of the fits' grid (≥ 2).
    pub grid_points: usize,
}

/// The gas balloon.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BalloonConfig {
    /// End time (h/c, > 0).
    pub t_end: f64,
}

/// The three particles.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreeConfig {
    /// |σ0| of the cases.
    pub stress: f64,
    /// End time (h/c, > 0).
    pub t_end: f64,
}

/// The schemes' maps: `(from, to, points)` of each axis.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchemeMapsConfig {
    /// Spacings q.
    pub spacing: (f64, f64, usize),
    /// Stresses s.
    pub stress: (f64, f64, usize),
    /// k-samples.
    pub k_samples: usize,
}

/// The Lennard-Jones chain.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainConfig {
    /// Spacings run in the solver (units of the equilibrium spacing).
    pub spacings: Vec<f64>,
}

/// Reads and checks `paper.toml` under `opts.analysis`.
pub fn read(opts: &StudyOptions) -> Result<PaperConfig, StudyError> {
    let path = opts.analysis.join(FILE);
    let bad = |message: String| StudyError::Config {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
    let st: PaperConfig = toml::from_str(&text).map_err(|e| bad(e.message().to_string()))?;
    if !(1..=3).contains(&st.momentum.dim) {
        return Err(bad("momentum.dim must be 1, 2 or 3".into()));
    }
    if st.fits.grid_points < 2 || st.map_schemes.spacing.2 < 1 || st.map_schemes.stress.2 < 1 {
        return Err(bad(
            "fits.grid_points >= 2 and map_schemes point counts >= 1".into(),
        ));
    }
    if !(st.balloon.t_end > 0.0 && st.three_particles.t_end > 0.0) {
        return Err(bad(
            "balloon.t_end and three_particles.t_end must be > 0".into()
        ));
    }
    Ok(st)
}
