//! The run's figures: counts and temperatures over time, births per radius against eq. (2),
//! the temperature histogram, and traced vortices and particles against their closed forms.

use super::plot::domain::{circle, Cell};
use super::plot::{
    self, chart::Axis, Bars, CellFill, Chart, DomainView, Figure, Panel, Series as Line,
};
use super::radius_law;
use super::stats::StatsRow;
use super::traces::Traces;
use crate::num::Real;
use crate::obstacle::Shape;
use crate::scene::params::Params;
use crate::scene::Kind;
use crate::state::World;
use crate::step::Engine;
use crate::vortex::life::RandomP;
use std::path::Path;

/// Time series collected during the run (output only).
#[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Series {
    pub time: Vec<f64>,
    pub vortices: Vec<f64>,
    pub flame: Vec<f64>,
    pub smoke: Vec<f64>,
    pub tmin: Vec<f64>,
    pub tmean: Vec<f64>,
    pub tmax: Vec<f64>,
    pub birth_radii: Vec<f64>,
    pub particle_births: u64,
    pub fuel_unburnt: Vec<f64>,
    pub fuel_burning: Vec<f64>,
    pub fuel_extinguished: Vec<f64>,
    pub fuel_front: Vec<f64>,
    /// Cell temperature maps at a few steps.
    pub fuel_maps: Vec<(u64, FuelMap)>,
}

/// Fuel cells in world coordinates.
pub type FuelMap = Vec<Cell>;

pub fn fuel_map<N: Real>(w: &World<N>, p: &Params<N>) -> FuelMap {
    let mut m = Vec::new();
    for (r, f) in p.fuels.iter().enumerate() {
        let pose = f.pose_at(w.step);
        for i in 0..f.cells.len() {
            let (x, y) = f.centre_world(&pose, i);
            let st = &w.fuels[r];
            m.push(Cell {
                x: x.to_f64(),
                y: y.to_f64(),
                side: f.l.to_f64(),
                temp: st.temp[i].to_f64(),
                state: st.state(f, i),
            });
        }
    }
    m
}

impl Series {
    pub fn push(&mut self, r: &StatsRow) {
        self.time.push(r.time);
        self.vortices.push(r.vortices as f64);
        self.flame.push(r.flame as f64);
        self.smoke.push(r.smoke as f64);
        self.tmin.push(r.temp_min);
        self.tmean.push(r.temp_mean);
        self.tmax.push(r.temp_max);
        self.particle_births += r.report.particle_births as u64;
        self.fuel_unburnt.push(r.fuel.unburnt as f64);
        self.fuel_burning.push(r.fuel.burning as f64);
        self.fuel_extinguished.push(r.fuel.extinguished as f64);
        self.fuel_front.push(r.fuel.front);
    }
}

fn zip(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter().cloned().zip(b.iter().cloned()).collect()
}

/// What the figures of a run are drawn from.
pub struct RunData<'a, N: Real> {
    pub eng: &'a Engine<N>,
    pub series: &'a Series,
    pub edges: &'a [N],
    pub temps: &'a [f64],
    pub traces: &'a Traces,
}

/// Pixels of one chart.
const CHART: (u32, u32) = (900, 560);

/// Writes a one-panel figure as `dir/file` (PNG) and beside it as SVG.
fn save_chart(dir: &Path, file: &str, c: Chart) -> Result<(), String> {
    save(dir, file, &Figure::single(Panel::Chart(Box::new(c)), CHART))
}

/// Writes `fig` as `dir/file` (a .png name) and as the same name in .svg.
fn save(dir: &Path, file: &str, fig: &Figure) -> Result<(), String> {
    plot::save(&dir.join(file.trim_end_matches(".png")), fig).map(|_| ())
}

