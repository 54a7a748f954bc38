//! The fast path `E = A.m + c`, `V = A^T G A` against direct quadrature.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use proptest::prelude::*;
use skyfront_uncertain::quadrature::numeric_gram_entry;
use skyfront_uncertain::{
    Argument, Constant, Distribution, Empirical, Error, Exponential, Linear, Lognormal,
    MonotoneFunction, MonotoneSum, Normal, Transformed, UncertaintyDistribution, Zigzag,
    closed_form_gram_entry,
};

fn relative_error(value: f64, reference: f64) -> f64 {
    if reference == 0.0 {
        value.abs()
    } else {
        ((value - reference) / reference).abs()
    }
}

#[test]
fn closed_form_gram_entries_match_direct_integration() {
    let families: Vec<Distribution> = vec![
        Linear::new(4.36, 7.59).unwrap().into(),
        Linear::new(-1.0, 0.5).unwrap().into(),
        Normal::new(5.32, 2.13).unwrap().into(),
        Normal::new(-4.0, 0.3).unwrap().into(),
        Exponential::new(0.27).unwrap().into(),
        Exponential::new(3.0).unwrap().into(),
        Constant::new(2.0).unwrap().into(),
    ];
    let mut checked = 0;
    for a in &families {
        for b in &families {
            let (ta, tb) = (
                Transformed::identity(a.clone()),
                Transformed::identity(b.clone()),
            );
            let closed = closed_form_gram_entry(&ta, &tb).expect("closed form listed");
            let numeric = numeric_gram_entry(a, b).unwrap();
            let error = if closed == 0.0 {
                numeric.abs()
            } else {
                relative_error(numeric, closed)
            };
            assert!(error < 1e-12, "{a:?} {b:?}: {closed} vs {numeric}");
            checked += 1;
        }
    }
    assert_eq!(checked, 49);
}

#[test]
fn gram_hand_values() {
    // PAPER-NOTES: linear-normal w s sqrt(3) / (2 pi), normal-exponential s pi / (2 sqrt(3) l).
    let l = Transformed::identity(Linear::new(0.0, 2.0).unwrap());
    let n = Transformed::identity(Normal::new(1.0, 3.0).unwrap());
    let x = Transformed::identity(Exponential::new(0.5).unwrap());
    let pi = core::f64::consts::PI;
    let s3 = 3f64.sqrt();
    assert!((closed_form_gram_entry(&l, &n).unwrap() - 2.0 * 3.0 * s3 / (2.0 * pi)).abs() < 1e-15);
    assert!((closed_form_gram_entry(&n, &x).unwrap() - 3.0 * pi / (2.0 * s3 * 0.5)).abs() < 1e-14);
    assert!((closed_form_gram_entry(&l, &x).unwrap() - 2.0 / (4.0 * 0.5)).abs() < 1e-15);
    assert_eq!(closed_form_gram_entry(&x, &x).unwrap(), 4.0);
    // Clamped powers have no closed form here.
    let radar = Transformed::clamped_power(Normal::new(4.39, 1.23).unwrap(), 4.0).unwrap();
    assert!(closed_form_gram_entry(&radar, &n).is_none());
}

#[test]
fn two_normals_add_their_sigmas() {
    let sum = MonotoneSum::new([
        Transformed::identity(Normal::new(1.0, 2.0).unwrap()),
        Transformed::identity(Normal::new(3.0, 0.5).unwrap()),
    ])
    .unwrap();
    let std = sum.std_dev(&[1.0, 1.0]).unwrap();
    assert!((std - 2.5).abs() < 1e-14, "{std}");
}

