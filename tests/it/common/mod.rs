//! Helpers shared by the integration tests of the schemes and their linearisation.

#![allow(dead_code)]

use sphstab::kernel::Kernel;
use sphstab::lattice::Vec3;
use sphstab::scheme::LinearEos;
use sphstab::scheme::forces::{Cloud, Continuum, Interaction, Link};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{ArtificialStress, MomentumName};
use sphstab::solver::model::Model;
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::eigen::eigenvalues_faer;

pub mod binary;
pub mod lattice;

/// The crate's SplitMix64 ([`sphstab::random::SplitMix64`]), the test data's generator.
pub use sphstab::random::SplitMix64 as Rng;

/// A fluid model of docs/conventions.md's units (h = 1, c = 1, σ0 = s ρ0) with the given scheme.
pub fn fluid_model(kernel: Kernel, rho0: f64, s: f64, scheme: ShapeScheme) -> Model {
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: s * rho0,
    };
    Model {
        scheme,
        ..Model::fluid(kernel, 1.0, eos, sphstab::scheme::DensityForm::Summation)
    }
}

/// The continuum interaction of the same units.
pub fn continuum(
    kernel: &Kernel,
    rho0: f64,
    s: f64,
    scheme: ShapeScheme,
    artificial_stress: Option<ArtificialStress>,
) -> Interaction {
    Interaction::Continuum(Box::new(Continuum {
        kernel: kernel.clone(),
        h: 1.0,
        eos: LinearEos {
            c: 1.0,
            rho0,
            sigma0: s * rho0,
        },
        momentum: MomentumName::Symmetric,
        scheme,
        artificial_stress,
        reference: None,
        grad_h: None,
    }))
}

/// Links of every pair closer than `radius` (open boundaries, by brute force).
pub fn open_links(x: &[Vec3], radius: f64) -> Vec<Vec<Link>> {
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| {
                    let d: f64 = (0..3).map(|c| (x[i][c] - x[j][c]).powi(2)).sum();
                    j != i && d.sqrt() < radius
                })
                .map(|j| Link {
                    j: j as u32,
                    shift: [0.0; 3],
                })
                .collect()
        })
        .collect()
}

/// A cloud over positions, masses and links.
pub fn cloud<'a>(
    dim: usize,
    x: &'a [Vec3],
    m: &'a [f64],
    links: &'a [Vec<Link>],
) -> Cloud<'a, f64> {
    Cloud { dim, x, m, links }
}

/// The simulation of a free body `body` (the TOML lines of one `[[body]]` table) cut from a
/// square lattice of unit spacing with h = `h_over_dx`, cubic spline, a fluid of c = 1 under
/// stress 0.1, at its initial state.
pub fn free_body(body: &str, h_over_dx: f64) -> sphstab::solver::simulation::Simulation {
    let text = format!(
        "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = {h_over_dx:?}\n\n[[body]]\n{body}\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 1.0\n"
    );
    sphstab::scene::Scene::parse(&text, "free.toml")
        .unwrap()
        .start()
        .unwrap()
        .sim
}

/// The neighbour links of a periodic lattice block for `kernel` with h = 1.
pub fn block_links(
    block: &sphstab::solver::lattice_block::Block,
    kernel: &Kernel,
) -> Vec<Vec<Link>> {
    let nl = sphstab::solver::neighbours::NeighbourList::build_for(
        &block.particles,
        &block.domain,
        kernel,
        1.0,
    );
    sphstab::solver::simulation::links_of(&block.particles, &nl)
}

/// The spectrum of a periodic block of `cells` sites per axis, ascending, by Bloch's theorem:
/// the union of the lattice's closed-form D(k) spectra at stress s over the commensurate
/// wavevectors k_c = 2π m_c / cells, m_c = 0 … cells − 1 on each of the `dim` axes.
pub fn bloch_spectrum(closed: &LatticeDispersion, dim: usize, cells: usize, s: f64) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut spectrum = Vec::with_capacity(dim * cells.pow(dim as u32));
    for idx in 0..cells.pow(dim as u32) {
        let k: Vec3 = std::array::from_fn(|c| {
            if c < dim {
                tau * ((idx / cells.pow(c as u32)) % cells) as f64 / cells as f64
            } else {
                0.0
            }
        });
        spectrum.extend(eigenvalues_faer(&closed.modal(&k).at_stress(s), dim).unwrap());
    }
    spectrum.sort_by(f64::total_cmp);
    spectrum
}

/// A `.vtu` file read back with vtkio (an independent parser): its points and its point-data
/// arrays by name, each flattened (3 numbers per point for a vector, 9 for a tensor).
pub fn read_vtu(
    path: &std::path::Path,
) -> (Vec<Vec3>, std::collections::BTreeMap<String, Vec<f64>>) {
    let vtk = vtkio::Vtk::import(path).expect("a readable .vtu");
    let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("{}: not an unstructured grid", path.display());
    };
    let Some(vtkio::model::Piece::Inline(piece)) = pieces.into_iter().next() else {
        panic!("{}: no inline piece", path.display())
    };
    let points: Vec<f64> = piece.points.cast_into().expect("numeric points");
    let arrays = piece
        .data
        .point
        .into_iter()
        .filter_map(|a| match a {
            vtkio::model::Attribute::DataArray(d) => {
                Some((d.name, d.data.cast_into().expect("numeric point data")))
            }
            _ => None,
        })
        .collect();
    (
        points.chunks(3).map(|p| [p[0], p[1], p[2]]).collect(),
        arrays,
    )
}
