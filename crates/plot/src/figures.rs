//! The four figures. Each takes plain numbers and returns its [`Svg`].

use crate::axis::{decimate, range, single};
use crate::panel::{
    GAP_X, GAP_Y, INK, LEGEND, MARGIN_L, MARGIN_T, MARK, NOTE, PANEL_H, PANEL_TITLE, PANEL_W,
    Panel, Scale, WHITE, color, page,
};
use crate::svg::{Anchor, Color, Stroke, Svg, TextStyle};

/// Points kept per drawn series (the min–max envelope of longer series, [`decimate`]).
const BUCKETS: usize = 1500;
/// Height of one legend line \[px\].
const LINE: f64 = 16.0;

/// A named series.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub name: String,
    /// One value per abscissa.
    pub values: Vec<f64>,
}

/// Draws `curves` in a panel's clip, one colour each, against `x` (decimated).
fn draw_curves(svg: &mut Svg, panel: &Panel, xs: (&[f64], &Scale), y: &Scale, curves: &[Curve]) {
    let (abscissa, x) = xs;
    panel.clip(svg, |svg| {
        for (k, curve) in curves.iter().enumerate() {
            let points: Vec<(f64, f64)> = decimate(abscissa, &curve.values, BUCKETS)
                .into_iter()
                .map(|(a, v)| (x.px(a), y.px(v)))
                .collect();
            svg.polyline(&points, &Stroke::solid(color(k), 1.2));
        }
    });
}

/// Writes `entries` (text, colour) left to right from (x, y), wrapping at `right`; returns the
/// baseline of the last line.
fn legend_row(svg: &mut Svg, x: f64, y: f64, right: f64, entries: &[(String, Color)]) -> f64 {
    let (mut pen, mut baseline) = (x, y);
    for (text, colour) in entries {
        let style = TextStyle {
            color: *colour,
            ..LEGEND
        };
        let width = style.width(text);
        if pen > x && pen + width > right {
            pen = x;
            baseline += LINE;
        }
        svg.text(pen, baseline, text, &style);
        pen += width + 18.0;
    }
    baseline
}

// ---------------------------------------------------------------- time history

/// A coordinate or rate against time: panel title, axis label with unit, values.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Panel title, e.g. `θ (pitch)`.
    pub title: String,
    /// Axis label with unit, e.g. `θ [rad]`.
    pub unit: String,
    /// One value per time.
    pub values: Vec<f64>,
}

/// The road input panel: the road height under each suspension.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadTraces {
    /// One curve per suspension, named by its label.
    pub curves: Vec<Curve>,
}

/// The time-history figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistory<'a> {
    /// Page title (the case: model file and excitation).
    pub title: String,
    /// Second line (method, initial condition, reference of the coordinates).
    pub subtitle: String,
    /// Times \[s\], ascending.
    pub t: &'a [f64],
    /// The road input, drawn across the top; `None` without a road.
    pub road: Option<RoadTraces>,
    /// Per row: the coordinate (left panel) and its rate (right panel).
    pub rows: Vec<(Trace, Trace)>,
}

