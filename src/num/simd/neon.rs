//! [`L8`] on NEON (aarch64): four lanes as two 128-bit registers, the mask as lanes of all
//! ones. NEON shifts by a register's signed low byte, so a shift right is a shift left
//! by the negated count, and counts from 64 on are handled apart; it has no 64-bit
//! leading-zero count (two 32-bit ones, combined) and no gather (lane by lane). Each
//! operation is exact on every input, as the tests against [`super::Portable`] check (under
//! qemu-user on an x86-64 host, `scripts/cross_aarch64.sh`).

use super::L8;
use std::arch::aarch64::*;

/// The NEON lane operations; a value exists only where the CPU has NEON.
#[derive(Clone, Copy, Debug)]
pub struct Neon(());

impl Neon {
    pub fn new() -> Option<Neon> {
        std::arch::is_aarch64_feature_detected!("neon").then_some(Neon(()))
    }
}

type R = int64x2_t;
type U = uint64x2_t;

macro_rules! each {
    ($f:expr, $a:expr, $b:expr) => {{
        let (a, b) = ($a, $b);
        // SAFETY: `Neon` exists only where the CPU has NEON.
        unsafe { [$f(a[0], b[0]), $f(a[1], b[1])] }
    }};
    ($f:expr, $a:expr) => {{
        let a = $a;
        // SAFETY: as above.
        unsafe { [$f(a[0]), $f(a[1])] }
    }};
}

/// Lanes whose count is 64 or more (read as unsigned).
#[inline(always)]
unsafe fn wide_count(c: R) -> U {
    vcgtq_u64(vreinterpretq_u64_s64(c), vdupq_n_u64(63))
}

#[inline(always)]
unsafe fn sll(a: R, c: R) -> R {
    let r = vshlq_u64(vreinterpretq_u64_s64(a), c);
    vreinterpretq_s64_u64(vbicq_u64(r, wide_count(c)))
}

#[inline(always)]
unsafe fn srl(a: R, c: R) -> R {
    let r = vshlq_u64(vreinterpretq_u64_s64(a), vnegq_s64(c));
    vreinterpretq_s64_u64(vbicq_u64(r, wide_count(c)))
}

#[inline(always)]
unsafe fn lzcnt(a: R) -> R {
    // Per 32-bit half; the low half counts only when the high one is all zeros.
    let c = vreinterpretq_u64_u32(vclzq_u32(vreinterpretq_u32_s64(a)));
    let hi = vshrq_n_u64::<32>(c);
    let lo = vandq_u64(c, vdupq_n_u64(0xffff_ffff));
    let add = vandq_u64(vceqq_u64(hi, vdupq_n_u64(32)), lo);
    vreinterpretq_s64_u64(vaddq_u64(hi, add))
}

#[inline(always)]
unsafe fn mul_i32(a: R, b: R) -> R {
    vmull_s32(vmovn_s64(a), vmovn_s64(b))
}

#[inline(always)]
unsafe fn mul_u32(a: R, b: R) -> R {
    let (a, b) = (vreinterpretq_u64_s64(a), vreinterpretq_u64_s64(b));
    vreinterpretq_s64_u64(vmull_u32(vmovn_u64(a), vmovn_u64(b)))
}

#[inline(always)]
unsafe fn min(a: R, b: R) -> R {
    vbslq_s64(gt(a, b), b, a)
}

#[inline(always)]
unsafe fn max(a: R, b: R) -> R {
    vbslq_s64(gt(a, b), a, b)
}

#[inline(always)]
unsafe fn srli<const S: i32>(a: R) -> R {
    vreinterpretq_s64_u64(vshrq_n_u64::<S>(vreinterpretq_u64_s64(a)))
}

#[inline(always)]
unsafe fn not(a: U) -> U {
    vreinterpretq_u64_u32(vmvnq_u32(vreinterpretq_u32_u64(a)))
}

