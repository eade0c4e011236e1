//! Figure 5: the kernel g_r of eq. (9) as the integer code computes it.

use super::{typed, Ctx, Deviation, Entry, Made};
use crate::num::Real;
use crate::particle::kernels::scaled_dist2;
use crate::run::plot::chart::{deviation, Axis};
use crate::run::plot::{Chart, Figure, Panel, Series};
use crate::run::RunError;
use crate::scene::params::Params;

pub fn entries() -> Vec<Entry> {
    vec![Entry {
        name: "fig05_kernel",
        scenes: &["fig05_kernel.toml"],
        title: "the kernel g_r",
        caption: "The paper's figure 5: how much of a neighbour's temperature a particle takes \
                  in eq. (8) falls with distance as g_r, a bell that is 1 at distance 0 and 0 \
                  from the reach D on. Drawn: g_r as the engine computes it (in the scene's \
                  fixed-point format, from s = d^2/D^2 without a square root) against eq. (9) \
                  in f64, out to 1.25 D; below, the difference.",
        equation: "eq. (9): g_r(d) = (1 - d^2/D^2) exp(-d^2/(D/2)^2) for d < D, 0 beyond",
        make: typed!(fig05),
    }]
}

fn closed(d: f64, range: f64) -> f64 {
    if d >= range {
        0.0
    } else {
        (1.0 - d * d / (range * range)) * (-(d * d) / (range / 2.0).powi(2)).exp()
    }
}

fn fig05<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let p = Params::<N>::from_scene(&cx.scenes[0]).map_err(RunError::Scene)?;
    let k = &p.p.k;
    let range = p.p.c.d;
    let n = 500i64;
    let (mut sim, mut eq) = (Vec::new(), Vec::new());
    for i in 0..=n {
        let d = range.mul_ratio(5 * i, 4 * n);
        let g = k.tables.bell(scaled_dist2(d, N::ZERO, k.inv_d2));
        sim.push((d.to_f64(), g.to_f64()));
        eq.push((d.to_f64(), closed(d.to_f64(), range.to_f64())));
    }
    let got: Vec<f64> = sim.iter().map(|q| q.1).collect();
    let want: Vec<f64> = eq.iter().map(|q| q.1).collect();
    let dev = deviation(&got, &want);
    let res = sim.iter().zip(&want).map(|(q, w)| (q.0, q.1 - w)).collect();
    let rf = range.to_f64();
    let chart = Chart {
        title: format!("g_r for D = {} in {}", crate::run::plot::tick(rf), N::NAME),
        x_label: "distance d (scene units)".into(),
        y_label: "g_r".into(),
        series: vec![
            Series::line("engine", sim),
            Series::closed_form("eq. (9)", eq),
        ],
        residual: Some(Axis {
            label: "engine - eq. (9)".into(),
            series: vec![Series::line("", res).color(3)],
        }),
        marks: vec![(rf / 2.0, "D/2".into()), (rf, "D".into())],
        note: Some(format!("deviation: max {:.2e}, RMS {:.2e}", dev.0, dev.1)),
        ..Chart::default()
    };
    Ok(Made {
        figure: Figure::single(Panel::Chart(Box::new(chart)), (1000, 640)),
        // The bound the kernel's unit tests hold in every format: 8 units in the last place
        // (s, the exponential and the product each round).
        deviations: vec![Deviation::new(
            "g_r against eq. (9)",
            "",
            dev,
            8.0 * N::EPS.to_f64(),
        )],
        facts: vec![format!(
            "D = {rf}; {} kernel table",
            if k.tables.is_exact() {
                "exact"
            } else {
                "approximate"
            }
        )],
    })
}
