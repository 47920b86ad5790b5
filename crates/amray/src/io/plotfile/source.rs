//! The plotfile's lazy [`FieldSource`]: it knows where every patch's FAB lies and reads
//! one component of one patch on demand — open the file, check the FAB header against
//! `Cell_H`, check that the file holds the whole FAB, then seek to the component and
//! read only its bytes. Ghost cells, when stored, are cut away here.

use std::io::{Read, Seek, SeekFrom};
use std::path::PathBuf;

use super::cell_header::Layout;
use super::fab;
use super::scan::format_box;
use crate::io::ghost::cut;
use crate::{Error, FieldArray, FieldSource, IBox, Result};

/// Where one patch's FAB is and what it must look like.
#[derive(Clone, Debug)]
pub(super) struct FabLoc {
    /// The data file.
    pub file: PathBuf,
    /// Byte offset of the FAB (its header, for VisMF version 1) in the file.
    pub offset: u64,
    /// The patch's valid box.
    pub valid: IBox,
    /// The box stored on disk: `valid` grown by the ghost cells.
    pub stored: IBox,
    /// Components stored.
    pub ncomp: usize,
    /// FAB headers or raw values.
    pub layout: Layout,
    /// The `Cell_H` that described it, for messages.
    pub cell_h: PathBuf,
}

/// Field data of a plotfile, read on demand.
#[derive(Debug)]
pub(super) struct PlotfileSource {
    /// The plotfile directory, for messages.
    pub dir: PathBuf,
    /// Per level, per patch.
    pub fabs: Vec<Vec<FabLoc>>,
}

impl FieldSource for PlotfileSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let loc = self
            .fabs
            .get(level)
            .and_then(|l| l.get(patch))
            .ok_or_else(|| {
                Error::format(&self.dir, format!("no patch {patch} on level {level}"))
            })?;
        loc.read(field)
    }
}

impl FabLoc {
    /// Read component `field`, ghost cells removed.
    pub fn read(&self, field: usize) -> Result<FieldArray> {
        let path = &self.file;
        if field >= self.ncomp {
            return Err(Error::format(
                path,
                format!("no component {field}: the FAB has {}", self.ncomp),
            ));
        }
        let mut file = crate::io::file::open(path)?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let (format, data_start) = match self.layout {
            Layout::Raw(format) => (format, self.offset),
            Layout::FabHeaders => {
                let (h, start) = fab::read_header(&mut file, path, self.offset, len)?;
                self.check_header(&h)?;
                (h.format, start)
            }
        };
        // `stored` was bounded when the plotfile was opened, so none of this overflows
        // and the allocation below is of a checked size.
        let cells = self.stored.num_cells().unwrap_or(0);
        let comp_bytes = cells * format.bytes as u64;
        let needed = comp_bytes * self.ncomp as u64;
        if data_start.checked_add(needed).is_none_or(|end| end > len) {
            return Err(Error::Truncated {
                path: path.clone(),
                offset: data_start,
                needed,
                len,
            });
        }
        file.seek(SeekFrom::Start(data_start + comp_bytes * field as u64))
            .map_err(|e| Error::io(path, e))?;
        let mut raw = vec![0u8; comp_bytes as usize];
        file.read_exact(&mut raw).map_err(|e| Error::io(path, e))?;
        if self.stored != self.valid {
            // `stored` is `valid` grown by the ghost cells, and `raw` is all of it.
            raw = cut(&raw, &self.stored, &self.valid, format.bytes)
                .ok_or_else(|| Error::format(path, "the stored box does not hold the valid box"))?;
        }
        Ok(format.decode(&raw))
    }

    fn check_header(&self, h: &fab::FabHeader) -> Result<()> {
        let mismatch = |what: String| Error::Inconsistent {
            path: self.file.clone(),
            other: self.cell_h.clone(),
            what,
        };
        if h.bx != self.stored {
            let ghosts = if self.stored == self.valid {
                String::new()
            } else {
                " (its box grown by the ghost cells)".to_string()
            };
            return Err(mismatch(format!(
                "the FAB at offset {} has box {}, but Cell_H gives {}{ghosts}",
                self.offset,
                format_box(&h.bx),
                format_box(&self.stored),
            )));
        }
        if h.ncomp != self.ncomp {
            return Err(mismatch(format!(
                "the FAB at offset {} has {} components, but Cell_H gives {}",
                self.offset, h.ncomp, self.ncomp
            )));
        }
        Ok(())
    }
}
