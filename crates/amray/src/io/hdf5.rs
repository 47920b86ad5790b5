//! HDF5 files read with the pure-Rust `hdf5-reader`, as every HDF5-based reader needs
//! them (Enzo's packed `.cpuNNNN` files, Chombo and FLASH outputs):
//! opened only when regular and whole, decoder failures turned into typed errors naming
//! the file and the object, groups and datasets looked up with a listing of what is
//! there when they are missing, and one box of IEEE floats read into a [`FieldArray`]
//! with its ghost zones cut away, or a hyperslab of a larger dataset (a Chombo box's
//! run of `data:datatype=0`, a FLASH block of `(nblocks, nz, ny, nx)`). The small
//! values beside the fields (attributes, tables, compound records) are in [`values`].
//!
//! Checks, each with its own typed error: the file is a regular file (`Io`,
//! `NotRegularFile`), is not shorter than its superblock says (`Truncated`), decodes
//! (`Format`), holds the group and dataset asked for (`Format`, listing what is there)
//! and holds 32- or 64-bit floats (`Format`). The reader allocates only a buffer of the
//! size of the stored box its caller gives, which the caller has bounded and checked
//! against the dataset's shape.

use std::path::Path;

mod values;

use hdf5_reader::group::Group;
use hdf5_reader::{Datatype, Hdf5File, OpenOptions, SliceInfo, SliceInfoElem};

use crate::io::ghost::cut;
use crate::io::plotfile::RealFormat;
use crate::{Error, FieldArray, IBox, Result};

pub(in crate::io) use values::{
    attr_int, attr_number, attr_record, attr_string, attribute, attributes, check_shape, integers,
    named_numbers, numbers, records,
};

/// Largest dataset read in one call (2^31 doubles), refused before any allocation.
const MAX_READ_BYTES: usize = 1 << 34;
/// Groups listed in a message about a missing group.
const LISTED: usize = 8;

/// Open the HDF5 file at `path` and check that it is whole.
pub(in crate::io) fn open(path: &Path) -> Result<Hdf5File> {
    let len = crate::io::file::regular(path)?.len();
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
pub(in crate::io) fn decode_error(
    path: &Path,
    object: &str,
    e: hdf5_reader::error::Error,
) -> Error {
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
        H::Io(cause) => Error::io(path, cause),
        other => Error::format(
            path,
            format!("{object}: cannot decode the HDF5 data: {other}"),
        ),
    }
}

/// The group `/name` of `file` (at `path`); missing, the error lists the root's groups.
pub(in crate::io) fn group(file: &Hdf5File, path: &Path, name: &str) -> Result<Group> {
    file.group(name)
        .map_err(|e| match file.root_group().and_then(|g| g.member_names()) {
            Ok((groups, _)) => {
                let shown: Vec<&str> = groups.iter().take(LISTED).map(String::as_str).collect();
                let more = if groups.len() > shown.len() {
                    ", ..."
                } else {
                    ""
                };
                Error::format(
                    path,
                    format!(
                        "no group /{name}; / holds the groups {}{more}",
                        shown.join(", ")
                    ),
                )
            }
            Err(_) => decode_error(path, &format!("/{name}"), e),
        })
}

/// Dataset `name` of `group` (at `/{group_name}` of the file at `path`, `""` for the
/// root); missing, the error lists the group's datasets.
pub(in crate::io) fn dataset(
    group: &Group,
    path: &Path,
    group_name: &str,
    name: &str,
) -> Result<hdf5_reader::Dataset> {
    group.dataset(name).map_err(|e| {
        let object = if group_name.is_empty() {
            format!("/{name}")
        } else {
            format!("/{group_name}/{name}")
        };
        match group.member_names() {
            Ok((_, names)) => Error::format(
                path,
                format!("no dataset {object}; the group holds: {}", names.join(", ")),
            ),
            Err(_) => decode_error(path, &object, e),
        }
    })
}

/// Names of the 3-D datasets in group `/name` of `file` (the fields a patch holds).
pub(in crate::io) fn datasets_3d(file: &Hdf5File, path: &Path, name: &str) -> Result<Vec<String>> {
    let object = format!("/{name}");
    let datasets = group(file, path, name)?
        .datasets()
        .map_err(|e| decode_error(path, &object, e))?;
    Ok(datasets
        .iter()
        .filter(|d| d.ndim() == 3)
        .map(|d| d.name().rsplit('/').next().unwrap_or("").to_string())
        .collect())
}

