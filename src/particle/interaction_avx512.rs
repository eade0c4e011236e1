//! The pair loop of the neighbour sums ([`super::interaction::grid_sums`]) on eight
//! candidates at a time (AVX-512), for the formats stored in 32 bits with kernel tables.
//!
//! Each lane follows the scalar rules on the raw bits: offsets in i64; s = d²/D² as
//! `norm2_mul` rounds it (the square split at F bits, each part rounded once); the table
//! cells (the zero cell for s >= 1, so out-of-range candidates add exact zeros, as the
//! scalar loop's skip leaves them out); `mul` with ties away from zero; the pair's terms
//! added to i's running sums and, negated for the force (mul is sign-symmetric and the
//! offsets are exact negatives here), to j's window entry, all with wrapping i64 adds. A
//! group of eight in which a lane would saturate is handed back to the caller, which runs
//! the scalar rules on it (and counts the saturation); so the sums are the scalar ones, bit
//! for bit.

/// The constants of one neighbour pass, raw.
pub struct Consts<'a> {
    frac: u32,
    inv_d2: i64,
    inv_d1_2: i64,
    same_range: bool,
    heat: bool,
    force: bool,
    /// F minus the table's bits: a cell is `s >> shift`.
    shift: u32,
    /// The index of the zero cell.
    cap: i64,
    bell: &'a [i32],
    force_t: &'a [i32],
    xs: &'a [i32],
    ys: &'a [i32],
    ts: &'a [i32],
}

/// A chunk's window of running sums: entry `j - from` belongs to cell-order position j.
pub struct Win<'a> {
    pub from: usize,
    pub h: &'a mut [i64],
    pub fx: &'a mut [i64],
    pub fy: &'a mut [i64],
}

/// The inputs of [`Consts::new`]: the kernel's parameters as raw bits.
pub struct Raw<'a> {
    pub frac: u32,
    pub inv_d2: i32,
    pub inv_d1_2: i32,
    pub same_range: bool,
    pub heat: bool,
    pub force: bool,
    pub table_bits: u32,
    pub bell: &'a [i32],
    pub force_t: &'a [i32],
    pub xs: &'a [i32],
    pub ys: &'a [i32],
    pub ts: &'a [i32],
}

impl<'a> Consts<'a> {
    /// `None` unless the CPU has AVX-512 and every position lies within 2^(F+5) in
    /// magnitude (32 units for I16F16): then no offset saturates, the offsets of a pair are
    /// exact negatives, and dx² + dy² < 2^(2F+13) keeps the products of s in 64 bits.
    pub fn new(r: Raw<'a>) -> Option<Self> {
        if !crate::num::vector::avx512()
            || r.frac > 17
            || r.table_bits > r.frac
            || r.inv_d2 < 0
            || r.inv_d1_2 < 0
            || r.bell.is_empty()
            || r.bell.len() != r.force_t.len()
            || r.xs.len() != r.ys.len()
            || r.xs.len() != r.ts.len()
        {
            return None;
        }
        let b = 1i64 << (r.frac + 5);
        if !r.xs.iter().chain(r.ys).all(|&c| (c as i64).abs() < b) {
            return None;
        }
        Some(Consts {
            frac: r.frac,
            inv_d2: r.inv_d2 as i64,
            inv_d1_2: r.inv_d1_2 as i64,
            same_range: r.same_range,
            heat: r.heat,
            force: r.force,
            shift: r.frac - r.table_bits,
            cap: r.bell.len() as i64 - 1,
            bell: r.bell,
            force_t: r.force_t,
            xs: r.xs,
            ys: r.ys,
            ts: r.ts,
        })
    }

