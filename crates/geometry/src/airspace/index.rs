//! The spatial index of [`super::Airspace`]: one uniform grid in which every zone is listed
//! in each cell its ground box meets (docs/geometry.md, "No-fly zones").
//!
//! The grid is stored twice, row by row and column by column, so that the cells a segment
//! crosses in one row (or one column) are one contiguous run of zone records. A query walks
//! the lines (rows or columns) across the segment's smaller extent: in each, the cells
//! between the segment's lowest and highest coordinate along the line over the line's band,
//! one run, with no per-cell work. A zone listed in several cells the segment crosses is met
//! several times; [`Candidates`] keeps it once. Each record carries the zone's bounding disc
//! and vertical band, and a zone whose band misses the segment's altitudes or whose disc
//! misses the rectangle around the segment (the ground segment widened by the disc's radius
//! across and along it) is rejected there, before any clip. One grid for every size (the
//! former grid per size class paid its setup once a class and searched each class as far
//! as its largest zone reaches).
//!
//! Every comparison is widened by a margin of `1e-9` times the coordinates' magnitude (the
//! segment's and the grid's, plus `1e-9`), far above the rounding of the cell arithmetic and
//! of the exact clip (a few ulp): a zone the index does not return is one whose clip gives no
//! length (tested against every zone). The band of a line is widened by the margin before
//! the segment's coordinate along it is taken, so a segment nearly parallel to the lines (an
//! ill-conditioned crossing) only widens its run. [`Candidates::sorted`] hands the zones out
//! in zone order.

use nalgebra::Point3;

use super::Zone;
use super::loose::{CLASS_RATIO, LooseGrid};

/// The mean number of zone records a cell holds that the cell size is chosen for: the cost of
/// a query is about `c_line lines + c_record records`, and wider cells mean fewer lines and
/// more records a cell (the records a cell holds grow as `(w + s) (h + s)` for a zone of box
/// `w x h` and cells `s` wide). Measured on the bench layouts (docs/benchmarks.md).
const RECORDS_PER_CELL: f64 = 2.0;

/// The most cells per zone (the cells grow until it holds).
const CELLS_PER_ZONE: f64 = 16.0;

/// The most records per zone (the cells grow until it holds: a few zones far larger than
/// the others would otherwise be listed in very many cells).
const RECORDS_PER_ZONE: f64 = 64.0;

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
    /// The position of this record's cell in its line, and of the zone's first cell there:
    /// a run of cells from `begin` holds the zone once in the cell `max(first, begin)`, and
    /// its other records are skipped before any test.
    cell: u32,
    first: u32,
}

impl Probe {
    /// Whether this record is the zone's first in a run of cells from `begin`.
    #[inline]
    fn first_from(&self, begin: u32) -> bool {
        self.first.max(begin) == self.cell
    }
}

/// The cell of grid coordinate `v` (in cells from the grid's origin) clamped to `0..n`: the
/// float-to-integer cast truncates and saturates (NaN to 0), which is the floor for the
/// non-negative values that matter and a value clamped to 0 for the others (to a signed
/// integer: one machine conversion where an unsigned one takes several).
#[inline]
pub(super) fn cell_index(v: f64, n: usize) -> usize {
    (v as i64).max(0).unsigned_abs().min(n as u64 - 1) as usize
}

/// One storage order of the grid: `starts[k]..starts[k + 1]` of `probes` are the zones of
/// cell `k = line * run + position`. A line is a band `height` wide across `v` (rows: `v` is
/// y), cut along `u` into cells [`RUN_SPLIT`] times narrower.
#[derive(Debug, Clone, Default)]
struct Lines {
    /// The lower corner in `(u, v)`.
    origin_u: f64,
    origin_v: f64,
    /// `1 /` a cell's size along `u` and across (`v`).
    inverse_u: f64,
    inverse_v: f64,
    /// A line's width across (`v`).
    height: f64,
    /// The number of lines and of cells a line.
    lines: usize,
    run: usize,
    starts: Vec<u32>,
    probes: Vec<Probe>,
}

