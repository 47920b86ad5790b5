//! The colormap panel's opacity curve editor (issue 16): the field's histogram over the
//! mapped value `t` as bars on a log scale, the colormap as a strip under it, and the
//! opacity curve over both. A piecewise-linear curve is edited in place: drag a point,
//! click on empty space to add one, right-click or double-click a point to delete it.
//! A sum of Gaussians is drawn read-only, with a button that converts it to points.
//!
//! The widget edits the draft's `Opacity` only; the app commits the draft through the
//! library's checks as for every other widget, so the scene stays one `Scene::check`
//! accepts and a saved scene carries the edited curve. The maths is `opacity_curve`'s.

use amray::brick::Histogram;
use amray::optics::{Colormap, Opacity};
use eframe::egui::{self, Color32, Rect, Response, Sense, Stroke, pos2, vec2};

use super::opacity_curve::{
    GAUSSIAN_SAMPLES, bar_heights, delete, from_screen, hit, insert, move_point, sample, to_screen,
};

/// The plot's height, and the colormap strip's, in points.
const PLOT_HEIGHT: f32 = 130.0;
const STRIP_HEIGHT: f32 = 12.0;
/// Decades of volume the bars span below the largest bin.
const DECADES: f64 = 5.0;
/// How near a point the pointer must be to grab it, and the points' drawn radius.
const HIT_RADIUS: f32 = 7.0;
const POINT_RADIUS: f32 = 4.0;
/// Segments of the colormap strip and of a drawn Gaussian curve.
const SEGMENTS: usize = 128;

const CURVE: Color32 = Color32::from_rgb(255, 196, 64);
const BARS: Color32 = Color32::from_gray(92);

/// Draw the editor for `opacity` with the colormap `colormap` and `histogram` (or why
/// there is none); edits change `opacity`. Returns the rect `t` and the opacity are
/// drawn over.
pub fn show(
    ui: &mut egui::Ui,
    opacity: &mut Opacity,
    colormap: &str,
    histogram: Result<&Histogram, &str>,
) -> Rect {
    let width = ui.available_width().max(120.0);
    let size = vec2(width, PLOT_HEIGHT + STRIP_HEIGHT + 2.0);
    let sense = match opacity {
        Opacity::Linear { .. } => Sense::click_and_drag(),
        Opacity::Gaussians { .. } => Sense::hover(),
    };
    let (rect, response) = ui.allocate_exact_size(size, sense);
    let plot = Rect::from_min_size(rect.min, vec2(width, PLOT_HEIGHT));
    let strip = Rect::from_min_size(
        pos2(rect.left(), plot.bottom() + 2.0),
        vec2(width, STRIP_HEIGHT),
    );
    // Points sit inside by their radius, so the ends at t = 0 and 1 can be grabbed.
    let curve = plot.shrink(POINT_RADIUS);
    if let Opacity::Linear { points } = opacity {
        edit(ui, &response, curve, points);
    }
    let painter = ui.painter_at(rect);
    painter.rect_filled(plot, 2.0, Color32::from_gray(24));
    if let Ok(h) = histogram {
        draw_bars(&painter, curve, h);
    }
    draw_strip(&painter, strip, colormap);
    let highlighted = grabbed(ui, &response).or_else(|| {
        let points = linear_points(opacity)?;
        hit(points, curve, response.hover_pos()?, HIT_RADIUS)
    });
    draw_curve(&painter, curve, opacity, highlighted);
    match opacity {
        Opacity::Linear { points } => {
            let at = highlighted.and_then(|i| points.get(i));
            ui.label(match at {
                Some([t, a]) => format!("t = {t:.3}, opacity {a:.3}"),
                None => "drag a point; click to add one; right- or double-click to delete".into(),
            });
        }
        Opacity::Gaussians { .. } => {
            ui.horizontal(|ui| {
                ui.label("Gaussians (read-only)");
                if ui.button("convert to points").clicked() {
                    *opacity = Opacity::Linear {
                        points: sample(opacity, GAUSSIAN_SAMPLES),
                    };
                }
            });
        }
    }
    ui.label(describe(histogram))
        .on_hover_text("each cell no finer level refines counts once, weighted by its volume");
    curve
}

fn linear_points(opacity: &Opacity) -> Option<&[[f64; 2]]> {
    match opacity {
        Opacity::Linear { points } => Some(points),
        Opacity::Gaussians { .. } => None,
    }
}

/// The point being dragged, kept in egui's memory from the drag's start to its end.
fn grabbed(ui: &egui::Ui, response: &Response) -> Option<usize> {
    ui.data(|d| d.get_temp::<Option<usize>>(response.id.with("grabbed")))
        .flatten()
}

