//! Modes of free square bodies in tension (`sphstab modes`): the fastest modes sit on the
//! boundary, the sparse path agrees with the dense one, and the fastest bulk mode approaches
//! the periodic lattice's rate as the body grows, each body solved by the modes entry point
//! ([`modes_of`]) on both paths.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, config};
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::linalg::sparse::{Certificate, SPARSE_TOLERANCE};
use crate::plot::modes::{ModePanel, ModesFigure};
use crate::plot::save;
use crate::progress::Silent;
use crate::scene::Scene;
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::modes::{Configuration, ModesOptions, SolvePath, modes_of};

const STUDY: &str = "free-body modes";

/// One body of the study.
#[derive(Clone, Debug)]
pub struct FreeBodyRow {
    /// Particles per side.
    pub side: usize,
    /// Particles.
    pub particles: usize,
    /// The fastest mode's growth rate (c/h).
    pub fastest: f64,
    /// Its share on the boundary.
    pub boundary_fraction: f64,
    /// The fastest bulk mode's rate (boundary share < 0.3), if any.
    pub bulk: Option<f64>,
}

/// The free-body study's data.
#[derive(Clone, Debug)]
pub struct FreeBodyData {
    /// Stress s.
    pub stress: f64,
    /// The periodic lattice's rate at k = (π, 0).
    pub lattice_rate: f64,
    /// One row per side.
    pub rows: Vec<FreeBodyRow>,
    /// The largest body's positions and the mode shapes drawn (two boundary modes, the bulk
    /// mode).
    pub figure: Option<(Vec<Vec3>, Vec<ModePanel>)>,
}

