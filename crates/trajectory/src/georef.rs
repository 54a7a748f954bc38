//! Scenarios in real coordinates: a top-level `crs` maps every horizontal coordinate of the
//! file into a local conformal frame at load ([`Scenario::localize`]), where planning happens
//! on the DEM resampled once; a [`Georeference`] turns planned points back into WGS84 and into
//! the scenario's own coordinates (`docs/scenario.md`, "Real places").

use std::path::Path;

use nalgebra::{Point2, Point3};
use skyfront_geometry::{
    Crs, CrsTransform, Dem, Extent, HeightGrid, LocalFrame, ReadOptions, Resampling,
};

use crate::error::{Result, TrajectoryError};
use crate::scenario::{PlanningSpace, Scenario, TerrainSource};
use crate::terrain::load_terrain;

/// Where the horizontal extent of the planning space comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SpaceExtent {
    /// `[space] x` and `y` as written (or the paper's defaults). The default.
    #[default]
    Given,
    /// The DEM's extent: a georeferenced scenario file that leaves `[space] x` and `y` out.
    Terrain,
}

/// How the coordinates of a georeferenced scenario map to and from the planning frame.
///
/// Planning-frame points are in the scenario's `unit`, x east and y grid north of the
/// frame's centre; altitudes are unchanged by every mapping (heights in `unit` above the
/// DEM's datum).
#[derive(Debug, Clone)]
pub struct Georeference {
    crs: Crs,
    transform: CrsTransform,
    frame: LocalFrame,
    space: PlanningSpace,
}

impl Georeference {
    /// The scenario's CRS.
    #[must_use]
    pub fn crs(&self) -> Crs {
        self.crs
    }

    /// The planning frame.
    #[must_use]
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }

    /// The planning-frame point of scenario coordinates.
    ///
    /// # Errors
    /// Projection errors of skyfront-geometry (e.g. a latitude out of range).
    pub fn to_local(&self, point: &Point3<f64>) -> Result<Point3<f64>> {
        let g = self.transform.to_wgs84(point.x, point.y)?;
        let p = self.frame.from_wgs84(g.x, g.y)?;
        Ok(Point3::new(p.x, p.y, point.z))
    }

    /// [`Georeference::to_local`], with a point that comes back within the round trip's
    /// rounding (1e-9 of the space's width or height) outside the planning space put on its
    /// edge: a node planned on the edge and written in the scenario's coordinates (`front.csv`)
    /// then maps back onto the terrain, not an ulp beyond it.
    ///
    /// # Errors
    /// As [`Georeference::to_local`].
    pub fn to_local_in_space(&self, point: &Point3<f64>) -> Result<Point3<f64>> {
        let mut p = self.to_local(point)?;
        let snap = |v: &mut f64, [low, high]: [f64; 2]| {
            let slack = 1e-9 * (high - low).abs();
            if *v < low && *v >= low - slack {
                *v = low;
            } else if *v > high && *v <= high + slack {
                *v = high;
            }
        };
        snap(&mut p.x, self.space.x);
        snap(&mut p.y, self.space.y);
        Ok(p)
    }

    /// The WGS84 longitude, latitude (degrees) and altitude of a planning-frame point.
    ///
    /// # Errors
    /// Projection errors of skyfront-geometry (not expected inside the planning space).
    pub fn to_wgs84(&self, point: &Point3<f64>) -> Result<Point3<f64>> {
        let g = self.frame.to_wgs84(point.x, point.y)?;
        Ok(Point3::new(g.x, g.y, point.z))
    }

    /// The scenario coordinates (in its CRS) of a planning-frame point.
    ///
    /// # Errors
    /// As [`Georeference::to_wgs84`].
    pub fn to_scenario(&self, point: &Point3<f64>) -> Result<Point3<f64>> {
        let g = self.frame.to_wgs84(point.x, point.y)?;
        let p = self.transform.from_wgs84(g.x, g.y)?;
        Ok(Point3::new(p.x, p.y, point.z))
    }

    /// The largest relative length error of the frame over the planning space
    /// ([`LocalFrame::scale_error_at`] at its farthest east or west edge).
    #[must_use]
    pub fn max_scale_error(&self) -> f64 {
        let reach = self.space.x[0].abs().max(self.space.x[1].abs());
        self.frame.scale_error_at(reach)
    }
}

