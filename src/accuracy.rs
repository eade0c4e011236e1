//! The accuracy study: what accuracy costs in time. One scene runs over a ladder of settings
//! (number formats; motion substeps, i.e. dt; the tail cut-off and kernel-table
//! approximations) and each run is compared with the reference run (f64 at the finest dt of
//! the ladder, exact sums, no approximation) after the same steps.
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
    /// Motion substeps per scene step: the run's dt is the scene's dt / substeps.
    pub substeps: u32,
    pub tail_cutoff: Option<i64>,
    pub table_bits: Option<u32>,
    /// Grid-sampled field with this many nodes per unit length.
    pub field_grid: Option<i64>,
}

impl Setting {
    /// An exact run in a format on the motion clock of `substeps`.
    pub fn exact(numeric: Numeric, substeps: u32) -> Setting {
        Setting {
            numeric,
            substeps,
            tail_cutoff: None,
            table_bits: None,
            field_grid: None,
        }
    }

    pub fn label(&self) -> String {
        let mut l = self.numeric.name().to_string();
        if self.substeps > 1 {
            l += &format!(" dt/{}", self.substeps);
        }
        if let Some(c) = self.tail_cutoff {
            l += &format!(" cut {c}R");
        }
        if let Some(b) = self.table_bits {
            l += &format!(" table {b}b");
        }
        if let Some(n) = self.field_grid {
            l += &format!(" grid 1/{n}");
        }
        l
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
        p.set_kernel_table_bits(s.table_bits);
        p.field_grid = s.field_grid;
        p.set_substeps(s.substeps).map_err(|msg| SceneError {
            file: scene.file.clone(),
            line: scene.dt.loc.line,
            col: scene.dt.loc.col,
            key: "dt".into(),
            msg,
        })?;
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

/// What a ladder lists (see `experiments/accuracy.toml`).
#[derive(Clone, Debug, Default)]
pub struct Rungs {
    pub numerics: Vec<Numeric>,
    /// The dt ladder as substeps of the scene's dt; the largest is the reference's.
    pub substeps: Vec<u32>,
    pub tail_cutoffs: Vec<i64>,
    pub table_bits: Vec<u32>,
    /// Grid-sampled fields, in nodes per unit length.
    pub field_grids: Vec<i64>,
}

impl Rungs {
    /// The finest motion clock of the ladder (1: the scene's dt).
    pub fn finest(&self) -> u32 {
        self.substeps.iter().copied().max().unwrap_or(1)
    }
}

/// The ladder's settings: every format at the finest dt (so their error is the format's
/// alone); each coarser dt in f64 and in the scene's own format (the discretization error,
/// and what the scene's users pay); then the scene's own format at the finest dt with each
/// tail cut-off, each kernel table and each sampled field.
pub fn ladder(r: &Rungs, own: Numeric) -> Vec<Setting> {
    let fine = r.finest();
    let mut v: Vec<Setting> = r
        .numerics
        .iter()
        .map(|&n| Setting::exact(n, fine))
        .collect();
    let mut coarse: Vec<u32> = r.substeps.iter().copied().filter(|&k| k < fine).collect();
    coarse.sort_unstable();
    coarse.dedup();
    for k in coarse {
        v.push(Setting::exact(Numeric::F64, k));
        if own != Numeric::F64 {
            v.push(Setting::exact(own, k));
        }
    }
    v.extend(r.tail_cutoffs.iter().map(|&c| Setting {
        tail_cutoff: Some(c),
        ..Setting::exact(own, fine)
    }));
    v.extend(r.table_bits.iter().map(|&b| Setting {
        table_bits: Some(b),
        ..Setting::exact(own, fine)
    }));
    v.extend(r.field_grids.iter().map(|&n| Setting {
        field_grid: Some(n),
        ..Setting::exact(own, fine)
    }));
    v
}

/// The reference: f64 at the finest dt, exact sums, no approximation.
pub fn reference(r: &Rungs) -> Setting {
    Setting::exact(Numeric::F64, r.finest())
}
