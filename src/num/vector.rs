//! Whether the vector kernels run.
//!
//! The hottest pair loops (the Rankine sum, the neighbour sums) have AVX-512 versions for the
//! formats stored in 32 bits. They compute the scalar rules bit for bit (tested against them,
//! and every golden hash is the same either way), so the switch changes only the time a run
//! takes. They run when the CPU has AVX-512 (F, CD, DQ, VL) and they have not been turned off
//! (`set_enabled(false)`, or `KAEN_VECTOR=0` in the environment, read once).

use std::sync::atomic::{AtomicU8, Ordering};

const UNKNOWN: u8 = 0;
const ON: u8 = 1;
const OFF: u8 = 2;

static STATE: AtomicU8 = AtomicU8::new(UNKNOWN);

fn detect() -> bool {
    if std::env::var("KAEN_VECTOR").is_ok_and(|v| v == "0") {
        return false;
    }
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

/// Whether the AVX-512 kernels are available and on.
#[inline]
pub fn avx512() -> bool {
    match STATE.load(Ordering::Relaxed) {
        ON => true,
        OFF => false,
        _ => {
            let on = detect();
            STATE.store(if on { ON } else { OFF }, Ordering::Relaxed);
            on
        }
    }
}

/// Turns the vector kernels off (`false`) or back on where the CPU has them (`true`).
pub fn set_enabled(on: bool) {
    let s = if on && detect() { ON } else { OFF };
    STATE.store(s, Ordering::Relaxed);
}