/// A scenario mapped into its planning frame, with its terrain.
///
/// For a planar scenario (no `crs`) the scenario is unchanged, the terrain is
/// [`load_terrain`]'s and there is no georeference.
#[derive(Debug, Clone)]
pub struct LocalScenario {
    /// The planar scenario in the planning frame: no `crs`, every coordinate in `unit`, and
    /// for a georeferenced one the terrain as [`TerrainSource::Resampled`] (a reference to the
    /// DEM file with its digest and the resampling, so that the scenario and the file give
    /// the same problem; not a copy of every height).
    pub scenario: Scenario,
    /// The terrain in the planning frame, in `unit`.
    pub terrain: HeightGrid,
    /// How the original coordinates map to the frame (`None` for a planar scenario).
    pub georeference: Option<Georeference>,
}

/// Points per edge when the space's boundary is followed into the frame.
const EDGE_POINTS: usize = 64;

impl Scenario {
    /// Maps the scenario into its planning frame (see [`LocalScenario`]).
    ///
    /// With a `crs`: the terrain must be a DEM file (`source = "file"`) whose CRS is known
    /// (GeoKeys, a `.prj` sidecar or `terrain.crs`); the frame is the transverse Mercator
    /// centred on the planning space (the DEM's extent when `[space] x` and `y` are left
    /// out); the space becomes the largest frame-aligned rectangle inside it; the DEM is
    /// resampled once into the frame at its own cell size (the cell maximum for the cell
    /// lookup, bilinear for the bilinear lookup).
    ///
    /// # Errors
    /// [`Scenario::validate`]'s errors; [`TrajectoryError::InvalidOption`] for a crs scenario
    /// without a DEM file or a DEM without a CRS; [`TrajectoryError::InvalidCoordinate`] for a
    /// latitude out of range; [`TrajectoryError::OutsideDem`] for a point or a corner of the
    /// space outside the DEM; [`TrajectoryError::PointOutsideSpace`]; the DEM's errors.
    pub fn localize(&self) -> Result<LocalScenario> {
        self.validate()?;
        let Some(crs) = self.crs else {
            return Ok(LocalScenario {
                scenario: self.clone(),
                terrain: load_terrain(self)?,
                georeference: None,
            });
        };
        let TerrainSource::File {
            lookup,
            path,
            unit: dem_unit,
            no_data,
            crs: dem_crs,
        } = &self.terrain
        else {
            return Err(invalid_option(
                "terrain.source",
                "a scenario with a crs plans over a georeferenced dem: use source = \"file\"",
            ));
        };
        let file = self.dem_file(path)?;
        // The file's digest, for the planar scenario's reference to it (read before the DEM:
        // a file changed in between is then refused by whoever loads the reference). Its
        // errors name the field, as a planar scenario's do.
        let in_field = |error| TrajectoryError::TerrainFile { error };
        let digest = Dem::digest(&file).map_err(in_field)?;
        let given_crs = *dem_crs;
        let dem =
            Dem::load(&file, &ReadOptions::new(*dem_unit, *no_data), *dem_crs).map_err(in_field)?;
        let Some(dem_crs) = dem.crs() else {
            return Err(invalid_option(
                "terrain.crs",
                &format!(
                    "the dem {} states no crs (no geokeys or .prj sidecar): give terrain.crs",
                    file.display()
                ),
            ));
        };
        let scenario_transform = CrsTransform::new(crs)?;
        let dem_transform = CrsTransform::new(dem_crs)?;
        let dem_extent = dem.extent();
        // Planning across the antimeridian is refused in those words (issue 26).
        let geometry_error = |source| TrajectoryError::InvalidCoordinate {
            field: "terrain.path".to_owned(),
            source,
        };
        if dem_crs.is_geographic() {
            skyfront_geometry::check_no_antimeridian(
                "the dem's extent",
                dem_extent.x_min,
                dem_extent.x_max,
            )
            .map_err(geometry_error)?;
        }
        if crs.is_geographic() && self.space_extent == SpaceExtent::Given {
            skyfront_geometry::check_no_antimeridian(
                "the planning space",
                self.space.x[0],
                self.space.x[1],
            )
            .map_err(|source| TrajectoryError::InvalidCoordinate {
                field: "space.x".to_owned(),
                source,
            })?;
        }
        // The region in WGS84, as edge points: the space box or the DEM's extent.
        let (region, region_transform) = match self.space_extent {
            SpaceExtent::Terrain => (dem_extent, &dem_transform),
            SpaceExtent::Given => {
                let [x_min, x_max] = self.space.x;
                let [y_min, y_max] = self.space.y;
                (
                    Extent {
                        x_min,
                        x_max,
                        y_min,
                        y_max,
                    },
                    &scenario_transform,
                )
            }
        };
        let to_wgs84 = |field: &str, transform: &CrsTransform, p: Point2<f64>| {
            transform
                .to_wgs84(p.x, p.y)
                .map_err(|source| TrajectoryError::InvalidCoordinate {
                    field: field.to_owned(),
                    source,
                })
        };
        let centre = to_wgs84("space", region_transform, region.centre())?;
        let frame = LocalFrame::new(centre.x, centre.y, self.unit).map_err(|source| {
            TrajectoryError::InvalidCoordinate {
                field: "space".to_owned(),
                source,
            }
        })?;
        let context = Context {
            file: &file,
            dem_transform: &dem_transform,
            dem_extent,
        };
        // The largest frame-aligned rectangle inside the region's image.
        let mut bounds = [
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
        ];
        for (side, edge) in edges(&region).into_iter().enumerate() {
            for p in edge {
                let g = to_wgs84("space", region_transform, p)?;
                if self.space_extent == SpaceExtent::Given {
                    context.check_inside("space", p, g)?;
                }
                let local = frame.from_wgs84(g.x, g.y)?;
                match side {
                    0 => bounds[0] = bounds[0].max(local.x),
                    1 => bounds[1] = bounds[1].min(local.x),
                    2 => bounds[2] = bounds[2].max(local.y),
                    _ => bounds[3] = bounds[3].min(local.y),
                }
            }
        }
        let local_space = PlanningSpace {
            x: [bounds[0], bounds[1]],
            y: [bounds[2], bounds[3]],
            h: self.space.h,
        };
        let georeference = Georeference {
            crs,
            transform: scenario_transform.clone(),
            frame,
            space: local_space,
        };
        let mut local = self.clone();
        local.crs = None;
        local.space_extent = SpaceExtent::Given;
        local.space = local_space;
        for (field, point) in [("start", &mut local.start), ("target", &mut local.target)] {
            let original = *point;
            let g = to_wgs84(field, &scenario_transform, original.xy())?;
            context.check_inside(field, original.xy(), g)?;
            // A start or target over a no-data cell has no known ground: refuse it rather than
            // plan from the fill (issue 21, "Bad input").
            if dem.grid().no_data_count() > 0
                && let Ok(on_dem) = dem_transform.from_wgs84(g.x, g.y)
                && let Some((column, row)) = dem.grid().cell_of(on_dem.x, on_dem.y)
                && dem.grid().is_no_data(column, row)
            {
                return Err(invalid_option(
                    field,
                    &format!(
                        "({}, {}) lies over a no-data cell of the dem {} (column {column}, row \
                         {row}): no ground height is known there, and the no_data fill would \
                         invent one; put it over the data",
                        original.x,
                        original.y,
                        file.display()
                    ),
                ));
            }
            *point = context.local(field, &georeference, &original)?;
            if !local_space.contains(point) {
                return Err(TrajectoryError::PointOutsideSpace {
                    field,
                    x: original.x,
                    y: original.y,
                    h: original.z,
                });
            }
        }
        if let Some([x, y]) = local.mission.home {
            // The mission's home, like start and target, on the DEM and into the frame.
            let original = Point2::new(x, y);
            let g = to_wgs84("mission.home", &scenario_transform, original)?;
            context.check_inside("mission.home", original, g)?;
            let p = context.local("mission.home", &georeference, &Point3::new(x, y, 0.0))?;
            local.mission.home = Some([p.x, p.y]);
        }
        for (j, t) in local.threats.thunderstorms.iter_mut().enumerate() {
            let field = format!("threats.thunderstorms[{j}].centre");
            let p = Point3::new(t.centre.x, t.centre.y, 0.0);
            t.centre = context.local(&field, &georeference, &p)?.xy();
        }
        for (j, t) in local.threats.clouds.iter_mut().enumerate() {
            let field = format!("threats.clouds[{j}].centre");
            t.centre = context.local(&field, &georeference, &t.centre)?;
        }
        for (j, t) in local.threats.radars.iter_mut().enumerate() {
            let field = format!("threats.radars[{j}].centre");
            t.centre = context.local(&field, &georeference, &t.centre)?;
        }
        local.airspace = crate::airspace::localize(self, &georeference)?;
        let resampling = Resampling::for_lookup(*lookup);
        let terrain = resample(&dem, &file, &georeference.frame, &local_space, resampling)?;
        // The DEM is not needed any more: free it before the problem is built (issue 21,
        // item 7). The planar scenario names the terrain by reference, not by a copy of its
        // heights (a second full raster, and a 16-million-cell grid in front.json).
        drop(dem);
        let centre = georeference.frame.centre();
        local.terrain = TerrainSource::Resampled {
            lookup: *lookup,
            path: path.clone(),
            unit: *dem_unit,
            no_data: *no_data,
            crs: given_crs,
            digest,
            frame_centre: [centre.x, centre.y],
            resampling,
            grid: *terrain.spec(),
        };
        local.validate()?;
        Ok(LocalScenario {
            scenario: local,
            terrain,
            georeference: Some(georeference),
        })
    }
}

