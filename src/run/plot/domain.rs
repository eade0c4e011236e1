//! A picture of the domain in its own coordinates (y up, equal scale on both axes):
//! fuel cells, obstacles, vortices as circles of their radius (the paper's figure 1),
//! particles, velocity arrows, paths, a graph of cells, labels; fuel temperatures get a
//! colour bar.

use super::{err, tick, Draw, CLOSED_FORM, COLORS};
use crate::fuel::CellState;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How fuel cells are coloured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellFill {
    /// Unburnt brown, burning orange, extinguished grey.
    State,
    /// Temperature, dark red to yellow up to `max`, with a colour bar; burnt out grey.
    Temp { max: f64 },
}

/// One fuel cell: centre, side, temperature, state.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    pub x: f64,
    pub y: f64,
    pub side: f64,
    pub temp: f64,
    pub state: CellState,
}

#[derive(Clone, Debug)]
pub struct DomainView {
    pub title: String,
    pub width: f64,
    pub height: f64,
    /// The part of the domain shown (x0, x1, y0, y1); the whole domain by default.
    pub window: Option<(f64, f64, f64, f64)>,
    pub cells: Vec<Cell>,
    pub fill: CellFill,
    /// Opacity of the cells (lower where something is drawn over them).
    pub cell_alpha: f64,
    /// Obstacle outlines (closed polylines).
    pub outlines: Vec<Vec<(f64, f64)>>,
    /// (x, y, radius, sign): drawn as circles, blue counter-clockwise, green clockwise.
    pub vortices: Vec<(f64, f64, f64, i8)>,
    /// (x, y, is_smoke).
    pub particles: Vec<(f64, f64, bool)>,
    /// Dot radius of particles in pixels.
    pub particle_px: u32,
    /// (x, y, vx, vy): arrows, drawn `arrow_scale` domain units per unit of speed.
    pub arrows: Vec<(f64, f64, f64, f64)>,
    pub arrow_scale: f64,
    /// Polylines drawn in palette colour `.1` (a trail, a path).
    pub paths: Vec<(Vec<(f64, f64)>, usize)>,
    /// Thin grey lines between pairs of points (where a particle is, where it would be).
    pub links: Vec<((f64, f64), (f64, f64))>,
    /// A graph of cells: node centres and edges between node indices.
    pub nodes: Vec<(f64, f64)>,
    /// The state of each node's cell, to colour it (black when empty).
    pub node_states: Vec<CellState>,
    /// Axes with ticks and labels (off for a diagram).
    pub axes: bool,
    pub edges: Vec<(usize, usize)>,
    /// Text at domain positions.
    pub labels: Vec<(f64, f64, String)>,
    /// A line under the title.
    pub note: Option<String>,
}

impl DomainView {
    pub fn new(title: impl Into<String>, width: f64, height: f64) -> DomainView {
        DomainView {
            title: title.into(),
            width,
            height,
            window: None,
            cells: Vec::new(),
            fill: CellFill::State,
            cell_alpha: 1.0,
            outlines: Vec::new(),
            vortices: Vec::new(),
            particles: Vec::new(),
            particle_px: 1,
            arrows: Vec::new(),
            arrow_scale: 1.0,
            paths: Vec::new(),
            links: Vec::new(),
            nodes: Vec::new(),
            node_states: Vec::new(),
            axes: true,
            edges: Vec::new(),
            labels: Vec::new(),
            note: None,
        }
    }

    fn window(&self) -> (f64, f64, f64, f64) {
        self.window.unwrap_or((0.0, self.width, 0.0, self.height))
    }

    /// The panel size in pixels that gives equal scales, `long` pixels on the longer side
    /// of the window (plus room for axes and title).
    pub fn fitting_size(&self, long: u32) -> (u32, u32) {
        let (x0, x1, y0, y1) = self.window();
        let (w, h) = (x1 - x0, y1 - y0);
        let bar = if matches!(self.fill, CellFill::Temp { .. }) {
            90
        } else {
            0
        };
        let (pw, ph) = if w >= h {
            (long, ((long as f64 * h / w) as u32).max(60))
        } else {
            (((long as f64 * w / h) as u32).max(60), long)
        };
        (
            pw + 60 + bar,
            ph + 40 + if self.note.is_some() { 54 } else { 36 },
        )
    }
}

