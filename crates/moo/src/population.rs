//! [`Population`]: flat, contiguous storage of solutions (decision vectors, objectives,
//! constraint values and total violations), shared by every algorithm of the crate.
//!
//! The storage is "structure of arrays": one `Vec<f64>` of `len * num_variables` values, one of
//! `len * num_objectives`, one of `len * num_constraints` and one of `len` violations. Rows are
//! addressed by index. Algorithms keep their populations between generations and reuse the
//! buffers ([`Population::clear`], [`Population::resize`]), so the main loop allocates nothing.

use crate::error::{MooError, Result};

/// A set of solutions stored row by row in flat buffers.
///
/// Invariant: every buffer holds exactly `len` rows of its width. The violation of row `i` is
/// the total violation of its constraint values ([`crate::total_violation`]) once the row has
/// been evaluated; [`Population::push`] stores whatever violation it is given.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawPopulation"))]
pub struct Population {
    num_variables: usize,
    num_objectives: usize,
    num_constraints: usize,
    len: usize,
    variables: Vec<f64>,
    objectives: Vec<f64>,
    constraints: Vec<f64>,
    violations: Vec<f64>,
}

/// Serialised by reference (a checkpoint of large sets copies nothing), in the field
/// order of `RawPopulation` (the private deserialisation form).
#[cfg(feature = "serde")]
impl serde::Serialize for Population {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        #[derive(serde::Serialize)]
        struct RawPopulationRef<'a> {
            num_variables: usize,
            num_objectives: usize,
            num_constraints: usize,
            #[serde(serialize_with = "crate::floats::serialize")]
            variables: &'a [f64],
            #[serde(serialize_with = "crate::floats::serialize")]
            objectives: &'a [f64],
            #[serde(serialize_with = "crate::floats::serialize")]
            constraints: &'a [f64],
            #[serde(serialize_with = "crate::floats::serialize")]
            violations: &'a [f64],
        }
        RawPopulationRef {
            num_variables: self.num_variables,
            num_objectives: self.num_objectives,
            num_constraints: self.num_constraints,
            variables: &self.variables,
            objectives: &self.objectives,
            constraints: &self.constraints,
            violations: &self.violations,
        }
        .serialize(serializer)
    }
}

#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct RawPopulation {
    num_variables: usize,
    num_objectives: usize,
    num_constraints: usize,
    // Non-finite values (an overflowing violation) are written as strings: see crate::floats.
    #[serde(with = "crate::floats")]
    variables: Vec<f64>,
    #[serde(with = "crate::floats")]
    objectives: Vec<f64>,
    #[serde(with = "crate::floats")]
    constraints: Vec<f64>,
    #[serde(with = "crate::floats")]
    violations: Vec<f64>,
}

#[cfg(feature = "serde")]
impl TryFrom<RawPopulation> for Population {
    type Error = MooError;
    fn try_from(raw: RawPopulation) -> Result<Self> {
        let len = raw.violations.len();
        let check = |what, width: usize, actual: usize| {
            if width * len == actual {
                Ok(())
            } else {
                Err(MooError::DimensionMismatch {
                    what,
                    expected: width * len,
                    actual,
                })
            }
        };
        check("variables", raw.num_variables, raw.variables.len())?;
        check("objectives", raw.num_objectives, raw.objectives.len())?;
        check("constraints", raw.num_constraints, raw.constraints.len())?;
        Ok(Self {
            num_variables: raw.num_variables,
            num_objectives: raw.num_objectives,
            num_constraints: raw.num_constraints,
            len,
            variables: raw.variables,
            objectives: raw.objectives,
            constraints: raw.constraints,
            violations: raw.violations,
        })
    }
}

/// Views of a range of rows handed to the evaluation routines (see `Population::rows_mut`).
pub(crate) type RowsMut<'a> = (
    &'a [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    (usize, usize, usize),
);

/// Mutable views of every row (see `Population::all_rows_mut`).
#[cfg(feature = "parallel")]
pub(crate) type AllRowsMut<'a> = (
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    (usize, usize, usize),
);

