//! `amray optics`: the pictures that show what the physical optical model (docs/design.md §6)
//! does, for the docs and for a quick look.
//!
//! - `--plot colors.png`: the normalised filter fluxes F̂_R, F̂_G, F̂_B of a blackbody
//!   over 10²–10⁶ K on a log axis, and under it a strip of the colour each temperature
//!   gets (tone-mapped as a render would be, sRGB).
//! - `--reddening strip.png`: one view of a first-star preset rendered with the physical
//!   transfer function at five absorption scales side by side (the paper's Figure 4),
//!   all at the exposure of the emission-only panel so that they can be compared.
//!
//! Both are drawn into RGB buffers with `plotters` (bitmap backend, `ab_glyph` text with
//! an embedded DejaVu Sans, so no system font library is needed), encoded as PNG in
//! memory and written atomically.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use clap::Args;
use plotters::prelude::*;
use plotters::style::FontStyle;

use amray::camera::Camera;
use amray::image::{ToneMap, to_rgb8};
use amray::io::write_atomic;
use amray::optics::TransferFunction;
use amray::optics::physical::{Filter, PhysicalTf, normalised_fluxes};
use amray::render::{CpuRenderer, RenderOptions};
use amray::scene::DataSource;

use crate::progress;

/// Arguments of `amray optics`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("picture").required(true).multiple(true)))]
pub struct OpticsArgs {
    /// Plot the normalised temperature→RGB curves and a colour strip over 10²–10⁶ K
    /// to this PNG.
    #[arg(long, value_name = "PNG", group = "picture")]
    plot: Option<PathBuf>,
    /// Render a first-star preset at five absorption scales side by side to this PNG.
    #[arg(long, value_name = "PNG", group = "picture")]
    reddening: Option<PathBuf>,
    /// The filters of the R,G,B channels, from U,B,V,R,I.
    #[arg(long, default_value = "R,V,B", value_parser = parse_filter_list)]
    filters: [Filter; 3],
    /// Synthetic preset of the reddening strip: data1, data2, data3 or data4.
    #[arg(long, value_name = "PRESET", default_value = "data1")]
    synth: String,
    /// Random seed of the synthetic dataset.
    #[arg(long, default_value_t = amray::synth::SynthOptions::default().seed)]
    seed: u64,
    /// Width (and height) of each reddening panel in pixels.
    #[arg(long, default_value_t = 256)]
    width: u32,
    /// Base absorption scale of the reddening strip (optical depth in B of a
    /// domain-wide slab at the density maximum); the panels use 0, ½, 1, 2 and 4 times
    /// it. The default is large because the first star's core is some 10⁴ times denser
    /// than the gas around it.
    #[arg(long, default_value_t = 2e4)]
    absorption_base: f64,
    /// Luminance percentile of the emission-only panel's lit pixels that is exposed to
    /// white; every panel gets that exposure.
    #[arg(long, default_value_t = 99.9)]
    exposure_percentile: f32,
    /// Width of the colour plot in pixels (its height is three quarters of it).
    #[arg(long, default_value_t = 800)]
    plot_width: u32,
}

/// The reddening panels' absorption scales, as multiples of `--absorption-base`.
pub const ABSORPTION_FACTORS: [f64; 5] = [0.0, 0.5, 1.0, 2.0, 4.0];

/// Temperatures the colour plot spans, in kelvin.
const T_RANGE: [f64; 2] = [1e2, 1e6];

/// The colour of each filter's curve: the channel it feeds.
const CHANNEL_COLOURS: [RGBColor; 3] = [RGBColor(220, 30, 30), RGBColor(20, 150, 40), BLUE];
const CHANNEL_NAMES: [&str; 3] = ["red", "green", "blue"];

fn parse_filter_list(s: &str) -> Result<[Filter; 3], String> {
    amray::optics::physical::parse_filters(s).map_err(|e| e.to_string())
}

/// Run `amray optics`.
pub fn run(args: &OpticsArgs) -> Result<()> {
    register_font()?;
    if let Some(path) = &args.plot {
        plot_colours(path, args.filters, args.plot_width)?;
    }
    if let Some(path) = &args.reddening {
        reddening_strip(path, args)?;
    }
    Ok(())
}

/// Make the embedded DejaVu Sans plotters' "sans-serif": with the `ab_glyph` feature
/// plotters knows no font it was not given.
pub(crate) fn register_font() -> Result<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| anyhow!("the embedded DejaVu Sans font does not load"))
}

/// Write an RGB8 buffer as a PNG, atomically.
pub(crate) fn write_rgb_png(path: &Path, rgb: &[u8], width: u32, height: u32) -> Result<()> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .with_context(|| format!("encoding {}", path.display()))?;
    write_atomic(path, &bytes).with_context(|| format!("writing {}", path.display()))
}

