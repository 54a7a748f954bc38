//! Coordinate reference systems of DEMs and scenarios, and their transforms to WGS84.
//!
//! Supported (see `docs/geometry.md`):
//! - geographic longitude/latitude in degrees: EPSG:4326 (WGS 84) and the datums that agree
//!   with WGS84 to within about a metre, taken as WGS84 without a datum shift (ETRS89,
//!   GDA2020, NZGD2000, JGD2011, CGCS2000, SIRGAS 2000);
//! - UTM zones on WGS84 (EPSG:32601..32660 north, 32701..32760 south) and on ETRS89
//!   (EPSG:25828..25838);
//! - Web Mercator (EPSG:3857);
//! - the European and French grids of national DEMs on ETRS89 (taken as WGS84, as for the
//!   ETRS89 UTM zones): LAEA Europe (EPSG:3035, Copernicus EU-DEM), LCC Europe (EPSG:3034),
//!   Lambert-93 (EPSG:2154, IGN's RGE ALTI and BD ALTI), and World Mercator on WGS84
//!   (EPSG:3395).
//!
//! UTM goes through `proj4rs` (its exact Poder/Engsager transverse Mercator, PROJ's default),
//! so do the other projected grids (its `laea`, `lcc` and `merc`, with PROJ's definitions of
//! the EPSG codes); Web Mercator is its defining closed form on the sphere of radius 6378137 m.

use std::fmt;
use std::str::FromStr;

use nalgebra::Point2;
use proj4rs::proj::Proj;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, truncated};

/// A hemisphere of a UTM zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hemisphere {
    /// Northern: false northing 0.
    North,
    /// Southern: false northing 10 000 km.
    South,
}

/// A coordinate reference system of a DEM or a scenario.
///
/// In files it is written `"EPSG:4326"`; [`Crs::from_wkt`] reads the common WKT of `.prj`
/// sidecars.
///
/// ```
/// use skyfront_geometry::Crs;
/// let utm: Crs = "EPSG:32633".parse()?;
/// assert_eq!(utm.to_string(), "EPSG:32633");
/// assert!(!utm.is_geographic());
/// assert_eq!(Crs::from_epsg(4326)?, Crs::WGS84);
/// # Ok::<(), skyfront_geometry::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "String", into = "String")
)]
#[non_exhaustive]
pub enum Crs {
    /// Longitude (x) and latitude (y) in degrees on WGS84 or a datum within about a metre
    /// of it (the EPSG code is kept for reports).
    Geographic {
        /// The EPSG code of the geographic CRS.
        epsg: u32,
    },
    /// A UTM zone, easting (x) and northing (y) in metres.
    Utm {
        /// The EPSG code (326zz, 327zz or 258zz).
        epsg: u32,
        /// The zone, 1 to 60.
        zone: u8,
        /// The hemisphere (false northing).
        hemisphere: Hemisphere,
    },
    /// Web Mercator (EPSG:3857), x and y in metres.
    WebMercator,
    /// One of the other projected grids (LAEA Europe, LCC Europe, Lambert-93,
    /// World Mercator), x (easting) and y (northing) in metres. Built by [`Crs::from_epsg`]
    /// (or parsing), which knows the codes.
    #[non_exhaustive]
    Projected {
        /// The EPSG code (3035, 3034, 2154 or 3395).
        epsg: u32,
    },
}

/// A projected grid beyond UTM and Web Mercator ([`PROJECTED`]).
struct ProjectedGrid {
    /// The EPSG code.
    epsg: u32,
    /// EPSG's name.
    name: &'static str,
    /// PROJ's definition, on the code's ellipsoid.
    definition: &'static str,
    /// The names of its WKT without an authority, normalised (GDAL's and ESRI's).
    wkt_names: &'static [&'static str],
}

