//! The six constraint families of Section 3.2.2, and the optional chance constraints on the
//! threats, as `g <= 0` values with graded violations.
//!
//! Every constraint of the paper is written as a value `g` that is `<= 0` when the constraint
//! holds; its violation is `max(0, g)`, in the constraint's own unit (km or radians):
//!
//! | family | per | `g` | unit |
//! |---|---|---|---|
//! | [`ConstraintFamily::MaxLength`] | trajectory | `sum_i L_i - L_max` | km |
//! | [`ConstraintFamily::MinSegmentLength`] | segment `i = 1..N+1` | `L_min - L_i` | km |
//! | [`ConstraintFamily::MaxTurningAngle`] | node `i = 1..N` | `angle(a_i, a_{i+1}) - alpha_max` | rad |
//! | [`ConstraintFamily::MaxClimbAngle`] | segment | `|h_i - h_{i-1}| - tan(theta_max) |a_i|` | km |
//! | [`ConstraintFamily::MinAltitude`] | segment | `max_q (terrain(P_q) + h_min - h(P_q))` | km |
//! | [`ConstraintFamily::ApproachAngle`] | last segment | angular distance outside `[phi_min, phi_max]` | rad |
//! | [`ConstraintFamily::ThreatChance`] (optional) | threat `j` and segment | `b_j(Phi_j^-1(beta_j)) - d_min` | km |
//! | [`ConstraintFamily::NoFly`] (with zones) | zone and segment | the segment's length inside the zone | km |
//!
//! The turning angle is `atan2(|a_i x a_{i+1}|, a_i . a_{i+1})`, in `[0, pi]`; a segment whose
//! horizontal projection has zero length counts as no turn (the notes' reading). The altitude
//! check samples each segment at `k` equal parts, end points included (`k + 1` points per
//! segment, `k (N + 1) + 1` distinct points in all), and reports the worst point of each
//! segment. The approach angle `phi = atan2(y_{N+1} - y_N, x_{N+1} - x_N)` is compared with the
//! window on the circle: `g = |wrap(phi - c)| - w` with `c` the centre and `w` the half-width of
//! the window, which is `<= 0` exactly when `phi` is inside `[phi_min, phi_max]` (the paper's
//! constraint) and otherwise the angle to the nearest edge of the window.
//!
//! The chance constraints (beyond the paper, off by default) ask that the trajectory stays
//! outside threat `j` with belief degree at least `beta_j`: `M{xi_j <= boundary} >= beta_j`,
//! i.e. `d_min >= b_j(Phi_j^-1(beta_j))` with `d_min` the threat's own distance measure
//! minimised over the segment's sample points (its two ends and its inner equipartition
//! points) and `b_j` the boundary distance of a threat of that size (the radius itself for
//! cylinders and radars, half the side for cubes). Their entries name the threat
//! ([`ConstraintEntry::threat`]).
//!
//! The no-fly values (beyond the paper, with `[airspace]` zones) are the exact length of each
//! segment inside each zone's prism (skyfront-geometry's `Zone::length_inside`): `0` when the
//! segment is clear, so the family holds exactly when no segment enters any zone. Only the
//! zones whose ground box meets the segment's are evaluated and reported (the others are
//! clear); their entries name the zone ([`ConstraintEntry::zone`], its index in
//! `TrajectoryProblem::zone_names`).
//!
//! For the optimiser the values are aggregated into one value per family (six values, seven
//! with the chance constraints or with zones, eight with both; the chance constraints come
//! before the no-fly family), so
//! that the 161 altitude checks of the paper's scenario do not swamp the average violation of
//! Section 5.1.1: when some constraint of the family is violated the aggregate is the sum of
//! the family's violations (> 0); otherwise it is the largest `g` of the family (<= 0, the
//! tightest margin). The aggregate is continuous, zero on the boundary, and positive exactly
//! when the family is violated. The full list of values is the [`ConstraintReport`].

use serde::Serialize;

/// One of the six constraint families of Section 3.2.2 of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintFamily {
    /// (1) Maximum flight distance: `sum_i L_i <= L_max`.
    MaxLength,
    /// (3) Minimum trajectory segment: `L_i >= L_min` for every segment.
    MinSegmentLength,
    /// (2) Maximum turning angle between consecutive horizontal projections.
    MaxTurningAngle,
    /// (4) Maximum climb/dive angle: `|h_i - h_{i-1}| <= tan(theta_max) |a_i|`.
    MaxClimbAngle,
    /// (5) Minimum flight altitude above the terrain at `k` equal parts of every segment.
    MinAltitude,
    /// (6) Approach angle of the target within `[phi_min, phi_max]`.
    ApproachAngle,
    /// Beyond the paper, optional: the chance constraints on the threats (see the module
    /// docs), one value per threat with a belief degree and per segment.
    ThreatChance,
    /// Beyond the paper, with `[airspace]` zones: the length of each segment inside each
    /// no-fly zone (see the module docs).
    NoFly,
}

