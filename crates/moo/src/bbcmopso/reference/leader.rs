//! The global leader of a particle (Section 5.1.4, Remark 2, Definition 16), as the paper
//! states it: the reserve set it comes from, then the member of that set of smallest angle to
//! the particle in objective space, found by a scan of the set in index order.

use rand::Rng;

/// The reserve set a global leader comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeaderSource {
    /// The feasible reserve set.
    Feasible,
    /// The infeasible reserve set.
    Infeasible,
    /// Both sets are empty (cannot happen once a swarm has been evaluated, since every particle
    /// is either feasible or infeasible and an empty feasible set lets every infeasible
    /// candidate in); the optimiser then uses the personal best as the leader.
    None,
}

/// `p_sl = p_sl1 - p_sl2 t / T_max` of Section 5.1.4, with `t / T_max` capped at 1 (so the
/// probability stays at `p_sl1 - p_sl2` beyond the horizon).
pub fn infeasible_leader_probability(start: f64, decrease: f64, t: usize, t_max: usize) -> f64 {
    let progress = if t_max == 0 {
        1.0
    } else {
        (t as f64 / t_max as f64).min(1.0)
    };
    start - decrease * progress
}

/// Chooses the reserve set of one particle's global leader: the infeasible set with
/// probability `probability` ([`infeasible_leader_probability`]), the feasible set otherwise;
/// when one set is empty, the other (Remark 2). One uniform number is drawn in every case, so
/// the random stream does not depend on which sets are empty.
pub fn choose_leader_source<R: Rng + ?Sized>(
    probability: f64,
    feasible_len: usize,
    infeasible_len: usize,
    rng: &mut R,
) -> LeaderSource {
    let draw: f64 = rng.random();
    match (feasible_len > 0, infeasible_len > 0) {
        (true, true) => {
            if draw < probability {
                LeaderSource::Infeasible
            } else {
                LeaderSource::Feasible
            }
        }
        (true, false) => LeaderSource::Feasible,
        (false, true) => LeaderSource::Infeasible,
        (false, false) => LeaderSource::None,
    }
}

/// The angle of Definition 16 between two objective vectors,
/// `acos(a . b / (|a| |b|))`, in `[0, pi]`.
///
/// The cosine is clamped to `[-1, 1]` (rounding can push it just outside). A zero vector has no
/// direction: its angle to any vector, itself included, is taken as `pi / 2` (orthogonal), so a
/// member at the origin is never preferred for its direction, and a particle at the origin sees
/// every member at the same angle (the tie is then broken at random by
/// [`closest_by_angle`]).
pub fn objective_angle(a: &[f64], b: &[f64]) -> f64 {
    let (mut dot, mut norm_a, mut norm_b) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        dot += x * y;
        norm_a += x * x;
        norm_b += y * y;
    }
    if norm_a == 0.0 || norm_b == 0.0 {
        return std::f64::consts::FRAC_PI_2;
    }
    (dot / (norm_a.sqrt() * norm_b.sqrt()))
        .clamp(-1.0, 1.0)
        .acos()
}

/// A frame for the angles of Definition 16: objective vectors are mapped to
/// `(f - offset) / scale` per objective before the angle is taken. The identity frame is the
/// paper's (raw vectors).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleFrame {
    offset: Vec<f64>,
    inverse_scale: Vec<f64>,
}

impl AngleFrame {
    /// The identity frame (raw objective vectors) for `num_objectives` objectives.
    pub fn identity(num_objectives: usize) -> Self {
        Self {
            offset: vec![0.0; num_objectives],
            inverse_scale: vec![1.0; num_objectives],
        }
    }

    /// The frame that maps the ideal point of `points` (flat, `num_objectives` per point) to
    /// the origin and divides each objective by its range over `points`; an objective with a
    /// zero range is only translated. With no points it is the identity.
    pub fn normalising(points: &[f64], num_objectives: usize) -> Self {
        let mut frame = Self::identity(num_objectives);
        if points.is_empty() || num_objectives == 0 {
            return frame;
        }
        let mut low = vec![f64::INFINITY; num_objectives];
        let mut high = vec![f64::NEG_INFINITY; num_objectives];
        for point in points.chunks_exact(num_objectives) {
            for (k, &v) in point.iter().enumerate() {
                low[k] = low[k].min(v);
                high[k] = high[k].max(v);
            }
        }
        for k in 0..num_objectives {
            frame.offset[k] = low[k];
            let range = high[k] - low[k];
            frame.inverse_scale[k] = if range > 0.0 { 1.0 / range } else { 1.0 };
        }
        frame
    }

