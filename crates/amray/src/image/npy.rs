//! NPY output: linear radiance as a NumPy array, float32 little-endian, shape
//! `[height, width, 3]`, C order, row 0 at the top (so `np.load(f)[0]` is the top row,
//! as in the image). Transmittance is not included; use EXR for it.
//!
//! The NPY v1.0 format is a 10-byte preamble, a Python-literal header padded to a
//! multiple of 64 bytes, then the raw data; it is small enough to write here rather
//! than take a dependency for it.

use std::path::Path;

use super::Image;
use crate::Result;
use crate::io::write_atomic;

/// Write the radiance of `image` to `path` as a `[height, width, 3]` float32 NPY file,
/// atomically.
pub fn write_npy(path: &Path, image: &Image) -> Result<()> {
    write_atomic(path, &npy_bytes(image))
}

/// The whole NPY file in memory.
fn npy_bytes(image: &Image) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}, 3), }}",
        image.height(),
        image.width()
    );
    // NumPy pads the header with spaces and a final newline so that the data starts on
    // a 64-byte boundary (magic 6 + version 2 + length 2 = 10 bytes before it).
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    // The header of a 3-d shape of u32s is far below v1.0's u16 length limit.
    let header_len = u16::try_from(header.len()).expect("NPY header fits in 64 KiB");

    let data = image.radiance();
    let mut bytes = Vec::with_capacity(10 + header.len() + data.len() * 12);
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&header_len.to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in data.iter().flatten() {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_describes_the_shape() {
        let bytes = npy_bytes(&Image::new(5, 3));
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(
            header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 5, 3), }")
        );
        assert!(header.ends_with('\n'));
        assert_eq!(bytes.len(), 10 + len + 3 * 5 * 3 * 4);
    }
}