/// A closed circle as a polyline.
pub fn circle(x: f64, y: f64, r: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            (x + r * a.cos(), y + r * a.sin())
        })
        .collect()
}

fn state_colour(s: CellState) -> RGBColor {
    match s {
        CellState::Unburnt => RGBColor(140, 95, 50),
        CellState::Burning => RGBColor(250, 150, 20),
        CellState::Extinguished => RGBColor(90, 90, 90),
    }
}

/// Temperature as a colour: dark red at 0 through orange to pale yellow at 1.
pub fn heat_colour(u: f64) -> RGBColor {
    let u = u.clamp(0.0, 1.0);
    RGBColor(
        (70.0 + 185.0 * u.sqrt()) as u8,
        (235.0 * u * u) as u8,
        (30.0 + 150.0 * u.powi(4)) as u8,
    )
}

fn cell_colour(c: &Cell, fill: CellFill) -> RGBColor {
    match fill {
        CellFill::State => state_colour(c.state),
        CellFill::Temp { .. } if c.state == CellState::Extinguished => RGBColor(150, 150, 150),
        CellFill::Temp { max } => heat_colour(c.temp / max.max(1e-300)),
    }
}

type Ctx<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

impl DomainView {
    fn draw_cells<DB: DrawingBackend>(&self, c: &mut Ctx<DB>) -> Result<(), String> {
        c.draw_series(self.cells.iter().map(|cell| {
            let h = cell.side / 2.0;
            Rectangle::new(
                [(cell.x - h, cell.y - h), (cell.x + h, cell.y + h)],
                cell_colour(cell, self.fill).mix(self.cell_alpha).filled(),
            )
        }))
        .map_err(err)?;
        // Outlines where a cell is drawn at least 12 pixels wide, so cells can be told apart.
        let px = c
            .backend_coord(&(self.cells.first().map_or(0.0, |q| q.side), 0.0))
            .0
            - c.backend_coord(&(0.0, 0.0)).0;
        if px >= 12 && self.cell_alpha >= 1.0 {
            c.draw_series(self.cells.iter().map(|cell| {
                let h = cell.side / 2.0;
                Rectangle::new(
                    [(cell.x - h, cell.y - h), (cell.x + h, cell.y + h)],
                    BLACK.mix(0.5),
                )
            }))
            .map_err(err)?;
        }
        Ok(())
    }

    fn draw_shapes<DB: DrawingBackend>(&self, c: &mut Ctx<DB>) -> Result<(), String> {
        for o in &self.outlines {
            c.draw_series(std::iter::once(Polygon::new(
                o.clone(),
                COLORS[5].mix(0.25).filled(),
            )))
            .map_err(err)?;
            c.draw_series(std::iter::once(PathElement::new(
                o.clone(),
                COLORS[5].stroke_width(2),
            )))
            .map_err(err)?;
        }
        for &(x, y, r, sign) in &self.vortices {
            let col = if sign > 0 { COLORS[1] } else { COLORS[2] };
            c.draw_series(std::iter::once(PathElement::new(
                circle(x, y, r, 48),
                col.mix(0.6),
            )))
            .map_err(err)?;
        }
        for (a, b) in &self.edges {
            let (p, q) = (self.nodes[*a], self.nodes[*b]);
            c.draw_series(std::iter::once(PathElement::new(
                vec![p, q],
                CLOSED_FORM.stroke_width(1),
            )))
            .map_err(err)?;
        }
        c.draw_series(self.nodes.iter().enumerate().map(|(i, &p)| {
            let fill = self
                .node_states
                .get(i)
                .map_or(CLOSED_FORM, |s| state_colour(*s));
            Circle::new(p, 4, fill.filled())
        }))
        .map_err(err)?;
        c.draw_series(self.nodes.iter().map(|&p| Circle::new(p, 4, CLOSED_FORM)))
            .map_err(err)?;
        c.draw_series(
            self.links
                .iter()
                .map(|&(a, b)| PathElement::new(vec![a, b], RGBColor(90, 90, 90).mix(0.5))),
        )
        .map_err(err)?;
        Ok(())
    }

