//! The histogram of a field over a colormap's mapped value `t` in `[0, 1]`, counted from
//! the bricks the renderer samples: what the viewer's opacity editor draws its curve
//! over (issue 16).
//!
//! Each unrefined cell counts once: the partition's blocks are disjoint and hold only
//! cells no finer level covers, so a block's interior samples (its brick without the
//! ghost layer) are exactly the cells to count. A cell is weighted by its volume, so
//! the bars say where the domain's volume is, whatever the refinement: a deep level of
//! tiny cells weighs what the region it refines weighs, not its number of cells. (Mass
//! would need a density field; volume works for every field.) Vertex-centred bricks
//! weigh each of a block's vertices by its share of the block's volume (the trapezoid
//! rule: halved per axis on the block's faces), so the weights again sum to the domain.
//!
//! `t` is computed as the compiled table computes it ([`Table::mapping`]) from the value
//! in the table's [`ValueSpace`], so a bin holds exactly the samples the renderer looks
//! up there. Values outside the range are the renderer's `t = 0` or `t = 1` ends; they
//! are kept apart (`below`, `above`) rather than piled into the end bins. On a log
//! scale values `<= 0` have no logarithm and are counted in no bin (`uncounted`), nor are
//! NaNs. Counts are integers per level (eighths of a cell, for the vertex rule), turned
//! into volumes at the end, so the result does not depend on how threads split the work.

use rayon::prelude::*;

use super::{Brick, Bricks};
use crate::optics::{Optics, ValueSpace};
use crate::partition::{Block, Partition};
use crate::{Centering, Error, Hierarchy, IBox, Result};

/// The most bins a histogram may have.
pub const MAX_BINS: usize = 1 << 16;

/// A field's volume over the mapped value `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    /// The volume (physical units) of the cells whose `t` falls in each of equal bins
    /// over `[0, 1]`, `t = 1` in the last.
    pub volume: Vec<f64>,
    /// The volume of cells below the range (`t < 0`: the renderer shows them as `t = 0`).
    pub below: f64,
    /// The volume of cells above the range (`t > 1`: shown as `t = 1`).
    pub above: f64,
    /// Samples counted in no bin: values `<= 0` on a log scale, and NaNs.
    pub uncounted: u64,
    /// Their volume.
    pub uncounted_volume: f64,
}

impl Histogram {
    /// The histogram of `bricks` (of a field of `h`, built over `part`) in `bins` bins
    /// over the mapped value of `optics`, which must be a colormap's table.
    pub fn count(
        h: &Hierarchy,
        part: &Partition,
        bricks: &Bricks,
        optics: &Optics,
        bins: usize,
    ) -> Result<Histogram> {
        if bins == 0 || bins > MAX_BINS {
            return Err(Error::InvalidSetting {
                setting: "histogram bins".into(),
                what: format!("must be in 1..={MAX_BINS}, got {bins}"),
            });
        }
        let Optics::Table(table) = optics else {
            return Err(Error::InvalidSetting {
                setting: "transfer_function".into(),
                what: "a histogram over t needs a colormap transfer function".into(),
            });
        };
        if bricks.all().len() != part.blocks().len() {
            return Err(Error::InvalidSetting {
                setting: "histogram bricks".into(),
                what: format!(
                    "{} bricks for {} blocks: built over another partition",
                    bricks.all().len(),
                    part.blocks().len()
                ),
            });
        }
        let (lo, inv_span) = table.mapping();
        let map = Mapping {
            space: optics.value_space(),
            lo,
            inv_span,
            bins,
        };
        let levels = h.levels().len();
        let counts = part
            .blocks()
            .par_iter()
            .enumerate()
            .fold(
                || Counts::new(levels, bins),
                |mut c, (i, b)| {
                    c.block(b, bricks.get(i), bricks.centering(), &map);
                    c
                },
            )
            .reduce(|| Counts::new(levels, bins), Counts::merge);
        let units: Vec<f64> = h
            .levels()
            .iter()
            .map(|l| l.dx().iter().product::<f64>() / f64::from(Counts::UNIT))
            .collect();
        let volume = |per_level: &dyn Fn(usize) -> u64| -> f64 {
            (0..levels).map(|l| per_level(l) as f64 * units[l]).sum()
        };
        Ok(Histogram {
            volume: (0..bins)
                .map(|k| volume(&|l| counts.bins[l * bins + k]))
                .collect(),
            below: volume(&|l| counts.below[l]),
            above: volume(&|l| counts.above[l]),
            uncounted: counts.uncounted_samples,
            uncounted_volume: volume(&|l| counts.uncounted[l]),
        })
    }

