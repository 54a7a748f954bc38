//! [`TrajectoryProblem`]: a validated scenario compiled for fast evaluation, and the
//! skyfront-moo [`Problem`] it implements.
//!
//! # How an evaluation goes
//!
//! The decision vector is decoded into the points `P_0..P_{N+1}` (a thread-local scratch
//! buffer, so nothing is allocated), then one pass over the `N + 1` segments computes:
//!
//! - the constraint values of Section 3.2.2 (see [`crate::constraint`]);
//! - `sum_i L_i` and `sum_i H_i`, `H_i = (h_{i-1} + h_i) / 2`;
//! - for every threat `j`, the coefficient
//!   `A_j = K_j sum_i (1/n) sum_{k=1..n} w_j(max(d_j(P_{i,k}), d_floor))` over the `n` inner
//!   equipartition points of each segment, with `w_j(d) = 1/d` (thunderstorm), `1/(2d)` (cloud,
//!   option `1/d`) and `1/d^4` (radar).
//!
//! With chance constraints on (beyond the paper), the same pass also records, for every
//! threat with a belief degree and every segment, `b_j(Phi_j^-1(beta_j)) - d_min` (see
//! [`crate::constraint`]).
//!
//! The criteria are then the monotone sums of skyfront-uncertain's fast path, with the Gram
//! matrix of each precomputed once per scenario:
//!
//! ```text
//! f1 = xi_fl * (sum L_i)  + xi'_fl * 1
//! f2 = xi_hg * (sum H_i)  + xi'_hg * h_avg
//! f3 = sum_j A_j g_j(xi_j),  g_j = max(x, 0) (thunderstorm, cloud),  max(x, 0)^4 (radar)
//! ```
//!
//! All variables of one criterion sit at the same belief level (Theorem 1, every coefficient
//! is non-negative), so `E f = sum_j A_j m_j` and `sigma f = sqrt(A^T G A)`: variances do not
//! add.

use std::cell::RefCell;

use nalgebra::{Point2, Point3};
use serde::Serialize;
use skyfront_geometry::{
    Airspace, ClearanceMethod, Cube, Cylinder, Equipartition, HeightGrid, HeightLookup, MaxPyramid,
    PointSource, Threat, ThreatKind, ThreatShape,
};
use skyfront_moo::{Bounds, Problem};
use skyfront_uncertain::{
    Distribution, MonotoneSum, Transform, Transformed, UncertaintyDistribution,
};

use crate::constraint::{
    ConstraintFamily, ConstraintReport, ConstraintSink, FamilyAggregate, approach_angle_value,
    turning_angle,
};
use crate::encoding::{CartesianNodes, Encoding};
use crate::error::{Result, TrajectoryError};
use crate::georef::{Georeference, LocalScenario};
use crate::objective::{CriteriaMoments, Criterion, Objective};
use crate::scenario::{AltitudeCheck, CloudTerm, RadarTerm, RadiusForm, Scenario};
use crate::terrain::load_terrain;

/// The UMOTP of a scenario, ready for an optimiser.
///
/// ```
/// use skyfront_moo::Problem;
/// use skyfront_trajectory::{Scenario, TrajectoryProblem};
/// let problem = TrajectoryProblem::new(Scenario::paper())?;
/// assert_eq!(problem.num_variables(), 45);
/// assert_eq!(problem.num_objectives(), 6);
/// assert_eq!(problem.num_constraints(), 6); // 7 with chance constraints on
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
#[derive(Debug)]
pub struct TrajectoryProblem {
    scenario: Scenario,
    terrain: HeightGrid,
    lookup: HeightLookup,
    clearance: ClearanceMethod,
    /// The terrain's max-pyramid for the exact altitude check (`None` for the sampled one).
    pyramid: Option<MaxPyramid>,
    encoding: Box<dyn Encoding>,
    mean_height: f64,
    limits: Limits,
    fuel: MonotoneSum,
    concealment: MonotoneSum,
    threat: MonotoneSum,
    /// Thunderstorm axes with their `K / n` (n inner points per segment).
    cylinders: Vec<(Cylinder, f64)>,
    /// Cloud cubes with their `K / (n c)`, `c = 2` for `K xi / (2 d)`, `1` for `K xi / d`.
    cubes: Vec<(Cube, f64)>,
    /// Radars with their `K / n`.
    radars: Vec<(PointSource, f64)>,
    /// The weights `(k / n, (n - k) / n)` of the equipartition points
    /// `P_{i,k} = (k P_{i-1} + (n - k) P_i) / n`, `k = 1..n-1` (Section 3.3.3).
    point_weights: Vec<(f64, f64)>,
    /// The chance constraints on the threats (empty when off).
    chance: Vec<ChanceBound>,
    /// The equipartition of the threat sample points.
    parts: Equipartition,
    /// The inner parameters `q / k`, `q = 1..k-1`, of the sampled altitude check.
    terrain_parameters: Vec<f64>,
    distance_floor: f64,
    objectives: Vec<Objective>,
    needs_threat: bool,
    name: String,
    /// How the planning frame maps to the scenario file's coordinates (georeferenced only).
    georeference: Option<Georeference>,
    /// The no-fly zones (`[airspace]`) in the planning frame, behind their index.
    airspace: Airspace,
    /// The name of each zone of `airspace`.
    zone_names: Vec<String>,
    /// Zones of the scenario wholly outside the planning space, left out.
    ignored_zones: usize,
}

/// One chance constraint: the trajectory keeps `d_j >= required` from `shape`.
#[derive(Debug, Clone, Copy)]
struct ChanceBound {
    /// The threat's index in the order thunderstorms, clouds, radars.
    threat: usize,
    shape: Threat,
    /// `b_j(Phi_j^-1(beta_j))`: the boundary distance of a threat whose size is its
    /// `beta_j`-quantile.
    required: f64,
}

/// The constraint limits, precomputed.
#[derive(Debug, Clone, Copy)]
struct Limits {
    max_length: f64,
    min_segment_length: f64,
    max_turning_angle: f64,
    tan_climb: f64,
    min_altitude: f64,
    approach_centre: f64,
    approach_half_width: f64,
}

/// Everything the model says about one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Expected values and standard deviations of f1, f2, f3.
    pub moments: CriteriaMoments,
    /// The problem's objective values, in the order of [`TrajectoryProblem::objectives`].
    pub objectives: Vec<f64>,
    /// Every constraint value, family by family, segment by segment.
    pub constraints: ConstraintReport,
    /// The aggregated constraint values given to optimisers, one per family: six, or seven
    /// with the chance constraints on.
    pub aggregated_constraints: Vec<f64>,
    /// Whether every constraint holds.
    pub feasible: bool,
    /// The total length `sum_i L_i`.
    pub length: f64,
    /// `sum_i H_i`, the concealment coefficient of `xi_hg`.
    pub altitude_sum: f64,
    /// The threat coefficients `A_j` (thunderstorms, then clouds, then radars).
    pub threat_coefficients: Vec<f64>,
}

/// The sums one pass over the segments produces.
struct PathSums {
    length: f64,
    altitude: f64,
}

/// `f64::max` of two numbers that are not NaN, by one comparison (`maxsd`): `f64::max` must
/// also handle NaN, which costs three more instructions per term in the threat pass. The
/// threat pass only sees finite points (a path with a non-finite point fails the terrain
/// check first), so its distances and squares are never NaN, and they are `>= +0`, so no
/// signed-zero tie arises either: the same value as `f64::max`, bit for bit (tested).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// A thunderstorm's term `factor / max(d, floor)` at `(x, y)`, `d` its
/// `Cylinder::distance_to` (`sqrt(dx^2 + dy^2)` from the axis).
#[inline(always)]
fn cylinder_term(x: f64, y: f64, axis: Point2<f64>, factor: f64, floor: f64) -> f64 {
    let (dx, dy) = (x - axis.x, y - axis.y);
    factor / larger((dx * dx + dy * dy).sqrt(), floor)
}

/// A cloud's term `factor / max(d, floor)` at `(x, y, z)`, `d` its `Cube::distance_to` (the
/// largest coordinate offset from the centre).
#[inline(always)]
fn cube_term(x: f64, y: f64, z: f64, centre: Point3<f64>, factor: f64, floor: f64) -> f64 {
    let d = larger(
        larger((x - centre.x).abs(), (y - centre.y).abs()),
        (z - centre.z).abs(),
    );
    factor / larger(d, floor)
}

/// A radar's term `factor / max(d, floor)^4` at `(x, y, z)`, from the squared distance
/// `d^2` (`norm_squared`, summed x, y, z) rather than the distance: `d^4 = (d^2)^2` needs no
/// square root at all. Both radar terms divide by `d^4`; they differ in `g_j` (see
/// `with_encoding`).
#[inline(always)]
fn radar_term(x: f64, y: f64, z: f64, centre: Point3<f64>, factor: f64, floor_squared: f64) -> f64 {
    let (dx, dy, dz) = (x - centre.x, y - centre.y, z - centre.z);
    let d2 = larger(dx * dx + dy * dy + dz * dz, floor_squared);
    factor / (d2 * d2)
}

/// Paths of a batch block whose threat points lie side by side ([`LanePoints`]): AVX2's
/// four numbers.
const LANES: usize = 4;

/// The threat sample points of a batch block in lanes: the paths in groups of [`LANES`], and
/// in a group point `k` of path `q` at `(g points + k) LANES + q` of each axis. Point `k` of
/// the group's paths is then one vector, and so is its term for one threat. The paths' nodes
/// are kept in lanes too (node `i` of path `q` at `i LANES + q`), so that a group's points are
/// computed four paths at a time. Lanes of a missing last path hold the numbers an earlier
/// block left there (or zeros): finite, and their sums are never stored.
#[derive(Default)]
struct LanePoints {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// The nodes of the group being filled, in lanes, an axis each.
    nodes: [Vec<f64>; 3],
    /// Points a path.
    points: usize,
}

impl LanePoints {
    /// Room for `rows` paths of `nodes` nodes and `points` points each (not cleared: every
    /// lane of a written path is overwritten).
    fn reset(&mut self, rows: usize, nodes: usize, points: usize) {
        let len = rows.div_ceil(LANES) * LANES * points;
        for axis in [&mut self.x, &mut self.y, &mut self.z] {
            if axis.len() < len {
                axis.resize(len, 0.0);
            }
        }
        for axis in &mut self.nodes {
            if axis.len() != nodes * LANES {
                axis.clear();
                axis.resize(nodes * LANES, 0.0);
            }
        }
        self.points = points;
    }

