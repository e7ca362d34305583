//! Rotation and translation invariance.

use super::*;

/// A first-order bound on how far the solver's SPH accelerations move when every separation
/// `x_i − x_j` is perturbed by at most `η` (Euclidean) and the neighbour sums are taken in
/// another order. With `a_i = Σ_j m_j F_ij W'(r_ij) r̂_ij`:
/// - the direction and radial factor `W' r̂` move by `≤ max(|W''|, |W'|/r) η`;
/// - each density by `≤ Dρ_k η`, `Dρ_k = Σ_l m_l |W'(r_kl)|` (summation density), and `F_ij`
///   by `≤ G_i δρ_i + G_j δρ_j` with `G_k ≥ |∂F_ij/∂ρ_k|`: `(c² + 2|σ_k|/ρ_k)/ρ_k²` for the
///   symmetric form, `c²/(ρ_iρ_j) + |F_ij|/ρ_k` for EQ 11 (σ = σ0 − c²(ρ − ρ0));
/// - another summation order changes `a_i` by `≤ 2 n_i ε Σ_j |t_ij|` and each density by
///   `≤ 2 n_k ε ρ_k`; each term carries ≤ 16 ε of its own rounding.
///
/// Returns, per particle, `(K_i, R_i)`: `|δa_i| ≤ K_i η + R_i`.
fn sensitivity(sim: &Simulation) -> Vec<(f64, f64)> {
    let p = &sim.particles;
    let nl = sim.neighbours();
    let kern = &sim.model.kernel;
    let c2 = sim.model.eos.c * sim.model.eos.c;
    let radial = |r: f64| kern.radial(r, sim.model.h);
    let d_rho: Vec<f64> = (0..p.len())
        .map(|k| {
            nl.of(k)
                .iter()
                .map(|n| p.m[n.j as usize] * radial(n.r()).dw.abs())
                .sum()
        })
        .collect();
    let counts: Vec<f64> = (0..p.len()).map(|k| nl.of(k).len() as f64).collect();
    (0..p.len())
        .map(|i| {
            let (mut k_i, mut r_i) = (0.0, 0.0);
            for n in nl.of(i) {
                let j = n.j as usize;
                let (si, sj, ri, rj) = (p.sigma[i], p.sigma[j], p.rho[i], p.rho[j]);
                let (f, gi, gj) = match sim.model.momentum {
                    MomentumName::Symmetric => (
                        (si / (ri * ri) + sj / (rj * rj)).abs(),
                        (c2 + 2.0 * si.abs() / ri) / (ri * ri),
                        (c2 + 2.0 * sj.abs() / rj) / (rj * rj),
                    ),
                    MomentumName::Paper => {
                        let f = ((si + sj) / (ri * rj)).abs();
                        (f, c2 / (ri * rj) + f / ri, c2 / (ri * rj) + f / rj)
                    }
                };
                let r = n.r();
                let v = radial(r);
                let mj = p.m[j];
                k_i += mj
                    * (f * v.d2w.abs().max(v.dw.abs() / r)
                        + v.dw.abs() * (gi * d_rho[i] + gj * d_rho[j]));
                r_i += 2.0
                    * EPS
                    * mj
                    * v.dw.abs()
                    * ((counts[i] + 16.0) * f + gi * counts[i] * ri + gj * counts[j] * rj);
            }
            (k_i, r_i)
        })
        .collect()
}

