//! Terrain clearance along a trajectory segment: the paper's sampled check (Section 3.2.2 (5):
//! `H_tr >= H_gr + h_min` at the end points of k equal parts) and an exact check over every
//! grid cell the segment's ground projection crosses.

use nalgebra::Point3;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::{HeightGrid, HeightLookup, OutsidePolicy, cell_index, edge};

/// The lowest clearance (altitude minus terrain height) along a segment and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct SegmentClearance {
    /// The minimum of `altitude - terrain height` (negative: the segment is below the terrain).
    pub minimum: f64,
    /// The segment parameter `t` in `[0, 1]` of the minimum (`0` at the start).
    pub parameter: f64,
    /// The segment's point at `parameter` (its `z` is the altitude).
    pub point: Point3<f64>,
    /// The terrain height used there.
    pub terrain_height: f64,
}

impl SegmentClearance {
    /// Whether the segment keeps at least `h_min` above the terrain (`H_tr >= H_gr + h_min`).
    #[must_use]
    pub fn clears(&self, h_min: f64) -> bool {
        self.minimum >= h_min
    }

    /// How far the segment dips below `terrain + h_min` (0 when it clears).
    #[must_use]
    pub fn shortfall(&self, h_min: f64) -> f64 {
        (h_min - self.minimum).max(0.0)
    }
}

/// The lowest clearance along a path and the segment it lies on.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct PathClearance {
    /// 0-based index of the segment (segment `i` joins nodes `i` and `i + 1`).
    pub segment: usize,
    /// The clearance on that segment.
    pub clearance: SegmentClearance,
}

/// How the clearance of a segment is checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum ClearanceMethod {
    /// The paper's check at the `parts + 1` end points of `parts` equal parts.
    Sampled {
        /// The paper's k (at least 1).
        parts: usize,
    },
    /// Every cell the segment crosses, exactly.
    Exact,
}

impl Default for ClearanceMethod {
    /// The paper's scenario: 10 equal parts.
    fn default() -> Self {
        ClearanceMethod::Sampled { parts: 10 }
    }
}

/// The point of the segment at parameter `t`, by one formula everywhere (exact at both ends).
#[inline]
pub(crate) fn lerp(start: &Point3<f64>, end: &Point3<f64>, t: f64) -> Point3<f64> {
    if t >= 1.0 {
        *end
    } else {
        start + (end - start) * t
    }
}

pub(crate) fn check_point(point: &Point3<f64>) -> Result<()> {
    if point.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinitePoint {
            x: point.x,
            y: point.y,
            z: point.z,
        })
    }
}

/// The running minimum; the first of equal minima wins.
pub(crate) struct Lowest {
    minimum: f64,
    parameter: f64,
    terrain_height: f64,
}

impl Lowest {
    pub(crate) fn new() -> Self {
        Lowest {
            minimum: f64::INFINITY,
            parameter: 0.0,
            terrain_height: 0.0,
        }
    }

    /// The lowest clearance offered so far (infinite before any).
    pub(crate) fn minimum(&self) -> f64 {
        self.minimum
    }

    #[inline]
    pub(crate) fn offer(&mut self, clearance: f64, parameter: f64, terrain_height: f64) {
        if clearance < self.minimum {
            self.minimum = clearance;
            self.parameter = parameter;
            self.terrain_height = terrain_height;
        }
    }

    pub(crate) fn finish(self, start: &Point3<f64>, end: &Point3<f64>) -> SegmentClearance {
        SegmentClearance {
            minimum: self.minimum,
            parameter: self.parameter,
            point: lerp(start, end, self.parameter),
            terrain_height: self.terrain_height,
        }
    }
}

/// The cell lines along one axis for a traversal: cells `0..count`, inner lines
/// `edge(origin, spacing, k)` for `k = 1..count`; the first and last cells extend to infinity
/// (index clamping), which is what the clamp policy and the outer half cell of bilinear need.
#[derive(Clone, Copy)]
pub(crate) struct Lines {
    pub(crate) origin: f64,
    pub(crate) spacing: f64,
    pub(crate) inv_spacing: f64,
    pub(crate) count: usize,
}

impl Lines {
    #[inline]
    fn index(&self, v: f64) -> usize {
        cell_index(v, self.origin, self.spacing, self.inv_spacing, self.count)
    }

