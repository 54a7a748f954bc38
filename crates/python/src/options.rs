//! The arguments of `minimize` and `Optimizer`, checked one by one: every error names the
//! argument (`population: ...`), as a `ValueError` for a bad value and a `TypeError` for a
//! value of the wrong type.

use std::time::Duration;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Value};
use skyfront_moo::bbcmopso::{BbCmopsoParams, Kernels};
use skyfront_moo::{AlgorithmKind, Nsga2Params, Termination, Tolerance};

use crate::error;

/// An argument whose default is not expressible in a signature: absent, or given (`None`
/// included, which then means something else than absent: `seed=None` draws a seed).
#[derive(Debug)]
pub(crate) enum Arg {
    /// Not passed.
    Absent,
    /// Passed, possibly as `None`.
    Given(Py<PyAny>),
}

impl<'a, 'py> FromPyObject<'a, 'py> for Arg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Ok(Arg::Given(obj.to_owned().unbind()))
    }
}

/// A `TypeError` naming `name`: "NAME: expected EXPECTED, got TYPE" (`None` for None).
pub(crate) fn type_error(name: &str, expected: &str, value: &Bound<'_, PyAny>) -> PyErr {
    let type_name = if value.is_none() {
        "None".to_owned()
    } else {
        value
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".to_owned())
    };
    PyTypeError::new_err(format!("{name}: expected {expected}, got {type_name}"))
}

/// A path argument `name` (`str`, `bytes` or `os.PathLike`); anything else is a `TypeError`
/// naming it (PyO3's own message does not).
pub(crate) fn path(value: &Bound<'_, PyAny>, name: &str) -> PyResult<std::path::PathBuf> {
    value
        .extract::<std::path::PathBuf>()
        .map_err(|_| type_error(name, "a path (str, bytes or os.PathLike)", value))
}

/// An optional path argument `name` ([`path`]); absent or `None`: `None`.
pub(crate) fn optional_path(
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
) -> PyResult<Option<std::path::PathBuf>> {
    match value {
        Some(value) if !value.is_none() => path(value, name).map(Some),
        _ => Ok(None),
    }
}

/// A bool argument `name`: Python's `True`/`False` or NumPy's (`numpy.bool_`); anything
/// else (`1`, `"yes"`, `None`) is a `TypeError` naming it.
pub(crate) fn boolean(value: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if value.is_instance_of::<PyBool>() {
        return value.extract();
    }
    let type_name: String = value.get_type().fully_qualified_name()?.extract()?;
    if type_name == "numpy.bool" || type_name == "numpy.bool_" {
        return value.is_truthy();
    }
    Err(type_error(name, "a bool", value))
}

/// [`boolean`], `default` when absent (`None` is a `TypeError` as any other non-bool).
pub(crate) fn flag(py: Python<'_>, value: &Arg, name: &str, default: bool) -> PyResult<bool> {
    match value {
        Arg::Absent => Ok(default),
        Arg::Given(v) => boolean(v.bind(py), name),
    }
}

/// The `kernels` argument: `"fast"` (default, when absent) or `"reference"`, case ignored;
/// anything but a string (`None` included) is a `TypeError`.
pub(crate) fn kernels(py: Python<'_>, value: &Arg) -> PyResult<Kernels> {
    let Arg::Given(value) = value else {
        return Ok(Kernels::Fast);
    };
    let value = value.bind(py);
    if !value.is_instance_of::<PyString>() {
        return Err(type_error("kernels", "'fast' or 'reference'", value));
    }
    let text: String = value.extract()?;
    text.to_ascii_lowercase()
        .parse()
        .map_err(|e: skyfront_moo::MooError| error::value(format!("kernels: {e}")))
}

