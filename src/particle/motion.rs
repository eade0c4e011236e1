//! One explicit Euler step of eqs. (5)-(8) and (10) for every particle.
//!
//! With M = 1 and C = 1/dt the particle has no inertia:
//! `v(t+dt) = u(x(t)) + (f_c + f_h) dt` and, as eq. (6) is written, `x(t+dt) = x(t) + v(t) dt`
//! with the velocity of the previous step. f_h = (0, H T(t)) (eq. (10)), f_c = S * force sum
//! (eq. (11)), and `T(t+dt) = α T(t) + β heat` (eq. (8)). Everything reads the state at t.
//! On a motion clock of k substeps, positions move by v dt/k, α and β are the clock's, the
//! velocity relaxes towards u + F dt (see `MotionClock`), and the age (counted in scene
//! steps) advances on the last substep only.

use super::motion_lanes::{self as lanes, BLOCK};
use crate::clock::MotionClock;
use crate::num::vector::Kernels;
use crate::num::Lanes;
use crate::num::{sat, Real};
use crate::particle::interaction::Sums;
use crate::particle::ParticleP;
use crate::state::{Kind, Particles};
use rayon::prelude::*;

/// What the step's earlier passes computed for each particle.
pub struct Inputs<'a, N: Real> {
    /// Field velocity at x(t) (vortices plus wind); `None` if the scene has no field.
    pub field: Option<(&'a [N], &'a [N])>,
    /// Neighbour sums; `None` if the scene needs none.
    pub sums: Option<&'a Sums<N>>,
    pub heat: bool,
    pub force: bool,
}

/// Particles per parallel task.
const CHUNK: usize = 4096;

/// Advances every particle, in parallel chunks (each particle reads only its own state and
/// inputs, so the chunks are independent); on vector `kernels`, in blocks of eight where
/// the format allows (`motion_lanes`: the same bits and counts).
pub fn advance<N: Real>(
    ps: &mut Particles<N>,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
    kernels: Kernels,
) {
    let raw = raw_consts(k, clock, inp, age, kernels);
    let chunks =
        ps.x.par_chunks_mut(CHUNK)
            .zip(ps.y.par_chunks_mut(CHUNK))
            .zip(ps.vx.par_chunks_mut(CHUNK))
            .zip(ps.vy.par_chunks_mut(CHUNK))
            .zip(ps.temp.par_chunks_mut(CHUNK))
            .zip(ps.age.par_chunks_mut(CHUNK))
            .zip(ps.kind.par_chunks(CHUNK))
            .enumerate();
    sat::par_for_each(
        chunks,
        |(c, ((((((x, y), vx), vy), temp), age_col), kind))| {
            let cols = Columns {
                kind,
                x,
                y,
                vx,
                vy,
                temp,
                age: age_col,
            };
            advance_chunk(cols, c * CHUNK, k, clock, inp, age, raw)
        },
    );
}

/// One chunk's columns, from particle `base` on.
struct Columns<'a, N> {
    kind: &'a [Kind],
    x: &'a mut [N],
    y: &'a mut [N],
    vx: &'a mut [N],
    vy: &'a mut [N],
    temp: &'a mut [N],
    age: &'a mut [u32],
}

/// The step's constants for `motion_lanes`, where its blocks apply: a 32-bit format on
/// vector kernels, one substep (the relaxation of several is left to the scalar code).
fn raw_consts<N: Real>(
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
    kernels: Kernels,
) -> Option<(lanes::Consts, Kernels)> {
    let l = N::LANES?;
    if !lanes::runs_on(kernels) || clock.substeps != 1 {
        return None;
    }
    let r = |v: N| l.one(&v) as i64;
    let c = lanes::Consts {
        frac: N::FRAC_BITS,
        dt: r(clock.dt),
        h: r(k.c.h),
        s: [r(k.c.s), r(k.c.smoke_s)],
        force_dt: r(clock.force_dt),
        alpha: r(clock.alpha),
        beta: r(clock.beta),
        heat: inp.heat && inp.sums.is_some(),
        force: inp.force && inp.sums.is_some(),
        age,
    };
    Some((c, kernels))
}

/// Advances a chunk: in blocks of eight by `raw` where given (a block that would saturate
/// falls to the scalar code), the rest particle by particle.
fn advance_chunk<N: Real>(
    mut ps: Columns<N>,
    base: usize,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
    raw: Option<(lanes::Consts, Kernels)>,
) {
    let n = ps.x.len();
    let mut o = 0;
    if let (Some((c, kernels)), Some(l)) = (raw, N::LANES) {
        while o + BLOCK <= n {
            if !advance_block(&mut ps, o, base + o, inp, (&c, kernels), &l) {
                for q in o..o + BLOCK {
                    advance_one(&mut ps, q, base + q, k, clock, inp, age);
                }
            }
            o += BLOCK;
        }
    }
    for q in o..n {
        advance_one(&mut ps, q, base + q, k, clock, inp, age);
    }
}

