//! Checkpoints of a run (`kaen run --checkpoint-every K`) and resuming from them
//! (`kaen resume DIR`).
//!
//! A checkpoint is `checkpoints/step_NNNNNNNN.ckpt` in the run's folder, written whole
//! (to a temporary name, then renamed). Its layout, all integers little-endian:
//!
//! ```text
//! "KAEN-CKPT\n"  u32 format  u64 n  header (n bytes of JSON)
//! u64 m  tape (m bytes: the world, exactly the bytes its state hash digests)
//! u64 m  output state (m bytes: the recorder's in-memory series and traces, postcard)
//! u64 digest of every byte before it
//! ```
//!
//! The header names the step, the state hash, the scene (its text, the command-line
//! overrides and the hash of the scene as resolved), the rules hash of the binary
//! ([`crate::RULES_HASH`]), the engine's saturation counters and the length of every CSV at
//! that step. Resuming truncates each CSV to its length, restores the world and the counters,
//! and runs on: the same bits as a run that was never stopped.

use super::{Recorded, RunError};
use crate::hash::{hex, StateHasher};
use crate::num::Real;
use crate::scene::params::Params;
use crate::scene::Scene;
use crate::state::World;
use crate::step::{Engine, Pass};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 10] = b"KAEN-CKPT\n";
/// The layout above; a checkpoint of another format is refused. Format 2: the output
/// state's frames carry the last frame's ridge profile.
pub const FORMAT: u32 = 2;
/// The folder of a run's checkpoints.
pub const DIR: &str = "checkpoints";

/// What the scene was run with besides its file (the command line's overrides).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Overrides {
    pub steps: Option<u64>,
    pub seed: Option<u64>,
    pub numeric: Option<String>,
    /// `--max-particles` (not part of the scene's hash).
    pub max_particles: Option<u64>,
    /// `--set KEY=VALUE`, in order.
    #[serde(default)]
    pub sets: Vec<String>,
}

/// The scene of a run as a checkpoint keeps it: enough to load it again exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneSource {
    /// The scene file's path as given (for messages).
    pub file: String,
    /// The file's text when the run started.
    pub text: String,
    pub overrides: Overrides,
}

impl SceneSource {
    /// The scene: the text loaded as the file it came from, with the overrides.
    pub fn load(&self) -> Result<Scene, crate::scene::SceneError> {
        let o = &self.overrides;
        let mut sc = crate::scene::load_str_with(&self.file, &self.text, &o.sets)?;
        if let Some(n) = o.steps {
            sc.steps = n;
        }
        if let Some(s) = o.seed {
            sc.seed = s;
        }
        if let Some(f) = o.numeric.as_deref().and_then(crate::num::Numeric::parse) {
            sc.numeric = f;
        }
        if let Some(m) = o.max_particles {
            sc.max_particles = m;
        }
        Ok(sc)
    }
}

/// The run's scene, written into `checkpoints/` when the run starts (and again by each
/// resume, with its steps): the scene every checkpoint of the folder must be of.
const SCENE_RECORD: &str = "scene.json";

pub fn write_scene_record(dir: &Path, source: &SceneSource) -> Result<(), RunError> {
    let ck = dir.join(DIR);
    std::fs::create_dir_all(&ck).map_err(io(&ck))?;
    let path = ck.join(SCENE_RECORD);
    let text = serde_json::to_string_pretty(source).map_err(|e| RunError::Io(e.to_string()))?;
    std::fs::write(&path, text + "\n").map_err(io(&path))
}

pub fn read_scene_record(dir: &Path) -> Result<SceneSource, RunError> {
    let path = dir.join(DIR).join(SCENE_RECORD);
    let text = std::fs::read_to_string(&path).map_err(|e| bad(&path, e))?;
    serde_json::from_str(&text).map_err(|e| bad(&path, format!("cannot be read: {e}")))
}

/// The hash of a scene as resolved (every default filled in), without its steps (which a
/// resume may extend) and its file name.
pub fn scene_hash(sc: &Scene) -> u64 {
    let mut v = serde_json::to_value(sc).unwrap_or_default();
    if let Some(o) = v.as_object_mut() {
        o.remove("steps");
        o.remove("file");
    }
    let mut h = StateHasher::new();
    h.write_bytes(v.to_string().as_bytes());
    h.finish()
}

/// How the run writes what it writes besides its CSVs (a resumed run goes on the same way).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Settings {
    pub checkpoint_every: u64,
    pub dump_every: Option<u64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Header {
    pub format: u32,
    pub kaen_version: String,
    pub git_commit: String,
    pub rules_hash: String,
    pub scene_hash: String,
    pub scene: SceneSource,
    pub checkpoint_every: Option<u64>,
    pub dump_every: Option<u64>,
    pub numeric: String,
    pub step: u64,
    pub state_hash: String,
    pub saturations: u64,
    /// Each pass's saturations so far, by name.
    pub pass_saturations: BTreeMap<String, u64>,
    /// Each CSV of the run (path relative to the folder) and its length in bytes.
    pub csv_lengths: BTreeMap<String, u64>,
}

