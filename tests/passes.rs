//! Only what the scene calls for: skipped passes are not run, and running them anyway
//! (with their zero coefficients) changes no bit.

mod common;
use common::*;
use kaen::num::{Real, I16F16, I32F32};
use kaen::particle::interaction::{brute_force, neighbour_sums, Sums, Wanted};
use kaen::step::Pass;

fn plain_flame(extra: &str) -> String {
    format!(
        "{}\n[particles]\nalpha = 0.95\nflame_death_temp = 0.3\n{extra}\n[[source]]\nshape = \"box\"\nx_min = 1.8\nx_max = 2.2\ny_min = 0.2\ny_max = 0.3\nrate = 20\nT0 = 1.0\n",
        header(80)
    )
}

#[test]
fn a_scene_without_neighbour_effects_builds_no_grid() {
    let e = engine::<I16F16>(&plain_flame(""));
    for p in [
        Pass::Grid,
        Pass::Neighbours,
        Pass::Collisions,
        Pass::VortexLife,
        Pass::FieldView,
        Pass::ParticleField,
        Pass::VortexMotion,
    ] {
        assert!(!e.plan.has(p), "{} should not run", p.name());
    }
    for p in [Pass::Emission, Pass::ParticleMotion, Pass::Deaths] {
        assert!(e.plan.has(p), "{} should run", p.name());
    }
    let text = e.plan.explain();
    assert!(text.contains("not run:") && text.contains("grid"));
    // With beta set, the grid and the neighbour sums appear.
    let e = engine::<I16F16>(&plain_flame("beta = 0.01\nD = 0.1"));
    assert!(e.plan.has(Pass::Grid) && e.plan.has(Pass::Neighbours));
    assert!(e.plan.explain().contains("beta != 0"));
}

#[test]
fn skipped_passes_do_not_run_and_cost_no_time() {
    let mut e = engine::<I16F16>(&plain_flame(""));
    for _ in 0..20 {
        e.step();
    }
    for p in Pass::ALL {
        if !e.plan.has(p) {
            assert_eq!(
                e.pass_time[p.index()],
                std::time::Duration::ZERO,
                "{}",
                p.name()
            );
        }
    }
    assert!(e.pass_time[Pass::Emission.index()] > std::time::Duration::ZERO);
}

/// Running every pass, needed or not, gives the same bits at every step as the plan does.
fn all_passes_change_nothing<N: Real>(src: &str) {
    let mut planned = engine::<N>(src);
    let mut all = engine_all_passes::<N>(src);
    assert!(all.plan.passes.len() > planned.plan.passes.len());
    assert_eq!(hashes(&mut planned, 60), hashes(&mut all, 60));
}

#[test]
fn disabled_effects_change_no_other_result() {
    all_passes_change_nothing::<I16F16>(&plain_flame(""));
    all_passes_change_nothing::<I32F32>(&plain_flame(""));
    all_passes_change_nothing::<f64>(&plain_flame(""));
    // Vortices but no beta, S or obstacles.
    let vort = plain_flame("").replace(
        "[particles]",
        "[vortices.random]\nrate = 20.0\nradius_min = 0.05\nradius_max = 0.4\nv_max_min = 0.2\nv_max_max = 0.6\ngrowth_time = 0.2\ndecay_speed = 0.2\ndeath_speed = 0.05\n[particles]",
    );
    all_passes_change_nothing::<I16F16>(&vort);
}

/// Adding an effect with its own random stream (vortex births) leaves the source's draws
/// unchanged: the emitted positions of the first step are identical.
#[test]
fn streams_are_per_subsystem() {
    let a = plain_flame("");
    let b = a.replace(
        "[particles]",
        "[vortices.random]\nrate = 200.0\nradius_min = 0.05\nradius_max = 0.4\nv_max_min = 0.2\nv_max_max = 0.6\ngrowth_time = 0.2\ndecay_speed = 0.2\ndeath_speed = 0.05\n[particles]",
    );
    let mut ea = engine::<I16F16>(&a);
    let mut eb = engine::<I16F16>(&b);
    ea.step();
    eb.step();
    assert!(!eb.world.vortices.is_empty());
    assert_eq!(ea.world.particles.x, eb.world.particles.x);
    assert_eq!(ea.world.particles.y, eb.world.particles.y);
}

