//! The leader scan of Definition 16 for three or six objectives with blocks of members skipped
//! by a rigorous bound on their cosines, with the scan's exact results and random draws.
//!
//! As in [`super::angle_index`]: after the scan of the first `P` members, with running best
//! `v`, only the members of computed cosine `>= v` can change the scan's state (the running
//! best never falls), and those are replayed in index order. Here they are found without an
//! angular order:
//!
//! - once per iteration the later members are grouped into blocks of nearby directions (a
//!   median split of their unit vectors along the coordinate of largest spread, down to blocks
//!   of [`BLOCK`]); each block keeps a cone: a centre `c` (the sum of its unit vectors) and the
//!   smallest computed cosine `cos r` of a member to it;
//! - by the triangle inequality on the sphere, a member's angle to the particle is at least
//!   `angle(p, c) - r`; with the computed angles `acos(ct)`, `acos(cos r)` and `DELTA` for the
//!   rounding of both cosines, the exact cosine of every member is at most
//!   `cos(acos(ct) - acos(cos r) - DELTA)` (or 1 when that angle is not positive), computed
//!   with square roots only; a block whose bound plus [`MARGIN`] is below `v` holds no member
//!   of computed cosine `>= v` (ties included), so it is skipped;
//! - the other blocks' cosines are computed as the scan computes them; those `>= v` are marked
//!   in a bit set, kept by member index, and replayed in index order from the prefix's state.
//!
//! The members are stored by columns (the prefix's, and each block's), so that the cosines of
//! four members are computed at once, each with the scan's operations in the scan's order, and
//! the search is compiled for AVX2 where the processor has it (chosen at run time): the same
//! bits on every processor.
//!
//! The same comparisons and draws in the same order as the scan (proptest against it, with
//! ties, copies and zero vectors). Non-finite values or lengths outside `[1e-75, 1e75]` leave
//! the set to the scan.

use std::cell::Cell;

use rand::Rng;

use super::running_scan::{COSINE_ERROR, MAX_PREFIX, Marks, Running, norm_in_range, prefix_len};
use crate::bbcmopso::reference::leader::inverse_norm;

/// Members per block (measured on the plan: 8, 16 and 32).
const BLOCK: usize = 32;
// A block's members are marked from a `u64` of bits.
const _: () = assert!(BLOCK < 64);

/// The angle taken off a block's computed angular distance: each of the two computed cosines
/// (particle to centre, centre to member) is within [`COSINE_ERROR`] of the exact one, which
/// moves its `acos` by at most `(pi / sqrt 2) sqrt(COSINE_ERROR) = 5.3e-7` (see
/// `angle_search`); `2e-6` covers both with room for the bound's own rounding.
const DELTA: f64 = 2e-6;

/// The margin added to a block's computed bound: the computed cosine exceeds the exact one by
/// at most [`COSINE_ERROR`]; the bound `ct cos R + st sin R` is within `1e-15` of
/// `cos(acos(ct) - R)` (a few roundings of values below 1); `1e-12` covers it widely.
const MARGIN: f64 = COSINE_ERROR + 1e-12;

/// The members of one reserve set (`m >= 3` objectives) in blocks of nearby directions.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ConeIndex {
    /// Whether every member satisfies the bounds; otherwise the scan is used.
    usable: bool,
    /// Number of objectives, members and scanned prefix.
    m: usize,
    len: usize,
    prefix: usize,
    /// The members after the prefix of nonzero length in block order, and per block their
    /// mapped vectors by columns (block `b`'s column `k` at `b m + k`: objective `k` of its
    /// [`BLOCK`] members) and their inverse lengths, a last partial block padded with zeros.
    members: Vec<u32>,
    lanes: Vec<[f64; BLOCK]>,
    lane_inverses: Vec<[f64; BLOCK]>,
    /// The prefix's mapped vectors by columns (`m` of them), then its inverse lengths, padded
    /// with zeros to [`MAX_PREFIX`].
    prefix_lanes: Vec<[f64; MAX_PREFIX]>,
    /// Per block: the centre (`m` values), its inverse length, and `cos R`, `sin R` for the
    /// cone's widened angle `R = acos(cos r) + DELTA` (`cos R = -inf` for a block that always
    /// passes).
    centres: Vec<f64>,
    cones: Vec<[f64; 3]>,
    /// Members after the prefix whose inverse length is 0.
    zero_members: Vec<u32>,
    /// Scratch: unit vectors of the blocked members (by member order), and the order.
    units: Vec<f64>,
    order: Vec<u32>,
}

