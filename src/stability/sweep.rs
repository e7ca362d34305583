//! The axes of a map: evenly spaced sweeps `A:B:N` of spacing q = Δx/h and stress
//! s = σ0/(ρ0c²), their accepted ranges, and the parsing of numbers and sweeps shared by the
//! command line and the shard files of [`super::shard`].

/// Largest |s| = |σ0/(ρ0c²)| (as in scene files): a background stress of 100 bulk moduli is
/// far past any material; the bound keeps s·ω² products far from overflow.
pub const MAX_STRESS: f64 = 100.0;
/// Largest spacing q = Δx/h (as in scene files). Past the largest support (3 h) every q gives
/// the same isolated particles, so nothing is lost.
pub const MAX_SPACING: f64 = 1000.0;
/// Largest number of points on one sweep axis.
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// A number or a sweep that cannot be read, or is out of its range. Each message is one line
/// naming the text and the accepted range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ValueError {
    /// Not a number at all.
    #[error("'{text}' is not a number (expected {expected})")]
    NotANumber {
        /// The text given.
        text: String,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A number outside its range (or not finite).
    #[error("{text} is out of range (expected {expected})")]
    OutOfRange {
        /// The text given.
        text: String,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// Not of the form `A:B:N`.
    #[error("'{text}' is not A:B:N (N points from A to B inclusive)")]
    NotASweep {
        /// The text given.
        text: String,
    },
    /// N is not an integer.
    #[error("N = '{n}' in '{text}' is not a count (expected 1..={MAX_SWEEP_POINTS})")]
    NotACount {
        /// The N given.
        n: String,
        /// The whole sweep.
        text: String,
    },
    /// N is outside `1..=MAX_SWEEP_POINTS`.
    #[error("N = {n} in '{text}' is out of range (expected 1..={MAX_SWEEP_POINTS})")]
    CountOutOfRange {
        /// The N given.
        n: usize,
        /// The whole sweep.
        text: String,
    },
    /// B < A.
    #[error("'{text}' runs backwards (expected A <= B)")]
    Backwards {
        /// The whole sweep.
        text: String,
    },
}

/// Parses a finite number for which `ok` holds; `expected` states the range in the error.
pub fn ranged(
    s: &str,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<f64, ValueError> {
    let x: f64 = s.trim().parse().map_err(|_| ValueError::NotANumber {
        text: s.to_string(),
        expected,
    })?;
    if !x.is_finite() || !ok(x) {
        return Err(ValueError::OutOfRange {
            text: s.to_string(),
            expected,
        });
    }
    Ok(x)
}

/// Parses a spacing q = Δx/h in (0, [`MAX_SPACING`]].
pub fn spacing(s: &str) -> Result<f64, ValueError> {
    ranged(
        s,
        |x| x > 0.0 && x <= MAX_SPACING,
        "a finite number > 0 and <= 1000",
    )
}

/// Parses a background stress s = σ0/(ρ0c²) in [−[`MAX_STRESS`], [`MAX_STRESS`]].
pub fn stress(s: &str) -> Result<f64, ValueError> {
    ranged(
        s,
        |x| x.abs() <= MAX_STRESS,
        "a finite number in [-100, 100]",
    )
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

impl Sweep {
    /// The points `from + (i/(N−1))(to − from)`, i = 0..N, evenly spaced and with both ends
    /// exact.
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

    /// Parses `A:B:N` with each end accepted by `end` and `1 <= N <= MAX_SWEEP_POINTS`,
    /// `A <= B`.
    pub fn parse_with(
        s: &str,
        end: fn(&str) -> Result<f64, ValueError>,
    ) -> Result<Sweep, ValueError> {
        let parts: Vec<&str> = s.split(':').collect();
        let [a, b, n] = parts[..] else {
            return Err(ValueError::NotASweep {
                text: s.to_string(),
            });
        };
        let (from, to) = (end(a)?, end(b)?);
        let n: usize = n.trim().parse().map_err(|_| ValueError::NotACount {
            n: n.to_string(),
            text: s.to_string(),
        })?;
        if !(1..=MAX_SWEEP_POINTS).contains(&n) {
            return Err(ValueError::CountOutOfRange {
                n,
                text: s.to_string(),
            });
        }
        if to < from {
            return Err(ValueError::Backwards {
                text: s.to_string(),
            });
        }
        Ok(Sweep { from, to, n })
    }

    /// Parses a spacing sweep `A:B:N` with `0 < A <= B <= 1000` ([`spacing`]).
    pub fn spacing(s: &str) -> Result<Sweep, ValueError> {
        Sweep::parse_with(s, spacing)
    }

    /// Parses a stress sweep `A:B:N` with `-100 <= A <= B <= 100` ([`stress`]).
    pub fn stress(s: &str) -> Result<Sweep, ValueError> {
        Sweep::parse_with(s, stress)
    }

    /// The canonical text `A:B:N` (numbers in Rust's shortest round-trip form, so parsing it
    /// gives the same points; a sweep of one point is `A:A:1` whatever its `to`).
    pub fn text(&self) -> String {
        let to = if self.n == 1 { self.from } else { self.to };
        format!("{}:{}:{}", self.from, to, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_ends_are_exact_and_the_text_round_trips() {
        let s = Sweep::spacing("0.1:0.7:7").unwrap();
        let v = s.values();
        assert_eq!((v[0], v[6], v.len()), (0.1, 0.7, 7));
        assert_eq!(Sweep::spacing(&s.text()), Ok(s));
        assert_eq!(
            Sweep {
                from: 0.5,
                to: 9.0,
                n: 1
            }
            .text(),
            "0.5:0.5:1"
        );
    }

    #[test]
    fn bad_sweeps_name_the_text_and_the_range() {
        let e = |s: &str| Sweep::stress(s).unwrap_err().to_string();
        assert_eq!(e("1:0:3"), "'1:0:3' runs backwards (expected A <= B)");
        assert_eq!(
            e("-101:0:3"),
            "-101 is out of range (expected a finite number in [-100, 100])"
        );
        assert_eq!(
            e("0:1"),
            "'0:1' is not A:B:N (N points from A to B inclusive)"
        );
        assert_eq!(
            e("0:1:0"),
            "N = 0 in '0:1:0' is out of range (expected 1..=100000)"
        );
        assert!(Sweep::spacing("0:1:3").is_err() && Sweep::spacing("nan:1:3").is_err());
    }
}
