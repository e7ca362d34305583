//! The lowest eigenpairs of a sparse symmetric matrix `S` (in
//! [`crate::stability::sparse_modes`] the mass-weighted dynamical matrix `M^{1/2} A M^{−1/2}`)
//! by subspace iteration with shift-and-invert and Rayleigh–Ritz (Saad, *Numerical Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, §5.1 and §4.3).
//!
//! A block `X` of `p = count + guard` orthonormal vectors is iterated as
//! `Y = (S − τI)⁻¹ X`, `Q = qr(Y)`, `QᵀSQ = ZΘZᵀ`, `X = QZ`. The shift `τ` lies below every
//! eigenvalue, so that `S − τI` is positive definite and faer's sparse Cholesky factorises it;
//! a factorisation that succeeds is the proof. The error of eigenvector `k` falls by
//! `(λ_k − τ)/(λ_{p+1} − τ)` per iteration, and a block holds every vector of a degenerate
//! eigenspace of multiplicity up to `p`, which one Krylov sequence cannot (a symmetric body's
//! modes come in such pairs and quartets).
//!
//! The shift starts at the Gershgorin lower bound (below every eigenvalue by construction) and
//! is moved up to `θ_1 − ((θ_p − θ_1)/10 + 2‖r_1‖)` from the Ritz values `θ` (`θ_1 ≥ λ_1`,
//! Courant–Fischer) and the lowest one's residual, whenever that is four times closer to θ_1,
//! widening the step fourfold while the factorisation fails. The iteration stops when every wanted pair has `‖S x − θ x‖ ≤ tol · ‖S‖_G`
//! (`‖S‖_G` the Gershgorin bound of the norm): then each `θ` is within `‖r‖` of an
//! eigenvalue (within `‖r‖²/gap` of its own) and each vector within `‖r‖/gap` of its
//! eigenvector (Davis–Kahan).
//!
//! Converged Ritz values do not by themselves prove that no eigenvalue below them was missed
//! (a start block nearly orthogonal to an eigenvector would leave it out). The result is
//! certified by Sylvester's law of inertia: the negative pivots of an `LDLᵀ` factorisation of
//! `S − σI`, σ just above the `count`-th Ritz value, count the eigenvalues below σ; the Ritz
//! values below σ are upper bounds of as many distinct eigenvalues (Cauchy interlacing), so
//! equal counts prove the reported values the lowest (Parlett, *The Symmetric Eigenvalue
//! Problem*, SIAM 1998, §3.3). Where the count exceeds them, a second cut just below the
//! last reported value tells partners of a degenerate set larger than the block (the rest of
//! the count lies between the cuts) from an eigenvalue missed lower down (an error).
//!
//! Why it stays: faer has sparse factorisations but no sparse eigen-solver, and no inertia
//! count. Measured on `sphstab modes free70.toml --top 5` (docs/performance.md): 3.1 s and
//! 78 MiB on this path, against 234 s and 2.2 GiB on the dense one.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Mat, MatRef, Side};
use std::sync::OnceLock;

use super::LinalgError;
use crate::random::uniform;

/// Relative residual `‖S x − θ x‖ / ‖S‖_G` at which a wanted pair has converged: ~5 · 10⁴ ε,
/// reached in a few iterations past round-off's floor (`~p ε` of the block's QR) and enough for
/// ω² to 1e-11 of the spectrum's scale.
pub const SPARSE_TOLERANCE: f64 = 1e-11;

/// Subspace iterations allowed.
const MAX_ITERATIONS: usize = 600;

/// A sparse symmetric matrix in compressed columns, both triangles stored, every diagonal
/// entry present (so that a shift changes only values).
#[derive(Debug)]
pub struct SymmetricSparse {
    order: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// Index into `values` of each column's diagonal entry.
    diagonal: Vec<usize>,
    /// The symbolic Cholesky factorisation every numeric one reuses, in faer's approximate
    /// minimum degree order, made on first use.
    factor_structure: OnceLock<SymbolicCholesky<usize>>,
}