/// Read dataset `ds` (`object` of the file at `path`), which holds the cells of
/// `stored` x fastest, keeping the cells of `valid`, in the stored precision.
///
/// `stored` must be bounded by the caller and match `ds`'s shape: it sizes the buffer.
pub(in crate::io) fn read_box(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    stored: &IBox,
    valid: &IBox,
) -> Result<FieldArray> {
    let format = real_format(ds, path, object)?;
    let shape: Vec<u64> = stored.size().iter().rev().map(|&n| n as u64).collect();
    if ds.shape() != shape {
        return Err(Error::format(
            path,
            format!(
                "dataset {object} has shape {:?}, not the {shape:?} of the box it stores",
                ds.shape()
            ),
        ));
    }
    let cells = stored.num_cells().unwrap_or(0) as usize;
    let mut raw = vec![0u8; cells * format.bytes];
    ds.read_raw_bytes_into(&mut raw)
        .map_err(|e| decode_error(path, object, e))?;
    if stored != valid {
        raw = cut(&raw, stored, valid, format.bytes).ok_or_else(|| {
            Error::format(
                path,
                format!("dataset {object}: the valid cells are not inside the stored box"),
            )
        })?;
    }
    Ok(format.decode(&raw))
}

/// Where a hyperslab is in its dataset: per dimension, one index (a dimension dropped)
/// or a half-open range.
#[derive(Clone, Copy, Debug)]
pub(in crate::io) enum Slab {
    /// One index of this dimension.
    At(u64),
    /// Indices `start..end` of this dimension.
    Range(u64, u64),
}

/// Read the hyperslab `slab` of dataset `ds` (`object` of the file at `path`), which
/// holds the cells of `stored` x fastest, keeping the cells of `valid`, in the stored
/// precision.
///
/// `stored` must be bounded by the caller and have as many cells as `slab` selects: it
/// sizes the result; the slab must lie inside the dataset, which the decoder checks.
pub(in crate::io) fn read_slab(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    slab: &[Slab],
    stored: &IBox,
    valid: &IBox,
) -> Result<FieldArray> {
    let format = real_format(ds, path, object)?;
    let selected = slab.iter().try_fold(1u64, |n, s| match *s {
        Slab::At(_) => Some(n),
        Slab::Range(a, b) => n.checked_mul(b.checked_sub(a)?),
    });
    let cells = stored.num_cells();
    let outside = slab.len() != ds.ndim()
        || slab.iter().zip(ds.shape()).any(|(s, &n)| match *s {
            Slab::At(i) => i >= n,
            Slab::Range(a, b) => a > b || b > n,
        });
    if outside || selected != cells {
        return Err(Error::format(
            path,
            format!(
                "dataset {object} of shape {:?} does not hold the {slab:?} of the {} cells \
                 it should store",
                ds.shape(),
                cells.unwrap_or(0)
            ),
        ));
    }
    let selection = SliceInfo {
        selections: slab
            .iter()
            .map(|s| match *s {
                Slab::At(i) => SliceInfoElem::Index(i),
                Slab::Range(start, end) => SliceInfoElem::Slice {
                    start,
                    end,
                    step: 1,
                },
            })
            .collect(),
    };
    let fail = |e| decode_error(path, object, e);
    let raw: Vec<u8> = if format.bytes == 4 {
        let a = ds.read_slice::<f32>(&selection).map_err(fail)?;
        a.iter().flat_map(|v| v.to_ne_bytes()).collect()
    } else {
        let a = ds.read_slice::<f64>(&selection).map_err(fail)?;
        a.iter().flat_map(|v| v.to_ne_bytes()).collect()
    };
    let native = RealFormat {
        bytes: format.bytes,
        big_endian: cfg!(target_endian = "big"),
    };
    let raw = if stored == valid {
        raw
    } else {
        cut(&raw, stored, valid, native.bytes).ok_or_else(|| {
            Error::format(
                path,
                format!("dataset {object}: the valid cells are not inside the stored box"),
            )
        })?
    };
    Ok(native.decode(&raw))
}

/// How the values of `ds` are stored, if they are IEEE floats of 32 or 64 bits.
fn real_format(ds: &hdf5_reader::Dataset, path: &Path, object: &str) -> Result<RealFormat> {
    match ds.dtype() {
        Datatype::FloatingPoint { size, byte_order } if matches!(size, 4 | 8) => Ok(RealFormat {
            bytes: *size as usize,
            big_endian: matches!(byte_order, hdf5_reader::ByteOrder::BigEndian),
        }),
        other => Err(Error::format(
            path,
            format!("dataset {object} holds {other:?}: only 32- and 64-bit floats can be read"),
        )),
    }
}
