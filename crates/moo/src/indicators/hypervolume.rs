//! Hypervolume: exact for two objectives (sort and sweep, O(N log N)), three objectives (the
//! 3-D sweep of Beume, Fonseca, Lopez-Ibanez, Paquete and Vahrenhold, 2009, with a balanced
//! tree, O(N log N)) and any number (WFG, While, Bradstreet and Barone, 2012), and a seeded
//! Monte Carlo estimate.
//!
//! The hypervolume of a set is the Lebesgue measure of the region it dominates and that
//! dominates the reference point `r`: the union of the boxes `[p, r]`. Points that do not
//! strictly dominate `r` (some `p_m >= r_m`) add nothing and are ignored.

use super::validate::{finite_value, validate_point, validate_set};
use crate::error::{MooError, Result};
use crate::sorting::total_order_key;
use rand::Rng;
use std::cmp::Ordering;
use std::collections::BTreeMap;

/// Validates a front and its reference point; returns the points strictly better than the
/// reference point in every objective, as a flat row-major buffer, and the dimension.
pub(super) fn prepare<P: AsRef<[f64]>>(
    front: &[P],
    reference_point: &[f64],
) -> Result<(Vec<f64>, usize)> {
    let dimension = validate_set("front", front, None)?;
    validate_point("reference point", 0, reference_point, dimension)?;
    let mut flat = Vec::with_capacity(front.len() * dimension);
    for p in front {
        let p = p.as_ref();
        if p.iter().zip(reference_point).all(|(a, r)| a < r) {
            flat.extend_from_slice(p);
        }
    }
    Ok((flat, dimension))
}

fn expect_dimension(actual: usize, expected: usize) -> Result<()> {
    if actual == expected {
        Ok(())
    } else {
        Err(MooError::DimensionMismatch {
            what: "front point",
            expected,
            actual,
        })
    }
}

/// The exact hypervolume of `front` with respect to `reference_point`, by the fastest exact
/// method for its dimension: [`hypervolume_2d`], [`hypervolume_3d`], or [`hypervolume_wfg`]
/// for four objectives and more.
///
/// # Errors
/// See the [module documentation](super); the reference point must have the dimension of the
/// points.
pub fn hypervolume<P: AsRef<[f64]>>(front: &[P], reference_point: &[f64]) -> Result<f64> {
    let (flat, dimension) = prepare(front, reference_point)?;
    finite_value(
        "hypervolume",
        exact(flat, dimension, reference_point, Base::Fast),
    )
}

/// The exact hypervolume of a two-objective front: sort by `f1` and sweep, O(N log N).
///
/// # Errors
/// [`MooError::DimensionMismatch`] unless the points have two objectives; otherwise see
/// [`hypervolume`].
pub fn hypervolume_2d<P: AsRef<[f64]>>(front: &[P], reference_point: &[f64]) -> Result<f64> {
    let (flat, dimension) = prepare(front, reference_point)?;
    expect_dimension(dimension, 2)?;
    finite_value("hypervolume", sweep_2d(&flat, reference_point))
}

/// The exact hypervolume of a three-objective front by the 3-D sweep (Beume et al., 2009):
/// points in increasing `f3`, the 2-D non-dominated staircase of the points seen so far kept
/// in a balanced tree (`BTreeMap`) with its area updated on each insertion; O(N log N).
///
/// # Errors
/// [`MooError::DimensionMismatch`] unless the points have three objectives; otherwise see
/// [`hypervolume`].
pub fn hypervolume_3d<P: AsRef<[f64]>>(front: &[P], reference_point: &[f64]) -> Result<f64> {
    let (flat, dimension) = prepare(front, reference_point)?;
    expect_dimension(dimension, 3)?;
    finite_value("hypervolume", sweep_3d(&flat, reference_point))
}

/// The exact hypervolume by WFG (While, Bradstreet and Barone, 2012) for any number of
/// objectives: the sum of exclusive contributions of the points sorted by their last
/// objective, each computed from the non-dominated "limit set" one dimension down, with the
/// 2-D and 3-D sweeps as base cases. Exponential in the number of objectives in the worst case.
///
/// # Errors
/// See [`hypervolume`].
pub fn hypervolume_wfg<P: AsRef<[f64]>>(front: &[P], reference_point: &[f64]) -> Result<f64> {
    let (flat, dimension) = prepare(front, reference_point)?;
    finite_value(
        "hypervolume",
        exact(flat, dimension, reference_point, Base::Fast),
    )
}

/// The hypervolume of one-objective points (all better than `reference`): `r - min p`.
fn one_dimensional(flat: &[f64], reference: &[f64]) -> f64 {
    match flat.iter().copied().reduce(f64::min) {
        None => 0.0,
        Some(best) => reference[0] - best,
    }
}

/// A Monte Carlo estimate of the hypervolume with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HypervolumeEstimate {
    /// The estimate: the volume of the sampling box times the fraction of dominated samples.
    pub value: f64,
    /// Its standard error, `V sqrt(p (1 - p) / n)` for box volume `V` and dominated fraction
    /// `p`.
    pub standard_error: f64,
    /// The number of samples drawn.
    pub samples: usize,
}

