//! [`plan`], [`plan_checkpointed`] and [`resume_plan`]: the whole `skyfront plan` pipeline
//! as one call, optionally checkpointed and resumed.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{
    AlgorithmKind, Checkpointable, EvaluationMode, MooError, Nsga2, Nsga2Params, Observer,
    Optimizer, Progress, Run, RunResult, RunStatus, RunView, SourceError, Termination,
    write_bytes_atomically,
};
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

use crate::build::{self, RecordedFront};
use crate::config::PlanConfig;
use crate::error::{MissionError, Result};
use crate::result::{PlanResult, RunSettings};

type Rng = Xoshiro256PlusPlus;

/// At most this many archives of the history get their (exact) hypervolume computed.
pub const HYPERVOLUME_CHECKPOINTS: usize = 200;

/// Iterations between two checkpoints when none is given (`skyfront plan --checkpoint`).
pub const DEFAULT_CHECKPOINT_EVERY: usize = 50;

/// The first word of a plan checkpoint file.
pub const PLAN_CHECKPOINT_MAGIC: &str = "skyfront-plan-checkpoint";

/// The plan checkpoint format version this build writes and reads.
pub const PLAN_CHECKPOINT_VERSION: u32 = 1;

/// Where and how often a plan writes its checkpoint (one file, replaced atomically: written
/// beside it, then renamed, so that a crash or `kill -9` leaves the previous one intact).
///
/// Before the run, an existing `path` is checked: it is replaced only when it is a regular
/// file holding a checkpoint of the same plan (its header and identity say so), or when
/// `overwrite` is set; a folder, a symbolic link, a FIFO or a device is never replaced, nor
/// the scenario's terrain file or its `.prj` ([`MissionError::Checkpoint`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checkpointing {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Written after iterations `every`, `2 every`, ..., after the last one, and when the
    /// observer stops the run.
    pub every: usize,
    /// Replace an existing regular file at `path` even when it is not a checkpoint of this
    /// plan (default `false`: such a file is refused before the run).
    pub overwrite: bool,
}

impl Checkpointing {
    /// Checkpoints to `path` every `every` iterations.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] (`checkpoint_every`) when `every` is 0.
    pub fn new(path: impl Into<PathBuf>, every: usize) -> Result<Self> {
        if every == 0 {
            return Err(MissionError::InvalidConfig {
                field: "checkpoint_every",
                reason: "must be at least 1".into(),
            });
        }
        Ok(Self {
            path: path.into(),
            every,
            overwrite: false,
        })
    }

    /// The same, replacing an existing regular file at its path whatever it holds
    /// ([`Checkpointing::overwrite`]).
    #[must_use]
    pub fn overwriting(mut self, overwrite: bool) -> Self {
        self.overwrite = overwrite;
        self
    }
}

/// The longest header line of a checkpoint read (bytes, line break included).
const MAX_HEADER_LINE: usize = 256;

/// Whether `a` and `b` name the same existing file (hard and symbolic links resolved).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// The bytes of the plan checkpoint file `path`: refused before any byte is read when it is
/// not a regular file (`/dev/zero`, a FIFO, a folder), and before its body is read when its
/// header states more body bytes than the file holds.
fn read_checkpoint(path: &Path) -> Result<Vec<u8>> {
    use std::io::{BufRead as _, Read as _};
    let file_error = |source| MissionError::File {
        action: "read",
        path: path.to_owned(),
        source,
    };
    let refused = |reason: String| MissionError::Checkpoint {
        path: path.to_owned(),
        reason,
    };
    let not_regular =
        || refused("is not a regular file (a checkpoint is a file written by a plan)".into());
    if !std::fs::metadata(path).map_err(file_error)?.is_file() {
        return Err(not_regular());
    }
    let file = std::fs::File::open(path).map_err(file_error)?;
    // The file opened, not the path checked (it may have been replaced in between).
    let metadata = file.metadata().map_err(file_error)?;
    if !metadata.is_file() {
        return Err(not_regular());
    }
    let size = metadata.len();
    let mut reader = std::io::BufReader::new(file);
    let mut bytes = Vec::with_capacity(MAX_HEADER_LINE);
    reader
        .by_ref()
        .take(MAX_HEADER_LINE as u64)
        .read_until(b'\n', &mut bytes)
        .map_err(file_error)?;
    let header = parse_header(&bytes).map_err(refused)?;
    let stated = (bytes.len() as u64).saturating_add(header.body_len as u64);
    if stated > size {
        return Err(refused(format!(
            "truncated: the header states {} body bytes, the file holds {}",
            header.body_len,
            size.saturating_sub(bytes.len() as u64)
        )));
    }
    // At most the file's size (it cannot grow the read past what it held when opened).
    reader
        .take(size - bytes.len() as u64)
        .read_to_end(&mut bytes)
        .map_err(file_error)?;
    Ok(bytes)
}

