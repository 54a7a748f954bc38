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
//!   blocks of 64 ([`BLOCK`]), taken in index order;
//! - with `v` the running best when a block is reached, every member of computed cosine `>= v`
//!   lies within the angle `acos(v) + DELTA` of the particle (`DELTA` bounds the rounding of
//!   the computed cosine, below); each block's members are grouped by *pseudo-angle* (a
//!   monotone, algebraic stand-in for the polar angle, no `atan2`) into buckets once per
//!   iteration (one counting sort for all blocks, `O(N)`), and the arc's two ends are the
//!   particle's direction rotated by `+-(acos(v) + DELTA)`, computed with one square root from
//!   `v` (no `acos`), so the block's candidates are a few ranges of its buckets;
//! - the candidates' cosines are computed as the scan computes them, those `>= v` are marked in
//!   the block's bit set word, and the scan's steps are replayed over the marked members in
//!   index order. The running best rises from block to block, so the arc narrows: on BNH at
//!   reserves of 500 about 11 candidates a call instead of the 72 one arc of the prefix's
//!   best held (the arc is recomputed only when the best changed).
//!
//! The same comparisons and the same draws, in the same order, as the scan, hence the same
//! choice and the same random stream (checked by proptest against the scan, ties, copies,
//! zero vectors and the wrap of the pseudo-angle included). Where a bound would not hold
//! (non-finite values, lengths outside `[1e-75, 1e75]`, a particle of another length) the
//! caller scans; a block reached with a running best below 0 is scanned whole (the same steps).

use rand::Rng;

#[cfg(test)]
use super::running_scan::COSINE_ERROR;
use super::running_scan::{MAX_PREFIX, Running, norm_in_range};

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

/// The members scanned first: fewer than the cone index's `prefix_len` (about `sqrt(8 N)`),
/// since the blocks narrow the arc as the running best rises (8 measured best on BNH at
/// reserves of 500 against 16 and 63).
const PREFIX: usize = 8;
/// The members after the prefix are split by index into blocks of this many (one bit set word
/// per block).
const BLOCK: usize = 64;
/// The buckets of pseudo-angle per block (the same bounds in every block).
const BUCKETS: usize = 64;

/// The members of one reserve set (two objectives) after the prefix, in blocks of [`BLOCK`] by
/// index, each block grouped by pseudo-angle.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct AngleIndex {
    /// Whether every member satisfies the bounds (finite, a length in range or exactly a zero
    /// inverse length); otherwise the scan is used.
    usable: bool,
    /// Number of members, and the number scanned first ([`PREFIX`] at most).
    len: usize,
    prefix: usize,
    /// The members after the prefix of nonzero length by block, then by bucket of pseudo-angle
    /// (index order within a bucket), with their mapped vectors and inverse lengths in the
    /// same order, and the first position of each block's buckets (block `b`'s bucket `k` at
    /// `b * BUCKETS + k`; one more entry at the end).
    members: Vec<u32>,
    vectors: Vec<[f64; 2]>,
    inverses: Vec<f64>,
    bucket_start: Vec<u32>,
    /// Per block, its members whose inverse length is 0 (bit `j - block start`): their cosine
    /// is `+-0` to every particle.
    zero_members: Vec<u64>,
    /// The bucketed members' pseudo-angles lie in `[lowest, highest]`, split into buckets of
    /// `1 / bucket_scale`.
    lowest: f64,
    highest: f64,
    bucket_scale: f64,
    /// Scratch: each member's pseudo-angle after the prefix, then its slot `block * BUCKETS +
    /// bucket` (`u32::MAX` for a zero member); the next free position of each slot.
    pseudo: Vec<f64>,
    bucket_of: Vec<u32>,
    next: Vec<u32>,
}

impl AngleIndex {
    /// Builds the index of `mapped` (two values per member) with the scan's inverse lengths.
    pub(crate) fn build(&mut self, mapped: &[f64], inverse_norms: &[f64]) {
        self.members.clear();
        self.vectors.clear();
        self.inverses.clear();
        self.bucket_start.clear();
        self.zero_members.clear();
        self.pseudo.clear();
        self.bucket_of.clear();
        let n = inverse_norms.len();
        self.len = n;
        self.prefix = PREFIX.min(n);
        self.usable = n < u32::MAX as usize && mapped.len() == 2 * n;
        if !self.usable {
            return;
        }
        let blocks = (n - self.prefix).div_ceil(BLOCK);
        self.zero_members.resize(blocks, 0);
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        for (j, (member, &inverse)) in mapped.chunks_exact(2).zip(inverse_norms).enumerate() {
            let (x, y) = (member[0], member[1]);
            let bounded =
                x.is_finite() && y.is_finite() && (inverse == 0.0 || norm_in_range(x * x + y * y));
            if !bounded {
                self.usable = false;
                return;
            }
            if j < self.prefix {
                continue;
            }
            if inverse == 0.0 {
                let offset = j - self.prefix;
                self.zero_members[offset / BLOCK] |= 1 << (offset % BLOCK);
                self.pseudo.push(f64::NAN);
            } else {
                let q = pseudo_angle(x, y);
                lowest = lowest.min(q);
                highest = highest.max(q);
                self.pseudo.push(q);
            }
        }
        self.lowest = lowest;
        self.highest = highest;
        let span = highest - lowest;
        self.bucket_scale = if span > 0.0 {
            BUCKETS as f64 / span
        } else {
            0.0
        };
        let slots = blocks * BUCKETS;
        self.bucket_start.resize(slots + 1, 0);
        let mut k = 0;
        for (offset, &q) in self.pseudo.iter().enumerate() {
            // NaN (a zero member) compares false and is marked with u32::MAX.
            if q >= lowest {
                let slot = (offset / BLOCK) * BUCKETS + self.bucket(q);
                self.bucket_of.push(slot as u32);
                self.bucket_start[slot + 1] += 1;
                k += 1;
            } else {
                self.bucket_of.push(u32::MAX);
            }
        }
        for slot in 0..slots {
            self.bucket_start[slot + 1] += self.bucket_start[slot];
        }
        // A counting sort, stable: index order within a bucket.
        self.members.resize(k, 0);
        self.vectors.resize(k, [0.0; 2]);
        self.inverses.resize(k, 0.0);
        self.next.clear();
        self.next.extend_from_slice(&self.bucket_start[..slots]);
        for (offset, &slot) in self.bucket_of.iter().enumerate() {
            if slot != u32::MAX {
                let j = self.prefix + offset;
                let next = &mut self.next[slot as usize];
                let position = *next as usize;
                *next += 1;
                self.members[position] = j as u32;
                self.vectors[position] = [mapped[2 * j], mapped[2 * j + 1]];
                self.inverses[position] = inverse_norms[j];
            }
        }
    }

