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
    serde(deny_unknown_fields)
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
    /// (tested).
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
                // The half-cell lattice, shared between neighbouring cells, computed row by row
                // (three lattice rows per cell row, reusing the top one).
                let width = 2 * columns + 1;
                let half_x = 0.5 * spec.cell_size_x;
                let half_y = 0.5 * spec.cell_size_y;
                let surface = SeparableSurface::new(
                    self,
                    (0..width).map(|a| spec.origin.x + a as f64 * half_x),
                    (0..2 * rows + 1).map(|b| spec.origin.y + b as f64 * half_y),
                );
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
        let terrain = self.terrain;
        let (columns, rows) = (self.sin_x.len(), self.cos_y.len());
        let cos_y = self.cos_y[b];
        line.clear();
        line.extend(self.sin_x.iter().enumerate().map(|(a, &sin_x)| {
            let base = terrain.base_level + 0.5 * terrain.base_amplitude * (1.0 + sin_x * cos_y);
            base + terrain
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
        }));
    }
}

impl HeightGrid {
    /// The default terrain of the paper's scenario: [`PeakTerrain::paper`] on
    /// [`GridSpec::default`] (100 km x 100 km from (0, 0), 500 x 500 cells of 0.2 km, km), each
    /// cell holding the highest terrain in it ([`CellSampling::Maximum`]). Built once per
    /// process and cloned.
    #[must_use]
    pub fn paper_default() -> HeightGrid {
        static PAPER: OnceLock<HeightGrid> = OnceLock::new();
        PAPER
            .get_or_init(|| {
                let spec = GridSpec::default();
                let heights = PeakTerrain::paper().cell_values(&spec, CellSampling::Maximum);
                HeightGrid::from_trusted(spec, heights)
            })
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
    serde(deny_unknown_fields)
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
}
