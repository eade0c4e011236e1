//! What a frame is drawn from: the world after a step and the scene's geometry at that step
//! (obstacles and fuel regions where they are, the wind). The renderer reads this, never the
//! engine, and writes nothing back.

use crate::domain::Domain;
use crate::fuel::geometry::Pose;
use crate::fuel::FuelP;
use crate::num::Real;
use crate::obstacle::Shape;
use crate::scene::params::Params;
use crate::state::World;

pub struct Snapshot<'a, N: Real> {
    pub world: &'a World<N>,
    pub domain: &'a Domain<N>,
    /// The obstacles at this step.
    pub shapes: Vec<Shape<N>>,
    pub fuels: &'a [FuelP<N>],
    /// Each fuel region's pose at this step.
    pub poses: Vec<Pose<N>>,
    /// The laminar wind at this step.
    pub wind: (N, N),
}

impl<'a, N: Real> Snapshot<'a, N> {
    /// The world as it stands, with the bodies placed at its step.
    pub fn of(world: &'a World<N>, p: &'a Params<N>) -> Snapshot<'a, N> {
        let step = world.step;
        Snapshot {
            world,
            domain: &p.domain,
            shapes: crate::step::bodies::obstacles_at(p, step),
            fuels: &p.fuels,
            poses: p.fuels.iter().map(|f| f.pose_at(step)).collect(),
            wind: crate::field::wind_at(&p.wind, step),
        }
    }
}
