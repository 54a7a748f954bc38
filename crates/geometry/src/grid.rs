//! The terrain height grid (the paper's matrix Q, Section 3.1.1) and its lookups.

use std::sync::OnceLock;

use nalgebra::Point2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::{Axis, Error, Result};

/// The length unit of a grid's coordinates and heights (one unit for x, y and h).
///
/// The paper works in kilometres throughout (`h_min = 0.05 km`); DEM files are usually in
/// metres. Convert with [`HeightGrid::to_unit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum LengthUnit {
    /// Kilometres (the paper's unit).
    #[default]
    Kilometre,
    /// Metres.
    Metre,
    /// International feet (0.3048 m).
    Foot,
}

impl LengthUnit {
    /// How many metres one unit is.
    #[must_use]
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Kilometre => 1000.0,
            LengthUnit::Metre => 1.0,
            LengthUnit::Foot => 0.3048,
        }
    }

    /// The factor that converts a length in `self` into a length in `target`.
    #[must_use]
    pub fn factor_to(self, target: LengthUnit) -> f64 {
        if self == target {
            1.0
        } else {
            self.metres() / target.metres()
        }
    }
}

/// How a height is read from the grid at a point (x, y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum HeightLookup {
    /// The value of the cell that contains the point: the paper's reading, since each entry of
    /// Q is "the highest value of the terrain" in its cell (Section 3.1.1). Cells are half-open
    /// `[x_i, x_{i+1}) x [y_j, y_{j+1})`; the last column and row also hold the east and north
    /// edges of the extent, so a point on an inner cell edge belongs to the cell east / north of
    /// the edge.
    #[default]
    Cell,
    /// Bilinear interpolation between cell centres, reading each value as a point sample at its
    /// cell centre (the natural reading of DEM files). Between the extent edge and the outermost
    /// centres (the outer half cell) the height is extended constantly along the axis that runs
    /// out of centres.
    Bilinear,
}

/// What a height lookup does at a point outside the grid extent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum OutsidePolicy {
    /// Return [`Error::OutsideExtent`] (the default: a trajectory outside the terrain is a bug
    /// or a constraint violation, never silently accepted).
    #[default]
    Error,
    /// Use the height at the nearest point of the extent (clamp the coordinates).
    Clamp,
    /// Use this constant height outside (must be finite).
    Value(f64),
}

impl OutsidePolicy {
    /// Check that a [`OutsidePolicy::Value`] is finite.
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] for a NaN or infinite value.
    pub fn validate(&self) -> Result<()> {
        match *self {
            OutsidePolicy::Value(value) if !value.is_finite() => Err(Error::NonFiniteValue {
                what: "outside-extent",
                value,
            }),
            _ => Ok(()),
        }
    }
}

/// What a grid constructor does with cells that hold no data.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum NoDataPolicy {
    /// Refuse the grid with [`Error::NoData`] naming the first such cell.
    #[default]
    Error,
    /// Fill no-data cells with this height (must be finite).
    Fill(f64),
    /// Fill with the lowest height of the cells that hold data (e.g. sea).
    FillMinimum,
    /// Fill with the highest height of the cells that hold data (conservative for clearance).
    FillMaximum,
}

/// The most cells a grid may have: 10^8 (a 10,000 x 10,000 DEM, 800 MB of heights). Checked
/// by [`GridSpec::validate`] before any height is allocated, generated or decoded
/// (docs/limits.md).
pub const MAX_GRID_CELLS: usize = 100_000_000;

/// The geometry of a grid: size, origin, cell sizes and unit.
///
/// Cell `(column, row)` covers `[x0 + column dx, x0 + (column + 1) dx) x
/// [y0 + row dy, y0 + (row + 1) dy)`, with `(x0, y0)` the lower-left (south-west) corner of the
/// extent. Row 0 is the southern row (y grows with the row index), unlike raster files whose
/// first row is the northern one; the readers flip rows.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    // A missing field takes the paper scenario's value (docs/scenario.md: every field is
    // optional), as `Default` gives it.
    serde(default, deny_unknown_fields)
)]
pub struct GridSpec {
    /// Number of columns (cells along x), the paper's n.
    pub columns: usize,
    /// Number of rows (cells along y), the paper's m.
    pub rows: usize,
    /// The lower-left (south-west) corner of the extent.
    pub origin: Point2<f64>,
    /// Cell size along x (dx), positive.
    pub cell_size_x: f64,
    /// Cell size along y (dy), positive.
    pub cell_size_y: f64,
    /// The unit of coordinates and heights.
    pub unit: LengthUnit,
}

impl Default for GridSpec {
    /// The paper scenario's grid: 100 km x 100 km from (0, 0) in 500 x 500 cells of 0.2 km.
    fn default() -> Self {
        GridSpec {
            columns: 500,
            rows: 500,
            origin: Point2::new(0.0, 0.0),
            cell_size_x: 0.2,
            cell_size_y: 0.2,
            unit: LengthUnit::Kilometre,
        }
    }
}

impl GridSpec {
    /// A grid of `columns x rows` cells covering `[x_min, x_max] x [y_min, y_max]`.
    ///
    /// # Errors
    /// As [`GridSpec::validate`].
    pub fn covering(
        columns: usize,
        rows: usize,
        min_corner: Point2<f64>,
        max_corner: Point2<f64>,
        unit: LengthUnit,
    ) -> Result<Self> {
        let spec = GridSpec {
            columns,
            rows,
            origin: min_corner,
            cell_size_x: (max_corner.x - min_corner.x) / columns as f64,
            cell_size_y: (max_corner.y - min_corner.y) / rows as f64,
            unit,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// Check sizes, cell sizes and extent.
    ///
    /// # Errors
    /// [`Error::EmptyGrid`], [`Error::GridTooLarge`], [`Error::InvalidCellSize`],
    /// [`Error::InvalidExtent`].
    pub fn validate(&self) -> Result<()> {
        let (columns, rows) = (self.columns, self.rows);
        if columns == 0 || rows == 0 {
            return Err(Error::EmptyGrid { columns, rows });
        }
        // Indices go through f64; 2^31 cells per axis is far beyond any DEM.
        let too_large = columns.checked_mul(rows).is_none_or(|n| n > MAX_GRID_CELLS)
            || columns > (1 << 31)
            || rows > (1 << 31);
        if too_large {
            return Err(Error::GridTooLarge { columns, rows });
        }
        for (axis, value) in [(Axis::X, self.cell_size_x), (Axis::Y, self.cell_size_y)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidCellSize { axis, value });
            }
        }
        let max = self.max_corner();
        if !(self.origin.x.is_finite()
            && self.origin.y.is_finite()
            && max.x.is_finite()
            && max.y.is_finite())
        {
            return Err(Error::InvalidExtent {
                x: self.origin.x,
                y: self.origin.y,
                x_max: max.x,
                y_max: max.y,
            });
        }
        Ok(())
    }

    /// Number of cells, `columns x rows`.
    #[must_use]
    pub fn cell_count(&self) -> usize {
        self.columns.saturating_mul(self.rows)
    }

    /// The upper-right (north-east) corner of the extent.
    #[must_use]
    pub fn max_corner(&self) -> Point2<f64> {
        Point2::new(
            self.origin.x + self.columns as f64 * self.cell_size_x,
            self.origin.y + self.rows as f64 * self.cell_size_y,
        )
    }

