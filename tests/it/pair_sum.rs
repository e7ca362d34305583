//! The pair-symmetric sums of the solver (`solver::pair_sum::symmetric_sum`: each pair once,
//! both particles' terms from one evaluation, scattered in two phases) against the gathered
//! sums over an independently built full list (`NeighbourList::build_for`: each particle sums
//! its own row, every pair evaluated twice).
//!
//! Seen from `j`, a pair has `x_j − x_i = −(x_i − x_j)` and `v_i − v_j = −(v_j − v_i)` exactly
//! (IEEE negation), and the products and sums the passes form are symmetric, so the term the
//! symmetric sum adds to `j` has the bits of the term `j`'s own row gives. The two sums then
//! differ only in the order of the same `n_i + 1` terms: by at most `2 n_i ε Σ|t|` per
//! component (each summation order is within `(n_i) ε Σ|t|` of the exact sum). A term with the
//! wrong sign or the wrong particle's mass or volume breaks that bound by orders of magnitude.
//!
//! The configurations are jittered periodic lattice blocks with random fields, of more than two
//! chunks (so both phases and the windows' overlap are exercised), once in lattice order (pairs
//! reach the next chunk) and once randomly permuted (most pairs reach far chunks and go through
//! the far terms).

// Index loops over tensor components mirror the formulas.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::Rng;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::Vec3;
use sphstab::scheme::{
    ArtificialStress, ArtificialViscosity, DensityForm, LinearEos, Mat3, Paper, Symmetric,
};
use sphstab::solver::model::Model;
use sphstab::solver::neighbours::{CHUNK, NeighbourList, PairList, VerletList};
use sphstab::solver::pair_sum::{PairPass, gather_sum, symmetric_sum};
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::rhs::{
    FluidAcceleration, KinematicsPass, KinematicsSum, Nothing, ScalarArtificialStress,
    SolidAcceleration, SummationDensity, TensorArtificialStress, Viscous, volumes,
};

const EPS: f64 = f64::EPSILON;
const H: f64 = 1.0;

/// A periodic block of `cells` lattice sites at spacing `q = H/1.3`, each displaced by up to
/// 0.2 q per axis, with random velocities (±0.3), masses (q^d (1 ± 0.2)), densities
/// (ρ0 (1 ± 0.1)), stresses (±0.1) and symmetric traceless deviatoric stresses (±0.05); the
/// particles in lattice order or randomly permuted.
fn block(dim: usize, cells: [usize; 3], permuted: bool, rng: &mut Rng) -> (Particles, Domain) {
    let q = H / 1.3;
    let domain = Domain {
        dim,
        length: std::array::from_fn(|a| if a < dim { cells[a] as f64 * q } else { 0.0 }),
        periodic: std::array::from_fn(|a| a < dim),
    };
    let mut sites = Vec::new();
    for iz in 0..cells[2].max(1) {
        for iy in 0..cells[1].max(1) {
            for ix in 0..cells[0] {
                sites.push([ix, iy, iz]);
            }
        }
    }
    if permuted {
        for k in (1..sites.len()).rev() {
            let l = (rng.next_u64() % (k as u64 + 1)) as usize;
            sites.swap(k, l);
        }
    }
    let mut p = Particles::empty(dim);
    for s in sites {
        let mut x: Vec3 = std::array::from_fn(|a| {
            if a < dim {
                (s[a] as f64 + 0.5 + rng.range(-0.2, 0.2)) * q
            } else {
                0.0
            }
        });
        domain.wrap(&mut x);
        p.x.push(x);
        p.v.push(std::array::from_fn(|a| {
            if a < dim { rng.range(-0.3, 0.3) } else { 0.0 }
        }));
        p.m.push(q.powi(dim as i32) * rng.range(0.8, 1.2));
        p.rho.push(rng.range(0.9, 1.1));
        p.sigma.push(rng.range(-0.1, 0.1));
        let mut dev: Mat3 = [[0.0; 3]; 3];
        for a in 0..dim {
            for b in a..dim {
                let d = rng.range(-0.05, 0.05);
                dev[a][b] = d;
                dev[b][a] = d;
            }
        }
        let trace: f64 = (0..dim).map(|a| dev[a][a]).sum::<f64>() / dim as f64;
        for a in 0..dim {
            dev[a][a] -= trace;
        }
        p.dev.push(dev);
    }
    (p, domain)
}

