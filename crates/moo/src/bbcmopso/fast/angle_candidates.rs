//! [`AngleCandidates`]: a reserve set prepared once per iteration for the leader choice of
//! Definition 16, searched for each particle with the reference scan's choice and random draws
//! ([`crate::bbcmopso::reference::leader::closest_by_angle`]).
//!
//! What it changes against the reference: the members are mapped into the angle frame and their
//! inverse lengths computed once per iteration instead of once per particle; for the common
//! numbers of objectives (2, 3, 6) the members are stored by columns and scanned four at a time
//! with the number of objectives a constant, compiled for AVX2 where the processor has it (the
//! same arithmetic per member); large two-objective sets go through the `AngleIndex`
//! (`angle_index.rs`). Every path computes each cosine with the reference's operations in the
//! reference's order and replays the reference's comparisons and draws, so the choice and the
//! random stream are the reference's.
//!
//! An index of cones of nearby directions for three and six objectives (blocks of 32 members
//! skipped by a bound on their cosines) was dropped in issue 24's eleventh round: once the
//! scan took four members an instruction it cost more than the scan at every size measured
//! (DTLZ2 with three objectives at reserves of 500 and 2,000, the plan at 500 and 2,000).

use rand::Rng;

use crate::bbcmopso::reference::leader::{AngleFrame, closest_by_angle, inverse_norm};

use super::angle_index::AngleIndex;

