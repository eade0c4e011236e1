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

use super::interaction_lanes as lanes;
#[cfg(target_arch = "x86_64")]
use crate::num::simd::Avx2;
#[cfg(target_arch = "aarch64")]
use crate::num::simd::Neon;
use crate::num::vector::{Kernels, Path};
use rayon::prelude::*;

/// The constants of one neighbour pass, raw.
pub struct Consts<'a> {
    /// The kernels that run (never scalar: then there is no `Consts`).
    path: Path,
    pub(crate) frac: u32,
    pub(crate) inv_d2: i64,
    pub(crate) inv_d1_2: i64,
    pub(crate) same_range: bool,
    pub(crate) heat: bool,
    pub(crate) force: bool,
    /// F minus the table's bits: a cell is `s >> shift`.
    pub(crate) shift: u32,
    /// The index of the zero cell.
    pub(crate) cap: i64,
    /// No term can saturate (see `new`): the kernel leaves out those checks.
    pub(crate) terms_safe: bool,
    /// No table entry is negative: a term's sign is its other factor's.
    pub(crate) nonnegative: bool,
    /// No temperature is negative: a heat term's rounding adds `half` whatever the pair
    /// (read by the tiles, which only x86-64 runs).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) temps_nonnegative: bool,
    /// Both tables' zero cell holds 0 (as built): the tiles read no entry for it.
    zero_cell: bool,
    pub(crate) bell: &'a [i32],
    pub(crate) force_t: &'a [i32],
    pub(crate) xs: &'a [i32],
    pub(crate) ys: &'a [i32],
    pub(crate) ts: &'a [i32],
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
    pub kernels: Kernels,
    pub frac: u32,
    pub inv_d2: i32,
    pub inv_d1_2: i32,
    pub same_range: bool,
    pub heat: bool,
    pub force: bool,
    pub table_bits: u32,
    /// The largest |entry| of the bell table, and `force_bound` of the force table.
    pub bell_peak: i32,
    pub force_bound: i64,
    pub nonnegative: bool,
    pub bell: &'a [i32],
    pub force_t: &'a [i32],
    pub xs: &'a [i32],
    pub ys: &'a [i32],
    pub ts: &'a [i32],
}

/// A bound on |round(f d)| (raw) over the pairs the force table can be read for: s1 =
/// `norm2_mul` of n2 = dx² + dy² by k1 (1/D1², raw) exceeds (n2 / 2^F - 1) k1 / 2^F - 1,
/// so the pairs of a cell whose s1 are at most s_max have
/// n2 < (floor((s_max + 1) 2^F / k1) + 2) 2^F and |d| <= sqrt(n2); `shift` is F less the
/// table's bits. Near the centre f is large but d small: their product stays near the bell.
pub fn force_bound(frac: u32, shift: u32, k1: i64, force: &[i32]) -> i64 {
    if k1 <= 0 || frac > 17 || shift > frac {
        return i64::MAX;
    }
    // In u64: s_max < 2^18, so n2 < 2^(2F+19) <= 2^53, d < 2^27 and |f| d < 2^58.
    let mut worst = 0u64;
    for (i, &f) in force.iter().enumerate().filter(|&(_, &f)| f != 0) {
        let s_max = ((i as u64 + 1) << shift) - 1;
        let n2 = (((s_max + 1) << frac) / k1 as u64 + 2) << frac;
        let d = n2.isqrt() + 1;
        worst = worst.max(((f.unsigned_abs() as u64 * d) >> frac) + 1);
    }
    worst.min(i64::MAX as u64) as i64
}

/// The least and the greatest of `v` ((0, 0) if empty), by parallel chunks: the checks of
/// every position and temperature ran on one thread while the other waited.
fn extent(v: &[i32]) -> (i32, i32) {
    if v.is_empty() {
        return (0, 0);
    }
    let both = |a: (i32, i32), b: (i32, i32)| (a.0.min(b.0), a.1.max(b.1));
    v.par_chunks(super::interaction::CHUNK)
        .map(|c| c.iter().fold((i32::MAX, i32::MIN), |e, &x| both(e, (x, x))))
        .reduce(|| (i32::MAX, i32::MIN), both)
}