/// `dem` resampled into `frame` over the planning space's horizontal extent, at the DEM's
/// own cell size (its smaller side at its centre, in the frame's unit).
fn resample(
    dem: &Dem,
    file: &Path,
    frame: &LocalFrame,
    space: &PlanningSpace,
    method: Resampling,
) -> Result<HeightGrid> {
    let in_file = |source| skyfront_geometry::Error::InFile {
        path: file.to_path_buf(),
        source: Box::new(source),
    };
    let cell_size = dem.cell_size_metres().map_err(in_file)? / frame.unit().metres();
    let region = Extent {
        x_min: space.x[0],
        x_max: space.x[1],
        y_min: space.y[0],
        y_max: space.y[1],
    };
    Ok(dem
        .resample(frame, &region, cell_size, method)
        .map_err(in_file)?)
}

/// The terrain of a scenario whose terrain is [`TerrainSource::Resampled`]: the DEM read
/// again, refused if its digest changed, resampled as [`Scenario::localize`] did, and
/// refused if the grid differs from the recorded one.
///
/// # Errors
/// [`TrajectoryError::TerrainChanged`]; the DEM's errors.
pub(crate) fn load_resampled(scenario: &Scenario) -> Result<HeightGrid> {
    let TerrainSource::Resampled {
        path,
        unit,
        no_data,
        crs,
        digest,
        frame_centre,
        resampling,
        grid,
        ..
    } = &scenario.terrain
    else {
        return Err(invalid_option("terrain.source", "not a resampled terrain"));
    };
    let file = scenario.dem_file(path)?;
    let changed = |what: String| TrajectoryError::TerrainChanged {
        path: file.clone(),
        what,
    };
    let found = Dem::digest(&file).map_err(|error| TrajectoryError::TerrainFile { error })?;
    if found != *digest {
        return Err(changed(format!(
            "its digest is {found}, the scenario records {digest}"
        )));
    }
    let dem = Dem::load(&file, &ReadOptions::new(*unit, *no_data), *crs)
        .map_err(|error| TrajectoryError::TerrainFile { error })?;
    let frame =
        LocalFrame::new(frame_centre[0], frame_centre[1], scenario.unit).map_err(|source| {
            TrajectoryError::InvalidCoordinate {
                field: "terrain.frame_centre".to_owned(),
                source,
            }
        })?;
    let terrain = resample(&dem, &file, &frame, &scenario.space, *resampling)?;
    if terrain.spec() != grid {
        return Err(changed(format!(
            "it resamples to {} x {} cells of {} x {} from ({}, {}), the scenario records {} x \
             {} cells of {} x {} from ({}, {})",
            terrain.spec().columns,
            terrain.spec().rows,
            terrain.spec().cell_size_x,
            terrain.spec().cell_size_y,
            terrain.spec().origin.x,
            terrain.spec().origin.y,
            grid.columns,
            grid.rows,
            grid.cell_size_x,
            grid.cell_size_y,
            grid.origin.x,
            grid.origin.y,
        )));
    }
    Ok(terrain)
}

