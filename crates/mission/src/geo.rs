//! Where the points of a plan sit on the Earth: WGS84 longitude, latitude and altitude for the
//! GeoJSON and the QGroundControl missions.
//!
//! Two ways place a scenario on the globe ([`Placement::of`]):
//!
//! - A scenario with a `crs` (`docs/scenario.md`, "Real places") is planned in a local
//!   transverse Mercator frame; its [`Georeference`] maps each planning-frame point back to
//!   WGS84. Altitudes are the scenario's heights (above the DEM's vertical datum, for SRTM,
//!   Copernicus and national grids mean sea level) converted to metres.
//! - A planar scenario with `[plan] geographic_origin` (the older way, still supported) is read
//!   in the same kind of frame: a transverse Mercator projection on the WGS84 ellipsoid
//!   centred on the origin (the WGS84 position of the planar point (0, 0)), x east and y north
//!   in the scenario's unit; heights are metres above the origin's altitude (AMSL). The
//!   projection is conformal and exact on the central meridian; lengths in the plane are true
//!   to `x^2 / (2 R^2)` (1.2e-4 at 100 km east or west of the origin, the paper's square from
//!   an origin at its south-west corner).
//!
//! A planar scenario with neither has no place on the Earth: no GeoJSON and no mission file
//! is written for it ([`crate::output_files`]).

use skyfront_geometry::{LengthUnit, LocalFrame, Point3};
use skyfront_trajectory::{GeographicOrigin, Georeference};

use crate::error::Result;
use crate::result::PlanResult;

/// How the planning-frame points of a result map to WGS84.
#[derive(Debug, Clone)]
pub enum Placement<'a> {
    /// A scenario with a `crs`.
    Georeferenced {
        /// The georeference of the planning frame.
        georeference: &'a Georeference,
        /// Metres in one unit of the scenario.
        metres_per_unit: f64,
    },
    /// A planar scenario with a `[plan] geographic_origin`.
    Origin {
        /// The transverse Mercator frame centred on the origin, in metres.
        frame: Box<LocalFrame>,
        /// Altitude above mean sea level of the planar height 0, metres.
        altitude: f64,
        /// Metres in one unit of the scenario.
        metres_per_unit: f64,
    },
}

impl<'a> Placement<'a> {
    /// The placement of a result: its georeference, else its geographic origin, else `None`.
    ///
    /// # Errors
    /// [`crate::MissionError::Geometry`] for an origin the projection cannot centre on (not
    /// expected after the scenario's validation).
    pub fn of(result: &'a PlanResult) -> Result<Option<Self>> {
        let metres_per_unit = result.map.metres_per_unit;
        if let Some(georeference) = &result.georeference {
            return Ok(Some(Placement::Georeferenced {
                georeference,
                metres_per_unit,
            }));
        }
        result
            .geographic_origin
            .as_ref()
            .map(|origin| Placement::origin(origin, metres_per_unit))
            .transpose()
    }

    /// The placement of a planar scenario anchored at `origin`.
    ///
    /// # Errors
    /// As [`Placement::of`].
    pub fn origin(origin: &GeographicOrigin, metres_per_unit: f64) -> Result<Self> {
        Ok(Placement::Origin {
            frame: Box::new(LocalFrame::new(
                origin.longitude,
                origin.latitude,
                LengthUnit::Metre,
            )?),
            altitude: origin.altitude,
            metres_per_unit,
        })
    }

    /// Metres in one unit of the scenario.
    #[must_use]
    pub fn metres_per_unit(&self) -> f64 {
        match self {
            Placement::Georeferenced {
                metres_per_unit, ..
            }
            | Placement::Origin {
                metres_per_unit, ..
            } => *metres_per_unit,
        }
    }

