//! Sampling of analytic Pareto fronts: a parametric sweep of candidate pieces of the Pareto set,
//! a non-dominated filter, and an arc-length resampling so that the returned points are evenly
//! spread along the front (two objectives), or a simplex lattice (three and more).

use crate::error::{MooError, Result};
use crate::problem::{Problem, total_violation};

/// Decision vectors of the Pareto set and their objective vectors, in order along the front.
pub(crate) struct SampledFront {
    /// The decision vectors.
    pub(crate) set: Vec<Vec<f64>>,
    /// Their objective vectors.
    pub(crate) front: Vec<Vec<f64>>,
}

/// A candidate piece of the Pareto set: a map from `t` in `[0, 1]` to a decision vector.
pub(crate) type Piece<'a> = &'a dyn Fn(f64) -> Vec<f64>;

/// One dense sample: the piece it belongs to, its parameter and its objective vector.
struct DenseSample {
    piece: usize,
    t: f64,
    objectives: [f64; 2],
    feasible: bool,
}

/// Subdivisions of an interval where a piece leaves the front.
const REFINEMENT: usize = 1024;

/// Kept samples: feasible and not dominated by another feasible sample.
fn keep_mask(samples: &[DenseSample]) -> Vec<bool> {
    let feasible: Vec<usize> = (0..samples.len())
        .filter(|&i| samples[i].feasible)
        .collect();
    let points: Vec<[f64; 2]> = feasible.iter().map(|&i| samples[i].objectives).collect();
    let mut keep = vec![false; samples.len()];
    for (&i, kept) in feasible.iter().zip(non_dominated_mask_2d(&points)) {
        keep[i] = kept;
    }
    keep
}

