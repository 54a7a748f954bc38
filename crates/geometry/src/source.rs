//! Options for reading a DEM file. (Which terrain a scenario uses is named by
//! `skyfront_trajectory::scenario::TerrainSource`, the one such enum of the workspace.)

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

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
