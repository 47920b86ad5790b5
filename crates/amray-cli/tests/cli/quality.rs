//! `amray quality` and `amray render --reference`.

use crate::util::{amray, amray_ok};

#[test]
fn quality_on_data1_writes_its_tables_json_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let stdout = amray_ok(&[
        "quality",
        "--preset",
        "data1",
        "--width",
        "64",
        "--height",
        "48",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.contains("raycast 0.5"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("results/quality-data1.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["preset"], "data1");
    let tfs = json["quality"]["transfer_functions"].as_array().unwrap();
    let names: Vec<&str> = tfs.iter().map(|t| t["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["colormap", "physical", "figure6"]);
    for tf in tfs {
        let rows = tf["rows"].as_array().unwrap();
        let psnr = |step: f64| {
            rows.iter()
                .find(|r| r["method"] == "raycast" && r["step"] == step)
                .unwrap()["whole"]["linear"]["psnr"]
                .as_f64()
                .unwrap()
        };
        // Finer steps are closer to the reference.
        assert!(psnr(0.25) > psnr(0.5) && psnr(0.5) > psnr(2.0), "{tf}");
        let mask = tf["mask_pixels"].as_u64().unwrap();
        assert!(mask > 0 && mask < 64 * 48, "{mask}");
        // Slices: a measured row, or one that says why it is not.
        for r in rows.iter().filter(|r| r["method"] == "slices") {
            assert!(r["whole"].is_object() || r["note"].is_string(), "{r}");
        }
    }
    let md = std::fs::read_to_string(out.join("quality.md")).unwrap();
    assert!(md.contains("amray quality --preset data1"), "{md}");
    assert!(
        md.contains("| raycast 0.25 |") && md.contains("Figure 6"),
        "{md}"
    );
    let png = image::open(out.join("figure6.png")).unwrap();
    // Four panels a row, 4 pixels apart, under label bands of 18 pixels at this width.
    assert_eq!(
        (png.width(), png.height()),
        (4 * 64 + 3 * 4, 2 * (48 + 18) + 4)
    );
}

#[test]
fn render_reference_says_so_and_refuses_a_step() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ref.npy");
    let out = path.to_str().unwrap();
    let args = [
        "render", "--synth", "data1", "--width", "24", "--height", "16", "-o", out,
    ];
    let stdout = amray_ok(&[&args[..], &["--reference"]].concat());
    assert!(
        stdout.contains("converged reference: step 0.05"),
        "{stdout}"
    );
    let reference = std::fs::read(&path).unwrap();
    amray_ok(&args);
    assert_ne!(
        std::fs::read(&path).unwrap(),
        reference,
        "the same image as step 0.5"
    );
    let refused = amray(&[&args[..], &["--reference", "--step", "0.1"]].concat());
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--step"));
}
