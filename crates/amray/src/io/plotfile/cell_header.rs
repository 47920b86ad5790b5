//! A level's VisMF header `Level_N/Cell_H`: version, component and ghost counts, the
//! box of every patch, and for each patch the data file and byte offset of its FAB,
//! then per-patch min/max blocks (which this reader checks for form and then ignores;
//! values are always read from the data).
//!
//! VisMF versions 1 (`Version_v1`: every FAB starts with its own header line) and
//! 2–4 (`NoFabHeader_v1`, `NoFabHeaderMinMax_v1`, `NoFabHeaderFAMinMax_v1`: raw values
//! whose real format is given once, at the end of `Cell_H`) are supported.

use super::fab::MAX_COMPONENTS;
use super::header::{MAX_GRIDS, check_relative};
use super::real_format::RealFormat;
use super::scan::{Scan, Scanner, quote};
use crate::IBox;

/// Most ghost cells accepted per side.
pub(super) const MAX_GHOST: i64 = 32;

/// How the FABs of a level are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Layout {
    /// Version 1: each FAB has its own header line, with its own real format.
    FabHeaders,
    /// Versions 2–4: raw values in the one format that `Cell_H` names.
    Raw(RealFormat),
}

/// One `FabOnDisk:` entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct FabOnDisk {
    /// The data file, relative to the `Cell_H`'s directory.
    pub file: String,
    /// Byte offset of the FAB in that file.
    pub offset: u64,
}

/// Everything a `Cell_H` says that the reader uses.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct CellHeader {
    /// Number of components (fields).
    pub ncomp: usize,
    /// Ghost cells stored around each box, per axis.
    pub nghost: [i64; 3],
    /// Each patch's valid box.
    pub boxes: Vec<IBox>,
    /// Line of the box array's `(n 0` line, for messages.
    pub boxes_line: usize,
    /// Where each patch's FAB is.
    pub fabs: Vec<FabOnDisk>,
    /// How the FABs are stored.
    pub layout: Layout,
}

impl CellHeader {
    /// Parse the text of a `Cell_H` file.
    pub fn parse(text: &str) -> Scan<CellHeader> {
        let mut s = Scanner::new(text)?;
        let version = s.int("the VisMF version")?;
        if !(1..=4).contains(&version) {
            return Err(s.fail(format!(
                "unsupported VisMF version {version}: this reader knows versions 1 to 4"
            )));
        }
        s.int_in("the VisMF write mode", 0..=1)?;
        let ncomp = s.int_in("the number of components", 0..=MAX_COMPONENTS)? as usize;
        let nghost = s.int_or_vect_in("the ghost cell count", 0..=MAX_GHOST)?;
        s.expect(b'(', "the box array")?;
        let boxes_line = s.line();
        let nboxes = s.int_in("the number of boxes", 0..=MAX_GRIDS)?;
        s.int("the box array's second number")?;
        let mut boxes = Vec::new();
        for _ in 0..nboxes {
            boxes.push(s.ibox("a patch box")?);
        }
        s.expect(b')', "the box array (more boxes than its count?)")?;
        let nfabs = s.int_in("the number of FabOnDisk entries", 0..=MAX_GRIDS)?;
        if nfabs != nboxes {
            return Err(s.fail(format!(
                "{nfabs} FabOnDisk entries for {nboxes} boxes: there must be one per box"
            )));
        }
        let mut fabs = Vec::new();
        for _ in 0..nfabs {
            fabs.push(fab_on_disk(&mut s)?);
        }
        if version == 1 || version == 3 {
            min_max_block(&mut s, nboxes, ncomp, "min")?;
            min_max_block(&mut s, nboxes, ncomp, "max")?;
        }
        if version == 4 {
            for what in ["min", "max"] {
                for _ in 0..ncomp {
                    s.float(&format!("a component {what}"))?;
                    s.expect(b',', "the component min/max list")?;
                }
            }
        }
        let layout = if version == 1 {
            Layout::FabHeaders
        } else {
            Layout::Raw(RealFormat::parse(&mut s)?)
        };
        Ok(CellHeader {
            ncomp,
            nghost,
            boxes,
            boxes_line,
            fabs,
            layout,
        })
    }
}

