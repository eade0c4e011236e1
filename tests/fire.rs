//! Fuel regions, the spread of fire, smoke from flames and moving bodies (docs/method.md §4, §6, §7).

mod common;
use common::*;
use kaen::fuel::{heat, CellState, FuelState};
use kaen::num::{Real, I16F16, I32F32};
use kaen::obstacle::inside_any;
use kaen::scene::Kind;
use kaen::step::{Engine, Pass};

/// A fuel region alone (no particles unless `extra` adds them).
fn region(shape: &str, consts: &str, extra: &str) -> String {
    format!(
        "{}\n{extra}\n[[fuel]]\ncell = 0.1\nfuel = 20\nignition = 0.5\n{consts}\n{shape}\n",
        header(50)
    )
}

const BOX: &str = "x_min = 1.0\nx_max = 2.0\ny_min = 1.0\ny_max = 1.3";

/// Eq. (14) on an isolated cell heated by a fixed flux: T' = T + σ q - 4 η T, step by step.
fn isolated_cell<N: Real>() {
    let src = region(
        "mask = [\"#\"]\nx = 1.0\ny = 1.0",
        "C_s = 0.002\nh = 0.01\nlambda = 0.02\nc_v = 2.0\ntemp = 0.1",
        "",
    );
    let e = engine::<N>(&src);
    let p = &e.params.fuels[0];
    let mut s = FuelState::new(p);
    let mut acc = Vec::new();
    let q = N::ratio(3, 2); // Σ T_p of the particles that hit it, every step
                            // σ = C_s/(c_v L²) and η = h dt/(c_v L) as the format holds them.
    let (sigma, eta) = (p.sigma.to_f64(), p.eta.to_f64());
    assert!((sigma - 0.002 / (2.0 * 0.01)).abs() < 1e-4 && (eta - 0.01 * 0.02 / 0.2).abs() < 1e-4);
    // The loss of a cell with four exposed sides is (4 η) T, 4 η exact and rounded once.
    let eta4 = p.eta_sides[4].to_f64();
    assert!((eta4 - 4.0 * 0.01 * 0.02 / 0.2).abs() <= N::EPS.to_f64());
    let mut t = 0.1;
    for k in 0..200 {
        heat::update(p, &mut s, &[q], &mut acc);
        t = t + sigma * q.to_f64() - eta4 * t;
        let got = s.temp[0].to_f64();
        assert!(
            (got - t).abs() <= (k + 2) as f64 * 2.0 * N::EPS.to_f64() + 1e-9,
            "{} step {k}: {got} vs {t}",
            N::NAME
        );
    }
}

#[test]
fn eq14_isolated_cell_i16f16() {
    isolated_cell::<I16F16>();
}
#[test]
fn eq14_isolated_cell_i32f32() {
    isolated_cell::<I32F32>();
}
#[test]
fn eq14_isolated_cell_f64() {
    isolated_cell::<f64>();
}

/// With h = 0 and no particles, conduction conserves the total heat exactly and relaxes to
/// a uniform temperature; an interior cell has all four neighbours.
fn conservation<N: Real>() {
    let src = region(
        "mask = [\"#####\", \"#####\", \"##.##\", \"#####\"]\nx = 1.0\ny = 1.0\nhot = { x_min = 1.0, y_min = 1.0, x_max = 1.2, y_max = 1.2, temp = 0.45 }",
        "C_s = 0.0\nh = 0.0\nlambda = 0.1\nc_v = 1.0",
        "",
    );
    let e = engine::<N>(&src);
    let p = &e.params.fuels[0];
    assert!(
        p.nbr
            .iter()
            .any(|n| n.iter().all(|&j| j != kaen::fuel::NONE)),
        "a cell with four neighbours"
    );
    let mut s = FuelState::new(p);
    let zero = vec![N::ZERO; p.cells.len()];
    let mut acc = Vec::new();
    let total = |s: &FuelState<N>| s.temp.iter().fold(N::ACC_ZERO, |a, &t| N::acc_add(a, t));
    let before = total(&s);
    for _ in 0..3000 {
        heat::update(p, &mut s, &zero, &mut acc);
        assert_eq!(
            format!("{:?}", total(&s)),
            format!("{before:?}"),
            "{}: heat not conserved",
            N::NAME
        );
    }
    let mean = N::acc_finish(before).to_f64() / p.cells.len() as f64;
    for &t in &s.temp {
        assert!(
            (t.to_f64() - mean).abs() < 64.0 * N::EPS.to_f64() + 1e-9,
            "{} not uniform: {} vs {mean}",
            N::NAME,
            t.to_f64()
        );
    }
}

