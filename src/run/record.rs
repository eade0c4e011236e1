//! What a run records step by step: stats.csv, radius.csv, fuel.csv, the traces, and the
//! series its figures are drawn from. Opened before the first step, fed after each, flushed
//! at the end.

use super::csvfile::Csv;
use super::figures::{self, Series};
use super::stats::{self, fuel_rows, radius_counts, StatsRow};
use super::stats::{FUEL_HEADER, RADIUS_HEADER, SATURATIONS_HEADER, STATS_HEADER};
use super::traces::Traces;
use super::RunError;
use crate::num::Real;
use crate::scene::params::Params;
use crate::step::{Engine, Pass, StepReport};
use std::path::Path;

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
    pub fn open(dir: &Path, p: &Params<N>) -> Result<Recorder<N>, RunError> {
        let fuel = match p.fuels.is_empty() {
            true => None,
            false => Some(Csv::create(dir.join("fuel.csv"), &FUEL_HEADER)?),
        };
        let edges = p.radius_edges.clone();
        let bins = edges.len() - 1;
        Ok(Recorder {
            stats: Csv::create(dir.join("stats.csv"), &STATS_HEADER)?,
            radius: Csv::create(dir.join("radius.csv"), &RADIUS_HEADER)?,
            saturations: Csv::create(dir.join("saturations.csv"), &SATURATIONS_HEADER)?,
            sat_before: [0; Pass::COUNT],
            fuel,
            fuel_every: p.output.fuel_every as u64,
            map_steps: (1..=4).map(|k| (p.steps * k / 4).max(1)).collect(),
            edge_text: edges.iter().map(|e| stats::fmt(e.to_f64())).collect(),
            edges,
            alive: vec![0; bins],
            born: vec![0; bins],
            traces: Traces::open(dir, &p.output)?,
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

    /// fuel.csv every `fuel_every` steps (and the last), and the maps for the figures.
    fn fuel_step(&mut self, eng: &Engine<N>) -> Result<(), RunError> {
        let (w, p) = (&eng.world, &eng.params);
        let Some(fc) = &mut self.fuel else {
            return Ok(());
        };
        if w.step.is_multiple_of(self.fuel_every) || w.step == self.steps {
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
