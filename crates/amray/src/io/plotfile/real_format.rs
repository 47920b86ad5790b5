//! AMReX's `RealDescriptor`: how the reals of a FAB are laid out on disk, written as
//! `((8, (64 11 52 0 1 12 0 1023)),(8, (8 7 6 5 4 3 2 1)))` — a floating-point format
//! list (bits, exponent bits, mantissa bits, sign/exponent/mantissa start bits, hidden
//! bit, bias) and a byte order list. This module parses it, writes it, and decodes raw
//! bytes into values. Only IEEE 754 binary32/binary64 in plain big- or little-endian
//! order are supported; anything else is refused by name rather than misread.

use super::scan::{Scan, Scanner};
use crate::FieldArray;

/// The two IEEE 754 formats, as AMReX's `FPC` lists them.
const IEEE32: [i64; 8] = [32, 8, 23, 0, 1, 9, 0, 127];
const IEEE64: [i64; 8] = [64, 11, 52, 0, 1, 12, 0, 1023];
/// No descriptor list is longer than the 8-entry format list; more is garbage.
const MAX_LIST: usize = 16;

/// Bytes per real and their order, as read from (or written to) a FAB header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::io) struct RealFormat {
    /// 4 (binary32) or 8 (binary64).
    pub bytes: usize,
    /// Most significant byte first (AMReX's order `1 2 3 4`).
    pub big_endian: bool,
}

impl RealFormat {
    /// Little-endian binary32.
    pub const F32_LE: RealFormat = RealFormat {
        bytes: 4,
        big_endian: false,
    };
    /// Little-endian binary64.
    pub const F64_LE: RealFormat = RealFormat {
        bytes: 8,
        big_endian: false,
    };

    /// Parse a descriptor `((n, (format...)),(n, (order...)))`.
    pub(super) fn parse(s: &mut Scanner) -> Scan<RealFormat> {
        const WHAT: &str = "the real descriptor";
        s.expect(b'(', WHAT)?;
        let (fmt_count, fmt) = list(s, "the real format list")?;
        s.expect(b',', WHAT)?;
        let (ord_count, ord) = list(s, "the byte order list")?;
        s.expect(b')', WHAT)?;
        let bits = *fmt.first().unwrap_or(&0);
        let bytes = match fmt.as_slice() {
            f if f == IEEE32 => 4,
            f if f == IEEE64 => 8,
            _ => {
                return Err(s.fail(format!(
                    "unsupported real format {fmt:?}: only IEEE 754 32-bit {IEEE32:?} and \
                     64-bit {IEEE64:?} reals can be read"
                )));
            }
        };
        // AMReX writes the list length (8) before the format list; some writers put the
        // bytes per real there instead. Both are unambiguous; anything else is not.
        if fmt_count != fmt.len() as i64 && fmt_count != bytes as i64 {
            return Err(s.fail(format!(
                "unsupported real format: it says {fmt_count} bytes per real, but its format \
                 list describes {bits}-bit reals"
            )));
        }
        if ord_count != ord.len() as i64 || ord.len() != bytes {
            return Err(s.fail(format!(
                "unsupported real format: byte order list ({ord_count}, {ord:?}) does not \
                 describe {bytes}-byte reals"
            )));
        }
        let ascending = (1..=bytes as i64).collect::<Vec<_>>();
        let descending: Vec<i64> = ascending.iter().rev().copied().collect();
        let big_endian = if ord == ascending {
            true
        } else if ord == descending {
            false
        } else {
            return Err(s.fail(format!(
                "unsupported byte order {ord:?}: only big-endian {ascending:?} and \
                 little-endian {descending:?} can be read"
            )));
        };
        Ok(RealFormat { bytes, big_endian })
    }

    /// The descriptor text AMReX writes for this format.
    pub fn descriptor(self) -> String {
        let fmt = if self.bytes == 4 { IEEE32 } else { IEEE64 };
        let mut ord: Vec<usize> = (1..=self.bytes).collect();
        if !self.big_endian {
            ord.reverse();
        }
        let join = |v: Vec<String>| v.join(" ");
        format!(
            "(({}, ({})),({}, ({})))",
            fmt.len(),
            join(fmt.iter().map(|v| v.to_string()).collect()),
            ord.len(),
            join(ord.iter().map(|v| v.to_string()).collect()),
        )
    }

