//! A long-lived CPU renderer for one hierarchy: the partition is built once, the
//! bricks of each field (in each value space) the first time a transfer function needs
//! them, and the classification of the bricks under a transfer function once per
//! transfer function (see `classes`), so that camera and sampling may change every
//! frame without rebuilding anything.

use std::sync::OnceLock;

use super::classes::ClassCache;
use super::cpu::{self, Classification, Volume};
use super::resident::{self, BrickStore, Residency, ResidencyStats};
use super::{RenderOptions, RenderStats};
use crate::brick::{Bricks, Histogram};
use crate::camera::Camera;
use crate::optics::{ColormapTf, Optics, Scale, TransferFunction, ValueSpace};
use crate::partition::Partition;
use crate::{Hierarchy, Image, Result};

/// Partition and per-field bricks of one hierarchy, ready to render from any view.
#[derive(Debug)]
pub struct CpuRenderer {
    hierarchy: Hierarchy,
    partition: Partition,
    /// The field projection and colormap transfer functions render.
    field: usize,
    /// Per field: bricks of its own values and of their `log10`, made on first use (under
    /// a memory budget, their value-free summaries).
    cache: Vec<[OnceLock<Bricks>; 2]>,
    /// Under a memory budget or for a share: where bricks are made on demand.
    store: Option<BrickStore>,
    /// Which parts of the bricks recent transfer functions make invisible.
    classes: ClassCache,
    domain_length: f64,
    /// Seconds spent building the kD-tree.
    pub partition_seconds: f64,
    /// Seconds spent reading the field and filling bricks.
    pub brick_seconds: f64,
}

impl CpuRenderer {
    /// Build the partition of `h` and the bricks of field `field`.
    pub fn new(h: &Hierarchy, field: &str) -> Result<CpuRenderer> {
        CpuRenderer::with_residency(h, field, Residency::default())
    }

    /// [`CpuRenderer::new`] with the bricks resident as `residency` says: all in memory,
    /// or made on demand under a memory budget (then only value-free summaries of every
    /// brick are built here), or for one share of the domain.
    pub fn with_residency(h: &Hierarchy, field: &str, residency: Residency) -> Result<CpuRenderer> {
        let index = h.field_index(field)?;
        let start = std::time::Instant::now();
        let partition = Partition::build(h);
        let partition_seconds = start.elapsed().as_secs_f64();
        let domain_length = h.geometry().extent().into_iter().fold(0.0, f64::max);
        let store = match (&residency.memory_budget, &residency.share) {
            (None, None) => None,
            (budget, share) => Some(BrickStore::new(
                h,
                &partition,
                budget.map_or(u64::MAX, |b| b.get()),
                share.clone(),
            )),
        };
        let mut r = CpuRenderer {
            hierarchy: h.clone(),
            partition,
            field: index,
            cache: h.fields().iter().map(|_| Default::default()).collect(),
            store,
            classes: ClassCache::default(),
            domain_length,
            partition_seconds,
            brick_seconds: 0.0,
        };
        let start = std::time::Instant::now();
        r.field_bricks(index, ValueSpace::Linear)?;
        r.brick_seconds = start.elapsed().as_secs_f64();
        Ok(r)
    }

    /// The hierarchy rendered.
    pub fn hierarchy(&self) -> &Hierarchy {
        &self.hierarchy
    }

    /// The name of the field projection and colormap transfer functions render.
    pub fn field_name(&self) -> &str {
        &self.hierarchy.fields()[self.field]
    }

    /// The kD-tree.
    pub fn partition(&self) -> &Partition {
        &self.partition
    }

    /// The bricks of field `field` in `space`, built on first use. One ghost layer
    /// serves both nearest (which never reads it) and trilinear sampling.
    pub fn field_bricks(&self, field: usize, space: ValueSpace) -> Result<&Bricks> {
        let slot = |s: ValueSpace| &self.cache[field][usize::from(s == ValueSpace::Log10)];
        if let Some(b) = slot(space).get() {
            return Ok(b);
        }
        if let Some(store) = &self.store {
            let [linear, log] = store.summaries(&self.hierarchy, &self.partition, field)?;
            let _ = slot(ValueSpace::Linear).set(linear);
            let _ = slot(ValueSpace::Log10).set(log);
            return Ok(slot(space).get().expect("just set"));
        }
        let linear = match slot(ValueSpace::Linear).get() {
            Some(b) => b,
            None => {
                let b = Bricks::build(&self.hierarchy, &self.partition, field, 1)?;
                // Another thread may have won the race; either result is the same.
                let _ = slot(ValueSpace::Linear).set(b);
                slot(ValueSpace::Linear).get().expect("just set")
            }
        };
        if space == ValueSpace::Linear {
            return Ok(linear);
        }
        let _ = slot(space).set(linear.mapped(space));
        Ok(slot(space).get().expect("just set"))
    }

