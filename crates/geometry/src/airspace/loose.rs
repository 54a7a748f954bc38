//! The loose grid of the zone index (`index.rs`) for zones of one size class (their bounding
//! discs' radii within a factor of [`CLASS_RATIO`]): every zone is listed exactly once, in the
//! cell of its bounding disc's centre. A query visits, column by column, the cells whose
//! centres may lie within the largest reach of the segment: in a column, the rows between
//! the segment's lowest and highest point over the column's x range widened by the reach.
//! The cells are laid out column after column, so those rows are one contiguous run of zone
//! records: no per-cell work, no zone met twice. The rejects and margins are those of
//! `index.rs`. For zones of one size this searches fewer records than a grid listing each
//! zone in every cell it meets (measured: docs/benchmarks.md, "No-fly zones"); for zones of
//! many sizes it would search every segment as far as the largest zone reaches.

use super::index::{Candidates, Segment, cell_index};
use crate::airspace::Zone;

/// Zones whose reaches differ by more than this factor are not put into one loose grid.
pub(super) const CLASS_RATIO: f64 = 4.0;

/// The most cells of the grid per zone (the cells grow until it holds).
const CELLS_PER_ZONE: f64 = 16.0;

/// The cell width as a multiple of `1 / sqrt(density)`, the zones' mean spacing: the cost of a
/// query is about `c_column L / s + c_zone rho L (s (1 + 1 / ROW_SPLIT) + 2 R)` for a diagonal
/// segment of length `L` (columns crossed, zones in the visited cells), smallest near
/// `s = sqrt(c_column / (c_zone rho (1 + 1 / ROW_SPLIT)))`.
const CELL_SPACING: f64 = 0.9;

/// A cell's width over its height: a column's rows follow the segment's line more closely,
/// at no cost (they are one run of records).
const ROW_SPLIT: f64 = 4.0;

/// A zone as the index tests it: its bounding disc and its vertical band.
#[derive(Debug, Clone, Copy, Default)]
struct Probe {
    /// The disc's centre (the ground box's centre).
    x: f64,
    y: f64,
    /// The disc's radius: no point of the footprint is farther from the centre.
    reach: f64,
    lower: f64,
    upper: f64,
    /// The zone's index.
    id: u32,
}

/// `round(v)` (to nearest, ties to even) for `v` in `[-0.5, 2^51)`, as an index (`-0.5` gives
/// 0): adding `1.5 2^52` leaves the rounded integer in the low bits of the sum's mantissa,
/// three instructions where a saturating float-to-integer cast takes more than ten (run per
/// column of every query).
#[inline]
fn nearest(v: f64) -> usize {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    ((v + SHIFT).to_bits().wrapping_sub(SHIFT.to_bits())) as usize
}

/// The loose grid: the zones of one size class by the cell of their centre, column-major.
#[derive(Debug, Clone, Default)]
pub(super) struct LooseGrid {
    origin: [f64; 2],
    /// `1 /` the cell's width and height.
    inverse: [f64; 2],
    columns: usize,
    rows: usize,
    /// `rows - 1`.
    last_row: f64,
    /// The largest reach of the zones.
    reach: f64,
    /// Whether a zone has a floor or a ceiling (otherwise the vertical test is
    /// skipped).
    banded: bool,
    /// `starts[k]..starts[k + 1]` of `probes` are the zones of cell `k = column * rows +
    /// row`.
    starts: Vec<u32>,
    probes: Vec<Probe>,
}

