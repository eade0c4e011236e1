//! Which kernels compute the vortex field and the neighbour sums.
//!
//! The hottest pair loops (the Rankine sum, the neighbour sums) have AVX-512 versions for the
//! formats stored in 32 bits. They compute the scalar rules bit for bit (tested against them,
//! and every golden hash is the same either way), so the choice changes only the time a run
//! takes. The choice is part of an engine's configuration ([`Kernels`], `Engine::kernels`):
//! each engine can run either, so tests compare them side by side without any global switch.
//! Its default is the best this CPU has, unless `KAEN_VECTOR=0` (or `scalar`) says scalar.
//!
//! A `Kernels` value that says AVX-512 can only be made where the CPU has it: the kernels'
//! `unsafe` calls rely on that.

/// The kernel set of a run. Only [`Kernels::scalar`], [`Kernels::best`] and
/// [`Kernels::default_for_run`] make one, so "AVX-512" always means the CPU has it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernels {
    avx512: bool,
}

impl Kernels {
    /// The scalar code only.
    pub const fn scalar() -> Kernels {
        Kernels { avx512: false }
    }

    /// The fastest kernels this CPU runs.
    pub fn best() -> Kernels {
        Kernels {
            avx512: cpu_has_avx512(),
        }
    }

    /// The default of an engine: [`Kernels::best`], or scalar where `KAEN_VECTOR` is `0` or
    /// `scalar`.
    pub fn default_for_run() -> Kernels {
        match std::env::var("KAEN_VECTOR").as_deref() {
            Ok("0") | Ok("scalar") => Kernels::scalar(),
            _ => Kernels::best(),
        }
    }

    /// Whether the AVX-512 kernels run (and so the CPU has them).
    #[inline]
    pub fn avx512(self) -> bool {
        self.avx512
    }

    /// The name `--explain` and summary.json give.
    pub fn name(self) -> &'static str {
        if self.avx512 {
            "avx512"
        } else {
            "scalar"
        }
    }
}

/// Whether this CPU has the AVX-512 subsets the kernels are built for (F, CD, DQ, VL).
pub fn cpu_has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512cd")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
