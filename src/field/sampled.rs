//! The grid-sampled vortex field: an approximation (off by default) for the accuracy study.
//!
//! The exact field (eq. (1) summed over every vortex) is evaluated at the nodes of a square
//! grid of spacing h over the domain, once per motion substep, and each particle reads it by
//! bilinear interpolation from its cell's four nodes. The cost of the field becomes nodes x
//! vortices instead of particles x vortices, so it pays where particles outnumber nodes;
//! the error is the interpolation's, largest inside small cores (R comparable to h).

use super::FieldView;
use crate::num::{sat, Real};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct SampledField<N: Real> {
    h: N,
    inv_h: N,
    nx: usize,
    ny: usize,
    vx: Vec<N>,
    vy: Vec<N>,
}

impl<N: Real> SampledField<N> {
    /// Nodes at (i h, j h) covering [0, width] x [0, height].
    pub fn new(h: N, width: N, height: N) -> Self {
        let inv_h = N::ONE.div(h);
        let nodes = |len: N| (len.mul(inv_h).floor_i64().max(0) as usize) + 2;
        SampledField {
            h,
            inv_h,
            nx: nodes(width),
            ny: nodes(height),
            vx: Vec::new(),
            vy: Vec::new(),
        }
    }

    pub fn nodes(&self) -> usize {
        self.nx * self.ny
    }

    /// Samples the field of `view` at every node (rows in parallel).
    pub fn build(&mut self, view: &FieldView<N>) {
        let (nx, h) = (self.nx, self.h);
        self.vx.resize(self.nodes(), N::ZERO);
        self.vy.resize(self.nodes(), N::ZERO);
        let rows = self
            .vx
            .par_chunks_mut(nx)
            .zip(self.vy.par_chunks_mut(nx))
            .enumerate();
        sat::par_for_each(rows, |(j, (rx, ry))| {
            let y = h.mul(N::from_int(j as i64));
            for i in 0..nx {
                let x = h.mul(N::from_int(i as i64));
                (rx[i], ry[i]) = view.velocity_at(x, y, None);
            }
        });
    }

    /// The field at (px, py), interpolated bilinearly (points outside the grid take its
    /// edge cell, extrapolated).
    #[inline]
    pub fn at(&self, px: N, py: N) -> (N, N) {
        let cell = |p: N, n: usize| {
            let g = p.mul(self.inv_h);
            let i = g.floor_i64().clamp(0, n as i64 - 2);
            (i as usize, g.sub(N::from_int(i)))
        };
        let (i, fx) = cell(px, self.nx);
        let (j, fy) = cell(py, self.ny);
        let k = j * self.nx + i;
        let lerp2 = |v: &[N]| {
            let (v00, v10) = (v[k], v[k + 1]);
            let (v01, v11) = (v[k + self.nx], v[k + self.nx + 1]);
            let bottom = v00.add(fx.mul(v10.sub(v00)));
            let top = v01.add(fx.mul(v11.sub(v01)));
            bottom.add(fy.mul(top.sub(bottom)))
        };
        (lerp2(&self.vx), lerp2(&self.vy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{NewVortex, Phase, Vortices};

    /// At the nodes the sample is the exact field; between them the error shrinks as the grid
    /// gets finer (away from the cores).
    #[test]
    fn nodes_are_exact_and_the_error_shrinks_with_h() {
        let mut vs = Vortices::<f64>::new();
        for (i, (x, y, r)) in [(1.3, 1.1, 0.3), (2.6, 2.2, 0.2)].into_iter().enumerate() {
            vs.push(
                i as u64,
                NewVortex {
                    x,
                    y,
                    radius: r,
                    v_r: 0.7,
                    v_max: 0.7,
                    sign: if i == 0 { 1 } else { -1 },
                    phase: Phase::Fixed,
                    growth_steps: 1,
                    decay_step: 0.0,
                    death_speed: 0.0,
                },
            );
        }
        let mut view = FieldView::new();
        view.build(&vs);
        let worst = |h: f64| {
            let mut s = SampledField::new(h, 4.0, 4.0);
            s.build(&view);
            let (node, exact) = (
                s.at(2.0 * h, 3.0 * h),
                view.velocity_at(2.0 * h, 3.0 * h, None),
            );
            assert!((node.0 - exact.0).abs() < 1e-12 && (node.1 - exact.1).abs() < 1e-12);
            let mut w: f64 = 0.0;
            for a in 0..40 {
                for b in 0..40 {
                    let (x, y) = (0.05 + a as f64 * 0.0977, 0.05 + b as f64 * 0.0977);
                    let (ex, ey) = view.velocity_at(x, y, None);
                    let (gx, gy) = s.at(x, y);
                    w = w.max((ex - gx).abs().max((ey - gy).abs()));
                }
            }
            w
        };
        let (coarse, fine) = (worst(0.2), worst(0.05));
        assert!(fine < coarse / 2.0, "{coarse} {fine}");
    }
}
