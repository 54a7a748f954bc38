//! The maximum resampling of a DEM onto a planning grid, with the corner lattice projected by
//! blocks (issue 21, item 7).
//!
//! A planning cell holds the highest DEM cell that its footprint touches, the footprint being
//! the cell mapped by `F`: frame -> WGS84 -> the DEM's CRS. Projecting every corner of the
//! planning grid exactly costs two `proj4rs` transforms per corner (13 million corners for an
//! SRTM-1 tile), so the corners are projected by blocks of up to [`BLOCK_CELLS`] x
//! [`BLOCK_CELLS`] cells instead: the block's four corners exactly, every corner inside by
//! bilinear interpolation between them, and every footprint widened by the interpolation's
//! error bound, so that the maximum stays conservative.
//!
//! # The bound
//!
//! For one component `f` of `F` (`u` or `v`) over a block `[x0, x1] x [y0, y1]` of width `W`
//! and height `H`, the bilinear interpolant `I` of its four corners satisfies, at every point
//! of the block (not only the lattice corners),
//!
//! `|f - I| <= W^2 / 8 sup |f_xx| + H^2 / 8 sup |f_yy|`
//!
//! (`I = I_x I_y f`: `f - I_x f` is the linear interpolation error in x, at most
//! `W^2 / 8 sup |f_xx|`; `I_x (f - I_y f)` is a convex combination of linear interpolation
//! errors in y; the mixed term `xy` is reproduced exactly). The suprema are measured, not
//! assumed: `F` is projected exactly on a 5 x 5 check lattice of the block (its corners at
//! quarters of `W` and `H`), which gives ten second divided differences along x (two per row)
//! and ten along y; each is `f_xx` (or `f_yy`) at a point of the block, for a cubic `f` at the
//! middle of its three points. With `M` the largest of their magnitudes and `V` their spread
//! (largest minus smallest), `sup |f_xx| <= M + V` holds whenever `f_xx` varies linearly over
//! the block (the linear extrapolation from the check points to the block's edges adds at most
//! `V / 2`). The bound used is
//!
//! `e_f = 2 (W^2 / 8 (M_xx + V_xx) + H^2 / 8 (M_yy + V_yy)) + 1e-6 cell`
//!
//! the factor 2 covering a variation of the second derivatives that is not linear, and
//! `1e-6` of a DEM cell the rounding of the exact transforms (about 1e-14 degrees or 1e-9 m,
//! a million times less). For the supported projections (transverse Mercator, UTM, Web and
//! World Mercator, Lambert azimuthal equal-area, Lambert conformal conic, longitude/latitude)
//! the second derivatives vary over distances of the order of
//! the Earth's radius times the cosine of the latitude, so over a block of a few kilometres by
//! a relative 1e-3 or less: the factor 2 is a margin of about a thousand on what the linear
//! model leaves out. The bound is `O(h^2 / R)` in length: for 64 cells of 25 m at 36.5
//! degrees north, 1.6 km, it is about 0.04 m, a thousandth of a cell (measured on the
//! SRTM-1 tile of the report; the unit tests compare it with the largest error over every
//! lattice corner).
//!
//! A block is used only when its bound is at most [`BLOCK_TOLERANCE`] of a DEM cell on both
//! axes and every interpolated corner lies on the DEM; otherwise it is split in four, down to
//! single cells, whose corners are projected exactly and not widened: the per-cell method as
//! before. Near a pole or a projection's edge the blocks shrink; where no block can be used
//! the result is the per-cell one.
//!
//! # Why the result is conservative
//!
//! `I` restricted to one cell is bilinear, so it maps the cell into the convex hull, hence
//! the bounding box, of its four corner values; every point `p` of the cell has
//! `|F(p) - I(p)| <= e` per axis. The box of the interpolated corners widened by `e` therefore
//! holds the cell's whole footprint (curved edges included, which the per-cell method's box of
//! four exact corners does not claim), and in particular the exact corners: a cell is never
//! lower than with the per-cell method, and equal to it wherever the widened box touches the
//! same DEM cells (the usual case: `e` is far below a cell).

use nalgebra::Point2;

use crate::dem::Extent;
use crate::error::{Error, Result};
use crate::grid::HeightGrid;

/// Cells per side of the largest block whose corners are interpolated.
pub(crate) const BLOCK_CELLS: usize = 64;

/// The largest interpolation error bound of a block that is used, in DEM cells (per axis).
pub(crate) const BLOCK_TOLERANCE: f64 = 1.0 / 32.0;

/// The factor on the measured second derivatives (see the module's documentation).
const CURVATURE_MARGIN: f64 = 2.0;

/// The allowance for the rounding of the exact transforms, in DEM cells.
const ROUNDING_CELLS: f64 = 1e-6;

/// The exact images of a block's corners and the interpolation's error bound per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BlockFit {
    /// The images of `(x0, y0)`, `(x1, y0)`, `(x0, y1)`, `(x1, y1)`.
    pub(crate) corners: [Point2<f64>; 4],
    /// The bound on `|F - I|` over the block, in the DEM's units, for x and y, without the
    /// rounding allowance.
    pub(crate) bound: [f64; 2],
}

