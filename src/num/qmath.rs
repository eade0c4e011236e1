//! Integer transcendental functions on wide fixed-point numbers.
//!
//! `fixed` has no exp or ln, and the determinism rules forbid floats in the fixed-point path,
//! so these are written with integers only: range reduction by ln 2 and a fixed-order Horner
//! polynomial. Constants are committed integers (ln 2 to 62 and 30 fractional bits) or come
//! from integer code (the inverse factorials). Two precisions: Q62 in `i128` (for formats with
//! more than 16 fractional bits, and for rare calls such as sampling) and Q30 in `i64` (the
//! fast path for 16-bit formats, with an error far below their resolution).

/// 1.0 in Q62.
pub const Q62_ONE: i128 = 1 << 62;
/// round(ln 2 * 2^62).
pub const LN2_Q62: i128 = 3_196_577_161_300_663_915;
/// 1.0 in Q30.
pub const Q30_ONE: i64 = 1 << 30;
/// round(ln 2 * 2^30).
pub const LN2_Q30: i64 = 744_261_118;

/// round(2^62 / k!) for k = 0..=16, by integer division only.
const INV_FACT_Q62: [i128; 17] = inv_factorials_q62();

const fn inv_factorials_q62() -> [i128; 17] {
    let mut out = [0i128; 17];
    let mut fact: i128 = 1;
    let mut k = 0;
    while k < 17 {
        if k > 0 {
            fact *= k as i128;
        }
        out[k] = (Q62_ONE + fact / 2) / fact;
        k += 1;
    }
    out
}

/// round(2^30 / k!) for k = 0..=10.
const INV_FACT_Q30: [i64; 11] = inv_factorials_q30();

const fn inv_factorials_q30() -> [i64; 11] {
    let mut out = [0i64; 11];
    let mut fact: i64 = 1;
    let mut k = 0;
    while k < 11 {
        if k > 0 {
            fact *= k as i64;
        }
        out[k] = (Q30_ONE + fact / 2) / fact;
        k += 1;
    }
    out
}

/// Rounding right shift of a signed value (ties away from zero, so it is sign-symmetric).
#[inline]
pub fn round_shr_i128(v: i128, s: u32) -> i128 {
    if s == 0 {
        return v;
    }
    if s >= 127 {
        return 0;
    }
    let half = 1i128 << (s - 1);
    if v >= 0 {
        (v + half) >> s
    } else {
        -((-v + half) >> s)
    }
}

#[inline]
fn round_shr_i64(v: i64, s: u32) -> i64 {
    if s == 0 {
        return v;
    }
    if s >= 63 {
        return 0;
    }
    let half = 1i64 << (s - 1);
    if v >= 0 {
        (v + half) >> s
    } else {
        -((-v + half) >> s)
    }
}

/// exp(y) for y in Q62. Returns `None` when the result does not fit in Q62 with a margin
/// (y > 60 ln 2). Error: below 2^-48 relative, plus the final rounding.
#[inline]
pub fn exp_q62(y: i128) -> Option<i128> {
    let (k, r) = reduce_ln2(y); // r in [0, ln 2)
                                // Horner over 1/n!, n = 16 down to 0: truncation error r^17/17! < 2^-62.
    let mut p = INV_FACT_Q62[16];
    let mut n = 16;
    while n > 0 {
        n -= 1;
        p = INV_FACT_Q62[n] + ((r * p) >> 62);
    }
    if k >= 0 {
        if k > 60 {
            return None;
        }
        Some(p << k)
    } else {
        Some(round_shr_i128(p, (-k).min(127) as u32))
    }
}

/// round(2^62 / ln 2), for the range reduction by multiplication.
const INV_LN2_Q62: i128 = 6_653_256_548_922_161_246;

