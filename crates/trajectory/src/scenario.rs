//! Scenarios: the planning space, the terrain, the UAV, the uncertain parameters and the
//! threats of one planning problem, as a TOML or JSON file describes them
//! (`docs/scenario.md` documents every field).
//!
//! Every field is optional; a missing field takes the value of [`Scenario::paper`], the
//! paper's scenario (Tables 2 and 3, Section 6). Inside a `[threats]` table a missing kind is an
//! empty list, so a file that lists two thunderstorms has exactly those two threats. Unknown
//! keys are errors. Bad values are typed errors naming the field ([`Scenario::validate`]);
//! distributions are checked while they are parsed (a negative `sigma` or `a >= b` is a parse
//! error at its line).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};
use std::path::{Path, PathBuf};

use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};
use skyfront_geometry::{
    CellSampling, Crs, GridSpec, HeightLookup, LengthUnit, NoDataPolicy, PeakTerrain, Resampling,
    ThreatKind,
};
use skyfront_uncertain::{Distribution, Exponential, Linear, Normal, UncertaintyDistribution};

use crate::decision::ChoiceRule;
use crate::error::{Result, TrajectoryError};
use crate::flight::MissionTable;
use crate::georef::{SpaceExtent, space_extent_of};
use crate::objective::ObjectiveSet;

/// The most intermediate nodes a trajectory may have (`nodes`; docs/limits.md).
pub const MAX_NODES: usize = 10_000;
/// The most inner points per segment of the threat degree (`sampling.threat_points_per_segment`).
pub const MAX_THREAT_POINTS_PER_SEGMENT: usize = 10_000;
/// The most altitude checks per segment (`sampling.terrain_checks_per_segment`).
pub const MAX_TERRAIN_CHECKS_PER_SEGMENT: usize = 10_000;
/// The most threats of all kinds together.
pub const MAX_THREATS: usize = 10_000;
/// The most sampled points of one trajectory evaluation, `(nodes + 1) x (threat points +
/// terrain checks)`: bounds the work and the buffers of one evaluation.
pub const MAX_POINTS_PER_EVALUATION: usize = 10_000_000;
/// The largest scenario file read (64 MiB; an inline grid of a few million cells fits).
pub const MAX_SCENARIO_FILE_BYTES: u64 = 64 << 20;
/// The memory a run may be estimated to need ([`Scenario::memory_estimate`]): 4 GiB.
pub const MEMORY_CEILING: u64 = 4 << 30;

/// One planning problem: everything the UMOTP of Section 3 needs.
///
/// ```
/// use skyfront_trajectory::Scenario;
/// let paper = Scenario::paper();
/// let text = paper.to_toml_string()?;
/// assert_eq!(Scenario::from_toml_str(&text)?, paper);
/// let edited = Scenario::from_toml_str("nodes = 30\n[uav]\nmax_length = 250.0")?;
/// assert_eq!((edited.nodes, edited.uav.max_length), (30, 250.0));
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// A free-form name for reports.
    pub name: String,
    /// The unit of every length of the scenario (coordinates, altitudes, lengths, radii,
    /// distances). The paper works in kilometres; terrain files in another unit are converted.
    pub unit: LengthUnit,
    /// The coordinate reference system of every horizontal coordinate of the file (start,
    /// target, threat centres, `[space] x` and `y`): `"EPSG:4326"` for longitude (x) and
    /// latitude (y) in degrees, or a UTM code for metres. Absent: a bare planar frame in
    /// `unit`. With a crs, planning happens in a local frame ([`Scenario::localize`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crs: Option<Crs>,
    /// The planning space: the box the trajectory nodes live in.
    pub space: PlanningSpace,
    /// Whether the space's x and y are as written or the DEM's extent (a georeferenced file
    /// that leaves them out); set by the file readers.
    #[serde(skip)]
    pub space_extent: SpaceExtent,
    /// The terrain and its height lookup.
    pub terrain: TerrainSource,
    /// The start point `P_0 = (x, y, h)`.
    #[serde(deserialize_with = "exact::point3")]
    pub start: Point3<f64>,
    /// The target point `P_{N+1} = (x, y, h)`.
    #[serde(deserialize_with = "exact::point3")]
    pub target: Point3<f64>,
    /// The UAV's manoeuvrability limits (Table 2).
    pub uav: UavLimits,
    /// The number `N` of intermediate trajectory nodes (the decision vector has `3 N`
    /// coordinates, the trajectory `N + 1` segments).
    pub nodes: usize,
    /// The uncertain fuel parameters of f1 (Section 3.3.1).
    pub fuel: FuelModel,
    /// The uncertain concealment parameters of f2 (Section 3.3.2).
    pub concealment: ConcealmentModel,
    /// The uncertain threats of f3 (Sections 3.2.1 and 3.3.3, Table 3).
    #[serde(default = "Threats::paper")]
    pub threats: Threats,
    /// Sampling of the segments for the threat degree and the terrain check. Absent from a
    /// file: [`Sampling::default`] (the exact altitude check), not the paper scenario's.
    #[serde(default)]
    pub sampling: Sampling,
    /// The readings of the paper's formulas where the text is ambiguous (docs/paper-readings.md).
    pub readings: Readings,
    /// The deterministic model to minimise (default: the six objectives of the E-sigma model).
    pub objectives: ObjectiveSet,
    /// Chance constraints on the threats, beyond the paper (off by default).
    pub chance_constraints: ChanceConstraints,
    /// What `skyfront plan` (and `skyfront-mission`) does with the solved scenario: the
    /// geographic anchor of the map and the decision rules. Absent from a file: empty.
    #[serde(skip_serializing_if = "PlanTable::is_empty")]
    pub plan: PlanTable,
    /// The vehicle that flies the solutions and how its missions start and end
    /// ([`crate::flight::MissionTable`], docs/scenario.md). Absent from a file: the defaults.
    #[serde(skip_serializing_if = "MissionTable::is_default")]
    pub mission: MissionTable,
    /// No-fly zones (`[airspace]`, beyond the paper): the `no_fly` constraint family.
    /// Absent from a file: none.
    #[serde(skip_serializing_if = "crate::airspace::AirspaceTable::is_empty")]
    pub airspace: crate::airspace::AirspaceTable,
    /// The directory that relative terrain paths start from (the scenario file's directory
    /// when read with [`Scenario::from_path`]; the working directory otherwise).
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

impl Default for Scenario {
    /// The paper's scenario, [`Scenario::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// The `[plan]` table of a scenario file: how its solutions are placed on the Earth and chosen
/// (docs/plan.md).
///
/// ```toml
/// [plan]
/// geographic_origin = { latitude = 47.37, longitude = 8.54, altitude = 400.0 }
///
/// [[plan.choices]]
/// rule = "knee"
/// label = "knee"
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanTable {
    /// WGS84 position of the planar origin; enables WGS84 GeoJSON and QGroundControl missions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geographic_origin: Option<GeographicOrigin>,
    /// Decision rules replacing the paper's six ([`crate::decision::paper_choices`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<ChoiceRule>>,
}

impl PlanTable {
    /// Whether the table sets nothing (then it is left out of written files).
    pub fn is_empty(&self) -> bool {
        self.geographic_origin.is_none() && self.choices.is_none()
    }
}

/// A geographic anchor of the planar coordinates: the WGS84 position of the planar point
/// `(0, 0)` and the altitude above mean sea level of the planar height 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeographicOrigin {
    /// WGS84 latitude of the planar point (0, 0), degrees, strictly inside (-89, 89).
    pub latitude: f64,
    /// WGS84 longitude of the planar point (0, 0), degrees, in [-180, 180].
    pub longitude: f64,
    /// Altitude above mean sea level of the planar height 0, metres.
    pub altitude: f64,
}

impl GeographicOrigin {
    /// Checks that the origin can anchor a map: finite, latitude strictly inside (-89, 89)
    /// degrees (the east-west scale blows up at the poles), longitude in [-180, 180], altitude
    /// in [[`MIN_ORIGIN_ALTITUDE`], [`MAX_ORIGIN_ALTITUDE`]] metres.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidField`] naming `plan.geographic_origin.<field>`.
    pub fn validate(&self) -> Result<()> {
        if !(self.latitude.is_finite() && self.latitude.abs() < 89.0) {
            return Err(invalid(
                "plan.geographic_origin.latitude",
                self.latitude,
                "must lie strictly between -89 and 89 degrees",
            ));
        }
        if !(self.longitude.is_finite() && self.longitude.abs() <= 180.0) {
            return Err(invalid(
                "plan.geographic_origin.longitude",
                self.longitude,
                "must lie in [-180, 180] degrees",
            ));
        }
        // A mission file holds `altitude + planar height` as metres above mean sea level:
        // 1e308 would be written as such (QA of 2026-12-25). The range runs from below the
        // lowest dry land (the Dead Sea shore, -430 m) to well above the highest ground.
        if !(self.altitude.is_finite()
            && (MIN_ORIGIN_ALTITUDE..=MAX_ORIGIN_ALTITUDE).contains(&self.altitude))
        {
            return Err(invalid(
                "plan.geographic_origin.altitude",
                self.altitude,
                "must lie in [-1000, 20000] metres above mean sea level",
            ));
        }
        Ok(())
    }
}

