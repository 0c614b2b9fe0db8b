//! The figures rendered to PNG and decoded again with the `png` crate: size, not blank, text at
//! the size the SVG states.

use roverdyn_plot::{
    Anchor, Axis, Color, Curve, Format, FrequencyResponse, MapCurves, ModalMap, ModeShapes,
    ModeView, Part, PartKind, Svg, TextStyle, TimeHistory, Trace, encode,
};

/// Width, height and RGBA pixels of a PNG.
fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a PNG header");
    let mut pixels = vec![0; reader.output_buffer_size().expect("a bounded image")];
    let info = reader.next_frame(&mut pixels).expect("a PNG frame");
    assert_eq!(info.color_type, png::ColorType::Rgba);
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

/// Fraction of pixels that differ from the top-left (background) pixel.
fn inked(pixels: &[u8]) -> f64 {
    let background = &pixels[..4];
    let count = pixels.chunks(4).filter(|p| *p != background).count();
    count as f64 / (pixels.len() / 4) as f64
}

fn png_of(svg: &Svg) -> (u32, u32, Vec<u8>) {
    let (w, h) = svg.size();
    let bytes = encode(svg, Format::Png).expect("renders");
    let decoded = decode(&bytes);
    assert_eq!(
        (decoded.0, decoded.1),
        (w.ceil() as u32, h.ceil() as u32),
        "one pixel per SVG unit"
    );
    decoded
}

#[test]
fn text_has_the_stated_size_in_png() {
    // DejaVu Sans's capital H is 0.729 em tall: 29.2 px at 40 px.
    let mut svg = Svg::new(120.0, 80.0);
    svg.rect(0.0, 0.0, 120.0, 80.0, Some(Color(255, 255, 255)), None);
    let style = TextStyle {
        size: 40.0,
        anchor: Anchor::Start,
        vertical: false,
        color: Color(0, 0, 0),
    };
    svg.text(10.0, 60.0, "H", &style);
    let (w, _, pixels) = png_of(&svg);
    let dark_rows: Vec<usize> = pixels
        .chunks(4 * w as usize)
        .enumerate()
        .filter(|(_, row)| row.chunks(4).any(|p| p[0] < 128))
        .map(|(y, _)| y)
        .collect();
    let height = dark_rows.last().unwrap() - dark_rows.first().unwrap() + 1;
    assert!(
        (28..=31).contains(&height),
        "cap height {height} px, expected 29 ± 2"
    );
    assert_eq!(*dark_rows.last().unwrap(), 59, "the baseline is y = 60");
}

#[test]
fn time_history_renders() {
    let t: Vec<f64> = (0..2001).map(|k| f64::from(k) * 1e-3).collect();
    let wave = |w: f64| t.iter().map(|x| (w * x).sin() * 1e-3).collect::<Vec<f64>>();
    let trace = |name: &str, values: Vec<f64>| Trace {
        title: name.into(),
        unit: format!("{name} [m]"),
        values,
    };
    let svg = roverdyn_plot::time_history(&TimeHistory {
        title: "case — harmonic".into(),
        subtitle: "from rest".into(),
        t: &t,
        road: Some(roverdyn_plot::RoadTraces {
            curves: vec![Curve {
                name: "1".into(),
                values: wave(30.0),
            }],
        }),
        rows: vec![(trace("y", wave(20.0)), trace("dy/dt", wave(25.0)))],
    });
    let text = svg.finish();
    assert!(text.contains("×1e-3"), "one power of ten factored out");
    let (_, _, pixels) = png_of(&svg);
    assert!(inked(&pixels) > 0.2, "not blank: {}", inked(&pixels));
}

