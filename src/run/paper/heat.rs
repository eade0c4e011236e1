//! Figure 6: heat between flame particles and fuel cells, eq. (14), on a row of three cells.

use super::{typed, Ctx, Deviation, Entry, Made};
use crate::fuel::{heat, CellState, Eq14, FuelState, NONE};
use crate::num::exact::Q;
use crate::num::Real;
use crate::run::figures::fuel_map;
use crate::run::plot::chart::{deviation, Axis};
use crate::run::plot::{CellFill, Chart, DomainView, Figure, Panel, Series};
use crate::run::RunError;
use crate::scene::params::Params;
use crate::state::World;
use num_bigint::BigInt;
use num_traits::ToPrimitive;

pub fn entries() -> Vec<Entry> {
    vec![Entry {
        name: "fig06_heat",
        scenes: &["fig06_heat.toml"],
        title: "heat between particles and fuel cells",
        caption: "The paper's figure 6: a fuel cell takes heat from the flame particles that hit \
                  it (C_s), loses it from its sides that face no cell (h) and exchanges it with \
                  its neighbours (lambda); it burns above its ignition temperature. Left: the \
                  scene's three cells, the heat paths between them and their state when the hits stop. \
                  Right: the cells' temperatures stepped by the engine's rule against eq. (14) \
                  stepped in exact rational arithmetic from the scene's decimals, while flame \
                  particles deliver a fixed sum of temperatures to the left cell for the first \
                  half of the run; below, the difference in units of the last place.",
        equation: "eq. (14): T_i' = T_i + sigma q_i - eta (4 - N_c) T_i + sum_k kappa (T_k - T_i)",
        make: typed!(fig06),
    }]
}

/// The hits on the left cell (the sum of the temperatures of the flame particles landing
/// on it) at `step`: 1/2 for the first half of the run.
fn hits<N: Real>(n: usize, step: u64, steps: u64) -> Vec<N> {
    let mut q = vec![N::ZERO; n];
    if step < steps / 2 {
        q[0] = N::ratio(1, 2);
    }
    q
}

/// One exact step of eq. (14) on every cell.
fn exact_step(t: &[Q], nbr: &[[u32; 4]], q: &[Q], k: &Eq14) -> Vec<Q> {
    (0..t.len())
        .map(|i| {
            let nb: Vec<usize> = nbr[i]
                .iter()
                .filter(|&&j| j != NONE)
                .map(|&j| j as usize)
                .collect();
            let exposed = Q::from_integer(BigInt::from(4 - nb.len() as i64));
            let flux: Q = nb.iter().map(|&j| &k.kappa * (&t[j] - &t[i])).sum();
            &t[i] + &k.sigma * &q[i] - &k.eta * exposed * &t[i] + flux
        })
        .collect()
}

fn fig06<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let sc = &cx.scenes[0];
    let params = Params::<N>::from_scene(sc).map_err(RunError::Scene)?;
    let p = &params.fuels[0];
    let k = Eq14::of(&sc.fuels[0], &sc.dt);
    let n = p.cells.len();
    let steps = cx.steps(params.steps, 60);
    let mut s = FuelState::new(p);
    let mut exact: Vec<Q> = s.temp.iter().map(|v| v.to_rational()).collect();
    let (dt, eps) = (params.dt.to_f64(), N::EPS.to_f64());
    let mut got: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    let mut want = got.clone();
    let mut ulps = got.clone();
    let mut acc = Vec::new();
    let mut at_peak = s.clone();
    let (mut off_ulp, mut worst_per_step) = (Vec::new(), 0.0f64);
    for step in 0..steps {
        let q = hits::<N>(n, step, steps);
        heat::update(p, &mut s, &q, &mut acc);
        let qx: Vec<Q> = q.iter().map(|v| v.to_rational()).collect();
        exact = exact_step(&exact, &p.nbr, &qx, &k);
        let t = (step + 1) as f64 * dt;
        for i in 0..n {
            let (g, w) = (s.temp[i].to_f64(), exact[i].to_f64().unwrap_or(f64::NAN));
            got[i].push((t, g));
            want[i].push((t, w));
            ulps[i].push((t, (g - w) / eps));
            off_ulp.push((g - w).abs() / eps);
            worst_per_step = worst_per_step.max((g - w).abs() / eps / (step + 1) as f64);
        }
        if step + 1 == steps / 2 {
            at_peak = s.clone();
        }
    }
    let zero = vec![0.0; off_ulp.len()];
    let dev = deviation(&off_ulp, &zero);
    let names = ["left (hit)", "middle", "right"];
    let mut chart = Chart {
        title: "cell temperatures: engine against exact eq. (14)".into(),
        x_label: "time (s)".into(),
        y_label: "cell T (dimensionless, as T0)".into(),
        residual: Some(Axis {
            label: "engine - exact (ulp)".into(),
            series: (0..n)
                .map(|i| Series::line("", ulps[i].clone()).color(i))
                .collect(),
        }),
        marks: vec![(steps as f64 / 2.0 * dt, "hits stop".into())],
        note: Some(format!(
            "deviation: max {:.1} ulp, RMS {:.1} ulp (1 ulp = {:.1e})",
            dev.0, dev.1, eps
        )),
        ..Chart::default()
    };
    for (i, g) in got.iter().enumerate().take(n) {
        let name = names.get(i).copied().unwrap_or("cell");
        chart
            .series
            .push(Series::line(format!("{name}: engine"), g.clone()).color(i));
    }
    // One legend entry for the exact curves: drawn alike (dark, dashed, over the engine's
    // line of each cell), three entries would not tell them apart.
    for (i, w) in want.iter().enumerate() {
        let name = if i == 0 {
            "each cell: exact eq. (14)"
        } else {
            ""
        };
        chart.series.push(Series::closed_form(name, w.clone()));
    }
    let mut world = World::at_start(&params);
    world.fuels[0] = at_peak;
    world.step = steps / 2;
    let diagram = diagram(&world, &params, &k);
    let size = (760, 620);
    let burning = (0..n)
        .filter(|&i| world.fuels[0].state(p, i) == CellState::Burning)
        .count();
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels: vec![Panel::Domain(Box::new(diagram)), Panel::Chart(Box::new(chart))],
            cols: 2,
            panel_size: size,
        },
        // One rounding of half a unit per term and step, at most one unit a step (the bound
        // tests/eq14_exact.rs asserts).
        deviations: vec![Deviation::new(
            "cell T against exact eq. (14)",
            "ulp",
            dev,
            steps as f64,
        )],
        facts: vec![format!(
            "{} steps; at most {worst_per_step:.2} ulp per step elapsed; {} of {} cells burning when the hits stop (ignition T = {}); kappa = {:.5}, eta = {:.5}, sigma = {:.5} (exact)",
            steps,
            burning,
            n,
            p.t_ign.to_f64(),
            k.kappa.to_f64().unwrap_or(f64::NAN),
            k.eta.to_f64().unwrap_or(f64::NAN),
            k.sigma.to_f64().unwrap_or(f64::NAN)
        )],
    })
}

