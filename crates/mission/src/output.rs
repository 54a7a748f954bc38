//! The whole output folder of a run, replaced as one unit.
//!
//! [`output_files`] renders every file of a result in memory, by name; [`StagedDir`] writes
//! them into a complete new folder staged beside the destination DIR
//! (`.NAME.skyfront-staging-PID`, in DIR's parent folder, so on DIR's file system) and, on
//! [`StagedDir::commit`], puts it in DIR's place by renames: a missing DIR appears by one
//! rename; an existing DIR is swapped with the staged folder by one
//! `renameat2(RENAME_EXCHANGE)` on Linux (`renameatx_np(RENAME_SWAP)` on macOS), so at every
//! instant DIR is either the whole previous output or the whole new one, and the previous
//! output (now at the staging path) is then removed. Where the swap is not available (another
//! system, or a file system without it) the previous DIR is first renamed aside
//! (`.NAME.skyfront-old-PID`), the new one renamed in, and the old one removed: DIR is then
//! missing for the instant between the two renames, and a run killed there leaves the
//! previous output whole beside it, which the next run in that place puts back.
//!
//! A folder is replaced as a whole, so a file in DIR that skyfront did not write would be
//! lost: an existing DIR must hold only the files of a previous run (those listed in its
//! [`MANIFEST_NAME`] file, or, for a folder without one, files recognised as skyfront's by
//! their contents, [`is_previous_plan_output`]), else [`StagedDir::create`] refuses it before
//! the run, and [`StagedDir::commit`] checks again before the swap; the run's inputs
//! ([`StagedDir::protect`], [`scenario_inputs`]) are never in it. On error, or if the staging is dropped
//! without a commit, the staging folder is removed and DIR is untouched. Staging folders of
//! processes that no longer run (a `kill -9`, a power cut) are removed by the next
//! [`StagedDir::create`] in that place; a program that handles signals calls
//! [`remove_staged_dirs`] before it exits (the library installs no handler).
//! [`write_output_dir`] does all of it for a plan.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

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
/// `profile.svg`, `convergence.svg`), then for a placed scenario `mission_<label>.plan`
/// (QGroundControl) and `mission_<label>.waypoints` (QGC WPL 110) for each choice that picked
/// a trajectory verified flyable ([`PlanResult::is_flyable`]: at least `min_altitude` above
/// the terrain as the user gave it, everywhere; [`PlanResult::refused_missions`] lists the
/// others) whose flight is not refused ([`crate::flight`]: take-off and landing legs, no-go
/// circles, no-fly zones).
///
/// # Errors
/// The writers' errors.
pub fn output_files(result: &PlanResult) -> Result<Vec<OutputFile>> {
    #[cfg(feature = "plot")]
    {
        let ((head, missions), pictures) = if result.threads > 1 {
            // The pictures (about 60 % of the rendering) on a second thread while this one
            // writes the other files: each file is a pure function of the result, and they are
            // taken (errors included) in the serial order.
            std::thread::scope(|scope| {
                let pictures = scope.spawn(|| pictures(result));
                let files = data_files(result);
                let pictures = pictures
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                (files, pictures)
            })
        } else {
            (data_files(result), pictures(result))
        };
        let mut outputs = head?;
        outputs.extend(pictures?);
        outputs.extend(missions?);
        Ok(outputs)
    }
    #[cfg(not(feature = "plot"))]
    {
        let (head, missions) = data_files(result);
        let mut outputs = head?;
        outputs.extend(missions?);
        Ok(outputs)
    }
}

/// The files of [`output_files`] other than the pictures: the front and the trajectories, then
/// the mission files.
fn data_files(result: &PlanResult) -> (Result<Vec<OutputFile>>, Result<Vec<OutputFile>>) {
    let placed = result.georeference.is_some() || result.geographic_origin.is_some();
    let head = || -> Result<Vec<OutputFile>> {
        Ok(vec![
            render("front.csv", |w| files::write_front_csv(result, w))?,
            render("front.json", |w| files::write_front_json(result, w))?,
            if placed {
                render("trajectories.geojson", |w| {
                    files::write_trajectories_geojson(result, w)
                })?
            } else {
                render("trajectories.planar.json", |w| {
                    files::write_trajectories_planar_json(result, w)
                })?
            },
        ])
    };
    (head(), mission_files(result, placed))
}

/// The four pictures of [`output_files`], in its order.
#[cfg(feature = "plot")]
fn pictures(result: &PlanResult) -> Result<[OutputFile; 4]> {
    Ok([
        render("map.svg", |w| crate::plot::write_map_svg(result, w))?,
        render("front.svg", |w| crate::plot::write_front_svg(result, w))?,
        render("profile.svg", |w| crate::plot::write_profile_svg(result, w))?,
        render("convergence.svg", |w| {
            crate::plot::write_convergence_svg(result, w)
        })?,
    ])
}

/// The mission files of [`output_files`] (none unless `placed`), in its order.
fn mission_files(result: &PlanResult, placed: bool) -> Result<Vec<OutputFile>> {
    let mut outputs = Vec::new();
    if placed {
        // A mission only from a trajectory verified against the terrain as the user gave it
        // (crate::verify): the others are named by `PlanResult::refused_missions`.
        for choice in &result.choices {
            let Some(index) = choice.index else { continue };
            // A trajectory below the terrain clearance (crate::verify) or a refused flight (its
            // take-off or landing fails the terrain check, it enters a no-fly zone) gets no
            // file; the summary and front.json say why.
            if !result.is_flyable(index) || crate::qgc::flight_of(result, index).is_err() {
                continue;
            }
            outputs.push(render(format!("mission_{}.plan", choice.label), |w| {
                crate::qgc::write_qgroundcontrol_plan(result, index, w)
            })?);
            outputs.push(render(
                format!("mission_{}.waypoints", choice.label),
                |w| crate::wpl::write_qgc_wpl(result, index, w),
            )?);
        }
    }
    Ok(outputs)
}

/// Writes every file of [`output_files`] into `dir` as one unit (see the module docs) and
/// returns their names in order. A folder holding one of the scenario's input files
/// ([`PlanResult::inputs`]) is refused, whatever its manifest says. To check DIR before a long
/// run, create the [`StagedDir`] first and write into it afterwards, as `skyfront plan` does.
///
/// # Errors
/// [`MissionError::OutputDirectory`] (also for a folder holding an input of the run),
/// [`MissionError::File`], the writers' errors; `dir` is then as it was.
pub fn write_output_dir(result: &PlanResult, dir: &Path) -> Result<Vec<String>> {
    let mut staging = StagedDir::create(dir)?;
    // The run's inputs are never deleted with the folder it replaces, whatever its manifest.
    for (path, what) in &result.inputs {
        staging.protect(path, what)?;
    }
    let outputs = output_files(result)?;
    for file in &outputs {
        staging.write(&file.name, &file.bytes)?;
    }
    staging.commit()?;
    Ok(outputs.into_iter().map(|f| f.name).collect())
}

