//! A max-pyramid over a height grid, for a cheap exact clearance check.
//!
//! Level `l >= 1` holds, for each block of `8^l x 8^l` cells of the base, the maximum of the
//! base values in it (the last block of a row or column may be partial). The base is the grid's
//! cells for [`HeightLookup::Cell`], and for [`HeightLookup::Bilinear`] the `(columns + 1) x
//! (rows + 1)` patches between cell centres, each holding the maximum of its (up to) four
//! corner heights, which bounds the bilinear surface over the patch (a convex combination of
//! them).
//!
//! [`HeightGrid::exact_clearance_floored`] returns the exact minimum of `altitude - height`
//! where it is below `floor`, and otherwise a bound it proved (at least `floor`, at most the
//! minimum; not the exact margin).
//!
//! For the cell lookup (both ends inside the extent) it compares the segment's lowest altitude
//! with the highest terrain of the at most 2 x 2 blocks of the finest level that hold it; if
//! that fails, one walk over the blocks of level 1 (8 x 8 cells) along the whole segment
//! clears those whose maximum lies at least `floor` below the segment's lowest altitude over
//! the block's piece and keeps the others waiting. That walk runs under a walk over the blocks
//! of level 2 (64 x 64 cells): a block of level 2 whose own bound clears the floor clears the
//! blocks of level 1 in it (none of them could wait), and the walk over level 1 jumps to the
//! next block of level 2 it must walk down (one axis's state is that block's line, the other
//! axis's found from the point there and checked against the crossing parameters), so the
//! blocks kept waiting are exactly those of the walk over level 1 alone (proptests, bit for
//! bit: bounds, entries, lines of entry); the waiting block of the lowest bound is
//! walked cell by cell first, then the others in the order of the segment, each only if its
//! bound is below the lowest cell value found. Every walk is a stepped-axis walk whose
//! crossing parameters are the plain cell walk's own floats: block lines are cell lines
//! (line `kb` of level 1 is cell line `8 kb`, the same `edge`), and a block walked cell by cell
//! from where the segment enters it visits the plain walk's very cells with its very pieces
//! (proptests: the pieces as a set, bit for bit), so a minimum below `floor` is the plain
//! walk's bit for bit.
//!
//! For bilinear patches (and ends outside the extent) the former walk runs: the same clearing
//! and lowest-bound-first order, with the exact check restarted at each block walked down to
//! the cells. Block lines being cell lines, it enters and leaves blocks at the plain walk's
//! crossing parameters; a minimum below `floor` is found as the plain walk finds it, to
//! rounding: a walk restarted at a block line can reach a cell's end a few ulps off the
//! uninterrupted walk (proptest against [`HeightGrid::exact_clearance`]: within 1e-12
//! relative, bit for bit in almost every case).

use std::borrow::Cow;

use nalgebra::Point3;

use crate::clearance::{Lines, Lowest, check_point, lerp, traverse};
use crate::error::Result;
use crate::grid::{GridSpec, HeightGrid, HeightLookup, OutsidePolicy, cell_index, edge};

/// Base cells per block side at level 1; each level multiplies by it. A power of two (the
/// module docs' argument needs it). Eight rather than four: a block walked down costs a new
/// traversal (its setup outweighs a few cell steps), and with 8 x 8 blocks the violating and
/// tight segments of a plan need about half as many; on the segment checks of the paper plan
/// at M = 500 (issue 21) the check costs 26 % fewer instructions than with 4 x 4 blocks, 16 x 16
/// blocks are no better (more cells walked on segments that clear by a small margin).
const BRANCHING: usize = 8;

/// One coarse level: `columns x rows` block maxima, row-major, southern row first.
#[derive(Debug, Clone, PartialEq)]
struct Level {
    /// Base cells per block side (`8^l`).
    block: usize,
    columns: usize,
    rows: usize,
    maxima: Vec<f64>,
}

/// The max-pyramid of one grid and one height lookup (see the module docs).
///
/// ```
/// use skyfront_geometry::{HeightGrid, HeightLookup, MaxPyramid, Point3};
/// let grid = HeightGrid::paper_default();
/// let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
/// let (a, b) = (Point3::new(0.0, 0.0, 4.0), Point3::new(100.0, 100.0, 4.0));
/// let floor = 0.05;
/// let fast = grid.exact_clearance_floored(&pyramid, &a, &b, floor)?;
/// let exact = grid.exact_clearance(&a, &b, HeightLookup::Cell)?.minimum;
/// assert!(if exact < floor { fast == exact } else { fast >= floor });
/// # Ok::<(), skyfront_geometry::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MaxPyramid {
    lookup: HeightLookup,
    /// The grid it was built from, to refuse another one.
    spec: GridSpec,
    mean: f64,
    highest: f64,
    /// Levels 1, 2, ... up to the one of a single block.
    levels: Vec<Level>,
}

impl MaxPyramid {
    /// The pyramid of `grid` for `lookup`. Costs one pass over the grid and a 63rd of its
    /// memory.
    #[must_use]
    pub fn new(grid: &HeightGrid, lookup: HeightLookup) -> Self {
        let spec = *grid.spec();
        // The cells themselves are level 0 of a cell-lookup pyramid: borrowed, not copied (a
        // copy of a whole-DEM planning grid is over 100 MB of fresh pages).
        let (base_columns, base_rows, base): (usize, usize, Cow<'_, [f64]>) = match lookup {
            HeightLookup::Cell => (spec.columns, spec.rows, Cow::Borrowed(grid.heights())),
            HeightLookup::Bilinear => {
                let (columns, rows) = (spec.columns, spec.rows);
                let heights = grid.heights();
                let mut patches = Vec::with_capacity((columns + 1) * (rows + 1));
                for ky in 0..=rows {
                    let (j0, j1) = (ky.saturating_sub(1).min(rows - 1), ky.min(rows - 1));
                    for kx in 0..=columns {
                        let (i0, i1) = (kx.saturating_sub(1).min(columns - 1), kx.min(columns - 1));
                        let m = heights[j0 * columns + i0]
                            .max(heights[j0 * columns + i1])
                            .max(heights[j1 * columns + i0])
                            .max(heights[j1 * columns + i1]);
                        patches.push(m);
                    }
                }
                (columns + 1, rows + 1, Cow::Owned(patches))
            }
        };
        let mut levels: Vec<Level> = Vec::new();
        let (mut columns, mut rows, mut block) = (base_columns, base_rows, 1);
        while columns > 1 || rows > 1 {
            let values = levels.last().map_or(base.as_ref(), |l| l.maxima.as_slice());
            let (next_columns, next_rows) = (columns.div_ceil(BRANCHING), rows.div_ceil(BRANCHING));
            let mut maxima = vec![f64::NEG_INFINITY; next_columns * next_rows];
            for row in 0..rows {
                let target = (row / BRANCHING) * next_columns;
                for (column, &v) in values[row * columns..(row + 1) * columns]
                    .iter()
                    .enumerate()
                {
                    let slot = &mut maxima[target + column / BRANCHING];
                    *slot = slot.max(v);
                }
            }
            block *= BRANCHING;
            (columns, rows) = (next_columns, next_rows);
            levels.push(Level {
                block,
                columns,
                rows,
                maxima,
            });
        }
        MaxPyramid {
            lookup,
            spec,
            mean: grid.mean_height(),
            highest: grid.max_height(),
            levels,
        }
    }

    /// The height lookup it serves.
    #[must_use]
    pub fn lookup(&self) -> HeightLookup {
        self.lookup
    }

    /// Whether it was built from a grid of this spec and these heights' mean and maximum (a
    /// cheap guard against a pyramid of another grid).
    fn fits(&self, grid: &HeightGrid) -> bool {
        // One read of the grid's cached statistics (two reads cost one `OnceLock` look-up
        // each, on every segment).
        let stats = grid.stats();
        *grid.spec() == self.spec
            && stats.mean.to_bits() == self.mean.to_bits()
            && stats.max.to_bits() == self.highest.to_bits()
    }
}

/// The walk's shared state: the segment, the floor, the running minimum.
struct Walk<'a> {
    grid: &'a HeightGrid,
    pyramid: &'a MaxPyramid,
    start: &'a Point3<f64>,
    end: &'a Point3<f64>,
    floor: f64,
}

