//! The Rankine sums of `rankine_avx512` written once over the portable lanes
//! ([`crate::num::simd::L8`]) for AVX2 and NEON: the same rules per lane on the raw bits
//! (offsets in i64, the rounded squares, the core's bounds, `num::recip`'s tail quotient,
//! products rounded with ties away from zero, wrapping sums) and the same hand-back to the
//! scalar rules where a lane would saturate. See `rankine_avx512` for each rule's reasons.

use super::rankine_avx512::{BySign, Wide};
use crate::num::recip::{SEED_DROP, SEED_FROM_DN};
use crate::num::simd::{load_from, L8};
use std::ops::Range;

/// `SEED_FROM_DN[i] + SEED_DROP[i] 2^32` at 32 + i: both entries of a segment (the seed
/// from the whole dn, whose entries lie in [2^31, 2^32) read unsigned, hence the `as u32`;
/// and the drop, below 2^31), indexed by the top six bits of the normalised n2 (whose top
/// bit is set, so the first 32 entries are never read for a pair outside a core).
const SEEDS: [i64; 64] = {
    let mut t = [0i64; 64];
    let mut i = 0;
    while i < 32 {
        t[32 + i] = SEED_FROM_DN[i] as u32 as i64 | (SEED_DROP[i] as i64) << 32;
        i += 1;
    }
    t
};

/// `num::recip::tail_quotient` per lane (g <= 2^31, d in [2^(F-1), 2^(2F+13)) outside a
/// core), and the lanes whose k reaches 2^31. Lanes outside [2^`lz_low`, 2^(`lz_low` + 32))
/// (some in a core) give garbage, which callers mask out.
#[inline(always)]
pub(crate) fn tail_quotient<S: L8>(
    s: S,
    g: S::V,
    sh_base: S::V,
    lz_low: u32,
    d: S::V,
) -> (S::V, S::M) {
    tail_finish(s, g, sh_base, tail_seed(s, lz_low, d))
}

/// What `tail_seed` hands to `tail_finish`: lz and dn of `num::recip`, and the seed v0 in
/// each low dword (the upper dwords are not v0's: only the low ones are read).
#[derive(Clone, Copy)]
pub(crate) struct Seeded<V> {
    lz: V,
    dn: V,
    v0: V,
}

/// The first half of `tail_quotient`, which needs only d: the normalisation and the seed
/// (steps 1 and 2 of `num::recip`). A kernel can issue it a pair ahead.
#[inline(always)]
pub(crate) fn tail_seed<S: L8>(s: S, lz_low: u32, d: S::V) -> Seeded<S::V> {
    tail_seed_at(s, d, s.lzcnt_in(d, lz_low))
}

/// `tail_seed` with d's leading zeros `lz` known.
#[inline(always)]
pub(crate) fn tail_seed_at<S: L8>(s: S, d: S::V, lz: S::V) -> Seeded<S::V> {
    let dl = s.sll(d, lz);
    let dn = s.srli::<33>(dl);
    // Both seed entries in one lookup, at dn's segment dn >> 25 = dl >> 58: the seed from
    // the whole dn below (`num::recip::SEED_FROM_DN`: v0 in the low dword, no mask of dn),
    // its drop above.
    let seed = s.lookup_top6(&SEEDS, dl);
    let drop = s.srli::<25>(s.mul_u32(s.srli::<32>(seed), dn));
    // Only the low dwords of v0 and v are read: both are below 2^31 and enter only 32x32
    // products, and v0 + (c >> 31) keeps its low dword whatever the high ones. So the
    // seed's upper dword (the drop) needs no clearing, and `tail_finish` takes e v0 as one
    // product (e = dn + 1 <= 2^31).
    let v0 = s.sub(seed, drop);
    Seeded { lz, dn, v0 }
}

/// The rest of `tail_quotient` (steps 3 and 4), with `sh_base` = 93 - 2F.
#[inline(always)]
pub(crate) fn tail_finish<S: L8>(s: S, g: S::V, sh_base: S::V, t: Seeded<S::V>) -> (S::V, S::M) {
    let Seeded { lz, dn, v0 } = t;
    let e = s.add(dn, s.splat(1));
    let err = s.sub(s.splat(1 << 61), s.mul_u32(e, v0));
    let c = s.mul_u32(v0, s.srli::<30>(err));
    let v = s.add(v0, s.srli::<31>(c));
    // sh - 1 = 93 - 2F - lz.
    let sh1 = s.sub(sh_base, lz);
    let p = s.srl(s.mul_u32(g, v), sh1);
    let q = s.srli::<1>(s.add(p, s.splat(1)));
    (q, s.gt_u(q, s.splat(i32::MAX as i64)))
}

/// The constants of both sums for F fractional bits (a constant, so that the shifts by F
/// are immediate: AVX2 has 16 registers, and the variable counts took some).
struct Frame<S: L8, const F: i32> {
    /// 93 - 2F, for the tail quotient's shift.
    sh_base: S::V,
    /// A 32-bit window of n2 that holds every pair outside a core: [2^(F-1), 2^(2F+13)) by
    /// the bounds on the points (`rankine_avx512::bound`), within [2^low, 2^(low + 32)).
    lz_low: u32,
    half: S::V,
    /// `half` + [`BIAS`].
    half_biased: S::V,
    max: S::V,
    zero: S::V,
    /// `BIAS` >> F, which a biased rounding leaves in its result.
    lift: i64,
}