impl SymmetricSparse {
    /// The symmetric matrix with entries `(row, column, value)`; duplicates are summed, and
    /// the pattern is made symmetric (an entry whose mirror is missing gets a stored zero
    /// there). The caller guarantees the values themselves are symmetric.
    pub fn from_entries(order: usize, mut entries: Vec<(usize, usize, f64)>) -> Self {
        let mirrored: Vec<(usize, usize, f64)> = entries
            .iter()
            .filter(|(r, c, _)| r != c)
            .map(|&(r, c, _)| (c, r, 0.0))
            .collect();
        entries.extend(mirrored);
        entries.sort_unstable_by_key(|&(r, c, _)| (c, r));
        let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(entries.len());
        for (r, c, v) in entries {
            match merged.last_mut() {
                Some(last) if (last.0, last.1) == (r, c) => last.2 += v,
                _ => merged.push((r, c, v)),
            }
        }
        Self::from_sorted(order, merged)
    }

    /// Compressed columns from `(row, column, value)` entries sorted by (column, row), without
    /// duplicates, on a symmetric pattern; a diagonal entry missing from them is stored as zero.
    pub fn from_sorted(
        order: usize,
        entries: impl IntoIterator<Item = (usize, usize, f64)>,
    ) -> Self {
        let mut col_ptr = vec![0usize; order + 1];
        let (mut row_idx, mut values) = (Vec::new(), Vec::new());
        let mut diagonal = vec![0usize; order];
        // The column being filled, and whether its diagonal entry is stored yet.
        let (mut column, mut has_diagonal) = (0usize, false);
        let mut store_diagonal =
            |c: usize, v: f64, row_idx: &mut Vec<usize>, values: &mut Vec<f64>| {
                diagonal[c] = values.len();
                row_idx.push(c);
                values.push(v);
            };
        for (r, c, v) in entries {
            while column < c {
                if !has_diagonal {
                    store_diagonal(column, 0.0, &mut row_idx, &mut values);
                }
                col_ptr[column + 1] = values.len();
                (column, has_diagonal) = (column + 1, false);
            }
            if r == c {
                store_diagonal(c, v, &mut row_idx, &mut values);
                has_diagonal = true;
                continue;
            }
            if r > c && !has_diagonal {
                store_diagonal(c, 0.0, &mut row_idx, &mut values);
                has_diagonal = true;
            }
            row_idx.push(r);
            values.push(v);
        }
        while column < order {
            if !has_diagonal {
                store_diagonal(column, 0.0, &mut row_idx, &mut values);
            }
            col_ptr[column + 1] = values.len();
            (column, has_diagonal) = (column + 1, false);
        }
        SymmetricSparse {
            order,
            col_ptr,
            row_idx,
            values,
            diagonal,
            factor_structure: OnceLock::new(),
        }
    }

    /// The symbolic Cholesky factorisation of the pattern in AMD order (made on first use).
    fn symbolic_cholesky(&self) -> Result<&SymbolicCholesky<usize>, LinalgError> {
        if let Some(symbolic) = self.factor_structure.get() {
            return Ok(symbolic);
        }
        let amd = factorize_symbolic_cholesky(
            self.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| LinalgError::SparseFactorisation(format!("{e:?}")))?;
        Ok(self.factor_structure.get_or_init(|| amd))
    }

    /// Order of the matrix.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Stored entries.
    pub fn stored(&self) -> usize {
        self.values.len()
    }

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(
            self.order,
            self.order,
            &self.col_ptr,
            None,
            &self.row_idx,
        )
    }

    fn as_ref(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.symbolic(), &self.values)
    }

    /// The Gershgorin interval `[min_r (S_rr − Σ|S_rc|), max_r (S_rr + Σ|S_rc|)]` that holds
    /// every eigenvalue.
    pub fn gershgorin(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in 0..self.order {
            // Symmetric: column c's off-diagonal sum is row c's.
            let range = self.col_ptr[c]..self.col_ptr[c + 1];
            let off: f64 = range
                .filter(|&k| k != self.diagonal[c])
                .map(|k| self.values[k].abs())
                .sum();
            let d = self.values[self.diagonal[c]];
            lo = lo.min(d - off);
            hi = hi.max(d + off);
        }
        (lo, hi)
    }
}

/// The lowest eigenpairs of a [`SymmetricSparse`] matrix, with how they were found.
#[derive(Clone, Debug)]
pub struct SparseEigen {
    /// The `count` lowest eigenvalues, ascending.
    pub values: Vec<f64>,
    /// Their unit eigenvectors (columns).
    pub vectors: Mat<f64>,
    /// The largest relative residual `‖S x − θ x‖ / ‖S‖_G` among them.
    pub residual: f64,
    /// `‖S‖_G`, the Gershgorin bound of the norm that the residuals are relative to.
    pub norm_bound: f64,
    /// The final shift (below every eigenvalue).
    pub shift: f64,
    /// Subspace iterations made.
    pub iterations: usize,
    /// Numeric Cholesky factorisations made (one per shift tried).
    pub factorisations: usize,
    /// What the inertia of `S − σI` (σ just above the `count`-th value) proves.
    pub certificate: Certificate,
}