    /// The centre of cell `(column, row)` (not checked against the size).
    #[must_use]
    pub fn cell_centre(&self, column: usize, row: usize) -> Point2<f64> {
        Point2::new(
            self.origin.x + (column as f64 + 0.5) * self.cell_size_x,
            self.origin.y + (row as f64 + 0.5) * self.cell_size_y,
        )
    }

    /// The same grid expressed in another unit (origin and cell sizes scaled).
    #[must_use]
    pub fn to_unit(&self, unit: LengthUnit) -> GridSpec {
        let factor = self.unit.factor_to(unit);
        GridSpec {
            origin: Point2::new(self.origin.x * factor, self.origin.y * factor),
            cell_size_x: self.cell_size_x * factor,
            cell_size_y: self.cell_size_y * factor,
            unit,
            ..*self
        }
    }
}

/// Summary statistics of a grid's heights.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct HeightStats {
    /// The lowest cell height.
    pub min: f64,
    /// The highest cell height.
    pub max: f64,
    /// The mean cell height, the paper's h_avg (Section 3.3.2).
    pub mean: f64,
}

/// A terrain height grid: the paper's m x n matrix Q of heights over a rectangular extent.
///
/// Built only through validated constructors, so every height is finite, the grid is not empty
/// and the cell sizes are positive. Cells that held no data in the source were filled according
/// to a [`NoDataPolicy`]; [`HeightGrid::is_no_data`] still tells them apart.
#[derive(Debug, Clone)]
pub struct HeightGrid {
    spec: GridSpec,
    /// Row-major, row 0 south, `heights[row * columns + column]`.
    heights: Vec<f64>,
    /// Same layout as `heights`; empty when every cell held data.
    no_data: Vec<bool>,
    no_data_count: usize,
    outside: OutsidePolicy,
    /// Min, max and mean, computed on first use: a DEM read to be resampled never needs them
    /// (a pass over the 13 million cells of an SRTM-1 tile, about 4% of the time to load and
    /// resample it), and a function of `heights` alone, so not compared by `==`. Boxed: a
    /// cell (`OnceLock` holds an `UnsafeCell`) inside the grid itself would make every
    /// `&HeightGrid` a reference to mutable memory for the optimiser, which then reloads the
    /// lookups' constants (origin, spacing, limits) inside every loop over a path (the default
    /// plan's terrain gather 28 % more instructions).
    stats: Box<OnceLock<HeightStats>>,
    // Precomputed for the hot lookups.
    x_max: f64,
    y_max: f64,
    inv_dx: f64,
    inv_dy: f64,
    /// [`cell_index_rounded`]'s `upward_limit` for columns: 0 where one correction is enough,
    /// else the column count.
    column_upward_limit: usize,
    /// The same for rows.
    row_upward_limit: usize,
}

impl HeightGrid {
    /// A grid from its spec and `columns x rows` heights, row-major with the southern row first.
    ///
    /// # Errors
    /// [`GridSpec::validate`]'s errors, [`Error::HeightCountMismatch`],
    /// [`Error::NonFiniteHeight`].
    pub fn new(spec: GridSpec, heights: Vec<f64>) -> Result<Self> {
        spec.validate()?;
        check_count(&spec, heights.len())?;
        if let Some(index) = heights.iter().position(|h| !h.is_finite()) {
            return Err(Error::NonFiniteHeight {
                column: index % spec.columns,
                row: index / spec.columns,
                value: heights[index],
            });
        }
        Ok(Self::assemble(spec, heights, Vec::new(), 0))
    }

    /// A grid whose cells may hold no data (`None`), filled according to `policy`.
    ///
    /// # Errors
    /// As [`HeightGrid::new`], plus [`Error::NoData`] under [`NoDataPolicy::Error`],
    /// [`Error::AllNoData`] when a fill from the data has no data to use, and
    /// [`Error::NonFiniteValue`] for a non-finite fill.
    pub fn from_samples(
        spec: GridSpec,
        samples: Vec<Option<f64>>,
        policy: NoDataPolicy,
    ) -> Result<Self> {
        spec.validate()?;
        check_count(&spec, samples.len())?;
        let columns = spec.columns;
        let mut low = f64::INFINITY;
        let mut high = f64::NEG_INFINITY;
        let mut missing = 0usize;
        for (index, sample) in samples.iter().enumerate() {
            match *sample {
                Some(value) if !value.is_finite() => {
                    return Err(Error::NonFiniteHeight {
                        column: index % columns,
                        row: index / columns,
                        value,
                    });
                }
                Some(value) => {
                    low = low.min(value);
                    high = high.max(value);
                }
                None => {
                    if policy == NoDataPolicy::Error {
                        return Err(Error::NoData {
                            column: index % columns,
                            row: index / columns,
                        });
                    }
                    missing += 1;
                }
            }
        }
        let fill = fill_value(policy, low, high, missing, samples.len())?;
        let mask = if missing > 0 {
            samples.iter().map(Option::is_none).collect()
        } else {
            Vec::new()
        };
        let heights = samples.into_iter().map(|s| s.unwrap_or(fill)).collect();
        Ok(Self::assemble(spec, heights, mask, missing))
    }

    /// [`HeightGrid::from_samples`] with no-data cells marked NaN in place (a reader's
    /// raster, converted once, without a second full copy): NaN is no data, an infinity is
    /// [`Error::NonFiniteHeight`]. The same checks in the same order, the same grid.
    ///
    /// # Errors
    /// As [`HeightGrid::from_samples`].
    pub(crate) fn from_nan_samples(
        spec: GridSpec,
        heights: Vec<f64>,
        policy: NoDataPolicy,
    ) -> Result<Self> {
        let scan = NanScan::of(&heights);
        Self::from_scanned_nan_samples(spec, heights, policy, &scan)
    }

    /// [`HeightGrid::from_nan_samples`] with the samples' [`NanScan`] made by the reader as
    /// it wrote them (one pass over the raster instead of two).
    ///
    /// # Errors
    /// As [`HeightGrid::from_samples`].
    pub(crate) fn from_scanned_nan_samples(
        spec: GridSpec,
        mut heights: Vec<f64>,
        policy: NoDataPolicy,
        scan: &NanScan,
    ) -> Result<Self> {
        spec.validate()?;
        check_count(&spec, heights.len())?;
        let columns = spec.columns;
        // The first refused sample in row-major order: a NaN under the error policy, or an
        // infinity (the order the checks of `from_samples` meet them in).
        let first_nan = scan.first_nan.filter(|_| policy == NoDataPolicy::Error);
        match (first_nan, scan.first_infinite) {
            (Some(nan), infinite) if infinite.is_none_or(|i| nan < i) => {
                return Err(Error::NoData {
                    column: nan % columns,
                    row: nan / columns,
                });
            }
            (_, Some(index)) => {
                return Err(Error::NonFiniteHeight {
                    column: index % columns,
                    row: index / columns,
                    value: heights[index],
                });
            }
            _ => {}
        }
        let (low, high, missing) = (scan.low, scan.high, scan.missing);
        let fill = fill_value(policy, low, high, missing, heights.len())?;
        if missing == 0 {
            return Ok(Self::assemble(spec, heights, Vec::new(), 0));
        }
        let mask = heights.iter().map(|h| h.is_nan()).collect();
        for h in &mut heights {
            if h.is_nan() {
                *h = fill;
            }
        }
        Ok(Self::assemble(spec, heights, mask, missing))
    }