impl Walk<'_> {
    /// The block lines of level `level >= 1`.
    fn lines(&self, level: usize) -> (Lines, Lines) {
        let spec = self.grid.spec();
        let (inv_dx, inv_dy) = self.grid.inv_cell_sizes();
        let l = &self.pyramid.levels[level - 1];
        let (block, columns, rows) = (l.block, l.columns, l.rows);
        let shift = match self.pyramid.lookup {
            HeightLookup::Cell => 0.0,
            HeightLookup::Bilinear => 0.5,
        };
        // A power of two: the block lines are exactly cell lines (module docs).
        let scale = block as f64;
        let line = |origin: f64, size: f64, inv: f64, count: usize| Lines {
            origin: origin - shift * size,
            spacing: size * scale,
            inv_spacing: inv / scale,
            count,
        };
        (
            line(spec.origin.x, spec.cell_size_x, inv_dx, columns),
            line(spec.origin.y, spec.cell_size_y, inv_dy, rows),
        )
    }

    /// Walks `[ta, tb]` over the blocks of `level`, clearing or refining each.
    ///
    /// A block is walked one level finer only when its bound may lower the result: when it is
    /// below both `floor` and the running minimum. A value below `floor` comes from a cell
    /// (a cleared block offers at least `floor`), and the cells of a block are at least its
    /// bound (the altitude is monotone in `t`, to rounding too, and no cell is above the
    /// block's maximum), so a block whose bound is not below the running minimum holds no
    /// lower value: skipping it changes the result in no bit. The blocks to refine are taken
    /// lowest bound first, so that a low minimum found early skips the others.
    fn level(&self, level: usize, span: (f64, f64), lowest: &mut Lowest) {
        if level == 0 {
            match self.pyramid.lookup {
                HeightLookup::Cell => self.grid.exact_cell(self.start, self.end, span, lowest),
                HeightLookup::Bilinear => {
                    self.grid.exact_bilinear(self.start, self.end, span, lowest);
                }
            }
            return;
        }
        let (x_lines, y_lines) = self.lines(level);
        let blocks = &self.pyramid.levels[level - 1];
        let (start, end) = (self.start, self.end);
        // The pieces to refine, `(bound, ta, tb)`; a piece beyond the array's room is refined
        // at once (the order changes no bit of the result, only how much is skipped).
        let mut pending = [(0.0, 0.0, 0.0); PENDING];
        let mut count = 0;
        traverse(
            &x_lines,
            &y_lines,
            start,
            end,
            span,
            &mut |bx, by, ta, tb| {
                let highest = blocks.maxima[by * blocks.columns + bx];
                let (za, zb) = (lerp(start, end, ta).z, lerp(start, end, tb).z);
                let bound = za.min(zb) - highest;
                if bound >= self.floor {
                    // The whole piece clears the block's highest terrain by `floor`: its
                    // clearance is at least `bound`.
                    let t = if za <= zb { ta } else { tb };
                    lowest.offer(bound, t, highest);
                } else if count < PENDING {
                    pending[count] = (bound, ta, tb);
                    count += 1;
                } else if bound < lowest.minimum() {
                    self.level(level - 1, (ta, tb), lowest);
                }
            },
        );
        let pending = &mut pending[..count];
        // Insertion sort by bound: a handful of pieces.
        for i in 1..pending.len() {
            let mut j = i;
            while j > 0 && pending[j].0 < pending[j - 1].0 {
                pending.swap(j, j - 1);
                j -= 1;
            }
        }
        for &(bound, ta, tb) in pending.iter() {
            if bound < lowest.minimum() {
                self.level(level - 1, (ta, tb), lowest);
            }
        }
    }
}

/// Room for the pieces of one level walk waiting to be refined: a walk inside one block of
/// the level above crosses at most fifteen blocks (and touches a few more at corners).
const PENDING: usize = 16;

impl HeightGrid {
    /// The exact clearance of a segment where it matters, cheaply: the minimum of `altitude -
    /// height` over the segment when it is below `floor` ([`HeightGrid::exact_clearance`]'s
    /// `minimum`: bit for bit for [`HeightLookup::Cell`] with both ends inside the extent, to a
    /// few ulps otherwise); elsewhere a bound the check proved, not the exact margin: at least
    /// `floor` and at most that minimum. The graded constraint `floor - value` is thus exact
    /// where it is positive and `<= 0` exactly when the segment clears `floor`. `pyramid` is this grid's
    /// ([`MaxPyramid::new`]); one of another grid (another spec or heights) is not used, and
    /// the plain exact check runs instead.
    ///
    /// # Errors
    /// As [`HeightGrid::exact_clearance`].
    pub fn exact_clearance_floored(
        &self,
        pyramid: &MaxPyramid,
        start: &Point3<f64>,
        end: &Point3<f64>,
        floor: f64,
    ) -> Result<f64> {
        // The common case first: the cell lookup and both ends finite and inside the closed
        // extent, where every outside policy walks the whole segment (`inside_span` is
        // `(0, 1)` and offers nothing).
        if pyramid.lookup == HeightLookup::Cell
            && !pyramid.levels.is_empty()
            && self.contains(start.x, start.y)
            && self.contains(end.x, end.y)
            && start.z.is_finite()
            && end.z.is_finite()
            && pyramid.fits(self)
        {
            return Ok(self.cell_floored(pyramid, start, end, floor));
        }
        if !pyramid.fits(self) {
            return Ok(self.exact_clearance(start, end, pyramid.lookup)?.minimum);
        }
        check_point(start)?;
        check_point(end)?;
        let mut lowest = Lowest::new();
        let span = self.inside_span(start, end, &mut lowest)?;
        let inside = || {
            matches!(self.outside_policy(), OutsidePolicy::Error)
                || (self.contains_within_rounding(start.x, start.y)
                    && self.contains_within_rounding(end.x, end.y))
        };
        if pyramid.lookup == HeightLookup::Cell
            && span == Some((0.0, 1.0))
            && !pyramid.levels.is_empty()
            && inside()
        {
            return Ok(self.cell_floored(pyramid, start, end, floor));
        }
        if let Some(span) = span {
            let walk = Walk {
                grid: self,
                pyramid,
                start,
                end,
                floor,
            };
            // Start at the level whose blocks are about as long as half the segment's ground
            // track, so that the first walk crosses a few blocks only.
            let spec = self.spec();
            let cells = ((end.x - start.x).abs() / spec.cell_size_x)
                .max((end.y - start.y).abs() / spec.cell_size_y)
                * (span.1 - span.0);
            let top = pyramid.levels.len();
            let mut level = top.min(1);
            while level < top && (pyramid.levels[level - 1].block as f64) < 0.5 * cells {
                level += 1;
            }
            walk.level(level, span, &mut lowest);
        }
        Ok(lowest.minimum())
    }
}

/// One axis of a segment, for the walks of [`HeightGrid::cell_floored`]: the crossing
/// parameters of its cell lines by the plain walk's own formula (`(edge(k) - a) / d`,
/// [`Lines`]), so that the crossing of block line `kb` of level 1 is the very float at which
/// the plain walk crosses cell line `8 kb` (block lines are cell lines). The first and last
/// index of a lattice extend to infinity (index clamping, as in the plain walk).
#[derive(Clone, Copy)]
struct Axis {
    /// The segment's start coordinate and its change along the axis.
    a: f64,
    d: f64,
    /// The cell lattice: `edge(origin, spacing, k)` is cell line `k`.
    origin: f64,
    spacing: f64,
    inv_spacing: f64,
    cells: usize,
    /// The step to the next index in the direction of travel (`1`, or `-1` wrapping).
    step: usize,
    /// The offset of an index's exit line (`1` up, `0` down or fixed).
    offset: usize,
    /// The exit line's change from one cell to the next in the direction of travel.
    sign: f64,
    /// The cells that hold the segment's start (one or two, [`Axis::start_cells`]).
    starts: ([usize; 2], usize),
}

impl Axis {
    fn new(a: f64, d: f64, origin: f64, spacing: f64, inv_spacing: f64, cells: usize) -> Self {
        let mut axis = Axis {
            a,
            d,
            origin,
            spacing,
            inv_spacing,
            cells,
            step: if d < 0.0 { usize::MAX } else { 1 },
            offset: usize::from(d > 0.0),
            sign: if d < 0.0 { -1.0 } else { 1.0 },
            starts: ([0, 0], 1),
        };
        axis.starts = axis.start_cells();
        axis
    }

    /// The far end, in the direction of travel, of a lattice of `count` indices: where the
    /// exit is infinite.
    #[inline(always)]
    fn far(&self, count: usize) -> usize {
        if self.d < 0.0 { 0 } else { count - 1 }
    }

    /// The parameter at which the segment crosses cell line `line` (an exact integer float,
    /// so `origin + line * spacing` is [`edge`]): the plain walk's `Lines::next_crossing` of
    /// that line, bit for bit.
    #[inline(always)]
    fn crossing(&self, line: f64) -> f64 {
        (self.origin + line * self.spacing - self.a) / self.d
    }

    /// The exit of index `index` across cell line `line` ([`Axis::crossing`]), infinite at
    /// the lattice's far end `far`.
    #[inline(always)]
    fn exit_at(&self, index: usize, far: usize, line: f64) -> f64 {
        if index == far {
            f64::INFINITY
        } else {
            self.crossing(line)
        }
    }

    /// The walk's place in index `index` of the lattice of blocks of `1 << shift` cells
    /// (`far` its far end): the exit line and the exit (infinite at the far end, or on a
    /// fixed axis).
    #[inline(always)]
    fn cursor(&self, index: usize, shift: u32, far: usize) -> Cursor {
        let line = ((index + self.offset) << shift) as i64 as f64;
        let exit = if self.d == 0.0 || index == far {
            f64::INFINITY
        } else {
            self.crossing(line)
        };
        Cursor { index, line, exit }
    }

    /// The cell holding coordinate `v` by the edge rule.
    #[inline(always)]
    fn cell(&self, v: f64) -> usize {
        cell_index(v, self.origin, self.spacing, self.inv_spacing, self.cells)
    }

    /// The cells that hold the segment's start: on a moving axis the first one it leaves at
    /// `t >= 0` (the cell below when it starts on a line and moves up, as the plain walk
    /// starts); on a fixed axis every one whose closed extent holds it (two on a line).
    fn start_cells(&self) -> ([usize; 2], usize) {
        let cell = self.cell(self.a);
        let on_line = cell >= 1 && self.a == edge(self.origin, self.spacing, cell);
        if self.d > 0.0 && on_line {
            ([cell - 1, 0], 1)
        } else if self.d == 0.0 && on_line {
            ([cell, cell - 1], 2)
        } else {
            ([cell, 0], 1)
        }
    }

    /// The blocks of `1 << shift` cells that hold the segment's start (two only on a fixed
    /// axis along a block line).
    #[inline(always)]
    fn start_blocks(&self, shift: u32) -> ([usize; 2], usize) {
        let ([first, second], count) = self.starts;
        if count == 2 && first >> shift != second >> shift {
            ([first >> shift, second >> shift], 2)
        } else {
            ([first >> shift, 0], 1)
        }
    }

    /// The cells of block `block` of level 1 (of `1 << SHIFT` cells), in the direction of
    /// travel: first and last.
    #[inline(always)]
    fn children(&self, block: usize) -> (usize, usize) {
        let low = block << SHIFT;
        let high = (low + BRANCHING).min(self.cells) - 1;
        if self.d < 0.0 {
            (high, low)
        } else {
            (low, high)
        }
    }

