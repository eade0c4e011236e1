//! Fuel regions and the spread of fire (docs/method.md §4 and §7).
//!
//! A region is a set of square cells of side L_o, each with fuel (whole units) and a
//! temperature. It is kept as a graph from the start: a node per cell of the initial shape,
//! an edge per 4-adjacency, and a pose (position and rotation) that a path can move. The
//! grid form of the paper's §2.3 is the graph of a region that does not move; both run the same code.
//!
//! States are derived, never stored: extinguished when the fuel is gone, burning when there
//! is fuel and T >= the ignition temperature, unburnt otherwise. Extinguished cells leave the
//! region (the paper leaves it open: docs/method.md §4.1): they neither conduct nor count as neighbours, so the cells
//! next to them gain an exposed side; they stop being solid unless the scene keeps them so.

pub mod collide;
pub mod emit;
pub mod geometry;
pub mod heat;
mod mask;
pub mod region;

use crate::input::{Conv, Convert, SceneError, Val};
use crate::num::exact::{self, Q};
use crate::num::Real;
use crate::rng;
use geometry::Pose;
use num_bigint::BigInt;
use num_traits::One;
pub use region::FuelRegion;

/// No neighbour in that direction.
pub const NONE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CellState {
    Unburnt = 0,
    Burning = 1,
    Extinguished = 2,
}

impl CellState {
    pub fn name(self) -> &'static str {
        match self {
            CellState::Unburnt => "unburnt",
            CellState::Burning => "burning",
            CellState::Extinguished => "extinguished",
        }
    }
}

/// The constants and the graph of a region, in the run's number type.
#[derive(Clone, Debug)]
pub struct FuelP<N: Real> {
    pub name: String,
    pub stream: u64,
    pub l: N,
    /// λ dt / (c_v L_o²): the conduction factor of eq. (14) per edge.
    pub kappa: N,
    /// C_s / (c_v L_o²): the heating per unit of colliding particle temperature.
    pub sigma: N,
    /// h dt / (c_v L_o): the loss to the air per exposed side and unit of temperature.
    pub eta: N,
    /// k η for k = 0..=4 exposed sides, each exact and rounded once (so a cell's loss is one
    /// rounding, not four).
    pub eta_sides: [N; 5],
    pub t_ign: N,
    pub emit: u32,
    pub t0: N,
    pub solid_when_extinguished: bool,
    pub nx: i64,
    pub ny: i64,
    /// Grid coordinates of each node.
    pub cells: Vec<(u32, u32)>,
    /// Node index per grid position (NONE where there is no cell).
    pub lookup: Vec<u32>,
    /// Neighbours of each node: -x, +x, -y, +y.
    pub nbr: Vec<[u32; 4]>,
    pub init_fuel: u32,
    pub init_temp: Vec<N>,
    /// The region's reference point (its bounding box's centre) in grid coordinates.
    pub g_ref: (N, N),
    /// Keyframes (step, x, y, angle in radians) of the reference point's world pose; empty
    /// for a region that does not move (then `rest` is its pose).
    pub path: Vec<(u64, N, N, N)>,
    pub rest: Pose<N>,
}

/// What changes: fuel and temperature per node.
#[derive(Clone, Debug)]
pub struct FuelState<N: Real> {
    pub fuel: Vec<u32>,
    pub temp: Vec<N>,
}

impl<N: Real> FuelState<N> {
    pub fn new(p: &FuelP<N>) -> Self {
        FuelState {
            fuel: vec![p.init_fuel; p.cells.len()],
            temp: p.init_temp.clone(),
        }
    }

    pub fn state(&self, p: &FuelP<N>, i: usize) -> CellState {
        if self.fuel[i] == 0 {
            CellState::Extinguished
        } else if self.temp[i] >= p.t_ign {
            CellState::Burning
        } else {
            CellState::Unburnt
        }
    }

    /// In the region: has fuel (extinguished cells leave it).
    #[inline]
    pub fn active(&self, i: u32) -> bool {
        i != NONE && self.fuel[i as usize] > 0
    }

    #[inline]
    pub fn solid(&self, p: &FuelP<N>, i: u32) -> bool {
        i != NONE && (self.fuel[i as usize] > 0 || p.solid_when_extinguished)
    }

    pub fn hash_into<S: crate::hash::StateSink>(&self, h: &mut S) {
        h.write_len(self.fuel.len());
        for &f in &self.fuel {
            h.write_u32(f);
        }
        crate::state::hash_vec(h, &self.temp);
    }

