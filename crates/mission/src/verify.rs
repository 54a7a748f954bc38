//! Every written trajectory checked against the terrain as the user gave it, before any file
//! is written.
//!
//! The optimiser checks the minimum altitude on the planning grid (for a scenario with a `crs`,
//! the DEM resampled once into the planning frame) by the scenario's `altitude_check`. This
//! module checks the result again by an independent, dense method on the original terrain:
//! for a `crs` scenario the DEM file itself, in its own CRS (each sample point of the planning
//! frame mapped back through WGS84 into the DEM's coordinates, its height read there with the
//! scenario's lookup); for a planar scenario the scenario's own terrain grid. Each segment is
//! sampled every quarter of a DEM cell (at least at both ends), and the margin of a polyline
//! is the smallest `altitude - terrain height` over the samples, in metres.
//!
//! A trajectory whose margin is below the scenario's `min_altitude` (by more than
//! [`MARGIN_TOLERANCE_M`], a rounding allowance) is never written as a mission file
//! ([`crate::output_files`]); the margins go into `front.csv`, `front.json`, the GeoJSON and
//! the run summary. [`ReferenceTerrain::margin`] checks any polyline of planning-frame points
//! (e.g. take-off and landing legs) the same way.

use rayon::prelude::*;
use skyfront_geometry::{
    CrsTransform, Dem, HeightGrid, HeightLookup, LocalFrame, Point3, ReadOptions,
};
use skyfront_trajectory::scenario::TerrainSource;
use skyfront_trajectory::terrain::load_terrain;
use skyfront_trajectory::{Georeference, Scenario};

use crate::error::{MissionError, Result};
use crate::result::{PlanResult, TerrainVerification};

/// A rounding allowance, metres: a margin at most this far below `min_altitude` still passes
/// (defined with the result it judges, [`crate::result::MARGIN_TOLERANCE_M`]).
pub use crate::result::MARGIN_TOLERANCE_M;

/// Samples per DEM cell along a segment's ground track (a quarter of a cell apart).
pub const SAMPLES_PER_CELL: f64 = 4.0;

/// The smallest margin of a polyline above the terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainMargin {
    /// The smallest `altitude - terrain height` over the samples, metres.
    pub metres: f64,
    /// 0-based index of the segment where it occurs (segment `i` joins points `i`, `i + 1`).
    pub segment: usize,
    /// The sample point where it occurs (planning frame, scenario unit).
    pub point: Point3<f64>,
    /// The number of samples taken.
    pub samples: usize,
}

/// Where the reference heights come from.
#[derive(Debug, Clone)]
enum Source {
    /// The planning grid itself (a planar scenario), in the scenario's unit.
    Planar,
    /// The DEM's own grid: planning frame -> WGS84 -> the DEM's CRS.
    Dem(Box<(LocalFrame, CrsTransform)>),
}

/// The terrain as the user gave it, ready to check polylines of planning-frame points.
#[derive(Debug, Clone)]
pub struct ReferenceTerrain {
    grid: HeightGrid,
    lookup: HeightLookup,
    source: Source,
    /// Metres per scenario unit (planning-frame lengths and trajectory heights).
    metres_per_unit: f64,
    /// Metres per unit of the grid's heights.
    height_metres: f64,
    /// The sampling step along the ground track, in the scenario's unit.
    step: f64,
    /// A line saying what is checked, for the summary and `front.json`.
    description: String,
}

