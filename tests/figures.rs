//! `kaen figures`: every figure of the paper is drawn (PNG and SVG) with its index, each
//! measured deviation lies under its bound, and the bounds themselves are no looser than
//! the reasoning of docs/figures.md allows; the committed docs/figures are exactly what the
//! command makes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn kaen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kaen"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn figures(out: &Path, quick: bool) {
    let mut c = kaen();
    c.current_dir(root())
        .args(["figures", "--quiet", "--out"])
        .arg(out);
    if quick {
        c.arg("--quick");
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Every figure the paper has, and the largest bound each of its deviations may claim
/// (in the unit deviations.csv gives; I16F16's unit in the last place is 2^-16).
const CAPS: &[(&str, f64)] = &[
    ("births", 0.3),
    ("campfire", 0.5),
    ("fig01_field", 1e-2),
    ("fig02_rankine", 1e-4),
    ("fig03_growth", 2e-3),
    ("fig04_decay", 5e-3),
    ("fig05_kernel", 2e-4),
    ("fig06_heat", 100.0),
    ("fig07_ridge", 5e-3),
    ("fig08_composite", 0.03),
    ("fig09_grid", 0.0),
    ("fig10_graph", 0.0),
    ("fig11_obstacle", 0.0),
    ("fig12_torch", 2e-4),
    ("fig13_pot", 0.0),
];

/// Deviations whose cap is not their figure's: (figure, the start of the quantity, cap).
const QUANTITY_CAPS: &[(&str, &str, f64)] = &[
    // In base widths: a tongue narrows within one, a column does not.
    ("campfire", "height the flame keeps its base width", 1.0),
    // Below 0.6 of its height: a squat block keeps it for all of it.
    ("campfire", "share of its height the flame keeps", 0.6),
];

/// The cap of one deviation of a figure.
fn cap_of(name: &str, quantity: &str, figure_cap: f64) -> f64 {
    QUANTITY_CAPS
        .iter()
        .find(|(n, q, _)| *n == name && quantity.starts_with(q))
        .map_or(figure_cap, |c| c.2)
}

struct Row {
    quantity: String,
    max: f64,
    bound: f64,
}

fn deviations(dir: &Path) -> BTreeMap<String, Vec<Row>> {
    let mut m: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    let mut r = csv::Reader::from_path(dir.join("deviations.csv")).unwrap();
    for rec in r.records() {
        let rec = rec.unwrap();
        m.entry(rec[0].to_string()).or_default().push(Row {
            quantity: rec[1].to_string(),
            max: rec[3].parse().unwrap(),
            bound: rec[5].parse().unwrap(),
        });
    }
    m
}

#[test]
fn every_figure_is_drawn_and_within_its_bounds() {
    let dir = std::env::temp_dir().join(format!("kaen-figures-quick-{}", std::process::id()));
    figures(&dir, true);
    let devs = deviations(&dir);
    for (name, cap) in CAPS {
        for ext in ["png", "svg"] {
            let f = dir.join(format!("{name}.{ext}"));
            assert!(
                f.metadata().map(|m| m.len() > 1000).unwrap_or(false),
                "{} missing or empty",
                f.display()
            );
        }
        let rows = devs
            .get(*name)
            .unwrap_or_else(|| panic!("{name}: no deviation measured"));
        for r in rows {
            println!(
                "{name}: {} = {:.3e} (bound {:.3e})",
                r.quantity, r.max, r.bound
            );
            assert!(
                r.max.is_finite() && r.max <= r.bound,
                "{name}: {} = {} over its bound {}",
                r.quantity,
                r.max,
                r.bound
            );
            let cap = cap_of(name, &r.quantity, *cap);
            assert!(
                r.bound <= cap,
                "{name}: the bound {} of {} is looser than {cap}",
                r.bound,
                r.quantity
            );
        }
    }
    assert_eq!(
        devs.len(),
        CAPS.len(),
        "figures without a cap here: {:?}",
        devs.keys().collect::<Vec<_>>()
    );
    let md = std::fs::read_to_string(dir.join("index.md")).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for (name, _) in CAPS {
        assert!(
            md.contains(&format!("## {name}")) && md.contains(&format!("({name}.png)")),
            "index.md lacks {name}"
        );
        assert!(
            html.contains(&format!("id=\"{name}\"")),
            "index.html lacks {name}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--only` takes a prefix, and an unknown one is refused with the list of names.
#[test]
fn only_selects_and_an_unknown_name_is_refused() {
    let dir = std::env::temp_dir().join(format!("kaen-figures-only-{}", std::process::id()));
    let o = kaen()
        .current_dir(root())
        .args(["figures", "--quiet", "--quick", "--only", "fig05", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(dir.join("fig05_kernel.png").exists() && !dir.join("fig06_heat.png").exists());
    let o = kaen()
        .current_dir(root())
        .args(["figures", "--only", "fig99", "--out"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("fig99") && err.contains("fig01_field") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!dir.join("x").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// docs/figures (the README's pictures) is exactly what `kaen figures` makes: regenerate it
/// with `kaen figures --out docs/figures` when a figure changes on purpose.
#[test]
fn the_committed_figures_are_what_the_command_makes() {
    let dir = std::env::temp_dir().join(format!("kaen-figures-full-{}", std::process::id()));
    figures(&dir, false);
    let committed = root().join("docs/figures");
    let names = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        names(&dir),
        names(&committed),
        "files differ: run `kaen figures --out docs/figures`"
    );
    let mut differ = Vec::new();
    for n in names(&dir) {
        if std::fs::read(dir.join(&n)).unwrap() != std::fs::read(committed.join(&n)).unwrap() {
            differ.push(n);
        }
    }
    assert!(
        differ.is_empty(),
        "{differ:?} differ from docs/figures: run `kaen figures --out docs/figures` and commit"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
