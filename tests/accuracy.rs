//! The accuracy study on a small scene: the reference is the f64 run at the finest dt; errors
//! shrink as the format widens, as dt shrinks, as the tail cut-off grows and as the kernel
//! table gets finer; approximations are off by default and, off, change no bit.

mod common;
use common::*;
use kaen::accuracy::{compare, ladder, reference, run_setting, Rungs, Setting};
use kaen::num::Numeric;

fn setting(numeric: Numeric, tail_cutoff: Option<i64>) -> Setting {
    Setting {
        tail_cutoff,
        ..Setting::exact(numeric, 1)
    }
}

fn at_scene_dt() -> Rungs {
    Rungs::default()
}

#[test]
fn errors_shrink_as_the_format_widens_and_the_cutoff_grows() {
    let sc = experiment_scene("campfire");
    let steps = 50;
    let r = run_setting(&sc, &reference(&at_scene_dt()), steps).unwrap();
    assert_eq!(reference(&at_scene_dt()), setting(Numeric::F64, None));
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

/// The dt ladder: f64 at dt, dt/2 and dt/4 against the reference at dt/8 (same events, a
/// finer motion clock); the scheme is first order, so each halving must at least shrink the
/// error, and dt/4 must be well below dt.
#[test]
fn errors_shrink_as_dt_shrinks() {
    let sc = experiment_scene("campfire");
    let steps = 40;
    let rungs = Rungs {
        numerics: vec![Numeric::F64],
        substeps: vec![1, 2, 4, 8],
        ..Rungs::default()
    };
    let r = run_setting(&sc, &reference(&rungs), steps).unwrap();
    assert_eq!(reference(&rungs), Setting::exact(Numeric::F64, 8));
    let e: Vec<_> = [1, 2, 4]
        .iter()
        .map(|&k| {
            compare(
                &run_setting(&sc, &Setting::exact(Numeric::F64, k), steps).unwrap(),
                &r,
            )
        })
        .collect();
    assert!(e[0].matched > 500);
    for m in [
        |x: &kaen::accuracy::Errors| x.position_rms,
        |x: &kaen::accuracy::Errors| x.temperature_rms,
        |x: &kaen::accuracy::Errors| x.vortex_rms,
    ] {
        assert!(m(&e[0]) > m(&e[1]) && m(&e[1]) > m(&e[2]), "{e:?}");
        assert!(m(&e[2]) < m(&e[0]) / 2.0, "{e:?}");
    }
    // The ladder lists each coarser dt in f64 and in the scene's format, every format at
    // the finest dt.
    let l = ladder(&rungs, Numeric::I16F16);
    assert!(l.contains(&Setting::exact(Numeric::F64, 8)));
    assert!(l.contains(&Setting::exact(Numeric::I16F16, 2)));
    assert!(!l.contains(&Setting::exact(Numeric::F64, 16)));
}

/// A coarser kernel table is an approximation whose error shrinks as it gets finer, in a
/// format precise enough for it to show (I32F32, whose default computes kernels per pair).
#[test]
fn errors_shrink_as_the_kernel_table_gets_finer() {
    let sc = experiment_scene("campfire");
    let steps = 30;
    let r = run_setting(&sc, &reference(&at_scene_dt()), steps).unwrap();
    let table = |b| Setting {
        table_bits: Some(b),
        ..Setting::exact(Numeric::I32F32, 1)
    };
    let coarse = compare(&run_setting(&sc, &table(6), steps).unwrap(), &r);
    let fine = compare(&run_setting(&sc, &table(14), steps).unwrap(), &r);
    let exact = compare(
        &run_setting(&sc, &Setting::exact(Numeric::I32F32, 1), steps).unwrap(),
        &r,
    );
    assert!(
        coarse.position_rms > fine.position_rms && fine.position_rms > exact.position_rms,
        "{coarse:?} {fine:?} {exact:?}"
    );
    assert!(coarse.temperature_rms > fine.temperature_rms);
}

/// The grid-sampled field is an approximation whose error shrinks as the grid gets finer
/// (f64, so that only the interpolation differs from the reference).
#[test]
fn errors_shrink_as_the_field_grid_gets_finer() {
    let sc = experiment_scene("campfire");
    let steps = 30;
    let r = run_setting(&sc, &reference(&at_scene_dt()), steps).unwrap();
    let grid = |n| Setting {
        field_grid: Some(n),
        ..Setting::exact(Numeric::F64, 1)
    };
    let coarse = compare(&run_setting(&sc, &grid(5), steps).unwrap(), &r);
    let fine = compare(&run_setting(&sc, &grid(40), steps).unwrap(), &r);
    assert!(
        coarse.position_rms > 2.0 * fine.position_rms && fine.position_rms > 0.0,
        "{coarse:?} {fine:?}"
    );
    assert!(coarse.vortex_rms >= fine.vortex_rms);
}

#[test]
fn approximations_are_off_by_default_and_off_change_no_bit() {
    let sc = experiment_scene("pot");
    let p = kaen::scene::params::Params::<kaen::num::I16F16>::from_scene(&sc).unwrap();
    assert_eq!(p.tail_cutoff, None);
    assert_eq!(p.field_grid, None);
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
    // The default kernel tables of I16F16 are exact; one of 2^16 cells is the same table.
    assert!(p.p.k.tables.is_exact());
    let full = Setting {
        table_bits: Some(16),
        ..Setting::exact(Numeric::I16F16, 1)
    };
    assert_eq!(plain, run_setting(&short, &full, 40).unwrap().hash);
    let coarse = Setting {
        table_bits: Some(8),
        ..Setting::exact(Numeric::I16F16, 1)
    };
    assert_ne!(plain, run_setting(&short, &coarse, 40).unwrap().hash);
    let sampled = Setting {
        field_grid: Some(20),
        ..Setting::exact(Numeric::I16F16, 1)
    };
    assert_ne!(plain, run_setting(&short, &sampled, 40).unwrap().hash);
    // A scene can ask for approximations itself; the study's settings override them, so
    // its exact rungs (and the reference) stay exact.
    let mut approx = short.clone();
    approx.approx.field_grid = Some(20);
    let pa = kaen::scene::params::Params::<kaen::num::I16F16>::from_scene(&approx).unwrap();
    assert_eq!(pa.field_grid, Some(20));
    assert_ne!(plain, kaen::run::hash_only(&approx).unwrap());
    assert_eq!(
        plain,
        run_setting(&approx, &Setting::exact(Numeric::I16F16, 1), 40)
            .unwrap()
            .hash
    );
    // One substep is the paper's scheme, bit for bit; more change the run.
    assert_eq!(p.motion.substeps, 1);
    assert_ne!(
        plain,
        run_setting(&short, &Setting::exact(Numeric::I16F16, 2), 40)
            .unwrap()
            .hash
    );
}

#[test]
fn the_accuracy_command_writes_its_table_and_plot() {
    let d = std::env::temp_dir().join(format!("kaen-acc-{}", std::process::id()));
    let ladder = d.join("ladder.toml");
    std::fs::create_dir_all(&d).unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/cigarette.toml");
    std::fs::write(&ladder, format!("scene = \"{scene}\"\nsteps = 20\nnumerics = [\"I16F16\", \"I32F32\"]\nsubsteps = [1, 2]\ntail_cutoffs = [4]\nkernel_table_bits = [8]\nfield_grids = [10]\n")).unwrap();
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
    assert!(csv.starts_with("setting,numeric,substeps,dt,tail_cutoff,kernel_table_bits,field_grid,position_rms,temperature_rms,vortex_rms,stats_diff,matched,seconds_per_step,speedup,saturations\n"));
    // I16F16 and I32F32 at dt/2; f64 and I16F16 at dt; I16F16 dt/2 cut 4R; table 8b;
    // grid 1/10.
    assert_eq!(csv.lines().count(), 8, "{csv}");
    assert!(csv.contains("\nI16F16 dt/2 grid 1/10,I16F16,2,"));
    assert!(csv.contains("\nI16F16 dt/2 table 8b,I16F16,2,"));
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