/// A Monte Carlo estimate of the hypervolume: `samples` points drawn uniformly in the box
/// between the ideal point of the set (the componentwise minimum of the points that dominate
/// the reference point) and `reference_point`, each counted when some point of the set weakly
/// dominates it. Every draw comes from `rng`, so the same seed gives the same estimate.
///
/// # Errors
/// [`MooError::InvalidParameter`] when `samples` is 0; otherwise see [`hypervolume`].
pub fn hypervolume_monte_carlo<P, R>(
    front: &[P],
    reference_point: &[f64],
    samples: usize,
    rng: &mut R,
) -> Result<HypervolumeEstimate>
where
    P: AsRef<[f64]>,
    R: Rng + ?Sized,
{
    if samples == 0 {
        return Err(MooError::InvalidParameter {
            name: "samples",
            reason: "a Monte Carlo estimate needs at least one sample, got 0".into(),
        });
    }
    let (flat, dimension) = prepare(front, reference_point)?;
    if flat.is_empty() {
        return Ok(HypervolumeEstimate {
            value: 0.0,
            standard_error: 0.0,
            samples,
        });
    }
    let mut ideal = reference_point.to_vec();
    for p in flat.chunks_exact(dimension) {
        for (lo, &v) in ideal.iter_mut().zip(p) {
            *lo = lo.min(v);
        }
    }
    let volume: f64 = finite_value(
        "hypervolume (its sampling box)",
        ideal
            .iter()
            .zip(reference_point)
            .map(|(lo, hi)| hi - lo)
            .product(),
    )?;
    let mut sample = vec![0.0; dimension];
    let mut hits = 0usize;
    for _ in 0..samples {
        for ((s, lo), hi) in sample.iter_mut().zip(&ideal).zip(reference_point) {
            *s = lo + (hi - lo) * rng.random::<f64>();
        }
        let dominated = flat
            .chunks_exact(dimension)
            .any(|p| p.iter().zip(&sample).all(|(a, s)| a <= s));
        if dominated {
            hits += 1;
        }
    }
    let fraction = hits as f64 / samples as f64;
    Ok(HypervolumeEstimate {
        value: volume * fraction,
        standard_error: volume * (fraction * (1.0 - fraction) / samples as f64).sqrt(),
        samples,
    })
}

/// The hypervolume of `front` relative to that of `reference_front` (normally a dense sample
/// of the true front) with the same reference point: 1 for a front as good as the reference.
///
/// # Errors
/// [`MooError::InvalidParameter`] when the reference front has zero hypervolume (no point
/// dominates the reference point); otherwise see [`hypervolume`] (for either set).
pub fn normalized_hypervolume<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference_front: &[Q],
    reference_point: &[f64],
) -> Result<f64> {
    let reference_volume = hypervolume(reference_front, reference_point).map_err(|e| match e {
        MooError::Empty { .. } => MooError::Empty {
            what: "reference front",
        },
        other => other,
    })?;
    let volume = hypervolume(front, reference_point)?;
    if reference_volume <= 0.0 {
        return Err(MooError::InvalidParameter {
            name: "reference_point",
            reason: "no point of the reference front dominates the reference point, so its \
                     hypervolume is 0"
                .into(),
        });
    }
    Ok(volume / reference_volume)
}

/// Base cases of the exact recursion: the fast sweeps, or (for cross-checks in tests) plain
/// WFG down to one objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Base {
    Fast,
    #[cfg(test)]
    OneDimensional,
}

/// The exact hypervolume of the rows of `flat` (each strictly better than `reference`) by the
/// fastest method for their dimension, as [`hypervolume`] computes it after its checks.
pub(super) fn exact_volume(flat: Vec<f64>, dimension: usize, reference: &[f64]) -> f64 {
    exact(flat, dimension, reference, Base::Fast)
}

fn exact(flat: Vec<f64>, dimension: usize, reference: &[f64], base: Base) -> f64 {
    match (dimension, base) {
        // One objective: the length from the best point to the reference (0 for none).
        (1, _) => one_dimensional(&flat, reference),
        (2, Base::Fast) => sweep_2d(&flat, reference),
        (3, Base::Fast) => sweep_3d(&flat, reference),
        (_, Base::Fast) => Wfg::new(dimension).hypervolume(&flat, dimension, reference),
        #[cfg(test)]
        _ => wfg(flat, dimension, reference, base),
    }
}

/// Area dominated by 2-D points (all strictly better than `reference`), by a sweep in `f1`.
fn sweep_2d(flat: &[f64], reference: &[f64]) -> f64 {
    let mut points: Vec<[f64; 2]> = flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut level = reference[1];
    for [x, y] in points {
        if y < level {
            area += (reference[0] - x) * (level - y);
            level = y;
        }
    }
    area
}

/// A finite `f64` ordered by `total_cmp`, for the keys of the staircase.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Fronts up to this size are swept with the staircase in a sorted `Vec` (no allocation per
/// step, and a memmove of a few steps is cheaper than a tree's rebalancing); larger ones with
/// the `BTreeMap`, whose O(log N) steps keep the sweep O(N log N). Both give the same bits.
const STAIRCASE_VEC_LIMIT: usize = 1024;

/// Volume dominated by 3-D points (all strictly better than `reference`): [`Staircase`] or
/// [`sweep_3d_tree`] by size, the same sums in the same order.
fn sweep_3d(flat: &[f64], reference: &[f64]) -> f64 {
    if flat.len() / 3 <= STAIRCASE_VEC_LIMIT {
        Staircase::default().volume(flat, reference)
    } else {
        sweep_3d_tree(flat, reference)
    }
}

/// Volume dominated by 3-D points (all strictly better than `reference`).
///
/// Sweeping `f3` upwards, the cross-section at height `z` is the area dominated (within
/// `[.., r1] x [.., r2]`) by the projections of the points with `f3 <= z`. The projections'
/// non-dominated staircase is kept in a `BTreeMap` from `f1` to `f2` (increasing `f1`,
/// decreasing `f2`); inserting a point removes the steps it dominates and adds exactly the area
/// it uncovers, so each point costs O(log N) amortised.
fn sweep_3d_tree(flat: &[f64], reference: &[f64]) -> f64 {
    let mut points: Vec<[f64; 3]> = flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    points.sort_by(|a, b| a[2].total_cmp(&b[2]));
    let (r1, r2, r3) = (reference[0], reference[1], reference[2]);
    let mut staircase: BTreeMap<Key, f64> = BTreeMap::new();
    let mut area = 0.0;
    let mut volume = 0.0;
    let mut dominated_steps: Vec<(f64, f64)> = Vec::new();
    for (i, &[x, y, z]) in points.iter().enumerate() {
        area += insert_step(&mut staircase, &mut dominated_steps, x, y, r1, r2);
        let next_z = points.get(i + 1).map_or(r3, |p| p[2]);
        volume += area * (next_z - z);
    }
    volume
}

