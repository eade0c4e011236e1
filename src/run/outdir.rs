//! Output folders that never lose a user's data.
//!
//! Every command that writes a folder (`run`, `accuracy`, `scaling`) writes it as
//! `<parent>/<leaf>.partial-<pid>` and publishes it only when complete. The rules, checked
//! before any work starts and again at the moment of publishing:
//!
//! - an absent path, or an empty folder, is simply taken;
//! - an existing folder is replaced only if kaen wrote it (it holds the [`MARKER`] file, or a
//!   `summary.json` that names a `kaen_version`), and then by a swap: the old folder is renamed
//!   aside (`<leaf>.old-<pid>`), the new one renamed in, and only then is the old one
//!   removed, so a kill at any moment leaves the old output or the new one whole, in place or
//!   beside it (never half of one);
//! - any other existing folder, or a symbolic link, is refused unless `--force` is given;
//! - a regular file is always refused, and so are, even with `--force`, `/`, the home folder,
//!   the working directory or any folder above it, and a folder that holds an input file (the
//!   scene or ladder);
//! - leftovers of a dead process (`<leaf>.partial-<pid>` and `<leaf>.old-<pid>` that hold the
//!   marker) are removed by the next command that writes to the same place, which says so.
//!
//! A refusal is [`RunError::Refused`]: one line, exit status 2.

use super::RunError;
use std::path::{Component, Path, PathBuf};

/// The file that marks a folder as kaen's own: kaen may replace a folder that holds it.
pub const MARKER: &str = ".kaen-output";

/// What the caller allows and what must never be replaced.
#[derive(Clone, Debug, Default)]
pub struct Guard {
    /// Replace an existing folder kaen did not write (`--force`); the paths that are never
    /// replaced stay refused.
    pub force: bool,
    /// Input files (scene, ladder): a folder that holds one is never replaced.
    pub inputs: Vec<PathBuf>,
}

/// An output folder being written: `partial` now, `target` once published.
#[derive(Debug)]
pub struct OutDir {
    target: PathBuf,
    partial: PathBuf,
    aside: PathBuf,
    guard: Guard,
}

/// What stands at the target path.
#[derive(Debug, PartialEq)]
enum Existing {
    Absent,
    EmptyDir,
    KaenOutput,
    /// Something kaen did not write, in words (for the refusal).
    Foreign(&'static str),
}

/// Prepares `target`, lets `write` fill the partial folder, and publishes it; a failed
/// `write` leaves nothing behind. This is how every command writes a folder.
pub fn write_into<T>(
    target: &Path,
    guard: Guard,
    write: impl FnOnce(&Path) -> Result<T, RunError>,
) -> Result<T, RunError> {
    let dir = OutDir::prepare(target, guard)?;
    match write(dir.path()) {
        Ok(v) => {
            dir.publish()?;
            Ok(v)
        }
        Err(e) => {
            dir.discard();
            Err(e)
        }
    }
}

impl OutDir {
    /// Checks `target` and creates the partial folder beside it (with the marker). Nothing is
    /// created or removed when the target is refused, except stale leftovers of dead runs.
    pub fn prepare(target: &Path, guard: Guard) -> Result<OutDir, RunError> {
        let leaf = check(target, &guard)?;
        let parent = parent_of(target);
        std::fs::create_dir_all(parent).map_err(io(parent))?;
        remove_stale(parent, &leaf);
        let pid = std::process::id();
        let dir = OutDir {
            target: target.to_path_buf(),
            partial: parent.join(format!("{leaf}.partial-{pid}")),
            aside: parent.join(format!("{leaf}.old-{pid}")),
            guard,
        };
        for own in [&dir.partial, &dir.aside] {
            if own.exists() {
                remove_own(own)?;
            }
        }
        std::fs::create_dir(&dir.partial).map_err(io(&dir.partial))?;
        let marker = dir.partial.join(MARKER);
        std::fs::write(&marker, marker_text()).map_err(io(&marker))?;
        Ok(dir)
    }

