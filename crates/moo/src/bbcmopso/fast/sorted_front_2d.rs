//! The feasible reserve set's update (Section 5.1.3 (1)) for two objectives by merging rather
//! than re-sorting, with the same result as the general update bit for bit.
//!
//! The general update ([`super::reserve::update_feasible_reserve`] on other shapes, and the
//! reference's [`crate::bbcmopso::reference::reserve::update_feasible_reserve`]) copies the
//! set and the candidates into one population, sorts the union for its first front, sorts it
//! again for copies by hash, twice more per objective for the crowding distances and once more
//! to rank them, then copies the kept rows back. Here:
//!
//! - the set's order by `(f1, f2, row)` is kept from the previous update (checked in `O(n)`
//!   before use, rebuilt by a sort when it does not hold), so the union's order is a merge of
//!   it with the few sorted candidates, and the first front one sweep of it;
//! - copies (on a feasible set, the same objectives: every violation is 0) lie in runs of equal
//!   objective values of that order: the earliest row of each run is kept, as the general rule
//!   does;
//! - the crowding distances' orders by `(f_k, position)` come from the front's order (by `f1`
//!   directly, by `f2` reversed, since a front's `f2` falls as `f1` rises), runs of equal values
//!   put in position order, and checked, with a sort where the check fails; the accumulation is
//!   the crate's, term for term; the `capacity` largest are selected, not sorted;
//! - only objective values are gathered; the rows themselves are compacted in place and the
//!   kept candidates appended, in the same order as the general update leaves them.

use crate::population::Population;
use crate::sorting::total_order_key;

use crate::bbcmopso::params::DuplicateObjectives;
use crate::bbcmopso::reference::reserve::{FeasibleRules, NewPositions};

/// Buffers of the two-objective update, kept between iterations (the set's sorted order among
/// them).
#[derive(Debug, Clone, Default)]
pub(crate) struct FeasibleScratch2d {
    /// Rows of the reserve set sorted by `(f1, f2, row)` in `total_cmp` order, as left by the
    /// last update (checked before use).
    order: Vec<u32>,
    /// The union's objective vectors and their `total_cmp` keys, by merged row (the set's
    /// rows, then the candidates').
    values: Vec<[f64; 2]>,
    keys: Vec<(u64, u64)>,
    /// `(f1 key, f2 key, merged row)` of the candidates (or of the set, when its order is
    /// rebuilt).
    keyed: Vec<(u64, u64, u32)>,
    /// The union's first front in `(f1, f2, row)` order, then without copies; the positions
    /// in it whose values equal those of the entry before (where copies are).
    front: Vec<u32>,
    equal_to_previous: Vec<u32>,
    /// The kept rows in increasing order, and each merged row's position among them.
    indices: Vec<u32>,
    position: Vec<u32>,
    /// Per-objective orders of the positions, distances, ranking and flags.
    by_first: Vec<u32>,
    by_second: Vec<u32>,
    distances: Vec<f64>,
    ranking: Vec<(u64, u32)>,
    keep: Vec<bool>,
    /// What the last update left, for the next one to start from (see [`incremental`]): the
    /// set's objective values row by row (to recognise the set), its values in `order`, and
    /// whether two neighbours of that order have equal values.
    snapshot: Vec<f64>,
    sorted_values: Vec<[f64; 2]>,
    equal_neighbours: bool,
    /// The incremental update's front values (parallel to `front`) and the entries a
    /// truncation drops.
    front_values: Vec<[f64; 2]>,
    dropped: Vec<(u64, u32, u32)>,
    rank_keys: Vec<u64>,
}

impl FeasibleScratch2d {
    /// Drops the state the incremental update starts from (the next update merges from the
    /// kept order), for the tests of the merge.
    #[cfg(test)]
    pub(crate) fn forget_last_update(&mut self) {
        self.snapshot.clear();
    }
}

/// Whether the 2-objective update applies: two objectives, all finite.
pub(crate) fn applies(reserve: &Population, candidates: &Population, rows: &[usize]) -> bool {
    reserve.num_objectives() == 2
        && reserve.all_objectives().iter().all(|v| v.is_finite())
        && rows
            .iter()
            .all(|&i| candidates.objectives(i).iter().all(|v| v.is_finite()))
}

fn keys(f: &[f64]) -> (u64, u64) {
    (total_order_key(f[0]), total_order_key(f[1]))
}

/// The update; the caller has checked [`applies`] and the shapes.
pub(crate) fn update(
    reserve: &mut Population,
    new: NewPositions<'_>,
    rules: &FeasibleRules,
    scratch: &mut FeasibleScratch2d,
) {
    if incremental::holds(reserve, scratch) {
        incremental::update(reserve, new, rules, scratch);
        return;
    }
    let n = reserve.len();
    let total = n + new.rows.len();
    gather_values(reserve, new, scratch);
    check_or_sort_order(n, scratch);
    merge_and_sweep(n, total, scratch);
    // Without two equal neighbours in the front there is no run of copies to thin.
    if rules.duplicates == DuplicateObjectives::Discard && !scratch.equal_to_previous.is_empty() {
        discard_copies_in_runs(scratch);
    }
    // The kept rows in increasing order (a flag per row rather than a sort).
    scratch.keep.clear();
    scratch.keep.resize(total, false);
    for &r in &scratch.front {
        scratch.keep[r as usize] = true;
    }
    scratch.indices.clear();
    scratch
        .indices
        .extend((0..total as u32).filter(|&r| scratch.keep[r as usize]));
    if scratch.indices.len() > rules.capacity {
        truncate(rules.capacity, scratch);
    }
    compact_and_keep_order(reserve, new, total, scratch);
}

