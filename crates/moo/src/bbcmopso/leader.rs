//! The personal leader (Section 5.1.2) and the global leader (Section 5.1.4, Remark 2,
//! Definition 16) of a particle.

use rand::Rng;

use crate::dominance::{Dominance, constrained_compare};

use super::angle_search::AngleIndex;
use super::cone_search::ConeIndex;

/// From this many members on, two-objective sets are searched through their angle index
/// ([`AngleIndex`]) rather than scanned; both give the same choice and the same draws, so
/// this only moves where the time goes (below it, building the index costs more than it
/// saves).
const ANGLE_INDEX_MIN_MEMBERS: usize = 256;

/// From this many members on, sets of three or six objectives are searched through their
/// cone index ([`ConeIndex`]), with the scan's choice and draws.
const CONE_INDEX_MIN_MEMBERS: usize = 128;

/// What the personal-best update of Section 5.1.2 decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PersonalBestChoice {
    /// The new position becomes the personal best.
    Replace,
    /// The personal best stays.
    Keep,
}

/// The personal-best update of Section 5.1.2 under the constrained dominance of Section 5.1.1
/// (smaller violation degree `cv` wins; equal `cv`, then Pareto dominance):
/// the new position replaces the personal best when it dominates it, the personal best stays
/// when it dominates the new position, and a fair coin decides when neither dominates.
///
/// The coin is drawn only in that last case.
pub fn update_personal_best<R: Rng + ?Sized>(
    position_objectives: &[f64],
    position_degree: f64,
    best_objectives: &[f64],
    best_degree: f64,
    rng: &mut R,
) -> PersonalBestChoice {
    match constrained_compare(
        position_objectives,
        position_degree,
        best_objectives,
        best_degree,
    ) {
        Dominance::FirstDominates => PersonalBestChoice::Replace,
        Dominance::SecondDominates => PersonalBestChoice::Keep,
        Dominance::NonDominated => {
            if rng.random_bool(0.5) {
                PersonalBestChoice::Replace
            } else {
                PersonalBestChoice::Keep
            }
        }
    }
}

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
/// [`select_leader_by_angle`]).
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
    fn is_identity(&self) -> bool {
        self.offset.iter().all(|&o| o == 0.0) && self.inverse_scale.iter().all(|&s| s == 1.0)
    }

    /// Writes the mapped vector of `objectives` into `out`.
    pub fn map_into(&self, objectives: &[f64], out: &mut [f64]) {
        for (k, (o, &v)) in out.iter_mut().zip(objectives).enumerate() {
            *o = (v - self.offset[k]) * self.inverse_scale[k];
        }
    }
}

/// The members of one reserve set prepared for Definition 16: their objective vectors in the
/// frame in use and the inverse of their lengths (0 for a zero vector).
///
/// The smallest angle is the largest cosine (`acos` is decreasing), so the selection compares
/// cosines and never calls `acos`: the cosine to each member is `a . b / (|a| |b|)`, clamped to
/// `[-1, 1]` as in [`objective_angle`], and a zero vector has cosine 0 (angle `pi / 2`) to
/// everything.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AngleCandidates {
    mapped: Vec<f64>,
    inverse_norms: Vec<f64>,
    num_objectives: usize,
    /// Two objectives and enough members: the members grouped by angle.
    index: Option<AngleIndex>,
    /// Three or six objectives and enough members: the members in cones of nearby
    /// directions.
    cones: Option<ConeIndex>,
}

pub(super) fn inverse_norm(v: &[f64]) -> f64 {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 { 1.0 / norm } else { 0.0 }
}