    /// A planning-frame point (x, y, h in the scenario's unit) as (longitude, latitude in
    /// degrees, altitude in metres).
    ///
    /// # Errors
    /// The projection's errors (a non-finite point).
    pub fn to_wgs84(&self, [x, y, h]: [f64; 3]) -> Result<[f64; 3]> {
        match self {
            Placement::Georeferenced {
                georeference,
                metres_per_unit,
            } => {
                let g = georeference.to_wgs84(&Point3::new(x, y, h))?;
                Ok([g.x, g.y, g.z * metres_per_unit])
            }
            Placement::Origin {
                frame,
                altitude,
                metres_per_unit,
            } => {
                let g = frame.to_wgs84(x * metres_per_unit, y * metres_per_unit)?;
                Ok([g.x, g.y, altitude + h * metres_per_unit])
            }
        }
    }
}

/// A planar point (x, y, h in a unit of `metres_per_unit` metres, 1000 for km) of a scenario
/// anchored at `origin` as (longitude, latitude in degrees, altitude above mean sea level in
/// metres): [`Placement::origin`] then [`Placement::to_wgs84`].
///
/// # Errors
/// As [`Placement::to_wgs84`].
pub fn to_wgs84(
    origin: &GeographicOrigin,
    point: [f64; 3],
    metres_per_unit: f64,
) -> Result<[f64; 3]> {
    Placement::origin(origin, metres_per_unit)?.to_wgs84(point)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origin(latitude: f64, longitude: f64) -> GeographicOrigin {
        GeographicOrigin {
            latitude,
            longitude,
            altitude: 100.0,
        }
    }

    #[test]
    fn one_degree_of_latitude_at_the_equator_is_110_574_km() {
        // Published length of one degree of latitude on WGS84 at the equator: 110.574 km
        // (on the central meridian the projection's northing is the meridian arc).
        let [_, latitude, _] = to_wgs84(&origin(0.0, 0.0), [0.0, 110.574, 0.0], 1000.0).unwrap();
        assert!((latitude - 1.0).abs() < 1e-4, "{latitude}");
    }

    #[test]
    fn a_point_east_of_the_origin_matches_pyproj() {
        // pyproj 3 (PROJ), "+proj=tmerc +lat_0=45 +lon_0=10 +k_0=1 +ellps=WGS84", inverse of
        // (78847 m, 0 m): 10.999925862125613, 44.99562239824516 (pyproj 3.7, PROJ 9). One
        // degree of longitude along the parallel at 45 degrees is 78.847 km; the projection's
        // x axis leaves the parallel, hence 4.4e-3 degrees (487 m) south of it.
        let [longitude, latitude, _] =
            to_wgs84(&origin(45.0, 10.0), [78.847, 0.0, 0.0], 1000.0).unwrap();
        assert!((longitude - PYPROJ_EAST[0]).abs() < 1e-9, "{longitude}");
        assert!((latitude - PYPROJ_EAST[1]).abs() < 1e-9, "{latitude}");
    }

    /// The pyproj value of [`a_point_east_of_the_origin_matches_pyproj`].
    const PYPROJ_EAST: [f64; 2] = [10.999_925_862_125_613, 44.995_622_398_245_16];

    #[test]
    fn heights_become_metres_above_the_origin_altitude() {
        let [.., altitude] = to_wgs84(&origin(30.0, 0.0), [5.0, 5.0, 0.5], 1000.0).unwrap();
        assert!((altitude - 600.0).abs() < 1e-9);
    }

    #[test]
    fn the_origin_maps_to_itself() {
        let [longitude, latitude, _] =
            to_wgs84(&origin(-33.9, 151.2), [0.0, 0.0, 0.0], 1000.0).unwrap();
        assert!((longitude - 151.2).abs() < 1e-12 && (latitude + 33.9).abs() < 1e-12);
    }

    #[test]
    fn polar_and_non_finite_origins_are_rejected() {
        // skyfront-trajectory checks the origin when the scenario is validated.
        assert!(origin(89.5, 0.0).validate().is_err());
        assert!(origin(f64::NAN, 0.0).validate().is_err());
        assert!(origin(10.0, 200.0).validate().is_err());
        assert!(origin(10.0, -20.0).validate().is_ok());
    }
}
