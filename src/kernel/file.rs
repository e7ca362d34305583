//! Kernels of one's own: a TOML file of exact rational pieces, validated and registered for the
//! process as [`KernelName::File`].
//!
//! The file (docs/guide.md, "Your own kernels") gives the shape `f(q)` of
//! `W(r, h) = σ_d h^{−d} f(r/h)`:
//!
//! ```toml
//! name = "my-cubic"
//! support = "2"
//! [[piece]]
//! from = "0"
//! to = "1"
//! coefficients = ["1", "0", "-3/2", "3/4"]   # f(q) = 1 − 3/2 q² + 3/4 q³, ascending powers
//! [[piece]]
//! from = "1"
//! to = "2"
//! coefficients = ["2", "-3", "3/2", "-1/4"]  # ¼ (2 − q)³
//! ```
//!
//! Every number is a rational written as a string: an integer, `p/q`, or a finite decimal such
//! as `"2.5"` (read exactly). `σ_d = 1 / (c_d ∫₀^R f(q) q^{d−1} dq)` is computed exactly by
//! [`crate::kernel::Kernel::new`] as for the built-in kernels.
//!
//! A file is refused, with one line `FILE:LINE: message` ([`KernelFileError`]), when it does
//! not parse; has a key other than these; has a number that is not such a rational; a name
//! that is a built-in kernel's (or not of letters, digits, `-`, `_`, `.`); a support not in
//! `(0, 16]`; pieces that do not cover `[0, support]` one after the other (the first from 0,
//! each from the previous one's `to`, the last to the support); an empty piece (`from ≥ to`, or
//! no coefficients); more than [`MAX_COEFFS`] coefficients in a piece (degree 15, the f64
//! path's limit) or more than [`MAX_PIECES`] pieces; an `f` that does not vanish at the
//! support (the kernel would not be compact: it would jump to zero there); or an integral
//! `∫₀^R f(q) q^{d−1} dq` that is not positive in some dimension d = 1, 2, 3 (no normalisation
//! `σ_d > 0` exists).
//!
//! Registered kernels live for the process: the name is interned once (leaked, as the names of
//! `wendland:L,K` are) so that [`KernelName`] stays `Copy`; loading the same kernel twice gives
//! the same [`KernelName::File`], and another kernel under a name already registered is refused.

use std::ops::Range;
use std::path::Path;
use std::sync::Mutex;

use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use serde::Deserialize;
use toml::Spanned;

use super::KernelName;
use crate::fastpoly::MAX_COEFFS;
use crate::poly::{Piecewise, Poly, Rational, int};

/// Most pieces in one kernel file.
pub const MAX_PIECES: usize = 64;
/// Largest support radius, units of h (the built-in kernels reach 3).
pub const MAX_SUPPORT: i64 = 16;
/// Most kernel files one process registers.
pub const MAX_FILE_KERNELS: usize = 256;
/// Largest kernel file read, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// Longest rational string, in characters (a 200-digit numerator is far past any kernel).
const MAX_RATIONAL_CHARS: usize = 200;

/// A kernel file that cannot be used: `FILE:LINE: message` on one line (line 0 when the
/// whole file is at fault).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct KernelFileError {
    /// The file, as named by the user.
    pub file: String,
    /// 1-based line of the key at fault (0: the whole file).
    pub line: usize,
    /// What is wrong and what is valid.
    pub message: String,
}

/// One piece of a kernel file: `f(q) = poly(q)` on `[from, to)`, with the line it starts on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FilePiece {
    /// Left end.
    pub from: Rational,
    /// Right end.
    pub to: Rational,
    /// The polynomial in q.
    pub poly: Poly,
}

/// A validated kernel file: its name, support and pieces as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KernelDefinition {
    /// The `name` key.
    pub name: String,
    /// The `support` key, units of h.
    pub support: Rational,
    /// The `[[piece]]` tables in order, covering `[0, support)` contiguously.
    pub pieces: Vec<FilePiece>,
    /// The file it was read from (for reports).
    pub file: String,
}