impl ConstraintFamily {
    /// Every family in the order of the problem's constraint buffer: the six of the paper,
    /// then the chance constraints when they are on, then the no-fly family when the scenario
    /// has zones.
    pub const ALL: [ConstraintFamily; 8] = [
        ConstraintFamily::MaxLength,
        ConstraintFamily::MinSegmentLength,
        ConstraintFamily::MaxTurningAngle,
        ConstraintFamily::MaxClimbAngle,
        ConstraintFamily::MinAltitude,
        ConstraintFamily::ApproachAngle,
        ConstraintFamily::ThreatChance,
        ConstraintFamily::NoFly,
    ];

    /// The six families of Section 3.2.2 of the paper.
    pub const PAPER: [ConstraintFamily; 6] = [
        ConstraintFamily::MaxLength,
        ConstraintFamily::MinSegmentLength,
        ConstraintFamily::MaxTurningAngle,
        ConstraintFamily::MaxClimbAngle,
        ConstraintFamily::MinAltitude,
        ConstraintFamily::ApproachAngle,
    ];

    /// The family's name, as in reports (`max_length`, `min_segment_length`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ConstraintFamily::MaxLength => "max_length",
            ConstraintFamily::MinSegmentLength => "min_segment_length",
            ConstraintFamily::MaxTurningAngle => "max_turning_angle",
            ConstraintFamily::MaxClimbAngle => "max_climb_angle",
            ConstraintFamily::MinAltitude => "min_altitude",
            ConstraintFamily::ApproachAngle => "approach_angle",
            ConstraintFamily::ThreatChance => "threat_chance",
            ConstraintFamily::NoFly => "no_fly",
        }
    }

    /// Position of the family in [`ConstraintFamily::ALL`] (in the problem's buffer the
    /// no-fly family follows the paper's six directly when the chance constraints are off).
    pub fn index(self) -> usize {
        match self {
            ConstraintFamily::MaxLength => 0,
            ConstraintFamily::MinSegmentLength => 1,
            ConstraintFamily::MaxTurningAngle => 2,
            ConstraintFamily::MaxClimbAngle => 3,
            ConstraintFamily::MinAltitude => 4,
            ConstraintFamily::ApproachAngle => 5,
            ConstraintFamily::ThreatChance => 6,
            ConstraintFamily::NoFly => 7,
        }
    }
}

/// One constraint value of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConstraintEntry {
    /// The family.
    #[serde(rename = "name")]
    pub family: ConstraintFamily,
    /// The segment (1-based, segment `i` joins `P_{i-1}` and `P_i`) the value belongs to; for
    /// the turning angle, the segment before the turn (node `i` between segments `i` and
    /// `i + 1`); for the total length, 0 (the whole trajectory).
    pub segment: usize,
    /// For [`ConstraintFamily::ThreatChance`], the threat: its index in the order
    /// thunderstorms, clouds, radars (the order of `Evaluation::threat_coefficients`); absent
    /// (not serialised) for the other families.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threat: Option<usize>,
    /// For [`ConstraintFamily::NoFly`], the zone: its index in
    /// `TrajectoryProblem::zone_names`; absent (not serialised) for the other families.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone: Option<usize>,
    /// The value `g` (`<= 0` when satisfied), in km or radians.
    pub value: f64,
    /// The violation `max(0, g)`.
    pub violation: f64,
}

/// Every constraint value of a trajectory, in family order then segment order.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[serde(transparent)]
pub struct ConstraintReport {
    /// The entries.
    pub entries: Vec<ConstraintEntry>,
}

impl ConstraintReport {
    /// Whether every constraint holds.
    pub fn is_feasible(&self) -> bool {
        self.entries.iter().all(|e| e.violation == 0.0)
    }

    /// The violated entries.
    pub fn violated(&self) -> impl Iterator<Item = &ConstraintEntry> {
        self.entries.iter().filter(|e| e.violation > 0.0)
    }

    /// The aggregated values, as the problem gives them to an optimiser: the paper's six,
    /// then the chance constraints' when the report holds chance-constraint entries, then the
    /// no-fly family's when it holds no-fly entries. (A problem with zones gives the no-fly
    /// value even when no segment came near a zone: [`ConstraintReport::aggregated_for`].)
    pub fn aggregated(&self) -> Vec<f64> {
        let has = |family| self.entries.iter().any(|e| e.family == family);
        self.aggregated_for(
            has(ConstraintFamily::ThreatChance),
            has(ConstraintFamily::NoFly),
        )
    }

