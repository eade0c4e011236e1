//! [`Real`] for the fixed-point formats, on their raw bits.
//!
//! The `fixed` crate supplies the types, their bit layout and formatting; the arithmetic is
//! written here on the raw integers so that its rounding and overflow rules are ours (see the
//! module docs of [`crate::num`]): a wider integer holds every intermediate product.

use super::qmath::{exp_neg_q30, exp_q62, ln_q62, round_shr_i128, sin_cos_q62};
use super::{sat, Decimal, Real};
use crate::hash::StateSink;

pub type I16F16 = fixed::types::I16F16;
pub type I32F32 = fixed::types::I32F32;
pub type I24F8 = fixed::types::I24F8;
pub type I48F16 = fixed::types::I48F16;

/// Rounding right shift in the wide type, ties away from zero.
macro_rules! round_shr {
    ($v:expr, $s:expr, $W:ty) => {{
        let v: $W = $v;
        let s: u32 = $s;
        if s == 0 {
            v
        } else {
            // Ties away from zero without a branch: for v < 0, -((-v + half) >> s) equals
            // (v + half - 1) >> s (arithmetic shift), since 2^s - half = half.
            let half: $W = 1 << (s - 1);
            (v + half - ((v < 0) as $W)) >> s
        }
    }};
}

macro_rules! impl_fixed {
    ($T:ty, $name:literal, $R:ty, $W:ty, $U:ty, $F:expr, fast_exp = $fast:expr, narrow = $narrow:expr, lanes = $lanes:expr) => {
        impl Real for $T {
            const NAME: &'static str = $name;
            const ZERO: Self = <$T>::from_bits(0);
            const ONE: Self = <$T>::from_bits(1 << $F);
            const MAX: Self = <$T>::MAX;
            const EPS: Self = <$T>::from_bits(1);
            const FRAC_BITS: u32 = $F;
            type Acc = $W;
            const ACC_ZERO: $W = 0;

            fn from_decimal(d: Decimal) -> Option<Self> {
                let raw = d.to_scaled($F)?;
                <$R>::try_from(raw).ok().map(<$T>::from_bits)
            }

            fn from_rational(q: &crate::num::exact::Q) -> Option<Self> {
                let raw = crate::num::exact::round_scaled(q, $F)?;
                <$R>::try_from(raw).ok().map(<$T>::from_bits)
            }

            fn floor_affine(self, a: i128, b: i128, c: i128) -> i64 {
                // floor((a 2^F + b raw) / (c 2^F)) in i128 where it fits; exactly otherwise.
                let raw = self.to_bits() as i128;
                let fast = a
                    .checked_mul(1i128 << $F)
                    .zip(b.checked_mul(raw))
                    .and_then(|(x, y)| x.checked_add(y))
                    .zip(c.checked_mul(1i128 << $F));
                match fast {
                    Some((n, d)) => {
                        let f = n.div_euclid(d);
                        f.clamp(i64::MIN as i128, i64::MAX as i128) as i64
                    }
                    None => crate::num::exact::floor_affine(&self.to_rational(), a, b, c),
                }
            }

            fn to_rational(self) -> crate::num::exact::Q {
                crate::num::exact::Q::new(
                    num_bigint::BigInt::from(self.to_bits()),
                    num_bigint::BigInt::from(1u8) << $F,
                )
            }

            fn ratio(num: i64, den: i64) -> Self {
                let n = (num as i128) << $F;
                let d = den as i128;
                let q = if (n < 0) != (d < 0) {
                    -((n.abs() + d.abs() / 2) / d.abs())
                } else {
                    (n.abs() + d.abs() / 2) / d.abs()
                };
                sat_from_i128(q)
            }

            #[inline]
            fn unit_from_bits(bits: u64) -> Self {
                <$T>::from_bits((bits >> (64 - $F)) as $R)
            }

            #[inline]
            fn add(self, o: Self) -> Self {
                match self.to_bits().checked_add(o.to_bits()) {
                    Some(v) => <$T>::from_bits(v),
                    None => {
                        sat::hit();
                        if o.to_bits() > 0 {
                            <$T>::MAX
                        } else {
                            neg_max()
                        }
                    }
                }
            }

            #[inline]
            fn sub(self, o: Self) -> Self {
                match self.to_bits().checked_sub(o.to_bits()) {
                    Some(v) => <$T>::from_bits(v),
                    None => {
                        sat::hit();
                        if o.to_bits() < 0 {
                            <$T>::MAX
                        } else {
                            neg_max()
                        }
                    }
                }
            }

            #[inline]
            fn mul(self, o: Self) -> Self {
                let p = (self.to_bits() as $W) * (o.to_bits() as $W);
                sat_from_wide(round_shr!(p, $F, $W))
            }

            #[inline]
            fn div(self, o: Self) -> Self {
                let (a, b) = (self.to_bits(), o.to_bits());
                if b == 0 {
                    if a == 0 {
                        return Self::ZERO;
                    }
                    sat::hit();
                    return if a > 0 { <$T>::MAX } else { neg_max() };
                }
                let n = (a as $W).abs() << $F;
                let d = (b as $W).abs();
                let q = (n + d / 2) / d;
                sat_from_wide(if (a < 0) != (b < 0) { -q } else { q })
            }

            #[inline]
            fn neg(self) -> Self {
                match self.to_bits().checked_neg() {
                    Some(v) => <$T>::from_bits(v),
                    None => {
                        sat::hit();
                        <$T>::MAX
                    }
                }
            }

            fn mul_ratio(self, num: i64, den: i64) -> Self {
                let n = (self.to_bits() as i128) * (num as i128);
                let d = den as i128;
                let q = (n.abs() + d / 2) / d;
                sat_from_i128(if n < 0 { -q } else { q })
            }

            #[inline]
            fn gap_exceeds(self, other: Self, w: Self) -> bool {
                (other.to_bits() as $W) - (self.to_bits() as $W) > w.to_bits() as $W
            }

            #[inline]
            fn floor_i64(self) -> i64 {
                (self.to_bits() >> $F) as i64
            }

            #[inline]
            fn sqrt(self) -> Self {
                let r = self.to_bits();
                if r <= 0 {
                    return Self::ZERO;
                }
                let n = (r as $U) << $F;
                let s = n.isqrt();
                let s = if n - s * s > s { s + 1 } else { s };
                <$T>::from_bits(s as $R)
            }

            #[inline]
            fn exp_neg(self) -> Self {
                let r = self.to_bits();
                if r <= 0 {
                    return Self::ONE;
                }
                if (r >> $F) >= 64 {
                    return Self::ZERO; // exp(-64) < 2^-92: zero in every format
                }
                if $fast {
                    // Q30 path: the formats with at most 16 fractional bits.
                    let x = (r as i64) << (30 - $F);
                    let e = exp_neg_q30(x);
                    <$T>::from_bits(round_shr!(e, 30 - $F, i64) as $R)
                } else {
                    let x = (r as i128) << (62 - $F);
                    let e = exp_q62(-x).unwrap_or(0);
                    <$T>::from_bits(round_shr_i128(e, 62 - $F) as $R)
                }
            }

            fn exp(self) -> Self {
                let y = (self.to_bits() as i128) << (62 - $F);
                match exp_q62(y) {
                    Some(e) => sat_from_i128(round_shr_i128(e, 62 - $F)),
                    None => {
                        sat::hit();
                        <$T>::MAX
                    }
                }
            }

            fn sin_cos(self) -> (Self, Self) {
                let (sn, cs) = sin_cos_q62((self.to_bits() as i128) << (62 - $F));
                (
                    sat_from_i128(round_shr_i128(sn, 62 - $F)),
                    sat_from_i128(round_shr_i128(cs, 62 - $F)),
                )
            }

            fn ln(self) -> Self {
                let r = self.to_bits();
                match ln_q62((r as i128) << (62 - $F)) {
                    Some(l) => sat_from_i128(round_shr_i128(l, 62 - $F)),
                    None => {
                        sat::hit();
                        neg_max()
                    }
                }
            }

            #[inline]
            fn norm2_mul(dx: Self, dy: Self, k: Self) -> Self {
                if $narrow && k.to_bits() >= 0 {
                    // 32-bit raw values: the same roundings in u64 while the product fits
                    // (every in-range pair of the kernels); the i128 code below otherwise.
                    let (a, b) = (dx.to_bits() as i64, dy.to_bits() as i64);
                    let n2 = (a * a) as u64 + (b * b) as u64;
                    let k = k.to_bits() as u64;
                    let half = 1u64 << ($F - 1);
                    let lo = ((n2 & ((1u64 << $F) - 1)) * k + half) >> $F;
                    if let Some(p) = (n2 >> $F).checked_mul(k).and_then(|h| h.checked_add(lo)) {
                        if let Some(p) = p.checked_add(half) {
                            return sat_from_wide((p >> $F).min(i64::MAX as u64) as $W);
                        }
                    }
                }
                let (a, b) = (dx.to_bits() as i128, dy.to_bits() as i128);
                let n2 = a * a + b * b; // 2F fractional bits, exact
                                        // n2 * k has 3F fractional bits; n2 < 2^127 only while n2 < 2^(127-bits(k)),
                                        // so split n2 to keep the product in range.
                let k = k.to_bits() as i128;
                let hi = n2 >> $F;
                let lo = n2 & ((1i128 << $F) - 1);
                let p = hi
                    .checked_mul(k)
                    .and_then(|h| h.checked_add(round_shr_i128(lo * k, $F)));
                match p {
                    Some(p) => sat_from_i128(round_shr_i128(p, $F)),
                    None => {
                        sat::hit();
                        if k < 0 {
                            neg_max()
                        } else {
                            <$T>::MAX
                        }
                    }
                }
            }

            #[inline]
            fn div_norm2(g: Self, dx: Self, dy: Self) -> Self {
                if !$narrow {
                    return g.div(dx.mul(dx).add(dy.mul(dy)));
                }
                // 32-bit raw values: dx² + dy² is exact in u64 with 2F fractional bits; the
                // quotient is the tail's integer reciprocal rule (`num::recip`), the one
                // the vector kernel follows lane by lane.
                let (a, b) = (dx.to_bits() as i64, dy.to_bits() as i64);
                let n2 = (a * a) as u64 + (b * b) as u64;
                if n2 == 0 {
                    return g.div(Self::ZERO);
                }
                let gm = (g.to_bits() as i64).unsigned_abs();
                let q = crate::num::recip::tail_quotient(gm, $F, n2) as i128;
                sat_from_i128(if g.to_bits() < 0 { -q } else { q })
            }

            #[inline]
            fn table_index(self, bits: u32) -> usize {
                let r = self.to_bits().max(0) as u64;
                if bits <= $F {
                    (r >> ($F - bits)) as usize
                } else {
                    (r << (bits - $F)) as usize
                }
            }

            #[inline]
            fn acc_add(acc: $W, v: Self) -> $W {
                acc.wrapping_add(v.to_bits() as $W)
            }

            #[inline]
            fn acc_merge(a: $W, b: $W) -> $W {
                a.wrapping_add(b)
            }

            #[inline]
            fn acc_finish(acc: $W) -> Self {
                sat_from_wide(acc)
            }

            fn acc_to_f64(acc: $W) -> f64 {
                acc as f64 / (1u64 << $F) as f64
            }

            const LANES: Option<crate::num::Lanes<Self>> = $lanes;

            #[inline]
            fn hash_bytes<S: StateSink>(self, out: &mut S) {
                out.write_bytes(&self.to_bits().to_le_bytes());
            }

            const HASH_BYTES: usize = std::mem::size_of::<$R>();

            fn from_hash_bytes(b: &[u8]) -> Self {
                let mut raw = [0u8; std::mem::size_of::<$R>()];
                raw.copy_from_slice(b);
                <$T>::from_bits(<$R>::from_le_bytes(raw))
            }

            fn to_f64(self) -> f64 {
                self.to_bits() as f64 / (1u64 << $F) as f64
            }
        }
    };
}

