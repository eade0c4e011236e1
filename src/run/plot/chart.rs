//! A chart: lines, points and bars against axes with units, optionally a second y axis for
//! series of another size, a residual panel below, vertical marks, a note; the legend goes
//! in the corner where the data leaves the most room.

use super::{err, tick, Draw, CLOSED_FORM, COLORS, REFERENCE};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A simulated series: a solid line.
    Line,
    /// A closed form: a thin dashed line, dark unless given a colour, drawn over the
    /// simulated series so that it shows where they follow it.
    ClosedForm,
    /// A reference level (a threshold, not an equation's curve): a thin dotted grey line.
    Reference,
    /// Markers only.
    Points,
    /// Vertical intervals: the points taken in pairs (x, lo), (x, hi) (error bars).
    Interval,
}

#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// A palette index (default: the series' position).
    pub color: Option<usize>,
}

impl Series {
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            points,
            style: Style::Line,
            color: None,
        }
    }
    pub fn closed_form(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            style: Style::ClosedForm,
            ..Series::line(name, points)
        }
    }
    pub fn reference(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            style: Style::Reference,
            ..Series::line(name, points)
        }
    }
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            style: Style::Points,
            ..Series::line(name, points)
        }
    }
    /// Error bars: (x, lo, hi) each drawn from lo to hi.
    pub fn intervals(name: impl Into<String>, bars: &[(f64, f64, f64)]) -> Series {
        let points = bars
            .iter()
            .flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)])
            .collect();
        Series {
            style: Style::Interval,
            ..Series::line(name, points)
        }
    }
    pub fn color(mut self, c: usize) -> Series {
        self.color = Some(c);
        self
    }
}

/// Bars [x0, x1) of height y.
#[derive(Clone, Debug)]
pub struct Bars {
    pub name: String,
    pub bars: Vec<(f64, f64, f64)>,
}

/// Series drawn against their own axis (a second y axis on the right, or a panel below).
#[derive(Clone, Debug, Default)]
pub struct Axis {
    pub label: String,
    pub series: Vec<Series>,
}

#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub bars: Option<Bars>,
    /// Series of another size against a right-hand axis (linear axes only).
    pub secondary: Option<Axis>,
    /// Residuals in a panel below, against the same x.
    pub residual: Option<Axis>,
    /// Vertical lines at x, labelled.
    pub marks: Vec<(f64, String)>,
    /// A line under the title (the deviation a figure states).
    pub note: Option<String>,
    /// Text beside data points (x, y, text), in the colour of palette entry `.3`.
    pub texts: Vec<(f64, f64, String, usize)>,
    /// Fixed y range instead of the data's.
    pub y_range: Option<(f64, f64)>,
}

/// Height of a point's label, and the width of one of its characters (13 px sans-serif, on
/// the generous side), in pixels.
const LABEL_H: i32 = 14;
const LABEL_CHAR_W: i32 = 7;

/// The vertical offset of each label beside its point (pixel position, characters): above
/// the point, or as many lines lower as it takes to clear the labels placed before it (in
/// the order given), so that points close together keep legible labels.
fn label_offsets(at: &[((i32, i32), usize)]) -> Vec<i32> {
    let mut boxes: Vec<(i32, i32, i32, i32)> = Vec::with_capacity(at.len());
    let mut out = Vec::with_capacity(at.len());
    for &((px, py), chars) in at {
        let (x0, x1) = (px + 6, px + 6 + chars as i32 * LABEL_CHAR_W);
        let clear = |top: i32, boxes: &[(i32, i32, i32, i32)]| {
            boxes
                .iter()
                .all(|&(a, b, t, u)| x1 <= a || x0 >= b || top + LABEL_H <= t || top >= u)
        };
        let mut dy = -LABEL_H;
        while !clear(py + dy, &boxes) && dy < LABEL_H * at.len() as i32 {
            dy += LABEL_H;
        }
        boxes.push((x0, x1, py + dy, py + dy + LABEL_H));
        out.push(dy);
    }
    out
}

fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// The range of values, padded (multiplicatively on a log axis).
fn range(vals: impl Iterator<Item = f64>, log: bool, zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| usable(*v, log)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if zero && !log {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !lo.is_finite() {
        return if log { (0.1, 1.0) } else { (0.0, 1.0) };
    }
    if hi <= lo {
        return if log {
            (lo / 2.0, lo * 2.0)
        } else {
            (lo - 0.5 - lo.abs() * 0.1, hi + 0.5 + hi.abs() * 0.1)
        };
    }
    if log {
        (lo / 1.25, hi * 1.25)
    } else {
        let pad = (hi - lo) * 0.06;
        (lo - pad, hi + pad)
    }
}

impl Chart {
    fn x_range(&self) -> (f64, f64) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let bars = self
            .bars
            .iter()
            .flat_map(|b| b.bars.iter().flat_map(|b| [b.0, b.1]));
        let sec = self
            .secondary
            .iter()
            .flat_map(|a| a.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        range(pts.chain(bars).chain(sec), self.log_x, false)
    }

    fn y_range(&self) -> (f64, f64) {
        if let Some(r) = self.y_range {
            return r;
        }
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1));
        let bars = self.bars.iter().flat_map(|b| b.bars.iter().map(|b| b.2));
        range(pts.chain(bars), self.log_y, self.bars.is_some())
    }

    /// The corner where the fewest data points lie (in axis space).
    fn legend_corner(&self, xr: (f64, f64), yr: (f64, f64)) -> SeriesLabelPosition {
        let t = |v: f64, (a, b): (f64, f64), log: bool| {
            if log {
                (v.ln() - a.ln()) / (b.ln() - a.ln())
            } else {
                (v - a) / (b - a)
            }
        };
        let mut count = [0usize; 4];
        let all = self.series.iter().flat_map(|s| s.points.iter());
        let bars = self
            .bars
            .iter()
            .flat_map(|b| b.bars.iter().map(|b| ((b.0 + b.1) / 2.0, b.2)));
        for (x, y) in all.copied().chain(bars) {
            if !usable(x, self.log_x) || !usable(y, self.log_y) {
                continue;
            }
            let (u, v) = (t(x, xr, self.log_x), t(y, yr, self.log_y));
            let (left, right, top, bottom) = (u < 0.42, u > 0.58, v > 0.6, v < 0.4);
            count[0] += (left && top) as usize;
            count[1] += (right && top) as usize;
            count[2] += (left && bottom) as usize;
            count[3] += (right && bottom) as usize;
        }
        let best = (0..4).min_by_key(|&k| (count[k], k)).unwrap_or(1);
        [
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::LowerLeft,
            SeriesLabelPosition::LowerRight,
        ][best]
            .clone()
    }
}

fn color_of(s: &Series, i: usize) -> RGBColor {
    // A closed form or a reference level is dark or grey unless it is given a colour: a
    // chart with several (fig02's three profiles) tells them apart by colour.
    match (&s.style, s.color) {
        (Style::ClosedForm, None) => CLOSED_FORM,
        (Style::Reference, None) => REFERENCE,
        (_, c) => COLORS[c.unwrap_or(i) % COLORS.len()],
    }
}

/// Draws `series` into a chart context whose coordinates take f64 pairs.
macro_rules! draw_series {
    ($chart:expr, $series:expr, $logx:expr, $logy:expr, $first:expr) => {{
        // Closed forms last, over the series that follow them (a palette index stays the
        // series' position).
        let closed = |s: &Series| s.style == Style::ClosedForm;
        let ordered = ($series.iter().enumerate())
            .filter(|(_, s)| !closed(s))
            .chain($series.iter().enumerate().filter(|(_, s)| closed(s)));
        for (i, s) in ordered {
            let col = color_of(s, i + $first);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| usable(*x, $logx) && usable(*y, $logy))
                .collect();
            let name = s.name.clone();
            let anno = match s.style {
                Style::Line => $chart
                    .draw_series(LineSeries::new(pts, col.stroke_width(2)))
                    .map_err(err)?,
                Style::ClosedForm => $chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, col.stroke_width(1)))
                    .map_err(err)?,
                Style::Reference => $chart
                    .draw_series(DashedLineSeries::new(pts, 2, 4, col.stroke_width(1)))
                    .map_err(err)?,
                Style::Points => $chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, col.filled())))
                    .map_err(err)?,
                Style::Interval => $chart
                    .draw_series(
                        pts.chunks_exact(2)
                            .map(|c| PathElement::new(vec![c[0], c[1]], col.stroke_width(2))),
                    )
                    .map_err(err)?,
            };
            if !name.is_empty() {
                let style = s.style;
                anno.label(name)
                    .legend(move |(x, y)| -> DynElement<'static, _, _> {
                        let seg = vec![(x, y), (x + 18, y)];
                        match style {
                            Style::Points => Circle::new((x + 9, y), 4, col.filled()).into_dyn(),
                            Style::ClosedForm => {
                                DashedPathElement::new(seg, 5, 3, col.stroke_width(1)).into_dyn()
                            }
                            Style::Reference => {
                                DashedPathElement::new(seg, 2, 3, col.stroke_width(1)).into_dyn()
                            }
                            Style::Line => PathElement::new(seg, col.stroke_width(2)).into_dyn(),
                            Style::Interval => PathElement::new(
                                vec![(x + 9, y - 6), (x + 9, y + 6)],
                                col.stroke_width(2),
                            )
                            .into_dyn(),
                        }
                    });
            }
        }
    }};
}

