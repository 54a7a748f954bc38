//! No-fly zones in the plan's outputs: their outlines in the planning frame ([`ZoneOutline`],
//! part of the [`crate::MapData`]), their GeoJSON features and their QGroundControl geofence
//! items (exclusion polygons and circles, the format of QGroundControl's
//! `GeoFenceController`: `QGCFencePolygon` and `QGCFenceCircle` in
//! `src/MissionManager/`).
//!
//! QGroundControl's fences are two-dimensional: a zone's floor and ceiling are not in the
//! `.plan` (the vehicle is fenced out of the whole column), and a polygon's holes are left out
//! (QGroundControl has no holes; the fence covers them, on the safe side). Both are in the
//! GeoJSON.

use serde::Serialize;
use serde_json::{Value, json};
use skyfront_geometry::Footprint;
use skyfront_trajectory::TrajectoryProblem;

use crate::error::Result;
use crate::geo::Placement;

/// Vertices of the polygon that stands for a circular zone where a polygon is needed (the
/// GeoJSON and the map).
pub const CIRCLE_VERTICES: usize = 72;

/// The shape of a zone in plan view (planning frame, scenario unit).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneShape {
    /// A polygon: closed rings.
    Polygon {
        /// The exterior ring, closed.
        exterior: Vec<[f64; 2]>,
        /// The holes, each closed.
        holes: Vec<Vec<[f64; 2]>>,
    },
    /// A disc.
    Circle {
        /// Its centre.
        centre: [f64; 2],
        /// Its radius.
        radius: f64,
    },
}

/// One no-fly zone as the outputs show it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneOutline {
    /// The zone's name (may be empty).
    pub name: String,
    /// Its footprint.
    pub shape: ZoneShape,
    /// Its floor in the scenario's unit (`None`: from the ground).
    pub lower: Option<f64>,
    /// Its ceiling in the scenario's unit (`None`: unlimited).
    pub upper: Option<f64>,
}

impl ZoneOutline {
    /// The rings of the footprint (exterior first), closed; a circle as the polygon of
    /// [`CIRCLE_VERTICES`] vertices that contains it (its vertices at `r / cos(pi / n)`), so
    /// that a line clear of the polygon is clear of the circle.
    #[must_use]
    pub fn rings(&self) -> Vec<Vec<[f64; 2]>> {
        match &self.shape {
            ZoneShape::Polygon { exterior, holes } => {
                std::iter::once(exterior).chain(holes).cloned().collect()
            }
            ZoneShape::Circle { centre, radius } => {
                let n = CIRCLE_VERTICES as f64;
                let reach = radius / (std::f64::consts::PI / n).cos();
                let mut ring: Vec<[f64; 2]> = (0..CIRCLE_VERTICES)
                    .map(|k| {
                        let angle = std::f64::consts::TAU * k as f64 / n;
                        [
                            centre[0] + reach * angle.cos(),
                            centre[1] + reach * angle.sin(),
                        ]
                    })
                    .collect();
                ring.push(ring[0]);
                vec![ring]
            }
        }
    }
}

/// The zones of a problem (those inside its planning space), in the order of its
/// [`TrajectoryProblem::zone_names`].
#[must_use]
pub fn zone_outlines(problem: &TrajectoryProblem) -> Vec<ZoneOutline> {
    problem
        .airspace()
        .zones()
        .iter()
        .zip(problem.zone_names())
        .map(|(zone, name)| ZoneOutline {
            name: name.clone(),
            shape: match zone.footprint() {
                Footprint::Polygon(polygon) => ZoneShape::Polygon {
                    exterior: polygon.exterior().coords().map(|c| [c.x, c.y]).collect(),
                    holes: polygon
                        .interiors()
                        .iter()
                        .map(|r| r.coords().map(|c| [c.x, c.y]).collect())
                        .collect(),
                },
                Footprint::Circle { centre, radius } => ZoneShape::Circle {
                    centre: [centre.x, centre.y],
                    radius: *radius,
                },
            },
            lower: zone.lower().is_finite().then_some(zone.lower()),
            upper: zone.upper().is_finite().then_some(zone.upper()),
        })
        .collect()
}

/// The properties of a zone's feature: `kind = "no_fly_zone"`, `name`, `lower_m` and
/// `upper_m` (metres above the terrain's datum, `null` when unbounded) and `shape`
/// (`polygon` or `circle`, with `radius_m` for a circle drawn as its polygon).
fn zone_properties(zone: &ZoneOutline, metres_per_unit: f64) -> Value {
    let metres = |v: Option<f64>| v.map(|h| h * metres_per_unit);
    let mut properties = json!({
        "kind": "no_fly_zone",
        "name": zone.name,
        "lower_m": metres(zone.lower),
        "upper_m": metres(zone.upper),
    });
    match zone.shape {
        ZoneShape::Polygon { .. } => properties["shape"] = json!("polygon"),
        ZoneShape::Circle { radius, .. } => {
            properties["shape"] = json!("circle");
            properties["radius_m"] = json!(radius * metres_per_unit);
        }
    }
    properties
}

/// One GeoJSON Polygon feature per zone (WGS84 `[longitude, latitude]`, the frame's vertices
/// mapped one by one; the rings of [`ZoneOutline::rings`]), with the properties `kind = "no_fly_zone"`, `name`, `lower_m`, `upper_m`, `shape` (and `radius_m` for a circle).
///
/// # Errors
/// Projection errors of `placement`.
pub fn zone_features(zones: &[ZoneOutline], placement: &Placement<'_>) -> Result<Vec<Value>> {
    zones
        .iter()
        .map(|zone| {
            let rings = zone
                .rings()
                .into_iter()
                .map(|ring| {
                    ring.into_iter()
                        .map(|[x, y]| {
                            let [longitude, latitude, _] = placement.to_wgs84([x, y, 0.0])?;
                            Ok(json!([longitude, latitude]))
                        })
                        .collect::<Result<Vec<_>>>()
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(json!({
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": rings},
                "properties": zone_properties(zone, placement.metres_per_unit()),
            }))
        })
        .collect()
}

/// The zones of `trajectories.planar.json`: `{"properties", "rings"}` in the planning frame.
#[must_use]
pub fn planar_zones(zones: &[ZoneOutline], metres_per_unit: f64) -> Vec<Value> {
    zones
        .iter()
        .map(|zone| json!({"properties": zone_properties(zone, metres_per_unit), "rings": zone.rings()}))
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_circle_is_drawn_as_a_polygon_that_contains_it() {
        let disc = ZoneOutline {
            name: String::new(),
            shape: ZoneShape::Circle {
                centre: [1.0, 2.0],
                radius: 3.0,
            },
            lower: None,
            upper: None,
        };
        let rings = disc.rings();
        let ring = &rings[0];
        assert_eq!(ring.len(), CIRCLE_VERTICES + 1);
        assert_eq!(ring.first(), ring.last());
        // Every edge's midpoint (its point nearest the centre) is at the radius or beyond.
        for pair in ring.windows(2) {
            let mid = [
                0.5 * (pair[0][0] + pair[1][0]),
                0.5 * (pair[0][1] + pair[1][1]),
            ];
            let d = (mid[0] - 1.0).hypot(mid[1] - 2.0);
            assert!(d >= 3.0 - 1e-12, "{d}");
        }
    }
}
