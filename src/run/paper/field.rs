//! Figures 1-4 and the birth law: the vortex field, one Rankine vortex, a vortex's growth
//! and decay, and the radii of random births.

use super::{typed, Ctx, Deviation, Entry, Made};
use crate::field::{wind_at, FieldView};
use crate::num::Real;
use crate::run::figures::{radius_births_chart, snapshot, vortex_closed_form, vortex_trace_charts};
use crate::run::plot::chart::{deviation, Axis};
use crate::run::plot::{Chart, DomainView, Figure, Panel, Series};
use crate::run::radius_law;
use crate::run::traces::VortexTrace;
use crate::run::RunError;
use crate::scene::params::Params;
use crate::state::{Vortices, World};
use crate::step::Engine;
use crate::vortex::life::VortexMode;
use num_traits::ToPrimitive;

pub fn entries() -> Vec<Entry> {
    vec![
        Entry {
            name: "fig01_field",
            scenes: &["fig01_field.toml"],
            title: "the vortex field",
            caption: "The paper's figure 1 shows the turbulence as a set of Rankine vortices: (a) \
                      the vortices as circles of their radius over the particles they carry, (b) \
                      the velocity field they make. Left: kaen's vortices (blue counter-clockwise, \
                      green clockwise) and particles after the scene's steps; right: the engine's \
                      velocity (vortices and wind) sampled on a regular grid, as arrows.",
            equation: "eq. (1) summed over the vortices, plus the wind",
            make: typed!(fig01),
        },
        Entry {
            name: "fig02_rankine",
            scenes: &["fig02_rankine.toml"],
            title: "one Rankine vortex",
            caption: "The paper's figure 2: a Rankine vortex is a solid-body rotation inside its \
                      radius R (speed growing linearly to v_R) and a potential vortex outside \
                      (speed falling as 1/r). Drawn: the speed the engine's field gives along a \
                      line from the centre, against eq. (1), and the two flows it joins at R, \
                      each continued past R (the solid body's speed grows without bound, the \
                      potential vortex's diverges at the centre): the Rankine vortex is the \
                      smaller of the two at every r.",
            equation: "eq. (1): v = v_R r / R for r <= R, v_R R / r beyond",
            make: typed!(fig02),
        },
        Entry {
            name: "fig03_growth",
            scenes: &["fig03_growth.toml"],
            title: "a vortex grows",
            caption: "The paper's figure 3: a new vortex's speed on its radius rises linearly to \
                      v_Rmax over the growth time Tc while R stays. Drawn: v_R(t) and R(t) of the \
                      scene's vortex, stepped by the engine, against eq. (3); residuals below.",
            equation: "eq. (3): v_R(t) = v_Rmax t / Tc for t <= Tc",
            make: typed!(fig03),
        },
        Entry {
            name: "fig04_decay",
            scenes: &["fig04_decay.toml"],
            title: "a vortex decays",
            caption: "The paper's figure 4: after growing, a vortex spreads: R grows at the decay \
                      speed v_s while v_R R stays constant, so v_R falls as 1/R until the vortex \
                      dies below its death speed. Drawn: v_R(t) and R(t) over the vortex's whole \
                      life against eqs. (3)-(4); residuals below.",
            equation: "eq. (4): R(t) = R0 + v_s (t - Tc), v_R(t) = v_Rmax R0 / R(t)",
            make: typed!(fig04),
        },
        Entry {
            name: "births",
            scenes: &["fig_births.toml"],
            title: "the birth law",
            caption: "The paper's eq. (2): vortices are born at random with the number per radius \
                      n(R) = N R^p between R_min and R_max. Drawn: the density of the radii born \
                      in the scene's run against eq. (2), on log axes, with the exponent fitted \
                      to the births by maximum likelihood.",
            equation: "eq. (2): n(R) = N R^p",
            make: typed!(births),
        },
    ]
}

fn engine<N: Real>(cx: &Ctx, k: usize) -> Result<Engine<N>, RunError> {
    Params::<N>::from_scene(&cx.scenes[k])
        .map(Engine::new)
        .map_err(RunError::Scene)
}

/// Eq. (1) in f64 for every vortex of `v`, summed, at (px, py).
pub fn rankine_f64<N: Real>(v: &Vortices<N>, px: f64, py: f64) -> (f64, f64) {
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in 0..v.len() {
        let (dx, dy) = (px - v.x[i].to_f64(), py - v.y[i].to_f64());
        let (r, vr) = (v.radius[i].to_f64(), v.v_r[i].to_f64());
        let s = if v.sign[i] < 0 { -1.0 } else { 1.0 };
        let r2 = dx * dx + dy * dy;
        // Tangential speed over distance: v_R / R in the core, v_R R / r² outside.
        let k = if r2 <= r * r { vr / r } else { vr * r / r2 };
        sx -= s * k * dy;
        sy += s * k * dx;
    }
    (sx, sy)
}

