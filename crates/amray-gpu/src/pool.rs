//! The device brick pool under a budget ([`GpuOptions::device_budget`]): fixed-size brick
//! arrays allocated once, and [`BrickPool`], the host's book of which block's brick sits
//! where in them, placing a region's bricks first fit and evicting the least recently
//! used bricks of other regions to make room.
//!
//! Bricks are of many odd sizes (6 to 30 samples a side on the presets), so the pool is
//! a free list per binding, not fixed slots: fixed slots of the largest brick's size
//! would hold a fraction of what the budget allows. Fragmentation is bounded by the
//! region size: a frame's regions each cost at most half the pool, so that evicting the
//! other regions always leaves room, and when holes are too scattered for a brick the
//! pool is emptied and the region placed again from the start (`place`).
//!
//! [`GpuOptions::device_budget`]: crate::GpuOptions::device_budget

use std::collections::BTreeMap;

use crate::layout::Place;
use crate::storage::{LAYER_ROWS, ROW, Storage, TextureShape};

/// Words of brick storage an array may have so that its allocation (rounded up by
/// buffers to 16 bytes, by textures to whole rows or layers) takes at most `bytes`.
pub(crate) fn fit_words(storage: Storage, shape: TextureShape, bytes: u64) -> u64 {
    let words = bytes / 4;
    match storage {
        Storage::Buffer => words / 4 * 4,
        Storage::Texture => {
            let layer = 1u64 << shape.layer_shift;
            let fitted = if words >= layer {
                words / layer * layer
            } else {
                words / ROW as u64 * ROW as u64
            };
            fitted.min(shape.capacity())
        }
    }
}

/// The words of each array of a pool of at most `bytes`: as few arrays as bindings of
/// `binding_words` allow (at most `max_arrays`), the bytes divided evenly. Not more
/// arrays to hold what rounding leaves: a brick read that must choose its binding costs
/// the shader far more (twice the frame time on lavapipe, bench/gpu_budget.md) than
/// the rounding, which [`layer_rows`] keeps small.
pub(crate) fn split(
    storage: Storage,
    shape: TextureShape,
    bytes: u64,
    binding_words: u64,
    max_arrays: usize,
) -> Vec<u64> {
    let arrays = (bytes / 4)
        .div_ceil(binding_words.max(1))
        .clamp(1, max_arrays.max(1) as u64);
    let words = fit_words(storage, shape, bytes / arrays).min(binding_words);
    vec![words; arrays as usize]
}

/// Rows per texture layer for a pool of `budget` bytes in textures of at most
/// `max_layers` layers: the fewest (a power of two from 16 to [`LAYER_ROWS`]) with
/// which one texture holds the budget, so that rounding the pool down to whole layers
/// loses less than a layer, at most 1/1024 of the budget (2048 layers, as lavapipe and
/// an H100 allow) or 128 KiB.
pub(crate) fn layer_rows(budget: u64, max_layers: u32) -> u32 {
    let mut rows = 16;
    while rows < LAYER_ROWS && budget > max_layers as u64 * rows as u64 * ROW as u64 * 4 {
        rows *= 2;
    }
    rows
}

/// Where each block's brick is in the pool's arrays, what is free, and when each brick
/// was last used.
#[derive(Debug)]
pub(crate) struct BrickPool {
    /// Per array (binding): free runs, offset to length, in words.
    free: Vec<BTreeMap<u64, u64>>,
    /// Per block: its place and length, if resident.
    slots: Vec<Option<(Place, u64)>>,
    /// Per block: the region count when it was last used.
    used: Vec<u64>,
    clock: u64,
    /// Bricks evicted so far.
    pub evictions: u64,
}

impl BrickPool {
    /// An empty pool of arrays of `lens` words, for `blocks` blocks.
    pub fn new(lens: &[u64], blocks: usize) -> BrickPool {
        BrickPool {
            free: lens
                .iter()
                .map(|&l| BTreeMap::from_iter((l > 0).then_some((0, l))))
                .collect(),
            slots: vec![None; blocks],
            used: vec![0; blocks],
            clock: 0,
            evictions: 0,
        }
    }