/// What the point checks of [`Scenario::localize`] need.
struct Context<'a> {
    file: &'a Path,
    dem_transform: &'a CrsTransform,
    dem_extent: Extent,
}

impl Context<'_> {
    /// `point` (scenario coordinates, WGS84 `g`) must lie on the DEM.
    fn check_inside(&self, field: &str, point: Point2<f64>, g: Point2<f64>) -> Result<()> {
        let outside = || {
            let e = &self.dem_extent;
            TrajectoryError::OutsideDem {
                field: field.to_owned(),
                file: self.file.to_path_buf(),
                x: point.x,
                y: point.y,
                extent: format!(
                    "[{}, {}] x [{}, {}] in {}",
                    e.x_min,
                    e.x_max,
                    e.y_min,
                    e.y_max,
                    self.dem_transform.crs()
                ),
            }
        };
        let on_dem = self
            .dem_transform
            .from_wgs84(g.x, g.y)
            .map_err(|_| outside())?;
        // Edge points of a space equal to the DEM's extent may round a little outside.
        let e = &self.dem_extent;
        let slack = 1e-9 * (e.x_max - e.x_min).abs().max((e.y_max - e.y_min).abs());
        let inside = on_dem.x >= e.x_min - slack
            && on_dem.x <= e.x_max + slack
            && on_dem.y >= e.y_min - slack
            && on_dem.y <= e.y_max + slack;
        if inside { Ok(()) } else { Err(outside()) }
    }

    /// The planning-frame point of scenario coordinates, errors naming the field.
    fn local(
        &self,
        field: &str,
        georeference: &Georeference,
        point: &Point3<f64>,
    ) -> Result<Point3<f64>> {
        georeference.to_local(point).map_err(|e| match e {
            TrajectoryError::Geometry(source) => TrajectoryError::InvalidCoordinate {
                field: field.to_owned(),
                source,
            },
            other => other,
        })
    }
}

