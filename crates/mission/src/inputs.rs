//! The files a plan's scenario reads besides itself: its DEM (`terrain.path`), the DEM's
//! `.prj` sidecar and its zone file (`airspace.file`). A checkpoint never replaces one of
//! them ([`protected`]), and records the digest of each ([`InputDigest`]), so that a resumed
//! plan refuses files that are not the ones the checkpointed run read
//! ([`MissionError::InputChanged`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use skyfront_geometry::{Dem, MAX_SIDECAR_BYTES};
use skyfront_trajectory::{MAX_SCENARIO_FILE_BYTES, Scenario, scenario::TerrainSource};

use crate::checkpoint::same_file;
use crate::error::MissionError;

/// The field of the DEM file.
const TERRAIN: &str = "terrain.path";
/// The DEM's `.prj` sidecar (no field of its own: it is found beside `terrain.path`).
const SIDECAR: &str = "terrain.path .prj";
/// The zone file.
const ZONES: &str = "airspace.file";

/// A file a scenario reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct InputFile {
    /// The scenario field that names it ([`SIDECAR`] for the `.prj`).
    pub field: &'static str,
    /// The file, resolved against the scenario's folder.
    pub path: PathBuf,
}

impl InputFile {
    /// What the file is, in words: "terrain file", "terrain file's .prj sidecar", "zone file".
    pub fn what(&self) -> &'static str {
        what(self.field)
    }

    /// The field as a message names it: "terrain.path", "beside terrain.path", "airspace.file".
    pub fn named_by(&self) -> String {
        field_words(self.field)
    }

    /// The file as an output folder's refusal names it: "the scenario's DEM file", "the .prj
    /// of the scenario's DEM", "the scenario's zone file (airspace.file)".
    pub fn described(&self) -> &'static str {
        match self.field {
            TERRAIN => "the scenario's DEM file",
            SIDECAR => "the .prj of the scenario's DEM",
            ZONES => "the scenario's zone file (airspace.file)",
            _ => "a file the scenario reads",
        }
    }
}

/// [`InputFile::what`] of a field.
fn what(field: &str) -> &'static str {
    match field {
        TERRAIN => "terrain file",
        SIDECAR => "terrain file's .prj sidecar",
        ZONES => "zone file",
        _ => "input file",
    }
}

/// The field as a message names it: "terrain.path", "beside terrain.path", "airspace.file".
fn field_words(field: &str) -> String {
    if field == SIDECAR {
        format!("beside {TERRAIN}")
    } else {
        field.to_owned()
    }
}

/// The DEM file of `scenario` (`source = "file"` or `"resampled"`), resolved.
fn terrain_file(scenario: &Scenario) -> Option<PathBuf> {
    match &scenario.terrain {
        TerrainSource::File { path, .. } | TerrainSource::Resampled { path, .. } => {
            Some(scenario.resolve_path(path))
        }
        _ => None,
    }
}

/// The zone file of `scenario`, resolved.
fn zone_file(scenario: &Scenario) -> Option<PathBuf> {
    scenario
        .airspace
        .file
        .as_ref()
        .map(|path| scenario.resolve_path(path))
}

/// Every place of a file `scenario` reads, which a checkpoint must never replace: its DEM,
/// both places of the DEM's sidecar (`.prj` and `.PRJ`, whether or not one exists: a
/// checkpoint written there would become the DEM's CRS) and its zone file.
pub(crate) fn protected(scenario: &Scenario) -> Vec<InputFile> {
    let mut files = Vec::new();
    if let Some(dem) = terrain_file(scenario) {
        for extension in ["prj", "PRJ"] {
            files.push(InputFile {
                field: SIDECAR,
                path: dem.with_extension(extension),
            });
        }
        files.insert(
            0,
            InputFile {
                field: TERRAIN,
                path: dem,
            },
        );
    }
    if let Some(zones) = zone_file(scenario) {
        files.push(InputFile {
            field: ZONES,
            path: zones,
        });
    }
    files
}

/// Whether `a` and `b` are the same file (same device and inode), or, when one of them does
/// not exist, the same name in the same folder (the folders' canonical paths compared).
pub(crate) fn same_place(a: &Path, b: &Path) -> bool {
    if same_file(a, b) {
        return true;
    }
    let place = |p: &Path| -> Option<PathBuf> {
        let name = p.file_name()?;
        let folder = match p.parent() {
            Some(folder) if !folder.as_os_str().is_empty() => folder,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(folder).ok()?.join(name))
    };
    matches!((place(a), place(b)), (Some(x), Some(y)) if x == y)
}

/// The digest of a file a plan's scenario read, as its checkpoint records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct InputDigest {
    /// The scenario field that names it: `terrain.path`, `terrain.path .prj`, `airspace.file`.
    pub field: String,
    /// The file, resolved and made absolute.
    pub path: PathBuf,
    /// Its content digest, `fnv1a64:` and 16 hexadecimal digits: for the DEM
    /// [`Dem::digest`] (its bytes, then its `.prj`'s), for the others
    /// [`skyfront_geometry::file_digest`].
    pub digest: String,
}