fn fab_on_disk(s: &mut Scanner) -> Scan<FabOnDisk> {
    let tag = s.token("\"FabOnDisk:\"")?;
    if tag != "FabOnDisk:" {
        return Err(s.fail(format!("expected \"FabOnDisk:\", found {}", quote(tag))));
    }
    let file = s.token("a FAB data file name")?;
    check_relative(file).map_err(|w| s.fail(w))?;
    if file.contains('/') {
        return Err(s.fail(format!(
            "FAB data file {} must be a plain file name in the level directory",
            quote(file)
        )));
    }
    let offset = s.int_in("a FAB offset", 0..=i64::MAX)? as u64;
    Ok(FabOnDisk {
        file: file.to_string(),
        offset,
    })
}

/// A per-FAB min or max block: `n,m` then `n` lines of `m` values each ending in `,`.
fn min_max_block(s: &mut Scanner, nboxes: i64, ncomp: usize, what: &'static str) -> Scan<()> {
    let n = s.int(&format!("the {what} block's FAB count"))?;
    s.expect(b',', &format!("the {what} block's size"))?;
    let m = s.int(&format!("the {what} block's component count"))?;
    if n != nboxes || m != ncomp as i64 {
        return Err(s.fail(format!(
            "the {what} block is {n}x{m}, but there are {nboxes} boxes of {ncomp} components"
        )));
    }
    // Static names: this loop runs for every value of a possibly huge block.
    let (value, block) = if what == "min" {
        ("a min value", "the min block")
    } else {
        ("a max value", "the max block")
    };
    for _ in 0..n {
        for _ in 0..m {
            s.float(value)?;
            s.expect(b',', block)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::scan::Fail;
    use super::*;

    const LEVEL1: &str =
        include_str!("../../../tests/data/three_level_mixed_f32_be/Level_1/Cell_H");

    #[test]
    fn parses_a_fixture() {
        let c = CellHeader::parse(LEVEL1).unwrap();
        assert_eq!(c.ncomp, 2);
        assert_eq!(c.nghost, [0; 3]);
        assert_eq!(c.boxes_line, 5);
        assert_eq!(
            c.boxes,
            [
                IBox::new([2; 3], [10; 3]),
                IBox::new([10, 12, 16], [14, 20, 28])
            ]
        );
        assert_eq!(c.fabs[1].file, "Cell_D_00001");
        assert_eq!(c.fabs[1].offset, 0);
        assert_eq!(c.layout, Layout::FabHeaders);
    }

    #[test]
    fn reads_no_fab_header_versions() {
        let rd = RealFormat::F64_LE.descriptor();
        let v2 = format!(
            "2\n1\n1\n(1,1,1)\n(1 0\n((0,0,0) (1,1,1) (0,0,0))\n)\n1\nFabOnDisk: Cell_D_00000 0\n\n{rd}\n"
        );
        let c = CellHeader::parse(&v2).unwrap();
        assert_eq!(c.layout, Layout::Raw(RealFormat::F64_LE));
        assert_eq!(c.nghost, [1; 3]);
        let v4 = v2
            .replacen("2\n", "4\n", 1)
            .replace("\n\n(", "\n1.0,\n2.0,\n(");
        assert_eq!(CellHeader::parse(&v4).unwrap().layout, c.layout);
    }

    /// The failure of parsing the fixture with `from` replaced by `to`.
    fn fails(from: &str, to: &str) -> Fail {
        assert!(LEVEL1.contains(from), "{from:?}");
        CellHeader::parse(&LEVEL1.replacen(from, to, 1)).unwrap_err()
    }

    #[test]
    fn refuses_inconsistent_counts_and_paths() {
        assert!(fails("(2 0", "(3 0").what.contains("patch box"));
        assert!(fails(")\n2\n", ")\n1\n").what.contains("one per box"));
        assert!(
            fails("Cell_D_00001", "../Cell_D_00001")
                .what
                .contains("inside")
        );
        assert!(fails("2,2\n", "2,3\n").what.contains("min block"));
        assert_eq!(fails("1\n", "9\n").line, 1);
    }
}