/// The fit of the block `[x0, x1] x [y0, y1]`: `project` at the 25 points of the 5 x 5 check
/// lattice, the corners kept, the bound of the module's documentation computed (without the
/// rounding allowance, which depends on the DEM's cells).
///
/// # Errors
/// The first error of `project`.
pub(crate) fn block_fit<F>(project: &mut F, x0: f64, x1: f64, y0: f64, y1: f64) -> Result<BlockFit>
where
    F: FnMut(f64, f64) -> Result<Point2<f64>>,
{
    let at = |low: f64, high: f64, k: usize| {
        if k == 4 {
            high
        } else {
            low + (high - low) * k as f64 / 4.0
        }
    };
    let xs: [f64; 5] = std::array::from_fn(|k| at(x0, x1, k));
    let ys: [f64; 5] = std::array::from_fn(|k| at(y0, y1, k));
    let mut points = [[Point2::origin(); 5]; 5];
    for (b, &y) in ys.iter().enumerate() {
        for (a, &x) in xs.iter().enumerate() {
            points[b][a] = project(x, y)?;
        }
    }
    // Twice the second divided difference of three points: f'' somewhere between them.
    let second = |t: [f64; 3], f: [f64; 3]| {
        let left = (f[1] - f[0]) / (t[1] - t[0]);
        let right = (f[2] - f[1]) / (t[2] - t[1]);
        2.0 * (right - left) / (t[2] - t[0])
    };
    let mut bound = [0.0; 2];
    for (axis, slot) in bound.iter_mut().enumerate() {
        let component = |p: Point2<f64>| if axis == 0 { p.x } else { p.y };
        let mut along_x = Curvature::default();
        let mut along_y = Curvature::default();
        // `line` indexes both a row (along x) and a column (along y) of the lattice.
        #[allow(clippy::needless_range_loop)]
        for line in 0..5 {
            for half in [0, 2] {
                let t = [xs[half], xs[half + 1], xs[half + 2]];
                let f = [0, 1, 2].map(|k| component(points[line][half + k]));
                along_x.add(second(t, f));
                let t = [ys[half], ys[half + 1], ys[half + 2]];
                let f = [0, 1, 2].map(|k| component(points[half + k][line]));
                along_y.add(second(t, f));
            }
        }
        let (width, height) = (x1 - x0, y1 - y0);
        *slot = CURVATURE_MARGIN
            * (width * width / 8.0 * along_x.sup() + height * height / 8.0 * along_y.sup());
    }
    Ok(BlockFit {
        corners: [points[0][0], points[0][4], points[4][0], points[4][4]],
        bound,
    })
}

/// The estimates of one second derivative over a block: their largest magnitude and spread.
#[derive(Debug, Clone, Copy)]
struct Curvature {
    low: f64,
    high: f64,
    largest: f64,
}

impl Default for Curvature {
    fn default() -> Self {
        Self {
            low: f64::INFINITY,
            high: f64::NEG_INFINITY,
            largest: 0.0,
        }
    }
}

impl Curvature {
    fn add(&mut self, value: f64) {
        // NaN (a degenerate transform) makes the bound NaN, and the block is split.
        if value.is_nan() {
            self.largest = f64::NAN;
        }
        self.low = self.low.min(value);
        self.high = self.high.max(value);
        self.largest = self.largest.max(value.abs());
    }

    /// `M + V`: the supremum of the second derivative over the block under the linear model.
    fn sup(&self) -> f64 {
        self.largest + (self.high - self.low)
    }
}

/// The resampling of one DEM onto one planning grid by [`Resampler::maximum_heights`].
pub(crate) struct Resampler<'a, F> {
    /// The DEM (x and y in its CRS).
    pub(crate) source: &'a HeightGrid,
    /// The planning grid's corner abscissas, `columns + 1`.
    pub(crate) xs: &'a [f64],
    /// The planning grid's corner ordinates, `rows + 1`.
    pub(crate) ys: &'a [f64],
    /// Frame -> the DEM's CRS, exactly.
    pub(crate) project: F,
    /// The factor from the DEM's height unit to the planning grid's.
    pub(crate) factor: f64,
    /// The largest block side, in cells (1: the per-cell method).
    pub(crate) block_cells: usize,
}

/// A block's cell range and the working state of [`Resampler::maximum_heights`].
struct Work {
    heights: Vec<f64>,
    /// The DEM cell ranges the current block's interpolated corners reach once widened by
    /// the bound (`[column of x - e, column of x + e, row of y - e, row of y + e]`), merged
    /// for each two neighbouring corners of a row, row by row.
    spans: Vec<[usize; 4]>,
    /// The current block's column fractions `(x - x0) / W`, `c0..=c1`.
    fractions: Vec<f64>,
    /// Blocks interpolated and cells projected exactly, for the tests.
    blocks: usize,
    exact_cells: usize,
}

