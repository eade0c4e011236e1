//! The Rankine sum of [`super::FieldView::velocity_at`] by AVX-512, for the formats stored
//! in 32 bits with F fractional bits: eight vortices at a time for one point (`sum`, the
//! vortex centres' velocities, which leave one vortex out), or eight points at a time
//! against each vortex in turn (`sum_block`, the particles).
//!
//! Each lane follows the scalar rules on the raw bits exactly: offsets in i64, `r2` as the
//! sum of the two rounded squares (compared with R²), the core's `omega` or the tail's
//! `k ~ round(|Γ| 2^2F / (dx² + dy²))` of `num::recip` (integer SIMD has no division;
//! that rule is a chord seed and one unsigned Newton step, made for lanes) signed by Γ, then
//! `round(c dy)` and `round(c dx)` with ties away from zero, summed with wrapping i64 adds.
//! A lane where the scalar code would saturate marks the point: the caller then runs the
//! scalar loop, which counts the saturation. So the sums are the scalar ones, bit for bit.

use super::rankine_lanes as lanes;
#[cfg(target_arch = "x86_64")]
use crate::num::simd::Avx2;
#[cfg(target_arch = "aarch64")]
use crate::num::simd::Neon;
use crate::num::vector::{Kernels, Path};
pub(crate) use lanes::Plan;

/// The vortex constants of a [`super::FieldView`] widened to the kernel's i64 lanes, with
/// `|Γ|` (the tail's numerator over 2^2F) precomputed.
#[derive(Clone, Debug, Default)]
pub struct Wide {
    pub(crate) x: Vec<i64>,
    pub(crate) y: Vec<i64>,
    pub(crate) r2: Vec<i64>,
    pub(crate) omega: Vec<i64>,
    pub(crate) gamma: Vec<i64>,
    pub(crate) gabs: Vec<i64>,
    pub(crate) frac: u32,
    /// Every centre lies within `bound(frac)` (see [`sum`]); else the kernel is not used.
    in_bounds: bool,
    /// The kernels that run, from the `Kernels` of `build` (which names only paths this
    /// CPU has).
    path: Path,
    /// The same vortices for `sum_block`, those turning with Γ >= 0 first.
    pub(crate) by_sign: BySign,
}

/// Vortex constants for `sum_block`: magnitudes (the sign is applied to each group's sums,
/// as `mul` is sign-symmetric) and the core test's bounds on dx² + dy² (raw, 2F fractional
/// bits): `n2 <= inside` is in the core and `n2 >= outside` outside whatever the rounding of
/// the squares (r2 lies in ((n2 + 2^F) / 2^F - 2, (n2 + 2^F) / 2^F]); between them the
/// rounded r2 decides.
#[derive(Clone, Debug, Default)]
pub(crate) struct BySign {
    pub(crate) x: Vec<i64>,
    pub(crate) y: Vec<i64>,
    pub(crate) r2: Vec<i64>,
    /// r2 + 1: `r2 <= R2` is `R2 + 1 > r2`, one compare on AVX2.
    pub(crate) r2_next: Vec<i64>,
    pub(crate) inside: Vec<i64>,
    pub(crate) outside: Vec<i64>,
    pub(crate) omega: Vec<i64>,
    pub(crate) gabs: Vec<i64>,
    /// How many come first (Γ >= 0).
    pub(crate) positive: usize,
    /// Ω and Γ agree in sign for every vortex (always, as both are v_R's sign times the
    /// rotation's) and their magnitudes fit 31 bits; else `sum_block` is not used.
    signs_agree: bool,
    /// No pair with a point within the bounds can saturate (see `cannot_saturate`): the
    /// kernel then leaves out its saturation checks.
    cannot_saturate: bool,
}

/// Whether no point within the coordinate bound can make the vortex's terms saturate, from
/// bounds on dx² + dy² = n2 (raw, 2F fractional bits): in the core n2 < `outside`, so
/// |Ω dy| <= Ω sqrt(outside); in the tail n2 > `inside`, the quotient (never above the
/// exactly rounded one, `num::recip`) q <= |Γ| 2^2F / n2 + 1/2 stays below |Γ| 2^2F / (inside + 1) + 1 and
/// |q dy| <= q sqrt(n2) <= |Γ| 2^2F / sqrt(inside + 1) + sqrt(n2) / 2, with n2 < 2^(2F+13).
/// Each rounded term is then at most that over 2^F, plus one.
fn cannot_saturate(frac: u32, inside: i64, outside: i64, omega: i64, gabs: i64) -> bool {
    let max = i32::MAX as u128;
    let unit = 1u128 << frac;
    let core = (omega as u128) * ((outside.max(0) as u128).isqrt() + 1) / unit + 1;
    if inside + 1 < 1 {
        return core <= max && gabs == 0;
    }
    let n_lo = (inside + 1) as u128;
    let g = (gabs as u128) << (2 * frac);
    let q_max = g / n_lo + 1;
    let tail = (g / n_lo.isqrt() + (1u128 << (frac + 7))) / unit + 1;
    core <= max && q_max <= max && tail <= max
}

