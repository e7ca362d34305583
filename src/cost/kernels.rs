//! Kernel choice: SPH interpolation and gradient error of each kernel against neighbour number,
//! with the cost per particle (issue 7).
//!
//! # What is measured
//!
//! For a smooth periodic field `f` sampled at particles `x_i` of volume `V_j = m_j/ρ_j`, the SPH
//! interpolant and the difference form of the SPH gradient (Monaghan 2005, "Smoothed particle
//! hydrodynamics", Rep. Prog. Phys. 68, 1703, §2: the kernel estimate and its particle
//! approximation, and the gradient written with `f_j − f_i` so that it vanishes for a constant)
//! are
//!
//! ```text
//! ⟨f⟩_i  = Σ_j V_j f_j W(|x_i − x_j|, h)                       (self term j = i included)
//! ⟨∇f⟩_i = Σ_{j≠i} V_j (f_j − f_i) ∇_i W_ij,   ∇_i W_ij = W'(r_ij) (x_i − x_j)/r_ij,
//! ```
//!
//! with `V_j = Δx²` (`m = ρ_ref Δx^d`, `ρ_j = ρ_ref`, docs/conventions.md). The error of each is
//! the relative rms over the particles against the exact field:
//! `e_f = [Σ_i (⟨f⟩_i − f(x_i))² / Σ_i f(x_i)²]^½` and
//! `e_∇ = [Σ_i |⟨∇f⟩_i − ∇f(x_i)|² / Σ_i |∇f(x_i)|²]^½`.
//!
//! # Setup
//!
//! Units h = 1 (docs/conventions.md). Particles sit on a square lattice of spacing Δx in a periodic
//! box `L × W`, each displaced by an independent uniform jitter in `[−ε Δx, ε Δx]` per component
//! ([`JitteredLattice`], a seeded SplitMix64), so the error is the discretisation error of a
//! disordered particle set rather than the spectral (aliasing) error of a perfect lattice. The
//! field is the plane wave `f(x, y) = sin(2πx/L)`. At fixed h the knob `h/Δx` is raised, so the
//! neighbour number grows as `π (R h/Δx)²` (R the kernel's support in units of h) while the
//! smoothing bias stays fixed: the continuous kernel estimate of a plane wave is `Ŵ(k) f`, with
//! `1 − Ŵ(k) ≈ k²⟨r²⟩_W/4` in 2D (`⟨r²⟩_W = ∫ r² W d²r`, at most 1.0 h², for the Gaussian), and
//! the difference gradient has the same relative bias.
//!
//! The box is a long periodic strip, `L = 200 h`, `W = 8 h` ([`StudyConfig::full`]): the bias is
//! then at most `(2π/200)²/4 ≈ 2.5·10⁻⁴`, below both of the [`choice_table`] thresholds, so the
//! curves show the discretisation error. (A square box of side `L = 10 h` carrying
//! `sin(2πx/L) sin(2πy/L)` has a fixed bias of 10–18 % for these kernels, which hides every
//! difference between them.) The width only has to exceed twice the search radius (support plus
//! jitter margin) so that minimum images are unique. `h/Δx` runs over 1, 1.25, …, 3 (quick
//! mode: 1, 1.5, …, 3) so that `L/Δx` and `W/Δx` are integers; the jitter is `ε = 0.1`.
//!
//! Neighbours are found from the lattice offsets within the search radius `R h/Δx + 2√2 ε`
//! (cells), which contain every particle within the support since a pair's separation differs
//! from its lattice offset by at most `2√2 ε Δx`; each candidate is then tested against the
//! support radius, as a cell list would be. The cost per particle is the median wall time of a
//! full pass over all particles ([`crate::cost::timed`], one pass per round, the rounds taken
//! round-robin over the kernels so that each sees the same machine load) divided by the
//! particle count.
//!
//! # The picture (Dehnen & Aly 2012)
//!
//! Dehnen & Aly (2012, "Improving convergence in smoothed particle hydrodynamics simulations
//! without pairing instability", MNRAS 425, 1068) plot the error of SPH estimates against the
//! neighbour number for each kernel; that is the picture here. On a jittered lattice the
//! first-order perturbation of the sums in the displacements gives the error's expectation
//! (h = 1):
//!
//! ```text
//! e_f ≈ ε Δx² (I₁/3)^½,   I₁ = ∫ W'(r)² d²r,
//! e_∇ ≈ ε Δx² (J/3)^½,    J  = ∫ [W'² + ½ (r W'' + W')²] d²r,
//! ```
//!
//! (`1/3` is the variance of a unit uniform jitter); tests/cost_kernels.rs checks the measured
//! errors against these to a few per cent. With `Δx² ≈ π R²/N_nb` both fall as `1/N_nb`, with
//! the kernel's constant `π R² (I₁/3)^½` (or `J`) setting the level at equal neighbour number:
//! `R² (I₁/3)^½` is 1.91 for the cubic spline, 2.22 / 2.93 / 3.65 for Wendland C2 / C4 / C6,
//! 2.40 for the quartic, 2.88 for the quintic and 2.93 for the Gaussian. On a static disordered
//! set the cubic spline is thus the most accurate per neighbour; what the Wendland kernels buy
//! (Dehnen & Aly) is freedom from the pairing instability at large N_nb, which a static sum does
//! not test. The truncated Gaussian's gradient also has a floor of `10 e⁻⁹ ≈ 1.2·10⁻³`
//! ([`gradient_floor`]).