/// The file, in every folder a [`StagedDir`] commits, that lists the names of the files
/// skyfront wrote there (one a line after a comment line): the next run replaces a folder
/// whose files are all listed, and refuses one holding anything else.
pub const MANIFEST_NAME: &str = ".skyfront-output";

/// The first line of a manifest.
const MANIFEST_HEADER: &str = "# skyfront output folder: the next run replaces it as a whole; it refuses to if the folder holds files not listed here";

/// The largest manifest read (a folder with a larger one is not recognised as skyfront's).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// The longest part of the destination's name kept in the staging folder's name, so that any
/// valid name (up to 255 bytes) leaves room for the suffix.
const MAX_NAME_IN_STAGING: usize = 100;

const STAGING_MARKER: &str = ".skyfront-staging-";
const ASIDE_MARKER: &str = ".skyfront-old-";

/// The most bytes of a file read to recognise it as a previous output ([`read_json_document`],
/// [`first_line`]): a larger file is not recognised, so its folder is refused.
pub const MAX_RECOGNISED_BYTES: u64 = 256 << 20;

/// The comment every SVG picture of skyfront carries on its second line (after the `<svg ...>`
/// element's opening line), by which [`is_skyfront_svg`] recognises a picture skyfront wrote in
/// a folder without a [`MANIFEST_NAME`]. Pictures of versions before it carry no mark and are
/// not recognised.
pub const SVG_MARK: &str = "<!-- written by skyfront -->";

/// `svg` with [`SVG_MARK`] on its second line, after its first line (the `<svg ...>` opening
/// element); an `svg` that does not start with `<svg` is returned as it is.
#[must_use]
pub fn mark_svg(svg: String) -> String {
    if !svg.starts_with("<svg") {
        return svg;
    }
    match svg.find('\n') {
        Some(end) => {
            let mut marked = String::with_capacity(svg.len() + SVG_MARK.len() + 1);
            marked.push_str(&svg[..=end]);
            marked.push_str(SVG_MARK);
            marked.push('\n');
            marked.push_str(&svg[end + 1..]);
            marked
        }
        None => svg,
    }
}

/// The regular file at `path` (not a link), opened, with its size, if it is at most
/// [`MAX_RECOGNISED_BYTES`].
fn open_small(path: &Path) -> Option<std::fs::File> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    if !meta.is_file() || meta.len() > MAX_RECOGNISED_BYTES {
        return None;
    }
    std::fs::File::open(path).ok()
}

/// The first line of the regular file at `path` (its line end removed), if it is valid UTF-8
/// within 1 MiB.
#[must_use]
pub fn first_line(path: &Path) -> Option<String> {
    use std::io::{BufRead as _, Read as _};
    const MAX_LINE: u64 = 1 << 20;
    let mut line = Vec::new();
    std::io::BufReader::new(open_small(path)?.take(MAX_LINE))
        .read_until(b'\n', &mut line)
        .ok()?;
    if line.last() != Some(&b'\n') && line.len() as u64 >= MAX_LINE {
        return None;
    }
    let line = line.strip_suffix(b"\n").unwrap_or(&line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    String::from_utf8(line.to_vec()).ok()
}

/// The regular file at `path` as one whole JSON document of type `T` (at most
/// [`MAX_RECOGNISED_BYTES`]); `None` when it is not one.
#[must_use]
pub fn read_json_document<T: serde::de::DeserializeOwned>(path: &Path) -> Option<T> {
    serde_json::from_reader(std::io::BufReader::new(open_small(path)?)).ok()
}

/// Whether the file at `path` is an SVG picture skyfront wrote: it starts with `<svg` and its
/// second line is [`SVG_MARK`].
#[must_use]
pub fn is_skyfront_svg(path: &Path) -> bool {
    use std::io::Read as _;
    let mut head = Vec::new();
    if open_small(path)
        .and_then(|file| file.take(64 << 10).read_to_end(&mut head).ok())
        .is_none()
    {
        return false;
    }
    let mut lines = head.split(|&b| b == b'\n');
    lines.next().is_some_and(|first| first.starts_with(b"<svg"))
        && lines.next() == Some(SVG_MARK.as_bytes())
}

/// Whether `header` is the header line of a plan's `front.csv` ([`files::write_front_csv`]):
/// `index`, the six objective keys (in either case), any
/// `chosen_LABEL` columns, an optional `terrain_margin_m`, then `x0,y0,h0`, `x1,y1,h1`, ...
fn is_front_csv_header(header: &str) -> bool {
    let fields: Vec<&str> = header.split(',').collect();
    let keys = crate::result::objective_keys();
    let Some(rest) = fields.strip_prefix(&["index"]) else {
        return false;
    };
    if rest.len() < keys.len()
        || !rest
            .iter()
            .zip(keys)
            .all(|(field, key)| field.eq_ignore_ascii_case(key))
    {
        return false;
    }
    let mut rest = &rest[keys.len()..];
    while let Some((first, tail)) = rest.split_first() {
        match first.strip_prefix("chosen_") {
            Some(label) if !label.is_empty() => rest = tail,
            _ => break,
        }
    }
    if let Some(tail) = rest.strip_prefix(&["terrain_margin_m"]) {
        rest = tail;
    }
    rest.len() % 3 == 0
        && rest.chunks(3).enumerate().all(|(point, axes)| {
            axes.iter()
                .zip(["x", "y", "h"])
                .all(|(field, axis)| *field == format!("{axis}{point}"))
        })
}

/// The two members by which a skyfront JSON file names its format.
#[derive(serde::Deserialize)]
struct FormatHead {
    format: String,
    format_version: u32,
}

/// Whether the GeoJSON at `path` is a plan's `trajectories.geojson`
/// ([`files::write_trajectories_geojson`]): a FeatureCollection whose every feature's
/// `properties.kind` is one skyfront writes, with exactly one `start` and one `target`.
fn is_trajectories_geojson(path: &Path) -> bool {
    let Some(document) = read_json_document::<serde_json::Value>(path) else {
        return false;
    };
    let Some(features) = document
        .get("features")
        .and_then(serde_json::Value::as_array)
    else {
        return false;
    };
    let kinds: Option<Vec<&str>> = features
        .iter()
        .map(|feature| feature.get("properties")?.get("kind")?.as_str())
        .collect();
    let Some(kinds) = kinds else {
        return false;
    };
    let count = |kind: &str| kinds.iter().filter(|k| **k == kind).count();
    document.get("type").and_then(serde_json::Value::as_str) == Some("FeatureCollection")
        && kinds.iter().all(|kind| {
            matches!(
                *kind,
                "pareto_trajectory" | "start" | "target" | "threat_extent" | "no_fly_zone"
            )
        })
        && count("start") == 1
        && count("target") == 1
}

/// Whether the file `name` at `path`, in a folder without a [`MANIFEST_NAME`], is recognisably
/// one `skyfront plan` wrote, by its contents: `front.csv` with a plan's header, `front.json`
/// and `trajectories.planar.json` of a format this version knows, `trajectories.geojson` of a
/// plan's features, the four pictures with [`SVG_MARK`]. Mission files (`mission_*.plan`,
/// `mission_*.waypoints`) are QGroundControl's formats, which tell nothing of who wrote them,
/// and skyfront has written them only into folders with a manifest: never recognised.
pub fn is_previous_plan_output(name: &str, path: &Path) -> bool {
    let format = |expected: &str, versions: std::ops::RangeInclusive<u32>| {
        read_json_document::<FormatHead>(path)
            .is_some_and(|head| head.format == expected && versions.contains(&head.format_version))
    };
    match name {
        "front.csv" => first_line(path).is_some_and(|line| is_front_csv_header(&line)),
        "front.json" => format(
            "skyfront-plan-front",
            files::OLDEST_FRONT_JSON_FORMAT_VERSION..=files::FRONT_JSON_FORMAT_VERSION,
        ),
        "trajectories.planar.json" => format(
            "skyfront-planar-trajectories",
            1..=files::PLANAR_JSON_FORMAT_VERSION,
        ),
        "trajectories.geojson" => is_trajectories_geojson(path),
        "map.svg" | "front.svg" | "profile.svg" | "convergence.svg" => is_skyfront_svg(path),
        _ => false,
    }
}

/// A file that must outlive a run, named for the messages ([`StagedDir::protect`]).
#[derive(Debug, Clone)]
struct Protected {
    path: PathBuf,
    what: String,
}

/// The staging folders of this process not yet committed, and whether
/// [`remove_staged_dirs`] has closed the registry.
#[derive(Debug)]
struct Registry {
    staging: Vec<PathBuf>,
    closed: bool,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    staging: Vec::new(),
    closed: false,
});

