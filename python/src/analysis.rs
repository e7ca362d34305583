//! The lattice analysis: `dispersion` (many wavevectors at once), `onset`, `growth_map`.

use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use sphstab::kernel::Kernel;
use sphstab::lattice::Lattice;
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{DensityDiffusion, DiffusionForm};
use sphstab::stability::dispersion_report::{
    Density, DispersionPoint, Form, Method, Subject, dispersion_report,
};
use sphstab::stability::eigen::Branch;
use sphstab::stability::map::{MapError, MapSpec};
use sphstab::stability::onset::{OnsetError, onset_report};

use crate::args::{self, bad, choice, limit, maybe_choice, maybe_number, number};
use crate::{convert, progress};

/// The keys of a dispersion report that vary with the wavevector (the others echo inputs).
pub const PER_K: &[&str] = &[
    "k",
    "omega2",
    "omega2_imag",
    "growth_rate",
    "damping_rate",
    "frequency",
    "amplification",
    "growth_per_step",
    "stable_dt",
    "stable_dt_damped",
    "mode_kind",
];

/// The dimension of the lattice `name` (the number of components of its wavevectors).
#[pyfunction]
pub fn lattice_dim(name: &str) -> PyResult<usize> {
    Ok(Lattice::new(args::lattice(name)?).dim())
}

/// ω² and the rest of `sphstab dispersion --format json` at each row of `k` (shape `(n, d)`,
/// units 1/Δx), stacked along the first axis (`omega2` `(n, d)`, `growth_rate` `(n,)`, ...).
#[pyfunction]
#[pyo3(signature = (
    k, *, kernel=None, kernel_file=None, lattice="chain", spacing, stress=0.0,
    form="symmetric", density="summation", dt=None, integrator="kick-drift-kick",
    viscosity=None, method=None, scheme="sph", artificial_stress=None, potential=None,
    density_diffusion=None, diffusion_form="antuono", transport_velocity=None,
    smoothing="fixed", hourglass=None, constitutive=None, poisson_ratio=None
))]
#[allow(clippy::too_many_arguments)]
pub fn dispersion<'py>(
    py: Python<'py>,
    k: PyReadonlyArray2<'py, f64>,
    kernel: Option<&str>,
    kernel_file: Option<&str>,
    lattice: &str,
    spacing: f64,
    stress: f64,
    form: &str,
    density: &str,
    dt: Option<f64>,
    integrator: &str,
    viscosity: Option<f64>,
    method: Option<&str>,
    scheme: &str,
    artificial_stress: Option<(f64, Option<u32>)>,
    potential: Option<&str>,
    density_diffusion: Option<f64>,
    diffusion_form: &str,
    transport_velocity: Option<f64>,
    smoothing: &str,
    hourglass: Option<f64>,
    constitutive: Option<&str>,
    poisson_ratio: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let lattice = Lattice::new(args::lattice(lattice)?);
    let diffusion_form: DiffusionForm = choice("diffusion_form", diffusion_form)?;
    let diffusion = maybe_number(
        "density_diffusion",
        density_diffusion,
        sphstab::limits::density_diffusion,
    )?
    .map(|delta| DensityDiffusion {
        delta,
        form: diffusion_form,
    });
    let potential =
        maybe_choice::<sphstab::scheme::potential::PotentialName>("potential", potential)?;
    let kernel = match (kernel, kernel_file, potential) {
        (None, None, Some(_)) => None,
        (_, _, Some(_)) => return Err(bad("give kernel= or potential=, not both")),
        (k, f, None) => Some(Kernel::new(args::kernel(k, f)?, lattice.dim()).map_err(bad)?),
    };
    let scheme: ShapeScheme = choice("scheme", scheme)?;
    let total_lagrangian = total_lagrangian_choice(scheme, hourglass, constitutive, poisson_ratio)?;
    let artificial_stress = args::artificial_stress(artificial_stress)?;
    let subject = match (&kernel, potential) {
        (Some(kernel), _) => Subject::Kernel {
            kernel,
            scheme,
            artificial_stress,
        },
        (None, Some(p)) => Subject::Potential(p),
        (None, None) => unreachable!("a kernel or a potential was required above"),
    };
    let ks = k.as_array();
    let rows: Vec<Vec<f64>> = ks.rows().into_iter().map(|r| r.to_vec()).collect();
    for r in &rows {
        let text = r.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        sphstab::limits::wavevector(&text).map_err(|e| bad(format!("k=[{text}]: {e}")))?;
    }
    let template = DispersionPoint {
        subject,
        lattice: &lattice,
        spacing: number("spacing", spacing, sphstab::limits::spacing)?,
        stress: number("stress", stress, sphstab::limits::stress)?,
        k: rows.first().cloned().unwrap_or_default(),
        form: choice::<Form>("form", form)?,
        density: choice::<Density>("density", density)?,
        dt: maybe_number("dt", dt, sphstab::limits::time_step)?,
        integrator: args::integrator(integrator)?,
        viscosity: maybe_number("viscosity", viscosity, sphstab::limits::viscosity)?,
        diffusion,
        transport: maybe_number(
            "transport_velocity",
            transport_velocity,
            sphstab::limits::background_pressure,
        )?,
        smoothing: choice("smoothing", smoothing)?,
        total_lagrangian,
    };
    let method = template
        .checked_method(maybe_choice::<Method>("method", method)?, false)
        .map_err(limit)?;
    let reports = py.detach(|| {
        rows.into_par_iter()
            .map(|k| {
                let p = DispersionPoint {
                    k,
                    ..template.clone()
                };
                dispersion_report(&p, method).map(|r| serde_json::to_value(r).expect("plain data"))
            })
            .collect::<Result<Vec<_>, _>>()
    });
    let reports = reports.map_err(bad)?;
    convert::stacked(py, &reports, PER_K)
}

