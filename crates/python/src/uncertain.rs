//! The uncertainty crate's distributions: Liu's uncertain variables of each family, with
//! their distribution, inverse, moments and chance measures.

use pyo3::prelude::*;
use skyfront_uncertain as uncertain;
use uncertain::{
    Constant, Empirical, Exponential, Linear, Lognormal, Normal, UncertaintyDistribution, Zigzag,
};

use crate::error;

/// `x`, refused with a `ValueError` when NaN (a chance of NaN is no chance at all).
fn point(x: f64) -> PyResult<f64> {
    if x.is_nan() {
        Err(error::value("x: is NaN (give a number)"))
    } else {
        Ok(x)
    }
}

/// An uncertain variable's error as a `ValueError` with the Rust message.
fn err(e: uncertain::Error) -> PyErr {
    error::value(e.to_string())
}

/// An uncertainty distribution of one of the families of Liu's uncertainty theory (linear,
/// zigzag, normal, lognormal, exponential, empirical, constant). Build one with the static
/// constructors (``Distribution.normal(e, sigma)``, ...); a bad parameter is a ``ValueError``.
#[pyclass(module = "skyfront", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct Distribution(uncertain::Distribution);

impl Distribution {
    /// The distribution of a pickled state (its JSON).
    pub(crate) fn restore(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = state.extract()?;
        serde_json::from_str(&text)
            .map(Self)
            .map_err(|e| error::value(format!("not a pickled Distribution: {e}")))
    }
}

#[pymethods]
impl Distribution {
    /// Linear ``L(a, b)``: ``Phi`` rises linearly from 0 at ``a`` to 1 at ``b``.
    #[staticmethod]
    fn linear(a: f64, b: f64) -> PyResult<Self> {
        Ok(Self(Linear::new(a, b).map_err(err)?.into()))
    }

    /// Zigzag ``Z(a, b, c)``: linear from 0 at ``a`` to 0.5 at ``b``, then to 1 at ``c``.
    #[staticmethod]
    fn zigzag(a: f64, b: f64, c: f64) -> PyResult<Self> {
        Ok(Self(Zigzag::new(a, b, c).map_err(err)?.into()))
    }

    /// Liu's normal ``N(e, sigma)``: ``Phi(x) = 1 / (1 + exp(pi (e - x) / (sqrt(3) sigma)))``.
    #[staticmethod]
    fn normal(e: f64, sigma: f64) -> PyResult<Self> {
        Ok(Self(Normal::new(e, sigma).map_err(err)?.into()))
    }

    /// Lognormal ``LOGN(e, sigma)``: ``ln xi`` is ``N(e, sigma)``.
    #[staticmethod]
    fn lognormal(e: f64, sigma: f64) -> PyResult<Self> {
        Ok(Self(Lognormal::new(e, sigma).map_err(err)?.into()))
    }

    /// Exponential ``E(lambda)``.
    #[staticmethod]
    fn exponential(lam: f64) -> PyResult<Self> {
        Ok(Self(Exponential::new(lam).map_err(err)?.into()))
    }

    /// Liu's empirical distribution through the expert points ``[(x, alpha), ...]``.
    #[staticmethod]
    fn empirical(points: Vec<(f64, f64)>) -> PyResult<Self> {
        Ok(Self(Empirical::new(points).map_err(err)?.into()))
    }

    /// The constant ``value``.
    #[staticmethod]
    fn constant(value: f64) -> PyResult<Self> {
        Ok(Self(Constant::new(value).map_err(err)?.into()))
    }

