//! A sub-linear form of the leader scan of Definition 16 for two objectives, with the scan's
//! exact results and random draws.
//!
//! The scan ([`crate::bbcmopso::reference::leader::closest_by_angle`]) walks the members in index order,
//! keeping the largest cosine so far; a member whose cosine *equals* the running best is a tie
//! and costs one draw `random_range(0..ties)`. Its random stream therefore depends not only on
//! the ties of the final best cosine but on every tie of a running best that a later member
//! beats. What the scan does after its first `P` members depends only on the members whose
//! computed cosine is at least the running best `v` after those `P` (the running best never
//! falls, so any other member is below it when it is reached and changes nothing). Hence:
//!
//! - the first `P` members are scanned ([`prefix_len`], `P` about `sqrt(8 N)`, at most 64);
//! - every member of computed cosine `>= v` lies within the angle `acos(v) + DELTA` of the
//!   particle (`DELTA` bounds the rounding of the computed cosine, below); the members are
//!   grouped by *pseudo-angle* (a monotone, algebraic stand-in for the polar angle, no `atan2`)
//!   into buckets once per iteration (a counting sort, `O(N)`), and the arc's two ends are the
//!   particle's direction rotated by `+-(acos(v) + DELTA)`, computed with one square root from
//!   `v` (no `acos`), so the candidates are a few ranges of buckets;
//! - the candidates' cosines are computed as the scan computes them, those `>= v` (after the
//!   prefix) are marked in a bit set, and the scan is replayed over the marked members in
//!   index order, from the prefix's state.
//!
//! The same comparisons and the same draws, in the same order, as the scan, hence the same
//! choice and the same random stream (checked by proptest against the scan, ties, copies,
//! zero vectors and the wrap of the pseudo-angle included). Where a bound would not hold
//! (non-finite values, lengths outside `[1e-75, 1e75]`, a particle of another length) the
//! caller scans; where the prefix's best is below 0 or the arc holds more than half of the
//! members, the scan goes on from the prefix with its state (the result is the same either
//! way).

use rand::Rng;

#[cfg(test)]
use super::running_scan::COSINE_ERROR;
use super::running_scan::{MAX_PREFIX, Running, norm_in_range, prefix_len, with_marks};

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

