//! The pair loop of `interaction_avx512` written once over the portable lanes
//! ([`crate::num::simd::L8`]) for AVX2 and NEON: the same rules per lane on the raw bits
//! (offsets, `norm2_mul`'s s, the table cells, products rounded with ties away from zero,
//! terms added to i's sums and j's window entries) and the same hand-back of a group of
//! eight with a saturating lane. See `interaction_avx512` for each rule's reasons.

#[cfg(target_arch = "x86_64")]
use super::interaction_avx512::Tile;
use super::interaction_avx512::{Consts, Win};
use crate::field::BIAS;
use crate::num::simd::L8;

/// The pass's constants in lanes, for F fractional bits.
struct Frame<S: L8> {
    half: S::V,
    /// Roundings by a logical shift of the biased sum (see `rankine_lanes::BIAS`, exact for
    /// every product of two i32), less the bias's share after the shift (`lift`).
    half_biased: S::V,
    lift: S::V,
    low: S::V,
    k: S::V,
    k1: S::V,
    shift: S::V,
    cap: S::V,
}

impl<S: L8> Frame<S> {
    #[inline(always)]
    fn new<const F: i32>(s: S, c: &Consts) -> Self {
        Frame {
            half: s.splat(1 << (F - 1)),
            half_biased: s.splat((1 << (F - 1)) + BIAS),
            lift: s.splat(BIAS >> F),
            low: s.splat((1 << F) - 1),
            k: s.splat(c.inv_d2),
            k1: s.splat(c.inv_d1_2),
            shift: s.splat(c.shift as i64),
            cap: s.splat(c.cap),
        }
    }
}

/// `interaction_avx512::imp::pairs` on lanes, N candidates at a time (the caller has
/// asserted the bounds).
#[inline(always)]
pub(crate) fn pairs<S: L8, const CHECK: bool, const UNSIGNED: bool>(
    s: S,
    c: &Consts,
    i: usize,
    lo: usize,
    hi: usize,
    win: &mut Win,
) -> ([i64; 3], Option<usize>) {
    match c.frac {
        16 => pairs_f::<S, CHECK, UNSIGNED, 16>(s, c, i, lo, hi, win),
        8 => pairs_f::<S, CHECK, UNSIGNED, 8>(s, c, i, lo, hi, win),
        _ => ([0; 3], (lo < hi).then_some(lo)),
    }
}