/// The engine's field (vortices and wind) at (px, py), in f64.
fn engine_velocity<N: Real>(view: &FieldView<N>, wind: (N, N), px: N, py: N) -> (f64, f64) {
    let (vx, vy) = view.velocity_at(px, py, None);
    (vx.add(wind.0).to_f64(), vy.add(wind.1).to_f64())
}

fn fig01<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut eng = engine::<N>(cx, 0)?;
    let steps = cx.steps(eng.params.steps, 60);
    for _ in 0..steps {
        eng.step();
    }
    let w = &eng.world;
    let p = &eng.params;
    let mut view = FieldView::new();
    view.build(&w.vortices);
    let wind = wind_at(&p.wind, w.step);
    let (wd, ht) = (p.domain.width, p.domain.height);
    let n = 16i64;
    let mut arrows = Vec::new();
    let (mut got, mut want) = (Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..n {
            // Cell centres of an n x n grid over the domain.
            let px = wd.mul_ratio(2 * i + 1, 2 * n);
            let py = ht.mul_ratio(2 * j + 1, 2 * n);
            let e = engine_velocity(&view, wind, px, py);
            let c = rankine_f64(&w.vortices, px.to_f64(), py.to_f64());
            let c = (c.0 + wind.0.to_f64(), c.1 + wind.1.to_f64());
            got.extend([e.0, e.1]);
            want.extend([c.0, c.1]);
            arrows.push((px.to_f64(), py.to_f64(), e.0, e.1));
        }
    }
    let vmax = arrows.iter().map(|a| a.2.hypot(a.3)).fold(1e-9, f64::max);
    let spacing = wd.to_f64().min(ht.to_f64()) / n as f64;
    let mut left = snapshot(&eng);
    left.title = format!(
        "(a) {} vortices as circles of radius R, {} particles",
        w.vortices.len(),
        w.particles.len()
    );
    left.particle_px = 2;
    let ccw = w.vortices.sign.iter().filter(|&&g| g > 0).count();
    left.note = Some(format!(
        "blue: counter-clockwise ({ccw}), green: clockwise ({}); red: particles",
        w.vortices.len() - ccw
    ));
    let mut right = DomainView::new(
        "(b) the velocity field on a 16 x 16 grid",
        wd.to_f64(),
        ht.to_f64(),
    );
    right.arrows = arrows;
    right.arrow_scale = 0.95 * spacing / vmax;
    right.note = Some(format!("longest arrow {:.3} units/s", vmax));
    let size = left.fitting_size(620);
    let dev = deviation(&got, &want);
    // Each vortex's term rounds at most twice (its omega or gamma, then the product) by
    // half a unit each, against speeds below 2: 2 units in the last place per vortex.
    let bound = (2 * w.vortices.len() + 2) as f64 * N::EPS.to_f64();
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels: vec![
                Panel::Domain(Box::new(left)),
                Panel::Domain(Box::new(right)),
            ],
            cols: 2,
            panel_size: size,
        },
        deviations: vec![Deviation::new(
            "velocity on the grid against eq. (1) in f64",
            "units/s",
            dev,
            bound,
        )],
        facts: vec![format!(
            "step {}: {} vortices, {} particles; fastest grid velocity {:.3} units/s",
            w.step,
            w.vortices.len(),
            w.particles.len(),
            vmax
        )],
    })
}