/// The lowest [`GeographicOrigin::altitude`], metres above mean sea level.
pub const MIN_ORIGIN_ALTITUDE: f64 = -1_000.0;
/// The highest [`GeographicOrigin::altitude`], metres above mean sea level.
pub const MAX_ORIGIN_ALTITUDE: f64 = 20_000.0;

/// The planning space `[x_min, x_max] x [y_min, y_max] x [h_min, h_max]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanningSpace {
    /// `[x_min, x_max]`.
    #[serde(deserialize_with = "exact::pair")]
    pub x: [f64; 2],
    /// `[y_min, y_max]`.
    #[serde(deserialize_with = "exact::pair")]
    pub y: [f64; 2],
    /// `[h_min, h_max]`, absolute altitudes. The lower end must be `>= 0`: the concealment
    /// coefficient `sum_i H_i` must be non-negative for Theorem 1 to hold.
    #[serde(deserialize_with = "exact::pair")]
    pub h: [f64; 2],
}

impl Default for PlanningSpace {
    /// The paper's 100 km x 100 km x 7 km space.
    fn default() -> Self {
        Self {
            x: [0.0, 100.0],
            y: [0.0, 100.0],
            h: [0.0, 7.0],
        }
    }
}

impl PlanningSpace {
    /// Whether `point` lies in the closed box.
    pub fn contains(&self, point: &Point3<f64>) -> bool {
        let inside = |v: f64, [low, high]: [f64; 2]| v >= low && v <= high;
        inside(point.x, self.x) && inside(point.y, self.y) && inside(point.z, self.h)
    }
}

/// Where the terrain comes from, and how heights are read from it.
///
/// In a file, a table with a `source` key: `"peaks"`, `"random"`, `"file"`, `"inline"` or
/// `"resampled"` (written by [`Scenario::localize`], not by hand).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainSource {
    /// The built-in generator: Gaussian peaks over an undulating base
    /// ([`PeakTerrain`]), rasterised on a grid. The paper's default terrain is one.
    Peaks {
        /// The height lookup (default: the cell's value, the paper's reading of Q).
        #[serde(default)]
        lookup: HeightLookup,
        /// The grid the surface is rasterised on (default: the paper's 500 x 500 cells of
        /// 0.2 km).
        #[serde(default)]
        grid: GridSpec,
        /// How a cell's value is taken from the surface (default: its highest point).
        #[serde(default)]
        sampling: CellSampling,
        /// The analytic surface (default: the paper's, [`PeakTerrain::paper`]).
        #[serde(default)]
        surface: PeakTerrain,
    },
    /// A random multi-peak terrain drawn from a seed.
    Random {
        /// The height lookup.
        #[serde(default)]
        lookup: HeightLookup,
        /// The generator's parameters (grid included; default: its `Default`).
        #[serde(default)]
        params: skyfront_geometry::RandomTerrainParams,
        /// The seed of the generator (same seed, same terrain; default 0).
        #[serde(default)]
        seed: u64,
    },
    /// An ESRI ASCII grid (`.asc`) or a GeoTIFF (`.tif`, `.tiff`) DEM, by path (relative to the
    /// scenario file's directory).
    File {
        /// The height lookup (bilinear is the natural choice for DEM point samples).
        #[serde(default)]
        lookup: HeightLookup,
        /// The file.
        path: PathBuf,
        /// The unit of the file's coordinates and heights, converted to the scenario's unit
        /// (default: metres, the usual unit of DEMs).
        #[serde(default = "metre")]
        unit: LengthUnit,
        /// What to do with no-data cells (default: refuse the file).
        #[serde(default)]
        no_data: NoDataPolicy,
        /// The file's CRS, when the file does not state it (an `.asc` without a `.prj`); if
        /// both do they must agree.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        crs: Option<Crs>,
    },
    /// A DEM file resampled into a planning frame, by reference: the terrain of the planar
    /// scenario that [`Scenario::localize`] makes of a georeferenced one (so that the scenario
    /// names its terrain without carrying a copy of every height). Loading it reads the file
    /// again, refuses it if its [`skyfront_geometry::Dem::digest`] differs from `digest`,
    /// resamples it into the frame centred on `frame_centre` over the scenario's `[space] x`
    /// and `y` at the DEM's own cell size, as `localize` did, and refuses a grid other than
    /// `grid`; the same file gives the same heights, bit for bit.
    Resampled {
        /// The height lookup.
        #[serde(default)]
        lookup: HeightLookup,
        /// The DEM file, as the georeferenced scenario gives it (relative to the scenario
        /// file's directory).
        path: PathBuf,
        /// The unit of the file's coordinates and heights.
        #[serde(default = "metre")]
        unit: LengthUnit,
        /// What was done with no-data cells.
        #[serde(default)]
        no_data: NoDataPolicy,
        /// The file's CRS as the georeferenced scenario gives it (`terrain.crs`), if it does.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        crs: Option<Crs>,
        /// The file's content digest when it was resampled ([`skyfront_geometry::Dem::digest`]).
        digest: String,
        /// The WGS84 longitude and latitude (degrees) of the planning frame's centre: the
        /// transverse Mercator frame the DEM is resampled into, in the scenario's unit.
        frame_centre: [f64; 2],
        /// How a planning cell's height is taken from the DEM.
        resampling: Resampling,
        /// The resampled grid's geometry (checked when the file is resampled again).
        grid: GridSpec,
    },
    /// A grid given in the scenario itself.
    Inline {
        /// The height lookup.
        #[serde(default)]
        lookup: HeightLookup,
        /// The grid's geometry.
        grid: GridSpec,
        /// `columns x rows` heights, row-major, the southern row first.
        heights: Vec<f64>,
    },
}

fn metre() -> LengthUnit {
    LengthUnit::Metre
}

impl Default for TerrainSource {
    /// The paper scenario's terrain ([`PeakTerrain::paper`] on the 500 x 500 grid of
    /// 0.2 km cells, each cell its highest point, cell lookup).
    fn default() -> Self {
        TerrainSource::Peaks {
            lookup: HeightLookup::Cell,
            grid: GridSpec::default(),
            sampling: CellSampling::Maximum,
            surface: PeakTerrain::paper(),
        }
    }
}

impl TerrainSource {
    /// The height lookup of this terrain.
    pub fn lookup(&self) -> HeightLookup {
        match self {
            TerrainSource::Peaks { lookup, .. }
            | TerrainSource::Random { lookup, .. }
            | TerrainSource::File { lookup, .. }
            | TerrainSource::Resampled { lookup, .. }
            | TerrainSource::Inline { lookup, .. } => *lookup,
        }
    }
}

/// The UAV's manoeuvrability (Table 2 of the paper). Lengths in the scenario's unit, angles in
/// radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavLimits {
    /// `L_max`, the maximum trajectory length (212.13 km).
    pub max_length: f64,
    /// `L_min`, the shortest segment (1.5 km).
    pub min_segment_length: f64,
    /// `alpha_max`, the maximum turning angle (2 pi / 3).
    pub max_turning_angle: f64,
    /// `theta_max`, the maximum climb/dive angle (pi / 9).
    pub max_climb_angle: f64,
    /// `h_min`, the minimum flight altitude above the terrain (50 m = 0.05 km).
    pub min_altitude: f64,
    /// `[phi_min, phi_max]`, the window of the target approach angle ([pi / 6, pi / 2]).
    #[serde(deserialize_with = "exact::pair")]
    pub approach_angle: [f64; 2],
}

impl Default for UavLimits {
    /// Table 2 of the paper.
    fn default() -> Self {
        Self {
            max_length: 212.13,
            min_segment_length: 1.5,
            max_turning_angle: 2.0 * PI / 3.0,
            max_climb_angle: PI / 9.0,
            min_altitude: 0.05,
            approach_angle: [FRAC_PI_6, FRAC_PI_2],
        }
    }
}

