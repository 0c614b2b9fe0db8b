//! The commands' figures of models with payloads (feature `figures`): every payload drawn, no
//! text cut at the page's edge.
#![cfg(feature = "figures")]

use std::path::{Path, PathBuf};

use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn_scenario::figures;

fn path(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file)
}

fn mode_figure(file: &str) -> String {
    let platform = Platform::from_toml_file(path(file)).unwrap();
    let layout = Layout::of(&platform);
    let analysis = platform.modal().unwrap();
    figures::mode_shapes(
        &platform,
        &layout,
        &analysis.undamped,
        "modes".into(),
        String::new(),
    )
    .finish()
}

/// The value of `key="…"` in `tag`.
fn attribute(tag: &str, key: &str) -> f64 {
    let key = format!(" {key}=\"");
    let start = tag.find(&key).unwrap() + key.len();
    let end = start + tag[start..].find('"').unwrap();
    tag[start..end].parse().unwrap()
}

/// Every start-anchored text of the SVG: (x, font size, text).
fn texts(svg: &str) -> Vec<(f64, f64, String)> {
    svg.split("<text ")
        .skip(1)
        .filter(|t| t.contains("text-anchor=\"start\""))
        .map(|t| {
            let open = format!(" {}", &t[..t.find('>').unwrap()]);
            let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
            let text = body
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&amp;", "&");
            (attribute(&open, "x"), attribute(&open, "font-size"), text)
        })
        .collect()
}

#[test]
fn no_note_of_the_mode_figure_is_cut_at_the_page_edge() {
    for file in [
        "examples/payloads.toml",
        "tests/data/payload_tree.toml",
        "tests/data/tower_wheels.toml",
        "examples/tower.toml",
        "examples/paper.toml",
    ] {
        let svg = mode_figure(file);
        let width = attribute(&svg, "width");
        for (x, size, text) in texts(&svg) {
            let end = x + roverdyn_plot::text_width(&text, size);
            assert!(
                end <= width - 5.0,
                "{file}: {text:?} ends at {end}, page {width}"
            );
        }
        // Models whose notes fit keep the page they had.
        if file.ends_with("tower.toml") || file.ends_with("paper.toml") {
            assert!((width - 1130.0).abs() < 1e-9, "{file}: {width}");
        }
    }
}

#[test]
fn the_mode_figure_draws_every_payload_box_and_mount() {
    // Each payload adds, per view and mode, its mount plane, its box's top and an edge per mount
    // (two polylines each: at rest dashed, in the mode solid) and a spring per mount; the tower
    // model without them is drawn with the same platform and tower.
    let count = |svg: &str, mode: &str| svg.matches(mode).count();
    let with = mode_figure("examples/payloads.toml");
    let without = mode_figure("examples/tower.toml");
    let per_mode = |svg: &str| {
        let modes = count(svg, "side: x forward");
        (
            count(svg, "<polyline") / modes,
            count(svg, "stroke-dasharray") / modes,
        )
    };
    let (lines, dashed) = per_mode(&with);
    let (tower_lines, tower_dashed) = per_mode(&without);
    // battery: 4 mounts, camera: 3 → bodies 2 + 4 and 2 + 3, springs 4 and 3.
    let bodies = (2 + 4) + (2 + 3);
    let springs = 4 + 3;
    assert_eq!(dashed - tower_dashed, 2 * bodies, "rest outlines per mode");
    assert_eq!(
        lines - tower_lines,
        2 * (2 * bodies + springs),
        "lines per mode"
    );
}
