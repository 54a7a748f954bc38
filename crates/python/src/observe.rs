//! Watching a run from Python: `callback=`, `save_history=` and `verbose=` of `minimize`, and
//! `checkpoint=`, all one [`skyfront_moo::Observer`] ([`PyObserver`]), the observer of the
//! Rust API, called after the initial population and after every generation.

use std::ops::ControlFlow;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use skyfront_moo::bbcmopso::BbCmopso;
use skyfront_moo::{CheckpointEvery, MooError, Nsga2, Observer, Optimizer, Population, RunView};

use crate::convert;
use crate::interrupt::Stop;
use crate::problem::Shape;

/// What the Python side of an observer reads from an optimiser: its population, its front and
/// its own sets.
pub(crate) trait Sets {
    /// The optimiser's name.
    const NAME: &'static str;
    /// The current population.
    fn current(&self) -> &Population;
    /// The feasible non-dominated set found so far.
    fn front(&self) -> Population;
    /// The optimiser's own sets, as a dict of `Population` objects and arrays.
    fn sets<'py>(&self, py: Python<'py>, inequalities: usize) -> PyResult<Bound<'py, PyDict>>;
}

impl Sets for Nsga2 {
    const NAME: &'static str = "nsga2";
    fn current(&self) -> &Population {
        Optimizer::<Shape, crate::optimize::Rng>::population(self)
    }
    fn front(&self) -> Population {
        Optimizer::<Shape, crate::optimize::Rng>::feasible_front(self)
    }
    fn sets<'py>(&self, py: Python<'py>, _: usize) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        let ranks: Vec<f64> = self.ranks().iter().map(|&r| r as f64).collect();
        dict.set_item("rank", convert::vector(py, ranks))?;
        dict.set_item(
            "crowding",
            convert::vector(py, self.crowding_distances().to_vec()),
        )?;
        Ok(dict)
    }
}

impl Sets for BbCmopso {
    const NAME: &'static str = "bb-cmopso";
    fn current(&self) -> &Population {
        Optimizer::<Shape, crate::optimize::Rng>::population(self)
    }
    fn front(&self) -> Population {
        Optimizer::<Shape, crate::optimize::Rng>::feasible_front(self)
    }
    fn sets<'py>(&self, py: Python<'py>, inequalities: usize) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, set) in [
            ("feasible_reserve", self.feasible_reserve()),
            ("infeasible_reserve", self.infeasible_reserve()),
            ("personal_bests", self.personal_bests()),
        ] {
            if let Some(set) = set {
                dict.set_item(name, population(py, set, inequalities)?)?;
            }
        }
        Ok(dict)
    }
}

/// `population` as a `skyfront.Population` (its constraint columns are the `inequalities`,
/// then the equalities).
pub(crate) fn population<'py>(
    py: Python<'py>,
    population: &Population,
    inequalities: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let (n, constraints) = (population.len(), population.num_constraints());
    let inequalities = inequalities.min(constraints);
    let (g, h) = convert::split_columns(population.all_constraints(), constraints, inequalities);
    let class = py.import("skyfront._state")?.getattr("Population")?;
    class.call1((
        convert::matrix(
            py,
            population.all_variables().to_vec(),
            n,
            population.num_variables(),
        )?,
        convert::matrix(
            py,
            population.all_objectives().to_vec(),
            n,
            population.num_objectives(),
        )?,
        convert::matrix(py, g, n, inequalities)?,
        convert::matrix(py, h, n, constraints - inequalities)?,
        convert::vector(py, population.violations().to_vec()),
    ))
}

/// A `skyfront.State` of the run `view` shows.
fn state<'py, O: Sets, R>(
    py: Python<'py>,
    view: &RunView<'_, O, R>,
    inequalities: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let optimizer = view.optimizer();
    let progress = view.progress();
    let front = optimizer.front();
    let class = py.import("skyfront._state")?.getattr("State")?;
    class.call1((
        progress.generation,
        progress.evaluations,
        progress.elapsed.as_secs_f64(),
        O::NAME,
        population(py, optimizer.current(), inequalities)?,
        population(py, &front, inequalities)?,
        front.len(),
        progress.feasible_count,
        progress.min_violation,
        view.tolerance().last_delta(),
        optimizer.sets(py, inequalities)?,
    ))
}

