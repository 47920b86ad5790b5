//! One FAB (Fortran array box) on disk: the text line
//! `FAB ((8, (...)),(8, (...)))((lo) (hi) (type)) ncomp` that starts it, and the
//! arithmetic of where its values lie after that line — `ncomp` blocks of
//! `cells × bytes` each, component-major, x fastest.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use super::real_format::RealFormat;
use super::scan::{Fail, Scan, Scanner};
use crate::{Error, IBox, Result};

/// The FAB header line is short; more than this without a newline is not a FAB.
pub(super) const MAX_FAB_HEADER: usize = 4096;
/// The most components a FAB may hold (the plotfile's field count).
pub(super) const MAX_COMPONENTS: i64 = 4096;

/// What a FAB header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct FabHeader {
    /// How its reals are stored.
    pub format: RealFormat,
    /// The cells it holds (ghost cells included).
    pub bx: IBox,
    /// How many components follow.
    pub ncomp: usize,
}

impl FabHeader {
    /// Parse the header line (without its newline).
    pub fn parse(line: &str) -> Scan<FabHeader> {
        let mut s = Scanner::new(line)?;
        let magic = s.token("the FAB header's leading \"FAB\"")?;
        if magic != "FAB" {
            return Err(s.fail(format!(
                "expected a FAB header starting with \"FAB\", found {}",
                super::scan::quote(magic)
            )));
        }
        let format = RealFormat::parse(&mut s)?;
        let bx = s.ibox("the FAB's box")?;
        let ncomp = s.int_in("the FAB's component count", 0..=MAX_COMPONENTS)? as usize;
        if !s.at_end() {
            return Err(s.fail("unexpected text after the FAB's component count"));
        }
        Ok(FabHeader { format, bx, ncomp })
    }

    /// The header line AMReX would write, newline included.
    pub fn to_line(self) -> String {
        format!(
            "FAB {}{} {}\n",
            self.format.descriptor(),
            super::scan::format_box(&self.bx),
            self.ncomp
        )
    }
}

/// Where a FAB's header ends and its data start, found by reading from `offset`.
pub(super) fn read_header(
    file: &mut File,
    path: &Path,
    offset: u64,
    len: u64,
) -> Result<(FabHeader, u64)> {
    if offset >= len {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            offset,
            needed: 1,
            len,
        });
    }
    file.seek(SeekFrom::Start(offset))
        .map_err(|e| Error::io(path, e))?;
    let mut buf = Vec::with_capacity(MAX_FAB_HEADER);
    file.take(MAX_FAB_HEADER as u64)
        .read_to_end(&mut buf)
        .map_err(|e| Error::io(path, e))?;
    let Some(end) = buf.iter().position(|&b| b == b'\n') else {
        // The file ended inside the header line: that is a truncation, not a bad format.
        if buf.len() < MAX_FAB_HEADER {
            return Err(Error::Truncated {
                path: path.to_path_buf(),
                offset,
                needed: buf.len() as u64 + 1,
                len,
            });
        }
        return Err(Error::format(
            path,
            format!(
                "no FAB header at offset {offset}: no end of line in its first {MAX_FAB_HEADER} bytes"
            ),
        ));
    };
    let header = parse_bytes(&buf[..end])
        .map_err(|f| Error::format(path, format!("FAB header at offset {offset}: {}", f.what)))?;
    Ok((header, offset + end as u64 + 1))
}

/// Parse a header line given as bytes (it must be ASCII text).
pub(super) fn parse_bytes(line: &[u8]) -> Scan<FabHeader> {
    let text = std::str::from_utf8(line).map_err(|_| Fail {
        line: 1,
        what: "the FAB header is not text".into(),
    })?;
    FabHeader::parse(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_fixture_headers() {
        let h = FabHeader::parse(
            "FAB ((8, (64 11 52 0 1 12 0 1023)),(8, (8 7 6 5 4 3 2 1)))((0,0,0) (15,15,15) (0,0,0)) 2",
        )
        .unwrap();
        assert_eq!(h.format, RealFormat::F64_LE);
        assert_eq!(h.bx, IBox::new([0; 3], [16; 3]));
        assert_eq!(h.ncomp, 2);
        let line = h.to_line();
        assert_eq!(FabHeader::parse(line.trim_end()).unwrap(), h);
    }

    #[test]
    fn refuses_what_is_not_a_fab() {
        assert!(
            FabHeader::parse("FOO ((8")
                .unwrap_err()
                .what
                .contains("FAB")
        );
        let trailing = FabHeader::parse(
            "FAB ((8, (32 8 23 0 1 9 0 127)),(4, (4 3 2 1)))((0,0,0) (1,1,1) (0,0,0)) 1 9",
        );
        assert!(trailing.unwrap_err().what.contains("unexpected"));
        assert!(parse_bytes(&[0xff, 0xfe]).is_err());
    }

    #[test]
    fn finds_the_data_after_the_header() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("Cell_D_00000");
        let h = FabHeader {
            format: RealFormat::F32_LE,
            bx: IBox::new([0; 3], [1; 3]),
            ncomp: 1,
        };
        let mut bytes = b"junk".to_vec();
        bytes.extend_from_slice(h.to_line().as_bytes());
        bytes.extend_from_slice(&7.0f32.to_le_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let mut f = File::open(&path).unwrap();
        let (got, start) = read_header(&mut f, &path, 4, bytes.len() as u64).unwrap();
        assert_eq!(got, h);
        assert_eq!(start, bytes.len() as u64 - 4);
        let past = read_header(&mut f, &path, 999, bytes.len() as u64);
        assert!(matches!(past, Err(Error::Truncated { offset: 999, .. })));
    }
}
