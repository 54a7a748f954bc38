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
//! that fails, it walks the blocks of the next finer level along the segment, clears those whose
//! maximum lies at least `floor` below the segment's lowest altitude over the block's piece, and
//! walks the others one level down inside the block, lowest bound first, down to the cells,
//! skipping every block whose bound is not below the lowest cell value found. Every walk is one
//! stepped-axis walk ([`walk_lattice`]) whose crossing parameters are the plain cell walk's own
//! floats: block lines are cell lines (line `kb` of level `l` is cell line `kb 8^l`, the same
//! `edge`), and a cell's piece is the intersection of its column's and its row's parameter
//! intervals with `[0, 1]`, so a block walked down from where the segment enters it visits the
//! plain walk's very cells with its very pieces (proptests: the pieces as a set, bit for bit),
//! and a minimum below `floor` is the plain walk's bit for bit.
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
        *grid.spec() == self.spec
            && grid.mean_height().to_bits() == self.mean.to_bits()
            && grid.max_height().to_bits() == self.highest.to_bits()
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

/// One axis of a segment's walk over a lattice of cells (`cells_per_index == 1`) or of the
/// pyramid's blocks (`8^l`): the crossing parameters of its lines, by the plain walk's own
/// formula (`(edge(k) - a) / d`, [`Lines`]), so that a block line's crossing is the very float
/// at which the plain walk crosses that cell line. The first and last index extend to
/// infinity (index clamping, as in the plain walk).
#[derive(Clone, Copy)]
struct Track {
    /// The segment's start coordinate and its change along the axis.
    a: f64,
    d: f64,
    /// The cell lattice: `edge(origin, spacing, k)` is cell line `k`.
    origin: f64,
    spacing: f64,
    inv_spacing: f64,
    cells: usize,
    /// Cells per index of this lattice and the count of indices.
    per_index: usize,
    count: usize,
    /// The lattice's far end in the direction of travel, where the exit is infinite.
    far: usize,
    /// The step to the next index (`1`, or `-1` wrapping) and the offset of an index's exit
    /// line (`1` up, `0` down).
    step: usize,
    offset: usize,
}

impl Track {
    fn new(a: f64, d: f64, origin: f64, spacing: f64, inv_spacing: f64, cells: usize) -> Self {
        Track {
            a,
            d,
            origin,
            spacing,
            inv_spacing,
            cells,
            per_index: 1,
            count: cells,
            far: if d < 0.0 { 0 } else { cells - 1 },
            step: if d < 0.0 { usize::MAX } else { 1 },
            offset: usize::from(d > 0.0),
        }
    }

    /// The same axis over blocks of `per_index` cells.
    fn coarse(self, per_index: usize, count: usize) -> Self {
        Track {
            per_index,
            count,
            far: if self.d < 0.0 { 0 } else { count - 1 },
            ..self
        }
    }

    /// On a moving axis, the parameter at which the segment leaves index `i` in its
    /// direction of travel (infinite at the lattice's far end): the plain walk's
    /// `Lines::next_crossing` of the same line, bit for bit. (A fixed axis never leaves an
    /// index: its callers take infinity without asking.)
    #[inline(always)]
    fn exit(&self, i: usize) -> f64 {
        if i == self.far {
            f64::INFINITY
        } else {
            (edge(
                self.origin,
                self.spacing,
                (i + self.offset) * self.per_index,
            ) - self.a)
                / self.d
        }
    }

    /// The exit of index `i` on any axis: infinite on a fixed one.
    #[inline(always)]
    fn exit_or_never(&self, i: usize) -> f64 {
        if self.d == 0.0 {
            f64::INFINITY
        } else {
            self.exit(i)
        }
    }

    /// The next index in the direction of travel (only called on a moving axis, before its
    /// far end).
    #[inline(always)]
    fn next(&self, i: usize) -> usize {
        i.wrapping_add(self.step)
    }

    /// The cell holding coordinate `v` by the lattice's edge rule.
    #[inline(always)]
    fn cell(&self, v: f64) -> usize {
        cell_index(v, self.origin, self.spacing, self.inv_spacing, self.cells)
    }

