//! The dispersion relation of total Lagrangian SPH ([`crate::scheme::total_lagrangian`]) on a
//! lattice, in closed form; its dual-number linearisation is
//! [`super::linearised::LinearisedDispersion::total_lagrangian`].
//!
//! # Background and units
//!
//! The reference lattice has spacing `q = ΔX/h` (h = 1 in the reference configuration),
//! reference density `ρ_ref = 1`, volumes `V = q^d` and masses `m = V`. The material's P-wave
//! modulus is the unit of stress, `ρ_ref c² = 1`: `λ_L + 2μ = 1` in 2D (plane strain) and 3D,
//! `E = 1` in a 1D bar ([`analysis_material`]). The background stress `s` is the Cauchy stress
//! of the isotropic stretch `F0 = λ I` that produces it
//! ([`crate::scheme::total_lagrangian::Constitutive::stretch_for_stress`]), in units of
//! `ρ_ref c²`: a stretched body, not a fluid with a pressure.
//!
//! # Closed form
//!
//! The scheme is the gradient of the energy `Σ_i V Ψ(F_i)` with `F_i` linear in the positions,
//! so a Bloch mode `u_j = U e^{ik·X_j}` has `δF_i = U ⊗ iγ(k) e^{ik·X_i}` with
//!
//! ```text
//! γ(k) = −Σ_j V sin(k·R_j) W'(|R_j|) B R̂_j,        B = [Σ_j V |W'(|R_j|)| R_j R̂_jᵀ]⁻¹,
//! ```
//!
//! and `D(k) = Q(γ)/ρ_ref` with the acoustic tensor `Q(n)_ac = ∂P_ab/∂F_cd n_b n_d` at `F0`:
//!
//! ```text
//! Q(γ) = c_⊥ |γ|² I + (c_∥ − c_⊥) γ ⊗ γ / |γ|²·|γ|²,
//! SVK:   c_∥ = S0 + λ²(λ_L + 2μ),  c_⊥ = S0 + λ² μ,  S0 = (d λ_L + 2μ)(λ² − 1)/2
//!        (1D: c = E (3λ² − 1)/2),
//! Hooke: c_∥ = λ_L + 2μ,  c_⊥ = μ (1D: c = E).
//! ```
//!
//! `γ(k) → k` for long waves (the continuum's `ω² = c² k²`), and γ vanishes wherever the
//! kernel's discrete sine transform does: on every lattice at the zone-boundary points where
//! `sin(k·R_j) = 0` for all j (the chain's k = π, the square's (π, π)), whatever the kernel and
//! spacing. There `D = 0`: zero-energy (hourglass) modes, neutral. No kernel or spacing makes
//! `ω²` negative unless the material itself loses strong ellipticity (`c_⊥ < 0` or `c_∥ < 0`,
//! SVK under strong compression): unlike Eulerian SPH, the scheme has no tensile instability.
//!
//! Ganzenmüller's hourglass force adds, linearised about the stretched lattice (its error
//! vector vanishes there, so the stretch drops out),
//!
//! ```text
//! D_HG(k) = (α E V / 2ρ_ref) Σ_j W(|R_j|)/|R_j|² R̂_j R̂_jᵀ [2(1 − cos k·R_j) − (γ·R_j) sin k·R_j],
//! ```
//!
//! which is `O(k⁴)` for long waves (it does not act on linear fields) and positive where
//! `γ = 0`: it turns the neutral zero-energy modes into oscillating ones.

// Index loops over the tensor components mirror the formulas (D_ab, γ_a, B_ab).
#![allow(clippy::needless_range_loop)]

use serde::Serialize;

use super::dispersion::StabilityError;
use super::eigen::eigenvalues_small;
use super::linearised::check;
use crate::kernel::Kernel;
use crate::lattice::{Lattice, Vec3, dot, norm};
use crate::scheme::Elastic;
use crate::scheme::total_lagrangian::{Constitutive, lame};

