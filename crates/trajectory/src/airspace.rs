//! No-fly zones in a scenario: the `[airspace]` table (inline `[[airspace.zones]]` and a zone
//! file), their mapping into the planning frame, and their compilation into a
//! [`skyfront_geometry::Airspace`] for the `no_fly` constraint family (docs/scenario.md,
//! "Airspace").
//!
//! ```toml
//! [airspace]
//! file = "zones.geojson"          # RFC 7946 FeatureCollection (WGS84), or ED-269 JSON
//!
//! [[airspace.zones]]
//! name = "prison"
//! polygon = [[-98.17, 33.20], [-98.15, 33.20], [-98.15, 33.22], [-98.17, 33.20]]
//! upper = { height = 120.0, reference = "agl" }
//!
//! [[airspace.zones]]
//! name = "stadium"
//! circle = { centre = [-98.12, 33.25], radius = 500.0 }
//! ```
//!
//! Inline coordinates are the scenario's (its `crs`, or the planar frame); heights and radii
//! are in the scenario's `unit`. A zone file's coordinates are WGS84 longitude/latitude and
//! its heights metres (the keys: docs/scenario.md, "Airspace"). The edges of a polygon are
//! straight in the coordinates they are written in; mapped into the planning frame they bend,
//! so every edge is split until the mapped midpoint of each piece lies within
//! [`MAX_BEND_METRES`] of the piece's chord.

use std::path::{Path, PathBuf};

use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use skyfront_geometry::{Airspace, HeightGrid, Zone, ZoneError};

use crate::error::{Result, TrajectoryError};
use crate::georef::Georeference;
use crate::scenario::{MAX_SCENARIO_FILE_BYTES, PlanningSpace, Scenario};

/// The largest distance, in metres, between a mapped edge and the chord that replaces it
/// (half of the issue's one metre, for the rounding of the projection and the frame).
pub const MAX_BEND_METRES: f64 = 0.5;

/// The most zones of a scenario (inline and from its file together; docs/limits.md).
pub const MAX_ZONES: usize = 100_000;

/// The most positions of one ring after densification.
const MAX_RING_POSITIONS: usize = 1_000_000;

/// The `[airspace]` table of a scenario.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AirspaceTable {
    /// A zone file, relative to the scenario file's directory: a GeoJSON FeatureCollection
    /// of Polygon and MultiPolygon features in WGS84, or an ED-269 UAS zone file. Only for a
    /// georeferenced scenario (with a `crs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Inline zones, in the scenario's coordinates.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneSpec>,
}

impl AirspaceTable {
    /// Whether the table names no zone at all.
    pub fn is_empty(&self) -> bool {
        self.file.is_none() && self.zones.is_empty()
    }
}

/// One inline zone: a polygon (with optional holes) or a circle, with optional limits.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZoneSpec {
    /// A name for reports, maps and geofences.
    pub name: String,
    /// The exterior ring `[[x, y], ...]`, closed (the first position repeated last).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// Holes, each a closed ring inside the exterior.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub holes: Vec<Vec<[f64; 2]>>,
    /// A circle instead of a polygon.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub circle: Option<CircleSpec>,
    /// The floor; absent: from the ground.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<VerticalLimit>,
    /// The ceiling; absent: unlimited.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<VerticalLimit>,
}

/// A circular zone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// The centre `[x, y]` in the scenario's coordinates.
    pub centre: [f64; 2],
    /// The radius in the scenario's unit.
    pub radius: f64,
}

/// A floor or a ceiling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalLimit {
    /// The height, in the scenario's unit.
    pub height: f64,
    /// What it is measured from (default: the DEM's datum).
    #[serde(default)]
    pub reference: VerticalReference,
}

/// The reference of a vertical limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerticalReference {
    /// Above the datum of the terrain (mean sea level for a DEM): the scenario's own heights.
    #[default]
    Amsl,
    /// Above the ground, from the DEM. The prism's limit becomes a flat height, on the safe
    /// side: a floor at the lowest ground under the zone's box plus the height, a ceiling at
    /// the highest plus the height (docs/scenario.md, "Airspace").
    Agl,
}

/// What is wrong with one zone or with the zone file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AirspaceFault {
    /// The zone's geometry or limits ([`ZoneError`]).
    #[error(transparent)]
    Zone(#[from] ZoneError),
    /// The file cannot be read.
    #[error("cannot read the file: {0}")]
    Io(#[source] std::io::Error),
    /// The file is not one to read: a folder, a FIFO or a device (`/dev/zero`), or past the
    /// size limit.
    #[error("cannot read the file: {0}")]
    Unreadable(String),
    /// The file is neither GeoJSON nor ED-269 JSON.
    #[error("not a GeoJSON file: {0}")]
    NotGeoJson(String),
    /// GeoJSON, but not a FeatureCollection.
    #[error("a zone file must be a GeoJSON FeatureCollection, not a {0}")]
    NotFeatureCollection(&'static str),
    /// A feature without a geometry, or with a geometry other than Polygon and MultiPolygon.
    #[error("geometry type {0} (a zone is a Polygon or a MultiPolygon)")]
    UnsupportedGeometry(String),
    /// A position with fewer than 2 numbers, or a longitude/latitude out of range.
    #[error(
        "ring {ring} position {position} = {coordinates:?} is not a WGS84 longitude in \
         [-180, 180] and latitude in [-90, 90]"
    )]
    OutOfRange {
        /// The ring (0 the exterior).
        ring: usize,
        /// The position's index.
        position: usize,
        /// Its numbers.
        coordinates: Vec<f64>,
    },
    /// A property holds the wrong kind of value.
    #[error("property {key}: {reason}")]
    BadProperty {
        /// The key.
        key: String,
        /// Why.
        reason: String,
    },
    /// An inline zone with neither or both of `polygon` and `circle`, or holes on a circle.
    #[error("a zone has exactly one of polygon and circle (holes only with a polygon)")]
    Shape,
    /// `airspace.file` in a scenario without a `crs`.
    #[error("a zone file is in WGS84: it needs a georeferenced scenario (give crs)")]
    NeedsCrs,
    /// The scenario's start or target lies inside the zone.
    #[error("the {which} ({x}, {y}, {h}) is inside the zone")]
    ContainsEndpoint {
        /// `start` or `target`.
        which: &'static str,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Its height.
        h: f64,
    },
    /// An ED-269 volume whose reference the planner cannot place (`WGS84` ellipsoidal
    /// heights: the DEM's vertical datum is not known to the planner).
    #[error("vertical reference {0:?} is not supported (use AMSL or AGL)")]
    UnsupportedReference(String),
    /// More zones than [`MAX_ZONES`], or a ring densified past its limit.
    #[error("too many zones or positions ({0})")]
    TooLarge(usize),
    /// A coordinate cannot be mapped into the planning frame.
    #[error("cannot map into the planning frame: {0}")]
    Projection(String),
}

