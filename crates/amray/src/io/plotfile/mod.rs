//! AMReX/BoxLib plotfiles: reader and writer.
//!
//! A plotfile is a directory: a text `Header` (`HyperCLaw-V1.1`: field names, time,
//! geometry, refinement ratios, per-level domains, cell sizes and grid bounds), and per
//! level a VisMF MultiFab — a text `Level_N/Cell_H` listing each patch's box and where
//! its FAB lies, and binary `Level_N/Cell_D_NNNNN` files holding the FABs.
//!
//! [`read`] parses only the text headers; field values stay on disk until a patch's
//! field is asked for, and then only that component's bytes are read. Supported:
//! - 3-D, cell-centred, Cartesian plotfiles (`HyperCLaw-V1.1`, `NavierStokes-V1.1`);
//! - VisMF versions 1 (a header line before every FAB) and 2–4 (`NoFabHeader*`: raw
//!   values in the real format named at the end of `Cell_H`);
//! - IEEE binary32 and binary64 reals, big- or little-endian, as each FAB's own real
//!   descriptor says (mixed within one plotfile is fine); f64 data stay f64;
//! - several FABs per data file and several data files per level;
//! - ghost cells (`nghost > 0`), which are read and cut away.
//!
//! Everything else is refused with a typed [`Error`](crate::Error) naming the file (and,
//! for text, the line): `Parse` for malformed text, `Inconsistent` where two files
//! disagree (box counts, FAB boxes, grid bounds), `Format` for unsupported content
//! (other real formats, versions, coordinate systems), `NotRegularFile` for a FIFO or
//! device where a file belongs (refused unopened), `Truncated` for data files too
//! short for their FABs, `BoxTooLarge` before any allocation for a huge box. Every
//! count read from a file is bounded before it sizes anything.
//!
//! [`write()`] writes VisMF version 1 with little-endian FABs, one per patch.

mod cell_header;
mod fab;
mod header;
mod reader;
mod real_format;
mod scan;
mod source;
mod writer;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::io::{Dataset, Format, Reader, file};

pub use reader::read;
// Shared with the other readers: raw-real decoding is the same whatever the format.
pub(in crate::io) use real_format::RealFormat;
pub use writer::{Precision, write};

/// The plotfile [`Reader`]: a directory with a `Header` in it.
pub struct PlotfileReader;

impl Reader for PlotfileReader {
    fn name(&self) -> &'static str {
        "AMReX plotfile"
    }

    fn expects(&self) -> &'static str {
        "a directory with a Header file"
    }

    fn detect(&self, path: &Path) -> Option<PathBuf> {
        (path.is_dir() && file::is_entry(&path.join("Header"))).then(|| path.to_path_buf())
    }

    fn open(&self, path: &Path) -> Result<Dataset> {
        Ok(Dataset::new(Format::Plotfile, read(path)?))
    }
}

/// Entry points for fuzzing the text parsers. Not part of the API.
#[doc(hidden)]
pub mod fuzz {
    /// Parse and check `text` as a top-level `Header`; `Err` holds the message.
    pub fn header(text: &str) -> Result<(), String> {
        let h = super::header::PlotHeader::parse(text).map_err(|f| f.what)?;
        h.check()
    }

    /// Parse `text` as a `Cell_H`; `Err` holds the message.
    pub fn cell_header(text: &str) -> Result<(), String> {
        super::cell_header::CellHeader::parse(text)
            .map(|_| ())
            .map_err(|f| f.what)
    }

    /// Parse `bytes` as a FAB: its header line, then decode the values that follow
    /// (as many as fit, at most a few thousand).
    pub fn fab(bytes: &[u8]) -> Result<usize, String> {
        let end = bytes
            .iter()
            .take(super::fab::MAX_FAB_HEADER)
            .position(|&b| b == b'\n')
            .ok_or("no end of line")?;
        let h = super::fab::parse_bytes(&bytes[..end]).map_err(|f| f.what)?;
        let data = &bytes[end + 1..];
        let n = (data.len() / h.format.bytes).min(4096);
        Ok(h.format.decode(&data[..n * h.format.bytes]).len())
    }
}