    #[inline]
    fn edge(&self, k: usize) -> f64 {
        edge(self.origin, self.spacing, k)
    }

    /// Whether `v` lies exactly on the inner line below cell `index`.
    #[inline]
    fn on_lower_line(&self, index: usize, v: f64) -> bool {
        index >= 1 && v == self.edge(index)
    }

    /// The parameter at which a coordinate `a + t d` leaves cell `index`, infinite if never.
    #[inline]
    fn next_crossing(&self, index: usize, a: f64, d: f64) -> f64 {
        if d > 0.0 && index + 1 < self.count {
            (self.edge(index + 1) - a) / d
        } else if d < 0.0 && index >= 1 {
            (self.edge(index) - a) / d
        } else {
            f64::INFINITY
        }
    }
}

/// Visit every cell the ground projection of `start -> end` crosses for `t` in `[t0, t1]`,
/// calling `visit(column, row, t_enter, t_leave)`. A point on a cell edge or corner belongs to
/// every cell around it (zero-length pieces), so the visited pieces cover the closure of each
/// cell: the exact check is then never less strict than a lookup by any edge rule.
pub(crate) fn traverse(
    x_lines: &Lines,
    y_lines: &Lines,
    start: &Point3<f64>,
    end: &Point3<f64>,
    (t0, t1): (f64, f64),
    visit: &mut impl FnMut(usize, usize, f64, f64),
) {
    let dx = end.x - start.x;
    let dy = end.y - start.y;
    let first = lerp(start, end, t0);
    let mut ix = x_lines.index(first.x);
    let mut iy = y_lines.index(first.y);
    // Moving up from a point on a line: start in the cell below so that it is visited too.
    if dx > 0.0 && x_lines.on_lower_line(ix, first.x) {
        ix -= 1;
    }
    if dy > 0.0 && y_lines.on_lower_line(iy, first.y) {
        iy -= 1;
    }
    // A segment running along a line touches the cells on both sides of it: walked in the
    // order (ix, iy), (ix, iy - 1), (ix - 1, iy), (ix - 1, iy - 1), as far as they exist.
    let along_x = dx == 0.0 && x_lines.on_lower_line(ix, first.x);
    let along_y = dy == 0.0 && y_lines.on_lower_line(iy, first.y);
    let span = (t0, t1);
    walk(x_lines, y_lines, start, (dx, dy), (ix, iy), span, visit);
    if along_y {
        walk(x_lines, y_lines, start, (dx, dy), (ix, iy - 1), span, visit);
    }
    if along_x {
        walk(x_lines, y_lines, start, (dx, dy), (ix - 1, iy), span, visit);
        if along_y {
            walk(
                x_lines,
                y_lines,
                start,
                (dx, dy),
                (ix - 1, iy - 1),
                span,
                visit,
            );
        }
    }
}

fn walk(
    x_lines: &Lines,
    y_lines: &Lines,
    start: &Point3<f64>,
    (dx, dy): (f64, f64),
    (mut ix, mut iy): (usize, usize),
    (t0, t1): (f64, f64),
    visit: &mut impl FnMut(usize, usize, f64, f64),
) {
    let step = |index: usize, d: f64| if d > 0.0 { index + 1 } else { index - 1 };
    let mut t = t0;
    // Each pass moves one index one step towards its bound: the loop ends after at most
    // count_x + count_y passes; the guard only protects against a logic error.
    let mut guard = x_lines.count + y_lines.count + 4;
    // The next crossing of each axis, recomputed only when that axis steps (the same floats
    // as recomputing both every pass: one division per cell instead of two).
    let mut tx = x_lines.next_crossing(ix, start.x, dx);
    let mut ty = y_lines.next_crossing(iy, start.y, dy);
    loop {
        let crossing = tx.min(ty);
        if crossing > t1 || guard == 0 {
            visit(ix, iy, t, t1);
            return;
        }
        let crossing = crossing.max(t);
        visit(ix, iy, t, crossing);
        t = crossing;
        guard -= 1;
        if tx == ty {
            // Through a corner: the two cells beside the diagonal touch it too.
            visit(step(ix, dx), iy, t, t);
            visit(ix, step(iy, dy), t, t);
            ix = step(ix, dx);
            iy = step(iy, dy);
            tx = x_lines.next_crossing(ix, start.x, dx);
            ty = y_lines.next_crossing(iy, start.y, dy);
        } else if tx < ty {
            ix = step(ix, dx);
            tx = x_lines.next_crossing(ix, start.x, dx);
        } else {
            iy = step(iy, dy);
            ty = y_lines.next_crossing(iy, start.y, dy);
        }
    }
}