fn mixed_terms() -> Vec<Transformed> {
    vec![
        Transformed::identity(Linear::new(4.36, 7.59).unwrap()),
        Transformed::identity(Normal::new(12.31, 2.17).unwrap()),
        Transformed::identity(Exponential::new(0.27).unwrap()),
        Transformed::clamped_power(Normal::new(4.39, 1.23).unwrap(), 4.0).unwrap(),
        Transformed::clamped_power(Normal::new(0.5, 1.0).unwrap(), 1.0).unwrap(),
        Transformed::clamped_power(Linear::new(-1.0, 9.48).unwrap(), 2.5).unwrap(),
        Transformed::identity(Zigzag::new(1.0, 2.0, 4.0).unwrap()),
        Transformed::clamped_power(Lognormal::new(0.2, 0.2).unwrap(), 2.0).unwrap(),
        Transformed::identity(Empirical::new(vec![(1.0, 0.1), (2.0, 0.4), (3.5, 0.9)]).unwrap()),
        Transformed::identity(Constant::new(1.5).unwrap()),
    ]
}

fn reference_function(
    terms: &[Transformed],
    coefficients: Vec<f64>,
    constant: f64,
) -> MonotoneFunction<impl Fn(&[f64]) -> f64> {
    MonotoneFunction::new(
        terms.iter().cloned().map(Argument::increasing).collect(),
        move |x: &[f64]| {
            x.iter()
                .zip(&coefficients)
                .map(|(value, a)| a * value)
                .sum::<f64>()
                + constant
        },
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn fast_path_matches_direct_quadrature(
        coefficients in proptest::collection::vec(0.0f64..10.0, 10),
        constant in -100.0f64..100.0,
    ) {
        let terms = mixed_terms();
        let sum = MonotoneSum::new(terms.clone()).unwrap();
        let fast = sum.moments(&coefficients, constant).unwrap();
        // Direct quadrature of the inverse of the sum (item 3, Theorem 1).
        let reference = reference_function(&terms, coefficients.clone(), constant);
        let e = reference.expected_value().unwrap();
        let v = reference.variance().unwrap();
        prop_assert!(relative_error(fast.expected_value, e) <= 1e-10,
            "E fast {} direct {}", fast.expected_value, e);
        prop_assert!(relative_error(fast.variance, v) <= 1e-10,
            "V fast {} direct {}", fast.variance, v);
        // The unchecked path gives the same bits.
        prop_assert_eq!(sum.moments_unchecked(&coefficients, constant), fast);
    }

    #[test]
    fn inverse_of_the_sum_and_its_chance_measures(
        coefficients in proptest::collection::vec(0.0f64..5.0, 10),
        alpha in 0.001f64..0.999,
    ) {
        let terms = mixed_terms();
        let sum = MonotoneSum::new(terms.clone()).unwrap();
        let weighted = sum.weighted(&coefficients, 2.0).unwrap();
        let expected: f64 = terms.iter().zip(&coefficients)
            .map(|(t, a)| a * t.inverse(alpha).unwrap()).sum::<f64>() + 2.0;
        let inverse = weighted.inverse(alpha).unwrap();
        prop_assert!(relative_error(inverse, expected) < 1e-14);
        let reference = reference_function(&terms, coefficients.clone(), 2.0);
        prop_assert!(relative_error(reference.inverse(alpha).unwrap(), expected) < 1e-14);
        // M{f <= Psi^-1(beta)} = beta (the constant term is continuous-free but the others
        // make the sum strictly increasing as long as one coefficient of a strictly
        // increasing term is positive).
        if coefficients[..3].iter().any(|a| *a > 1e-3) {
            let bound = weighted.belief_level_inverse(alpha).unwrap();
            prop_assert!((weighted.chance_at_most(bound) - alpha).abs() < 1e-12);
            prop_assert!((weighted.chance_at_least(bound) - (1.0 - alpha)).abs() < 1e-12);
            prop_assert!((reference.cdf(bound).unwrap() - alpha).abs() < 1e-12);
        }
    }
}

#[test]
fn gram_matrix_is_symmetric_and_non_negative() {
    let sum = MonotoneSum::new(mixed_terms()).unwrap();
    let n = sum.len();
    for j in 0..n {
        for k in 0..n {
            let g = sum.gram_entry(j, k).unwrap();
            assert!(g >= 0.0);
            assert_eq!(g, sum.gram_entry(k, j).unwrap());
        }
    }
    assert!(sum.gram_entry(n, 0).is_none());
}

#[test]
fn bad_coefficients_are_typed_errors() {
    let sum = MonotoneSum::new(mixed_terms()).unwrap();
    let mut coefficients = vec![1.0; 10];
    coefficients[3] = -0.5;
    assert!(matches!(
        sum.moments(&coefficients, 0.0),
        Err(Error::InvalidCoefficient { index: 3, .. })
    ));
    coefficients[3] = f64::NAN;
    assert!(matches!(
        sum.variance(&coefficients),
        Err(Error::InvalidCoefficient { index: 3, .. })
    ));
    assert!(matches!(
        sum.expected_value(&[1.0; 9], 0.0),
        Err(Error::LengthMismatch {
            expected: 10,
            found: 9,
            ..
        })
    ));
    assert!(matches!(
        sum.moments(&[1.0; 10], f64::INFINITY),
        Err(Error::NonFiniteValue { .. })
    ));
    assert!(matches!(
        sum.inverse(&[1.0; 10], 0.0, 1.0),
        Err(Error::LevelOutOfRange { .. })
    ));
}

#[test]
fn infinite_variance_term_is_rejected() {
    // LOGN(0, 1): k = 0.55 > 1/2, so the variance is infinite.
    let result = MonotoneSum::new([Transformed::identity(Lognormal::new(0.0, 1.0).unwrap())]);
    assert!(
        matches!(result, Err(Error::InfiniteMoment { .. })),
        "{result:?}"
    );
    // Squaring LOGN(0, 0.6) doubles sigma to 1.2 (k = 0.66).
    let squared = Transformed::clamped_power(Lognormal::new(0.0, 0.6).unwrap(), 2.0).unwrap();
    assert!(matches!(
        MonotoneSum::new([squared]),
        Err(Error::InfiniteMoment { .. })
    ));
}

#[test]
fn empty_sum_is_its_constant() {
    let sum = MonotoneSum::new(Vec::new()).unwrap();
    let m = sum.moments(&[], 4.0).unwrap();
    assert_eq!((m.expected_value, m.variance), (4.0, 0.0));
}

#[test]
fn radar_term_expected_value_is_not_the_fourth_power_of_the_mean() {
    // PAPER-NOTES: E[xi^4] for N(e, s) without the clamp is e^4 + 6 e^2 s^2 + 21 s^4 / 5.
    // With the clamp the difference is the clamped-off lower tail only.
    let (e, s) = (4.39f64, 1.23f64);
    let unclamped = e.powi(4) + 6.0 * e * e * s * s + 21.0 * s.powi(4) / 5.0;
    let radar = Transformed::clamped_power(Normal::new(e, s).unwrap(), 4.0).unwrap();
    let clamped = radar.expected_value().unwrap();
    // Numeric integral of x^4 over the clamped-off levels (Phi^-1 < 0), independent check.
    let normal = Normal::new(e, s).unwrap();
    let alpha0 = normal.cdf(0.0);
    let tail = skyfront_uncertain::quadrature::integrate(
        |l| {
            if l.alpha() < alpha0 {
                normal.inverse_at(l).powi(4)
            } else {
                0.0
            }
        },
        &[alpha0],
    )
    .unwrap();
    assert!(
        relative_error(clamped, unclamped - tail) < 1e-12,
        "{clamped} {unclamped} {tail}"
    );
    assert!(((unclamped - clamped) / unclamped) < 1e-3);
}

#[cfg(feature = "serde")]
#[test]
fn serde_round_trip_of_a_sum() {
    let sum = MonotoneSum::new(mixed_terms()).unwrap();
    let json = serde_json::to_string(&sum).unwrap();
    let back: MonotoneSum = serde_json::from_str(&json).unwrap();
    assert_eq!(back, sum);
}

#[test]
fn fast_path_worst_error_over_seeded_coefficients() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(2021);
    let terms = mixed_terms();
    let sum = MonotoneSum::new(terms.clone()).unwrap();
    let (mut worst_e, mut worst_v) = (0.0f64, 0.0f64);
    for _ in 0..20 {
        let coefficients: Vec<f64> = (0..10).map(|_| rng.random_range(0.0..10.0)).collect();
        let fast = sum.moments(&coefficients, 1.0).unwrap();
        let reference = reference_function(&terms, coefficients, 1.0);
        worst_e = worst_e.max(relative_error(
            fast.expected_value,
            reference.expected_value().unwrap(),
        ));
        worst_v = worst_v.max(relative_error(fast.variance, reference.variance().unwrap()));
    }
    println!("fast path vs direct quadrature, worst relative error: E {worst_e:e}, V {worst_v:e}");
    assert!(worst_e <= 1e-10 && worst_v <= 1e-10);
}

