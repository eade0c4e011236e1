//! Bit-identical runs: repeated, across thread counts, against committed golden hashes (in
//! debug and release builds alike: CI runs this file in both), and sensitive to the seed.

mod common;
use common::*;
use kaen::num::Numeric;
use kaen::run::hash_only;
use kaen::scene::Scene;

/// Steps per golden hash: enough for vortices, particles and collisions to interact.
const GOLDEN_STEPS: u64 = 120;
const GOLDEN_FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/golden/hashes.txt");

fn scenes() -> Vec<String> {
    experiment_names()
}

/// Scenes whose golden hash is taken at another step. The speed scene grows to 10^5
/// particles: its hash is taken early (about 3*10^4), which keeps the debug-build check in CI
/// short. The moving pot first moves a particle at step 187: its hash is taken after it has
/// crossed the flame, so that its collisions with particles are in the hash (tested below).
const STEPS: &[(&str, u64)] = &[("campfire_100k", 20), ("pot_moving", 260)];

fn golden_scene(name: &str, numeric: Numeric) -> Scene {
    let mut sc = experiment_scene(name);
    let steps = STEPS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or(GOLDEN_STEPS, |s| s.1);
    sc.steps = sc.steps.min(steps);
    sc.numeric = numeric;
    sc
}

fn hash_at(sc: &Scene, threads: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| hash_only(sc).unwrap())
}

/// Every scene in experiments/ has a golden hash for its own format and for I32F32, and
/// matches it. `KAEN_BLESS=1 cargo test --release --test determinism` rewrites the file
/// (never under CI); a commit that changes it must say why.
#[test]
fn golden_hashes_of_every_experiment() {
    let mut lines = Vec::new();
    for name in scenes() {
        let own = experiment_scene(&name).numeric;
        let mut formats = vec![own];
        if own != Numeric::I32F32 {
            formats.push(Numeric::I32F32);
        }
        for f in formats {
            let sc = golden_scene(&name, f);
            lines.push(format!(
                "{name} {} {} {:016x}",
                sc.steps,
                f.name(),
                hash_at(&sc, 2)
            ));
        }
    }
    let got = lines.join("\n") + "\n";
    if std::env::var("KAEN_BLESS").is_ok() && std::env::var("CI").is_err() {
        std::fs::write(GOLDEN_FILE, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(GOLDEN_FILE)
        .expect("data/golden/hashes.txt (bless with KAEN_BLESS=1)");
    assert_eq!(
        got,
        want,
        "golden hashes differ (profile: {})",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        }
    );
}

#[test]
fn repeated_runs_agree_and_thread_counts_agree() {
    for name in ["campfire", "pot"] {
        let sc = golden_scene(name, experiment_scene(name).numeric);
        let one = hash_at(&sc, 1);
        assert_eq!(one, hash_at(&sc, 1), "{name}: two runs differ");
        assert_eq!(one, hash_at(&sc, 2), "{name}: 1 and 2 threads differ");
        assert_eq!(one, hash_at(&sc, 3), "{name}: 1 and 3 threads differ");
    }
}

#[test]
fn every_step_agrees_across_thread_counts() {
    let src = experiment("campfire");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut e = engine::<kaen::num::I16F16>(&src);
            hashes(&mut e, 60)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn another_seed_differs() {
    let mut sc = golden_scene("campfire", Numeric::I16F16);
    let a = hash_at(&sc, 2);
    sc.seed += 1;
    assert_ne!(a, hash_at(&sc, 2));
}

#[test]
fn another_format_differs_but_f64_runs() {
    let a = hash_at(&golden_scene("campfire", Numeric::I16F16), 2);
    let b = hash_at(&golden_scene("campfire", Numeric::I32F32), 2);
    let c = hash_at(&golden_scene("campfire", Numeric::F64), 2);
    assert!(a != b && b != c && a != c);
}

/// pot_moving's golden step comes after its pot has met the flame, so the hash holds the
/// pot's collisions with particles: without the pot the particles differ there, and at
/// step 120 (where the hash was taken before) they do not yet.
#[test]
fn pot_movings_golden_step_holds_the_pots_collisions() {
    use kaen::num::I16F16;
    use kaen::scene::params::Params;
    use kaen::step::Engine;
    let with = golden_scene("pot_moving", Numeric::I16F16);
    let mut without = with.clone();
    without.obstacles.clear();
    let engine = |sc: &Scene| Engine::new(Params::<I16F16>::from_scene(sc).unwrap());
    let (mut a, mut b) = (engine(&with), engine(&without));
    let same = |a: &Engine<I16F16>, b: &Engine<I16F16>| {
        let (p, q) = (&a.world.particles, &b.world.particles);
        p.len() == q.len() && p.x == q.x && p.y == q.y && p.temp == q.temp
    };
    let mut first_apart = None;
    for s in 1..=with.steps {
        a.step();
        b.step();
        if first_apart.is_none() && !same(&a, &b) {
            first_apart = Some(s);
        }
    }
    println!("pot_moving: the pot first changes a particle at step {first_apart:?}");
    let s = first_apart.expect("the pot never touched a particle by the golden step");
    assert!(
        s > GOLDEN_STEPS && s < with.steps,
        "the pot first changes a particle at step {s}"
    );
}