impl ReferenceTerrain {
    /// The reference terrain of `scenario` as the user wrote it (before
    /// [`Scenario::localize`]); `georeference` is the plan's
    /// ([`skyfront_trajectory::TrajectoryProblem::georeference`]) for a scenario with a `crs`.
    ///
    /// # Errors
    /// The terrain's errors (the DEM file read again); [`MissionError::InvalidConfig`]
    /// (`georeference`) when a `crs` scenario comes without its georeference or a DEM file.
    pub fn of_scenario(scenario: &Scenario, georeference: Option<&Georeference>) -> Result<Self> {
        let lookup = scenario.terrain.lookup();
        let metres_per_unit = scenario.unit.metres();
        let Some(crs) = scenario.crs else {
            let grid = load_terrain(scenario)?;
            let spec = *grid.spec();
            let step = spec.cell_size_x.min(spec.cell_size_y) / SAMPLES_PER_CELL;
            let height_metres = grid.unit().metres();
            return Ok(Self {
                description: format!(
                    "the scenario's terrain grid ({} x {} cells)",
                    spec.columns, spec.rows
                ),
                grid,
                lookup,
                source: Source::Planar,
                metres_per_unit,
                height_metres,
                step,
            });
        };
        let missing = |reason: &str| MissionError::InvalidConfig {
            field: "georeference",
            reason: reason.to_owned(),
        };
        let georeference = georeference
            .ok_or_else(|| missing(&format!("a scenario in {crs} is verified in its frame")))?;
        let TerrainSource::File {
            path,
            unit,
            no_data,
            crs: dem_crs,
            ..
        } = &scenario.terrain
        else {
            return Err(missing("a scenario with a crs plans over a dem file"));
        };
        let file = scenario.resolve_path(path);
        let dem = Dem::load(&file, &ReadOptions::new(*unit, *no_data), *dem_crs)?;
        let dem_crs = dem.crs().ok_or_else(|| missing("the dem states no crs"))?;
        let transform = CrsTransform::new(dem_crs)?;
        let step = dem.cell_size_metres()? / SAMPLES_PER_CELL / metres_per_unit;
        let grid = dem.into_grid();
        let height_metres = grid.unit().metres();
        Ok(Self {
            description: format!(
                "the dem {} in {dem_crs} ({} x {} cells)",
                file.display(),
                grid.columns(),
                grid.rows()
            ),
            grid,
            lookup,
            source: Source::Dem(Box::new((georeference.frame().clone(), transform))),
            metres_per_unit,
            height_metres,
            step,
        })
    }

    /// The sampling step along a segment's ground track, metres.
    #[must_use]
    pub fn step_metres(&self) -> f64 {
        self.step * self.metres_per_unit
    }

    /// What is checked, e.g. "the dem dem.tif in EPSG:32633 (3601 x 3601 cells)".
    #[must_use]
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The terrain height under a planning-frame point, metres.
    fn height_metres_at(&self, x: f64, y: f64) -> Result<f64> {
        let (sx, sy) = match &self.source {
            Source::Planar => (x, y),
            Source::Dem(projections) => {
                let (frame, transform) = projections.as_ref();
                let g = frame.to_wgs84(x, y)?;
                let s = transform.from_wgs84(g.x, g.y)?;
                (s.x, s.y)
            }
        };
        // A point on the DEM's edge may come back a rounding error outside it.
        let (min, max) = (self.grid.min_corner(), self.grid.max_corner());
        let spec = self.grid.spec();
        let (slack_x, slack_y) = (1e-6 * spec.cell_size_x, 1e-6 * spec.cell_size_y);
        let clamp = |v: f64, low: f64, high: f64, slack: f64| {
            if v < low && v >= low - slack {
                low
            } else if v > high && v <= high + slack {
                high
            } else {
                v
            }
        };
        let (sx, sy) = (
            clamp(sx, min.x, max.x, slack_x),
            clamp(sy, min.y, max.y, slack_y),
        );
        Ok(self.grid.height_at(sx, sy, self.lookup)? * self.height_metres)
    }

    /// The terrain height under a planning-frame point, in the scenario's unit: the DEM file
    /// as the user gave it (for a `crs` scenario), read with the scenario's lookup. Home's
    /// altitude in the missions comes from here ([`crate::flight::ground_homes`]).
    ///
    /// # Errors
    /// A point outside the terrain; projection errors.
    pub fn ground_at(&self, x: f64, y: f64) -> Result<f64> {
        Ok(self.height_metres_at(x, y)? / self.metres_per_unit)
    }