    /// A grid whose cell values are `height(centre)` at every cell centre.
    ///
    /// # Errors
    /// As [`HeightGrid::new`] (a non-finite value from `height` is an error).
    pub fn from_fn(spec: GridSpec, mut height: impl FnMut(Point2<f64>) -> f64) -> Result<Self> {
        spec.validate()?;
        let mut heights = Vec::with_capacity(spec.cell_count());
        for row in 0..spec.rows {
            for column in 0..spec.columns {
                heights.push(height(spec.cell_centre(column, row)));
            }
        }
        Self::new(spec, heights)
    }

    /// A grid from heights the crate computed itself from validated inputs (finite, right count).
    pub(crate) fn from_trusted(spec: GridSpec, heights: Vec<f64>) -> Self {
        debug_assert_eq!(heights.len(), spec.cell_count());
        debug_assert!(heights.iter().all(|h| h.is_finite()));
        Self::assemble(spec, heights, Vec::new(), 0)
    }

    fn assemble(
        spec: GridSpec,
        heights: Vec<f64>,
        no_data: Vec<bool>,
        no_data_count: usize,
    ) -> Self {
        let max = spec.max_corner();
        HeightGrid {
            x_max: max.x,
            y_max: max.y,
            inv_dx: 1.0 / spec.cell_size_x,
            inv_dy: 1.0 / spec.cell_size_y,
            column_upward_limit: upward_limit(spec.origin.x, spec.cell_size_x, spec.columns),
            row_upward_limit: upward_limit(spec.origin.y, spec.cell_size_y, spec.rows),
            spec,
            heights,
            no_data,
            no_data_count,
            outside: OutsidePolicy::Error,
            stats: Box::new(OnceLock::new()),
        }
    }

    /// The grid's geometry.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Number of columns (cells along x).
    #[must_use]
    pub fn columns(&self) -> usize {
        self.spec.columns
    }

    /// Number of rows (cells along y).
    #[must_use]
    pub fn rows(&self) -> usize {
        self.spec.rows
    }

    /// The unit of coordinates and heights.
    #[must_use]
    pub fn unit(&self) -> LengthUnit {
        self.spec.unit
    }

    /// The lower-left (south-west) corner of the extent.
    #[must_use]
    pub fn min_corner(&self) -> Point2<f64> {
        self.spec.origin
    }

    /// The upper-right (north-east) corner of the extent.
    #[must_use]
    pub fn max_corner(&self) -> Point2<f64> {
        Point2::new(self.x_max, self.y_max)
    }