/// A borrowed view of one row of a [`Population`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionRef<'a> {
    /// The decision vector `x`.
    pub variables: &'a [f64],
    /// The objective values `f(x)` (minimised).
    pub objectives: &'a [f64],
    /// The constraint values: inequalities `g(x)` then equalities `h(x)`.
    pub constraints: &'a [f64],
    /// The total constraint violation (zero when feasible).
    pub violation: f64,
}

impl SolutionRef<'_> {
    /// Whether the solution satisfies every constraint (total violation zero).
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

impl Population {
    /// An empty population for problems of the given dimensions.
    pub fn new(num_variables: usize, num_objectives: usize, num_constraints: usize) -> Self {
        Self::with_capacity(num_variables, num_objectives, num_constraints, 0)
    }

    /// An empty population with room for `capacity` rows before it reallocates.
    pub fn with_capacity(
        num_variables: usize,
        num_objectives: usize,
        num_constraints: usize,
        capacity: usize,
    ) -> Self {
        Self {
            num_variables,
            num_objectives,
            num_constraints,
            len: 0,
            variables: Vec::with_capacity(capacity * num_variables),
            objectives: Vec::with_capacity(capacity * num_objectives),
            constraints: Vec::with_capacity(capacity * num_constraints),
            violations: Vec::with_capacity(capacity),
        }
    }