    /// Stores the nodes of `path`, row `row` of the block, in its lane.
    #[inline(always)]
    fn write_nodes(&mut self, row: usize, path: &[Point3<f64>]) {
        let q = row % LANES;
        let [xs, ys, zs] = &mut self.nodes;
        let (xs, _) = xs.as_chunks_mut::<LANES>();
        let (ys, _) = ys.as_chunks_mut::<LANES>();
        let (zs, _) = zs.as_chunks_mut::<LANES>();
        for (((x, y), z), p) in xs
            .iter_mut()
            .zip(ys.iter_mut())
            .zip(zs.iter_mut())
            .zip(path)
        {
            (x[q], y[q], z[q]) = (p.x, p.y, p.z);
        }
    }

    /// The inner points of every segment of the stored nodes, into group `g`'s lanes: the
    /// numbers [`SamplePoints::push_path`] gives, `w_from * from + w_to * to`, four paths an
    /// operation.
    #[inline(always)]
    fn fill_group(&mut self, g: usize, weights: &[(f64, f64)]) {
        let n = weights.len();
        let group = self.points * LANES;
        let range = g * group..(g + 1) * group;
        if n == 0 {
            return;
        }
        let axes = [&mut self.x, &mut self.y, &mut self.z];
        for (axis, nodes) in axes.into_iter().zip(&self.nodes) {
            let (nodes, _) = nodes.as_chunks::<LANES>();
            let (out, _) = axis[range.clone()].as_chunks_mut::<LANES>();
            for (out, pair) in out.chunks_exact_mut(n).zip(nodes.windows(2)) {
                let (from, to) = (pair[0], pair[1]);
                for (point, &(w_from, w_to)) in out.iter_mut().zip(weights) {
                    *point = std::array::from_fn(|q| w_from * from[q] + w_to * to[q]);
                }
            }
        }
    }
}

/// Adds each path's terms to its threat coefficient, in order: path `r`'s terms are
/// `terms[offsets[r]..offsets[r + 1]]`, its coefficient `coefficients[r * threats + column]`.
///
/// Only the single-path evaluation calls it (one row); a batch sums its paths in vector lanes
/// instead ([`TrajectoryProblem::accumulate_threats_in_lanes`]), each path in the same order
/// as here, so both give the same bits. (Until issue 24's tenth round this also summed eight
/// batch rows side by side; the lanes replaced that.)
#[inline(always)]
fn add_rows_in_order(
    terms: &[f64],
    offsets: &[usize],
    coefficients: &mut [f64],
    threats: usize,
    column: usize,
) {
    for (row, ends) in offsets.windows(2).enumerate() {
        let a = &mut coefficients[row * threats + column];
        *a = terms[ends[0]..ends[1]].iter().fold(*a, |s, t| s + t);
    }
}

/// The inner points of the sampled altitude check in the paper's setting (`k = 10` parts a
/// segment, `sampling.terrain_checks_per_segment`).
const PAPER_INNER: usize = 9;

/// The terrain sample points `from + (to - from) t` of one segment, axis by axis: the numbers
/// `from + step * t` gives ([`TrajectoryProblem::terrain_cells`]).
#[inline(always)]
fn segment_samples(
    xs: &mut [f64],
    ys: &mut [f64],
    from: &Point3<f64>,
    to: &Point3<f64>,
    parameters: &[f64],
) {
    let (step_x, step_y) = (to.x - from.x, to.y - from.y);
    for ((x, y), &t) in xs.iter_mut().zip(ys.iter_mut()).zip(parameters) {
        *x = from.x + step_x * t;
        *y = from.y + step_y * t;
    }
}

/// Runs `op` compiled for the widest vector instructions the processor has: AVX2 (x86-64-v3)
/// where present, the target's baseline (SSE2 on x86-64) otherwise, chosen at run time
/// (`pulp::Arch`; the processor is asked once, the answer cached). For the evaluation's loops
/// over sample points (structure of arrays), which the compiler vectorises: four numbers per
/// instruction instead of two.
///
/// The same bits on every processor: `op`'s code must be `#[inline(always)]` down to its
/// loops (what is not inlined runs as compiled for the baseline), which hold only additions,
/// subtractions, multiplications, divisions, square roots, absolute values, comparisons,
/// selects and `f64::min` / `max` (lowered by the same rule in both sets), each correctly
/// rounded IEEE 754 in both instruction sets; `atan2` and the rest of libm are the same
/// calls. Rust never fuses a multiplication and an addition into an FMA on its own (no
/// floating-point contraction), so the FMA that x86-64-v3 also has is never used. Tested:
/// the batch (this version on an AVX2 machine) against the rows (the baseline's pass over
/// the segments), bit for bit.
#[inline(always)]
fn wide<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    pulp::Arch::new().dispatch(op)
}

/// The threat sample points of a segment in the paper's setting (`n = 5`,
/// `sampling.threat_points_per_segment`).
const PAPER_POINTS: usize = 5;

/// Scratch buffers of one thread.
#[derive(Default)]
struct Scratch {
    path: Vec<Point3<f64>>,
    coefficients: Vec<f64>,
}

/// Scratch buffers of one thread's batch evaluation ([`Problem::evaluate_batch`]).
#[derive(Default)]
struct BatchScratch {
    path: Vec<Point3<f64>>,
    /// The pass over the segments' buffers (the turns, the terrain); its threat points are
    /// not used: those of a block go into `lanes`.
    samples: SamplePoints,
    sums: Vec<PathSums>,
    /// The threat coefficients of every path of a block, path after path.
    coefficients: Vec<f64>,
    /// The threat sample points of every path of a block, in lanes.
    lanes: LanePoints,
}

/// Paths per block of a batch: their sample points (about 80 per path, 4 coordinate and term
/// arrays) stay within the first cache levels.
const BATCH_BLOCK: usize = 32;

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
    static SAMPLES: RefCell<SamplePoints> = RefCell::new(SamplePoints::default());
    static BATCH: RefCell<BatchScratch> = RefCell::new(BatchScratch::default());
}

/// Runs `f` on this thread's buffer `key`, or on a fresh one when that is already borrowed
/// (re-entrant use on one thread, not expected).
fn with_scratch<S: Default + 'static, R>(
    key: &'static std::thread::LocalKey<RefCell<S>>,
    f: impl FnOnce(&mut S) -> R,
) -> R {
    key.with(|cell| match cell.try_borrow_mut() {
        Ok(mut scratch) => f(&mut scratch),
        Err(_) => f(&mut S::default()),
    })
}

/// The threat sample points of one path, as three coordinate arrays (structure of arrays):
/// the inner equipartition points `P_{i,k}`, segment by segment.
#[derive(Default)]
struct SamplePoints {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// One threat's terms at every point.
    terms: Vec<f64>,
    /// The turns at the intermediate nodes, for an aggregate sink.
    turns: Vec<Turn>,
    /// The terrain heights of the sampled altitude check, gathered before the pass over the
    /// segments ([`TrajectoryProblem::gather_terrain`]): every node, then each segment's inner
    /// samples.
    terrain: Vec<f64>,
    /// Where in the grid's heights each value of `terrain` is read (the cell lookup).
    cells: TerrainPoints,
}

/// The points of the sampled altitude check's cell lookups and the grid index of each
/// ([`TrajectoryProblem::terrain_cells`]): the coordinates first, then the indices of all of
/// them in one call, then the heights in a loop of loads alone.
#[derive(Default)]
struct TerrainPoints {
    x: Vec<f64>,
    y: Vec<f64>,
    cells: Vec<usize>,
}

/// The turn between two horizontal projections: `|cross|`, `dot` and the cosine of the
/// turning angle (1 for a zero-length projection, no turn).
#[derive(Debug, Clone, Copy)]
struct Turn {
    cross: f64,
    dot: f64,
    cosine: f64,
}

impl Turn {
    #[inline]
    fn new(ax: f64, ay: f64, bx: f64, by: f64) -> Self {
        let cross = ax * by - ay * bx;
        let dot = ax * bx + ay * by;
        let norm = (cross * cross + dot * dot).sqrt();
        let cosine = if cross == 0.0 && dot == 0.0 {
            1.0
        } else if norm > 1e-150 && norm < 1e150 {
            dot / norm
        } else {
            // Squares near underflow or overflow: no reliable cosine, so always decisive.
            f64::NAN
        };
        Self { cross, dot, cosine }
    }

    /// [`turning_angle`] of the two projections, from the same cross and dot products.
    #[inline]
    fn angle(&self) -> f64 {
        if self.cross == 0.0 && self.dot == 0.0 {
            0.0
        } else {
            self.cross.abs().atan2(self.dot)
        }
    }
}

impl SamplePoints {
    /// Empty, with room for `points` points.
    fn reset(&mut self, points: usize) {
        for axis in [&mut self.x, &mut self.y, &mut self.z] {
            axis.clear();
            axis.reserve(points);
        }
        self.turns.clear();
    }

    /// Number of points.
    fn len(&self) -> usize {
        self.x.len()
    }

    /// Appends the inner points of every segment of `path`, segment by segment.
    #[inline(always)]
    fn push_path(&mut self, path: &[Point3<f64>], weights: &[(f64, f64)]) {
        // P_{i,k} = (k P_{i-1} + (n - k) P_i) / n with the weights k / n, (n - k) / n
        // precomputed: skyfront-geometry's `Equipartition::points` divides by n at every
        // point (three divisions per point, 80 points per trajectory), the weights only
        // multiply. The points differ from the iterator's by rounding only (tested). Each axis
        // grows once for the whole path, then is written segment by segment in place (one
        // capacity check per path, not one per segment).
        let n = weights.len();
        if n == 0 {
            return;
        }
        let start = self.x.len();
        let end = start + path.len().saturating_sub(1) * n;
        for axis in [&mut self.x, &mut self.y, &mut self.z] {
            axis.resize(end, 0.0);
        }
        // The paper's five points a segment with the count known to the compiler, which then
        // writes them in whole vectors; the same numbers.
        if let Ok(weights) = <&[(f64, f64); PAPER_POINTS]>::try_from(weights) {
            let (w_from, w_to): ([f64; PAPER_POINTS], [f64; PAPER_POINTS]) = (
                std::array::from_fn(|k| weights[k].0),
                std::array::from_fn(|k| weights[k].1),
            );
            let (xs, _) = self.x[start..].as_chunks_mut::<PAPER_POINTS>();
            let (ys, _) = self.y[start..].as_chunks_mut::<PAPER_POINTS>();
            let (zs, _) = self.z[start..].as_chunks_mut::<PAPER_POINTS>();
            let points = xs.iter_mut().zip(ys.iter_mut()).zip(zs.iter_mut());
            for (((xs, ys), zs), pair) in points.zip(path.windows(2)) {
                let (from, to) = (&pair[0], &pair[1]);
                for k in 0..PAPER_POINTS {
                    xs[k] = w_from[k] * from.x + w_to[k] * to.x;
                    ys[k] = w_from[k] * from.y + w_to[k] * to.y;
                    zs[k] = w_from[k] * from.z + w_to[k] * to.z;
                }
            }
            return;
        }
        let points = self.x[start..]
            .chunks_exact_mut(n)
            .zip(self.y[start..].chunks_exact_mut(n))
            .zip(self.z[start..].chunks_exact_mut(n));
        for (((xs, ys), zs), pair) in points.zip(path.windows(2)) {
            let (from, to) = (&pair[0], &pair[1]);
            for (((x, y), z), &(w_from, w_to)) in xs.iter_mut().zip(ys).zip(zs).zip(weights) {
                *x = w_from * from.x + w_to * to.x;
                *y = w_from * from.y + w_to * to.y;
                *z = w_from * from.z + w_to * to.z;
            }
        }
    }
}