/// The uncertain parameters of the fuel consumption
/// `f1 = xi_fl * sum_i L_i + xi'_fl` (Section 3.3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FuelModel {
    /// `xi_fl`, the fuel per unit length: linear L(4.36, 7.59).
    pub per_length: Distribution,
    /// `xi'_fl`, the extra fuel of other uncertain factors, added once: normal N(12.31, 2.17).
    /// Section 6 calls it lognormal, but LOGN(12.31, 2.17) has an infinite expected value;
    /// Sections 3.3.1 and 4 use the normal (docs/paper-readings.md). A lognormal whose moments are
    /// infinite is rejected.
    pub extra: Distribution,
}

impl Default for FuelModel {
    /// Section 6 of the paper (with the normal extra fuel of Sections 3.3.1 and 4).
    fn default() -> Self {
        Self {
            per_length: paper_linear(4.36, 7.59),
            extra: paper_normal(12.31, 2.17),
        }
    }
}

/// The uncertain parameters of the concealment
/// `f2 = xi_hg * sum_i H_i + xi'_hg * h_avg` (Section 3.3.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConcealmentModel {
    /// `xi_hg`, the concealment cost per unit of mean segment altitude: normal N(5.32, 2.13).
    pub per_altitude: Distribution,
    /// `xi'_hg`, the cost per unit of the planning space's mean terrain height `h_avg`:
    /// exponential E(0.27).
    pub per_mean_height: Distribution,
}

impl Default for ConcealmentModel {
    /// Section 6 of the paper.
    fn default() -> Self {
        Self {
            per_altitude: paper_normal(5.32, 2.13),
            per_mean_height: paper_exponential(0.27),
        }
    }
}

/// A thunderstorm or hail area: a vertical cylinder with an uncertain radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThunderstormThreat {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// The axis `(x_th, y_th)`.
    #[serde(deserialize_with = "exact::point2")]
    pub centre: Point2<f64>,
    /// `xi_th`, the uncertain radius.
    pub radius: Distribution,
    /// `K_th`, the threat parameter (the "Parameters" column of Table 3).
    pub k: f64,
    /// The belief degree `beta` of a chance constraint on this threat (beyond the paper):
    /// the trajectory must stay outside it with belief at least `beta`, `0 < beta < 1`.
    /// Overrides `chance_constraints.belief`; absent: that value (or no constraint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub belief: Option<f64>,
}

/// A fog or cloud area: an axis-aligned cube with an uncertain side length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CloudThreat {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// The centre `(x_cl, y_cl, h_cl)`.
    #[serde(deserialize_with = "exact::point3")]
    pub centre: Point3<f64>,
    /// `xi_cl`, the uncertain side length.
    pub side: Distribution,
    /// `K_cl`, the threat parameter.
    pub k: f64,
    /// The belief degree `beta` of a chance constraint on this threat (beyond the paper):
    /// the trajectory must stay outside it with belief at least `beta`, `0 < beta < 1`.
    /// Overrides `chance_constraints.belief`; absent: that value (or no constraint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub belief: Option<f64>,
}

/// A radar: a point source with an uncertain threat radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarThreat {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// The position `(x_rd, y_rd, h_rd)`.
    #[serde(deserialize_with = "exact::point3")]
    pub centre: Point3<f64>,
    /// `xi_rd`, the uncertain radius.
    pub radius: Distribution,
    /// `K_rd`, the threat parameter.
    pub k: f64,
    /// The belief degree `beta` of a chance constraint on this threat (beyond the paper):
    /// the trajectory must stay outside it with belief at least `beta`, `0 < beta < 1`.
    /// Overrides `chance_constraints.belief`; absent: that value (or no constraint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub belief: Option<f64>,
}

/// The threats of a scenario, any number of each kind.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Threats {
    /// Thunderstorm and hail areas.
    #[serde(default)]
    pub thunderstorms: Vec<ThunderstormThreat>,
    /// Fog and cloud areas.
    #[serde(default)]
    pub clouds: Vec<CloudThreat>,
    /// Radars.
    #[serde(default)]
    pub radars: Vec<RadarThreat>,
}

impl Threats {
    /// The threats of Table 3 and Section 6, with radar II's mean radius 7.54 of Section 6
    /// (Table 3 prints 7.45, a digit swap; docs/paper-readings.md).
    pub fn paper() -> Self {
        let storm = |name: &str, x, y, e, sigma, k| ThunderstormThreat {
            name: name.to_owned(),
            centre: Point2::new(x, y),
            radius: paper_normal(e, sigma),
            k,
            belief: None,
        };
        let cloud = |name: &str, x, y, h, a, b, k| CloudThreat {
            name: name.to_owned(),
            centre: Point3::new(x, y, h),
            side: paper_linear(a, b),
            k,
            belief: None,
        };
        let radar = |name: &str, x, y, h, e, sigma, k| RadarThreat {
            name: name.to_owned(),
            centre: Point3::new(x, y, h),
            radius: paper_normal(e, sigma),
            k,
            belief: None,
        };
        Self {
            thunderstorms: vec![
                storm("thunderstorm I", 65.13, 22.19, 5.98, 2.29, 1.28),
                storm("thunderstorm II", 69.85, 76.07, 4.02, 1.59, 0.98),
            ],
            clouds: vec![
                cloud("cloud I", 46.04, 53.06, 6.36, 6.86, 9.48, 1.19),
                cloud("cloud II", 16.70, 89.69, 5.34, 5.42, 8.22, 1.02),
            ],
            radars: vec![
                radar("radar I", 28.31, 16.25, 6.63, 4.39, 1.23, 0.94),
                radar("radar II", 83.06, 45.41, 8.46, 7.54, 2.03, 1.12),
            ],
        }
    }

    /// The total number of threats.
    pub fn len(&self) -> usize {
        self.thunderstorms.len() + self.clouds.len() + self.radars.len()
    }

    /// Whether there is no threat at all (f3 is then identically 0).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every threat, whatever its kind, in the order thunderstorms, clouds, radars (the order
    /// of the threat coefficients `A_j`).
    ///
    /// ```
    /// use skyfront_trajectory::scenario::Threats;
    /// let names: Vec<String> = Threats::paper().iter().map(|t| t.field("k")).collect();
    /// assert_eq!(names[0], "threats.thunderstorms[0].k");
    /// assert_eq!(names[5], "threats.radars[1].k");
    /// ```
    pub fn iter(&self) -> impl ExactSizeIterator<Item = ThreatEntry<'_>> + '_ {
        let storms = self
            .thunderstorms
            .iter()
            .enumerate()
            .map(|(index, t)| ThreatEntry {
                kind: ThreatKind::Cylinder,
                index,
                name: &t.name,
                centre: Point3::new(t.centre.x, t.centre.y, 0.0),
                size: &t.radius,
                k: t.k,
                belief: t.belief,
            });
        let clouds = self
            .clouds
            .iter()
            .enumerate()
            .map(|(index, t)| ThreatEntry {
                kind: ThreatKind::Cube,
                index,
                name: &t.name,
                centre: t.centre,
                size: &t.side,
                k: t.k,
                belief: t.belief,
            });
        let radars = self
            .radars
            .iter()
            .enumerate()
            .map(|(index, t)| ThreatEntry {
                kind: ThreatKind::PointSource,
                index,
                name: &t.name,
                centre: t.centre,
                size: &t.radius,
                k: t.k,
                belief: t.belief,
            });
        let all: Vec<ThreatEntry<'_>> = storms.chain(clouds).chain(radars).collect();
        all.into_iter()
    }
}

/// One threat of a scenario seen through [`Threats::iter`], whatever its kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreatEntry<'a> {
    /// The shape: [`ThreatKind::Cylinder`] for a thunderstorm, [`ThreatKind::Cube`] for a
    /// cloud, [`ThreatKind::PointSource`] for a radar.
    pub kind: ThreatKind,
    /// Its index in its own list (`threats.clouds[index]`).
    pub index: usize,
    /// Its name (may be empty).
    pub name: &'a str,
    /// Its centre; a thunderstorm's axis at height 0.
    pub centre: Point3<f64>,
    /// The uncertain size: a thunderstorm's or radar's radius, a cloud's side.
    pub size: &'a Distribution,
    /// The threat parameter `K`.
    pub k: f64,
    /// The threat's own chance-constraint belief degree, if any.
    pub belief: Option<f64>,
}

