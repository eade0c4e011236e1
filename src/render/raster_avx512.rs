//! The fast tier's pixels by AVX-512 (F, DQ, VL, IFMA): eight pixels of a row at a time, the
//! same integers as the scalar loop in `raster.rs`. The two divisions by invariant divisors
//! are 52-bit multiplications (`vpmadd52huq`) with one correction, exact because every
//! dividend is below 2^51 under the lanes' bound (`LANES_R`): with m = floor((2^52 - 1) / d),
//! at least 2^52 / d - 1, n m / 2^52 falls short of n / d by at most n / 2^52 < 1/2. The
//! square root is the scalar table's (`SqrtTable`), gathered. When w is a power of two (the
//! default 2 px), the division by w is a shift.
//!
//! A segment whose box is at most eight pixels wide (most streamlines of a step) draws each
//! row as one vector over the box, with no span and no branch: the box's pixels beyond the
//! skirt take 0, which leaves the maximum as it was (the reference draws the whole box too).
//! Wider ones draw each row's span, eight pixels at a time.

use super::raster::{FastSeg, SqrtTable, SUB_LANES};
use super::SUB;
use std::arch::x86_64::*;

/// floor(n / d) in each lane, for n < 2^51, 1 <= d < 2^32 and a quotient below 2^32 (`m` =
/// floor((2^52 - 1) / d)); the products are 32 x 32 bits (`vpmuludq`).
#[inline]
#[target_feature(enable = "avx512f,avx512ifma")]
fn div52(n: __m512i, d: __m512i, m: __m512i) -> __m512i {
    let q = _mm512_madd52hi_epu64(_mm512_setzero_si512(), n, m);
    let r = _mm512_sub_epi64(n, _mm512_mul_epu32(q, d));
    _mm512_mask_add_epi64(q, _mm512_cmpge_epi64_mask(r, d), q, _mm512_set1_epi64(1))
}

/// A segment's constants in lanes, and its skirt's.
struct Lanes<'t> {
    d0: __m512i,
    len2: __m512i,
    /// |d|² at least 1, as a divisor, and its 52-bit reciprocal.
    len2_d: __m512i,
    m_len2: __m512i,
    w: __m512i,
    w2: __m512i,
    m_w: __m512i,
    log_w: __m512i,
    ic: __m512i,
    table: &'t [u16],
}

impl Lanes<'_> {
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn new<'t>(s: &FastSeg, (w, m52_w): (i64, u64), table: &'t SqrtTable) -> Lanes<'t> {
        let set = _mm512_set1_epi64;
        Lanes {
            d0: set(s.d.0),
            len2: set(s.len2),
            len2_d: set(s.len2.max(1)),
            m_len2: set((((1u64 << 52) - 1) / s.len2.max(1) as u64) as i64),
            w: set(w),
            w2: set(w * w),
            m_w: set(m52_w as i64),
            log_w: set(w.trailing_zeros() as i64),
            ic: set(s.ic as i64),
            table: &table.t,
        }
    }

    /// The formula's value at eight pixels from |ap|², |bp|² and ap . d, the division by w
    /// a shift if `POW2` (w a power of two).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512ifma")]
    fn value<const POW2: bool>(&self, ap2: __m512i, bp2: __m512i, dot: __m512i) -> __m256i {
        let (zero, one) = (_mm512_setzero_si512(), _mm512_set1_epi64(1));
        // |ap|² minus the squared projection floor(dot² / |d|²) (< |d|² <= 2^25 where it is
        // used, 0 < dot < |d|²; other lanes take ap2 or bp2); |dot| < 2^25.
        let proj = div52(_mm512_mul_epi32(dot, dot), self.len2_d, self.m_len2);
        let mid = _mm512_max_epi64(_mm512_sub_epi64(ap2, proj), zero);
        let dist2 = _mm512_mask_blend_epi64(_mm512_cmpge_epi64_mask(dot, self.len2), mid, bp2);
        let dist2 = _mm512_mask_blend_epi64(_mm512_cmple_epi64_mask(dot, zero), dist2, ap2);
        // isqrt(min(dist2, w²)) from the table, as `SqrtTable::isqrt`.
        let x = _mm512_min_epi64(dist2, self.w2);
        let coarse = _mm512_add_epi64(_mm512_srli_epi64::<6>(x), _mm512_set1_epi64(1008));
        let fine = _mm512_cmplt_epi64_mask(x, _mm512_set1_epi64(1024));
        let idx = _mm512_mask_blend_epi64(fine, coarse, x);
        // SAFETY: idx <= index(w²) and the table holds one entry more, so the 4 bytes at
        // 2 idx are inside it.
        let g = unsafe { _mm512_i64gather_epi32::<2>(idx, self.table.as_ptr().cast()) };
        let c = _mm512_cvtepu16_epi64(_mm256_cvtepi32_epi16(g));
        let c1 = _mm512_add_epi64(c, one);
        let up = _mm512_cmple_epi64_mask(_mm512_mul_epu32(c1, c1), x);
        let dist = _mm512_mask_add_epi64(c, up, c, one);
        // ic (w - dist) / w: the product < 2^44, the quotient <= ic < 2^32.
        let v = _mm512_mul_epu32(self.ic, _mm512_sub_epi64(self.w, dist));
        let v = if POW2 {
            _mm512_srlv_epi64(v, self.log_w)
        } else {
            div52(v, self.w, self.m_w)
        };
        _mm512_cvtepi64_epi32(v)
    }
}