/// The components of a per-particle sum.
trait Components {
    fn components(&self) -> Vec<f64>;
}

impl Components for f64 {
    fn components(&self) -> Vec<f64> {
        vec![*self]
    }
}

impl Components for Vec3 {
    fn components(&self) -> Vec<f64> {
        self.to_vec()
    }
}

impl<const D: usize> Components for KinematicsSum<D> {
    fn components(&self) -> Vec<f64> {
        let mut c = vec![self.density_rate];
        c.extend(self.grad_v.iter().flatten());
        c.extend(self.xsph);
        c
    }
}

/// Checks the symmetric sum of `pass` against the gathered one (bound in the module docs) and
/// that the sums are not trivially zero; returns the largest difference in units of the bound.
fn compare<P: PairPass>(name: &str, pairs: &PairList, full: &NeighbourList, pass: &P) -> f64
where
    P::Sum: Components,
{
    let sym = symmetric_sum(pairs, pass);
    let gathered = gather_sum(full, pass);
    let mut worst: f64 = 0.0;
    let mut largest: f64 = 0.0;
    for i in 0..full.len() {
        let row = full.of(i);
        let mut scale = pass
            .own(i)
            .components()
            .iter()
            .map(|t| t.abs())
            .collect::<Vec<_>>();
        for n in row {
            let (mut term, mut unused) = (P::Sum::default(), P::Sum::default());
            pass.pair(i, n, &mut term, &mut unused);
            for (s, t) in scale.iter_mut().zip(term.components()) {
                *s += t.abs();
            }
        }
        let (a, b) = (sym[i].components(), gathered[i].components());
        for c in 0..a.len() {
            let bound = 2.0 * (row.len() + 1) as f64 * EPS * scale[c];
            let d = (a[c] - b[c]).abs();
            assert!(
                d <= bound,
                "{name}: particle {i}, component {c}: {} vs {} (bound {bound:e})",
                a[c],
                b[c]
            );
            if bound > 0.0 {
                worst = worst.max(d / bound);
            }
            largest = largest.max(b[c].abs());
        }
    }
    assert!(largest > 1e-3, "{name}: the sums are trivially zero");
    worst
}

/// The pairs of the Verlet list and an independently searched full list of the same particles.
fn lists(p: &Particles, domain: &Domain, kernel: &Kernel) -> (PairList, NeighbourList) {
    let verlet = VerletList::new(p, domain, kernel, H);
    let full = NeighbourList::build_for(p, domain, kernel, H);
    assert_eq!(2 * verlet.list().pairs(), full.pairs(), "each pair once");
    (verlet.list().clone(), full)
}

/// How many pairs reach past the next chunk (through the far terms).
fn far_pairs(pairs: &PairList) -> usize {
    (0..pairs.len())
        .map(|i| {
            let reach = (i / CHUNK + 2) * CHUNK;
            pairs.of(i).iter().filter(|n| n.j as usize >= reach).count()
        })
        .sum()
}

