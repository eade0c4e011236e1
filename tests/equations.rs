//! The paper's equations, each against its closed form.

mod common;
use common::*;
use kaen::field::{rankine, FieldView};
use kaen::num::{Real, I16F16, I32F32};
use kaen::particle::interaction::{brute_force, Wanted};
use kaen::rng::Stream;
use kaen::run::radius_law;
use kaen::state::Phase;
use kaen::vortex::life::sample_radius;

fn one_vortex(extra: &str) -> String {
    format!(
        "{}\n[[vortices.scripted]]\nx = 2.0\ny = 2.0\nradius = 0.5\n{extra}\n",
        header(10)
    )
}

/// Eq. (1): solid-body core, v_R on the radius, 1/r tail, perpendicular and signed.
fn rankine_profile<N: Real>(tol: f64) {
    let e = engine::<N>(&one_vortex("v_r = 0.8\nsign = 1"));
    let mut e = e;
    e.step(); // the scripted vortex is born in step 0
    let mut view = FieldView::new();
    view.build(&e.world.vortices);
    let (cx, cy) = (2.0, 2.0);
    let (r_core, v_r) = (0.5, 0.8);
    for r in [0.0, 0.1, 0.25, 0.49, 0.5, 0.51, 1.0, 1.7] {
        for (ux, uy) in [(1.0, 0.0), (0.0, 1.0), (-0.6, 0.8)] {
            let px =
                N::from_decimal(kaen::num::Decimal::parse(&format!("{:.6}", cx + r * ux)).unwrap())
                    .unwrap();
            let py =
                N::from_decimal(kaen::num::Decimal::parse(&format!("{:.6}", cy + r * uy)).unwrap())
                    .unwrap();
            let (vx, vy) = view.velocity_at(px, py, None);
            let (dx, dy) = (px.to_f64() - cx, py.to_f64() - cy);
            let rr = (dx * dx + dy * dy).sqrt();
            let speed = if rr <= r_core {
                v_r * rr / r_core
            } else {
                v_r * r_core / rr
            };
            let (wx, wy) = if rr == 0.0 {
                (0.0, 0.0)
            } else {
                (-dy / rr * speed, dx / rr * speed)
            };
            assert!(
                (vx.to_f64() - wx).abs() < tol && (vy.to_f64() - wy).abs() < tol,
                "{} r={r}: got ({}, {}) want ({wx}, {wy})",
                N::NAME,
                vx.to_f64(),
                vy.to_f64()
            );
            // Perpendicular to the offset, counter-clockwise for sign +1.
            let cross = dx * vy.to_f64() - dy * vx.to_f64();
            assert!(rr == 0.0 || cross > 0.0);
        }
    }
    // At r = R exactly both branches give v_R.
    let (vx, vy) = rankine(
        N::ratio(1, 2),
        N::ZERO,
        N::ratio(1, 4),
        N::ratio(8, 5),
        N::ratio(2, 5),
    );
    assert!((vx.to_f64()).abs() < tol && (vy.to_f64() - 0.8).abs() < tol);
    // Clockwise flips the direction.
    let mut e2 = engine::<N>(&one_vortex("v_r = 0.8\nsign = -1"));
    e2.step();
    let mut v2 = FieldView::new();
    v2.build(&e2.world.vortices);
    let p = N::ratio(23, 10);
    let (a, b) = view.velocity_at(p, N::from_int(2), None);
    let (c, d) = v2.velocity_at(p, N::from_int(2), None);
    assert_eq!((a.neg(), b.neg()), (c, d));
}

#[test]
fn eq1_rankine_i16f16() {
    rankine_profile::<I16F16>(2e-4);
}
#[test]
fn eq1_rankine_i32f32() {
    rankine_profile::<I32F32>(1e-6);
}
#[test]
fn eq1_rankine_f64() {
    rankine_profile::<f64>(1e-6);
}

const LIFE: &str = "v_max = 0.9\ngrowth_time = 0.5\ndecay_speed = 0.4\ndeath_speed = 0.05";