/// Saturating narrowing from a wide intermediate, counted. Saturation is symmetric: to MAX
/// or to -MAX (never MIN, whose negation does not exist), so `neg` never overflows on a
/// saturated value and saturated results keep the sign symmetry of `mul` and `div`.
macro_rules! narrow_fns {
    ($T:ty, $R:ty, $W:ty) => {
        #[inline]
        fn neg_max() -> $T {
            <$T>::from_bits(-<$R>::MAX)
        }
        #[inline]
        fn sat_from_wide(v: $W) -> $T {
            match <$R>::try_from(v) {
                Ok(r) => <$T>::from_bits(r),
                Err(_) => {
                    sat::hit();
                    if v > 0 {
                        <$T>::MAX
                    } else {
                        neg_max()
                    }
                }
            }
        }
        #[allow(dead_code)]
        #[inline]
        fn sat_from_i128(v: i128) -> $T {
            match <$R>::try_from(v) {
                Ok(r) => <$T>::from_bits(r),
                Err(_) => {
                    sat::hit();
                    if v > 0 {
                        <$T>::MAX
                    } else {
                        neg_max()
                    }
                }
            }
        }
    };
}

mod i16f16 {
    use super::*;
    narrow_fns!(I16F16, i32, i64);
    impl_fixed!(
        I16F16,
        "I16F16",
        i32,
        i64,
        u64,
        16,
        fast_exp = true,
        narrow = true,
        lanes = Some(crate::num::Lanes::OF)
    );
}
mod i32f32 {
    use super::*;
    narrow_fns!(I32F32, i64, i128);
    impl_fixed!(
        I32F32,
        "I32F32",
        i64,
        i128,
        u128,
        32,
        fast_exp = false,
        narrow = false,
        lanes = None
    );
}
mod i24f8 {
    use super::*;
    narrow_fns!(I24F8, i32, i64);
    impl_fixed!(
        I24F8,
        "I24F8",
        i32,
        i64,
        u64,
        8,
        fast_exp = true,
        narrow = true,
        lanes = Some(crate::num::Lanes::OF)
    );
}
mod i48f16 {
    use super::*;
    narrow_fns!(I48F16, i64, i128);
    impl_fixed!(
        I48F16,
        "I48F16",
        i64,
        i128,
        u128,
        16,
        fast_exp = true,
        narrow = false,
        lanes = None
    );
}
