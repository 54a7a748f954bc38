//! The plan checkpoint: where and how often a plan writes it ([`Checkpointing`]), its format
//! (the plan's settings and history, then the optimiser's skyfront-moo checkpoint) and the
//! checks before one is read or replaced. [`crate::Planner`] writes and resumes them.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use skyfront_moo::{AlgorithmKind, Progress, Termination};
use skyfront_trajectory::Scenario;
use skyfront_trajectory::decision::ChoiceRule;

use crate::build::RecordedFront;
use crate::config::{Algorithm, DEFAULT_CHECKPOINT_EVERY};
use crate::error::{MissionError, Result};
use crate::inputs::InputDigest;

/// The first word of a plan checkpoint file.
pub const PLAN_CHECKPOINT_MAGIC: &str = "skyfront-plan-checkpoint";

/// The plan checkpoint format version this build writes; it reads this one and versions 1 and
/// 2, which record no digest of the scenario's input files: those resume only a scenario that
/// reads no file (no DEM, no zone file), any other is refused.
pub const PLAN_CHECKPOINT_VERSION: u32 = 3;

/// Where and how often a plan writes its checkpoint (one file, replaced atomically: written
/// beside it, then renamed, so that a crash or `kill -9` leaves the previous one intact).
///
/// Before the run, an existing `path` is checked: it is replaced only when it is a regular
/// file holding a checkpoint of the same plan (its header and identity say so), or when
/// `overwrite` is set; a folder, a symbolic link, a FIFO or a device is never replaced, nor,
/// even with `overwrite`, a file the scenario reads: its terrain file, the terrain file's
/// `.prj` sidecar (either spelling, existing or not) and its zone file (`airspace.file`), the
/// same file or the same name in the same folder ([`MissionError::Checkpoint`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checkpointing {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Written after generations `every + 1`, `2 every + 1`, ... (every `every` iterations
    /// after the initial population), after the last one, and when an observer stops the run.
    pub every: usize,
    /// Replace an existing regular file at `path` even when it is not a checkpoint of this
    /// plan (default `false`: such a file is refused before the run).
    pub overwrite: bool,
}