/// The grid gives exactly the brute-force sums (heat and forces), in fixed point.
fn grid_equals_brute_force<N: Real>() {
    let src = experiment("campfire");
    let mut e = engine::<N>(&src);
    for _ in 0..40 {
        e.step();
    }
    let ps = &e.world.particles;
    assert!(ps.len() > 500);
    let want = Wanted {
        heat: true,
        force: true,
    };
    let reference = brute_force(ps, &e.params.p, want);
    let mut grid = kaen::grid::Grid::new();
    grid.configure(
        e.params.p.c.d.max(e.params.p.c.d1),
        e.params.domain.width,
        e.params.domain.height,
    );
    grid.build(&ps.x, &ps.y);
    let mut got = Sums::new();
    neighbour_sums(ps, &grid, &e.params.p, want, &mut got);
    assert_eq!(got.heat, reference.heat);
    assert_eq!(got.fx, reference.fx);
    assert_eq!(got.fy, reference.fy);
    // And in the grid's cell order (what the step runs), written back in particle order.
    let mut sorted = kaen::particle::interaction::Sorted::new();
    let mut got2 = Sums::new();
    kaen::particle::interaction::grid_sums(
        ps,
        &grid,
        &e.params.p,
        want,
        e.kernels,
        &mut sorted,
        &mut got2,
    );
    assert_eq!(got2.heat, reference.heat);
    assert_eq!(got2.fx, reference.fx);
    assert_eq!(got2.fy, reference.fy);
    assert!(
        got.heat.iter().any(|h| *h > N::ZERO),
        "the test sees interactions"
    );
}

/// `grid_sums` leaves out candidates more than a cell apart in x only where that changes no
/// bit: over a grid whose cells are smaller than D or D1 (a grid sized for another range)
/// it equals the plain pass over the same grid's candidates, heat and force alone or both.
/// Over the grid the engine sizes (for max(D, D1)) the cut applies, and over cells of D/2,
/// narrower than either range, it does not.
fn trimming_changes_nothing_at_any_cell_size<N: Real>() {
    let mut e = engine::<N>(&experiment("campfire"));
    for _ in 0..40 {
        e.step();
    }
    let (ps, p) = (&e.world.particles, &e.params.p);
    let (d, d1) = (p.c.d, p.c.d1);
    assert!(d1 > d, "the test needs D1 > D");
    for range in [d.max(d1), d, d.mul_ratio(1, 2)] {
        let mut grid = kaen::grid::Grid::new();
        grid.configure(range, e.params.domain.width, e.params.domain.height);
        grid.build(&ps.x, &ps.y);
        for (heat, force) in [(true, true), (true, false), (false, true)] {
            let want = Wanted { heat, force };
            let mut plain = Sums::new();
            neighbour_sums(ps, &grid, p, want, &mut plain);
            let (mut sorted, mut got) = (kaen::particle::interaction::Sorted::new(), Sums::new());
            kaen::particle::interaction::grid_sums(
                ps,
                &grid,
                p,
                want,
                e.kernels,
                &mut sorted,
                &mut got,
            );
            let at = format!(
                "{} range {} heat {heat} force {force}",
                N::NAME,
                range.to_f64()
            );
            if range == d.max(d1) {
                assert!(sorted.cut(), "{at}: the cut applies");
            } else if range < d {
                assert!(!sorted.cut(), "{at}: the cut does not apply");
            }
            assert_eq!(got.heat, plain.heat, "{at}: heat");
            assert_eq!(got.fx, plain.fx, "{at}: fx");
            assert_eq!(got.fy, plain.fy, "{at}: fy");
            assert!(
                plain.fx.iter().chain(&plain.heat).any(|v| *v != N::ZERO),
                "{at}"
            );
        }
    }
}

#[test]
fn trimming_changes_nothing_at_any_cell_size_i16f16() {
    trimming_changes_nothing_at_any_cell_size::<I16F16>();
}

#[test]
fn trimming_changes_nothing_at_any_cell_size_i32f32() {
    trimming_changes_nothing_at_any_cell_size::<I32F32>();
}

#[test]
fn grid_equals_brute_force_i16f16() {
    grid_equals_brute_force::<I16F16>();
}

#[test]
fn grid_equals_brute_force_i32f32() {
    grid_equals_brute_force::<I32F32>();
}
