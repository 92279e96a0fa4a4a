//! The grasp map as PNG: the SVG rasterised by resvg at the requested size,
//! with the embedded DejaVu Sans as the only font (no system fonts are
//! looked up, so the picture is the same on every machine).

use resvg::tiny_skia::{Color, Pixmap, Transform};
use resvg::usvg;

use super::svg::FONT_FAMILY;
use super::MapError;

/// DejaVu Sans (Bitstream Vera licence: `assets/DejaVuSans-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// `svg` rasterised to `width` × `height` px on white, PNG-encoded.
pub fn rasterize(svg: &str, width: u32, height: u32) -> Result<Vec<u8>, MapError> {
    let mut options = usvg::Options {
        font_family: FONT_FAMILY.to_owned(),
        ..usvg::Options::default()
    };
    options.fontdb_mut().load_font_data(FONT.to_vec());
    let tree =
        usvg::Tree::from_str(svg, &options).map_err(|e| MapError::Render(format!("SVG: {e}")))?;
    let mut pixmap = Pixmap::new(width, height).ok_or(MapError::BadSize { width, height })?;
    pixmap.fill(Color::WHITE);
    let size = tree.size();
    let transform =
        Transform::from_scale(width as f32 / size.width(), height as f32 / size.height());
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| MapError::Render(format!("PNG: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_renders_with_the_embedded_font_alone() {
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="40"><text x="4" y="30" font-family="{FONT_FAMILY}" font-size="28" fill="black">Map 16</text></svg>"#
        );
        let png = rasterize(&svg, 120, 40).expect("rasterised");
        let pixmap = Pixmap::decode_png(&png).expect("decoded");
        let dark = pixmap.pixels().iter().filter(|p| p.red() < 100).count();
        // Glyphs cover a good part of the text's box; a missing font leaves
        // it white.
        assert!(
            dark > 200,
            "only {dark} dark pixels: the text was not drawn"
        );
    }
}
