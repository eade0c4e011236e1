//! Lanes of i64 and the integer operations the portable vector kernels use
//! (`field::rankine_lanes`, `particle::interaction_lanes`), behind one small trait, [`L8`]
//! (named for the kernels' groups of eight; an implementation has [`L8::N`] lanes, which
//! divides 8).
//!
//! Each operation is defined per lane on plain integers (the doc of each method), and every
//! implementation computes exactly that: [`Portable`] on arrays (the definition, which runs
//! anywhere and which the others are tested against), `Avx2` on one 256-bit register of
//! four lanes (x86-64-v3; with 16 registers, one a value keeps the neighbour kernel out of
//! memory) and `Neon` on two 128-bit registers of two lanes each (aarch64); [`Twice`] puts
//! two values of one side by side (the AVX2 field: its long chain of dependent operations
//! per pair wants two independent ones in flight). A kernel is written once,
//! generic over `L8` and `#[inline(always)]`, and instantiated inside a function that
//! enables the implementation's target features, so the lane operations are inlined into
//! it and compiled with those instructions.
//!
//! An implementation is a token: a value of it exists only where the CPU has its
//! instructions (`new` checks), which is what makes its methods safe to call.
//!
//! The AVX-512 kernels (`field::rankine_avx512`, `particle::interaction_avx512`) predate
//! this layer and stay hand-written: they use mask registers and one-instruction asm
//! (`num::lanes`) that this trait's shape does not express; they compute the same bits.

mod portable;
pub use portable::Portable;

mod twice;
pub use twice::Twice;

#[cfg(target_arch = "x86_64")]
mod avx2;
/// For the AVX2 raster kernel (`render::raster_avx2`).
#[cfg(all(feature = "output", target_arch = "x86_64"))]
pub(crate) use avx2::opaque;
#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "aarch64")]
mod neon;
#[cfg(target_arch = "aarch64")]
pub use neon::Neon;

/// [`L8::N`] lanes of i64 (`V`) and a lane mask (`M`). Arithmetic wraps. Shift counts are lane
/// values read as unsigned: from 64 on, the shifts give 0.
///
/// # Safety
/// A value of the implementing type may only exist where the CPU runs its instructions.
pub unsafe trait L8: Copy {
    type V: Copy;
    type M: Copy;
    /// The lanes: 2, 4 or 8.
    const N: usize;

