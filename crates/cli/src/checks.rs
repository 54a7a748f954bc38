//! Checks of output paths made before a long run, so that a path that cannot be written fails
//! at once rather than after the optimisation.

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
        bail!("{} is a directory, not a file", path.display());
    }
    if let Ok(metadata) = std::fs::metadata(path) {
        if !metadata.is_file() {
            bail!("{} exists and is not a regular file", path.display());
        }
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
            "{}: the folder {} does not exist",
            path.display(),
            folder.display()
        );
    }
    probe(&folder).with_context(|| format!("{} cannot be written", path.display()))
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
}