/// The observer of `minimize`: the callback, the history, the progress table, the checkpoint
/// file. Python is called with the GIL attached (the run may be on a helper thread); the first
/// exception stops the run and is kept for the caller to raise ([`PyObserver::take_error`]).
#[derive(Debug)]
pub(crate) struct PyObserver {
    callback: Option<Py<PyAny>>,
    history: Option<Py<PyList>>,
    verbose: bool,
    checkpoint: Option<CheckpointEvery>,
    /// The generation whose checkpoint the file holds (written by this observer).
    saved: Option<usize>,
    /// Whether to keep the last generation's checkpoint in memory when the file is older (a
    /// Python problem: an interrupt raised in its evaluation comes mid-generation, after the
    /// observer's last look; see [`PyObserver::write_last`]).
    keep_last: bool,
    /// That checkpoint, when the file does not hold it.
    last: Option<Vec<u8>>,
    inequalities: usize,
    error: Option<PyErr>,
}

impl PyObserver {
    /// An observer calling `callback` (if any), recording the history when `history`, printing
    /// a line per generation when `verbose`, checkpointing with `checkpoint` (keeping the
    /// last generation's checkpoint in memory with `keep_last`, for [`PyObserver::write_last`]).
    pub(crate) fn new(
        py: Python<'_>,
        callback: Option<Py<PyAny>>,
        history: bool,
        verbose: bool,
        checkpoint: Option<CheckpointEvery>,
        keep_last: bool,
        inequalities: usize,
    ) -> Self {
        Self {
            callback,
            history: history.then(|| PyList::empty(py).unbind()),
            verbose,
            checkpoint,
            saved: None,
            keep_last,
            last: None,
            inequalities,
            error: None,
        }
    }

    /// Writes the checkpoint of the generation `view` shows unless the file holds it already
    /// (the final checkpoint of an interrupted run).
    fn save_final<O: skyfront_moo::Checkpointable, R: serde::Serialize>(
        &mut self,
        view: &RunView<'_, O, R>,
    ) -> skyfront_moo::Result<()> {
        let generation = view.progress().generation;
        if let Some(checkpoint) = &self.checkpoint
            && self.saved != Some(generation)
        {
            view.save(checkpoint.path())?;
            self.saved = Some(generation);
            self.last = None;
        }
        Ok(())
    }

    /// Writes the last completed generation's checkpoint kept in memory, if the file does not
    /// hold it (a Python problem's run interrupted during an evaluation).
    ///
    /// # Errors
    /// An `OSError` naming `checkpoint` when the file cannot be written.
    pub(crate) fn write_last(&mut self) -> PyResult<()> {
        if let (Some(checkpoint), Some(bytes)) = (&self.checkpoint, self.last.take()) {
            skyfront_moo::write_bytes_atomically(checkpoint.path(), &bytes)
                .map_err(|e| crate::error::io("checkpoint", checkpoint.path(), &e))?;
        }
        Ok(())
    }

    /// The exception the callback raised, if any.
    pub(crate) fn take_error(&mut self) -> Option<PyErr> {
        self.error.take()
    }

    /// The history recorded (`None` without `save_history`).
    pub(crate) fn history(&self, py: Python<'_>) -> Option<Py<PyList>> {
        self.history.as_ref().map(|h| h.clone_ref(py))
    }