    /// The terms of the pairs (i, j) for j in lo..hi: i's sums (heat, fx, fy) are returned,
    /// j's are added to `win`. Stops before the first group of eight that needs the scalar
    /// rules and returns its start with the sums so far.
    pub fn pairs(
        &self,
        i: usize,
        lo: usize,
        hi: usize,
        win: &mut Win,
    ) -> ([i64; 3], Option<usize>) {
        assert!(i < self.xs.len() && hi <= self.xs.len() && lo >= win.from);
        // Whole groups of eight from the window's start.
        assert!(
            (hi - win.from).next_multiple_of(8) <= win.h.len().min(win.fx.len()).min(win.fy.len())
        );
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `new` checked the CPU's features; the asserts bound every access.
            unsafe { imp::pairs(self, i, lo, hi, win) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            ([0; 3], (lo < hi).then_some(lo))
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod imp {
    use super::{Consts, Win};
    use crate::num::lanes::{mul_i32, mul_u32, round_shr};
    use std::arch::x86_64::*;

    // No avx512dq: LLVM would turn the 32x32 products into the slower vpmullq.
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(super) fn pairs(
        c: &Consts,
        i: usize,
        lo: usize,
        hi: usize,
        win: &mut Win,
    ) -> ([i64; 3], Option<usize>) {
        let xi = _mm512_set1_epi64(c.xs[i] as i64);
        let yi = _mm512_set1_epi64(c.ys[i] as i64);
        let ti = _mm512_set1_epi64(c.ts[i] as i64);
        let f = _mm512_set1_epi64(c.frac as i64);
        let half = _mm512_set1_epi64(1 << (c.frac - 1));
        let low = _mm512_set1_epi64((1 << c.frac) - 1);
        let k = _mm512_set1_epi64(c.inv_d2);
        let k1 = _mm512_set1_epi64(c.inv_d1_2);
        let shift = _mm512_set1_epi64(c.shift as i64);
        let cap = _mm512_set1_epi64(c.cap);
        let max = _mm512_set1_epi64(i32::MAX as i64);
        let zero = _mm512_setzero_si512();
        let (mut mh, mut mx, mut my) = (zero, zero, zero);
        let done = |mh, mx, my| {
            [
                _mm512_reduce_add_epi64(mh),
                _mm512_reduce_add_epi64(mx),
                _mm512_reduce_add_epi64(my),
            ]
        };
        // Groups are aligned to the window (entries from + 8k): consecutive particles then
        // read and write their neighbours' window entries as the same 64-byte blocks, which
        // the store buffer forwards (a load across two earlier stores, or after a masked
        // store, would wait for them to reach the cache).
        let mut j = win.from + ((lo - win.from) & !7);
        while j < hi {
            let mut m: __mmask8 = if hi - j >= 8 {
                0xff
            } else {
                ((1u32 << (hi - j)) - 1) as u8
            };
            if lo > j {
                m &= (0xffu32 << (lo - j)) as u8;
            }
            // SAFETY: masked loads touch only positions lo..hi (asserted inside the slices).
            let ld = |s: &[i32]| unsafe {
                _mm512_cvtepi32_epi64(_mm256_maskz_loadu_epi32(m, s.as_ptr().add(j)))
            };
            let (tj, dx, dy) = (
                ld(c.ts),
                _mm512_sub_epi64(ld(c.xs), xi),
                _mm512_sub_epi64(ld(c.ys), yi),
            );
            let n2 = _mm512_add_epi64(mul_i32(dx, dx), mul_i32(dy, dy));
            let (nh, nl) = (_mm512_srlv_epi64(n2, f), _mm512_and_si512(n2, low));
            // norm2_mul: floor(n2 / 2^F) k + round(low(n2) k / 2^F), rounded by 2^F.
            let scaled = |k: __m512i| {
                let l = _mm512_srlv_epi64(_mm512_add_epi64(mul_u32(nl, k), half), f);
                let p = _mm512_add_epi64(mul_u32(nh, k), l);
                _mm512_srlv_epi64(_mm512_add_epi64(p, half), f)
            };
            // The table cell of s (the zero cell from s >= 1 on).
            let cell = |s: __m512i| _mm512_min_epi64(_mm512_srlv_epi64(s, shift), cap);
            let mut flag: __mmask8 = 0;
            // s always (the scalar loop computes it for its range skip, and counts its
            // saturation).
            let s = scaled(k);
            flag |= _mm512_cmpgt_epi64_mask(s, max);
            // SAFETY: cells are at most `cap`, the last index of both tables.
            let g = if c.heat {
                unsafe {
                    _mm512_cvtepi32_epi64(_mm512_i64gather_epi32::<4>(
                        cell(s),
                        c.bell.as_ptr().cast(),
                    ))
                }
            } else {
                zero
            };
            let fk = if c.force {
                let s1 = if c.same_range {
                    s
                } else {
                    let s1 = scaled(k1);
                    flag |= _mm512_cmpgt_epi64_mask(s1, max);
                    s1
                };
                unsafe {
                    _mm512_cvtepi32_epi64(_mm512_i64gather_epi32::<4>(
                        cell(s1),
                        c.force_t.as_ptr().cast(),
                    ))
                }
            } else {
                zero
            };
            let gj = round_shr(mul_i32(g, tj), half, f);
            let gi = round_shr(mul_i32(g, ti), half, f);
            let fx = round_shr(mul_i32(fk, dx), half, f);
            let fy = round_shr(mul_i32(fk, dy), half, f);
            // Where a narrowing (or the negation of a force term) would saturate.
            let wide = _mm512_max_epi64(
                _mm512_max_epi64(_mm512_abs_epi64(gj), _mm512_abs_epi64(gi)),
                _mm512_max_epi64(_mm512_abs_epi64(fx), _mm512_abs_epi64(fy)),
            );
            flag |= _mm512_cmpgt_epi64_mask(wide, max);
            if flag & m != 0 {
                return (done(mh, mx, my), Some(j));
            }
            mh = _mm512_mask_add_epi64(mh, m, mh, gj);
            mx = _mm512_mask_add_epi64(mx, m, mx, fx);
            my = _mm512_mask_add_epi64(my, m, my, fy);
            let o = j - win.from;
            // SAFETY: the window holds whole groups up to hi (asserted by the caller); the
            // lanes outside lo..hi add zero.
            unsafe {
                let p = win.h.as_mut_ptr().add(o).cast();
                let w = _mm512_loadu_si512(p);
                _mm512_storeu_si512(p, _mm512_mask_add_epi64(w, m, w, gi));
                let p = win.fx.as_mut_ptr().add(o).cast();
                let w = _mm512_loadu_si512(p);
                _mm512_storeu_si512(p, _mm512_mask_sub_epi64(w, m, w, fx));
                let p = win.fy.as_mut_ptr().add(o).cast();
                let w = _mm512_loadu_si512(p);
                _mm512_storeu_si512(p, _mm512_mask_sub_epi64(w, m, w, fy));
            }
            j += 8;
        }
        (done(mh, mx, my), None)
    }
}