    /// Whether `(x, y)` lies in the closed extent.
    #[must_use]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.spec.origin.x && x <= self.x_max && y >= self.spec.origin.y && y <= self.y_max
    }

    /// [`HeightGrid::contains`] with the edges widened by [`EDGE_ROUNDING`] of the extent's
    /// size on each axis: a point that lies on an edge but came back through a coordinate
    /// round trip (a file's longitude and latitude mapped into the planning frame) a few ulps
    /// outside still counts as on the edge, and takes the edge cell's height. The outside
    /// policy [`OutsidePolicy::Error`] refuses only points beyond this band.
    #[must_use]
    pub fn contains_within_rounding(&self, x: f64, y: f64) -> bool {
        let tolerance =
            |low: f64, high: f64| EDGE_ROUNDING * (high - low).max(low.abs()).max(high.abs());
        let (tx, ty) = (
            tolerance(self.spec.origin.x, self.x_max),
            tolerance(self.spec.origin.y, self.y_max),
        );
        x >= self.spec.origin.x - tx
            && x <= self.x_max + tx
            && y >= self.spec.origin.y - ty
            && y <= self.y_max + ty
    }

    /// All heights, row-major with the southern row first (`heights()[row * columns + column]`).
    #[must_use]
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// The value of cell `(column, row)`, `None` outside the grid.
    #[must_use]
    pub fn cell_height(&self, column: usize, row: usize) -> Option<f64> {
        (column < self.spec.columns && row < self.spec.rows)
            .then(|| self.heights[row * self.spec.columns + column])
    }

    /// The cell `(column, row)` that holds `(x, y)` by the edge rule of [`HeightLookup::Cell`],
    /// `None` outside the extent or for a non-finite coordinate.
    #[must_use]
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        self.contains(x, y)
            .then(|| (self.column_of(x), self.row_of(y)))
    }

    /// Whether cell `(column, row)` held no data in its source (and was filled).
    #[must_use]
    pub fn is_no_data(&self, column: usize, row: usize) -> bool {
        column < self.spec.columns
            && row < self.spec.rows
            && self
                .no_data
                .get(row * self.spec.columns + column)
                .copied()
                .unwrap_or(false)
    }

    /// How many cells held no data in the source.
    #[must_use]
    pub fn no_data_count(&self) -> usize {
        self.no_data_count
    }

    /// The outside-extent policy of the lookups ([`OutsidePolicy::Error`] unless changed).
    #[must_use]
    pub fn outside_policy(&self) -> OutsidePolicy {
        self.outside
    }

    /// Set the outside-extent policy.
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] for a non-finite [`OutsidePolicy::Value`].
    pub fn set_outside_policy(&mut self, policy: OutsidePolicy) -> Result<()> {
        policy.validate()?;
        self.outside = policy;
        Ok(())
    }

    /// The grid with another outside-extent policy.
    ///
    /// # Errors
    /// As [`HeightGrid::set_outside_policy`].
    pub fn with_outside_policy(mut self, policy: OutsidePolicy) -> Result<Self> {
        self.set_outside_policy(policy)?;
        Ok(self)
    }

    /// Min, max and mean of the cell heights (computed once, on first use).
    #[must_use]
    pub fn stats(&self) -> HeightStats {
        *self.stats.get_or_init(|| compute_stats(&self.heights))
    }

    /// The mean cell height: the paper's h_avg, "the average height of the planning space"
    /// (Section 3.3.2). Filled no-data cells count with their fill value.
    #[must_use]
    pub fn mean_height(&self) -> f64 {
        self.stats().mean
    }

    /// The highest cell height.
    #[must_use]
    pub fn max_height(&self) -> f64 {
        self.stats().max
    }

    /// The lowest cell height.
    #[must_use]
    pub fn min_height(&self) -> f64 {
        self.stats().min
    }

    /// The same terrain in another unit: origin, cell sizes and heights scaled.
    #[must_use]
    pub fn to_unit(&self, unit: LengthUnit) -> HeightGrid {
        let factor = self.spec.unit.factor_to(unit);
        let heights = self.heights.iter().map(|h| h * factor).collect();
        let mut grid = Self::assemble(
            self.spec.to_unit(unit),
            heights,
            self.no_data.clone(),
            self.no_data_count,
        );
        grid.outside = match self.outside {
            OutsidePolicy::Value(v) => OutsidePolicy::Value(v * factor),
            other => other,
        };
        grid
    }

    /// The terrain height at `(x, y)` by `lookup`, applying the outside-extent policy.
    ///
    /// # Errors
    /// [`Error::NonFiniteCoordinate`]; [`Error::OutsideExtent`] outside the extent under
    /// [`OutsidePolicy::Error`].
    #[inline]
    pub fn height_at(&self, x: f64, y: f64, lookup: HeightLookup) -> Result<f64> {
        if self.contains(x, y) {
            return Ok(self.height_clamped(x, y, lookup));
        }
        if !(x.is_finite() && y.is_finite()) {
            return Err(Error::NonFiniteCoordinate { x, y });
        }
        match self.outside {
            OutsidePolicy::Error if self.contains_within_rounding(x, y) => {
                Ok(self.height_clamped(x, y, lookup))
            }
            OutsidePolicy::Error => Err(self.outside_error(x, y)),
            OutsidePolicy::Clamp => Ok(self.height_clamped(x, y, lookup)),
            OutsidePolicy::Value(value) => Ok(value),
        }
    }

    /// [`HeightGrid::height_at`] at a point.
    ///
    /// # Errors
    /// As [`HeightGrid::height_at`].
    #[inline]
    pub fn height_at_point(&self, point: &Point2<f64>, lookup: HeightLookup) -> Result<f64> {
        self.height_at(point.x, point.y, lookup)
    }

    /// The fast lookup: the height at `(x, y)` with the coordinates clamped to the extent, no
    /// policy and no `Result`. Equal to [`HeightGrid::height_at`] for every point inside the
    /// extent; for points known to be inside, this is the hot path. A NaN coordinate gives some
    /// height of the grid (unspecified), never a panic.
    #[inline(always)]
    #[must_use]
    pub fn height_clamped(&self, x: f64, y: f64, lookup: HeightLookup) -> f64 {
        match lookup {
            HeightLookup::Cell => self.cell_value_clamped(x, y),
            HeightLookup::Bilinear => self.bilinear_clamped(x, y),
        }
    }

    /// The cell lookup with clamped coordinates (see [`HeightGrid::height_clamped`]).
    #[inline(always)]
    #[must_use]
    pub fn cell_value_clamped(&self, x: f64, y: f64) -> f64 {
        self.heights[self.cell_index_clamped(x, y)]
    }

    /// Where [`HeightGrid::cell_value_clamped`] reads: the index into
    /// [`HeightGrid::heights`] of the cell holding `(x, y)`, the coordinates clamped to the
    /// extent (always a valid index). Lets a caller compute many indices first and read the
    /// heights after, in a loop of loads alone, so that cache misses overlap.
    #[inline(always)]
    #[must_use]
    pub fn cell_index_clamped(&self, x: f64, y: f64) -> usize {
        self.row_of(y) * self.spec.columns + self.column_of(x)
    }

    /// [`HeightGrid::cell_index_clamped`] of many points: `cells[k]` is the index of
    /// `(xs[k], ys[k])`, the same index for every point, NaN, infinite and outside points
    /// included (tested). The three slices are paired up to the shortest.
    ///
    /// Written for the loop vectoriser: the rounded guess and its corrections are computed as
    /// floats with no branch (the index `k` and `k + 1` are exact as floats, so each edge is
    /// `edge`'s number and each test `cell_index_rounded`'s), and the row-major index as
    /// `row * columns + column` in floats too, exact while the grid has fewer than `2^51`
    /// cells (else the point-by-point lookup). Two points at a time with SSE2: about a third
    /// of the point-by-point lookup's instructions (the default plan's terrain gather); four
    /// at a time where the processor has AVX2, chosen at run time (`pulp::Arch`): the same
    /// selects, comparisons and correctly rounded operations, so the same indices.
    pub fn cell_indices_clamped(&self, xs: &[f64], ys: &[f64], cells: &mut [usize]) {
        struct Lookup<'a> {
            grid: &'a HeightGrid,
            xs: &'a [f64],
            ys: &'a [f64],
            cells: &'a mut [usize],
        }
        impl pulp::WithSimd for Lookup<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) {
                self.grid.cell_indices_in(self.xs, self.ys, self.cells);
            }
        }
        pulp::Arch::new().dispatch(Lookup {
            grid: self,
            xs,
            ys,
            cells,
        });
    }

    /// [`HeightGrid::cell_indices_clamped`]'s body, inlined into each of its versions.
    #[inline(always)]
    fn cell_indices_in(&self, xs: &[f64], ys: &[f64], cells: &mut [usize]) {
        let columns = self.spec.columns;
        let small = self
            .spec
            .rows
            .checked_mul(columns)
            .is_some_and(|count| count < 1 << 51);
        let points = cells.iter_mut().zip(xs.iter().zip(ys));
        if !small {
            for (cell, (&x, &y)) in points {
                *cell = self.cell_index_clamped(x, y);
            }
            return;
        }
        let column = AxisLookup::new(
            self.spec.origin.x,
            self.spec.cell_size_x,
            self.inv_dx,
            columns,
            self.column_upward_limit,
        );
        let row = AxisLookup::new(
            self.spec.origin.y,
            self.spec.cell_size_y,
            self.inv_dy,
            self.spec.rows,
            self.row_upward_limit,
        );
        let columns = columns as f64;
        // The upward correction only where an axis needs it, decided once for the loop.
        match (column.upward, row.upward) {
            (false, false) => {
                for (cell, (&x, &y)) in points {
                    let index = row.index::<false>(y) * columns + column.index::<false>(x);
                    *cell = float_to_index(index);
                }
            }
            _ => {
                for (cell, (&x, &y)) in points {
                    let index = row.index::<true>(y) * columns + column.index::<true>(x);
                    *cell = float_to_index(index);
                }
            }
        }
    }

    /// The bilinear lookup with clamped coordinates (see [`HeightGrid::height_clamped`]).
    #[inline]
    #[must_use]
    pub fn bilinear_clamped(&self, x: f64, y: f64) -> f64 {
        let (i0, i1, fx) = node_pair((x - self.spec.origin.x) * self.inv_dx, self.spec.columns);
        let (j0, j1, fy) = node_pair((y - self.spec.origin.y) * self.inv_dy, self.spec.rows);
        let columns = self.spec.columns;
        let h00 = self.heights[j0 * columns + i0];
        let h10 = self.heights[j0 * columns + i1];
        let h01 = self.heights[j1 * columns + i0];
        let h11 = self.heights[j1 * columns + i1];
        let south = h00 + fx * (h10 - h00);
        let north = h01 + fx * (h11 - h01);
        south + fy * (north - south)
    }

    /// Column index by the half-open edge rule, clamped to the grid (NaN gives 0).
    #[inline(always)]
    pub(crate) fn column_of(&self, x: f64) -> usize {
        let (origin, spacing) = (self.spec.origin.x, self.spec.cell_size_x);
        cell_index_rounded(
            x,
            origin,
            spacing,
            self.inv_dx,
            self.spec.columns,
            self.column_upward_limit,
        )
    }

    /// Row index by the half-open edge rule, clamped to the grid.
    #[inline(always)]
    pub(crate) fn row_of(&self, y: f64) -> usize {
        let (origin, spacing) = (self.spec.origin.y, self.spec.cell_size_y);
        cell_index_rounded(
            y,
            origin,
            spacing,
            self.inv_dy,
            self.spec.rows,
            self.row_upward_limit,
        )
    }

    pub(crate) fn outside_error(&self, x: f64, y: f64) -> Error {
        Error::OutsideExtent {
            x,
            y,
            x_min: self.spec.origin.x,
            x_max: self.x_max,
            y_min: self.spec.origin.y,
            y_max: self.y_max,
        }
    }

    pub(crate) fn inv_cell_sizes(&self) -> (f64, f64) {
        (self.inv_dx, self.inv_dy)
    }
}

/// The relative width of the band outside a grid's extent that [`HeightGrid::height_at`] and
/// the exact clearance check still treat as on the edge under [`OutsidePolicy::Error`]:
/// `1e-9` of the extent's size (or of its largest coordinate), 30 µm on a 30 km grid in
/// kilometres. Far below any DEM's accuracy; it exists so that a trajectory written on the
/// planning space's edge and read back from its longitudes and latitudes is not refused for a
/// rounding error of the projection (about `1e-13` km).
pub const EDGE_ROUNDING: f64 = 1e-9;