use std::f64::consts::TAU;

use crate::cost::{Curve, WorkPoint, WorkPrecision, median, timed};
use crate::kernel::{Kernel, KernelError, KernelName};
use crate::random::uniform;

/// Errors of the kernel-choice study's inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KernelStudyError {
    /// A lattice with no cells or a spacing that is not positive and finite.
    #[error(
        "a lattice needs at least one cell per side and a positive spacing (got {nx} × {ny}, Δx = {dx})"
    )]
    BadLattice {
        /// Cells along x.
        nx: usize,
        /// Cells along y.
        ny: usize,
        /// The spacing.
        dx: f64,
    },
    /// A jitter outside `[0, 0.5)` (two particles could coincide at 0.5).
    #[error("jitter {jitter} (fraction of Δx) must lie in [0, 0.5)")]
    BadJitter {
        /// The jitter given.
        jitter: f64,
    },
    /// A smoothing length that is not positive and finite.
    #[error("smoothing length {h} must be positive and finite")]
    BadSmoothingLength {
        /// The smoothing length given.
        h: f64,
    },
    /// A kernel in another dimension than the lattice's (2).
    #[error("the study's lattice is 2D, the kernel is {dim}D")]
    KernelDimension {
        /// The kernel's dimension.
        dim: usize,
    },
    /// A box side not longer than twice the neighbour search radius.
    #[error(
        "box side {side} is not longer than twice the search radius {radius} (support plus jitter margin)"
    )]
    BoxTooSmall {
        /// The shorter box side.
        side: f64,
        /// The search radius.
        radius: f64,
    },
    /// A field with another length than the particle count.
    #[error("field has {got} values for {expected} particles")]
    FieldLength {
        /// Values given.
        got: usize,
        /// Particles.
        expected: usize,
    },
    /// An `h/Δx` for which a box side is not a whole number of lattice cells.
    #[error("h/Δx = {h_over_dx} makes the box side {side} h a non-integer {cells} cells")]
    NotCommensurate {
        /// The knob value.
        h_over_dx: f64,
        /// The box side in units of h.
        side: f64,
        /// `side · h/Δx`.
        cells: f64,
    },
    /// No `h/Δx` values, or ones that are not positive or not increasing.
    #[error("h/Δx values must be positive and increasing (got {values:?})")]
    BadKnob {
        /// The values given.
        values: Vec<f64>,
    },
    /// A kernel that could not be built.
    #[error(transparent)]
    Kernel(#[from] KernelError),
}

/// A periodic `nx × ny` square lattice of spacing Δx, each site `((a + ½)Δx, (b + ½)Δx)`
/// displaced by an independent uniform jitter in `[−ε Δx, ε Δx]` per component. Particle
/// `i = a·ny + b` belongs to site `(a, b)`; positions are not wrapped back into the box (a
/// particle may sit up to `ε Δx` outside it), images are taken by the neighbour sums.
#[derive(Clone, Debug)]
pub struct JitteredLattice {
    nx: usize,
    ny: usize,
    dx: f64,
    jitter: f64,
    positions: Vec<[f64; 2]>,
}