impl Chart {
    fn draw_main<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (x0, x1) = self.x_range();
        let (y0, y1) = self.y_range();
        let corner = self.legend_corner((x0, x1), (y0, y1));
        let top = super::heading(area, &self.title, self.note.as_deref())?;
        let mut b = ChartBuilder::on(area);
        b.margin(12)
            .margin_top(top + 4)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .right_y_label_area_size(if self.secondary.is_some() { 70 } else { 0 });
        let (lx, ly) = (self.log_x, self.log_y);
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(self.x_label.as_str())
                    .y_desc(self.y_label.as_str())
                    .label_style(("sans-serif", 14))
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .light_line_style(if lx || ly {
                        TRANSPARENT.into()
                    } else {
                        ShapeStyle::from(RGBColor(235, 235, 235))
                    })
                    .draw()
                    .map_err(err)?;
                if let Some(bars) = &self.bars {
                    let floor = if ly { y0 } else { 0.0 };
                    let col = COLORS[1].mix(0.4);
                    chart
                        .draw_series(
                            bars.bars.iter().filter(|b| b.2 > floor).map(|&(a, z, h)| {
                                Rectangle::new([(a, floor), (z, h)], col.filled())
                            }),
                        )
                        .map_err(err)?
                        .label(bars.name.as_str())
                        .legend(move |(x, y)| {
                            Rectangle::new([(x, y - 5), (x + 18, y + 5)], col.filled())
                        });
                }
                draw_series!(chart, self.series, lx, ly, 0);
                for (x, label) in &self.marks {
                    let mark = vec![(*x, y0), (*x, y1)];
                    chart
                        .draw_series(DashedLineSeries::new(
                            mark,
                            4,
                            4,
                            CLOSED_FORM.mix(0.6).stroke_width(1),
                        ))
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            label.clone(),
                            (*x, y1 - 0.02 * (y1 - y0)),
                            ("sans-serif", 13).into_font().color(&CLOSED_FORM),
                        )))
                        .map_err(err)?;
                }
                let shown: Vec<_> = self
                    .texts
                    .iter()
                    .filter(|(x, y, ..)| usable(*x, lx) && usable(*y, ly))
                    .collect();
                let at: Vec<_> = shown
                    .iter()
                    .map(|(x, y, t, _)| (chart.backend_coord(&(*x, *y)), t.chars().count()))
                    .collect();
                for ((x, y, t, c), dy) in shown.iter().zip(label_offsets(&at)) {
                    let font = ("sans-serif", 13)
                        .into_font()
                        .color(&COLORS[*c % COLORS.len()]);
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((*x, *y)) + Text::new(t.clone(), (6, dy), font),
                        ))
                        .map_err(err)?;
                }
                chart
                    .configure_series_labels()
                    .position(corner.clone())
                    .label_font(("sans-serif", 14))
                    .background_style(WHITE.mix(0.9))
                    .border_style(RGBColor(160, 160, 160))
                    .draw()
                    .map_err(err)?;
            }};
        }
        match (lx, ly, &self.secondary) {
            (false, false, Some(sec)) => self.draw_dual(b, sec, (x0, x1), (y0, y1), corner)?,
            (false, false, None) => body!(b.build_cartesian_2d(x0..x1, y0..y1)),
            (true, false, _) => body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)),
            (false, true, _) => body!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())),
            (true, true, _) => {
                body!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()))
            }
        }
        Ok(())
    }

    /// Linear axes with a second y axis on the right for series of another size.
    fn draw_dual<DB: DrawingBackend>(
        &self,
        mut b: ChartBuilder<DB>,
        sec: &Axis,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        corner: SeriesLabelPosition,
    ) -> Result<(), String> {
        let (s0, s1) = range(
            sec.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
            false,
            true,
        );
        let mut chart = b
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?
            .set_secondary_coord(x0..x1, s0..s1);
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        chart
            .configure_secondary_axes()
            .y_desc(sec.label.as_str())
            .label_style(("sans-serif", 14))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(err)?;
        draw_series!(chart, self.series, false, false, 0);
        let first = self.series.len();
        for (i, s) in sec.series.iter().enumerate() {
            let col = color_of(s, i + first);
            let name = format!("{} (right axis)", s.name);
            chart
                .draw_secondary_series(LineSeries::new(s.points.clone(), col.stroke_width(2)))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(corner)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(err)?;
        Ok(())
    }

    fn draw_residual<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        res: &Axis,
    ) -> Result<(), String> {
        let (x0, x1) = self.x_range();
        let (y0, y1) = range(
            res.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
            false,
            true,
        );
        let mut b = ChartBuilder::on(area);
        b.margin(12)
            .margin_top(0)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .right_y_label_area_size(if self.secondary.is_some() { 70 } else { 0 });
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(self.x_label.as_str())
                    .y_desc(res.label.as_str())
                    .label_style(("sans-serif", 13))
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .y_labels(5)
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(err)?;
                draw_series!(chart, res.series, self.log_x, false, 0);
            }};
        }
        if self.log_x {
            body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1))
        } else {
            body!(b.build_cartesian_2d(x0..x1, y0..y1))
        }
        Ok(())
    }
}

