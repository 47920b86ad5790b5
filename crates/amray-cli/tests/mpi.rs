//! `mpirun -np N amray ...` (feature `mpi`): sort-last images against the one-process
//! image, the abort of the whole job from one rank, and a movie. Each run is under
//! `timeout`, so a hang fails the test instead of stalling CI; OpenMPI is told it may run
//! as root and to use shared memory (the variables CI sets too).
//!
//! Exactness: with termination 1 (no early stop) the composited image equals the one
//! process's to 1e-6 of the image maximum, not bit for bit: compositing `L_a + T_a L_b`
//! groups the same sums differently from one ray's running sum (f32 is not
//! associative). With early termination a back rank cannot know that the front is
//! opaque, so it adds what the one process left out; see `early_termination_bound`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Seconds any one `mpirun` may take.
const TIMEOUT: &str = "120";

fn amray_bin() -> &'static str {
    env!("CARGO_BIN_EXE_amray")
}

/// `timeout mpirun --oversubscribe` with OpenMPI's variables for a root container, over
/// `apps`: one list of arguments for all ranks, or several (MPMD, `:`-separated), each
/// `(ranks, args)`.
fn mpirun(apps: &[(usize, Vec<String>)]) -> Output {
    let mut cmd = Command::new("timeout");
    cmd.args([TIMEOUT, "mpirun", "--oversubscribe"]);
    for (i, (n, args)) in apps.iter().enumerate() {
        if i > 0 {
            cmd.arg(":");
        }
        cmd.args(["-np", &n.to_string(), amray_bin()]).args(args);
    }
    cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_btl", "self,vader")
        .output()
        .expect("mpirun runs (OpenMPI installed)")
}

fn ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}): {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The words of a command line (no quoting: paths here have no spaces).
fn words(line: &str) -> Vec<String> {
    line.split_whitespace().map(str::to_owned).collect()
}

/// The one-process image of `args` written to `out`.
fn one_process(args: &[String], out: &Path) {
    let o = Command::new(amray_bin())
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    ok(&o, "amray");
}

/// The image of `args` on `n` ranks written to `out`.
fn ranks(n: usize, args: &[String], out: &Path) -> Output {
    let mut a = args.to_vec();
    a.push("-o".into());
    a.push(out.to_string_lossy().into_owned());
    let o = mpirun(&[(n, a)]);
    ok(&o, &format!("mpirun -np {n} amray"));
    o
}

/// The float32 values of an `.npy` file (radiance, `h x w x 3`).
fn npy(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY", "{}", path.display());
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(header.contains("'<f4'"), "{header}");
    bytes[10 + header_len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The largest difference `b - a` and `a - b` over all values, and `a`'s maximum.
fn differences(a: &[f32], b: &[f32]) -> (f32, f32, f32) {
    assert_eq!(a.len(), b.len());
    let max = a.iter().fold(0.0f32, |m, &v| m.max(v));
    let above = a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max(y - x));
    let below = a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max(x - y));
    (above, below, max)
}

/// For `n` = 1..4 ranks the image of `args` (termination 1) against one process's.
fn matches_one_process(args: &[String], dir: &Path) {
    let single = dir.join("single.npy");
    one_process(args, &single);
    let a = npy(&single);
    for n in 1..=4 {
        let out = dir.join(format!("ranks{n}.npy"));
        ranks(n, args, &out);
        let (above, below, max) = differences(&a, &npy(&out));
        assert!(max > 0.0, "the view shows something");
        assert!(
            above.max(below) <= 1e-6 * max,
            "{n} ranks: differs by {} of the maximum {max}",
            above.max(below) / max
        );
        if n == 1 {
            // One rank is the one-process command: bit for bit.
            assert_eq!(above.max(below), 0.0);
        }
    }
}

#[test]
fn synthetic_images_on_1_to_4_ranks_match_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let args = words("render --synth data1 --width 96 --height 80 --termination 1");
    matches_one_process(&args, dir.path());
}

/// The physical model samples two fields: each rank agrees on both ranges, in order.
#[test]
fn physical_model_images_on_1_to_4_ranks_match_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let args = words("render --synth data1 --tf physical --width 80 --height 64 --termination 1");
    matches_one_process(&args, dir.path());
}

#[test]
fn plotfile_images_on_1_to_4_ranks_match_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../amray/tests/data/three_level_mixed_f32_be");
    let args = words(&format!(
        "render {} --width 64 --height 48 --termination 1 --view y",
        data.display()
    ));
    matches_one_process(&args, dir.path());
}