    fn draw_points<DB: DrawingBackend>(&self, c: &mut Ctx<DB>) -> Result<(), String> {
        let r = self.particle_px;
        c.draw_series(self.particles.iter().map(|&(x, y, smoke)| {
            let col = if smoke {
                RGBColor(110, 110, 110)
            } else {
                COLORS[0]
            };
            Circle::new((x, y), r, col.filled())
        }))
        .map_err(err)?;
        // Paths over the particles: a trail must stay visible through the flames it left.
        for (path, col) in &self.paths {
            let col = COLORS[*col % COLORS.len()];
            c.draw_series(std::iter::once(PathElement::new(
                path.clone(),
                col.stroke_width(2),
            )))
            .map_err(err)?;
        }
        let s = self.arrow_scale;
        for &(x, y, vx, vy) in &self.arrows {
            let (ex, ey) = (x + vx * s, y + vy * s);
            // The head: two strokes a quarter of the shaft long, at +-25 degrees.
            let (dx, dy) = (x - ex, y - ey);
            let (ca, sa) = (0.906f64, 0.423f64);
            let h = |sa: f64| {
                (
                    ex + 0.3 * (dx * ca - dy * sa),
                    ey + 0.3 * (dx * sa + dy * ca),
                )
            };
            let pts = vec![(x, y), (ex, ey), h(sa), (ex, ey), h(-sa)];
            c.draw_series(std::iter::once(PathElement::new(pts, BLACK.mix(0.75))))
                .map_err(err)?;
        }
        for (x, y, t) in &self.labels {
            c.draw_series(std::iter::once(Text::new(
                t.clone(),
                (*x, *y),
                ("sans-serif", 13).into_font().color(&BLACK),
            )))
            .map_err(err)?;
        }
        Ok(())
    }

    /// The colour bar of a temperature fill, in the strip right of the plot.
    fn draw_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        max: f64,
    ) -> Result<(), String> {
        let (w, h) = area.dim_in_pixel();
        let (x0, top, bottom) = (w as i32 - 80, 50i32, h as i32 - 50);
        let n = (bottom - top).max(1);
        for k in 0..n {
            let u = 1.0 - k as f64 / n as f64;
            area.draw(&Rectangle::new(
                [(x0, top + k), (x0 + 16, top + k + 1)],
                heat_colour(u).filled(),
            ))
            .map_err(err)?;
        }
        let font = ("sans-serif", 12).into_font().color(&BLACK);
        for (u, y) in [(1.0, top), (0.5, (top + bottom) / 2), (0.0, bottom)] {
            area.draw(&Text::new(tick(u * max), (x0 + 20, y - 6), font.clone()))
                .map_err(err)?;
        }
        area.draw(&Text::new("cell T", (x0 - 4, top - 20), font))
            .map_err(err)?;
        Ok(())
    }
}

impl Draw for DomainView {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (x0, x1, y0, y1) = self.window();
        let bar = matches!(self.fill, CellFill::Temp { .. }) && !self.cells.is_empty();
        let top = super::heading(area, &self.title, self.note.as_deref())?;
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .margin_top(top)
            .margin_right(if bar { 98 } else { 8 })
            .x_label_area_size(if self.axes { 40 } else { 0 })
            .y_label_area_size(if self.axes { 58 } else { 0 })
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        if self.axes {
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x (scene units)")
                .y_desc("y (scene units)")
                .label_style(("sans-serif", 12))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()
                .map_err(err)?;
        }
        self.draw_cells(&mut chart)?;
        self.draw_shapes(&mut chart)?;
        self.draw_points(&mut chart)?;
        if let (true, CellFill::Temp { max }) = (bar, self.fill) {
            self.draw_bar(area, max)?;
        }
        Ok(())
    }
}
