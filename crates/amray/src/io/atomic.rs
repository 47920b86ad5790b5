//! Atomic output: write to a temporary sibling, then rename, so an interrupted run never
//! leaves a half-written file or directory behind (docs/design.md §8).

use std::fs;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

fn temp_sibling(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = format!(".{name}.tmp-{}", std::process::id());
    target.with_file_name(tmp)
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_sibling(path);
    fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Fill a new directory at `dir` atomically: `fill` writes into a temporary sibling
/// directory, which replaces `dir` only when `fill` succeeds.
pub fn write_dir_atomic(dir: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temp_sibling(dir);
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    if let Err(e) = fill(&tmp) {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    fs::rename(&tmp, dir).map_err(|e| Error::io(dir, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_nothing() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("plt");
        let r = write_dir_atomic(&dir, |tmp| {
            fs::write(tmp.join("Header"), "x").unwrap();
            Err(Error::format(tmp, "boom"))
        });
        assert!(r.is_err());
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 0);
        write_dir_atomic(&dir, |tmp| {
            fs::write(tmp.join("Header"), "ok").map_err(|e| Error::io(tmp, e))
        })
        .unwrap();
        assert_eq!(fs::read_to_string(dir.join("Header")).unwrap(), "ok");
    }
}