/// A random unit quaternion's rotation matrix (3D), a random angle's (2D), or the reflection
/// x → −x (1D, the only non-trivial orthogonal map of the line).
fn random_rotation(dim: usize, v: [f64; 4]) -> Sym3 {
    match dim {
        1 => [[-1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]],
        2 => {
            let (s, c) = (std::f64::consts::PI * v[0]).sin_cos();
            [[c, -s, 0.0], [s, c, 0.0], [0.0; 3]]
        }
        _ => {
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let [w, x, y, z] = v.map(|c| c / n);
            [
                [
                    1.0 - 2.0 * (y * y + z * z),
                    2.0 * (x * y - w * z),
                    2.0 * (x * z + w * y),
                ],
                [
                    2.0 * (x * y + w * z),
                    1.0 - 2.0 * (x * x + z * z),
                    2.0 * (y * z - w * x),
                ],
                [
                    2.0 * (x * z - w * y),
                    2.0 * (y * z + w * x),
                    1.0 - 2.0 * (x * x + y * y),
                ],
            ]
        }
    }
}

/// An open jittered cloud and the SPH simulation on it.
#[allow(clippy::too_many_arguments)]
fn open_sph(
    name: KernelName,
    lattice: LatticeName,
    u: f64,
    s: f64,
    density: DensityForm,
    momentum: MomentumName,
    jitter: f64,
    seed: u64,
) -> (Simulation, f64) {
    let dim = lattice.dim();
    let q = spacing_for(dim, u);
    let kern = kernel(name, dim);
    let rho0 = dispersion(&kern, lattice, q).rho0();
    let (p, dom) = jittered_block(
        lattice,
        q,
        kern.support(),
        jitter,
        false,
        rho0,
        &mut Rng(seed),
    );
    let m = model(&kern, rho0, s, ShapeScheme::Sph, density, momentum);
    (Simulation::new(p, dom, m).expect("finite"), q)
}

/// Restarts the simulation with the positions mapped by `f` (velocities and densities kept).
fn moved(sim: &Simulation, f: impl Fn(&Vec3) -> Vec3) -> Simulation {
    let mut p = sim.particles.clone();
    for x in &mut p.x {
        *x = f(x);
    }
    Simulation::new(p, sim.domain.clone(), sim.model.clone()).expect("finite")
}

fn max_extent(p: &Particles) -> f64 {
    p.x.iter().map(norm).fold(0.0, f64::max)
}

