//! The simulation domain: the box [0, width] x [0, height]. Particles and vortex centres
//! that leave it leave the simulation; a point on its edge is inside.

use crate::input::{Check, SceneError, Tab, Val};
use crate::num::Real;

crate::section! {
    /// `[domain]`.
    pub struct Domain<V> {
        pub width: V,
        pub height: V,
    }
}

impl Domain<Val> {
    /// `[domain]`: both sides required, positive.
    pub fn load(t: &Tab) -> Result<Domain<Val>, SceneError> {
        Ok(Domain {
            width: t.num("width", Check::Positive)?,
            height: t.num("height", Check::Positive)?,
        })
    }
}

impl<N: Real> Domain<N> {
    /// Whether (x, y) lies in the closed box: 0 <= x <= width and 0 <= y <= height.
    #[inline]
    pub fn contains(&self, x: N, y: N) -> bool {
        x >= N::ZERO && y >= N::ZERO && x <= self.width && y <= self.height
    }
}
