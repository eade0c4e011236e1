//! Every key a section's loader reads is documented in docs/scene-format.md: a key that is
//! declared (read by a loader) but not documented fails here. The documented keys are those
//! of the doc's TOML examples, commented-out alternatives (`# key = ...`) included.

mod common;
use std::collections::BTreeSet;

/// Every key path of a TOML value, arrays of tables written `[]`.
fn paths(v: &toml::Value, prefix: &str, out: &mut BTreeSet<String>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                out.insert(join(k));
                paths(v, &join(k), out);
            }
        }
        toml::Value::Array(a) => {
            for e in a.iter().filter(|e| e.is_table()) {
                out.insert(format!("{prefix}[]"));
                paths(e, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// The keys of the doc's TOML blocks, with `# key = value` lines uncommented.
fn documented() -> BTreeSet<String> {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/scene-format.md"))
        .unwrap();
    let mut out = BTreeSet::new();
    for block in doc.split("```toml").skip(1) {
        let block = block.split("```").next().unwrap();
        let text: String = block
            .lines()
            .map(|l| {
                let t = l.trim_start();
                let body = t.strip_prefix("# ").unwrap_or(t);
                let is_key = body
                    .split_once(" = ")
                    .is_some_and(|(k, _)| k.chars().all(|c| c.is_alphanumeric() || c == '_'));
                if t.starts_with("# ") && is_key {
                    body.to_string()
                } else {
                    l.to_string()
                }
            })
            .map(|l| l + "\n")
            .collect();
        let v: toml::Value = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        paths(&v, "", &mut out);
    }
    out
}

/// Scenes that take the branches the experiments do not (scripted vortices of both kinds,
/// a point source, a box obstacle, a fuel mask, explicit radius edges).
const BRANCHES: &str = r###"
steps = 2
dt = 0.02
[domain]
width = 4.0
height = 4.0
[[vortices.scripted]]
x = 1.0
y = 1.0
radius = 0.2
sign = -1
v_r = 0.3
[[vortices.scripted]]
x = 2.0
y = 1.0
radius = 0.2
v_max = 0.5
growth_time = 0.1
decay_speed = 0.1
death_speed = 0.01
start_time = 0.02
[particles]
alpha = 0.9
flame_lifetime = 1.0
[[source]]
shape = "point"
x = 2.0
y = 0.5
jitter = 0.01
rate = 1
T0 = 1.0
[[obstacle]]
shape = "box"
x_min = 3.0
x_max = 3.5
y_min = 3.0
y_max = 3.5
[[fuel]]
cell = 0.1
mask = ["##", "#."]
x = 0.5
y = 3.0
fuel = 1
ignition = 1.0
C_s = 0.0
h = 0.0
lambda = 0.0
c_v = 1.0
[output]
radius_edges = [0.1, 0.2]
temp_bins = 10
"###;

#[test]
fn every_key_the_loaders_read_is_documented() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments");
    let mut read = BTreeSet::new();
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut scenes = 0;
    for f in &files {
        let src = std::fs::read_to_string(f).unwrap();
        let name = f.to_string_lossy();
        // Ladder files (accuracy, scaling) are not scenes.
        if let Ok(keys) = kaen::scene::keys_read(&name, &src) {
            read.extend(keys);
            scenes += 1;
        }
    }
    assert!(scenes >= 10, "{scenes} scenes read");
    read.extend(kaen::scene::keys_read("branches.toml", BRANCHES).unwrap());
    let documented = documented();
    let missing: Vec<&String> = read.iter().filter(|k| !documented.contains(*k)).collect();
    assert!(
        missing.is_empty(),
        "keys read by the loaders but not in docs/scene-format.md: {missing:?}"
    );
    // The test can fail: a key the doc lacks is caught.
    assert!(!documented.contains("particles.not_a_key"));
    assert!(read.contains("particles.alpha") && read.contains("fuel[].path[].angle"));
}
