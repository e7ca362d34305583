//! The sparse path of `sphstab modes` (shifted subspace iteration on the sparse mass-weighted
//! matrix): against a closed-form spectrum with exact degeneracies, against Bloch's lattice
//! spectra on periodic blocks, and against the dense path on free bodies.

use crate::common;

use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::linalg::sparse::{
    Certificate, SPARSE_TOLERANCE, SymmetricSparse, eigenvalues_below, lowest_sparse_eigenpairs,
};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::simulation::links_of;
use sphstab::stability::configuration::{dynamical_matrix, modes};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::regions::regions;
use sphstab::stability::sparse_modes::sparse_modes;

/// The five-point Laplacian of an `a × b` grid with Dirichlet ends, minus `c`: eigenvalues
/// `4 sin²(πi/(2(a+1))) + 4 sin²(πj/(2(b+1))) − c` with eigenvectors
/// `sin(πir/(a+1)) sin(πjs/(b+1))`, exactly degenerate in pairs (i, j), (j, i) when a = b.
fn grid_laplacian(a: usize, b: usize, c: f64) -> SymmetricSparse {
    SymmetricSparse::from_entries(a * b, grid_entries(a, b, c))
}

/// The entries (row, column, value) of [`grid_laplacian`].
fn grid_entries(a: usize, b: usize, c: f64) -> Vec<(usize, usize, f64)> {
    let at = |r: usize, s: usize| r + a * s;
    let mut entries = Vec::new();
    for s in 0..b {
        for r in 0..a {
            entries.push((at(r, s), at(r, s), 4.0 - c));
            if r + 1 < a {
                entries.push((at(r, s), at(r + 1, s), -1.0));
                entries.push((at(r + 1, s), at(r, s), -1.0));
            }
            if s + 1 < b {
                entries.push((at(r, s), at(r, s + 1), -1.0));
                entries.push((at(r, s + 1), at(r, s), -1.0));
            }
        }
    }
    entries
}

/// On the 30 × 30 grid Laplacian shifted to a negative low end (c = 0.3), the 7 lowest
/// eigenvalues (three exactly degenerate pairs and the cut through a fourth) are the closed
/// form's within `tol ‖S‖_G` (each Ritz value lies within its residual of an eigenvalue, and
/// the residuals are below `tol ‖S‖_G`), each vector lies in its closed-form eigenspace within
/// `‖r‖/gap` (Davis–Kahan; the gap to the rest of the spectrum is ≥ 0.015 here, so 1e-8), the
/// vectors are orthonormal to 1e-13, and the final shift is below the lowest eigenvalue.
#[test]
fn the_sparse_path_finds_the_closed_form_spectrum_with_its_degeneracies() {
    let (a, c) = (30usize, 0.3);
    let s = grid_laplacian(a, a, c);
    let count = 7;
    let found = lowest_sparse_eigenpairs(&s, count, &|_, _| {}).unwrap();
    let mu = |i: usize| {
        4.0 * (std::f64::consts::PI * i as f64 / (2.0 * (a + 1) as f64))
            .sin()
            .powi(2)
    };
    let mut exact: Vec<(f64, usize, usize)> = (1..=a)
        .flat_map(|i| (1..=a).map(move |j| (mu(i) + mu(j) - c, i, j)))
        .collect();
    exact.sort_by(|x, y| x.0.total_cmp(&y.0));
    let norm = 8.0 + c;
    eprintln!(
        "{} iterations, {} factorisations, residual {:e}, shift {}",
        found.iterations, found.factorisations, found.residual, found.shift
    );
    assert!(found.residual <= SPARSE_TOLERANCE);
    assert!(found.shift < exact[0].0, "shift {} above λ₁", found.shift);
    let n = a * a;
    for k in 0..count {
        let err = (found.values[k] - exact[k].0).abs();
        assert!(err <= SPARSE_TOLERANCE * norm, "λ_{k}: {err:e}");
        // The closed-form eigenspace of λ_k (every (i, j) with that eigenvalue).
        let space: Vec<Vec<f64>> = exact
            .iter()
            .filter(|e| (e.0 - exact[k].0).abs() < 1e-12)
            .map(|&(_, i, j)| {
                let v: Vec<f64> = (0..n)
                    .map(|p| {
                        let (r, s) = ((p % a + 1) as f64, (p / a + 1) as f64);
                        let h = std::f64::consts::PI / (a + 1) as f64;
                        (h * i as f64 * r).sin() * (h * j as f64 * s).sin()
                    })
                    .collect();
                let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                v.into_iter().map(|x| x / len).collect()
            })
            .collect();
        let x = found.vectors.col(k);
        // ‖x − P x‖ with P the projector on the space (its vectors are orthonormal: distinct
        // (i, j)).
        let mut rest: Vec<f64> = x.iter().copied().collect();
        for v in &space {
            let d: f64 = v.iter().zip(x.iter()).map(|(p, q)| p * q).sum();
            for (r, p) in rest.iter_mut().zip(v) {
                *r -= d * p;
            }
        }
        let off = rest.iter().map(|r| r * r).sum::<f64>().sqrt();
        eprintln!(
            "λ_{k} = {} (multiplicity {}): off {off:e}",
            found.values[k],
            space.len()
        );
        assert!(off <= 1e-8, "vector {k} leaves its eigenspace by {off:e}");
        for l in 0..=k {
            let d: f64 = x
                .iter()
                .zip(found.vectors.col(l).iter())
                .map(|(p, q)| p * q)
                .sum();
            let want = if l == k { 1.0 } else { 0.0 };
            assert!((d - want).abs() <= 1e-13, "⟨x_{k}, x_{l}⟩ = {d}");
        }
    }
}

