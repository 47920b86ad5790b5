//! The library's one error type. Every variant names where the problem is (file, level,
//! patch, field) and which rule was broken, so a user can find it without a debugger.
//!
//! Each message is whole: a variant that wraps another error prints it in its own
//! message and keeps it in a field named `cause`, not as [`std::error::Error::source`],
//! so that a reporter walking the source chain (`anyhow`'s `{:#}`) does not print the
//! cause twice.

use std::path::PathBuf;

/// Result alias used throughout the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong reading, validating or generating a hierarchy.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The operating system refused an operation on a file.
    #[error("{path}: {cause}")]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// A file a reader must read exists but is a directory, FIFO, socket or device. It is
    /// refused before it is opened: opening a FIFO would wait for a writer.
    #[error("{path}: not a regular file: it is a {kind}")]
    NotRegularFile {
        /// The file.
        path: PathBuf,
        /// What it is instead ("FIFO", "directory", "character device", ...).
        kind: &'static str,
    },
    /// A text header could not be parsed.
    #[error("{path}:{line}: {what}")]
    Parse {
        /// The header file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        what: String,
    },
    /// A file is well-formed text but describes something invalid or unsupported.
    #[error("{path}: {what}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// A file ended before the data it promises.
    #[error("{path}: truncated: needs {needed} bytes from offset {offset}, file has {len}")]
    Truncated {
        /// The data file.
        path: PathBuf,
        /// Where the read started.
        offset: u64,
        /// Bytes the read needed.
        needed: u64,
        /// Length of the file.
        len: u64,
    },
    /// Two files of one dataset (or two parts of one file) disagree about the same thing.
    #[error("{path}: disagrees with {other}: {what}")]
    Inconsistent {
        /// The file in which the disagreement was found.
        path: PathBuf,
        /// The file it disagrees with.
        other: PathBuf,
        /// What differs, with both values.
        what: String,
    },
    /// A box is too large to hold in memory (or its cell count overflows).
    #[error(
        "{origin}: level {level} patch {patch}: box {bx} has too many cells ({cells}); the limit is {limit}"
    )]
    BoxTooLarge {
        /// Where the box came from.
        origin: String,
        /// The level.
        level: usize,
        /// The patch index within the level.
        patch: usize,
        /// The box as written.
        bx: String,
        /// Its cell count (as a string: it may not fit a u64).
        cells: String,
        /// The largest cell count accepted.
        limit: u64,
    },
    /// An array's length disagrees with the box it belongs to.
    #[error(
        "{origin}: level {level} patch {patch} field {field}: {found} values, but the box needs {expected}"
    )]
    SizeMismatch {
        /// Where the array came from.
        origin: String,
        /// The level.
        level: usize,
        /// The patch index within the level.
        patch: usize,
        /// The field name.
        field: String,
        /// Values the box needs.
        expected: u64,
        /// Values found.
        found: u64,
    },
    /// Two patches of one level share cells.
    #[error("{origin}: level {level}: patches {a} {box_a} and {b} {box_b} overlap")]
    Overlap {
        /// The dataset.
        origin: String,
        /// The level.
        level: usize,
        /// First patch index.
        a: usize,
        /// Its box.
        box_a: String,
        /// Second patch index.
        b: usize,
        /// Its box.
        box_b: String,
    },
    /// A finer patch is not inside the union of the coarser level's patches.
    #[error("{origin}: level {level} patch {patch} {bx} is not properly nested: {uncovered} coarse cells under it are not covered by level {}", level - 1)]
    NotNested {
        /// The dataset.
        origin: String,
        /// The finer level.
        level: usize,
        /// The patch index within that level.
        patch: usize,
        /// Its box.
        bx: String,
        /// Coarse cells under the patch that no coarser patch covers.
        uncovered: u64,
    },
    /// A finer patch's corners are not on coarse cell boundaries.
    #[error(
        "{origin}: level {level} patch {patch} {bx} is not aligned to the refinement ratio {ratio:?}: its corners must be multiples of it"
    )]
    Misaligned {
        /// The dataset.
        origin: String,
        /// The finer level.
        level: usize,
        /// The patch index within that level.
        patch: usize,
        /// Its box.
        bx: String,
        /// The ratio from the coarser level.
        ratio: [i64; 3],
    },
    /// A patch lies (partly) outside the level's domain box.
    #[error("{origin}: level {level} patch {patch} {bx} leaves the domain {domain}")]
    OutsideDomain {
        /// The dataset.
        origin: String,
        /// The level.
        level: usize,
        /// The patch index.
        patch: usize,
        /// Its box.
        bx: String,
        /// The level's domain box.
        domain: String,
    },
    /// A refinement ratio, spacing or extent is unusable.
    #[error("{origin}: {what}")]
    BadGeometry {
        /// The dataset.
        origin: String,
        /// What is wrong.
        what: String,
    },
    /// A field holds NaN or infinite values.
    #[error("{origin}: level {level} patch {patch} field {field}: {count} non-finite values")]
    NonFinite {
        /// The dataset.
        origin: String,
        /// The level.
        level: usize,
        /// The patch index.
        patch: usize,
        /// The field name.
        field: String,
        /// How many values are NaN or infinite.
        count: u64,
    },
    /// A field was asked for that the dataset does not have.
    #[error("{origin}: no field named {name:?}; the fields are: {}", available.join(", "))]
    UnknownField {
        /// The dataset.
        origin: String,
        /// The name asked for.
        name: String,
        /// The names that exist.
        available: Vec<String>,
    },
    /// Reading one patch failed; `cause` names the file and what is wrong with it.
    /// Readers of formats that number their patches (Enzo grids) say which one here.
    #[error("{origin}: level {level} patch {patch} ({name}): {cause}")]
    InPatch {
        /// The dataset.
        origin: String,
        /// The level.
        level: usize,
        /// The patch index within the level.
        patch: usize,
        /// The format's own name for the patch ("Enzo grid 3").
        name: String,
        /// The error itself.
        cause: Box<Error>,
    },
    /// A scene (camera, image size, render settings) cannot be rendered.
    #[error("invalid scene: {what}")]
    InvalidScene {
        /// What is wrong.
        what: String,
    },
    /// A value of a scene or of render settings is out of its range, not finite, or
    /// inconsistent with another; `setting` names it as the user gave it (a flag, or a
    /// scene file and key).
    #[error("{setting}: {what}")]
    InvalidSetting {
        /// The flag, or the scene file and key, or the key alone.
        setting: String,
        /// The rule broken, with the value given.
        what: String,
    },
    /// A name given by the user (preset, option value) is not known.
    #[error("unknown {kind} {name:?}; choose one of: {}", choices.join(", "))]
    UnknownName {
        /// What kind of name it is ("preset", ...).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        choices: Vec<String>,
    },
    /// An output path's extension names no image format that can be written.
    #[error("{path}: unknown image format {extension:?}; choose one of: {}", choices.join(", "))]
    UnknownImageFormat {
        /// The output path.
        path: PathBuf,
        /// Its extension as given (empty when it has none).
        extension: String,
        /// The extensions that can be written.
        choices: Vec<String>,
    },
    /// An encoder failed to turn an image into file bytes.
    #[error("{path}: cannot encode {format}: {cause}")]
    Encode {
        /// The output file.
        path: PathBuf,
        /// The file format ("PNG", "OpenEXR", ...).
        format: &'static str,
        /// What the encoder said.
        cause: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl Error {
    /// Wrap an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            cause,
        }
    }

    /// A format error for `path`.
    pub fn format(path: impl Into<PathBuf>, what: impl Into<String>) -> Error {
        Error::Format {
            path: path.into(),
            what: what.into(),
        }
    }
}
