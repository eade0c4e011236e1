//! Figures 9, 10 and 12: a fuel region as a grid and as a graph (the same bits), and a
//! moving region leaving a trail of flame.

use super::{image, typed, Ctx, Deviation, Entry, Made};
use crate::num::Real;
use crate::render::RenderOpts;
use crate::run::figures::snapshot;
use crate::run::frames::Exposure;
use crate::run::plot::chart::deviation;
use crate::run::plot::{Figure, Panel};
use crate::run::RunError;
use crate::scene::params::Params;
use crate::scene::Kind;
use crate::step::Engine;

pub fn entries() -> Vec<Entry> {
    vec![
        Entry {
            name: "fig09_grid",
            scenes: &["fig09_grid.toml", "fig10_graph.toml"],
            title: "a fuel region as a grid",
            caption: "The paper's figure 9: the basic version's fuel region is a set of square \
                      cells of a grid, each unburnt, burning or burnt out, exchanging heat with \
                      its four neighbours. Drawn: the scene's region at rest, its cells coloured \
                      by state, and the flame particles it emits. The same region given as a \
                      graph (fig10_graph) runs to the same bits: the state hashes of the two runs \
                      are compared at every step.",
            equation: "eqs. (13)-(14) on the grid; grid and graph runs bit-identical",
            make: typed!(fig09),
        },
        Entry {
            name: "fig10_graph",
            scenes: &["fig10_graph.toml", "fig09_grid.toml"],
            title: "the same region as a graph",
            caption:
                "The paper's figure 10: so that a region can move, the extended version keeps \
                      it as a graph: a node per sample point carrying fuel and temperature, an \
                      edge per adjacency. Drawn: the nodes and edges of the region of fig09_grid, \
                      given a path that holds it at its rest pose (so it runs as a moving \
                      region), over its cells; its run is compared with the grid's, step by step.",
            equation: "eq. (14) along the graph's edges; bit-identical to the grid",
            make: typed!(fig10),
        },
        Entry {
            name: "fig12_torch",
            scenes: &["torch.toml"],
            title: "a moving fuel region",
            caption: "The paper's figure 12: a burning fuel region carried along a path (a torch \
                      swung through the air) leaves a trail of flame behind it. Left: particles \
                      (flame red, smoke grey), the region and the path of its centre; right: \
                      frames at two times.",
            equation: "the region's pose: keyframes interpolated linearly (position and angle)",
            make: typed!(fig12),
        },
    ]
}

fn engine<N: Real>(cx: &Ctx, k: usize) -> Result<Engine<N>, RunError> {
    Params::<N>::from_scene(&cx.scenes[k])
        .map(Engine::new)
        .map_err(RunError::Scene)
}

/// Runs both scenes `steps` steps; the steps at which their state hashes differ.
fn compare<N: Real>(cx: &Ctx, steps: u64) -> Result<(Engine<N>, Vec<u64>), RunError> {
    let (mut a, mut b) = (engine::<N>(cx, 0)?, engine::<N>(cx, 1)?);
    if a.params.fuels.len() != 1 || b.params.fuels.len() != 1 {
        return Err(RunError::Io(format!(
            "{}: one fuel region expected",
            cx.scenes[0].file
        )));
    }
    let mut differ = Vec::new();
    for _ in 0..steps {
        a.step();
        b.step();
        if a.world.hash() != b.world.hash() {
            differ.push(a.world.step);
        }
    }
    Ok((a, differ))
}

fn identical(differ: &[u64], steps: u64, moving: bool) -> (Deviation, String) {
    let n = differ.len() as f64;
    let d = Deviation::new(
        "steps whose state hashes differ between grid and graph",
        "steps",
        (n, n),
        0.0,
    );
    let fact = format!(
        "{} steps compared (this run's region {}): {}",
        steps,
        if moving { "has a path" } else { "is at rest" },
        if differ.is_empty() {
            "every state hash equal".to_string()
        } else {
            format!("first difference at step {}", differ[0])
        }
    );
    (d, fact)
}

fn region_view<N: Real>(cx: &Ctx, graph: bool) -> Result<Made, RunError> {
    let steps = cx.steps(cx.scenes[0].steps, 60);
    let (eng, differ) = compare::<N>(cx, steps)?;
    let mut v = snapshot(&eng);
    let f = &eng.params.fuels[0];
    v.vortices.clear();
    v.particle_px = 2;
    if graph {
        let pose = f.pose_at(eng.world.step);
        v.nodes = (0..f.cells.len())
            .map(|i| {
                let (x, y) = f.centre_world(&pose, i);
                (x.to_f64(), y.to_f64())
            })
            .collect();
        v.edges = (0..f.cells.len())
            .flat_map(|i| {
                f.nbr[i]
                    .iter()
                    .filter(move |&&j| j != crate::fuel::NONE && (j as usize) > i)
                    .map(move |&j| (i, j as usize))
            })
            .collect();
        v.title = format!(
            "{} nodes, {} edges, step {}",
            v.nodes.len(),
            v.edges.len(),
            eng.world.step
        );
        v.cell_alpha = 0.35;
        v.node_states = (0..f.cells.len())
            .map(|i| eng.world.fuels[0].state(f, i))
            .collect();
    } else {
        v.title = format!("{} cells, step {}", f.cells.len(), eng.world.step);
    }
    let (x0, x1, y0, y1) = v
        .cells
        .iter()
        .fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |a, c| {
            (a.0.min(c.x), a.1.max(c.x), a.2.min(c.y), a.3.max(c.y))
        });
    let m = 6.0 * f.l.to_f64();
    v.window = Some((
        x0 - m,
        x1 + m,
        y0 - m,
        (y1 + 3.0 * m).min(eng.params.domain.height.to_f64()),
    ));
    v.note = Some(if graph {
        "nodes by state: brown unburnt, orange burning, grey burnt out; red dots: flame particles"
            .into()
    } else {
        "cells: brown unburnt, orange burning, grey burnt out (not solid: particles pass); red dots: flame particles".into()
    });
    let size = v.fitting_size(760);
    let (d, fact) = identical(&differ, steps, graph);
    Ok(Made {
        figure: Figure::single(Panel::Domain(Box::new(v)), size),
        deviations: vec![d],
        facts: vec![fact],
    })
}

