//! eq. (15) by AVX-512 (F, BW, VBMI): sixteen pixels at a time in 32-bit lanes, the same
//! integers as `composite::pixel`. The ramps are gathered from their tables; the scene's
//! and the picture's RGB bytes are spread to lanes and packed back by byte permutations.
//!
//! Two rewritings keep the scalar bits in 32 bits. With k = kq 65535 + kr (kr < 65535),
//! floor(k h / 65535) = kq h + floor(kr h / 65535), and for x = kr h <= 65534 * 65535,
//! floor(x / 65535) = (x + (x >> 16) + 1) >> 16 (x = 65535 q + r: x >> 16 is q, or q - 1
//! when r < q, and either way the sum lands in [65536 q, 65536 q + 65535]). Then t <= 65536
//! and base <= 510, so t base + 32768 < 2^26.

use std::arch::x86_64::*;

/// The largest k (Q16) the lanes take: kq h < 2^26 stays far from overflow.
pub(super) const MAX_K: i64 = 1 << 26;

/// The byte permutations: scene channel c of pixel i to byte 0 of lane i, and the packed
/// colours (byte c of lane i) back to byte 3 i + c.
struct Shuffles {
    spread: [__m512i; 3],
    pack: __m512i,
}

impl Shuffles {
    #[target_feature(enable = "avx512f")]
    fn new() -> Shuffles {
        let mut spread = [[0u8; 64]; 3];
        let mut pack = [0u8; 64];
        for i in 0..16 {
            for c in 0..3 {
                spread[c][4 * i] = (3 * i + c) as u8;
                pack[3 * i + c] = (4 * i + c) as u8;
            }
        }
        // SAFETY: 64-byte arrays read as 512-bit vectors, unaligned.
        let v = |b: &[u8; 64]| unsafe { _mm512_loadu_si512(b.as_ptr().cast()) };
        Shuffles {
            spread: spread.each_ref().map(v),
            pack: v(&pack),
        }
    }
}

/// One channel (byte `SH / 8` of the packed colours): the scene's byte plus the flame's,
/// dimmed by t, plus the smoke's, and the lanes above 255 (clamped there).
#[inline]
#[target_feature(enable = "avx512f")]
fn channel<const SH: u32>(
    scene: __m512i,
    light: __m512i,
    smoke: __m512i,
    t: __m512i,
) -> (__m512i, __mmask16) {
    let byte = _mm512_set1_epi32(255);
    let base = _mm512_add_epi32(
        scene,
        _mm512_and_si512(_mm512_srli_epi32::<SH>(light), byte),
    );
    let dimmed = _mm512_add_epi32(_mm512_mullo_epi32(t, base), _mm512_set1_epi32(32768));
    let v = _mm512_add_epi32(
        _mm512_srli_epi32::<16>(dimmed),
        _mm512_and_si512(_mm512_srli_epi32::<SH>(smoke), byte),
    );
    let over = _mm512_cmpgt_epu32_mask(v, byte);
    (_mm512_slli_epi32::<SH>(_mm512_min_epu32(v, byte)), over)
}

/// t = clamp(65536 - floor(k h / 65535), 0, 65536) of each lane's h <= 65535, with k =
/// kq 65535 + kr (see the module docs).
#[inline]
#[target_feature(enable = "avx512f")]
fn transmittance(h: __m512i, kq: __m512i, kr: __m512i) -> __m512i {
    let x = _mm512_mullo_epi32(kr, h);
    let sum = _mm512_add_epi32(
        _mm512_add_epi32(x, _mm512_srli_epi32::<16>(x)),
        _mm512_set1_epi32(1),
    );
    let q = _mm512_add_epi32(_mm512_mullo_epi32(kq, h), _mm512_srli_epi32::<16>(sum));
    _mm512_max_epi32(
        _mm512_sub_epi32(_mm512_set1_epi32(65536), q),
        _mm512_setzero_si512(),
    )
}

