//! Procedural terrain: Gaussian peaks over a low undulating base surface, and the default
//! terrain of the paper's scenario (the paper gives none, Section 6; this one is our choice).

use std::f64::consts::TAU;
use std::sync::OnceLock;

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::{GridSpec, HeightGrid};

/// One Gaussian peak: `height exp(-(dx^2 / (2 spread_x^2) + dy^2 / (2 spread_y^2)))`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct GaussianPeak {
    /// The summit's horizontal position.
    pub centre: Point2<f64>,
    /// Height of the summit above the base surface (may be negative for a basin).
    pub height: f64,
    /// Standard deviation along x (positive).
    pub spread_x: f64,
    /// Standard deviation along y (positive).
    pub spread_y: f64,
}

impl GaussianPeak {
    /// The peak's contribution at `point`.
    #[inline]
    #[must_use]
    pub fn height_at(&self, point: Point2<f64>) -> f64 {
        let u = (point.x - self.centre.x) / self.spread_x;
        let v = (point.y - self.centre.y) / self.spread_y;
        self.height * (-0.5 * (u * u + v * v)).exp()
    }

    /// Check that every field is finite and both spreads are positive.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        finite("peak.centre.x", self.centre.x)?;
        finite("peak.centre.y", self.centre.y)?;
        finite("peak.height", self.height)?;
        positive("peak.spread_x", self.spread_x)?;
        positive("peak.spread_y", self.spread_y)
    }
}

/// How a cell value is taken from an analytic surface when it is rasterised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum CellSampling {
    /// The highest value of the surface in the cell, the paper's reading of Q (Section 3.1.1):
    /// the maximum over a 3 x 3 lattice of the cell (corners, edge midpoints, centre) and any
    /// peak summit inside the cell. For smooth terrain the miss is second order in the cell
    /// size (below 1e-4 km for the paper terrain's 0.2 km cells, tested).
    #[default]
    Maximum,
    /// The value at the cell centre (a point sample, the natural input of bilinear lookups).
    Centre,
}

/// An analytic terrain: a base surface plus Gaussian peaks.
///
/// `h(x, y) = base_level + base_amplitude (1 + sin(2 pi x / L) cos(2 pi y / L)) / 2
/// + sum_k peak_k(x, y)` with `L = base_wavelength`, so the base lies in
/// `[base_level, base_level + base_amplitude]`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    // A missing field takes the paper scenario's value (docs/scenario.md: every field is
    // optional), as `Default` gives it.
    serde(default, deny_unknown_fields)
)]
pub struct PeakTerrain {
    /// Lowest level of the base surface.
    pub base_level: f64,
    /// Peak-to-trough amplitude of the base undulation (non-negative).
    pub base_amplitude: f64,
    /// Wavelength of the base undulation (positive).
    pub base_wavelength: f64,
    /// The peaks.
    pub peaks: Vec<GaussianPeak>,
}

impl Default for PeakTerrain {
    /// The paper scenario's terrain, [`PeakTerrain::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

impl PeakTerrain {
    /// The terrain of the paper's scenario, in km over 100 km x 100 km (our choice: the paper
    /// shows a terrain in Figure 1 but gives no data). A base between 0.10 and 0.25 km and six
    /// peaks whose summits reach 1.3 to 2.6 km, placed around the diagonal from the start
    /// (0, 0) to the target (100, 100) so that a straight flight at low altitude is blocked,
    /// with both corners at 0.175 km (well below 0.5 km - h_min).
    #[must_use]
    pub fn paper() -> Self {
        let peak = |x: f64, y: f64, height: f64, spread_x: f64, spread_y: f64| GaussianPeak {
            centre: Point2::new(x, y),
            height,
            spread_x,
            spread_y,
        };
        PeakTerrain {
            base_level: 0.10,
            base_amplitude: 0.15,
            base_wavelength: 50.0,
            peaks: vec![
                peak(22.0, 62.0, 2.42, 7.0, 9.0),
                peak(52.0, 30.0, 1.95, 8.0, 6.0),
                peak(78.0, 58.0, 2.15, 6.0, 8.0),
                peak(42.0, 84.0, 1.55, 6.0, 6.0),
                peak(86.0, 18.0, 1.35, 7.0, 5.0),
                peak(55.0, 55.0, 1.10, 5.0, 5.0),
            ],
        }
    }

    /// The analytic height at `point`.
    #[must_use]
    pub fn height_at(&self, point: Point2<f64>) -> f64 {
        let base = self.base_level
            + 0.5
                * self.base_amplitude
                * (1.0
                    + (TAU * point.x / self.base_wavelength).sin()
                        * (TAU * point.y / self.base_wavelength).cos());
        base + self.peaks.iter().map(|p| p.height_at(point)).sum::<f64>()
    }

    /// Check every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        finite("base_level", self.base_level)?;
        non_negative("base_amplitude", self.base_amplitude)?;
        positive("base_wavelength", self.base_wavelength)?;
        self.peaks.iter().try_for_each(GaussianPeak::validate)
    }