/// Draws every figure; returns the fitted size exponent if there were random births.
pub fn draw_all<N: Real>(dir: &Path, d: &RunData<N>) -> Result<Option<f64>, String> {
    let p = &d.eng.params;
    draw_over_time(dir, d.series)?;
    if !p.fuels.is_empty() {
        draw_fuel(dir, p, d.series)?;
    }
    let fitted = match (&p.random, d.series.birth_radii.is_empty()) {
        (Some(r), false) => {
            let (c, fit) = radius_births_chart(r, &d.series.birth_radii, d.edges);
            save_chart(dir, "radius_births.png", c)?;
            fit
        }
        _ => None,
    };
    if !d.temps.is_empty() {
        draw_temperature_hist(dir, d.temps, p.output.temp_bins as usize)?;
    }
    for (id, v) in &d.traces.vortices {
        let [speed, radius] = vortex_trace_charts(*id, p.dt.to_f64(), v, v);
        save_chart(dir, &format!("vortex_{id}_speed.png"), speed)?;
        save_chart(dir, &format!("vortex_{id}_radius.png"), radius)?;
    }
    let view = snapshot(d.eng);
    let size = view.fitting_size(760);
    save(
        dir,
        "snapshot.png",
        &Figure::single(Panel::Domain(Box::new(view)), size),
    )?;
    draw_particle_traces(dir, p.dt.to_f64(), p.p.c.alpha.to_f64(), d.traces)?;
    Ok(fitted)
}

/// counts.png (particles, and vortices on a second axis) and temperature.png.
fn draw_over_time(dir: &Path, s: &Series) -> Result<(), String> {
    save_chart(
        dir,
        "counts.png",
        Chart {
            title: "Particles and vortices alive".into(),
            x_label: "time (s)".into(),
            y_label: "particles".into(),
            series: vec![
                Line::line("flame", zip(&s.time, &s.flame)).color(0),
                Line::line("smoke", zip(&s.time, &s.smoke)).color(6),
            ],
            secondary: Some(Axis {
                label: "vortices".into(),
                series: vec![Line::line("vortices", zip(&s.time, &s.vortices)).color(1)],
            }),
            ..Chart::default()
        },
    )?;
    save_chart(
        dir,
        "temperature.png",
        Chart {
            title: "Particle temperature (eq. 8)".into(),
            x_label: "time (s)".into(),
            y_label: "T (dimensionless; sources emit T0)".into(),
            series: vec![
                Line::line("max", zip(&s.time, &s.tmax)).color(0),
                Line::line("mean", zip(&s.time, &s.tmean)).color(3),
                Line::line("min", zip(&s.time, &s.tmin)).color(1),
            ],
            ..Chart::default()
        },
    )
}

/// fuel_states.png, fuel_front.png and the cell temperature maps.
fn draw_fuel<N: Real>(dir: &Path, p: &Params<N>, s: &Series) -> Result<(), String> {
    save_chart(
        dir,
        "fuel_states.png",
        Chart {
            title: "Fuel cells by state".into(),
            x_label: "time (s)".into(),
            y_label: "cells".into(),
            series: vec![
                Line::line("unburnt", zip(&s.time, &s.fuel_unburnt)).color(6),
                Line::line("burning", zip(&s.time, &s.fuel_burning)).color(3),
                Line::line("extinguished", zip(&s.time, &s.fuel_extinguished)).color(4),
            ],
            ..Chart::default()
        },
    )?;
    save_chart(
        dir,
        "fuel_front.png",
        Chart {
            title: "Burning front: largest x of a cell that has caught fire".into(),
            x_label: "time (s)".into(),
            y_label: "x (scene units)".into(),
            series: vec![Line::line("front", zip(&s.time, &s.fuel_front))],
            ..Chart::default()
        },
    )?;
    for (step, map) in &s.fuel_maps {
        let max = map.iter().map(|c| c.temp).fold(1e-9, f64::max);
        let mut v = DomainView::new(
            format!("Fuel cell temperature, step {step}"),
            p.domain.width.to_f64(),
            p.domain.height.to_f64(),
        );
        v.cells = map.clone();
        v.fill = CellFill::Temp { max };
        v.note = Some(format!(
            "hottest cell T = {}; grey: burnt out",
            plot::tick(max)
        ));
        let size = v.fitting_size(860);
        save(
            dir,
            &format!("fuel_temp_{step:05}.png"),
            &Figure::single(Panel::Domain(Box::new(v)), size),
        )?;
    }
    Ok(())
}

