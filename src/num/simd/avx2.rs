//! [`L8`] on AVX2 (x86-64-v3): four lanes in one 256-bit register, the mask as lanes of all
//! ones. AVX2 lacks some of the operations as single instructions: the 64-bit compares
//! other than `>`, min, max and abs (compares and blends) and the leading-zero count (a
//! binary search of shifts); each is exact on every input, as the tests against
//! [`super::Portable`] check.

use super::L8;
use std::arch::x86_64::*;

/// The AVX2 lane operations; a value exists only where the CPU has AVX2.
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

impl Avx2 {
    pub fn new() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

type R = __m256i;

/// Runs AVX2 intrinsics. Only the `Avx2` token's methods use it.
macro_rules! avx2 {
    ($e:expr) => {
        // SAFETY: `Avx2` exists only where the CPU has AVX2.
        unsafe { $e }
    };
}

/// `L8::opaque` (and the AVX2 raster kernel's stores): the register named in an empty
/// `asm!`, so LLVM cannot see what it holds.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn opaque(mut a: R) -> R {
    // SAFETY: no instruction; the register is only named (in a comment).
    unsafe {
        std::arch::asm!(
            "/* {a} */",
            a = inout(ymm_reg) a,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    a
}

#[inline(always)]
unsafe fn gt(a: R, b: R) -> R {
    _mm256_cmpgt_epi64(a, b)
}

#[inline(always)]
unsafe fn blend(m: R, t: R, f: R) -> R {
    _mm256_blendv_epi8(f, t, m)
}

/// The bit length by a binary search (the top half by a shift, as the signed compares
/// below cannot see it), then 64 less it.
#[inline(always)]
unsafe fn lzcnt(a: R) -> R {
    let zero = _mm256_setzero_si256();
    let top = _mm256_cmpeq_epi64(_mm256_srli_epi64::<32>(a), zero);
    let mut n = _mm256_andnot_si256(top, _mm256_set1_epi64x(32));
    let mut x = srlv(a, n);
    // x < 2^32 from here: the signed compares are exact.
    macro_rules! step {
        ($s:literal) => {
            let k = _mm256_and_si256(
                gt(x, _mm256_set1_epi64x((1 << $s) - 1)),
                _mm256_set1_epi64x($s),
            );
            x = srlv(x, k);
            n = _mm256_add_epi64(n, k);
        };
    }
    step!(16);
    step!(8);
    step!(4);
    step!(2);
    step!(1);
    // x is now the top bit (0 only for a = 0).
    _mm256_sub_epi64(_mm256_set1_epi64x(64), _mm256_add_epi64(n, x))
}

/// The bit length of each 32-bit lane (0 for 0): two steps of the binary search leave
/// x < 2^8, whose length is the larger of two nibble tables' entries (one vpshufb each: the
/// high nibble's length plus four, the low nibble's length), in place of four more steps.
#[inline(always)]
unsafe fn bit_length32(x: R) -> R {
    let top = _mm256_cmpeq_epi32(_mm256_srli_epi32::<16>(x), _mm256_setzero_si256());
    let mut n = _mm256_andnot_si256(top, _mm256_set1_epi32(16));
    let mut x = _mm256_srlv_epi32(x, n);
    // x < 2^16 from here: the signed compare is exact.
    let k = _mm256_and_si256(
        _mm256_cmpgt_epi32(x, _mm256_set1_epi32(255)),
        _mm256_set1_epi32(8),
    );
    x = _mm256_srlv_epi32(x, k);
    n = _mm256_add_epi32(n, k);
    // x < 2^8: each dword's low byte holds it, its other bytes are 0 (entries 0 below).
    #[rustfmt::skip]
    let high = _mm256_setr_epi8(
        0, 5, 6, 6, 7, 7, 7, 7, 8, 8, 8, 8, 8, 8, 8, 8,
        0, 5, 6, 6, 7, 7, 7, 7, 8, 8, 8, 8, 8, 8, 8, 8,
    );
    #[rustfmt::skip]
    let low = _mm256_setr_epi8(
        0, 1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4,
        0, 1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4,
    );
    let h = _mm256_shuffle_epi8(high, _mm256_srli_epi32::<4>(x));
    let l = _mm256_shuffle_epi8(low, _mm256_and_si256(x, _mm256_set1_epi32(15)));
    _mm256_add_epi32(n, _mm256_max_epu8(h, l))
}

/// `lzcnt_in` of two registers by one search over eight 32-bit lanes: a lane in
/// [2^low, 2^(low + 32)) shifted down by `low` fits 32 bits and is not 0, and its leading
/// zeros are 64 - low less that lane's bit length.
#[inline(always)]
unsafe fn lzcnt_in2(a: R, b: R, low: u32) -> (R, R) {
    let c = _mm_cvtsi32_si128(low as i32);
    let (a, b) = (_mm256_srl_epi64(a, c), _mm256_srl_epi64(b, c));
    // a's lanes in the even dwords, b's in the odd ones.
    let n = bit_length32(_mm256_blend_epi32::<0xaa>(a, _mm256_slli_epi64::<32>(b)));
    let top = _mm256_set1_epi64x(64 - low as i64);
    let low_dwords = _mm256_set1_epi64x(u32::MAX as i64);
    (
        _mm256_sub_epi64(top, _mm256_and_si256(n, low_dwords)),
        _mm256_sub_epi64(top, _mm256_srli_epi64::<32>(n)),
    )
}

// The two 32x32 products as one instruction each, by inline assembly, which LLVM cannot
// rewrite. Through the intrinsics it turns a product of a gathered or masked-loaded operand
// into the full 64x64 product: three multiplies and four shifts and adds (seen in the
// neighbour kernel's code: vpsllq/vpsrad/vpsrlq around three vpmuludq), as it does on
// AVX-512 (`num::lanes`, whose macro this is).
use crate::num::lanes::one_instruction;

one_instruction!(
    "avx2",
    R,
    ymm_reg,
    /// `_mm256_mul_epi32`: the signed products of each qword's low dwords (vpmuldq).
    mul_i32,
    "vpmuldq"
);
one_instruction!(
    "avx2",
    R,
    ymm_reg,
    /// `_mm256_mul_epu32`: the unsigned products of each qword's low dwords (vpmuludq).
    mul_u32,
    "vpmuludq"
);

// The variable shifts too: through the intrinsics LLVM guards each with a compare and a
// mask to keep "counts above 63 give 0", which the instruction already does (three
// operations more per shift, seen in the AVX2 field's loop).
one_instruction!(
    "avx2",
    R,
    ymm_reg,
    /// `_mm256_sllv_epi64(a, counts)` (vpsllvq: counts above 63 give 0).
    sllv,
    "vpsllvq"
);
one_instruction!(
    "avx2",
    R,
    ymm_reg,
    /// `_mm256_srlv_epi64(a, counts)` (vpsrlvq: counts above 63 give 0).
    srlv,
    "vpsrlvq"
);

/// The mask of four lanes from the low bits of `b`, as lanes of 32 bits (for maskload).
#[inline(always)]
unsafe fn mask32(b: u8) -> __m128i {
    let v = _mm_set1_epi32(b as i32);
    let bits = _mm_set_epi32(8, 4, 2, 1);
    _mm_cmpeq_epi32(_mm_and_si128(v, bits), bits)
}

// SAFETY: a value of `Avx2` exists only where the CPU has AVX2 (`Avx2::new`).
unsafe impl L8 for Avx2 {
    type V = R;
    type M = R;
    const N: usize = 4;

    #[inline(always)]
    fn splat(self, v: i64) -> R {
        avx2!(_mm256_set1_epi64x(v))
    }
    #[inline(always)]
    fn splat_dwords(self, v: i32) -> R {
        avx2!(_mm256_set1_epi32(v))
    }
    #[inline(always)]
    fn load(self, a: &[i64]) -> R {
        assert!(a.len() >= 4);
        avx2!(_mm256_loadu_si256(a.as_ptr().cast()))
    }
    #[inline(always)]
    fn load_i32(self, a: &[i32]) -> R {
        assert!(a.len() >= 4);
        avx2!(_mm256_cvtepi32_epi64(_mm_loadu_si128(a.as_ptr().cast())))
    }
    #[inline(always)]
    fn store(self, v: R, out: &mut [i64]) {
        assert!(out.len() >= 4);
        avx2!(_mm256_storeu_si256(out.as_mut_ptr().cast(), v))
    }
    #[inline(always)]
    fn add(self, a: R, b: R) -> R {
        avx2!(_mm256_add_epi64(a, b))
    }
    #[inline(always)]
    fn sub(self, a: R, b: R) -> R {
        avx2!(_mm256_sub_epi64(a, b))
    }
    #[inline(always)]
    fn and(self, a: R, b: R) -> R {
        avx2!(_mm256_and_si256(a, b))
    }
    #[inline(always)]
    fn mul_i32(self, a: R, b: R) -> R {
        avx2!(mul_i32(a, b))
    }
    #[inline(always)]
    fn mul_u32(self, a: R, b: R) -> R {
        avx2!(mul_u32(a, b))
    }
    #[inline(always)]
    fn srli<const S: i32>(self, a: R) -> R {
        avx2!(_mm256_srli_epi64::<S>(a))
    }
    #[inline(always)]
    fn sll(self, a: R, c: R) -> R {
        avx2!(sllv(a, c))
    }
    #[inline(always)]
    fn srl(self, a: R, c: R) -> R {
        avx2!(srlv(a, c))
    }
    #[inline(always)]
    fn sign(self, a: R) -> R {
        avx2!(gt(_mm256_setzero_si256(), a))
    }
    #[inline(always)]
    fn min(self, a: R, b: R) -> R {
        avx2!(blend(gt(a, b), b, a))
    }
    #[inline(always)]
    fn max(self, a: R, b: R) -> R {
        avx2!(blend(gt(a, b), a, b))
    }
    #[inline(always)]
    fn abs(self, a: R) -> R {
        avx2!({
            let s = gt(_mm256_setzero_si256(), a);
            _mm256_sub_epi64(_mm256_xor_si256(a, s), s)
        })
    }
    #[inline(always)]
    fn lzcnt(self, a: R) -> R {
        avx2!(lzcnt(a))
    }
    #[inline(always)]
    fn lzcnt_in2(self, a: R, b: R, low: u32) -> (R, R) {
        avx2!(lzcnt_in2(a, b, low))
    }
    #[inline(always)]
    fn lookup_top6(self, t: &[i64; 64], x: R) -> R {
        // Indices below 64 by the shift, inside the table.
        avx2!(_mm256_i64gather_epi64::<8>(
            t.as_ptr(),
            _mm256_srli_epi64::<58>(x)
        ))
    }
    #[inline(always)]
    unsafe fn load_i32_masked(self, v: &[i32], j: usize, bits: u8) -> R {
        // SAFETY: AVX2 (the token); the caller's: j <= v.len() and the lanes of `bits` lie
        // inside `v`; the masked-out lanes are not read.
        unsafe { _mm256_cvtepi32_epi64(_mm_maskload_epi32(v.as_ptr().add(j), mask32(bits))) }
    }
    #[inline(always)]
    unsafe fn gather(self, t: &[i32], i: R) -> R {
        // SAFETY: AVX2 (the token); the caller's: every index is inside `t`.
        unsafe { _mm256_cvtepi32_epi64(_mm256_i64gather_epi32::<4>(t.as_ptr(), i)) }
    }
    #[inline(always)]
    unsafe fn gather_low(self, t: &[i32], i: R, m: R) -> R {
        // SAFETY: AVX2 (the token); the caller's: the 8 bytes at t[i] lie inside `t` for
        // every lane of m, and the others are not read. One qword gather: no sign
        // extension after a dword one, and a mask in place of clamping the indices.
        unsafe { _mm256_mask_i64gather_epi64::<4>(_mm256_setzero_si256(), t.as_ptr().cast(), i, m) }
    }
    #[inline(always)]
    fn reduce_add(self, a: R) -> i64 {
        let mut out = [0i64; 4];
        self.store(a, &mut out);
        out.iter().fold(0i64, |s, &v| s.wrapping_add(v))
    }
    #[inline(always)]
    fn gt(self, a: R, b: R) -> R {
        avx2!(gt(a, b))
    }
    #[inline(always)]
    fn gt_u(self, a: R, b: R) -> R {
        avx2!({
            let top = _mm256_set1_epi64x(i64::MIN);
            gt(_mm256_xor_si256(a, top), _mm256_xor_si256(b, top))
        })
    }
    #[inline(always)]
    fn select(self, m: R, t: R, f: R) -> R {
        avx2!(blend(m, t, f))
    }
    #[inline(always)]
    fn keep(self, m: R, a: R) -> R {
        avx2!(_mm256_and_si256(m, a))
    }
    #[inline(always)]
    fn inc_where(self, m: R, a: R) -> R {
        avx2!(_mm256_sub_epi64(a, m))
    }
    #[inline(always)]
    fn mask(self, b: u8) -> R {
        avx2!(_mm256_cvtepi32_epi64(mask32(b)))
    }
    #[inline(always)]
    fn or(self, a: R, b: R) -> R {
        avx2!(_mm256_or_si256(a, b))
    }
    #[inline(always)]
    fn and_m(self, a: R, b: R) -> R {
        avx2!(_mm256_and_si256(a, b))
    }
    #[inline(always)]
    fn andnot(self, a: R, b: R) -> R {
        avx2!(_mm256_andnot_si256(b, a))
    }
    #[inline(always)]
    fn not(self, a: R) -> R {
        avx2!(_mm256_xor_si256(a, _mm256_set1_epi64x(-1)))
    }
    #[inline(always)]
    fn any(self, a: R) -> bool {
        avx2!(_mm256_testz_si256(a, a) == 0)
    }
    #[inline(always)]
    fn opaque(self, a: R) -> R {
        avx2!(opaque(a))
    }
    #[inline(always)]
    fn all(self, a: R) -> bool {
        avx2!(_mm256_testc_si256(a, _mm256_set1_epi64x(-1)) != 0)
    }
    #[inline(always)]
    fn bits(self, a: R) -> u8 {
        avx2!(_mm256_movemask_pd(_mm256_castsi256_pd(a)) as u8)
    }
}