/// `pairs` for F fractional bits (a constant: the shifts by F are immediate).
#[inline(always)]
fn pairs_f<S: L8, const CHECK: bool, const UNSIGNED: bool, const F: i32>(
    s: S,
    c: &Consts,
    i: usize,
    lo: usize,
    hi: usize,
    win: &mut Win,
) -> ([i64; 3], Option<usize>) {
    let (xi, yi, ti) = (
        s.splat(c.xs[i] as i64),
        s.splat(c.ys[i] as i64),
        s.splat(c.ts[i] as i64),
    );
    let fr = Frame::new::<F>(s, c);
    let (half, half_biased, lift, low) = (fr.half, fr.half_biased, fr.lift, fr.low);
    let (k, k1, shift, cap) = (fr.k, fr.k1, fr.shift, fr.cap);
    let (max, zero) = (s.splat(i32::MAX as i64), s.splat(0));
    let (mut mh, mut mx, mut my) = (zero, zero, zero);
    // Macros, not closures: a closure would not be compiled with the caller's target
    // features, and neither would the lane operations inlined into it.
    macro_rules! half_of {
        // half - [d < 0] + BIAS.
        ($d:expr) => {
            s.add(half_biased, s.sign($d))
        };
    }
    macro_rules! done {
        () => {
            [s.reduce_add(mh), s.reduce_add(mx), s.reduce_add(my)]
        };
    }
    let half_ti = half_of!(ti);
    let n = S::N;
    let all = ((1u32 << n) - 1) as u8;
    // Groups aligned to the window (entries from + N k), as the AVX-512 kernel's.
    let mut j = win.from + ((lo - win.from) & !(n - 1));
    while j < hi {
        let mut bits: u8 = if hi - j >= n {
            all
        } else {
            ((1u32 << (hi - j)) - 1) as u8
        };
        if lo > j {
            bits &= (0xffu32 << (lo - j)) as u8;
        }
        let m = s.mask(bits);
        macro_rules! ld {
            // SAFETY: j <= hi <= len (asserted by the caller) and the lanes of `bits` lie
            // in lo..hi.
            ($v:expr) => {
                unsafe { s.load_i32_masked($v, j, bits) }
            };
        }
        let (tj, dx, dy) = (ld!(c.ts), s.sub(ld!(c.xs), xi), s.sub(ld!(c.ys), yi));
        let n2 = s.add(s.mul_i32(dx, dx), s.mul_i32(dy, dy));
        let (nh, nl) = (s.srli::<F>(n2), s.and(n2, low));
        // norm2_mul: floor(n2 / 2^F) k + round(low(n2) k / 2^F), rounded by 2^F.
        macro_rules! scaled {
            ($k:expr) => {{
                let l = s.srli::<F>(s.add(s.mul_u32(nl, $k), half));
                let p = s.add(s.mul_u32(nh, $k), l);
                s.srli::<F>(s.add(p, half))
            }};
        }
        // The entry at the table cell of s (the zero cell from s >= 1 on).
        macro_rules! gather {
            ($t:expr, $v:expr) => {
                // SAFETY: a cell is min(s >> shift, cap) with s >= 0 (a logical shift), and
                // both tables hold cap + 1 entries (checked in `Consts::new`).
                unsafe { s.gather($t, s.min(s.srl($v, shift), cap)) }
            };
        }
        let sv = scaled!(k);
        let mut flag = s.gt(sv, max);
        let g = if c.heat { gather!(c.bell, sv) } else { zero };
        let fk = if c.force {
            let s1 = if c.same_range {
                sv
            } else {
                let s1 = scaled!(k1);
                flag = s.or(flag, s.gt(s1, max));
                s1
            };
            gather!(c.force_t, s1)
        } else {
            zero
        };
        // round_shr; with tables >= 0 the product's sign is read off the other factor.
        macro_rules! round {
            ($g:expr, $t:expr, $ht:expr) => {{
                let p = s.mul_i32($g, $t);
                let h = if UNSIGNED { $ht } else { half_of!(p) };
                s.sub(s.srli::<F>(s.add(p, h)), lift)
            }};
        }
        let gj = round!(g, tj, half_of!(tj));
        let gi = round!(g, ti, half_ti);
        let fx = round!(fk, dx, half_of!(dx));
        let fy = round!(fk, dy, half_of!(dy));
        if CHECK {
            let wide = s.max(s.max(s.abs(gj), s.abs(gi)), s.max(s.abs(fx), s.abs(fy)));
            flag = s.or(flag, s.gt(wide, max));
        }
        if s.any(s.and_m(flag, m)) {
            return (done!(), Some(j));
        }
        let (gj, gi, fx, fy) = (s.keep(m, gj), s.keep(m, gi), s.keep(m, fx), s.keep(m, fy));
        mh = s.add(mh, gj);
        mx = s.add(mx, fx);
        my = s.add(my, fy);
        let o = j - win.from;
        let (wh, wx, wy) = (
            &mut win.h[o..o + n],
            &mut win.fx[o..o + n],
            &mut win.fy[o..o + n],
        );
        s.store(s.add(s.load(wh), gi), wh);
        s.store(s.sub(s.load(wx), fx), wx);
        s.store(s.sub(s.load(wy), fy), wy);
        j += n;
    }
    (done!(), None)
}

/// `interaction_avx512::imp::tile` on lanes: the tile's N particles in the lanes, each
/// candidate broadcast, the directed terms into the particles' lanes, no checks (see
/// `Consts::tiles_apply`); the flags are the pass's, as there. Only AVX2 runs it (NEON
/// keeps the half blocks until its speed with tiles is measured).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn tile<
    S: L8,
    const HEAT: bool,
    const FORCE: bool,
    const SAME: bool,
    const POS: bool,