    /// The bucket of pseudo-angle `q` (`q >= lowest`) within a block; monotone in `q`.
    #[inline]
    fn bucket(&self, q: f64) -> usize {
        (((q - self.lowest) * self.bucket_scale) as usize).min(BUCKETS - 1)
    }

    /// The buckets (first and last, in every block) that meet the arc of half-width
    /// `acos(v) + DELTA` about the unit direction `(ux, uy)` (`v >= 0`), in at most three
    /// pieces (the arc and its images across the pseudo-angle's wrap); returns the number of
    /// pieces written. The arc's ends are the direction rotated by the cosine and sine of that
    /// angle, from `cos(acos v) = v` and `sin(acos v) = sqrt((1 - v)(1 + v))`.
    #[inline(always)]
    fn arc_buckets(&self, [ux, uy]: [f64; 2], v: f64, pieces: &mut [(usize, usize); 3]) -> usize {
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
        let mut count = 0;
        for shift in [0.0, -4.0, 4.0] {
            let (low, high) = (start + shift, end + shift);
            if high >= self.lowest && low <= self.highest {
                pieces[count] = (
                    self.bucket(low.max(self.lowest)),
                    self.bucket(high.min(self.highest)),
                );
                count += 1;
            }
        }
        count
    }

    /// Definition 16 for `particle` over the members `mapped` / `inverse_norms` (those the
    /// index was built from): the same choice and the same draws as the scan. `None` when the
    /// index cannot answer (the caller then scans).
    ///
    /// After the prefix, block by block in index order: with `v` the running best when the
    /// block is reached, the block's members of computed cosine `>= v` lie in the arc of `v`
    /// (its buckets), those are marked and the scan's steps replayed over them in index order
    /// (any other member is below the running best when the scan reaches it and changes
    /// nothing); as the running best rises the arc narrows. A block is scanned whole when `v <
    /// 0` or its arc holds many members.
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
        let member_cosine = |j: usize| {
            cosine(
                point,
                particle_inverse_norm,
                &mapped[2 * j..2 * j + 2],
                inverse_norms[j],
            )
        };
        // The prefix: its cosines first (a loop without branches), then the scan's steps.
        let prefix = self.prefix;
        let mut cosines = [0.0; MAX_PREFIX];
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
        let mut block_cosines = [0.0; BLOCK];
        for (block, &zeros) in self.zero_members.iter().enumerate() {
            let start = prefix + block * BLOCK;
            let end = (start + BLOCK).min(n);
            let v = state.cosine;
            if v < 0.0 {
                for j in start..end {
                    state.step(j, member_cosine(j), rng);
                }
                continue;
            }
            if v != arc_of {
                count = self.arc_buckets(direction, v, &mut pieces);
                arc_of = v;
            }
            let base = block * BUCKETS;
            let mut marks = 0u64;
            for &(first, last) in &pieces[..count] {
                let range = self.bucket_start[base + first] as usize
                    ..self.bucket_start[base + last + 1] as usize;
                for ((&j, member), &inverse) in self.members[range.clone()]
                    .iter()
                    .zip(&self.vectors[range.clone()])
                    .zip(&self.inverses[range])
                {
                    let c = cosine(point, particle_inverse_norm, member, inverse);
                    if c >= v {
                        let offset = j as usize - start;
                        marks |= 1 << offset;
                        block_cosines[offset] = c;
                    }
                }
            }
            let mut bits = zeros;
            while bits != 0 {
                let offset = bits.trailing_zeros() as usize;
                let c = member_cosine(start + offset);
                if c >= v {
                    marks |= 1 << offset;
                    block_cosines[offset] = c;
                }
                bits &= bits - 1;
            }
            while marks != 0 {
                let offset = marks.trailing_zeros() as usize;
                state.step(start + offset, block_cosines[offset], rng);
                marks &= marks - 1;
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