impl JitteredLattice {
    /// The lattice with `nx × ny` cells of spacing `dx`, jitter `jitter` (fraction of Δx, in
    /// `[0, 0.5)`; 0 gives the perfect lattice) drawn from SplitMix64 ([`uniform`]) seeded with `seed`.
    pub fn new(
        nx: usize,
        ny: usize,
        dx: f64,
        jitter: f64,
        seed: u64,
    ) -> Result<Self, KernelStudyError> {
        if nx == 0 || ny == 0 || !(dx.is_finite() && dx > 0.0) {
            return Err(KernelStudyError::BadLattice { nx, ny, dx });
        }
        if !(0.0..0.5).contains(&jitter) {
            return Err(KernelStudyError::BadJitter { jitter });
        }
        let mut state = seed;
        let mut positions = Vec::with_capacity(nx * ny);
        for a in 0..nx {
            for b in 0..ny {
                let x = (a as f64 + 0.5 + jitter * uniform(&mut state)) * dx;
                let y = (b as f64 + 0.5 + jitter * uniform(&mut state)) * dx;
                positions.push([x, y]);
            }
        }
        Ok(JitteredLattice {
            nx,
            ny,
            dx,
            jitter,
            positions,
        })
    }

    /// Cells `(nx, ny)`.
    pub fn cells(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The spacing Δx.
    pub fn spacing(&self) -> f64 {
        self.dx
    }

    /// The jitter ε (fraction of Δx).
    pub fn jitter(&self) -> f64 {
        self.jitter
    }

    /// The periodic box `[nx Δx, ny Δx]`.
    pub fn box_size(&self) -> [f64; 2] {
        [self.nx as f64 * self.dx, self.ny as f64 * self.dx]
    }

    /// The particle volume `V = m/ρ = Δx²`.
    pub fn volume(&self) -> f64 {
        self.dx * self.dx
    }

    /// Particle positions, index `a·ny + b`.
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.positions
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Never true (a lattice has at least one cell).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

/// One row of lattice offsets: `da` and every `db` in `−db_max ..= db_max`.
#[derive(Clone, Copy, Debug)]
struct OffsetRow {
    da: i64,
    db_max: i64,
}

/// The SPH sums of one kernel at one smoothing length over a [`JitteredLattice`]: the
/// interpolant and the difference-form gradient of the module docs, each neighbour found from
/// the lattice offsets within the search radius and kept if `r < R h`.
#[derive(Clone, Debug)]
pub struct NeighbourSum<'a> {
    kernel: &'a Kernel,
    lattice: &'a JitteredLattice,
    inv_h: f64,
    w_scale: f64,
    dw_scale: f64,
    support2: f64,
    rows: Vec<OffsetRow>,
    mean_neighbours: f64,
}

impl<'a> NeighbourSum<'a> {
    /// The sums of the 2D `kernel` at smoothing length `h` over `lattice`. Fails unless both box
    /// sides exceed twice the search radius `R h + 2√2 ε Δx` (so that every neighbour is found
    /// once, by its minimum image).
    pub fn new(
        kernel: &'a Kernel,
        lattice: &'a JitteredLattice,
        h: f64,
    ) -> Result<Self, KernelStudyError> {
        if kernel.dim() != 2 {
            return Err(KernelStudyError::KernelDimension { dim: kernel.dim() });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(KernelStudyError::BadSmoothingLength { h });
        }
        let support = kernel.support() * h;
        // Search radius in cells: the support plus the largest change of a separation by the
        // jitter of both particles, 2√2 ε Δx, plus a rounding guard.
        let search = support / lattice.dx + 2.0 * 2f64.sqrt() * lattice.jitter + 1e-9;
        let [lx, ly] = lattice.box_size();
        let side = lx.min(ly);
        if side <= 2.0 * search * lattice.dx {
            return Err(KernelStudyError::BoxTooSmall {
                side,
                radius: search * lattice.dx,
            });
        }
        let m = search.floor() as i64;
        let rows = (-m..=m)
            .map(|da| OffsetRow {
                da,
                db_max: (search * search - (da * da) as f64).max(0.0).sqrt().floor() as i64,
            })
            .collect();
        let hd = h * h;
        let mut sum = NeighbourSum {
            kernel,
            lattice,
            inv_h: 1.0 / h,
            w_scale: 1.0 / hd,
            dw_scale: 1.0 / (hd * h),
            support2: support * support,
            rows,
            mean_neighbours: 0.0,
        };
        let mut count = 0usize;
        sum.for_each_pair(|_, _, r2, _| {
            if r2 > 0.0 {
                count += 1;
            }
        });
        sum.mean_neighbours = count as f64 / lattice.len() as f64;
        Ok(sum)
    }