impl HeightGrid {
    /// The paper's sampled clearance: the minimum of `altitude - height` at the `parts + 1` end
    /// points `t = i / parts` of `parts` equal parts of the segment, end points included
    /// (Section 3.2.2 (5), k = `parts`). Heights are looked up by `lookup` under the grid's
    /// outside-extent policy.
    ///
    /// # Errors
    /// [`Error::InvalidParts`] for `parts == 0`, [`Error::NonFinitePoint`], and the lookup's
    /// errors ([`Error::OutsideExtent`] under [`OutsidePolicy::Error`]).
    pub fn sampled_clearance(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        parts: usize,
        lookup: HeightLookup,
    ) -> Result<SegmentClearance> {
        if parts == 0 {
            return Err(Error::InvalidParts { parts, minimum: 1 });
        }
        check_point(start)?;
        check_point(end)?;
        let mut lowest = Lowest::new();
        for i in 0..=parts {
            let t = i as f64 / parts as f64;
            let point = lerp(start, end, t);
            let height = self.height_at(point.x, point.y, lookup)?;
            lowest.offer(point.z - height, t, height);
        }
        Ok(lowest.finish(start, end))
    }

    /// The heights under the `parts + 1` sample points of [`HeightGrid::sampled_clearance`]
    /// into `heights` (cleared first). They depend on the segment's ground projection only, so
    /// a caller that checks the same projection at several altitudes (the feasible
    /// initialiser's repairs) looks them up once and passes them to
    /// [`HeightGrid::sampled_clearance_from_heights`].
    ///
    /// # Errors
    /// As [`HeightGrid::sampled_clearance`].
    pub fn sampled_heights(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        parts: usize,
        lookup: HeightLookup,
        heights: &mut Vec<f64>,
    ) -> Result<()> {
        if parts == 0 {
            return Err(Error::InvalidParts { parts, minimum: 1 });
        }
        check_point(start)?;
        check_point(end)?;
        heights.clear();
        for i in 0..=parts {
            let point = lerp(start, end, i as f64 / parts as f64);
            heights.push(self.height_at(point.x, point.y, lookup)?);
        }
        Ok(())
    }

    /// [`HeightGrid::sampled_clearance`] of `start -> end` from the heights under its sample
    /// points ([`HeightGrid::sampled_heights`] of a segment with the same ground projection):
    /// the same result, bit for bit, without the lookups.
    ///
    /// # Errors
    /// [`Error::InvalidParts`] for fewer than two heights, [`Error::NonFinitePoint`].
    pub fn sampled_clearance_from_heights(
        start: &Point3<f64>,
        end: &Point3<f64>,
        heights: &[f64],
    ) -> Result<SegmentClearance> {
        let parts = heights.len().saturating_sub(1);
        if parts == 0 {
            return Err(Error::InvalidParts { parts, minimum: 1 });
        }
        check_point(start)?;
        check_point(end)?;
        let mut lowest = Lowest::new();
        for (i, &height) in heights.iter().enumerate() {
            let t = i as f64 / parts as f64;
            let point = lerp(start, end, t);
            lowest.offer(point.z - height, t, height);
        }
        Ok(lowest.finish(start, end))
    }