fn fig02<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut eng = engine::<N>(cx, 0)?;
    eng.step();
    let v = &eng.world.vortices;
    if v.len() != 1 {
        return Err(RunError::Io(format!(
            "{}: the scene must hold one vortex",
            cx.scenes[0].file
        )));
    }
    let (x0, y0, r, vr) = (v.x[0], v.y[0], v.radius[0], v.v_r[0]);
    let s = if v.sign[0] < 0 { -1.0 } else { 1.0 };
    let mut view = FieldView::new();
    view.build(v);
    let zero = (N::ZERO, N::ZERO);
    let k = 200i64;
    let (mut sim, mut eq) = (Vec::new(), Vec::new());
    // The two flows eq. (1) joins at R, each drawn on past R up to twice v_R: the
    // solid-body rotation v_R r / R and the potential vortex v_R R / r.
    let (mut solid, mut potential) = (Vec::new(), Vec::new());
    for i in 1..=k {
        // Along +x from the centre, out to 4 R: the field there points along +y.
        let d = r.mul_ratio(4 * i, k);
        let (_, vy) = engine_velocity(&view, zero, x0.add(d), y0);
        let (rf, rr, vf) = (d.to_f64(), r.to_f64(), vr.to_f64());
        let (inner, outer) = (vf * rf / rr, vf * rr / rf);
        sim.push((rf, s * vy));
        eq.push((rf, if rf <= rr { inner } else { outer }));
        if rf <= 2.0 * rr {
            solid.push((rf, inner));
        }
        if rf >= 0.5 * rr {
            potential.push((rf, outer));
        }
    }
    let got: Vec<f64> = sim.iter().map(|p| p.1).collect();
    let want: Vec<f64> = eq.iter().map(|p| p.1).collect();
    let dev = deviation(&got, &want);
    let res: Vec<(f64, f64)> = sim.iter().zip(&want).map(|(p, w)| (p.0, p.1 - w)).collect();
    let chart = Chart {
        title: format!(
            "speed around a vortex of R = {}, v_R = {}",
            r.to_f64(),
            vr.to_f64()
        ),
        x_label: "distance r from the centre (scene units)".into(),
        y_label: "speed (units/s)".into(),
        series: vec![
            Series::line("engine", sim),
            Series::closed_form("solid body: v_R r / R", solid).color(1),
            Series::closed_form("potential vortex: v_R R / r", potential).color(2),
            Series::closed_form(
                "eq. (1): the solid body inside R, the potential vortex outside",
                eq,
            ),
        ],
        residual: Some(Axis {
            label: "engine - eq. (1)".into(),
            series: vec![Series::line("", res).color(3)],
        }),
        marks: vec![(r.to_f64(), "R: solid body | potential vortex".into())],
        note: Some(format!(
            "deviation: max {:.2e}, RMS {:.2e} units/s",
            dev.0, dev.1
        )),
        ..Chart::default()
    };
    Ok(Made {
        figure: Figure::single(Panel::Chart(Box::new(chart)), (1000, 640)),
        // omega or gamma rounds once, the product once, the division in the tail once.
        deviations: vec![Deviation::new(
            "v(r) against eq. (1)",
            "units/s",
            dev,
            3.0 * N::EPS.to_f64(),
        )],
        facts: vec![],
    })
}

/// The scene's one vortex traced each step from birth to death (or the end).
fn trace<N: Real>(eng: &mut Engine<N>, steps: u64) -> Option<VortexTrace> {
    let mut tr: Option<VortexTrace> = None;
    for _ in 0..steps {
        eng.step();
        let w: &World<N> = &eng.world;
        match (w.vortices.len(), tr.as_mut()) {
            (0, Some(_)) => break,
            (0, None) => {}
            (_, Some(t)) => t.push(w, 0),
            (_, None) => {
                let mut t = VortexTrace::first_seen(w, 0);
                t.push(w, 0);
                tr = Some(t);
            }
        }
    }
    tr
}

/// The scene's one scripted vortex's constants, exactly as its decimals say (not as the
/// format rounds them): eqs. (3)-(4) are drawn from these.
fn exact_law(cx: &Ctx, seen: &VortexTrace) -> Result<VortexTrace, RunError> {
    let sc = &cx.scenes[0];
    let v =
        sc.vortices.scripted.first().ok_or_else(|| {
            RunError::Io(format!("{}: the scene needs a scripted vortex", sc.file))
        })?;
    let f = |q: crate::num::exact::Q| q.to_f64().unwrap_or(f64::NAN);
    let (v_max, decay_step) = match &v.mode {
        VortexMode::Life {
            v_max, decay_speed, ..
        } => (v_max.exact(), decay_speed.0.exact() * sc.dt.exact()),
        VortexMode::Fixed { v_r } => (v_r.exact(), crate::num::exact::Q::from_integer(0.into())),
    };
    Ok(VortexTrace {
        r0: f(v.radius.exact()),
        v_max: f(v_max),
        decay_step: f(decay_step),
        points: Vec::new(),
        ..seen.clone()
    })
}