    /// The family's name (``"normal"``, ``"linear"``, ...).
    #[getter]
    fn family(&self) -> &'static str {
        self.0.family()
    }

    /// ``Phi(x) = M{xi <= x}``. ``ValueError`` for a NaN ``x``.
    fn cdf(&self, x: f64) -> PyResult<f64> {
        Ok(self.0.cdf(point(x)?))
    }

    /// The inverse distribution ``Phi^-1(alpha)``; ``ValueError`` unless ``0 < alpha < 1``.
    fn inverse(&self, alpha: f64) -> PyResult<f64> {
        self.0.inverse(alpha).map_err(err)
    }

    /// Liu's expected value ``E[xi]`` (closed form where the family has one).
    fn expected_value(&self) -> PyResult<f64> {
        self.0.expected_value().map_err(err)
    }

    /// The variance ``V[xi]``; ``ValueError`` when it overflows (``normal(0, 1e308)``).
    fn variance(&self) -> PyResult<f64> {
        self.0.variance().map_err(err)
    }

    /// The standard deviation.
    fn std_dev(&self) -> PyResult<f64> {
        self.0.std_dev().map_err(err)
    }

    /// The chance ``M{xi <= x}``. ``ValueError`` for a NaN ``x``.
    fn chance_at_most(&self, x: f64) -> PyResult<f64> {
        Ok(self.0.chance_at_most(point(x)?))
    }

    /// The chance ``M{xi < x}``. ``ValueError`` for a NaN ``x``.
    fn chance_less_than(&self, x: f64) -> PyResult<f64> {
        Ok(self.0.chance_less_than(point(x)?))
    }

    /// The chance ``M{xi >= x}``. ``ValueError`` for a NaN ``x``.
    fn chance_at_least(&self, x: f64) -> PyResult<f64> {
        Ok(self.0.chance_at_least(point(x)?))
    }

    /// The constructor call that builds it, e.g. ``Distribution.normal(0.0, 1.0)`` (the
    /// parameters as shortest round-trip decimals: ``eval`` gives an equal distribution).
    fn __repr__(&self) -> String {
        repr(&self.0)
    }

    /// Pickling (``pickle``, Dask): the family and parameters as JSON, bit for bit.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let text = serde_json::to_string(&self.0).map_err(|e| error::value(e.to_string()))?;
        crate::reduce(py, "Distribution", text.into_pyobject(py)?.into_any())
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}

/// `Distribution.FAMILY(PARAMETERS)`, the parameters in the constructor's order, from the
/// distribution's serde form (`{"type": FAMILY, ...}`).
fn repr(distribution: &uncertain::Distribution) -> String {
    let fallback = || format!("<skyfront.Distribution {distribution:?}>");
    let Ok(serde_json::Value::Object(map)) = serde_json::to_value(distribution) else {
        return fallback();
    };
    let Some(family) = map.get("type").and_then(serde_json::Value::as_str) else {
        return fallback();
    };
    let number = |key: &str| map.get(key).and_then(serde_json::Value::as_f64);
    let float = |x: f64| {
        if x.is_finite() {
            format!("{x:?}")
        } else if x.is_nan() {
            "float('nan')".to_owned()
        } else if x > 0.0 {
            "float('inf')".to_owned()
        } else {
            "float('-inf')".to_owned()
        }
    };
    let keys: &[&str] = match family {
        "linear" => &["a", "b"],
        "zigzag" => &["a", "b", "c"],
        "normal" | "lognormal" => &["e", "sigma"],
        "exponential" => &["lambda"],
        "constant" => &["value"],
        "empirical" => {
            let points: Option<Vec<String>> = map
                .get("points")
                .and_then(serde_json::Value::as_array)
                .and_then(|points| {
                    points
                        .iter()
                        .map(|p| {
                            let pair = p.as_array()?;
                            let (x, alpha) = (pair.first()?.as_f64()?, pair.get(1)?.as_f64()?);
                            Some(format!("({}, {})", float(x), float(alpha)))
                        })
                        .collect()
                });
            return match points {
                Some(points) => format!("Distribution.empirical([{}])", points.join(", ")),
                None => fallback(),
            };
        }
        _ => return fallback(),
    };
    let values: Option<Vec<String>> = keys.iter().map(|k| number(k).map(float)).collect();
    match values {
        Some(values) => format!("Distribution.{family}({})", values.join(", ")),
        None => fallback(),
    }
}