    /// The exact clearance: the minimum of `altitude - height` over the whole segment.
    ///
    /// The segment's ground projection is walked cell by cell (Amanatides-Woo). With
    /// [`HeightLookup::Cell`] the height is constant in a cell and the altitude linear, so the
    /// minimum over each crossed piece is at one of its ends; a point on a cell edge counts for
    /// every cell around it (the upper envelope of the closed cells), so this check is never
    /// less strict than [`HeightGrid::sampled_clearance`]. With [`HeightLookup::Bilinear`] the
    /// walk is over the cells between cell centres, where the height along the segment is a
    /// quadratic in the parameter: each piece's minimum is at an end or at the quadratic's
    /// vertex. Outside the extent the grid's [`OutsidePolicy`] applies: an error if either end
    /// point is outside, the clamped terrain, or the constant value.
    ///
    /// # Errors
    /// [`Error::NonFinitePoint`]; [`Error::OutsideExtent`] under [`OutsidePolicy::Error`].
    pub fn exact_clearance(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        lookup: HeightLookup,
    ) -> Result<SegmentClearance> {
        check_point(start)?;
        check_point(end)?;
        let mut lowest = Lowest::new();
        if let Some(span) = self.inside_span(start, end, &mut lowest)? {
            match lookup {
                HeightLookup::Cell => self.exact_cell(start, end, span, &mut lowest),
                HeightLookup::Bilinear => self.exact_bilinear(start, end, span, &mut lowest),
            }
        }
        Ok(lowest.finish(start, end))
    }

    /// The part of the exact check outside the extent, by the grid's [`OutsidePolicy`]: an
    /// error if an end point is outside ([`OutsidePolicy::Error`]); the pieces outside offered
    /// at the constant value ([`OutsidePolicy::Value`]). Returns the parameter span whose
    /// cells are to be walked (all of `[0, 1]` under the clamp policy), if any.
    pub(crate) fn inside_span(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        lowest: &mut Lowest,
    ) -> Result<Option<(f64, f64)>> {
        Ok(match self.outside_policy() {
            OutsidePolicy::Error => {
                for point in [start, end] {
                    if !self.contains_within_rounding(point.x, point.y) {
                        return Err(self.outside_error(point.x, point.y));
                    }
                }
                Some((0.0, 1.0))
            }
            OutsidePolicy::Clamp => Some((0.0, 1.0)),
            OutsidePolicy::Value(value) => {
                let span = self.clip(start, end);
                let outside_pieces = match span {
                    None => [Some((0.0, 1.0)), None],
                    Some((t_in, t_out)) => [
                        (t_in > 0.0).then_some((0.0, t_in)),
                        (t_out < 1.0).then_some((t_out, 1.0)),
                    ],
                };
                for (ta, tb) in outside_pieces.into_iter().flatten() {
                    for t in [ta, tb] {
                        lowest.offer(lerp(start, end, t).z - value, t, value);
                    }
                }
                span
            }
        })
    }

    /// [`HeightGrid::sampled_clearance`] or [`HeightGrid::exact_clearance`] by `method`.
    ///
    /// # Errors
    /// As the chosen method.
    pub fn segment_clearance(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        method: ClearanceMethod,
        lookup: HeightLookup,
    ) -> Result<SegmentClearance> {
        match method {
            ClearanceMethod::Sampled { parts } => self.sampled_clearance(start, end, parts, lookup),
            ClearanceMethod::Exact => self.exact_clearance(start, end, lookup),
        }
    }

    /// The lowest clearance over the segments of a path of `nodes` (at least 2).
    ///
    /// # Errors
    /// [`Error::TooFewNodes`], and as [`HeightGrid::segment_clearance`].
    pub fn path_clearance(
        &self,
        nodes: &[Point3<f64>],
        method: ClearanceMethod,
        lookup: HeightLookup,
    ) -> Result<PathClearance> {
        if nodes.len() < 2 {
            return Err(Error::TooFewNodes { found: nodes.len() });
        }
        let mut best: Option<PathClearance> = None;
        for (segment, pair) in nodes.windows(2).enumerate() {
            let clearance = self.segment_clearance(&pair[0], &pair[1], method, lookup)?;
            if best.is_none_or(|b| clearance.minimum < b.clearance.minimum) {
                best = Some(PathClearance { segment, clearance });
            }
        }
        best.ok_or(Error::TooFewNodes { found: nodes.len() })
    }

