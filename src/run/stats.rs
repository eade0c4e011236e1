//! Per-step statistics: the rows of `stats.csv` and `radius.csv`.

use crate::fuel::CellState;
use crate::hash::hex;
use crate::num::Real;
use crate::scene::params::Params;
use crate::scene::Kind;
use crate::state::{ComponentHashes, World};
use crate::step::StepReport;

pub const STATS_HEADER: [&str; 35] = [
    "step",
    "time",
    "vortices",
    "vortex_births",
    "vortex_deaths",
    "flame",
    "smoke",
    "particle_births",
    "particle_deaths",
    "temp_min",
    "temp_mean",
    "temp_max",
    "saturations",
    "fuel_unburnt",
    "fuel_burning",
    "fuel_extinguished",
    "fuel_left",
    "fuel_temp_min",
    "fuel_temp_mean",
    "fuel_temp_max",
    "fuel_front",
    "left_top_flame",
    "left_top_smoke",
    "left_edge",
    "died_cold",
    "died_old",
    "trapped",
    "became_smoke",
    "hash",
    "hash_particles",
    "hash_vortices",
    "hash_fuel",
    "hash_rng",
    "flame_x_mean",
    "flame_y_mean",
];

pub const FUEL_HEADER: [&str; 7] = ["step", "cell", "x", "y", "state", "fuel", "temp"];

pub const RADIUS_HEADER: [&str; 5] = ["step", "r_lo", "r_hi", "alive", "born"];

/// saturations.csv: the saturations of each pass that had any, step by step.
pub const SATURATIONS_HEADER: [&str; 3] = ["step", "pass", "saturations"];

/// One row of `stats.csv`. Temperatures are over all live particles (0 when there are none).
#[derive(Clone, Debug, PartialEq)]
pub struct StatsRow {
    pub step: u64,
    pub time: f64,
    pub vortices: usize,
    pub report: StepReport,
    pub flame: usize,
    pub smoke: usize,
    pub temp_min: f64,
    pub temp_mean: f64,
    pub temp_max: f64,
    pub fuel: FuelStats,
    /// The mean x and y of the flame particles (0 with none): where the flame stands and
    /// how high; its sway is how x moves from step to step.
    pub flame_centre: (f64, f64),
    pub hash: u64,
    /// The same state by component (`kaen diff` says which parted).
    pub parts: ComponentHashes,
}

/// The fuel cells of all regions. `front` is the largest x (world) of a cell that has caught
/// fire (burning or burnt out): where the fire has reached along x; 0 while no cell has
/// caught fire (and in a scene without fuel, like every other fuel column).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FuelStats {
    pub unburnt: u64,
    pub burning: u64,
    pub extinguished: u64,
    pub left: u64,
    pub temp_min: f64,
    pub temp_mean: f64,
    pub temp_max: f64,
    pub front: f64,
}

impl FuelStats {
    pub fn of<N: Real>(w: &World<N>, p: &Params<N>) -> FuelStats {
        let mut s = FuelStats::default();
        let mut caught = false;
        let (mut lo, mut hi) = (N::MAX, N::MAX.neg());
        let mut acc = N::ACC_ZERO;
        let mut n = 0u64;
        for (r, f) in p.fuels.iter().enumerate() {
            let st = &w.fuels[r];
            let pose = f.pose_at(w.step);
            for i in 0..f.cells.len() {
                match st.state(f, i) {
                    CellState::Unburnt => s.unburnt += 1,
                    CellState::Burning => s.burning += 1,
                    CellState::Extinguished => s.extinguished += 1,
                }
                if st.state(f, i) != CellState::Unburnt {
                    let x = f.centre_world(&pose, i).0.to_f64();
                    if !caught || x > s.front {
                        s.front = x;
                    }
                    caught = true;
                }
                s.left += st.fuel[i] as u64;
                let t = st.temp[i];
                lo = lo.min(t);
                hi = hi.max(t);
                acc = N::acc_add(acc, t);
                n += 1;
            }
        }
        if n > 0 {
            s.temp_min = lo.to_f64();
            s.temp_max = hi.to_f64();
            s.temp_mean = N::acc_to_f64(acc) / n as f64;
        }
        s
    }
}