impl Lines {
    /// The lines over the box `[u0, v0, u1, v1]` with lines `height` wide, of `boxes` (each
    /// `[u_min, v_min, u_max, v_max]`, with its probe, in zone order: a cell's probes in
    /// that order).
    fn new(area: [f64; 4], height: f64, boxes: &[([f64; 4], Probe)]) -> Self {
        let [u0, v0, u1, v1] = area;
        let width = height / RUN_SPLIT;
        let run = ((u1 - u0) / width).floor() as usize + 1;
        let lines = ((v1 - v0) / height).floor() as usize + 1;
        let (inverse_u, inverse_v) = (1.0 / width, 1.0 / height);
        let cells: Vec<(usize, usize, usize, Probe)> = boxes
            .iter()
            .flat_map(|&(b, probe)| {
                let margin = 1e-9 * (1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs())));
                let first = cell_index((b[0] - margin - u0) * inverse_u, run);
                let last = cell_index((b[2] + margin - u0) * inverse_u, run);
                let low = cell_index((b[1] - margin - v0) * inverse_v, lines);
                let high = cell_index((b[3] + margin - v0) * inverse_v, lines);
                (low..=high).map(move |line| (line, first, last, probe))
            })
            .collect();
        let mut starts = vec![0u32; lines * run + 1];
        for &(line, first, last, _) in &cells {
            for position in first..=last {
                starts[line * run + position + 1] += 1;
            }
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        let mut fill = starts.clone();
        let total = starts.last().copied().unwrap_or(0) as usize;
        let mut probes = vec![Probe::default(); total];
        for &(line, first, last, probe) in &cells {
            for position in first..=last {
                let slot = &mut fill[line * run + position];
                probes[*slot as usize] = Probe {
                    cell: u32::try_from(position).unwrap_or(u32::MAX),
                    first: u32::try_from(first).unwrap_or(u32::MAX),
                    ..probe
                };
                *slot += 1;
            }
        }
        Self {
            origin_u: u0,
            origin_v: v0,
            inverse_u,
            inverse_v,
            height,
            lines,
            run,
            starts,
            probes,
        }
    }
}

/// The grid listing every zone in each cell its box meets (see the module docs).
#[derive(Debug, Clone, Default)]
pub(super) struct ListedGrid {
    /// The grid's ground box `[x_min, y_min, x_max, y_max]`: every zone's box is inside.
    extent: [f64; 4],
    /// `1e-9 (1 +` the largest coordinate magnitude of the grid`)`: the margin's floor.
    grid_margin: f64,
    /// `1e-9` times the largest reach, added to the disc test's margin.
    reach_margin: f64,
    /// Whether a zone has a floor or a ceiling (otherwise the vertical test is skipped).
    banded: bool,
    /// Row by row (a line is a row, `u = x`, `v = y`) and column by column (`u = y`,
    /// `v = x`).
    rows: Lines,
    columns: Lines,
}

/// How many times narrower a cell is along its line than the line is wide: a line's run
/// follows the segment closely at no cost (it is one run of records).
const RUN_SPLIT: f64 = 4.0;

/// The index of an airspace: a loose grid when the zones are of one size class, the listed
/// grid otherwise (see the module docs).
#[derive(Debug, Clone, Default)]
pub(super) enum ZoneIndex {
    /// No zone.
    #[default]
    Empty,
    /// Zones whose reaches are within [`CLASS_RATIO`] of each other.
    Loose(LooseGrid),
    /// Zones of many sizes.
    Listed(ListedGrid),
}

impl ZoneIndex {
    /// The index of `zones`.
    pub(super) fn new(zones: &[Zone]) -> Self {
        let (smallest, largest) = zones.iter().fold((f64::INFINITY, 0.0f64), |(s, l), z| {
            (s.min(z.reach()), l.max(z.reach()))
        });
        if zones.is_empty() {
            Self::Empty
        } else if largest <= smallest * CLASS_RATIO {
            let ids: Vec<usize> = (0..zones.len()).collect();
            Self::Loose(LooseGrid::new(zones, &ids))
        } else {
            Self::Listed(ListedGrid::new(zones))
        }
    }

