//! The `key = value` text that Enzo's parameter and hierarchy files are made of: one
//! entry per line, `#` starting a comment, values of whitespace-separated numbers or a
//! single word. Values keep their line numbers so that every parse failure can say
//! where it is; numbers are parsed only when asked for, with the count checked, so that
//! a value can never size an allocation by itself.

use crate::io::text::{Fail, quote};

/// One `key = value` line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Entry<'a> {
    /// The key, trimmed (`TopGridDimensions`, `Pointer: Grid[3]->NextGridThisLevel`).
    pub key: &'a str,
    /// The value, trimmed; empty for `Key =`, which every parser of a value refuses.
    pub value: Value<'a>,
}

/// A value and the 1-based line it was on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Value<'a> {
    /// 1-based line number.
    pub line: usize,
    /// The text after `=`, trimmed.
    pub text: &'a str,
}

/// What one line of a key-value file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Line<'a> {
    /// Nothing but whitespace or a comment: Enzo separates grid blocks with these.
    Blank,
    /// An entry, possibly with an empty value: a key written without its value is
    /// kept, so that the key's parser reports it at its line instead of it being
    /// taken for absent.
    Entry(Entry<'a>),
    /// Text without `=`, or with nothing before it.
    Other(&'a str),
}

/// Classify line number `line` (1-based) whose text is `text`.
pub(super) fn parse_line(line: usize, text: &str) -> Line<'_> {
    let body = text.split('#').next().unwrap_or("").trim();
    if body.is_empty() {
        return Line::Blank;
    }
    match body.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Line::Entry(Entry {
            key: k.trim(),
            value: Value {
                line,
                text: v.trim(),
            },
        }),
        _ => Line::Other(body),
    }
}

impl<'a> Value<'a> {
    /// A failure at this value's line.
    pub fn fail(&self, what: impl Into<String>) -> Fail {
        Fail {
            line: self.line,
            what: what.into(),
        }
    }

    /// The first `N` whitespace-separated numbers; further words are ignored, since
    /// Enzo appends remarks such as `0 (do not modify)`.
    pub fn numbers<T: std::str::FromStr, const N: usize>(
        &self,
        key: &str,
        kind: &str,
    ) -> Result<[T; N], Fail> {
        let mut words = self.text.split_whitespace();
        let mut out = Vec::with_capacity(N);
        for i in 0..N {
            let found = match words.next() {
                None => "the end of the line".to_string(),
                Some(w) => match w.parse::<T>() {
                    Ok(v) => {
                        out.push(v);
                        continue;
                    }
                    Err(_) => quote(w),
                },
            };
            let what = if N == 1 {
                format!("{key}: expected {kind}, found {found}")
            } else {
                format!(
                    "{key}: expected {N} {kind}s, found {found} as value {}",
                    i + 1
                )
            };
            return Err(self.fail(what));
        }
        out.try_into()
            .map_err(|_| self.fail(format!("{key}: expected {N} values")))
    }

    /// One integer.
    pub fn int(&self, key: &str) -> Result<i64, Fail> {
        self.numbers::<i64, 1>(key, "an integer").map(|[v]| v)
    }

    /// One number.
    pub fn float(&self, key: &str) -> Result<f64, Fail> {
        self.numbers::<f64, 1>(key, "a number").map(|[v]| v)
    }

    /// Three integers, one per axis.
    pub fn ints3(&self, key: &str) -> Result<[i64; 3], Fail> {
        self.numbers(key, "integer")
    }

    /// Three numbers, one per axis.
    pub fn floats3(&self, key: &str) -> Result<[f64; 3], Fail> {
        self.numbers(key, "number")
    }

    /// The first word (a file or field name).
    pub fn word(&self) -> &'a str {
        self.text.split_whitespace().next().unwrap_or("")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_entries_and_comments() {
        assert_eq!(parse_line(1, "   "), Line::Blank);
        assert_eq!(parse_line(1, "#TimeUnits = 3"), Line::Blank);
        assert_eq!(parse_line(1, "Grid"), Line::Other("Grid"));
        assert_eq!(parse_line(1, "= 3"), Line::Other("= 3"));
        let Line::Entry(e) = parse_line(2, "NumberOfBaryonFields =  ") else {
            panic!("a key without a value is an entry");
        };
        assert_eq!(e.value, Value { line: 2, text: "" });
        assert!(e.value.int("NumberOfBaryonFields").is_err());
        let Line::Entry(e) = parse_line(7, "Pointer: Grid[1]->NextGridThisLevel = 0 # x") else {
            panic!("not an entry");
        };
        assert_eq!(e.key, "Pointer: Grid[1]->NextGridThisLevel");
        assert_eq!(e.value, Value { line: 7, text: "0" });
    }

    #[test]
    fn numbers_are_counted_and_named() {
        let v = Value {
            line: 3,
            text: "16 16 16 ",
        };
        assert_eq!(v.ints3("TopGridDimensions").unwrap(), [16; 3]);
        let v = Value {
            line: 4,
            text: "0 (do not modify)",
        };
        assert_eq!(v.int("NumberOfParticles").unwrap(), 0);
        let v = Value {
            line: 5,
            text: "0.25 abc 0.5",
        };
        let e = v.floats3("GridLeftEdge").unwrap_err();
        assert_eq!(e.line, 5);
        assert!(
            e.what.contains("GridLeftEdge") && e.what.contains("\"abc\""),
            "{}",
            e.what
        );
        let e = Value {
            line: 1,
            text: "1 2",
        }
        .ints3("GridEndIndex")
        .unwrap_err();
        assert!(e.what.contains("end of the line"), "{}", e.what);
    }
}
