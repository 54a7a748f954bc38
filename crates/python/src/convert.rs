//! NumPy arrays in and out.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::error;

/// A row-major `rows x cols` float64 array holding `values`.
pub(crate) fn matrix<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values)
        .reshape([rows, cols])?
        .into_any())
}

/// A float64 vector holding `values`.
pub(crate) fn vector<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, values).into_any()
}

/// The values of `object` (anything `numpy.asarray` takes) as a row-major `rows x cols`
/// matrix. A 1-D array is accepted when one dimension is 1 (one column or one row); any other
/// shape is a `ValueError` naming `what`.
pub(crate) fn to_matrix(
    object: &Bound<'_, PyAny>,
    rows: usize,
    cols: usize,
    what: &str,
) -> PyResult<Vec<f64>> {
    let numpy = object.py().import("numpy")?;
    let array = numpy
        .call_method1("asarray", (object, "float64"))
        .map_err(|e| error::value(format!("{what}: not an array of numbers ({e})")))?;
    // C order and aligned: an array unpickled from a Dask worker's buffers may be neither.
    let requirements = pyo3::types::PyList::new(object.py(), ["C", "A"])?;
    let array = numpy.call_method1("require", (array, "float64", requirements))?;
    let array: PyReadonlyArrayDyn<'_, f64> = array.extract()?;
    let shape = array.shape().to_vec();
    let fits = match shape.as_slice() {
        [r, c] => *r == rows && *c == cols,
        [n] => (cols == 1 && *n == rows) || (rows == 1 && *n == cols),
        [] => rows == 1 && cols == 1,
        _ => false,
    };
    if !fits {
        return Err(error::value(format!(
            "{what}: expected shape ({rows}, {cols}), got {shape:?}"
        )));
    }
    Ok(array
        .as_slice()
        .map_err(|e| error::value(format!("{what}: {e}")))?
        .to_vec())
}

/// The values of `object` as a vector of `len` floats; a scalar is repeated.
pub(crate) fn to_vector(object: &Bound<'_, PyAny>, len: usize, what: &str) -> PyResult<Vec<f64>> {
    // NumPy reads None as NaN: refused by name instead.
    if object.is_none() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected a number or a sequence of numbers, got None"
        )));
    }
    let numpy = object.py().import("numpy")?;
    let array = numpy
        .call_method1("asarray", (object, "float64"))
        .map_err(|e| error::value(format!("{what}: not an array of numbers ({e})")))?;
    let ndim: usize = array.getattr("ndim")?.extract()?;
    if ndim == 0 {
        let value: f64 = array.call_method0("item")?.extract()?;
        return Ok(vec![value; len]);
    }
    to_matrix(&array, 1, len, what)
}

/// The row-major `rows x (a_cols + b_cols)` matrix whose rows are those of `a` (`rows x
/// a_cols`) followed by those of `b` (`rows x b_cols`).
pub(crate) fn join_columns(
    a: &[f64],
    a_cols: usize,
    b: &[f64],
    b_cols: usize,
    rows: usize,
) -> Vec<f64> {
    if b_cols == 0 {
        return a.to_vec();
    }
    let mut joined = Vec::with_capacity(rows * (a_cols + b_cols));
    for row in 0..rows {
        joined.extend_from_slice(&a[row * a_cols..(row + 1) * a_cols]);
        joined.extend_from_slice(&b[row * b_cols..(row + 1) * b_cols]);
    }
    joined
}

/// The first `left` columns and the remaining ones of the row-major matrix `values` with
/// `cols` columns: the inverse of [`join_columns`].
pub(crate) fn split_columns(values: &[f64], cols: usize, left: usize) -> (Vec<f64>, Vec<f64>) {
    if cols == 0 {
        return (Vec::new(), Vec::new());
    }
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for row in values.chunks_exact(cols) {
        a.extend_from_slice(&row[..left]);
        b.extend_from_slice(&row[left..]);
    }
    (a, b)
}
