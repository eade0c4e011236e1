//! The functions of the pass table (`plan.rs`): each runs one pass over the engine's world
//! with the scene's parameters and returns its tally (births, deaths). The engine measures
//! each call's saturations; the rules themselves live in their own modules.

use super::bodies::{self, Solids};
use super::{Engine, Scratch, Tally};
use crate::fuel as fuelmod;
use crate::num::{sat, Real};
use crate::particle::interaction;
use crate::particle::{death, emission, motion};
use crate::scene::Kind;
use crate::vortex::{life, motion as vmotion};
use rayon::prelude::*;

pub(super) fn moving_bodies<N: Real>(e: &mut Engine<N>) -> Tally {
    bodies::place(&e.params, e.world.step, &mut e.scratch.bodies);
    Tally::default()
}

pub(super) fn vortex_life<N: Real>(e: &mut Engine<N>) -> Tally {
    let deaths = life::grow_decay_die(&mut e.world.vortices, &mut e.scratch.keep);
    Tally::vortex_deaths(deaths)
}

pub(super) fn vortex_births<N: Real>(e: &mut Engine<N>) -> Tally {
    let births = match &e.params.random {
        Some(r) => life::random_births(&mut e.world, r),
        None => 0,
    };
    Tally::vortex_births(births)
}

pub(super) fn scripted_vortices<N: Real>(e: &mut Engine<N>) -> Tally {
    Tally::vortex_births(life::scripted_births(&mut e.world, &e.params.scripted))
}

pub(super) fn emission<N: Real>(e: &mut Engine<N>) -> Tally {
    Tally::particle_births(emission::emit(&mut e.world, &e.params.sources))
}

pub(super) fn fuel_emission<N: Real>(e: &mut Engine<N>) -> Tally {
    let w = &mut e.world;
    let mut n = 0;
    for (r, f) in e.params.fuels.iter().enumerate() {
        n += fuelmod::emit::emit(
            f,
            &mut w.fuels[r],
            &e.scratch.bodies.poses_old[r],
            &mut w.fuel_rngs[r],
            &mut w.particles,
            &mut w.next_particle_id,
        );
    }
    Tally::particle_births(n)
}

pub(super) fn field_view<N: Real>(e: &mut Engine<N>) -> Tally {
    let sc = &mut e.scratch;
    sc.view
        .build_with(&e.world.vortices, e.params.tail_cutoff, e.kernels);
    Tally::default()
}

pub(super) fn grid<N: Real>(e: &mut Engine<N>) -> Tally {
    let ps = &e.world.particles;
    e.scratch.grid.build(&ps.x, &ps.y);
    Tally::default()
}

/// The field velocity at every particle (the exact sum, or the sampled approximation),
/// plus the wind, in parallel chunks.
pub(super) fn particle_field<N: Real>(e: &mut Engine<N>) -> Tally {
    let (ps, sc) = (&e.world.particles, &mut e.scratch);
    if let Some(sf) = sc.sampled.as_mut() {
        sf.build(&sc.view);
    }
    let n = ps.len();
    sc.field_x.resize(n, N::ZERO);
    sc.field_y.resize(n, N::ZERO);
    if sc.sampled.is_none() && sc.view.blocks_use_bounds() && sc.grid.order().len() == n {
        field_in_cells(ps, sc);
        return Tally::default();
    }
    let (view, sampled, wind) = (&sc.view, sc.sampled.as_ref(), sc.wind);
    // A task per chunk (see `field_in_cells`).
    let chunks = sc
        .field_x
        .par_chunks_mut(interaction::CHUNK)
        .zip(sc.field_y.par_chunks_mut(interaction::CHUNK))
        .enumerate()
        .with_max_len(1);
    sat::par_for_each(chunks, |(c, (fx, fy))| {
        let a = c * interaction::CHUNK;
        let (xs, ys) = (&ps.x[a..a + fx.len()], &ps.y[a..a + fx.len()]);
        match sampled {
            Some(sf) => {
                for o in 0..fx.len() {
                    (fx[o], fy[o]) = sf.at(xs[o], ys[o]);
                }
            }
            None => view.velocities(xs, ys, fx, fy),
        }
        for o in 0..fx.len() {
            fx[o] = fx[o].add(wind.0);
            fy[o] = fy[o].add(wind.1);
        }
    });
    Tally::default()
}

/// The exact field taken in the grid's cell order (a permutation of the particles, from
/// this substep's grid pass; any permutation gives the same bits), then put back in
/// particle order with the wind. The kernel's blocks of 32 points in a row of the order lie
/// close together, and their bounding box lets it take its shorter loop for nearly every
/// vortex (`field::rankine_lanes`); in particle order (birth order) a block is spread over
/// the source.
fn field_in_cells<N: Real>(ps: &crate::state::Particles<N>, sc: &mut Scratch<N>) {
    const C: usize = interaction::CHUNK;
    let (view, grid, wind) = (&sc.view, &sc.grid, sc.wind);
    let (cx, cy) = &mut sc.field_in_cells;
    cx.resize(ps.len(), N::ZERO);
    cy.resize(ps.len(), N::ZERO);
    // A task per chunk: rayon's adaptive split runs a thread's last quarter of the pass as
    // one task, which the other thread cannot share when the chunks' costs (or the two
    // cores' speeds) differ; one chunk a task halved the pass's idle end (measured).
    let chunks = cx
        .par_chunks_mut(C)
        .zip(cy.par_chunks_mut(C))
        .zip(grid.order().par_chunks(C))
        .with_max_len(1);
    sat::par_for_each(chunks, |((fx, fy), o)| {
        let (mut xs, mut ys) = ([N::ZERO; C], [N::ZERO; C]);
        for (k, &i) in o.iter().enumerate() {
            (xs[k], ys[k]) = (ps.x[i as usize], ps.y[i as usize]);
        }
        view.velocities(&xs[..o.len()], &ys[..o.len()], fx, fy);
    });
    let (cx, cy) = (&cx[..], &cy[..]);
    let chunks = sc
        .field_x
        .par_chunks_mut(C)
        .zip(sc.field_y.par_chunks_mut(C))
        .zip(grid.rank().as_slice().par_chunks(C));
    sat::par_for_each(chunks, |((fx, fy), r)| {
        for (k, p) in r.iter().enumerate() {
            let j = p.load(std::sync::atomic::Ordering::Relaxed) as usize;
            fx[k] = cx[j].add(wind.0);
            fy[k] = cy[j].add(wind.1);
        }
    });
}

