//! Value parsers and enums shared by several subcommands.

use clap::ValueEnum;

use crate::kernel::KernelName;

/// Parses a kernel name, listing the valid ones on failure.
pub fn kernel_name(s: &str) -> Result<KernelName, String> {
    s.parse()
        .map_err(|e: crate::kernel::KernelError| e.to_string())
}

/// Parses a finite, non-negative number (a spacing or a q).
pub fn non_negative(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number (expected a finite number >= 0)"))?;
    if !x.is_finite() || x < 0.0 {
        return Err(format!(
            "{s} is out of range (expected a finite number >= 0)"
        ));
    }
    Ok(x)
}

/// Output of list-like reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Aligned plain-text table (Markdown-compatible).
    Table,
    /// JSON array of objects.
    Json,
}

/// Output of formula-like reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormulaFormat {
    /// Plain text.
    Text,
    /// LaTeX.
    Latex,
    /// JSON object.
    Json,
}

/// Parses a lattice name, listing the valid ones on failure.
pub fn lattice_name(s: &str) -> Result<crate::lattice::LatticeName, String> {
    s.parse()
        .map_err(|e: crate::lattice::UnknownLattice| e.to_string())
}

/// A comma-separated list of kernel names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KernelList(pub Vec<KernelName>);

/// Parses a comma-separated list of kernel names.
pub fn kernel_list(s: &str) -> Result<KernelList, String> {
    s.split(',')
        .map(|k| kernel_name(k.trim()))
        .collect::<Result<_, _>>()
        .map(KernelList)
}

fn number(s: &str, expected: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number (expected {expected})"))?;
    if !x.is_finite() {
        return Err(format!("{s} is out of range (expected {expected})"));
    }
    Ok(x)
}

/// Parses a finite number of either sign (a stress s = σ0/(ρ0c²)).
pub fn finite(s: &str) -> Result<f64, String> {
    number(s, "a finite number")
}

/// Parses a finite, strictly positive number (a spacing q or a step Δt).
pub fn positive(s: &str) -> Result<f64, String> {
    let x = number(s, "a finite number > 0")?;
    if x <= 0.0 {
        return Err(format!(
            "{s} is out of range (expected a finite number > 0)"
        ));
    }
    Ok(x)
}

/// A wavevector from the command line (units of 1/Δx), 1 to 3 components.
#[derive(Debug, Clone, PartialEq)]
pub struct Wavevector(pub Vec<f64>);

/// Parses a wavevector `K1[,K2[,K3]]` (units of 1/Δx).
pub fn wavevector(s: &str) -> Result<Wavevector, String> {
    let k: Vec<f64> = s
        .split(',')
        .map(|c| number(c, "1 to 3 comma-separated finite numbers"))
        .collect::<Result<_, _>>()?;
    if k.len() > 3 {
        return Err(format!(
            "'{s}' has {} components (expected 1 to 3)",
            k.len()
        ));
    }
    Ok(Wavevector(k))
}

/// `A:B:N`: N points from A to B inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of points (≥ 1; 1 means just `from`).
    pub n: usize,
}

/// Largest number of points on one sweep axis.
pub const MAX_SWEEP_POINTS: usize = 100_000;

impl Sweep {
    /// The points, evenly spaced and with both ends exact.
    pub fn values(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.from];
        }
        let last = (self.n - 1) as f64;
        (0..self.n)
            .map(|i| {
                let t = i as f64 / last;
                if i + 1 == self.n {
                    self.to
                } else {
                    self.from + t * (self.to - self.from)
                }
            })
            .collect()
    }
}

fn sweep_with(s: &str, check: fn(&str) -> Result<f64, String>) -> Result<Sweep, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [a, b, n] = parts[..] else {
        return Err(format!(
            "'{s}' is not A:B:N (N points from A to B inclusive)"
        ));
    };
    let (from, to) = (check(a)?, check(b)?);
    let n: usize = n.trim().parse().map_err(|_| {
        format!("N = '{n}' in '{s}' is not a count (expected 1..={MAX_SWEEP_POINTS})")
    })?;
    if !(1..=MAX_SWEEP_POINTS).contains(&n) {
        return Err(format!(
            "N = {n} in '{s}' is out of range (expected 1..={MAX_SWEEP_POINTS})"
        ));
    }
    if to < from {
        return Err(format!("'{s}' runs backwards (expected A <= B)"));
    }
    Ok(Sweep { from, to, n })
}

/// Parses a spacing sweep `A:B:N` with `0 < A <= B`.
pub fn spacing_sweep(s: &str) -> Result<Sweep, String> {
    sweep_with(s, positive)
}

/// Parses a stress sweep `A:B:N` with finite `A <= B`.
pub fn stress_sweep(s: &str) -> Result<Sweep, String> {
    sweep_with(s, finite)
}

/// Monaghan's artificial stress `EPS[:N]` (ε ≥ 0, exponent n = 1..=16, default 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialStressArg {
    /// ε.
    pub epsilon: f64,
    /// n.
    pub n: i32,
}

/// Parses `EPS[:N]`.
pub fn artificial_stress(s: &str) -> Result<ArtificialStressArg, String> {
    let (e, n) = s.split_once(':').unwrap_or((s, "4"));
    let epsilon = non_negative(e).map_err(|m| format!("artificial stress epsilon: {m}"))?;
    let n: i32 = n
        .trim()
        .parse()
        .ok()
        .filter(|n| (1..=16).contains(n))
        .ok_or_else(|| {
            format!("artificial stress exponent '{n}' is out of range (expected an integer 1..=16)")
        })?;
    Ok(ArtificialStressArg { epsilon, n })
}
