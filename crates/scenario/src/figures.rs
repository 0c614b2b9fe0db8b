//! The commands' figures (feature `figures`): results turned into roverdyn-plot's plain data —
//! the coordinates' names and units, the road input, the mode-shape drawing's geometry by the
//! kinematics' body frames, the layout from above — and written as SVG or PNG by the file's extension.

use std::path::Path;

use roverdyn::kinematics::{Attachment, BodyFrame, BodyKind, ElementKind, Layout, LayoutBody};
use roverdyn::modal::UndampedMode;
use roverdyn::prelude::*;
use roverdyn::response::Response;
use roverdyn_plot::{
    Axis, Curve, Format, FrequencyResponse, Mark, ModalMap, ModeShapes, ModeView, Outline, Part,
    PartKind, RoadTraces, TimeHistory, Trace,
};
pub use roverdyn_plot::{MapCurves, Svg};

/// The plot format from the file's extension (`.svg` or `.png`).
///
/// # Errors
/// The message of [`roverdyn_plot::PlotError::UnknownFormat`].
pub fn check_extension(path: &Path) -> Result<Format, String> {
    Format::of(path).map_err(|e| e.to_string())
}

/// The figure's bytes in the format of `path`'s extension.
///
/// # Errors
/// An unknown extension, or a figure that cannot be rendered.
pub fn encode(path: &Path, svg: &Svg) -> Result<Vec<u8>, String> {
    let format = check_extension(path)?;
    roverdyn_plot::encode(svg, format).map_err(|e| e.to_string())
}

/// The case's name in a title: the model file's name, not its whole path.
#[must_use]
pub fn case_name(model: &Path) -> String {
    model.file_name().map_or_else(
        || model.display().to_string(),
        |f| f.to_string_lossy().into_owned(),
    )
}

/// A coordinate's panel title and symbol: `theta` → (`θ (pitch)`, `θ`).
fn symbol(name: &str) -> (String, String) {
    let known = [
        ("y", "y", "y"),
        ("theta", "θ (pitch)", "θ"),
        ("phi", "φ (roll)", "φ"),
        ("y_w", "y_w (tower bounce)", "y_w"),
        ("theta_w", "θ_w (tower pitch)", "θ_w"),
        ("phi_w", "φ_w (tower roll)", "φ_w"),
    ];
    match known.iter().find(|(n, _, _)| *n == name) {
        Some((_, title, s)) => ((*title).to_string(), (*s).to_string()),
        None => (name.replace('_', " "), name.to_string()),
    }
}

/// The coordinates a figure shows: the platform's y, θ, φ and, with a tower, the payload's
/// θ_w, φ_w.
fn shown(layout: &Layout) -> Vec<usize> {
    let mut rows = vec![0, 1, 2];
    if let Some(f) = layout.tower_frame() {
        rows.extend([f.pitch, f.roll]);
    }
    rows
}

/// The time history of `response`: the road input (when there is one), then each shown
/// coordinate (plus `offset` when absolute) and its rate.
#[must_use]
pub fn time_history(
    response: &Response,
    layout: &Layout,
    platform: &Platform,
    offset: Option<&[f64]>,
    title: String,
    subtitle: String,
) -> Svg {
    let mut data = TimeHistoryData::new(layout, offset, response.inputs(), response.len());
    data.add(response, 0);
    data.svg(platform, title, subtitle)
}

/// A coordinate the time history shows.
#[derive(Debug, Clone)]
struct ShownCoordinate {
    index: usize,
    offset: f64,
    name: String,
    units: [String; 2],
    envelopes: [roverdyn_plot::Envelope; 2],
}

