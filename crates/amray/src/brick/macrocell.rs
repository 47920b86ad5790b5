//! Macrocells: the value range of every 8³ group of a brick's samples (plus the one
//! neighbour layer trilinear reconstruction reads), so that runs of samples inside a
//! block that the transfer function makes invisible can be skipped without sampling.

/// Samples per macrocell edge (a power of two: the index is a shift).
pub const MACRO_SHIFT: u32 = 3;

/// Value ranges of a brick's macrocells, x fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct MacroGrid {
    /// Macrocells along each axis.
    pub dims: [usize; 3],
    /// `[min, max]` per macrocell over samples `[m·8, m·8 + 9)` on each axis, i.e. every
    /// sample a nearest or trilinear look-up with lower corner in the macrocell reads.
    pub ranges: Vec<[f32; 2]>,
}

impl MacroGrid {
    /// The macrocells of samples `values` with `dims` per axis.
    pub fn build(values: &[f32], dims: [usize; 3]) -> MacroGrid {
        let m = 1usize << MACRO_SHIFT;
        let mdims = dims.map(|n| n.div_ceil(m).max(1));
        let mut ranges = vec![[f32::INFINITY, f32::NEG_INFINITY]; mdims[0] * mdims[1] * mdims[2]];
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let v = values[i + dims[0] * (j + dims[1] * k)];
                    // A sample on a macrocell's low face also belongs to the macrocell
                    // below, whose trilinear stencil reaches it.
                    for mk in owners(k, mdims[2]) {
                        for mj in owners(j, mdims[1]) {
                            for mi in owners(i, mdims[0]) {
                                let r = &mut ranges[mi + mdims[0] * (mj + mdims[1] * mk)];
                                r[0] = r[0].min(v);
                                r[1] = r[1].max(v);
                            }
                        }
                    }
                }
            }
        }
        MacroGrid {
            dims: mdims,
            ranges,
        }
    }
}

/// Macrocells along one axis whose extended range contains sample `i`.
fn owners(i: usize, n: usize) -> impl Iterator<Item = usize> {
    let m = i >> MACRO_SHIFT;
    let below = (i & ((1 << MACRO_SHIFT) - 1) == 0 && m > 0).then(|| m - 1);
    below.into_iter().chain((m < n).then_some(m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_the_trilinear_stencil() {
        let dims = [17, 9, 3];
        let values: Vec<f32> = (0..dims[0] * dims[1] * dims[2]).map(|i| i as f32).collect();
        let g = MacroGrid::build(&values, dims);
        assert_eq!(g.dims, [3, 2, 1]);
        // Macrocell (0,0,0) covers x 0..=8, y 0..=8, z 0..=2.
        let r = g.ranges[0];
        assert_eq!(r[0], 0.0);
        assert_eq!(r[1], values[8 + 17 * (8 + 9 * 2)]);
        // Sample x = 16 belongs to macrocells 1 and 2.
        let last = values[16 + 17 * (8 + 9 * 2)];
        assert_eq!(g.ranges[1][1], last);
        assert_eq!(g.ranges[2][1], last);
    }
}
