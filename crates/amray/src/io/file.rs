//! Opening the files a reader names: each must be a regular file (symbolic links
//! followed), which is checked from its metadata before it is opened, since opening a
//! FIFO waits for a writer and a device yields endless or blocking reads. A file that
//! is not there is an `Io` error of kind `NotFound` saying which file named it.

use std::fs::{File, Metadata};
use std::path::Path;

use crate::{Error, Result};

/// The metadata of the regular file at `path`; `NotRegularFile` for anything else.
pub(in crate::io) fn regular(path: &Path) -> Result<Metadata> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_file() {
        return Ok(meta);
    }
    Err(Error::NotRegularFile {
        path: path.to_path_buf(),
        kind: kind(&meta),
    })
}

/// As [`regular`], but a missing file is reported as `missing: <named_by>`: what in the
/// dataset names it, so that the user knows why it was looked for.
pub(in crate::io) fn required(path: &Path, named_by: impl FnOnce() -> String) -> Result<Metadata> {
    regular(path).map_err(|e| match e {
        Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
            let what = format!("missing: {}", named_by());
            Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, what),
            )
        }
        other => other,
    })
}

/// Open the regular file at `path` for reading.
pub(in crate::io) fn open(path: &Path) -> Result<File> {
    regular(path)?;
    File::open(path).map_err(|e| Error::io(path, e))
}

/// True when something other than a directory is at `path`: enough for format
/// detection, which must not refuse a dataset whose file is broken (opening it says how).
pub(in crate::io) fn is_entry(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_dir())
}

/// What kind of file system object `meta` describes, for messages.
fn kind(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_socket() {
            return "socket";
        }
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
    }
    "special file"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directories_and_devices_are_refused_unopened() {
        let dir = tempfile::tempdir().unwrap();
        let e = open(dir.path()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotRegularFile {
                    kind: "directory",
                    ..
                }
            ),
            "{e}"
        );
        #[cfg(unix)]
        {
            let e = open(Path::new("/dev/null")).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
        let gone = dir.path().join("gone");
        let e = required(&gone, || "the test names it".into()).unwrap_err();
        let Error::Io { cause, .. } = &e else {
            panic!("{e}")
        };
        assert_eq!(cause.kind(), std::io::ErrorKind::NotFound);
        assert!(e.to_string().contains("missing: the test names it"), "{e}");
        std::fs::write(&gone, "x").unwrap();
        assert_eq!(required(&gone, String::new).unwrap().len(), 1);
    }
}
