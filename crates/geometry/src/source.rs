//! Options for reading a DEM file. (Which terrain a scenario uses is named by
//! `skyfront_trajectory::scenario::TerrainSource`, the one such enum of the workspace.)

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{LengthUnit, NoDataPolicy};

/// Options for reading a DEM file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct ReadOptions {
    /// The unit of the file's coordinates and heights: files do not say it reliably, so the
    /// caller does. Default: metres, the usual unit of DEMs (not the paper's kilometres).
    pub unit: LengthUnit,
    /// What to do with no-data cells (refuse the file by default).
    pub no_data: NoDataPolicy,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            unit: LengthUnit::Metre,
            no_data: NoDataPolicy::Error,
        }
    }
}

impl ReadOptions {
    /// Options for a file in `unit` with the given no-data policy.
    #[must_use]
    pub fn new(unit: LengthUnit, no_data: NoDataPolicy) -> Self {
        ReadOptions { unit, no_data }
    }
}

/// The largest DEM file read (2 GiB: an ESRI ASCII grid of [`crate::MAX_GRID_CELLS`] cells at
/// about 20 characters a value); docs/limits.md.
pub const MAX_DEM_FILE_BYTES: u64 = 2 << 30;

/// The largest `.prj` sidecar read (1 MiB; a WKT string is a few kB).
pub const MAX_SIDECAR_BYTES: u64 = 1 << 20;

/// Opens a file after checking that it is a regular file (symbolic links followed) of at most
/// `limit` bytes: `/dev/zero`, a FIFO or a directory is refused before any byte is read.
///
/// # Errors
/// [`Error::InputFile`] for a non-regular or too large file, [`Error::Io`] naming the path.
pub fn open_regular_file(path: &Path, limit: u64) -> Result<std::fs::File> {
    let io = |source| Error::Io {
        path: Some(path.to_owned()),
        source,
    };
    let metadata = std::fs::metadata(path).map_err(io)?;
    if !metadata.is_file() {
        return Err(Error::InputFile {
            path: path.to_owned(),
            reason: "is not a regular file".to_owned(),
        });
    }
    if metadata.len() > limit {
        return Err(too_large(path, limit, metadata.len()));
    }
    std::fs::File::open(path).map_err(io)
}

fn too_large(path: &Path, limit: u64, size: u64) -> Error {
    Error::InputFile {
        path: path.to_owned(),
        reason: format!("is larger than the limit of {limit} bytes (found {size}; docs/limits.md)"),
    }
}

/// Reads a whole file checked by [`open_regular_file`]; a file that grows while it is read is
/// cut at `limit + 1` bytes and refused.
///
/// # Errors
/// As [`open_regular_file`].
pub fn read_regular_file(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let file = open_regular_file(path, limit)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|source| Error::Io {
            path: Some(path.to_owned()),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, limit, bytes.len() as u64));
    }
    Ok(bytes)
}
