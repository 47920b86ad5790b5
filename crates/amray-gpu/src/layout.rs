//! Flattening for the shader: the kD-tree as words and planes, block records, where each
//! brick lives in the brick bindings, and per transfer function the optics table's
//! entries and the words that flag pruned subtrees and invisible macrocells.
//!
//! Bricks are arrays of 32-bit words, in the renderer's [`BrickFormat`] (f32 samples, or
//! a per-brick f16 quantisation two samples per word), held by up to four bindings per
//! field: linear textures or storage buffers (`storage.rs`, `array.rs`), the same words
//! at the same indices either way. Not a 3D texture atlas with hardware filtering: the
//! CPU renderer reads f32 samples with its own nearest/trilinear arithmetic, and the GPU
//! must reproduce those numbers to 1e-3 of the image maximum. An exact read does that,
//! whereas hardware filtering works in reduced (often 8-bit) interpolation weights,
//! R32Float is not filterable everywhere, and packing thousands of odd-sized bricks into
//! a 3D atlas adds a bin-packing problem. (Measured with a shelf-packing prototype on
//! the presets' bricks, 6 to 30 samples a side in 812 distinct shapes on data3: bricks
//! sorted by depth and height, rows along x, slabs along z, filled 3–45% of the atlas's
//! volume over atlas edges of 64 to 2048, so an atlas would take 2 to 30 times the
//! bricks' memory without a better packer.)
//! The optics tables (colormap, the physical model's colour table) are an array of their
//! own in the same storage; the shader interpolates between exact entries as
//! `Table::lookup` and `ColourTable::lookup` do. Nothing samples
//! through a filter, so no format here needs `FLOAT32_FILTERABLE`, and no adapter needs
//! a fallback for it.

use amray::brick::Bricks;
use amray::optics::Optics;
use amray::partition::{Node, Partition};

use crate::{BrickFormat, Error, Result};

/// Words per node in the word buffer: kind (axis 0–2, or [`LEAF`]), low/block, high, 0.
/// The shader reads the buffer as vec4s: a node is one, a block record four.
pub(crate) const NODE_WORDS: usize = 4;
/// Words per block record (a multiple of 4, see [`NODE_WORDS`]).
pub(crate) const BLOCK_WORDS: usize = 16;
/// Node kind of a leaf.
pub(crate) const LEAF: u32 = 3;
/// Brick storage bindings in the shader (`data0..data3`).
pub(crate) const BRICK_BINDINGS: u32 = 4;
/// Levels the per-frame uniform has room for.
pub(crate) const MAX_LEVELS: usize = 32;

/// Where one brick's words are: binding and word offset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Place {
    pub chunk: u32,
    pub offset: u64,
}

/// The static, camera- and transfer-function-independent part of the scene.
pub(crate) struct Layout {
    /// Nodes, then block records.
    pub words: Vec<u32>,
    /// Split plane per node (0 for leaves).
    pub planes: Vec<f64>,
    /// First word of the block records.
    pub block_base: u32,
    /// Nodes on the longest root-to-leaf path.
    pub depth: usize,
    /// Per brick.
    pub places: Vec<Place>,
    /// Words used in each brick binding.
    pub chunk_len: Vec<u64>,
    /// How the samples are stored.
    pub format: BrickFormat,
    /// Macrocells over all bricks.
    pub macros: usize,
}

fn u32_of(what: &'static str, v: u64) -> Result<u32> {
    u32::try_from(v).map_err(|_| Error::Unsupported {
        what,
        have: v,
        max: u32::MAX as u64,
    })
}

impl Layout {
    /// Lay out `part` and its `bricks` (summaries will do: only their shapes and ranges
    /// are read), stored as `format`, for an adapter whose storage bindings hold at most
    /// `binding_bytes` bytes: every brick at a fixed place, or (`pool`: the words of each
    /// of the pool's arrays, `pool.rs`) placed frame by frame in a pool of that size.
    pub fn new(
        part: &Partition,
        bricks: &Bricks,
        format: BrickFormat,
        binding_bytes: u64,
        adapter: &str,
        pool: Option<&[u64]>,
    ) -> Result<Layout> {
        if part.level_dx().len() > MAX_LEVELS {
            return Err(Error::Unsupported {
                what: "number of levels",
                have: part.level_dx().len() as u64,
                max: MAX_LEVELS as u64,
            });
        }
        let (places, chunk_len) = match pool {
            Some(lens) => (vec![Place::default(); bricks.all().len()], lens.to_vec()),
            None => fixed_places(bricks, format, binding_bytes, adapter)?,
        };

        let nodes = part.nodes();
        let block_base = u32_of("kD-tree words", nodes.len() as u64 * NODE_WORDS as u64)?;
        let mut words =
            Vec::with_capacity(nodes.len() * NODE_WORDS + part.blocks().len() * BLOCK_WORDS);
        let mut planes = Vec::with_capacity(nodes.len());
        for n in nodes {
            match *n {
                Node::Split {
                    axis,
                    plane,
                    low,
                    high,
                    ..
                } => {
                    words.extend([axis as u32, low, high, 0]);
                    planes.push(plane);
                }
                Node::Leaf { block } => {
                    words.extend([LEAF, block, 0, 0]);
                    planes.push(0.0);
                }
            }
        }
        let mut macros = 0usize;
        for (blk, (b, p)) in part.blocks().iter().zip(&places).enumerate() {
            let brick = bricks.get(blk);
            let dims = brick.dims();
            let mut lo = [0u32; 3];
            for (a, l) in lo.iter_mut().enumerate() {
                let v = brick.samples.lo[a];
                *l = i32::try_from(v).map_err(|_| Error::Unsupported {
                    what: "brick sample index",
                    have: v.unsigned_abs(),
                    max: i32::MAX as u64,
                })? as u32;
            }
            let md = brick.macros.dims;
            let mo = u32_of("macrocells", macros as u64)?;
            macros += brick.macros.ranges.len();
            let mut rec = [0u32; BLOCK_WORDS];
            rec[0] = b.level;
            rec[1] = p.chunk;
            rec[2] = p.offset as u32;
            rec[3] = dims[0] as u32;
            rec[4] = dims[1] as u32;
            rec[5] = dims[2] as u32;
            rec[6..9].copy_from_slice(&lo);
            rec[9] = md[0] as u32;
            rec[10] = md[1] as u32;
            rec[11] = md[2] as u32;
            rec[12] = mo;
            words.extend(rec);
        }
        Ok(Layout {
            words,
            planes,
            block_base,
            depth: part.depth(),
            places,
            chunk_len,
            format,
            macros,
        })
    }
}