impl KernelDefinition {
    /// The shape `f` as an exact piecewise polynomial on `[0, support)`.
    pub fn shape(&self) -> Piecewise {
        let mut breaks: Vec<Rational> = self.pieces.iter().map(|p| p.from.clone()).collect();
        breaks.push(self.support.clone());
        Piecewise::from_pieces(breaks, self.pieces.iter().map(|p| p.poly.clone()).collect())
    }
}

/// A registered kernel: its definition, interned name and exact shape.
#[derive(Debug)]
pub struct FileKernel {
    /// The definition as read.
    pub definition: KernelDefinition,
    /// The name, interned for the process.
    pub name: &'static str,
    /// The shape `f` on `[0, support)`.
    pub shape: Piecewise,
}

static REGISTRY: Mutex<Vec<&'static FileKernel>> = Mutex::new(Vec::new());

fn registry() -> std::sync::MutexGuard<'static, Vec<&'static FileKernel>> {
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// The registered kernel `File(index)`. Every `File` index is made by `register` (at load), so a
/// missing one is a programming error.
pub fn get(index: u16) -> &'static FileKernel {
    registry()
        .get(usize::from(index))
        .copied()
        .expect("KernelName::File indices come from kernel::file::register")
}

/// The registered kernel called `name`, if any.
pub fn find(name: &str) -> Option<KernelName> {
    registry()
        .iter()
        .position(|k| k.name == name)
        .map(|i| KernelName::File(i as u16))
}

/// Every registered kernel, in the order registered.
pub fn registered() -> Vec<KernelName> {
    (0..registry().len())
        .map(|i| KernelName::File(i as u16))
        .collect()
}

/// Registers `def` (already validated by [`parse`]) for the process. The same definition
/// again gives the same name; a different kernel under a registered name is refused, as is
/// more than [`MAX_FILE_KERNELS`] kernels. `line` is the line of the `name` key, for messages.
fn register(def: KernelDefinition, line: usize) -> Result<KernelName, KernelFileError> {
    let mut reg = registry();
    if let Some(i) = reg.iter().position(|k| k.name == def.name) {
        let old = &reg[i].definition;
        if old.support == def.support && old.pieces == def.pieces {
            return Ok(KernelName::File(i as u16));
        }
        return Err(KernelFileError {
            message: format!(
                "name = \"{}\" is already the name of a different kernel (from {}); give this \
                 one another name",
                def.name, old.file
            ),
            file: def.file,
            line,
        });
    }
    if reg.len() >= MAX_FILE_KERNELS {
        return Err(KernelFileError {
            message: format!("more than {MAX_FILE_KERNELS} kernel files in one run"),
            file: def.file,
            line: 0,
        });
    }
    let shape = def.shape();
    let name: &'static str = Box::leak(def.name.clone().into_boxed_str());
    let kernel: &'static FileKernel = Box::leak(Box::new(FileKernel {
        definition: def,
        name,
        shape,
    }));
    reg.push(kernel);
    Ok(KernelName::File((reg.len() - 1) as u16))
}