impl<'a> Consts<'a> {
    /// `None` unless vector kernels run and every position lies within 2^(F+5) in
    /// magnitude (32 units for I16F16): then no offset saturates, the offsets of a pair are
    /// exact negatives, and dx² + dy² < 2^(2F+13) keeps the products of s in 64 bits.
    pub fn new(r: Raw<'a>) -> Option<Self> {
        // The AVX-512 kernel's safety rests on this: `Kernels` names only paths this CPU
        // has.
        if !r.kernels.vector()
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
        let within = |(lo, hi): (i32, i32)| (lo as i64).abs() < b && (hi as i64).abs() < b;
        if !within(extent(r.xs)) || !within(extent(r.ys)) {
            return None;
        }
        let least_t = extent(r.ts).0;
        // The heat terms round(g t) with g <= 1 and no temperature at i32::MIN stay within
        // |t| <= i32::MAX; the force terms within `force_bound`. Then no term saturates,
        // nor does the negation of a force term.
        let heat_safe = !r.heat || (r.bell_peak <= 1 << r.frac && least_t != i32::MIN);
        let force_safe = !r.force || r.force_bound <= i32::MAX as i64;
        Some(Consts {
            path: r.kernels.path(),
            frac: r.frac,
            inv_d2: r.inv_d2 as i64,
            inv_d1_2: r.inv_d1_2 as i64,
            same_range: r.same_range,
            heat: r.heat,
            force: r.force,
            shift: r.frac - r.table_bits,
            cap: r.bell.len() as i64 - 1,
            terms_safe: heat_safe && force_safe,
            nonnegative: r.nonnegative,
            temps_nonnegative: least_t >= 0,
            zero_cell: r.bell.last() == Some(&0) && r.force_t.last() == Some(&0),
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
        // Each kernel in its four forms: with or without the term checks, for tables of
        // any sign or none negative.
        macro_rules! forms {
            ($($k:ident)::+, $($s:expr)?) => {
                match (self.terms_safe, self.nonnegative) {
                    (true, true) => $($k)::+::<false, true>($($s,)? self, i, lo, hi, win),
                    (true, false) => $($k)::+::<false, false>($($s,)? self, i, lo, hi, win),
                    (false, true) => $($k)::+::<true, true>($($s,)? self, i, lo, hi, win),
                    (false, false) => $($k)::+::<true, false>($($s,)? self, i, lo, hi, win),
                }
            };
        }
        let none = || ([0; 3], (lo < hi).then_some(lo));
        match self.path {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `path` comes from a `Kernels`, which names only paths this CPU has;
            // the asserts bound every access.
            Path::Avx512 => unsafe { forms!(imp::pairs,) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the token exists only where the CPU has AVX2; the asserts as above.
            Path::Avx2 => match Avx2::new() {
                Some(s) => unsafe { forms!(lanes::avx2::pairs, s) },
                None => none(),
            },
            #[cfg(target_arch = "aarch64")]
            // SAFETY: as for AVX2.
            Path::Neon => match Neon::new() {
                Some(s) => unsafe { forms!(lanes::neon::pairs, s) },
                None => none(),
            },
            _ => none(),
        }
    }
}

/// The candidates of one tile (see `interaction_tiles`): runs whose every candidate pairs
/// with every particle of the tile, and the tile itself (from t0, len particles), whose
/// lanes skip their own particle.
pub struct Tile {
    pub t0: usize,
    pub len: usize,
    pub runs: [(usize, usize); 4],
}

impl Consts<'_> {
    /// Whether the tiles apply: the AVX-512 or AVX2 kernels (NEON's speed with them is
    /// unmeasured: it keeps the half blocks), tables without negative entries (as
    /// the paper's kernels are; a term's rounding then reads its sign off the other factor)
    /// and with 0 in their zero cell,
    /// and no term of any pair can saturate (the scalar rules would count nothing), so they
    /// need no checks and no hand-back.
    /// (s cannot saturate either where the caller uses them: within three cells,
    /// `interaction::trim_width`.) On AVX2 the tiles (of four) measured no faster than the
    /// half blocks (4.38-4.83 s against 4.39-4.49 s, campfire_100k, 250 steps, one thread).
    pub fn tiles_apply(&self) -> bool {
        matches!(self.path, Path::Avx512 | Path::Avx2)
            && self.terms_safe
            && self.nonnegative
            && self.zero_cell
    }

    /// Particles per tile: the kernel's lanes (eight on AVX-512, four on AVX2).
    pub fn tile_width(&self) -> usize {
        if self.path == Path::Avx2 {
            4
        } else {
            8
        }
    }

    /// The directed sums (heat, fx, fy) of the tile's particles over its candidates, lane k
    /// for particle t0 + k (lanes from `len` on are not sums).
    pub fn tile(&self, t: &Tile) -> [[i64; 8]; 3] {
        assert!(self.tiles_apply());
        assert!(t.len >= 1 && t.len <= self.tile_width() && t.t0 + t.len <= self.xs.len());
        assert!(t
            .runs
            .iter()
            .all(|&(lo, hi)| lo <= hi && hi <= self.xs.len()));
        #[cfg(target_arch = "x86_64")]
        {
            // One loop per combination of the pass's flags, so that none is tested per
            // candidate.
            macro_rules! forms {
                ($k:ident, $($a:expr),*) => {
                    match (self.heat, self.force, self.same_range, self.temps_nonnegative) {
                        (true, true, true, true) => $k::<true, true, true, true>($($a),*),
                        (true, true, true, false) => $k::<true, true, true, false>($($a),*),
                        (true, true, false, true) => $k::<true, true, false, true>($($a),*),
                        (true, true, false, false) => $k::<true, true, false, false>($($a),*),
                        (true, false, true, true) => $k::<true, false, true, true>($($a),*),
                        (true, false, true, false) => $k::<true, false, true, false>($($a),*),
                        (true, false, false, true) => $k::<true, false, false, true>($($a),*),
                        (true, false, false, false) => $k::<true, false, false, false>($($a),*),
                        (false, true, true, true) => $k::<false, true, true, true>($($a),*),
                        (false, true, true, false) => $k::<false, true, true, false>($($a),*),
                        (false, true, false, true) => $k::<false, true, false, true>($($a),*),
                        (false, true, false, false) => $k::<false, true, false, false>($($a),*),
                        (false, false, true, true) => $k::<false, false, true, true>($($a),*),
                        (false, false, true, false) => $k::<false, false, true, false>($($a),*),
                        (false, false, false, true) => $k::<false, false, false, true>($($a),*),
                        (false, false, false, false) => $k::<false, false, false, false>($($a),*),
                    }
                };
            }
            match self.path {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `path` comes from a `Kernels`, which names only paths this CPU has;
                // the asserts bound every access.
                Path::Avx512 => unsafe {
                    use imp::tile;
                    forms!(tile, self, t)
                },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: the token exists only where the CPU has AVX2; the asserts as above.
                Path::Avx2 => match Avx2::new() {
                    Some(s) => unsafe {
                        use lanes::avx2::tile;
                        forms!(tile, s, self, t)
                    },
                    None => unreachable!("AVX2 kernels chosen on a CPU without AVX2"),
                },
                _ => unreachable!("tiles on {}", self.path.name()),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("tiles on {}", self.path.name())
    }
}

#[cfg(target_arch = "x86_64")]
mod imp {
    use super::{Consts, Tile, Win};
    use crate::num::lanes::{mul_i32, mul_u32, round_shr};
    use std::arch::x86_64::*;

    /// `norm2_mul` of n2 = nh 2^F + nl by k: floor(n2 / 2^F) k + round(low(n2) k / 2^F),
    /// rounded by 2^F (f holds F, half 2^(F-1)).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn norm2_mul(nh: __m512i, nl: __m512i, k: __m512i, half: __m512i, f: __m512i) -> __m512i {
        norm2_mul_shr(nh, nl, k, half, f, f)
    }

    /// `norm2_mul` shifted right by `last` - F more: the cell of s for `last` = F + shift
    /// (the sum before the last shift is not negative, so the two logical shifts are one).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn norm2_mul_shr(
        nh: __m512i,
        nl: __m512i,
        k: __m512i,
        half: __m512i,
        f: __m512i,
        last: __m512i,
    ) -> __m512i {
        let l = _mm512_srlv_epi64(_mm512_add_epi64(mul_u32(nl, k), half), f);
        let p = _mm512_add_epi64(mul_u32(nh, k), l);
        _mm512_srlv_epi64(_mm512_add_epi64(p, half), last)
    }

    // No avx512dq: LLVM would turn the 32x32 products into the slower vpmullq.
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(super) fn pairs<const CHECK: bool, const UNSIGNED: bool>(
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
        let one = _mm512_set1_epi64(1);
        let half_of =
            |d: __m512i| _mm512_mask_sub_epi64(half, _mm512_cmplt_epi64_mask(d, zero), half, one);
        let half_ti = half_of(ti);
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
            let scaled = |k: __m512i| norm2_mul(nh, nl, k, half, f);
            // The table cell of s (the zero cell from s >= 1 on).
            let cell = |s: __m512i| _mm512_min_epi64(_mm512_srlv_epi64(s, shift), cap);
            let mut flag: __mmask8 = 0;
            // s always (the scalar loop computes it for its range skip, and counts its
            // saturation).
            let s = scaled(k);
            flag |= _mm512_cmpgt_epi64_mask(s, max);
            // The table entries at the cells of s (at most `cap`, the last index of both).
            let gather = |t: &[i32], s: __m512i| {
                // SAFETY: a cell is min(s >> shift, cap) with s >= 0, and both tables hold
                // cap + 1 entries (checked in `new`).
                unsafe {
                    _mm512_cvtepi32_epi64(_mm512_i64gather_epi32::<4>(cell(s), t.as_ptr().cast()))
                }
            };
            let g = if c.heat { gather(c.bell, s) } else { zero };
            let fk = if c.force {
                let s1 = if c.same_range {
                    s
                } else {
                    let s1 = scaled(k1);
                    flag |= _mm512_cmpgt_epi64_mask(s1, max);
                    s1
                };
                gather(c.force_t, s1)
            } else {
                zero
            };
            // round_shr; with tables >= 0 the product's sign is read off the other factor
            // (a compare on another port than the shift; with a zero entry the rounding of
            // 0 is 0 either way).
            let round = |g: __m512i, t: __m512i, ht: __m512i| {
                if UNSIGNED {
                    _mm512_srav_epi64(_mm512_add_epi64(mul_i32(g, t), ht), f)
                } else {
                    round_shr(mul_i32(g, t), half, f)
                }
            };
            let gj = round(g, tj, half_of(tj));
            let gi = round(g, ti, half_ti);
            let fx = round(fk, dx, half_of(dx));
            let fy = round(fk, dy, half_of(dy));
            if CHECK {
                // Where a narrowing (or the negation of a force term) would saturate.
                let wide = _mm512_max_epi64(
                    _mm512_max_epi64(_mm512_abs_epi64(gj), _mm512_abs_epi64(gi)),
                    _mm512_max_epi64(_mm512_abs_epi64(fx), _mm512_abs_epi64(fy)),
                );
                flag |= _mm512_cmpgt_epi64_mask(wide, max);
            }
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

    /// See [`Consts::tile`]: the tile's eight particles in the lanes, each candidate j
    /// broadcast to all of them; the directed terms of (i, j) into lane i (the scalar rules'
    /// offsets x_j - x_i, the same s, cells and roundings as `pairs`), no checks (see
    /// `tiles_apply`).
    /// `HEAT`, `FORCE`, `SAME`: the pass's `heat`, `force` and `same_range`; `POS`: its
    /// `temps_nonnegative`.
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(super) fn tile<const HEAT: bool, const FORCE: bool, const SAME: bool, const POS: bool>(
        c: &Consts,
        t: &Tile,
    ) -> [[i64; 8]; 3] {
        let lanes = ((1u32 << t.len) - 1) as u8;
        // SAFETY: the lanes of `lanes` lie in t0..t0 + len (asserted by the caller).
        let ld = |s: &[i32]| unsafe {
            _mm512_cvtepi32_epi64(_mm256_maskz_loadu_epi32(lanes, s.as_ptr().add(t.t0)))
        };
        // Coordinates in both dwords of each lane: an offset taken in dwords (|d| < 2^31
        // within the coordinate bound) is then in both dwords too, where the products read
        // the low one and the sign tests the high one, and a candidate's coordinate is a
        // broadcast from memory rather than a sign extension and a move across.
        let both = |v: __m512i| _mm512_shuffle_epi32::<0xa0>(v);
        let (xi, yi) = (both(ld(c.xs)), both(ld(c.ys)));
        let f = _mm512_set1_epi64(c.frac as i64);
        let half = _mm512_set1_epi64(1 << (c.frac - 1));
        let low = _mm512_set1_epi64((1 << c.frac) - 1);
        let (k, k1) = (_mm512_set1_epi64(c.inv_d2), _mm512_set1_epi64(c.inv_d1_2));
        let f_shift = _mm512_set1_epi64((c.frac + c.shift) as i64);
        let cap = _mm512_set1_epi64(c.cap);
        let zero = _mm512_setzero_si512();
        let one = _mm512_set1_epi64(1);
        let half_of =
            |d: __m512i| _mm512_mask_sub_epi64(half, _mm512_cmplt_epi64_mask(d, zero), half, one);
        // round_shr with the product's sign read off t (the table entry g >= 0).
        let round = |g: __m512i, t: __m512i, ht: __m512i| {
            _mm512_srav_epi64(_mm512_add_epi64(mul_i32(g, t), ht), f)
        };
        let (mut mh, mut mx, mut my) = (zero, zero, zero);
        // A candidate's value in every dword. SAFETY: the caller asserted every run and the
        // tile within the positions, which all three columns hold (checked in `new`).
        let at = |col: &[i32], j: usize| unsafe { _mm512_set1_epi32(*col.get_unchecked(j)) };
        // The terms of candidate j in the lanes of m.
        let mut pair = |j: usize, m: __mmask8| {
            let dx = _mm512_sub_epi32(at(c.xs, j), xi);
            let dy = _mm512_sub_epi32(at(c.ys, j), yi);
            let n2 = _mm512_add_epi64(mul_i32(dx, dx), mul_i32(dy, dy));
            let (nh, nl) = (_mm512_srlv_epi64(n2, f), _mm512_and_si512(n2, low));
            // The cell of s (nothing reads s itself: no term can saturate).
            let cell_of = |k: __m512i| norm2_mul_shr(nh, nl, k, half, f, f_shift);
            // The entry of each live cell in its lane's low dword, which is all the products
            // read: a qword read at the entry's place (its high dword is the next entry)
            // spares the sign extension of a dword gather.
            let gather = |t: &[i32], cell: __m512i| {
                let live = _mm512_cmplt_epi64_mask(cell, cap);
                // SAFETY: only the lanes below the zero cell `cap` are read, each the 8
                // bytes of entries cell and cell + 1 <= cap, and both tables hold cap + 1
                // entries (checked in `Consts::new`); the others are 0, the zero cell's
                // entry.
                unsafe { _mm512_mask_i64gather_epi64::<4>(zero, live, cell, t.as_ptr().cast()) }
            };
            let cell = cell_of(k);
            if HEAT {
                let tj = at(c.ts, j);
                // half - [t_j < 0] (t_j fills both dwords, so its lane's sign is its own).
                let ht = if POS { half } else { half_of(tj) };
                let g = round(gather(c.bell, cell), tj, ht);
                mh = _mm512_mask_add_epi64(mh, m, mh, g);
            }
            if FORCE {
                let cell1 = if SAME { cell } else { cell_of(k1) };
                let fk = gather(c.force_t, cell1);
                mx = _mm512_mask_add_epi64(mx, m, mx, round(fk, dx, half_of(dx)));
                my = _mm512_mask_add_epi64(my, m, my, round(fk, dy, half_of(dy)));
            }
        };
        for &(lo, hi) in &t.runs {
            for j in lo..hi {
                pair(j, 0xff);
            }
        }
        for j in t.t0..t.t0 + t.len {
            pair(j, !(1u8 << (j - t.t0)));
        }
        let mut out = [[0i64; 8]; 3];
        // SAFETY: eight i64 into each row.
        unsafe {
            for (o, v) in out.iter_mut().zip([mh, mx, my]) {
                _mm512_storeu_si512(o.as_mut_ptr().cast(), v);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::num::{Real, I16F16};
    use crate::particle::kernel_table::KernelTables;
    use crate::particle::kernels::{inv_square, scaled_dist2};
    use crate::rng::Stream;

    /// No pair within the coordinate bound gives a force term beyond `force_bound`: offsets
    /// over every scale from the centre (where f is largest) to past D1, for ranges D1 from
    /// a few raw units up, exact and coarse tables.
    #[test]
    fn force_bound_is_sound() {
        type N = I16F16;
        let mut rng = Stream::new(5, 9);
        for (num, den) in [(267, 10000), (2, 100), (8, 100), (1, 2), (3, 1)] {
            for bits in [16u32, 10, 6] {
                let d1 = N::ratio(num, den);
                let t = KernelTables::with_bits(d1, inv_square(d1), bits);
                let k1 = inv_square(d1);
                let (_, _, force) = t.columns().expect("a table");
                let raw: Vec<i32> = force.iter().map(|f| f.to_bits()).collect();
                let bound = super::force_bound(16, 16 - bits, k1.to_bits() as i64, &raw);
                let mut seen = 0i64;
                for _ in 0..40_000 {
                    // |d| up to 2 D1, on a log scale down to a raw unit.
                    let scale = d1.mul_ratio(2, 1 << rng.below(16));
                    let (dx, dy) = (rng.range(scale.neg(), scale), rng.range(scale.neg(), scale));
                    let f = t.force(scaled_dist2(dx, dy, k1));
                    for d in [dx, dy] {
                        let term = (f.mul(d).to_bits() as i64).abs();
                        assert!(term <= bound, "D1={d1:?} bits={bits}: {term} > {bound}");
                        seen = seen.max(term);
                    }
                }
                assert!(
                    seen > 0 && bound <= i32::MAX as i64,
                    "D1={d1:?}: {seen} {bound}"
                );
            }
        }
    }
}