    /// The mean number of particles within the support `r < R h`, self excluded.
    pub fn mean_neighbours(&self) -> f64 {
        self.mean_neighbours
    }

    /// The number of candidate pairs per particle (lattice offsets in the search radius, self
    /// included): the work a pass does besides the kernel evaluations.
    pub fn candidates(&self) -> usize {
        self.rows.iter().map(|r| (2 * r.db_max + 1) as usize).sum()
    }

    /// Calls `visit(i, j, r², x_i − x_j)` for every particle `i` and every `j` (self included,
    /// `r² = 0`) with `|x_i − x_j| < R h`, the separation taken to `j`'s image at the lattice
    /// offset (the minimum image, since the box exceeds twice the search radius).
    #[inline(always)]
    fn for_each_pair(&self, mut visit: impl FnMut(usize, usize, f64, [f64; 2])) {
        let lat = self.lattice;
        let (nx, ny) = (lat.nx as i64, lat.ny as i64);
        let [lx, ly] = lat.box_size();
        let pos = &lat.positions;
        for a in 0..nx {
            for b in 0..ny {
                let i = (a * ny + b) as usize;
                let xi = pos[i];
                for row in &self.rows {
                    let (ja, sx) = wrap(a + row.da, nx, lx);
                    let base = ja * ny;
                    for db in -row.db_max..=row.db_max {
                        let (jb, sy) = wrap(b + db, ny, ly);
                        let j = (base + jb) as usize;
                        let xj = pos[j];
                        let d = [xi[0] - (xj[0] + sx), xi[1] - (xj[1] + sy)];
                        let r2 = d[0] * d[0] + d[1] * d[1];
                        if r2 < self.support2 {
                            visit(i, j, r2, d);
                        }
                    }
                }
            }
        }
    }

    fn check(&self, f: &[f64]) -> Result<(), KernelStudyError> {
        if f.len() != self.lattice.len() {
            return Err(KernelStudyError::FieldLength {
                got: f.len(),
                expected: self.lattice.len(),
            });
        }
        Ok(())
    }

    /// The SPH interpolant `⟨f⟩_i = Σ_j V_j f_j W(|x_i − x_j|, h)`, self term included
    /// (Monaghan 2005, §2), for the field values `f` at the particles.
    pub fn interpolate(&self, f: &[f64]) -> Result<Vec<f64>, KernelStudyError> {
        self.check(f)?;
        let v = self.lattice.volume() * self.w_scale;
        let mut out = vec![0.0; f.len()];
        self.for_each_pair(|i, j, r2, _| {
            out[i] += v * f[j] * self.kernel.w(r2.sqrt() * self.inv_h);
        });
        Ok(out)
    }

    /// The difference-form SPH gradient
    /// `⟨∇f⟩_i = Σ_{j≠i} V_j (f_j − f_i) W'(r_ij) (x_i − x_j)/r_ij` (Monaghan 2005, §2), exactly
    /// zero for a constant field.
    pub fn gradient(&self, f: &[f64]) -> Result<Vec<[f64; 2]>, KernelStudyError> {
        self.check(f)?;
        let v = self.lattice.volume() * self.dw_scale;
        let mut out = vec![[0.0; 2]; f.len()];
        self.for_each_pair(|i, j, r2, d| {
            if r2 > 0.0 {
                let r = r2.sqrt();
                let c = v * (f[j] - f[i]) * self.kernel.dw(r * self.inv_h) / r;
                out[i][0] += c * d[0];
                out[i][1] += c * d[1];
            }
        });
        Ok(out)
    }
}

/// The index `k` wrapped into `0..n` and the image shift (a multiple of the box side `l`) that
/// takes the wrapped particle's position to the unwrapped site's.
#[inline(always)]
fn wrap(k: i64, n: i64, l: f64) -> (i64, f64) {
    if k < 0 {
        (k + n, -l)
    } else if k >= n {
        (k - n, l)
    } else {
        (k, 0.0)
    }
}

/// The study's setup: box, knob values, jitter, seed and timing repeats (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Box length along x in units of h; the test field is `sin(2πx/L)`.
    pub length: f64,
    /// Box width along y in units of h; more than twice the largest search radius.
    pub width: f64,
    /// The `h/Δx` values, increasing; `length · h/Δx` and `width · h/Δx` must be integers.
    pub h_over_dx: Vec<f64>,
    /// Jitter ε as a fraction of Δx (uniform in `[−ε, ε]` per component).
    pub jitter: f64,
    /// Seed of the jitter (the lattice of knob value `n` uses `seed + n`).
    pub seed: u64,
    /// Timed passes per point (the median is reported).
    pub repeat: usize,
}

