//! The leader scan of Definition 16 over members stored by columns, eight members a block,
//! with the reference scan's choice and random draws
//! ([`crate::bbcmopso::reference::leader::closest_by_angle`]).
//!
//! What it changes against the reference: a block's eight cosines are computed at once (AVX-512
//! or AVX2 where the processor has them, chosen at run time through `pulp`; plain code
//! otherwise), each with the reference's operations in the reference's order (the dot product
//! summed in objective order, then `* |a|^-1 * |b|^-1`, clamped to `[-1, 1]`: correctly rounded
//! IEEE operations, never fused, so the same bits on every processor). Then, with `v` the
//! running best when the block is reached:
//! - no cosine of the block reaches `v` (`c >= v` fails, NaN included): the scan's steps over
//!   it change nothing, neither the state nor the draws, and it is passed over;
//! - exactly one reaches it, above it (no cosine equal to `v`): the scan's steps make that
//!   member the running best with one tie and draw nothing, which is done directly;
//! - all eight reach it and rise from member to member, the first above `v`: each step makes
//!   its member the running best, without a tie, so the last member is the best and nothing is
//!   drawn (the blocks of a set in the order of its angle before the particle's direction; a
//!   reserve's rows keep the order in which they arrived, so there such blocks are rare);
//! - otherwise the scan's own steps are taken over the block's members in order.
//!
//! The first case is decided from the mask of the block's comparisons alone, the second from
//! the mask and one comparison, the third from the mask and seven comparisons without branches,
//! so the common blocks cost no branch per member. The vector kernels compare a block's
//! cosines with `v` before clamping them and clamp only a block some member reaches: while `v`
//! lies in `(-1, 1]` (every running best after the first block, in practice) the clamp changes
//! no comparison (a cosine above 1 reaches `v` either way, one below -1 neither way, a NaN
//! never), so the masks are the same and the common block costs two instructions fewer.

use rand::Rng;

use crate::bbcmopso::reference::leader::inverse_norm;

/// Members a block.
pub(super) const LANES: usize = 8;

/// One column of a block: an objective (or the inverse lengths) of its eight members.
type Block = [f64; LANES];

/// A block's cosines and the mask of those that reach (`>=`) the running best, bit `l` for
/// lane `l`.
type Verdicts = (Block, u32);

/// The particle of one search: its objective vector and the reference's inverse length of it.
#[derive(Debug, Clone, Copy)]
struct Particle<const M: usize> {
    point: [f64; M],
    inverse_norm: f64,
}

impl<const M: usize> Particle<M> {
    /// The first `M` values of `particle` (at least `M`), and its inverse length as the
    /// reference computes it.
    fn new(particle: &[f64]) -> Self {
        Self {
            point: std::array::from_fn(|k| particle[k]),
            inverse_norm: inverse_norm(particle),
        }
    }
}

/// The members of a set by columns: block `b`'s objective `k` at `b m + k`, the inverse lengths
/// of block `b` at `b`; a last partial block padded with zeros (never taken: the masks leave
/// the padding out).
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Columns {
    blocks: Vec<Block>,
    inverses: Vec<Block>,
    len: usize,
    num_objectives: usize,
}

impl Columns {
    /// Empties the columns (a set that is not scanned by columns).
    pub(super) fn clear(&mut self) {
        self.blocks.clear();
        self.inverses.clear();
        self.len = 0;
        self.num_objectives = 0;
    }

    /// Stores `mapped` (`m` values a member) and the members' `inverse_norms` by columns.
    pub(super) fn fill(&mut self, mapped: &[f64], inverse_norms: &[f64], m: usize) {
        self.clear();
        if m == 0 || mapped.len() != inverse_norms.len() * m {
            return;
        }
        let blocks = inverse_norms.len().div_ceil(LANES);
        self.blocks.resize(blocks * m, [0.0; LANES]);
        self.inverses.resize(blocks, [0.0; LANES]);
        for ((columns, inverses), (members, member_inverses)) in self
            .blocks
            .chunks_exact_mut(m)
            .zip(self.inverses.iter_mut())
            .zip(mapped.chunks(LANES * m).zip(inverse_norms.chunks(LANES)))
        {
            for (lane, member) in members.chunks_exact(m).enumerate() {
                for (column, &x) in columns.iter_mut().zip(member) {
                    column[lane] = x;
                }
            }
            inverses[..member_inverses.len()].copy_from_slice(member_inverses);
        }
        self.len = inverse_norms.len();
        self.num_objectives = m;
    }