    /// Where block `b`'s brick is, if resident.
    pub fn place_of(&self, b: u32) -> Option<Place> {
        self.slots[b as usize].map(|(p, _)| p)
    }

    /// Make room for the bricks of `blocks` (`words` per block, indexed by block) and
    /// mark them used: those resident stay where they are, the others are placed,
    /// evicting the least recently used bricks of other blocks. The blocks whose bricks
    /// must be uploaded, or `None` when they cannot all be held at once.
    pub fn place(&mut self, blocks: &[u32], words: &[u64]) -> Option<Vec<u32>> {
        self.clock += 1;
        let now = self.clock;
        for &b in blocks {
            self.used[b as usize] = now;
        }
        let missing: Vec<u32> = blocks
            .iter()
            .copied()
            .filter(|&b| self.slots[b as usize].is_none())
            .collect();
        if self.place_all(&missing, words, now) {
            return Some(missing);
        }
        // Holes too scattered: start again from an empty pool.
        for b in 0..self.slots.len() {
            self.evict(b as u32);
        }
        self.place_all(blocks, words, now).then(|| blocks.to_vec())
    }

    /// Place every block of `missing`, evicting bricks not used at `now`, least recently
    /// used first; false when even that leaves no room.
    fn place_all(&mut self, missing: &[u32], words: &[u64], now: u64) -> bool {
        let mut victims: Option<std::vec::IntoIter<u32>> = None;
        for &b in missing {
            let need = words[b as usize];
            loop {
                if let Some(place) = self.alloc(need) {
                    self.slots[b as usize] = Some((place, need));
                    break;
                }
                let queue = victims.get_or_insert_with(|| {
                    let mut v: Vec<u32> = (0..self.slots.len() as u32)
                        .filter(|&v| {
                            self.slots[v as usize].is_some() && self.used[v as usize] < now
                        })
                        .collect();
                    v.sort_by_key(|&v| (self.used[v as usize], v));
                    v.into_iter()
                });
                match queue.next() {
                    Some(v) => self.evict(v),
                    None => return false,
                }
            }
        }
        true
    }

    /// The first free run of at least `need` words, taken from its start.
    fn alloc(&mut self, need: u64) -> Option<Place> {
        for (chunk, free) in self.free.iter_mut().enumerate() {
            let found = free
                .iter()
                .find(|&(_, &len)| len >= need)
                .map(|(&o, &l)| (o, l));
            if let Some((offset, len)) = found {
                free.remove(&offset);
                if len > need {
                    free.insert(offset + need, len - need);
                }
                return Some(Place {
                    chunk: chunk as u32,
                    offset,
                });
            }
        }
        None
    }

    /// Free block `b`'s brick, merging its run with free neighbours.
    fn evict(&mut self, b: u32) {
        let Some((place, len)) = self.slots[b as usize].take() else {
            return;
        };
        self.evictions += 1;
        let free = &mut self.free[place.chunk as usize];
        let (mut offset, mut len) = (place.offset, len);
        if let Some((&o, &l)) = free.range(..offset).next_back()
            && o + l == offset
        {
            free.remove(&o);
            offset = o;
            len += l;
        }
        if let Some(l) = free.remove(&(offset + len)) {
            len += l;
        }
        free.insert(offset, len);
    }
}

#[cfg(test)]
mod tests {
    use super::BrickPool;

    /// Resident words never overlap and stay inside their arrays.
    fn check_disjoint(pool: &BrickPool, lens: &[u64]) {
        let mut runs: Vec<(u32, u64, u64)> = pool
            .slots
            .iter()
            .flatten()
            .map(|(p, l)| (p.chunk, p.offset, *l))
            .collect();
        runs.sort();
        for w in runs.windows(2) {
            if w[0].0 == w[1].0 {
                assert!(w[0].1 + w[0].2 <= w[1].1, "overlap {w:?}");
            }
        }
        for (c, o, l) in runs {
            assert!(o + l <= lens[c as usize]);
        }
    }