impl TrajectoryProblem {
    /// Validates the scenario, loads its terrain and precomputes the Gram matrices, with the
    /// paper's encoding ([`CartesianNodes`]).
    ///
    /// # Errors
    /// [`Scenario::validate`]'s errors; terrain loading errors; terrain checks
    /// ([`TrajectoryError::TerrainDoesNotCoverSpace`], [`TrajectoryError::EndpointBelowTerrain`],
    /// a negative mean terrain height); [`TrajectoryError::InvalidDistribution`] when a moment
    /// of a transformed term cannot be computed.
    ///
    /// A georeferenced scenario (with a `crs`) is first mapped into its planning frame
    /// ([`Scenario::localize`]); [`TrajectoryProblem::scenario`] is then the planar one and
    /// [`TrajectoryProblem::georeference`] maps its points back.
    pub fn new(scenario: Scenario) -> Result<Self> {
        if scenario.crs.is_some() {
            return Self::from_local(scenario.localize()?);
        }
        scenario.validate()?;
        let encoding = CartesianNodes::new(
            scenario.start,
            scenario.target,
            scenario.nodes,
            &scenario.space,
        )?;
        Self::with_encoding(scenario, Box::new(encoding))
    }

    /// As [`TrajectoryProblem::new`] with another decision encoding. The encoding must produce
    /// trajectories with the scenario's number of nodes.
    ///
    /// # Errors
    /// As [`TrajectoryProblem::new`]; [`TrajectoryError::DimensionMismatch`] when the encoding's
    /// number of nodes differs from the scenario's.
    pub fn with_encoding(scenario: Scenario, encoding: Box<dyn Encoding>) -> Result<Self> {
        if scenario.crs.is_some() {
            return Err(TrajectoryError::InvalidOption {
                field: "crs".to_owned(),
                reason: "an encoding is built in the planning frame: map the scenario with \
                         Scenario::localize and use TrajectoryProblem::from_local_with_encoding"
                    .to_owned(),
            });
        }
        scenario.validate()?;
        let terrain = load_terrain(&scenario)?;
        Self::build(scenario, encoding, terrain)
    }

    /// The problem of a scenario already mapped into its planning frame, with the paper's
    /// encoding; keeps the georeference.
    ///
    /// # Errors
    /// As [`TrajectoryProblem::new`].
    pub fn from_local(local: LocalScenario) -> Result<Self> {
        local.scenario.validate()?;
        let scenario = &local.scenario;
        let encoding = CartesianNodes::new(
            scenario.start,
            scenario.target,
            scenario.nodes,
            &scenario.space,
        )?;
        Self::from_local_with_encoding(local, Box::new(encoding))
    }

    /// As [`TrajectoryProblem::from_local`] with another encoding (in the planning frame).
    ///
    /// # Errors
    /// As [`TrajectoryProblem::with_encoding`].
    pub fn from_local_with_encoding(
        local: LocalScenario,
        encoding: Box<dyn Encoding>,
    ) -> Result<Self> {
        let LocalScenario {
            scenario,
            terrain,
            georeference,
        } = local;
        scenario.validate()?;
        let built = Self::build(scenario, encoding, terrain)
            .map_err(|error| in_scenario_coordinates(georeference.as_ref(), error));
        let mut problem = match (built, &georeference) {
            // Name the place in the user's coordinates, not the planning frame's.
            (
                Err(TrajectoryError::TerrainDoesNotCoverSpace {
                    x_min,
                    x_max,
                    y_min,
                    y_max,
                }),
                Some(g),
            ) => {
                let corner = |x: f64, y: f64| {
                    g.to_scenario(&Point3::new(x, y, 0.0))
                        .map_or_else(|_| "?".to_owned(), |p| format!("({}, {})", p.x, p.y))
                };
                return Err(TrajectoryError::InvalidOption {
                    field: "space".to_owned(),
                    reason: format!(
                        "the resampled terrain, from {} to {} in {}, does not cover the planning \
                         space",
                        corner(x_min, y_min),
                        corner(x_max, y_max),
                        g.crs()
                    ),
                });
            }
            (built, _) => built?,
        };
        problem.georeference = georeference;
        Ok(problem)
    }

    /// The body of the constructors: everything after the terrain is known.
    fn build(scenario: Scenario, encoding: Box<dyn Encoding>, terrain: HeightGrid) -> Result<Self> {
        if encoding.num_nodes() != scenario.nodes {
            return Err(TrajectoryError::DimensionMismatch {
                what: "encoding's nodes",
                expected: scenario.nodes,
                actual: encoding.num_nodes(),
            });
        }
        let lookup = scenario.terrain.lookup();
        let (min, max) = (terrain.min_corner(), terrain.max_corner());
        let space = &scenario.space;
        if min.x > space.x[0] || min.y > space.y[0] || max.x < space.x[1] || max.y < space.y[1] {
            return Err(TrajectoryError::TerrainDoesNotCoverSpace {
                x_min: min.x,
                x_max: max.x,
                y_min: min.y,
                y_max: max.y,
            });
        }
        let mean_height = terrain.mean_height();
        if mean_height < 0.0 {
            return Err(TrajectoryError::InvalidField {
                field: "terrain".to_owned(),
                value: mean_height,
                reason: "the mean terrain height h_avg must be >= 0 (it is the coefficient of \
                         xi'_hg, Theorem 1); shift the datum"
                    .to_owned(),
            });
        }
        let uav = &scenario.uav;
        for (field, point) in [("start", &scenario.start), ("target", &scenario.target)] {
            let ground = terrain.height_at(point.x, point.y, lookup)?;
            if point.z < ground + uav.min_altitude {
                return Err(TrajectoryError::EndpointBelowTerrain {
                    field,
                    altitude: point.z,
                    terrain: ground,
                    min_altitude: uav.min_altitude,
                });
            }
        }
        let zones = crate::airspace::compile(&scenario, &terrain)?;
        let [phi_min, phi_max] = uav.approach_angle;
        let limits = Limits {
            max_length: uav.max_length,
            min_segment_length: uav.min_segment_length,
            max_turning_angle: uav.max_turning_angle,
            tan_climb: uav.max_climb_angle.tan(),
            min_altitude: uav.min_altitude,
            approach_centre: 0.5 * (phi_min + phi_max),
            approach_half_width: 0.5 * (phi_max - phi_min),
        };

        let term = |field: &str, t: std::result::Result<Transformed, skyfront_uncertain::Error>| {
            t.map_err(|source| TrajectoryError::InvalidDistribution {
                field: field.to_owned(),
                source,
            })
        };
        let sum = |field: &str, terms: Vec<Transformed>| {
            MonotoneSum::new(terms).map_err(|source| TrajectoryError::InvalidDistribution {
                field: field.to_owned(),
                source,
            })
        };
        let fuel = sum(
            "fuel",
            vec![
                Transformed::identity(scenario.fuel.per_length.clone()),
                Transformed::identity(scenario.fuel.extra.clone()),
            ],
        )?;
        let concealment = sum(
            "concealment",
            vec![
                Transformed::identity(scenario.concealment.per_altitude.clone()),
                Transformed::identity(scenario.concealment.per_mean_height.clone()),
            ],
        )?;
        // g_j of the radius or side: max(x, 0) by default (docs/paper-readings.md), x as written with the
        // literal form; the radar's fourth power sits in g_j for K (xi/d)^4.
        let readings = scenario.readings;
        let linear = match readings.radius {
            RadiusForm::Clamped => Transform::ClampedPower { exponent: 1.0 },
            RadiusForm::Literal => Transform::Identity,
        };
        let radar_transform = match readings.radar_term {
            RadarTerm::RatioFourthPower => Transform::ClampedPower { exponent: 4.0 },
            RadarTerm::RadiusOverFourthPower => linear,
        };
        let threats = &scenario.threats;
        let mut terms = Vec::with_capacity(threats.len());
        for t in threats.iter() {
            let transform = match t.kind {
                ThreatKind::PointSource => radar_transform,
                ThreatKind::Cylinder | ThreatKind::Cube => linear,
            };
            let field = t.field(t.size_key());
            terms.push(term(&field, Transformed::new(t.size.clone(), transform))?);
        }
        let threat = sum("threats", terms)?;

        // The averaging 1/n over the inner points and the cloud's divisor are folded into K.
        let parts = Equipartition::new(scenario.sampling.threat_points_per_segment + 1)?;
        let average = 1.0 / parts.inner_point_count() as f64;
        let cloud_divisor = match readings.cloud_term {
            CloudTerm::HalfSide => 2.0,
            CloudTerm::Side => 1.0,
        };
        let cylinders = threats
            .thunderstorms
            .iter()
            .map(|t| Ok((Cylinder::new(t.centre)?, t.k * average)))
            .collect::<Result<Vec<_>>>()?;
        let cubes = threats
            .clouds
            .iter()
            .map(|t| Ok((Cube::new(t.centre)?, t.k * average / cloud_divisor)))
            .collect::<Result<Vec<_>>>()?;
        let radars = threats
            .radars
            .iter()
            .map(|t| Ok((PointSource::new(t.centre)?, t.k * average)))
            .collect::<Result<Vec<_>>>()?;
        let n = parts.parts() as f64;
        let point_weights = (1..parts.parts())
            .map(|k| (k as f64 / n, (n - k as f64) / n))
            .collect();
        let clearance = match scenario.sampling.altitude_check {
            AltitudeCheck::Sampled => ClearanceMethod::Sampled {
                parts: scenario.sampling.terrain_checks_per_segment,
            },
            AltitudeCheck::Exact => ClearanceMethod::Exact,
        };
        let pyramid =
            (clearance == ClearanceMethod::Exact).then(|| MaxPyramid::new(&terrain, lookup));
        let chance = chance_bounds(&scenario)?;
        let k = scenario.sampling.terrain_checks_per_segment;
        let terrain_parameters = (1..k).map(|q| q as f64 / k as f64).collect();
        let objectives = scenario.objectives.objectives().to_vec();
        let needs_threat = objectives
            .iter()
            .any(|o| o.criterion() == Criterion::Threat);
        let name = if scenario.name.is_empty() {
            "umotp".to_owned()
        } else {
            format!("umotp ({})", scenario.name)
        };
        Ok(Self {
            distance_floor: readings.distance_floor,
            terrain,
            lookup,
            clearance,
            pyramid,
            encoding,
            mean_height,
            limits,
            fuel,
            concealment,
            threat,
            cylinders,
            cubes,
            radars,
            point_weights,
            chance,
            parts,
            terrain_parameters,
            objectives,
            needs_threat,
            name,
            scenario,
            georeference: None,
            airspace: zones.airspace,
            zone_names: zones.names,
            ignored_zones: zones.ignored,
        })
    }