fn registry() -> MutexGuard<'static, Registry> {
    // A panic elsewhere while the lock was held leaves a list that is still valid.
    REGISTRY.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes the staging folder of every [`StagedDir`] of this process that is not committed,
/// and makes every later [`StagedDir::create`] and [`StagedDir::commit`] fail with
/// [`MissionError::Interrupted`]. For a program's signal handling (SIGINT, SIGTERM): call it
/// from the thread that receives the signal, then end the process. A commit under way is
/// finished first (the registry's lock is held through the swap), so the destination is
/// always the whole previous output or the whole new one.
///
/// Returns the number of staging folders removed.
pub fn remove_staged_dirs() -> usize {
    registry().close()
}

impl Registry {
    /// Closes the registry and removes its staging folders; returns how many.
    fn close(&mut self) -> usize {
        self.closed = true;
        let staging = std::mem::take(&mut self.staging);
        for path in &staging {
            std::fs::remove_dir_all(path).ok();
        }
        staging.len()
    }
}

/// A complete new output folder, staged beside its destination until [`StagedDir::commit`]
/// puts it in place as one unit (see the module docs).
#[derive(Debug)]
pub struct StagedDir {
    staging: PathBuf,
    /// The destination, symbolic links resolved.
    destination: PathBuf,
    /// As the caller gave it, for messages.
    shown: PathBuf,
    names: Vec<String>,
    committed: bool,
    /// Recognises the files of a folder without a manifest, by name and contents.
    is_previous_output: Recogniser,
    /// Files that must outlive the run ([`StagedDir::protect`]).
    protected: Vec<Protected>,
}

/// Tells, from a file's name and path in a folder without a [`MANIFEST_NAME`], whether it is
/// recognisably a file of a previous output (by its contents: see
/// [`is_previous_plan_output`]).
pub type Recogniser = fn(name: &str, path: &Path) -> bool;