pub(super) fn neighbours<N: Real>(e: &mut Engine<N>) -> Tally {
    let sc = &mut e.scratch;
    interaction::grid_sums(
        &e.world.particles,
        &sc.grid,
        &e.params.p,
        e.plan.wanted(),
        e.kernels,
        &mut sc.sorted,
        &mut sc.sums,
    );
    Tally::default()
}

pub(super) fn vortex_velocity<N: Real>(e: &mut Engine<N>) -> Tally {
    let sc = &mut e.scratch;
    let buoy = e.plan.vortex_buoyancy.then_some(vmotion::Buoyancy {
        particles: &e.world.particles,
        near: &sc.grid,
        k: &e.params.p,
        force_dt: e.params.motion.force_dt,
    });
    vmotion::velocities(&sc.view, sc.wind, buoy, &mut sc.vort_vx, &mut sc.vort_vy);
    Tally::default()
}

pub(super) fn particle_motion<N: Real>(e: &mut Engine<N>) -> Tally {
    let (ps, sc) = (&mut e.world.particles, &mut e.scratch);
    if e.plan.has(super::Pass::Collisions) {
        sc.prev_x.clone_from(&ps.x);
        sc.prev_y.clone_from(&ps.y);
    }
    let want = e.plan.wanted();
    let inputs = motion::Inputs {
        field: e
            .plan
            .has(super::Pass::ParticleField)
            .then_some((&sc.field_x[..], &sc.field_y[..])),
        sums: e.plan.has(super::Pass::Neighbours).then_some(&sc.sums),
        heat: want.heat,
        force: want.force,
    };
    motion::advance(
        ps,
        &e.params.p,
        &e.params.motion,
        &inputs,
        sc.last_substep,
        e.kernels,
    );
    Tally::default()
}

pub(super) fn vortex_motion<N: Real>(e: &mut Engine<N>) -> Tally {
    let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
    let solids = Solids::new(p, &w.fuels, &sc.bodies);
    let mut collide = |x: &mut N, y: &mut N, prev: (N, N)| {
        solids.none() || solids.resolve(x, y, None, prev, None)
    };
    let deaths = vmotion::advance(
        &mut w.vortices,
        p.motion.dt,
        &p.domain,
        &sc.vort_vx,
        &sc.vort_vy,
        &mut collide,
        &mut sc.keep,
    );
    Tally::vortex_deaths(deaths)
}

/// Every particle against the obstacles and solid fuel cells; a flame particle's
/// temperature goes to the cell it hits; a particle that cannot be pushed out dies.
pub(super) fn collisions<N: Real>(e: &mut Engine<N>) -> Tally {
    let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
    let ps = &mut w.particles;
    sc.keep.clear();
    for h in sc.hits.iter_mut() {
        h.fill(N::ACC_ZERO);
    }
    let solids = Solids::new(p, &w.fuels, &sc.bodies);
    let mut trapped = 0;
    for i in 0..ps.len() {
        let prev = (sc.prev_x[i], sc.prev_y[i]);
        let heat = (ps.kind[i] == Kind::Flame).then_some((&mut sc.hits, ps.temp[i]));
        let v = Some((&mut ps.vx[i], &mut ps.vy[i]));
        let ok = solids.resolve(&mut ps.x[i], &mut ps.y[i], v, prev, heat);
        trapped += !ok as u32;
        sc.keep.push(ok);
    }
    if trapped > 0 {
        ps.retain(&sc.keep);
    }
    Tally {
        trapped,
        ..Tally::particle_deaths(trapped)
    }
}

pub(super) fn fuel_heat<N: Real>(e: &mut Engine<N>) -> Tally {
    let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
    for (r, f) in p.fuels.iter().enumerate() {
        sc.hit_sums.clear();
        sc.hit_sums
            .extend(sc.hits[r].iter().map(|&a| N::acc_finish(a)));
        fuelmod::heat::update(f, &mut w.fuels[r], &sc.hit_sums, &mut sc.heat_acc);
    }
    Tally::default()
}

pub(super) fn smoke<N: Real>(e: &mut Engine<N>) -> Tally {
    let mut became_smoke = 0;
    if let Some(t) = e.params.p.c.smoke_temp {
        let ps = &mut e.world.particles;
        for i in 0..ps.len() {
            if ps.kind[i] == Kind::Flame && ps.temp[i] < t {
                ps.kind[i] = Kind::Smoke;
                became_smoke += 1;
            }
        }
    }
    Tally {
        became_smoke,
        ..Tally::default()
    }
}

pub(super) fn deaths<N: Real>(e: &mut Engine<N>) -> Tally {
    let (p, keep) = (&e.params, &mut e.scratch.keep);
    let deaths = death::remove_dead(&mut e.world.particles, &p.p.c, &p.domain, keep);
    Tally {
        deaths,
        ..Tally::particle_deaths(deaths.total())
    }
}