    /// The no-fly zones in the planning frame (empty without `[airspace]`).
    pub fn airspace(&self) -> &Airspace {
        &self.airspace
    }

    /// The name of each zone of [`TrajectoryProblem::airspace`], in its order (the zone
    /// index of a [`crate::ConstraintEntry`]).
    pub fn zone_names(&self) -> &[String] {
        &self.zone_names
    }

    /// How many zones of the scenario lie wholly outside the planning space and were left
    /// out.
    pub fn ignored_zones(&self) -> usize {
        self.ignored_zones
    }

    /// The scenario this problem was built from (for a georeferenced scenario, the planar
    /// one in its planning frame, see [`TrajectoryProblem::georeference`]).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// How planned points map back to WGS84 and to the scenario file's coordinates; `None`
    /// for a planar scenario.
    pub fn georeference(&self) -> Option<&Georeference> {
        self.georeference.as_ref()
    }

    /// The terrain grid, in the scenario's unit.
    pub fn terrain(&self) -> &HeightGrid {
        &self.terrain
    }

    /// The height lookup used for the altitude constraint.
    pub fn lookup(&self) -> HeightLookup {
        self.lookup
    }

    /// How the minimum-altitude constraint is checked along a segment.
    pub fn clearance_method(&self) -> ClearanceMethod {
        self.clearance
    }

    /// The decision encoding.
    pub fn encoding(&self) -> &dyn Encoding {
        self.encoding.as_ref()
    }

    /// The objectives, in the order of the objective buffer.
    pub fn objectives(&self) -> &[Objective] {
        &self.objectives
    }

    /// The number `N` of intermediate nodes.
    pub fn num_nodes(&self) -> usize {
        self.scenario.nodes
    }

    /// `h_avg`, the mean terrain height.
    pub fn mean_height(&self) -> f64 {
        self.mean_height
    }

    /// The precomputed monotone sum of a criterion (its means and Gram matrix).
    pub fn criterion_sum(&self, criterion: Criterion) -> &MonotoneSum {
        match criterion {
            Criterion::Fuel => &self.fuel,
            Criterion::Concealment => &self.concealment,
            Criterion::Threat => &self.threat,
        }
    }

    /// The trajectory `P_0..P_{N+1}` of a decision vector.
    ///
    /// # Errors
    /// As [`Encoding::decode`].
    pub fn path_of(&self, x: &[f64]) -> Result<Vec<Point3<f64>>> {
        let mut path = vec![Point3::origin(); self.num_nodes() + 2];
        self.encoding.decode(x, &mut path)?;
        Ok(path)
    }

    /// The decision vector of a trajectory of `N + 2` points.
    ///
    /// # Errors
    /// As [`Encoding::encode`].
    pub fn decision_of(&self, path: &[Point3<f64>]) -> Result<Vec<f64>> {
        let mut x = vec![0.0; self.encoding.bounds().len()];
        self.encoding.encode(path, &mut x)?;
        Ok(x)
    }

    /// The full evaluation of a decision vector.
    ///
    /// # Errors
    /// As [`TrajectoryProblem::evaluate_path`].
    pub fn evaluate_decision(&self, x: &[f64]) -> Result<Evaluation> {
        self.evaluate_path(&self.path_of(x)?)
    }

    /// The full evaluation of a trajectory `P_0..P_{N+1}`: every criterion's moments, the
    /// objective values and the per-constraint report. The path may have any number of points
    /// (at least 2), but its ends must be the scenario's start and target (to 1e-9).
    ///
    /// # Errors
    /// [`TrajectoryError::DimensionMismatch`] for fewer than 2 points,
    /// [`TrajectoryError::NonFinitePoint`], [`TrajectoryError::EndpointMismatch`]; terrain
    /// lookup errors for points outside the terrain; [`TrajectoryError::PointBelowTerrain`]
    /// when the altitudes sum below 0 (a point deep underground). A georeferenced problem
    /// names the points of these errors in the scenario's coordinates, and a point off the
    /// terrain with [`TrajectoryError::OutsideTerrain`].
    pub fn evaluate_path(&self, path: &[Point3<f64>]) -> Result<Evaluation> {
        self.evaluate_local_path(path)
            .map_err(|error| in_scenario_coordinates(self.georeference.as_ref(), error))
    }

