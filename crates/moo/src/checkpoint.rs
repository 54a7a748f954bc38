//! Checkpoints: the whole state of a [`Run`](crate::Run) (optimiser, reserve sets, schedules,
//! random number generator, counters) in one file, so that a run stopped after `k` generations and resumed
//! gives the bit-identical result of an uninterrupted run.
//!
//! ## Format (version 1)
//!
//! A checkpoint is a one-line text header followed by a JSON body:
//!
//! ```text
//! skyfront-moo-checkpoint 1 <algorithm> <body length in bytes> <FNV-1a 64 of the body, 16 hex digits>
//! {"problem":{...},"run":{...},"rng":{...},"optimizer":{...}}
//! ```
//!
//! - `problem`: the problem's name, numbers of variables, objectives, inequality and equality
//!   constraints, equality tolerance and box; a resume on another problem is refused.
//! - `run`: the termination, generations completed, the last [`Progress`](crate::Progress), the wall time so far
//!   and the stop reason.
//! - `rng`: the generator's state as its serde implementation writes it (for
//!   `Xoshiro256PlusPlus`, `{"s":[u64; 4]}`).
//! - `optimizer`: the algorithm's state ([`Checkpointable`]), populations as
//!   [`crate::Population`] writes them.
//!
//! Every `f64` round-trips bit for bit: finite values are JSON numbers written and read with
//! shortest round-trip formatting (serde_json's `float_roundtrip`), `-0.0` and subnormals
//! included; infinities (crowding distances of boundary points) and NaN are the strings
//! `"inf"`, `"-inf"`, `"NaN"`.
//!
//! Reading checks, in order: the magic word, the format version, the algorithm, the body's
//! length (a truncated file) and checksum (a corrupted one), the JSON, the problem. Each
//! failure is one [`MooError::InvalidCheckpoint`](crate::MooError::InvalidCheckpoint)
//! saying what was found and what was expected. Files are written atomically ([`crate::write_atomically`]): a crash or `kill -9`
//! during a write leaves the previous checkpoint intact.
//!
//! ```
//! use rand::SeedableRng;
//! use rand_xoshiro::Xoshiro256PlusPlus;
//! use skyfront_moo::problems::{Bnh, BnhBox};
//! use skyfront_moo::{Nsga2, Nsga2Params, Run, Termination};
//!
//! let problem = Bnh::new(BnhBox::Standard)?;
//! let params = Nsga2Params { population_size: 20, ..Default::default() };
//! let new_run = || -> skyfront_moo::Result<_> {
//!     let rng = Xoshiro256PlusPlus::seed_from_u64(7);
//!     Run::new(Nsga2::new(params)?, rng, Termination::Iterations(30))
//! };
//! let uninterrupted = new_run()?.solve(&problem, &mut ())?;
//!
//! let mut first = new_run()?;
//! for _ in 0..12 {
//!     first.step(&problem)?;
//! }
//! let bytes = first.checkpoint()?; // or `first.save(path)`
//! let mut resumed = Run::<Nsga2, Xoshiro256PlusPlus>::resume(&bytes, &problem)?;
//! let result = resumed.solve(&problem, &mut ())?;
//! assert_eq!(result.front, uninterrupted.front);
//! assert_eq!(result.population, uninterrupted.population);
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```

// The problem's shape is the problem module's; it is re-exported here, where it was defined
// before (the run records it and the checkpoint writes it).
pub use crate::problem::ProblemShape;

#[cfg(feature = "serde")]
pub use with_serde::*;

#[cfg(feature = "serde")]
mod with_serde {
    use std::ops::ControlFlow;
    use std::path::{Path, PathBuf};

    use serde::Serialize;
    use serde::de::DeserializeOwned;

    use super::ProblemShape;
    use crate::algorithm::Optimizer;
    use crate::error::{MooError, Result, SourceError};
    use crate::files::write_bytes_atomically;
    use crate::problem::Problem;
    use crate::runner::{Observer, Run, RunCounters, RunState, RunView};

    /// The first word of every checkpoint.
    pub const MAGIC: &str = "skyfront-moo-checkpoint";

    /// The format version this build writes and reads.
    pub const FORMAT_VERSION: u32 = 1;

    /// An optimiser whose whole state serialises, so that a [`Run`] of it can be checkpointed.
    pub trait Checkpointable: Serialize + DeserializeOwned {
        /// The algorithm's name in checkpoint headers (its [`crate::Optimizer::name`]).
        const ALGORITHM: &'static str;
    }

    /// The header line of a checkpoint.
    #[derive(Debug, Clone, PartialEq, Eq)]
    pub struct CheckpointHeader {
        /// The format version.
        pub version: u32,
        /// The algorithm that wrote it ("nsga2", "bb-cmopso").
        pub algorithm: String,
        /// The body's length in bytes.
        pub body_len: usize,
        /// The FNV-1a 64 checksum of the body.
        pub checksum: u64,
    }

    impl CheckpointHeader {
        /// Reads the header of a checkpoint (to choose the optimiser type before
        /// [`Run::resume`]); checks the magic word and the version only.
        ///
        /// # Errors
        /// [`MooError::InvalidCheckpoint`].
        pub fn parse(bytes: &[u8]) -> Result<(Self, &[u8])> {
            let newline = bytes
                .iter()
                .take(256)
                .position(|&b| b == b'\n')
                .ok_or_else(|| {
                    MooError::invalid_checkpoint("not a skyfront-moo checkpoint (no header line)")
                })?;
            let line = std::str::from_utf8(&bytes[..newline]).map_err(|_| {
                MooError::invalid_checkpoint("not a skyfront-moo checkpoint (header is not text)")
            })?;
            let fields: Vec<&str> = line.split(' ').collect();
            if fields.first() != Some(&MAGIC) {
                return Err(MooError::invalid_checkpoint(
                    "not a skyfront-moo checkpoint (no magic word)",
                ));
            }
            let version: u32 = fields
                .get(1)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| MooError::invalid_checkpoint("header has no format version"))?;
            if version != FORMAT_VERSION {
                return Err(MooError::invalid_checkpoint(format!(
                    "format version {version}, this build reads version {FORMAT_VERSION}"
                )));
            }
            let [_, _, algorithm, body_len, checksum] = fields[..] else {
                return Err(MooError::invalid_checkpoint(format!(
                    "header has {} fields, expected 5",
                    fields.len()
                )));
            };
            let body_len = body_len.parse().map_err(|_| {
                MooError::invalid_checkpoint(format!(
                    "header body length {body_len:?} is not a number"
                ))
            })?;
            let checksum = u64::from_str_radix(checksum, 16).map_err(|_| {
                MooError::invalid_checkpoint(format!(
                    "header checksum {checksum:?} is not hexadecimal"
                ))
            })?;
            Ok((
                Self {
                    version,
                    algorithm: algorithm.to_owned(),
                    body_len,
                    checksum,
                },
                &bytes[newline + 1..],
            ))
        }

        /// Reads the header of the checkpoint file at `path`.
        ///
        /// # Errors
        /// [`MooError::Io`] or [`MooError::InvalidCheckpoint`].
        pub fn read(path: &Path) -> Result<Self> {
            let bytes = read(path)?;
            Self::parse(&bytes).map(|(header, _)| header)
        }
    }

    /// FNV-1a, 64 bits: detects accidental corruption (not tampering).
    fn fnv1a64(bytes: &[u8]) -> u64 {
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in bytes {
            hash ^= u64::from(b);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
        hash
    }

    #[derive(serde::Serialize)]
    struct BodyRef<'a, O: ?Sized, R: ?Sized> {
        problem: &'a ProblemShape,
        run: RunCounters,
        rng: &'a R,
        optimizer: &'a O,
    }

    #[derive(serde::Deserialize)]
    #[serde(bound(deserialize = "O: DeserializeOwned, R: DeserializeOwned"))]
    struct Body<O, R> {
        problem: ProblemShape,
        run: RunCounters,
        rng: R,
        optimizer: O,
    }

    fn encode<O, R>(optimizer: &O, rng: &R, state: &RunState) -> Result<Vec<u8>>
    where
        O: Checkpointable,
        R: Serialize + ?Sized,
    {
        let problem = state.shape().ok_or_else(|| {
            MooError::invalid_checkpoint("nothing to checkpoint before the first ask or step")
        })?;
        let body = BodyRef {
            problem,
            run: state.counters(),
            rng,
            optimizer,
        };
        let json = serde_json::to_vec(&body)
            .map_err(|e| MooError::invalid_checkpoint(format!("cannot serialise: {e}")))?;
        let mut bytes = format!(
            "{MAGIC} {FORMAT_VERSION} {} {} {:016x}\n",
            O::ALGORITHM,
            json.len(),
            fnv1a64(&json)
        )
        .into_bytes();
        bytes.extend_from_slice(&json);
        Ok(bytes)
    }

    /// The bytes of the checkpoint file `path`, refused before any byte is read when it is not
    /// a regular file (`/dev/zero`, a FIFO, a folder).
    fn read(path: &Path) -> Result<Vec<u8>> {
        use std::io::Read as _;
        let io = |e| MooError::Io {
            action: "read",
            path: path.to_owned(),
            source: SourceError::new(e),
        };
        let not_regular =
            || MooError::invalid_checkpoint(format!("{} is not a regular file", path.display()));
        if !std::fs::metadata(path).map_err(io)?.is_file() {
            return Err(not_regular());
        }
        let file = std::fs::File::open(path).map_err(io)?;
        let metadata = file.metadata().map_err(io)?;
        if !metadata.is_file() {
            return Err(not_regular());
        }
        let mut bytes = Vec::new();
        // At most the size it had when opened.
        file.take(metadata.len())
            .read_to_end(&mut bytes)
            .map_err(io)?;
        Ok(bytes)
    }

    /// Checks, before a run, that the checkpoints of a run of `algorithm` on the problem
    /// called `problem` may be written to `path` (atomically, by a temporary sibling and a
    /// rename, which would replace whatever `path` is):
    ///
    /// - a symbolic link, a folder, a FIFO or a device is never replaced, nor any of the
    ///   `protected` files (a scenario, its terrain);
    /// - an existing regular file is replaced only when it is a checkpoint of `algorithm` on
    ///   `problem` (its header and recorded problem name say so), or when `overwrite` is set;
    /// - a missing file needs its folder to exist and accept new files.
    ///
    /// # Errors
    /// [`MooError::CheckpointTarget`] naming the path and the reason.
    pub fn check_checkpoint_target(
        path: &Path,
        algorithm: &str,
        problem: &str,
        overwrite: bool,
        protected: &[&Path],
    ) -> Result<()> {
        use std::io::Read as _;
        let refused = |reason: String| MooError::CheckpointTarget {
            path: path.to_owned(),
            reason,
        };
        if path.file_name().is_none() {
            return Err(refused("is not a file path".to_owned()));
        }
        for &file in protected {
            if same_file(path, file) {
                return Err(refused(format!(
                    "is {}, which a checkpoint would replace; give another path",
                    file.display()
                )));
            }
        }
        let metadata = match std::fs::symlink_metadata(path) {
            Ok(metadata) => metadata,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let folder = match path.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                if !folder.is_dir() {
                    return Err(refused(format!(
                        "cannot be created: the folder {} does not exist",
                        folder.display()
                    )));
                }
                let probe = folder.join(format!(".skyfront-probe-{}", std::process::id()));
                std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&probe)
                    .map_err(|e| {
                        refused(format!(
                            "cannot be created: the folder {} refuses new files ({e})",
                            folder.display()
                        ))
                    })?;
                std::fs::remove_file(&probe).ok();
                return Ok(());
            }
            Err(e) => return Err(refused(format!("cannot be inspected ({e})"))),
        };
        if metadata.file_type().is_symlink() {
            return Err(refused(
                "is a symbolic link, which a checkpoint would replace by a file; give the file \
                 it names or another path"
                    .to_owned(),
            ));
        }
        if !metadata.is_file() {
            return Err(refused(
                "exists and is not a regular file (a folder, a FIFO or a device); give another \
                 path"
                    .to_owned(),
            ));
        }
        if overwrite {
            return Ok(());
        }
        let not_ours = |why: &str| {
            refused(format!(
                "exists and {why}; it is not replaced (give another path, or ask to overwrite \
                 it)"
            ))
        };
        let io = |e: std::io::Error| refused(format!("cannot be read ({e})"));
        let mut head = Vec::new();
        std::fs::File::open(path)
            .map_err(io)?
            .take(256)
            .read_to_end(&mut head)
            .map_err(io)?;
        let header = match CheckpointHeader::parse(&head) {
            Ok((header, _)) => header,
            Err(_) => return Err(not_ours("is not a skyfront-moo checkpoint")),
        };
        if header.algorithm != algorithm {
            return Err(not_ours(&format!(
                "is a checkpoint of {}, not {algorithm}",
                header.algorithm
            )));
        }
        let bytes = read(path)?;
        let recorded = CheckpointHeader::parse(&bytes)
            .ok()
            .and_then(|(_, body)| serde_json::from_slice::<serde_json::Value>(body).ok())
            .and_then(|body| body["problem"]["name"].as_str().map(str::to_owned));
        match recorded {
            Some(name) if name == problem => Ok(()),
            Some(name) => Err(not_ours(&format!(
                "is a checkpoint of the problem {name:?}, not {problem:?}"
            ))),
            None => Err(not_ours(
                "is not a whole checkpoint (its body does not read)",
            )),
        }
    }

    /// Whether `a` and `b` name the same existing file (links resolved).
    fn same_file(a: &Path, b: &Path) -> bool {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        }
    }

    fn save_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
        write_bytes_atomically(path, bytes).map_err(|e| MooError::Io {
            action: "write",
            path: path.to_owned(),
            source: SourceError::new(e),
        })
    }

    /// Checks the optimiser's population and pending batch read from a checkpoint against the
    /// problem's shape (each optimiser checks its own state's consistency when it is read).
    fn check_populations<P, R, O>(optimizer: &O, shape: &ProblemShape) -> Result<()>
    where
        P: Problem + ?Sized,
        R: rand::Rng + ?Sized,
        O: Optimizer<P, R>,
    {
        let population = optimizer.population();
        let counts = (
            population.num_variables(),
            population.num_objectives(),
            population.num_constraints(),
        );
        let expected = (
            shape.variables,
            shape.objectives,
            shape.inequality_constraints + shape.equality_constraints,
        );
        if !population.is_empty() && counts != expected {
            return Err(MooError::invalid_checkpoint(format!(
                "the population has (variables, objectives, constraints) = {counts:?}, the problem {expected:?}"
            )));
        }
        if let Some(batch) = optimizer.pending_batch()
            && batch.num_variables() != shape.variables
        {
            return Err(MooError::invalid_checkpoint(format!(
                "the pending batch has {} variables, the problem {}",
                batch.num_variables(),
                shape.variables
            )));
        }
        Ok(())
    }

    impl<O, R> Run<O, R>
    where
        O: Checkpointable,
        R: rand::Rng + Serialize + DeserializeOwned,
    {
        /// The run's state as checkpoint bytes (format above).
        ///
        /// # Errors
        /// [`MooError::InvalidCheckpoint`] before the first ask or step.
        pub fn checkpoint(&self) -> Result<Vec<u8>> {
            encode(&self.optimizer, &self.rng, &self.state)
        }

        /// Writes the checkpoint to `path` atomically.
        ///
        /// # Errors
        /// As [`Run::checkpoint`], and [`MooError::Io`].
        pub fn save(&self, path: &Path) -> Result<()> {
            save_bytes(path, &self.checkpoint()?)
        }

        /// The run a checkpoint holds, to go on with on `problem`; its termination is the one
        /// it was started with, its wall time goes on from the time recorded.
        ///
        /// # Errors
        /// [`MooError::InvalidCheckpoint`] for a file that is not a checkpoint, is truncated or
        /// corrupted, of another format version, algorithm or problem, or holds an
        /// inconsistent state.
        pub fn resume<P: Problem + ?Sized>(bytes: &[u8], problem: &P) -> Result<Self>
        where
            O: Optimizer<P, R>,
        {
            let (header, body) = CheckpointHeader::parse(bytes)?;
            if header.algorithm != O::ALGORITHM {
                return Err(MooError::invalid_checkpoint(format!(
                    "written by {}, cannot resume {}",
                    header.algorithm,
                    O::ALGORITHM
                )));
            }
            if body.len() < header.body_len {
                return Err(MooError::invalid_checkpoint(format!(
                    "truncated: {} of {} body bytes",
                    body.len(),
                    header.body_len
                )));
            }
            if body.len() > header.body_len {
                return Err(MooError::invalid_checkpoint(format!(
                    "{} bytes after the end of the body",
                    body.len() - header.body_len
                )));
            }
            let checksum = fnv1a64(body);
            if checksum != header.checksum {
                return Err(MooError::invalid_checkpoint(format!(
                    "corrupted: checksum {checksum:016x}, header says {:016x}",
                    header.checksum
                )));
            }
            let body: Body<O, R> = serde_json::from_slice(body)
                .map_err(|e| MooError::invalid_checkpoint(format!("malformed body: {e}")))?;
            if let Some(reason) = body.problem.difference(&ProblemShape::of(problem)) {
                return Err(MooError::invalid_checkpoint(format!(
                    "another problem: {reason}"
                )));
            }
            let here = ProblemShape::of(problem);
            check_populations(&body.optimizer, &here)?;
            let state = RunState::restore(body.run, body.problem)
                .map_err(|e| MooError::invalid_checkpoint(format!("termination: {e}")))?;
            // Counts past the run's own limits cannot come from a run (a crafted or re-signed
            // body: a generation of u64::MAX overflowed the next generation's count).
            let evaluations = body.optimizer.evaluations();
            if let Some(allowed) = state.termination().max_evaluations()
                && evaluations > allowed
            {
                return Err(MooError::invalid_checkpoint(format!(
                    "{evaluations} evaluations recorded, past the run's limit of {allowed}"
                )));
            }
            let generation = state.generation();
            let most = state
                .termination()
                .max_generations()
                .unwrap_or(usize::MAX / 2);
            if generation > most {
                return Err(MooError::invalid_checkpoint(format!(
                    "generation {generation} recorded, past the run's limit of {most}"
                )));
            }
            Ok(Self {
                optimizer: body.optimizer,
                rng: body.rng,
                state,
            })
        }

        /// [`Run::resume`] from the file at `path`.
        ///
        /// # Errors
        /// [`MooError::Io`], or as [`Run::resume`].
        pub fn load<P: Problem + ?Sized>(path: &Path, problem: &P) -> Result<Self>
        where
            O: Optimizer<P, R>,
        {
            Self::resume(&read(path)?, problem)
        }
    }

    impl<O: Checkpointable, R: Serialize + ?Sized> RunView<'_, O, R> {
        /// The run's state as checkpoint bytes, from inside an observer.
        ///
        /// # Errors
        /// As [`Run::checkpoint`].
        pub fn checkpoint(&self) -> Result<Vec<u8>> {
            encode(self.optimizer(), self.rng(), self.state())
        }

        /// Writes the checkpoint to `path` atomically.
        ///
        /// # Errors
        /// As [`Run::save`].
        pub fn save(&self, path: &Path) -> Result<()> {
            save_bytes(path, &self.checkpoint()?)
        }
    }

    /// An observer that writes a checkpoint every `every` iterations (after generations
    /// `every + 1`, `2 every + 1`, ...) and after the last generation, atomically.
    #[derive(Debug, Clone)]
    pub struct CheckpointEvery {
        path: PathBuf,
        every: usize,
        written: usize,
    }

    impl CheckpointEvery {
        /// Checkpoints to `path` every `every` iterations.
        ///
        /// # Errors
        /// [`MooError::InvalidParameter`] when `every` is 0.
        pub fn new(path: impl Into<PathBuf>, every: usize) -> Result<Self> {
            if every == 0 {
                return Err(MooError::InvalidParameter {
                    name: "checkpoint_every",
                    reason: "must be at least 1".to_owned(),
                });
            }
            Ok(Self {
                path: path.into(),
                every,
                written: 0,
            })
        }

        /// The file written.
        pub fn path(&self) -> &Path {
            &self.path
        }

        /// Checkpoints written so far.
        pub fn written(&self) -> usize {
            self.written
        }
    }

    impl<O: Checkpointable, R: Serialize + ?Sized> Observer<O, R> for CheckpointEvery {
        fn observe(&mut self, run: &RunView<'_, O, R>) -> Result<ControlFlow<()>> {
            let iteration = run.progress().generation - 1;
            if (iteration > 0 && iteration.is_multiple_of(self.every)) || run.is_last() {
                run.save(&self.path)?;
                self.written += 1;
            }
            Ok(ControlFlow::Continue(()))
        }
    }
}