/// eq. (15) on the first 16 floor(n / 16) pixels of the slices (n = `bg.len()`): writes
/// their bytes of `out` and returns how many pixels it did and their clamped channels.
/// `ft` and `st` are the ramps' tables (65536 entries), 0 <= k_q16 <= `MAX_K`.
///
/// # Safety
/// The CPU must have AVX-512 F, BW and VBMI.
#[target_feature(enable = "avx512f,avx512bw,avx512vbmi")]
pub(super) unsafe fn compose(
    out: &mut [u8],
    bg: &[[u8; 3]],
    (flame, smoke): (&[u32], &[u32]),
    (ft, st): (&[u32], &[u32]),
    k_q16: i64,
) -> (usize, u64) {
    assert!(ft.len() == 65536 && st.len() == 65536 && (0..=MAX_K).contains(&k_q16));
    let n = bg.len() / 16 * 16;
    assert!(out.len() >= 3 * n && flame.len() >= n && smoke.len() >= n);
    let sh = Shuffles::new();
    let set = _mm512_set1_epi32;
    let (kq, kr) = (set((k_q16 / 65535) as i32), set((k_q16 % 65535) as i32));
    let top = set(65535);
    const KEEP: u64 = 0x1111_1111_1111_1111;
    const BYTES: u64 = (1 << 48) - 1;
    let mut clamped = 0u64;
    for j in (0..n).step_by(16) {
        // SAFETY: j + 16 <= n, within every slice (asserted above).
        let (f, s, scene) = unsafe {
            (
                _mm512_loadu_si512(flame.as_ptr().add(j).cast()),
                _mm512_loadu_si512(smoke.as_ptr().add(j).cast()),
                _mm512_maskz_loadu_epi8(BYTES, bg.as_ptr().add(j).cast()),
            )
        };
        let (f, s) = (_mm512_min_epu32(f, top), _mm512_min_epu32(s, top));
        // SAFETY: the indices are at most 65535, inside the tables.
        let (light, sc) = unsafe {
            (
                _mm512_i32gather_epi32::<4>(f, ft.as_ptr().cast()),
                _mm512_i32gather_epi32::<4>(s, st.as_ptr().cast()),
            )
        };
        let t = transmittance(s, kq, kr);
        let spread = |c: usize| _mm512_maskz_permutexvar_epi8(KEEP, sh.spread[c], scene);
        let (r, kr_) = channel::<0>(spread(0), light, sc, t);
        let (g, kg) = channel::<8>(spread(1), light, sc, t);
        let (b, kb) = channel::<16>(spread(2), light, sc, t);
        clamped += (kr_.count_ones() + kg.count_ones() + kb.count_ones()) as u64;
        let rgb = _mm512_or_si512(_mm512_or_si512(r, g), b);
        let packed = _mm512_permutexvar_epi8(sh.pack, rgb);
        // SAFETY: bytes 3 j .. 3 j + 48 of `out`, inside it (asserted above).
        unsafe { _mm512_mask_storeu_epi8(out.as_mut_ptr().add(3 * j).cast(), BYTES, packed) };
    }
    (n, clamped)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// t of every height for k across [0, MAX_K] (among them every kr from 65530 up, where
    /// kr h is largest), as the scalar formula.
    #[test]
    fn transmittance_of_every_height() {
        if !super::super::composite::cpu_has_lanes() {
            crate::skip::skipped("AVX-512's transmittance (this CPU has no AVX-512 BW and VBMI)");
            return;
        }
        let mut r = crate::rng::Stream::new(17, 5);
        let ks = (0..40).map(|_| r.below(MAX_K as u64 + 1) as i64);
        let ks = ks.chain([0, 1, 65534, 65535, 65536, MAX_K - 1, MAX_K]);
        let ks = ks.chain((65530..65535).map(|kr| 7 * 65535 + kr));
        for k in ks {
            for h0 in (0..65536).step_by(16) {
                let h: [i32; 16] = std::array::from_fn(|i| (h0 + i) as i32);
                // SAFETY: the CPU has the lanes (checked above); 16 lanes in and out.
                let t: [i32; 16] = unsafe {
                    let v = _mm512_loadu_si512(h.as_ptr().cast());
                    let set = _mm512_set1_epi32;
                    let t = transmittance(v, set((k / 65535) as i32), set((k % 65535) as i32));
                    std::mem::transmute(t)
                };
                for i in 0..16 {
                    let want = (65536 - k * h[i] as i64 / 65535).clamp(0, 65536);
                    assert_eq!(t[i] as i64, want, "k {k}, h {}", h[i]);
                }
            }
        }
    }
}
