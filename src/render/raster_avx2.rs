//! The fast tier's pixels by AVX2, the same integers as the scalar loop in `raster.rs` (and
//! as `raster_avx512`, whose layout this follows). A pixel's squared distance takes 64-bit
//! lanes, four at a time (`Lanes::dist2`); the rest, from its square root on, takes 32-bit
//! lanes, eight at a time (`Lanes::value`), as every value there is below 2^32. AVX2 has no
//! 52-bit multiplication, so each of the two divisions is a 32 x 32-bit one: the squared
//! projection by |d|² ([`DivLen2`], with one correction) and the value by w, a shift when w
//! is a power of two (as the default 2 px is) after splitting ic at a multiple of w, else
//! `div_w` in 64-bit lanes. The square root is the scalar table's (`SqrtTable`), gathered.
//!
//! A segment whose box is at most eight pixels wide draws each row as one vector over the
//! box, with no span and no branch: the box's pixels beyond the skirt take 0, which leaves
//! the maximum as it was. Wider ones draw each row's span, eight pixels at a time. The
//! pixels are loaded and stored whole where all eight lie in the band (`max_into`), through
//! the mask in its last seven.

use super::raster::{FastSeg, SqrtTable, SUB_LANES};
use super::SUB;
use crate::num::simd::opaque;
use std::arch::x86_64::*;

/// floor(n / d) for 1 <= d < 2^25 and 0 <= n < d², by a 32-bit reciprocal: with L the bit
/// length of d, m = floor(2^(30+L) / d) <= 2^31 and a = max(0, 2L - 32) (so n >> a < 2^32),
/// q0 = floor(floor(n / 2^a) m / 2^(30+L-a)) is at most n / d and falls short of it by less
/// than n / 2^(30+L) (m's rounding; < 2^(L-30) <= 2^-5 as n < 2^2L, L <= 25) plus
/// (2^a - 1) / d (n's low bits: 0 for a = 0, else below 2^(a+1-L) = 2^(L-31) <= 2^-6), so q0
/// is floor(n / d) or one less, and one comparison of the remainder decides. q < d < 2^25
/// keeps q d in a 32 x 32-bit product.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct DivLen2 {
    pub d: i64,
    pub m: i64,
    pub a: i64,
    pub sh: i64,
}

impl DivLen2 {
    /// The constants for d in [1, 2^25).
    pub fn new(d: i64) -> DivLen2 {
        debug_assert!((1..1 << 25).contains(&d));
        let l = 64 - (d as u64).leading_zeros() as i64;
        let a = (2 * l - 32).max(0);
        DivLen2 {
            d,
            m: ((1u64 << (30 + l)) / d as u64) as i64,
            a,
            sh: 30 + l - a,
        }
    }

    /// The same rule in scalar code (the tests' reference for the lanes).
    #[cfg(test)]
    pub fn div(self, n: u64) -> u64 {
        let q0 = (((n >> self.a) & 0xffff_ffff) * self.m as u64) >> self.sh;
        let r = n.wrapping_sub(q0 * self.d as u64);
        q0 + (r >= self.d as u64) as u64
    }
}

/// `DivLen2::div` per lane, with the constants broadcast (d, m, a, sh); any value in the
/// lanes outside its bounds.
#[inline]
#[target_feature(enable = "avx2")]
fn div_len2(&[d, m, a, sh]: &[__m256i; 4], n: __m256i) -> __m256i {
    let q0 = _mm256_srlv_epi64(_mm256_mul_epu32(_mm256_srlv_epi64(n, a), m), sh);
    let r = _mm256_sub_epi64(n, _mm256_mul_epu32(q0, d));
    // r >= d as r > d - 1 (both below 2^63 in the lanes that count).
    let up = _mm256_cmpgt_epi64(r, _mm256_sub_epi64(d, _mm256_set1_epi64x(1)));
    _mm256_sub_epi64(q0, up)
}

