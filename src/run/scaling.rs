//! `kaen scaling LADDER`: time per step against the number of particles (at a fixed
//! density: the domain grows with them) and of vortices, per pass; `scaling.csv` and the
//! log-log plot `scaling.png`. The state is laid out directly (uniform random particles,
//! fixed random vortices) so every size is measured at once, with the scene's constants.

use super::plot::{self, Chart, Figure, Panel, Series};
use super::RunError;
use crate::num::Real;
use crate::rng::Stream;
use crate::scene::params::Params;
use crate::scene::{self, Kind};
use crate::state::{NewVortex, Phase};
use crate::step::{Engine, Pass, Plan};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Ladder {
    scene: String,
    steps: u64,
    /// Particles per unit area.
    density: f64,
    particles: Vec<u64>,
    vortices: Vec<u64>,
    /// The vortex count while particles vary, and the particle count while vortices vary.
    base_vortices: u64,
    base_particles: u64,
}

/// One measurement: seconds per step, in total and per pass.
pub struct Point {
    pub particles: u64,
    pub vortices: u64,
    pub total: f64,
    pub passes: Vec<(Pass, f64)>,
}

fn measure<N: Real>(mut p: Params<N>, n: u64, v: u64, density: f64, steps: u64) -> Point {
    // A square domain of n / density (output-side sizing, converted once).
    let side = ((n as f64 / density).sqrt()).max(1.0);
    let side_n =
        N::from_decimal(crate::num::Decimal::parse(&format!("{side:.3}")).expect("decimal"))
            .unwrap_or(N::MAX);
    p.domain.width = side_n;
    p.domain.height = side_n;
    p.random = None;
    p.scripted.clear();
    p.obstacles.clear();
    p.obstacle_paths.clear();
    p.fuels.clear();
    for s in &mut p.sources {
        s.rate = 0;
    }
    p.p.c.flame_death_temp = None;
    p.p.c.flame_lifetime_steps = None;
    p.p.c.smoke_temp = None;
    let mut plan = Plan::of(&p);
    // Keep the per-particle passes although nothing is emitted.
    plan = Plan {
        passes: Plan::everything(&p)
            .passes
            .into_iter()
            .filter(|(q, _)| {
                !matches!(
                    q,
                    Pass::Emission
                        | Pass::FuelEmission
                        | Pass::VortexBirths
                        | Pass::ScriptedVortices
                        | Pass::Collisions
                        | Pass::FuelHeat
                        | Pass::Smoke
                        | Pass::MovingBodies
                )
            })
            .collect(),
        ..plan
    };
    plan.heat = !p.p.c.beta.is_zero();
    plan.force = !p.p.c.s.is_zero();
    let mut e = Engine::with_plan(p, plan);
    let mut rng = Stream::new(e.params.seed, 77);
    let (w, h) = (e.params.domain.width, e.params.domain.height);
    for id in 0..n {
        let (x, y) = (rng.range(N::ZERO, w), rng.range(N::ZERO, h));
        e.world.particles.push(id, Kind::Flame, x, y, N::ONE);
    }
    for id in 0..v {
        let radius = rng.range(N::ratio(1, 20), N::ratio(1, 2));
        e.world.vortices.push(
            id,
            NewVortex {
                x: rng.range(N::ZERO, w),
                y: rng.range(N::ZERO, h),
                radius,
                v_r: N::ratio(1, 2),
                v_max: N::ratio(1, 2),
                sign: rng.sign(),
                phase: Phase::Fixed,
                growth_steps: 1,
                decay_step: N::ZERO,
                death_speed: N::ZERO,
            },
        );
    }
    let t = Instant::now();
    for _ in 0..steps {
        e.step();
    }
    let total = t.elapsed().as_secs_f64() / steps as f64;
    Point {
        particles: n,
        vortices: v,
        total,
        passes: e
            .plan
            .passes
            .iter()
            .map(|(q, _)| (*q, e.pass_time[q.index()].as_secs_f64() / steps as f64))
            .collect(),
    }
}

