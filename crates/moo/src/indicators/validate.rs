//! The checks every indicator makes of its point sets (a module of its own, which the
//! indicators use and `indicators` does not re-export).

use crate::error::{MooError, Result};

/// Checks a point set: non-empty, every point of the same dimension (`expected` when given),
/// at least one coordinate, all finite. Returns the dimension.
pub(crate) fn validate_set<P: AsRef<[f64]>>(
    what: &'static str,
    points: &[P],
    expected: Option<usize>,
) -> Result<usize> {
    let first = points.first().ok_or(MooError::Empty { what })?;
    let dimension = expected.unwrap_or(first.as_ref().len());
    if dimension == 0 {
        return Err(MooError::NoObjectives);
    }
    for (index, point) in points.iter().enumerate() {
        validate_point(what, index, point.as_ref(), dimension)?;
    }
    Ok(dimension)
}

/// Checks one point: its dimension and finiteness.
pub(crate) fn validate_point(
    what: &'static str,
    index: usize,
    point: &[f64],
    dimension: usize,
) -> Result<()> {
    if point.len() != dimension {
        return Err(MooError::DimensionMismatch {
            what,
            expected: dimension,
            actual: point.len(),
        });
    }
    if let Some((coordinate, &value)) = point.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MooError::NonFinitePoint {
            what,
            index,
            coordinate,
            value,
        });
    }
    Ok(())
}

/// `value` when finite, else [`MooError::IndicatorOverflow`] for `indicator`: the points are
/// finite (checked first), so a non-finite value means a sum, product or square overflowed.
pub(crate) fn finite_value(indicator: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MooError::IndicatorOverflow { indicator })
    }
}

/// Checks an approximation set and a reference set of the same dimension.
pub(crate) fn validate_pair<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<usize> {
    let dimension = validate_set("front", front, None)?;
    validate_set("reference front", reference, Some(dimension))?;
    Ok(dimension)
}
