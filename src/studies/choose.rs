//! The chart to choose by (`sphstab choose`, [`crate::stability::choose`]): every scheme and
//! kernel on the chain, and SPH on the cubic lattices, stable in tension, stable in
//! compression and the largest stable Courant number against h/Δx; checked against truths
//! derived apart from the chart (docs/verification.md, "Choice chart").

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, json, linspace};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::choose::{ChartPanel, ChooseFigure};
use crate::plot::save;
use crate::stability::choose::{ChartScheme, ChartSpec, ChooseRow, DEFAULT_H_OVER_DX, choose};

/// The 3D lattices of the chart.
pub const LATTICES_3D: [LatticeName; 3] = [LatticeName::Sc, LatticeName::Bcc, LatticeName::Fcc];

/// The chart's rows.
#[derive(Clone, Debug)]
pub struct ChooseData {
    /// Every scheme × kernel × h/Δx on the chain.
    pub chain: Vec<ChooseRow>,
    /// SPH × kernel × h/Δx on sc, bcc and fcc.
    pub cubic: Vec<ChooseRow>,
}

/// The chain at h/Δx = 1.0, 1.05, …, 2.0 (21; quick: the 11 of `sphstab choose`), every
/// scheme and kernel; SPH on sc, bcc, fcc at h/Δx = 1.0, 1.25, …, 3.0 (9; quick: 1.5, 2.5); the
/// default stresses, k-samples and kick-drift-kick.
pub fn choose_chart(opts: &StudyOptions) -> Result<Study<ChooseData>, StudyError> {
    let chain_ratios = if opts.quick {
        DEFAULT_H_OVER_DX.to_vec()
    } else {
        linspace(1.0, 2.0, 21)
    };
    let chain = choose(&ChartSpec {
        h_over_dx: chain_ratios,
        ..ChartSpec::default()
    })
    .map_err(StudyError::failed("choice chart"))?;
    let cubic = choose(&ChartSpec {
        schemes: vec![ChartScheme::Sph],
        lattices: LATTICES_3D.to_vec(),
        h_over_dx: if opts.quick {
            vec![1.5, 2.5]
        } else {
            linspace(1.0, 3.0, 9)
        },
        ..ChartSpec::default()
    })
    .map_err(StudyError::failed("choice chart"))?;
    let data = ChooseData { chain, cubic };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

fn pick<'a>(
    rows: &'a [ChooseRow],
    f: impl Fn(&ChooseRow) -> bool + 'a,
) -> impl Iterator<Item = &'a ChooseRow> + 'a {
    rows.iter().filter(move |r| f(r))
}

fn is(r: &ChooseRow, scheme: ChartScheme, kernel: KernelName) -> bool {
    r.scheme == scheme && r.kernel == kernel.as_str()
}

/// The rows of the verification table (docs/verification.md, "Choice chart").
pub fn checks(d: &ChooseData) -> Vec<Check> {
    let mut out = Vec::new();
    // 1. Swegle, Hicks & Attaway (1995): the nearest-neighbour chain is unstable in tension
    //    where W''(Δx) > 0, past the cubic spline's inflection point q* = 2/3. For q in
    //    (2/3, 2) the odd shells within the support are n = 1 only (3q > 2), so
    //    b(π) = 8 (m/ρ0) W''(q) > 0 and a(π) = 0: ω²(π) = −s b(π) < 0 at every s > 0, the
    //    smallest tested tension included. q = 1/(h/Δx): h/Δx in (1/2, 3/2).
    let smallest = d.chain.first().map_or(0.0, |r| r.tension_tested[0]);
    let inside: Vec<&ChooseRow> = pick(&d.chain, |r| {
        is(r, ChartScheme::Sph, KernelName::CubicSpline) && r.spacing > 2.0 / 3.0 + 1e-12
    })
    .collect();
    let onset_ok = inside
        .iter()
        .filter(|r| r.tension_onset == Some(smallest))
        .count();
    out.push(Check::holds(
        "SPH, cubic spline, chain: unstable from the smallest tested tension wherever q = Δx/h \
         is in (2/3, 2) (Swegle, Hicks & Attaway 1995; b(π) = 8μW''(q) > 0 derived by hand)",
        format!("every row with h/Δx < 3/2 unstable from s = {smallest}"),
        format!("{onset_ok} of {}", inside.len()),
        onset_ok == inside.len() && !inside.is_empty(),
    ));
    // 2. Kick-drift-kick's limit θ_c = 2 over ω_max; at h/Δx = 1 the cubic spline chain has
    //    only nearest neighbours, W'(1) = (2/3)(−3/4) = −1/2, ρ0 = m(W(0) + 2W(1)) = 2/3 + 1/3
    //    = 1 with m = 1, so ω²(k) = 4 W'(1)² sin² k = sin² k at s = 0 and ω_max = 1 (k = π/2,
    //    a k-sample of N = 64): C_max = 2. Tolerance 1e-12: a few f64 operations.
    if let Some(r) = pick(&d.chain, |r| {
        is(r, ChartScheme::Sph, KernelName::CubicSpline) && r.h_over_dx == 1.0
    })
    .next()
    {
        out.push(Check::relative(
            "SPH, cubic spline, chain, h/Δx = 1: kick-drift-kick's largest stable Courant \
             number 2/ω_max with ω_max = 2μ|W'(Δx)| = 1 by hand",
            2.0,
            r.max_courant.unwrap_or(f64::NAN),
            1e-12,
        ));
    }
    // 3. The founding report: MLS is stable in tension (its area vectors sum to zero, so a
    //    uniform background stress exerts no force) and symmetrising it restores the
    //    instability; at h/Δx = 1 SPH and the symmetrised MLS are unstable in tension.
    let mls: Vec<&ChooseRow> = pick(&d.chain, |r| r.scheme == ChartScheme::Mls).collect();
    let mls_ok = mls.iter().filter(|r| r.stable_tension).count();
    out.push(Check::holds(
        "MLS is stable in tension on the chain at every kernel and h/Δx (Swegle's report)",
        "every row stable in tension",
        format!("{mls_ok} of {}", mls.len()),
        mls_ok == mls.len() && !mls.is_empty(),
    ));
    let sph_t = pick(&d.chain, |r| {
        r.scheme == ChartScheme::Sph && !r.stable_tension
    })
    .count();
    let sym_t = pick(&d.chain, |r| {
        r.scheme == ChartScheme::SymmetrisedMls && !r.stable_tension
    })
    .count();
    out.push(Check::holds(
        "SPH and the symmetrised MLS have the tensile instability on the chain (Swegle's \
         report: symmetrising MLS restores it)",
        "some rows of each unstable in tension",
        format!("SPH {sph_t}, symmetrised MLS {sym_t} rows"),
        sph_t > 0 && sym_t > 0,
    ));
    // 4. Dehnen & Aly (2012): Wendland kernels do not pair (their Fourier transforms are
    //    non-negative); B-splines pair once h/Δx is large. Pairing is the longitudinal branch
    //    on the cubic lattices' symmetry lines (the pairing chart's definition).
    let wendland: Vec<&ChooseRow> = pick(&d.cubic, |r| {
        [KernelName::WendlandC4, KernelName::WendlandC6]
            .iter()
            .any(|k| r.kernel == k.as_str())
    })
    .collect();
    let w_bad = wendland.iter().filter(|r| r.pairing != Some(false)).count();
    out.push(Check::holds(
        "SPH on sc, bcc, fcc: Wendland C4 and C6 do not pair under compression at any tested \
         h/Δx (Dehnen & Aly 2012)",
        "0 rows pair",
        format!("{w_bad} of {} pair", wendland.len()),
        w_bad == 0 && !wendland.is_empty(),
    ));
    let cubic_high: Vec<&ChooseRow> = pick(&d.cubic, |r| {
        r.kernel == KernelName::CubicSpline.as_str() && r.h_over_dx >= 2.0
    })
    .collect();
    let c_bad = cubic_high
        .iter()
        .filter(|r| r.pairing == Some(true))
        .count();
    out.push(Check::holds(
        "SPH on sc, bcc, fcc: the cubic spline pairs under compression at h/Δx ≥ 2 (Dehnen & \
         Aly 2012)",
        "every row pairs",
        format!("{c_bad} of {}", cubic_high.len()),
        c_bad == cubic_high.len() && !cubic_high.is_empty(),
    ));
    out
}