/// The projected grids beyond UTM and Web Mercator. ETRS89 and RGF93 are taken as WGS84
/// (they agree to within about a metre, as for the ETRS89 UTM zones); GRS80 and WGS84 differ
/// by 0.1 mm in their semi-minor axes.
const PROJECTED: &[ProjectedGrid] = &[
    ProjectedGrid {
        epsg: 3035,
        name: "ETRS89-extended / LAEA Europe",
        definition: "+proj=laea +lat_0=52 +lon_0=10 +x_0=4321000 +y_0=3210000 +ellps=GRS80 \
                     +units=m +no_defs",
        wkt_names: &[
            "etrs89_extended_laea_europe",
            "etrs89_laea_europe",
            "etrs_1989_laea",
        ],
    },
    ProjectedGrid {
        epsg: 3034,
        name: "ETRS89-extended / LCC Europe",
        definition: "+proj=lcc +lat_0=52 +lon_0=10 +lat_1=35 +lat_2=65 +x_0=4000000 \
                     +y_0=2800000 +ellps=GRS80 +units=m +no_defs",
        wkt_names: &[
            "etrs89_extended_lcc_europe",
            "etrs89_lcc_europe",
            "etrs_1989_lcc",
        ],
    },
    ProjectedGrid {
        epsg: 2154,
        name: "RGF93 v1 / Lambert-93",
        definition: "+proj=lcc +lat_0=46.5 +lon_0=3 +lat_1=49 +lat_2=44 +x_0=700000 \
                     +y_0=6600000 +ellps=GRS80 +units=m +no_defs",
        wkt_names: &[
            "rgf93_v1_lambert_93",
            "rgf93_lambert_93",
            "rgf_1993_lambert_93",
        ],
    },
    ProjectedGrid {
        epsg: 3395,
        name: "WGS 84 / World Mercator",
        definition: "+proj=merc +lon_0=0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs",
        wkt_names: &["wgs_84_world_mercator", "wgs_1984_world_mercator"],
    },
];

/// The [`PROJECTED`] grid of an EPSG code.
fn projected_grid(code: u32) -> Option<&'static ProjectedGrid> {
    PROJECTED.iter().find(|grid| grid.epsg == code)
}

/// The geographic CRSs read as WGS84: (EPSG code, name).
const GEOGRAPHIC: &[(u32, &str)] = &[
    (4326, "WGS 84"),
    (4258, "ETRS89"),
    (7844, "GDA2020"),
    (4167, "NZGD2000"),
    (6668, "JGD2011"),
    (4490, "China Geodetic Coordinate System 2000"),
    (4674, "SIRGAS 2000"),
];

/// The semi-major axis of WGS84 and the sphere of Web Mercator, in metres.
pub(crate) const WGS84_A: f64 = 6_378_137.0;
/// The highest latitude of Web Mercator's square world, in degrees.
const WEB_MERCATOR_MAX_LATITUDE: f64 = 85.051_128_779_806_6;

fn unsupported(crs: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::UnsupportedCrs {
        crs: crs.into(),
        reason: reason.into(),
    }
}

impl Crs {
    /// WGS 84 longitude/latitude, EPSG:4326.
    pub const WGS84: Crs = Crs::Geographic { epsg: 4326 };

    /// The CRS of an EPSG code.
    ///
    /// # Errors
    /// [`Error::UnsupportedCrs`] naming the code for any other CRS.
    pub fn from_epsg(code: u32) -> Result<Crs> {
        if GEOGRAPHIC.iter().any(|&(epsg, _)| epsg == code) {
            return Ok(Crs::Geographic { epsg: code });
        }
        let utm = |base: u32, hemisphere, zones: std::ops::RangeInclusive<u32>| {
            let zone = code.checked_sub(base)?;
            zones.contains(&zone).then_some(Crs::Utm {
                epsg: code,
                zone: zone as u8,
                hemisphere,
            })
        };
        if let Some(crs) = utm(32600, Hemisphere::North, 1..=60)
            .or_else(|| utm(32700, Hemisphere::South, 1..=60))
            .or_else(|| utm(25800, Hemisphere::North, 28..=38))
        {
            return Ok(crs);
        }
        match code {
            3857 | 900_913 | 3785 => Ok(Crs::WebMercator),
            _ if projected_grid(code).is_some() => Ok(Crs::Projected { epsg: code }),
            _ => Err(unsupported(
                format!("EPSG:{code}"),
                "supported: geographic EPSG:4326 (and WGS84-equivalent 4258, 7844, 4167, 6668, \
                 4490, 4674), UTM EPSG:326zz/327zz/258zz, web mercator EPSG:3857, LAEA Europe \
                 EPSG:3035, LCC Europe EPSG:3034, Lambert-93 EPSG:2154, world mercator \
                 EPSG:3395",
            )),
        }
    }