    /// The aggregated values with the chance and no-fly families present or not.
    pub fn aggregated_for(&self, chance: bool, no_fly: bool) -> Vec<f64> {
        let mut aggregate = FamilyAggregate::default();
        for entry in &self.entries {
            aggregate.push(entry.family, entry.segment, entry.value);
        }
        let mut values = vec![0.0; FamilyAggregate::count(chance, no_fly)];
        aggregate.write(chance, no_fly, &mut values);
        values
    }
}

/// Where the evaluation puts constraint values: an aggregate for optimisers, a full report
/// for users. Generic so that the optimiser's path compiles to plain arithmetic.
pub(crate) trait ConstraintSink {
    /// Whether the sink keeps every value. When not ([`FamilyAggregate`]), only the values
    /// that change its result need be pushed: the violated ones and a family's largest.
    const KEEPS_EVERY_VALUE: bool = true;

    /// Records value `g` of `family` at `segment`.
    fn push(&mut self, family: ConstraintFamily, segment: usize, value: f64);

    /// Records value `g` of a chance constraint on `threat` at `segment`.
    #[inline(always)]
    fn push_threat(&mut self, segment: usize, threat: usize, value: f64) {
        let _ = threat;
        self.push(ConstraintFamily::ThreatChance, segment, value);
    }

    /// Records the length `value` of `segment` inside no-fly `zone`.
    #[inline(always)]
    fn push_zone(&mut self, segment: usize, zone: usize, value: f64) {
        let _ = zone;
        self.push(ConstraintFamily::NoFly, segment, value);
    }
}

/// The per-family aggregate described in the module docs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FamilyAggregate {
    violation_sum: [f64; 8],
    largest: [f64; 8],
}

impl Default for FamilyAggregate {
    fn default() -> Self {
        Self {
            violation_sum: [0.0; 8],
            largest: [f64::NEG_INFINITY; 8],
        }
    }
}

impl FamilyAggregate {
    /// The number of values of a problem's buffer: six, one more with the chance constraints
    /// on, one more with zones.
    pub(crate) fn count(chance: bool, no_fly: bool) -> usize {
        ConstraintFamily::PAPER.len() + usize::from(chance) + usize::from(no_fly)
    }

    /// The buffer of a problem ([`FamilyAggregate::count`] values): the paper's six, the
    /// chance constraints' when on, the no-fly family's when on.
    #[inline]
    pub(crate) fn write(&self, chance: bool, no_fly: bool, out: &mut [f64]) {
        let values = self.values();
        let paper = ConstraintFamily::PAPER.len();
        out[..paper].copy_from_slice(&values[..paper]);
        let mut next = paper;
        if chance {
            out[next] = values[ConstraintFamily::ThreatChance.index()];
            next += 1;
        }
        if no_fly {
            out[next] = values[ConstraintFamily::NoFly.index()];
        }
    }

    /// The eight aggregated values: the sum of violations when positive, otherwise the
    /// largest value (a family without entries, possible for the turning angle with no
    /// intermediate node, for the chance constraints when they are off and for the no-fly
    /// family without zones or far from them, gives 0).
    pub(crate) fn values(&self) -> [f64; 8] {
        std::array::from_fn(|f| {
            if self.violation_sum[f] > 0.0 {
                self.violation_sum[f]
            } else if self.largest[f] == f64::NEG_INFINITY {
                0.0
            } else {
                self.largest[f]
            }
        })
    }
}

impl ConstraintSink for FamilyAggregate {
    /// A value `g <= 0` below the family's largest changes neither the sum of violations
    /// (it adds `+0`) nor the largest value.
    const KEEPS_EVERY_VALUE: bool = false;

    #[inline(always)]
    fn push(&mut self, family: ConstraintFamily, _segment: usize, value: f64) {
        let f = family.index();
        self.violation_sum[f] += value.max(0.0);
        self.largest[f] = self.largest[f].max(value);
    }
}

impl ConstraintSink for ConstraintReport {
    fn push(&mut self, family: ConstraintFamily, segment: usize, value: f64) {
        self.entries.push(ConstraintEntry {
            family,
            segment,
            threat: None,
            zone: None,
            value,
            violation: value.max(0.0),
        });
    }

    fn push_threat(&mut self, segment: usize, threat: usize, value: f64) {
        self.entries.push(ConstraintEntry {
            family: ConstraintFamily::ThreatChance,
            segment,
            threat: Some(threat),
            zone: None,
            value,
            violation: value.max(0.0),
        });
    }