    /// The parameter interval of the segment inside the closed extent (Liang-Barsky), if any.
    pub(crate) fn clip(&self, start: &Point3<f64>, end: &Point3<f64>) -> Option<(f64, f64)> {
        let (min, max) = (self.min_corner(), self.max_corner());
        let mut t_in = 0.0_f64;
        let mut t_out = 1.0_f64;
        for (a, d, low, high) in [
            (start.x, end.x - start.x, min.x, max.x),
            (start.y, end.y - start.y, min.y, max.y),
        ] {
            if d == 0.0 {
                if a < low || a > high {
                    return None;
                }
            } else {
                let (t_low, t_high) = ((low - a) / d, (high - a) / d);
                let (enter, leave) = if d > 0.0 {
                    (t_low, t_high)
                } else {
                    (t_high, t_low)
                };
                t_in = t_in.max(enter);
                t_out = t_out.min(leave);
            }
        }
        (t_in <= t_out).then_some((t_in, t_out))
    }

    /// The grid's cell lines along x and y: line `k` on the lower edge of cell `k`.
    pub(crate) fn cell_lines(&self) -> (Lines, Lines) {
        let spec = self.spec();
        let (inv_dx, inv_dy) = self.inv_cell_sizes();
        (
            Lines {
                origin: spec.origin.x,
                spacing: spec.cell_size_x,
                inv_spacing: inv_dx,
                count: spec.columns,
            },
            Lines {
                origin: spec.origin.y,
                spacing: spec.cell_size_y,
                inv_spacing: inv_dy,
                count: spec.rows,
            },
        )
    }

    pub(crate) fn exact_cell(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        span: (f64, f64),
        lowest: &mut Lowest,
    ) {
        let (x_lines, y_lines) = self.cell_lines();
        let heights = self.heights();
        let columns = self.spec().columns;
        let dz = end.z - start.z;
        traverse(
            &x_lines,
            &y_lines,
            start,
            end,
            span,
            &mut |ix, iy, ta, tb| {
                let height = heights[iy * columns + ix];
                // Altitude is linear in t and the height constant: the minimum is at an end.
                let (t, z) = if dz >= 0.0 {
                    (ta, lerp(start, end, ta).z)
                } else {
                    (tb, lerp(start, end, tb).z)
                };
                lowest.offer(z - height, t, height);
            },
        );
    }

    pub(crate) fn exact_bilinear(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        span: (f64, f64),
        lowest: &mut Lowest,
    ) {
        let (inv_dx, inv_dy) = self.inv_cell_sizes();
        let spec = self.spec();
        let (columns, rows) = (spec.columns, spec.rows);
        // Cells between centres: line k sits on the centre of cell k - 1.
        let x_lines = Lines {
            origin: spec.origin.x - 0.5 * spec.cell_size_x,
            spacing: spec.cell_size_x,
            inv_spacing: inv_dx,
            count: columns + 1,
        };
        let y_lines = Lines {
            origin: spec.origin.y - 0.5 * spec.cell_size_y,
            spacing: spec.cell_size_y,
            inv_spacing: inv_dy,
            count: rows + 1,
        };
        let heights = self.heights();
        traverse(
            &x_lines,
            &y_lines,
            start,
            end,
            span,
            &mut |kx, ky, ta, tb| {
                let patch = Patch::new(self, heights, kx, ky, inv_dx, inv_dy);
                let a = lerp(start, end, ta);
                let b = lerp(start, end, tb);
                let (fxa, fya) = patch.fractions(a.x, a.y);
                let (fxb, fyb) = patch.fractions(b.x, b.y);
                let ha = patch.height(fxa, fya);
                let hb = patch.height(fxb, fyb);
                lowest.offer(a.z - ha, ta, ha);
                lowest.offer(b.z - hb, tb, hb);
                // clearance(s) = z(s) - h(s), s in [0, 1] over the piece; h is bilinear in
                // (fx, fy), both linear in s, so the clearance is A s^2 + B s + C.
                let (bx, by) = (fxb - fxa, fyb - fya);
                let quadratic = -patch.c3 * bx * by;
                if quadratic > 0.0 {
                    let linear = (b.z - a.z)
                        - (patch.c1 * bx + patch.c2 * by + patch.c3 * (fxa * by + bx * fya));
                    let s = -linear / (2.0 * quadratic);
                    if s > 0.0 && s < 1.0 {
                        let t = ta + s * (tb - ta);
                        let p = lerp(start, end, t);
                        let (fx, fy) = patch.fractions(p.x, p.y);
                        let h = patch.height(fx, fy);
                        lowest.offer(p.z - h, t, h);
                    }
                }
            },
        );
    }
}