impl StagedDir {
    /// Prepares a staging folder for `destination`, checking early everything that can be
    /// checked, so that a bad DIR fails before the optimiser runs:
    ///
    /// - DIR, if it exists, is a folder (a symbolic link to one is followed: the folder it
    ///   points to is replaced), on the same file system as its parent folder (not a mount
    ///   point), writable, and holds only the files of a previous skyfront run: those its
    ///   [`MANIFEST_NAME`] lists, or, without one, files [`is_previous_plan_output`]
    ///   recognises by their contents; a user's file, a folder, or a file that cannot be
    ///   recognised is refused, naming it;
    /// - a missing DIR's parent folders are created;
    /// - the staging folder `.NAME.skyfront-staging-PID` is created beside DIR (NAME cut to
    ///   100 bytes, so that a long valid name stays within the 255-byte limit of file names),
    ///   which fails for a read-only parent.
    ///
    /// Staging folders of dead processes beside DIR are removed first, and a previous output
    /// left aside by a run killed in the middle of a fallback swap is put back.
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] saying what is wrong with `destination`;
    /// [`MissionError::Interrupted`] after [`remove_staged_dirs`].
    pub fn create(destination: &Path) -> Result<Self> {
        Self::create_recognising(destination, is_previous_plan_output)
    }

    /// [`StagedDir::create`] for an output other than a plan's: an existing folder without a
    /// [`MANIFEST_NAME`] (written by a skyfront version before the manifest, or copied without
    /// it) is recognised as a previous output only when `is_previous_output` accepts every
    /// file in it, given its name and path; it must recognise a file by its contents, never
    /// by its name alone (for a plan, [`StagedDir::create`] uses
    /// [`is_previous_plan_output`]).
    ///
    /// # Errors
    /// As [`StagedDir::create`].
    pub fn create_recognising(destination: &Path, is_previous_output: Recogniser) -> Result<Self> {
        let refuse = |reason: String| MissionError::OutputDirectory {
            path: destination.to_path_buf(),
            reason,
        };
        let resolved = match std::fs::symlink_metadata(destination) {
            Ok(meta) if meta.file_type().is_symlink() || meta.is_dir() => {
                std::fs::canonicalize(destination)
                    .map_err(|e| refuse(format!("cannot be resolved: {}", plain_io(&e))))?
            }
            Ok(_) => return Err(refuse("exists and is not a directory".into())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => destination.to_path_buf(),
            Err(e) => return Err(refuse(format!("cannot be inspected: {}", plain_io(&e)))),
        };
        let Some(name) = resolved
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
        else {
            return Err(refuse(
                "names no folder that can be replaced (give a folder's name)".into(),
            ));
        };
        let parent = match resolved.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| {
            refuse(format!(
                "its folder {} cannot be created: {}",
                parent.display(),
                plain_io(&e)
            ))
        })?;
        let short = cut(&name, MAX_NAME_IN_STAGING);
        remove_stale(&parent, &short, &resolved);
        match std::fs::metadata(&resolved) {
            Ok(meta) if meta.is_dir() => {
                if !same_file_system(&resolved, &parent) {
                    return Err(refuse(
                        "is a mount point (on another file system than its parent folder), so it cannot be replaced as a whole: give a folder inside it".into(),
                    ));
                }
                if !writable(&resolved) {
                    return Err(refuse(
                        "is read-only: its previous files could not be removed".into(),
                    ));
                }
                check_skyfront_folder(&resolved, is_previous_output, &[]).map_err(refuse)?;
            }
            Ok(_) => return Err(refuse("exists and is not a directory".into())),
            Err(_) => {}
        }
        let staging = parent.join(format!(".{short}{STAGING_MARKER}{}", std::process::id()));
        let mut registry = registry();
        if registry.closed {
            return Err(MissionError::Interrupted);
        }
        if registry.staging.contains(&staging) {
            return Err(refuse("is already being written by this process".into()));
        }
        if std::fs::symlink_metadata(&staging).is_ok() {
            // Left by an earlier process with this PID, which therefore no longer runs.
            std::fs::remove_dir_all(&staging).map_err(|e| {
                refuse(format!(
                    "cannot remove the stale staging folder {}: {}",
                    staging.display(),
                    plain_io(&e)
                ))
            })?;
        }
        std::fs::create_dir(&staging).map_err(|e| {
            refuse(format!(
                "cannot be written (creating {} failed: {})",
                staging.display(),
                plain_io(&e)
            ))
        })?;
        registry.staging.push(staging.clone());
        Ok(Self {
            staging,
            destination: resolved,
            shown: destination.to_path_buf(),
            names: Vec::new(),
            committed: false,
            is_previous_output,
            protected: Vec::new(),
        })
    }

    /// Refuses the destination if `file` is in it, now and again at [`StagedDir::commit`]:
    /// the destination is replaced as a whole, so an input of the run there (a scenario, its
    /// DEM, its zone file) would be deleted, whatever the manifest says. `what` names the
    /// file in the message, e.g. `the scenario file`. A missing `file` is not looked for now
    /// but is at the commit. Files are compared as files (links resolved, hard links found).
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] when the destination holds `file`.
    pub fn protect(&mut self, file: &Path, what: &str) -> Result<()> {
        let protected = Protected {
            path: file.to_path_buf(),
            what: what.to_string(),
        };
        if let Some(reason) = holding_protected(&self.destination, std::slice::from_ref(&protected))
        {
            return Err(MissionError::OutputDirectory {
                path: self.shown.clone(),
                reason,
            });
        }
        self.protected.push(protected);
        Ok(())
    }

    /// The staging folder (beside the destination, removed on drop without a commit).
    pub fn staging_path(&self) -> &Path {
        &self.staging
    }

    /// Writes one file into the staging folder and syncs it to disk.
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] for a name that is not a plain file name (empty,
    /// `.`, `..`, with a `/`, a NUL or a line break, longer than 255 bytes, the manifest's, or
    /// written before); [`MissionError::File`] when the write fails.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        if let Some(reason) = bad_name(name) {
            return Err(MissionError::OutputDirectory {
                path: self.shown.clone(),
                reason: format!("cannot hold a file named {}: {reason}", escape(name)),
            });
        }
        if self.names.iter().any(|n| n == name) {
            return Err(MissionError::OutputDirectory {
                path: self.shown.clone(),
                reason: format!("file {} is written twice", escape(name)),
            });
        }
        // A failure names the file as the user will find it (`out/map.svg`), not the staging
        // folder beside it, which is removed with the failed run.
        write_synced(&self.staging.join(name), bytes).map_err(|error| match error {
            MissionError::File { action, source, .. } => MissionError::File {
                action,
                path: self.shown.join(name),
                source,
            },
            other => other,
        })?;
        self.names.push(name.to_string());
        Ok(())
    }

    /// Puts the staged folder in the destination's place as one unit (see the module docs),
    /// after checking again that an existing destination holds only a previous run's files.
    ///
    /// # Errors
    /// [`MissionError::OutputDirectory`] when the destination changed during the run (a
    /// foreign file appeared, it became a file); [`MissionError::File`] when a rename fails;
    /// [`MissionError::Interrupted`] after [`remove_staged_dirs`]. The destination is then as
    /// it was.
    pub fn commit(self) -> Result<()> {
        self.commit_with(exchange)
    }

    /// [`StagedDir::commit`] with the given folder swap (tests pass one that cannot swap, to
    /// take the fallback).
    fn commit_with(mut self, exchange: fn(&Path, &Path) -> std::io::Result<bool>) -> Result<()> {
        let mut manifest = String::from(MANIFEST_HEADER);
        for name in &self.names {
            manifest.push('\n');
            manifest.push_str(name);
        }
        manifest.push('\n');
        write_synced(&self.staging.join(MANIFEST_NAME), manifest.as_bytes())?;
        sync_dir(&self.staging);
        let mut registry = registry();
        if registry.closed {
            return Err(MissionError::Interrupted);
        }
        self.swap(exchange)?;
        registry.staging.retain(|p| *p != self.staging);
        self.committed = true;
        Ok(())
    }

    /// The renames of [`StagedDir::commit`], under the registry's lock.
    fn swap(&self, exchange: fn(&Path, &Path) -> std::io::Result<bool>) -> Result<()> {
        let refuse = |reason: String| MissionError::OutputDirectory {
            path: self.shown.clone(),
            reason,
        };
        let failed = |action: &'static str| {
            move |source: std::io::Error| MissionError::File {
                action,
                path: self.shown.clone(),
                source,
            }
        };
        let parent = self
            .staging
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        match std::fs::symlink_metadata(&self.destination) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                rename_no_replace(&self.staging, &self.destination)
                    .map_err(failed("create the output folder"))?;
            }
            Err(e) => return Err(failed("inspect the output folder")(e)),
            Ok(meta) if meta.is_dir() => {
                check_skyfront_folder(&self.destination, self.is_previous_output, &self.protected)
                    .map_err(refuse)?;
                // The new folder takes the old one's permissions.
                std::fs::set_permissions(&self.staging, meta.permissions()).ok();
                if exchange(&self.staging, &self.destination)
                    .map_err(failed("swap in the new output folder"))?
                {
                    // The previous output is now at the staging path.
                    std::fs::remove_dir_all(&self.staging).ok();
                } else {
                    let aside = parent.join(aside_name(&self.destination));
                    std::fs::rename(&self.destination, &aside)
                        .map_err(failed("move the previous output aside"))?;
                    if let Err(e) = std::fs::rename(&self.staging, &self.destination) {
                        std::fs::rename(&aside, &self.destination).ok();
                        return Err(failed("move the new output into place")(e));
                    }
                    std::fs::remove_dir_all(&aside).ok();
                }
            }
            Ok(_) => return Err(refuse("is no longer a directory".into())),
        }
        sync_dir(&parent);
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let mut registry = registry();
            if let Some(k) = registry.staging.iter().position(|p| *p == self.staging) {
                registry.staging.swap_remove(k);
                std::fs::remove_dir_all(&self.staging).ok();
            }
        }
    }
}

