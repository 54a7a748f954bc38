//! A sub-linear form of the leader scan of Definition 16 for two objectives, with the scan's
//! exact results and random draws.
//!
//! The scan ([`super::leader::AngleCandidates::closest`]) walks the members in index order,
//! keeping the largest cosine so far; a member whose cosine *equals* the running best is a tie
//! and costs one draw `random_range(0..ties)`. Its random stream therefore depends not only on
//! the ties of the final best cosine but on every tie of a running best (a record) that a later
//! member beats. Those "events" (records and ties with the record, in index order) are all the
//! scan ever acts on, and they can be found without looking at every member:
//!
//! - the members' directions are sorted by angle once per iteration (`atan2`), with the angles
//!   repeated `+ 2 pi` so that an arc of the circle is one range of positions, and range
//!   minima (per block of 32 positions, and a sparse table over the blocks) give the smallest
//!   member index over any range;
//! - with the running best `v` after the event at index `cur`, the next event is the smallest
//!   index `> cur` among the members whose computed cosine is `>= v`. Every such member lies
//!   within the angle `acos(v - E)` of the particle, `E` a rigorous bound on the rounding of the
//!   computed cosine, and every member within `acos(v + E)` has a computed cosine `> v`
//!   (so an index `> cur`, since no member before `cur` beats `v`). The members of the thin
//!   band between the two angles get their cosine computed exactly as the scan does; the inner
//!   arc needs only its smallest index (the range minima).
//!
//! The first `PREFIX` members are scanned (a prefix's many records are cheaper to scan than
//! to search). Each later event costs four bucketed searches and one `acos`; with members in no
//! particular angular order there are about `ln(N / PREFIX)` of them (the records of a random
//! sequence). The same
//! comparisons and the same draws, in the same order, as the scan, hence the same choice and
//! the same random stream (checked by proptest, ties and copies included). Where a bound would
//! not hold (non-finite values, lengths outside `[1e-75, 1e75]`, a particle of another length,
//! more than `ZERO_LIMIT` zero vectors) or a band is unusually full, the plain scan runs
//! instead (from where the search got to, with
//! its state: the result is the same either way).

use rand::Rng;

use crate::sorting::total_order_key;
use std::f64::consts::{PI, TAU};

/// A bound on `|computed cosine - exact cosine|` for vectors whose lengths lie in
/// [`MIN_NORM_SQUARED`, `MAX_NORM_SQUARED`]: the dot product of two terms has an absolute
/// error of at most `2 u |a| |b|`, each inverse length a relative error of at most `4 u`, the
/// two products `2 u`, so about `12 u` with `u = 2^-53`; `2^-44 = 512 u` leaves a wide margin.
#[cfg(test)]
const COSINE_ERROR: f64 = 5.684_341_886_080_802e-14; // 2^-44

/// A bound on how far the angle of a member whose cosine lies within [`COSINE_ERROR`] of `v`
/// can be from `acos(v)`, plus the error of the computed angles. For `x < y` in `[-1, 1]`,
/// `acos(x) - acos(y) <= acos(1 - (y - x)) = 2 asin(sqrt((y - x) / 2)) <= (pi / sqrt 2)
/// sqrt(y - x)`, which for `y - x = COSINE_ERROR` is `5.3e-7`; the computed angles (`atan2`,
/// `acos`, one addition of `2 pi`, one subtraction) are each within `1e-15`.
const ANGLE_MARGIN: f64 = 6e-7;

/// Squared lengths outside this range fall back to the scan: products and sums then neither
/// overflow nor lose precision to underflow (whose absolute error, at most `1e-308`, is then
/// negligible against `COSINE_ERROR`).
const MIN_NORM_SQUARED: f64 = 1e-150;
const MAX_NORM_SQUARED: f64 = 1e150;

/// Members scanned before the search takes over.
const PREFIX: usize = 16;

/// Block size of the range minima.
const BLOCK: usize = 32;

/// More members of zero length than this (they are checked at every record) are left to the
/// scan.
const ZERO_LIMIT: usize = 4;

/// A band holding more members than this (many members at the same angle from the particle)
/// is left to the scan.
const BAND_LIMIT: usize = 8;

