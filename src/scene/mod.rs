//! Scene files: what a run simulates, read from TOML and checked once, at load time.
//!
//! `raw` mirrors the file (every value with its span), `load` checks it and produces a
//! [`Scene`] whose numbers are exact [`Decimal`]s tagged with their key and place in the file;
//! `params` turns them into the simulation's number type, so a value that the chosen format
//! cannot hold is reported at its line like any other error. The format is documented in
//! `docs/scene-format.md`.

pub mod error;
mod load;
pub mod params;
mod raw;

pub use error::{Loc, SceneError};
pub use load::{load_file, load_str, MAX_STEPS, MAX_SUBSTEPS};

use crate::num::{Decimal, Numeric};

/// A checked scene value: exact, with its key and place for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Val {
    pub d: Decimal,
    pub key: String,
    pub loc: Loc,
}

impl Val {
    /// A value the scene did not give (a default): its place is the top of the file.
    pub fn default_of(key: &str, d: Decimal) -> Val {
        Val {
            d,
            key: key.to_string(),
            loc: Loc { line: 1, col: 1 },
        }
    }
    pub fn is_zero(&self) -> bool {
        self.d.is_zero()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rect {
    pub x_min: Val,
    pub y_min: Val,
    pub x_max: Val,
    pub y_max: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file it came from (for messages).
    pub file: String,
    pub name: String,
    pub seed: u64,
    pub numeric: Numeric,
    pub steps: u64,
    pub dt: Val,
    /// Motion substeps per step (SPEC open; 1 = the paper's scheme): see `step`.
    pub substeps: u32,
    pub width: Val,
    pub height: Val,
    pub wind: Option<Wind>,
    pub random_vortices: Option<RandomVortices>,
    pub scripted_vortices: Vec<ScriptedVortex>,
    /// Whether vortex centres feel the particles' buoyancy (SPEC 2.5, f_v).
    pub vortex_buoyancy: bool,
    pub particles: ParticleConsts,
    pub sources: Vec<Source>,
    pub obstacles: Vec<Obstacle>,
    /// Keyframes (step, x, y) of each obstacle's centre, parallel to `obstacles` (empty:
    /// the obstacle does not move).
    pub obstacle_paths: Vec<Vec<(u64, Val, Val)>>,
    pub fuels: Vec<FuelRegion>,
    pub output: OutputOpts,
    /// Approximations that trade accuracy for time (all off unless the scene asks).
    pub approx: Approximations,
    /// Pictures, if the scene asks for them.
    pub render: Option<crate::render::RenderOpts>,
}

/// The `[approximations]` table: each is off (`None`) unless given. See docs/accuracy.md.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Approximations {
    /// Cut each vortex's 1/r tail beyond this many radii.
    pub tail_cutoff: Option<i64>,
    /// Kernel tables of 2^bits cells.
    pub kernel_table_bits: Option<u32>,
    /// The field sampled on a grid of this many nodes per unit length.
    pub field_grid: Option<i64>,
}

impl Approximations {
    /// "none", or the approximations in force, for `--explain` and messages.
    pub fn describe(&self) -> String {
        let mut v = Vec::new();
        if let Some(c) = self.tail_cutoff {
            v.push(format!("vortex tail cut off beyond {c} R"));
        }
        if let Some(b) = self.kernel_table_bits {
            v.push(format!("kernel tables of 2^{b} cells"));
        }
        if let Some(n) = self.field_grid {
            v.push(format!("field sampled on a 1/{n} grid"));
        }
        if v.is_empty() {
            "none".into()
        } else {
            v.join(", ")
        }
    }
}

/// A fuel region (SPEC 4 and 7): square cells of side `cell` on a grid, kept as a graph
/// (cells and their 4-neighbour adjacency) so that it can move along a path.
#[derive(Clone, Debug, PartialEq)]
pub struct FuelRegion {
    pub name: String,
    /// The key of the region's table, and its place, for messages.
    pub key: String,
    pub loc: Loc,
    pub cell: Val,
    pub fuel: u32,
    pub temp: Val,
    pub ignition: Val,
    pub c_s: Val,
    pub h: Val,
    pub lambda: Val,
    pub c_v: Val,
    pub emit: u32,
    pub t0: Val,
    pub solid_when_extinguished: bool,
    /// World position of the grid's corner (0, 0) at the start.
    pub origin: (Val, Val),
    pub nx: u32,
    pub ny: u32,
    /// Grid coordinates (ix, iy) of the cells, iy counted from the bottom, in row order.
    pub cells: Vec<(u32, u32)>,
    /// Cells whose centre lies in the box start at this temperature.
    pub hot: Option<(Rect, Val)>,
    /// Keyframes (step, x, y, angle in degrees) of the region's centre and rotation.
    pub path: Vec<(u64, Val, Val, Val)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Wind {
    pub vx: Val,
    pub vy: Val,
    /// Keyframes (step, vx, vy), strictly increasing in step; linear in between.
    pub keys: Vec<(u64, Val, Val)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RandomVortices {
    /// Mean births per unit of simulated time.
    pub rate: Val,
    pub radius_min: Val,
    pub radius_max: Val,
    /// The exponent p of n(R) = N R^p, eq. (2).
    pub size_exponent: Val,
    pub v_max_min: Val,
    pub v_max_max: Val,
    /// Tc in steps (round(Tc / dt), at least 1).
    pub growth_steps: u64,
    pub decay_speed: Val,
    pub death_speed: Val,
    pub region: Rect,
}

#[derive(Clone, Debug, PartialEq)]
pub enum VortexMode {
    /// Constant radius and speed for ever.
    Fixed { v_r: Val },
    /// Growth, decay and death like a random vortex.
    Life {
        v_max: Val,
        growth_steps: u64,
        decay_speed: Val,
        death_speed: Val,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScriptedVortex {
    pub x: Val,
    pub y: Val,
    pub radius: Val,
    pub sign: i8,
    pub mode: VortexMode,
    pub start_step: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ParticleConsts {
    pub alpha: Val,
    pub beta: Val,
    pub d: Val,
    pub h: Val,
    pub s: Val,
    pub d1: Val,
    pub flame_death_temp: Option<Val>,
    /// Lifetime in steps.
    pub flame_lifetime_steps: Option<u64>,
    /// Rule (3)': flames below this temperature become smoke (instead of dying).
    pub smoke_temp: Option<Val>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Flame = 0,
    Smoke = 1,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Flame => "flame",
            Kind::Smoke => "smoke",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum SourceShape {
    Point { x: Val, y: Val, jitter: Val },
    Box(Rect),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    pub name: String,
    pub kind: Kind,
    pub rate: u32,
    pub t0: Val,
    pub shape: SourceShape,
    /// Keyframes (step, x, y) of the source's reference point; the shape moves with it.
    pub path: Vec<(u64, Val, Val)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    Box(Rect),
    Circle { x: Val, y: Val, radius: Val },
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Trace {
    None,
    All,
    Ids(Vec<u64>),
}

impl Trace {
    pub fn wants(&self, id: u64) -> bool {
        match self {
            Trace::None => false,
            Trace::All => true,
            Trace::Ids(v) => v.binary_search(&id).is_ok(),
        }
    }
    pub fn is_none(&self) -> bool {
        matches!(self, Trace::None)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct OutputOpts {
    pub radius_bins: u32,
    pub radius_edges: Option<Vec<Val>>,
    pub trace_particles: Trace,
    pub trace_vortices: Trace,
    pub temp_bins: u32,
    /// Steps between rows of fuel.csv.
    pub fuel_every: u32,
}