/// Inserts `(x, y)` into the staircase and returns the area it adds (0 when it is weakly
/// dominated by a step).
fn insert_step(
    staircase: &mut BTreeMap<Key, f64>,
    dominated_steps: &mut Vec<(f64, f64)>,
    x: f64,
    y: f64,
    r1: f64,
    r2: f64,
) -> f64 {
    // The step with the largest f1 <= x covers the point when its f2 <= y.
    if let Some((_, &step_y)) = staircase.range(..=Key(x)).next_back()
        && step_y <= y
    {
        return 0.0;
    }
    // The height of the staircase just left of x (r2 when nothing is to the left).
    let left_level = staircase
        .range(..Key(x))
        .next_back()
        .map_or(r2, |(_, &v)| v);
    // Steps at f1 >= x with f2 >= y are dominated by the new point; they are contiguous.
    dominated_steps.clear();
    let mut right_edge = r1;
    for (&Key(step_x), &step_y) in staircase.range(Key(x)..) {
        if step_y >= y {
            dominated_steps.push((step_x, step_y));
        } else {
            right_edge = step_x;
            break;
        }
    }
    // Area between the old staircase and the level y over [x, right_edge].
    let mut added = 0.0;
    let mut from = x;
    let mut level = left_level;
    for &(step_x, step_y) in dominated_steps.iter() {
        added += (step_x - from) * (level - y);
        from = step_x;
        level = step_y;
    }
    added += (right_edge - from) * (level - y);
    for &(step_x, _) in dominated_steps.iter() {
        staircase.remove(&Key(step_x));
    }
    staircase.insert(Key(x), y);
    added
}

/// Keeps the points (rows of `flat`) that no other point weakly dominates, dropping
/// duplicates. O(N^2 M), after sorting so that a point can only be dominated by earlier ones.
/// Kept as the oracle of [`non_dominated_into`] (tests).
///
/// The same points in the same order as the plain filter (`non_dominated_plain` in the tests,
/// checked by proptest), so WFG's sums are unchanged to the bit; faster because each row's
/// coordinate sum is computed once rather than at every comparison of the sort, the kept rows
/// are contiguous, and the kept row that covered the previous candidate is tried first (limit
/// sets hold long runs of points covered by the same row).
#[cfg(test)]
fn non_dominated(flat: &[f64], dimension: usize) -> Vec<f64> {
    let n = flat.len() / dimension;
    let row = |i: usize| &flat[i * dimension..(i + 1) * dimension];
    let mut order: Vec<(f64, usize)> = (0..n)
        .map(|i| {
            let sum: f64 = row(i).iter().sum();
            (sum, i)
        })
        .collect();
    // Stable, as the plain filter's sort: equal sums keep their input order.
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut kept: Vec<f64> = Vec::with_capacity(flat.len());
    let mut last_cover = 0;
    for &(_, i) in &order {
        let candidate = row(i);
        let covers = |k: usize| {
            kept[k * dimension..(k + 1) * dimension]
                .iter()
                .zip(candidate)
                .all(|(a, b)| a <= b)
        };
        let count = kept.len() / dimension;
        // With rows in increasing coordinate sum, a dominator (sum <= ours) comes first.
        let covered = (last_cover < count && covers(last_cover))
            || match (0..count).find(|&k| covers(k)) {
                Some(k) => {
                    last_cover = k;
                    true
                }
                None => false,
            };
        if !covered {
            kept.extend_from_slice(candidate);
        }
    }
    kept
}

/// WFG: `HV(S) = sum_i excl(p_i)`, points sorted by decreasing last objective, where the
/// exclusive volume of `p_i` with respect to the later points is
/// `(r_M - p_iM) * (inclhv(p_i') - HV(nds({max(p_i', p_j') : j > i})))` in the first `M - 1`
/// objectives (the later points are no worse than `p_i` in objective `M`, so every limit point
/// shares `p_iM`, and the slab factorises).
///
/// The recursion as first written (a new filter and new buffers at every step, the `BTreeMap`
/// staircase in 3-D), kept as the oracle of [`Wfg`] (tests) and as plain WFG down to one
/// objective ([`Base::OneDimensional`]).
#[cfg(test)]
fn wfg(flat: Vec<f64>, dimension: usize, reference: &[f64], base: Base) -> f64 {
    if flat.is_empty() {
        return 0.0;
    }
    if dimension == 1 {
        let best = flat.iter().copied().fold(f64::INFINITY, f64::min);
        return reference[0] - best;
    }
    if base == Base::Fast && dimension == 2 {
        return sweep_2d(&flat, reference);
    }
    if base == Base::Fast && dimension == 3 {
        return sweep_3d_tree(&flat, reference);
    }
    let reduced = dimension - 1;
    let points = non_dominated(&flat, dimension);
    let mut rows: Vec<&[f64]> = points.chunks_exact(dimension).collect();
    rows.sort_by(|a, b| b[reduced].total_cmp(&a[reduced]));
    let inclusive =
        |p: &[f64]| -> f64 { p.iter().zip(reference).map(|(a, r)| r - a).product::<f64>() };
    let mut total = 0.0;
    let mut limit = Vec::new();
    for (i, p) in rows.iter().enumerate() {
        let height = reference[reduced] - p[reduced];
        limit.clear();
        for q in &rows[i + 1..] {
            limit.extend(
                p[..reduced]
                    .iter()
                    .zip(&q[..reduced])
                    .map(|(a, b)| a.max(*b)),
            );
        }
        let limit_volume = if limit.is_empty() {
            0.0
        } else {
            wfg(
                non_dominated(&limit, reduced),
                reduced,
                &reference[..reduced],
                base,
            )
        };
        total += height * (inclusive(&p[..reduced]) - limit_volume);
    }
    total
}

