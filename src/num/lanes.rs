//! The scalar rules' arithmetic on AVX-512 lanes of raw bits (i64), shared by the vector
//! kernels (`field::rankine_avx512`, `particle::interaction_avx512`).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// `round_shr` of the scalar code, per lane: (p + half - [p < 0]) >> f, arithmetic (ties
/// away from zero, so sign-symmetric).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
pub fn round_shr(p: __m512i, half: __m512i, f: __m512i) -> __m512i {
    let t = _mm512_sub_epi64(_mm512_add_epi64(p, half), _mm512_srli_epi64::<63>(p));
    _mm512_srav_epi64(t, f)
}

// The 32x32 -> 64 products as one instruction each. Through the intrinsics LLVM rewrites a
// product as a 64-bit multiply of extended operands, and where it loses track of the
// extension (a gathered or blended operand) it emits the full 64x64 product: three
// multiplies and four shifts and adds (seen in the neighbour kernel). Inline assembly is
// opaque to that rewriting.

/// `_mm512_mul_epi32`: the signed products of each qword's low dwords (vpmuldq).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
pub fn mul_i32(a: __m512i, b: __m512i) -> __m512i {
    let r: __m512i;
    // SAFETY: a register-only instruction of a feature this function requires.
    unsafe {
        std::arch::asm!(
            "vpmuldq {r}, {a}, {b}",
            r = lateout(zmm_reg) r,
            a = in(zmm_reg) a,
            b = in(zmm_reg) b,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    r
}

/// `_mm512_mul_epu32`: the unsigned products of each qword's low dwords (vpmuludq).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
pub fn mul_u32(a: __m512i, b: __m512i) -> __m512i {
    let r: __m512i;
    // SAFETY: a register-only instruction of a feature this function requires.
    unsafe {
        std::arch::asm!(
            "vpmuludq {r}, {a}, {b}",
            r = lateout(zmm_reg) r,
            a = in(zmm_reg) a,
            b = in(zmm_reg) b,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    r
}

/// `_mm512_sllv_epi64` (vpsllvq: counts above 63 give 0). Through the intrinsic LLVM adds
/// a compare and a mask to keep that rule for counts it cannot bound.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
pub fn shl_var(a: __m512i, count: __m512i) -> __m512i {
    let r: __m512i;
    // SAFETY: a register-only instruction of a feature this function requires.
    unsafe {
        std::arch::asm!(
            "vpsllvq {r}, {a}, {c}",
            r = lateout(zmm_reg) r,
            a = in(zmm_reg) a,
            c = in(zmm_reg) count,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    r
}

/// `_mm512_srlv_epi64` (vpsrlvq: counts above 63 give 0), as `shl_var`.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
pub fn shr_var(a: __m512i, count: __m512i) -> __m512i {
    let r: __m512i;
    // SAFETY: a register-only instruction of a feature this function requires.
    unsafe {
        std::arch::asm!(
            "vpsrlvq {r}, {a}, {c}",
            r = lateout(zmm_reg) r,
            a = in(zmm_reg) a,
            c = in(zmm_reg) count,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    r
}