/// The total Lagrangian scheme's parameters in the analysis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TotalLagrangianChoice {
    /// The law that gives P from F.
    pub law: Constitutive,
    /// Poisson's ratio ν in (−1, ½) (2D and 3D).
    pub poisson_ratio: f64,
    /// Ganzenmüller's hourglass coefficient α ≥ 0 (0: none).
    pub hourglass: f64,
}

/// ν = 0.25 unless given (λ_L = μ, the Poisson solid).
pub const DEFAULT_POISSON_RATIO: f64 = 0.25;

impl Default for TotalLagrangianChoice {
    fn default() -> Self {
        TotalLagrangianChoice {
            law: Constitutive::SaintVenantKirchhoff,
            poisson_ratio: DEFAULT_POISSON_RATIO,
            hourglass: 0.0,
        }
    }
}

/// The material of the analysis in dimension `dim`: P-wave modulus 1 (`λ_L + 2μ = 1`, so
/// `E = (1+ν)(1−2ν)/(1−ν)`), or `E = 1` for a 1D bar.
pub fn analysis_material(dim: usize, poisson_ratio: f64) -> Elastic {
    let nu = poisson_ratio;
    Elastic {
        youngs_modulus: if dim == 1 {
            1.0
        } else {
            (1.0 + nu) * (1.0 - 2.0 * nu) / (1.0 - nu)
        },
        poisson_ratio: nu,
    }
}

/// The stretch λ of the background state at stress `stress` (units of the P-wave modulus), or
/// the error naming the range the law reaches.
pub fn background_stretch(
    law: Constitutive,
    dim: usize,
    material: &Elastic,
    stress: f64,
) -> Result<f64, StabilityError> {
    law.stretch_for_stress(dim, material, stress)
        .map_err(|(lo, hi)| StabilityError::BadStretch {
            stress,
            law: law.as_str(),
            lo,
            hi,
        })
}

/// The checked background of the analysis: `(material, λ)` for `kernel` on `lattice` at
/// spacing q and stress s ([`analysis_material`], [`background_stretch`]).
pub fn background(
    kernel: &Kernel,
    lattice: &Lattice,
    spacing: f64,
    stress: f64,
    choice: &TotalLagrangianChoice,
) -> Result<(Elastic, f64), StabilityError> {
    check(lattice, kernel.dim(), spacing)?;
    check_choice(choice)?;
    let material = analysis_material(lattice.dim(), choice.poisson_ratio);
    let stretch = background_stretch(choice.law, lattice.dim(), &material, stress)?;
    Ok((material, stretch))
}

/// Checks ν and α: one line naming the value and the accepted range.
pub fn check_choice(choice: &TotalLagrangianChoice) -> Result<(), StabilityError> {
    let nu = choice.poisson_ratio;
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(StabilityError::BadMaterial(format!(
            "Poisson's ratio {nu} is out of range (expected -1 < ν < 0.5)"
        )));
    }
    let a = choice.hourglass;
    if !(a.is_finite() && (0.0..=crate::limits::MAX_HOURGLASS).contains(&a)) {
        return Err(StabilityError::BadMaterial(format!(
            "the hourglass coefficient {a} is out of range (expected 0 <= C <= {})",
            crate::limits::MAX_HOURGLASS
        )));
    }
    Ok(())
}

/// What becomes of a mode: it grows, stays (ω² = 0 to round-off: a zero-energy mode), or
/// oscillates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// ω² < 0 (or complex): grows.
    Growing,
    /// ω² = 0 to round-off.
    Neutral,
    /// ω² > 0: oscillates.
    Oscillating,
}

impl ModeKind {
    /// The kind of ω² `(re, im)` with `floor` the round-off level of ω².
    pub fn of(re: f64, im: f64, floor: f64) -> ModeKind {
        if im.abs() > floor || re < -floor {
            ModeKind::Growing
        } else if re <= floor {
            ModeKind::Neutral
        } else {
            ModeKind::Oscillating
        }
    }

