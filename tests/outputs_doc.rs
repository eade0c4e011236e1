//! docs/outputs.md lists every column of every file kaen writes and every field of
//! summary.json: this runs the commands (a scene with fuel, traces and frames; the two
//! studies; the committed figures' deviations.csv) and fails on any column or field the
//! page does not list under that file's heading, or lists but nothing writes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

/// The first column of each table under each `## heading` of docs/outputs.md, by heading
/// (a file name); the `provenance` table is filed under `summary.json/provenance`.
fn documented() -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string("docs/outputs.md").unwrap();
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut section = String::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            section = h.trim().to_string();
        } else if line.starts_with("`provenance`:") {
            section = "summary.json/provenance".into();
        } else if let Some(cell) = line.strip_prefix("| `") {
            let name = cell.split('`').next().unwrap().to_string();
            map.entry(section.clone()).or_default().insert(name);
        }
    }
    map
}

fn header(path: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}

fn same(file: &str, written: &BTreeSet<String>, doc: &BTreeMap<String, BTreeSet<String>>) {
    let listed = doc.get(file).cloned().unwrap_or_default();
    let missing: Vec<_> = written.difference(&listed).collect();
    let stale: Vec<_> = listed.difference(written).collect();
    assert!(
        missing.is_empty(),
        "docs/outputs.md, {file}: not listed: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "docs/outputs.md, {file}: listed but not written: {stale:?}"
    );
}

fn kaen(args: &[&str]) {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn every_column_and_field_written_is_documented() {
    let doc = documented();
    let d = std::env::temp_dir().join(format!("kaen-outdoc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    // The board has fuel and frames; tracing every vortex and a few particles adds the
    // trace files.
    let scene = d.join("board.toml");
    let src = std::fs::read_to_string("experiments/board.toml").unwrap();
    let traced = src.replace(
        "[output]",
        "[output]\ntrace_particles = [0, 1]\ntrace_vortices = \"all\"",
    );
    let traced = match traced.contains("trace_vortices") {
        true => traced,
        false => format!("{src}\n[output]\ntrace_particles = [0, 1]\ntrace_vortices = \"all\"\n"),
    };
    std::fs::write(&scene, traced).unwrap();
    let run: PathBuf = d.join("run");
    kaen(&[
        "run",
        scene.to_str().unwrap(),
        "--steps",
        "12",
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    let mut files = 0;
    for e in std::fs::read_dir(&run).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "csv") {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            same(&name, &header(&p), &doc);
            files += 1;
        }
    }
    assert_eq!(files, 6, "stats, saturations, radius, fuel and both traces");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let keys = |v: &serde_json::Value| -> BTreeSet<String> {
        v.as_object().unwrap().keys().cloned().collect()
    };
    same("summary.json", &keys(&summary), &doc);
    same(
        "summary.json/provenance",
        &keys(&summary["provenance"]),
        &doc,
    );

    for (cmd, ladder, csv) in [
        ("accuracy", "experiments/accuracy.toml", "accuracy.csv"),
        ("scaling", "experiments/scaling.toml", "scaling.csv"),
    ] {
        let out = d.join(cmd);
        kaen(&[cmd, ladder, "--steps", "1", "--out", out.to_str().unwrap()]);
        same(csv, &header(&out.join(csv)), &doc);
    }
    same(
        "deviations.csv",
        &header(Path::new("docs/figures/deviations.csv")),
        &doc,
    );
    // The arrays of an NPZ dump.
    let sc = kaen::scene::load_file("experiments/campfire.toml").unwrap();
    let p = kaen::scene::params::Params::<kaen::num::I16F16>::from_scene(&sc).unwrap();
    let world = kaen::step::Engine::new(p).world;
    let arrays: BTreeSet<String> = kaen::run::npz::arrays(&world)
        .iter()
        .map(|a| a.name.to_string())
        .collect();
    same("dumps/state_NNNNNNNN.npz", &arrays, &doc);
    let _ = std::fs::remove_dir_all(&d);
}
