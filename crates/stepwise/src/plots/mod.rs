//! Every picture the program draws, on one plotting set-up: the embedded
//! DejaVu Sans registered once as [`FONT`], SVG and PNG rendering of a
//! drawing function, atomic file writes, and one error type, [`PlotError`].
//!
//! - [`composition`]: a composed clip's footprint plan, root speed with the
//!   transition windows, and placement errors (`stepwise view --plots`).
//! - [`patterns`]: Figure 4 of the paper (stride distributions) and the jump
//!   patterns of Figures 5–6 (`stepwise patterns --plot`).
//! - [`transitions`]: Figure 8, one velocity transition graph per picture
//!   (`stepwise graphs --plot`).
//!
//! Text is drawn with DejaVu Sans embedded in the program (the `dejavu`
//! crate, MIT/Apache-2.0; the font itself is under the Bitstream Vera
//! licence with public-domain DejaVu changes, whose notice must go with a
//! distributed binary), so no system font is needed. The SVG names the
//! family `sans-serif` and is laid out with the same font's metrics.

pub mod composition;
pub mod patterns;
pub mod transitions;

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The family name the embedded font is registered under ([`font`]).
pub const FONT: &str = "sans-serif";

/// Why a picture could not be made or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what}: {message}")]
pub struct PlotError {
    /// The picture or file.
    pub what: String,
    pub message: String,
}

/// A [`PlotError`] about `what`.
pub(crate) fn error(what: &str, message: impl ToString) -> PlotError {
    PlotError {
        what: what.to_owned(),
        message: message.to_string(),
    }
}

/// Registers the embedded DejaVu Sans as [`FONT`] once.
pub fn font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(error(
            "font",
            "the embedded DejaVu Sans font cannot be read",
        ))
    }
}

/// What a drawing function returns on a backend.
pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The SVG text of the picture `draw` makes on a `size` canvas; errors name
/// `what`.
pub(crate) fn render_svg(
    what: &str,
    size: (u32, u32),
    draw: impl for<'a> FnOnce(&DrawingArea<SVGBackend<'a>, Shift>) -> DrawResult<SVGBackend<'a>>,
) -> Result<String, PlotError> {
    font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        draw(&root).map_err(|e| error(what, e))?;
    }
    Ok(text)
}

/// The PNG bytes of the picture `draw` makes on a `size` canvas (RGB);
/// errors name `what`.
pub(crate) fn render_png(
    what: &str,
    size: (u32, u32),
    draw: impl for<'a> FnOnce(&DrawingArea<BitMapBackend<'a>, Shift>) -> DrawResult<BitMapBackend<'a>>,
) -> Result<Vec<u8>, PlotError> {
    font()?;
    let (w, h) = size;
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root).map_err(|e| error(what, e))?;
    }
    let image = image::RgbImage::from_raw(w, h, rgb)
        .ok_or_else(|| error(what, "the picture buffer has the wrong size"))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| error(what, e))?;
    Ok(bytes.into_inner())
}

/// Creates `dir` if needed and writes each `(file name, bytes)` into it
/// atomically, in order. Returns the paths written.
pub(crate) fn write_files(
    dir: &Path,
    files: impl IntoIterator<Item = (String, Vec<u8>)>,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| error(&dir.display().to_string(), e))?;
    let mut out = Vec::new();
    for (name, bytes) in files {
        let path = dir.join(name);
        mocap_io::atomic::write_atomic(&path, &bytes)
            .map_err(|e| error(&path.display().to_string(), e))?;
        out.push(path);
    }
    Ok(out)
}