    /// The name in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            ModeKind::Growing => "growing",
            ModeKind::Neutral => "neutral",
            ModeKind::Oscillating => "oscillating",
        }
    }
}

/// One neighbour site of the closed form.
#[derive(Clone, Copy, Debug)]
struct Site {
    /// `R` in units of ΔX.
    r: Vec3,
    /// `W(|R|)`.
    w: f64,
    /// `W'(|R|)`.
    dw: f64,
    /// `|R|` (units of h).
    dist: f64,
}

/// The closed-form `D(k)` of total Lagrangian SPH on one lattice at one spacing and stress.
#[derive(Clone, Debug)]
pub struct TotalLagrangianDispersion {
    dim: usize,
    spacing: f64,
    volume: f64,
    /// Half of the neighbour shell within the support.
    half: Vec<Site>,
    /// `B` (the leading `dim × dim` block).
    correction: [[f64; 3]; 3],
    /// `(c_∥, c_⊥)`.
    moduli: (f64, f64),
    stretch: f64,
    /// `α E V / (2 ρ_ref)`.
    hourglass: f64,
}

impl TotalLagrangianDispersion {
    /// The closed form for `kernel` (h = 1) on `lattice` at reference spacing `q` and stress
    /// `s`.
    pub fn new(
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
        choice: TotalLagrangianChoice,
    ) -> Result<Self, StabilityError> {
        let dim = lattice.dim();
        let (material, stretch) = background(kernel, lattice, spacing, stress, &choice)?;
        let volume = spacing.powi(dim as i32);
        let half: Vec<Site> = lattice
            .half_shell(kernel.support() / spacing * (1.0 + 1e-12) + 1e-12)
            .into_iter()
            .filter_map(|r| {
                let dist = norm(&r) * spacing;
                (dist < kernel.support()).then(|| {
                    let (w, dw) = kernel.w_dw_real(dist, 1.0);
                    Site { r, w, dw, dist }
                })
            })
            .collect();
        // A = Σ_j V |W'| R R̂ᵀ over the full shell (twice the half shell).
        let mut a = [[0.0; 3]; 3];
        for s in &half {
            for (p, row) in a.iter_mut().enumerate().take(dim) {
                for (q, x) in row.iter_mut().enumerate().take(dim) {
                    *x += 2.0 * volume * (-s.dw) * s.r[p] * s.r[q] * spacing / s.dist * spacing;
                }
            }
        }
        let correction = invert(&a, dim).ok_or(StabilityError::Shape(
            crate::scheme::shape::ShapeError::Singular {
                matrix: "gradient-correction matrix",
                particle: 0,
                neighbours: 2 * half.len(),
                condition: f64::INFINITY,
            },
        ))?;
        let l2 = stretch * stretch;
        let moduli = if dim == 1 {
            let e = material.youngs_modulus;
            let c = match choice.law {
                Constitutive::Hooke => e,
                Constitutive::SaintVenantKirchhoff => e * (3.0 * l2 - 1.0) / 2.0,
            };
            (c, c)
        } else {
            let (lambda, mu) = lame(&material);
            match choice.law {
                Constitutive::Hooke => (lambda + 2.0 * mu, mu),
                Constitutive::SaintVenantKirchhoff => {
                    let s0 = (dim as f64 * lambda + 2.0 * mu) * (l2 - 1.0) / 2.0;
                    (s0 + l2 * (lambda + 2.0 * mu), s0 + l2 * mu)
                }
            }
        };
        Ok(TotalLagrangianDispersion {
            dim,
            spacing,
            volume,
            half,
            correction,
            moduli,
            stretch,
            hourglass: 0.5 * choice.hourglass * material.youngs_modulus * volume,
        })
    }

    /// The background stretch λ.
    pub fn stretch(&self) -> f64 {
        self.stretch
    }