    /// [`Self::fill`] for two objectives, with the members' inverse lengths computed on the
    /// way into `inverse_norms` ([`inverse_norm`]'s operations: `x * x + y * y`, its root, then
    /// `1 / root`, or 0 unless the root is above 0), four members at a time with AVX2 where the
    /// processor has it (correctly rounded IEEE operations: the same bits as the plain code).
    pub(super) fn fill_pairs(&mut self, mapped: &[f64], inverse_norms: &mut Vec<f64>) {
        let n = mapped.len() / 2;
        inverse_norms.clear();
        inverse_norms.resize(n, 0.0);
        self.clear();
        let blocks = n.div_ceil(LANES);
        self.blocks.resize(blocks * 2, [0.0; LANES]);
        self.inverses.resize(blocks, [0.0; LANES]);
        let quads = n / 4;
        #[cfg(target_arch = "x86_64")]
        let done = match pulp::x86::V3::try_new() {
            Some(simd) => {
                simd.vectorize(
                    #[inline(always)]
                    || self.fill_quads_avx2(simd, mapped, inverse_norms, quads),
                );
                quads
            }
            None => 0,
        };
        #[cfg(not(target_arch = "x86_64"))]
        let done = 0;
        for member in 4 * done..n {
            let (x, y) = (mapped[2 * member], mapped[2 * member + 1]);
            let root = (x * x + y * y).sqrt();
            let inverse = if root > 0.0 { 1.0 / root } else { 0.0 };
            let (block, lane) = (member / LANES, member % LANES);
            self.blocks[2 * block][lane] = x;
            self.blocks[2 * block + 1][lane] = y;
            self.inverses[block][lane] = inverse;
            inverse_norms[member] = inverse;
        }
        self.len = n;
        self.num_objectives = 2;
    }

