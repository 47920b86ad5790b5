//! Opening what the viewer shows: one dataset or a time series (several paths, or a
//! pattern the shell did not expand, through `amray::series::expand_outputs`), opened
//! by `amray::Series::open` (metadata only, sorted by time), the scene started from the
//! first output, a `--field` checked by the library (a missing one is a message, and
//! the default field stays), the outputs checked to agree on the scene's fields, and a
//! series' range fixed over all outputs by `Series::fix_range`, as `amray movie` does.
//! Every failure is the library's message, for the window to show.

use std::path::PathBuf;

use amray::render::CpuRenderer;
use amray::scene::{DataSource, Provenance};
use amray::series::{Series, expand_outputs};

use crate::state::ViewerState;

/// What the command line or the window's Open button asks to open.
#[derive(Clone, Debug, Default)]
pub struct OpenRequest {
    /// Dataset paths or patterns: one dataset, or the outputs of a series.
    pub paths: Vec<PathBuf>,
    /// A synthetic preset instead, and its seed.
    pub synth: Option<(String, Option<u64>)>,
    /// The field to show instead of the dataset's default.
    pub field: Option<String>,
    /// The view's size in pixels.
    pub size: [u32; 2],
    /// The name the field was given by (`--field`, the open panel's field menu).
    pub field_setting: &'static str,
}

/// Data ready to show.
pub struct Opened {
    /// The outputs, earliest first (one for a single dataset).
    pub series: Series,
    /// The first output's scene and state.
    pub state: ViewerState,
    /// The first output's renderer, where fixing the range built it already.
    pub renderer: Option<CpuRenderer>,
    /// Why the field asked for is not shown (the library's message), if it is not.
    pub field_error: Option<String>,
}

impl OpenRequest {
    /// The sources it names: the expanded paths, else the preset.
    pub fn sources(&self) -> amray::Result<Vec<DataSource>> {
        match &self.synth {
            Some((name, seed)) if self.paths.is_empty() => Ok(vec![DataSource::synth(name, *seed)]),
            _ => Ok(expand_outputs(&self.paths)?
                .into_iter()
                .map(DataSource::path)
                .collect()),
        }
    }
}

/// Open what `req` names; the library's message when that fails.
pub fn open(req: &OpenRequest) -> Result<Opened, String> {
    open_sources(req).map_err(|e| format!("{e:#}"))
}

