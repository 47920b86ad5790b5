//! The `.cpuNNNN` files: HDF5, one group `/Grid%08d` per grid, one dataset per field,
//! shaped `(nz, ny, nx)` in C order — which is amray's x-fastest order already, so no
//! transposition is needed. Read with the pure-Rust `hdf5-reader`.
//!
//! Checks, in order, each with its own typed error: the file exists (`Io`), is not
//! shorter than its superblock says (`Truncated`), decodes (`Format`), holds the
//! grid's group and dataset (`Format`, listing what is there), has the shape the
//! hierarchy gives — active cells, or the whole `GridDimension` when ghost zones were
//! written, which are then cut away (`Inconsistent`) — and holds IEEE floats
//! (`Format`). Only then is a buffer allocated, of the size the hierarchy gave, which
//! was bounded when the hierarchy was read.

use std::path::{Path, PathBuf};

use hdf5_reader::{Datatype, Hdf5File, OpenOptions};

use crate::io::plotfile::{RealFormat, cut};
use crate::{Error, FieldArray, IBox, Result};

/// Largest dataset read in one call (2^31 doubles), refused before any allocation.
const MAX_READ_BYTES: usize = 1 << 34;

/// Open the HDF5 file at `path` and check that it is whole.
pub(super) fn open(path: &Path) -> Result<Hdf5File> {
    let len = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    // Data are read once per field; a chunk cache would only hold memory.
    let options = OpenOptions::default()
        .with_chunk_cache_bytes(0)
        .with_max_read_bytes(MAX_READ_BYTES);
    let file = Hdf5File::open_with_options(path, options)
        .map_err(|e| decode_error(path, "the superblock", e))?;
    let sb = file.superblock();
    let needed = sb.base_address.saturating_add(sb.eof_address);
    if len < needed {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            offset: 0,
            needed,
            len,
        });
    }
    Ok(file)
}

/// Our error for a failure of the HDF5 decoder on `object` of the file at `path`.
fn decode_error(path: &Path, object: &str, e: hdf5_reader::error::Error) -> Error {
    use hdf5_reader::error::Error as H;
    let mut e = e;
    while let H::Context { source, .. } = e {
        e = *source;
    }
    match e {
        H::UnexpectedEof {
            offset,
            needed,
            available,
        } => Error::Truncated {
            path: path.to_path_buf(),
            offset,
            needed,
            len: available,
        },
        H::Io(source) => Error::io(path, source),
        other => Error::format(
            path,
            format!("{object}: cannot decode the HDF5 data: {other}"),
        ),
    }
}

/// Where one grid's datasets are and what they must look like.
#[derive(Clone, Debug)]
pub(super) struct GridData {
    /// The `.cpuNNNN` file.
    pub file: PathBuf,
    /// The group, `Grid%08d`.
    pub group: String,
    /// `GridDimension`: the stored box when ghost zones were written.
    pub dimension: [i64; 3],
    /// Active cells, within `dimension` (0-based `GridStartIndex ..= GridEndIndex`).
    pub active: IBox,
    /// The hierarchy file, for messages about disagreements.
    pub hierarchy: PathBuf,
}

impl GridData {
    /// Read dataset `name` of this grid from `file` (the opened [`GridData::file`]):
    /// active cells only, x fastest, in the stored precision.
    pub fn read(&self, file: &Hdf5File, name: &str) -> Result<FieldArray> {
        let object = format!("/{}/{name}", self.group);
        let path = &self.file;
        let group = file
            .group(&self.group)
            .map_err(|e| self.missing(file, "/", &format!("no group /{}", self.group), e))?;
        let ds = group.dataset(name).map_err(|e| {
            let what = format!("no dataset {object}");
            match group.member_names() {
                Ok((_, names)) => Error::format(
                    path,
                    format!("{what}; the group holds: {}", names.join(", ")),
                ),
                Err(_) => decode_error(path, &object, e),
            }
        })?;
        let shape = ds.shape().to_vec();
        let zyx = |n: [i64; 3]| vec![n[2] as u64, n[1] as u64, n[0] as u64];
        let active = self.active.size();
        // Stored boxes are in the grid's own 0-based index space, that of GridStartIndex.
        let stored = if shape == zyx(active) {
            self.active
        } else if shape == zyx(self.dimension) {
            IBox::new([0; 3], self.dimension)
        } else {
            return Err(Error::Inconsistent {
                path: path.clone(),
                other: self.hierarchy.clone(),
                what: format!(
                    "dataset {object} has shape {shape:?}, but the hierarchy gives the grid \
                     {} x {} x {} active cells (shape {:?} as (z, y, x)), or {:?} with ghost zones",
                    active[0],
                    active[1],
                    active[2],
                    zyx(active),
                    zyx(self.dimension)
                ),
            });
        };
        let format = match ds.dtype() {
            Datatype::FloatingPoint { size, byte_order } if matches!(size, 4 | 8) => RealFormat {
                bytes: *size as usize,
                big_endian: matches!(byte_order, hdf5_reader::ByteOrder::BigEndian),
            },
            other => {
                return Err(Error::format(
                    path,
                    format!(
                        "dataset {object} holds {other:?}: only 32- and 64-bit floats can be read"
                    ),
                ));
            }
        };
        // The shape equals a box the hierarchy gave, bounded when it was read.
        let cells = stored.num_cells().unwrap_or(0) as usize;
        let mut raw = vec![0u8; cells * format.bytes];
        ds.read_raw_bytes_into(&mut raw)
            .map_err(|e| decode_error(path, &object, e))?;
        if stored != self.active {
            raw = cut(&raw, &stored, &self.active, format.bytes);
        }
        Ok(format.decode(&raw))
    }

    /// The error for a missing group: list the groups there are, if the file can say.
    fn missing(
        &self,
        file: &Hdf5File,
        at: &str,
        what: &str,
        e: hdf5_reader::error::Error,
    ) -> Error {
        match file.root_group().and_then(|g| g.member_names()) {
            Ok((groups, _)) => {
                let shown: Vec<&str> = groups.iter().take(8).map(String::as_str).collect();
                let more = if groups.len() > shown.len() {
                    ", ..."
                } else {
                    ""
                };
                Error::format(
                    &self.file,
                    format!("{what}; {at} holds the groups {}{more}", shown.join(", ")),
                )
            }
            Err(_) => decode_error(&self.file, what, e),
        }
    }
}

/// Names of the 3-D datasets in `group` of `file` (the fields the grid holds).
pub(super) fn field_names(file: &Hdf5File, path: &Path, group: &str) -> Result<Vec<String>> {
    let g = file
        .group(group)
        .map_err(|e| decode_error(path, &format!("/{group}"), e))?;
    let datasets = g
        .datasets()
        .map_err(|e| decode_error(path, &format!("/{group}"), e))?;
    Ok(datasets
        .iter()
        .filter(|d| d.ndim() == 3)
        .map(|d| d.name().rsplit('/').next().unwrap_or("").to_string())
        .collect())
}
