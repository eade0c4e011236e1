//! The vortex field (SPEC 2): the sum of Rankine vortices (eq. (1)) plus the laminar wind.

mod rankine;
mod rankine_avx512;
pub mod sampled;

pub use rankine::{rankine, FieldView};
pub use sampled::SampledField;

use crate::num::Real;
use crate::path;
use crate::scene::params::WindP;

/// The laminar component at a step (constant, or keyframed in time).
pub fn wind_at<N: Real>(wind: &Option<WindP<N>>, step: u64) -> (N, N) {
    match wind {
        None => (N::ZERO, N::ZERO),
        Some(w) => path::at(&w.keys, step).unwrap_or((w.vx, w.vy)),
    }
}