/// Added before a rounding's shift so that a logical shift rounds as an arithmetic one
/// (AVX2 and NEON shift i64 arithmetically by a variable count only in several
/// instructions): floor((p + h + 2^62) / 2^F) = floor((p + h) / 2^F) + 2^(62-F) exactly
/// while p + h + 2^62 lies in [0, 2^64) read unsigned, which holds for p + h in
/// [-2^62, 3 2^62): every product of two i32 and any |h| <= 2^30.
pub(crate) const BIAS: i64 = 1 << 62;

impl<S: L8, const F: i32> Frame<S, F> {
    #[inline(always)]
    fn new(s: S) -> Self {
        Frame {
            sh_base: s.splat(93 - 2 * F as i64),
            lz_low: (2 * F as u32 + 13).saturating_sub(32).min(F as u32 - 1),
            half: s.splat(1 << (F - 1)),
            half_biased: s.splat((1 << (F - 1)) + BIAS),
            max: s.splat(i32::MAX as i64),
            zero: s.splat(0),
            lift: BIAS >> F,
        }
    }

    /// The scalar r2: the sum of the two squares, each rounded to F bits.
    #[inline(always)]
    fn rounded_r2(&self, s: S, dx2: S::V, dy2: S::V) -> S::V {
        s.add(
            s.srli::<F>(s.add(dx2, self.half)),
            s.srli::<F>(s.add(dy2, self.half)),
        )
    }

    /// round(p / 2^F) + `lift`, ties away from zero, where p has the sign of d (or is 0):
    /// h = half - [d < 0].
    #[inline(always)]
    fn round_lifted(&self, s: S, p: S::V, d: S::V) -> S::V {
        let h = s.add(self.half_biased, s.sign(d));
        s.srli::<F>(s.add(p, h))
    }

    /// round(p / 2^F), ties away from zero, any sign.
    #[inline(always)]
    fn round(&self, s: S, p: S::V) -> S::V {
        s.sub(self.round_lifted(s, p, p), s.splat(self.lift))
    }

    /// The lanes where either of two lifted terms (`round_lifted`'s) leaves i32: there the
    /// scalar rules saturate.
    #[inline(always)]
    fn too_wide(&self, s: S, rx: S::V, ry: S::V) -> S::M {
        let lift = s.splat(self.lift);
        let (tx, ty) = (s.sub(rx, lift), s.sub(ry, lift));
        s.gt(s.max(s.abs(tx), s.abs(ty)), self.max)
    }
}

/// `rankine_avx512::sum` on lanes: (Σ vx, Σ vy) at (px, py) over every vortex but `skip`
/// (usize::MAX for none), or `None` where a pair needs the scalar rules. The caller has
/// checked the bounds.
#[inline(always)]
pub(crate) fn sum<S: L8>(s: S, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
    match w.frac {
        16 => sum_f::<S, 16>(s, w, px, py, skip),
        8 => sum_f::<S, 8>(s, w, px, py, skip),
        _ => None,
    }
}

/// `sum` for F fractional bits.
#[inline(always)]
fn sum_f<S: L8, const F: i32>(s: S, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
    let n = w.x.len();
    let fr = Frame::<S, F>::new(s);
    let (pxv, pyv) = (s.splat(px as i64), s.splat(py as i64));
    let (mut ax, mut ay, mut bad) = (fr.zero, fr.zero, s.mask(0));
    let mut k = 0;
    while k < n {
        let mut bits = if n - k >= S::N {
            ((1u32 << S::N) - 1) as u8
        } else {
            ((1u32 << (n - k)) - 1) as u8
        };
        if skip >= k && skip < k + S::N {
            bits &= !(1u8 << (skip - k));
        }
        let m = s.mask(bits);
        // A macro, not a closure: a closure would not be compiled with the caller's
        // target features, and neither would the lane operations inlined into it.
        macro_rules! ld {
            ($v:expr) => {
                load_from(s, $v, k)
            };
        }
        let dx = s.sub(pxv, ld!(&w.x));
        let dy = s.sub(pyv, ld!(&w.y));
        let (dx2, dy2) = (s.mul_i32(dx, dx), s.mul_i32(dy, dy));
        let inside = s.le(fr.rounded_r2(s, dx2, dy2), ld!(&w.r2));
        // The tail: k = round(|Γ| 2^2F / n2), signed by Γ.
        let (q, big) = tail_quotient(s, ld!(&w.gabs), fr.sh_base, fr.lz_low, s.add(dx2, dy2));
        let gneg = s.lt(ld!(&w.gamma), fr.zero);
        let kt = s.select(gneg, s.sub(fr.zero, q), q);
        let c = s.select(inside, ld!(&w.omega), kt);
        let rx = fr.round(s, s.mul_i32(c, dy));
        let ry = fr.round(s, s.mul_i32(c, dx));
        let wide = s.max(s.abs(rx), s.abs(ry));
        let flag = s.or(s.andnot(big, inside), s.gt(wide, fr.max));
        ax = s.sub(ax, s.keep(m, rx));
        ay = s.add(ay, s.keep(m, ry));
        bad = s.or(bad, s.and_m(flag, m));
        k += S::N;
    }
    if s.any(bad) {
        return None;
    }
    Some((s.reduce_add(ax), s.reduce_add(ay)))
}

