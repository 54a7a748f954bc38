//! Georeferenced DEMs: a height grid with its coordinate reference system, the figures a user
//! checks before planning ([`DemInfo`]), and the one-time resampling into a [`LocalFrame`].

use std::path::{Path, PathBuf};

use nalgebra::Point2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::crs::{Crs, CrsTransform};
use crate::error::{Error, Result};
use crate::frame::LocalFrame;
use crate::grid::{GridSpec, HeightGrid, HeightLookup, LengthUnit, MeanSum, NoDataPolicy};
use crate::source::ReadOptions;

/// An axis-aligned rectangle `[x_min, x_max] x [y_min, y_max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Extent {
    /// West edge.
    pub x_min: f64,
    /// East edge.
    pub x_max: f64,
    /// South edge.
    pub y_min: f64,
    /// North edge.
    pub y_max: f64,
}

impl Extent {
    /// The centre.
    #[must_use]
    pub fn centre(&self) -> Point2<f64> {
        Point2::new(
            0.5 * (self.x_min + self.x_max),
            0.5 * (self.y_min + self.y_max),
        )
    }

    /// Whether the closed rectangle contains the point.
    #[must_use]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x_min && x <= self.x_max && y >= self.y_min && y <= self.y_max
    }

    /// The extent of a grid.
    #[must_use]
    pub fn of_grid(grid: &HeightGrid) -> Extent {
        let (min, max) = (grid.min_corner(), grid.max_corner());
        Extent {
            x_min: min.x,
            x_max: max.x,
            y_min: min.y,
            y_max: max.y,
        }
    }

    /// `count + 1` points along each of the four edges, west, east, south, north (each from
    /// its lower end), so that a transform of a whole edge can be followed.
    pub(crate) fn edges(&self, count: usize) -> [Vec<Point2<f64>>; 4] {
        let along = |a: f64, b: f64| {
            (0..=count)
                .map(move |k| a + (b - a) * k as f64 / count as f64)
                .collect::<Vec<_>>()
        };
        let ys = along(self.y_min, self.y_max);
        let xs = along(self.x_min, self.x_max);
        [
            ys.iter().map(|&y| Point2::new(self.x_min, y)).collect(),
            ys.iter().map(|&y| Point2::new(self.x_max, y)).collect(),
            xs.iter().map(|&x| Point2::new(x, self.y_min)).collect(),
            xs.iter().map(|&x| Point2::new(x, self.y_max)).collect(),
        ]
    }
}

/// How a DEM is resampled into the local frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Resampling {
    /// Each new cell holds the highest source cell its footprint touches: conservative for the
    /// cell lookup (the paper's reading, each cell its highest terrain). The default.
    #[default]
    Maximum,
    /// Each new cell holds the source's bilinear height at its centre (for the bilinear
    /// lookup of DEM point samples).
    Bilinear,
}

impl Resampling {
    /// The resampling that keeps the meaning of a height lookup.
    #[must_use]
    pub fn for_lookup(lookup: HeightLookup) -> Resampling {
        match lookup {
            HeightLookup::Cell => Resampling::Maximum,
            HeightLookup::Bilinear => Resampling::Bilinear,
        }
    }
}

/// A height grid with the coordinate reference system of its x and y.
///
/// With a CRS, x and y are in the CRS's units (degrees or metres) and the grid's
/// [`LengthUnit`] is that of the heights only.
#[derive(Debug, Clone)]
pub struct Dem {
    grid: HeightGrid,
    crs: Option<Crs>,
}