/// Checks the checkpoint target of a plan before its run (see [`Checkpointing`]); `resumed`
/// is the checkpoint the plan resumes, already read and found to be of this plan.
fn check_target(
    checkpoints: &Checkpointing,
    scenario: &Scenario,
    identity: &Identity,
    resumed: Option<&Path>,
) -> Result<()> {
    let path = &checkpoints.path;
    let refused = |reason: String| MissionError::Checkpoint {
        path: path.clone(),
        reason,
    };
    if let skyfront_trajectory::scenario::TerrainSource::File { path: dem, .. } = &scenario.terrain
    {
        let dem = scenario.resolve_path(dem);
        for protected in [dem.clone(), dem.with_extension("prj")] {
            if same_file(path, &protected) {
                return Err(refused(format!(
                    "is the scenario's terrain file {}; give another checkpoint path",
                    protected.display()
                )));
            }
        }
    }
    let metadata = match std::fs::symlink_metadata(path) {
        Ok(metadata) => metadata,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(MissionError::File {
                action: "inspect",
                path: path.clone(),
                source,
            });
        }
    };
    if metadata.file_type().is_symlink() {
        return Err(refused(
            "is a symbolic link, which the checkpoint would replace; give the file it names or another path".into(),
        ));
    }
    if !metadata.is_file() {
        return Err(refused(
            "exists and is not a regular file (a folder, a FIFO or a device); give another path"
                .into(),
        ));
    }
    if checkpoints.overwrite || resumed.is_some_and(|from| same_file(from, path)) {
        return Ok(());
    }
    let not_ours = |why: String| {
        refused(format!(
            "exists and {why}; it is not replaced (give another path, or ask to overwrite it: `skyfront plan --overwrite-checkpoint`)"
        ))
    };
    let bytes = read_checkpoint(path).map_err(|e| match e {
        MissionError::Checkpoint { reason, .. } => {
            not_ours(format!("is not a checkpoint of a plan ({reason})"))
        }
        other => other,
    })?;
    let (body, _) = decode(&bytes)
        .map_err(|reason| not_ours(format!("is not a checkpoint of a plan ({reason})")))?;
    if let Some(reason) = body.identity.difference(identity) {
        return Err(not_ours(format!(
            "is a checkpoint of another plan ({reason})"
        )));
    }
    Ok(())
}

/// What a checkpoint's optimisation depends on: it resumes only a plan of the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Identity {
    algorithm: AlgorithmKind,
    population: usize,
    iterations: usize,
    seed: u64,
    /// The scenario without its `[plan]` table (choices and origin do not enter the run).
    scenario: serde_json::Value,
}

impl Identity {
    fn of(scenario: &Scenario, config: &PlanConfig) -> Result<Self> {
        let mut recorded = scenario.clone();
        recorded.plan = Default::default();
        Ok(Self {
            algorithm: config.algorithm,
            population: config.population,
            iterations: config.iterations,
            seed: config.seed,
            scenario: serde_json::to_value(&recorded)?,
        })
    }

