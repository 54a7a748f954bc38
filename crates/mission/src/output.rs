//! The whole output folder of a plan, written so that an error leaves nothing half-written.
//!
//! [`output_files`] renders every file of a result in memory, by name; [`StagedDir`] stages
//! them in a directory next to DIR (same file system, so the final moves are renames). On
//! [`StagedDir::commit`] a missing DIR is created by renaming the staging directory; an
//! existing DIR receives each file by an atomic rename (files of the same name are replaced,
//! other files are left alone). On error, or if the staging is dropped without a commit, the
//! staging directory is removed and DIR is untouched. [`write_output_dir`] does all of it.

use std::path::{Path, PathBuf};

use crate::error::{MissionError, Result};
use crate::files;
use crate::result::PlanResult;

/// One output file: its name in the output folder and its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// File name, e.g. `front.csv` or `mission_7a.plan`.
    pub name: String,
    /// Its contents.
    pub bytes: Vec<u8>,
}

fn render(
    name: impl Into<String>,
    write: impl FnOnce(&mut Vec<u8>) -> Result<()>,
) -> Result<OutputFile> {
    let mut bytes = Vec::new();
    write(&mut bytes)?;
    Ok(OutputFile {
        name: name.into(),
        bytes,
    })
}

/// Every file of a plan, in the order `skyfront plan` writes them: `front.csv`, `front.json`,
/// `trajectories.geojson` (WGS84) for a scenario placed on the Earth (a `crs` or a
/// `[plan] geographic_origin`), else `trajectories.planar.json` (planar, deliberately not
/// GeoJSON), the four pictures (with the `plot` feature: `map.svg`, `front.svg`,
/// `profile.svg`, `convergence.svg`), then for a placed scenario `mission_<label>.plan` for
/// each choice that picked a trajectory.
///
/// # Errors
/// The writers' errors.
pub fn output_files(result: &PlanResult) -> Result<Vec<OutputFile>> {
    let mut outputs = vec![
        render("front.csv", |w| files::write_front_csv(result, w))?,
        render("front.json", |w| files::write_front_json(result, w))?,
    ];
    let placed = result.georeference.is_some() || result.geographic_origin.is_some();
    outputs.push(if placed {
        render("trajectories.geojson", |w| {
            files::write_trajectories_geojson(result, w)
        })?
    } else {
        render("trajectories.planar.json", |w| {
            files::write_trajectories_planar_json(result, w)
        })?
    });
    #[cfg(feature = "plot")]
    outputs.extend([
        render("map.svg", |w| crate::plot::write_map_svg(result, w))?,
        render("front.svg", |w| crate::plot::write_front_svg(result, w))?,
        render("profile.svg", |w| crate::plot::write_profile_svg(result, w))?,
        render("convergence.svg", |w| {
            crate::plot::write_convergence_svg(result, w)
        })?,
    ]);
    if placed {
        for choice in &result.choices {
            if let Some(index) = choice.index {
                outputs.push(render(format!("mission_{}.plan", choice.label), |w| {
                    files::write_qgroundcontrol_plan(result, index, w)
                })?);
            }
        }
    }
    Ok(outputs)
}

/// Writes every file of [`output_files`] into `dir` atomically (see the module docs) and
/// returns their names in order. To check DIR before a long run, create the [`StagedDir`]
/// first and write into it afterwards, as `skyfront plan` does.
///
/// # Errors
/// [`MissionError::OutputDirectory`], [`MissionError::File`], the writers' errors; `dir` is
/// then as it was.
pub fn write_output_dir(result: &PlanResult, dir: &Path) -> Result<Vec<String>> {
    let mut staging = StagedDir::create(dir)?;
    let outputs = output_files(result)?;
    for file in &outputs {
        staging.write(&file.name, &file.bytes)?;
    }
    staging.commit()?;
    Ok(outputs.into_iter().map(|f| f.name).collect())
}

/// A staging directory for the files of one run.
#[derive(Debug)]
pub struct StagedDir {
    staging: PathBuf,
    destination: PathBuf,
    names: Vec<String>,
    committed: bool,
}