    /// [`TrajectoryProblem::evaluate_path`] with its errors in the planning frame.
    fn evaluate_local_path(&self, path: &[Point3<f64>]) -> Result<Evaluation> {
        if path.len() < 2 {
            return Err(TrajectoryError::DimensionMismatch {
                what: "path",
                expected: self.num_nodes() + 2,
                actual: path.len(),
            });
        }
        for (index, p) in path.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(TrajectoryError::NonFinitePoint {
                    index,
                    x: p.x,
                    y: p.y,
                    h: p.z,
                });
            }
        }
        let ends = [
            ("start", path[0], self.scenario.start),
            ("target", path[path.len() - 1], self.scenario.target),
        ];
        for (which, found, expected) in ends {
            if (found - expected).norm() > 1e-9 {
                return Err(TrajectoryError::EndpointMismatch {
                    which,
                    x: found.x,
                    y: found.y,
                    h: found.z,
                    expected_x: expected.x,
                    expected_y: expected.y,
                    expected_h: expected.z,
                });
            }
        }
        // A node off a terrain that refuses outside points is named itself: the checks along
        // the segments would name the first point sampled off it, between two of the user's
        // nodes (`(110, 50)` for a node at `(150, 50)`). Inside a rectangle a segment between
        // two nodes inside stays inside.
        let grid = &self.terrain;
        if grid.outside_policy() == skyfront_geometry::OutsidePolicy::Error
            && let Some(node) = path
                .iter()
                .find(|p| !grid.contains_within_rounding(p.x, p.y))
        {
            let (low, high) = (grid.spec().origin, grid.max_corner());
            return Err(TrajectoryError::Geometry(
                skyfront_geometry::Error::OutsideExtent {
                    x: node.x,
                    y: node.y,
                    x_min: low.x,
                    x_max: high.x,
                    y_min: low.y,
                    y_max: high.y,
                },
            ));
        }
        let mut report = ConstraintReport::default();
        let mut coefficients = vec![0.0; self.threat.len()];
        let sums = self.visit_path(path, &mut coefficients, true, &mut report)?;
        // Family order, then segment order (the pass produces them segment by segment).
        report
            .entries
            .sort_by_key(|e| (e.family.index(), e.segment, e.zone));
        if sums.altitude < 0.0 {
            return Err(self.deepest_point_below_terrain(path));
        }
        let moments = self.criteria_moments(&sums, &coefficients)?;
        let objectives = self.objectives.iter().map(|o| o.value(&moments)).collect();
        Ok(Evaluation {
            moments,
            objectives,
            aggregated_constraints: report
                .aggregated_for(!self.chance.is_empty(), !self.airspace.is_empty()),
            feasible: report.is_feasible(),
            constraints: report,
            length: sums.length,
            altitude_sum: sums.altitude,
            threat_coefficients: coefficients,
        })
    }

    /// The error for a path whose altitudes sum below 0: its point deepest below the terrain
    /// (the lowest point if the terrain cannot be read there).
    fn deepest_point_below_terrain(&self, path: &[Point3<f64>]) -> TrajectoryError {
        let lookup = self.scenario.terrain.lookup();
        let mut deepest = (0, f64::NEG_INFINITY, 0.0);
        for (index, p) in path.iter().enumerate() {
            let ground = self.terrain.height_at(p.x, p.y, lookup).unwrap_or(0.0);
            let depth = ground - p.z;
            if depth > deepest.1 {
                deepest = (index, depth, ground);
            }
        }
        let (index, depth, terrain) = deepest;
        let p = path[index];
        TrajectoryError::PointBelowTerrain {
            index,
            x: p.x,
            y: p.y,
            h: p.z,
            terrain,
            depth,
        }
    }

    /// The objectives and the six aggregated constraint values of a trajectory
    /// `P_0..P_{N+1}`, into caller buffers (the optimiser's path, without allocation).
    ///
    /// # Errors
    /// [`TrajectoryError::DimensionMismatch`] for wrong buffer lengths; terrain lookup errors;
    /// invalid coefficients (a negative altitude sum from a path below altitude 0).
    pub fn evaluate_path_into(
        &self,
        path: &[Point3<f64>],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        with_scratch(&SCRATCH, |scratch| {
            let coefficients = &mut scratch.coefficients;
            coefficients.clear();
            coefficients.resize(self.threat.len(), 0.0);
            self.evaluate_with(path, coefficients, objectives, constraints)
        })
    }

    fn evaluate_with(
        &self,
        path: &[Point3<f64>],
        coefficients: &mut [f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        if objectives.len() != self.objectives.len() {
            return Err(TrajectoryError::DimensionMismatch {
                what: "objective buffer",
                expected: self.objectives.len(),
                actual: objectives.len(),
            });
        }
        let families = self.num_inequality_constraints();
        if constraints.len() != families {
            return Err(TrajectoryError::DimensionMismatch {
                what: "constraint buffer",
                expected: families,
                actual: constraints.len(),
            });
        }
        if path.len() < 2 {
            return Err(TrajectoryError::DimensionMismatch {
                what: "path",
                expected: self.num_nodes() + 2,
                actual: path.len(),
            });
        }
        let mut aggregate = FamilyAggregate::default();
        let sums = self.visit_path(path, coefficients, self.needs_threat, &mut aggregate)?;
        aggregate.write(
            !self.chance.is_empty(),
            !self.airspace.is_empty(),
            constraints,
        );
        let moments = self.criteria_moments(&sums, coefficients)?;
        for (slot, objective) in objectives.iter_mut().zip(&self.objectives) {
            *slot = objective.value(&moments);
        }
        Ok(())
    }

    /// Moments of the three criteria from the path sums (fast path of skyfront-uncertain).
    fn criteria_moments(&self, sums: &PathSums, coefficients: &[f64]) -> Result<CriteriaMoments> {
        // A sum past f64 (a point far outside the space) is named as such, not as the
        // uncertain sum's "coefficient 0 = inf".
        let overflow = |criterion, quantity, value: f64| {
            move |error| {
                if value.is_finite() {
                    TrajectoryError::Uncertain(error)
                } else {
                    TrajectoryError::CriterionOverflow {
                        criterion,
                        quantity,
                        value,
                    }
                }
            }
        };
        let fuel = self
            .fuel
            .moments(&[sums.length, 1.0], 0.0)
            .map_err(overflow("fuel", "the path's length", sums.length))?;
        let concealment = self
            .concealment
            .moments(&[sums.altitude, self.mean_height], 0.0)
            .map_err(overflow(
                "concealment",
                "the path's altitude term",
                sums.altitude,
            ))?;
        let threat = if self.needs_threat || coefficients.iter().any(|&a| a != 0.0) {
            self.threat.moments(coefficients, 0.0).map_err(|error| {
                match coefficients.iter().find(|a| !a.is_finite()) {
                    Some(&value) => TrajectoryError::CriterionOverflow {
                        criterion: "threat",
                        quantity: "a threat's coefficient",
                        value,
                    },
                    None => TrajectoryError::Uncertain(error),
                }
            })?
        } else {
            skyfront_uncertain::Moments::default()
        };
        let sd = |m: &skyfront_uncertain::Moments| m.variance.max(0.0).sqrt();
        Ok(CriteriaMoments {
            expected_value: [
                fuel.expected_value,
                concealment.expected_value,
                threat.expected_value,
            ],
            standard_deviation: [sd(&fuel), sd(&concealment), sd(&threat)],
        })
    }

    /// One pass over the segments: constraint values into `sink`, threat coefficients into
    /// `coefficients` (when `threats` is set), and the length and altitude sums.
    fn visit_path<S: ConstraintSink>(
        &self,
        path: &[Point3<f64>],
        coefficients: &mut [f64],
        threats: bool,
        sink: &mut S,
    ) -> Result<PathSums> {
        with_scratch(&SAMPLES, |samples| {
            self.visit_path_with(path, coefficients, threats, sink, samples)
        })
    }

    fn visit_path_with<S: ConstraintSink>(
        &self,
        path: &[Point3<f64>],
        coefficients: &mut [f64],
        threats: bool,
        sink: &mut S,
        samples: &mut SamplePoints,
    ) -> Result<PathSums> {
        samples.reset(path.len().saturating_sub(1) * self.point_weights.len());
        coefficients.iter_mut().for_each(|a| *a = 0.0);
        let sums = self.visit_segments(path, threats, sink, samples)?;
        if threats {
            self.accumulate_threats(samples, &[0, samples.len()], coefficients);
        }
        Ok(sums)
    }

    /// The pass over the segments of [`TrajectoryProblem::visit_path_with`] without the threat
    /// coefficients: appends the path's sample points to `samples` (when `threats` is set)
    /// for [`TrajectoryProblem::accumulate_threats`] to use, alone or with other paths'.
    /// Inlined into [`Self::evaluate_block`]'s vector versions.
    #[inline(always)]
    fn visit_segments<S: ConstraintSink>(
        &self,
        path: &[Point3<f64>],
        threats: bool,
        sink: &mut S,
        samples: &mut SamplePoints,
    ) -> Result<PathSums> {
        samples.turns.clear();
        let limits = &self.limits;
        let mut length = 0.0;
        let mut altitude = 0.0;
        let mut previous_projection: Option<(f64, f64)> = None;
        let sampled = matches!(self.clearance, ClearanceMethod::Sampled { .. });
        if sampled {
            self.gather_terrain(path, &mut samples.terrain, &mut samples.cells);
        }
        let inner = self.terrain_parameters.len();
        let mut start_clearance = path
            .first()
            .and_then(|p| self.node_clearance(sampled, 0, p, &samples.terrain));
        for (i, pair) in path.windows(2).enumerate() {
            let segment = i + 1;
            let (from, to) = (&pair[0], &pair[1]);
            let (dx, dy, dh) = (to.x - from.x, to.y - from.y, to.z - from.z);
            // sqrt rather than hypot: km coordinates are far from overflow, and hypot is a
            // slow libm call on the hot path.
            let horizontal_squared = dx * dx + dy * dy;
            let horizontal = horizontal_squared.sqrt();
            let segment_length = (horizontal_squared + dh * dh).sqrt();
            length += segment_length;
            altitude += 0.5 * (from.z + to.z);
            sink.push(
                ConstraintFamily::MinSegmentLength,
                segment,
                limits.min_segment_length - segment_length,
            );
            if let Some((px, py)) = previous_projection {
                if S::KEEPS_EVERY_VALUE {
                    sink.push(
                        ConstraintFamily::MaxTurningAngle,
                        segment - 1,
                        turning_angle(px, py, dx, dy) - limits.max_turning_angle,
                    );
                } else {
                    samples.turns.push(Turn::new(px, py, dx, dy));
                }
            }
            previous_projection = Some((dx, dy));
            sink.push(
                ConstraintFamily::MaxClimbAngle,
                segment,
                dh.abs() - limits.tan_climb * horizontal,
            );
            let end_clearance = self.node_clearance(sampled, i + 1, to, &samples.terrain);
            let pyramid = self.pyramid.as_ref().filter(|_| !S::KEEPS_EVERY_VALUE);
            let minimum = match (self.clearance, start_clearance, end_clearance) {
                (ClearanceMethod::Sampled { parts }, Some(a), Some(b)) => {
                    let first = path.len() + i * inner;
                    let heights = &samples.terrain[first..first + inner];
                    self.sampled_segment_clearance(from, to, parts, (a, b), heights)
                }
                // The exact check where only violations count (an aggregate sink): exact
                // where the segment is below h_min, a bound >= h_min elsewhere, from the
                // max-pyramid (skyfront-geometry's `exact_clearance_floored`).
                (ClearanceMethod::Exact, ..) if let Some(pyramid) = pyramid => self
                    .terrain
                    .exact_clearance_floored(pyramid, from, to, limits.min_altitude)?,
                // The exact check with every value kept, or a segment leaving the terrain: the
                // grid's own method and outside policy (an error by default).
                _ => {
                    self.terrain
                        .segment_clearance(from, to, self.clearance, self.lookup)?
                        .minimum
                }
            };
            start_clearance = end_clearance;
            sink.push(
                ConstraintFamily::MinAltitude,
                segment,
                limits.min_altitude - minimum,
            );
            for bound in &self.chance {
                let d_min = self
                    .parts
                    .points(from, to)
                    .chain([*from, *to])
                    .map(|p| bound.shape.distance_to(&p))
                    .fold(f64::INFINITY, f64::min);
                sink.push_threat(segment, bound.threat, bound.required - d_min);
            }
            // No-fly zones: the length inside each candidate zone of the index for a report;
            // for an aggregate, after this loop.
            if S::KEEPS_EVERY_VALUE {
                self.airspace.segment_lengths(from, to, |zone, length| {
                    sink.push_zone(segment, zone, length);
                });
            }
        }
        if threats {
            samples.push_path(path, &self.point_weights);
        }
        if !S::KEEPS_EVERY_VALUE {
            // Only the zones entered (length > 0), which a zero changes not (the family's
            // value is the sum of the lengths, or 0 when none), in one call for the path:
            // the same values in the same order within the family as a call a segment
            // (an aggregate's families are independent).
            self.airspace.path_entries(path, |segment, zone, length| {
                sink.push_zone(segment, zone, length);
            });
            self.push_decisive_turns(&samples.turns, sink);
        }
        sink.push(ConstraintFamily::MaxLength, 0, length - limits.max_length);
        let last = path.len() - 1;
        let (from, to) = (&path[last - 1], &path[last]);
        let phi = (to.y - from.y).atan2(to.x - from.x);
        sink.push(
            ConstraintFamily::ApproachAngle,
            last,
            approach_angle_value(phi, limits.approach_centre, limits.approach_half_width),
        );
        Ok(PathSums { length, altitude })
    }

    /// The clearance of node `k` of a path, `p`: from the gathered heights for the sampled
    /// check (the same lookup, so the same value), else looked up here; `None` outside the
    /// terrain. A method rather than a closure, so that it is inlined into the segment loop
    /// (the closure was called once a segment, 4.0 M calls in the default plan).
    #[inline(always)]
    fn node_clearance(
        &self,
        sampled: bool,
        k: usize,
        p: &Point3<f64>,
        gathered: &[f64],
    ) -> Option<f64> {
        if sampled {
            self.terrain.contains(p.x, p.y).then(|| p.z - gathered[k])
        } else {
            self.point_clearance(p)
        }
    }

    /// The turning-angle values that decide an aggregate sink's result, in segment order:
    /// every turn that may exceed the limit and every turn that may be the largest. The others
    /// (`g < 0` and below the largest) would change nothing, and their `atan2` is skipped.
    /// Which turns those are is decided on `cos theta = dot / sqrt(cross^2 + dot^2)`, which
    /// needs no transcendental, with a margin of `1e-12` far above its rounding (a few ulp),
    /// so the decisive turns are always among the pushed ones and the aggregate is
    /// bit-identical to pushing them all (tested).
    fn push_decisive_turns<S: ConstraintSink>(&self, turns: &[Turn], sink: &mut S) {
        const MARGIN: f64 = 1e-12;
        let limits = &self.limits;
        let smallest_cosine = turns.iter().map(|t| t.cosine).fold(f64::INFINITY, f64::min);
        let limit_cosine = self.limits.max_turning_angle.cos();
        for (index, turn) in turns.iter().enumerate() {
            // A NaN cosine (no reliable one) is always decisive.
            let within = |bound: f64| turn.cosine.is_nan() || turn.cosine <= bound + MARGIN;
            let may_violate = within(limit_cosine);
            let may_be_largest = within(smallest_cosine);
            if may_violate || may_be_largest {
                sink.push(
                    ConstraintFamily::MaxTurningAngle,
                    index + 1,
                    turn.angle() - limits.max_turning_angle,
                );
            }
        }
    }

    /// Adds `K_j (1/n) sum_k w_j(d)` over every sample point of a path to every threat
    /// coefficient (`K_j / n` and the cloud divisor are folded into the stored factors), for
    /// one or more paths: path `r`'s points are `offsets[r]..offsets[r + 1]` of `samples`, its
    /// coefficients row `r` of `coefficients` (one value per threat).
    ///
    /// One pass per threat over all sample points (structure of arrays), rather than one pass
    /// per point over all threats: each `A_j` still receives its terms in the same order
    /// (segment by segment, point by point), so the sums are bit-identical to the point-major
    /// loop (tested against it), while the distances of one threat to all points form one
    /// branch-free loop, over every path of a batch at once.
    ///
    /// Each threat's terms are first computed into a buffer (a map without dependencies, which
    /// the compiler vectorises), then added in order, path by path.
    ///
    /// Compiled twice, for the processor's widest vectors where it has AVX2 and for the
    /// baseline otherwise ([`wide`]): the same operations on the same numbers, so the same
    /// bits either way.
    fn accumulate_threats(
        &self,
        samples: &mut SamplePoints,
        offsets: &[usize],
        coefficients: &mut [f64],
    ) {
        struct Pass<'a> {
            problem: &'a TrajectoryProblem,
            samples: &'a mut SamplePoints,
            offsets: &'a [usize],
            coefficients: &'a mut [f64],
        }
        impl pulp::WithSimd for Pass<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) {
                let Pass {
                    problem,
                    samples,
                    offsets,
                    coefficients,
                } = self;
                problem.accumulate_threats_in(samples, offsets, coefficients);
            }
        }
        wide(Pass {
            problem: self,
            samples,
            offsets,
            coefficients,
        });
    }

    /// [`Self::accumulate_threats`]' body, inlined into each of [`wide`]'s versions.
    #[inline(always)]
    fn accumulate_threats_in(
        &self,
        samples: &mut SamplePoints,
        offsets: &[usize],
        coefficients: &mut [f64],
    ) {
        let floor = self.distance_floor;
        let floor_squared = floor * floor;
        let threats = self.cylinders.len() + self.cubes.len() + self.radars.len();
        debug_assert_eq!(
            coefficients.len(),
            threats * offsets.len().saturating_sub(1)
        );
        let SamplePoints {
            x: xs,
            y: ys,
            z: zs,
            terms,
            ..
        } = samples;
        let (xs, ys, zs) = (&xs[..], &ys[..], &zs[..]);
        terms.resize(xs.len(), 0.0);
        let mut add_in_order = |column: usize, terms: &[f64]| {
            add_rows_in_order(terms, offsets, coefficients, threats, column)
        };
        let mut column = 0;
        for (shape, factor) in &self.cylinders {
            let axis = shape.axis();
            for ((t, &x), &y) in terms.iter_mut().zip(xs).zip(ys) {
                *t = cylinder_term(x, y, axis, *factor, floor);
            }
            add_in_order(column, terms);
            column += 1;
        }
        for (shape, factor) in &self.cubes {
            let centre = shape.centre();
            for (((t, &x), &y), &z) in terms.iter_mut().zip(xs).zip(ys).zip(zs) {
                *t = cube_term(x, y, z, centre, *factor, floor);
            }
            add_in_order(column, terms);
            column += 1;
        }
        for (shape, factor) in &self.radars {
            let centre = shape.centre();
            for (((t, &x), &y), &z) in terms.iter_mut().zip(xs).zip(ys).zip(zs) {
                *t = radar_term(x, y, z, centre, *factor, floor_squared);
            }
            add_in_order(column, terms);
            column += 1;
        }
    }

    /// [`Self::accumulate_threats_in`] for a batch block's points in lanes
    /// ([`LanePoints`]): the same terms (the same functions of the same points), each lane's
    /// summed in its path's order from 0, so every coefficient is the one the path-major pass
    /// gives, bit for bit; but the [`LANES`] paths of a group are summed by one vector
    /// addition a point, with no buffer of terms between the map and the sums.
    #[inline(always)]
    fn accumulate_threats_in_lanes(
        &self,
        lanes: &LanePoints,
        rows: usize,
        coefficients: &mut [f64],
    ) {
        let floor = self.distance_floor;
        let floor_squared = floor * floor;
        let threats = self.cylinders.len() + self.cubes.len() + self.radars.len();
        debug_assert_eq!(coefficients.len(), threats * rows);
        let group = lanes.points * LANES;
        let (xs, ys, zs) = (&lanes.x[..], &lanes.y[..], &lanes.z[..]);
        let mut store = |g: usize, column: usize, sums: [f64; LANES]| {
            for (q, sum) in sums.into_iter().enumerate() {
                let row = g * LANES + q;
                if row < rows {
                    coefficients[row * threats + column] = sum;
                }
            }
        };
        for g in 0..rows.div_ceil(LANES) {
            let range = g * group..(g + 1) * group;
            let (gx, _) = xs[range.clone()].as_chunks::<LANES>();
            let (gy, _) = ys[range.clone()].as_chunks::<LANES>();
            let (gz, _) = zs[range].as_chunks::<LANES>();
            let mut column = 0;
            for (shape, factor) in &self.cylinders {
                let axis = shape.axis();
                let mut sums = [0.0; LANES];
                for (x, y) in gx.iter().zip(gy) {
                    for q in 0..LANES {
                        sums[q] += cylinder_term(x[q], y[q], axis, *factor, floor);
                    }
                }
                store(g, column, sums);
                column += 1;
            }
            for (shape, factor) in &self.cubes {
                let centre = shape.centre();
                let mut sums = [0.0; LANES];
                for ((x, y), z) in gx.iter().zip(gy).zip(gz) {
                    for q in 0..LANES {
                        sums[q] += cube_term(x[q], y[q], z[q], centre, *factor, floor);
                    }
                }
                store(g, column, sums);
                column += 1;
            }
            for (shape, factor) in &self.radars {
                let centre = shape.centre();
                let mut sums = [0.0; LANES];
                for ((x, y), z) in gx.iter().zip(gy).zip(gz) {
                    for q in 0..LANES {
                        sums[q] += radar_term(x[q], y[q], z[q], centre, *factor, floor_squared);
                    }
                }
                store(g, column, sums);
                column += 1;
            }
        }
    }

    /// [`Problem::evaluate_batch`] of the rows of one block (at most [`BATCH_BLOCK`]), into
    /// their rows of `objectives` and `constraints`: each path's segments as in
    /// [`Problem::evaluate`], then one threat pass over the sample points of all the block's
    /// paths, then each path's moments. Every value is the one `evaluate` gives (tested).
    ///
    /// Compiled for the processor's widest vectors ([`wide`]), the pass over the segments and
    /// the threat pass inlined into it: the loops over sample points four numbers at a time
    /// with AVX2, and the rest in the three-operand encoding, which needs fewer register
    /// copies; the same bits.
    fn evaluate_block(
        &self,
        scratch: &mut BatchScratch,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        struct Block<'a> {
            problem: &'a TrajectoryProblem,
            scratch: &'a mut BatchScratch,
            variables: &'a [f64],
            objectives: &'a mut [f64],
            constraints: &'a mut [f64],
        }
        impl pulp::WithSimd for Block<'_> {
            type Output = Result<()>;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> Result<()> {
                let Block {
                    problem,
                    scratch,
                    variables,
                    objectives,
                    constraints,
                } = self;
                problem.evaluate_block_in(scratch, variables, objectives, constraints)
            }
        }
        wide(Block {
            problem: self,
            scratch,
            variables,
            objectives,
            constraints,
        })
    }

    /// [`Self::evaluate_block`]'s body, inlined into each of [`wide`]'s versions.
    #[inline(always)]
    fn evaluate_block_in(
        &self,
        scratch: &mut BatchScratch,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        let (nv, no) = (self.num_variables(), self.objectives.len());
        let families = self.num_inequality_constraints();
        let rows = variables.len() / nv;
        let threats = self.threat.len();
        let BatchScratch {
            path,
            samples,
            sums,
            coefficients,
            lanes,
        } = scratch;
        path.resize(self.num_nodes() + 2, Point3::origin());
        // The threat points go into lanes (`LanePoints`), not into `samples`.
        samples.reset(0);
        lanes.reset(
            if self.needs_threat { rows } else { 0 },
            path.len(),
            (path.len() - 1) * self.point_weights.len(),
        );
        sums.clear();
        for (row, (x, g)) in variables
            .chunks_exact(nv)
            .zip(constraints.chunks_exact_mut(families))
            .enumerate()
        {
            self.encoding.decode(x, path)?;
            let mut aggregate = FamilyAggregate::default();
            sums.push(self.visit_segments(path, false, &mut aggregate, samples)?);
            if self.needs_threat {
                lanes.write_nodes(row, path);
                if row % LANES == LANES - 1 || row + 1 == rows {
                    lanes.fill_group(row / LANES, &self.point_weights);
                }
            }
            aggregate.write(!self.chance.is_empty(), !self.airspace.is_empty(), g);
        }
        coefficients.clear();
        coefficients.resize(rows * threats, 0.0);
        if self.needs_threat {
            self.accumulate_threats_in_lanes(lanes, rows, coefficients);
        }
        for (row, (f, path_sums)) in objectives.chunks_exact_mut(no).zip(sums.iter()).enumerate() {
            let a = &coefficients[row * threats..(row + 1) * threats];
            let moments = self.criteria_moments(path_sums, a)?;
            for (slot, objective) in f.iter_mut().zip(&self.objectives) {
                *slot = objective.value(&moments);
            }
        }
        Ok(())
    }

    /// The lowest clearance (altitude minus terrain) of segment `from -> to`, given the
    /// clearances at its two ends. The sampled check of the paper at the `k + 1` points
    /// `from + (to - from) q / k` (the formula of skyfront-geometry's `sampled_clearance`, so
    /// the result is the same number, tested). Kept here rather than calling
    /// `sampled_clearance` because it is genuinely cheaper on the hot path: each node's
    /// clearance is computed once and shared by its two segments (`sampled_clearance` looks
    /// both ends up again), the inner points use the grid's clamped lookup without a
    /// `Result` or extent check (both ends are inside the extent, hence the whole segment),
    /// and it does not track where the minimum occurs.
    #[inline(always)]
    fn sampled_segment_clearance(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        parts: usize,
        ends: (f64, f64),
        heights: &[f64],
    ) -> f64 {
        let _ = parts;
        let mut lowest = ends.0.min(ends.1);
        let step = to - from;
        debug_assert_eq!(self.terrain_parameters.len() + 1, parts);
        debug_assert_eq!(self.terrain_parameters.len(), heights.len());
        for (&t, &height) in self.terrain_parameters.iter().zip(heights) {
            let p = from + step * t;
            let clearance = p.z - height;
            lowest = lowest.min(clearance);
        }
        lowest
    }

    /// The terrain heights the sampled altitude check reads for `path`, into `heights`
    /// (cleared first): `height_clamped` at every node, then at each segment's inner samples
    /// `from + (to - from) t`, `t` in `terrain_parameters`, computed as
    /// [`Self::sampled_segment_clearance`] computes them, so the same values.
    ///
    /// Gathered in one tight loop before the pass over the segments rather than inside it: the
    /// paper's grid (2 MB) does not stay in a core's cache, and the loads, independent of each
    /// other, then overlap in the processor instead of each waiting between the segments'
    /// other work (measured in docs/benchmarks.md, "Issue 16: where the targets stand"). For
    /// the cell lookup the indices are computed first ([`Self::terrain_cells`]) and read after.
    #[inline(always)]
    fn gather_terrain(
        &self,
        path: &[Point3<f64>],
        heights: &mut Vec<f64>,
        points: &mut TerrainPoints,
    ) {
        match self.lookup {
            HeightLookup::Cell => {
                self.terrain_cells(path, points);
                let grid = self.terrain.heights();
                heights.clear();
                heights.extend(points.cells.iter().map(|&cell| grid[cell]));
            }
            HeightLookup::Bilinear => self.gather_bilinear(path, heights),
        }
    }

    /// The grid indices of [`Self::gather_terrain`]'s cell lookups, in its order: every node,
    /// then each segment's inner samples.
    ///
    /// Computed apart from the loads: with the index arithmetic among them only a few of the
    /// paper grid's cache misses (2 MB, larger than a core's L2) were in flight at once; the
    /// loop of loads alone keeps all of one path's in flight (perf: most of `gather_terrain`'s
    /// time was the load's wait). The points' coordinates are written out first and their
    /// indices computed by one call of the grid's batch lookup, two points at a time
    /// (`HeightGrid::cell_indices_clamped`: the same indices as `cell_index_clamped`).
    #[inline(always)]
    fn terrain_cells(&self, path: &[Point3<f64>], points: &mut TerrainPoints) {
        let TerrainPoints { x, y, cells } = points;
        let inner = self.terrain_parameters.len();
        let count = path.len() + path.len().saturating_sub(1) * inner;
        x.resize(count, 0.0);
        y.resize(count, 0.0);
        let (node_x, sample_x) = x.split_at_mut(path.len());
        let (node_y, sample_y) = y.split_at_mut(path.len());
        for ((x, y), p) in node_x.iter_mut().zip(node_y.iter_mut()).zip(path) {
            (*x, *y) = (p.x, p.y);
        }
        // The paper's ten parts (nine inner points) with the count known to the compiler,
        // which then writes each segment's points in whole vectors; the same numbers.
        if let Ok(parameters) = <&[f64; PAPER_INNER]>::try_from(&self.terrain_parameters[..]) {
            let (xs, _) = sample_x.as_chunks_mut::<PAPER_INNER>();
            let (ys, _) = sample_y.as_chunks_mut::<PAPER_INNER>();
            for ((xs, ys), pair) in xs.iter_mut().zip(ys.iter_mut()).zip(path.windows(2)) {
                segment_samples(xs, ys, &pair[0], &pair[1], parameters);
            }
        } else if inner > 0 {
            let samples = sample_x
                .chunks_exact_mut(inner)
                .zip(sample_y.chunks_exact_mut(inner));
            for ((xs, ys), pair) in samples.zip(path.windows(2)) {
                segment_samples(xs, ys, &pair[0], &pair[1], &self.terrain_parameters);
            }
        }
        cells.resize(count, 0);
        self.terrain.cell_indices_clamped(x, y, cells);
    }

    /// [`Self::gather_terrain`] for the bilinear lookup.
    fn gather_bilinear(&self, path: &[Point3<f64>], heights: &mut Vec<f64>) {
        let inner = self.terrain_parameters.len();
        heights.clear();
        heights.extend(path.iter().map(|p| self.terrain.bilinear_clamped(p.x, p.y)));
        for pair in path.windows(2) {
            let (from, to) = (&pair[0], &pair[1]);
            let step = to - from;
            heights.extend(self.terrain_parameters.iter().map(|&t| {
                let p = from + step * t;
                self.terrain.bilinear_clamped(p.x, p.y)
            }));
        }
        debug_assert_eq!(
            heights.len(),
            path.len() + path.len().saturating_sub(1) * inner
        );
    }

    /// The clearance `h - terrain(x, y)` of one point, `None` outside the terrain extent.
    #[inline]
    fn point_clearance(&self, p: &Point3<f64>) -> Option<f64> {
        self.terrain
            .contains(p.x, p.y)
            .then(|| p.z - self.terrain.height_clamped(p.x, p.y, self.lookup))
    }
}

