//! Progress of a long run: a bar on a terminal, plain periodic lines on stderr otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

pub enum Progress {
    Off,
    Bar(ProgressBar),
    Lines {
        name: String,
        every: u64,
        total: u64,
    },
}

impl Progress {
    pub fn new(name: &str, total: u64, enabled: bool) -> Progress {
        if !enabled {
            return Progress::Off;
        }
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{prefix} [{bar:40}] {pos}/{len} steps {per_sec} eta {eta} {msg}",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_prefix(name.to_string());
            Progress::Bar(bar)
        } else {
            Progress::Lines {
                name: name.to_string(),
                every: (total / 10).max(1),
                total,
            }
        }
    }

    pub fn tick(&self, step: u64, particles: usize, vortices: usize) {
        match self {
            Progress::Off => {}
            Progress::Bar(b) => {
                b.set_position(step);
                if step.is_multiple_of(16) {
                    b.set_message(format!("{particles} particles, {vortices} vortices"));
                }
            }
            Progress::Lines { name, every, total } => {
                if step.is_multiple_of(*every) || step == *total {
                    eprintln!(
                        "kaen: {name}: step {step}/{total} ({}%), {particles} particles, {vortices} vortices",
                        step * 100 / total.max(&1)
                    );
                }
            }
        }
    }

    pub fn finish(&self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}