    /// Every lane `v`.
    fn splat(self, v: i64) -> Self::V;
    /// `v` in both dwords of every lane (a broadcast of 32 bits where the ISA has one).
    #[inline(always)]
    fn splat_dwords(self, v: i32) -> Self::V {
        self.splat(((v as i64) << 32) | (v as u32 as i64))
    }
    /// The lanes of `a[..N]`.
    fn load(self, a: &[i64]) -> Self::V;
    /// The lanes of `a[..N]`, sign-extended.
    fn load_i32(self, a: &[i32]) -> Self::V;
    /// The lanes into `out[..N]`.
    fn store(self, v: Self::V, out: &mut [i64]);

    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn and(self, a: Self::V, b: Self::V) -> Self::V;
    /// `(a as i32 as i64) * (b as i32 as i64)`: the signed product of the low halves.
    fn mul_i32(self, a: Self::V, b: Self::V) -> Self::V;
    /// `(a as u32 as u64 * b as u32 as u64) as i64`: the unsigned product of the low halves.
    fn mul_u32(self, a: Self::V, b: Self::V) -> Self::V;
    /// Logical shift right by the constant `S` (1..=63).
    fn srli<const S: i32>(self, a: Self::V) -> Self::V;
    /// Logical shift left by each lane's count.
    fn sll(self, a: Self::V, c: Self::V) -> Self::V;
    /// Logical shift right by each lane's count.
    fn srl(self, a: Self::V, c: Self::V) -> Self::V;
    /// `a >> 63` (arithmetic): -1 in the negative lanes, else 0.
    fn sign(self, a: Self::V) -> Self::V;
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a.wrapping_abs()`.
    fn abs(self, a: Self::V) -> Self::V;
    /// Leading zeros (64 for 0).
    fn lzcnt(self, a: Self::V) -> Self::V;
    /// Leading zeros of the lanes in [2^low, 2^(low + 32)) (low < 32); other lanes get
    /// any value. For counts a 32-bit search can give (`Avx2`, two registers at once).
    #[inline(always)]
    fn lzcnt_in(self, a: Self::V, low: u32) -> Self::V {
        let _ = low;
        self.lzcnt(a)
    }
    /// `lzcnt_in` of two values (which `Twice` asks for, so that AVX2 packs them).
    #[inline(always)]
    fn lzcnt_in2(self, a: Self::V, b: Self::V, low: u32) -> (Self::V, Self::V) {
        (self.lzcnt_in(a, low), self.lzcnt_in(b, low))
    }
    /// `t[x >> 58]` per lane, x read as unsigned: a table indexed by the top six bits (an
    /// index that needs no mask to stay inside).
    fn lookup_top6(self, t: &[i64; 64], x: Self::V) -> Self::V;
    /// `v[j + k]` sign-extended in each lane k whose bit is set in `bits`, else 0.
    ///
    /// # Safety
    /// `j <= v.len()`, and `j + k < v.len()` for every lane k of `bits`.
    unsafe fn load_i32_masked(self, v: &[i32], j: usize, bits: u8) -> Self::V;
    /// `t[i]` sign-extended per lane.
    ///
    /// # Safety
    /// Every lane must hold an index of `t` (0 <= i < t.len()).
    unsafe fn gather(self, t: &[i32], i: Self::V) -> Self::V;
    /// `t[i]` in the low dword of each lane of `m`, its high dword any value (for an
    /// operand only `mul_i32` or `mul_u32` reads), and 0 in the other lanes.
    ///
    /// # Safety
    /// `t` is not empty, and every lane of `m` holds an index i with i + 1 < t.len() (AVX2
    /// reads the 8 bytes of `t[i]` and `t[i + 1]`).
    #[inline(always)]
    unsafe fn gather_low(self, t: &[i32], i: Self::V, m: Self::M) -> Self::V {
        // SAFETY: the lanes of m hold indices of t, the others 0, an index of t too.
        unsafe { self.keep(m, self.gather(t, self.keep(m, i))) }
    }
    /// The wrapping sum of the lanes.
    fn reduce_add(self, a: Self::V) -> i64;

    fn gt(self, a: Self::V, b: Self::V) -> Self::M;
    /// `a > b` as unsigned.
    fn gt_u(self, a: Self::V, b: Self::V) -> Self::M;
    fn lt(self, a: Self::V, b: Self::V) -> Self::M {
        self.gt(b, a)
    }
    fn le(self, a: Self::V, b: Self::V) -> Self::M {
        self.not(self.gt(a, b))
    }
    fn ge(self, a: Self::V, b: Self::V) -> Self::M {
        self.not(self.gt(b, a))
    }
    /// `t` where `m`, else `f`.
    fn select(self, m: Self::M, t: Self::V, f: Self::V) -> Self::V;
    /// `a` where `m`, else 0.
    fn keep(self, m: Self::M, a: Self::V) -> Self::V;
    /// `a + 1` where `m`, else `a` (one subtraction of the mask where a mask is a lane of
    /// -1).
    #[inline(always)]
    fn inc_where(self, m: Self::M, a: Self::V) -> Self::V {
        self.add(a, self.keep(m, self.splat(1)))
    }

    /// The mask of the lanes whose bits are set in `b` (lane k: bit k, k < N).
    fn mask(self, b: u8) -> Self::M;
    fn or(self, a: Self::M, b: Self::M) -> Self::M;
    fn and_m(self, a: Self::M, b: Self::M) -> Self::M;
    /// `a` and not `b`.
    fn andnot(self, a: Self::M, b: Self::M) -> Self::M;
    fn not(self, a: Self::M) -> Self::M;
    fn any(self, a: Self::M) -> bool;
    fn all(self, a: Self::M) -> bool;
    /// The lanes of `a` as bits (lane k: bit k).
    fn bits(self, a: Self::M) -> u8;
    /// `a` itself, which the compiler may not look into (on AVX2 an empty `asm!`): a mask
    /// carried from one iteration of a loop to the next then stays a whole register, where
    /// LLVM would narrow it to a vector of booleans and widen it again on use (five
    /// operations a register on AVX2, seen in the field kernel's code).
    #[inline(always)]
    fn opaque(self, a: Self::M) -> Self::M {
        a
    }
}

/// The lanes of `v[k..k + N]`, zero past the slice's end.
#[inline(always)]
pub fn load_from<S: L8>(s: S, v: &[i64], k: usize) -> S::V {
    match v.get(k..k + S::N) {
        Some(a) => s.load(a),
        None => {
            let mut a = [0i64; 8];
            let rest = v.get(k..).unwrap_or(&[]);
            a[..rest.len()].copy_from_slice(rest);
            s.load(&a)
        }
    }
}

/// The lanes as an array of N (of eight; the rest 0).
#[cfg(test)]
#[inline(always)]
pub fn to_array<S: L8>(s: S, v: S::V) -> [i64; 8] {
    let mut a = [0i64; 8];
    s.store(v, &mut a);
    a
}

/// Which portable implementations this CPU runs.
pub fn cpu_has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        Avx2::new().is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

pub fn cpu_has_neon() -> bool {
    #[cfg(target_arch = "aarch64")]
    {
        Neon::new().is_some()
    }
    #[cfg(not(target_arch = "aarch64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests;