/// k = floor(y / ln 2) and r = y - k ln 2 in [0, ln 2), for y in Q62: `div_euclid`'s k and
/// remainder, which are the only pair with r in that range. For |y| < 2^64 (every argument
/// the formats' exp passes) k comes from a multiplication by 1/ln 2, off by at most one
/// and corrected: the division by the constant was a call to `__divti3`, 5% of the
/// instructions of a step in I32F32 once the pair loop stopped inlining exp.
fn reduce_ln2(y: i128) -> (i128, i128) {
    if y.unsigned_abs() >= 1 << 64 {
        let k = y.div_euclid(LN2_Q62);
        return (k, y - k * LN2_Q62);
    }
    // |y| INV_LN2_Q62 < 2^64 2^62.6 fits. INV_LN2_Q62 LN2_Q62 exceeds 2^124 by 3.6e-20 of
    // it, which moves y INV_LN2_Q62 / 2^124 above y / LN2_Q62 by less than 3.6e-20 (k + 1)
    // for y >= 0, while a y below a multiple of LN2_Q62 is at least 1 / LN2_Q62 (3.1e-19)
    // below it: with k < 6 the floor never overshoots. For y < 0 it may fall one short.
    let mut k = (y * INV_LN2_Q62) >> 124;
    let mut r = y - k * LN2_Q62;
    if r >= LN2_Q62 {
        k += 1;
        r -= LN2_Q62;
    }
    debug_assert!((0..LN2_Q62).contains(&r));
    (k, r)
}

/// exp(-x) for x >= 0 in Q30, result in Q30: the fast path of the formats with at most 16
/// fractional bits. x = m ln 2 + (ln 2 - r) with r in (0, ln 2], so exp(-x) = 2^-(m+1) e^r;
/// e^r by its degree-9 Taylor polynomial (truncation below 2^-26) in Estrin's scheme (a short
/// dependency chain), each product rounded down in Q30. Error below 2^-25 absolute: far
/// below a 16-bit format's resolution of 2^-16.
pub fn exp_neg_q30(x: i64) -> i64 {
    if x <= 0 {
        return Q30_ONE;
    }
    // m = floor(x / ln 2) by a multiplication, corrected by at most one.
    let mut m = ((x as i128 * INV_LN2_Q62) >> 92) as i64;
    let mut r = (m + 1) * LN2_Q30 - x;
    if r <= 0 {
        m += 1;
        r += LN2_Q30;
    } else if r > LN2_Q30 {
        m -= 1;
        r -= LN2_Q30;
    }
    let c = &INV_FACT_Q30;
    let q = |a: i64, b: i64| (a * b) >> 30;
    let r2 = q(r, r);
    let r4 = q(r2, r2);
    let lo = (c[0] + q(c[1], r)) + q(r2, c[2] + q(c[3], r));
    let hi = (c[4] + q(c[5], r)) + q(r2, c[6] + q(c[7], r)) + q(r4, c[8] + q(c[9], r));
    let p = lo + q(r4, hi);
    round_shr_i64(p, (m + 1).min(63) as u32)
}

/// Natural log of x > 0 given in Q62 (as a non-negative i128), result in Q62.
/// ln x = e ln 2 + 2 atanh((m-1)/(m+1)) with m in [1, 2). Returns None for x <= 0.
pub fn ln_q62(x: i128) -> Option<i128> {
    if x <= 0 {
        return None;
    }
    let bits = 128 - x.leading_zeros() as i32; // position of the top bit + 1
    let e = bits - 63;
    let m = if e >= 0 { x >> e } else { x << (-e) };
    let z = ((m - Q62_ONE) << 62) / (m + Q62_ONE); // in [0, 1/3)
    let z2 = (z * z) >> 62;
    let mut term = z;
    let mut sum: i128 = 0;
    let mut k: i128 = 0;
    while term != 0 {
        sum += term / (2 * k + 1);
        term = (term * z2) >> 62;
        k += 1;
    }
    Some(e as i128 * LN2_Q62 + 2 * sum)
}

/// round(π/2 * 2^62).
pub const HALF_PI_Q62: i128 = 7_244_019_458_077_122_842;

