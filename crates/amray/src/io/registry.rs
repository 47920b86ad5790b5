//! The registry of readers: the `formats!` macro turns the list of readers in
//! [`crate::io`] into the [`Format`](super::Format) enum and
//! [`READERS`](super::READERS), and detection and opening go through it, trying the
//! readers in the list's order.

use std::path::{Path, PathBuf};

use super::{Dataset, Format, READERS};
use crate::{Error, Hierarchy, Result};

/// Make `Format` (one variant per reader, with its docs) and `READERS` from
/// `Variant => reader,` lines.
macro_rules! formats {
    ($($(#[$doc:meta])* $variant:ident => $reader:expr,)+) => {
        /// The on-disk formats amray reads: one per registered [`Reader`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum Format {
            $($(#[$doc])* $variant,)+
        }

        impl Format {
            /// Every format, in the order detection tries them.
            pub const ALL: &[Format] = &[$(Format::$variant),+];

            /// The reader of this format.
            pub fn reader(self) -> &'static dyn Reader {
                match self {
                    $(Format::$variant => &$reader,)+
                }
            }
        }

        /// Every reader, in the order detection tries them (that of [`Format::ALL`]).
        pub static READERS: &[&dyn Reader] = &[$(&$reader),+];
    };
}

impl Format {
    /// A short human-readable name.
    pub fn name(self) -> &'static str {
        self.reader().name()
    }
}

/// What detection found at a path: the format, and the dataset's canonical path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Detection {
    /// The format.
    pub format: Format,
    /// The path the reader opens: the plotfile directory, Enzo's parameter file.
    pub path: PathBuf,
}

/// Which format the dataset at `path` is in, and where it is, judged from what the path
/// holds by the first registered reader that recognises it.
pub fn detect_dataset(path: &Path) -> Result<Detection> {
    for &format in Format::ALL {
        if let Some(found) = format.reader().detect(path) {
            return Ok(Detection {
                format,
                path: found,
            });
        }
    }
    std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    let expected: Vec<String> = READERS
        .iter()
        .map(|r| format!("{} ({})", r.name(), r.expects()))
        .collect();
    Err(Error::format(
        path,
        format!(
            "not a dataset amray can read; the formats are: {}",
            expected.join("; ")
        ),
    ))
}

/// Which format the dataset at `path` is in, judged from what the path holds.
pub fn detect(path: &Path) -> Result<Format> {
    Ok(detect_dataset(path)?.format)
}

/// Open the dataset at `path` in whatever format it is.
pub fn open(path: &Path) -> Result<Hierarchy> {
    Ok(open_dataset(path)?.hierarchy)
}

/// Open the dataset at `path` in whatever format it is, and say which and what the
/// reader found or derived.
pub fn open_dataset(path: &Path) -> Result<Dataset> {
    let found = detect_dataset(path)?;
    found.format.reader().open(&found.path)
}
