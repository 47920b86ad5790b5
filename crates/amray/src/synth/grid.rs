//! Filling an x-fastest array over the points of an index box in parallel: the one loop
//! that both flagging and the field source spend their time in.

use rayon::prelude::*;

/// `f(index)` for every index of the `lo .. lo + dims` lattice, x fastest. Planes of
/// constant z are filled in parallel; each value depends only on its index, so the
/// result does not depend on the thread count.
pub fn fill<T, F>(lo: [i64; 3], dims: [i64; 3], f: F) -> Vec<T>
where
    T: Send + Copy + Default,
    F: Fn([i64; 3]) -> T + Sync,
{
    fill_rows(lo, dims, |start, row: &mut [T]| {
        for (i, v) in row.iter_mut().enumerate() {
            *v = f([start[0] + i as i64, start[1], start[2]]);
        }
    })
}

/// Like [`fill`], but `f(start, row)` fills a whole x-row starting at index `start`
/// at once, for callers that can reuse work along a row.
pub fn fill_rows<T, F>(lo: [i64; 3], dims: [i64; 3], f: F) -> Vec<T>
where
    T: Send + Copy + Default,
    F: Fn([i64; 3], &mut [T]) + Sync,
{
    let [nx, ny, nz] = dims.map(|n| n.max(0) as usize);
    let plane = nx * ny;
    let mut out = vec![T::default(); plane * nz];
    if plane == 0 {
        return out;
    }
    // Small patches are better left whole to one thread: rayon already runs patches in
    // parallel, and splitting them only adds overhead.
    let min_planes = (4096 / plane).max(1);
    out.par_chunks_mut(plane)
        .with_min_len(min_planes)
        .enumerate()
        .for_each(|(k, slab)| {
            for (j, row) in slab.chunks_mut(nx).enumerate() {
                f([lo[0], lo[1] + j as i64, lo[2] + k as i64], row);
            }
        });
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn fills_x_fastest() {
        let v = super::fill([1, 2, 3], [2, 3, 2], |p| p);
        assert_eq!(v.len(), 12);
        assert_eq!(v[0], [1, 2, 3]);
        assert_eq!(v[1], [2, 2, 3]);
        assert_eq!(v[2], [1, 3, 3]);
        assert_eq!(v[6], [1, 2, 4]);
        let w = super::fill_rows([1, 2, 3], [2, 3, 2], |s, row: &mut [[i64; 3]]| {
            row.iter_mut()
                .enumerate()
                .for_each(|(i, v)| *v = [s[0] + i as i64, s[1], s[2]])
        });
        assert_eq!(v, w);
    }
}