/// A zone in the planning frame with its limits still referenced, before the terrain is known.
#[derive(Debug, Clone)]
struct FrameZone {
    name: String,
    shape: FrameShape,
    lower: Option<VerticalLimit>,
    upper: Option<VerticalLimit>,
}

#[derive(Debug, Clone)]
enum FrameShape {
    Polygon(Vec<Point2<f64>>, Vec<Vec<Point2<f64>>>),
    Circle(Point2<f64>, f64),
}

/// Where a zone came from, for errors: the scenario or a file, and the zone's index there.
impl AirspaceFault {
    /// Where in the zones it lies, for a message: `, feature 3 ("tower")`, or nothing for a
    /// fault of the whole file (it cannot be read, is no GeoJSON, holds too many zones).
    pub(crate) fn place(&self, feature: usize, name: &str) -> String {
        match self {
            AirspaceFault::Io(_)
            | AirspaceFault::Unreadable(_)
            | AirspaceFault::NotGeoJson(_)
            | AirspaceFault::NotFeatureCollection(_)
            | AirspaceFault::TooLarge(_) => String::new(),
            _ => format!(", feature {feature} ({name:?})"),
        }
    }
}

fn fault(origin: &str, index: usize, name: &str, fault: AirspaceFault) -> TrajectoryError {
    TrajectoryError::Airspace {
        origin: origin.to_owned(),
        feature: index,
        name: name.to_owned(),
        fault,
    }
}

fn points(ring: &[[f64; 2]]) -> Vec<Point2<f64>> {
    ring.iter().map(|&[x, y]| Point2::new(x, y)).collect()
}

/// Checks a ring before it is mapped: enough positions, closed, finite.
fn check_ring(ring: usize, positions: &[[f64; 2]]) -> std::result::Result<(), ZoneError> {
    if let Some(position) = positions
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(ZoneError::NonFinite { ring, position });
    }
    if positions.len() < 4 {
        return Err(ZoneError::TooFewPositions {
            ring,
            count: positions.len(),
        });
    }
    if positions.first() != positions.last() {
        return Err(ZoneError::NotClosed { ring });
    }
    Ok(())
}

/// The ring mapped by `map`, every edge split until the mapped midpoint of each piece is
/// within `tolerance` (frame unit) of its chord.
fn densify(
    ring: &[[f64; 2]],
    map: &dyn Fn([f64; 2]) -> std::result::Result<Point2<f64>, AirspaceFault>,
    tolerance: f64,
) -> std::result::Result<Vec<Point2<f64>>, AirspaceFault> {
    fn split(
        a: [f64; 2],
        b: [f64; 2],
        (pa, pb): (Point2<f64>, Point2<f64>),
        depth: u32,
        map: &dyn Fn([f64; 2]) -> std::result::Result<Point2<f64>, AirspaceFault>,
        tolerance: f64,
        out: &mut Vec<Point2<f64>>,
    ) -> std::result::Result<(), AirspaceFault> {
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let pm = map(mid)?;
        let chord = Point2::from((pa.coords + pb.coords) * 0.5);
        if depth < 24 && (pm - chord).norm() > tolerance {
            split(a, mid, (pa, pm), depth + 1, map, tolerance, out)?;
            split(mid, b, (pm, pb), depth + 1, map, tolerance, out)?;
        } else {
            out.push(pb);
        }
        if out.len() > MAX_RING_POSITIONS {
            return Err(AirspaceFault::TooLarge(out.len()));
        }
        Ok(())
    }
    let mapped = ring
        .iter()
        .map(|&p| map(p))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let mut out = vec![mapped[0]];
    for k in 1..ring.len() {
        split(
            ring[k - 1],
            ring[k],
            (mapped[k - 1], mapped[k]),
            0,
            map,
            tolerance,
            &mut out,
        )?;
    }
    // Exactly closed, whatever the rounding.
    if let (Some(first), Some(last)) = (out.first().copied(), out.last_mut()) {
        *last = first;
    }
    Ok(out)
}

/// A zone of the file before mapping: WGS84 rings or a circle in metres, limits in metres.
#[derive(Debug, Clone)]
struct FileZone {
    feature: usize,
    name: String,
    shape: FileShape,
    lower: Option<(f64, VerticalReference)>,
    upper: Option<(f64, VerticalReference)>,
}

#[derive(Debug, Clone)]
enum FileShape {
    /// Rings of `[longitude, latitude]`.
    Rings(Vec<Vec<[f64; 2]>>),
    /// A centre `[longitude, latitude]` and a radius in metres (ED-269).
    Circle([f64; 2], f64),
}

