//! Growth-rate maps of the four shape-function schemes on the chain (cubic spline), from the
//! linearisation: MLS has no tensile instability, SPH and symmetrised MLS do (the paper's
//! section 4).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, config, linspace};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::map::MapFigure;
use crate::plot::save;
use crate::scheme::shape::ShapeScheme;
use crate::stability::eigen::Branch;
use crate::stability::map::{MapCell, MapSpec};
use crate::stability::scheme_map::scheme_growth_map;

/// The maps' data: one spec (its `kernels` list the cubic spline once per scheme) and the
/// cells, scheme-major in the order of [`ShapeScheme::ALL`].
#[derive(Clone, Debug)]
pub struct SchemeMapsData {
    /// What was computed.
    pub spec: MapSpec,
    /// The cells.
    pub cells: Vec<MapCell>,
}

impl SchemeMapsData {
    /// The cells of one scheme.
    pub fn of(&self, sch: ShapeScheme) -> &[MapCell] {
        let per = self.spec.spacings.len() * self.spec.stresses.len();
        let i = ShapeScheme::ALL
            .iter()
            .position(|&x| x == sch)
            .expect("listed");
        &self.cells[i * per..(i + 1) * per]
    }
}

/// `[map_schemes]` of `analysis/paper.toml`: q in [0.3, 1.95] (67 spacings), s in [−0.5, 0.5]
/// (41 stresses), 64 k-samples. Quick mode: a quarter of the spacings and stresses (17 × 11)
/// and 16 k-samples.
pub fn scheme_maps(opts: &StudyOptions) -> Result<Study<SchemeMapsData>, StudyError> {
    let mut st = config::read(opts)?.map_schemes;
    if opts.quick {
        st.spacing.2 = st.spacing.2.div_ceil(4);
        st.stress.2 = st.stress.2.div_ceil(4) | 1;
        st.k_samples = st.k_samples.min(16);
    }
    let axis = |(from, to, n): (f64, f64, usize)| linspace(from, to, n);
    let (spacings, stresses) = (axis(st.spacing), axis(st.stress));
    let cells = scheme_growth_map(
        KernelName::CubicSpline,
        &ShapeScheme::ALL,
        &spacings,
        &stresses,
        st.k_samples,
    )
    .map_err(StudyError::failed("scheme maps"))?;
    let spec = MapSpec {
        kernels: vec![KernelName::CubicSpline; ShapeScheme::ALL.len()],
        lattice: LatticeName::Chain,
        spacings,
        stresses,
        k_samples: st.k_samples,
        branch: Branch::All,
        diffusion: None,
        transport: None,
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    };
    let data = SchemeMapsData { spec, cells };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// MLS's ω² are zero to round-off (~1e-13 of the Jacobian's terms), so γ = √|ω²| ≤ 1e-6 over
/// the whole map; SPH and symmetrised MLS have cells in tension with γ > 1e-6.
pub fn checks(d: &SchemeMapsData) -> Vec<Check> {
    let tension_unstable = |sch: ShapeScheme| {
        let t: Vec<_> = d.of(sch).iter().filter(|c| c.stress > 0.0).collect();
        (t.iter().filter(|c| c.growth_rate > 1e-6).count(), t.len())
    };
    let mut checks = vec![Check::at_most(
        "seed: MLS has no tensile instability (max γ over the whole map, chain)",
        d.of(ShapeScheme::Mls)
            .iter()
            .map(|c| c.growth_rate)
            .fold(0.0, f64::max),
        1e-6,
    )];
    for sch in [ShapeScheme::Sph, ShapeScheme::SymmetrisedMls] {
        let (bad, all) = tension_unstable(sch);
        checks.push(Check::holds(
            format!(
                "seed: {sch} has the tensile instability (chain, cells in tension with γ > 1e-6)"
            ),
            "some unstable",
            format!("{bad} of {all}"),
            bad > 0,
        ));
    }
    checks
}

impl Artifacts for SchemeMapsData {
    /// map_schemes.png/.svg and data/map_schemes.csv (scheme, spacing, stress, growth_rate,
    /// omega2_min, k).
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let titles = ShapeScheme::ALL
            .iter()
            .map(|s| format!("cubic spline, {s}"))
            .collect();
        let mut written = save(
            &MapFigure::new(&self.spec, &self.cells).with_titles(titles),
            &out.join("map_schemes"),
        )?;
        let mut csv = String::from("scheme,spacing,stress,growth_rate,omega2_min,k\n");
        let per = self.spec.spacings.len() * self.spec.stresses.len();
        for (i, c) in self.cells.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{}",
                ShapeScheme::ALL[i / per],
                c.spacing,
                c.stress,
                c.growth_rate,
                c.omega2_min,
                c.k[0]
            );
        }
        let path = out.join("data").join("map_schemes.csv");
        write_atomic(&path, csv.as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