    /// The indices of this lattice that hold the segment's start: on a moving axis the first
    /// one it leaves at `t >= 0` (the cell below when it starts on a line and moves up, as the
    /// plain walk starts); on a fixed axis every one whose closed extent holds it (two on a
    /// line).
    fn starts(&self) -> ([usize; 2], usize) {
        let cell = self.cell(self.a);
        let on_line = cell >= 1 && self.a == edge(self.origin, self.spacing, cell);
        let index = |cell: usize| cell / self.per_index;
        if self.d > 0.0 && on_line {
            ([index(cell - 1), 0], 1)
        } else if self.d == 0.0 && on_line && index(cell - 1) != index(cell) {
            ([index(cell), index(cell - 1)], 2)
        } else {
            // Off a line, or both cells beside it in one block.
            ([index(cell), 0], 1)
        }
    }

    /// The previous index in the direction of travel.
    #[inline(always)]
    fn previous(&self, i: usize) -> usize {
        i.wrapping_sub(self.step)
    }

    /// On a moving axis, the first index of `first ..= last` (in the direction of travel)
    /// that the segment leaves at or after `t` (so the one that holds the point at `t`, the
    /// plain walk's there), and its exit; `guess` (the coordinate of the point at `t`, whose
    /// index is off by one at most through rounding) saves most of the search.
    #[inline(always)]
    fn first_leaving(&self, (first, last): (usize, usize), t: f64, guess: f64) -> (usize, f64) {
        let mut i = (self.cell(guess) / self.per_index).clamp(first.min(last), first.max(last));
        let mut exit = self.exit(i);
        while exit < t && i != last {
            i = self.next(i);
            exit = self.exit(i);
        }
        while i != first {
            let before = self.previous(i);
            let before_exit = self.exit(before);
            if before_exit < t {
                break;
            }
            (i, exit) = (before, before_exit);
        }
        (i, exit)
    }

    /// The indices of this lattice inside index `parent` of the next coarser one, in the
    /// direction of travel: first and last.
    #[inline(always)]
    fn children(&self, parent: usize) -> (usize, usize) {
        let low = parent * BRANCHING;
        let high = (low + BRANCHING).min(self.count) - 1;
        if self.d < 0.0 {
            (high, low)
        } else {
            (low, high)
        }
    }
}

/// The walk over the indices `(i, j)` of a lattice whose closed extent the segment's ground
/// track meets for `t` in `[t, 1]`, from `(i, j)` (whose extents hold the point at `t`, with
/// exits `xh`, `yh`) to the segment's end or until it leaves the indices `..= stop` (in the
/// direction of travel): `visit(i, j, t_enter, t_leave, entered)` with the plain walk's
/// pieces (a corner touches the two indices beside the diagonal with a zero-length piece),
/// `entered` saying across which of the index's lines the segment came in ([`ACROSS_X`],
/// [`ACROSS_Y`], both, or neither for the first index).
#[inline(always)]
fn walk_lattice(
    (x, y): (&Track, &Track),
    (mut i, mut j): (usize, usize),
    (mut xh, mut yh): (f64, f64),
    (x_stop, y_stop): (usize, usize),
    mut t: f64,
    visit: &mut impl FnMut(usize, usize, f64, f64, u8),
) {
    let mut entered = 0;
    loop {
        let crossing = xh.min(yh);
        if crossing > 1.0 {
            visit(i, j, t, 1.0, entered);
            return;
        }
        visit(i, j, t, crossing, entered);
        if xh < yh {
            if i == x_stop {
                return;
            }
            i = x.next(i);
            xh = x.exit(i);
            entered = ACROSS_X;
        } else if yh < xh {
            if j == y_stop {
                return;
            }
            j = y.next(j);
            yh = y.exit(j);
            entered = ACROSS_Y;
        } else {
            // Through a corner: the two indices beside the diagonal touch it too.
            let (more_x, more_y) = (i != x_stop, j != y_stop);
            if more_x {
                visit(x.next(i), j, crossing, crossing, ACROSS_X);
            }
            if more_y {
                visit(i, y.next(j), crossing, crossing, ACROSS_Y);
            }
            if !(more_x && more_y) {
                return;
            }
            i = x.next(i);
            j = y.next(j);
            xh = x.exit(i);
            yh = y.exit(j);
            entered = ACROSS_X | ACROSS_Y;
        }
        t = crossing;
    }
}

/// [`walk_lattice`]'s `entered`: across the line of the x axis (a column line) into the index.
const ACROSS_X: u8 = 1;
/// [`walk_lattice`]'s `entered`: across a row line.
const ACROSS_Y: u8 = 2;