/// The members of one reserve set (two objectives) sorted by angle.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct AngleIndex {
    /// Whether every member satisfies the bounds (finite, a length in range or exactly a zero
    /// inverse length); otherwise the scan is used.
    usable: bool,
    /// Sorted angles of the members of nonzero length, then the same angles `+ 2 pi`.
    angles: Vec<f64>,
    /// The member at each position of `angles`.
    members: Vec<u32>,
    /// Range minima of the member indices over positions, by blocks of [`BLOCK`]: the minimum
    /// from each position to the end of its block and from its block's start to it, and a
    /// sparse table over the blocks' minima (level `l` at offset `l * blocks`, the minimum of
    /// blocks `b .. b + 2^l`).
    to_block_end: Vec<u32>,
    from_block_start: Vec<u32>,
    block_table: Vec<u32>,
    /// Members whose inverse length is 0: their cosine is `+-0` to every particle.
    zero_members: Vec<u32>,
    /// Buckets over the first half's angles (`lowest` to its largest, `bucket_scale` buckets
    /// per radian): the first position of each bucket, a starting point for the searches.
    bucket_start: Vec<u32>,
    lowest: f64,
    highest: f64,
    bucket_scale: f64,
    /// Scratch: (angle key, member) while sorting.
    keyed: Vec<(u64, u32)>,
}

/// The scan's running state after some prefix of the members: the running best member, its
/// cosine and the number of members tied with it so far.
#[derive(Debug, Clone, Copy)]
struct Running {
    best: usize,
    cosine: f64,
    ties: u32,
}

/// A member's cosine exactly as the scan computes it for two objectives.
#[inline]
fn cosine(particle: [f64; 2], particle_inverse_norm: f64, member: &[f64], inverse: f64) -> f64 {
    let mut dot = -0.0;
    dot += particle[0] * member[0];
    dot += particle[1] * member[1];
    (dot * particle_inverse_norm * inverse).clamp(-1.0, 1.0)
}

fn norm_in_range(squared: f64) -> bool {
    (MIN_NORM_SQUARED..=MAX_NORM_SQUARED).contains(&squared)
}

impl AngleIndex {
    /// Builds the index of `mapped` (two values per member) with the scan's inverse lengths.
    pub(crate) fn build(&mut self, mapped: &[f64], inverse_norms: &[f64]) {
        self.angles.clear();
        self.members.clear();
        self.to_block_end.clear();
        self.from_block_start.clear();
        self.block_table.clear();
        self.zero_members.clear();
        self.bucket_start.clear();
        self.keyed.clear();
        self.usable = inverse_norms.len() < u32::MAX as usize;
        for (j, (member, &inverse)) in mapped.chunks_exact(2).zip(inverse_norms).enumerate() {
            let (x, y) = (member[0], member[1]);
            if !(x.is_finite() && y.is_finite()) {
                self.usable = false;
                return;
            }
            if inverse == 0.0 {
                self.zero_members.push(j as u32);
            } else if norm_in_range(x * x + y * y) {
                self.keyed.push((total_order_key(y.atan2(x)), j as u32));
            } else {
                self.usable = false;
                return;
            }
        }
        self.keyed.sort_unstable();
        let k = self.keyed.len();
        let angle = |key: u64| {
            f64::from_bits(if key >> 63 == 1 {
                key & !(1 << 63)
            } else {
                !key
            })
        };
        self.angles
            .extend(self.keyed.iter().map(|&(key, _)| angle(key)));
        self.angles
            .extend(self.keyed.iter().map(|&(key, _)| angle(key) + TAU));
        self.members.extend(self.keyed.iter().map(|&(_, j)| j));
        self.members.extend(self.keyed.iter().map(|&(_, j)| j));
        let len = 2 * k;
        if len == 0 {
            return;
        }
        if self.zero_members.len() > ZERO_LIMIT {
            self.usable = false;
            return;
        }
        for block in self.members.chunks(BLOCK) {
            let mut running = u32::MAX;
            self.from_block_start.extend(block.iter().map(|&j| {
                running = running.min(j);
                running
            }));
            let start = self.to_block_end.len();
            self.to_block_end.extend_from_slice(block);
            let tail = &mut self.to_block_end[start..];
            for p in (0..tail.len().saturating_sub(1)).rev() {
                tail[p] = tail[p].min(tail[p + 1]);
            }
        }
        let blocks = len.div_ceil(BLOCK);
        self.block_table
            .extend((0..blocks).map(|b| self.to_block_end[b * BLOCK]));
        let mut width = 1;
        while 2 * width <= blocks {
            let previous = self.block_table.len() - blocks;
            for b in 0..blocks {
                let value = if b + 2 * width <= blocks {
                    self.block_table[previous + b].min(self.block_table[previous + b + width])
                } else {
                    u32::MAX
                };
                self.block_table.push(value);
            }
            width *= 2;
        }
        self.lowest = self.angles[0];
        self.highest = self.angles[k - 1];
        let span = self.highest - self.lowest;
        self.bucket_scale = if span > 0.0 { k as f64 / span } else { 0.0 };
        let mut p = 0;
        for b in 0..k {
            let start = self.lowest + b as f64 / self.bucket_scale.max(f64::MIN_POSITIVE);
            while p < k && self.angles[p] < start {
                p += 1;
            }
            self.bucket_start.push(p as u32);
        }
    }

