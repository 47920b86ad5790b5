//! Reading and tokenizing the plotfile's text headers (`Header`, `Cell_H`, the one-line
//! FAB headers): a byte scanner that tracks line numbers, so that every parse failure
//! can say where it is, and that bounds every size it accepts, so that a hostile file
//! cannot make the reader allocate or loop without limit.
//!
//! The grammar is that of C++ `operator>>`: whitespace (newlines included) separates
//! tokens, and `(`, `)` and `,` are tokens of their own. Only the version line and the
//! field names are read as whole lines.

use crate::IBox;
pub(in crate::io) use crate::io::text::{Fail, quote};

/// Longest line accepted in a text header (the min/max line of a `Cell_H` with 4096
/// fields is about 100 KB).
pub(super) const MAX_LINE_BYTES: usize = 1 << 20;
/// Longest token accepted: numbers and file names are far shorter.
const MAX_TOKEN_BYTES: usize = 256;
/// Box corners must fit AMReX's `int`, which keeps refined corners far from i64 overflow.
const MAX_CORNER: i64 = i32::MAX as i64;

/// Result of a scanning step.
pub(super) type Scan<T> = std::result::Result<T, Fail>;

/// A cursor over header text that knows its line number.
pub(super) struct Scanner<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

fn is_delim(b: u8) -> bool {
    b.is_ascii_whitespace() || matches!(b, b'(' | b')' | b',')
}

impl<'a> Scanner<'a> {
    /// A scanner at the start of `text`, refusing text with over-long lines.
    pub fn new(text: &'a str) -> Scan<Scanner<'a>> {
        for (i, line) in text.split('\n').enumerate() {
            if line.len() > MAX_LINE_BYTES {
                return Err(Fail {
                    line: i + 1,
                    what: format!(
                        "line is {} bytes long; the limit is {MAX_LINE_BYTES}",
                        line.len()
                    ),
                });
            }
        }
        Ok(Scanner {
            text,
            pos: 0,
            line: 1,
        })
    }

    /// The current 1-based line.
    pub fn line(&self) -> usize {
        self.line
    }

    /// A failure at the current line.
    pub fn fail(&self, what: impl Into<String>) -> Fail {
        Fail {
            line: self.line,
            what: what.into(),
        }
    }

    fn bytes(&self) -> &'a [u8] {
        self.text.as_bytes()
    }

    fn skip_ws(&mut self) {
        while let Some(&b) = self.bytes().get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
    }

    /// True when only whitespace is left.
    pub fn at_end(&mut self) -> bool {
        self.skip_ws();
        self.pos >= self.text.len()
    }