/// A checkpoint read back.
pub struct Checkpoint {
    pub path: PathBuf,
    pub header: Header,
    pub tape: Vec<u8>,
    pub recorded: Recorded,
}

fn bad(path: &Path, msg: impl std::fmt::Display) -> RunError {
    RunError::Refused(format!("{}: {msg}", path.display()))
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

/// Writes the checkpoint of the engine's current step into `dir/checkpoints`.
pub fn write<N: Real>(
    dir: &Path,
    source: &SceneSource,
    settings: Settings,
    scene: &Scene,
    eng: &Engine<N>,
    recorded: &Recorded,
) -> Result<PathBuf, RunError> {
    let w = &eng.world;
    let header = Header {
        format: FORMAT,
        kaen_version: env!("CARGO_PKG_VERSION").into(),
        git_commit: crate::GIT_COMMIT.into(),
        rules_hash: crate::RULES_HASH.into(),
        scene_hash: hex(scene_hash(scene)),
        scene: source.clone(),
        checkpoint_every: Some(settings.checkpoint_every),
        dump_every: settings.dump_every,
        numeric: N::NAME.into(),
        step: w.step,
        state_hash: hex(w.hash()),
        saturations: eng.saturations,
        pass_saturations: Pass::ALL
            .iter()
            .map(|p| (p.name().to_string(), eng.pass_saturations[p.index()]))
            .collect(),
        csv_lengths: csv_lengths(dir)?,
    };
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&FORMAT.to_le_bytes());
    let json = serde_json::to_vec(&header).map_err(|e| RunError::Io(e.to_string()))?;
    let rec = postcard::to_stdvec(recorded).map_err(|e| RunError::Io(e.to_string()))?;
    for part in [&json, &w.to_tape(), &rec] {
        b.extend_from_slice(&(part.len() as u64).to_le_bytes());
        b.extend_from_slice(part);
    }
    let mut h = StateHasher::new();
    h.write_bytes(&b);
    b.extend_from_slice(&h.finish().to_le_bytes());
    let ck = dir.join(DIR);
    std::fs::create_dir_all(&ck).map_err(io(&ck))?;
    let path = ck.join(format!("step_{:08}.ckpt", w.step));
    let tmp = path.with_extension("ckpt.partial");
    std::fs::write(&tmp, &b).map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))?;
    Ok(path)
}

/// Every CSV under `dir` (not in checkpoints/), relative path and length.
fn csv_lengths(dir: &Path) -> Result<BTreeMap<String, u64>, RunError> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).map_err(io(&d))?.flatten() {
            let p = e.path();
            if p.is_dir() && !p.ends_with(DIR) {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "csv") {
                let len = e.metadata().map_err(io(&p))?.len();
                let rel = p.strip_prefix(dir).unwrap_or(&p);
                out.insert(rel.to_string_lossy().into_owned(), len);
            }
        }
    }
    Ok(out)
}

/// Reads and checks a checkpoint file's layout and digest (not yet its scene or rules).
pub fn read(path: &Path) -> Result<Checkpoint, RunError> {
    let b = std::fs::read(path).map_err(io(path))?;
    if b.len() < MAGIC.len() + 4 + 8 || &b[..MAGIC.len()] != MAGIC {
        return Err(bad(path, "is not a kaen checkpoint"));
    }
    let format = u32::from_le_bytes(b[10..14].try_into().unwrap_or([0; 4]));
    if format != FORMAT {
        return Err(bad(
            path,
            format!("is a checkpoint of format {format}; this kaen reads format {FORMAT}"),
        ));
    }
    let (body, digest) = b.split_at(b.len() - 8);
    let mut h = StateHasher::new();
    h.write_bytes(body);
    if h.finish().to_le_bytes() != digest {
        return Err(bad(
            path,
            "is damaged (its digest does not match its bytes)",
        ));
    }
    let mut t = crate::state::Tape::new(&body[14..]);
    let mut part = || -> Result<&[u8], RunError> {
        let n = t
            .len(1)
            .map_err(|e| bad(path, format!("is damaged: {e}")))?;
        t.bytes(n)
            .map_err(|e| bad(path, format!("is damaged: {e}")))
    };
    let header: Header = serde_json::from_slice(part()?)
        .map_err(|e| bad(path, format!("has a header kaen cannot read: {e}")))?;
    let tape = part()?.to_vec();
    let recorded = postcard::from_bytes(part()?)
        .map_err(|e| bad(path, format!("has output state kaen cannot read: {e}")))?;
    Ok(Checkpoint {
        path: path.to_path_buf(),
        header,
        tape,
        recorded,
    })
}

/// The checkpoints of a run folder, by step.
pub fn list(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut v: Vec<(u64, PathBuf)> = std::fs::read_dir(dir.join(DIR))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let step = name.strip_prefix("step_")?.strip_suffix(".ckpt")?;
            // A folder of that name is not a checkpoint.
            let file = e.file_type().ok()?.is_file();
            file.then_some(())?;
            Some((step.parse().ok()?, e.path()))
        })
        .collect();
    v.sort();
    v
}

