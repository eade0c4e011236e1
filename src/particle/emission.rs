//! Sources (docs/method.md §3.1): each emits `rate` particles a step at temperature T0, at its point
//! (with a uniform square jitter of half-width `jitter`) or uniformly in its box. A source
//! on a path moves its point (or its box's centre) along the path. Each source draws from its
//! own random stream.

use crate::input::{Check, Conv, Convert, Rect, SceneError, Tab, Val};
use crate::num::Real;
use crate::path;
use crate::state::{Kind, World};

/// The most particles a source may emit a step.
pub const MAX_RATE_PER_STEP: i64 = 1_000_000;

/// Where a source emits.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum SourceShape<V> {
    /// At (x, y), with a uniform square jitter of half-width `jitter`.
    Point { x: V, y: V, jitter: V },
    /// Uniformly in a box.
    Box(Rect<V>),
}

impl Convert for SourceShape<Val> {
    type In<N: Real> = SourceShape<N>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<SourceShape<N>, SceneError> {
        Ok(match self {
            SourceShape::Point { x, y, jitter } => SourceShape::Point {
                x: x.convert(cv)?,
                y: y.convert(cv)?,
                jitter: jitter.convert(cv)?,
            },
            SourceShape::Box(r) => SourceShape::Box(r.convert(cv)?),
        })
    }
}

impl Convert for Kind {
    type In<N: Real> = Kind;
    fn convert<N: Real>(&self, _: &Conv<'_>) -> Result<Kind, SceneError> {
        Ok(*self)
    }
}

crate::section! {
    /// `[[source]]`: emits `rate` particles a step at `T0` (paper §2.2 (1)).
    pub struct Source<V> {
        /// Names its random stream (default `source<i>`).
        pub name: String,
        pub kind: Kind,
        pub rate: u32,
        pub t0: V,
        pub shape: SourceShape<V>,
        /// Keyframes (step, x, y) of the source's reference point; the shape moves with it.
        pub path: Vec<(u64, V, V)>,
    }
}

impl Source<Val> {
    /// `[[source]]` number `i`.
    pub fn load(t: &Tab, i: usize, dt: &Val) -> Result<Self, SceneError> {
        let kind = match t.opt_str("kind")? {
            None => Kind::Flame,
            Some((k, at)) => Kind::by_name(&k).ok_or_else(|| {
                let msg = format!("unknown particle kind `{k}` (flame or smoke)");
                t.doc().err_at(at, &t.key("kind"), msg)
            })?,
        };
        let (shape, at) = t.str("shape")?;
        let shape = match shape.as_str() {
            "point" => SourceShape::Point {
                x: t.num("x", Check::Any)?,
                y: t.num("y", Check::Any)?,
                jitter: t.num_or("jitter", "0", Check::NonNegative)?,
            },
            "box" => SourceShape::Box(t.rect()?),
            other => {
                let msg = format!("unknown source shape `{other}` (point or box)");
                return Err(t.doc().err_at(at, &t.key("shape"), msg));
            }
        };
        Ok(Source {
            name: match t.opt_str("name")? {
                Some((n, _)) => n,
                None => format!("source{i}"),
            },
            kind,
            rate: t.int("rate", 0, MAX_RATE_PER_STEP)? as u32,
            t0: t.num("T0", Check::NonNegative)?,
            shape,
            path: t.keyframes("path", ("x", "y"), dt, Check::Any)?,
        })
    }
}

/// Emits this step's particles; returns how many.
pub fn emit<N: Real>(w: &mut World<N>, sources: &[Source<N>]) -> u32 {
    let mut n = 0;
    let two = N::from_int(2);
    for (si, s) in sources.iter().enumerate() {
        let at = path::at(&s.path, w.step);
        for _ in 0..s.rate {
            let rng = &mut w.source_rngs[si];
            let (x, y) = match s.shape {
                SourceShape::Point { x, y, jitter } => {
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
                SourceShape::Box(Rect {
                    x_min: x0,
                    y_min: y0,
                    x_max: x1,
                    y_max: y1,
                }) => {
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