    /// A position near the first position of `angles` whose angle is `>= a` (exact after
    /// the local walk of the callers).
    fn hint(&self, a: f64) -> usize {
        let k = self.angles.len() / 2;
        let first_half = |a: f64| {
            if a <= self.lowest {
                0
            } else if a > self.highest {
                k
            } else {
                let bucket = ((a - self.lowest) * self.bucket_scale) as usize;
                self.bucket_start[bucket.min(k - 1)] as usize
            }
        };
        if a <= self.highest {
            first_half(a)
        } else {
            k + first_half(a - TAU)
        }
    }

    /// Number of positions whose angle is `< a` (`strict`) or `<= a`.
    fn count_below(&self, a: f64, strict: bool) -> usize {
        let below = |x: f64| if strict { x < a } else { x <= a };
        let len = self.angles.len();
        let mut p = self.hint(a).min(len);
        while p > 0 && !below(self.angles[p - 1]) {
            p -= 1;
        }
        while p < len && below(self.angles[p]) {
            p += 1;
        }
        p
    }

    /// Positions of `angles` whose angle lies in `[a, b]` on the circle (`b - a < 2 pi`, `a`
    /// within `3 pi` of the origin): one range of the doubled array, and the multiple of
    /// `2 pi` added to `a` and `b` to find it. `None` for an arc of `2 pi` or more.
    fn positions(&self, a: f64, b: f64) -> Option<(usize, usize, f64)> {
        if b - a >= TAU {
            return None;
        }
        let shift = if a < -PI {
            TAU
        } else if a >= PI {
            -TAU
        } else {
            0.0
        };
        let low = self.count_below(a + shift, true);
        let high = self.count_below(b + shift, false);
        Some((low, high.max(low), shift))
    }

