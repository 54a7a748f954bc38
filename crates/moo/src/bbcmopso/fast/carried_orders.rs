//! The reserve sets' copy removal and crowding truncation in linear-time passes, with the
//! results of the reference's plain versions ([`crate::bbcmopso::reference::reserve`]) bit for bit.
//!
//! - Copies (the rule of [`crate::bbcmopso::reference::reserve::discard_copies`]: a row that copies
//!   an earlier kept row goes) are
//!   found through an open-addressing table of the rows' 64-bit hashes instead of a sort of
//!   `(hash, position)` pairs: each row, in increasing order, is compared with the kept rows
//!   of equal hash before it, as there.
//! - The crowding distances ([`crate::crowding`]) need, per objective, the members' order by
//!   `(f_k, position)` in [`f64::total_cmp`] order: the unique `(total_order_key, position)`
//!   pairs sorted give exactly that order (a byte-wise radix sort was measured slower at 500
//!   to 1,000 points); the accumulation is the crate's, term for term.
//! - A set truncated at its last update keeps those orders ([`CarriedOrders`]): at the next
//!   update its surviving rows keep their relative order, so each objective's order is the
//!   filtered carried one merged with the sorted new rows (the filtered order checked in
//!   `O(n)`, the objective sorted afresh when the check fails).
//! - The `capacity` members of largest distance (ties to the earlier) are selected by
//!   `select_nth_unstable` on the unique `(!key(distance), position)` pairs and flagged, not
//!   sorted twice.

use crate::sorting::total_order_key;

/// Buffers of the passes, kept between iterations.
#[derive(Debug, Clone, Default)]
pub(crate) struct UpkeepScratch {
    /// The members' objective vectors gathered in member order.
    objectives: Vec<f64>,
    /// The buffers of one objective's order: one lane, or one per objective when the orders
    /// are found on rayon's pool ([`UpkeepScratch::parallel`]).
    lanes: Vec<OrderLane>,
    /// Whether the truncation may find its objective orders on rayon's pool (more than two
    /// objectives): each order is a pure function of the members, and the distances are
    /// accumulated in objective order afterwards, so the bits are the serial ones.
    pub(crate) parallel: bool,
    distances: Vec<f64>,
    ranking: Vec<(u64, u32)>,
    keep: Vec<bool>,
    /// The copy table (positions, `u32::MAX` for an empty slot) and the members' hashes.
    table: Vec<u32>,
    hashes: Vec<u64>,
    /// Per objective, the members' order (`m` blocks of `l`), each row's position among the
    /// members, and the new rows' keyed positions.
    orders: Vec<u32>,
    position: Vec<u32>,
}

/// The buffers of one objective's order of the members.
#[derive(Debug, Clone, Default)]
struct OrderLane {
    keys: Vec<u64>,
    /// The order by `(f_k, position)` of a sort.
    order: Vec<u32>,
    /// The carried order filtered to the surviving rows.
    spare: Vec<u32>,
    /// The new rows' keyed positions, or every member's for a sort.
    fresh: Vec<(u64, u32)>,
}

/// The per-objective orders of a set as its last truncation left it: block `k` of `orders`
/// holds the set's rows sorted by `(f_k, row)` in `total_cmp` order. An order is used only
/// where it is checked to sort the rows that remain at the next truncation.
#[derive(Debug, Clone, Default)]
pub(crate) struct CarriedOrders {
    num_objectives: usize,
    len: usize,
    orders: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

impl UpkeepScratch {
    /// The buffers [`crowding_distances`] sorts in: keys, order, keyed pairs.
    pub(crate) fn sort_buffers(&mut self) -> SortBuffers<'_> {
        if self.lanes.is_empty() {
            self.lanes.push(OrderLane::default());
        }
        let lane = &mut self.lanes[0];
        SortBuffers {
            keys: &mut lane.keys,
            order: &mut lane.order,
            pairs: &mut lane.fresh,
        }
    }
}

/// [`values_hash`] of a row's objective values, equal for copies (for the tests).
#[cfg(test)]
fn row_hash(set: &crate::population::Population, i: usize) -> u64 {
    values_hash(set.objectives(i), &[])
}

