//! Rendering a figure to a PNG file: the bundled font, the in-memory bitmap,
//! the PNG encoding and the atomic write.

use std::path::Path;
use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::prelude::*;

use super::error::PlotError;
use super::figure::Area;

/// The bundled font (DejaVu Sans 2.37, unmodified; license beside it).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family name every text style here (and plotters' defaults) asks for.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters once per process.
pub fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Draws with `draw` on a white image of `(w, h)` pixels in memory, encodes
/// it and writes it to `path` through a temporary file in the same folder.
pub fn render_with(
    (w, h): (u32, u32),
    path: &Path,
    draw: impl FnOnce(&Area<'_>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        area.fill(&WHITE).map_err(drawing)?;
        draw(&area)?;
        area.present().map_err(drawing)?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut png,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(&pixels, w, h, image::ColorType::Rgb8)
    .map_err(PlotError::Encode)?;
    write_atomically(path, &png)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it to `path`.
/// On failure the temporary file is removed and `path` is left as it was.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        PlotError::Write(e)
    })
}

/// A plotters error as a [`PlotError`].
pub fn drawing<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Drawing(e.to_string())
}
