//! `skyfront eval --scenario FILE --trajectory FILE`: evaluate one trajectory of a scenario and
//! print the model's verdict as JSON.
//!
//! The trajectory is a CSV file with the header `x,y,h` and one row per point, from the start
//! to the target inclusive, or a `front.csv` of `skyfront plan` with `--index K` (the row
//! whose `index` is K, its columns `x0,y0,h0,x1,...`). Points are in the scenario's own
//! coordinates: its unit, or for a scenario with a `crs` longitude/latitude (or projected
//! metres) with heights in its unit, mapped into the planning frame before evaluation, so a
//! row of `front.csv` gives back the objectives `skyfront plan` wrote (exactly in a planar
//! scenario; to about 1e-13 relative in a georeferenced one, where the points make a round
//! trip through the projection). The output is one JSON
//! object:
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
    /// The trajectory: CSV with header `x,y,h`, one row per point from start to target, in the
    /// scenario's coordinates; or a `front.csv` of `skyfront plan` with `--index`.
    #[arg(long)]
    pub trajectory: PathBuf,
    /// With a `front.csv` as the trajectory: the `index` of the row to evaluate.
    #[arg(long, value_name = "K")]
    pub index: Option<usize>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::from_path(&args.scenario)
        .with_context(|| format!("scenario file {}", args.scenario.display()))?;
    let problem = TrajectoryProblem::new(scenario)
        .with_context(|| format!("scenario file {}", args.scenario.display()))?;
    let mut path = read_trajectory(&args.trajectory, args.index)?;
    if let Some(georeference) = problem.georeference() {
        for (k, point) in path.iter_mut().enumerate() {
            *point = georeference.to_local_in_space(point).with_context(|| {
                format!(
                    "{}: point {k} ({}, {}) is not a valid {} coordinate",
                    args.trajectory.display(),
                    point.x,
                    point.y,
                    georeference.crs()
                )
            })?;
        }
    }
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

/// Reads a trajectory CSV: the header `x,y,h` (without `index`), or a `front.csv` (header
/// starting with `index`) and the row `index`.
fn read_trajectory(path: &Path, index: Option<usize>) -> anyhow::Result<Vec<Point3<f64>>> {
    // A device (`/dev/zero`) or a huge file is refused before it is read.
    let bytes = skyfront_geometry::read_regular_file(path, MAX_TRAJECTORY_FILE_BYTES)
        .context("reading the trajectory")?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes.as_slice());
    let header: Vec<String> = reader
        .headers()
        .with_context(|| format!("reading the header of {}", path.display()))?
        .iter()
        .map(str::to_owned)
        .collect();
    let is_front = header.first().is_some_and(|h| h == "index");
    let points = match (is_front, index) {
        (true, Some(index)) => read_front_row(path, &mut reader, &header, index)?,
        (true, None) => bail!(
            "{} is a front.csv: give --index K to choose its row",
            path.display()
        ),
        (false, Some(_)) => bail!(
            "{}: --index needs a front.csv (header starting with index), found {}",
            path.display(),
            shown_header(&header)
        ),
        (false, None) => read_points(path, &mut reader, &header)?,
    };
    if points.len() < 2 {
        bail!(
            "{}: a trajectory needs at least 2 points (start and target), found {}",
            path.display(),
            points.len()
        );
    }
    Ok(points)
}

/// A header for a message: echoed when it looks like one (2 to 8 comma-separated names of
/// letters, digits and `_`, 16 characters at most each, as a mistyped `x,y,z` would be);
/// otherwise not, since the first line of a file that is no CSV may be anything.
fn shown_header(header: &[String]) -> String {
    let is_name = |field: &String| {
        !field.is_empty()
            && field.len() <= 16
            && field.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && field.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if (2..=8).contains(&header.len()) && header.iter().all(is_name) {
        header.join(",")
    } else {
        format!(
            "a first line that is not a csv header ({} field{})",
            header.len(),
            if header.len() == 1 { "" } else { "s" }
        )
    }
}

/// `text` of `column` parsed as a number, errors naming the file, row and column.
fn number(path: &Path, row: usize, name: &str, text: Option<&str>) -> anyhow::Result<f64> {
    let text = text.unwrap_or_default();
    text.parse::<f64>().with_context(|| {
        format!(
            "{}: row {row}, column {name}: {text:?} is not a number",
            path.display()
        )
    })
}

/// The rows of an `x,y,h` file.
fn read_points(
    path: &Path,
    reader: &mut csv::Reader<&[u8]>,
    header: &[String],
) -> anyhow::Result<Vec<Point3<f64>>> {
    if header != ["x", "y", "h"] {
        bail!(
            "{}: the header must be x,y,h (or a front.csv with --index), found {}",
            path.display(),
            shown_header(header)
        );
    }
    let mut points = Vec::new();
    for (index, record) in reader.records().enumerate() {
        let row = index + 2; // 1-based, after the header
        let record = record.with_context(|| format!("{}: row {row}", path.display()))?;
        let value = |column: usize, name: &str| number(path, row, name, record.get(column));
        points.push(Point3::new(value(0, "x")?, value(1, "y")?, value(2, "h")?));
    }
    Ok(points)
}

/// The waypoints `x0,y0,h0,x1,...` of the `front.csv` row whose `index` is `wanted`.
fn read_front_row(
    path: &Path,
    reader: &mut csv::Reader<&[u8]>,
    header: &[String],
    wanted: usize,
) -> anyhow::Result<Vec<Point3<f64>>> {
    let column = |name: &str| header.iter().position(|h| h == name);
    let mut columns = Vec::new();
    while let (Some(x), Some(y), Some(h)) = (
        column(&format!("x{}", columns.len())),
        column(&format!("y{}", columns.len())),
        column(&format!("h{}", columns.len())),
    ) {
        columns.push([x, y, h]);
    }
    let mut rows = 0;
    for (k, record) in reader.records().enumerate() {
        let row = k + 2;
        let record = record.with_context(|| format!("{}: row {row}", path.display()))?;
        rows += 1;
        if number(path, row, "index", record.get(0))? != wanted as f64 {
            continue;
        }
        return columns
            .iter()
            .enumerate()
            .map(|(point, [x, y, h])| {
                let value = |c: usize, axis: &str| {
                    number(path, row, &format!("{axis}{point}"), record.get(c))
                };
                Ok(Point3::new(
                    value(*x, "x")?,
                    value(*y, "y")?,
                    value(*h, "h")?,
                ))
            })
            .collect();
    }
    bail!(
        "{}: no row with index {wanted} (the file has {rows} rows)",
        path.display()
    )
}