/// The proof that no eigenvalue was missed below the reported ones: by Sylvester's law of
/// inertia, the negative pivots of an `LDLᵀ` factorisation of `S − σI` count the eigenvalues
/// below σ, and the Ritz values are upper bounds of as many distinct eigenvalues (Cauchy
/// interlacing), so when the count equals the Ritz values below σ, the reported values are the
/// lowest eigenvalues of `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Certificate {
    /// Exactly `below` eigenvalues lie below `cut`, as many as the block's Ritz values there;
    /// `tied` more lie between `cut` and `2·CUT_MARGIN‖S‖`-or-so above it, at the last
    /// reported value to that precision (a degenerate set larger than the block, which the
    /// report samples; 0 when the cut is above the last reported value).
    Proven { cut: f64, below: usize, tied: usize },
    /// The `LDLᵀ` factorisation (no pivoting) hit a zero pivot, solved `S − σI` with a
    /// backward error above [`INERTIA_BACKWARD_ERROR`], or counted fewer eigenvalues below
    /// the cut than Ritz values (which interlacing forbids), so its count is not trusted.
    Unavailable { cut: f64 },
}

/// Largest relative backward error `‖(S − σI)y − b‖ / (‖S − σI‖_G ‖y‖ + ‖b‖)` of a solve with
/// the `LDLᵀ` factors at which their pivots' signs are trusted: ~10⁶ ε, far below any
/// eigenvalue's distance to σ that matters (σ sits `CUT_MARGIN`·‖S‖ or more above θ).
pub const INERTIA_BACKWARD_ERROR: f64 = 1e-10;

/// σ sits this far (relative to ‖S‖_G) above the `count`-th Ritz value, or four block
/// residuals, whichever is more: partners of a degenerate eigenvalue (within round-off of
/// it) fall below σ with it. Where the block holds fewer of them than lie below σ, a second
/// cut as far below the value tells a degenerate set larger than the block (proven: nothing
/// missed below it) from a missed eigenvalue.
const CUT_MARGIN: f64 = 1e-9;

/// Vectors the block carries beyond the `count` wanted: `count`, at least 8, so that the
/// convergence ratio `(λ_count − τ)/(λ_{p+1} − τ)` stays away from one even inside a cluster.
fn guard(count: usize) -> usize {
    count.max(8)
}

/// The values of the Cholesky factor of `S − τI` on `symbolic`'s structure, or `None` when it
/// is not positive definite.
fn factorise(
    s: &SymmetricSparse,
    symbolic: &SymbolicCholesky<usize>,
    shift: f64,
) -> Result<Option<Vec<f64>>, LinalgError> {
    let mut shifted = s.values.clone();
    for &k in &s.diagonal {
        shifted[k] -= shift;
    }
    let m = SparseColMatRef::new(s.symbolic(), &shifted);
    let par = faer::get_global_parallelism();
    let mut memory =
        MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
            .map_err(|e| LinalgError::SparseFactorisation(format!("{e:?}")))?;
    let mut l = vec![0.0f64; symbolic.len_val()];
    let positive = symbolic
        .factorize_numeric_llt(
            &mut l,
            m,
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut memory),
            Default::default(),
        )
        .is_ok();
    Ok(positive.then_some(l))
}

