//! [`L8`] on two values of another implementation side by side: `Twice<S>` has `2 S::N`
//! lanes, lanes 0..N in the first value and N..2N in the second, and each operation is the
//! inner one on both halves.
//!
//! Why: a kernel's chain of dependent operations (the field's tail quotient runs through a
//! leading-zero search, a table lookup and four products in a row) leaves a four-lane
//! AVX2 core waiting on latency; with two independent halves in one loop body the CPU
//! overlaps them, and the per-vortex constants are loaded once for eight points.

use super::L8;

/// Two `S` values as one of `2 S::N` lanes; exists only where `S` does.
#[derive(Clone, Copy, Debug)]
pub struct Twice<S>(pub S);

/// The lanes of a mask byte that fall in the second half, moved down.
#[inline(always)]
fn high<S: L8>(b: u8) -> u8 {
    ((b as u32) >> S::N) as u8
}

/// The lanes of a mask byte that fall in the first half.
#[inline(always)]
fn low<S: L8>(b: u8) -> u8 {
    (b as u32 & ((1u32 << S::N) - 1)) as u8
}

macro_rules! both {
    ($s:expr, $f:ident, $a:expr) => {
        [$s.$f($a[0]), $s.$f($a[1])]
    };
    ($s:expr, $f:ident, $a:expr, $b:expr) => {
        [$s.$f($a[0], $b[0]), $s.$f($a[1], $b[1])]
    };
}

// SAFETY: a `Twice<S>` holds an `S`, which exists only where the CPU runs S's instructions.
unsafe impl<S: L8> L8 for Twice<S> {
    type V = [S::V; 2];
    type M = [S::M; 2];
    const N: usize = 2 * S::N;

