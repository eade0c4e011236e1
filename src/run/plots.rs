//! Plots with plotters: a bitmap drawn in memory with the committed DejaVu Sans font, encoded
//! to PNG with the `png` crate (no system font libraries needed).

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

const W: u32 = 900;
const H: u32 = 540;
pub const COLORS: [RGBColor; 6] = [
    RGBColor(200, 40, 30),
    RGBColor(30, 90, 200),
    RGBColor(30, 150, 60),
    RGBColor(230, 140, 0),
    RGBColor(120, 50, 160),
    RGBColor(40, 40, 40),
];

fn register_font() {
    REGISTER.call_once(|| {
        // The font is committed and valid; if registration failed, text would be missing
        // but the plot still drawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A line series: name, points, and whether it is a closed form (drawn dashed-looking thin).
pub struct Series<'a> {
    pub name: &'a str,
    pub points: Vec<(f64, f64)>,
    pub closed_form: bool,
}

/// Bars [x0, x1) of height y.
pub struct Bars {
    pub name: String,
    pub bars: Vec<(f64, f64, f64)>,
}

pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
    pub bars: Option<Bars>,
    pub series: Vec<Series<'a>>,
    pub note: Option<String>,
}

fn bounds(c: &Chart) -> (f64, f64, f64, f64) {
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for s in &c.series {
        for &(x, y) in &s.points {
            xs.push(x);
            ys.push(y);
        }
    }
    if let Some(b) = &c.bars {
        for &(x0, x1, y) in &b.bars {
            xs.push(x0);
            xs.push(x1);
            ys.push(y);
            if !c.log_y {
                ys.push(0.0);
            }
        }
    }
    let ok = |v: &f64, log: bool| v.is_finite() && (!log || *v > 0.0);
    let xs: Vec<f64> = xs.into_iter().filter(|v| ok(v, c.log_x)).collect();
    let ys: Vec<f64> = ys.into_iter().filter(|v| ok(v, c.log_y)).collect();
    let mm = |v: &[f64], log: bool| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return if log { (0.1, 1.0) } else { (0.0, 1.0) };
        }
        if hi <= lo {
            return if log {
                (lo / 2.0, lo * 2.0)
            } else {
                (lo - 0.5, hi + 0.5)
            };
        }
        if log {
            (lo / 1.1, hi * 1.1)
        } else {
            let pad = (hi - lo) * 0.05;
            (lo - pad, hi + pad)
        }
    };
    let (x0, x1) = mm(&xs, c.log_x);
    let (y0, y1) = mm(&ys, c.log_y);
    (x0, x1, y0, y1)
}

/// Axis numbers with at most four significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    let s = format!("{:.*}", (3 - a.log10().floor() as i32).max(0) as usize, v);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Draws the chart and writes it as PNG.
pub fn draw(path: &Path, c: &Chart) -> Result<(), String> {
    register_font();
    let mut buf = vec![255u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (x0, x1, y0, y1) = bounds(c);
        let mut b = ChartBuilder::on(&root);
        b.caption(c.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(64);
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(|e| e.to_string())?;
                chart
                    .configure_mesh()
                    .x_desc(c.x_label)
                    .y_desc(c.y_label)
                    .label_style(("sans-serif", 14))
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .draw()
                    .map_err(|e| e.to_string())?;
                if let Some(bars) = &c.bars {
                    let floor = if c.log_y { y0 } else { 0.0 };
                    chart
                        .draw_series(bars.bars.iter().filter(|b| b.2 > floor).map(|&(a, z, h)| {
                            Rectangle::new([(a, floor), (z, h)], COLORS[1].mix(0.45).filled())
                        }))
                        .map_err(|e| e.to_string())?
                        .label(bars.name.as_str())
                        .legend(|(x, y)| {
                            Rectangle::new(
                                [(x, y - 5), (x + 18, y + 5)],
                                COLORS[1].mix(0.45).filled(),
                            )
                        });
                }
                for (i, s) in c.series.iter().enumerate() {
                    let col = if s.closed_form {
                        COLORS[5]
                    } else {
                        COLORS[i % 5]
                    };
                    let width = if s.closed_form { 1 } else { 2 };
                    let pts: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .cloned()
                        .filter(|(x, y)| {
                            x.is_finite()
                                && y.is_finite()
                                && (!c.log_x || *x > 0.0)
                                && (!c.log_y || *y > 0.0)
                        })
                        .collect();
                    chart
                        .draw_series(LineSeries::new(pts, col.stroke_width(width)))
                        .map_err(|e| e.to_string())?
                        .label(s.name)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2))
                        });
                }
                chart
                    .configure_series_labels()
                    .label_font(("sans-serif", 14))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }};
        }
        match (c.log_x, c.log_y) {
            (false, false) => body!(b.build_cartesian_2d(x0..x1, y0..y1)),
            (true, false) => body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)),
            (false, true) => body!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())),
            (true, true) => body!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())),
        }
        if let Some(note) = &c.note {
            root.draw(&Text::new(
                note.clone(),
                (90, (H - 70) as i32),
                ("sans-serif", 16).into_font().color(&BLACK),
            ))
            .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    write_png(path, W, H, &buf)
}

