//! kaen (火炎, "flame"): a deterministic, fixed-point workbench for the particle-and-vortex
//! field simulation of flames and smoke by Takahashi, Muraoka and Chiba.
//!
//! See ARCHITECTURE.md for the bird's-eye view and the invariants.

pub mod accuracy;
pub mod clock;
pub mod domain;
pub mod field;
pub mod fuel;
pub mod grid;
pub mod hash;
pub mod input;
pub mod num;
pub mod obstacle;
pub mod particle;
pub mod path;
pub mod render;
pub mod rng;
#[cfg(feature = "output")]
pub mod run;
pub mod scene;
pub mod skip;
pub mod state;
pub mod step;
pub mod vortex;

/// The git commit the binary was built from ("unknown" outside a git checkout).
pub const GIT_COMMIT: &str = env!("KAEN_GIT_COMMIT");
/// `kaen --version`: the crate's version and the commit.
pub const VERSION_LONG: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("KAEN_GIT_COMMIT"),
    ")"
);
/// The rules hash of checkpoints: the simulation's sources and the locked dependencies
/// (`build.rs`); a checkpoint resumes only under the same rules hash.
pub const RULES_HASH: &str = env!("KAEN_RULES_HASH");