/// The position of the `k`-th cell edge along an axis, `origin + k spacing` as computed in
/// floating point. Both the cell lookup and the exact clearance traversal use this one formula,
/// so they agree on which side of an edge a point lies. `k` goes to `f64` through `i64` (one
/// instruction on x86-64, where `usize` needs five): the same number, as `k <= 2^31 + 1`
/// (`GridSpec::validate`).
#[inline]
pub(crate) fn edge(origin: f64, spacing: f64, k: usize) -> f64 {
    origin + k as i64 as f64 * spacing
}

/// The cell index of coordinate `v` along an axis, clamped to `0..count`: the `i` with
/// `edge(i) <= v < edge(i + 1)`. The reciprocal gives a first guess that one step corrects, so
/// the rule holds exactly against [`edge`].
#[inline]
pub(crate) fn cell_index(
    v: f64,
    origin: f64,
    spacing: f64,
    inv_spacing: f64,
    count: usize,
) -> usize {
    // A signed `as i64` cast (one cvttsd2si on x86-64, where `as usize` needs extra code for
    // the upper half of u64) then integer clamping. Truncation is floor for u >= 0; for
    // -1 < u < 0 it gives 0, which is floor clamped to the grid; far outside or NaN, the cast
    // saturates (NaN to 0) and the clamp keeps the index in the grid. `count <= 2^31` (checked
    // by `GridSpec::validate`), so `last` fits an i64. No `floor` call: without SSE4.1 it is a
    // libm call.
    let last = count as i64 - 1;
    let guess = (((v - origin) * inv_spacing) as i64).clamp(0, last) as usize;
    if guess > 0 && v < edge(origin, spacing, guess) {
        guess - 1
    } else if guess + 1 < count && v >= edge(origin, spacing, guess + 1) {
        guess + 1
    } else {
        guess
    }
}

/// Whether [`cell_index_rounded`] needs only its first correction on this axis: `|origin| /
/// spacing + count < 2^40` (see there).
pub(crate) fn rounded_guess_applies(origin: f64, spacing: f64, count: usize) -> bool {
    (origin.abs() / spacing + count as f64) < (1u64 << 40) as f64
}

/// [`cell_index_rounded`]'s `upward_limit` for an axis: 0 (no upward correction) where
/// [`rounded_guess_applies`], else `count`.
pub(crate) fn upward_limit(origin: f64, spacing: f64, count: usize) -> usize {
    if rounded_guess_applies(origin, spacing, count) {
        0
    } else {
        count
    }
}

/// [`cell_index`] from a rounded first guess, which needs one correction instead of two on an
/// axis where [`rounded_guess_applies`]; elsewhere the second (upward) correction is made as
/// well: `upward_limit` is 0 or `count` ([`upward_limit`]), so that choice costs no more than
/// [`cell_index`]'s own bound test. The same index as [`cell_index`] for every `v`, NaN and
/// infinities included, on every grid with `|origin| / spacing + count < 2^50` (tested).
///
/// Why one correction is enough: let `i` be the cell with `edge(i) <= v < edge(i + 1)`
/// (unclamped; [`cell_index`] returns it clamped to `0..count`), `R = |origin| / spacing`,
/// `u = fl(fl(v - origin) * inv_spacing)`, unit roundoff `2^-53`. Each `edge(k) = fl(origin +
/// fl(k spacing))` is within `2.02 2^-53 (|origin| + k spacing)` of `origin + k spacing`, and
/// `u` within three roundings of `(v - origin) / spacing`, so `|u - t| <= 5.1 2^-53 (R +
/// count)` for some `t` in `[i, i + 1)` while `v` is within the grid's range (beyond it both
/// functions clamp). With `R + count < 2^40` that error is below `2^-9`, so `u` rounded to
/// the nearest integer is `i` or `i + 1`: the test `v < edge(guess)` alone corrects it.
/// Outside the range the clamped guess is `0` below (no correction applies) or `count - 1`
/// above, where `v >= edge(count) >= edge(count - 1)`; NaN selects 0 like [`cell_index`]'s
/// guess. Without the condition (up to `R + count < 2^50`) the guess is still within one
/// cell, as [`cell_index`]'s, and the two corrections find the same cell; beyond, cells are
/// narrower than a quarter ulp of the origin and either index only approximates the edge
/// rule.
#[inline(always)]
pub(crate) fn cell_index_rounded(
    v: f64,
    origin: f64,
    spacing: f64,
    inv_spacing: f64,
    count: usize,
    upward_limit: usize,
) -> usize {
    // The guess `u` clamped to `[0, count - 1]` by two float selects (NaN selects 0), then
    // rounded to the nearest integer by adding 1.5 2^52 (exact for `|u| < 2^51`, and
    // `count <= 2^31`): cheaper than a saturating cast and an integer clamp.
    const ROUNDING: f64 = 6_755_399_441_055_744.0; // 1.5 2^52
    let u = (v - origin) * inv_spacing;
    let u = if u > 0.0 { u } else { 0.0 };
    let last = (count - 1) as f64;
    let u = if u < last { u } else { last };
    let guess = ((u + ROUNDING).to_bits() - ROUNDING.to_bits()) as usize;
    // The two corrections as arithmetic, not branches: rounding to nearest makes the downward
    // one taken for about half of all coordinates, at random, and a mispredicted branch per
    // lookup cost more than the rest of the lookup (the evaluation's terrain samples were 40 %
    // of the default plan's time with the branches). They exclude each other (`v < edge(g)` and
    // `v >= edge(g + 1) >= edge(g)`), so the sum is the `if / else if` of `cell_index`.
    let down = guess > 0 && v < edge(origin, spacing, guess);
    let up = guess + 1 < upward_limit && v >= edge(origin, spacing, guess + 1);
    guess - usize::from(down) + usize::from(up)
}

/// 1.5 2^52: `u + ROUNDING` rounds `u` to the nearest integer for `|u| < 2^51` (ties to
/// even), and `(u + ROUNDING) - ROUNDING` is that integer as a float, exactly.
const ROUNDING: f64 = 6_755_399_441_055_744.0;

/// An integer-valued float in `[0, 2^51)` as an index, by the bits of `v + ROUNDING`.
#[inline(always)]
fn float_to_index(v: f64) -> usize {
    ((v + ROUNDING).to_bits() - ROUNDING.to_bits()) as usize
}

/// One axis of [`HeightGrid::cell_indices_clamped`]: [`cell_index_rounded`] in floats.
#[derive(Clone, Copy)]
struct AxisLookup {
    origin: f64,
    spacing: f64,
    inv_spacing: f64,
    /// `count - 1`.
    last: f64,
    /// `upward_limit` as a float (exact: at most `2^31`).
    upward_limit: f64,
    /// Whether the upward correction can apply at all (`upward_limit > 0`).
    upward: bool,
}

impl AxisLookup {
    fn new(origin: f64, spacing: f64, inv_spacing: f64, count: usize, upward_limit: usize) -> Self {
        Self {
            origin,
            spacing,
            inv_spacing,
            last: (count - 1) as f64,
            upward_limit: upward_limit as f64,
            upward: upward_limit > 0,
        }
    }

