//! Growth-rate maps of the shape-function schemes over spacing × stress on the chain, from the
//! linearised dynamical matrix ([`super::linearised`]): SPH beside corrected SPH, MLS and the
//! symmetrised MLS.

use rayon::prelude::*;

use super::dispersion::StabilityError;
use super::linearised::{LinearisedDispersion, SchemeChoice};
use super::map::MapCell;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::shape::ShapeScheme;

/// The map of each scheme in turn (scheme-major, then spacing-major like
/// [`super::map::growth_map`]), on `k_samples` wavevectors `π i/N`, i = 1..=N.
pub fn scheme_growth_map(
    kernel: KernelName,
    schemes: &[ShapeScheme],
    spacings: &[f64],
    stresses: &[f64],
    k_samples: usize,
) -> Result<Vec<MapCell>, StabilityError> {
    let k = Kernel::new(kernel, 1).expect("1D");
    let lattice = Lattice::new(LatticeName::Chain);
    let cells: Vec<(ShapeScheme, f64, f64)> = schemes
        .iter()
        .flat_map(|&sch| {
            spacings
                .iter()
                .flat_map(move |&q| stresses.iter().map(move |&s| (sch, q, s)))
        })
        .collect();
    cells
        .par_iter()
        .map(|&(scheme, q, s)| {
            let choice = SchemeChoice {
                scheme,
                ..SchemeChoice::default()
            };
            let lin = LinearisedDispersion::continuum(&k, &lattice, q, s, choice)?;
            let mut best = MapCell {
                kernel,
                spacing: q,
                stress: s,
                growth_rate: 0.0,
                omega2_min: f64::INFINITY,
                k: [0.0; 3],
            };
            for i in 1..=k_samples {
                let kv = [std::f64::consts::PI * i as f64 / k_samples as f64, 0.0, 0.0];
                let w = lin.omega2(&kv)?;
                let w2 = w.iter().map(|z| z.re).fold(f64::INFINITY, f64::min);
                if w2 < best.omega2_min {
                    best.omega2_min = w2;
                    best.k = kv;
                }
                best.growth_rate = best.growth_rate.max(lin.growth_rate(&w));
            }
            Ok(best)
        })
        .collect()
}
