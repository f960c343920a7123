//! PNG versions of the figures: a real PNG of the figure's pixel size with drawn content.
use dmocc::report::png::{svg_to_png, PngError};

#[test]
fn an_svg_figure_renders_to_a_png_of_its_size() {
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="800" height="600">
        <polyline points="10,10 790,590" stroke="rgb(31,119,180)" stroke-width="3" fill="none"/>
        <text x="100" y="100" font-family="sans-serif" font-size="30">t [s]</text></svg>"#;
    let png = match svg_to_png(svg) {
        Ok(p) => p,
        Err(PngError::NoFont) => panic!("no system font: install fonts-dejavu-core"),
        Err(e) => panic!("{e}"),
    };
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((width, height), (800, 600));
    // A blank white image compresses to well under a kilobyte; the line and text do not.
    let blank = svg_to_png(r#"<svg xmlns="http://www.w3.org/2000/svg" width="800" height="600"/>"#)
        .unwrap();
    assert!(
        png.len() > blank.len() + 500,
        "{} vs blank {}",
        png.len(),
        blank.len()
    );
}

#[test]
fn malformed_svg_is_an_error_not_a_panic() {
    assert!(matches!(svg_to_png("<svg"), Err(PngError::Svg(_))));
}
