//! The accuracy study: what accuracy costs in time. One scene runs over a ladder of settings
//! (number formats; the tail cut-off approximation) and each run is compared with the
//! reference run (f64, exact sums, no approximation) after the same steps.
//!
//! Error measures (docs/accuracy.md): RMS particle position error and RMS temperature error
//! over the particles present in both runs (matched by id); RMS vortex state error (centre,
//! radius, speed on the radius) over the vortices present in both; and the difference of the
//! statistics series (mean relative difference of the particle count and of the mean
//! temperature over all steps). Time per step is wall time in the same process.

use crate::num::{Numeric, Real};
use crate::scene::params::Params;
use crate::scene::{Scene, SceneError};
use crate::step::Engine;
use crate::with_numeric;
use std::time::Instant;

/// One rung of the ladder.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub numeric: Numeric,
    pub tail_cutoff: Option<i64>,
}

impl Setting {
    pub fn label(&self) -> String {
        match self.tail_cutoff {
            None => self.numeric.name().to_string(),
            Some(c) => format!("{} cut {c}R", self.numeric.name()),
        }
    }
}

/// What a run leaves for comparison (in f64: output-side).
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    pub particles: Vec<(u64, f64, f64, f64)>,
    pub vortices: Vec<(u64, f64, f64, f64, f64)>,
    pub counts: Vec<f64>,
    pub temp_mean: Vec<f64>,
    pub seconds_per_step: f64,
    pub saturations: u64,
    pub hash: u64,
}

pub fn run_setting(scene: &Scene, s: &Setting, steps: u64) -> Result<Outcome, SceneError> {
    with_numeric!(s.numeric, N => {
        let mut p = Params::<N>::from_scene(scene)?;
        p.tail_cutoff = s.tail_cutoff;
        Ok(run_typed(p, steps))
    })
}

fn run_typed<N: Real>(p: Params<N>, steps: u64) -> Outcome {
    let mut e = Engine::new(p);
    let mut o = Outcome::default();
    let t = Instant::now();
    for _ in 0..steps {
        e.step();
        let ps = &e.world.particles;
        o.counts.push(ps.len() as f64);
        let mean = ps.temp.iter().map(|t| t.to_f64()).sum::<f64>() / ps.len().max(1) as f64;
        o.temp_mean.push(mean);
    }
    o.seconds_per_step = t.elapsed().as_secs_f64() / steps.max(1) as f64;
    let ps = &e.world.particles;
    o.particles = (0..ps.len())
        .map(|i| {
            (
                ps.id[i],
                ps.x[i].to_f64(),
                ps.y[i].to_f64(),
                ps.temp[i].to_f64(),
            )
        })
        .collect();
    let v = &e.world.vortices;
    o.vortices = (0..v.len())
        .map(|i| {
            (
                v.id[i],
                v.x[i].to_f64(),
                v.y[i].to_f64(),
                v.radius[i].to_f64(),
                v.v_r[i].to_f64(),
            )
        })
        .collect();
    o.saturations = e.saturations;
    o.hash = e.world.hash();
    o
}

#[derive(Clone, Debug, PartialEq)]
pub struct Errors {
    pub position_rms: f64,
    pub temperature_rms: f64,
    pub vortex_rms: f64,
    pub stats_diff: f64,
    /// Particles matched by id.
    pub matched: usize,
}

/// Pairs of entries with the same id (both lists sorted by id).
fn matched<'a, T, U>(
    a: &'a [T],
    b: &'a [U],
    ida: impl Fn(&T) -> u64,
    idb: impl Fn(&U) -> u64,
) -> Vec<(&'a T, &'a U)> {
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < a.len() && j < b.len() {
        match ida(&a[i]).cmp(&idb(&b[j])) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push((&a[i], &b[j]));
                i += 1;
                j += 1;
            }
        }
    }
    out
}

pub fn compare(run: &Outcome, reference: &Outcome) -> Errors {
    let rms = |v: Vec<f64>| {
        if v.is_empty() {
            0.0
        } else {
            (v.iter().sum::<f64>() / v.len() as f64).sqrt()
        }
    };
    let pm = matched(&run.particles, &reference.particles, |p| p.0, |p| p.0);
    let vm = matched(&run.vortices, &reference.vortices, |v| v.0, |v| v.0);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-9);
    let n = run.counts.len().min(reference.counts.len()).max(1);
    let stats = (0..run.counts.len().min(reference.counts.len()))
        .map(|k| {
            rel(run.counts[k], reference.counts[k]) + rel(run.temp_mean[k], reference.temp_mean[k])
        })
        .sum::<f64>()
        / n as f64;
    Errors {
        position_rms: rms(pm
            .iter()
            .map(|(a, b)| (a.1 - b.1).powi(2) + (a.2 - b.2).powi(2))
            .collect()),
        temperature_rms: rms(pm.iter().map(|(a, b)| (a.3 - b.3).powi(2)).collect()),
        vortex_rms: rms(vm
            .iter()
            .map(|(a, b)| {
                (a.1 - b.1).powi(2)
                    + (a.2 - b.2).powi(2)
                    + (a.3 - b.3).powi(2)
                    + (a.4 - b.4).powi(2)
            })
            .collect()),
        stats_diff: stats,
        matched: pm.len(),
    }
}

/// The ladder of `experiments/accuracy.toml`: every format at the scene's dt, then the
/// scene's own format with each tail cut-off.
pub fn ladder(numerics: &[Numeric], own: Numeric, cutoffs: &[i64]) -> Vec<Setting> {
    let mut v: Vec<Setting> = numerics
        .iter()
        .map(|&n| Setting {
            numeric: n,
            tail_cutoff: None,
        })
        .collect();
    v.extend(cutoffs.iter().map(|&c| Setting {
        numeric: own,
        tail_cutoff: Some(c),
    }));
    v
}

/// The reference: f64, exact sums, no approximation.
pub fn reference() -> Setting {
    Setting {
        numeric: Numeric::F64,
        tail_cutoff: None,
    }
}