/// Eq. (3): v_R rises by a_c dt a step and is exactly v_max at Tc (25 steps of 0.02).
fn growth<N: Real>() {
    let mut e = engine::<N>(&one_vortex(LIFE));
    e.step();
    let v = &e.world.vortices;
    assert_eq!(v.len(), 1);
    assert_eq!(v.v_r[0], N::ZERO);
    let v_max = v.v_max[0];
    let n = 25;
    let a_c_dt = v_max.to_f64() / n as f64;
    let mut prev = N::ZERO;
    for k in 1..=n {
        e.step();
        let v = &e.world.vortices;
        let got = v.v_r[0];
        assert!((got.sub(prev).to_f64() - a_c_dt).abs() <= 1.01 * N::EPS.to_f64() + 1e-12);
        assert_eq!(v.radius[0].to_f64(), 0.5f64.min(v.radius[0].to_f64()));
        prev = got;
        if k < n {
            assert_eq!(v.phase[0], Phase::Growing);
        }
    }
    assert_eq!(prev, v_max, "v_R reaches v_max exactly at Tc");
    assert_eq!(e.world.vortices.phase[0], Phase::Decaying);
}

#[test]
fn eq3_growth_i16f16() {
    growth::<I16F16>();
}
#[test]
fn eq3_growth_i32f32() {
    growth::<I32F32>();
}
#[test]
fn eq3_growth_f64() {
    growth::<f64>();
}

/// Eq. (4): R grows by v_s dt; v_R R stays at v_max R0 within R * ulp / 2 + ulp.
fn decay<N: Real>() {
    let mut e = engine::<N>(&one_vortex(LIFE));
    for _ in 0..26 {
        e.step();
    }
    let gamma = e.world.vortices.gamma[0];
    let mut r_last = e.world.vortices.radius[0];
    let step = N::ratio(4, 10).mul(e.params.dt);
    let mut steps = 0;
    while !e.world.vortices.is_empty() {
        let v = &e.world.vortices;
        assert_eq!(v.phase[0], Phase::Decaying);
        let (r, vr) = (v.radius[0], v.v_r[0]);
        let bound = r.to_f64() * N::EPS.to_f64() / 2.0 + N::EPS.to_f64() + 1e-12;
        assert!(
            (vr.to_f64() * r.to_f64() - gamma.to_f64()).abs() <= bound,
            "v_R R drifted"
        );
        e.step();
        if let Some(&r_new) = e.world.vortices.radius.first() {
            // R(t+dt) = R(t) + v_s dt: exact in fixed point, to rounding in f64.
            if N::FRAC_BITS < 52 {
                assert_eq!(r_new.sub(r), step);
            } else {
                assert!((r_new.sub(r).to_f64() - step.to_f64()).abs() < 1e-12);
            }
            r_last = r_new;
        }
        steps += 1;
        assert!(steps < 10_000);
    }
    // Death when v_R < death speed: gamma / R < 0.05 after R > 0.9 * 0.5 / 0.05 = 9.
    let r_death = gamma.to_f64() / 0.05;
    assert!(
        (r_last.to_f64() - r_death).abs() <= step.to_f64() + 1e-3,
        "{} vs {r_death}",
        r_last.to_f64()
    );
}

#[test]
fn eq4_decay_i16f16() {
    decay::<I16F16>();
}
#[test]
fn eq4_decay_i32f32() {
    decay::<I32F32>();
}
#[test]
fn eq4_decay_f64() {
    decay::<f64>();
}

/// Eq. (2): 10^4 birth radii from the sampler pass a chi-square test against n ∝ R^p, and
/// the fitted exponent is within 0.1 of the scene's, for several exponents.
fn radius_law_fit<N: Real>() {
    for (p, pn) in [("-2.0", -2.0), ("-1.0", -1.0), ("-3.0", -3.0), ("0.5", 0.5)] {
        let src = format!(
            "{}\n[vortices.random]\nrate = 1.0\nradius_min = 0.05\nradius_max = 0.8\nsize_exponent = {p}\nv_max_min = 0.1\nv_max_max = 0.2\ngrowth_time = 0.1\ndecay_speed = 0.1\ndeath_speed = 0.01\n",
            header(1)
        );
        let params = params::<N>(&src);
        let r = params.random.as_ref().unwrap();
        let mut rng = Stream::new(99, 1);
        let radii: Vec<f64> = (0..10_000)
            .map(|_| sample_radius(r, rng.unit()).to_f64())
            .collect();
        let edges: Vec<f64> = params.radius_edges.iter().map(|e| e.to_f64()).collect();
        let (chi, dof) = radius_law::chi_square(&radii, pn, &edges);
        // 99.9th percentile of chi-square with 11 dof is 31.3.
        assert_eq!(dof, 11);
        assert!(chi < 31.3, "{} p={p}: chi-square {chi}", N::NAME);
        let fit = radius_law::fit_exponent(&radii, 0.05, 0.8).unwrap();
        assert!((fit - pn).abs() < 0.1, "{} p={p}: fit {fit}", N::NAME);
        // And a wrong exponent is rejected: the test can fail.
        let (chi_wrong, _) = radius_law::chi_square(&radii, pn + 1.0, &edges);
        assert!(chi_wrong > 100.0);
    }
}

