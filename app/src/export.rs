//! PNG export of a plot: a screenshot of the viewport (`egui::Context::request_screenshot`,
//! i.e. `ViewportCommand::Screenshot`), cropped to the plot's rectangle and encoded with the
//! `png` crate (already in the dependency tree through eframe's `image`); saved as a file
//! natively, downloaded on the web.

use std::sync::{Arc, Mutex};

use egui::{ColorImage, Rect};

/// Encodes an RGBA image as PNG.
pub fn encode_png(img: &ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = img.size;
    let (w32, h32) = (
        u32::try_from(w).map_err(|e| e.to_string())?,
        u32::try_from(h).map_err(|e| e.to_string())?,
    );
    if w32 == 0 || h32 == 0 {
        return Err(format!("PNG export: empty image {w}x{h}"));
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w32, h32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(|e| format!("PNG export: {e}"))?;
        writer
            .write_image_data(img.as_raw())
            .map_err(|e| format!("PNG export: {e}"))?;
        writer.finish().map_err(|e| format!("PNG export: {e}"))?;
    }
    Ok(out)
}

type Slot = Arc<Mutex<Option<Arc<ColorImage>>>>;

/// One plot's PNG export in progress.
#[derive(Debug, Default)]
pub struct PngExport {
    slot: Slot,
    pending: Option<(Rect, f32, String)>,
}

/// Label of the export buttons.
pub const SAVE_PNG: &str = "Save PNG";

impl PngExport {
    /// Shows the "Save PNG" button; on click asks for a screenshot of the next frame, to be
    /// cropped to `rect` (points) and saved as `name`.
    pub fn button(&mut self, ui: &mut egui::Ui, rect: Rect, name: &str) {
        let busy = self.pending.is_some();
        if ui
            .add_enabled(!busy, egui::Button::new(SAVE_PNG))
            .on_hover_text("a screenshot of this plot as a PNG file")
            .clicked()
        {
            let slot = self.slot.clone();
            let ctx = ui.ctx().clone();
            self.pending = Some((rect, ctx.pixels_per_point(), name.to_owned()));
            ui.ctx().request_screenshot(move |img| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(img);
                }
                ctx.request_repaint();
            });
        }
    }

    /// Saves the screenshot once it arrived; returns the message to show (where it went, or
    /// the error).
    pub fn poll(&mut self) -> Option<String> {
        let img = self.slot.lock().ok()?.take()?;
        let (rect, ppp, name) = self.pending.take()?;
        let cropped = img.region(&rect, Some(ppp));
        Some(
            encode_png(&cropped)
                .and_then(|bytes| crate::platform::save_bytes(&name, &bytes, "image/png"))
                .map_or_else(|e| e, |w| format!("saved {w}")),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let img = ColorImage::new(
            [3, 2],
            vec![
                egui::Color32::RED,
                egui::Color32::GREEN,
                egui::Color32::BLUE,
                egui::Color32::WHITE,
                egui::Color32::BLACK,
                egui::Color32::from_rgba_unmultiplied(10, 20, 30, 255),
            ],
        );
        let bytes = encode_png(&img).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(&buf[..info.buffer_size()], img.as_raw());
        assert!(encode_png(&ColorImage::new([0, 0], vec![])).is_err());
    }
}