impl<F> Resampler<'_, F>
where
    F: FnMut(f64, f64) -> Result<Point2<f64>>,
{
    /// Every planning cell's height: the highest DEM cell its footprint touches, times
    /// `factor`, row-major from the south.
    ///
    /// # Errors
    /// [`Error::OutsideExtent`] (in the DEM's coordinates) for a cell whose exactly projected
    /// corners reach outside the DEM; the transform's errors.
    pub(crate) fn maximum_heights(mut self) -> Result<Vec<f64>> {
        Ok(self.run()?.heights)
    }

    fn run(&mut self) -> Result<Work> {
        let (columns, rows) = (self.xs.len() - 1, self.ys.len() - 1);
        let side = self.block_cells.max(1);
        let mut work = Work {
            heights: vec![0.0; columns * rows],
            spans: Vec::with_capacity(side * (side + 1)),
            fractions: Vec::with_capacity(side + 1),
            blocks: 0,
            exact_cells: 0,
        };
        for r0 in (0..rows).step_by(side) {
            for c0 in (0..columns).step_by(side) {
                let (c1, r1) = ((c0 + side).min(columns), (r0 + side).min(rows));
                self.block(&mut work, c0, c1, r0, r1)?;
            }
        }
        Ok(work)
    }

    /// Cells `c0..c1` x `r0..r1`: interpolated if the bound allows, else split in four.
    fn block(&mut self, work: &mut Work, c0: usize, c1: usize, r0: usize, r1: usize) -> Result<()> {
        if c1 - c0 == 1 && r1 - r0 == 1 {
            return self.exact_cell(work, c0, r0);
        }
        if self.interpolate(work, c0, c1, r0, r1) {
            return Ok(());
        }
        let cm = if c1 - c0 > 1 { c0 + (c1 - c0) / 2 } else { c1 };
        let rm = if r1 - r0 > 1 { r0 + (r1 - r0) / 2 } else { r1 };
        for (ra, rb) in [(r0, rm), (rm, r1)] {
            for (ca, cb) in [(c0, cm), (cm, c1)] {
                if ca < cb && ra < rb {
                    self.block(work, ca, cb, ra, rb)?;
                }
            }
        }
        Ok(())
    }

    /// The source's extent, and the slack a corner on its edge may round outside it by.
    fn extent(&self) -> (Extent, [f64; 2]) {
        let spec = self.source.spec();
        (
            Extent::of_grid(self.source),
            [1e-9 * spec.cell_size_x, 1e-9 * spec.cell_size_y],
        )
    }

    /// Fills the block's cells from interpolated corners, widened by the bound; `false` (and
    /// nothing written) when the block cannot be used: a check point the transform refuses,
    /// a bound above the tolerance, or a corner off the DEM.
    fn interpolate(&mut self, work: &mut Work, c0: usize, c1: usize, r0: usize, r1: usize) -> bool {
        let (x0, x1, y0, y1) = (self.xs[c0], self.xs[c1], self.ys[r0], self.ys[r1]);
        let Ok(fit) = block_fit(&mut self.project, x0, x1, y0, y1) else {
            return false;
        };
        let spec = self.source.spec();
        let cell = [spec.cell_size_x, spec.cell_size_y];
        let bound = [0, 1].map(|k| fit.bound[k] + ROUNDING_CELLS * cell[k]);
        // `!(a <= b)` refuses a NaN bound too.
        if !(bound[0] <= BLOCK_TOLERANCE * cell[0] && bound[1] <= BLOCK_TOLERANCE * cell[1]) {
            return false;
        }
        let (extent, slack) = self.extent();
        let [p00, p10, p01, p11] = fit.corners;
        let (width, height) = (x1 - x0, y1 - y0);
        // A cell's widened box is `[min x - e, max x + e] x [min y - e, max y + e]` over its
        // four corners, and its DEM cell range is the index of each end. Subtracting `e`,
        // dividing and the index are monotone, so the index of the minimum is the minimum of
        // the corners' indices: each corner's four indices are computed once (not once per
        // cell that shares it), and the cells' ranges, hence their heights, are bit for bit
        // those of the box.
        let source = self.source.spec();
        let along_x = AxisIndex::new(source.origin.x, source.cell_size_x, source.columns);
        let along_y = AxisIndex::new(source.origin.y, source.cell_size_y, source.rows);
        let spread = [along_x.spread(bound[0]), along_y.spread(bound[1])];
        // A column's fraction `s` is the same in every row of the block: one division per
        // column, not per corner (the same quotient, so the same corners bit for bit).
        work.fractions.clear();
        work.fractions
            .extend(self.xs[c0..=c1].iter().map(|&x| (x - x0) / width));
        // Every interpolated corner is on the DEM when the four exact ones are, by more than
        // the interpolation's rounding: then the per-corner test is skipped (it would pass).
        let check_each = !fit.corners.iter().all(|&p| well_inside(&extent, p));
        // The ranges of neighbouring corners of a row merged (the minimum of the low ends,
        // the maximum of the high ones): `spans[j * (stride - 1) + i]` for corners `i` and
        // `i + 1` of row `j`, shared by the cells below and above them. Merging is
        // associative, so a cell's range (its span of the row below merged with that of the
        // row above) is the merge of its four corners, bit for bit.
        work.spans.clear();
        for &y in &self.ys[r0..=r1] {
            let t = (y - y0) / height;
            let left = p00 + (p01 - p00) * t;
            let right = p10 + (p11 - p10) * t;
            let mut previous = None;
            for &s in &work.fractions {
                let p = left + (right - left) * s;
                if check_each && !inside(&extent, slack, p) {
                    return false;
                }
                let (x_low, x_high) = along_x.pair(p.x, bound[0], spread[0]);
                let (y_low, y_high) = along_y.pair(p.y, bound[1], spread[1]);
                let corner = [x_low, x_high, y_low, y_high];
                if let Some(before) = previous {
                    work.spans.push(merge(before, corner));
                }
                previous = Some(corner);
            }
        }
        let stride = c1 - c0;
        let columns = self.xs.len() - 1;
        for row in r0..r1 {
            let first = (row - r0) * stride;
            let below = &work.spans[first..first + stride];
            let above = &work.spans[first + stride..first + 2 * stride];
            let out = &mut work.heights[row * columns + c0..row * columns + c1];
            for ((slot, &low), &high) in out.iter_mut().zip(below).zip(above) {
                *slot = self.highest_in(merge(low, high)) * self.factor;
            }
        }
        work.blocks += 1;
        true
    }

    /// One cell from its four corners projected exactly, not widened (the per-cell method).
    fn exact_cell(&mut self, work: &mut Work, column: usize, row: usize) -> Result<()> {
        let mut quad = [Point2::origin(); 4];
        for (k, (i, j)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
            quad[k] = (self.project)(self.xs[column + i], self.ys[row + j])?;
        }
        let (low, high) = bounding_box(&quad);
        let (extent, slack) = self.extent();
        for p in [low, high] {
            if !inside(&extent, slack, p) {
                return Err(Error::OutsideExtent {
                    x: p.x,
                    y: p.y,
                    x_min: extent.x_min,
                    x_max: extent.x_max,
                    y_min: extent.y_min,
                    y_max: extent.y_max,
                });
            }
        }
        let columns = self.xs.len() - 1;
        work.heights[row * columns + column] = self.highest(low, high) * self.factor;
        work.exact_cells += 1;
        Ok(())
    }

    /// The highest DEM cell the box `[low, high]` touches (clamped to the DEM).
    fn highest(&self, low: Point2<f64>, high: Point2<f64>) -> f64 {
        let source = self.source.spec();
        let (sx0, sy0) = (source.origin.x, source.origin.y);
        self.highest_in([
            cell_index(low.x, sx0, source.cell_size_x, source.columns),
            cell_index(high.x, sx0, source.cell_size_x, source.columns),
            cell_index(low.y, sy0, source.cell_size_y, source.rows),
            cell_index(high.y, sy0, source.cell_size_y, source.rows),
        ])
    }

    /// The highest DEM cell of columns `c0..=c1` and rows `r0..=r1`.
    #[inline(always)]
    fn highest_in(&self, [c0, c1, r0, r1]: [usize; 4]) -> f64 {
        let columns = self.source.spec().columns;
        let heights = self.source.heights();
        if c1 - c0 < WINDOW && r1 - r0 < WINDOW {
            // The usual footprint (a planning cell is about a DEM cell: 1 to 3 cells a side),
            // read as a fixed 3 x 3 window: no loop whose length changes from cell to cell (a
            // mispredicted branch each time). A range narrower than 3 repeats its last column
            // or row, which the maximum ignores. The heights are finite (a grid holds no NaN),
            // so `higher` is the maximum; of +0 and -0 it may keep either, the same height.
            let middle = |low: usize, high: usize| (low + 1).min(high);
            let starts = [r0, middle(r0, r1), r1].map(|r| r * columns);
            let offsets = [c0, middle(c0, c1), c1];
            let mut highest = f64::NEG_INFINITY;
            for start in starts {
                let row = &heights[start..start + columns];
                for offset in offsets {
                    highest = higher(highest, row[offset]);
                }
            }
            return highest;
        }
        let mut highest = f64::NEG_INFINITY;
        for r in r0..=r1 {
            let start = r * columns;
            for &h in &heights[start + c0..=start + c1] {
                highest = highest.max(h);
            }
        }
        highest
    }
}