    /// Calls `enter(zone index)` for every zone whose bounding disc may meet the ground
    /// projection of the segment, whose vertical band meets its altitudes and whose disc its
    /// rejects keep, each zone once, in no particular order (every zone with a length inside
    /// is among them).
    #[inline]
    pub(super) fn each_near(&self, segment: &Segment, mut enter: impl FnMut(u32)) {
        match self {
            Self::Empty => {}
            Self::Loose(grid) => grid.each_near(segment, enter),
            Self::Listed(grid) => {
                let mut found = Candidates::new();
                grid.query(segment, false, &mut found);
                for &id in found.sorted() {
                    enter(id);
                }
            }
        }
    }

    /// Pushes onto `found` every zone whose ground box may meet the segment's ground box and
    /// whose vertical band meets its altitudes (each zone once).
    #[inline]
    pub(super) fn near_box(&self, segment: &Segment, found: &mut Candidates) {
        match self {
            Self::Empty => {}
            Self::Loose(grid) => grid.collect_box(segment, found),
            Self::Listed(grid) => grid.query(segment, true, found),
        }
    }
}

impl ListedGrid {
    /// The grid of `zones` (at least one).
    fn new(zones: &[Zone]) -> Self {
        let boxes: Vec<[f64; 4]> = zones.iter().map(Zone::bounds).collect();
        let mut extent = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for b in &boxes {
            extent = [
                extent[0].min(b[0]),
                extent[1].min(b[1]),
                extent[2].max(b[2]),
                extent[3].max(b[3]),
            ];
        }
        let grid_margin = 1e-9 * (1.0 + extent.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let [x0, y0, x1, y1] = [
            extent[0] - grid_margin,
            extent[1] - grid_margin,
            extent[2] + grid_margin,
            extent[3] + grid_margin,
        ];
        let (width, height) = (x1 - x0, y1 - y0);
        let n = zones.len() as f64;
        // The cell size of RECORDS_PER_CELL records a cell (bisection: the mean grows with
        // the size), then grown until the cells and the records are few enough.
        let records = |s: f64| {
            boxes
                .iter()
                .map(|b| (b[2] - b[0] + s) * (b[3] - b[1] + s))
                .sum::<f64>()
                / ((width + s) * (height + s))
        };
        let (mut low, mut high) = (width.max(height) * 1e-6, width.max(height));
        if records(high) <= RECORDS_PER_CELL {
            low = high;
        } else if records(low) >= RECORDS_PER_CELL {
            high = low;
        }
        for _ in 0..60 {
            let middle = 0.5 * (low + high);
            if records(middle) < RECORDS_PER_CELL {
                low = middle;
            } else {
                high = middle;
            }
        }
        let mut cell = high.max(f64::MIN_POSITIVE);
        loop {
            let cells =
                ((width / cell).floor() + 1.0) * ((height * RUN_SPLIT / cell).floor() + 1.0);
            let listed: f64 = boxes
                .iter()
                .map(|b| ((b[2] - b[0]) * RUN_SPLIT / cell + 2.0) * ((b[3] - b[1]) / cell + 2.0))
                .sum();
            if cells <= CELLS_PER_ZONE * n + 16.0 && listed <= RECORDS_PER_ZONE * n {
                break;
            }
            cell *= 1.25;
        }
        let reach = zones.iter().fold(0.0f64, |m, z| m.max(z.reach()));
        let banded = zones
            .iter()
            .any(|z| z.lower().is_finite() || z.upper().is_finite());
        let probes: Vec<([f64; 4], Probe)> = zones
            .iter()
            .zip(&boxes)
            .enumerate()
            .map(|(id, (zone, &b))| {
                let probe = Probe {
                    x: 0.5 * (b[0] + b[2]),
                    y: 0.5 * (b[1] + b[3]),
                    reach: zone.reach(),
                    lower: zone.lower(),
                    upper: zone.upper(),
                    id: u32::try_from(id).unwrap_or(u32::MAX),
                    cell: 0,
                    first: 0,
                };
                (b, probe)
            })
            .collect();
        let transposed: Vec<([f64; 4], Probe)> = probes
            .iter()
            .map(|&(b, probe)| ([b[1], b[0], b[3], b[2]], probe))
            .collect();
        Self {
            extent: [x0, y0, x1, y1],
            grid_margin,
            reach_margin: 1e-9 * reach,
            banded,
            rows: Lines::new([x0, y0, x1, y1], cell, &probes),
            columns: Lines::new([y0, x0, y1, x1], cell, &transposed),
        }
    }

    /// The query of [`ZoneIndex::near_segment`] (the segment's cells and the disc test) or,
    /// `boxed`, of [`ZoneIndex::near_box`] (every cell of the segment's box, no disc test).
    // Not inlined: a caller's loop that inlines the zone-free path's one test (an evaluation
    // without zones) keeps its registers (measured: 268 instructions an evaluation more
    // with this body inlined).
    #[inline(never)]
    fn query(&self, segment: &Segment, boxed: bool, found: &mut Candidates) {
        let margin = segment.margin.max(self.grid_margin);
        let [ex0, ey0, ex1, ey1] = self.extent;
        let [x_low, y_low, x_high, y_high] = segment.bounds;
        if x_high + margin < ex0
            || x_low - margin > ex1
            || y_high + margin < ey0
            || y_low - margin > ey1
        {
            return;
        }
        // Lines across the smaller extent: rows for a segment wider than high.
        let (lines, u, v) = if segment.dy.abs() <= segment.dx.abs() {
            (
                &self.rows,
                (segment.ax, segment.dx, x_low, x_high),
                (segment.ay, segment.dy, y_low, y_high),
            )
        } else {
            (
                &self.columns,
                (segment.ay, segment.dy, y_low, y_high),
                (segment.ax, segment.dx, x_low, x_high),
            )
        };
        let (au, du, u_low, u_high) = u;
        let (av, dv, v_low, v_high) = v;
        let (ou, ov) = (lines.origin_u, lines.origin_v);
        let (inverse_u, inverse_v) = (lines.inverse_u, lines.inverse_v);
        let first = cell_index((v_low - margin - ov) * inverse_v, lines.lines);
        let last = cell_index((v_high + margin - ov) * inverse_v, lines.lines);
        // `u` per unit `v` along the segment; each line's run is where the segment is over
        // the line's band widened by the margin, within the segment's own `u` range (a
        // single line, the box, or a segment along the lines: all of it).
        let slope = du / dv;
        let whole = boxed || first == last || !slope.is_finite();
        let height = lines.height;
        let (band_low, band_high) = (ov - av - margin, ov - av + height + margin);
        let test_margin = margin + self.reach_margin;
        let mut offset = first as f64 * height;
        for line in first..=last {
            let (low, high) = if whole {
                (u_low, u_high)
            } else {
                let p = au + (band_low + offset) * slope;
                let q = au + (band_high + offset) * slope;
                offset += height;
                let (p, q) = if p < q { (p, q) } else { (q, p) };
                (p.max(u_low), q.min(u_high))
            };
            let begin = cell_index((low - margin - ou) * inverse_u, lines.run);
            let end = cell_index((high + margin - ou) * inverse_u, lines.run);
            let base = line * lines.run;
            let (Some(&start), Some(&stop)) = (
                lines.starts.get(base + begin),
                lines.starts.get(base + end + 1),
            ) else {
                continue;
            };
            let Some(probes) = lines.probes.get(start as usize..stop as usize) else {
                continue;
            };
            // `begin < run`, which a `u32` holds (so do the records' positions).
            let begin = begin as u32;
            if boxed {
                for probe in probes {
                    if probe.first_from(begin)
                        && probe.upper >= segment.z_low
                        && probe.lower <= segment.z_high
                    {
                        found.push(probe.id);
                    }
                }
            } else if self.banded {
                for probe in probes {
                    if probe.first_from(begin)
                        && probe.upper >= segment.z_low
                        && probe.lower <= segment.z_high
                        && !segment.misses(probe.x, probe.y, probe.reach, test_margin)
                    {
                        found.push(probe.id);
                    }
                }
            } else {
                for probe in probes {
                    if probe.first_from(begin)
                        && !segment.misses(probe.x, probe.y, probe.reach, test_margin)
                    {
                        found.push(probe.id);
                    }
                }
            }
        }
    }
}

/// A segment (or a point) as the index queries it: its ground start, direction, box and
/// length, and its altitudes.
#[derive(Debug, Clone, Copy)]
pub(super) struct Segment {
    /// The ground start and the ground step to the end.
    ax: f64,
    ay: f64,
    dx: f64,
    dy: f64,
    /// The unit ground direction (`(1, 0)` for a vertical segment) and the ground length.
    nx: f64,
    ny: f64,
    length: f64,
    /// The ground box `[x_min, y_min, x_max, y_max]`.
    pub(super) bounds: [f64; 4],
    /// The y of the end of smaller x, and of the other end.
    pub(super) x_ordered_y: [f64; 2],
    pub(super) z_low: f64,
    pub(super) z_high: f64,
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
        let (x_low, x_high, x_ordered_y) = if dx >= 0.0 {
            (a.x, b.x, [a.y, b.y])
        } else {
            (b.x, a.x, [b.y, a.y])
        };
        let (y_low, y_high) = if dy >= 0.0 { (a.y, b.y) } else { (b.y, a.y) };
        Self {
            ax: a.x,
            ay: a.y,
            dx,
            dy,
            nx,
            ny,
            length,
            bounds: [x_low, y_low, x_high, y_high],
            x_ordered_y,
            z_low: a.z.min(b.z),
            z_high: a.z.max(b.z),
            margin: 1e-9 * (1.0 + scale),
        }
    }