/// Two panels per row — a coordinate and its rate against time — under the road input.
#[must_use]
pub fn time_history(data: &TimeHistory<'_>) -> Svg {
    let rows = data.rows.len() + usize::from(data.road.is_some());
    let width = MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0;
    let height = MARGIN_T + rows as f64 * (PANEL_H + GAP_Y) + 10.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let (t0, t1) = match (data.t.first(), data.t.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let top = |row: usize| MARGIN_T + 16.0 + row as f64 * (PANEL_H + GAP_Y);
    let mut row = 0;
    if let Some(road) = &data.road {
        let panel = Panel::new(MARGIN_L, top(0), 2.0 * PANEL_W + GAP_X);
        let (lo, hi) = range(road.curves.iter().flat_map(|c| c.values.iter().copied()));
        let (x, y) = (panel.x_linear(t0, t1), panel.y_linear(lo, hi));
        panel.draw(
            &mut svg,
            "road input under each suspension",
            (&x, "t [s]"),
            (&y, "u [m]"),
        );
        draw_curves(&mut svg, &panel, (data.t, &x), &y, &road.curves);
        let entries: Vec<(String, Color)> = road
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| (format!("— {}", c.name), color(k)))
            .collect();
        let title_end = panel.x0 + PANEL_TITLE.width("road input under each suspension") + 24.0;
        legend_row(
            &mut svg,
            title_end,
            panel.y0 - 8.0,
            panel.x0 + panel.width,
            &entries,
        );
        row = 1;
    }
    for (r, (value, rate)) in data.rows.iter().enumerate() {
        for (col, trace) in [value, rate].into_iter().enumerate() {
            let panel = Panel::new(
                MARGIN_L + col as f64 * (PANEL_W + GAP_X),
                top(row + r),
                PANEL_W,
            );
            let (lo, hi) = range(trace.values.iter().copied());
            let (x, y) = (panel.x_linear(t0, t1), panel.y_linear(lo, hi));
            panel.draw(&mut svg, &trace.title, (&x, "t [s]"), (&y, &trace.unit));
            let curve = Curve {
                name: String::new(),
                values: trace.values.clone(),
            };
            draw_curves(
                &mut svg,
                &panel,
                (data.t, &x),
                &y,
                std::slice::from_ref(&curve),
            );
        }
    }
    svg
}

// ---------------------------------------------------------------- frequency response

/// One panel of the frequency response: a coordinate and one curve per input pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Panel title, e.g. `θ (pitch)`.
    pub title: String,
    /// Axis label with unit, e.g. `|θ/u| [rad/m]`.
    pub unit: String,
    /// |H| per pattern, one value per frequency.
    pub curves: Vec<Curve>,
}

/// The frequency-response figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse<'a> {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// Frequencies, ascending, positive (rad/s or Hz: as `x_label` says).
    pub omegas: &'a [f64],
    /// The x axis's label with its unit, e.g. `ω [rad/s]`.
    pub x_label: String,
    /// One panel per coordinate.
    pub axes: Vec<Axis>,
    /// Natural frequencies (in the x axis's unit) with their names (`ω03`), marked by dashed
    /// lines, and the unit their values are listed in (`rad/s`).
    pub natural: Vec<(String, f64)>,
    /// The unit of the listed natural frequencies.
    pub natural_unit: String,
}