    /// An empty population shaped for `problem`.
    pub fn for_problem<P: crate::Problem + ?Sized>(problem: &P, capacity: usize) -> Self {
        Self::with_capacity(
            problem.num_variables(),
            problem.num_objectives(),
            problem.num_constraints(),
            capacity,
        )
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the population has no rows.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of decision variables per row.
    pub fn num_variables(&self) -> usize {
        self.num_variables
    }

    /// Number of objectives per row.
    pub fn num_objectives(&self) -> usize {
        self.num_objectives
    }

    /// Number of constraint values per row.
    pub fn num_constraints(&self) -> usize {
        self.num_constraints
    }

    /// Decision vector of row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice),
    /// unless the rows hold no such values (a width of 0): then the empty slice is returned.
    #[inline]
    pub fn variables(&self, i: usize) -> &[f64] {
        &self.variables[i * self.num_variables..(i + 1) * self.num_variables]
    }

    /// Mutable decision vector of row `i` (for operators writing offspring in place).
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice),
    /// unless the rows hold no such values (a width of 0): then the empty slice is returned.
    #[inline]
    pub fn variables_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.variables[i * self.num_variables..(i + 1) * self.num_variables]
    }

    /// Objective vector of row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice),
    /// unless the rows hold no such values (a width of 0): then the empty slice is returned.
    #[inline]
    pub fn objectives(&self, i: usize) -> &[f64] {
        &self.objectives[i * self.num_objectives..(i + 1) * self.num_objectives]
    }

    /// Constraint values of row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice),
    /// unless the rows hold no such values (a width of 0): then the empty slice is returned.
    #[inline]
    pub fn constraints(&self, i: usize) -> &[f64] {
        &self.constraints[i * self.num_constraints..(i + 1) * self.num_constraints]
    }

    /// Total violation of row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice).
    #[inline]
    pub fn violation(&self, i: usize) -> f64 {
        self.violations[i]
    }

    /// Whether row `i` is feasible (total violation zero).
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice).
    #[inline]
    pub fn is_feasible(&self, i: usize) -> bool {
        self.violations[i] <= 0.0
    }

    /// A borrowed view of row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()` (an index out of range is a bug of the caller, as for a slice).
    pub fn get(&self, i: usize) -> SolutionRef<'_> {
        SolutionRef {
            variables: self.variables(i),
            objectives: self.objectives(i),
            constraints: self.constraints(i),
            violation: self.violations[i],
        }
    }

    /// Iterates over the rows in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = SolutionRef<'_>> + '_ {
        (0..self.len).map(move |i| self.get(i))
    }

    /// All decision vectors, row after row (`len * num_variables` values).
    pub fn all_variables(&self) -> &[f64] {
        &self.variables
    }

    /// All objective vectors, row after row (`len * num_objectives` values): the layout the
    /// sorting and crowding routines take.
    pub fn all_objectives(&self) -> &[f64] {
        &self.objectives
    }

    /// All constraint values, row after row.
    pub fn all_constraints(&self) -> &[f64] {
        &self.constraints
    }

    /// All total violations, one per row.
    pub fn violations(&self) -> &[f64] {
        &self.violations
    }

    /// Number of feasible rows.
    pub fn feasible_count(&self) -> usize {
        self.violations.iter().filter(|&&v| v <= 0.0).count()
    }

    /// The smallest total violation over the rows (`None` when empty).
    pub fn min_violation(&self) -> Option<f64> {
        self.violations.iter().copied().reduce(f64::min)
    }

    /// Writes the rows as CSV, as `skyfront optimize --output` does: the header `f1,..,fM,
    /// x1,..,xN`, then one line a row with its objectives and its decision vector, each value
    /// in the shortest form that reads back to the same `f64` (Rust's `{:?}`: `0.1`, `1e-7`,
    /// `inf`, `NaN`); lines end with `\n`. Constraint values and violations are not written.
    ///
    /// ```
    /// use skyfront_moo::Population;
    /// let mut front = Population::new(2, 2, 0);
    /// front.push(&[0.5, 1e-7], &[1.0, 0.25], &[], 0.0).unwrap();
    /// let mut csv = Vec::new();
    /// front.write_csv(&mut csv).unwrap();
    /// assert_eq!(csv, b"f1,f2,x1,x2\n1.0,0.25,0.5,1e-7\n");
    /// assert!(Population::is_csv_header("f1,f2,x1,x2"));
    /// ```
    ///
    /// # Errors
    /// The writer's.
    pub fn write_csv<W: std::io::Write>(&self, writer: W) -> std::io::Result<()> {
        use std::io::Write as _;
        let mut out = std::io::BufWriter::new(writer);
        let header: Vec<String> = (1..=self.num_objectives)
            .map(|k| format!("f{k}"))
            .chain((1..=self.num_variables).map(|k| format!("x{k}")))
            .collect();
        writeln!(out, "{}", header.join(","))?;
        for row in self.iter() {
            let mut values = row.objectives.iter().chain(row.variables);
            if let Some(first) = values.next() {
                write!(out, "{first:?}")?;
            }
            for v in values {
                write!(out, ",{v:?}")?;
            }
            writeln!(out)?;
        }
        out.flush()
    }

    /// Whether `line` (without its line end) is a header [`Population::write_csv`] writes:
    /// `f1` to `fM` then `x1` to `xN`, `M` and `N` at least 1.
    #[must_use]
    pub fn is_csv_header(line: &str) -> bool {
        let fields: Vec<&str> = line.split(',').collect();
        let objectives = fields
            .iter()
            .enumerate()
            .take_while(|(k, f)| **f == format!("f{}", k + 1))
            .count();
        let variables = &fields[objectives..];
        objectives > 0
            && !variables.is_empty()
            && variables
                .iter()
                .enumerate()
                .all(|(k, f)| *f == format!("x{}", k + 1))
    }

    /// Removes every row, keeping the buffers' capacity.
    pub fn clear(&mut self) {
        self.len = 0;
        self.variables.clear();
        self.objectives.clear();
        self.constraints.clear();
        self.violations.clear();
    }

    /// Keeps the first `len` rows (no effect if the population is not longer).
    pub fn truncate(&mut self, len: usize) {
        if len < self.len {
            self.len = len;
            self.variables.truncate(len * self.num_variables);
            self.objectives.truncate(len * self.num_objectives);
            self.constraints.truncate(len * self.num_constraints);
            self.violations.truncate(len);
        }
    }

    /// Grows or shrinks to `len` rows; new rows are zero-filled, to be written by an operator
    /// ([`Population::variables_mut`]) and then evaluated.
    pub fn resize(&mut self, len: usize) {
        self.len = len;
        self.variables.resize(len * self.num_variables, 0.0);
        self.objectives.resize(len * self.num_objectives, 0.0);
        self.constraints.resize(len * self.num_constraints, 0.0);
        self.violations.resize(len, 0.0);
    }

    /// Appends a row.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when a slice has the wrong length.
    pub fn push(
        &mut self,
        variables: &[f64],
        objectives: &[f64],
        constraints: &[f64],
        violation: f64,
    ) -> Result<()> {
        let check = |what, expected: usize, actual: usize| {
            if expected == actual {
                Ok(())
            } else {
                Err(MooError::DimensionMismatch {
                    what,
                    expected,
                    actual,
                })
            }
        };
        check("decision vector", self.num_variables, variables.len())?;
        check("objective vector", self.num_objectives, objectives.len())?;
        check("constraint vector", self.num_constraints, constraints.len())?;
        self.push_unchecked(variables, objectives, constraints, violation);
        Ok(())
    }

    /// Appends a row whose slices the crate has already checked.
    pub(crate) fn push_unchecked(
        &mut self,
        variables: &[f64],
        objectives: &[f64],
        constraints: &[f64],
        violation: f64,
    ) {
        self.variables.extend_from_slice(variables);
        self.objectives.extend_from_slice(objectives);
        self.constraints.extend_from_slice(constraints);
        self.violations.push(violation);
        self.len += 1;
    }

    /// Appends row `i` of `other`, which must have the same dimensions.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when the dimensions differ.
    ///
    /// # Panics
    /// If `i >= other.len()`.
    pub fn push_from(&mut self, other: &Population, i: usize) -> Result<()> {
        self.check_same_shape(other)?;
        self.push_row_of(other, i);
        Ok(())
    }

    /// Appends every row of `other`, which must have the same dimensions.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when the dimensions differ.
    pub fn extend_from(&mut self, other: &Population) -> Result<()> {
        self.check_same_shape(other)?;
        self.variables.extend_from_slice(&other.variables);
        self.objectives.extend_from_slice(&other.objectives);
        self.constraints.extend_from_slice(&other.constraints);
        self.violations.extend_from_slice(&other.violations);
        self.len += other.len;
        Ok(())
    }

    /// A new population holding the given rows of `self`, in that order.
    ///
    /// # Panics
    /// If an index is `>= self.len()`.
    pub fn select(&self, indices: &[usize]) -> Population {
        let mut out = Population::with_capacity(
            self.num_variables,
            self.num_objectives,
            self.num_constraints,
            indices.len(),
        );
        for &i in indices {
            out.push_row_of(self, i);
        }
        out
    }

    /// Clears `self` and fills it with the given rows of `source` (same dimensions), reusing
    /// `self`'s buffers.
    pub(crate) fn assign_rows(&mut self, source: &Population, indices: &[usize]) {
        debug_assert_eq!(
            (
                self.num_variables,
                self.num_objectives,
                self.num_constraints
            ),
            (
                source.num_variables,
                source.num_objectives,
                source.num_constraints
            )
        );
        // Sized once, then copied row by row: a push per row checks the capacity of four
        // buffers and calls `memcpy` for a few values (NSGA-II's survival, every generation).
        self.resize(indices.len());
        copy_rows(
            &mut self.variables,
            &source.variables,
            self.num_variables,
            indices,
        );
        copy_rows(
            &mut self.objectives,
            &source.objectives,
            self.num_objectives,
            indices,
        );
        copy_rows(
            &mut self.constraints,
            &source.constraints,
            self.num_constraints,
            indices,
        );
        for (violation, &i) in self.violations.iter_mut().zip(indices) {
            *violation = source.violations[i];
        }
    }

    /// Copies row `j` of `source` (same dimensions) over row `i` of `self`, every buffer.
    /// Inlined into BB-CMOPSO's moves, its only caller (generic, compiled in the caller's crate).
    #[inline]
    pub(crate) fn copy_row_from(&mut self, i: usize, source: &Population, j: usize) {
        self.debug_assert_same_shape(source);
        for (data, from, width) in [
            (&mut self.variables, &source.variables, self.num_variables),
            (
                &mut self.objectives,
                &source.objectives,
                self.num_objectives,
            ),
            (
                &mut self.constraints,
                &source.constraints,
                self.num_constraints,
            ),
        ] {
            copy_row(
                &mut data[i * width..(i + 1) * width],
                &from[j * width..(j + 1) * width],
            );
        }
        self.violations[i] = source.violations[j];
    }

    /// Copies every row of `source` (same dimensions) over the rows of `self` from `start`
    /// on, every buffer in one copy.
    pub(crate) fn copy_rows_from(&mut self, start: usize, source: &Population) {
        self.debug_assert_same_shape(source);
        let n = source.len;
        for (data, from, width) in [
            (&mut self.variables, &source.variables, self.num_variables),
            (
                &mut self.objectives,
                &source.objectives,
                self.num_objectives,
            ),
            (
                &mut self.constraints,
                &source.constraints,
                self.num_constraints,
            ),
            (&mut self.violations, &source.violations, 1),
        ] {
            data[start * width..(start + n) * width].copy_from_slice(&from[..n * width]);
        }
    }

    fn debug_assert_same_shape(&self, source: &Population) {
        debug_assert_eq!(
            (
                self.num_variables,
                self.num_objectives,
                self.num_constraints
            ),
            (
                source.num_variables,
                source.num_objectives,
                source.num_constraints
            )
        );
    }

    #[inline]
    pub(crate) fn push_row_of(&mut self, other: &Population, i: usize) {
        self.push_unchecked(
            other.variables(i),
            other.objectives(i),
            other.constraints(i),
            other.violations[i],
        );
    }

    /// Keeps the rows for which `keep(i)` is true, in order, compacting in place.
    // Kept out of line: whether it was inlined into the two-objective reserve update moved
    // with the codegen units' partitioning (+0.39 M instructions on BB-CMOPSO BNH when it was).
    #[inline(never)]
    pub fn retain(&mut self, mut keep: impl FnMut(usize) -> bool) {
        // Each run of kept rows moves down as one block (`keep` is asked once per row, in
        // order, as before).
        let mut kept = 0;
        let mut i = 0;
        while i < self.len {
            if !keep(i) {
                i += 1;
                continue;
            }
            let start = i;
            i += 1;
            while i < self.len && keep(i) {
                i += 1;
            }
            if kept != start {
                self.move_rows(start..i, kept);
            }
            kept += i - start;
        }
        self.truncate(kept);
    }

    /// Copies the rows `rows` over the rows from `to` on (`to < rows.start`).
    fn move_rows(&mut self, rows: std::ops::Range<usize>, to: usize) {
        for (data, width) in [
            (&mut self.variables, self.num_variables),
            (&mut self.objectives, self.num_objectives),
            (&mut self.constraints, self.num_constraints),
            (&mut self.violations, 1),
        ] {
            data.copy_within(rows.start * width..rows.end * width, to * width);
        }
    }

    pub(crate) fn check_same_shape(&self, other: &Population) -> Result<()> {
        for (what, mine, theirs) in [
            ("variables per row", self.num_variables, other.num_variables),
            (
                "objectives per row",
                self.num_objectives,
                other.num_objectives,
            ),
            (
                "constraints per row",
                self.num_constraints,
                other.num_constraints,
            ),
        ] {
            if mine != theirs {
                return Err(MooError::DimensionMismatch {
                    what,
                    expected: mine,
                    actual: theirs,
                });
            }
        }
        Ok(())
    }

    /// Views of rows `start..`, for the evaluation routines: decision vectors, then mutable
    /// objectives, constraint values and violations, and the three row widths.
    pub(crate) fn rows_mut(&mut self, start: usize) -> RowsMut<'_> {
        let (nv, no, nc) = (
            self.num_variables,
            self.num_objectives,
            self.num_constraints,
        );
        (
            &self.variables[start * nv..],
            &mut self.objectives[start * no..],
            &mut self.constraints[start * nc..],
            &mut self.violations[start..],
            (nv, no, nc),
        )
    }

    /// All the rows, for the evaluation that overlaps their filling: mutable decision
    /// vectors, objectives, constraint values and violations, and the three row widths.
    #[cfg(feature = "parallel")]
    pub(crate) fn all_rows_mut(&mut self) -> AllRowsMut<'_> {
        let shape = (
            self.num_variables,
            self.num_objectives,
            self.num_constraints,
        );
        (
            &mut self.variables,
            &mut self.objectives,
            &mut self.constraints,
            &mut self.violations,
            shape,
        )
    }
}