    /// Whether the frame maps every vector to itself (`(v - 0) * 1 = v` for every `v`).
    pub fn is_identity(&self) -> bool {
        self.offset.iter().all(|&o| o == 0.0) && self.inverse_scale.iter().all(|&s| s == 1.0)
    }

    /// Writes the mapped vector of `objectives` into `out`.
    pub fn map_into(&self, objectives: &[f64], out: &mut [f64]) {
        for (k, (o, &v)) in out.iter_mut().zip(objectives).enumerate() {
            *o = (v - self.offset[k]) * self.inverse_scale[k];
        }
    }
}

/// `1 / |v|`, or 0 for a zero vector (so that its cosine to everything is 0, the angle
/// `pi / 2` of [`objective_angle`]).
#[inline]
pub fn inverse_norm(v: &[f64]) -> f64 {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 { 1.0 / norm } else { 0.0 }
}

/// The cosine of the angle of Definition 16 between `a` and `b`, as the leader choice computes
/// it: `(a . b) |a|^-1 |b|^-1` (the dot product summed in objective order, then multiplied by
/// the two inverse lengths in that order), clamped to `[-1, 1]`; 0 when either is a zero vector.
pub fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    (dot * inverse_norm(a) * inverse_norm(b)).clamp(-1.0, 1.0)
}