/// Reads a zone file into zones in WGS84 (see [`read_zone_file`] for the keys).
fn parse_zone_file(text: &str, origin: &str) -> Result<Vec<FileZone>> {
    let file_fault = |f: AirspaceFault| fault(origin, 0, "", f);
    let value: Value = serde_json::from_str(text)
        .map_err(|e| file_fault(AirspaceFault::NotGeoJson(e.to_string())))?;
    if value.get("type").is_none() && value.get("features").is_some_and(Value::is_array) {
        return parse_ed269(&value, origin);
    }
    let geojson: geojson::GeoJson = serde_json::from_value(value)
        .map_err(|e| file_fault(AirspaceFault::NotGeoJson(e.to_string())))?;
    let collection = match geojson {
        geojson::GeoJson::FeatureCollection(c) => c,
        geojson::GeoJson::Feature(_) => {
            return Err(file_fault(AirspaceFault::NotFeatureCollection("Feature")));
        }
        geojson::GeoJson::Geometry(_) => {
            return Err(file_fault(AirspaceFault::NotFeatureCollection("Geometry")));
        }
    };
    let mut zones = Vec::new();
    for (index, feature) in collection.features.iter().enumerate() {
        let properties = feature.properties.clone().unwrap_or_default();
        let name = match properties.get("name") {
            None | Some(Value::Null) => String::new(),
            Some(Value::String(s)) => s.clone(),
            Some(other) => other.to_string(),
        };
        let here = |f: AirspaceFault| fault(origin, index, &name, f);
        let limit = |key: &str, reference_key: &str| -> Result<Option<(f64, VerticalReference)>> {
            let height = match properties.get(key) {
                None | Some(Value::Null) => return Ok(None),
                Some(v) => v.as_f64().ok_or_else(|| {
                    here(AirspaceFault::BadProperty {
                        key: key.to_owned(),
                        reason: format!("{v} is not a number of metres"),
                    })
                })?,
            };
            let reference = match properties.get(reference_key) {
                None | Some(Value::Null) => VerticalReference::Amsl,
                Some(Value::String(s)) => reference_of(s).map_err(here)?,
                Some(v) => {
                    return Err(here(AirspaceFault::BadProperty {
                        key: reference_key.to_owned(),
                        reason: format!("{v} is not \"AMSL\" or \"AGL\""),
                    }));
                }
            };
            Ok(Some((height, reference)))
        };
        let lower = limit("lower", "lower_reference")?;
        let upper = limit("upper", "upper_reference")?;
        let Some(geometry) = &feature.geometry else {
            return Err(here(AirspaceFault::UnsupportedGeometry("null".to_owned())));
        };
        let polygons: Vec<&Vec<Vec<geojson::Position>>> = match &geometry.value {
            geojson::GeometryValue::Polygon { coordinates } => vec![coordinates],
            geojson::GeometryValue::MultiPolygon { coordinates } => coordinates.iter().collect(),
            other => {
                return Err(here(AirspaceFault::UnsupportedGeometry(
                    other.type_name().to_owned(),
                )));
            }
        };
        for rings in polygons {
            let rings = rings
                .iter()
                .enumerate()
                .map(|(r, ring)| wgs84_ring(r, ring.iter().map(geojson::Position::as_slice)))
                .collect::<std::result::Result<Vec<_>, _>>()
                .map_err(here)?;
            zones.push(FileZone {
                feature: index,
                name: name.clone(),
                shape: FileShape::Rings(rings),
                lower,
                upper,
            });
        }
    }
    Ok(zones)
}

fn reference_of(text: &str) -> std::result::Result<VerticalReference, AirspaceFault> {
    match text.to_ascii_uppercase().as_str() {
        "AMSL" => Ok(VerticalReference::Amsl),
        "AGL" => Ok(VerticalReference::Agl),
        _ => Err(AirspaceFault::UnsupportedReference(text.to_owned())),
    }
}

/// A ring of WGS84 positions, each checked for range.
fn wgs84_ring<'a>(
    ring: usize,
    positions: impl Iterator<Item = &'a [f64]>,
) -> std::result::Result<Vec<[f64; 2]>, AirspaceFault> {
    positions
        .enumerate()
        .map(|(position, p)| match p {
            [lon, lat, ..]
                if lon.is_finite()
                    && lat.is_finite()
                    && (-180.0..=180.0).contains(lon)
                    && (-90.0..=90.0).contains(lat) =>
            {
                Ok([*lon, *lat])
            }
            _ => Err(AirspaceFault::OutOfRange {
                ring,
                position,
                coordinates: p.to_vec(),
            }),
        })
        .collect()
}

