//! A sub-linear form of the leader scan of Definition 16 for two objectives, with the scan's
//! exact results and random draws.
//!
//! The scan ([`crate::bbcmopso::reference::leader::closest_by_angle`]) walks the members in index order,
//! keeping the largest cosine so far; a member whose cosine *equals* the running best is a tie
//! and costs one draw `random_range(0..ties)`. Its random stream therefore depends not only on
//! the ties of the final best cosine but on every tie of a running best that a later member
//! beats. What the scan does from some member on depends only on the later members whose
//! computed cosine is at least the running best `v` there (the running best never falls, so
//! any other member is below it when it is reached and changes nothing). Hence:
//!
//! - the first `P = 8` members are scanned ([`PREFIX`]); the others are split by index into
//!   words of 64 ([`WORD`]), taken in index order;
//! - with `v` the running best when a word is reached, every member of computed cosine `>= v`
//!   lies within the angle `acos(v) + DELTA` of the particle (`DELTA` bounds the rounding of
//!   the computed cosine, below); the members are grouped by *pseudo-angle* (a monotone,
//!   algebraic stand-in for the polar angle, no `atan2`) into fixed buckets of `[0, 4]` (128 a
//!   quarter turn) once per iteration, each bucket a bit mask per word (one pass, `O(N)`: no
//!   sort, no copy of the members, and only the bits set at the last build are cleared), and
//!   the arc's two ends are the particle's direction rotated by `+-(acos(v) + DELTA)`,
//!   computed with one square root from `v` (no `acos`), so the word's candidates are the
//!   union of a few ranges of its bucket masks;
//! - the scan's steps are taken over the candidates in index order (the bits of that union,
//!   lowest first), their cosines computed as the scan computes them. The running best rises
//!   from word to word, so the arc narrows (it is recomputed only when the best changed): on
//!   BNH at reserves of 500 about 13 candidates a call.
//!
//! The same comparisons and the same draws, in the same order, as the scan, hence the same
//! choice and the same random stream (checked by proptest against the scan, ties, copies,
//! zero vectors and the wrap of the pseudo-angle included). Where a bound would not hold
//! (non-finite values, lengths outside `[1e-75, 1e75]`, a particle of another length) the
//! caller scans; a word reached with a running best below 0 is scanned whole (the same steps).

use rand::Rng;

#[cfg(test)]
use super::running_scan::COSINE_ERROR;
use super::running_scan::{Running, norm_in_range};

/// The angle added to `acos(v)`: a member whose computed cosine is `>= v` has an exact cosine
/// `>= v - COSINE_ERROR`, so an angle of at most `acos(v - E) <= acos(v) + (pi / sqrt 2)
/// sqrt(E) = acos(v) + 5.3e-7` to the particle (for `x < y` in `[-1, 1]`, `acos(x) - acos(y)
/// <= acos(1 - (y - x)) = 2 asin(sqrt((y - x) / 2)) <= (pi / sqrt 2) sqrt(y - x)`); the rest
/// covers the arc ends' own rounding (each within `1e-15` of its direction). Used through its
/// cosine and sine.
#[cfg(test)]
const DELTA: f64 = 1e-6;
/// `cos DELTA` and `sin DELTA`, to 17 digits.
const COS_DELTA: f64 = 0.999_999_999_999_5;
const SIN_DELTA: f64 = 9.999_999_999_998_333e-7;

/// The margin added to both ends of the arc in pseudo-angle: the computed pseudo-angles of the
/// members and of the arc's ends are within `1e-15` of the exact ones (two or three roundings
/// of values below 4), far inside it.
const PSEUDO_MARGIN: f64 = 1e-12;

/// The pseudo-angle of `(x, y)` in `[0, 4]`: `0` along `+x`, `1` along `+y`, `2` along `-x`,
/// `3` along `-y`, increasing counterclockwise and monotone in the polar angle (its derivative
/// lies in `[1/2, 1]` per radian), continuous except for the wrap from 4 to 0 on `+x`. A zero
/// vector has no direction (not called for one).
#[inline]
pub(super) fn pseudo_angle(x: f64, y: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let r = ay / (ax + ay);
    match (x >= 0.0, y >= 0.0) {
        (true, true) => r,
        (false, true) => 2.0 - r,
        (false, false) => 2.0 + r,
        (true, false) => 4.0 - r,
    }
}