/// The staircase of the 3-D sweep in a sorted `Vec`, with the sweep's buffers: the same steps,
/// the same areas added in the same order as [`sweep_3d_tree`]'s `BTreeMap`.
#[derive(Debug, Default)]
struct Staircase {
    /// Steps `(f1, f2)` in increasing `f1` (by `total_cmp`), decreasing `f2`.
    steps: Vec<(f64, f64)>,
    /// The points' order by increasing `f3`, ties in input order: `(key of f3, index)`.
    order: Vec<u128>,
}

impl Staircase {
    /// Volume dominated by the 3-D points of `flat` (all strictly better than `reference`).
    fn volume(&mut self, flat: &[f64], reference: &[f64]) -> f64 {
        let n = flat.len() / 3;
        // Unstable sort of unique integer keys (`total_order_key` orders as `total_cmp`, the
        // index breaks ties): the order of the tree sweep's stable sort.
        self.order.clear();
        self.order.extend(
            (0..n).map(|i| (u128::from(total_order_key(flat[3 * i + 2])) << 64) | i as u128),
        );
        self.order.sort_unstable();
        self.steps.clear();
        let (r1, r2, r3) = (reference[0], reference[1], reference[2]);
        let mut area = 0.0;
        let mut volume = 0.0;
        for (k, &key) in self.order.iter().enumerate() {
            let i = key as u64 as usize;
            let (x, y, z) = (flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
            area += insert_step_sorted(&mut self.steps, x, y, r1, r2);
            let next_z = self
                .order
                .get(k + 1)
                .map_or(r3, |&next| flat[3 * (next as u64 as usize) + 2]);
            volume += area * (next_z - z);
        }
        volume
    }
}

/// [`insert_step`] on a sorted `Vec`: inserts `(x, y)` and returns the area it adds.
fn insert_step_sorted(steps: &mut Vec<(f64, f64)>, x: f64, y: f64, r1: f64, r2: f64) -> f64 {
    // Steps with f1 <= x are `steps[..at_most]`, those with f1 < x are `steps[..below]`.
    let at_most = steps.partition_point(|s| s.0.total_cmp(&x) != Ordering::Greater);
    if at_most > 0 && steps[at_most - 1].1 <= y {
        return 0.0;
    }
    let below = steps.partition_point(|s| s.0.total_cmp(&x) == Ordering::Less);
    let left_level = if below > 0 { steps[below - 1].1 } else { r2 };
    let mut end = below;
    let mut right_edge = r1;
    while end < steps.len() {
        if steps[end].1 >= y {
            end += 1;
        } else {
            right_edge = steps[end].0;
            break;
        }
    }
    let mut added = 0.0;
    let mut from = x;
    let mut level = left_level;
    for &(step_x, step_y) in &steps[below..end] {
        added += (step_x - from) * (level - y);
        from = step_x;
        level = step_y;
    }
    added += (right_edge - from) * (level - y);
    steps.splice(below..end, std::iter::once((x, y)));
    added
}

/// Keeps the rows of `flat` that no earlier row weakly dominates, rows ordered by increasing
/// coordinate sum (a stable order: equal sums keep their input order), into `kept`; `order`
/// is scratch. Duplicates are dropped (the first is kept).
///
/// The same points in the same order as [`non_dominated`] (proptest), without its
/// allocations: the sums' integer keys (`total_order_key`) ordered with the index breaking
/// ties give the stable order of the sums ([`SumOrder`]).
fn non_dominated_into(flat: &[f64], dimension: usize, order: &mut SumOrder, kept: &mut Vec<f64>) {
    order.sums.clear();
    // The width as a constant for WFG's usual dimensions: unrolled sums and comparisons.
    match dimension {
        3 => sum_keys::<3>(flat, &mut order.sums),
        4 => sum_keys::<4>(flat, &mut order.sums),
        5 => sum_keys::<5>(flat, &mut order.sums),
        _ => order.sums.extend(
            flat.chunks_exact(dimension)
                .map(|row| total_order_key(row.iter().sum())),
        ),
    }
    order.sort();
    kept.clear();
    let rows = &order.order;
    match dimension {
        3 => keep_uncovered::<3>(flat, rows, kept),
        4 => keep_uncovered::<4>(flat, rows, kept),
        5 => keep_uncovered::<5>(flat, rows, kept),
        _ => keep_uncovered_any(flat, dimension, rows, kept),
    }
}

/// Appends each row's coordinate-sum key (rows of `D` values) to `sums`.
fn sum_keys<const D: usize>(flat: &[f64], sums: &mut Vec<u64>) {
    sums.extend(
        flat.chunks_exact(D)
            .map(|row| total_order_key(row.iter().sum())),
    );
}

/// The rows of a filter's input in increasing order of their coordinate sums, ties by index.
#[derive(Debug, Default)]
struct SumOrder {
    /// Each row's sum as a [`total_order_key`].
    sums: Vec<u64>,
    /// The sums' keys with their low bits replaced by the row's index.
    packed: Vec<u64>,
    /// The rows in order.
    order: Vec<usize>,
}

impl SumOrder {
    /// Fills `order` from `sums`: one `u64` a row, the sum's key above the index in the low
    /// bits, sorted (a `u64` sorts faster than a `u128` of key and index); the runs of equal
    /// high bits (sums equal to about 55 bits) are then ordered by the whole key and the
    /// index. The order of sorting `(key, index)` pairs.
    fn sort(&mut self) {
        let n = self.sums.len();
        let index_bits = usize::BITS - n.saturating_sub(1).leading_zeros();
        self.order.clear();
        if index_bits > 32 {
            self.order.extend(0..n);
            let sums = &self.sums;
            self.order.sort_unstable_by_key(|&i| (sums[i], i));
            return;
        }
        let mask = if index_bits == 0 {
            0
        } else {
            u64::MAX >> (u64::BITS - index_bits)
        };
        self.packed.clear();
        self.packed.extend(
            self.sums
                .iter()
                .enumerate()
                .map(|(i, &key)| (key & !mask) | i as u64),
        );
        self.packed.sort_unstable();
        self.order
            .extend(self.packed.iter().map(|&key| (key & mask) as usize));
        let mut start = 0;
        while start < n {
            let high = self.packed[start] & !mask;
            let mut end = start + 1;
            while end < n && self.packed[end] & !mask == high {
                end += 1;
            }
            if end - start > 1 {
                let sums = &self.sums;
                self.order[start..end].sort_unstable_by_key(|&i| (sums[i], i));
            }
            start = end;
        }
    }
}

/// The filter's scan for rows of `D` values: appends to `kept` each row of `flat`, taken in
/// the order `rows`, that no row kept before weakly dominates. Whether some kept row covers
/// the candidate does not depend on the order they are tried in: the kept row that covered
/// the previous candidate first (limit sets hold long runs of points covered by the same
/// row). A dominator has a sum <= the candidate's, so it comes first.
fn keep_uncovered<const D: usize>(flat: &[f64], rows: &[usize], kept: &mut Vec<f64>) {
    let mut last_cover = 0;
    for &i in rows {
        let candidate = &flat[i * D..(i + 1) * D];
        let covers = |k: &[f64]| (0..D).all(|t| k[t] <= candidate[t]);
        let count = kept.len() / D;
        let covered = (last_cover < count && covers(&kept[last_cover * D..(last_cover + 1) * D]))
            || match kept.chunks_exact(D).position(covers) {
                Some(k) => {
                    last_cover = k;
                    true
                }
                None => false,
            };
        if !covered {
            kept.extend_from_slice(candidate);
        }
    }
}

/// [`keep_uncovered`] for any width.
fn keep_uncovered_any(flat: &[f64], dimension: usize, rows: &[usize], kept: &mut Vec<f64>) {
    let mut last_cover = 0;
    for &i in rows {
        let candidate = &flat[i * dimension..(i + 1) * dimension];
        let covers = |k: &[f64]| k.iter().zip(candidate).all(|(a, b)| a <= b);
        let count = kept.len() / dimension;
        let covered = (last_cover < count
            && covers(&kept[last_cover * dimension..(last_cover + 1) * dimension]))
            || match kept.chunks_exact(dimension).position(covers) {
                Some(k) => {
                    last_cover = k;
                    true
                }
                None => false,
            };
        if !covered {
            kept.extend_from_slice(candidate);
        }
    }
}

/// The exact WFG recursion for four objectives and more, with its buffers reused across the
/// recursion (one [`WfgLevel`] per dimension, one [`Staircase`] for the 3-D base case).
///
/// The same arithmetic in the same order as the recursion as first written (`wfg` in the
/// tests, compared bit for bit by proptest), so every value is the same number; what changed
/// is the bookkeeping: no allocation per point, integer sort keys, the staircase in a `Vec`,
/// and each limit set filtered once (the first version filtered it again on entry to the
/// recursion, a filter that keeps every row of an already filtered set in its order).
#[derive(Debug)]
struct Wfg {
    levels: Vec<WfgLevel>,
    staircase: Staircase,
    /// The filtered input of the top level.
    points: Vec<f64>,
    filter: SumOrder,
}

/// The buffers of one dimension of [`Wfg`].
#[derive(Debug, Default)]
struct WfgLevel {
    /// This level's points by decreasing last objective.
    rows: Vec<f64>,
    keys: Vec<u128>,
    /// The limit set of the current point, one dimension down, its filter's order and its
    /// non-dominated rows.
    limit: Vec<f64>,
    filter: SumOrder,
    kept: Vec<f64>,
}

impl Wfg {
    fn new(dimension: usize) -> Self {
        Self {
            levels: (0..=dimension).map(|_| WfgLevel::default()).collect(),
            staircase: Staircase::default(),
            points: Vec::new(),
            filter: SumOrder::default(),
        }
    }