/// A non-negative integer argument `name` (a Python or NumPy integer; not a bool or a float),
/// at least `min`.
pub(crate) fn integer(value: &Bound<'_, PyAny>, name: &str, min: u64) -> PyResult<u64> {
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyFloat>() {
        return Err(type_error(name, "an integer", value));
    }
    let index = value
        .call_method0("__index__")
        .map_err(|_| type_error(name, "an integer", value))?;
    let big: i128 = index
        .extract()
        .map_err(|_| error::value(format!("{name}: {index} is out of range")))?;
    if big < i128::from(min) {
        return Err(error::value(format!(
            "{name}: must be at least {min}, got {big}"
        )));
    }
    u64::try_from(big).map_err(|_| error::value(format!("{name}: {big} is too large")))
}

/// [`integer`] as a `usize` in `min..=max`: past `max`, "NAME: N exceeds the limit of MAX
/// (docs/limits.md)" (the limits of the command line). `None` is a `TypeError` like any
/// other non-integer.
pub(crate) fn count(value: &Bound<'_, PyAny>, name: &str, min: u64, max: usize) -> PyResult<usize> {
    let n = integer(value, name, min)?;
    match usize::try_from(n) {
        Ok(n) if n <= max => Ok(n),
        _ => Err(error::value(format!(
            "{name}: {n} exceeds the limit of {max} (docs/limits.md)"
        ))),
    }
}

/// [`count`], `None` when absent or `None`.
pub(crate) fn size(
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
    min: u64,
    max: usize,
) -> PyResult<Option<usize>> {
    value
        .filter(|v| !v.is_none())
        .map(|v| count(v, name, min, max))
        .transpose()
}

/// The largest population and reserve capacity (`skyfront optimize --population`'s limit).
pub(crate) const MAX_POPULATION: usize = skyfront_moo::MAX_POPULATION;
/// The largest number of generations (`--generations`' limit).
pub(crate) const MAX_GENERATIONS: usize = skyfront_moo::benchmark::MAX_RUNS;
/// The largest evaluation budget (`--evaluations`' limit).
pub(crate) const MAX_EVALUATIONS: usize = skyfront_moo::benchmark::MAX_EVALUATIONS;
const _: () = assert!(MAX_GENERATIONS == skyfront_mission::MAX_GENERATIONS);
const _: () = assert!(MAX_POPULATION == skyfront_mission::MAX_POPULATION);

/// The seed: 1 when absent, a fresh one (Python's `secrets.randbits(32)`) for `None`.
/// Returns the seed and whether it was drawn.
pub(crate) fn seed(py: Python<'_>, value: &Arg) -> PyResult<u64> {
    match value {
        Arg::Absent => Ok(1),
        Arg::Given(object) => {
            let object = object.bind(py);
            if object.is_none() {
                py.import("secrets")?
                    .call_method1("randbits", (32,))?
                    .extract()
            } else {
                integer(object, "seed", 0)
            }
        }
    }
}

/// The optimiser called `name`, case and punctuation ignored: "nsga2", "NSGA2", "nsga-ii",
/// "NSGA-II" and "bb-cmopso", "BB-CMOPSO", "bbcmopso".
pub(crate) fn algorithm_kind(name: &Bound<'_, PyAny>) -> PyResult<AlgorithmKind> {
    let text: String = name
        .extract()
        .map_err(|_| type_error("algorithm", "a name", name))?;
    let key: String = text
        .chars()
        .filter(char::is_ascii_alphanumeric)
        .collect::<String>()
        .to_ascii_lowercase();
    match key.as_str() {
        "nsga2" | "nsgaii" => Ok(AlgorithmKind::Nsga2),
        "bbcmopso" => Ok(AlgorithmKind::BbCmopso),
        _ => Err(error::value(format!(
            "algorithm: unknown optimiser {text:?}, expected \"bb-cmopso\" or \"nsga2\" (case \
             and punctuation are ignored: \"NSGA2\", \"nsga-ii\", \"BB-CMOPSO\")"
        ))),
    }
}