    fn push_zone(&mut self, segment: usize, zone: usize, value: f64) {
        self.entries.push(ConstraintEntry {
            family: ConstraintFamily::NoFly,
            segment,
            threat: None,
            zone: Some(zone),
            value,
            violation: value.max(0.0),
        });
    }
}

/// The approach-angle value `|wrap(phi - c)| - w` for a window `[phi_min, phi_max]` with
/// centre `c` and half-width `w`: `<= 0` inside the window, otherwise the angle to the nearest
/// edge (see the module docs).
#[inline]
pub(crate) fn approach_angle_value(phi: f64, centre: f64, half_width: f64) -> f64 {
    let mut offset = (phi - centre) % std::f64::consts::TAU;
    if offset > std::f64::consts::PI {
        offset -= std::f64::consts::TAU;
    } else if offset < -std::f64::consts::PI {
        offset += std::f64::consts::TAU;
    }
    offset.abs() - half_width
}

/// The turning angle in `[0, pi]` between two horizontal vectors; 0 when either has zero
/// length (no turn).
#[inline]
pub(crate) fn turning_angle(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let cross = ax * by - ay * bx;
    let dot = ax * bx + ay * by;
    if cross == 0.0 && dot == 0.0 {
        0.0
    } else {
        cross.abs().atan2(dot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_4, FRAC_PI_6, PI};

    #[test]
    fn turning_angle_of_known_vectors() {
        assert_eq!(turning_angle(1.0, 0.0, 1.0, 0.0), 0.0);
        assert!((turning_angle(1.0, 0.0, 0.0, 2.0) - FRAC_PI_2).abs() < 1e-15);
        assert!((turning_angle(1.0, 0.0, -1.0, 1e-300) - PI).abs() < 1e-15);
        assert!((turning_angle(1.0, 1.0, 0.0, -1.0) - 3.0 * FRAC_PI_4).abs() < 1e-15);
        // A zero-length projection is no turn.
        assert_eq!(turning_angle(0.0, 0.0, 1.0, 0.0), 0.0);
    }

    #[test]
    fn approach_angle_inside_and_outside_the_window() {
        let (centre, half) = ((FRAC_PI_6 + FRAC_PI_2) / 2.0, (FRAC_PI_2 - FRAC_PI_6) / 2.0);
        // 45 degrees: inside, margin to the nearest edge is 15 degrees.
        assert!((approach_angle_value(FRAC_PI_4, centre, half) + PI / 12.0).abs() < 1e-15);
        // 0: 30 degrees below the window.
        assert!((approach_angle_value(0.0, centre, half) - FRAC_PI_6).abs() < 1e-15);
        // 180 degrees: 90 degrees above phi_max.
        assert!((approach_angle_value(PI, centre, half) - FRAC_PI_2).abs() < 1e-15);
        // -150 degrees: the nearest edge is phi_max = 90 degrees, 120 degrees away through 180.
        assert!(
            (approach_angle_value(-5.0 * FRAC_PI_6, centre, half) - 2.0 * FRAC_PI_3).abs() < 1e-14
        );
        // On the edges: zero.
        assert!(approach_angle_value(FRAC_PI_6, centre, half).abs() < 1e-15);
        assert!(approach_angle_value(FRAC_PI_2, centre, half).abs() < 1e-15);
    }

    #[test]
    fn aggregate_sums_violations_or_keeps_the_tightest_margin() {
        let mut report = ConstraintReport::default();
        report.push(ConstraintFamily::MinAltitude, 1, -0.3);
        report.push(ConstraintFamily::MinAltitude, 2, 0.2);
        report.push(ConstraintFamily::MinAltitude, 3, 0.5);
        report.push(ConstraintFamily::MaxLength, 0, -4.0);
        report.push(ConstraintFamily::MinSegmentLength, 1, -1.0);
        report.push(ConstraintFamily::MinSegmentLength, 2, -0.25);
        let aggregated = report.aggregated();
        assert!((aggregated[ConstraintFamily::MinAltitude.index()] - 0.7).abs() < 1e-15);
        assert_eq!(aggregated[ConstraintFamily::MaxLength.index()], -4.0);
        assert_eq!(
            aggregated[ConstraintFamily::MinSegmentLength.index()],
            -0.25
        );
        assert_eq!(aggregated[ConstraintFamily::ApproachAngle.index()], 0.0);
        assert!(!report.is_feasible());
        assert_eq!(report.violated().count(), 2);
    }

    #[test]
    fn family_indices_follow_all() {
        for (i, family) in ConstraintFamily::ALL.iter().enumerate() {
            assert_eq!(family.index(), i);
        }
    }
}