/// Particles o..o + BLOCK of the chunk (from particle i of the step's inputs) by
/// `motion_lanes`; `false`, nothing written, where a result would saturate.
fn advance_block<N: Real>(
    ps: &mut Columns<N>,
    o: usize,
    i: usize,
    inp: &Inputs<N>,
    (c, kernels): (&lanes::Consts, Kernels),
    l: &Lanes<N>,
) -> bool {
    let raw = |v: &[N]| -> [i32; BLOCK] { (l.raw)(v).try_into().expect("a block") };
    let (me, at) = (o..o + BLOCK, i..i + BLOCK);
    let zero = [0; BLOCK];
    let (ux, uy) = inp.field.map_or((zero, zero), |(fx, fy)| {
        (raw(&fx[at.clone()]), raw(&fy[at.clone()]))
    });
    let sum = |col: fn(&Sums<N>) -> &[N]| inp.sums.map_or(zero, |s| raw(&col(s)[at.clone()]));
    let mut b = lanes::Block {
        x: raw(&ps.x[me.clone()]),
        y: raw(&ps.y[me.clone()]),
        vx: raw(&ps.vx[me.clone()]),
        vy: raw(&ps.vy[me.clone()]),
        temp: raw(&ps.temp[me.clone()]),
        age: ps.age[me.clone()].try_into().expect("a block"),
        kind: std::array::from_fn(|q| ps.kind[o + q] as u8),
        ux,
        uy,
        heat: sum(|s| &s.heat),
        fx: sum(|s| &s.fx),
        fy: sum(|s| &s.fy),
    };
    if !lanes::advance(&mut b, c, kernels) {
        return false;
    }
    let cols = [
        &mut *ps.x,
        &mut *ps.y,
        &mut *ps.vx,
        &mut *ps.vy,
        &mut *ps.temp,
    ];
    for (col, v) in cols.into_iter().zip([b.x, b.y, b.vx, b.vy, b.temp]) {
        (l.raw_mut)(&mut col[me.clone()]).copy_from_slice(&v);
    }
    ps.age[me].copy_from_slice(&b.age);
    true
}

/// Particle o of the chunk (particle i of the step's inputs), by the scalar rules.
fn advance_one<N: Real>(
    ps: &mut Columns<N>,
    o: usize,
    i: usize,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
) {
    let (dt, alpha, beta) = (clock.dt, clock.alpha, clock.beta);
    let (force_dt, subs) = (clock.force_dt, clock.substeps as i64);
    let cool = alpha != N::ONE;
    let t = ps.temp[o];
    // x(t+dt) = x(t) + v(t) dt
    ps.x[o] = ps.x[o].add(ps.vx[o].mul(dt));
    ps.y[o] = ps.y[o].add(ps.vy[o].mul(dt));
    let (mut ux, mut uy) = match inp.field {
        Some((fx, fy)) => (fx[i], fy[i]),
        None => (N::ZERO, N::ZERO),
    };
    let mut ay = k.c.h.mul(t);
    let mut ax = N::ZERO;
    if let (true, Some(s)) = (inp.force, inp.sums) {
        // Flames are drawn together, smoke spreads: each kind has its own S.
        let sk = match ps.kind[o] {
            Kind::Flame => k.c.s,
            Kind::Smoke => k.c.smoke_s,
        };
        ax = sk.mul(s.fx[i]);
        ay = ay.add(sk.mul(s.fy[i]));
    }
    ux = ux.add(ax.mul(force_dt));
    uy = uy.add(ay.mul(force_dt));
    if subs == 1 {
        ps.vx[o] = ux;
        ps.vy[o] = uy;
    } else {
        // Relaxation towards u + F dt at the rate 1/dt over the substep dt/k.
        ps.vx[o] = ps.vx[o].add(ux.sub(ps.vx[o]).mul_ratio(1, subs));
        ps.vy[o] = ps.vy[o].add(uy.sub(ps.vy[o]).mul_ratio(1, subs));
    }
    let mut nt = if cool { alpha.mul(t) } else { t };
    if let (true, Some(s)) = (inp.heat, inp.sums) {
        nt = nt.add(beta.mul(s.heat[i]));
    }
    ps.temp[o] = nt;
    if age {
        ps.age[o] = ps.age[o].saturating_add(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::I16F16;

    /// On a CPU with vector kernels, a 32-bit format's motion takes the blocks, and a block
    /// of small values is kept (the bits are checked against the scalar rules in
    /// tests/motion.rs, which cannot tell a block from its scalar fallback).
    #[test]
    fn small_blocks_are_kept_on_vector_kernels() {
        let src = "steps = 1\ndt = 0.02\nseed = 1\n[domain]\nwidth = 4.0\nheight = 4.0\n\
                   [particles]\nalpha = 0.96\nbeta = 0.25\nD = 0.04\nS = 0.5\nD1 = 0.03\nH = 2.0\n";
        let scene = crate::scene::load_str("test.toml", src).unwrap();
        let p = crate::scene::params::Params::<I16F16>::from_scene(&scene).unwrap();
        let k = Kernels::best();
        let sums = Sums::<I16F16>::default();
        let inp = Inputs {
            field: None,
            sums: Some(&sums),
            heat: true,
            force: true,
        };
        let raw = raw_consts(&p.p, &p.motion, &inp, true, k);
        if !lanes::runs_on(k) {
            assert!(raw.is_none());
            println!("SKIPPED (no vector kernels with AVX2 on this CPU): the blocks do not run");
            return;
        }
        let (c, k) = raw.expect("the blocks run on vector kernels");
        let small = |q: usize| (q as i32 - 3) << 14;
        let mut b = lanes::Block {
            x: std::array::from_fn(small),
            vx: std::array::from_fn(small),
            temp: std::array::from_fn(small),
            heat: std::array::from_fn(small),
            fx: std::array::from_fn(small),
            kind: std::array::from_fn(|q| (q % 2) as u8),
            ..Default::default()
        };
        let before = b;
        assert!(
            lanes::advance(&mut b, &c, k),
            "a block of small values kept"
        );
        assert_ne!(b.x, before.x, "and advanced");
        assert_eq!(b.age, [1; BLOCK]);
        // Nothing is kept in another format or on the scalar kernels.
        assert!(raw_consts(&p.p, &p.motion, &inp, true, Kernels::scalar()).is_none());
    }
}
