//! Shared by the criterion benches (`trajectory.rs`) and the instruction-count driver
//! (`instructions.rs`, run under callgrind by `scripts/callgrind.sh`): the benched problems
//! and the scalar floor of one evaluation.
#![allow(dead_code)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

/// The paper scenario with `nodes` nodes and the threat list repeated `copies` times (shifted
/// so that the copies are distinct threats).
pub fn problem(nodes: usize, copies: usize) -> TrajectoryProblem {
    let mut scenario = Scenario::paper();
    scenario.nodes = nodes;
    let paper = scenario.threats.clone();
    for copy in 1..copies {
        let shift = 3.0 * copy as f64;
        for mut t in paper.thunderstorms.clone() {
            t.centre.x += shift;
            scenario.threats.thunderstorms.push(t);
        }
        for mut t in paper.clouds.clone() {
            t.centre.x += shift;
            scenario.threats.clouds.push(t);
        }
        for mut t in paper.radars.clone() {
            t.centre.x += shift;
            scenario.threats.radars.push(t);
        }
    }
    TrajectoryProblem::new(scenario).unwrap()
}

/// The paper scenario with `count` threats spread over the space by a fixed seed, a third of
/// each kind, radii and sides near the paper's (Table 3): the scenario of issue 15's build
/// times (500 to 4,000 threats).
pub fn many_threats(count: usize) -> Scenario {
    use rand::Rng;
    use skyfront_uncertain::{Linear, Normal};
    let mut scenario = Scenario::paper();
    let storm = scenario.threats.thunderstorms[0].clone();
    let cloud = scenario.threats.clouds[0].clone();
    let radar = scenario.threats.radars[0].clone();
    scenario.threats.thunderstorms.clear();
    scenario.threats.clouds.clear();
    scenario.threats.radars.clear();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(15);
    for j in 0..count {
        let (x, y) = (rng.random_range(5.0..95.0), rng.random_range(5.0..95.0));
        let e = rng.random_range(3.0..8.0);
        let sigma = rng.random_range(0.8..2.5);
        match j % 3 {
            0 => {
                let mut t = storm.clone();
                t.name = format!("storm {j}");
                t.centre = nalgebra::Point2::new(x, y);
                t.radius = Normal::new(e, sigma).unwrap().into();
                scenario.threats.thunderstorms.push(t);
            }
            1 => {
                let mut t = cloud.clone();
                t.name = format!("cloud {j}");
                t.centre = nalgebra::Point3::new(x, y, rng.random_range(4.0..7.0));
                t.side = Linear::new(e, e + 2.0 * sigma).unwrap().into();
                scenario.threats.clouds.push(t);
            }
            _ => {
                let mut t = radar.clone();
                t.name = format!("radar {j}");
                t.centre = nalgebra::Point3::new(x, y, rng.random_range(5.0..9.0));
                t.radius = Normal::new(e, sigma).unwrap().into();
                scenario.threats.radars.push(t);
            }
        }
    }
    scenario
}

/// 32 feasible-initialiser decision vectors (seed 1).
pub fn positions(problem: &TrajectoryProblem) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    initial_population(problem, 32, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions
}

/// The scalar floor of one evaluation (issue 16): the same arithmetic as
/// `TrajectoryProblem::evaluate` on the paper scenario (N = 15, 5 inner threat points and 9
/// inner terrain checks per segment, cell lookup, the six E/sigma objectives and six aggregated
/// constraints) written as plain scalar Rust over flat arrays: no trait objects, no `Result`,
/// no scratch buffers, no sinks, no validation. Its results are checked against the library's
/// before the timing, so the floor cannot drift from the model it stands for.
pub struct ScalarFloor {
    start: [f64; 3],
    target: [f64; 3],
    heights: Vec<f64>,
    columns: usize,
    rows: usize,
    origin: [f64; 2],
    cell: [f64; 2],
    inverse_cell: [f64; 2],
    extent_max: [f64; 2],
    /// Cylinders: axis x, y and K / n.
    storms: Vec<[f64; 3]>,
    /// Cubes: centre and K / (2 n).
    clouds: Vec<[f64; 4]>,
    /// Radars: centre and K / n.
    radars: Vec<[f64; 4]>,
    point_weights: Vec<(f64, f64)>,
    terrain_parameters: Vec<f64>,
    floor: f64,
    limits: [f64; 7],
    fuel_means: [f64; 2],
    fuel_gram: [f64; 4],
    concealment_means: [f64; 2],
    concealment_gram: [f64; 4],
    mean_height: f64,
    threat_means: Vec<f64>,
    threat_gram: Vec<f64>,
}