/// Modes of free square bodies in tension (`[free_body_modes]` of `analysis/paper.toml`:
/// sides 10, 20, 30, s = 0.1, cubic spline, h = Δx): the fastest (boundary) modes, the fastest
/// bulk mode against the periodic lattice's rate, the sparse path against the dense one, and
/// the mode shapes of the largest body. Quick mode: the sides up to 20.
pub fn free_body_modes(opts: &StudyOptions) -> Result<Study<FreeBodyData>, StudyError> {
    let mut st = config::read(opts)?.free_body_modes;
    if opts.quick {
        st.sides.retain(|&n| n <= 20);
    }
    let kernel = Kernel::new(KernelName::CubicSpline, 2).expect("2D");
    let mut checks = Vec::new();
    let mut ratios = Vec::new();
    let lin = LinearisedDispersion::continuum(
        &kernel,
        &Lattice::new(LatticeName::Square),
        1.0,
        st.stress,
        SchemeChoice::default(),
    )
    .map_err(StudyError::failed(STUDY))?;
    let lattice_rate = lin.growth_rate(
        &lin.omega2(&[std::f64::consts::PI, 0.0, 0.0])
            .map_err(StudyError::failed(STUDY))?,
    );
    let mut rows = Vec::new();
    let mut figure = None;
    for (n, &side) in st.sides.iter().enumerate() {
        let text = format!(
            "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.0\n\n\
             [[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [{side}.0, {side}.0]\n\n\
             [material]\nsound_speed = 1.0\nstress = {}\n\n[time]\ndt = 0.02\nend = 1.0\n",
            st.stress
        );
        let scene = Scene::parse(&text, config::SHOWN).map_err(StudyError::failed(STUDY))?;
        let sim = scene.start().map_err(StudyError::failed(STUDY))?.sim;
        let p = &sim.particles;
        let conf = Configuration::of(&sim);
        let solve = |top, path| {
            modes_of(&conf, &ModesOptions { top, path }, &Silent).map_err(StudyError::failed(STUDY))
        };
        let dense = solve(2 * p.len(), SolvePath::Dense)?;
        let m = &dense.modes;
        // The sparse path (what `modes` takes above the dense limit) on the same body.
        let sparse = solve(6, SolvePath::Sparse)?;
        let eigen = sparse
            .sparse
            .ok_or_else(|| StudyError::failed(STUDY)("the sparse path did not run"))?;
        let sparse = sparse.modes;
        let worst = sparse
            .omega2
            .iter()
            .zip(&m.omega2)
            .fold(0.0f64, |w, (s, d)| w.max((s - d).abs()));
        checks.push(Check::at_most(
            format!(
                "free {side} × {side} body: the sparse path's 6 lowest ω² are the dense \
                 path's (largest difference / ‖S‖, bound: its residual tolerance)"
            ),
            worst / eigen.norm_bound,
            SPARSE_TOLERANCE,
        ));
        // Its certificate against the dense spectrum: the LDLᵀ inertia's count below the cut
        // is the number of the dense path's ω² there (NaN, failing, if it gave no count).
        let miscount = match eigen.certificate {
            Certificate::Proven { cut, below, .. } => {
                (below as f64 - m.omega2.iter().filter(|&&w| w < cut).count() as f64).abs()
            }
            Certificate::Unavailable { .. } => f64::NAN,
        };
        checks.push(Check::at_most(
            format!(
                "free {side} × {side} body: the sparse path's inertia certificate counts the \
                 dense path's ω² below its cut (miscount)"
            ),
            miscount,
            0.0,
        ));
        let bulk = m.modes.iter().find(|x| x.boundary_fraction < 0.3);
        checks.push(Check::at_least(
            format!("free {side} × {side} body in tension: the fastest mode sits on the boundary (its share)"),
            m.modes[0].boundary_fraction,
            0.9,
        ));
        ratios.push(bulk.map_or(f64::NAN, |b| b.growth_rate / lattice_rate));
        rows.push(FreeBodyRow {
            side,
            particles: p.len(),
            fastest: m.modes[0].growth_rate,
            boundary_fraction: m.modes[0].boundary_fraction,
            bulk: bulk.map(|b| b.growth_rate),
        });
        if n + 1 == st.sides.len() {
            let mut panels: Vec<ModePanel> = m
                .modes
                .iter()
                .take(2)
                .map(|x| ModePanel {
                    caption: format!(
                        "boundary mode: γ = {:.4}, {:.0} % on the boundary",
                        x.growth_rate,
                        100.0 * x.boundary_fraction
                    ),
                    shape: x.shape.clone(),
                })
                .collect();
            if let Some(b) = bulk {
                panels.push(ModePanel {
                    caption: format!(
                        "bulk mode: γ = {:.4} ({:.3} of the lattice's)",
                        b.growth_rate,
                        b.growth_rate / lattice_rate
                    ),
                    shape: b.shape.clone(),
                });
            }
            figure = Some((p.x.clone(), panels));
        }
    }
    let last = ratios.last().copied().unwrap_or(f64::NAN);
    checks.push(Check::holds(
        "free bodies: the bulk mode's rate approaches the lattice's as the body grows",
        "rising, ≥ 0.95 at the largest side",
        ratios
            .iter()
            .map(|r| format!("{r:.4}"))
            .collect::<Vec<_>>()
            .join(" → "),
        ratios.windows(2).all(|w| w[1] > w[0]) && last >= 0.95,
    ));
    Ok(Study {
        data: FreeBodyData {
            stress: st.stress,
            lattice_rate,
            rows,
            figure,
        },
        checks,
    })
}

impl Artifacts for FreeBodyData {
    /// modes_free_body.png/.svg (the largest body's modes) and modes_free_body.md.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let lattice_rate = self.lattice_rate;
        let mut md = format!(
            "# Modes of free square bodies\n\nGenerated by `sphstab reproduce` from {} \
             (`sphstab modes SCENE`): cubic spline, h = Δx, s = {}, free boundaries. Boundary \
             particles have fewer than 90 % of the most neighbours. The periodic lattice's rate is \
             {lattice_rate:.6}.\n\n| side | particles | fastest γ | its share on the boundary | \
             fastest bulk γ (share < 0.3) | bulk / lattice |\n|---|---|---|---|---|---|\n",
            config::SHOWN,
            self.stress
        );
        for r in &self.rows {
            let _ = writeln!(
                md,
                "| {} | {} | {:.6} | {:.3} | {} | {} |",
                r.side,
                r.particles,
                r.fastest,
                r.boundary_fraction,
                r.bulk.map_or("-".into(), |b| format!("{b:.6}")),
                r.bulk
                    .map_or("-".into(), |b| format!("{:.4}", b / lattice_rate))
            );
        }
        let mut written = Vec::new();
        if let Some((positions, panels)) = &self.figure {
            let fig = ModesFigure {
                positions,
                dim: 2,
                panels: panels.clone(),
            };
            written.extend(save(&fig, &out.join("modes_free_body"))?);
        }
        let path = out.join("modes_free_body.md");
        write_atomic(&path, md.as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