/// A panel's columns (the distinct h/Δx), cells (one per key and column) and row labels;
/// a key is (scheme or lattice, kernel, label).
#[allow(clippy::type_complexity)]
fn grid(
    rows: &[ChooseRow],
    keys: Vec<(String, String, String)>,
) -> (Vec<f64>, Vec<Vec<Option<&ChooseRow>>>, Vec<String>) {
    let mut cols: Vec<f64> = rows.iter().map(|r| r.h_over_dx).collect();
    cols.sort_by(f64::total_cmp);
    cols.dedup();
    let cells = keys
        .iter()
        .map(|(a, b, _)| {
            cols.iter()
                .map(|&c| {
                    rows.iter().find(|r| {
                        (r.scheme.as_str() == a || r.lattice == *a)
                            && r.kernel == *b
                            && r.h_over_dx == c
                    })
                })
                .collect()
        })
        .collect();
    (cols, cells, keys.into_iter().map(|k| k.2).collect())
}

impl ChooseData {
    fn panels(&self) -> Vec<ChartPanel<'_>> {
        let chain_keys = ChartScheme::ALL
            .iter()
            .flat_map(|s| {
                KernelName::ALL
                    .iter()
                    .map(move |k| (s.to_string(), k.to_string(), format!("{s} · {k}")))
            })
            .collect();
        let cubic_keys = LATTICES_3D
            .iter()
            .flat_map(|l| {
                KernelName::ALL
                    .iter()
                    .map(move |k| (l.to_string(), k.to_string(), format!("{l} · {k}")))
            })
            .collect();
        let (c1, cells1, rows1) = grid(&self.chain, chain_keys);
        let (c2, cells2, rows2) = grid(&self.cubic, cubic_keys);
        vec![
            ChartPanel {
                title: "chain: scheme · kernel".into(),
                rows: rows1,
                columns: c1,
                cells: cells1,
            },
            ChartPanel {
                title: "SPH in 3D: lattice · kernel".into(),
                rows: rows2,
                columns: c2,
                cells: cells2,
            },
        ]
    }
}

impl Artifacts for ChooseData {
    /// choose_chart.png/.svg and data/choose_chart.json (every row).
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let (t, c) = self.chain.first().map_or((f64::NAN, f64::NAN), |r| {
            (r.tension_tested[3], r.compression_tested[3])
        });
        let title = format!(
            "choice chart: tension probed at s = {t}/1000 … {t}, compression at s = {c}/1000 … {c}; \
             kick-drift-kick"
        );
        let mut written = save(
            &ChooseFigure::new(title, self.panels()),
            &out.join("choose_chart"),
        )?;
        let all: Vec<&ChooseRow> = self.chain.iter().chain(&self.cubic).collect();
        let path = out.join("data").join("choose_chart.json");
        write_atomic(&path, json(&all).as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