impl Checkpoint {
    /// Refuses a checkpoint that this binary cannot continue for `scene`: other rules,
    /// another scene, another format.
    pub fn check(&self, scene: &Scene, numeric: &str) -> Result<(), RunError> {
        let h = &self.header;
        if h.rules_hash != crate::RULES_HASH {
            return Err(bad(
                &self.path,
                format!(
                    "was written by kaen {} ({}) with rules hash {}; this binary's rules hash is {}: resume it with that kaen",
                    h.kaen_version, h.git_commit, h.rules_hash, crate::RULES_HASH
                ),
            ));
        }
        if h.scene_hash != hex(scene_hash(scene)) {
            return Err(bad(
                &self.path,
                format!(
                    "was written for another scene (scene hash {}; this run's scene {} has {})",
                    h.scene_hash,
                    scene.file,
                    hex(scene_hash(scene))
                ),
            ));
        }
        if h.numeric != numeric {
            return Err(bad(
                &self.path,
                format!("holds an {} state; the scene runs in {numeric}", h.numeric),
            ));
        }
        Ok(())
    }

    /// The engine at the checkpoint's step: the world from the tape (its hash checked), and
    /// the saturation counters.
    pub fn engine<N: Real>(&self, params: Params<N>) -> Result<Engine<N>, RunError> {
        let world = World::from_tape(&self.tape, &params)
            .map_err(|e| bad(&self.path, format!("holds a state kaen cannot read: {e}")))?;
        if hex(world.hash()) != self.header.state_hash {
            return Err(bad(
                &self.path,
                "holds a state whose hash is not its header's",
            ));
        }
        let mut eng = Engine::new(params);
        eng.world = world;
        eng.saturations = self.header.saturations;
        for p in Pass::ALL {
            eng.pass_saturations[p.index()] = self
                .header
                .pass_saturations
                .get(p.name())
                .copied()
                .unwrap_or(0);
        }
        Ok(eng)
    }

    /// Everything [`Checkpoint::rewind`] and the resumed run need, checked before anything
    /// is changed: each CSV opens for writing and is at least its length at the checkpoint,
    /// and each frame the GIF is made again from is there. A resume refused here leaves the
    /// folder as it was.
    pub fn check_rewind(&self, dir: &Path) -> Result<(), RunError> {
        for (rel, &len) in &self.header.csv_lengths {
            let p = dir.join(rel);
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .map_err(|e| bad(&p, format!("cannot be resumed: {e}")))?;
            let now = f.metadata().map_err(io(&p))?.len();
            if now < len {
                return Err(bad(
                    &p,
                    format!("is shorter ({now} bytes) than at the checkpoint ({len} bytes)"),
                ));
            }
        }
        for (step, _) in self.recorded.frames.iter().flat_map(|f| f.frame_steps()) {
            let p = dir.join("frames").join(format!("{step:05}.png"));
            if !p.is_file() {
                return Err(bad(
                    &p,
                    "is missing: the GIF cannot be made again without it",
                ));
            }
        }
        Ok(())
    }

    /// Cuts every CSV of the run back to its length at the checkpoint, and removes what the
    /// run wrote after it (frames, dumps, the plots and summary, later checkpoints last).
    /// [`Checkpoint::check_rewind`] first.
    pub fn rewind(&self, dir: &Path) -> Result<(), RunError> {
        for (rel, &len) in &self.header.csv_lengths {
            let p = dir.join(rel);
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .map_err(io(&p))?;
            f.set_len(len).map_err(io(&p))?;
        }
        let step = self.header.step;
        for (sub, digits) in [("frames", 5usize), ("dumps", 8)] {
            for e in std::fs::read_dir(dir.join(sub))
                .into_iter()
                .flatten()
                .flatten()
            {
                let name = e.file_name().to_string_lossy().into_owned();
                // Steps are written in at least `digits` digits (more past 10^digits).
                let n: Option<u64> = name
                    .trim_start_matches("state_")
                    .split('.')
                    .next()
                    .filter(|d| d.len() >= digits)
                    .and_then(|d| d.parse().ok());
                if n.is_some_and(|n| n > step) && e.path().is_file() {
                    std::fs::remove_file(e.path()).map_err(io(&e.path()))?;
                }
            }
        }
        // The plots are drawn again at the end; one of a step after the checkpoint would stay.
        for e in std::fs::read_dir(dir.join("plots"))
            .into_iter()
            .flatten()
            .flatten()
        {
            if e.path().is_file() {
                std::fs::remove_file(e.path()).map_err(io(&e.path()))?;
            }
        }
        let summary = dir.join("summary.json");
        if summary.exists() {
            std::fs::remove_file(&summary).map_err(io(&summary))?;
        }
        for (s, p) in list(dir) {
            if s > step {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
        Ok(())
    }
}
