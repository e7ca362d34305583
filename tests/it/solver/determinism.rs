//! Determinism.

use super::*;

/// Every bit of a state: positions, velocities, densities, stresses.
fn state_bits(p: &Particles) -> Vec<u64> {
    let vecs = p.x.iter().chain(&p.v).flat_map(|a| a.iter());
    vecs.chain(&p.rho)
        .chain(&p.sigma)
        .map(|x| x.to_bits())
        .collect()
}

/// Every parallel pass maps particles independently and sums each particle's pairs in list
/// order, and the list's order is fixed: the state is bit for bit the same for any pool. The
/// block has 256 particles, so rayon does split the passes among the threads.
#[test]
fn runs_are_bit_identical_when_repeated_and_for_any_number_of_threads() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    for (density, momentum) in [
        (DensityForm::Summation, MomentumName::Symmetric),
        (DensityForm::Continuity, MomentumName::Paper),
    ] {
        // 40 × 40 particles: four chunks of rows, so both phases of the pair sums and their
        // far terms (the periodic images) take part.
        let run = || {
            let (p, dom) = jittered_square(40, 1.0, 0.1, 0.02, true, rho0, &mut Rng(33));
            let m = model(kern.clone(), rho0, -0.05, density, momentum);
            let mut sim = Simulation::new(p, dom, m).expect("finite");
            for _ in 0..50 {
                sim.step(0.05).expect("finite");
            }
            state_bits(&sim.particles)
        };
        let reference = run();
        assert!(run() == reference, "{density:?}: a repeated run differs");
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            assert!(
                pool.install(run) == reference,
                "{density:?}: the run differs with {threads} threads"
            );
        }
    }
}
