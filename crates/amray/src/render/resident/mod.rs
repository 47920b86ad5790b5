//! Rendering beyond memory and across processes (docs/design.md §10.1): a renderer
//! under a [`MemoryBudget`] keeps only value-free summaries of every brick, and draws a
//! frame region by region in the view's order, each region's bricks made on demand from
//! the lazy field sources through an LRU cache of patches and bricks, the rays carried
//! from one region to the next so that the image is the in-core one bit for bit. A
//! renderer given a [`Share`] draws one region only, from the identity, as one MPI rank
//! of a sort-last render does.

mod budget;
mod cache;
mod frame;
mod store;

use std::fmt;
use std::sync::Arc;

pub use budget::{MIN_BUDGET, MemoryBudget};
pub(in crate::render) use frame::{region_sets, render_regions};
pub(in crate::render) use store::BrickStore;

use crate::Result;
use crate::render::Regions;

/// Where a renderer's bricks live: in memory (the default), or made on demand under a
/// budget, for the whole domain or for one share of it.
#[derive(Clone, Debug, Default)]
pub struct Residency {
    /// Bytes of field data and bricks to keep at most (`None`: everything in memory).
    pub memory_budget: Option<MemoryBudget>,
    /// The one region this process draws (MPI), if not the whole domain.
    pub share: Option<Share>,
}

impl Residency {
    /// What `render`'s settings ask for: its memory budget, the whole domain.
    pub fn for_render(render: &crate::render::RenderOptions) -> Residency {
        Residency {
            memory_budget: render.memory_budget,
            share: None,
        }
    }
}

/// The regions of a split a process draws, and how the processes agree on a field's
/// range.
#[derive(Clone)]
pub struct Share {
    /// The split of the kD-tree, the same in every process.
    pub regions: Regions,
    /// The regions this process draws (see [`Regions::assign`]); each gives a partial
    /// image of its own, since two regions of one process need not be neighbours along a
    /// ray.
    pub owned: Vec<usize>,
    /// The field's range over every process from this process's `[min, max]` (an MPI
    /// all-reduce of min and max), so that transfer functions default to the global range.
    pub range: Arc<dyn Fn([f64; 2]) -> Result<[f64; 2]> + Send + Sync>,
}

impl fmt::Debug for Share {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Share")
            .field("regions", &self.regions.len())
            .field("owned", &self.owned)
            .finish()
    }
}

/// What an out-of-core renderer has read and held.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResidencyStats {
    /// Bytes of field data read from the sources since the renderer was made.
    pub bytes_read: u64,
    /// Bytes the cache holds now.
    pub resident: u64,
    /// The most bytes the cache held at once.
    pub peak_resident: u64,
    /// The budget.
    pub budget: u64,
}
