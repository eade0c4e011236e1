//! [`Real`] for `f64`: the accuracy reference, never the reproducible path.
//!
//! It mirrors the fixed formats' overflow policy: results beyond ±2^31 (the `I32F32` range)
//! saturate and are counted, so runaway cases stay finite here too.

use super::{sat, Decimal, Real};
use crate::hash::StateSink;

const LIMIT: f64 = 2147483648.0; // 2^31

#[inline]
fn clamp(v: f64) -> f64 {
    if v.abs() <= LIMIT {
        v
    } else {
        sat::hit();
        if v.is_nan() {
            0.0
        } else if v > 0.0 {
            LIMIT
        } else {
            -LIMIT
        }
    }
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const MAX: Self = LIMIT;
    const EPS: Self = f64::EPSILON;
    const FRAC_BITS: u32 = 52;
    type Acc = f64;
    const ACC_ZERO: f64 = 0.0;

    fn from_decimal(d: Decimal) -> Option<Self> {
        let v = d.to_f64();
        (v.abs() <= LIMIT).then_some(v)
    }
    fn from_rational(q: &crate::num::exact::Q) -> Option<Self> {
        let v = crate::num::exact::round_f64(q);
        (v.abs() <= LIMIT).then_some(v)
    }
    fn to_rational(self) -> crate::num::exact::Q {
        crate::num::exact::Q::from_float(self).unwrap_or_default()
    }
    fn ratio(num: i64, den: i64) -> Self {
        clamp(num as f64 / den as f64)
    }
    fn unit_from_bits(bits: u64) -> Self {
        (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    #[inline]
    fn add(self, o: Self) -> Self {
        clamp(self + o)
    }
    #[inline]
    fn sub(self, o: Self) -> Self {
        clamp(self - o)
    }
    #[inline]
    fn mul(self, o: Self) -> Self {
        clamp(self * o)
    }
    #[inline]
    fn div(self, o: Self) -> Self {
        if o == 0.0 {
            if self == 0.0 {
                return 0.0;
            }
            sat::hit();
            return if self > 0.0 { LIMIT } else { -LIMIT };
        }
        clamp(self / o)
    }
    #[inline]
    fn neg(self) -> Self {
        -self
    }
    fn mul_ratio(self, num: i64, den: i64) -> Self {
        clamp(self * num as f64 / den as f64)
    }
    #[inline]
    fn gap_exceeds(self, other: Self, w: Self) -> bool {
        other - self > w
    }

    fn floor_i64(self) -> i64 {
        self.floor() as i64
    }
    fn sqrt(self) -> Self {
        if self <= 0.0 {
            0.0
        } else {
            f64::sqrt(self)
        }
    }
    fn exp_neg(self) -> Self {
        if self <= 0.0 {
            1.0
        } else {
            (-self).exp()
        }
    }
    fn exp(self) -> Self {
        clamp(f64::exp(self))
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn ln(self) -> Self {
        if self <= 0.0 {
            sat::hit();
            -LIMIT
        } else {
            f64::ln(self)
        }
    }
    #[inline]
    fn table_index(self, bits: u32) -> usize {
        (self.max(0.0) * (1u64 << bits) as f64) as usize
    }
    #[inline]
    fn acc_add(acc: f64, v: Self) -> f64 {
        acc + v
    }
    #[inline]
    fn acc_merge(a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline]
    fn acc_finish(acc: f64) -> Self {
        clamp(acc)
    }
    fn acc_to_f64(acc: f64) -> f64 {
        acc
    }
    fn hash_bytes<S: StateSink>(self, out: &mut S) {
        out.write_bytes(&self.to_bits().to_le_bytes());
    }
    const HASH_BYTES: usize = 8;
    fn from_hash_bytes(b: &[u8]) -> Self {
        let mut raw = [0u8; 8];
        raw.copy_from_slice(b);
        f64::from_bits(u64::from_le_bytes(raw))
    }
    fn to_f64(self) -> f64 {
        self
    }
}