>(
    s: S,
    c: &Consts,
    t: &Tile,
) -> [[i64; 8]; 3] {
    match c.frac {
        16 => tile_f::<S, HEAT, FORCE, SAME, POS, 16>(s, c, t),
        8 => tile_f::<S, HEAT, FORCE, SAME, POS, 8>(s, c, t),
        _ => unreachable!("vector kernels for F = {}", c.frac),
    }
}

/// `tile` for F fractional bits.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn tile_f<
    S: L8,
    const HEAT: bool,
    const FORCE: bool,
    const SAME: bool,
    const POS: bool,
    const F: i32,
>(
    s: S,
    c: &Consts,
    t: &Tile,
) -> [[i64; 8]; 3] {
    let bits = ((1u32 << t.len) - 1) as u8;
    // SAFETY: the lanes of `bits` lie in t0..t0 + len (asserted by the caller).
    let (xi, yi) = unsafe {
        (
            s.load_i32_masked(c.xs, t.t0, bits),
            s.load_i32_masked(c.ys, t.t0, bits),
        )
    };
    // Coordinates in both dwords of each lane, and so the candidates' too (a 32-bit
    // broadcast): a 64-bit difference then holds the i32 offset in its low dword (which
    // the products read), and its high dword has the offset's sign (the borrow from the
    // low dword only moves it towards -1 for a negative offset and to no less than 0 for a
    // positive one), which the sign tests read.
    let (xi, yi) = (both_dwords(s, xi), both_dwords(s, yi));
    let fr = Frame::new::<F>(s, c);
    let (half, half_biased, low) = (fr.half, fr.half_biased, fr.low);
    let (k, k1, cap) = (fr.k, fr.k1, fr.cap);
    let zero = s.splat(0);
    let (mut mh, mut mx, mut my) = (zero, zero, zero);
    // Macros, not closures (see `pairs_f`).
    macro_rules! half_of {
        ($d:expr) => {
            s.add(half_biased, s.sign($d))
        };
    }
    // The cell of s: `scaled!` with its last shift by F + shift (the sum before it is not
    // negative, so the two logical shifts are one); nothing reads s itself, as no term can
    // saturate.
    let f_shift = s.splat(F as i64 + c.shift as i64);
    macro_rules! cell {
        ($nh:expr, $nl:expr, $k:expr) => {{
            let l = s.srli::<F>(s.add(s.mul_u32($nl, $k), half));
            s.srl(s.add(s.add(s.mul_u32($nh, $k), l), half), f_shift)
        }};
    }
    // The entry of each cell below the zero cell in its lane's low dword (all the products
    // read), 0 in the others (the zero cell's entry).
    macro_rules! gather {
        ($t:expr, $cell:expr) => {{
            let cell = $cell;
            // SAFETY: only the lanes below the zero cell `cap` are read, each at entries
            // cell and cell + 1 <= cap, and both tables hold cap + 1 entries (checked in
            // `Consts::new`).
            unsafe { s.gather_low($t, cell, s.gt(cap, cell)) }
        }};
    }
    // round_shr with the product's sign read off the other factor (the entry is >= 0),
    // lifted by BIAS >> F: the lifts come off the sums once, at the end.
    macro_rules! round_lifted {
        ($g:expr, $t:expr, $ht:expr) => {
            s.srli::<F>(s.add(s.mul_i32($g, $t), $ht))
        };
    }
    // SAFETY: the caller asserted every run and the tile within the positions, which all
    // three columns hold (checked in `Consts::new`).
    macro_rules! at {
        ($col:expr, $j:expr) => {
            unsafe { *$col.get_unchecked($j) }
        };
    }
    // A term kept in every lane, or in those of a mask.
    macro_rules! keep {
        (all, $v:expr) => {
            $v
        };
        ($m:ident, $v:expr) => {
            s.keep($m, $v)
        };
    }
    // The terms of candidate j, kept in the lanes of `$keep` (`all` or a mask).
    macro_rules! pair {
        ($j:expr, $keep:ident) => {{
            let j = $j;
            let dx = s.sub(s.splat_dwords(at!(c.xs, j)), xi);
            let dy = s.sub(s.splat_dwords(at!(c.ys, j)), yi);
            let n2 = s.add(s.mul_i32(dx, dx), s.mul_i32(dy, dy));
            let (nh, nl) = (s.srli::<F>(n2), s.and(n2, low));
            let cv = cell!(nh, nl, k);
            if HEAT {
                let tj = s.splat_dwords(at!(c.ts, j));
                let ht = if POS { half_biased } else { half_of!(tj) };
                mh = s.add(mh, keep!($keep, round_lifted!(gather!(c.bell, cv), tj, ht)));
            }
            if FORCE {
                let c1 = if SAME { cv } else { cell!(nh, nl, k1) };
                let fk = gather!(c.force_t, c1);
                mx = s.add(mx, keep!($keep, round_lifted!(fk, dx, half_of!(dx))));
                my = s.add(my, keep!($keep, round_lifted!(fk, dy, half_of!(dy))));
            }
        }};
    }
    for &(lo, hi) in &t.runs {
        for j in lo..hi {
            pair!(j, all);
        }
    }
    for j in t.t0..t.t0 + t.len {
        let m = s.mask(!(1u8 << (j - t.t0)));
        pair!(j, m);
    }
    // Each lane of the tile summed every candidate of the runs and the tile's others, each
    // term lifted once (wrapping sums: taking the lifts off at the end is exact).
    let runs: usize = t.runs.iter().map(|&(lo, hi)| hi - lo).sum();
    let lift = BIAS >> F;
    let lifted = s.sub(
        s.splat(((runs + t.len) as i64).wrapping_mul(lift)),
        s.keep(s.mask(bits), s.splat(lift)),
    );
    if HEAT {
        mh = s.sub(mh, lifted);
    }
    if FORCE {
        (mx, my) = (s.sub(mx, lifted), s.sub(my, lifted));
    }
    let mut out = [[0i64; 8]; 3];
    for (o, v) in out.iter_mut().zip([mh, mx, my]) {
        s.store(v, o);
    }
    out
}