/// The larger of each of the eight pixels at `p` (those of mask k) and `v`.
///
/// # Safety
/// The pixels of k must lie in one slice from `p`.
#[inline]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn max_into(p: *mut u32, k: __mmask8, v: __m256i) {
    // SAFETY: as the caller promises.
    unsafe {
        let old = _mm256_maskz_loadu_epi32(k, p.cast());
        _mm256_mask_storeu_epi32(p.cast(), k, _mm256_max_epu32(old, v));
    }
}

/// Draws the rows y0..=y1 of segment `s` (bound `s.lanes`) into `data`, which starts at row
/// `row0`, with skirt half-width w (<= 2^11), floor((2^52 - 1) / w) and w's square-root
/// table.
///
/// # Safety
/// The CPU must have AVX-512 F, DQ, VL and IFMA.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512ifma")]
pub(super) unsafe fn rows(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    (w, m52_w): (i64, u64),
    table: &SqrtTable,
) {
    debug_assert!(s.lanes && w <= 1 << 11 && m52_w == ((1 << 52) - 1) / w as u64);
    let l = Lanes::new(s, (w, m52_w), table);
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
/// nothing), and what depends on x alone is computed once.
#[inline]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512ifma")]
fn box_rows<const POW2: bool>(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    l: &Lanes,
) {
    let set = _mm512_set1_epi64;
    let (a, d) = (s.a, s.d);
    let lane = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
    let k = ((1u32 << (s.x1 - s.x0 + 1)) - 1) as __mmask8;
    let apx0 = s.x0 * SUB + SUB / 2 - a.0;
    // Signed 32 x 32-bit products: |apx|, |bpx| < 2^12 in the box.
    let apx = _mm512_add_epi64(set(apx0), _mm512_mullo_epi64(lane, set(SUB)));
    let bpx = _mm512_sub_epi64(apx, l.d0);
    let (apx2, bpx2) = (_mm512_mul_epi32(apx, apx), _mm512_mul_epi32(bpx, bpx));
    let mut apy = y0 * SUB + SUB / 2 - a.1;
    let lane_dot = _mm512_mullo_epi64(lane, set(SUB * d.0));
    let mut dot = _mm512_add_epi64(set(apx0 * d.0 + apy * d.1), lane_dot);
    let step_dot = set(SUB * d.1);
    let rows = &mut data[(y0 - row0) as usize * width..(y1 - row0 + 1) as usize * width];
    for row in rows.chunks_exact_mut(width) {
        let bpy = apy - d.1;
        let ap2 = _mm512_add_epi64(apx2, set(apy * apy));
        let bp2 = _mm512_add_epi64(bpx2, set(bpy * bpy));
        let v = l.value::<POW2>(ap2, bp2, dot);
        let row = &mut row[s.x0 as usize..=s.x1 as usize];
        // SAFETY: the lanes of k are the pixels of `row`.
        unsafe { max_into(row.as_mut_ptr(), k, v) };
        apy += SUB;
        dot = _mm512_add_epi64(dot, step_dot);
    }
}

/// A wider segment: each row over its span, eight pixels at a time.
#[inline]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512ifma")]
fn span_rows<const POW2: bool>(
    data: &mut [u32],
    width: usize,
    row0: i64,
    (y0, y1): (i64, i64),
    s: &FastSeg,
    w: i64,
    l: &Lanes,
) {
    let set = _mm512_set1_epi64;
    let (a, b, d) = (s.a, s.b, s.d);
    let lane = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
    let lane_x = _mm512_mullo_epi64(lane, set(SUB));
    let lane_dot = _mm512_mullo_epi64(lane, set(SUB * d.0));
    let (step_x, step_dot) = (set(SUB_LANES * SUB), set(SUB_LANES * SUB * d.0));
    for py in y0..=y1 {
        let Some((first, last)) = s.span(py, w) else {
            continue;
        };
        let yc = py * SUB + SUB / 2;
        let (apy, bpy) = (yc - a.1, yc - b.1);
        let (apy2, bpy2) = (set(apy * apy), set(bpy * bpy));
        let apx0 = first * SUB + SUB / 2 - a.0;
        let mut apx = _mm512_add_epi64(set(apx0), lane_x);
        let mut dot = _mm512_add_epi64(set(apx0 * d.0 + apy * d.1), lane_dot);
        let row = &mut data[(py - row0) as usize * width..][first as usize..=last as usize];
        let n = row.len();
        let mut j = 0;
        while j < n {
            let k: __mmask8 = if n - j >= 8 {
                0xff
            } else {
                (1u8 << (n - j)) - 1
            };
            // Signed 32 x 32-bit products: |apx|, |bpx| < 2^12.
            let ap2 = _mm512_add_epi64(_mm512_mul_epi32(apx, apx), apy2);
            let bpx = _mm512_sub_epi64(apx, l.d0);
            let bp2 = _mm512_add_epi64(_mm512_mul_epi32(bpx, bpx), bpy2);
            let v = l.value::<POW2>(ap2, bp2, dot);
            // SAFETY: j < n, and the lanes of k are the pixels j..n of the row.
            unsafe { max_into(row.as_mut_ptr().add(j), k, v) };
            apx = _mm512_add_epi64(apx, step_x);
            dot = _mm512_add_epi64(dot, step_dot);
            j += 8;
        }
    }
}