/// Reads, validates and registers the kernel file at `path` ([`parse`], then registration):
/// the kernel's name for every command.
pub fn load(path: &Path) -> Result<KernelName, KernelFileError> {
    use std::io::Read as _;
    let file = path.display().to_string();
    let whole = |message: String| KernelFileError {
        file: file.clone(),
        line: 0,
        message,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| whole(format!("cannot read the kernel file: {e}")))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(whole(format!(
            "the kernel file is larger than {MAX_FILE_BYTES} bytes"
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        KernelFileError {
            line: line_of(&String::from_utf8_lossy(&e.as_bytes()[..at]), at),
            file: file.clone(),
            message: "not UTF-8 text".into(),
        }
    })?;
    load_text(&text, &file)
}

/// Validates and registers the text of a kernel file (`file` names it in messages and
/// reports), as [`load`] does a file's.
pub fn load_text(text: &str, file: &str) -> Result<KernelName, KernelFileError> {
    let (def, line) = parse_located(text, file)?;
    register(def, line)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Spanned<String>,
    support: Spanned<String>,
    piece: Vec<Spanned<RawPiece>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPiece {
    from: Spanned<String>,
    to: Spanned<String>,
    coefficients: Spanned<Vec<Spanned<String>>>,
}

/// The 1-based line of byte `at` of `text`.
fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Parses and validates the text of a kernel file (`file` names it in messages), without
/// registering it.
pub fn parse(text: &str, file: &str) -> Result<KernelDefinition, KernelFileError> {
    parse_located(text, file).map(|(d, _)| d)
}

/// [`parse`], with the line of the `name` key.
fn parse_located(text: &str, file: &str) -> Result<(KernelDefinition, usize), KernelFileError> {
    let at = |span: Range<usize>, message: String| KernelFileError {
        file: file.to_string(),
        line: line_of(text, span.start),
        message: message.replace('\n', " "),
    };
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let message = e.message().trim().to_string();
        let hint = if message.starts_with("missing field") {
            " (a kernel file has name, support and [[piece]] tables with from, to, coefficients)"
        } else if message.starts_with("unknown field") {
            " (the keys are name, support, and from, to, coefficients in each [[piece]])"
        } else {
            ""
        };
        at(
            e.span().unwrap_or(0..0),
            format!("kernel file: {message}{hint}"),
        )
    })?;
    let name = raw.name.get_ref();
    let name_line = line_of(text, raw.name.span().start);
    let name_ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !name_ok {
        return Err(at(
            raw.name.span(),
            format!(
                "name = {name:?}: expected 1 to 64 letters, digits, '-', '_' or '.' (it is used \
                 in comma-separated kernel lists)"
            ),
        ));
    }
    if KernelName::builtin(name).is_some() {
        return Err(at(
            raw.name.span(),
            format!(
                "name = \"{name}\" is a built-in kernel's name; give the file's kernel another"
            ),
        ));
    }
    let rational = |v: &Spanned<String>, key: &str| {
        parse_rational(v.get_ref()).ok_or_else(|| {
            at(
                v.span(),
                format!(
                    "{key} = {:?} is not a rational (expected an integer, p/q or a finite \
                     decimal, as a string, e.g. \"-3/2\")",
                    shorten(v.get_ref())
                ),
            )
        })
    };
    let support = rational(&raw.support, "support")?;
    if !support.is_positive() || support > int(MAX_SUPPORT) {
        return Err(at(
            raw.support.span(),
            format!(
                "support = \"{support}\" is out of range (expected a rational in (0, \
                 {MAX_SUPPORT}], units of h)"
            ),
        ));
    }
    if raw.piece.is_empty() {
        return Err(at(
            raw.support.span(),
            "piece: the kernel has no [[piece]] tables (expected pieces covering [0, support])"
                .into(),
        ));
    }
    if raw.piece.len() > MAX_PIECES {
        return Err(at(
            raw.piece[MAX_PIECES].span(),
            format!(
                "piece: {} [[piece]] tables, more than the limit {MAX_PIECES}",
                raw.piece.len()
            ),
        ));
    }
    let mut pieces: Vec<FilePiece> = Vec::with_capacity(raw.piece.len());
    for (i, sp) in raw.piece.iter().enumerate() {
        let p = sp.get_ref();
        let from = rational(&p.from, &format!("piece[{i}].from"))?;
        let to = rational(&p.to, &format!("piece[{i}].to"))?;
        let expected_from = pieces.last().map_or_else(Rational::zero, |q| q.to.clone());
        if from != expected_from {
            let why = if i == 0 {
                "the first piece starts at 0".to_string()
            } else {
                format!("piece[{}] ends there; pieces must be contiguous", i - 1)
            };
            return Err(at(
                p.from.span(),
                format!("piece[{i}].from = \"{from}\": expected \"{expected_from}\" ({why})"),
            ));
        }
        if from >= to {
            return Err(at(
                p.to.span(),
                format!(
                    "piece[{i}]: empty piece, from = \"{from}\" >= to = \"{to}\" (expected from < to)"
                ),
            ));
        }
        if to > support {
            return Err(at(
                p.to.span(),
                format!(
                    "piece[{i}].to = \"{to}\" is past the support \"{support}\" (the pieces cover [0, support])"
                ),
            ));
        }
        let coeffs = p.coefficients.get_ref();
        if coeffs.is_empty() {
            return Err(at(
                p.coefficients.span(),
                format!(
                    "piece[{i}].coefficients is empty: an empty piece (give f(q) on it, ascending powers of q)"
                ),
            ));
        }
        if coeffs.len() > MAX_COEFFS {
            return Err(at(
                p.coefficients.span(),
                format!(
                    "piece[{i}].coefficients: {} coefficients, more than the f64 path's limit \
                     {MAX_COEFFS} (degree {})",
                    coeffs.len(),
                    MAX_COEFFS - 1
                ),
            ));
        }
        let c = coeffs
            .iter()
            .enumerate()
            .map(|(j, v)| rational(v, &format!("piece[{i}].coefficients[{j}]")))
            .collect::<Result<Vec<_>, _>>()?;
        pieces.push(FilePiece {
            from,
            to,
            poly: Poly::new(c),
        });
    }
    let last = raw.piece.last().expect("at least one piece").get_ref();
    let end = pieces.last().expect("at least one piece");
    if end.to != support {
        return Err(at(
            last.to.span(),
            format!(
                "piece[{}].to = \"{}\": the last piece must end at the support \"{support}\" \
                 (the pieces cover [0, support])",
                pieces.len() - 1,
                end.to
            ),
        ));
    }
    let at_support = end.poly.eval(&support);
    if !at_support.is_zero() {
        return Err(at(
            last.coefficients.span(),
            format!(
                "piece[{}]: f(support) = f({support}) = {at_support}, not 0: the kernel is not \
                 compact (it would jump to zero at the support)",
                pieces.len() - 1
            ),
        ));
    }
    let def = KernelDefinition {
        name: name.clone(),
        support,
        pieces,
        file: file.to_string(),
    };
    let shape = def.shape();
    for dim in 1..=3 {
        let measure = Poly::new(
            std::iter::repeat_n(Rational::zero(), dim - 1)
                .chain([int(1)])
                .collect(),
        );
        let integral = shape.integrate_with_weight(&measure);
        if !integral.is_positive() {
            return Err(at(
                raw.piece[0].span(),
                format!(
                    "piece: ∫₀^R f(q) q^{} dq = {integral} in {dim}D is not positive: no \
                     normalisation σ_{dim} > 0 makes W integrate to one",
                    dim - 1
                ),
            ));
        }
    }
    Ok((def, name_line))
}