    /// The EPSG code.
    #[must_use]
    pub fn epsg(&self) -> u32 {
        match self {
            Crs::Geographic { epsg } | Crs::Utm { epsg, .. } | Crs::Projected { epsg } => *epsg,
            Crs::WebMercator => 3857,
        }
    }

    /// Whether coordinates are longitude/latitude in degrees.
    #[must_use]
    pub fn is_geographic(&self) -> bool {
        matches!(self, Crs::Geographic { .. })
    }

    /// A human-readable name, e.g. `"WGS 84 / UTM zone 33N"`.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Crs::Geographic { epsg } => GEOGRAPHIC
                .iter()
                .find(|(code, _)| code == epsg)
                .map_or_else(|| format!("EPSG:{epsg}"), |(_, name)| (*name).to_owned()),
            Crs::Utm {
                epsg,
                zone,
                hemisphere,
            } => {
                let datum = if *epsg / 100 == 258 {
                    "ETRS89"
                } else {
                    "WGS 84"
                };
                let letter = match hemisphere {
                    Hemisphere::North => 'N',
                    Hemisphere::South => 'S',
                };
                format!("{datum} / UTM zone {zone}{letter}")
            }
            Crs::WebMercator => "WGS 84 / Pseudo-Mercator".to_owned(),
            Crs::Projected { epsg } => projected_grid(*epsg)
                .map_or_else(|| format!("EPSG:{epsg}"), |grid| grid.name.to_owned()),
        }
    }

    /// The unit of the horizontal coordinates: `"degree"` or `"metre"`.
    #[must_use]
    pub fn horizontal_unit(&self) -> &'static str {
        if self.is_geographic() {
            "degree"
        } else {
            "metre"
        }
    }

    /// Reads the CRS of a WKT text (a `.prj` sidecar): WKT1 (`GEOGCS`, `PROJCS`, also ESRI's
    /// names such as `GCS_WGS_1984` and `WGS_1984_UTM_Zone_33N`) or WKT2 (`GEOGCRS`,
    /// `PROJCRS`). A top-level `AUTHORITY["EPSG", ...]` or `ID["EPSG", ...]` decides; else the
    /// name.
    ///
    /// # Errors
    /// [`Error::UnsupportedCrs`] for malformed WKT or a CRS this crate does not support, naming
    /// the WKT's name.
    pub fn from_wkt(text: &str) -> Result<Crs> {
        let root = wkt::parse(text)?;
        let keyword = root.keyword.to_ascii_uppercase();
        let root = match keyword.as_str() {
            "COMPD_CS" | "COMPOUNDCRS" => root
                .children()
                .next()
                .ok_or_else(|| unsupported("wkt", "compound crs without a horizontal crs"))?,
            _ => &root,
        };
        let keyword = root.keyword.to_ascii_uppercase();
        let name = root.name().unwrap_or_default();
        let shown = || format!("{keyword}[{:?}]", truncated(name));
        let projected = match keyword.as_str() {
            "PROJCS" | "PROJCRS" | "PROJECTEDCRS" => true,
            "GEOGCS" | "GEOGCRS" | "GEODCRS" | "GEOGRAPHICCRS" | "GEODETICCRS" => false,
            _ => return Err(unsupported(shown(), "not a geographic or projected crs")),
        };
        // Before the EPSG code or the name decides: a WKT that names a code but another prime
        // meridian or unit is refused, never read as the code's Greenwich degrees.
        check_wkt_units(root, projected).map_err(|reason| unsupported(shown(), reason))?;
        if let Some(code) = root.epsg_authority() {
            return Crs::from_epsg(code).map_err(|_| {
                unsupported(
                    format!("{} (EPSG:{code})", shown()),
                    "crs not supported (see Crs)",
                )
            });
        }
        let normal = normalise(name);
        let found = if projected {
            crs_of_projected_name(&normal)
        } else {
            geographic_of_name(&normal).or_else(|| {
                // An unnamed or oddly named geographic CRS on the WGS84 datum.
                root.child("DATUM")
                    .and_then(|d| d.name())
                    .and_then(|d| geographic_of_name(&normalise(d)))
            })
        };
        found.ok_or_else(|| unsupported(shown(), "no epsg authority and an unknown name"))
    }
}