/// What the time history draws, gathered as a run goes (a streamed run's blocks, or a whole
/// response): the envelope of every shown coordinate, its rate and each road input
/// ([`roverdyn_plot::Envelope::drawn`], at most a few thousand points each whatever the run's
/// length), which inputs are equal at every sample, and whether any moves. The figure is the
/// same as from every sample.
#[derive(Debug, Clone)]
pub struct TimeHistoryData {
    /// The shown coordinates: index, offset added, name, units of the value and the rate, and
    /// the envelopes of both.
    coordinates: Vec<ShownCoordinate>,
    /// Each road input's envelope.
    inputs: Vec<roverdyn_plot::Envelope>,
    /// `equal[i][j]` (j < i): inputs i and j have been equal at every sample.
    equal: Vec<Vec<bool>>,
    /// Some input is not zero at some sample.
    moving: bool,
    /// The first and the last sample's times.
    span: Vec<f64>,
    /// A driving manoeuvre and the envelopes of its v, a_x, s, a_z.
    manoeuvre: Option<(
        roverdyn::excitation::Manoeuvre,
        [roverdyn_plot::Envelope; 4],
    )>,
}

impl TimeHistoryData {
    /// For a run of `samples` samples of `layout`'s coordinates (plus `offset` when
    /// absolute) under `inputs` road inputs.
    #[must_use]
    pub fn new(layout: &Layout, offset: Option<&[f64]>, inputs: usize, samples: usize) -> Self {
        let envelope = || roverdyn_plot::Envelope::drawn(samples);
        let coordinates = shown(layout)
            .into_iter()
            .map(|i| {
                let c = &layout.coordinates()[i];
                ShownCoordinate {
                    index: i,
                    offset: offset.and_then(|q| q.get(i)).copied().unwrap_or(0.0),
                    name: c.name.clone(),
                    units: [c.quantity.unit().into(), c.quantity.rate_unit().into()],
                    envelopes: [envelope(), envelope()],
                }
            })
            .collect();
        Self {
            coordinates,
            inputs: (0..inputs).map(|_| envelope()).collect(),
            equal: (0..inputs).map(|i| vec![true; i]).collect(),
            moving: false,
            span: Vec::new(),
            manoeuvre: None,
        }
    }

    /// Draws `manoeuvre`'s speed and forward acceleration (and, on a curved path, the distance
    /// and the lateral acceleration) in a row above the coordinates, for a run of `samples`.
    #[must_use]
    pub fn with_manoeuvre(
        mut self,
        manoeuvre: Option<&roverdyn::excitation::Manoeuvre>,
        samples: usize,
    ) -> Self {
        let envelope = || roverdyn_plot::Envelope::drawn(samples);
        self.manoeuvre =
            manoeuvre.map(|m| (m.clone(), [envelope(), envelope(), envelope(), envelope()]));
        self
    }

    /// Samples `from..` of `block` (a later block of a streamed run begins with the previous
    /// block's last sample: `from` = 1 leaves it out).
    pub fn add(&mut self, block: &Response, from: usize) {
        for k in from..block.len() {
            let t = block.t[k];
            let (q, q_dot) = (block.q(k), block.q_dot(k));
            for c in &mut self.coordinates {
                let [value, rate] = &mut c.envelopes;
                value.push(t, q[c.index] + c.offset);
                rate.push(t, q_dot[c.index]);
            }
            let u = block.u(k);
            for (i, envelope) in self.inputs.iter_mut().enumerate() {
                envelope.push(t, u[i]);
                self.moving |= u[i] != 0.0;
                for (j, same) in self.equal[i].iter_mut().enumerate() {
                    // Exactly equal, as comparing the whole series would find them.
                    *same &= u[i].partial_cmp(&u[j]) == Some(std::cmp::Ordering::Equal);
                }
            }
            if let Some((m, [v, a_x, distance, a_z])) = &mut self.manoeuvre {
                let (forward, lateral) = m.accelerations(t);
                v.push(t, m.speed(t));
                a_x.push(t, forward);
                distance.push(t, m.distance(t));
                a_z.push(t, lateral);
            }
            match self.span.len() {
                0 | 1 => self.span.push(t),
                _ => self.span[1] = t,
            }
        }
    }

