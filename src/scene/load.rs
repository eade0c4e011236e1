//! Reading and checking a scene file: the top-level keys here, each section by the loader
//! of the rule that owns it. Every check names the file, the line, the column and the key;
//! nothing is written anywhere before a scene has passed all of them.

use super::*;
use crate::input::{set, Check, Doc, Tab};

/// Counts above these are refused as absurd rather than attempted.
pub const MAX_STEPS: i64 = 100_000_000;
/// The most motion substeps a step may have.
pub const MAX_SUBSTEPS: i64 = 64;

pub fn load_file(path: &str) -> Result<Scene, SceneError> {
    load_file_with(path, &[])
}

pub fn load_str(file: &str, src: &str) -> Result<Scene, SceneError> {
    load_str_with(file, src, &[])
}

/// The scene file with `--set KEY=VALUE` overrides (see [`crate::input::set`]), each checked
/// as the file's keys are; a message about one names it as its place.
pub fn load_file_with(path: &str, sets: &[String]) -> Result<Scene, SceneError> {
    let src = std::fs::read_to_string(path)
        .map_err(|e| SceneError::file_level(path, format!("cannot read scene file: {e}")))?;
    load_str_with(path, &src, sets)
}

pub fn load_str_with(file: &str, src: &str, sets: &[String]) -> Result<Scene, SceneError> {
    let parsed = sets
        .iter()
        .map(|a| set::parse(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|msg| SceneError::file_level(file, msg))?;
    let c = set::combine(src, &parsed);
    let place = |e: SceneError| set::locate(e, c.first_line, sets);
    let mut sc = load_doc(file, &c, &parsed).map_err(place)?;
    sc.set_first_line = c.first_line;
    sc.sets = sets.to_vec();
    Ok(sc)
}

fn load_doc(file: &str, c: &set::Combined, sets: &[set::Set]) -> Result<Scene, SceneError> {
    let doc = Doc::parse_with(file, c, sets)?;
    let scene = match scene(&doc.root()) {
        Ok(s) => s,
        Err(e) => return Err(misspelt(file, c, sets, &doc, &e).unwrap_or(e)),
    };
    doc.finish()?;
    Ok(scene)
}

/// After a missing key: a key of the same table that no loader knows, which is most likely
/// the missing key misspelt (found by a probe, which reads the whole file).
fn misspelt(
    file: &str,
    c: &set::Combined,
    sets: &[set::Set],
    failed: &Doc,
    e: &SceneError,
) -> Option<SceneError> {
    let table = failed.missing_in()?;
    let probe = Doc::parse_with(file, c, sets).ok()?.probe();
    let _ = scene(&probe.root());
    let mut unknown = probe.unread_in(&table)?;
    let leaf = |k: &str| k.rsplit('.').next().unwrap_or(k).to_string();
    let (got, want) = (leaf(&unknown.key), leaf(&e.key));
    if crate::input::edit_distance(&got, &want) <= 2 {
        unknown.msg = format!("unknown key (did you mean `{want}`, which is missing?)");
    }
    Some(unknown)
}

/// Every key the loaders know, as they read a valid scene (indices written `[]`): what
/// docs/scene-format.md must document.
pub fn keys_read(file: &str, src: &str) -> Result<Vec<String>, SceneError> {
    let doc = Doc::parse(file, src)?;
    scene(&doc.root())?;
    Ok(doc.keys_read())
}

/// A scene name that can name an output folder: a non-empty word of letters, digits, '-'
/// and '_' (so never `.`, `..`, a path or a hidden name).
fn is_folder_word(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The scene's name: `name`, or the file's stem, checked the same way (so that `..toml`
/// cannot name `runs/.`, every earlier run, or `runs/..`).
fn name(t: &Tab) -> Result<String, SceneError> {
    if let Some((n, at)) = t.opt_str("name")? {
        let s = n.trim().to_string();
        if !is_folder_word(&s) {
            let msg = "must be a non-empty word of letters, digits, '-' and '_' (it names the output folder)";
            return Err(t.doc().err_at(at, "name", msg));
        }
        return Ok(s);
    }
    let stem = std::path::Path::new(t.doc().file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if !is_folder_word(&stem) {
        return Err(t.doc().err_at(0, "name", format!("the scene has no `name`, and its file stem `{stem}` is not a word of letters, digits, '-' and '_' (it would name the output folder): add a `name`")));
    }
    Ok(stem)
}

fn numeric(t: &Tab) -> Result<Numeric, SceneError> {
    let Some((n, at)) = t.opt_str("numeric")? else {
        return Ok(Numeric::I16F16);
    };
    Numeric::parse(&n).ok_or_else(|| {
        let msg = format!(
            "unknown number format `{n}` (one of {})",
            Numeric::NAMES.join(", ")
        );
        t.doc().err_at(at, "numeric", msg)
    })
}

/// dt: positive and at most 1 s here; the smallest dt a format represents meaningfully is
/// checked with the format, in `params`.
fn dt(t: &Tab) -> Result<Val, SceneError> {
    let dt = t.num("dt", Check::range("0.000000001", "1"))?;
    if dt.d.is_zero() {
        return Err(t.doc().err_loc(dt.loc, "dt", "must be greater than zero"));
    }
    Ok(dt)
}

fn scene(t: &Tab) -> Result<Scene, SceneError> {
    let name = name(t)?;
    let seed = t.int_or("seed", 0, 0, i64::MAX)? as u64;
    let numeric = numeric(t)?;
    let steps = t.int("steps", 1, MAX_STEPS)? as u64;
    let dt = dt(t)?;
    let substeps = t.int_or("substeps", 1, 1, MAX_SUBSTEPS)? as u32;
    let domain = match t.table("domain")? {
        Some(d) => Domain::load(&d)?,
        None => return Err(t.doc().err_at(0, "domain", "missing key")),
    };
    let wind = t.table("wind")?.map(|w| Wind::load(&w, &dt)).transpose()?;
    let vortices = VortexConsts::load(t.table("vortices")?, &dt, &domain)?;
    let particles = ParticleConsts::load(t.table("particles")?, &dt)?;
    let sources = sources(t, &dt)?;
    let rate_locs = t
        .tables("source")?
        .iter()
        .map(|s| s.loc_of("rate"))
        .collect();
    let obstacles = t
        .tables("obstacle")?
        .iter()
        .map(|o| Obstacle::load(o, &dt))
        .collect::<Result<Vec<_>, _>>()?;
    let fuels = fuels(t, &dt)?;
    let output = OutputOpts::load(t.table("output")?)?;
    let approx = Approximations::load(t.table("approximations")?)?;
    let render = t
        .table("render")?
        .map(|r| RenderOpts::load(&r, &domain))
        .transpose()?;
    let sc = Scene {
        file: t.doc().file.to_string(),
        name,
        seed,
        numeric,
        steps,
        dt,
        substeps,
        domain,
        wind,
        vortices,
        particles,
        sources,
        obstacles,
        fuels,
        output,
        approx,
        render,
        rate_locs,
        max_particles: super::budget::DEFAULT_MAX_PARTICLES,
        set_first_line: 0,
        sets: Vec::new(),
    };
    check_substeps(t, &sc)?;
    Ok(sc)
}

/// `[[source]]`, each with a name of its own (its random stream).
fn sources(t: &Tab, dt: &Val) -> Result<Vec<Source<Val>>, SceneError> {
    let mut out: Vec<Source<Val>> = Vec::new();
    for (i, s) in t.tables("source")?.iter().enumerate() {
        let src = Source::load(s, i, dt)?;
        if out.iter().any(|o| o.name == src.name) {
            let msg = format!(
                "two sources are named `{}`: each needs its own random stream",
                src.name
            );
            return Err(t.doc().err_at(s.offset(), &s.key("name"), msg));
        }
        out.push(src);
    }
    Ok(out)
}

/// `[[fuel]]`, each with a name of its own.
fn fuels(t: &Tab, dt: &Val) -> Result<Vec<FuelRegion<Val>>, SceneError> {
    let mut out: Vec<FuelRegion<Val>> = Vec::new();
    for (i, f) in t.tables("fuel")?.iter().enumerate() {
        let region = FuelRegion::load(f, i, dt)?;
        if out.iter().any(|o| o.name == region.name) {
            let msg = format!("two fuel regions are named `{}`", region.name);
            return Err(t.doc().err_loc(region.loc, &f.key("name"), msg));
        }
        out.push(region);
    }
    Ok(out)
}

/// Moving bodies and fuel cells are placed and heated once per step; on a finer motion
/// clock they would need positions between steps (not built).
fn check_substeps(t: &Tab, sc: &Scene) -> Result<(), SceneError> {
    let moving = sc.obstacles.iter().any(|o| !o.path.is_empty());
    if sc.substeps > 1 && (!sc.fuels.is_empty() || moving) {
        let at = t.doc().src.find("substeps").unwrap_or(0);
        return Err(t.doc().err_at(
            at,
            "substeps",
            "substeps > 1 is not supported with fuel regions or moving obstacles",
        ));
    }
    Ok(())
}
