//! The `kaen` command: outputs of a run, `--explain`, `hash`, and bad input (one line naming
//! file, line, column and key; exit status 2; no output directory created or touched).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

fn kaen(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// The thread count summary.json records at its top level.
fn rayon_threads(summary: &serde_json::Value) -> u64 {
    summary["threads"].as_u64().unwrap()
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const GOOD: &str = "name = \"tiny\"\nsteps = 30\ndt = 0.02\nseed = 5\n[domain]\nwidth = 4.0\nheight = 4.0\n[vortices.random]\nrate = 30.0\nradius_min = 0.05\nradius_max = 0.5\nv_max_min = 0.2\nv_max_max = 0.8\ngrowth_time = 0.1\ndecay_speed = 0.3\ndeath_speed = 0.05\n[particles]\nalpha = 0.95\nbeta = 0.01\nD = 0.1\nH = 20.0\nflame_death_temp = 0.3\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\njitter = 0.05\nrate = 10\nT0 = 1.0\n[output]\ntrace_particles = [0, 3]\ntrace_vortices = \"all\"\n";

#[test]
fn run_writes_every_output() {
    let d = tmp("run");
    let scene = d.join("tiny.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let out = d.join("out");
    let o = kaen(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let mut lines = stats.lines();
    assert_eq!(
        lines.next().unwrap(),
        "step,time,vortices,vortex_births,vortex_deaths,flame,smoke,particle_births,particle_deaths,temp_min,temp_mean,temp_max,saturations,fuel_unburnt,fuel_burning,fuel_extinguished,fuel_left,fuel_temp_min,fuel_temp_mean,fuel_temp_max,fuel_front,left_top_flame,left_top_smoke,left_edge,died_cold,died_old,trapped,became_smoke,hash,hash_particles,hash_vortices,hash_fuel,hash_rng,flame_x_mean,flame_y_mean"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 30);
    let last_hash = rows[29].split(',').nth(28).unwrap();
    assert_eq!(last_hash.len(), 16);
    let radius = std::fs::read_to_string(out.join("radius.csv")).unwrap();
    assert!(radius.starts_with("step,r_lo,r_hi,alive,born\n"));
    assert_eq!(radius.lines().count(), 1 + 30 * 12);
    let tp = std::fs::read_to_string(out.join("trace_particles.csv")).unwrap();
    assert!(tp.starts_with("step,id,kind,x,y,vx,vy,temp\n"));
    assert!(tp
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(1) == Some("0") || l.split(',').nth(1) == Some("3")));
    let tv = std::fs::read_to_string(out.join("trace_vortices.csv")).unwrap();
    assert!(tv.starts_with("step,id,x,y,radius,v_r,sign,phase\n") && tv.lines().count() > 10);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["final_hash"].as_str().unwrap(), last_hash);
    assert_eq!(summary["numeric"], "I16F16");
    assert!(summary["pass_seconds"]["neighbours"].is_number());
    // Provenance: the layout's version, the binary, the machine, the command line, and the
    // scene as it ran, defaults filled in (D1 was not given: it is D), decimals exact.
    assert_eq!(summary["schema_version"], 3);
    assert_eq!(summary["interrupted"], false);
    assert_eq!(summary["last_step"], 30);
    let prov = &summary["provenance"];
    let commit = prov["git_commit"].as_str().unwrap();
    assert!(
        commit == "unknown"
            || (commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit()))
    );
    assert_eq!(commit, kaen::GIT_COMMIT);
    assert!(prov["rustc"].as_str().unwrap().starts_with("rustc "));
    for key in ["cpu", "arch", "kernels", "kaen_version"] {
        assert!(!prov[key].as_str().unwrap().is_empty(), "{key}");
    }
    assert_eq!(prov["threads"].as_u64(), Some(rayon_threads(&summary)));
    let argv: Vec<&str> = prov["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(
        &argv[1..],
        [
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet"
        ]
    );
    let sc = &summary["scene_resolved"];
    assert_eq!(
        (sc["seed"].as_u64(), sc["steps"].as_u64()),
        (Some(5), Some(30))
    );
    assert_eq!(sc["particles"]["beta"], "0.01");
    assert_eq!(sc["particles"]["d1"], "0.1");
    assert_eq!(sc["numeric"], "I16F16");
    assert_eq!(sc["sources"][0]["kind"], "flame");
    let version = kaen(&["--version"]);
    assert!(String::from_utf8_lossy(&version.stdout).contains(kaen::GIT_COMMIT));
    for plot in [
        "counts.png",
        "temperature.png",
        "radius_births.png",
        "temperature_hist.png",
        "particle_0.png",
        "vortex_0_speed.png",
        "vortex_0_radius.png",
        "snapshot.png",
    ] {
        let bytes =
            std::fs::read(out.join("plots").join(plot)).unwrap_or_else(|_| panic!("{plot}"));
        assert_eq!(&bytes[1..4], b"PNG", "{plot}");
        let svg = out.join("plots").join(plot.replace(".png", ".svg"));
        let text = std::fs::read_to_string(&svg).unwrap_or_else(|_| panic!("{svg:?}"));
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{svg:?}"
        );
    }
    // `kaen hash` gives the same final hash; --numeric and --seed change it.
    let h = kaen(&["hash", scene.to_str().unwrap()]);
    assert_eq!(String::from_utf8_lossy(&h.stdout).trim(), last_hash);
    let h2 = kaen(&["hash", scene.to_str().unwrap(), "--numeric", "I32F32"]);
    assert_ne!(String::from_utf8_lossy(&h2.stdout).trim(), last_hash);
    let h3 = kaen(&[
        "hash",
        scene.to_str().unwrap(),
        "--seed",
        "6",
        "--threads",
        "1",
    ]);
    assert_ne!(String::from_utf8_lossy(&h3.stdout).trim(), last_hash);
    let h4 = kaen(&["hash", scene.to_str().unwrap(), "--threads", "1"]);
    assert_eq!(String::from_utf8_lossy(&h4.stdout).trim(), last_hash);
    // A rerun replaces the directory, leaving no partial directory behind.
    let o = kaen(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--steps",
        "5",
    ]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("stats.csv"))
            .unwrap()
            .lines()
            .count(),
        6
    );
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fuel_scene_writes_fuel_csv_and_its_plots() {
    let d = tmp("fuel");
    let out = d.join("board");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/board.toml");
    let o = kaen(&[
        "run",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--steps",
        "40",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fuel = std::fs::read_to_string(out.join("fuel.csv")).unwrap();
    let mut lines = fuel.lines();
    assert_eq!(lines.next(), Some("step,cell,x,y,state,fuel,temp"));
    // fuel_every = 20: steps 20 and 40, 200 cells each.
    assert_eq!(lines.count(), 2 * 200);
    assert!(fuel.contains(",burning,"));
    for plot in [
        "fuel_states.png",
        "fuel_front.png",
        "fuel_temp_00010.png",
        "fuel_temp_00040.png",
    ] {
        assert!(out.join("plots").join(plot).exists(), "{plot}");
    }
    let o = kaen(&["run", scene, "--explain"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("fuel-emission")
            && text.contains("fuel-heat")
            && text.contains("not run:")
            && text.contains("smoke")
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn explain_lists_the_passes() {
    let d = tmp("explain");
    let scene = d.join("tiny.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let o = kaen(&["run", scene.to_str().unwrap(), "--explain"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for p in [
        "vortex-life",
        "emission",
        "grid",
        "neighbours",
        "particle-motion",
        "deaths",
    ] {
        assert!(text.contains(p), "{p} missing:\n{text}");
    }
    assert!(text.contains("not run:") && text.contains("collisions"));
    // Each pass in the table's order; each left-out pass with the reason it is left out.
    let lines: Vec<&str> = text.lines().collect();
    let at = |name: &str| {
        lines
            .iter()
            .position(|l| l.split_whitespace().any(|w| w == name))
    };
    assert!(at("emission") < at("neighbours") && at("neighbours") < at("deaths"));
    let not_run = at("not").unwrap();
    for (pass, why) in [
        ("collisions", "no obstacles and no fuel regions"),
        ("fuel-heat", "no fuel regions"),
        ("smoke", "particles.smoke_temp is not set"),
        ("scripted-vortices", "no [[vortices.scripted]]"),
    ] {
        let line = lines[at(pass).unwrap()];
        assert!(at(pass).unwrap() > not_run, "{pass} listed as run:\n{text}");
        assert!(line.contains(why), "{pass}: want `{why}` in `{line}`");
    }
    assert!(lines[at("neighbours").unwrap()].contains("beta != 0"));
    assert!(lines[at("particle-motion").unwrap()].contains("substep"));
    assert!(text.contains("kernels"));
    assert!(!Path::new("runs/tiny").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// Each bad input: exit status 2, exactly one line on stderr naming file:line:col and the
/// key, no panic, and the output directory not created.
fn refused(src: &str, line: usize, key: &str, words: &str) {
    let d = tmp("bad");
    let scene = d.join("bad.toml");
    std::fs::write(&scene, src).unwrap();
    let out = d.join("out");
    let o = kaen(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{src}\n{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    let prefix = format!("{}:{line}:", scene.display());
    assert!(err.starts_with(&prefix), "want {prefix}..., got {err}");
    assert!(
        err.contains(&format!("key `{key}`")),
        "want key {key}: {err}"
    );
    assert!(err.contains(words), "want '{words}': {err}");
    assert!(!err.contains("panicked"));
    assert!(!out.exists(), "output directory created for a bad scene");
    let _ = std::fs::remove_dir_all(&d);
}

/// (line of GOOD to replace, its replacement, line of the error, key, words of the message)
const BAD: &[(&str, &str, usize, &str, &str)] = &[
    ("dt = 0.02", "dt = ", 3, "dt", ""),
    (
        "alpha = 0.95",
        "alpah = 0.95",
        18,
        "particles.alpah",
        "unknown key",
    ),
    ("dt = 0.02", "dt = \"fast\"", 3, "dt", "invalid type"),
    ("dt = 0.02", "dt = nan", 3, "dt", "finite"),
    ("width = 4.0", "width = inf", 6, "domain.width", "finite"),
    (
        "width = 4.0",
        "width = -4.0",
        6,
        "domain.width",
        "greater than zero",
    ),
    ("dt = 0.02", "dt = 0", 3, "dt", "must"),
    (
        "radius_min = 0.05",
        "radius_min = 0.0",
        10,
        "vortices.random.radius_min",
        "greater than zero",
    ),
    (
        "rate = 10\n",
        "rate = 1000000000000\n",
        28,
        "source[0].rate",
        "must lie in",
    ),
    (
        "rate = 10\n",
        "rate = -1\n",
        28,
        "source[0].rate",
        "must lie in",
    ),
    (
        "steps = 30",
        "steps = 1000000000000",
        2,
        "steps",
        "must lie in",
    ),
    (
        "radius_max = 0.5",
        "radius_max = 0.01",
        11,
        "vortices.random.radius_max",
        "radius_min",
    ),
    (
        "shape = \"point\"",
        "shape = \"star\"",
        24,
        "source[0].shape",
        "unknown source shape",
    ),
    (
        "trace_vortices = \"all\"",
        "trace_vortices = 3",
        32,
        "output.trace_vortices",
        "all",
    ),
    (
        "trace_vortices = \"all\"",
        "trace_vortices = \"all\"\nbogus = 1",
        33,
        "output.bogus",
        "unknown key",
    ),
    // A value the scene's format cannot hold: I16F16 tops out at 32768.
    (
        "H = 20.0",
        "H = 100000.0",
        21,
        "particles.H",
        "outside the range",
    ),
    // dt below what the format represents meaningfully.
    ("dt = 0.02", "dt = 0.0001", 3, "dt", "smallest step"),
    (
        "trace_vortices = \"all\"",
        "trace_vortices = \"all\"\n[approximations]\nkernel_table_bits = 17",
        34,
        "approximations.kernel_table_bits",
        "must lie in",
    ),
    (
        "trace_vortices = \"all\"",
        "trace_vortices = \"all\"\n[approximations]\nfield_grids = 10",
        34,
        "approximations.field_grids",
        "unknown key",
    ),
    // Motion substeps: a range, and dt / substeps must stay representable.
    (
        "dt = 0.02",
        "dt = 0.02\nsubsteps = 0",
        4,
        "substeps",
        "must lie in",
    ),
    (
        "dt = 0.02",
        "dt = 0.02\nsubsteps = 65",
        4,
        "substeps",
        "must lie in",
    ),
    (
        "dt = 0.02",
        "dt = 0.002\nsubsteps = 64",
        3,
        "dt",
        "dt / substeps",
    ),
    // A positive value, or a derived constant, that the format rounds to 0.
    (
        "radius_min = 0.05",
        "radius_min = 1e-9",
        10,
        "vortices.random.radius_min",
        "rounds to 0 in I16F16",
    ),
    ("D = 0.1", "D = 1e-7", 20, "particles.D", "rounds to 0"),
    (
        "width = 4.0",
        "width = 0.000000001",
        6,
        "domain.width",
        "rounds to 0",
    ),
    (
        "trace_vortices = \"all\"",
        "trace_vortices = \"all\"\n[[obstacle]]\nshape = \"circle\"\nx = 1.0\ny = 1.0\nradius = 1e-9",
        37,
        "obstacle[0].radius",
        "rounds to 0",
    ),
    (
        "rate = 30.0",
        "rate = 0.0001",
        9,
        "vortices.random.rate",
        "per_step = rate * dt",
    ),
];

#[test]
fn bad_input_is_one_line_and_exit_2() {
    for &(from, to, line, key, words) in BAD {
        assert!(GOOD.contains(from));
        refused(&GOOD.replacen(from, to, 1), line, key, words);
    }
}

#[test]
fn missing_file_and_bad_flags() {
    let o = kaen(&["run", "/nonexistent/scene.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1);
    assert!(err.starts_with("/nonexistent/scene.toml: cannot read scene file"));
    let d = tmp("flags");
    let scene = d.join("tiny.toml");
    std::fs::write(&scene, GOOD).unwrap();
    for (flag, val) in [("--numeric", "I8F8"), ("--steps", "0"), ("--threads", "0")] {
        let o = kaen(&["hash", scene.to_str().unwrap(), flag, val]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1);
        assert!(err.contains(&flag[2..]), "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Moving bodies and fuel cells are placed and heated once per scene step: a finer motion
/// clock is refused for them, at the key.
#[test]
fn substeps_are_refused_with_fuel() {
    let board = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/board.toml"
    ))
    .unwrap();
    let at = board.lines().position(|l| l.starts_with("dt =")).unwrap();
    let mut lines: Vec<&str> = board.lines().collect();
    lines.insert(at + 1, "substeps = 2");
    let d = tmp("substeps");
    let scene = d.join("board.toml");
    std::fs::write(&scene, lines.join("\n")).unwrap();
    let o = kaen(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("{}:{}:", scene.display(), at + 2))
            && err.contains("key `substeps`"),
        "{err}"
    );
    assert!(!d.join("out").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// stats.csv's counts are the engine's step reports, step by step, and they balance: the
/// particles (flame + smoke) and the vortices of each row are those of the row before plus
/// the births less the deaths, and the particle deaths are the sum of their causes.
#[test]
fn stats_csv_counts_are_the_step_reports_and_balance() {
    use kaen::num::I16F16;
    let d = tmp("counts");
    for (name, steps) in [("campfire", 120u64), ("pot_moving", 120), ("smoky", 80)] {
        let scene = format!("{}/experiments/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let out = d.join(name);
        let o = kaen(&[
            "run",
            &scene,
            "--steps",
            &steps.to_string(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out.join("stats.csv")).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |row: &[&str], key: &str| -> u64 {
            let i = head.iter().position(|h| *h == key).unwrap();
            row[i].parse().unwrap()
        };
        let mut sc = kaen::scene::load_file(&scene).unwrap();
        sc.steps = steps;
        let p = kaen::scene::params::Params::<I16F16>::from_scene(&sc).unwrap();
        let mut e = kaen::step::Engine::new(p);
        let (mut particles, mut vortices) = (0u64, 0u64);
        let mut seen = [0u64; 4];
        for line in lines {
            let row: Vec<&str> = line.split(',').collect();
            let r = e.step();
            let pairs = [
                ("vortex_births", r.vortex_births),
                ("vortex_deaths", r.vortex_deaths),
                ("particle_births", r.particle_births),
                ("particle_deaths", r.particle_deaths),
                ("left_top_flame", r.deaths.top_flame),
                ("left_top_smoke", r.deaths.top_smoke),
                ("left_edge", r.deaths.edge),
                ("died_cold", r.deaths.cold),
                ("died_old", r.deaths.old),
                ("trapped", r.trapped),
                ("became_smoke", r.became_smoke),
            ];
            for (key, want) in pairs {
                assert_eq!(col(&row, key), want as u64, "{name} step {}: {key}", row[0]);
            }
            particles = particles + col(&row, "particle_births") - col(&row, "particle_deaths");
            vortices = vortices + col(&row, "vortex_births") - col(&row, "vortex_deaths");
            assert_eq!(col(&row, "flame") + col(&row, "smoke"), particles, "{name}");
            assert_eq!(col(&row, "vortices"), vortices, "{name}");
            let causes: u64 = ["left_top_flame", "left_top_smoke", "left_edge", "died_cold"]
                .iter()
                .chain(&["died_old", "trapped"])
                .map(|k| col(&row, k))
                .sum();
            assert_eq!(causes, col(&row, "particle_deaths"), "{name}");
            for (s, k) in seen.iter_mut().zip([
                "vortex_deaths",
                "left_top_flame",
                "died_cold",
                "became_smoke",
            ]) {
                *s += col(&row, k);
            }
        }
        eprintln!("{name}: vortex deaths, top flames, cold, became smoke: {seen:?}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `kaen accuracy` and `kaen scaling` take --steps and --threads and say where they wrote.
#[test]
fn the_studies_take_steps_and_threads_and_say_where_they_wrote() {
    let d = tmp("studies");
    for (cmd, ladder, csv) in [
        ("accuracy", "experiments/accuracy.toml", "accuracy.csv"),
        ("scaling", "experiments/scaling.toml", "scaling.csv"),
    ] {
        let out = d.join(cmd);
        let o = kaen(&[
            cmd,
            ladder,
            "--steps",
            "1",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let said = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            said.trim_end().ends_with(&format!("in {}", out.display())),
            "{cmd}: {said}"
        );
        assert!(out.join(csv).exists(), "{cmd}");
        for (flag, val) in [("--steps", "0"), ("--threads", "0")] {
            let o = kaen(&[
                cmd,
                ladder,
                flag,
                val,
                "--out",
                d.join("no").to_str().unwrap(),
            ]);
            assert_eq!(o.status.code(), Some(2), "{cmd} {flag} {val}");
            let err = String::from_utf8_lossy(&o.stderr).into_owned();
            assert!(err.contains(flag) && err.lines().count() == 1, "{err}");
        }
        assert!(!d.join("no").exists());
    }
    // A ladder's repeats must be at least 1: one line naming the key, exit status 2.
    let ladder = d.join("ladder.toml");
    let campfire = std::fs::canonicalize("experiments/campfire.toml").unwrap();
    let text = format!(
        "scene = {:?}\nsteps = 2\nnumerics = [\"I16F16\"]\nrepeats = 0\n",
        campfire.to_str().unwrap()
    );
    std::fs::write(&ladder, text).unwrap();
    let o = kaen(&[
        "accuracy",
        ladder.to_str().unwrap(),
        "--out",
        d.join("no").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.contains("repeats") && err.lines().count() == 1, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Standard output closed before kaen writes: one line on stderr and exit status 1, not a
/// panic.
#[test]
fn a_closed_stdout_is_one_line_and_exit_1() {
    use std::process::Stdio;
    let mut child = Command::new(BIN)
        .args(["hash", "experiments/campfire.toml", "--steps", "30"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        err.lines()
            .filter(|l| l.contains("standard output"))
            .count(),
        1,
        "{err}"
    );
}

/// The renderer's kernels a run on path `p` must name: AVX-512's where the CPU has what
/// each uses (IFMA for the raster, BW and VBMI for the compositing), else AVX2's on the
/// AVX-512 and AVX2 paths; the scalar code on the others.
fn render_kernels(p: kaen::num::vector::Path) -> [&'static str; 2] {
    use kaen::num::vector::Path;
    #[cfg(target_arch = "x86_64")]
    let has = |f: &str| match f {
        "ifma" => std::arch::is_x86_feature_detected!("avx512ifma"),
        "bw" => std::arch::is_x86_feature_detected!("avx512bw"),
        _ => std::arch::is_x86_feature_detected!("avx512vbmi"),
    };
    #[cfg(not(target_arch = "x86_64"))]
    let has = |_: &str| false;
    match p {
        Path::Avx512 => [
            if has("ifma") { "avx512" } else { "avx2" },
            if has("bw") && has("vbmi") {
                "avx512"
            } else {
                "avx2"
            },
        ],
        Path::Avx2 => ["avx2", "avx2"],
        Path::Neon | Path::Scalar => ["scalar", "scalar"],
    }
}

/// `KAEN_VECTOR` forces a kernel path, which summary.json names (the renderer's kernels
/// too); a path this CPU does not
/// run, or no path at all, is refused with one line and exit status 2 before anything is
/// written.
#[test]
fn kaen_vector_forces_a_path_or_is_refused() {
    use kaen::num::vector::Path;
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let with = |v: &str, out: &std::path::Path| {
        Command::new(BIN)
            .env("KAEN_VECTOR", v)
            .args(["run", scene, "--steps", "3", "--quiet", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let mut hashes = Vec::new();
    for p in Path::ALL {
        let out = tmp(&format!("vector_{}", p.name())).join("run");
        let o = with(p.name(), &out);
        if p.available() {
            assert!(o.status.success(), "{}: {o:?}", p.name());
            let s: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            assert_eq!(s["kernels"], p.name());
            let render = &s["render_kernels"];
            let want = render_kernels(p);
            assert_eq!(render["raster"], want[0], "{}: {render}", p.name());
            assert_eq!(render["compositing"], want[1], "{}: {render}", p.name());
            hashes.push(s["final_hash"].clone());
        } else {
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{}", p.name());
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.contains("this CPU does not run it"), "{err}");
            assert!(!out.exists(), "{}: an output was written", p.name());
        }
    }
    assert!(hashes.windows(2).all(|w| w[0] == w[1]), "{hashes:?}");
    let out = tmp("vector_bogus").join("run");
    let o = with("sse9", &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        err.trim(),
        "kaen: KAEN_VECTOR=sse9: not one of scalar, neon, avx2, avx512"
    );
    assert!(!out.exists());
}