/// Why `name` cannot be a file of an output folder, if it cannot.
fn bad_name(name: &str) -> Option<&'static str> {
    if name.is_empty() || name == "." || name == ".." {
        Some("not a file name")
    } else if name.contains(['/', '\\', '\0', '\n', '\r']) {
        Some("a file name has no slash, NUL or line break")
    } else if name.len() > 255 {
        Some("longer than 255 bytes")
    } else if name == MANIFEST_NAME {
        Some("the name of the manifest")
    } else {
        None
    }
}

/// The name of the folder a fallback swap moves the previous output to.
fn aside_name(destination: &Path) -> String {
    let name = destination
        .file_name()
        .map(|n| cut(&n.to_string_lossy(), MAX_NAME_IN_STAGING))
        .unwrap_or_default();
    format!(".{name}{ASIDE_MARKER}{}", std::process::id())
}

/// The files `scenario` reads, resolved from its folder, each with what it is (for
/// [`StagedDir::protect`]): its DEM file and the DEM's `.prj` sidecar (`.prj` and `.PRJ`), and
/// its zone file (`airspace.file`). The scenario file itself is the caller's to add.
#[must_use]
pub fn scenario_inputs(scenario: &skyfront_trajectory::Scenario) -> Vec<(PathBuf, &'static str)> {
    // The same list a checkpoint never replaces ([`crate::inputs::protected`]).
    crate::inputs::protected(scenario)
        .into_iter()
        .map(|file| {
            let what = file.described();
            (file.path, what)
        })
        .collect()
}

/// Why `dir` must not be replaced because it holds one of `protected`, if it does.
fn holding_protected(dir: &Path, protected: &[Protected]) -> Option<String> {
    if protected.is_empty() {
        return None;
    }
    let entries = std::fs::read_dir(dir).ok()?;
    for entry in entries.flatten() {
        if !entry.file_type().is_ok_and(|t| t.is_file()) {
            // A folder or link is refused as foreign anyway; nothing inside is deleted.
            continue;
        }
        let path = entry.path();
        if let Some(kept) = protected
            .iter()
            .find(|kept| crate::checkpoint::same_file(&path, &kept.path))
        {
            return Some(format!(
                "holds {}, {} of this run, which replacing the folder as a whole would delete; choose another output folder (a new or empty one)",
                escape(&entry.file_name().to_string_lossy()),
                kept.what
            ));
        }
    }
    None
}

/// Whether `dir` holds only the files of a previous run, and none of `protected`: `Err` says
/// what else it holds.
fn check_skyfront_folder(
    dir: &Path,
    is_previous_output: Recogniser,
    protected: &[Protected],
) -> std::result::Result<(), String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot be read: {}", plain_io(&e)))?;
    if let Some(reason) = holding_protected(dir, protected) {
        return Err(reason);
    }
    let manifest = read_manifest(dir);
    let mut foreign = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot be read: {}", plain_io(&e)))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let old_staging = name
            .strip_prefix(STAGING_MARKER)
            .is_some_and(|pid| pid.parse::<u32>().is_ok());
        if (name == MANIFEST_NAME && is_file) || (old_staging && is_dir) {
            // The manifest; a staging folder of a version that staged inside DIR.
            continue;
        }
        if !is_file {
            foreign.push(format!("{} (a folder or link)", escape(&name)));
            continue;
        }
        let listed = match &manifest {
            Some(names) => names.contains(&name),
            None => is_previous_output(&name, &entry.path()),
        };
        if !listed {
            foreign.push(escape(&name));
        }
    }
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let them = if foreign.len() == 1 { "it" } else { "them" };
    let more = foreign.len().saturating_sub(3);
    foreign.truncate(3);
    let mut list = foreign.join(", ");
    if more > 0 {
        list.push_str(&format!(" and {more} more"));
    }
    let why = if manifest.is_some() {
        "not written by skyfront".to_string()
    } else {
        format!(
            "not recognised as written by skyfront (the folder has no {MANIFEST_NAME} manifest, and skyfront replaces such a folder only when the contents of every file in it are its own)"
        )
    };
    Err(format!(
        "holds {list}, {why}; a run replaces the folder as a whole, so move {them} away or choose another output folder (a new or empty one)"
    ))
}

/// The names listed in `dir`'s manifest; `None` without a readable one.
fn read_manifest(dir: &Path) -> Option<Vec<String>> {
    use std::io::Read as _;
    let path = dir.join(MANIFEST_NAME);
    if !std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
        return None;
    }
    let mut text = String::new();
    std::fs::File::open(&path)
        .ok()?
        .take(MAX_MANIFEST_BYTES)
        .read_to_string(&mut text)
        .ok()?;
    let mut lines = text.lines();
    if lines.next() != Some(MANIFEST_HEADER) {
        return None;
    }
    Some(lines.map(str::to_string).collect())
}

/// Removes, in `folder`, the staging folders of processes that no longer run, and puts back
/// at `destination` (if missing) the previous output that a killed fallback swap of the
/// destination named `short` left aside; other asides of dead processes are removed.
fn remove_stale(folder: &Path, short: &str, destination: &Path) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let own_aside = format!(".{short}{ASIDE_MARKER}");
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') || !entry.file_type().is_ok_and(|t| t.is_dir()) {
            continue;
        }
        let (marker, pid) = if let Some((_, pid)) = name.rsplit_once(STAGING_MARKER) {
            (STAGING_MARKER, pid)
        } else if let Some((_, pid)) = name.rsplit_once(ASIDE_MARKER) {
            (ASIDE_MARKER, pid)
        } else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid == std::process::id() || process_runs(pid) {
            continue;
        }
        if marker == ASIDE_MARKER
            && name.starts_with(&own_aside)
            && std::fs::symlink_metadata(destination).is_err()
            && std::fs::rename(entry.path(), destination).is_ok()
        {
            continue;
        }
        std::fs::remove_dir_all(entry.path()).ok();
    }
}

