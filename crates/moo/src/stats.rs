//! Statistics for comparing algorithms over independent runs: summaries (best, worst, mean,
//! median, standard deviation) and the Wilcoxon rank-sum (Mann-Whitney U) test.
//!
//! The rank-sum test follows `scipy.stats.mannwhitneyu(x, y, alternative="two-sided")`:
//! the asymptotic p-value uses the normal approximation with the tie correction of the variance
//! and (by default) a continuity correction of 0.5; the exact p-value counts the permutation
//! distribution of U and is only defined for samples without ties. The tests of this module pin
//! values computed with SciPy 1.17.1.
//!
//! ```
//! use skyfront_moo::stats::{RankSumMethod, rank_sum_test, summarize};
//!
//! let a = [0.11, 0.12, 0.13, 0.14, 0.15];
//! let b = [0.21, 0.22, 0.23, 0.24, 0.25];
//! let test = rank_sum_test(&a, &b, RankSumMethod::Auto)?;
//! assert_eq!(test.u, 0.0);
//! assert!((test.p_value - 2.0 / 252.0).abs() < 1e-15); // exact: 2 / C(10, 5)
//! assert_eq!(summarize(&a)?.median, 0.13);
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```

use crate::error::{MooError, Result};

/// Best, worst, mean, median and standard deviation of a sample of indicator values where
/// smaller is better (GD, SP, IGD). For an indicator where larger is better (hypervolume) read
/// `minimum`/`maximum` instead of `best`/`worst`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// The smallest value.
    pub minimum: f64,
    /// The largest value.
    pub maximum: f64,
    /// The arithmetic mean.
    pub mean: f64,
    /// The median (mean of the two middle values for an even count).
    pub median: f64,
    /// The sample standard deviation (divisor `n - 1`); `None` for a single value.
    pub standard_deviation: Option<f64>,
}

fn check_sample(values: &[f64], what: &'static str) -> Result<()> {
    if values.is_empty() {
        return Err(MooError::Empty { what });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(MooError::InvalidParameter {
            name: what,
            reason: format!("value {index} is not finite ({})", values[index]),
        });
    }
    Ok(())
}

/// The arithmetic mean.
///
/// # Errors
/// [`MooError::Empty`] for no values, [`MooError::InvalidParameter`] for a NaN or infinity.
pub fn mean(values: &[f64]) -> Result<f64> {
    check_sample(values, "sample")?;
    Ok(values.iter().sum::<f64>() / values.len() as f64)
}

/// The median: the middle value, or the mean of the two middle values for an even count.
///
/// # Errors
/// As [`mean`].
pub fn median(values: &[f64]) -> Result<f64> {
    check_sample(values, "sample")?;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    Ok(if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    })
}

/// The sample standard deviation `sqrt(sum (v - mean)^2 / (n - 1))` (NumPy's `ddof=1`).
///
/// # Errors
/// As [`mean`], and [`MooError::InvalidParameter`] for fewer than two values.
pub fn standard_deviation(values: &[f64]) -> Result<f64> {
    let m = mean(values)?;
    if values.len() < 2 {
        return Err(MooError::InvalidParameter {
            name: "sample",
            reason: "a standard deviation needs at least two values".to_owned(),
        });
    }
    let sum_sq: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    Ok((sum_sq / (values.len() - 1) as f64).sqrt())
}

/// All of [`Summary`] at once.
///
/// # Errors
/// As [`mean`].
pub fn summarize(values: &[f64]) -> Result<Summary> {
    let mean = mean(values)?;
    let median = median(values)?;
    let standard_deviation = standard_deviation(values).ok();
    let minimum = values.iter().copied().fold(f64::INFINITY, f64::min);
    let maximum = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(Summary {
        count: values.len(),
        minimum,
        maximum,
        mean,
        median,
        standard_deviation,
    })
}

/// The complementary error function `erfc(x) = 1 - erf(x)`, to about 1e-15 relative error.
///
/// For `|x| < 2` it uses the all-positive series
/// `erf(x) = 2/sqrt(pi) exp(-x^2) sum_n 2^n x^(2n+1) / (1 3 5 ... (2n+1))` (no cancellation);
/// for `x >= 2` Laplace's continued fraction
/// `erfc(x) = exp(-x^2)/sqrt(pi) / (x + (1/2)/(x + 1/(x + (3/2)/(x + ...))))`, evaluated with
/// the modified Lentz method; `erfc(-x) = 2 - erfc(x)`.
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    let inv_sqrt_pi = 1.0 / std::f64::consts::PI.sqrt();
    if x < 2.0 {
        let x2 = x * x;
        let mut term = x;
        let mut sum = x;
        let mut n = 0.0;
        while term > sum * 1e-17 {
            n += 1.0;
            term *= 2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
        }
        return 1.0 - 2.0 * inv_sqrt_pi * (-x2).exp() * sum;
    }
    if x > 27.3 {
        return 0.0; // below the smallest subnormal
    }
    // Lentz: f = b0 + a1/(b1 + a2/(b2 + ...)) with b_k = x, a_k = k/2.
    let tiny = 1e-300;
    let mut f = x;
    let mut c = x;
    let mut d = 0.0;
    for k in 1..500 {
        let a = 0.5 * k as f64;
        d = x + a * d;
        if d.abs() < tiny {
            d = tiny;
        }
        c = x + a / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() * inv_sqrt_pi / f
}

/// The standard normal survival function `P(Z > z) = erfc(z / sqrt 2) / 2`.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Whether the asymptotic rank-sum test subtracts 0.5 from `|U - mean|` (SciPy's
/// `use_continuity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ContinuityCorrection {
    /// Subtract 0.5 (SciPy's default).
    #[default]
    Applied,
    /// No correction.
    Omitted,
}