    fn python<O: Sets, R>(&self, py: Python<'_>, view: &RunView<'_, O, R>) -> PyResult<bool> {
        let progress = view.progress();
        if self.verbose {
            let print = py.import("builtins")?.getattr("print")?;
            if progress.generation == 1 {
                let rule = "=".repeat(78);
                print.call1((rule.clone(),))?;
                print.call1((format!(
                    "{:>6} | {:>8} | {:>7} | {:>6} | {:>13} | {:>13} | {:>8}",
                    "n_gen", "n_eval", "n_front", "n_feas", "cv_min", "delta", "time"
                ),))?;
                print.call1((rule,))?;
            }
            // No violation is 0 (not -0.000000E0 for a negative zero).
            let cv = progress.min_violation.map_or_else(
                || "-".to_owned(),
                |v| {
                    if v == 0.0 {
                        "0".to_owned()
                    } else {
                        format!("{v:.6E}")
                    }
                },
            );
            let delta = view
                .tolerance()
                .last_delta()
                .map_or_else(|| "-".to_owned(), |v| format!("{v:.6E}"));
            print.call1((format!(
                "{:>6} | {:>8} | {:>7} | {:>6} | {:>13} | {:>13} | {:>7.3}s",
                progress.generation,
                progress.evaluations,
                progress.front_len,
                progress.feasible_count,
                cv,
                delta,
                progress.elapsed.as_secs_f64()
            ),))?;
        }
        if self.callback.is_none() && self.history.is_none() {
            return Ok(false);
        }
        let snapshot = state(py, view, self.inequalities)?;
        if let Some(history) = &self.history {
            history.bind(py).append(&snapshot)?;
        }
        let mut stop = false;
        if let Some(callback) = &self.callback {
            // A pymoo `Callback` is callable (its `__call__` runs `notify`); returning False
            // (Python's or NumPy's `numpy.False_`) stops the run (anything else, None, 0 and
            // empty containers included, goes on).
            let returned = callback.bind(py).call1((snapshot,))?;
            stop = is_bool(&returned)? && !returned.is_truthy()?;
        }
        Ok(stop)
    }
}

impl<O: Sets + skyfront_moo::Checkpointable, R: serde::Serialize> Observer<O, R> for PyObserver {
    fn observe(&mut self, view: &RunView<'_, O, R>) -> skyfront_moo::Result<ControlFlow<()>> {
        if let Some(checkpoint) = &mut self.checkpoint {
            let before = checkpoint.written();
            // A checkpoint observer never stops the run.
            let _ = checkpoint.observe(view)?;
            if checkpoint.written() > before {
                self.saved = Some(view.progress().generation);
                self.last = None;
            } else if self.keep_last {
                self.last = Some(view.checkpoint()?);
            }
        }
        if !self.verbose && self.callback.is_none() && self.history.is_none() {
            return Ok(ControlFlow::Continue(()));
        }
        match Python::attach(|py| self.python(py, view)) {
            Ok(false) => Ok(ControlFlow::Continue(())),
            Ok(true) => Ok(ControlFlow::Break(())),
            Err(mut e) => {
                // A callback interrupted (Ctrl-C, or KeyboardInterrupt raised): the generation
                // it saw is complete, and is checkpointed for resume=.
                if Python::attach(|py| {
                    e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
                }) && let Err(io) = self.save_final(view)
                {
                    let interrupt = e;
                    e = Python::attach(|py| {
                        let io = crate::error::moo(io);
                        io.set_cause(py, Some(interrupt));
                        io
                    });
                }
                self.error = Some(e);
                Err(MooError::evaluation_message("the callback raised"))
            }
        }
    }
}

/// [`PyObserver`] under a [`Stop`] flag (a run on a Rust problem that Ctrl-C stops): once the
/// flag is raised, the run stops after the generation it is in, and that generation is
/// checkpointed (when `checkpoint=` is given) before `KeyboardInterrupt` is raised, so that
/// `resume=` goes on from it.
#[derive(Debug)]
pub(crate) struct Stopping<'a, 'b> {
    /// The flag.
    pub(crate) stop: Stop<'a>,
    /// The observer of the run.
    pub(crate) observer: &'b mut PyObserver,
}

impl<O: Sets + skyfront_moo::Checkpointable, R: serde::Serialize> Observer<O, R>
    for Stopping<'_, '_>
{
    fn observe(&mut self, view: &RunView<'_, O, R>) -> skyfront_moo::Result<ControlFlow<()>> {
        let flow = self.observer.observe(view)?;
        // Read once: the generation checkpointed is the one the run stops after.
        if self.stop.requested() {
            self.observer.save_final(view)?;
            return Ok(ControlFlow::Break(()));
        }
        Ok(flow)
    }
}

/// Whether `value` is a Python `bool` or a NumPy one (`numpy.bool_`, `numpy.bool`).
fn is_bool(value: &Bound<'_, PyAny>) -> PyResult<bool> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Ok(true);
    }
    let name = value.get_type().fully_qualified_name()?;
    let name: String = name.extract()?;
    Ok(name == "numpy.bool" || name == "numpy.bool_")
}