/// The keywords of a projected CRS's base geographic CRS (WKT1 and WKT2).
const BASE_GEOGRAPHIC: [&str; 5] = ["GEOGCS", "BASEGEOGCRS", "BASEGEODCRS", "GEOGCRS", "GEODCRS"];

/// Why a WKT cannot be read as one of the supported CRSs, whose longitudes run from Greenwich
/// in degrees and whose projected coordinates are metres: a prime meridian other than
/// Greenwich (`PRIMEM["Paris", 2.337]`), an angular unit other than the degree
/// (`UNIT["grad", 0.0157]`), or a projected CRS's linear unit other than the metre. The CRS
/// is refused rather than applied (the DEM would be misplaced by the meridian's offset, or
/// its coordinates read in the wrong unit).
fn check_wkt_units(root: &wkt::Node, projected: bool) -> std::result::Result<(), String> {
    let geographic = if projected {
        root.children().find(|n| {
            BASE_GEOGRAPHIC
                .iter()
                .any(|k| n.keyword.eq_ignore_ascii_case(k))
        })
    } else {
        Some(root)
    };
    if let Some(geographic) = geographic {
        if let Some(meridian) = geographic
            .child("PRIMEM")
            .or_else(|| geographic.child("PRIMEMERIDIAN"))
        {
            let name = truncated(meridian.name().unwrap_or_default());
            match meridian.number(1) {
                Some(0.0) => {}
                Some(longitude) => {
                    return Err(format!(
                        "prime meridian {name:?} at {longitude} is not greenwich (longitudes from another meridian are not read: give the dem in a crs on greenwich)"
                    ));
                }
                None => return Err(format!("prime meridian {name:?} has no longitude")),
            }
        }
        for unit in units_of(geographic, &["UNIT", "ANGLEUNIT"]) {
            let name = truncated(unit.name().unwrap_or_default());
            match unit.number(1) {
                Some(radians) if (radians / DEGREE_RADIANS - 1.0).abs() < 1e-9 => {}
                radians => {
                    return Err(format!(
                        "angular unit {name:?} ({} rad) is not the degree (only degrees are read)",
                        radians.map_or_else(|| "no factor".to_owned(), |r| r.to_string())
                    ));
                }
            }
        }
    }
    if projected {
        for unit in units_of(root, &["UNIT", "LENGTHUNIT"]) {
            let name = truncated(unit.name().unwrap_or_default());
            match unit.number(1) {
                Some(metres) if (metres - 1.0).abs() < 1e-12 => {}
                metres => {
                    return Err(format!(
                        "linear unit {name:?} ({} m) is not the metre (only metres are read)",
                        metres.map_or_else(|| "no factor".to_owned(), |m| m.to_string())
                    ));
                }
            }
        }
    }
    Ok(())
}

/// One degree in radians, as WKT writes the degree's factor (0.0174532925199433).
const DEGREE_RADIANS: f64 = std::f64::consts::PI / 180.0;

/// The unit nodes (`keywords`) of a CRS node: its own, and those of its axes (WKT2).
fn units_of<'a>(node: &'a wkt::Node, keywords: &'a [&str]) -> impl Iterator<Item = &'a wkt::Node> {
    let is_unit = move |n: &&wkt::Node| keywords.iter().any(|k| n.keyword.eq_ignore_ascii_case(k));
    node.children().filter(is_unit).chain(
        node.children()
            .filter(|n| n.keyword.eq_ignore_ascii_case("AXIS"))
            .flat_map(move |axis| axis.children().filter(is_unit)),
    )
}

