//! `trace_particles.csv` and `trace_vortices.csv` for the ids a scene names, and the series
//! of the first few traced ids for their plots.

use super::csvfile::Csv;
use super::stats::fmt;
use super::RunError;
use crate::num::Real;
use crate::scene::{Kind, OutputOpts, Trace};
use crate::state::{Phase, World};
use std::collections::BTreeMap;
use std::path::Path;

/// Plots are drawn for at most this many traced ids of each kind.
const PLOTTED: usize = 6;

#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct ParticleTrace {
    pub kind: Kind,
    pub t0: f64,
    /// (age, temperature)
    pub points: Vec<(u32, f64)>,
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct VortexTrace {
    pub born_step: u64,
    pub r0: f64,
    pub v_max: f64,
    pub growth_steps: u32,
    pub decay_step: f64,
    pub fixed: bool,
    /// (step, v_R, R)
    pub points: Vec<(u64, f64, f64)>,
}

impl VortexTrace {
    /// A trace of vortex `i`, its birth constants read where it is first seen.
    pub fn first_seen<N: Real>(w: &World<N>, i: usize) -> VortexTrace {
        let v = &w.vortices;
        VortexTrace {
            born_step: w.step - v.age[i] as u64,
            r0: v.radius[i].to_f64(),
            v_max: v.v_max[i].to_f64(),
            growth_steps: v.growth_steps[i],
            decay_step: v.decay_step[i].to_f64(),
            fixed: v.phase[i] == Phase::Fixed,
            points: Vec::new(),
        }
    }

    /// Vortex `i` now: (step, v_R, R).
    pub fn push<N: Real>(&mut self, w: &World<N>, i: usize) {
        let v = &w.vortices;
        self.points
            .push((w.step, v.v_r[i].to_f64(), v.radius[i].to_f64()));
    }
}

pub struct Traces {
    sel_p: Trace,
    sel_v: Trace,
    p_out: Option<Csv>,
    v_out: Option<Csv>,
    pub particles: BTreeMap<u64, ParticleTrace>,
    pub vortices: BTreeMap<u64, VortexTrace>,
}

fn open(dir: &Path, name: &str, header: &[&str], resume: bool) -> Result<Csv, RunError> {
    Csv::open(dir.join(name), header, resume)
}

impl Traces {
    pub fn open<N: crate::num::Real>(
        dir: &Path,
        o: &OutputOpts<N>,
        resume: bool,
    ) -> Result<Traces, RunError> {
        Ok(Traces {
            p_out: if o.trace_particles.is_none() {
                None
            } else {
                Some(open(
                    dir,
                    "trace_particles.csv",
                    &["step", "id", "kind", "x", "y", "vx", "vy", "temp"],
                    resume,
                )?)
            },
            v_out: if o.trace_vortices.is_none() {
                None
            } else {
                Some(open(
                    dir,
                    "trace_vortices.csv",
                    &["step", "id", "x", "y", "radius", "v_r", "sign", "phase"],
                    resume,
                )?)
            },
            sel_p: o.trace_particles.clone(),
            sel_v: o.trace_vortices.clone(),
            particles: BTreeMap::new(),
            vortices: BTreeMap::new(),
        })
    }

    pub fn record<N: Real>(&mut self, w: &World<N>) -> Result<(), RunError> {
        if let Some(out) = &mut self.p_out {
            let ps = &w.particles;
            for i in 0..ps.len() {
                let id = ps.id[i];
                if !self.sel_p.wants(id) {
                    continue;
                }
                out.row(&[
                    w.step.to_string(),
                    id.to_string(),
                    ps.kind[i].name().to_string(),
                    fmt(ps.x[i].to_f64()),
                    fmt(ps.y[i].to_f64()),
                    fmt(ps.vx[i].to_f64()),
                    fmt(ps.vy[i].to_f64()),
                    fmt(ps.temp[i].to_f64()),
                ])?;
                let n = self.particles.len();
                let e = self.particles.entry(id);
                if n < PLOTTED || matches!(e, std::collections::btree_map::Entry::Occupied(_)) {
                    let tr = e.or_insert_with(|| ParticleTrace {
                        kind: ps.kind[i],
                        t0: ps.temp[i].to_f64(),
                        points: Vec::new(),
                    });
                    // The first sighting is after one step: recover T0 from age 0 if seen.
                    tr.points.push((ps.age[i], ps.temp[i].to_f64()));
                }
            }
        }
        if let Some(out) = &mut self.v_out {
            let v = &w.vortices;
            for i in 0..v.len() {
                let id = v.id[i];
                if !self.sel_v.wants(id) {
                    continue;
                }
                out.row(&[
                    w.step.to_string(),
                    id.to_string(),
                    fmt(v.x[i].to_f64()),
                    fmt(v.y[i].to_f64()),
                    fmt(v.radius[i].to_f64()),
                    fmt(v.v_r[i].to_f64()),
                    v.sign[i].to_string(),
                    v.phase[i].name().to_string(),
                ])?;
                let n = self.vortices.len();
                let e = self.vortices.entry(id);
                if n < PLOTTED || matches!(e, std::collections::btree_map::Entry::Occupied(_)) {
                    e.or_insert_with(|| VortexTrace::first_seen(w, i))
                        .push(w, i);
                }
            }
        }
        Ok(())
    }

    pub fn flush(&mut self) -> Result<(), RunError> {
        for out in [&mut self.p_out, &mut self.v_out].into_iter().flatten() {
            out.flush()?;
        }
        Ok(())
    }
}
