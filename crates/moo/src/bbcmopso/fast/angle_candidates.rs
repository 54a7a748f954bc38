//! [`AngleCandidates`]: a reserve set prepared once per iteration for the leader choice of
//! Definition 16, searched for each particle with the reference scan's choice and random draws
//! ([`crate::bbcmopso::reference::leader::closest_by_angle`]).
//!
//! What it changes against the reference: the members are mapped into the angle frame and their
//! inverse lengths computed once per iteration instead of once per particle; for the common
//! numbers of objectives (2, 3, 6) the members are stored by columns and scanned eight at a
//! time with the number of objectives a constant, compiled for AVX-512 or AVX2 where the
//! processor has them (`column_scan.rs`). Every path computes each cosine with the reference's
//! operations in the reference's order and replays the reference's comparisons and draws
//! wherever they can change the state, so the choice and the random stream are the
//! reference's.
//!
//! Two indexes of earlier rounds were dropped in issue 24's eleventh round, once the scan took
//! several members an instruction: a cone index for three and six objectives (blocks of 32
//! nearby directions skipped by a bound on their cosines), which cost more instructions than
//! the scan at every size measured, and a two-objective angle index (members bucketed by
//! pseudo-angle, from 256 members), which cost fewer instructions than the AVX2 scan but more
//! time than the AVX-512 scan and about the same as the AVX2 one (`docs/benchmarks.md`).

use rand::Rng;

use crate::bbcmopso::reference::leader::{AngleFrame, closest_by_angle, inverse_norm};

use super::column_scan::Columns;

