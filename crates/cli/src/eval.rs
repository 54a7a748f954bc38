//! `skyfront eval --scenario FILE --trajectory FILE`: evaluate one trajectory of a scenario and
//! print the model's verdict as JSON.
//!
//! The trajectory is a CSV file with the header `x,y,h` and one row per point, from the start
//! to the target inclusive, in the scenario's unit. The output is one JSON object:
//!
//! ```json
//! {
//!   "objectives": { "E_f1": 0.0, "sigma_f1": 0.0, "E_f2": 0.0, "sigma_f2": 0.0, "E_f3": 0.0, "sigma_f3": 0.0 },
//!   "constraints": [ { "name": "max_length", "segment": 0, "value": -70.0, "violation": 0.0 } ],
//!   "feasible": true,
//!   "length": 142.1
//! }
//! ```
//!
//! `objectives` always holds the six E-sigma values, whatever the scenario's objective set;
//! `constraints` holds one entry per constraint and segment (see
//! `skyfront_trajectory::constraint`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use skyfront_geometry::Point3;
use skyfront_trajectory::{Objective, Scenario, TrajectoryProblem};

/// Options of `skyfront eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (.toml or .json).
    #[arg(long)]
    pub scenario: PathBuf,
    /// The trajectory: CSV with header `x,y,h`, one row per point from start to target.
    #[arg(long)]
    pub trajectory: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::from_path(&args.scenario)
        .with_context(|| format!("reading the scenario {}", args.scenario.display()))?;
    let problem = TrajectoryProblem::new(scenario).context("building the problem")?;
    let path = read_trajectory(&args.trajectory)?;
    let evaluation = problem
        .evaluate_path(&path)
        .with_context(|| format!("evaluating {}", args.trajectory.display()))?;
    // A non-finite objective is an overflow, never a verdict to print as success.
    if let Some(o) = Objective::E_SIGMA
        .iter()
        .find(|o| !o.value(&evaluation.moments).is_finite())
    {
        bail!(
            "evaluating {}: objective {} is not finite (an overflow: check the scenario's \
             distributions, threats' k and the terrain heights)",
            args.trajectory.display(),
            o.key()
        );
    }
    let objectives: serde_json::Map<String, serde_json::Value> = Objective::E_SIGMA
        .iter()
        .map(|o| (o.key().to_owned(), o.value(&evaluation.moments).into()))
        .collect();
    let output = serde_json::json!({
        "objectives": objectives,
        "constraints": evaluation.constraints,
        "feasible": evaluation.feasible,
        "length": evaluation.length,
    });
    crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&output)?))
}

/// The largest trajectory file read (16 MiB: far more than `MAX_NODES` rows).
const MAX_TRAJECTORY_FILE_BYTES: u64 = 16 << 20;

/// Reads a trajectory CSV with the header `x,y,h`.
fn read_trajectory(path: &Path) -> anyhow::Result<Vec<Point3<f64>>> {
    // A device (`/dev/zero`) or a huge file is refused before it is read.
    let bytes = skyfront_geometry::read_regular_file(path, MAX_TRAJECTORY_FILE_BYTES)
        .context("reading the trajectory")?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes.as_slice());
    let header = reader
        .headers()
        .with_context(|| format!("reading the header of {}", path.display()))?
        .clone();
    if header.iter().collect::<Vec<_>>() != ["x", "y", "h"] {
        bail!(
            "{}: the header must be x,y,h, found {}",
            path.display(),
            header.iter().collect::<Vec<_>>().join(",")
        );
    }
    let mut points = Vec::new();
    for (index, record) in reader.records().enumerate() {
        let row = index + 2; // 1-based, after the header
        let record = record.with_context(|| format!("{}: row {row}", path.display()))?;
        let value = |column: usize, name: &str| -> anyhow::Result<f64> {
            let text = record.get(column).unwrap_or_default();
            text.parse::<f64>().with_context(|| {
                format!(
                    "{}: row {row}, column {name}: {text:?} is not a number",
                    path.display()
                )
            })
        };
        points.push(Point3::new(value(0, "x")?, value(1, "y")?, value(2, "h")?));
    }
    if points.len() < 2 {
        bail!(
            "{}: a trajectory needs at least 2 points (start and target), found {}",
            path.display(),
            points.len()
        );
    }
    Ok(points)
}
