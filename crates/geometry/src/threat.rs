//! Threat shapes and their distance measures (Sections 3.2.1 and 3.3.3), and the equipartition
//! points of a segment at which the paper evaluates threats.
//!
//! Distance zero: every `distance_to` returns exactly `0.0` on the centre (or axis) and is never
//! negative, NaN or infinite for finite inputs. This crate does not floor it; the threat degree
//! (`K xi / d`, `K (xi / d)^4`) is the trajectory crate's, which floors `d` at a scenario value.

use nalgebra::{Point2, Point3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A threat's geometry: a distance from any point and a containment test for a size.
///
/// Object safe, so heterogeneous threats can sit behind `&dyn ThreatShape`; [`Threat`] is the
/// closed enum a scenario file holds.
pub trait ThreatShape {
    /// The paper's distance `d` from `point` to the threat (never negative; `0.0` at the centre).
    fn distance_to(&self, point: &Point3<f64>) -> f64;

    /// The distance at which a threat of this `size` (radius, or side length for a cube) has its
    /// boundary: the radius for cylinders and point sources, half the side for cubes.
    fn boundary_distance(&self, size: f64) -> f64;

    /// Whether `point` is inside the threat of this `size` (boundary included). A negative or
    /// NaN size contains nothing.
    fn contains(&self, point: &Point3<f64>, size: f64) -> bool {
        self.distance_to(point) <= self.boundary_distance(size)
    }

    /// Distances from the inner equipartition points of the segment `start -> end`
    /// ([`Equipartition::points`], in that order) written into `out`, without allocating.
    ///
    /// # Errors
    /// [`Error::BufferLength`] unless `out.len() == parts.inner_point_count()`.
    fn segment_distances(
        &self,
        start: &Point3<f64>,
        end: &Point3<f64>,
        parts: Equipartition,
        out: &mut [f64],
    ) -> Result<()> {
        let expected = parts.inner_point_count();
        if out.len() != expected {
            return Err(Error::BufferLength {
                expected,
                found: out.len(),
            });
        }
        for (slot, point) in out.iter_mut().zip(parts.points(start, end)) {
            *slot = self.distance_to(&point);
        }
        Ok(())
    }
}

/// A thunderstorm or hail area: an infinite vertical cylinder around a horizontal centre
/// `O_th = (x_th, y_th)` (Section 3.2.1). Its distance is horizontal,
/// `d_th = sqrt((x - x_th)^2 + (y - y_th)^2)` (Section 3.3.3), whatever the altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "CylinderData")
)]
pub struct Cylinder {
    axis: Point2<f64>,
}

/// A fog or cloud area: an axis-aligned cube around `O_cl = (x_cl, y_cl, h_cl)`
/// (Section 3.2.1). Its distance is the infinity norm,
/// `d_cl = max(|x - x_cl|, |y - y_cl|, |h - h_cl|)` (Section 3.3.3), so that a cube of side
/// `xi` has its boundary at `d = xi / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "PointData")
)]
pub struct Cube {
    centre: Point3<f64>,
}

/// A radar: a point source at `(x_rd, y_rd, h_rd)` whose distance is Euclidean in 3-D
/// (Section 3.3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "PointData")
)]
pub struct PointSource {
    centre: Point3<f64>,
}

#[cfg(feature = "serde")]
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderData {
    axis: Point2<f64>,
}

#[cfg(feature = "serde")]
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointData {
    centre: Point3<f64>,
}

#[cfg(feature = "serde")]
impl TryFrom<CylinderData> for Cylinder {
    type Error = Error;
    fn try_from(data: CylinderData) -> Result<Self> {
        Cylinder::new(data.axis)
    }
}

#[cfg(feature = "serde")]
impl TryFrom<PointData> for Cube {
    type Error = Error;
    fn try_from(data: PointData) -> Result<Self> {
        Cube::new(data.centre)
    }
}

