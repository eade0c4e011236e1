//! The Euler step of `motion` for eight particles at a time, in the raw bits of the formats
//! stored in 32 bits (I16F16, I24F8), on the vector kernels' CPUs: every product and sum of
//! `motion::advance_one` in i64 lanes (exact: a product of two 32-bit values and a sum of two fit),
//! each rounded as `mul` rounds, with no saturation counted. Where any result of a block
//! lies outside the 32-bit range, which is where the scalar rules would saturate, the block
//! writes nothing and reports it, and the scalar code computes it and counts the saturations:
//! so the bits and the counts are the scalar rules' wherever this runs. Without a
//! saturation every intermediate value is the scalar code's, so every result is.

use crate::num::vector::Kernels;

/// Particles per block.
pub const BLOCK: usize = 8;

/// The step's constants as raw bits (see `motion::advance_one`).
#[derive(Clone, Copy, Debug)]
pub struct Consts {
    pub frac: u32,
    pub dt: i64,
    pub h: i64,
    /// S of a flame and of smoke.
    pub s: [i64; 2],
    pub force_dt: i64,
    pub alpha: i64,
    pub beta: i64,
    pub heat: bool,
    pub force: bool,
    pub age: bool,
}

/// One block's columns in and out (raw bits); `kind` 0 for a flame, 1 for smoke.
#[derive(Clone, Copy, Debug, Default)]
pub struct Block {
    pub x: [i32; BLOCK],
    pub y: [i32; BLOCK],
    pub vx: [i32; BLOCK],
    pub vy: [i32; BLOCK],
    pub temp: [i32; BLOCK],
    pub age: [u32; BLOCK],
    pub kind: [u8; BLOCK],
    /// Field velocity (zero without a field).
    pub ux: [i32; BLOCK],
    pub uy: [i32; BLOCK],
    /// Neighbour sums (zero where not wanted).
    pub heat: [i32; BLOCK],
    pub fx: [i32; BLOCK],
    pub fy: [i32; BLOCK],
}

/// Whether the blocks run on `kernels`: vector ones, and on x86-64 a CPU with AVX2 (the
/// AVX-512 path is chosen by its own features, which do not imply AVX2's).
pub fn runs_on(kernels: Kernels) -> bool {
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx2") {
        return false;
    }
    kernels.vector()
}

/// Advances the block in place on `kernels` (their CPU's vector instructions, the same
/// bits; `runs_on(kernels)` must hold); `false`, the block unchanged, where a result would
/// saturate.
pub fn advance(b: &mut Block, c: &Consts, kernels: Kernels) -> bool {
    if !c.force {
        (b.fx, b.fy) = ([0; BLOCK], [0; BLOCK]);
    }
    if !c.heat {
        b.heat = [0; BLOCK];
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && kernels.vector() {
        // SAFETY: this CPU has AVX2 (just detected).
        return unsafe { advance_avx2(b, c) };
    }
    let _ = kernels;
    advance_lanes(b, c)
}

/// `advance_lanes` compiled for AVX2: the compiler vectorises its loop over the block
/// (signed 32x32 products, logical shifts of the lifted values; seen in its code).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn advance_avx2(b: &mut Block, c: &Consts) -> bool {
    advance_lanes(b, c)
}

const LO: i64 = i32::MIN as i64;
const HI: i64 = i32::MAX as i64;

/// A multiple of every 2^frac, no smaller than any product's magnitude (2^62 = MIN MIN,
/// whose block is discarded anyway): the rounding shifts a value
/// lifted by it, so a logical shift (which AVX2 has for 64-bit lanes; an arithmetic one it
/// has not) floors it.
const LIFT: i64 = 1 << 62;

/// `Real::mul`'s product: rounded, ties away from zero, by F bits (> 0): floor((p + half -
/// [p < 0]) / 2^F), as floor((p + half - [p < 0] + LIFT) / 2^F) - LIFT / 2^F. The factors
/// are taken as 32-bit values, which they are wherever the block is kept (every operand that
/// could lie outside is itself tested), so the product is one signed 32x32 multiply.
#[inline(always)]
fn mul<const F: u32>(a: i64, b: i64) -> i64 {
    let p = (a as i32 as i64) * (b as i32 as i64);
    let lifted = p.wrapping_add((1 << (F - 1)) - ((p < 0) as i64) + LIFT);
    ((lifted as u64) >> F) as i64 - (LIFT >> F)
}

/// Whether v lies outside the 32-bit range (where `mul` or `add` saturates).
#[inline(always)]
fn out(v: i64) -> bool {
    !(LO..=HI).contains(&v)
}

#[inline(always)]
fn advance_lanes(b: &mut Block, c: &Consts) -> bool {
    match c.frac {
        16 => advance_f::<16>(b, c),
        8 => advance_f::<8>(b, c),
        _ => false,
    }
}

/// `advance_lanes` for F fractional bits, without a branch in the lanes: the sums a pass
/// does not want are zeros (`advance` clears them), whose products are zeros, and alpha
/// = 1 (no cooling) multiplies exactly.
#[inline(always)]
fn advance_f<const F: u32>(b: &mut Block, c: &Consts) -> bool {
    let mut n = Block::default();
    let mut bad = false;
    for q in 0..BLOCK {
        let t = b.temp[q] as i64;
        let (pvx, pvy) = (
            mul::<F>(b.vx[q] as i64, c.dt),
            mul::<F>(b.vy[q] as i64, c.dt),
        );
        let (x, y) = (b.x[q] as i64 + pvx, b.y[q] as i64 + pvy);
        let ay0 = mul::<F>(c.h, t);
        let sk = if b.kind[q] == 0 { c.s[0] } else { c.s[1] };
        let ax = mul::<F>(sk, b.fx[q] as i64);
        let fy = mul::<F>(sk, b.fy[q] as i64);
        let ay = ay0.wrapping_add(fy);
        let (dx, dy) = (mul::<F>(ax, c.force_dt), mul::<F>(ay, c.force_dt));
        let (ux, uy) = (
            (b.ux[q] as i64).wrapping_add(dx),
            (b.uy[q] as i64).wrapping_add(dy),
        );
        let cooled = mul::<F>(c.alpha, t);
        let h = mul::<F>(c.beta, b.heat[q] as i64);
        let nt = cooled.wrapping_add(h);
        bad |= out(pvx) | out(pvy) | out(x) | out(y) | out(ay0) | out(ax) | out(fy) | out(ay);
        bad |= out(dx) | out(dy) | out(ux) | out(uy) | out(cooled) | out(h) | out(nt);
        (n.x[q], n.y[q]) = (x as i32, y as i32);
        (n.vx[q], n.vy[q]) = (ux as i32, uy as i32);
        n.temp[q] = nt as i32;
        n.age[q] = b.age[q].saturating_add(c.age as u32);
    }
    if bad {
        return false;
    }
    (b.x, b.y, b.vx, b.vy, b.temp, b.age) = (n.x, n.y, n.vx, n.vy, n.temp, n.age);
    true
}
