//! Burning cells are sources (docs/method.md §4.3, rule (4)): each emits up to `emit` flame particles a
//! step at temperature T0 and loses one unit of fuel for each. A particle starts just outside
//! a random exposed side of its cell (a side without a solid neighbour), at a random place
//! along it; a burning cell with no exposed side has no air to burn in and emits nothing.

use super::geometry::Pose;
use super::{CellState, FuelP, FuelState};
use crate::num::Real;
use crate::rng::Stream;
use crate::scene::Kind;
use crate::state::Particles;

/// Emits this step's particles of one region; returns how many.
pub fn emit<N: Real>(
    p: &FuelP<N>,
    s: &mut FuelState<N>,
    pose: &Pose<N>,
    rng: &mut Stream,
    ps: &mut Particles<N>,
    next_id: &mut u64,
) -> u32 {
    let mut total = 0;
    let eps = p.l.mul_ratio(1, 32);
    for i in 0..p.cells.len() {
        if s.state(p, i) != CellState::Burning {
            continue;
        }
        let mut sides = [0usize; 4];
        let mut n_sides = 0;
        for (d, &j) in p.nbr[i].iter().enumerate() {
            if !s.solid(p, j) {
                sides[n_sides] = d;
                n_sides += 1;
            }
        }
        if n_sides == 0 {
            continue;
        }
        let n = p.emit.min(s.fuel[i]);
        let (cx, cy) = p.corner(i);
        for _ in 0..n {
            let d = sides[rng.below(n_sides as u64) as usize];
            let along = rng.unit::<N>().mul(p.l);
            let (gx, gy) = match d {
                0 => (cx.sub(eps), cy.add(along)),
                1 => (cx.add(p.l).add(eps), cy.add(along)),
                2 => (cx.add(along), cy.sub(eps)),
                _ => (cx.add(along), cy.add(p.l).add(eps)),
            };
            let (x, y) = pose.to_world(p.g_ref, gx, gy);
            ps.push(*next_id, Kind::Flame, x, y, p.t0);
            *next_id += 1;
        }
        s.fuel[i] -= n;
        total += n;
    }
    total
}