/// The members of one reserve set prepared for Definition 16: their objective vectors in the
/// frame in use and the inverse of their lengths (0 for a zero vector).
///
/// The smallest angle is the largest cosine (`acos` is decreasing), so the selection compares
/// cosines and never calls `acos`: the cosine to each member is `a . b / (|a| |b|)`, clamped to
/// `[-1, 1]` as in [`crate::bbcmopso::reference::leader::cosine`], and a zero vector has cosine 0 (angle `pi / 2`) to
/// everything.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AngleCandidates {
    mapped: Vec<f64>,
    inverse_norms: Vec<f64>,
    num_objectives: usize,
    /// Two, three or six objectives: the members by columns, eight a block.
    columns: Columns,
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
        if num_objectives == 2 {
            // The inverse lengths and the columns in one pass, four members at a time where
            // the processor has AVX2 (the same bits: `column_scan.rs`).
            self.columns
                .fill_pairs(&self.mapped, &mut self.inverse_norms);
            return;
        }
        self.inverse_norms
            .extend(self.mapped.chunks_exact(num_objectives).map(inverse_norm));
        self.fill_columns();
    }

    /// Stores the members by columns for two, three or six objectives ([`Self::closest_fixed`]);
    /// empties the columns otherwise.
    fn fill_columns(&mut self) {
        let m = self.num_objectives;
        if matches!(m, 2 | 3 | 6) {
            self.columns.fill(&self.mapped, &self.inverse_norms, m);
        } else {
            self.columns.clear();
        }
    }

    /// [`Self::closest_fixed`] for the prepared number of objectives (for the tests against the
    /// reference scan).
    #[cfg(test)]
    fn closest_fixed_any<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        match self.num_objectives {
            2 => self.closest_fixed::<2, R>(particle, rng),
            3 => self.closest_fixed::<3, R>(particle, rng),
            6 => self.closest_fixed::<6, R>(particle, rng),
            _ => None,
        }
    }

    /// [`Self::closest_fixed`] compiled for the target's baseline alone (no run-time choice of
    /// instructions), for the tests that hold both versions to the reference scan.
    #[cfg(test)]
    fn closest_baseline<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        match self.num_objectives {
            2 => self.columns.closest_baseline::<2, R>(particle, rng),
            3 => self.columns.closest_baseline::<3, R>(particle, rng),
            6 => self.columns.closest_baseline::<6, R>(particle, rng),
            _ => None,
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
    /// of the running best); for two, three and six objectives the scan goes by columns, eight
    /// members at a time, with its choice and random draws exactly (see `docs/bbcmopso.md`).
    pub fn closest<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let m = self.num_objectives;
        if m == 0 || self.is_empty() {
            return None;
        }
        // The same scan for every m; the common sizes get their own copy with m a constant and
        // the members by columns, eight at a time (the leader search is about a tenth of the
        // default plan and half of BB-CMOPSO's time on BNH). The arithmetic is the same in every
        // copy, so the choice is bit for bit the same.
        match (m, particle.len() >= m && self.columns.holds(self.len(), m)) {
            (2, true) => self.closest_fixed::<2, R>(particle, rng),
            (3, true) => self.closest_fixed::<3, R>(particle, rng),
            (6, true) => self.closest_fixed::<6, R>(particle, rng),
            _ => self.closest_scan(particle, m, rng),
        }
    }

    /// [`Self::closest`] for `M` objectives known at compile time, by columns
    /// (`column_scan.rs`): the members' cosines eight at a time with the reference's
    /// arithmetic, compiled for AVX-512 or AVX2 where present (chosen at run time), and the
    /// reference's comparisons and draws wherever they can change the state, so the choice is
    /// bit for bit the reference's.
    fn closest_fixed<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        self.columns.closest::<M, R>(particle, rng)
    }

    /// The reference scan over the prepared members (other numbers of objectives).
    fn closest_scan<R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        m: usize,
        rng: &mut R,
    ) -> Option<usize> {
        closest_by_angle(particle, &self.mapped, m, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn rng() -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(7)
    }

    /// The two-objective preparation (inverse lengths and columns in one pass, four members at
    /// a time with AVX2) gives the reference's inverse lengths bit for bit and the columns of
    /// the general fill, over ordinary, huge, tiny, subnormal, signed-zero, infinite and NaN
    /// coordinates, for every set size up to 40 (partial groups and blocks).
    #[test]
    fn two_objective_preparation_is_the_general_one() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -3.5,
            1e-300,
            5e-324,
            1e200,
            -1e160,
            0.1,
            7.0e-155,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            2.0f64.sqrt(),
        ];
        let all: Vec<f64> = values
            .iter()
            .flat_map(|&x| values.iter().flat_map(move |&y| [x, y]))
            .collect();
        for len in (1..=40).chain([all.len() / 2]) {
            let flat = &all[all.len() - 2 * len..];
            let mut candidates = AngleCandidates::default();
            candidates.prepare(&AngleFrame::identity(2), flat, 2);
            let reference: Vec<f64> = flat.chunks_exact(2).map(inverse_norm).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&candidates.inverse_norms), bits(&reference), "{len}");
            let mut general = Columns::default();
            general.fill(flat, &reference, 2);
            assert_eq!(
                format!("{:?}", candidates.columns),
                format!("{general:?}"),
                "{len}"
            );
        }
    }

    /// Members of extreme values (an infinite coordinate, a length beyond 1e75, a zero vector)
    /// and a particle of length 0 give the reference scan's result.
    #[test]
    fn extreme_members_give_the_scan() {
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
                closest_by_angle(&particle, &candidates.mapped, 2, &mut slow_rng)
            );
            assert_eq!(fast_rng, slow_rng);
        }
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
            let slow = closest_by_angle(&particle, &candidates.mapped, m, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The two-objective scan makes the same choice and the same random draws as the
        /// reference (integer grids: many exact ties, mirror pairs about the particle, copies,
        /// parallel vectors of different lengths, zero vectors, negative coordinates).
        #[test]
        fn two_objective_scan_is_the_reference_on_grids(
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
            let fast = candidates.closest_fixed_any(&particle, &mut fast_rng);
            let slow = closest_by_angle(&particle, &candidates.mapped, 2, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The same on real-valued sets built from a few directions and lengths (so that
        /// copies, parallel members and near-ties occur) in the normalised frame, and through
        /// `closest` itself.
        #[test]
        fn two_objective_scan_is_the_reference_on_real_values(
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
                let fast = candidates.closest_fixed_any(&mapped, &mut fast_rng);
                let slow = closest_by_angle(&mapped, &candidates.mapped, 2, &mut slow_rng);
                let through_closest = candidates.closest(&mapped, &mut default_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
                proptest::prop_assert_eq!(through_closest, slow);
                proptest::prop_assert_eq!(&default_rng, &slow_rng);
            }
        }

        /// The same on large sets clustered about a few directions (about `+x` and the axes),
        /// with copies, zero vectors, many exact ties and particles on the members' own
        /// directions, through `closest`.
        #[test]
        fn two_objective_scan_is_the_reference_on_clustered_sets(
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
            let mut fast_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut slow_rng = fast_rng.clone();
            let fast = candidates.closest(&point, &mut fast_rng);
            let slow = closest_by_angle(&point, &candidates.mapped, 2, &mut slow_rng);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(fast_rng, slow_rng);
        }

        /// The column scan, as dispatched and compiled for the baseline alone, makes the same
        /// choice and the same random draws as the reference scan, for two, three and six
        /// objectives: members drawn from a few directions (copies, parallel
        /// members of other lengths, near-copies one rounding apart), zero vectors, particles
        /// on the members' own directions and off them, in both frames.
        #[test]
        fn column_scan_is_the_scan(
            m in proptest::sample::select(vec![2usize, 3, 6]),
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
                let mut baseline_rng = fast_rng.clone();
                let fast = candidates.closest_fixed_any(&mapped, &mut fast_rng);
                let baseline = candidates.closest_baseline(&mapped, &mut baseline_rng);
                let slow = closest_by_angle(&mapped, &candidates.mapped, m, &mut slow_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
                proptest::prop_assert_eq!(baseline, slow);
                proptest::prop_assert_eq!(&baseline_rng, &slow_rng);
            }
        }

        /// The same, through [`AngleCandidates::closest`], on members spread over a smooth
        /// front with real-valued particles near and off it.
        #[test]
        fn column_scan_is_the_scan_on_fronts(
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
                let slow = closest_by_angle(&mapped, &candidates.mapped, m, &mut slow_rng);
                proptest::prop_assert_eq!(fast, slow);
                proptest::prop_assert_eq!(&fast_rng, &slow_rng);
            }
        }
    }
}