    /// [`Self::fill_pairs`]'s first `quads` groups of four members with AVX2: the squares'
    /// sums by a horizontal add (`x^2 + y^2`, one correctly rounded addition, as the plain
    /// code's), the root, the quotient and the choice of 0 by a mask; the coordinates and
    /// the inverse lengths put in member order by unpacking and one permutation.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn fill_quads_avx2(
        &mut self,
        simd: pulp::x86::V3,
        mapped: &[f64],
        inverse_norms: &mut [f64],
        quads: usize,
    ) {
        use std::arch::x86_64::{__m256d, _CMP_GT_OQ};
        let avx = simd.avx;
        let avx2 = simd.avx2;
        // `[a0, a2, a1, a3]` from the lane-wise results of the unpacks and the horizontal add.
        let in_order = |v: __m256d| avx2._mm256_permute4x64_pd::<0b11_01_10_00>(v);
        let (one, zero) = (avx._mm256_set1_pd(1.0), avx._mm256_setzero_pd());
        let groups = mapped
            .chunks_exact(8)
            .zip(inverse_norms.chunks_exact_mut(4));
        for (quad, (values, inverses_out)) in groups.take(quads).enumerate() {
            let (Ok(first), Ok(second)) = (
                <[f64; 4]>::try_from(&values[..4]),
                <[f64; 4]>::try_from(&values[4..]),
            ) else {
                continue;
            };
            let (a, b) = (
                pulp::cast::<[f64; 4], __m256d>(first),
                pulp::cast::<[f64; 4], __m256d>(second),
            );
            let sums =
                in_order(avx._mm256_hadd_pd(avx._mm256_mul_pd(a, a), avx._mm256_mul_pd(b, b)));
            let root = avx._mm256_sqrt_pd(sums);
            let positive = avx._mm256_cmp_pd::<_CMP_GT_OQ>(root, zero);
            let inverse = pulp::cast::<__m256d, [f64; 4]>(
                avx._mm256_and_pd(avx._mm256_div_pd(one, root), positive),
            );
            let xs = pulp::cast::<__m256d, [f64; 4]>(in_order(avx._mm256_unpacklo_pd(a, b)));
            let ys = pulp::cast::<__m256d, [f64; 4]>(in_order(avx._mm256_unpackhi_pd(a, b)));
            let (block, half) = (quad / 2, 4 * (quad % 2));
            if let (Some([x_column, y_column]), Some(inverse_column)) = (
                self.blocks.get_mut(2 * block..2 * block + 2),
                self.inverses.get_mut(block),
            ) {
                x_column[half..half + 4].copy_from_slice(&xs);
                y_column[half..half + 4].copy_from_slice(&ys);
                inverse_column[half..half + 4].copy_from_slice(&inverse);
            }
            inverses_out.copy_from_slice(&inverse);
        }
    }

    /// Whether the columns hold `len` members of `m` objectives.
    pub(super) fn holds(&self, len: usize, m: usize) -> bool {
        self.len == len && self.num_objectives == m && self.inverses.len() == len.div_ceil(LANES)
    }

    /// Definition 16 for `particle` (at least `M` values; the columns hold members of `M`
    /// objectives), with the widest vector instructions the processor has: the reference
    /// scan's choice and draws.
    pub(super) fn closest<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        let particle = Particle::<M>::new(particle);
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(simd) = pulp::x86::V4::try_new() {
                return simd.vectorize(
                    #[inline(always)]
                    || {
                        self.scan::<M, R, _>(
                            rng,
                            #[inline(always)]
                            |columns, inverses, best| {
                                v4_block(simd, &particle, columns, inverses, best)
                            },
                        )
                    },
                );
            }
            if let Some(simd) = pulp::x86::V3::try_new() {
                return simd.vectorize(
                    #[inline(always)]
                    || {
                        self.scan::<M, R, _>(
                            rng,
                            #[inline(always)]
                            |columns, inverses, best| {
                                v3_block(simd, &particle, columns, inverses, best)
                            },
                        )
                    },
                );
            }
        }
        self.scan_plain(&particle, rng)
    }

    /// [`Self::closest`] with AVX2 even where AVX-512 is present (for the tests); `None`
    /// without AVX2.
    #[cfg(all(test, target_arch = "x86_64"))]
    fn closest_avx2<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<Option<usize>> {
        let particle = Particle::<M>::new(particle);
        let simd = pulp::x86::V3::try_new()?;
        Some(simd.vectorize(|| {
            self.scan::<M, R, _>(
                rng,
                #[inline(always)]
                |columns, inverses, best| v3_block(simd, &particle, columns, inverses, best),
            )
        }))
    }

    /// [`Self::closest`] in plain code (no vector instructions chosen at run time), for the
    /// tests.
    #[cfg(test)]
    pub(super) fn closest_baseline<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        self.scan_plain(&Particle::<M>::new(particle), rng)
    }

    /// The scan with the blocks in plain code: the fallback, and the tests' second version.
    fn scan_plain<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: &Particle<M>,
        rng: &mut R,
    ) -> Option<usize> {
        self.scan::<M, R, _>(rng, |columns, inverses, best| {
            plain_block(particle, columns, inverses, best)
        })
    }

    /// The scan, block by block, `block` giving a block's cosines and the mask of those that
    /// reach the running best (see the module's documentation for the four cases).
    #[inline(always)]
    fn scan<const M: usize, R: Rng + ?Sized, K>(&self, rng: &mut R, mut block: K) -> Option<usize>
    where
        K: FnMut(&[Block], &Block, f64) -> (Block, u32),
    {
        let n = self.len;
        let mut state = Running {
            best: None,
            cosine: f64::NEG_INFINITY,
            ties: 0,
        };
        if self.blocks.len() != self.inverses.len() * M || self.inverses.len() != n.div_ceil(LANES)
        {
            return None;
        }
        let full = n / LANES;
        for b in 0..full {
            let columns = &self.blocks[b * M..(b + 1) * M];
            let (cosines, reaching) = block(columns, &self.inverses[b], state.cosine);
            if reaching != 0 {
                state.take(LANES * b, &cosines, reaching, rng);
            }
        }
        let rest = n - LANES * full;
        if rest > 0 {
            let columns = &self.blocks[full * M..(full + 1) * M];
            let (cosines, reaching) = block(columns, &self.inverses[full], state.cosine);
            // The padding of the last block is not a member.
            let reaching = reaching & ((1 << rest) - 1);
            if reaching != 0 {
                state.take(LANES * full, &cosines[..rest], reaching, rng);
            }
        }
        state.best
    }
}

/// The mask of a whole block.
const ALL_LANES: u32 = (1 << LANES) - 1;

