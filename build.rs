//! Records where the binary came from, for summary.json and `kaen --version`: the git commit
//! (or "unknown" outside a git checkout, e.g. a crate tarball) and the compiler's version.

use std::process::Command;

fn output(cmd: &str, args: &[&str]) -> Option<String> {
    let o = Command::new(cmd).args(args).output().ok()?;
    let s = String::from_utf8(o.stdout).ok()?.trim().to_string();
    (o.status.success() && !s.is_empty()).then_some(s)
}

/// FNV-1a, 64 bits (no hasher crate in a build script).
fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x0100_0000_01b3);
    }
}

/// Every `.rs` file under `dir`, sorted, except the runner (`src/run`) and the command
/// (`src/main.rs`), which write outputs but change no bit of the state.
fn rule_sources(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.ends_with("src/run") || p.ends_with("src/main.rs") {
            continue;
        }
        if p.is_dir() {
            rule_sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The rules hash of checkpoints: the simulation's source files and the locked dependency
/// versions (a checkpoint is resumed only by a binary that computes the same bits).
fn rules_hash() -> String {
    let mut files = Vec::new();
    rule_sources(std::path::Path::new("src"), &mut files);
    files.sort();
    files.push("Cargo.lock".into());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in &files {
        fnv(&mut h, f.to_string_lossy().as_bytes());
        fnv(&mut h, &std::fs::read(f).unwrap_or_default());
    }
    format!("{h:016x}")
}

fn main() {
    println!("cargo:rustc-env=KAEN_RULES_HASH={}", rules_hash());
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.lock");
    let commit = output("git", &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=KAEN_GIT_COMMIT={commit}");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = output(&rustc, &["--version"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=KAEN_RUSTC={version}");
    // Rebuilt when the checked-out commit moves (HEAD, the branch it names, packed refs).
    for p in ["HEAD", "packed-refs"] {
        if let Some(path) = output("git", &["rev-parse", "--git-path", p]) {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    if let Some(r) = output("git", &["symbolic-ref", "-q", "HEAD"]) {
        if let Some(path) = output("git", &["rev-parse", "--git-path", &r]) {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