/// `rankine_avx512::sum_block` on lanes: the sums at M points (8 or `PLANNED`) over every
/// vortex, N points at a time, or `None` where a pair needs the scalar rules. `CHECK`: look for
/// saturating lanes (off where `cannot_saturate` holds for every vortex). The caller has
/// checked the bounds and that Ω and Γ agree in sign.
///
/// The M points' bounding box first sorts the vortices ([`Plan`]): those it shows to have
/// every point in the tail, n2 within two known binades and the offsets' signs fixed take
/// a shorter pair loop (no core test, two operations for the leading zeros, no sign tests
/// in the rounding); the rest take the full one. Either gives each lane the same bits, and
/// the sums wrap, so the order of the vortices does not matter.
#[inline(always)]
pub(crate) fn sum_block<S: L8, const CHECK: bool, const M: usize>(
    s: S,
    w: &Wide,
    px: &[i32; M],
    py: &[i32; M],
    plan: &mut Plan,
) -> Option<([i64; M], [i64; M])> {
    let b = Bounds::of(px, py);
    match w.frac {
        16 => sum_points::<S, CHECK, 16, M>(s, w, px, py, &b, plan),
        8 => sum_points::<S, CHECK, 8, M>(s, w, px, py, &b, plan),
        _ => None,
    }
}

/// The least and greatest coordinates of a group of points (raw bits).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    x: (i64, i64),
    y: (i64, i64),
}

impl Bounds {
    pub(crate) fn of(px: &[i32], py: &[i32]) -> Bounds {
        let span = |c: &[i32]| {
            let lo = c.iter().fold(i32::MAX, |a, &b| a.min(b));
            let hi = c.iter().fold(i32::MIN, |a, &b| a.max(b));
            (lo as i64, hi as i64)
        };
        Bounds {
            x: span(px),
            y: span(py),
        }
    }

    /// Whether the box is small enough (a quarter of a unit each way) for a plan to be
    /// worth making: the vortices it finds lie several times its size from it. Speed only:
    /// a plan is exact for any box.
    fn tight(&self, frac: i32) -> bool {
        let most = 1i64 << (frac - 2);
        self.x.1 - self.x.0 <= most && self.y.1 - self.y.0 <= most
    }
}

/// Points that share a plan in `FieldView::velocities` (consecutive in the grid's cell
/// order: about a fifth of a unit along a row at campfire_100k's density). Sixteen or
/// eight plan more often for the same fast fraction; 32 measured fastest (benches/README.md).
pub(crate) const PLANNED: usize = 32;

/// Vortices a plan sorts at a time.
const BATCH: usize = 128;
const _: () = assert!(BATCH + 8 <= 256, "positions and their bytes");

/// One batch of vortices sorted by the box of a block's points (`sort`): the fast ones,
/// for which every point is in the tail, n2 spans two binades at most and dx, dy keep one
/// sign each, and the rest; with, per vortex, the constants the fast loop broadcasts.
/// Positions within the batch. Made once per call of `FieldView::velocities` (the arrays
/// are written before they are read).
pub(crate) struct Plan {
    /// Positions, eight bytes written at a time (hence the slack).
    fast: [u8; BATCH + 8],
    nf: usize,
    slow: [u8; BATCH + 8],
    ns: usize,
    /// L, the leading zeros of the greatest n2 over the box.
    lz: [i64; BATCH],
    /// 2^(63 - L): a point's n2 below it has L + 1 leading zeros, else L.
    low: [i64; BATCH],
    /// The rounding's addends for `c dy` and `c dx` (`Frame::round_lifted`'s h) with the
    /// offset's sign known.
    hy: [i64; BATCH],
    hx: [i64; BATCH],
}

/// For each set of lanes (bit k: lane k), how many.
const LANE_COUNT: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = (m as u32).count_ones() as u8;
        m += 1;
    }
    t
};

/// For each set of lanes (bit k: lane k), their positions in order, one byte each.
const LANES_OF: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut m = 0;
    while m < 256 {
        let (mut k, mut n) = (0, 0);
        while k < 8 {
            if m & (1 << k) != 0 {
                t[m] |= (k as u64) << (8 * n);
                n += 1;
            }
            k += 1;
        }
        m += 1;
    }
    t
};

impl Plan {
    pub(crate) fn new() -> Plan {
        Plan {
            fast: [0; BATCH + 8],
            nf: 0,
            slow: [0; BATCH + 8],
            ns: 0,
            lz: [0; BATCH],
            low: [0; BATCH],
            hy: [0; BATCH],
            hx: [0; BATCH],
        }
    }

    /// Appends the positions `p + k` of the lanes k in `bits` to `list` at `*n`, eight
    /// bytes at once (positions below `BATCH` fit a byte).
    #[inline(always)]
    fn append(list: &mut [u8; BATCH + 8], n: &mut usize, bits: u8, p: usize) {
        let at = LANES_OF[bits as usize].wrapping_add(p as u64 * 0x0101_0101_0101_0101);
        list[*n..*n + 8].copy_from_slice(&at.to_le_bytes());
        // A table, not `count_ones`: the kernels' target features leave out popcnt.
        *n += LANE_COUNT[bits as usize] as usize;
    }