/// A wall time: seconds (a positive number) or `"hh:mm:ss"` (also `"mm:ss"`, `"ss"`,
/// pymoo's format).
pub(crate) fn wall_time(value: &Bound<'_, PyAny>) -> PyResult<Duration> {
    let seconds = if let Ok(text) = value.extract::<String>() {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() > 3 || parts.iter().any(|p| p.trim().is_empty()) {
            return Err(error::value(format!(
                "time: {text:?} is not \"hh:mm:ss\" or a number of seconds"
            )));
        }
        let mut total = 0.0;
        for part in &parts {
            let v: f64 = part.trim().parse().map_err(|_| {
                error::value(format!(
                    "time: {text:?} is not \"hh:mm:ss\" or a number of seconds"
                ))
            })?;
            if !(v.is_finite() && v >= 0.0) {
                return Err(error::value(format!(
                    "time: {text:?} has a negative or non-finite field"
                )));
            }
            total = total * 60.0 + v;
        }
        total
    } else if value.is_instance_of::<PyBool>() {
        return Err(type_error("time", "seconds or \"hh:mm:ss\"", value));
    } else {
        value
            .extract::<f64>()
            .map_err(|_| type_error("time", "seconds or \"hh:mm:ss\"", value))?
    };
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(error::value(format!(
            "time: must be a positive number of seconds, got {seconds}"
        )));
    }
    Duration::try_from_secs_f64(seconds)
        .map_err(|_| error::value(format!("time: {seconds:e} seconds is too long")))
}

/// The tolerance rule: `True` for pymoo's default, a number for its `tol` with pymoo's
/// `period` and `skip`, or a dict with any of `tol`, `period`, `skip`.
pub(crate) fn tolerance(value: &Bound<'_, PyAny>) -> PyResult<Option<Tolerance>> {
    if value.is_instance_of::<PyBool>() {
        return Ok(value.extract::<bool>()?.then_some(Tolerance::PYMOO));
    }
    let mut rule = Tolerance::PYMOO;
    if let Ok(dict) = value.cast::<PyDict>() {
        for (key, item) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| type_error("tolerance", "a dict with string keys", &key))?;
            match key.as_str() {
                "tol" => rule.tol = number(&item, "tolerance['tol']")?,
                "period" => rule.period = count(&item, "tolerance['period']", 1, usize::MAX)?,
                "skip" => rule.skip = count(&item, "tolerance['skip']", 0, usize::MAX)?,
                other => {
                    return Err(error::value(format!(
                        "tolerance[{other:?}]: unknown, expected \"tol\", \"period\" or \"skip\""
                    )));
                }
            }
        }
    } else {
        rule.tol = number(value, "tolerance")?;
    }
    rule.validate()
        .map_err(|e| error::value(format!("tolerance: {e}")))?;
    Ok(Some(rule))
}

/// A float argument `name` (not a bool).
fn number(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if value.is_instance_of::<PyBool>() {
        return Err(type_error(name, "a number", value));
    }
    value
        .extract::<f64>()
        .map_err(|_| type_error(name, "a number", value))
}

/// The termination budgets given to `minimize` or `Optimizer`.
#[derive(Debug, Default)]
pub(crate) struct Budgets<'a, 'py> {
    pub(crate) generations: Option<&'a Bound<'py, PyAny>>,
    pub(crate) evaluations: Option<&'a Bound<'py, PyAny>>,
    pub(crate) time: Option<&'a Bound<'py, PyAny>>,
    pub(crate) tolerance: Option<&'a Bound<'py, PyAny>>,
    pub(crate) termination: Option<&'a Bound<'py, PyAny>>,
}