impl Draw for Chart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        match &self.residual {
            None => self.draw_main(area),
            Some(res) => {
                let h = area.dim_in_pixel().1;
                let (top, bottom) = area.split_vertically((h as f64 * 0.7) as u32);
                self.draw_main(&top)?;
                self.draw_residual(&bottom, res)
            }
        }
    }
}

/// The largest and the root-mean-square absolute difference of `got` from `want` (paired
/// by index): the deviation every figure states.
pub fn deviation(got: &[f64], want: &[f64]) -> (f64, f64) {
    let n = got.len().min(want.len());
    if n == 0 {
        return (0.0, 0.0);
    }
    let d: Vec<f64> = (0..n).map(|i| (got[i] - want[i]).abs()).collect();
    let max = d.iter().cloned().fold(0.0, f64::max);
    let rms = (d.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    (max, rms)
}

#[cfg(test)]
mod tests {
    use super::{color_of, label_offsets, Series, CLOSED_FORM, COLORS, LABEL_H, REFERENCE};

    /// Closed forms and reference levels are dark and grey unless given a colour, which
    /// they then keep; other series take their place's colour unless given one.
    #[test]
    fn a_closed_form_takes_a_colour_only_when_given_one() {
        let pts = vec![(0.0, 0.0)];
        assert_eq!(
            color_of(&Series::closed_form("", pts.clone()), 3),
            CLOSED_FORM
        );
        assert_eq!(color_of(&Series::reference("", pts.clone()), 3), REFERENCE);
        let given = Series::closed_form("", pts.clone()).color(2);
        assert_eq!(color_of(&given, 3), COLORS[2]);
        assert_eq!(
            color_of(&Series::reference("", pts.clone()).color(1), 0),
            COLORS[1]
        );
        assert_eq!(color_of(&Series::line("", pts.clone()), 3), COLORS[3]);
        assert_eq!(color_of(&Series::line("", pts).color(5), 3), COLORS[5]);
    }

    /// Labels of points close together are moved apart until no two overlap; a label
    /// alone stays just above its point.
    #[test]
    fn labels_do_not_overlap() {
        let at = [
            ((100, 200), 8),
            ((104, 203), 8),
            ((102, 199), 5),
            ((400, 200), 8),
        ];
        let dy = label_offsets(&at);
        assert_eq!(dy[0], -LABEL_H);
        assert_eq!(dy[3], -LABEL_H, "far from the others");
        let boxes: Vec<_> = at
            .iter()
            .zip(&dy)
            .map(|(&((x, y), n), &d)| (x + 6, x + 6 + 7 * n as i32, y + d, y + d + LABEL_H))
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                let apart = a.1 <= b.0 || b.1 <= a.0 || a.3 <= b.2 || b.3 <= a.2;
                assert!(apart, "{a:?} and {b:?} overlap");
            }
        }
    }
}