    /// `dy / dx`; NaN for a vertical segment or a point (`dx = 0`).
    #[inline]
    pub(super) fn slope(&self) -> f64 {
        let slope = self.dy / self.dx;
        if slope.is_finite() { slope } else { f64::NAN }
    }

    /// Whether a zone whose footprint lies in the disc of radius `reach` around `(x, y)` is
    /// certainly clear of the segment on the ground: the disc is farther than its reach (plus
    /// `margin`) from the segment's line, or beyond an end along it.
    #[inline]
    pub(super) fn misses(&self, x: f64, y: f64, reach: f64, margin: f64) -> bool {
        let (wx, wy) = (x - self.ax, y - self.ay);
        let reach = reach + margin;
        let across = wx * self.ny - wy * self.nx;
        if across.abs() > reach {
            return true;
        }
        let along = wx * self.nx + wy * self.ny;
        along < -reach || along > self.length + reach
    }
}

/// The zones found for one segment, each once, in ascending order: on the stack up to
/// [`STACKED`] (a segment near more spills to a vector, sorted and deduplicated when handed
/// out), so that whatever depends on them, the order of a sum included, does not depend on
/// the index.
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

    /// Adds `id`, which is not there yet (the loose grid meets each zone once).
    #[inline]
    pub(super) fn push_new(&mut self, id: u32) {
        if let Some(slot) = self.stack.get_mut(self.count) {
            *slot = id;
            self.count += 1;
        } else {
            if self.spill.is_empty() {
                self.spill.extend_from_slice(&self.stack);
            }
            self.spill.push(id);
        }
    }

    /// Adds `id` unless it is there already (an insertion into the sorted few on the stack,
    /// from the top: a zone met again is usually among the last). Always inlined: as a call
    /// from the listed grid's record loop it cost about 38 instructions a push.
    #[inline(always)]
    fn push(&mut self, id: u32) {
        if !self.spill.is_empty() {
            self.spill.push(id);
            return;
        }
        let count = self.count;
        let mut k = count;
        while k > 0 && self.stack[k - 1] > id {
            k -= 1;
        }
        if k > 0 && self.stack[k - 1] == id {
            return;
        }
        if count == STACKED {
            self.spill.extend_from_slice(&self.stack);
            self.spill.push(id);
            return;
        }
        // Shifted by hand: `copy_within` calls `memmove` for the usual zero or one id.
        let mut j = count;
        while j > k {
            self.stack[j] = self.stack[j - 1];
            j -= 1;
        }
        self.stack[k] = id;
        self.count = count + 1;
    }

    /// The candidates in ascending order, each once (an insertion sort of the few on the
    /// stack: those of [`Candidates::push`] are in order already).
    #[inline]
    pub(super) fn sorted(&mut self) -> &[u32] {
        if !self.spill.is_empty() {
            self.spill.sort_unstable();
            self.spill.dedup();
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

/// The zones a segment enters, with their lengths inside, gathered in any order and handed
/// out in ascending zone order (so that a sum over them does not depend on the index): on the
/// stack up to [`ENTERED`], then in a vector. (Two arrays, not one of pairs: they are zeroed
/// for every segment, and a pair's padding makes that element by element.)
pub(super) struct Entered {
    ids: [u32; ENTERED],
    lengths: [f64; ENTERED],
    count: usize,
    spill: Vec<(u32, f64)>,
}

/// The most entered zones kept on the stack.
const ENTERED: usize = 8;

impl Entered {
    #[inline]
    pub(super) fn new() -> Self {
        Self {
            ids: [0; ENTERED],
            lengths: [0.0; ENTERED],
            count: 0,
            spill: Vec::new(),
        }
    }

    /// Adds zone `id` with its length `inside` (each zone at most once).
    #[inline]
    pub(super) fn push(&mut self, id: u32, inside: f64) {
        let count = self.count;
        if let (Some(slot), Some(length)) = (self.ids.get_mut(count), self.lengths.get_mut(count)) {
            *slot = id;
            *length = inside;
            self.count = count + 1;
        } else {
            if self.spill.is_empty() {
                self.spill
                    .extend(self.ids.iter().copied().zip(self.lengths.iter().copied()));
            }
            self.spill.push((id, inside));
        }
    }

    /// Calls `visit(id, length)` for every zone in ascending order (an insertion sort of the
    /// few on the stack) and empties the buffer.
    #[inline]
    pub(super) fn drain_sorted(&mut self, mut visit: impl FnMut(u32, f64)) {
        if !self.spill.is_empty() {
            self.spill.sort_unstable_by_key(|&(id, _)| id);
            for &(id, length) in &self.spill {
                visit(id, length);
            }
            self.spill.clear();
            self.count = 0;
            return;
        }
        let count = self.count.min(ENTERED);
        let (ids, lengths) = (&mut self.ids[..count], &mut self.lengths[..count]);
        for k in 1..count {
            let (id, length) = (ids[k], lengths[k]);
            let mut j = k;
            while j > 0 && ids[j - 1] > id {
                ids[j] = ids[j - 1];
                lengths[j] = lengths[j - 1];
                j -= 1;
            }
            ids[j] = id;
            lengths[j] = length;
        }
        for (&id, &length) in ids.iter().zip(lengths.iter()) {
            visit(id, length);
        }
        self.count = 0;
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
    fn candidates_come_sorted_and_once_on_the_stack_and_spilled() {
        for count in [0, 1, 3, STACKED, STACKED + 1, 3 * STACKED] {
            let mut found = Candidates::new();
            let ids: Vec<u32> = (0..count as u32).map(|k| (k * 7919) % 101).collect();
            // Each id met three times: at once, after the next one, and at the end.
            for (k, &id) in ids.iter().enumerate() {
                found.push(id);
                found.push(id);
                if k > 0 {
                    found.push(ids[k - 1]);
                }
            }
            for &id in &ids {
                found.push(id);
            }
            let mut expected = ids.clone();
            expected.sort_unstable();
            expected.dedup();
            assert_eq!(expected.len(), count);
            assert_eq!(found.sorted(), &expected[..], "{count}");
            let mut fresh = Candidates::new();
            for &id in &ids {
                fresh.push_new(id);
            }
            assert_eq!(fresh.sorted(), &expected[..], "{count}");
        }
    }
}