/// The offsets within `radius` of the origin on the integer lattice (the origin excluded).
fn offsets(radius: f64) -> Vec<[i64; 3]> {
    let k = radius.floor() as i64;
    let mut out = Vec::new();
    for x in -k..=k {
        for y in -k..=k {
            for z in -k..=k {
                let d2 = (x * x + y * y + z * z) as f64;
                if d2 > 0.0 && d2 < radius * radius {
                    out.push([x, y, z]);
                }
            }
        }
    }
    out
}

/// The graph Laplacian of a periodic `a³` lattice whose sites are coupled to every site within
/// `radius` (as SPH couples a particle to those within its support), minus `c`: eigenvalues
/// `Σ_d 2 sin²(k·d/2) − c` over the offsets d, k = 2π(m₁, m₂, m₃)/a (Bloch).
fn wide_periodic_laplacian(a: usize, radius: f64, c: f64) -> SymmetricSparse {
    let n = a as i64;
    let at = |x: i64, y: i64, z: i64| {
        (x.rem_euclid(n) + n * (y.rem_euclid(n) + n * z.rem_euclid(n))) as usize
    };
    let d = offsets(radius);
    let mut entries = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let r = at(x, y, z);
                entries.push((r, r, d.len() as f64 - c));
                for o in &d {
                    entries.push((r, at(x + o[0], y + o[1], z + o[2]), -1.0));
                }
            }
        }
    }
    SymmetricSparse::from_entries(a * a * a, entries)
}

/// On a periodic 16³ lattice coupled within 2.6 spacings (4096 unknowns, 80 couplings each)
/// the 7 lowest eigenvalues (k = 0 and the six k = 2π/16 along ±x, ±y, ±z) are Bloch's within
/// `tol ‖S‖_G`, proven by the inertia count.
#[test]
fn a_wide_periodic_laplacians_lowest_eigenvalues_are_blochs() {
    let (a, radius, c) = (16usize, 2.6, 0.05);
    let s = wide_periodic_laplacian(a, radius, c);
    let found = lowest_sparse_eigenpairs(&s, 7, &|_, _| {}).unwrap();
    let h = 2.0 * std::f64::consts::PI / a as f64;
    let first = offsets(radius)
        .iter()
        .map(|o| 2.0 * (0.5 * h * o[0] as f64).sin().powi(2))
        .sum::<f64>();
    let exact = [
        -c,
        first - c,
        first - c,
        first - c,
        first - c,
        first - c,
        first - c,
    ];
    let norm = 2.0 * offsets(radius).len() as f64 + c;
    for (k, (got, want)) in found.values.iter().zip(exact).enumerate() {
        assert!(
            (got - want).abs() <= SPARSE_TOLERANCE * norm,
            "λ_{k}: {got} against {want}"
        );
    }
    assert!(
        matches!(
            found.certificate,
            Certificate::Proven {
                below: 7,
                tied: 0,
                ..
            }
        ),
        "{:?}",
        found.certificate
    );
}