/// With early termination at opacity `o` a rank stops only when its own region is
/// opaque. Every sample the one process composites, sort-last composites with the same
/// weight (a region in front of where the one process stopped never stops early, since
/// its own transmittance is at least the ray's), so the difference is what lies behind
/// the stop point, attenuated by the ray's transmittance there, below `1 - o`. With the
/// colormap transfer function a segment's radiance is `c (1 - t)` (emission = colour ·
/// κ) with colour `c <= 1`, so what any run of segments adds is below `1 - T <= 1`: the
/// sort-last image exceeds the one-process image by at most `1 - o`, and is never below
/// it (both up to rounding).
#[test]
fn early_termination_bound() {
    let dir = tempfile::tempdir().unwrap();
    // Opaque enough that rays stop early.
    let args =
        words("render --synth data1 --width 96 --height 80 --tf colormap --opacity-scale 1e5");
    let single = dir.path().join("single.npy");
    one_process(&args, &single);
    let a = npy(&single);
    let full = dir.path().join("full.npy");
    let mut no_stop = args.clone();
    no_stop.extend(words("--termination 1"));
    one_process(&no_stop, &full);
    let (stopped, _, max) = differences(&a, &npy(&full));
    assert!(stopped > 1e-4 * max, "early termination changes this view");
    let termination = 0.99f32;
    for n in [2, 3, 4] {
        let out = dir.path().join(format!("ranks{n}.npy"));
        ranks(n, &args, &out);
        let (above, below, max) = differences(&a, &npy(&out));
        let rounding = 1e-6 * max;
        assert!(
            below <= rounding,
            "{n} ranks: below the one process by {below}"
        );
        assert!(
            above <= (1.0 - termination) + rounding,
            "{n} ranks: above the one process by {above}, over the bound {}",
            1.0 - termination
        );
    }
}

#[test]
fn an_error_on_one_rank_aborts_the_job_with_its_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.npy");
    let o = out.display();
    let good = words(&format!("render --synth data1 --width 32 -o {o}"));
    let missing = dir.path().join("no_such_plotfile");
    let bad = words(&format!("render {} --width 32 -o {o}", missing.display()));
    let bad_field = words(&format!("render --synth data1 --field nonesuch -o {o}"));
    let cases = [
        (
            vec![(1, good.clone()), (1, bad)],
            "rank 1:",
            "no_such_plotfile",
        ),
        (vec![(2, good), (1, bad_field)], "rank 2:", "nonesuch"),
    ];
    for (apps, culprit, says) in cases {
        let o = mpirun(&apps);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_ne!(o.status.code(), Some(124), "the job hung: {stderr}");
        assert!(!o.status.success(), "the job failed");
        let line = stderr
            .lines()
            .find(|l| l.starts_with(culprit))
            .unwrap_or_else(|| panic!("no '{culprit}' line in: {stderr}"));
        assert!(line.contains(says), "{line}");
        assert!(!out.exists(), "nothing written");
    }
}

#[test]
fn a_movie_of_two_frames_on_two_ranks_matches_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let args =
        words("movie --synth data1 --width 64 --height 48 --frames 2 --orbit 40 --termination 1");
    let single = dir.path().join("single");
    one_process(&args, &single);
    let multi = dir.path().join("multi");
    ranks(2, &args, &multi);
    for i in 0..2 {
        let name = format!("frame_{i:04}.png");
        let a = image::open(single.join(&name)).unwrap().to_rgb8();
        let b = image::open(multi.join(&name)).unwrap().to_rgb8();
        assert_eq!(a.dimensions(), b.dimensions());
        // 8-bit after tone mapping: radiance within 1e-6 rounds the same, or by one level.
        let worst = a
            .as_raw()
            .iter()
            .zip(b.as_raw())
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap();
        assert!(worst <= 1, "frame {i}: a pixel differs by {worst} levels");
    }
    assert!(multi.join("movie.toml").is_file());
}

/// `--memory-budget` applies per rank: three ranks under a budget far below their
/// shares draw the same image as three ranks in memory, bit for bit (a share's partial
/// images do not depend on where its bricks live).
#[test]
fn a_memory_budget_applies_per_rank_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let args = words("render --synth data2 --width 90 --height 70 --termination 1");
    let (a, b) = (dir.path().join("whole.npy"), dir.path().join("budget.npy"));
    ranks(3, &args, &a);
    let mut budgeted = args.clone();
    budgeted.extend(words("--memory-budget 256KiB"));
    let report = ranks(3, &budgeted, &b);
    assert_eq!(npy(&a), npy(&b), "the budget changed the image");
    let text = String::from_utf8_lossy(&report.stdout);
    assert!(text.contains("rank 2:"), "{text}");
}
