//! The first front of the general feasible update's union (Section 5.1.3 (1): the rows of the
//! reserve set and the candidates that no row Pareto-dominates), the rows that front 0 of
//! [`NonDominatedSorting`](crate::sorting::NonDominatedSorting) holds, without ranking the
//! other rows.
//!
//! The sorting (ENS-SS) visits the rows in lexicographic order by [`f64::total_cmp`] and puts
//! a row in front 0 when no front-0 row before it dominates it. [`FirstFront`] makes the same
//! visit with one saving: the rows of a reserve set whose values are, bit for bit, the set that
//! a general update left last (remembered here) are not tested against each other. Such a set
//! is a subset of the front 0 of the last union, so none of its rows dominates a row after it
//! in lexicographic order (a relation between the values, which holds in any subset and any
//! row numbering); each of its rows is tested against the candidates kept before it only.
//! Every other row is tested as the sorting tests it; the order in which the kept rows are
//! tried does not change whether one dominates.

use std::cmp::Ordering;

use crate::dominance::pareto_dominates;
use crate::sorting::{lexicographic, total_order_key};

/// The buffers of the first-front search and the set it left last.
#[derive(Debug, Clone, Default)]
pub(crate) struct FirstFront {
    /// The objective values (bits) of the set the last general update left.
    left: Vec<u64>,
    /// Number of objectives of `left`.
    left_objectives: usize,
    /// `(total_order_key(f_1), row)` in increasing order, then the runs of equal first keys
    /// ordered by the whole vector.
    keys: Vec<u128>,
    order: Vec<usize>,
    /// The objective vectors of the kept rows of the set and of the candidates, `m` values
    /// each, in the order they were kept.
    kept_set: Vec<f64>,
    kept_new: Vec<f64>,
}

impl FirstFront {
    /// Appends to `front` the rows of front 0 of `objectives` (`n` rows of `m` values, no NaN,
    /// `m >= 1`), in lexicographic order; the first `set_len` rows are the reserve set's.
    pub(crate) fn find(
        &mut self,
        objectives: &[f64],
        m: usize,
        set_len: usize,
        front: &mut Vec<usize>,
    ) {
        let n = objectives.len() / m;
        let set_len = if self.is_left_set(&objectives[..set_len.min(n) * m], m) {
            set_len.min(n)
        } else {
            0
        };
        self.lexicographic_order(objectives, m, n);
        self.kept_set.clear();
        self.kept_new.clear();
        let row = |i: usize| &objectives[i * m..(i + 1) * m];
        // The latest kept rows first, as the sorting tries them (the likeliest dominators).
        let dominated_by =
            |kept: &[f64], x: &[f64]| kept.rchunks_exact(m).any(|q| pareto_dominates(q, x));
        for &i in &self.order {
            let x = row(i);
            if dominated_by(&self.kept_new, x) {
                continue;
            }
            if i < set_len {
                self.kept_set.extend_from_slice(x);
            } else if !dominated_by(&self.kept_set, x) {
                self.kept_new.extend_from_slice(x);
            } else {
                continue;
            }
            front.push(i);
        }
    }

    /// Remembers `objectives` (`m` values a row) as the set the last update left.
    pub(crate) fn remember(&mut self, objectives: &[f64], m: usize) {
        self.left.clear();
        self.left.extend(objectives.iter().map(|v| v.to_bits()));
        self.left_objectives = m;
    }

    /// Whether `objectives` are, bit for bit, the set remembered last.
    fn is_left_set(&self, objectives: &[f64], m: usize) -> bool {
        m == self.left_objectives
            && objectives.len() == self.left.len()
            && objectives
                .iter()
                .zip(&self.left)
                .all(|(v, &bits)| v.to_bits() == bits)
    }

