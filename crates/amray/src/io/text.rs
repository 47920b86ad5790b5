//! What the text-header parsers of every format share: reading a header file whole
//! (bounded, UTF-8, refused unread when it is not a regular file), the parse failure
//! that carries its line until it is tied to a file, and quoting of found text in
//! messages.

use std::io::Read;
use std::path::Path;

use crate::{Error, Result};

/// Largest text header read into memory (a `Cell_H` of 10^6 patches with a dozen
/// fields is about 100 MB).
pub(in crate::io) const MAX_TEXT_BYTES: u64 = 512 << 20;

/// A parse failure before it is tied to a file: the 1-based line and what was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(in crate::io) struct Fail {
    /// 1-based line number.
    pub line: usize,
    /// What was expected and what was found.
    pub what: String,
}

impl Fail {
    /// The typed error for this failure in the header file `path`.
    pub fn at(self, path: &Path) -> Error {
        Error::Parse {
            path: path.to_path_buf(),
            line: self.line,
            what: self.what,
        }
    }
}

/// Read the text header at `path` (a regular file of at most [`MAX_TEXT_BYTES`], UTF-8).
pub(in crate::io) fn read_text(path: &Path) -> Result<String> {
    let file = super::file::open(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > MAX_TEXT_BYTES {
        return Err(Error::format(
            path,
            format!("text header is larger than the limit of {MAX_TEXT_BYTES} bytes"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        Fail {
            line: 1 + good.iter().filter(|&&b| b == b'\n').count(),
            what: "not UTF-8 text: a header of a plotfile or Enzo output is plain ASCII".into(),
        }
        .at(path)
    })
}

/// Shorten text quoted in an error message so that a binary blob stays readable.
pub(in crate::io) fn quote(s: &str) -> String {
    let short: String = s.chars().take(40).collect();
    if short.len() < s.len() {
        format!("{short:?}...")
    } else {
        format!("{short:?}")
    }
}