    /// The hypervolume of the rows of `flat` (each strictly better than `reference`), for
    /// `dimension >= 4`.
    fn hypervolume(&mut self, flat: &[f64], dimension: usize, reference: &[f64]) -> f64 {
        if flat.is_empty() {
            return 0.0;
        }
        non_dominated_into(flat, dimension, &mut self.filter, &mut self.points);
        let levels = &mut self.levels[..=dimension];
        wfg_volume(
            levels,
            &mut self.staircase,
            &self.points,
            dimension,
            reference,
        )
    }
}

/// WFG on mutually non-dominated `points` (in the filter's order) of `dimension` objectives;
/// `levels` ends with this dimension's buffers.
fn wfg_volume(
    levels: &mut [WfgLevel],
    staircase: &mut Staircase,
    points: &[f64],
    dimension: usize,
    reference: &[f64],
) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    if dimension == 3 {
        return staircase.volume(points, reference);
    }
    let Some((level, lower)) = levels.split_last_mut() else {
        return 0.0;
    };
    let reduced = dimension - 1;
    let n = points.len() / dimension;
    // Decreasing last objective, ties in the filter's order (the stable sort of the first
    // version).
    level.keys.clear();
    level.keys.extend((0..n).map(|i| {
        (u128::from(!total_order_key(points[i * dimension + reduced])) << 64) | i as u128
    }));
    level.keys.sort_unstable();
    level.rows.clear();
    for &key in &level.keys {
        let i = key as u64 as usize;
        level
            .rows
            .extend_from_slice(&points[i * dimension..(i + 1) * dimension]);
    }
    let inclusive =
        |p: &[f64]| -> f64 { p.iter().zip(reference).map(|(a, r)| r - a).product::<f64>() };
    let mut total = 0.0;
    let WfgLevel {
        rows,
        limit,
        filter,
        kept,
        ..
    } = level;
    for i in 0..n {
        let p = &rows[i * dimension..(i + 1) * dimension];
        let height = reference[reduced] - p[reduced];
        // The limit set: each later point's `max(p, q)` in the first `reduced` objectives,
        // written in place (sized once, no capacity check per value).
        let later = &rows[(i + 1) * dimension..];
        limit.clear();
        limit.resize(later.len() / dimension * reduced, 0.0);
        for (l, q) in limit
            .chunks_exact_mut(reduced)
            .zip(later.chunks_exact(dimension))
        {
            for ((l, a), b) in l.iter_mut().zip(&p[..reduced]).zip(&q[..reduced]) {
                *l = a.max(*b);
            }
        }
        let limit_volume = if limit.is_empty() {
            0.0
        } else {
            non_dominated_into(limit, reduced, filter, kept);
            wfg_volume(lower, staircase, kept, reduced, &reference[..reduced])
        };
        total += height * (inclusive(&p[..reduced]) - limit_volume);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// The filter as first written: sums in the comparator, rows kept by reference.
    fn non_dominated_plain(flat: &[f64], dimension: usize) -> Vec<f64> {
        let mut rows: Vec<&[f64]> = flat.chunks_exact(dimension).collect();
        rows.sort_by(|a, b| {
            let sa: f64 = a.iter().sum();
            let sb: f64 = b.iter().sum();
            sa.total_cmp(&sb)
        });
        let mut kept: Vec<&[f64]> = Vec::with_capacity(rows.len());
        for row in rows {
            let covered = kept.iter().any(|k| k.iter().zip(row).all(|(a, b)| a <= b));
            if !covered {
                kept.push(row);
            }
        }
        kept.concat()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn non_dominated_filter_equals_the_plain_one(
            dimension in 2usize..7,
            values in proptest::collection::vec(
                prop_oneof![(0i32..5).prop_map(f64::from), 0.0f64..1.0],
                0..400,
            ),
        ) {
            let flat = &values[..values.len() / dimension * dimension];
            let fast = non_dominated(flat, dimension);
            let plain = non_dominated_plain(flat, dimension);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&fast), bits(&plain));
        }
    }

    /// Coordinates with many ties, signed zeros and repeated rows: the degenerate cases of the
    /// sorts (equal keys) and of the filter (duplicates, weak dominance).
    fn coordinate() -> impl Strategy<Value = f64> {
        prop_oneof![
            (0i32..4).prop_map(|k| f64::from(k) / 4.0),
            Just(-0.0),
            Just(0.0),
            -1.0f64..1.0,
        ]
    }

    fn degenerate_front(dimension: usize, max: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        prop::collection::vec(prop::collection::vec(coordinate(), dimension), 1..max).prop_flat_map(
            |rows| {
                // Repeat some rows (duplicates and equal sums).
                let len = rows.len();
                (Just(rows), prop::collection::vec(0..len, 0..4)).prop_map(|(mut rows, picks)| {
                    for k in picks {
                        rows.push(rows[k].clone());
                    }
                    rows
                })
            },
        )
    }

    /// The first version's result: the oracle recursion with the tree staircase.
    fn first_version(front: &[Vec<f64>], reference: &[f64]) -> f64 {
        let (flat, dimension) = prepare(front, reference).unwrap();
        wfg(flat, dimension, reference, Base::Fast)
    }

    fn reference_of(dimension: usize, shift: f64) -> Vec<f64> {
        vec![1.0 + shift; dimension]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(192))]

        #[test]
        fn non_dominated_into_equals_the_first_filter(
            dimension in 2usize..7,
            values in prop::collection::vec(coordinate(), 0..400),
        ) {
            let flat = &values[..values.len() / dimension * dimension];
            let (mut order, mut kept) = (SumOrder::default(), vec![7.0]);
            non_dominated_into(flat, dimension, &mut order, &mut kept);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&kept), bits(&non_dominated(flat, dimension)));
        }

        /// The packed sort's order is the sort of `(key, index)` pairs, with keys that differ
        /// only in the bits the index replaces (and copies).
        #[test]
        fn sum_order_is_the_sort_of_key_index_pairs(
            offsets in prop::collection::vec((0u64..4, 0u64..600), 0..700),
        ) {
            let mut order = SumOrder {
                sums: offsets.iter().map(|&(high, low)| (high << 40) + low).collect(),
                ..SumOrder::default()
            };
            order.sort();
            let mut plain: Vec<usize> = (0..order.sums.len()).collect();
            plain.sort_by_key(|&i| (order.sums[i], i));
            prop_assert_eq!(&order.order, &plain);
        }

        #[test]
        fn vec_staircase_equals_the_tree_bit_for_bit(
            front in degenerate_front(3, 120),
            shift in 0.0f64..0.5,
        ) {
            let reference = reference_of(3, shift);
            let (flat, _) = prepare(&front, &reference).unwrap();
            let tree = sweep_3d_tree(&flat, &reference);
            let sorted = Staircase::default().volume(&flat, &reference);
            prop_assert_eq!(tree.to_bits(), sorted.to_bits(), "{} vs {}", tree, sorted);
        }

        #[test]
        fn wfg_equals_the_first_version_bit_for_bit(
            front in (4usize..7).prop_flat_map(|d| degenerate_front(d, 28)),
            shift in 0.0f64..0.5,
        ) {
            let reference = reference_of(front[0].len(), shift);
            let new = hypervolume(&front, &reference).unwrap();
            let old = first_version(&front, &reference);
            prop_assert_eq!(new.to_bits(), old.to_bits(), "{} vs {}", new, old);
            prop_assert_eq!(hypervolume_wfg(&front, &reference).unwrap().to_bits(), old.to_bits());
        }

        #[test]
        fn wfg_equals_the_first_version_on_spread_fronts(
            front in (4usize..7).prop_flat_map(|d| front_strategy(d, 40)),
        ) {
            // Mostly mutually non-dominated points in the unit cube: large limit sets.
            let reference = reference_of(front[0].len(), 0.1);
            let new = hypervolume(&front, &reference).unwrap();
            let old = first_version(&front, &reference);
            prop_assert_eq!(new.to_bits(), old.to_bits(), "{} vs {}", new, old);
        }
    }

    /// The plan's final fronts (`benches/data`, the objectives of `front.json`), normalised as
    /// the plan's history does: the values the first version gave, to the bit.
    #[test]
    fn plan_fronts_keep_their_hypervolume_bits() {
        let cases = [
            (
                include_str!("../../benches/data/plan_front_default.csv"),
                0x3fe9_407f_aa67_e0f5_u64,
            ),
            (
                include_str!("../../benches/data/plan_front_60.csv"),
                0x3ff1_c97f_98d0_34da_u64,
            ),
        ];
        for (csv, bits) in cases {
            let rows: Vec<Vec<f64>> = csv
                .lines()
                .skip(1)
                .map(|line| line.split(',').map(|v| v.parse().unwrap()).collect())
                .collect();
            let m = rows[0].len();
            let lo: Vec<f64> = (0..m)
                .map(|k| rows.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min))
                .collect();
            let hi: Vec<f64> = (0..m)
                .map(|k| rows.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max))
                .collect();
            let front: Vec<Vec<f64>> = rows
                .iter()
                .map(|r| (0..m).map(|k| (r[k] - lo[k]) / (hi[k] - lo[k])).collect())
                .collect();
            let reference = vec![1.1; m];
            assert_eq!(hypervolume(&front, &reference).unwrap().to_bits(), bits);
            assert_eq!(first_version(&front, &reference).to_bits(), bits);
        }
    }

    /// Plain WFG down to one objective, with no sweeps: an independent exact method.
    fn plain_wfg(front: &[Vec<f64>], reference: &[f64]) -> f64 {
        let (flat, dimension) = prepare(front, reference).unwrap();
        wfg(flat, dimension, reference, Base::OneDimensional)
    }

    #[test]
    fn two_dimensional_hand_computed() {
        // Staircase (1, 3), (2, 2), (3, 1) with r = (4, 4), by columns:
        // x in [1, 2): height 4 - 3 = 1; [2, 3): 2; [3, 4): 3. Total 6.
        let front = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
        assert_eq!(hypervolume_2d(&front, &[4.0, 4.0]).unwrap(), 6.0);
        // Adding a dominated point and a point outside the reference box changes nothing.
        let more = [
            [1.0, 3.0],
            [2.0, 2.0],
            [3.0, 1.0],
            [2.5, 2.5],
            [5.0, 0.0],
            [4.0, 0.5],
        ];
        assert_eq!(hypervolume(&more, &[4.0, 4.0]).unwrap(), 6.0);
        // No point dominates the reference point: 0.
        assert_eq!(hypervolume(&[[5.0, 5.0]], &[4.0, 4.0]).unwrap(), 0.0);
    }

    #[test]
    fn three_dimensional_hand_computed() {
        // Unit cube corner (0, 0, 0) with r = (1, 1, 1): 1. Two boxes [0,1]x[0,1]x[0.5,1]
        // from (0, 0, 0.5) and [0.5,1]^2 x [0,1] from (0.5, 0.5, 0): 0.5 + 0.25 - 0.125.
        assert_eq!(
            hypervolume_3d(&[[0.0, 0.0, 0.0]], &[1.0, 1.0, 1.0]).unwrap(),
            1.0
        );
        let two = [[0.0, 0.0, 0.5], [0.5, 0.5, 0.0]];
        assert_eq!(hypervolume_3d(&two, &[1.0, 1.0, 1.0]).unwrap(), 0.625);
        // The three unit boxes of the axes' "L": (0,1,1)-corners style.
        let axes = [[0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]];
        // Each box has volume 0.25; pairwise overlaps 0.125; triple overlap 0.125:
        // 0.75 - 0.375 + 0.125 = 0.5.
        assert_eq!(hypervolume_3d(&axes, &[1.0, 1.0, 1.0]).unwrap(), 0.5);
        assert_eq!(hypervolume_wfg(&axes, &[1.0, 1.0, 1.0]).unwrap(), 0.5);
    }

    /// Values computed once with pymoo 0.6.2 (`pymoo.indicators.hv.HV`, by
    /// `crates/moo/benches/compare/problems_pymoo_indicators.py`).
    #[test]
    fn agrees_with_pymoo() {
        let f3 = [
            [0.1, 0.8, 0.5],
            [0.4, 0.4, 0.4],
            [0.9, 0.1, 0.2],
            [0.5, 0.6, 0.1],
            [0.2, 0.2, 0.9],
        ];
        let hv3 = hypervolume(&f3, &[1.0, 1.0, 1.0]).unwrap();
        assert!((hv3 - 0.356).abs() < 1e-14, "{hv3}");
        let f4 = [
            [0.1, 0.8, 0.5, 0.3],
            [0.4, 0.4, 0.4, 0.4],
            [0.9, 0.1, 0.2, 0.6],
            [0.5, 0.6, 0.1, 0.2],
            [0.2, 0.2, 0.9, 0.7],
            [0.3, 0.5, 0.6, 0.1],
        ];
        let hv4 = hypervolume(&f4, &[1.0; 4]).unwrap();
        assert!((hv4 - 0.2721).abs() < 1e-14, "{hv4}");
    }

    #[test]
    fn front_of_zdt1_matches_the_integral() {
        // Area above f2 = 1 - sqrt(f1) within [0, 1]^2 with r = (1, 1): the integral of
        // sqrt(f1) over [0, 1] is 2/3. A dense sample approaches it from below.
        let front: Vec<[f64; 2]> = (0..=20_000)
            .map(|i| {
                let f1 = i as f64 / 20_000.0;
                [f1, 1.0 - f1.sqrt()]
            })
            .collect();
        let hv = hypervolume(&front, &[1.0, 1.0]).unwrap();
        assert!(hv < 2.0 / 3.0 && hv > 2.0 / 3.0 - 1e-4, "{hv}");
    }

    #[test]
    fn one_objective_is_the_length_from_the_best_point_to_the_reference() {
        // Issue 26: `hypervolume` of a single-objective front panicked ("chunk size must be
        // non-zero"). By hand: the best of 3, 1.5 and 7 (7 is not below r = 5) is 1.5.
        let front = [[3.0], [1.5], [7.0]];
        assert_eq!(hypervolume(&front, &[5.0]).unwrap(), 3.5);
        assert_eq!(hypervolume_wfg(&front, &[5.0]).unwrap(), 3.5);
        assert_eq!(hypervolume(&[[6.0]], &[5.0]).unwrap(), 0.0);
        assert_eq!(
            normalized_hypervolume(&[[3.0]], &front, &[5.0]).unwrap(),
            2.0 / 3.5
        );
    }

    #[test]
    fn wrong_dimension_for_the_specialised_sweeps() {
        assert!(matches!(
            hypervolume_2d(&[[0.0, 0.0, 0.0]], &[1.0, 1.0, 1.0]),
            Err(MooError::DimensionMismatch {
                expected: 2,
                actual: 3,
                ..
            })
        ));
        assert!(matches!(
            hypervolume_3d(&[[0.0, 0.0]], &[1.0, 1.0]),
            Err(MooError::DimensionMismatch {
                expected: 3,
                actual: 2,
                ..
            })
        ));
        assert!(matches!(
            hypervolume(&[[0.0, 0.0]], &[1.0, 1.0, 1.0]),
            Err(MooError::DimensionMismatch {
                what: "reference point",
                ..
            })
        ));
    }

    #[test]
    fn normalized_hypervolume_is_one_for_the_reference_and_errors_for_a_useless_point() {
        let reference = [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]];
        assert_eq!(
            normalized_hypervolume(&reference, &reference, &[2.0, 2.0]).unwrap(),
            1.0
        );
        let half = normalized_hypervolume(&[[1.0, 1.0]], &[[0.0, 0.0]], &[2.0, 2.0]).unwrap();
        assert_eq!(half, 0.25);
        assert!(matches!(
            normalized_hypervolume(&reference, &reference, &[0.0, 0.0]),
            Err(MooError::InvalidParameter {
                name: "reference_point",
                ..
            })
        ));
        let empty: [[f64; 2]; 0] = [];
        assert_eq!(
            normalized_hypervolume(&reference, &empty, &[2.0, 2.0]),
            Err(MooError::Empty {
                what: "reference front"
            })
        );
    }

    #[test]
    fn monte_carlo_is_seeded_and_close() {
        let front = [[0.0, 0.0, 0.5], [0.5, 0.5, 0.0]];
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let a = hypervolume_monte_carlo(&front, &[1.0, 1.0, 1.0], 20_000, &mut rng).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let b = hypervolume_monte_carlo(&front, &[1.0, 1.0, 1.0], 20_000, &mut rng).unwrap();
        assert_eq!(a, b);
        assert!((a.value - 0.625).abs() < 4.0 * a.standard_error, "{a:?}");
        assert!(a.standard_error > 0.0 && a.standard_error < 0.01);
        assert!(matches!(
            hypervolume_monte_carlo(&front, &[1.0, 1.0, 1.0], 0, &mut rng),
            Err(MooError::InvalidParameter {
                name: "samples",
                ..
            })
        ));
    }

    fn front_strategy(dimension: usize, max: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        prop::collection::vec(prop::collection::vec(0.0..1.0f64, dimension), 1..max)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        #[test]
        fn exact_methods_agree(front2 in front_strategy(2, 40), front3 in front_strategy(3, 40), front4 in front_strategy(4, 14)) {
            let r2 = [1.0, 1.0];
            let a = hypervolume_2d(&front2, &r2).unwrap();
            let b = plain_wfg(&front2, &r2);
            prop_assert!((a - b).abs() <= 1e-12, "{} vs {}", a, b);
            let r3 = [1.0, 1.0, 1.0];
            let a = hypervolume_3d(&front3, &r3).unwrap();
            let b = plain_wfg(&front3, &r3);
            prop_assert!((a - b).abs() <= 1e-12, "{} vs {}", a, b);
            let r4 = [1.0; 4];
            let a = hypervolume(&front4, &r4).unwrap();
            let b = plain_wfg(&front4, &r4);
            prop_assert!((a - b).abs() <= 1e-12, "{} vs {}", a, b);
        }

        #[test]
        fn adding_a_point_never_decreases_and_a_dominated_one_changes_nothing(
            front in front_strategy(3, 30),
            extra in prop::collection::vec(0.0..1.0f64, 3),
            shift in prop::collection::vec(0.0..0.5f64, 3),
            pick in 0usize..30,
        ) {
            let r = [1.0, 1.0, 1.0];
            let base = hypervolume(&front, &r).unwrap();
            let mut more = front.clone();
            more.push(extra);
            prop_assert!(hypervolume(&more, &r).unwrap() >= base - 1e-12);
            // A point dominated by a member of the set.
            let member = &front[pick % front.len()];
            let dominated: Vec<f64> = member.iter().zip(&shift).map(|(a, s)| a + s).collect();
            let mut with_dominated = front.clone();
            with_dominated.push(dominated);
            let after = hypervolume(&with_dominated, &r).unwrap();
            prop_assert!((after - base).abs() <= 1e-12, "{} vs {}", after, base);
        }

        #[test]
        fn monte_carlo_agrees_within_its_error(front in front_strategy(3, 12), seed in 0u64..1000) {
            let r = [1.0, 1.0, 1.0];
            let exact = hypervolume(&front, &r).unwrap();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let estimate = hypervolume_monte_carlo(&front, &r, 4000, &mut rng).unwrap();
            // Five standard errors: fails about once in 10^6 cases when the estimator is right.
            // Plus a floor for a box almost all dominated, where every sample may hit and the
            // standard error is 0: a fraction `p` of the box (volume <= 1 here) is missed by
            // all 4000 samples with probability `(1 - p)^4000`, below 10^-6 for `p > 14 / 4000`
            // (the regression file holds such a case: all hits, 1.3e-6 off).
            prop_assert!(
                (estimate.value - exact).abs() <= 5.0 * estimate.standard_error + 14.0 / 4000.0,
                "{:?} vs {}", estimate, exact
            );
        }
    }
}
