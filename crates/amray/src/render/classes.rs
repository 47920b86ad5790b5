//! The classifications a [`CpuRenderer`](super::CpuRenderer) keeps across frames: which
//! macrocells, bricks and kD subtrees a transfer function makes invisible, keyed by all
//! they depend on (the bricks, named by field and value space, and the compiled optics,
//! compared by value), so that a frame in which only the camera moved reuses its
//! transfer function's classification instead of classifying every macrocell again.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use super::cpu::Classification;
use crate::optics::{Optics, ValueSpace};

/// Classifications kept: a few, so that renders alternating between transfer functions
/// (the bench's colormap and physical frames, a scene and its preview) reuse theirs too.
const KEPT: usize = 4;

/// The most recently used classifications, each with what it was made from.
#[derive(Debug, Default)]
pub(super) struct ClassCache {
    /// Most recently used first.
    entries: Mutex<Vec<(Key, Arc<Classification>)>>,
}

/// What a classification depends on. Optics are compared by value: optics that differ
/// in any table entry, range or scale are another key, and a NaN anywhere makes every
/// key unequal, which costs a rebuild and never gives a stale classification.
#[derive(Debug)]
struct Key {
    field: usize,
    space: ValueSpace,
    optics: Optics,
}

impl Key {
    fn matches(&self, field: usize, space: ValueSpace, optics: &Optics) -> bool {
        self.field == field && self.space == space && self.optics == *optics
    }
}

impl ClassCache {
    /// The classification of the bricks of `field` in `space` under `optics`: a kept
    /// one, else `build()`'s, which is then kept.
    pub(super) fn get_or_build(
        &self,
        (field, space): (usize, ValueSpace),
        optics: &Optics,
        build: impl FnOnce() -> Classification,
    ) -> Arc<Classification> {
        let find = |entries: &mut Vec<(Key, Arc<Classification>)>| {
            let i = entries
                .iter()
                .position(|(k, _)| k.matches(field, space, optics))?;
            let entry = entries.remove(i);
            let classes = Arc::clone(&entry.1);
            entries.insert(0, entry);
            Some(classes)
        };
        if let Some(classes) = find(&mut self.lock()) {
            return classes;
        }
        // Built without the lock: the build runs on rayon, and a render waiting for the
        // lock on a rayon worker could be the worker the build waits for.
        let classes = Arc::new(build());
        let mut entries = self.lock();
        // Another render may have built it meanwhile; both are the same.
        if let Some(kept) = find(&mut entries) {
            return kept;
        }
        let key = Key {
            field,
            space,
            optics: optics.clone(),
        };
        entries.insert(0, (key, Arc::clone(&classes)));
        entries.truncate(KEPT);
        classes
    }

    /// The entries, also after a panic elsewhere: they are only ever whole entries.
    fn lock(&self) -> MutexGuard<'_, Vec<(Key, Arc<Classification>)>> {
        self.entries.lock().unwrap_or_else(PoisonError::into_inner)
    }
}