/// What `skyfront dem info` prints: the figures to check before planning.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct DemInfo {
    /// The file's CRS (`None`: a bare planar grid).
    pub crs: Option<Crs>,
    /// The CRS's name, e.g. `"WGS 84 / UTM zone 33N"`.
    pub crs_name: Option<String>,
    /// Columns (along x).
    pub columns: usize,
    /// Rows (along y).
    pub rows: usize,
    /// The extent in the file's coordinates.
    pub extent: Extent,
    /// The extent in WGS84 longitude/latitude (degrees): the bounds of the file's edges.
    pub wgs84_extent: Option<Extent>,
    /// The cell size in the file's coordinates (x, y).
    pub cell_size: [f64; 2],
    /// The cell size in metres (x, y) at the grid's centre.
    pub cell_size_metres: [f64; 2],
    /// The unit of the heights.
    pub height_unit: LengthUnit,
    /// The lowest height of the cells holding data.
    pub min_height: f64,
    /// The mean height of the cells holding data.
    pub mean_height: f64,
    /// The highest height of the cells holding data.
    pub max_height: f64,
    /// The number of cells holding no data.
    pub no_data_count: usize,
    /// The bounding box of the cells holding data, in the file's coordinates.
    pub data_extent: Extent,
    /// The same in WGS84 longitude/latitude (degrees).
    pub data_wgs84_extent: Option<Extent>,
}

/// Points per edge when an extent is followed through a transform.
const EDGE_POINTS: usize = 64;

impl Dem {
    /// A DEM from a grid and its CRS.
    #[must_use]
    pub fn new(grid: HeightGrid, crs: Option<Crs>) -> Self {
        Self { grid, crs }
    }

    /// Reads a DEM file by its extension: ESRI ASCII (`.asc`, with the CRS of a `.prj`
    /// sidecar beside it if there is one) or GeoTIFF (`.tif`, `.tiff`, with the CRS of its
    /// GeoKeys). `crs` names the CRS when the file does not; when both do they must agree.
    ///
    /// # Errors
    /// [`Error::UnknownDemFormat`]; the readers' errors; [`Error::InFile`] around a sidecar's
    /// [`Error::UnsupportedCrs`]; [`Error::CrsMismatch`].
    pub fn load(path: impl AsRef<Path>, options: &ReadOptions, crs: Option<Crs>) -> Result<Self> {
        let path = path.as_ref();
        match Self::load_file(path, options, crs) {
            Err(error) if options.no_data == NoDataPolicy::Error && is_no_data(&error) => {
                Err(Self::no_data_error(path, options, crs).unwrap_or(error))
            }
            loaded => loaded,
        }
    }