    /// Decode raw bytes (a whole number of reals) into values of this precision.
    pub fn decode(self, raw: &[u8]) -> FieldArray {
        match (self.bytes, self.big_endian) {
            (4, true) => FieldArray::F32(values(raw, f32::from_be_bytes)),
            (4, false) => FieldArray::F32(values(raw, f32::from_le_bytes)),
            (_, true) => FieldArray::F64(values(raw, f64::from_be_bytes)),
            (_, false) => FieldArray::F64(values(raw, f64::from_le_bytes)),
        }
    }
}

/// `raw` cut into `N`-byte reals, each converted by `from`.
fn values<const N: usize, T>(raw: &[u8], from: fn([u8; N]) -> T) -> Vec<T> {
    raw.chunks_exact(N)
        .map(|c| from(c.try_into().expect("chunks_exact gives N bytes")))
        .collect()
}

/// One descriptor list `(n, (a b c ...))`: its stated count and its values.
fn list(s: &mut Scanner, what: &str) -> Scan<(i64, Vec<i64>)> {
    s.expect(b'(', what)?;
    let count = s.int(what)?;
    s.expect(b',', what)?;
    s.expect(b'(', what)?;
    let mut values = Vec::new();
    while !s.eat(b')') {
        if values.len() == MAX_LIST {
            return Err(s.fail(format!("{what} has more than {MAX_LIST} entries")));
        }
        values.push(s.int(what)?);
    }
    s.expect(b')', what)?;
    Ok((count, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Scan<RealFormat> {
        RealFormat::parse(&mut Scanner::new(text).unwrap())
    }

    #[test]
    fn reads_amrex_and_byte_count_spellings() {
        let le64 = parse("((8, (64 11 52 0 1 12 0 1023)),(8, (8 7 6 5 4 3 2 1)))").unwrap();
        assert_eq!(le64, RealFormat::F64_LE);
        let be32 = parse("((8, (32 8 23 0 1 9 0 127)),(4, (1 2 3 4)))").unwrap();
        assert_eq!(
            be32,
            RealFormat {
                bytes: 4,
                big_endian: true
            }
        );
        let be32_bytes = parse("((4, (32 8 23 0 1 9 0 127)),(4, (1 2 3 4   )))").unwrap();
        assert_eq!(be32, be32_bytes);
    }

    #[test]
    fn round_trips_its_descriptor() {
        for f in [RealFormat::F32_LE, RealFormat::F64_LE] {
            assert_eq!(parse(&f.descriptor()).unwrap(), f);
        }
        assert_eq!(
            RealFormat::F64_LE.descriptor(),
            "((8, (64 11 52 0 1 12 0 1023)),(8, (8 7 6 5 4 3 2 1)))"
        );
    }

    #[test]
    fn refuses_other_formats_by_name() {
        let two = parse("((2, (32 8 23 0 1 9 0 127)),(4, (1 2 3 4)))").unwrap_err();
        assert!(two.what.contains("2 bytes per real"), "{}", two.what);
        let half = parse("((8, (16 5 10 0 1 6 0 15)),(2, (1 2)))").unwrap_err();
        assert!(
            half.what.contains("unsupported real format"),
            "{}",
            half.what
        );
        let vax = parse("((8, (32 8 23 0 1 9 0 127)),(4, (2 1 4 3)))").unwrap_err();
        assert!(vax.what.contains("byte order"), "{}", vax.what);
        let short = parse("((8, (32 8 23 0 1 9 0 127)),(8, (4 3 2 1)))").unwrap_err();
        assert!(short.what.contains("byte order list"), "{}", short.what);
        let long = format!("((8, ({})),(4, (1 2 3 4)))", "1 ".repeat(40));
        assert!(parse(&long).unwrap_err().what.contains("more than"));
    }

    #[test]
    fn decodes_both_orders() {
        let be = RealFormat {
            bytes: 4,
            big_endian: true,
        };
        assert_eq!(be.decode(&1.5f32.to_be_bytes()), FieldArray::F32(vec![1.5]));
        assert_eq!(
            RealFormat::F64_LE.decode(&(-2.25f64).to_le_bytes()),
            FieldArray::F64(vec![-2.25])
        );
    }
}