/// floor(ic t / w) for t in [0, w], w <= 2^11 not a power of two (so w >= 3), with the
/// constants broadcast (ih, il, m, w): with ic = ih w + il it is ih t + floor(il t / w), and
/// il t < 2^22; m = floor(2^32 / w) < 2^31 gives q0 = floor(il t m / 2^32), at most il t / w
/// and short of it by less than il t / 2^32 < 2^-10, so q0 is the quotient or one less, and
/// the remainder decides.
#[inline]
#[target_feature(enable = "avx2")]
fn div_w(&[ih, il, m, w]: &[__m256i; 4], t: __m256i) -> __m256i {
    let n = _mm256_mul_epu32(il, t);
    let q0 = _mm256_srli_epi64::<32>(_mm256_mul_epu32(n, m));
    let r = _mm256_sub_epi64(n, _mm256_mul_epu32(q0, w));
    let up = _mm256_cmpgt_epi64(r, _mm256_sub_epi64(w, _mm256_set1_epi64x(1)));
    _mm256_add_epi64(_mm256_mul_epu32(ih, t), _mm256_sub_epi64(q0, up))
}

/// A segment's constants in lanes.
struct Lanes<'t> {
    d0: __m256i,
    len2: __m256i,
    div: [__m256i; 4],
    /// w and w² in eight dwords.
    w: __m256i,
    w2: __m256i,
    /// ic = ih w + il in eight dwords, for w = 2^log_w (zeros for another w).
    ih: __m256i,
    il: __m256i,
    log_w: __m128i,
    /// (ic / w, ic % w, floor(2^32 / w), w) in four qwords, for a w not a power of two
    /// (`div_w`; zeros for a power of two).
    div_w: [__m256i; 4],
    table: &'t [u16],
}

impl Lanes<'_> {
    #[inline]
    #[target_feature(enable = "avx2")]
    fn new<'t>(s: &FastSeg, w: i64, table: &'t SqrtTable) -> Lanes<'t> {
        Lanes::of(s.d.0, s.len2, s.ic, w, table)
    }

    /// The constants of a segment of d = (d0, ·), |d|² = len2 and height ic.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn of(d0: i64, len2: i64, ic: u32, w: i64, table: &SqrtTable) -> Lanes<'_> {
        let (set, set8) = (_mm256_set1_epi64x, _mm256_set1_epi32);
        let q = DivLen2::new(len2.max(1));
        let ic = ic as i64;
        // Two divisions a segment fewer where the shift serves.
        let pow2 = w.count_ones() == 1;
        let (ih, il) = match pow2 {
            true => (ic >> w.trailing_zeros(), ic & (w - 1)),
            false => (0, 0),
        };
        let div_w = match pow2 {
            true => [0; 4],
            false => [ic / w, ic % w, (1i64 << 32) / w, w],
        };
        Lanes {
            d0: set(d0),
            len2: set(len2),
            div: [set(q.d), set(q.m), set(q.a), set(q.sh)],
            w: set8(w as i32),
            w2: set8((w * w) as i32),
            // ih < 2^32 is a dword's bits (the products below are unsigned).
            ih: set8(ih as u32 as i32),
            il: set8(il as i32),
            log_w: _mm_cvtsi64_si128(w.trailing_zeros() as i64),
            div_w: div_w.map(|v| set(v)),
            table: &table.t,
        }
    }

    /// The squared distance of four pixels from the segment, from |ap|², |bp|² and ap . d
    /// (each below 2^26, so the low dwords hold it).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn dist2(&self, ap2: __m256i, bp2: __m256i, dot: __m256i) -> __m256i {
        let zero = _mm256_setzero_si256();
        let blend = |m, t, f| _mm256_blendv_epi8(f, t, m);
        // |ap|² minus the squared projection floor(dot² / |d|²) where 0 < dot < |d|² (< 2^25,
        // so dot² < |d|⁴ is in `DivLen2`'s range and the quotient exact; the difference is
        // then >= 0, by Cauchy-Schwarz); other lanes take ap2 or bp2.
        let proj = div_len2(&self.div, _mm256_mul_epi32(dot, dot));
        let mid = _mm256_sub_epi64(ap2, proj);
        let dist2 = blend(_mm256_cmpgt_epi64(self.len2, dot), mid, bp2);
        blend(_mm256_cmpgt_epi64(dot, zero), dist2, ap2)
    }

    /// The formula's value at eight pixels from their squared distances (the low dwords of
    /// the qwords, pixels 0-3 in `lo` and 4-7 in `hi`), in pixel order; the division by w a shift
    /// if `POW2` (w a power of two).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn value<const POW2: bool>(&self, lo: __m256i, hi: __m256i) -> __m256i {
        let (set8, zero) = (_mm256_set1_epi32, _mm256_setzero_si256());
        let low = _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0);
        let half = |v| _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(v, low));
        let d2 = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(half(lo)), half(hi));
        // isqrt(min(d2, w²)) from the table, as `SqrtTable::isqrt`. The minimum is taken
        // unsigned, so whatever a lane not drawn holds, x is in [0, w²].
        let x = _mm256_min_epu32(d2, self.w2);
        let coarse = _mm256_add_epi32(_mm256_srli_epi32::<6>(x), set8(1008));
        let idx = _mm256_blendv_epi8(coarse, x, _mm256_cmpgt_epi32(set8(1024), x));
        // SAFETY: x is in [0, w²] in every lane, so idx <= index(w²), and the table holds
        // one entry more: the 4 bytes at 2 idx are inside it.
        let g = unsafe { _mm256_i32gather_epi32::<2>(self.table.as_ptr().cast(), idx) };
        let c = _mm256_blend_epi16::<0xaa>(g, zero);
        // isqrt = c + [(c + 1)² <= x] = (c + 1) - [(c + 1)² > x] (c < 2^12: no overflow).
        let c1 = _mm256_sub_epi32(c, _mm256_cmpeq_epi32(zero, zero));
        let sq = _mm256_mullo_epi32(c1, c1);
        let dist = _mm256_add_epi32(c1, _mm256_cmpgt_epi32(sq, x));
        // floor(ic t / w) for t = w - dist in [0, w]: the quotient <= ic < 2^32.
        let t = _mm256_sub_epi32(self.w, dist);
        if POW2 {
            // ih t + floor(il t / w): ih t <= ih w <= ic and il t < w² <= 2^22, each exact
            // in a dword, and so is their sum (the quotient).
            let frac = _mm256_srl_epi32(_mm256_mullo_epi32(self.il, t), self.log_w);
            _mm256_add_epi32(_mm256_mullo_epi32(self.ih, t), frac)
        } else {
            // In qwords, four at a time.
            let wide = |h| div_w(&self.div_w, _mm256_cvtepu32_epi64(h));
            let (v0, v1) = (
                wide(_mm256_castsi256_si128(t)),
                wide(_mm256_extracti128_si256::<1>(t)),
            );
            _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(half(v0)), half(v1))
        }
    }
}