#[cfg(feature = "serde")]
impl TryFrom<PointData> for PointSource {
    type Error = Error;
    fn try_from(data: PointData) -> Result<Self> {
        PointSource::new(data.centre)
    }
}

impl Cylinder {
    /// A vertical cylinder around the axis through `axis`.
    ///
    /// # Errors
    /// [`Error::NonFiniteThreat`] for a non-finite coordinate.
    pub fn new(axis: Point2<f64>) -> Result<Self> {
        if axis.iter().all(|c| c.is_finite()) {
            Ok(Cylinder { axis })
        } else {
            Err(Error::NonFiniteThreat { shape: "cylinder" })
        }
    }

    /// The axis's horizontal position.
    #[must_use]
    pub fn axis(&self) -> Point2<f64> {
        self.axis
    }
}

impl Cube {
    /// An axis-aligned cube around `centre`.
    ///
    /// # Errors
    /// [`Error::NonFiniteThreat`] for a non-finite coordinate.
    pub fn new(centre: Point3<f64>) -> Result<Self> {
        if centre.iter().all(|c| c.is_finite()) {
            Ok(Cube { centre })
        } else {
            Err(Error::NonFiniteThreat { shape: "cube" })
        }
    }

    /// The cube's centre.
    #[must_use]
    pub fn centre(&self) -> Point3<f64> {
        self.centre
    }
}

impl PointSource {
    /// A point source at `centre`.
    ///
    /// # Errors
    /// [`Error::NonFiniteThreat`] for a non-finite coordinate.
    pub fn new(centre: Point3<f64>) -> Result<Self> {
        if centre.iter().all(|c| c.is_finite()) {
            Ok(PointSource { centre })
        } else {
            Err(Error::NonFiniteThreat {
                shape: "point source",
            })
        }
    }

    /// The source's position.
    #[must_use]
    pub fn centre(&self) -> Point3<f64> {
        self.centre
    }
}

impl ThreatShape for Cylinder {
    #[inline]
    fn distance_to(&self, point: &Point3<f64>) -> f64 {
        // `sqrt(dx^2 + dy^2)` rather than `hypot`: hypot is a libm call several times slower,
        // and it only guards against overflow or underflow of the squares, which needs
        // coordinates beyond 1e154 or below 1e-154: far from any planning space (km or m).
        // Elsewhere the two agree to within an ulp or two.
        let (dx, dy) = (point.x - self.axis.x, point.y - self.axis.y);
        (dx * dx + dy * dy).sqrt()
    }

    fn boundary_distance(&self, radius: f64) -> f64 {
        radius
    }
}

impl ThreatShape for Cube {
    #[inline]
    fn distance_to(&self, point: &Point3<f64>) -> f64 {
        (point.x - self.centre.x)
            .abs()
            .max((point.y - self.centre.y).abs())
            .max((point.z - self.centre.z).abs())
    }

    fn boundary_distance(&self, side: f64) -> f64 {
        0.5 * side
    }
}

impl ThreatShape for PointSource {
    #[inline]
    fn distance_to(&self, point: &Point3<f64>) -> f64 {
        (point - self.centre).norm()
    }

    fn boundary_distance(&self, radius: f64) -> f64 {
        radius
    }
}

/// The kind of a [`Threat`], with the paper's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum ThreatKind {
    /// Thunderstorm or hail area: [`Cylinder`].
    Cylinder,
    /// Fog or cloud area: [`Cube`].
    Cube,
    /// Radar: [`PointSource`].
    PointSource,
}

/// Any of the paper's threat shapes, as a scenario file holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Threat {
    /// Thunderstorm or hail area.
    Cylinder(Cylinder),
    /// Fog or cloud area.
    Cube(Cube),
    /// Radar.
    PointSource(PointSource),
}

