//! The small values HDF5 formats keep beside their fields, read with checks: attributes
//! (numbers, strings and compound records such as Chombo's boxes), integer and float
//! tables (FLASH's per-block `refine level`, `bounding box`), compound records of
//! integers, and FLASH's `(name, value)` parameter tables. Numbers of any integer or
//! IEEE float width and byte order are accepted; anything else is a `Format` error
//! naming the file and the object. Every table is read only after its shape has been
//! checked against what the caller expects, so no size from the file allocates.

use std::path::Path;

use hdf5_reader::group::Group;
use hdf5_reader::{Attribute, ByteOrder, Datatype};

use super::decode_error;
use crate::{Error, Result};

/// One number of type `dtype` from its `bytes`, or `None` when it is no integer or
/// IEEE float of 1 to 8 bytes.
fn number(bytes: &[u8], dtype: &Datatype) -> Option<f64> {
    let (size, order) = match dtype {
        Datatype::FixedPoint {
            size, byte_order, ..
        }
        | Datatype::FloatingPoint { size, byte_order } => (*size as usize, *byte_order),
        _ => return None,
    };
    let b = bytes.get(..size)?;
    let mut le = [0u8; 8];
    le[..size].copy_from_slice(b);
    if matches!(order, ByteOrder::BigEndian) {
        le[..size].reverse();
    }
    match dtype {
        Datatype::FloatingPoint { size: 4, .. } => {
            Some(f32::from_le_bytes([le[0], le[1], le[2], le[3]]) as f64)
        }
        Datatype::FloatingPoint { size: 8, .. } => Some(f64::from_le_bytes(le)),
        Datatype::FixedPoint { signed, .. } if (1..=8).contains(&size) => {
            let raw = u64::from_le_bytes(le);
            if *signed && size < 8 && raw >> (8 * size - 1) & 1 == 1 {
                Some((raw | (u64::MAX << (8 * size))) as i64 as f64)
            } else if *signed {
                Some(raw as i64 as f64)
            } else {
                Some(raw as f64)
            }
        }
        _ => None,
    }
}

/// An integer of type `dtype`: integers of 1 to 8 bytes only.
fn integer(bytes: &[u8], dtype: &Datatype) -> Option<i64> {
    match dtype {
        Datatype::FixedPoint { .. } => number(bytes, dtype).map(|v| v as i64),
        _ => None,
    }
}

/// Attribute `name` of `group` (`object` of the file at `path`); missing, the error
/// lists the attributes there are.
pub(in crate::io) fn attribute(
    group: &Group,
    path: &Path,
    object: &str,
    name: &str,
) -> Result<Attribute> {
    let attrs = group
        .attributes()
        .map_err(|e| decode_error(path, object, e))?;
    let names: Vec<&str> = attrs.iter().map(|a| a.name.as_str()).collect();
    match attrs.iter().find(|a| a.name == name) {
        Some(a) => Ok(a.clone()),
        None => Err(Error::format(
            path,
            format!(
                "{object} has no attribute {name:?}; its attributes are: {}",
                names.join(", ")
            ),
        )),
    }
}

/// The names and values of `group`'s attributes (for formats that number them, as
/// Chombo's `component_N`).
pub(in crate::io) fn attributes(
    group: &Group,
    path: &Path,
    object: &str,
) -> Result<Vec<Attribute>> {
    group
        .attributes()
        .map_err(|e| decode_error(path, object, e))
}

fn what(a: &Attribute, object: &str) -> String {
    format!("attribute {:?} of {object}", a.name)
}

/// The single number an attribute holds (scalar or of one element).
pub(in crate::io) fn attr_number(a: &Attribute, path: &Path, object: &str) -> Result<f64> {
    let one = a.shape.iter().product::<u64>() == 1;
    match number(&a.raw_data, &a.datatype).filter(|_| one) {
        Some(v) => Ok(v),
        None => Err(Error::format(
            path,
            format!(
                "{} is {:?} of shape {:?}, not one number",
                what(a, object),
                a.datatype,
                a.shape
            ),
        )),
    }
}

/// The single integer an attribute holds.
pub(in crate::io) fn attr_int(a: &Attribute, path: &Path, object: &str) -> Result<i64> {
    let v = attr_number(a, path, object)?;
    match integer(&a.raw_data, &a.datatype) {
        Some(i) => Ok(i),
        None => Err(Error::format(
            path,
            format!("{} is {v}, not an integer", what(a, object)),
        )),
    }
}