/// The `count` lowest eigenpairs of `s` (see the module documentation), with the inertia
/// certificate that none was missed; `progress` is told each iteration's number and largest
/// relative residual of the wanted pairs. An eigenvalue below the reported ones that the block
/// did not find gives [`LinalgError::SparseMissed`].
pub fn lowest_sparse_eigenpairs(
    s: &SymmetricSparse,
    count: usize,
    progress: &dyn Fn(usize, f64),
) -> Result<SparseEigen, LinalgError> {
    let order = s.order;
    let count = count.clamp(1, order.max(1));
    let (lo, hi) = s.gershgorin();
    let norm = lo.abs().max(hi.abs());
    if order > 0 && !norm.is_finite() {
        return Err(LinalgError::SparseFactorisation(
            "the matrix has entries that are not finite".into(),
        ));
    }
    if order == 0 || norm == 0.0 {
        // Empty, or the zero matrix: every vector is an eigenvector.
        return Ok(SparseEigen {
            values: vec![0.0; count],
            vectors: Mat::from_fn(order, count, |r, c| if r == c { 1.0 } else { 0.0 }),
            residual: 0.0,
            norm_bound: 0.0,
            shift: 0.0,
            iterations: 0,
            factorisations: 0,
            certificate: Certificate::Proven {
                cut: f64::MIN_POSITIVE,
                below: order,
                tied: 0,
            },
        });
    }
    let run = subspace_iteration(s, count, lo, norm, progress)?;
    let block_residual = run.residuals.iter().map(|r| r * r).sum::<f64>().sqrt();
    let margin = norm * CUT_MARGIN.max(4.0 * block_residual);
    let last = run.theta[count - 1];
    let found = |cut: f64| run.theta.iter().filter(|&&t| t < cut).count();
    // Interlacing makes the count at a cut at least the Ritz values found below it; fewer
    // would mean the count itself is wrong.
    let certificate = match eigenvalues_below(s, last + margin)? {
        Some(below) if below == found(last + margin) => Certificate::Proven {
            cut: last + margin,
            below,
            tied: 0,
        },
        Some(below) if below > found(last + margin) => {
            // More eigenvalues than Ritz values below the cut: either partners of the last
            // value that the block had no room for (a degenerate set larger than it), or a
            // missed eigenvalue lower down. Just below the last value the counts tell them
            // apart.
            match eigenvalues_below(s, last - margin)? {
                Some(lower) if lower == found(last - margin) => Certificate::Proven {
                    cut: last - margin,
                    below: lower,
                    tied: below - lower,
                },
                Some(lower) if lower > found(last - margin) => {
                    return Err(LinalgError::SparseMissed {
                        below: lower,
                        found: found(last - margin),
                        cut: last - margin,
                    });
                }
                _ => Certificate::Unavailable { cut: last + margin },
            }
        }
        _ => Certificate::Unavailable { cut: last + margin },
    };
    Ok(SparseEigen {
        values: run.theta[..count].to_vec(),
        vectors: run.x.subcols(0, count).to_owned(),
        residual: run.residuals.iter().fold(0.0f64, |a, &b| a.max(b)),
        norm_bound: norm,
        shift: run.shift,
        iterations: run.iterations,
        factorisations: run.factorisations,
        certificate,
    })
}

/// A converged block: every Ritz value, the Ritz vectors, the relative residuals of the
/// `wanted` ones, and the work it took.
struct Ritz {
    theta: Vec<f64>,
    x: Mat<f64>,
    residuals: Vec<f64>,
    shift: f64,
    iterations: usize,
    factorisations: usize,
}

