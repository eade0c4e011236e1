//! The Rankine vortex, eq. (1), in a form without square roots or per-pair division in the
//! core:
//!
//! - inside the core (r <= R): `v = v_R r / R` along perp(d)/r, i.e. `(v_R/R) * perp(d)`;
//! - outside (r > R): `v = v_R R / r` along perp(d)/r, i.e. `(v_R R) * perp(d) / r²`.
//!
//! `v_R / R` (omega) and `v_R R` (gamma), signed by the rotation, are computed once per vortex
//! per step in [`FieldView`]; a pair then costs one comparison and, in the tail, one division.

use super::rankine_avx512::{self, Wide};
use super::rankine_lanes::PLANNED;
use crate::num::vector::Kernels;
use crate::num::Real;
use crate::state::Vortices;

/// Velocity at offset (dx, dy) from a vortex centre.
#[inline]
pub fn rankine<N: Real>(dx: N, dy: N, r2_core: N, omega: N, gamma: N) -> (N, N) {
    let r2 = dx.mul(dx).add(dy.mul(dy));
    if r2 <= r2_core {
        (omega.mul(dy).neg(), omega.mul(dx))
    } else {
        let k = N::div_norm2(gamma, dx, dy);
        (k.mul(dy).neg(), k.mul(dx))
    }
}

/// Per-step constants of every live vortex, laid out for the pair loop.
#[derive(Clone, Debug, Default)]
pub struct FieldView<N: Real> {
    pub x: Vec<N>,
    pub y: Vec<N>,
    pub r2: Vec<N>,
    pub omega: Vec<N>,
    pub gamma: Vec<N>,
    /// With a tail cut-off: the squared radius beyond which each vortex is left out.
    pub cut2: Vec<N>,
    pub cutoff: bool,
    /// The same columns for the vector kernel (32-bit formats without a cut-off; else
    /// empty).
    wide: Wide,
}

impl<N: Real> FieldView<N> {
    pub fn new() -> Self {
        FieldView {
            x: Vec::new(),
            y: Vec::new(),
            r2: Vec::new(),
            omega: Vec::new(),
            gamma: Vec::new(),
            cut2: Vec::new(),
            cutoff: false,
            wide: Wide::default(),
        }
    }

    /// Refills the view from the vortices (reusing the buffers), for the scalar code.
    pub fn build(&mut self, v: &Vortices<N>) {
        self.build_with(v, None, Kernels::scalar());
    }

    /// As `build`, with the 1/r tail cut off beyond `cutoff` times each vortex's radius (an
    /// approximation that trades accuracy for time; the faithful default is `None`), for
    /// the `kernels` given.
    pub fn build_with(&mut self, v: &Vortices<N>, cutoff: Option<i64>, kernels: Kernels) {
        self.cut2.clear();
        self.cutoff = cutoff.is_some();
        self.x.clear();
        self.y.clear();
        self.r2.clear();
        self.omega.clear();
        self.gamma.clear();
        for i in 0..v.len() {
            let r = v.radius[i];
            let s = N::from_int(v.sign[i].into());
            self.x.push(v.x[i]);
            self.y.push(v.y[i]);
            self.r2.push(r.mul(r));
            self.omega.push(v.v_r[i].div(r).mul(s));
            self.gamma.push(v.v_r[i].mul(r).mul(s));
            if let Some(c) = cutoff {
                let rc = r.mul_ratio(c, 1);
                self.cut2.push(rc.mul(rc));
            }
        }
        self.wide.clear();
        if let Some(l) = N::LANES.filter(|_| Self::wants_wide(self.cutoff, kernels)) {
            self.wide.build(
                kernels,
                N::FRAC_BITS,
                [
                    (l.raw)(&self.x),
                    (l.raw)(&self.y),
                    (l.raw)(&self.r2),
                    (l.raw)(&self.omega),
                    (l.raw)(&self.gamma),
                ],
            );
        }
    }

    /// Whether to lay the columns out for the vector kernel: 32-bit formats (checked by the
    /// caller) without a cut-off, on a CPU that has the kernel. Both paths give the same
    /// bits (tests/vector_kernels.rs), so this and [`Self::wide_ready`] decide speed only.
    fn wants_wide(cutoff: bool, kernels: Kernels) -> bool {
        !cutoff && kernels.vector()
    }

    /// Whether the vector kernel's columns are there and current.
    fn wide_ready(&self) -> bool {
        !self.cutoff && !self.wide.is_empty() && self.wide.len() == self.x.len()
    }

