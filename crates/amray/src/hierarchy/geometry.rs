//! Physical geometry of the domain: where level 0's index box sits in space, and how
//! cell spacing follows from the refinement ratios (docs/design.md §3).

use serde::{Deserialize, Serialize};

use super::IBox;

/// Where the data lives on the grid: at cell centres or at cell corners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Centering {
    /// One value per cell, at its centre (AMReX, Enzo, Chombo, FLASH, Athena++).
    #[default]
    Cell,
    /// One value per cell corner: a box of `n` cells holds `n + 1` samples per axis.
    Vertex,
}

impl Centering {
    /// Samples a patch of box `bx` holds, or `None` on overflow.
    pub fn num_samples(self, bx: &IBox) -> Option<u64> {
        match self {
            Centering::Cell => bx.num_cells(),
            Centering::Vertex => bx.num_vertices(),
        }
    }

    /// Samples along each axis of a patch of box `bx`.
    pub fn sample_dims(self, bx: &IBox) -> [i64; 3] {
        let n = bx.size();
        match self {
            Centering::Cell => n,
            Centering::Vertex => n.map(|v| v + 1),
        }
    }
}

/// The physical box of the domain and level 0's index box inside it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Physical low corner of the domain (code units).
    pub prob_lo: [f64; 3],
    /// Physical high corner of the domain.
    pub prob_hi: [f64; 3],
    /// Level 0's index box; it covers the whole domain.
    pub domain: IBox,
}

impl Geometry {
    /// Level 0 cell spacing `dx_0` on each axis.
    pub fn dx0(&self) -> [f64; 3] {
        let n = self.domain.size();
        [0, 1, 2].map(|a| (self.prob_hi[a] - self.prob_lo[a]) / n[a] as f64)
    }

    /// Physical extent of the domain on each axis.
    pub fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| self.prob_hi[a] - self.prob_lo[a])
    }
}