/// At most 40 characters of a value, for messages.
fn shorten(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// An exact rational from `"n"`, `"p/q"` (q ≠ 0) or a finite decimal `"a.b"`, each with an
/// optional sign; surrounding spaces allowed. `None` for anything else.
pub fn parse_rational(s: &str) -> Option<Rational> {
    let s = s.trim();
    if s.is_empty() || s.len() > MAX_RATIONAL_CHARS {
        return None;
    }
    let (negative, body) = match s.as_bytes()[0] {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    let big = |t: &str| t.parse::<BigInt>().ok();
    let value = if let Some((n, d)) = body.split_once('/') {
        if !digits(n) || !digits(d) {
            return None;
        }
        let d = big(d)?;
        if d.is_zero() {
            return None;
        }
        Rational::new(big(n)?, d)
    } else if let Some((i, f)) = body.split_once('.') {
        if !(digits(i) || i.is_empty()) || !digits(f) || (i.is_empty() && f.is_empty()) {
            return None;
        }
        let whole = if i.is_empty() {
            BigInt::zero()
        } else {
            big(i)?
        };
        let scale = BigInt::from(10).pow(f.len() as u32);
        Rational::new(whole * &scale + big(f)?, scale)
    } else {
        if !digits(body) {
            return None;
        }
        Rational::from_integer(big(body)?)
    };
    Some(if negative { -value } else { value })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::rat;

    #[test]
    fn rationals_parse_exactly_and_nothing_else_does() {
        assert_eq!(parse_rational("-3/2"), Some(rat(-3, 2)));
        assert_eq!(parse_rational("4/6"), Some(rat(2, 3)));
        assert_eq!(parse_rational("2.5"), Some(rat(5, 2)));
        assert_eq!(parse_rational("-.25"), Some(rat(-1, 4)));
        assert_eq!(parse_rational("+7"), Some(int(7)));
        for bad in [
            "", "1/0", "1/-2", "abc", "1e3", "1.", "--1", "1/2/3", "0x10", ".",
        ] {
            assert_eq!(parse_rational(bad), None, "{bad:?}");
        }
    }
}
