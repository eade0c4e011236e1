//! eq. (15) by AVX2: eight pixels at a time in 32-bit lanes, the same integers as
//! `composite::pixel`, by `composite_avx512`'s two rewritings (its module docs: the split of
//! k at a multiple of 65535, the division by 65535 as shifts). The ramps are gathered from
//! their tables. AVX2's byte shuffles stay within 128-bit halves, so the scene's RGB bytes
//! come in as two 16-byte loads, pixels 0-3 and 4-7 (12 bytes each, in one half each), and
//! go out as two 16-byte stores whose last 4 bytes the next store (or the scalar rest)
//! overwrites: a group of eight needs 28 bytes from its start, so the last two pixels of a
//! run are always the scalar code's.

use super::composite_avx512::MAX_K;
use std::arch::x86_64::*;

/// The byte shuffles within each half: scene channel c of pixel i (of 4) to byte 0 of lane
/// i, and the packed colours (byte c of lane i) back to byte 3 i + c.
struct Shuffles {
    spread: [__m256i; 3],
    pack: __m256i,
}

impl Shuffles {
    #[target_feature(enable = "avx2")]
    fn new() -> Shuffles {
        // 0x80: the byte becomes 0.
        let mut spread = [[0x80u8; 32]; 3];
        let mut pack = [0x80u8; 32];
        for half in [0, 16] {
            for i in 0..4 {
                for c in 0..3 {
                    spread[c][half + 4 * i] = (3 * i + c) as u8;
                    pack[half + 3 * i + c] = (4 * i + c) as u8;
                }
            }
        }
        // SAFETY: 32-byte arrays read as 256-bit vectors, unaligned.
        let v = |b: &[u8; 32]| unsafe { _mm256_loadu_si256(b.as_ptr().cast()) };
        Shuffles {
            spread: spread.each_ref().map(v),
            pack: v(&pack),
        }
    }
}

/// One channel (byte `SH / 8` of the packed colours): the scene's byte plus the flame's,
/// dimmed by t, plus the smoke's, and the lanes above 255 (clamped there), as
/// `composite_avx512::channel`.
#[inline]
#[target_feature(enable = "avx2")]
fn channel<const SH: i32>(
    scene: __m256i,
    light: __m256i,
    smoke: __m256i,
    t: __m256i,
) -> (__m256i, __m256i) {
    let byte = _mm256_set1_epi32(255);
    let base = _mm256_add_epi32(
        scene,
        _mm256_and_si256(_mm256_srli_epi32::<SH>(light), byte),
    );
    let dimmed = _mm256_add_epi32(_mm256_mullo_epi32(t, base), _mm256_set1_epi32(32768));
    let v = _mm256_add_epi32(
        _mm256_srli_epi32::<16>(dimmed),
        _mm256_and_si256(_mm256_srli_epi32::<SH>(smoke), byte),
    );
    // v <= 510 + 255 (the dimmed base, the smoke): the signed compare is the unsigned one.
    let over = _mm256_cmpgt_epi32(v, byte);
    (_mm256_slli_epi32::<SH>(_mm256_min_epu32(v, byte)), over)
}

/// `composite_avx512::transmittance` on eight lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn transmittance(h: __m256i, kq: __m256i, kr: __m256i) -> __m256i {
    let x = _mm256_mullo_epi32(kr, h);
    let sum = _mm256_add_epi32(
        _mm256_add_epi32(x, _mm256_srli_epi32::<16>(x)),
        _mm256_set1_epi32(1),
    );
    let q = _mm256_add_epi32(_mm256_mullo_epi32(kq, h), _mm256_srli_epi32::<16>(sum));
    _mm256_max_epi32(
        _mm256_sub_epi32(_mm256_set1_epi32(65536), q),
        _mm256_setzero_si256(),
    )
}

/// The pixels of `bg` (of length n) this kernel composes: whole groups of eight, each
/// with 28 bytes of the scene from its start (so at most n - 2).
pub(super) fn share(n: usize) -> usize {
    n.saturating_sub(2) / 8 * 8
}

