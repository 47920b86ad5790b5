//! The out-of-core cache: field arrays of patches and bricks of blocks, least recently
//! used first out, with the bytes it holds counted against the budget.

use std::sync::Arc;

use lru::LruCache;

use crate::brick::Brick;
use crate::optics::ValueSpace;

/// What the cache holds an entry of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Key {
    /// Field `field` of patch `patch` of level `level`, as f32.
    Patch {
        field: usize,
        level: usize,
        patch: usize,
    },
    /// The brick of block `block` for field `field` in `space`.
    Brick {
        field: usize,
        space: ValueSpace,
        block: u32,
    },
}

/// A cached value.
#[derive(Clone, Debug)]
pub(super) enum Entry {
    /// A patch's field values.
    Patch(Arc<Vec<f32>>),
    /// A block's brick.
    Brick(Arc<Brick>),
}

impl Entry {
    fn bytes(&self) -> u64 {
        match self {
            Entry::Patch(v) => (v.len() * 4) as u64,
            Entry::Brick(b) => b.value_bytes(),
        }
    }
}

/// An LRU cache that counts its bytes.
#[derive(Debug)]
pub(super) struct ByteLru {
    entries: LruCache<Key, Entry>,
    bytes: u64,
    peak: u64,
}

impl ByteLru {
    pub(super) fn new() -> ByteLru {
        ByteLru {
            entries: LruCache::unbounded(),
            bytes: 0,
            peak: 0,
        }
    }

    /// The entry, marked as just used.
    pub(super) fn get(&mut self, key: &Key) -> Option<Entry> {
        self.entries.get(key).cloned()
    }

    pub(super) fn insert(&mut self, key: Key, entry: Entry) {
        self.bytes += entry.bytes();
        if let Some(old) = self.entries.put(key, entry) {
            self.bytes -= old.bytes();
        }
        self.peak = self.peak.max(self.bytes);
    }

    /// Drop least recently used entries until at most `bytes` remain.
    pub(super) fn shrink_to(&mut self, bytes: u64) {
        while self.bytes > bytes {
            match self.entries.pop_lru() {
                Some((_, e)) => self.bytes -= e.bytes(),
                None => break,
            }
        }
    }

    /// Bytes held now.
    pub(super) fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The most bytes held at once.
    pub(super) fn peak(&self) -> u64 {
        self.peak
    }
}