    /// The folder to write into until [`OutDir::publish`].
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// Moves the finished folder into place (see the module's rules). On a refusal the
    /// partial folder is left where it is and the message says where.
    pub fn publish(self) -> Result<PathBuf, RunError> {
        if let Err(e) = check_replaceable(&self.target, &self.guard) {
            let msg = format!("{e}; the new output is left in {}", self.partial.display());
            return Err(RunError::Refused(msg));
        }
        let old = match classify(&self.target) {
            Existing::Absent => None,
            _ => {
                std::fs::rename(&self.target, &self.aside).map_err(io(&self.target))?;
                Some(&self.aside)
            }
        };
        if let Err(e) = std::fs::rename(&self.partial, &self.target) {
            if let Some(old) = old {
                let _ = std::fs::rename(old, &self.target);
            }
            return Err(io(&self.target)(e));
        }
        if let Some(old) = old {
            std::fs::remove_dir_all(old).map_err(io(old))?;
        }
        Ok(self.target)
    }

    /// Removes the partial folder of a run that failed (it holds only what kaen wrote).
    pub fn discard(self) {
        let _ = std::fs::remove_dir_all(&self.partial);
    }
}

/// The process writing `dir`, if it is a `<leaf>.partial-<pid>` folder of a live process
/// other than this one.
pub fn live_writer(dir: &Path) -> Option<u32> {
    let name = dir.file_name()?.to_string_lossy().into_owned();
    let pid: u32 = name.rsplit_once(".partial-")?.1.parse().ok()?;
    (pid != std::process::id() && !process_is_gone(pid)).then_some(pid)
}

/// After `kaen resume` of a folder left by a run that was killed (`<leaf>.partial-<pid>`
/// of a process that has ended): moves it into place as that run would have (the same
/// rules: see the module). Any other folder was resumed where it is.
pub fn publish_resumed(dir: &Path, scene_file: &str) -> Result<PathBuf, RunError> {
    let Some(name) = dir.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(dir.to_path_buf());
    };
    let Some((leaf, pid)) = name.rsplit_once(".partial-") else {
        return Ok(dir.to_path_buf());
    };
    let Ok(pid) = pid.parse::<u32>() else {
        return Ok(dir.to_path_buf());
    };
    if pid == std::process::id() || !process_is_gone(pid) {
        return Ok(dir.to_path_buf());
    }
    let parent = parent_of(dir);
    // A run that has been written there since is not replaced: the resumed one stays put.
    if classify(&parent.join(leaf)) != Existing::Absent {
        eprintln!(
            "kaen: {} already holds a run; the resumed run stays in {}",
            parent.join(leaf).display(),
            dir.display()
        );
        return Ok(dir.to_path_buf());
    }
    let me = std::process::id();
    let out = OutDir {
        target: parent.join(leaf),
        partial: dir.to_path_buf(),
        aside: parent.join(format!("{leaf}.old-{me}")),
        guard: Guard {
            force: false,
            inputs: vec![PathBuf::from(scene_file)],
        },
    };
    out.publish()
}

/// Checks a single output file (`kaen render --out FILE`): absent, or a file kaen wrote
/// (a PNG it made, `kaen_png`), or anything but a folder with `force`.
pub fn check_file(
    target: &Path,
    force: bool,
    kaen_png: impl Fn(&Path) -> bool,
) -> Result<(), RunError> {
    let meta = match std::fs::symlink_metadata(target) {
        Err(_) => return Ok(()),
        Ok(m) => m,
    };
    if meta.is_dir() {
        return Err(refuse(target, "is a folder, not a file"));
    }
    if force || (meta.is_file() && kaen_png(target)) {
        return Ok(());
    }
    Err(refuse(
        target,
        "exists and is not a picture kaen wrote; refusing to overwrite it (--force to replace it)",
    ))
}

