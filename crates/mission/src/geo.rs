//! From the scenario's planar kilometres to WGS84 latitude and longitude.
//!
//! The paper plans on a flat 100 x 100 km square. When a scenario gives a geographic origin
//! (the WGS84 position of the planar point (0, 0)), the planar coordinates are read as
//! distances on the WGS84 ellipsoid: `y` is the distance north along the meridian of the
//! origin, `x` the distance east along the parallel of the point itself. So
//!
//! - latitude  = lat0 + y / M(lat0),
//! - longitude = lon0 + x / (N(lat) cos(lat)),
//!
//! with M and N the meridian and prime-vertical radii of curvature of WGS84. Taking the cosine
//! at the point's own latitude (not the origin's) keeps east distances exact at every latitude;
//! M is taken at the origin, which over one degree of latitude (111 km) errs by less than 0.03 %.
//! Heights: the planar height 0 is the origin's altitude above mean sea level.

use skyfront_trajectory::GeographicOrigin;

/// WGS84 semi-major axis (m).
const WGS84_SEMI_MAJOR_AXIS: f64 = 6_378_137.0;
/// WGS84 flattening.
const WGS84_FLATTENING: f64 = 1.0 / 298.257_223_563;

fn eccentricity_squared() -> f64 {
    WGS84_FLATTENING * (2.0 - WGS84_FLATTENING)
}

/// Meridian radius of curvature M at `latitude` (radians), metres.
fn meridian_radius(latitude: f64) -> f64 {
    let e2 = eccentricity_squared();
    let s = latitude.sin();
    WGS84_SEMI_MAJOR_AXIS * (1.0 - e2) / (1.0 - e2 * s * s).powf(1.5)
}

/// Prime-vertical radius of curvature N at `latitude` (radians), metres.
fn prime_vertical_radius(latitude: f64) -> f64 {
    let e2 = eccentricity_squared();
    let s = latitude.sin();
    WGS84_SEMI_MAJOR_AXIS / (1.0 - e2 * s * s).sqrt()
}

/// A planar point (x, y, h in a unit of `metres_per_unit` metres, 1000 for km) as (longitude,
/// latitude in degrees, altitude above mean sea level in metres).
pub fn to_wgs84(origin: &GeographicOrigin, point: [f64; 3], metres_per_unit: f64) -> [f64; 3] {
    let [x, y, h] = point.map(|v| v * metres_per_unit);
    let latitude0 = origin.latitude.to_radians();
    let latitude = latitude0 + y / meridian_radius(latitude0);
    let longitude =
        origin.longitude.to_radians() + x / (prime_vertical_radius(latitude) * latitude.cos());
    [
        longitude.to_degrees(),
        latitude.to_degrees(),
        origin.altitude + h,
    ]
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
        // Published length of one degree of latitude on WGS84 at the equator: 110.574 km.
        let [_, latitude, _] = to_wgs84(&origin(0.0, 0.0), [0.0, 110.574, 0.0], 1000.0);
        assert!((latitude - 1.0).abs() < 1e-4, "{latitude}");
    }

    #[test]
    fn one_degree_of_longitude_at_45_degrees_is_78_847_km() {
        // Published length of one degree of longitude on WGS84 at 45 degrees: 78.847 km.
        let [longitude, latitude, _] = to_wgs84(&origin(45.0, 10.0), [78.847, 0.0, 0.0], 1000.0);
        assert!((longitude - 11.0).abs() < 1e-4, "{longitude}");
        assert!((latitude - 45.0).abs() < 1e-12);
    }

    #[test]
    fn heights_become_metres_above_the_origin_altitude() {
        let [.., altitude] = to_wgs84(&origin(30.0, 0.0), [5.0, 5.0, 0.5], 1000.0);
        assert!((altitude - 600.0).abs() < 1e-9);
    }

    #[test]
    fn the_origin_maps_to_itself() {
        let [longitude, latitude, _] = to_wgs84(&origin(-33.9, 151.2), [0.0, 0.0, 0.0], 1000.0);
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
