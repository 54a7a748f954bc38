//! The spatial index of [`super::Airspace`]: loose uniform grids over the zones' bounding
//! discs (docs/geometry.md, "No-fly zones").
//!
//! Every zone is listed exactly once, in the cell of its bounding disc's centre, in the grid
//! of its size class (the zones' reaches, the discs' radii, in classes a factor of
//! [`CLASS_RATIO`] apart: a grid's query widens the segment by its largest reach, so small
//! zones are not searched for as far as the aerodromes are). A query visits, column by
//! column, the cells whose centres may lie within the reach of the segment: in a column, the
//! rows between the segment's lowest and highest point over the column's x range widened by
//! the reach. The cells are laid out column after column, so those rows are one contiguous
//! run of zone records: no per-cell work, no zone met twice, nothing to deduplicate. Each
//! record carries the zone's disc and vertical band, and a zone whose band misses the
//! segment's altitudes or whose disc misses the rectangle around the segment (the ground
//! segment widened by the reach across and along it) is rejected there, before any clip.
//!
//! Every comparison is widened by a margin of `1e-9` times the coordinates' magnitude (plus
//! `1e-9`, plus `1e-9` of the largest reach), far above the rounding of the cell arithmetic
//! and of the exact clip (a few ulp): a zone the index does not return is one whose clip gives
//! no length (tested against every zone). The candidates come in the index's order;
//! [`Candidates::sorted`] puts them in zone order.

use nalgebra::Point3;

use super::Zone;

/// Zones whose reaches differ by more than this factor go into different grids.
const CLASS_RATIO: f64 = 4.0;

/// The most cells of a level per zone (the cells grow until it holds).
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