/// Words of each brick of `bricks` in `format` (from its shape: summaries have no values).
pub(crate) fn brick_words(bricks: &Bricks, format: BrickFormat) -> Vec<u64> {
    bricks
        .all()
        .iter()
        .map(|b| format.words(b.dims().iter().map(|&d| d as u64).product()))
        .collect()
}

/// Every brick at a fixed place, binding after binding, and the words used in each.
fn fixed_places(
    bricks: &Bricks,
    format: BrickFormat,
    binding_bytes: u64,
    adapter: &str,
) -> Result<(Vec<Place>, Vec<u64>)> {
    // Offsets are u32 word indices in the shader.
    let cap = (binding_bytes / 4).min(u32::MAX as u64);
    let too_large = |what: String, need: u64| Error::TooLarge {
        adapter: adapter.to_string(),
        what,
        need_bytes: need,
        binding_bytes,
        bindings: BRICK_BINDINGS,
        available_bytes: cap * 4 * BRICK_BINDINGS as u64,
    };
    let words = brick_words(bricks, format);
    let mut places = Vec::with_capacity(words.len());
    let mut chunk_len = vec![0u64];
    for (i, &len) in words.iter().enumerate() {
        if len > cap {
            return Err(too_large(format!("brick {i}"), len * 4));
        }
        if chunk_len.last().copied().unwrap_or(0) + len > cap {
            chunk_len.push(0);
        }
        let chunk = chunk_len.len() - 1;
        places.push(Place {
            chunk: chunk as u32,
            offset: chunk_len[chunk],
        });
        chunk_len[chunk] += len;
    }
    if chunk_len.len() > BRICK_BINDINGS as usize {
        let total = words.iter().sum::<u64>() * 4;
        return Err(too_large("the field's bricks".into(), total));
    }
    Ok((places, chunk_len))
}

impl Layout {
    /// Put block `b`'s brick at `place` (a pool's): in the place list and in its block
    /// record, whose first vec4 (level, binding, offset, x samples) the host then writes.
    pub fn set_place(&mut self, b: u32, place: Place) {
        self.places[b as usize] = place;
        let rec = self.block_base as usize + b as usize * BLOCK_WORDS;
        self.words[rec + 1] = place.chunk;
        self.words[rec + 2] = place.offset as u32;
    }

    /// The vec4 index of block `b`'s record in the words array.
    pub fn record_element(&self, b: u32) -> u64 {
        (self.block_base as u64 + b as u64 * BLOCK_WORDS as u64) / 4
    }
}

/// The per-transfer-function words (node flags, then macrocell flags from `macro_base`)
/// and the optics table.
#[derive(Debug)]
pub(crate) struct TfWords {
    pub words: Vec<u32>,
    /// The optics table's entries (`table_len` of them).
    pub entries: Vec<[f32; 4]>,
    pub table_len: u32,
    pub table_lo: f32,
    pub table_inv_span: f32,
    pub macro_base: u32,
    /// Per block: whether some ray may read it (not pruned as invisible).
    pub needed: Vec<bool>,
}

impl TfWords {
    /// Compile `optics` over the bricks it samples (in its value space).
    pub fn new(
        part: &Partition,
        bricks: &Bricks,
        optics: &Optics,
        layout: &Layout,
    ) -> Result<TfWords> {
        let (entries, table_lo, table_inv_span): (Vec<[f32; 4]>, f32, f32) = match optics {
            Optics::Projection => (vec![[0.0; 4]; 2], 0.0, 0.0),
            Optics::Table(t) => {
                let (lo, inv) = t.mapping();
                (t.entries().to_vec(), lo, inv)
            }
            // The colour table, (F̂_R, F̂_G, F̂_B, 0); its mapping goes in the parameters.
            Optics::Physical(p) => (
                p.colours()
                    .entries()
                    .iter()
                    .map(|e| [e[0], e[1], e[2], 0.0])
                    .collect(),
                0.0,
                0.0,
            ),
        };
        let invisible_block: Vec<bool> = bricks
            .all()
            .iter()
            .map(|b| optics.is_invisible(b.min, b.max))
            .collect();
        // The CPU renderer's pruning: subtrees whose every block is invisible.
        let pruned = part.subtree_all(|b| invisible_block[b as usize]);
        let mut words = Vec::with_capacity(pruned.len() + layout.macros);
        words.extend(pruned.iter().map(|&p| p as u32));
        let macro_base = words.len() as u32;
        for b in bricks.all() {
            words.extend(
                b.macros
                    .ranges
                    .iter()
                    .map(|r| optics.is_invisible(r[0], r[1]) as u32),
            );
        }
        Ok(TfWords {
            words,
            table_len: entries.len() as u32,
            entries,
            table_lo,
            table_inv_span,
            macro_base,
            needed: invisible_block.iter().map(|&i| !i).collect(),
        })
    }
}
