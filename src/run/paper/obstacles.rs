//! Figures 11 and 13: a moving obstacle pushing particles, against a control run of the same
//! scene without it.

use super::{image, typed, Ctx, Deviation, Entry, Made};
use crate::num::Real;
use crate::obstacle::{centre, inside_any};
use crate::render::RenderOpts;
use crate::run::figures::snapshot;
use crate::run::frames::Exposure;
use crate::run::plot::{Chart, DomainView, Figure, Image, Panel, Series};
use crate::run::RunError;
use crate::scene::params::Params;
use crate::step::Engine;
use std::collections::BTreeMap;

pub fn entries() -> Vec<Entry> {
    vec![
        Entry {
            name: "fig11_obstacle",
            scenes: &["fig11_obstacle.toml"],
            title: "an obstacle moving into particles",
            caption: "The paper's figure 11: a particle that a moving obstacle reaches collides \
                      with it elastically, the obstacle having infinite mass. Drawn: a box swept \
                      through a rising plume; (a) the particles with the box, each displaced one \
                      joined by a line to where it is in (b), the control run of the same scene \
                      without the box; right, how far the particles are displaced over time.",
            equation: "collisions in the obstacle's frame (docs/method.md section 3.7): no particle ends a step inside",
            make: typed!(fig11),
        },
        Entry {
            name: "fig13_pot",
            scenes: &["pot_moving.toml"],
            title: "results: a moving obstacle",
            caption: "The paper's figure 13: an obstacle moving through a flame, here a pot \
                      carried across the fire's upper half. Frames of the scene with the pot (top) \
                      and of the control without it (bottom) at two times, and the displacement of \
                      the particles the pot pushed.",
            equation: "collisions in the obstacle's frame: no particle ends a step inside",
            make: typed!(fig13),
        },
    ]
}

/// A run with the obstacles and a control run without them, side by side.
struct Pair<N: Real> {
    with: Engine<N>,
    without: Engine<N>,
    ex: (Exposure<N>, Exposure<N>),
}

impl<N: Real> Pair<N> {
    fn new(cx: &Ctx) -> Result<Pair<N>, RunError> {
        let sc = &cx.scenes[0];
        let mut control = sc.clone();
        control.obstacles.clear();
        let p = Params::<N>::from_scene(sc).map_err(RunError::Scene)?;
        let q = Params::<N>::from_scene(&control).map_err(RunError::Scene)?;
        let opts = sc
            .render
            .clone()
            .unwrap_or_else(|| RenderOpts::default_for(&sc.domain));
        let (with, without) = (Engine::new(p), Engine::new(q));
        let ex = (
            Exposure::new(opts.clone(), &with),
            Exposure::new(opts, &without),
        );
        Ok(Pair { with, without, ex })
    }

    fn step(&mut self) {
        self.ex.0.before_step(&self.with.world);
        self.ex.1.before_step(&self.without.world);
        self.with.step();
        self.without.step();
        self.ex.0.after_step(&self.with.world);
        self.ex.1.after_step(&self.without.world);
    }

    /// Particles (alive in both runs, matched by id): (x, y) with, (x, y) without.
    fn matched(&self) -> Vec<Matched> {
        let c = &self.without.world.particles;
        let control: BTreeMap<u64, (f64, f64)> = (0..c.len())
            .map(|i| (c.id[i], (c.x[i].to_f64(), c.y[i].to_f64())))
            .collect();
        let p = &self.with.world.particles;
        (0..p.len())
            .filter_map(|i| {
                control
                    .get(&p.id[i])
                    .map(|&q| ((p.x[i].to_f64(), p.y[i].to_f64()), q))
            })
            .collect()
    }

    /// Particles of the run with obstacles that are strictly inside one.
    fn inside(&self) -> usize {
        let w = &self.with.world;
        let shapes = self.with.obstacles_at(w.step);
        (0..w.particles.len())
            .filter(|&i| inside_any(&shapes, w.particles.x[i], w.particles.y[i]))
            .count()
    }
}

/// A particle counts as displaced beyond this (scene units): well below a particle's reach
/// D, above the small differences a changed vortex field makes everywhere.
const FLOOR: f64 = 0.05;

/// A particle's position in the run with obstacles and in the control.
type Matched = ((f64, f64), (f64, f64));

/// Mean and largest displacement, and how many particles moved more than `floor`.
fn displacement(m: &[Matched], floor: f64) -> (f64, f64, usize) {
    let d: Vec<f64> = m
        .iter()
        .map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1))
        .collect();
    let moved: Vec<f64> = d.iter().copied().filter(|&v| v > floor).collect();
    let mean = moved.iter().sum::<f64>() / moved.len().max(1) as f64;
    (mean, moved.iter().copied().fold(0.0, f64::max), moved.len())
}

/// What every obstacle figure measures while the pair runs.
struct Measured {
    mean: Vec<(f64, f64)>,
    max: Vec<(f64, f64)>,
    inside_max: usize,
    travel: f64,
    frames: Vec<(Image, Image)>,
}

