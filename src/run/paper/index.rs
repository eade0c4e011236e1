//! index.md, index.html and deviations.csv of `kaen figures`.

use super::Outcome;
use crate::run::RunError;
use std::fmt::Write;
use std::path::Path;

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

pub fn write(dir: &Path, done: &[Outcome], quick: bool) -> Result<(), RunError> {
    let md = dir.join("index.md");
    std::fs::write(&md, markdown(done, quick)).map_err(io(&md))?;
    let html = dir.join("index.html");
    std::fs::write(&html, html_page(done, quick)).map_err(io(&html))?;
    deviations_csv(dir, done)
}

fn size_note(quick: bool) -> &'static str {
    if quick {
        "Made with `kaen figures --quick` (fewer steps, smaller frames: the test suite's size)."
    } else {
        "Made with `kaen figures`."
    }
}

/// A caption as one line of prose.
fn prose(t: &str) -> String {
    t.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn png_of(o: &Outcome) -> String {
    format!("{}.png", o.name)
}

fn markdown(done: &[Outcome], quick: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The paper's figures\n\n{} Each figure is drawn from the scene files named under it \
         and states how far it lies from the equation it checks; every deviation is asserted \
         below its bound by `tests/figures.rs`. SVG beside each PNG.\n",
        size_note(quick)
    );
    let _ = writeln!(s, "| figure | equation | deviation |\n|---|---|---|");
    for o in done {
        let dev: Vec<String> = o.deviations.iter().map(|d| d.describe()).collect();
        let _ = writeln!(
            s,
            "| [{}](#{}) | {} | {} |",
            o.name,
            o.name,
            o.equation.replace('|', "\\|"),
            dev.join("; ").replace('|', "\\|")
        );
    }
    for o in done {
        let _ = writeln!(
            s,
            "\n## {}\n\n**{}.** {}\n",
            o.name,
            o.title,
            prose(o.caption)
        );
        let _ = writeln!(s, "![{}]({})\n", o.name, png_of(o));
        let _ = writeln!(s, "Checks: {}.\n", o.equation);
        for d in &o.deviations {
            let _ = writeln!(
                s,
                "- {} {}",
                d.describe(),
                if d.within() { "" } else { "**over the bound**" }
            );
        }
        for f in &o.facts {
            let _ = writeln!(s, "- {f}");
        }
        let files: Vec<String> = o
            .files
            .iter()
            .map(|f| format!("[{0}]({0})", f.display()))
            .collect();
        let _ = writeln!(s, "\nFiles: {}.", files.join(", "));
    }
    s
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn html_page(done: &[Outcome], quick: bool) -> String {
    let mut s = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>kaen: the paper's figures</title>\n\
         <style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}\
         img{max-width:100%;border:1px solid #ccc}td,th{border:1px solid #ccc;padding:4px 8px}\
         table{border-collapse:collapse}.over{color:#b00;font-weight:bold}</style></head><body>\n\
         <h1>The paper's figures</h1>\n",
    );
    let _ = writeln!(s, "<p>{}</p>", esc(size_note(quick)));
    let _ = writeln!(
        s,
        "<table><tr><th>figure</th><th>equation</th><th>deviation</th></tr>"
    );
    for o in done {
        let dev: Vec<String> = o.deviations.iter().map(|d| esc(&d.describe())).collect();
        let _ = writeln!(
            s,
            "<tr><td><a href=\"#{0}\">{0}</a></td><td>{1}</td><td>{2}</td></tr>",
            o.name,
            esc(o.equation),
            dev.join("<br>")
        );
    }
    s.push_str("</table>\n");
    for o in done {
        let _ = writeln!(
            s,
            "<h2 id=\"{0}\">{0}: {1}</h2>\n<p>{2}</p>\n<p><a href=\"{0}.svg\"><img src=\"{3}\" alt=\"{0}\"></a></p>\n<p>Checks: {4}.</p>\n<ul>",
            o.name,
            esc(o.title),
            esc(&prose(o.caption)),
            png_of(o),
            esc(o.equation)
        );
        for d in &o.deviations {
            let class = if d.within() { "" } else { " class=\"over\"" };
            let _ = writeln!(s, "<li{class}>{}</li>", esc(&d.describe()));
        }
        for f in &o.facts {
            let _ = writeln!(s, "<li>{}</li>", esc(f));
        }
        s.push_str("</ul>\n");
    }
    s.push_str("</body></html>\n");
    s
}

fn deviations_csv(dir: &Path, done: &[Outcome]) -> Result<(), RunError> {
    let path = dir.join("deviations.csv");
    let e = |e: csv::Error| RunError::Io(format!("{}: {e}", path.display()));
    let mut w = csv::Writer::from_path(&path).map_err(e)?;
    w.write_record([
        "figure", "quantity", "unit", "max", "rms", "bound", "within",
    ])
    .map_err(e)?;
    for o in done {
        for d in &o.deviations {
            w.write_record([
                o.name,
                &d.quantity,
                &d.unit,
                &format!("{:.6e}", d.max),
                &format!("{:.6e}", d.rms),
                &format!("{:.6e}", d.bound),
                if d.within() { "yes" } else { "no" },
            ])
            .map_err(e)?;
        }
    }
    w.flush()
        .map_err(|x| RunError::Io(format!("{}: {x}", path.display())))?;
    Ok(())
}