/// Subspace iteration with shift-and-invert for the `wanted` lowest eigenpairs of `s`, whose
/// Gershgorin interval starts at `lo` and bounds the norm by `norm` (module documentation).
fn subspace_iteration(
    s: &SymmetricSparse,
    wanted: usize,
    lo: f64,
    norm: f64,
    progress: &dyn Fn(usize, f64),
) -> Result<Ritz, LinalgError> {
    let (order, count) = (s.order, wanted);
    let p = (count + guard(count)).min(order);
    let symbolic = s.symbolic_cholesky()?;
    // Below the Gershgorin bound by a margin, so that S − τI is definite despite round-off.
    let mut shift = lo - 1e-6 * norm;
    let mut factorisations = 1;
    // S − τI is strictly diagonally dominant with a positive diagonal here: a failure would
    // be round-off's, on a matrix graded beyond 1/ε.
    let mut llt = factorise(s, symbolic, shift)?.ok_or_else(|| {
        LinalgError::SparseFactorisation(
            "S − τI below the Gershgorin bound did not factorise".into(),
        )
    })?;
    // A seeded start: runs are reproducible.
    let mut state = 0x5EED_u64;
    let mut x = Mat::<f64>::from_fn(order, p, |_, _| uniform(&mut state));
    x = x.qr().compute_thin_Q();
    let par = faer::get_global_parallelism();
    let mut solve_memory = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(p, par))
        .map_err(|e| LinalgError::SparseFactorisation(format!("{e:?}")))?;
    let mut sx = Mat::<f64>::zeros(order, p);
    let mut worst = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        LltRef::new(symbolic, &llt).solve_in_place_with_conj(
            faer::Conj::No,
            x.as_mut(),
            par,
            MemStack::new(&mut solve_memory),
        );
        let q = x.qr().compute_thin_Q();
        sparse_dense_matmul(
            sx.as_mut(),
            Accum::Replace,
            s.as_ref(),
            q.as_ref(),
            1.0,
            par,
        );
        let h = q.transpose() * &sx;
        let h = Mat::<f64>::from_fn(p, p, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
        let evd = h.self_adjoint_eigen(Side::Lower)?;
        let (z, theta) = (evd.U(), evd.S());
        x = &q * z;
        sx = &sx * z;
        let residuals: Vec<f64> = (0..count)
            .map(|k| residual(x.as_ref(), sx.as_ref(), k, theta[k]) / norm)
            .collect();
        worst = residuals.iter().fold(0.0f64, |a, &b| a.max(b));
        if !worst.is_finite() {
            return Err(LinalgError::NoConvergence);
        }
        progress(iteration, worst);
        if worst <= SPARSE_TOLERANCE {
            return Ok(Ritz {
                theta: (0..p).map(|k| theta[k]).collect(),
                x,
                residuals,
                shift,
                iterations: iteration,
                factorisations,
            });
        }
        // A shift four times closer to θ_1 or more, `θ_1 − (spread/10 + 2‖r_1‖)` (as θ_1
        // settles, a tenth of the block's spread below it), widened while the factorisation
        // fails (an eigenvalue lies below the trial shift: one the block has not found yet).
        let spread = (theta[p - 1] - theta[0]).max(1e-8 * norm);
        let r1 = residuals[0] * norm;
        let mut step = 0.1 * spread + 2.0 * r1;
        if 4.0 * step < theta[0] - shift {
            // The factor is most of the path's memory: the old one goes before a new one is
            // made, and is made again in the rare case that no closer shift factorises.
            drop(llt);
            let mut closer = None;
            while theta[0] - step > shift {
                factorisations += 1;
                if let Some(f) = factorise(s, symbolic, theta[0] - step)? {
                    closer = Some(f);
                    shift = theta[0] - step;
                    break;
                }
                step *= 4.0;
            }
            llt = match closer {
                Some(f) => f,
                None => {
                    factorisations += 1;
                    factorise(s, symbolic, shift)?.ok_or_else(|| {
                        LinalgError::SparseFactorisation(
                            "S − τI no longer factorises at a shift where it did".into(),
                        )
                    })?
                }
            };
        }
    }
    Err(LinalgError::SparseNoConvergence {
        iterations: MAX_ITERATIONS,
        residual: worst,
        tolerance: SPARSE_TOLERANCE,
    })
}

