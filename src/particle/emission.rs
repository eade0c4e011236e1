//! Sources (SPEC 3.1): each emits `rate` particles a step at temperature T0, at its point
//! (with a uniform square jitter of half-width `jitter`) or uniformly in its box. A source
//! on a path moves its point (or its box's centre) along the path. Each source draws from its
//! own random stream.

use crate::num::Real;
use crate::path;
use crate::scene::params::{Params, SourceShapeP};
use crate::state::World;

/// Emits this step's particles; returns how many.
pub fn emit<N: Real>(w: &mut World<N>, p: &Params<N>) -> u32 {
    let mut n = 0;
    let two = N::from_int(2);
    for (si, s) in p.sources.iter().enumerate() {
        let at = path::at(&s.path, w.step);
        for _ in 0..s.rate {
            let rng = &mut w.source_rngs[si];
            let (x, y) = match s.shape {
                SourceShapeP::Point { x, y, jitter } => {
                    let (x, y) = at.unwrap_or((x, y));
                    if jitter.is_zero() {
                        (x, y)
                    } else {
                        let j2 = jitter.mul(two);
                        let jx = rng.unit::<N>().mul(j2).sub(jitter);
                        let jy = rng.unit::<N>().mul(j2).sub(jitter);
                        (x.add(jx), y.add(jy))
                    }
                }
                SourceShapeP::Box { x0, y0, x1, y1 } => {
                    let (dx, dy) = match at {
                        Some((cx, cy)) => (
                            cx.sub(x0.add(x1).mul_ratio(1, 2)),
                            cy.sub(y0.add(y1).mul_ratio(1, 2)),
                        ),
                        None => (N::ZERO, N::ZERO),
                    };
                    (rng.range(x0, x1).add(dx), rng.range(y0, y1).add(dy))
                }
            };
            let id = w.next_particle_id;
            w.next_particle_id += 1;
            w.particles.push(id, s.kind, x, y, s.t0);
            n += 1;
        }
    }
    n
}
