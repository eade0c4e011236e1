//! Hard cases stay numerically stable: bounded, finite state, and saturations counted in the
//! run's summary where they happen. Plus the obstacle invariant.

mod common;
use common::*;
use kaen::num::{Real, I16F16, I32F32};
use kaen::obstacle::inside_any;
use kaen::run::{run, RunOpts};
use kaen::scene::params::Params;
use kaen::step::Engine;

fn bounded<N: Real>(e: &Engine<N>) {
    let ps = &e.world.particles;
    let lim = N::MAX.to_f64();
    for i in 0..ps.len() {
        for v in [ps.x[i], ps.y[i], ps.vx[i], ps.vy[i], ps.temp[i]] {
            let f = v.to_f64();
            assert!(
                f.is_finite() && f.abs() <= lim,
                "{} unbounded: {f}",
                N::NAME
            );
        }
        assert!(ps.x[i] >= N::ZERO && ps.x[i] <= e.params.domain.width);
        assert!(ps.y[i] >= N::ZERO && ps.y[i] <= e.params.domain.height);
    }
    let v = &e.world.vortices;
    for i in 0..v.len() {
        for x in [v.x[i], v.y[i], v.radius[i], v.v_r[i], v.gamma[i]] {
            assert!(x.to_f64().is_finite() && x.to_f64().abs() <= lim);
        }
    }
}

