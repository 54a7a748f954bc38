//! Terrain sources as a scenario file names them, and file-reading options.

use std::path::PathBuf;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::grid::{GridSpec, HeightGrid, LengthUnit, NoDataPolicy};
use crate::terrain::{CellSampling, PeakTerrain, RandomTerrainParams};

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

/// Where a scenario's terrain comes from.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum TerrainSource {
    /// [`HeightGrid::paper_default`].
    Paper,
    /// An analytic terrain rasterised on a grid.
    Peaks {
        /// The surface.
        terrain: PeakTerrain,
        /// The grid.
        grid: GridSpec,
        /// How cell values are taken.
        sampling: CellSampling,
    },
    /// A random multi-peak terrain drawn with a seed.
    Random {
        /// Generator parameters.
        params: RandomTerrainParams,
        /// The seed of the `Xoshiro256PlusPlus` generator.
        seed: u64,
    },
    /// An ESRI ASCII grid file.
    EsriAscii {
        /// The file.
        path: PathBuf,
        /// Unit and no-data handling.
        #[cfg_attr(feature = "serde", serde(default))]
        options: ReadOptions,
    },
    /// A single-band GeoTIFF DEM.
    GeoTiff {
        /// The file.
        path: PathBuf,
        /// Unit and no-data handling.
        #[cfg_attr(feature = "serde", serde(default))]
        options: ReadOptions,
    },
}

impl Default for TerrainSource {
    /// The paper scenario's terrain.
    fn default() -> Self {
        TerrainSource::Paper
    }
}

impl TerrainSource {
    /// Build or read the terrain and express it in `unit`.
    ///
    /// # Errors
    /// The errors of the source's constructor or reader.
    pub fn load(&self, unit: LengthUnit) -> Result<HeightGrid> {
        let grid = match self {
            TerrainSource::Paper => HeightGrid::paper_default(),
            TerrainSource::Peaks {
                terrain,
                grid,
                sampling,
            } => terrain.rasterize(grid, *sampling)?,
            TerrainSource::Random { params, seed } => params.generate_seeded(*seed)?,
            TerrainSource::EsriAscii { path, options } => HeightGrid::load_asc(path, options)?,
            TerrainSource::GeoTiff { path, options } => HeightGrid::load_geotiff(path, options)?,
        };
        Ok(if grid.unit() == unit {
            grid
        } else {
            grid.to_unit(unit)
        })
    }
}