impl ScalarFloor {
    pub fn new(problem: &TrajectoryProblem) -> Self {
        use skyfront_trajectory::Criterion as C;
        let scenario = problem.scenario();
        let grid = problem.terrain();
        let spec = grid.spec();
        let n = scenario.sampling.threat_points_per_segment as f64;
        let k = scenario.sampling.terrain_checks_per_segment;
        let uav = &scenario.uav;
        let two = |v: &[f64]| [v[0], v[1]];
        let four = |v: &[f64]| [v[0], v[1], v[2], v[3]];
        let fuel = problem.criterion_sum(C::Fuel);
        let concealment = problem.criterion_sum(C::Concealment);
        let threat = problem.criterion_sum(C::Threat);
        let parts = n + 1.0;
        Self {
            start: [scenario.start.x, scenario.start.y, scenario.start.z],
            target: [scenario.target.x, scenario.target.y, scenario.target.z],
            heights: grid.heights().to_vec(),
            columns: spec.columns,
            rows: spec.rows,
            origin: [spec.origin.x, spec.origin.y],
            cell: [spec.cell_size_x, spec.cell_size_y],
            inverse_cell: [1.0 / spec.cell_size_x, 1.0 / spec.cell_size_y],
            extent_max: [grid.max_corner().x, grid.max_corner().y],
            storms: scenario
                .threats
                .thunderstorms
                .iter()
                .map(|t| [t.centre.x, t.centre.y, t.k / n])
                .collect(),
            clouds: scenario
                .threats
                .clouds
                .iter()
                .map(|t| [t.centre.x, t.centre.y, t.centre.z, t.k / n / 2.0])
                .collect(),
            radars: scenario
                .threats
                .radars
                .iter()
                .map(|t| [t.centre.x, t.centre.y, t.centre.z, t.k / n])
                .collect(),
            point_weights: (1..=scenario.sampling.threat_points_per_segment)
                .map(|k| (k as f64 / parts, (parts - k as f64) / parts))
                .collect(),
            terrain_parameters: (1..k).map(|q| q as f64 / k as f64).collect(),
            floor: scenario.readings.distance_floor,
            limits: [
                uav.max_length,
                uav.min_segment_length,
                uav.max_turning_angle,
                uav.max_climb_angle.tan(),
                uav.min_altitude,
                0.5 * (uav.approach_angle[0] + uav.approach_angle[1]),
                0.5 * (uav.approach_angle[1] - uav.approach_angle[0]),
            ],
            fuel_means: two(fuel.means()),
            fuel_gram: four(fuel.gram()),
            concealment_means: two(concealment.means()),
            concealment_gram: four(concealment.gram()),
            mean_height: problem.mean_height(),
            threat_means: threat.means().to_vec(),
            threat_gram: threat.gram().to_vec(),
        }
    }

    #[inline]
    fn cell_index(v: f64, origin: f64, spacing: f64, inverse: f64, count: usize) -> usize {
        let last = count as i64 - 1;
        let guess = (((v - origin) * inverse) as i64).clamp(0, last) as usize;
        if guess > 0 && v < origin + guess as f64 * spacing {
            guess - 1
        } else if guess + 1 < count && v >= origin + (guess + 1) as f64 * spacing {
            guess + 1
        } else {
            guess
        }
    }

    #[inline]
    fn height(&self, x: f64, y: f64) -> f64 {
        let column = Self::cell_index(
            x,
            self.origin[0],
            self.cell[0],
            self.inverse_cell[0],
            self.columns,
        );
        let row = Self::cell_index(
            y,
            self.origin[1],
            self.cell[1],
            self.inverse_cell[1],
            self.rows,
        );
        self.heights[row * self.columns + column]
    }