    /// The cells of one axis that hold the point at `enter` inside a block's cells `(first,
    /// last)`: on a moving axis the first one left at or after it (the block's first when
    /// the segment came in across this axis's line), on a fixed axis the (one or two) cells
    /// of the block holding the segment.
    #[inline(always)]
    fn child_starts(
        &self,
        (first, last): (usize, usize),
        across: bool,
        enter: f64,
    ) -> ([Cursor; 2], usize) {
        let far = self.far(self.cells);
        let never = |index| Cursor {
            index,
            line: 0.0,
            exit: f64::INFINITY,
        };
        if across {
            ([self.cursor(first, 0, far), never(0)], 1)
        } else if self.d == 0.0 {
            let (low, high) = (first.min(last), first.max(last));
            let (cells, count) = self.starts;
            let mut out = [never(0); 2];
            let mut n = 0;
            for &cell in &cells[..count] {
                if (low..=high).contains(&cell) {
                    out[n] = never(cell);
                    n += 1;
                }
            }
            (out, n)
        } else {
            // The first cell of `first ..= last` the segment leaves at or after `enter`: the
            // cell of the point there (whose index the coordinate gives to within one cell
            // through rounding), moved on while it is left before `enter`, back while the
            // one before is not.
            let guess = self
                .cell(self.a + self.d * enter)
                .clamp(first.min(last), first.max(last));
            let mut cursor = self.cursor(guess, 0, far);
            while cursor.exit < enter && cursor.index != last {
                cursor = self.cursor(cursor.index.wrapping_add(self.step), 0, far);
            }
            while cursor.index != first {
                let before = self.cursor(cursor.index.wrapping_sub(self.step), 0, far);
                if before.exit < enter {
                    break;
                }
                cursor = before;
            }
            ([cursor, never(0)], 1)
        }
    }
}

/// Where a walk is on one axis: the index, the cell line of its exit in the direction of
/// travel (an exact integer float) and the parameter of that exit.
#[derive(Clone, Copy)]
struct Cursor {
    index: usize,
    line: f64,
    exit: f64,
}

/// Where the walk over the blocks of level 1 stands ([`BlockWalk::step`]): the block, each
/// axis's exit line and exit, the parameter where the segment entered the block and across
/// which of its lines ([`Waiting::entered`]); with the lattice's far ends and the steps of
/// index and line in the direction of travel.
#[derive(Clone, Copy)]
struct BlockWalk {
    i: usize,
    j: usize,
    x_line: f64,
    x_exit: f64,
    y_line: f64,
    y_exit: f64,
    t: f64,
    entered: u8,
    x_far: usize,
    y_far: usize,
    x_line_step: f64,
    y_line_step: f64,
}

impl BlockWalk {
    /// The walk over `blocks` (level 1) standing in block `(i, j)` at `t = 0`.
    #[inline(always)]
    fn new(x: &Axis, y: &Axis, blocks: &Level, (i, j): (usize, usize)) -> Self {
        let (x_far, y_far) = (x.far(blocks.columns), y.far(blocks.rows));
        let cx = x.cursor(i, SHIFT, x_far);
        let cy = y.cursor(j, SHIFT, y_far);
        BlockWalk {
            i,
            j,
            x_line: cx.line,
            x_exit: cx.exit,
            y_line: cy.line,
            y_exit: cy.exit,
            t: 0.0,
            entered: 0,
            x_far,
            y_far,
            x_line_step: x.sign * BRANCHING as f64,
            y_line_step: y.sign * BRANCHING as f64,
        }
    }

    /// Stands at the cursors `cx`, `cy` (level 1) at `t`, entered across `entered`.
    #[inline(always)]
    fn seat(&mut self, cx: Cursor, cy: Cursor, t: f64, entered: u8) {
        (self.i, self.x_line, self.x_exit) = (cx.index, cx.line, cx.exit);
        (self.j, self.y_line, self.y_exit) = (cy.index, cy.line, cy.exit);
        self.t = t;
        self.entered = entered;
    }

    /// One step of the plain walk's order over level 1: when the segment leaves the present
    /// block at or before `t = 1`, offers its piece up to that exit (through a corner also
    /// the two blocks beside the diagonal, with a zero-length piece) and moves into the next
    /// block; else offers nothing (the present block's piece to `t = 1` is the caller's) and
    /// returns false. `offer(column, row, ta, tb, entered)`.
    #[inline(always)]
    fn step(
        &mut self,
        x: &Axis,
        y: &Axis,
        offer: &mut impl FnMut(usize, usize, f64, f64, u8),
    ) -> bool {
        let (i, j, t) = (self.i, self.j, self.t);
        if self.x_exit < self.y_exit {
            if self.x_exit > 1.0 {
                return false;
            }
            offer(i, j, t, self.x_exit, self.entered);
            self.t = self.x_exit;
            // A finite exit is never at the lattice's far end: no stop to test.
            self.i = i.wrapping_add(x.step);
            self.x_line += self.x_line_step;
            self.x_exit = x.exit_at(self.i, self.x_far, self.x_line);
            self.entered = ACROSS_X;
        } else if self.y_exit < self.x_exit {
            if self.y_exit > 1.0 {
                return false;
            }
            offer(i, j, t, self.y_exit, self.entered);
            self.t = self.y_exit;
            self.j = j.wrapping_add(y.step);
            self.y_line += self.y_line_step;
            self.y_exit = y.exit_at(self.j, self.y_far, self.y_line);
            self.entered = ACROSS_Y;
        } else {
            let crossing = self.x_exit;
            // Both infinite, or both beyond the end (exits are never NaN).
            if crossing > 1.0 {
                return false;
            }
            offer(i, j, t, crossing, self.entered);
            // Through a corner: the two blocks beside the diagonal touch it too.
            let (next_i, next_j) = (i.wrapping_add(x.step), j.wrapping_add(y.step));
            offer(next_i, j, crossing, crossing, ACROSS_X);
            offer(i, next_j, crossing, crossing, ACROSS_Y);
            (self.i, self.j) = (next_i, next_j);
            self.x_line += self.x_line_step;
            self.y_line += self.y_line_step;
            self.x_exit = x.exit_at(next_i, self.x_far, self.x_line);
            self.y_exit = y.exit_at(next_j, self.y_far, self.y_line);
            self.entered = ACROSS_X | ACROSS_Y;
            self.t = crossing;
        }
        true
    }
}

/// [`Waiting::entered`]: across the line of the x axis (a column line) into the block.
const ACROSS_X: u8 = 1;
/// [`Waiting::entered`]: across a row line.
const ACROSS_Y: u8 = 2;

/// A block of level 1 that may hold a value below the floor: its bound, where the segment
/// enters it, its indices, and across which of its lines the segment came in ([`ACROSS_X`],
/// [`ACROSS_Y`], both at a corner, neither for the first block).
#[derive(Clone, Copy, Debug)]
struct Waiting {
    bound: f64,
    enter: f64,
    column: usize,
    row: usize,
    entered: u8,
}

/// What the walks of [`HeightGrid::cell_floored`] show a test: every block of level 1 and
/// every cell piece they visit. The check itself passes `()`, which sees nothing (and costs
/// nothing).
trait Probe {
    /// A block of level 1 and its piece `[ta, tb]`.
    #[inline(always)]
    fn block(&mut self, _column: usize, _row: usize, _ta: f64, _tb: f64) {}
    /// A cell and its piece `[ta, tb]`.
    #[inline(always)]
    fn cell(&mut self, _column: usize, _row: usize, _ta: f64, _tb: f64) {}
}

impl Probe for () {}

/// The segment and the grid of [`HeightGrid::cell_floored`], shared by its walks.
struct CellCheck<'a> {
    x: Axis,
    y: Axis,
    start_z: f64,
    end_z: f64,
    rise: f64,
    heights: &'a [f64],
    columns: usize,
}

impl<'a> CellCheck<'a> {
    fn new(grid: &'a HeightGrid, start: &Point3<f64>, end: &Point3<f64>) -> Self {
        let spec = grid.spec();
        let (inv_dx, inv_dy) = grid.inv_cell_sizes();
        CellCheck {
            x: Axis::new(
                start.x,
                end.x - start.x,
                spec.origin.x,
                spec.cell_size_x,
                inv_dx,
                spec.columns,
            ),
            y: Axis::new(
                start.y,
                end.y - start.y,
                spec.origin.y,
                spec.cell_size_y,
                inv_dy,
                spec.rows,
            ),
            start_z: start.z,
            end_z: end.z,
            rise: end.z - start.z,
            heights: grid.heights(),
            columns: spec.columns,
        }
    }
}

