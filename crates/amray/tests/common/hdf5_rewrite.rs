//! Copies of an HDF5 fixture with edits, for the bad-input tests of the HDF5 readers:
//! every group attribute and dataset of the file is read (hdf5-reader) and written anew
//! (hdf5-writer) after an edit function has seen it, which may change or drop it.

use std::path::Path;

use hdf5_reader::group::Group;
use hdf5_reader::{Datatype, Hdf5File};
use hdf5_writer::{AttributeBuilder, DatasetBuilder, Hdf5Builder, WriteOptions};

/// One object of the file: a dataset at `path` (`level_0/boxes`), or an attribute at
/// `group@name` (`@time` for the root's, `level_1@dx`).
pub struct Object {
    /// Where it is.
    pub path: String,
    /// Its type.
    pub datatype: Datatype,
    /// Its shape (empty for a scalar attribute).
    pub shape: Vec<u64>,
    /// Its values as stored.
    pub raw: Vec<u8>,
}

fn walk(g: &Group, prefix: &str, out: &mut Vec<Object>) {
    for a in g.attributes().unwrap() {
        out.push(Object {
            path: format!("{prefix}@{}", a.name),
            datatype: a.datatype.clone(),
            shape: a.shape.clone(),
            raw: a.raw_data.clone(),
        });
    }
    let (groups, datasets) = g.members().unwrap();
    for d in datasets {
        let name = d.name().rsplit('/').next().unwrap().to_string();
        out.push(Object {
            path: join(prefix, &name),
            datatype: d.dtype().clone(),
            shape: d.shape().to_vec(),
            raw: d.read_raw_bytes().unwrap(),
        });
    }
    for sub in groups {
        let name = sub.name().rsplit('/').next().unwrap().to_string();
        walk(&sub, &join(prefix, &name), out);
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}/{name}")
    }
}

/// Write to `dst` the objects of `src` as `edit` returns them (`None` drops one).
pub fn rewrite(src: &Path, dst: &Path, edit: impl Fn(Object) -> Option<Object>) {
    let file = Hdf5File::open(src).unwrap();
    let mut objects = Vec::new();
    walk(&file.root_group().unwrap(), "", &mut objects);
    let mut b = Hdf5Builder::new();
    for o in objects.into_iter().filter_map(edit) {
        match o.path.split_once('@') {
            Some((group, name)) => {
                let a = AttributeBuilder::new(name, o.datatype, o.shape, o.raw);
                b = if group.is_empty() {
                    b.attribute(a)
                } else {
                    b.group_attribute(group, a)
                };
            }
            None => {
                b = b.dataset(DatasetBuilder::new(o.path, o.datatype, o.shape).raw_data(o.raw));
            }
        }
    }
    let bytes = b
        .into_plan()
        .unwrap()
        .encode(WriteOptions::default())
        .unwrap();
    std::fs::write(dst, bytes).unwrap();
}
