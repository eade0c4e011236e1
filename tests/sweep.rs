//! `kaen sweep` (docs/sweeps.md): the plan's cases; a sweep run in shards and merged equals
//! the one run on one machine, byte for byte, and every case is the run `--set` makes; a
//! job run again skips what is done; merge refuses missing runs and runs of another sweep;
//! the Slurm scripts; the interval over seeds in closed form.

use kaen::run::sweep::mean_sd_ci;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");
const TINY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/sweeps/tiny.toml");

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn kaen(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(BIN);
    c.args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn ok(args: &[&str], env: &[(&str, &str)]) -> String {
    let o = kaen(args, env);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_plan_lists_every_point_with_every_seed() {
    let out = ok(&["sweep", "plan", TINY], &[]);
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].contains("2 points x seeds = 4 runs"), "{out}");
    assert_eq!(lines.len(), 5);
    assert!(
        lines[1].starts_with("p0000-s1  seed 1  particles.alpha=0.9"),
        "{out}"
    );
    assert!(
        lines[4].starts_with("p0001-s2  seed 2  particles.alpha=0.95"),
        "{out}"
    );
}

#[test]
fn shards_merged_equal_one_machine_and_each_run_is_its_set() {
    let d = tmp("shards");
    let (one, many) = (d.join("one"), d.join("many"));
    let said = ok(&["sweep", "run", TINY, "--out", one.to_str().unwrap()], &[]);
    assert!(said.contains("4 runs done, 0 already complete"), "{said}");
    ok(&["sweep", "merge", one.to_str().unwrap()], &[]);
    // Three shards: by flag, and the third as Slurm's array task 2 of 3.
    let m = many.to_str().unwrap();
    for i in 0..2 {
        ok(
            &[
                "sweep",
                "run",
                TINY,
                "--out",
                m,
                "--shard",
                &format!("{i}/3"),
            ],
            &[],
        );
    }
    let said = ok(
        &["sweep", "run", TINY, "--out", m],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert!(
        said.contains("(shard 2/3)") && said.contains("1 runs done"),
        "{said}"
    );
    ok(&["sweep", "merge", m], &[]);
    for f in ["results.csv", "summary.csv"] {
        assert_eq!(read(&one.join(f)), read(&many.join(f)), "{f}");
    }
    // Each case is the base scene with its --set, seed and steps.
    let results = read(&one.join("results.csv"));
    let mut rows = results.lines();
    assert_eq!(
        rows.next().unwrap(),
        "point,seed,particles.alpha,hash,flames,vortices_mean,particles_final,rise,sway"
    );
    let campfire = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let rows: Vec<Vec<&str>> = rows.map(|r| r.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let set = format!("particles.alpha={}", r[2]);
        let h = ok(
            &[
                "hash", campfire, "--steps", "30", "--seed", r[1], "--set", &set,
            ],
            &[],
        );
        assert_eq!(h.trim(), r[3], "{r:?}");
    }
    // flames: the last row's `flame` column of the case's stats.csv.
    let stats = read(&one.join("points/p0001-s2/stats.csv"));
    let last = stats.lines().last().unwrap();
    assert_eq!(last.split(',').nth(5).unwrap(), rows[3][4]);
    // rise and sway from the same stats.csv: the change per second, the sample sd.
    let col = |name: &str| {
        stats
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap()
    };
    let (ci, cy, cx) = (col("time"), col("flame_y_mean"), col("flame_x_mean"));
    let table: Vec<Vec<f64>> = stats
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let at = |step: usize| &table[step - 1];
    let rise = (at(30)[cy] - at(10)[cy]) / (at(30)[ci] - at(10)[ci]);
    let xs: Vec<f64> = (10..=30).map(|s| at(s)[cx]).collect();
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let sway = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt();
    let close = |a: f64, b: &str| (a - b.parse::<f64>().unwrap()).abs() <= 1e-12 * a.abs().max(1.0);
    assert!(close(rise, rows[3][7]), "rise {rise} vs {}", rows[3][7]);
    assert!(
        close(sway, rows[3][8]) && sway > 0.0,
        "sway {sway} vs {}",
        rows[3][8]
    );
    // The summary: mean over the two seeds.
    let mean = (rows[0][4].parse::<f64>().unwrap() + rows[1][4].parse::<f64>().unwrap()) / 2.0;
    let summary = read(&one.join("summary.csv"));
    let first = summary.lines().nth(1).unwrap();
    assert!(first.starts_with(&format!("0,0.9,2,{mean},")), "{first}");
    assert!(one.join("plots/flames_vs_particles_alpha.png").is_file());
    assert!(one.join("plots/flames_vs_particles_alpha.svg").is_file());
    // Run again: nothing to do.
    let said = ok(&["sweep", "run", TINY, "--out", one.to_str().unwrap()], &[]);
    assert!(said.contains("0 runs done, 4 already complete"), "{said}");
    let _ = std::fs::remove_dir_all(&d);
}

fn refused(args: &[&str], words: &str) {
    let o = kaen(args, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(words), "want `{words}`: {err}");
}

#[test]
fn merge_refuses_missing_and_foreign_runs() {
    let d = tmp("refuse");
    let dir = d.join("s");
    let s = dir.to_str().unwrap();
    ok(&["sweep", "run", TINY, "--out", s, "--shard", "0/2"], &[]);
    refused(
        &["sweep", "merge", s],
        "2 of 4 runs are missing: p0000-s2, p0001-s2",
    );
    // Another sweep (other seeds): its folder is refused by run, and its runs by merge.
    let other = d.join("other.toml");
    let text = read(Path::new(TINY))
        .replace("seeds = 2", "seeds = 3")
        .replace(
            "../campfire.toml",
            &format!("{}/experiments/campfire.toml", env!("CARGO_MANIFEST_DIR")),
        );
    std::fs::write(&other, text).unwrap();
    refused(
        &["sweep", "run", other.to_str().unwrap(), "--out", s],
        "holds another sweep",
    );
    let o = d.join("o");
    ok(
        &[
            "sweep",
            "run",
            other.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
            "--shard",
            "1/6",
        ],
        &[],
    );
    ok(&["sweep", "run", TINY, "--out", s], &[]);
    let theirs = o.join("points/p0000-s2");
    let ours = dir.join("points/p0000-s2");
    std::fs::remove_dir_all(&ours).unwrap();
    std::fs::rename(&theirs, &ours).unwrap();
    refused(&["sweep", "merge", s], "is a run of another sweep");
    refused(&["sweep", "merge", d.to_str().unwrap()], "holds no sweep");
    refused(
        &["sweep", "run", TINY, "--out", s, "--shard", "3/3"],
        "expected I/N with 0 <= I < N",
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_sweep_files_are_one_line() {
    let d = tmp("bad");
    for (text, words) in [
        ("scene = \"nope.toml\"\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "cannot read the base scene"),
        ("scene = \"../c.toml\"\n", "key `scene`"),
        ("scene = \"CAMPFIRE\"\n", "a sweep needs at least one [[stat]]"),
        ("scene = \"CAMPFIRE\"\n[[stat]]\nname = \"f\"\ncolumn = \"flames\"\n", "`flames` is not a column of stats.csv"),
        ("scene = \"CAMPFIRE\"\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\nmean = [30, 10]\n", "must be two steps [a, b], a <= b"),
        ("scene = \"CAMPFIRE\"\nseeds = 2\nseed_list = [1]\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "give one of"),
        // The base scene's errors under a swept value, at that value in the sweep file.
        ("scene = \"CAMPFIRE\"\n[grid]\n\"particles.alpah\" = [0.9]\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "bad.toml:3:22: key `particles.alpah`: in the base scene"),
        ("scene = \"CAMPFIRE\"\n[grid]\n\"particles.alpha\" = [0.9, -3]\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "bad.toml:3:27: key `particles.alpha`: in the base scene"),
        ("scene = \"CAMPFIRE\"\n[[point]]\n\"domain.width\" = -2\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "bad.toml:3:18: key `domain.width`: in the base scene"),
        ("scene = \"CAMPFIRE\"\nbogus = 1\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "key `bogus`: unknown key"),
        ("scene = \"CAMPFIRE\"\n[[stat]]\nname = \"../../x\"\ncolumn = \"flame\"\n", "key `stat[0].name`: must be a word"),
        ("scene = \"CAMPFIRE\"\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n[[stat]]\nname = \"f\"\ncolumn = \"smoke\"\n", "two statistics are named `f`"),
        ("scene = \"CAMPFIRE\"\nseed_list = []\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "seed_list is empty"),
        ("scene = \"CAMPFIRE\"\nseed_list = [1.5]\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n", "seeds must be distinct whole numbers"),
        ("scene = \"CAMPFIRE\"\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\nmean = [1.5, 3]\n", "must be two steps [a, b], a <= b"),
    ] {
        let campfire = format!("{}/experiments/campfire.toml", env!("CARGO_MANIFEST_DIR"));
        let f = d.join("bad.toml");
        std::fs::write(&f, text.replace("CAMPFIRE", &campfire)).unwrap();
        refused(&["sweep", "plan", f.to_str().unwrap()], words);
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A point's value is handed on whole: an array stays an array.
#[test]
fn a_point_value_is_passed_whole() {
    let d = tmp("point");
    let campfire = format!("{}/experiments/campfire.toml", env!("CARGO_MANIFEST_DIR"));
    let f = d.join("p.toml");
    let text = format!("scene = \"{campfire}\"\nsteps = 5\n[[point]]\n\"output.trace_particles\" = [1, 2]\n[[stat]]\nname = \"f\"\ncolumn = \"flame\"\n");
    std::fs::write(&f, text).unwrap();
    let out = ok(&["sweep", "plan", f.to_str().unwrap()], &[]);
    assert!(out.contains("output.trace_particles=[1, 2]"), "{out}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn slurm_scripts_are_an_array_and_a_merge_after_it() {
    let d = tmp("slurm");
    let dir = d.join("s");
    let out = ok(
        &[
            "sweep",
            "slurm",
            TINY,
            "--shards",
            "3",
            "--out",
            dir.to_str().unwrap(),
            "--partition",
            "debug",
            "--time",
            "00:10:00",
            "--mem",
            "1G",
        ],
        &[],
    );
    assert!(
        out.contains("submit.sh") && out.contains("--dependency=afterok"),
        "{out}"
    );
    let run = read(&dir.join("slurm/run.sbatch"));
    for want in [
        "#SBATCH --array=0-2",
        "#SBATCH --partition=debug",
        "#SBATCH --time=00:10:00",
        "#SBATCH --mem=1G",
        "#SBATCH --chdir=",
        "sweep run",
        "--shard \"$SLURM_ARRAY_TASK_ID/3\"",
    ] {
        assert!(run.contains(want), "run.sbatch lacks `{want}`:\n{run}");
    }
    let merge = read(&dir.join("slurm/merge.sbatch"));
    assert!(
        merge.contains("sweep merge") && !merge.contains("--array"),
        "{merge}"
    );
    let submit = read(&dir.join("slurm/submit.sh"));
    assert!(
        submit.contains("--dependency=afterok:\"$array\""),
        "{submit}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Mean, sample sd and the t interval: for 1, 2, 3 the mean is 2, the sd 1, the half
/// width t(0.975, 2) / sqrt(3) = 4.303 / sqrt(3).
#[test]
fn the_interval_over_seeds_is_students() {
    let (m, sd, lo, hi) = mean_sd_ci(&[1.0, 2.0, 3.0]);
    assert_eq!((m, sd), (2.0, 1.0));
    let half = 4.303 / 3f64.sqrt();
    assert!((hi - 2.0 - half).abs() < 1e-12 && (2.0 - lo - half).abs() < 1e-12);
    let (m, sd, lo, _) = mean_sd_ci(&[5.0]);
    assert_eq!(m, 5.0);
    assert!(sd.is_nan() && lo.is_nan(), "one seed has no spread");
}

/// Shards started at the same moment into a new folder take it up together.
#[test]
fn shards_started_together_share_a_new_folder() {
    let d = tmp("race");
    for round in 0..8 {
        let dir = d.join(format!("r{round}"));
        let kids: Vec<std::process::Child> = (0..3)
            .map(|i| {
                Command::new(BIN)
                    .args(["sweep", "run", TINY, "--out", dir.to_str().unwrap()])
                    .args(["--shard", &format!("{i}/3")])
                    .env_remove("SLURM_ARRAY_TASK_ID")
                    .env_remove("SLURM_ARRAY_TASK_COUNT")
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for k in kids {
            let o = k.wait_with_output().unwrap();
            assert!(
                o.status.success(),
                "round {round}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        ok(&["sweep", "merge", dir.to_str().unwrap()], &[]);
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A folder holding only what a sweep's set-up writes (a temporary sweep.json.PID, points/,
/// the marker) is taken up; one holding anything else is refused and left as it was.
#[test]
fn a_folder_being_set_up_is_taken_and_a_foreign_one_refused() {
    let d = tmp("setup");
    let half = d.join("half");
    std::fs::create_dir_all(half.join("points")).unwrap();
    std::fs::write(half.join("sweep.json.12345"), "{").unwrap();
    ok(
        &["sweep", "run", TINY, "--out", half.to_str().unwrap()],
        &[],
    );
    let foreign = d.join("foreign");
    std::fs::create_dir_all(foreign.join("points")).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let o = kaen(
        &["sweep", "run", TINY, "--out", foreign.to_str().unwrap()],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is a folder kaen's sweeps did not write"),
        "{err}"
    );
    assert_eq!(read(&foreign.join("notes.txt")), "mine");
    assert!(!foreign.join("sweep.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// Each case counts its own saturations: with more cases than threads, the counts in every
/// case's summary.json are those of the same run alone. (The sweep runs each case on a
/// pool of its own: in one shared pool a thread waiting within a pass of one case may run
/// a whole other case there, whose saturations would go to that pass. That race is rare:
/// this test did not see it in eleven runs of the shared pool, at two and four threads,
/// with 6 and 20 cases, so it guards the counts, not the race; `run::sweep`'s unit test
/// checks the scheduling.)
#[test]
fn each_case_counts_its_own_saturations() {
    let d = tmp("saturations");
    let campfire = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    // alpha = 1 and beta far above campfire's: the heat of eq. (8) runs away and
    // saturates.
    let sweep = d.join("hot.toml");
    let text = format!(
        "name = \"hot\"\nscene = \"{campfire}\"\nsteps = 40\nseeds = 3\n\n[grid]\n\
         \"particles.alpha\" = [1.0]\n\"particles.beta\" = [0.3, 1.0]\n\n\
         [[stat]]\nname = \"flames\"\ncolumn = \"flame\"\n"
    );
    std::fs::write(&sweep, text).unwrap();
    let out = d.join("out");
    let (s, o) = (sweep.to_str().unwrap(), out.to_str().unwrap());
    let said = ok(&["sweep", "run", s, "--out", o, "--threads", "4"], &[]);
    assert!(said.contains("6 runs done"), "{said}");
    let json = |p: &Path| -> serde_json::Value { serde_json::from_str(&read(p)).unwrap() };
    let mut cases = 0;
    for e in std::fs::read_dir(out.join("points")).unwrap() {
        let case = e.unwrap().path();
        let point = json(&case.join("point.json"));
        let swept = json(&case.join("summary.json"))["saturations"]
            .as_u64()
            .unwrap();
        let alone = d.join(format!("alone-{cases}"));
        let seed = point["seed"].to_string();
        let mut run = vec!["run", campfire, "--steps", "40", "--seed", &seed, "--quiet"];
        for set in point["sets"].as_array().unwrap() {
            run.extend(["--set", set.as_str().unwrap()]);
        }
        ok(
            &[&run[..], &["--out", alone.to_str().unwrap()]].concat(),
            &[],
        );
        let want = json(&alone.join("summary.json"))["saturations"]
            .as_u64()
            .unwrap();
        assert!(want > 0, "{}: the case saturates", case.display());
        assert_eq!(swept, want, "{}: {point}", case.display());
        cases += 1;
    }
    assert_eq!(cases, 6);
    let _ = std::fs::remove_dir_all(&d);
}