/// The termination: every criterion given (the first reached stops the run), 250 generations
/// when none is. `termination` takes pymoo's tuples `("n_gen", 40)`, `("n_eval", 4000)`,
/// `("time", "00:01:00")` and a list of them.
pub(crate) fn termination(b: &Budgets<'_, '_>) -> PyResult<Termination> {
    let mut criteria = Vec::new();
    if let Some(g) = size(b.generations, "generations", 1, MAX_GENERATIONS)? {
        criteria.push(Termination::Generations(g));
    }
    if let Some(e) = size(b.evaluations, "evaluations", 1, MAX_EVALUATIONS)? {
        criteria.push(Termination::Evaluations(e));
    }
    if let Some(t) = b.time.filter(|t| !t.is_none()) {
        criteria.push(Termination::WallTime(wall_time(t)?));
    }
    if let Some(t) = b.tolerance.filter(|t| !t.is_none())
        && let Some(rule) = tolerance(t)?
    {
        criteria.push(Termination::Tolerance(rule));
    }
    if let Some(t) = b.termination.filter(|t| !t.is_none()) {
        pymoo_termination(t, &mut criteria)?;
    }
    let termination = match criteria.len() {
        0 => Termination::Generations(250),
        1 => criteria.remove(0),
        _ => Termination::AnyOf(criteria),
    };
    termination
        .validate()
        .map_err(|e| error::value(format!("termination: {e}")))?;
    Ok(termination)
}

/// pymoo's termination tuples.
fn pymoo_termination(value: &Bound<'_, PyAny>, criteria: &mut Vec<Termination>) -> PyResult<()> {
    let bad = || {
        error::value(
            "termination: expected (\"n_gen\", n), (\"n_eval\", n), (\"time\", seconds or \
             \"hh:mm:ss\") or a list of them",
        )
    };
    if let Ok(list) = value.cast::<PyList>() {
        for item in list.iter() {
            pymoo_termination(&item, criteria)?;
        }
        return Ok(());
    }
    let tuple = value.cast::<PyTuple>().map_err(|_| bad())?;
    if tuple.len() != 2 {
        return Err(bad());
    }
    let kind: String = tuple.get_item(0)?.extract().map_err(|_| bad())?;
    let amount = tuple.get_item(1)?;
    criteria.push(match kind.as_str() {
        "n_gen" => {
            Termination::Generations(count(&amount, "termination n_gen", 1, MAX_GENERATIONS)?)
        }
        "n_eval" | "n_evals" => {
            Termination::Evaluations(count(&amount, "termination n_eval", 1, MAX_EVALUATIONS)?)
        }
        "time" => Termination::WallTime(wall_time(&amount)?),
        _ => return Err(bad()),
    });
    Ok(())
}