/// A 64-bit hash of the values `objectives` then `constraints` (either may be empty), equal
/// for equal values (`-0.0` is read as `0.0`, so values equal under `==` hash alike).
pub(crate) fn values_hash(objectives: &[f64], constraints: &[f64]) -> u64 {
    objectives
        .iter()
        .chain(constraints)
        .fold(0x243F_6A88_85A3_08D3, |h: u64, &v| {
            (h ^ (v + 0.0).to_bits())
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .rotate_left(29)
        })
}

/// Removes from `rows` (in increasing order) every row that copies an earlier kept one:
/// `hash(r)` must be equal for copies, `is_copy(earlier, later)` decides.
pub(crate) fn discard_copies(
    rows: &mut Vec<usize>,
    hash: impl Fn(usize) -> u64,
    is_copy: impl Fn(usize, usize) -> bool,
    scratch: &mut UpkeepScratch,
) {
    let UpkeepScratch {
        table,
        hashes,
        keep,
        ..
    } = scratch;
    let slots = (2 * rows.len()).next_power_of_two().max(16);
    let shift = 64 - slots.trailing_zeros();
    table.clear();
    table.resize(slots, EMPTY);
    hashes.clear();
    keep.clear();
    keep.resize(rows.len(), true);
    for (position, &row) in rows.iter().enumerate() {
        let h = hash(row);
        hashes.push(h);
        // Fibonacci hashing of the (already mixed) hash for the slot; linear probing.
        let mut slot = (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> shift) as usize;
        loop {
            let entry = table[slot];
            if entry == EMPTY {
                table[slot] = position as u32;
                break;
            }
            let entry = entry as usize;
            if hashes[entry] == h && is_copy(rows[entry], row) {
                keep[position] = false;
                break;
            }
            slot = (slot + 1) & (slots - 1);
        }
    }
    let mut position = 0;
    rows.retain(|_| {
        position += 1;
        keep[position - 1]
    });
}

/// Keeps in `rows` (in increasing order) the `capacity` rows of largest crowding distance
/// among `rows` (objective vectors `objectives(r)`, `m` values each), ties to the earlier row,
/// in increasing order.
///
/// With `carried = Some((orders, n))`, the rows below `n` are the `n` rows of a set whose
/// orders `orders` may hold from its last truncation (checked), and `orders` is left holding
/// the orders of the kept rows renumbered `0..` (or marked stale when nothing was truncated).
pub(crate) fn truncate_by_crowding<'a, F>(
    members: Members<'_, F>,
    capacity: usize,
    scratch: &mut UpkeepScratch,
    carried: Option<(&mut CarriedOrders, usize)>,
) where
    F: Fn(usize) -> &'a [f64],
{
    let Members {
        rows,
        num_objectives: m,
        objectives,
    } = members;
    if rows.len() <= capacity || capacity == 0 {
        if let Some((orders, _)) = carried {
            orders.len = usize::MAX;
        }
        if capacity == 0 {
            rows.clear();
        }
        return;
    }
    let l = rows.len();
    scratch.objectives.clear();
    for &r in rows.iter() {
        // Element by element: a copy call per row costs more than its few values.
        scratch
            .objectives
            .extend(objectives(r)[..m].iter().copied());
    }
    // Each old row's position among the members (rows below n come first, in row order, so
    // an old row's position orders it before every new one).
    let n = carried.as_ref().map_or(0, |(_, n)| *n);
    let first_new = rows.partition_point(|&r| r < n);
    let previous = carried
        .as_ref()
        .map(|(previous, _)| &**previous)
        .filter(|previous| {
            previous.num_objectives == m && previous.len == n && previous.orders.len() == m * n
        });
    if previous.is_some() {
        scratch.position.clear();
        scratch.position.resize(n, u32::MAX);
        for (p, &r) in rows[..first_new].iter().enumerate() {
            scratch.position[r] = p as u32;
        }
    }
    scratch.distances.clear();
    scratch.distances.resize(l, 0.0);
    objective_orders(scratch, previous, m, first_new);
    // Objective by objective, as the crate's crowding distance adds the terms.
    for (k, order) in scratch.orders.chunks_exact(l).enumerate() {
        accumulate(&scratch.objectives, m, k, order, &mut scratch.distances);
    }
    flag_largest(scratch, capacity);
    if let Some((carried, _)) = carried {
        carry_kept_orders(scratch, carried, m, capacity);
    }
    let keep = &scratch.keep;
    let mut slot = 0;
    rows.retain(|_| {
        slot += 1;
        keep[slot - 1]
    });
}