    /// Sorts the vortices `start..end` of `v` (at most `BATCH`) by the box `b`, N at a time.
    ///
    /// Per vortex, with the centre (cx, cy): a = x0 - cx and b = cx - x1 (a + b = x0 - x1 <=
    /// 0); where max(a, b) > 0 the centre lies beyond the box in x, every |dx| is at least
    /// that and at most x1 - x0 + max(a, b) (the code keeps its negation, x0 - x1 -
    /// max(a, b), whose square is the same), and dx < 0 exactly where b > 0. So n2 lies in
    /// [lo, hi] from those bounds, every point is in the tail where lo >= `outside` (the
    /// core's outer bound, `BySign`), and with L the leading zeros of hi, n2 has L or L + 1
    /// leading zeros where lo >= 2^(62 - L). Both bounds are exact integers (|dx| < 2^(F+6)
    /// by the coordinate bound); hi >= lo >= `outside` >= 2^F keeps hi in the window of
    /// `lzcnt_in`.
    #[inline(always)]
    fn sort<S: L8, const F: i32>(&mut self, s: S, v: &BySign, at: Range<usize>, b: &Bounds) {
        let len = at.len();
        debug_assert!(len <= BATCH);
        (self.nf, self.ns) = (0, 0);
        if !b.tight(F) {
            for p in 0..len {
                self.slow[p] = p as u8;
            }
            self.ns = len;
            return;
        }
        let zero = s.splat(0);
        let (x0, x1, wx) = (s.splat(b.x.0), s.splat(b.x.1), s.splat(b.x.0 - b.x.1));
        let (y0, y1, wy) = (s.splat(b.y.0), s.splat(b.y.1), s.splat(b.y.0 - b.y.1));
        let (half, less) = (s.splat((1 << (F - 1)) + BIAS), s.splat(-1));
        let top = s.splat(i64::MIN);
        for p in (0..len).step_by(S::N) {
            let k = at.start + p;
            let (cx, cy) = (load_from(s, &v.x, k), load_from(s, &v.y, k));
            let (ax, bx) = (s.sub(x0, cx), s.sub(cx, x1));
            let (ay, by) = (s.sub(y0, cy), s.sub(cy, y1));
            let (near_x, near_y) = (s.max(ax, bx), s.max(ay, by));
            let (far_x, far_y) = (s.sub(wx, near_x), s.sub(wy, near_y));
            let lo = s.add(s.mul_i32(near_x, near_x), s.mul_i32(near_y, near_y));
            let hi = s.add(s.mul_i32(far_x, far_x), s.mul_i32(far_y, far_y));
            let lz = s.lzcnt_in(hi, F as u32);
            let low = s.srl(top, lz);
            let beyond = s.and_m(s.gt(near_x, zero), s.gt(near_y, zero));
            let tail = s.not(s.gt(load_from(s, &v.outside, k), lo));
            let binades = s.not(s.gt(s.srli::<1>(low), lo));
            let fast = s.bits(s.and_m(beyond, s.and_m(tail, binades)));
            s.store(lz, &mut self.lz[p..]);
            s.store(low, &mut self.low[p..]);
            s.store(s.add(half, s.keep(s.gt(by, zero), less)), &mut self.hy[p..]);
            s.store(s.add(half, s.keep(s.gt(bx, zero), less)), &mut self.hx[p..]);
            // Both lists without a branch per vortex; lanes past the batch in neither.
            let here = (((1u32 << S::N.min(len - p)) - 1) & 0xff) as u8;
            Self::append(&mut self.fast, &mut self.nf, fast & here, p);
            Self::append(&mut self.slow, &mut self.ns, !fast & here, p);
        }
    }
}

/// The sums of `sum_block` at the M points (px, py), within `b`, N at a time: one plan of
/// each batch of vortices for all M (its cost shared; the box of M points close together
/// is still small beside the distances that decide the plan).
#[inline(always)]
fn sum_points<S: L8, const CHECK: bool, const F: i32, const M: usize>(
    s: S,
    w: &Wide,
    px: &[i32; M],
    py: &[i32; M],
    b: &Bounds,
    plan: &mut Plan,
) -> Option<([i64; M], [i64; M])> {
    let v: &BySign = &w.by_sign;
    let n = v.x.len();
    assert!(
        v.y.len() == n
            && v.r2_next.len() == n
            && v.inside.len() == n
            && v.outside.len() == n
            && v.omega.len() == n
            && v.gabs.len() == n
            && v.positive <= n
            && M.is_multiple_of(S::N)
            && M <= PLANNED
    );
    let fr = Frame::<S, F>::new(s);
    let groups = M / S::N;
    let at = |c: &[i32; M], h: usize| s.load_i32(&c[h * S::N..]);
    let (mut ox, mut oy) = ([0i64; M], [0i64; M]);
    let mut bad = s.mask(0);
    for (range, negative) in [(0..v.positive, false), (v.positive..n, true)] {
        if range.is_empty() {
            continue;
        }
        // Per group of N points: Σ round(|c| dy) and Σ round(|c| dx) over the sign's
        // vortices, each lifted (taken off once at the end); the sign comes last.
        let lifted = s.splat((range.len() as i64).wrapping_mul(fr.lift));
        for start in range.clone().step_by(BATCH) {
            let batch = start..(start + BATCH).min(range.end);
            plan.sort::<S, F>(s, v, batch, b);
            for h in 0..groups {
                let (pxv, pyv) = (at(px, h), at(py, h));
                let (fx, fy, fb) = fast_pairs::<S, CHECK, F>(s, &fr, v, plan, start, pxv, pyv);
                let (gx, gy, gb) = slow_pairs::<S, CHECK, F>(s, &fr, v, plan, start, pxv, pyv);
                let (mut sx, mut sy) = (s.load(&ox[h * S::N..]), s.load(&oy[h * S::N..]));
                // Wrapping sums in any order: the signs applied per batch are the same
                // as once per group.
                let (tx, ty) = (s.add(fx, gx), s.add(fy, gy));
                if negative {
                    (sx, sy) = (s.add(sx, tx), s.sub(sy, ty));
                } else {
                    (sx, sy) = (s.sub(sx, tx), s.add(sy, ty));
                }
                s.store(sx, &mut ox[h * S::N..]);
                s.store(sy, &mut oy[h * S::N..]);
                bad = s.or(bad, s.or(fb, gb));
            }
        }
        for h in 0..groups {
            let (sx, sy) = (s.load(&ox[h * S::N..]), s.load(&oy[h * S::N..]));
            let (sx, sy) = if negative {
                (s.sub(sx, lifted), s.add(sy, lifted))
            } else {
                (s.add(sx, lifted), s.sub(sy, lifted))
            };
            s.store(sx, &mut ox[h * S::N..]);
            s.store(sy, &mut oy[h * S::N..]);
        }
    }
    if s.any(bad) {
        return None;
    }
    Some((ox, oy))
}

