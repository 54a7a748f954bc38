//! Writing the output directory so that an error leaves nothing half-written in it.
//!
//! Every file is first written into a staging directory next to DIR (same file system, so the
//! final moves are renames). On success a missing DIR is created by renaming the staging
//! directory; an existing DIR receives each file by an atomic rename (files of the same name are
//! replaced, other files are left alone). On error, or if the staging is dropped without
//! [`Staging::commit`], the staging directory is removed and DIR is untouched.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// A staging directory for the files of one run.
#[derive(Debug)]
pub struct Staging {
    staging: PathBuf,
    destination: PathBuf,
    names: Vec<String>,
    committed: bool,
}

impl Staging {
    /// Prepares a staging directory for `destination`, checking early that it can be written
    /// (so that a bad DIR fails before the optimiser runs).
    pub fn create(destination: &Path) -> anyhow::Result<Self> {
        if destination.exists() && !destination.is_dir() {
            anyhow::bail!(
                "output path {} exists and is not a directory",
                destination.display()
            );
        }
        let name = destination
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".to_string());
        let parent = match destination.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create output directory {}", parent.display()))?;
        let staging = parent.join(format!(".{name}.skyfront-staging-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).with_context(|| {
                format!(
                    "cannot remove stale staging directory {}",
                    staging.display()
                )
            })?;
        }
        std::fs::create_dir(&staging).with_context(|| {
            format!(
                "cannot write to output directory {} (creating {} failed)",
                destination.display(),
                staging.display()
            )
        })?;
        Ok(Self {
            staging,
            destination: destination.to_path_buf(),
            names: Vec::new(),
            committed: false,
        })
    }

    /// Writes one file into the staging directory.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
        let path = self.staging.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
        self.names.push(name.to_string());
        Ok(())
    }

    /// Moves the staged files into the destination.
    pub fn commit(mut self) -> anyhow::Result<()> {
        if !self.destination.exists() {
            std::fs::rename(&self.staging, &self.destination).with_context(|| {
                format!(
                    "cannot create output directory {}",
                    self.destination.display()
                )
            })?;
            self.committed = true;
            return Ok(());
        }
        // Check the destination accepts files before moving the first one, so that the common
        // failures (read-only DIR) leave it untouched.
        if std::fs::metadata(&self.destination)
            .map(|m| m.permissions().readonly())
            .unwrap_or(false)
        {
            anyhow::bail!(
                "output directory {} is read-only",
                self.destination.display()
            );
        }
        for name in &self.names {
            let from = self.staging.join(name);
            let to = self.destination.join(name);
            std::fs::rename(&from, &to)
                .with_context(|| format!("cannot move {} into place", to.display()))?;
        }
        std::fs::remove_dir(&self.staging).ok();
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            std::fs::remove_dir_all(&self.staging).ok();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_directory_appears_only_on_commit() {
        let root = tempfile::tempdir().unwrap();
        let destination = root.path().join("run");
        let mut staging = Staging::create(&destination).unwrap();
        staging.write("a.txt", b"hello").unwrap();
        assert!(!destination.exists());
        staging.commit().unwrap();
        assert_eq!(std::fs::read(destination.join("a.txt")).unwrap(), b"hello");
        // Only the destination is left in the parent: no staging directory.
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn an_existing_directory_gets_its_files_replaced_and_keeps_others() {
        let root = tempfile::tempdir().unwrap();
        std::fs::write(root.path().join("a.txt"), b"old").unwrap();
        std::fs::write(root.path().join("mine.txt"), b"keep").unwrap();
        let mut staging = Staging::create(root.path()).unwrap();
        staging.write("a.txt", b"new").unwrap();
        staging.commit().unwrap();
        assert_eq!(std::fs::read(root.path().join("a.txt")).unwrap(), b"new");
        assert_eq!(
            std::fs::read(root.path().join("mine.txt")).unwrap(),
            b"keep"
        );
    }

    #[test]
    fn dropping_without_commit_leaves_nothing() {
        let root = tempfile::tempdir().unwrap();
        let destination = root.path().join("run");
        {
            let mut staging = Staging::create(&destination).unwrap();
            staging.write("a.txt", b"half").unwrap();
        }
        assert!(!destination.exists());
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_file_in_the_way_is_a_clear_error() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("taken");
        std::fs::write(&file, b"x").unwrap();
        let error = Staging::create(&file).unwrap_err().to_string();
        assert!(error.contains("not a directory"), "{error}");
    }
}
