//! The error type of skyfront-mission.

use std::path::PathBuf;

use skyfront_moo::AlgorithmKind;

/// Everything that can go wrong while planning, choosing and writing.
///
/// The lower crates' errors come in unchanged ([`MissionError::Trajectory`] for a bad scenario
/// or `[plan]` table, naming the field); messages are lowercase and name the field or file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    /// A setting of a [`crate::Planner`] or a field of a [`crate::PlanConfig`] is out of its
    /// domain, or does not fit the others (e.g. `reserve` with NSGA-II).
    #[error("invalid plan configuration {field}: {reason}")]
    InvalidConfig {
        /// The field, e.g. `population`.
        field: &'static str,
        /// What it must satisfy.
        reason: String,
    },
    /// The optimiser ended without a feasible trajectory.
    #[error(
        "no feasible trajectory found in {generations} generations of {algorithm} (try more generations or a larger population)"
    )]
    NoFeasibleTrajectory {
        /// The optimiser.
        algorithm: AlgorithmKind,
        /// The generations it ran (the initial population is generation 1).
        generations: usize,
    },
    /// A member of the final front is infeasible when re-evaluated (a bug, never user input).
    #[error("internal error: pareto member {member} is infeasible when re-evaluated")]
    InfeasibleMember {
        /// Its index in the optimiser's front.
        member: usize,
    },
    /// The worker threads could not be started.
    #[error("cannot start {threads} worker threads: {message}")]
    ThreadPool {
        /// The threads asked for.
        threads: usize,
        /// The reason rayon gives.
        message: String,
    },
    /// The trajectories of a result do not all have the same number of waypoints.
    #[error("trajectory {index} has {waypoints} waypoints, the first has {expected}")]
    RaggedTrajectories {
        /// The first trajectory that differs.
        index: usize,
        /// Its waypoint count.
        waypoints: usize,
        /// The first trajectory's.
        expected: usize,
    },
    /// A file in WGS84 (GeoJSON, a QGroundControl mission) needs the scenario placed on the
    /// Earth: a `crs` or the `[plan]` table's `geographic_origin`.
    #[error(
        "a wgs84 output (geojson, qgroundcontrol mission) needs a crs or plan.geographic_origin in the scenario"
    )]
    NoGeographicOrigin,
    /// A chosen trajectory's mission cannot be written: its take-off or landing fails the
    /// terrain check, or it has no flight.
    #[error("no mission is written for trajectory {index}: {reason}")]
    MissionRefused {
        /// The trajectory's index in the front.
        index: usize,
        /// Why.
        reason: String,
    },
    /// A trajectory index beyond the front.
    #[error("trajectory {index} is not on the front of {len} trajectories")]
    TrajectoryOutOfRange {
        /// The index asked for.
        index: usize,
        /// The front's size.
        len: usize,
    },
    /// The output directory cannot be used.
    #[error("output directory {}: {reason}", path.display())]
    OutputDirectory {
        /// The directory.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A file-system operation on the output failed.
    #[error("cannot {action} {}: {source}", path.display())]
    File {
        /// What was tried (`write`, `create`, `move into place`).
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The program is ending on a signal: [`crate::output::remove_staged_dirs`] removed the
    /// staging folders, and no output folder is created or replaced any more.
    #[error("interrupted: the output folder was left as it was")]
    Interrupted,
    /// Writing to a caller's writer failed.
    #[error("write failed: {0}")]
    Write(#[from] std::io::Error),
    /// The CSV writer failed.
    #[error("csv: {0}")]
    Csv(#[from] csv::Error),
    /// JSON serialisation failed.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    /// Drawing a picture failed.
    #[cfg(feature = "plot")]
    #[error("drawing a picture: {message}")]
    Plot {
        /// The reason plotters gives.
        message: String,
    },
    /// A `front.json` that [`crate::read_front_scenario`] cannot read.
    #[error("front.json: {reason}")]
    FrontJson {
        /// Why.
        reason: String,
    },
    /// A plan checkpoint cannot be resumed: not one, truncated or corrupted, of another format
    /// version, or (format 1) of another plan.
    #[error("checkpoint {}: {reason}", path.display())]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Why it is refused, e.g. "written by a plan with algorithm nsga2, this one is bb-cmopso".
        reason: String,
    },
    /// A file the scenario of a resumed plan reads (its DEM, the DEM's `.prj` sidecar, its zone
    /// file) is not the one the checkpointed run read: its digest differs from the one the
    /// checkpoint records, it has appeared or gone, or it can no longer be read. The resumed
    /// run would not give the uninterrupted run's results, so it is refused.
    #[error(
        "checkpoint {}: the scenario's {what} {} ({field}) {change}; restore it as it was when the checkpoint was written, or start a new plan instead of resuming this one",
        checkpoint.display(),
        file.display()
    )]
    InputChanged {
        /// The checkpoint file resumed.
        checkpoint: PathBuf,
        /// What the file is: "terrain file", "terrain file's .prj sidecar", "zone file".
        what: &'static str,
        /// The scenario field that names it, e.g. `terrain.path`.
        field: String,
        /// The file, as the resumed plan resolves it.
        file: PathBuf,
        /// What happened to it, e.g. "has changed since the checkpoint was written (...)".
        change: String,
    },
    /// A setting given to a resumed plan ([`crate::Planner::resume`]) differs from the one the
    /// checkpoint was written with (a resumed plan takes every setting from its checkpoint;
    /// one given must agree).
    #[error("checkpoint {}: written by a plan with {setting} {checkpoint}, this one has {given}", path.display())]
    ResumeConflict {
        /// The checkpoint file.
        path: PathBuf,
        /// The setting: `scenario`, `algorithm`, `population`, `reserve`, `kernels`,
        /// `algorithm parameters`, `stop` or `seed`.
        setting: &'static str,
        /// Its value in the checkpoint.
        checkpoint: String,
        /// The value given.
        given: String,
    },
    /// The terrain check of a trajectory before writing ([`crate::verify`]) failed.
    #[error("verifying trajectory {index} against the terrain: {source}")]
    Verification {
        /// The trajectory's index in the front.
        index: usize,
        /// What went wrong.
        source: Box<MissionError>,
    },
    /// A scenario, decision rule or `[plan]` table error of skyfront-trajectory.
    #[error(transparent)]
    Trajectory(#[from] skyfront_trajectory::TrajectoryError),
    /// An optimiser or indicator error of skyfront-moo.
    #[error(transparent)]
    Moo(#[from] skyfront_moo::MooError),
    /// A terrain error of skyfront-geometry.
    #[error(transparent)]
    Geometry(#[from] skyfront_geometry::Error),
    /// A distribution error of skyfront-uncertain.
    #[error(transparent)]
    Uncertain(#[from] skyfront_uncertain::Error),
}

#[cfg(feature = "plot")]
impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for MissionError
{
    fn from(error: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        MissionError::Plot {
            message: error.to_string(),
        }
    }
}

/// Results of skyfront-mission.
pub type Result<T, E = MissionError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_send_sync_and_static() {
        fn check<T: Send + Sync + 'static>() {}
        check::<MissionError>();
    }

    #[test]
    fn messages_name_the_field() {
        let error = MissionError::InvalidConfig {
            field: "population",
            reason: "must be at least 1".into(),
        };
        assert_eq!(
            error.to_string(),
            "invalid plan configuration population: must be at least 1"
        );
    }
}
