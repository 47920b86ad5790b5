//! The field source of a pruned hierarchy: the original hierarchy's patches, renumbered.
//! No data are copied; a read is passed on to the original source.

use crate::hierarchy::{FieldArray, FieldSource};
use crate::{Hierarchy, Result};

/// Reads patch `p` of level `l` of the pruned hierarchy as patch `index[l][p]` of level
/// `l` of the original one.
#[derive(Debug)]
pub(super) struct IndexedSource {
    pub(super) original: Hierarchy,
    pub(super) index: Vec<Vec<usize>>,
}

impl FieldSource for IndexedSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        // The pruned hierarchy was checked by `Hierarchy::new` with exactly these
        // levels and patches, so it only asks for indices the map holds.
        self.original
            .read_field_native(level, self.index[level][patch], field)
    }
}