    /// Why a checkpoint of `self` cannot resume the plan `here`, if it cannot.
    fn difference(&self, here: &Identity) -> Option<String> {
        let differs = |what: &str, there: String, here: String| {
            Some(format!(
                "written by a plan with {what} {there}, this one has {here}"
            ))
        };
        if self.algorithm != here.algorithm {
            return differs(
                "algorithm",
                self.algorithm.to_string(),
                here.algorithm.to_string(),
            );
        }
        if self.population != here.population {
            return differs(
                "population",
                self.population.to_string(),
                here.population.to_string(),
            );
        }
        if self.iterations != here.iterations {
            return differs(
                "iterations",
                self.iterations.to_string(),
                here.iterations.to_string(),
            );
        }
        if self.seed != here.seed {
            return differs("seed", self.seed.to_string(), here.seed.to_string());
        }
        if self.scenario != here.scenario {
            return Some("written by a plan of another scenario".to_string());
        }
        None
    }
}

/// The convergence history: every generation's counters, and the feasible front's objectives
/// at the generations whose hypervolume is computed (no archive copied otherwise).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct History {
    progress: Vec<Progress>,
    fronts: Vec<RecordedFront>,
}

#[derive(Serialize)]
struct BodyRef<'a> {
    identity: &'a Identity,
    history: &'a History,
}

#[derive(Deserialize)]
struct Body {
    identity: Identity,
    history: History,
}

/// FNV-1a, 64 bits (accidental corruption, not tampering).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A plan checkpoint: a header line `skyfront-plan-checkpoint 1 <body bytes> <FNV-1a 64>`,
/// the plan's JSON body (identity and history), then the optimiser's skyfront-moo checkpoint.
fn encode(identity: &Identity, history: &History, run: &[u8]) -> Result<Vec<u8>> {
    let body = serde_json::to_vec(&BodyRef { identity, history })?;
    let mut bytes = format!(
        "{PLAN_CHECKPOINT_MAGIC} {PLAN_CHECKPOINT_VERSION} {} {:016x}\n",
        body.len(),
        fnv1a64(&body)
    )
    .into_bytes();
    bytes.reserve(body.len() + run.len());
    bytes.extend_from_slice(&body);
    bytes.extend_from_slice(run);
    Ok(bytes)
}

/// The header line of a plan checkpoint.
struct Header {
    /// Bytes of the header line, its line break included.
    line_len: usize,
    /// The plan body's stated length.
    body_len: usize,
    checksum: u64,
}

/// Reads the header line at the start of `bytes`.
fn parse_header(bytes: &[u8]) -> std::result::Result<Header, String> {
    let newline = bytes
        .iter()
        .take(MAX_HEADER_LINE)
        .position(|&b| b == b'\n')
        .ok_or("not a skyfront plan checkpoint (no header line)")?;
    let line = std::str::from_utf8(&bytes[..newline])
        .map_err(|_| "not a skyfront plan checkpoint (header is not text)")?;
    let fields: Vec<&str> = line.split(' ').collect();
    if fields.first() != Some(&PLAN_CHECKPOINT_MAGIC) {
        return Err("not a skyfront plan checkpoint (no magic word)".into());
    }
    let version: u32 = fields
        .get(1)
        .and_then(|v| v.parse().ok())
        .ok_or("header has no format version")?;
    if version != PLAN_CHECKPOINT_VERSION {
        return Err(format!(
            "format version {version}, this build reads version {PLAN_CHECKPOINT_VERSION}"
        ));
    }
    let [_, _, len, checksum] = fields[..] else {
        return Err(format!("header has {} fields, expected 4", fields.len()));
    };
    let body_len: usize = len
        .parse()
        .map_err(|_| format!("header body length {len:?} is not a number"))?;
    let checksum = u64::from_str_radix(checksum, 16)
        .map_err(|_| format!("header checksum {checksum:?} is not hexadecimal"))?;
    Ok(Header {
        line_len: newline + 1,
        body_len,
        checksum,
    })
}

