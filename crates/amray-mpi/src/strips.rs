//! The strips of direct send: the image's rows cut into `n` runs of nearly equal
//! height, strip `j` composited by rank `j`. Strips of rows keep each one a contiguous
//! run of an image's pixel arrays; with more ranks than rows some strips are empty.

use std::ops::Range;

use crate::MpiError;

/// MPI's count type (`int`), named here so that this module builds without MPI.
pub type Count = i32;

/// An image of `width` x `height` pixels cut into `n` strips of rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strips {
    width: u32,
    height: u32,
    n: usize,
}

impl Strips {
    /// `n >= 1` strips of a `width` x `height` image.
    pub fn new(width: u32, height: u32, n: usize) -> Strips {
        Strips {
            width,
            height,
            n: n.max(1),
        }
    }

    /// The number of strips.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no strips (never: there is at least one).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The rows of strip `j`: `[j h / n, (j + 1) h / n)`.
    pub fn rows(&self, j: usize) -> Range<u32> {
        let at = |k: usize| (k as u64 * u64::from(self.height) / self.n as u64) as u32;
        at(j)..at(j + 1)
    }

    /// The pixels of strip `j`, as indices into the image's row-major arrays.
    pub fn pixels(&self, j: usize) -> Range<usize> {
        let w = self.width as usize;
        let r = self.rows(j);
        r.start as usize * w..r.end as usize * w
    }

    /// Every strip's count and offset in values of `per_pixel` numbers a pixel, as
    /// MPI's counts.
    pub fn counts(&self, per_pixel: usize) -> Result<(Vec<Count>, Vec<Count>), MpiError> {
        let mut counts = Vec::with_capacity(self.n);
        let mut displs = Vec::with_capacity(self.n);
        for j in 0..self.n {
            let p = self.pixels(j);
            counts.push(mpi_count(p.len() * per_pixel, "image strip")?);
            displs.push(mpi_count(p.start * per_pixel, "image strip")?);
        }
        Ok((counts, displs))
    }
}

/// `v` as an MPI count, which is 32-bit.
pub fn mpi_count(v: usize, what: &'static str) -> Result<Count, MpiError> {
    Count::try_from(v).map_err(|_| MpiError::Count { what, count: v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_tile_the_rows_in_order() {
        for (h, n) in [(700, 1), (700, 3), (7, 4), (2, 5), (1, 1)] {
            let s = Strips::new(3, h, n);
            assert_eq!(s.rows(0).start, 0);
            assert_eq!(s.rows(n - 1).end, h);
            for j in 1..n {
                assert_eq!(s.rows(j - 1).end, s.rows(j).start);
                let d = s.rows(j).len() as i64 - s.rows(j - 1).len() as i64;
                assert!(d.abs() <= 1, "heights differ by at most one row");
            }
            let (c, d) = s.counts(3).unwrap();
            let total: usize = c.iter().map(|&v| v as usize).sum();
            assert_eq!(total, 3 * h as usize * 3);
            assert_eq!(d[0], 0);
        }
    }
}