    /// The figure.
    #[must_use]
    pub fn svg(&self, platform: &Platform, title: String, subtitle: String) -> Svg {
        let split = |e: &roverdyn_plot::Envelope| -> (Vec<f64>, Vec<f64>) {
            e.points().into_iter().unzip()
        };
        let trace = |title: &str, unit: &str, e: &roverdyn_plot::Envelope| {
            let (t, values) = split(e);
            Trace {
                title: title.into(),
                unit: unit.into(),
                values,
                times: Some(t),
            }
        };
        let mut rows: Vec<(Trace, Trace)> = Vec::new();
        if let Some((m, [v, a_x, distance, a_z])) = &self.manoeuvre {
            rows.push((
                trace("speed (manoeuvre)", "v [m/s]", v),
                trace("forward acceleration of the frame", "a_x [m/s²]", a_x),
            ));
            if !m.is_straight() {
                rows.push((
                    trace("distance along the path", "s [m]", distance),
                    trace("lateral acceleration (+ right)", "a_z [m/s²]", a_z),
                ));
            }
        }
        rows.extend(self.coordinates.iter().map(|c| {
            let (name, s) = symbol(&c.name);
            let [value, rate] = &c.envelopes;
            let ((t, values), (t_rate, rates)) = (split(value), split(rate));
            (
                Trace {
                    title: name.clone(),
                    unit: format!("{s} [{}]", c.units[0]),
                    values,
                    times: Some(t),
                },
                Trace {
                    title: format!("d{s}/dt"),
                    unit: format!("{s}' [{}]", c.units[1]),
                    values: rates,
                    times: Some(t_rate),
                },
            )
        }));
        // One curve per distinct input, named by every suspension that shares it.
        let mut curves: Vec<Curve> = Vec::new();
        let mut members: Vec<usize> = Vec::new();
        let mut times = Vec::new();
        for i in 0..self.inputs.len() {
            let label = platform.suspension_label(i);
            match members.iter().position(|&j| self.equal[i][j]) {
                Some(c) => curves[c].name = format!("{}, {label}", curves[c].name),
                None => {
                    let (t, values) = split(&self.inputs[i]);
                    curves.push(Curve {
                        name: label,
                        values,
                    });
                    members.push(i);
                    times.push(t);
                }
            }
        }
        let road = self.moving.then_some(RoadTraces {
            curves,
            times: Some(times),
        });
        roverdyn_plot::time_history(&TimeHistory {
            title,
            subtitle,
            t: &self.span,
            road,
            rows,
        })
    }
}

/// The transmissibility figure: |H| of each shown coordinate, one curve per pattern
/// (`curves[p][k][i]`: pattern p, frequency k, coordinate i), the natural frequencies marked.
#[must_use]
pub fn frequency_response(
    layout: &Layout,
    omegas: &[f64],
    patterns: &[(String, Vec<Vec<f64>>)],
    natural: &[f64],
    title: String,
    subtitle: String,
) -> Svg {
    let axes = shown(layout)
        .into_iter()
        .map(|i| {
            let c = &layout.coordinates()[i];
            let (name, s) = symbol(&c.name);
            Axis {
                title: name,
                unit: format!("|{s}/u| [{}/m]", c.quantity.unit()),
                curves: patterns
                    .iter()
                    .map(|(pattern, h)| Curve {
                        name: pattern.clone(),
                        values: h.iter().map(|row| row[i]).collect(),
                    })
                    .collect(),
            }
        })
        .collect();
    roverdyn_plot::frequency_response(&FrequencyResponse {
        title,
        subtitle,
        omegas,
        x_label: "ω [rad/s]".into(),
        axes,
        natural: paper_names(natural),
        natural_unit: "rad/s".into(),
    })
}

/// |H| per input pattern for the frequency-response figure: `h[p][k·n + i]` (pattern p,
/// frequency k of `frequencies`, coordinate i of `n`) as `(pattern name, [k][i])`.
#[must_use]
pub fn pattern_magnitudes(
    patterns: &[roverdyn::response::frf::InputPattern],
    h: &[Vec<nalgebra::Complex<f64>>],
    frequencies: usize,
    n: usize,
) -> Vec<(String, Vec<Vec<f64>>)> {
    patterns
        .iter()
        .zip(h)
        .map(|(p, hp)| {
            (
                p.name(),
                (0..frequencies)
                    .map(|k| (0..n).map(|i| hp[k * n + i].norm()).collect())
                    .collect(),
            )
        })
        .collect()
}

