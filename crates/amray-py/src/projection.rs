//! `amray.projection`'s pixel grid and render: a hierarchy's field integrated along an
//! axis on **one pixel per finest-level cell** over the whole domain, the grid on which
//! amray's ray through each pixel centre (nearest reconstruction) sees exactly the cells
//! that yt's area-weighted buffer (`ds.proj(...).to_frb(...)`) averages over each pixel,
//! so the two agree to float32 accumulation (bench/yt.md: 4e-7 of the maximum). Other
//! pixel sizes would need yt's area weighting, which this does not offer.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use amray::{CpuRenderer, Interpolation, Provenance, Scene, TransferFunction};

use crate::errors::{detached, from_amray};
use crate::hierarchy::PyHierarchy;
use crate::scene::parse_axis;

/// The line integral of `field` of `hierarchy` along `axis`, as a float64 array of
/// shape `(n_vertical, n_horizontal)` in yt's orientation: image axes as yt's
/// projections (z: x right, y up; x: y, z; y: z, x), row 0 at the lowest coordinate,
/// one pixel per finest-level cell. Values are in the hierarchy's units (field × length).
#[pyfunction]
pub fn projection<'py>(
    py: Python<'py>,
    hierarchy: &PyHierarchy,
    field: String,
    axis: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let axis = parse_axis(axis)?;
    let h = hierarchy.hierarchy();
    let (_, ih, iv) = axis.axes();
    let finest = h
        .levels()
        .last()
        .ok_or_else(|| PyValueError::new_err("the hierarchy has no levels"))?;
    let dx = finest.dx();
    let ext = h.geometry().extent();
    if ((dx[ih] - dx[iv]) / dx[ih]).abs() > 1e-9 {
        return Err(PyValueError::new_err(format!(
            "projection along {axis:?}: the finest cells are {} x {} in the image plane; \
             one pixel per cell needs square cells",
            dx[ih], dx[iv]
        )));
    }
    let cells = |a: usize| (ext[a] / dx[a]).round();
    let (nh, nv) = (cells(ih), cells(iv));
    let size = |n: f64| {
        u32::try_from(n as u64).map_err(|_| {
            PyValueError::new_err(format!("projection: {n} pixels per side is too many"))
        })
    };
    let (width, height) = (size(nh)?, size(nv)?);
    let mut scene = Scene::for_dataset(h, hierarchy.source.clone());
    scene.field = field;
    scene.transfer_function = TransferFunction::Projection;
    scene.render.interpolation = Interpolation::Nearest;
    scene.set_axis_view(axis, h.geometry(), width, Some(height));
    let radiance = detached(py, || {
        let provenance = Provenance::defaults();
        scene.check(&provenance).map_err(from_amray)?;
        scene.check_fields(h, &provenance).map_err(from_amray)?;
        let renderer = CpuRenderer::new(h, &scene.field).map_err(from_amray)?;
        let optics = renderer
            .optics(&scene.transfer_function)
            .map_err(from_amray)?;
        let (image, _) = renderer
            .render(&scene.camera, width, height, &optics, &scene.render)
            .map_err(from_amray)?;
        // amray's row 0 is the top of the image; yt's buffer starts at the lowest row.
        Ok(image
            .radiance()
            .chunks(width as usize)
            .rev()
            .flatten()
            .map(|p| f64::from(p[0]))
            .collect::<Vec<f64>>())
    })?;
    Ok(PyArray1::from_vec(py, radiance)
        .reshape([height as usize, width as usize])?
        .into_any())
}