/// Whether process `pid` runs (`kill(pid, 0)`; a process of another user runs too). Where
/// this cannot be known, every process is taken to run, so nothing is removed.
fn process_runs(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Some(pid) = i32::try_from(pid)
            .ok()
            .and_then(rustix::process::Pid::from_raw)
        else {
            return false;
        };
        !matches!(
            rustix::process::test_kill_process(pid),
            Err(rustix::io::Errno::SRCH)
        )
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Swaps the folders `a` and `b` in one step; `Ok(false)` where the system or file system
/// cannot.
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    #[cfg(any(target_os = "linux", target_os = "android", target_vendor = "apple"))]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        use rustix::io::Errno;
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => Ok(true),
            Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => Ok(false),
            Err(e) => Err(e.into()),
        }
    }
    #[cfg(not(any(target_os = "linux", target_os = "android", target_vendor = "apple")))]
    {
        let _ = (a, b);
        Ok(false)
    }
}

/// Renames `from` to a missing `to`, refusing (where the system can) to replace a folder that
/// appeared there meanwhile.
fn rename_no_replace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(any(target_os = "linux", target_os = "android", target_vendor = "apple"))]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        use rustix::io::Errno;
        match renameat_with(CWD, from, CWD, to, RenameFlags::NOREPLACE) {
            Ok(()) => return Ok(()),
            Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => {}
            Err(e) => return Err(e.into()),
        }
    }
    std::fs::rename(from, to)
}

/// Whether `a` and `b` are on one file system (where this cannot be known: yes).
fn same_file_system(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev(),
            _ => true,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (a, b);
        true
    }
}

/// Whether files can be created and removed in `dir` (`access(W_OK)`; elsewhere the
/// read-only flag).
fn writable(dir: &Path) -> bool {
    #[cfg(unix)]
    {
        rustix::fs::access(dir, rustix::fs::Access::WRITE_OK).is_ok()
    }
    #[cfg(not(unix))]
    {
        std::fs::metadata(dir).is_ok_and(|m| !m.permissions().readonly())
    }
}

/// Writes `bytes` to a new file at `path` and syncs it to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write as _;
    let failed = |source| MissionError::File {
        action: "write",
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::create(path).map_err(failed)?;
    file.write_all(bytes).map_err(failed)?;
    file.sync_all().map_err(failed)
}

/// Syncs a folder's entries to disk, where the system allows it (best effort: the renames are
/// atomic whether or not this succeeds; it makes them survive a power cut).
fn sync_dir(dir: &Path) {
    if let Ok(file) = std::fs::File::open(dir) {
        file.sync_all().ok();
    }
}

/// An I/O error's text without Rust's " (os error N)" suffix.
fn plain_io(error: &std::io::Error) -> String {
    let text = error.to_string();
    match text.rfind(" (os error ") {
        Some(k) => text[..k].to_string(),
        None => text,
    }
}

/// `text` with control characters escaped, for a name shown in a message.
fn escape(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}