#[test]
fn conduction_conserves_heat_i16f16() {
    conservation::<I16F16>();
}
#[test]
fn conduction_conserves_heat_i32f32() {
    conservation::<I32F32>();
}

#[test]
fn ignition_at_the_first_step_at_or_above_the_ignition_temperature() {
    let src = region(
        "mask = [\"#\"]\nx = 1.0\ny = 1.0",
        "C_s = 0.001\nh = 0.0\nlambda = 0.0\nc_v = 1.0\nemit = 0",
        "",
    );
    let e = engine::<I16F16>(&src);
    let p = &e.params.fuels[0];
    let mut s = FuelState::new(p);
    let mut acc = Vec::new();
    let q = [I16F16::ratio(1, 10)];
    let mut lit = None;
    for k in 0..200 {
        let was = s.state(p, 0);
        heat::update(p, &mut s, &q, &mut acc);
        let now = s.state(p, 0);
        assert_eq!(now == CellState::Burning, s.temp[0] >= p.t_ign);
        if was == CellState::Unburnt && now == CellState::Burning {
            lit = Some(k);
            break;
        }
    }
    assert!(lit.is_some());
}

/// Fuel never goes below zero, a cell that runs out is extinguished and stops being solid.
#[test]
fn fuel_runs_out_and_cells_go_out() {
    let src = region(
        &format!(
            "{BOX}\nhot = {{ x_min = 1.0, y_min = 1.0, x_max = 2.0, y_max = 1.3, temp = 1.0 }}"
        ),
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0\nemit = 3",
        "",
    );
    let mut e = engine::<I16F16>(&src);
    assert!(
        e.plan.has(Pass::FuelEmission)
            && e.plan.has(Pass::FuelHeat)
            && e.plan.has(Pass::Collisions)
    );
    let mut prev: Vec<u32> = e.world.fuels[0].fuel.clone();
    for _ in 0..20 {
        e.step();
        let now = &e.world.fuels[0].fuel;
        // Never below zero (u32 would wrap to a huge value), never up.
        assert!(now.iter().zip(&prev).all(|(n, p)| n <= p && *p - *n <= 3));
        prev = now.clone();
    }
    let f = &e.world.fuels[0];
    let p = &e.params.fuels[0];
    // 20 units at 3 a step: 7 steps for the edge cells, then 7 for the inner row that they
    // exposed (a cell with no exposed side has no air to burn in).
    assert!(f.fuel.iter().all(|&x| x == 0));
    assert!((0..p.cells.len()).all(|i| f.state(p, i) == CellState::Extinguished));
    assert!(!f.solid(p, 0));
    assert_eq!(e.world.next_particle_id, 20 * p.cells.len() as u64);
}

#[test]
fn a_region_with_no_fuel_at_all() {
    let src = region(BOX, "C_s = 0.01\nh = 0.0\nlambda = 0.1\nc_v = 1.0", "")
        .replace("fuel = 20", "fuel = 0");
    let mut e = engine::<I16F16>(&src);
    assert!(!e.plan.has(Pass::FuelEmission));
    for _ in 0..20 {
        e.step();
    }
    assert!(e.world.particles.is_empty());
    assert!(e.world.fuels[0].fuel.iter().all(|&f| f == 0));
}

#[test]
fn a_region_overlapping_an_obstacle_is_refused() {
    let src = region(
        BOX,
        "C_s = 0.01\nh = 0.0\nlambda = 0.1\nc_v = 1.0",
        "[[obstacle]]\nshape = \"circle\"\nx = 2.05\ny = 1.1\nradius = 0.1\n",
    );
    let sc = scene(&src);
    let err = kaen::scene::params::Params::<I16F16>::from_scene(&sc).unwrap_err();
    assert_eq!(err.key, "fuel[0]");
    assert!(err.to_string().contains("overlaps obstacle[0]"), "{err}");
}

