//! The accuracy study on a small scene: the reference is the f64 run; errors shrink as the
//! format widens and as the tail cut-off grows; approximations are off by default and, off,
//! change no bit.

mod common;
use common::*;
use kaen::accuracy::{compare, reference, run_setting, Setting};
use kaen::num::Numeric;

fn setting(numeric: Numeric, tail_cutoff: Option<i64>) -> Setting {
    Setting {
        numeric,
        tail_cutoff,
    }
}

#[test]
fn errors_shrink_as_the_format_widens_and_the_cutoff_grows() {
    let sc = experiment_scene("campfire");
    let steps = 50;
    let r = run_setting(&sc, &reference(), steps).unwrap();
    assert_eq!(reference(), setting(Numeric::F64, None));
    let err = |s: Setting| compare(&run_setting(&sc, &s, steps).unwrap(), &r);
    let same = err(setting(Numeric::F64, None));
    assert_eq!(
        (
            same.position_rms,
            same.temperature_rms,
            same.vortex_rms,
            same.stats_diff
        ),
        (0.0, 0.0, 0.0, 0.0)
    );
    let i16 = err(setting(Numeric::I16F16, None));
    let i32 = err(setting(Numeric::I32F32, None));
    assert!(i16.matched > 500 && i32.matched > 500);
    assert!(
        i32.position_rms < i16.position_rms / 100.0,
        "{i32:?} vs {i16:?}"
    );
    assert!(i32.temperature_rms < i16.temperature_rms / 100.0);
    assert!(i32.vortex_rms < i16.vortex_rms);
    let c2 = err(setting(Numeric::I32F32, Some(2)));
    let c8 = err(setting(Numeric::I32F32, Some(8)));
    assert!(
        c2.position_rms > c8.position_rms && c8.position_rms > i32.position_rms,
        "{c2:?} {c8:?}"
    );
}

#[test]
fn approximations_are_off_by_default_and_off_change_no_bit() {
    let sc = experiment_scene("pot");
    let p = kaen::scene::params::Params::<kaen::num::I16F16>::from_scene(&sc).unwrap();
    assert_eq!(p.tail_cutoff, None);
    let mut short = sc.clone();
    short.steps = 40;
    let plain = kaen::run::hash_only(&short).unwrap();
    let via_study = run_setting(&short, &setting(Numeric::I16F16, None), 40).unwrap();
    assert_eq!(plain, via_study.hash);
    let cut = run_setting(&short, &setting(Numeric::I16F16, Some(4)), 40).unwrap();
    assert_ne!(
        plain, cut.hash,
        "the cut-off, when on, does change the field"
    );
}

#[test]
fn the_accuracy_command_writes_its_table_and_plot() {
    let d = std::env::temp_dir().join(format!("kaen-acc-{}", std::process::id()));
    let ladder = d.join("ladder.toml");
    std::fs::create_dir_all(&d).unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/cigarette.toml");
    std::fs::write(&ladder, format!("scene = \"{scene}\"\nsteps = 20\nnumerics = [\"I16F16\", \"I32F32\"]\ntail_cutoffs = [4]\n")).unwrap();
    let out = d.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_kaen"))
        .args([
            "accuracy",
            ladder.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("accuracy.csv")).unwrap();
    assert!(csv.starts_with("setting,numeric,tail_cutoff,position_rms,temperature_rms,vortex_rms,stats_diff,matched,seconds_per_step,speedup,saturations\n"));
    assert_eq!(csv.lines().count(), 4);
    assert!(std::fs::read(out.join("accuracy.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    // A bad ladder: one line, exit 2, nothing written.
    std::fs::write(
        &ladder,
        format!("scene = \"{scene}\"\nsteps = 20\nnumerics = [\"I8F8\"]\n"),
    )
    .unwrap();
    let out2 = d.join("out2");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_kaen"))
        .args([
            "accuracy",
            ladder.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    assert!(!out2.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_scaling_command_writes_its_table_and_plot() {
    let d = std::env::temp_dir().join(format!("kaen-scale-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let ladder = d.join("scaling.toml");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    std::fs::write(&ladder, format!("scene = \"{scene}\"\nsteps = 1\ndensity = 2000.0\nparticles = [500, 2000]\nbase_vortices = 10\nvortices = [5, 20]\nbase_particles = 500\n")).unwrap();
    let out = d.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_kaen"))
        .args([
            "scaling",
            ladder.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("scaling.csv")).unwrap();
    assert!(csv.starts_with("particles,vortices,pass,seconds_per_step\n"));
    assert!(csv.lines().any(|l| l.starts_with("2000,10,neighbours,")));
    assert!(csv.lines().any(|l| l.starts_with("500,20,particle-field,")));
    assert!(std::fs::read(out.join("scaling.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&d);
}