impl StudyConfig {
    /// The full study: `L × W = 200 h × 8 h`, `h/Δx = 1, 1.25, …, 3`, ε = 0.1, 5 timed passes.
    pub fn full() -> Self {
        StudyConfig {
            length: 200.0,
            width: 8.0,
            h_over_dx: (0..=8).map(|n| 1.0 + 0.25 * n as f64).collect(),
            jitter: 0.1,
            seed: 7,
            repeat: 5,
        }
    }

    /// The quick study: the same box and jitter, `h/Δx = 1, 1.5, …, 3`, one timed pass.
    pub fn quick() -> Self {
        StudyConfig {
            h_over_dx: (0..=4).map(|n| 1.0 + 0.5 * n as f64).collect(),
            repeat: 1,
            ..StudyConfig::full()
        }
    }

    /// The configuration of [`kernel_study`]`(quick)`.
    pub fn new(quick: bool) -> Self {
        if quick {
            StudyConfig::quick()
        } else {
            StudyConfig::full()
        }
    }

    /// Cells along a side of `side` h at `h/Δx = eta`, if a whole number.
    fn cells(&self, side: f64, eta: f64) -> Result<usize, KernelStudyError> {
        let cells = side * eta;
        let n = cells.round();
        if !(n >= 1.0 && (cells - n).abs() <= 1e-9 * n) {
            return Err(KernelStudyError::NotCommensurate {
                h_over_dx: eta,
                side,
                cells,
            });
        }
        Ok(n as usize)
    }
}

/// The test field `f = sin(2πx/L)` and its gradient `(2π/L) cos(2πx/L) x̂` at the particles.
pub fn plane_wave(lattice: &JitteredLattice) -> (Vec<f64>, Vec<[f64; 2]>) {
    let k = TAU / lattice.box_size()[0];
    lattice
        .positions()
        .iter()
        .map(|p| ((k * p[0]).sin(), [k * (k * p[0]).cos(), 0.0]))
        .unzip()
}

/// Relative rms error `[Σ|a − b|² / Σ|b|²]^½` of vectors of any length `D`.
pub fn relative_rms<const D: usize>(approx: &[[f64; D]], exact: &[[f64; D]]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (a, b) in approx.iter().zip(exact) {
        for c in 0..D {
            num += (a[c] - b[c]) * (a[c] - b[c]);
            den += b[c] * b[c];
        }
    }
    (num / den).sqrt()
}