/// The cell of grid coordinate `v` (in cells from the grid's origin) clamped to `0..n`: the
/// float-to-integer cast truncates and saturates (NaN to 0), which is the floor for the
/// non-negative values that matter and a value clamped to 0 for the others (to a signed
/// integer: one machine conversion where an unsigned one takes several).
#[inline]
fn cell_index(v: f64, n: usize) -> usize {
    (v as i64).max(0).unsigned_abs().min(n as u64 - 1) as usize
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

/// One loose grid: the zones of one size class by the cell of their centre, column-major.
#[derive(Debug, Clone, Default)]
struct Level {
    origin: [f64; 2],
    /// `1 /` the cell's width and height.
    inverse: [f64; 2],
    columns: usize,
    rows: usize,
    /// `rows - 1`.
    last_row: f64,
    /// The largest reach of the level's zones.
    reach: f64,
    /// Whether a zone of the level has a floor or a ceiling (otherwise the vertical test is
    /// skipped).
    banded: bool,
    /// `starts[k]..starts[k + 1]` of `probes` are the zones of cell `k = column * rows +
    /// row`.
    starts: Vec<u32>,
    probes: Vec<Probe>,
}

impl Level {
    /// The grid of `ids` (the zones of one class, in ascending order).
    fn new(zones: &[Zone], ids: &[usize]) -> Self {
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

    /// Pushes onto `found` every zone of the level whose centre may lie within its reach of
    /// the ground segment of `segment` (or of its box, `boxed`) and, unless `boxed`, that
    /// the segment's rejects keep.
    #[inline]
    fn collect(&self, segment: &Segment, boxed: bool, found: &mut Candidates) {
        let margin = segment.margin + 1e-9 * self.reach;
        let [inverse_x, inverse_y] = self.inverse;
        // In cell units from the origin, x increasing along the segment.
        let [ox, oy] = self.origin;
        let (widen_x, widen_y) = (
            (self.reach + margin) * inverse_x,
            (self.reach + margin) * inverse_y,
        );
        let (gx0, gx1) = ((segment.x0 - ox) * inverse_x, (segment.x1 - ox) * inverse_x);
        let (gy0, gy1) = ((segment.y0 - oy) * inverse_y, (segment.y1 - oy) * inverse_y);
        let (y_min, y_max) = if gy0 < gy1 { (gy0, gy1) } else { (gy1, gy0) };
        // The rows of column `c`: the segment's y over the x of the column's centres widened
        // by the reach, `[c - widen_x, c + 1 + widen_x]`, within the segment's own y range (a
        // vertical segment or the box: all of it), widened by the reach, within the grid.
        // Each bound is the line at an x offset from the segment's end, `origin + (c -
        // shift) slope`: a rounding of the offset only moves the x it is taken at (by far
        // less than the margin in `widen_x`), and the product's rounding is relative to a
        // value within the segment's rise wherever the bound is not clamped, so a steep
        // segment's large slope adds no error.
        let floor = (y_min - widen_y).max(0.0);
        let ceiling = (y_max + widen_y).min(self.last_row);
        if floor > ceiling {
            // Above or below every row.
            return;
        }
        let slope = segment.slope * (inverse_y / inverse_x);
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
        let mut c = first as f64;
        for column in first..=last {
            let mut low = low_origin + (c - low_shift) * slope;
            if low < floor {
                low = floor;
            }
            let mut high = high_origin + (c - high_shift) * slope;
            if high > ceiling {
                high = ceiling;
            }
            c += 1.0;
            if low > high {
                continue;
            }
            // Rows `round(low - 1/2)` (the floor, or one below it: at least 0 since `low >=
            // 0`) to `round(high)` (the floor, or one above it: at most `rows - 1`, an
            // integer, since `high <= rows - 1`).
            let base = column * rows;
            let (Some(&start), Some(&stop)) = (
                self.starts.get(base + nearest(low - 0.5)),
                self.starts.get(base + nearest(high) + 1),
            ) else {
                continue;
            };
            let Some(probes) = self.probes.get(start as usize..stop as usize) else {
                continue;
            };
            if boxed {
                for probe in probes {
                    if probe.upper >= segment.z_low && probe.lower <= segment.z_high {
                        found.push(probe.id);
                    }
                }
            } else if self.banded {
                for probe in probes {
                    if probe.upper >= segment.z_low
                        && probe.lower <= segment.z_high
                        && !segment.misses(probe, margin)
                    {
                        found.push(probe.id);
                    }
                }
            } else {
                for probe in probes {
                    if !segment.misses(probe, margin) {
                        found.push(probe.id);
                    }
                }
            }
        }
    }
}

/// A segment (or a point) as the levels query it: its ground part with x increasing, its
/// direction and its altitudes.
#[derive(Debug, Clone, Copy)]
pub(super) struct Segment {
    /// The ground ends, ordered by x: `(x0, y0)` has the smaller x.
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    /// `dy / dx`; NaN for a vertical segment or a point (`dx = 0`).
    slope: f64,
    /// From `a`: the ground start, the unit ground direction (`(1, 0)` for a vertical
    /// segment) and the ground length.
    ax: f64,
    ay: f64,
    nx: f64,
    ny: f64,
    length: f64,
    z_low: f64,
    z_high: f64,
    /// The rounding margin: `1e-9 (1 + the largest coordinate magnitude)`.
    pub(super) margin: f64,
}

impl Segment {
    /// The query of `a -> b`.
    #[inline]
    pub(super) fn new(a: &Point3<f64>, b: &Point3<f64>) -> Self {
        let scale = a.x.abs().max(a.y.abs()).max(b.x.abs()).max(b.y.abs());
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let length = (dx * dx + dy * dy).sqrt();
        let (nx, ny) = if length > 0.0 {
            (dx / length, dy / length)
        } else {
            (1.0, 0.0)
        };
        let slope = dy / dx;
        let ((x0, y0), (x1, y1)) = if dx >= 0.0 {
            ((a.x, a.y), (b.x, b.y))
        } else {
            ((b.x, b.y), (a.x, a.y))
        };
        Self {
            x0,
            y0,
            x1,
            y1,
            slope: if slope.is_finite() { slope } else { f64::NAN },
            ax: a.x,
            ay: a.y,
            nx,
            ny,
            length,
            z_low: a.z.min(b.z),
            z_high: a.z.max(b.z),
            margin: 1e-9 * (1.0 + scale),
        }
    }

    /// Whether the zone of `probe` is certainly clear of the segment on the ground: its disc
    /// is farther than its reach (plus `margin`) from the segment's line, or beyond an end
    /// along it.
    #[inline]
    fn misses(&self, probe: &Probe, margin: f64) -> bool {
        let (wx, wy) = (probe.x - self.ax, probe.y - self.ay);
        let reach = probe.reach + margin;
        let across = wx * self.ny - wy * self.nx;
        if across.abs() > reach {
            return true;
        }
        let along = wx * self.nx + wy * self.ny;
        along < -reach || along > self.length + reach
    }
}

/// The zones found for one segment: on the stack up to [`STACKED`] (a segment near more
/// spills to a vector), handed out sorted by zone index so that whatever depends on them,
/// the order of a sum included, does not depend on the index.
pub(super) struct Candidates {
    stack: [u32; STACKED],
    count: usize,
    spill: Vec<u32>,
}

/// The most candidates kept on the stack.
const STACKED: usize = 16;

impl Candidates {
    #[inline]
    pub(super) fn new() -> Self {
        Self {
            stack: [0; STACKED],
            count: 0,
            spill: Vec::new(),
        }
    }

    #[inline]
    fn push(&mut self, id: u32) {
        if let Some(slot) = self.stack.get_mut(self.count) {
            *slot = id;
        } else {
            if self.spill.is_empty() {
                self.spill.extend_from_slice(&self.stack);
            }
            self.spill.push(id);
        }
        self.count += 1;
    }

    /// The candidates in ascending order (an insertion sort of the few on the stack).
    #[inline]
    pub(super) fn sorted(&mut self) -> &[u32] {
        if self.count > STACKED {
            self.spill.sort_unstable();
            return &self.spill;
        }
        let ids = &mut self.stack[..self.count];
        for k in 1..ids.len() {
            let id = ids[k];
            let mut j = k;
            while j > 0 && ids[j - 1] > id {
                ids[j] = ids[j - 1];
                j -= 1;
            }
            ids[j] = id;
        }
        ids
    }
}

/// The loose grids of every size class (see the module docs).
#[derive(Debug, Clone, Default)]
pub(super) struct ZoneIndex {
    levels: Vec<Level>,
}

impl ZoneIndex {
    /// The index of `zones`.
    pub(super) fn new(zones: &[Zone]) -> Self {
        let mut order: Vec<usize> = (0..zones.len()).collect();
        order.sort_by(|&i, &j| {
            zones[i]
                .reach()
                .total_cmp(&zones[j].reach())
                .then(i.cmp(&j))
        });
        let mut levels = Vec::new();
        let mut rest = &order[..];
        while let Some(&smallest) = rest.first() {
            let bound = zones[smallest].reach() * CLASS_RATIO;
            let count = rest
                .iter()
                .position(|&id| zones[id].reach() > bound)
                .unwrap_or(rest.len());
            let mut ids = rest[..count].to_vec();
            ids.sort_unstable();
            levels.push(Level::new(zones, &ids));
            rest = &rest[count..];
        }
        Self { levels }
    }

    /// Pushes onto `found` every zone whose bounding disc may meet the ground projection of
    /// the segment, whose vertical band meets its altitudes and whose disc its rejects keep
    /// (each zone once; every zone with a length inside is among them).
    #[inline]
    pub(super) fn near_segment(&self, segment: &Segment, found: &mut Candidates) {
        for level in &self.levels {
            level.collect(segment, false, found);
        }
    }

    /// Pushes onto `found` every zone whose ground box may meet the segment's ground box and
    /// whose vertical band meets its altitudes (each zone once).
    #[inline]
    pub(super) fn near_box(&self, segment: &Segment, found: &mut Candidates) {
        for level in &self.levels {
            level.collect(segment, true, found);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cell_index_is_the_clamped_floor() {
        for v in [
            -3.5,
            -0.0,
            0.0,
            0.2,
            0.99,
            1.0,
            7.3,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ] {
            let expected = ((v.floor().max(0.0)) as usize).min(9);
            assert_eq!(cell_index(v, 10), expected, "{v}");
        }
    }

    #[test]
    fn candidates_come_sorted_on_the_stack_and_spilled() {
        for count in [0, 1, 3, STACKED, STACKED + 1, 3 * STACKED] {
            let mut found = Candidates::new();
            let ids: Vec<u32> = (0..count as u32).map(|k| (k * 7919) % 101).collect();
            for &id in &ids {
                found.push(id);
            }
            let mut expected = ids.clone();
            expected.sort_unstable();
            assert_eq!(found.sorted(), &expected[..], "{count}");
        }
    }
}