/// `text` cut to at most `bytes` bytes at a character boundary.
fn cut(text: &str, bytes: usize) -> String {
    let mut end = text.len().min(bytes);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    text[..end].to_string()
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

    /// The entries of `dir`, sorted, with their bytes (folders as `None`).
    fn listing(dir: &Path) -> Vec<(String, Option<Vec<u8>>)> {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                let bytes = std::fs::read(e.path()).ok();
                (e.file_name().into_string().unwrap(), bytes)
            })
            .collect();
        entries.sort();
        entries
    }

    fn commit_files(destination: &Path, files: &[(&str, &[u8])]) -> Result<()> {
        let mut staging = StagedDir::create(destination)?;
        for (name, bytes) in files {
            staging.write(name, bytes)?;
        }
        staging.commit()
    }

    // Issue 15, defect 1: the set changes as one; files of the previous run that the new one
    // does not write go with it.
    #[test]
    fn an_existing_output_is_replaced_as_a_whole() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        commit_files(&out, &[("a.txt", b"old"), ("mission_x.plan", b"old")]).unwrap();
        let manifest = std::fs::read_to_string(out.join(MANIFEST_NAME)).unwrap();
        assert_eq!(
            manifest,
            format!("{MANIFEST_HEADER}\na.txt\nmission_x.plan\n")
        );
        commit_files(&out, &[("a.txt", b"new"), ("b.txt", b"new")]).unwrap();
        let names: Vec<String> = listing(&out).into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, [MANIFEST_NAME, "a.txt", "b.txt"]);
        assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"new");
        // Nothing else is left beside it: the previous output is removed.
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    }

    // Issue 15, defect 1: a user's file in the output folder is never deleted: the folder is
    // refused before the run, and again at the commit if the file appeared during the run.
    #[test]
    fn a_folder_with_a_foreign_file_is_refused_and_left_as_it_was() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("notes.txt"), b"mine").unwrap();
        let error = StagedDir::create(&out).unwrap_err().to_string();
        assert!(
            error.contains("holds notes.txt, not recognised as written by skyfront"),
            "{error}"
        );
        assert_eq!(
            listing(&out),
            [("notes.txt".into(), Some(b"mine".to_vec()))]
        );

        let other = root.path().join("other");
        commit_files(&other, &[("a.txt", b"old")]).unwrap();
        let mut staging = StagedDir::create(&other).unwrap();
        staging.write("a.txt", b"new").unwrap();
        std::fs::write(other.join("late.txt"), b"mine").unwrap();
        let error = staging.commit().unwrap_err().to_string();
        assert!(error.contains("holds late.txt"), "{error}");
        assert_eq!(std::fs::read(other.join("a.txt")).unwrap(), b"old");
        assert_eq!(std::fs::read(other.join("late.txt")).unwrap(), b"mine");
        // The staging folder went with the error.
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 2);
    }

    // A folder without a manifest (an earlier version's, or one copied without it) is
    // replaced only when every file in it is recognisably skyfront's by its contents; a
    // skyfront name with other contents, or another name, is refused.
    #[test]
    fn a_folder_without_a_manifest_is_recognised_by_its_contents() {
        let front_csv = "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,chosen_7a,terrain_margin_m,x0,y0,h0,x1,y1,h1\n1,2\n";
        let planar = r#"{"format": "skyfront-planar-trajectories", "format_version": 1}"#;
        let front_json = r#"{"format": "skyfront-plan-front", "format_version": 3, "x": [1]}"#;
        let svg = format!("<svg width=\"1\">\n{SVG_MARK}\n</svg>\n");
        let error = |files: &[(&str, &str)]| {
            let dir = tempfile::tempdir().unwrap();
            for (name, text) in files {
                std::fs::write(dir.path().join(name), text).unwrap();
            }
            StagedDir::create(dir.path()).err().map(|e| e.to_string())
        };
        assert_eq!(
            error(&[
                ("front.csv", front_csv),
                ("front.json", front_json),
                ("trajectories.planar.json", planar),
                ("map.svg", &svg),
            ]),
            None
        );
        for (name, text) in [
            ("front.csv", "f1,f2,x1,x2\n1,2,3,4\n"),
            ("front.csv", "a,b\n"),
            (
                "front.csv",
                "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,x0,y0\n",
            ),
            ("front.json", r#"{"name": "paper", "nodes": 5}"#),
            (
                "front.json",
                r#"{"format": "skyfront-plan-front", "format_version": 99}"#,
            ),
            (
                "front.json",
                r#"{"format": "skyfront-plan-front", "format_version": 3"#,
            ),
            (
                "trajectories.geojson",
                r#"{"type": "FeatureCollection", "features": []}"#,
            ),
            ("map.svg", "<svg>my logo</svg>"),
            ("mission_7a.plan", r#"{"fileType": "Plan"}"#),
            ("notes.txt", "mine"),
        ] {
            let refused = error(&[("front.csv", front_csv), (name, text)])
                .unwrap_or_else(|| panic!("{name} {text:?} was adopted"));
            assert!(
                refused.contains(&format!(
                    "holds {name}, not recognised as written by skyfront"
                )),
                "{refused}"
            );
        }
        let refused = error(&[("a", ""), ("b", ""), ("c", ""), ("d", ""), ("e", "")]).unwrap();
        assert!(refused.contains("holds a, b, c and 2 more,"), "{refused}");
        assert!(!refused.contains('\n'), "{refused}");
    }

    #[test]
    fn the_csv_header_of_a_plan_is_told_from_others() {
        for header in [
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3",
            "index,e_f1,SIGMA_F1,e_f2,sigma_f2,e_f3,sigma_f3,chosen_1,x0,y0,h0",
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,terrain_margin_m,x0,y0,h0,x1,y1,h1",
        ] {
            assert!(is_front_csv_header(header), "{header}");
        }
        for header in [
            "",
            "index",
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3",
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,chosen_,x0,y0,h0",
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,x0,y0,h0,x2,y2,h2",
            "index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,x0,y0,h0,extra",
        ] {
            assert!(!is_front_csv_header(header), "{header}");
        }
    }

    #[test]
    fn another_outputs_files_can_be_recognised() {
        let root = tempfile::tempdir().unwrap();
        std::fs::write(root.path().join("runs.csv"), b"old").unwrap();
        assert!(StagedDir::create(root.path()).is_err());
        let mut staging = StagedDir::create_recognising(root.path(), |name, path| {
            name == "runs.csv" && std::fs::read(path).is_ok_and(|b| b == b"old")
        })
        .unwrap();
        staging.write("runs.csv", b"new").unwrap();
        staging.commit().unwrap();
        assert_eq!(std::fs::read(root.path().join("runs.csv")).unwrap(), b"new");
    }

    // An input of the run in the output folder is never deleted, even when the manifest
    // lists its name (a user wrote a scenario over a previous front.json), and even as a hard
    // link.
    #[test]
    fn a_protected_file_in_the_folder_is_refused_now_and_at_the_commit() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        commit_files(&out, &[("front.json", b"old"), ("dem.asc", b"old")]).unwrap();
        std::fs::write(out.join("front.json"), b"the user's scenario").unwrap();
        let mut staging = StagedDir::create(&out).unwrap();
        let error = staging
            .protect(&out.join("front.json"), "the scenario file")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("holds front.json, the scenario file of this run"),
            "{error}"
        );
        // Outside the folder: nothing to protect. A hard link inside is found at the commit.
        let elsewhere = root.path().join("dem.asc");
        std::fs::write(&elsewhere, b"heights").unwrap();
        staging
            .protect(&elsewhere, "the scenario's DEM file")
            .unwrap();
        staging.write("front.json", b"new").unwrap();
        std::fs::remove_file(out.join("dem.asc")).unwrap();
        std::fs::hard_link(&elsewhere, out.join("dem.asc")).unwrap();
        let error = staging.commit().unwrap_err().to_string();
        assert!(
            error.contains("holds dem.asc, the scenario's DEM file"),
            "{error}"
        );
        assert_eq!(
            std::fs::read(out.join("front.json")).unwrap(),
            b"the user's scenario"
        );
        assert_eq!(std::fs::read(out.join("dem.asc")).unwrap(), b"heights");
    }

    #[test]
    fn a_mark_goes_on_the_second_line_of_an_svg() {
        let marked = mark_svg("<svg a=\"1\">\n<rect/>\n</svg>\n".to_string());
        assert_eq!(
            marked,
            format!("<svg a=\"1\">\n{SVG_MARK}\n<rect/>\n</svg>\n")
        );
        assert_eq!(mark_svg("plain".to_string()), "plain");
        let root = tempfile::tempdir().unwrap();
        let path = root.path().join("a.svg");
        std::fs::write(&path, &marked).unwrap();
        assert!(is_skyfront_svg(&path));
        std::fs::write(&path, "<svg a=\"1\">\n<rect/>\n</svg>\n").unwrap();
        assert!(!is_skyfront_svg(&path));
    }

    // Issue 15, defect 1 (its reproduction): a folder where a file goes is refused before the
    // run, naming it, and nothing is changed.
    #[test]
    fn a_folder_in_the_way_of_a_file_is_refused_before_the_run() {
        let root = tempfile::tempdir().unwrap();
        let old = b"index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3\n";
        std::fs::write(root.path().join("front.csv"), old).unwrap();
        std::fs::create_dir(root.path().join("profile.svg")).unwrap();
        std::fs::write(root.path().join("profile.svg").join("keep"), b"k").unwrap();
        let error = StagedDir::create(root.path()).unwrap_err().to_string();
        assert!(
            error.contains("holds profile.svg (a folder or link)"),
            "{error}"
        );
        assert_eq!(std::fs::read(root.path().join("front.csv")).unwrap(), old);
        assert!(root.path().join("profile.svg").join("keep").exists());
    }

    // Where the system cannot swap two folders, the previous output goes aside, the new one
    // in, and the old one is removed: the same result.
    #[test]
    fn the_fallback_swap_gives_the_same_folder() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        commit_files(&out, &[("a.txt", b"old"), ("old.txt", b"old")]).unwrap();
        let mut staging = StagedDir::create(&out).unwrap();
        staging.write("a.txt", b"new").unwrap();
        staging.commit_with(|_, _| Ok(false)).unwrap();
        let names: Vec<String> = listing(&out).into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, [MANIFEST_NAME, "a.txt"]);
        assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    }

    // A fallback swap killed between its two renames left the previous output aside and no
    // DIR: the next run puts it back (and then replaces it as usual).
    #[test]
    fn a_previous_output_left_aside_by_a_killed_swap_is_put_back() {
        let root = tempfile::tempdir().unwrap();
        let aside = root.path().join(".run.skyfront-old-4294967");
        std::fs::create_dir(&aside).unwrap();
        std::fs::write(aside.join("front.csv"), b"old").unwrap();
        let manifest = format!("{MANIFEST_HEADER}\nfront.csv\n");
        std::fs::write(aside.join(MANIFEST_NAME), manifest).unwrap();
        let stale_other = root.path().join(".else.skyfront-old-4294967");
        std::fs::create_dir(&stale_other).unwrap();
        let out = root.path().join("run");
        let staging = StagedDir::create(&out).unwrap();
        assert_eq!(std::fs::read(out.join("front.csv")).unwrap(), b"old");
        assert!(!aside.exists());
        assert!(!stale_other.exists());
        drop(staging);
        assert_eq!(std::fs::read(out.join("front.csv")).unwrap(), b"old");
    }

    // The registry behind `remove_staged_dirs` (tested on its own instance: closing the
    // process's registry would stop the other tests' outputs).
    #[test]
    fn closing_the_registry_removes_its_staging_folders() {
        let root = tempfile::tempdir().unwrap();
        let staging = root.path().join(".run.skyfront-staging-1");
        std::fs::create_dir(&staging).unwrap();
        std::fs::write(staging.join("a.txt"), b"x").unwrap();
        let mut registry = Registry {
            staging: vec![staging.clone()],
            closed: false,
        };
        assert_eq!(registry.close(), 1);
        assert!(registry.closed);
        assert!(!staging.exists());
        assert_eq!(registry.close(), 0);
    }

    #[test]
    fn names_that_are_not_plain_file_names_are_refused() {
        let root = tempfile::tempdir().unwrap();
        let mut staging = StagedDir::create(&root.path().join("run")).unwrap();
        for name in ["", "..", "a/b", "a\nb", MANIFEST_NAME] {
            let error = staging.write(name, b"x").unwrap_err().to_string();
            assert!(error.contains("cannot hold a file named"), "{error}");
            assert!(!error.contains('\n'), "{error}");
        }
        staging.write("a.txt", b"x").unwrap();
        let error = staging.write("a.txt", b"y").unwrap_err().to_string();
        assert!(error.contains("a.txt is written twice"), "{error}");
    }

    #[test]
    #[cfg(unix)]
    fn a_symbolic_link_to_a_folder_replaces_the_folder_it_points_to() {
        let root = tempfile::tempdir().unwrap();
        let real = root.path().join("real");
        commit_files(&real, &[("a.txt", b"old")]).unwrap();
        let link = root.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        commit_files(&link, &[("a.txt", b"new")]).unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(real.join("a.txt")).unwrap(), b"new");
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
        assert!(names.contains(&"mission_7a.waypoints"));
        let flyable = result
            .choices
            .iter()
            .filter(|c| {
                c.index
                    .is_some_and(|i| crate::qgc::flight_of(&result, i).is_ok())
            })
            .count();
        assert!(flyable >= 1);
        let base = if cfg!(feature = "plot") { 7 } else { 3 };
        assert_eq!(names.len(), base + 2 * flyable);
        let root = tempfile::tempdir().unwrap();
        let written = write_output_dir(&result, &root.path().join("run")).unwrap();
        assert_eq!(written, names);
        // `$SKYFRONT_PREVIEW_DIR`, when set, receives the files for a person to look at.
        if let Ok(dir) = std::env::var("SKYFRONT_PREVIEW_DIR") {
            write_output_dir(&result, Path::new(&dir)).unwrap();
        }
    }

    /// With more than one thread the pictures are rendered on a second thread: the same
    /// files, bytes and order as on one.
    #[test]
    fn the_files_do_not_depend_on_the_threads() {
        for placed in [true, false] {
            let mut result = crate::sample::sample_result(40, placed);
            result.threads = 1;
            let one = output_files(&result).unwrap();
            result.threads = 2;
            assert_eq!(output_files(&result).unwrap(), one, "placed: {placed}");
            assert!(one.len() >= if cfg!(feature = "plot") { 7 } else { 3 });
        }
    }

    #[test]
    fn a_refused_flight_gets_no_mission_file() {
        let mut result = crate::sample::sample_result(40, true);
        let refused = result.flights[0].index;
        result.flights[0].outcome = crate::flight::FlightOutcome::Refused {
            reason: "test".into(),
        };
        let files = output_files(&result).unwrap();
        for choice in result.choices.iter().filter(|c| c.index == Some(refused)) {
            let plan = format!("mission_{}.plan", choice.label);
            assert!(files.iter().all(|f| f.name != plan), "{plan}");
        }
        assert!(files.iter().any(|f| f.name.ends_with(".waypoints")));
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
    #[cfg(unix)]
    fn long_names_work_and_read_only_folders_fail_early() {
        let root = tempfile::tempdir().unwrap();
        let long = root.path().join("d".repeat(240));
        let mut staging = StagedDir::create(&long).unwrap();
        staging.write("a.txt", b"x").unwrap();
        staging.commit().unwrap();
        assert!(long.join("a.txt").exists());
        if Path::new("/proc/self").exists() {
            let error = StagedDir::create(Path::new("/proc"))
                .unwrap_err()
                .to_string();
            assert!(error.contains("mount point"), "{error}");
        }
        let read_only = root.path().join("ro");
        commit_files(&read_only, &[("a.txt", b"x")]).unwrap();
        std::fs::set_permissions(
            &read_only,
            std::os::unix::fs::PermissionsExt::from_mode(0o555),
        )
        .unwrap();
        // Root writes anywhere; the check is the kernel's access(2).
        let refused = StagedDir::create(&read_only).is_err();
        assert_eq!(refused, !writable(&read_only));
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