/// Apply the pointer's edits to `points` drawn in `curve`.
fn edit(ui: &egui::Ui, response: &Response, curve: Rect, points: &mut Vec<[f64; 2]>) {
    let id = response.id.with("grabbed");
    if response.drag_started() {
        // The point under the press, not under where the drag was recognised.
        let origin = ui.input(|i| i.pointer.press_origin());
        let grab = origin.and_then(|p| hit(points, curve, p, HIT_RADIUS));
        ui.data_mut(|d| d.insert_temp(id, grab));
    }
    let pos = response.interact_pointer_pos();
    if response.dragged()
        && let Some(i) = grabbed(ui, response)
        && let Some(p) = pos.and_then(|pos| from_screen(curve, pos))
    {
        move_point(points, i, p);
    }
    if response.drag_stopped() {
        ui.data_mut(|d| d.remove::<Option<usize>>(id));
    }
    let under = pos.and_then(|p| hit(points, curve, p, HIT_RADIUS));
    if response.secondary_clicked() || response.double_clicked() {
        if let Some(i) = under {
            delete(points, i);
        }
    } else if response.clicked()
        && under.is_none()
        && let Some(p) = pos.and_then(|pos| from_screen(curve, pos))
    {
        insert(points, p);
    }
}

fn draw_bars(painter: &egui::Painter, curve: Rect, h: &Histogram) {
    let heights = bar_heights(&h.volume, DECADES);
    let n = heights.len() as f32;
    for (i, &height) in heights.iter().enumerate() {
        if height <= 0.0 {
            continue;
        }
        let x0 = curve.left() + curve.width() * i as f32 / n;
        let x1 = curve.left() + curve.width() * (i + 1) as f32 / n;
        let top = curve.bottom() - height as f32 * curve.height();
        let bar = Rect::from_min_max(pos2(x0, top), pos2(x1, curve.bottom()));
        painter.rect_filled(bar, 0.0, BARS);
    }
}

fn draw_strip(painter: &egui::Painter, strip: Rect, colormap: &str) {
    let Ok(map) = Colormap::by_name(colormap) else {
        painter.rect_filled(strip, 0.0, Color32::GRAY);
        return;
    };
    let n = SEGMENTS as f32;
    for i in 0..SEGMENTS {
        let [r, g, b] = map.eval((i as f64 + 0.5) / SEGMENTS as f64);
        // The colormap is linear RGB; egui's `Rgba` is linear too and converts to sRGB.
        let colour = Color32::from(egui::Rgba::from_rgb(r, g, b));
        let x0 = strip.left() + strip.width() * i as f32 / n;
        let x1 = strip.left() + strip.width() * (i + 1) as f32 / n;
        let seg = Rect::from_min_max(pos2(x0, strip.top()), pos2(x1, strip.bottom()));
        painter.rect_filled(seg, 0.0, colour);
    }
}

fn draw_curve(painter: &egui::Painter, curve: Rect, opacity: &Opacity, highlighted: Option<usize>) {
    let stroke = Stroke::new(1.5, CURVE);
    match opacity {
        Opacity::Linear { points } => {
            // Constant beyond the ends, as `Opacity::eval` has it.
            let ends = points.first().zip(points.last());
            let Some((first, last)) = ends else { return };
            let line: Vec<_> = std::iter::once([0.0, first[1]])
                .chain(points.iter().copied())
                .chain(std::iter::once([1.0, last[1]]))
                .map(|p| to_screen(curve, p))
                .collect();
            painter.line(line, stroke);
            for (i, &p) in points.iter().enumerate() {
                let r = if highlighted == Some(i) { 1.5 } else { 1.0 } * POINT_RADIUS;
                painter.circle(to_screen(curve, p), r, Color32::WHITE, stroke);
            }
        }
        Opacity::Gaussians { .. } => {
            let line = (0..=SEGMENTS)
                .map(|i| {
                    let t = i as f64 / SEGMENTS as f64;
                    to_screen(curve, [t, opacity.eval(t)])
                })
                .collect();
            painter.line(line, stroke);
        }
    }
}