/// The rows a truncation reads: their objective vectors `objectives(r)`, `num_objectives`
/// values each.
pub(crate) struct Members<'r, F> {
    pub(crate) rows: &'r mut Vec<usize>,
    pub(crate) num_objectives: usize,
    pub(crate) objectives: F,
}

/// Fills `scratch.orders` with the members' order by `(f_k, position)` for every objective
/// `k` (block `k` of `l` positions), on rayon's pool when [`UpkeepScratch::parallel`] allows it
/// and there are more than two objectives (each order is a pure function of the members).
fn objective_orders(
    scratch: &mut UpkeepScratch,
    previous: Option<&CarriedOrders>,
    m: usize,
    first_new: usize,
) {
    let UpkeepScratch {
        objectives,
        lanes,
        parallel,
        distances,
        orders,
        position,
        ..
    } = scratch;
    let l = distances.len();
    let members = OrderInputs {
        gathered: objectives,
        m,
        previous,
        position,
        first_new,
    };
    // Every slot is written below: resized, not cleared (no zeroing but of new slots).
    orders.resize(m * l, 0);
    let pooled = *parallel && m > 2 && pool_has_threads();
    let wanted = if pooled { m } else { 1 };
    if lanes.len() < wanted {
        lanes.resize_with(wanted, OrderLane::default);
    }
    #[cfg(feature = "parallel")]
    if pooled {
        use rayon::prelude::*;
        orders
            .par_chunks_exact_mut(l)
            .zip(lanes.par_iter_mut())
            .enumerate()
            .for_each(|(k, (order, lane))| members.order_into(k, lane, order));
        return;
    }
    for (k, order) in orders.chunks_exact_mut(l).enumerate() {
        members.order_into(k, &mut lanes[0], order);
    }
}

/// Whether rayon's pool has more than one thread (never without the `parallel` feature).
fn pool_has_threads() -> bool {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads() > 1
    }
    #[cfg(not(feature = "parallel"))]
    {
        false
    }
}

/// What every objective's order of one truncation reads.
struct OrderInputs<'a> {
    /// The members' objective vectors in member order, `m` values each.
    gathered: &'a [f64],
    m: usize,
    /// The set's orders from its last truncation, if any, and each old row's position among
    /// the members (`u32::MAX` for one that left).
    previous: Option<&'a CarriedOrders>,
    position: &'a [u32],
    /// The members below this position are the set's old rows.
    first_new: usize,
}

impl OrderInputs<'_> {
    /// Writes to `out` (one slot per member) the members' order by `(f_k, position)`: the
    /// carried order of the old members merged with the sorted new ones when the carried order
    /// still sorts them, else by a sort.
    fn order_into(&self, k: usize, lane: &mut OrderLane, out: &mut [u32]) {
        let OrderLane {
            keys,
            order,
            spare,
            fresh,
        } = lane;
        let (m, l, first_new) = (self.m, out.len(), self.first_new);
        keys.clear();
        keys.extend((0..l).map(|j| total_order_key(self.gathered[j * m + k])));
        // The carried order of the old members, used when it sorts them: strictly increasing
        // in (key, position) and holding each of them (hence a permutation).
        let carried_order = self.previous.is_some_and(|previous| {
            let n = previous.len;
            filter_carried(
                &previous.orders[k * n..(k + 1) * n],
                self.position,
                keys,
                spare,
            ) && spare.len() == first_new
        });
        if carried_order {
            fresh.clear();
            fresh.extend((first_new..l).map(|p| (keys[p], p as u32)));
            fresh.sort_unstable();
            merge_sorted(spare, keys, fresh, out);
        } else {
            sorted_order(keys, order, fresh);
            out.copy_from_slice(order);
        }
    }
}