#[test]
fn an_unstable_conduction_step_is_refused() {
    let src = region(BOX, "C_s = 0.01\nh = 0.0\nlambda = 1.0\nc_v = 1.0", "");
    let err = kaen::scene::params::Params::<I16F16>::from_scene(&scene(&src)).unwrap_err();
    assert_eq!(err.key, "fuel[0].lambda");
    assert!(err.to_string().contains("unstable"));
}

/// The board scene's front after `steps`, with one constant changed.
fn front(key: &str, value: &str, steps: u64) -> f64 {
    let src = experiment("board");
    let line = src
        .lines()
        .find(|l| l.starts_with(&format!("{key} = ")))
        .unwrap();
    let src = src.replacen(line, &format!("{key} = {value}"), 1);
    let mut e = engine::<I16F16>(&src);
    for _ in 0..steps {
        e.step();
    }
    let f = &e.params.fuels[0];
    let s = &e.world.fuels[0];
    let pose = f.pose_at(e.world.step);
    (0..f.cells.len())
        .filter(|&i| s.state(f, i) != CellState::Unburnt)
        .map(|i| f.centre_world(&pose, i).0.to_f64())
        .fold(0.0, f64::max)
}

/// On the board the front moves faster with larger lambda or C_s and slower with larger c_v.
/// `cargo test --release --test fire front -- --nocapture` prints the speeds (docs/fire.md).
#[test]
fn front_speed_is_monotone_in_lambda_c_s_and_c_v() {
    let steps = 250;
    let t = steps as f64 * 0.02;
    let speed = |k: &str, v: &str| {
        let s = (front(k, v, steps) - 0.7) / t;
        println!("board: {k} = {v}: front speed {s:.3} units/s over {t} s");
        s
    };
    let l: Vec<f64> = ["0.004", "0.01", "0.02"]
        .iter()
        .map(|v| speed("lambda", v))
        .collect();
    let c: Vec<f64> = ["0.0006", "0.0012", "0.0024"]
        .iter()
        .map(|v| speed("C_s", v))
        .collect();
    let v: Vec<f64> = ["0.7", "1.0", "1.5"]
        .iter()
        .map(|x| speed("c_v", x))
        .collect();
    assert!(l[0] <= l[1] && l[1] <= l[2] && l[0] < l[2], "lambda: {l:?}");
    assert!(c[0] <= c[1] && c[1] <= c[2] && c[0] < c[2], "C_s: {c:?}");
    assert!(v[0] >= v[1] && v[1] >= v[2] && v[0] > v[2], "c_v: {v:?}");
}

/// No particle ends a step inside an obstacle or a solid cell; smoke never turns back into
/// flame.
fn invariants<N: Real>(e: &mut Engine<N>, steps: u64) {
    let mut smoke_ids: Vec<u64> = Vec::new();
    for _ in 0..steps {
        e.step();
        let shapes = e.obstacles_at(e.world.step);
        let ps = &e.world.particles;
        for i in 0..ps.len() {
            assert!(
                !inside_any(&shapes, ps.x[i], ps.y[i]),
                "particle {} inside an obstacle at step {}",
                ps.id[i],
                e.world.step
            );
            for (r, f) in e.params.fuels.iter().enumerate() {
                let pose = f.pose_at(e.world.step);
                assert!(
                    !kaen::fuel::collide::inside(f, &e.world.fuels[r], &pose, ps.x[i], ps.y[i]),
                    "particle {} inside a solid cell",
                    ps.id[i]
                );
            }
            if smoke_ids.binary_search(&ps.id[i]).is_ok() {
                assert_eq!(ps.kind[i], Kind::Smoke, "smoke turned back into flame");
            }
        }
        smoke_ids = (0..ps.len())
            .filter(|&i| ps.kind[i] == Kind::Smoke)
            .map(|i| ps.id[i])
            .collect();
        let v = &e.world.vortices;
        for i in 0..v.len() {
            assert!(!inside_any(&shapes, v.x[i], v.y[i]));
        }
    }
}

#[test]
fn nothing_inside_solids_and_smoke_stays_smoke() {
    for name in ["board", "smoky", "pot_moving", "torch"] {
        let mut e = engine::<I16F16>(&experiment(name));
        invariants(&mut e, 200);
    }
}