/// Encodes an RGB8 buffer.
/// The `Software` text of the PNGs kaen writes: how `kaen render` knows a file it may
/// overwrite.
const SOFTWARE: &str = "kaen";

/// Whether `path` is a PNG that [`write_png`] wrote (its `Software` chunk, which comes before
/// the image data, within the first 4 KiB).
pub fn is_kaen_png(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(4096).read_to_end(&mut head));
    let chunk = [b"tEXtSoftware\0".as_slice(), SOFTWARE.as_bytes()].concat();
    read.is_ok()
        && head.starts_with(b"\x89PNG\r\n\x1a\n")
        && head.windows(chunk.len()).any(|w| w == chunk.as_slice())
}

pub fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    enc.add_text_chunk("Software".into(), SOFTWARE.into())
        .map_err(|e| e.to_string())?;
    let mut wr = enc.write_header().map_err(|e| e.to_string())?;
    wr.write_image_data(rgb).map_err(|e| e.to_string())?;
    Ok(())
}

/// A scatter of the final state: particles as dots (by kind), vortices as circles of their
/// radius (as the paper's figure 1), obstacles outlined. Domain coordinates, y up.
pub struct Snapshot {
    pub width: f64,
    pub height: f64,
    /// (x, y, is_smoke)
    pub particles: Vec<(f64, f64, bool)>,
    /// (x, y, radius, sign)
    pub vortices: Vec<(f64, f64, f64, i8)>,
    /// Polylines of obstacle outlines.
    pub outlines: Vec<Vec<(f64, f64)>>,
    /// Fuel cells: (x, y, side, temperature, state).
    pub cells: Vec<(f64, f64, f64, f64, crate::fuel::CellState)>,
}