/// Filters the carried order `carried` (rows of the set) to the members' positions (`position`
/// of each old row, `u32::MAX` for one that left) into `spare`; `false` when a row is out of
/// range or the filtered order is not strictly increasing in `(key, position)`.
fn filter_carried(carried: &[u32], position: &[u32], keys: &[u64], spare: &mut Vec<u32>) -> bool {
    spare.clear();
    let mut last = None;
    for &r in carried {
        match position.get(r as usize) {
            None => return false,
            Some(&u32::MAX) => {}
            Some(&p) => {
                let keyed = (keys[p as usize], p);
                if last >= Some(keyed) {
                    return false;
                }
                last = Some(keyed);
                spare.push(p);
            }
        }
    }
    true
}

/// Writes to `out` (`old.len() + new.len()` slots) the merge of the old members' order `old`
/// with the new members' `(key, position)` pairs `new` (sorted), by `(key, position)`.
fn merge_sorted(old: &[u32], keys: &[u64], new: &[(u64, u32)], out: &mut [u32]) {
    let mut new = new.iter().peekable();
    let mut slots = out.iter_mut();
    let mut put = |p: u32| {
        if let Some(slot) = slots.next() {
            *slot = p;
        }
    };
    for &p in old {
        let old = (keys[p as usize], p);
        while let Some(&&next) = new.peek() {
            if next >= old {
                break;
            }
            put(next.1);
            new.next();
        }
        put(p);
    }
    for &(_, q) in new {
        put(q);
    }
}

/// Flags in `scratch.keep` the `capacity` members of largest distance, ties to the earlier:
/// the `capacity` smallest unique `(!key(distance), position)` pairs.
fn flag_largest(scratch: &mut UpkeepScratch, capacity: usize) {
    let UpkeepScratch {
        distances,
        ranking,
        keep,
        ..
    } = scratch;
    ranking.clear();
    ranking.extend(
        distances
            .iter()
            .enumerate()
            .map(|(j, d)| (!total_order_key(*d), j as u32)),
    );
    ranking.select_nth_unstable(capacity - 1);
    keep.clear();
    keep.resize(distances.len(), false);
    for &(_, j) in &ranking[..capacity] {
        keep[j as usize] = true;
    }
}

/// Leaves in `carried` the kept members' orders, renumbered by their rank among the kept.
fn carry_kept_orders(
    scratch: &mut UpkeepScratch,
    carried: &mut CarriedOrders,
    m: usize,
    capacity: usize,
) {
    let UpkeepScratch {
        keep,
        orders,
        position,
        ..
    } = scratch;
    position.clear();
    let mut next = 0;
    position.extend(keep.iter().map(|&k| {
        next += u32::from(k);
        next.wrapping_sub(1)
    }));
    carried.num_objectives = m;
    carried.len = capacity;
    carried.orders.clear();
    carried.orders.extend(
        orders
            .iter()
            .filter(|&&p| keep[p as usize])
            .map(|&p| position[p as usize]),
    );
}

/// Adds objective `k`'s terms to the crowding distances of the `l = order.len()` points of
/// `objectives` (`m` values each), given their order by `(f_k, position)`: the two boundary
/// points become infinite, each interior one adds `(next - previous) / range` unless the
/// range is zero (`crowding_distance_with_buffer` of the crate, term for term). Nothing for
/// `l <= 2` (every distance is then infinite).
fn accumulate(objectives: &[f64], m: usize, k: usize, order: &[u32], distances: &mut [f64]) {
    let l = order.len();
    if l <= 2 {
        return;
    }
    let value = |j: u32| objectives[j as usize * m + k];
    let first = order[0];
    let last = order[l - 1];
    distances[first as usize] = f64::INFINITY;
    distances[last as usize] = f64::INFINITY;
    let range = value(last) - value(first);
    if range <= 0.0 {
        return;
    }
    for w in order.windows(3) {
        let (previous, current, next) = (w[0], w[1], w[2]);
        // inf + finite stays inf, so boundary points of other objectives stay infinite.
        distances[current as usize] += (value(next) - value(previous)) / range;
    }
}

/// The sort buffers [`crowding_distances`] borrows.
pub(crate) struct SortBuffers<'a> {
    keys: &'a mut Vec<u64>,
    order: &'a mut Vec<u32>,
    pairs: &'a mut Vec<(u64, u32)>,
}