/// The lifted sums Σ round(|c| dy), Σ round(|c| dx) over the plan's fast vortices (from
/// `start`), and the lanes that would saturate (`CHECK`): every pair in the tail, its
/// leading zeros from the plan's two binades, the rounding's addends from its signs.
#[inline(always)]
fn fast_pairs<S: L8, const CHECK: bool, const F: i32>(
    s: S,
    fr: &Frame<S, F>,
    v: &BySign,
    plan: &Plan,
    start: usize,
    pxv: S::V,
    pyv: S::V,
) -> (S::V, S::V, S::M) {
    let (mut sx, mut sy, mut bad) = (fr.zero, fr.zero, s.mask(0));
    let nf = plan.nf;
    if nf == 0 {
        return (sx, sy, bad);
    }
    // The pair's first half, a pair ahead (as in `slow_pairs`). A macro, not a closure
    // (see `sum_f`).
    macro_rules! first {
        ($j:expr) => {{
            let p = plan.fast[$j] as usize;
            let k = start + p;
            let dx = s.sub(pxv, s.splat(v.x[k]));
            let dy = s.sub(pyv, s.splat(v.y[k]));
            let n2 = s.add(s.mul_i32(dx, dx), s.mul_i32(dy, dy));
            let below = s.gt(s.splat(plan.low[p]), n2);
            let lz = s.inc_where(below, s.splat(plan.lz[p]));
            (dx, dy, tail_seed_at(s, n2, lz))
        }};
    }
    let mut next = first!(0);
    for j in 0..nf {
        let (dx, dy, seeded) = next;
        next = first!((j + 1).min(nf - 1));
        let p = plan.fast[j] as usize;
        let (q, big) = tail_finish(s, s.splat(v.gabs[start + p]), fr.sh_base, seeded);
        let rx = s.srli::<F>(s.add(s.mul_i32(q, dy), s.splat(plan.hy[p])));
        let ry = s.srli::<F>(s.add(s.mul_i32(q, dx), s.splat(plan.hx[p])));
        if CHECK {
            bad = s.or(bad, s.or(big, fr.too_wide(s, rx, ry)));
        }
        sx = s.add(sx, rx);
        sy = s.add(sy, ry);
    }
    (sx, sy, bad)
}

/// `fast_pairs` over the plan's other vortices, by the full rules: the core test on the
/// rounded r2, the leading zeros by search, the rounding's signs per lane.
#[inline(always)]
fn slow_pairs<S: L8, const CHECK: bool, const F: i32>(
    s: S,
    fr: &Frame<S, F>,
    v: &BySign,
    plan: &Plan,
    start: usize,
    pxv: S::V,
    pyv: S::V,
) -> (S::V, S::V, S::M) {
    let (mut sx, mut sy, mut bad) = (fr.zero, fr.zero, s.mask(0));
    let ns = plan.ns;
    if ns == 0 {
        return (sx, sy, bad);
    }
    // The pair's first half: offsets, the core test, the tail's seed.
    macro_rules! first {
        ($j:expr) => {{
            let k = start + plan.slow[$j] as usize;
            let dx = s.sub(pxv, s.splat(v.x[k]));
            let dy = s.sub(pyv, s.splat(v.y[k]));
            let (dx2, dy2) = (s.mul_i32(dx, dx), s.mul_i32(dy, dy));
            // The rounded r2 decides, always: the AVX-512 kernel's shortcut by the
            // core's bounds costs a branch whose mask LLVM packs and unpacks on AVX2
            // (r2 <= R2 as r2 < R2 + 1, a column of its own: one compare, of a
            // broadcast from memory).
            let inside = s.gt(s.splat(v.r2_next[k]), fr.rounded_r2(s, dx2, dy2));
            // Carried to the next iteration: a whole register (see `L8::opaque`).
            let inside = s.opaque(inside);
            (dx, dy, inside, tail_seed(s, fr.lz_low, s.add(dx2, dy2)))
        }};
    }
    // Software-pipelined as in `rankine_avx512::imp::sum_block`.
    let mut next = first!(0);
    for j in 0..ns {
        let (dx, dy, inside, seeded) = next;
        next = first!((j + 1).min(ns - 1));
        let k = start + plan.slow[j] as usize;
        let (q, big) = tail_finish(s, s.splat(v.gabs[k]), fr.sh_base, seeded);
        let c = s.select(inside, s.splat(v.omega[k]), q);
        let rx = fr.round_lifted(s, s.mul_i32(c, dy), dy);
        let ry = fr.round_lifted(s, s.mul_i32(c, dx), dx);
        if CHECK {
            bad = s.or(bad, s.or(s.andnot(big, inside), fr.too_wide(s, rx, ry)));
        }
        sx = s.add(sx, rx);
        sy = s.add(sy, ry);
    }
    (sx, sy, bad)
}