#[test]
fn flames_make_smoke_only_with_the_key() {
    let with = experiment("smoky");
    let mut e = engine::<I16F16>(&with);
    assert!(e.plan.has(Pass::Smoke));
    for _ in 0..150 {
        e.step();
    }
    assert!(e.world.particles.kind.contains(&Kind::Smoke));
    let line = with.lines().find(|l| l.starts_with("smoke_temp")).unwrap();
    let without = with.replacen(line, "", 1);
    let mut e = engine::<I16F16>(&without);
    assert!(!e.plan.has(Pass::Smoke));
    for _ in 0..150 {
        e.step();
    }
    assert!(e.world.particles.kind.iter().all(|k| *k == Kind::Flame));
}

/// A region that does not move gives the same bits as one on a path that stays put.
#[test]
fn a_still_region_is_the_grid_form() {
    let still = experiment("board");
    // Pinned at exactly the rest pose (which L rounded to the format sets).
    let rest = engine::<I16F16>(&still).params.fuels[0].rest;
    let (x, y) = (rest.x.to_f64(), rest.y.to_f64());
    let pinned = still.replacen(
        "hot = {",
        &format!("path = [{{ time = 0.0, x = {x}, y = {y}, angle = 0.0 }}, {{ time = 20.0, x = {x}, y = {y}, angle = 0.0 }}]\nhot = {{"),
        1,
    );
    let mut a = engine::<I16F16>(&still);
    let mut b = engine::<I16F16>(&pinned);
    assert!(b.params.fuels[0].moves());
    assert_eq!(hashes(&mut a, 80), hashes(&mut b, 80));
}

/// A moving region keeps its edges: neighbouring cells stay one cell apart (to rounding) in
/// every pose along a path with rotation.
#[test]
fn a_moving_region_keeps_its_edges() {
    let e = engine::<I32F32>(&experiment("torch"));
    let f = &e.params.fuels[0];
    assert!(f.moves());
    let l = f.l.to_f64();
    for step in (0..e.params.steps).step_by(37) {
        let pose = f.pose_at(step);
        for i in 0..f.cells.len() {
            let (xi, yi) = f.centre_world(&pose, i);
            for &j in &f.nbr[i] {
                if j != kaen::fuel::NONE {
                    let (xj, yj) = f.centre_world(&pose, j as usize);
                    let d = ((xi.to_f64() - xj.to_f64()).powi(2)
                        + (yi.to_f64() - yj.to_f64()).powi(2))
                    .sqrt();
                    assert!((d - l).abs() < 1e-6, "step {step}: edge {i}-{j} is {d}");
                }
            }
        }
    }
}

fn sweep_scene(speed_keys: &str) -> String {
    format!(
        "{}\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"box\"\nx_min = 1.8\nx_max = 2.2\ny_min = 1.8\ny_max = 2.2\nrate = 20\nT0 = 1.0\n[[obstacle]]\nshape = \"box\"\nx_min = 0.2\nx_max = 0.4\ny_min = 1.5\ny_max = 2.5\npath = {speed_keys}\n",
        header(60)
    )
}

/// A moving obstacle sweeping over a source, slow and fast (0.3 units a step, many times the
/// particles' spacing): nothing ends inside it and nothing tunnels through it.
#[test]
fn moving_obstacles_push_particles_without_tunnelling() {
    for keys in [
        "[{ time = 0.0, x = 0.3, y = 2.0 }, { time = 1.0, x = 3.7, y = 2.0 }]",
        "[{ time = 0.0, x = 0.3, y = 2.0 }, { time = 0.2, x = 3.7, y = 2.0 }]",
    ] {
        let mut e = engine::<I16F16>(&sweep_scene(keys));
        assert!(e.plan.has(Pass::Collisions));
        let edges = |e: &Engine<I16F16>| match e.obstacles_at(e.world.step)[0] {
            kaen::obstacle::Shape::Box { x0, x1, .. } => (x0, x1),
            _ => unreachable!(),
        };
        let mut tunnelled = 0;
        let mut swept = 0;
        for _ in 0..30 {
            // Particles ahead of the obstacle (right of it) before the step ...
            let (_, x1) = edges(&e);
            let ahead: Vec<u64> = (0..e.world.particles.len())
                .filter(|&i| e.world.particles.x[i] >= x1)
                .map(|i| e.world.particles.id[i])
                .collect();
            e.step();
            let shapes = e.obstacles_at(e.world.step);
            let (x0, _) = edges(&e);
            let ps = &e.world.particles;
            for i in 0..ps.len() {
                assert!(!inside_any(&shapes, ps.x[i], ps.y[i]));
                // ... are never behind it (left of it) after the step.
                if ahead.binary_search(&ps.id[i]).is_ok() {
                    swept += (ps.vx[i] > I16F16::ZERO) as u32;
                    tunnelled += (ps.x[i] <= x0) as u32;
                }
            }
        }
        assert!(swept > 0, "{keys}: the obstacle pushed nothing");
        let max_behind = tunnelled;
        assert_eq!(
            max_behind, 0,
            "{keys}: particles tunnelled through the obstacle"
        );
    }
}