/// The union's objective vectors (the set's rows, then the new rows) and their keys.
fn gather_values(reserve: &Population, new: NewPositions<'_>, scratch: &mut FeasibleScratch2d) {
    scratch.values.clear();
    scratch.values.extend(
        reserve
            .all_objectives()
            .chunks_exact(2)
            .map(|f| [f[0], f[1]])
            .chain(new.rows.iter().map(|&i| {
                let f = new.population.objectives(i);
                [f[0], f[1]]
            })),
    );
    scratch.keys.clear();
    scratch.keys.extend(scratch.values.iter().map(|f| keys(f)));
}

/// The set's kept order, checked: strictly increasing `(f1, f2, row)` triples of the `n` rows
/// below `n` are the sorted order (and a permutation); otherwise it is sorted afresh.
fn check_or_sort_order(n: usize, scratch: &mut FeasibleScratch2d) {
    let all_keys = &scratch.keys;
    let valid = scratch.order.len() == n
        && scratch.order.iter().all(|&r| (r as usize) < n)
        && scratch.order.windows(2).all(|w| {
            let (a, b) = (w[0] as usize, w[1] as usize);
            (all_keys[a], a) < (all_keys[b], b)
        });
    if !valid {
        scratch.keyed.clear();
        scratch
            .keyed
            .extend((0..n).map(|r| (all_keys[r].0, all_keys[r].1, r as u32)));
        scratch.keyed.sort_unstable();
        scratch.order.clear();
        scratch
            .order
            .extend(scratch.keyed.iter().map(|&(_, _, r)| r));
    }
}

/// The union's first front in `(f1, f2, row)` order (the order the general update sorts
/// into), left in `scratch.front`: the set's order merged with the sorted new rows `n..total`,
/// and in the same pass the sweep of `first_front_2d` over that order (the tail, last kept,
/// dominates `p` exactly when `tail_2 <= p_2` and `tail != p`, values). Notes in
/// `scratch.equal_to_previous` the front's positions whose values equal the entry's before
/// (the only places copies can be).
fn merge_and_sweep(n: usize, total: usize, scratch: &mut FeasibleScratch2d) {
    let FeasibleScratch2d {
        order,
        values,
        keys,
        keyed,
        front,
        equal_to_previous,
        ..
    } = scratch;
    keyed.clear();
    keyed.extend((n..total).map(|r| (keys[r].0, keys[r].1, r as u32)));
    keyed.sort_unstable();
    front.clear();
    equal_to_previous.clear();
    let mut tail: Option<[f64; 2]> = None;
    let mut visit = |r: u32| {
        let point = values[r as usize];
        match tail {
            Some(t) if t[1] <= point[1] && t != point => {}
            _ => {
                if tail == Some(point) {
                    equal_to_previous.push(front.len() as u32);
                }
                front.push(r);
                tail = Some(point);
            }
        }
    };
    let (mut i, mut j) = (0, 0);
    while i < order.len() && j < keyed.len() {
        let r = order[i];
        let (a, b) = keys[r as usize];
        if (a, b, r) < keyed[j] {
            visit(r);
            i += 1;
        } else {
            visit(keyed[j].2);
            j += 1;
        }
    }
    for &r in &order[i..] {
        visit(r);
    }
    for &(_, _, r) in &keyed[j..] {
        visit(r);
    }
}

/// The runs of copies that `marks` (the ascending positions equal to their predecessor,
/// `FeasibleScratch2d::equal_to_previous`) describe, as `start..end` pairs of positions: from
/// the entry before a run's first mark to its last consecutive mark.
#[inline]
fn mark_runs(marks: &[u32]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut m = 0;
    std::iter::from_fn(move || {
        let &first = marks.get(m)?;
        let start = first as usize - 1;
        let mut end = first as usize + 1;
        m += 1;
        while m < marks.len() && marks[m] as usize == end {
            end += 1;
            m += 1;
        }
        Some((start, end))
    })
}

/// The crowding distance of a strict front's inner entry between `previous` and `next`: the
/// two objectives' gaps over their ranges, in objective order, a zero range left out.
#[inline(always)]
fn strict_distance(previous: [f64; 2], next: [f64; 2], range_1: f64, range_2: f64) -> f64 {
    let mut d = 0.0;
    if range_1 > 0.0 {
        d += (next[0] - previous[0]) / range_1;
    }
    if range_2 > 0.0 {
        d += (previous[1] - next[1]) / range_2;
    }
    d
}

/// Copies: equal objective values form runs of the front's order (a value's keys are
/// adjacent, and equal f1 in a front means equal f2), found through
/// `scratch.equal_to_previous`; the rows are feasible, so every entry of a run copies the
/// others (the reference's `same_objectives`) and the run's earliest row alone stays. The
/// entries between runs are moved down as blocks.
fn discard_copies_in_runs(scratch: &mut FeasibleScratch2d) {
    let FeasibleScratch2d {
        front,
        equal_to_previous: marks,
        ..
    } = scratch;
    let (mut kept, mut read) = (0, 0);
    for (start, end) in mark_runs(marks) {
        front.copy_within(read..start, kept);
        kept += start - read;
        front[kept] = earliest(&front[start..end]);
        kept += 1;
        read = end;
    }
    let len = front.len();
    front.copy_within(read..len, kept);
    kept += len - read;
    front.truncate(kept);
}

/// The smallest row of a run of copies (its position in the run when ties are impossible:
/// the rows are distinct).
#[inline]
fn earliest(run: &[u32]) -> u32 {
    run.iter().copied().min().unwrap_or(u32::MAX)
}

