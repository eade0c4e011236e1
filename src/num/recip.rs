//! The Rankine tail's quotient for the formats stored in 32 bits (I16F16, I24F8):
//! k = |Γ| 2^2F / n2, rounded, by an integer reciprocal of n2 instead of a division.
//!
//! Why not the exact quotient: the tail is one quotient per vortex-particle pair, the
//! bulk of a step's arithmetic, and integer SIMD has no division; an exact one took two
//! remainder corrections after the reciprocal, as many operations as everything else of a
//! pair. This reciprocal is good to about 2^-24 (tested): below the format's own rounding
//! of k for every k under 2^23 raw (128 units of I16F16), far above any vortex's Ω here.
//!
//! The rule, on u64 integers (`tail_quotient`; the vector kernel does the same per lane):
//! 1. normalise: lz = leading zeros of n2, dn = floor(n2 2^lz / 2^33) in [2^30, 2^31),
//!    e = dn + 1 (> n2 2^(lz-33), so the reciprocal of e is below that of n2);
//! 2. seed v0 <= 2^61 / e from a chord over 32 segments of dn, moved below the curve by
//!    its bow (tables made by integer code, good to about 2^-12);
//! 3. one Newton step v = v0 + floor(v0 floor((2^61 - e v0) / 2^30) / 2^31), which
//!    squares the error and stays at or below 2^61 / e (all unsigned: the seed is below);
//! 4. k = floor((floor(|Γ| v / 2^(sh-1)) + 1) / 2) with sh = 94 - 2F - lz, the quotient
//!    rounded half up (|Γ| v / 2^sh approximates |Γ| 2^2F / n2 from below).
//!
//! So k never exceeds the exactly rounded quotient, and a bound on that bounds k too.

/// Segments of the seed: dn's bits below its leading one, taken 5 at a time.
const SEGMENTS: usize = 32;

/// The seed's chord per segment: `SEED_AT[i]` at the segment's start (less the bow),
/// `SEED_DROP[i]` over its width 2^25; from integer code.
pub const SEED_AT: [i32; SEGMENTS] = seed().0;
pub const SEED_DROP: [i32; SEGMENTS] = seed().1;

/// `SEED_AT[i] + SEED_DROP[i] (32 + i)` modulo 2^32 (each in [2^31, 2^32): read it as
/// u32): the seed from the whole dn rather than its low 25 bits. With
/// dn = (32 + i) 2^25 + t, `floor(SEED_DROP[i] dn / 2^25)` is
/// `SEED_DROP[i] (32 + i) + floor(SEED_DROP[i] t / 2^25)`, so v0 = `SEED_FROM_DN[i]` -
/// `floor(SEED_DROP[i] dn / 2^25)` modulo 2^32, which is v0 itself (below 2^31): for the
/// vector kernels, which read only the low 32 bits of v0 and spare the mask of t.
pub const SEED_FROM_DN: [i32; SEGMENTS] = {
    let mut t = [0i32; SEGMENTS];
    let mut i = 0;
    while i < SEGMENTS {
        t[i] = (SEED_AT[i] as i64 + SEED_DROP[i] as i64 * (32 + i as i64)) as u32 as i32;
        i += 1;
    }
    t
};

const fn seed() -> ([i32; SEGMENTS], [i32; SEGMENTS]) {
    let (mut at, mut drop) = ([0i32; SEGMENTS], [0i32; SEGMENTS]);
    let one = 1u64 << 61;
    let mut i = 0;
    while i < SEGMENTS {
        let (a, b) = (
            (1u64 << 30) + ((i as u64) << 25),
            (1u64 << 30) + ((i as u64 + 1) << 25),
        );
        let (fa, fb) = (one / a, one / b);
        // The chord of 2^61/x over [a, b] lies above it by at most its bow,
        // 2^61 (1/sqrt(a) - 1/sqrt(b))^2 = 2^61 (a + b - 2 sqrt(ab)) / (ab); the floor of the
        // square root only overstates it.
        let (a, b) = (a as u128, b as u128);
        let x = ((a + b) << 20) - 2 * ((a * b) << 40).isqrt();
        let bow = ((x << 41) / (a * b) + 1) as u64;
        // Below the curve by the bow, and by 4 more: the chord's own floors (< 1 each way)
        // and e = dn + 1 in place of dn (2^61/dn - 2^61/e < 2).
        at[i] = (fa - bow - 4) as i32;
        drop[i] = (fa - fb) as i32;
        assert!(fa - bow - 4 < 1 << 31 && fa - fb < 1 << 31);
        i += 1;
    }
    (at, drop)
}

/// v ~ 2^61 / e and lz for n2 >= 1 (steps 1-3 above): v <= 2^61 / e < 2^(94-lz) / n2.
#[inline]
pub fn reciprocal(n2: u64) -> (u64, u32) {
    let lz = n2.leading_zeros();
    let dn = (n2 << lz) >> 33;
    let e = dn + 1;
    let i = ((dn >> 25) & (SEGMENTS as u64 - 1)) as usize;
    let t = dn & ((1 << 25) - 1);
    let v0 = SEED_AT[i] as u64 - ((SEED_DROP[i] as u64 * t) >> 25);
    // v0 <= 2^61 / e, so the error is not negative, and below 2^50 (e v0 < 2^62).
    let err = (1u64 << 61) - e * v0;
    let v = v0 + ((v0 * (err >> 30)) >> 31);
    (v, lz)
}