    /// [`cell_index_rounded`]'s index of `v`, as a float: the same guess (the clamp by the
    /// same two selects, the same rounding), the same edges (`k as f64` is the guess itself,
    /// `(k + 1) as f64` the guess plus one, both exact), the same tests, with `&` instead of
    /// `&&` so that nothing branches. `UP`: whether to make the upward correction (an axis
    /// whose `upward_limit` is 0 never makes it).
    #[inline(always)]
    fn index<const UP: bool>(&self, v: f64) -> f64 {
        let u = (v - self.origin) * self.inv_spacing;
        let u = if u > 0.0 { u } else { 0.0 };
        let u = if u < self.last { u } else { self.last };
        let guess = (u + ROUNDING) - ROUNDING;
        let down = (guess > 0.0) & (v < self.origin + guess * self.spacing);
        let mut index = guess - if down { 1.0 } else { 0.0 };
        if UP {
            let next = guess + 1.0;
            let up = (next < self.upward_limit) & (v >= self.origin + next * self.spacing);
            index += if up { 1.0 } else { 0.0 };
        }
        index
    }
}

/// For bilinear: the two node indices along one axis and the fraction between them, with the
/// coordinate `u` in cell units measured from the extent edge (nodes sit at `u = i + 0.5`).
#[inline]
pub(crate) fn node_pair(u: f64, count: usize) -> (usize, usize, f64) {
    let last = (count - 1) as f64;
    let v = (u - 0.5).clamp(0.0, last); // NaN passes through clamp, then casts to 0
    let i0 = (v as usize).min(count - 1); // v >= 0: truncation is floor
    let i1 = (i0 + 1).min(count - 1);
    let fraction = if i1 == i0 { 0.0 } else { v - i0 as f64 };
    (i0, i1, fraction)
}

fn check_count(spec: &GridSpec, found: usize) -> Result<()> {
    let expected = spec.cell_count();
    if found == expected {
        Ok(())
    } else {
        Err(Error::HeightCountMismatch { expected, found })
    }
}

/// Every field but the statistics' cache, which is a function of the heights (computed or not,
/// the same grid).
impl PartialEq for HeightGrid {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
            && self.heights == other.heights
            && self.no_data == other.no_data
            && self.no_data_count == other.no_data_count
            && self.outside == other.outside
            && self.x_max == other.x_max
            && self.y_max == other.y_max
            && self.inv_dx == other.inv_dx
            && self.inv_dy == other.inv_dy
            && self.column_upward_limit == other.column_upward_limit
            && self.row_upward_limit == other.row_upward_limit
    }
}

/// What [`HeightGrid::from_scanned_nan_samples`] needs to know of a raster whose no-data
/// samples are NaN: the first NaN and the first infinity (row-major indices), the number of
/// NaNs, and the lowest and highest finite sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NanScan {
    pub(crate) first_nan: Option<usize>,
    pub(crate) first_infinite: Option<usize>,
    pub(crate) missing: usize,
    pub(crate) low: f64,
    pub(crate) high: f64,
}

impl Default for NanScan {
    fn default() -> Self {
        Self {
            first_nan: None,
            first_infinite: None,
            missing: 0,
            low: f64::INFINITY,
            high: f64::NEG_INFINITY,
        }
    }
}

impl NanScan {
    /// The scan of `heights`.
    pub(crate) fn of(heights: &[f64]) -> Self {
        let mut scan = Self::default();
        for (index, &value) in heights.iter().enumerate() {
            scan.add(index, value);
        }
        scan
    }

    /// Takes the sample `value` at row-major `index` (in any order: a reader may place a
    /// raster's rows north to south, or tile by tile; the firsts are the lowest indices).
    #[inline]
    pub(crate) fn add(&mut self, index: usize, value: f64) {
        let lowest = |first: Option<usize>| Some(first.map_or(index, |f| f.min(index)));
        if value.is_finite() {
            self.low = self.low.min(value);
            self.high = self.high.max(value);
        } else if value.is_nan() {
            self.missing += 1;
            self.first_nan = lowest(self.first_nan);
        } else {
            self.first_infinite = lowest(self.first_infinite);
        }
    }
}

/// The height a no-data cell gets under `policy`, given the lowest and highest known heights
/// and `missing` no-data cells of `total`: the fill value, or an error for a non-finite fill or
/// a grid with no data to take a minimum or maximum from. Under [`NoDataPolicy::Error`] the
/// value is unused (the caller refuses any no-data cell first).
fn fill_value(
    policy: NoDataPolicy,
    low: f64,
    high: f64,
    missing: usize,
    total: usize,
) -> Result<f64> {
    Ok(match policy {
        NoDataPolicy::Error => 0.0,
        NoDataPolicy::Fill(value) if !value.is_finite() => {
            return Err(Error::NonFiniteValue {
                what: "no-data fill",
                value,
            });
        }
        NoDataPolicy::Fill(value) => value,
        NoDataPolicy::FillMinimum | NoDataPolicy::FillMaximum if missing == total => {
            return Err(Error::AllNoData);
        }
        NoDataPolicy::FillMinimum => low,
        NoDataPolicy::FillMaximum => high,
    })
}

fn compute_stats(heights: &[f64]) -> HeightStats {
    let mut min = f64::INFINITY;
    let mut max = f64::NEG_INFINITY;
    let mut sum = MeanSum::new(heights.len());
    for &h in heights {
        min = min.min(h);
        max = max.max(h);
        sum.add(h);
    }
    HeightStats {
        min,
        max,
        mean: sum.mean(min, max),
    }
}

/// The mean of up to `capacity` finite values, without overflow: Kahan-Babuska (Neumaier)
/// summation (a million cells of similar heights lose no digits) of the values scaled by
/// `2^-k`, `2^k` the power of two above `capacity`, so that no partial sum can overflow (two
/// cells of 1e308 sum to 2e308, whose mean is 1e308, not infinity or NaN). Scaling by a power
/// of two is exact and commutes with every rounding of the sum and the division, so the mean is
/// the one of the plain sum bit for bit wherever that sum does not overflow and no scaled value
/// is subnormal (heights below about 1e-299 in magnitude, zero excepted; tested).
pub(crate) struct MeanSum {
    sum: f64,
    compensation: f64,
    count: usize,
    /// `2^-k`.
    scale: f64,
}

impl MeanSum {
    /// An empty sum for at most `capacity` values.
    pub(crate) fn new(capacity: usize) -> Self {
        // `capacity <= 2^62` on any grid (checked sizes); the exponent stays far from 1023.
        let k = capacity.max(1).next_power_of_two().trailing_zeros() as i32 + 1;
        MeanSum {
            sum: 0.0,
            compensation: 0.0,
            count: 0,
            scale: 2f64.powi(-k),
        }
    }

    /// Add one value.
    #[inline]
    pub(crate) fn add(&mut self, value: f64) {
        let h = value * self.scale;
        let t = self.sum + h;
        if self.sum.abs() >= h.abs() {
            self.compensation += (self.sum - t) + h;
        } else {
            self.compensation += (h - t) + self.sum;
        }
        self.sum = t;
        self.count += 1;
    }

