//! Opening a plotfile: parse the `Header` and every level's `Cell_H` (text only), check
//! them against each other, and build the [`Hierarchy`] whose [`PlotfileSource`] reads
//! the FAB data later, on demand.

use std::path::Path;
use std::sync::Arc;

use super::cell_header::CellHeader;
use super::header::{LevelHeader, PlotHeader};
use super::scan::format_box;
use super::source::{FabLoc, PlotfileSource};
use crate::hierarchy::MAX_PATCH_SAMPLES;
use crate::io::{file, text::read_text};
use crate::{Centering, Error, Geometry, Hierarchy, HierarchyDesc, IBox, Result};

/// Read the plotfile directory at `dir`; see the [module docs](super).
pub fn read(dir: &Path) -> Result<Hierarchy> {
    let header_path = dir.join("Header");
    let text = read_text(&header_path)?;
    let hdr = PlotHeader::parse(&text).map_err(|f| f.at(&header_path))?;
    hdr.check()
        .map_err(|what| Error::format(&header_path, what))?;
    let origin = dir.display().to_string();
    let mut patches = Vec::with_capacity(hdr.levels.len());
    let mut fabs = Vec::with_capacity(hdr.levels.len());
    for (l, level) in hdr.levels.iter().enumerate() {
        let locs = read_level(dir, &header_path, &hdr, l, level)?;
        patches.push(locs.iter().map(|f| f.valid).collect());
        fabs.push(locs);
    }
    let desc = HierarchyDesc {
        origin,
        geometry: Geometry {
            prob_lo: hdr.prob_lo,
            prob_hi: hdr.prob_hi,
            domain: hdr.domains[0],
        },
        ratios: hdr.ratios.clone(),
        patches,
        fields: hdr.fields.clone(),
        centering: Centering::Cell,
        time: hdr.time,
    };
    let h = Hierarchy::new(
        desc,
        Arc::new(PlotfileSource {
            dir: dir.to_path_buf(),
            fabs,
        }),
    )?;
    check_grid_bounds(&h, &hdr, &header_path, dir)?;
    Ok(h)
}

/// Parse level `l`'s `Cell_H` and locate its FABs.
fn read_level(
    dir: &Path,
    header_path: &Path,
    hdr: &PlotHeader,
    l: usize,
    level: &LevelHeader,
) -> Result<Vec<FabLoc>> {
    let cell_h = dir.join(format!("{}_H", level.cell_path));
    file::required(&cell_h, || {
        format!(
            "the Header (line {}) names {} for level {l}",
            level.line, level.cell_path
        )
    })?;
    let text = read_text(&cell_h)?;
    let c = CellHeader::parse(&text).map_err(|f| f.at(&cell_h))?;
    let mismatch = |what: String| Error::Inconsistent {
        path: cell_h.clone(),
        other: header_path.to_path_buf(),
        what,
    };
    if c.boxes.len() != level.grids.len() {
        return Err(mismatch(format!(
            "line {} lists {} boxes for level {l}, but the Header (line {}) gives it {} grids",
            c.boxes_line,
            c.boxes.len(),
            level.line,
            level.grids.len()
        )));
    }
    if c.ncomp != hdr.fields.len() {
        return Err(mismatch(format!(
            "{} components, but the Header names {} fields",
            c.ncomp,
            hdr.fields.len()
        )));
    }
    let data_dir = cell_h.parent().unwrap_or(dir);
    let mut locs = Vec::with_capacity(c.boxes.len());
    for (p, (bx, fod)) in c.boxes.iter().zip(&c.fabs).enumerate() {
        let stored = grow(bx, c.nghost);
        // Bound both boxes now: every later allocation is sized by them.
        for b in [bx, &stored] {
            if Centering::Cell
                .num_samples(b)
                .is_none_or(|n| n > MAX_PATCH_SAMPLES)
            {
                let [x, y, z] = b.size().map(|v| v as u128);
                return Err(Error::BoxTooLarge {
                    origin: cell_h.display().to_string(),
                    level: l,
                    patch: p,
                    bx: format_box(b),
                    cells: (x * y * z).to_string(),
                    limit: MAX_PATCH_SAMPLES,
                });
            }
        }
        locs.push(FabLoc {
            file: data_dir.join(&fod.file),
            offset: fod.offset,
            valid: *bx,
            stored,
            ncomp: c.ncomp,
            layout: c.layout,
            cell_h: cell_h.clone(),
        });
    }
    Ok(locs)
}

fn grow(b: &IBox, g: [i64; 3]) -> IBox {
    IBox::new(
        [0, 1, 2].map(|a| b.lo[a] - g[a]),
        [0, 1, 2].map(|a| b.hi[a] + g[a]),
    )
}

