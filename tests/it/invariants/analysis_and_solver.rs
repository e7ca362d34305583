//! Analysis = solver.

use super::dynamical_matrix::{block_magnitude, linearised_round_off};
use super::*;

/// Interior breakpoints and support of each kernel's radial function (docs/conventions.md's table;
/// the Gaussian's truncation at 3h, where W jumps by e⁻⁹).
fn breakpoints(name: KernelName) -> &'static [f64] {
    match name {
        KernelName::CubicSpline => &[1.0, 2.0],
        KernelName::QuarticSpline => &[0.5, 1.5, 2.5],
        KernelName::QuinticSpline => &[1.0, 2.0, 3.0],
        KernelName::Gaussian => &[3.0],
        _ => &[2.0],
    }
}

/// The smallest distance of a lattice pair distance `|R| q` from a breakpoint.
fn breakpoint_clearance(name: KernelName, lattice: LatticeName, q: f64) -> f64 {
    let support = *breakpoints(name).last().expect("a support");
    shell(lattice, (support + 0.5) / q)
        .iter()
        .flat_map(|r| {
            breakpoints(name)
                .iter()
                .map(move |b| (norm(r) * q - b).abs())
        })
        .fold(f64::INFINITY, f64::min)
}

/// Amplitude δ of the seeded mode, relative to Δx.
const FD_STEP: f64 = 1e-5;

/// The response of the solver's accelerations to the mode, `∂a_j/∂δ` at δ = 0 for every
/// particle j of the block, by central differences `C(h) = (a_j(+h) − a_j(−h))/(2h)` at
/// h = δ and 2δ combined as `(4 C(δ) − C(2δ))/3`, which cancels the O(δ²) truncation term
/// (large for the MLS schemes, whose matrix inverses have large third derivatives: their plain
/// central differences at δ = 1e-5 Δx err by up to 3e-8 of the Jacobian's magnitude, falling
/// as δ² down to δ ≈ 3e-6 Δx, where round-off takes over). What remains is O(δ⁴) and the
/// round-off of the accelerations amplified by `(4/3 + 1/6)/δ ≈ 1.5/δ`.
fn mode_response(
    m: &sphstab::solver::model::Model,
    lattice: LatticeName,
    cells: [usize; 3],
    q: f64,
    mode: &Mode,
) -> (Vec<Vec3>, Vec<Vec3>) {
    let accel = |amp: f64| {
        let mut block = periodic_block(lattice, cells, q);
        mode.seed(&mut block, amp, 0.0);
        let sim = Simulation::new(block.particles, block.domain, m.clone()).expect("finite");
        sim.accelerations().to_vec()
    };
    let central = |h: f64| -> Vec<Vec3> {
        let (plus, minus) = (accel(h), accel(-h));
        plus.iter()
            .zip(&minus)
            .map(|(p, n)| std::array::from_fn(|c| (p[c] - n[c]) / (2.0 * h)))
            .collect()
    };
    let delta = FD_STEP * q;
    let (c1, c2) = (central(delta), central(2.0 * delta));
    let fd = c1
        .iter()
        .zip(&c2)
        .map(|(a, b)| std::array::from_fn(|c| (4.0 * a[c] - b[c]) / 3.0))
        .collect();
    (fd, periodic_block(lattice, cells, q).sites)
}

/// Round-off of the response: each acceleration sums ≲ 160 pair terms (≤ n ε of their
/// magnitude) and the combination divides by ≈ δ/1.5, so the response errs by at most
/// `1.5 n ε / δ ≈ 5e-9` of the magnitude of the acceleration's terms per unit displacement
/// (errors of one sign throughout; √n times less typically); the O(δ⁴) truncation is far below.
const RESPONSE_TOL: f64 = 5e-9;

/// A wavevector of the block `cells` commensurate with its box, `k_a = 2π m_a / (n_a side_a)`
/// (units of 1/Δx) with `m_a` drawn by `wave`.
fn commensurate(lattice: LatticeName, cells: [usize; 3], wave: &[Index]) -> Vec3 {
    let (side, _) = lattice.conventional_cell();
    std::array::from_fn(|a| {
        if a < lattice.dim() {
            TAU * wave[a].index(cells[a]) as f64 / (cells[a] as f64 * side[a])
        } else {
            0.0
        }
    })
}

/// Checks the response of the solver (model `m`) to the standing modes `δ e_b cos(k·R_j)`,
/// b = 1..d, against `−D e_b cos(k·R_j)` at every particle, to `tol`; returns the matrix
/// recovered from the responses by projection on the mode, `−Σ_j φ_j ∂a_j/∂δ / Σ_j φ_j²`.
fn check_response(
    m: &sphstab::solver::model::Model,
    lattice: LatticeName,
    cells: [usize; 3],
    q: f64,
    k: Vec3,
    d: &Sym3,
    tol: f64,
) -> Result<Sym3, TestCaseError> {
    let dim = lattice.dim();
    let mut recovered = [[0.0; 3]; 3];
    for b in 0..dim {
        let mut e = [0.0; 3];
        e[b] = 1.0;
        let mode = Mode { k, e, dx: q };
        prop_assert!(mode.fits(&periodic_block(lattice, cells, q).domain));
        let (fd, sites) = mode_response(m, lattice, cells, q, &mode);
        let (mut num, mut den) = ([0.0; 3], 0.0);
        for (f, site) in fd.iter().zip(&sites) {
            let phi = mode.shape(site);
            for a in 0..dim {
                let r = f[a] + d[a][b] * phi;
                prop_assert!(
                    r.abs() <= tol,
                    "{lattice} q={q} k={k:?} column {b} at {site:?}: response {f:?} vs \
                     −D e φ = {:?} (tol {tol:e})",
                    (0..dim).map(|c| -d[c][b] * phi).collect::<Vec<_>>()
                );
                num[a] -= phi * f[a];
            }
            den += phi * phi;
        }
        for a in 0..dim {
            recovered[a][b] = num[a] / den;
        }
    }
    Ok(recovered)
}