/// Points along the west, east, south and north edges of an extent.
fn edges(extent: &Extent) -> [Vec<Point2<f64>>; 4] {
    let along = |a: f64, b: f64| {
        (0..=EDGE_POINTS)
            .map(move |k| a + (b - a) * k as f64 / EDGE_POINTS as f64)
            .collect::<Vec<_>>()
    };
    let ys = along(extent.y_min, extent.y_max);
    let xs = along(extent.x_min, extent.x_max);
    [
        ys.iter().map(|&y| Point2::new(extent.x_min, y)).collect(),
        ys.iter().map(|&y| Point2::new(extent.x_max, y)).collect(),
        xs.iter().map(|&x| Point2::new(x, extent.y_min)).collect(),
        xs.iter().map(|&x| Point2::new(x, extent.y_max)).collect(),
    ]
}

fn invalid_option(field: &str, reason: &str) -> TrajectoryError {
    TrajectoryError::InvalidOption {
        field: field.to_owned(),
        reason: reason.to_owned(),
    }
}

/// Whether a parsed scenario file gave `[space] x` and `y`, for [`SpaceExtent`]: `fields`
/// lists the keys of its `space` table (`None`: no table).
///
/// # Errors
/// [`TrajectoryError::InvalidOption`] when only one of `x` and `y` is given in a
/// georeferenced scenario.
pub(crate) fn space_extent_of(has_crs: bool, has_x: bool, has_y: bool) -> Result<SpaceExtent> {
    match (has_crs, has_x, has_y) {
        (true, false, false) => Ok(SpaceExtent::Terrain),
        (true, true, false) | (true, false, true) => Err(invalid_option(
            "space",
            "give both x and y, or neither to plan over the dem's extent",
        )),
        _ => Ok(SpaceExtent::Given),
    }
}
