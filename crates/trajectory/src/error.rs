//! The error type of skyfront-trajectory.

use std::path::PathBuf;

/// A number in short form for messages: `1e308` rather than its 309 digits; plain decimals
/// for ordinary magnitudes.
pub(crate) fn short(value: f64) -> String {
    skyfront_geometry::short_number(value)
}

/// [`short`] of `value` rounded to 6 significant digits, for computed numbers (a terrain
/// height, a depth) where the full precision would only be noise in a message.
pub(crate) fn rounded(value: f64) -> String {
    let value = format!("{value:.5e}").parse::<f64>().unwrap_or(value);
    short(value)
}

/// Everything that can go wrong in skyfront-trajectory.
///
/// Scenario errors name the offending field with its path in the scenario file (for example
/// `threats.radars[1].radius`), so that a user can find it; messages are lowercase.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// An objective key that is none of `E_f1`, `sigma_f1`, `E_f2`, `sigma_f2`, `E_f3`,
    /// `sigma_f3`.
    #[error(
        "unknown objective {name:?}: expected one of E_f1, sigma_f1, E_f2, sigma_f2, E_f3, sigma_f3"
    )]
    UnknownObjective {
        /// The text given.
        name: String,
    },
    /// A decision rule (a choice of `[plan]` or of the command line) cannot be used.
    #[error("invalid choice {label:?}: {reason}")]
    InvalidChoice {
        /// The rule's label.
        label: String,
        /// Why.
        reason: String,
    },
    /// A numeric field of a scenario or a parameter struct is out of its domain.
    #[error("invalid {field} = {}: {reason}", short(*value))]
    InvalidField {
        /// The field's path in the scenario, e.g. `uav.min_segment_length`.
        field: String,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: String,
    },
    /// A choice of the scenario cannot be used (an option that contradicts another, an
    /// objective listed twice).
    #[error("invalid {field}: {reason}")]
    InvalidOption {
        /// The field's path.
        field: String,
        /// Why.
        reason: String,
    },
    /// A count (number of nodes, sample points) is too small.
    #[error("invalid {field} = {value}: must be at least {minimum}")]
    InvalidCount {
        /// The field's path.
        field: String,
        /// The rejected value.
        value: usize,
        /// The least accepted value.
        minimum: usize,
    },
    /// A size of the scenario (a count, or a product of counts) exceeds its documented limit
    /// (docs/limits.md); checked before anything of that size is allocated.
    #[error("{field} = {value} exceeds the limit of {limit}{reason}")]
    TooLarge {
        /// The field's path (or the product, e.g. `nodes x sampling.terrain_checks_per_segment`).
        field: String,
        /// The rejected value (saturated at `u64::MAX`).
        value: u64,
        /// The largest accepted value.
        limit: u64,
        /// Extra words after the limit (empty, or starting with `: `).
        reason: String,
    },
    /// A distribution of the scenario is rejected by skyfront-uncertain (for example a
    /// negative sigma or `a >= b`).
    #[error("invalid distribution {field}: {source}")]
    InvalidDistribution {
        /// The field's path.
        field: String,
        /// Why skyfront-uncertain rejected it.
        #[source]
        source: skyfront_uncertain::Error,
    },
    /// A distribution is valid but cannot be used where it stands (for example the lognormal
    /// LOGN(12.31, 2.17) of Section 6 for the extra fuel, whose expected value is infinite).
    #[error("unsupported distribution {field}: {reason}")]
    UnsupportedDistribution {
        /// The field's path.
        field: String,
        /// Why.
        reason: String,
    },
    /// The start or target point lies outside the planning space.
    #[error(
        "{field} = ({}, {}, {}) lies outside the planning space",
        short(*x),
        short(*y),
        short(*h)
    )]
    PointOutsideSpace {
        /// `start` or `target`.
        field: &'static str,
        /// x of the point.
        x: f64,
        /// y of the point.
        y: f64,
        /// Altitude of the point.
        h: f64,
    },
    /// The start or target point lies below the terrain plus the minimum flight altitude.
    #[error(
        "{field} altitude {} is below the terrain {} plus h_min {}",
        short(*altitude),
        short(*terrain),
        short(*min_altitude)
    )]
    EndpointBelowTerrain {
        /// `start` or `target`.
        field: &'static str,
        /// The point's altitude.
        altitude: f64,
        /// The terrain height below it.
        terrain: f64,
        /// The minimum flight altitude `h_min`.
        min_altitude: f64,
    },
    /// A point of a trajectory given for evaluation is so far below the terrain that its
    /// altitudes sum below 0: the concealment objective (its coefficient is that sum,
    /// Theorem 1) does not exist. The deepest point is named.
    #[error(
        "point {index} of the trajectory (x = {}, y = {}) is at altitude {}, {} below the terrain there (height {}); the concealment objective needs altitudes that sum to at least 0",
        rounded(*x), rounded(*y), rounded(*h), rounded(*depth), rounded(*terrain)
    )]
    PointBelowTerrain {
        /// Its index in the path (0 = the start).
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Its altitude.
        h: f64,
        /// The terrain height at (x, y).
        terrain: f64,
        /// How far below the terrain it is (`terrain - h`).
        depth: f64,
    },
    /// `L_max` is below the straight-line distance from start to target: no trajectory is
    /// feasible.
    #[error(
        "uav.max_length = {} is below the straight-line distance {} from start to target",
        short(*max_length),
        short(*straight_line)
    )]
    MaxLengthTooShort {
        /// `L_max`.
        max_length: f64,
        /// The distance from start to target.
        straight_line: f64,
    },
    /// The terrain grid does not cover the planning space.
    #[error(
        "the terrain extent [{}, {}] x [{}, {}] does not cover the planning space",
        short(*x_min), short(*x_max), short(*y_min), short(*y_max)
    )]
    TerrainDoesNotCoverSpace {
        /// West edge of the terrain.
        x_min: f64,
        /// East edge of the terrain.
        x_max: f64,
        /// South edge of the terrain.
        y_min: f64,
        /// North edge of the terrain.
        y_max: f64,
    },
    /// A scenario file could not be parsed (syntax, a wrong type or an unknown key: the message
    /// names it).
    #[error("cannot parse the {format} scenario: {message}")]
    Parse {
        /// `toml` or `json`.
        format: &'static str,
        /// The parser's message, naming the field.
        message: String,
    },
    /// A scenario could not be written as TOML or JSON.
    #[error("cannot serialise the scenario as {format}: {message}")]
    Serialise {
        /// `toml` or `json`.
        format: &'static str,
        /// The serialiser's message.
        message: String,
    },
    /// A scenario file has an extension other than `.toml` or `.json`, or a terrain file one
    /// other than `.asc`, `.tif` or `.tiff`.
    #[error(
        "unknown file format for {path}: expected .toml or .json for a scenario, .asc, .tif or .tiff for a terrain"
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A decision vector or path has the wrong length.
    #[error("{what} has length {actual}, expected {expected}")]
    DimensionMismatch {
        /// What had the wrong length.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length given.
        actual: usize,
    },
    /// A path's first or last point is not the scenario's start or target.
    #[error(
        "the path's {which} point ({}, {}, {}) is not the scenario's {which} ({}, {}, {})",
        short(*x), short(*y), short(*h), short(*expected_x), short(*expected_y), short(*expected_h)
    )]
    EndpointMismatch {
        /// `start` or `target`.
        which: &'static str,
        /// x of the path's point.
        x: f64,
        /// y of the path's point.
        y: f64,
        /// Altitude of the path's point.
        h: f64,
        /// x of the scenario's point.
        expected_x: f64,
        /// y of the scenario's point.
        expected_y: f64,
        /// Altitude of the scenario's point.
        expected_h: f64,
    },
    /// A path point is NaN or infinite.
    #[error("path point {index} = ({}, {}, {}) is not finite", short(*x), short(*y), short(*h))]
    NonFinitePoint {
        /// Index of the point (0 = start).
        index: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// Altitude.
        h: f64,
    },
    /// A decision-making routine got an empty front.
    #[error("the front is empty")]
    EmptyFront,
    /// The members of a front do not all have the same number of objectives.
    #[error("front member {member} has {actual} objectives, expected {expected}")]
    RaggedFront {
        /// Index of the member.
        member: usize,
        /// The number of objectives of the first member.
        expected: usize,
        /// This member's number.
        actual: usize,
    },
    /// A front holds a NaN or infinite objective value.
    #[error("front member {member} has the non-finite objective {objective} = {value}")]
    NonFiniteFront {
        /// Index of the member.
        member: usize,
        /// Index of the objective.
        objective: usize,
        /// The value.
        value: f64,
    },
    /// The weights of a weighted choice are invalid.
    #[error("invalid weights: {reason}")]
    InvalidWeights {
        /// Why.
        reason: String,
    },
    /// An objective index is beyond the number of objectives.
    #[error("objective index {index} is out of range for {num_objectives} objectives")]
    ObjectiveOutOfRange {
        /// The index given.
        index: usize,
        /// The number of objectives.
        num_objectives: usize,
    },
    /// A bound of a constrained choice is NaN.
    #[error("the bound on objective {objective} is {value}")]
    InvalidBound {
        /// The objective.
        objective: usize,
        /// The bound.
        value: f64,
    },
    /// A criterion's sum over the trajectory is past what `f64` holds (a path point far
    /// outside the planning space, e.g. an altitude of 1e300): the trajectory cannot be
    /// evaluated.
    #[error(
        "the trajectory's {criterion} cannot be evaluated: {quantity} is {}, past what f64 holds (a point lies far outside the planning space)",
        short(*value)
    )]
    CriterionOverflow {
        /// The criterion: "fuel", "concealment" or "threat".
        criterion: &'static str,
        /// The sum that overflowed, e.g. "the path's length".
        quantity: &'static str,
        /// Its value (infinite or NaN).
        value: f64,
    },
    /// An error of skyfront-uncertain outside a scenario field.
    #[error(transparent)]
    Uncertain(#[from] skyfront_uncertain::Error),
    /// The scenario's DEM (`terrain.path`) cannot be read: the geometry error names the
    /// file and what is wrong in it.
    #[error("terrain.path: {error}")]
    TerrainFile {
        /// The reader's error (it names the file).
        error: skyfront_geometry::Error,
    },
    /// A resampled terrain's DEM file (`terrain.source = "resampled"`) is not the one the
    /// scenario was resampled from: its content or the grid it resamples to differs.
    #[error(
        "terrain.path: the dem {} is not the one this scenario was resampled from: {what}; \
         plan the georeferenced scenario again over the dem as it is now",
        path.display()
    )]
    TerrainChanged {
        /// The DEM file, resolved.
        path: PathBuf,
        /// What differs, e.g. the recorded and the found digest.
        what: String,
    },
    /// An error of skyfront-geometry (terrain files, lookups).
    #[error(transparent)]
    Geometry(#[from] skyfront_geometry::Error),
    /// An error of skyfront-moo.
    #[error(transparent)]
    Moo(#[from] skyfront_moo::MooError),
    /// A point of a georeferenced scenario lies outside its DEM.
    #[error(
        "{field} = ({}, {}) lies outside the dem {} (extent {extent})",
        short(*x), short(*y), file.display()
    )]
    OutsideDem {
        /// The field's path, e.g. `start` or `space` (a corner of it).
        field: String,
        /// The DEM file.
        file: PathBuf,
        /// x of the point in the scenario's crs (longitude in degrees, or easting).
        x: f64,
        /// y of the point (latitude in degrees, or northing).
        y: f64,
        /// The DEM's extent in the scenario's crs, as text.
        extent: String,
    },
    /// A point of a trajectory given for evaluation (a node, or a point between two) lies
    /// outside the terrain resampled for a georeferenced scenario's planning space; every
    /// number in the scenario's crs.
    #[error(
        "the trajectory's point ({}, {}) in {crs} lies outside the terrain resampled for the \
         planning space, from ({}, {}) to ({}, {}) in {crs}",
        short(*x), short(*y), short(from[0]), short(from[1]), short(to[0]), short(to[1])
    )]
    OutsideTerrain {
        /// x of the point in the scenario's crs.
        x: f64,
        /// y of the point.
        y: f64,
        /// The scenario's crs.
        crs: String,
        /// The terrain's south-west corner (the planning frame's lowest x and y), mapped back.
        from: [f64; 2],
        /// Its north-east corner, mapped back.
        to: [f64; 2],
    },
    /// A georeferenced coordinate cannot be mapped (latitude out of range, a point the
    /// projection cannot take).
    #[error("invalid {field}: {source}")]
    InvalidCoordinate {
        /// The field's path, e.g. `threats.radars[0].centre`.
        field: String,
        /// Why.
        #[source]
        source: skyfront_geometry::Error,
    },
    /// A no-fly zone of `[airspace]` or of its zone file is wrong (docs/scenario.md,
    /// "Airspace").
    #[error("airspace {origin}{}: {fault}", fault.place(*feature, name))]
    Airspace {
        /// `scenario` for an inline zone (`airspace.zones[feature]`), else the zone file.
        origin: String,
        /// The zone's index in `airspace.zones`, or the feature's in the file.
        feature: usize,
        /// The zone's name (empty when it has none).
        name: String,
        /// What is wrong.
        #[source]
        fault: crate::airspace::AirspaceFault,
    },
}