    #[test]
    fn a_pool_split_over_arrays_stays_within_its_bytes() {
        use super::{ROW, layer_rows, split};
        use crate::storage::{Storage, TextureShape};
        let limits = wgpu::Limits::default();
        let budget = 5_803_987u64;
        let rows = layer_rows(budget, limits.max_texture_array_layers);
        assert_eq!(rows, 16, "{} layers", limits.max_texture_array_layers);
        let shape = TextureShape::new(&limits, Some(rows));
        let layer = (1u64 << shape.layer_shift) * 4;
        let lens = split(Storage::Texture, shape, budget, u64::MAX / 8, 4);
        assert_eq!(lens.len(), 1);
        assert!(
            lens[0] * 4 <= budget && budget - lens[0] * 4 < layer,
            "{lens:?}"
        );
        // Below a layer, whole rows.
        let lens = split(
            Storage::Texture,
            shape,
            3 * ROW as u64 * 4 + 5,
            u64::MAX / 8,
            4,
        );
        assert_eq!(lens, vec![3 * ROW as u64]);
        // As many arrays as the bindings' size needs, at most `max_arrays`.
        assert_eq!(split(Storage::Buffer, shape, 1000, 100, 4), vec![80; 3]);
        assert_eq!(split(Storage::Buffer, shape, 1000, 40, 3), vec![40; 3]);
        // Budgets beyond one texture of 16-row layers take taller layers.
        assert_eq!(layer_rows(1 << 40, 2048), 256);
        assert_eq!(layer_rows(300 << 20, 2048), 32);
    }

    #[test]
    fn places_evict_the_least_recently_used_first() {
        let words = vec![4u64; 6];
        let mut pool = BrickPool::new(&[12], 6);
        assert_eq!(pool.place(&[0, 1], &words), Some(vec![0, 1]));
        assert_eq!(pool.place(&[2], &words), Some(vec![2]));
        // 0 and 1 resident: nothing to upload.
        assert_eq!(pool.place(&[0, 1], &words), Some(vec![]));
        // Full: 3 evicts 2, the least recently used.
        assert_eq!(pool.place(&[3], &words), Some(vec![3]));
        assert!(pool.place_of(2).is_none());
        assert!(pool.place_of(0).is_some() && pool.place_of(1).is_some());
        assert_eq!(pool.evictions, 1);
        check_disjoint(&pool, &[12]);
    }

    #[test]
    fn scattered_holes_are_compacted_and_too_much_is_refused() {
        let mut words = vec![3u64; 5];
        words[4] = 6;
        let mut pool = BrickPool::new(&[9], 5);
        pool.place(&[0, 1, 2], &words).unwrap();
        // 6 words for 4 while 1 stays: 0 and 2 leave holes of 3 around it, so the pool
        // is emptied and 1 and 4 placed again.
        let up = pool.place(&[1, 4], &words).unwrap();
        assert_eq!(up, vec![1, 4]);
        check_disjoint(&pool, &[9]);
        assert_eq!(pool.place(&[0, 1, 2, 4], &words), None);
    }

    #[test]
    fn random_regions_never_overlap() {
        let mut state = 12345u64;
        let mut next = |n: u64| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) % n
        };
        let words: Vec<u64> = (0..200).map(|_| 1 + next(40)).collect();
        let mut pool = BrickPool::new(&[500, 300], 200);
        for _ in 0..300 {
            let mut region: Vec<u32> = (0..1 + next(12)).map(|_| next(200) as u32).collect();
            region.sort();
            region.dedup();
            let up = pool
                .place(&region, &words)
                .expect("a region of at most 480 words fits");
            for &b in &region {
                assert!(pool.place_of(b).is_some());
            }
            assert!(up.iter().all(|b| region.contains(b)));
            check_disjoint(&pool, &[500, 300]);
        }
    }
}