/// Coordinates below 2^(F+5) in magnitude (32 units) keep |dx| < 2^(F+6), so the offsets,
/// the rounded squares and their sum cannot saturate and dx² + dy² < 2^(2F+13) fits the
/// lanes' products: those checks leave the pair loop.
fn bound(frac: u32) -> i64 {
    1 << (frac + 5)
}

impl Wide {
    /// Refills from the raw bits of the view's columns (`frac` fractional bits, at most 17),
    /// for the vector kernels of `kernels`.
    pub fn build(&mut self, kernels: Kernels, frac: u32, cols: [&[i32]; 5]) {
        let [x, y, r2, om, ga] = cols;
        let wide = |v: &mut Vec<i64>, s: &[i32]| {
            v.clear();
            v.extend(s.iter().map(|&a| a as i64));
        };
        wide(&mut self.x, x);
        wide(&mut self.y, y);
        wide(&mut self.r2, r2);
        wide(&mut self.omega, om);
        wide(&mut self.gamma, ga);
        self.gabs.clear();
        self.gabs.extend(ga.iter().map(|&g| (g as i64).abs()));
        self.frac = frac;
        let b = bound(frac);
        self.path = kernels.path();
        self.in_bounds = self.path != Path::Scalar
            && frac <= 17
            && x.iter().chain(y).all(|&c| (c as i64).abs() < b);
        let bs = &mut self.by_sign;
        for c in [
            &mut bs.x,
            &mut bs.y,
            &mut bs.r2,
            &mut bs.r2_next,
            &mut bs.inside,
            &mut bs.outside,
            &mut bs.omega,
            &mut bs.gabs,
        ] {
            c.clear();
        }
        let fits = |v: i32| v != i32::MIN;
        bs.signs_agree = om
            .iter()
            .zip(ga)
            .all(|(&o, &g)| (o as i64) * (g as i64) >= 0 && fits(o) && fits(g));
        let negative = |k: usize| ga[k] < 0 || (ga[k] == 0 && om[k] < 0);
        let order = (0..x.len()).filter(|&k| !negative(k));
        bs.positive = order.clone().count();
        let unit = 1i64 << frac;
        for k in order.chain((0..x.len()).filter(|&k| negative(k))) {
            let r2c = r2[k] as i64;
            bs.x.push(x[k] as i64);
            bs.y.push(y[k] as i64);
            bs.r2.push(r2c);
            bs.r2_next.push(r2c + 1);
            bs.inside.push(r2c * unit - unit);
            bs.outside.push((r2c + 1) * unit);
            bs.omega.push((om[k] as i64).abs());
            bs.gabs.push((ga[k] as i64).abs());
        }
        bs.cannot_saturate = (0..bs.x.len())
            .all(|k| cannot_saturate(frac, bs.inside[k], bs.outside[k], bs.omega[k], bs.gabs[k]));
    }

    pub fn clear(&mut self) {
        self.x.clear();
        self.in_bounds = false;
    }