impl ThreatEntry<'_> {
    /// The key of its list in a scenario file: `thunderstorms`, `clouds` or `radars`.
    pub fn list_key(&self) -> &'static str {
        match self.kind {
            ThreatKind::Cylinder => "thunderstorms",
            ThreatKind::Cube => "clouds",
            ThreatKind::PointSource => "radars",
        }
    }

    /// The key of its uncertain size: `side` for a cloud, `radius` otherwise.
    pub fn size_key(&self) -> &'static str {
        match self.kind {
            ThreatKind::Cube => "side",
            ThreatKind::Cylinder | ThreatKind::PointSource => "radius",
        }
    }

    /// The path of one of its fields in a scenario file, e.g. `threats.radars[1].radius`.
    pub fn field(&self, key: &str) -> String {
        format!("threats.{}[{}].{key}", self.list_key(), self.index)
    }
}

/// Chance constraints on the threats (beyond the paper; off by default).
///
/// With a belief degree `beta` for threat `j` (its own `belief`, else this table's), the
/// trajectory must stay outside the threat with belief at least `beta`: for every segment,
/// `M{xi_j <= d_min} >= beta`, i.e. `d_min >= Phi_j^-1(beta)` (half of it for a cloud's side),
/// with `d_min` the threat's own distance minimised over the segment's two ends and its inner
/// equipartition points. They form a seventh constraint family
/// ([`crate::ConstraintFamily::ThreatChance`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChanceConstraints {
    /// The belief degree `beta` for every threat without its own, `0 < beta < 1`; absent: no
    /// chance constraint except on threats that set `belief` themselves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub belief: Option<f64>,
}

/// How segments are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sampling {
    /// The number of inner points per segment at which threats are evaluated and averaged
    /// (the paper cuts each segment into 6 equal parts and uses the 5 inner points: 5).
    pub threat_points_per_segment: usize,
    /// `k`, the number of equal parts of each segment at whose end points the minimum altitude
    /// is checked, segment ends included (10).
    pub terrain_checks_per_segment: usize,
    /// How the minimum altitude is checked: exactly over every terrain cell the segment
    /// crosses (the default), or at the `k + 1` sample points (the paper's reading, which
    /// [`Scenario::paper`] states explicitly).
    pub altitude_check: AltitudeCheck,
}

/// How the minimum-altitude constraint is checked along a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AltitudeCheck {
    /// At the end points of `k` equal parts (Section 3.2.2 (5)): the paper's reading, fit for
    /// reproducing its figures but not a safety check (a segment can pass below the terrain
    /// between two samples). [`Scenario::paper`] uses it.
    Sampled,
    /// Exactly, over every grid cell the segment's ground projection crosses (beyond the
    /// paper). The default: a sampled check can miss a narrow peak between two samples.
    #[default]
    Exact,
}

impl AltitudeCheck {
    /// The name written in scenario files and run summaries (`"exact"`, `"sampled"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            AltitudeCheck::Sampled => "sampled",
            AltitudeCheck::Exact => "exact",
        }
    }
}

impl Default for Sampling {
    /// 5 threat points and 10 terrain parts per segment, the exact altitude check.
    fn default() -> Self {
        Self {
            threat_points_per_segment: 5,
            terrain_checks_per_segment: 10,
            altitude_check: AltitudeCheck::Exact,
        }
    }
}

impl Sampling {
    /// The paper's sampling: [`Sampling::default`] with the sampled altitude check at the end
    /// points of 10 equal parts (Section 3.2.2 (5)), so that the paper scenario's figures stay
    /// the paper's.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            altitude_check: AltitudeCheck::Sampled,
            ..Self::default()
        }
    }
}

/// The fog/cloud threat term (docs/paper-readings.md, Section 3.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CloudTerm {
    /// `K xi / (2 d)`: Section 3.3.3's formula; the threat is worth exactly `K` on the cube's
    /// boundary (`d = xi / 2`). The default.
    #[default]
    HalfSide,
    /// `K xi / d`: Section 4's formulas, which drop the 2.
    Side,
}

/// The radar threat term (docs/paper-readings.md, Section 3.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RadarTerm {
    /// `K (xi / d)^4`, the radar equation's fourth power of the radius ratio. The default.
    #[default]
    RatioFourthPower,
    /// `K xi / d^4`.
    RadiusOverFourthPower,
}

/// How an uncertain radius or side enters the threat terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RadiusForm {
    /// `max(xi, 0)`: a radius cannot be negative, and `x^4` is monotone only on `x >= 0`, so
    /// Theorem 1 holds. The default (the effect on `E f3` is below 0.1 %).
    #[default]
    Clamped,
    /// `xi` as written. Available for the linear terms (thunderstorm, cloud, and radar with
    /// [`RadarTerm::RadiusOverFourthPower`]); `xi^4` of an unclamped radius is not a monotone
    /// function, so [`RadarTerm::RatioFourthPower`] with this form is rejected.
    Literal,
}

/// The readings of the paper's formulas that have an option, with the defaults of docs/paper-readings.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Readings {
    /// The cloud term.
    pub cloud_term: CloudTerm,
    /// The radar term.
    pub radar_term: RadarTerm,
    /// The radius clamp.
    pub radius: RadiusForm,
    /// The floor on every threat distance, in the scenario's unit (1e-3 km): a point on a
    /// threat's centre gives a large finite value, never an infinity.
    pub distance_floor: f64,
}

impl Default for Readings {
    /// the defaults of docs/paper-readings.md.
    fn default() -> Self {
        Self {
            cloud_term: CloudTerm::HalfSide,
            radar_term: RadarTerm::RatioFourthPower,
            radius: RadiusForm::Clamped,
            distance_floor: 1e-3,
        }
    }
}

// The paper's parameters are valid constants, not user input: a failure here is a bug in this
// file, caught by the tests of `Scenario::paper`.
#[allow(clippy::expect_used)]
fn paper_normal(e: f64, sigma: f64) -> Distribution {
    Normal::new(e, sigma)
        .expect("the paper's normal parameters are valid")
        .into()
}

#[allow(clippy::expect_used)]
fn paper_linear(a: f64, b: f64) -> Distribution {
    Linear::new(a, b)
        .expect("the paper's linear parameters are valid")
        .into()
}

#[allow(clippy::expect_used)]
fn paper_exponential(lambda: f64) -> Distribution {
    Exponential::new(lambda)
        .expect("the paper's exponential parameter is valid")
        .into()
}

impl Scenario {
    /// The paper's scenario: Table 2 (UAV limits), Table 3 and Section 6 (threats, uncertain
    /// parameters), N = 15, with the project's readings of what the paper leaves out
    /// (docs/paper-readings.md): start (0, 0, 0.5) and target (100, 100, 0.5) km, our synthetic terrain
    /// ([`PeakTerrain::paper`]), cell lookup, the sampled altitude check ([`Sampling::paper`]),
    /// radar II's radius N(7.54, 2.03), the normal extra fuel.
    pub fn paper() -> Self {
        Self {
            name: "paper".to_owned(),
            unit: LengthUnit::Kilometre,
            crs: None,
            space: PlanningSpace::default(),
            space_extent: SpaceExtent::Given,
            terrain: TerrainSource::default(),
            start: Point3::new(0.0, 0.0, 0.5),
            target: Point3::new(100.0, 100.0, 0.5),
            uav: UavLimits::default(),
            nodes: 15,
            fuel: FuelModel::default(),
            concealment: ConcealmentModel::default(),
            threats: Threats::paper(),
            sampling: Sampling::paper(),
            readings: Readings::default(),
            objectives: ObjectiveSet::default(),
            chance_constraints: ChanceConstraints::default(),
            plan: PlanTable::default(),
            mission: MissionTable::default(),
            airspace: crate::airspace::AirspaceTable::default(),
            base_dir: None,
        }
    }

