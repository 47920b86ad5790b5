//! `BrickStore`: a field's bricks made on demand from the lazy field sources, region by
//! region, through the byte-counted cache; the value-free summaries (box, range,
//! macrocells) of every block, which classification and the transfer function's range
//! need; and what was read.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use rayon::prelude::*;

use super::Share;
use super::cache::{ByteLru, Entry, Key};
use crate::brick::{Brick, Bricks, LevelData, MacroGrid, block_brick};
use crate::hierarchy::BoxIndex;
use crate::optics::ValueSpace;
use crate::partition::Partition;
use crate::render::regions::{Regions, block_costs};
use crate::{Centering, Hierarchy, IBox, Result};

/// A patch's field values, read.
type Read = ((usize, usize), Arc<Vec<f32>>);

/// The ghost layer of every brick (trilinear sampling needs one; nearest reads none).
const GHOST: i64 = 1;

/// Bricks made on demand under a memory budget.
#[derive(Debug)]
pub(in crate::render) struct BrickStore {
    budget: u64,
    share: Option<Share>,
    index: Arc<Vec<BoxIndex>>,
    cache: Mutex<ByteLru>,
    bytes_read: AtomicU64,
    /// Per (field, level, patch) read so far: its finite values' `[min, max]`, so that a
    /// field's range needs no second pass over what the summaries read.
    ranges: Mutex<HashMap<(usize, usize, usize), [f64; 2]>>,
    /// Per block: its brick's samples (the cost of a region, per field).
    costs: Vec<u64>,
    /// The regions of a frame of one brick set per block, and of two.
    plans: [OnceLock<Regions>; 2],
}

impl BrickStore {
    pub(in crate::render) fn new(
        h: &Hierarchy,
        part: &Partition,
        budget: u64,
        share: Option<Share>,
    ) -> BrickStore {
        BrickStore {
            budget,
            share,
            index: LevelData::indexes(h),
            cache: Mutex::new(ByteLru::new()),
            bytes_read: AtomicU64::new(0),
            ranges: Mutex::new(HashMap::new()),
            costs: block_costs(h, part),
            plans: Default::default(),
        }
    }

    /// The budget in bytes.
    pub(in crate::render) fn budget(&self) -> u64 {
        self.budget
    }

    /// The share of the domain this process draws, if it draws one.
    pub(in crate::render) fn share(&self) -> Option<&Share> {
        self.share.as_ref()
    }

    /// Bytes of field data read from the sources so far.
    pub(in crate::render) fn bytes_read(&self) -> u64 {
        self.bytes_read.load(Ordering::Relaxed)
    }

    /// (bytes held now, most bytes held at once) by the cache.
    pub(in crate::render) fn resident(&self) -> (u64, u64) {
        let c = self.cache.lock().expect("cache lock");
        (c.bytes(), c.peak())
    }

    /// The regions a frame is drawn in, for `sets` brick sets per block: subtrees whose
    /// bricks take at most a quarter of the budget, so that a region's bricks, the
    /// patches they are made from and what the cache keeps fit in it together.
    /// Made once for each number of sets (one field, or the physical model's two).
    pub(in crate::render) fn regions(&self, part: &Partition, sets: u64) -> &Regions {
        let plan = &self.plans[usize::from(sets > 1)];
        plan.get_or_init(|| {
            let bytes: Vec<u64> = self
                .costs
                .iter()
                .map(|&c| c.saturating_mul(4 * sets))
                .collect();
            Regions::at_most(part, &bytes, self.budget / 4)
        })
    }

    /// Blocks this process draws (every block, or its share's).
    pub(in crate::render) fn owned(&self, part: &Partition) -> Vec<bool> {
        match &self.share {
            None => vec![true; part.blocks().len()],
            Some(s) => {
                let mut owned = vec![false; part.blocks().len()];
                for &r in &s.owned {
                    for &b in s.regions.blocks(r) {
                        owned[b as usize] = true;
                    }
                }
                owned
            }
        }
    }