impl StatsRow {
    pub fn of<N: Real>(w: &World<N>, p: &Params<N>, report: StepReport) -> StatsRow {
        let dt = p.dt;
        let ps = &w.particles;
        let flame = ps.kind.iter().filter(|k| **k == Kind::Flame).count();
        let (mut lo, mut hi) = (N::MAX, N::MAX.neg());
        let mut acc = N::ACC_ZERO;
        for &t in &ps.temp {
            lo = lo.min(t);
            hi = hi.max(t);
            acc = N::acc_add(acc, t);
        }
        let n = ps.len();
        // The means are output only: exact sums in the wide accumulator, never saturated
        // (100k particles sum past I16F16's range), divided in f64.
        let (temp_min, temp_mean, temp_max) = if n == 0 {
            (0.0, 0.0, 0.0)
        } else {
            (lo.to_f64(), N::acc_to_f64(acc) / n as f64, hi.to_f64())
        };
        let (mut ax, mut ay) = (N::ACC_ZERO, N::ACC_ZERO);
        for i in (0..n).filter(|&i| ps.kind[i] == Kind::Flame) {
            ax = N::acc_add(ax, ps.x[i]);
            ay = N::acc_add(ay, ps.y[i]);
        }
        let mean = |a| match flame {
            0 => 0.0,
            f => N::acc_to_f64(a) / f as f64,
        };
        let flame_centre = (mean(ax), mean(ay));
        StatsRow {
            step: w.step,
            time: dt.to_f64() * w.step as f64,
            vortices: w.vortices.len(),
            report,
            flame,
            smoke: n - flame,
            temp_min,
            temp_mean,
            temp_max,
            fuel: FuelStats::of(w, p),
            flame_centre,
            hash: w.hash(),
            parts: w.component_hashes(),
        }
    }

    pub fn record(&self) -> Vec<String> {
        let r = &self.report;
        vec![
            self.step.to_string(),
            fmt(self.time),
            self.vortices.to_string(),
            r.vortex_births.to_string(),
            r.vortex_deaths.to_string(),
            self.flame.to_string(),
            self.smoke.to_string(),
            r.particle_births.to_string(),
            r.particle_deaths.to_string(),
            fmt(self.temp_min),
            fmt(self.temp_mean),
            fmt(self.temp_max),
            r.saturations.to_string(),
            self.fuel.unburnt.to_string(),
            self.fuel.burning.to_string(),
            self.fuel.extinguished.to_string(),
            self.fuel.left.to_string(),
            fmt(self.fuel.temp_min),
            fmt(self.fuel.temp_mean),
            fmt(self.fuel.temp_max),
            fmt(self.fuel.front),
            r.deaths.top_flame.to_string(),
            r.deaths.top_smoke.to_string(),
            r.deaths.edge.to_string(),
            r.deaths.cold.to_string(),
            r.deaths.old.to_string(),
            r.trapped.to_string(),
            r.became_smoke.to_string(),
            hex(self.hash),
            hex(self.parts.particles),
            hex(self.parts.vortices),
            hex(self.parts.fuel),
            hex(self.parts.rng),
            fmt(self.flame_centre.0),
            fmt(self.flame_centre.1),
        ]
    }
}

/// Numbers in CSV: shortest round-trip form.
pub fn fmt(v: f64) -> String {
    format!("{v}")
}

/// Which bin of `edges` a radius falls in (bins are [lo, hi), the last one closed).
pub fn bin_of<N: Real>(edges: &[N], r: N) -> Option<usize> {
    let n = edges.len().checked_sub(1)?;
    if r < edges[0] || r > edges[n] {
        return None;
    }
    Some(
        edges
            .partition_point(|e| *e <= r)
            .saturating_sub(1)
            .min(n - 1),
    )
}

/// Live and newborn vortices per radius bin (newborns have age 0 after the step).
pub fn radius_counts<N: Real>(w: &World<N>, edges: &[N], alive: &mut [u64], born: &mut [u64]) {
    alive.iter_mut().for_each(|a| *a = 0);
    born.iter_mut().for_each(|b| *b = 0);
    let v = &w.vortices;
    for i in 0..v.len() {
        if let Some(b) = bin_of(edges, v.radius[i]) {
            alive[b] += 1;
            if v.age[i] == 0 {
                born[b] += 1;
            }
        }
    }
}

/// The rows of `fuel.csv` for one step: every cell of every region (cells numbered across
/// regions in scene order), at its world centre.
pub fn fuel_rows<N: Real>(w: &World<N>, p: &Params<N>) -> Vec<[String; 7]> {
    let mut rows = Vec::new();
    let mut cell = 0usize;
    for (r, f) in p.fuels.iter().enumerate() {
        let st = &w.fuels[r];
        let pose = f.pose_at(w.step);
        for i in 0..f.cells.len() {
            let (x, y) = f.centre_world(&pose, i);
            rows.push([
                w.step.to_string(),
                cell.to_string(),
                fmt(x.to_f64()),
                fmt(y.to_f64()),
                st.state(f, i).name().to_string(),
                st.fuel[i].to_string(),
                fmt(st.temp[i].to_f64()),
            ]);
            cell += 1;
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::I16F16;

    #[test]
    fn bins_are_half_open_and_last_closed() {
        let e: Vec<I16F16> = [1, 2, 4].iter().map(|&v| I16F16::from_int(v)).collect();
        assert_eq!(bin_of(&e, I16F16::from_int(1)), Some(0));
        assert_eq!(bin_of(&e, I16F16::from_int(2)), Some(1));
        assert_eq!(bin_of(&e, I16F16::from_int(4)), Some(1));
        assert_eq!(bin_of(&e, I16F16::from_int(5)), None);
        assert_eq!(bin_of(&e, I16F16::ZERO), None);
    }
}
