//! A max-pyramid over a height grid, for a cheap exact clearance check.
//!
//! Level `l >= 1` holds, for each block of `8^l x 8^l` cells of the base, the maximum of the
//! base values in it (the last block of a row or column may be partial). The base is the grid's
//! cells for [`HeightLookup::Cell`], and for [`HeightLookup::Bilinear`] the `(columns + 1) x
//! (rows + 1)` patches between cell centres, each holding the maximum of its (up to) four
//! corner heights, which bounds the bilinear surface over the patch (a convex combination of
//! them).
//!
//! [`HeightGrid::exact_clearance_floored`] walks a segment over the coarse blocks first
//! (the same Amanatides-Woo walk as the exact check, on the block lines): a block whose maximum
//! lies at least `floor` below the segment's lowest altitude over the block's piece is cleared
//! as a whole; only the other blocks are walked one level finer, down to the cells, where the
//! exact check runs unchanged.
//!
//! Why the result is the exact check's: block lines are cell lines (`origin + kb (8^l
//! spacing)` is the same float as `origin + (kb 8^l) spacing`, as scaling by a power of two
//! commutes with rounding), so the crossing parameters where the walk enters and leaves a block
//! are the very floats at which the cell walk crosses those lines, and the cell walk restarted
//! there visits the same cells with the same altitudes. A minimum below `floor` lies in a block
//! that was walked down, so it is found as the cell walk finds it, to rounding: a walk
//! restarted at a block line can reach a cell's end a few ulps off the uninterrupted walk
//! (proptest against [`HeightGrid::exact_clearance`]: within 1e-12 relative, bit for bit in
//! almost every case); a cleared block contributes a lower bound of its clearance that is at
//! least `floor`.

use std::borrow::Cow;

use nalgebra::Point3;

use crate::clearance::{Lines, Lowest, check_point, lerp, traverse};
use crate::error::Result;
use crate::grid::{GridSpec, HeightGrid, HeightLookup};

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
    /// height` over the segment ([`HeightGrid::exact_clearance`]'s `minimum` to a few ulps)
    /// when it is below `floor`; otherwise a value at least `floor` (to rounding; a lower bound of that
    /// minimum). The graded constraint `floor - value` is thus exact where it is positive and
    /// `<= 0` exactly when the segment clears `floor`. `pyramid` is this grid's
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
        if let Some(span) = self.inside_span(start, end, &mut lowest)? {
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
