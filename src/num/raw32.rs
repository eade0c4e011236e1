//! The formats stored in 32 bits (I16F16, I24F8), whose raw bits the vector kernels read
//! and write. Only they implement [`Raw32`], and only they have [`Real::LANES`], so reading
//! another format as lanes does not compile; the casts are `bytemuck`'s (the `fixed` types
//! are `Pod` over their raw integer).

use super::Real;

/// A format stored in 32 bits, with 64-bit accumulators.
pub trait Raw32: Real<Acc = i64> + bytemuck::Pod {
    /// The value's raw bits.
    fn to_raw32(self) -> i32;
    /// A wide sum of raw bits from a vector kernel, saturated once, as `acc_finish` does.
    fn from_raw_sum(acc: i64) -> Self {
        Self::acc_finish(acc)
    }
}

/// The lane access of a [`Raw32`] format, as plain functions that generic code reaches
/// through [`Real::LANES`].
pub struct Lanes<N: Real> {
    /// A slice's raw bits.
    pub raw: fn(&[N]) -> &[i32],
    /// A mutable slice's raw bits.
    pub raw_mut: fn(&mut [N]) -> &mut [i32],
    pub to_raw: fn(N) -> i32,
    pub from_raw_sum: fn(i64) -> N,
    /// Accumulators as the raw i64 sums the kernels add into.
    pub acc_raw_mut: fn(&mut [N::Acc]) -> &mut [i64],
    /// A raw i64 sum as an accumulator.
    pub acc_from_raw: fn(i64) -> N::Acc,
}

impl<N: Raw32> Lanes<N> {
    pub const OF: Lanes<N> = Lanes {
        raw: |s| bytemuck::cast_slice(s),
        raw_mut: |s| bytemuck::cast_slice_mut(s),
        to_raw: N::to_raw32,
        from_raw_sum: N::from_raw_sum,
        acc_raw_mut: |s| s,
        acc_from_raw: |v| v,
    };
}

impl Raw32 for super::I16F16 {
    fn to_raw32(self) -> i32 {
        self.to_bits()
    }
}

impl Raw32 for super::I24F8 {
    fn to_raw32(self) -> i32 {
        self.to_bits()
    }
}

impl<N: Real> Lanes<N> {
    /// One value's raw bits.
    pub fn one(&self, v: &N) -> i32 {
        (self.raw)(std::slice::from_ref(v))[0]
    }
}