    /// The summaries of field `field`'s bricks, linear and `log10`, with the field's
    /// data range (over the patches this process reads, then `Share::range`): made
    /// region by region under the budget, keeping no brick.
    pub(in crate::render) fn summaries(
        &self,
        h: &Hierarchy,
        part: &Partition,
        field: usize,
    ) -> Result<[Bricks; 2]> {
        let owned = self.owned(part);
        let blank = |i: usize| {
            let b = &part.blocks()[i];
            Arc::new(placeholder(h, b.bx))
        };
        let mut linear: Vec<Arc<Brick>> = (0..part.blocks().len()).map(blank).collect();
        let mut log = linear.clone();
        let regions = self.regions(part, 1);
        for r in 0..regions.len() {
            let blocks: Vec<u32> = regions
                .blocks(r)
                .iter()
                .copied()
                .filter(|&b| owned[b as usize])
                .collect();
            if blocks.is_empty() {
                continue;
            }
            let built = self.build(h, part, field, &blocks)?;
            let summaries: Vec<(Brick, Brick)> = built
                .par_iter()
                .map(|b| (b.summary(), b.mapped(ValueSpace::Log10).summary()))
                .collect();
            for (&b, (lin, lg)) in blocks.iter().zip(summaries) {
                linear[b as usize] = Arc::new(lin);
                log[b as usize] = Arc::new(lg);
            }
        }
        let range = self.data_range(h, part, field)?;
        let make = |bricks| Bricks::from_shared(bricks, GHOST, h.centering(), range);
        Ok([make(linear), make(log)])
    }

    /// Smallest and largest finite value of field `field` over the patches this process
    /// reads (all, or those meeting its share), through `Share::range`: from the ranges
    /// of the patches read so far, reading the others one at a time per thread.
    fn data_range(&self, h: &Hierarchy, part: &Partition, field: usize) -> Result<[f64; 2]> {
        let bounds: Option<Vec<([f64; 3], [f64; 3])>> = self
            .share
            .as_ref()
            .map(|s| s.owned.iter().map(|&r| s.regions.bounds(r)).collect());
        let (prob_lo, _) = part.domain_bounds();
        let meets = |l: usize, bx: &IBox| match &bounds {
            None => true,
            Some(b) => {
                let dx = part.level_dx()[l];
                b.iter().any(|(lo, hi)| {
                    (0..3).all(|a| {
                        let plo = prob_lo[a] + bx.lo[a] as f64 * dx[a];
                        let phi = prob_lo[a] + bx.hi[a] as f64 * dx[a];
                        plo < hi[a] && phi > lo[a]
                    })
                })
            }
        };
        let mut jobs: Vec<(usize, usize)> = Vec::new();
        for (l, lev) in h.levels().iter().enumerate() {
            for (p, patch) in lev.patches().iter().enumerate() {
                if meets(l, &patch.bx) {
                    jobs.push((l, p));
                }
            }
        }
        let local = jobs
            .par_iter()
            .map(|&(l, p)| {
                let known = self
                    .ranges
                    .lock()
                    .expect("ranges lock")
                    .get(&(field, l, p))
                    .copied();
                match known {
                    Some(r) => Ok(r),
                    None => {
                        self.read(h, field, l, p)?;
                        let ranges = self.ranges.lock().expect("ranges lock");
                        Ok::<_, crate::Error>(ranges[&(field, l, p)])
                    }
                }
            })
            .try_reduce(
                || [f64::INFINITY, f64::NEG_INFINITY],
                |a, b| Ok([a[0].min(b[0]), a[1].max(b[1])]),
            )?;
        match &self.share {
            Some(s) => (s.range)(local),
            None => Ok(local),
        }
    }

    /// Read field `field` of a patch from its source, counting the bytes.
    fn read(&self, h: &Hierarchy, field: usize, l: usize, p: usize) -> Result<Vec<f32>> {
        let a = h.read_field_native(l, p, field)?;
        let width = match a {
            crate::FieldArray::F32(_) => 4,
            crate::FieldArray::F64(_) => 8,
        };
        self.bytes_read
            .fetch_add((a.len() * width) as u64, Ordering::Relaxed);
        let values = a.into_f32();
        let range = values
            .iter()
            .filter(|x| x.is_finite())
            .fold([f64::INFINITY, f64::NEG_INFINITY], |r, &x| {
                [r[0].min(x as f64), r[1].max(x as f64)]
            });
        self.ranges
            .lock()
            .expect("ranges lock")
            .insert((field, l, p), range);
        Ok(values)
    }