    /// The smallest margin of the polyline `points` (planning frame, scenario unit, at least
    /// one point) above the terrain: every segment sampled every [`Self::step_metres`] of its
    /// ground track, both ends included.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] (`points`) for no point or a non-finite coordinate;
    /// a sample outside the terrain ([`skyfront_geometry::Error::OutsideExtent`], in the
    /// terrain's own coordinates); projection errors.
    pub fn margin(&self, points: &[Point3<f64>]) -> Result<TerrainMargin> {
        let invalid = |reason: &str| MissionError::InvalidConfig {
            field: "points",
            reason: reason.to_owned(),
        };
        let first = points
            .first()
            .ok_or_else(|| invalid("no point to verify"))?;
        if points.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(invalid("a point has a non-finite coordinate"));
        }
        let mut lowest = TerrainMargin {
            metres: first.z * self.metres_per_unit - self.height_metres_at(first.x, first.y)?,
            segment: 0,
            point: *first,
            samples: 1,
        };
        for (segment, pair) in points.windows(2).enumerate() {
            let (a, b) = (pair[0], pair[1]);
            let ground = (b.x - a.x).hypot(b.y - a.y);
            let parts = (ground / self.step).ceil().max(1.0);
            // Bounded by the planning space over the step (a quarter cell): far below usize.
            let parts = parts.min(1e9) as usize;
            for k in 1..=parts {
                let p = if k == parts {
                    b
                } else {
                    a + (b - a) * (k as f64 / parts as f64)
                };
                let metres = p.z * self.metres_per_unit - self.height_metres_at(p.x, p.y)?;
                lowest.samples += 1;
                if metres < lowest.metres {
                    lowest.metres = metres;
                    lowest.segment = segment;
                    lowest.point = p;
                }
            }
        }
        Ok(lowest)
    }
}

/// Verifies every trajectory of `result`'s front against the terrain of `scenario` as the user
/// gave it (the scenario passed to [`crate::plan`], before localisation), in parallel on the
/// current rayon pool (each trajectory on its own, so the result does not depend on the thread
/// count).
///
/// # Errors
/// As [`ReferenceTerrain::of_scenario`]; [`MissionError::Verification`] naming the trajectory
/// whose check failed.
pub fn verify_front(scenario: &Scenario, result: &PlanResult) -> Result<TerrainVerification> {
    let reference = ReferenceTerrain::of_scenario(scenario, result.georeference.as_ref())?;
    verify_front_with(&reference, scenario, result)
}

/// The last step of a plan, after [`crate::build::result`]: every trajectory verified
/// ([`verify_front`], into `result.verification`) and, unless the scenario gives
/// `mission.home_altitude`, each flyable mission's home put on the ground of the DEM as the
/// user gave it ([`crate::flight::ground_homes`]); the terrain is read once for both. A
/// result rebuilt from its parts (an unpickled one, say) goes through here too, so that its
/// files are the plan's.
///
/// # Errors
/// As [`verify_front`] and [`crate::flight::ground_homes`].
pub fn verify_and_ground(scenario: &Scenario, result: &mut PlanResult) -> Result<()> {
    let reference = ReferenceTerrain::of_scenario(scenario, result.georeference.as_ref())?;
    result.verification = Some(verify_front_with(&reference, scenario, result)?);
    // Home on the ground of the DEM as given, not of the resampled planning grid (which holds
    // each cell's highest DEM height: a home above the real ground would fly a relative-frame
    // mission lower than the route checked).
    if scenario.mission.home_altitude.is_none() {
        crate::flight::ground_homes(&mut result.flights, |x, y| reference.ground_at(x, y))?;
    }
    Ok(())
}