/// How [`rank_sum_test`] computes its p-value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RankSumMethod {
    /// SciPy's rule: exact when both samples have at most 8 values and there are no ties,
    /// otherwise asymptotic with the continuity correction.
    #[default]
    Auto,
    /// The exact permutation distribution of U (no ties allowed; each sample at most
    /// [`MAX_EXACT_SAMPLE`] values).
    Exact,
    /// The normal approximation with the tie-corrected variance.
    Asymptotic(ContinuityCorrection),
}

/// The largest sample for which [`RankSumMethod::Exact`] is computed.
pub const MAX_EXACT_SAMPLE: usize = 60;

/// Which p-value a [`RankSumTest`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RankSumPValue {
    /// Exact permutation distribution.
    Exact,
    /// Normal approximation.
    Asymptotic(ContinuityCorrection),
}

/// The outcome of a two-sided Wilcoxon rank-sum test.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RankSumTest {
    /// Mann-Whitney U of the first sample: the number of pairs `(x_i, y_j)` with `x_i > y_j`,
    /// ties counting one half (SciPy's `statistic`). Small U means `x` tends to be smaller.
    pub u: f64,
    /// The standardised statistic of the first sample, `(U - n1 n2 / 2) / sigma` without the
    /// continuity correction (negative when `x` tends to be smaller); `None` when every value
    /// is tied (sigma = 0).
    pub z: Option<f64>,
    /// The two-sided p-value, in `[0, 1]`. When every value is tied it is 1.
    pub p_value: f64,
    /// How the p-value was computed.
    pub method: RankSumPValue,
}

/// Mid-ranks (1-based, ties get the mean of their ranks) of the pooled sample, and the tie term
/// `sum (t^3 - t)` over groups of `t` equal values.
fn pooled_ranks(x: &[f64], y: &[f64]) -> (Vec<f64>, f64) {
    let mut pooled: Vec<(f64, usize)> = x.iter().chain(y).copied().zip(0..).collect();
    pooled.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut ranks = vec![0.0; pooled.len()];
    let mut tie_term = 0.0;
    let mut start = 0;
    while start < pooled.len() {
        let mut end = start + 1;
        while end < pooled.len() && pooled[end].0 == pooled[start].0 {
            end += 1;
        }
        let mid_rank = (start + end + 1) as f64 / 2.0;
        for item in &pooled[start..end] {
            ranks[item.1] = mid_rank;
        }
        let t = (end - start) as f64;
        tie_term += t * t * t - t;
        start = end;
    }
    (ranks, tie_term)
}