impl StagedDir {
    /// Prepares a staging directory for `destination` (`.NAME.skyfront-staging-PID` beside
    /// it), checking early that it can be written (so that a bad DIR fails before the
    /// optimiser runs).
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] when `destination` is a file or cannot be written.
    pub fn create(destination: &Path) -> Result<Self> {
        let refuse = |reason: String| MissionError::OutputDirectory {
            path: destination.to_path_buf(),
            reason,
        };
        if destination.exists() && !destination.is_dir() {
            return Err(refuse("exists and is not a directory".into()));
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
            .map_err(|e| refuse(format!("cannot create {}: {e}", parent.display())))?;
        let staging = parent.join(format!(".{name}.skyfront-staging-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| {
                refuse(format!(
                    "cannot remove stale staging directory {}: {e}",
                    staging.display()
                ))
            })?;
        }
        std::fs::create_dir(&staging).map_err(|e| {
            refuse(format!(
                "cannot be written (creating {} failed: {e})",
                staging.display()
            ))
        })?;
        Ok(Self {
            staging,
            destination: destination.to_path_buf(),
            names: Vec::new(),
            committed: false,
        })
    }

    /// Writes one file into the staging directory.
    ///
    /// # Errors
    /// [`MissionError::File`].
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.staging.join(name);
        std::fs::write(&path, bytes).map_err(|source| MissionError::File {
            action: "write",
            path: path.clone(),
            source,
        })?;
        self.names.push(name.to_string());
        Ok(())
    }

    /// Moves the staged files into the destination.
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] for a read-only destination, [`MissionError::File`].
    pub fn commit(mut self) -> Result<()> {
        if !self.destination.exists() {
            std::fs::rename(&self.staging, &self.destination).map_err(|source| {
                MissionError::File {
                    action: "create output directory",
                    path: self.destination.clone(),
                    source,
                }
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
            return Err(MissionError::OutputDirectory {
                path: self.destination.clone(),
                reason: "is read-only".into(),
            });
        }
        for name in &self.names {
            let from = self.staging.join(name);
            let to = self.destination.join(name);
            std::fs::rename(&from, &to).map_err(|source| MissionError::File {
                action: "move into place",
                path: to.clone(),
                source,
            })?;
        }
        std::fs::remove_dir(&self.staging).ok();
        self.committed = true;
        Ok(())
    }
}

impl Drop for StagedDir {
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
        let mut staging = StagedDir::create(&destination).unwrap();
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
        let mut staging = StagedDir::create(root.path()).unwrap();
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
            let mut staging = StagedDir::create(&destination).unwrap();
            staging.write("a.txt", b"half").unwrap();
        }
        assert!(!destination.exists());
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);
    }

    #[test]
    fn every_output_of_the_sample_result_is_made_and_written() {
        let result = crate::sample::sample_result(40, true);
        let files = output_files(&result).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
        assert!(names.contains(&"mission_7a.plan"));
        assert!(!names.contains(&"mission_8c.plan"), "8c chose nothing");
        assert_eq!(names.len(), if cfg!(feature = "plot") { 12 } else { 8 });
        let root = tempfile::tempdir().unwrap();
        let written = write_output_dir(&result, &root.path().join("run")).unwrap();
        assert_eq!(written, names);
        // `$SKYFRONT_PREVIEW_DIR`, when set, receives the files for a person to look at.
        if let Ok(dir) = std::env::var("SKYFRONT_PREVIEW_DIR") {
            write_output_dir(&result, Path::new(&dir)).unwrap();
        }
    }

    #[test]
    fn without_a_geographic_origin_no_mission_and_no_geojson_is_written() {
        let result = crate::sample::sample_result(10, false);
        let files = output_files(&result).unwrap();
        assert!(files.iter().all(|f| !f.name.ends_with(".plan")));
        let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
        assert!(names.contains(&"trajectories.planar.json"), "{names:?}");
        assert!(!names.iter().any(|n| n.ends_with(".geojson")), "{names:?}");
    }

    #[test]
    fn a_file_in_the_way_is_a_clear_error() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("taken");
        std::fs::write(&file, b"x").unwrap();
        let error = StagedDir::create(&file).unwrap_err().to_string();
        assert!(error.contains("not a directory"), "{error}");
    }
}