    /// The volume in the bins (the range's part of the domain).
    pub fn in_range(&self) -> f64 {
        self.volume.iter().sum()
    }
}

/// Value to bin, as the compiled table maps values.
struct Mapping {
    space: ValueSpace,
    lo: f32,
    inv_span: f32,
    bins: usize,
}

/// Where a sample goes.
enum Bin {
    In(usize),
    Below,
    Above,
    Uncounted,
}

impl Mapping {
    fn bin(&self, v: f32) -> Bin {
        if v.is_nan() || (self.space == ValueSpace::Log10 && v <= 0.0) {
            return Bin::Uncounted;
        }
        // The table's own f32 operations (`Table::position`), so that bin edges fall
        // where the renderer's look-ups do.
        let t = (self.space.map(v) - self.lo) * self.inv_span;
        if t < 0.0 {
            Bin::Below
        } else if t > 1.0 {
            Bin::Above
        } else {
            Bin::In(((t * self.bins as f32) as usize).min(self.bins - 1))
        }
    }
}

/// Weights per level in eighths of a cell, so that vertex shares are integers.
struct Counts {
    bins: Vec<u64>,
    below: Vec<u64>,
    above: Vec<u64>,
    uncounted: Vec<u64>,
    uncounted_samples: u64,
    nbins: usize,
}

impl Counts {
    /// Weight of a whole cell.
    const UNIT: u32 = 8;

    fn new(levels: usize, nbins: usize) -> Counts {
        Counts {
            bins: vec![0; levels * nbins],
            below: vec![0; levels],
            above: vec![0; levels],
            uncounted: vec![0; levels],
            uncounted_samples: 0,
            nbins,
        }
    }

    fn merge(mut self, o: Counts) -> Counts {
        let add = |a: &mut Vec<u64>, b: &[u64]| a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        add(&mut self.bins, &o.bins);
        add(&mut self.below, &o.below);
        add(&mut self.above, &o.above);
        add(&mut self.uncounted, &o.uncounted);
        self.uncounted_samples += o.uncounted_samples;
        self
    }

    fn add(&mut self, level: usize, v: f32, weight: u64, map: &Mapping) {
        match map.bin(v) {
            Bin::In(k) => self.bins[level * self.nbins + k] += weight,
            Bin::Below => self.below[level] += weight,
            Bin::Above => self.above[level] += weight,
            Bin::Uncounted => {
                self.uncounted[level] += weight;
                self.uncounted_samples += 1;
            }
        }
    }

    /// Count block `b`'s own samples in its brick.
    fn block(&mut self, b: &Block, brick: &Brick, centering: Centering, map: &Mapping) {
        let l = b.level as usize;
        // The samples a block owns: its cells, or its vertices (the brick's whole box).
        let own = match centering {
            Centering::Cell => b.bx,
            Centering::Vertex => IBox::new(b.bx.lo, b.bx.hi.map(|v| v + 1)),
        };
        let unit = u64::from(Counts::UNIT);
        for k in own.lo[2]..own.hi[2] {
            for j in own.lo[1]..own.hi[1] {
                let row = brick.samples.linear_index([own.lo[0], j, k]);
                for (n, i) in (own.lo[0]..own.hi[0]).enumerate() {
                    let weight = match centering {
                        Centering::Cell => unit,
                        Centering::Vertex => unit >> faces(&own, [i, j, k]),
                    };
                    self.add(l, brick.values[row + n], weight, map);
                }
            }
        }
    }
}