/// Runs the scaling study of a ladder file (`steps` overrides its `steps`); returns the
/// points and the folder written.
pub fn scaling_study(
    path: &str,
    out: Option<PathBuf>,
    steps: Option<u64>,
    force: bool,
) -> Result<(Vec<Point>, PathBuf), RunError> {
    let (mut l, src): (Ladder, String) = super::study::read_ladder(path)?;
    l.steps = steps.unwrap_or(l.steps);
    let fail = |key: &str, msg: &str| super::study::bad_key(path, &src, key, msg.into());
    if !(l.density > 0.0 && l.density.is_finite()) {
        return Err(fail("density", "must be a positive number"));
    }
    if l.steps == 0 || l.steps > 10_000 {
        return Err(fail("steps", "must lie in [1, 10000]"));
    }
    if l.particles
        .iter()
        .chain(&l.vortices)
        .chain([&l.base_particles, &l.base_vortices])
        .any(|&n| n > 2_000_000)
    {
        return Err(fail("particles", "counts must be at most 2000000"));
    }
    let scene_path = Path::new(path)
        .parent()
        .unwrap_or(Path::new("."))
        .join(&l.scene);
    let sc = scene::load_file(&scene_path.to_string_lossy()).map_err(RunError::Scene)?;
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-scaling", sc.name)));
    let guard = super::outdir::Guard {
        force,
        inputs: vec![PathBuf::from(path), scene_path.clone()],
    };
    super::outdir::check(&out, &guard)?;
    let mut points = Vec::new();
    crate::with_numeric!(sc.numeric, N => {
        let p = Params::<N>::from_scene(&sc).map_err(RunError::Scene)?;
        for &n in &l.particles {
            points.push(measure(p.clone(), n, l.base_vortices, l.density, l.steps));
        }
        for &v in &l.vortices {
            points.push(measure(p.clone(), l.base_particles, v, l.density, l.steps));
        }
    });
    let np = l.particles.len();
    super::outdir::write_into(&out, guard, |dir| write_outputs(dir, &points, np))?;
    Ok((points, out))
}

/// scaling.csv and scaling.png; the first `np` points vary particles, the rest vortices.
fn write_outputs(dir: &Path, points: &[Point], np: usize) -> Result<(), RunError> {
    let csv_path = dir.join("scaling.csv");
    let io = |e: &dyn std::fmt::Display| RunError::Io(format!("{}: {e}", csv_path.display()));
    let mut w = csv::Writer::from_path(&csv_path).map_err(|e| io(&e))?;
    w.write_record(["particles", "vortices", "pass", "seconds_per_step"])
        .map_err(|e| io(&e))?;
    for pt in points {
        w.write_record([
            pt.particles.to_string(),
            pt.vortices.to_string(),
            "step".into(),
            format!("{:.6e}", pt.total),
        ])
        .map_err(|e| io(&e))?;
        for (q, s) in &pt.passes {
            w.write_record([
                pt.particles.to_string(),
                pt.vortices.to_string(),
                q.name().into(),
                format!("{s:.6e}"),
            ])
            .map_err(|e| io(&e))?;
        }
    }
    w.flush().map_err(|e| io(&e))?;
    let (by_n, by_v) = points.split_at(np);
    let fig = Figure {
        title: "Time per step: against particles at fixed density, and against vortices".into(),
        panels: vec![
            Panel::Chart(Box::new(scaling_chart(
                "particles",
                by_n,
                |p| p.particles as f64,
                &[Pass::Neighbours, Pass::ParticleField],
            ))),
            Panel::Chart(Box::new(scaling_chart(
                "vortices",
                by_v,
                |p| p.vortices as f64,
                &[],
            ))),
        ],
        cols: 2,
        panel_size: (760, 560),
    };
    plot::save(&dir.join("scaling"), &fig)
        .map(|_| ())
        .map_err(RunError::Io)
}

/// Seconds per step (the whole step and `passes`) against `x`, with a slope-1 line through
/// the first point.
fn scaling_chart(what: &str, pts: &[Point], x: fn(&Point) -> f64, passes: &[Pass]) -> Chart {
    let of = |pass: Option<Pass>| -> Vec<(f64, f64)> {
        pts.iter()
            .map(|p| {
                let s = match pass {
                    None => p.total,
                    Some(q) => p
                        .passes
                        .iter()
                        .find(|(r, _)| *r == q)
                        .map_or(0.0, |(_, s)| *s),
                };
                (x(p), s)
            })
            .collect()
    };
    let mut series = vec![Series::line("whole step", of(None))];
    series.extend(
        passes
            .iter()
            .map(|q| Series::line(format!("pass {}", q.name()), of(Some(*q)))),
    );
    if let (Some(a), Some(b)) = (pts.first(), pts.last()) {
        let line = vec![(x(a), a.total), (x(b), a.total * x(b) / x(a).max(1.0))];
        series.push(Series::closed_form("slope 1 (linear cost)", line));
    }
    Chart {
        title: format!("against {what}"),
        x_label: what.into(),
        y_label: "seconds per step".into(),
        log_x: true,
        log_y: true,
        series,
        ..Chart::default()
    }
}
