//! Writing a [`Figure`] to its files: `DIR/STEM.png` and, when asked, `DIR/STEM.svg`.

use super::Figure;
use crate::plot::ensure_font;
use plotters::prelude::*;
use std::path::Path;

impl Figure {
    /// Draws the figure into `dir/STEM.png` (and `dir/STEM.svg` when `svg`) at `w` × `h`
    /// pixels; returns the PNG bytes.
    pub fn render(&self, dir: &Path, (w, h): (u32, u32), svg: bool) -> Result<Vec<u8>, String> {
        ensure_font();
        let stem = &self.stem;
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            self.draw(&root)
                .map_err(|e| format!("{}.png: {}", stem, e))?;
            root.present().map_err(|e| e.to_string())?;
        }
        let png = encode_png(&buf, w, h)?;
        ldem_vtk::replace::replace(&dir.join(format!("{}.png", stem)), &png)
            .map_err(|e| format!("{}.png: {}", stem, e))?;
        if svg {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| e.to_string())?;
                self.draw(&root)
                    .map_err(|e| format!("{}.svg: {}", stem, e))?;
                root.present().map_err(|e| format!("{}.svg: {}", stem, e))?;
            }
            ldem_vtk::replace::replace(&dir.join(format!("{}.svg", stem)), text.as_bytes())
                .map_err(|e| format!("{}.svg: {}", stem, e))?;
        }
        Ok(png)
    }
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}