    /// The terrain rasterised on `spec` (heights in `spec`'s unit, the terrain's numbers read
    /// in that unit).
    ///
    /// # Errors
    /// [`PeakTerrain::validate`]'s and [`GridSpec::validate`]'s errors; [`Error::NonFiniteHeight`]
    /// if the surface overflows.
    pub fn rasterize(&self, spec: &GridSpec, sampling: CellSampling) -> Result<HeightGrid> {
        self.validate()?;
        spec.validate()?;
        let heights = self.cell_values(spec, sampling);
        HeightGrid::new(*spec, heights)
    }

    /// Cell values for a validated terrain and spec.
    ///
    /// Every sample point lies on a lattice of columns `x_a` and rows `y_b`, and every factor
    /// of [`PeakTerrain::height_at`] but the peaks' `exp` depends on one coordinate only: the
    /// base's `sin` and `cos` and each peak's `u^2`, `v^2` are computed once per column or
    /// row ([`SeparableSurface`]), leaving one `exp` per peak and point. The numbers are the
    /// same operations on the same operands as `height_at`, so the grid is bit-identical
    /// (tested). With [`CellSampling::Maximum`], only the lattice points that may be a cell's
    /// maximum are computed that way ([`LatticeSurface::cell_maxima_selective`]): the same
    /// cells, bit for bit, with about a fifth of the `exp` calls.
    fn cell_values(&self, spec: &GridSpec, sampling: CellSampling) -> Vec<f64> {
        let (columns, rows) = (spec.columns, spec.rows);
        match sampling {
            CellSampling::Centre => {
                let surface = SeparableSurface::new(
                    self,
                    (0..columns).map(|c| spec.cell_centre(c, 0).x),
                    (0..rows).map(|r| spec.cell_centre(0, r).y),
                );
                let mut heights = Vec::with_capacity(columns * rows);
                let mut line = Vec::with_capacity(columns);
                for row in 0..rows {
                    surface.row_into(row, &mut line);
                    heights.extend_from_slice(&line);
                }
                heights
            }
            CellSampling::Maximum => {
                let lattice = LatticeSurface::new(self, spec);
                let mut heights = match self.selection_tolerance() {
                    Some(tolerance) => lattice.cell_maxima_selective(tolerance),
                    None => lattice.cell_maxima_direct(),
                };
                // A summit inside a cell is its local maximum (up to the base and other peaks).
                for peak in self.peaks.iter().filter(|p| p.height > 0.0) {
                    let u = (peak.centre.x - spec.origin.x) / spec.cell_size_x;
                    let v = (peak.centre.y - spec.origin.y) / spec.cell_size_y;
                    if u >= 0.0 && v >= 0.0 && u < columns as f64 && v < rows as f64 {
                        let index = (v as usize) * columns + u as usize;
                        heights[index] = heights[index].max(self.height_at(peak.centre));
                    }
                }
                heights
            }
        }
    }
}

/// [`PeakTerrain::height_at`] on a lattice `x_a` x `y_b`, with the factors that depend on one
/// coordinate precomputed: the base's `sin(2 pi x / wavelength)` per column and
/// `cos(2 pi y / wavelength)` per row, each peak's `u^2` per column and `v^2` per row.
struct SeparableSurface<'a> {
    terrain: &'a PeakTerrain,
    sin_x: Vec<f64>,
    cos_y: Vec<f64>,
    /// `u^2` of peak `p` at column `a`: `[p * columns + a]`.
    u_squared: Vec<f64>,
    /// `v^2` of peak `p` at row `b`: `[p * rows + b]`.
    v_squared: Vec<f64>,
}

impl<'a> SeparableSurface<'a> {
    fn new(
        terrain: &'a PeakTerrain,
        xs: impl ExactSizeIterator<Item = f64> + Clone,
        ys: impl ExactSizeIterator<Item = f64> + Clone,
    ) -> Self {
        let wavelength = terrain.base_wavelength;
        let sin_x = xs.clone().map(|x| (TAU * x / wavelength).sin()).collect();
        let cos_y = ys.clone().map(|y| (TAU * y / wavelength).cos()).collect();
        let mut u_squared = Vec::with_capacity(terrain.peaks.len() * xs.len());
        let mut v_squared = Vec::with_capacity(terrain.peaks.len() * ys.len());
        for peak in &terrain.peaks {
            u_squared.extend(xs.clone().map(|x| {
                let u = (x - peak.centre.x) / peak.spread_x;
                u * u
            }));
            v_squared.extend(ys.clone().map(|y| {
                let v = (y - peak.centre.y) / peak.spread_y;
                v * v
            }));
        }
        Self {
            terrain,
            sin_x,
            cos_y,
            u_squared,
            v_squared,
        }
    }

    /// The heights of row `b` at every column, into `line` (cleared first).
    fn row_into(&self, b: usize, line: &mut Vec<f64>) {
        line.clear();
        line.extend((0..self.sin_x.len()).map(|a| self.height(a, b)));
    }