/// The two studies for `config` (see [`kernel_study`]).
pub fn run_study(config: &StudyConfig) -> Result<Vec<WorkPrecision>, KernelStudyError> {
    let etas = &config.h_over_dx;
    if etas.is_empty()
        || etas.iter().any(|e| !(e.is_finite() && *e > 0.0))
        || etas.windows(2).any(|w| w[1] <= w[0])
    {
        return Err(KernelStudyError::BadKnob {
            values: etas.clone(),
        });
    }
    let kernels = KernelName::ALL
        .iter()
        .map(|&name| Kernel::new(name, 2))
        .collect::<Result<Vec<_>, _>>()?;
    let mut interp: Vec<Vec<WorkPoint>> = vec![Vec::new(); kernels.len()];
    let mut grad: Vec<Vec<WorkPoint>> = vec![Vec::new(); kernels.len()];
    for (n, &eta) in etas.iter().enumerate() {
        let nx = config.cells(config.length, eta)?;
        let ny = config.cells(config.width, eta)?;
        let lattice = JitteredLattice::new(
            nx,
            ny,
            1.0 / eta,
            config.jitter,
            config.seed.wrapping_add(n as u64),
        )?;
        let (f, g) = plane_wave(&lattice);
        let f1: Vec<[f64; 1]> = f.iter().map(|&x| [x]).collect();
        let particles = lattice.len() as f64;
        let sums = kernels
            .iter()
            .map(|kernel| NeighbourSum::new(kernel, &lattice, 1.0))
            .collect::<Result<Vec<_>, _>>()?;
        // Timed passes round-robin over the kernels, one pass of each sum per round, so that
        // every kernel at this h/Δx sees the same load on a shared machine; the reported time
        // is the median over the rounds, the errors are those of the first round's passes.
        let rounds = config.repeat.max(1);
        let mut times = vec![[Vec::with_capacity(rounds), Vec::with_capacity(rounds)]; sums.len()];
        for round in 0..rounds {
            for (k, sum) in sums.iter().enumerate() {
                let (t, value) = timed(1, || sum.interpolate(&f));
                times[k][0].push(t);
                if round == 0 {
                    let value: Vec<[f64; 1]> = value?.into_iter().map(|x| [x]).collect();
                    interp[k].push(WorkPoint {
                        knob: sum.mean_neighbours(),
                        seconds: 0.0,
                        error: relative_rms(&value, &f1),
                    });
                }
                let (t, value) = timed(1, || sum.gradient(&f));
                times[k][1].push(t);
                if round == 0 {
                    grad[k].push(WorkPoint {
                        knob: sum.mean_neighbours(),
                        seconds: 0.0,
                        error: relative_rms(&value?, &g),
                    });
                }
            }
        }
        for (k, [ti, tg]) in times.iter_mut().enumerate() {
            interp[k][n].seconds = median(ti) / particles;
            grad[k][n].seconds = median(tg) / particles;
        }
    }
    let curves = |points: Vec<Vec<WorkPoint>>| {
        kernels
            .iter()
            .zip(points)
            .map(|(kernel, points)| Curve {
                method: kernel.name().as_str().to_string(),
                points,
            })
            .collect()
    };
    let setup = format!(
        "2D square lattice, h/Δx = {}…{}, jitter ±{}Δx, periodic {} h × {} h box",
        etas[0],
        etas[etas.len() - 1],
        config.jitter,
        config.length,
        config.width
    );
    let knob = "mean neighbour number N_nb (particles within the support, self excluded)";
    Ok(vec![
        WorkPrecision {
            name: "cost_kernel_interpolation".into(),
            title: format!("SPH interpolation error against neighbour number ({setup})"),
            knob: knob.into(),
            error: "relative rms error of ⟨f⟩ = Σ V_j f_j W_ij".into(),
            reference: format!(
                "f = sin(2πx/L) at the particles, L = {} h (smoothing bias ≤ {:.1e})",
                config.length,
                smoothing_bias_bound(config.length)
            ),
            curves: curves(interp),
            floor: interpolation_floor(config.length),
            slack: 0.0,
            order: None,
        },
        WorkPrecision {
            name: "cost_kernel_gradient".into(),
            title: format!("SPH gradient error against neighbour number ({setup})"),
            knob: knob.into(),
            error: "relative rms error of ⟨∇f⟩ = Σ V_j (f_j − f_i) ∇W_ij".into(),
            reference: format!(
                "∇f = (2π/L) cos(2πx/L) x̂ at the particles, L = {} h (smoothing bias ≤ {:.1e})",
                config.length,
                smoothing_bias_bound(config.length)
            ),
            curves: curves(grad),
            floor: gradient_floor(config.length),
            slack: 0.0,
            order: None,
        },
    ])
}

/// The level below which the interpolation error need not fall with the neighbour number: the
/// smoothing bias plus the truncated Gaussian's missing mass `e⁻⁹ ≈ 1.2·10⁻⁴` (2D). The errors are
/// deterministic (seeded jitter, no fit), so the studies allow no slack.
pub fn interpolation_floor(length: f64) -> f64 {
    smoothing_bias_bound(length) + (-9f64).exp()
}

/// The level below which the gradient error need not fall with the neighbour number: the
/// smoothing bias plus the truncated Gaussian's first-moment defect. For a linear field the
/// difference gradient tends to `[∫_{r<3} W − π 3² W(3)] ∇f = (1 − 10 e⁻⁹) ∇f` (divergence
/// theorem on the disc; the jump of W at the cut-off), a relative error `10 e⁻⁹ ≈ 1.2·10⁻³`.
pub fn gradient_floor(length: f64) -> f64 {
    smoothing_bias_bound(length) + 10.0 * (-9f64).exp()
}

/// The median of a non-empty sample (the upper one of the middle pair, as [`timed`]).
/// The leading smoothing bias `k²⟨r²⟩_W/4` of a plane wave of wavelength `length` (units of h)
/// for the widest kernel here, the Gaussian (`⟨r²⟩_W = 1`).
fn smoothing_bias_bound(length: f64) -> f64 {
    let k = TAU / length;
    k * k / 4.0
}

