//! FITS output read back by an independent reader (`fitsrs`): the radiance planes
//! (three, or one for a projection) upright, bottom row first, big-endian float32; the
//! header's field, transfer function, units and, for an axis view of a real hierarchy,
//! a WCS whose pixel centres are the centres of the finest cells the rays hit (on the
//! Athena++ fixture, whose domain does not start at 0).

use std::io::Cursor;
use std::path::Path;

use amray::image::{FitsHeader, write_image, write_image_with};
use amray::{Axis, Camera, Image, ToneMap, TransferFunction};
use fitsrs::card::Value;
use fitsrs::{Fits, HDU, Pixels};

/// The header values and pixels of the primary HDU of the FITS file at `path`.
fn read_back(path: &Path) -> (Vec<u64>, fitsrs::hdu::header::ValueMap, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len() % 2880, 0);
    let mut fits = Fits::from_reader(Cursor::new(bytes));
    let Some(Ok(HDU::Primary(hdu))) = fits.next() else {
        panic!("no primary HDU in {}", path.display())
    };
    let naxis = hdu.get_header().get_xtension().get_naxis().to_vec();
    let values = (**hdu.get_header()).clone();
    let Pixels::F32(pixels) = fits.get_data(&hdu).pixels() else {
        panic!("not float32")
    };
    (naxis, values, pixels.collect())
}

fn string(v: &fitsrs::hdu::header::ValueMap, key: &str) -> String {
    match v.get(key) {
        Some(Value::String { value, .. }) => value.trim_end().to_string(),
        other => panic!("{key}: {other:?}"),
    }
}

fn real(v: &fitsrs::hdu::header::ValueMap, key: &str) -> f64 {
    match v.get(key) {
        Some(Value::Float { value, .. }) => *value,
        Some(Value::Integer { value, .. }) => *value as f64,
        other => panic!("{key}: {other:?}"),
    }
}

/// A 5 x 3 image whose every pixel and channel differ.
fn gradient() -> Image {
    let (w, h) = (5u32, 3u32);
    let radiance = (0..w * h)
        .map(|i| [i as f32, 100.0 + i as f32, -0.5 * i as f32])
        .collect();
    Image::from_parts(w, h, radiance, vec![[1.0; 3]; (w * h) as usize])
}

#[test]
fn three_planes_upright_without_a_header() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rgb.FITS");
    let img = gradient();
    write_image(&path, &img, &ToneMap::default()).unwrap();
    let (naxis, values, pixels) = read_back(&path);
    assert_eq!(naxis, [5, 3, 3]);
    assert_eq!(string(&values, "ORIGIN"), "amray");
    assert!(values.get("CTYPE1").is_none());
    let (w, h) = (5usize, 3usize);
    for c in 0..3 {
        for row in 0..h {
            for x in 0..w {
                // FITS row 0 is the bottom of the image: amray's last row.
                let got = pixels[(c * h + row) * w + x];
                assert_eq!(
                    got,
                    img.pixel(x as u32, (h - 1 - row) as u32)[c],
                    "{c} {row} {x}"
                );
            }
        }
    }
}

#[test]
fn an_axis_projection_has_one_plane_units_and_a_wcs_on_the_cells() {
    let athdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/athena/three_level/blast.out1.00003.athdf");
    let h = amray::io::open(&athdf).unwrap();
    let g = h.geometry();
    let finest = h.levels().last().unwrap().dx();
    let width = h.levels().last().unwrap().domain().size()[0] as u32;
    let height = Camera::axis_view_height(Axis::Z, g, width);
    let camera = Camera::axis_view(Axis::Z, g);
    let tf = TransferFunction::Projection;
    let header = FitsHeader::for_view(h.origin(), "density", &tf, &camera, width, height);
    let img = gradient_of(width, height);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("proj.fits");
    write_image_with(&path, &img, &ToneMap::default(), &header).unwrap();
    let (naxis, v, pixels) = read_back(&path);
    assert_eq!(naxis, [width as u64, height as u64]);
    assert_eq!(pixels.len(), (width * height) as usize);
    assert_eq!(pixels[0], img.pixel(0, height - 1)[0]);
    assert_eq!(string(&v, "FIELD"), "density");
    assert_eq!(string(&v, "TRANSFUN"), "projection");
    assert_eq!(string(&v, "BUNIT"), "code_density*code_length");
    assert_eq!(string(&v, "DATASET"), h.origin());
    assert_eq!(
        (string(&v, "CTYPE1"), string(&v, "CTYPE2")),
        ("X".into(), "Y".into())
    );
    assert_eq!(string(&v, "CUNIT1"), "code_length");
    // One pixel per finest cell: the first pixel's centre is the first cell's centre.
    for (n, a) in [(1, 0), (2, 1)] {
        let cdelt = real(&v, &format!("CDELT{n}"));
        assert!(
            (cdelt - finest[a]).abs() < 1e-12 * finest[a],
            "CDELT{n} {cdelt}"
        );
        let centre = g.prob_lo[a] + 0.5 * finest[a];
        let crval = real(&v, &format!("CRVAL{n}"));
        assert_eq!(real(&v, &format!("CRPIX{n}")), 1.0);
        assert!(
            (crval - centre).abs() < 1e-9,
            "CRVAL{n} {crval} vs {centre}"
        );
    }
    // A perspective view has no WCS.
    let persp = FitsHeader::for_view("d", "density", &tf, &Camera::overview(g, 40.0), 8, 8);
    assert!(persp.wcs.is_none() && persp.view.unwrap().starts_with("perspective"));
}

fn gradient_of(w: u32, h: u32) -> Image {
    let radiance = (0..w * h).map(|i| [i as f32; 3]).collect();
    Image::from_parts(w, h, radiance, vec![[1.0; 3]; (w * h) as usize])
}
