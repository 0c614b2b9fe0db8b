//! The figures rendered to PNG and decoded again with the `png` crate: size, not blank, text at
//! the size the SVG states.

use roverdyn_plot::{
    Anchor, Axis, Color, Curve, Format, FrequencyResponse, MapCurves, Mark, ModalMap, ModeShapes,
    ModeView, Outline, Part, PartKind, Svg, TextStyle, TimeHistory, Trace, encode, text_width,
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
        times: None,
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
            times: None,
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

#[test]
fn text_width_is_the_rendered_width() {
    // The measured width ends where the rendered ink ends (within the last glyph's side
    // bearing and antialiasing); the 0.6 em estimate is 10 % too wide for such a line.
    for text in [
        "y_camera +1.4521,  theta_camera +8.7181,  phi_camera +5.8069",
        "wheel_1 +472.7881,  wheel_2 -570.1531,  wheel_3 -23.1457",
        "mode 1: ω = 28.2264 rad/s (paper ω012)",
    ] {
        let mut svg = Svg::new(600.0, 30.0);
        svg.rect(0.0, 0.0, 600.0, 30.0, Some(Color(255, 255, 255)), None);
        let style = TextStyle {
            size: 10.0,
            anchor: Anchor::Start,
            vertical: false,
            color: Color(0, 0, 0),
        };
        svg.text(10.0, 20.0, text, &style);
        let (w, _, pixels) = png_of(&svg);
        let right = pixels
            .chunks(4)
            .enumerate()
            .filter(|(_, p)| p[0] < 200)
            .map(|(k, _)| k % w as usize)
            .max()
            .unwrap() as f64;
        let measured = 10.0 + text_width(text, 10.0);
        assert!(
            (measured - right).abs() <= 2.0,
            "{text:?}: measured end {measured}, ink ends at {right}"
        );
        assert!(style.width(text) > text_width(text, 10.0));
    }
    // SVG collapses runs of spaces and drops leading ones: so does the measure.
    let bits = |t: &str| text_width(t, 10.0).to_bits();
    assert_eq!(bits("  a  b"), bits("a b"));
    assert_eq!(bits("   "), 0f64.to_bits());
}

/// The mode figure of one mode with these notes, as SVG text.
fn modes_with(lines: Vec<String>) -> Svg {
    let plate = vec![[-0.5, 0.0, -0.3], [0.5, 0.0, -0.3], [0.5, 0.0, 0.3]];
    roverdyn_plot::mode_shapes(&ModeShapes {
        title: "modes".into(),
        subtitle: String::new(),
        modes: vec![ModeView {
            title: "mode 1".into(),
            lines,
            parts: vec![Part {
                kind: PartKind::Body,
                shift: plate.iter().map(|p| [0.0, 1.0 + p[0], 0.0]).collect(),
                rest: plate,
            }],
        }],
    })
}

/// The notes (texts right of the views) of a mode figure: (x, text).
fn notes(svg: &str) -> Vec<(f64, String)> {
    svg.split("<text x=\"")
        .skip(1)
        .filter_map(|t| {
            let x: f64 = t[..t.find('"').unwrap()].parse().unwrap();
            let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
            (x > 800.0).then(|| (x, body.to_string()))
        })
        .collect()
}

#[test]
fn mode_notes_widen_then_wrap_and_are_never_cut() {
    let item = |k: usize| format!("theta_payload{k} +1234.5678");
    let fits = |svg: &Svg| {
        let (width, _) = svg.size();
        for (x, text) in notes(&svg.finish()) {
            let end = x + text_width(&text, 10.0);
            assert!(end <= width - 5.0, "{text:?} ends at {end} of {width}");
        }
    };
    // Notes that fit keep the page's width and are written as given.
    let short = modes_with(vec!["f = 1 Hz".into(), "y +1.0000,  theta -0.5000".into()]);
    let same = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(same(short.size().0, 1130.0), "{:?}", short.size());
    assert_eq!(notes(&short.finish()).len(), 2);
    // A line too long for the column widens it (to whole pixels), unwrapped.
    let line = (0..3).map(item).collect::<Vec<_>>().join(",  ");
    let wide = modes_with(vec![line.clone()]);
    assert!(wide.size().0 > 1130.0 && wide.size().0 <= 1310.0);
    assert!(
        same(wide.size().0, wide.size().0.round()),
        "{:?}",
        wide.size()
    );
    assert_eq!(notes(&wide.finish()), vec![(830.0, line)]);
    fits(&wide);
    // Far longer lines wrap after their commas in a column of at most 480 px; nothing is lost.
    let long = (0..12).map(item).collect::<Vec<_>>();
    let copies = 6;
    let lines = vec![long.join(",  "); copies];
    let wrapped = modes_with(lines);
    assert!(same(wrapped.size().0, 1310.0), "{:?}", wrapped.size());
    fits(&wrapped);
    let written = notes(&wrapped.finish());
    assert!(written.len() > 6, "{written:?}");
    let items: Vec<String> = written
        .iter()
        .flat_map(|(_, t)| {
            t.split(',')
                .map(|i| i.trim_matches([' ', '\u{a0}']).to_string())
        })
        .filter(|i| !i.is_empty())
        .collect();
    let all: Vec<String> = std::iter::repeat_n(long, copies).flatten().collect();
    assert_eq!(items, all);
    // The row grows to hold its notes: the page is taller than one usual row.
    let (_, height) = wrapped.size();
    let last = written.len() as f64;
    assert!(height > 60.0 + 220.0, "{height}");
    assert!(
        height >= 44.0 + 24.0 + 20.0 + 14.0 * (last - 1.0) + 16.0,
        "{height}"
    );
    let (_, _, pixels) = png_of(&wrapped);
    assert!(inked(&pixels) > 0.01);
    // A single item longer than the widest column is broken between its characters.
    let label = "s".repeat(200);
    let broken = modes_with(vec![format!("{label} +1.0000")]);
    assert!(same(broken.size().0, 1310.0), "{:?}", broken.size());
    fits(&broken);
    let joined: String = notes(&broken.finish())
        .into_iter()
        .map(|(_, t)| t.replace('\u{a0}', ""))
        .collect();
    assert_eq!(joined, format!("{label} +1.0000"));
}

/// Every text of a layout figure: (baseline x, y, text), and its estimated box.
fn labels(svg: &str) -> Vec<(String, [f64; 4])> {
    svg.split("<text x=\"")
        .skip(1)
        .filter(|t| t.contains("text-anchor=\"start\""))
        .map(|t| {
            let x: f64 = t[..t.find('"').unwrap()].parse().unwrap();
            let rest = &t[t.find("y=\"").unwrap() + 3..];
            let y: f64 = rest[..rest.find('"').unwrap()].parse().unwrap();
            let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
            let w = 6.0 * body.chars().count() as f64;
            (body.to_string(), [x, y - 8.0, x + w, y + 2.5])
        })
        .collect()
}

#[test]
fn layout_names_its_outlines_clear_of_every_other_label() {
    let mark = |label: &str, x: f64, z: f64, kind: u8| Mark {
        label: label.into(),
        x,
        z,
        kind,
    };
    let mut marks: Vec<Mark> = [(0.75, 0.5), (0.75, -0.3), (-0.75, 0.5), (-0.75, -0.3)]
        .iter()
        .enumerate()
        .map(|(i, (x, z))| mark(&format!("{}", i + 1), *x, *z, 0))
        .collect();
    marks.push(mark("S", 0.0, 0.0, 2));
    let square = |name: &str, x: f64, z: f64, half: f64| Outline {
        label: name.into(),
        points: vec![
            (x - half, z - half),
            (x + half, z - half),
            (x + half, z + half),
            (x - half, z + half),
        ],
        mounts: [(-half, -half), (half, -half), (half, half)]
            .iter()
            // Six mounts in one place: labels for at most four places around it.
            .chain(&[(-half, half); 6])
            .enumerate()
            .map(|(k, (dx, dz))| mark(&format!("{name}{}", k + 1), x + dx, z + dz, 1))
            .collect(),
    };
    let outlines = [
        square("battery", -0.45, 0.0, 0.12),
        square("camera", 0.1, 0.0, 0.04),
    ];
    let svg = roverdyn_plot::layout_top("layout", &marks, &outlines);
    let text = svg.finish();
    for name in ["battery", "camera", "battery1", "battery2"] {
        assert!(text.contains(&format!(">{name}</text>")), "{name}: {text}");
    }
    // The battery's name fits inside its outline; each outline is one closed line.
    assert_eq!(text.matches("stroke=\"#8a4fb0\"").count(), 1);
    let drawn = labels(&text);
    let crowded = drawn
        .iter()
        .filter(|(t, _)| (4..=9).any(|k| *t == format!("battery{k}")))
        .count();
    assert!((1..=4).contains(&crowded), "{crowded} labels at one place");
    for (i, (a, p)) in drawn.iter().enumerate() {
        for (b, q) in &drawn[i + 1..] {
            let overlap = p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3];
            assert!(!overlap, "{a:?} {p:?} overlaps {b:?} {q:?}");
        }
    }
    let (_, _, pixels) = png_of(&svg);
    assert!(inked(&pixels) > 0.02);
    // Without outlines nothing of them is drawn.
    let plain = roverdyn_plot::layout_top("layout", &marks, &[]).finish();
    assert!(!plain.contains("#8a4fb0") && !plain.contains("battery"));
}
