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

use crate::input::SceneError;
use crate::num::Real;
use crate::rng;
use geometry::Pose;
pub use region::FuelRegion;

/// No neighbour in that direction.
pub const NONE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

    pub fn hash_into(&self, h: &mut crate::hash::StateHasher) {
        h.write_len(self.fuel.len());
        for &f in &self.fuel {
            h.write_u32(f);
        }
        crate::state::hash_vec(h, &self.temp);
    }
}

impl<N: Real> FuelP<N> {
    /// The region in the run's format: its graph, its start, and eq. (14)'s constants.
    pub fn from_region(file: &str, r: &FuelRegion<N>, dt: N) -> Result<FuelP<N>, SceneError> {
        let l = r.cell;
        let cap = r.c_v.mul(l).mul(l);
        let (nx, ny) = (r.nx as i64, r.ny as i64);
        let (lookup, nbr) = graph(r);
        let g_ref = (l.mul_ratio(nx, 2), l.mul_ratio(ny, 2));
        let (ox, oy) = r.origin;
        // Degrees to radians: π/180 from its decimal expansion, rounded once.
        let deg = N::from_decimal(
            crate::num::Decimal::parse("0.0174532925199432957692369").expect("constant"),
        )
        .unwrap_or(N::ZERO);
        let path = r
            .path
            .iter()
            .map(|&(s, x, y, a)| (s, x, y, a.mul(deg)))
            .collect();
        let kappa = r.lambda.mul(dt).div(cap);
        let eta = r.h.mul(dt).div(r.c_v.mul(l));
        check_stable(file, r, kappa, eta)?;
        Ok(FuelP {
            name: r.name.clone(),
            stream: rng::stream_for(&format!("fuel:{}", r.name)),
            l,
            kappa,
            sigma: r.c_s.div(cap),
            eta,
            t_ign: r.ignition,
            emit: r.emit,
            t0: r.t0,
            solid_when_extinguished: r.solid_when_extinguished,
            nx,
            ny,
            cells: r.cells.clone(),
            lookup,
            nbr,
            init_fuel: r.fuel,
            init_temp: init_temps(r),
            g_ref,
            path,
            rest: Pose {
                x: ox.add(g_ref.0),
                y: oy.add(g_ref.1),
                cos: N::ONE,
                sin: N::ZERO,
            },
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

/// Each cell's starting temperature: `hot` inside its box (by the cell's centre), else `temp`.
fn init_temps<N: Real>(r: &FuelRegion<N>) -> Vec<N> {
    let Some((rect, t)) = &r.hot else {
        return vec![r.temp; r.cells.len()];
    };
    let (l, (ox, oy)) = (r.cell, r.origin);
    let half = l.mul_ratio(1, 2);
    r.cells
        .iter()
        .map(|&(x, y)| {
            let cx = ox.add(l.mul_ratio(x as i64, 1)).add(half);
            let cy = oy.add(l.mul_ratio(y as i64, 1)).add(half);
            let inside =
                cx >= rect.x_min && cx <= rect.x_max && cy >= rect.y_min && cy <= rect.y_max;
            if inside {
                *t
            } else {
                r.temp
            }
        })
        .collect()
}

/// The explicit update of eq. (14) is stable (no cell overshoots its neighbours) only while
/// 4 κ + 4 η <= 1; beyond, the scene is refused rather than oscillate.
fn check_stable<N: Real>(
    file: &str,
    r: &FuelRegion<N>,
    kappa: N,
    eta: N,
) -> Result<(), SceneError> {
    let four = kappa.add(eta).mul_ratio(4, 1);
    if four <= N::ONE {
        return Ok(());
    }
    Err(SceneError {
        file: file.to_string(),
        line: r.loc.line,
        col: r.loc.col,
        key: format!("{}.lambda", r.key),
        msg: format!(
            "eq. (14) is unstable here: 4 (lambda dt / (c_v L^2) + h dt / (c_v L)) = {:.3} > 1; lower lambda, h or dt, or raise c_v or cell",
            four.to_f64()
        ),
    })
}