impl ConeIndex {
    /// Builds the index of `mapped` (`m` values per member) with the scan's inverse lengths.
    pub(crate) fn build(&mut self, mapped: &[f64], inverse_norms: &[f64], m: usize) {
        self.members.clear();
        self.lanes.clear();
        self.lane_inverses.clear();
        self.prefix_lanes.clear();
        self.centres.clear();
        self.cones.clear();
        self.zero_members.clear();
        self.units.clear();
        self.order.clear();
        let n = inverse_norms.len();
        self.m = m;
        self.len = n;
        self.prefix = prefix_len(n);
        self.usable = m > 0 && n < u32::MAX as usize && mapped.len() == m * n;
        if !self.usable {
            return;
        }
        for (j, (member, &inverse)) in mapped.chunks_exact(m).zip(inverse_norms).enumerate() {
            let squared: f64 = member.iter().map(|x| x * x).sum();
            let bounded =
                member.iter().all(|x| x.is_finite()) && (inverse == 0.0 || norm_in_range(squared));
            if !bounded {
                self.usable = false;
                return;
            }
            if j < self.prefix {
                continue;
            }
            if inverse == 0.0 {
                self.zero_members.push(j as u32);
            } else {
                self.order.push(j as u32);
                self.units.extend(member.iter().map(|x| x * inverse));
            }
        }
        self.fill_prefix_lanes(mapped, inverse_norms);
        // Unit vectors by position in `order` (their rows in `units`), split by medians.
        let mut rows: Vec<u32> = (0..self.order.len() as u32).collect();
        let mut keys = Vec::with_capacity(rows.len());
        split(&mut rows, &self.units, m, &mut keys);
        let (cos_delta, sin_delta) = (DELTA.cos(), DELTA.sin());
        let mut centre = vec![0.0; m];
        for block in rows.chunks(BLOCK) {
            centre.fill(0.0);
            for &row in block {
                let row = row as usize;
                for (c, &u) in centre.iter_mut().zip(&self.units[row * m..(row + 1) * m]) {
                    *c += u;
                }
            }
            let squared: f64 = centre.iter().map(|x| x * x).sum();
            let centre_inverse = inverse_norm(&centre);
            let mut cos_r = f64::INFINITY;
            for &row in block {
                let j = self.order[row as usize] as usize;
                let member = &mapped[j * m..(j + 1) * m];
                let mut dot = -0.0;
                for (&c, &x) in centre.iter().zip(member) {
                    dot += c * x;
                }
                cos_r = cos_r.min((dot * centre_inverse * inverse_norms[j]).clamp(-1.0, 1.0));
                self.members.push(j as u32);
            }
            self.push_lanes(block, mapped, inverse_norms);
            let sin_r = ((1.0 - cos_r) * (1.0 + cos_r)).sqrt();
            let (cos_wide, sin_wide) = (
                cos_r * cos_delta - sin_r * sin_delta,
                sin_r * cos_delta + cos_r * sin_delta,
            );
            self.centres.extend_from_slice(&centre);
            // A centre of no length in range, or a cone wider than pi: always scanned.
            if norm_in_range(squared) && sin_wide >= 0.0 {
                self.cones.push([centre_inverse, cos_wide, sin_wide]);
            } else {
                self.cones.push([centre_inverse, f64::NEG_INFINITY, 0.0]);
            }
        }
    }

