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
        // The decision rules come from three options; none is called `--choices`.
        skyfront_mission::MissionError::InvalidConfig {
            field: "choices",
            reason,
        } => anyhow::anyhow!("the decision rules (--weights, --bounded, --knee): {reason}"),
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

/// The most bytes of an existing `--output` file read to recognise its header.
const HEADER_BYTES: u64 = 64 << 10;

/// Refuses to replace an existing `--output` file of `skyfront optimize` that is not a front
/// CSV this command writes (its first line `f1,..,fM,x1,..,xN`), unless `overwrite`: nothing of
/// the user's is replaced by accident (a scenario, a DEM, another program's CSV). A missing or
/// empty file passes; a symbolic link is refused whatever `overwrite` says (and
/// [`writable_file`] refuses what is not a regular file).
///
/// # Errors
/// A one-line message naming `path`, what it holds and the way out.
pub fn replaceable_front(path: &Path, overwrite: bool) -> anyhow::Result<()> {
    use std::io::Read as _;
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        bail!(
            "{} is a symbolic link; it is not replaced (the new file would take the link's \
             place): give the path of the file itself, or another --output",
            path.display()
        );
    }
    let Ok(metadata) = std::fs::metadata(path) else {
        return Ok(());
    };
    if overwrite || !metadata.is_file() {
        return Ok(());
    }
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|file| file.take(HEADER_BYTES).read_to_end(&mut head))
        .with_context(|| format!("cannot read {} to check what it holds", path.display()))?;
    // An empty file holds nothing to lose.
    if head.is_empty() {
        return Ok(());
    }
    let first = head.split(|&b| b == b'\n').next().unwrap_or_default();
    let first = first.strip_suffix(b"\r").unwrap_or(first);
    if is_front_header(first) {
        return Ok(());
    }
    bail!(
        "{} exists and is not a front CSV of skyfront optimize (its first line is not \
         f1,..,fM,x1,..,xN); it is not replaced: choose another --output, or add --overwrite \
         to replace it",
        path.display()
    )
}

/// Whether `line` is a header of [`skyfront_moo::Population::write_csv`] (valid UTF-8).
fn is_front_header(line: &[u8]) -> bool {
    std::str::from_utf8(line).is_ok_and(skyfront_moo::Population::is_csv_header)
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
    fn only_a_front_csv_is_replaced_without_overwrite() {
        let root = tempfile::tempdir().unwrap();
        let path = root.path().join("out.csv");
        // Missing: nothing to keep.
        replaceable_front(&path, false).unwrap();
        for front in ["f1,f2,x1,x2\n1,2,3,4\n", "f1,x1\r\n", "f1,f2,f3,x1", ""] {
            std::fs::write(&path, front).unwrap();
            replaceable_front(&path, false).unwrap();
        }
        for other in [
            "name = \"paper\"\n",
            "f1,f2\n",
            "x1,x2\n",
            "f1,f3,x1\n",
            "f1,f2,x1,x3\n",
            "f1,f2,x1,x2,index\n",
            "\n",
            "\u{fffd}f1,x1",
        ] {
            std::fs::write(&path, other).unwrap();
            let error = replaceable_front(&path, false).unwrap_err().to_string();
            assert!(error.contains("is not replaced"), "{other:?}: {error}");
            replaceable_front(&path, true).unwrap();
        }
        assert!(!is_front_header(&[0xff, b'f', b'1']));
        // A link is never replaced, even to a front.
        #[cfg(unix)]
        {
            std::fs::write(&path, "f1,x1\n").unwrap();
            let link = root.path().join("link.csv");
            std::os::unix::fs::symlink(&path, &link).unwrap();
            let error = replaceable_front(&link, true).unwrap_err().to_string();
            assert!(error.contains("symbolic link"), "{error}");
        }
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