/// The string an attribute holds (fixed or variable length, trailing blanks removed).
pub(in crate::io) fn attr_string(a: &Attribute, path: &Path, object: &str) -> Result<String> {
    let s = a
        .read_strings()
        .ok()
        .and_then(|mut v| (v.len() == 1).then(|| v.swap_remove(0)))
        .or_else(|| a.read_string().ok());
    match s {
        Some(s) => Ok(s.trim_end().to_string()),
        None => Err(Error::format(
            path,
            format!("{} is {:?}, not a string", what(a, object), a.datatype),
        )),
    }
}

/// The integer members `members` of each of the `count` compound records in `raw`
/// (of type `dtype`), in the order asked; `object` names them in errors.
pub(in crate::io) fn compound_ints(
    dtype: &Datatype,
    raw: &[u8],
    count: usize,
    members: &[&str],
    path: &Path,
    object: &str,
) -> Result<Vec<Vec<i64>>> {
    let Datatype::Compound { size, fields } = dtype else {
        return Err(Error::format(
            path,
            format!(
                "{object} is {dtype:?}, not records of {}",
                members.join(", ")
            ),
        ));
    };
    let size = *size as usize;
    let mut found = Vec::with_capacity(members.len());
    for m in members {
        let Some(f) = fields.iter().find(|f| f.name == *m) else {
            let have: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
            return Err(Error::format(
                path,
                format!(
                    "{object} has no member {m:?}; its members are: {}",
                    have.join(", ")
                ),
            ));
        };
        found.push(f);
    }
    if size == 0 || raw.len() / size < count {
        return Err(Error::format(
            path,
            format!(
                "{object} holds {} bytes, fewer than its {count} records of {size} bytes",
                raw.len()
            ),
        ));
    }
    (0..count)
        .map(|r| {
            found
                .iter()
                .map(|f| {
                    let at = r * size + f.byte_offset as usize;
                    raw.get(at..)
                        .and_then(|b| integer(b, &f.datatype))
                        .ok_or_else(|| {
                            Error::format(
                                path,
                                format!("{object}: member {:?} is no integer", f.name),
                            )
                        })
                })
                .collect()
        })
        .collect()
}

/// The integer members of an attribute of compound type with one record.
pub(in crate::io) fn attr_record(
    a: &Attribute,
    members: &[&str],
    path: &Path,
    object: &str,
) -> Result<Vec<i64>> {
    let object = what(a, object);
    let mut records = compound_ints(&a.datatype, &a.raw_data, 1, members, path, &object)?;
    Ok(records.swap_remove(0))
}

/// Check that dataset `ds` (`object`) has the shape `shape`.
pub(in crate::io) fn check_shape(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    shape: &[u64],
) -> Result<()> {
    if ds.shape() == shape {
        Ok(())
    } else {
        Err(Error::format(
            path,
            format!("dataset {object} has shape {:?}, not {shape:?}", ds.shape()),
        ))
    }
}

/// The raw values of dataset `ds` (`object`), which must have shape `shape`.
fn raw_of_shape(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    shape: &[u64],
) -> Result<(Vec<u8>, usize)> {
    check_shape(ds, path, object, shape)?;
    let count = shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(usize::try_from(d).ok()?))
        .ok_or_else(|| {
            Error::format(path, format!("dataset {object}: shape {shape:?} overflows"))
        })?;
    let raw = ds
        .read_raw_bytes()
        .map_err(|e| decode_error(path, object, e))?;
    Ok((raw, count))
}

/// The numbers of dataset `ds` (`object`, of shape `shape`), in C order.
pub(in crate::io) fn numbers(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    shape: &[u64],
) -> Result<Vec<f64>> {
    let (raw, count) = raw_of_shape(ds, path, object, shape)?;
    let size = ds
        .raw_element_size()
        .map_err(|e| decode_error(path, object, e))?;
    if size == 0 || raw.len() / size < count {
        return Err(Error::format(
            path,
            format!("dataset {object} holds fewer than its {count} values"),
        ));
    }
    (0..count)
        .map(|i| {
            number(&raw[i * size..], ds.dtype()).ok_or_else(|| {
                Error::format(
                    path,
                    format!("dataset {object} holds {:?}, not numbers", ds.dtype()),
                )
            })
        })
        .collect()
}