/// ED-269 (EUROCAE, Chapter 8 "UAS restriction zone data model", as published by EU member
/// states): `{"features": [UASZoneVersion]}`, each with `name`/`identifier` and `geometry`,
/// a list of volumes `{uomDimensions: "M" | "FT", lowerLimit, lowerVerticalReference,
/// upperLimit, upperVerticalReference, horizontalProjection: {type: "Polygon", coordinates}
/// | {type: "Circle", center: [lon, lat], radius}}` (radius in metres). Each volume is a zone.
fn parse_ed269(value: &Value, origin: &str) -> Result<Vec<FileZone>> {
    let mut zones = Vec::new();
    let features = value
        .get("features")
        .and_then(Value::as_array)
        .map_or(&[][..], Vec::as_slice);
    for (index, feature) in features.iter().enumerate() {
        let name = feature
            .get("name")
            .or_else(|| feature.get("identifier"))
            .and_then(Value::as_str)
            .unwrap_or_default()
            .to_owned();
        let here = |f: AirspaceFault| fault(origin, index, &name, f);
        let bad = |key: &str, reason: &str| {
            here(AirspaceFault::BadProperty {
                key: key.to_owned(),
                reason: reason.to_owned(),
            })
        };
        let Some(volumes) = feature.get("geometry").and_then(Value::as_array) else {
            return Err(bad("geometry", "an ED-269 zone has a list of volumes"));
        };
        for volume in volumes {
            let factor = match volume.get("uomDimensions").and_then(Value::as_str) {
                None | Some("M") => 1.0,
                Some("FT") => 0.3048,
                Some(_) => return Err(bad("uomDimensions", "must be \"M\" or \"FT\"")),
            };
            let limit =
                |key: &str, reference_key: &str| -> Result<Option<(f64, VerticalReference)>> {
                    let Some(height) = volume.get(key).filter(|v| !v.is_null()) else {
                        return Ok(None);
                    };
                    let height = height
                        .as_f64()
                        .ok_or_else(|| bad(key, "must be a number"))?;
                    let reference = match volume.get(reference_key).and_then(Value::as_str) {
                        None => VerticalReference::Amsl,
                        Some(text) => reference_of(text).map_err(here)?,
                    };
                    Ok(Some((height * factor, reference)))
                };
            let lower = limit("lowerLimit", "lowerVerticalReference")?;
            let upper = limit("upperLimit", "upperVerticalReference")?;
            let projection = volume
                .get("horizontalProjection")
                .ok_or_else(|| bad("horizontalProjection", "missing"))?;
            let shape = match projection.get("type").and_then(Value::as_str) {
                Some("Polygon") => {
                    let rings = projection
                        .get("coordinates")
                        .and_then(Value::as_array)
                        .ok_or_else(|| bad("coordinates", "a Polygon needs coordinates"))?;
                    let rings = rings
                        .iter()
                        .enumerate()
                        .map(|(r, ring)| {
                            let positions: Vec<Vec<f64>> = ring
                                .as_array()
                                .map(|ps| {
                                    ps.iter()
                                        .map(|p| {
                                            p.as_array()
                                                .map(|c| {
                                                    c.iter().filter_map(Value::as_f64).collect()
                                                })
                                                .unwrap_or_default()
                                        })
                                        .collect()
                                })
                                .unwrap_or_default();
                            wgs84_ring(r, positions.iter().map(Vec::as_slice))
                        })
                        .collect::<std::result::Result<Vec<_>, _>>()
                        .map_err(here)?;
                    FileShape::Rings(rings)
                }
                Some("Circle") => {
                    let centre: Vec<f64> = projection
                        .get("center")
                        .and_then(Value::as_array)
                        .map(|c| c.iter().filter_map(Value::as_f64).collect())
                        .unwrap_or_default();
                    let centre = wgs84_ring(0, std::iter::once(centre.as_slice())).map_err(here)?;
                    let radius = projection
                        .get("radius")
                        .and_then(Value::as_f64)
                        .ok_or_else(|| bad("radius", "a Circle needs a radius"))?;
                    FileShape::Circle(centre[0], radius * factor)
                }
                other => {
                    return Err(here(AirspaceFault::UnsupportedGeometry(
                        other.unwrap_or("null").to_owned(),
                    )));
                }
            };
            zones.push(FileZone {
                feature: index,
                name: name.clone(),
                shape,
                lower,
                upper,
            });
        }
    }
    Ok(zones)
}

/// Reads a zone file. GeoJSON (RFC 7946): a FeatureCollection whose features are Polygon or
/// MultiPolygon (each polygon of a MultiPolygon a zone) in WGS84, with the properties
/// `name` (string), `lower` and `upper` (numbers, metres; absent or null: from the ground,
/// unlimited) and `lower_reference`, `upper_reference` (`"AMSL"`, the default, or `"AGL"`).
/// Any other property is kept out of the way. A JSON object without `type` whose `features`
/// is a list is read as ED-269 (see the module's docs).
///
/// The zones come back as inline [`ZoneSpec`]s in WGS84 degrees with their limits in
/// metres, to be mapped by the caller.
fn read_zone_file(path: &Path) -> Result<Vec<FileZone>> {
    let origin = path.display().to_string();
    let bytes =
        skyfront_geometry::read_regular_file(path, MAX_SCENARIO_FILE_BYTES).map_err(|error| {
            match error {
                skyfront_geometry::Error::Io { source, .. } => {
                    fault(&origin, 0, "", AirspaceFault::Io(source))
                }
                // Named as the zone file's, not as a bare path (`/dev/zero: is not a
                // regular file`).
                other => fault(&origin, 0, "", AirspaceFault::Unreadable(other.to_string())),
            }
        })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        fault(
            &origin,
            0,
            "",
            AirspaceFault::NotGeoJson(format!("not UTF-8 text ({e})")),
        )
    })?;
    let zones = parse_zone_file(&text, &origin)?;
    if zones.len() > MAX_ZONES {
        return Err(fault(&origin, 0, "", AirspaceFault::TooLarge(zones.len())));
    }
    Ok(zones)
}

