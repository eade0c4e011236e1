//! `kaen diff RUN_A RUN_B`: where two runs part. Reads both runs' stats.csv and finds the
//! first step whose state hash differs, which components differ there (the `hash_*`
//! columns), and the statistics that differ most at that step.

use std::path::Path;

/// How two runs compare.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every row, every column the same.
    Identical { steps: usize, hash: String },
    /// They part at `step` (the first row whose hash differs, or where one run ends).
    Differ(Parting),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Parting {
    pub step: String,
    /// The state components whose hashes differ there (empty where one run has ended, or for
    /// runs written before the component columns).
    pub components: Vec<String>,
    /// The statistics that differ at that step, largest difference first: (column, a, b).
    pub largest: Vec<(String, f64, f64)>,
    /// Set where one run has rows the other has not.
    pub ended: Option<String>,
}

/// One run's stats.csv: its header and rows.
struct Table {
    name: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(run: &Path) -> Result<Table, String> {
        let path = run.join("stats.csv");
        let name = path.display().to_string();
        let mut r = csv::Reader::from_path(&path).map_err(|e| format!("{name}: {e}"))?;
        let header: Vec<String> = r
            .headers()
            .map_err(|e| format!("{name}: line 1: {e}"))?
            .iter()
            .map(String::from)
            .collect();
        if header.first().map(String::as_str) != Some("step") || !header.iter().any(|h| h == "hash")
        {
            return Err(format!(
                "{name}: line 1: not a kaen stats.csv (no step or hash column)"
            ));
        }
        let mut rows = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| format!("{name}: line {}: {e}", i + 2))?;
            rows.push(rec.iter().map(String::from).collect());
        }
        Ok(Table { name, header, rows })
    }

    fn col(&self, key: &str) -> Option<usize> {
        self.header.iter().position(|h| h == key)
    }
}

/// Compares the runs in two output folders.
pub fn diff(a: &Path, b: &Path) -> Result<Outcome, String> {
    let (ta, tb) = (Table::read(a)?, Table::read(b)?);
    if ta.header != tb.header {
        return Err(format!(
            "{}: line 1: its columns differ from those of {}: runs of different kaen versions?",
            tb.name, ta.name
        ));
    }
    let hash = ta.col("hash").unwrap_or(0);
    let n = ta.rows.len().min(tb.rows.len());
    let first = (0..n).find(|&i| ta.rows[i] != tb.rows[i]);
    match first {
        Some(i) => Ok(Outcome::Differ(parting(
            &ta,
            &ta.rows[i],
            &tb.rows[i],
            hash,
        ))),
        None if ta.rows.len() != tb.rows.len() => {
            let (long, short) = match ta.rows.len() > tb.rows.len() {
                true => (&ta, &tb),
                false => (&tb, &ta),
            };
            Ok(Outcome::Differ(Parting {
                step: long.rows[n][0].clone(),
                components: Vec::new(),
                largest: Vec::new(),
                ended: Some(format!(
                    "{} ends after {} rows",
                    short.name,
                    short.rows.len()
                )),
            }))
        }
        None => Ok(Outcome::Identical {
            steps: n,
            hash: ta.rows.last().map(|r| r[hash].clone()).unwrap_or_default(),
        }),
    }
}

/// What differs in the first pair of rows that differ.
fn parting(t: &Table, ra: &[String], rb: &[String], hash: usize) -> Parting {
    let components = t
        .header
        .iter()
        .enumerate()
        .filter(|(k, h)| h.starts_with("hash_") && ra[*k] != rb[*k])
        .map(|(_, h)| h["hash_".len()..].to_string())
        .collect();
    let mut largest: Vec<(String, f64, f64)> = t
        .header
        .iter()
        .enumerate()
        .filter(|&(k, h)| k != hash && !h.starts_with("hash_") && ra[k] != rb[k])
        .filter_map(|(k, h)| Some((h.clone(), ra[k].parse().ok()?, rb[k].parse().ok()?)))
        .collect();
    largest.sort_by(|x, y| (y.1 - y.2).abs().total_cmp(&(x.1 - x.2).abs()));
    Parting {
        step: ra[0].clone(),
        components,
        largest,
        ended: None,
    }
}

/// The report `kaen diff` prints.
pub fn describe(o: &Outcome) -> String {
    match o {
        Outcome::Identical { steps, hash } => {
            format!("identical: {steps} steps, final hash {hash}\n")
        }
        Outcome::Differ(p) => {
            let mut s = format!("the runs differ from step {}", p.step);
            if let Some(e) = &p.ended {
                s += &format!(": {e}");
            }
            if !p.components.is_empty() {
                s += &format!("; state that differs: {}", p.components.join(", "));
            }
            s.push('\n');
            for (c, a, b) in p.largest.iter().take(8) {
                s += &format!("  {c:<18} {a} against {b} (difference {})\n", b - a);
            }
            s
        }
    }
}