proptest! {
    #![proptest_config(config(128))]

    /// For a random kernel, lattice (every one, through its conventional cells), spacing with
    /// the lattice's pair distances clear of the kernel's breakpoints, stress, momentum form
    /// and a wavevector commensurate with a periodic block, the solver's SPH accelerations
    /// respond to the standing Bloch mode `u_j = δ e_b cos(k·R_j)` as `−D(k) e_b cos(k·R_j)`
    /// at every particle (D real and even in k), and the matrix recovered from the response
    /// has the closed form's eigenvalues (Weyl: within d × the entries' bound). Tolerance
    /// [`RESPONSE_TOL`] of the closed form's k-independent term magnitude `scale0`; measured
    /// ≤ 3e-11 of it. Pair distances stay 1e-3 h (≫ 2δ) clear of every breakpoint, where the
    /// accelerations are only C¹ in the amplitude (discontinuous at the Gaussian's cut).
    /// Fails for a wrong factor or term anywhere in D(k) or the solver (a missing self term
    /// changes D by ~10 %).
    #[test]
    fn solver_accelerations_on_a_periodic_block_give_the_dynamical_matrix(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        momentum in momentum_forms(),
        wave in prop::array::uniform3(any::<Index>()),
    ) {
        let dim = lattice.dim();
        let q = spacing_for(dim, u).max(0.6);
        let kern = kernel(name, dim);
        prop_assume!(breakpoint_clearance(name, lattice, q) > 1e-3);
        let disp = dispersion(&kern, lattice, q);
        let cells = cells_for(lattice, q, kern.support());
        let k = commensurate(lattice, cells, &wave);
        let d = disp.modal(&k).at_stress(s);
        let tol = RESPONSE_TOL * own_dynamical(&kern, lattice, q, &k, s).scale0;
        let m = model(&kern, disp.rho0(), s, ShapeScheme::Sph, DensityForm::Summation, momentum);
        let recovered = check_response(&m, lattice, cells, q, k, &d, tol)?;
        let e_fd = nalgebra_eigenvalues(&recovered, dim);
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        for (x, y) in e_fd.iter().zip(&e) {
            prop_assert!(
                (x - y).abs() <= dim as f64 * tol,
                "{name} {lattice} q={q} s={s} k={k:?}: ω² {e_fd:?} vs {e:?}"
            );
        }
    }

    /// The same for the shape-function schemes (corrected SPH, MLS, symmetrised MLS), whose
    /// analysis is the dual-number linearisation of the generic pair forces that the solver
    /// runs: on the chain and the square lattice, the response to the standing mode is
    /// `−Re D_lin(k) e_b cos(k·R_j)`, and `Im D_lin` vanishes to round-off (both lattices are
    /// centrosymmetric; [`linearised_round_off`]). D_lin need not be symmetric here, so the
    /// columns are compared, not eigenvalues. Tolerance [`RESPONSE_TOL`] of the Jacobian
    /// blocks' magnitude `Σ_j max|J_0j|` (the scale of the acceleration's terms per unit
    /// displacement); measured ≤ 2.5e-10 of it (plain central differences without the δ²
    /// cancellation: 3e-8).
    #[test]
    fn solver_accelerations_of_the_shape_function_schemes_give_their_linearised_matrix(
        name in kernel_names(),
        square in any::<bool>(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        scheme in prop::sample::select(vec![
            ShapeScheme::Corrected,
            ShapeScheme::Mls,
            ShapeScheme::SymmetrisedMls,
        ]),
        momentum in momentum_forms(),
        wave in prop::array::uniform2(any::<Index>()),
    ) {
        let lattice = if square { LatticeName::Square } else { LatticeName::Chain };
        let dim = lattice.dim();
        let q = 0.7 + 0.6 * u;
        let kern = kernel(name, dim);
        prop_assume!(breakpoint_clearance(name, lattice, q) > 1e-3);
        let choice = SchemeChoice { scheme, momentum, ..SchemeChoice::default() };
        let lin = LinearisedDispersion::continuum(&kern, &Lattice::new(lattice), q, s, choice)
            .expect("the scheme linearises");
        let cells = cells_for(lattice, q, kern.support());
        let k = commensurate(lattice, cells, &wave);
        let dl = lin.matrix(&k);
        let round_off = linearised_round_off(&lin, 0.0);
        let mut d = [[0.0; 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                prop_assert!(
                    dl[a][b].im.abs() <= round_off,
                    "{name} {lattice} q={q} {scheme} k={k:?}: Im D_lin = {dl:?}"
                );
                d[a][b] = dl[a][b].re;
            }
        }
        let tol = RESPONSE_TOL * block_magnitude(&lin);
        let m = model(&kern, lin.rho0(), s, scheme, DensityForm::Summation, momentum);
        check_response(&m, lattice, cells, q, k, &d, tol)?;
    }
}