/// On how many axes vertex `v` lies on a face of the vertex box `own`: each halves its
/// share of the block's volume.
fn faces(own: &IBox, v: [i64; 3]) -> u32 {
    (0..3)
        .filter(|&a| v[a] == own.lo[a] || v[a] == own.hi[a] - 1)
        .count() as u32
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::hierarchy::{Geometry, HierarchyDesc};
    use crate::optics::Scale;
    use crate::render::CpuRenderer;
    use crate::testing::{AnalyticFn, analytic_hierarchy, random_desc};

    /// A unit cube of 4³ cells, its corner octant [0, 0.5)³ refined by 2: 56 coarse
    /// cells of volume 1/64 left unrefined, 64 fine cells of 1/512.
    fn two_levels(f: AnalyticFn) -> CpuRenderer {
        let desc = HierarchyDesc {
            origin: "two levels".into(),
            geometry: Geometry {
                prob_lo: [0.0; 3],
                prob_hi: [1.0; 3],
                domain: IBox::new([0; 3], [4; 3]),
            },
            ratios: vec![[2; 3]],
            patches: vec![
                vec![IBox::new([0; 3], [4; 3])],
                vec![IBox::new([0; 3], [4; 3])],
            ],
            fields: vec!["f".into()],
            centering: Centering::Cell,
            time: 0.0,
        };
        let h = analytic_hierarchy(desc, vec![f]).unwrap();
        CpuRenderer::new(&h, "f").unwrap()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn cells_count_by_volume_and_refined_cells_once() {
        // 1 on the coarse level, 2 on the fine: t = 1/4 and 1/2 over [0, 4].
        let r = two_levels(Arc::new(|_, l| l as f64 + 1.0));
        let hist = r
            .histogram("f", Scale::Linear, Some([0.0, 4.0]), 4)
            .unwrap();
        let expected = [0.0, 56.0 / 64.0, 64.0 / 512.0, 0.0];
        for (got, want) in hist.volume.iter().zip(expected) {
            assert!(close(*got, want), "{:?}", hist.volume);
        }
        assert_eq!((hist.below, hist.above, hist.uncounted), (0.0, 0.0, 0));
        assert!(close(hist.in_range(), 1.0));
    }

    #[test]
    fn a_log_scale_counts_no_value_at_or_below_zero() {
        // x − 1/2: the fine cells (x < 1/2) and the coarse columns x = 1/8, 3/8 are
        // negative; the columns at 5/8 and 3/8 + 1/2 hold 1/8 and 3/8.
        let r = two_levels(Arc::new(|x, _| x[0] - 0.5));
        let hist = r.histogram("f", Scale::Log, Some([0.1, 1.0]), 10).unwrap();
        // log10(1.25) = 0.097 and 1 + log10(0.375) = 0.574.
        assert!(close(hist.volume[0], 16.0 / 64.0), "{:?}", hist.volume);
        assert!(close(hist.volume[5], 16.0 / 64.0), "{:?}", hist.volume);
        assert!(close(hist.in_range(), 0.5));
        assert_eq!(hist.uncounted, 64 + 24);
        assert!(close(hist.uncounted_volume, 0.5));
        // On a linear scale they are values like any other: below a range above them.
        let hist = r
            .histogram("f", Scale::Linear, Some([0.2, 0.3]), 10)
            .unwrap();
        assert_eq!(hist.uncounted, 0);
        assert!(
            close(hist.below, 0.75) && close(hist.above, 0.25),
            "{hist:?}"
        );
        assert!(close(hist.in_range(), 0.0));
    }

    #[test]
    fn each_level_weighs_its_unrefined_volume() {
        for seed in 0..40 {
            for centering in [Centering::Cell, Centering::Vertex] {
                let mut d = random_desc(seed, 4, centering);
                d.fields = vec!["level".into()];
                let h = analytic_hierarchy(d, vec![Arc::new(|_, l| l as f64)]).unwrap();
                let r = CpuRenderer::new(&h, "level").unwrap();
                let n = h.levels().len();
                let range = [-0.5, n as f64 - 0.5];
                let hist = r.histogram("level", Scale::Linear, Some(range), n).unwrap();
                let domain: f64 = h.geometry().extent().iter().product();
                let total = hist.in_range() + hist.below + hist.above + hist.uncounted_volume;
                assert!(
                    (total - domain).abs() < 1e-9 * domain,
                    "seed {seed}: {hist:?}"
                );
                if centering == Centering::Vertex {
                    // Dangling vertices take the coarser level's value: only the total holds.
                    continue;
                }
                // Each finer cell covers 1/r³ of a coarser one: what a level leaves
                // unrefined is its volume less the next level's.
                let volume = |l: usize| {
                    h.levels().get(l).map_or(0.0, |lev| {
                        lev.num_cells() as f64 * lev.dx().iter().product::<f64>()
                    })
                };
                for l in 0..n {
                    let want = volume(l) - volume(l + 1);
                    let got = hist.volume[l];
                    assert!((got - want).abs() < 1e-9 * domain, "seed {seed} level {l}");
                }
            }
        }
    }

    #[test]
    fn bins_are_checked_and_a_projection_has_no_t() {
        let r = two_levels(Arc::new(|_, _| 1.0));
        for bins in [0, MAX_BINS + 1] {
            let e = r.histogram("f", Scale::Linear, None, bins).unwrap_err();
            assert!(e.to_string().contains("histogram bins"), "{e}");
        }
        assert!(r.histogram("g", Scale::Linear, None, 8).is_err());
        let bricks = r.field_bricks(0, ValueSpace::Linear).unwrap();
        let e = Histogram::count(r.hierarchy(), r.partition(), bricks, &Optics::Projection, 8);
        assert!(e.unwrap_err().to_string().contains("colormap"));
    }
}