fn open_sources(req: &OpenRequest) -> anyhow::Result<Opened> {
    let series = Series::open(req.sources()?)?;
    let first = series.first();
    let h = &first.dataset.hierarchy;
    let [w, height] = req.size;
    let mut state = ViewerState::new(h.clone(), first.source.clone(), w, height);
    let mut provenance = Provenance::defaults();
    let mut field_error = None;
    if let Some(name) = &req.field {
        provenance.set("field", req.field_setting);
        let mut wanted = state.scene().clone();
        wanted.field.clone_from(name);
        match wanted.check_fields(h, &provenance) {
            Ok(()) => {
                state.edit(|s| s.field.clone_from(name));
            }
            Err(e) => {
                field_error = Some(format!("{e}; showing {}", state.scene().field));
                provenance = Provenance::defaults();
            }
        }
    }
    series.check_fields(state.scene(), &provenance)?;
    let mut renderer = None;
    if series.outputs().len() > 1 {
        let mut scene = state.scene().clone();
        let (_, first_renderer) = series.fix_range(&mut scene, &|_, _| {})?;
        let tf = scene.transfer_function;
        state.apply(|s| s.transfer_function = tf.clone());
        renderer = Some(first_renderer);
    }
    Ok(Opened {
        series,
        state,
        renderer,
        field_error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::optics::TransferFunction;
    use std::path::Path;

    fn enzo_series() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../amray/tests/data/enzo/series")
    }

    fn request(paths: Vec<PathBuf>) -> OpenRequest {
        OpenRequest {
            paths,
            size: [320, 200],
            field_setting: "--field",
            ..OpenRequest::default()
        }
    }

    #[test]
    fn a_missing_path_is_the_library_s_message_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no_such_plotfile");
        let e = open(&request(vec![missing.clone()])).err().unwrap();
        assert!(e.contains(&*missing.to_string_lossy()), "{e}");
        let e = open(&request(vec![dir.path().join("nothing*")]))
            .err()
            .unwrap();
        assert!(e.contains("no dataset matches"), "{e}");
    }

    #[test]
    fn a_missing_field_is_a_message_and_the_default_field_stays() {
        let mut req = request(Vec::new());
        req.synth = Some(("data1".into(), None));
        req.field = Some("no_such_field".into());
        let o = open(&req).unwrap();
        let e = o.field_error.unwrap();
        assert!(e.contains("--field") && e.contains("no_such_field"), "{e}");
        let default =
            amray::Scene::for_dataset(o.state.hierarchy(), DataSource::synth("data1", None));
        assert_eq!(o.state.scene().field, default.field);
        req.field = Some(default.field.clone());
        assert!(open(&req).unwrap().field_error.is_none());
    }

    #[test]
    fn a_series_whose_outputs_disagree_is_the_library_s_message() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../amray/tests/data");
        let enzo = enzo_series().join("DD0000/DD0000");
        let plotfile = data.join("two_level_f64");
        let e = open(&request(vec![enzo, plotfile])).err().unwrap();
        // The first output's default field is missing from the other one.
        assert!(e.contains("two_level_f64") && e.contains("no field"), "{e}");
    }

    #[test]
    fn the_enzo_series_opens_in_time_order_with_its_range_fixed() {
        let pattern = enzo_series().join("DD*/DD*");
        let o = open(&request(vec![pattern])).unwrap();
        let outputs = o.series.outputs();
        assert_eq!(outputs.len(), 3);
        let times: Vec<f64> = outputs.iter().map(|x| x.time()).collect();
        assert_eq!(times, [0.0, 1.0, 2.0]);
        assert_eq!(o.state.hierarchy().time(), 0.0, "the first output is shown");
        assert!(o.renderer.is_some(), "fixing the range built its renderer");
        let TransferFunction::Colormap(c) = &o.state.scene().transfer_function else {
            panic!("the default transfer function is a colormap");
        };
        let [lo, hi] = c.range.expect("the range is fixed over the series");
        assert!(lo < hi);
        // Given in another order, the outputs are still sorted by time.
        let dirs = ["DD0002", "DD0000", "DD0001"].map(|d| enzo_series().join(d).join(d));
        let o2 = open(&request(dirs.to_vec())).unwrap();
        let labels: Vec<String> = o2.series.outputs().iter().map(|x| x.label()).collect();
        assert_eq!(labels, ["t = 0.0000", "t = 1.0000", "t = 2.0000"]);
    }

    #[test]
    fn stepping_through_the_series_keeps_the_camera_and_transfer_function() {
        let o = open(&request(vec![enzo_series().join("DD*/DD*")])).unwrap();
        let mut state = o.state;
        assert!(state.move_camera(|c| crate::camera_control::orbit(c, 20.0, 5.0)));
        let before = state.scene().clone();
        let mut play = crate::series::Playback::new(o.series.outputs().len());
        let now = std::time::Instant::now();
        assert!(play.step(1, now));
        let next = &o.series.outputs()[play.index()];
        state.set_data(next.dataset.hierarchy.clone(), next.source.clone());
        assert_eq!(state.hierarchy().time(), 1.0);
        assert_eq!(state.scene().camera, before.camera);
        assert_eq!(state.scene().transfer_function, before.transfer_function);
        assert_eq!(state.scene().data, next.source);
        assert_ne!(state.revision(), 0);
        assert_eq!(state.draft, *state.scene());
    }
}