/// fig03 and fig04: v_R(t) and R(t) against eqs. (3)-(4) from the scene's exact constants.
fn life<N: Real>(cx: &Ctx, quick_steps: u64, what: &str) -> Result<Made, RunError> {
    let mut eng = engine::<N>(cx, 0)?;
    let steps = cx.steps(eng.params.steps, quick_steps);
    let dt = eng.params.dt.to_f64();
    let tr = trace(&mut eng, steps)
        .ok_or_else(|| RunError::Io(format!("{}: no vortex was born", cx.scenes[0].file)))?;
    let law = exact_law(cx, &tr)?;
    let [mut speed, mut radius] = vortex_trace_charts(0, dt, &tr, &law);
    let tc = (tr.born_step + tr.growth_steps as u64) as f64 * dt;
    speed.marks.push((tc, "end of growth (Tc)".into()));
    radius.marks.push((tc, "Tc".into()));
    if let Some(VortexMode::Life { death_speed, .. }) =
        cx.scenes[0].vortices.scripted.first().map(|v| &v.mode)
    {
        let t = speed.series[0].points.iter().map(|p| p.0);
        let (t0, t1) = (
            t.clone().fold(f64::MAX, f64::min),
            t.fold(f64::MIN, f64::max),
        );
        let d = death_speed.exact().to_f64().unwrap_or(f64::NAN);
        speed
            .series
            .push(Series::reference("death speed", vec![(t0, d), (t1, d)]));
    }
    let cf: Vec<(f64, f64)> = tr
        .points
        .iter()
        .map(|q| vortex_closed_form(&law, q.0))
        .collect();
    let col = |k: usize| -> Vec<f64> {
        tr.points
            .iter()
            .map(|q| if k == 1 { q.1 } else { q.2 })
            .collect()
    };
    let dv = deviation(&col(1), &cf.iter().map(|c| c.0).collect::<Vec<_>>());
    let dr = deviation(&col(2), &cf.iter().map(|c| c.1).collect::<Vec<_>>());
    // R0 and the step of R are each rounded once (half a unit), and R adds the step each
    // step: after n steps (n + 1)/2 units. v_R = gamma / R carries R's error scaled by
    // v_R / R, plus its own rounding of a unit.
    let n = tr.points.len() as f64;
    let eps = N::EPS.to_f64();
    let r_bound = (n + 1.0) / 2.0 * eps;
    let v_bound = tr.v_max / tr.r0 * r_bound + 2.0 * eps;
    let facts = vec![format!(
        "{what}: born at step {}, R0 = {}, v_Rmax = {}, growth over {} steps, R grows {} units a step (exact: {}); traced for {} steps",
        tr.born_step, law.r0, law.v_max, tr.growth_steps, tr.decay_step, law.decay_step, tr.points.len()
    )];
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels: vec![
                Panel::Chart(Box::new(speed)),
                Panel::Chart(Box::new(radius)),
            ],
            cols: 2,
            panel_size: (800, 620),
        },
        deviations: vec![
            Deviation::new("v_R(t) against eqs. (3)-(4)", "units/s", dv, v_bound),
            Deviation::new("R(t) against eq. (4)", "scene units", dr, r_bound),
        ],
        facts,
    })
}

fn fig03<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    life::<N>(cx, 40, "growth")
}

fn fig04<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    life::<N>(cx, 120, "life")
}

/// The variance of ln R under eq. (2) on [a, b] (numerically, 4000 midpoints): the Fisher
/// information of the exponent per birth.
fn var_log_r(p: f64, a: f64, b: f64) -> f64 {
    let n = 4000;
    let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        let r = a * (b / a).powf(u);
        // d r = r ln(b/a) du
        let w = radius_law::density(p, a, b, r) * r;
        let l = r.ln();
        m0 += w;
        m1 += w * l;
        m2 += w * l * l;
    }
    m2 / m0 - (m1 / m0).powi(2)
}

fn births<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let mut eng = engine::<N>(cx, 0)?;
    let steps = cx.steps(eng.params.steps, 100);
    let mut radii = Vec::new();
    for _ in 0..steps {
        eng.step();
        let v = &eng.world.vortices;
        radii.extend(
            (0..v.len())
                .filter(|&i| v.age[i] == 0)
                .map(|i| v.radius[i].to_f64()),
        );
    }
    let r = eng.params.random.as_ref().ok_or_else(|| {
        RunError::Io(format!(
            "{}: the scene has no random vortices",
            cx.scenes[0].file
        ))
    })?;
    let (chart, fit) = radius_births_chart(r, &radii, &eng.params.radius_edges);
    let p = r.c.size_exponent.to_f64();
    let (a, b) = (r.c.radius_min.to_f64(), r.c.radius_max.to_f64());
    let err = fit.map_or(f64::INFINITY, |f| (f - p).abs());
    // Four standard errors of the maximum-likelihood exponent: 4 / sqrt(n Var ln R).
    let bound = 4.0 / (radii.len() as f64 * var_log_r(p, a, b)).sqrt();
    let (chi, dof) = radius_law::chi_square(
        &radii,
        p,
        &eng.params
            .radius_edges
            .iter()
            .map(|e| e.to_f64())
            .collect::<Vec<_>>(),
    );
    Ok(Made {
        figure: Figure::single(Panel::Chart(Box::new(chart)), (1000, 640)),
        deviations: vec![Deviation::new("fitted exponent against the scene's p", "", (err, err), bound)],
        facts: vec![format!(
            "{} births; fitted p = {:.3} against p = {p}; chi-square {chi:.1} on {dof} degrees of freedom",
            radii.len(),
            fit.unwrap_or(f64::NAN)
        )],
    })
}