/// The plan body and the optimiser's checkpoint bytes of a plan checkpoint.
fn decode(bytes: &[u8]) -> std::result::Result<(Body, &[u8]), String> {
    let Header {
        line_len,
        body_len: len,
        checksum,
    } = parse_header(bytes)?;
    let rest = &bytes[line_len..];
    if rest.len() < len {
        return Err(format!("truncated: {} of {len} body bytes", rest.len()));
    }
    let (body, run) = rest.split_at(len);
    let actual = fnv1a64(body);
    if actual != checksum {
        return Err(format!(
            "corrupted: checksum {actual:016x}, header says {checksum:016x}"
        ));
    }
    let body: Body = serde_json::from_slice(body).map_err(|e| format!("malformed body: {e}"))?;
    Ok((body, run))
}

/// The plan's observer: the caller's closure, the history, and the checkpoints.
struct PlanObserver<'a, F> {
    user: F,
    history: History,
    /// Whether the front after generation `k + 1` is recorded (its hypervolume computed).
    keep: Vec<bool>,
    checkpoints: Option<&'a Checkpointing>,
    identity: &'a Identity,
}

impl<O, F> Observer<O, Rng> for PlanObserver<'_, F>
where
    O: Optimizer<TrajectoryProblem, Rng> + Checkpointable,
    F: FnMut(&Progress) -> ControlFlow<()>,
{
    fn observe(&mut self, run: &RunView<'_, O, Rng>) -> skyfront_moo::Result<ControlFlow<()>> {
        let progress = *run.progress();
        let flow = (self.user)(&progress);
        let index = progress.generation.saturating_sub(1);
        let last = run.is_last() || flow.is_break();
        if last || self.keep.get(index).copied().unwrap_or(false) {
            self.history
                .fronts
                .push(RecordedFront::of(index, &run.optimizer().feasible_front()));
        }
        self.history.progress.push(progress);
        if let Some(checkpoints) = self.checkpoints
            && (last || (index > 0 && index.is_multiple_of(checkpoints.every)))
        {
            let bytes = encode(self.identity, &self.history, &run.checkpoint()?).map_err(|e| {
                MooError::InvalidCheckpoint {
                    reason: format!("cannot serialise the plan's history: {e}"),
                }
            })?;
            write_bytes_atomically(&checkpoints.path, &bytes).map_err(|e| MooError::Io {
                action: "write",
                path: checkpoints.path.clone(),
                source: SourceError::new(e),
            })?;
        }
        Ok(flow)
    }
}

/// A finished optimisation.
struct Solved {
    result: RunResult,
    history: History,
}

/// The initial population of either optimiser. The paper starts its particles in the feasible
/// region (Section 5.2, Step 2): skyfront-trajectory's feasible-biased initialiser, drawn from
/// the run's generator, so that the same seed gives the same start.
fn feasible_start(
    problem: &TrajectoryProblem,
    count: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<Vec<Vec<f64>>> {
    Ok(initial_population(problem, count, &InitialiserParams::default(), rng)?.positions)
}

fn solve<O, F>(
    mut run: Run<O, Rng>,
    problem: &TrajectoryProblem,
    observer: &mut PlanObserver<'_, F>,
) -> Result<RunResult>
where
    O: Optimizer<TrajectoryProblem, Rng> + Checkpointable,
    F: FnMut(&Progress) -> ControlFlow<()>,
{
    Ok(run.solve(problem, observer)?)
}

/// How a plan starts: afresh, or from a checkpoint's optimiser state.
enum Start<'a> {
    Fresh,
    Resumed { path: &'a Path, run: &'a [u8] },
}

/// A resumed run's checkpoint error, as one [`MissionError::Checkpoint`].
fn checkpoint_error(path: &Path, error: MooError) -> MissionError {
    match error {
        MooError::InvalidCheckpoint { reason } => MissionError::Checkpoint {
            path: path.to_owned(),
            reason,
        },
        other => MissionError::Moo(other),
    }
}

fn resumed<O: Checkpointable + Optimizer<TrajectoryProblem, Rng>>(
    path: &Path,
    bytes: &[u8],
    problem: &TrajectoryProblem,
) -> Result<Run<O, Rng>> {
    Run::<O, Rng>::resume(bytes, problem).map_err(|e| checkpoint_error(path, e))
}