    /// The cells written by [`FuelState::hash_into`]; a region of `cells` cells.
    pub fn read_from(
        t: &mut crate::state::Tape,
        cells: usize,
    ) -> Result<Self, crate::state::TapeError> {
        Ok(FuelState {
            fuel: t.seq(4, Some(cells), |t| t.u32())?,
            temp: t.reals(Some(cells))?,
        })
    }
}

impl<N: Real> FuelP<N> {
    /// The region in the run's format: its graph, its start, and eq. (14)'s constants, each
    /// derived from the scene's exact values and rounded once.
    pub fn derive(e: &FuelRegion<Val>, dt: &Val, cv: &Conv) -> Result<FuelP<N>, SceneError> {
        let r: FuelRegion<N> = e.convert(cv)?;
        let k = Eq14::of(e, dt);
        k.check_stable(cv.file, e)?;
        let (lookup, nbr) = graph(&r);
        let l = e.cell.exact();
        let half = |n: u32| &l * Q::new(BigInt::from(n), BigInt::from(2));
        let g_ref = (
            cv.derive("grid_centre_x", "cell * nx / 2", &[&e.cell], half(e.nx))?,
            cv.derive("grid_centre_y", "cell * ny / 2", &[&e.cell], half(e.ny))?,
        );
        let rest = Pose {
            x: cv.derive(
                "centre_x",
                "x + cell * nx / 2",
                &[&e.origin.0],
                e.origin.0.exact() + half(e.nx),
            )?,
            y: cv.derive(
                "centre_y",
                "y + cell * ny / 2",
                &[&e.origin.1],
                e.origin.1.exact() + half(e.ny),
            )?,
            cos: N::ONE,
            sin: N::ZERO,
        };
        Ok(FuelP {
            name: r.name.clone(),
            stream: rng::stream_for(&format!("fuel:{}", r.name)),
            l: r.cell,
            kappa: cv.derive(
                "kappa",
                "lambda dt / (c_v cell²)",
                &[&e.lambda.0, &e.c_v.0, &e.cell, dt],
                k.kappa,
            )?,
            sigma: cv.derive(
                "sigma",
                "C_s / (c_v cell²)",
                &[&e.c_s.0, &e.c_v.0, &e.cell],
                k.sigma,
            )?,
            eta: cv.derive(
                "eta",
                "h dt / (c_v cell)",
                &[&e.h.0, &e.c_v.0, &e.cell, dt],
                k.eta.clone(),
            )?,
            eta_sides: eta_sides(e, dt, &k.eta, cv)?,
            t_ign: r.ignition,
            emit: r.emit,
            t0: r.t0,
            solid_when_extinguished: r.solid_when_extinguished,
            nx: r.nx as i64,
            ny: r.ny as i64,
            init_temp: init_temps(e, &r),
            path: path(e, cv)?,
            cells: r.cells,
            lookup,
            nbr,
            init_fuel: r.fuel,
            g_ref,
            rest,
        })
    }

    /// The region's pose at a step.
    pub fn pose_at(&self, step: u64) -> Pose<N> {
        if self.path.is_empty() {
            return self.rest;
        }
        geometry::pose_on_path(&self.path, step)
    }

    pub fn moves(&self) -> bool {
        !self.path.is_empty()
    }

    /// Number of fuel-holding 4-neighbours of node i (N_c of eq. (14)).
    pub fn neighbours_active(&self, s: &FuelState<N>, i: usize) -> u32 {
        self.nbr[i].iter().filter(|&&j| s.active(j)).count() as u32
    }
}

/// The node of each grid position, and each node's neighbours (-x, +x, -y, +y).
fn graph<N: Real>(r: &FuelRegion<N>) -> (Vec<u32>, Vec<[u32; 4]>) {
    let (nx, ny) = (r.nx as i64, r.ny as i64);
    let mut lookup = vec![NONE; (nx * ny) as usize];
    for (i, &(x, y)) in r.cells.iter().enumerate() {
        lookup[(y as i64 * nx + x as i64) as usize] = i as u32;
    }
    let at = |x: i64, y: i64| {
        if x < 0 || y < 0 || x >= nx || y >= ny {
            NONE
        } else {
            lookup[(y * nx + x) as usize]
        }
    };
    let nbr = r
        .cells
        .iter()
        .map(|&(x, y)| {
            let (x, y) = (x as i64, y as i64);
            [at(x - 1, y), at(x + 1, y), at(x, y - 1), at(x, y + 1)]
        })
        .collect();
    (lookup, nbr)
}