/// One log–log panel per coordinate; dashed lines at the natural frequencies, tagged above the
/// first panel (staggered so that tags do not overlap); legend and the natural frequencies'
/// values in a band below the panels, clear of every curve.
#[must_use]
pub fn frequency_response(data: &FrequencyResponse<'_>) -> Svg {
    let w = PANEL_W * 1.6;
    let title_column = 150.0;
    let legend_lines = 3.0;
    let width = MARGIN_L + w + title_column;
    let top = MARGIN_T + 40.0;
    let height = top + data.axes.len() as f64 * (PANEL_H + GAP_Y) + legend_lines * LINE + 10.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let positive = |v: &&f64| **v > 0.0 && v.is_finite();
    let (lx0, lx1) = match (
        data.omegas.iter().find(positive),
        data.omegas.iter().rev().find(positive),
    ) {
        (Some(a), Some(b)) if b > a => (a.log10(), b.log10()),
        (Some(a), _) => (a.log10() - 1.0, a.log10() + 1.0),
        _ => (-1.0, 1.0),
    };
    let mut last_bottom = top;
    for (p, axis) in data.axes.iter().enumerate() {
        let panel = Panel::new(MARGIN_L, top + p as f64 * (PANEL_H + GAP_Y), w);
        let logs = axis
            .curves
            .iter()
            .flat_map(|c| c.values.iter().copied())
            .filter(|v| *v > 0.0)
            .map(f64::log10);
        let (lo, hi) = range(logs);
        // At most eight decades: deeper notches are cut by the clip.
        let lo = lo.max(hi - 8.0);
        let x = Scale::log(lx0, lx1, panel.x0, panel.x0 + w);
        let y = Scale::log(lo, hi, panel.y0 + PANEL_H, panel.y0);
        panel.draw(&mut svg, "", (&x, &data.x_label), (&y, &axis.unit));
        svg.text(
            panel.x0 + w + 12.0,
            panel.y0 + 16.0,
            &axis.title,
            &PANEL_TITLE,
        );
        panel.clip(&mut svg, |svg| {
            for (_, omega) in data.natural.iter().filter(|(_, o)| x.contains(*o)) {
                let px = x.px(*omega);
                svg.line(
                    px,
                    panel.y0,
                    px,
                    panel.y0 + PANEL_H,
                    &Stroke::dashed(MARK, 1.0),
                );
            }
        });
        draw_curves(&mut svg, &panel, (data.omegas, &x), &y, &axis.curves);
        if p == 0 {
            natural_tags(&mut svg, &panel, &x, &data.natural);
        }
        last_bottom = panel.y0 + PANEL_H;
    }
    let right = width - 10.0;
    let patterns: Vec<(String, Color)> = data
        .axes
        .first()
        .map(|a| {
            a.curves
                .iter()
                .enumerate()
                .map(|(k, c)| (format!("— {}", c.name), color(k)))
                .collect()
        })
        .unwrap_or_default();
    let y = legend_row(&mut svg, MARGIN_L, last_bottom + 56.0, right, &patterns);
    let values: Vec<(String, Color)> = data
        .natural
        .iter()
        .map(|(name, omega)| (format!("{name} = {omega:.3} {}", data.natural_unit), INK))
        .collect();
    legend_row(&mut svg, MARGIN_L, y + LINE, right, &values);
    svg
}

/// The natural frequencies' names above the panel's frame, each centred on its dashed line,
/// raised to a second or third row where it would overlap its neighbour.
fn natural_tags(svg: &mut Svg, panel: &Panel, x: &Scale, natural: &[(String, f64)]) {
    let style = TextStyle {
        anchor: Anchor::Middle,
        color: MARK,
        ..NOTE
    };
    let mut shown: Vec<(f64, &str)> = natural
        .iter()
        .filter(|(_, o)| x.contains(*o))
        .map(|(name, o)| (x.px(*o), name.as_str()))
        .collect();
    shown.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut row_end = [f64::NEG_INFINITY; 3];
    for (px, name) in shown {
        let half = style.width(name) / 2.0 + 2.0;
        let row = row_end.iter().position(|end| px - half > *end).unwrap_or(0);
        row_end[row] = px + half;
        svg.text(px, panel.y0 - 4.0 - 11.0 * row as f64, name, &style);
    }
}

// ---------------------------------------------------------------- modal map

/// The modal map's curves: the azimuth grid \[deg\] and, per drawn elevation \[deg\], every
/// frequency's values over it (`series[j][k]` = ω_j at azimuth k, rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct MapCurves {
    /// Azimuths \[deg\], ascending.
    pub azimuths: Vec<f64>,
    /// Per elevation \[deg\]: ω_j over the azimuths.
    pub curves: Vec<(f64, Vec<Vec<f64>>)>,
}

/// The modal map figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalMap {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// The curves.
    pub map: MapCurves,
    /// The model file's azimuth \[deg\] and its natural frequencies \[rad/s\], marked.
    pub file: (f64, Vec<f64>),
}

