//! Tables of the neighbour kernels over s = d²/range² in [0, 1).
//!
//! In a format with F <= 16 fractional bits, s takes only 2^F values below 1, so a table of
//! 2^F entries filled by the same integer code *is* the kernel, bit for bit (tested over every
//! entry): a load replaces the exp of the bell and, for the force, a square root and a
//! division per pair. That is the default for those formats; the wider ones (I32F32, f64)
//! compute the kernels per pair. A coarser table (`bits` < F) is an approximation, off by
//! default, for the accuracy study: each cell holds the kernel at the cell's centre.

use crate::num::Real;
use crate::particle::interaction_avx512::force_bound;
use crate::particle::kernels::bell;
use std::sync::{Arc, OnceLock};

/// The most bits a table may have (2^16 entries per kernel).
pub const MAX_BITS: u32 = 16;

#[derive(Clone)]
pub struct KernelTables<N: Real> {
    bits: u32,
    /// g(s) of eqs. (9) and (12) (the bell), indexed by `s.table_index(bits)`; empty: direct.
    bell: Arc<[N]>,
    /// f_0(d)/d with d = D1 sqrt(s), the factor of the offset in eq. (11); empty: direct.
    force: Arc<[N]>,
    /// The largest |entry| of each table (zeros without one): the vector kernel's bound on
    /// its terms.
    peaks: (N, N),
    /// No entry is negative (the kernel's rounding then reads the sign off the other
    /// factor).
    nonnegative: bool,
    /// The vector kernel's bound on its force terms and the 1/D1² (raw) it holds for: made
    /// with the tables for D1's (`vector_bound` computes it for another on demand).
    vector_bound: Arc<OnceLock<(i64, i64)>>,
    d1: N,
}

impl<N: Real> std::fmt::Debug for KernelTables<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "KernelTables {{ bits: {}, entries: {} }}",
            self.bits,
            self.bell.len()
        )
    }
}

/// f_0(d)/d at s = d²/D1²; a pair too close to resolve (d rounds to 0) gets no force.
#[inline]
pub fn force_over_d<N: Real>(s: N, d1: N) -> N {
    let d = d1.mul(s.sqrt());
    if d.is_zero() {
        N::ZERO
    } else {
        bell(s).div(d)
    }
}

impl<N: Real> KernelTables<N> {
    /// The default: exact tables where the format allows them, else per-pair kernels.
    /// `inv_d1_2` is the run's 1/D1² (the key of the vector kernel's force bound).
    pub fn exact(d1: N, inv_d1_2: N) -> Self {
        if N::FRAC_BITS <= MAX_BITS {
            Self::with_bits(d1, inv_d1_2, N::FRAC_BITS)
        } else {
            Self::direct(d1)
        }
    }

    /// Per-pair kernels, no table.
    pub fn direct(d1: N) -> Self {
        KernelTables {
            bits: 0,
            bell: Arc::from(Vec::new()),
            force: Arc::from(Vec::new()),
            peaks: (N::ZERO, N::ZERO),
            nonnegative: true,
            vector_bound: Arc::default(),
            d1,
        }
    }

    /// A table of 2^bits cells (bits clamped to [1, MAX_BITS] and to the format's own
    /// resolution, at which it is exact).
    pub fn with_bits(d1: N, inv_d1_2: N, bits: u32) -> Self {
        let bits = bits.clamp(1, MAX_BITS).min(N::FRAC_BITS);
        let exact = bits == N::FRAC_BITS;
        let n = 1usize << bits;
        let at = |i: usize| {
            if exact {
                N::ratio(i as i64, 1i64 << bits)
            } else {
                N::ratio(2 * i as i64 + 1, 1i64 << (bits + 1))
            }
        };
        // One more cell, zero, for every s >= 1: the pair loop then needs no range branch.
        let bell_t: Vec<N> = (0..n).map(|i| bell(at(i))).chain([N::ZERO]).collect();
        let force_t: Vec<N> = (0..n)
            .map(|i| force_over_d(at(i), d1))
            .chain([N::ZERO])
            .collect();
        let peak = |t: &[N]| t.iter().fold(N::ZERO, |m, v| m.max(v.abs()));
        // The vector kernel's bound for the run's 1/D1², made here (about a millisecond for
        // 2^16 cells) rather than in the first step.
        let vector_bound = Arc::new(OnceLock::new());
        let k1 = inv_d1_2;
        if let Some(l) = N::LANES {
            let (k1, shift) = (l.one(&k1) as i64, N::FRAC_BITS - bits);
            let _ = vector_bound.set((k1, force_bound(N::FRAC_BITS, shift, k1, (l.raw)(&force_t))));
        }
        KernelTables {
            bits,
            peaks: (peak(&bell_t), peak(&force_t)),
            nonnegative: bell_t.iter().chain(&force_t).all(|v| *v >= N::ZERO),
            vector_bound,
            bell: Arc::from(bell_t),
            force: Arc::from(force_t),
            d1,
        }
    }