/// Shapes from rows of characters and from an image in data/ give the same cells.
#[test]
fn masks_from_rows_and_from_an_image() {
    let rows = region(
        "mask = [\"............\", \"..########..\", \"##########..\", \"....########\"]\nx = 1.0\ny = 1.0",
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0",
        "",
    );
    let image = region(
        "image = \"data/masks/logs.png\"\nx = 1.0\ny = 1.0",
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0",
        "",
    );
    let a = engine::<I16F16>(&rows);
    let b = engine::<I16F16>(&image);
    assert_eq!(a.params.fuels[0].cells.len(), 8 + 10 + 8);
    assert_eq!(a.params.fuels[0].cells, b.params.fuels[0].cells);
    // The bottom row is the last one written: cell (0, 0) is empty, (4, 0) is fuel.
    assert!(
        a.params.fuels[0].cells.contains(&(4, 0)) && !a.params.fuels[0].cells.contains(&(0, 0))
    );
    let missing = region(
        "image = \"data/masks/none.png\"\nx = 1.0\ny = 1.0",
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0",
        "",
    );
    let err = kaen::scene::load_str("t.toml", &missing).unwrap_err();
    assert_eq!(err.key, "fuel[0].image");
}

/// A source on a path emits where the path is at that step (linear between keyframes).
#[test]
fn a_source_follows_its_path() {
    let src = format!(
        "{}\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"point\"\nx = 1.0\ny = 1.0\nrate = 1\nT0 = 1.0\npath = [{{ time = 0.0, x = 1.0, y = 1.0 }}, {{ time = 1.0, x = 3.0, y = 2.0 }}]\n",
        header(60)
    );
    let mut e = engine::<I16F16>(&src);
    for _ in 0..60 {
        e.step();
    }
    let ps = &e.world.particles;
    // Particle k was born in step k (never moving: no field, no buoyancy).
    for (k, want) in [
        (0usize, (1.0, 1.0)),
        (25, (2.0, 1.5)),
        (50, (3.0, 2.0)),
        (59, (3.0, 2.0)),
    ] {
        let i = ps.id.iter().position(|&id| id == k as u64).unwrap();
        assert!(
            (ps.x[i].to_f64() - want.0).abs() < 1e-3 && (ps.y[i].to_f64() - want.1).abs() < 1e-3,
            "particle {k}"
        );
    }
}

/// Rule (4): a burning cell emits `emit` flame particles a step at T0, each one unit of its
/// fuel, 1/32 of a cell outside one of its exposed sides; a cell with no exposed side (the
/// centre of a 3 x 3 block) emits none.
fn cell_emission<N: Real>() {
    let src = region(
        "mask = [\"###\", \"###\", \"###\"]\nx = 1.0\ny = 1.0\nhot = { x_min = 1.0, y_min = 1.0, x_max = 1.375, y_max = 1.375, temp = 1.0 }",
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0\nemit = 2\nT0 = 1.5",
        "",
    )
    .replace("cell = 0.1", "cell = 0.125");
    let mut e = engine::<N>(&src);
    let r = e.step();
    assert_eq!(
        r.particle_births,
        16,
        "{}: 8 cells with air, 2 each",
        N::NAME
    );
    let f = &e.world.fuels[0];
    let p = &e.params.fuels[0];
    let kept = (0..p.cells.len()).filter(|&i| f.fuel[i] == 20).count();
    assert_eq!(kept, 1, "the enclosed cell keeps its fuel");
    assert_eq!(f.fuel.iter().filter(|&&x| x == 18).count(), 8);
    let (lo, hi, out) = (1.0, 1.375, 0.125 / 32.0);
    let ps = &e.world.particles;
    assert_eq!(
        ps.id,
        (0..16).collect::<Vec<u64>>(),
        "ids in order of birth"
    );
    assert_eq!(e.world.next_particle_id, 16);
    for i in 0..ps.len() {
        let (x, y) = (ps.x[i].to_f64(), ps.y[i].to_f64());
        let on = |v: f64| (lo..hi).contains(&v);
        let at = |v: f64, w: f64| (v - w).abs() < 1e-4;
        let side = (at(x, lo - out) || at(x, hi + out)) && on(y)
            || (at(y, lo - out) || at(y, hi + out)) && on(x);
        assert!(side, "{}: ({x}, {y}) is not just outside a side", N::NAME);
        assert_eq!((ps.kind[i], ps.temp[i].to_f64()), (Kind::Flame, 1.5));
    }
}