/// Eq. (2)'s sampler is the inverse of the law's CDF: R(u) = (R_min^q + u (R_max^q -
/// R_min^q))^(1/q) with q = p + 1 (R_min (R_max/R_min)^u for q = 0), at every u of a grid,
/// for exponents on each side of -1 and at it.
fn inverse_cdf<N: Real>(tol: f64) {
    let (lo, hi) = (0.05f64, 0.8f64);
    for (p, pn) in [("-2.0", -2.0), ("-1.0", -1.0), ("0.5", 0.5), ("2.0", 2.0)] {
        let src = format!(
            "{}\n[vortices.random]\nrate = 1.0\nradius_min = {lo}\nradius_max = {hi}\nsize_exponent = {p}\nv_max_min = 0.1\nv_max_max = 0.2\ngrowth_time = 0.1\ndecay_speed = 0.1\ndeath_speed = 0.01\n",
            header(1)
        );
        let params = params::<N>(&src);
        let r = params.random.as_ref().unwrap();
        let q = pn + 1.0;
        for k in 0..=64 {
            let u = N::ratio(k.min(63) * 1024 + if k == 64 { 1023 } else { 0 }, 65536);
            let uf = u.to_f64();
            let want = if q == 0.0 {
                lo * (hi / lo).powf(uf)
            } else {
                (lo.powf(q) + uf * (hi.powf(q) - lo.powf(q))).powf(1.0 / q)
            };
            let got = sample_radius(r, u).to_f64();
            assert!(
                (got - want).abs() <= tol * want,
                "{} p={p} u={uf}: {got} vs {want}",
                N::NAME
            );
        }
    }
}

#[test]
fn eq2_sampler_is_the_inverse_cdf() {
    inverse_cdf::<I16F16>(2e-3);
    inverse_cdf::<I32F32>(1e-6);
    inverse_cdf::<f64>(1e-12);
}

#[test]
fn eq2_birth_radii_follow_the_law_i16f16() {
    radius_law_fit::<I16F16>();
}
#[test]
fn eq2_birth_radii_follow_the_law_i32f32() {
    radius_law_fit::<I32F32>();
}
#[test]
fn eq2_birth_radii_follow_the_law_f64() {
    radius_law_fit::<f64>();
}

/// Eq. (8) for an isolated particle: T_n = T0 α^n, with β ≠ 0 but no neighbour (the source
/// is switched off after its first particle). Fixed formats: within n ulps.
fn cooling<N: Real>() {
    let src = format!(
        "{}\n[particles]\nalpha = 0.9\nbeta = 0.05\nD = 0.1\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\nrate = 1\nT0 = 1.0\n",
        header(40)
    );
    let mut e = engine::<N>(&src);
    assert!(e.plan.has(kaen::step::Pass::Neighbours));
    for n in 1..=30u32 {
        e.step();
        e.params.sources[0].rate = 0;
        let ps = &e.world.particles;
        assert_eq!(ps.len(), 1);
        let want = 0.9f64.powi(n as i32);
        let got = ps.temp[0].to_f64();
        assert!(
            (got - want).abs() <= n as f64 * N::EPS.to_f64() + 1e-12,
            "{} n={n}: {got} vs {want}",
            N::NAME
        );
    }
}