/// The bilinear patch between four cell centres (or fewer at the outer half cell, where an
/// axis is constant), in the form `h = c0 + c1 fx + c2 fy + c3 fx fy`.
struct Patch {
    centre_x: f64,
    centre_y: f64,
    inv_dx: f64,
    inv_dy: f64,
    vary_x: bool,
    vary_y: bool,
    c0: f64,
    c1: f64,
    c2: f64,
    c3: f64,
}

impl Patch {
    #[inline]
    fn new(
        grid: &HeightGrid,
        heights: &[f64],
        kx: usize,
        ky: usize,
        inv_dx: f64,
        inv_dy: f64,
    ) -> Self {
        let spec = grid.spec();
        let (columns, rows) = (spec.columns, spec.rows);
        let i0 = kx.saturating_sub(1).min(columns - 1);
        let i1 = kx.min(columns - 1);
        let j0 = ky.saturating_sub(1).min(rows - 1);
        let j1 = ky.min(rows - 1);
        let h00 = heights[j0 * columns + i0];
        let h10 = heights[j0 * columns + i1];
        let h01 = heights[j1 * columns + i0];
        let h11 = heights[j1 * columns + i1];
        let centre = spec.cell_centre(i0, j0);
        Patch {
            centre_x: centre.x,
            centre_y: centre.y,
            inv_dx,
            inv_dy,
            vary_x: i1 != i0,
            vary_y: j1 != j0,
            c0: h00,
            c1: h10 - h00,
            c2: h01 - h00,
            c3: h00 - h10 - h01 + h11,
        }
    }

