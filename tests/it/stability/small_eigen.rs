//! Eigen fast paths against faer.

use super::*;

fn sym2(a: f64, b: f64, c: f64) -> Sym3 {
    [[a, b, 0.0], [b, c, 0.0], [0.0; 3]]
}

fn sym3(v: [f64; 6]) -> Sym3 {
    [[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    // 2 × 2: the larger-magnitude root is mean ± hypot (relative error a few ε), the other
    // det/that (det errs by ≤ 2ε|a||c| + ε b², so by ≤ 3ε‖A‖_F² / ‖A‖_F). faer adds c·2·ε‖A‖.
    // Tolerance 8 ε ‖A‖_F.
    #[test]
    fn small_eigenvalues_of_random_symmetric_2x2_match_faer(
        a in -1.0f64..1.0, b in -1.0f64..1.0, c in -1.0f64..1.0, e in -20i32..20,
    ) {
        let sc = 2f64.powi(e);
        let m = sym2(a * sc, b * sc, c * sc);
        let small = eigen::eigenvalues_small(&m, 2);
        let faer = faer_eigenvalues(&m, 2);
        let tol = 8.0 * EPS * frobenius(&m, 2);
        prop_assert!(small[0] <= small[1]);
        for i in 0..2 {
            prop_assert!((small[i] - faer[i]).abs() <= tol, "{:?} vs {:?}", small, faer);
        }
    }

    // 3 × 3 (Smith's trigonometric method): an error δ in cos 3φ moves φ by δ/(3 sin 3φ), and
    // sin 3φ ∝ Π gaps / r³, so to first order an eigenvalue errs by ≈ ε r²/gap. Tolerance
    // 32 ε ‖A‖_F (1 + ‖A‖_F/gap_min), gap_min the smallest separation of faer's eigenvalues.
    #[test]
    fn small_eigenvalues_of_random_symmetric_3x3_match_faer(
        v in prop::array::uniform6(-1.0f64..1.0), e in -20i32..20,
    ) {
        let sc = 2f64.powi(e);
        let m = sym3(v.map(|x| x * sc));
        let small = eigen::eigenvalues_small(&m, 3);
        let faer = faer_eigenvalues(&m, 3);
        let norm_a = frobenius(&m, 3);
        let gap = (faer[1] - faer[0]).min(faer[2] - faer[1]);
        let tol = 32.0 * EPS * norm_a * (1.0 + norm_a / gap);
        prop_assert!(small[0] <= small[1] && small[1] <= small[2]);
        for i in 0..3 {
            prop_assert!((small[i] - faer[i]).abs() <= tol, "{:?} vs {:?}", small, faer);
        }
    }

    // Diagonal input takes the exact path: the sorted diagonal.
    #[test]
    fn small_eigenvalues_of_diagonal_3x3_are_the_sorted_diagonal(d in prop::array::uniform3(-1.0f64..1.0)) {
        let m = sym3([d[0], d[1], d[2], 0.0, 0.0, 0.0]);
        let mut sorted = d;
        sorted.sort_by(f64::total_cmp);
        prop_assert_eq!(eigen::eigenvalues_small(&m, 3), sorted);
    }
}
