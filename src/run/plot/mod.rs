//! Figures: charts, pictures of the domain and rendered frames, laid out in panels, drawn
//! once into a bitmap (PNG, with the committed DejaVu Sans font) and once as SVG, from the
//! same code (`Draw` is generic over the plotters backend).

pub mod chart;
pub mod domain;

pub use chart::{Bars, Chart, Series, Style};
pub use domain::{CellFill, DomainView};

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// The palette: distinct for up to eight series, dark grey for closed forms.
pub const COLORS: [RGBColor; 8] = [
    RGBColor(200, 40, 30),
    RGBColor(30, 90, 200),
    RGBColor(30, 150, 60),
    RGBColor(230, 140, 0),
    RGBColor(120, 50, 160),
    RGBColor(0, 150, 160),
    RGBColor(160, 100, 40),
    RGBColor(220, 60, 150),
];
pub const CLOSED_FORM: RGBColor = RGBColor(40, 40, 40);
/// Reference levels (thresholds): lighter than the closed forms, so the two never look alike.
pub const REFERENCE: RGBColor = RGBColor(130, 130, 130);

fn register_font() {
    REGISTER.call_once(|| {
        // The font is committed and valid; if registration failed, text would be missing
        // but the figure still drawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Something drawn into a rectangle of a figure.
pub trait Draw {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A rendered frame shown as a panel (copied pixel for pixel into the bitmap; embedded as
/// a PNG in the SVG).
#[derive(Clone, Debug)]
pub struct Image {
    pub caption: String,
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

/// A panel of a figure.
pub enum Panel {
    Chart(Box<Chart>),
    Domain(Box<DomainView>),
    Image(Image),
    /// Lines of text (a legend, the statement a figure checks).
    Text(Vec<String>),
}

/// A figure: panels in a grid of `cols` columns, and a title.
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub cols: usize,
    /// Pixels per panel (the figure is `cols` x rows of them, plus the title).
    pub panel_size: (u32, u32),
}

impl Figure {
    /// One panel, `size` pixels.
    pub fn single(panel: Panel, size: (u32, u32)) -> Figure {
        Figure {
            title: String::new(),
            panels: vec![panel],
            cols: 1,
            panel_size: size,
        }
    }

    fn title_height(&self) -> u32 {
        if self.title.is_empty() {
            0
        } else {
            34
        }
    }

    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.cols.max(1)) as u32;
        (
            self.panel_size.0 * self.cols as u32,
            self.panel_size.1 * rows + self.title_height(),
        )
    }

    /// The pixel rectangle (x, y, w, h) of panel `k`.
    fn rect(&self, k: usize) -> (i32, i32, u32, u32) {
        let (pw, ph) = self.panel_size;
        let (c, r) = ((k % self.cols) as u32, (k / self.cols) as u32);
        (
            (c * pw) as i32,
            (r * ph + self.title_height()) as i32,
            pw,
            ph,
        )
    }
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

impl Draw for Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        if !self.title.is_empty() {
            root.draw(&Text::new(
                self.title.clone(),
                (12, 8),
                ("sans-serif", 20).into_font().color(&BLACK),
            ))
            .map_err(err)?;
        }
        for (k, p) in self.panels.iter().enumerate() {
            let (x, y, w, h) = self.rect(k);
            let area = root.clone().shrink((x, y), (w, h));
            match p {
                Panel::Chart(c) => c.draw(&area)?,
                Panel::Domain(d) => d.draw(&area)?,
                Panel::Image(i) => {
                    // The pixels go in after the vector drawing; here only the caption.
                    area.draw(&Text::new(
                        i.caption.clone(),
                        (6, 4),
                        ("sans-serif", 15).into_font().color(&BLACK),
                    ))
                    .map_err(err)?;
                }
                Panel::Text(lines) => {
                    for (n, l) in lines.iter().enumerate() {
                        area.draw(&Text::new(
                            l.clone(),
                            (14, 14 + 22 * n as i32),
                            ("sans-serif", 15).into_font().color(&BLACK),
                        ))
                        .map_err(err)?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A panel's title (centred) and note (below it, left): returns the pixels they take.
pub fn heading<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    note: Option<&str>,
) -> Result<u32, String> {
    let w = area.dim_in_pixel().0 as i32;
    let mut h = 8;
    if !title.is_empty() {
        let style = ("sans-serif", 18).into_font().color(&BLACK).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        );
        area.draw(&Text::new(title.to_string(), (w / 2, 8), style))
            .map_err(err)?;
        h += 24;
    }
    if let Some(n) = note {
        let style = ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60));
        area.draw(&Text::new(n.to_string(), (16, h), style))
            .map_err(err)?;
        h += 22;
    }
    Ok(h as u32)
}

/// Where an image panel's pixels go: centred below its caption.
fn image_origin(fig: &Figure, k: usize, img: &Image) -> (u32, u32) {
    let (x, y, w, h) = fig.rect(k);
    let ox = x as u32 + w.saturating_sub(img.width) / 2;
    let oy = y as u32 + 24 + (h.saturating_sub(24)).saturating_sub(img.height) / 2;
    (ox, oy)
}

/// Writes `stem.png` and `stem.svg`; returns their paths.
pub fn save(stem: &Path, fig: &Figure) -> Result<Vec<PathBuf>, String> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let (w, h) = fig.size();
    std::fs::write(&png, png_bytes(fig)?).map_err(|e| format!("{}: {e}", png.display()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    let text = embed_images(text, fig)?;
    std::fs::write(&svg, text).map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(vec![png, svg])
}

/// The figure as PNG bytes.
pub fn png_bytes(fig: &Figure) -> Result<Vec<u8>, String> {
    register_font();
    let (w, h) = fig.size();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    for (k, p) in fig.panels.iter().enumerate() {
        if let Panel::Image(img) = p {
            let (ox, oy) = image_origin(fig, k, img);
            blit(&mut buf, w, h, img, ox, oy);
        }
    }
    encode_png(w, h, &buf)
}

fn blit(buf: &mut [u8], w: u32, h: u32, img: &Image, ox: u32, oy: u32) {
    for y in 0..img.height.min(h.saturating_sub(oy)) {
        for x in 0..img.width.min(w.saturating_sub(ox)) {
            let (s, d) = (
                ((y * img.width + x) * 3) as usize,
                (((oy + y) * w + ox + x) * 3) as usize,
            );
            buf[d..d + 3].copy_from_slice(&img.rgb[s..s + 3]);
        }
    }
}

/// Image panels into the SVG, as PNGs in data URIs.
fn embed_images(mut svg: String, fig: &Figure) -> Result<String, String> {
    let mut extra = String::new();
    for (k, p) in fig.panels.iter().enumerate() {
        if let Panel::Image(img) = p {
            let (ox, oy) = image_origin(fig, k, img);
            let data = base64(&encode_png(img.width, img.height, &img.rgb)?);
            extra.push_str(&format!(
                "<image x=\"{ox}\" y=\"{oy}\" width=\"{}\" height=\"{}\" href=\"data:image/png;base64,{data}\"/>\n",
                img.width, img.height
            ));
        }
    }
    if let Some(end) = svg.rfind("</svg>") {
        svg.insert_str(end, &extra);
    }
    Ok(svg)
}

/// Standard base64 (RFC 4648), for the data URIs.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The `Software` text of the PNGs kaen writes: how `kaen render` knows a file it may
/// overwrite.
const SOFTWARE: &str = "kaen";

/// Whether `path` is a PNG that kaen wrote (its `Software` chunk, which comes before the
/// image data, within the first 4 KiB).
pub fn is_kaen_png(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(4096).read_to_end(&mut head));
    let chunk = [b"tEXtSoftware\0".as_slice(), SOFTWARE.as_bytes()].concat();
    read.is_ok()
        && head.starts_with(b"\x89PNG\r\n\x1a\n")
        && head.windows(chunk.len()).any(|w| w == chunk.as_slice())
}

/// An RGB8 buffer as PNG bytes, with kaen's `Software` chunk.
pub fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        enc.add_text_chunk("Software".into(), SOFTWARE.into())
            .map_err(err)?;
        let mut wr = enc.write_header().map_err(err)?;
        wr.write_image_data(rgb).map_err(err)?;
    }
    Ok(out)
}

/// Writes an RGB8 buffer as a PNG file.
pub fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), String> {
    let bytes = encode_png(w, h, rgb)?;
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Axis numbers with at most four significant digits.
pub fn tick(v: f64) -> String {
    // Below this a tick is 0 but for the float noise of the axis' arithmetic.
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{:.*}", (3 - a.log10().floor() as i32).max(0) as usize, v);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_of_known_bytes() {
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
        assert_eq!(base64(b""), "");
    }
}