/// Samples `n` points evenly spread (by arc length in objective space) along the non-dominated
/// feasible part of the union of `pieces`, for a two-objective problem.
///
/// Each piece is swept at `dense + 1` equally spaced parameters; infeasible and dominated samples
/// are dropped (this is how the fronts of TNK and ZDT3 lose their dominated parts); the kept
/// samples form runs whose polyline length defines the arc length. Every returned point is
/// computed from the piece's map at an interpolated parameter, so it lies exactly on the analytic
/// curve. The points are split over the connected parts of the front in proportion to their
/// lengths, and every part that receives two or more points keeps both of its end points.
///
/// Returns the decision vectors and their objective vectors, in order along the front.
pub(crate) fn sample_front_2d<P: Problem + ?Sized>(
    problem: &P,
    pieces: &[Piece<'_>],
    n: usize,
) -> Result<SampledFront> {
    if n == 0 {
        return Err(MooError::InvalidParameter {
            name: "n",
            reason: "the number of reference points must be at least 1, got 0".into(),
        });
    }
    let dense = (8 * n).max(4096);
    let evaluate = |x: &[f64]| -> Result<([f64; 2], bool)> {
        let mut f = [0.0; 2];
        let mut g = vec![0.0; problem.num_constraints()];
        problem.evaluate(x, &mut f, &mut g)?;
        let violation = total_violation(
            &g,
            problem.num_inequality_constraints(),
            problem.equality_tolerance(),
        );
        Ok((f, violation == 0.0))
    };

    let sample_at = |piece: usize, t: f64| -> Result<DenseSample> {
        let (objectives, feasible) = evaluate(&pieces[piece](t))?;
        Ok(DenseSample {
            piece,
            t,
            objectives,
            feasible,
        })
    };
    let mut samples = Vec::with_capacity(pieces.len() * (dense + 1));
    for piece in 0..pieces.len() {
        for j in 0..=dense {
            samples.push(sample_at(piece, j as f64 / dense as f64)?);
        }
    }
    let mut keep = keep_mask(&samples);
    // Where a piece passes from kept to dropped samples (the end of a non-dominated or
    // feasible part: the five regions of ZDT3, the arcs of TNK), sample the interval between
    // the two neighbours again, 1024 times finer, so that the ends of every part are exact to
    // about 1e-7 of the parameter range.
    // The interval spans one more step on each side: near a turning point of the curve (a
    // local minimum of f2, where a part of ZDT3 ends) the coarse transition can sit one step
    // past the true end.
    let mut refined = Vec::new();
    for i in 0..samples.len().saturating_sub(1) {
        let piece = samples[i].piece;
        if samples[i + 1].piece != piece || keep[i] == keep[i + 1] {
            continue;
        }
        let from = if i > 0 && samples[i - 1].piece == piece {
            samples[i - 1].t
        } else {
            samples[i].t
        };
        let to = match samples.get(i + 2) {
            Some(s) if s.piece == piece => s.t,
            _ => samples[i + 1].t,
        };
        for j in 1..REFINEMENT {
            refined.push(sample_at(
                piece,
                from + (to - from) * j as f64 / REFINEMENT as f64,
            )?);
        }
    }
    if !refined.is_empty() {
        samples.extend(refined);
        samples.sort_by(|a, b| a.piece.cmp(&b.piece).then(a.t.total_cmp(&b.t)));
        keep = keep_mask(&samples);
    }

    // Runs of consecutive kept samples of one piece; gaps between runs carry no arc length.
    let mut runs: Vec<Vec<&DenseSample>> = Vec::new();
    let mut previous: Option<(usize, usize)> = None; // (piece, index in `samples`)
    for (index, sample) in samples.iter().enumerate() {
        if !keep[index] {
            previous = None;
            continue;
        }
        match previous {
            Some((piece, last)) if piece == sample.piece && last + 1 == index => {
                if let Some(run) = runs.last_mut() {
                    run.push(sample);
                }
            }
            _ => runs.push(vec![sample]),
        }
        previous = Some((sample.piece, index));
    }
    if runs.is_empty() {
        return Err(MooError::evaluation_message(
            "no feasible point found on the analytic Pareto set",
        ));
    }

    let distance =
        |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    // Runs that meet end to start (pieces joined at a corner of the front, as BC and AB of
    // OSY) form one chain; a gap between chains is a break of a disconnected front.
    let scale = samples
        .iter()
        .flat_map(|s| s.objectives)
        .fold(1.0_f64, |m, v| m.max(v.abs()));
    let mut chains: Vec<Chain<'_>> = Vec::new();
    for run in runs {
        let lengths: Vec<f64> = run
            .windows(2)
            .map(|w| distance(w[0].objectives, w[1].objectives))
            .collect();
        let length: f64 = lengths.iter().sum();
        let joined = chains
            .last()
            .and_then(|c| c.runs.last())
            .and_then(|r| r.last())
            .is_some_and(|end| distance(end.objectives, run[0].objectives) <= 1e-9 * scale);
        match chains.last_mut() {
            Some(chain) if joined => {
                chain.runs.push(run);
                chain.lengths.push(lengths);
                chain.total += length;
            }
            _ => chains.push(Chain {
                runs: vec![run],
                lengths: vec![lengths],
                total: length,
            }),
        }
    }

    let counts = allocate(&chains.iter().map(|c| c.total).collect::<Vec<_>>(), n);
    let mut xs = Vec::with_capacity(n);
    let mut fs = Vec::with_capacity(n);
    for (chain, &count) in chains.iter().zip(&counts) {
        // Each chain keeps its own end points, evenly spaced in between.
        let targets: Vec<f64> = (0..count)
            .map(|k| {
                if count == 1 {
                    0.5 * chain.total
                } else {
                    chain.total * k as f64 / (count - 1) as f64
                }
            })
            .collect();
        let mut positions = chain.locate_sorted(&targets);
        if count > 1 {
            positions[0] = chain.start();
            positions[count - 1] = chain.end();
        }
        for (piece, t) in positions {
            let x = pieces[piece](t);
            let (f, _) = evaluate(&x)?;
            xs.push(x);
            fs.push(f.to_vec());
        }
    }
    Ok(SampledFront { set: xs, front: fs })
}

/// Consecutive runs of kept dense samples that join end to start.
struct Chain<'a> {
    runs: Vec<Vec<&'a DenseSample>>,
    lengths: Vec<Vec<f64>>,
    total: f64,
}

impl Chain<'_> {
    /// The piece and parameter of the chain's first sample.
    fn start(&self) -> (usize, f64) {
        (self.runs[0][0].piece, self.runs[0][0].t)
    }

    /// The piece and parameter of the chain's last sample.
    fn end(&self) -> (usize, f64) {
        self.runs
            .last()
            .and_then(|run| run.last())
            .map_or(self.start(), |s| (s.piece, s.t))
    }

    /// The pieces and parameters at the increasing arc lengths `targets` along the chain, in
    /// one pass over its samples.
    fn locate_sorted(&self, targets: &[f64]) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(targets.len());
        let mut remaining = targets.iter().copied().peekable();
        let mut walked = 0.0;
        for (run, lengths) in self.runs.iter().zip(&self.lengths) {
            for (w, &length) in run.windows(2).zip(lengths) {
                while let Some(&target) = remaining.peek() {
                    if length <= 0.0 || walked + length < target {
                        break;
                    }
                    let fraction = ((target - walked) / length).clamp(0.0, 1.0);
                    let t = if fraction >= 1.0 {
                        w[1].t
                    } else {
                        w[0].t + (w[1].t - w[0].t) * fraction
                    };
                    out.push((w[0].piece, t));
                    remaining.next();
                }
                walked += length;
            }
        }
        // Targets past the accumulated length (rounding) sit at the chain's end.
        let end = self.end();
        out.extend(remaining.map(|_| end));
        out
    }
}