impl AngleCandidates {
    /// Prepares the members `objectives` (flat, `num_objectives` per member) mapped by
    /// `frame`, reusing `self`'s buffers.
    pub fn prepare(&mut self, frame: &AngleFrame, objectives: &[f64], num_objectives: usize) {
        self.num_objectives = num_objectives;
        self.mapped.clear();
        self.inverse_norms.clear();
        if num_objectives == 0 {
            return;
        }
        if frame.is_identity() {
            // `(v - 0) * 1` is `v` itself (signed zeros included): a copy.
            self.mapped.extend_from_slice(objectives);
        } else {
            self.mapped.resize(objectives.len(), 0.0);
            for (point, mapped) in objectives
                .chunks_exact(num_objectives)
                .zip(self.mapped.chunks_exact_mut(num_objectives))
            {
                frame.map_into(point, mapped);
            }
        }
        self.inverse_norms
            .extend(self.mapped.chunks_exact(num_objectives).map(inverse_norm));
        if num_objectives == 2 && self.inverse_norms.len() >= ANGLE_INDEX_MIN_MEMBERS {
            self.index
                .get_or_insert_with(AngleIndex::default)
                .build(&self.mapped, &self.inverse_norms);
        } else {
            self.index = None;
        }
        if matches!(num_objectives, 3 | 6) && self.inverse_norms.len() >= CONE_INDEX_MIN_MEMBERS {
            self.cones.get_or_insert_with(ConeIndex::default).build(
                &self.mapped,
                &self.inverse_norms,
                num_objectives,
            );
        } else {
            self.cones = None;
        }
    }