/// The dword mask of the first `n` (<= 8) of eight pixels.
#[inline]
#[target_feature(enable = "avx2")]
fn first(n: usize) -> __m256i {
    _mm256_cmpgt_epi32(
        _mm256_set1_epi32(n as i32),
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
    )
}

/// The larger of each of the eight pixels `data[i..i + 8]` (those of mask k) and `v`.
///
/// Where the eight lie in `data` (the band's rows, which no other thread draws) they are
/// loaded and stored whole, with 0 in the lanes off the mask, which leaves those pixels as
/// they were: Zen 3's masked store is several times a plain one. At the band's end, only
/// the pixels of k are read and written.
///
/// # Safety
/// The pixels of k must lie in `data`.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn max_into(data: &mut [u32], i: usize, k: __m256i, v: __m256i) {
    let p = data.as_mut_ptr().wrapping_add(i).cast::<__m256i>();
    // SAFETY: the eight pixels lie in `data` (the branch), or only those of k, as the
    // caller promises, are read and written.
    unsafe {
        if i + 8 <= data.len() {
            let old = _mm256_loadu_si256(p);
            // Hidden from LLVM, which otherwise sees that the lanes off the mask leave their
            // pixels as they were and stores through the mask again (measured on Zen 3, the
            // frame bench: 14.1 ms with its masked store, 12.3 ms with this).
            let v = opaque(_mm256_and_si256(v, k));
            _mm256_storeu_si256(p, _mm256_max_epu32(old, v));
        } else {
            let old = _mm256_maskload_epi32(p.cast(), k);
            _mm256_maskstore_epi32(p.cast(), k, _mm256_max_epu32(old, v));
        }
    }
}