    /// Parses a TOML scenario (no validation beyond the distributions': call
    /// [`Scenario::validate`] or build a problem).
    ///
    /// # Errors
    /// [`TrajectoryError::Parse`] naming the offending key or value and its line.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let parse_error = |e: toml::de::Error| TrajectoryError::Parse {
            format: "toml",
            message: e.to_string(),
        };
        let mut scenario: Self = toml::from_str(text).map_err(parse_error)?;
        let table: toml::Table = toml::from_str(text).map_err(parse_error)?;
        let space = table.get("space").and_then(toml::Value::as_table);
        let has = |key| space.is_some_and(|t| t.contains_key(key));
        scenario.space_extent = space_extent_of(scenario.crs.is_some(), has("x"), has("y"))?;
        Ok(scenario)
    }

    /// Parses a JSON scenario.
    ///
    /// # Errors
    /// [`TrajectoryError::Parse`].
    pub fn from_json_str(text: &str) -> Result<Self> {
        let parse_error = |e: serde_json::Error| TrajectoryError::Parse {
            format: "json",
            message: e.to_string(),
        };
        let mut scenario: Self = serde_json::from_str(text).map_err(parse_error)?;
        let value: serde_json::Value = serde_json::from_str(text).map_err(parse_error)?;
        let has = |key| value.get("space").is_some_and(|t| t.get(key).is_some());
        scenario.space_extent = space_extent_of(scenario.crs.is_some(), has("x"), has("y"))?;
        Ok(scenario)
    }

    /// Reads a scenario file, TOML (`.toml`) or JSON (`.json`) by its extension; relative
    /// terrain paths are then relative to the file's directory.
    ///
    /// # Errors
    /// [`TrajectoryError::Io`], [`TrajectoryError::UnknownFormat`], [`TrajectoryError::Parse`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let parse: fn(&str) -> Result<Self> = match extension.as_deref() {
            Some("toml") => Self::from_toml_str,
            Some("json") => Self::from_json_str,
            _ => {
                return Err(TrajectoryError::UnknownFormat {
                    path: path.to_owned(),
                });
            }
        };
        // A device (`/dev/zero`), a FIFO or a huge file is refused before it is read.
        let bytes = skyfront_geometry::read_regular_file(path, MAX_SCENARIO_FILE_BYTES).map_err(
            |error| match error {
                skyfront_geometry::Error::Io { source, .. } => TrajectoryError::Io {
                    path: path.to_owned(),
                    source,
                },
                other => TrajectoryError::Geometry(other),
            },
        )?;
        let text = String::from_utf8(bytes).map_err(|e| TrajectoryError::Parse {
            format: "utf-8",
            message: format!("{}: the file is not UTF-8 text ({e})", path.display()),
        })?;
        let mut scenario = parse(&text)?;
        scenario.base_dir = Some(
            path.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        );
        Ok(scenario)
    }

    /// The scenario as TOML, ready to edit; [`Scenario::from_toml_str`] reads it back to an
    /// equal scenario.
    ///
    /// # Errors
    /// [`TrajectoryError::Serialise`] (not expected for a scenario built by this crate).
    pub fn to_toml_string(&self) -> Result<String> {
        let error = |e: toml::ser::Error| TrajectoryError::Serialise {
            format: "toml",
            message: e.to_string(),
        };
        if self.space_extent == SpaceExtent::Terrain {
            // The DEM's extent is written as no x and y, as it was read.
            let mut table = toml::Table::try_from(self).map_err(error)?;
            if let Some(space) = table.get_mut("space").and_then(toml::Value::as_table_mut) {
                space.remove("x");
                space.remove("y");
            }
            return toml::to_string(&table).map_err(error);
        }
        toml::to_string(self).map_err(error)
    }

    /// The scenario as pretty-printed JSON.
    ///
    /// # Errors
    /// [`TrajectoryError::Serialise`].
    pub fn to_json_string(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| TrajectoryError::Serialise {
            format: "json",
            message: e.to_string(),
        })
    }

    /// A terrain path resolved against [`Scenario::base_dir`].
    pub fn resolve_path(&self, path: &Path) -> PathBuf {
        match &self.base_dir {
            Some(base) if path.is_relative() => base.join(path),
            _ => path.to_owned(),
        }
    }

    /// The DEM file of `terrain.path` resolved ([`Scenario::resolve_path`]), refused when the
    /// path is empty (which the file system reports as an unnamed "no such file").
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidOption`] naming `terrain.path`.
    pub(crate) fn dem_file(&self, path: &Path) -> Result<PathBuf> {
        if path.as_os_str().is_empty() {
            return Err(TrajectoryError::InvalidOption {
                field: "terrain.path".to_owned(),
                reason: "is empty: give the DEM file (.asc, .tif or .tiff), relative to the \
                         scenario file's folder or absolute"
                    .to_owned(),
            });
        }
        Ok(self.resolve_path(path))
    }

    /// Checks every field that does not need the terrain (the terrain checks, such as the
    /// start above the ground, happen when a [`crate::TrajectoryProblem`] is built).
    ///
    /// # Errors
    /// A [`TrajectoryError`] naming the field: [`TrajectoryError::InvalidField`],
    /// [`TrajectoryError::InvalidCount`], [`TrajectoryError::PointOutsideSpace`],
    /// [`TrajectoryError::MaxLengthTooShort`], [`TrajectoryError::InvalidDistribution`],
    /// [`TrajectoryError::UnsupportedDistribution`].
    pub fn validate(&self) -> Result<()> {
        // A georeferenced scenario's horizontal coordinates are checked when it is mapped
        // into its planning frame (Scenario::localize), which validates the result again.
        let planar = self.crs.is_none();
        let ranges = [
            ("space.x", self.space.x),
            ("space.y", self.space.y),
            ("space.h", self.space.h),
        ];
        for (name, [low, high]) in ranges.into_iter().filter(|(name, _)| {
            planar || self.space_extent == SpaceExtent::Given || *name == "space.h"
        }) {
            finite_field(&format!("{name}[0]"), low)?;
            finite_field(&format!("{name}[1]"), high)?;
            if low >= high {
                return Err(invalid(
                    &format!("{name}[1]"),
                    high,
                    "must exceed the lower end",
                ));
            }
        }
        if self.space.h[0] < 0.0 {
            return Err(invalid(
                "space.h[0]",
                self.space.h[0],
                "altitudes must be >= 0 so that the concealment coefficient sum H_i is \
                 non-negative (Theorem 1); shift the datum",
            ));
        }
        for (field, point) in [("start", &self.start), ("target", &self.target)] {
            let outside = planar && !self.space.contains(point);
            if !point.iter().all(|c| c.is_finite()) || outside {
                return Err(TrajectoryError::PointOutsideSpace {
                    field,
                    x: point.x,
                    y: point.y,
                    h: point.z,
                });
            }
        }
        if self.nodes == 0 {
            return Err(TrajectoryError::InvalidCount {
                field: "nodes".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        self.validate_sizes()?;
        self.validate_uav()?;
        if self.sampling.threat_points_per_segment == 0 {
            return Err(TrajectoryError::InvalidCount {
                field: "sampling.threat_points_per_segment".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        if self.sampling.terrain_checks_per_segment == 0 {
            return Err(TrajectoryError::InvalidCount {
                field: "sampling.terrain_checks_per_segment".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        let floor = self.readings.distance_floor;
        if !(floor.is_finite() && floor > 0.0) {
            return Err(invalid(
                "readings.distance_floor",
                floor,
                "must be finite and > 0",
            ));
        }
        self.validate_threats()?;
        self.validate_distributions()?;
        self.objectives.validate()?;
        self.mission.validate(&self.uav)?;
        self.validate_plan()
    }

    /// The sizes of docs/limits.md, checked before anything of that size is allocated.
    fn validate_sizes(&self) -> Result<()> {
        let too_large = |field: &str, value: usize, limit: usize| {
            if value > limit {
                Err(TrajectoryError::TooLarge {
                    field: field.to_owned(),
                    value: value as u64,
                    limit: limit as u64,
                    reason: String::new(),
                })
            } else {
                Ok(())
            }
        };
        let sampling = &self.sampling;
        too_large("nodes", self.nodes, MAX_NODES)?;
        too_large(
            "sampling.threat_points_per_segment",
            sampling.threat_points_per_segment,
            MAX_THREAT_POINTS_PER_SEGMENT,
        )?;
        too_large(
            "sampling.terrain_checks_per_segment",
            sampling.terrain_checks_per_segment,
            MAX_TERRAIN_CHECKS_PER_SEGMENT,
        )?;
        too_large("the number of threats", self.threats.len(), MAX_THREATS)?;
        // Each factor is bounded above, so the product cannot overflow.
        let points = (self.nodes + 1)
            * (sampling.threat_points_per_segment + sampling.terrain_checks_per_segment);
        too_large(
            "(nodes + 1) x (threat points + terrain checks per segment)",
            points,
            MAX_POINTS_PER_EVALUATION,
        )?;
        let estimate = self.memory_estimate(1);
        if estimate > MEMORY_CEILING {
            return Err(TrajectoryError::TooLarge {
                field: "the estimated memory (bytes)".to_owned(),
                value: estimate,
                limit: MEMORY_CEILING,
                reason: ": use a smaller grid, fewer threats or fewer nodes".to_owned(),
            });
        }
        Ok(())
    }

    /// An upper estimate of the memory (bytes) a run on this scenario needs with `population`
    /// solutions alive: the terrain grid (heights and the generator's lattice), the threat
    /// terms (including a threats x threats matrix of the uncertain sum), one evaluation's
    /// buffers per thread, and each solution's variables, objectives and constraints four
    /// times over (population, offspring, reserves). Saturating: never overflows. A DEM file's
    /// size is known once it is read; its grid is checked against
    /// [`skyfront_geometry::MAX_GRID_CELLS`] before it is decoded.
    pub fn memory_estimate(&self, population: usize) -> u64 {
        let n = |v: usize| v as u64;
        let grid_cells = match &self.terrain {
            TerrainSource::Peaks { grid, .. } => n(grid.columns).saturating_mul(n(grid.rows)),
            TerrainSource::Random { params, .. } => {
                n(params.grid.columns).saturating_mul(n(params.grid.rows))
            }
            TerrainSource::Inline { heights, .. } => n(heights.len()),
            TerrainSource::Resampled { grid, .. } => n(grid.columns).saturating_mul(n(grid.rows)),
            TerrainSource::File { .. } => 0,
        };
        // Heights, plus the half-cell lattice rows and a copy while the grid is built.
        let terrain = grid_cells.saturating_mul(8 * 3);
        let threats = n(self.threats.len());
        let threat_terms = threats.saturating_mul(threats).saturating_mul(8);
        let segments = n(self.nodes).saturating_add(1);
        let sampling = &self.sampling;
        let per_evaluation = segments
            .saturating_mul(
                n(sampling.threat_points_per_segment)
                    .saturating_add(n(sampling.terrain_checks_per_segment))
                    .saturating_add(threats)
                    .saturating_add(8),
            )
            .saturating_mul(8);
        let per_solution = segments
            .saturating_mul(3 + 6 + 6)
            .saturating_mul(8)
            .saturating_mul(4);
        terrain
            .saturating_add(threat_terms)
            .saturating_add(per_evaluation.saturating_mul(64))
            .saturating_add(per_solution.saturating_mul(n(population)))
    }

    /// The `[plan]` table: a usable geographic origin, valid choices with distinct labels.
    fn validate_plan(&self) -> Result<()> {
        if let Some(origin) = &self.plan.geographic_origin {
            origin.validate()?;
        }
        let rules = self.plan.choices.as_deref().unwrap_or_default();
        for (k, rule) in rules.iter().enumerate() {
            rule.validate()?;
            // Ignoring case: labels name files (`mission_A.plan`, `mission_a.plan`), one file
            // on a case-insensitive file system.
            if rules[..k]
                .iter()
                .any(|r| r.label().eq_ignore_ascii_case(rule.label()))
            {
                return Err(TrajectoryError::InvalidChoice {
                    label: rule.label().to_owned(),
                    reason: "plan.choices has two rules with this label (labels name files, \
                             so they differ in more than case)"
                        .to_owned(),
                });
            }
        }
        Ok(())
    }

    fn validate_uav(&self) -> Result<()> {
        let uav = &self.uav;
        if !(uav.max_length.is_finite() && uav.max_length > 0.0) {
            return Err(invalid(
                "uav.max_length",
                uav.max_length,
                "must be finite and > 0",
            ));
        }
        if !(uav.min_segment_length.is_finite() && uav.min_segment_length >= 0.0) {
            return Err(invalid(
                "uav.min_segment_length",
                uav.min_segment_length,
                "must be finite and >= 0",
            ));
        }
        if !(uav.max_turning_angle.is_finite() && (0.0..=PI).contains(&uav.max_turning_angle)) {
            return Err(invalid(
                "uav.max_turning_angle",
                uav.max_turning_angle,
                "must be an angle in [0, pi] radians",
            ));
        }
        if !(uav.max_climb_angle.is_finite()
            && uav.max_climb_angle >= 0.0
            && uav.max_climb_angle < FRAC_PI_2)
        {
            return Err(invalid(
                "uav.max_climb_angle",
                uav.max_climb_angle,
                "must be an angle in [0, pi/2) radians",
            ));
        }
        if !(uav.min_altitude.is_finite() && uav.min_altitude >= 0.0) {
            return Err(invalid(
                "uav.min_altitude",
                uav.min_altitude,
                "must be finite and >= 0",
            ));
        }
        let [phi_min, phi_max] = uav.approach_angle;
        finite_field("uav.approach_angle[0]", phi_min)?;
        finite_field("uav.approach_angle[1]", phi_max)?;
        if phi_max < phi_min || phi_max - phi_min >= 2.0 * PI {
            return Err(invalid(
                "uav.approach_angle[1]",
                phi_max,
                "must be at least phi_min and less than phi_min + 2 pi",
            ));
        }
        let straight_line = (self.target - self.start).norm();
        if self.crs.is_none() && uav.max_length < straight_line {
            return Err(TrajectoryError::MaxLengthTooShort {
                max_length: uav.max_length,
                straight_line,
            });
        }
        let segments = (self.nodes + 1) as f64;
        if segments * uav.min_segment_length > uav.max_length {
            return Err(invalid(
                "uav.min_segment_length",
                uav.min_segment_length,
                "(nodes + 1) * min_segment_length exceeds max_length: no trajectory is feasible",
            ));
        }
        Ok(())
    }

    /// Every distribution must have a finite expected value and variance, and every
    /// objective term a finite value (bounded with the largest coefficient the scenario
    /// allows); the extra fuel's lognormal of Section 6 is named in the error.
    fn validate_distributions(&self) -> Result<()> {
        let segments = (self.nodes + 1) as f64;
        let top = self.space.h[1].abs();
        let fields = [
            (
                "fuel.per_length",
                &self.fuel.per_length,
                self.uav.max_length,
            ),
            ("fuel.extra", &self.fuel.extra, 1.0),
            (
                "concealment.per_altitude",
                &self.concealment.per_altitude,
                segments * top,
            ),
            (
                "concealment.per_mean_height",
                &self.concealment.per_mean_height,
                top,
            ),
        ];
        for (field, distribution, coefficient) in fields {
            check_term(field, distribution, coefficient, 1)?;
        }
        let floor = self.readings.distance_floor;
        for threat in self.threats.iter() {
            // A threat coefficient is at most K (N + 1) / floor (cylinders, cubes) or
            // K (N + 1) / floor^4 (radars); the radar's xi^4 reading raises the size too.
            let (distance_power, size_power) = match threat.kind {
                ThreatKind::PointSource => match self.readings.radar_term {
                    RadarTerm::RatioFourthPower => (4, 4),
                    RadarTerm::RadiusOverFourthPower => (4, 1),
                },
                ThreatKind::Cylinder | ThreatKind::Cube => (1, 1),
            };
            let coefficient = threat.k * segments / floor.powi(distance_power);
            if !(coefficient.is_finite() && coefficient * coefficient <= TERM_SQUARE_LIMIT) {
                return Err(invalid(
                    &threat.field("k"),
                    threat.k,
                    "the threat term K (nodes + 1) / distance_floor^p overflows: use a smaller K",
                ));
            }
            check_term(
                &threat.field(threat.size_key()),
                threat.size,
                coefficient,
                size_power,
            )?;
        }
        if self.readings.radius == RadiusForm::Literal
            && self.readings.radar_term == RadarTerm::RatioFourthPower
            && !self.threats.radars.is_empty()
        {
            return Err(invalid_text(
                "readings.radius",
                "the literal radius form needs a monotone term, but xi^4 of an unclamped \
                 radius is not monotone: use radius = \"clamped\" or \
                 radar_term = \"radius-over-fourth-power\"",
            ));
        }
        Ok(())
    }

    fn validate_threats(&self) -> Result<()> {
        let check_k = |field: String, k: f64| {
            if k.is_finite() && k >= 0.0 {
                Ok(())
            } else {
                Err(invalid(&field, k, "must be finite and >= 0"))
            }
        };
        check_belief("chance_constraints.belief", self.chance_constraints.belief)?;
        for threat in self.threats.iter() {
            check_belief(&threat.field("belief"), threat.belief)?;
            check_k(threat.field("k"), threat.k)?;
            check_point(&threat.field("centre"), threat.centre.iter())?;
        }
        Ok(())
    }
}

/// A belief degree must lie strictly between 0 and 1.
fn check_belief(field: &str, belief: Option<f64>) -> Result<()> {
    match belief {
        Some(beta) if !(beta > 0.0 && beta < 1.0) => Err(invalid(
            field,
            beta,
            "a belief degree must lie strictly between 0 and 1",
        )),
        _ => Ok(()),
    }
}

fn check_point<'a>(field: &str, mut coordinates: impl Iterator<Item = &'a f64>) -> Result<()> {
    match coordinates.find(|c| !c.is_finite()) {
        Some(&c) => Err(invalid(field, c, "coordinates must be finite")),
        None => Ok(()),
    }
}

/// The largest square of an objective term's scale: far enough below `f64::MAX` that a sum of
/// [`MAX_THREATS`] such terms (and their variances) stays finite.
const TERM_SQUARE_LIMIT: f64 = f64::MAX / 1e5;

/// The moments of `distribution` must exist and be finite, and the largest objective term it
/// can give, `coefficient x (|E| + sqrt(V))^power`, must have a finite square (its variance)
/// with room for the sum: otherwise the objectives overflow to infinity or NaN.
fn check_term(
    field: &str,
    distribution: &Distribution,
    coefficient: f64,
    power: i32,
) -> Result<()> {
    let (e, v) = check_moments(field, distribution)?;
    let scale = coefficient * (e.abs() + v.sqrt()).powi(power);
    if scale.is_finite() && scale * scale <= TERM_SQUARE_LIMIT {
        Ok(())
    } else {
        Err(TrajectoryError::UnsupportedDistribution {
            field: field.to_owned(),
            reason: format!(
                "its objective term overflows (E = {}, V = {}, largest coefficient {}): use \
                 smaller values or another unit",
                crate::error::short(e),
                crate::error::short(v),
                crate::error::short(coefficient)
            ),
        })
    }
}

fn check_moments(field: &str, distribution: &Distribution) -> Result<(f64, f64)> {
    let moments = distribution
        .expected_value()
        .and_then(|e| Ok((e, distribution.variance()?)));
    match moments {
        Ok((e, v)) if e.is_finite() && v.is_finite() => Ok((e, v)),
        Ok((e, v)) => Err(TrajectoryError::UnsupportedDistribution {
            field: field.to_owned(),
            reason: format!(
                "its moments overflow (E = {}, V = {}): use smaller values or another unit",
                crate::error::short(e),
                crate::error::short(v)
            ),
        }),
        Err(source @ skyfront_uncertain::Error::InfiniteMoment { .. }) => {
            Err(TrajectoryError::UnsupportedDistribution {
                field: field.to_owned(),
                reason: if field == "fuel.extra" {
                    format!(
                        "{source}; Section 6 of the paper calls the extra fuel lognormal, but \
                         LOGN(12.31, 2.17) has an infinite expected value: use the normal \
                         N(12.31, 2.17) of Sections 3.3.1 and 4"
                    )
                } else {
                    source.to_string()
                },
            })
        }
        // skyfront-uncertain refuses a moment that overflows (`N(1, 1e200)`'s variance).
        Err(skyfront_uncertain::Error::NonFiniteValue { context, value }) => {
            Err(TrajectoryError::UnsupportedDistribution {
                field: field.to_owned(),
                reason: format!(
                    "its moments overflow ({context} is {}): use smaller values or another unit",
                    crate::error::short(value)
                ),
            })
        }
        Err(source) => Err(TrajectoryError::InvalidDistribution {
            field: field.to_owned(),
            source,
        }),
    }
}

/// Arrays of an exact length: serde's fixed-size arrays ignore extra elements in TOML, and
/// nalgebra's points report the wrong expected length.
mod exact {
    use nalgebra::{Point2, Point3};
    use serde::Deserialize;
    use serde::de::{Deserializer, Error};

    fn numbers<'de, D: Deserializer<'de>, const N: usize>(
        deserializer: D,
        what: &str,
    ) -> Result<[f64; N], D::Error> {
        let values = Vec::<f64>::deserialize(deserializer)?;
        <[f64; N]>::try_from(values.as_slice()).map_err(|_| {
            D::Error::custom(format!(
                "expected {N} numbers {what}, found {}",
                values.len()
            ))
        })
    }

    /// `[low, high]`.
    pub(super) fn pair<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
        numbers::<D, 2>(deserializer, "[low, high]")
    }

    /// `[x, y]`.
    pub(super) fn point2<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Point2<f64>, D::Error> {
        numbers::<D, 2>(deserializer, "[x, y]").map(Point2::from)
    }

    /// `[x, y, h]`.
    pub(super) fn point3<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Point3<f64>, D::Error> {
        numbers::<D, 3>(deserializer, "[x, y, h]").map(Point3::from)
    }
}

fn finite_field(field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, value, "must be finite"))
    }
}

fn invalid(field: &str, value: f64, reason: &str) -> TrajectoryError {
    TrajectoryError::InvalidField {
        field: field.to_owned(),
        value,
        reason: reason.to_owned(),
    }
}

fn invalid_text(field: &str, reason: &str) -> TrajectoryError {
    TrajectoryError::InvalidOption {
        field: field.to_owned(),
        reason: reason.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::Objective;

    const WITH_PLAN: &str = "nodes = 7\n[plan]\n\
        geographic_origin = { latitude = 47.0, longitude = 8.0, altitude = 400.0 }\n\
        [[plan.choices]]\nrule = \"knee\"\nlabel = \"k\"\n\
        [[plan.choices]]\nrule = \"bounded\"\nlabel = \"b\"\nminimise = \"e_f3\"\n\
        bounds = [{ objective = \"E_f1\", maximum = 900.0 }]\n";

    #[test]
    fn the_plan_table_is_a_typed_part_of_the_scenario() {
        let scenario = Scenario::from_toml_str(WITH_PLAN).unwrap();
        assert_eq!(scenario.nodes, 7);
        let origin = scenario.plan.geographic_origin.unwrap();
        assert_eq!((origin.latitude, origin.altitude), (47.0, 400.0));
        let choices = scenario.plan.choices.as_ref().unwrap();
        assert_eq!(choices[0].label(), "k");
        // The old lowercase key is still read.
        assert!(matches!(
            &choices[1],
            ChoiceRule::Bounded {
                minimise: Objective::ExpectedThreat,
                ..
            }
        ));
        assert!(scenario.validate().is_ok());
        // Written back (TOML and JSON) and read again, it is the same scenario.
        let toml = scenario.to_toml_string().unwrap();
        assert_eq!(Scenario::from_toml_str(&toml).unwrap(), scenario);
        let json = scenario.to_json_string().unwrap();
        assert_eq!(Scenario::from_json_str(&json).unwrap(), scenario);
    }

    /// Every field is optional inside the terrain tables too (docs/scenario.md): a missing
    /// grid, surface or grid field takes the paper's value (QA of 2026-12-25: `missing field
    /// grid`, `missing field unit`).
    #[test]
    fn terrain_tables_take_the_papers_values_for_missing_fields() {
        let alone = Scenario::from_toml_str("[terrain]\nsource = \"peaks\"\n").unwrap();
        assert_eq!(alone.terrain, TerrainSource::default());
        let partial = Scenario::from_toml_str(
            "[terrain]\nsource = \"peaks\"\n[terrain.grid]\ncolumns = 100\nrows = 100\n\
             cell_size_x = 1.0\ncell_size_y = 1.0\n",
        )
        .unwrap();
        match &partial.terrain {
            TerrainSource::Peaks { grid, surface, .. } => {
                assert_eq!((grid.columns, grid.rows, grid.cell_size_x), (100, 100, 1.0));
                assert_eq!(grid.unit, skyfront_geometry::LengthUnit::Kilometre);
                assert_eq!((grid.origin.x, grid.origin.y), (0.0, 0.0));
                assert_eq!(*surface, PeakTerrain::paper());
            }
            other => panic!("{other:?}"),
        }
        partial.validate().unwrap();
        let random = Scenario::from_toml_str("[terrain]\nsource = \"random\"\n").unwrap();
        assert!(matches!(
            random.terrain,
            TerrainSource::Random { seed: 0, .. }
        ));
        // Unknown keys stay errors.
        assert!(
            Scenario::from_toml_str("[terrain]\nsource = \"peaks\"\n[terrain.grid]\ncolums = 1\n")
                .is_err()
        );
    }

    #[test]
    fn an_empty_plan_table_is_left_out_of_written_files() {
        assert!(!Scenario::paper().to_toml_string().unwrap().contains("plan"));
        assert!(Scenario::paper().plan.is_empty());
    }

    #[test]
    fn unknown_plan_keys_are_parse_errors() {
        let error = Scenario::from_toml_str("[plan]\nunknown = 1\n").unwrap_err();
        assert!(error.to_string().contains("unknown"), "{error}");
    }

    /// An origin altitude that a mission file would carry as 309 digits, or below any land, is
    /// refused naming its field; the ends of the range are accepted.
    #[test]
    fn an_origin_altitude_out_of_range_names_its_field() {
        let mut scenario = Scenario::paper();
        for (altitude, ok) in [
            (1e308, false),
            (20_000.5, false),
            (-1_000.5, false),
            (f64::NAN, false),
            (20_000.0, true),
            (-1_000.0, true),
            (400.0, true),
        ] {
            scenario.plan.geographic_origin = Some(GeographicOrigin {
                latitude: 47.0,
                longitude: 8.0,
                altitude,
            });
            match scenario.validate() {
                Ok(()) => assert!(ok, "{altitude} accepted"),
                Err(TrajectoryError::InvalidField { field, reason, .. }) => {
                    assert!(!ok, "{altitude} refused");
                    assert_eq!(field, "plan.geographic_origin.altitude");
                    assert!(reason.contains("[-1000, 20000] metres"), "{reason}");
                }
                Err(other) => panic!("expected InvalidField, got {other:?}"),
            }
        }
    }

    #[test]
    fn a_bad_origin_names_its_field() {
        let mut scenario = Scenario::paper();
        scenario.plan.geographic_origin = Some(GeographicOrigin {
            latitude: 95.0,
            longitude: 8.0,
            altitude: 0.0,
        });
        match scenario.validate() {
            Err(TrajectoryError::InvalidField { field, .. }) => {
                assert_eq!(field, "plan.geographic_origin.latitude");
            }
            other => panic!("expected InvalidField, got {other:?}"),
        }
    }

    #[test]
    fn bad_or_duplicate_choices_are_invalid_choices() {
        let mut scenario = Scenario::paper();
        let knee = ChoiceRule::Knee { label: "k".into() };
        scenario.plan.choices = Some(vec![knee.clone(), knee]);
        assert!(matches!(
            scenario.validate(),
            Err(TrajectoryError::InvalidChoice { label, .. }) if label == "k"
        ));
        scenario.plan.choices = Some(vec![ChoiceRule::Weighted {
            label: "w".into(),
            weights: [0.0; 6],
        }]);
        assert!(matches!(
            scenario.validate(),
            Err(TrajectoryError::InvalidChoice { label, .. }) if label == "w"
        ));
    }

    #[test]
    fn the_threats_iterator_visits_every_threat_in_coefficient_order() {
        let threats = Threats::paper();
        let entries: Vec<ThreatEntry<'_>> = threats.iter().collect();
        assert_eq!(entries.len(), threats.len());
        let kinds: Vec<ThreatKind> = entries.iter().map(|t| t.kind).collect();
        use ThreatKind::{Cube, Cylinder, PointSource};
        assert_eq!(
            kinds,
            [Cylinder, Cylinder, Cube, Cube, PointSource, PointSource]
        );
        assert_eq!(
            entries[2].field(entries[2].size_key()),
            "threats.clouds[0].side"
        );
        assert_eq!(entries[1].centre, Point3::new(69.85, 76.07, 0.0));
        assert_eq!((entries[5].name, entries[5].k), ("radar II", 1.12));
    }

    #[test]
    fn a_bad_threat_names_its_own_field() {
        let mut scenario = Scenario::paper();
        scenario.threats.radars[1].k = -1.0;
        match scenario.validate() {
            Err(TrajectoryError::InvalidField { field, .. }) => {
                assert_eq!(field, "threats.radars[1].k");
            }
            other => panic!("expected InvalidField, got {other:?}"),
        }
    }

    // Issue 15, defect 3: moments and objective terms that overflow are named at validation.
    #[test]
    fn overflowing_moments_and_terms_name_their_field() {
        let cases = [
            (
                "[fuel.per_length]\ntype = \"linear\"\na = 1.0\nb = 1e200\n",
                "fuel.per_length",
            ),
            (
                "[fuel.extra]\ntype = \"normal\"\ne = 1.0\nsigma = 1e200\n",
                "fuel.extra",
            ),
            (
                "[concealment.per_mean_height]\ntype = \"exponential\"\nlambda = 1e-300\n",
                "concealment.per_mean_height",
            ),
        ];
        for (text, field) in cases {
            let error = Scenario::from_toml_str(text)
                .unwrap()
                .validate()
                .unwrap_err();
            match &error {
                TrajectoryError::UnsupportedDistribution { field: f, .. } => assert_eq!(f, field),
                other => panic!("{field}: expected UnsupportedDistribution, got {other:?}"),
            }
            assert!(!error.to_string().contains("00000000"), "{error}");
        }
        let mut scenario = Scenario::paper();
        scenario.threats.radars[0].k = 1e308;
        match scenario.validate() {
            Err(TrajectoryError::InvalidField { field, .. }) => {
                assert_eq!(field, "threats.radars[0].k");
            }
            other => panic!("expected InvalidField, got {other:?}"),
        }
        // Short numbers in the message, not 309 digits.
        let text = scenario.validate().unwrap_err().to_string();
        assert!(text.contains("1e308"), "{text}");
    }

    // Issue 15, defect 4: sizes beyond their documented limits are refused before allocation.
    #[test]
    fn sizes_past_their_limits_are_too_large() {
        let cases = [
            (
                "nodes = 9223372036854775807\n[uav]\nmin_segment_length = 0.0\n",
                "nodes",
            ),
            (
                "[sampling]\nthreat_points_per_segment = 1000000000\n",
                "sampling.threat_points_per_segment",
            ),
            (
                "[sampling]\nterrain_checks_per_segment = 9223372036854775807\n",
                "sampling.terrain_checks_per_segment",
            ),
            (
                "nodes = 5000\n[uav]\nmin_segment_length = 0.0\n[sampling]\nterrain_checks_per_segment = 5000\n",
                "(nodes + 1)",
            ),
        ];
        for (text, field) in cases {
            match Scenario::from_toml_str(text).unwrap().validate() {
                Err(TrajectoryError::TooLarge { field: f, .. }) => {
                    assert!(f.starts_with(field), "{f}")
                }
                other => panic!("{field}: expected TooLarge, got {other:?}"),
            }
        }
        let json = r#"{"sampling": {"terrain_checks_per_segment": 18446744073709551615}}"#;
        assert!(matches!(
            Scenario::from_json_str(json).unwrap().validate(),
            Err(TrajectoryError::TooLarge { .. })
        ));
        let mut scenario = Scenario::paper();
        if let TerrainSource::Peaks { grid, .. } = &mut scenario.terrain {
            (grid.columns, grid.rows) = (1_000_000, 1_000_000);
        }
        assert!(scenario.memory_estimate(1) > MEMORY_CEILING);
        assert!(matches!(
            scenario.validate(),
            Err(TrajectoryError::TooLarge { .. })
        ));
        assert!(Scenario::paper().memory_estimate(100) < MEMORY_CEILING / 16);
    }

    // Issue 15, defect 6: arrays have exact lengths, and the message says both.
    #[test]
    fn arrays_of_the_wrong_length_are_parse_errors() {
        let cases = [
            (
                "[uav]\napproach_angle = [0.5, 1.5, 99.0]\n",
                "expected 2 numbers [low, high], found 3",
            ),
            (
                "[space]\nx = [0.0, 100.0, -5.0]\n",
                "expected 2 numbers [low, high], found 3",
            ),
            (
                "start = [0.0, 0.0, 0.5, 1.0]\n",
                "expected 3 numbers [x, y, h], found 4",
            ),
            (
                "target = [100.0, 100.0]\n",
                "expected 3 numbers [x, y, h], found 2",
            ),
        ];
        for (text, needle) in cases {
            let error = Scenario::from_toml_str(text).unwrap_err().to_string();
            assert!(error.contains(needle), "{text}: {error}");
        }
        let json = r#"{"threats": {"thunderstorms": [{"centre": [1.0, 2.0, 3.0], "k": 1.0,
            "radius": {"type": "normal", "e": 1.0, "sigma": 1.0}}]}}"#;
        let error = Scenario::from_json_str(json).unwrap_err().to_string();
        assert!(
            error.contains("expected 2 numbers [x, y], found 3"),
            "{error}"
        );
    }
}
