//! A CSV output written in whole steps: rows are kept in memory until the step's end
//! ([`Csv::flush`]) and then written with one `write_all`, so a run stopped between steps
//! leaves every CSV ending at a whole row (csv's own buffer would spill into the file
//! mid-row whenever it filled). SIGKILL during the write can still leave a torn last row:
//! Linux may end a write to a regular file at a page boundary when a fatal signal is
//! pending. `kaen resume` cuts every CSV back to its checkpoint's length, torn row and all.

use super::RunError;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file under a CSV writer: writes go to memory, `flush` moves them to the file.
struct StepFile {
    file: File,
    pending: Vec<u8>,
}

impl Write for StepFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.write_all(&self.pending)?;
        self.pending.clear();
        Ok(())
    }
}

/// A CSV file being written, with its path for messages.
pub struct Csv {
    path: PathBuf,
    w: csv::Writer<StepFile>,
}

impl Csv {
    /// Creates the file with its header row (written at once).
    pub fn create(path: PathBuf, header: &[&str]) -> Result<Csv, RunError> {
        let file = File::create(&path).map_err(|e| io(&path, e))?;
        let pending = Vec::new();
        let w = csv::Writer::from_writer(StepFile { file, pending });
        let mut c = Csv { path, w };
        c.row(header)?;
        c.flush()?;
        Ok(c)
    }

    /// Opens a file a resumed run appends to (it was cut back to the checkpoint's length);
    /// a file that is not there is created with its header.
    pub fn append(path: PathBuf, header: &[&str]) -> Result<Csv, RunError> {
        if !path.exists() {
            return Self::create(path, header);
        }
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        let pending = Vec::new();
        let w = csv::Writer::from_writer(StepFile { file, pending });
        Ok(Csv { path, w })
    }

    /// [`Csv::create`], or [`Csv::append`] for a resumed run.
    pub fn open(path: PathBuf, header: &[&str], resume: bool) -> Result<Csv, RunError> {
        match resume {
            true => Self::append(path, header),
            false => Self::create(path, header),
        }
    }

    pub fn row<I: IntoIterator<Item = T>, T: AsRef<[u8]>>(&mut self, r: I) -> Result<(), RunError> {
        self.w.write_record(r).map_err(|e| io(&self.path, e))
    }

    /// Writes the rows since the last flush to the file: at the end of each step.
    pub fn flush(&mut self) -> Result<(), RunError> {
        self.w.flush().map_err(|e| io(&self.path, e))
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Io(format!("{}: {e}", path.display()))
}
