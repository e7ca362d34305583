//! Criterion benches of the analysis' hot paths: the reference maps (chain and square),
//! one D(k) assembly, and the small closed-form eigen-solve against faer's.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use sphstab::cli::bench::reference_maps;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::eigen::{eigenvalues_faer, eigenvalues_small};
use sphstab::stability::map::growth_map;

fn maps(c: &mut Criterion) {
    let mut g = c.benchmark_group("map");
    g.sample_size(20);
    for (name, spec) in reference_maps() {
        g.bench_function(name, |b| {
            b.iter(|| growth_map(black_box(&spec), &|| {}).unwrap())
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

fn eigen(c: &mut Criterion) {
    let a = [[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]];
    c.bench_function("eigen/3x3/nalgebra-fixed", |b| {
        b.iter(|| eigenvalues_small(black_box(&a), 3))
    });
    c.bench_function("eigen/3x3/faer", |b| {
        b.iter(|| eigenvalues_faer(black_box(&a), 3).unwrap())
    });
}

criterion_group!(benches, maps, dispersion, eigen);
criterion_main!(benches);