/// The checks of [`OutDir::prepare`] alone, for a command to make before its work starts
/// (it writes with [`write_into`] at the end, which checks again). Returns the folder's name.
pub fn check(target: &Path, guard: &Guard) -> Result<String, RunError> {
    check_replaceable(target, guard)?;
    match target.components().next_back() {
        Some(Component::Normal(s)) => Ok(s.to_string_lossy().into_owned()),
        _ => Err(refuse(target, "does not end in a folder name")),
    }
}

fn check_replaceable(target: &Path, guard: &Guard) -> Result<(), RunError> {
    match std::fs::symlink_metadata(target) {
        Err(_) => return Ok(()),
        Ok(m) if m.is_file() => {
            return Err(refuse(
                target,
                "is a file, not a folder; refusing to replace it",
            ))
        }
        Ok(_) => {}
    }
    if let Some(why) = never_replaced(target, &guard.inputs) {
        return Err(refuse(
            target,
            &format!("{why}; kaen never replaces it, even with --force"),
        ));
    }
    match classify(target) {
        Existing::Foreign(what) if !guard.force => Err(refuse(
            target,
            &format!(
                "{what}; refusing to replace it (choose another --out, or --force to replace it)"
            ),
        )),
        _ => Ok(()),
    }
}

/// Why an existing path must never be replaced, if it must not.
fn never_replaced(target: &Path, inputs: &[PathBuf]) -> Option<String> {
    let canon = std::fs::canonicalize(target).ok()?;
    if canon.parent().is_none() {
        return Some("is the root folder".into());
    }
    let home = std::env::var_os("HOME").and_then(|h| std::fs::canonicalize(h).ok());
    if home.as_deref() == Some(canon.as_path()) {
        return Some("is the home folder".into());
    }
    if let Ok(cwd) = std::env::current_dir().and_then(std::fs::canonicalize) {
        if cwd == canon {
            return Some("is the working directory".into());
        }
        if cwd.starts_with(&canon) {
            return Some("holds the working directory".into());
        }
    }
    inputs
        .iter()
        .filter_map(|f| std::fs::canonicalize(f).ok())
        .find(|f| f.starts_with(&canon))
        .map(|f| format!("holds the input file {}", f.display()))
}

fn classify(target: &Path) -> Existing {
    let meta = match std::fs::symlink_metadata(target) {
        Err(_) => return Existing::Absent,
        Ok(m) => m,
    };
    if meta.file_type().is_symlink() {
        return Existing::Foreign("is a symbolic link");
    }
    if !meta.is_dir() {
        return Existing::Foreign("is not a folder");
    }
    if is_kaen_output(target) {
        return Existing::KaenOutput;
    }
    let empty = std::fs::read_dir(target).is_ok_and(|mut e| e.next().is_none());
    match empty {
        true => Existing::EmptyDir,
        false => Existing::Foreign(
            "is a folder kaen did not write (it has no .kaen-output marker or kaen summary.json)",
        ),
    }
}

/// A folder kaen wrote: the marker, or (outputs of versions before the marker) a
/// `summary.json` that names a kaen version.
pub fn is_kaen_output(dir: &Path) -> bool {
    if dir.join(MARKER).is_file() {
        return true;
    }
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("kaen_version").is_some())
}

/// Removes `<leaf>.partial-<pid>` and `<leaf>.old-<pid>` folders in `parent` that kaen
/// wrote and whose process is gone, saying so on stderr.
fn remove_stale(parent: &Path, leaf: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let mut stale: Vec<(PathBuf, u32)> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let rest = name.strip_prefix(leaf)?;
            let pid = rest
                .strip_prefix(".partial-")
                .or_else(|| rest.strip_prefix(".old-"))?;
            Some((e.path(), pid.parse::<u32>().ok()?))
        })
        .filter(|(p, pid)| *pid != std::process::id() && process_is_gone(*pid) && is_kaen_output(p))
        .collect();
    stale.sort();
    for (p, pid) in stale {
        if p.join(super::checkpoint::DIR).is_dir() {
            eprintln!(
                "kaen: kept {}, left by process {pid}, which has ended: it holds checkpoints (`kaen resume {}` continues it)",
                p.display(),
                p.display()
            );
            continue;
        }
        if std::fs::remove_dir_all(&p).is_ok() {
            eprintln!(
                "kaen: removed {}, left by process {pid}, which has ended",
                p.display()
            );
        }
    }
}