/// Keeps the rows `scratch.indices` (increasing) of the union in `reserve` (the set's rows
/// compacted in place, the new rows appended) and leaves in `scratch.order` the front's order
/// restricted to them, renumbered: the next update's set order.
fn compact_and_keep_order(
    reserve: &mut Population,
    new: NewPositions<'_>,
    total: usize,
    scratch: &mut FeasibleScratch2d,
) {
    let n = reserve.len();
    scratch.position.clear();
    scratch.position.resize(total, u32::MAX);
    for (p, &r) in scratch.indices.iter().enumerate() {
        scratch.position[r as usize] = p as u32;
    }
    scratch.keep.clear();
    scratch.keep.resize(total, false);
    for &r in &scratch.indices {
        scratch.keep[r as usize] = true;
    }
    let keep = &scratch.keep;
    reserve.retain(|r| keep[r]);
    for &r in &scratch.indices {
        let r = r as usize;
        if r >= n {
            reserve.push_row_of(new.population, new.rows[r - n]);
        }
    }
    let FeasibleScratch2d {
        order,
        front,
        position,
        ..
    } = scratch;
    order.clear();
    order.extend(
        front
            .iter()
            .map(|&r| position[r as usize])
            .filter(|&p| p != u32::MAX),
    );
    incremental::remember(reserve, scratch);
}
/// Keeps in `scratch.indices` (rows in increasing order, their front order in
/// `scratch.front`) the `capacity` rows of largest crowding distance, ties to the earlier row,
/// in increasing order: `truncate_by_crowding` of the general update.
fn truncate(capacity: usize, scratch: &mut FeasibleScratch2d) {
    let FeasibleScratch2d {
        values,
        keys,
        front,
        indices,
        position,
        by_first,
        by_second,
        distances,
        ranking,
        keep,
        ..
    } = scratch;
    let l = indices.len();
    let total = indices.last().map_or(0, |&r| r as usize + 1);
    position.clear();
    position.resize(total, u32::MAX);
    for (p, &r) in indices.iter().enumerate() {
        position[r as usize] = p as u32;
    }
    ranking.clear();
    if crowding_along_strict_front(front, values, keys, distances) {
        // `distances` is in the front's order here: the same distances, ranked by position.
        ranking.extend(
            front
                .iter()
                .zip(distances.iter())
                .map(|(&r, d)| (!total_order_key(*d), position[r as usize])),
        );
    } else {
        let value = |p: u32, k: usize| values[indices[p as usize] as usize][k];
        let key = |p: u32, k: usize| {
            let pair = keys[indices[p as usize] as usize];
            (if k == 0 { pair.0 } else { pair.1 }, p)
        };
        by_first.clear();
        by_first.extend(front.iter().map(|&r| position[r as usize]));
        crowding_from_front_order(
            l,
            value,
            key,
            FrontOrders {
                by_first,
                by_second,
            },
            distances,
        );
        ranking.extend(
            distances
                .iter()
                .enumerate()
                .map(|(p, d)| (!total_order_key(*d), p as u32)),
        );
    }
    // Largest distance first, ties to the earlier position: the `capacity` smallest keys.
    keep.clear();
    keep.resize(l, false);
    if capacity > 0 {
        ranking.select_nth_unstable(capacity - 1);
        for &(_, p) in &ranking[..capacity] {
            keep[p as usize] = true;
        }
    }
    let mut slot = 0;
    indices.retain(|_| {
        slot += 1;
        keep[slot - 1]
    });
}

/// The crowding distances of the front's entries in the front's order, in one pass, when the
/// front's `f1` keys strictly rise and its `f2` keys strictly fall along it (the usual case:
/// no copies, no signed zeros side by side); `false` otherwise (nothing meaningful written).
///
/// Then the order by `(f1 key, position)` is the front's order and the order by `(f2 key,
/// position)` its reverse, whatever the positions, so [`crowding_from_front_order`] visits
/// the same neighbours: the ends are infinite, and an inner entry `s` gets `0.0`, plus
/// `(f1[s + 1] - f1[s - 1]) / range_1`, plus `(f2[s - 1] - f2[s + 1]) / range_2` (each only
/// when its range is positive), the same terms added in the same order.
fn crowding_along_strict_front(
    front: &[u32],
    values: &[[f64; 2]],
    keys: &[(u64, u64)],
    distances: &mut Vec<f64>,
) -> bool {
    let l = front.len();
    if l <= 2 {
        return false;
    }
    let strict = front.windows(2).all(|w| {
        let (a, b) = (keys[w[0] as usize], keys[w[1] as usize]);
        a.0 < b.0 && a.1 > b.1
    });
    if !strict {
        return false;
    }
    let point = |s: usize| values[front[s] as usize];
    let (first, last) = (point(0), point(l - 1));
    let range_1 = last[0] - first[0];
    let range_2 = first[1] - last[1];
    distances.clear();
    distances.push(f64::INFINITY);
    for w in front.windows(3) {
        let (previous, next) = (values[w[0] as usize], values[w[2] as usize]);
        distances.push(strict_distance(previous, next, range_1, range_2));
    }
    distances.push(f64::INFINITY);
    true
}

/// The two per-objective orders of the front's positions: by `f1` (filled by the caller in
/// the front's order) and by `f2` (derived here).
struct FrontOrders<'a> {
    by_first: &'a mut Vec<u32>,
    by_second: &'a mut Vec<u32>,
}