/// The physical grid bounds in the `Header` must describe the boxes of `Cell_H`.
///
/// Both conventions are accepted for where index 0 sits: at `prob_lo` (AMReX's
/// `RealBox(box, dx, prob_lo)`) or at the domain's low corner (amray's geometry);
/// they differ only for a domain that does not start at index 0.
fn check_grid_bounds(h: &Hierarchy, hdr: &PlotHeader, header: &Path, dir: &Path) -> Result<()> {
    for (l, (lev, lh)) in h.levels().iter().zip(&hdr.levels).enumerate() {
        let dx = lev.dx();
        for (p, (patch, g)) in lev.patches().iter().zip(&lh.grids).enumerate() {
            let fits = |base: [i64; 3]| {
                (0..3).all(|a| {
                    let lo = hdr.prob_lo[a] + (patch.bx.lo[a] - base[a]) as f64 * dx[a];
                    let hi = hdr.prob_lo[a] + (patch.bx.hi[a] - base[a]) as f64 * dx[a];
                    // A hundredth of a cell absorbs printing precision, nothing more.
                    let tol = 0.01 * dx[a];
                    (g[a][0] - lo).abs() <= tol && (g[a][1] - hi).abs() <= tol
                })
            };
            if !fits([0; 3]) && !fits(lev.domain().lo) {
                let phys: Vec<String> = g.iter().map(|r| format!("[{}, {}]", r[0], r[1])).collect();
                return Err(Error::Inconsistent {
                    path: header.to_path_buf(),
                    other: dir.join(format!("{}_H", lh.cell_path)),
                    what: format!(
                        "level {l} grid {p} spans {} in the Header, which is not box {} of Cell_H",
                        phys.join(" x "),
                        format_box(&patch.bx)
                    ),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FieldArray;
    use crate::io::plotfile::real_format::RealFormat;

    const HEADER: &str = "HyperCLaw-V1.1\n1\nrho\n3\n0\n0\n0 0 0\n1 1 1\n\n\
        ((0,0,0) (1,1,1) (0,0,0))\n0\n0.5 0.5 0.5\n0\n0\n0 1 0\n0\n0 1\n0 1\n0 1\nLevel_0/Cell\n";

    /// A 2³ single-patch plotfile stored with one ghost cell around it (4³ values,
    /// value = stored index), at byte `offset` of its data file.
    fn ghost_plotfile(dir: &Path, cell_h: &str, fab_header: bool, offset: usize) {
        std::fs::create_dir_all(dir.join("Level_0")).unwrap();
        std::fs::write(dir.join("Header"), HEADER).unwrap();
        std::fs::write(dir.join("Level_0/Cell_H"), cell_h).unwrap();
        let mut data = vec![b'#'; offset];
        if fab_header {
            let h = super::super::fab::FabHeader {
                format: RealFormat::F64_LE,
                bx: IBox::new([-1; 3], [3; 3]),
                ncomp: 1,
            };
            data.extend_from_slice(h.to_line().as_bytes());
        }
        data.extend((0..64).flat_map(|v| f64::from(v).to_le_bytes()));
        std::fs::write(dir.join("Level_0/Cell_D_00000"), data).unwrap();
    }

    fn interior() -> FieldArray {
        let mut v = Vec::new();
        for k in 1..3 {
            for j in 1..3 {
                for i in 1..3 {
                    v.push(f64::from(i + 4 * (j + 4 * k)));
                }
            }
        }
        FieldArray::F64(v)
    }

    #[test]
    fn ghost_cells_are_cut_away() {
        let dir = tempfile::tempdir().unwrap();
        let cell_h = "1\n0\n1\n(1,1,1)\n(1 0\n((0,0,0) (1,1,1) (0,0,0))\n)\n1\n\
            FabOnDisk: Cell_D_00000 5\n\n1,1\n0,\n\n1,1\n63,\n";
        ghost_plotfile(dir.path(), cell_h, true, 5);
        let h = read(dir.path()).unwrap();
        assert_eq!(h.read_field_native(0, 0, 0).unwrap(), interior());
    }

    #[test]
    fn no_fab_header_versions_read_raw_values() {
        let dir = tempfile::tempdir().unwrap();
        let cell_h = format!(
            "2\n0\n1\n1\n(1 0\n((0,0,0) (1,1,1) (0,0,0))\n)\n1\n\
             FabOnDisk: Cell_D_00000 16\n\n{}\n",
            RealFormat::F64_LE.descriptor()
        );
        ghost_plotfile(dir.path(), &cell_h, false, 16);
        let h = read(dir.path()).unwrap();
        assert_eq!(h.read_field_native(0, 0, 0).unwrap(), interior());
    }

    #[test]
    fn a_fab_box_without_its_ghosts_is_inconsistent() {
        let dir = tempfile::tempdir().unwrap();
        let cell_h = "1\n0\n1\n0\n(1 0\n((0,0,0) (1,1,1) (0,0,0))\n)\n1\n\
            FabOnDisk: Cell_D_00000 0\n\n1,1\n0,\n\n1,1\n63,\n";
        ghost_plotfile(dir.path(), cell_h, true, 0);
        let e = read(dir.path()).unwrap().validate_data().unwrap_err();
        assert!(matches!(e, Error::Inconsistent { .. }), "{e}");
    }
}
