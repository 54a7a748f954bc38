//! The whole output folder of a plan, written so that an error leaves nothing half-written.
//!
//! [`output_files`] renders every file of a result in memory, by name; [`StagedDir`] stages
//! them in a directory next to a missing DIR, or inside an existing one (same file system
//! either way, so the final moves are renames; docs/limits.md). On [`StagedDir::commit`] a
//! missing DIR is created by renaming the staging directory; an existing DIR receives each
//! file by an atomic rename once no name is taken by a folder (files of the same name are
//! replaced, other files are left alone). On error, or if the staging is dropped without a commit, the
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
    /// Prepares a staging directory for `destination`, checking early that the files can be
    /// moved into place (so that a bad DIR fails before the optimiser runs):
    ///
    /// - a missing DIR is staged beside it, as `.NAME.skyfront-staging-PID` (NAME cut to 100
    ///   bytes, so a long valid name stays within the 255-byte limit of file names), and
    ///   appears by one rename on commit;
    /// - an existing DIR is staged inside it, as `.skyfront-staging-PID`: on the same file
    ///   system whatever is mounted there, and a read-only DIR (or `/proc`) fails here.
    ///
    /// Staging directories left by dead processes (a `kill -9`, a power cut) are removed.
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
        let staging = if destination.is_dir() {
            remove_stale_staging(destination);
            destination.join(format!(".skyfront-staging-{}", std::process::id()))
        } else {
            let name = destination
                .file_name()
                .map(|n| cut(&n.to_string_lossy(), 100))
                .unwrap_or_else(|| "out".to_string());
            let parent = match destination.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            std::fs::create_dir_all(&parent)
                .map_err(|e| refuse(format!("cannot create {}: {e}", parent.display())))?;
            remove_stale_staging(&parent);
            parent.join(format!(".{name}.skyfront-staging-{}", std::process::id()))
        };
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
        // Every name must be free for a file before the first one moves, so that a folder
        // in the way leaves DIR untouched.
        for name in &self.names {
            let to = self.destination.join(name);
            if std::fs::symlink_metadata(&to).is_ok_and(|m| m.is_dir()) {
                return Err(MissionError::OutputDirectory {
                    path: self.destination.clone(),
                    reason: format!("{name} is a directory there; the file cannot replace it"),
                });
            }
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

/// `text` cut to at most `bytes` bytes at a character boundary.
fn cut(text: &str, bytes: usize) -> String {
    let mut end = text.len().min(bytes);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    text[..end].to_string()
}

/// Removes the staging directories in `folder` of processes that no longer run (found by
/// `/proc/PID`; where there is no `/proc`, nothing is removed).
fn remove_stale_staging(folder: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let Some((_, pid)) = name.rsplit_once(".skyfront-staging-") else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        let alive = Path::new(&format!("/proc/{pid}")).exists();
        if !alive && name.starts_with('.') && entry.file_type().is_ok_and(|t| t.is_dir()) {
            std::fs::remove_dir_all(entry.path()).ok();
        }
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

    // Issue 15, defect 1: a folder in the way of one file leaves DIR untouched.
    #[test]
    fn a_folder_in_the_way_fails_before_any_file_moves() {
        let root = tempfile::tempdir().unwrap();
        std::fs::write(root.path().join("a.txt"), b"old").unwrap();
        std::fs::create_dir(root.path().join("b.txt")).unwrap();
        let mut staging = StagedDir::create(root.path()).unwrap();
        staging.write("a.txt", b"new").unwrap();
        staging.write("b.txt", b"new").unwrap();
        let error = staging.commit().unwrap_err().to_string();
        assert!(error.contains("b.txt is a directory"), "{error}");
        assert_eq!(std::fs::read(root.path().join("a.txt")).unwrap(), b"old");
        let mut names: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["a.txt", "b.txt"]);
    }

    // Issue 15, defect 1: staging folders of dead processes are removed on the next run.
    #[test]
    fn stale_staging_of_dead_processes_is_removed() {
        let root = tempfile::tempdir().unwrap();
        // PIDs above the kernel's pid_max (4194304 at most) never run.
        let stale = root.path().join(".run.skyfront-staging-4294967");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("front.csv"), b"half").unwrap();
        let staging = StagedDir::create(&root.path().join("run")).unwrap();
        drop(staging);
        assert!(!stale.exists());
    }

    // Issue 15, defect 8: a valid 240-character folder name is accepted (the staging name is
    // cut), and a read-only existing folder fails when the staging is created, before a run.
    #[test]
    fn long_names_work_and_read_only_folders_fail_early() {
        let root = tempfile::tempdir().unwrap();
        let long = root.path().join("d".repeat(240));
        let mut staging = StagedDir::create(&long).unwrap();
        staging.write("a.txt", b"x").unwrap();
        staging.commit().unwrap();
        assert!(long.join("a.txt").exists());
        if Path::new("/proc/self").exists() {
            assert!(StagedDir::create(Path::new("/proc")).is_err());
        }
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