/// `10^k` as "10" and superscript digits, for the log axis.
fn power_of_ten_label(v: f64) -> String {
    let k = v.log10().round();
    if (v.log10() - k).abs() > 1e-6 {
        return String::new();
    }
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let exp: String = (k as i64)
        .to_string()
        .chars()
        .map(|c| c.to_digit(10).map_or('⁻', |d| SUP[d as usize]))
        .collect();
    format!("10{exp}")
}

/// The display colour of a blackbody at `t_kelvin`: its normalised filter fluxes (the
/// brightest channel is 1) through the default tone map, as a render at exposure 1
/// would show a unit of emission.
fn temperature_colour(filters: [Filter; 3], t_kelvin: f64) -> [u8; 3] {
    let f = normalised_fluxes(filters, t_kelvin).map(|v| v as f32);
    ToneMap::default().apply(f, [0.0; 3])
}

/// Height in pixels of the colour strip under the plot (and its caption).
const STRIP_HEIGHT: u32 = 40;
const STRIP_CAPTION: u32 = 24;
const STRIP_MARGIN: u32 = 10;

fn plot_colours(path: &Path, filters: [Filter; 3], width: u32) -> Result<()> {
    anyhow::ensure!(
        (400..=8000).contains(&width),
        "--plot-width must be between 400 and 8000, got {width}"
    );
    let height = width * 3 / 4;
    let mut rgb = vec![255u8; 3 * width as usize * height as usize];
    let names = filters.map(Filter::name).join(",");
    // Temperatures evenly spaced in log T; the flux curves are smooth, 400 points suffice.
    let n = 400;
    let samples: Vec<(f64, [f64; 3])> = (0..=n)
        .map(|i| {
            let lg = T_RANGE[0].log10() + (T_RANGE[1] / T_RANGE[0]).log10() * i as f64 / n as f64;
            let t = 10f64.powf(lg);
            (t, normalised_fluxes(filters, t))
        })
        .collect();
    let band = STRIP_HEIGHT + STRIP_CAPTION + STRIP_MARGIN;
    let strip_columns;
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, bottom) = root.split_vertically(height - band);
        let font_size = (width / 40).max(12);
        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!("Blackbody colour through filters {names} (R,G,B channels)"),
                ("sans-serif", font_size + 4),
            )
            .margin(12)
            .margin_right(24)
            .x_label_area_size(font_size * 3)
            .y_label_area_size(font_size * 4)
            .build_cartesian_2d((T_RANGE[0]..T_RANGE[1]).log_scale(), 0f64..1.05f64)?;
        chart
            .configure_mesh()
            .x_desc("temperature (K)")
            .y_desc("normalised filter flux")
            .x_label_formatter(&|v| power_of_ten_label(*v))
            .label_style(("sans-serif", font_size))
            .axis_desc_style(("sans-serif", font_size))
            .draw()?;
        for (c, filter) in filters.iter().enumerate() {
            let colour = CHANNEL_COLOURS[c];
            chart
                .draw_series(LineSeries::new(
                    samples.iter().map(|&(t, f)| (t, f[c])),
                    colour.stroke_width(3),
                ))?
                .label(format!(
                    "{} filter ({:.0} nm) → {}",
                    filter.name(),
                    filter.effective_wavelength_nm(),
                    CHANNEL_NAMES[c]
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        // The legend goes where no curve passes: above the hot-end plateaus of the
        // two redder filters and below the bluest one's 1.
        let (x0, y0) = chart.plotting_area().get_base_pixel();
        let (lx, ly) = chart.backend_coord(&(2.5e4, 0.92));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::Coordinate(lx - x0, ly - y0))
            .label_font(("sans-serif", font_size))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        let (xs, _) = chart.plotting_area().get_pixel_range();
        bottom.draw(&Text::new(
            "colour of each temperature (brightest channel = 1, sRGB)",
            (xs.start, 2),
            ("sans-serif", font_size).into_font(),
        ))?;
        strip_columns = xs;
        root.present()?;
    }
    // The strip spans the same pixel columns as the plot's x axis, so each column's
    // colour sits under its temperature. Written straight into the buffer: one colour
    // per column needs no drawing primitives.
    let (lo, hi) = (T_RANGE[0].log10(), T_RANGE[1].log10());
    let top = (height - band + STRIP_CAPTION) as usize;
    let span = f64::from(strip_columns.end - 1 - strip_columns.start);
    for x in strip_columns.clone() {
        let frac = f64::from(x - strip_columns.start) / span;
        let colour = temperature_colour(filters, 10f64.powf(lo + (hi - lo) * frac));
        for y in top..top + STRIP_HEIGHT as usize {
            let i = 3 * (y * width as usize + x as usize);
            rgb[i..i + 3].copy_from_slice(&colour);
        }
    }
    write_rgb_png(path, &rgb, width, height)?;
    let report = |t: f64| {
        let [r, g, b] = temperature_colour(filters, t);
        format!("{t:.0e} K: ({r}, {g}, {b})")
    };
    println!(
        "wrote {} ({width}x{height}): filters {names}, strip colours {}, {}, {}",
        path.display(),
        report(T_RANGE[0]),
        report(1e4),
        report(T_RANGE[1]),
    );
    Ok(())
}