    /// The base surface at lattice point `(a, b)`, as in [`PeakTerrain::height_at`].
    #[inline]
    fn base(&self, a: usize, b: usize) -> f64 {
        let terrain = self.terrain;
        terrain.base_level + 0.5 * terrain.base_amplitude * (1.0 + self.sin_x[a] * self.cos_y[b])
    }

    /// [`PeakTerrain::height_at`] at lattice point `(a, b)`: the base plus the peaks' sum, in
    /// the peaks' order, one `exp` per peak.
    #[inline]
    fn height(&self, a: usize, b: usize) -> f64 {
        let (columns, rows) = (self.sin_x.len(), self.cos_y.len());
        self.base(a, b)
            + self
                .terrain
                .peaks
                .iter()
                .enumerate()
                .map(|(p, peak)| {
                    let (uu, vv) = (
                        self.u_squared[p * columns + a],
                        self.v_squared[p * rows + b],
                    );
                    peak.height * (-0.5 * (uu + vv)).exp()
                })
                .sum::<f64>()
    }
}

impl PeakTerrain {
    /// The half-width of the interval around [`PeakTerrain::height_at`]'s computed value in
    /// which the separable estimate of [`LatticeSurface::estimate_row_into`] is sure to lie,
    /// or `None` when the surface's scale is too large for the bound to be safe from overflow
    /// (then every lattice point is computed directly).
    ///
    /// # Why the bound holds
    ///
    /// Write `u = 2^-53` (the unit roundoff), `x = (uu + vv) / 2 >= 0` for one peak at one
    /// point, with `uu` and `vv` the tabulated squares both computations share, and `H` its
    /// height. We take libm's `exp` to be within one ulp (glibc documents < 1 ulp; relative
    /// error `<= 2u`) and count every other operation as one rounding (`<= u` relative, plus
    /// `2^-1074` absolute near underflow).
    ///
    /// - The direct term `H exp(-fl(uu + vv) / 2)`: `fl(uu + vv)` moves `x` by at most `x u`,
    ///   which moves `exp(-x)` by a factor within `exp(+-x u)`, i.e. by at most
    ///   `x exp(-x) u (1 + 2^-40) <= u / e * 1.01` absolutely, for `H = 1`; then `exp`'s
    ///   `2u` and the product's `u`: `|term - H exp(-x)| <= 3.4 |H| u`.
    /// - The separable term `(H exp(-vv / 2)) exp(-uu / 2)` (the halvings are exact): two
    ///   `exp` (`2u` each) and two products: `|term - H exp(-x)| <= 6.1 |H| u`.
    /// - Both sum `n` terms and the base (the base itself is the same computation, the same
    ///   bits): `n` additions each, every partial sum bounded by `S = |base_level| +
    ///   base_amplitude + sum |H|` (times `1 + 2^-40`), so `<= 2 n u S (1 + 2^-40)` for the
    ///   two together.
    ///
    /// Together `|estimate - direct| <= (2 n + 9.5) u S (1 + 2^-40)`, plus at most `4 n`
    /// absolute `2^-1074` near underflow. The tolerance returned is `(2 n + 32) 1.25 u S +
    /// 2^-1022` (`f64::MIN_POSITIVE`), more than three times that, so that the rounding of the
    /// selection threshold `M - 2 tolerance` (at most `u |M| <= u S`) and any doubt on `exp`'s
    /// last bit stay inside it. `S <= 2^1000` keeps every value far from overflow; beyond it,
    /// `None`.
    fn selection_tolerance(&self) -> Option<f64> {
        let scale = self.base_level.abs()
            + self.base_amplitude
            + self.peaks.iter().map(|p| p.height.abs()).sum::<f64>();
        let n = self.peaks.len() as f64;
        (scale.is_finite() && scale <= 2f64.powi(1000))
            .then_some((2.0 * n + 32.0) * 1.25 * f64::EPSILON * 0.5 * scale + f64::MIN_POSITIVE)
    }
}

/// Cell rows per band of [`LatticeSurface::cell_maxima_selective`]: 20 bands on the paper's
/// 500 rows, enough for the pool to share out; each band costs one lattice row of estimates
/// more, and its first row's direct values are computed again (about 1 % more work).
const SELECTIVE_BAND_ROWS: usize = 25;

/// The half-cell lattice of [`CellSampling::Maximum`]: columns `x_a = x0 + a dx / 2`,
/// `a = 0..=2 columns`, and rows `y_b = y0 + b dy / 2`, `b = 0..=2 rows`; cell `(c, r)` holds the
/// maximum of the nine points `a = 2c..=2c+2`, `b = 2r..=2r+2`.
struct LatticeSurface<'a> {
    surface: SeparableSurface<'a>,
    columns: usize,
    rows: usize,
    /// `exp(-uu / 2)` of peak `p` at column `a`: `[p * width + a]`.
    exp_u: Vec<f64>,
    /// `H exp(-vv / 2)` of peak `p` at row `b`: `[p * height + b]`.
    height_exp_v: Vec<f64>,
}