    /// Appends one block's members (`block`: rows of `order`) by columns to `lanes` and
    /// `lane_inverses`, a partial block padded with zeros.
    fn push_lanes(&mut self, block: &[u32], mapped: &[f64], inverse_norms: &[f64]) {
        let m = self.m;
        let start = self.lanes.len();
        self.lanes.resize(start + m, [0.0; BLOCK]);
        let mut inverses = [0.0; BLOCK];
        for (i, &row) in block.iter().enumerate() {
            let j = self.order[row as usize] as usize;
            for (column, &x) in self.lanes[start..]
                .iter_mut()
                .zip(&mapped[j * m..(j + 1) * m])
            {
                column[i] = x;
            }
            inverses[i] = inverse_norms[j];
        }
        self.lane_inverses.push(inverses);
    }

    /// Writes the prefix's members by columns, then their inverse lengths, to
    /// `prefix_lanes`, padded with zeros to [`MAX_PREFIX`].
    fn fill_prefix_lanes(&mut self, mapped: &[f64], inverse_norms: &[f64]) {
        let m = self.m;
        self.prefix_lanes.resize(m + 1, [0.0; MAX_PREFIX]);
        for j in 0..self.prefix {
            for (column, &x) in self
                .prefix_lanes
                .iter_mut()
                .zip(&mapped[j * m..(j + 1) * m])
            {
                column[j] = x;
            }
            self.prefix_lanes[m][j] = inverse_norms[j];
        }
    }

    /// Whether block `b` may hold a member of computed cosine `>= v` for the particle `point`
    /// of inverse length `particle_inverse_norm` (`threshold` is `v - MARGIN`): the cosine to
    /// the block's centre, computed as the scan computes cosines, is inside the cone, or
    /// `cos(acos(ct) - R)`, the largest cosine a member of the cone can have, reaches it.
    #[inline(always)]
    fn block_passes<const M: usize>(
        &self,
        b: usize,
        point: &[f64; M],
        particle_inverse_norm: f64,
        threshold: f64,
    ) -> bool {
        let centre = &self.centres[M * b..M * (b + 1)];
        let [centre_inverse, cos_wide, sin_wide] = self.cones[b];
        let mut dot = -0.0;
        for k in 0..M {
            dot += point[k] * centre[k];
        }
        let ct = (dot * particle_inverse_norm * centre_inverse).clamp(-1.0, 1.0);
        if ct >= cos_wide {
            return true;
        }
        let st = ((1.0 - ct) * (1.0 + ct)).sqrt();
        ct * cos_wide + st * sin_wide >= threshold
    }

    /// Marks in `marks` the members of block `b` whose cosine to `point` (of inverse length
    /// `particle_inverse_norm`), computed as the scan computes it ([`lane_cosines`]),
    /// reaches `v`, and writes their cosines to `values` (by member index).
    #[inline(always)]
    fn mark_block<const M: usize>(
        &self,
        b: usize,
        (point, particle_inverse_norm): (&[f64; M], f64),
        v: f64,
        (marks, values): (&mut [u64], &mut [f64]),
    ) {
        let members = &self.members[b * BLOCK..self.members.len().min((b + 1) * BLOCK)];
        let cosines = lane_cosines(
            (point, particle_inverse_norm),
            &self.lanes[b * M..(b + 1) * M],
            &self.lane_inverses[b],
            members.len(),
        );
        let mut reached = 0u64;
        for (i, &c) in cosines.iter().enumerate() {
            reached |= u64::from(c >= v) << i;
        }
        // The padding of a last partial block is not a member.
        reached &= (1u64 << members.len()) - 1;
        while reached != 0 {
            let i = reached.trailing_zeros() as usize;
            let j = members[i] as usize;
            marks[j / 64] |= 1 << (j % 64);
            values[j] = cosines[i];
            reached &= reached - 1;
        }
    }

