//! D(k): symmetry, periodicity, reality.

use super::*;

proptest! {
    #![proptest_config(config(1024))]

    /// `D(−k) = D(k)` (g is odd in k, so g gᵀ is even, and sin² is even; the crate negates the
    /// sines exactly, so 4 ε of the terms' magnitude is ample), `D(k + G) = D(k)` for a
    /// reciprocal lattice vector G (every phase moves by a multiple of 2π; tolerance
    /// [`shell_tolerance`] at |k| + |G|), and `D(0) = 0` exactly (every phase is exactly zero:
    /// a uniform translation exerts no force).
    #[test]
    fn dynamical_matrix_is_even_periodic_in_the_reciprocal_lattice_and_zero_at_k_zero(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        n in prop::array::uniform3(-2i32..=2),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let d = disp.modal(&k).at_stress(s);
        let minus = disp.modal(&k.map(|c| -c)).at_stress(s);
        prop_assert!(
            max_diff(&d, &minus, dim) <= 4.0 * EPS * own.scale,
            "{name} {lattice} q={q} k={k:?}: D(k) {d:?} vs D(−k) {minus:?}"
        );
        let b = reciprocal(&primitive(lattice));
        let mut g = [0.0; 3];
        for (ni, bi) in n.iter().zip(&b) {
            for c in 0..3 {
                g[c] += f64::from(*ni) * bi[c];
            }
        }
        let kg: Vec3 = std::array::from_fn(|c| k[c] + g[c]);
        let shifted = disp.modal(&kg).at_stress(s);
        let own_g = own_dynamical(&kern, lattice, q, &kg, s);
        let scale = if own.scale >= own_g.scale { &own } else { &own_g };
        let tol = shell_tolerance(scale, norm(&k) + norm(&g), dim);
        prop_assert!(
            max_diff(&d, &shifted, dim) <= tol,
            "{name} {lattice} q={q} k={k:?} G={g:?}: {d:?} vs {shifted:?} (tol {tol:e})"
        );
        let zero = disp.modal(&[0.0; 3]).at_stress(s);
        prop_assert!(zero.iter().flatten().all(|&x| x == 0.0), "D(0) = {zero:?}");
    }

    /// The crate's `D(k)` (half shell, phases by products of half-angle exponentials) equals
    /// the full-shell sum written here (direct sines) to [`shell_tolerance`], and its
    /// eigenvalues (faer's self-adjoint solver: real by construction) equal nalgebra's of the
    /// own matrix to `d · tol + 16 d ε ‖D‖_F` (Weyl: symmetric perturbations move eigenvalues
    /// by at most their spectral norm ≤ d max|ΔD_ab|; both solvers are backward stable).
    #[test]
    fn dynamical_matrix_and_its_eigenvalues_equal_an_independent_lattice_sum(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let d = disp.modal(&k).at_stress(s);
        prop_assert_eq!(disp.neighbours(), own.terms);
        let tol = shell_tolerance(&own, norm(&k), dim);
        prop_assert!(
            max_diff(&d, &own.d, dim) <= tol,
            "{name} {lattice} q={q} s={s} k={k:?}: {d:?} vs own {:?} (tol {tol:e})", own.d
        );
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        let e_own = nalgebra_eigenvalues(&own.d, dim);
        let tol_e = dim as f64 * (tol + 16.0 * EPS * frobenius(&d, dim));
        for (x, y) in e.iter().zip(&e_own) {
            prop_assert!((x - y).abs() <= tol_e, "ω² {e:?} vs own {e_own:?}");
        }
    }
}

/// Spacings for the dual-number linearisation: its patch reaches 2R, so in 3D from q = 1
/// (≈ 900 sites) to keep a case under a second.
fn linearised_spacing(dim: usize, u: f64) -> f64 {
    if dim == 3 { 1.0 + 0.5 * u } else { 0.5 + u }
}

/// `Σ_j max|J_0j|`: the magnitude of the linearisation's Jacobian blocks.
pub(super) fn block_magnitude(lin: &LinearisedDispersion) -> f64 {
    lin.blocks()
        .iter()
        .map(|b| b.j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())))
        .sum()
}

/// Round-off bound of an entry of `D_lin(k)` (and of its distance from the closed form):
/// `D_lin` sums the N blocks with weights of modulus ≤ 2 (≤ 2 N ε Σ_j max|J_0j| of rounding),
/// each block exact to a few dozen ε of the magnitude of its terms, which the blocks' own
/// magnitude and the closed form's k-independent term magnitude `scale0` bound; the closed
/// form errs by ≤ 4 N ε scale0 ([`shell_tolerance`]). Together, with margin:
/// `4 (N + 64) ε (Σ_j max|J_0j| + scale0)`.
pub(super) fn linearised_round_off(lin: &LinearisedDispersion, scale0: f64) -> f64 {
    4.0 * (lin.blocks().len() + 64) as f64 * EPS * (block_magnitude(lin) + scale0)
}

proptest! {
    #![proptest_config(config(48))]

    /// The exact (dual-number) linearisation of the solver's SPH pair forces, a complex
    /// `D_lin(k) = Σ_j J_0j (2 sin²(k·R_j/2) − i sin(k·R_j))`, on every lattice and both
    /// momentum forms: Hermitian (the SPH forces derive from an energy, so `J_0j` is
    /// symmetric, and every lattice here is centrosymmetric, so `J_0j` is the same at ±R and
    /// the sine part cancels), equal to the closed form, and with real eigenvalues equal to
    /// the closed form's. Tolerance [`linearised_round_off`]; the eigenvalues of the
    /// (round-off) non-symmetric `D_lin` lie within `‖D_lin − D‖₂ ≤ d max|ΔD_ab|` of the
    /// symmetric closed form's (Bauer–Fike for a normal matrix), plus faer's backward error
    /// `64 ε ‖D‖_F`. Measured: differences ≤ 8 ε (Σ_j max|J_0j| + scale0), Hermiticity
    /// defects 100 times smaller.
    #[test]
    fn linearised_sph_matrix_is_hermitian_with_the_closed_forms_real_eigenvalues(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        momentum in momentum_forms(),
    ) {
        let dim = lattice.dim();
        let q = linearised_spacing(dim, u);
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let choice = SchemeChoice { momentum, ..SchemeChoice::default() };
        let lin = LinearisedDispersion::continuum(&kern, &Lattice::new(lattice), q, s, choice)
            .expect("sph linearises");
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let tol = linearised_round_off(&lin, own.scale0);
        let dl = lin.matrix(&k);
        let d = disp.modal(&k).at_stress(s);
        let (mut herm, mut diff) = (0.0f64, 0.0f64);
        for a in 0..dim {
            for b in 0..dim {
                herm = herm.max((dl[a][b] - dl[b][a].conj()).norm()).max(dl[a][b].im.abs());
                diff = diff.max((dl[a][b] - Complex64::new(d[a][b], 0.0)).norm());
            }
        }
        prop_assert!(herm <= tol, "{name} {lattice} q={q} k={k:?}: D_lin {dl:?} not Hermitian");
        prop_assert!(diff <= tol, "{name} {lattice} q={q} k={k:?}: D_lin {dl:?} vs {d:?}");
        let w = lin.omega2(&k).expect("faer converges");
        let e = eigenvalues_faer(&d, dim).expect("faer converges");
        let tol_e = dim as f64 * tol + 64.0 * EPS * frobenius(&d, dim);
        for (x, y) in w.iter().zip(&e) {
            prop_assert!(x.im.abs() <= tol_e && (x.re - y).abs() <= tol_e, "ω² {w:?} vs {e:?}");
        }
    }
}