/// Counts of the permutation distribution of U for sample sizes `n1`, `n2`: entry `u` is the
/// number of arrangements with `U = u`, by the recurrence
/// `f(m, n, u) = f(m - 1, n, u - n) + f(m, n - 1, u)` (the largest value belongs to the first
/// sample and beats all `n` values of the second, or to the second).
fn exact_u_counts(n1: usize, n2: usize) -> Vec<f64> {
    // layer[n][u] = f(m, n, u) for the current m.
    let width = n1 * n2 + 1;
    let mut layer = vec![vec![0.0; width]; n2 + 1];
    for row in &mut layer {
        row[0] = 1.0; // f(0, n, 0) = 1
    }
    for _m in 1..=n1 {
        let previous = layer.clone();
        for n in 0..=n2 {
            for u in 0..width {
                let from_x = if u >= n { previous[n][u - n] } else { 0.0 };
                let from_y = if n > 0 { layer[n - 1][u] } else { 0.0 };
                layer[n][u] = from_x + from_y;
            }
        }
    }
    layer.swap_remove(n2)
}

/// The two-sided Wilcoxon rank-sum (Mann-Whitney U) test of whether `x` and `y` come from the
/// same distribution, as `scipy.stats.mannwhitneyu(x, y, alternative="two-sided", method=...)`.
///
/// # Errors
/// [`MooError::Empty`] for an empty sample, [`MooError::InvalidParameter`] for a non-finite
/// value, or for [`RankSumMethod::Exact`] with ties or a sample above [`MAX_EXACT_SAMPLE`].
pub fn rank_sum_test(x: &[f64], y: &[f64], method: RankSumMethod) -> Result<RankSumTest> {
    check_sample(x, "first sample")?;
    check_sample(y, "second sample")?;
    let (n1, n2) = (x.len(), y.len());
    let (ranks, tie_term) = pooled_ranks(x, y);
    let rank_sum_x: f64 = ranks[..n1].iter().sum();
    let u1 = rank_sum_x - (n1 * (n1 + 1)) as f64 / 2.0;
    let product = (n1 * n2) as f64;
    let mean_u = product / 2.0;
    let n = (n1 + n2) as f64;
    let variance = product / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
    let sigma = variance.max(0.0).sqrt();
    let z = (sigma > 0.0).then(|| (u1 - mean_u) / sigma);
    let has_ties = tie_term > 0.0;
    let resolved = match method {
        RankSumMethod::Auto => {
            if n1 <= 8 && n2 <= 8 && !has_ties {
                RankSumPValue::Exact
            } else {
                RankSumPValue::Asymptotic(ContinuityCorrection::Applied)
            }
        }
        RankSumMethod::Exact => {
            if has_ties {
                return Err(MooError::InvalidParameter {
                    name: "method",
                    reason: "the exact rank-sum p-value needs samples without ties".to_owned(),
                });
            }
            if n1.max(n2) > MAX_EXACT_SAMPLE {
                return Err(MooError::InvalidParameter {
                    name: "method",
                    reason: format!(
                        "the exact rank-sum p-value is limited to {MAX_EXACT_SAMPLE} values per \
                         sample, got {}",
                        n1.max(n2)
                    ),
                });
            }
            RankSumPValue::Exact
        }
        RankSumMethod::Asymptotic(correction) => RankSumPValue::Asymptotic(correction),
    };
    // Two-sided: take the larger of U1 and U2 = n1 n2 - U1 and double its upper tail.
    let u_max = u1.max(product - u1);
    let p_value = match resolved {
        RankSumPValue::Exact => {
            let counts = exact_u_counts(n1, n2);
            let total: f64 = counts.iter().sum();
            // U is an integer without ties; round guards against float rank sums.
            let start = u_max.round() as usize;
            let upper_tail: f64 = counts[start.min(counts.len())..].iter().sum();
            (2.0 * upper_tail / total).min(1.0)
        }
        RankSumPValue::Asymptotic(correction) => {
            if sigma > 0.0 {
                let shift = match correction {
                    ContinuityCorrection::Applied => 0.5,
                    ContinuityCorrection::Omitted => 0.0,
                };
                (2.0 * normal_sf((u_max - mean_u - shift) / sigma)).min(1.0)
            } else {
                1.0
            }
        }
    };
    Ok(RankSumTest {
        u: u1,
        z,
        p_value,
        method: resolved,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    // Reference values: SciPy 1.17.1, `scipy.special.erfc`, `scipy.stats.norm.sf`,
    // `scipy.stats.mannwhitneyu(x, y, alternative="two-sided", method=...)`, NumPy 2.4.6
    // `np.median`, `np.std(ddof=1)`, computed once and pasted here.

    #[test]
    fn erfc_matches_scipy() {
        let cases = [
            (0.0, 1.0),
            (0.1, 0.8875370839817152),
            (0.5, 0.4795001221869535),
            (1.0, 0.15729920705028516),
            (1.9, 0.007209570764742531),
            (2.0, 0.004677734981047266),
            (2.5, 0.00040695201744495886),
            (3.0, 2.2090496998585445e-05),
            (4.5, 1.9661604415428878e-10),
            (6.0, 2.1519736712498913e-17),
            (10.0, 2.0884875837625446e-45),
            (-1.0, 1.8427007929497148),
        ];
        for (x, expected) in cases {
            assert_relative_eq!(erfc(x), expected, max_relative = 1e-13);
        }
        assert_eq!(erfc(30.0), 0.0);
        assert!(erfc(f64::NAN).is_nan());
    }

    #[test]
    fn normal_sf_matches_scipy() {
        assert_relative_eq!(normal_sf(-3.0), 0.9986501019683699, max_relative = 1e-14);
        assert_eq!(normal_sf(0.0), 0.5);
        assert_relative_eq!(normal_sf(1.959963984540054), 0.025, max_relative = 1e-13);
        assert_relative_eq!(normal_sf(5.0), 2.866515718791933e-07, max_relative = 1e-13);
    }

    // 3.14 is data here, not an approximation of pi.
    #[allow(clippy::approx_constant)]
    const X: [f64; 9] = [1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30];
    #[allow(clippy::approx_constant)]
    const Y: [f64; 9] = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29];

    #[test]
    fn asymptotic_test_matches_scipy() {
        let with = rank_sum_test(&X, &Y, RankSumMethod::Auto).unwrap();
        assert_eq!(with.u, 58.0);
        assert_eq!(
            with.method,
            RankSumPValue::Asymptotic(ContinuityCorrection::Applied)
        );
        assert_relative_eq!(with.p_value, 0.13291945818531892, max_relative = 1e-12);
        let without = rank_sum_test(
            &X,
            &Y,
            RankSumMethod::Asymptotic(ContinuityCorrection::Omitted),
        )
        .unwrap();
        assert_relative_eq!(without.p_value, 0.12189099149676101, max_relative = 1e-12);
    }

    #[test]
    #[allow(clippy::approx_constant)]
    fn exact_test_matches_scipy() {
        // Y without its two ties.
        let y = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.07, 3.14, 1.28];
        let exact = rank_sum_test(&X, &y, RankSumMethod::Exact).unwrap();
        assert_eq!(exact.u, 58.0);
        assert_relative_eq!(exact.p_value, 0.13591114767585355, max_relative = 1e-12);
        let small =
            rank_sum_test(&[0.1, 0.4, 0.7], &[0.2, 0.5, 0.8, 0.9], RankSumMethod::Auto).unwrap();
        assert_eq!(small.method, RankSumPValue::Exact);
        assert_eq!(small.u, 3.0);
        assert_relative_eq!(small.p_value, 0.4, max_relative = 1e-14);
    }

    #[test]
    fn tie_correction_matches_scipy() {
        let a = [1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let b = [3.0, 3.0, 4.0, 4.0, 5.0, 8.0, 8.0, 9.0, 9.0, 10.0, 11.0];
        let t = rank_sum_test(&a, &b, RankSumMethod::Auto).unwrap();
        assert_eq!(t.u, 20.5);
        assert_relative_eq!(t.p_value, 0.015680223059080796, max_relative = 1e-12);
        let t = rank_sum_test(
            &a,
            &b,
            RankSumMethod::Asymptotic(ContinuityCorrection::Omitted),
        )
        .unwrap();
        assert_relative_eq!(t.p_value, 0.014214038869082046, max_relative = 1e-12);
        assert!(t.z.unwrap() < 0.0, "a tends to be smaller");
    }

    const E: [f64; 30] = [
        0.001, 0.299, -0.274, -0.891, -0.455, -0.992, 0.06, 1.34, -0.492, -0.62, 0.49, 0.357,
        0.105, -0.93, -0.029, 0.695, -1.344, -0.458, -1.901, -1.29, -1.842, -0.235, -1.267, 0.271,
        0.157, -0.187, -2.517, -0.539, -0.049, 0.113,
    ];
    const F: [f64; 30] = [
        -1.03, 0.022, -0.479, -0.309, 1.561, -0.308, 0.467, 1.384, -0.084, 0.388, 0.61, 0.564,
        -0.725, 0.576, 1.859, -1.047, 1.359, 0.619, -0.141, 2.5, 1.262, -0.699, 0.575, 1.077,
        0.311, 1.183, 0.433, 1.167, 1.939, -0.176,
    ];

    #[test]
    fn thirty_runs_match_scipy() {
        let t = rank_sum_test(&E, &F, RankSumMethod::Auto).unwrap();
        assert_eq!(t.u, 216.0);
        assert_relative_eq!(t.p_value, 0.0005561109783724005, max_relative = 1e-11);
    }

    #[test]
    fn summary_matches_numpy() {
        let s = summarize(&E).unwrap();
        assert_eq!(s.count, 30);
        assert_relative_eq!(s.median, -0.2545, max_relative = 1e-15);
        assert_relative_eq!(s.mean, -0.4141333333333333, max_relative = 1e-14);
        assert_relative_eq!(
            s.standard_deviation.unwrap(),
            0.8362225711530077,
            max_relative = 1e-13
        );
        assert_eq!(s.minimum, -2.517);
        assert_eq!(s.maximum, 1.34);
        assert_eq!(median(&[3.0, 1.0, 2.0]).unwrap(), 2.0);
    }

    #[test]
    fn separated_samples_give_the_smallest_exact_p() {
        let a = [1.1, 2.2, 3.3, 4.4, 5.5];
        let b = [6.1, 7.2, 8.3, 9.4, 10.5];
        let t = rank_sum_test(&a, &b, RankSumMethod::Exact).unwrap();
        assert_eq!(t.u, 0.0);
        assert_relative_eq!(t.p_value, 0.007936507936507936, max_relative = 1e-14);
        // Symmetric: swapping the samples gives U2 = 25 and the same p.
        let swapped = rank_sum_test(&b, &a, RankSumMethod::Exact).unwrap();
        assert_eq!(swapped.u, 25.0);
        assert_eq!(swapped.p_value, t.p_value);
    }

    #[test]
    fn exact_counts_sum_to_binomial() {
        let counts = exact_u_counts(4, 3);
        assert_eq!(counts.iter().sum::<f64>(), 35.0); // C(7, 3)
        assert_eq!(counts.len(), 13);
        assert_eq!(counts[0], 1.0);
        assert_eq!(counts[12], 1.0);
        assert_eq!(counts[1], 1.0);
        assert_eq!(counts[2], 2.0);
    }

    #[test]
    fn all_tied_gives_p_one() {
        let t = rank_sum_test(&[1.0, 1.0, 1.0], &[1.0, 1.0], RankSumMethod::Auto).unwrap();
        assert_eq!(t.p_value, 1.0);
        assert_eq!(t.z, None);
    }

    #[test]
    fn bad_input_is_rejected() {
        assert_eq!(
            rank_sum_test(&[], &[1.0], RankSumMethod::Auto),
            Err(MooError::Empty {
                what: "first sample"
            })
        );
        assert!(matches!(
            rank_sum_test(&[1.0], &[f64::NAN], RankSumMethod::Auto),
            Err(MooError::InvalidParameter {
                name: "second sample",
                ..
            })
        ));
        assert!(matches!(
            rank_sum_test(&[1.0, 2.0], &[2.0, 3.0], RankSumMethod::Exact),
            Err(MooError::InvalidParameter { name: "method", .. })
        ));
        assert!(matches!(
            standard_deviation(&[1.0]),
            Err(MooError::InvalidParameter { .. })
        ));
        assert_eq!(summarize(&[1.0]).unwrap().standard_deviation, None);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn p_value_is_a_probability_and_symmetric(
            x in proptest::collection::vec(-5.0f64..5.0, 1..20),
            y in proptest::collection::vec(-5.0f64..5.0, 1..20),
        ) {
            let a = rank_sum_test(&x, &y, RankSumMethod::Auto).unwrap();
            let b = rank_sum_test(&y, &x, RankSumMethod::Auto).unwrap();
            proptest::prop_assert!((0.0..=1.0).contains(&a.p_value));
            proptest::prop_assert!((a.p_value - b.p_value).abs() < 1e-12);
            proptest::prop_assert!((a.u + b.u - (x.len() * y.len()) as f64).abs() < 1e-9);
        }
    }
}