/// Births per radius against eq. (2), and the fitted exponent.
pub fn radius_births_chart<N: Real>(
    r: &RandomP<N>,
    radii: &[f64],
    edges: &[N],
) -> (Chart, Option<f64>) {
    let (a, b) = (r.c.radius_min.to_f64(), r.c.radius_max.to_f64());
    let e: Vec<f64> = edges.iter().map(|e| e.to_f64()).collect();
    let n = radii.len() as f64;
    let counts = radius_law::bin_counts(radii, &e);
    let bars: Vec<(f64, f64, f64)> = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| (e[k], e[k + 1], c as f64 / (n * (e[k + 1] - e[k]))))
        .collect();
    let pe = r.c.size_exponent.to_f64();
    let law: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let x = a * (b / a).powf(i as f64 / 200.0);
            (x, radius_law::density(pe, a, b, x))
        })
        .collect();
    let fit = radius_law::fit_exponent(radii, a, b);
    let (chi, dof) = radius_law::chi_square(radii, pe, &e);
    let chart = Chart {
        title: "Birth radii against eq. (2), n(R) = N R^p".into(),
        x_label: "radius R (scene units)".into(),
        y_label: "probability density of R (1/scene unit)".into(),
        log_x: true,
        log_y: true,
        bars: Some(Bars {
            name: format!("{} births", radii.len()),
            bars,
        }),
        series: vec![Line::closed_form("eq. (2)", law)],
        note: Some(format!(
            "scene exponent p = {pe}; fitted p = {:.3}; chi-square {chi:.1} on {dof} dof",
            fit.unwrap_or(f64::NAN)
        )),
        ..Chart::default()
    };
    (chart, fit)
}

/// temperature_hist.png: the particles' temperatures at the last step.
fn draw_temperature_hist(dir: &Path, temps: &[f64], nb: usize) -> Result<(), String> {
    let lo = temps.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = temps.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let width = if hi > lo { (hi - lo) / nb as f64 } else { 1.0 };
    let mut counts = vec![0usize; nb];
    for &t in temps {
        let k = (((t - lo) / width) as usize).min(nb - 1);
        counts[k] += 1;
    }
    let bars = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| (lo + k as f64 * width, lo + (k + 1) as f64 * width, c as f64))
        .collect();
    save_chart(
        dir,
        "temperature_hist.png",
        Chart {
            title: "Particle temperatures at the last step".into(),
            x_label: "T (dimensionless)".into(),
            y_label: "particles".into(),
            bars: Some(Bars {
                name: format!("{} particles", temps.len()),
                bars,
            }),
            ..Chart::default()
        },
    )
}

/// Eqs. (3)-(4) from a traced vortex's birth constants: (v_R, R) at `step`.
pub fn vortex_closed_form(v: &super::traces::VortexTrace, step: u64) -> (f64, f64) {
    let k = (step - v.born_step) as f64;
    let n = v.growth_steps.max(1) as f64;
    if v.fixed {
        (v.v_max, v.r0)
    } else if k <= n {
        (v.v_max * k / n, v.r0)
    } else {
        let r = v.r0 + (k - n) * v.decay_step;
        (v.v_max * v.r0 / r, r)
    }
}