/// The number of eigenvalues of `s` below `cut`: the negative pivots of an `LDLᵀ`
/// factorisation of `S − cut·I` (faer's sparse one, in `s`'s fill-reducing order, no pivoting; Sylvester's
/// law of inertia), trusted when a solve with it has a backward error at most
/// [`INERTIA_BACKWARD_ERROR`] (`None` otherwise, or at a zero pivot). Without pivoting the
/// factorisation is reliable where few eigenvalues lie below the cut, as here (the lowest
/// few ω²); far into the spectrum it may return `None`.
pub fn eigenvalues_below(s: &SymmetricSparse, cut: f64) -> Result<Option<usize>, LinalgError> {
    let (lo, hi) = s.gershgorin();
    let norm = lo.abs().max(hi.abs());
    use faer::sparse::linalg::cholesky::{
        LdltRef, SymbolicCholeskyRaw, simplicial::SimplicialLdltRef, supernodal::SupernodalLdltRef,
    };
    let failed = |e: &dyn std::fmt::Debug| LinalgError::SparseFactorisation(format!("{e:?}"));
    let mut shifted = s.values.clone();
    for &k in &s.diagonal {
        shifted[k] -= cut;
    }
    let a = SparseColMatRef::new(s.symbolic(), &shifted);
    let symbolic = s.symbolic_cholesky()?;
    let par = faer::get_global_parallelism();
    let mut values = vec![0.0f64; symbolic.len_val()];
    let mut memory = MemBuffer::try_new(
        symbolic
            .factorize_numeric_ldlt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, par)),
    )
    .map_err(|e| failed(&e))?;
    let stack = MemStack::new(&mut memory);
    if symbolic
        .factorize_numeric_ldlt(
            &mut values,
            a,
            Side::Lower,
            Default::default(),
            par,
            stack,
            Default::default(),
        )
        .is_err()
    {
        return Ok(None);
    }
    // The pivots: each column's first stored entry (simplicial), each supernode's diagonal
    // block's diagonal (supernodal).
    let pivots: Vec<f64> = match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(sym) => {
            let l = SimplicialLdltRef::new(sym, &values);
            let col_ptr = sym.col_ptr();
            (0..s.order).map(|j| l.values()[col_ptr[j]]).collect()
        }
        SymbolicCholeskyRaw::Supernodal(sym) => {
            let l = SupernodalLdltRef::new(sym, &values);
            (0..sym.n_supernodes())
                .flat_map(|k| {
                    let block = l.supernode(k).val();
                    (0..block.ncols()).map(move |c| block[(c, c)])
                })
                .collect()
        }
    };
    if pivots.len() != s.order {
        return Err(LinalgError::SparseFactorisation(format!(
            "{} LDLᵀ pivots for order {}",
            pivots.len(),
            s.order
        )));
    }
    // The backward error of one solve with a seeded right-hand side.
    let mut state = 0x1AE7_u64;
    let b = Mat::<f64>::from_fn(s.order, 1, |_, _| uniform(&mut state));
    let mut y = b.clone();
    LdltRef::new(symbolic, &values).solve_in_place_with_conj(
        faer::Conj::No,
        y.as_mut(),
        par,
        stack,
    );
    let mut ay = Mat::<f64>::zeros(s.order, 1);
    sparse_dense_matmul(ay.as_mut(), Accum::Replace, a, y.as_ref(), 1.0, par);
    let backward = (&ay - &b).norm_l2() / ((norm + cut.abs()) * y.norm_l2() + b.norm_l2());
    // A NaN backward error (a non-finite solve) is not trusted either.
    let trusted = backward <= INERTIA_BACKWARD_ERROR;
    Ok(trusted.then(|| pivots.iter().filter(|&&d| d < 0.0).count()))
}

/// `‖S x_k − θ x_k‖` from the block `x` and its product `sx = S x`.
fn residual(x: MatRef<'_, f64>, sx: MatRef<'_, f64>, k: usize, theta: f64) -> f64 {
    x.col(k)
        .iter()
        .zip(sx.col(k).iter())
        .map(|(a, b)| (b - theta * a).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::SymmetricSparse;

    /// The stored matrix, densified, and whether every column keeps its rows sorted and its
    /// diagonal where `diagonal` says.
    fn dense(s: &SymmetricSparse) -> (Vec<Vec<f64>>, bool) {
        let mut d = vec![vec![0.0; s.order]; s.order];
        let mut well_formed = true;
        for (c, span) in s.col_ptr.windows(2).enumerate() {
            let rows = &s.row_idx[span[0]..span[1]];
            well_formed &= rows.windows(2).all(|w| w[0] < w[1]);
            well_formed &= s.row_idx[s.diagonal[c]] == c;
            for (&r, &v) in rows.iter().zip(&s.values[span[0]..span[1]]) {
                d[r][c] = v;
            }
        }
        (d, well_formed)
    }

    #[test]
    fn entries_are_summed_mirrored_and_given_every_diagonal() {
        // 4 × 4: (0, 2) given once with its mirror, (1, 3) twice without it, the diagonal of
        // rows 1 and 3 missing, column 0's diagonal given in two parts.
        let entries = vec![
            (0, 2, 5.0),
            (2, 0, 5.0),
            (3, 1, 1.5),
            (3, 1, 0.5),
            (0, 0, 1.0),
            (0, 0, 2.0),
            (2, 2, -4.0),
        ];
        let s = SymmetricSparse::from_entries(4, entries);
        let (d, well_formed) = dense(&s);
        assert!(well_formed);
        let expected = [
            [3.0, 0.0, 5.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [5.0, 0.0, -4.0, 0.0],
            [0.0, 2.0, 0.0, 0.0],
        ];
        for (row, want) in d.iter().zip(expected) {
            assert_eq!(row.as_slice(), want.as_slice());
        }
        // The pattern: 4 diagonals (two stored zeros), (0, 2) and (2, 0), (3, 1) and its
        // zero mirror (1, 3).
        assert_eq!(s.stored(), 8);
    }
}