    /// Objectives (E f1, sd f1, E f2, sd f2, E f3, sd f3) and the six aggregated constraints.
    pub fn evaluate(&self, x: &[f64], out: &mut [f64; 12]) {
        let mut path = [[0.0f64; 3]; 17];
        path[0] = self.start;
        path[16] = self.target;
        for (point, c) in path[1..16].iter_mut().zip(x.chunks_exact(3)) {
            *point = [c[0], c[1], c[2]];
        }
        let [
            max_length,
            min_segment,
            max_turn,
            tan_climb,
            min_altitude,
            centre,
            half,
        ] = self.limits;
        let mut sums = [0.0f64; 6];
        let mut largest = [f64::NEG_INFINITY; 6];
        let mut push = |f: usize, v: f64| {
            sums[f] += v.max(0.0);
            largest[f] = largest[f].max(v);
        };
        let mut coefficients = [0.0f64; 6];
        let (mut length, mut altitude) = (0.0, 0.0);
        let mut previous: Option<(f64, f64)> = None;
        let mut start_clearance = path[0][2] - self.height(path[0][0], path[0][1]);
        for i in 0..16 {
            let (a, b) = (path[i], path[i + 1]);
            let (dx, dy, dh) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            let horizontal_squared = dx * dx + dy * dy;
            let horizontal = horizontal_squared.sqrt();
            let segment = (horizontal_squared + dh * dh).sqrt();
            length += segment;
            altitude += 0.5 * (a[2] + b[2]);
            push(0, min_segment - segment);
            if let Some((px, py)) = previous {
                let cross = px * dy - py * dx;
                let dot = px * dx + py * dy;
                let angle = if cross == 0.0 && dot == 0.0 {
                    0.0
                } else {
                    cross.abs().atan2(dot)
                };
                push(1, angle - max_turn);
            }
            previous = Some((dx, dy));
            push(2, dh.abs() - tan_climb * horizontal);
            let inside = b[0] >= self.origin[0]
                && b[0] <= self.extent_max[0]
                && b[1] >= self.origin[1]
                && b[1] <= self.extent_max[1];
            debug_assert!(inside);
            let end_clearance = b[2] - self.height(b[0], b[1]);
            let mut lowest = start_clearance.min(end_clearance);
            for &t in &self.terrain_parameters {
                let p = [a[0] + dx * t, a[1] + dy * t, a[2] + dh * t];
                lowest = lowest.min(p[2] - self.height(p[0], p[1]));
            }
            start_clearance = end_clearance;
            push(3, min_altitude - lowest);
            let floor_squared = self.floor * self.floor;
            for &(wa, wb) in &self.point_weights {
                let p = [
                    wa * a[0] + wb * b[0],
                    wa * a[1] + wb * b[1],
                    wa * a[2] + wb * b[2],
                ];
                for (j, s) in self.storms.iter().enumerate() {
                    let (ex, ey) = (p[0] - s[0], p[1] - s[1]);
                    coefficients[j] += s[2] / (ex * ex + ey * ey).sqrt().max(self.floor);
                }
                for (j, c) in self.clouds.iter().enumerate() {
                    let d = (p[0] - c[0])
                        .abs()
                        .max((p[1] - c[1]).abs())
                        .max((p[2] - c[2]).abs());
                    coefficients[2 + j] += c[3] / d.max(self.floor);
                }
                for (j, r) in self.radars.iter().enumerate() {
                    let (ex, ey, ez) = (p[0] - r[0], p[1] - r[1], p[2] - r[2]);
                    let d2 = (ex * ex + ey * ey + ez * ez).max(floor_squared);
                    coefficients[4 + j] += r[3] / (d2 * d2);
                }
            }
        }
        push(4, length - max_length);
        let (a, b) = (path[15], path[16]);
        let phi = (b[1] - a[1]).atan2(b[0] - a[0]);
        let mut offset = (phi - centre) % core::f64::consts::TAU;
        if offset > core::f64::consts::PI {
            offset -= core::f64::consts::TAU;
        } else if offset < -core::f64::consts::PI {
            offset += core::f64::consts::TAU;
        }
        push(5, offset.abs() - half);
        let pair = |means: &[f64; 2], gram: &[f64; 4], c: [f64; 2]| {
            let e = c[0] * means[0] + c[1] * means[1];
            let v =
                c[0] * (c[0] * gram[0] + c[1] * gram[2]) + c[1] * (c[0] * gram[1] + c[1] * gram[3]);
            (e, v.max(0.0).sqrt())
        };
        let (e1, s1) = pair(&self.fuel_means, &self.fuel_gram, [length, 1.0]);
        let (e2, s2) = pair(
            &self.concealment_means,
            &self.concealment_gram,
            [altitude, self.mean_height],
        );
        let e3: f64 = coefficients
            .iter()
            .zip(&self.threat_means)
            .map(|(a, m)| a * m)
            .sum();
        let mut g_a = [0.0f64; 6];
        for (row, &a) in self.threat_gram.chunks_exact(6).zip(&coefficients) {
            for (acc, &g) in g_a.iter_mut().zip(row) {
                *acc += a * g;
            }
        }
        let v3: f64 = g_a.iter().zip(&coefficients).map(|(s, a)| s * a).sum();
        *out = [
            e1,
            s1,
            e2,
            s2,
            e3,
            v3.max(0.0).sqrt(),
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        let order = [0, 1, 2, 3, 4, 5];
        for (slot, f) in out[6..].iter_mut().zip(order) {
            *slot = if sums[f] > 0.0 { sums[f] } else { largest[f] };
        }
    }
}

/// The no-fly zone layouts of the airspace benches (issue 23).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneLayout {
    /// The first bench's layout (kept for comparison with its figures): `count` zones of
    /// radius 0.4 km, half regular octagons and half circles, uniform over the space outside
    /// 3 km of the start and the target, from the ground up, unlimited.
    Octagons,
    /// Sizes of real airspace: of `count` zones, 0.5 % aerodrome zones (32-gons of radius
    /// 3 to 5 km), 29.5 % irregular polygons (8 to 24 vertices, mean radius log-uniform in
    /// 0.5 to 2 km: reserves, industrial sites, towns) and 70 % circles (radius log-uniform in
    /// 0.1 to 0.5 km: hospitals, prisons, plants, events), uniform over the space outside
    /// 5 km of the start and the target (the aerodromes' discs within the space), from the
    /// ground up, unlimited. About 17 % of the ground is covered.
    Real,
}

