//! Moving-least-squares shape functions with a linear basis, their gradients, and the kernel
//! gradient correction, in any [`Real`] (so the linearisation differentiates them exactly).
//!
//! # MLS (Belytschko, Krongauz, Organ, Fleming & Krysl 1996, eqs. 2.1–2.12)
//!
//! About the point x, with the shifted and scaled basis `p(y) = [1, y/h]` of the offsets
//! `y_J = x_J − x` and the weights `w_J = V_J W(|x − x_J|)`:
//!
//! ```text
//! M(x) = Σ_J w_J p_J p_Jᵀ,    c = M⁻¹ e₀,    φ_J(x) = cᵀ p_J w_J,
//! ∂_a φ_J = (∂_a c)ᵀ p_J w_J − c_{a+1} w_J / h + cᵀ p_J V_J ∂_a W_J,
//! ∂_a c = −M⁻¹ (∂_a M) c,
//! (∂_a M) c = Σ_K [V_K ∂_a W_K p_K (p_K·c) − w_K (e_{a+1} (p_K·c) + p_K c_{a+1}) / h],
//! ```
//!
//! `∂_a W_J = ∂W(x − x_J)/∂x_a`. The shape functions reproduce every linear field exactly,
//! `Σ_J φ_J f(x_J) = f(x)`, hence `Σ_J φ_J = 1` and `Σ_J ∇φ_J = 0`. The basis is scaled by h
//! so that M is O(1) whatever the length unit; M is singular when the neighbours are too few
//! or collinear, and ill-conditioned when they are nearly so. Both are reported as
//! [`ShapeError::Singular`] with the condition number `κ₁(M) = ‖M‖₁ ‖M⁻¹‖₁`, computed exactly
//! from the LU factors (n ≤ 4 columns of the inverse), when it exceeds [`MAX_CONDITION`]: the
//! shape functions lose about `log₁₀ κ` of f64's 16 digits, so the limit 1e10 keeps at least 6
//! (a well-posed neighbourhood has κ of order 10), and no NaN or Inf ever leaves this module.
//!
//! # Kernel gradient correction (Randles & Libersky 1996; Bonet & Lok 1999)
//!
//! `G_I = Σ_J V_J ∇_I W_IJ ⊗ (x_J − x_I)`, `B_I = G_I⁻¹`: then `Σ_J V_J (f_J − f_I) B_I ∇_I W_IJ`
//! is exact for linear f.

// Index loops over matrix entries mirror the formulas (M_ij, LU elimination).
#![allow(clippy::needless_range_loop)]

use super::Real;
pub use super::shape::MAX_CONDITION;
use super::shape::ShapeError;

/// One neighbour as the MLS sees it from the evaluation point x.
#[derive(Clone, Copy, Debug)]
pub struct Sample<T> {
    /// `y = x_J − x`.
    pub offset: [T; 3],
    /// `V_J`.
    pub volume: T,
    /// `W(|x − x_J|)`.
    pub w: T,
    /// `∇_x W(x − x_J)`.
    pub grad_w: [T; 3],
}

/// An LU factorisation with partial pivoting of an `n × n` matrix, `n ≤ 4`.
#[derive(Clone, Copy, Debug)]
pub struct SmallLu<T> {
    lu: [[T; 4]; 4],
    perm: [usize; 4],
    n: usize,
}

impl<T: Real> SmallLu<T> {
    /// Factors the leading `n × n` block of `a`; `Err(κ₁)` when the condition number of its
    /// real part exceeds [`MAX_CONDITION`] (infinite for an exactly singular or non-finite one).
    pub fn new(a: [[T; 4]; 4], n: usize) -> Result<Self, f64> {
        let kappa = condition_1(&a.map(|row| row.map(|x| x.re())), n);
        if kappa.is_nan() || kappa > MAX_CONDITION {
            return Err(if kappa.is_nan() { f64::INFINITY } else { kappa });
        }
        SmallLu::factor(a, n).ok_or(f64::INFINITY)
    }

    /// Gaussian elimination with partial pivoting; `None` at a zero or non-finite pivot.
    fn factor(mut a: [[T; 4]; 4], n: usize) -> Option<Self> {
        let mut perm = [0, 1, 2, 3];
        for k in 0..n {
            let p = (k..n)
                .max_by(|&x, &y| a[x][k].re().abs().total_cmp(&a[y][k].re().abs()))
                .unwrap_or(k);
            a.swap(k, p);
            perm.swap(k, p);
            let pivot = a[k][k].re();
            if pivot == 0.0 || !pivot.is_finite() {
                return None;
            }
            for i in k + 1..n {
                let f = a[i][k] / a[k][k];
                a[i][k] = f;
                for j in k + 1..n {
                    let akj = a[k][j];
                    a[i][j] -= f * akj;
                }
            }
        }
        Some(SmallLu { lu: a, perm, n })
    }