/// One panel per natural frequency (two columns): ω_j against azimuth, one colour per
/// elevation, the model file's angles marked (dashed line at its azimuth, a square per mode).
#[must_use]
pub fn modal_map(data: &ModalMap) -> Svg {
    let map = &data.map;
    let n = map.curves.first().map_or(0, |(_, s)| s.len());
    let rows = n.div_ceil(2) as f64;
    let width = MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0;
    let height = MARGIN_T + rows * (PANEL_H + GAP_Y) + 50.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let (a0, a1) = match (map.azimuths.first(), map.azimuths.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a - 1.0, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let (file_azimuth, file_omegas) = (&data.file.0, &data.file.1);
    for j in 0..n {
        let panel = Panel::new(
            MARGIN_L + (j % 2) as f64 * (PANEL_W + GAP_X),
            MARGIN_T + 16.0 + (j / 2) as f64 * (PANEL_H + GAP_Y),
            PANEL_W,
        );
        let values = || {
            map.curves
                .iter()
                .flat_map(|(_, s)| s[j].iter().copied())
                .chain(file_omegas.get(j).copied())
        };
        let (lo, hi) = range(values());
        let (x, y) = (panel.x_linear(a0, a1), panel.y_linear(lo, hi));
        // A frequency that does not move (a wheel hop the tower does not couple) is drawn flat
        // on a padded axis whose ticks need not show it: the title does.
        let title = match single(values()) {
            Some(v) => format!("ω{} = {v:.6} rad/s at every angle", j + 1),
            None => format!("ω{}", j + 1),
        };
        panel.draw(&mut svg, &title, (&x, "azimuth ψ [°]"), (&y, "ω [rad/s]"));
        let curves: Vec<Curve> = map
            .curves
            .iter()
            .map(|(elevation, s)| Curve {
                name: format!("{elevation}"),
                values: s[j].clone(),
            })
            .collect();
        draw_curves(&mut svg, &panel, (&map.azimuths, &x), &y, &curves);
        if let (true, Some(&v)) = (x.contains(*file_azimuth), file_omegas.get(j)) {
            let px = x.px(*file_azimuth);
            svg.line(
                px,
                panel.y0,
                px,
                panel.y0 + PANEL_H,
                &Stroke::dashed(MARK, 1.0),
            );
            svg.rect(px - 3.5, y.px(v) - 3.5, 7.0, 7.0, Some(INK), None);
        }
    }
    let mut entries: Vec<(String, Color)> = map
        .curves
        .iter()
        .enumerate()
        .map(|(k, (elevation, _))| (format!("— elevation ϑ = {elevation}°"), color(k)))
        .collect();
    entries.push(("■ the model file's angles".to_string(), INK));
    legend_row(&mut svg, MARGIN_L, height - 24.0, width - 10.0, &entries);
    svg
}

// ---------------------------------------------------------------- mode shapes

/// What a drawn part is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// A rigid body's outline (a polyline through its points).
    Body,
    /// A spring–damper between its two points (the second may be the ground).
    Spring,
    /// An unsprung wheel at its single point.
    Wheel,
}

/// A part of the drawing: points at rest (x, y, z) \[m, platform axes from S\] and their
/// displacement in the mode (any common scale: the figure scales each mode to be seen).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What it is.
    pub kind: PartKind,
    /// Points at rest.
    pub rest: Vec<[f64; 3]>,
    /// Their displacements in the mode (same length as `rest`).
    pub shift: Vec<[f64; 3]>,
}

/// One mode: its heading, the lines printed beside its views, and its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeView {
    /// Heading, e.g. `mode 1: ω = 29.810 rad/s (paper ω03)`.
    pub title: String,
    /// Lines printed to the right (components of the shape, displacement per suspension).
    pub lines: Vec<String>,
    /// The parts.
    pub parts: Vec<Part>,
}

/// The mode-shape figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShapes {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// One row per mode.
    pub modes: Vec<ModeView>,
}