/// The crowding distances of `l` points (positions `0..l`) of a set whose order by
/// `(f1, f2, position)` is in `by_first`: `crowding_distance_with_buffer` of the crate term for
/// term. The orders by `(f_k key, position)` it sorts are taken from that order (by `f1`
/// directly, by `f2` reversed, which is the order along a non-dominated set), runs of equal
/// values put in position order, then checked, with a sort where the check fails.
fn crowding_from_front_order(
    l: usize,
    value: impl Fn(u32, usize) -> f64,
    key: impl Fn(u32, usize) -> (u64, u32),
    orders: FrontOrders<'_>,
    distances: &mut Vec<f64>,
) {
    let FrontOrders {
        by_first,
        by_second,
    } = orders;
    by_second.clear();
    by_second.extend(by_first.iter().rev());
    // Each order is checked first and repaired only when the check fails: the `(key,
    // position)` pairs are distinct, so a strictly increasing order is the sorted one. By f1
    // the front's order usually is (equal f1 in a front means equal values, kept in row
    // order, and positions follow rows); by f2 the reversed order fails only on runs of equal
    // f2 (copies, or `-0.0` beside `+0.0`), put in order by (key, position).
    let sorted = |order: &[u32], k: usize| order.windows(2).all(|w| key(w[0], k) < key(w[1], k));
    if !sorted(by_first, 0) {
        sort_runs(by_first, |a, b| key(a, 0).0 == key(b, 0).0, |p| key(p, 0));
        if !sorted(by_first, 0) {
            by_first.sort_unstable_by_key(|&p| key(p, 0));
        }
    }
    if !sorted(by_second, 1) {
        sort_runs(by_second, |a, b| value(a, 1) == value(b, 1), |p| key(p, 1));
        if !sorted(by_second, 1) {
            by_second.sort_unstable_by_key(|&p| key(p, 1));
        }
    }
    distances.clear();
    distances.resize(l, 0.0);
    if l <= 2 {
        distances.fill(f64::INFINITY);
        return;
    }
    for (k, order) in [(0, &*by_first), (1, &*by_second)] {
        let first = order[0];
        let last = order[l - 1];
        distances[first as usize] = f64::INFINITY;
        distances[last as usize] = f64::INFINITY;
        let range = value(last, k) - value(first, k);
        if range <= 0.0 {
            continue;
        }
        for w in order.windows(3) {
            let (previous, current, next) = (w[0], w[1], w[2]);
            distances[current as usize] += (value(next, k) - value(previous, k)) / range;
        }
    }
}

/// For the sparse-area test of rule (b): the crowding distances of every row of `set` (two
/// finite objectives) within it, and its objective columns sorted in `total_cmp` order, from
/// the order `scratch` kept for `set` (checked); `false` when that order does not belong to
/// `set` (nothing written). The same values as sorting the columns and
/// `crowding_distance_keyed` over all rows.
pub(crate) fn crowding_and_columns(
    set: &Population,
    scratch: &mut FeasibleScratch2d,
    columns: &mut [Vec<f64>; 2],
    distances: &mut Vec<f64>,
) -> bool {
    if set.num_objectives() == 2
        && incremental::holds(set, scratch)
        && incremental::distances_by_row(scratch, distances)
    {
        // The set the last update left, a strict front: its kept values give both.
        fill_columns(&scratch.sorted_values, columns);
        return true;
    }
    let mut sorted = Vec::new();
    if !sorted_objectives(set, scratch, &mut sorted) {
        return false;
    }
    let n = set.len();
    // The rows' values and keys gathered once (the orders below read them many times).
    let mut values = std::mem::take(&mut scratch.values);
    let mut keys = std::mem::take(&mut scratch.keys);
    values.clear();
    values.extend(set.all_objectives().chunks_exact(2).map(|f| [f[0], f[1]]));
    keys.clear();
    keys.extend(values.iter().map(|f| self::keys(f)));
    let value = |p: u32, k: usize| values[p as usize][k];
    let key = |p: u32, k: usize| {
        let pair = keys[p as usize];
        (if k == 0 { pair.0 } else { pair.1 }, p)
    };
    fill_columns(&sorted, columns);
    let FeasibleScratch2d {
        order,
        by_first,
        by_second,
        ..
    } = scratch;
    by_first.clear();
    by_first.extend_from_slice(order);
    crowding_from_front_order(
        n,
        value,
        key,
        FrontOrders {
            by_first,
            by_second,
        },
        distances,
    );
    scratch.values = values;
    scratch.keys = keys;
    true
}

/// The objective columns of a set sorted in `total_cmp` order, from its values sorted by
/// `(f1, f2)`: `f1` in that order, `f2` in the reverse one (a front's), each checked and
/// sorted where the check fails.
fn fill_columns(sorted: &[[f64; 2]], columns: &mut [Vec<f64>; 2]) {
    for (k, column) in columns.iter_mut().enumerate() {
        column.clear();
        if k == 0 {
            column.extend(sorted.iter().map(|f| f[0]));
        } else {
            column.extend(sorted.iter().rev().map(|f| f[1]));
        }
        if !column.windows(2).all(|w| w[0].total_cmp(&w[1]).is_le()) {
            column.sort_unstable_by(f64::total_cmp);
        }
    }
}

/// Sorts by `key` each maximal run of consecutive entries that `same` joins.
fn sort_runs<K: Ord>(order: &mut [u32], same: impl Fn(u32, u32) -> bool, key: impl Fn(u32) -> K) {
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && same(order[end - 1], order[end]) {
            end += 1;
        }
        if end - start > 1 {
            order[start..end].sort_unstable_by_key(|&p| key(p));
        }
        start = end;
    }
}