/// The larger of two finite heights, as one comparison (`f64::max` also handles NaN).
#[inline]
fn higher(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// The side of the fixed window of [`Resampler::highest_in`], in DEM cells.
const WINDOW: usize = 3;

/// [`cell_index`] along one axis of the DEM, by a multiplication with the inverse cell size
/// instead of a division (a division per corner and side was a tenth of the resampling's
/// time), with the same result: the product is within `3.4e-16 q` of the quotient `q` the
/// division rounds to (two roundings of at most 2^-53 each, the inverse's and the
/// product's), below `1e-9` for `q < 1e6`, so their floors differ only when the product lies
/// within `1e-9` of an integer; there, and outside `[0, 1e6)`, the division decides.
#[derive(Debug, Clone, Copy)]
struct AxisIndex {
    origin: f64,
    size: f64,
    inverse: f64,
    count: usize,
    /// Whether `|v| / size` stays below [`AxisIndex::PAIR_LIMIT`] wherever
    /// [`AxisIndex::pair`] takes its shortcut.
    paired: bool,
}

impl AxisIndex {
    /// The largest quotient taken by the product.
    const FAST_LIMIT: f64 = 1e6;
    /// The distance from an integer within which the division decides.
    const NEAR_INTEGER: f64 = 1e-9;

    fn new(origin: f64, size: f64, count: usize) -> Self {
        let inverse = 1.0 / size;
        Self {
            origin,
            size,
            inverse,
            count,
            // `|v| / size <= |origin| / size + q`, and the shortcut takes `q < FAST_LIMIT` only.
            paired: (origin * inverse).abs() < Self::PAIR_LIMIT - Self::FAST_LIMIT,
        }
    }

    /// The largest `|v| / size` for which [`AxisIndex::pair`] takes its shortcut.
    const PAIR_LIMIT: f64 = 1e8;
    /// The distance from a cell edge, in cells, beyond which [`AxisIndex::pair`] takes its
    /// shortcut: far above its rounding (below `1.2e-8` cells, see there) plus the
    /// [`AxisIndex::NEAR_INTEGER`] of [`AxisIndex::of`].
    const PAIR_MARGIN: f64 = 1e-7;

    /// The width `e / size` of [`AxisIndex::pair`]'s interval `v +- e`, in cells, for a
    /// non-negative finite `e` (a NaN or infinite `e` gives a spread that never takes the
    /// shortcut, and so does an axis whose coordinates are too large for it).
    fn spread(&self, e: f64) -> f64 {
        if self.paired {
            e * self.inverse
        } else {
            f64::INFINITY
        }
    }

    /// `(self.of(v - e), self.of(v + e))`, bit for bit, for `e >= 0` and `spread =
    /// self.spread(e)`, with one quotient instead of two where both ends lie in the cell of
    /// `v`. The quotient `q = (v - origin) / size` as [`AxisIndex::of`] forms it has the
    /// fraction `f`; the quotients `of` forms for `v - e` and `v + e` differ from `q - spread`
    /// and `q + spread` by at most `2^-53 (|v| / size + spread + 4 q + 2)` (the roundings of
    /// `v -+ e`, of the subtraction of the origin, of the product, of `q` and of `spread`;
    /// the inverse's rounding is common to all three), under `1.2e-8` cells for `q < 1e6`
    /// and `|v| / size < 1e8`. So where `f - spread` and `f + spread` lie more than
    /// [`AxisIndex::PAIR_MARGIN`] inside `(0, 1)`, both of `of`'s quotients lie more than
    /// its `NEAR_INTEGER` inside the cell `floor(q)`, and `of` returns that cell for both.
    /// Anywhere else (near an edge, far out, NaN) the two `of` calls decide.
    #[inline]
    fn pair(&self, v: f64, e: f64, spread: f64) -> (usize, usize) {
        let q = (v - self.origin) * self.inverse;
        if (0.0..Self::FAST_LIMIT).contains(&q) {
            let k = q as u32;
            let fraction = q - f64::from(k);
            if fraction - spread > Self::PAIR_MARGIN && fraction + spread < 1.0 - Self::PAIR_MARGIN
            {
                let cell = (k as usize).min(self.count - 1);
                return (cell, cell);
            }
        }
        (self.of(v - e), self.of(v + e))
    }

    /// `cell_index(v, origin, size, count)`.
    fn of(&self, v: f64) -> usize {
        let q = (v - self.origin) * self.inverse;
        if (0.0..Self::FAST_LIMIT).contains(&q) {
            let k = q as u32;
            let fraction = q - f64::from(k);
            if fraction > Self::NEAR_INTEGER && fraction < 1.0 - Self::NEAR_INTEGER {
                return (k as usize).min(self.count - 1);
            }
        }
        cell_index(v, self.origin, self.size, self.count)
    }
}

/// The DEM cell (column or row) of the coordinate `v`, clamped to `0..n`: the floor of
/// `(v - origin) / size`. The float-to-integer cast truncates, which is the floor for the
/// non-negative quotients, and saturates the negative ones (and NaN) to 0, which the clamp
/// to the grid gives with the floor too; so no `floor` call (a libm call on the baseline
/// x86-64 target, a sixth of the resampling's time).
fn cell_index(v: f64, origin: f64, size: f64, n: usize) -> usize {
    (((v - origin) / size).max(0.0) as usize).min(n - 1)
}

/// The bounding box of four points.
fn bounding_box(quad: &[Point2<f64>; 4]) -> (Point2<f64>, Point2<f64>) {
    let mut low = quad[0];
    let mut high = quad[0];
    for p in &quad[1..] {
        low = Point2::new(low.x.min(p.x), low.y.min(p.y));
        high = Point2::new(high.x.max(p.x), high.y.max(p.y));
    }
    (low, high)
}

/// The DEM cell range of two ranges: the lower of the low ends, the higher of the high ones.
#[inline(always)]
fn merge(a: [usize; 4], b: [usize; 4]) -> [usize; 4] {
    [
        a[0].min(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].max(b[3]),
    ]
}

/// Whether `p` lies in the extent by more than `64 M` ulps of one (`M` the largest magnitude of
/// the extent's bounds on each axis): then so does, within the extent itself, every bilinear
/// interpolation of four such points at fractions in `[0, 1]`, as [`Resampler::interpolate`]
/// forms them (`left + (right - left) s` of two such sums along y): each of the three sums
/// rounds to within `5 M 2^-53` of the exact convex combination, under `8 M` ulps in all.
fn well_inside(extent: &Extent, p: Point2<f64>) -> bool {
    let margin = |low: f64, high: f64| 64.0 * low.abs().max(high.abs()) * f64::EPSILON;
    let (mx, my) = (
        margin(extent.x_min, extent.x_max),
        margin(extent.y_min, extent.y_max),
    );
    p.x >= extent.x_min + mx
        && p.x <= extent.x_max - mx
        && p.y >= extent.y_min + my
        && p.y <= extent.y_max - my
}

/// Whether a finite point lies in the extent widened by `slack`.
fn inside(extent: &Extent, slack: [f64; 2], p: Point2<f64>) -> bool {
    p.x >= extent.x_min - slack[0]
        && p.x <= extent.x_max + slack[0]
        && p.y >= extent.y_min - slack[1]
        && p.y <= extent.y_max + slack[1]
        && p.x.is_finite()
        && p.y.is_finite()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::crs::{Crs, CrsTransform};
    use crate::frame::LocalFrame;
    use crate::grid::{GridSpec, LengthUnit};

    /// The bound by hand, on the block `[1, 3] x [-1, 2]` (`W = 2`, `H = 3`): `u = x^2` has
    /// `f_xx = 2` everywhere (`M = 2`, `V = 0`), so `e_u = 2 W^2 / 8 * 2 = 2`; `v = y^3` has
    /// `f_yy = 6 y`, estimated (a cubic: exactly) at `y = -0.25` and `y = 1.25`, i.e. `-1.5`
    /// and `7.5` (`M = 7.5`, `V = 9`, `M + V = 16.5 >= sup |f_yy| = 12`), so `e_v = 2 * 9 / 8
    /// * 16.5 = 37.125`. The true largest errors lie below: `W^2 / 4 = 1` for `u`, and
    /// `max |y^3 - (3 y + 2)| = 4` (at `y = 1`) for `v`.
    #[test]
    fn the_bound_of_a_hand_computed_case() {
        let mut project = |x: f64, y: f64| Ok(Point2::new(x * x, y * y * y));
        let fit = block_fit(&mut project, 1.0, 3.0, -1.0, 2.0).unwrap();
        approx::assert_relative_eq!(fit.bound[0], 2.0, max_relative = 1e-12);
        approx::assert_relative_eq!(fit.bound[1], 37.125, max_relative = 1e-12);
        assert_eq!(fit.corners[0], Point2::new(1.0, -1.0));
        assert_eq!(fit.corners[3], Point2::new(9.0, 8.0));
        // A bilinear map is interpolated exactly: its bound is rounding only.
        let mut bilinear = |x: f64, y: f64| Ok(Point2::new(3.0 * x * y - x, 2.0 + y + x * y));
        let fit = block_fit(&mut bilinear, 0.0, 4.0, 0.0, 4.0).unwrap();
        assert!(
            fit.bound[0] < 1e-12 && fit.bound[1] < 1e-12,
            "{:?}",
            fit.bound
        );
    }

    /// A seeded xorshift stream of uniform draws in [0, 1) for the index tests.
    fn uniform_draws(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The product with the inverse gives the division's index everywhere: on and beside
    /// every cell edge (where the two can round to different sides), at random points, below,
    /// beyond and outside the fast range, NaN and the infinities, for cell sizes that are
    /// and are not powers of two.
    #[test]
    fn the_axis_index_is_the_division_s() {
        let mut random = uniform_draws(0x9e37_79b9_7f4a_7c15_u64);
        for (origin, size, count) in [
            (-84.5, 1.0 / 3600.0, 3601),
            (480_000.0, 30.0, 4000),
            (0.0, 0.1, 10),
            (-12.25, 0.7, 2_000_000),
        ] {
            let axis = AxisIndex::new(origin, size, count);
            let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, origin - 1.0];
            for k in (0..count.min(5000)).chain([count - 1, count, count + 1, 1_500_000]) {
                let edge = origin + k as f64 * size;
                let mut v = edge;
                values.push(edge);
                for _ in 0..3 {
                    v = v.next_up();
                    values.push(v);
                }
                let mut v = edge;
                for _ in 0..3 {
                    v = v.next_down();
                    values.push(v);
                }
                values.push(origin + (k as f64 + random()) * size);
            }
            for v in values {
                assert_eq!(axis.of(v), cell_index(v, origin, size, count), "{v} {size}");
            }
        }
    }

    /// The pair of indices is the two indices of the ends, `v - e` and `v + e`, for every
    /// spread a block may use and beyond: on, beside and a spread away from every cell edge
    /// (where the shortcut must give way), at random points, outside the grid and the fast
    /// range, for zero, tiny, large, NaN and infinite `e`, at the magnitudes of SRTM-1
    /// degrees and UTM metres.
    #[test]
    fn the_index_pair_is_the_two_indices_of_the_ends() {
        let mut random = uniform_draws(0x2545_f491_4f6c_dd1d_u64);
        let mut shortcuts = 0;
        for (origin, size, count) in [
            (-85.000_138_888_889, 1.0 / 3600.0, 3601),
            (480_000.0, 30.0, 4000),
            (3_950_000.0, 30.0, 4500),
            (0.0, 0.1, 10),
            (-12.25, 0.7, 2_000_000),
            // Coordinates too large for the shortcut: the two indices always.
            (5e9, 1.0, 1000),
        ] {
            let axis = AxisIndex::new(origin, size, count);
            assert_eq!(axis.paired, origin.abs() < 1e8, "{origin}");
            let mut es = vec![
                0.0,
                1e-9 * size,
                1e-3 * size,
                BLOCK_TOLERANCE * size,
                0.7 * size,
            ];
            es.extend([3.0 * size, f64::NAN, f64::INFINITY]);
            for e in es {
                let spread = axis.spread(e);
                let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, origin - 1.0];
                for k in (0..count.min(3000)).chain([count - 1, count, count + 1, 1_500_000]) {
                    let edge = origin + k as f64 * size;
                    for at in [edge, edge - e, edge + e] {
                        let (mut up, mut down) = (at, at);
                        values.push(at);
                        for _ in 0..3 {
                            up = up.next_up();
                            down = down.next_down();
                            values.extend([up, down]);
                        }
                        for offset in [1e-7, 2e-7, 1e-6] {
                            values.extend([at + offset * size, at - offset * size]);
                        }
                    }
                    values.push(origin + (k as f64 + random()) * size);
                }
                for v in values {
                    let pair = axis.pair(v, e, spread);
                    assert_eq!(pair, (axis.of(v - e), axis.of(v + e)), "{v} {e} {size}");
                    if pair.0 == pair.1 {
                        shortcuts += 1;
                    }
                }
            }
        }
        // (Not a test of the shortcut's use, which the results cannot show, but of cases
        // where both ends share a cell: most of them.)
        assert!(shortcuts > 100_000, "{shortcuts}");
    }

    /// Bilinear interpolations of four points that are [`well_inside`] an extent stay inside
    /// it, for extents of degrees and of UTM metres and corners placed on the margin itself;
    /// a point on the extent's edge is not well inside.
    #[test]
    fn interpolations_of_corners_well_inside_stay_inside() {
        let mut state = 0x853c_49e6_748f_ea9b_u64;
        let mut random = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for extent in [
            Extent {
                x_min: -180.0,
                x_max: -179.0,
                y_min: 89.0,
                y_max: 90.0,
            },
            Extent {
                x_min: 166_021.443_1,
                x_max: 833_978.556_9,
                y_min: 9_000_000.0,
                y_max: 9_999_999.9,
            },
            Extent {
                x_min: -1e-3,
                x_max: 1e-3,
                y_min: 0.0,
                y_max: 1.0,
            },
        ] {
            assert!(!well_inside(
                &extent,
                Point2::new(extent.x_min, extent.y_min)
            ));
            // The smallest coordinates well inside, and random ones.
            let lowest = |low: f64, high: f64, up: bool| {
                let margin = 64.0 * low.abs().max(high.abs()) * f64::EPSILON;
                let mut v = if up { low + margin } else { high - margin };
                while !(v >= low + margin && v <= high - margin) {
                    v = if up { v.next_up() } else { v.next_down() };
                }
                v
            };
            let xs = [
                lowest(extent.x_min, extent.x_max, true),
                lowest(extent.x_min, extent.x_max, false),
            ];
            let ys = [
                lowest(extent.y_min, extent.y_max, true),
                lowest(extent.y_min, extent.y_max, false),
            ];
            for _ in 0..20_000 {
                let pick = |edge: [f64; 2], r: f64, low: f64, high: f64| {
                    if r < 0.4 {
                        edge[0]
                    } else if r < 0.8 {
                        edge[1]
                    } else {
                        low + (high - low) * (r - 0.8) * 5.0
                    }
                };
                let corners: [Point2<f64>; 4] = std::array::from_fn(|_| {
                    let (a, b) = (random(), random());
                    Point2::new(
                        pick(xs, a, extent.x_min, extent.x_max),
                        pick(ys, b, extent.y_min, extent.y_max),
                    )
                });
                if !corners.iter().all(|&p| well_inside(&extent, p)) {
                    continue;
                }
                let [p00, p10, p01, p11] = corners;
                for (s, t) in [(0.0, 0.0), (1.0, 1.0), (random(), random()), (0.5, 1.0)] {
                    let left = p00 + (p01 - p00) * t;
                    let right = p10 + (p11 - p10) * t;
                    let p = left + (right - left) * s;
                    assert!(inside(&extent, [0.0, 0.0], p), "{p} {extent:?}");
                }
            }
        }
    }

    /// The footprint maximum is the first highest cell in row-major order, bit for bit (the
    /// sign of a zero included) for footprints of up to 3 x 3 cells, and the highest height
    /// for larger ones: every range of up to 5 x 5 cells of a grid of small integers, many
    /// equal, with zeros of both signs.
    #[test]
    fn the_footprint_maximum_is_the_first_highest_cell() {
        let (columns, rows) = (9, 7);
        let heights: Vec<f64> = (0..columns * rows)
            .map(|k| match (k * 7) % 5 {
                0 => 0.0,
                1 => -0.0,
                2 => -1.0,
                _ => ((k * 13) % 4) as f64 - 2.0,
            })
            .collect();
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::origin(),
            cell_size_x: 1.0,
            cell_size_y: 1.0,
            unit: LengthUnit::Metre,
        };
        let source = HeightGrid::new(spec, heights.clone()).unwrap();
        let (xs, ys) = ([0.0, 1.0], [0.0, 1.0]);
        let resampler = Resampler {
            source: &source,
            xs: &xs,
            ys: &ys,
            project: |x: f64, y: f64| Ok(Point2::new(x, y)),
            factor: 1.0,
            block_cells: 1,
        };
        let mut small = 0;
        for (c0, r0) in (0..columns).flat_map(|c| (0..rows).map(move |r| (c, r))) {
            for (c1, r1) in
                (c0..columns.min(c0 + 5)).flat_map(|c| (r0..rows.min(r0 + 5)).map(move |r| (c, r)))
            {
                let mut first = f64::NEG_INFINITY;
                for r in r0..=r1 {
                    for c in c0..=c1 {
                        if heights[r * columns + c] > first {
                            first = heights[r * columns + c];
                        }
                    }
                }
                let found = resampler.highest_in([c0, c1, r0, r1]);
                if c1 - c0 < WINDOW && r1 - r0 < WINDOW {
                    assert_eq!(found.to_bits(), first.to_bits(), "{c0}..{c1} x {r0}..{r1}");
                    small += 1;
                } else {
                    assert_eq!(found, first, "{c0}..{c1} x {r0}..{r1}");
                }
            }
        }
        assert!(small > 300, "{small}");
    }

    /// Frame -> WGS84 -> `crs`, as `Dem::resample` does.
    fn projection(
        frame: &LocalFrame,
        crs: Crs,
    ) -> impl FnMut(f64, f64) -> Result<Point2<f64>> + '_ {
        let transform = CrsTransform::new(crs).unwrap();
        move |x, y| {
            let g = frame.to_wgs84(x, y)?;
            transform.from_wgs84(g.x, g.y)
        }
    }

    /// The largest `|F - I|` per axis over a block's lattice corners and cell centres.
    fn largest_error(
        project: &mut impl FnMut(f64, f64) -> Result<Point2<f64>>,
        fit: &BlockFit,
        [x0, x1, y0, y1]: [f64; 4],
        cells: usize,
    ) -> [f64; 2] {
        let [p00, p10, p01, p11] = fit.corners;
        let mut largest = [0.0_f64; 2];
        for j in 0..=2 * cells {
            for i in 0..=2 * cells {
                let (s, t) = (i as f64 / (2 * cells) as f64, j as f64 / (2 * cells) as f64);
                let exact = project(x0 + s * (x1 - x0), y0 + t * (y1 - y0)).unwrap();
                let left = p00 + (p01 - p00) * t;
                let right = p10 + (p11 - p10) * t;
                let i = left + (right - left) * s;
                largest[0] = largest[0].max((i.x - exact.x).abs());
                largest[1] = largest[1].max((i.y - exact.y).abs());
            }
        }
        largest
    }

    /// The bounds, in source cells per axis, of 64-cell blocks of 25 m at the centre of a
    /// frame at (`longitude`, `latitude`) and 40 km east and north of it, each checked to be
    /// above the largest error over every lattice corner and cell centre of its block.
    fn checked_block_bounds(
        crs: Crs,
        longitude: f64,
        latitude: f64,
        source_cell: f64,
    ) -> Vec<[f64; 2]> {
        let frame = LocalFrame::new(longitude, latitude, LengthUnit::Metre).unwrap();
        let mut project = projection(&frame, crs);
        [(0.0, 0.0), (40e3, 0.0), (-40e3, 40e3)]
            .into_iter()
            .map(|(x0, y0)| {
                let block = [x0, x0 + 1600.0, y0, y0 + 1600.0];
                let fit = block_fit(&mut project, block[0], block[1], block[2], block[3]).unwrap();
                let error = largest_error(&mut project, &fit, block, 64);
                for axis in 0..2 {
                    assert!(
                        error[axis] <= fit.bound[axis] + 1e-6 * source_cell,
                        "{crs} at ({longitude}, {latitude}): {error:?} above {:?}",
                        fit.bound
                    );
                }
                [0, 1].map(|k| fit.bound[k] / source_cell)
            })
            .collect()
    }

    /// The bound against the real transforms: above the largest error over every lattice
    /// corner and cell centre of a 64-cell block, for each kind of CRS, from the equator to
    /// 80 degrees, and far below a DEM cell.
    #[test]
    fn the_bound_holds_for_the_real_transforms() {
        let cases = [
            (Crs::WGS84, 1.0 / 3600.0),
            (Crs::from_epsg(32632).unwrap(), 30.0),
            (Crs::WebMercator, 30.0),
        ];
        for latitude in [-80.0_f64, -45.0, 0.0, 36.5, 60.0, 80.0] {
            let longitude = if latitude == 0.0 { 7.5 } else { 9.0 };
            for (crs, source_cell) in cases {
                // Well under a cell at 1" or 30 m: the block is used.
                // (Web Mercator's y scale grows as 1 / cos: 0.023 cells at 60 degrees.)
                let limit = match latitude.abs() {
                    l if l >= 80.0 => 0.5,
                    l if l >= 60.0 => BLOCK_TOLERANCE,
                    _ => 0.01,
                };
                for cells in checked_block_bounds(crs, longitude, latitude, source_cell) {
                    assert!(
                        cells[0] < limit && cells[1] < limit,
                        "{crs} at {latitude}: {cells:?} cells"
                    );
                }
            }
        }
        // The European and French grids where their DEMs lie (25 m cells).
        for code in [3035, 3034, 2154] {
            let crs = Crs::from_epsg(code).unwrap();
            for (longitude, latitude) in [(-5.0, 36.5), (2.35, 48.85), (9.0, 45.0), (25.0, 60.0)] {
                for cells in checked_block_bounds(crs, longitude, latitude, 25.0) {
                    assert!(
                        cells[0] < 0.01 && cells[1] < 0.01,
                        "{crs} at ({longitude}, {latitude}): {cells:?} cells"
                    );
                }
            }
        }
    }

    /// A DEM in `crs` around the frame's centre, with pseudo-random heights, covering
    /// `reach` metres around it.
    fn dem_around(frame: &LocalFrame, crs: Crs, cell: f64, reach: f64, seed: u64) -> HeightGrid {
        let transform = CrsTransform::new(crs).unwrap();
        let mut low = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut high = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (x, y) in [
            (-1.0, -1.0),
            (1.0, -1.0),
            (-1.0, 1.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.0, -1.0),
        ] {
            let g = frame.to_wgs84(x * reach, y * reach).unwrap();
            let p = transform.from_wgs84(g.x, g.y).unwrap();
            low = Point2::new(low.x.min(p.x), low.y.min(p.y));
            high = Point2::new(high.x.max(p.x), high.y.max(p.y));
        }
        let columns = ((high.x - low.x) / cell).ceil() as usize + 4;
        let rows = ((high.y - low.y) / cell).ceil() as usize + 4;
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(low.x - 2.0 * cell, low.y - 2.0 * cell),
            cell_size_x: cell,
            cell_size_y: cell,
            unit: LengthUnit::Metre,
        };
        let mut state = seed | 1;
        let heights = (0..columns * rows)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state % 1000) as f64
            })
            .collect();
        HeightGrid::new(spec, heights).unwrap()
    }

    /// The block resampling of `columns x rows` cells of `size` metres from the frame's
    /// origin, and the per-cell one, with the work counts of the first.
    fn both(
        frame: &LocalFrame,
        crs: Crs,
        source: &HeightGrid,
        (columns, rows, size): (usize, usize, f64),
        block_cells: usize,
    ) -> (Work, Vec<f64>) {
        let xs: Vec<f64> = (0..=columns).map(|i| i as f64 * size).collect();
        let ys: Vec<f64> = (0..=rows).map(|j| j as f64 * size).collect();
        let run = |block_cells| {
            Resampler {
                source,
                xs: &xs,
                ys: &ys,
                project: projection(frame, crs),
                factor: 1.0,
                block_cells,
            }
            .run()
            .unwrap()
        };
        (run(block_cells), run(1).heights)
    }

    /// Whether the exact corners' box of cell `(column, row)`, widened by `margin` DEM cells,
    /// touches the same DEM cells as the box itself.
    fn box_is_clear(
        project: &mut impl FnMut(f64, f64) -> Result<Point2<f64>>,
        source: &HeightGrid,
        corners: [[f64; 2]; 2],
        margin: f64,
    ) -> bool {
        let quad = [(0, 0), (1, 0), (0, 1), (1, 1)]
            .map(|(i, j)| project(corners[0][i], corners[1][j]).unwrap());
        let (low, high) = bounding_box(&quad);
        let spec = source.spec();
        let same = |v: f64, origin: f64, size: f64| {
            let at = |w: f64| ((w - origin) / size).floor();
            at(v - margin * size) == at(v) && at(v + margin * size) == at(v)
        };
        same(low.x, spec.origin.x, spec.cell_size_x)
            && same(high.x, spec.origin.x, spec.cell_size_x)
            && same(low.y, spec.origin.y, spec.cell_size_y)
            && same(high.y, spec.origin.y, spec.cell_size_y)
    }

    /// The SRTM-1 case in small: a 1" DEM in longitude/latitude and a 30 m UTM one, 90 x 70
    /// cells of 25 m. Blocks are used (few cells projected exactly), every cell is at least
    /// the per-cell value, and equal to it wherever the bound cannot reach another DEM cell.
    #[test]
    fn blocks_equal_the_per_cell_method_where_the_bound_is_clear() {
        let frame = LocalFrame::new(-84.5, 36.5, LengthUnit::Metre).unwrap();
        for (crs, cell) in [
            (Crs::WGS84, 1.0 / 3600.0),
            (Crs::from_epsg(32616).unwrap(), 30.0),
        ] {
            let source = dem_around(&frame, crs, cell, 3000.0, 7);
            let (work, exact) = both(&frame, crs, &source, (90, 70, 25.0), 64);
            assert_eq!(work.blocks, 4, "{crs}");
            assert_eq!(work.exact_cells, 0, "{crs}");
            let mut project = projection(&frame, crs);
            let mut changed = 0;
            for row in 0..70 {
                for column in 0..90 {
                    let (block, per_cell) =
                        (work.heights[row * 90 + column], exact[row * 90 + column]);
                    assert!(block >= per_cell, "{crs} ({column}, {row})");
                    let corners = [
                        [column as f64 * 25.0, (column + 1) as f64 * 25.0],
                        [row as f64 * 25.0, (row + 1) as f64 * 25.0],
                    ];
                    if box_is_clear(&mut project, &source, corners, 2.0 * BLOCK_TOLERANCE) {
                        assert_eq!(
                            block.to_bits(),
                            per_cell.to_bits(),
                            "{crs} ({column}, {row})"
                        );
                    } else if block != per_cell {
                        changed += 1;
                    }
                }
            }
            // Random heights: a cell whose box is widened onto a new DEM cell is usually
            // higher; with the bound a thousandth of a cell that is rare.
            assert!(changed < 90 * 70 / 100, "{crs}: {changed}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Any block size, place and cell size: never below the per-cell method.
        #[test]
        fn blocks_are_never_below_the_per_cell_method(
            latitude in -75.0..75.0f64,
            longitude in -170.0..170.0f64,
            kind in 0usize..3,
            block_cells in 2usize..70,
            columns in 1usize..50,
            rows in 1usize..50,
            size in 5.0..120.0f64,
            seed in 1u64..u64::MAX,
        ) {
            let frame = LocalFrame::new(longitude, latitude, LengthUnit::Metre).unwrap();
            let zone = ((longitude + 180.0) / 6.0).floor() as u32 + 1;
            let (crs, cell) = match kind {
                0 => (Crs::WGS84, 1.0 / 3600.0),
                1 => (Crs::from_epsg(if latitude >= 0.0 { 32600 } else { 32700 } + zone).unwrap(), 30.0),
                _ => (Crs::WebMercator, 30.0),
            };
            let reach = 1.5 * size * columns.max(rows) as f64 + 100.0;
            let source = dem_around(&frame, crs, cell, reach, seed);
            let (work, exact) = both(&frame, crs, &source, (columns, rows, size), block_cells);
            for (index, (block, per_cell)) in work.heights.iter().zip(&exact).enumerate() {
                proptest::prop_assert!(block >= per_cell, "cell {}: {} < {}", index, block, per_cell);
            }
        }
    }
}
