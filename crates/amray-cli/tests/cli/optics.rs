//! `amray optics`: the colour plot and the reddening strip are valid PNGs of the
//! expected size whose pixels show the model's physics (hotter is bluer, absorption
//! reddens), and bad arguments fail clearly.

use std::path::Path;

use image::RgbImage;

use crate::util::{amray, amray_ok};

fn read_png(path: &Path) -> RgbImage {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is a PNG",
        path.display()
    );
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8()
}

fn is_white(p: &image::Rgb<u8>) -> bool {
    p.0 == [255, 255, 255]
}

#[test]
fn plot_is_a_png_whose_colour_strip_goes_from_red_to_blue() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("colors.png");
    let stdout = amray_ok(&["optics", "--plot", out.to_str().unwrap()]);
    assert!(stdout.contains("filters R,V,B"), "{stdout}");
    let img = read_png(&out);
    assert_eq!(img.dimensions(), (800, 600));
    // The strip is the lowest band of non-white rows: find a row in it, from the bottom.
    let row = (0..img.height())
        .rev()
        .find(|&y| {
            (0..img.width())
                .filter(|&x| !is_white(img.get_pixel(x, y)))
                .count()
                > 400
        })
        .expect("a colour strip at the bottom");
    let lit: Vec<u32> = (0..img.width())
        .filter(|&x| !is_white(img.get_pixel(x, row)))
        .collect();
    let (cold, hot) = (
        img.get_pixel(lit[0], row).0,
        img.get_pixel(*lit.last().unwrap(), row).0,
    );
    eprintln!("strip row {row}: 10^2 K {cold:?}, 10^6 K {hot:?}");
    // 10² K: red only. 10⁶ K (Rayleigh–Jeans): blue brightest, red and green well below.
    assert!(cold[0] > 200 && cold[1] < 30 && cold[2] < 30, "{cold:?}");
    assert!(hot[2] == 255 && hot[0] < 200 && hot[1] < 200, "{hot:?}");
    // The strip is continuous: every column between its ends is coloured.
    assert_eq!(lit.len() as u32, lit.last().unwrap() - lit[0] + 1);
    // The curves are drawn in the channel colours: some strongly blue pixels above.
    let blue = img
        .pixels()
        .filter(|p| p.0[2] > 200 && p.0[0] < 60 && p.0[1] < 60)
        .count();
    assert!(blue > 500, "{blue} blue curve pixels");
}

#[test]
fn plot_with_other_filters_and_width() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ubv.png");
    let stdout = amray_ok(&[
        "optics",
        "--plot",
        out.to_str().unwrap(),
        "--filters",
        "I,V,U",
        "--plot-width",
        "600",
    ]);
    assert!(stdout.contains("filters I,V,U"), "{stdout}");
    assert_eq!(read_png(&out).dimensions(), (600, 450));
}

/// Mean colour of each of `n` side-by-side `w`-wide panels, over their top `w` rows
/// (the labels are below).
fn panel_means(img: &RgbImage, n: u32, w: u32) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let mut sum = [0.0; 3];
            for y in 0..w {
                for x in k * w..(k + 1) * w {
                    let p = img.get_pixel(x, y).0;
                    for c in 0..3 {
                        sum[c] += f64::from(p[c]);
                    }
                }
            }
            sum.map(|s| s / f64::from(w * w))
        })
        .collect()
}

#[test]
fn reddening_strip_has_five_panels_that_get_redder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("strip.png");
    let stdout = amray_ok(&[
        "optics",
        "--reddening",
        out.to_str().unwrap(),
        "--width",
        "96",
    ]);
    assert!(
        stdout.contains("absorption scales") && stdout.contains("0, 10000, 20000, 40000, 80000"),
        "{stdout}"
    );
    let img = read_png(&out);
    assert_eq!(img.width(), 5 * 96);
    assert!(img.height() > 96, "a label band under the panels");
    let means = panel_means(&img, 5, 96);
    let ratios: Vec<f64> = means.iter().map(|m| m[0] / m[2]).collect();
    eprintln!("panel means {means:?}, R/B {ratios:?}");
    assert!(
        ratios.windows(2).all(|r| r[1] > r[0]),
        "R/B grows with absorption: {ratios:?}"
    );
    // Absorption only takes light away, and most from blue.
    assert!(means.windows(2).all(|m| m[1][2] < m[0][2]), "{means:?}");
    // The emission-only panel shows the hot bubble: some blue-white pixels.
    let bluish = (0..96)
        .flat_map(|y| (0..96).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            p[2] > 150 && p[2] >= p[1]
        })
        .count();
    assert!(bluish > 0, "no blue-white bubble in the first panel");
}

#[test]
fn both_pictures_in_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let (plot, strip) = (dir.path().join("c.png"), dir.path().join("s.png"));
    amray_ok(&[
        "optics",
        "--plot",
        plot.to_str().unwrap(),
        "--reddening",
        strip.to_str().unwrap(),
        "--width",
        "32",
        "--absorption-base",
        "1000",
    ]);
    assert_eq!(read_png(&plot).dimensions(), (800, 600));
    assert_eq!(read_png(&strip).width(), 5 * 32);
}

fn assert_fails(args: &[&str], needles: &[&str]) {
    let out = amray(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "amray {args:?} succeeded");
    for n in needles {
        assert!(stderr.contains(n), "amray {args:?}: {n:?} not in {stderr}");
    }
}

#[test]
fn bad_arguments_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let ok = dir.path().join("x.png");
    let ok = ok.to_str().unwrap();
    assert_fails(&["optics", "--plot", ok, "--filters", "R,Q,B"], &["Q"]);
    assert_fails(&["optics", "--plot", ok, "--filters", "R,V"], &["R,V"]);
    assert_fails(&["optics"], &["--plot", "--reddening"]);
    assert_fails(
        &["optics", "--reddening", ok, "--synth", "data9"],
        &["data9"],
    );
    assert_fails(
        &["optics", "--reddening", ok, "--absorption-base=-1"],
        &["--absorption-base"],
    );
    let missing = dir.path().join("no/such/dir/x.png");
    let missing = missing.to_str().unwrap();
    assert_fails(&["optics", "--plot", missing], &["no/such/dir"]);
    assert_fails(&["optics", "--reddening", missing], &["no/such/dir"]);
    // Nothing was left behind by the failures.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