/// Lowercase, every run of non-alphanumerics one `_`.
fn normalise(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_owned()
}

fn geographic_of_name(normal: &str) -> Option<Crs> {
    let code = match normal.trim_start_matches("gcs_").trim_start_matches("d_") {
        "wgs_1984" | "wgs_84" | "wgs84" | "world_geodetic_system_1984" => 4326,
        "etrs_1989" | "etrs89" | "european_terrestrial_reference_system_1989" => 4258,
        "gda2020" | "gda_2020" | "geocentric_datum_of_australia_2020" => 7844,
        "nzgd_2000" | "nzgd2000" | "new_zealand_geodetic_datum_2000" => 4167,
        "jgd_2011" | "jgd2011" | "japanese_geodetic_datum_2011" => 6668,
        "china_geodetic_coordinate_system_2000" | "cgcs2000" => 4490,
        "sirgas_2000" | "sirgas2000" => 4674,
        _ => return None,
    };
    Some(Crs::Geographic { epsg: code })
}

fn crs_of_projected_name(normal: &str) -> Option<Crs> {
    if let Some(grid) = PROJECTED
        .iter()
        .find(|grid| grid.wkt_names.contains(&normal))
    {
        return Some(Crs::Projected { epsg: grid.epsg });
    }
    if normal.contains("web_mercator") || normal.contains("pseudo_mercator") {
        return Some(Crs::WebMercator);
    }
    let (datum, rest) = normal.split_once("utm_zone_")?;
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    let zone: u32 = digits.parse().ok()?;
    let south = match &rest[digits.len()..] {
        "n" | "" | "north" | "_north" => false,
        "s" | "south" | "_south" => true,
        _ => return None,
    };
    let base = if datum.starts_with("wgs") {
        if south { 32700 } else { 32600 }
    } else if datum.starts_with("etrs") && !south {
        25800
    } else {
        return None;
    };
    Crs::from_epsg(base + zone).ok()
}

impl fmt::Display for Crs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "EPSG:{}", self.epsg())
    }
}

impl FromStr for Crs {
    type Err = Error;

    /// `"EPSG:4326"` (any case), `"urn:ogc:def:crs:EPSG::4326"`, or `"OGC:CRS84"` (WGS 84
    /// longitude/latitude).
    fn from_str(text: &str) -> Result<Crs> {
        let trimmed = text.trim();
        let upper = trimmed.to_ascii_uppercase();
        if upper == "OGC:CRS84" || upper == "URN:OGC:DEF:CRS:OGC:1.3:CRS84" {
            return Ok(Crs::WGS84);
        }
        let code = upper
            .strip_prefix("EPSG:")
            .or_else(|| upper.strip_prefix("URN:OGC:DEF:CRS:EPSG::"))
            .and_then(|code| code.trim().parse::<u32>().ok())
            .ok_or_else(|| {
                unsupported(
                    truncated(trimmed),
                    "write a crs as \"EPSG:<code>\", e.g. \"EPSG:4326\"",
                )
            })?;
        Crs::from_epsg(code)
    }
}

impl TryFrom<String> for Crs {
    type Error = Error;
    fn try_from(text: String) -> Result<Crs> {
        text.parse()
    }
}

impl From<Crs> for String {
    fn from(crs: Crs) -> String {
        crs.to_string()
    }
}

/// Checks that a geographic extent from `west` to `east` (degrees) does not cross the
/// antimeridian: both within [-180, 180]. A DEM whose extent runs from 179 to 181 degrees, or
/// a space from 179.9 to 180.1, is refused in these words instead of failing later on a point
/// that wrapped to -179.9 ("outside the grid extent [179, 181]"). `what` names the extent.
///
/// # Errors
/// [`Error::AcrossAntimeridian`].
pub fn check_no_antimeridian(what: &str, west: f64, east: f64) -> Result<()> {
    if (-180.0..=180.0).contains(&west) && (-180.0..=180.0).contains(&east) && west <= east {
        Ok(())
    } else {
        Err(Error::AcrossAntimeridian {
            what: what.to_owned(),
            west,
            east,
        })
    }
}

