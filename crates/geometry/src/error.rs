//! The crate's error type.

use std::path::PathBuf;

/// A horizontal axis of a grid, named in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis (east, grid columns).
    X,
    /// The y axis (north, grid rows).
    Y,
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Axis::X => f.write_str("x"),
            Axis::Y => f.write_str("y"),
        }
    }
}

/// Everything that can go wrong in `skyfront-geometry`.
///
/// Messages are lowercase; every variant carries the values that caused it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A grid needs at least one column and one row.
    #[error("empty grid: {columns} columns x {rows} rows (both must be at least 1)")]
    EmptyGrid {
        /// Requested number of columns.
        columns: usize,
        /// Requested number of rows.
        rows: usize,
    },
    /// The number of cells exceeds [`MAX_GRID_CELLS`](crate::MAX_GRID_CELLS) (or an axis
    /// exceeds 2^31 cells): refused before any height is allocated or decoded.
    #[error(
        "grid too large: {columns} columns x {rows} rows (at most {} cells, docs/limits.md)",
        crate::MAX_GRID_CELLS
    )]
    GridTooLarge {
        /// Requested number of columns.
        columns: usize,
        /// Requested number of rows.
        rows: usize,
    },
    /// A cell size is zero, negative or not finite.
    #[error("invalid cell size along {axis}: {} (must be finite and positive)", short_number(*value))]
    InvalidCellSize {
        /// The axis of the offending size.
        axis: Axis,
        /// The offending size.
        value: f64,
    },
    /// The grid origin is not finite, or the far corner of the extent overflows.
    #[error(
        "invalid grid extent: origin ({}, {}) with far corner ({}, {})",
        short_number(*x), short_number(*y), short_number(*x_max), short_number(*y_max)
    )]
    InvalidExtent {
        /// Origin x.
        x: f64,
        /// Origin y.
        y: f64,
        /// Far corner x.
        x_max: f64,
        /// Far corner y.
        y_max: f64,
    },
    /// The number of heights given does not match the grid size.
    #[error("height count mismatch: expected {expected} values, found {found}")]
    HeightCountMismatch {
        /// columns x rows.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
    /// A height is NaN or infinite.
    #[error(
        "non-finite height {value} at column {column}, row {row} of the grid (counted from 0 at \
         the west and the south; a file's first row is its northern one)"
    )]
    NonFiniteHeight {
        /// Column of the cell (0 = west).
        column: usize,
        /// Row of the cell (0 = south).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// A cell holds no data and the no-data policy is [`NoDataPolicy::Error`](crate::NoDataPolicy::Error).
    #[error(
        "no data at column {column}, row {row} of the grid (counted from 0 at the west and the \
         south; no-data policy is error)"
    )]
    NoData {
        /// Column of the cell (0 = west).
        column: usize,
        /// Row of the cell (0 = south).
        row: usize,
    },
    /// A DEM file holds no-data cells and the no-data policy is
    /// [`NoDataPolicy::Error`](crate::NoDataPolicy::Error): how many, where the data lies, and
    /// the two ways out.
    #[error(
        "{count} of {total} cells of {} hold no data (no_data = \"error\"); the data lies in \
         {data}: set [terrain] no_data = \"fill_maximum\" (no-data cells count as the highest \
         terrain) or give a [space] inside the data",
        path.display()
    )]
    NoDataCells {
        /// The file.
        path: std::path::PathBuf,
        /// Cells holding no data.
        count: usize,
        /// All cells.
        total: usize,
        /// The bounding box of the cells holding data, in the DEM's coordinates (and CRS name),
        /// and in WGS84 when the CRS is known, as text.
        data: String,
    },
    /// Every cell holds no data, so no fill value can be derived from the data.
    #[error("every cell of the grid holds no data")]
    AllNoData,
    /// A fill or outside value is not finite.
    #[error("invalid {what} value {value} (must be finite)")]
    NonFiniteValue {
        /// What the value is for (e.g. "no-data fill", "outside-extent").
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A query coordinate is NaN or infinite.
    #[error("non-finite coordinate ({x}, {y})")]
    NonFiniteCoordinate {
        /// Query x.
        x: f64,
        /// Query y.
        y: f64,
    },
    /// A segment end point is NaN or infinite.
    #[error("non-finite point ({x}, {y}, {z})")]
    NonFinitePoint {
        /// Point x.
        x: f64,
        /// Point y.
        y: f64,
        /// Point altitude.
        z: f64,
    },
    /// A query point lies outside the grid extent and the policy is
    /// [`OutsidePolicy::Error`](crate::OutsidePolicy::Error).
    #[error(
        "point ({}, {}) lies outside the grid extent [{}, {}] x [{}, {}]",
        short_number(*x), short_number(*y), short_number(*x_min), short_number(*x_max), short_number(*y_min), short_number(*y_max)
    )]
    OutsideExtent {
        /// Query x.
        x: f64,
        /// Query y.
        y: f64,
        /// Extent west edge.
        x_min: f64,
        /// Extent east edge.
        x_max: f64,
        /// Extent south edge.
        y_min: f64,
        /// Extent north edge.
        y_max: f64,
    },
    /// A number of equal parts is zero.
    #[error("invalid number of parts {parts} (must be at least {minimum})")]
    InvalidParts {
        /// The offending number.
        parts: usize,
        /// The least accepted number.
        minimum: usize,
    },
    /// An output buffer has the wrong length.
    #[error("buffer length mismatch: expected {expected}, found {found}")]
    BufferLength {
        /// Required length.
        expected: usize,
        /// Given length.
        found: usize,
    },
    /// A path has fewer than two nodes.
    #[error("a path needs at least 2 nodes, found {found}")]
    TooFewNodes {
        /// Number of nodes given.
        found: usize,
    },
    /// A parameter is out of its domain.
    #[error("invalid parameter {name} = {}: {expected}", short_number(*value))]
    InvalidParameter {
        /// Name of the parameter (the struct field).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What is required of it.
        expected: &'static str,
    },
    /// A threat shape coordinate is not finite.
    #[error("non-finite threat coordinate in {shape}")]
    NonFiniteThreat {
        /// The shape kind.
        shape: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("i/o error on {}: {source}", path.as_ref().map_or_else(|| "a stream".to_owned(), |p| p.display().to_string()))]
    Io {
        /// The file, if known.
        path: Option<PathBuf>,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with an ESRI ASCII header key: it is not an ESRI ASCII grid
    /// (its text is not repeated in the message: it may be anything).
    #[error(
        "not an esri ascii grid: it must start with header lines such as \"ncols 100\" and \"nrows 80\""
    )]
    NotEsriAscii,
    /// An ESRI ASCII grid header is malformed.
    #[error("malformed esri ascii header at line {line}: {problem}")]
    AscHeader {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: AscHeaderProblem,
    },
    /// An ESRI ASCII grid ends before all `ncols x nrows` values were read.
    #[error("esri ascii grid too short: expected {expected} values, found {found}")]
    AscShortFile {
        /// ncols x nrows.
        expected: usize,
        /// Values found.
        found: usize,
    },
    /// An ESRI ASCII grid holds more values than `ncols x nrows`.
    #[error("esri ascii grid has more than the expected {expected} values")]
    AscTooManyValues {
        /// ncols x nrows.
        expected: usize,
    },
    /// An ESRI ASCII grid value is not a number.
    #[error("invalid esri ascii value {text:?} at line {line} (value {index} of the data)")]
    AscInvalidValue {
        /// 1-based line number.
        line: usize,
        /// 0-based index of the value in file order (north row first).
        index: usize,
        /// The offending text (truncated to 32 characters).
        text: String,
    },
    /// A TIFF file could not be decoded.
    #[error("tiff decoding failed: {source}")]
    Tiff {
        /// The underlying error.
        #[source]
        source: tiff::TiffError,
    },
    /// A TIFF file is valid but not a DEM this crate reads.
    #[error("unsupported geotiff: {reason}")]
    GeoTiffUnsupported {
        /// Why it is not supported.
        reason: String,
    },
    /// A GeoTIFF has no usable georeference (ModelPixelScale and ModelTiepoint tags).
    #[error("geotiff has no georeference: {reason}")]
    GeoTiffGeoreference {
        /// What is missing or wrong.
        reason: String,
    },
    /// A coordinate reference system this crate does not read or transform.
    #[error("unsupported crs {crs}: {reason}")]
    UnsupportedCrs {
        /// The CRS as named in the input (an EPSG code, a WKT name, GeoKeys).
        crs: String,
        /// Why, or what is supported.
        reason: String,
    },
    /// A longitude/latitude pair out of range.
    #[error(
        "longitude/latitude ({}, {}) out of range (latitude in [-90, 90], \
         longitude in [-360, 360])",
        short_number(*longitude), short_number(*latitude)
    )]
    GeographicOutOfRange {
        /// Longitude in degrees.
        longitude: f64,
        /// Latitude in degrees.
        latitude: f64,
    },
    /// A local frame centred too close to a pole: its transverse Mercator needs a central
    /// meridian, so its centre's latitude must lie within [`crate::MAX_FRAME_LATITUDE`] degrees.
    #[error(
        "latitude {} of the planning space's centre (longitude {}) is too close to a pole: \
         the local frame needs a centre within [-{limit}, {limit}] degrees of latitude",
        short_number(*latitude), short_number(*longitude)
    )]
    NearPole {
        /// Longitude of the centre in degrees.
        longitude: f64,
        /// Latitude of the centre in degrees.
        latitude: f64,
        /// The largest absolute latitude of a centre, [`crate::MAX_FRAME_LATITUDE`].
        limit: f64,
    },
    /// A geographic extent that crosses the antimeridian (longitude 180 degrees), which is
    /// not planned across (see [`crate::check_no_antimeridian`]).
    #[error(
        "{what} runs from longitude {} to {}, across the antimeridian (longitude 180): \
         planning across it is not supported; keep longitudes within [-180, 180] on one side \
         (split the dem, or plan on each side)",
        short_number(*west), short_number(*east)
    )]
    AcrossAntimeridian {
        /// What crosses it ("the dem's extent", "the planning space").
        what: String,
        /// The western longitude, degrees.
        west: f64,
        /// The eastern longitude, degrees.
        east: f64,
    },
    /// A map projection failed for a point.
    #[error("cannot project ({}, {}): {reason}", short_number(*x), short_number(*y))]
    Projection {
        /// Input x (longitude in degrees or easting).
        x: f64,
        /// Input y.
        y: f64,
        /// Why.
        reason: String,
    },
    /// A DEM's own CRS and the one given for it differ.
    #[error("crs mismatch: {file} says {found}, but {given} was given")]
    CrsMismatch {
        /// The file (or its sidecar).
        file: PathBuf,
        /// The CRS the file states.
        found: String,
        /// The CRS given by the caller.
        given: String,
    },
    /// A DEM without a CRS is used where one is needed.
    #[error(
        "{what}: the dem has no coordinate reference system (give its crs, e.g. \"EPSG:4326\")"
    )]
    MissingCrs {
        /// What needed it.
        what: String,
    },
    /// A file that is not a regular file (a device, a FIFO, a directory) or is larger than
    /// its limit (docs/limits.md): refused before it is read.
    #[error("{}: {reason}", path.display())]
    InputFile {
        /// The file.
        path: PathBuf,
        /// Why it is refused.
        reason: String,
    },
    /// A DEM file of an unknown type.
    #[error("unknown dem format {}: expected .asc, .tif or .tiff", path.display())]
    UnknownDemFormat {
        /// The file.
        path: PathBuf,
    },
    /// An error in a given file (a DEM or its `.prj` sidecar).
    #[error("{}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: Box<Error>,
    },
}

