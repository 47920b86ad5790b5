//! `amray bench`: a tiny suite writes the results JSON (machine, commit, per preset the kD
//! build and each backend's fps with its spread, or a note), paper.md with Table 1 and the
//! sections other measurements fill, and the plot; bad flags are refused by name.

use std::path::Path;

use crate::util::{amray, amray_ok};

/// A one-frame suite on data1 at 64×48 into `out`, with the extra arguments `more`.
fn tiny(out: &Path, more: &[&str]) -> String {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "bench",
        "--preset",
        "data1",
        "--repeat",
        "1",
        "--width",
        "64",
        "--height",
        "48",
        "--machine",
        "tiny",
        "--out",
        out,
    ];
    args.extend_from_slice(more);
    amray_ok(&args)
}

fn results(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("results/tiny.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn tiny_suite_writes_results_paper_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = tiny(dir.path(), &["--backend", "cpu"]);
    assert!(stdout.contains("data1"), "{stdout}");
    let r = results(dir.path());
    assert_eq!(r["machine"], "tiny");
    for key in ["cpu_model", "commit", "date"] {
        assert!(!r[key].as_str().unwrap().is_empty(), "{key}: {r}");
    }
    assert!(r["hardware_threads"].as_u64().unwrap() >= 1);
    assert!(r["date"].as_str().unwrap().ends_with('Z'));
    assert_eq!(
        (r["width"].as_u64(), r["height"].as_u64()),
        (Some(64), Some(48))
    );
    assert_eq!(r["repeat"], 1);
    assert!(r["adapter"].is_null(), "no GPU backend was asked for");
    let presets = r["presets"].as_array().unwrap();
    assert_eq!(presets.len(), 1);
    let p = &presets[0];
    assert_eq!(p["preset"], "data1");
    assert!(p["patches"].as_u64().unwrap() > 10);
    assert!(p["leaves"].as_u64().unwrap() >= p["patches"].as_u64().unwrap());
    let kd = &p["kd_build_ms"];
    let (lo, med, hi) = (
        kd["min"].as_f64().unwrap(),
        kd["median"].as_f64().unwrap(),
        kd["max"].as_f64().unwrap(),
    );
    assert!(0.0 < lo && lo <= med && med <= hi, "{kd}");
    let rows = p["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["backend"], "cpu");
    let fps = &rows[0]["fps"];
    assert_eq!(fps["n"], 1);
    assert!(fps["median"].as_f64().unwrap() > 0.0);
    assert_eq!(fps["min"], fps["max"]);
    assert!(rows[0]["samples_per_frame"].as_u64().unwrap() > 0);
    let detail = &p["cpu_detail"];
    assert!(
        detail["physical_cost_ratio"].as_f64().unwrap() > 0.0,
        "{detail}"
    );
    assert!(
        detail["packets_speedup"].as_f64().unwrap() > 0.0,
        "{detail}"
    );
    assert!(p["gpu_detail"].is_null());

    let md = std::fs::read_to_string(dir.path().join("paper.md")).unwrap();
    assert!(md.contains("## Table 1"), "{md}");
    // The paper's row and ours.
    assert!(md.contains("| data1 | 65 | 19 | 59 | 0.32 |"), "{md}");
    let ours = md
        .lines()
        .find(|l| l.starts_with(&format!("| data1 | 65 | {} |", p["patches"])))
        .unwrap_or_else(|| panic!("no row of ours in\n{md}"));
    assert!(
        ours.contains("not run"),
        "slices were not asked for: {ours}"
    );
    assert!(
        md.contains("## Image quality") && md.contains("## yt"),
        "{md}"
    );
    let png = std::fs::read(dir.path().join("paper-fps.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn paper_md_includes_the_other_measurements_verbatim() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("quality.md"), "PSNR table here\n").unwrap();
    std::fs::write(dir.path().join("yt.md"), "| yt | 1 s |\n").unwrap();
    tiny(dir.path(), &["--backend", "cpu"]);
    let md = std::fs::read_to_string(dir.path().join("paper.md")).unwrap();
    let quality = md.find("## Image quality").unwrap();
    let yt = md.find("## yt").unwrap();
    let psnr = md.find("PSNR table here").unwrap();
    assert!(quality < psnr && psnr < yt, "{md}");
    assert!(md[yt..].contains("| yt | 1 s |"), "{md}");
}

#[test]
fn every_backend_asked_for_gets_a_row_with_fps_or_a_note() {
    let dir = tempfile::tempdir().unwrap();
    // With AMRAY_REQUIRE_GPU=1 (CI, lavapipe) the GPU slices must run too; without it a
    // missing adapter may be a note, but the CPU backends always measure.
    let require_gpu = std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1");
    tiny(dir.path(), &["--backend", "slices-cpu,cpu,slices-gpu,cpu"]);
    let r = results(dir.path());
    let rows = r["presets"][0]["rows"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["backend"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["slices-cpu", "cpu", "slices-gpu"],
        "repeats dropped, order kept"
    );
    for row in rows {
        let has_fps = row["fps"].is_object();
        let has_note = row["note"].is_string();
        assert!(has_fps != has_note, "{row}");
        let must_run = row["backend"] != "slices-gpu" || require_gpu;
        assert!(has_fps || !must_run, "{row}");
        if has_fps {
            assert!(row["fps"]["median"].as_f64().unwrap() > 0.0, "{row}");
        }
    }
}

#[test]
fn json_prints_the_report_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = tiny(dir.path(), &["--backend", "cpu", "--json"]);
    let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["presets"][0]["rows"][0]["backend"], "cpu");
    assert!(!dir.path().join("paper.md").exists());
    assert!(!dir.path().join("results").exists());
}

#[test]
fn bad_flags_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--repeat", "0"], "--repeat"),
        (&["--backend", "cpu,vulkan"], "vulkan"),
        (&["--preset", "data9"], "data9"),
        (&["--machine", "../x"], "--machine"),
        (&["--width", "0"], "--width"),
    ];
    for (args, named) in cases {
        let mut all = vec!["bench", "--out", out];
        all.extend_from_slice(args);
        let o = amray(&all);
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(named), "{args:?}: {err}");
    }
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
    let help = amray_ok(&["bench", "--help"]);
    assert!(
        help.contains("slices-cpu") && help.contains("--repeat"),
        "{help}"
    );
}
