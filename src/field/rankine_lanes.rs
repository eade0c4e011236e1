//! The Rankine sums of `rankine_avx512` written once over the portable lanes
//! ([`crate::num::simd::L8`]) for AVX2 and NEON: the same rules per lane on the raw bits
//! (offsets in i64, the rounded squares, the core's bounds, `num::recip`'s tail quotient,
//! products rounded with ties away from zero, wrapping sums) and the same hand-back to the
//! scalar rules where a lane would saturate. See `rankine_avx512` for each rule's reasons.

use super::rankine_avx512::{BySign, Wide};
use crate::num::recip::{SEED_DROP, SEED_FROM_DN};
use crate::num::simd::{load_from, L8};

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
    let lz = s.lzcnt_in(d, lz_low);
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

/// `rankine_avx512::sum_block` on lanes: the sums at eight points over every vortex, N
/// points at a time, or `None` where a pair needs the scalar rules. `CHECK`: look for
/// saturating lanes (off where `cannot_saturate` holds for every vortex). The caller has
/// checked the bounds and that Ω and Γ agree in sign.
#[inline(always)]
pub(crate) fn sum_block<S: L8, const CHECK: bool>(
    s: S,
    w: &Wide,
    px: &[i32; 8],
    py: &[i32; 8],
) -> Option<([i64; 8], [i64; 8])> {
    let (mut ox, mut oy) = ([0i64; 8], [0i64; 8]);
    for h in (0..8).step_by(S::N) {
        let (pxv, pyv) = (s.load_i32(&px[h..]), s.load_i32(&py[h..]));
        let (ax, ay) = match w.frac {
            16 => sum_lanes::<S, CHECK, 16>(s, w, pxv, pyv)?,
            8 => sum_lanes::<S, CHECK, 8>(s, w, pxv, pyv)?,
            _ => return None,
        };
        s.store(ax, &mut ox[h..]);
        s.store(ay, &mut oy[h..]);
    }
    Some((ox, oy))
}

/// The sums of `sum_block` at the N points of (pxv, pyv).
#[inline(always)]
fn sum_lanes<S: L8, const CHECK: bool, const F: i32>(
    s: S,
    w: &Wide,
    pxv: S::V,
    pyv: S::V,
) -> Option<(S::V, S::V)> {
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
    );
    let fr = Frame::<S, F>::new(s);
    let (mut ax, mut ay, mut bad) = (fr.zero, fr.zero, s.mask(0));
    for (range, negative) in [(0..v.positive, false), (v.positive..n, true)] {
        // Σ round(|c| dy) and Σ round(|c| dx) over the group, each lifted (taken off once
        // at the end); its sign comes last.
        let lifted = (range.len() as i64).wrapping_mul(fr.lift);
        let (mut sx, mut sy) = (fr.zero, fr.zero);
        if range.is_empty() {
            continue;
        }
        // The pair's first half: offsets, the core test, the tail's seed. A macro, not a
        // closure (see `sum_f`).
        macro_rules! first {
            ($k:expr) => {{
                let k = $k;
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
        let last = range.end - 1;
        let mut next = first!(range.start);
        for k in range {
            let (dx, dy, inside, seeded) = next;
            next = first!((k + 1).min(last));
            let (q, big) = tail_finish(s, s.splat(v.gabs[k]), fr.sh_base, seeded);
            let c = s.select(inside, s.splat(v.omega[k]), q);
            let rx = fr.round_lifted(s, s.mul_i32(c, dy), dy);
            let ry = fr.round_lifted(s, s.mul_i32(c, dx), dx);
            if CHECK {
                let lift = s.splat(fr.lift);
                let (tx, ty) = (s.sub(rx, lift), s.sub(ry, lift));
                let wide = s.max(s.abs(tx), s.abs(ty));
                bad = s.or(bad, s.or(s.andnot(big, inside), s.gt(wide, fr.max)));
            }
            sx = s.add(sx, rx);
            sy = s.add(sy, ry);
        }
        let (sx, sy) = (s.sub(sx, s.splat(lifted)), s.sub(sy, s.splat(lifted)));
        // vx = -round(c dy), vy = round(c dx), c = ±|c|.
        if negative {
            (ax, ay) = (s.add(ax, sx), s.sub(ay, sy));
        } else {
            (ax, ay) = (s.sub(ax, sx), s.add(ay, sy));
        }
    }
    if s.any(bad) {
        return None;
    }
    Some((ax, ay))
}

/// The entry points per instruction set: each enables its features so that the generic
/// kernel and its lane operations are compiled with them.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::Wide;
    use crate::num::simd::{Avx2, Twice};

    #[target_feature(enable = "avx2")]
    pub(crate) fn sum(s: Avx2, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
        super::sum(s, w, px, py, skip)
    }

    #[target_feature(enable = "avx2")]
    pub(crate) fn sum_block<const CHECK: bool>(
        s: Avx2,
        w: &Wide,
        px: &[i32; 8],
        py: &[i32; 8],
    ) -> Option<([i64; 8], [i64; 8])> {
        super::sum_block::<Twice<Avx2>, CHECK>(Twice(s), w, px, py)
    }
}

#[cfg(target_arch = "aarch64")]
pub(crate) mod neon {
    use super::Wide;
    use crate::num::simd::Neon;

    #[target_feature(enable = "neon")]
    pub(crate) fn sum(s: Neon, w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
        super::sum(s, w, px, py, skip)
    }

    #[target_feature(enable = "neon")]
    pub(crate) fn sum_block<const CHECK: bool>(
        s: Neon,
        w: &Wide,
        px: &[i32; 8],
        py: &[i32; 8],
    ) -> Option<([i64; 8], [i64; 8])> {
        super::sum_block::<Neon, CHECK>(s, w, px, py)
    }
}

#[cfg(test)]
mod tests {
    use super::{tail_quotient, Frame};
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
                None => println!("skipped: AVX2 (this CPU has none)"),
            }
        }
        #[cfg(target_arch = "aarch64")]
        match crate::num::simd::Neon::new() {
            Some(s) => {
                check_both(s, "neon");
                check_both(Twice(s), "twice neon");
            }
            None => println!("skipped: NEON (this CPU has none)"),
        }
    }
}