    /// `A⁻¹ b`.
    pub fn solve(&self, b: &[T; 4]) -> [T; 4] {
        let n = self.n;
        let mut x = [T::zero(); 4];
        for i in 0..n {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for j in i + 1..n {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s / self.lu[i][i];
        }
        x
    }
}

/// `κ₁(A) = ‖A‖₁ ‖A⁻¹‖₁` of the leading `n × n` block (max column sums; the inverse from the
/// LU factors, column by column), infinite when A is exactly singular, NaN when A is not finite.
pub fn condition_1(a: &[[f64; 4]; 4], n: usize) -> f64 {
    let norm_1 = |m: &[[f64; 4]; 4]| {
        (0..n)
            .map(|j| (0..n).map(|i| m[i][j].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    if a[..n]
        .iter()
        .any(|row| row[..n].iter().any(|x| !x.is_finite()))
    {
        return f64::NAN;
    }
    let Some(lu) = SmallLu::factor(*a, n) else {
        return f64::INFINITY;
    };
    let mut inv = [[0.0; 4]; 4];
    for j in 0..n {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        let col = lu.solve(&e);
        for i in 0..n {
            inv[i][j] = col[i];
        }
    }
    norm_1(a) * norm_1(&inv)
}

fn basis<T: Real>(dim: usize, offset: &[T; 3], inv_h: f64) -> [T; 4] {
    let mut p = [T::zero(); 4];
    p[0] = T::one();
    for a in 0..dim {
        p[a + 1] = offset[a] * inv_h;
    }
    p
}

fn dot4<T: Real>(a: &[T; 4], b: &[T; 4], n: usize) -> T {
    (0..n).fold(T::zero(), |s, i| s + a[i] * b[i])
}

/// The basis vectors, weights, factored moment matrix and `c = M⁻¹ e₀` about x.
struct Moments<T> {
    p: Vec<[T; 4]>,
    weight: Vec<T>,
    lu: SmallLu<T>,
    c: [T; 4],
}

fn moments<T: Real>(
    dim: usize,
    h: f64,
    samples: &[Sample<T>],
    particle: usize,
) -> Result<Moments<T>, ShapeError> {
    let n = dim + 1;
    let p: Vec<[T; 4]> = samples
        .iter()
        .map(|s| basis(dim, &s.offset, 1.0 / h))
        .collect();
    let weight: Vec<T> = samples.iter().map(|s| s.volume * s.w).collect();
    let mut m = [[T::zero(); 4]; 4];
    for (pk, &wk) in p.iter().zip(&weight) {
        for i in 0..n {
            for j in 0..n {
                m[i][j] += wk * pk[i] * pk[j];
            }
        }
    }
    let lu = SmallLu::new(m, n).map_err(|condition| ShapeError::Singular {
        matrix: "MLS moment matrix",
        particle,
        neighbours: samples.len().saturating_sub(1),
        condition,
    })?;
    let mut e0 = [T::zero(); 4];
    e0[0] = T::one();
    let c = lu.solve(&e0);
    Ok(Moments { p, weight, lu, c })
}

/// The gradients `∇φ_J(x)` of the linear MLS shape functions at x for every sample
/// (`samples` includes the particle at x itself if it is one, with zero offset and gradient),
/// in dimension `dim` with smoothing length `h`. `particle` names x in the error.
pub fn mls_gradients<T: Real>(
    dim: usize,
    h: f64,
    samples: &[Sample<T>],
    particle: usize,
) -> Result<Vec<[T; 3]>, ShapeError> {
    let n = dim + 1;
    let inv_h = 1.0 / h;
    let Moments { p, weight, lu, c } = moments(dim, h, samples, particle)?;
    let pc: Vec<T> = p.iter().map(|pk| dot4(pk, &c, n)).collect();
    // (∂_a M) c for each axis a, then ∂_a c = −M⁻¹ (∂_a M) c.
    let mut dc = [[T::zero(); 4]; 3];
    for a in 0..dim {
        let mut v = [T::zero(); 4];
        for ((s, pk), (&wk, &pck)) in samples.iter().zip(&p).zip(weight.iter().zip(&pc)) {
            let g = s.volume * s.grad_w[a] * pck;
            for i in 0..n {
                v[i] += g * pk[i];
            }
            v[a + 1] -= wk * pck * inv_h;
            for i in 0..n {
                v[i] -= wk * pk[i] * c[a + 1] * inv_h;
            }
        }
        let s = lu.solve(&v);
        for i in 0..n {
            dc[a][i] = -s[i];
        }
    }
    Ok(samples
        .iter()
        .zip(&p)
        .zip(weight.iter().zip(&pc))
        .map(|((s, pk), (&wk, &pck))| {
            let mut g = [T::zero(); 3];
            for a in 0..dim {
                g[a] =
                    dot4(&dc[a], pk, n) * wk - c[a + 1] * wk * inv_h + pck * s.volume * s.grad_w[a];
            }
            g
        })
        .collect())
}

/// The MLS shape-function values `φ_J(x)` (for fits of a field, the paper's Figure 3).
pub fn mls_values<T: Real>(
    dim: usize,
    h: f64,
    samples: &[Sample<T>],
    particle: usize,
) -> Result<Vec<T>, ShapeError> {
    let n = dim + 1;
    let Moments { p, weight, c, .. } = moments(dim, h, samples, particle)?;
    Ok(p.iter()
        .zip(&weight)
        .map(|(pk, &wk)| dot4(pk, &c, n) * wk)
        .collect())
}

/// The correction `B_I = G_I⁻¹`, `G_I = Σ_J V_J ∇_I W_IJ ⊗ (x_J − x_I)`, from the samples about
/// `x_I` (row-major, leading `dim × dim` block).
pub fn gradient_correction<T: Real>(
    dim: usize,
    samples: &[Sample<T>],
    particle: usize,
) -> Result<[[T; 3]; 3], ShapeError> {
    let mut g = [[T::zero(); 4]; 4];
    for s in samples {
        for a in 0..dim {
            for b in 0..dim {
                g[a][b] += s.volume * s.grad_w[a] * s.offset[b];
            }
        }
    }
    let lu = SmallLu::new(g, dim).map_err(|condition| ShapeError::Singular {
        matrix: "gradient-correction matrix",
        particle,
        neighbours: samples.len(),
        condition,
    })?;
    let mut b = [[T::zero(); 3]; 3];
    for col in 0..dim {
        let mut e = [T::zero(); 4];
        e[col] = T::one();
        let x = lu.solve(&e);
        for row in 0..dim {
            b[row][col] = x[row];
        }
    }
    Ok(b)
}