/// Natural frequencies (ascending) named in the paper's numbering: ω01 is the highest.
fn paper_names(natural: &[f64]) -> Vec<(String, f64)> {
    let n = natural.len();
    natural
        .iter()
        .enumerate()
        .map(|(j, w)| (format!("ω0{}", n - j), *w))
        .collect()
}

/// The modal map figure.
#[must_use]
pub fn modal_map(map: MapCurves, file: (f64, Vec<f64>), title: String, subtitle: String) -> Svg {
    roverdyn_plot::modal_map(&ModalMap {
        title,
        subtitle,
        map,
        file,
    })
}

/// The layout from above: the suspensions, the reference point S, the tower's mounts and its
/// points B and G, and each payload's outline through its mounts, named (the report's drawing).
#[must_use]
pub fn layout(platform: &Platform, title: String) -> Svg {
    let mut marks: Vec<Mark> = platform
        .suspensions()
        .iter()
        .enumerate()
        .map(|(i, s)| Mark {
            label: platform.suspension_label(i),
            x: s.x(),
            z: s.z(),
            kind: 0,
        })
        .collect();
    marks.push(Mark {
        label: "S".into(),
        x: 0.0,
        z: 0.0,
        kind: 2,
    });
    if let Some(t) = platform.tower() {
        for (i, m) in t.mounts().iter().enumerate() {
            marks.push(Mark {
                label: platform.mount_label(i),
                x: m.x(),
                z: m.z(),
                kind: 1,
            });
        }
        for (label, p) in [("B", t.base()), ("G", t.centre_of_mass())] {
            marks.push(Mark {
                label: label.into(),
                x: p[0],
                z: p[2],
                kind: 2,
            });
        }
    }
    let outlines: Vec<Outline> = platform
        .payloads()
        .iter()
        .map(|p| {
            let corners: Vec<(f64, f64)> = p.mounts().iter().map(|m| (m.x(), m.z())).collect();
            let mut points = mount_outline(&corners);
            points.pop();
            Outline {
                label: p.name().to_string(),
                points,
                mounts: p
                    .mounts()
                    .iter()
                    .enumerate()
                    .map(|(i, m)| Mark {
                        label: p.mount_label(i),
                        x: m.x(),
                        z: m.z(),
                        kind: 1,
                    })
                    .collect(),
            }
        })
        .collect();
    roverdyn_plot::layout_top(&title, &marks, &outlines)
}

/// Small displacement of the body point `r` in the mode `shape` (the small-angle point
/// velocity of docs/conventions.md is linear in its rates, so the same map takes q to the
/// displacement).
fn moved(frame: &BodyFrame, shape: &[f64], r: [f64; 3]) -> [f64; 3] {
    frame.point_velocity(shape, r)
}