#[test]
fn burning_cells_emit_just_outside_their_exposed_sides() {
    cell_emission::<I16F16>();
    cell_emission::<I32F32>();
}

/// A region of cells of 1/8 from (1, 1) in the shape of `mask` that neither heats, loses
/// nor conducts (for the geometry of collisions).
fn inert_eighths(mask: &str) -> String {
    region(
        &format!("mask = {mask}\nx = 1.0\ny = 1.0"),
        "C_s = 0.0\nh = 0.0\nlambda = 0.0\nc_v = 1.0",
        "",
    )
    .replace("cell = 0.1", "cell = 0.125")
}

/// A point inside a solid cell is mirrored out through the cell's nearest exposed side and
/// its velocity into that side reversed; a side shared with another solid cell is never the
/// way out; a cell solid on all four sides sends the point back where it started.
fn cell_collision<N: Real>() {
    use kaen::fuel::collide::{collide, Hit};
    // Cells of 1/8 from (1, 1): a row of three, and a plus around (1.25, 1.25).
    let src = inert_eighths("[\".#.\", \"###\", \".#.\"]");
    let e = engine::<N>(&src);
    let (p, s) = (&e.params.fuels[0], &e.world.fuels[0]);
    let pose = p.pose_at(0);
    let q = |v: f64| N::ratio((v * 4096.0) as i64, 4096);
    let hit = |x: f64, y: f64, v: (f64, f64), prev: (f64, f64)| {
        let (mut px, mut py, mut vx, mut vy) = (q(x), q(y), q(v.0), q(v.1));
        let h = collide(
            p,
            s,
            &pose,
            &pose,
            &mut px,
            &mut py,
            Some((&mut vx, &mut vy)),
            (q(prev.0), q(prev.1)),
            N::ratio(1, 50),
        );
        (h, (px.to_f64(), py.to_f64()), (vx.to_f64(), vy.to_f64()))
    };
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-3 && (a.1 - b.1).abs() < 1e-3;
    // The left arm (cell [1, 1.125] x [1.125, 1.25]), 1/32 in from its left side: out by
    // the left side, the penetration mirrored, vx reversed.
    let (h, at, v) = hit(1.03125, 1.1875, (1.0, 0.5), (0.9, 1.1875));
    assert!(matches!(h, Hit::Cell(_)), "{}", N::NAME);
    assert!(close(at, (0.96875, 1.1875)), "{}: {at:?}", N::NAME);
    assert!(close(v, (-1.0, 0.5)), "{}: {v:?}", N::NAME);
    // The same arm, nearer its right side: that side touches the centre cell (solid), so
    // the way out is the nearest exposed one, the top (1/16 away) or bottom.
    let (_, at, v) = hit(1.109375, 1.1875, (1.0, 0.5), (1.109375, 1.3));
    assert!(
        close(at, (1.109375, 1.3125)) || close(at, (1.109375, 1.0625)),
        "{}: {at:?}",
        N::NAME
    );
    assert!(at.0 < 1.125, "not into the centre cell");
    assert!((v.0 - 1.0).abs() < 1e-3, "vx kept: {v:?}");
    // The centre cell is solid on all four sides: back to where the point was.
    let (h, at, _) = hit(1.1875, 1.1875, (0.0, 0.0), (1.1875, 1.4));
    assert!(matches!(h, Hit::Cell(_)));
    assert!(close(at, (1.1875, 1.4)), "{}: {at:?}", N::NAME);
    // ... or, if that is inside too, trapped.
    let (h, _, _) = hit(1.1875, 1.1875, (0.0, 0.0), (1.19, 1.19));
    assert_eq!(h, Hit::Trapped);
    // Outside every cell: clear, untouched.
    let (h, at, _) = hit(1.0625, 1.0625, (1.0, 0.0), (1.0, 1.0625));
    assert_eq!((h, at), (Hit::Clear, (1.0625, 1.0625)));
}