/// Eq. (8) on a motion clock of k = 4 substeps: an isolated particle cools as
/// T_n = T0 (1 - (1-α)/k)^(k n) (the rescaled α, k times a step), and its age still counts
/// scene steps.
fn substep_cooling<N: Real>() {
    let src = format!(
        "substeps = 4\n{}\n[particles]\nalpha = 0.9\nbeta = 0.05\nD = 0.1\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\nrate = 1\nT0 = 1.0\n",
        header(40)
    );
    let mut e = engine::<N>(&src);
    assert_eq!(e.params.motion.substeps, 4);
    for n in 1..=30u32 {
        e.step();
        e.params.sources[0].rate = 0;
        let ps = &e.world.particles;
        assert_eq!(ps.len(), 1);
        assert_eq!(ps.age[0], n);
        let want = (1.0 - 0.1f64 / 4.0).powi(4 * n as i32);
        let got = ps.temp[0].to_f64();
        assert!(
            (got - want).abs() <= 4.0 * n as f64 * N::EPS.to_f64() + 1e-12,
            "{} n={n}: {got} vs {want}",
            N::NAME
        );
    }
}

#[test]
fn eq8_substep_cooling_i16f16() {
    substep_cooling::<I16F16>();
}
#[test]
fn eq8_substep_cooling_f64() {
    substep_cooling::<f64>();
}

#[test]
fn eq8_isolated_cooling_i16f16() {
    cooling::<I16F16>();
}
#[test]
fn eq8_isolated_cooling_i32f32() {
    cooling::<I32F32>();
}
#[test]
fn eq8_isolated_cooling_f64() {
    cooling::<f64>();
}

/// A decay is sign-symmetric: -T0 cools exactly as the mirror of +T0 (fixed multiplication
/// that floors would not give this).
#[test]
fn cooling_is_sign_symmetric() {
    let alpha = I16F16::ratio(9, 10);
    let (mut a, mut b) = (I16F16::ratio(3, 7), I16F16::ratio(-3, 7));
    for _ in 0..500 {
        a = alpha.mul(a);
        b = alpha.mul(b);
        assert_eq!(a, b.neg());
    }
}

/// On a motion clock of k substeps the velocity relaxes towards u + F dt: mirrored inputs
/// give exactly mirrored velocities (the relaxation is a decay of v - target), and the
/// velocity reaches the target as the substeps go on.
#[test]
fn substep_relaxation_is_sign_symmetric() {
    use kaen::particle::motion::{advance, Inputs};
    let src = format!(
        "{}\n[particles]\nalpha = 0.9\nH = 3.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = 1\nT0 = 1.0\n",
        header(1)
    );
    let e = engine::<I16F16>(&src);
    let p = &e.params.p;
    let mut four = e.params.clone();
    four.set_substeps(4).unwrap();
    let clock = four.motion.clone();
    let mut ps = kaen::state::Particles::<I16F16>::new();
    let t = I16F16::ratio(3, 7);
    ps.push(
        0,
        kaen::scene::Kind::Flame,
        I16F16::from_int(2),
        I16F16::from_int(2),
        t,
    );
    ps.push(
        1,
        kaen::scene::Kind::Flame,
        I16F16::from_int(2),
        I16F16::from_int(2),
        t.neg(),
    );
    let (u, w) = (I16F16::ratio(5, 3), I16F16::ratio(-2, 9));
    let fx = [u, u.neg()];
    let fy = [w, w.neg()];
    let inp = Inputs {
        field: Some((&fx[..], &fy[..])),
        sums: None,
        heat: false,
        force: false,
    };
    for _ in 0..200 {
        advance(
            &mut ps,
            p,
            &clock,
            &inp,
            true,
            kaen::num::vector::Kernels::best(),
        );
        assert_eq!(ps.vx[0], ps.vx[1].neg());
        assert_eq!(ps.vy[0], ps.vy[1].neg());
        assert_eq!(ps.temp[0], ps.temp[1].neg());
        assert_eq!(
            ps.x[0].sub(I16F16::from_int(2)),
            I16F16::from_int(2).sub(ps.x[1])
        );
    }
    // Converged to u (the buoyancy H T dt is gone with the cooled T), within a few ulps.
    assert!(
        ps.vx[0].sub(u).abs() <= I16F16::ratio(4, 65536),
        "{:?}",
        ps.vx[0]
    );
}

