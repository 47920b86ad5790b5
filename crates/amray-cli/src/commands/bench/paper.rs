//! `bench/paper.md`: the paper's Table 1 (subgrids, ray-casting fps, slice fps, their
//! ratio) for each ray-caster / slicer pair measured here, next to the paper's numbers,
//! the kD build, and the plot; then the sections the other measurements write
//! (`bench/quality.md`, `bench/yt.md`), included verbatim when they exist, so that
//! re-running the bench keeps them.

use std::fmt::Write;
use std::path::Path;

use super::report::{PresetReport, SuiteReport};
use super::stats::sig3;

/// The paper's Table 1 (Kähler et al. 2006, 760×700 on a GeForce 6800 GT): dataset,
/// subgrids, ray-casting fps, slice-based fps.
pub const PAPER_TABLE_1: [(&str, usize, f64, f64); 3] = [
    ("data1", 65, 19.0, 59.0),
    ("data2", 670, 7.0, 23.0),
    ("data3", 4100, 1.0, 4.0),
];

/// The ray caster / slicer pairs of the table: (ray caster, slicer, what the pair is).
pub const PAIRS: [(&str, &str, &str); 2] = [
    ("cpu", "slices-cpu", "CPU ray caster against CPU slices"),
    ("gpu", "slices-gpu", "GPU ray caster against GPU slices"),
];

/// The files other parts write, included under their headings.
pub const SECTIONS: [(&str, &str, &str); 2] = [
    (
        "Image quality",
        "quality.md",
        "not measured yet: `amray quality` writes bench/quality.md",
    ),
    (
        "yt",
        "yt.md",
        "not measured yet: bench/yt_compare.py writes bench/yt.md",
    ),
];

/// The Markdown of `report`; `dir` is where `quality.md` and `yt.md` are looked for.
pub fn markdown(report: &SuiteReport, dir: &Path, plot_name: &str) -> String {
    let mut md = String::new();
    let m = &report.machine;
    let _ = writeln!(
        md,
        "# amray against the paper's Table 1\n\n\
         <!-- Written by `amray bench` (crates/amray-cli/src/commands/bench/paper.rs): edits \
         here are overwritten; the sections below it includes come from their own files. -->\n"
    );
    let adapter = report
        .adapter
        .as_ref()
        .map_or("none used".to_string(), |a| {
            format!(
                "{} ({}, {}, {})",
                a.name, a.backend, a.device_type, a.driver
            )
        });
    let _ = writeln!(
        md,
        "Machine `{}`: {} ({} cores, {} threads, the renderer using {}); GPU adapter: {}. \
         Commit `{}`, {}. {}×{} pixels, the bench view (`amray::render::bench_view`, \
         colormap transfer function), step {} cells, slices in {}; every number is the \
         median of {} timed frames after a warm-up (fewer once a measurement had taken {} s: \
         the JSON's `n`), with the range (min–max) in brackets. All numbers: \
         `results/{}.json`. Suite time {:.0} s.\n",
        m.machine,
        m.cpu_model,
        m.cores,
        m.hardware_threads,
        m.threads,
        adapter,
        m.commit,
        m.date,
        report.width,
        report.height,
        report.step,
        report.slice_precision,
        report.repeat,
        report.budget_s,
        m.machine,
        report.total_s
    );
    table_1(&mut md, report);
    kd_table(&mut md, report);
    let _ = writeln!(
        md,
        "## Frame rate against patch count\n\n\
         ![fps against patches, log-log]({plot_name})\n"
    );
    for (title, file, missing) in SECTIONS {
        let _ = writeln!(md, "## {title}\n");
        match std::fs::read_to_string(dir.join(file)) {
            Ok(text) => {
                md.push_str(text.trim_end());
                md.push_str("\n\n");
            }
            Err(_) => {
                let _ = writeln!(md, "({missing}.)\n");
            }
        }
    }
    md
}

/// The fps cell of `backend` on `p`: median (min–max), or the row's note.
fn fps_cell(p: &PresetReport, backend: &str) -> (String, Option<f64>) {
    match p.row(backend) {
        None => ("not run".into(), None),
        Some(row) => match &row.fps {
            Some(fps) => (fps.describe(sig3), Some(fps.median)),
            None => (
                format!("— ({})", row.note.as_deref().unwrap_or("no numbers")),
                None,
            ),
        },
    }
}

fn table_1(md: &mut String, report: &SuiteReport) {
    let _ = writeln!(
        md,
        "## Table 1: ray casting against slices\n\n\
         The paper (760×700, GeForce 6800 GT): ray casting ran at about 30% of the slices' \
         frame rate.\n\n\
         | data | subgrids | ray casting fps | slices fps | ray casting / slices |\n\
         |---|---:|---:|---:|---:|"
    );
    for (name, subgrids, rc, sl) in PAPER_TABLE_1 {
        let _ = writeln!(md, "| {name} | {subgrids} | {rc} | {sl} | {:.2} |", rc / sl);
    }
    md.push('\n');
    for (rc, sl, what) in PAIRS {
        let _ = writeln!(
            md,
            "### Here: {what} (`{rc}` / `{sl}`)\n\n\
             | data | subgrids (paper) | subgrids | ray casting fps | slices fps | ray casting / slices |\n\
             |---|---:|---:|---:|---:|---:|"
        );
        for p in &report.presets {
            let paper = PAPER_TABLE_1
                .iter()
                .find(|t| t.0 == p.preset)
                .map_or("—".to_string(), |t| t.1.to_string());
            let (rc_cell, rc_fps) = fps_cell(p, rc);
            let (sl_cell, sl_fps) = fps_cell(p, sl);
            let ratio = rc_fps
                .zip(sl_fps)
                .map_or("—".to_string(), |(a, b)| format!("{:.2}", a / b));
            let _ = writeln!(
                md,
                "| {} | {paper} | {} | {rc_cell} | {sl_cell} | {ratio} |",
                p.preset, p.patches
            );
        }
        md.push('\n');
    }
}

fn kd_table(md: &mut String, report: &SuiteReport) {
    let _ = writeln!(
        md,
        "## kD-tree build\n\n\
         `Partition::build`, median (min–max) of several builds. For scale: yt's AMR kD-tree \
         took 21 s to build over 48,339 grids in its published benchmark.\n\n\
         | data | patches | cells | leaves | kD build ms | CPU physical / colormap per sample | CPU packets / scalar |\n\
         |---|---:|---:|---:|---:|---:|---:|"
    );
    for p in &report.presets {
        let (cost, speedup) = p.cpu_detail.as_ref().map_or(("—".into(), "—".into()), |d| {
            (
                format!("{:.2}", d.physical_cost_ratio),
                format!("{:.2}", d.packets_speedup),
            )
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {cost} | {speedup} |",
            p.preset,
            p.patches,
            p.cells,
            p.leaves,
            p.kd_build_ms.describe(sig3)
        );
    }
    md.push('\n');
}