/// For tests: of the vortices of `sum_block` over the points (px, py), how many its plan
/// sends down the fast loop, and all.
#[cfg(test)]
pub(crate) fn fast_count(w: &Wide, px: &[i32], py: &[i32]) -> (usize, usize) {
    use crate::num::simd::Portable;
    let (v, b) = (&w.by_sign, Bounds::of(px, py));
    let mut plan = Box::new(Plan::new());
    let mut fast = 0;
    for range in [0..v.positive, v.positive..v.x.len()] {
        for start in range.clone().step_by(BATCH) {
            let batch = start..(start + BATCH).min(range.end);
            match w.frac {
                16 => plan.sort::<_, 16>(Portable::<4>, v, batch, &b),
                _ => plan.sort::<_, 8>(Portable::<4>, v, batch, &b),
            }
            fast += plan.nf;
        }
    }
    (fast, v.x.len())
}

/// The entry points per instruction set: each enables its features so that the generic
/// kernel and its lane operations are compiled with them.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::{Plan, Wide};
    use crate::num::simd::{Avx2, Twice};

    #[target_feature(enable = "avx2")]
    pub(crate) fn sum(s: Avx2, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
        super::sum(s, w, px, py, skip)
    }

    #[target_feature(enable = "avx2")]
    pub(crate) fn sum_block<const CHECK: bool, const M: usize>(
        s: Avx2,
        w: &Wide,
        px: &[i32; M],
        py: &[i32; M],
        plan: &mut Plan,
    ) -> Option<([i64; M], [i64; M])> {
        super::sum_block::<Twice<Avx2>, CHECK, M>(Twice(s), w, px, py, plan)
    }
}

#[cfg(target_arch = "aarch64")]
pub(crate) mod neon {
    use super::{Plan, Wide};
    use crate::num::simd::Neon;

    #[target_feature(enable = "neon")]
    pub(crate) fn sum(s: Neon, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
        super::sum(s, w, px, py, skip)
    }

    #[target_feature(enable = "neon")]
    pub(crate) fn sum_block<const CHECK: bool, const M: usize>(
        s: Neon,
        w: &Wide,
        px: &[i32; M],
        py: &[i32; M],
        plan: &mut Plan,
    ) -> Option<([i64; M], [i64; M])> {
        super::sum_block::<Neon, CHECK, M>(s, w, px, py, plan)
    }
}

#[cfg(test)]
mod tests {
    use super::{tail_quotient, Bounds, BySign, Frame, Plan, Wide, BIAS};
    use crate::num::simd::{to_array, Portable, Twice, L8};

    /// Pairs (g, n2) as the kernels give them outside a core: g up to 2^31, n2 from
    /// 2^(F-1) (the least r2 of 1 raw unit) to 2^(2F+13) (the coordinate bound), the ends
    /// included.
    fn inputs(frac: u32) -> Vec<(u64, u64)> {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let (lo, hi) = (1u64 << (frac - 1), (1u64 << (2 * frac + 13)) - 1);
        let edges = [0u64, 1, (1 << 31) - 1, 1 << 31]
            .into_iter()
            .flat_map(|g| [lo, lo + 1, 1 << (2 * frac), hi].map(|d| (g, d)));
        let random = (0..100_000).map(|_| {
            let g = (next() >> (32 + next() % 32)).min(1 << 31);
            let span = 1 + (next() % (frac as u64 + 14)) as u32;
            (g, (lo + (next() >> (64 - span))).min(hi))
        });
        edges.chain(random).collect()
    }

    /// `tail_quotient` on `s` against `num::recip` (the scalar rule), every lane a
    /// different pair, with the flag exactly where k reaches 2^31.
    fn check<S: L8, const F: i32>(s: S, name: &str) {
        let fr = Frame::<S, F>::new(s);
        let pairs = inputs(F as u32);
        for chunk in pairs.chunks_exact(S::N) {
            let g: Vec<i64> = chunk.iter().map(|p| p.0 as i64).collect();
            let d: Vec<i64> = chunk.iter().map(|p| p.1 as i64).collect();
            let (q, big) = tail_quotient(s, s.load(&g), fr.sh_base, fr.lz_low, s.load(&d));
            let (q, big) = (
                to_array(s, q),
                to_array(s, s.select(big, s.splat(1), s.splat(0))),
            );
            for (k, &(g, d)) in chunk.iter().enumerate() {
                let want = crate::num::recip::tail_quotient(g, F as u32, d);
                let what = format!("{name}: g={g} d={d} F={F}");
                assert_eq!(big[k] == 1, want > i32::MAX as u64, "{what}: flag");
                if want <= i32::MAX as u64 {
                    assert_eq!(q[k] as u64, want, "{what}");
                }
            }
        }
    }

