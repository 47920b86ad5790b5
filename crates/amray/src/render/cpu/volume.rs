//! What a render draws ([`Volume`]) and its [`Classification`] under the transfer
//! function: which macrocells, bricks and kD subtrees the optics make invisible. The
//! classification depends only on the bricks and the optics, not on the camera, so
//! [`CpuRenderer`](crate::render::CpuRenderer) keeps it across frames.

use std::sync::Arc;

use rayon::prelude::*;

use crate::brick::Bricks;
use crate::optics::Optics;
use crate::partition::Partition;
use crate::render::RenderOptions;
use crate::{Error, Result};

/// What a render draws: the partition, one field's bricks and the optics (yt's render
/// source), plus which macrocells of each brick the optics make invisible.
pub struct Volume<'a> {
    /// The kD-tree of blocks.
    pub partition: &'a Partition,
    /// Bricks of the rendered field, one per block, in the optics' value space.
    pub bricks: &'a Bricks,
    /// The compiled transfer function.
    pub optics: &'a Optics,
    /// Bricks of the second field optics of two fields sample (the physical model's
    /// `log10` temperature), laid out exactly as `bricks`.
    pub secondary: Option<&'a Bricks>,
    /// What the optics make invisible in `bricks`.
    pub(in crate::render) classes: Arc<Classification>,
}

/// Which parts of one set of bricks a transfer function makes invisible, for skipping.
#[derive(Debug)]
pub(in crate::render) struct Classification {
    /// Per brick, per macrocell: true when every value it holds is invisible.
    pub(in crate::render) invisible: Vec<Vec<bool>>,
    /// Per brick: true when some macrocell of it is invisible.
    pub(super) any_invisible: Vec<bool>,
    /// Per kD-tree node: true when every block below it is invisible.
    pub(in crate::render) pruned: Vec<bool>,
}

impl Classification {
    /// Classify every macrocell, brick and kD subtree of `bricks` under `optics`.
    pub(in crate::render) fn new(
        partition: &Partition,
        bricks: &Bricks,
        optics: &Optics,
    ) -> Classification {
        let invisible: Vec<Vec<bool>> = bricks
            .all()
            .par_iter()
            .map(|b| {
                b.macros
                    .ranges
                    .iter()
                    .map(|r| optics.is_invisible(r[0], r[1]))
                    .collect()
            })
            .collect();
        let any_invisible = invisible.iter().map(|m| m.contains(&true)).collect();
        let pruned = partition.subtree_all(|b| {
            let brick = bricks.get(b as usize);
            optics.is_invisible(brick.min, brick.max)
        });
        Classification {
            invisible,
            any_invisible,
            pruned,
        }
    }
}

impl<'a> Volume<'a> {
    /// The kD nodes a traversal skips as invisible under `opts`: every pruned subtree
    /// when empty-space skipping is on, none otherwise.
    pub(in crate::render) fn pruned(&self, opts: &RenderOptions) -> &[bool] {
        if opts.skip_empty {
            &self.classes.pruned
        } else {
            &[]
        }
    }

    /// Pair bricks with optics of one field, classifying every macrocell. Optics of two
    /// fields need [`Volume::with_secondary`]; without it they see the coldest
    /// temperature everywhere.
    pub fn new(partition: &'a Partition, bricks: &'a Bricks, optics: &'a Optics) -> Volume<'a> {
        let classes = Arc::new(Classification::new(partition, bricks, optics));
        Volume::classified(partition, bricks, None, optics, classes)
    }

    /// Pair bricks with optics, with the bricks of the second field the optics sample
    /// (if they take two): an error if those are missing or not laid out as `bricks`.
    pub fn with_secondary(
        partition: &'a Partition,
        bricks: &'a Bricks,
        secondary: Option<&'a Bricks>,
        optics: &'a Optics,
    ) -> Result<Volume<'a>> {
        let secondary = checked_secondary(bricks, secondary, optics)?;
        let classes = Arc::new(Classification::new(partition, bricks, optics));
        Ok(Volume::classified(
            partition, bricks, secondary, optics, classes,
        ))
    }

    /// [`Volume::with_secondary`] with a classification made earlier for the same
    /// bricks and optics (the caller keeps that promise: see `CpuRenderer`'s cache).
    pub(in crate::render) fn with_classification(
        partition: &'a Partition,
        bricks: &'a Bricks,
        secondary: Option<&'a Bricks>,
        optics: &'a Optics,
        classes: Arc<Classification>,
    ) -> Result<Volume<'a>> {
        let secondary = checked_secondary(bricks, secondary, optics)?;
        Ok(Volume::classified(
            partition, bricks, secondary, optics, classes,
        ))
    }

    fn classified(
        partition: &'a Partition,
        bricks: &'a Bricks,
        secondary: Option<&'a Bricks>,
        optics: &'a Optics,
        classes: Arc<Classification>,
    ) -> Volume<'a> {
        debug_assert_eq!(classes.invisible.len(), bricks.all().len());
        Volume {
            partition,
            bricks,
            optics,
            secondary,
            classes,
        }
    }
}

/// The second field's bricks if `optics` samples two fields: an error if they are
/// missing or not laid out as `bricks`; `None` for optics of one field.
fn checked_secondary<'a>(
    bricks: &Bricks,
    secondary: Option<&'a Bricks>,
    optics: &Optics,
) -> Result<Option<&'a Bricks>> {
    let needs = optics.secondary_space().is_some();
    match secondary {
        None if needs => Err(Error::InvalidScene {
            what: "the transfer function samples two fields but only one was given".into(),
        }),
        Some(s) if needs && !s.same_layout(bricks) => Err(Error::InvalidScene {
            what: "the two fields' bricks are not laid out alike".into(),
        }),
        _ => Ok(secondary.filter(|_| needs)),
    }
}
