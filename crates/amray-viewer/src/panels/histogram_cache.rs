//! The histogram the opacity editor draws its curve over, computed by the library
//! (`CpuRenderer::histogram`: each unrefined cell once, weighted by its volume) once per
//! dataset, field, value space (linear or log) and range, and kept until one of them
//! changes: the panel asks for it on every egui pass, so it must not be recomputed per
//! frame. A range being dragged changes it on each step; one pass over the cells.
//!
//! The cache builds its own `CpuRenderer` (the partition and the field's linear bricks)
//! rather than borrowing the one that draws the picture, so that the panel does not
//! depend on where the frames are rendered (the window's renderer may live on another
//! thread); the cost is the field's bricks a second time in memory, once per field.

use std::sync::{Arc, Mutex};

use amray::Hierarchy;
use amray::brick::Histogram;
use amray::optics::Scale;
use amray::render::CpuRenderer;
use eframe::egui;

/// Bins of the editor's histogram.
pub const BINS: usize = 128;

/// What a histogram depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    /// The dataset (its origin: a path, or `synth:<preset>`; each output of a series has
    /// its own).
    pub origin: String,
    /// The field.
    pub field: String,
    /// Linear or log.
    pub scale: Scale,
    /// The range mapped to `[0, 1]`; `None` for the field's min and max.
    pub range: Option<[f64; 2]>,
}

/// The last histogram and the renderer it was counted with.
#[derive(Default)]
pub struct HistogramCache {
    /// The renderer of `(origin, field)`, built on first use.
    renderer: Option<(String, String, CpuRenderer)>,
    /// The key of `result`.
    key: Option<Key>,
    /// The histogram, or the library's message why there is none.
    result: Option<Result<Histogram, String>>,
    /// How many histograms were computed (for tests: once per key).
    pub computed: u64,
}

impl HistogramCache {
    /// The histogram of `key` on `h` (the dataset the key's origin names), computed
    /// only when the key differs from the last one's.
    pub fn get(&mut self, h: &Hierarchy, key: &Key) -> Result<&Histogram, &str> {
        if self.key.as_ref() != Some(key) || self.result.is_none() {
            self.result = Some(self.compute(h, key).map_err(|e| e.to_string()));
            self.key = Some(key.clone());
            self.computed += 1;
        }
        match self.result.as_ref().expect("set above") {
            Ok(hist) => Ok(hist),
            Err(e) => Err(e.as_str()),
        }
    }

    fn compute(&mut self, h: &Hierarchy, key: &Key) -> amray::Result<Histogram> {
        let same = |(o, f, _): &(String, String, CpuRenderer)| *o == key.origin && *f == key.field;
        if !self.renderer.as_ref().is_some_and(same) {
            // Dropped first: never two renderers' bricks at once.
            self.renderer = None;
            let r = CpuRenderer::new(h, &key.field)?;
            self.renderer = Some((key.origin.clone(), key.field.clone(), r));
        }
        let (_, _, r) = self.renderer.as_ref().expect("set above");
        r.histogram(&key.field, key.scale, key.range, BINS)
    }
}

/// The window's cache, kept in egui's memory beside the editor's other state (the
/// panels are functions of the scene, not objects that could hold it).
pub fn shared(ctx: &egui::Context) -> Arc<Mutex<HistogramCache>> {
    ctx.data_mut(|d| {
        d.get_temp_mut_or_default::<Arc<Mutex<HistogramCache>>>(egui::Id::unique(
            "amray opacity histogram",
        ))
        .clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data1() -> Hierarchy {
        amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap()
    }

    #[test]
    fn computed_once_per_field_scale_and_range() {
        let h = data1();
        let mut cache = HistogramCache::default();
        let mut key = Key {
            origin: h.origin().to_string(),
            field: "density".into(),
            scale: Scale::Log,
            range: None,
        };
        let first = cache.get(&h, &key).unwrap().clone();
        assert_eq!(first.volume.len(), BINS);
        assert!(first.in_range() > 0.0);
        for _ in 0..3 {
            assert_eq!(cache.get(&h, &key).unwrap(), &first);
        }
        assert_eq!(cache.computed, 1, "not per frame");
        let mut n = 1;
        for change in [
            |k: &mut Key| k.scale = Scale::Linear,
            |k: &mut Key| k.range = Some([1.0, 10.0]),
            |k: &mut Key| k.field = "temperature".into(),
        ] {
            change(&mut key);
            let next = cache.get(&h, &key).unwrap().clone();
            n += 1;
            assert_eq!(cache.computed, n);
            assert_ne!(next, first);
        }
        key.field = "no_such_field".into();
        let e = cache.get(&h, &key).unwrap_err().to_string();
        assert!(e.contains("no_such_field"), "{e}");
        assert_eq!(cache.computed, n + 1);
        let _ = cache.get(&h, &key);
        assert_eq!(cache.computed, n + 1, "an error is kept too");
    }
}