/// `hourglass=`, `constitutive=` and `poisson_ratio=` of `scheme="total-lagrangian"` (each
/// refused with another scheme), with the CLI's defaults and ranges.
fn total_lagrangian_choice(
    scheme: ShapeScheme,
    hourglass: Option<f64>,
    constitutive: Option<&str>,
    poisson_ratio: Option<f64>,
) -> PyResult<sphstab::stability::total_lagrangian::TotalLagrangianChoice> {
    let given = [
        (hourglass.is_some(), "hourglass"),
        (constitutive.is_some(), "constitutive"),
        (poisson_ratio.is_some(), "poisson_ratio"),
    ];
    if scheme != ShapeScheme::TotalLagrangian
        && let Some((_, name)) = given.iter().find(|g| g.0)
    {
        return Err(bad(format!(
            "{name}= applies to scheme=\"total-lagrangian\" (the scheme is \"{scheme}\")"
        )));
    }
    let d = sphstab::stability::total_lagrangian::TotalLagrangianChoice::default();
    Ok(
        sphstab::stability::total_lagrangian::TotalLagrangianChoice {
            hourglass: maybe_number("hourglass", hourglass, sphstab::limits::hourglass)?
                .unwrap_or(d.hourglass),
            law: maybe_choice("constitutive", constitutive)?.unwrap_or(d.law),
            poisson_ratio: maybe_number(
                "poisson_ratio",
                poisson_ratio,
                sphstab::limits::poisson_ratio,
            )?
            .unwrap_or(d.poisson_ratio),
        },
    )
}

/// The onset intervals of `kernel` on the chain over `interval` (default (1/4, support)) as
/// `sphstab onset --format json`, and with `spacing` (an increasing array) the critical stresses
/// there.
#[pyfunction]
#[pyo3(signature = (kernel=None, *, kernel_file=None, lattice="chain", interval=None, spacing=None))]
pub fn onset<'py>(
    py: Python<'py>,
    kernel: Option<&str>,
    kernel_file: Option<&str>,
    lattice: &str,
    interval: Option<(f64, f64)>,
    spacing: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let l = args::lattice(lattice)?;
    if l != sphstab::lattice::LatticeName::Chain {
        return Err(bad(format!(
            "onset is available for lattice=\"chain\" only (got {l})"
        )));
    }
    let kernel = Kernel::new(args::kernel(kernel, kernel_file)?, 1).map_err(bad)?;
    let curve: Option<Vec<f64>> = spacing.map(|s| s.as_array().to_vec());
    if let Some(c) = &curve {
        for &q in c {
            number("spacing", q, sphstab::limits::spacing)?;
        }
    }
    let (lo, hi) = match (interval, &curve) {
        (Some(i), _) => i,
        (None, Some(c)) if c.len() >= 2 => (c[0], c[c.len() - 1]),
        _ => (0.25, kernel.support()),
    };
    number("interval[0]", lo, sphstab::limits::spacing)?;
    number("interval[1]", hi, sphstab::limits::spacing)?;
    let r = py
        .detach(|| onset_report(&kernel, lo, hi, curve.as_deref()))
        .map_err(|e| match e {
            OnsetError::Empty { lo, hi } => {
                bad(format!("interval=({lo}, {hi}) is empty (expected lo < hi)"))
            }
            e => bad(e),
        })?;
    convert::report(py, &r)
}