    /// The volume of `field` over a colormap's mapped value `t` in `bins` bins, for the
    /// `scale` and `range` (the field's min and max when `None`) a colormap maps it with:
    /// the samples of the bricks the renderer draws, each unrefined cell once
    /// ([`Histogram::count`]). Needs only the field's linear bricks.
    pub fn histogram(
        &self,
        field: &str,
        scale: Scale,
        range: Option<[f64; 2]>,
        bins: usize,
    ) -> Result<Histogram> {
        let index = self.hierarchy.field_index(field)?;
        self.volume_in_memory(&Optics::Projection, "the histogram of a field")?;
        let bricks = self.field_bricks(index, ValueSpace::Linear)?;
        let tf = TransferFunction::Colormap(ColormapTf {
            scale,
            range,
            ..ColormapTf::default()
        });
        // The mapping of the table a colormap of this scale and range compiles to.
        let optics = Optics::compile(&tf, bricks.data_range(), self.domain_length)?;
        Histogram::count(&self.hierarchy, &self.partition, bricks, &optics, bins)
    }

    /// Field indices that `tf` samples (see [`TransferFunction::fields`]), or an error
    /// naming a missing field and listing those that exist.
    fn tf_fields(&self, tf: &TransferFunction) -> Result<Vec<usize>> {
        let own = &self.hierarchy.fields()[self.field];
        tf.fields(own)
            .into_iter()
            .map(|f| self.hierarchy.field_index(f))
            .collect()
    }

    /// The bricks `optics` samples first (the renderer's field, or the physical model's
    /// density), in its value space. Optics compiled elsewhere than
    /// [`CpuRenderer::optics`] may name bricks not built yet; then the renderer's own
    /// field is returned.
    pub fn bricks(&self, optics: &Optics) -> &Bricks {
        self.primary(optics).1
    }

    /// [`CpuRenderer::bricks`] with the field and value space they are the bricks of.
    fn primary(&self, optics: &Optics) -> ((usize, ValueSpace), &Bricks) {
        let space = optics.value_space();
        for field in [self.primary_field(optics), self.field] {
            if let Ok(b) = self.field_bricks(field, space) {
                return ((field, space), b);
            }
        }
        let linear = self.cache[self.field][0].get().expect("built in new");
        ((self.field, ValueSpace::Linear), linear)
    }

    /// The bricks of the second field `optics` samples, if it samples two.
    pub fn secondary_bricks(&self, optics: &Optics) -> Option<&Bricks> {
        let Optics::Physical(p) = optics else {
            return None;
        };
        let field = self.hierarchy.field_index(p.temperature_field()).ok()?;
        self.field_bricks(field, optics.secondary_space()?).ok()
    }

    /// The (field, value space) of each brick set `optics` samples: the first, and the
    /// second for optics of two fields.
    pub(super) fn sampled(&self, optics: &Optics) -> Vec<(usize, ValueSpace)> {
        let mut out = vec![self.primary(optics).0];
        if let Optics::Physical(p) = optics
            && let (Ok(f), Some(space)) = (
                self.hierarchy.field_index(p.temperature_field()),
                optics.secondary_space(),
            )
        {
            out.push((f, space));
        }
        out
    }

    /// The bricks `optics` sample (primary, and the second field's for optics of two)
    /// with the bricks of `blocks` holding their values: in memory, the renderer's own;
    /// out of core, the summaries with those blocks' bricks made or taken from the cache
    /// (what a renderer that uploads one region at a time, such as the GPU's under a
    /// device budget, reads from).
    pub fn region_bricks(
        &self,
        optics: &Optics,
        blocks: &[u32],
    ) -> Result<(Bricks, Option<Bricks>)> {
        let volume = self.volume(optics)?;
        let Some(store) = &self.store else {
            return Ok((volume.bricks.clone(), volume.secondary.cloned()));
        };
        let mut sets = resident::region_sets(self, store, &volume, &self.sampled(optics), blocks)?;
        let secondary = (sets.len() > 1).then(|| sets.pop()).flatten();
        let primary = sets.pop().expect("one set at least");
        Ok((primary, secondary.filter(|_| volume.secondary.is_some())))
    }

    /// True when bricks are made on demand (a memory budget or a share): then the
    /// bricks this renderer hands out are summaries without values.
    pub fn is_out_of_core(&self) -> bool {
        self.store.is_some()
    }

    /// What the out-of-core store has read and held (`None` in memory).
    pub fn residency_stats(&self) -> Option<ResidencyStats> {
        let store = self.store.as_ref()?;
        let (resident, peak_resident) = store.resident();
        Some(ResidencyStats {
            bytes_read: store.bytes_read(),
            resident,
            peak_resident,
            budget: store.budget(),
        })
    }

    fn primary_field(&self, optics: &Optics) -> usize {
        match optics {
            Optics::Physical(p) => self
                .hierarchy
                .field_index(p.density_field())
                .unwrap_or(self.field),
            _ => self.field,
        }
    }