/// Splits `n` points over chains in proportion to their lengths (largest remainder); all to
/// the first chain when the front has no length.
fn allocate(lengths: &[f64], n: usize) -> Vec<usize> {
    let total: f64 = lengths.iter().sum();
    let mut counts = vec![0; lengths.len()];
    if total <= 0.0 {
        if let Some(first) = counts.first_mut() {
            *first = n;
        }
        return counts;
    }
    let shares: Vec<f64> = lengths.iter().map(|l| n as f64 * l / total).collect();
    for (count, share) in counts.iter_mut().zip(&shares) {
        *count = share.floor() as usize;
    }
    let mut order: Vec<usize> = (0..lengths.len()).collect();
    order.sort_by(|&a, &b| {
        let ra = shares[a] - shares[a].floor();
        let rb = shares[b] - shares[b].floor();
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    let assigned: usize = counts.iter().sum();
    for &i in order.iter().cycle().take(n.saturating_sub(assigned)) {
        counts[i] += 1;
    }
    counts
}

/// Mask of the points of a two-objective set not dominated by any other (equal points do not
/// dominate each other). O(N log N): sort by (f1, f2) and sweep the best f2.
pub(crate) fn non_dominated_mask_2d(points: &[[f64; 2]]) -> Vec<bool> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
    });
    let mut keep = vec![false; points.len()];
    let mut best: Option<[f64; 2]> = None;
    for &i in &order {
        let p = points[i];
        let dominated = match best {
            Some(b) => b[1] < p[1] || (b[1] == p[1] && b[0] < p[0]),
            None => false,
        };
        keep[i] = !dominated;
        if best.is_none_or(|b| p[1] < b[1]) {
            best = Some(p);
        }
    }
    keep
}

/// The simplex lattice of Das and Dennis: every vector `w / h` with non-negative integer
/// entries summing to `h`, in `m` dimensions (`C(h + m - 1, m - 1)` points).
pub(crate) fn simplex_lattice(m: usize, h: usize) -> Vec<Vec<f64>> {
    fn recurse(m: usize, left: usize, h: usize, current: &mut Vec<usize>, out: &mut Vec<Vec<f64>>) {
        if current.len() + 1 == m {
            current.push(left);
            out.push(current.iter().map(|&c| c as f64 / h as f64).collect());
            current.pop();
            return;
        }
        for c in (0..=left).rev() {
            current.push(c);
            recurse(m, left - c, h, current, out);
            current.pop();
        }
    }
    let mut out = Vec::new();
    if m == 0 || h == 0 {
        return out;
    }
    recurse(m, h, h, &mut Vec::with_capacity(m), &mut out);
    out
}

/// Number of points of the simplex lattice with `h` divisions in `m` dimensions,
/// `C(h + m - 1, m - 1)`, saturating on overflow.
pub(crate) fn simplex_lattice_size(m: usize, h: usize) -> usize {
    let mut size: usize = 1;
    for i in 1..m {
        // size * (h + i) / i stays an integer at every step (a running binomial coefficient).
        size = size.saturating_mul(h + i) / i;
    }
    size
}

/// The largest number of divisions `h >= 1` whose lattice has at most `n` points.
///
/// # Errors
/// [`MooError::InvalidParameter`] when even `h = 1` (that is, `m` points) does not fit.
pub(crate) fn lattice_divisions_for(m: usize, n: usize) -> Result<usize> {
    if n < m {
        return Err(MooError::InvalidParameter {
            name: "n",
            reason: format!(
                "a {m}-objective reference front needs at least {m} points (its corners), got {n}"
            ),
        });
    }
    let mut h = 1;
    while simplex_lattice_size(m, h + 1) <= n {
        h += 1;
    }
    Ok(h)
}

/// Moves `value` by units in the last place (up when `up`) until `ok` holds, at most 64 steps;
/// used to put points computed on an active constraint on its feasible side despite rounding.
pub(crate) fn nudge(mut value: f64, up: bool, ok: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..64 {
        if ok(value) {
            break;
        }
        value = if up {
            value.next_up()
        } else {
            value.next_down()
        };
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_sizes_match_the_binomial_coefficient() {
        assert_eq!(simplex_lattice(3, 12).len(), 91);
        assert_eq!(simplex_lattice_size(3, 12), 91);
        assert_eq!(simplex_lattice_size(3, 43), 990);
        assert_eq!(lattice_divisions_for(3, 1000).unwrap(), 43);
        assert_eq!(lattice_divisions_for(3, 3).unwrap(), 1);
        assert!(lattice_divisions_for(3, 2).is_err());
        for w in simplex_lattice(4, 5) {
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn mask_drops_dominated_and_keeps_duplicates() {
        let points = [[0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]];
        assert_eq!(
            non_dominated_mask_2d(&points),
            vec![true, true, false, true, true]
        );
        // Same f2, larger f1: dominated.
        assert_eq!(
            non_dominated_mask_2d(&[[0.0, 0.0], [1.0, 0.0]]),
            vec![true, false]
        );
    }
}