impl Checkpointing {
    /// Checkpoints to `path` every `every` generations (after the initial one).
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
pub(crate) fn read_checkpoint(path: &Path) -> Result<Vec<u8>> {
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
    // Non-blocking: a FIFO swapped in does not hold the open, and a special file whose read
    // waits for data (`/proc/kmsg` through a link) fails instead of hanging.
    let file = skyfront_geometry::open_without_waiting(path).map_err(file_error)?;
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
pub(crate) fn check_target(
    checkpoints: &Checkpointing,
    scenario: &Scenario,
    recorded: &Recorded,
    resumed: Option<&Path>,
) -> Result<()> {
    let path = &checkpoints.path;
    let refused = |reason: String| MissionError::Checkpoint {
        path: path.clone(),
        reason,
    };
    // Whatever `overwrite` says: the checkpoint would destroy an input of the scenario.
    for input in crate::inputs::protected(scenario) {
        if crate::inputs::same_place(path, &input.path) {
            return Err(refused(format!(
                "is the scenario's {} {} ({}), which is never replaced by a checkpoint (not \
                 even when asked to overwrite); give another checkpoint path",
                input.what(),
                input.path.display(),
                input.named_by()
            )));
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
    if let Some(difference) = body.settings.difference(recorded) {
        return Err(not_ours(format!(
            "is a checkpoint of another plan ({})",
            difference.reason()
        )));
    }
    Ok(())
}

/// A plan's settings as its checkpoint records them: all a resumed plan needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Recorded {
    /// The optimiser with all its parameters.
    pub algorithm: Algorithm,
    /// The stopping rule.
    pub stop: Termination,
    pub seed: u64,
    /// The decision rules given to the plan (`None`: the scenario's, else the paper's).
    pub choices: Option<Vec<ChoiceRule>>,
    pub checkpoint_every: usize,
    /// The scenario, its `[plan]` table included (format 1: without).
    pub scenario: serde_json::Value,
    /// The folder its relative terrain paths start from, made absolute.
    pub base_dir: Option<PathBuf>,
    /// The digests of the files the scenario read (format 3; `None`: an older format, which
    /// records none). Not a setting: a plan whose files changed is the same plan, and a
    /// resumed one refuses them ([`crate::inputs::check`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inputs: Option<Vec<InputDigest>>,
}

/// A setting in which two plans differ.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Difference {
    pub setting: &'static str,
    pub there: String,
    pub here: String,
}

impl Difference {
    /// "written by a plan with seed 3, this one has 4".
    pub fn reason(&self) -> String {
        if self.setting == "scenario" {
            return "written by a plan of another scenario".into();
        }
        format!(
            "written by a plan with {} {}, this one has {}",
            self.setting, self.there, self.here
        )
    }
}

/// `scenario` as JSON without its `[plan]` table (choices and origin do not enter the run).
pub(crate) fn run_scenario(scenario: &serde_json::Value) -> serde_json::Value {
    let mut value = scenario.clone();
    if let Some(table) = value.as_object_mut() {
        table.remove("plan");
    }
    value
}

/// The first place where two scenario values differ, as a field path (`nodes`,
/// `threats.radars[0].centre`, `the scenario` for the whole) and the two values, each in
/// JSON and cut to [`MAX_SHOWN`] characters (`absent` for a missing field).
fn first_difference(
    field: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> (String, String, String) {
    use serde_json::Value;
    let join = |key: &str| {
        if field.is_empty() {
            key.to_owned()
        } else {
            format!("{field}.{key}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for key in keys {
                match (x.get(key), y.get(key)) {
                    (Some(p), Some(q)) if p == q => {}
                    (Some(p), Some(q)) => return first_difference(&join(key), p, q),
                    (p, q) => return (join(key), shown(p), shown(q)),
                }
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            if let Some((k, (p, q))) = x.iter().zip(y).enumerate().find(|(_, (p, q))| p != q) {
                return first_difference(&format!("{field}[{k}]"), p, q);
            }
        }
        _ => {}
    }
    let field = if field.is_empty() {
        "the scenario".to_owned()
    } else {
        field.to_owned()
    };
    (field, shown(Some(a)), shown(Some(b)))
}

/// The most characters of a value [`first_difference`] shows.
const MAX_SHOWN: usize = 60;

/// A value in JSON, cut to [`MAX_SHOWN`] characters; `absent` for none.
fn shown(value: Option<&serde_json::Value>) -> String {
    let Some(value) = value else {
        return "absent".to_owned();
    };
    let text = value.to_string();
    if text.chars().count() > MAX_SHOWN {
        let cut: String = text.chars().take(MAX_SHOWN).collect();
        format!("{cut}...")
    } else {
        text
    }
}

/// `stop` with iterations counted as generations (`Iterations(k)` is `Generations(k + 1)`).
pub(crate) fn normalised(stop: &Termination) -> Termination {
    match stop {
        Termination::Iterations(k) => Termination::Generations(k.saturating_add(1)),
        Termination::AnyOf(list) => Termination::AnyOf(list.iter().map(normalised).collect()),
        other => other.clone(),
    }
}

/// A stopping rule in words: "501 generations", "20000 evaluations", "time 60 s", joined by
/// " or " for any of several.
pub fn describe_stop(stop: &Termination) -> String {
    match normalised(stop) {
        Termination::Generations(g) => format!("{g} generations"),
        Termination::Evaluations(e) => format!("{e} evaluations"),
        Termination::WallTime(d) => format!("time {} s", d.as_secs_f64()),
        Termination::AnyOf(list) => list
            .iter()
            .map(describe_stop)
            .collect::<Vec<_>>()
            .join(" or "),
        other => format!("{other:?}"),
    }
}

impl Recorded {
    /// The scenario of `scenario` as recorded.
    pub fn scenario_value(scenario: &Scenario) -> Result<serde_json::Value> {
        Ok(serde_json::to_value(scenario)?)
    }

    /// The first setting in which a checkpoint of `self` and the plan `here` differ, of those
    /// that decide the optimisation: scenario (without its `[plan]` table), algorithm,
    /// population, reserve, kernels, the algorithm's other parameters, stopping rule, seed.
    pub fn difference(&self, here: &Recorded) -> Option<Difference> {
        let differs = |setting, there: String, here: String| {
            Some(Difference {
                setting,
                there,
                here,
            })
        };
        let (there, mine) = (run_scenario(&self.scenario), run_scenario(&here.scenario));
        if there != mine {
            let (field, a, b) = first_difference("", &there, &mine);
            return differs(
                "scenario",
                format!("where {field} = {a}"),
                format!("{field} = {b}"),
            );
        }
        agree_algorithm(&self.algorithm, &here.algorithm)
            .or_else(|| {
                let (there, mine) = (normalised(&self.stop), normalised(&here.stop));
                (there != mine)
                    .then(|| differs("stopping rule", describe_stop(&there), describe_stop(&mine)))
                    .flatten()
            })
            .or_else(|| {
                (self.seed != here.seed)
                    .then(|| differs("seed", self.seed.to_string(), here.seed.to_string()))
                    .flatten()
            })
    }
}

/// The first setting in which two optimisers differ.
pub(crate) fn agree_algorithm(there: &Algorithm, here: &Algorithm) -> Option<Difference> {
    let differs = |setting, a: String, b: String| {
        Some(Difference {
            setting,
            there: a,
            here: b,
        })
    };
    let show_reserve = |r: Option<[usize; 2]>| match r {
        Some([f, i]) if f == i => f.to_string(),
        Some([f, i]) => format!("{f} feasible, {i} infeasible"),
        None => "none".into(),
    };
    let show_kernels = |k: Option<skyfront_moo::bbcmopso::Kernels>| match k {
        Some(skyfront_moo::bbcmopso::Kernels::Reference) => "reference".to_string(),
        Some(_) => "fast".to_string(),
        None => "none".to_string(),
    };
    if there.kind() != here.kind() {
        differs(
            "algorithm",
            there.kind().to_string(),
            here.kind().to_string(),
        )
    } else if there.population() != here.population() {
        differs(
            "population",
            there.population().to_string(),
            here.population().to_string(),
        )
    } else if there.reserve() != here.reserve() {
        differs(
            "reserve",
            show_reserve(there.reserve()),
            show_reserve(here.reserve()),
        )
    } else if there.kernels() != here.kernels() {
        differs(
            "kernels",
            show_kernels(there.kernels()),
            show_kernels(here.kernels()),
        )
    } else if there != here {
        let json = |a: &Algorithm| serde_json::to_string(a).unwrap_or_default();
        differs("algorithm parameters", json(there), json(here))
    } else {
        None
    }
}

/// The settings a format-1 checkpoint recorded: the plan's algorithm settings for its kind and
/// population, T iterations, the seed, the scenario without its `[plan]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct IdentityV1 {
    algorithm: AlgorithmKind,
    population: usize,
    iterations: usize,
    seed: u64,
    scenario: serde_json::Value,
}

impl From<IdentityV1> for Recorded {
    fn from(v1: IdentityV1) -> Self {
        Self {
            algorithm: Algorithm::of_kind(v1.algorithm, v1.population),
            stop: Termination::Generations(v1.iterations.saturating_add(1)),
            seed: v1.seed,
            choices: None,
            checkpoint_every: DEFAULT_CHECKPOINT_EVERY,
            scenario: v1.scenario,
            base_dir: None,
            inputs: None,
        }
    }
}

/// The convergence history: every generation's counters, and the feasible front's objectives
/// at the generations whose hypervolume is computed (no front copied otherwise).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct History {
    pub progress: Vec<Progress>,
    pub fronts: Vec<RecordedFront>,
}

#[derive(Serialize)]
struct BodyRef<'a> {
    settings: &'a Recorded,
    history: &'a History,
}

/// A plan checkpoint's body, whatever its format version.
pub(crate) struct Body {
    pub settings: Recorded,
    pub history: History,
}

#[derive(Deserialize)]
struct BodyV2 {
    settings: Recorded,
    history: History,
}

#[derive(Deserialize)]
struct BodyV1 {
    identity: IdentityV1,
    history: History,
}

/// FNV-1a, 64 bits (accidental corruption, not tampering).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A plan checkpoint: a header line `skyfront-plan-checkpoint 3 <body bytes> <FNV-1a 64>`,
/// the plan's JSON body (settings and history), then the optimiser's skyfront-moo checkpoint.
pub(crate) fn encode(settings: &Recorded, history: &History, run: &[u8]) -> Result<Vec<u8>> {
    let body = serde_json::to_vec(&BodyRef { settings, history })?;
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
    /// The format version (1 to [`PLAN_CHECKPOINT_VERSION`]).
    version: u32,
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
    if !(1..=PLAN_CHECKPOINT_VERSION).contains(&version) {
        return Err(format!(
            "format version {version}, this build reads versions 1 to {PLAN_CHECKPOINT_VERSION}"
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
        version,
        line_len: newline + 1,
        body_len,
        checksum,
    })
}

/// The plan body and the optimiser's checkpoint bytes of a plan checkpoint.
pub(crate) fn decode(bytes: &[u8]) -> std::result::Result<(Body, &[u8]), String> {
    let Header {
        version,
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
    let malformed = |e: serde_json::Error| format!("malformed body: {e}");
    let body = if version == 1 {
        let v1: BodyV1 = serde_json::from_slice(body).map_err(malformed)?;
        Body {
            settings: v1.identity.into(),
            history: v1.history,
        }
    } else {
        let v2: BodyV2 = serde_json::from_slice(body).map_err(malformed)?;
        if version >= 3 && v2.settings.inputs.is_none() {
            return Err(
                "malformed body: settings have no `inputs` (the digests of the scenario's files)"
                    .into(),
            );
        }
        Body {
            settings: v2.settings,
            history: v2.history,
        }
    };
    Ok((body, run))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A resumed plan given another scenario is told where the two differ (QA of 2026-12-25:
    /// "written by a plan with scenario , this one has ").
    #[test]
    fn the_first_difference_of_two_scenarios_is_named_with_both_values() {
        let a =
            json!({"name": "paper", "nodes": 5, "threats": {"radars": [{"centre": [1, 2, 0]}]}});
        let b =
            json!({"name": "paper", "nodes": 15, "threats": {"radars": [{"centre": [1, 2, 0]}]}});
        assert_eq!(
            first_difference("", &a, &b),
            ("nodes".into(), "5".into(), "15".into())
        );
        let c =
            json!({"name": "paper", "nodes": 5, "threats": {"radars": [{"centre": [1, 3, 0]}]}});
        assert_eq!(
            first_difference("", &a, &c),
            ("threats.radars[0].centre[1]".into(), "2".into(), "3".into())
        );
        let d = json!({"name": "paper", "threats": {"radars": [{"centre": [1, 2, 0]}]}});
        assert_eq!(
            first_difference("", &a, &d),
            ("nodes".into(), "5".into(), "absent".into())
        );
        let long = json!({"terrain": {"heights": vec![1.0; 100]}});
        let other = json!({"terrain": {"heights": vec![2.0; 99]}});
        let (field, there, _) = first_difference("", &long, &other);
        assert_eq!(field, "terrain.heights");
        assert!(
            there.ends_with("...") && there.chars().count() == MAX_SHOWN + 3,
            "{there}"
        );
        assert_eq!(first_difference("", &json!(1), &json!(2)).0, "the scenario");
    }
}