    /// Whether [`Self::velocities`] runs the vector kernel, whose blocks of `PLANNED` points
    /// go faster the closer together the points lie (`rankine_lanes`' plan by the block's
    /// bounding box): a caller may then hand it the points in a spatial order.
    pub fn blocks_use_bounds(&self) -> bool {
        self.wide_ready() && self.wide.uses_bounds()
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// `velocity_at` by the vector kernels, for 32-bit formats without a cut-off (the same
    /// bits; `None` where it does not apply or a pair needs the scalar rules).
    #[inline]
    fn vector_sum(&self, px: N, py: N, skip: Option<usize>) -> Option<(N, N)> {
        if !self.wide_ready() {
            return None;
        }
        let l = N::LANES?;
        let (ax, ay) = rankine_avx512::sum(&self.wide, (l.to_raw)(px), (l.to_raw)(py), skip)?;
        Some(((l.from_raw_sum)(ax), (l.from_raw_sum)(ay)))
    }

    /// The vortices' velocity at (px, py), summed exactly; `skip` leaves one vortex out (a
    /// vortex is not moved by its own field).
    #[inline]
    pub fn velocity_at(&self, px: N, py: N, skip: Option<usize>) -> (N, N) {
        if let Some(sum) = self.vector_sum(px, py, skip) {
            return sum;
        }
        self.scalar_velocity_at(px, py, skip)
    }

    /// `velocity_at` of each point `(xs[i], ys[i])` into `(vx[i], vy[i])`: blocks of
    /// points at a time by the vector kernel where it applies (`PLANNED` where it plans by
    /// the block's box, else eight), the rest one by one.
    pub fn velocities(&self, xs: &[N], ys: &[N], vx: &mut [N], vy: &mut [N]) {
        let n = xs.len();
        assert!(ys.len() == n && vx.len() == n && vy.len() == n);
        let mut i = 0;
        if self.wide_ready() {
            let mut plan = rankine_avx512::Plan::new();
            if self.blocks_use_bounds() {
                while i + PLANNED <= n {
                    self.block::<PLANNED>(xs, ys, vx, vy, i, &mut plan);
                    i += PLANNED;
                }
            }
            while i + 8 <= n {
                self.block::<8>(xs, ys, vx, vy, i, &mut plan);
                i += 8;
            }
        }
        for l in i..n {
            (vx[l], vy[l]) = self.velocity_at(xs[l], ys[l], None);
        }
    }

    /// The M points from `i` of `velocities` by the vector kernel, or one by one where a
    /// pair needs the scalar rules.
    fn block<const M: usize>(
        &self,
        xs: &[N],
        ys: &[N],
        vx: &mut [N],
        vy: &mut [N],
        i: usize,
        plan: &mut rankine_avx512::Plan,
    ) {
        let l = N::LANES.expect("the vector kernel runs on formats with lanes");
        let (rx, ry) = ((l.raw)(&xs[i..i + M]), (l.raw)(&ys[i..i + M]));
        let px: &[i32; M] = rx.try_into().expect("M raw values of M points");
        let py: &[i32; M] = ry.try_into().expect("M raw values of M points");
        match rankine_avx512::sum_block::<M>(&self.wide, px, py, plan) {
            Some((ax, ay)) => {
                for k in 0..M {
                    vx[i + k] = (l.from_raw_sum)(ax[k]);
                    vy[i + k] = (l.from_raw_sum)(ay[k]);
                }
            }
            None => {
                for k in i..i + M {
                    (vx[k], vy[k]) = self.velocity_at(xs[k], ys[k], None);
                }
            }
        }
    }

    /// For tests: over the blocks `velocities` plans, how many (block, vortex) pairs take
    /// the lanes kernels' fast loop, and all; `None` where the kernel does not plan.
    #[cfg(test)]
    pub(crate) fn fast_pairs_of(&self, xs: &[N], ys: &[N]) -> Option<(usize, usize)> {
        if !self.blocks_use_bounds() {
            return None;
        }
        let l = N::LANES?;
        let (rx, ry) = ((l.raw)(xs), (l.raw)(ys));
        let (mut fast, mut all) = (0, 0);
        for (px, py) in rx.chunks_exact(PLANNED).zip(ry.chunks_exact(PLANNED)) {
            let (f, a) = super::rankine_lanes::fast_count(&self.wide, px, py);
            (fast, all) = (fast + f, all + a);
        }
        Some((fast, all))
    }

    /// `velocity_at` by the scalar rules alone (what the vector kernel must equal).
    pub fn scalar_velocity_at(&self, px: N, py: N, skip: Option<usize>) -> (N, N) {
        let mut ax = N::ACC_ZERO;
        let mut ay = N::ACC_ZERO;
        for k in 0..self.x.len() {
            if Some(k) == skip {
                continue;
            }
            let (dx, dy) = (px.sub(self.x[k]), py.sub(self.y[k]));
            if self.cutoff && dx.mul(dx).add(dy.mul(dy)) > self.cut2[k] {
                continue;
            }
            let (vx, vy) = rankine(dx, dy, self.r2[k], self.omega[k], self.gamma[k]);
            ax = N::acc_add(ax, vx);
            ay = N::acc_add(ay, vy);
        }
        (N::acc_finish(ax), N::acc_finish(ay))
    }
}
