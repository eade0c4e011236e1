//! Eq. (14): each step a cell gains heat from the flame particles that hit it, loses heat to
//! the air through its exposed sides, and exchanges heat with its 4-neighbours:
//!
//! `T_i += σ Σ_hits T_p - η (4 - N_c) T_i + Σ_k κ (T_k - T_i)`
//!
//! with σ = C_s/(c_v L²), η = h dt/(c_v L), κ = λ dt/(c_v L²) (eq. (14) divided through by
//! c_v L²; every cell has the same capacity). Every term reads T(t). The loss of a cell with
//! k exposed sides is one product, (k η) T, with k η exact and rounded once. The conduction flux of
//! each edge is rounded once and added to one cell and taken from the other, and the sums
//! are exact (wide accumulators), so with h = 0 and no hits the region's total heat is
//! conserved exactly.

use super::{FuelP, FuelState};
use crate::num::Real;

/// Advances the temperatures of every cell that still has fuel. `hits[i]` is Σ T_p of the
/// flame particles that hit cell i this step; `acc` is a reusable buffer.
pub fn update<N: Real>(p: &FuelP<N>, s: &mut FuelState<N>, hits: &[N], acc: &mut Vec<N::Acc>) {
    let n = p.cells.len();
    acc.clear();
    acc.resize(n, N::ACC_ZERO);
    for i in 0..n {
        if !s.active(i as u32) {
            continue;
        }
        let t = s.temp[i];
        let exposed = 4 - p.neighbours_active(s, i) as usize;
        let gain = p.sigma.mul(hits[i]);
        let loss = p.eta_sides[exposed].mul(t);
        acc[i] = N::acc_add(N::acc_add(acc[i], gain), loss.neg());
        // Each edge once: to the +x and +y neighbours.
        for dir in [1, 3] {
            let j = p.nbr[i][dir];
            if s.active(j) {
                let f = p.kappa.mul(s.temp[j as usize].sub(t));
                acc[i] = N::acc_add(acc[i], f);
                acc[j as usize] = N::acc_add(acc[j as usize], f.neg());
            }
        }
    }
    for (i, &a) in acc.iter().enumerate() {
        if s.active(i as u32) {
            s.temp[i] = s.temp[i].add(N::acc_finish(a));
        }
    }
}