#[test]
fn frequency_response_clips_out_of_range_data() {
    let omegas: Vec<f64> = (0..500)
        .map(|k| 10f64.powf(-1.0 + f64::from(k) / 125.0))
        .collect();
    // A curve with zeros (log of 0: a gap) and a notch twelve decades deep (beyond the eight
    // drawn: cut by the clip, not flattened along the frame).
    let values: Vec<f64> = omegas
        .iter()
        .enumerate()
        .map(|(k, w)| match k {
            100 => 0.0,
            300 => 1e-12,
            _ => 1.0 / (1.0 + (w / 30.0).powi(4)),
        })
        .collect();
    let svg = roverdyn_plot::frequency_response(&FrequencyResponse {
        title: "case".into(),
        subtitle: String::new(),
        omegas: &omegas,
        x_label: "ω [rad/s]".into(),
        axes: vec![Axis {
            title: "y".into(),
            unit: "|y/u| [m/m]".into(),
            curves: vec![Curve {
                name: "bounce".into(),
                values,
            }],
        }],
        natural: vec![("ω02".into(), 29.8), ("ω01".into(), 30.5)],
        natural_unit: "rad/s".into(),
    });
    let text = svg.finish();
    assert!(text.contains("clip-path"));
    assert!(!text.contains("NaN") && !text.contains("inf"));
    assert!(text.contains("ω01 = 30.500 rad/s"));
    let (_, _, pixels) = png_of(&svg);
    assert!(inked(&pixels) > 0.1);
}

#[test]
fn modal_map_and_mode_shapes_render() {
    let azimuths: Vec<f64> = (0..=36).map(|k| f64::from(k) * 10.0).collect();
    let series = |base: f64| {
        azimuths
            .iter()
            .map(|a| base + a.to_radians().cos())
            .collect::<Vec<f64>>()
    };
    let svg = roverdyn_plot::modal_map(&ModalMap {
        title: "map".into(),
        subtitle: String::new(),
        map: MapCurves {
            azimuths: azimuths.clone(),
            curves: vec![(0.0, vec![series(30.0), series(40.0)])],
        },
        file: (0.0, vec![31.0, 41.0]),
    });
    let (_, _, pixels) = png_of(&svg);
    assert!(inked(&pixels) > 0.2);
    assert!(
        !svg.finish().contains("at every angle"),
        "both frequencies move"
    );

    // A frequency that does not move is named with its value: the padded axis's ticks
    // (190 … 220) would not show 204.124.
    let svg = roverdyn_plot::modal_map(&ModalMap {
        title: "map".into(),
        subtitle: String::new(),
        map: MapCurves {
            azimuths: azimuths.clone(),
            curves: vec![(0.0, vec![series(30.0), vec![204.124; azimuths.len()]])],
        },
        file: (0.0, vec![31.0, 204.124]),
    });
    let text = svg.finish();
    assert!(
        text.contains("ω2 = 204.124000 rad/s at every angle"),
        "{text}"
    );
    assert!(!text.contains("ω1 = "));

    let plate = vec![[-0.5, 0.0, -0.3], [0.5, 0.0, -0.3], [0.5, 0.0, 0.3]];
    let svg = roverdyn_plot::mode_shapes(&ModeShapes {
        title: "modes".into(),
        subtitle: String::new(),
        modes: vec![ModeView {
            title: "mode 1".into(),
            lines: vec!["f = 1 Hz".into()],
            parts: vec![
                Part {
                    kind: PartKind::Body,
                    shift: plate.iter().map(|p| [0.0, 1.0 + p[0], 0.0]).collect(),
                    rest: plate,
                },
                Part {
                    kind: PartKind::Wheel,
                    rest: vec![[0.5, -0.2, 0.3]],
                    shift: vec![[0.0, 0.5, 0.0]],
                },
            ],
        }],
    });
    let (_, _, pixels) = png_of(&svg);
    assert!(inked(&pixels) > 0.05);
}

#[test]
fn svg_and_unknown_formats() {
    assert_eq!(Format::of("a/b.SVG".as_ref()).unwrap(), Format::Svg);
    assert_eq!(Format::of("b.png".as_ref()).unwrap(), Format::Png);
    let e = Format::of("b.pdf".as_ref()).unwrap_err().to_string();
    assert_eq!(e, "unknown plot format \"pdf\", use .svg or .png");
    let bytes = encode(&Svg::new(10.0, 10.0), Format::Svg).unwrap();
    assert!(String::from_utf8(bytes).unwrap().starts_with("<svg"));
    let e = encode(&Svg::new(0.0, 10.0), Format::Png)
        .unwrap_err()
        .to_string();
    assert!(e.contains("0 × 10 px"), "{e}");
}