#[test]
fn every_size_of_normal_sum_gives_the_sum_of_sigmas() {
    // Sums of normals are normal with sigma = sum A_j sigma_j (Theorem 1), for every size
    // (fixed-size kernels up to 16, the blocked path beyond).
    for n in 1..=40 {
        let sigmas: Vec<f64> = (0..n).map(|j| 0.5 + 0.1 * j as f64).collect();
        let means: Vec<f64> = (0..n).map(|j| j as f64 - 3.0).collect();
        let sum = MonotoneSum::new(
            sigmas
                .iter()
                .zip(&means)
                .map(|(&s, &e)| Transformed::identity(Normal::new(e, s).unwrap())),
        )
        .unwrap();
        let coefficients: Vec<f64> = (0..n).map(|j| 1.0 + (j % 3) as f64).collect();
        let m = sum.moments(&coefficients, 2.5).unwrap();
        let sigma: f64 = coefficients.iter().zip(&sigmas).map(|(a, s)| a * s).sum();
        let mean: f64 = coefficients
            .iter()
            .zip(&means)
            .map(|(a, e)| a * e)
            .sum::<f64>()
            + 2.5;
        assert!(relative_error(m.std_dev(), sigma) < 1e-14, "n {n}");
        assert!(
            (m.expected_value - mean).abs() < 1e-12 * (1.0 + mean.abs()),
            "n {n}"
        );
        assert_eq!(sum.moments_unchecked(&coefficients, 2.5), m);
        // A wrong length through the unchecked path must not panic (release builds).
        if !cfg!(debug_assertions) {
            let _ = sum.moments_unchecked(&coefficients[..n - 1], 2.5);
        }
    }
}