/// A periodic block's lowest ω² by the sparse path are the lowest of the union of the
/// closed-form lattice spectra over the commensurate wavevectors (Bloch), to 1e-9 of the
/// largest ω² as on the dense path: a chain of 400 sites and a 40 × 40 square block in tension,
/// whose lowest modes come in degenerate pairs (±k) and quartets (the square's symmetry).
#[test]
fn the_sparse_path_on_periodic_blocks_gives_the_lattice_spectrum() {
    for (lat, q, cells, top) in [
        (LatticeName::Chain, 0.8, 400usize, 6),
        (LatticeName::Square, 0.9, 40, 10),
    ] {
        let lattice = Lattice::new(lat);
        let dim = lattice.dim();
        let kernel = Kernel::new(KernelName::CubicSpline, dim).unwrap();
        let closed = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
        let stress = 0.2;
        let block = periodic_block(lat, [cells; 3], q);
        let links = common::block_links(&block, &kernel);
        let model = common::fluid_model(kernel.clone(), closed.rho0(), stress, ShapeScheme::Sph);
        let (m, eigen) = sparse_modes(
            &model.interaction(),
            block.particles.cloud(&links),
            &regions(&block.particles.x, &links),
            top,
            &|_, _| {},
        )
        .unwrap();
        let expected = common::bloch_spectrum(&closed, dim, cells, stress);
        let scale = expected.iter().fold(0.0f64, |x, y| x.max(y.abs()));
        assert_eq!(m.omega2.len(), top);
        let worst = expected
            .iter()
            .zip(&m.omega2)
            .fold(0.0f64, |w, (e, g)| w.max((e - g).abs()));
        eprintln!(
            "{lat}: lowest {:?}, worst {worst:e} of {scale:e} ({} iterations)",
            &m.omega2, eigen.iterations
        );
        assert!(worst < 1e-9 * scale, "{lat}: {worst:e}");
        assert!(m.self_adjoint && m.asymmetry <= 1e-12);
        // The certificate's count is the closed-form count below its cut, and takes in the
        // whole degenerate set the cut is just above.
        let Certificate::Proven { cut, below, .. } = eigen.certificate else {
            panic!("{lat}: {:?}", eigen.certificate)
        };
        assert_eq!(
            below,
            expected.iter().filter(|&&e| e < cut).count(),
            "{lat}"
        );
        assert!(below >= top, "{lat}: {below} below {cut}");
    }
}

/// The inertia count of the sparse LDLᵀ is exact on the 30 × 30 grid Laplacian (c = 0.3): at a
/// cut midway between consecutive distinct closed-form eigenvalues (|gap| ≥ 1e-3 here, far
/// above round-off), it returns the closed-form number below, from the lowest few (where the
/// sparse path cuts) to a fifth into the spectrum.
#[test]
fn the_inertia_counts_the_closed_form_eigenvalues_below_a_cut() {
    let (a, c) = (30usize, 0.3);
    let s = grid_laplacian(a, a, c);
    let mu = |i: usize| {
        4.0 * (std::f64::consts::PI * i as f64 / (2.0 * (a + 1) as f64))
            .sin()
            .powi(2)
    };
    let mut exact: Vec<f64> = (1..=a)
        .flat_map(|i| (1..=a).map(move |j| mu(i) + mu(j) - c))
        .collect();
    exact.sort_by(f64::total_cmp);
    let mut checked = 0;
    for k in [1usize, 2, 3, 5, 8, 13, 30, 60, 120, 180] {
        let (below_cut, above_cut) = (exact[k - 1], exact[k]);
        if above_cut - below_cut < 1e-3 {
            continue;
        }
        let cut = 0.5 * (below_cut + above_cut);
        let counted = eigenvalues_below(&s, cut).unwrap();
        assert_eq!(counted, Some(k), "cut {cut} between λ_{k} and λ_{}", k + 1);
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} cuts checked");
}

/// Where the LDLᵀ without pivoting breaks down, the count is refused rather than guessed:
/// S = [[c, 1], [1, c]] at the cut c has a zero diagonal, so the first pivot is zero (its
/// eigenvalues c ± 1 put one below the cut, which a pivoting factorisation would find).
#[test]
fn the_inertia_is_refused_where_the_factorisation_breaks_down() {
    let c = 0.5;
    let s = SymmetricSparse::from_entries(2, vec![(0, 0, c), (1, 1, c), (0, 1, 1.0), (1, 0, 1.0)]);
    assert_eq!(eigenvalues_below(&s, c).unwrap(), None);
    assert_eq!(eigenvalues_below(&s, c + 1.5).unwrap(), Some(2));
    assert_eq!(eigenvalues_below(&s, c - 1.5).unwrap(), Some(0));
}

