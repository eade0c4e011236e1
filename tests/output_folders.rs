//! Output folders never lose a user's data: kaen replaces only what it wrote, by a swap;
//! everything else is refused with one line and exit status 2 before any work starts, and
//! some paths are refused even with `--force`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

const SCENE: &str = "steps = 3\ndt = 0.02\nseed = 5\n[domain]\nwidth = 4.0\nheight = 4.0\n[particles]\nalpha = 0.95\nbeta = 0.01\nD = 0.1\nH = 20.0\nflame_death_temp = 0.3\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\nrate = 3\nT0 = 1.0\n";

/// A fresh folder with the scene `tiny.toml` in it.
fn place(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-outsafe-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("tiny.toml"), SCENE).unwrap();
    d
}

/// `kaen ARGS` with the working directory `cwd`.
fn kaen_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env("HOME", cwd.join("home"))
        .output()
        .unwrap()
}

/// One line on stderr containing `words`, exit status 2.
fn assert_refused(o: &Output, words: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(err.contains(words), "expected `{words}` in: {err}");
}

/// The names in a folder, sorted.
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn user_folder(d: &Path, name: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::create_dir_all(&p).unwrap();
    std::fs::write(p.join("chapter1.tex"), "my thesis").unwrap();
    p
}

#[test]
fn the_working_directory_is_never_replaced() {
    let d = place("cwd");
    for force in [false, true] {
        let mut args = vec!["run", "tiny.toml", "--quiet", "--out", "."];
        if force {
            args.push("--force");
        }
        let o = kaen_in(&d, &args);
        assert_refused(&o, "--out .: is the working directory");
        assert_eq!(names(&d), ["tiny.toml"]);
    }
    // A folder above the working directory, named by an absolute path, and `..`.
    let inner = d.join("a/b");
    std::fs::create_dir_all(&inner).unwrap();
    let above = d.join("a");
    let o = kaen_in(
        &inner,
        &[
            "run",
            "../../tiny.toml",
            "--quiet",
            "--force",
            "--out",
            above.to_str().unwrap(),
        ],
    );
    assert_refused(&o, "holds the working directory");
    let o = kaen_in(
        &inner,
        &[
            "run",
            "../../tiny.toml",
            "--quiet",
            "--force",
            "--out",
            "..",
        ],
    );
    assert_refused(&o, "--out ..: holds the working directory");
    assert!(inner.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn home_and_a_folder_holding_the_scene_are_never_replaced() {
    let d = place("home");
    let home = user_folder(&d, "home");
    let o = kaen_in(
        &d,
        &[
            "run",
            "tiny.toml",
            "--quiet",
            "--force",
            "--out",
            home.to_str().unwrap(),
        ],
    );
    assert_refused(&o, "is the home folder");
    assert!(home.join("chapter1.tex").exists());
    // The scene lives in `inputs`: that folder is never replaced.
    let inputs = user_folder(&d, "inputs");
    std::fs::write(inputs.join("s.toml"), SCENE).unwrap();
    let o = kaen_in(
        &d,
        &[
            "run",
            "inputs/s.toml",
            "--quiet",
            "--force",
            "--out",
            "inputs",
        ],
    );
    assert_refused(&o, "holds the input file");
    assert_eq!(names(&inputs), ["chapter1.tex", "s.toml"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_folder_kaen_did_not_write_is_refused_unless_forced() {
    let d = place("foreign");
    let thesis = user_folder(&d, "thesis");
    let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "thesis"]);
    assert_refused(&o, "kaen did not write");
    assert_eq!(names(&thesis), ["chapter1.tex"]);
    // Nothing of the refused run is left beside it.
    assert_eq!(names(&d), ["thesis", "tiny.toml"]);
    let o = kaen_in(
        &d,
        &["run", "tiny.toml", "--quiet", "--force", "--out", "thesis"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(thesis.join("summary.json").exists() && !thesis.join("chapter1.tex").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_symbolic_link_is_refused_and_its_target_kept() {
    let d = place("link");
    let thesis = user_folder(&d, "thesis");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&thesis, d.join("out")).unwrap();
        let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "out"]);
        assert_refused(&o, "symbolic link");
        assert_eq!(names(&thesis), ["chapter1.tex"]);
    }
    #[cfg(not(unix))]
    kaen::skip::skipped("symbolic links are tested on unix only");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_regular_file_is_refused_before_the_run() {
    let d = place("file");
    std::fs::write(d.join("notes.txt"), "keep me").unwrap();
    for force in [false, true] {
        let mut args = vec!["run", "tiny.toml", "--quiet", "--out", "notes.txt"];
        if force {
            args.push("--force");
        }
        let o = kaen_in(&d, &args);
        assert_refused(&o, "is a file");
        assert_eq!(
            std::fs::read_to_string(d.join("notes.txt")).unwrap(),
            "keep me"
        );
        assert_eq!(names(&d), ["notes.txt", "tiny.toml"]);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn kaen_replaces_its_own_output_and_leaves_nothing_beside_it() {
    let d = place("own");
    for _ in 0..2 {
        let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "runs/x"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(names(&d.join("runs")), ["x"]);
    assert!(d.join("runs/x/.kaen-output").is_file());
    // An output of a version before the marker (summary.json with kaen_version) is kaen's too.
    std::fs::remove_file(d.join("runs/x/.kaen-output")).unwrap();
    let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "runs/x"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // An empty folder is taken.
    std::fs::create_dir(d.join("empty")).unwrap();
    let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "empty"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("empty/stats.csv").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_stale_partial_of_a_dead_run_is_removed_and_reported() {
    if !Path::new("/proc/self").exists() {
        kaen::skip::skipped("no /proc, so a dead process cannot be told from a live one");
        return;
    }
    let d = place("stale");
    std::fs::create_dir_all(d.join("runs")).unwrap();
    // Pids on Linux stay below 2^22: this process does not exist.
    let stale = d.join("runs/x.partial-4194999");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join(".kaen-output"), "kaen").unwrap();
    std::fs::write(stale.join("stats.csv"), "step\n1\n").unwrap();
    // A folder of the same shape that kaen did not write is left alone.
    let foreign = user_folder(&d, "runs/x.partial-4194998");
    let o = kaen_in(&d, &["run", "tiny.toml", "--quiet", "--out", "runs/x"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("x.partial-4194999") && err.contains("has ended"),
        "{err}"
    );
    assert!(!stale.exists());
    assert!(foreign.join("chapter1.tex").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn names_from_file_stems_are_checked_like_names() {
    let d = place("stem");
    std::fs::create_dir_all(d.join("runs/earlier")).unwrap();
    std::fs::write(d.join("runs/earlier/summary.json"), "{}").unwrap();
    for file in ["..toml", "...toml", "my scene.toml"] {
        std::fs::write(d.join(file), SCENE).unwrap();
        let o = kaen_in(&d, &["run", file, "--quiet"]);
        assert_refused(&o, "add a `name`");
    }
    assert!(d.join("runs/earlier/summary.json").exists());
    assert!(d.join("tiny.toml").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn render_overwrites_only_its_own_pictures() {
    let d = place("render");
    std::fs::write(d.join("photo.png"), b"\x89PNG\r\n\x1a\nnot kaen's").unwrap();
    let o = kaen_in(
        &d,
        &["render", "tiny.toml", "--step", "2", "--out", "photo.png"],
    );
    assert_refused(&o, "not a picture kaen wrote");
    assert_eq!(
        std::fs::read(d.join("photo.png")).unwrap(),
        b"\x89PNG\r\n\x1a\nnot kaen's"
    );
    for _ in 0..2 {
        let o = kaen_in(
            &d,
            &["render", "tiny.toml", "--step", "2", "--out", "frame.png"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::create_dir(d.join("dir.png")).unwrap();
    let o = kaen_in(
        &d,
        &[
            "render",
            "tiny.toml",
            "--step",
            "2",
            "--out",
            "dir.png",
            "--force",
        ],
    );
    assert_refused(&o, "is a folder");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_studies_refuse_a_user_folder_before_they_run() {
    let d = place("studies");
    let thesis = user_folder(&d, "thesis");
    std::fs::write(
        d.join("acc.toml"),
        "scene = \"tiny.toml\"\nsteps = 2\nnumerics = [\"I16F16\"]\n",
    )
    .unwrap();
    std::fs::write(
        d.join("scal.toml"),
        "scene = \"tiny.toml\"\nsteps = 1\ndensity = 100.0\nparticles = [10]\nvortices = []\nbase_particles = 10\nbase_vortices = 1\n",
    )
    .unwrap();
    for (cmd, file) in [("accuracy", "acc.toml"), ("scaling", "scal.toml")] {
        let o = kaen_in(&d, &[cmd, file, "--out", "thesis"]);
        assert_refused(&o, "kaen did not write");
        assert_eq!(names(&thesis), ["chapter1.tex"]);
        let o = kaen_in(&d, &[cmd, file, "--out", ".", "--force"]);
        assert_refused(&o, "working directory");
    }
    let _ = std::fs::remove_dir_all(&d);
}
