//! A scene file's errors, `FILE:LINE: key: message` on one line, and how they find their line
//! and key.
//!
//! The line is counted from a byte offset. The key comes from the document's spans, as the
//! toml crate's parser gives them ([`DeTable`]: every key and value with the bytes it covers,
//! [`toml::Spanned`]): the key an error's offset falls in, array-of-tables entries numbered
//! from 0 (`body[1].radius`). An offset between keys (a duplicate key, a syntax error after a
//! value) belongs to the innermost table around it and, in it, to the last key that starts
//! before it, so a value continued over lines keeps its key.

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// Longest message of a [`SceneError`] (a value quoted in it is cut short beyond this).
const MAX_MESSAGE: usize = 400;
/// Longest key quoted in a message, in characters.
const MAX_KEY: usize = 64;

/// A scene file that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct SceneError {
    /// The file.
    pub file: String,
    /// 1-based line (0 when the whole file is at fault).
    pub line: usize,
    /// What is wrong, naming the key and the accepted range.
    pub message: String,
}

impl SceneError {
    /// The error at byte `at` of `text` (its line), with `message` made one bounded line.
    pub(super) fn at(file: &str, text: &str, at: usize, message: &str) -> SceneError {
        SceneError {
            file: file.to_string(),
            line: line_of(text, at),
            message: one_line(message),
        }
    }

    /// An error of the whole file (line 0: too large, unreadable, not a scene at all).
    pub(super) fn whole(file: &str, message: &str) -> SceneError {
        SceneError {
            file: file.to_string(),
            line: 0,
            message: one_line(message),
        }
    }
}

/// The 1-based line of byte `at` (clamped to the text; any byte offset, not only a character
/// boundary): at most the text's `'\n'` count plus one.
fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// `message` on one line and of bounded length: control characters (newlines included) and
/// the Unicode line separators are escaped, and text past [`MAX_MESSAGE`] characters is cut.
fn one_line(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4 * MAX_MESSAGE));
    for (n, c) in message.chars().enumerate() {
        if n == MAX_MESSAGE {
            out.push_str(" …");
            break;
        }
        if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A key as quoted in a message: on one line, at most [`MAX_KEY`] characters.
fn clean_key(k: &str) -> String {
    let k = one_line(k);
    match k.char_indices().nth(MAX_KEY) {
        Some((i, _)) => format!("{}…", &k[..i]),
        None => k,
    }
}

/// One key of a parsed document.
struct Entry {
    /// Dotted path, array-of-tables entries numbered from 0 (`body[1].radius`).
    path: String,
    /// Where its key starts (an array entry: its `[[header]]`).
    key: usize,
    /// Every byte it covers: key and value and, for a table, its header and all its keys
    /// (end included, so an offset just past a value still belongs to it).
    extent: Range<usize>,
    /// Its keys, if it is a table.
    keys: Option<Vec<Entry>>,
}

impl Entry {
    fn covers(&self, at: usize) -> bool {
        self.extent.start <= at && at <= self.extent.end
    }
}

/// The keys of `table` under `prefix`.
fn entries(table: &DeTable, prefix: &str) -> Vec<Entry> {
    table
        .iter()
        .map(|(k, v)| {
            let key = clean_key(k.get_ref());
            let path = if prefix.is_empty() {
                key
            } else {
                format!("{prefix}.{key}")
            };
            entry(path, k.span(), v)
        })
        .collect()
}

/// The entry of a key (its span `key`) and its value `v`: a table's keys, an array's tables
/// numbered from 0, and the extent over all of them. (The parser nests at most 80 levels, so
/// the recursion is shallow whatever the text.)
fn entry(path: String, key: Range<usize>, v: &toml::Spanned<DeValue>) -> Entry {
    let keys = match v.get_ref() {
        DeValue::Table(t) => Some(entries(t, &path)),
        DeValue::Array(a) => Some(
            a.iter()
                .enumerate()
                .filter(|(_, e)| e.get_ref().is_table())
                .map(|(i, e)| entry(format!("{path}[{i}]"), e.span(), e))
                .collect(),
        ),
        DeValue::String(_)
        | DeValue::Integer(_)
        | DeValue::Float(_)
        | DeValue::Boolean(_)
        | DeValue::Datetime(_) => None,
    };
    let mut extent = key.start.min(v.span().start)..key.end.max(v.span().end);
    for e in keys.iter().flatten() {
        extent = extent.start.min(e.extent.start)..extent.end.max(e.extent.end);
    }
    Entry {
        path,
        key: key.start,
        extent,
        keys,
    }
}

/// What an error's offset should be attributed to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Owner {
    /// The key it falls in (a value of the wrong type, a number that overflows).
    Key,
    /// The table it falls in: the message names the key itself (`unknown field`, `missing
    /// field`).
    Table,
    /// The key it falls in or, between keys, the last key before it in its table (syntax
    /// errors, duplicate keys).
    Nearest,
}