    /// The mean of the values added, kept within `[min, max]` (their least and greatest, which
    /// rounding alone could overstep); NaN when none was added.
    pub(crate) fn mean(&self, min: f64, max: f64) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        (((self.sum + self.compensation) / self.count as f64) / self.scale).clamp(min, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain Neumaier mean, as the statistics were computed before the scaled sum.
    fn plain_mean(values: &[f64]) -> f64 {
        let (mut sum, mut compensation) = (0.0_f64, 0.0_f64);
        for &h in values {
            let t = sum + h;
            if sum.abs() >= h.abs() {
                compensation += (sum - t) + h;
            } else {
                compensation += (h - t) + sum;
            }
            sum = t;
        }
        (sum + compensation) / values.len() as f64
    }

    /// Heights whose sum overflows have their true mean (hand-computed), never NaN or a
    /// cancelled `0.5`: the QA cases of `skyfront dem info`.
    #[test]
    fn the_mean_of_huge_heights_does_not_overflow() {
        let spec = GridSpec {
            columns: 3,
            rows: 2,
            ..GridSpec::default()
        };
        let mean = |heights: Vec<f64>| HeightGrid::new(spec, heights).unwrap().stats().mean;
        let both = mean(vec![1e308, 1e308, 3.0, 4.0, 5.0, 6.0]);
        assert!((both - (1e308 / 3.0)).abs() <= 1e292, "{both}");
        assert_eq!(mean(vec![1e308, -1e308, 3.0, 4.0, 5.0, 6.0]), 3.0);
        assert_eq!(mean(vec![f64::MAX; 6]), f64::MAX);
        assert_eq!(mean(vec![-f64::MAX; 6]), -f64::MAX);
    }

    proptest::proptest! {
        /// Where the plain sum does not overflow, the scaled one gives its mean bit for bit
        /// (the default plan's mean height and every planning grid's are unchanged).
        #[test]
        fn the_scaled_mean_is_the_plain_one_bit_for_bit(
            values in proptest::collection::vec(
                proptest::prop_oneof![
                    -1e4f64..1e4,
                    -1e300f64..1e300,
                    proptest::strategy::Just(0.0),
                    -1e-290f64..1e-290,
                ],
                1..200,
            ),
        ) {
            let mut sum = MeanSum::new(values.len());
            for &v in &values {
                sum.add(v);
            }
            let (min, max) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            let plain = plain_mean(&values).clamp(min, max);
            proptest::prop_assert_eq!(sum.mean(min, max).to_bits(), plain.to_bits());
        }
    }

    /// The statistics are computed on first use, once, to the hand-computed values, and a
    /// grid whose statistics were asked for equals (and clones to) one whose were not.
    #[test]
    fn statistics_come_on_first_use_and_do_not_change_equality() {
        let spec = GridSpec {
            columns: 2,
            rows: 2,
            ..GridSpec::default()
        };
        let grid = HeightGrid::new(spec, vec![1.0, 4.0, -2.0, 5.0]).unwrap();
        let fresh = grid.clone();
        assert!(grid.stats.get().is_none());
        assert_eq!(
            grid.stats(),
            HeightStats {
                min: -2.0,
                max: 5.0,
                mean: 2.0
            }
        );
        assert!(grid.stats.get().is_some() && fresh.stats.get().is_none());
        assert_eq!(grid, fresh);
        assert_eq!(grid.clone().stats.get(), grid.stats.get());
        let other = HeightGrid::new(spec, vec![1.0, 4.0, -2.0, 6.0]).unwrap();
        assert_ne!(grid, other);
    }

    /// The NaN-marked path (a reader's one scan) gives what the `Option` path gives, error
    /// and grid alike, for every policy and every order of no-data, infinite and finite
    /// samples.
    #[test]
    #[allow(clippy::panic)]
    fn nan_samples_read_as_the_option_samples() {
        let spec = GridSpec {
            columns: 3,
            rows: 2,
            origin: Point2::new(0.0, 0.0),
            cell_size_x: 1.0,
            cell_size_y: 1.0,
            unit: LengthUnit::Metre,
        };
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        let cases: [[f64; 6]; 7] = [
            [1.0, 2.0, -0.5, 4.0, 3.0, 2.5],
            [1.0, nan, 2.0, 7.0, nan, 0.0],
            [nan, 1.0, inf, 2.0, 3.0, 4.0],
            [1.0, -inf, nan, 2.0, 3.0, 4.0],
            [nan; 6],
            [5.0, 6.0, 7.0, nan, nan, 1.0],
            [2.0, 2.0, 2.0, 2.0, 2.0, -inf],
        ];
        let policies = [
            NoDataPolicy::Error,
            NoDataPolicy::Fill(9.0),
            NoDataPolicy::FillMinimum,
            NoDataPolicy::FillMaximum,
            NoDataPolicy::Fill(f64::NAN),
        ];
        for case in cases {
            for policy in policies {
                let samples = case.iter().map(|v| (!v.is_nan()).then_some(*v)).collect();
                let expected = HeightGrid::from_samples(spec, samples, policy);
                let got = HeightGrid::from_nan_samples(spec, case.to_vec(), policy);
                match (expected, got) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{case:?} {policy:?}"),
                    (Err(a), Err(b)) => {
                        assert_eq!(a.to_string(), b.to_string(), "{case:?} {policy:?}");
                    }
                    (a, b) => panic!("{case:?} {policy:?}: {a:?} against {b:?}"),
                }
            }
        }
    }

    #[test]
    fn cell_index_clamps_and_maps_nan_to_zero() {
        assert_eq!(cell_index(-3.0, 0.0, 1.0, 1.0, 4), 0);
        assert_eq!(cell_index(9.0, 0.0, 1.0, 1.0, 4), 3);
        assert_eq!(cell_index(4.0, 0.0, 1.0, 1.0, 4), 3);
        assert_eq!(cell_index(f64::NAN, 0.0, 1.0, 1.0, 4), 0);
        assert_eq!(cell_index(2.0, 0.0, 1.0, 1.0, 4), 2);
        // Beyond the range of i64 the cast saturates and the clamp keeps the index in the grid.
        assert_eq!(cell_index(1e300, 0.0, 1.0, 1.0, 4), 3);
        assert_eq!(cell_index(-1e300, 0.0, 1.0, 1.0, 4), 0);
        assert_eq!(cell_index(f64::INFINITY, 0.0, 1.0, 1.0, 4), 3);
        assert_eq!(cell_index(f64::NEG_INFINITY, 0.0, 1.0, 1.0, 4), 0);
        // Just below the origin: truncation toward zero gives 0, the clamped floor.
        assert_eq!(cell_index(-0.5, 0.0, 1.0, 1.0, 4), 0);
    }

    #[test]
    fn cell_index_corrects_a_reciprocal_off_by_one() {
        // A deliberately wrong reciprocal: the correction against edge() still finds the cell.
        let inv = 1.0 / 0.3 * (1.0 + 1e-12);
        let edge_3 = edge(0.0, 0.3, 3);
        assert_eq!(cell_index(edge_3, 0.0, 0.3, inv, 10), 3);
        let below = f64::from_bits(edge_3.to_bits() - 1);
        assert_eq!(cell_index(below, 0.0, 0.3, inv, 10), 2);
    }

    /// A 4 x 3 grid of 0.5 x 0.25 cells: columns start at -1, -0.5, 0, 0.5; rows at 2, 2.25,
    /// 2.5 (the hand-computed lookup cases below).
    fn four_by_three_spec() -> GridSpec {
        GridSpec {
            columns: 4,
            rows: 3,
            origin: Point2::new(-1.0, 2.0),
            cell_size_x: 0.5,
            cell_size_y: 0.25,
            unit: LengthUnit::Metre,
        }
    }