/// k for |Γ| raw `g` <= 2^31, `frac` = F and n2 >= 1 (step 4): the caller saturates k from
/// 2^31 on. For n2 = 0 there is no quotient (the caller's division by zero).
#[inline]
pub fn tail_quotient(g: u64, frac: u32, n2: u64) -> u64 {
    let (v, lz) = reciprocal(n2);
    let p = g as u128 * v as u128;
    let sh = 94 - 2 * frac as i32 - lz as i32;
    if sh >= 1 {
        (((p >> (sh - 1)) + 1) >> 1) as u64
    } else {
        // Only for n2 below 2^(2F-31): a quotient far past saturation unless g = 0.
        (p << (-sh).min(64)).min(u64::MAX as u128) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Splitmix64: a fixed, seedless input sequence.
    fn inputs() -> impl FnMut() -> u64 {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        move || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
    }

    /// The relative error of v against 2^61 / e (in units of 2^-30), over every segment and
    /// random mantissas: from below, and within 2^-24; and the seed from below too.
    #[test]
    fn reciprocal_is_from_below_within_2_pow_minus_24() {
        let mut next = inputs();
        let mut worst = 0u128;
        let mut check = |n2: u64| {
            let (v, lz) = reciprocal(n2);
            let dn = (n2 << lz) >> 33;
            let e = (dn + 1) as u128;
            let i = (dn >> 25) as usize & (SEGMENTS - 1);
            let v0 = SEED_AT[i] as u128
                - ((SEED_DROP[i] as u128 * (dn as u128 & ((1 << 25) - 1))) >> 25);
            assert!(v0 * e <= 1 << 61, "n2={n2}: seed above");
            let exact = (1u128 << 91) / e; // 2^61 / e in units of 2^-30
            let got = (v as u128) << 30;
            assert!(got <= exact, "n2={n2}: {got} above {exact}");
            // (exact - got) / exact in units of 2^-30.
            let rel = ((exact - got) << 30) / exact;
            worst = worst.max(rel);
        };
        for sh in 0..64 {
            for n2 in [1u64 << sh, (1u64 << sh) | ((1 << sh) - 1), (1u64 << sh) + 1] {
                check(n2);
            }
        }
        for i in 0..SEGMENTS as u64 {
            for f in 0..4096u64 {
                check((1 << 62) | (i << 57) | (f << 45));
            }
        }
        for _ in 0..200_000 {
            check((next() >> (next() % 64)).max(1));
        }
        assert!(worst <= 1 << 6, "worst relative error {worst} / 2^30");
        // A better bound than claimed would mean the test does not look.
        assert!(worst > 1, "worst {worst}");
    }

    /// The seed from the whole dn (`SEED_FROM_DN`, as the vector kernels take it) is the
    /// seed of the rule in its low 32 bits, for every segment at its ends and inside it.
    #[test]
    fn seed_from_dn_is_the_seed_modulo_2_pow_32() {
        let mut next = inputs();
        for i in 0..SEGMENTS {
            let ts = [0u64, 1, (1 << 24) - 1, 1 << 24, (1 << 25) - 1];
            for t in ts.into_iter().chain((0..2000).map(|_| next() >> 39)) {
                let dn = ((32 + i as u64) << 25) | t;
                let v0 = SEED_AT[i] as u64 - ((SEED_DROP[i] as u64 * t) >> 25);
                let from_dn =
                    (SEED_FROM_DN[i] as u32 as u64).wrapping_sub((SEED_DROP[i] as u64 * dn) >> 25);
                assert_eq!(from_dn as u32 as u64, v0, "segment {i}, t = {t}");
            }
        }
    }

    /// k against the exactly rounded quotient floor((g 2^2F + floor(n2/2)) / n2): never
    /// above it, within 1 below it for quotients under 2^23, within 2^-23 relative above.
    #[test]
    fn quotient_is_within_one_of_the_exact_rounding() {
        let mut next = inputs();
        let mut off = 0u32;
        for frac in [8u32, 16] {
            for _ in 0..300_000 {
                let g = (next() >> (32 + next() % 32)).min(1 << 31);
                let n2 = (next() >> (next() % 64)).max(1);
                let exact = ((g as u128) << (2 * frac)) + (n2 / 2) as u128;
                let exact = exact / n2 as u128;
                let k = tail_quotient(g, frac, n2) as u128;
                if exact >= 1 << 40 {
                    assert!(k >= 1 << 31, "g={g} n2={n2}: must saturate");
                    continue;
                }
                assert!(k <= exact, "g={g} n2={n2} F={frac}: {k} above {exact}");
                let slack = 1 + (exact >> 23);
                assert!(
                    exact - k <= slack,
                    "g={g} n2={n2} F={frac}: {k} for {exact}"
                );
                off += (k != exact) as u32;
            }
        }
        // It is an approximation: some quotients do differ (else the test sees nothing).
        assert!(off > 0);
    }

    #[test]
    fn seed_is_a_chord_below_the_bow() {
        for i in 0..SEGMENTS {
            let a = (1u64 << 30) + ((i as u64) << 25);
            let (fa, fb) = ((1u64 << 61) / a, (1u64 << 61) / (a + (1 << 25)));
            assert_eq!(SEED_DROP[i] as u64, fa - fb);
            assert!((SEED_AT[i] as u64) < fa && fa - (SEED_AT[i] as u64) < fa >> 11);
        }
    }
}
