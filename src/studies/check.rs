//! The rows of the verification table: one [`Check`] per claim of the founding paper and per
//! prediction of the analysis, each with what was predicted, what was measured, the tolerance
//! and PASS/FAIL; [`table`] renders them in Markdown.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// What a study produced: the files it wrote and its rows of the verification table.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Paths written.
    pub written: Vec<PathBuf>,
    /// Verification rows.
    pub checks: Vec<Check>,
}

/// One row of the verification table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The claim, in words.
    pub claim: String,
    /// What the founding paper or the analysis predicts.
    pub predicted: String,
    /// What the run measured.
    pub measured: String,
    /// The tolerance the comparison allows.
    pub tolerance: String,
    /// Whether the measurement is within the tolerance.
    pub pass: bool,
}

impl Check {
    /// `|measured − predicted| ≤ tol · |predicted|`.
    pub fn relative(claim: impl Into<String>, predicted: f64, measured: f64, tol: f64) -> Check {
        let err = (measured - predicted).abs();
        Check {
            claim: claim.into(),
            predicted: format!("{predicted:.8e}"),
            measured: format!("{measured:.8e} (rel. {:.1e})", err / predicted.abs()),
            tolerance: format!("{tol:.0e} relative"),
            pass: err <= tol * predicted.abs(),
        }
    }

    /// `|measured − predicted| ≤ tol`.
    pub fn absolute(claim: impl Into<String>, predicted: f64, measured: f64, tol: f64) -> Check {
        let err = (measured - predicted).abs();
        Check {
            claim: claim.into(),
            predicted: format!("{predicted:.8e}"),
            measured: format!("{measured:.8e} (abs. {err:.1e})"),
            tolerance: format!("{tol:.0e} absolute"),
            pass: err <= tol,
        }
    }

    /// `measured ≤ bound` (a quantity the claim says vanishes or stays small).
    pub fn at_most(claim: impl Into<String>, measured: f64, bound: f64) -> Check {
        Check {
            claim: claim.into(),
            predicted: format!("≤ {bound:.0e}"),
            measured: format!("{measured:.2e}"),
            tolerance: format!("≤ {bound:.0e}"),
            pass: measured <= bound,
        }
    }

    /// `measured ≥ bound` (a quantity the claim says is large).
    pub fn at_least(claim: impl Into<String>, measured: f64, bound: f64) -> Check {
        Check {
            claim: claim.into(),
            predicted: format!("≥ {bound}"),
            measured: format!("{measured:.3e}"),
            tolerance: format!("≥ {bound}"),
            pass: measured >= bound,
        }
    }

    /// A qualitative claim: `predicted` and `measured` in words, `pass` decided by the caller.
    pub fn holds(
        claim: impl Into<String>,
        predicted: impl Into<String>,
        measured: impl Into<String>,
        pass: bool,
    ) -> Check {
        Check {
            claim: claim.into(),
            predicted: predicted.into(),
            measured: measured.into(),
            tolerance: "exact".into(),
            pass,
        }
    }
}

/// The verification table in markdown, with a summary line.
pub fn table(checks: &[(String, Check)]) -> String {
    let failed = checks.iter().filter(|(_, c)| !c.pass).count();
    let mut md = format!(
        "{} of {} checks pass{}.\n\n| study | claim | predicted | measured | tolerance | result |\n|---|---|---|---|---|---|\n",
        checks.len() - failed,
        checks.len(),
        if failed > 0 {
            format!(" ({failed} FAIL)")
        } else {
            String::new()
        }
    );
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    for (study, c) in checks {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            cell(study),
            cell(&c.claim),
            cell(&c.predicted),
            cell(&c.measured),
            cell(&c.tolerance),
            if c.pass { "PASS" } else { "**FAIL**" }
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_pass_and_fail_at_their_tolerance() {
        assert!(Check::relative("c", 1.0, 1.0 + 9e-3, 1e-2).pass);
        assert!(!Check::relative("c", 1.0, 1.0 + 2e-2, 1e-2).pass);
        assert!(!Check::relative("c", 1.0, f64::NAN, 1e-2).pass);
        assert!(Check::absolute("c", 0.0, 5e-13, 1e-12).pass);
        assert!(!Check::at_most("c", 2e-15, 1e-15).pass);
        assert!(!Check::at_least("c", f64::NAN, 1.0).pass);
        let t = table(&[("s".into(), Check::at_most("a | b", 1.0, 0.5))]);
        assert!(t.starts_with("0 of 1 checks pass (1 FAIL)"));
        assert!(t.contains("a \\| b") && t.contains("**FAIL**"));
    }
}
