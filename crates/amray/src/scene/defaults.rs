//! What a scene is before the user says otherwise, for a given dataset: the field, the
//! image size, the camera and the exposure policy every front end starts from.

use super::{DataSource, ImageSize, Scene};
use crate::camera::{Axis, Camera};
use crate::image::ToneMap;
use crate::optics::TransferFunction;
use crate::render::RenderOptions;
use crate::{Geometry, Hierarchy};

impl Scene {
    /// The default image width and height, in pixels.
    pub const DEFAULT_SIZE: u32 = 512;
    /// The overview camera's vertical field of view, in degrees.
    pub const OVERVIEW_FOV: f64 = 40.0;

    /// The scene of `h` before any choice: [`Scene::default_field`], a 512² image, the
    /// perspective overview camera that sees the whole domain, a colormap transfer
    /// function, default sampling and tone map.
    pub fn for_dataset(h: &Hierarchy, data: DataSource) -> Scene {
        Scene {
            data,
            field: Scene::default_field(h),
            image: ImageSize {
                width: Self::DEFAULT_SIZE,
                height: Self::DEFAULT_SIZE,
            },
            camera: Camera::overview(h.geometry(), Self::OVERVIEW_FOV),
            transfer_function: TransferFunction::default(),
            render: RenderOptions::default(),
            tone_map: ToneMap::default(),
        }
    }

    /// `density` where the dataset has it, else its first field (empty when it has none).
    pub fn default_field(h: &Hierarchy) -> String {
        if h.fields().iter().any(|f| f == "density") {
            "density".to_string()
        } else {
            h.fields().first().cloned().unwrap_or_default()
        }
    }

    /// Look along `axis` at the whole domain: with `height` given, the domain centred and
    /// letterboxed in `width` x `height` with square pixels; without, the height that
    /// gives square pixels over the domain.
    pub fn set_axis_view(
        &mut self,
        axis: Axis,
        geometry: &Geometry,
        width: u32,
        height: Option<u32>,
    ) {
        match height {
            Some(height) => {
                self.camera = Camera::axis_view_fitting(axis, geometry, width, height);
                self.image = ImageSize { width, height };
            }
            None => {
                self.camera = Camera::axis_view(axis, geometry);
                self.image = ImageSize {
                    width,
                    height: Camera::axis_view_height(axis, geometry, width),
                };
            }
        }
    }

    /// Whether a front end measures the exposure from the image when the user gave none:
    /// for projections made from defaults (their radiance is in the field's units, so no
    /// fixed exposure suits them), not for a scene file, whose exposure is kept so that
    /// it reproduces its image.
    pub fn auto_exposure_by_default(&self, from_scene_file: bool) -> bool {
        !from_scene_file && self.transfer_function == TransferFunction::Projection
    }
}