/// A member's cosine exactly as the scan computes it for two objectives.
#[inline]
fn cosine(particle: [f64; 2], particle_inverse_norm: f64, member: &[f64], inverse: f64) -> f64 {
    let mut dot = -0.0;
    dot += particle[0] * member[0];
    dot += particle[1] * member[1];
    (dot * particle_inverse_norm * inverse).clamp(-1.0, 1.0)
}

/// The members scanned first: few (the cone index of earlier rounds scanned about `sqrt(8 N)`),
/// since the words narrow the arc as the running best rises (8 measured best on BNH at
/// reserves of 500 against 16 and 63).
const PREFIX: usize = 8;
/// The members after the prefix are split by index into words of this many (one bit per
/// member).
const WORD: usize = 64;
/// The buckets of pseudo-angle per quarter turn (the same bounds in every word and every
/// iteration; 128 measured best on BNH at reserves of 500 against 64 and 256).
const BUCKETS_PER_QUADRANT: usize = 128;
/// The buckets of the whole pseudo-angle range `[0, 4]`.
const BUCKETS: usize = 4 * BUCKETS_PER_QUADRANT;
/// Per word: one mask per bucket, then the mask of its zero members.
const STRIDE: usize = BUCKETS + 1;

/// `2^52`: the sum of it and a value `t` in `[0, 1024)` is `2^52 + round(t)` (ties to even),
/// `round(t)` in its low mantissa bits.
const ROUND_TO_INTEGER: f64 = 4_503_599_627_370_496.0;

/// The bucket of pseudo-angle `q` in `[0, 4]`: `q * 128` rounded to the nearest integer (by
/// [`ROUND_TO_INTEGER`], cheaper than a saturating conversion), at most the last bucket;
/// monotone in `q`, which is all the arcs need.
#[inline]
fn bucket(q: f64) -> usize {
    let sum = q * BUCKETS_PER_QUADRANT as f64 + ROUND_TO_INTEGER;
    ((sum.to_bits() & 0x3ff) as usize).min(BUCKETS - 1)
}

/// Whether a member satisfies the index's bounds: finite, and a length in range or exactly a
/// zero inverse length.
#[inline]
fn bounded([x, y]: [f64; 2], inverse: f64) -> bool {
    x.is_finite() && y.is_finite() && (inverse == 0.0 || norm_in_range(x * x + y * y))
}

/// [`bounded`] from the squared length `x * x + y * y` alone: a squared length in range is
/// finite, so are `x` and `y`; a squared length of exactly 0 comes only from finite `x` and `y`
/// (an infinite or NaN coordinate gives `inf` or NaN). Never true where [`bounded`] is false
/// (it may be false where [`bounded`] is true, for a zero inverse length beside a non-zero
/// squared length, which [`crate::bbcmopso::reference::leader::inverse_norm`] gives only for an
/// overflowing one: the caller then scans, with the same result); two fewer tests a member.
#[inline]
fn bounded_by_length(squared: f64, inverse: f64) -> bool {
    norm_in_range(squared) || (squared == 0.0 && inverse == 0.0)
}

/// The members of one reserve set (two objectives) after the prefix, in words of [`WORD`] by
/// index, each word's members grouped by pseudo-angle as bit masks.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct AngleIndex {
    /// Whether every member satisfies the bounds (finite, a length in range or exactly a zero
    /// inverse length); otherwise the scan is used.
    usable: bool,
    /// Number of members, and the number scanned first ([`PREFIX`] at most).
    len: usize,
    prefix: usize,
    /// Number of words after the prefix.
    words: usize,
    /// Word `w`'s members (bit `j - prefix - 64 w`) of bucket `k` at `w * STRIDE + k`, and
    /// those whose inverse length is 0 (their cosine is `+-0` to every particle, they have no
    /// direction) at `w * STRIDE + BUCKETS` (`words * STRIDE` entries used; a longer table is
    /// kept from a larger set, its other entries 0).
    masks: Vec<u64>,
    /// The entry each member's bit was set in (cleared at the next build instead of the whole
    /// table).
    slots: Vec<u32>,
}

