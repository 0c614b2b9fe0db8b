//! The commands' figures (feature `figures`): results turned into roverdyn-plot's plain data —
//! the coordinates' names and units, the road input, the mode-shape drawing's geometry by the
//! kinematics' body frames — and written as SVG or PNG by the file's extension.

use std::path::Path;

use roverdyn::kinematics::{Attachment, BodyFrame, ElementKind, Layout};
use roverdyn::modal::UndampedMode;
use roverdyn::prelude::*;
use roverdyn::response::Response;
use roverdyn_plot::{
    Axis, Curve, Format, FrequencyResponse, ModalMap, ModeShapes, ModeView, Part, PartKind,
    RoadTraces, TimeHistory, Trace,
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
    let n = response.len();
    let rows = shown(layout)
        .into_iter()
        .map(|i| {
            let c = &layout.coordinates()[i];
            let (name, s) = symbol(&c.name);
            let add = offset.and_then(|q| q.get(i)).copied().unwrap_or(0.0);
            let values = (0..n).map(|k| response.q(k)[i] + add).collect();
            let rates = (0..n).map(|k| response.q_dot(k)[i]).collect();
            (
                Trace {
                    title: name.clone(),
                    unit: format!("{s} [{}]", c.quantity.unit()),
                    values,
                },
                Trace {
                    title: format!("d{s}/dt"),
                    unit: format!("{s}' [{}]", c.quantity.rate_unit()),
                    values: rates,
                },
            )
        })
        .collect();
    // One curve per distinct input, named by every suspension that shares it.
    let mut curves: Vec<Curve> = Vec::new();
    for i in 0..response.inputs() {
        let values: Vec<f64> = (0..n).map(|k| response.u(k)[i]).collect();
        let label = platform.suspension_label(i);
        match curves.iter_mut().find(|c| c.values == values) {
            Some(same) => same.name = format!("{}, {label}", same.name),
            None => curves.push(Curve {
                name: label,
                values,
            }),
        }
    }
    let moving = curves.iter().any(|c| c.values.iter().any(|u| *u != 0.0));
    let road = moving.then_some(RoadTraces { curves });
    roverdyn_plot::time_history(&TimeHistory {
        title,
        subtitle,
        t: &response.t,
        road,
        rows,
    })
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

/// Small displacement of the body point `r` in the mode `shape` (the small-angle point
/// velocity of docs/conventions.md is linear in its rates, so the same map takes q to the
/// displacement).
fn moved(frame: &BodyFrame, shape: &[f64], r: [f64; 3]) -> [f64; 3] {
    frame.point_velocity(shape, r)
}

/// The mode-shape drawing: the platform's plate, each suspension (with its wheel and tire),
/// the tower's mount plane and mast and its mounts, at rest and in every undamped mode.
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
            if let (Some(tower), Some(frame)) = (platform.tower(), layout.tower_frame()) {
                tower_parts(tower, layout, &frame, &platform_frame, shape, &mut parts);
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

/// The tower: its mount plane (through the mounts at the base's height), the mast from the
/// base to the centre of mass, and each mount between the platform and the tower.
fn tower_parts(
    tower: &roverdyn::model::Tower,
    layout: &Layout,
    frame: &BodyFrame,
    platform_frame: &BodyFrame,
    shape: &[f64],
    parts: &mut Vec<Part>,
) {
    let base = tower.base();
    let mounts: Vec<(f64, f64)> = layout
        .elements()
        .iter()
        .filter(|e| e.kind == ElementKind::Mount)
        .filter_map(|e| match e.upper {
            Attachment::Body { x, z, .. } => Some((x, z)),
            _ => None,
        })
        .collect();
    let mut outline: Vec<[f64; 3]> = mounts.iter().map(|(x, z)| [*x, base[1], *z]).collect();
    // Around the mounts' centroid, so that the outline is a simple polygon.
    let (cx, cz) = mounts
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, z)| (a + x, b + z));
    let count = mounts.len().max(1) as f64;
    let (cx, cz) = (cx / count, cz / count);
    outline.sort_by(|a, b| {
        (a[2] - cz)
            .atan2(a[0] - cx)
            .total_cmp(&(b[2] - cz).atan2(b[0] - cx))
    });
    if let Some(first) = outline.first().copied() {
        outline.push(first);
    }
    parts.push(Part {
        kind: PartKind::Body,
        shift: outline.iter().map(|r| moved(frame, shape, *r)).collect(),
        rest: outline,
    });
    let mast = vec![base, tower.centre_of_mass()];
    parts.push(Part {
        kind: PartKind::Body,
        shift: mast.iter().map(|r| moved(frame, shape, *r)).collect(),
        rest: mast,
    });
    for (x, z) in mounts {
        let (low, high) = ([x, 0.0, z], [x, base[1], z]);
        parts.push(spring(
            [low, high],
            [moved(platform_frame, shape, low), moved(frame, shape, high)],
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