/// Plans `scenario`: runs the optimiser of `config` from the feasible start, sorts the feasible
/// Pareto front, applies the decision rules ([`PlanConfig::rules_for`]), and computes the
/// altitude profiles of the chosen trajectories and the hypervolume history.
///
/// `observer` sees the runner's [`Progress`] after the initial population (generation 1) and
/// after every iteration; returning `ControlFlow::Break(())` stops the run early (the result
/// then holds what was found so far). Use `|_| ControlFlow::Continue(())` for none. It runs
/// inside the plan's thread pool, hence `Send`.
///
/// The same scenario, settings and seed give the same result, bit for bit, at any thread
/// count (all random draws happen on the calling thread; evaluation is pure).
///
/// # Errors
/// [`MissionError::InvalidConfig`] (from [`PlanConfig::validate_for`]);
/// [`MissionError::Trajectory`] for an invalid scenario or `[plan]` table;
/// [`MissionError::NoFeasibleTrajectory`] when the run finds none; the optimiser's errors.
pub fn plan<F>(scenario: &Scenario, config: &PlanConfig, observer: F) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    plan_checkpointed(scenario, config, None, observer)
}

/// [`plan`], writing a checkpoint as `checkpoints` asks (none when `None`): the optimiser's
/// whole state (a skyfront-moo checkpoint) with the plan's history so far and what the run
/// depends on (scenario, algorithm, population, iterations, seed). A run the observer stops is
/// checkpointed at that iteration, so that [`resume_plan`] continues it. The format is
/// described in `docs/plan.md`.
///
/// # Errors
/// As [`plan`]; [`MissionError::Moo`] when a checkpoint cannot be written.
pub fn plan_checkpointed<F>(
    scenario: &Scenario,
    config: &PlanConfig,
    checkpoints: Option<&Checkpointing>,
    observer: F,
) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    run_plan(
        scenario,
        config,
        checkpoints,
        Start::Fresh,
        History::default(),
        observer,
    )
}

/// Continues the plan checkpointed in the file `from` (by [`plan_checkpointed`]) to its end:
/// the result, and every file written from it, is bit for bit that of the uninterrupted
/// [`plan`] with the same `scenario` and `config` (the feasible initialiser is not run again;
/// the optimiser, its generator and the history come from the file). `config.threads` and the
/// decision rules may differ from the checkpointed run's; `observer` sees the remaining
/// generations. Checkpoints go on to `checkpoints` if given (it may be `from` itself).
///
/// # Errors
/// [`MissionError::Checkpoint`] for a file that is not a plan checkpoint, is truncated or
/// corrupted, of another format version, or of another plan (scenario, algorithm,
/// population, iterations or seed); [`MissionError::File`] when it cannot be read; as
/// [`plan_checkpointed`].
pub fn resume_plan<F>(
    scenario: &Scenario,
    config: &PlanConfig,
    from: &Path,
    checkpoints: Option<&Checkpointing>,
    observer: F,
) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    config.validate_for(scenario)?;
    let bytes = read_checkpoint(from)?;
    let refused = |reason: String| MissionError::Checkpoint {
        path: from.to_owned(),
        reason,
    };
    let (body, run) = decode(&bytes).map_err(refused)?;
    if let Some(reason) = body.identity.difference(&Identity::of(scenario, config)?) {
        return Err(refused(reason));
    }
    let start = Start::Resumed { path: from, run };
    run_plan(scenario, config, checkpoints, start, body.history, observer)
}

