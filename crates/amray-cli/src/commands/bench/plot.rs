//! `bench/paper-fps.png`: frames per second against patch count, log-log, one line per
//! backend measured and the paper's ray casting and slices (Table 1) as dashed lines.
//! Drawn as `amray optics` draws (plotters' bitmap backend, the embedded DejaVu Sans),
//! encoded to PNG in memory and written atomically.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use super::paper::PAPER_TABLE_1;
use super::report::SuiteReport;
use super::stats::sig3;
use crate::commands::optics::{register_font, write_rgb_png};

const WIDTH: u32 = 900;
const HEIGHT: u32 = 640;

/// One line of the plot.
struct Line {
    label: String,
    colour: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// The backends' colours, in the order lines are drawn; the paper's lines use the
/// colour of the kind they compare with (ray casting blue, slices orange).
const COLOURS: [(&str, RGBColor); 4] = [
    ("cpu", RGBColor(31, 119, 180)),
    ("gpu", RGBColor(44, 160, 44)),
    ("slices-cpu", RGBColor(255, 127, 14)),
    ("slices-gpu", RGBColor(214, 39, 40)),
];

fn lines(report: &SuiteReport) -> Vec<Line> {
    let mut out: Vec<Line> = COLOURS
        .iter()
        .map(|&(backend, colour)| Line {
            label: format!("{backend} (here)"),
            colour,
            dashed: false,
            points: report
                .presets
                .iter()
                .filter_map(|p| {
                    let fps = p.row(backend)?.fps.as_ref()?.median;
                    Some((p.patches as f64, fps))
                })
                .collect(),
        })
        .filter(|l| !l.points.is_empty())
        .collect();
    let paper = |label: &str, colour, pick: fn(&(&str, usize, f64, f64)) -> f64| Line {
        label: label.into(),
        colour,
        dashed: true,
        points: PAPER_TABLE_1
            .iter()
            .map(|t| (t.1 as f64, pick(t)))
            .collect(),
    };
    out.push(paper(
        "ray casting (paper, 6800 GT)",
        RGBColor(90, 90, 90),
        |t| t.2,
    ));
    out.push(paper(
        "slices (paper, 6800 GT)",
        RGBColor(170, 120, 60),
        |t| t.3,
    ));
    out
}

/// The range of `values` widened by half a decade on either side, so that points do not
/// sit on the frame.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return 0.1..10.0;
    }
    lo / 3.0..hi * 3.0
}

/// Draw the plot of `report` to `path`.
pub fn write(report: &SuiteReport, path: &Path) -> Result<()> {
    register_font()?;
    let lines = lines(report);
    let xs = log_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
    let ys = log_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
    let mut rgb = vec![255u8; 3 * (WIDTH * HEIGHT) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE)?;
        let font = 18;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Frame rate against patches, {}×{} ({})",
                    report.width, report.height, report.machine.machine
                ),
                ("sans-serif", font + 4),
            )
            .margin(14)
            .margin_right(28)
            .x_label_area_size(font * 3)
            .y_label_area_size(font * 4)
            .build_cartesian_2d(xs.log_scale(), ys.log_scale())?;
        chart
            .configure_mesh()
            .x_desc("patches (subgrids)")
            .y_desc("frames per second")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| {
                if *v >= 1.0 {
                    format!("{v:.0}")
                } else {
                    sig3(*v)
                }
            })
            .label_style(("sans-serif", font))
            .axis_desc_style(("sans-serif", font))
            .draw()?;
        for line in &lines {
            let style = line.colour.stroke_width(3);
            let pts = line.points.clone();
            if line.dashed {
                chart.draw_series(DashedLineSeries::new(pts.clone(), 10, 6, style))?;
            } else {
                chart.draw_series(LineSeries::new(pts.clone(), style))?;
            }
            let colour = line.colour;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 5, colour.filled())))?
                .label(line.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font(("sans-serif", font))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    write_rgb_png(path, &rgb, WIDTH, HEIGHT)
}