/// Fills `out` with the objective vectors of `set` (two finite objectives) sorted by
/// `(f1, f2)` in `total_cmp` order, from the order `scratch` kept for it when that order
/// belongs to `set` (checked); `false` when it does not (nothing written).
pub(crate) fn sorted_objectives(
    set: &Population,
    scratch: &FeasibleScratch2d,
    out: &mut Vec<[f64; 2]>,
) -> bool {
    if set.num_objectives() == 2 && incremental::holds(set, scratch) {
        // The set the last update left: its values in order are kept.
        out.clear();
        out.extend_from_slice(&scratch.sorted_values);
        return true;
    }
    let n = set.len();
    let order = &scratch.order;
    let key = |r: u32| {
        let f = set.objectives(r as usize);
        (keys(f), r)
    };
    let valid = set.num_objectives() == 2
        && order.len() == n
        && order.iter().all(|&r| (r as usize) < n)
        && order.windows(2).all(|w| key(w[0]) < key(w[1]));
    if valid {
        out.clear();
        out.extend(order.iter().map(|&r| {
            let f = set.objectives(r as usize);
            [f[0], f[1]]
        }));
    }
    valid
}

/// The update started from what the last one left, when the set is the one it left (its
/// objective values bit for bit; the order and the values in it then still hold): the same
/// rows, row order and kept order as the merge above, with work proportional to the
/// candidates and to the rows that change, plus a few light passes over the set.
///
/// Why it gives the merge's result:
///
/// - the set is then a first front, so along its order `f1` does not fall and `f2` does not
///   rise (two neighbours `a`, `b` have `a_2 > b_2` or equal values, else `a` would dominate
///   `b`). A candidate is dominated by a member exactly when the last member of `f1 <= c_1`
///   has `f2 <= c_2` and other values (one binary search); a dominated candidate is outside
///   the union's front and dominates nothing of it, so only the others (the survivors) enter
///   the merge;
/// - the merge's sweep over the members between two survivors drops a prefix of them (those
///   the tail dominates) and keeps the rest, since a kept member is never dominated by the
///   member before it: the members are copied as blocks;
/// - the positions whose values equal the entry before are the sweep's (the tail's) marks, and
///   copies are thinned in those runs as above; the crowding distances along a strict front are
///   the same terms, and the rows dropped are the `capacity`-th largest and below of the same
///   keys (a position's order among the kept rows is its row's order).
mod incremental {
    use super::*;

    /// Whether the set is the one the last update left (bit for bit: the bits' differences
    /// are or-ed together, a loop without branches the compiler vectorises).
    pub(super) fn holds(reserve: &Population, scratch: &FeasibleScratch2d) -> bool {
        let n = reserve.len();
        scratch.order.len() == n
            && scratch.sorted_values.len() == n
            && scratch.snapshot.len() == 2 * n
            && reserve
                .all_objectives()
                .iter()
                .zip(&scratch.snapshot)
                .fold(0, |differ, (a, b)| differ | (a.to_bits() ^ b.to_bits()))
                == 0
    }

    /// Records the set as left (its order already in `scratch.order`).
    pub(super) fn remember(reserve: &Population, scratch: &mut FeasibleScratch2d) {
        scratch.sorted_values.clear();
        scratch.sorted_values.extend(scratch.order.iter().map(|&r| {
            let f = reserve.objectives(r as usize);
            [f[0], f[1]]
        }));
        finish(reserve, scratch);
    }

    /// The snapshot of the set and whether two neighbours of its order have equal values.
    fn finish(reserve: &Population, scratch: &mut FeasibleScratch2d) {
        scratch.snapshot.clear();
        scratch.snapshot.extend_from_slice(reserve.all_objectives());
        scratch.equal_neighbours = scratch.sorted_values.windows(2).any(|w| w[0] == w[1]);
    }

    /// The update; [`holds`] has been checked.
    pub(super) fn update(
        reserve: &mut Population,
        new: NewPositions<'_>,
        rules: &FeasibleRules,
        scratch: &mut FeasibleScratch2d,
    ) {
        let n = reserve.len();
        survivors(n, new, scratch);
        sweep(n, new, scratch);
        if rules.duplicates == DuplicateObjectives::Discard && !scratch.equal_to_previous.is_empty()
        {
            thin_copies(scratch);
        }
        if scratch.front.len() > rules.capacity {
            truncate_front(reserve, new, rules.capacity, scratch);
        }
        compact(reserve, new, scratch);
    }

    /// The candidates no member dominates, as `(f1 key, f2 key, merged row)` in order.
    fn survivors(n: usize, new: NewPositions<'_>, scratch: &mut FeasibleScratch2d) {
        let FeasibleScratch2d {
            sorted_values,
            keyed,
            ..
        } = scratch;
        keyed.clear();
        for (k, &i) in new.rows.iter().enumerate() {
            let f = new.population.objectives(i);
            let c = [f[0], f[1]];
            let p = sorted_values.partition_point(|v| v[0] <= c[0]);
            if p > 0 {
                let t = sorted_values[p - 1];
                if t[1] <= c[1] && t != c {
                    continue;
                }
            }
            let (a, b) = keys(&c);
            keyed.push((a, b, (n + k) as u32));
        }
        keyed.sort_unstable();
    }