/// One row per mode: the structure seen from the side (x forward to the right, y up) and from
/// behind (z to the right, y up), at rest dashed and displaced solid, at one length scale for
/// every view; beside them the mode's numbers.
#[must_use]
pub fn mode_shapes(data: &ModeShapes) -> Svg {
    const VIEW_W: f64 = 380.0;
    const VIEW_H: f64 = 170.0;
    const NOTES_W: f64 = 300.0;
    let left = 30.0;
    let width = left + 2.0 * VIEW_W + 40.0 + NOTES_W;
    let row_h = VIEW_H + 50.0;
    let height = MARGIN_T + 16.0 + data.modes.len() as f64 * row_h;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    // One length scale [px/m] for all views: the larger extent of every rest point fits.
    let points = || {
        data.modes
            .iter()
            .flat_map(|m| m.parts.iter().flat_map(|p| p.rest.iter()))
    };
    let (bounds_x, bounds_y, bounds_z) = (
        span(points().map(|p| p[0])),
        span(points().map(|p| p[1])),
        span(points().map(|p| p[2])),
    );
    // The structure's size [m]: its larger horizontal extent.
    let size = (bounds_x.1 - bounds_x.0).max(bounds_z.1 - bounds_z.0);
    let margin = 0.25 * size.max(bounds_y.1 - bounds_y.0);
    let scale = (VIEW_W / (bounds_x.1 - bounds_x.0 + 2.0 * margin))
        .min(VIEW_W / (bounds_z.1 - bounds_z.0 + 2.0 * margin))
        .min(VIEW_H / (bounds_y.1 - bounds_y.0 + 2.0 * margin));
    let scale = if scale.is_finite() && scale > 0.0 {
        scale
    } else {
        1.0
    };
    for (row, mode) in data.modes.iter().enumerate() {
        let y0 = MARGIN_T + 24.0 + row as f64 * row_h;
        svg.text(left, y0 - 4.0, &mode.title, &PANEL_TITLE);
        // Displacements drawn at 12 % of the structure's size.
        let largest = mode
            .parts
            .iter()
            .flat_map(|p| p.shift.iter().flat_map(|s| s.iter().map(|v| v.abs())))
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let amplify = if largest > 0.0 {
            0.12 * size / largest
        } else {
            0.0
        };
        for (v, (axis, bounds, name)) in [
            (0, bounds_x, "side: x forward →, y up"),
            (2, bounds_z, "from behind: z right →, y up"),
        ]
        .into_iter()
        .enumerate()
        {
            let x0 = left + v as f64 * (VIEW_W + 20.0);
            let top = y0 + 6.0;
            svg.rect(x0, top, VIEW_W, VIEW_H, Some(WHITE), Some(INK));
            svg.text(x0 + 4.0, top + VIEW_H + 14.0, name, &NOTE);
            let cx = x0 + VIEW_W / 2.0 - scale * (bounds.0 + bounds.1) / 2.0;
            let cy = top + VIEW_H / 2.0 + scale * (bounds_y.0 + bounds_y.1) / 2.0;
            let project = |p: [f64; 3]| (cx + scale * p[axis], cy - scale * p[1]);
            svg.clipped(x0, top, VIEW_W, VIEW_H, |svg| {
                let ground = cy - scale * bounds_y.0;
                svg.line(x0, ground, x0 + VIEW_W, ground, &Stroke::solid(MARK, 1.0));
                for part in &mode.parts {
                    draw_part(svg, part, &project, amplify);
                }
            });
        }
        let notes_x = left + 2.0 * VIEW_W + 40.0;
        for (k, line) in mode.lines.iter().enumerate() {
            svg.text(notes_x, y0 + 20.0 + 14.0 * k as f64, line, &NOTE);
        }
    }
    svg
}

/// The (min, max) of finite values, (−1, 1) without any.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo <= hi { (lo, hi) } else { (-1.0, 1.0) }
}

/// A part at rest (dashed, grey) and displaced by `amplify` × its shift (solid).
fn draw_part(svg: &mut Svg, part: &Part, project: &impl Fn([f64; 3]) -> (f64, f64), amplify: f64) {
    let moved: Vec<[f64; 3]> = part
        .rest
        .iter()
        .zip(&part.shift)
        .map(|(r, s)| {
            [
                r[0] + amplify * s[0],
                r[1] + amplify * s[1],
                r[2] + amplify * s[2],
            ]
        })
        .collect();
    let rest: Vec<(f64, f64)> = part.rest.iter().map(|p| project(*p)).collect();
    let moved: Vec<(f64, f64)> = moved.iter().map(|p| project(*p)).collect();
    match part.kind {
        PartKind::Body => {
            svg.polyline(&rest, &Stroke::dashed(MARK, 1.0));
            svg.polyline(&moved, &Stroke::solid(color(0), 2.0));
        }
        PartKind::Spring => {
            svg.polyline(&moved, &Stroke::solid(color(1), 1.0));
            for p in &moved {
                svg.circle(p.0, p.1, 2.0, Some(color(1)), &Stroke::solid(color(1), 1.0));
            }
        }
        PartKind::Wheel => {
            let r = 7.0;
            for p in &rest {
                svg.circle(p.0, p.1, r, None, &Stroke::dashed(MARK, 1.0));
            }
            for p in &moved {
                svg.circle(p.0, p.1, r, None, &Stroke::solid(color(2), 1.5));
            }
        }
    }
}