/// eq. (15) on the first `share(n)` pixels of the slices (n = `bg.len()`): writes their
/// bytes of `out` (and may write 0 to the 4 bytes after them, which the caller's scalar
/// rest writes) and returns how many pixels it did and their clamped channels. `ft` and
/// `st` are the ramps' tables (65536 entries), 0 <= k_q16 <= `MAX_K`.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn compose(
    out: &mut [u8],
    bg: &[[u8; 3]],
    (flame, smoke): (&[u32], &[u32]),
    (ft, st): (&[u32], &[u32]),
    k_q16: i64,
) -> (usize, u64) {
    assert!(ft.len() == 65536 && st.len() == 65536 && (0..=MAX_K).contains(&k_q16));
    let n = share(bg.len());
    // The last group's 28 bytes lie inside the scene, and `out` is as long.
    assert!(n == 0 || 3 * (n - 8) + 28 <= 3 * bg.len());
    assert!(out.len() >= 3 * bg.len() && flame.len() >= n && smoke.len() >= n);
    let sh = Shuffles::new();
    let set = _mm256_set1_epi32;
    let (kq, kr) = (set((k_q16 / 65535) as i32), set((k_q16 % 65535) as i32));
    let top = set(65535);
    let mut clamped = 0u64;
    for j in (0..n).step_by(8) {
        // SAFETY: j + 8 <= n, within the ramps' slices, and 3 j + 28 <= 3 bg.len(), within
        // the scene (asserted above).
        let (f, s, scene) = unsafe {
            let p = bg.as_ptr().add(j).cast::<u8>();
            (
                _mm256_loadu_si256(flame.as_ptr().add(j).cast()),
                _mm256_loadu_si256(smoke.as_ptr().add(j).cast()),
                _mm256_loadu2_m128i(p.add(12).cast(), p.cast()),
            )
        };
        let (f, s) = (_mm256_min_epu32(f, top), _mm256_min_epu32(s, top));
        // SAFETY: the indices are at most 65535, inside the tables.
        let (light, sc) = unsafe {
            (
                _mm256_i32gather_epi32::<4>(ft.as_ptr().cast(), f),
                _mm256_i32gather_epi32::<4>(st.as_ptr().cast(), s),
            )
        };
        let t = transmittance(s, kq, kr);
        let spread = |c: usize| _mm256_shuffle_epi8(scene, sh.spread[c]);
        let (r, kr_) = channel::<0>(spread(0), light, sc, t);
        let (g, kg) = channel::<8>(spread(1), light, sc, t);
        let (b, kb) = channel::<16>(spread(2), light, sc, t);
        let over = |m: __m256i| _mm256_movemask_ps(_mm256_castsi256_ps(m)).count_ones();
        clamped += (over(kr_) + over(kg) + over(kb)) as u64;
        let rgb = _mm256_or_si256(_mm256_or_si256(r, g), b);
        let packed = _mm256_shuffle_epi8(rgb, sh.pack);
        // SAFETY: bytes 3 j .. 3 j + 28 of `out`, inside it (asserted above); the high half
        // is stored second, over the low half's 4 zero bytes.
        unsafe {
            let o = out.as_mut_ptr().add(3 * j);
            _mm_storeu_si128(o.cast(), _mm256_castsi256_si128(packed));
            _mm_storeu_si128(o.add(12).cast(), _mm256_extracti128_si256::<1>(packed));
        }
    }
    (n, clamped)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The share is the most whole groups of eight whose 28 bytes fit.
    #[test]
    fn the_share_is_every_group_that_fits() {
        for n in 0..200 {
            let fits = |g: usize| 3 * (8 * g - 8) + 28 <= 3 * n;
            let groups = (1..=n / 8).take_while(|&g| fits(g)).last().unwrap_or(0);
            assert_eq!(share(n), 8 * groups, "{n} pixels");
        }
    }

    /// t of every height for k across [0, MAX_K], as the scalar formula.
    #[test]
    fn transmittance_of_every_height() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            crate::skip::skipped("AVX2's transmittance (this CPU has no AVX2)");
            return;
        }
        let mut r = crate::rng::Stream::new(17, 6);
        let ks = (0..40).map(|_| r.below(MAX_K as u64 + 1) as i64);
        let ks = ks.chain([0, 1, 65534, 65535, 65536, MAX_K - 1, MAX_K]);
        let ks = ks.chain((65530..65535).map(|kr| 7 * 65535 + kr));
        for k in ks {
            for h0 in (0..65536).step_by(8) {
                let h: [i32; 8] = std::array::from_fn(|i| (h0 + i) as i32);
                // SAFETY: the CPU has AVX2 (checked above); 8 lanes in and out.
                let t: [i32; 8] = unsafe { lanes_t(&h, k) };
                for i in 0..8 {
                    let want = (65536 - k * h[i] as i64 / 65535).clamp(0, 65536);
                    assert_eq!(t[i] as i64, want, "k {k}, h {}", h[i]);
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    fn lanes_t(h: &[i32; 8], k: i64) -> [i32; 8] {
        let set = _mm256_set1_epi32;
        let mut out = [0i32; 8];
        // SAFETY: 32-byte unaligned loads and stores of eight i32.
        unsafe {
            let v = _mm256_loadu_si256(h.as_ptr().cast());
            let t = transmittance(v, set((k / 65535) as i32), set((k % 65535) as i32));
            _mm256_storeu_si256(out.as_mut_ptr().cast(), t);
        }
        out
    }
}
