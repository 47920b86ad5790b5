//! `amray movie` and time series in `amray render`: frames of the Enzo `series` fixture
//! (DD0000..DD0002 at t = 0, 1, 2), resuming after a kill, ranges fixed across outputs,
//! and clear errors for patterns that match nothing.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use crate::util::{amray, amray_ok, fixture};

fn series(name: &str) -> String {
    fixture("enzo/series")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

fn frames(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with("frame_") && n.ends_with(".png")
        })
        .collect();
    v.sort();
    v
}

fn others(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            !(n.starts_with("frame_") && n.ends_with(".png"))
                && n != "movie.mp4"
                && n != "movie.toml"
        })
        .collect()
}

fn png_size(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap();
    (img.width(), img.height())
}

#[test]
fn orbit_movie_of_the_series_writes_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let pattern = series("DD*/DD*");
    let stdout = amray_ok(&[
        "movie",
        &pattern,
        "--orbit",
        "360",
        "--frames",
        "6",
        "--width",
        "64",
        "--label-time",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.contains("6 frames over 3 outputs"), "{stdout}");
    assert!(stdout.contains("6 rendered, 0 reused"), "{stdout}");
    let f = frames(&out);
    assert_eq!(f.len(), 6);
    for p in &f {
        assert_eq!(png_size(p), (64, 64));
    }
    // An orbit moves the camera: consecutive frames differ.
    assert_ne!(std::fs::read(&f[0]).unwrap(), std::fs::read(&f[1]).unwrap());
    assert!(
        stdout.contains("movie.mp4") || stdout.contains("ffmpeg is not on the PATH"),
        "{stdout}"
    );
    assert!(others(&out).is_empty(), "{:?}", others(&out));
}

/// A rerun into the same directory with other settings is refused, naming what differs,
/// and leaves the frames as they were; the same settings reuse them.
#[test]
fn movie_with_other_settings_does_not_mix_its_frames_with_earlier_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out_s = out.to_str().unwrap();
    let args = |degrees: &'static str, width: &'static str| {
        vec![
            "movie", "--synth", "data1", "--orbit", degrees, "--frames", "3", "--width", width,
            "-o", out_s,
        ]
    };
    amray_ok(&args("90", "32"));
    assert!(out.join("movie.toml").is_file());
    let contents = || -> Vec<Vec<u8>> {
        frames(&out)
            .iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect()
    };
    let before = contents();
    assert_eq!(before.len(), 3);
    for (changed, a) in [
        ("path.orbit.degrees", args("45", "32")),
        ("scene.image.width", args("90", "40")),
    ] {
        let o = amray(&a);
        assert!(!o.status.success());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains("holds frames of another movie"), "{stderr}");
        assert!(stderr.contains(changed), "{stderr}");
        assert_eq!(contents(), before, "frames changed");
    }
    let stdout = amray_ok(&args("90", "32"));
    assert!(stdout.contains("0 rendered, 3 reused"), "{stdout}");
}

#[test]
fn movie_killed_midway_resumes_and_keeps_earlier_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out_s = out.to_str().unwrap().to_string();
    let pattern = series("DD*");
    // Enough work that the kill lands before the end.
    let args = [
        "movie",
        pattern.as_str(),
        "--orbit",
        "90",
        "--frames",
        "120",
        "--width",
        "96",
        "--step",
        "0.1",
        "-o",
        out_s.as_str(),
    ];
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_amray"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if out.is_dir() && frames(&out).len() >= 3 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "movie ended before the kill"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no frames appear"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before: Vec<(PathBuf, SystemTime)> = frames(&out)
        .into_iter()
        .map(|p| {
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            (p, t)
        })
        .collect();
    assert!(before.len() < 120, "killed after the last frame");
    let stdout = amray_ok(&args);
    assert!(
        stdout.contains(&format!(
            "{} rendered, {} reused",
            120 - before.len(),
            before.len()
        )),
        "{stdout}"
    );
    for (p, t) in &before {
        assert_eq!(
            std::fs::metadata(p).unwrap().modified().unwrap(),
            *t,
            "{} was rewritten",
            p.display()
        );
    }
    let after = frames(&out);
    assert_eq!(after.len(), 120);
    for (i, p) in after.iter().enumerate() {
        assert_eq!(p.file_name().unwrap(), format!("frame_{i:04}.png").as_str());
        assert_eq!(png_size(p), (96, 96));
    }
    assert!(others(&out).is_empty(), "left behind: {:?}", others(&out));
}

#[test]
fn series_render_is_sorted_by_time_with_one_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.png");
    // Given newest first: the images are numbered in time order regardless.
    let stdout = amray_ok(&[
        "render",
        &series("DD0002"),
        &series("DD0000/DD0000"),
        &series("DD0001"),
        "--tf",
        "colormap",
        "--width",
        "32",
        "-o",
        out.to_str().unwrap(),
    ]);
    let lines: Vec<&str> = stdout.lines().filter(|l| l.contains("s_000")).collect();
    assert_eq!(lines.len(), 3, "{stdout}");
    let mut ranges = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        assert!(l.contains(&format!("s_{i:04}.png: t = {i} (")), "{l}");
        assert!(l.contains(&format!("DD000{i}")), "{l}");
        ranges.push(l.split("range").nth(1).unwrap().to_string());
        assert!(dir.path().join(format!("s_{i:04}.png")).is_file());
    }
    assert!(ranges.iter().all(|r| *r == ranges[0]), "{ranges:?}");
    assert!(stdout.contains("fixed for every frame"), "{stdout}");
}

#[test]
fn a_pattern_matching_nothing_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let nothing = series("XX*");
    let o = amray(&["render", &nothing, "-o", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no dataset matches") && err.contains("XX*"),
        "{err}"
    );
    let bad = series("DD[");
    let o = amray(&["movie", &bad, "-o", dir.path().join("m").to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad pattern"), "{err}");
}

#[test]
fn a_movie_refuses_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let o = amray(&[
        "movie",
        "--synth",
        "data1",
        "--reference",
        "--frames",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--reference"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn slice_frames_are_not_reused_by_a_ray_caster_movie() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out_s = out.to_str().unwrap();
    let args = |backend: &'static str| {
        vec![
            "movie",
            "--synth",
            "data1",
            "--frames",
            "2",
            "--width",
            "24",
            "--backend",
            backend,
            "-o",
            out_s,
        ]
    };
    amray_ok(&args("slices-cpu"));
    let o = amray(&args("cpu"));
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("renderer"), "{stderr}");
    let stdout = amray_ok(&args("slices-cpu"));
    assert!(stdout.contains("0 rendered, 2 reused"), "{stdout}");
}
