//! Building the levels top-down: flag each patch of level `l`, cluster its flags with
//! Berger–Rigoutsos, refine the boxes into level `l + 1`, and record how well it went.
//!
//! Clustering runs per parent patch (as Enzo does), so every child box lies inside one
//! parent and proper nesting holds by construction; the flagging margin keeps children
//! one cell away from the uncovered parts of the parent level as well.

use rayon::prelude::*;

use super::berger_rigoutsos::{ClusterParams, cluster};
use super::flagging::{Criteria, LevelFrame, exterior, flag_patch};
use super::model::Model;
use crate::IBox;
use crate::hierarchy::BoxIndex;

/// How one level is refined into the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelPlan {
    /// Refinement ratio to the next level (the same on every axis).
    pub ratio: i64,
    /// Blocking factor: flags are decided per cube of `blocking³` cells, from one
    /// model sample at the cube's centre, and boxes are made of whole cubes (AMReX's
    /// blocking factor). It divides flagging work by `blocking³`.
    pub blocking: i64,
    /// Which blocks of this level to refine.
    pub criteria: Criteria,
    /// Keep the next level one block away from the uncovered parts of this one (so
    /// that no coarse-fine boundary of level `l + 1` touches level `l - 1`). It also
    /// stops refinement in patches too thin to have an interior.
    pub margin: bool,
    /// How the flags are clustered into boxes (sizes in blocks).
    pub cluster: ClusterParams,
}

/// Everything needed to build a hierarchy's boxes.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Level 0 cells per axis; level 0 is one patch over the unit cube.
    pub root: i64,
    /// One entry per refinement, coarsest first.
    pub levels: Vec<LevelPlan>,
}

/// What refinement produced on one level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelReport {
    /// Patches on this level.
    pub patches: usize,
    /// Cells in those patches.
    pub cells: u64,
    /// Cells of this level flagged for refinement (whole blocks of the blocking
    /// factor; zero on the finest level).
    pub flagged: u64,
    /// Berger–Rigoutsos efficiency: flagged cells over the cells (of this level) that
    /// the next level's boxes cover. `None` on the finest level.
    pub efficiency: Option<f64>,
}

/// Per-level outcome of refinement, coarsest first.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RefinementReport {
    /// One entry per level of the hierarchy.
    pub levels: Vec<LevelReport>,
}

impl RefinementReport {
    /// Patches over all levels.
    pub fn total_patches(&self) -> usize {
        self.levels.iter().map(|l| l.patches).sum()
    }

    /// Cells over all levels.
    pub fn total_cells(&self) -> u64 {
        self.levels.iter().map(|l| l.cells).sum()
    }
}

impl std::fmt::Display for RefinementReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "level  patches       cells     flagged  efficiency")?;
        for (l, r) in self.levels.iter().enumerate() {
            let eff = r.efficiency.map_or("-".to_string(), |e| format!("{e:.3}"));
            writeln!(
                f,
                "{l:>5}  {:>7}  {:>10}  {:>10}  {eff:>10}",
                r.patches, r.cells, r.flagged
            )?;
        }
        write!(
            f,
            "total  {:>7}  {:>10}",
            self.total_patches(),
            self.total_cells()
        )
    }
}

/// The boxes of a built hierarchy.
#[derive(Clone, Debug)]
pub struct Built {
    /// Patch boxes per level.
    pub patches: Vec<Vec<IBox>>,
    /// Ratio from each level to the next (one fewer than levels).
    pub ratios: Vec<[i64; 3]>,
    /// Level 0's domain box.
    pub domain: IBox,
    /// What happened per level.
    pub report: RefinementReport,
}