/// Runs the scene through the runner and returns its summary.
fn summary_of(src: &str, tag: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("kaen-test-{tag}-{}", std::process::id()));
    let sc = scene(src);
    let r = run(
        &sc,
        &RunOpts {
            out: dir.clone(),
            progress: false,
            force: false,
            ..RunOpts::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let per_step = std::fs::read_to_string(dir.join("saturations.csv")).unwrap();
    let stats = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(s["saturations"].as_u64(), Some(r.saturations));
    // The split by pass adds up to the total, and so do saturations.csv's rows and
    // stats.csv's column.
    let by_pass: u64 = s["saturations_by_pass"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(by_pass, r.saturations);
    assert!(per_step.starts_with("step,pass,saturations\n"));
    let rows: u64 = per_step
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(rows, r.saturations);
    let col: u64 = stats
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(12).unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(col, r.saturations);
    s
}

#[test]
fn particle_exactly_at_a_vortex_centre() {
    let src = format!(
        "{}\n[[vortices.scripted]]\nx = 2.0\ny = 2.0\nradius = 0.3\nv_r = 1.5\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = 1\nT0 = 1.0\n",
        header(50)
    );
    fn go<N: Real>(src: &str) {
        let mut e = engine::<N>(src);
        e.step();
        e.step();
        let ps = &e.world.particles;
        // The field is zero at the centre: the first particle has not moved.
        assert_eq!((ps.vx[0], ps.vy[0]), (N::ZERO, N::ZERO));
        assert_eq!((ps.x[0], ps.y[0]), (N::from_int(2), N::from_int(2)));
        for _ in 0..48 {
            e.step();
            bounded(&e);
        }
        assert_eq!(e.saturations, 0);
    }
    go::<I16F16>(&src);
    go::<I32F32>(&src);
    go::<f64>(&src);
}

fn pile(alpha: &str, beta: &str, h: &str, rate: u32, steps: u64) -> String {
    format!(
        "{}\n[particles]\nalpha = {alpha}\nbeta = {beta}\nD = 0.1\nH = {h}\nS = 1.0\nD1 = 0.1\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = {rate}\nT0 = 1.0\n",
        header(steps)
    )
}

#[test]
fn a_thousand_particles_on_one_point() {
    let src = pile("0.95", "0.01", "0.0", 1000, 6);
    fn go<N: Real>(src: &str) -> u64 {
        let mut e = engine::<N>(src);
        for _ in 0..30 {
            e.step();
            // One burst of a thousand, then none.
            e.params.sources[0].rate = 0;
            bounded(&e);
        }
        assert_eq!(e.world.particles.len(), 1000);
        // Coincident particles exert no force on each other (no direction): still no drift.
        assert!(e.world.particles.x.iter().all(|x| *x == N::from_int(2)));
        e.saturations
    }
    assert!(go::<I16F16>(&src) > 0, "I16F16 saturates the temperatures");
    go::<I32F32>(&src);
    go::<f64>(&src);
    let s = summary_of(&src, "pile");
    assert!(s["saturations"].as_u64().unwrap() > 0);
}

#[test]
fn runaway_heating_saturates_and_is_counted() {
    // alpha + beta * sum(g) > 1: every step multiplies temperatures.
    let src = pile("1.0", "0.5", "1.0", 20, 30);
    fn go<N: Real>(src: &str) {
        let mut e = engine::<N>(src);
        for _ in 0..30 {
            e.step();
            bounded(&e);
        }
        assert!(e.saturations > 0, "{}", N::NAME);
        let tmax = e.world.particles.temp.iter().cloned().fold(N::ZERO, N::max);
        assert_eq!(
            tmax,
            N::MAX,
            "{} temperatures saturate at the format's maximum",
            N::NAME
        );
    }
    go::<I16F16>(&src);
    go::<I32F32>(&src);
    go::<f64>(&src);
    let s = summary_of(&src, "runaway");
    assert!(s["saturations"].as_u64().unwrap() > 0);
    // The heat of eq. (8) is what runs away: the motion pass saturates.
    assert!(
        s["saturations_by_pass"]["particle-motion"]
            .as_u64()
            .unwrap()
            > 0
    );
}

#[test]
fn a_vortex_whose_radius_grows_beyond_the_domain() {
    let src = format!(
        "{}\n[[vortices.scripted]]\nx = 2.0\ny = 2.0\nradius = 0.5\nv_max = 1.0\ngrowth_time = 0.1\ndecay_speed = 40.0\ndeath_speed = 0.0001\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"box\"\nx_min = 0.5\nx_max = 3.5\ny_min = 0.5\ny_max = 3.5\nrate = 20\nT0 = 1.0\n",
        header(400)
    );
    fn go<N: Real>(src: &str) -> N {
        let mut e = engine::<N>(src);
        let mut r_max = N::ZERO;
        for _ in 0..400 {
            e.step();
            bounded(&e);
            if let Some(&r) = e.world.vortices.radius.first() {
                r_max = r_max.max(r);
            }
        }
        r_max
    }
    // 400 steps of 0.8 grow R to about 320, far beyond the 4 x 4 domain.
    assert!(go::<I16F16>(&src).to_f64() > 100.0);
    assert!(go::<I32F32>(&src).to_f64() > 100.0);
    assert!(go::<f64>(&src) > 100.0);
    summary_of(&src, "bigvortex");
}

fn dt_scene(dt: &str) -> String {
    format!(
        "steps = 50\ndt = {dt}\nseed = 1\n[domain]\nwidth = 4.0\nheight = 4.0\n[vortices.random]\nrate = 20.0\nradius_min = 0.05\nradius_max = 0.5\nv_max_min = 0.2\nv_max_max = 0.8\ngrowth_time = 1.0\ndecay_speed = 0.2\ndeath_speed = 0.05\n[particles]\nalpha = 0.95\nbeta = 0.01\nD = 0.1\nH = 10.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\njitter = 0.05\nrate = 10\nT0 = 1.0\n"
    )
}

#[test]
fn the_largest_and_smallest_meaningful_dt() {
    // I16F16: 64 units in the last place = 2^-10.
    let small = dt_scene("0.0009765625");
    let big = dt_scene("1.0");
    for src in [&small, &big] {
        let mut e = engine::<I16F16>(src);
        for _ in 0..50 {
            e.step();
            bounded(&e);
        }
        let mut e = engine::<I32F32>(src);
        for _ in 0..50 {
            e.step();
            bounded(&e);
        }
    }
    // Below the smallest: refused by the format, naming the key and line.
    let sc = scene(&dt_scene("0.0009"));
    let err = Params::<I16F16>::from_scene(&sc).unwrap_err();
    assert_eq!((err.key.as_str(), err.line), ("dt", 2));
    assert!(err.to_string().contains("smallest step I16F16"));
    // ... but fine for a wider format.
    assert!(Params::<I32F32>::from_scene(&sc).is_ok());
    // Above the largest: refused at load.
    let err = kaen::scene::load_str("t.toml", &dt_scene("1.5")).unwrap_err();
    assert_eq!(err.key, "dt");
}

/// No particle or vortex centre ends a step inside an obstacle, for static obstacles in a
/// turbulent flow, a source inside an obstacle, and overlapping obstacles.
fn obstacle_invariant<N: Real>(src: &str, steps: u64) {
    let mut e = engine::<N>(src);
    let mut seen = 0;
    for _ in 0..steps {
        e.step();
        let ps = &e.world.particles;
        for i in 0..ps.len() {
            assert!(
                !inside_any(&e.params.obstacles, ps.x[i], ps.y[i]),
                "{} particle {} inside at step {}",
                N::NAME,
                ps.id[i],
                e.world.step
            );
        }
        let v = &e.world.vortices;
        for i in 0..v.len() {
            assert!(
                !inside_any(&e.params.obstacles, v.x[i], v.y[i]),
                "vortex inside"
            );
        }
        seen += ps.len();
    }
    assert!(seen > 0);
}

#[test]
fn nothing_ends_a_step_inside_an_obstacle() {
    let pot = experiment("pot");
    obstacle_invariant::<I16F16>(&pot, 300);
    obstacle_invariant::<I32F32>(&pot, 150);
    obstacle_invariant::<f64>(&pot, 150);
    let chimney = experiment("chimney");
    obstacle_invariant::<I16F16>(&chimney, 200);
    // A source inside an obstacle, overlapping a second one.
    let trapped = format!(
        "{}\n[particles]\nalpha = 0.99\nH = 20.0\n[[source]]\nshape = \"box\"\nx_min = 1.5\nx_max = 2.5\ny_min = 1.5\ny_max = 2.5\nrate = 30\nT0 = 1.0\n[[obstacle]]\nshape = \"circle\"\nx = 2.0\ny = 2.0\nradius = 0.4\n[[obstacle]]\nshape = \"box\"\nx_min = 1.9\nx_max = 2.6\ny_min = 1.9\ny_max = 2.3\n",
        header(100)
    );
    obstacle_invariant::<I16F16>(&trapped, 100);
    obstacle_invariant::<f64>(&trapped, 100);
}

#[test]
fn a_particle_bounces_elastically_off_a_box() {
    // Wind blows a particle into a wall: its normal velocity is reversed, the tangential kept.
    let src = format!(
        "{}\n[wind]\nvx = 1.0\nvy = 0.5\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\nrate = 1\nT0 = 1.0\n[[obstacle]]\nshape = \"box\"\nx_min = 2.05\nx_max = 3.0\ny_min = 0.0\ny_max = 4.0\n",
        header(10)
    );
    let mut e = engine::<I16F16>(&src);
    let mut bounced = false;
    for _ in 0..10 {
        e.step();
        e.params.sources[0].rate = 0;
        let ps = &e.world.particles;
        if ps.vx[0] < I16F16::ZERO {
            bounced = true;
            assert_eq!(ps.vx[0], I16F16::ONE.neg());
            assert_eq!(ps.vy[0], I16F16::ratio(1, 2));
            assert!(ps.x[0] <= I16F16::ratio(205, 100));
            break;
        }
    }
    assert!(bounced);
}