/// The mode-shape drawing: the platform's plate, each suspension (with its wheel and tire),
/// every body on mounts — the tower's mount plane and mast, each payload's box — with its
/// mounts, at rest and in every undamped mode.
#[must_use]
pub fn mode_shapes(
    platform: &Platform,
    layout: &Layout,
    modes: &[UndampedMode],
    title: String,
    subtitle: String,
) -> Svg {
    let suspensions = platform.suspensions();
    let xs = suspensions.iter().map(|s| s.x());
    let zs = suspensions.iter().map(|s| s.z());
    let (x_lo, x_hi) = xs.fold((0.0f64, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let (z_lo, z_hi) = zs.fold((0.0f64, 0.0f64), |(a, b), z| (a.min(z), b.max(z)));
    let size = (x_hi - x_lo).max(z_hi - z_lo).max(1e-3);
    // Drawing heights [m]: the road a third of the size below S, a wheel halfway.
    let ground = -size / 3.0;
    let platform_frame = layout.platform_frame();
    let n = modes.len();
    let views = modes
        .iter()
        .enumerate()
        .map(|(j, mode)| {
            let shape = mode.shape.as_slice();
            let mut parts = Vec::new();
            let plate: Vec<[f64; 3]> = [
                [x_lo, 0.0, z_lo],
                [x_hi, 0.0, z_lo],
                [x_hi, 0.0, z_hi],
                [x_lo, 0.0, z_hi],
                [x_lo, 0.0, z_lo],
            ]
            .to_vec();
            parts.push(Part {
                kind: PartKind::Body,
                shift: plate
                    .iter()
                    .map(|r| moved(&platform_frame, shape, *r))
                    .collect(),
                rest: plate,
            });
            let mut lines = vec![format!("f = {:.4} Hz", mode.frequency_hz())];
            let components: Vec<String> = layout
                .names()
                .iter()
                .zip(shape)
                .map(|(name, v)| format!("{name} {v:+.4}"))
                .collect();
            for chunk in components.chunks(3) {
                lines.push(chunk.join(",  "));
            }
            lines.push(format!("shape scaled: {}", mode.normalization.as_str()));
            for (i, s) in suspensions.iter().enumerate() {
                let top = [s.x(), 0.0, s.z()];
                let top_shift = moved(&platform_frame, shape, top);
                let foot = [s.x(), ground, s.z()];
                match layout.wheel_coordinate(i) {
                    Some(w) => {
                        let hub = [s.x(), ground / 2.0, s.z()];
                        let hub_shift = [0.0, shape[w], 0.0];
                        parts.push(spring([hub, top], [hub_shift, top_shift]));
                        parts.push(spring([foot, hub], [[0.0; 3], hub_shift]));
                        parts.push(Part {
                            kind: PartKind::Wheel,
                            rest: vec![hub],
                            shift: vec![hub_shift],
                        });
                    }
                    None => parts.push(spring([foot, top], [[0.0; 3], top_shift])),
                }
            }
            let tops: Vec<String> = suspensions
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let v = moved(&platform_frame, shape, [s.x(), 0.0, s.z()])[1];
                    format!("{} {v:+.4}", platform.suspension_label(i))
                })
                .collect();
            lines.push("suspension tops (vertical):".to_string());
            for chunk in tops.chunks(3) {
                lines.push(format!("  {}", chunk.join(",  ")));
            }
            for body in layout.bodies() {
                mounted_parts(platform, layout, body, shape, &mut parts);
            }
            ModeView {
                title: format!(
                    "mode {}: ω = {:.4} rad/s (paper ω0{})",
                    j + 1,
                    mode.omega,
                    n - j
                ),
                lines,
                parts,
            }
        })
        .collect();
    roverdyn_plot::mode_shapes(&ModeShapes {
        title,
        subtitle,
        modes: views,
    })
}

fn spring(rest: [[f64; 3]; 2], shift: [[f64; 3]; 2]) -> Part {
    Part {
        kind: PartKind::Spring,
        rest: rest.to_vec(),
        shift: shift.to_vec(),
    }
}

/// The mounts of the rigid body with frame `frame`: each mount's (x, z) and the frame of the
/// body it stands on, in the layout's order.
fn mounts_of(layout: &Layout, frame: &BodyFrame) -> Vec<(f64, f64, BodyFrame)> {
    layout
        .elements()
        .iter()
        .filter(|e| e.kind == ElementKind::Mount)
        .filter_map(|e| match (e.upper, e.lower) {
            (Attachment::Body { frame: on, x, z }, Attachment::Body { frame: below, .. })
                if on.bounce == frame.bounce =>
            {
                Some((x, z, below))
            }
            _ => None,
        })
        .collect()
}

/// The closed polygon through the points (x, z), ordered around their centroid so that it is
/// a simple polygon (the first point repeated at the end; empty without points).
fn mount_outline(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let (cx, cz) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, z)| (a + x, b + z));
    let count = points.len().max(1) as f64;
    let (cx, cz) = (cx / count, cz / count);
    let mut outline = points.to_vec();
    outline.sort_by(|a, b| {
        (a.1 - cz)
            .atan2(a.0 - cx)
            .total_cmp(&(b.1 - cz).atan2(b.0 - cx))
    });
    if let Some(first) = outline.first().copied() {
        outline.push(first);
    }
    outline
}