/// Draws the rows y0..=y1 of segment `s` (bound `s.lanes`) into `data`, which starts at row
/// `row0`, with skirt half-width w (<= 2^11) and w's square-root table.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn rows(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    w: i64,
    table: &SqrtTable,
) {
    debug_assert!(s.lanes && (1..=1 << 11).contains(&w));
    let l = Lanes::new(s, w, table);
    let narrow = s.x1 - s.x0 < SUB_LANES;
    // A skirt of a power of two (the default's 2 px among them) divides by a shift.
    match (narrow, w.count_ones() == 1) {
        (true, true) => box_rows::<true>(data, width, row0, (y0, y1), s, &l),
        (true, false) => box_rows::<false>(data, width, row0, (y0, y1), s, &l),
        (false, true) => span_rows::<true>(data, width, row0, (y0, y1), &s.with_slope(), w, &l),
        (false, false) => span_rows::<false>(data, width, row0, (y0, y1), &s.with_slope(), w, &l),
    }
}

/// A segment whose box is at most eight pixels wide: every row is one vector over the box,
/// without spans or branches (the pixels of the box outside the skirt take 0, which changes
/// nothing), and what depends on x alone is computed once. A box of at most four pixels
/// computes the distances of four.
#[inline]
#[target_feature(enable = "avx2")]
fn box_rows<const POW2: bool>(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    l: &Lanes,
) {
    let set = _mm256_set1_epi64x;
    let (a, d) = (s.a, s.d);
    let n = (s.x1 - s.x0 + 1) as usize;
    let k = first(n);
    let halves = (n > 4) as usize + 1;
    let apx0 = s.x0 * SUB + SUB / 2 - a.0;
    // Signed 32 x 32-bit products: |apx|, |bpx| < 2^12 in the box.
    let lane = |h: i64| _mm256_setr_epi64x(4 * h, 4 * h + 1, 4 * h + 2, 4 * h + 3);
    let apx = [0, 1].map(|h| _mm256_add_epi64(set(apx0), _mm256_mul_epi32(lane(h), set(SUB))));
    let bpx = apx.map(|v| _mm256_sub_epi64(v, l.d0));
    let (apx2, bpx2) = (
        apx.map(|v| _mm256_mul_epi32(v, v)),
        bpx.map(|v| _mm256_mul_epi32(v, v)),
    );
    let mut apy = y0 * SUB + SUB / 2 - a.1;
    let lane_dot = [0, 1].map(|h| _mm256_mul_epi32(lane(h), set(SUB * d.0)));
    let mut dot0 = apx0 * d.0 + apy * d.1;
    let first_row = (y0 - row0) as usize * width + s.x0 as usize;
    for r in 0..(y1 - y0 + 1) as usize {
        let bpy = apy - d.1;
        let at = first_row + r * width;
        // What the slicing of the row did: the box in the band (so the unsafe below holds).
        assert!(at + n <= data.len());
        let mut d2 = [_mm256_setzero_si256(); 2];
        for h in 0..halves {
            let ap2 = _mm256_add_epi64(apx2[h], set(apy * apy));
            let bp2 = _mm256_add_epi64(bpx2[h], set(bpy * bpy));
            let dot = _mm256_add_epi64(set(dot0), lane_dot[h]);
            d2[h] = l.dist2(ap2, bp2, dot);
        }
        let v = l.value::<POW2>(d2[0], d2[1]);
        // SAFETY: the lanes of k are the pixels x0.. of the row within the box, which lies
        // in the band's rows (data).
        unsafe { max_into(data, at, k, v) };
        apy += SUB;
        dot0 += SUB * d.1;
    }
}

