//! Scene files: what a run simulates, read from TOML and checked once, at load time.
//!
//! `load` reads the file's top-level keys and hands each section to the loader of the rule
//! that owns it (`[particles]` to `particle`, `[[fuel]]` to `fuel::region`, ...): each section
//! is one struct generic over its value type, declared in its rule's module. The checked
//! [`Scene`] holds them with exact [`Decimal`](crate::num::Decimal)s tagged with their key and place in the file
//! (`Val`); `params` converts them once into the simulation's number type, so a value that
//! the chosen format cannot hold is reported at its line like any other error. The format
//! is documented in `docs/scene-format.md`.

pub mod approx;
pub mod budget;
mod load;
pub mod output;
pub mod params;

pub use crate::input::error;
pub use crate::input::{Loc, Rect, SceneError, Val};
pub use crate::state::Kind;
pub use approx::Approximations;
pub use load::{
    keys_read, load_file, load_file_with, load_str, load_str_with, MAX_STEPS, MAX_SUBSTEPS,
};
pub use output::{OutputOpts, Trace};

use crate::domain::Domain;
use crate::field::Wind;
use crate::fuel::FuelRegion;
use crate::num::Numeric;
use crate::obstacle::Obstacle;
use crate::particle::emission::Source;
use crate::particle::ParticleConsts;
use crate::render::RenderOpts;
use crate::vortex::VortexConsts;

/// A checked scene: every section as its rule declares it, in exact decimals.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Scene {
    /// The file it came from (for messages).
    pub file: String,
    pub name: String,
    pub seed: u64,
    pub numeric: Numeric,
    pub steps: u64,
    pub dt: Val,
    /// Motion substeps per step (1 = the paper's scheme): see `clock`.
    pub substeps: u32,
    pub domain: Domain<Val>,
    pub wind: Option<Wind<Val>>,
    pub vortices: VortexConsts<Val>,
    pub particles: ParticleConsts<Val>,
    pub sources: Vec<Source<Val>>,
    pub obstacles: Vec<Obstacle<Val>>,
    pub fuels: Vec<FuelRegion<Val>>,
    pub output: OutputOpts<Val>,
    /// Approximations that trade accuracy for time (all off unless the scene asks).
    pub approx: Approximations,
    /// Pictures, if the scene asks for them.
    pub render: Option<RenderOpts>,
    /// Where each source's `rate` is in the file (for the bound of [`budget`]).
    #[serde(skip)]
    pub rate_locs: budget::RateLocs,
    /// The most live particles (and vortices) the scene may reach: `--max-particles`.
    #[serde(skip)]
    pub max_particles: u64,
    /// The `--set` overrides, and the line of the scene's text where the first is (their
    /// messages are placed at them: [`crate::input::set::locate`]).
    #[serde(skip)]
    pub sets: Vec<String>,
    #[serde(skip)]
    pub set_first_line: usize,
}

impl Scene {
    /// A message about a value of the scene, placed at its `--set` when it came from one.
    pub fn locate(&self, e: SceneError) -> SceneError {
        crate::input::set::locate(e, self.set_first_line, &self.sets)
    }
}