/// Build at most `max_levels` levels (at least one) of `plan` for `model`. Refinement
/// stops early when a level flags nothing.
pub fn build(model: &Model, plan: &Plan, max_levels: usize) -> Built {
    let domain0 = IBox::new([0; 3], [plan.root; 3]);
    let mut frame = LevelFrame {
        prob_lo: [0.0; 3],
        dx: [1.0 / plan.root as f64; 3],
        domain: domain0,
    };
    let mut built = Built {
        patches: vec![vec![domain0]],
        ratios: Vec::new(),
        domain: domain0,
        report: RefinementReport::default(),
    };
    for lp in plan.levels.iter().take(max_levels.max(1) - 1) {
        let parents = built.patches.last().expect("level 0 exists");
        let (children, flagged) = refine_level(model, &frame, parents, lp);
        let covered: u64 = children.iter().map(|b| b.num_cells().unwrap_or(0)).sum();
        built.report.levels.push(level_report(
            parents,
            flagged,
            (covered > 0).then(|| flagged as f64 / covered as f64),
        ));
        if children.is_empty() {
            return built;
        }
        let r = [lp.ratio; 3];
        frame.domain = frame.domain.refine(r);
        frame.dx = frame.dx.map(|d| d / lp.ratio as f64);
        built.ratios.push(r);
        built
            .patches
            .push(children.iter().map(|b| b.refine(r)).collect());
    }
    let finest = built.patches.last().expect("level 0 exists");
    let last = level_report(finest, 0, None);
    built.report.levels.push(last);
    built
}

/// The boxes (in this level's cells, not yet refined) that should become the next
/// level, and how many cells were flagged. Each parent is flagged and clustered on its
/// own, in parallel; the output keeps parent order.
fn refine_level(
    model: &Model,
    frame: &LevelFrame,
    parents: &[IBox],
    lp: &LevelPlan,
) -> (Vec<IBox>, u64) {
    let b = [lp.blocking.max(1); 3];
    let block_frame = LevelFrame {
        prob_lo: frame.prob_lo,
        dx: [0, 1, 2].map(|a| frame.dx[a] * b[a] as f64),
        domain: frame.domain.coarsen(b),
    };
    let blocks: Vec<IBox> = parents.iter().map(|p| p.coarsen(b)).collect();
    let index = BoxIndex::new(&blocks);
    let cells_per_block = (b[0] * b[1] * b[2]) as u64;
    let per_parent: Vec<(Vec<IBox>, u64)> = parents
        .par_iter()
        .zip(&blocks)
        .map(|(parent, pb)| {
            let ext = if lp.margin {
                let near: Vec<IBox> = index
                    .candidates(&pb.grow(1))
                    .into_iter()
                    .map(|i| blocks[i])
                    .collect();
                exterior(pb, &block_frame.domain, &near)
            } else {
                Vec::new()
            };
            let flags = flag_patch(model, &block_frame, pb, &ext, &lp.criteria);
            // Refined blocks stay inside their parent even where it is not aligned to
            // the blocking factor (it always is in the presets).
            let boxes = cluster(&flags, &lp.cluster)
                .into_iter()
                .flat_map(|c| clip_margin(c, &ext))
                .map(|c| c.refine(b).intersect(parent))
                .filter(|c| !c.is_empty())
                .collect();
            (boxes, flags.count() * cells_per_block)
        })
        .collect();
    let flagged = per_parent.iter().map(|(_, n)| n).sum();
    let children = per_parent.into_iter().flat_map(|(c, _)| c).collect();
    (children, flagged)
}

/// `bx` without the blocks within one block of `exterior`. Those blocks hold no flags
/// (flagging cleared them), but a box may still reach them where clustering kept an
/// unflagged cell; cutting them out keeps the nesting margin exact.
fn clip_margin(bx: IBox, exterior: &[IBox]) -> Vec<IBox> {
    let mut pieces = vec![bx];
    for e in exterior {
        let near = e.grow(1);
        pieces = pieces.iter().flat_map(|p| p.subtract(&near)).collect();
    }
    pieces
}

fn level_report(boxes: &[IBox], flagged: u64, efficiency: Option<f64>) -> LevelReport {
    LevelReport {
        patches: boxes.len(),
        cells: boxes.iter().map(|b| b.num_cells().unwrap_or(0)).sum(),
        flagged,
        efficiency,
    }
}
