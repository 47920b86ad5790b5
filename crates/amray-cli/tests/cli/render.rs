//! `amray render`: outputs, scene files that reproduce an image, and clear errors.

use crate::util::{amray, amray_ok, fixture};

fn read_npy(path: &std::path::Path) -> (Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    let shape_start = header.find("'shape': (").unwrap() + 10;
    let shape_end = header[shape_start..].find(')').unwrap() + shape_start;
    let shape: Vec<usize> = header[shape_start..shape_end]
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let data = bytes[10 + header_len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (shape, data)
}

/// `amray render` of `data`'s projection along z, 16 pixels wide, nearest samples.
fn projection_z<'a>(data: &'a std::path::Path, out: &'a std::path::Path) -> [&'a str; 12] {
    [
        "render",
        data.to_str().unwrap(),
        "--tf",
        "projection",
        "--view",
        "z",
        "--width",
        "16",
        "--interp",
        "nearest",
        "-o",
        out.to_str().unwrap(),
    ]
}

#[test]
fn projection_along_z_is_the_column_integral() {
    // two_level_f64: density = 1 + x + 2y + 3z at cell centres on [0,1]^3, level 0 of
    // 16³ cells, level 1 of 32³ cells over [0.25, 0.75]³. A point on a cell face belongs to
    // the cell above it (half-open cells).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.npy");
    let data = fixture("two_level_f64");
    amray_ok(&projection_z(&data, &out));
    let (shape, v) = read_npy(&out);
    assert_eq!(shape, vec![16, 16, 3]);
    for row in 0..16 {
        for col in 0..16 {
            let x = (col as f64 + 0.5) / 16.0;
            let y = 1.0 - (row as f64 + 0.5) / 16.0;
            let centre = |v: f64, n: f64| ((v * n).floor() + 0.5) / n;
            let refined = |v: f64| (0.25..0.75).contains(&v);
            let mut want = 0.0;
            for k in 0..32 {
                let z = (k as f64 + 0.5) / 32.0;
                let n = if refined(x) && refined(y) && refined(z) {
                    32.0
                } else {
                    16.0
                };
                want += (1.0 + centre(x, n) + 2.0 * centre(y, n) + 3.0 * centre(z, n)) / 32.0;
            }
            let got = v[(row * 16 + col) * 3] as f64;
            assert!(
                (got - want).abs() < 1e-5,
                "pixel ({col},{row}): {got} vs {want}"
            );
        }
    }
}