    /// The merge's sweep over the set's order and the survivors, into `front` (rows) and
    /// `front_values`, with the marks of equal neighbours in `equal_to_previous`.
    fn sweep(n: usize, new: NewPositions<'_>, scratch: &mut FeasibleScratch2d) {
        let FeasibleScratch2d {
            order,
            sorted_values,
            keyed,
            front,
            front_values,
            equal_to_previous: marks,
            equal_neighbours,
            ..
        } = scratch;
        front.clear();
        front_values.clear();
        marks.clear();
        let mut out = Swept {
            tail: None,
            front,
            front_values,
            marks,
        };
        let mut members = Members {
            order,
            values: sorted_values,
            equal_neighbours: *equal_neighbours,
            next: 0,
        };
        for &(a, b, r) in keyed.iter() {
            let f = new.population.objectives(new.rows[r as usize - n]);
            let c = [f[0], f[1]];
            // The members before the survivor in `(f1, f2, row)` order (the survivor's row is
            // above every member's): a smaller `f1` value has a smaller key; equal values
            // compare by keys (signed zeros).
            let mut end = members.next;
            while end < members.values.len() && {
                let v = members.values[end];
                v[0] < c[0] || (v[0] == c[0] && keys(&v) <= (a, b))
            } {
                end += 1;
            }
            members.copy_until(end, &mut out);
            match out.tail {
                Some(t) if t[1] <= c[1] && t != c => {}
                _ => {
                    if out.tail == Some(c) {
                        out.marks.push(out.front.len() as u32);
                    }
                    out.front.push(r);
                    out.front_values.push(c);
                    out.tail = Some(c);
                }
            }
        }
        members.copy_until(order.len(), &mut out);
    }

