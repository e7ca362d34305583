//! Consistency and symmetry of D(k).

use super::zero_stress::sweep_ks;
use super::*;

#[test]
fn chain_modal_equals_the_general_modal_in_one_dimension() {
    // Same sums in the same order; allow two ulps for a reassociated product.
    let mut rng = Rng(21);
    for name in KernelName::ALL {
        let kern = kernel(name, 1);
        for q in [0.3, 0.5, 2.0 / 3.0, 1.0, 1.45, 2.2] {
            let disp = dispersion(&kern, LatticeName::Chain, q);
            for _ in 0..50 {
                let k = rng.range(-PI, PI);
                let (a, b) = disp.chain_modal(k);
                let m = disp.modal(&[k, 0.0, 0.0]);
                assert!(
                    (a - m.m1[0][0]).abs() <= 2.0 * EPS * a.abs(),
                    "{name} q={q} k={k}"
                );
                assert!(
                    (b - m.m2[0][0]).abs() <= 2.0 * EPS * b.abs(),
                    "{name} q={q} k={k}"
                );
                assert_eq!(m.dim, 1);
            }
        }
    }
}

#[test]
fn dynamical_matrix_is_symmetric_and_even_in_k() {
    // g is odd in k (so g gᵀ is even) and sin² is even; every operation is exact under k → −k
    // and the Hessians are built symmetric, so 4 ε of the term scale is ample.
    let mut rng = Rng(22);
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.7, 1.1] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                for k in sweep_ks(lattice, &mut rng) {
                    for s in STRESSES {
                        let d = disp.modal(&k).at_stress(s);
                        let tol = 4.0 * EPS * own.abs_scale(&k, s);
                        for i in 0..dim {
                            for j in 0..dim {
                                assert!((d[i][j] - d[j][i]).abs() <= tol);
                            }
                        }
                        let minus = disp.modal(&k.map(|c| -c)).at_stress(s);
                        assert!(max_diff(&d, &minus, dim) <= tol, "{lattice} {name} k={k:?}");
                    }
                }
            }
        }
    }
}

/// Orthogonal matrices of a point group (generators suffice, but all 48 cubic ones are cheap).
fn point_group(lattice: LatticeName) -> Vec<Sym3> {
    let (c, s) = (0.5, 3f64.sqrt() / 2.0);
    match lattice {
        LatticeName::Chain => vec![[[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]],
        LatticeName::Square => vec![
            [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]],
            [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0; 3]],
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]],
        ],
        LatticeName::Hexagonal => vec![
            [[c, -s, 0.0], [s, c, 0.0], [0.0; 3]],
            [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0; 3]],
            [[-c, -s, 0.0], [s, -c, 0.0], [0.0; 3]],
        ],
        _ => cubic_point_group(),
    }
}

#[test]
fn dynamical_matrix_is_invariant_under_the_lattice_point_group() {
    // D(Qk) = Q D(k) Qᵀ, so the eigenvalues at k and Qk agree. The two sides sum the same terms
    // in different orders, with phases rounded differently when Q is irrational (hexagonal):
    // each term errs by ≤ ε(1 + |k| R_max) relative and the sums by ≤ N ε Σ|terms|.
    let mut rng = Rng(23);
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let group = point_group(lattice);
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.7, 1.1] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                let ks: Vec<Vec3> = sweep_ks(lattice, &mut rng).into_iter().take(8).collect();
                for k in &ks {
                    for s in [-0.3, 0.2] {
                        let d = disp.modal(k).at_stress(s);
                        let tol = 4.0
                            * (own.terms.len() as f64 + 8.0 * (1.0 + norm(k) * own.r_max))
                            * EPS
                            * own.abs_scale(k, s);
                        let e = faer_eigenvalues(&d, dim);
                        for qm in &group {
                            let mut qk = [0.0; 3];
                            for i in 0..dim {
                                qk[i] = (0..dim).map(|j| qm[i][j] * k[j]).sum();
                            }
                            let dq = disp.modal(&qk).at_stress(s);
                            let mut rot = [[0.0; 3]; 3];
                            for i in 0..dim {
                                for j in 0..dim {
                                    for a in 0..dim {
                                        for b in 0..dim {
                                            rot[i][j] += qm[i][a] * d[a][b] * qm[j][b];
                                        }
                                    }
                                }
                            }
                            assert!(
                                max_diff(&dq, &rot, dim) <= tol,
                                "{lattice} {name} q={q} k={k:?} Q={qm:?}: {dq:?} vs {rot:?}"
                            );
                            let eq = faer_eigenvalues(&dq, dim);
                            for (x, y) in e.iter().zip(&eq) {
                                assert!(
                                    (x - y).abs()
                                        <= dim as f64 * tol + 16.0 * EPS * frobenius(&d, dim)
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}
