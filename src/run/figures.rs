//! The run's figures: counts and temperatures over time, births per radius against eq. (2),
//! the temperature histogram, and traced vortices and particles against their closed forms.

use super::plots::draw_fuel_map;
use super::plots::{draw, draw_snapshot, Bars, Chart, Series as Line, Snapshot};
use super::radius_law;
use super::stats::StatsRow;
use super::traces::Traces;
use crate::fuel::CellState;
use crate::num::Real;
use crate::obstacle::Shape;
use crate::scene::params::Params;
use crate::scene::Kind;
use crate::state::World;
use crate::step::Engine;
use crate::vortex::life::RandomP;
use std::path::Path;

/// Time series collected during the run (output only).
#[derive(Default)]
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

/// Cells as (x, y, side, temperature, state) in world coordinates.
pub type FuelMap = Vec<(f64, f64, f64, f64, CellState)>;

pub fn fuel_map<N: Real>(w: &World<N>, p: &Params<N>) -> FuelMap {
    let mut m = Vec::new();
    for (r, f) in p.fuels.iter().enumerate() {
        let pose = f.pose_at(w.step);
        for i in 0..f.cells.len() {
            let (x, y) = f.centre_world(&pose, i);
            let st = &w.fuels[r];
            m.push((
                x.to_f64(),
                y.to_f64(),
                f.l.to_f64(),
                st.temp[i].to_f64(),
                st.state(f, i),
            ));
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

/// Draws every figure; returns the fitted size exponent if there were random births.
pub fn draw_all<N: Real>(dir: &Path, d: &RunData<N>) -> Result<Option<f64>, String> {
    let p = &d.eng.params;
    draw_over_time(dir, d.series)?;
    if !p.fuels.is_empty() {
        draw_fuel(dir, p, d.series)?;
    }
    let fitted = match (&p.random, d.series.birth_radii.is_empty()) {
        (Some(r), false) => draw_radius_births(dir, r, &d.series.birth_radii, d.edges)?,
        _ => None,
    };
    if !d.temps.is_empty() {
        draw_temperature_hist(dir, d.temps, p.output.temp_bins as usize)?;
    }
    draw_vortex_traces(dir, p.dt.to_f64(), d.traces)?;
    draw_final_snapshot(dir, d.eng)?;
    draw_particle_traces(dir, p.dt.to_f64(), p.p.c.alpha.to_f64(), d.traces)?;
    Ok(fitted)
}

fn line(name: &'static str, points: Vec<(f64, f64)>) -> Line<'static> {
    Line {
        name,
        points,
        closed_form: false,
    }
}

/// A plot over time of three series.
fn over_time(
    dir: &Path,
    s: &Series,
    file: &str,
    title: &str,
    y_label: &str,
    ys: [(&'static str, &[f64]); 3],
) -> Result<(), String> {
    draw(
        &dir.join(file),
        &Chart {
            title,
            x_label: "time",
            y_label,
            log_x: false,
            log_y: false,
            bars: None,
            series: ys.iter().map(|(n, y)| line(n, zip(&s.time, y))).collect(),
            note: None,
        },
    )
}

/// counts.png and temperature.png.
fn draw_over_time(dir: &Path, s: &Series) -> Result<(), String> {
    over_time(
        dir,
        s,
        "counts.png",
        "Vortices and particles",
        "count",
        [
            ("vortices", &s.vortices),
            ("flame", &s.flame),
            ("smoke", &s.smoke),
        ],
    )?;
    over_time(
        dir,
        s,
        "temperature.png",
        "Particle temperature (eq. 8)",
        "T",
        [("max", &s.tmax), ("mean", &s.tmean), ("min", &s.tmin)],
    )
}

/// fuel_states.png, fuel_front.png and the cell temperature maps.
fn draw_fuel<N: Real>(dir: &Path, p: &Params<N>, s: &Series) -> Result<(), String> {
    over_time(
        dir,
        s,
        "fuel_states.png",
        "Fuel cells by state",
        "cells",
        [
            ("unburnt", &s.fuel_unburnt),
            ("burning", &s.fuel_burning),
            ("extinguished", &s.fuel_extinguished),
        ],
    )?;
    draw(
        &dir.join("fuel_front.png"),
        &Chart {
            title: "Burning front: largest x of a cell that has caught fire",
            x_label: "time",
            y_label: "x",
            log_x: false,
            log_y: false,
            bars: None,
            series: vec![line("front", zip(&s.time, &s.fuel_front))],
            note: None,
        },
    )?;
    for (step, map) in &s.fuel_maps {
        draw_fuel_map(
            &dir.join(format!("fuel_temp_{step:05}.png")),
            &format!("Fuel cell temperature, step {step}"),
            p.domain.width.to_f64(),
            p.domain.height.to_f64(),
            map,
        )?;
    }
    Ok(())
}

/// radius_births.png: births per radius against eq. (2); returns the fitted exponent.
fn draw_radius_births<N: Real>(
    dir: &Path,
    r: &RandomP<N>,
    radii: &[f64],
    edges: &[N],
) -> Result<Option<f64>, String> {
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
    draw(
        &dir.join("radius_births.png"),
        &Chart {
            title: "Birth radii against eq. (2), n(R) = N R^p",
            x_label: "radius R",
            y_label: "density of births",
            log_x: true,
            log_y: true,
            bars: Some(Bars {
                name: format!("{} births", radii.len()),
                bars,
            }),
            series: vec![Line {
                name: "eq. (2)",
                points: law,
                closed_form: true,
            }],
            note: Some(format!(
                "scene exponent p = {pe}; fitted p = {:.3}; chi-square {chi:.1} on {dof} dof",
                fit.unwrap_or(f64::NAN)
            )),
        },
    )?;
    Ok(fit)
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
    draw(
        &dir.join("temperature_hist.png"),
        &Chart {
            title: "Particle temperatures at the last step",
            x_label: "T",
            y_label: "particles",
            log_x: false,
            log_y: false,
            bars: Some(Bars {
                name: format!("{} particles", temps.len()),
                bars,
            }),
            series: vec![],
            note: None,
        },
    )
}

/// vortex_<id>_speed.png and _radius.png against eqs. (3)-(4).
fn draw_vortex_traces(dir: &Path, dt: f64, traces: &Traces) -> Result<(), String> {
    for (id, v) in &traces.vortices {
        let t: Vec<f64> = v.points.iter().map(|q| q.0 as f64 * dt).collect();
        // Closed forms of eqs. (3)-(4) from the vortex's birth constants.
        let closed = |step: u64| -> (f64, f64) {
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
        };
        let cv: Vec<(f64, f64)> = v
            .points
            .iter()
            .map(|q| (q.0 as f64 * dt, closed(q.0).0))
            .collect();
        let cr: Vec<(f64, f64)> = v
            .points
            .iter()
            .map(|q| (q.0 as f64 * dt, closed(q.0).1))
            .collect();
        let vr: Vec<f64> = v.points.iter().map(|q| q.1).collect();
        let rr: Vec<f64> = v.points.iter().map(|q| q.2).collect();
        for (file, title, ylab, sim, cf, cname) in [
            (
                format!("vortex_{id}_speed.png"),
                format!("Vortex {id}: speed on the radius"),
                "v_R",
                zip(&t, &vr),
                cv,
                "eqs. (3)-(4)",
            ),
            (
                format!("vortex_{id}_radius.png"),
                format!("Vortex {id}: radius"),
                "R",
                zip(&t, &rr),
                cr,
                "eq. (4)",
            ),
        ] {
            draw(
                &dir.join(file),
                &Chart {
                    title: &title,
                    x_label: "time",
                    y_label: ylab,
                    log_x: false,
                    log_y: false,
                    bars: None,
                    series: vec![
                        line("simulated", sim),
                        Line {
                            name: cname,
                            points: cf,
                            closed_form: true,
                        },
                    ],
                    note: None,
                },
            )?;
        }
    }
    Ok(())
}

/// snapshot.png: particles, vortices as circles of their radius, obstacles, fuel cells.
fn draw_final_snapshot<N: Real>(dir: &Path, eng: &Engine<N>) -> Result<(), String> {
    let p = &eng.params;
    let w = &eng.world;
    let snap = Snapshot {
        width: p.domain.width.to_f64(),
        height: p.domain.height.to_f64(),
        particles: (0..w.particles.len())
            .map(|i| {
                (
                    w.particles.x[i].to_f64(),
                    w.particles.y[i].to_f64(),
                    w.particles.kind[i] == Kind::Smoke,
                )
            })
            .collect(),
        vortices: (0..w.vortices.len())
            .map(|i| {
                let v = &w.vortices;
                (
                    v.x[i].to_f64(),
                    v.y[i].to_f64(),
                    v.radius[i].to_f64(),
                    v.sign[i],
                )
            })
            .collect(),
        outlines: eng
            .obstacles_at(w.step)
            .iter()
            .map(|o| match *o {
                Shape::Box { x0, y0, x1, y1 } => {
                    let (a, b, c, d) = (x0.to_f64(), y0.to_f64(), x1.to_f64(), y1.to_f64());
                    vec![(a, b), (c, b), (c, d), (a, d), (a, b)]
                }
                Shape::Circle { x, y, r, .. } => {
                    let (x, y, r) = (x.to_f64(), y.to_f64(), r.to_f64());
                    (0..=64)
                        .map(|k| {
                            let a = k as f64 / 64.0 * std::f64::consts::TAU;
                            (x + r * a.cos(), y + r * a.sin())
                        })
                        .collect()
                }
            })
            .collect(),
        cells: fuel_map(w, p),
    };
    draw_snapshot(
        &dir.join("snapshot.png"),
        &format!(
            "{}: step {} (particles, vortices as circles of radius R)",
            p.name, w.step
        ),
        &snap,
    )?;

    Ok(())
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
        draw(
            &dir.join(format!("particle_{id}.png")),
            &Chart {
                title: &format!("Particle {id} ({}): temperature", tr.kind.name()),
                x_label: "age (time)",
                y_label: "T",
                log_x: false,
                log_y: false,
                bars: None,
                series: vec![
                    line("simulated", sim),
                    Line {
                        name: "isolated: T0 alpha^n",
                        points: cf,
                        closed_form: true,
                    },
                ],
                note: None,
            },
        )?;
    }
    Ok(())
}