/// The lesser of two values, `a` when they are equal or `b` is NaN: one `minsd` (`f64::min`
/// takes half a dozen instructions for its NaN rule, in the walks' inner loops).
#[inline(always)]
fn least(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// (a) The whole segment against the highest terrain of the at most 2 x 2 blocks of the
/// finest level that hold every cell it may touch (one cell beyond the end points' cells each
/// way covers a line touched through rounding, one more the guess): the bound if it clears the
/// floor. Needs nothing of the walks' setup, so it runs before it (about a quarter of a plan's
/// segments clear here).
#[inline(always)]
fn quick(
    grid: &HeightGrid,
    pyramid: &MaxPyramid,
    start: &Point3<f64>,
    end: &Point3<f64>,
    floor: f64,
) -> Option<f64> {
    // The lowest altitude of the segment, to below rounding: `start + rise t` is monotone in
    // `t`, so its least is at `t = 0` or `t = 1`, and [`lerp`] gives `end` at `t = 1`.
    let lowest = least(least(start.z, end.z), start.z + (end.z - start.z));
    let spec = grid.spec();
    let (inv_dx, inv_dy) = grid.inv_cell_sizes();
    let span = |a: f64, b: f64, origin: f64, inv_spacing: f64, cells: usize| {
        // The reciprocal's guess is within one cell of the edge rule's cell.
        let last = cells as i64 - 1;
        let guess = |v: f64| ((v - origin) * inv_spacing) as i64;
        let (ga, gb) = (guess(a), guess(b));
        (
            (ga.min(gb) - 2).clamp(0, last) as usize,
            (ga.max(gb) + 2).clamp(0, last) as usize,
        )
    };
    let (x_low, x_high) = span(start.x, end.x, spec.origin.x, inv_dx, spec.columns);
    let (y_low, y_high) = span(start.y, end.y, spec.origin.y, inv_dy, spec.rows);
    for (k, level) in pyramid.levels.iter().enumerate() {
        // Blocks of `8^(k + 1)` cells: a shift, not a division.
        let shift = SHIFT * (k as u32 + 1);
        let (bx0, bx1) = (x_low >> shift, x_high >> shift);
        let (by0, by1) = (y_low >> shift, y_high >> shift);
        if bx1 - bx0 <= 1 && by1 - by0 <= 1 {
            let m = &level.maxima;
            let c = level.columns;
            let highest = m[by0 * c + bx0]
                .max(m[by0 * c + bx1])
                .max(m[by1 * c + bx0])
                .max(m[by1 * c + bx1]);
            let bound = lowest - highest;
            return (bound >= floor).then_some(bound);
        }
    }
    None
}

thread_local! {
    /// The waiting blocks of one segment, kept between segments (no allocation, no zeroing,
    /// per segment).
    static WAITING: std::cell::RefCell<Vec<Waiting>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl CellCheck<'_> {
    /// The plain walk's altitude at parameter `t` ([`lerp`]'s `z`, bit for bit).
    #[inline(always)]
    fn altitude(&self, t: f64) -> f64 {
        if t >= 1.0 {
            self.end_z
        } else {
            self.start_z + self.rise * t
        }
    }

    /// Steps (b) and (c) of [`HeightGrid::cell_floored`]; `RISING`: `rise >= 0`, where the
    /// lowest altitude over a piece is at its start (else at its end).
    fn floored<const RISING: bool>(
        &self,
        pyramid: &MaxPyramid,
        floor: f64,
        probe: &mut impl Probe,
    ) -> f64 {
        let blocks = &pyramid.levels[0];
        let ((_, nx), (_, ny)) = (self.x.start_blocks(SHIFT), self.y.start_blocks(SHIFT));
        if pyramid.levels.len() >= 2 && nx == 1 && ny == 1 {
            return self.floored_levels::<RISING>(pyramid, floor, probe);
        }
        WAITING.with_borrow_mut(|waiting| {
            waiting.clear();
            let mut cleared = f64::INFINITY;
            let (x_starts, nx) = self.x.start_blocks(SHIFT);
            let (y_starts, ny) = self.y.start_blocks(SHIFT);
            for &i in &x_starts[..nx] {
                for &j in &y_starts[..ny] {
                    cleared = least(
                        cleared,
                        self.walk_blocks::<RISING>(blocks, (i, j), floor, waiting, probe),
                    );
                }
            }
            self.walk_waiting::<RISING>(waiting, cleared, floor, probe)
        })
    }

    /// Step (c): the waiting blocks walked cell by cell, the lowest bound first, then the
    /// others in the order of the segment, each only if its bound is below the lowest cell
    /// value found (no cell of it can lower that value). Below the floor that lowest value
    /// is the exact minimum (every block left has a bound at least that high); otherwise the
    /// segment clears, and the least of what was proved (`cleared` the lowest bound of a
    /// block cleared) is a bound of its clearance at least `floor`.
    fn walk_waiting<const RISING: bool>(
        &self,
        waiting: &[Waiting],
        cleared: f64,
        floor: f64,
        probe: &mut impl Probe,
    ) -> f64 {
        let mut best = f64::INFINITY;
        let mut first = 0;
        for k in 1..waiting.len() {
            if waiting[k].bound < waiting[first].bound {
                first = k;
            }
        }
        if let Some(w) = waiting.get(first) {
            best = self.block_minimum::<RISING>(w, probe);
            for (k, w) in waiting.iter().enumerate() {
                // A NaN bound (an overflowing altitude) is walked, not skipped.
                if (w.bound < best || w.bound.is_nan()) && k != first {
                    best = least(best, self.block_minimum::<RISING>(w, probe));
                }
            }
        }
        if best < floor {
            best
        } else {
            least(best, cleared)
        }
    }

    /// The walk over the blocks of level 1 from the segment's start (in block `(i, j)`) to
    /// its end, the plain walk's pieces (a corner touches the two blocks beside the diagonal
    /// with a zero-length piece): each block's bound (the lowest altitude over its piece, to
    /// below rounding, minus its highest terrain; at most the value of any cell of it the
    /// segment crosses) either clears the floor or the block waits. Returns the lowest bound
    /// of a block cleared. Written out with every value in a local: the check's inner loop
    /// (about 23 blocks a segment on the paper plan).
    #[inline(always)]
    fn walk_blocks<const RISING: bool>(
        &self,
        blocks: &Level,
        (i, j): (usize, usize),
        floor: f64,
        waiting: &mut Vec<Waiting>,
        probe: &mut impl Probe,
    ) -> f64 {
        let mut walk = BlockWalk::new(&self.x, &self.y, blocks, (i, j));
        let maxima = blocks.maxima.as_slice();
        let columns = blocks.columns;
        let (z0, rise, z1) = (self.start_z, self.rise, self.end_z);
        let z_one = least(z0 + rise, z1);
        let mut cleared = f64::INFINITY;
        let mut offer = |i: usize, j: usize, ta: f64, tb: f64, entered: u8, cleared: &mut f64| {
            probe.block(i, j, ta, tb);
            let low = if RISING {
                // The end altitude is the highest: the minimum with it only matters at `t = 1`.
                least(z0 + rise * ta, z1)
            } else if tb >= 1.0 {
                // `tb` is at most 1 (a piece ends at an exit not beyond 1, or at 1): this is
                // `least(z0 + rise * tb, z1)` at `tb = 1`, computed once.
                z_one
            } else {
                z0 + rise * tb
            };
            let bound = low - maxima[j * columns + i];
            if bound >= floor {
                *cleared = least(*cleared, bound);
            } else {
                waiting.push(Waiting {
                    bound,
                    enter: ta,
                    column: i,
                    row: j,
                    entered,
                });
            }
        };
        while walk.step(&self.x, &self.y, &mut |i, j, ta, tb, entered| {
            offer(i, j, ta, tb, entered, &mut cleared);
        }) {}
        // The last piece, to the segment's end.
        offer(walk.i, walk.j, walk.t, 1.0, walk.entered, &mut cleared);
        cleared
    }

    /// Steps (b) and (c) over two levels: the blocks of level 2 (64 x 64 cells) along the
    /// segment, each cleared by its own bound or walked down over its blocks of level 1 with
    /// the very walk of [`CellCheck::walk_blocks`], in one pass that never restarts a block
    /// it walks on into the next (see [`CellCheck::walk_levels`]).
    fn floored_levels<const RISING: bool>(
        &self,
        pyramid: &MaxPyramid,
        floor: f64,
        probe: &mut impl Probe,
    ) -> f64 {
        WAITING.with_borrow_mut(|waiting| {
            waiting.clear();
            let cleared = self.walk_levels::<RISING>(pyramid, floor, waiting, probe);
            self.walk_waiting::<RISING>(waiting, cleared, floor, probe)
        })
    }

    /// The cursor of one axis at level 1 where the walk enters block `block` of level 2 at
    /// `t` after a block of level 2 it did not walk down: the block's first child when the
    /// segment came in across this axis's line, the start block on a fixed axis, else the
    /// first child of `block` the segment leaves after `t` (the state the walk over level 1
    /// would have there) and whether the one before it is left at `t` exactly (a corner of
    /// level 1 on a line of level 2).
    #[inline(always)]
    fn reseed(
        axis: &Axis,
        block: usize,
        children: usize,
        across: bool,
        start: usize,
        t: f64,
    ) -> (Cursor, Option<usize>) {
        let far = axis.far(children);
        let low = block << SHIFT;
        let high = (low + BRANCHING).min(children) - 1;
        let (first, last) = if axis.d < 0.0 {
            (high, low)
        } else {
            (low, high)
        };
        if across {
            return (axis.cursor(first, SHIFT, far), None);
        }
        if axis.d == 0.0 {
            return (axis.cursor(start, SHIFT, far), None);
        }
        let guess = (axis.cell(axis.a + axis.d * t) >> SHIFT).clamp(low, high);
        let mut cursor = axis.cursor(guess, SHIFT, far);
        while cursor.exit <= t && cursor.index != last {
            cursor = axis.cursor(cursor.index.wrapping_add(axis.step), SHIFT, far);
        }
        while cursor.index != first {
            let before = axis.cursor(cursor.index.wrapping_sub(axis.step), SHIFT, far);
            if before.exit < t {
                break;
            }
            if before.exit == t {
                return (cursor, Some(before.index));
            }
            cursor = before;
        }
        (cursor, None)
    }

    /// [`CellCheck::walk_blocks`] under a walk over the blocks of level 2: a block of level
    /// 2 whose bound (the lowest altitude over its piece, to below rounding, minus its
    /// highest terrain) clears the floor clears every block of level 1 in it (each of their
    /// bounds is at least as high: a sub-piece, a lower maximum), and is not walked down;
    /// the others are walked over level 1 from where the segment enters them, with the
    /// state the walk of [`CellCheck::walk_blocks`] has there (carried on from the block
    /// before when that one was walked down too, else found again by [`CellCheck::reseed`]),
    /// so that the blocks of level 1 offered there are that walk's, with their pieces, bit
    /// for bit (block lines of level 2 are lines of level 1, crossed at the same floats).
    /// The blocks waiting are thus those of [`CellCheck::walk_blocks`], in the same order.
    /// Needs one start block on each axis of level 1 and a pyramid of two levels at least.
    #[inline(always)]
    fn walk_levels<const RISING: bool>(
        &self,
        pyramid: &MaxPyramid,
        floor: f64,
        waiting: &mut Vec<Waiting>,
        probe: &mut impl Probe,
    ) -> f64 {
        let (blocks, outer) = (&pyramid.levels[0], &pyramid.levels[1]);
        let (x, y) = (&self.x, &self.y);
        let (x_far2, y_far2) = (x.far(outer.columns), y.far(outer.rows));
        let ([i0, _], _) = x.start_blocks(SHIFT);
        let ([j0, _], _) = y.start_blocks(SHIFT);
        let mut walk = BlockWalk::new(x, y, blocks, (i0, j0));
        let (mut bi, mut bj) = (i0 >> SHIFT, j0 >> SHIFT);
        let Cursor {
            line: mut x_line2,
            exit: mut x_exit2,
            ..
        } = x.cursor(bi, 2 * SHIFT, x_far2);
        let Cursor {
            line: mut y_line2,
            exit: mut y_exit2,
            ..
        } = y.cursor(bj, 2 * SHIFT, y_far2);
        let maxima = blocks.maxima.as_slice();
        let (maxima2, columns, columns2) = (outer.maxima.as_slice(), blocks.columns, outer.columns);
        let (z0, rise, z1) = (self.start_z, self.rise, self.end_z);
        let z_one = least(z0 + rise, z1);
        let (x_step, y_step) = (x.step, y.step);
        let (x_line_step2, y_line_step2) = (
            walk.x_line_step * BRANCHING as f64,
            walk.y_line_step * BRANCHING as f64,
        );
        // The lowest altitude over `[ta, tb]`, to below rounding (as in `walk_blocks`).
        let low = |ta: f64, tb: f64| {
            if RISING {
                least(z0 + rise * ta, z1)
            } else if tb >= 1.0 {
                z_one
            } else {
                z0 + rise * tb
            }
        };
        let mut cleared = f64::INFINITY;
        let mut offer = |i: usize, j: usize, ta: f64, tb: f64, entered: u8, cleared: &mut f64| {
            probe.block(i, j, ta, tb);
            let bound = low(ta, tb) - maxima[j * columns + i];
            if bound >= floor {
                *cleared = least(*cleared, bound);
            } else {
                waiting.push(Waiting {
                    bound,
                    enter: ta,
                    column: i,
                    row: j,
                    entered,
                });
            }
        };
        let mut t = 0.0;
        // Across which lines of level 2 the segment entered the block of level 2.
        let mut entered2 = 0;
        // Whether the walk over level 1 stands where the walk over level 2 does.
        let mut current = true;
        loop {
            let exit2 = least(x_exit2, y_exit2);
            let bound = low(t, if exit2 > 1.0 { 1.0 } else { exit2 }) - maxima2[bj * columns2 + bi];
            // A NaN bound (an overflowing altitude) is walked down, not cleared.
            let walked = bound < floor || bound.is_nan();
            if walked {
                if !current {
                    let (cx, x_before) =
                        Self::reseed(x, bi, blocks.columns, entered2 & ACROSS_X != 0, i0, t);
                    let (cy, y_before) =
                        Self::reseed(y, bj, blocks.rows, entered2 & ACROSS_Y != 0, j0, t);
                    walk.seat(cx, cy, t, entered2);
                    // A corner of level 1 on the line of level 2 just crossed: the block
                    // beside the diagonal in this block of level 2 touches it (the other one
                    // lies in the block cleared).
                    // (The walk over level 1 stood in block `(before, j_old)` or `(i_old,
                    // before)` and stepped both axes.)
                    if let Some(before) = x_before {
                        offer(before, walk.j, t, t, ACROSS_Y, &mut cleared);
                        walk.entered |= ACROSS_X;
                    }
                    if let Some(before) = y_before {
                        offer(walk.i, before, t, t, ACROSS_X, &mut cleared);
                        walk.entered |= ACROSS_Y;
                    }
                }
                // The walk of `walk_blocks` until it leaves this block of level 2.
                loop {
                    let more = walk.step(x, y, &mut |i, j, ta, tb, entered| {
                        offer(i, j, ta, tb, entered, &mut cleared);
                    });
                    if !more {
                        offer(walk.i, walk.j, walk.t, 1.0, walk.entered, &mut cleared);
                        return cleared;
                    }
                    // Lines of level 2 are lines of level 1, crossed at the same float.
                    if walk.t >= exit2 {
                        break;
                    }
                }
                current = true;
            } else {
                cleared = least(cleared, bound);
                if exit2 > 1.0 {
                    return cleared;
                }
                current = false;
            }
            // On to the next block of level 2.
            if x_exit2 < y_exit2 {
                bi = bi.wrapping_add(x_step);
                x_line2 += x_line_step2;
                x_exit2 = x.exit_at(bi, x_far2, x_line2);
                entered2 = ACROSS_X;
            } else if y_exit2 < x_exit2 {
                bj = bj.wrapping_add(y_step);
                y_line2 += y_line_step2;
                y_exit2 = y.exit_at(bj, y_far2, y_line2);
                entered2 = ACROSS_Y;
            } else {
                // Through a corner of level 2: after a block not walked down, the blocks of
                // level 1 beside the diagonal (in the two blocks of level 2 beside it) touch
                // it, as the walk over level 1 offers them.
                let (next_bi, next_bj) = (bi.wrapping_add(x_step), bj.wrapping_add(y_step));
                if !walked {
                    let child = |axis: &Axis, block: usize, cells: usize, last: bool| {
                        let low = block << SHIFT;
                        let high = (low + BRANCHING).min(cells) - 1;
                        if (axis.d < 0.0) == last { low } else { high }
                    };
                    let (first_i, last_i) = (
                        child(x, next_bi, blocks.columns, false),
                        child(x, bi, blocks.columns, true),
                    );
                    let (first_j, last_j) = (
                        child(y, next_bj, blocks.rows, false),
                        child(y, bj, blocks.rows, true),
                    );
                    offer(first_i, last_j, exit2, exit2, ACROSS_X, &mut cleared);
                    offer(last_i, first_j, exit2, exit2, ACROSS_Y, &mut cleared);
                }
                (bi, bj) = (next_bi, next_bj);
                x_line2 += x_line_step2;
                y_line2 += y_line_step2;
                x_exit2 = x.exit_at(bi, x_far2, x_line2);
                y_exit2 = y.exit_at(bj, y_far2, y_line2);
                entered2 = ACROSS_X | ACROSS_Y;
            }
            t = exit2;
        }
    }

    /// The exact minimum of `altitude - height` over the cells of waiting block `w` that the
    /// segment crosses, from where it enters the block: the plain cell walk's values of those
    /// cells, bit for bit.
    fn block_minimum<const RISING: bool>(&self, w: &Waiting, probe: &mut impl Probe) -> f64 {
        let (x_range, y_range) = (self.x.children(w.column), self.y.children(w.row));
        let (x_starts, nx) = self
            .x
            .child_starts(x_range, w.entered & ACROSS_X != 0, w.enter);
        let (y_starts, ny) = self
            .y
            .child_starts(y_range, w.entered & ACROSS_Y != 0, w.enter);
        // One start on each axis but for a fixed axis along a cell line: the common case
        // without the loops.
        if nx == 1 && ny == 1 {
            return self.walk_cells::<RISING>(
                (x_starts[0], y_starts[0]),
                (x_range.1, y_range.1),
                w.enter,
                probe,
            );
        }
        let mut lowest = f64::INFINITY;
        for &cx in &x_starts[..nx] {
            for &cy in &y_starts[..ny] {
                lowest = least(
                    lowest,
                    self.walk_cells::<RISING>((cx, cy), (x_range.1, y_range.1), w.enter, probe),
                );
            }
        }
        lowest
    }

    /// The plain cell walk from `(cx, cy)` at `t` until the segment's end or until it leaves
    /// the cells `..= stop` (in the direction of travel): the least value of the cells it
    /// crosses, each the altitude at its piece's lower end ([`lerp`]'s `z`: the altitude is
    /// linear in `t` and the height constant) minus its height, bit for bit.
    #[inline(always)]
    fn walk_cells<const RISING: bool>(
        &self,
        (cx, cy): (Cursor, Cursor),
        (x_stop, y_stop): (usize, usize),
        mut t: f64,
        probe: &mut impl Probe,
    ) -> f64 {
        let (x, y) = (&self.x, &self.y);
        let (x_far, y_far) = (x.far(x.cells), y.far(y.cells));
        let (mut i, mut x_line, mut x_exit) = (cx.index, cx.line, cx.exit);
        let (mut j, mut y_line, mut y_exit) = (cy.index, cy.line, cy.exit);
        let (x_step, y_step, x_sign, y_sign) = (x.step, y.step, x.sign, y.sign);
        let (heights, columns) = (self.heights, self.columns);
        let mut lowest = f64::INFINITY;
        let mut value = |i: usize, j: usize, ta: f64, tb: f64| {
            probe.cell(i, j, ta, tb);
            let v = self.altitude(if RISING { ta } else { tb }) - heights[j * columns + i];
            lowest = least(lowest, v);
        };
        loop {
            if x_exit < y_exit {
                if x_exit > 1.0 {
                    break;
                }
                value(i, j, t, x_exit);
                if i == x_stop {
                    return lowest;
                }
                t = x_exit;
                i = i.wrapping_add(x_step);
                x_line += x_sign;
                x_exit = x.exit_at(i, x_far, x_line);
            } else if y_exit < x_exit {
                if y_exit > 1.0 {
                    break;
                }
                value(i, j, t, y_exit);
                if j == y_stop {
                    return lowest;
                }
                t = y_exit;
                j = j.wrapping_add(y_step);
                y_line += y_sign;
                y_exit = y.exit_at(j, y_far, y_line);
            } else {
                let crossing = x_exit;
                if crossing > 1.0 {
                    break;
                }
                value(i, j, t, crossing);
                // Through a corner: the two cells beside the diagonal touch it too.
                let (more_x, more_y) = (i != x_stop, j != y_stop);
                let (next_i, next_j) = (i.wrapping_add(x_step), j.wrapping_add(y_step));
                if more_x {
                    value(next_i, j, crossing, crossing);
                }
                if more_y {
                    value(i, next_j, crossing, crossing);
                }
                if !(more_x && more_y) {
                    return lowest;
                }
                (i, j) = (next_i, next_j);
                x_line += x_sign;
                y_line += y_sign;
                x_exit = x.exit_at(i, x_far, x_line);
                y_exit = y.exit_at(j, y_far, y_line);
                t = crossing;
            }
        }
        value(i, j, t, 1.0);
        lowest
    }
}

impl HeightGrid {
    /// [`HeightGrid::exact_clearance_floored`] for the cell lookup, a segment inside the
    /// extent (both ends) and a pyramid of at least one level (see there and the module docs).
    fn cell_floored(
        &self,
        pyramid: &MaxPyramid,
        start: &Point3<f64>,
        end: &Point3<f64>,
        floor: f64,
    ) -> f64 {
        if let Some(bound) = quick(self, pyramid, start, end, floor) {
            return bound;
        }
        let check = CellCheck::new(self, start, end);
        // (b) The blocks of level 1 along the whole segment, (c) those that may hold a value
        // below the floor walked cell by cell.
        if check.rise >= 0.0 {
            check.floored::<true>(pyramid, floor, &mut ())
        } else {
            check.floored::<false>(pyramid, floor, &mut ())
        }
    }
}

/// `log2(BRANCHING)`.
const SHIFT: u32 = BRANCHING.trailing_zeros();

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use proptest::prelude::*;

    use super::*;
    use crate::grid::{GridSpec, LengthUnit, OutsidePolicy};
    use nalgebra::Point2;

    /// The walk before the skipping and the ordering: every block whose bound is below the
    /// floor walked down, in the order of the segment. The reference the pruned walk must
    /// equal bit for bit.
    fn unpruned(walk: &Walk<'_>, level: usize, span: (f64, f64), lowest: &mut Lowest) {
        if level == 0 {
            match walk.pyramid.lookup {
                HeightLookup::Cell => walk.grid.exact_cell(walk.start, walk.end, span, lowest),
                HeightLookup::Bilinear => {
                    walk.grid.exact_bilinear(walk.start, walk.end, span, lowest);
                }
            }
            return;
        }
        let (x_lines, y_lines) = walk.lines(level);
        let blocks = &walk.pyramid.levels[level - 1];
        let (start, end) = (walk.start, walk.end);
        traverse(
            &x_lines,
            &y_lines,
            start,
            end,
            span,
            &mut |bx, by, ta, tb| {
                let highest = blocks.maxima[by * blocks.columns + bx];
                let (za, zb) = (lerp(start, end, ta).z, lerp(start, end, tb).z);
                let bound = za.min(zb) - highest;
                if bound >= walk.floor {
                    lowest.offer(bound, if za <= zb { ta } else { tb }, highest);
                } else {
                    unpruned(walk, level - 1, (ta, tb), lowest);
                }
            },
        );
    }

    /// Both walks from every start level (the pruned one from the level the public check
    /// picks is among them).
    fn both(
        grid: &HeightGrid,
        pyramid: &MaxPyramid,
        start: &Point3<f64>,
        end: &Point3<f64>,
        floor: f64,
    ) -> Vec<(f64, f64)> {
        let walk = Walk {
            grid,
            pyramid,
            start,
            end,
            floor,
        };
        let mut out = Vec::new();
        let mut lowest = Lowest::new();
        let Some(span) = grid.inside_span(start, end, &mut lowest).unwrap() else {
            return out;
        };
        for level in 1..=pyramid.levels.len() {
            let (mut pruned, mut reference) = (Lowest::new(), Lowest::new());
            walk.level(level, span, &mut pruned);
            unpruned(&walk, level, span, &mut reference);
            out.push((pruned.minimum(), reference.minimum()));
        }
        out
    }

    fn grid() -> impl Strategy<Value = HeightGrid> {
        (1usize..70, 1usize..70, 0.2f64..2.0, any::<bool>()).prop_flat_map(
            |(columns, rows, size, lattice)| {
                proptest::collection::vec(0.0f64..3.0, columns * rows).prop_map(move |heights| {
                    let heights = if lattice {
                        heights.iter().map(|h| (h * 2.0).round() / 2.0).collect()
                    } else {
                        heights
                    };
                    let spec = GridSpec {
                        columns,
                        rows,
                        origin: Point2::new(-1.0, 2.0),
                        cell_size_x: size,
                        cell_size_y: 0.75 * size,
                        unit: LengthUnit::Kilometre,
                    };
                    HeightGrid::new(spec, heights)
                        .unwrap()
                        .with_outside_policy(OutsidePolicy::Clamp)
                        .unwrap()
                })
            },
        )
    }

    /// The bits of a piece's parameter, `-0` read as `0`: where the two walks take the larger
    /// of `0` and `-0` in another order, the altitude `start + rise t` there is the same float
    /// either way (`start + 0 == start + -0` unless `start` is `-0`, and then the clearance
    /// is a signed zero, whose `floor - value` is the same).
    fn bits(t: f64) -> u64 {
        (t + 0.0).to_bits()
    }

    /// The plain cell walk's pieces `(column, row, t_enter, t_leave)` of a segment inside the
    /// extent, as a sorted set of bits.
    fn plain_pieces(
        grid: &HeightGrid,
        a: &Point3<f64>,
        b: &Point3<f64>,
    ) -> Vec<(usize, usize, u64, u64)> {
        let (x_lines, y_lines) = grid.cell_lines();
        let mut out = Vec::new();
        traverse(&x_lines, &y_lines, a, b, (0.0, 1.0), &mut |i, j, ta, tb| {
            out.push((i, j, bits(ta), bits(tb)));
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Records the cell pieces the check's walks visit.
    struct Cells(Vec<(usize, usize, u64, u64)>);

    impl Probe for Cells {
        fn cell(&mut self, column: usize, row: usize, ta: f64, tb: f64) {
            self.0.push((column, row, bits(ta), bits(tb)));
        }
    }

    /// The cell check's pieces: every block of level 1 it crosses (an infinite floor keeps
    /// them all waiting), each walked down cell by cell.
    fn block_pieces(
        grid: &HeightGrid,
        pyramid: &MaxPyramid,
        a: &Point3<f64>,
        b: &Point3<f64>,
    ) -> Vec<(usize, usize, u64, u64)> {
        let check = CellCheck::new(grid, a, b);
        let level = &pyramid.levels[0];
        let mut waiting = Vec::new();
        let (x_starts, nx) = check.x.start_blocks(SHIFT);
        let (y_starts, ny) = check.y.start_blocks(SHIFT);
        for &i in &x_starts[..nx] {
            for &j in &y_starts[..ny] {
                if check.rise >= 0.0 {
                    check.walk_blocks::<true>(level, (i, j), f64::INFINITY, &mut waiting, &mut ());
                } else {
                    check.walk_blocks::<false>(level, (i, j), f64::INFINITY, &mut waiting, &mut ());
                }
            }
        }
        let mut cells = Cells(Vec::new());
        for w in &waiting {
            if check.rise >= 0.0 {
                check.block_minimum::<true>(w, &mut cells);
            } else {
                check.block_minimum::<false>(w, &mut cells);
            }
        }
        let mut out = cells.0;
        out.sort_unstable();
        out.dedup();
        out
    }

    /// A segment inside `grid`'s extent from unit coordinates: snapped to the cell lattice
    /// (along lines, through corners), vertical, horizontal or of zero length when asked.
    fn segment(
        grid: &HeightGrid,
        (ua, va, za): (f64, f64, f64),
        (ub, vb, zb): (f64, f64, f64),
        (snap, vertical, horizontal): (bool, bool, bool),
    ) -> (Point3<f64>, Point3<f64>) {
        let spec = *grid.spec();
        let (min, max) = (grid.min_corner(), grid.max_corner());
        let at = |u: f64, v: f64, z: f64| {
            let (u, v) = if snap {
                let q = |u: f64, n: usize| (u * n as f64).round() / n as f64;
                (q(u, spec.columns), q(v, spec.rows))
            } else {
                (u, v)
            };
            Point3::new(min.x + u * (max.x - min.x), min.y + v * (max.y - min.y), z)
        };
        let ub = if vertical { ua } else { ub };
        let vb = if horizontal { va } else { vb };
        (at(ua, va, za), at(ub, vb, zb))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The cell check walks the very cells of the plain walk, with the same pieces bit
        /// for bit: the blocks of level 1 along the segment, each walked down from where the
        /// segment enters it (along lines, through corners, vertical, of zero length).
        #[test]
        fn the_cell_check_walks_the_plain_walks_pieces(
            grid in grid(),
            a in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
            b in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
            shape in (any::<bool>(), any::<bool>(), any::<bool>()),
        ) {
            let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
            prop_assume!(!pyramid.levels.is_empty());
            let (a, b) = segment(&grid, a, b, shape);
            let plain = plain_pieces(&grid, &a, &b);
            prop_assert_eq!(&block_pieces(&grid, &pyramid, &a, &b), &plain);
        }

        /// Below the floor the cell check is the plain cell walk's minimum bit for bit (so
        /// the graded constraint `floor - value` is where it is positive); at or above it, it
        /// is a bound it proved: at least the floor and at most the plain walk's minimum.
        #[test]
        fn the_cell_check_is_the_plain_walk_below_the_floor(
            grid in grid(),
            a in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
            b in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
            shape in (any::<bool>(), any::<bool>(), any::<bool>()),
            floor in -1.0f64..2.0,
        ) {
            let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
            let (a, b) = segment(&grid, a, b, shape);
            let plain = grid.exact_clearance(&a, &b, HeightLookup::Cell).unwrap().minimum;
            let fast = grid.exact_clearance_floored(&pyramid, &a, &b, floor).unwrap();
            if plain < floor {
                prop_assert_eq!((floor - fast).to_bits(), (floor - plain).to_bits(), "{} vs {}", fast, plain);
            } else {
                prop_assert!(fast >= floor && fast <= plain, "{fast} vs {plain}, floor {floor}");
            }
        }
    }

    /// A fraction `numerator / denominator` with a positive denominator, for the oracle below.
    #[derive(Clone, Copy)]
    struct Ratio(i128, i128);

    impl Ratio {
        fn new(numerator: i128, denominator: i128) -> Self {
            if denominator < 0 {
                Ratio(-numerator, -denominator)
            } else {
                Ratio(numerator, denominator)
            }
        }

        fn less(self, other: Ratio) -> bool {
            self.0 * other.1 < other.0 * self.1
        }

        fn value(self) -> f64 {
            self.0 as f64 / self.1 as f64
        }
    }

    /// An independent oracle of the exact check on a lattice where every coordinate is an
    /// integer count of `1 / 64` cell (cell sizes powers of two, the origin an integer): every
    /// cell whose closed square meets the closed ground track, found by exact rational
    /// clipping (no walk), and for each the lowest altitude over the parameters where the
    /// track is in it (`z` is linear in `t`: an end of that interval), minus its height. The
    /// first and last cell of each axis extend to infinity (the clamp policy). Returns the cells
    /// and the minimum.
    fn oracle(
        grid: &HeightGrid,
        (ax, ay, za): (i64, i64, f64),
        (bx, by, zb): (i64, i64, f64),
    ) -> (Vec<(usize, usize)>, f64) {
        let spec = *grid.spec();
        let (dx, dy) = (i128::from(bx - ax), i128::from(by - ay));
        // The parameters where one axis's coordinate is in `[low, high]` (`None`: unbounded).
        let interval = |a: i64, d: i128, low: Option<i128>, high: Option<i128>| {
            let (mut lo, mut hi) = (Ratio(0, 1), Ratio(1, 1));
            let a = i128::from(a);
            if d == 0 {
                let inside = low.is_none_or(|l| l <= a) && high.is_none_or(|h| a <= h);
                return inside.then_some((lo, hi));
            }
            for (bound, is_low) in [(low, true), (high, false)] {
                if let Some(b) = bound {
                    let t = Ratio::new(b - a, d);
                    // Entering across the bound when moving towards the inside.
                    if (d > 0) == is_low {
                        if lo.less(t) {
                            lo = t;
                        }
                    } else if t.less(hi) {
                        hi = t;
                    }
                }
            }
            (!hi.less(lo)).then_some((lo, hi))
        };
        let rise = zb - za;
        let mut cells = Vec::new();
        let mut minimum = f64::INFINITY;
        for j in 0..spec.rows {
            let y_low = (j > 0).then_some(64 * j as i128);
            let y_high = (j + 1 < spec.rows).then_some(64 * (j as i128 + 1));
            let Some((ylo, yhi)) = interval(ay, dy, y_low, y_high) else {
                continue;
            };
            for i in 0..spec.columns {
                let x_low = (i > 0).then_some(64 * i as i128);
                let x_high = (i + 1 < spec.columns).then_some(64 * (i as i128 + 1));
                let Some((xlo, xhi)) = interval(ax, dx, x_low, x_high) else {
                    continue;
                };
                let lo = if xlo.less(ylo) { ylo } else { xlo };
                let hi = if xhi.less(yhi) { xhi } else { yhi };
                if hi.less(lo) {
                    continue;
                }
                cells.push((i, j));
                let t = if rise >= 0.0 { lo } else { hi };
                let z = if t.0 == t.1 {
                    zb
                } else {
                    za + rise * t.value()
                };
                minimum = minimum.min(z - grid.heights()[j * spec.columns + i]);
            }
        }
        (cells, minimum)
    }

    /// `columns x rows` cells of `heights` on the oracle's lattice: the origin at (-3, 5),
    /// square cells of side `2^power`, clamped outside.
    fn oracle_lattice_grid(
        columns: usize,
        rows: usize,
        power: i32,
        heights: Vec<f64>,
    ) -> HeightGrid {
        let size = 2f64.powi(power);
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(-3.0, 5.0),
            cell_size_x: size,
            cell_size_y: size,
            unit: LengthUnit::Kilometre,
        };
        HeightGrid::new(spec, heights)
            .unwrap()
            .with_outside_policy(OutsidePolicy::Clamp)
            .unwrap()
    }

    /// A grid on the oracle's lattice: the origin at integer coordinates, square cells of a
    /// power of two.
    fn lattice_grid() -> impl Strategy<Value = HeightGrid> {
        (1usize..40, 1usize..40, -2i32..=1, any::<bool>()).prop_flat_map(
            |(columns, rows, power, lattice)| {
                proptest::collection::vec(0.0f64..3.0, columns * rows).prop_map(move |heights| {
                    let heights = if lattice {
                        heights.iter().map(|h| (h * 2.0).round() / 2.0).collect()
                    } else {
                        heights
                    };
                    oracle_lattice_grid(columns, rows, power, heights)
                })
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Skipping the blocks that cannot lower the running minimum, and refining the lowest
        /// bound first, changes no bit of the result: for cell heights the same float as the
        /// walk that refines every block below the floor; for bilinear patches the same to
        /// 1e-12 relative (a patch's computed height may exceed its corners' maximum by an
        /// ulp).
        #[test]
        fn skipping_blocks_changes_no_bit(
            grid in grid(),
            (ua, va, za) in (-0.2f64..=1.2, -0.2f64..=1.2, 0.0f64..4.0),
            (ub, vb, zb) in (-0.2f64..=1.2, -0.2f64..=1.2, 0.0f64..4.0),
            floor in -1.0f64..2.0,
            snap in any::<bool>(),
        ) {
            let spec = *grid.spec();
            let (min, max) = (grid.min_corner(), grid.max_corner());
            let at = |u: f64, v: f64, z: f64| {
                let (u, v) = if snap {
                    let q = |u: f64, n: usize| (u * n as f64).round() / n as f64;
                    (q(u, spec.columns), q(v, spec.rows))
                } else {
                    (u, v)
                };
                Point3::new(min.x + u * (max.x - min.x), min.y + v * (max.y - min.y), z)
            };
            let (a, b) = (at(ua, va, za), at(ub, vb, zb));
            for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
                let pyramid = MaxPyramid::new(&grid, lookup);
                for (pruned, reference) in both(&grid, &pyramid, &a, &b, floor) {
                    match lookup {
                        HeightLookup::Cell => prop_assert_eq!(pruned.to_bits(), reference.to_bits()),
                        HeightLookup::Bilinear => prop_assert!(
                            (pruned - reference).abs() <= 1e-12 * reference.abs().max(1.0),
                            "{pruned} vs {reference}"
                        ),
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Against the independent oracle (exact rational clipping of every cell's closed
        /// square, no walk): the plain walk crosses exactly the oracle's cells (along lines,
        /// through corners, vertical, of zero length, ends on the extent's edge or beyond it);
        /// the plain walk's minimum is the oracle's to 1e-12 (the crossing parameters are
        /// rounded divisions); and the fast check never calls clear a segment that the oracle
        /// finds below the floor by more than that tolerance, and is the oracle's value, to the
        /// same tolerance, wherever it reports a violation.
        #[test]
        fn the_checks_agree_with_an_independent_oracle(
            grid in lattice_grid(),
            a in (-8i64..=72, -8i64..=72, 0.0f64..4.0),
            b in (-8i64..=72, -8i64..=72, 0.0f64..4.0),
            snap in (0usize..4, any::<bool>(), any::<bool>()),
            floor in -1.0f64..2.0,
        ) {
            let spec = *grid.spec();
            // Ends as counts of 1/64 cell over a range a little wider than the grid; snapped
            // to cell lines or half cells when asked, with a vertical or horizontal track.
            let scale = |u: i64, n: usize| u * n as i64;
            let quantum = [1, 8, 32, 64][snap.0];
            let q = |u: i64| (u / quantum) * quantum;
            let (ax, ay) = (q(scale(a.0, spec.columns)), q(scale(a.1, spec.rows)));
            let (mut bx, mut by) = (q(scale(b.0, spec.columns)), q(scale(b.1, spec.rows)));
            if snap.1 {
                bx = ax;
            }
            if snap.2 {
                by = ay;
            }
            let size = spec.cell_size_x;
            let point = |x: i64, y: i64, z: f64| Point3::new(
                spec.origin.x + x as f64 * size / 64.0,
                spec.origin.y + y as f64 * size / 64.0,
                z,
            );
            let (pa, pb) = (point(ax, ay, a.2), point(bx, by, b.2));
            let (cells, expected) = oracle(&grid, (ax, ay, a.2), (bx, by, b.2));
            let mut walked: Vec<(usize, usize)> = plain_pieces(&grid, &pa, &pb)
                .into_iter()
                .map(|(i, j, _, _)| (i, j))
                .collect();
            walked.dedup();
            let mut cells = cells;
            cells.sort_unstable();
            prop_assert_eq!(&walked, &cells);
            let tolerance = 1e-12 * expected.abs().max(1.0);
            let plain = grid.exact_clearance(&pa, &pb, HeightLookup::Cell).unwrap().minimum;
            prop_assert!((plain - expected).abs() <= tolerance, "plain {plain} oracle {expected}");
            let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
            let fast = grid.exact_clearance_floored(&pyramid, &pa, &pb, floor).unwrap();
            if fast >= floor {
                prop_assert!(expected >= floor - tolerance, "clear {fast}, oracle {expected}, floor {floor}");
            } else {
                prop_assert!((fast - expected).abs() <= tolerance, "fast {fast} oracle {expected}");
            }
        }
    }

    /// A grid of up to 5 x 5 blocks of level 2 (up to 320 x 320 cells) whose blocks of
    /// level 2 have their own height scales (some near zero, so that segments clear them),
    /// on the oracle's lattice (integer origin, square cells of a power of two), with
    /// heights from a cheap hash (a vector of 40,000 drawn heights makes slow cases).
    fn wide_grid() -> impl Strategy<Value = HeightGrid> {
        (
            prop_oneof![1usize..=64, 65usize..=320],
            prop_oneof![1usize..=64, 65usize..=320],
            -2i32..=1,
            proptest::collection::vec(prop_oneof![Just(0.0f64), 0.0f64..3.0], 25),
            any::<u64>(),
            any::<bool>(),
        )
            .prop_map(|(columns, rows, power, scales, seed, lattice)| {
                let mut heights = Vec::with_capacity(columns * rows);
                for row in 0..rows {
                    for column in 0..columns {
                        let mut h = seed ^ ((row as u64) << 32 | column as u64);
                        h = h.wrapping_mul(0x9E37_79B9_7F4A_7C15);
                        h ^= h >> 29;
                        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
                        h ^= h >> 32;
                        let noise = (h >> 11) as f64 / (1u64 << 53) as f64;
                        let scale = scales[(row >> 6).min(4) * 5 + (column >> 6).min(4)];
                        let v = scale * noise;
                        heights.push(if lattice { (v * 2.0).round() / 2.0 } else { v });
                    }
                }
                oracle_lattice_grid(columns, rows, power, heights)
            })
    }

    /// A segment inside a [`wide_grid`] from ends in 1/64 cell, snapped to cell lines, lines
    /// of level 1 or lines of level 2 when asked (so that it runs along them and through
    /// their corners), vertical or horizontal when asked.
    fn wide_segment(
        grid: &HeightGrid,
        (a, b): ((u64, u64, f64), (u64, u64, f64)),
        (quantum, vertical, horizontal): (usize, bool, bool),
    ) -> (Point3<f64>, Point3<f64>) {
        let spec = *grid.spec();
        let quantum = [1, 64, 512, 4096][quantum];
        let q = |u: u64, n: usize| {
            let u = u % (n as u64 * 64 + 1);
            (u / quantum) * quantum
        };
        let (ax, ay) = (q(a.0, spec.columns), q(a.1, spec.rows));
        let bx = if vertical { ax } else { q(b.0, spec.columns) };
        let by = if horizontal { ay } else { q(b.1, spec.rows) };
        let size = spec.cell_size_x;
        let point = |x: u64, y: u64, z: f64| {
            Point3::new(
                spec.origin.x + x as f64 * size / 64.0,
                spec.origin.y + y as f64 * size / 64.0,
                z,
            )
        };
        (point(ax, ay, a.2), point(bx, by, b.2))
    }

    /// The waiting blocks of a walk, as a sorted list of bits.
    fn waiting_bits(waiting: &[Waiting]) -> Vec<(usize, usize, u64, u64, u8)> {
        let mut out: Vec<_> = waiting
            .iter()
            .map(|w| (w.column, w.row, w.bound.to_bits(), bits(w.enter), w.entered))
            .collect();
        out.sort_unstable();
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// The walk over two levels keeps waiting exactly the blocks of level 1 that the walk
        /// over level 1 alone keeps waiting, with the same bounds, entries and lines of entry
        /// bit for bit (an infinite floor keeps every block waiting, so that every block of
        /// level 2 is walked down, after a jump when the floor is met by the one before), and
        /// proves a bound at least the floor for what it clears; the whole check is the plain
        /// walk's minimum bit for bit below the floor, a bound in `[floor, minimum]` above.
        #[test]
        fn the_walk_over_two_levels_keeps_the_same_blocks_waiting(
            grid in wide_grid(),
            ends in ((any::<u64>(), any::<u64>(), 1.0f64..4.0), (any::<u64>(), any::<u64>(), 1.0f64..4.0)),
            shape in (0usize..4, proptest::bool::weighted(0.15), proptest::bool::weighted(0.15)),
            floor in prop_oneof![Just(f64::INFINITY), -1.0f64..2.0],
        ) {
            let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
            prop_assume!(pyramid.levels.len() >= 2);
            let (a, b) = wide_segment(&grid, ends, shape);
            let check = CellCheck::new(&grid, &a, &b);
            let ((_, nx), (_, ny)) = (check.x.start_blocks(SHIFT), check.y.start_blocks(SHIFT));
            if nx == 1 && ny == 1 {
                let (mut one, mut two) = (Vec::new(), Vec::new());
                let cleared = if check.rise >= 0.0 {
                    let level = &pyramid.levels[0];
                    let (i, j) = (check.x.starts.0[0] >> SHIFT, check.y.starts.0[0] >> SHIFT);
                    check.walk_blocks::<true>(level, (i, j), floor, &mut one, &mut ());
                    check.walk_levels::<true>(&pyramid, floor, &mut two, &mut ())
                } else {
                    let level = &pyramid.levels[0];
                    let (i, j) = (check.x.starts.0[0] >> SHIFT, check.y.starts.0[0] >> SHIFT);
                    check.walk_blocks::<false>(level, (i, j), floor, &mut one, &mut ());
                    check.walk_levels::<false>(&pyramid, floor, &mut two, &mut ())
                };
                prop_assert_eq!(waiting_bits(&two), waiting_bits(&one));
                prop_assert!(cleared >= floor, "cleared {cleared} below floor {floor}");
            }
            if floor.is_finite() {
                let plain = grid.exact_clearance(&a, &b, HeightLookup::Cell).unwrap().minimum;
                let fast = grid.exact_clearance_floored(&pyramid, &a, &b, floor).unwrap();
                if plain < floor {
                    prop_assert_eq!((floor - fast).to_bits(), (floor - plain).to_bits(), "{} vs {}", fast, plain);
                } else {
                    prop_assert!(fast >= floor && fast <= plain, "{fast} vs {plain}, floor {floor}");
                }
            }
        }
    }

    /// The walk over two levels against the walk over level 1 on a checkerboard of blocks
    /// of level 2 (flat ground and high ground), for every pair of ends on a lattice of
    /// lines of level 1: segments along lines of both levels, through corners of level 2,
    /// and through corners of level 1 on a line of level 2, where the walk jumps back in
    /// after a block it cleared.
    #[test]
    fn the_walk_over_two_levels_keeps_the_same_blocks_through_corners() {
        let (columns, rows) = (200, 136);
        let mut heights = Vec::with_capacity(columns * rows);
        for row in 0..rows {
            for column in 0..columns {
                let high = ((row >> 6) + (column >> 6)) % 2 == 1;
                let wiggle = ((row * 7 + column * 13) % 5) as f64 * 0.1;
                heights.push(if high { 1.5 + wiggle } else { 0.0 });
            }
        }
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(-3.0, 5.0),
            cell_size_x: 0.5,
            cell_size_y: 0.5,
            unit: LengthUnit::Kilometre,
        };
        let grid = HeightGrid::new(spec, heights).unwrap();
        let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
        let lattice = [0usize, 3, 8, 16, 56, 64, 72, 128, 136];
        let points: Vec<(usize, usize)> = lattice
            .iter()
            .flat_map(|&u| lattice.iter().map(move |&v| (u, v)))
            .filter(|&(u, v)| u <= columns && v <= rows)
            .collect();
        let at = |(u, v): (usize, usize), z: f64| {
            Point3::new(
                spec.origin.x + u as f64 * 0.5,
                spec.origin.y + v as f64 * 0.5,
                z,
            )
        };
        let (mut compared, mut violating) = (0, 0);
        for &p in &points {
            for &q in &points {
                for (za, zb) in [(1.2, 1.2), (2.4, 0.9)] {
                    let (a, b) = (at(p, za), at(q, zb));
                    for floor in [0.5, f64::INFINITY] {
                        let check = CellCheck::new(&grid, &a, &b);
                        let ((_, nx), (_, ny)) =
                            (check.x.start_blocks(SHIFT), check.y.start_blocks(SHIFT));
                        if nx == 1 && ny == 1 {
                            let (mut one, mut two) = (Vec::new(), Vec::new());
                            let level = &pyramid.levels[0];
                            let (i, j) =
                                (check.x.starts.0[0] >> SHIFT, check.y.starts.0[0] >> SHIFT);
                            let cleared = if check.rise >= 0.0 {
                                check.walk_blocks::<true>(level, (i, j), floor, &mut one, &mut ());
                                check.walk_levels::<true>(&pyramid, floor, &mut two, &mut ())
                            } else {
                                check.walk_blocks::<false>(level, (i, j), floor, &mut one, &mut ());
                                check.walk_levels::<false>(&pyramid, floor, &mut two, &mut ())
                            };
                            assert_eq!(waiting_bits(&two), waiting_bits(&one), "{a} {b} {floor}");
                            assert!(cleared >= floor, "{a} {b} {floor}");
                            compared += 1;
                        }
                        if floor.is_finite() {
                            let plain = grid
                                .exact_clearance(&a, &b, HeightLookup::Cell)
                                .unwrap()
                                .minimum;
                            let fast = grid
                                .exact_clearance_floored(&pyramid, &a, &b, floor)
                                .unwrap();
                            if plain < floor {
                                violating += 1;
                                assert_eq!((floor - fast).to_bits(), (floor - plain).to_bits());
                            } else {
                                assert!(fast >= floor && fast <= plain, "{a} {b}");
                            }
                        }
                    }
                }
            }
        }
        assert!(compared > 1000 && violating > 100, "{compared} {violating}");
    }
}