/// The kernel-choice work-precision study of issue 7: for each kernel of [`KernelName::ALL`]
/// in 2D, the relative rms error of the SPH interpolant (study `cost_kernel_interpolation`) and
/// of the difference-form SPH gradient (study `cost_kernel_gradient`) of `sin(2πx/L)` on a
/// jittered periodic square lattice, against the mean neighbour number, with the median wall
/// time per particle of one pass of the sum (module docs for the equations and the setup).
///
/// One curve per kernel (method = the kernel's CLI name); point `n` of every curve is at
/// `h/Δx = StudyConfig::new(quick).h_over_dx[n]` ([`h_over_dx_values`]), so the points run
/// from the fewest neighbours to the most. Full mode takes about 7 s, quick mode about 1 s
/// (release build, one core).
pub fn kernel_study(quick: bool) -> Vec<WorkPrecision> {
    run_study(&StudyConfig::new(quick)).expect("the built-in study configurations are valid")
}

/// The `h/Δx` of each point of [`kernel_study`]`(quick)`'s curves, in order.
pub fn h_over_dx_values(quick: bool) -> Vec<f64> {
    StudyConfig::new(quick).h_over_dx
}

/// The error levels [`choice_table`] reports.
pub const CHOICE_THRESHOLDS: [f64; 2] = [1e-2, 1e-3];

/// A markdown table for choosing a kernel: one row per kernel, and for each study and each of
/// [`CHOICE_THRESHOLDS`] the first point (fewest neighbours) whose error is below the threshold,
/// as `N_nb (h/Δx), cost per particle`, or `not reached (N_nb ≤ largest tested)`.
///
/// `h_over_dx[n]` is the `h/Δx` of point `n` of every curve ([`h_over_dx_values`]); a point
/// beyond the list is shown without it.
pub fn choice_table(studies: &[WorkPrecision], h_over_dx: &[f64]) -> String {
    let mut methods: Vec<&str> = Vec::new();
    for c in studies.iter().flat_map(|s| &s.curves) {
        if !methods.contains(&c.method.as_str()) {
            methods.push(&c.method);
        }
    }
    let label = |s: &WorkPrecision| {
        s.name
            .strip_prefix("cost_kernel_")
            .unwrap_or(&s.name)
            .to_string()
    };
    let mut out = String::from("| kernel |");
    let mut rule = String::from("|---|");
    for s in studies {
        for t in CHOICE_THRESHOLDS {
            out += &format!(" {} < {t:.0e} |", label(s));
            rule += "---|";
        }
    }
    out += "\n";
    out += &rule;
    out += "\n";
    for m in methods {
        out += &format!("| {m} |");
        for s in studies {
            let curve = s.curves.iter().find(|c| c.method == m);
            for t in CHOICE_THRESHOLDS {
                out += &format!(" {} |", choice_cell(curve, t, h_over_dx));
            }
        }
        out += "\n";
    }
    out += "\nCells: mean neighbour number N_nb (h/Δx) at the first point whose relative rms error \
            is below the threshold, and the cost per particle of one pass of the sum there.\n";
    out
}

fn choice_cell(curve: Option<&Curve>, threshold: f64, h_over_dx: &[f64]) -> String {
    let Some(curve) = curve else {
        return "–".into();
    };
    match curve.points.iter().position(|p| p.error < threshold) {
        Some(n) => {
            let p = &curve.points[n];
            let eta = h_over_dx
                .get(n)
                .map(|e| format!(" (h/Δx {e})"))
                .unwrap_or_default();
            format!("{:.0}{eta}, {}", p.knob, format_seconds(p.seconds))
        }
        None => {
            let most = curve.points.iter().map(|p| p.knob).fold(0.0, f64::max);
            format!("not reached (N_nb ≤ {most:.0})")
        }
    }
}

/// Seconds as ns (below 1 µs) or µs, three significant digits.
fn format_seconds(s: f64) -> String {
    let (value, unit) = if s < 1e-6 {
        (s * 1e9, "ns")
    } else {
        (s * 1e6, "µs")
    };
    let decimals = if value >= 100.0 {
        0
    } else if value >= 10.0 {
        1
    } else {
        2
    };
    format!("{value:.decimals$} {unit}")
}
