//! `amray render --memory-budget`: a dataset on disk four times larger than the budget
//! renders to the in-core image bit for bit, in less memory than in core; bad budgets
//! are errors naming the flag or the scene key.

use crate::util::{amray, amray_ok};

/// The process peak the CLI reports after "process peak ", in MiB.
fn process_peak(stdout: &str) -> f64 {
    let at = stdout
        .find("process peak ")
        .expect("a budgeted render reports its peak");
    let rest = &stdout[at + "process peak ".len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn a_budget_a_quarter_of_the_field_gives_the_in_core_image_in_less_memory() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data3.plt");
    let data = data.to_str().unwrap();
    // data3's density is 20 MiB as f32; patches of at most 16³ cells (16 KiB).
    amray_ok(&[
        "convert",
        "--synth",
        "data3",
        "--max-grid-size",
        "16",
        "-o",
        data,
    ]);
    let render = |out: &str, extra: &[&str]| {
        let out = dir.path().join(out);
        let mut args = vec![
            "render",
            data,
            "--field",
            "density",
            "--width",
            "120",
            "--height",
            "100",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        (amray_ok(&args), std::fs::read(out).unwrap())
    };
    let (_, in_core) = render("in_core.npy", &[]);
    let (report, budgeted) = render("budget.npy", &["--memory-budget", "5MiB"]);
    assert!(
        in_core == budgeted,
        "the budgeted image differs from the in-core one"
    );
    // With the physical model: two fields' bricks per region.
    let phys = ["--tf", "physical"];
    let (_, a) = render("phys_in_core.npy", &phys);
    let (_, b) = render(
        "phys_budget.npy",
        &[&phys[..], &["--memory-budget", "5MiB"]].concat(),
    );
    assert!(a == b, "the budgeted physical image differs");
    // The cache never held more than the budget; the process stayed well under the
    // in-core one, which holds every patch and brick of the field (> 40 MiB).
    assert!(
        report.contains("cache peak 5.0 MiB") || report.contains("cache peak 4."),
        "{report}"
    );
    let (in_core_report, _) = render("again.npy", &["--memory-budget", "1GiB"]);
    let whole = process_peak(&in_core_report);
    let small = process_peak(&report);
    assert!(
        small + 20.0 < whole,
        "budgeted peak {small} MiB, in-core {whole} MiB"
    );
}

#[test]
fn bad_budgets_name_the_flag_or_the_key() {
    for bad in ["0", "12 parsecs", "-3GiB", "NaN"] {
        let out = amray(&[
            "render",
            "--synth",
            "data1",
            "-o",
            "/dev/null/x.png",
            "--memory-budget",
            bad,
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--memory-budget"), "{bad}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[render]\nmemory_budget = \"lots\"\n").unwrap();
    let out = amray(&[
        "render",
        "--synth",
        "data1",
        "--scene",
        scene.to_str().unwrap(),
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("memory_budget") && err.contains("lots"),
        "{err}"
    );
}

#[test]
fn a_movie_under_a_budget_has_the_in_core_frames_and_resumes_under_another() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let movie = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "movie",
            "--synth",
            "data1",
            "--orbit",
            "90",
            "--frames",
            "2",
            "--width",
            "48",
            "--height",
            "40",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        amray_ok(&args)
    };
    movie(&a, &[]);
    movie(&b, &["--memory-budget", "256KiB"]);
    for f in ["frame_0000.png", "frame_0001.png"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // Another budget draws the same frames: the rerun reuses them.
    let again = movie(&b, &["--memory-budget", "1MiB"]);
    assert!(again.contains("2 reused"), "{again}");
}

#[test]
fn the_gpu_under_a_memory_or_device_budget_draws_the_unbudgeted_image() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "render",
            "--synth",
            "data2",
            "--backend",
            "gpu",
            "--width",
            "64",
            "--height",
            "56",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        (amray(&args), out)
    };
    let (whole, a) = render("whole.npy", &[]);
    if crate::render::skipped_without_adapter(&whole) {
        return;
    }
    let a = std::fs::read(a).unwrap();
    for (name, extra) in [
        ("host.npy", ["--memory-budget", "1MiB"]),
        ("device.npy", ["--device-budget", "1MiB"]),
    ] {
        let (out, b) = render(name, &extra);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(a == std::fs::read(b).unwrap(), "{extra:?}: another image");
    }
}
