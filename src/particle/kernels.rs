//! The kernels of eqs. (9) and (12), written in terms of s = d²/D² so that no square root
//! is needed: since d²/(D/2)² = 4s, `g(d) = (1 - s) exp(-4 s)` for s < 1, else 0 (g(D) = 0
//! by the formula). eq. (12) has the same shape with D1 (docs/method.md §3.5's reading of the OCR).
//! s is computed by [`Real::norm2_mul`] from the offsets, so it keeps its precision at short
//! range even in 16-bit formats.

use crate::num::Real;

/// s = d²/range² for an offset (dx, dy), given 1/range².
#[inline]
pub fn scaled_dist2<N: Real>(dx: N, dy: N, inv_range2: N) -> N {
    N::norm2_mul(dx, dy, inv_range2)
}

/// 1/range², as (1/range)²: rounding range² first would lose most of its digits at short
/// range in a 16-bit format.
pub fn inv_square<N: Real>(range: N) -> N {
    if range.is_zero() {
        return N::ZERO;
    }
    let inv = N::ONE.div(range);
    inv.mul(inv)
}

/// The bell (1 - s) exp(-4 s) on s in [0, 1), 0 beyond.
#[inline]
pub fn bell<N: Real>(s: N) -> N {
    if s >= N::ONE {
        return N::ZERO;
    }
    N::ONE.sub(s).mul(s.mul_ratio(4, 1).exp_neg())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::{I16F16, I24F8, I32F32, I48F16};

    fn closed(d: f64, range: f64) -> f64 {
        if d > range {
            0.0
        } else {
            (1.0 - d * d / (range * range)) * (-(d * d) / (range / 2.0).powi(2)).exp()
        }
    }

    /// g against its closed form over the whole range [0, D] and beyond, for a range of D.
    fn check<N: Real>(tol: f64, ranges: &[(i64, i64)]) {
        for &(num, den) in ranges {
            let range = N::ratio(num, den);
            let inv = inv_square(range);
            let g = |d: N| bell(scaled_dist2(d, N::ZERO, inv));
            // g(0) = 1, g(D/2) = (3/4) e^-1, g(D) = 0: the three points docs/method.md §3.3 names (D/2 as
            // the format holds it; 1/D² rounds, so g(D) is zero within the bound).
            assert_eq!(g(N::ZERO), N::ONE);
            let half = range.mul_ratio(1, 2);
            let g_half = g(half).to_f64();
            assert!(
                (g_half - closed(half.to_f64(), range.to_f64())).abs() < tol,
                "{g_half}"
            );
            if num == 2 * den {
                assert!((g_half - 0.75 * (-1.0f64).exp()).abs() < tol, "{g_half}");
            }
            assert!(g(range).to_f64().abs() < tol);
            assert_eq!(g(range.add(range.mul_ratio(1, 100)).add(N::EPS)), N::ZERO);
            for k in 0..=400 {
                let d = range.mul_ratio(k, 300);
                // Diagonal offsets too: s must not depend on the direction beyond rounding.
                let dd = d.mul_ratio(5, 7).mul(N::ratio(99, 70));
                for got in [g(d), bell(scaled_dist2(dd, dd, inv))] {
                    let dist = if got == g(d) {
                        d.to_f64()
                    } else {
                        dd.to_f64() * 2f64.sqrt()
                    };
                    let want = closed(dist, range.to_f64());
                    assert!(
                        (got.to_f64() - want).abs() < tol,
                        "{} D={} d={dist} got={} want={want}",
                        N::NAME,
                        range.to_f64(),
                        got.to_f64()
                    );
                }
            }
        }
    }

    #[test]
    fn bell_error_bound_i16f16() {
        check::<I16F16>(8.0 / 65536.0, &[(3, 10), (1, 20), (2, 1)]);
    }

    #[test]
    fn bell_error_bound_i48f16() {
        check::<I48F16>(8.0 / 65536.0, &[(3, 10), (1, 20), (2, 1)]);
    }

    #[test]
    fn bell_error_bound_i24f8() {
        // 8 fractional bits cannot hold a short range: only D >= 0.3 is tested.
        check::<I24F8>(8.0 / 256.0, &[(3, 10), (2, 1)]);
    }

    #[test]
    fn bell_error_bound_i32f32() {
        check::<I32F32>(1e-8, &[(3, 10), (1, 20), (2, 1)]);
    }

    #[test]
    fn bell_error_bound_f64() {
        check::<f64>(1e-12, &[(3, 10), (1, 20), (2, 1)]);
    }
}
