//! Hostile inputs: sizes, steps, ranges, exposures and scene files that once crashed,
//! hung or silently gave a wrong image are refused, each with a message naming the flag
//! (or the scene file and key) and the rule.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{amray, amray_ok};

/// Run `amray render --synth data1 -o DIR/x.png` with `extra`, require failure, and
/// return stderr.
fn refused(dir: &Path, extra: &[&str]) -> String {
    let out = dir.join("x.png");
    let mut args = vec!["render", "--synth", "data1", "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let r = amray(&args);
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(!r.status.success(), "amray {args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(!out.exists(), "{args:?} wrote an image");
    err
}

/// Each of `cases` is refused with a message containing every one of `needles`.
fn check(cases: &[&[&str]], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    for extra in cases {
        let err = refused(dir.path(), extra);
        for n in needles {
            assert!(err.contains(n), "{extra:?}: expected {n:?} in: {err}");
        }
    }
}

#[test]
fn image_sizes_beyond_the_limits_are_refused_before_allocating() {
    check(
        &[
            &["--width", "1000000000", "--height", "1000000000"],
            &["--width", "1000000000", "--height", "1"],
            &["--width", "0"],
        ],
        &["--width", "16384"],
    );
    check(&[&["--width", "100000", "--height", "100000"]], &["16384"]);
    check(
        &[&["--width", "16384", "--height", "16384"]],
        &["--width and --height", "pixels"],
    );
}

#[test]
fn steps_too_small_or_not_positive_are_refused() {
    check(
        &[
            &["--step", "1e-9"],
            &["--step", "1e-300"],
            &["--step", "0"],
            &["--step", "nan"],
        ],
        &["--step", "[0.001, 1000]"],
    );
}

#[test]
fn ranges_that_map_nothing_are_refused() {
    check(
        &[&["--range", "nan,1"], &["--range", "5,1"]],
        &["--range", "low < high"],
    );
    check(&[&["--range", "-1,1", "--log"]], &["--range", "positive"]);
}

#[test]
fn exposures_terminations_opacities_and_backgrounds_are_checked() {
    check(
        &[
            &["--exposure", "nan"],
            &["--exposure", "0"],
            &["--exposure", "-1"],
        ],
        &["--exposure", "positive number or auto"],
    );
    check(
        &[
            &["--termination", "-0.5"],
            &["--termination", "2"],
            &["--termination", "nan"],
        ],
        &["--termination", "(0, 1]"],
    );
    check(
        &[&["--opacity-scale", "0"], &["--opacity-scale", "-5"]],
        &["--opacity-scale", "positive"],
    );
    check(
        &[&["--background", "nan,nan,nan"]],
        &["--background", "finite"],
    );
}

#[test]
fn a_zero_up_vector_is_named_as_zero() {
    check(&[&["--up", "0,0,0"]], &["--up", "zero"]);
}

/// A valid scene file of data1 in `dir`, as `--save-scene` writes it.
fn saved_scene(dir: &Path) -> String {
    let scene = dir.join("base.toml");
    amray_ok(&[
        "render",
        "--synth",
        "data1",
        "--width",
        "8",
        "-o",
        dir.join("base.png").to_str().unwrap(),
        "--save-scene",
        scene.to_str().unwrap(),
    ]);
    std::fs::read_to_string(scene).unwrap()
}

/// Render the scene `text`, require failure, and return stderr.
fn scene_refused(dir: &Path, text: &str) -> String {
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let r = amray(&[
        "render",
        "--scene",
        path.to_str().unwrap(),
        "-o",
        dir.join("y.png").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(!r.status.success(), "the scene was accepted:\n{text}");
    assert!(
        err.contains("bad.toml"),
        "the error does not name the file: {err}"
    );
    err
}

#[test]
fn scene_values_are_errors_naming_the_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let base = saved_scene(dir.path());
    let with_render = |line: &str| base.replace("[render]\n", &format!("[render]\n{line}\n"));
    let e = scene_refused(dir.path(), &base.replace("step = 0.5", "step = 0.0"));
    assert!(
        e.contains("key render.step") && e.contains("[0.001, 1000]"),
        "{e}"
    );
    let points = |p: &str| {
        base.replace(
            "points = [[0.0, 0.0], [1.0, 1.0]]",
            &format!("points = {p}"),
        )
    };
    assert_ne!(
        points("[]"),
        base,
        "the saved scene has the default opacity points"
    );
    for (p, why) in [
        ("[]", "at least one"),
        ("[[0.5, 0.0], [0.2, 1.0]]", "sorted"),
        ("[[nan, 0.0], [1.0, 1.0]]", "finite"),
        ("[[0.0, nan], [1.0, 1.0]]", "finite"),
    ] {
        let e = scene_refused(dir.path(), &points(p));
        assert!(
            e.contains("key transfer_function.opacity.points") && e.contains(why),
            "{p}: {e}"
        );
    }
    let e = scene_refused(dir.path(), &with_render("steps = 0.25"));
    assert!(e.contains("steps"), "{e}");
    let e = scene_refused(
        dir.path(),
        &base.replace("[camera]\n", "[camera]\nzoom = 2.0\n"),
    );
    assert!(e.contains("zoom"), "{e}");
    let e = scene_refused(
        dir.path(),
        &base.replace(
            "[transfer_function]\n",
            "[transfer_function]\nopacity_scal = 2.0\n",
        ),
    );
    assert!(e.contains("opacity_scal"), "{e}");
    let e = scene_refused(
        dir.path(),
        &base.replace("[data]\n", "[data]\npath = \"somewhere\"\n"),
    );
    assert!(e.contains("key data") && e.contains("both"), "{e}");
}

#[test]
fn scene_files_that_are_no_regular_files_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("scene.fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    for scene in [Path::new("/dev/zero"), fifo.as_path()] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_amray"))
            .args(["render", "--scene", scene.to_str().unwrap(), "-o"])
            .arg(dir.path().join("z.png"))
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > Duration::from_secs(30) {
                child.kill().unwrap();
                panic!("amray render --scene {} hangs", scene.display());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            err.contains("not a regular file"),
            "{}: {err}",
            scene.display()
        );
    }
}

#[test]
fn a_flag_is_named_only_for_the_values_it_set() {
    let dir = tempfile::tempdir().unwrap();
    let base = saved_scene(dir.path());
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        base.replace("opacity_scale = 10.0", "opacity_scale = 0.0"),
    )
    .unwrap();
    let out = dir.path().join("o.png");
    let r = amray(&[
        "render",
        "--scene",
        bad.to_str().unwrap(),
        "--tf",
        "colormap",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    // The scene's colormap was kept, so its bad value is the file's, not --tf's.
    assert!(
        err.contains("bad.toml, key transfer_function.opacity_scale"),
        "{err}"
    );
    // A scene's exposure that --exposure auto replaces is not checked.
    std::fs::write(&bad, base.replace("exposure = 1.0", "exposure = 0.0")).unwrap();
    let args = [
        "render",
        "--scene",
        bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    assert!(!amray(&args).status.success());
    let mut auto = args.to_vec();
    auto.extend(["--exposure", "auto"]);
    amray_ok(&auto);
}