    /// Fills `order` with the rows in lexicographic order (ties by row): integer keys of the
    /// first objective sorted, then each run of equal first objectives by the whole vector.
    fn lexicographic_order(&mut self, objectives: &[f64], m: usize, n: usize) {
        let row = |i: usize| &objectives[i * m..(i + 1) * m];
        self.keys.clear();
        self.keys.extend(
            (0..n).map(|i| (u128::from(total_order_key(objectives[i * m])) << 64) | i as u128),
        );
        self.keys.sort_unstable();
        self.order.clear();
        self.order
            .extend(self.keys.iter().map(|&k| k as u64 as usize));
        let mut start = 0;
        while start < n {
            let first = self.keys[start] >> 64;
            let mut end = start + 1;
            while end < n && self.keys[end] >> 64 == first {
                end += 1;
            }
            if end - start > 1 {
                self.order[start..end]
                    .sort_unstable_by(|&a, &b| lexicographic(row(a), row(b)).then(a.cmp(&b)));
            }
            start = end;
        }
        debug_assert!(self.order.windows(2).all(|w| {
            lexicographic(row(w[0]), row(w[1])).then(w[0].cmp(&w[1])) == Ordering::Less
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sorting::NonDominatedSorting;
    use proptest::prelude::*;

    fn sorted_front(objectives: &[f64], m: usize) -> Vec<usize> {
        let mut sorting = NonDominatedSorting::new();
        sorting.sort(objectives, m).unwrap();
        if sorting.num_fronts() == 0 {
            return Vec::new();
        }
        let mut front = sorting.front(0).to_vec();
        front.sort_unstable();
        front
    }

    fn found_front(
        search: &mut FirstFront,
        objectives: &[f64],
        m: usize,
        set_len: usize,
    ) -> Vec<usize> {
        let mut front = Vec::new();
        search.find(objectives, m, set_len, &mut front);
        front.sort_unstable();
        front
    }

    /// Small integer coordinates (copies and ties in every objective), -0.0 for one of them.
    fn value() -> impl Strategy<Value = f64> {
        (-2i32..5).prop_map(|v| if v == -2 { -0.0 } else { f64::from(v) })
    }

    fn rows(m: usize, max: usize) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(proptest::collection::vec(value(), m), 0..max)
            .prop_map(|rows| rows.concat())
    }

    proptest! {
        /// Any rows, no set remembered: the sorting's front 0.
        #[test]
        fn first_front_is_the_sortings(m in 1usize..7, seed_rows in rows(6, 60)) {
            let objectives: Vec<f64> = seed_rows.chunks_exact(6).flat_map(|r| r[..m].to_vec()).collect();
            let mut search = FirstFront::default();
            prop_assert_eq!(found_front(&mut search, &objectives, m, objectives.len() / m / 2), sorted_front(&objectives, m));
        }

        /// Sequences of updates: the set left (the front, truncated to its first rows, so that
        /// it is a subset of the last front) followed by new candidates; the sorting's front 0
        /// at every step, and the same after a foreign set of the same size.
        #[test]
        fn remembered_set_gives_the_sortings_front(
            m in 2usize..7,
            steps in proptest::collection::vec(rows(6, 40), 1..6),
            capacity in 1usize..30,
        ) {
            let mut search = FirstFront::default();
            let mut set: Vec<f64> = Vec::new();
            for step in &steps {
                let candidates: Vec<f64> = step.chunks_exact(6).flat_map(|r| r[..m].to_vec()).collect();
                let mut union = set.clone();
                union.extend_from_slice(&candidates);
                let set_len = set.len() / m;
                let found = found_front(&mut search, &union, m, set_len);
                prop_assert_eq!(&found, &sorted_front(&union, m));
                set = found.iter().take(capacity).flat_map(|&i| union[i * m..(i + 1) * m].to_vec()).collect();
                search.remember(&set, m);
            }
            // A foreign set (dominated rows among its rows) is not taken for the remembered one.
            if !set.is_empty() {
                let mut foreign = set.clone();
                foreign[0] += 1.0;
                foreign.extend_from_slice(&set[..m]);
                let set_len = foreign.len() / m;
                foreign.extend_from_slice(&set[..m]);
                prop_assert_eq!(found_front(&mut search, &foreign, m, set_len), sorted_front(&foreign, m));
            }
        }
    }

    /// Hand-computed: three objectives, a remembered set of two, candidates that dominate one
    /// member, copy another and are dominated.
    #[test]
    fn hand_computed_step() {
        let m = 3;
        let set = [1.0, 2.0, 3.0, 3.0, 2.0, 1.0];
        let mut search = FirstFront::default();
        search.remember(&set, m);
        let mut union = set.to_vec();
        // Row 2 dominates row 1; row 3 copies row 0; row 4 is dominated by row 0.
        union.extend_from_slice(&[3.0, 1.0, 1.0, 1.0, 2.0, 3.0, 2.0, 3.0, 4.0]);
        assert_eq!(found_front(&mut search, &union, m, 2), vec![0, 2, 3]);
        // Unremembered: the same rows.
        assert_eq!(
            found_front(&mut FirstFront::default(), &union, m, 2),
            vec![0, 2, 3]
        );
    }
}