    /// Definition 16 for `particle` (`M == m` values) over the members the index was built
    /// from: the same choice and the same draws as the scan. `None` when the index cannot
    /// answer (the caller then scans).
    ///
    /// Compiled for the widest vector instructions the processor has (AVX2 where present,
    /// chosen at run time by `pulp::Arch`), so that the cosines of the prefix and of a block,
    /// computed by columns ([`lane_cosines`]), take four members an instruction: the same
    /// correctly rounded multiplications and additions in the same order on every processor
    /// (Rust never fuses them into an FMA), so the same bits.
    pub(crate) fn closest<const M: usize, R: Rng + ?Sized>(
        &self,
        mapped: &[f64],
        inverse_norms: &[f64],
        particle: &[f64],
        rng: &mut R,
    ) -> Option<Option<usize>> {
        struct Search<'a, const M: usize, R: ?Sized> {
            index: &'a ConeIndex,
            mapped: &'a [f64],
            inverse_norms: &'a [f64],
            particle: &'a [f64],
            rng: &'a mut R,
        }
        impl<const M: usize, R: Rng + ?Sized> pulp::WithSimd for Search<'_, M, R> {
            type Output = Option<Option<usize>>;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
                let members = (self.mapped, self.inverse_norms);
                self.index.search::<M, R>(members, self.particle, self.rng)
            }
        }
        pulp::Arch::new().dispatch(Search::<M, R> {
            index: self,
            mapped,
            inverse_norms,
            particle,
            rng,
        })
    }

    /// [`Self::closest`] compiled for the target's baseline only (no run-time choice), for
    /// the tests that hold both versions to the scan.
    #[cfg(test)]
    pub(crate) fn closest_baseline<const M: usize, R: Rng + ?Sized>(
        &self,
        mapped: &[f64],
        inverse_norms: &[f64],
        particle: &[f64],
        rng: &mut R,
    ) -> Option<Option<usize>> {
        self.search::<M, R>((mapped, inverse_norms), particle, rng)
    }

    /// [`Self::closest`]'s body, inlined into each of its versions.
    #[inline(always)]
    fn search<const M: usize, R: Rng + ?Sized>(
        &self,
        (mapped, inverse_norms): (&[f64], &[f64]),
        particle: &[f64],
        rng: &mut R,
    ) -> Option<Option<usize>> {
        let n = inverse_norms.len();
        if !(self.usable
            && self.m == M
            && self.len == n
            && mapped.len() == M * n
            && particle.len() >= M)
        {
            return None;
        }
        let mut point = [0.0; M];
        point.copy_from_slice(&particle[..M]);
        let squared: f64 = point.iter().map(|x| x * x).sum();
        if !(point.iter().all(|x| x.is_finite()) && norm_in_range(squared)) {
            return None;
        }
        if n == 0 {
            return Some(None);
        }
        // The scan's inverse length of the particle (the same expression).
        let particle = (&point, inverse_norm(&point));
        let prefix = self.prefix;
        let cosines = lane_cosines(
            particle,
            &self.prefix_lanes[..M],
            &self.prefix_lanes[M],
            prefix,
        );
        let mut state = Running::after_prefix(&cosines[..prefix], rng);
        if prefix < n {
            self.replay_blocks(particle, (mapped, inverse_norms), &mut state, rng);
        }
        Some(Some(state.best))
    }

    /// The scan's steps after the prefix that can change its `state`: those of the members of
    /// computed cosine `>= v` (the prefix's best; the running best never falls below it), in
    /// index order. They are found in the blocks the bound lets through ([`Self::block_passes`],
    /// [`Self::mark_block`]) and among the members of no length.
    #[inline(always)]
    fn replay_blocks<const M: usize, R: Rng + ?Sized>(
        &self,
        particle: (&[f64; M], f64),
        members: (&[f64], &[f64]),
        state: &mut Running,
        rng: &mut R,
    ) {
        let v = state.cosine;
        let blocks = self.members.len().div_ceil(BLOCK);
        let threshold = v - MARGIN;
        let mut passing = Marks::new(blocks);
        for b in 0..blocks {
            if self.block_passes(b, particle.0, particle.1, threshold) {
                passing.set(b);
            }
        }
        let mut marks = Marks::new(self.len);
        let mut values = MARKED_COSINES.take();
        values.resize(values.len().max(self.len), 0.0);
        for (w, &word) in passing.words().iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = w * 64 + bits.trailing_zeros() as usize;
                self.mark_block(b, particle, v, (marks.words(), &mut values));
                bits &= bits - 1;
            }
        }
        for &j in &self.zero_members {
            let j = j as usize;
            let c = scan_cosine(particle, members, j);
            if c >= v {
                marks.set(j);
                values[j] = c;
            }
        }
        for (w, &word) in marks.words().iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let j = w * 64 + bits.trailing_zeros() as usize;
                state.step(j, values[j], rng);
                bits &= bits - 1;
            }
        }
        MARKED_COSINES.set(values);
    }
}