impl LooseGrid {
    /// The grid of `ids` (the zones of one class, in ascending order).
    pub(super) fn new(zones: &[Zone], ids: &[usize]) -> Self {
        let probes: Vec<Probe> = ids
            .iter()
            .map(|&id| {
                let zone = &zones[id];
                let [x_min, y_min, x_max, y_max] = zone.bounds();
                Probe {
                    x: 0.5 * (x_min + x_max),
                    y: 0.5 * (y_min + y_max),
                    reach: zone.reach(),
                    lower: zone.lower(),
                    upper: zone.upper(),
                    id: u32::try_from(id).unwrap_or(u32::MAX),
                }
            })
            .collect();
        let reach = probes.iter().fold(0.0f64, |m, p| m.max(p.reach));
        let banded = probes
            .iter()
            .any(|p| p.lower.is_finite() || p.upper.is_finite());
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for probe in &probes {
            (x0, y0) = (x0.min(probe.x), y0.min(probe.y));
            (x1, y1) = (x1.max(probe.x), y1.max(probe.y));
        }
        let (width, height) = (x1 - x0, y1 - y0);
        // The area the centres spread over, at least one reach square per zone (centres in
        // a line, or one zone).
        let n = probes.len() as f64;
        let area = (width * height)
            .max(n * reach * reach)
            .max(f64::MIN_POSITIVE);
        let mut cell = (CELL_SPACING * (area / n).sqrt()).max(f64::MIN_POSITIVE);
        let (columns, rows) = loop {
            let columns = (width / cell).floor() + 1.0;
            let rows = (height * ROW_SPLIT / cell).floor() + 1.0;
            if columns * rows <= CELLS_PER_ZONE * n + ROW_SPLIT {
                break (columns as usize, rows as usize);
            }
            cell *= 1.25;
        };
        let inverse = [1.0 / cell, ROW_SPLIT / cell];
        let cell_of = |p: &Probe| {
            cell_index((p.x - x0) * inverse[0], columns) * rows
                + cell_index((p.y - y0) * inverse[1], rows)
        };
        let mut starts = vec![0u32; columns * rows + 1];
        for probe in &probes {
            starts[cell_of(probe) + 1] += 1;
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        let mut fill = starts.clone();
        let mut sorted = vec![Probe::default(); probes.len()];
        for probe in &probes {
            let slot = &mut fill[cell_of(probe)];
            sorted[*slot as usize] = *probe;
            *slot += 1;
        }
        Self {
            origin: [x0, y0],
            inverse,
            columns,
            rows,
            last_row: (rows - 1) as f64,
            reach,
            banded,
            starts,
            probes: sorted,
        }
    }

    /// Pushes onto `found` every zone of the grid whose centre may lie within its reach of
    /// the ground box of `segment` and whose band meets the segment's altitudes.
    #[inline]
    pub(super) fn collect_box(&self, segment: &Segment, found: &mut Candidates) {
        self.scan(segment, true, |probe| {
            if probe.upper >= segment.z_low && probe.lower <= segment.z_high {
                found.push_new(probe.id);
            }
        });
    }

    /// Calls `enter(zone index)` for every zone of the grid whose centre may lie within its
    /// reach of the ground segment of `segment` and that the segment's rejects keep, in the
    /// grid's order, each once: the caller clips them at once, with no candidate list
    /// between.
    #[inline]
    pub(super) fn each_near(&self, segment: &Segment, mut enter: impl FnMut(u32)) {
        let margin = segment.margin + 1e-9 * self.reach;
        // One loop, the band skipped by a flag (a second loop for the banded grids measured
        // 1.5 % more instructions a path on the octagons).
        self.scan(segment, false, |probe| {
            if self.keeps(segment, probe, margin) {
                enter(probe.id);
            }
        });
    }

    /// Whether `probe` passes the segment's rejects: its band meets the segment's altitudes
    /// (skipped when no zone has a floor or a ceiling) and its disc is not certainly clear.
    #[inline]
    fn keeps(&self, segment: &Segment, probe: &Probe, margin: f64) -> bool {
        (!self.banded || (probe.upper >= segment.z_low && probe.lower <= segment.z_high))
            && !segment.misses(probe.x, probe.y, probe.reach, margin)
    }

    /// Calls `each` for every zone record of the cells whose centres may lie within the
    /// largest reach of the ground segment of `segment` (or of its box, `boxed`), each
    /// record once, column by column.
    #[inline]
    fn scan(&self, segment: &Segment, boxed: bool, mut each: impl FnMut(&Probe)) {
        let margin = segment.margin + 1e-9 * self.reach;
        let [inverse_x, inverse_y] = self.inverse;
        // In cell units from the origin, x increasing along the segment.
        let [ox, oy] = self.origin;
        let (widen_x, widen_y) = (
            (self.reach + margin) * inverse_x,
            (self.reach + margin) * inverse_y,
        );
        let (gx0, gx1) = (
            (segment.bounds[0] - ox) * inverse_x,
            (segment.bounds[2] - ox) * inverse_x,
        );
        let (gy0, gy1) = (
            (segment.x_ordered_y[0] - oy) * inverse_y,
            (segment.x_ordered_y[1] - oy) * inverse_y,
        );
        let (y_min, y_max) = if gy0 < gy1 { (gy0, gy1) } else { (gy1, gy0) };
        // The rows of column `c`: the segment's y over the x of the column's centres widened
        // by the reach, `[c - widen_x, c + 1 + widen_x]`, within the segment's own y range (a
        // vertical segment or the box: all of it), widened by the reach, within the grid.
        // Each bound is the line at an x offset from the segment's end, `origin + (c -
        // shift) slope`: a rounding of the offset only moves the x it is taken at (by far
        // less than the margin in `widen_x`), and the product's rounding is relative to a
        // value within the segment's rise wherever the bound is not clamped, so a steep
        // segment's large slope adds no error.
        //
        // Row `r` holds the centres at `[r, r + 1)` in cell units, and the top row's reach
        // past `last_row`: the bounds are clamped to `[0, last_row]` only after the test for
        // a segment wholly above or below every centre (clamping the ceiling first lost the
        // top row's zones for a segment or a point north of `last_row` within their reach).
        let (floor, ceiling) = (y_min - widen_y, y_max + widen_y);
        let (last_row, past) = (self.last_row, self.last_row + 1.0);
        if floor >= past || ceiling < 0.0 {
            // Above or below every row.
            return;
        }
        let (floor, ceiling) = (floor.clamp(0.0, last_row), ceiling.min(last_row));
        let slope = segment.slope() * (inverse_y / inverse_x);
        let (low_origin, low_shift, high_origin, high_shift, slope) = if boxed || !slope.is_finite()
        {
            (floor, 0.0, ceiling, 0.0, 0.0)
        } else if slope >= 0.0 {
            (
                gy0 - widen_y,
                gx0 + widen_x,
                gy0 + widen_y,
                gx0 - 1.0 - widen_x,
                slope,
            )
        } else {
            (
                gy0 - widen_y,
                gx0 - 1.0 - widen_x,
                gy0 + widen_y,
                gx0 + widen_x,
                slope,
            )
        };
        let first = cell_index(gx0 - widen_x, self.columns);
        let last = cell_index(gx1 + widen_x, self.columns);
        let rows = self.rows;
        let starts = &self.starts[..];
        let mut c = first as f64;
        let mut base = first * rows;
        // `last < columns`: no overflow (and an exclusive range is the cheaper loop).
        for _ in first..last + 1 {
            let mut low = low_origin + (c - low_shift) * slope;
            let mut high = high_origin + (c - high_shift) * slope;
            c += 1.0;
            let column = base;
            base += rows;
            // A line's rows above the top row's centres (`low >= past`), then `low` in
            // `[floor, last_row]` and `high` at most `ceiling`; an empty range of rows.
            // (Compares, not `f64::max`/`min`, whose NaN handling costs instructions.)
            if low >= past {
                continue;
            }
            if low < floor {
                low = floor;
            } else if low > last_row {
                low = last_row;
            }
            if high > ceiling {
                high = ceiling;
            }
            if low > high {
                continue;
            }
            // Rows `round(low - 1/2)` (the floor, or one below it: at least 0 since `low >=
            // 0`) to `round(high)` (the floor, or one above it: at most `rows - 1`, an
            // integer, since `high <= rows - 1`).
            let (Some(&start), Some(&stop)) = (
                starts.get(column + nearest(low - 0.5)),
                starts.get(column + nearest(high) + 1),
            ) else {
                continue;
            };
            let Some(probes) = self.probes.get(start as usize..stop as usize) else {
                continue;
            };
            for probe in probes {
                each(probe);
            }
        }
    }
}