/// An eigenvalue of multiplicity 20 below the rest (−1 on 20 isolated unknowns, beside a
/// 10 × 10 grid Laplacian whose eigenvalues are ≥ 0), asked for once and 9 times: the block
/// (count + max(count, 8) vectors) holds fewer than 20 of them, the inertia counts 20 below the
/// cut above −1 and none below the cut under it, so the certificate proves nothing missed
/// with all 20 tied at the reported value, −1 to the tolerance.
#[test]
fn a_degenerate_set_larger_than_the_block_is_proven_tied() {
    let n = 100;
    let mut entries = grid_entries(10, 10, 0.0);
    entries.extend((n..n + 20).map(|r| (r, r, -1.0)));
    let s = SymmetricSparse::from_entries(n + 20, entries);
    for count in [1, 9] {
        let found = lowest_sparse_eigenpairs(&s, count, &|_, _| {}).unwrap();
        for v in &found.values {
            assert!((v + 1.0).abs() <= SPARSE_TOLERANCE * 9.0, "{count}: {v}");
        }
        let Certificate::Proven { cut, below, tied } = found.certificate else {
            panic!("{count}: {:?}", found.certificate)
        };
        assert_eq!((below, tied), (0, 20), "{count}");
        assert!(cut < -1.0, "{count}: cut {cut}");
    }
}

/// On free bodies in tension, the sparse path and the dense one give the same lowest ω²
/// within `tol ‖S‖_G` of each other (the sparse path's residual bound, plus the dense path's
/// error `8nε‖A‖`) and the same shapes, up to sign, where a mode is separated by a gap:
/// within `4 tol ‖S‖_G / gap` (Davis–Kahan on the mass-weighted vectors; the particles'
/// masses are equal, so the map to displacements is a scaling). A 12 × 9 rectangle, and a
/// 10 × 10 square whose symmetry makes some of its modes exactly degenerate.
#[test]
fn the_sparse_path_agrees_with_the_dense_one_on_free_bodies() {
    for (side, few) in [("12.0, 9.0", 6), ("10.0, 10.0", 8)] {
        let sim = common::free_body(
            &format!("shape = \"box\"\nlo = [0.0, 0.0]\nhi = [{side}]"),
            1.3,
        );
        let p = &sim.particles;
        let links = links_of(p, &sim.neighbours());
        let inter = sim.model.interaction();
        let a = dynamical_matrix(&inter, 2, &p.x, &p.m, &links).unwrap();
        let sites = regions(&p.x, &links);
        let dense = modes(&a, 2, &p.m, &sites, a.nrows()).unwrap();
        let (sparse, eigen) =
            sparse_modes(&inter, p.cloud(&links), &sites, few, &|_, _| {}).unwrap();
        assert_eq!(sparse.modes.len(), few);
        let norm = dense.omega2.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let tol =
            SPARSE_TOLERANCE * eigen.norm_bound + 8.0 * a.nrows() as f64 * f64::EPSILON * norm;
        let mut degenerate = 0;
        for (k, (s, d)) in sparse.modes.iter().zip(&dense.modes).enumerate() {
            assert!(
                (s.omega2 - d.omega2).abs() <= tol,
                "{side}, mode {k}: {} vs {}",
                s.omega2,
                d.omega2
            );
            let gap = dense
                .omega2
                .iter()
                .enumerate()
                .filter(|&(m, _)| m != k)
                .map(|(_, w)| (w - d.omega2).abs())
                .fold(f64::INFINITY, f64::min);
            if gap <= 1e-9 * norm {
                degenerate += 1;
                continue;
            }
            let dot: f64 = s
                .shape
                .iter()
                .zip(&d.shape)
                .map(|(u, v)| u[0] * v[0] + u[1] * v[1])
                .sum();
            let err = s
                .shape
                .iter()
                .zip(&d.shape)
                .flat_map(|(u, v)| (0..2).map(move |c| (u[c] - dot.signum() * v[c]).abs()))
                .fold(0.0, f64::max);
            eprintln!(
                "{side}, mode {k}: ω² {} gap {gap:e} shape {err:e}",
                s.omega2
            );
            assert!(err <= 4.0 * tol / gap, "{side}, mode {k}: {err:e}");
        }
        eprintln!(
            "{side}: {degenerate} degenerate, {} iterations, {} factorisations",
            eigen.iterations, eigen.factorisations
        );
        if side.starts_with("10.0") {
            assert!(degenerate >= 2, "the square's symmetric pairs");
        }
    }
}