thread_local! {
    /// [`ConeIndex::replay_blocks`]' scratch: the cosines of the marked members, by member
    /// index (only the marked members' entries are read, each written by the same search).
    static MARKED_COSINES: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
}

/// The cosine of member `j` of `mapped` (of inverse lengths `inverse_norms`) to the particle
/// `point` of inverse length `particle_inverse_norm`, as the scan computes it.
#[inline(always)]
fn scan_cosine<const M: usize>(
    (point, particle_inverse_norm): (&[f64; M], f64),
    (mapped, inverse_norms): (&[f64], &[f64]),
    j: usize,
) -> f64 {
    let member = &mapped[j * M..(j + 1) * M];
    let mut dot = -0.0;
    for k in 0..M {
        dot += point[k] * member[k];
    }
    (dot * particle_inverse_norm * inverse_norms[j]).clamp(-1.0, 1.0)
}

/// The cosines of the first `count` (rounded up to a multiple of 4) of the `N` members held by
/// `columns` (`M` columns: objective `k` of member `i` at `columns[k][i]`) of inverse lengths
/// `inverses` to the particle `point` of inverse length `particle_inverse_norm`, each as the
/// scan computes it ([`crate::bbcmopso::reference::leader::cosine`] with the inverse lengths
/// given): the dot product from `-0.0` summed in objective order, times the particle's inverse
/// length, times the member's, clamped to `[-1, 1]`. A member of no length (inverse 0) has
/// cosine 0; the values past the computed ones are 0.
///
/// Written four members at a time, each in its own accumulator, which the compiler turns into
/// one vector operation (two with SSE2) with each member's operations in the scan's order.
#[inline(always)]
fn lane_cosines<const M: usize, const N: usize>(
    (point, particle_inverse_norm): (&[f64; M], f64),
    columns: &[[f64; N]],
    inverses: &[f64; N],
    count: usize,
) -> [f64; N] {
    let mut cosines = [0.0; N];
    let (quads, _) = cosines.as_chunks_mut::<4>();
    for (q, out) in quads.iter_mut().enumerate().take(count.div_ceil(4)) {
        let at = 4 * q;
        let mut dots = [-0.0; 4];
        for (&p, column) in point.iter().zip(columns) {
            let Some(x) = column[at..].first_chunk::<4>() else {
                return cosines;
            };
            for (dot, &x) in dots.iter_mut().zip(x) {
                *dot += p * x;
            }
        }
        let Some(inverse) = inverses[at..].first_chunk::<4>() else {
            return cosines;
        };
        for ((o, dot), &inverse) in out.iter_mut().zip(dots).zip(inverse) {
            *o = (dot * particle_inverse_norm * inverse).clamp(-1.0, 1.0);
        }
    }
    cosines
}