/// What is wrong with an ESRI ASCII header, see [`Error::AscHeader`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AscHeaderProblem {
    /// A required key is missing.
    #[error("missing key {key}")]
    MissingKey {
        /// The key (lowercase).
        key: &'static str,
    },
    /// A key appears twice (or both the corner and the centre form are given).
    #[error("duplicate key {key}")]
    DuplicateKey {
        /// The key as written.
        key: String,
    },
    /// A header line has a key this reader does not know.
    #[error("unknown key {key:?}")]
    UnknownKey {
        /// The key as written (truncated to 32 characters).
        key: String,
    },
    /// A header line has no value or more than one.
    #[error("key {key} needs exactly one value")]
    MissingValue {
        /// The key as written.
        key: String,
    },
    /// A header value is not a valid number for its key.
    #[error("invalid value {value:?} for key {key}")]
    InvalidValue {
        /// The key as written.
        key: String,
        /// The value as written (truncated to 32 characters).
        value: String,
    },
}

/// A number in short form for messages and reports: `1e308` rather than its 309 digits,
/// `1e-300` rather than 300 zeros, plain decimals for magnitudes in `[1e-4, 1e9)` and zero.
///
/// ```
/// use skyfront_geometry::short_number;
/// assert_eq!(short_number(1e308), "1e308");
/// assert_eq!(short_number(-2.5e-7), "-2.5e-7");
/// assert_eq!(short_number(1234.5), "1234.5");
/// ```
#[must_use]
pub fn short_number(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && magnitude != 0.0 && !(1e-4..1e9).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Truncate user text kept in an error so that a corrupt file cannot make huge messages.
pub(crate) fn truncated(text: &str) -> String {
    text.chars().take(32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Issue 15, defect 11: numbers in short form, never 300 digits.
    #[test]
    fn huge_numbers_are_shown_short_number() {
        let error = Error::InvalidCellSize {
            axis: Axis::X,
            value: -1e300,
        };
        assert_eq!(
            error.to_string(),
            "invalid cell size along x: -1e300 (must be finite and positive)"
        );
        let error = Error::OutsideExtent {
            x: 1e200,
            y: 0.5,
            x_min: 0.0,
            x_max: 10.0,
            y_min: 0.0,
            y_max: 10.0,
        };
        assert_eq!(
            error.to_string(),
            "point (1e200, 0.5) lies outside the grid extent [0, 10] x [0, 10]"
        );
    }
}