    /// The index of the clamped cell lookup: the cell `cell_of` finds inside the extent (the
    /// edge rule, eastern and northern edges included), the nearest edge cell outside, and
    /// always the cell whose value `cell_value_clamped` gives.
    #[test]
    fn cell_index_clamped_is_the_looked_up_cell() {
        let spec = four_by_three_spec();
        let grid = HeightGrid::from_fn(spec, |p| 10.0 * p.x + p.y).unwrap();
        // (x, y, column, row), by hand: columns start at -1, -0.5, 0, 0.5; rows at 2, 2.25, 2.5.
        let cases = [
            (-1.0, 2.0, 0, 0),
            (-0.5, 2.0, 1, 0),
            (-0.51, 2.26, 0, 1),
            (0.99, 2.74, 3, 2),
            (1.0, 2.75, 3, 2),
            (-7.0, 2.3, 0, 1),
            (0.2, 9.0, 2, 2),
            (5.0, -5.0, 3, 0),
        ];
        for (x, y, column, row) in cases {
            let index = grid.cell_index_clamped(x, y);
            assert_eq!(index, row * 4 + column, "({x}, {y})");
            assert_eq!(
                grid.heights()[index].to_bits(),
                grid.cell_value_clamped(x, y).to_bits()
            );
            if grid.contains(x, y) {
                assert_eq!(grid.cell_of(x, y), Some((column, row)), "({x}, {y})");
            }
        }
    }

    #[test]
    fn node_pair_fractions() {
        // Nodes at u = 0.5, 1.5, 2.5.
        assert_eq!(node_pair(0.0, 3), (0, 1, 0.0));
        assert_eq!(node_pair(1.0, 3), (0, 1, 0.5));
        assert_eq!(node_pair(2.5, 3), (2, 2, 0.0));
        assert_eq!(node_pair(7.0, 1), (0, 0, 0.0));
        assert_eq!(node_pair(f64::NAN, 3).0, 0);
    }

    proptest::proptest! {
        /// The rounded guess gives [`cell_index`]'s index everywhere it applies: on edges, an
        /// ulp either side, inside cells, outside, at infinities and NaN, with awkward spacings
        /// and far origins.
        #[test]
        fn cell_index_rounded_equals_cell_index(
            origin in proptest::prop_oneof![
                proptest::strategy::Just(0.0),
                proptest::strategy::Just(-0.0),
                -1e4..1e4f64,
                -1e9..1e9f64
            ],
            spacing in proptest::prop_oneof![
                proptest::strategy::Just(0.2),
                proptest::strategy::Just(0.1),
                proptest::strategy::Just(1.0 / 3.0),
                1e-3..1e3f64
            ],
            count in 1usize..600,
            k in 0usize..700,
            ulps in -3i64..=3,
            fraction in 0.0..1.0f64,
            special in 0usize..8,
        ) {
            let inv = 1.0 / spacing;
            let limit = upward_limit(origin, spacing, count);
            let on_edge = edge(origin, spacing, k);
            let nudged = f64::from_bits((on_edge.to_bits() as i64 + ulps) as u64);
            let inside = origin + (k as f64 + fraction) * spacing;
            let specials = [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                -0.0,
                0.0,
                1e300,
                -1e300,
                edge(origin, spacing, count),
            ];
            for v in [on_edge, nudged, inside, specials[special]] {
                proptest::prop_assert_eq!(
                    cell_index_rounded(v, origin, spacing, inv, count, limit),
                    cell_index(v, origin, spacing, inv, count),
                    "v = {}", v
                );
            }
        }
    }

    proptest::proptest! {
        /// The batch lookup gives `cell_index_clamped`'s index for every point: on edges, an
        /// ulp either side, inside cells, outside, at infinities and NaN, on grids where one
        /// correction is enough and on far-origin grids that need the upward one too.
        #[test]
        fn cell_indices_clamped_equals_cell_index_clamped(
            far in proptest::bool::ANY,
            origin_x in -1e4..1e4f64,
            origin_y in -1e4..1e4f64,
            spacing_x in proptest::prop_oneof![
                proptest::strategy::Just(0.2),
                proptest::strategy::Just(1.0 / 3.0),
                1e-3..1e3f64
            ],
            spacing_y in 1e-3..1e3f64,
            columns in 1usize..40,
            rows in 1usize..40,
            picks in proptest::collection::vec((0usize..45, 0usize..45, -3i64..=3, 0.0..1.0f64, 0usize..12), 1..40),
        ) {
            // A far origin (about 4e12 with cells of 1e-4, narrower than its ulp) makes `upward_limit` the count.
            let (origin_x, spacing_x) = if far { (4e12 + 1e8 * origin_x, 1e-4) } else { (origin_x, spacing_x) };
            let spec = GridSpec {
                columns,
                rows,
                origin: Point2::new(origin_x, origin_y),
                cell_size_x: spacing_x,
                cell_size_y: spacing_y,
                unit: LengthUnit::Metre,
            };
            let grid = HeightGrid::from_fn(spec, |p| p.x - p.y).unwrap();
            proptest::prop_assert_eq!(grid.column_upward_limit > 0, far);
            let coordinate = |origin: f64, spacing: f64, k: usize, ulps: i64, fraction: f64, special: usize| {
                let on_edge = edge(origin, spacing, k);
                match special {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => f64::NEG_INFINITY,
                    3 => -1e300,
                    4 => origin + (k as f64 + fraction) * spacing,
                    5 | 6 => on_edge,
                    _ => f64::from_bits((on_edge.to_bits() as i64 + ulps) as u64),
                }
            };
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for &(i, j, ulps, fraction, special) in &picks {
                xs.push(coordinate(origin_x, spacing_x, i, ulps, fraction, special));
                ys.push(coordinate(origin_y, spacing_y, j, -ulps, 1.0 - fraction, (special + 5) % 12));
            }
            let mut cells = vec![usize::MAX; xs.len()];
            grid.cell_indices_clamped(&xs, &ys, &mut cells);
            for ((&x, &y), &cell) in xs.iter().zip(&ys).zip(&cells) {
                proptest::prop_assert_eq!(cell, grid.cell_index_clamped(x, y), "({}, {})", x, y);
            }
        }
    }

    #[test]
    fn cell_indices_clamped_by_hand() {
        // The grid of `cell_index_clamped_is_the_looked_up_cell`: columns start at -1, -0.5, 0,
        // 0.5; rows at 2, 2.25, 2.5.
        let spec = four_by_three_spec();
        let grid = HeightGrid::from_fn(spec, |p| p.x + p.y).unwrap();
        let xs = [-1.0, -0.5, -0.51, 0.99, 1.0, -7.0, 0.2, 5.0, f64::NAN];
        let ys = [2.0, 2.0, 2.26, 2.74, 2.75, 2.3, 9.0, -5.0, 2.6];
        let expected = [0, 1, 4, 11, 11, 4, 10, 3, 8];
        let mut cells = [0; 9];
        // A longer output than input: only the pairs are written.
        let mut longer = [usize::MAX; 10];
        grid.cell_indices_clamped(&xs, &ys, &mut cells);
        grid.cell_indices_clamped(&xs, &ys, &mut longer);
        assert_eq!(cells, expected);
        assert_eq!(longer[..9], expected);
        assert_eq!(longer[9], usize::MAX);
    }

    #[test]
    fn rounded_guess_applies_to_ordinary_grids_only() {
        assert!(rounded_guess_applies(0.0, 0.2, 500));
        assert!(rounded_guess_applies(-5e5, 30.0, 10_000));
        assert!(!rounded_guess_applies(1e12, 1e-3, 10));
    }
}