impl AngleIndex {
    /// Builds the index of `mapped` (two values per member) with the scan's inverse lengths.
    pub(crate) fn build(&mut self, mapped: &[f64], inverse_norms: &[f64]) {
        for &slot in &self.slots {
            self.masks[slot as usize] = 0;
        }
        self.slots.clear();
        let n = inverse_norms.len();
        self.len = n;
        self.prefix = PREFIX.min(n);
        self.words = 0;
        self.usable = n < u32::MAX as usize / STRIDE && mapped.len() == 2 * n;
        if !self.usable {
            return;
        }
        self.words = (n - self.prefix).div_ceil(WORD);
        if self.masks.len() < self.words * STRIDE {
            self.masks.resize(self.words * STRIDE, 0);
        }
        let (members, _) = mapped.as_chunks::<2>();
        let (prefix_members, rest) = members.split_at(self.prefix);
        let (prefix_inverses, rest_inverses) = inverse_norms.split_at(self.prefix);
        if !prefix_members
            .iter()
            .zip(prefix_inverses)
            .all(|(&member, &inverse)| bounded(member, inverse))
        {
            self.usable = false;
            return;
        }
        self.slots.reserve(rest.len());
        // Word by word, its table a fixed-size array: the bucket needs no bounds check.
        let (tables, _) = self.masks.as_chunks_mut::<STRIDE>();
        let words = rest.chunks(WORD).zip(rest_inverses.chunks(WORD));
        for (word, ((members, inverses), table)) in words.zip(tables).enumerate() {
            for (bit, (&[x, y], &inverse)) in members.iter().zip(inverses).enumerate() {
                if !bounded_by_length(x * x + y * y, inverse) {
                    self.usable = false;
                    return;
                }
                let k = if inverse == 0.0 {
                    BUCKETS
                } else {
                    bucket(pseudo_angle(x, y))
                };
                table[k] |= 1 << bit;
                self.slots.push((word * STRIDE + k) as u32);
            }
        }
    }

    /// The buckets (first and last, in every word) that meet the arc of half-width
    /// `acos(v) + DELTA` about the unit direction `(ux, uy)` (`v >= 0`), in at most three
    /// pieces (the arc and its images across the pseudo-angle's wrap); returns the number of
    /// pieces written. The arc's ends are the direction rotated by the cosine and sine of that
    /// angle, from `cos(acos v) = v` and `sin(acos v) = sqrt((1 - v)(1 + v))`.
    #[inline(always)]
    fn arc_buckets([ux, uy]: [f64; 2], v: f64, pieces: &mut [(usize, usize); 3]) -> usize {
        let sine = ((1.0 - v) * (1.0 + v)).sqrt();
        let (c, s) = (
            v * COS_DELTA - sine * SIN_DELTA,
            sine * COS_DELTA + v * SIN_DELTA,
        );
        let start = pseudo_angle(ux * c + uy * s, uy * c - ux * s) - PSEUDO_MARGIN;
        let mut end = pseudo_angle(ux * c - uy * s, uy * c + ux * s) + PSEUDO_MARGIN;
        if end < start {
            end += 4.0;
        }
        // The members' pseudo-angles lie in [0, 4]: the arc itself, then its part beyond 4
        // (`end` up to about 6) and its part below 0 (`start` down to `-PSEUDO_MARGIN`) taken
        // across the wrap.
        pieces[0] = (bucket(start.max(0.0)), bucket(end.min(4.0)));
        let mut count = 1;
        if end >= 4.0 {
            pieces[count] = (0, bucket(end - 4.0));
            count += 1;
        }
        if start <= 0.0 {
            pieces[count] = (bucket(start + 4.0), BUCKETS - 1);
            count += 1;
        }
        count
    }