/// Height in pixels of the label band under the reddening panels.
const LABEL_BAND: u32 = 28;

fn reddening_strip(path: &Path, args: &OpticsArgs) -> Result<()> {
    anyhow::ensure!(
        (16..=4096).contains(&args.width),
        "--width must be between 16 and 4096, got {}",
        args.width
    );
    anyhow::ensure!(
        args.absorption_base.is_finite() && args.absorption_base > 0.0,
        "--absorption-base must be a positive number, got {}",
        args.absorption_base
    );
    // Fail on an unwritable destination before minutes of rendering, not after.
    check_parent_dir(path)?;
    let h = DataSource::synth(&args.synth, Some(args.seed))
        .open()?
        .hierarchy;
    let renderer = CpuRenderer::new(&h, "density")?;
    let camera = Camera::overview(h.geometry(), 40.0);
    let opts = RenderOptions::default();
    let scales = ABSORPTION_FACTORS.map(|f| f * args.absorption_base);
    println!(
        "absorption scales (optical depth in B of a domain-wide slab at the density maximum): {}",
        scales.map(|s| format!("{s}")).join(", ")
    );
    let (w, n_panels) = (args.width, scales.len() as u32);
    let bar = progress::bar("rendering", 0);
    let mut images = Vec::new();
    for (k, &scale) in scales.iter().enumerate() {
        let tf = TransferFunction::Physical(PhysicalTf {
            absorption_scale: scale,
            filters: args.filters,
            ..PhysicalTf::default()
        });
        let optics = renderer.optics(&tf)?;
        let (image, _) =
            renderer.render_with_progress(&camera, w, w, &optics, &opts, &|done, n| {
                bar.set_length(n * u64::from(n_panels));
                bar.set_position(k as u64 * n + done);
            })?;
        images.push(image);
    }
    bar.finish_and_clear();
    // One exposure for all panels, from the emission-only one: absorption then shows as
    // light taken away, not renormalised back.
    let tone = ToneMap {
        exposure: ToneMap::auto_exposure(&images[0], args.exposure_percentile),
        ..ToneMap::default()
    };
    let (sw, sh) = (w * n_panels, w + LABEL_BAND);
    let mut rgb = vec![255u8; 3 * sw as usize * sh as usize];
    for (k, image) in images.iter().enumerate() {
        let panel = to_rgb8(image, &tone);
        let row_bytes = 3 * w as usize;
        for (y, src) in panel.chunks_exact(row_bytes).enumerate() {
            let start = 3 * (y * sw as usize + k * w as usize);
            rgb[start..start + row_bytes].copy_from_slice(src);
        }
        let [r, g, b] = mean_colour(&panel);
        println!(
            "panel {}: absorption {}: mean colour ({r:.1}, {g:.1}, {b:.1}), R/B {:.3}",
            k + 1,
            scales[k],
            r / b.max(1e-9)
        );
    }
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (sw, sh)).into_drawing_area();
        // Small enough that "absorption 80000" fits its panel.
        let font = ("sans-serif", (w / 13).clamp(8, LABEL_BAND * 2 / 3)).into_font();
        for (k, &scale) in scales.iter().enumerate() {
            let x = k as i32 * w as i32 + 6;
            root.draw(&Text::new(
                format!("absorption {scale}"),
                (x, w as i32 + 4),
                font.clone(),
            ))?;
        }
        root.present()?;
    }
    write_rgb_png(path, &rgb, sw, sh)?;
    println!(
        "wrote {} ({sw}x{sh}): {} panels of {w}x{w}, {} (seed {}), filters {}, exposure {:.4}",
        path.display(),
        n_panels,
        args.synth,
        args.seed,
        args.filters.map(Filter::name).join(","),
        tone.exposure
    );
    Ok(())
}

/// The mean 8-bit colour of an RGB8 buffer.
fn mean_colour(rgb: &[u8]) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for px in rgb.chunks_exact(3) {
        for c in 0..3 {
            sum[c] += f64::from(px[c]);
        }
    }
    let n = (rgb.len() / 3).max(1) as f64;
    sum.map(|s| s / n)
}

/// Fail early, with the path in the message, when `path`'s directory does not exist.
fn check_parent_dir(path: &Path) -> Result<()> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    anyhow::ensure!(
        parent.is_dir(),
        "cannot write {}: directory {} does not exist",
        path.display(),
        parent.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::optics::physical::DEFAULT_FILTERS;

    #[test]
    fn powers_of_ten_get_superscripts_and_others_nothing() {
        assert_eq!(power_of_ten_label(100.0), "10²");
        assert_eq!(power_of_ten_label(1e6), "10⁶");
        assert_eq!(power_of_ten_label(1e-3), "10⁻³");
        assert_eq!(power_of_ten_label(200.0), "");
    }

    #[test]
    fn default_filters_are_the_plot_default() {
        assert_eq!(parse_filter_list("R,V,B").unwrap(), DEFAULT_FILTERS);
    }
}