#[test]
fn a_point_in_a_solid_cell_leaves_by_its_nearest_exposed_side() {
    cell_collision::<I16F16>();
    cell_collision::<I32F32>();
}

/// `collide` on a lone cell of 1/8 at (1, 1), at rest or `moved` by (dx, dy) in the step, the
/// point at `at` with velocity v: the hit, where it ends and its velocity.
fn lone_cell_hit<N: Real>(
    moved: Option<(f64, f64)>,
    at: (f64, f64),
    v: (f64, f64),
) -> (kaen::fuel::collide::Hit, (f64, f64), (f64, f64)) {
    use kaen::fuel::collide::collide;
    let src = inert_eighths("[\"#\"]");
    let e = engine::<N>(&src);
    let (p, s) = (&e.params.fuels[0], &e.world.fuels[0]);
    let q = |v: f64| N::ratio((v * 4096.0).round() as i64, 4096);
    let old = p.pose_at(0);
    // The region moved by (dx, dy) in the step (of 1/50), or stayed.
    let new = moved.map_or(old, |(dx, dy)| kaen::fuel::geometry::Pose {
        x: old.x.add(q(dx)),
        y: old.y.add(q(dy)),
        ..old
    });
    let (mut px, mut py, mut vx, mut vy) = (q(at.0), q(at.1), q(v.0), q(v.1));
    let prev = (q(0.5), q(0.5));
    let h = collide(
        p,
        s,
        &old,
        &new,
        &mut px,
        &mut py,
        Some((&mut vx, &mut vy)),
        prev,
        N::ratio(1, 50),
    );
    (h, (px.to_f64(), py.to_f64()), (vx.to_f64(), vy.to_f64()))
}

/// Out through each of a lone cell's four sides: the point mirrored through the nearest
/// side, the velocity's component into that side reversed and the other kept; a component
/// already leaving by that side is kept; at equal depths the first side of -x, +x, -y, +y
/// is the way out.
fn lone_cell_sides<N: Real>() {
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4;
    // (point 1/32 inside a side, where it is mirrored to, the component into the side).
    let sides = [
        ((1.03125, 1.0625), (0.96875, 1.0625), (1.0, 0.0)),
        ((1.09375, 1.0625), (1.15625, 1.0625), (-1.0, 0.0)),
        ((1.0625, 1.03125), (1.0625, 0.96875), (0.0, 1.0)),
        ((1.0625, 1.09375), (1.0625, 1.15625), (0.0, -1.0)),
    ];
    for (d, &(at, out, into)) in sides.iter().enumerate() {
        // The other axis' component, which the side keeps.
        let along = (into.1.abs() * 0.25, into.0.abs() * 0.375);
        let v = (into.0 + along.0, into.1 + along.1);
        let (h, p, w) = lone_cell_hit::<N>(None, at, v);
        assert!(
            matches!(h, kaen::fuel::collide::Hit::Cell(0)),
            "{}: side {d}",
            N::NAME
        );
        assert!(close(p, out), "{}: side {d}: {p:?}", N::NAME);
        let reflected = (v.0 - 2.0 * into.0, v.1 - 2.0 * into.1);
        assert!(
            close(w, reflected),
            "{}: side {d}: {w:?} for {v:?}",
            N::NAME
        );
        // Leaving by that side already: kept.
        let leaving = (-into.0 + along.0, -into.1 + along.1);
        let (_, _, w) = lone_cell_hit::<N>(None, at, leaving);
        assert!(
            close(w, leaving),
            "{}: side {d}: {w:?} for {leaving:?}",
            N::NAME
        );
    }
    // 1/32 from the left side and from the bottom alike: out by the left one.
    let (_, p, _) = lone_cell_hit::<N>(None, (1.03125, 1.03125), (0.0, 0.0));
    assert!(close(p, (0.96875, 1.03125)), "{}: {p:?}", N::NAME);
    // 1/32 from the top and from the right alike: out by the right one.
    let (_, p, _) = lone_cell_hit::<N>(None, (1.09375, 1.09375), (0.0, 0.0));
    assert!(close(p, (1.15625, 1.09375)), "{}: {p:?}", N::NAME);
}