    /// Compile `tf` against the range of the field it samples first and this domain's
    /// size, building the bricks it needs.
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        let fields = self.tf_fields(tf)?;
        let primary = self.field_bricks(fields[0], ValueSpace::Linear)?;
        let optics = Optics::compile(tf, primary.data_range(), self.domain_length)?;
        self.field_bricks(fields[0], optics.value_space())?;
        if let (Some(&f), Some(space)) = (fields.get(1), optics.secondary_space()) {
            self.field_bricks(f, space)?;
        }
        Ok(optics)
    }

    /// Render a `width` x `height` image.
    pub fn render(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        self.render_with_progress(camera, width, height, optics, opts, &|_, _| {})
    }

    /// Render, reporting `progress(done, total)` in tiles.
    pub fn render_with_progress(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        opts.check()?;
        let frame = camera.frame(width, height)?;
        if let Some(store) = &self.store {
            let (mut images, stats) =
                resident::render_regions(self, store, &frame, optics, opts, progress)?;
            if images.len() != 1 {
                return Err(crate::Error::InvalidScene {
                    what: format!(
                        "this renderer draws {} regions apart; render_partials gives their images",
                        images.len()
                    ),
                });
            }
            return Ok((images.pop().expect("one image").1, stats));
        }
        let volume = self.volume(optics)?;
        Ok(cpu::render_with_progress(&volume, &frame, opts, progress))
    }

    /// [`CpuRenderer::volume`] for renderers that read every brick at once (`what`
    /// names one): an error under a memory budget, whose bricks hold no values.
    pub(super) fn volume_in_memory<'a>(
        &'a self,
        optics: &'a Optics,
        what: &str,
    ) -> Result<Volume<'a>> {
        if self.store.is_some() {
            return Err(crate::Error::InvalidScene {
                what: format!(
                    "{what} reads every brick at once; it is not drawn under a memory budget"
                ),
            });
        }
        self.volume(optics)
    }

    /// The partial images of the regions a share owns, each from the identity over its
    /// stretch of every ray, with the region's index (the image of the whole frame,
    /// with index 0, when the renderer has no share).
    pub fn render_partials(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Vec<(usize, Image)>, RenderStats)> {
        opts.check()?;
        let frame = camera.frame(width, height)?;
        match &self.store {
            Some(store) => resident::render_regions(self, store, &frame, optics, opts, progress),
            None => {
                let volume = self.volume(optics)?;
                let (image, stats) = cpu::render_with_progress(&volume, &frame, opts, progress);
                Ok((vec![(0, image)], stats))
            }
        }
    }

    /// What `optics` draw, with the classification kept for them if there is one.
    pub(super) fn volume<'a>(&'a self, optics: &'a Optics) -> Result<Volume<'a>> {
        let (key, bricks) = self.primary(optics);
        let classes = self.classes.get_or_build(key, optics, || {
            Classification::new(&self.partition, bricks, optics)
        });
        Volume::with_classification(
            &self.partition,
            bricks,
            self.secondary_bricks(optics),
            optics,
            classes,
        )
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::Centering;
    use crate::optics::Opacity;
    use crate::testing::{analytic_hierarchy, random_desc};

    fn colormap(opacity_scale: f64) -> TransferFunction {
        TransferFunction::Colormap(ColormapTf {
            colormap: "inferno".into(),
            scale: Scale::Log,
            range: None,
            opacity: Opacity::Linear {
                points: vec![[0.0, 0.0], [0.5, 0.0], [1.0, 1.0]],
            },
            opacity_scale,
        })
    }

    #[test]
    fn a_classification_is_reused_for_equal_optics_only() {
        let mut d = random_desc(2, 3, Centering::Cell);
        d.fields = vec!["density".into()];
        let h = analytic_hierarchy(d, vec![Arc::new(|x, _| 1.0 + x[0] * x[1] + x[2])]).unwrap();
        let r = CpuRenderer::new(&h, "density").unwrap();
        let a = r.optics(&colormap(4.0)).unwrap();
        let b = r.optics(&colormap(8.0)).unwrap();
        let classes = |o: &Optics| r.volume(o).unwrap().classes;
        let first = classes(&a);
        // Compiled again, equal by value: the same classification.
        let recompiled = r.optics(&colormap(4.0)).unwrap();
        assert!(Arc::ptr_eq(&first, &classes(&recompiled)));
        let other = classes(&b);
        assert!(!Arc::ptr_eq(&first, &other));
        // Both kept: back to the first, then the second, without a rebuild.
        assert!(Arc::ptr_eq(&first, &classes(&a)));
        assert!(Arc::ptr_eq(&other, &classes(&b)));
        // Other bricks (the projection samples linear values, the colormap log10 ones):
        // another classification.
        let projection = classes(&Optics::Projection);
        assert!(!Arc::ptr_eq(&first, &projection));
        assert_eq!(projection.invisible.len(), first.invisible.len());
    }
}