/// A threat-like term: a clamped normal radius (power 1 or 4) or a linear side.
fn threat_term(kind: u8, e: f64, sigma: f64) -> Transformed {
    match kind % 3 {
        0 => Transformed::clamped_power(Normal::new(e, sigma).unwrap(), 1.0).unwrap(),
        1 => Transformed::clamped_power(Linear::new(e, e + 2.0 * sigma).unwrap(), 1.0).unwrap(),
        _ => Transformed::clamped_power(Normal::new(e, sigma).unwrap(), 4.0).unwrap(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Above 32 terms the Gram matrix comes from per-term moments; every sampled entry agrees
    /// with the direct pairwise quadrature to 1e-11 of `sqrt(G_jj G_kk)`.
    #[test]
    fn large_sums_match_pairwise_quadrature(
        parameters in proptest::collection::vec((0u8..3, 1.5..9.0f64, 0.3..3.0f64), 33..48),
        pairs in proptest::collection::vec((0usize..1000, 0usize..1000), 6),
    ) {
        let terms: Vec<Transformed> =
            parameters.iter().map(|&(kind, e, sigma)| threat_term(kind, e, sigma)).collect();
        let sum = MonotoneSum::new(terms.clone()).unwrap();
        let n = terms.len();
        for (j, k) in pairs {
            let (j, k) = (j % n, k % n);
            let entry = sum.gram_entry(j, k).unwrap();
            let reference = numeric_gram_entry(&terms[j], &terms[k]).unwrap().max(0.0);
            let scale = (sum.gram_entry(j, j).unwrap() * sum.gram_entry(k, k).unwrap()).sqrt();
            prop_assert!(
                (entry - reference).abs() <= 1e-11 * scale,
                "G[{j}][{k}] = {entry} vs {reference} ({:?}, {:?})", terms[j], terms[k]
            );
        }
    }
}