/// A region moving at u: the velocity is reflected relative to the region's material point,
/// v' = u + R(v - u), so a particle at rest struck by the side moving into it leaves at 2 u,
/// and one the side moves away from is left as it is.
fn moving_cell_sides<N: Real>() {
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 2e-4 && (a.1 - b.1).abs() < 2e-4;
    // Moved by 1/128 (exact in every format) in a step of dt: u = 1/128 / dt, with dt as the
    // format holds 1/50.
    let d = 0.0078125;
    let u = d / N::ratio(1, 50).to_f64();
    let moved = Some((d, 0.0));
    // 1/32 inside the right side (which moves into the particle): 2 u - v.
    let (_, _, w) = lone_cell_hit::<N>(moved, (1.09375 + d, 1.0625), (0.0, 0.25));
    assert!(close(w, (2.0 * u, 0.25)), "{}: {w:?}", N::NAME);
    // 1/32 inside the left side (which moves away from it): kept.
    let (_, _, w) = lone_cell_hit::<N>(moved, (1.03125 + d, 1.0625), (0.0, 0.25));
    assert!(close(w, (0.0, 0.25)), "{}: {w:?}", N::NAME);
    // Faster than the side and into it: reflected in the side's frame, 2 u - v.
    let (_, _, w) = lone_cell_hit::<N>(moved, (1.03125 + d, 1.0625), (1.5, 0.0));
    assert!(close(w, (2.0 * u - 1.5, 0.0)), "{}: {w:?}", N::NAME);
    // Moving in +y: the top side strikes a particle at rest, the bottom one leaves it.
    let moved = Some((0.0, d));
    let (_, _, w) = lone_cell_hit::<N>(moved, (1.0625, 1.09375 + d), (0.25, 0.0));
    assert!(close(w, (0.25, 2.0 * u)), "{}: {w:?}", N::NAME);
    let (_, _, w) = lone_cell_hit::<N>(moved, (1.0625, 1.03125 + d), (0.25, 0.0));
    assert!(close(w, (0.25, 0.0)), "{}: {w:?}", N::NAME);
}

/// A lone cell of 1/8 holds the grid points strictly inside its square: none on a side,
/// none beyond one.
fn lone_cell_points<N: Real>() {
    use kaen::fuel::NONE;
    let src = inert_eighths("[\"#\"]");
    let e = engine::<N>(&src);
    let p = &e.params.fuels[0];
    let g = |v: f64| N::ratio((v * 64.0) as i64, 64);
    let at = |x: f64, y: f64| p.cell_at(g(x), g(y));
    assert_eq!(at(0.0625, 0.0625), 0, "{}", N::NAME);
    assert_eq!(at(0.015625, 0.109375), 0, "{}", N::NAME);
    for (x, y) in [
        (0.0, 0.0625),
        (0.0625, 0.0),
        (0.125, 0.0625),
        (0.0625, 0.125),
    ] {
        assert_eq!(at(x, y), NONE, "{}: ({x}, {y}) is on a side", N::NAME);
    }
    for (x, y) in [
        (-0.0625, 0.0625),
        (0.0625, -0.0625),
        (0.1875, 0.0625),
        (0.0625, 0.1875),
    ] {
        assert_eq!(at(x, y), NONE, "{}: ({x}, {y}) is outside", N::NAME);
    }
}

#[test]
fn a_lone_cell_reflects_the_velocity_into_the_side_it_leaves_by() {
    lone_cell_points::<I16F16>();
    lone_cell_points::<I32F32>();
    lone_cell_sides::<I16F16>();
    lone_cell_sides::<I32F32>();
    moving_cell_sides::<I16F16>();
    moving_cell_sides::<I32F32>();
}