    /// [`Self::closest`] through the cone index, built whatever the number of members (for
    /// the tests against the scan).
    #[cfg(test)]
    fn closest_in_cones<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let mut index = ConeIndex::default();
        index.build(&self.mapped, &self.inverse_norms, self.num_objectives);
        let choice = match self.num_objectives {
            3 => index.closest::<3, R>(&self.mapped, &self.inverse_norms, particle, rng),
            6 => index.closest::<6, R>(&self.mapped, &self.inverse_norms, particle, rng),
            _ => None,
        };
        match choice {
            Some(choice) => choice,
            None => self.closest_scan(particle, self.num_objectives, rng),
        }
    }

    /// [`Self::closest`] through the angle index, built whatever the number of members (for
    /// the tests against the scan).
    #[cfg(test)]
    fn closest_indexed<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let mut index = AngleIndex::default();
        index.build(&self.mapped, &self.inverse_norms);
        match index.closest(&self.mapped, &self.inverse_norms, particle, rng) {
            Some(choice) => choice,
            None => self.closest_scan(particle, self.num_objectives, rng),
        }
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.inverse_norms.len()
    }

    /// Whether there are no members.
    pub fn is_empty(&self) -> bool {
        self.inverse_norms.is_empty()
    }

    /// Definition 16: the index of the member with the smallest angle to `particle` (its
    /// objective vector already mapped to the same frame). Exact ties (equal clamped cosines)
    /// are broken uniformly at random, the draws happening only on ties. `None` for no members.
    ///
    /// The result is that of a scan of the members in order (reservoir sampling over the ties
    /// of the running best). Two-objective sets of 256 members or more are searched through an
    /// angle index instead (a scanned prefix of about `sqrt(2 N)` members, then only the
    /// members within the angle its best allows), and sets of three or six objectives of 128
    /// members or more through a cone index (blocks of nearby directions skipped by a bound on
    /// their cosines), both with the scan's choice and random draws exactly (see
    /// `docs/bbcmopso.md`).
    pub fn closest<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let m = self.num_objectives;
        if m == 0 || self.is_empty() {
            return None;
        }
        if let Some(index) = &self.index
            && let Some(choice) = index.closest(&self.mapped, &self.inverse_norms, particle, rng)
        {
            return choice;
        }
        if let Some(index) = &self.cones {
            let choice = match m {
                3 => index.closest::<3, R>(&self.mapped, &self.inverse_norms, particle, rng),
                6 => index.closest::<6, R>(&self.mapped, &self.inverse_norms, particle, rng),
                _ => None,
            };
            if let Some(choice) = choice {
                return choice;
            }
        }
        // The same scan for every m; the common sizes get their own copy with m a constant, so
        // the dot product unrolls (this scan is about half of a BB-CMOPSO iteration on BNH,
        // more with reserve sets of 500). The arithmetic is the same in every copy, so the
        // choice is bit for bit the same.
        match (m, particle.len() >= m) {
            (2, true) => self.closest_fixed::<2, R>(particle, rng),
            (3, true) => self.closest_fixed::<3, R>(particle, rng),
            (6, true) => self.closest_fixed::<6, R>(particle, rng),
            _ => self.closest_scan(particle, m, rng),
        }
    }

    /// [`Self::closest`] for `M` objectives known at compile time: the cosines of a block of
    /// members are computed first (a loop without branches, which the compiler unrolls and
    /// vectorises), then the block is scanned for the running maximum. The arithmetic (dot
    /// product summed in objective order, then `* |a|^-1 * |b|^-1`, clamped) and the order of
    /// the comparisons and random draws are those of [`Self::closest_scan`], so the choice is
    /// bit for bit the same.
    fn closest_fixed<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        const BLOCK: usize = 64;
        let particle_inverse_norm = inverse_norm(particle);
        let mut point = [0.0; M];
        point.copy_from_slice(&particle[..M]);
        let mut best: Option<usize> = None;
        let mut best_cosine = f64::NEG_INFINITY;
        let mut ties = 0u32;
        let mut cosines = [0.0; BLOCK];
        for (block, (members, inverse_norms)) in self
            .mapped
            .chunks(BLOCK * M)
            .zip(self.inverse_norms.chunks(BLOCK))
            .enumerate()
        {
            for ((cosine, member), &member_inverse_norm) in cosines
                .iter_mut()
                .zip(members.chunks_exact(M))
                .zip(inverse_norms)
            {
                let mut dot = -0.0;
                for k in 0..M {
                    dot += point[k] * member[k];
                }
                *cosine = (dot * particle_inverse_norm * member_inverse_norm).clamp(-1.0, 1.0);
            }
            let cosines = &cosines[..inverse_norms.len()];
            // A block whose largest cosine is below the running best changes nothing (no
            // larger cosine, no tie, so no draw): skip its scan.
            let block_max = cosines
                .iter()
                .fold(f64::NEG_INFINITY, |a, &b| if b > a { b } else { a });
            if block_max < best_cosine {
                continue;
            }
            for (offset, &cosine) in cosines.iter().enumerate() {
                if cosine > best_cosine {
                    best_cosine = cosine;
                    best = Some(block * BLOCK + offset);
                    ties = 1;
                } else if cosine == best_cosine {
                    ties += 1;
                    if rng.random_range(0..ties) == 0 {
                        best = Some(block * BLOCK + offset);
                    }
                }
            }
        }
        best
    }

    fn closest_scan<R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        m: usize,
        rng: &mut R,
    ) -> Option<usize> {
        let particle_inverse_norm = inverse_norm(particle);
        // A particle of length m in the optimiser; `get` keeps a shorter one (whose dot product
        // the zip truncates) from panicking.
        let particle = particle.get(..m).unwrap_or(particle);
        let mut best: Option<usize> = None;
        let mut best_cosine = f64::NEG_INFINITY;
        let mut ties = 0u32;
        for (j, (member, &member_inverse_norm)) in self
            .mapped
            .chunks_exact(m)
            .zip(&self.inverse_norms)
            .enumerate()
        {
            let dot: f64 = particle.iter().zip(member).map(|(a, b)| a * b).sum();
            let cosine = (dot * particle_inverse_norm * member_inverse_norm).clamp(-1.0, 1.0);
            if cosine > best_cosine {
                best_cosine = cosine;
                best = Some(j);
                ties = 1;
            } else if cosine == best_cosine {
                // Reservoir sampling over the tied members: each ends up chosen with
                // probability 1 / (number of ties).
                ties += 1;
                if rng.random_range(0..ties) == 0 {
                    best = Some(j);
                }
            }
        }
        best
    }
}