/// A file whose digest cannot be computed.
#[derive(Debug)]
pub(crate) struct Unreadable {
    field: &'static str,
    path: PathBuf,
    error: skyfront_geometry::Error,
}

impl Unreadable {
    /// The error of a plan that is not resumed: the reader's (it names the file).
    pub fn into_error(self) -> MissionError {
        MissionError::Geometry(self.error)
    }

    /// The refusal of a resumed plan whose checkpoint is `checkpoint`.
    fn refusal(&self, checkpoint: &Path) -> MissionError {
        MissionError::InputChanged {
            checkpoint: checkpoint.to_owned(),
            what: what(self.field),
            field: field_words(self.field),
            file: self.path.clone(),
            change: format!("can no longer be read ({})", self.error),
        }
    }
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}

fn digest_of(
    field: &'static str,
    path: PathBuf,
    digest: impl FnOnce(&Path) -> skyfront_geometry::Result<String>,
) -> Result<InputDigest, Unreadable> {
    match digest(&path) {
        Ok(digest) => Ok(InputDigest {
            field: field.to_owned(),
            path: absolute(&path),
            digest,
        }),
        Err(error) => Err(Unreadable { field, path, error }),
    }
}

/// Whether building the problem of `scenario` computes its DEM's digest before it reads the
/// DEM ([`Scenario::localize`] for a `crs` scenario, and the check of a `resampled` terrain):
/// [`from_load`] then gives it, and the DEM is not read once more for it.
fn digested_by_load(scenario: &Scenario) -> bool {
    match &scenario.terrain {
        TerrainSource::File { .. } => scenario.crs.is_some(),
        TerrainSource::Resampled { .. } => true,
        _ => false,
    }
}

/// The digests of the files `scenario` reads, but the DEM's when building the problem
/// computes it ([`from_load`]): to be taken before the problem is built, so that a file
/// changed while it is read is found different on resume, never the other way round.
pub(crate) fn before_load(scenario: &Scenario) -> Result<Vec<InputDigest>, Unreadable> {
    let mut digests = Vec::new();
    if let Some(dem) = terrain_file(scenario) {
        if !digested_by_load(scenario) {
            digests.push(digest_of(TERRAIN, dem.clone(), |p| Dem::digest(p))?);
        }
        if let Some(prj) = Dem::sidecar(&dem) {
            digests.push(digest_of(SIDECAR, prj, |p| {
                skyfront_geometry::file_digest(p, MAX_SIDECAR_BYTES)
            })?);
        }
    }
    if let Some(zones) = zone_file(scenario) {
        digests.push(digest_of(ZONES, zones, |p| {
            skyfront_geometry::file_digest(p, MAX_SCENARIO_FILE_BYTES)
        })?);
    }
    Ok(digests)
}

/// The DEM's digest of `scenario` as the problem's build computed it, from the planning
/// frame's scenario `local` ([`skyfront_trajectory::TrajectoryProblem::scenario`], whose
/// terrain is then `resampled`, with the digest), if it did.
pub(crate) fn from_load(scenario: &Scenario, local: &Scenario) -> Option<InputDigest> {
    if !digested_by_load(scenario) {
        return None;
    }
    let TerrainSource::Resampled { digest, .. } = &local.terrain else {
        return None;
    };
    Some(InputDigest {
        field: TERRAIN.to_owned(),
        path: absolute(&terrain_file(scenario)?),
        digest: digest.clone(),
    })
}

/// The digests of every file `scenario` reads, the DEM's read for it: the diagnosis of a
/// resumed plan whose problem cannot be built (the error path only).
fn all(scenario: &Scenario) -> Result<Vec<InputDigest>, Unreadable> {
    let mut digests = before_load(scenario)?;
    if digested_by_load(scenario)
        && let Some(dem) = terrain_file(scenario)
    {
        digests.insert(0, digest_of(TERRAIN, dem, |p| Dem::digest(p))?);
    }
    Ok(digests)
}

/// The input digests a resumed checkpoint recorded (`None`: a format before 3, which records
/// none): refused when there are none and `scenario` reads a file, since a change to it could
/// not be found.
pub(crate) fn recorded<'r>(
    inputs: Option<&'r [InputDigest]>,
    scenario: &Scenario,
    checkpoint: &Path,
) -> Result<&'r [InputDigest], MissionError> {
    if let Some(inputs) = inputs {
        return Ok(inputs);
    }
    match protected(scenario).first() {
        None => Ok(&[]),
        Some(file) => Err(MissionError::Checkpoint {
            path: checkpoint.to_owned(),
            reason: format!(
                "is of a format before version {}, which records no digest of the files the \
                 scenario reads (its {} {}), so a change to them since it was written cannot \
                 be found; start a new plan (this build's checkpoints record them)",
                crate::checkpoint::PLAN_CHECKPOINT_VERSION,
                file.what(),
                file.path.display()
            ),
        }),
    }
}