/// Result alias of skyfront-trajectory.
pub type Result<T, E = TrajectoryError> = std::result::Result<T, E>;

impl From<TrajectoryError> for skyfront_moo::MooError {
    /// Evaluation failures reach an optimiser as [`skyfront_moo::MooError::Evaluation`] with
    /// the trajectory error as its source (recover it with `SourceError::downcast_ref`).
    fn from(error: TrajectoryError) -> Self {
        match error {
            TrajectoryError::Moo(inner) => inner,
            other => skyfront_moo::MooError::evaluation(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_send_sync_static() {
        fn assert_bounds<T: Send + Sync + 'static + std::error::Error>() {}
        assert_bounds::<TrajectoryError>();
    }

    #[test]
    fn an_evaluation_failure_reaches_the_optimiser_with_its_source() {
        let error = skyfront_moo::MooError::from(TrajectoryError::InvalidCount {
            field: "nodes".to_owned(),
            value: 0,
            minimum: 1,
        });
        let skyfront_moo::MooError::Evaluation { source } = &error else {
            panic!("expected an evaluation error, got {error:?}")
        };
        assert!(matches!(
            source.downcast_ref::<TrajectoryError>(),
            Some(TrajectoryError::InvalidCount { value: 0, .. })
        ));
        assert_eq!(
            error.to_string(),
            "evaluation failed: invalid nodes = 0: must be at least 1"
        );
    }

    #[test]
    fn messages_name_the_field() {
        let e = TrajectoryError::InvalidCount {
            field: "nodes".to_owned(),
            value: 0,
            minimum: 1,
        };
        assert_eq!(e.to_string(), "invalid nodes = 0: must be at least 1");
    }
}