/// Whether no process `pid` runs. Known only where `/proc` lists processes; elsewhere the
/// answer is "not known to be gone", so nothing is removed.
fn process_is_gone(pid: u32) -> bool {
    Path::new("/proc/self").exists() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Removes a folder of this process's own name, only if kaen wrote it.
fn remove_own(p: &Path) -> Result<(), RunError> {
    if !is_kaen_output(p) {
        return Err(refuse(p, "is in the way and kaen did not write it"));
    }
    std::fs::remove_dir_all(p).map_err(io(p))
}

fn parent_of(target: &Path) -> &Path {
    target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

fn marker_text() -> String {
    format!(
        "This folder was written by kaen {}. kaen replaces it when asked to write here again.\n",
        env!("CARGO_PKG_VERSION")
    )
}

fn refuse(target: &Path, why: &str) -> RunError {
    RunError::Refused(format!("--out {}: {why}", target.display()))
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("kaen-outdir-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn classify_tells_kaen_outputs_from_others() {
        let d = tmp("classify");
        assert_eq!(classify(&d.join("none")), Existing::Absent);
        std::fs::create_dir(d.join("empty")).unwrap();
        assert_eq!(classify(&d.join("empty")), Existing::EmptyDir);
        std::fs::create_dir(d.join("mine")).unwrap();
        std::fs::write(d.join("mine").join(MARKER), "x").unwrap();
        assert_eq!(classify(&d.join("mine")), Existing::KaenOutput);
        std::fs::create_dir(d.join("old")).unwrap();
        std::fs::write(d.join("old/summary.json"), r#"{"kaen_version":"0.1.0"}"#).unwrap();
        assert_eq!(classify(&d.join("old")), Existing::KaenOutput);
        std::fs::create_dir(d.join("user")).unwrap();
        std::fs::write(d.join("user/summary.json"), r#"{"thesis":1}"#).unwrap();
        assert!(matches!(classify(&d.join("user")), Existing::Foreign(_)));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn publish_swaps_and_keeps_nothing_aside() {
        let d = tmp("swap");
        let target = d.join("out");
        for round in 0..2 {
            let o = OutDir::prepare(&target, Guard::default()).unwrap();
            std::fs::write(o.path().join("n.txt"), round.to_string()).unwrap();
            o.publish().unwrap();
            assert_eq!(
                std::fs::read_to_string(target.join("n.txt")).unwrap(),
                round.to_string()
            );
        }
        let left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("out")]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_stale_partial_of_a_dead_process_is_removed_and_a_foreign_one_kept() {
        let d = tmp("stale");
        // No process has pid u32::MAX - 1 (Linux pids stay below 2^22).
        let dead = d.join(format!("out.partial-{}", u32::MAX - 1));
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dead.join(MARKER), "x").unwrap();
        let foreign = d.join(format!("out.old-{}", u32::MAX - 2));
        std::fs::create_dir(&foreign).unwrap();
        std::fs::write(foreign.join("data.txt"), "keep").unwrap();
        let o = OutDir::prepare(&d.join("out"), Guard::default()).unwrap();
        if Path::new("/proc/self").exists() {
            assert!(!dead.exists());
        } else {
            crate::skip::skipped("no /proc, so dead processes cannot be told from live ones");
        }
        assert!(foreign.join("data.txt").exists());
        o.discard();
        let _ = std::fs::remove_dir_all(&d);
    }
}