    /// Whether the table gives the kernels' own values (or there is no table).
    pub fn is_exact(&self) -> bool {
        self.bell.is_empty() || self.bits == N::FRAC_BITS
    }

    /// The table's bits and its bell and force columns (each with the zero cell last), or
    /// `None` for per-pair kernels: what the vector neighbour kernel reads.
    pub fn columns(&self) -> Option<(u32, &[N], &[N])> {
        (!self.bell.is_empty()).then_some((self.bits, &self.bell[..], &self.force[..]))
    }

    /// The largest |g| and |f_0(d)/d| in the tables (zeros without tables).
    pub fn peaks(&self) -> (N, N) {
        self.peaks
    }

    /// Whether no entry of either table is negative.
    pub fn nonnegative(&self) -> bool {
        self.nonnegative
    }

    /// `compute(key)`, kept from the first call for that key (the vector kernel's bound on
    /// its force terms, keyed by the 1/D1² it holds for).
    pub fn vector_bound(&self, key: i64, compute: impl Fn(i64) -> i64) -> i64 {
        match self.vector_bound.get_or_init(|| (key, compute(key))) {
            &(k, b) if k == key => b,
            _ => compute(key),
        }
    }

    /// Cells per kernel over [0, 1) (0: direct).
    pub fn entries(&self) -> usize {
        self.bell.len().saturating_sub(1)
    }

    /// The cell of s >= 0: the zero cell for every s >= 1.
    #[inline(always)]
    fn cell(&self, s: N) -> usize {
        // floor(s 2^bits) >= 2^bits exactly when s >= 1: no branch.
        s.table_index(self.bits).min(self.bell.len() - 1)
    }

    /// g(s) for s >= 0 (0 for s >= 1).
    #[inline(always)]
    pub fn bell(&self, s: N) -> N {
        if self.bell.is_empty() {
            bell(s)
        } else {
            self.bell[self.cell(s)]
        }
    }

    /// f_0(d)/d for s = d²/D1² >= 0 (0 for s >= 1, and for a pair too close to resolve).
    #[inline(always)]
    pub fn force(&self, s: N) -> N {
        if self.force.is_empty() {
            if s >= N::ONE {
                N::ZERO
            } else {
                force_over_d(s, self.d1)
            }
        } else {
            self.force[self.cell(s)]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::{I16F16, I24F8, I32F32, I48F16};
    use crate::particle::kernels::inv_square;

    /// Every entry of the default table equals the per-pair kernel at that s.
    fn exact_everywhere<N: Real>(d1: N) {
        let t = KernelTables::exact(d1, inv_square(d1));
        assert!(t.is_exact());
        assert_eq!(t.entries(), 1 << N::FRAC_BITS);
        let direct = KernelTables::direct(d1);
        for i in 0..(1i64 << N::FRAC_BITS) {
            let s = N::ratio(i, 1 << N::FRAC_BITS);
            assert_eq!(t.bell(s), direct.bell(s), "{} bell at {i}", N::NAME);
            assert_eq!(t.force(s), direct.force(s), "{} force at {i}", N::NAME);
        }
        for s in [N::ONE, N::ONE.add(N::EPS), N::from_int(9)] {
            assert_eq!((t.bell(s), t.force(s)), (N::ZERO, N::ZERO));
            assert_eq!((direct.bell(s), direct.force(s)), (N::ZERO, N::ZERO));
        }
    }

    #[test]
    fn default_tables_are_the_kernels_bit_for_bit() {
        exact_everywhere(I16F16::ratio(8, 100));
        exact_everywhere(I16F16::ratio(267, 10000));
        exact_everywhere(I48F16::ratio(8, 100));
        exact_everywhere(I24F8::ratio(8, 10));
    }

    #[test]
    fn wide_formats_compute_per_pair() {
        let d = I32F32::ratio(8, 100);
        assert_eq!(KernelTables::exact(d, inv_square(d)).entries(), 0);
        assert_eq!(
            KernelTables::exact(0.08f64, inv_square(0.08f64)).entries(),
            0
        );
    }

    /// A coarse table's bell error shrinks as it gets finer (|g'(s)| = e^(-4s) (5 - 4s) <= 5,
    /// so a cell of width w, sampled at its centre, errs by at most 2.5 w).
    #[test]
    fn coarse_tables_converge() {
        let mut last = f64::INFINITY;
        for bits in [6, 8, 10, 12] {
            let t = KernelTables::with_bits(0.08f64, inv_square(0.08f64), bits);
            assert!(!t.is_exact());
            let worst = (0..4000)
                .map(|k| k as f64 / 4000.0)
                .map(|s| (t.bell(s) - bell(s)).abs())
                .fold(0.0, f64::max);
            let w = 1.0 / (1u64 << bits) as f64;
            assert!(worst <= 2.5 * w, "{bits} bits: {worst}");
            assert!(worst < last, "{bits} bits: {worst} !< {last}");
            last = worst;
        }
    }
}
