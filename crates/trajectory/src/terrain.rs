//! Building a scenario's terrain grid from its [`TerrainSource`].

use skyfront_geometry::{CellSampling, Dem, GridSpec, HeightGrid, PeakTerrain, ReadOptions};

use crate::error::{Result, TrajectoryError};
use crate::scenario::{Scenario, TerrainSource};

/// The terrain grid of a scenario, in the scenario's unit.
///
/// The paper's default terrain is built once per process (skyfront-geometry caches it), so
/// that building many problems on the paper scenario is cheap.
///
/// # Errors
/// Terrain construction or file errors of skyfront-geometry (a missing file is its i/o
/// error); [`TrajectoryError::UnknownFormat`] for a file that is neither `.asc` nor `.tif` /
/// `.tiff`; [`TrajectoryError::InvalidOption`] for a DEM in longitude/latitude used by a
/// scenario without a `crs` (its degrees would be read as lengths). A georeferenced scenario's
/// terrain comes from [`Scenario::localize`] instead.
pub fn load_terrain(scenario: &Scenario) -> Result<HeightGrid> {
    let grid = match &scenario.terrain {
        TerrainSource::Peaks {
            grid,
            sampling,
            surface,
            ..
        } => {
            if *grid == GridSpec::default()
                && *sampling == CellSampling::Maximum
                && *surface == PeakTerrain::paper()
            {
                HeightGrid::paper_default()
            } else {
                surface.rasterize(grid, *sampling)?
            }
        }
        TerrainSource::Random { params, seed, .. } => params.generate_seeded(*seed)?,
        TerrainSource::Inline { grid, heights, .. } => HeightGrid::new(*grid, heights.clone())?,
        TerrainSource::Resampled { .. } => crate::georef::load_resampled(scenario)?,
        TerrainSource::File {
            path,
            unit,
            no_data,
            crs,
            ..
        } => {
            let resolved = scenario.dem_file(path)?;
            let options = ReadOptions::new(*unit, *no_data);
            let extension = resolved
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            if !matches!(extension.as_deref(), Some("asc" | "tif" | "tiff")) {
                return Err(TrajectoryError::UnknownFormat { path: resolved });
            }
            let dem = Dem::load(&resolved, &options, *crs)
                .map_err(|error| TrajectoryError::TerrainFile { error })?;
            if let Some(dem_crs) = dem.crs().filter(|c| c.is_geographic()) {
                return Err(TrajectoryError::InvalidOption {
                    field: "crs".to_owned(),
                    reason: format!(
                        "the dem {} is in {dem_crs} (longitude/latitude in degrees): set the \
                         scenario's crs (e.g. crs = \"EPSG:4326\") and give coordinates in \
                         degrees",
                        resolved.display()
                    ),
                });
            }
            dem.into_grid()
        }
    };
    Ok(if grid.unit() == scenario.unit {
        grid
    } else {
        grid.to_unit(scenario.unit)
    })
}