/// Definition 16: the index of the member of `members` (flat, `num_objectives` values each, in
/// the frame of `particle`) whose angle to `particle` is the smallest; `None` for no members.
///
/// `acos` is decreasing, so the smallest angle is the largest [`cosine`], and that is what is
/// compared (no `acos`, whose rounding could make distinct cosines tie). The members are scanned
/// in index order keeping the running best; a member whose cosine equals the running best is a
/// tie, and ties are broken uniformly at random by reservoir sampling: the `k`-th member tied
/// with the running best replaces it when `random_range(0..k) == 0`. Draws happen only on ties
/// (our choice: the paper does not say how ties are broken).
pub fn closest_by_angle<R: Rng + ?Sized>(
    particle: &[f64],
    members: &[f64],
    num_objectives: usize,
    rng: &mut R,
) -> Option<usize> {
    if num_objectives == 0 {
        return None;
    }
    let mut best: Option<usize> = None;
    let mut best_cosine = f64::NEG_INFINITY;
    let mut ties = 0u32;
    for (j, member) in members.chunks_exact(num_objectives).enumerate() {
        let c = cosine(particle, member);
        if c > best_cosine {
            best_cosine = c;
            best = Some(j);
            ties = 1;
        } else if c == best_cosine {
            ties += 1;
            if rng.random_range(0..ties) == 0 {
                best = Some(j);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn rng() -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(7)
    }

    fn select_leader_by_angle<R: Rng + ?Sized>(
        particle: &[f64],
        members: &[f64],
        m: usize,
        rng: &mut R,
    ) -> Option<usize> {
        closest_by_angle(particle, members, m, rng)
    }

    #[test]
    fn leader_probability_falls_linearly() {
        assert_eq!(infeasible_leader_probability(0.7, 0.6, 0, 100), 0.7);
        assert!((infeasible_leader_probability(0.7, 0.6, 50, 100) - 0.4).abs() < 1e-15);
        assert!((infeasible_leader_probability(0.7, 0.6, 100, 100) - 0.1).abs() < 1e-15);
        // Beyond the horizon it stays at the final value.
        assert!((infeasible_leader_probability(0.7, 0.6, 500, 100) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn empty_sets_follow_remark_2() {
        let mut r = rng();
        for _ in 0..50 {
            assert_eq!(
                choose_leader_source(1.0, 3, 0, &mut r),
                LeaderSource::Feasible
            );
            assert_eq!(
                choose_leader_source(0.0, 0, 3, &mut r),
                LeaderSource::Infeasible
            );
            assert_eq!(choose_leader_source(0.5, 0, 0, &mut r), LeaderSource::None);
        }
    }

    #[test]
    fn leader_source_frequency_matches_probability() {
        let mut r = rng();
        let n = 20_000;
        let infeasible = (0..n)
            .filter(|_| choose_leader_source(0.3, 5, 5, &mut r) == LeaderSource::Infeasible)
            .count();
        // Binomial(20000, 0.3): sd = 64.8; 5 sd.
        assert!((infeasible as i64 - 6_000).abs() < 324, "{infeasible}");
    }

    #[test]
    fn angle_values() {
        assert!((objective_angle(&[1.0, 0.0], &[1.0, 1.0]) - FRAC_PI_4).abs() < 1e-15);
        assert!((objective_angle(&[1.0, 0.0], &[0.0, 3.0]) - FRAC_PI_2).abs() < 1e-15);
        assert!((objective_angle(&[1.0, 0.0], &[-2.0, 0.0]) - PI).abs() < 1e-15);
        // Parallel vectors whose cosine rounds above 1 still give a finite 0.
        let a = [0.1, 0.7, 0.3];
        let b = [0.3, 2.1, 0.9];
        let angle = objective_angle(&a, &b);
        assert!(angle.is_finite() && angle < 1e-7);
        assert_eq!(objective_angle(&[0.0, 0.0], &[1.0, 2.0]), FRAC_PI_2);
        assert_eq!(objective_angle(&[0.0, 0.0], &[0.0, 0.0]), FRAC_PI_2);
    }

    #[test]
    fn leader_is_the_member_of_smallest_angle() {
        let mut r = rng();
        // Members at 0, 30 and 80 degrees; particle at 40 degrees: the 30-degree member.
        let deg = |d: f64| [d.to_radians().cos(), d.to_radians().sin()];
        let members: Vec<f64> = [0.0, 30.0, 80.0].iter().flat_map(|&d| deg(d)).collect();
        let particle = deg(40.0).map(|v| 5.0 * v); // the length does not matter
        assert_eq!(
            select_leader_by_angle(&particle, &members, 2, &mut r),
            Some(1)
        );
        assert_eq!(select_leader_by_angle(&particle, &[], 2, &mut r), None);
    }

    #[test]
    fn ties_are_broken_uniformly() {
        let mut r = rng();
        // (1, 1) and (1, -1) are both at exactly 45 degrees to (2, 0); (0, 1) at 90.
        let members = [1.0, 1.0, 0.0, 1.0, 1.0, -1.0];
        let mut counts = [0usize; 3];
        for _ in 0..20_000 {
            let j = select_leader_by_angle(&[2.0, 0.0], &members, 2, &mut r).unwrap();
            counts[j] += 1;
        }
        assert_eq!(counts[1], 0);
        for c in [counts[0], counts[2]] {
            // Binomial(20000, 1/2): sd = 70.7; 5 sd.
            assert!((c as i64 - 10_000).abs() < 354, "{counts:?}");
        }
    }

    /// The identity frame maps every value to itself bit for bit (what lets `prepare` copy
    /// the vectors instead of mapping them), signed zeros, infinities and subnormals included.
    #[test]
    fn identity_frame_maps_values_to_their_own_bits() {
        let values = [
            0.0,
            -0.0,
            1.5,
            -7.25e300,
            f64::MIN_POSITIVE / 8.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
        ];
        let frame = AngleFrame::identity(values.len());
        assert!(frame.is_identity());
        let mut out = [1.0; 8];
        frame.map_into(&values, &mut out);
        for (a, b) in values.iter().zip(out) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(!AngleFrame::normalising(&[1.0, 2.0, 3.0, 5.0], 2).is_identity());
    }

    #[test]
    fn normalising_frame_maps_to_unit_box() {
        let points = [1.0, -10.0, 3.0, 10.0, 2.0, 0.0];
        let frame = AngleFrame::normalising(&points, 2);
        let mut out = [0.0; 2];
        frame.map_into(&[3.0, -10.0], &mut out);
        assert_eq!(out, [1.0, 0.0]);
        frame.map_into(&[2.0, 0.0], &mut out);
        assert_eq!(out, [0.5, 0.5]);
        let id = AngleFrame::identity(2);
        id.map_into(&[3.0, -10.0], &mut out);
        assert_eq!(out, [3.0, -10.0]);
        // A zero range is only translated.
        let flat = AngleFrame::normalising(&[1.0, 5.0, 1.0, 6.0], 2);
        flat.map_into(&[2.0, 6.0], &mut out);
        assert_eq!(out, [1.0, 1.0]);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
        #[test]
        fn closest_member_has_the_smallest_acos_angle(
            particle in proptest::collection::vec(-5.0f64..5.0, 3),
            members in proptest::collection::vec(proptest::collection::vec(-5.0f64..5.0, 3), 1..20),
        ) {
            let flat: Vec<f64> = members.iter().flatten().copied().collect();
            let chosen = select_leader_by_angle(&particle, &flat, 3, &mut rng()).unwrap();
            let smallest = members
                .iter()
                .map(|b| objective_angle(&particle, b))
                .fold(f64::INFINITY, f64::min);
            // The chosen member's angle is the smallest, up to the rounding of acos.
            let angle = objective_angle(&particle, &members[chosen]);
            proptest::prop_assert!(angle <= smallest + 1e-7, "{} > {}", angle, smallest);
        }
    }
}
