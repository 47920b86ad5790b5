//! The paper's Figure 6 as one PNG: a top row of panels — block boxes coloured by level
//! (over the reference) | slices f16 | slices u8 | ray casting at the default step — and
//! below each the difference against the reference (the level-boundary mask under the
//! first), `|Δ|` of the 8-bit colours amplified by one factor for all panels. Labels are
//! drawn with plotters' text and the embedded DejaVu Sans, as `amray optics` draws them.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use amray::camera::Camera;
use amray::image::overlay::blocks_over;
use amray::image::to_rgb8;
use amray::quality::{TfImages, TfQuality};
use amray::render::{CpuRenderer, RenderOptions};

use crate::commands::optics::{register_font, write_rgb_png};

/// Pixels between panels.
const GAP: u32 = 4;
/// Height of the label band above each row of panels `w` pixels wide, and its font
/// size: readable at 760 pixels, not wider than a small panel's share.
fn label_band(w: u32) -> (u32, u32) {
    let font = (w / 28).clamp(10, 26);
    (font + 8, font)
}

/// What the figure shows, for the Markdown.
pub struct Figure {
    /// The factor `|Δ|` was multiplied by.
    pub factor: u32,
    /// Top-row panels, left to right.
    pub top: Vec<String>,
    /// Bottom-row panels, left to right.
    pub bottom: Vec<String>,
    /// Panels drawn as placeholders (no image), and why.
    pub placeholders: Vec<String>,
    /// The transfer function shown.
    pub tf: String,
    /// Figure size.
    pub size: (u32, u32),
}

/// One panel: its label and its pixels (`None`: a placeholder).
struct Panel {
    label: String,
    rgb: Option<Vec<u8>>,
}

/// Compose and write the figure of `images` (whose rows `tf` describes) to `path`.
pub fn write(
    path: &Path,
    images: &TfImages,
    tf: &TfQuality,
    camera: &Camera,
    renderer: &CpuRenderer,
) -> Result<Figure> {
    let (w, h) = (images.reference.width(), images.reference.height());
    let tone = images.tone;
    let reference = to_rgb8(&images.reference, &tone);
    let row_of = |label: &str| tf.rows.iter().position(|r| r.label() == label);
    let default_step = RenderOptions::default().step;
    let chosen = [
        ("slices f16".to_string(), "slices f16"),
        ("slices u8".to_string(), "slices u8"),
        (
            format!("ray casting {default_step}"),
            &*format!("raycast {default_step}"),
        ),
    ]
    .map(|(label, row)| (label, row_of(row)));
    let mut placeholders = Vec::new();
    let mut top = vec![Panel {
        label: "blocks by level".into(),
        rgb: Some(blocks_over(
            &images.reference,
            &tone,
            camera,
            renderer.partition(),
        )?),
    }];
    for (label, row) in &chosen {
        let rgb = row
            .and_then(|i| images.renders[i].as_ref())
            .map(|im| to_rgb8(im, &tone));
        if rgb.is_none() {
            let why = row
                .and_then(|i| tf.rows[i].note.clone())
                .unwrap_or_else(|| "not rendered".into());
            placeholders.push(format!("{label}: {why}"));
        }
        top.push(Panel {
            label: label.clone(),
            rgb,
        });
    }
    let diffs: Vec<Option<Vec<u8>>> = top[1..]
        .iter()
        .map(|p| {
            p.rgb.as_ref().map(|rgb| {
                rgb.iter()
                    .zip(&reference)
                    .map(|(a, b)| a.abs_diff(*b))
                    .collect()
            })
        })
        .collect();
    let factor = amplification(&diffs);
    let mask: Vec<u8> = images
        .mask
        .pixels()
        .iter()
        .flat_map(|&m| [if m { 230 } else { 30 }; 3])
        .collect();
    let mut bottom = vec![Panel {
        label: "level-boundary mask".into(),
        rgb: Some(mask),
    }];
    for (p, d) in top[1..].iter().zip(diffs) {
        bottom.push(Panel {
            label: format!("|Δ| {} ×{factor}", p.label),
            rgb: d.map(|d| {
                d.iter()
                    .map(|&v| (u32::from(v) * factor).min(255) as u8)
                    .collect()
            }),
        });
    }
    let (label, font_size) = label_band(w);
    let size = (4 * w + 3 * GAP, 2 * (h + label) + GAP);
    let mut rgb = vec![255u8; 3 * size.0 as usize * size.1 as usize];
    for (r, row) in [&top, &bottom].into_iter().enumerate() {
        for (k, panel) in row.iter().enumerate() {
            let x0 = k as u32 * (w + GAP);
            let y0 = r as u32 * (h + label + GAP) + label;
            blit(&mut rgb, size.0, (x0, y0), (w, h), panel.rgb.as_deref());
        }
    }
    register_font()?;
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let font = ("sans-serif", font_size).into_font();
        for (r, row) in [&top, &bottom].into_iter().enumerate() {
            for (k, panel) in row.iter().enumerate() {
                let x = (k as u32 * (w + GAP)) as i32 + 4;
                let y = (r as u32 * (h + label + GAP)) as i32 + 3;
                root.draw(&Text::new(panel.label.clone(), (x, y), font.clone()))?;
            }
        }
        root.present()?;
    }
    write_rgb_png(path, &rgb, size.0, size.1)?;
    let labels = |row: &[Panel]| row.iter().map(|p| p.label.clone()).collect();
    Ok(Figure {
        factor,
        top: labels(&top),
        bottom: labels(&bottom),
        placeholders,
        tf: images.name.clone(),
        size,
    })
}

/// One factor for every difference panel: a power of two that maps the 99.9th
/// percentile of the largest difference to at most 255 (1 to 64).
fn amplification(diffs: &[Option<Vec<u8>>]) -> u32 {
    let mut all: Vec<u8> = diffs.iter().flatten().flatten().copied().collect();
    if all.is_empty() {
        return 1;
    }
    let k = (all.len() * 999 / 1000).min(all.len() - 1);
    let (_, &mut p, _) = all.select_nth_unstable(k);
    let mut factor = 1;
    while factor < 64 && u32::from(p.max(1)) * factor * 2 <= 255 {
        factor *= 2;
    }
    factor
}

/// Copy a `w`x`h` panel into the figure at `(x0, y0)`; a placeholder is grey with a
/// dark cross.
fn blit(rgb: &mut [u8], stride: u32, (x0, y0): (u32, u32), (w, h): (u32, u32), src: Option<&[u8]>) {
    for y in 0..h {
        for x in 0..w {
            let at = 3 * ((y0 + y) as usize * stride as usize + (x0 + x) as usize);
            let px = match src {
                Some(s) => {
                    let i = 3 * (y as usize * w as usize + x as usize);
                    [s[i], s[i + 1], s[i + 2]]
                }
                None => {
                    let (u, v) = (x as u64 * h as u64, y as u64 * w as u64);
                    let near = |a: u64, b: u64| a.abs_diff(b) <= 2 * w.max(h) as u64;
                    if near(u, v) || near(u, (h - 1 - y) as u64 * w as u64) {
                        [60; 3]
                    } else {
                        [150; 3]
                    }
                }
            };
            rgb[at..at + 3].copy_from_slice(&px);
        }
    }
}