    /// The content digest of a DEM file as [`Dem::load`] reads it: the FNV-1a 64 hash of its
    /// bytes followed by those of its `.prj` sidecar if it has one (an `.asc`), written
    /// `"fnv1a64:"` and 16 lowercase hexadecimal digits. A scenario whose terrain was resampled
    /// from the file records it, so that a changed file is refused rather than silently
    /// planned over (two different files share a digest with a chance of about 2^-64).
    ///
    /// # Errors
    /// As [`crate::read_regular_file`] for the file and the sidecar.
    pub fn digest(path: impl AsRef<Path>) -> Result<String> {
        let path = path.as_ref();
        let mut hash = crate::source::Fnv1a64::default();
        hash.file(path, crate::source::MAX_DEM_FILE_BYTES)?;
        let is_asc = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("asc"));
        if is_asc && let Some(prj) = sidecar(path) {
            hash.file(&prj, crate::source::MAX_SIDECAR_BYTES)?;
        }
        Ok(format!("fnv1a64:{:016x}", hash.finish()))
    }

    /// The `.prj` sidecar that [`Dem::load`] and [`Dem::digest`] read with the DEM file `path`:
    /// for an `.asc`, the file of the same stem with the extension `.prj` or `.PRJ` if one
    /// exists; `None` otherwise (a GeoTIFF states its CRS in its GeoKeys).
    pub fn sidecar(path: impl AsRef<Path>) -> Option<PathBuf> {
        let path = path.as_ref();
        let is_asc = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("asc"));
        if is_asc { sidecar(path) } else { None }
    }

    /// [`Error::NoDataCells`] for a file refused for its no-data cells: read again with them
    /// filled, to count them and find the data's bounding box (`None` if that fails).
    fn no_data_error(path: &Path, options: &ReadOptions, crs: Option<Crs>) -> Option<Error> {
        let filled = ReadOptions {
            no_data: NoDataPolicy::FillMinimum,
            ..*options
        };
        let dem = Self::load_file(path, &filled, crs).ok()?;
        let grid = dem.grid();
        let data = match dem.data_extent() {
            None => "no cell".to_owned(),
            Some(e) => {
                let name = dem
                    .crs
                    .map_or_else(|| "the file's coordinates".to_owned(), |c| c.to_string());
                let mut text = format!(
                    "x [{}, {}], y [{}, {}] in {name}",
                    e.x_min, e.x_max, e.y_min, e.y_max
                );
                if let Ok(g) = dem.extent_in_wgs84(&e) {
                    text.push_str(&format!(
                        " (longitude [{:.6}, {:.6}], latitude [{:.6}, {:.6}] in WGS84)",
                        g.x_min, g.x_max, g.y_min, g.y_max
                    ));
                }
                text
            }
        };
        Some(Error::NoDataCells {
            path: path.to_owned(),
            count: grid.no_data_count(),
            total: grid.spec().cell_count(),
            data,
        })
    }

    /// The bounding box of the cells holding data, in the DEM's coordinates (`None`: no cell
    /// holds data).
    #[must_use]
    pub fn data_extent(&self) -> Option<Extent> {
        let grid = &self.grid;
        let spec = grid.spec();
        if grid.no_data_count() == 0 {
            return Some(self.extent());
        }
        let (mut c0, mut c1, mut r0, mut r1) = (usize::MAX, 0, usize::MAX, 0);
        for row in 0..spec.rows {
            for column in 0..spec.columns {
                if !grid.is_no_data(column, row) {
                    c0 = c0.min(column);
                    c1 = c1.max(column);
                    r0 = r0.min(row);
                    r1 = r1.max(row);
                }
            }
        }
        (c0 != usize::MAX).then(|| Extent {
            x_min: spec.origin.x + c0 as f64 * spec.cell_size_x,
            x_max: spec.origin.x + (c1 + 1) as f64 * spec.cell_size_x,
            y_min: spec.origin.y + r0 as f64 * spec.cell_size_y,
            y_max: spec.origin.y + (r1 + 1) as f64 * spec.cell_size_y,
        })
    }

    /// The WGS84 bounds of an extent in the DEM's coordinates (its edges followed).
    ///
    /// # Errors
    /// [`Error::MissingCrs`]; the transform's errors.
    pub fn extent_in_wgs84(&self, extent: &Extent) -> Result<Extent> {
        let crs = self.crs.ok_or_else(|| Error::MissingCrs {
            what: "wgs84 extent".to_owned(),
        })?;
        let transform = CrsTransform::new(crs)?;
        let mut bounds = Extent {
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            y_min: f64::INFINITY,
            y_max: f64::NEG_INFINITY,
        };
        for edge in extent.edges(EDGE_POINTS) {
            for p in edge {
                let q = transform.to_wgs84(p.x, p.y)?;
                bounds.x_min = bounds.x_min.min(q.x);
                bounds.x_max = bounds.x_max.max(q.x);
                bounds.y_min = bounds.y_min.min(q.y);
                bounds.y_max = bounds.y_max.max(q.y);
            }
        }
        Ok(bounds)
    }

    /// [`Dem::load`] without the no-data error's details.
    fn load_file(path: &Path, options: &ReadOptions, crs: Option<Crs>) -> Result<Self> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (grid, file_crs, stated_by) = match extension.as_deref() {
            Some("asc") => {
                let grid = HeightGrid::load_asc(path, options)?;
                let prj = sidecar(path);
                let file_crs = match &prj {
                    Some(prj) => {
                        let bytes = crate::source::read_regular_file(
                            prj,
                            crate::source::MAX_SIDECAR_BYTES,
                        )?;
                        let text = String::from_utf8_lossy(&bytes);
                        Some(Crs::from_wkt(&text).map_err(|e| Error::InFile {
                            path: prj.clone(),
                            source: Box::new(e),
                        })?)
                    }
                    None => None,
                };
                (grid, file_crs, prj.unwrap_or_else(|| path.to_owned()))
            }
            Some("tif" | "tiff") => {
                let file =
                    crate::source::open_regular_file(path, crate::source::MAX_DEM_FILE_BYTES)?;
                let (grid, info) =
                    HeightGrid::read_geotiff_with_info(std::io::BufReader::new(file), options)
                        .map_err(|e| crate::source::in_geotiff(path, e))?;
                (grid, info.crs, path.to_owned())
            }
            _ => {
                return Err(Error::UnknownDemFormat {
                    path: path.to_owned(),
                });
            }
        };
        let crs = match (file_crs, crs) {
            (Some(found), Some(given)) if found != given => {
                return Err(Error::CrsMismatch {
                    file: stated_by,
                    found: found.to_string(),
                    given: given.to_string(),
                });
            }
            (found, given) => found.or(given),
        };
        Ok(Self { grid, crs })
    }

    /// The grid, x and y in the CRS's units.
    #[must_use]
    pub fn grid(&self) -> &HeightGrid {
        &self.grid
    }

    /// The grid, consuming the DEM.
    #[must_use]
    pub fn into_grid(self) -> HeightGrid {
        self.grid
    }

    /// The CRS, if known.
    #[must_use]
    pub fn crs(&self) -> Option<Crs> {
        self.crs
    }

    /// The grid's extent in its own coordinates.
    #[must_use]
    pub fn extent(&self) -> Extent {
        Extent::of_grid(&self.grid)
    }

    /// The WGS84 bounds of the grid's extent (its edges followed through the transform).
    ///
    /// # Errors
    /// [`Error::MissingCrs`]; the transform's errors.
    pub fn wgs84_extent(&self) -> Result<Extent> {
        self.extent_in_wgs84(&self.extent())
    }

    /// The summary of [`DemInfo`]; statistics over the cells holding data.
    ///
    /// # Errors
    /// [`Error::AllNoData`] when no cell holds data; the transform's errors.
    pub fn info(&self) -> Result<DemInfo> {
        let grid = &self.grid;
        let spec = grid.spec();
        let (mut min, mut max, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0usize);
        let mut sum = MeanSum::new(spec.columns * spec.rows);
        for row in 0..spec.rows {
            for column in 0..spec.columns {
                if grid.is_no_data(column, row) {
                    continue;
                }
                let h = grid.heights()[row * spec.columns + column];
                min = min.min(h);
                max = max.max(h);
                // The grid's own summation, safe from overflow.
                sum.add(h);
                count += 1;
            }
        }
        if count == 0 {
            return Err(Error::AllNoData);
        }
        let cell_size_metres = self.cell_sizes_metres()?;
        let data = self.data_extent();
        Ok(DemInfo {
            crs: self.crs,
            crs_name: self.crs.map(|c| c.name()),
            columns: spec.columns,
            rows: spec.rows,
            extent: self.extent(),
            wgs84_extent: match self.crs {
                Some(_) => Some(self.wgs84_extent()?),
                None => None,
            },
            cell_size: [spec.cell_size_x, spec.cell_size_y],
            cell_size_metres,
            height_unit: grid.unit(),
            min_height: min,
            mean_height: sum.mean(min, max),
            max_height: max,
            no_data_count: grid.no_data_count(),
            data_extent: data.unwrap_or_else(|| self.extent()),
            data_wgs84_extent: match (self.crs, data) {
                (Some(_), Some(e)) => Some(self.extent_in_wgs84(&e)?),
                _ => None,
            },
        })
    }

    /// The source cell size in metres at the centre (the smaller of x and y): the natural
    /// cell size of a resampled grid.
    ///
    /// # Errors
    /// As [`Dem::info`].
    pub fn cell_size_metres(&self) -> Result<f64> {
        // Only the cell size: not the statistics of every cell, which [`Dem::info`] computes
        // (a pass over a whole SRTM-1 tile, 3% of the time to load and resample it). A grid
        // of no data at all is refused as `info` refuses it.
        if self.grid.no_data_count() == self.grid.columns() * self.grid.rows() {
            return Err(Error::AllNoData);
        }
        let [x, y] = self.cell_sizes_metres()?;
        Ok(x.min(y))
    }

    /// The cell size in metres (x, y) at the grid's centre ([`DemInfo::cell_size_metres`]).
    fn cell_sizes_metres(&self) -> Result<[f64; 2]> {
        let (grid, spec) = (&self.grid, self.grid.spec());
        Ok(match self.crs {
            None => {
                let m = grid.unit().metres();
                [spec.cell_size_x * m, spec.cell_size_y * m]
            }
            Some(crs) => {
                let centre = self.extent().centre();
                let transform = CrsTransform::new(crs)?;
                let c = transform.to_wgs84(centre.x, centre.y)?;
                let frame = LocalFrame::new(c.x, c.y, LengthUnit::Metre)?;
                let local = |x: f64, y: f64| -> Result<Point2<f64>> {
                    let g = transform.to_wgs84(x, y)?;
                    frame.from_wgs84(g.x, g.y)
                };
                let (hx, hy) = (0.5 * spec.cell_size_x, 0.5 * spec.cell_size_y);
                let dx = (local(centre.x + hx, centre.y)? - local(centre.x - hx, centre.y)?).norm();
                let dy = (local(centre.x, centre.y + hy)? - local(centre.x, centre.y - hy)?).norm();
                [dx, dy]
            }
        })
    }

    /// Resamples the DEM once onto a regular grid of `frame` covering `region` (frame
    /// coordinates, in the frame's unit), with cells of about `cell_size` (frame unit; the
    /// exact size divides the region evenly). Heights are converted to the frame's unit.
    ///
    /// The corners (maximum) or centres (bilinear) of the new cells go through
    /// frame -> WGS84 -> the DEM's CRS once each; lookups on the result are then as fast as
    /// on any grid.
    ///
    /// # Errors
    /// [`Error::MissingCrs`]; [`Error::OutsideExtent`] (in the DEM's coordinates) when the
    /// region reaches outside the DEM; [`Error::InvalidCellSize`]; the transforms' errors;
    /// [`Error::GridTooLarge`].
    pub fn resample(
        &self,
        frame: &LocalFrame,
        region: &Extent,
        cell_size: f64,
        method: Resampling,
    ) -> Result<HeightGrid> {
        let crs = self.crs.ok_or_else(|| Error::MissingCrs {
            what: "resampling into the local frame".to_owned(),
        })?;
        if !(cell_size.is_finite() && cell_size > 0.0) {
            return Err(Error::InvalidCellSize {
                axis: crate::error::Axis::X,
                value: cell_size,
            });
        }
        let (width, height) = (region.x_max - region.x_min, region.y_max - region.y_min);
        if !(width.is_finite() && height.is_finite() && width > 0.0 && height > 0.0) {
            return Err(Error::InvalidExtent {
                x: region.x_min,
                y: region.y_min,
                x_max: region.x_max,
                y_max: region.y_max,
            });
        }
        let cells = |length: f64| -> Result<usize> {
            let n = (length / cell_size).ceil().max(1.0);
            if n > 1e8 {
                return Err(Error::GridTooLarge {
                    columns: usize::MAX,
                    rows: usize::MAX,
                });
            }
            Ok(n as usize)
        };
        let (columns, rows) = (cells(width)?, cells(height)?);
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(region.x_min, region.y_min),
            cell_size_x: covering_size(region.x_min, region.x_max, columns),
            cell_size_y: covering_size(region.y_min, region.y_max, rows),
            unit: frame.unit(),
        };
        spec.validate()?;
        let transform = CrsTransform::new(crs)?;
        let to_source = |x: f64, y: f64| -> Result<Point2<f64>> {
            let g = frame.to_wgs84(x, y)?;
            transform.from_wgs84(g.x, g.y)
        };
        let factor = self.grid.unit().factor_to(frame.unit());
        let heights = match method {
            Resampling::Bilinear => {
                let mut heights = Vec::with_capacity(spec.cell_count());
                for row in 0..rows {
                    for column in 0..columns {
                        let c = spec.cell_centre(column, row);
                        let s = to_source(c.x, c.y)?;
                        heights
                            .push(self.grid.height_at(s.x, s.y, HeightLookup::Bilinear)? * factor);
                    }
                }
                heights
            }
            Resampling::Maximum => {
                // The corner lattice, projected by blocks (crate::resample: the error bound,
                // and why the maximum stays conservative).
                let corner = |k: usize, n: usize, low: f64, high: f64| {
                    if k == n {
                        high
                    } else {
                        low + (high - low) * k as f64 / n as f64
                    }
                };
                let xs: Vec<f64> = (0..=columns)
                    .map(|i| corner(i, columns, region.x_min, region.x_max))
                    .collect();
                let ys: Vec<f64> = (0..=rows)
                    .map(|j| corner(j, rows, region.y_min, region.y_max))
                    .collect();
                crate::resample::Resampler {
                    source: &self.grid,
                    xs: &xs,
                    ys: &ys,
                    project: to_source,
                    factor,
                    block_cells: crate::resample::BLOCK_CELLS,
                }
                .maximum_heights()?
            }
        };
        HeightGrid::new(spec, heights)
    }
}