/// A block waiting to be walked down: its bound, where the segment enters it, its indices.
#[derive(Clone, Copy, Default)]
struct Waiting {
    bound: f64,
    enter: f64,
    column: usize,
    row: usize,
    entered: u8,
}

/// The running state of one segment's search: the lowest cell value found, the lowest bound
/// of a block cleared, the stack of waiting blocks (each walk's after its parent's).
struct Search<'w> {
    best: f64,
    cleared: f64,
    waiting: &'w mut Vec<Waiting>,
}

thread_local! {
    /// The waiting blocks' stack, kept between segments (no allocation, no zeroing, per
    /// segment).
    static WAITING: std::cell::RefCell<Vec<Waiting>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The segment and the grid of [`HeightGrid::cell_floored`], shared by its walks.
struct CellCheck<'a> {
    x: Track,
    y: Track,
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
            x: Track::new(
                start.x,
                end.x - start.x,
                spec.origin.x,
                spec.cell_size_x,
                inv_dx,
                spec.columns,
            ),
            y: Track::new(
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

    /// The lowest altitude over the piece `[ta, tb]` of `[0, 1]`, to below rounding: the
    /// altitude is monotone in `t` on `[0, 1)`, and [`lerp`] gives the end point itself at
    /// `t = 1` (which may lie an ulp off `start + rise`).
    #[inline(always)]
    fn lowest_altitude(&self, ta: f64, tb: f64) -> f64 {
        let t = if self.rise >= 0.0 { ta } else { tb };
        let low = self.start_z + self.rise * t;
        if tb >= 1.0 { low.min(self.end_z) } else { low }
    }

    /// The exact minimum of `altitude - height` over the cells of level-1 block `(bx, by)`
    /// that the segment crosses, entering it at `enter`: the plain cell walk's values of
    /// those cells, bit for bit.
    fn block_minimum(&self, block: (usize, usize, u8), enter: f64) -> f64 {
        let mut lowest = f64::INFINITY;
        let rising = self.rise >= 0.0;
        self.block_cells(block, enter, &mut |i, j, ta, tb, _| {
            let height = self.heights[j * self.columns + i];
            // The plain walk's value of the cell: the altitude is linear in t and the height
            // constant, so the lowest is at the piece's lower end.
            let value = self.altitude(if rising { ta } else { tb }) - height;
            lowest = lowest.min(value);
        });
        lowest
    }

    /// Visits the cells of level-1 block `(bx, by)` that the segment crosses, entering it at
    /// `enter`, with the plain cell walk's pieces: `visit(column, row, t_enter, t_leave)`.
    #[inline(always)]
    fn block_cells(
        &self,
        parent: (usize, usize, u8),
        enter: f64,
        visit: &mut impl FnMut(usize, usize, f64, f64, u8),
    ) {
        children((&self.x, &self.y), parent, enter, visit);
    }

    /// The blocks of `level` along the segment (inside block `parent` of the next coarser
    /// level, entered at the given parameter, or over the whole grid), each with its bound
    /// `lowest altitude over its piece - its highest terrain` (at most the value of any cell
    /// of it the segment crosses): those at or above the floor are cleared, the others walked
    /// down, lowest bound first, until the next bound is not below the lowest value found
    /// (no cell of it or of the blocks after it can lower that value).
    fn descend(
        &self,
        pyramid: &MaxPyramid,
        floor: f64,
        search: &mut Search<'_>,
        level: usize,
        parent: Option<(usize, usize, f64, u8)>,
    ) {
        let blocks = &pyramid.levels[level - 1];
        let x = self.x.coarse(blocks.block, blocks.columns);
        let y = self.y.coarse(blocks.block, blocks.rows);
        let base = search.waiting.len();
        let mut visit = |i: usize, j: usize, ta: f64, tb: f64, entered: u8| {
            let bound = self.lowest_altitude(ta, tb) - blocks.maxima[j * blocks.columns + i];
            if bound >= floor {
                search.cleared = search.cleared.min(bound);
            } else {
                search.waiting.push(Waiting {
                    bound,
                    enter: ta,
                    column: i,
                    row: j,
                    entered,
                });
            }
        };
        match parent {
            Some((pi, pj, enter, entered)) => {
                children((&x, &y), (pi, pj, entered), enter, &mut visit);
            }
            None => whole((&x, &y), &mut visit),
        }
        let end = search.waiting.len();
        let waiting = &mut search.waiting[base..end];
        // Insertion sort by bound: a handful of blocks.
        for k in 1..waiting.len() {
            let mut m = k;
            while m > 0 && waiting[m].bound < waiting[m - 1].bound {
                waiting.swap(m, m - 1);
                m -= 1;
            }
        }
        for k in base..end {
            let block = search.waiting[k];
            if block.bound >= search.best {
                break;
            }
            self.refine(
                pyramid,
                floor,
                search,
                level,
                (block.column, block.row, block.enter, block.entered),
            );
        }
        search.waiting.truncate(base);
    }

    /// Walks block `(i, j)` of `level`, entered at `enter`, one level down.
    fn refine(
        &self,
        pyramid: &MaxPyramid,
        floor: f64,
        search: &mut Search<'_>,
        level: usize,
        (i, j, enter, entered): (usize, usize, f64, u8),
    ) {
        if level == 1 {
            search.best = search.best.min(self.block_minimum((i, j, entered), enter));
        } else {
            self.descend(
                pyramid,
                floor,
                search,
                level - 1,
                Some((i, j, enter, entered)),
            );
        }
    }
}

/// The walk over the whole lattice of `x` and `y` from the segment's start.
#[inline(always)]
fn whole((x, y): (&Track, &Track), visit: &mut impl FnMut(usize, usize, f64, f64, u8)) {
    let (x_starts, nx) = x.starts();
    let (y_starts, ny) = y.starts();
    for &i in &x_starts[..nx] {
        for &j in &y_starts[..ny] {
            walk_lattice(
                (x, y),
                (i, j),
                (x.exit_or_never(i), y.exit_or_never(j)),
                (x.far, y.far),
                0.0,
                visit,
            );
        }
    }
}

/// The walk over the indices of `x` and `y` inside index `parent` of the next coarser
/// lattice, which the segment enters at `enter`.
#[inline(always)]
fn children(
    (x, y): (&Track, &Track),
    (pi, pj, entered): (usize, usize, u8),
    enter: f64,
    visit: &mut impl FnMut(usize, usize, f64, f64, u8),
) {
    let (x_range, y_range) = (x.children(pi), y.children(pj));
    // The indices that hold the point at `enter`: on a moving axis the first one left at or
    // after it (the first of the parent's when the segment came in across that axis's line),
    // on a fixed axis the (one or two) indices of the parent holding the line.
    let starts = |track: &Track, (first, last): (usize, usize), across: bool| {
        let mut out = [(0, f64::INFINITY); 2];
        if across {
            out[0] = (first, track.exit(first));
            (out, 1)
        } else if track.d == 0.0 {
            let (indices, count) = track.starts();
            let (low, high) = (first.min(last), first.max(last));
            let mut n = 0;
            for &index in &indices[..count] {
                if (low..=high).contains(&index) {
                    out[n] = (index, f64::INFINITY);
                    n += 1;
                }
            }
            (out, n)
        } else {
            let guess = track.a + track.d * enter;
            out[0] = track.first_leaving((first, last), enter, guess);
            (out, 1)
        }
    };
    let (x_starts, nx) = starts(x, x_range, entered & ACROSS_X != 0);
    let (y_starts, ny) = starts(y, y_range, entered & ACROSS_Y != 0);
    for &(i, xh) in &x_starts[..nx] {
        for &(j, yh) in &y_starts[..ny] {
            walk_lattice(
                (x, y),
                (i, j),
                (xh, yh),
                (x_range.1, y_range.1),
                enter,
                visit,
            );
        }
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
        let check = CellCheck::new(self, start, end);
        let (x, y) = (&check.x, &check.y);
        // (a) The whole segment against the highest terrain of the at most 2 x 2 blocks of
        // the finest level that hold every cell it may touch (one cell beyond the end points'
        // cells each way covers a line touched through rounding, one more the guess).
        let lowest = check.lowest_altitude(0.0, 1.0);
        let span = |track: &Track, a: f64, b: f64| {
            // The reciprocal's guess is within one cell of the edge rule's cell.
            let last = track.cells as i64 - 1;
            let guess = |v: f64| ((v - track.origin) * track.inv_spacing) as i64;
            let (ga, gb) = (guess(a), guess(b));
            (
                (ga.min(gb) - 2).clamp(0, last) as usize,
                (ga.max(gb) + 2).clamp(0, last) as usize,
            )
        };
        let (x_low, x_high) = span(x, start.x, end.x);
        let (y_low, y_high) = span(y, start.y, end.y);
        let mut fitting = pyramid.levels.len();
        for (k, level) in pyramid.levels.iter().enumerate() {
            let b = level.block;
            let (bx0, bx1, by0, by1) = (x_low / b, x_high / b, y_low / b, y_high / b);
            if bx1 - bx0 <= 1 && by1 - by0 <= 1 {
                let m = &level.maxima;
                let c = level.columns;
                let highest = m[by0 * c + bx0]
                    .max(m[by0 * c + bx1])
                    .max(m[by1 * c + bx0])
                    .max(m[by1 * c + bx1]);
                let bound = lowest - highest;
                if bound >= floor {
                    return bound;
                }
                fitting = k + 1;
                break;
            }
        }
        // (b) Down the levels from the one below that, block by block.
        // One level below the one that failed (starting at that one, or two below, costs more
        // on the paper plan's segments).
        let top = fitting.saturating_sub(1).max(1);
        let (best, cleared) = WAITING.with_borrow_mut(|waiting| {
            waiting.clear();
            let mut search = Search {
                best: f64::INFINITY,
                cleared: f64::INFINITY,
                waiting,
            };
            check.descend(pyramid, floor, &mut search, top, None);
            (search.best, search.cleared)
        });
        // Below the floor: the exact minimum (every block left has a bound at least that
        // high). Otherwise the segment clears, and the least of what was proved is a bound
        // of its clearance at least `floor`.
        if best < floor {
            best
        } else {
            best.min(cleared)
        }
    }
}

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

    /// The cell check's pieces: every block of level 1 it crosses, walked down cell by cell.
    fn block_pieces(
        grid: &HeightGrid,
        pyramid: &MaxPyramid,
        a: &Point3<f64>,
        b: &Point3<f64>,
    ) -> Vec<(usize, usize, u64, u64)> {
        let check = CellCheck::new(grid, a, b);
        let level = &pyramid.levels[0];
        let mut blocks = Vec::new();
        let x = check.x.coarse(level.block, level.columns);
        let y = check.y.coarse(level.block, level.rows);
        whole((&x, &y), &mut |i, j, ta, _, e| blocks.push((i, j, ta, e)));
        let mut out = Vec::new();
        for (i, j, ta, e) in blocks {
            check.block_cells((i, j, e), ta, &mut |i, j, ta, tb, _| {
                out.push((i, j, bits(ta), bits(tb)));
            });
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The pieces of the walks from every level down: the whole grid at `top`, each block
    /// walked down through every level to the cells.
    fn descended_pieces(
        grid: &HeightGrid,
        pyramid: &MaxPyramid,
        a: &Point3<f64>,
        b: &Point3<f64>,
        top: usize,
    ) -> Vec<(usize, usize, u64, u64)> {
        let check = CellCheck::new(grid, a, b);
        let tracks = |level: usize| {
            let l = &pyramid.levels[level - 1];
            (
                check.x.coarse(l.block, l.columns),
                check.y.coarse(l.block, l.rows),
            )
        };
        let (x, y) = tracks(top);
        let mut blocks = Vec::new();
        whole((&x, &y), &mut |i, j, ta, _, e| blocks.push((i, j, ta, e)));
        for level in (1..top).rev() {
            let (x, y) = tracks(level);
            let mut finer = Vec::new();
            for &(i, j, ta, e) in &blocks {
                children((&x, &y), (i, j, e), ta, &mut |i, j, ta, _, e| {
                    finer.push((i, j, ta, e));
                });
            }
            blocks = finer;
        }
        let mut out = Vec::new();
        for (i, j, ta, e) in blocks {
            check.block_cells((i, j, e), ta, &mut |i, j, ta, tb, _| {
                out.push((i, j, bits(ta), bits(tb)));
            });
        }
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
            for top in 2..=pyramid.levels.len() {
                prop_assert_eq!(&descended_pieces(&grid, &pyramid, &a, &b, top), &plain, "from level {}", top);
            }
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
}
