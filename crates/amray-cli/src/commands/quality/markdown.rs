//! `quality.md`: the measurement as Markdown tables, one per transfer function, with the
//! command that reproduces them and what Figure 6 shows.

use std::fmt::Write;

use amray::Hierarchy;
use amray::quality::{Measurement, Metrics, TfQuality};
use amray::synth::Preset;

use super::QualityArgs;
use super::figure::Figure;

/// A PSNR in dB for tables: `inf` for equal images, `n/a` where nothing was compared.
pub fn db(psnr: f64) -> String {
    if psnr.is_infinite() && psnr > 0.0 {
        "inf".into()
    } else if psnr.is_finite() {
        format!("{psnr:.1}")
    } else {
        "n/a".into()
    }
}

/// The Markdown page.
pub fn render(
    args: &QualityArgs,
    preset: Preset,
    h: &Hierarchy,
    m: &Measurement,
    fig: Option<&Figure>,
    seconds: f64,
) -> String {
    let r = &m.report;
    let mut s = String::new();
    let command = format!(
        "amray quality --preset {} --out-dir {}{}",
        preset.name(),
        args.out_dir.display(),
        if (args.width, args.height) == (760, 700) {
            String::new()
        } else {
            format!(" --width {} --height {}", args.width, args.height)
        }
    );
    let _ = writeln!(s, "# Image quality against the converged reference\n");
    let _ = writeln!(
        s,
        "Reproduce with `{command}` (release build; {seconds:.0} s on {} threads here). \
         Preset `{}`: {} patches on {} levels; the bench view (`render::bench_view`), {}x{}.\n",
        rayon::current_num_threads(),
        preset.name(),
        h.num_patches(),
        h.levels().len(),
        r.width,
        r.height
    );
    let _ = writeln!(
        s,
        "- **Reference**: the CPU ray caster's definition (docs/design.md §5) at step {} of \
         each level's cell size, radiance and transmittance in f64, exponentials in f64, \
         early termination at {} (`amray render --reference`).",
        r.reference_step, r.reference_termination
    );
    let _ = writeln!(
        s,
        "- **PSNR** = 20 log10(peak / RMSE). Linear: on the radiance, peak = the \
         reference's largest channel value. 8-bit: on the tone-mapped sRGB image, \
         peak 255, tone map = the reference's auto exposure (99.5th luminance percentile \
         to 1, background black), which is also the slices' frame-buffer scale. `inf`: \
         equal images."
    );
    let _ = writeln!(
        s,
        "- **Mask**: pixels whose ray crosses visible blocks of more than one level (the \
         level boundaries where the paper says slices fail); its PSNR uses the same peak."
    );
    let _ = writeln!(
        s,
        "- **Slices**: the CPU slice renderer (`--backend slices-cpu`) with IEEE \
         nearest-even blends (docs/design.md §7.1), which a GPU with an IEEE blend unit \
         reproduces; on Mesa's llvmpipe the GPU slices round f16 blends toward zero and \
         blend u8 at 8 bits, so lavapipe's f16 images are further from f32 than these \
         (`crates/amray-gpu/tests/slices_match_cpu.rs` states by how much).\n"
    );
    for tf in &r.transfer_functions {
        table(&mut s, tf);
    }
    if let Some(f) = fig {
        let _ = writeln!(s, "## Figure 6\n");
        let _ = writeln!(
            s,
            "![Figure 6](figure6.png)\n\n`figure6.png` ({}x{}), transfer function `{}` \
             (`amray::quality::figure6_tf`: log density through inferno, invisible below \
             30% of the range, opacity 0.02–0.05 up to 85%, 0.4 at the top — highly \
             transparent, as the paper's). Top row, left to right: {}. Bottom row: {}. \
             Differences are |Δ| of the 8-bit colours against the reference, multiplied \
             by **{}** (one factor for all panels).",
            f.size.0,
            f.size.1,
            f.tf,
            f.top.join(" | "),
            f.bottom.join(" | "),
            f.factor
        );
        if !f.placeholders.is_empty() {
            let _ = writeln!(
                s,
                "\nPlaceholders (grey with a cross): {}.",
                f.placeholders.join("; ")
            );
        }
    }
    s
}

fn cells(m: &Option<Metrics>) -> [String; 3] {
    match m {
        Some(m) => [
            db(m.linear.psnr),
            db(m.rgb8.psnr),
            format!("{:.3e}", m.linear.rmse),
        ],
        None => ["—".into(), "—".into(), "—".into()],
    }
}

fn table(s: &mut String, tf: &TfQuality) {
    let _ = writeln!(
        s,
        "## `{}`\n\nReference: {:.1} s, {:.0} M samples; peak {:.4e}; exposure {:.4}; mask {} pixels.\n",
        tf.name,
        tf.reference_seconds,
        tf.reference_samples as f64 / 1e6,
        tf.peak,
        tf.exposure,
        tf.mask_pixels
    );
    let _ = writeln!(
        s,
        "| renderer | step | s | PSNR linear | PSNR 8-bit | RMSE linear | mask: PSNR linear | mask: PSNR 8-bit | mask: RMSE linear |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut notes = Vec::new();
    for row in &tf.rows {
        let [a, b, c] = cells(&row.whole);
        let [d, e, f] = cells(&row.boundary);
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {a} | {b} | {c} | {d} | {e} | {f} |",
            row.label(),
            row.step,
            row.seconds
        );
        if let Some(n) = &row.note {
            notes.push(format!("{}: {n}", row.label()));
        }
    }
    if !notes.is_empty() {
        let _ = writeln!(s, "\nNot measured: {}.", notes.join("; "));
    }
    let _ = writeln!(s);
}