/// The integers of dataset `ds` (`object`, of shape `shape`), in C order.
pub(in crate::io) fn integers(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    shape: &[u64],
) -> Result<Vec<i64>> {
    if !matches!(ds.dtype(), Datatype::FixedPoint { .. }) {
        return Err(Error::format(
            path,
            format!("dataset {object} holds {:?}, not integers", ds.dtype()),
        ));
    }
    Ok(numbers(ds, path, object, shape)?
        .into_iter()
        .map(|v| v as i64)
        .collect())
}

/// The integer members of the records of the 1-D compound dataset `ds` (`object`),
/// which must hold `count` of them.
pub(in crate::io) fn records(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    count: u64,
    members: &[&str],
) -> Result<Vec<Vec<i64>>> {
    let (raw, count) = raw_of_shape(ds, path, object, &[count])?;
    compound_ints(ds.dtype(), &raw, count, members, path, object)
}

/// FLASH's `(name, value)` tables (`integer scalars`, `real runtime parameters`, ...):
/// a 1-D compound dataset of a fixed string `name` and a number `value`, at most `max`
/// records; names with their padding blanks removed.
pub(in crate::io) fn named_numbers(
    ds: &hdf5_reader::Dataset,
    path: &Path,
    object: &str,
    max: u64,
) -> Result<Vec<(String, f64)>> {
    let shape = ds.shape().to_vec();
    if shape.len() != 1 || shape[0] > max {
        return Err(Error::format(
            path,
            format!("dataset {object} has shape {shape:?}: a list of at most {max} entries"),
        ));
    }
    let (raw, count) = raw_of_shape(ds, path, object, &shape)?;
    let bad = |why: &str| Error::format(path, format!("dataset {object}: {why}"));
    let Datatype::Compound { size, fields } = ds.dtype() else {
        return Err(bad("not a table of (name, value) records"));
    };
    let member = |m: &str| fields.iter().find(|f| f.name == m);
    let (Some(name), Some(value)) = (member("name"), member("value")) else {
        return Err(bad("its records have no name and value members"));
    };
    let Datatype::String { size: n, .. } = &name.datatype else {
        return Err(bad("its names are not strings"));
    };
    let n = match n {
        hdf5_reader::StringSize::Fixed(n) => *n as usize,
        hdf5_reader::StringSize::Variable => return Err(bad("its names are not fixed strings")),
    };
    let size = *size as usize;
    if size == 0 || raw.len() / size < count {
        return Err(bad("it holds fewer bytes than its records"));
    }
    (0..count)
        .map(|r| {
            let at = r * size;
            let text = raw
                .get(at + name.byte_offset as usize..)
                .and_then(|b| b.get(..n))
                .ok_or_else(|| bad("a name lies outside its record"))?;
            let text = String::from_utf8_lossy(text);
            let key = text.trim_end_matches(['\0', ' ']).trim().to_string();
            let v = raw
                .get(at + value.byte_offset as usize..)
                .and_then(|b| number(b, &value.datatype))
                .ok_or_else(|| bad(&format!("the value of {key:?} is not a number")))?;
            Ok((key, v))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_of_every_width_and_order() {
        let int = |size, signed, byte_order| Datatype::FixedPoint {
            size,
            signed,
            byte_order,
        };
        let le = ByteOrder::LittleEndian;
        let be = ByteOrder::BigEndian;
        assert_eq!(number(&[0xfe, 0xff], &int(2, true, le)), Some(-2.0));
        assert_eq!(number(&[0xfe, 0xff], &int(2, false, le)), Some(65534.0));
        assert_eq!(number(&[0, 0, 0, 5], &int(4, true, be)), Some(5.0));
        assert_eq!(number(&[0xff; 8], &int(8, true, le)), Some(-1.0));
        let f = Datatype::FloatingPoint {
            size: 8,
            byte_order: be,
        };
        assert_eq!(number(&2.5f64.to_be_bytes(), &f), Some(2.5));
        assert_eq!(number(&[1], &int(4, true, le)), None);
        assert_eq!(integer(&2.5f64.to_be_bytes(), &f), None);
    }
}
