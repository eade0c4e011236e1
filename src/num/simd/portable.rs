//! [`L8`] on plain arrays of W lanes (four unless named): the definition of each lane
//! operation, which runs anywhere.

use super::L8;

/// The lane operations on `[i64; W]` (W = 2, 4 or 8), with the mask as a byte (lane k:
/// bit k).
#[derive(Clone, Copy, Debug, Default)]
pub struct Portable<const W: usize = 4>;

impl<const W: usize> Portable<W> {
    /// The mask of every lane.
    const FULL: u8 = ((1u32 << W) - 1) as u8;
}

#[inline(always)]
fn map<const W: usize>(a: [i64; W], b: [i64; W], f: impl Fn(i64, i64) -> i64) -> [i64; W] {
    std::array::from_fn(|k| f(a[k], b[k]))
}

#[inline(always)]
fn test<const W: usize>(a: [i64; W], b: [i64; W], f: impl Fn(i64, i64) -> bool) -> u8 {
    (0..W).fold(0, |m, k| m | ((f(a[k], b[k]) as u8) << k))
}

/// A lane's count as the instructions read it: unsigned, so negative counts are large.
#[inline(always)]
fn count(c: i64) -> Option<u32> {
    (c as u64).try_into().ok().filter(|&c: &u32| c < 64)
}

// SAFETY: plain Rust, which every CPU runs.
unsafe impl<const W: usize> L8 for Portable<W> {
    type V = [i64; W];
    type M = u8;
    const N: usize = W;

    #[inline(always)]
    fn splat(self, v: i64) -> [i64; W] {
        [v; W]
    }
    #[inline(always)]
    fn load(self, a: &[i64]) -> [i64; W] {
        a[..W].try_into().expect("W lanes")
    }
    #[inline(always)]
    fn load_i32(self, a: &[i32]) -> [i64; W] {
        std::array::from_fn(|k| a[k] as i64)
    }
    #[inline(always)]
    fn store(self, v: [i64; W], out: &mut [i64]) {
        out[..W].copy_from_slice(&v);
    }
    #[inline(always)]
    fn add(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, i64::wrapping_add)
    }
    #[inline(always)]
    fn sub(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, i64::wrapping_sub)
    }
    #[inline(always)]
    fn and(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, |a, b| a & b)
    }
    #[inline(always)]
    fn mul_i32(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, |a, b| (a as i32 as i64) * (b as i32 as i64))
    }
    #[inline(always)]
    fn mul_u32(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, |a, b| ((a as u32 as u64) * (b as u32 as u64)) as i64)
    }
    #[inline(always)]
    fn srli<const S: i32>(self, a: [i64; W]) -> [i64; W] {
        a.map(|a| ((a as u64) >> S) as i64)
    }
    #[inline(always)]
    fn sll(self, a: [i64; W], c: [i64; W]) -> [i64; W] {
        map(a, c, |a, c| {
            count(c).map_or(0, |c| ((a as u64) << c) as i64)
        })
    }
    #[inline(always)]
    fn srl(self, a: [i64; W], c: [i64; W]) -> [i64; W] {
        map(a, c, |a, c| {
            count(c).map_or(0, |c| ((a as u64) >> c) as i64)
        })
    }
    #[inline(always)]
    fn sign(self, a: [i64; W]) -> [i64; W] {
        a.map(|a| a >> 63)
    }
    #[inline(always)]
    fn min(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, i64::min)
    }
    #[inline(always)]
    fn max(self, a: [i64; W], b: [i64; W]) -> [i64; W] {
        map(a, b, i64::max)
    }
    #[inline(always)]
    fn abs(self, a: [i64; W]) -> [i64; W] {
        a.map(i64::wrapping_abs)
    }
    #[inline(always)]
    fn lzcnt(self, a: [i64; W]) -> [i64; W] {
        a.map(|a| a.leading_zeros() as i64)
    }
    #[inline(always)]
    fn lookup_top6(self, t: &[i64; 64], x: [i64; W]) -> [i64; W] {
        x.map(|x| t[(x as u64 >> 58) as usize])
    }
    #[inline(always)]
    unsafe fn load_i32_masked(self, v: &[i32], j: usize, bits: u8) -> [i64; W] {
        std::array::from_fn(|k| {
            if bits >> k & 1 != 0 {
                v[j + k] as i64
            } else {
                0
            }
        })
    }
    #[inline(always)]
    unsafe fn gather(self, t: &[i32], i: [i64; W]) -> [i64; W] {
        i.map(|i| t[i as usize] as i64)
    }
    #[inline(always)]
    fn reduce_add(self, a: [i64; W]) -> i64 {
        a.iter().fold(0i64, |s, &v| s.wrapping_add(v))
    }
    #[inline(always)]
    fn gt(self, a: [i64; W], b: [i64; W]) -> u8 {
        test(a, b, |a, b| a > b)
    }
    #[inline(always)]
    fn gt_u(self, a: [i64; W], b: [i64; W]) -> u8 {
        test(a, b, |a, b| a as u64 > b as u64)
    }
    #[inline(always)]
    fn select(self, m: u8, t: [i64; W], f: [i64; W]) -> [i64; W] {
        std::array::from_fn(|k| if m >> k & 1 != 0 { t[k] } else { f[k] })
    }
    #[inline(always)]
    fn keep(self, m: u8, a: [i64; W]) -> [i64; W] {
        self.select(m, a, [0; W])
    }
    #[inline(always)]
    fn mask(self, b: u8) -> u8 {
        b & Self::FULL
    }
    #[inline(always)]
    fn or(self, a: u8, b: u8) -> u8 {
        a | b
    }
    #[inline(always)]
    fn and_m(self, a: u8, b: u8) -> u8 {
        a & b
    }
    #[inline(always)]
    fn andnot(self, a: u8, b: u8) -> u8 {
        a & !b
    }
    #[inline(always)]
    fn not(self, a: u8) -> u8 {
        !a & Self::FULL
    }
    #[inline(always)]
    fn any(self, a: u8) -> bool {
        a != 0
    }
    #[inline(always)]
    fn bits(self, a: u8) -> u8 {
        a
    }
    #[inline(always)]
    fn all(self, a: u8) -> bool {
        a == Self::FULL
    }
}