/// Whether every cosine of a block lies above the one before it, the first above `best`: then
/// each of the scan's steps over the block makes its member the running best, without a tie,
/// so the last one is the best and nothing is drawn (the common block of a two-objective set,
/// whose members lie in the order of their angle, before the particle's direction).
#[inline(always)]
fn rising(block: &Block, best: f64) -> bool {
    let mut rising = block[0] > best;
    for pair in block.windows(2) {
        rising &= pair[1] > pair[0];
    }
    rising
}

/// The scan's running state: the running best member, its cosine and the number of members
/// tied with it so far.
#[derive(Debug, Clone, Copy)]
struct Running {
    best: Option<usize>,
    cosine: f64,
    ties: u32,
}

impl Running {
    /// The scan's steps over a block from member `start` of `cosines`, of which the lanes of
    /// `reaching` (not empty) reach the running best: one lane above it, or the last of eight
    /// rising cosines, is the new best without a draw; otherwise the steps themselves.
    #[inline(always)]
    fn take<R: Rng + ?Sized>(&mut self, start: usize, cosines: &[f64], reaching: u32, rng: &mut R) {
        let lane = reaching.trailing_zeros() as usize;
        if reaching & (reaching - 1) == 0
            && let Some(&cosine) = cosines.get(lane)
            && cosine != self.cosine
        {
            *self = Self {
                best: Some(start + lane),
                cosine,
                ties: 1,
            };
        } else if reaching == ALL_LANES
            && let Ok(block) = <&Block>::try_from(cosines)
            && rising(block, self.cosine)
        {
            *self = Self {
                best: Some(start + LANES - 1),
                cosine: block[LANES - 1],
                ties: 1,
            };
        } else {
            self.steps(start, cosines, rng);
        }
    }

    /// The reference scan's steps over `cosines`, members `start..`.
    #[inline(never)]
    fn steps<R: Rng + ?Sized>(&mut self, start: usize, cosines: &[f64], rng: &mut R) {
        for (j, &cosine) in (start..).zip(cosines) {
            if cosine > self.cosine {
                *self = Self {
                    best: Some(j),
                    cosine,
                    ties: 1,
                };
            } else if cosine == self.cosine {
                self.ties += 1;
                if rng.random_range(0..self.ties) == 0 {
                    self.best = Some(j);
                }
            }
        }
    }
}

/// A block's cosines and masks in plain code.
#[inline(always)]
fn plain_block<const M: usize>(
    particle: &Particle<M>,
    columns: &[Block],
    inverses: &Block,
    best: f64,
) -> Verdicts {
    let mut cosines = [-0.0; LANES];
    for (&p, column) in particle.point.iter().zip(columns) {
        for (c, &x) in cosines.iter_mut().zip(column) {
            *c += p * x;
        }
    }
    let mut reaching = 0;
    for (lane, (c, &inverse)) in cosines.iter_mut().zip(inverses).enumerate() {
        *c = (*c * particle.inverse_norm * inverse).clamp(-1.0, 1.0);
        reaching |= u32::from(*c >= best) << lane;
    }
    (cosines, reaching)
}

/// [`plain_block`] with AVX-512: one vector a column. `-0.0 + x` is `x` (signed zeros
/// included), so the sum starts from the first product; `max(-1, c)` then `min(1, c)` return
/// `c` itself when it is NaN or a signed zero (the second operand), as the clamp does.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn v4_block<const M: usize>(
    simd: pulp::x86::V4,
    particle: &Particle<M>,
    columns: &[Block],
    inverses: &Block,
    best: f64,
) -> Verdicts {
    use std::arch::x86_64::{__m512d, _CMP_GE_OQ};
    let avx = simd.avx512f;
    let column = |k: usize| pulp::cast::<Block, __m512d>(columns[k]);
    let mut dot = avx._mm512_mul_pd(avx._mm512_set1_pd(particle.point[0]), column(0));
    for (k, &p) in particle.point.iter().enumerate().skip(1) {
        dot = avx._mm512_add_pd(dot, avx._mm512_mul_pd(avx._mm512_set1_pd(p), column(k)));
    }
    let scaled = avx._mm512_mul_pd(dot, avx._mm512_set1_pd(particle.inverse_norm));
    let cosine = avx._mm512_mul_pd(scaled, pulp::cast::<Block, __m512d>(*inverses));
    let running = avx._mm512_set1_pd(best);
    // Above -1 the clamp changes no comparison with the running best ([`clamp_is_moot`]):
    // a block no member reaches is passed over unclamped.
    if clamp_is_moot(best) && avx._mm512_cmp_pd_mask::<_CMP_GE_OQ>(cosine, running) == 0 {
        return (pulp::cast::<__m512d, Block>(cosine), 0);
    }
    let cosine = avx._mm512_min_pd(
        avx._mm512_set1_pd(1.0),
        avx._mm512_max_pd(avx._mm512_set1_pd(-1.0), cosine),
    );
    let reaching = avx._mm512_cmp_pd_mask::<_CMP_GE_OQ>(cosine, running);
    (pulp::cast::<__m512d, Block>(cosine), u32::from(reaching))
}