/// [`verify_front`] against a [`ReferenceTerrain`] already read.
///
/// # Errors
/// [`MissionError::Verification`] naming the trajectory whose check failed.
pub fn verify_front_with(
    reference: &ReferenceTerrain,
    scenario: &Scenario,
    result: &PlanResult,
) -> Result<TerrainVerification> {
    let margins = result
        .front
        .par_iter()
        .enumerate()
        .map(|(index, trajectory)| {
            let points: Vec<Point3<f64>> = trajectory
                .waypoints
                .iter()
                .map(|&[x, y, h]| Point3::new(x, y, h))
                .collect();
            reference
                .margin(&points)
                .map(|m| m.metres)
                .map_err(|source| MissionError::Verification {
                    index,
                    source: Box::new(source),
                })
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok(TerrainVerification {
        altitude_check: scenario.sampling.altitude_check.name().to_owned(),
        required_m: scenario.uav.min_altitude * scenario.unit.metres(),
        step_m: reference.step_metres(),
        reference: reference.description().to_owned(),
        margins_m: margins,
    })
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use skyfront_geometry::{GridSpec, LengthUnit, Point2};
    use skyfront_trajectory::GeographicOrigin;
    use skyfront_trajectory::scenario::AltitudeCheck;

    use super::*;
    use crate::{PlanConfig, output_files, plan};

    /// A planar scenario placed on the Earth (so it gets mission files) over `heights` on a
    /// `n x n` grid of 1 km cells covering the paper's space.
    fn placed(n: usize, heights: Vec<f64>, check: AltitudeCheck) -> Scenario {
        let mut scenario = Scenario::paper();
        scenario.nodes = 4;
        scenario.sampling.altitude_check = check;
        scenario.terrain = TerrainSource::Inline {
            lookup: HeightLookup::Cell,
            grid: GridSpec {
                columns: n,
                rows: n,
                origin: Point2::new(0.0, 0.0),
                cell_size_x: 100.0 / n as f64,
                cell_size_y: 100.0 / n as f64,
                unit: LengthUnit::Kilometre,
            },
            heights,
        };
        scenario.plan.geographic_origin = Some(GeographicOrigin {
            latitude: 47.0,
            longitude: 8.0,
            altitude: 400.0,
        });
        scenario
    }

    #[test]
    fn the_margin_is_the_lowest_sample_above_the_terrain() {
        let mut heights = vec![0.1; 100];
        heights[5 * 10 + 5] = 0.8;
        let scenario = placed(10, heights, AltitudeCheck::Exact);
        let reference = ReferenceTerrain::of_scenario(&scenario, None).unwrap();
        assert_eq!(reference.step_metres(), 2500.0);
        let line = [Point3::new(0.5, 55.0, 1.0), Point3::new(99.5, 55.0, 1.0)];
        let margin = reference.margin(&line).unwrap();
        // Over the 0.8 km cell at 1 km: 200 m; 99 km every 2.5 km: 40 parts, 41 samples.
        assert!((margin.metres - 200.0).abs() < 1e-9, "{margin:?}");
        assert_eq!(margin.samples, 41);
        assert!((50.0..60.0).contains(&margin.point.x));
        // A single point is its own margin; no point is an error.
        let one = reference.margin(&line[..1]).unwrap();
        assert!((one.metres - 900.0).abs() < 1e-9);
        assert!(reference.margin(&[]).is_err());
        assert!(
            reference
                .margin(&[Point3::new(f64::NAN, 0.0, 1.0)])
                .is_err()
        );
    }

    /// A 1 km wide wall of 1.5 km across the whole space (the cells on the anti-diagonal):
    /// every trajectory crosses it, and the paper's sampled check, 10 parts of segments of
    /// tens of km, mostly steps over it.
    fn wall() -> Vec<f64> {
        (0..100 * 100)
            .map(|k| if k % 100 + k / 100 == 99 { 1.5 } else { 0.0 })
            .collect()
    }

    #[test]
    fn a_trajectory_below_min_altitude_gets_no_mission_file() {
        let config = PlanConfig {
            population: 20,
            generations: 6,
            seed: 3,
            threads: Some(1),
            ..PlanConfig::default()
        };
        let sampled = placed(100, wall(), AltitudeCheck::Sampled);
        let result = plan(&sampled, &config, |_| ControlFlow::Continue(())).unwrap();
        let verification = result.verification.as_ref().unwrap();
        assert_eq!(verification.altitude_check, "sampled");
        assert_eq!(verification.required_m, 50.0);
        assert_eq!(verification.margins_m.len(), result.front.len());
        let refused = result.refused_missions();
        assert!(!refused.is_empty(), "{:?}", verification.margins_m);
        let names: Vec<String> = output_files(&result)
            .unwrap()
            .into_iter()
            .map(|f| f.name)
            .collect();
        for (label, index, margin) in &refused {
            assert!(
                margin.is_some_and(|m| m < 50.0),
                "{label} {index} {margin:?}"
            );
            assert!(
                !names.contains(&format!("mission_{label}.plan")),
                "{names:?}"
            );
        }
        for choice in &result.choices {
            if let Some(index) = choice.index {
                let written = names.contains(&format!("mission_{}.plan", choice.label));
                // A verified trajectory whose flight is refused (take-off or landing) gets
                // no file either.
                let flies = crate::qgc::flight_of(&result, index).is_ok();
                assert_eq!(
                    written,
                    result.is_flyable(index) && flies,
                    "{}",
                    choice.label
                );
            }
        }
        // The same plan with the exact check: every trajectory clears the wall by h_min.
        let exact = placed(100, wall(), AltitudeCheck::Exact);
        let result = plan(&exact, &config, |_| ControlFlow::Continue(())).unwrap();
        let verification = result.verification.as_ref().unwrap();
        assert!(
            (0..result.front.len()).all(|i| verification.passes(i)),
            "{:?}",
            verification.margins_m
        );
        assert!(result.refused_missions().is_empty());
    }
}
