//! The journal of a benchmark: its finished runs, in a file rewritten atomically, so that a
//! killed benchmark resumes where it stopped.
//!
//! The file is a first line [`JOURNAL_FORMAT`], then one JSON object: `settings` (the
//! configuration as JSON text, which decides every run), `jobs` (their count) and `records`
//! (pairs of job index and [`RunRecord`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::records::{BenchmarkConfig, RunRecord};
use crate::error::{MooError, Result, SourceError};

/// The first line of a benchmark journal (version 2: the settings are the configuration as
/// JSON; version 1, written by `skyfront bench` before the benchmark became a library module,
/// held the command line's options).
pub const JOURNAL_FORMAT: &str = "skyfront-bench-checkpoint 2";

/// The first line of the previous format, recognised to refuse it by name.
const FORMAT_1: &str = "skyfront-bench-checkpoint 1";

/// How often the file is rewritten at most while runs finish.
const WRITE_INTERVAL: Duration = Duration::from_millis(500);

/// A journal file's contents.
#[derive(Deserialize)]
struct JournalFile {
    settings: String,
    jobs: usize,
    records: Vec<(usize, RunRecord)>,
}

/// The finished runs of a benchmark, written to their file atomically.
pub(super) struct Journal {
    path: PathBuf,
    settings: String,
    jobs: usize,
    records: BTreeMap<usize, RunRecord>,
    written: Option<Instant>,
    unwritten: bool,
}

impl Journal {
    /// The journal of `path`: the runs it holds when it exists (of the same configuration),
    /// none otherwise.
    pub(super) fn open(path: &Path, config: &BenchmarkConfig, jobs: usize) -> Result<Self> {
        let settings = serde_json::to_string(config).map_err(|e| MooError::Io {
            action: "serialise the configuration of",
            path: path.to_owned(),
            source: SourceError::new(e),
        })?;
        let mut journal = Self {
            path: path.to_owned(),
            settings,
            jobs,
            records: BTreeMap::new(),
            written: None,
            unwritten: false,
        };
        // A FIFO, a device or a folder is refused before it is read (a FIFO would block, a
        // device never end) and before anything replaces it.
        match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() || !m.is_file() => {
                return Err(MooError::invalid_checkpoint(format!(
                    "benchmark journal {}: is not a regular file (a link, a folder, a FIFO or a device); give another file",
                    path.display()
                )));
            }
            _ => {}
        }
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(journal),
            Err(e) => {
                return Err(MooError::Io {
                    action: "read",
                    path: path.to_owned(),
                    source: SourceError::new(e),
                });
            }
        };
        let refused = |reason: String| {
            MooError::invalid_checkpoint(format!("benchmark journal {}: {reason}", path.display()))
        };
        if text.starts_with(FORMAT_1) {
            return Err(refused(format!(
                "written by an older skyfront ({FORMAT_1:?}); remove it or give another file"
            )));
        }
        let body = text
            .strip_prefix(JOURNAL_FORMAT)
            .and_then(|rest| rest.strip_prefix('\n'))
            .ok_or_else(|| {
                refused(format!(
                    "not a benchmark checkpoint (no {JOURNAL_FORMAT:?} line)"
                ))
            })?;
        let file: JournalFile =
            serde_json::from_str(body).map_err(|e| refused(format!("malformed: {e}")))?;
        if file.settings != journal.settings || file.jobs != jobs {
            return Err(refused(
                "written by a benchmark with other options (problems, algorithms, runs, \
                 evaluations, sizes or seed); give the same options or another file"
                    .to_owned(),
            ));
        }
        for (index, record) in file.records {
            if index >= jobs {
                return Err(refused(format!("run {index} of {jobs}")));
            }
            journal.records.insert(index, record);
        }
        Ok(journal)
    }

    /// The record of job `index`, if the journal holds it.
    pub(super) fn record_of(&self, index: usize) -> Option<&RunRecord> {
        self.records.get(&index)
    }

    /// Records a finished run; rewrites the file if the last write is half a second old.
    pub(super) fn record(&mut self, index: usize, record: &RunRecord) -> Result<()> {
        self.records.insert(index, record.clone());
        self.unwritten = true;
        if self.written.is_none_or(|t| t.elapsed() >= WRITE_INTERVAL) {
            self.write()?;
        }
        Ok(())
    }

    /// Rewrites the file atomically (write beside it, then rename) if anything is new.
    pub(super) fn write(&mut self) -> Result<()> {
        if !self.unwritten {
            return Ok(());
        }
        #[derive(Serialize)]
        struct FileRef<'a> {
            settings: &'a str,
            jobs: usize,
            records: Vec<(usize, &'a RunRecord)>,
        }
        let file = FileRef {
            settings: &self.settings,
            jobs: self.jobs,
            records: self.records.iter().map(|(&k, r)| (k, r)).collect(),
        };
        let io_error = |source: std::io::Error| MooError::Io {
            action: "write",
            path: self.path.clone(),
            source: SourceError::new(source),
        };
        crate::files::write_atomically(&self.path, |w| {
            use std::io::Write as _;
            writeln!(w, "{JOURNAL_FORMAT}")?;
            serde_json::to_writer(w, &file).map_err(std::io::Error::from)
        })
        .map_err(io_error)?;
        self.written = Some(Instant::now());
        self.unwritten = false;
        Ok(())
    }
}