/// The members of one reserve set (two objectives) grouped by pseudo-angle.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct AngleIndex {
    /// Whether every member satisfies the bounds (finite, a length in range or exactly a zero
    /// inverse length); otherwise the scan is used.
    usable: bool,
    /// Number of members, and the number scanned first ([`prefix_len`]).
    len: usize,
    prefix: usize,
    /// The members after the prefix of nonzero length by bucket of pseudo-angle (index order
    /// within a bucket), with their mapped vectors and inverse lengths in the same order, and
    /// the first position of each bucket (one more entry at the end).
    members: Vec<u32>,
    vectors: Vec<[f64; 2]>,
    inverses: Vec<f64>,
    bucket_start: Vec<u32>,
    /// Members after the prefix whose inverse length is 0: their cosine is `+-0` to every
    /// particle.
    zero_members: Vec<u32>,
    /// The bucketed members' pseudo-angles lie in `[lowest, highest]`, split into buckets of
    /// `1 / bucket_scale`.
    lowest: f64,
    highest: f64,
    bucket_scale: f64,
    /// Scratch: each bucketed member's pseudo-angle, then its bucket; the next free position
    /// of each bucket.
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
        self.prefix = prefix_len(n);
        self.usable = n < u32::MAX as usize && mapped.len() == 2 * n;
        if !self.usable {
            return;
        }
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
                self.zero_members.push(j as u32);
                self.pseudo.push(f64::NAN);
            } else {
                let q = pseudo_angle(x, y);
                lowest = lowest.min(q);
                highest = highest.max(q);
                self.pseudo.push(q);
            }
        }
        let k = self.pseudo.len() - self.zero_members.len();
        self.lowest = lowest;
        self.highest = highest;
        let span = highest - lowest;
        self.bucket_scale = if k > 0 && span > 0.0 {
            k as f64 / span
        } else {
            0.0
        };
        let buckets = k.max(1);
        self.bucket_start.resize(buckets + 1, 0);
        for &q in &self.pseudo {
            // NaN (a zero member) compares false and is marked with u32::MAX.
            if q >= lowest {
                let b = self.bucket(q);
                self.bucket_of.push(b as u32);
                self.bucket_start[b + 1] += 1;
            } else {
                self.bucket_of.push(u32::MAX);
            }
        }
        for b in 0..buckets {
            self.bucket_start[b + 1] += self.bucket_start[b];
        }
        // A counting sort, stable: index order within a bucket.
        self.members.resize(k, 0);
        self.vectors.resize(k, [0.0; 2]);
        self.inverses.resize(k, 0.0);
        self.next.clear();
        self.next.extend_from_slice(&self.bucket_start[..buckets]);
        for (offset, &b) in self.bucket_of.iter().enumerate() {
            if b != u32::MAX {
                let j = self.prefix + offset;
                let slot = &mut self.next[b as usize];
                let position = *slot as usize;
                *slot += 1;
                self.members[position] = j as u32;
                self.vectors[position] = [mapped[2 * j], mapped[2 * j + 1]];
                self.inverses[position] = inverse_norms[j];
            }
        }
    }

    /// The bucket of pseudo-angle `q` (`q >= lowest`); monotone in `q`.
    #[inline]
    fn bucket(&self, q: f64) -> usize {
        let last = self.bucket_start.len().saturating_sub(2);
        (((q - self.lowest) * self.bucket_scale) as usize).min(last)
    }

    /// The positions of `members` whose bucket meets `[low, high]` in pseudo-angle.
    fn positions(&self, low: f64, high: f64) -> std::ops::Range<usize> {
        if self.members.is_empty() || high < self.lowest || low > self.highest {
            return 0..0;
        }
        let first = self.bucket(low.max(self.lowest));
        let last = self.bucket(high.min(self.highest));
        self.bucket_start[first] as usize..self.bucket_start[last + 1] as usize
    }

    /// The positions of the bucketed members within the arc of half-width `acos(v) + DELTA`
    /// about the unit direction `(ux, uy)` (three ranges: the arc and its images across the
    /// pseudo-angle's wrap). The arc's ends are the direction rotated by the cosine and sine of
    /// that angle, from `cos(acos v) = v` and `sin(acos v) = sqrt((1 - v)(1 + v))`.
    #[inline(always)]
    fn arc_ranges(&self, [ux, uy]: [f64; 2], v: f64) -> [std::ops::Range<usize>; 3] {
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
        [
            self.positions(start, end),
            self.positions(start - 4.0, end - 4.0),
            self.positions(start + 4.0, end + 4.0),
        ]
    }

    /// Definition 16 for `particle` over the members `mapped` / `inverse_norms` (those the
    /// index was built from): the same choice and the same draws as the scan. `None` when the
    /// index cannot answer (the caller then scans).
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
        if prefix == n {
            return Some(Some(state.best));
        }
        let v = state.cosine;
        let scan_rest = |mut state: Running, rng: &mut R| {
            for j in prefix..n {
                state.step(j, member_cosine(j), rng);
            }
            Some(Some(state.best))
        };
        if v < 0.0 {
            return scan_rest(state, rng);
        }
        let ranges = self.arc_ranges([p0 * particle_inverse_norm, p1 * particle_inverse_norm], v);
        let candidates: usize = ranges.iter().map(|r| r.len()).sum();
        if 2 * candidates > n {
            return scan_rest(state, rng);
        }
        with_marks(n, |marks| {
            for range in ranges {
                for ((&j, member), &inverse) in self.members[range.clone()]
                    .iter()
                    .zip(&self.vectors[range.clone()])
                    .zip(&self.inverses[range])
                {
                    if cosine(point, particle_inverse_norm, member, inverse) >= v {
                        marks[j as usize / 64] |= 1 << (j % 64);
                    }
                }
            }
            state.replay(marks, &self.zero_members, v, member_cosine, rng);
        });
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