/// A wider segment: each row over its span, eight pixels at a time.
#[inline]
#[target_feature(enable = "avx2")]
fn span_rows<const POW2: bool>(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    w: i64,
    l: &Lanes,
) {
    let set = _mm256_set1_epi64x;
    let (a, b, d) = (s.a, s.b, s.d);
    let lane = _mm256_setr_epi64x(0, 1, 2, 3);
    let lane_x = _mm256_mul_epi32(lane, set(SUB));
    let lane_dot = _mm256_mul_epi32(lane, set(SUB * d.0));
    let (step_x, step_dot) = (set(4 * SUB), set(4 * SUB * d.0));
    for py in y0..=y1 {
        let Some((first_px, last)) = s.span(py, w) else {
            continue;
        };
        let yc = py * SUB + SUB / 2;
        let (apy, bpy) = (yc - a.1, yc - b.1);
        let (apy2, bpy2) = (set(apy * apy), set(bpy * bpy));
        let apx0 = first_px * SUB + SUB / 2 - a.0;
        let mut apx = _mm256_add_epi64(set(apx0), lane_x);
        let mut dot = _mm256_add_epi64(set(apx0 * d.0 + apy * d.1), lane_dot);
        let at = (py - row0) as usize * width + first_px as usize;
        let n = (last - first_px + 1) as usize;
        assert!(at + n <= data.len());
        // Four pixels' distances, then the next four's.
        let mut next = || {
            // Signed 32 x 32-bit products: |apx|, |bpx| < 2^12.
            let ap2 = _mm256_add_epi64(_mm256_mul_epi32(apx, apx), apy2);
            let bpx = _mm256_sub_epi64(apx, l.d0);
            let bp2 = _mm256_add_epi64(_mm256_mul_epi32(bpx, bpx), bpy2);
            let d2 = l.dist2(ap2, bp2, dot);
            apx = _mm256_add_epi64(apx, step_x);
            dot = _mm256_add_epi64(dot, step_dot);
            d2
        };
        let mut j = 0;
        while j < n {
            let k = first((n - j).min(8));
            let lo = next();
            let v = l.value::<POW2>(lo, next());
            // SAFETY: j < n, and the lanes of k are the pixels j..n of the span, which
            // lies in the band's rows (data).
            unsafe { max_into(data, at + j, k, v) };
            j += 8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (n, d) with n < d²: every d below 2^12 and random ones up to 2^25, each with the
    /// numerators next to multiples of d (where a quotient one short would show) and at
    /// the top of the range.
    fn cases() -> Vec<(u64, u64)> {
        let mut r = crate::rng::Stream::new(5, 2);
        let ds = (1..1 << 12).chain((0..20_000).map(|_| 1 + r.below((1 << 25) - 1)));
        let mut v = Vec::new();
        for d in ds.collect::<Vec<u64>>() {
            let top = d * d;
            for k in [1, 2, d / 2 + 1, d - 1, r.below(d) + 1] {
                let k = k.min(d - 1).max(1);
                for n in [k * d - 1, k * d, k * d + 1, top - 1, r.below(top)] {
                    if n < top {
                        v.push((n, d));
                    }
                }
            }
            v.push((0, d));
        }
        v
    }

    #[test]
    fn the_projection_division_is_exact() {
        let cases = cases();
        for &(n, d) in &cases {
            assert_eq!(DivLen2::new(d as i64).div(n), n / d, "{n} / {d}");
        }
        let Some(_) = super::super::raster::Lanes::Avx2.on_cpu() else {
            crate::skip::skipped(
                "AVX2's division (this CPU has no AVX2); the scalar rule was checked",
            );
            return;
        };
        for c in cases.chunks(4) {
            let q = DivLen2::new(c[0].1 as i64);
            // One divisor a vector: the lanes of a segment share theirs.
            let ns: Vec<u64> = c
                .iter()
                .map(|&(n, d)| if d == c[0].1 { n } else { 0 })
                .collect();
            let mut out = [0u64; 4];
            // SAFETY: the CPU has AVX2 (checked above).
            unsafe { lanes_div(q, &ns, &mut out) };
            for (k, &n) in ns.iter().enumerate() {
                assert_eq!(out[k], n / q.d as u64, "{n} / {}", q.d);
            }
        }
    }

    /// `div_w` against ic t / w for every w below 2^11 that is not a power of two, every t
    /// in [0, w], and ic at both ends of its range and at random.
    #[test]
    fn the_division_by_w_is_exact() {
        if super::super::raster::Lanes::Avx2.on_cpu().is_none() {
            crate::skip::skipped("AVX2's division by w (this CPU has no AVX2)");
            return;
        }
        let mut r = crate::rng::Stream::new(5, 3);
        for w in (3..1u64 << 11).filter(|w| w.count_ones() > 1) {
            for ic in [0, 1, w - 1, w, w + 1, u32::MAX as u64, r.below(1 << 32)] {
                for t0 in (0..=w).step_by(4) {
                    let ts: [u64; 4] = std::array::from_fn(|k| (t0 + k as u64).min(w));
                    // SAFETY: the CPU has AVX2 (checked above).
                    let got = unsafe { lanes_div_w(ic, w, ts) };
                    for (k, &t) in ts.iter().enumerate() {
                        assert_eq!(got[k], ic * t / w, "{ic} {t} / {w}");
                    }
                }
            }
        }
    }

    /// `Lanes::value` against the formula, ic (w - isqrt(min(d2, w²))) / w, for every w
    /// the kernel takes (1..=2^11, both divisions by w), at every d2 where isqrt steps (c²
    /// and c² - 1 for c <= w; every d2 for w <= 300) and beyond w², eight lanes at a time
    /// in pixel order, with ic at both ends of its range and at random.
    #[test]
    fn the_value_is_the_formula_for_every_w() {
        if super::super::raster::Lanes::Avx2.on_cpu().is_none() {
            crate::skip::skipped("AVX2's value of a pixel (this CPU has no AVX2)");
            return;
        }
        let mut r = crate::rng::Stream::new(5, 4);
        for w in 1..=1u64 << 11 {
            let table = SqrtTable::new((w * w) as u32);
            let mut d2s: Vec<u64> = match w <= 300 {
                true => (0..=w * w).collect(),
                false => (0..=w).flat_map(|c| [c * c, (c * c).max(1) - 1]).collect(),
            };
            d2s.extend([w * w + 1, 2 * w * w, (1 << 26) - 1]);
            let ics = [0, 1, w - 1, w + 1, u32::MAX as u64, r.below(1 << 32)];
            let ic = ics[r.below(ics.len() as u64) as usize].min(u32::MAX as u64) as u32;
            for d2 in d2s.chunks(8) {
                let mut x = [0u64; 8];
                x[..d2.len()].copy_from_slice(d2);
                // SAFETY: the CPU has AVX2 (checked above).
                let got = unsafe { lanes_value(ic, w, &table, x) };
                for (k, &d2) in d2.iter().enumerate() {
                    let dist = d2.min(w * w).isqrt();
                    let want = ic as u64 * (w - dist) / w;
                    assert_eq!(got[k] as u64, want, "ic {ic}, w {w}, d2 {d2}, lane {k}");
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    fn lanes_value(ic: u32, w: u64, table: &SqrtTable, x: [u64; 8]) -> [u32; 8] {
        let l = Lanes::of(0, 1, ic, w as i64, table);
        let mut out = [0u32; 8];
        // SAFETY: 32-byte unaligned loads of four u64 and a store of eight u32.
        unsafe {
            let lo = _mm256_loadu_si256(x.as_ptr().cast());
            let hi = _mm256_loadu_si256(x[4..].as_ptr().cast());
            let v = match w.count_ones() {
                1 => l.value::<true>(lo, hi),
                _ => l.value::<false>(lo, hi),
            };
            _mm256_storeu_si256(out.as_mut_ptr().cast(), v);
        }
        out
    }

    #[target_feature(enable = "avx2")]
    fn lanes_div_w(ic: u64, w: u64, ts: [u64; 4]) -> [u64; 4] {
        let set = |v: u64| _mm256_set1_epi64x(v as i64);
        let k = [set(ic / w), set(ic % w), set((1 << 32) / w), set(w)];
        let mut out = [0u64; 4];
        // SAFETY: 32-byte unaligned loads and stores of four u64.
        unsafe {
            let v = div_w(&k, _mm256_loadu_si256(ts.as_ptr().cast()));
            _mm256_storeu_si256(out.as_mut_ptr().cast(), v);
        }
        out
    }

    #[target_feature(enable = "avx2")]
    fn lanes_div(q: DivLen2, ns: &[u64], out: &mut [u64; 4]) {
        let set = _mm256_set1_epi64x;
        let mut n = [0i64; 4];
        for (a, &b) in n.iter_mut().zip(ns) {
            *a = b as i64;
        }
        let div = [set(q.d), set(q.m), set(q.a), set(q.sh)];
        // SAFETY: 32-byte unaligned loads and stores of four i64.
        unsafe {
            let v = div_len2(&div, _mm256_loadu_si256(n.as_ptr().cast()));
            _mm256_storeu_si256(out.as_mut_ptr().cast(), v);
        }
    }
}