/// Checks a longitude/latitude pair in degrees.
///
/// # Errors
/// [`Error::GeographicOutOfRange`] for a latitude outside [-90, 90], a longitude outside
/// [-360, 360] or a non-finite value.
pub fn check_geographic(longitude: f64, latitude: f64) -> Result<()> {
    if longitude.is_finite()
        && latitude.is_finite()
        && (-90.0..=90.0).contains(&latitude)
        && (-360.0..=360.0).contains(&longitude)
    {
        Ok(())
    } else {
        Err(Error::GeographicOutOfRange {
            longitude,
            latitude,
        })
    }
}

/// A proj4rs longitude/latitude definition on the WGS84 ellipsoid.
pub(crate) fn wgs84_proj() -> Result<Proj> {
    proj_of("+proj=longlat +ellps=WGS84 +no_defs")
}

pub(crate) fn proj_of(definition: &str) -> Result<Proj> {
    Proj::from_proj_string(definition).map_err(|e| Error::Projection {
        x: f64::NAN,
        y: f64::NAN,
        reason: format!("{definition}: {e}"),
    })
}

/// Runs a proj4rs transform of one point; angles in radians on the geographic side.
pub(crate) fn run_proj(from: &Proj, to: &Proj, x: f64, y: f64) -> Result<(f64, f64)> {
    let mut point = (x, y, 0.0);
    proj4rs::transform::transform(from, to, &mut point).map_err(|e| Error::Projection {
        x,
        y,
        reason: e.to_string(),
    })?;
    if point.0.is_finite() && point.1.is_finite() {
        Ok((point.0, point.1))
    } else {
        Err(Error::Projection {
            x,
            y,
            reason: "the projection gives a non-finite point".to_owned(),
        })
    }
}

/// Converts coordinates of one [`Crs`] to and from WGS84 longitude/latitude (degrees).
///
/// Built once per CRS (the projection definitions are parsed here), then cheap per point.
#[derive(Debug, Clone)]
pub struct CrsTransform {
    crs: Crs,
    /// (the CRS's projection, WGS84 longitude/latitude) for UTM and the other proj4rs grids.
    utm: Option<(Proj, Proj)>,
}

impl CrsTransform {
    /// The transform of `crs`.
    ///
    /// # Errors
    /// [`Error::Projection`] if the projection cannot be set up (not expected).
    pub fn new(crs: Crs) -> Result<Self> {
        let utm = match crs {
            Crs::Utm {
                zone, hemisphere, ..
            } => {
                let south = match hemisphere {
                    Hemisphere::North => "",
                    Hemisphere::South => " +south",
                };
                Some((
                    proj_of(&format!(
                        "+proj=utm +zone={zone}{south} +ellps=WGS84 +units=m +no_defs"
                    ))?,
                    wgs84_proj()?,
                ))
            }
            Crs::Projected { epsg } => {
                let grid = projected_grid(epsg).ok_or_else(|| Error::Projection {
                    x: f64::NAN,
                    y: f64::NAN,
                    reason: format!("EPSG:{epsg} has no projection definition"),
                })?;
                Some((proj_of(grid.definition)?, wgs84_proj()?))
            }
            Crs::Geographic { .. } | Crs::WebMercator => None,
        };
        Ok(Self { crs, utm })
    }

    /// The CRS.
    #[must_use]
    pub fn crs(&self) -> Crs {
        self.crs
    }