fn every_pass<const D: usize>(
    p: &Particles,
    pairs: &PairList,
    full: &NeighbourList,
    kernel: &Kernel,
) {
    let model = Model::fluid(
        kernel.clone(),
        H,
        LinearEos {
            c: 1.0,
            rho0: 1.0,
            sigma0: 0.0,
        },
        DensityForm::Summation,
    );
    let mut worst = compare(
        "summation density",
        pairs,
        full,
        &SummationDensity::new(p, &model),
    );
    let volume = volumes::<true>(p);
    let kinematics = KinematicsPass::<D, true, true, true> {
        p,
        volume: &volume,
        eps: 0.5,
    };
    worst = worst.max(compare("kinematics", pairs, full, &kinematics));
    let viscous = Viscous {
        av: ArtificialViscosity {
            alpha: 1.0,
            beta: 2.0,
        },
        c: 1.0,
        h: H,
    };
    let params = ArtificialStress {
        epsilon: 0.3,
        n: 4,
        spacing: H / 1.3,
    };
    let inv_w_dp = params.inv_w_dp(kernel, H);
    let r: Vec<f64> = (0..p.len())
        .map(|i| params.isotropic(p.sigma[i], p.rho[i]))
        .collect();
    let scalar = ScalarArtificialStress {
        params,
        r: &r,
        inv_w_dp,
    };
    let symmetric = FluidAcceleration {
        p,
        extra: &(viscous, scalar),
        form: std::marker::PhantomData::<Symmetric>,
    };
    worst = worst.max(compare("fluid, symmetric form", pairs, full, &symmetric));
    let paper = FluidAcceleration {
        p,
        extra: &Nothing,
        form: std::marker::PhantomData::<Paper>,
    };
    worst = worst.max(compare("fluid, EQ 11 form", pairs, full, &paper));
    let full_stress = |i: usize| {
        let mut s = p.dev[i];
        for a in 0..D {
            s[a][a] += p.sigma[i];
        }
        s
    };
    let t: Vec<Mat3> = (0..p.len())
        .map(|i| full_stress(i).map(|row| row.map(|x| x / (p.rho[i] * p.rho[i]))))
        .collect();
    let rt: Vec<Mat3> = (0..p.len())
        .map(|i| params.tensor(D, &full_stress(i), p.rho[i]))
        .collect();
    let tensor = TensorArtificialStress {
        params,
        r: &rt,
        inv_w_dp,
    };
    let solid = SolidAcceleration::<D, _, _> {
        p,
        t: &t,
        scalar: &viscous,
        tensor: &tensor,
    };
    worst = worst.max(compare("solid", pairs, full, &solid));
    println!("{D}D: worst difference {worst:.3} of the reordering bound");
}

/// Every pass, in 2D (45 × 40 sites, four chunks) and 3D (13 × 12 × 10, four chunks), in
/// lattice order and permuted: the symmetric sum equals the gathered one to reordering
/// round-off, with and without far terms.
#[test]
fn symmetric_sums_equal_the_gathered_sums_of_every_pass() {
    let mut rng = Rng(2024);
    for permuted in [false, true] {
        for dim in [2usize, 3] {
            let cells = if dim == 2 { [45, 40, 1] } else { [13, 12, 10] };
            let (p, domain) = block(dim, cells, permuted, &mut rng);
            assert!(p.len() > 2 * CHUNK);
            let kernel = Kernel::new(KernelName::CubicSpline, dim).unwrap();
            let (pairs, full) = lists(&p, &domain, &kernel);
            let far = far_pairs(&pairs);
            // In lattice order only the periodic images reach far chunks; permuted, about a
            // third of the pairs (chunks 0–2, 0–3 and 1–3 of four) do.
            assert!(far > 0, "no far pairs");
            println!(
                "{dim}D, permuted {permuted}: {far} far pairs of {}",
                pairs.pairs()
            );
            assert_eq!(
                far > pairs.pairs() / 6,
                permuted,
                "{far} far pairs of {}",
                pairs.pairs()
            );
            if dim == 2 {
                every_pass::<2>(&p, &pairs, &full, &kernel);
            } else {
                every_pass::<3>(&p, &pairs, &full, &kernel);
            }
        }
    }
}

/// The symmetric sum is the same to the bit on one, two or three threads, and the sum fused
/// with the Verlet update is the same as the one after it.
#[test]
fn symmetric_sums_are_bit_identical_for_any_number_of_threads_and_when_fused() {
    let mut rng = Rng(7);
    let (p, domain) = block(2, [41, 30, 1], true, &mut rng);
    let kernel = Kernel::new(KernelName::QuinticSpline, 2).unwrap();
    let volume = volumes::<true>(&p);
    let pass = KinematicsPass::<2, true, true, true> {
        p: &p,
        volume: &volume,
        eps: 0.5,
    };
    let bits = |k: &[KinematicsSum<2>]| -> Vec<u64> {
        k.iter()
            .flat_map(|k| k.components())
            .map(f64::to_bits)
            .collect()
    };
    let mut verlet = VerletList::new(&p, &domain, &kernel, H);
    let reference = bits(&symmetric_sum(verlet.list(), &pass));
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let again = pool.install(|| bits(&symmetric_sum(verlet.list(), &pass)));
        assert!(again == reference, "{threads} threads");
    }
    let fused = verlet.update_with(&p, &domain, &kernel, H, &pass);
    assert!(bits(&fused) == reference, "fused with the update");
}
