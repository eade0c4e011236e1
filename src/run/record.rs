//! What a run records step by step: stats.csv, radius.csv, fuel.csv, the traces, and the
//! series its figures are drawn from. Opened before the first step, fed after each, flushed
//! at the end.

use super::csvfile::Csv;
use super::figures::{self, Series};
use super::stats::{self, fuel_rows, radius_counts, StatsRow};
use super::stats::{FUEL_HEADER, RADIUS_HEADER, SATURATIONS_HEADER, STATS_HEADER};
use super::traces::{ParticleTrace, Traces, VortexTrace};
use super::RunError;
use crate::num::Real;
use crate::scene::params::Params;
use crate::step::{Engine, Pass, StepReport};
use std::collections::BTreeMap;
use std::path::Path;

/// What a run has recorded in memory (the figures' series, the traces): the output state a
/// checkpoint keeps beside the world.
#[derive(Default, serde::Serialize, serde::Deserialize)]
pub struct Recorded {
    pub series: Series,
    pub particle_traces: BTreeMap<u64, ParticleTrace>,
    pub vortex_traces: BTreeMap<u64, VortexTrace>,
    pub frames: Option<super::frames::FramesState>,
}

pub struct Recorder<N: Real> {
    stats: Csv,
    radius: Csv,
    /// saturations.csv: per step and pass, the passes that saturated.
    saturations: Csv,
    /// Each pass's saturations before this step.
    sat_before: [u64; Pass::COUNT],
    fuel: Option<Csv>,
    fuel_every: u64,
    /// Steps at which the fuel temperature map is drawn.
    map_steps: Vec<u64>,
    pub edges: Vec<N>,
    edge_text: Vec<String>,
    alive: Vec<u64>,
    born: Vec<u64>,
    pub traces: Traces,
    pub series: Series,
    steps: u64,
}

impl<N: Real> Recorder<N> {
    /// Opens the files of a new run, or with `resume` those of a resumed one (appended to).
    pub fn open(dir: &Path, p: &Params<N>, resume: bool) -> Result<Recorder<N>, RunError> {
        let csv = |name: &str, header: &[&str]| Csv::open(dir.join(name), header, resume);
        let fuel = match p.fuels.is_empty() {
            true => None,
            false => Some(csv("fuel.csv", &FUEL_HEADER)?),
        };
        let edges = p.radius_edges.clone();
        let bins = edges.len() - 1;
        Ok(Recorder {
            stats: csv("stats.csv", &STATS_HEADER)?,
            radius: csv("radius.csv", &RADIUS_HEADER)?,
            saturations: csv("saturations.csv", &SATURATIONS_HEADER)?,
            sat_before: [0; Pass::COUNT],
            fuel,
            fuel_every: p.output.fuel_every as u64,
            map_steps: (1..=4).map(|k| (p.steps * k / 4).max(1)).collect(),
            edge_text: edges.iter().map(|e| stats::fmt(e.to_f64())).collect(),
            edges,
            alive: vec![0; bins],
            born: vec![0; bins],
            traces: Traces::open(dir, &p.output, resume)?,
            series: Series::default(),
            steps: p.steps,
        })
    }

    /// Records the step just taken.
    pub fn after_step(&mut self, eng: &Engine<N>, rep: StepReport) -> Result<(), RunError> {
        let w = &eng.world;
        let row = StatsRow::of(w, &eng.params, rep);
        self.fuel_step(eng)?;
        self.stats.row(row.record())?;
        radius_counts(w, &self.edges, &mut self.alive, &mut self.born);
        for b in 0..self.alive.len() {
            self.radius.row([
                w.step.to_string(),
                self.edge_text[b].clone(),
                self.edge_text[b + 1].clone(),
                self.alive[b].to_string(),
                self.born[b].to_string(),
            ])?;
        }
        for i in 0..w.vortices.len() {
            if w.vortices.age[i] == 0 {
                self.series.birth_radii.push(w.vortices.radius[i].to_f64());
            }
        }
        self.traces.record(w)?;
        self.series.push(&row);
        self.saturations_step(eng)?;
        // Every file ends at this step's last row, whatever stops the run next.
        self.flush()
    }

    /// A row of saturations.csv for each pass that saturated in this step.
    fn saturations_step(&mut self, eng: &Engine<N>) -> Result<(), RunError> {
        for p in Pass::ALL {
            let (now, before) = (eng.pass_saturations[p.index()], self.sat_before[p.index()]);
            if now != before {
                let step = eng.world.step.to_string();
                self.saturations
                    .row([step, p.name().to_string(), (now - before).to_string()])?;
            }
            self.sat_before[p.index()] = now;
        }
        Ok(())
    }

    /// fuel.csv every `fuel_every` steps, and the maps for the figures.
    fn fuel_step(&mut self, eng: &Engine<N>) -> Result<(), RunError> {
        let (w, p) = (&eng.world, &eng.params);
        let Some(fc) = &mut self.fuel else {
            return Ok(());
        };
        if w.step.is_multiple_of(self.fuel_every) {
            for r in fuel_rows(w, p) {
                fc.row(&r)?;
            }
        }
        if self.map_steps.contains(&w.step) {
            self.series
                .fuel_maps
                .push((w.step, figures::fuel_map(w, p)));
        }
        Ok(())
    }

    /// At the end of the run: fuel.csv's rows of the last step, if it is not one of every
    /// `fuel_every` (written here, not in the step, so that a checkpoint of that step does
    /// not hold them: a resumed run that goes on would not have them there).
    pub fn finish(&mut self, eng: &Engine<N>) -> Result<(), RunError> {
        let w = &eng.world;
        if let Some(fc) = &mut self.fuel {
            if !w.step.is_multiple_of(self.fuel_every) && w.step == self.steps {
                for r in fuel_rows(w, &eng.params) {
                    fc.row(&r)?;
                }
            }
        }
        self.flush()
    }

    /// The in-memory part of what it recorded (for a checkpoint).
    pub fn recorded(&self) -> Recorded {
        Recorded {
            series: self.series.clone(),
            particle_traces: self.traces.particles.clone(),
            vortex_traces: self.traces.vortices.clone(),
            frames: None,
        }
    }

    /// Takes up the in-memory part of a checkpoint (the files are appended to), with the
    /// engine's saturation counters at that step.
    pub fn restore(&mut self, r: Recorded, eng: &Engine<N>) {
        self.series = r.series;
        // The maps are drawn at quarters of the run's steps, which a resume may extend.
        let at = &self.map_steps;
        self.series.fuel_maps.retain(|(s, _)| at.contains(s));
        self.traces.particles = r.particle_traces;
        self.traces.vortices = r.vortex_traces;
        self.sat_before = eng.pass_saturations;
    }

    /// Flushes every file.
    pub fn flush(&mut self) -> Result<(), RunError> {
        self.stats.flush()?;
        self.radius.flush()?;
        self.saturations.flush()?;
        if let Some(f) = &mut self.fuel {
            f.flush()?;
        }
        self.traces.flush()
    }
}