/// (sin x, cos x) for x in Q62 (any sign), in Q62. Reduction by π/2 to r in [0, π/2), then
/// Taylor series to degree 21 in Horner form (truncation below 2^-62). For rotations of
/// moving fuel regions: a handful of calls per step.
pub fn sin_cos_q62(x: i128) -> (i128, i128) {
    let k = x.div_euclid(HALF_PI_Q62);
    let r = x - k * HALF_PI_Q62;
    let r2 = (r * r) >> 62;
    // sin r = r (1 - r²/(2·3) (1 - r²/(4·5) (1 - ...)))
    let mut s = Q62_ONE;
    let mut n: i128 = 21;
    while n > 1 {
        s = Q62_ONE - ((r2 * s) >> 62) / (n * (n - 1));
        n -= 2;
    }
    let sin = (r * s) >> 62;
    let mut c = Q62_ONE;
    let mut n: i128 = 22;
    while n > 0 {
        c = Q62_ONE - ((r2 * c) >> 62) / (n * (n - 1));
        n -= 2;
    }
    match k.rem_euclid(4) {
        0 => (sin, c),
        1 => (c, -sin),
        2 => (-sin, -c),
        _ => (-c, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q62(v: f64) -> i128 {
        (v * (Q62_ONE as f64)) as i128
    }

    /// The reduction by multiplication gives `div_euclid`'s quotient and remainder: around
    /// every multiple of ln 2 in the fast range and past it (where a floor would be off), at
    /// both ends of the fast range and past them, and at random.
    #[test]
    fn reduce_ln2_is_div_euclid() {
        let want = |y: i128| (y.div_euclid(LN2_Q62), y.rem_euclid(LN2_Q62));
        let mut ys: Vec<i128> = Vec::new();
        for k in -70i128..70 {
            for d in [-2i128, -1, 0, 1, 2] {
                ys.push(k * LN2_Q62 + d);
            }
        }
        let edge = 1i128 << 64;
        for y in [
            0,
            1,
            -1,
            edge - 1,
            1 - edge,
            edge,
            -edge,
            edge + 1,
            -edge - 1,
            i128::MAX / 4,
        ] {
            ys.push(y);
        }
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let v = (s as i64 as i128) << ((s >> 58) as u32 % 3);
            ys.push(v);
        }
        for y in ys {
            assert_eq!(reduce_ln2(y), want(y), "y = {y}");
        }
    }

    #[test]
    fn exp_q62_matches_f64() {
        let mut y = -40.0;
        while y < 40.0 {
            let got = exp_q62(q62(y)).unwrap() as f64 / Q62_ONE as f64;
            let want = y.exp();
            // Relative 1e-12, or the Q62 resolution for tiny results.
            let tol = 1e-12 * want + 2.0f64.powi(-61);
            assert!((got - want).abs() < tol, "y={y} got={got} want={want}");
            y += 0.0137;
        }
    }

    #[test]
    fn exp_neg_q30_matches_f64() {
        for i in 0..200_000i64 {
            let x = i * 1789; // covers [0, ~330) in Q30 steps
            let got = exp_neg_q30(x) as f64 / Q30_ONE as f64;
            let want = (-(x as f64) / Q30_ONE as f64).exp();
            assert!(
                (got - want).abs() < 2.0f64.powi(-25),
                "x={x} got={got} want={want}"
            );
        }
    }

    #[test]
    fn sin_cos_q62_matches_f64() {
        let mut x = -20.0;
        while x < 20.0 {
            let (sn, cs) = sin_cos_q62(q62(x));
            let (sn, cs) = (sn as f64 / Q62_ONE as f64, cs as f64 / Q62_ONE as f64);
            assert!(
                (sn - x.sin()).abs() < 1e-12 && (cs - x.cos()).abs() < 1e-12,
                "x={x}"
            );
            x += 0.0173;
        }
        assert_eq!(sin_cos_q62(0), (0, Q62_ONE));
    }

    #[test]
    fn ln_q62_matches_f64() {
        let mut x = 1e-6;
        while x < 1e6 {
            let got = ln_q62(q62(x)).unwrap() as f64 / Q62_ONE as f64;
            assert!((got - x.ln()).abs() < 1e-12, "x={x}");
            x *= 1.37;
        }
        assert_eq!(ln_q62(0), None);
        assert_eq!(ln_q62(Q62_ONE), Some(0));
    }
}