/// The paper scenario (N = 15) with `count` no-fly zones in `layout` (seeded).
pub fn zoned(count: usize, layout: ZoneLayout) -> TrajectoryProblem {
    use rand::Rng;
    use skyfront_trajectory::airspace::{CircleSpec, ZoneSpec};
    let mut scenario = Scenario::paper();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let polygon = |x: f64, y: f64, radii: &[f64]| {
        let n = radii.len();
        let mut ring: Vec<[f64; 2]> = radii
            .iter()
            .enumerate()
            .map(|(v, r)| {
                let angle = std::f64::consts::TAU * v as f64 / n as f64;
                [x + r * angle.cos(), y + r * angle.sin()]
            })
            .collect();
        ring.push(ring[0]);
        ring
    };
    while scenario.airspace.zones.len() < count {
        let k = scenario.airspace.zones.len();
        let mut zone = ZoneSpec {
            name: format!("zone {k}"),
            ..ZoneSpec::default()
        };
        match layout {
            ZoneLayout::Octagons => {
                let (x, y): (f64, f64) = (rng.random_range(3.0..97.0), rng.random_range(3.0..97.0));
                let near = |px: f64, py: f64| (x - px).hypot(y - py) < 3.0;
                if near(0.0, 0.0) || near(100.0, 100.0) {
                    continue;
                }
                if k.is_multiple_of(2) {
                    zone.polygon = Some(polygon(x, y, &[0.4; 8]));
                } else {
                    zone.circle = Some(CircleSpec {
                        centre: [x, y],
                        radius: 0.4,
                    });
                }
            }
            ZoneLayout::Real => {
                let class: f64 = rng.random_range(0.0..1.0);
                let log_uniform = |rng: &mut Xoshiro256PlusPlus, low: f64, high: f64| {
                    (rng.random_range(low.ln()..high.ln())).exp()
                };
                let reach = if class < 0.005 { 5.0 } else { 0.0 };
                let (x, y): (f64, f64) = (
                    rng.random_range(reach..100.0 - reach),
                    rng.random_range(reach..100.0 - reach),
                );
                let near = |px: f64, py: f64| (x - px).hypot(y - py) < 5.0 + reach;
                if near(0.0, 0.0) || near(100.0, 100.0) {
                    continue;
                }
                if class < 0.005 {
                    let r = rng.random_range(3.0..5.0);
                    zone.polygon = Some(polygon(x, y, &[r; 32]));
                } else if class < 0.3 {
                    let mean = log_uniform(&mut rng, 0.5, 2.0);
                    let vertices = rng.random_range(8..=24);
                    let radii: Vec<f64> = (0..vertices)
                        .map(|_| mean * rng.random_range(0.6..1.4))
                        .collect();
                    zone.polygon = Some(polygon(x, y, &radii));
                } else {
                    zone.circle = Some(CircleSpec {
                        centre: [x, y],
                        radius: log_uniform(&mut rng, 0.1, 0.5),
                    });
                }
            }
        }
        scenario.airspace.zones.push(zone);
    }
    TrajectoryProblem::new(scenario).unwrap()
}

/// 32 paths of a plan under way on `problem`: the first 32 particles of BB-CMOPSO's swarm
/// (100 particles, reserve sets of 100, serial) after 30 generations from the feasible
/// initialiser's population (seed 1). On a scenario with zones most of them go around the
/// zones (the optimiser's own population, not chosen by the bench).
pub fn planned_positions(problem: &TrajectoryProblem) -> Vec<Vec<f64>> {
    use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
    use skyfront_moo::{EvaluationMode, Termination, run};
    let params = BbCmopsoParams {
        swarm_size: 100,
        feasible_capacity: 100,
        infeasible_capacity: 100,
        evaluation: EvaluationMode::Serial,
        ..BbCmopsoParams::default()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let initial = initial_population(problem, 100, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions;
    let mut optimizer = BbCmopso::new(params).unwrap();
    optimizer.initial_positions = initial;
    let result = run(
        &mut optimizer,
        problem,
        &mut rng,
        &Termination::Generations(30),
    )
    .unwrap();
    (0..32)
        .map(|i| result.population.variables(i).to_vec())
        .collect()
}
