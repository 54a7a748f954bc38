//! An exact index of the feasible reserve set for the dominance part of rules (a) and (b)
//! (Section 5.1.3 (2)), for any number of objectives.
//!
//! The verdict of a candidate `c` asks two existence questions of the set: does `c` dominate
//! some member (rule (a)), and, if not, does some member dominate `c`? The answers do not
//! depend on the order in which members are visited, so any exact index gives the scan's
//! verdicts. This one is a tree of bounding boxes: the members are split recursively at the
//! median of the objective of widest spread (relative to the set's), down to leaves of at most
//! [`LEAF_SIZE`] members, each node holding the componentwise minimum and maximum of its
//! members. Every member of a node satisfies `min <= m <= max` componentwise, so
//!
//! - no member of the node can be dominated by `c` when `c_k > max_k` for some `k` (then
//!   `m_k < c_k`);
//! - no member of the node can dominate `c` when `c_k < min_k` for some `k` (then
//!   `m_k > c_k`);
//!
//! and a node failing both is skipped with its subtree. The tests are strict comparisons, so a
//! NaN coordinate of the candidate never prunes; a node with a NaN member coordinate gets the
//! box `[-inf, +inf]` in that objective, which never prunes either; `-0.0` and `0.0` compare
//! equal under `<` and `>` as in the member tests; infinite coordinates order as any other.
//! Visited members are compared by [`pareto_compare`], whose verdicts are those of
//! [`crate::dominance::pareto_dominates`] both ways.

use crate::dominance::{Dominance, pareto_compare};
use crate::population::Population;

use crate::bbcmopso::reference::reserve::InfeasibleVerdict;

/// The largest number of members in a leaf.
pub(crate) const LEAF_SIZE: usize = 12;

/// A node of the tree, in preorder: its members are `points[start * m..end * m]`, its box is
/// `boxes[node * 2m..]` (`m` minima, then `m` maxima), and `next` is the node after its
/// subtree (where a pruned or scanned node sends the walk).
#[derive(Debug, Clone, Copy)]
struct Node {
    start: u32,
    end: u32,
    next: u32,
    leaf: bool,
}

/// The index of one set: rebuilt for each feasible reserve set ([`DominanceIndex::rebuild`]),
/// its buffers kept between updates.
#[derive(Debug, Clone, Default)]
pub(crate) struct DominanceIndex {
    num_objectives: usize,
    /// The members' objective vectors in leaf order, `m` values each.
    points: Vec<f64>,
    nodes: Vec<Node>,
    boxes: Vec<f64>,
    /// Build buffers: the members' rows being partitioned, and the spread normaliser.
    order: Vec<u32>,
    scale: Vec<f64>,
}

impl DominanceIndex {
    /// Indexes the objective vectors of `set`'s rows.
    pub(crate) fn rebuild(&mut self, set: &Population) {
        let m = set.num_objectives();
        let n = set.len();
        self.num_objectives = m;
        self.nodes.clear();
        self.boxes.clear();
        self.points.clear();
        self.order.clear();
        self.order.extend(0..n as u32);
        if n == 0 {
            return;
        }
        let objectives = set.all_objectives();
        // The set's spread per objective, to compare spreads across objectives of different
        // units (only the choice of the split objective depends on it).
        self.scale.clear();
        append_bounds(objectives, m, &self.order, &mut self.scale);
        let (low, high) = self.scale.split_at_mut(m);
        for (a, &b) in low.iter_mut().zip(&*high) {
            let range = b - *a;
            *a = if range.is_finite() && range > 0.0 {
                1.0 / range
            } else {
                0.0
            };
        }
        self.scale.truncate(m);
        self.build(objectives, 0, n);
        self.points.reserve(n * m);
        for &r in &self.order {
            let r = r as usize;
            self.points
                .extend_from_slice(&objectives[r * m..(r + 1) * m]);
        }
    }

