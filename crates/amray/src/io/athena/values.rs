//! The small metadata of an `.athdf` file as numbers and names: root attributes (missing
//! ones named with a listing of what is there) and the per-block index datasets
//! (`Levels`, `LogicalLocations`, `x1f`...), read whatever integer or float type the file
//! stored them in, each after its shape has been checked against what the header says,
//! so that no read is sized by an unchecked number.

use std::path::Path;

use hdf5_reader::{Attribute, Datatype, H5Type, Hdf5File};

use crate::io::hdf5::decode_error;
use crate::{Error, Result};

/// Attributes listed in a message about a missing one.
const LISTED: usize = 16;

/// Root attribute `name` of `file` (at `path`); missing, the error lists the root's.
pub(super) fn attribute(file: &Hdf5File, path: &Path, name: &str) -> Result<Attribute> {
    let root = file.root_group().map_err(|e| decode_error(path, "/", e))?;
    root.attribute(name).map_err(|e| match root.attributes() {
        Ok(all) => {
            let names: Vec<&str> = all.iter().take(LISTED).map(|a| a.name.as_str()).collect();
            Error::format(
                path,
                format!(
                    "no root attribute {name}: the file has {}",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ),
            )
        }
        Err(_) => decode_error(path, &format!("attribute {name}"), e),
    })
}

/// The values of root attribute `name`, widened to f64, exactly `len` of them.
pub(super) fn numbers(file: &Hdf5File, path: &Path, name: &str, len: usize) -> Result<Vec<f64>> {
    let a = attribute(file, path, name)?;
    let values = Kind::of(&a.datatype)
        .ok_or_else(|| {
            Error::format(
                path,
                format!("attribute {name} holds {:?}, not numbers", a.datatype),
            )
        })?
        .attribute(&a)
        .map_err(|e| decode_error(path, &format!("attribute {name}"), e))?;
    if values.len() != len {
        return Err(Error::format(
            path,
            format!("attribute {name} holds {} values, not {len}", values.len()),
        ));
    }
    Ok(values)
}

/// Root attribute `name` as whole numbers, exactly `len` of them, each within `range`.
pub(super) fn integers(
    file: &Hdf5File,
    path: &Path,
    name: &str,
    len: usize,
    range: std::ops::RangeInclusive<i64>,
) -> Result<Vec<i64>> {
    numbers(file, path, name, len)?
        .into_iter()
        .map(|v| whole(v, range.clone()).ok_or(v))
        .collect::<std::result::Result<Vec<i64>, f64>>()
        .map_err(|v| {
            Error::format(
                path,
                format!(
                    "attribute {name} holds {v}: it must be a whole number in {}..={}",
                    range.start(),
                    range.end()
                ),
            )
        })
}

/// `v` as an integer if it is a whole number in `range`.
pub(super) fn whole(v: f64, range: std::ops::RangeInclusive<i64>) -> Option<i64> {
    (v.fract() == 0.0 && v >= *range.start() as f64 && v <= *range.end() as f64).then_some(v as i64)
}

/// The strings of root attribute `name` (fixed-length, as h5py and Athena++ write them).
pub(super) fn strings(file: &Hdf5File, path: &Path, name: &str) -> Result<Vec<String>> {
    let a = attribute(file, path, name)?;
    a.read_strings()
        .or_else(|_| a.read_string().map(|s| vec![s]))
        .map_err(|e| decode_error(path, &format!("attribute {name}"), e))
}

/// Dataset `/name` of `file` read whole as f64, after checking that its shape is `shape`.
pub(super) fn dataset(file: &Hdf5File, path: &Path, name: &str, shape: &[u64]) -> Result<Vec<f64>> {
    let object = format!("/{name}");
    let ds = file.dataset(&object).map_err(|e| match file.root_group() {
        Ok(root) => match root.member_names() {
            Ok((_, names)) => Error::format(
                path,
                format!("no dataset {object}; / holds: {}", names.join(", ")),
            ),
            Err(_) => decode_error(path, &object, e),
        },
        Err(_) => decode_error(path, &object, e),
    })?;
    if ds.shape() != shape {
        return Err(Error::format(
            path,
            format!(
                "dataset {object} has shape {:?}, not the {shape:?} the header gives",
                ds.shape()
            ),
        ));
    }
    Kind::of(ds.dtype())
        .ok_or_else(|| {
            Error::format(
                path,
                format!("dataset {object} holds {:?}, not numbers", ds.dtype()),
            )
        })?
        .dataset(&ds)
        .map_err(|e| decode_error(path, &object, e))
}

/// The numeric types metadata come in.
#[derive(Clone, Copy)]
enum Kind {
    F32,
    F64,
    I32,
    I64,
    U32,
    U64,
}

impl Kind {
    fn of(dtype: &Datatype) -> Option<Kind> {
        match dtype {
            Datatype::FloatingPoint { size: 4, .. } => Some(Kind::F32),
            Datatype::FloatingPoint { size: 8, .. } => Some(Kind::F64),
            Datatype::FixedPoint {
                size: 4, signed, ..
            } => Some(if *signed { Kind::I32 } else { Kind::U32 }),
            Datatype::FixedPoint {
                size: 8, signed, ..
            } => Some(if *signed { Kind::I64 } else { Kind::U64 }),
            _ => None,
        }
    }

    fn attribute(self, a: &Attribute) -> hdf5_reader::error::Result<Vec<f64>> {
        fn go<T: Widen>(a: &Attribute) -> hdf5_reader::error::Result<Vec<f64>> {
            Ok(a.read_1d::<T>()?.into_iter().map(Widen::widen).collect())
        }
        match self {
            Kind::F32 => go::<f32>(a),
            Kind::F64 => go::<f64>(a),
            Kind::I32 => go::<i32>(a),
            Kind::I64 => go::<i64>(a),
            Kind::U32 => go::<u32>(a),
            Kind::U64 => go::<u64>(a),
        }
    }

    fn dataset(self, ds: &hdf5_reader::Dataset) -> hdf5_reader::error::Result<Vec<f64>> {
        fn go<T: Widen>(ds: &hdf5_reader::Dataset) -> hdf5_reader::error::Result<Vec<f64>> {
            Ok(ds.read_array::<T>()?.iter().map(|&v| v.widen()).collect())
        }
        match self {
            Kind::F32 => go::<f32>(ds),
            Kind::F64 => go::<f64>(ds),
            Kind::I32 => go::<i32>(ds),
            Kind::I64 => go::<i64>(ds),
            Kind::U32 => go::<u32>(ds),
            Kind::U64 => go::<u64>(ds),
        }
    }
}

/// A stored number as f64 (integers beyond 2^53 round, and are then refused as out of
/// range by the callers' bounds).
trait Widen: H5Type + Copy {
    fn widen(self) -> f64;
}

macro_rules! widen {
    ($($t:ty),*) => {$(impl Widen for $t { fn widen(self) -> f64 { self as f64 } })*};
}
widen!(f32, f64, i32, i64, u32, u64);
