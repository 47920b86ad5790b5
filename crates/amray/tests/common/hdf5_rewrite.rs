//! Copies of an HDF5 fixture with edits, for the bad-input tests of the HDF5 readers:
//! every group attribute and dataset of the file is read (hdf5-reader) and written anew
//! (hdf5-writer) after an edit function has seen it, which may change or drop it; and
//! the checks those tests share (an unchanged copy reads, a truncated one is
//! `Truncated`, each edit gives a `Format` error naming the file and the problem).

use std::path::Path;

use amray::Error;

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

/// An edit of [`rewrite`].
pub type Edit = Box<dyn Fn(Object) -> Option<Object>>;

/// How a test opens a file and reads all of it; the first error.
pub type OpenAndRead = fn(&Path) -> Result<(), Error>;

/// The message of a `Format` error about `path`, inside an `InPatch` or not.
fn format_message(e: &Error, path: &Path) -> String {
    match e {
        Error::Format { path: p, what } if p == path => what.clone(),
        Error::InPatch { cause, .. } => format_message(cause, path),
        other => panic!("{}: not a Format error about it: {other:?}", path.display()),
    }
}

/// A copy of `src` at `dst`, rewritten without edits, opens and reads: what breaks the
/// edited copies is their edit.
pub fn check_unchanged(src: &Path, dst: &Path, open: OpenAndRead) {
    rewrite(src, dst, Some);
    open(dst).unwrap();
}

/// `src` cut to half its length at `dst` is `Truncated`, naming `dst`.
pub fn check_truncated(src: &Path, dst: &Path, open: OpenAndRead) {
    let bytes = std::fs::read(src).unwrap();
    std::fs::write(dst, &bytes[..bytes.len() / 2]).unwrap();
    let e = open(dst).unwrap_err();
    assert!(
        matches!(&e, Error::Truncated { path, len, needed, .. } if path == dst && len < needed),
        "{e:?}"
    );
}

/// Each case `(name, edit, words)`: `src` edited and written to `dst(name)` gives a
/// `Format` error about that file whose message holds every one of `words`.
pub fn check_cases(
    src: &Path,
    dst: impl Fn(&str) -> std::path::PathBuf,
    open: OpenAndRead,
    cases: Vec<(&str, Edit, &[&str])>,
) {
    for (name, edit, words) in cases {
        let path = dst(name);
        rewrite(src, &path, edit);
        let e = open(&path).unwrap_err();
        let what = format_message(&e, &path);
        for w in words {
            assert!(what.contains(w), "{name}: {w:?} not in {what:?}");
        }
        assert!(e.to_string().contains(name), "{name}: {e}");
        println!("{name}: {e}");
    }
}