// ---------------------------------------------------------------- layout from above

/// A marked point of the layout drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Its label.
    pub label: String,
    /// Longitudinal position x \[m\].
    pub x: f64,
    /// Lateral position z \[m\].
    pub z: f64,
    /// What it is: 0 a suspension (circle), 1 a mount (square), 2 a reference point (cross).
    pub kind: u8,
}

/// The layout seen from above: x forward to the right, z (right) down the page; suspensions
/// as circles, mounts as squares, reference points (S, B, G) as crosses, each labelled; the
/// platform as the rectangle through its suspensions.
#[must_use]
pub fn layout_top(title: &str, marks: &[Mark]) -> Svg {
    let (width, height) = (560.0, 380.0);
    let mut svg = Svg::new(width, height);
    page(&mut svg, title, "seen from above: x forward →, z (right) ↓");
    let xs = span(marks.iter().map(|m| m.x));
    let zs = span(marks.iter().map(|m| m.z));
    let (frame_x, frame_y, frame_w, frame_h) = (40.0, 56.0, width - 80.0, height - 86.0);
    let margin = 0.15 * (xs.1 - xs.0).max(zs.1 - zs.0).max(1e-3);
    let scale =
        (frame_w / (xs.1 - xs.0 + 2.0 * margin)).min(frame_h / (zs.1 - zs.0 + 2.0 * margin));
    let cx = frame_x + frame_w / 2.0 - scale * (xs.0 + xs.1) / 2.0;
    let cy = frame_y + frame_h / 2.0 - scale * (zs.0 + zs.1) / 2.0;
    let at = |x: f64, z: f64| (cx + scale * x, cy + scale * z);
    svg.rect(frame_x, frame_y, frame_w, frame_h, Some(WHITE), Some(INK));
    let suspensions: Vec<&Mark> = marks.iter().filter(|m| m.kind == 0).collect();
    if !suspensions.is_empty() {
        let (x0, x1) = span(suspensions.iter().map(|m| m.x));
        let (z0, z1) = span(suspensions.iter().map(|m| m.z));
        let corners = [at(x0, z0), at(x1, z0), at(x1, z1), at(x0, z1), at(x0, z0)];
        svg.polyline(&corners, &Stroke::solid(color(0), 1.5));
    }
    let label = TextStyle {
        anchor: Anchor::Start,
        ..NOTE
    };
    // Reference points sit close together (S, B, G): their labels are stacked.
    let mut references = 0.0;
    for m in marks {
        let (px, py) = at(m.x, m.z);
        let lift = if m.kind == 2 {
            references += 1.0;
            14.0 * (references - 1.0)
        } else {
            0.0
        };
        match m.kind {
            0 => svg.circle(px, py, 6.0, Some(WHITE), &Stroke::solid(color(1), 1.5)),
            1 => svg.rect(px - 4.0, py - 4.0, 8.0, 8.0, Some(color(2)), None),
            _ => {
                let ink = Stroke::solid(INK, 1.2);
                svg.line(px - 5.0, py - 5.0, px + 5.0, py + 5.0, &ink);
                svg.line(px - 5.0, py + 5.0, px + 5.0, py - 5.0, &ink);
            }
        }
        svg.text(px + 8.0, py - 6.0 + lift, &m.label, &label);
    }
    svg
}
