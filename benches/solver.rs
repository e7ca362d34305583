//! Criterion benches of the solver: one leapfrog step (one right-hand side) of the rings scene
//! (17 592 particles) and of the 100 × 100 fluid lattice, on one thread and on two; throughput
//! in particle-evaluations per second (criterion's elements/s).

use criterion::{Criterion, Throughput, criterion_group};

use sphstab::bench_cases::{fluid_bench_scene, rings_bench_scene};
use sphstab::scene::Step;

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("solver-step");
    g.sample_size(10);
    for (name, scene) in [
        ("fluid", fluid_bench_scene()),
        ("rings", rings_bench_scene().expect("the rings scene loads")),
    ] {
        let Step::Fixed(dt) = scene.step else {
            unreachable!("fixed steps")
        };
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            let mut run = pool.install(|| scene.start().expect("finite"));
            g.throughput(Throughput::Elements(run.sim.particles.len() as u64));
            g.bench_function(format!("{name}/{threads}-thread"), |b| {
                b.iter(|| pool.install(|| run.sim.step(dt).expect("finite")))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, steps);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