fn fig09<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    region_view::<N>(cx, false)
}

fn fig10<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    region_view::<N>(cx, true)
}

/// The pose of the region at `step` in f64 from its keyframes: (x, y, angle).
fn keyframes_f64<N: Real>(keys: &[(u64, N, N, N)], step: u64) -> (f64, f64, f64) {
    let f = |k: &(u64, N, N, N)| (k.0 as f64, k.1.to_f64(), k.2.to_f64(), k.3.to_f64());
    let first = f(&keys[0]);
    if step as f64 <= first.0 {
        return (first.1, first.2, first.3);
    }
    for w in keys.windows(2) {
        let (a, b) = (f(&w[0]), f(&w[1]));
        if (step as f64) <= b.0 {
            let u = (step as f64 - a.0) / (b.0 - a.0);
            return (
                a.1 + u * (b.1 - a.1),
                a.2 + u * (b.2 - a.2),
                a.3 + u * (b.3 - a.3),
            );
        }
    }
    let last = f(&keys[keys.len() - 1]);
    (last.1, last.2, last.3)
}

fn fig12<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut eng = engine::<N>(cx, 0)?;
    let sc = &cx.scenes[0];
    let steps = cx.steps(eng.params.steps, 120);
    let opts = sc
        .render
        .clone()
        .unwrap_or_else(|| RenderOpts::default_for(&sc.domain));
    let mut ex = Exposure::new(opts, &eng);
    let mut trail = Vec::new();
    let (mut pos, mut pos_f, mut rot, mut rot_f) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut frames = Vec::new();
    let shots = [steps / 2, steps];
    for _ in 0..steps {
        ex.before_step(&eng.world);
        eng.step();
        ex.after_step(&eng.world);
        let f = &eng.params.fuels[0];
        let s = eng.world.step;
        let pose = f.pose_at(s);
        let (x, y, a) = keyframes_f64(&f.path, s);
        trail.push((pose.x.to_f64(), pose.y.to_f64()));
        pos.extend([pose.x.to_f64(), pose.y.to_f64()]);
        pos_f.extend([x, y]);
        rot.extend([pose.cos.to_f64(), pose.sin.to_f64()]);
        rot_f.extend([a.cos(), a.sin()]);
        if shots.contains(&s) {
            frames.push(image(format!("frame at step {s}"), &ex.frame(&eng)));
        }
    }
    let mut v = snapshot(&eng);
    v.vortices.clear();
    v.paths.push((trail, 1));
    // The region's cells outlined over the particles: they lie under the flames they emit,
    // and a region a few cells across is a few pixels at the domain's scale.
    for c in &v.cells {
        let h = c.side / 2.0;
        let (x0, x1, y0, y1) = (c.x - h, c.x + h, c.y - h, c.y + h);
        let square = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
        v.paths.push((square, 4));
    }
    v.particle_px = 2;
    v.title = format!(
        "step {}: particles, the region (purple), the path of its centre (blue)",
        eng.world.step
    );
    let f = &eng.params.fuels[0];
    let here = f.pose_at(eng.world.step).x.to_f64();
    let ps = &eng.world.particles;
    let flames: Vec<usize> = (0..ps.len())
        .filter(|&i| ps.kind[i] == Kind::Flame)
        .collect();
    let behind = flames.iter().filter(|&&i| ps.x[i].to_f64() < here).count();
    let size = v.fitting_size(620);
    let mut panels = vec![Panel::Domain(Box::new(v))];
    panels.extend(frames.into_iter().map(Panel::Image));
    let eps = N::EPS.to_f64();
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels,
            cols: 3,
            panel_size: (size.0.max(560), size.1.max(460)),
        },
        deviations: vec![
            // Interpolation rounds once per coordinate.
            Deviation::new("region centre against its keyframes", "scene units", deviation(&pos, &pos_f), 2.0 * eps),
            // The angle rounds once, sin and cos once more each.
            Deviation::new("region rotation (cos, sin) against its keyframes", "", deviation(&rot, &rot_f), 8.0 * eps),
        ],
        facts: vec![format!(
            "{} of {} flame particles are behind the region's centre (x < {here:.2}) at step {}: the trail",
            behind,
            flames.len(),
            eng.world.step
        )],
    })
}