    /// The bricks of `blocks` for field `field` in `space`, from the cache or made now
    /// (the cache shrunk first to leave room for them and the patches they need).
    pub(in crate::render) fn bricks(
        &self,
        h: &Hierarchy,
        part: &Partition,
        (field, space): (usize, ValueSpace),
        blocks: &[u32],
    ) -> Result<Vec<(u32, Arc<Brick>)>> {
        let key = |block| Key::Brick {
            field,
            space,
            block,
        };
        let mut out = Vec::with_capacity(blocks.len());
        let mut missing = Vec::new();
        {
            let mut cache = self.cache.lock().expect("cache lock");
            for &b in blocks {
                match cache.get(&key(b)) {
                    Some(Entry::Brick(x)) => out.push((b, x)),
                    _ => missing.push(b),
                }
            }
        }
        if missing.is_empty() {
            return Ok(out);
        }
        let built = self.build(h, part, field, &missing)?;
        let built: Vec<Arc<Brick>> = built
            .into_par_iter()
            .map(|b| match space {
                ValueSpace::Linear => Arc::new(b),
                _ => Arc::new(b.mapped(space)),
            })
            .collect();
        let mut cache = self.cache.lock().expect("cache lock");
        for (&b, brick) in missing.iter().zip(built) {
            cache.insert(key(b), Entry::Brick(brick.clone()));
            out.push((b, brick));
        }
        Ok(out)
    }

    /// Make the linear bricks of `blocks` from their patches (cached, or read now and
    /// cached), after shrinking the cache to leave room for what this adds.
    fn build(
        &self,
        h: &Hierarchy,
        part: &Partition,
        field: usize,
        blocks: &[u32],
    ) -> Result<Vec<Brick>> {
        let needed: HashSet<(usize, usize)> = blocks
            .par_iter()
            .map(|&b| LevelData::needed(h, &self.index, &part.blocks()[b as usize], GHOST))
            .flatten_iter()
            .collect();
        let patch_key = |(level, patch): (usize, usize)| Key::Patch {
            field,
            level,
            patch,
        };
        let empty = Arc::new(Vec::new());
        let mut table: Vec<Vec<Arc<Vec<f32>>>> = h
            .levels()
            .iter()
            .map(|lev| vec![empty.clone(); lev.patches().len()])
            .collect();
        let mut to_read = Vec::new();
        {
            let mut cache = self.cache.lock().expect("cache lock");
            for &lp in &needed {
                match cache.get(&patch_key(lp)) {
                    Some(Entry::Patch(v)) => table[lp.0][lp.1] = v,
                    _ => to_read.push(lp),
                }
            }
            let samples = |&(l, p): &(usize, usize)| {
                h.centering()
                    .num_samples(&h.levels()[l].patches()[p].bx)
                    .unwrap_or(0)
            };
            let adding = 4
                * (to_read.iter().map(samples).sum::<u64>()
                    + blocks.iter().map(|&b| self.costs[b as usize]).sum::<u64>());
            cache.shrink_to(self.budget.saturating_sub(adding));
        }
        let read: Vec<Read> = to_read
            .par_iter()
            .map(|&(l, p)| Ok(((l, p), Arc::new(self.read(h, field, l, p)?))))
            .collect::<Result<_>>()?;
        {
            let mut cache = self.cache.lock().expect("cache lock");
            for (lp, v) in read {
                cache.insert(patch_key(lp), Entry::Patch(v.clone()));
                table[lp.0][lp.1] = v;
            }
        }
        let data = LevelData::partial(h, self.index.clone(), table);
        Ok(blocks
            .par_iter()
            .map(|&b| block_brick(&data, &part.blocks()[b as usize], GHOST))
            .collect())
    }
}

/// The summary of a block this process does not draw: its sample box and an empty,
/// invisible-looking range (never sampled: traversals skip blocks outside the share).
fn placeholder(h: &Hierarchy, bx: IBox) -> Brick {
    let samples = match h.centering() {
        Centering::Cell => bx.grow(GHOST),
        Centering::Vertex => IBox::new(bx.lo, bx.hi.map(|v| v + 1)),
    };
    Brick {
        samples,
        values: Vec::new(),
        min: 0.0,
        max: 0.0,
        macros: MacroGrid {
            dims: [0; 3],
            ranges: Vec::new(),
        },
    }
}