fn max_pair_distance(sim: &Simulation) -> f64 {
    let nl = sim.neighbours();
    (0..sim.particles.len())
        .flat_map(|i| nl.of(i).iter().map(|n| n.r()))
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(config(256))]

    /// Translating an open jittered cloud (random kernel, lattice, spacing, stress, momentum
    /// and density form) by a random vector t (|t| up to 20 h) leaves every acceleration
    /// unchanged. The translated separations `fl(x_i + t) − fl(x_j + t)` differ from
    /// `x_i − x_j` by at most `η = 2√d ε (X + |t| + r_max)` (X the largest |x|), so
    /// `|Δa_i| ≤ 2 (K_i η + R_i)` ([`sensitivity`]; its first-order bound, doubled for
    /// margin). Measured: ≤ 1/60 of it. Fails for any term that uses positions rather than
    /// separations.
    #[test]
    fn accelerations_are_unchanged_by_translating_an_open_cloud(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        jitter in 0.02f64..0.2,
        t in prop::array::uniform3(-20.0f64..20.0),
        seed in any::<u64>(),
    ) {
        let (sim, q) = open_sph(name, lattice, u, s, density, momentum, jitter, seed);
        let dim = lattice.dim();
        let t = in_dim(t, dim);
        let shifted = moved(&sim, |x| std::array::from_fn(|c| x[c] + t[c]));
        let eta = 2.0 * (dim as f64).sqrt() * EPS
            * (max_extent(&sim.particles) + norm(&t) + max_pair_distance(&sim));
        let bound = sensitivity(&sim);
        for (i, (a, b)) in sim.accelerations().iter().zip(shifted.accelerations()).enumerate() {
            let d: Vec3 = std::array::from_fn(|c| a[c] - b[c]);
            let tol = 2.0 * (bound[i].0 * eta + bound[i].1);
            prop_assert!(
                norm(&d) <= tol,
                "{name} {lattice} q={q} t={t:?} particle {i}: {a:?} vs {b:?} (tol {tol:e})"
            );
        }
    }

    /// Rotating an open jittered cloud about the origin by a random rotation Q (a random unit
    /// quaternion in 3D) rotates every acceleration: `a_i(Qx) = Q a_i(x)`. The rotated
    /// separations differ from `Q(x_i − x_j)` by at most `η = 2√d (d + 10) ε (X + r_max)` (the
    /// products of `Q x` and Q's own rounding, `|QQᵀ − I| ≤ 10 ε`), so
    /// `|a_i(Qx) − Q a_i(x)| ≤ 2 (K_i η + R_i) + 4 d ε |a_i|` ([`sensitivity`], doubled; the
    /// last term for the product `Q a_i`). Measured: ≤ 1/100 of it. Fails for any term that is
    /// not isotropic (a kernel of a non-Euclidean distance, a component mixed up).
    #[test]
    fn accelerations_rotate_with_an_open_cloud(
        name in kernel_names(),
        lattice in lattice_names(),
        u in 0.0f64..1.0,
        s in -1.0f64..1.0,
        density in density_forms(),
        momentum in momentum_forms(),
        jitter in 0.02f64..0.2,
        v in prop::array::uniform4(-1.0f64..1.0),
        seed in any::<u64>(),
    ) {
        let dim = lattice.dim();
        prop_assume!(v.iter().map(|x| x * x).sum::<f64>() > 0.01);
        let (sim, q) = open_sph(name, lattice, u, s, density, momentum, jitter, seed);
        let rot = random_rotation(dim, v);
        let rotated = moved(&sim, |x| mat_vec(&rot, x, dim));
        let eta = 2.0 * (dim as f64).sqrt() * (dim as f64 + 10.0) * EPS
            * (max_extent(&sim.particles) + max_pair_distance(&sim));
        let bound = sensitivity(&sim);
        for (i, (a, b)) in sim.accelerations().iter().zip(rotated.accelerations()).enumerate() {
            let qa = mat_vec(&rot, a, dim);
            let d: Vec3 = std::array::from_fn(|c| qa[c] - b[c]);
            let tol = 2.0 * (bound[i].0 * eta + bound[i].1) + 4.0 * dim as f64 * EPS * norm(a);
            prop_assert!(
                norm(&d) <= tol,
                "{name} {lattice} q={q} Q={rot:?} particle {i}: Q a = {qa:?} vs {b:?} \
                 (tol {tol:e})"
            );
        }
    }
}

proptest! {
    #![proptest_config(config(1024))]

    /// `D(Qk) = Q D(k) Qᵀ` for every Q of the lattice's point group (the shell maps onto
    /// itself), to [`shell_tolerance`]: the two sides sum the same terms in other orders, with
    /// phases rounded differently (Q is irrational on the hexagonal lattice).
    #[test]
    fn dynamical_matrix_is_covariant_under_the_lattice_point_group(
        name in kernel_names(),
        lattice in lattice_names(),
        q in 0.4f64..1.6,
        s in -1.0f64..1.0,
        kc in prop::array::uniform3(-4.0f64..4.0),
        element in any::<Index>(),
    ) {
        let dim = lattice.dim();
        let kern = kernel(name, dim);
        let disp = dispersion(&kern, lattice, q);
        let k = in_dim(kc, dim);
        let group = point_group(lattice);
        let qm = group[element.index(group.len())];
        let d = disp.modal(&k).at_stress(s);
        let qk = mat_vec(&qm, &k, dim);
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
        let own = own_dynamical(&kern, lattice, q, &k, s);
        let tol = 2.0 * shell_tolerance(&own, norm(&k), dim);
        prop_assert!(
            max_diff(&dq, &rot, dim) <= tol,
            "{name} {lattice} q={q} k={k:?} Q={qm:?}: {dq:?} vs {rot:?} (tol {tol:e})"
        );
    }
}