    /// The WGS84 longitude/latitude (degrees) of a point in the CRS.
    ///
    /// # Errors
    /// [`Error::GeographicOutOfRange`] for a geographic point out of range,
    /// [`Error::Projection`] for a point the projection cannot invert.
    pub fn to_wgs84(&self, x: f64, y: f64) -> Result<Point2<f64>> {
        match (&self.crs, &self.utm) {
            (Crs::Geographic { .. }, _) => {
                check_geographic(x, y)?;
                Ok(Point2::new(x, y))
            }
            (Crs::WebMercator, _) => {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(Error::NonFiniteCoordinate { x, y });
                }
                let longitude = (x / WGS84_A).to_degrees();
                let latitude =
                    (2.0 * (y / WGS84_A).exp().atan() - std::f64::consts::FRAC_PI_2).to_degrees();
                check_geographic(longitude, latitude)?;
                Ok(Point2::new(longitude, latitude))
            }
            (_, Some((utm, geographic))) => {
                let (lambda, phi) = run_proj(utm, geographic, x, y)?;
                Ok(Point2::new(lambda.to_degrees(), phi.to_degrees()))
            }
            (Crs::Utm { .. } | Crs::Projected { .. }, None) => Err(Error::Projection {
                x,
                y,
                reason: "projection not set up".to_owned(),
            }),
        }
    }

    /// The point in the CRS of a WGS84 longitude/latitude (degrees).
    ///
    /// # Errors
    /// [`Error::GeographicOutOfRange`], [`Error::Projection`] (e.g. beyond Web Mercator's
    /// +-85.05 degrees).
    pub fn from_wgs84(&self, longitude: f64, latitude: f64) -> Result<Point2<f64>> {
        check_geographic(longitude, latitude)?;
        match (&self.crs, &self.utm) {
            (Crs::Geographic { .. }, _) => Ok(Point2::new(longitude, latitude)),
            (Crs::WebMercator, _) => {
                if latitude.abs() > WEB_MERCATOR_MAX_LATITUDE {
                    return Err(Error::Projection {
                        x: longitude,
                        y: latitude,
                        reason: "web mercator ends at latitude +-85.05 degrees".to_owned(),
                    });
                }
                let phi = latitude.to_radians();
                let y = WGS84_A * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan().ln();
                Ok(Point2::new(WGS84_A * longitude.to_radians(), y))
            }
            (_, Some((utm, geographic))) => {
                let (x, y) = run_proj(
                    geographic,
                    utm,
                    longitude.to_radians(),
                    latitude.to_radians(),
                )?;
                Ok(Point2::new(x, y))
            }
            (Crs::Utm { .. } | Crs::Projected { .. }, None) => Err(Error::Projection {
                x: longitude,
                y: latitude,
                reason: "projection not set up".to_owned(),
            }),
        }
    }
}

/// A minimal WKT reader: nested `KEYWORD[arg, ...]` nodes (or parentheses).
mod wkt {
    use super::{Result, truncated, unsupported};

    /// An argument of a node.
    pub(super) enum Arg {
        Text(String),
        Number(String),
        Node(Node),
    }

    pub(super) struct Node {
        pub(super) keyword: String,
        pub(super) args: Vec<Arg>,
    }

    /// Nesting deeper than this is refused (a corrupt file must not overflow the stack).
    const MAX_DEPTH: usize = 32;

    impl Node {
        pub(super) fn name(&self) -> Option<&str> {
            match self.args.first() {
                Some(Arg::Text(text)) => Some(text),
                _ => None,
            }
        }

        pub(super) fn children(&self) -> impl Iterator<Item = &Node> {
            self.args.iter().filter_map(|arg| match arg {
                Arg::Node(node) => Some(node),
                _ => None,
            })
        }

        /// The argument at `index` as a number, if it is one.
        pub(super) fn number(&self, index: usize) -> Option<f64> {
            match self.args.get(index) {
                Some(Arg::Number(text)) => text.trim().parse().ok(),
                _ => None,
            }
        }

        pub(super) fn child(&self, keyword: &str) -> Option<&Node> {
            self.children()
                .find(|n| n.keyword.eq_ignore_ascii_case(keyword))
        }

        /// The code of a direct `AUTHORITY["EPSG", "code"]` or `ID["EPSG", code]` child.
        pub(super) fn epsg_authority(&self) -> Option<u32> {
            self.children()
                .filter(|n| {
                    n.keyword.eq_ignore_ascii_case("AUTHORITY")
                        || n.keyword.eq_ignore_ascii_case("ID")
                })
                .find_map(|n| match (n.args.first(), n.args.get(1)) {
                    (Some(Arg::Text(authority)), Some(Arg::Text(code) | Arg::Number(code)))
                        if authority.eq_ignore_ascii_case("EPSG") =>
                    {
                        code.trim().parse().ok()
                    }
                    _ => None,
                })
        }
    }

