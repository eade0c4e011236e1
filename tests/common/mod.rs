#![allow(dead_code)]
//! Helpers shared by the integration tests.

use kaen::num::Real;
use kaen::scene::params::Params;
use kaen::scene::{self, Scene};
use kaen::step::{Engine, Plan};

pub fn scene(src: &str) -> Scene {
    scene::load_str("test.toml", src).unwrap_or_else(|e| panic!("{e}"))
}

pub fn params<N: Real>(src: &str) -> Params<N> {
    Params::<N>::from_scene(&scene(src)).unwrap_or_else(|e| panic!("{e}"))
}

pub fn engine<N: Real>(src: &str) -> Engine<N> {
    Engine::new(params::<N>(src))
}

pub fn engine_all_passes<N: Real>(src: &str) -> Engine<N> {
    let p = params::<N>(src);
    let plan = Plan::everything(&p);
    Engine::with_plan(p, plan)
}

/// Runs `steps` steps and returns the hash after each.
pub fn hashes<N: Real>(e: &mut Engine<N>, steps: u64) -> Vec<u64> {
    (0..steps)
        .map(|_| {
            e.step();
            e.world.hash()
        })
        .collect()
}

/// The minimal scene header: domain, dt, steps.
pub fn header(steps: u64) -> String {
    format!("steps = {steps}\ndt = 0.02\nseed = 1\n[domain]\nwidth = 4.0\nheight = 4.0\n")
}

pub fn experiment(name: &str) -> String {
    let path = format!("{}/experiments/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

pub fn experiment_scene(name: &str) -> Scene {
    let path = format!("{}/experiments/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    scene::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The scenes of experiments/ (not the studies' ladder files, accuracy.toml and
/// scaling.toml), sorted.
pub fn experiment_names() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            (p.extension()? == "toml" && stem != "accuracy" && stem != "scaling").then_some(stem)
        })
        .collect();
    names.sort();
    names
}

/// The text of a CSV up to its last newline. A killed run may leave a torn last row after
/// it: Linux ends a write to a file at a page boundary when SIGKILL arrives. That row must
/// be the start of a row (no more fields than the header, no newline) and is allowed only
/// when `killed`.
pub fn whole_part<'a>(p: &std::path::Path, text: &'a str, killed: bool) -> &'a str {
    let end = text.rfind('\n').map_or(0, |i| i + 1);
    let (whole, torn) = text.split_at(end);
    if !torn.is_empty() {
        assert!(killed, "{} ends mid-row: {torn:?}", p.display());
        let fields = whole.lines().next().map_or(0, |h| h.split(',').count());
        let n = torn.split(',').count();
        assert!(n <= fields, "{}: a torn row of {n} fields", p.display());
    }
    assert!(!whole.is_empty(), "{} has no header", p.display());
    whole
}