    /// The next non-blank byte, without consuming it.
    pub fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.bytes().get(self.pos).copied()
    }

    /// Consume the punctuation byte `c`, or fail saying what it was part of.
    pub fn expect(&mut self, c: u8, context: &str) -> Scan<()> {
        match self.peek() {
            Some(b) if b == c => {
                self.pos += 1;
                Ok(())
            }
            Some(_) => {
                let found = self.peek_token();
                Err(self.fail(format!(
                    "expected '{}' in {context}, found {}",
                    c as char,
                    quote(found)
                )))
            }
            None => Err(self.fail(format!(
                "expected '{}' in {context}, found the end of the file",
                c as char
            ))),
        }
    }

    /// Consume `c` if it comes next.
    pub fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn peek_token(&self) -> &'a str {
        let rest = &self.text[self.pos..];
        let end = rest
            .bytes()
            .skip(1)
            .position(is_delim)
            .map_or(rest.len(), |p| p + 1);
        &rest[..end.min(rest.len())]
    }

    /// The next token: a run of bytes other than whitespace and `(),`.
    pub fn token(&mut self, what: &str) -> Scan<&'a str> {
        self.skip_ws();
        let rest = &self.text[self.pos..];
        let len = rest.bytes().position(is_delim).unwrap_or(rest.len());
        if len == 0 {
            return Err(match rest.chars().next() {
                None => self.fail(format!("expected {what}, found the end of the file")),
                Some(c) => self.fail(format!("expected {what}, found {c:?}")),
            });
        }
        if len > MAX_TOKEN_BYTES {
            return Err(self.fail(format!(
                "expected {what}, found a token of {len} bytes (the limit is {MAX_TOKEN_BYTES})"
            )));
        }
        self.pos += len;
        Ok(&rest[..len])
    }

    /// The next token as an integer.
    pub fn int(&mut self, what: &str) -> Scan<i64> {
        let t = self.token(what)?;
        t.parse()
            .map_err(|_| self.fail(format!("expected {what} (an integer), found {}", quote(t))))
    }

    /// The next token as an integer in `range` (so that it can size something).
    pub fn int_in(&mut self, what: &str, range: std::ops::RangeInclusive<i64>) -> Scan<i64> {
        let v = self.int(what)?;
        if !range.contains(&v) {
            return Err(self.fail(format!(
                "{what} is {v}; it must be between {} and {}",
                range.start(),
                range.end()
            )));
        }
        Ok(v)
    }

    /// The next token as a floating-point number (C++ spellings of NaN and infinity
    /// included, since AMReX writes them for empty or broken data).
    pub fn float(&mut self, what: &str) -> Scan<f64> {
        let t = self.token(what)?;
        // Rust's parser takes the spellings C++ streams write: `nan`, `-nan`, `inf`.
        t.parse()
            .map_err(|_| self.fail(format!("expected {what} (a number), found {}", quote(t))))
    }

    /// A number that must be finite (a time, which nothing downstream can check).
    pub fn finite(&mut self, what: &str) -> Scan<f64> {
        let v = self.float(what)?;
        if !v.is_finite() {
            return Err(self.fail(format!("{what} is {v}: it must be a finite number")));
        }
        Ok(v)
    }

    /// The whole next line, trimmed. What is left of the current line must be blank:
    /// a name is never read from the tail of another item's line.
    pub fn next_line(&mut self, what: &str) -> Scan<&'a str> {
        let at_line_start = self.pos == 0 || self.bytes()[self.pos - 1] == b'\n';
        if !at_line_start {
            let rest = &self.text[self.pos..];
            let tail = &rest[..rest.find('\n').unwrap_or(rest.len())];
            if !tail.trim().is_empty() {
                return Err(self.fail(format!(
                    "unexpected {} before {what}, which must start a new line",
                    quote(tail.trim())
                )));
            }
            self.pos += tail.len();
            if self.pos < self.text.len() {
                self.pos += 1;
                self.line += 1;
            }
        }
        if self.pos >= self.text.len() {
            return Err(self.fail(format!("expected {what}, found the end of the file")));
        }
        let rest = &self.text[self.pos..];
        let len = rest.find('\n').unwrap_or(rest.len());
        self.pos += len;
        Ok(rest[..len].trim())
    }

    /// Three comma-separated integers in parentheses: `(a,b,c)`.
    pub fn int_vect(&mut self, what: &str) -> Scan<[i64; 3]> {
        self.expect(b'(', what)?;
        let mut v = [0; 3];
        for (a, slot) in v.iter_mut().enumerate() {
            if a > 0 {
                self.expect(b',', what)?;
            }
            *slot = self.int(what)?;
        }
        if self.peek() == Some(b',') {
            return Err(self.fail(format!(
                "{what} has more than 3 components: only 3-D data are supported"
            )));
        }
        self.expect(b')', what)?;
        Ok(v)
    }

    /// One integer for all three axes, or `(a,b,c)`, each in `range`: AMReX writes
    /// ghost counts and ratios either way depending on its version.
    pub fn int_or_vect_in(
        &mut self,
        what: &str,
        range: std::ops::RangeInclusive<i64>,
    ) -> Scan<[i64; 3]> {
        let v = if self.peek() == Some(b'(') {
            self.int_vect(what)?
        } else {
            [self.int(what)?; 3]
        };
        if v.iter().any(|c| !range.contains(c)) {
            return Err(self.fail(format!(
                "{what} {v:?} must be between {} and {}",
                range.start(),
                range.end()
            )));
        }
        Ok(v)
    }

    /// A cell-centred AMReX box `((lo) (hi) (type))` with inclusive `hi`.
    pub fn ibox(&mut self, what: &str) -> Scan<IBox> {
        self.expect(b'(', what)?;
        let lo = self.int_vect(what)?;
        let hi = self.int_vect(what)?;
        let ty = self.int_vect(what)?;
        self.expect(b')', what)?;
        if let Some(v) = lo.iter().chain(&hi).find(|v| v.abs() > MAX_CORNER) {
            return Err(self.fail(format!(
                "{what} has a corner coordinate {v} outside the range of a 32-bit int"
            )));
        }
        if ty != [0, 0, 0] {
            return Err(self.fail(format!(
                "{what} has index type {ty:?}: only cell-centred (0,0,0) data are supported"
            )));
        }
        Ok(IBox::from_inclusive(lo, hi))
    }
}