    /// What the sweep has kept so far: the tail (the last kept values), the front's rows and
    /// values, and the marks of equal neighbours.
    struct Swept<'a> {
        tail: Option<[f64; 2]>,
        front: &'a mut Vec<u32>,
        front_values: &'a mut Vec<[f64; 2]>,
        marks: &'a mut Vec<u32>,
    }

    /// The set's order being swept.
    struct Members<'a> {
        order: &'a [u32],
        values: &'a [[f64; 2]],
        equal_neighbours: bool,
        next: usize,
    }

    impl Members<'_> {
        /// The sweep over the members `next..end`: the prefix the tail dominates is dropped,
        /// the rest kept as a block.
        fn copy_until(&mut self, end: usize, out: &mut Swept<'_>) {
            let mut s = self.next;
            self.next = end;
            if let Some(t) = out.tail {
                while s < end && t[1] <= self.values[s][1] && t != self.values[s] {
                    s += 1;
                }
            }
            if s == end {
                return;
            }
            if out.tail == Some(self.values[s]) {
                out.marks.push(out.front.len() as u32);
            }
            if self.equal_neighbours {
                let base = out.front.len();
                out.marks.extend(
                    (s + 1..end)
                        .filter(|&u| self.values[u] == self.values[u - 1])
                        .map(|u| (base + u - s) as u32),
                );
            }
            out.front.extend_from_slice(&self.order[s..end]);
            out.front_values.extend_from_slice(&self.values[s..end]);
            out.tail = Some(self.values[end - 1]);
        }
    }

    /// [`discard_copies_in_runs`] on the front's rows and values together.
    fn thin_copies(scratch: &mut FeasibleScratch2d) {
        let FeasibleScratch2d {
            front,
            front_values,
            equal_to_previous: marks,
            ..
        } = scratch;
        let (mut kept, mut read) = (0, 0);
        for (start, end) in mark_runs(marks) {
            front.copy_within(read..start, kept);
            front_values.copy_within(read..start, kept);
            kept += start - read;
            let first = (start..end).min_by_key(|&s| front[s]).unwrap_or(start);
            front[kept] = front[first];
            front_values[kept] = front_values[first];
            kept += 1;
            read = end;
        }
        let len = front.len();
        front.copy_within(read..len, kept);
        front_values.copy_within(read..len, kept);
        kept += len - read;
        front.truncate(kept);
        front_values.truncate(kept);
    }

    /// Drops from the front all but the `capacity` entries of largest crowding distance, ties
    /// to the earlier row ([`super::truncate`]'s choice).
    fn truncate_front(
        reserve: &Population,
        new: NewPositions<'_>,
        capacity: usize,
        scratch: &mut FeasibleScratch2d,
    ) {
        if !distances_along_strict_front(&scratch.front_values, &mut scratch.distances) {
            truncate_through_rows(reserve, new, capacity, scratch);
            return;
        }
        let FeasibleScratch2d {
            front,
            front_values,
            distances,
            dropped,
            rank_keys,
            ..
        } = scratch;
        let l = front.len();
        let excess = l - capacity;
        // The `excess` largest keys `(!distance key, row)` (the smallest distances, ties to
        // the later row), with their positions.
        dropped.clear();
        let keys = distances
            .iter()
            .zip(front.iter())
            .enumerate()
            .map(|(s, (d, &r))| (!total_order_key(*d), r, s as u32));
        if excess <= 32 {
            for entry in keys {
                if dropped.len() < excess {
                    let at = dropped.partition_point(|&e| e < entry);
                    dropped.insert(at, entry);
                } else if entry > dropped[0] {
                    let at = dropped.partition_point(|&e| e < entry);
                    dropped.copy_within(1..at, 0);
                    dropped[at - 1] = entry;
                }
            }
        } else {
            drop_beyond_threshold(distances, front, capacity, rank_keys, dropped);
        }
        if !dropped.windows(2).all(|w| w[0].2 < w[1].2) {
            dropped.sort_unstable_by_key(|&(_, _, s)| s);
        }
        let (mut kept, mut read) = (0, 0);
        for &(_, _, s) in dropped.iter() {
            let s = s as usize;
            front.copy_within(read..s, kept);
            front_values.copy_within(read..s, kept);
            kept += s - read;
            read = s + 1;
        }
        front.copy_within(read..l, kept);
        front_values.copy_within(read..l, kept);
        kept += l - read;
        front.truncate(kept);
        front_values.truncate(kept);
    }

    /// The crowding distances of the set's rows (by row) when its kept order is a strict
    /// front (`false` otherwise, nothing meaningful written): then the orders by `(f_k key,
    /// row)` are that order and its reverse, and [`crowding_from_front_order`]'s terms are
    /// those of [`distances_along_strict_front`].
    pub(super) fn distances_by_row(
        scratch: &mut FeasibleScratch2d,
        distances: &mut Vec<f64>,
    ) -> bool {
        if !distances_along_strict_front(&scratch.sorted_values, &mut scratch.distances) {
            return false;
        }
        distances.clear();
        distances.resize(scratch.order.len(), 0.0);
        for (&r, &d) in scratch.order.iter().zip(&scratch.distances) {
            distances[r as usize] = d;
        }
        true
    }

    /// The entries beyond the `capacity` smallest keys `(!distance key, row)` into `dropped`
    /// (their positions third), for many of them: the key `t` at rank `capacity` of the
    /// distance keys alone is selected; keys below it are kept, keys above it dropped, and of
    /// the keys equal to it the earliest rows fill what the capacity leaves.
    fn drop_beyond_threshold(
        distances: &[f64],
        front: &[u32],
        capacity: usize,
        rank_keys: &mut Vec<u64>,
        dropped: &mut Vec<(u64, u32, u32)>,
    ) {
        rank_keys.clear();
        rank_keys.extend(distances.iter().map(|d| !total_order_key(*d)));
        let threshold = *rank_keys.select_nth_unstable(capacity).1;
        let mut below = 0;
        let mut ties = Vec::new();
        for (s, (d, &r)) in distances.iter().zip(front).enumerate() {
            let key = !total_order_key(*d);
            if key < threshold {
                below += 1;
            } else if key > threshold {
                dropped.push((key, r, s as u32));
            } else {
                ties.push((r, s as u32));
            }
        }
        // Of the ties, the first `capacity - below` rows stay.
        ties.sort_unstable();
        dropped.extend(
            ties[capacity - below..]
                .iter()
                .map(|&(r, s)| (threshold, r, s)),
        );
    }

    /// [`crowding_along_strict_front`] on the front's values in its order.
    pub(super) fn distances_along_strict_front(
        values: &[[f64; 2]],
        distances: &mut Vec<f64>,
    ) -> bool {
        let l = values.len();
        if l <= 2 {
            return false;
        }
        // Strictly rising `f1` and falling `f2` keys; for finite values `<` is the keys'
        // order, so only values that compare equal need their keys.
        let strict = |a: [f64; 2], b: [f64; 2]| {
            (a[0] < b[0] && a[1] > b[1]) || {
                let (a, b) = (keys(&a), keys(&b));
                a.0 < b.0 && a.1 > b.1
            }
        };
        if !strict(values[0], values[1]) {
            return false;
        }
        let (first, last) = (values[0], values[l - 1]);
        let range_1 = last[0] - first[0];
        let range_2 = first[1] - last[1];
        // The buffer is sized once (the ends' infinite distances in place) and the inner
        // distances written over it, rather than pushed one by one.
        distances.clear();
        distances.resize(l, f64::INFINITY);
        // The common case, every neighbour strict by its values (one pass without branches):
        // then `strict` holds for every pair the loop below would test, and the distances are
        // the same terms without a test per member.
        let strict_by_values = values.windows(2).fold(true, |all, w| {
            all & (w[0][0] < w[1][0]) & (w[0][1] > w[1][1])
        });
        if strict_by_values && range_1 > 0.0 && range_2 > 0.0 {
            for (d, w) in distances[1..l - 1].iter_mut().zip(values.windows(3)) {
                // `strict_distance`'s sum with both terms: `(0 + a) + b`, in that order.
                *d = 0.0 + (w[2][0] - w[0][0]) / range_1 + (w[0][1] - w[2][1]) / range_2;
            }
            return true;
        }
        for (d, w) in distances[1..l - 1].iter_mut().zip(values.windows(3)) {
            if !strict(w[1], w[2]) {
                return false;
            }
            *d = strict_distance(w[0], w[2], range_1, range_2);
        }
        true
    }

    /// The truncation of a front that is not strict, through the merge's buffers (every
    /// merged row's values and keys, the kept rows in increasing order).
    fn truncate_through_rows(
        reserve: &Population,
        new: NewPositions<'_>,
        capacity: usize,
        scratch: &mut FeasibleScratch2d,
    ) {
        let total = reserve.len() + new.rows.len();
        gather_values(reserve, new, scratch);
        scratch.keep.clear();
        scratch.keep.resize(total, false);
        for &r in &scratch.front {
            scratch.keep[r as usize] = true;
        }
        scratch.indices.clear();
        scratch
            .indices
            .extend((0..total as u32).filter(|&r| scratch.keep[r as usize]));
        super::truncate(capacity, scratch);
        let FeasibleScratch2d {
            front,
            front_values,
            indices,
            keep,
            ..
        } = scratch;
        keep.clear();
        keep.resize(total, false);
        for &r in indices.iter() {
            keep[r as usize] = true;
        }
        let mut slot = 0;
        front_values.retain(|_| {
            slot += 1;
            keep[front[slot - 1] as usize]
        });
        front.retain(|&r| keep[r as usize]);
    }

    /// Keeps the front's rows in `reserve` (the set's rows compacted in place, the kept new
    /// rows appended in row order) and records the next update's state.
    fn compact(reserve: &mut Population, new: NewPositions<'_>, scratch: &mut FeasibleScratch2d) {
        let n = reserve.len();
        let FeasibleScratch2d {
            order,
            front,
            front_values,
            sorted_values,
            indices,
            position,
            keep,
            ..
        } = scratch;
        keep.clear();
        keep.resize(n, false);
        indices.clear();
        for &r in front.iter() {
            if (r as usize) < n {
                keep[r as usize] = true;
            } else {
                indices.push(r);
            }
        }
        indices.sort_unstable();
        reserve.retain(|r| keep[r]);
        position.clear();
        position.resize(n + new.rows.len(), u32::MAX);
        let mut next = 0;
        for (p, &k) in position.iter_mut().zip(keep.iter()) {
            *p = next;
            next += u32::from(k);
        }
        for &r in indices.iter() {
            reserve.push_row_of(new.population, new.rows[r as usize - n]);
            position[r as usize] = next;
            next += 1;
        }
        order.clear();
        order.extend(front.iter().map(|&r| position[r as usize]));
        std::mem::swap(sorted_values, front_values);
        finish(reserve, scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The general path's distances of `front` (rows `0..l` in the front's order, positions
    /// equal to rows), read in the front's order.
    fn general_distances(front: &[u32], values: &[[f64; 2]], keys: &[(u64, u64)]) -> Vec<f64> {
        let mut by_first = front.to_vec();
        let mut by_second = Vec::new();
        let mut distances = Vec::new();
        crowding_from_front_order(
            front.len(),
            |p, k| values[p as usize][k],
            |p, k| {
                let pair = keys[p as usize];
                (if k == 0 { pair.0 } else { pair.1 }, p)
            },
            FrontOrders {
                by_first: &mut by_first,
                by_second: &mut by_second,
            },
            &mut distances,
        );
        front.iter().map(|&r| distances[r as usize]).collect()
    }

    /// A hand-computed front: (0, 4), (1, 2), (3, 1), (4, 0); ranges 4 and 4.
    #[test]
    fn strict_front_distances_by_hand() {
        let values = [[3.0, 1.0], [0.0, 4.0], [4.0, 0.0], [1.0, 2.0]];
        let keys: Vec<_> = values.iter().map(|f| self::keys(f)).collect();
        let front = [1, 3, 0, 2];
        let mut distances = Vec::new();
        assert!(crowding_along_strict_front(
            &front,
            &values,
            &keys,
            &mut distances
        ));
        // (1, 2): (3 - 0) / 4 + (4 - 1) / 4; (3, 1): (4 - 1) / 4 + (2 - 0) / 4.
        assert_eq!(distances, [f64::INFINITY, 1.5, 1.25, f64::INFINITY]);
        // Equal f1 keys are not strict: the general path takes over.
        let values = [[0.0, 4.0], [0.0, 4.0], [1.0, 0.0]];
        let keys: Vec<_> = values.iter().map(|f| self::keys(f)).collect();
        assert!(!crowding_along_strict_front(
            &[0, 1, 2],
            &values,
            &keys,
            &mut distances
        ));
        assert!(!crowding_along_strict_front(
            &[0, 2],
            &values,
            &keys,
            &mut distances
        ));
        // The incremental update's form: by hand, strict only by the keys (-0.0 before 0.0),
        // and not strict.
        let mut along = Vec::new();
        let by_hand = [[0.0, 4.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]];
        assert!(incremental::distances_along_strict_front(
            &by_hand, &mut along
        ));
        assert_eq!(along, [f64::INFINITY, 1.5, 1.25, f64::INFINITY]);
        let signed = [[-0.0, 2.0], [0.0, 1.0], [1.0, 0.0]];
        assert!(incremental::distances_along_strict_front(
            &signed, &mut along
        ));
        // (1 - (-0)) / 1 + (2 - 0) / 2.
        assert_eq!(along, [f64::INFINITY, 2.0, f64::INFINITY]);
        assert!(!incremental::distances_along_strict_front(
            &values, &mut along
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// On strict fronts (signed zeros side by side included) the one-pass distances are
        /// the general path's, bit for bit, whatever the rows' order.
        #[test]
        fn strict_front_distances_are_the_general_ones(
            first in proptest::collection::btree_set(-20i32..20, 3..40),
            second in proptest::collection::btree_set(-20i32..20, 3..40),
            scale in prop_oneof![Just(1.0), Just(0.731), Just(1e-3)],
            negative_zero in proptest::bool::ANY,
            seed in 0u64..1000,
        ) {
            let l = first.len().min(second.len());
            let value = |v: i32| if v == 0 && negative_zero { -0.0 } else { f64::from(v) * scale };
            let f1: Vec<f64> = first.iter().take(l).map(|&v| value(v)).collect();
            let f2: Vec<f64> = second.iter().take(l).rev().map(|&v| value(v)).collect();
            // Rows in a shuffled order: front[s] is the row of the front's s-th point.
            let mut front: Vec<u32> = (0..l as u32).collect();
            let mut state = seed;
            for i in (1..l).rev() {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                front.swap(i, (state >> 33) as usize % (i + 1));
            }
            let mut values = vec![[0.0; 2]; l];
            for (s, &r) in front.iter().enumerate() {
                values[r as usize] = [f1[s], f2[s]];
            }
            let keys: Vec<_> = values.iter().map(|f| self::keys(f)).collect();
            let mut distances = Vec::new();
            let strict = crowding_along_strict_front(&front, &values, &keys, &mut distances);
            // -0.0 and +0.0 have distinct keys; with the scale they never meet in one column.
            prop_assert!(strict);
            let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&distances), bits(&general_distances(&front, &values, &keys)));
            // The incremental update's form, on the values in the front's order: the same bits.
            let in_order: Vec<[f64; 2]> = front.iter().map(|&r| values[r as usize]).collect();
            let mut along = Vec::new();
            prop_assert!(incremental::distances_along_strict_front(&in_order, &mut along));
            prop_assert_eq!(bits(&along), bits(&distances));
        }
    }
}