    /// `(c_∥, c_⊥)`: the longitudinal and transverse moduli of the acoustic tensor at the
    /// background stretch (units ρ_ref c²).
    pub fn moduli(&self) -> (f64, f64) {
        self.moduli
    }

    /// `γ(k)` (units 1/h), k in units of 1/ΔX.
    pub fn gamma(&self, k: &Vec3) -> Vec3 {
        let mut g = [0.0; 3];
        for s in &self.half {
            let f = -2.0 * self.volume * (k_dot(k, &s.r)).sin() * s.dw / s.dist;
            for p in 0..self.dim {
                for q in 0..self.dim {
                    g[p] += f * self.correction[p][q] * s.r[q] * self.spacing;
                }
            }
        }
        g
    }

    /// `D(k)` (symmetric; units c²/h²), k in units of 1/ΔX.
    pub fn matrix(&self, k: &Vec3) -> [[f64; 3]; 3] {
        let dim = self.dim;
        let g = self.gamma(k);
        let g2 = dot(&g, &g);
        let (par, perp) = self.moduli;
        let mut d = [[0.0; 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                d[a][b] = (par - perp) * g[a] * g[b] + if a == b { perp * g2 } else { 0.0 };
            }
        }
        if self.hourglass > 0.0 {
            for s in &self.half {
                let theta = k_dot(k, &s.r);
                let rp: Vec3 = s.r.map(|c| c * self.spacing);
                let weight = 2.0 * self.hourglass * s.w / (s.dist * s.dist)
                    * (4.0 * (0.5 * theta).sin().powi(2) - dot(&g, &rp) * theta.sin());
                for a in 0..dim {
                    for b in 0..dim {
                        d[a][b] += weight * rp[a] * rp[b] / (s.dist * s.dist);
                    }
                }
            }
        }
        d
    }

    /// The round-off level of ω²: a hundred ulps (1e-13) of the largest magnitude the terms
    /// of `D(k)` can take, `(|c_∥| + |c_⊥|) Γ² + α E V Σ_j W/|R_j|² (4 + Γ |R_j|)` with
    /// `Γ = Σ_j V |W'| max|B|` the bound of `|γ|`, so that ω² below it (a zero-energy mode
    /// whose γ vanishes to round-off) counts as zero.
    pub fn omega2_roundoff(&self) -> f64 {
        let b = self
            .correction
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let gamma: f64 = self
            .half
            .iter()
            .map(|s| 2.0 * self.volume * s.dw.abs() * b * self.dim as f64)
            .sum();
        let hourglass: f64 = self
            .half
            .iter()
            .map(|s| 2.0 * self.hourglass * s.w / (s.dist * s.dist) * (4.0 + gamma * s.dist))
            .sum();
        1e-13 * ((self.moduli.0.abs() + self.moduli.1.abs()) * gamma * gamma + hourglass)
    }

    /// The eigenvalues ω² of `D(k)`, ascending.
    pub fn omega2(&self, k: &Vec3) -> Vec<f64> {
        let mut w = eigenvalues_small(&self.matrix(k), self.dim)[..self.dim].to_vec();
        w.sort_by(f64::total_cmp);
        w
    }
}

fn k_dot(k: &Vec3, r: &Vec3) -> f64 {
    k[0] * r[0] + k[1] * r[1] + k[2] * r[2]
}

/// The inverse of the leading `dim × dim` block of a symmetric positive matrix, or `None` if
/// it is singular to round-off.
fn invert(a: &[[f64; 3]; 3], dim: usize) -> Option<[[f64; 3]; 3]> {
    let m = nalgebra::DMatrix::from_fn(dim, dim, |i, j| a[i][j]);
    let inv = m.try_inverse()?;
    let mut out = [[0.0; 3]; 3];
    for i in 0..dim {
        for j in 0..dim {
            out[i][j] = inv[(i, j)];
        }
    }
    out.iter().flatten().all(|x| x.is_finite()).then_some(out)
}