/// The crowding distances of the `l` points of `objectives` (`m` values each) within them,
/// into `distances`: `crate::crowding::crowding_distance_keyed` over all of them, bit for bit.
/// `sorted(k, order)` sees each objective's order by `(f_k, position)` (every objective, even
/// for `l <= 2`).
pub(crate) fn crowding_distances<F>(
    objectives: &[f64],
    m: usize,
    distances: &mut Vec<f64>,
    buffers: SortBuffers<'_>,
    mut sorted: F,
) where
    F: FnMut(usize, &[u32]),
{
    let SortBuffers { keys, order, pairs } = buffers;
    let l = objectives.len().checked_div(m).unwrap_or(0);
    distances.clear();
    distances.resize(l, 0.0);
    for k in 0..m {
        keys.clear();
        keys.extend((0..l).map(|j| total_order_key(objectives[j * m + k])));
        sorted_order(keys, order, pairs);
        sorted(k, order);
        accumulate(objectives, m, k, order, distances);
    }
    if l <= 2 {
        distances.fill(f64::INFINITY);
    }
}

/// Fills `order` with the positions `0..keys.len()` sorted by `(keys[p], p)` (through the
/// unique pairs, in `pairs`).
fn sorted_order(keys: &[u64], order: &mut Vec<u32>, pairs: &mut Vec<(u64, u32)>) {
    pairs.clear();
    pairs.extend(keys.iter().enumerate().map(|(p, &key)| (key, p as u32)));
    pairs.sort_unstable();
    order.clear();
    order.extend(pairs.iter().map(|&(_, p)| p));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bbcmopso::reference::reserve as reference;
    use crate::crowding::{CrowdingScratch, crowding_distance_keyed};
    use crate::population::Population;
    use proptest::prelude::*;

    /// A coordinate from a small grid, so that ties are frequent: -3 stands for -0.0, 8 and 9
    /// for -inf and +inf, 10 for NaN.
    fn coordinate(v: i32) -> f64 {
        match v {
            -3 => -0.0,
            8 => f64::NEG_INFINITY,
            9 => f64::INFINITY,
            10 => f64::NAN,
            _ => f64::from(v) * 0.731,
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// One inequality constraint: its negative grid values are all violation 0, so rows that
    /// differ only there are copies.
    const LAYOUT: reference::ConstraintLayout = reference::ConstraintLayout {
        num_inequality: 1,
        equality_tolerance: 0.0,
    };

    /// A population of `m` objectives and one constraint from grid values.
    fn population(m: usize, values: &[(Vec<i32>, i32)]) -> Population {
        let mut p = Population::new(1, m, 1);
        for (i, (f, g)) in values.iter().enumerate() {
            let f: Vec<f64> = f.iter().map(|&v| coordinate(v)).collect();
            p.push(&[i as f64], &f, &[coordinate(*g)], 1.0).unwrap();
        }
        p
    }

    fn rows_strategy() -> impl Strategy<Value = (usize, Vec<(Vec<i32>, i32)>)> {
        (1usize..7).prop_flat_map(|m| {
            (
                Just(m),
                proptest::collection::vec(
                    (proptest::collection::vec(-3i32..11, m), -3i32..3),
                    0..300,
                ),
            )
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// The order is the order of sorting `(key, position)`.
        #[test]
        fn sorted_order_is_the_sort(keys in proptest::collection::vec(
            prop_oneof![0u64..4, any::<u64>(), (0u64..4).prop_map(|k| k << 40)], 0..700)) {
            let mut order = Vec::new();
            sorted_order(&keys, &mut order, &mut Vec::new());
            let mut expected: Vec<u32> = (0..keys.len() as u32).collect();
            expected.sort_by_key(|&p| (keys[p as usize], p));
            prop_assert_eq!(order, expected);
        }

        /// The crowding distances are the crate's bit for bit (ties, signed zeros,
        /// infinities, NaN), and each order handed out sorts the objective.
        #[test]
        fn crowding_distances_are_the_crates((m, values) in rows_strategy()) {
            let set = population(m, &values);
            let l = set.len();
            let mut distances = Vec::new();
            let mut orders = Vec::new();
            crowding_distances(
                set.all_objectives(), m, &mut distances,
                SortBuffers { keys: &mut Vec::new(), order: &mut Vec::new(), pairs: &mut Vec::new() },
                |_, order| orders.push(order.to_vec()),
            );
            let members: Vec<usize> = (0..l).collect();
            let mut expected = vec![0.0; l];
            crowding_distance_keyed(
                set.all_objectives(), m, &members, &mut expected, &mut CrowdingScratch::default(),
            );
            prop_assert_eq!(bits(&distances), bits(&expected));
            prop_assert_eq!(orders.len(), m);
            for (k, order) in orders.iter().enumerate() {
                let mut sorted: Vec<u32> = (0..l as u32).collect();
                sorted.sort_by(|&a, &b| {
                    set.objectives(a as usize)[k]
                        .total_cmp(&set.objectives(b as usize)[k])
                        .then(a.cmp(&b))
                });
                prop_assert_eq!(order, &sorted);
            }
        }

        /// Copy removal and truncation keep the rows the sorting versions keep, in the same
        /// order, on a subset of the rows.
        #[test]
        fn discard_and_truncate_are_the_sorting_versions(
            (m, values) in rows_strategy(),
            capacity in 0usize..120,
            stride in 1usize..4,
        ) {
            let set = population(m, &values);
            let rows: Vec<usize> = (0..set.len()).step_by(stride).collect();
            let mut fast = rows.clone();
            let mut scratch = UpkeepScratch::default();
            discard_copies(
                &mut fast,
                |r| super::row_hash(&set, r),
                |a, b| reference::is_copy(&set, a, b, &LAYOUT),
                &mut scratch,
            );
            let mut slow = rows.clone();
            reference::discard_copies(&mut slow, |a, b| reference::is_copy(&set, a, b, &LAYOUT));
            prop_assert_eq!(&fast, &slow);
            let members = Members { rows: &mut fast, num_objectives: m, objectives: |r| set.objectives(r) };
            truncate_by_crowding(members, capacity, &mut scratch, None);
            reference::truncate_by_crowding(&set, &mut slow, capacity);
            prop_assert_eq!(fast, slow);
        }

        /// Truncations chained through carried orders (the kept rows, then new ones, as the
        /// infeasible update does) keep the oracle's rows, also when the carried orders belong
        /// to another set (`foreign`: detected, sorted afresh) or are stale.
        #[test]
        fn carried_orders_give_the_oracles_rows(
            (m, values) in rows_strategy(),
            (_, more) in rows_strategy(),
            capacity in 1usize..80,
            steps in 1usize..5,
            foreign in proptest::bool::ANY,
        ) {
            let mut scratch = UpkeepScratch::default();
            let mut carried = CarriedOrders::default();
            let more: Vec<(Vec<i32>, i32)> = more
                .into_iter()
                .map(|(mut f, g)| {
                    f.resize(m, 1);
                    (f, g)
                })
                .collect();
            let mut set = population(m, &[]);
            let pool = population(m, &[values, more].concat());
            for step in 0..steps {
                // The union: the set's rows, then a slice of the pool.
                let n = set.len();
                let mut union = set.clone();
                let from = (step * 37) % pool.len().max(1);
                for i in (from..pool.len()).take(90) {
                    union.push_from(&pool, i).unwrap();
                }
                if foreign && step == 1 {
                    // Another set of the same size under the carried orders.
                    union = pool.clone();
                    union.truncate(n.min(pool.len()));
                    for i in 0..pool.len().min(40) {
                        union.push_from(&pool, pool.len() - 1 - i).unwrap();
                    }
                }
                let rows: Vec<usize> = (0..union.len()).filter(|r| r % 5 != 2).collect();
                let mut fast = rows.clone();
                let members =
                    Members { rows: &mut fast, num_objectives: m, objectives: |r| union.objectives(r) };
                truncate_by_crowding(members, capacity, &mut scratch, Some((&mut carried, n)));
                let mut slow = rows;
                reference::truncate_by_crowding(&union, &mut slow, capacity);
                prop_assert_eq!(&fast, &slow, "step {}", step);
                set = union.select(&fast);
            }
        }
    }

    /// Rows with one hash but different values are both kept (the table compares values).
    #[test]
    fn equal_hashes_of_different_rows_are_not_copies() {
        let mut rows = vec![0, 1, 2, 3];
        let values = [1.0, 2.0, 1.0, 2.0];
        discard_copies(
            &mut rows,
            |_| 7,
            |a, b| values[a] == values[b],
            &mut UpkeepScratch::default(),
        );
        assert_eq!(rows, vec![0, 1]);
    }
}