/// Eq. (11): the forces between two particles are equal and opposite, attraction for S > 0.
fn two_particles<N: Real>() {
    let src = format!(
        "{}\n[particles]\nalpha = 1.0\nS = 2.0\nD1 = 0.2\n[[source]]\nname = \"a\"\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = 1\nT0 = 1.0\n[[source]]\nname = \"b\"\nshape = \"point\"\nx = 2.07\ny = 2.05\nrate = 1\nT0 = 1.0\n",
        header(1)
    );
    let mut e = engine::<N>(&src);
    e.step();
    let ps = &e.world.particles;
    assert_eq!(ps.len(), 2);
    let s = brute_force(
        ps,
        &e.params.p,
        Wanted {
            heat: false,
            force: true,
        },
    );
    assert_eq!(s.fx[0], s.fx[1].neg());
    assert_eq!(s.fy[0], s.fy[1].neg());
    // Attraction: particle 0 is pulled towards particle 1 (up and right).
    assert!(s.fx[0] > N::ZERO && s.fy[0] > N::ZERO);
    // Magnitude against eq. (12): f_0(d) with d = |(0.07, 0.05)|.
    let d = (0.07f64 * 0.07 + 0.05 * 0.05).sqrt();
    let f0 = (1.0 - d * d / 0.04) * (-(d * d) / 0.01).exp();
    let got = (s.fx[0].to_f64().powi(2) + s.fy[0].to_f64().powi(2)).sqrt();
    assert!((got - f0).abs() < 2e-3, "{} {got} vs {f0}", N::NAME);
}

#[test]
fn eq11_forces_equal_and_opposite_i16f16() {
    two_particles::<I16F16>();
}
#[test]
fn eq11_forces_equal_and_opposite_i32f32() {
    two_particles::<I32F32>();
}
#[test]
fn eq11_forces_equal_and_opposite_f64() {
    two_particles::<f64>();
}

/// Eqs. (6), (7), (10): an isolated hot particle in still air gets v = H T dt upwards and
/// moves by the previous step's velocity: y_n = y_0 + Σ_{k<n-1} H T0 α^k dt².
fn rising<N: Real>() {
    let src = format!(
        "{}\n[particles]\nalpha = 0.98\nH = 30.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 0.5\nrate = 1\nT0 = 1.0\n",
        header(40)
    );
    let mut e = engine::<N>(&src);
    let dt = 0.02;
    let mut y = 0.5;
    let mut v = 0.0;
    let mut t = 1.0;
    for _ in 0..30 {
        e.step();
        // closed form of one step: x += v(t) dt; v = H T(t) dt; T = alpha T
        y += v * dt;
        v = 30.0 * t * dt;
        t *= 0.98;
        let ps = &e.world.particles;
        let i = ps.id.iter().position(|&id| id == 0).unwrap();
        assert_eq!(ps.x[i], N::from_int(2), "no sideways drift");
        assert!(
            (ps.y[i].to_f64() - y).abs() < 1e-3,
            "{} y {} vs {y}",
            N::NAME,
            ps.y[i].to_f64()
        );
        assert!(
            (ps.vy[i].to_f64() - v).abs() < 1e-3,
            "{} vy {} vs {v}",
            N::NAME,
            ps.vy[i].to_f64()
        );
    }
}

#[test]
fn eq6_7_10_rising_particle_i16f16() {
    rising::<I16F16>();
}
#[test]
fn eq6_7_10_rising_particle_i32f32() {
    rising::<I32F32>();
}
#[test]
fn eq6_7_10_rising_particle_f64() {
    rising::<f64>();
}

/// The sampler counts a saturation only where the inverse CDF's rounding put a radius
/// outside [R_min, R_max] and it was brought back.
#[test]
fn eq2_sampler_counts_only_the_radii_it_clamps() {
    use kaen::num::sat;
    let src = format!(
        "{}\n[vortices.random]\nrate = 1.0\nradius_min = 0.05\nradius_max = 0.8\nv_max_min = 0.1\nv_max_max = 0.2\ngrowth_time = 0.1\ndecay_speed = 0.1\ndeath_speed = 0.01\n",
        header(1)
    );
    let params = params::<I32F32>(&src);
    let r = params.random.as_ref().unwrap();
    let mut clamped = 0;
    let ((), count) = sat::isolate(|| {
        for k in 0..1000 {
            let got = sample_radius(r, I32F32::ratio(k, 1000));
            clamped += (got == r.c.radius_min || got == r.c.radius_max) as u64;
        }
    });
    assert!(
        count <= clamped,
        "{count} saturations, {clamped} radii at an end"
    );
    assert!(count < 10, "{count}");
}