/// The histogram's caption: its scale, and the volume it leaves out.
fn describe(histogram: Result<&Histogram, &str>) -> String {
    let h = match histogram {
        Ok(h) => h,
        Err(e) => return format!("histogram: {e}"),
    };
    let total = h.in_range() + h.below + h.above + h.uncounted_volume;
    let percent = |v: f64| 100.0 * v / total.max(f64::MIN_POSITIVE);
    let mut text = format!("histogram: volume per bin, log scale over {DECADES} decades");
    if h.below > 0.0 || h.above > 0.0 {
        text += &format!(
            "; {:.1}% of the volume below the range, {:.1}% above",
            percent(h.below),
            percent(h.above)
        );
    }
    if h.uncounted > 0 {
        text += &format!(
            "; {} cells (≤ 0 on the log scale, or NaN; {:.1}% of the volume) not counted",
            h.uncounted,
            percent(h.uncounted_volume)
        );
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Event, PointerButton, Pos2, RawInput};

    /// The editor in a window-less egui context, fed pointer events pass by pass.
    struct Headless {
        ctx: egui::Context,
        time: f64,
        opacity: Opacity,
        curve: Rect,
    }

    impl Headless {
        fn new(opacity: Opacity) -> Headless {
            let mut h = Headless {
                ctx: egui::Context::default(),
                time: 0.0,
                opacity,
                curve: Rect::NOTHING,
            };
            h.pass(vec![]);
            h
        }

        fn pass(&mut self, events: Vec<Event>) {
            self.time += 0.05;
            let input = RawInput {
                screen_rect: Some(Rect::from_min_size(Pos2::ZERO, vec2(400.0, 400.0))),
                time: Some(self.time),
                events,
                ..Default::default()
            };
            let (opacity, curve) = (&mut self.opacity, &mut self.curve);
            let _ = self.ctx.run_ui(input, |ui| {
                *curve = show(ui, opacity, "viridis", Err("none"));
            });
        }

        fn at(&self, p: [f64; 2]) -> Pos2 {
            to_screen(self.curve, p)
        }

        fn button(pos: Pos2, button: PointerButton, pressed: bool) -> Event {
            Event::PointerButton {
                pos,
                button,
                pressed,
                modifiers: Default::default(),
            }
        }

        fn click(&mut self, pos: Pos2, button: PointerButton) {
            self.pass(vec![
                Event::PointerMoved(pos),
                Self::button(pos, button, true),
            ]);
            self.pass(vec![Self::button(pos, button, false)]);
            self.pass(vec![]);
        }

        fn drag(&mut self, from: Pos2, to: Pos2) {
            self.pass(vec![Event::PointerMoved(from)]);
            self.pass(vec![Self::button(from, PointerButton::Primary, true)]);
            for s in 1..=5 {
                let p = from + (to - from) * (s as f32 / 5.0);
                self.pass(vec![Event::PointerMoved(p)]);
            }
            self.pass(vec![Self::button(to, PointerButton::Primary, false)]);
            self.pass(vec![]);
        }

        fn points(&self) -> Vec<[f64; 2]> {
            match &self.opacity {
                Opacity::Linear { points } => points.clone(),
                Opacity::Gaussians { .. } => panic!("not points"),
            }
        }
    }

    fn near(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 0.02 && (a[1] - b[1]).abs() < 0.02
    }

    #[test]
    fn the_pointer_adds_drags_and_deletes_points() {
        let mut h = Headless::new(Opacity::default());
        assert!(h.curve.width() > 100.0, "{:?}", h.curve);
        // A click away from the curve adds a point there.
        let added = [0.3, 0.8];
        h.click(h.at(added), PointerButton::Primary);
        let points = h.points();
        assert_eq!(points.len(), 3, "{points:?}");
        assert!(near(points[1], added), "{points:?}");
        // Dragging it moves it; past its neighbour it stops there.
        h.drag(h.at(points[1]), h.at([0.5, 0.2]));
        assert!(near(h.points()[1], [0.5, 0.2]), "{:?}", h.points());
        h.drag(h.at([0.5, 0.2]), h.at([1.4, 0.4]));
        assert!(near(h.points()[1], [1.0, 0.4]), "{:?}", h.points());
        // A right-click deletes it; the last two stay.
        h.click(h.at(h.points()[1]), PointerButton::Secondary);
        assert_eq!(h.points().len(), 2, "{:?}", h.points());
        h.click(h.at([0.0, 0.0]), PointerButton::Secondary);
        assert_eq!(h.points(), vec![[0.0, 0.0], [1.0, 1.0]]);
    }

    #[test]
    fn a_gaussian_is_not_edited_by_the_pointer() {
        let g = Opacity::Gaussians {
            gaussians: vec![amray::optics::Gaussian {
                center: 0.5,
                width: 0.1,
                height: 1.0,
            }],
        };
        let mut h = Headless::new(g.clone());
        h.click(h.at([0.3, 0.3]), PointerButton::Primary);
        h.drag(h.at([0.5, 1.0]), h.at([0.2, 0.2]));
        assert_eq!(h.opacity, g);
    }
}