/// Each lane's low dword (a sign-extended i32) in both its dwords.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn both_dwords<S: L8>(s: S, v: S::V) -> S::V {
    s.add(s.sll(v, s.splat(32)), s.and(v, s.splat(u32::MAX as i64)))
}

/// The entry points per instruction set (their features enabled, see `rankine_lanes`).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::{Consts, Tile, Win};
    use crate::num::simd::Avx2;

    #[target_feature(enable = "avx2")]
    pub(crate) fn pairs<const CHECK: bool, const UNSIGNED: bool>(
        s: Avx2,
        c: &Consts,
        i: usize,
        lo: usize,
        hi: usize,
        win: &mut Win,
    ) -> ([i64; 3], Option<usize>) {
        super::pairs::<Avx2, CHECK, UNSIGNED>(s, c, i, lo, hi, win)
    }

    #[target_feature(enable = "avx2")]
    pub(crate) fn tile<const HEAT: bool, const FORCE: bool, const SAME: bool, const POS: bool>(
        s: Avx2,
        c: &Consts,
        t: &Tile,
    ) -> [[i64; 8]; 3] {
        super::tile::<Avx2, HEAT, FORCE, SAME, POS>(s, c, t)
    }
}

#[cfg(target_arch = "aarch64")]
pub(crate) mod neon {
    use super::{Consts, Win};
    use crate::num::simd::Neon;

    #[target_feature(enable = "neon")]
    pub(crate) fn pairs<const CHECK: bool, const UNSIGNED: bool>(
        s: Neon,
        c: &Consts,
        i: usize,
        lo: usize,
        hi: usize,
        win: &mut Win,
    ) -> ([i64; 3], Option<usize>) {
        super::pairs::<Neon, CHECK, UNSIGNED>(s, c, i, lo, hi, win)
    }
}