/// The growth-rate map of `kernels` × `spacing` × `stress` on `lattice`, each cell the largest
/// growth rate over the k-sample set of resolution `k_samples`: arrays indexed (kernel,
/// spacing, stress), with the argmax wavevector `k` (…, d) and `omega2_min`.
#[pyfunction]
#[pyo3(signature = (kernels, *, lattice="chain", spacing, stress, k_samples=64, branch="all", progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn growth_map<'py>(
    py: Python<'py>,
    kernels: Vec<String>,
    lattice: &str,
    spacing: PyReadonlyArray1<'py, f64>,
    stress: PyReadonlyArray1<'py, f64>,
    k_samples: u32,
    branch: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let l = args::lattice(lattice)?;
    let names = kernels
        .iter()
        .map(|k| args::kernel(Some(k), None))
        .collect::<PyResult<Vec<_>>>()?;
    if names.is_empty() {
        return Err(bad("kernels= is empty: name at least one kernel"));
    }
    let spacings = spacing.as_array().to_vec();
    let stresses = stress.as_array().to_vec();
    if spacings.is_empty() || stresses.is_empty() {
        return Err(bad("spacing= and stress= need at least one value each"));
    }
    for &q in &spacings {
        number("spacing", q, sphstab::limits::spacing)?;
    }
    for &s in &stresses {
        number("stress", s, sphstab::limits::stress)?;
    }
    if !(1..=4096).contains(&k_samples) {
        return Err(bad(format!(
            "k_samples={k_samples} is out of range (expected 1..=4096)"
        )));
    }
    let spec = MapSpec {
        kernels: names.clone(),
        lattice: l,
        spacings: spacings.clone(),
        stresses: stresses.clone(),
        k_samples: k_samples as usize,
        branch: choice::<Branch>("branch", branch)?,
        diffusion: None,
        transport: None,
        smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    };
    spec.check_inputs().map_err(limit)?;
    let cells = progress::run(py, progress, |p| {
        sphstab::stability::map::growth_map(&spec, p)
    })?
    .map_err(|e| match e {
        MapError::Stopped => pyo3::exceptions::PyKeyboardInterrupt::new_err("map stopped"),
        e => bad(e),
    })?;
    let (nk, nq, ns, d) = (names.len(), spacings.len(), stresses.len(), l.dim());
    let growth: Vec<f64> = cells.iter().map(|c| c.growth_rate).collect();
    let omega2: Vec<f64> = cells.iter().map(|c| c.omega2_min).collect();
    let kv: Vec<f64> = cells.iter().flat_map(|c| c.k[..d].to_vec()).collect();
    let out = PyDict::new(py);
    out.set_item("kernel", kernels)?;
    out.set_item("lattice", l.to_string())?;
    out.set_item("spacing", spacings.into_pyarray(py))?;
    out.set_item("stress", stresses.into_pyarray(py))?;
    out.set_item("k_samples", k_samples)?;
    out.set_item(
        "growth_rate",
        growth.into_pyarray(py).reshape([nk, nq, ns])?,
    )?;
    out.set_item("omega2_min", omega2.into_pyarray(py).reshape([nk, nq, ns])?)?;
    out.set_item("k", kv.into_pyarray(py).reshape([nk, nq, ns, d])?)?;
    Ok(out)
}