impl<'a> LatticeSurface<'a> {
    fn new(terrain: &'a PeakTerrain, spec: &GridSpec) -> Self {
        let (columns, rows) = (spec.columns, spec.rows);
        let half_x = 0.5 * spec.cell_size_x;
        let half_y = 0.5 * spec.cell_size_y;
        let surface = SeparableSurface::new(
            terrain,
            (0..2 * columns + 1).map(|a| spec.origin.x + a as f64 * half_x),
            (0..2 * rows + 1).map(|b| spec.origin.y + b as f64 * half_y),
        );
        let exp_u = surface
            .u_squared
            .iter()
            .map(|uu| (-0.5 * uu).exp())
            .collect();
        let height_exp_v = surface
            .v_squared
            .chunks_exact(2 * rows + 1)
            .zip(&terrain.peaks)
            .flat_map(|(vv, peak)| vv.iter().map(move |vv| peak.height * (-0.5 * vv).exp()))
            .collect();
        Self {
            surface,
            columns,
            rows,
            exp_u,
            height_exp_v,
        }
    }

    /// The nine-point maxima of every cell, each lattice point computed by
    /// [`PeakTerrain::height_at`]'s arithmetic (`SeparableSurface::height`): six `exp` per
    /// point of the paper terrain. The reference for [`LatticeSurface::cell_maxima_selective`].
    fn cell_maxima_direct(&self) -> Vec<f64> {
        let (columns, rows) = (self.columns, self.rows);
        let width = 2 * columns + 1;
        let surface = &self.surface;
        // Computed row by row (three lattice rows per cell row, reusing the top one).
        let mut heights = vec![f64::NEG_INFINITY; columns * rows];
        let (mut bottom, mut middle, mut top) = (
            Vec::with_capacity(width),
            Vec::with_capacity(width),
            Vec::with_capacity(width),
        );
        surface.row_into(0, &mut bottom);
        for row in 0..rows {
            surface.row_into(2 * row + 1, &mut middle);
            surface.row_into(2 * row + 2, &mut top);
            for column in 0..columns {
                let a = 2 * column;
                let mut high = f64::NEG_INFINITY;
                for line in [&bottom, &middle, &top] {
                    high = high.max(line[a]).max(line[a + 1]).max(line[a + 2]);
                }
                heights[row * columns + column] = high;
            }
            core::mem::swap(&mut bottom, &mut top);
        }
        heights
    }

    /// The same maxima as [`LatticeSurface::cell_maxima_direct`], bit for bit, computing
    /// directly only the lattice points that may be a cell's maximum.
    ///
    /// Every point first gets a cheap estimate from the separable form
    /// `base + sum_p (H_p exp(-vv_p / 2)) exp(-uu_p / 2)` (the `exp` tabulated per row and per
    /// column, so no `exp` per point), within `tolerance` of the direct value
    /// ([`PeakTerrain::selection_tolerance`] proves the bound). In a cell whose largest
    /// estimate is `M`, a point whose estimate is below `M - 2 tolerance` is below the direct
    /// value of the point that gave `M`, so it is not the maximum and its direct value is never
    /// needed; the others (usually one) are computed directly, each once even when it is shared
    /// by four cells, and folded by `f64::max` in the same order as the direct loop. Dropping
    /// values strictly below the result from that fold does not change it, even for signed
    /// zeros: every value equal to the maximum is kept, in order.
    fn cell_maxima_selective(&self, tolerance: f64) -> Vec<f64> {
        let columns = self.columns;
        let mut heights = vec![f64::NEG_INFINITY; columns * self.rows];
        if columns == 0 {
            return heights;
        }
        // Bands of cell rows, each computed alone from its own first lattice row (a band's
        // cells depend only on the lattice points, whose estimates and direct values are the
        // same numbers whichever band computes them), in parallel where the `parallel`
        // feature is on: the same cells, bit for bit, at any thread count (tested).
        let band = SELECTIVE_BAND_ROWS * columns;
        let fill = |(index, cells): (usize, &mut [f64])| {
            self.selective_rows_into(tolerance, index * SELECTIVE_BAND_ROWS, cells);
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            heights.par_chunks_mut(band).enumerate().for_each(fill);
        }
        #[cfg(not(feature = "parallel"))]
        heights.chunks_mut(band).enumerate().for_each(fill);
        heights
    }