    /// Whether `sum_block` runs a kernel that plans by the block's bounding box (the lanes
    /// kernels of AVX2 and NEON; the AVX-512 one does not).
    pub fn uses_bounds(&self) -> bool {
        self.in_bounds && matches!(self.path, Path::Avx2 | Path::Neon)
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// The wide sums (Σ vx, Σ vy) at (px, py) over every vortex but `skip`, or `None` when the
/// kernel does not apply (scalar kernels, a point or centre out of bounds) or a pair needs
/// the scalar rules (a saturation).
#[inline]
pub fn sum(w: &Wide, px: i32, py: i32, skip: Option<usize>) -> Option<(i64, i64)> {
    let b = bound(w.frac);
    if !w.in_bounds || (px as i64).abs() >= b || (py as i64).abs() >= b {
        return None;
    }
    let skip = skip.unwrap_or(usize::MAX);
    match w.path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `path` comes from a `Kernels`, which names only paths this CPU has.
        Path::Avx512 => unsafe { imp::sum(w, px, py, skip) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the token is made only where the CPU has AVX2.
        Path::Avx2 => Avx2::new().and_then(|s| unsafe { lanes::avx2::sum(s, w, px, py, skip) }),
        #[cfg(target_arch = "aarch64")]
        // SAFETY: the token is made only where the CPU has NEON.
        Path::Neon => Neon::new().and_then(|s| unsafe { lanes::neon::sum(s, w, px, py, skip) }),
        _ => None,
    }
}

/// The wide sums (Σ vx, Σ vy) at each of M points (8, or `rankine_lanes::PLANNED` where the
/// kernel plans by the points' box; AVX-512 takes them eight at a time) over every vortex,
/// or `None` when the kernel does not apply (scalar kernels, a point or centre out of bounds) or a pair needs
/// the scalar rules.
#[inline]
pub fn sum_block<const M: usize>(
    w: &Wide,
    px: &[i32; M],
    py: &[i32; M],
    plan: &mut lanes::Plan,
) -> Option<([i64; M], [i64; M])> {
    let b = bound(w.frac);
    let inside = |c: &i32| (*c as i64).abs() < b;
    if !w.in_bounds || !w.by_sign.signs_agree || !px.iter().chain(py).all(inside) {
        return None;
    }
    let check = !w.by_sign.cannot_saturate;
    match w.path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `sum`.
        Path::Avx512 => {
            let (mut ox, mut oy) = ([0i64; M], [0i64; M]);
            for h in (0..M).step_by(8) {
                let (x, y) = (px[h..h + 8].try_into().ok()?, py[h..h + 8].try_into().ok()?);
                // SAFETY: as in `sum`.
                let (a, b) = unsafe {
                    if check {
                        imp::sum_block::<true>(w, x, y)
                    } else {
                        imp::sum_block::<false>(w, x, y)
                    }
                }?;
                ox[h..h + 8].copy_from_slice(&a);
                oy[h..h + 8].copy_from_slice(&b);
            }
            Some((ox, oy))
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `sum`.
        Path::Avx2 => Avx2::new().and_then(|s| unsafe {
            if check {
                lanes::avx2::sum_block::<true, M>(s, w, px, py, plan)
            } else {
                lanes::avx2::sum_block::<false, M>(s, w, px, py, plan)
            }
        }),
        #[cfg(target_arch = "aarch64")]
        // SAFETY: as in `sum`.
        Path::Neon => Neon::new().and_then(|s| unsafe {
            if check {
                lanes::neon::sum_block::<true, M>(s, w, px, py, plan)
            } else {
                lanes::neon::sum_block::<false, M>(s, w, px, py, plan)
            }
        }),
        _ => None,
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod imp {
    use super::Wide;
    use crate::num::lanes::{mul_i32, mul_u32, round_shr, shl_var, shr_var};
    use crate::num::recip::{SEED_DROP, SEED_FROM_DN};
    use std::arch::x86_64::*;

    /// The seed tables of `num::recip` in registers: each as two halves of 16 dwords.
    #[derive(Clone, Copy)]
    pub(crate) struct Seeds {
        at: (__m512i, __m512i),
        drop: (__m512i, __m512i),
    }

    impl Seeds {
        #[inline]
        #[target_feature(enable = "avx512f")]
        pub(crate) fn load() -> Seeds {
            let halves = |t: &[i32; 32]| {
                // SAFETY: reads 16 + 16 i32 from a 32-entry array.
                unsafe {
                    (
                        _mm512_loadu_si512(t.as_ptr().cast()),
                        _mm512_loadu_si512(t.as_ptr().add(16).cast()),
                    )
                }
            };
            Seeds {
                at: halves(&SEED_FROM_DN),
                drop: halves(&SEED_DROP),
            }
        }
    }

    /// A 32-entry table read per lane by the low five bits of each qword's low dword (the
    /// permute reads no more of an index): the entry in the low dword, the upper dword as
    /// it falls (for an operand whose low dword alone is read).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn lookup_low((lo, hi): (__m512i, __m512i), idx: __m512i) -> __m512i {
        _mm512_permutex2var_epi32(lo, idx, hi)
    }

    /// The tail's k of `num::recip::tail_quotient` in each lane, for g <= 2^31 and d >= 1
    /// with sh = 94 - 2F - lz >= 1 (d >= 2^(F-1) outside a core does it), and the lanes
    /// whose k reaches 2^31 (the caller's saturation, left to the scalar rules). Lanes with
    /// d = 0 give garbage, which callers mask out (they are in the core).
    #[inline]
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(crate) fn tail_quotient(
        seeds: Seeds,
        g: __m512i,
        two_f: __m512i,
        d: __m512i,
    ) -> (__m512i, __mmask8) {
        let sh_base = _mm512_sub_epi64(_mm512_set1_epi64(93), two_f);
        tail_finish(g, sh_base, tail_seed(seeds, d))
    }

    /// What `tail_seed` hands to `tail_finish`: lz and dn of `num::recip`, and the seed v0
    /// in each low dword (the upper dwords are not v0's: only the low ones are read).
    #[derive(Clone, Copy)]
    pub(crate) struct Seeded {
        lz: __m512i,
        dn: __m512i,
        v0: __m512i,
    }

    /// The first half of `tail_quotient`, which needs only d: the normalisation and the
    /// seed (steps 1 and 2 of `num::recip`). A kernel can issue it a pair ahead.
    #[inline]
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(crate) fn tail_seed(seeds: Seeds, d: __m512i) -> Seeded {
        let lz = _mm512_lzcnt_epi64(d);
        let dn = _mm512_srli_epi64::<33>(shl_var(d, lz));
        // The segment: dn >> 25 lies in [32, 64), and the permutes read only an index's low
        // five bits, which are the segment's. Only the low dwords of the entries enter what
        // follows (products of low dwords, and v0's low dword is v0), so neither lookup
        // clears the upper ones, and the seed is taken from the whole dn (`SEED_FROM_DN`).
        let idx = _mm512_srli_epi64::<25>(dn);
        let drop = _mm512_srli_epi64::<25>(mul_u32(lookup_low(seeds.drop, idx), dn));
        let v0 = _mm512_sub_epi64(lookup_low(seeds.at, idx), drop);
        Seeded { lz, dn, v0 }
    }

    /// The rest of `tail_quotient` (steps 3 and 4), with `sh_base` = 93 - 2F.
    #[inline]
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(crate) fn tail_finish(g: __m512i, sh_base: __m512i, s: Seeded) -> (__m512i, __mmask8) {
        let Seeded { lz, dn, v0 } = s;
        // Unsigned: the seed is below 2^61 / e, and e = dn + 1 <= 2^31 fits the low dword.
        let ev0 = mul_u32(_mm512_add_epi64(dn, _mm512_set1_epi64(1)), v0);
        let err = _mm512_sub_epi64(_mm512_set1_epi64(1 << 61), ev0);
        let c = mul_u32(v0, _mm512_srli_epi64::<30>(err));
        let v = _mm512_add_epi64(v0, _mm512_srli_epi64::<31>(c));
        // sh - 1 = 93 - 2F - lz.
        let sh1 = _mm512_sub_epi64(sh_base, lz);
        let p = shr_var(mul_u32(g, v), sh1);
        let q = _mm512_srli_epi64::<1>(_mm512_add_epi64(p, _mm512_set1_epi64(1)));
        let big = _mm512_cmpgt_epu64_mask(q, _mm512_set1_epi64(i32::MAX as i64));
        (q, big)
    }

    /// The constants both kernels start from, for F fractional bits.
    struct Frame {
        seeds: Seeds,
        f: __m512i,
        two_f: __m512i,
        half: __m512i,
        max: __m512i,
        zero: __m512i,
    }

    impl Frame {
        #[inline]
        #[target_feature(enable = "avx512f")]
        fn new(frac: u32) -> Frame {
            Frame {
                seeds: Seeds::load(),
                f: _mm512_set1_epi64(frac as i64),
                two_f: _mm512_set1_epi64(2 * frac as i64),
                half: _mm512_set1_epi64(1 << (frac - 1)),
                max: _mm512_set1_epi64(i32::MAX as i64),
                zero: _mm512_setzero_si512(),
            }
        }
    }

    /// The scalar r2: the sum of the two squares, each rounded to F bits.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn rounded_r2(dx2: __m512i, dy2: __m512i, half: __m512i, f: __m512i) -> __m512i {
        _mm512_add_epi64(
            _mm512_srlv_epi64(_mm512_add_epi64(dx2, half), f),
            _mm512_srlv_epi64(_mm512_add_epi64(dy2, half), f),
        )
    }

    /// See [`super::sum`] (whose bounds checks this relies on); `skip` is usize::MAX for
    /// none.
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(crate) fn sum(w: &Wide, px: i32, py: i32, skip: usize) -> Option<(i64, i64)> {
        let n = w.x.len();
        assert!(
            w.y.len() == n
                && w.r2.len() == n
                && w.omega.len() == n
                && w.gamma.len() == n
                && w.gabs.len() == n
        );
        let pxv = _mm512_set1_epi64(px as i64);
        let pyv = _mm512_set1_epi64(py as i64);
        let Frame {
            seeds,
            f,
            two_f,
            half,
            max,
            zero,
        } = Frame::new(w.frac);
        let (mut ax, mut ay) = (zero, zero);
        let mut bad: __mmask8 = 0;
        let mut k = 0;
        while k < n {
            let left = n - k;
            let mut m: __mmask8 = if left >= 8 {
                0xff
            } else {
                ((1u32 << left) - 1) as u8
            };
            if skip >= k && skip < k + 8 {
                m &= !(1u8 << (skip - k));
            }
            // SAFETY: masked loads touch only lanes k..k + left, inside the slices.
            let ld = |s: &[i64]| unsafe { _mm512_maskz_loadu_epi64(m, s.as_ptr().add(k)) };
            let dx = _mm512_sub_epi64(pxv, ld(&w.x));
            let dy = _mm512_sub_epi64(pyv, ld(&w.y));
            let dx2 = mul_i32(dx, dx);
            let dy2 = mul_i32(dy, dy);
            let r2 = rounded_r2(dx2, dy2, half, f);
            let inside = _mm512_cmple_epi64_mask(r2, ld(&w.r2));
            // The tail: k = round(|Γ| 2^2F / n2), signed by Γ; n2 >= 2^(F-1) there.
            let n2 = _mm512_add_epi64(dx2, dy2);
            let (q, big) = tail_quotient(seeds, ld(&w.gabs), two_f, n2);
            let gneg = _mm512_cmplt_epi64_mask(ld(&w.gamma), zero);
            let kt = _mm512_mask_sub_epi64(q, gneg, zero, q);
            let c = _mm512_mask_blend_epi64(inside, kt, ld(&w.omega));
            let rx = round_shr(mul_i32(c, dy), half, f);
            let ry = round_shr(mul_i32(c, dx), half, f);
            // Where the narrowing (or the negation of rx) would saturate.
            let wide = _mm512_max_epi64(_mm512_abs_epi64(rx), _mm512_abs_epi64(ry));
            let flag = (big & !inside) | _mm512_cmpgt_epi64_mask(wide, max);
            ax = _mm512_mask_sub_epi64(ax, m, ax, rx);
            ay = _mm512_mask_add_epi64(ay, m, ay, ry);
            bad |= flag & m;
            k += 8;
        }
        if bad != 0 {
            return None;
        }
        Some((_mm512_reduce_add_epi64(ax), _mm512_reduce_add_epi64(ay)))
    }

    /// See [`super::sum_block`] (whose checks this relies on). `CHECK`: look for
    /// saturating lanes (off where `cannot_saturate` holds for every vortex).
    #[target_feature(enable = "avx512f,avx512cd,avx512vl")]
    pub(crate) fn sum_block<const CHECK: bool>(
        w: &Wide,
        px: &[i32; 8],
        py: &[i32; 8],
    ) -> Option<([i64; 8], [i64; 8])> {
        let v = &w.by_sign;
        let n = v.x.len();
        assert!(
            v.y.len() == n
                && v.r2.len() == n
                && v.inside.len() == n
                && v.outside.len() == n
                && v.omega.len() == n
                && v.gabs.len() == n
                && v.positive <= n
        );
        // SAFETY: 8 i32 from each array.
        let (pxv, pyv) = unsafe {
            (
                _mm512_cvtepi32_epi64(_mm256_loadu_si256(px.as_ptr().cast())),
                _mm512_cvtepi32_epi64(_mm256_loadu_si256(py.as_ptr().cast())),
            )
        };
        let Frame {
            seeds,
            f,
            two_f,
            half,
            max,
            zero,
        } = Frame::new(w.frac);
        let (mut ax, mut ay) = (zero, zero);
        let mut bad: __mmask8 = 0;
        let one = _mm512_set1_epi64(1);
        let sh_base = _mm512_sub_epi64(_mm512_set1_epi64(93), two_f);
        let half_of =
            |d: __m512i| _mm512_mask_sub_epi64(half, _mm512_cmplt_epi64_mask(d, zero), half, one);
        for (range, negative) in [(0..v.positive, false), (v.positive..n, true)] {
            // Σ round(|c| dy) and Σ round(|c| dx) over the group; its sign comes last.
            let (mut sx, mut sy) = (zero, zero);
            if range.is_empty() {
                continue;
            }
            // The pair's first half: offsets, the core test, the tail's seed.
            let first = |k: usize| {
                let dx = _mm512_sub_epi64(pxv, _mm512_set1_epi64(v.x[k]));
                let dy = _mm512_sub_epi64(pyv, _mm512_set1_epi64(v.y[k]));
                let dx2 = mul_i32(dx, dx);
                let dy2 = mul_i32(dy, dy);
                let n2 = _mm512_add_epi64(dx2, dy2);
                // The tail's lanes: those beyond the core's inner bound, unless one lies
                // short of its outer bound (near the core's edge), where the rounded r2
                // decides. Both as masks of what to look at, so one test decides.
                let mut tail = _mm512_cmpgt_epi64_mask(n2, _mm512_set1_epi64(v.inside[k]));
                let edge = _mm512_mask_cmplt_epi64_mask(tail, n2, _mm512_set1_epi64(v.outside[k]));
                if edge != 0 {
                    let r2 = rounded_r2(dx2, dy2, half, f);
                    tail = _mm512_cmpgt_epi64_mask(r2, _mm512_set1_epi64(v.r2[k]));
                }
                (dx, dy, tail, tail_seed(seeds, n2))
            };
            // Software-pipelined: the first half of pair k + 1 is issued before the second
            // half of pair k, so the second half's operands are ready when it issues and
            // fewer operations wait in the scheduler for the long chain of products.
            let last = range.end - 1;
            let mut next = first(range.start);
            for k in range {
                let (dx, dy, tail, seeded) = next;
                next = first((k + 1).min(last));
                let (q, big) = tail_finish(_mm512_set1_epi64(v.gabs[k]), sh_base, seeded);
                let c = _mm512_mask_blend_epi64(tail, _mm512_set1_epi64(v.omega[k]), q);
                // round_shr with the sign of c d read off d (c >= 0; with c = 0 the
                // product's rounding is 0 either way): a compare, not a shift of the product.
                let rx = _mm512_srav_epi64(_mm512_add_epi64(mul_i32(c, dy), half_of(dy)), f);
                let ry = _mm512_srav_epi64(_mm512_add_epi64(mul_i32(c, dx), half_of(dx)), f);
                if CHECK {
                    let wide = _mm512_max_epi64(_mm512_abs_epi64(rx), _mm512_abs_epi64(ry));
                    bad |= (big & tail) | _mm512_cmpgt_epi64_mask(wide, max);
                }
                sx = _mm512_add_epi64(sx, rx);
                sy = _mm512_add_epi64(sy, ry);
            }
            // vx = -round(c dy), vy = round(c dx), c = ±|c|.
            if negative {
                ax = _mm512_add_epi64(ax, sx);
                ay = _mm512_sub_epi64(ay, sy);
            } else {
                ax = _mm512_sub_epi64(ax, sx);
                ay = _mm512_add_epi64(ay, sy);
            }
        }
        if bad != 0 {
            return None;
        }
        let (mut ox, mut oy) = ([0i64; 8], [0i64; 8]);
        // SAFETY: 8 i64 into each array.
        unsafe {
            _mm512_storeu_si512(ox.as_mut_ptr().cast(), ax);
            _mm512_storeu_si512(oy.as_mut_ptr().cast(), ay);
        }
        Some((ox, oy))
    }
}

#[cfg(test)]
mod tests {
    use crate::num::Real;
    use crate::rng::Stream;
    use crate::state::{NewVortex, Phase};

    /// A vortex of fixed phase centred in [0, 4]², of radius from 1/50 to `r_max` and v_R
    /// up to `v_max`.
    fn random_vortex<N: Real>(rng: &mut Stream, r_max: N, v_max: N) -> NewVortex<N> {
        NewVortex {
            x: rng.range(N::ZERO, N::from_int(4)),
            y: rng.range(N::ZERO, N::from_int(4)),
            radius: rng.range(N::ratio(1, 50), r_max),
            v_r: rng.range(N::ZERO, v_max),
            v_max,
            sign: rng.sign(),
            phase: Phase::Fixed,
            growth_steps: 1,
            decay_step: N::ZERO,
            death_speed: N::ZERO,
        }
    }

    #[cfg(target_arch = "x86_64")]
    fn has_avx512() -> bool {
        crate::num::vector::cpu_has_avx512()
    }

    /// The kernel against the scalar rules at random points, with vortices strong and
    /// close enough to saturate now and then (the fallback must give the scalar bits and
    /// count the saturations), every count of vortices modulo 8, and each `skip`.
    #[test]
    fn kernel_equals_scalar_rules() {
        use crate::field::FieldView;
        use crate::num::vector::{Kernels, Path};
        use crate::num::{sat, I16F16, I24F8};
        use crate::state::Vortices;
        fn run<N: Real>(kernels: Kernels) {
            let mut rng = Stream::new(7, 3);
            let mut fallbacks = 0;
            for nv in 0..20usize {
                let mut vs = Vortices::<N>::new();
                for i in 0..nv {
                    let strong = i % 5 == 0;
                    let vmax = if strong {
                        N::MAX.mul_ratio(9, 10)
                    } else {
                        N::ONE
                    };
                    vs.push(i as u64, random_vortex(&mut rng, N::ONE, vmax));
                }
                let mut view = FieldView::new();
                view.build_with(&vs, None, kernels);
                for _ in 0..300 {
                    let far = N::from_int(if rng.sign() > 0 { 5 } else { 40 });
                    let (px, py) = (rng.range(N::ZERO.sub(far), far), rng.range(N::ZERO, far));
                    for skip in [None, Some(nv / 2), Some(nv.saturating_sub(1))] {
                        let (want, s_want) = sat::measure(|| view.scalar_velocity_at(px, py, skip));
                        let (got, s_got) = sat::measure(|| view.velocity_at(px, py, skip));
                        let k = kernels.name();
                        assert_eq!(got, want, "{} {k} ({px:?}, {py:?}) skip={skip:?}", N::NAME);
                        assert_eq!(s_got, s_want);
                        if s_want > 0 {
                            fallbacks += 1;
                        }
                    }
                }
                // The particles' form, blocks of points (and a tail of three), with
                // points near the centres and cores too (n2 between the core bounds).
                let mut xs: Vec<N> = (0..67)
                    .map(|_| rng.range(N::ZERO, N::from_int(4)))
                    .collect();
                let mut ys: Vec<N> = (0..67)
                    .map(|_| rng.range(N::ZERO, N::from_int(4)))
                    .collect();
                for (k, i) in (0..nv).zip((0..67).step_by(3)) {
                    let r = vs.radius[k];
                    xs[i] = vs.x[k].add(r.mul_ratio(i as i64 % 5, 4));
                    ys[i] = vs.y[k];
                }
                xs[66] = N::from_int(-40);
                let (mut vx, mut vy) = (vec![N::ZERO; 67], vec![N::ZERO; 67]);
                let (_, s_got) = sat::measure(|| view.velocities(&xs, &ys, &mut vx, &mut vy));
                let mut s_want = 0;
                for i in 0..67 {
                    let (want, s) = sat::measure(|| view.scalar_velocity_at(xs[i], ys[i], None));
                    assert_eq!(
                        (vx[i], vy[i]),
                        want,
                        "{} {} point {i}",
                        N::NAME,
                        kernels.name()
                    );
                    s_want += s;
                }
                assert_eq!(s_got, s_want, "{}", N::NAME);
            }
            // The strong vortices must have made the fallback run.
            assert!(fallbacks > 0, "{}: no saturating case", N::NAME);
        }
        for p in Path::ALL.into_iter().filter(|p| !p.available()) {
            crate::skip::skipped(format_args!(
                "kernels {} (this CPU does not run them)",
                p.name()
            ));
        }
        for kernels in Kernels::available().into_iter().filter(|k| k.vector()) {
            run::<I16F16>(kernels);
            run::<I24F8>(kernels);
        }
    }

    /// The particles' form on blocks of 32 points close together, where the lanes kernels'
    /// plan sends most vortices down its fast loop (`rankine_lanes::Plan`): each point's
    /// sums are the scalar rules', saturations counted alike, with points on their box's
    /// corners and some at offsets (2^j, 2^j) raw from a centre and next to it (n2 a power
    /// of two: the edge of the plan's two binades); 300 vortices (more than a plan's batch
    /// of each sign), weak, then with strong ones that saturate (the kernel's checks on).
    #[test]
    fn tight_blocks_equal_scalar_rules() {
        use crate::field::FieldView;
        use crate::num::vector::{Kernels, Path};
        use crate::num::{sat, I16F16, I24F8};
        use crate::state::Vortices;
        fn run<N: Real>(kernels: Kernels, strong: bool) {
            let mut rng = Stream::new(11, 5);
            let mut vs = Vortices::<N>::new();
            // Some 150 of each sign: more than a plan's batch. Strong ones (every seventh)
            // saturate near their centres and turn the kernel's checks on.
            for i in 0..300 {
                let v_max = match strong && i % 7 == 0 {
                    true => N::MAX.mul_ratio(9, 10),
                    false => N::ONE,
                };
                vs.push(i as u64, random_vortex(&mut rng, N::ratio(1, 2), v_max));
            }
            let mut view = FieldView::new();
            view.build_with(&vs, None, kernels);
            let raw = |k: i64| N::EPS.mul_ratio(k, 1);
            let bits = N::FRAC_BITS as u64;
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for t in 0..300u64 {
                let (w, h) = (raw(1 << rng.below(bits - 1)), raw(1 << rng.below(bits - 1)));
                let (bx, by) = if t % 3 == 0 {
                    // A point at (2^j, 2^j) raw from a centre, its box reaching away.
                    let k = rng.below(vs.len() as u64) as usize;
                    let j = raw(1 << (bits - 5 + rng.below(7)));
                    (vs.x[k].add(j), vs.y[k].add(j))
                } else {
                    (
                        rng.range(N::ZERO, N::from_int(4)),
                        rng.range(N::ZERO, N::from_int(4)),
                    )
                };
                let corners = [
                    (bx, by),
                    (bx.add(w), by),
                    (bx, by.add(h)),
                    (bx.add(w), by.add(h)),
                ];
                for (x, y) in corners {
                    xs.push(x);
                    ys.push(y);
                }
                // Next to the first corner (n2 one step off a power of two), and within:
                // 32 points, a block that `velocities` plans.
                xs.push(bx);
                ys.push(by.add(raw(1)));
                for _ in 0..27 {
                    xs.push(bx.add(w.mul_ratio(rng.below(9) as i64, 8)));
                    ys.push(by.add(h.mul_ratio(rng.below(9) as i64, 8)));
                }
            }
            let n = xs.len();
            let (mut vx, mut vy) = (vec![N::ZERO; n], vec![N::ZERO; n]);
            let (_, s_got) = sat::measure(|| view.velocities(&xs, &ys, &mut vx, &mut vy));
            let mut s_want = 0;
            for i in 0..n {
                let (want, s) = sat::measure(|| view.scalar_velocity_at(xs[i], ys[i], None));
                let what = format!("{} {} point {i}", N::NAME, kernels.name());
                assert_eq!((vx[i], vy[i]), want, "{what}");
                s_want += s;
            }
            assert_eq!(s_got, s_want, "{}", N::NAME);
            assert_eq!(
                s_want > 0,
                strong,
                "{}: saturations only with strong vortices",
                N::NAME
            );
            if let Some((fast, all)) = view.fast_pairs_of(&xs, &ys) {
                assert!(fast * 4 > all && fast < all, "{}: {fast} of {all}", N::NAME);
            }
        }
        for p in Path::ALL.into_iter().filter(|p| !p.available()) {
            crate::skip::skipped(format_args!(
                "kernels {} (this CPU does not run them)",
                p.name()
            ));
        }
        for kernels in Kernels::available().into_iter().filter(|k| k.vector()) {
            for strong in [false, true] {
                run::<I16F16>(kernels, strong);
                run::<I24F8>(kernels, strong);
            }
        }
    }

    /// The kernel's tail quotient against the scalar rule (`num::recip`) over the inputs
    /// the kernel gives it: g up to 2^31, d from 2^(F-1) (just outside the smallest core) to
    /// 2^(2F+13) (the coordinate bound), with the flag exactly where k reaches 2^31.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn tail_quotient_is_the_scalar_rule() {
        use std::arch::x86_64::*;
        if !has_avx512() {
            crate::skip::skipped("this CPU has no AVX-512");
            return;
        }
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for frac in [8u32, 16] {
            let (d_lo, d_hi) = (1u64 << (frac - 1), (1u64 << (2 * frac + 13)) - 1);
            let edges = [0u64, 1, (1 << 31) - 1, 1 << 31]
                .into_iter()
                .flat_map(|g| [d_lo, d_lo + 1, d_hi].map(|d| (g, d)));
            let random: Vec<(u64, u64)> = (0..300_000)
                .map(|_| {
                    let g = (next() >> (32 + next() % 32)).min(1 << 31);
                    // Every scale of d from d_lo to d_hi.
                    let span = 1 + (next() % (2 * frac as u64 + 13)) as u32;
                    (g, (d_lo + (next() >> (64 - span))).min(d_hi))
                })
                .collect();
            for (g, d) in edges.chain(random) {
                let want = crate::num::recip::tail_quotient(g, frac, d);
                // SAFETY: after has_avx512.
                let (q, bad) = unsafe {
                    let (q, bad) = super::imp::tail_quotient(
                        super::imp::Seeds::load(),
                        _mm512_set1_epi64(g as i64),
                        _mm512_set1_epi64(2 * frac as i64),
                        _mm512_set1_epi64(d as i64),
                    );
                    let mut out = [0u64; 8];
                    _mm512_storeu_si512(out.as_mut_ptr().cast(), q);
                    (out[0], bad & 1 != 0)
                };
                let what = format!("g={g} d={d} F={frac}");
                assert_eq!(bad, want > i32::MAX as u64, "{what}: flag");
                if !bad {
                    assert_eq!(q, want, "{what}");
                }
            }
        }
    }

    /// Where `cannot_saturate` holds, no point within the coordinate bound saturates the
    /// vortex's own term: points just inside and outside the core, and anywhere in the box.
    /// Ω and Γ are drawn apart (any magnitudes), so that many vortices do saturate.
    #[test]
    fn cannot_saturate_is_sound() {
        use crate::field::rankine;
        use crate::num::{sat, Real, I16F16};
        use crate::rng::Stream;
        type N = I16F16;
        let mut rng = Stream::new(11, 5);
        let (mut safe, mut saturating) = (0, 0);
        let b = N::from_int(32).sub(N::EPS);
        let magnitude = |rng: &mut Stream| {
            let top = N::MAX.mul_ratio(1, 1 << rng.below(30));
            rng.range(N::ZERO, top)
        };
        for _ in 0..4000 {
            let r = rng.range(N::ratio(1, 500), N::from_int(3));
            let s = if rng.sign() > 0 { N::ONE } else { N::ONE.neg() };
            let (om, ga) = (magnitude(&mut rng).mul(s), magnitude(&mut rng).mul(s));
            let r2 = r.mul(r);
            let raw = |v: N| v.to_bits() as i64;
            let unit = 1i64 << 16;
            let (inside, outside) = (raw(r2) * unit - unit, (raw(r2) + 1) * unit);
            let ok = super::cannot_saturate(16, inside, outside, raw(om).abs(), raw(ga).abs());
            safe += ok as usize;
            let (cx, cy) = (rng.range(b.neg(), b), rng.range(b.neg(), b));
            for k in 0..60 {
                let (px, py) = if k < 40 {
                    // On a ray from the centre, from inside the core to past its edge.
                    let t = r.mul_ratio(60 + k, 80);
                    (cx.add(t.mul_ratio(3, 5)), cy.add(t.mul_ratio(4, 5)))
                } else {
                    (rng.range(b.neg(), b), rng.range(b.neg(), b))
                };
                let (_, sats) = sat::measure(|| rankine(px.sub(cx), py.sub(cy), r2, om, ga));
                if sats > 0 {
                    saturating += 1;
                    assert!(!ok, "r={r:?} om={om:?} ga={ga:?} at ({px:?}, {py:?})");
                }
            }
        }
        assert!(
            safe > 500 && saturating > 500,
            "{safe} safe, {saturating} saturating"
        );
    }
}