    /// Builds the subtree of the rows `order[start..end]` in preorder.
    fn build(&mut self, objectives: &[f64], start: usize, end: usize) {
        let m = self.num_objectives;
        let node = self.nodes.len();
        append_bounds(objectives, m, &self.order[start..end], &mut self.boxes);
        let leaf = end - start <= LEAF_SIZE;
        self.nodes.push(Node {
            start: start as u32,
            end: end as u32,
            next: 0,
            leaf,
        });
        if !leaf {
            let (low, high) = self.boxes[node * 2 * m..].split_at(m);
            // The objective of widest relative spread (the first among equals; NaN and
            // infinite spreads count as zero).
            let mut split = 0;
            let mut widest = 0.0;
            for k in 0..m {
                let spread = (high[k] - low[k]) * self.scale[k];
                if spread > widest {
                    widest = spread;
                    split = k;
                }
            }
            let middle = start + (end - start) / 2;
            self.order[start..end].select_nth_unstable_by(middle - start, |&a, &b| {
                objectives[a as usize * m + split].total_cmp(&objectives[b as usize * m + split])
            });
            self.build(objectives, start, middle);
            self.build(objectives, middle, end);
        }
        self.nodes[node].next = self.nodes.len() as u32;
    }

    /// The dominance verdict of `candidate` against the indexed set: the scan's
    /// ([`super::dominance_verdict`]) for any set and candidate.
    pub(crate) fn verdict(&self, candidate: &[f64]) -> Option<InfeasibleVerdict> {
        let m = self.num_objectives;
        let mut dominated = false;
        let mut node = 0;
        while let Some(&Node {
            start,
            end,
            next,
            leaf,
        }) = self.nodes.get(node)
        {
            let bounds = &self.boxes[node * 2 * m..(node + 1) * 2 * m];
            let (low, high) = bounds.split_at(m);
            // Some member may be dominated by the candidate / may dominate it.
            let may_dominate = !candidate.iter().zip(high).any(|(c, h)| c > h);
            let may_be_dominated = !dominated && !candidate.iter().zip(low).any(|(c, l)| c < l);
            if !may_dominate && !may_be_dominated {
                node = next as usize;
                continue;
            }
            if !leaf {
                node += 1;
                continue;
            }
            let members = &self.points[start as usize * m..end as usize * m];
            for member in members.chunks_exact(m) {
                match pareto_compare(candidate, member) {
                    Dominance::FirstDominates => {
                        return Some(InfeasibleVerdict::DominatesFeasible);
                    }
                    Dominance::SecondDominates => dominated = true,
                    Dominance::NonDominated => {}
                }
            }
            node = next as usize;
        }
        dominated.then_some(InfeasibleVerdict::Dominated)
    }
}

