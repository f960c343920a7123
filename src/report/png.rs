//! PNG versions of the SVG figures, rendered with resvg (pure Rust) and the system's fonts
//! (Debian's fonts-dejavu-core gives DejaVu Sans).
use std::sync::{Arc, OnceLock};
use thiserror::Error;

/// Why a figure could not be rendered to PNG.
#[derive(Debug, Error)]
pub enum PngError {
    /// The SVG could not be parsed.
    #[error("cannot read the SVG: {0}")]
    Svg(String),
    /// The image has no area or could not be encoded.
    #[error("cannot render the PNG: {0}")]
    Render(String),
    /// No font was found for the figure's text.
    #[error("no system font found (install fonts-dejavu-core)")]
    NoFont,
}

fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = resvg::usvg::fontdb::Database::new();
            db.load_system_fonts();
            db.set_sans_serif_family("DejaVu Sans");
            Arc::new(db)
        })
        .clone()
}

/// Renders an SVG figure to PNG bytes at its own pixel size, on a white background.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, PngError> {
    let fontdb = fonts();
    if fontdb.is_empty() {
        return Err(PngError::NoFont);
    }
    let options = resvg::usvg::Options {
        fontdb,
        ..resvg::usvg::Options::default()
    };
    let tree =
        resvg::usvg::Tree::from_str(svg, &options).map_err(|e| PngError::Svg(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| {
            PngError::Render(format!("empty image {}x{}", size.width(), size.height()))
        })?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PngError::Render(e.to_string()))
}