/// Write a box the way AMReX does: `((lo) (hi) (0,0,0))` with inclusive `hi`.
pub(super) fn format_box(b: &IBox) -> String {
    let [a, b2, c] = b.lo;
    let [x, y, z] = b.hi_inclusive();
    format!("(({a},{b2},{c}) ({x},{y},{z}) (0,0,0))")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_lines_and_boxes() {
        let mut s = Scanner::new("abc 12\n\n((1,2,3) (4,5,6) (0,0,0)) 1.5e+00,").unwrap();
        assert_eq!(s.token("a word").unwrap(), "abc");
        assert_eq!(s.int("n").unwrap(), 12);
        let b = s.ibox("box").unwrap();
        assert_eq!(s.line(), 3);
        assert_eq!(b, IBox::new([1, 2, 3], [5, 6, 7]));
        assert_eq!(format_box(&b), "((1,2,3) (4,5,6) (0,0,0))");
        assert_eq!(s.float("x").unwrap(), 1.5);
        s.expect(b',', "list").unwrap();
        assert!(s.at_end());
        let e = s.int("count").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.what.contains("end of the file"), "{}", e.what);
    }

    #[test]
    fn names_are_whole_lines() {
        let mut s = Scanner::new("V1\n2\n x velocity \ny\n").unwrap();
        assert_eq!(s.next_line("version").unwrap(), "V1");
        assert_eq!(s.int("n").unwrap(), 2);
        assert_eq!(s.next_line("name").unwrap(), "x velocity");
        assert_eq!(s.next_line("name").unwrap(), "y");
        assert_eq!(s.line(), 4);
    }

    #[test]
    fn refuses_bad_numbers_boxes_and_long_lines() {
        let mut s = Scanner::new("1x").unwrap();
        let e = s.int("the count").unwrap_err();
        assert!(e.what.contains("\"1x\""), "{}", e.what);
        let mut s = Scanner::new("((0,0) (1,1) (0,0))").unwrap();
        assert!(s.ibox("box").is_err());
        let mut s = Scanner::new("((0,0,0) (1,1,1) (1,1,1))").unwrap();
        assert!(s.ibox("box").unwrap_err().what.contains("cell-centred"));
        let mut s = Scanner::new("((0,0,0) (9999999999,1,1) (0,0,0))").unwrap();
        assert!(s.ibox("box").unwrap_err().what.contains("32-bit"));
        let long = "1".repeat(MAX_LINE_BYTES + 1);
        assert_eq!(Scanner::new(&long).err().unwrap().line, 1);
        assert!(Scanner::new(&"9".repeat(300)).unwrap().int("n").is_err());
    }

    #[test]
    fn floats_as_cpp_writes_them() {
        let mut s = Scanner::new("nan -nan -inf 1.0e+00 x").unwrap();
        assert!(s.float("a").unwrap().is_nan());
        assert!(s.float("b").unwrap().is_nan());
        assert_eq!(s.float("c").unwrap(), f64::NEG_INFINITY);
        assert_eq!(s.float("d").unwrap(), 1.0);
        assert!(s.float("e").is_err());
        let mut s = Scanner::new("0.5\nnan inf").unwrap();
        assert_eq!(s.finite("the time").unwrap(), 0.5);
        let e = s.finite("the time").unwrap_err();
        assert!(e.line == 2 && e.what.contains("the time is NaN"), "{e:?}");
        assert!(s.finite("the time").is_err());
    }

    #[test]
    fn one_int_or_three() {
        let mut s = Scanner::new("(1,2,3) 4 9").unwrap();
        assert_eq!(s.int_or_vect_in("r", 1..=8).unwrap(), [1, 2, 3]);
        assert_eq!(s.int_or_vect_in("r", 1..=8).unwrap(), [4; 3]);
        let e = s.int_or_vect_in("r", 1..=8).unwrap_err();
        assert!(e.what.contains("between 1 and 8"), "{}", e.what);
    }

    #[test]
    fn a_line_item_must_start_its_line() {
        let mut s = Scanner::new("2 extra\nname\n").unwrap();
        s.int("n").unwrap();
        assert!(s.next_line("a name").unwrap_err().what.contains("extra"));
    }
}
