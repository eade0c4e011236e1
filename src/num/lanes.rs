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