/// A body drawn from its points at rest, moved as points of `frame` in the mode.
fn body_part(frame: &BodyFrame, shape: &[f64], rest: Vec<[f64; 3]>) -> Part {
    Part {
        kind: PartKind::Body,
        shift: rest.iter().map(|r| moved(frame, shape, *r)).collect(),
        rest,
    }
}

/// A rigid body on mounts (the tower, a payload; nothing for the platform and the wheels): its
/// mount plane (the polygon through its mounts at its base's height), then the tower's mast from
/// its base B to its centre of mass G, or a payload's box between its mount plane and G's
/// height; then each mount, from the carrier's point at the carrier's top (the platform's plate,
/// the top of the tower's mast or of the carrying payload's box) to the body's point in its mount
/// plane. Every point moves with its own body's frame (the displacement of a point is linear in
/// q, so the mode shape is passed as q).
fn mounted_parts(
    platform: &Platform,
    layout: &Layout,
    body: &LayoutBody,
    shape: &[f64],
    parts: &mut Vec<Part>,
) {
    let (Some(frame), Some(carrier), Some(centre)) = (
        body.frame(),
        body.carrier,
        platform.centre_of_mass_of(&body.name),
    ) else {
        return;
    };
    // The carrier's top: the platform's plate (S's height), the top of the tower's mast or of
    // the carrying payload's box (its centre of mass's height).
    let top = layout
        .bodies()
        .get(carrier)
        .and_then(|c| platform.centre_of_mass_of(&c.name))
        .map_or(0.0, |g| g[1]);
    let base = frame.origin;
    let mounts = mounts_of(layout, &frame);
    let corners: Vec<(f64, f64)> = mounts.iter().map(|(x, z, _)| (*x, *z)).collect();
    let outline = mount_outline(&corners);
    let at = |y: f64| -> Vec<[f64; 3]> { outline.iter().map(|(x, z)| [*x, y, *z]).collect() };
    parts.push(body_part(&frame, shape, at(base[1])));
    if body.kind == BodyKind::Tower {
        parts.push(body_part(&frame, shape, vec![base, centre]));
    } else {
        parts.push(body_part(&frame, shape, at(centre[1])));
        for (x, z) in corners.iter() {
            let edge = vec![[*x, base[1], *z], [*x, centre[1], *z]];
            parts.push(body_part(&frame, shape, edge));
        }
    }
    for (x, z, below) in mounts {
        let (low, high) = ([x, top, z], [x, base[1], z]);
        parts.push(spring(
            [low, high],
            [moved(&below, shape, low), moved(&frame, shape, high)],
        ));
    }
}

/// Curves of every frequency against azimuth at up to five elevations (the ends, the file's
/// elevation when on the grid, and between): `(elevation, [frequency][azimuth index])`.
#[must_use]
pub fn map_curves(
    points: &[crate::map::Point],
    azimuths: &[f64],
    elevations: &[f64],
    file_elevation: f64,
) -> MapCurves {
    let na = azimuths.len();
    let mut chosen: Vec<usize> = if elevations.len() <= 5 {
        (0..elevations.len()).collect()
    } else {
        (0..5).map(|k| k * (elevations.len() - 1) / 4).collect()
    };
    if let Some(i) = elevations
        .iter()
        .position(|&e| (e - file_elevation).abs() < 1e-9)
    {
        if !chosen.contains(&i) {
            chosen[2] = i;
            chosen.sort_unstable();
        }
    }
    let curves = chosen
        .into_iter()
        .map(|i| {
            let row = &points[i * na..(i + 1) * na];
            let n = row[0].omega.len();
            let series = (0..n)
                .map(|j| row.iter().map(|p| p.omega[j]).collect())
                .collect();
            (elevations[i], series)
        })
        .collect();
    MapCurves {
        azimuths: azimuths.to_vec(),
        curves,
    }
}