/// Definition 16 on raw objective vectors: the index of the member of `members` (flat,
/// `num_objectives` each) with the smallest angle to `particle`; ties broken at random. A
/// convenience over [`AngleCandidates`] (which the optimiser prepares once per iteration).
pub fn select_leader_by_angle<R: Rng + ?Sized>(
    particle: &[f64],
    members: &[f64],
    num_objectives: usize,
    rng: &mut R,
) -> Option<usize> {
    let mut candidates = AngleCandidates::default();
    candidates.prepare(
        &AngleFrame::identity(num_objectives),
        members,
        num_objectives,
    );
    candidates.closest(particle, rng)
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

    #[test]
    fn dominating_position_replaces_and_dominated_keeps() {
        let mut r = rng();
        assert_eq!(
            update_personal_best(&[1.0, 1.0], 0.0, &[2.0, 2.0], 0.0, &mut r),
            PersonalBestChoice::Replace
        );
        assert_eq!(
            update_personal_best(&[3.0, 3.0], 0.0, &[2.0, 2.0], 0.0, &mut r),
            PersonalBestChoice::Keep
        );
        // Smaller violation degree wins whatever the objectives.
        assert_eq!(
            update_personal_best(&[9.0, 9.0], 0.1, &[0.0, 0.0], 0.2, &mut r),
            PersonalBestChoice::Replace
        );
        // Feasible beats infeasible.
        assert_eq!(
            update_personal_best(&[0.0, 0.0], 0.3, &[9.0, 9.0], 0.0, &mut r),
            PersonalBestChoice::Keep
        );
    }

    #[test]
    fn non_dominated_positions_toss_a_fair_coin() {
        let mut r = rng();
        let n = 20_000;
        let replaced = (0..n)
            .filter(|_| {
                update_personal_best(&[1.0, 2.0], 0.0, &[2.0, 1.0], 0.0, &mut r)
                    == PersonalBestChoice::Replace
            })
            .count();
        // Binomial(20000, 0.5): sd = 70.7; 5 sd either side.
        assert!(
            (replaced as i64 - 10_000).abs() < 354,
            "replaced {replaced}"
        );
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

    /// Members the index cannot bound (an infinite coordinate, a length beyond 1e75) and a
    /// particle of length 0 go to the scan, with the same result.
    #[test]
    fn angle_index_falls_back_to_the_scan() {
        let mut flat: Vec<f64> = (0..60)
            .flat_map(|k| [f64::from(k), 60.0 - f64::from(k)])
            .collect();
        for (member, particle) in [
            ([f64::INFINITY, 1.0], [1.0, 1.0]),
            ([1e80, 1.0], [1.0, 1.0]),
            ([1.0, 1.0], [0.0, 0.0]),
            ([0.0, 0.0], [2.0, 1.0]),
        ] {
            flat[20] = member[0];
            flat[21] = member[1];
            let mut candidates = AngleCandidates::default();
            candidates.prepare(&AngleFrame::identity(2), &flat, 2);
            let mut fast_rng = rng();
            let mut slow_rng = rng();
            assert_eq!(
                candidates.closest(&particle, &mut fast_rng),
                candidates.closest_scan(&particle, 2, &mut slow_rng)
            );
            assert_eq!(fast_rng, slow_rng);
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
        /// The blocked scan for a fixed m makes the same choice and the same random draws as
        /// the generic scan, ties included (small integer coordinates make many exact ties;
        /// more than 64 members cross a block boundary).
        #[test]
        fn fixed_size_scan_is_the_generic_scan(
            m in proptest::sample::select(vec![2usize, 3, 6]),
            particle in proptest::collection::vec(-2i32..3, 6),
            members in proptest::collection::vec(proptest::collection::vec(-2i32..3, 6), 1..150),
            seed in 0u64..1000,
        ) {
            let particle: Vec<f64> = particle[..m].iter().map(|&v| f64::from(v)).collect();
            let flat: Vec<f64> = members
                .iter()
                .flat_map(|member| member[..m].iter().map(|&v| f64::from(v)))
                .collect();
            let mut candidates = AngleCandidates::default();
            candidates.prepare(&AngleFrame::identity(m), &flat, m);
            let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut slow_rng = fast_rng.clone();
            let fast = candidates.closest(&particle, &mut fast_rng);
            let slow = candidates.closest_scan(&particle, m, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The angle index makes the same choice and the same random draws as the scan
        /// (integer grids: many exact ties, mirror pairs about the particle, copies, parallel
        /// vectors of different lengths, zero vectors, negative coordinates).
        #[test]
        fn angle_index_is_the_scan_on_grids(
            particle in (-3i32..4, -3i32..4),
            members in proptest::collection::vec((-3i32..4, -3i32..4), 1..200),
            seed in 0u64..1000,
        ) {
            let particle = [f64::from(particle.0), f64::from(particle.1)];
            let flat: Vec<f64> = members
                .iter()
                .flat_map(|&(a, b)| [f64::from(a), f64::from(b)])
                .collect();
            let mut candidates = AngleCandidates::default();
            candidates.prepare(&AngleFrame::identity(2), &flat, 2);
            let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut slow_rng = fast_rng.clone();
            let fast = candidates.closest_indexed(&particle, &mut fast_rng);
            let slow = candidates.closest_scan(&particle, 2, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The same on real-valued sets built from a few directions and lengths (so that
        /// copies, parallel members and near-ties occur) in the normalised frame, and through
        /// `closest` itself on sets large enough for the index.
        #[test]
        fn angle_index_is_the_scan_on_real_values(
            directions in proptest::collection::vec(-3.2f64..3.2, 1..8),
            picks in proptest::collection::vec((0usize..8, 0usize..4), 1..300),
            particle in (-3.2f64..3.2, 0.01f64..100.0),
            seed in 0u64..1000,
        ) {
            let lengths = [1.0, 2.0, 0.1, 1e3];
            let flat: Vec<f64> = picks
                .iter()
                .flat_map(|&(d, l)| {
                    let angle = directions[d % directions.len()];
                    [lengths[l] * angle.cos() + 5.0, lengths[l] * angle.sin() - 1.0]
                })
                .collect();
            let point = [particle.1 * particle.0.cos() + 5.0, particle.1 * particle.0.sin() - 1.0];
            for frame in [AngleFrame::identity(2), AngleFrame::normalising(&flat, 2)] {
                let mut candidates = AngleCandidates::default();
                candidates.prepare(&frame, &flat, 2);
                let mut mapped = [0.0; 2];
                frame.map_into(&point, &mut mapped);
                let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let mut slow_rng = fast_rng.clone();
                let mut default_rng = fast_rng.clone();
                let fast = candidates.closest_indexed(&mapped, &mut fast_rng);
                let slow = candidates.closest_scan(&mapped, 2, &mut slow_rng);
                let through_closest = candidates.closest(&mapped, &mut default_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
                proptest::prop_assert_eq!(through_closest, slow);
                proptest::prop_assert_eq!(&default_rng, &slow_rng);
            }
        }

        /// The same on large sets clustered about a few directions (near the pseudo-angle's
        /// wrap on `+x` and the axes, where the buckets' arcs are split), with copies, zero
        /// vectors, many exact ties and particles on the members' own directions, through
        /// `closest`.
        #[test]
        fn angle_index_is_the_scan_on_clustered_sets(
            centres in proptest::collection::vec(
                proptest::sample::select(vec![0.0, FRAC_PI_2, PI, -FRAC_PI_2, 0.7, -2.5]), 1..4),
            picks in proptest::collection::vec(
                (0usize..4, proptest::sample::select(vec![0.0, 1e-9, -1e-9, 3e-7, -8e-7]), 0usize..4),
                256..700,
            ),
            particle in (0usize..4, proptest::sample::select(vec![0.0, 1e-9, 5e-7, -2e-6]), 0.5f64..2.0),
            zeros in proptest::collection::vec(0usize..700, 0..6),
            seed in 0u64..1000,
        ) {
            let lengths = [1.0, 2.0, 0.5, 1e3];
            let mut flat: Vec<f64> = picks
                .iter()
                .flat_map(|&(c, jitter, l)| {
                    let angle = centres[c % centres.len()] + jitter;
                    [lengths[l] * angle.cos(), lengths[l] * angle.sin()]
                })
                .collect();
            for &z in &zeros {
                let z = z % picks.len();
                flat[2 * z] = 0.0;
                flat[2 * z + 1] = 0.0;
            }
            let angle = centres[particle.0 % centres.len()] + particle.1;
            let point = [particle.2 * angle.cos(), particle.2 * angle.sin()];
            let mut candidates = AngleCandidates::default();
            candidates.prepare(&AngleFrame::identity(2), &flat, 2);
            proptest::prop_assert!(candidates.index.is_some());
            let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut slow_rng = fast_rng.clone();
            let fast = candidates.closest(&point, &mut fast_rng);
            let slow = candidates.closest_scan(&point, 2, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The cone index makes the same choice and the same random draws as the scan, for
        /// three and six objectives: members drawn from a few directions (copies, parallel
        /// members of other lengths, near-copies one rounding apart), zero vectors, particles
        /// on the members' own directions and off them, in both frames.
        #[test]
        fn cone_index_is_the_scan(
            m in proptest::sample::select(vec![3usize, 6]),
            directions in proptest::collection::vec(proptest::collection::vec(-1.0f64..2.0, 6), 1..12),
            picks in proptest::collection::vec(
                (0usize..12, proptest::sample::select(vec![1.0, 2.0, 0.5, 1.0 + 1e-15, 1e3])),
                1..400,
            ),
            zeros in proptest::collection::vec(0usize..400, 0..4),
            particle in (0usize..13, 0.1f64..3.0),
            seed in 0u64..1000,
        ) {
            let mut flat: Vec<f64> = picks
                .iter()
                .flat_map(|&(d, l)| {
                    directions[d % directions.len()][..m].iter().map(move |&x| l * x)
                })
                .collect();
            for &z in &zeros {
                let z = z % picks.len();
                flat[z * m..(z + 1) * m].fill(0.0);
            }
            let point: Vec<f64> = if particle.0 < directions.len() {
                directions[particle.0][..m].iter().map(|&x| particle.1 * x).collect()
            } else {
                (0..m).map(|k| particle.1 * (k as f64 - 1.5)).collect()
            };
            for frame in [AngleFrame::identity(m), AngleFrame::normalising(&flat, m)] {
                let mut candidates = AngleCandidates::default();
                candidates.prepare(&frame, &flat, m);
                let mut mapped = vec![0.0; m];
                frame.map_into(&point, &mut mapped);
                let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let mut slow_rng = fast_rng.clone();
                let mut default_rng = fast_rng.clone();
                let fast = candidates.closest_in_cones(&mapped, &mut fast_rng);
                let slow = candidates.closest_scan(&mapped, m, &mut slow_rng);
                let through_closest = candidates.closest(&mapped, &mut default_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
                proptest::prop_assert_eq!(through_closest, slow);
                proptest::prop_assert_eq!(&default_rng, &slow_rng);
            }
        }

        /// The same on members spread over a smooth front (narrow cones that prune) with
        /// real-valued particles near and off it.
        #[test]
        fn cone_index_is_the_scan_on_fronts(
            m in proptest::sample::select(vec![3usize, 6]),
            count in 128usize..600,
            shift in 0.0f64..1.0,
            particle in proptest::collection::vec(0.0f64..2.0, 6),
            copies in proptest::collection::vec((0usize..600, 0usize..600), 0..20),
            seed in 0u64..1000,
        ) {
            let mut flat: Vec<f64> = (0..count)
                .flat_map(|i| {
                    let t = i as f64 * 0.37 + shift;
                    (0..m).map(move |k| (t * (0.011 + 0.003 * k as f64) + k as f64).sin() + 1.2)
                })
                .collect();
            for &(a, b) in &copies {
                let (a, b) = (a % count, b % count);
                let row: Vec<f64> = flat[a * m..(a + 1) * m].to_vec();
                flat[b * m..(b + 1) * m].copy_from_slice(&row);
            }
            let point = &particle[..m];
            for frame in [AngleFrame::identity(m), AngleFrame::normalising(&flat, m)] {
                let mut candidates = AngleCandidates::default();
                candidates.prepare(&frame, &flat, m);
                let mut mapped = vec![0.0; m];
                frame.map_into(point, &mut mapped);
                let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let mut slow_rng = fast_rng.clone();
                let fast = candidates.closest(&mapped, &mut fast_rng);
                let slow = candidates.closest_scan(&mapped, m, &mut slow_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
            }
        }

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