/// Appends to `out` the componentwise minimum and then maximum of the rows `rows` (`-inf` and
/// `+inf` in an objective where some row is NaN, so that the box prunes nothing there).
fn append_bounds(objectives: &[f64], m: usize, rows: &[u32], out: &mut Vec<f64>) {
    let base = out.len();
    out.resize(base + m, f64::INFINITY);
    out.resize(base + 2 * m, f64::NEG_INFINITY);
    let (low, high) = out[base..].split_at_mut(m);
    for &r in rows {
        let point = &objectives[r as usize * m..(r as usize + 1) * m];
        for ((&v, l), h) in point.iter().zip(low.iter_mut()).zip(high.iter_mut()) {
            if v.is_nan() {
                *l = f64::NEG_INFINITY;
                *h = f64::INFINITY;
            } else {
                if v < *l {
                    *l = v;
                }
                if v > *h {
                    *h = v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bbcmopso::reference::reserve::dominance_verdict;
    use crate::dominance::pareto_dominates;
    use proptest::prelude::*;

    /// A coordinate from a small grid, so that ties are frequent: -3 stands for -0.0, 8 and 9
    /// for -inf and +inf, 10 for NaN (when allowed).
    fn coordinate(v: i32, nan: bool) -> f64 {
        match v {
            -3 => -0.0,
            8 => f64::NEG_INFINITY,
            9 => f64::INFINITY,
            10 if nan => f64::NAN,
            10 => 0.0,
            _ => f64::from(v),
        }
    }

    fn population(m: usize, rows: &[Vec<f64>]) -> Population {
        let mut p = Population::new(1, m, 0);
        for (i, f) in rows.iter().enumerate() {
            p.push(&[i as f64], f, &[], 0.0).unwrap();
        }
        p
    }

    fn grid_rows(m: usize, values: &[i32], nan: bool) -> Vec<Vec<f64>> {
        values
            .chunks_exact(m)
            .map(|c| c.iter().map(|&v| coordinate(v, nan)).collect())
            .collect()
    }

    fn check_all(
        set: &Population,
        candidates: &[Vec<f64>],
    ) -> std::result::Result<(), TestCaseError> {
        let mut index = DominanceIndex::default();
        index.rebuild(set);
        for c in candidates {
            prop_assert_eq!(
                index.verdict(c),
                dominance_verdict(c, set),
                "candidate {:?}",
                c
            );
        }
        // The set's own members, their copies among them.
        for j in 0..set.len() {
            let c = set.objectives(j);
            prop_assert_eq!(
                index.verdict(c),
                dominance_verdict(c, set),
                "member {:?}",
                c
            );
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Any set (dominated members, copies, signed zeros, infinities, NaN) and candidates on
        /// the same grid: the index's verdict is the scan's.
        #[test]
        fn index_verdict_is_the_scans_on_any_set(
            m in 1usize..7,
            set in proptest::collection::vec(-3i32..11, 0..600),
            candidates in proptest::collection::vec(-3i32..11, 0..120),
            nan in proptest::bool::ANY,
        ) {
            let rows = grid_rows(m, &set, nan);
            check_all(&population(m, &rows), &grid_rows(m, &candidates, nan))?;
        }

        /// Mutually non-dominated sets (the feasible reserve set's shape) large enough for a
        /// deep tree, with copies: the index's verdict is the scan's.
        #[test]
        fn index_verdict_is_the_scans_on_a_front(
            m in 3usize..7,
            set in proptest::collection::vec(-3i32..8, 0..2400),
            candidates in proptest::collection::vec(-3i32..8, 0..300),
            copies in 0usize..20,
        ) {
            let all = grid_rows(m, &set, false);
            let mut front: Vec<Vec<f64>> = all
                .iter()
                .filter(|p| !all.iter().any(|q| pareto_dominates(q, p)))
                .cloned()
                .collect();
            let extra: Vec<Vec<f64>> = front.iter().take(copies).cloned().collect();
            front.extend(extra);
            check_all(&population(m, &front), &grid_rows(m, &candidates, false))?;
        }

        /// Real-valued points on a curved front (a sphere's orthant, as DTLZ2's) with
        /// candidates inside, outside and on it.
        #[test]
        fn index_verdict_is_the_scans_on_a_sphere(
            m in 3usize..7,
            directions in proptest::collection::vec(proptest::collection::vec(0.01f64..1.0, 6), 1..400),
            radii in proptest::collection::vec(0.9f64..1.1, 50),
        ) {
            let unit = |d: &[f64]| -> Vec<f64> {
                let d = &d[..m];
                let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
                d.iter().map(|x| x / norm).collect()
            };
            let front: Vec<Vec<f64>> = directions.iter().map(|d| unit(d)).collect();
            let candidates: Vec<Vec<f64>> = directions
                .iter()
                .zip(radii.iter().cycle())
                .map(|(d, r)| unit(d).iter().rev().map(|x| x * r).collect())
                .collect();
            check_all(&population(m, &front), &candidates)?;
        }
    }

    /// Hand-made cases: an empty set, a set of one, and a candidate equal to a member.
    #[test]
    fn index_small_cases() {
        let mut index = DominanceIndex::default();
        let empty = Population::new(1, 3, 0);
        index.rebuild(&empty);
        assert_eq!(index.verdict(&[0.0, 0.0, 0.0]), None);
        let one = population(3, &[vec![1.0, 1.0, 1.0]]);
        index.rebuild(&one);
        assert_eq!(
            index.verdict(&[0.0, 1.0, 1.0]),
            Some(InfeasibleVerdict::DominatesFeasible)
        );
        assert_eq!(
            index.verdict(&[1.0, 2.0, 1.0]),
            Some(InfeasibleVerdict::Dominated)
        );
        assert_eq!(index.verdict(&[1.0, -0.0, 2.0]), None);
        assert_eq!(index.verdict(&[1.0, 1.0, 1.0]), None);
    }
}