fn run_pair<N: Real>(pair: &mut Pair<N>, steps: u64, shots: &[u64]) -> Measured {
    let dt = pair.with.params.dt.to_f64();
    let floor = FLOOR;
    let start = pair.with.obstacles_at(0).first().map(|s| centre(s));
    let mut m = Measured {
        mean: Vec::new(),
        max: Vec::new(),
        inside_max: 0,
        travel: 0.0,
        frames: Vec::new(),
    };
    for _ in 0..steps {
        pair.step();
        let t = pair.with.world.step as f64 * dt;
        let (mean, max, _) = displacement(&pair.matched(), floor);
        m.mean.push((t, mean));
        m.max.push((t, max));
        m.inside_max = m.inside_max.max(pair.inside());
        if shots.contains(&pair.with.world.step) {
            let s = pair.with.world.step;
            m.frames.push((
                super::image(
                    format!("with the obstacle, step {s}"),
                    &pair.ex.0.frame(&pair.with),
                ),
                image(
                    format!("control without it, step {s}"),
                    &pair.ex.1.frame(&pair.without),
                ),
            ));
        }
    }
    if let (Some(a), Some(b)) = (
        start,
        pair.with
            .obstacles_at(pair.with.world.step)
            .first()
            .map(|s| centre(s)),
    ) {
        m.travel = (b.0.to_f64() - a.0.to_f64()).hypot(b.1.to_f64() - a.1.to_f64());
    }
    m
}

fn inside_deviation(m: &Measured) -> Deviation {
    let n = m.inside_max as f64;
    Deviation::new(
        "particles ending a step inside the obstacle",
        "particles",
        (n, n),
        0.0,
    )
}

fn push_fact(pair: &Pair<impl Real>, m: &Measured) -> String {
    let (mean, max, moved) = displacement(&pair.matched(), FLOOR);
    let all = pair.matched().len();
    let (peak_t, peak) = m
        .max
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    // Said only where it happened: the peak before the last step.
    let falls = if peak > max {
        " Only particles alive in both runs are compared, so the largest falls as those it \
         carried leave the domain or die."
    } else {
        ""
    };
    format!(
        "after {} steps the obstacle has moved {:.2} units; {moved} of {all} particles alive in both runs are displaced \
         by more than {FLOOR} (mean {mean:.3}, largest {max:.3} units). The largest displacement of any step was {peak:.3} \
         units, at {peak_t:.2} s: particles the obstacle carries ahead of it travel with it.{falls} Eq. (7) gives a \
         particle no inertia: its velocity is the field's again a step after a collision, so the obstacle moves \
         particles only while it touches them and none is flung on beyond it.",
        pair.with.world.step, m.travel
    )
}

fn chart(m: &Measured) -> Chart {
    Chart {
        title: "displacement against the control run".into(),
        x_label: "time (s)".into(),
        y_label: "displacement (scene units)".into(),
        series: vec![
            Series::line("largest", m.max.clone()).color(0),
            Series::line("mean of the displaced", m.mean.clone()).color(1),
        ],
        ..Chart::default()
    }
}

fn fig11<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut pair = Pair::<N>::new(cx)?;
    let steps = cx.scenes[0].steps;
    let m = run_pair(&mut pair, steps, &[]);
    let mut a = snapshot(&pair.with);
    a.vortices.clear();
    a.particle_px = 2;
    a.title = "(a) with the box; grey lines to the control's positions".into();
    for (p, q) in pair.matched() {
        if (p.0 - q.0).hypot(p.1 - q.1) > FLOOR {
            a.links.push((q, p));
        }
    }
    let mut b: DomainView = snapshot(&pair.without);
    b.vortices.clear();
    b.particle_px = 2;
    b.title = "(b) control: the same scene without the box".into();
    let size = a.fitting_size(520);
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels: vec![
                Panel::Domain(Box::new(a)),
                Panel::Domain(Box::new(b)),
                Panel::Chart(Box::new(chart(&m))),
            ],
            cols: 3,
            panel_size: (size.0.max(560), size.1.max(480)),
        },
        deviations: vec![inside_deviation(&m)],
        facts: vec![push_fact(&pair, &m)],
    })
}

fn fig13<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut pair = Pair::<N>::new(cx)?;
    let steps = cx.steps(cx.scenes[0].steps, 120);
    // While the pot crosses the flame (it leaves the frame before the end).
    let m = run_pair(&mut pair, steps, &[steps * 9 / 20, steps * 3 / 5]);
    let mut panels = Vec::new();
    let (mut top, mut bottom): (Vec<Panel>, Vec<Panel>) = (Vec::new(), Vec::new());
    let mut size = (560, 460);
    for (w, c) in m.frames.iter().cloned() {
        size = (size.0.max(w.width + 40), size.1.max(w.height + 40));
        top.push(Panel::Image(w));
        bottom.push(Panel::Image(c));
    }
    let cols = top.len() + 1;
    panels.extend(top);
    panels.push(Panel::Chart(Box::new(chart(&m))));
    panels.extend(bottom);
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels,
            cols,
            panel_size: size,
        },
        deviations: vec![inside_deviation(&m)],
        facts: vec![push_fact(&pair, &m)],
    })
}