/// k η for k = 0..=4 exposed sides, each exact and rounded once.
fn eta_sides<N: Real>(
    e: &FuelRegion<Val>,
    dt: &Val,
    eta: &Q,
    cv: &Conv,
) -> Result<[N; 5], SceneError> {
    let from = [&e.h.0, &e.c_v.0, &e.cell, dt];
    let mut out = [N::ZERO; 5];
    for (k, o) in out.iter_mut().enumerate().skip(1) {
        let name = format!("eta_{k}_sides");
        *o = cv.derive(
            &name,
            "sides h dt / (c_v cell)",
            &from,
            eta * Q::from_integer(BigInt::from(k)),
        )?;
    }
    Ok(out)
}

/// Eq. (14)'s constants, exactly: κ = λ dt / (c_v L²), η = h dt / (c_v L), σ = C_s / (c_v L²).
pub struct Eq14 {
    pub kappa: Q,
    pub eta: Q,
    pub sigma: Q,
}

impl Eq14 {
    pub fn of(e: &FuelRegion<Val>, dt: &Val) -> Eq14 {
        let (l, cv) = (e.cell.exact(), e.c_v.0.exact());
        let cap = &cv * &l * &l;
        Eq14 {
            kappa: e.lambda.0.exact() * dt.exact() / &cap,
            eta: e.h.0.exact() * dt.exact() / (&cv * &l),
            sigma: e.c_s.0.exact() / cap,
        }
    }

    /// The explicit update of eq. (14) is stable (no cell overshoots its neighbours) only
    /// while 4 κ + 4 η <= 1; beyond, the scene is refused rather than oscillate. Decided on
    /// the exact values, so the same in every format.
    fn check_stable(&self, file: &str, r: &FuelRegion<Val>) -> Result<(), SceneError> {
        let four = (&self.kappa + &self.eta) * Q::from_integer(BigInt::from(4));
        if four <= Q::one() {
            return Ok(());
        }
        let v = &r.lambda.0;
        Err(SceneError {
            file: file.to_string(),
            line: v.loc.line,
            col: v.loc.col,
            key: v.key.clone(),
            msg: format!(
                "eq. (14) is unstable here: 4 (lambda dt / (c_v L^2) + h dt / (c_v L)) = {:.3} > 1; lower lambda, h or dt, or raise c_v or cell",
                exact::round_f64(&four)
            ),
        })
    }
}

/// Each cell's starting temperature: `hot` inside its box (by the cell's centre, decided on
/// the exact geometry), else `temp`.
fn init_temps<N: Real>(e: &FuelRegion<Val>, r: &FuelRegion<N>) -> Vec<N> {
    let Some((rect, _)) = &e.hot else {
        return vec![r.temp; r.cells.len()];
    };
    let t = r.hot.as_ref().map(|h| h.1).unwrap_or(r.temp);
    let (l, ox, oy) = (e.cell.exact(), e.origin.0.exact(), e.origin.1.exact());
    let (x0, x1, y0, y1) = (
        rect.x_min.exact(),
        rect.x_max.exact(),
        rect.y_min.exact(),
        rect.y_max.exact(),
    );
    let centre = |o: &Q, i: u32| o + &l * Q::new(BigInt::from(2 * i + 1), BigInt::from(2));
    r.cells
        .iter()
        .map(|&(x, y)| {
            let (cx, cy) = (centre(&ox, x), centre(&oy, y));
            let inside = cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1;
            if inside {
                t
            } else {
                r.temp
            }
        })
        .collect()
}

/// The keyframes in the run's format, angles in radians: angle π/180 (π/180 to 24 digits,
/// far beyond any format), rounded once.
fn path<N: Real>(e: &FuelRegion<Val>, cv: &Conv) -> Result<Vec<(u64, N, N, N)>, SceneError> {
    let deg = exact::of_text("0.0174532925199432957692369");
    e.path
        .iter()
        .map(|(s, x, y, a)| {
            let rad = cv.derive("angle_rad", "angle * pi / 180", &[a], a.exact() * &deg)?;
            let c = |v: &Val| crate::input::Convert::convert::<N>(v, cv);
            Ok((*s, c(x)?, c(y)?, rad))
        })
        .collect()
}