    #[inline(always)]
    fn splat(self, v: i64) -> Self::V {
        let h = self.0.splat(v);
        [h, h]
    }
    #[inline(always)]
    fn load(self, a: &[i64]) -> Self::V {
        [self.0.load(a), self.0.load(&a[S::N..])]
    }
    #[inline(always)]
    fn load_i32(self, a: &[i32]) -> Self::V {
        [self.0.load_i32(a), self.0.load_i32(&a[S::N..])]
    }
    #[inline(always)]
    fn store(self, v: Self::V, out: &mut [i64]) {
        self.0.store(v[0], out);
        self.0.store(v[1], &mut out[S::N..]);
    }
    #[inline(always)]
    fn add(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, add, a, b)
    }
    #[inline(always)]
    fn sub(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, sub, a, b)
    }
    #[inline(always)]
    fn and(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, and, a, b)
    }
    #[inline(always)]
    fn mul_i32(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, mul_i32, a, b)
    }
    #[inline(always)]
    fn mul_u32(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, mul_u32, a, b)
    }
    #[inline(always)]
    fn srli<const C: i32>(self, a: Self::V) -> Self::V {
        [self.0.srli::<C>(a[0]), self.0.srli::<C>(a[1])]
    }
    #[inline(always)]
    fn sll(self, a: Self::V, c: Self::V) -> Self::V {
        both!(self.0, sll, a, c)
    }
    #[inline(always)]
    fn srl(self, a: Self::V, c: Self::V) -> Self::V {
        both!(self.0, srl, a, c)
    }
    #[inline(always)]
    fn sign(self, a: Self::V) -> Self::V {
        both!(self.0, sign, a)
    }
    #[inline(always)]
    fn min(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, min, a, b)
    }
    #[inline(always)]
    fn max(self, a: Self::V, b: Self::V) -> Self::V {
        both!(self.0, max, a, b)
    }
    #[inline(always)]
    fn abs(self, a: Self::V) -> Self::V {
        both!(self.0, abs, a)
    }
    #[inline(always)]
    fn lzcnt(self, a: Self::V) -> Self::V {
        both!(self.0, lzcnt, a)
    }
    #[inline(always)]
    fn lzcnt_in(self, a: Self::V, low: u32) -> Self::V {
        let (x, y) = self.0.lzcnt_in2(a[0], a[1], low);
        [x, y]
    }
    #[inline(always)]
    fn lookup_top6(self, t: &[i64; 64], x: Self::V) -> Self::V {
        [self.0.lookup_top6(t, x[0]), self.0.lookup_top6(t, x[1])]
    }
    #[inline(always)]
    unsafe fn load_i32_masked(self, v: &[i32], j: usize, bits: u8) -> Self::V {
        // SAFETY: the caller's conditions for lanes 0..N; lanes N..2N are read only where
        // some are set, and then j + N < v.len() by the caller's conditions.
        unsafe {
            let a = self.0.load_i32_masked(v, j, low::<S>(bits));
            let b = match high::<S>(bits) {
                0 => self.0.splat(0),
                h => self.0.load_i32_masked(v, j + S::N, h),
            };
            [a, b]
        }
    }
    #[inline(always)]
    unsafe fn gather(self, t: &[i32], i: Self::V) -> Self::V {
        // SAFETY: the caller's: every lane of both halves is an index of `t`.
        unsafe { [self.0.gather(t, i[0]), self.0.gather(t, i[1])] }
    }
    #[inline(always)]
    unsafe fn gather_low(self, t: &[i32], i: Self::V, m: Self::M) -> Self::V {
        // SAFETY: the caller's, for the lanes of both halves.
        unsafe {
            [
                self.0.gather_low(t, i[0], m[0]),
                self.0.gather_low(t, i[1], m[1]),
            ]
        }
    }
    #[inline(always)]
    fn reduce_add(self, a: Self::V) -> i64 {
        self.0.reduce_add(self.0.add(a[0], a[1]))
    }
    #[inline(always)]
    fn gt(self, a: Self::V, b: Self::V) -> Self::M {
        both!(self.0, gt, a, b)
    }
    #[inline(always)]
    fn gt_u(self, a: Self::V, b: Self::V) -> Self::M {
        both!(self.0, gt_u, a, b)
    }
    #[inline(always)]
    fn select(self, m: Self::M, t: Self::V, f: Self::V) -> Self::V {
        [
            self.0.select(m[0], t[0], f[0]),
            self.0.select(m[1], t[1], f[1]),
        ]
    }
    #[inline(always)]
    fn keep(self, m: Self::M, a: Self::V) -> Self::V {
        both!(self.0, keep, m, a)
    }
    #[inline(always)]
    fn inc_where(self, m: Self::M, a: Self::V) -> Self::V {
        both!(self.0, inc_where, m, a)
    }
    #[inline(always)]
    fn mask(self, b: u8) -> Self::M {
        [self.0.mask(low::<S>(b)), self.0.mask(high::<S>(b))]
    }
    #[inline(always)]
    fn or(self, a: Self::M, b: Self::M) -> Self::M {
        both!(self.0, or, a, b)
    }
    #[inline(always)]
    fn and_m(self, a: Self::M, b: Self::M) -> Self::M {
        both!(self.0, and_m, a, b)
    }
    #[inline(always)]
    fn andnot(self, a: Self::M, b: Self::M) -> Self::M {
        both!(self.0, andnot, a, b)
    }
    #[inline(always)]
    fn not(self, a: Self::M) -> Self::M {
        both!(self.0, not, a)
    }
    #[inline(always)]
    fn any(self, a: Self::M) -> bool {
        self.0.any(self.0.or(a[0], a[1]))
    }
    #[inline(always)]
    fn bits(self, a: Self::M) -> u8 {
        self.0.bits(a[0]) | self.0.bits(a[1]) << S::N
    }
    #[inline(always)]
    fn opaque(self, a: Self::M) -> Self::M {
        both!(self.0, opaque, a)
    }
    #[inline(always)]
    fn all(self, a: Self::M) -> bool {
        self.0.all(self.0.and_m(a[0], a[1]))
    }
}