fn run_plan<F>(
    scenario: &Scenario,
    config: &PlanConfig,
    checkpoints: Option<&Checkpointing>,
    start: Start<'_>,
    history: History,
    user: F,
) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    config.validate_for(scenario)?;
    let identity = Identity::of(scenario, config)?;
    if let Some(c) = checkpoints {
        Checkpointing::new(c.path.clone(), c.every)?;
        let resumed = match start {
            Start::Fresh => None,
            Start::Resumed { path, .. } => Some(path),
        };
        check_target(c, scenario, &identity, resumed)?;
    }
    let rules = config.rules_for(scenario);
    let problem = TrajectoryProblem::new(scenario.clone())?;
    if problem.georeference().is_some() || scenario.plan.geographic_origin.is_some() {
        // The mission's home and landing point, before the optimiser's time is spent.
        crate::flight::check_mission(scenario, &problem)?;
    }
    let threads = config.resolved_threads();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| MissionError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;
    let started = Instant::now();
    let population = config.population;
    // The fronts whose hypervolume the history computes: evenly spread, ends included.
    let generations = config.iterations.saturating_add(1);
    let mut keep = vec![false; generations];
    for k in build::spread_indices(generations, HYPERVOLUME_CHECKPOINTS.max(2)) {
        keep[k] = true;
    }
    let mut observer = PlanObserver {
        user,
        history,
        keep,
        checkpoints,
        identity: &identity,
    };
    let termination = Termination::Iterations(config.iterations);
    let result = pool.install(|| -> Result<RunResult> {
        match (config.algorithm, &start) {
            (AlgorithmKind::BbCmopso, Start::Fresh) => {
                let params = BbCmopsoParams {
                    swarm_size: population,
                    feasible_capacity: population,
                    infeasible_capacity: population,
                    evaluation: EvaluationMode::Parallel,
                    kernels: config.kernels,
                    ..BbCmopsoParams::default()
                };
                let mut optimizer = BbCmopso::new(params)?;
                let mut rng = Rng::seed_from_u64(config.seed);
                optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
                solve(
                    Run::new(optimizer, rng, termination)?,
                    &problem,
                    &mut observer,
                )
            }
            (AlgorithmKind::Nsga2, Start::Fresh) => {
                let params = Nsga2Params {
                    population_size: population,
                    evaluation: EvaluationMode::Parallel,
                    ..Nsga2Params::default()
                };
                let mut optimizer = Nsga2::new(params)?;
                let mut rng = Rng::seed_from_u64(config.seed);
                optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
                solve(
                    Run::new(optimizer, rng, termination)?,
                    &problem,
                    &mut observer,
                )
            }
            (AlgorithmKind::BbCmopso, Start::Resumed { path, run }) => solve(
                resumed::<BbCmopso>(path, run, &problem)?,
                &problem,
                &mut observer,
            ),
            (AlgorithmKind::Nsga2, Start::Resumed { path, run }) => solve(
                resumed::<Nsga2>(path, run, &problem)?,
                &problem,
                &mut observer,
            ),
        }
    })?;
    let solved = Solved {
        result,
        history: observer.history,
    };
    let optimisation_time = started.elapsed();
    if solved.result.status != RunStatus::Feasible {
        return Err(MissionError::NoFeasibleTrajectory {
            algorithm: config.algorithm,
            iterations: config.iterations,
        });
    }
    let front = build::pareto_trajectories(&problem, &solved.result.front)?;
    let progress = &solved.history.progress;
    // The planned fronts and the last one (a stopped and resumed run recorded one more at the
    // iteration where it stopped: not used, so that its history is the uninterrupted one's).
    let final_index = progress.len().saturating_sub(1);
    let fronts: Vec<RecordedFront> = solved
        .history
        .fronts
        .into_iter()
        .filter(|f| f.index == final_index || observer.keep.get(f.index).copied() == Some(true))
        .collect();
    let hypervolumes = pool
        .install(|| build::recorded_hypervolumes(&fronts, progress.len(), &solved.result.front))?;
    let convergence = build::convergence(progress, &hypervolumes);
    let settings = RunSettings {
        algorithm: config.algorithm,
        population,
        iterations: config.iterations,
        seed: config.seed,
        archive_capacity: population,
        evaluations: solved.result.evaluations as u64,
    };
    let mut result = build::result(&problem, settings, front, rules, convergence)?;
    // Every trajectory checked against the terrain as the user gave it, before any file.
    pool.install(|| crate::verify::verify_and_ground(scenario, &mut result))?;
    result.threads = threads;
    result.optimisation_time = optimisation_time;
    Ok(result)
}