/// The cells, their final state, and the heat paths as arrows with their terms.
fn diagram<N: Real>(w: &World<N>, params: &Params<N>, k: &Eq14) -> DomainView {
    let cells = fuel_map(w, params);
    let l = cells.first().map_or(0.1, |c| c.side);
    let (x0, x1) = cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c.x), b.max(c.x))
        });
    let y = cells.first().map_or(0.0, |c| c.y);
    let mut v = DomainView::new(
        format!(
            "the cells and the heat paths when the hits stop (step {})",
            w.step
        ),
        params.domain.width.to_f64(),
        params.domain.height.to_f64(),
    );
    v.window = Some((x0 - 1.5 * l, x1 + 1.5 * l, y - 2.2 * l, y + 2.2 * l));
    v.fill = CellFill::State;
    let kf = |q: &Q| q.to_f64().unwrap_or(f64::NAN);
    for c in &cells {
        v.labels
            .push((c.x - 0.3 * l, c.y - 0.2 * l, format!("T={:.3}", c.temp)));
        // Each exposed side loses eta T: up and down for every cell of the row.
        v.arrows.push((c.x + 0.15 * l, c.y + 0.5 * l, 0.0, 0.5 * l));
        v.arrows.push((c.x, c.y - 0.5 * l, 0.0, -0.5 * l));
    }
    if let (Some(a), Some(b)) = (cells.first(), cells.last()) {
        v.arrows.push((a.x - 0.5 * l, a.y, -0.5 * l, 0.0));
        v.arrows.push((b.x + 0.5 * l, b.y, 0.5 * l, 0.0));
    }
    for pair in cells.windows(2) {
        let mx = (pair[0].x + pair[1].x) / 2.0;
        v.arrows.push((mx - 0.2 * l, y + 0.1 * l, 0.4 * l, 0.0));
        v.arrows.push((mx + 0.2 * l, y + 0.25 * l, -0.4 * l, 0.0));
    }
    // The hit: flame particles arrive at the left cell from above.
    if let Some(c) = cells.first() {
        v.particles.push((c.x - 0.2 * l, c.y + 1.6 * l, false));
        v.particles.push((c.x - 0.3 * l, c.y + 1.8 * l, false));
        v.arrows
            .push((c.x - 0.2 * l, c.y + 1.45 * l, 0.0, -0.95 * l));
        v.labels
            .push((c.x - 1.2 * l, c.y + 1.2 * l, "sigma q (hits)".into()));
    }
    v.particle_px = 5;
    v.axes = false;
    v.arrow_scale = 1.0;
    v.labels.push((x0 - 1.4 * l, y - 1.6 * l, format!(
        "arrows: kappa (T_k - T_i) = {:.4} (T_k - T_i) along edges; eta T = {:.4} T out of each exposed side",
        kf(&k.kappa),
        kf(&k.eta)
    )));
    v.labels.push((
        x0 - 1.4 * l,
        y - 1.95 * l,
        "cell colour: brown unburnt, orange burning, grey burnt out".into(),
    ));
    v.cells = cells;
    v
}
