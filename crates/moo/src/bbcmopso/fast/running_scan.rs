//! The leader scan's running state, for the angle index ([`super::angle_index`]).
//!
//! The index scans a prefix of the members as the reference scan does
//! ([`crate::bbcmopso::reference::leader::closest_by_angle`]), then finds the later members
//! whose computed cosine reaches the running best and replays the scan's steps over them in
//! index order ([`Running`]), so the choice and the random draws are the reference's.

use rand::Rng;

/// A bound on `|computed cosine - exact cosine|` for vectors whose lengths lie in
/// [`MIN_NORM_SQUARED`, `MAX_NORM_SQUARED`]: the dot product of two terms has an absolute
/// error of at most `2 u |a| |b|`, each inverse length a relative error of at most `4 u`, the
/// two products `2 u`, so about `12 u` with `u = 2^-53`; `2^-44 = 512 u` leaves a wide margin.
/// (The angle index's arc margin is derived from it; its tests check the derivation.)
#[cfg(test)]
pub(crate) const COSINE_ERROR: f64 = 5.684_341_886_080_802e-14; // 2^-44

/// Squared lengths outside this range are left to the scan: products and sums then neither
/// overflow nor lose precision to underflow (whose absolute error, at most `1e-308`, is then
/// negligible against `COSINE_ERROR`).
pub(crate) const MIN_NORM_SQUARED: f64 = 1e-150;
pub(crate) const MAX_NORM_SQUARED: f64 = 1e150;

/// Whether a squared length lies in the range where the index's rounding bounds hold.
#[inline]
pub(crate) fn norm_in_range(squared: f64) -> bool {
    (MIN_NORM_SQUARED..=MAX_NORM_SQUARED).contains(&squared)
}

/// The cosines of the prefix are stepped through in blocks of this many
/// ([`Running::after_prefix`]).
const PREFIX_BLOCK: usize = 8;

/// The scan's running state after some prefix of the members: the running best member, its
/// cosine and the number of members tied with it so far.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Running {
    pub(crate) best: usize,
    pub(crate) cosine: f64,
    pub(crate) ties: u32,
}

impl Running {
    /// The scan's state after its first members, of computed `cosines` (at least one).
    ///
    /// Taken a block of [`PREFIX_BLOCK`] cosines at a time: a block none of whose cosines
    /// reaches the running best (`c >= best` fails for each, NaN included) changes nothing in
    /// the scan, neither the state nor the draws, so its steps are skipped after one
    /// comparison per cosine without branches.
    #[inline(always)]
    pub(crate) fn after_prefix<R: Rng + ?Sized>(cosines: &[f64], rng: &mut R) -> Self {
        let mut state = Self {
            best: 0,
            cosine: cosines[0],
            ties: 1,
        };
        let blocks = cosines[1..].chunks_exact(PREFIX_BLOCK);
        let rest = blocks.remainder();
        let mut j = 1;
        for block in blocks {
            let best = state.cosine;
            if block.iter().fold(false, |any, &c| any | (c >= best)) {
                for (i, &c) in block.iter().enumerate() {
                    state.step(j + i, c, rng);
                }
            }
            j += PREFIX_BLOCK;
        }
        for (i, &c) in rest.iter().enumerate() {
            state.step(j + i, c, rng);
        }
        state
    }

    /// The scan's step for member `j` of cosine `c`.
    #[inline]
    pub(crate) fn step<R: Rng + ?Sized>(&mut self, j: usize, c: f64, rng: &mut R) {
        if c > self.cosine {
            *self = Self {
                best: j,
                cosine: c,
                ties: 1,
            };
        } else if c == self.cosine {
            self.ties += 1;
            if rng.random_range(0..self.ties) == 0 {
                self.best = j;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prefix's state taken by blocks is the plain steps' state, with the same draws,
    /// on cosines with ties, signed zeros and NaN.
    #[test]
    fn prefix_by_blocks_is_the_plain_scan() {
        use rand::SeedableRng;
        use rand_xoshiro::Xoshiro256PlusPlus;
        let palette = [0.5, 0.25, 0.25, -0.0, 0.0, f64::NAN, 0.75, 0.5, 0.75, -1.0];
        let mut source = Xoshiro256PlusPlus::seed_from_u64(7);
        for len in 1..=64 {
            for _ in 0..20 {
                let cosines: Vec<f64> = (0..len)
                    .map(|_| palette[source.random_range(0..palette.len())])
                    .collect();
                let (mut a, mut b) = (
                    Xoshiro256PlusPlus::seed_from_u64(len as u64),
                    Xoshiro256PlusPlus::seed_from_u64(len as u64),
                );
                let blocks = Running::after_prefix(&cosines, &mut a);
                let mut plain = Running {
                    best: 0,
                    cosine: cosines[0],
                    ties: 1,
                };
                for (j, &c) in cosines.iter().enumerate().skip(1) {
                    plain.step(j, c, &mut b);
                }
                assert_eq!(blocks.best, plain.best, "{cosines:?}");
                assert_eq!(blocks.ties, plain.ties, "{cosines:?}");
                assert_eq!(blocks.cosine.to_bits(), plain.cosine.to_bits());
                assert_eq!(a.random::<u64>(), b.random::<u64>(), "{cosines:?}");
            }
        }
    }
}