impl Threat {
    /// The shape's kind.
    #[must_use]
    pub fn kind(&self) -> ThreatKind {
        match self {
            Threat::Cylinder(_) => ThreatKind::Cylinder,
            Threat::Cube(_) => ThreatKind::Cube,
            Threat::PointSource(_) => ThreatKind::PointSource,
        }
    }
}

impl ThreatShape for Threat {
    #[inline]
    fn distance_to(&self, point: &Point3<f64>) -> f64 {
        match self {
            Threat::Cylinder(shape) => shape.distance_to(point),
            Threat::Cube(shape) => shape.distance_to(point),
            Threat::PointSource(shape) => shape.distance_to(point),
        }
    }

    fn boundary_distance(&self, size: f64) -> f64 {
        match self {
            Threat::Cylinder(shape) => shape.boundary_distance(size),
            Threat::Cube(shape) => shape.boundary_distance(size),
            Threat::PointSource(shape) => shape.boundary_distance(size),
        }
    }
}

impl From<Cylinder> for Threat {
    fn from(shape: Cylinder) -> Self {
        Threat::Cylinder(shape)
    }
}

impl From<Cube> for Threat {
    fn from(shape: Cube) -> Self {
        Threat::Cube(shape)
    }
}

impl From<PointSource> for Threat {
    fn from(shape: PointSource) -> Self {
        Threat::PointSource(shape)
    }
}

/// The number of equal parts a segment is cut into for threat evaluation (Section 3.3.3: six
/// parts, whose five inner points are averaged).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "usize", into = "usize")
)]
pub struct Equipartition {
    parts: usize,
}

impl Default for Equipartition {
    /// Six parts, the paper's.
    fn default() -> Self {
        Equipartition { parts: 6 }
    }
}

impl TryFrom<usize> for Equipartition {
    type Error = Error;
    fn try_from(parts: usize) -> Result<Self> {
        Equipartition::new(parts)
    }
}

impl From<Equipartition> for usize {
    fn from(value: Equipartition) -> Self {
        value.parts
    }
}

impl Equipartition {
    /// `parts` equal parts (at least 2, so that there is an inner point).
    ///
    /// # Errors
    /// [`Error::InvalidParts`] for fewer than 2 parts.
    pub fn new(parts: usize) -> Result<Self> {
        if parts >= 2 {
            Ok(Equipartition { parts })
        } else {
            Err(Error::InvalidParts { parts, minimum: 2 })
        }
    }

    /// The number of parts.
    #[must_use]
    pub fn parts(&self) -> usize {
        self.parts
    }

    /// The number of inner points, `parts - 1`.
    #[must_use]
    pub fn inner_point_count(&self) -> usize {
        self.parts - 1
    }

    /// The inner points `P_{i,k} = (k P_i + (n - k) P_{i+1}) / n`, `k = 1..n-1` with
    /// `n = parts`, in the paper's order (k = 1 is nearest the segment's end, Section 3.3.3).
    #[must_use]
    pub fn points(&self, start: &Point3<f64>, end: &Point3<f64>) -> EquipartitionPoints {
        EquipartitionPoints {
            start: *start,
            end: *end,
            parts: self.parts,
            next: 1,
        }
    }
}

/// Iterator over the inner equipartition points of a segment, see [`Equipartition::points`].
#[derive(Debug, Clone)]
pub struct EquipartitionPoints {
    start: Point3<f64>,
    end: Point3<f64>,
    parts: usize,
    next: usize,
}

impl Iterator for EquipartitionPoints {
    type Item = Point3<f64>;

    #[inline]
    fn next(&mut self) -> Option<Point3<f64>> {
        if self.next >= self.parts {
            return None;
        }
        let k = self.next as f64;
        let n = self.parts as f64;
        self.next += 1;
        Some(Point3::from(
            (self.start.coords * k + self.end.coords * (n - k)) / n,
        ))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.parts.saturating_sub(self.next);
        (left, Some(left))
    }
}

impl ExactSizeIterator for EquipartitionPoints {}