pub fn draw_snapshot(path: &Path, title: &str, s: &Snapshot) -> Result<(), String> {
    let side = 640u32;
    let (w, h) = if s.width >= s.height {
        (
            side,
            ((side as f64 * s.height / s.width) as u32).max(200) + 60,
        )
    } else {
        (
            ((side as f64 * s.width / s.height) as u32).max(200) + 60,
            side,
        )
    };
    domain_plot(path, title, (w, h), (s.width, s.height), |chart, _| {
        chart
            .draw_series(s.cells.iter().map(|&(x, y, side, _, st)| {
                let col = match st {
                    crate::fuel::CellState::Unburnt => RGBColor(140, 95, 50),
                    crate::fuel::CellState::Burning => RGBColor(250, 150, 20),
                    crate::fuel::CellState::Extinguished => RGBColor(70, 70, 70),
                };
                let hs = side / 2.0;
                Rectangle::new([(x - hs, y - hs), (x + hs, y + hs)], col.filled())
            }))
            .map_err(|e| e.to_string())?;
        for o in &s.outlines {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    o.clone(),
                    COLORS[5].stroke_width(2),
                )))
                .map_err(|e| e.to_string())?;
        }
        for &(x, y, r, sign) in &s.vortices {
            let col = if sign > 0 { COLORS[1] } else { COLORS[2] };
            let pts: Vec<(f64, f64)> = (0..=48)
                .map(|k| {
                    let a = k as f64 / 48.0 * std::f64::consts::TAU;
                    (x + r * a.cos(), y + r * a.sin())
                })
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(pts, col.mix(0.5))))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(s.particles.iter().map(|&(x, y, smoke)| {
                let col = if smoke {
                    RGBColor(110, 110, 110)
                } else {
                    COLORS[0]
                };
                Circle::new((x, y), 1, col.filled())
            }))
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// A map of fuel cells coloured by temperature (dark red to yellow, up to the hottest cell);
/// burnt-out cells grey.
pub fn draw_fuel_map(
    path: &Path,
    title: &str,
    width: f64,
    height: f64,
    cells: &[(f64, f64, f64, f64, crate::fuel::CellState)],
) -> Result<(), String> {
    let (w, h) = (900u32, ((900.0 * height / width) as u32).clamp(240, 900));
    domain_plot(path, title, (w, h), (width, height), |chart, root| {
        let tmax = cells.iter().map(|c| c.3).fold(1e-9, f64::max);
        chart
            .draw_series(cells.iter().map(|&(x, y, side, t, st)| {
                let u = (t / tmax).clamp(0.0, 1.0);
                let col = if st == crate::fuel::CellState::Extinguished {
                    RGBColor(150, 150, 150)
                } else {
                    RGBColor(
                        (80.0 + 175.0 * u) as u8,
                        (220.0 * u * u) as u8,
                        (30.0 * (1.0 - u)) as u8,
                    )
                };
                let hs = side / 2.0;
                Rectangle::new([(x - hs, y - hs), (x + hs, y + hs)], col.filled())
            }))
            .map_err(|e| e.to_string())?;
        root.draw(&Text::new(
            format!("max T = {tmax:.3}"),
            (60, 40),
            ("sans-serif", 14).into_font().color(&BLACK),
        ))
        .map_err(|e| e.to_string())?;
        Ok(())
    })
}

type DomainChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A picture in domain coordinates (y up), `size` pixels: axes without a mesh, then `body`.
fn domain_plot(
    path: &Path,
    title: &str,
    size: (u32, u32),
    domain: (f64, f64),
    body: impl FnOnce(
        &mut DomainChart,
        &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    ) -> Result<(), String>,
) -> Result<(), String> {
    register_font();
    let (w, h) = size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(36)
            .build_cartesian_2d(0.0..domain.0, 0.0..domain.1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        body(&mut chart, &root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    write_png(path, w, h, &buf)
}

/// Settings as labelled points: time per step (ms, x) against an error (y, log scale).
pub fn draw_pareto(path: &Path, title: &str, points: &[(String, f64, f64)]) -> Result<(), String> {
    register_font();
    let mut buf = vec![255u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let xs: Vec<f64> = points.iter().map(|p| p.1).filter(|v| *v > 0.0).collect();
        let ys: Vec<f64> = points.iter().map(|p| p.2.max(1e-12)).collect();
        let (x0, x1) = (
            xs.iter().cloned().fold(f64::INFINITY, f64::min),
            xs.iter().cloned().fold(0.0, f64::max),
        );
        let (y0, y1) = (
            ys.iter().cloned().fold(f64::INFINITY, f64::min),
            ys.iter().cloned().fold(0.0, f64::max),
        );
        let (x0, x1) = if x0.is_finite() && x1 > x0 {
            (x0 / 1.3, x1 * 1.3)
        } else {
            (0.1, 10.0)
        };
        let (y0, y1) = if y0.is_finite() && y1 > y0 {
            (y0 / 3.0, y1 * 3.0)
        } else {
            (1e-9, 1.0)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(72)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time per step (ms)")
            .y_desc("RMS position error")
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (label, x, y)) in points.iter().enumerate() {
            let col = COLORS[i % COLORS.len()];
            let p = (x.max(x0), y.max(y0));
            chart
                .draw_series(std::iter::once(Circle::new(p, 5, col.filled())))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    p,
                    ("sans-serif", 14).into_font().color(&col),
                )))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    write_png(path, W, H, &buf)
}