/// Whether, with the running best `best`, the clamp of a cosine to `[-1, 1]` changes no
/// comparison `c >= best`: for `best` in `(-1, 1]` (a clamped cosine above -1), a `c` above 1
/// reaches it clamped or not, a `c` below -1 reaches it neither way, and a NaN never does. The
/// vector kernels then compare first and clamp only a block that some member reaches (the
/// one whose cosines the scan's steps read); the masks, so the scan, are the same.
#[inline(always)]
fn clamp_is_moot(best: f64) -> bool {
    best > -1.0
}

/// [`plain_block`] with AVX2: two vectors a column (lanes 0-3, then 4-7), the same operations
/// as [`v4_block`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn v3_block<const M: usize>(
    simd: pulp::x86::V3,
    particle: &Particle<M>,
    columns: &[Block],
    inverses: &Block,
    best: f64,
) -> Verdicts {
    use std::arch::x86_64::{__m256d, _CMP_GE_OQ};
    let avx = simd.avx;
    let column = |k: usize| pulp::cast::<Block, [__m256d; 2]>(columns[k]);
    let inverse = pulp::cast::<Block, [__m256d; 2]>(*inverses);
    let running = avx._mm256_set1_pd(best);
    let (lower, upper) = (avx._mm256_set1_pd(-1.0), avx._mm256_set1_pd(1.0));
    let scale = avx._mm256_set1_pd(particle.inverse_norm);
    let mut out = [avx._mm256_set1_pd(0.0); 2];
    for (half, cosine) in out.iter_mut().enumerate() {
        let mut dot = avx._mm256_mul_pd(avx._mm256_set1_pd(particle.point[0]), column(0)[half]);
        for (k, &p) in particle.point.iter().enumerate().skip(1) {
            dot = avx._mm256_add_pd(
                dot,
                avx._mm256_mul_pd(avx._mm256_set1_pd(p), column(k)[half]),
            );
        }
        *cosine = avx._mm256_mul_pd(avx._mm256_mul_pd(dot, scale), inverse[half]);
    }
    // As in `v4_block`: a block no member reaches is passed over unclamped.
    let mask = |cosines: &[__m256d; 2]| {
        let ge = |c| avx._mm256_movemask_pd(avx._mm256_cmp_pd::<_CMP_GE_OQ>(c, running)) as u32;
        ge(cosines[0]) | ge(cosines[1]) << 4
    };
    if clamp_is_moot(best) && mask(&out) == 0 {
        return (pulp::cast::<[__m256d; 2], Block>(out), 0);
    }
    for cosine in &mut out {
        *cosine = avx._mm256_min_pd(upper, avx._mm256_max_pd(lower, *cosine));
    }
    let reaching = mask(&out);
    (pulp::cast::<[__m256d; 2], Block>(out), reaching)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bbcmopso::reference::leader::closest_by_angle;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Every version (the run-time choice, AVX2 forced, plain code) against the reference scan
    /// for `M` objectives: the same choice and the same random stream.
    fn check<const M: usize>(mapped: &[f64], particle: &[f64], seed: u64) {
        let inverse_norms: Vec<f64> = mapped.chunks_exact(M).map(inverse_norm).collect();
        let mut columns = Columns::default();
        columns.fill(mapped, &inverse_norms, M);
        assert!(columns.holds(inverse_norms.len(), M));
        let mut reference_rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let expected = closest_by_angle(particle, mapped, M, &mut reference_rng);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        assert_eq!(
            columns.closest::<M, _>(particle, &mut rng),
            expected,
            "{mapped:?}"
        );
        assert_eq!(rng, reference_rng);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        assert_eq!(
            columns.closest_baseline::<M, _>(particle, &mut rng),
            expected
        );
        assert_eq!(rng, reference_rng);
        #[cfg(target_arch = "x86_64")]
        {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            if let Some(choice) = columns.closest_avx2::<M, _>(particle, &mut rng) {
                assert_eq!(choice, expected);
                assert_eq!(rng, reference_rng);
            }
        }
    }

    /// Two-objective fronts in the order of their angle (whole blocks of rising cosines up to
    /// the particle's direction), with copies of members next to themselves (ties inside a
    /// rising run) and particles along and off the front.
    #[test]
    fn rising_blocks_are_the_reference_scan() {
        let mut source = Xoshiro256PlusPlus::seed_from_u64(5);
        for len in [8, 9, 16, 40, 100, 257, 500] {
            for round in 0..30u64 {
                let mut angles: Vec<f64> = (0..len)
                    .map(|i| 1.5 * i as f64 / len as f64 + 0.01)
                    .collect();
                for _ in 0..round % 4 {
                    let i = source.random_range(0..len - 1);
                    angles[i + 1] = angles[i];
                }
                let flat: Vec<f64> = angles
                    .iter()
                    .flat_map(|&t| [2.0 * t.cos(), t.sin()])
                    .collect();
                let t = source.random_range(-0.2..1.8f64);
                let seed = 1000 * len as u64 + round;
                check::<2>(&flat, &[t.cos(), 0.5 * t.sin()], seed);
                let row = source.random_range(0..len);
                check::<2>(&flat, &flat[2 * row..2 * row + 2], seed);
            }
        }
    }

    /// Members opposite the particle, whose unclamped cosines fall a rounding below -1 or
    /// land on it: clamped, they tie at -1 across blocks (the running best -1, where the clamp
    /// does change comparisons), with members just above -1 among them.
    #[test]
    fn cosines_clamped_at_minus_one_are_the_reference_scan() {
        let particle = [1.0, 0.1];
        let mut source = Xoshiro256PlusPlus::seed_from_u64(11);
        let unclamped = |m: [f64; 2]| {
            (particle[0] * m[0] + particle[1] * m[1]) * inverse_norm(&particle) * inverse_norm(&m)
        };
        let mut below = 0;
        for round in 0..200u64 {
            let len = source.random_range(9..60);
            let flat: Vec<f64> = (0..len)
                .flat_map(|_| {
                    let k = source.random_range(0.1..1e3f64);
                    let tilt = [0.0, 0.0, 1e-17, -1e-16][source.random_range(0..4)];
                    [-k, -0.1 * k + tilt * k]
                })
                .collect();
            below += flat
                .chunks_exact(2)
                .filter(|m| unclamped([m[0], m[1]]) < -1.0)
                .count();
            check::<2>(&flat, &particle, round);
        }
        assert!(below > 100, "too few cosines below -1: {below}");
    }

    /// Sets of 1 to 40 members (partial and whole blocks) drawn from a palette with repeated
    /// directions (ties within and across blocks), zero vectors, NaN and infinite coordinates,
    /// and signed zeros.
    #[test]
    fn every_version_is_the_reference_scan() {
        let palette = [
            [1.0, 0.5],
            [2.0, 1.0],
            [0.5, 1.0],
            [0.0, 0.0],
            [-0.0, 0.0],
            [f64::NAN, 1.0],
            [f64::INFINITY, 1.0],
            [-1.0, 0.25],
            [1.0, 0.500_000_000_000_000_1],
            [3.0, -2.0],
        ];
        let mut source = Xoshiro256PlusPlus::seed_from_u64(3);
        for len in 1..=40 {
            for round in 0..40u64 {
                let members: Vec<[f64; 2]> = (0..len)
                    .map(|_| palette[source.random_range(0..palette.len())])
                    .collect();
                let flat2: Vec<f64> = members.iter().flatten().copied().collect();
                let flat3: Vec<f64> = members.iter().flat_map(|&[x, y]| [x, y, x - y]).collect();
                let flat6: Vec<f64> = members
                    .iter()
                    .flat_map(|&[x, y]| [x, y, 1.0, y, x, 0.5])
                    .collect();
                let seed = 100 * len as u64 + round;
                check::<2>(&flat2, &[1.0, 0.5], seed);
                check::<2>(&flat2, &[-1.0, 2.0], seed);
                check::<3>(&flat3, &[1.0, 0.5, 0.5], seed);
                check::<6>(&flat6, &[1.0, 0.5, 1.0, 0.5, 1.0, 0.5], seed);
            }
        }
    }
}
