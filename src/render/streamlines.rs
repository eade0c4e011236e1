//! Unit streamlines (docs/method.md §5): the segment u0 -> u1 that each particle travelled in a step,
//! its length L and its temperature T_p at u1, and the intensity
//!
//! `ic = 65535 * min(1, T_p / t_ref) * l_ref / (l_ref + L)`
//!
//! which grows with T_p and falls with L (fast particles are dimmer); L and l_ref in pixels.

use super::{RenderOpts, SUB};
use crate::num::Real;
use crate::scene::Kind;
use crate::state::Particles;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    pub a: (i64, i64),
    pub b: (i64, i64),
    pub ic: u32,
    pub smoke: bool,
}

/// World to Q8 pixels, row 0 at the top, in the run's number type.
#[derive(Clone, Copy, Debug)]
pub struct ToPixels<N: Real> {
    pub scale: N,
    pub height: N,
}

impl<N: Real> ToPixels<N> {
    pub fn new(px_width: u32, width: N, height: N) -> Self {
        ToPixels {
            scale: N::from_int(px_width as i64).div(width),
            height,
        }
    }
    #[inline]
    pub fn q8(&self, x: N, y: N) -> (i64, i64) {
        (
            q8_of(x.mul(self.scale)),
            q8_of(self.height.sub(y).mul(self.scale)),
        )
    }

    /// A length in Q8 pixels.
    pub fn len_q8(&self, l: N) -> i64 {
        q8_of(l.mul(self.scale))
    }
}

/// A pixel value in Q8 from its integer and fractional parts (multiplying by 256 first would
/// overflow a 16-bit format beyond 128 pixels).
#[inline]
fn q8_of<N: Real>(v: N) -> i64 {
    let whole = v.floor_i64();
    let frac = v.sub(N::from_int(whole));
    whole * SUB + frac.mul_ratio(SUB, 1).floor_i64()
}

impl<N: Real> ToPixels<N> {}

/// The intensity of a streamline (see the module docs).
pub fn intensity<N: Real>(temp: N, t_ref: N, len_q8: i64, l_ref_q8: i64) -> u32 {
    let tf = temp
        .div(t_ref)
        .max(N::ZERO)
        .min(N::ONE)
        .mul_ratio(65535, 1)
        .floor_i64()
        .max(0);
    let l_ref = l_ref_q8.max(1);
    (tf * l_ref / (l_ref + len_q8.max(0))) as u32
}

/// The positions before a step, by id (ids are sorted, so a merge joins them after it).
pub fn positions<N: Real>(ps: &Particles<N>, out: &mut Vec<(u64, N, N)>) {
    out.clear();
    out.extend((0..ps.len()).map(|i| (ps.id[i], ps.x[i], ps.y[i])));
}

/// The step's segments of the particles present before and after it.
pub fn segments<N: Real>(
    before: &[(u64, N, N)],
    after: &Particles<N>,
    px: &ToPixels<N>,
    t_ref: (N, N),
    o: &RenderOpts,
    out: &mut Vec<Segment>,
) {
    out.clear();
    let mut j = 0;
    for i in 0..after.len() {
        let id = after.id[i];
        while j < before.len() && before[j].0 < id {
            j += 1;
        }
        if j >= before.len() || before[j].0 != id {
            continue; // born this step: no path yet
        }
        let a = px.q8(before[j].1, before[j].2);
        let b = px.q8(after.x[i], after.y[i]);
        let (dx, dy) = ((b.0 - a.0) as i128, (b.1 - a.1) as i128);
        let len = ((dx * dx + dy * dy) as u128).isqrt() as i64;
        let smoke = after.kind[i] == Kind::Smoke;
        let t = if smoke { t_ref.1 } else { t_ref.0 };
        out.push(Segment {
            a,
            b,
            ic: intensity(after.temp[i], t, len, o.l_ref),
            smoke,
        });
    }
}
