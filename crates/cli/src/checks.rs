//! Checks of the command line made before a long run, so that a path that cannot be written or
//! a count past its limit fails at once rather than after the optimisation. (The benchmark's
//! own sizes are checked by its library configuration, `BenchmarkConfig::validate`.)

use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};

/// The longest file name most file systems accept (bytes).
const NAME_MAX: usize = 255;

/// The extra characters of the temporary name [`skyfront_moo::write_atomically`] uses beside
/// the file (`.NAME.PID.N.tmp`, PID and N below 20 digits each).
const TEMPORARY_EXTRA: usize = 1 + 1 + 20 + 1 + 20 + 4;

/// Checks that `path` can be written as one file by a temporary sibling and a rename: it is
/// not a directory, its folder exists and accepts a new file, its name (and the temporary
/// name) fit the file system's limit.
///
/// # Errors
/// A one-line message naming `path` and the reason.
pub fn writable_file(path: &Path) -> anyhow::Result<()> {
    let Some(name) = path.file_name() else {
        bail!("{} is not a file path", path.display());
    };
    if path.is_dir() {
        bail!(
            "cannot create {}: it is a directory, not a file",
            path.display()
        );
    }
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        bail!(
            "cannot create {}: it exists and is not a regular file",
            path.display()
        );
    }
    if name.len() + TEMPORARY_EXTRA > NAME_MAX {
        bail!(
            "{}: the file name is too long ({} bytes; at most {} here)",
            path.display(),
            name.len(),
            NAME_MAX - TEMPORARY_EXTRA
        );
    }
    let folder = folder_of(path);
    if !folder.is_dir() {
        bail!(
            "cannot create {}: the folder {} does not exist",
            path.display(),
            folder.display()
        );
    }
    probe(&folder).with_context(|| format!("cannot create {}", path.display()))
}

/// The folder holding `path` (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Creates and removes a probe file in `folder`.
fn probe(folder: &Path) -> anyhow::Result<()> {
    let probe = folder.join(format!(".skyfront-probe-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| anyhow::anyhow!("the folder {} refuses new files ({e})", folder.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// The largest `--population` (and BB-CMOPSO `--reserve`) of any command (docs/limits.md):
/// the benchmark's limit, which [`skyfront_moo::benchmark::BenchmarkConfig::validate`] checks.
pub const MAX_POPULATION: usize = skyfront_moo::benchmark::MAX_POPULATION;
const _: () = assert!(MAX_POPULATION == skyfront_mission::MAX_POPULATION);
/// The largest `--iterations`, `--generations` and `--runs`.
pub const MAX_ITERATIONS: usize = skyfront_moo::benchmark::MAX_RUNS;
const _: () = assert!(MAX_ITERATIONS == skyfront_mission::MAX_GENERATIONS);
/// The largest `--evaluations` budget.
pub const MAX_EVALUATIONS: usize = skyfront_moo::benchmark::MAX_EVALUATIONS;

/// Checks that a count option lies within its limit (before anything of that size is
/// allocated): `--population 18446744073709551615` is refused as too large, never wraps.
///
/// # Errors
/// "--NAME = VALUE exceeds the limit of LIMIT (docs/limits.md)".
pub fn at_most(option: &str, value: usize, limit: usize) -> anyhow::Result<()> {
    if value > limit {
        bail!("{option} = {value} exceeds the limit of {limit} (docs/limits.md)");
    }
    Ok(())
}

/// Checks `--threads` against the machine: at most [`skyfront_mission::max_threads`].
///
/// # Errors
/// When `threads` exceeds the limit.
pub fn threads(threads: usize) -> anyhow::Result<()> {
    at_most("--threads", threads, skyfront_mission::max_threads())
}

/// A plan configuration's refusal with the field as its option (`--population ...`), so that
/// the message names what the user typed.
pub fn as_option(error: skyfront_mission::MissionError) -> anyhow::Error {
    match error {
        skyfront_mission::MissionError::InvalidConfig { field, reason } => {
            anyhow::anyhow!("--{field} {reason}")
        }
        other => other.into(),
    }
}

/// Whether `file` lies in the folder `dir` or below it (symbolic links resolved where the
/// paths exist).
pub fn is_inside(file: &std::path::Path, dir: &std::path::Path) -> bool {
    let absolute = |path: &std::path::Path| {
        std::fs::canonicalize(path)
            .unwrap_or_else(|_| std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()))
    };
    let folder = match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    absolute(folder).starts_with(absolute(dir))
}

/// Refuses a checkpoint file (named by its option) inside the output folder `out`, which is
/// replaced as a whole and would delete it.
///
/// # Errors
/// The first checkpoint that lies inside `out`.
pub fn checkpoints_outside(
    checkpoints: &[(&str, &Option<std::path::PathBuf>)],
    out: &std::path::Path,
) -> anyhow::Result<()> {
    for (option, path) in checkpoints {
        if let Some(path) = path
            && is_inside(path, out)
        {
            anyhow::bail!(
                "{option} {}: the checkpoint cannot be inside --out {} (the output folder is replaced as a whole, which would delete it)",
                path.display(),
                out.display()
            );
        }
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file (the library's check).
pub use skyfront_mission::same_file;

/// Refuses a checkpoint path that is the scenario file itself (which the checkpoint would
/// replace), whatever `--overwrite-checkpoint` says.
///
/// # Errors
/// When `checkpoint` and `scenario` are the same file.
pub fn not_the_scenario(checkpoint: &Path, scenario: &Path) -> anyhow::Result<()> {
    if same_file(checkpoint, scenario) {
        bail!(
            "checkpoint {}: it is the scenario file --scenario {}, which the checkpoint would replace; give another path",
            checkpoint.display(),
            scenario.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_a_missing_folder_and_a_long_name_are_refused() {
        let root = tempfile::tempdir().unwrap();
        assert!(writable_file(root.path()).is_err());
        assert!(writable_file(&root.path().join("no/such.csv")).is_err());
        let long = "a".repeat(NAME_MAX - TEMPORARY_EXTRA + 1);
        let error = writable_file(&root.path().join(long)).unwrap_err();
        assert!(error.to_string().contains("too long"), "{error}");
        writable_file(&root.path().join("ok.csv")).unwrap();
        // The probe leaves nothing behind.
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);
    }

    #[test]
    fn counts_past_their_limit_are_refused_with_the_limit() {
        let error = at_most("--population", usize::MAX, MAX_POPULATION).unwrap_err();
        assert!(
            error.to_string().contains("exceeds the limit of 1000000"),
            "{error}"
        );
        at_most("--population", MAX_POPULATION, MAX_POPULATION).unwrap();
        assert!(threads(usize::MAX).is_err());
        threads(1).unwrap();
        let paper = skyfront_trajectory::Scenario::paper();
        let plan = |population, generations| skyfront_mission::PlanConfig {
            population,
            generations,
            ..skyfront_mission::PlanConfig::default()
        };
        plan(100_000, 100).validate_for(&paper).unwrap();
        // A million solutions of the paper scenario pass the count limit but not the memory one.
        let error = as_option(plan(MAX_POPULATION, 100).validate_for(&paper).unwrap_err());
        assert!(
            error
                .to_string()
                .starts_with("--population the run is estimated"),
            "{error}"
        );
        let error = as_option(plan(100, usize::MAX).validate().unwrap_err());
        assert!(
            error
                .to_string()
                .starts_with("--generations 18446744073709551615 exceeds"),
            "{error}"
        );
    }
}
