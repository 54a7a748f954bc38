//! # skyfront-geometry
//!
//! Terrain and threat geometry for UAV trajectory planning (Section 3 of Yu, Jiang et al.,
//! "Multi-Objective UAV Trajectory Planning in Uncertain Environment", Symmetry 2021).
//!
//! - [`HeightGrid`]: the paper's m x n terrain matrix Q over a rectangular extent, with the cell
//!   lookup (the paper's reading: each cell holds its highest terrain) and bilinear
//!   interpolation ([`HeightLookup`]), a typed policy outside the extent ([`OutsidePolicy`]),
//!   explicit no-data handling ([`NoDataPolicy`]) and the statistics the model needs
//!   ([`HeightGrid::mean_height`] is the paper's h_avg).
//! - Terrain sources: [`HeightGrid::paper_default`] (our terrain for the paper's scenario, which
//!   gives none), [`PeakTerrain`] and [`RandomTerrainParams`] (seeded Gaussian peaks over a base
//!   surface), ESRI ASCII grids ([`HeightGrid::read_asc`], [`HeightGrid::write_asc`]) and
//!   single-band GeoTIFF DEMs ([`HeightGrid::read_geotiff`]), read with [`ReadOptions`]
//!   (skyfront-trajectory's `TerrainSource` names any of them in a scenario file).
//! - Real places: coordinate reference systems ([`Crs`]: WGS84 longitude/latitude and the
//!   datums within a metre of it, UTM, Web Mercator; from EPSG codes, GeoTIFF GeoKeys and
//!   `.prj` WKT) with their transforms ([`CrsTransform`]); georeferenced DEMs ([`Dem`],
//!   [`dem_info`]); the conformal local frame planning happens in ([`LocalFrame`], a
//!   transverse Mercator centred on the planning space) and the one-time resampling of a DEM
//!   into it ([`Dem::resample`]).
//! - Clearance along a segment: the paper's sampled check ([`HeightGrid::sampled_clearance`],
//!   Section 3.2.2 (5)) and an exact one that visits every cell the segment crosses
//!   ([`HeightGrid::exact_clearance`]).
//! - Threat shapes ([`Cylinder`], [`Cube`], [`PointSource`], the enum [`Threat`]) with the
//!   paper's distance measures ([`ThreatShape::distance_to`]) and the equipartition points of a
//!   segment ([`Equipartition`]).
//! - No-fly zones ([`Zone`]: a polygon with holes or a circle between a floor and a ceiling)
//!   with the exact length of a segment inside one ([`Zone::length_inside`]), and many of them
//!   behind a spatial index ([`Airspace`]).
//!
//! Units: one [`LengthUnit`] per grid for x, y and h; the paper's scenario is in km.
//! Design notes and the documented edge rules: `docs/geometry.md`.
//!
//! ```
//! use nalgebra::Point3;
//! use skyfront_geometry::{
//!     Cube, Equipartition, Error, HeightGrid, HeightLookup, PointSource, ThreatShape,
//! };
//!
//! let terrain = HeightGrid::paper_default();
//! let h_avg = terrain.mean_height();
//! assert!(h_avg > 0.0 && terrain.max_height() < 7.0);
//!
//! // The start of the paper's scenario, 0.5 km above (0, 0), clears terrain + h_min.
//! let ground = terrain.height_at(0.0, 0.0, HeightLookup::Cell)?;
//! assert!(0.5 >= ground + 0.05);
//!
//! // Exact clearance of a high segment, and where its minimum lies.
//! let start = Point3::new(0.0, 0.0, 3.0);
//! let end = Point3::new(100.0, 100.0, 3.0);
//! let clearance = terrain.exact_clearance(&start, &end, HeightLookup::Cell)?;
//! assert!(clearance.clears(0.05));
//!
//! // Threat distances at the five inner points of the segment (Section 3.3.3).
//! let radar = PointSource::new(Point3::new(28.31, 16.25, 6.63))?;
//! let mut distances = [0.0; 5];
//! radar.segment_distances(&start, &end, Equipartition::default(), &mut distances)?;
//! assert!(distances.iter().all(|d| *d > 0.0));
//! let cloud = Cube::new(Point3::new(46.04, 53.06, 6.36))?;
//! assert!(cloud.contains(&Point3::new(47.0, 52.0, 6.0), 4.0)); // side 4: |dx|, |dy|, |dz| <= 2
//! # Ok::<(), Error>(())
//! ```

mod airspace;
mod asc;
mod clearance;
mod crs;
mod dem;
mod error;
mod frame;
mod geotiff;
mod grid;
mod pyramid;
mod resample;
mod source;
mod terrain;
mod threat;

pub use airspace::{Airspace, Footprint, Zone, ZoneError};
pub use clearance::{ClearanceMethod, PathClearance, SegmentClearance};
pub use crs::{Crs, CrsTransform, Hemisphere, check_geographic, check_no_antimeridian};
pub use dem::{Dem, DemInfo, Extent, Resampling, dem_info};
pub use error::{AscHeaderProblem, Axis, Error, Result, short_number};
pub use frame::{LocalFrame, MAX_FRAME_LATITUDE};
pub use geotiff::GeoTiffInfo;
pub use grid::{
    EDGE_ROUNDING, GridSpec, HeightGrid, HeightLookup, HeightStats, LengthUnit, MAX_GRID_CELLS,
    NoDataPolicy, OutsidePolicy,
};
pub use pyramid::MaxPyramid;
pub use source::{
    MAX_DEM_FILE_BYTES, MAX_SIDECAR_BYTES, ReadOptions, file_digest, open_regular_file,
    open_without_waiting, read_regular_file,
};
pub use terrain::{CellSampling, GaussianPeak, MAX_PEAK_COUNT, PeakTerrain, RandomTerrainParams};
pub use threat::{
    Cube, Cylinder, Equipartition, EquipartitionPoints, PointSource, Threat, ThreatKind,
    ThreatShape,
};

/// Re-exported so that callers name the same point types.
pub use nalgebra::{Point2, Point3};

/// The README's examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