/// Orders `rows` (of `units`, `m` values each) so that each run of [`BLOCK`] is a cell of a
/// median split: the rows are split at their median along the coordinate of largest spread,
/// recursively (the split point a multiple of `BLOCK`). `keys` is scratch.
fn split(rows: &mut [u32], units: &[f64], m: usize, keys: &mut Vec<(f64, u32)>) {
    if rows.len() <= BLOCK {
        return;
    }
    let mut low = [f64::INFINITY; 8];
    let mut high = [f64::NEG_INFINITY; 8];
    let m_kept = m.min(8);
    for &row in rows.iter() {
        let unit = &units[row as usize * m..row as usize * m + m_kept];
        for ((l, h), &u) in low.iter_mut().zip(high.iter_mut()).zip(unit) {
            if u < *l {
                *l = u;
            }
            if u > *h {
                *h = u;
            }
        }
    }
    let mut widest = 0;
    for k in 1..m_kept {
        if high[k] - low[k] > high[widest] - low[widest] {
            widest = k;
        }
    }
    keys.clear();
    keys.extend(
        rows.iter()
            .map(|&row| (units[row as usize * m + widest], row)),
    );
    let half = (rows.len() / 2).div_ceil(BLOCK) * BLOCK;
    keys.select_nth_unstable_by(half, |a, b| a.0.total_cmp(&b.0));
    for (row, &(_, key_row)) in rows.iter_mut().zip(keys.iter()) {
        *row = key_row;
    }
    let (left, right) = rows.split_at_mut(half);
    split(left, units, m, keys);
    split(right, units, m, keys);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split leaves a permutation whose blocks are cells: along some coordinate, the
    /// members of the two halves of every split are separated.
    #[test]
    fn split_is_a_permutation_into_blocks() {
        let m = 3;
        let units: Vec<f64> = (0..100)
            .flat_map(|i| {
                let t = f64::from(i) * 0.37;
                [t.cos(), t.sin(), (0.1 * t).cos()]
            })
            .collect();
        let mut rows: Vec<u32> = (0..100).collect();
        split(&mut rows, &units, m, &mut Vec::new());
        let mut sorted = rows.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<u32>>());
        // The first split is at half of 100 rounded up to a multiple of the block size.
        let (left, right) = rows.split_at(50usize.div_ceil(BLOCK) * BLOCK);
        let separated = (0..m).any(|k| {
            let left_max = left
                .iter()
                .map(|&r| units[r as usize * m + k])
                .fold(f64::NEG_INFINITY, f64::max);
            let right_min = right
                .iter()
                .map(|&r| units[r as usize * m + k])
                .fold(f64::INFINITY, f64::min);
            left_max <= right_min
        });
        assert!(separated);
    }

    /// The bound of a block is at least every member's computed cosine, for particles all
    /// around (members on a smooth six-dimensional curve, so the blocks are narrow cones).
    #[test]
    fn cone_bound_covers_its_members() {
        let m = 6;
        let mut index = ConeIndex::default();
        let members: Vec<f64> = (0..400)
            .flat_map(|i| {
                let t = f64::from(i);
                (0..6).map(move |k| (t * 0.013 + f64::from(k) * 1.7).sin() + 1.2)
            })
            .collect();
        let inverse: Vec<f64> = members.chunks_exact(m).map(inverse_norm).collect();
        index.build(&members, &inverse, m);
        assert!(index.usable);
        let (mut narrow, mut blocks) = (0, 0);
        for p in 0..50 {
            let particle: Vec<f64> = (0..6)
                .map(|k| (f64::from(p) * 0.3 + f64::from(k)).cos())
                .collect();
            let particle_inverse = inverse_norm(&particle);
            for (b, block) in index.members.chunks(BLOCK).enumerate() {
                let centre = &index.centres[m * b..m * (b + 1)];
                let [centre_inverse, cos_wide, sin_wide] = index.cones[b];
                blocks += 1;
                if cos_wide > 0.99 {
                    narrow += 1;
                }
                let dot: f64 = (0..m).map(|k| particle[k] * centre[k]).sum();
                let ct = (dot * particle_inverse * centre_inverse).clamp(-1.0, 1.0);
                let bound = if ct >= cos_wide {
                    1.0
                } else {
                    ct * cos_wide + ((1.0 - ct) * (1.0 + ct)).sqrt() * sin_wide
                };
                for &j in block {
                    let j = j as usize;
                    let dot: f64 = (0..m).map(|k| particle[k] * members[j * m + k]).sum();
                    let c = dot * particle_inverse * inverse[j];
                    assert!(c <= bound + MARGIN, "{c} > {bound}");
                }
            }
        }
        // The cones are narrow (the bound prunes).
        assert!(2 * narrow > blocks, "{narrow} of {blocks}");
    }
}