/// The scenario's airspace mapped into the planning frame of a georeferenced scenario: the
/// inline zones from the scenario's coordinates, the file's from WGS84, every polygon edge
/// densified (see the module docs). The result has no file and only inline zones in frame
/// coordinates (a planar table).
pub(crate) fn localize(scenario: &Scenario, georeference: &Georeference) -> Result<AirspaceTable> {
    let table = &scenario.airspace;
    let unit = scenario.unit.metres();
    let tolerance = MAX_BEND_METRES / unit;
    let frame = georeference.frame();
    let mut zones = Vec::new();
    for (index, spec) in table.zones.iter().enumerate() {
        let here = |f: AirspaceFault| fault("scenario (airspace.zones)", index, &spec.name, f);
        let to_frame = |p: [f64; 2]| {
            georeference
                .to_local(&Point3::new(p[0], p[1], 0.0))
                .map(|q| q.xy())
                .map_err(|e| AirspaceFault::Projection(e.to_string()))
        };
        let mut local = spec.clone();
        match (&spec.polygon, &spec.circle) {
            (Some(exterior), None) => {
                let mut rings = Vec::with_capacity(1 + spec.holes.len());
                for (r, ring) in std::iter::once(exterior).chain(&spec.holes).enumerate() {
                    check_ring(r, ring).map_err(|e| here(e.into()))?;
                    let mapped = densify(ring, &to_frame, tolerance).map_err(here)?;
                    rings.push(mapped.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
                }
                local.polygon = Some(rings.remove(0));
                local.holes = rings;
            }
            (None, Some(circle)) if spec.holes.is_empty() => {
                check_circle(circle.centre, circle.radius).map_err(here)?;
                let centre = to_frame(circle.centre).map_err(here)?;
                local.circle = Some(CircleSpec {
                    centre: [centre.x, centre.y],
                    radius: circle.radius,
                });
            }
            _ => return Err(here(AirspaceFault::Shape)),
        }
        zones.push(local);
    }
    if let Some(path) = &table.file {
        if path.as_os_str().is_empty() {
            return Err(TrajectoryError::InvalidOption {
                field: "airspace.file".to_owned(),
                reason: "is empty: give the zone file (GeoJSON or ED-269 JSON), relative to the \
                         scenario file's folder or absolute, or leave the key out"
                    .to_owned(),
            });
        }
        let file = scenario.resolve_path(path);
        let origin = file.display().to_string();
        let to_frame = |p: [f64; 2]| {
            frame
                .from_wgs84(p[0], p[1])
                .map_err(|e| AirspaceFault::Projection(e.to_string()))
        };
        for zone in read_zone_file(&file)? {
            let here = |f: AirspaceFault| fault(&origin, zone.feature, &zone.name, f);
            let metres = |limit: Option<(f64, VerticalReference)>| {
                limit.map(|(height, reference)| VerticalLimit {
                    height: height / unit,
                    reference,
                })
            };
            let mut spec = ZoneSpec {
                name: zone.name.clone(),
                lower: metres(zone.lower),
                upper: metres(zone.upper),
                ..ZoneSpec::default()
            };
            match &zone.shape {
                FileShape::Rings(rings) => {
                    let mut mapped = Vec::with_capacity(rings.len());
                    for (r, ring) in rings.iter().enumerate() {
                        check_ring(r, ring).map_err(|e| here(e.into()))?;
                        let ring = densify(ring, &to_frame, tolerance).map_err(here)?;
                        mapped.push(ring.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
                    }
                    if mapped.is_empty() {
                        return Err(here(
                            ZoneError::TooFewPositions { ring: 0, count: 0 }.into(),
                        ));
                    }
                    spec.polygon = Some(mapped.remove(0));
                    spec.holes = mapped;
                }
                FileShape::Circle(centre, radius) => {
                    check_circle(*centre, *radius).map_err(here)?;
                    let c = to_frame(*centre).map_err(here)?;
                    spec.circle = Some(CircleSpec {
                        centre: [c.x, c.y],
                        radius: radius / unit,
                    });
                }
            }
            zones.push(spec);
        }
    }
    if zones.len() > MAX_ZONES {
        return Err(fault(
            "scenario",
            0,
            "",
            AirspaceFault::TooLarge(zones.len()),
        ));
    }
    Ok(AirspaceTable { file: None, zones })
}

/// A circle's centre and radius as the user wrote them, checked before the centre is mapped
/// into the planning frame: the refusal names the user's numbers, not the frame's kilometres
/// (QA of 2026-12-25: `centre (4.026409353650131, 1.66549304990648)` for `[-84.2, 36.6]`).
fn check_circle(centre: [f64; 2], radius: f64) -> std::result::Result<(), AirspaceFault> {
    if centre.iter().all(|c| c.is_finite()) && radius.is_finite() && radius > 0.0 {
        Ok(())
    } else {
        Err(ZoneError::InvalidCircle {
            x: centre[0],
            y: centre[1],
            radius,
        }
        .into())
    }
}

/// The zones of a problem: the index, the names, and what was left out.
#[derive(Debug, Clone, Default)]
pub struct CompiledAirspace {
    /// The zones in the planning frame, limits resolved, behind their index.
    pub airspace: Airspace,
    /// The name of each zone of `airspace`, in its order.
    pub names: Vec<String>,
    /// Zones wholly outside the planning space (ignored).
    pub ignored: usize,
}

/// The lowest and highest terrain in the grid cells that meet the box `[x0, y0, x1, y1]`
/// (clamped to the grid); `None` when the box misses the grid.
fn terrain_range(terrain: &HeightGrid, [x0, y0, x1, y1]: [f64; 4]) -> Option<(f64, f64)> {
    let spec = terrain.spec();
    let column = |x: f64| ((x - spec.origin.x) / spec.cell_size_x).floor();
    let row = |y: f64| ((y - spec.origin.y) / spec.cell_size_y).floor();
    let (c0, c1) = (
        column(x0).max(0.0),
        column(x1).min(spec.columns as f64 - 1.0),
    );
    let (r0, r1) = (row(y0).max(0.0), row(y1).min(spec.rows as f64 - 1.0));
    if !(c0 <= c1 && r0 <= r1) {
        return None;
    }
    let heights = terrain.heights();
    let (c0, c1, r0, r1) = (c0 as usize, c1 as usize, r0 as usize, r1 as usize);
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for r in r0..=r1 {
        for &h in &heights[r * spec.columns + c0..=r * spec.columns + c1] {
            range = (range.0.min(h), range.1.max(h));
        }
    }
    Some(range)
}

/// Compiles the planar airspace table of a scenario (in the planning frame; see
/// [`localize`] for a georeferenced one) into the zones of the `no_fly` family: the limits
/// resolved against the terrain, the zones outside the planning space counted and left out,
/// the start and target checked to be outside every zone.
///
/// # Errors
/// [`TrajectoryError::Airspace`] naming the zone and its fault.
pub(crate) fn compile(scenario: &Scenario, terrain: &HeightGrid) -> Result<CompiledAirspace> {
    let table = &scenario.airspace;
    if table.is_empty() {
        return Ok(CompiledAirspace::default());
    }
    if table.file.is_some() {
        return Err(fault(
            "scenario (airspace.zones)",
            0,
            "",
            AirspaceFault::NeedsCrs,
        ));
    }
    if table.zones.len() > MAX_ZONES {
        return Err(fault(
            "scenario (airspace.zones)",
            0,
            "",
            AirspaceFault::TooLarge(table.zones.len()),
        ));
    }
    let space: &PlanningSpace = &scenario.space;
    let mut zones = Vec::new();
    let mut names = Vec::new();
    let mut ignored = 0;
    for (index, spec) in table.zones.iter().enumerate() {
        let here = |f: AirspaceFault| fault("scenario (airspace.zones)", index, &spec.name, f);
        let shape = match (&spec.polygon, &spec.circle) {
            (Some(exterior), None) => {
                check_ring(0, exterior).map_err(|e| here(e.into()))?;
                for (r, hole) in spec.holes.iter().enumerate() {
                    check_ring(r + 1, hole).map_err(|e| here(e.into()))?;
                }
                FrameShape::Polygon(
                    points(exterior),
                    spec.holes.iter().map(|h| points(h)).collect(),
                )
            }
            (None, Some(c)) if spec.holes.is_empty() => {
                FrameShape::Circle(Point2::new(c.centre[0], c.centre[1]), c.radius)
            }
            _ => return Err(here(AirspaceFault::Shape)),
        };
        let zone = FrameZone {
            name: spec.name.clone(),
            shape,
            lower: spec.lower,
            upper: spec.upper,
        };
        // The footprint first, between provisional limits, for its validity and its box.
        let footprint = match &zone.shape {
            FrameShape::Polygon(exterior, holes) => Zone::polygon(exterior, holes, 0.0, 0.0),
            FrameShape::Circle(centre, radius) => Zone::circle(*centre, *radius, 0.0, 0.0),
        }
        .map_err(|e| here(e.into()))?;
        let bounds = footprint.bounds();
        let outside_ground = bounds[2] < space.x[0]
            || bounds[0] > space.x[1]
            || bounds[3] < space.y[0]
            || bounds[1] > space.y[1];
        let ground = terrain_range(terrain, bounds);
        let resolve = |limit: Option<VerticalLimit>, unbounded: f64, agl_pick: usize| {
            limit.map_or(Ok(unbounded), |l| {
                if !l.height.is_finite() {
                    return Err(here(
                        ZoneError::InvalidLimits {
                            lower: l.height,
                            upper: l.height,
                        }
                        .into(),
                    ));
                }
                Ok(match (l.reference, ground) {
                    (VerticalReference::Amsl, _) => l.height,
                    (VerticalReference::Agl, Some(range)) => {
                        l.height + if agl_pick == 0 { range.0 } else { range.1 }
                    }
                    // Off the terrain (and so outside the space): the height as given.
                    (VerticalReference::Agl, None) => l.height,
                })
            })
        };
        let lower = resolve(zone.lower, f64::NEG_INFINITY, 0)?;
        let upper = resolve(zone.upper, f64::INFINITY, 1)?;
        let resolved = footprint
            .with_limits(lower, upper)
            .map_err(|e| here(e.into()))?;
        if outside_ground || upper < space.h[0] || lower > space.h[1] {
            ignored += 1;
            continue;
        }
        for (which, p) in [("start", &scenario.start), ("target", &scenario.target)] {
            if resolved.contains(p) {
                return Err(here(AirspaceFault::ContainsEndpoint {
                    which,
                    x: p.x,
                    y: p.y,
                    h: p.z,
                }));
            }
        }
        zones.push(resolved);
        names.push(zone.name);
    }
    Ok(CompiledAirspace {
        airspace: Airspace::new(zones),
        names,
        ignored,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn square_zone(name: &str, x0: f64, y0: f64, side: f64) -> ZoneSpec {
        ZoneSpec {
            name: name.to_owned(),
            polygon: Some(vec![
                [x0, y0],
                [x0 + side, y0],
                [x0 + side, y0 + side],
                [x0, y0 + side],
                [x0, y0],
            ]),
            ..ZoneSpec::default()
        }
    }

    #[test]
    fn planar_zones_compile_and_those_outside_are_counted() {
        let mut scenario = Scenario::paper();
        scenario.airspace.zones = vec![
            square_zone("inside", 40.0, 40.0, 10.0),
            square_zone("far away", 500.0, 500.0, 10.0),
            ZoneSpec {
                name: "above the space".to_owned(),
                lower: Some(VerticalLimit {
                    height: 50.0,
                    reference: VerticalReference::Amsl,
                }),
                ..square_zone("", 10.0, 10.0, 5.0)
            },
        ];
        let terrain = crate::terrain::load_terrain(&scenario).unwrap();
        let compiled = compile(&scenario, &terrain).unwrap();
        assert_eq!(compiled.names, vec!["inside".to_owned()]);
        assert_eq!(compiled.ignored, 2);
        let airspace = &compiled.airspace;
        let length = airspace
            .total_length_inside(&Point3::new(30.0, 45.0, 1.0), &Point3::new(60.0, 45.0, 1.0));
        assert!((length - 10.0).abs() < 1e-12);
    }

    #[test]
    fn agl_limits_take_the_safe_side_of_the_ground_under_the_zone() {
        let mut scenario = Scenario::paper();
        scenario.airspace.zones = vec![ZoneSpec {
            lower: Some(VerticalLimit {
                height: 0.1,
                reference: VerticalReference::Agl,
            }),
            upper: Some(VerticalLimit {
                height: 0.2,
                reference: VerticalReference::Agl,
            }),
            ..square_zone("hill", 20.0, 20.0, 10.0)
        }];
        let terrain = crate::terrain::load_terrain(&scenario).unwrap();
        let (low, high) = terrain_range(&terrain, [20.0, 20.0, 30.0, 30.0]).unwrap();
        assert!(high > low);
        let compiled = compile(&scenario, &terrain).unwrap();
        let zone = &compiled.airspace.zones()[0];
        assert_eq!((zone.lower(), zone.upper()), (low + 0.1, high + 0.2));
    }

    #[test]
    fn a_start_inside_a_zone_is_an_error_naming_it() {
        let mut scenario = Scenario::paper();
        scenario.airspace.zones = vec![square_zone("home", -1.0, -1.0, 2.0)];
        let terrain = crate::terrain::load_terrain(&scenario).unwrap();
        let error = compile(&scenario, &terrain).unwrap_err();
        assert!(
            matches!(
                &error,
                TrajectoryError::Airspace { feature: 0, name, fault: AirspaceFault::ContainsEndpoint { which: "start", .. }, .. } if name == "home"
            ),
            "{error}"
        );
    }

    #[test]
    fn bad_inline_zones_are_typed_errors() {
        let mut scenario = Scenario::paper();
        let terrain = crate::terrain::load_terrain(&scenario).unwrap();
        let mut open = square_zone("open", 40.0, 40.0, 10.0);
        open.polygon.as_mut().unwrap().pop();
        let both = ZoneSpec {
            circle: Some(CircleSpec {
                centre: [1.0, 1.0],
                radius: 1.0,
            }),
            ..square_zone("both", 40.0, 40.0, 10.0)
        };
        let reversed = ZoneSpec {
            lower: Some(VerticalLimit {
                height: 2.0,
                reference: VerticalReference::Amsl,
            }),
            upper: Some(VerticalLimit {
                height: 1.0,
                reference: VerticalReference::Amsl,
            }),
            ..square_zone("reversed", 40.0, 40.0, 10.0)
        };
        for (spec, check) in [
            (open, "not closed"),
            (both, "exactly one of polygon and circle"),
            (reversed, "lower 2 must be <= upper 1"),
        ] {
            let name = spec.name.clone();
            scenario.airspace.zones = vec![spec];
            let message = compile(&scenario, &terrain).unwrap_err().to_string();
            assert!(
                message.contains(check) && message.contains(&name),
                "{message}"
            );
        }
    }

    /// The paper's scenario with a square zone of side 10 around (50, 50) on its diagonal.
    fn zoned_paper() -> Scenario {
        let mut scenario = Scenario::paper();
        scenario.airspace.zones = vec![square_zone("centre", 45.0, 45.0, 10.0)];
        scenario
    }

    #[test]
    fn the_no_fly_family_is_the_length_inside_in_the_report_and_the_buffer() {
        use skyfront_moo::Problem;
        let problem = crate::TrajectoryProblem::new(zoned_paper()).unwrap();
        assert_eq!(problem.num_constraints(), 7);
        assert_eq!(problem.zone_names(), ["centre".to_owned()]);
        let (start, target) = (problem.scenario().start, problem.scenario().target);
        let n = problem.num_nodes() + 1;
        // The straight line at 3 km (the ends at 0.5): the diagonal of the square, 10 sqrt 2.
        let path: Vec<Point3<f64>> = (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                let p = start + (target - start) * t;
                if i == 0 || i == n {
                    p
                } else {
                    Point3::new(p.x, p.y, 3.0)
                }
            })
            .collect();
        let evaluation = problem.evaluate_path(&path).unwrap();
        let no_fly: Vec<_> = evaluation
            .constraints
            .entries
            .iter()
            .filter(|e| e.family == crate::ConstraintFamily::NoFly)
            .collect();
        assert!(no_fly.iter().all(|e| e.zone == Some(0)));
        let total: f64 = no_fly.iter().map(|e| e.violation).sum();
        assert!((total - 10.0 * 2f64.sqrt()).abs() < 1e-9, "{total}");
        assert!(!evaluation.feasible);
        let last = *evaluation.aggregated_constraints.last().unwrap();
        assert!((last - total).abs() < 1e-12);
        // The optimiser's buffer agrees.
        let x = problem.decision_of(&path).unwrap();
        let (mut f, mut g) = (vec![0.0; 6], vec![0.0; 7]);
        problem.evaluate(&x, &mut f, &mut g).unwrap();
        assert_eq!(g, evaluation.aggregated_constraints);
        // With chance constraints too: eight values, the no-fly one last.
        let mut both = zoned_paper();
        both.chance_constraints.belief = Some(0.9);
        let problem = crate::TrajectoryProblem::new(both).unwrap();
        assert_eq!(problem.num_constraints(), 8);
        let evaluation = problem.evaluate_path(&path).unwrap();
        assert!((evaluation.aggregated_constraints[7] - total).abs() < 1e-12);
    }

    #[test]
    fn the_initialiser_goes_around_a_zone_across_the_straight_line() {
        use rand::SeedableRng;
        let mut scenario = zoned_paper();
        scenario.airspace.zones[0] = square_zone("wide", 35.0, 35.0, 30.0);
        let problem = crate::TrajectoryProblem::new(scenario).unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let params = crate::init::InitialiserParams::default();
        let initial = crate::init::initial_population(&problem, 10, &params, &mut rng).unwrap();
        assert!(
            initial.feasible_count() >= 5,
            "{}",
            initial.feasible_count()
        );
        for (x, &feasible) in initial.positions.iter().zip(&initial.feasible) {
            let path = problem.path_of(x).unwrap();
            let inside: f64 = path
                .windows(2)
                .map(|w| problem.airspace().total_length_inside(&w[0], &w[1]))
                .sum();
            assert_eq!(feasible, problem.evaluate_decision(x).unwrap().feasible);
            if feasible {
                assert_eq!(inside, 0.0);
            }
        }
    }

    #[test]
    fn the_airspace_table_reads_and_writes_toml() {
        let text = r#"
[[airspace.zones]]
name = "a"
polygon = [[40.0, 40.0], [50.0, 40.0], [50.0, 50.0], [40.0, 40.0]]
upper = { height = 0.12, reference = "agl" }

[[airspace.zones]]
name = "b"
circle = { centre = [20.0, 70.0], radius = 3.0 }
lower = { height = 1.0 }
"#;
        let scenario = Scenario::from_toml_str(text).unwrap();
        assert_eq!(scenario.airspace.zones.len(), 2);
        assert_eq!(
            scenario.airspace.zones[1].lower,
            Some(VerticalLimit {
                height: 1.0,
                reference: VerticalReference::Amsl
            })
        );
        let again = Scenario::from_toml_str(&scenario.to_toml_string().unwrap()).unwrap();
        assert_eq!(again, scenario);
        assert!(Scenario::from_toml_str("[airspace]\nzone = []").is_err());
        let problem = crate::TrajectoryProblem::new(scenario).unwrap();
        assert_eq!(problem.zone_names().len(), 2);
    }

    #[test]
    fn a_planar_scenario_with_a_zone_file_is_an_error() {
        let mut scenario = Scenario::paper();
        scenario.airspace.file = Some(PathBuf::from("zones.geojson"));
        let error = crate::TrajectoryProblem::new(scenario).unwrap_err();
        assert!(
            matches!(
                error,
                TrajectoryError::Airspace {
                    fault: AirspaceFault::NeedsCrs,
                    ..
                }
            ),
            "{error}"
        );
    }

    const SQUARE: &str =
        r#"[[-98.2, 33.2], [-98.1, 33.2], [-98.1, 33.3], [-98.2, 33.3], [-98.2, 33.2]]"#;

    #[test]
    fn geojson_features_with_their_properties() {
        let text = format!(
            r#"{{"type": "FeatureCollection", "features": [
                {{"type": "Feature", "properties": {{"name": "a", "upper": 120, "upper_reference": "AGL"}},
                  "geometry": {{"type": "Polygon", "coordinates": [{SQUARE}]}}}},
                {{"type": "Feature", "properties": {{"name": "b", "lower": 10.5}},
                  "geometry": {{"type": "MultiPolygon", "coordinates": [[{SQUARE}], [{SQUARE}]]}}}}
            ]}}"#
        );
        let zones = parse_zone_file(&text, "zones.geojson").unwrap();
        assert_eq!(zones.len(), 3);
        assert_eq!(zones[0].upper, Some((120.0, VerticalReference::Agl)));
        assert_eq!(zones[0].lower, None);
        assert_eq!((zones[2].feature, zones[2].name.as_str()), (1, "b"));
        assert_eq!(zones[2].lower, Some((10.5, VerticalReference::Amsl)));
    }

    #[test]
    fn bad_files_name_the_file_the_feature_and_the_fault() {
        let cases = [
            ("not json".to_owned(), "not a GeoJSON file"),
            (
                r#"{"type": "Feature", "properties": {}, "geometry": null}"#.to_owned(),
                "must be a GeoJSON FeatureCollection",
            ),
            (
                r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "x"}, "geometry": {"type": "Point", "coordinates": [1, 2]}}]}"#.to_owned(),
                "feature 0 (\"x\"): geometry type Point",
            ),
            (
                format!(r#"{{"type": "FeatureCollection", "features": [{{"type": "Feature", "properties": {{"name": "ok"}}, "geometry": {{"type": "Polygon", "coordinates": [{SQUARE}]}}}}, {{"type": "Feature", "properties": {{"name": "far"}}, "geometry": {{"type": "Polygon", "coordinates": [[[-98.2, 33.2], [-98.1, 95.0], [-98.1, 33.3], [-98.2, 33.2]]]}}}}]}}"#),
                "feature 1 (\"far\"): ring 0 position 1",
            ),
            (
                format!(r#"{{"type": "FeatureCollection", "features": [{{"type": "Feature", "properties": {{"name": "u", "lower": "low"}}, "geometry": {{"type": "Polygon", "coordinates": [{SQUARE}]}}}}]}}"#),
                "property lower",
            ),
        ];
        for (text, check) in cases {
            let message = parse_zone_file(&text, "zones.geojson")
                .unwrap_err()
                .to_string();
            assert!(
                message.contains("zones.geojson") && message.contains(check),
                "{message}"
            );
        }
    }

    #[test]
    fn ed269_volumes_are_zones() {
        let text = format!(
            r#"{{"title": "t", "features": [
                {{"identifier": "Z1", "name": "park", "geometry": [
                    {{"uomDimensions": "FT", "lowerLimit": 0, "lowerVerticalReference": "AGL",
                      "upperLimit": 400, "upperVerticalReference": "AGL",
                      "horizontalProjection": {{"type": "Polygon", "coordinates": [{SQUARE}]}}}},
                    {{"uomDimensions": "M", "upperLimit": 500, "upperVerticalReference": "AMSL",
                      "horizontalProjection": {{"type": "Circle", "center": [-98.15, 33.25], "radius": 300}}}}
                ]}},
                {{"identifier": "Z2", "geometry": [{{"uomDimensions": "M", "lowerLimit": 0, "lowerVerticalReference": "WGS84",
                      "horizontalProjection": {{"type": "Circle", "center": [-98.15, 33.25], "radius": 300}}}}]}}
            ]}}"#
        );
        let error = parse_zone_file(&text, "zones.json")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("feature 1 (\"Z2\")") && error.contains("WGS84"),
            "{error}"
        );
        let first = text
            .split("{\"identifier\": \"Z2\"")
            .next()
            .unwrap()
            .trim_end()
            .trim_end_matches(',');
        let zones = parse_zone_file(&format!("{first}]}}"), "zones.json").unwrap();
        assert_eq!(zones.len(), 2);
        assert_eq!(zones[0].name, "park");
        let (upper, reference) = zones[0].upper.unwrap();
        assert!((upper - 121.92).abs() < 1e-9 && reference == VerticalReference::Agl);
        assert!(matches!(zones[1].shape, FileShape::Circle(_, r) if r == 300.0));
    }

    #[test]
    fn densified_edges_stay_within_the_bend_tolerance() {
        // A long east-west edge at 60 degrees north, mapped into a frame centred on it: the
        // parallel bends away from the chord; after densification every piece's midpoint is
        // within the tolerance.
        let frame =
            skyfront_geometry::LocalFrame::new(10.0, 60.0, skyfront_geometry::LengthUnit::Metre)
                .unwrap();
        let ring = [
            [9.0, 60.0],
            [11.0, 60.0],
            [11.0, 60.2],
            [9.0, 60.2],
            [9.0, 60.0],
        ];
        let map = |p: [f64; 2]| {
            frame
                .from_wgs84(p[0], p[1])
                .map_err(|e| AirspaceFault::Projection(e.to_string()))
        };
        let plain = densify(&ring, &map, f64::INFINITY).unwrap();
        assert_eq!(plain.len(), 5);
        let dense = densify(&ring, &map, MAX_BEND_METRES).unwrap();
        assert!(dense.len() > 20, "{}", dense.len());
        for pair in dense.windows(2) {
            // Map the midpoint back and forth: it lies on the source edge.
            let a = frame.to_wgs84(pair[0].x, pair[0].y).unwrap();
            let b = frame.to_wgs84(pair[1].x, pair[1].y).unwrap();
            let mid = map([0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]).unwrap();
            let chord = Point2::from((pair[0].coords + pair[1].coords) * 0.5);
            assert!(
                (mid - chord).norm() <= MAX_BEND_METRES * 1.01,
                "{}",
                (mid - chord).norm()
            );
        }
    }
}