/// The cell size of `count` cells from `low` that cover `[low, high]`: `(high - low) / count`,
/// raised by ulps where `low + count size` (the grid's far edge, [`GridSpec::max_corner`])
/// would round below `high` (it does for about one width in three). Without this a region
/// resampled exactly to the planning space could miss its far edge by an ulp, and the problem
/// refuse the space ("the terrain extent does not cover the planning space"). At most a few
/// ulps: `(high - low) / count` is within one rounding of the true quotient.
fn covering_size(low: f64, high: f64, count: usize) -> f64 {
    let mut size = (high - low) / count as f64;
    let n = count as f64;
    for _ in 0..64 {
        if low + n * size >= high {
            break;
        }
        size = size.next_up();
    }
    size
}

/// Whether a reader's error is the no-data refusal (possibly inside [`Error::InFile`]).
fn is_no_data(error: &Error) -> bool {
    match error {
        Error::NoData { .. } => true,
        Error::InFile { source, .. } => is_no_data(source),
        _ => false,
    }
}

/// The `.prj` beside an `.asc` (same stem, `.prj` or `.PRJ`), if it exists.
fn sidecar(path: &Path) -> Option<PathBuf> {
    ["prj", "PRJ"]
        .iter()
        .map(|extension| path.with_extension(extension))
        .find(|candidate| candidate.is_file())
}

/// Reads a DEM file and summarises it (see [`Dem::load`], [`Dem::info`]); no-data cells are
/// counted, not refused.
///
/// # Errors
/// As [`Dem::load`] and [`Dem::info`].
pub fn dem_info(path: impl AsRef<Path>, unit: LengthUnit, crs: Option<Crs>) -> Result<DemInfo> {
    let options = ReadOptions::new(unit, NoDataPolicy::FillMinimum);
    Dem::load(path, &options, crs)?.info()
}
