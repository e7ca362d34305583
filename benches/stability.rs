//! Criterion benches of the analysis' hot paths: the reference maps (chain and square),
//! one D(k) assembly in closed form (`modal`) and by the automatic linearisation (the Jacobian
//! blocks once per spacing and stress, `linearise/jacobian`, then D(k) per k,
//! `linearise/matrix`), the small
//! closed-form eigen-solve against faer's, and the dense eigen-solves of `sphstab modes`
//! ([`sphstab::stability::configuration::modes`], self-adjoint and general) at orders 500 and
//! 1000.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use faer::Mat;

use sphstab::bench_cases::reference_maps;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::progress::Silent;
use sphstab::random::uniform;
use sphstab::stability::configuration::modes;
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::eigen::{eigenvalues_faer, eigenvalues_small};
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};
use sphstab::stability::map::growth_map;
use sphstab::stability::regions::Region;

fn maps(c: &mut Criterion) {
    let mut g = c.benchmark_group("map");
    g.sample_size(20);
    for (name, spec) in reference_maps() {
        g.bench_function(name, |b| {
            b.iter(|| growth_map(black_box(&spec), &Silent).unwrap())
        });
    }
    g.finish();
}

fn dispersion(c: &mut Criterion) {
    for (lattice, q) in [(LatticeName::Square, 0.5), (LatticeName::Fcc, 0.5)] {
        let l = Lattice::new(lattice);
        let k = Kernel::new(KernelName::CubicSpline, l.dim()).unwrap();
        let d = LatticeDispersion::new(&k, &l, q).unwrap();
        let kv = [1.1, 0.7, 0.3];
        c.bench_function(&format!("modal/{lattice}/q={q}"), |b| {
            b.iter(|| d.modal(black_box(&kv)))
        });
    }
}

/// SPH (symmetric momentum, summation density) at s = 0.1: the same D(k) as `modal` at that
/// stress, from the dual-number Jacobian of the pair forces. Linearising fcc takes seconds
/// (every neighbour shell's Jacobian block), so its group samples few, flat, and fcc is taken
/// at q = 1 (fewer shells).
fn linearised(c: &mut Criterion) {
    let mut g = c.benchmark_group("linearise");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for (lattice, q) in [(LatticeName::Square, 0.5), (LatticeName::Fcc, 1.0)] {
        let l = Lattice::new(lattice);
        let k = Kernel::new(KernelName::CubicSpline, l.dim()).unwrap();
        let kv = [1.1, 0.7, 0.3];
        let linearise =
            || LinearisedDispersion::continuum(&k, &l, q, 0.1, SchemeChoice::default()).unwrap();
        g.bench_function(format!("jacobian/{lattice}/q={q}"), |b| b.iter(linearise));
        let lin = linearise();
        g.bench_function(format!("matrix/{lattice}/q={q}"), |b| {
            b.iter(|| lin.matrix(black_box(&kv)))
        });
    }
    g.finish();
}

fn eigen(c: &mut Criterion) {
    let a = [[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]];
    c.bench_function("eigen/3x3/nalgebra-fixed", |b| {
        b.iter(|| eigenvalues_small(black_box(&a), 3))
    });
    c.bench_function("eigen/3x3/faer", |b| {
        b.iter(|| eigenvalues_faer(black_box(&a), 3).unwrap())
    });
}

/// A deterministic matrix with entries in [−1, 1), symmetrised for the self-adjoint path.
fn random_matrix(n: usize, symmetric: bool) -> Mat<f64> {
    let mut state = 0x5eed + n as u64;
    let m = Mat::<f64>::from_fn(n, n, |_, _| uniform(&mut state));
    if symmetric {
        Mat::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]))
    } else {
        m
    }
}

fn dense_modes(c: &mut Criterion) {
    let mut g = c.benchmark_group("modes-eigen");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    // Unit masses in 2D: `modes` weights by the masses, measures the asymmetry, takes the
    // self-adjoint solver for the symmetric matrix and the general one otherwise, and extracts
    // the 5 most unstable modes' shapes.
    for (kind, symmetric) in [("self-adjoint", true), ("general", false)] {
        for n in [500, 1000] {
            let a = random_matrix(n, symmetric);
            let (m, interior) = (vec![1.0; n / 2], vec![Region::Interior; n / 2]);
            assert_eq!(
                modes(&a, 2, &m, &interior, 5).unwrap().self_adjoint,
                symmetric
            );
            g.bench_function(format!("{kind}/{n}"), |b| {
                b.iter(|| modes(black_box(&a), 2, &m, &interior, 5).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = maps, dispersion, linearised, eigen, dense_modes
}
criterion_main!(benches);
