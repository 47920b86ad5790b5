//! Image output end to end: each writer's file read back by an independent decoder
//! (the `image` crate for PNG, the `exr` crate for EXR, a hand parser for NPY), format
//! dispatch, and atomicity (no partial or temporary files, old files kept on failure).

use std::fs;
use std::path::Path;

use amray::Error;
use amray::image::{
    EXR_CHANNELS, Image, ToneMap, to_rgb8, write_exr, write_image, write_npy, write_png,
};

/// A 4 x 3 image whose every value is distinct, so that any transposition, flip or
/// channel swap shows. The top row is bright red-ish, the bottom row dark.
fn test_image() -> Image {
    let (w, h) = (4u32, 3u32);
    let mut radiance = Vec::new();
    let mut transmittance = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as f32;
            radiance.push([
                1.0 - 0.3 * y as f32 + 0.01 * x as f32,
                0.02 * i,
                0.5 + 0.01 * i,
            ]);
            transmittance.push([0.9 - 0.05 * i, 0.5, 1e-6 * (i + 1.0)]);
        }
    }
    Image::from_parts(w, h, radiance, transmittance)
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn png_round_trips_the_tone_mapped_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.png");
    let img = test_image();
    let tone = ToneMap {
        exposure: 0.8,
        background: [0.0, 0.2, 1.0],
        srgb: true,
    };
    write_png(&path, &img, &tone).unwrap();
    let decoded = image::open(&path).unwrap();
    assert!(matches!(decoded, image::DynamicImage::ImageRgb8(_)));
    let rgb = decoded.into_rgb8();
    assert_eq!(rgb.dimensions(), (4, 3));
    assert_eq!(rgb.as_raw(), &to_rgb8(&img, &tone));
    // Row 0 of the file is row 0 of the image (the top).
    assert_eq!(
        rgb.get_pixel(1, 0).0,
        tone.apply(img.pixel(1, 0), img.pixel_transmittance(1, 0))
    );
    assert_eq!(listing(dir.path()), ["out.png"]);
}

/// A minimal NPY v1.0 reader, independent of the writer: (header dict text, data).
fn parse_npy(bytes: &[u8]) -> (String, Vec<f32>) {
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    assert_eq!(&bytes[6..8], [1, 0], "version 1.0");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + len])
        .unwrap()
        .to_string();
    let data = bytes[10 + len..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    (header, data)
}

#[test]
fn npy_is_float32_height_width_3_with_row_0_at_the_top() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.npy");
    let img = test_image();
    write_npy(&path, &img).unwrap();
    let (header, data) = parse_npy(&fs::read(&path).unwrap());
    assert!(header.contains("'descr': '<f4'"), "{header}");
    assert!(header.contains("'fortran_order': False"), "{header}");
    assert!(header.contains("'shape': (3, 4, 3)"), "{header}");
    assert_eq!(data.len(), 3 * 4 * 3);
    // C order [y][x][c]: the first row stored is the top row of the image.
    for y in 0..3 {
        for x in 0..4 {
            let at = ((y * 4 + x) * 3) as usize;
            assert_eq!(data[at..at + 3], img.pixel(x, y));
        }
    }
    assert_ne!(
        data[..3],
        data[data.len() - 3..],
        "top and bottom rows differ"
    );
    assert_eq!(listing(dir.path()), ["out.npy"]);
}

#[test]
fn exr_round_trips_radiance_and_transmittance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.exr");
    let img = test_image();
    write_exr(&path, &img).unwrap();

    let read = exr::prelude::read_first_flat_layer_from_file(&path).unwrap();
    let layer = &read.layer_data;
    assert_eq!(layer.size, exr::prelude::Vec2(4, 3));
    let mut names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    names.sort();
    let mut expected: Vec<String> = EXR_CHANNELS.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(names, expected);

    for channel in &layer.channel_data.list {
        let name = channel.name.to_string();
        let (source, c) = match name.as_str() {
            "R" => (img.radiance(), 0),
            "G" => (img.radiance(), 1),
            "B" => (img.radiance(), 2),
            "T.R" => (img.transmittance(), 0),
            "T.G" => (img.transmittance(), 1),
            "T.B" => (img.transmittance(), 2),
            other => panic!("unexpected channel {other}"),
        };
        let exr::prelude::FlatSamples::F32(samples) = &channel.sample_data else {
            panic!("channel {name} is not f32");
        };
        let want: Vec<f32> = source.iter().map(|p| p[c]).collect();
        // Lossless: bit-exact, and row-major from the top like the image.
        assert_eq!(samples, &want, "channel {name}");
    }
    assert_eq!(listing(dir.path()), ["out.exr"]);
}

#[test]
fn write_image_dispatches_on_the_extension_in_any_case() {
    let dir = tempfile::tempdir().unwrap();
    let img = test_image();
    let tone = ToneMap::default();
    for name in ["a.PNG", "b.Exr", "c.npy"] {
        write_image(&dir.path().join(name), &img, &tone).unwrap();
    }
    assert_eq!(&fs::read(dir.path().join("a.PNG")).unwrap()[1..4], b"PNG");
    assert_eq!(
        &fs::read(dir.path().join("b.Exr")).unwrap()[..4],
        [0x76, 0x2f, 0x31, 0x01]
    );
    assert_eq!(&fs::read(dir.path().join("c.npy")).unwrap()[1..6], b"NUMPY");
    assert_eq!(listing(dir.path()), ["a.PNG", "b.Exr", "c.npy"]);
}

#[test]
fn unknown_extension_is_a_typed_error_naming_the_path_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.tiff");
    let err = write_image(&path, &test_image(), &ToneMap::default()).unwrap_err();
    match &err {
        Error::UnknownImageFormat {
            path: p, extension, ..
        } => {
            assert_eq!(p, &path);
            assert_eq!(extension, "tiff");
        }
        other => panic!("unexpected error {other:?}"),
    }
    assert!(err.to_string().contains("out.tiff"), "{err}");
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn writing_into_a_missing_directory_fails_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let img = test_image();
    for name in ["out.png", "out.exr", "out.npy"] {
        let path = dir.path().join("missing").join(name);
        let err = write_image(&path, &img, &ToneMap::default()).unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        assert!(err.to_string().contains(name), "{err}");
    }
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn a_failed_encode_keeps_the_old_file_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let img = test_image();
    // An empty image cannot be encoded as PNG or EXR: the encoder fails after the
    // target already exists, which must then be left exactly as it was.
    let empty = Image::new(0, 0);
    for name in ["old.png", "old.exr"] {
        let path = dir.path().join(name);
        write_image(&path, &img, &ToneMap::default()).unwrap();
        let before = fs::read(&path).unwrap();
        let err = write_image(&path, &empty, &ToneMap::default()).unwrap_err();
        match &err {
            Error::Encode { path: p, .. } => assert_eq!(p, &path),
            other => panic!("unexpected error {other:?}"),
        }
        assert!(err.to_string().contains(name), "{err}");
        assert_eq!(fs::read(&path).unwrap(), before);
    }
    assert_eq!(listing(dir.path()), ["old.exr", "old.png"]);
}

#[test]
fn rewriting_replaces_the_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.npy");
    write_npy(&path, &test_image()).unwrap();
    write_npy(&path, &Image::new(1, 1)).unwrap();
    let (header, data) = parse_npy(&fs::read(&path).unwrap());
    assert!(header.contains("'shape': (1, 1, 3)"), "{header}");
    assert_eq!(data, [0.0; 3]);
    assert_eq!(listing(dir.path()), ["out.npy"]);
}
