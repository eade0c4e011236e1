//! Unit streamlines (docs/method.md §5): the segment u0 -> u1 that each particle travelled in a step,
//! its length L and its temperature T_p at u1, and the intensity
//!
//! `ic = 65535 * min(1, T_p / t_ref) * l_ref / (l_ref + L)`
//!
//! which grows with T_p and falls with L (fast particles are dimmer); L and l_ref in pixels.

use super::{RenderOpts, SUB};
use crate::num::Real;
use crate::num::{exact, Decimal};
use crate::scene::Kind;
use crate::state::Particles;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    pub a: (i64, i64),
    pub b: (i64, i64),
    pub ic: u32,
    pub smoke: bool,
}

/// World to Q8 pixels, row 0 at the top: each coordinate's exact value times the exact
/// scale (pixels per unit, from the domain's decimal width), floored. Integer arithmetic of
/// its own, so a position gives the same pixel in every number format.
#[derive(Clone, Copy, Debug)]
pub struct ToPixels {
    /// Q8 pixels per unit: `per_num / per_den`.
    per_num: i128,
    per_den: i128,
    /// The domain's height times `per_num`, over `per_den`: y = height is pixel row 0.
    height: Decimal,
    /// The domain's width, for pixel centres back in the world.
    width: Decimal,
    px_width: i64,
}

impl ToPixels {
    /// The mapping of a frame `px_width` pixels across a domain of this size.
    pub fn new(px_width: u32, width: Decimal, height: Decimal) -> ToPixels {
        ToPixels {
            per_num: SUB as i128 * px_width as i128 * 10i128.pow(width.scale),
            per_den: width.mant.max(1),
            height,
            width,
            px_width: px_width as i64,
        }
    }

    #[inline]
    pub fn q8<N: Real>(&self, x: N, y: N) -> (i64, i64) {
        let hs = 10i128.pow(self.height.scale);
        // (height - y) * per: height = hm / 10^hs, over a common denominator.
        let a = self.height.mant * self.per_num;
        let b = -self.per_num * hs;
        (
            x.floor_affine(0, self.per_num, self.per_den),
            y.floor_affine(a, b, self.per_den * hs),
        )
    }

    /// A length in Q8 pixels.
    pub fn len_q8<N: Real>(&self, l: N) -> i64 {
        l.floor_affine(0, self.per_num, self.per_den)
    }

    /// The world point at the centre of pixel (x, y), rounded once to `N`.
    pub fn centre<N: Real>(&self, x: i64, y: i64) -> (N, N) {
        let (w, h) = (self.width, self.height);
        let (ws, hs) = (10i128.pow(w.scale), 10i128.pow(h.scale));
        // x_w = (2x + 1) width / (2 px); y_w = height - (2y + 1) width / (2 px).
        let den = 2 * self.px_width as i128 * ws;
        let qx = exact::Q::new((((2 * x + 1) as i128) * w.mant).into(), den.into());
        let qy = exact::Q::new(h.mant.into(), hs.into())
            - exact::Q::new((((2 * y + 1) as i128) * w.mant).into(), den.into());
        (
            N::from_rational(&qx).unwrap_or(N::ZERO),
            N::from_rational(&qy).unwrap_or(N::ZERO),
        )
    }
}

/// The temperature part of the intensity, `65535 min(1, T / t_ref)` (0 for T <= 0), from
/// T's exact value: integer arithmetic of its own, the same in every format.
#[derive(Clone, Copy, Debug)]
pub struct Heat {
    /// 65535 10^s / mant of t_ref.
    num: i128,
    den: i128,
}

impl Heat {
    pub fn new(t_ref: Decimal) -> Heat {
        Heat {
            num: 65535 * 10i128.pow(t_ref.scale),
            den: t_ref.mant.max(1),
        }
    }

    #[inline]
    pub fn of<N: Real>(&self, temp: N) -> i64 {
        temp.floor_affine(0, self.num, self.den).clamp(0, 65535)
    }
}

/// The intensity of a streamline (see the module docs).
pub fn intensity(heat: i64, len_q8: i64, l_ref_q8: i64) -> u32 {
    let l_ref = l_ref_q8.max(1);
    (heat * l_ref / (l_ref + len_q8.max(0))) as u32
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
    px: &ToPixels,
    heat: (Heat, Heat),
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
        let h = if smoke { heat.1 } else { heat.0 };
        out.push(Segment {
            a,
            b,
            ic: intensity(h.of(after.temp[i]), len, o.l_ref),
            smoke,
        });
    }
}