    pub(super) fn parse(text: &str) -> Result<Node> {
        let mut parser = Parser {
            chars: text.trim_start_matches('\u{feff}').chars().peekable(),
        };
        parser.skip_space();
        let node = parser.node(0)?;
        parser.skip_space();
        match parser.chars.peek() {
            None => Ok(node),
            Some(_) => Err(unsupported("wkt", "text after the end of the crs")),
        }
    }

    struct Parser<'a> {
        chars: std::iter::Peekable<std::str::Chars<'a>>,
    }

    impl Parser<'_> {
        fn skip_space(&mut self) {
            while self.chars.peek().is_some_and(|c| c.is_whitespace()) {
                self.chars.next();
            }
        }

        fn word(&mut self) -> String {
            let mut word = String::new();
            while let Some(&c) = self.chars.peek() {
                if c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '-' || c == '+' {
                    word.push(c);
                    self.chars.next();
                } else {
                    break;
                }
            }
            word
        }

        fn node(&mut self, depth: usize) -> Result<Node> {
            if depth > MAX_DEPTH {
                return Err(unsupported("wkt", "nested too deeply"));
            }
            let keyword = self.word();
            if keyword.is_empty() || !keyword.starts_with(|c: char| c.is_ascii_alphabetic()) {
                return Err(unsupported("wkt", "expected a keyword such as GEOGCS"));
            }
            self.skip_space();
            let close = match self.chars.next() {
                Some('[') => ']',
                Some('(') => ')',
                _ => {
                    return Err(unsupported(
                        "wkt",
                        format!("expected [ after {}", truncated(&keyword)),
                    ));
                }
            };
            let mut args = Vec::new();
            loop {
                self.skip_space();
                match self.chars.peek() {
                    Some(&c) if c == close => {
                        self.chars.next();
                        break;
                    }
                    Some('"') => {
                        self.chars.next();
                        let mut text = String::new();
                        loop {
                            match self.chars.next() {
                                Some('"') if self.chars.peek() == Some(&'"') => {
                                    self.chars.next();
                                    text.push('"');
                                }
                                Some('"') => break,
                                Some(c) => text.push(c),
                                None => return Err(unsupported("wkt", "unterminated string")),
                            }
                        }
                        args.push(Arg::Text(text));
                    }
                    Some(c) if c.is_ascii_digit() || *c == '-' || *c == '+' || *c == '.' => {
                        args.push(Arg::Number(self.word()));
                    }
                    Some(c) if c.is_ascii_alphabetic() => {
                        // A nested node, or a bare enumeration value (WKT2's `east`).
                        let mut probe = self.chars.clone();
                        while probe
                            .peek()
                            .is_some_and(|c| c.is_ascii_alphanumeric() || *c == '_')
                        {
                            probe.next();
                        }
                        while probe.peek().is_some_and(|c| c.is_whitespace()) {
                            probe.next();
                        }
                        if matches!(probe.peek(), Some('[' | '(')) {
                            args.push(Arg::Node(self.node(depth + 1)?));
                        } else {
                            args.push(Arg::Text(self.word()));
                        }
                    }
                    Some(_) => return Err(unsupported("wkt", "unexpected character")),
                    None => {
                        return Err(unsupported(
                            "wkt",
                            format!("unclosed {}", truncated(&keyword)),
                        ));
                    }
                }
                self.skip_space();
                match self.chars.peek() {
                    Some(',') => {
                        self.chars.next();
                    }
                    Some(&c) if c == close => {}
                    Some(_) => return Err(unsupported("wkt", "expected , or a closing bracket")),
                    None => {
                        return Err(unsupported(
                            "wkt",
                            format!("unclosed {}", truncated(&keyword)),
                        ));
                    }
                }
            }
            Ok(Node { keyword, args })
        }
    }
}