/// The dotted key of byte `at` among `keys` (see [`Owner`]); `None` at the document's top
/// level.
fn key_at(keys: &[Entry], at: usize, owner: Owner) -> Option<&str> {
    // A key that starts at `at` is the one at fault (a duplicate `[table]` header).
    if owner != Owner::Table
        && let Some(e) = keys.iter().find(|e| e.key == at)
    {
        return Some(&e.path);
    }
    // The innermost key around `at` (tables may interleave: `[a]`, `[b]`, `[a.c]`).
    let around = keys
        .iter()
        .filter(|e| e.covers(at) && (owner != Owner::Table || (e.keys.is_some() && e.key != at)))
        .min_by_key(|e| e.extent.len());
    match (around, owner) {
        (Some(e), _) => match &e.keys {
            Some(inner) => key_at(inner, at, owner).or(Some(&e.path)),
            None => Some(&e.path),
        },
        (None, Owner::Nearest) => keys
            .iter()
            .filter(|e| e.key <= at)
            .max_by_key(|e| e.key)
            .map(|e| e.path.as_str()),
        (None, Owner::Key | Owner::Table) => None,
    }
}

/// The dotted key of byte `at` of `text` (see [`Owner`]), from the document as far as it
/// parses.
fn key_in(text: &str, at: usize, owner: Owner) -> Option<String> {
    let (doc, _) = DeTable::parse_recoverable(text);
    key_at(&entries(doc.get_ref(), ""), at, owner).map(str::to_string)
}

/// A TOML error (of the parser, or of deserialising the parsed document) as a
/// [`SceneError`]: its line and its dotted key (`key: message`, or the message alone at the
/// top level).
pub(super) fn toml_error(text: &str, file: &str, e: &toml::de::Error, parsing: bool) -> SceneError {
    let message = e.message().trim().replace('\n', " ");
    let at = e.span().map_or(0, |s| s.start);
    let owner = if parsing {
        Owner::Nearest
    } else if message.starts_with("missing field") || message.starts_with("unknown field") {
        Owner::Table
    } else {
        Owner::Key
    };
    // Without a span the error belongs to the whole document.
    let key = e.span().and_then(|_| key_in(text, at, owner));
    let message = match key {
        Some(k) => format!("{k}: {message}"),
        None => message,
    };
    SceneError::at(file, text, at, &message)
}

/// Bytes that are not UTF-8 as a [`SceneError`]: the line, column and key (as far as the text
/// before them tells) of the first invalid byte.
pub(super) fn utf8_error(file: &str, e: &std::string::FromUtf8Error) -> SceneError {
    let at = e.utf8_error().valid_up_to();
    let bytes = e.as_bytes();
    let text = String::from_utf8_lossy(&bytes[..at]);
    let column = text[text.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    let key = key_in(&text, at, Owner::Nearest).map_or(String::new(), |k| format!("{k}: "));
    SceneError::at(
        file,
        &text,
        at,
        &format!(
            "{key}not UTF-8 text (invalid byte 0x{:02x} at column {column})",
            bytes[at]
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(text: &str, needle: &str, owner: Owner) -> Option<String> {
        key_in(text, text.find(needle).expect("in the text"), owner)
    }

    #[test]
    fn an_offset_names_the_dotted_key_it_falls_in_with_array_entries_numbered() {
        let text = "a = 1\n[t]\nb = [1,\n  2]\n[[u]]\nc = 3\n[[u]]\nc = 4\nd = { e = 5 }\n";
        assert_eq!(key(text, "1", Owner::Key).as_deref(), Some("a"));
        assert_eq!(key(text, "2]", Owner::Key).as_deref(), Some("t.b"));
        assert_eq!(key(text, "4", Owner::Key).as_deref(), Some("u[1].c"));
        assert_eq!(key(text, "5", Owner::Key).as_deref(), Some("u[1].d.e"));
        // A message that names its key gets the table it is in.
        assert_eq!(key(text, "e = 5", Owner::Table).as_deref(), Some("u[1].d"));
        assert_eq!(key(text, "a = 1", Owner::Table), None);
    }

    #[test]
    fn an_offset_between_keys_belongs_to_the_last_key_before_it_in_its_table() {
        let text = "[t]\nb = 1\nb = 2\n[v]\nz = 0\n[t]\n";
        let second_b = text.rfind("b = 2").expect("in the text");
        assert_eq!(
            key_in(text, second_b, Owner::Nearest).as_deref(),
            Some("t.b")
        );
        let second_t = text.rfind("t]").expect("in the text");
        assert_eq!(key_in(text, second_t, Owner::Nearest).as_deref(), Some("t"));
        assert_eq!(key_in("", 0, Owner::Nearest), None);
    }

    #[test]
    fn lines_and_messages_stay_within_the_text_and_on_one_line() {
        assert_eq!(line_of("a\nb\n", 100), 3);
        assert_eq!(line_of("a\nb\n", 2), 2);
        assert_eq!(one_line("a\nb\u{2028}c"), "a\\nb\\u{2028}c");
        assert!(one_line(&"x".repeat(1000)).chars().count() <= MAX_MESSAGE + 2);
    }
}