/// A Python value as JSON: dicts (string keys), lists and tuples, NumPy arrays (as their
/// `tolist()`), bools, integers (NumPy's too), floats (finite), strings and `None`. Every
/// error names where the value is (`path[0]["weights"][1]`).
pub(crate) fn to_json(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    if value.is_none() {
        return Ok(Value::Null);
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut map = Map::new();
        for (key, item) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| error::value(format!("{path}: keys must be strings")))?;
            let inner = to_json(&item, &format!("{path}[{key:?}]"))?;
            map.insert(key, inner);
        }
        return Ok(Value::Object(map));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in value.try_iter()?.enumerate() {
            items.push(to_json(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    if value
        .get_type()
        .fully_qualified_name()?
        .extract::<String>()?
        == "numpy.ndarray"
    {
        return to_json(&value.call_method0("tolist")?, path);
    }
    if (value.is_instance_of::<PyInt>() || value.hasattr("__index__")?)
        && let Ok(i) = value
            .call_method0("__index__")
            .and_then(|i| i.extract::<i64>())
    {
        return Ok(Value::from(i));
    }
    if let Ok(f) = value.extract::<f64>() {
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| error::value(format!("{path}: {f} is not finite")));
    }
    Err(type_error(
        path,
        "a number, string, bool, list or dict",
        value,
    ))
}

/// `defaults` with the entries of `given` (same nesting; an entry whose default is an object
/// and given a dict is merged key by key, any other replaces the default). A key that is not
/// in the defaults is a `ValueError` naming it and listing the known ones; so is a key in
/// `refused` (set by another argument, named in the map).
fn merge(
    defaults: &mut Map<String, Value>,
    given: &Map<String, Value>,
    path: &str,
    refused: &[(&str, &str)],
) -> PyResult<()> {
    for (key, value) in given {
        let here = format!("{path}[{key:?}]");
        if let Some((_, instead)) = refused.iter().find(|(k, _)| k == key) {
            return Err(error::value(format!("{here}: set by {instead}")));
        }
        match defaults.get_mut(key) {
            None => {
                let known: Vec<&str> = defaults.keys().map(String::as_str).collect();
                return Err(error::value(format!(
                    "{here}: unknown, expected one of {}",
                    known.join(", ")
                )));
            }
            Some(Value::Object(inner)) if value.is_object() => {
                if let Value::Object(given_inner) = value {
                    merge(inner, given_inner, &here, &[])?;
                }
            }
            Some(slot) => *slot = value.clone(),
        }
    }
    Ok(())
}

/// The parameters of the algorithm: `population`, `reserve` and `kernels` over the defaults
/// (`skyfront optimize`'s: NSGA-II's `Nsga2Params::default()`, BB-CMOPSO's Table 1), then
/// `options`, a dict of the Rust parameter struct's fields (nested as its serde form).
pub(crate) fn params(
    algorithm: AlgorithmKind,
    population: usize,
    reserve: Option<usize>,
    kernels: Kernels,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<Value> {
    let given = match options.filter(|o| !o.is_none()) {
        None => Map::new(),
        Some(o) => match to_json(o, "options")? {
            Value::Object(map) => map,
            _ => return Err(type_error("options", "a dict", o)),
        },
    };
    let invalid = |e: skyfront_moo::MooError| error::value(format!("options: {e}"));
    Ok(match algorithm {
        AlgorithmKind::Nsga2 => {
            if reserve.is_some() {
                return Err(error::value(
                    "reserve: applies to bb-cmopso only (NSGA-II has no reserve sets)",
                ));
            }
            if kernels != Kernels::Fast {
                return Err(error::value(
                    "kernels: applies to bb-cmopso only (NSGA-II has one implementation)",
                ));
            }
            let defaults = Nsga2Params {
                population_size: population,
                ..Nsga2Params::default()
            };
            let mut value = json_object(&defaults)?;
            merge(
                &mut value,
                &given,
                "options",
                &[("population_size", "population=")],
            )?;
            let params: Nsga2Params = serde_json::from_value(Value::Object(value.clone()))
                .map_err(|e| error::value(format!("options: {e}")))?;
            params.validate().map_err(invalid)?;
            Value::Object(value)
        }
        AlgorithmKind::BbCmopso => {
            let paper = BbCmopsoParams::paper_table1();
            let capacity = reserve.unwrap_or(paper.feasible_capacity);
            let defaults = BbCmopsoParams {
                swarm_size: population,
                feasible_capacity: capacity,
                infeasible_capacity: capacity,
                kernels,
                ..paper
            };
            let mut value = json_object(&defaults)?;
            // `kernels` is not written when it is the default.
            value.insert("kernels".to_owned(), Value::String(kernels.to_string()));
            let mut refused = vec![("swarm_size", "population="), ("kernels", "kernels=")];
            if reserve.is_some() {
                refused.push(("feasible_capacity", "reserve="));
                refused.push(("infeasible_capacity", "reserve="));
            }
            merge(&mut value, &given, "options", &refused)?;
            let params: BbCmopsoParams = serde_json::from_value(Value::Object(value.clone()))
                .map_err(|e| error::value(format!("options: {e}")))?;
            params.validate().map_err(invalid)?;
            Value::Object(value)
        }
    })
}

/// The serde form of `value` as a JSON object.
fn json_object<T: serde::Serialize>(value: &T) -> PyResult<Map<String, Value>> {
    match serde_json::to_value(value) {
        Ok(Value::Object(map)) => Ok(map),
        _ => Err(error::value("internal error: parameters are not an object")),
    }
}

/// The default parameters of `algorithm` as a JSON text (for `skyfront.default_options`).
pub(crate) fn default_options(algorithm: AlgorithmKind) -> PyResult<String> {
    let value = params(algorithm, 100, None, Kernels::Fast, None)?;
    serde_json::to_string(&value).map_err(|e| error::value(e.to_string()))
}