/// The comfort figure: the point's acceleration PSDs, unweighted and ISO 2631-1 weighted
/// (vertical with Wk; longitudinal and lateral with Wd), log–log against f, with the model's
/// natural frequencies (Hz) marked.
#[must_use]
pub fn comfort(
    report: &crate::ComfortReport,
    natural_hz: &[f64],
    title: String,
    subtitle: String,
) -> Svg {
    use roverdyn::comfort::{WD, WK};
    let r = &report.comfort.ride;
    let f = &r.frequency_hz;
    let weighted = |psd: &[f64], w: &roverdyn::comfort::Weighting| -> Vec<f64> {
        psd.iter()
            .zip(f)
            .map(|(s, f)| s * w.magnitude(*f).powi(2))
            .collect()
    };
    let axis = |title: &str, psd: &[f64], w: &roverdyn::comfort::Weighting| Axis {
        title: format!("{title} ({})", w.name),
        unit: "PSD [(m/s²)²/Hz]".into(),
        curves: vec![
            Curve {
                name: "unweighted".into(),
                values: psd.to_vec(),
            },
            Curve {
                name: "ISO 2631-1 weighted (Wk vertical, Wd horizontal)".into(),
                values: weighted(psd, w),
            },
        ],
    };
    let axes = vec![
        axis("vertical", &r.point[0], &WK),
        axis("longitudinal", &r.point[1], &WD),
        axis("lateral", &r.point[2], &WD),
    ];
    let n = natural_hz.len();
    let natural = natural_hz
        .iter()
        .enumerate()
        .map(|(j, f)| (format!("f0{}", n - j), *f))
        .collect();
    roverdyn_plot::frequency_response(&FrequencyResponse {
        title,
        subtitle,
        omegas: f,
        x_label: "f [Hz]".into(),
        axes,
        natural,
        natural_unit: "Hz".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use roverdyn::kinematics::Rotation;

    fn model(file: &str) -> Platform {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(file);
        Platform::from_toml_file(&path).expect("the model loads")
    }

    /// Any q: a point's drawn displacement is linear in it.
    fn some_shape(n: usize) -> Vec<f64> {
        (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0).collect()
    }

    /// Points bit for bit (the drawing's points are the model's numbers, not computed again).
    fn bits(points: &[[f64; 3]]) -> Vec<[u64; 3]> {
        points.iter().map(|p| p.map(f64::to_bits)).collect()
    }

    /// The (x, z) of the points of a part, sorted.
    fn corners(part: &Part) -> Vec<(f64, f64)> {
        let mut c: Vec<(f64, f64)> = part.rest.iter().map(|r| (r[0], r[2])).collect();
        c.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        c.dedup();
        c
    }

    #[test]
    fn every_body_on_mounts_is_drawn_with_its_own_mounts_moving_with_its_own_frame() {
        for file in ["examples/payloads.toml", "tests/data/payload_tree.toml"] {
            let platform = model(file);
            let layout = Layout::of(&platform);
            let shape = some_shape(layout.dof());
            let mut drawn = 0;
            for body in layout.bodies() {
                let mut parts = Vec::new();
                mounted_parts(&platform, &layout, body, &shape, &mut parts);
                let (frame, mounts, base, centre) = match body.kind {
                    BodyKind::Platform | BodyKind::Wheel(_) => {
                        assert!(parts.is_empty(), "{file}: {} is not on mounts", body.name);
                        continue;
                    }
                    BodyKind::Tower => {
                        let t = platform.tower().unwrap();
                        (
                            body.frame().unwrap(),
                            t.mounts(),
                            t.base(),
                            t.centre_of_mass(),
                        )
                    }
                    BodyKind::Payload(i) => {
                        let p = &platform.payloads()[i];
                        (
                            body.frame().unwrap(),
                            p.mounts(),
                            p.base(),
                            p.centre_of_mass(),
                        )
                    }
                };
                drawn += 1;
                let k = mounts.len();
                let mut expected: Vec<(f64, f64)> = mounts.iter().map(|m| (m.x(), m.z())).collect();
                expected.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
                // Mount plane (closed) through exactly this body's mounts, at its base's height.
                assert_eq!(parts[0].rest.len(), k + 1, "{file}: {}", body.name);
                assert_eq!(corners(&parts[0]), expected, "{file}: {}", body.name);
                assert!(
                    parts[0]
                        .rest
                        .iter()
                        .all(|r| r[1].to_bits() == base[1].to_bits())
                );
                let springs = if body.kind == BodyKind::Tower {
                    // The tower's mast, B to G.
                    assert_eq!(bits(&parts[1].rest), bits(&[base, centre]));
                    &parts[2..]
                } else {
                    // The box: its top at G's height, a vertical edge at every mount.
                    assert_eq!(corners(&parts[1]), expected);
                    assert!(
                        parts[1]
                            .rest
                            .iter()
                            .all(|r| r[1].to_bits() == centre[1].to_bits())
                    );
                    for (edge, m) in parts[2..2 + k].iter().zip(mounts) {
                        let ends = [[m.x(), base[1], m.z()], [m.x(), centre[1], m.z()]];
                        assert_eq!(bits(&edge.rest), bits(&ends));
                    }
                    &parts[2 + k..]
                };
                assert_eq!(springs.len(), k, "{file}: {}", body.name);
                // Every body point moves as a point of its body.
                for part in &parts[..parts.len() - k] {
                    assert_eq!(part.kind, PartKind::Body);
                    for (r, s) in part.rest.iter().zip(&part.shift) {
                        assert_eq!(bits(&[*s]), bits(&[frame.point_velocity(&shape, *r)]));
                    }
                }
                // Each mount: from the carrier's top, moving with the carrier, up to the body's
                // point in its mount plane, moving with the body; its ends' vertical motions
                // are the mount's end displacements.
                let carrier = &layout.bodies()[body.carrier.unwrap()];
                let below = carrier.frame().unwrap();
                let top = platform.centre_of_mass_of(&carrier.name).unwrap()[1];
                for (spring, m) in springs.iter().zip(mounts) {
                    assert_eq!(spring.kind, PartKind::Spring);
                    let (low, high) = ([m.x(), top, m.z()], [m.x(), base[1], m.z()]);
                    assert_eq!(bits(&spring.rest), bits(&[low, high]));
                    let moved = [
                        below.point_velocity(&shape, low),
                        frame.point_velocity(&shape, high),
                    ];
                    assert_eq!(bits(&spring.shift), bits(&moved));
                    let lift =
                        frame.vertical_displacement(&shape, m.x(), m.z(), Rotation::SmallAngle);
                    assert!((spring.shift[1][1] - lift).abs() < 1e-12);
                }
            }
            assert_eq!(drawn, 1 + platform.payloads().len(), "{file}");
        }
    }

    #[test]
    fn a_payload_on_a_payload_stands_on_its_carriers_box() {
        // tests/data/payload_tree.toml: the head on the mast on the tower.
        let platform = model("tests/data/payload_tree.toml");
        let layout = Layout::of(&platform);
        let head = layout.bodies().iter().find(|b| b.name == "head").unwrap();
        assert_eq!(layout.bodies()[head.carrier.unwrap()].name, "mast");
        let mut parts = Vec::new();
        let shape = some_shape(layout.dof());
        mounted_parts(&platform, &layout, head, &shape, &mut parts);
        let springs: Vec<&Part> = parts
            .iter()
            .filter(|p| p.kind == PartKind::Spring)
            .collect();
        assert_eq!(springs.len(), 3);
        for s in springs {
            // From the mast's top (its G at 0.85 m) to the head's mount plane (1.02 m).
            assert!((s.rest[0][1] - 0.85).abs() < 1e-12 && (s.rest[1][1] - 1.02).abs() < 1e-12);
        }
    }

    #[test]
    fn the_layout_names_every_payload() {
        let text = layout(&model("examples/payloads.toml"), "payloads".into()).finish();
        for name in ["battery", "camera"] {
            assert!(text.contains(&format!(">{name}</text>")), "{name}");
        }
        // The battery's mount polygon is drawn closed, in its own colour.
        assert!(text.contains("stroke=\"#8a4fb0\""), "{text}");
        let tower = layout(&model("examples/tower.toml"), "tower".into()).finish();
        assert!(!tower.contains("#8a4fb0"), "no payload, no outline");
    }
}