    /// [`LatticeSurface::cell_maxima_selective`] for the cell rows `first..` that `heights`
    /// holds (whole rows of `columns` cells), starting from lattice row `2 first`.
    fn selective_rows_into(&self, tolerance: f64, first: usize, heights: &mut [f64]) {
        let columns = self.columns;
        let width = 2 * columns + 1;
        // Estimates and direct values (NaN: not computed yet) of three lattice rows.
        let mut estimates = [vec![0.0; width], vec![0.0; width], vec![0.0; width]];
        let mut direct = [
            vec![f64::NAN; width],
            vec![f64::NAN; width],
            vec![f64::NAN; width],
        ];
        self.estimate_row_into(2 * first, &mut estimates[0]);
        let threshold_gap = 2.0 * tolerance;
        for (offset, cells) in heights.chunks_exact_mut(columns).enumerate() {
            let row = first + offset;
            for (k, b) in [(1, 2 * row + 1), (2, 2 * row + 2)] {
                self.estimate_row_into(b, &mut estimates[k]);
                direct[k].fill(f64::NAN);
            }
            for (column, cell) in cells.iter_mut().enumerate() {
                let a = 2 * column;
                let mut largest = f64::NEG_INFINITY;
                for line in &estimates {
                    let window = &line[a..a + 3];
                    largest = largest.max(window[0]).max(window[1]).max(window[2]);
                }
                let threshold = largest - threshold_gap;
                let mut high = f64::NEG_INFINITY;
                for (k, (line, values)) in estimates.iter().zip(direct.iter_mut()).enumerate() {
                    let (window, values) = (&line[a..a + 3], &mut values[a..a + 3]);
                    for (i, (&estimate, value)) in window.iter().zip(values).enumerate() {
                        if estimate >= threshold {
                            if value.is_nan() {
                                *value = self.surface.height(a + i, 2 * row + k);
                            }
                            high = high.max(*value);
                        }
                    }
                }
                *cell = high;
            }
            estimates.swap(0, 2);
            direct.swap(0, 2);
        }
    }

    /// The separable estimates of lattice row `b` (see
    /// [`LatticeSurface::cell_maxima_selective`]) into `line`.
    fn estimate_row_into(&self, b: usize, line: &mut [f64]) {
        let width = line.len();
        let lattice_rows = 2 * self.rows + 1;
        for (a, value) in line.iter_mut().enumerate() {
            *value = self.surface.base(a, b);
        }
        for (p, exp_u) in self.exp_u.chunks_exact(width).enumerate() {
            let height_exp_v = self.height_exp_v[p * lattice_rows + b];
            for (value, &e) in line.iter_mut().zip(exp_u) {
                *value += height_exp_v * e;
            }
        }
    }
}

impl HeightGrid {
    /// The default terrain of the paper's scenario: [`PeakTerrain::paper`] on
    /// [`GridSpec::default`] (100 km x 100 km from (0, 0), 500 x 500 cells of 0.2 km, km), each
    /// cell holding the highest terrain in it ([`CellSampling::Maximum`]). Built once per
    /// process (on rayon's pool with the `parallel` feature: call it inside the pool that
    /// should do the work) and cloned.
    #[must_use]
    pub fn paper_default() -> HeightGrid {
        static PAPER: OnceLock<HeightGrid> = OnceLock::new();
        if let Some(grid) = PAPER.get() {
            return grid.clone();
        }
        // Rasterised outside the lock: the bands run on rayon's pool, and a pool thread
        // waiting for them may run another job that asks for this terrain too, which inside
        // `get_or_init` would wait on itself. Two first callers may then both rasterise it:
        // the same grid, bit for bit, and the first one stored is kept.
        let spec = GridSpec::default();
        let heights = PeakTerrain::paper().cell_values(&spec, CellSampling::Maximum);
        PAPER
            .get_or_init(|| HeightGrid::from_trusted(spec, heights))
            .clone()
    }
}

/// Parameters of the random multi-peak terrain generator.
///
/// Peaks are drawn independently: centre uniform over the extent, height uniform in
/// `[peak_height_min, peak_height_max]`, each spread uniform in `[spread_min, spread_max]`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    // A missing field takes the paper scenario's value (docs/scenario.md: every field is
    // optional), as `Default` gives it.
    serde(default, deny_unknown_fields)
)]
pub struct RandomTerrainParams {
    /// The grid to rasterise on.
    pub grid: GridSpec,
    /// Number of peaks.
    pub peak_count: usize,
    /// Least peak height above the base.
    pub peak_height_min: f64,
    /// Greatest peak height above the base.
    pub peak_height_max: f64,
    /// Least peak spread (standard deviation).
    pub spread_min: f64,
    /// Greatest peak spread.
    pub spread_max: f64,
    /// Base surface lowest level.
    pub base_level: f64,
    /// Base surface undulation amplitude.
    pub base_amplitude: f64,
    /// Base surface undulation wavelength.
    pub base_wavelength: f64,
    /// How cell values are taken.
    pub sampling: CellSampling,
}

impl Default for RandomTerrainParams {
    /// Paper-like: the paper's grid, six peaks of 1.0 to 2.4 km with spreads of 5 to 9 km over
    /// the paper terrain's base.
    fn default() -> Self {
        RandomTerrainParams {
            grid: GridSpec::default(),
            peak_count: 6,
            peak_height_min: 1.0,
            peak_height_max: 2.4,
            spread_min: 5.0,
            spread_max: 9.0,
            base_level: 0.10,
            base_amplitude: 0.15,
            base_wavelength: 50.0,
            sampling: CellSampling::Maximum,
        }
    }
}