/// From this many members on, two-objective sets are searched through their angle index
/// (`AngleIndex` (`angle_index.rs`)) rather than scanned; both give the same choice and the same draws, so
/// this only moves where the time goes (below it, building the index costs more than it
/// saves).
const ANGLE_INDEX_MIN_MEMBERS: usize = 256;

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
    /// Two objectives and enough members: the members grouped by angle.
    index: Option<AngleIndex>,
    /// Two, three or six objectives: the members by columns, four at a time (quad `q`'s
    /// objective `k` at `q m + k`), and their inverse lengths, a last partial quad padded
    /// with zeros.
    quads: Vec<[f64; 4]>,
    quad_inverses: Vec<[f64; 4]>,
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
            // The same expression with the length a constant (the sum unrolled): the same bits.
            let (pairs, _) = self.mapped.as_chunks::<2>();
            self.inverse_norms
                .extend(pairs.iter().map(|pair| inverse_norm(pair)));
        } else {
            self.inverse_norms
                .extend(self.mapped.chunks_exact(num_objectives).map(inverse_norm));
        }
        if num_objectives == 2 && self.inverse_norms.len() >= ANGLE_INDEX_MIN_MEMBERS {
            self.index
                .get_or_insert_with(AngleIndex::default)
                .build(&self.mapped, &self.inverse_norms);
        } else {
            self.index = None;
        }
        self.fill_quads();
    }

    /// Writes `quads` and `quad_inverses` for two, three or six objectives (the scan's
    /// columns, [`Self::closest_fixed`]) when no angle index takes the set; empties them
    /// otherwise.
    fn fill_quads(&mut self) {
        let m = self.num_objectives;
        self.quads.clear();
        self.quad_inverses.clear();
        if !matches!(m, 2 | 3 | 6) || self.index.is_some() {
            return;
        }
        let quads = self.inverse_norms.len().div_ceil(4);
        self.quads.resize(quads * m, [0.0; 4]);
        self.quad_inverses.resize(quads, [0.0; 4]);
        for ((columns, inverses), (members, member_inverses)) in self
            .quads
            .chunks_exact_mut(m)
            .zip(self.quad_inverses.iter_mut())
            .zip(self.mapped.chunks(4 * m).zip(self.inverse_norms.chunks(4)))
        {
            for (lane, member) in members.chunks_exact(m).enumerate() {
                for (column, &x) in columns.iter_mut().zip(member) {
                    column[lane] = x;
                }
            }
            inverses[..member_inverses.len()].copy_from_slice(member_inverses);
        }
    }

    /// Whether the columns of [`Self::fill_quads`] hold the members.
    fn has_quads(&self) -> bool {
        self.quad_inverses.len() == self.inverse_norms.len().div_ceil(4)
            && self.quads.len() == self.quad_inverses.len() * self.num_objectives
    }

    /// A copy of the set without its angle index and with its columns (for the tests of the
    /// column scan whatever the number of members).
    #[cfg(test)]
    fn without_index(&self) -> Self {
        let mut copy = self.clone();
        copy.index = None;
        copy.fill_quads();
        copy
    }

    /// [`Self::closest_fixed`] for the prepared number of objectives, the angle index left
    /// aside (for the tests against the reference scan).
    #[cfg(test)]
    fn closest_fixed_any<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let scanned = self.without_index();
        match self.num_objectives {
            2 => scanned.closest_fixed::<2, R>(particle, rng),
            3 => scanned.closest_fixed::<3, R>(particle, rng),
            6 => scanned.closest_fixed::<6, R>(particle, rng),
            _ => None,
        }
    }

    /// [`Self::closest_fixed`] compiled for the target's baseline alone (no run-time choice of
    /// instructions), for the tests that hold both versions to the reference scan.
    #[cfg(test)]
    fn closest_baseline<R: Rng + ?Sized>(&self, particle: &[f64], rng: &mut R) -> Option<usize> {
        let scanned = self.without_index();
        match self.num_objectives {
            2 => scanned.scan_quads::<2, R>(particle, rng),
            3 => scanned.scan_quads::<3, R>(particle, rng),
            6 => scanned.scan_quads::<6, R>(particle, rng),
            _ => None,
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
    /// angle index instead (a scanned prefix of 8 members, then only the members within the
    /// angle its best allows), with the scan's choice and random draws exactly (see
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
        // The same scan for every m; the common sizes get their own copy with m a constant and
        // the members by columns, four at a time (the leader search is about a fifth of the
        // default plan). The arithmetic is the same in every copy, so the choice is bit for bit
        // the same.
        match (m, particle.len() >= m && self.has_quads()) {
            (2, true) => self.closest_fixed::<2, R>(particle, rng),
            (3, true) => self.closest_fixed::<3, R>(particle, rng),
            (6, true) => self.closest_fixed::<6, R>(particle, rng),
            _ => self.closest_scan(particle, m, rng),
        }
    }

    /// [`Self::closest`] for `M` objectives known at compile time: the members' cosines four
    /// at a time from their columns (`quads`), then, for a quad of which one cosine reaches
    /// the running best, the scan's steps over its members. The arithmetic (dot product from
    /// `-0.0` summed in objective order, then `* |a|^-1 * |b|^-1`, clamped) and the order of the
    /// comparisons and random draws are those of [`Self::closest_scan`] (a quad none of whose
    /// cosines reaches the running best changes nothing: no larger cosine, no tie, so no
    /// draw), so the choice is bit for bit the same.
    ///
    /// Compiled for the widest vector instructions the processor has (AVX2 where present,
    /// chosen at run time by `pulp::Arch`): four members an instruction, the same correctly
    /// rounded operations in the same order on every processor, so the same bits.
    fn closest_fixed<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        struct Scan<'a, const M: usize, R: ?Sized> {
            candidates: &'a AngleCandidates,
            particle: &'a [f64],
            rng: &'a mut R,
        }
        impl<const M: usize, R: Rng + ?Sized> pulp::WithSimd for Scan<'_, M, R> {
            type Output = Option<usize>;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
                self.candidates.scan_quads::<M, R>(self.particle, self.rng)
            }
        }
        pulp::Arch::new().dispatch(Scan::<M, R> {
            candidates: self,
            particle,
            rng,
        })
    }

    /// [`Self::closest_fixed`]'s body, inlined into each of its versions (and compiled for
    /// the baseline alone in the tests).
    #[inline(always)]
    fn scan_quads<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        let n = self.inverse_norms.len();
        let particle_inverse_norm = inverse_norm(particle);
        let mut point = [0.0; M];
        point.copy_from_slice(&particle[..M]);
        let mut best: Option<usize> = None;
        let mut best_cosine = f64::NEG_INFINITY;
        let mut ties = 0u32;
        for q in 0..self.quad_inverses.len() {
            let columns = &self.quads[q * M..(q + 1) * M];
            let inverses = &self.quad_inverses[q];
            let mut cosines = [-0.0; 4];
            for k in 0..M {
                let (p, column) = (point[k], &columns[k]);
                for lane in 0..4 {
                    cosines[lane] += p * column[lane];
                }
            }
            for lane in 0..4 {
                cosines[lane] =
                    (cosines[lane] * particle_inverse_norm * inverses[lane]).clamp(-1.0, 1.0);
            }
            let reached = (cosines[0] >= best_cosine)
                | (cosines[1] >= best_cosine)
                | (cosines[2] >= best_cosine)
                | (cosines[3] >= best_cosine);
            if !reached {
                continue;
            }
            // The padding of a last partial quad is not a member.
            for (j, &cosine) in (4 * q..n).zip(&cosines) {
                if cosine > best_cosine {
                    best_cosine = cosine;
                    best = Some(j);
                    ties = 1;
                } else if cosine == best_cosine {
                    ties += 1;
                    if rng.random_range(0..ties) == 0 {
                        best = Some(j);
                    }
                }
            }
        }
        best
    }

    /// The reference scan over the prepared members (other numbers of objectives, and what
    /// the indexes leave to it).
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
            let slow = closest_by_angle(&particle, &candidates.mapped, 2, &mut slow_rng);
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
                let slow = closest_by_angle(&mapped, &candidates.mapped, 2, &mut slow_rng);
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
