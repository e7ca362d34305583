//! Criterion benches of the solver's neighbour search ([`sphstab::solver::neighbours`]) on
//! periodic lattice blocks of about 10 000 particles (cubic spline, h = 1.3 Δx): the cell-list
//! build of the full list, the Verlet list's first build (candidates within 1.2 R, then the
//! filter with the kernel values), and a Verlet update with nothing moved (the filter alone, the
//! per-step cost between rebuilds). Throughput in particles per second (criterion's
//! elements/s), on rayon's default pool.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};

use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::LatticeName;
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::neighbours::{NeighbourList, VerletList};

fn neighbours(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbours");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    // 100 × 100 square (10 000 particles) and 14³ fcc cells (10 976 particles).
    for (name, lattice, cells) in [
        ("2d-square-10000", LatticeName::Square, [100, 100, 1]),
        ("3d-fcc-10976", LatticeName::Fcc, [14, 14, 14]),
    ] {
        let block = periodic_block(lattice, cells, 1.0);
        let (p, domain) = (&block.particles, &block.domain);
        let kernel = Kernel::new(KernelName::CubicSpline, lattice.dim()).unwrap();
        let h = 1.3;
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_function(format!("cell-list/{name}"), |b| {
            b.iter(|| NeighbourList::build_for(black_box(p), domain, &kernel, h))
        });
        g.bench_function(format!("verlet-build/{name}"), |b| {
            b.iter(|| VerletList::new(black_box(p), domain, &kernel, h))
        });
        let mut verlet = VerletList::new(p, domain, &kernel, h);
        g.bench_function(format!("verlet-filter/{name}"), |b| {
            b.iter(|| verlet.update(black_box(p), domain, &kernel, h))
        });
        assert_eq!(verlet.rebuilds(), 1, "nothing moved: no rebuild");
    }
    g.finish();
}

criterion_group!(benches, neighbours);
criterion_main!(benches);