#[test]
fn a_saved_scene_reproduces_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.png");
    let b = dir.path().join("b.png");
    let scene = dir.path().join("scene.toml");
    let data = fixture("three_level_mixed_f32_be");
    amray_ok(&[
        "render",
        data.to_str().unwrap(),
        "--log",
        "--cmap",
        "magma",
        "--width",
        "48",
        "--height",
        "40",
        "--position",
        "3,-4,5",
        "--save-scene",
        scene.to_str().unwrap(),
        "-o",
        a.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("magma") && text.contains("log"), "{text}");
    amray_ok(&[
        "render",
        "--scene",
        scene.to_str().unwrap(),
        "-o",
        b.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn bad_requests_fail_clearly_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let data = fixture("two_level_f64");
    let out = dir.path().join("x.tiff");
    let r = amray(&[
        "render",
        data.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("tiff"));

    let out = dir.path().join("x.png");
    let r = amray(&[
        "render",
        data.to_str().unwrap(),
        "--field",
        "pressure",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("pressure") && err.contains("density") && err.contains("level_id"),
        "{err}"
    );

    let r = amray(&[
        "render",
        data.to_str().unwrap(),
        "--step",
        "0",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

/// A 32-pixel projection of data1 along z into `dir/name`, with `extra` arguments.
fn render_data1(
    dir: &std::path::Path,
    name: &str,
    extra: &[&str],
) -> (std::process::Output, std::path::PathBuf) {
    let out = dir.join(name);
    let mut args = vec![
        "render",
        "--synth",
        "data1",
        "--tf",
        "projection",
        "--view",
        "z",
        "--width",
        "32",
        "-o",
    ];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    (amray(&args), out)
}

/// True when a GPU render failed for want of an adapter and that is allowed (else the
/// failure is the test's).
pub fn skipped_without_adapter(gpu: &std::process::Output) -> bool {
    if gpu.status.success() {
        return false;
    }
    let err = String::from_utf8_lossy(&gpu.stderr);
    assert!(
        std::env::var("AMRAY_REQUIRE_GPU").as_deref() != Ok("1"),
        "AMRAY_REQUIRE_GPU=1 but the GPU render failed: {err}"
    );
    assert!(err.contains("no GPU adapter"), "{err}");
    eprintln!("note: skipping, no adapter: {err}");
    true
}

/// `--gpu-storage buffer` and `texture`: the GPU says which it used, and the images are
/// byte for byte the same.
#[test]
fn gpu_storage_does_not_change_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    for storage in ["texture", "buffer"] {
        let name = format!("{storage}.npy");
        let args = ["--backend", "gpu", "--gpu-storage", storage];
        let (gpu, path) = render_data1(dir.path(), &name, &args);
        if skipped_without_adapter(&gpu) {
            return;
        }
        let stdout = String::from_utf8_lossy(&gpu.stdout);
        assert!(
            stdout.contains(&format!("bricks in {storage}s")),
            "{stdout}"
        );
        images.push(std::fs::read(path).unwrap());
    }
    assert!(images[0].len() > 32 * 32 * 4);
    assert!(images[0] == images[1], "images differ by storage");
}

/// `--backend gpu --gpu-bricks f16`: the GPU says which bricks it used and the image is
/// the CPU's within the f16 tolerance (2e-3 of the maximum), yet not identical to it (the
/// f16 path is taken). Skipped without an adapter unless `AMRAY_REQUIRE_GPU=1`.
#[test]
fn gpu_f16_bricks_render_close_to_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| render_data1(dir.path(), name, extra);
    let (cpu, cpu_path) = render("cpu.npy", &[]);
    assert!(cpu.status.success());
    let (gpu, gpu_path) = render("gpu.npy", &["--backend", "gpu", "--gpu-bricks", "f16"]);
    if skipped_without_adapter(&gpu) {
        return;
    }
    let stdout = String::from_utf8_lossy(&gpu.stdout);
    assert!(stdout.contains("f16 bricks"), "{stdout}");
    let (shape, c) = read_npy(&cpu_path);
    let (gpu_shape, g) = read_npy(&gpu_path);
    assert_eq!(shape, gpu_shape);
    let max = c.iter().fold(0.0f32, |m, &v| m.max(v));
    let err = c
        .iter()
        .zip(&g)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()))
        / max;
    eprintln!("f16 vs cpu: {err:.2e} of max {max}");
    assert!(err > 0.0 && err <= 2e-3, "{err}");

    let (bad, _) = render("bad.npy", &["--backend", "gpu", "--gpu-bricks", "f64"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("f64"));
}

/// `--view z` with both `--width` and `--height` of another aspect than the domain's
/// shows the whole domain, centred, with empty margins (yt's letterboxing), not a crop.
#[test]
fn an_axis_view_of_another_aspect_is_letterboxed_not_cropped() {
    let dir = tempfile::tempdir().unwrap();
    let data = fixture("two_level_f64");
    let render = |w: &str, h: Option<&str>, name: &str| {
        let out = dir.path().join(name);
        let mut args = vec![
            "render",
            data.to_str().unwrap(),
            "--tf",
            "projection",
            "--view",
            "z",
            "--width",
            w,
            "-o",
            out.to_str().unwrap(),
        ];
        if let Some(h) = h {
            args.extend(["--height", h]);
        }
        amray_ok(&args);
        read_npy(&out)
    };
    let (shape, square) = render("32", None, "square.npy");
    assert_eq!(shape[..2], [32, 32]);
    let radiance = |img: &[f32], w: usize, x: usize, y: usize| img[(y * w + x) * shape[2]];
    for (w, h, dx, dy) in [("64", "32", 16, 0), ("32", "64", 0, 16)] {
        let (s, wide) = render(w, Some(h), &format!("{w}x{h}.npy"));
        let (width, height) = (s[1], s[0]);
        assert_eq!((width, height), (w.parse().unwrap(), h.parse().unwrap()));
        for y in 0..height {
            for x in 0..width {
                let v = radiance(&wide, width, x, y);
                let inside = (dx..dx + 32).contains(&x) && (dy..dy + 32).contains(&y);
                if inside {
                    let want = radiance(&square, 32, x - dx, y - dy);
                    assert!(
                        (v - want).abs() <= 1e-5 * want.abs(),
                        "{w}x{h} ({x},{y}): {v} vs {want}"
                    );
                } else {
                    assert_eq!(v, 0.0, "{w}x{h}: the margin at ({x},{y}) is not empty");
                }
            }
        }
    }
}

/// `--slice-precision` parses its three values and lists them for any other; a scene
/// saved from a slice render records the precision and reproduces the image.
#[test]
fn slice_precision_parses_and_a_saved_scene_reproduces() {
    let out = amray(&[
        "render",
        "--synth",
        "data1",
        "--slice-precision",
        "f64",
        "-o",
        "x.png",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("f64") && err.contains("f32, f16, u8"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let (a, b, scene) = (
        dir.path().join("a.npy"),
        dir.path().join("b.npy"),
        dir.path().join("s.toml"),
    );
    let base = [
        "render",
        "--synth",
        "data1",
        "--width",
        "48",
        "--backend",
        "slices",
    ];
    let mut first = base.to_vec();
    first.extend(["--slice-precision", "f32", "--exposure", "2", "-o"]);
    first.extend([a.to_str().unwrap(), "--save-scene", scene.to_str().unwrap()]);
    let stdout = amray_ok(&first);
    if !stdout.contains("backend slices-gpu") {
        eprintln!("note: no GPU adapter, the CPU slices ran: {stdout}");
    }
    let saved = std::fs::read_to_string(&scene).unwrap();
    assert!(saved.contains("slice_precision = \"f32\""), "{saved}");
    let mut again = vec![
        "render",
        "--scene",
        scene.to_str().unwrap(),
        "--backend",
        "slices",
    ];
    again.extend(["-o", b.to_str().unwrap()]);
    amray_ok(&again);
    let (shape, first) = read_npy(&a);
    assert_eq!(shape[..2], [48, 48]);
    assert_eq!(first, read_npy(&b).1);
    assert!(first.iter().any(|&v| v > 0.0), "the slices show something");
}

#[test]
fn max_level_leaves_out_the_finer_levels_and_is_saved_in_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let data = fixture("two_level_f64");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let base = projection_z(&data, &out);
        let stdout = amray_ok(&[&base[..], extra].concat());
        (stdout, std::fs::read(&out).unwrap())
    };
    let scene = dir.path().join("capped.toml");
    let (_, all) = render("all.npy", &[]);
    let (said, capped) = render(
        "capped.npy",
        &["--max-level", "0", "--save-scene", scene.to_str().unwrap()],
    );
    assert!(said.contains("levels above 0 left out"), "{said}");
    assert_ne!(capped, all, "level 1 refines the centre");
    let saved = std::fs::read_to_string(&scene).unwrap();
    assert!(saved.contains("max_level = 0"), "{saved}");
    // A cap at the finest level leaves everything: the default image, bit for bit.
    let (said, same) = render("same.npy", &["--max-level", "1"]);
    assert!(!said.contains("left out"), "{said}");
    assert_eq!(same, all);
}