impl Problem for TrajectoryProblem {
    fn bounds(&self) -> &Bounds {
        self.encoding.bounds()
    }

    fn num_objectives(&self) -> usize {
        self.objectives.len()
    }

    /// The six aggregated constraint families of the paper, plus the chance constraints when
    /// some threat has a belief degree, plus the no-fly family when the scenario has zones
    /// (see [`crate::constraint`]).
    fn num_inequality_constraints(&self) -> usize {
        FamilyAggregate::count(!self.chance.is_empty(), !self.airspace.is_empty())
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn evaluate(
        &self,
        x: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> skyfront_moo::Result<()> {
        with_scratch(&SCRATCH, |scratch| {
            scratch.path.resize(self.num_nodes() + 2, Point3::origin());
            self.encoding.decode(x, &mut scratch.path)?;
            scratch.coefficients.clear();
            scratch.coefficients.resize(self.threat.len(), 0.0);
            let Scratch { path, coefficients } = scratch;
            self.evaluate_with(path, coefficients, objectives, constraints)
        })
        .map_err(Into::into)
    }

    /// The rows in blocks of 32 paths: each block's threat coefficients by one pass per
    /// threat over the sample points of all its paths. The same values as
    /// [`Problem::evaluate`] row by row, bit for bit (tested).
    fn evaluate_batch(
        &self,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> skyfront_moo::Result<()> {
        skyfront_moo::check_batch(self, variables, objectives, constraints)?;
        let (nv, no) = (self.num_variables(), self.objectives.len());
        let families = self.num_inequality_constraints();
        with_scratch(&BATCH, |scratch| {
            for ((x, f), g) in variables
                .chunks(BATCH_BLOCK * nv)
                .zip(objectives.chunks_mut(BATCH_BLOCK * no))
                .zip(constraints.chunks_mut(BATCH_BLOCK * families))
            {
                self.evaluate_block(scratch, x, f, g)?;
            }
            Ok(())
        })
        .map_err(|error: TrajectoryError| error.into())
    }
}

/// The chance constraints of a scenario: one per threat with a belief degree (its own, else
/// `chance_constraints.belief`), `required = b_j(Phi_j^-1(beta_j))`.
fn chance_bounds(scenario: &Scenario) -> Result<Vec<ChanceBound>> {
    let default = scenario.chance_constraints.belief;
    let threats = &scenario.threats;
    let mut bounds = Vec::new();
    let mut add = |threat: usize,
                   field: String,
                   shape: Threat,
                   size: &Distribution,
                   belief: Option<f64>|
     -> Result<()> {
        if let Some(beta) = belief.or(default) {
            let quantile = size
                .inverse(beta)
                .map_err(|source| TrajectoryError::InvalidDistribution { field, source })?;
            bounds.push(ChanceBound {
                threat,
                shape,
                required: shape.boundary_distance(quantile),
            });
        }
        Ok(())
    };
    for (index, t) in threats.iter().enumerate() {
        let shape: Threat = match t.kind {
            ThreatKind::Cylinder => Cylinder::new(Point2::new(t.centre.x, t.centre.y))?.into(),
            ThreatKind::Cube => Cube::new(t.centre)?.into(),
            ThreatKind::PointSource => PointSource::new(t.centre)?.into(),
        };
        add(index, t.field(t.size_key()), shape, t.size, t.belief)?;
    }
    Ok(bounds)
}

/// A georeferenced problem's error that names planning-frame points, restated in the
/// scenario's coordinates (the user never wrote the frame's kilometres; issue 21 item 5).
/// Other errors, and every error of a planar problem (`georeference` `None`), are returned as
/// they are; so is one whose point cannot be mapped back (not expected for points the user's
/// own coordinates were mapped from).
fn in_scenario_coordinates(
    georeference: Option<&Georeference>,
    error: TrajectoryError,
) -> TrajectoryError {
    let Some(g) = georeference else {
        return error;
    };
    // Rounded to about 0.1 mm (1e-9 degree, or 1e-4 of a projected unit), so that the
    // round trip's last bits (-84.36999999999999) are not mistaken for the user's input.
    let scale = if g.crs().is_geographic() { 1e9 } else { 1e4 };
    let round = |v: f64| {
        let r = (v * scale).round() / scale;
        if r.is_finite() { r } else { v }
    };
    let back = |x: f64, y: f64| {
        g.to_scenario(&Point3::new(x, y, 0.0))
            .ok()
            .map(|p| (round(p.x), round(p.y)))
    };
    let restated = match &error {
        TrajectoryError::EndpointMismatch {
            which,
            x,
            y,
            h,
            expected_x,
            expected_y,
            expected_h,
        } => back(*x, *y)
            .zip(back(*expected_x, *expected_y))
            .map(|((x, y), (ex, ey))| TrajectoryError::EndpointMismatch {
                which,
                x,
                y,
                h: *h,
                expected_x: ex,
                expected_y: ey,
                expected_h: *expected_h,
            }),
        TrajectoryError::PointBelowTerrain {
            index,
            x,
            y,
            h,
            terrain,
            depth,
        } => back(*x, *y).map(|(x, y)| TrajectoryError::PointBelowTerrain {
            index: *index,
            x,
            y,
            h: *h,
            terrain: *terrain,
            depth: *depth,
        }),
        TrajectoryError::Geometry(skyfront_geometry::Error::OutsideExtent {
            x,
            y,
            x_min,
            x_max,
            y_min,
            y_max,
        }) => back(*x, *y)
            .zip(back(*x_min, *y_min))
            .zip(back(*x_max, *y_max))
            .map(|(((x, y), low), high)| TrajectoryError::OutsideTerrain {
                x,
                y,
                crs: g.crs().to_string(),
                from: [low.0, low.1],
                to: [high.0, high.1],
            }),
        TrajectoryError::Airspace {
            origin,
            feature,
            name,
            fault: crate::airspace::AirspaceFault::ContainsEndpoint { which, x, y, h },
        } => back(*x, *y).map(|(x, y)| TrajectoryError::Airspace {
            origin: origin.clone(),
            feature: *feature,
            name: name.clone(),
            fault: crate::airspace::AirspaceFault::ContainsEndpoint { which, x, y, h: *h },
        }),
        _ => None,
    };
    restated.unwrap_or(error)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The point-major loop the threat pass replaced: for every sample point, every threat.
    fn point_major_coefficients(problem: &TrajectoryProblem, path: &[Point3<f64>]) -> Vec<f64> {
        let floor = problem.distance_floor;
        let mut coefficients = vec![0.0; problem.threat.len()];
        let (storms, rest) = coefficients.split_at_mut(problem.cylinders.len());
        let (clouds, radars) = rest.split_at_mut(problem.cubes.len());
        for pair in path.windows(2) {
            let (from, to) = (&pair[0], &pair[1]);
            for &(w_from, w_to) in &problem.point_weights {
                let point = Point3::new(
                    w_from * from.x + w_to * to.x,
                    w_from * from.y + w_to * to.y,
                    w_from * from.z + w_to * to.z,
                );
                for (a, (shape, factor)) in storms.iter_mut().zip(&problem.cylinders) {
                    *a += factor / shape.distance_to(&point).max(floor);
                }
                for (a, (shape, factor)) in clouds.iter_mut().zip(&problem.cubes) {
                    *a += factor / shape.distance_to(&point).max(floor);
                }
                for (a, (shape, factor)) in radars.iter_mut().zip(&problem.radars) {
                    let d2 = (point - shape.centre()).norm_squared().max(floor * floor);
                    *a += factor / (d2 * d2);
                }
            }
        }
        coefficients
    }

    /// Forwards every value to a [`FamilyAggregate`]: the aggregate as it was before the
    /// decisive-turn shortcut.
    struct EveryValue(FamilyAggregate);

    impl ConstraintSink for EveryValue {
        fn push(&mut self, family: ConstraintFamily, segment: usize, value: f64) {
            self.0.push(family, segment, value);
        }
    }

    fn random_paths(problem: &TrajectoryProblem, count: usize) -> Vec<Vec<Point3<f64>>> {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (start, target) = (problem.scenario().start, problem.scenario().target);
        (0..count)
            .map(|trial| {
                let nodes = problem.num_nodes();
                let mut path = vec![start];
                for i in 0..nodes {
                    let point = match trial % 4 {
                        // Anywhere: sharp turns and violations.
                        0 | 1 => Point3::new(100.0 * next(), 100.0 * next(), 8.0 * next()),
                        // Near the diagonal: gentle turns, all satisfied, several close to the
                        // largest.
                        2 => {
                            let s = (i + 1) as f64 / (nodes + 1) as f64;
                            Point3::new(100.0 * s + next(), 100.0 * s + next(), 3.0)
                        }
                        // Straight with repeated nodes: zero-length projections and equal
                        // angles.
                        _ => {
                            let s = ((i / 2) + 1) as f64 / (nodes + 1) as f64;
                            Point3::new(100.0 * s, 100.0 * s, 3.0)
                        }
                    };
                    path.push(point);
                }
                if trial % 10 == 0 {
                    path[1] = Point3::new(65.13, 22.19, 1.0);
                }
                path.push(target);
                path
            })
            .collect()
    }

    #[test]
    fn decisive_turns_give_the_aggregate_of_every_value() {
        let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
        let mut coefficients = vec![0.0; problem.threat.len()];
        for (trial, path) in random_paths(&problem, 400).iter().enumerate() {
            let mut shortcut = FamilyAggregate::default();
            problem
                .visit_path(path, &mut coefficients, true, &mut shortcut)
                .unwrap();
            let mut every = EveryValue(FamilyAggregate::default());
            problem
                .visit_path(path, &mut coefficients, true, &mut every)
                .unwrap();
            let (a, b) = (shortcut.values(), every.0.values());
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.to_bits(), y.to_bits(), "trial {trial}: {a:?} vs {b:?}");
            }
        }
    }

    fn non_negative() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            Just(0.0),
            Just(f64::INFINITY),
            Just(1e-3),
            0.0..1e3f64,
            0.0..f64::MAX
        ]
    }

    proptest::proptest! {
        /// [`larger`] is `f64::max` on the threat pass's values: finite or infinite, `>= +0`
        /// (distances, their squares and the floor), ties included.
        #[test]
        fn larger_is_max_on_non_negative_numbers(
            a in non_negative(),
            b in non_negative(),
        ) {
            proptest::prop_assert_eq!(larger(a, b).to_bits(), a.max(b).to_bits());
            proptest::prop_assert_eq!(larger(a, a).to_bits(), a.max(a).to_bits());
            let zero = (-0.0f64).abs();
            proptest::prop_assert_eq!(larger(zero, b).to_bits(), zero.max(b).to_bits());
        }
    }

    #[test]
    fn threat_pass_is_bit_identical_to_the_point_major_loop() {
        let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
        for (trial, path) in random_paths(&problem, 200).iter().enumerate() {
            let evaluation = problem.evaluate_path(path).unwrap();
            let reference = point_major_coefficients(&problem, path);
            for (a, b) in evaluation.threat_coefficients.iter().zip(&reference) {
                assert_eq!(a.to_bits(), b.to_bits(), "trial {trial}: {a} vs {b}");
            }
        }
    }

    /// Sample counts other than the paper's (which have loops of their own, with the count
    /// known to the compiler): the threat terms as the point-major loop gives them, the
    /// sampled check as skyfront-geometry's `sampled_clearance`, the batch as the rows.
    #[test]
    fn other_sample_counts_give_the_reference_values() {
        let mut scenario = Scenario::paper();
        scenario.sampling.threat_points_per_segment = 3;
        scenario.sampling.terrain_checks_per_segment = 7;
        let problem = TrajectoryProblem::new(scenario).unwrap();
        let paths = random_paths(&problem, 60);
        let mut xs = Vec::new();
        for path in &paths {
            let evaluation = problem.evaluate_path(path).unwrap();
            let reference = point_major_coefficients(&problem, path);
            for (a, b) in evaluation.threat_coefficients.iter().zip(&reference) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
            for (i, pair) in path.windows(2).enumerate() {
                let Ok(sampled) =
                    problem
                        .terrain()
                        .sampled_clearance(&pair[0], &pair[1], 7, HeightLookup::Cell)
                else {
                    continue;
                };
                let entry = evaluation
                    .constraints
                    .entries
                    .iter()
                    .find(|c| c.family == ConstraintFamily::MinAltitude && c.segment == i + 1)
                    .unwrap();
                assert_eq!(
                    entry.value.to_bits(),
                    (problem.limits.min_altitude - sampled.minimum).to_bits()
                );
            }
            xs.push(problem.decision_of(path).unwrap());
        }
        assert_batch_equals_rows(&problem, &xs);
    }

    /// Per-row [`Problem::evaluate`] and one [`Problem::evaluate_batch`] of the same rows:
    /// the same outcome, and when every row evaluates, the same bits.
    fn assert_batch_equals_rows(problem: &TrajectoryProblem, xs: &[Vec<f64>]) {
        let (no, nc) = (problem.num_objectives(), problem.num_constraints());
        let mut f = vec![0.0; xs.len() * no];
        let mut g = vec![0.0; xs.len() * nc];
        let mut rows_ok = true;
        for (i, x) in xs.iter().enumerate() {
            rows_ok &= problem
                .evaluate(
                    x,
                    &mut f[i * no..(i + 1) * no],
                    &mut g[i * nc..(i + 1) * nc],
                )
                .is_ok();
        }
        let flat: Vec<f64> = xs.concat();
        let mut batch_f = vec![0.0; f.len()];
        let mut batch_g = vec![0.0; g.len()];
        let batch = problem.evaluate_batch(&flat, &mut batch_f, &mut batch_g);
        assert_eq!(batch.is_ok(), rows_ok, "{batch:?}");
        if rows_ok {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&batch_f), bits(&f));
            assert_eq!(bits(&batch_g), bits(&g));
        }
    }

    #[test]
    fn batch_evaluation_is_bit_identical_to_row_by_row() {
        let mut chance = Scenario::paper();
        chance.chance_constraints.belief = Some(0.9);
        for scenario in [Scenario::paper(), chance] {
            let problem = TrajectoryProblem::new(scenario).unwrap();
            let xs: Vec<Vec<f64>> = random_paths(&problem, 150)
                .iter()
                .map(|path| problem.decision_of(path).unwrap())
                .filter(|x| {
                    problem
                        .evaluate(x, &mut [0.0; 6], &mut vec![0.0; problem.num_constraints()])
                        .is_ok()
                })
                .collect();
            assert!(xs.len() > 100);
            // One block, a partial block, several blocks.
            for count in [1, 7, 32, 33, xs.len()] {
                assert_batch_equals_rows(&problem, &xs[..count]);
            }
        }
    }

    #[test]
    fn batch_checks_its_buffers() {
        let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
        let n = problem.num_variables();
        let result = problem.evaluate_batch(&vec![0.5; n + 1], &mut [0.0; 6], &mut [0.0; 6]);
        assert!(matches!(
            result,
            Err(skyfront_moo::MooError::DimensionMismatch {
                what: "batch decision vectors",
                ..
            })
        ));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]

        /// Anywhere in the box (many rows leave the terrain or violate constraints).
        #[test]
        fn batch_equals_rows_anywhere_in_the_box(
            fractions in proptest::collection::vec(0.0f64..=1.0, 45..45 * 40),
        ) {
            let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
            let n = problem.num_variables();
            let bounds = problem.bounds();
            let xs: Vec<Vec<f64>> = fractions
                .chunks_exact(n)
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(k, t)| bounds.lower()[k] + t * (bounds.upper()[k] - bounds.lower()[k]))
                        .collect()
                })
                .collect();
            // Rows one by one too, so that failing rows do not hide the others.
            for x in &xs {
                assert_batch_equals_rows(&problem, std::slice::from_ref(x));
            }
            assert_batch_equals_rows(&problem, &xs);
        }
    }
}