    #[inline]
    fn fractions(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = if self.vary_x {
            ((x - self.centre_x) * self.inv_dx).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let fy = if self.vary_y {
            ((y - self.centre_y) * self.inv_dy).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (fx, fy)
    }

    #[inline]
    fn height(&self, fx: f64, fy: f64) -> f64 {
        self.c0 + self.c1 * fx + self.c2 * fy + self.c3 * fx * fy
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// The walk as it was: both next crossings recomputed on every pass. The reference the
    /// walk that recomputes only the stepped axis must equal visit for visit, bit for bit.
    fn recomputing_walk(
        x_lines: &Lines,
        y_lines: &Lines,
        start: &Point3<f64>,
        (dx, dy): (f64, f64),
        (mut ix, mut iy): (usize, usize),
        (t0, t1): (f64, f64),
        visit: &mut impl FnMut(usize, usize, f64, f64),
    ) {
        let step = |index: usize, d: f64| if d > 0.0 { index + 1 } else { index - 1 };
        let mut t = t0;
        let mut guard = x_lines.count + y_lines.count + 4;
        loop {
            let tx = x_lines.next_crossing(ix, start.x, dx);
            let ty = y_lines.next_crossing(iy, start.y, dy);
            let crossing = tx.min(ty);
            if crossing > t1 || guard == 0 {
                visit(ix, iy, t, t1);
                return;
            }
            let crossing = crossing.max(t);
            visit(ix, iy, t, crossing);
            t = crossing;
            guard -= 1;
            if tx == ty {
                visit(step(ix, dx), iy, t, t);
                visit(ix, step(iy, dy), t, t);
                ix = step(ix, dx);
                iy = step(iy, dy);
            } else if tx < ty {
                ix = step(ix, dx);
            } else {
                iy = step(iy, dy);
            }
        }
    }

    /// The traversal as it was: the walks of the cells beside a line chosen by iterators
    /// over options, each with the recomputing walk.
    fn former_traverse(
        x_lines: &Lines,
        y_lines: &Lines,
        start: &Point3<f64>,
        end: &Point3<f64>,
        (t0, t1): (f64, f64),
        visit: &mut impl FnMut(usize, usize, f64, f64),
    ) {
        let dx = end.x - start.x;
        let dy = end.y - start.y;
        let first = lerp(start, end, t0);
        let mut ix = x_lines.index(first.x);
        let mut iy = y_lines.index(first.y);
        if dx > 0.0 && x_lines.on_lower_line(ix, first.x) {
            ix -= 1;
        }
        if dy > 0.0 && y_lines.on_lower_line(iy, first.y) {
            iy -= 1;
        }
        let x_alternatives = [
            Some(ix),
            (dx == 0.0 && x_lines.on_lower_line(ix, first.x)).then(|| ix - 1),
        ];
        let y_alternatives = [
            Some(iy),
            (dy == 0.0 && y_lines.on_lower_line(iy, first.y)).then(|| iy - 1),
        ];
        for ix in x_alternatives.into_iter().flatten() {
            for iy in y_alternatives.into_iter().flatten() {
                recomputing_walk(x_lines, y_lines, start, (dx, dy), (ix, iy), (t0, t1), visit);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// The traversal visits what the former one visited, in the same order, bit for bit
        /// (segments snapped to the lattice run along lines and through corners).
        #[test]
        fn the_traversal_visits_what_the_former_one_visited(
            (columns, rows) in (1usize..40, 1usize..40),
            (size_x, size_y) in (0.1f64..3.0, 0.1f64..3.0),
            (ua, va, ub, vb) in (-0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2),
            (snap, vertical, horizontal) in (any::<bool>(), any::<bool>(), any::<bool>()),
            (t0, t1) in (0.0f64..0.5, 0.5f64..=1.0),
        ) {
            let lines = |count: usize, size: f64| Lines {
                origin: -3.0,
                spacing: size,
                inv_spacing: 1.0 / size,
                count,
            };
            let (x_lines, y_lines) = (lines(columns, size_x), lines(rows, size_y));
            let coordinate = |u: f64, l: &Lines| {
                let u = if snap { (u * l.count as f64).round() / l.count as f64 } else { u };
                l.origin + u * l.count as f64 * l.spacing
            };
            let ub = if vertical { ua } else { ub };
            let vb = if horizontal { va } else { vb };
            let start = Point3::new(coordinate(ua, &x_lines), coordinate(va, &y_lines), 1.0);
            let end = Point3::new(coordinate(ub, &x_lines), coordinate(vb, &y_lines), 0.5);
            let (mut new, mut old) = (Vec::new(), Vec::new());
            traverse(&x_lines, &y_lines, &start, &end, (t0, t1), &mut |i, j, a, b| {
                new.push((i, j, a.to_bits(), b.to_bits()));
            });
            former_traverse(&x_lines, &y_lines, &start, &end, (t0, t1), &mut |i, j, a, b| {
                old.push((i, j, a.to_bits(), b.to_bits()));
            });
            prop_assert_eq!(new, old);
        }

        #[test]
        fn the_walk_visits_what_the_recomputing_walk_visits(
            (columns, rows) in (1usize..40, 1usize..40),
            (size_x, size_y) in (0.1f64..3.0, 0.1f64..3.0),
            (ua, va, ub, vb) in (-0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2),
            snap in any::<bool>(),
            (t0, t1) in (0.0f64..0.5, 0.5f64..=1.0),
        ) {
            let lines = |count: usize, size: f64| Lines {
                origin: -3.0,
                spacing: size,
                inv_spacing: 1.0 / size,
                count,
            };
            let (x_lines, y_lines) = (lines(columns, size_x), lines(rows, size_y));
            // Snapped to the lattice: through corners and along lines.
            let coordinate = |u: f64, l: &Lines| {
                let u = if snap { (u * l.count as f64).round() / l.count as f64 } else { u };
                l.origin + u * l.count as f64 * l.spacing
            };
            let start = Point3::new(coordinate(ua, &x_lines), coordinate(va, &y_lines), 1.0);
            let end = Point3::new(coordinate(ub, &x_lines), coordinate(vb, &y_lines), 2.0);
            let (dx, dy) = (end.x - start.x, end.y - start.y);
            let first = lerp(&start, &end, t0);
            let (ix, iy) = (x_lines.index(first.x), y_lines.index(first.y));
            let (mut new, mut old) = (Vec::new(), Vec::new());
            walk(&x_lines, &y_lines, &start, (dx, dy), (ix, iy), (t0, t1), &mut |i, j, a, b| {
                new.push((i, j, a.to_bits(), b.to_bits()));
            });
            recomputing_walk(&x_lines, &y_lines, &start, (dx, dy), (ix, iy), (t0, t1), &mut |i, j, a, b| {
                old.push((i, j, a.to_bits(), b.to_bits()));
            });
            prop_assert_eq!(new, old);
        }
    }
}
