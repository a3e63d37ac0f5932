//! The canvas: an RGB image drawn in memory with plotters' bitmap backend, composed from
//! panels and written atomically as PNG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) use crate::plot::draw_err;
use crate::plot::{PlotError, Result};

use super::text::ensure_fonts;

pub(crate) type Root<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// An RGB image drawn in memory.
pub(crate) struct Image {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) rgb: Vec<u8>,
}

impl Image {
    /// A white image.
    pub(crate) fn blank(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            rgb: vec![255u8; width as usize * height as usize * 3],
        }
    }

    /// Fraction of pixels that are not pure white.
    #[cfg(test)]
    pub(crate) fn ink_fraction(&self) -> f64 {
        let inked = self.rgb.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        inked as f64 / f64::from(self.width * self.height)
    }

    /// Write as PNG atomically: to a temporary `….png` beside `path`, then committed over it
    /// by [`crate::output::commit_temp`] (fsync, rename, fsync of the folder).
    pub(crate) fn save_png(&self, path: &Path) -> Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| PlotError::Io {
                path: parent.to_path_buf(),
                source: e,
            })?;
        }
        let tmp = crate::output::temp_path_with_ext(path, "png");
        let written = (|| {
            let mut backend = BitMapBackend::new(&tmp, (self.width, self.height));
            backend
                .blit_bitmap((0, 0), (self.width, self.height), &self.rgb)
                .map_err(|e| draw_err(path, e))?;
            backend.present().map_err(|e| draw_err(path, e))?;
            drop(backend);
            crate::output::commit_temp(&tmp, path).map_err(|e| PlotError::Io {
                path: path.to_path_buf(),
                source: e,
            })
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written
    }
}

/// Draw a `width × height` figure in memory with `draw`, on a white background.
pub(crate) fn render(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Root<'_>) -> Result<()>,
) -> Result<Image> {
    ensure_fonts();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
        draw(&root)?;
        root.present().map_err(|e| draw_err(path, e))?;
    }
    Ok(Image { width, height, rgb })
}

/// Draw more onto an existing image (titles over composed panels).
pub(crate) fn render_onto(
    path: &Path,
    image: &mut Image,
    draw: impl FnOnce(&Root<'_>) -> Result<()>,
) -> Result<()> {
    ensure_fonts();
    let root =
        BitMapBackend::with_buffer(&mut image.rgb, (image.width, image.height)).into_drawing_area();
    draw(&root)?;
    root.present().map_err(|e| draw_err(path, e))
}

/// Copy `src` into `dst` with its top-left corner at `(x0, y0)` (clipped to `dst`).
pub(crate) fn blit(dst: &mut Image, src: &Image, (x0, y0): (u32, u32)) {
    for row in 0..src.height {
        let y = y0 + row;
        if y >= dst.height || x0 >= dst.width {
            continue;
        }
        let w = src.width.min(dst.width - x0) as usize;
        let s = (row * src.width) as usize * 3;
        let d = (y * dst.width + x0) as usize * 3;
        dst.rgb[d..d + 3 * w].copy_from_slice(&src.rgb[s..s + 3 * w]);
    }
}
