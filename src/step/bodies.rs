//! Where the solid bodies are during a step (obstacles and fuel regions, at its start and at
//! its end), and a point resolved against all of them.

use crate::fuel::collide::Hit;
use crate::fuel::geometry::Pose;
use crate::fuel::{self as fuelmod, FuelState};
use crate::num::Real;
use crate::obstacle::{self, Shape};
use crate::scene::params::Params;

/// The bodies at the start and at the end of the step.
#[derive(Clone, Debug)]
pub struct Bodies<N: Real> {
    pub shapes_old: Vec<Shape<N>>,
    pub shapes_new: Vec<Shape<N>>,
    pub poses_old: Vec<Pose<N>>,
    pub poses_new: Vec<Pose<N>>,
}

impl<N: Real> Bodies<N> {
    /// The bodies where the scene starts them (and where those that never move stay).
    pub fn at_start(p: &Params<N>) -> Bodies<N> {
        let poses: Vec<Pose<N>> = p.fuels.iter().map(|f| f.pose_at(0)).collect();
        Bodies {
            shapes_old: p.obstacles.clone(),
            shapes_new: p.obstacles.clone(),
            poses_old: poses.clone(),
            poses_new: poses,
        }
    }
}

/// The obstacles where they are at `step`.
pub fn obstacles_at<N: Real>(p: &Params<N>, step: u64) -> Vec<Shape<N>> {
    (0..p.obstacles.len())
        .map(|k| obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], step))
        .collect()
}

/// Places the moving bodies at the start (`step`) and the end of the step.
pub fn place<N: Real>(p: &Params<N>, step: u64, b: &mut Bodies<N>) {
    if p.obstacle_paths.iter().any(|k| !k.is_empty()) {
        for k in 0..p.obstacles.len() {
            b.shapes_old[k] = obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], step);
            b.shapes_new[k] = obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], step + 1);
        }
    }
    for (r, f) in p.fuels.iter().enumerate() {
        if f.moves() {
            b.poses_old[r] = f.pose_at(step);
            b.poses_new[r] = f.pose_at(step + 1);
        }
    }
}

/// Everything a point can collide with in this step.
pub struct Solids<'a, N: Real> {
    p: &'a Params<N>,
    fuels: &'a [FuelState<N>],
    b: &'a Bodies<N>,
}

/// Σ T_p of the flame particles that hit each cell, per region.
pub type Hits<N> = Vec<Vec<<N as Real>::Acc>>;

impl<'a, N: Real> Solids<'a, N> {
    pub fn new(p: &'a Params<N>, fuels: &'a [FuelState<N>], b: &'a Bodies<N>) -> Self {
        Solids { p, fuels, b }
    }

    /// No obstacles and no fuel regions.
    pub fn none(&self) -> bool {
        self.p.obstacles.is_empty() && self.p.fuels.is_empty()
    }

    /// Resolves a point against the obstacles and the solid fuel cells, a few rounds, since
    /// leaving one may put it into another. `heat`, for a flame particle, collects its
    /// temperature into the cell it hits (one hit a step heats a cell). Returns false if
    /// the point is trapped.
    pub fn resolve(
        &self,
        x: &mut N,
        y: &mut N,
        mut v: Option<(&mut N, &mut N)>,
        prev: (N, N),
        mut heat: Option<(&mut Hits<N>, N)>,
    ) -> bool {
        let (p, b) = (self.p, self.b);
        for _ in 0..3 {
            if !b.shapes_new.is_empty() {
                let vv = v.as_mut().map(|(a, c)| (&mut **a, &mut **c));
                if !obstacle::collide(&b.shapes_old, &b.shapes_new, x, y, vv, prev, p.motion.dt) {
                    return false;
                }
            }
            let mut hit = false;
            for (r, f) in p.fuels.iter().enumerate() {
                let vv = v.as_mut().map(|(a, c)| (&mut **a, &mut **c));
                let (po, pn) = (&b.poses_old[r], &b.poses_new[r]);
                match fuelmod::collide::collide(
                    f,
                    &self.fuels[r],
                    po,
                    pn,
                    x,
                    y,
                    vv,
                    prev,
                    p.motion.dt,
                ) {
                    Hit::Clear => {}
                    Hit::Cell(c) => {
                        hit = true;
                        if let Some((hits, t)) = heat.as_mut() {
                            let a = &mut hits[r][c as usize];
                            *a = N::acc_add(*a, *t);
                        }
                        heat = None;
                    }
                    Hit::Trapped => return false,
                }
            }
            if !hit {
                break;
            }
        }
        !self.inside(*x, *y)
    }

    /// Whether a point lies inside a solid fuel cell or an obstacle at the step's end.
    fn inside(&self, x: N, y: N) -> bool {
        let (p, b) = (self.p, self.b);
        let in_fuel = p
            .fuels
            .iter()
            .enumerate()
            .any(|(r, f)| fuelmod::collide::inside(f, &self.fuels[r], &b.poses_new[r], x, y));
        in_fuel || obstacle::inside_any(&b.shapes_new, x, y)
    }
}