    fn check_both<S: L8>(s: S, name: &str) {
        check::<S, 16>(s, name);
        check::<S, 8>(s, name);
    }

    #[test]
    fn tail_quotient_is_the_scalar_rule_on_every_path() {
        check_both(Portable::<4>, "portable");
        check_both(Twice(Portable::<4>), "twice portable");
        #[cfg(target_arch = "x86_64")]
        {
            use crate::num::simd::Avx2;
            #[target_feature(enable = "avx2")]
            fn run(s: Avx2) {
                check_both(s, "avx2");
                check_both(Twice(s), "twice avx2");
            }
            match Avx2::new() {
                // SAFETY: the token says the CPU has AVX2.
                Some(s) => unsafe { run(s) },
                None => crate::skip::skipped("AVX2 (this CPU has none)"),
            }
        }
        #[cfg(target_arch = "aarch64")]
        match crate::num::simd::Neon::new() {
            Some(s) => {
                check_both(s, "neon");
                check_both(Twice(s), "twice neon");
            }
            None => crate::skip::skipped("NEON (this CPU has none)"),
        }
    }

    /// A xorshift stream for the plan's tests.
    fn stream(seed: u64) -> impl FnMut() -> u64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        }
    }

    /// Vortex columns around a box at (x0, y0) of size (w, h), raw with F fractional bits:
    /// centres inside it, on its edges and corners, and off it at every scale up to 32
    /// times its size (or a sixteenth of a unit), radii from 1 raw unit to a quarter of a
    /// unit, every fifth to two units (for `Wide::build`'s columns).
    fn vortices_about(
        next: &mut impl FnMut() -> u64,
        frac: u32,
        (x0, y0, w, h): (i32, i32, i32, i32),
        n: usize,
    ) -> [Vec<i32>; 5] {
        let mut cols: [Vec<i32>; 5] = Default::default();
        for k in 0..n {
            let off = |next: &mut dyn FnMut() -> u64, size: i32| -> i32 {
                let reach = (size.max(1 << (frac - 4)) as i64) << (next() % 6);
                let v = (next() % (2 * reach as u64 + 1)) as i64 - reach;
                v.clamp(-(1 << (frac + 3)), 1 << (frac + 3)) as i32
            };
            let (cx, cy) = match k % 8 {
                0 => (x0 + w / 2, y0 + h / 2),
                1 => (x0, y0 - 1 - (next() % 64) as i32),
                2 => (x0 + w, y0 + h),
                3 => (x0 - 1, y0 + h + 1),
                _ => (x0 + off(next, w), y0 + off(next, h)),
            };
            let r = 1 + (next() % (1 << (frac - 2 + (k % 5 == 0) as u32 * 3))) as i64;
            let r2 = ((r * r + (1 << (frac - 1))) >> frac).max(0) as i32;
            let g =
                (next() % (1 << (frac + 2))) as i32 * if next().is_multiple_of(2) { 1 } else { -1 };
            let om = g.signum() * (1 + (next() % 1000) as i32);
            for (c, v) in cols.iter_mut().zip([cx, cy, r2, om, g]) {
                c.push(v);
            }
        }
        cols
    }

    /// The plan of `b` over every vortex of `v` (at most `BATCH`), on `s`.
    fn plan_on<S: L8, const F: i32>(s: S, v: &BySign, b: &Bounds) -> Box<Plan> {
        let mut plan = Box::new(Plan::new());
        plan.sort::<S, F>(s, v, 0..v.x.len(), b);
        plan
    }

    /// What a plan claims for each vortex on its fast path holds at every point of the box
    /// (its corners, the middles of its edges, random points within): n2 at or beyond the
    /// core's outer bound and the rounded r2 beyond R², n2's leading zeros L, or L + 1 just
    /// where n2 lies below the plan's 2^(63 - L), and dx, dy nonzero with the signs the
    /// rounding's addends take. Every vortex is on one list once; each list gets some.
    fn plan_holds<S: L8, const F: i32>(s: S, name: &str) {
        let mut next = stream(0x9e37_79b9_7f4a_7c15 ^ F as u64);
        let (mut fast, mut slow) = (0, 0);
        let half = (1i64 << (F - 1)) + BIAS;
        for _ in 0..400 {
            let size = 1 << (next() % (F as u64 - 1));
            let (w, h) = ((next() % size) as i32, (next() % size) as i32);
            let (x0, y0) = ((next() % (2 << F)) as i32, (next() % (2 << F)) as i32);
            let n = 1 + (next() % 120) as usize;
            let cols = vortices_about(&mut next, F as u32, (x0, y0, w, h), n);
            let mut wide = Wide::default();
            let c = [&cols[0][..], &cols[1], &cols[2], &cols[3], &cols[4]];
            wide.build(crate::num::vector::Kernels::scalar(), F as u32, c);
            let v = &wide.by_sign;
            let b = Bounds::of(&[x0, x0 + w], &[y0, y0 + h]);
            let plan = plan_on::<S, F>(s, v, &b);
            let mut seen = vec![0; v.x.len()];
            for &p in plan.fast[..plan.nf].iter().chain(&plan.slow[..plan.ns]) {
                seen[p as usize] += 1;
            }
            assert!(seen.iter().all(|&n| n == 1), "{name}: each vortex once");
            let mut points = vec![(x0, y0), (x0 + w, y0), (x0, y0 + h), (x0 + w, y0 + h)];
            points.extend([(x0 + w / 2, y0), (x0, y0 + h / 2), (x0 + w, y0 + h / 2)]);
            for _ in 0..24 {
                let (dx, dy) = (next() % (w as u64 + 1), next() % (h as u64 + 1));
                points.push((x0 + dx as i32, y0 + dy as i32));
            }
            for &p in &plan.fast[..plan.nf] {
                let k = p as usize;
                for &(px, py) in &points {
                    let (dx, dy) = (px as i64 - v.x[k], py as i64 - v.y[k]);
                    let n2 = dx * dx + dy * dy;
                    let what = format!("{name} F={F}: vortex {k}, point ({px}, {py})");
                    assert!(n2 >= v.outside[k], "{what}: in the tail");
                    let round = |d: i64| (d * d + (1 << (F - 1))) >> F;
                    assert!(round(dx) + round(dy) > v.r2[k], "{what}: outside the core");
                    let lz = (n2 as u64).leading_zeros() as i64;
                    assert_eq!(lz, plan.lz[k] + (n2 < plan.low[k]) as i64, "{what}: lz");
                    assert!(dx != 0 && dy != 0, "{what}: offsets");
                    assert_eq!(plan.hx[k], half - (dx < 0) as i64, "{what}: sign of dx");
                    assert_eq!(plan.hy[k], half - (dy < 0) as i64, "{what}: sign of dy");
                }
            }
            (fast, slow) = (fast + plan.nf, slow + plan.ns);
        }
        assert!(
            fast > 1000 && slow > 1000,
            "{name} F={F}: {fast} fast, {slow} slow"
        );
    }

    #[test]
    fn a_plan_holds_at_every_point_of_its_box() {
        plan_holds::<_, 16>(Portable::<4>, "portable");
        plan_holds::<_, 8>(Portable::<4>, "portable");
        plan_holds::<_, 16>(Twice(Portable::<4>), "twice portable");
    }

    /// The plan on each path this CPU runs is the portable one, list for list and constant
    /// for constant (the fast loop reads them as they are).
    #[test]
    fn plans_are_the_same_on_every_path() {
        fn same<S: L8, const F: i32>(s: S, name: &str) {
            let mut next = stream(0x5851_f42d_4c95_7f2d);
            for _ in 0..300 {
                let size = 1 << (next() % (F as u64 - 1));
                let (w, h) = ((next() % size) as i32, (next() % size) as i32);
                let (x0, y0) = ((next() % (2 << F)) as i32, (next() % (2 << F)) as i32);
                let n = 1 + (next() % 128) as usize;
                let cols = vortices_about(&mut next, F as u32, (x0, y0, w, h), n);
                let mut wide = Wide::default();
                let c = [&cols[0][..], &cols[1], &cols[2], &cols[3], &cols[4]];
                wide.build(crate::num::vector::Kernels::scalar(), F as u32, c);
                let b = Bounds::of(&[x0, x0 + w], &[y0, y0 + h]);
                let (a, z) = (
                    plan_on::<_, F>(Portable::<4>, &wide.by_sign, &b),
                    plan_on::<S, F>(s, &wide.by_sign, &b),
                );
                assert_eq!((a.nf, a.ns), (z.nf, z.ns), "{name}");
                assert_eq!(a.fast[..a.nf], z.fast[..z.nf], "{name}");
                assert_eq!(a.slow[..a.ns], z.slow[..z.ns], "{name}");
                for &p in &a.fast[..a.nf] {
                    let p = p as usize;
                    let at = |q: &Plan| (q.lz[p], q.low[p], q.hx[p], q.hy[p]);
                    assert_eq!(at(&a), at(&z), "{name}: vortex {p}");
                }
            }
        }
        same::<_, 16>(Twice(Portable::<4>), "twice portable");
        #[cfg(target_arch = "x86_64")]
        {
            use crate::num::simd::Avx2;
            #[target_feature(enable = "avx2")]
            fn run(s: Avx2) {
                same::<_, 16>(Twice(s), "twice avx2");
                same::<_, 8>(Twice(s), "twice avx2");
                same::<_, 16>(s, "avx2");
            }
            match Avx2::new() {
                // SAFETY: the token says the CPU has AVX2.
                Some(s) => unsafe { run(s) },
                None => crate::skip::skipped("AVX2 (this CPU has none)"),
            }
        }
        #[cfg(target_arch = "aarch64")]
        match crate::num::simd::Neon::new() {
            Some(s) => {
                same::<_, 16>(s, "neon");
                same::<_, 8>(s, "neon");
            }
            None => crate::skip::skipped("NEON (this CPU has none)"),
        }
    }
}