#[inline(always)]
unsafe fn keep(m: U, a: R) -> R {
    vandq_s64(vreinterpretq_s64_u64(m), a)
}

#[inline(always)]
unsafe fn inc_where(m: U, a: R) -> R {
    vsubq_s64(a, vreinterpretq_s64_u64(m))
}

#[inline(always)]
unsafe fn gt(a: R, b: R) -> U {
    vcgtq_s64(a, b)
}

#[inline(always)]
unsafe fn gt_u(a: R, b: R) -> U {
    vcgtq_u64(vreinterpretq_u64_s64(a), vreinterpretq_u64_s64(b))
}

// SAFETY: a value of `Neon` exists only where the CPU has NEON (`Neon::new`).
unsafe impl L8 for Neon {
    type V = [R; 2];
    type M = [U; 2];
    const N: usize = 4;

    #[inline(always)]
    fn splat(self, v: i64) -> [R; 2] {
        // SAFETY: NEON (the token).
        let r = unsafe { vdupq_n_s64(v) };
        [r; 2]
    }
    #[inline(always)]
    fn load(self, a: &[i64]) -> [R; 2] {
        assert!(a.len() >= 4);
        // SAFETY: reads 2 x 2 i64 of the slice.
        unsafe { [vld1q_s64(a.as_ptr()), vld1q_s64(a.as_ptr().add(2))] }
    }
    #[inline(always)]
    fn load_i32(self, a: &[i32]) -> [R; 2] {
        assert!(a.len() >= 4);
        // SAFETY: reads 4 i32 of the slice.
        unsafe {
            let l = vld1q_s32(a.as_ptr());
            [vmovl_s32(vget_low_s32(l)), vmovl_high_s32(l)]
        }
    }
    #[inline(always)]
    fn store(self, v: [R; 2], out: &mut [i64]) {
        assert!(out.len() >= 4);
        // SAFETY: writes 2 x 2 i64 of the slice.
        unsafe {
            vst1q_s64(out.as_mut_ptr(), v[0]);
            vst1q_s64(out.as_mut_ptr().add(2), v[1]);
        }
    }
    #[inline(always)]
    fn add(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(vaddq_s64, a, b)
    }
    #[inline(always)]
    fn sub(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(vsubq_s64, a, b)
    }
    #[inline(always)]
    fn and(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(vandq_s64, a, b)
    }
    #[inline(always)]
    fn mul_i32(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(mul_i32, a, b)
    }
    #[inline(always)]
    fn mul_u32(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(mul_u32, a, b)
    }
    #[inline(always)]
    fn srli<const S: i32>(self, a: [R; 2]) -> [R; 2] {
        each!(srli::<S>, a)
    }
    #[inline(always)]
    fn sll(self, a: [R; 2], c: [R; 2]) -> [R; 2] {
        each!(sll, a, c)
    }
    #[inline(always)]
    fn srl(self, a: [R; 2], c: [R; 2]) -> [R; 2] {
        each!(srl, a, c)
    }
    #[inline(always)]
    fn sign(self, a: [R; 2]) -> [R; 2] {
        each!(vshrq_n_s64::<63>, a)
    }
    #[inline(always)]
    fn min(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(min, a, b)
    }
    #[inline(always)]
    fn max(self, a: [R; 2], b: [R; 2]) -> [R; 2] {
        each!(max, a, b)
    }
    #[inline(always)]
    fn abs(self, a: [R; 2]) -> [R; 2] {
        each!(vabsq_s64, a)
    }
    #[inline(always)]
    fn lzcnt(self, a: [R; 2]) -> [R; 2] {
        each!(lzcnt, a)
    }
    #[inline(always)]
    fn lookup_top6(self, t: &[i64; 64], x: [R; 2]) -> [R; 2] {
        let mut a = [0i64; 4];
        self.store(x, &mut a);
        self.load(&a.map(|x| t[(x as u64 >> 58) as usize]))
    }
    #[inline(always)]
    unsafe fn load_i32_masked(self, v: &[i32], j: usize, bits: u8) -> [R; 2] {
        let a: [i32; 4] = std::array::from_fn(|k| if bits >> k & 1 != 0 { v[j + k] } else { 0 });
        self.load_i32(&a)
    }
    #[inline(always)]
    unsafe fn gather(self, t: &[i32], i: [R; 2]) -> [R; 2] {
        let mut a = [0i64; 4];
        self.store(i, &mut a);
        self.load(&a.map(|i| t[i as usize] as i64))
    }
    #[inline(always)]
    fn reduce_add(self, a: [R; 2]) -> i64 {
        // SAFETY: NEON (the token).
        unsafe { vaddvq_s64(vaddq_s64(a[0], a[1])) }
    }
    #[inline(always)]
    fn gt(self, a: [R; 2], b: [R; 2]) -> [U; 2] {
        each!(gt, a, b)
    }
    #[inline(always)]
    fn gt_u(self, a: [R; 2], b: [R; 2]) -> [U; 2] {
        each!(gt_u, a, b)
    }
    #[inline(always)]
    fn select(self, m: [U; 2], t: [R; 2], f: [R; 2]) -> [R; 2] {
        // SAFETY: NEON (the token).
        unsafe { [vbslq_s64(m[0], t[0], f[0]), vbslq_s64(m[1], t[1], f[1])] }
    }
    #[inline(always)]
    fn keep(self, m: [U; 2], a: [R; 2]) -> [R; 2] {
        // SAFETY: NEON (the token).
        each!(keep, m, a)
    }
    #[inline(always)]
    fn inc_where(self, m: [U; 2], a: [R; 2]) -> [R; 2] {
        // SAFETY: NEON (the token).
        each!(inc_where, m, a)
    }
    #[inline(always)]
    fn mask(self, b: u8) -> [U; 2] {
        // SAFETY: NEON (the token).
        unsafe {
            let v = vdupq_n_u64(b as u64);
            let bits: [u64; 4] = [1, 2, 4, 8];
            let p = bits.as_ptr();
            [
                vtstq_u64(v, vld1q_u64(p)),
                vtstq_u64(v, vld1q_u64(p.add(2))),
            ]
        }
    }
    #[inline(always)]
    fn or(self, a: [U; 2], b: [U; 2]) -> [U; 2] {
        each!(vorrq_u64, a, b)
    }
    #[inline(always)]
    fn and_m(self, a: [U; 2], b: [U; 2]) -> [U; 2] {
        each!(vandq_u64, a, b)
    }
    #[inline(always)]
    fn andnot(self, a: [U; 2], b: [U; 2]) -> [U; 2] {
        each!(vbicq_u64, a, b)
    }
    #[inline(always)]
    fn not(self, a: [U; 2]) -> [U; 2] {
        each!(not, a)
    }
    #[inline(always)]
    fn any(self, a: [U; 2]) -> bool {
        // SAFETY: NEON (the token).
        unsafe {
            let m = vorrq_u64(a[0], a[1]);
            vmaxvq_u32(vreinterpretq_u32_u64(m)) != 0
        }
    }
    #[inline(always)]
    fn all(self, a: [U; 2]) -> bool {
        // SAFETY: NEON (the token).
        unsafe {
            let m = vandq_u64(a[0], a[1]);
            vminvq_u32(vreinterpretq_u32_u64(m)) == u32::MAX
        }
    }
    #[inline(always)]
    fn bits(self, a: [U; 2]) -> u8 {
        // SAFETY: NEON (the token).
        unsafe {
            let bit = |m: U, k: u32| {
                ((vgetq_lane_u64::<0>(m) >> 63) | (vgetq_lane_u64::<1>(m) >> 63) << 1) << k
            };
            (bit(a[0], 0) | bit(a[1], 2)) as u8
        }
    }
}