    /// Definition 16 for `particle` over the members `mapped` / `inverse_norms` (those the
    /// index was built from): the same choice and the same draws as the scan. `None` when the
    /// index cannot answer (the caller then scans).
    ///
    /// After the prefix, word by word in index order: with `v` the running best when the
    /// word is reached, the word's members of computed cosine `>= v` lie in the arc of `v`
    /// (its buckets), so the union of those buckets' masks (and of the zero members) holds
    /// every member of the word that can change the scan's state; the scan's steps are taken
    /// over them in index order (any other member is below the running best when the scan
    /// reaches it and changes nothing); as the running best rises the arc narrows. A word is
    /// scanned whole when `v < 0`.
    pub(crate) fn closest<R: Rng + ?Sized>(
        &self,
        mapped: &[f64],
        inverse_norms: &[f64],
        particle: &[f64],
        rng: &mut R,
    ) -> Option<Option<usize>> {
        let &[p0, p1] = particle else {
            return None;
        };
        let n = inverse_norms.len();
        if !(self.usable
            && self.len == n
            && mapped.len() == 2 * n
            && p0.is_finite()
            && p1.is_finite()
            && norm_in_range(p0 * p0 + p1 * p1))
        {
            return None;
        }
        if n == 0 {
            return Some(None);
        }
        let point = [p0, p1];
        // The scan's inverse length of the particle (the same expression).
        let particle_inverse_norm = crate::bbcmopso::reference::leader::inverse_norm(particle);
        // The members as pairs, of the inverse lengths' length (checked above): one bounds
        // check a candidate instead of a slice's two.
        let (members, _) = mapped.as_chunks::<2>();
        let members = &members[..n];
        let member_cosine =
            |j: usize| cosine(point, particle_inverse_norm, &members[j], inverse_norms[j]);
        // The prefix: its cosines first (a loop without branches), then the scan's steps.
        let prefix = self.prefix;
        let mut cosines = [0.0; PREFIX];
        for ((c, member), &inverse) in cosines
            .iter_mut()
            .zip(mapped[..2 * prefix].chunks_exact(2))
            .zip(&inverse_norms[..prefix])
        {
            *c = cosine(point, particle_inverse_norm, member, inverse);
        }
        let mut state = Running::after_prefix(&cosines[..prefix], rng);
        let direction = [p0 * particle_inverse_norm, p1 * particle_inverse_norm];
        let (mut arc_of, mut pieces, mut count) = (f64::NAN, [(0, 0); 3], 0);
        for (word, masks) in self.masks[..self.words * STRIDE]
            .chunks_exact(STRIDE)
            .enumerate()
        {
            let start = prefix + word * WORD;
            let v = state.cosine;
            if v < 0.0 {
                for j in start..(start + WORD).min(n) {
                    state.step(j, member_cosine(j), rng);
                }
                continue;
            }
            if v != arc_of {
                count = Self::arc_buckets(direction, v, &mut pieces);
                arc_of = v;
            }
            let mut bits = masks[BUCKETS];
            for &(first, last) in &pieces[..count] {
                bits = masks[first..=last]
                    .iter()
                    .fold(bits, |bits, &mask| bits | mask);
            }
            while bits != 0 {
                let j = start + bits.trailing_zeros() as usize;
                state.step(j, member_cosine(j), rng);
                bits &= bits - 1;
            }
        }
        Some(Some(state.best))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// The angle margin covers the cosine error through `(pi / sqrt 2) sqrt(E)`, with room for
    /// the arc ends' rounding.
    #[test]
    fn angle_margin_covers_the_cosine_error() {
        let bound = PI / 2f64.sqrt() * COSINE_ERROR.sqrt();
        assert!(DELTA >= bound + 1e-7, "{bound}");
        // The bound itself: acos(1 - E) is the largest change of acos over an interval of E.
        assert!((1.0 - COSINE_ERROR).acos() <= bound);
        assert!((-1.0 + COSINE_ERROR).acos() >= PI - bound);
        assert_eq!(COS_DELTA, DELTA.cos());
        assert_eq!(SIN_DELTA, DELTA.sin());
    }

    /// An index rebuilt in place (a larger set, then smaller ones of other directions, zero
    /// members included) answers as a fresh one and as the scan: the bits of the former build
    /// are cleared, the unused part of its table is not read.
    #[test]
    fn rebuilt_index_is_a_fresh_index() {
        use crate::bbcmopso::reference::leader::{closest_by_angle, inverse_norm};
        use rand::SeedableRng;
        use rand_xoshiro::Xoshiro256PlusPlus;
        let set = |n: usize, turn: f64| -> Vec<f64> {
            (0..n)
                .flat_map(|k| {
                    let angle = turn + 2.7 * k as f64;
                    let length = if k % 37 == 5 {
                        0.0
                    } else {
                        1.0 + (k % 3) as f64
                    };
                    [length * angle.cos(), length * angle.sin()]
                })
                .collect()
        };
        let mut reused = AngleIndex::default();
        for (n, turn) in [(700, 0.0), (300, 1.0), (90, 2.0), (500, 3.0), (260, 0.5)] {
            let mapped = set(n, turn);
            let inverses: Vec<f64> = mapped.chunks_exact(2).map(inverse_norm).collect();
            reused.build(&mapped, &inverses);
            let mut fresh = AngleIndex::default();
            fresh.build(&mapped, &inverses);
            for p in 0u32..40 {
                let angle = 0.157 * f64::from(p);
                let particle = [angle.cos(), angle.sin()];
                let mut a = Xoshiro256PlusPlus::seed_from_u64(p.into());
                let (mut b, mut c) = (a.clone(), a.clone());
                let scan = closest_by_angle(&particle, &mapped, 2, &mut c);
                assert_eq!(
                    reused.closest(&mapped, &inverses, &particle, &mut a),
                    Some(scan)
                );
                assert_eq!(
                    fresh.closest(&mapped, &inverses, &particle, &mut b),
                    Some(scan)
                );
                assert_eq!(a, c);
                assert_eq!(b, c);
            }
        }
    }

    /// The buckets cover `[0, 4]` in order: 0 at 0, the last at 4, `q * 128` rounded in
    /// between, never decreasing.
    #[test]
    fn buckets_are_monotone_over_the_pseudo_angle_range() {
        assert_eq!(bucket(0.0), 0);
        assert_eq!(bucket(4.0), BUCKETS - 1);
        assert_eq!(bucket(1.0), 128);
        assert_eq!(bucket(0.3 / 128.0), 0);
        assert_eq!(bucket(0.7 / 128.0), 1);
        assert_eq!(bucket(3.999), BUCKETS - 1);
        let mut previous = 0;
        for k in 0..=400_000 {
            let q = 4.0 * f64::from(k) / 400_000.0;
            let b = bucket(q);
            assert!(b >= previous && b < BUCKETS, "{q}: {b} after {previous}");
            assert!(
                (b as f64 - q * 128.0).abs() <= 0.5 || b == BUCKETS - 1,
                "{q}: {b}"
            );
            previous = b;
        }
    }

    /// The pseudo-angle at the axes and diagonals, and its order against `atan2` around the
    /// circle (strictly increasing with the angle, wrapping on `+x`).
    #[test]
    fn pseudo_angle_is_monotone_in_the_polar_angle() {
        assert_eq!(pseudo_angle(1.0, 0.0), 0.0);
        assert_eq!(pseudo_angle(1.0, -0.0), 0.0);
        assert_eq!(pseudo_angle(2.0, 2.0), 0.5);
        assert_eq!(pseudo_angle(0.0, 3.0), 1.0);
        assert_eq!(pseudo_angle(-0.0, 3.0), 1.0);
        assert_eq!(pseudo_angle(-1.0, 0.0), 2.0);
        assert_eq!(pseudo_angle(-1.0, -1.0), 2.5);
        assert_eq!(pseudo_angle(0.0, -1.0), 3.0);
        assert_eq!(pseudo_angle(1.0, -1.0), 3.5);
        let n = 100_000;
        let mut previous = -1.0;
        for k in 0..n {
            let angle = TAU * (k as f64 + 0.5) / n as f64;
            let q = pseudo_angle(angle.cos(), angle.sin());
            assert!(q > previous, "{angle}: {q} <= {previous}");
            assert!((0.0..4.0).contains(&q));
            // The derivative lies in [1/2, 1] per radian.
            if k > 0 {
                let step = q - previous;
                let d = TAU / n as f64;
                assert!(step >= 0.5 * d * (1.0 - 1e-6) && step <= d * (1.0 + 1e-6));
            }
            previous = q;
        }
    }
}