/// Copies rows `indices` of `source` (rows of `width` values) into consecutive rows of
/// `destination`.
fn copy_rows(destination: &mut [f64], source: &[f64], width: usize, indices: &[usize]) {
    // One loop per usual width, each row copied as an array (no test of its length per row).
    match width {
        0 => {}
        1 => copy_rows_of::<1>(destination, source, indices),
        2 => copy_rows_of::<2>(destination, source, indices),
        3 => copy_rows_of::<3>(destination, source, indices),
        4 => copy_rows_of::<4>(destination, source, indices),
        _ => {
            for (row, &i) in destination.chunks_exact_mut(width).zip(indices) {
                row.copy_from_slice(&source[i * width..(i + 1) * width]);
            }
        }
    }
}

/// [`copy_rows`] for rows of `W` values.
#[inline]
fn copy_rows_of<const W: usize>(destination: &mut [f64], source: &[f64], indices: &[usize]) {
    let (rows, _) = destination.as_chunks_mut::<W>();
    let (from, _) = source.as_chunks::<W>();
    for (row, &i) in rows.iter_mut().zip(indices) {
        *row = from[i];
    }
}

/// `destination.copy_from_slice(source)`, with rows of up to four values copied in place
/// rather than by a call to `memcpy` (which costs more than the copy for a few values: the
/// operators' children and survival copy rows of two or three values thousands of times per
/// run). Panics when the lengths differ, as `copy_from_slice`.
#[inline]
pub(crate) fn copy_row(destination: &mut [f64], source: &[f64]) {
    match (destination, source) {
        ([d0], [s0]) => *d0 = *s0,
        ([d0, d1], [s0, s1]) => {
            *d0 = *s0;
            *d1 = *s1;
        }
        ([d0, d1, d2], [s0, s1, s2]) => {
            *d0 = *s0;
            *d1 = *s1;
            *d2 = *s2;
        }
        ([d0, d1, d2, d3], [s0, s1, s2, s3]) => {
            *d0 = *s0;
            *d1 = *s1;
            *d2 = *s2;
            *d3 = *s3;
        }
        (destination, source) => destination.copy_from_slice(source),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `# Panics` sections: a row past the end panics, also after a truncation, except
    /// for a width of 0.
    #[test]
    fn a_row_past_the_end_panics() {
        let mut p = sample();
        p.truncate(1);
        let accesses: [fn(&Population); 7] = [
            |p| assert!(p.variables(1).is_empty()),
            |p| assert!(p.objectives(1).is_empty()),
            |p| assert!(p.constraints(1).is_empty()),
            |p| assert!(p.violation(1).is_nan()),
            |p| assert!(p.is_feasible(1)),
            |p| assert!(p.get(1).variables.is_empty()),
            |p| assert!(p.select(&[0, 1]).is_empty()),
        ];
        for access in accesses {
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| access(&p)));
            assert!(result.is_err());
        }
        let unconstrained = Population::new(1, 1, 0);
        assert!(unconstrained.constraints(3).is_empty());
    }

    #[test]
    fn copy_row_copies_every_length() {
        for len in 0..7 {
            let source: Vec<f64> = (0..len).map(|k| k as f64 - 0.5).collect();
            let mut destination = vec![f64::NAN; len];
            copy_row(&mut destination, &source);
            assert_eq!(destination, source);
        }
    }

    fn sample() -> Population {
        let mut p = Population::new(2, 2, 1);
        p.push(&[1.0, 2.0], &[3.0, 4.0], &[0.5], 0.5).unwrap();
        p.push(&[5.0, 6.0], &[7.0, 8.0], &[-1.0], 0.0).unwrap();
        p
    }

    #[test]
    fn the_csv_has_the_header_then_objectives_and_variables_exactly() {
        let mut p = sample();
        p.push(&[f64::NAN, -0.0], &[f64::INFINITY, 0.1 + 0.2], &[1.0], 1.0)
            .unwrap();
        let mut csv = Vec::new();
        p.write_csv(&mut csv).unwrap();
        let text = String::from_utf8(csv).unwrap();
        assert_eq!(
            text,
            "f1,f2,x1,x2\n3.0,4.0,1.0,2.0\n7.0,8.0,5.0,6.0\ninf,0.30000000000000004,NaN,-0.0\n"
        );
        // Every value reads back to the same bits.
        for (line, row) in text.lines().skip(1).zip(p.iter()) {
            let read: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            let written: Vec<f64> = row
                .objectives
                .iter()
                .chain(row.variables)
                .copied()
                .collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&read), bits(&written));
        }
        let mut empty = Vec::new();
        Population::new(3, 1, 0).write_csv(&mut empty).unwrap();
        assert_eq!(empty, b"f1,x1,x2,x3\n");
        assert!(Population::is_csv_header("f1,x1,x2,x3"));
        for other in [
            "", "f1", "x1", "f1,f3,x1", "f1,x2", "f1,x1,f2", "f1,x1,", " f1,x1",
        ] {
            assert!(!Population::is_csv_header(other), "{other:?}");
        }
    }

    #[test]
    fn rows_are_addressed_by_index() {
        let p = sample();
        assert_eq!(p.len(), 2);
        assert_eq!(p.variables(1), &[5.0, 6.0]);
        assert_eq!(p.objectives(0), &[3.0, 4.0]);
        assert_eq!(p.constraints(1), &[-1.0]);
        assert!(!p.is_feasible(0) && p.is_feasible(1));
        assert_eq!(p.feasible_count(), 1);
        assert_eq!(p.min_violation(), Some(0.0));
    }

    #[test]
    fn push_rejects_wrong_lengths() {
        let mut p = Population::new(2, 2, 1);
        assert_eq!(
            p.push(&[1.0], &[3.0, 4.0], &[0.5], 0.5),
            Err(MooError::DimensionMismatch {
                what: "decision vector",
                expected: 2,
                actual: 1
            })
        );
        assert!(p.is_empty());
    }

    #[test]
    fn select_copies_rows_in_order() {
        let p = sample();
        let q = p.select(&[1, 0, 1]);
        assert_eq!(q.len(), 3);
        assert_eq!(q.objectives(0), &[7.0, 8.0]);
        assert_eq!(q.objectives(1), &[3.0, 4.0]);
    }

    #[test]
    fn extend_rejects_other_shapes() {
        let mut p = sample();
        let q = Population::new(3, 2, 1);
        assert!(matches!(
            p.extend_from(&q),
            Err(MooError::DimensionMismatch { .. })
        ));
        let r = sample();
        p.extend_from(&r).unwrap();
        assert_eq!(p.len(), 4);
        assert_eq!(p.variables(3), &[5.0, 6.0]);
    }

    #[test]
    fn truncate_and_resize_keep_the_invariant() {
        let mut p = sample();
        p.truncate(1);
        assert_eq!(p.len(), 1);
        assert_eq!(p.all_objectives().len(), 2);
        p.resize(3);
        assert_eq!(p.all_variables().len(), 6);
        assert_eq!(p.violations().len(), 3);
    }

    #[test]
    fn retain_compacts_in_order() {
        let mut p = sample();
        p.extend_from(&sample()).unwrap();
        p.retain(|i| i % 2 == 1);
        assert_eq!(p.len(), 2);
        assert_eq!(p.variables(0), &[5.0, 6.0]);
        assert_eq!(p.variables(1), &[5.0, 6.0]);
        assert_eq!(p.violations(), &[0.0, 0.0]);
    }

    #[test]
    fn retain_keeps_every_column_as_select_does() {
        // Rows of widths 0 to 6, distinct values.
        for (nv, no, nc) in [(1, 2, 0), (3, 1, 4), (6, 5, 2)] {
            let mut p = Population::new(nv, no, nc);
            for i in 0..9 {
                let row = |w: usize, base: f64| -> Vec<f64> {
                    (0..w).map(|t| base + (10 * i + t) as f64).collect()
                };
                let g = row(nc, 0.5);
                let violation = g.iter().map(|v| v.max(0.0)).sum();
                p.push(&row(nv, 0.0), &row(no, 0.25), &g, violation)
                    .unwrap();
            }
            let keep = |i: usize| i % 3 != 1 && i != 0;
            let kept: Vec<usize> = (0..9).filter(|&i| keep(i)).collect();
            let expected = p.select(&kept);
            p.retain(keep);
            assert_eq!(p, expected, "widths {nv}, {no}, {nc}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trip_and_validation() {
        let p = sample();
        let json = serde_json::to_string(&p).unwrap();
        let back: Population = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
        let bad = json.replace("\"violations\":[0.5,0.0]", "\"violations\":[0.5]");
        assert!(serde_json::from_str::<Population>(&bad).is_err());
    }
}