    /// The smallest member index over the positions `low..high` (non-empty).
    fn smallest_in(&self, low: usize, high: usize) -> usize {
        let (first, last) = (low / BLOCK, (high - 1) / BLOCK);
        if first == last {
            return self.members[low..high]
                .iter()
                .copied()
                .min()
                .unwrap_or(u32::MAX) as usize;
        }
        let mut smallest = self.to_block_end[low].min(self.from_block_start[high - 1]);
        if last > first + 1 {
            let blocks = self.angles.len().div_ceil(BLOCK);
            let (from, to) = (first + 1, last);
            let level = (usize::BITS - 1 - (to - from).leading_zeros()) as usize;
            smallest = smallest
                .min(self.block_table[level * blocks + from])
                .min(self.block_table[level * blocks + to - (1 << level)]);
        }
        smallest as usize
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
        if !(self.usable && p0.is_finite() && p1.is_finite() && norm_in_range(p0 * p0 + p1 * p1)) {
            return None;
        }
        if inverse_norms.is_empty() {
            return Some(None);
        }
        let point = [p0, p1];
        // The scan's inverse length of the particle (the same expression).
        let particle_inverse_norm = super::leader::inverse_norm(particle);
        let theta = p1.atan2(p0);
        let member_cosine = |j: usize| {
            cosine(
                point,
                particle_inverse_norm,
                &mapped[2 * j..2 * j + 2],
                inverse_norms[j],
            )
        };
        // The first members are scanned (the records of a prefix are many and cheap to scan;
        // the search takes over with a high running best, so few records are left).
        let n = inverse_norms.len();
        let prefix = PREFIX.min(n);
        let mut state = Running {
            best: 0,
            cosine: member_cosine(0),
            ties: 1,
        };
        let mut cur = prefix - 1;
        if prefix > 1 {
            state = self.scan_range(
                point,
                particle_inverse_norm,
                mapped,
                inverse_norms,
                1..prefix,
                state,
                rng,
            );
        }
        if prefix == n {
            return Some(Some(state.best));
        }
        let mut band = [(0usize, 0.0f64); BAND_LIMIT + ZERO_LIMIT];
        let mut band_len;
        let mut strict_first: Option<usize>;
        'records: loop {
            // Angles within which computed cosines may reach the running best, and within
            // which they exceed it.
            let angle = state.cosine.acos();
            let outer = angle + ANGLE_MARGIN;
            let inner = angle - ANGLE_MARGIN;
            strict_first = None;
            let Some((low, high, shift)) = self.positions(theta - outer, theta + outer) else {
                return Some(Some(self.scan_from(
                    point,
                    particle_inverse_norm,
                    mapped,
                    inverse_norms,
                    cur + 1,
                    state,
                    rng,
                )));
            };
            let mut ranges = [(low, high), (high, high)];
            if inner > 0.0 {
                let left = self
                    .count_below(theta - inner + shift, true)
                    .clamp(low, high);
                let right = self
                    .count_below(theta + inner + shift, false)
                    .clamp(left, high);
                ranges = [(low, left), (right, high)];
                if right > left {
                    strict_first = Some(self.smallest_in(left, right));
                }
            }
            let in_band: usize = ranges.iter().map(|&(low, high)| high - low).sum();
            if in_band > BAND_LIMIT {
                return Some(Some(self.scan_from(
                    point,
                    particle_inverse_norm,
                    mapped,
                    inverse_norms,
                    cur + 1,
                    state,
                    rng,
                )));
            }
            band_len = 0;
            for &(low, high) in &ranges {
                for &j in &self.members[low..high] {
                    let j = j as usize;
                    if j > cur {
                        band[band_len] = (j, member_cosine(j));
                        band_len += 1;
                    }
                }
            }
            for &j in &self.zero_members {
                let j = j as usize;
                if j > cur {
                    band[band_len] = (j, member_cosine(j));
                    band_len += 1;
                }
            }
            let band = &band[..band_len];
            // The events at this running best, in index order, until a record replaces it.
            loop {
                let v = state.cosine;
                let from_band = band
                    .iter()
                    .filter(|&&(j, c)| j > cur && c >= v)
                    .map(|&(j, _)| j)
                    .min();
                let next = match (from_band, strict_first) {
                    (Some(a), Some(b)) => a.min(b),
                    (a, b) => match a.or(b) {
                        Some(j) => j,
                        None => return Some(Some(state.best)),
                    },
                };
                let c = member_cosine(next);
                if c > v {
                    state = Running {
                        best: next,
                        cosine: c,
                        ties: 1,
                    };
                    cur = next;
                    continue 'records;
                } else if c == v {
                    state.ties += 1;
                    if rng.random_range(0..state.ties) == 0 {
                        state.best = next;
                    }
                    cur = next;
                } else {
                    // Cannot happen within the bounds; the scan settles it if it does.
                    return Some(Some(self.scan_from(
                        point,
                        particle_inverse_norm,
                        mapped,
                        inverse_norms,
                        cur + 1,
                        state,
                        rng,
                    )));
                }
            }
        }
    }

    /// The scan from member `start` on, given its state after the members before `start`.
    #[allow(clippy::too_many_arguments)]
    fn scan_from<R: Rng + ?Sized>(
        &self,
        point: [f64; 2],
        particle_inverse_norm: f64,
        mapped: &[f64],
        inverse_norms: &[f64],
        start: usize,
        state: Running,
        rng: &mut R,
    ) -> usize {
        let range = start..inverse_norms.len();
        self.scan_range(
            point,
            particle_inverse_norm,
            mapped,
            inverse_norms,
            range,
            state,
            rng,
        )
        .best
    }

    /// The scan over the members `range`, given its state after the members before it.
    #[allow(clippy::too_many_arguments)]
    fn scan_range<R: Rng + ?Sized>(
        &self,
        point: [f64; 2],
        particle_inverse_norm: f64,
        mapped: &[f64],
        inverse_norms: &[f64],
        range: std::ops::Range<usize>,
        mut state: Running,
        rng: &mut R,
    ) -> Running {
        for j in range {
            let c = cosine(
                point,
                particle_inverse_norm,
                &mapped[2 * j..2 * j + 2],
                inverse_norms[j],
            );
            if c > state.cosine {
                state = Running {
                    best: j,
                    cosine: c,
                    ties: 1,
                };
            } else if c == state.cosine {
                state.ties += 1;
                if rng.random_range(0..state.ties) == 0 {
                    state.best = j;
                }
            }
        }
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The angle margin covers the cosine error through `(pi / sqrt 2) sqrt(E)`, with room for
    /// the computed angles' own errors.
    #[test]
    fn angle_margin_covers_the_cosine_error() {
        let bound = PI / 2f64.sqrt() * COSINE_ERROR.sqrt();
        assert!(ANGLE_MARGIN >= bound + 1e-12, "{bound}");
        // The bound itself: acos(1 - E) is the largest change of acos over an interval of E.
        assert!((1.0 - COSINE_ERROR).acos() <= bound);
        assert!((-1.0 + COSINE_ERROR).acos() >= PI - bound);
    }
}
