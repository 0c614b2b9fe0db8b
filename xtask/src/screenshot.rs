//! `cargo xtask report-screenshot`: renders `roverdyn report examples/tower.toml` in headless
//! Chromium (installed by `scripts/install-chromium.sh` when missing) and checks that the page
//! renders: a screenshot that is not blank, and no error on the browser's console.

use std::path::Path;
use std::process::{Command, ExitCode};

/// Fraction of pixels unlike the top-left one of a PNG file, and its size.
fn inked(path: &Path) -> Result<(u32, u32, f64), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| e.to_string())?;
    let mut pixels = vec![0; reader.output_buffer_size().ok_or("PNG too large")?];
    let info = reader.next_frame(&mut pixels).map_err(|e| e.to_string())?;
    let pixels = &pixels[..info.buffer_size()];
    let channels = info.color_type.samples();
    let background = &pixels[..channels];
    let unlike = pixels.chunks(channels).filter(|p| *p != background).count();
    Ok((
        info.width,
        info.height,
        unlike as f64 / (pixels.len() / channels) as f64,
    ))
}

pub fn run(root: &Path) -> ExitCode {
    match screenshot(root) {
        Ok(message) => {
            println!("{message}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("report-screenshot: {message}");
            ExitCode::FAILURE
        }
    }
}

fn screenshot(root: &Path) -> Result<String, String> {
    let status = Command::new("sh")
        .arg(root.join("scripts/install-chromium.sh"))
        .status()
        .map_err(|e| format!("cannot run scripts/install-chromium.sh: {e}"))?;
    if !status.success() {
        return Err("scripts/install-chromium.sh failed".into());
    }
    let dir = root.join("target/report");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let (html, png) = (dir.join("report.html"), dir.join("report.png"));
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(&cargo)
        .current_dir(root)
        .args([
            "run",
            "--release",
            "-q",
            "-p",
            "roverdyn-cli",
            "--",
            "report",
            "examples/tower.toml",
            "--output",
        ])
        .arg(&html)
        .status()
        .map_err(|e| e.to_string())?;
    if !built.success() {
        return Err("roverdyn report failed".into());
    }
    let output = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,9000",
        ])
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .map_err(|e| format!("cannot run chromium: {e}"))?;
    let log = String::from_utf8_lossy(&output.stderr);
    // The page's own console messages are logged as `CONSOLE(line)` or `Uncaught …`; the
    // browser's sandbox and D-Bus complaints are not the page's.
    let console: Vec<&str> = log
        .lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .collect();
    if !output.status.success() {
        return Err(format!("chromium failed: {log}"));
    }
    if !console.is_empty() {
        return Err(format!("console messages: {}", console.join(" | ")));
    }
    let (width, height, inked) = inked(&png)?;
    if inked < 0.05 {
        return Err(format!(
            "the screenshot is blank ({:.1} % inked)",
            100.0 * inked
        ));
    }
    Ok(format!(
        "report-screenshot: {} rendered to {} ({width} x {height} px, {:.1} % inked, no console message)",
        html.display(),
        png.display(),
        100.0 * inked
    ))
}