/// A traced vortex's v_R(t) and R(t) against eqs. (3)-(4) with the birth constants of
/// `law` (the trace's own, or the scene's exact ones), residuals below.
pub fn vortex_trace_charts(
    id: u64,
    dt: f64,
    v: &super::traces::VortexTrace,
    law: &super::traces::VortexTrace,
) -> [Chart; 2] {
    let t: Vec<f64> = v.points.iter().map(|q| q.0 as f64 * dt).collect();
    let closed: Vec<(f64, f64)> = v
        .points
        .iter()
        .map(|q| vortex_closed_form(law, q.0))
        .collect();
    let sim_v: Vec<f64> = v.points.iter().map(|q| q.1).collect();
    let sim_r: Vec<f64> = v.points.iter().map(|q| q.2).collect();
    let cf_v: Vec<f64> = closed.iter().map(|c| c.0).collect();
    let cf_r: Vec<f64> = closed.iter().map(|c| c.1).collect();
    let one = |title: String, ylab: &str, sim: &[f64], cf: &[f64], eq: &str| {
        let (max, rms) = plot::chart::deviation(sim, cf);
        let res: Vec<f64> = sim.iter().zip(cf).map(|(a, b)| a - b).collect();
        Chart {
            title,
            x_label: "time (s)".into(),
            y_label: ylab.into(),
            series: vec![
                Line::line("engine", zip(&t, sim)),
                Line::closed_form(eq, zip(&t, cf)),
            ],
            residual: Some(Axis {
                label: "engine - closed form".into(),
                series: vec![Line::line("", zip(&t, &res)).color(3)],
            }),
            note: Some(format!("deviation from {eq}: max {max:.2e}, RMS {rms:.2e}")),
            ..Chart::default()
        }
    };
    [
        one(
            format!("Vortex {id}: speed on its radius, v_R(t)"),
            "v_R (units/s)",
            &sim_v,
            &cf_v,
            "eqs. (3)-(4)",
        ),
        one(
            format!("Vortex {id}: radius R(t)"),
            "R (scene units)",
            &sim_r,
            &cf_r,
            "eq. (4)",
        ),
    ]
}

/// Obstacle outlines as closed polylines.
pub fn outlines<N: Real>(shapes: &[Shape<N>]) -> Vec<Vec<(f64, f64)>> {
    shapes
        .iter()
        .map(|o| match *o {
            Shape::Box { x0, y0, x1, y1 } => {
                let (a, b, c, d) = (x0.to_f64(), y0.to_f64(), x1.to_f64(), y1.to_f64());
                vec![(a, b), (c, b), (c, d), (a, d), (a, b)]
            }
            Shape::Circle { x, y, r, .. } => circle(x.to_f64(), y.to_f64(), r.to_f64(), 64),
        })
        .collect()
}

/// The state as a picture: particles, vortices as circles of radius R, obstacles, fuel.
pub fn snapshot<N: Real>(eng: &Engine<N>) -> DomainView {
    let p = &eng.params;
    let w = &eng.world;
    let mut v = DomainView::new(
        format!(
            "{}: step {} (vortices as circles of radius R)",
            p.name, w.step
        ),
        p.domain.width.to_f64(),
        p.domain.height.to_f64(),
    );
    v.particles = (0..w.particles.len())
        .map(|i| {
            (
                w.particles.x[i].to_f64(),
                w.particles.y[i].to_f64(),
                w.particles.kind[i] == Kind::Smoke,
            )
        })
        .collect();
    let vs = &w.vortices;
    v.vortices = (0..vs.len())
        .map(|i| {
            (
                vs.x[i].to_f64(),
                vs.y[i].to_f64(),
                vs.radius[i].to_f64(),
                vs.sign[i],
            )
        })
        .collect();
    v.outlines = outlines(&eng.obstacles_at(w.step));
    v.cells = fuel_map(w, p);
    v
}

/// particle_<id>.png: a traced particle's temperature against T0 α^n.
fn draw_particle_traces(dir: &Path, dt: f64, alpha: f64, traces: &Traces) -> Result<(), String> {
    for (id, tr) in &traces.particles {
        let sim: Vec<(f64, f64)> = tr.points.iter().map(|q| (q.0 as f64 * dt, q.1)).collect();
        // The first sighting is after the particle's first step: T0 = T / alpha^age there.
        let (a0, t_first) = tr.points.first().map(|q| (q.0, q.1)).unwrap_or((0, tr.t0));
        let t0 = if alpha > 0.0 {
            t_first / alpha.powi(a0 as i32)
        } else {
            tr.t0
        };
        let cf: Vec<(f64, f64)> = tr
            .points
            .iter()
            .map(|q| (q.0 as f64 * dt, t0 * alpha.powi(q.0 as i32)))
            .collect();
        save_chart(
            dir,
            &format!("particle_{id}.png"),
            Chart {
                title: format!("Particle {id} ({}): temperature", tr.kind.name()),
                x_label: "age (s)".into(),
                y_label: "T (dimensionless)".into(),
                series: vec![
                    Line::line("engine", sim),
                    Line::closed_form("isolated: T0 alpha^n", cf),
                ],
                ..Chart::default()
            },
        )?;
    }
    Ok(())
}