/// The most peaks a random terrain may draw (docs/limits.md).
pub const MAX_PEAK_COUNT: usize = 1000;

impl RandomTerrainParams {
    /// Check every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field, and [`GridSpec::validate`]'s errors.
    pub fn validate(&self) -> Result<()> {
        self.grid.validate()?;
        if self.peak_count > MAX_PEAK_COUNT {
            return Err(Error::InvalidParameter {
                name: "peak_count",
                value: self.peak_count as f64,
                expected: "at most 1000 (MAX_PEAK_COUNT, docs/limits.md)",
            });
        }
        finite("peak_height_min", self.peak_height_min)?;
        finite("peak_height_max", self.peak_height_max)?;
        if self.peak_height_max < self.peak_height_min {
            return Err(Error::InvalidParameter {
                name: "peak_height_max",
                value: self.peak_height_max,
                expected: "at least peak_height_min",
            });
        }
        positive("spread_min", self.spread_min)?;
        positive("spread_max", self.spread_max)?;
        if self.spread_max < self.spread_min {
            return Err(Error::InvalidParameter {
                name: "spread_max",
                value: self.spread_max,
                expected: "at least spread_min",
            });
        }
        finite("base_level", self.base_level)?;
        non_negative("base_amplitude", self.base_amplitude)?;
        positive("base_wavelength", self.base_wavelength)
    }

    /// Draw an analytic terrain.
    ///
    /// # Errors
    /// As [`RandomTerrainParams::validate`].
    pub fn generate_terrain<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<PeakTerrain> {
        self.validate()?;
        let min = self.grid.origin;
        let max = self.grid.max_corner();
        let mut uniform = |low: f64, high: f64| low + (high - low) * rng.random::<f64>();
        let peaks = (0..self.peak_count)
            .map(|_| GaussianPeak {
                centre: Point2::new(uniform(min.x, max.x), uniform(min.y, max.y)),
                height: uniform(self.peak_height_min, self.peak_height_max),
                spread_x: uniform(self.spread_min, self.spread_max),
                spread_y: uniform(self.spread_min, self.spread_max),
            })
            .collect();
        Ok(PeakTerrain {
            base_level: self.base_level,
            base_amplitude: self.base_amplitude,
            base_wavelength: self.base_wavelength,
            peaks,
        })
    }

    /// Draw a terrain and rasterise it on [`RandomTerrainParams::grid`].
    ///
    /// # Errors
    /// As [`RandomTerrainParams::validate`].
    pub fn generate<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<HeightGrid> {
        self.generate_terrain(rng)?
            .rasterize(&self.grid, self.sampling)
    }

    /// [`RandomTerrainParams::generate`] with a `Xoshiro256PlusPlus` seeded from `seed`.
    ///
    /// # Errors
    /// As [`RandomTerrainParams::validate`].
    pub fn generate_seeded(&self, seed: u64) -> Result<HeightGrid> {
        self.generate(&mut Xoshiro256PlusPlus::seed_from_u64(seed))
    }
}

fn finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "finite",
        })
    }
}

fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "finite and positive",
        })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "finite and non-negative",
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The rasterised cells against `height_at` point by point, to the last bit.
    #[test]
    fn separable_rasterisation_is_bit_identical_to_height_at() {
        let mut terrain = PeakTerrain::paper();
        terrain.base_level = -0.3;
        terrain.peaks.push(GaussianPeak {
            centre: Point2::new(13.3, 71.9),
            height: -0.7,
            spread_x: 2.5,
            spread_y: 11.0,
        });
        let spec = GridSpec {
            columns: 37,
            rows: 23,
            origin: Point2::new(-3.1, 4.7),
            cell_size_x: 2.9,
            cell_size_y: 4.3,
            ..GridSpec::default()
        };
        let centre = terrain.cell_values(&spec, CellSampling::Centre);
        let maximum = terrain.cell_values(&spec, CellSampling::Maximum);
        let (hx, hy) = (0.5 * spec.cell_size_x, 0.5 * spec.cell_size_y);
        for row in 0..spec.rows {
            for column in 0..spec.columns {
                let index = row * spec.columns + column;
                let expected = terrain.height_at(spec.cell_centre(column, row));
                assert_eq!(
                    centre[index].to_bits(),
                    expected.to_bits(),
                    "{column} {row}"
                );
                let mut high = f64::NEG_INFINITY;
                for b in 2 * row..=2 * row + 2 {
                    for a in 2 * column..=2 * column + 2 {
                        let point = Point2::new(
                            spec.origin.x + a as f64 * hx,
                            spec.origin.y + b as f64 * hy,
                        );
                        high = high.max(terrain.height_at(point));
                    }
                }
                let summit = terrain
                    .peaks
                    .iter()
                    .filter(|p| p.height > 0.0)
                    .filter(|p| {
                        let u = (p.centre.x - spec.origin.x) / spec.cell_size_x;
                        let v = (p.centre.y - spec.origin.y) / spec.cell_size_y;
                        u >= 0.0 && v >= 0.0 && u as usize == column && v as usize == row
                    })
                    .map(|p| terrain.height_at(p.centre))
                    .fold(high, f64::max);
                assert_eq!(maximum[index].to_bits(), summit.to_bits(), "{column} {row}");
            }
        }
    }

    fn assert_same_bits(expected: &[f64], found: &[f64], what: &str) {
        assert_eq!(expected.len(), found.len());
        for (index, (e, f)) in expected.iter().zip(found).enumerate() {
            assert_eq!(e.to_bits(), f.to_bits(), "{what}: cell {index}: {e} vs {f}");
        }
    }

    /// The paper's default terrain, every cell: the selective lattice against the direct one.
    #[test]
    fn selective_maxima_equal_the_direct_ones_on_the_paper_terrain() {
        let terrain = PeakTerrain::paper();
        let spec = GridSpec::default();
        let lattice = LatticeSurface::new(&terrain, &spec);
        let tolerance = terrain.selection_tolerance().unwrap();
        assert_same_bits(
            &lattice.cell_maxima_direct(),
            &lattice.cell_maxima_selective(tolerance),
            "paper",
        );
        // And the cached grid is that one, summits included.
        let grid = HeightGrid::paper_default();
        let mut direct = lattice.cell_maxima_direct();
        let summit = PeakTerrain::paper().height_at(Point2::new(22.0, 62.0));
        direct[310 * 500 + 110] = direct[310 * 500 + 110].max(summit);
        assert_eq!(
            grid.heights()[310 * 500 + 110].to_bits(),
            direct[310 * 500 + 110].to_bits()
        );
    }

    /// The bands of the selective maxima give the same cells on one thread and on three, and
    /// the direct lattice's: 61 rows, three bands and a short one.
    #[cfg(feature = "parallel")]
    #[test]
    fn selective_maxima_are_the_same_at_any_thread_count() {
        let terrain = PeakTerrain::paper();
        let spec = GridSpec {
            columns: 23,
            rows: 3 * SELECTIVE_BAND_ROWS - 14,
            cell_size_x: 0.7,
            cell_size_y: 1.3,
            ..GridSpec::default()
        };
        let lattice = LatticeSurface::new(&terrain, &spec);
        let tolerance = terrain.selection_tolerance().unwrap();
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| lattice.cell_maxima_selective(tolerance))
        };
        let direct = lattice.cell_maxima_direct();
        assert_same_bits(&direct, &on(1), "one thread");
        assert_same_bits(&direct, &on(3), "three threads");
    }

    /// A flat terrain: all nine points of every cell tie, all are kept.
    #[test]
    fn selective_maxima_keep_ties() {
        for (level, amplitude) in [(0.3, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
            let terrain = PeakTerrain {
                base_level: level,
                base_amplitude: amplitude,
                base_wavelength: 7.0,
                peaks: vec![GaussianPeak {
                    centre: Point2::new(3.0, 3.0),
                    height: 0.0,
                    spread_x: 1.0,
                    spread_y: 1.0,
                }],
            };
            let spec = GridSpec {
                columns: 9,
                rows: 7,
                cell_size_x: 1.0,
                cell_size_y: 1.0,
                ..GridSpec::default()
            };
            let lattice = LatticeSurface::new(&terrain, &spec);
            let tolerance = terrain.selection_tolerance().unwrap();
            assert_same_bits(
                &lattice.cell_maxima_direct(),
                &lattice.cell_maxima_selective(tolerance),
                "flat",
            );
        }
    }

    /// Peaks centred on lattice points over a flat base: the points around each centre are
    /// mathematically equal and differ only by rounding, where an estimate may rank them
    /// otherwise than the direct values (a selection without the tolerance fails here).
    #[test]
    fn selective_maxima_resolve_rounding_ties() {
        let spec = GridSpec {
            columns: 12,
            rows: 12,
            origin: Point2::new(0.0, 0.0),
            cell_size_x: 0.3,
            cell_size_y: 0.7,
            ..GridSpec::default()
        };
        for k in 0..400 {
            // A summit halfway between lattice points in both directions (the midpoint of
            // their computed coordinates): four lattice points at the same distance, up to
            // rounding.
            let (a, b) = (2 + 2 * (k % 20), 2 + (k / 20));
            let x = |a: usize| 0.5 * spec.cell_size_x * a as f64;
            let y = |b: usize| 0.5 * spec.cell_size_y * b as f64;
            // Moved by a few ulp, so that the four values differ by about an ulp.
            let nudge = |v: f64| f64::from_bits(v.to_bits() + 1 + (k % 3) as u64);
            let centre = Point2::new(
                nudge(0.5 * (x(a) + x(a + 1))),
                nudge(0.5 * (y(b) + y(b + 1))),
            );
            let spread = 0.13 + 0.0173 * k as f64;
            let terrain = PeakTerrain {
                base_level: 0.1,
                base_amplitude: 0.0,
                base_wavelength: 10.0,
                peaks: vec![
                    GaussianPeak {
                        centre,
                        height: 1.0 + 0.01 * k as f64,
                        spread_x: spread,
                        spread_y: 1.7 * spread,
                    },
                    GaussianPeak {
                        centre,
                        height: 0.3 + 0.001 * k as f64,
                        spread_x: 2.3 * spread,
                        spread_y: 0.9 * spread,
                    },
                ],
            };
            let lattice = LatticeSurface::new(&terrain, &spec);
            let tolerance = terrain.selection_tolerance().unwrap();
            let direct = lattice.cell_maxima_direct();
            assert_same_bits(&direct, &lattice.cell_maxima_selective(tolerance), "ties");
        }
    }

    /// The largest `|estimate - direct|` over the whole lattice, and the tolerance.
    fn largest_estimate_error(terrain: &PeakTerrain, spec: &GridSpec) -> (f64, f64) {
        let lattice = LatticeSurface::new(terrain, spec);
        let (width, height) = (2 * spec.columns + 1, 2 * spec.rows + 1);
        let mut estimates = vec![0.0; width];
        let mut largest = 0.0_f64;
        for b in 0..height {
            lattice.estimate_row_into(b, &mut estimates);
            for (a, e) in estimates.iter().enumerate() {
                largest = largest.max((e - lattice.surface.height(a, b)).abs());
            }
        }
        (largest, terrain.selection_tolerance().unwrap())
    }

    /// The bound the selection rests on, observed: on the paper's lattice (a million points)
    /// the estimates differ from the direct values, by far less than the tolerance.
    #[test]
    fn estimates_lie_within_the_tolerance() {
        let (error, tolerance) =
            largest_estimate_error(&PeakTerrain::paper(), &GridSpec::default());
        assert!(
            error > 0.0 && error * 8.0 < tolerance,
            "{error} {tolerance}"
        );
    }

    /// Beyond the scale the bound covers, every point is computed directly.
    #[test]
    fn huge_surfaces_have_no_selection_tolerance() {
        let mut terrain = PeakTerrain::paper();
        terrain.peaks[0].height = 1e305;
        assert_eq!(terrain.selection_tolerance(), None);
        assert!(PeakTerrain::paper().selection_tolerance().unwrap() < 1e-12);
    }

    fn arbitrary_peak() -> impl proptest::strategy::Strategy<Value = GaussianPeak> {
        use proptest::prelude::*;
        (
            -20.0..120.0f64,
            -20.0..120.0f64,
            prop_oneof![Just(0.0), Just(-0.0), -3.0..3.0f64, 1e-20..1e-15f64],
            prop_oneof![0.05..20.0f64, Just(1e-3)],
            0.05..20.0f64,
        )
            .prop_map(|(x, y, height, spread_x, spread_y)| GaussianPeak {
                centre: Point2::new(x, y),
                height,
                spread_x,
                spread_y,
            })
    }

    proptest::proptest! {
        /// Any terrain (basins, zero and tiny peaks, signed zeros, flat bases) on any grid:
        /// the selective maxima are the direct ones, bit for bit.
        #[test]
        fn selective_maxima_equal_the_direct_ones(
            peaks in proptest::collection::vec(arbitrary_peak(), 0..9),
            base_level in proptest::prop_oneof![
                proptest::strategy::Just(-0.0),
                -1.0..1.0f64
            ],
            base_amplitude in proptest::prop_oneof![
                proptest::strategy::Just(0.0),
                proptest::strategy::Just(-0.0),
                0.0..0.5f64
            ],
            base_wavelength in 0.5..80.0f64,
            columns in 1usize..40,
            rows in 1usize..40,
            cell_size_x in 0.01..10.0f64,
            cell_size_y in 0.01..10.0f64,
            origin_x in -30.0..30.0f64,
            origin_y in -30.0..30.0f64,
        ) {
            let terrain = PeakTerrain { base_level, base_amplitude, base_wavelength, peaks };
            let spec = GridSpec {
                columns,
                rows,
                origin: Point2::new(origin_x, origin_y),
                cell_size_x,
                cell_size_y,
                ..GridSpec::default()
            };
            let lattice = LatticeSurface::new(&terrain, &spec);
            let tolerance = terrain.selection_tolerance().unwrap();
            let direct = lattice.cell_maxima_direct();
            let selective = lattice.cell_maxima_selective(tolerance);
            for (index, (e, f)) in direct.iter().zip(&selective).enumerate() {
                proptest::prop_assert_eq!(e.to_bits(), f.to_bits(), "cell {}", index);
            }
            let (error, tolerance) = largest_estimate_error(&terrain, &spec);
            proptest::prop_assert!(error <= tolerance, "{} {}", error, tolerance);
        }
    }
}