/// Refuses the files `found` of a resumed plan that are not those its checkpoint `checkpoint`
/// recorded: a digest that differs, a file the checkpointed run did not read (a `.prj` put
/// beside the DEM), a file it read that is no longer read (a `.prj` removed).
/// The sidecar and the zone file are named before the DEM (whose digest covers its sidecar).
///
/// # Errors
/// [`MissionError::InputChanged`] naming the first such file.
pub(crate) fn check(
    recorded: &[InputDigest],
    found: &[InputDigest],
    checkpoint: &Path,
) -> Result<(), MissionError> {
    let find = |list: &[InputDigest], field: &str| list.iter().find(|d| d.field == field).cloned();
    for field in [SIDECAR, ZONES, TERRAIN] {
        let change = match (find(recorded, field), find(found, field)) {
            (Some(there), Some(here)) if there.digest != here.digest => {
                let mut change = format!(
                    "has changed since the checkpoint was written (its digest is {}, the \
                     checkpoint records {})",
                    here.digest, there.digest
                );
                if there.path != here.path {
                    change.push_str(&format!(
                        "; the checkpointed run read {}",
                        there.path.display()
                    ));
                }
                Some((here.path, change))
            }
            (None, Some(here)) => Some((
                here.path,
                "was not read by the checkpointed run (it has appeared since the checkpoint \
                 was written)"
                    .to_owned(),
            )),
            (Some(there), None) => Some((
                there.path,
                "was read by the checkpointed run and is not read any more (it has gone since \
                 the checkpoint was written)"
                    .to_owned(),
            )),
            _ => None,
        };
        if let Some((file, change)) = change {
            return Err(MissionError::InputChanged {
                checkpoint: checkpoint.to_owned(),
                what: what(field),
                field: field_words(field),
                file,
                change,
            });
        }
    }
    Ok(())
}

/// The check of a resumed plan before its problem is built: every file whose digest is taken
/// before the build ([`before_load`]) against the checkpoint's; the DEM's, when the build
/// computes it, waits for [`from_load`].
///
/// # Errors
/// [`MissionError::InputChanged`], also for a file that can no longer be read.
pub(crate) fn check_before_load(
    recorded: &[InputDigest],
    found: &Result<Vec<InputDigest>, Unreadable>,
    scenario: &Scenario,
    checkpoint: &Path,
) -> Result<(), MissionError> {
    match found {
        Ok(found) => {
            // Every recorded file but a DEM still to be digested must be found again.
            let pending = digested_by_load(scenario).then_some(TERRAIN);
            let expected: Vec<InputDigest> = recorded
                .iter()
                .filter(|d| Some(d.field.as_str()) != pending)
                .cloned()
                .collect();
            check(&expected, found, checkpoint)
        }
        Err(unreadable) => Err(unreadable.refusal(checkpoint)),
    }
}

/// The refusal of a resumed plan whose problem could not be built, when its files are not the
/// checkpoint's (a DEM that changed and no longer reads, say): `None` when they are.
pub(crate) fn diagnose(
    recorded: &[InputDigest],
    scenario: &Scenario,
    checkpoint: &Path,
) -> Option<MissionError> {
    match all(scenario) {
        Ok(found) => check(recorded, &found, checkpoint).err(),
        Err(unreadable) => Some(unreadable.refusal(checkpoint)),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn digest(field: &str, digest: &str) -> InputDigest {
        InputDigest {
            field: field.to_owned(),
            path: PathBuf::from(format!("/data/{field}")),
            digest: digest.to_owned(),
        }
    }

    #[test]
    fn the_first_changed_file_is_named_the_sidecar_before_the_dem() {
        let recorded = [digest(TERRAIN, "a"), digest(SIDECAR, "b")];
        let here = Path::new("plan.ck");
        assert!(check(&recorded, &recorded, here).is_ok());
        let changed = [digest(TERRAIN, "c"), digest(SIDECAR, "d")];
        let error = check(&recorded, &changed, here).unwrap_err();
        assert_eq!(
            error.to_string(),
            "checkpoint plan.ck: the scenario's terrain file's .prj sidecar /data/terrain.path \
             .prj (beside terrain.path) has changed since the checkpoint was written (its \
             digest is d, the checkpoint records b); restore it as it was when the checkpoint \
             was written, or start a new plan instead of resuming this one"
        );
        // A sidecar gone, and one that appeared.
        let gone = [digest(TERRAIN, "a")];
        let error = check(&recorded, &gone, here).unwrap_err();
        assert!(
            error.to_string().contains("is not read any more"),
            "{error}"
        );
        let error = check(&gone, &recorded, here).unwrap_err();
        assert!(error.to_string().contains("has appeared"), "{error}");
    }
}
