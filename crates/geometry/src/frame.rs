//! The local metric frame that georeferenced planning happens in.
//!
//! A transverse Mercator projection of the WGS84 ellipsoid, centred on the planning space:
//! central meridian and latitude of origin at the centre, scale factor 1 there, no false
//! easting or northing, so the centre is (0, 0) and x points east, y to grid north. It is
//! conformal (angles are kept, so turning and climb angles mean what they say) and its point
//! scale is `k = 1 + x^2 / (2 R^2) + O(x^4)` with `x` the distance from the central meridian:
//! lengths are too long by at most 3.1e-5 relative within 50 km of it (a 100 km wide space)
//! and by 1e-4 at 90 km. Lines of constant y are not parallels; grid north differs from true
//! north by the meridian convergence (about `dlon sin(lat)`).
//!
//! The projection is `proj4rs`'s `tmerc` (the exact Poder/Engsager algorithm, PROJ's
//! default); `docs/geometry.md` records its cross-check against pyproj.

use nalgebra::Point2;
use proj4rs::proj::Proj;

use crate::crs::{check_geographic, proj_of, run_proj, wgs84_proj};
use crate::error::{Error, Result};
use crate::grid::LengthUnit;

/// The mean radius of the Earth used for the distortion estimate, in metres.
const EARTH_RADIUS: f64 = 6_371_008.8;

/// The largest absolute latitude of a [`LocalFrame`]'s centre, degrees (docs/limits.md).
pub const MAX_FRAME_LATITUDE: f64 = 89.0;

/// A local transverse Mercator frame centred on a point, in one [`LengthUnit`].
///
/// ```
/// use skyfront_geometry::{LengthUnit, LocalFrame};
/// let frame = LocalFrame::new(8.5, 46.5, LengthUnit::Kilometre)?;
/// let p = frame.from_wgs84(8.6, 46.55)?;
/// assert!((p.x - 7.67).abs() < 0.01 && (p.y - 5.56).abs() < 0.01);
/// let back = frame.to_wgs84(p.x, p.y)?;
/// assert!((back.x - 8.6).abs() < 1e-12 && (back.y - 46.55).abs() < 1e-12);
/// # Ok::<(), skyfront_geometry::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LocalFrame {
    centre: Point2<f64>,
    unit: LengthUnit,
    metres_per_unit: f64,
    projection: Proj,
    geographic: Proj,
}

impl PartialEq for LocalFrame {
    fn eq(&self, other: &Self) -> bool {
        self.centre == other.centre && self.unit == other.unit
    }
}

impl LocalFrame {
    /// The frame centred on (`longitude`, `latitude`) in degrees, with coordinates in `unit`.
    ///
    /// # Errors
    /// [`Error::GeographicOutOfRange`] for a centre out of range; [`Error::NearPole`] for a
    /// centre within 1 degree of a pole (beyond [`MAX_FRAME_LATITUDE`]: the frame needs a
    /// central meridian); [`Error::Projection`] if it cannot be set up.
    pub fn new(longitude: f64, latitude: f64, unit: LengthUnit) -> Result<Self> {
        check_geographic(longitude, latitude)?;
        if latitude.abs() > MAX_FRAME_LATITUDE {
            return Err(Error::NearPole {
                longitude,
                latitude,
                limit: MAX_FRAME_LATITUDE,
            });
        }
        let projection = proj_of(&format!(
            "+proj=tmerc +lat_0={latitude:?} +lon_0={longitude:?} +k_0=1 +x_0=0 +y_0=0 \
             +ellps=WGS84 +units=m +no_defs"
        ))?;
        Ok(Self {
            centre: Point2::new(longitude, latitude),
            unit,
            metres_per_unit: unit.metres(),
            projection,
            geographic: wgs84_proj()?,
        })
    }

    /// The centre (longitude, latitude) in degrees: the frame's origin.
    #[must_use]
    pub fn centre(&self) -> Point2<f64> {
        self.centre
    }

    /// The unit of the frame's coordinates.
    #[must_use]
    pub fn unit(&self) -> LengthUnit {
        self.unit
    }

    /// The frame coordinates of a WGS84 longitude/latitude (degrees).
    ///
    /// # Errors
    /// [`Error::GeographicOutOfRange`], [`Error::Projection`].
    pub fn from_wgs84(&self, longitude: f64, latitude: f64) -> Result<Point2<f64>> {
        check_geographic(longitude, latitude)?;
        let (x, y) = run_proj(
            &self.geographic,
            &self.projection,
            longitude.to_radians(),
            latitude.to_radians(),
        )?;
        Ok(Point2::new(
            x / self.metres_per_unit,
            y / self.metres_per_unit,
        ))
    }

    /// The WGS84 longitude/latitude (degrees) of frame coordinates.
    ///
    /// # Errors
    /// [`Error::NonFiniteCoordinate`], [`Error::Projection`].
    pub fn to_wgs84(&self, x: f64, y: f64) -> Result<Point2<f64>> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(Error::NonFiniteCoordinate { x, y });
        }
        let (lambda, phi) = run_proj(
            &self.projection,
            &self.geographic,
            x * self.metres_per_unit,
            y * self.metres_per_unit,
        )?;
        Ok(Point2::new(lambda.to_degrees(), phi.to_degrees()))
    }

    /// The relative length error `k - 1` of the projection at frame abscissa `x` (in the
    /// frame's unit), to leading order `x^2 / (2 R^2)`: the largest over a space is at its
    /// east or west edge.
    #[must_use]
    pub fn scale_error_at(&self, x: f64) -> f64 {
        let metres = x * self.metres_per_unit;
        metres * metres / (2.0 * EARTH_RADIUS * EARTH_RADIUS)
    }
}
