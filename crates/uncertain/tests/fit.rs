//! Liu's least squares: recovering known parameters, and data that cannot determine them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use skyfront_uncertain::fit::{Family, FitOptions, least_squares, least_squares_with};
use skyfront_uncertain::{
    Distribution, Error, Exponential, Linear, Lognormal, Normal, UncertaintyDistribution, Zigzag,
};

fn exact_points(d: &Distribution, xs: &[f64]) -> Vec<(f64, f64)> {
    xs.iter().map(|&x| (x, d.cdf(x))).collect()
}

fn sum_of_squares(d: &Distribution, points: &[(f64, f64)]) -> f64 {
    points.iter().map(|&(x, a)| (d.cdf(x) - a).powi(2)).sum()
}

#[test]
fn recovers_every_family_from_exact_points() {
    let cases: Vec<(Family, Distribution, Vec<f64>)> = vec![
        (
            Family::Normal,
            Normal::new(4.39, 1.23).unwrap().into(),
            vec![1.0, 3.0, 4.0, 5.5, 8.0],
        ),
        (
            Family::Lognormal,
            Lognormal::new(0.7, 0.4).unwrap().into(),
            vec![0.5, 1.5, 2.0, 3.0, 6.0],
        ),
        (
            Family::Exponential,
            Exponential::new(0.27).unwrap().into(),
            vec![0.5, 2.0, 5.0, 9.0],
        ),
        // Points outside [a, b] (alpha 0 or 1) are part of the objective too.
        (
            Family::Linear,
            Linear::new(4.36, 7.59).unwrap().into(),
            vec![3.0, 4.5, 6.0, 7.0, 9.0],
        ),
        (
            Family::Zigzag,
            Zigzag::new(1.0, 2.0, 4.0).unwrap().into(),
            vec![0.5, 1.2, 1.8, 2.5, 3.0, 3.9, 5.0],
        ),
    ];
    for (family, truth, xs) in cases {
        let points = exact_points(&truth, &xs);
        let fit = least_squares(family, &points).unwrap();
        assert!(
            fit.sum_of_squares < 1e-24,
            "{family:?}: {}",
            fit.sum_of_squares
        );
        let (got, want) = (parameters(&fit.distribution), parameters(&truth));
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() < 1e-8 * (1.0 + w.abs()),
                "{family:?}: {got:?} vs {want:?}"
            );
        }
    }
}

fn parameters(d: &Distribution) -> Vec<f64> {
    match d {
        Distribution::Normal(n) => vec![n.e(), n.sigma()],
        Distribution::Lognormal(n) => vec![n.e(), n.sigma()],
        Distribution::Exponential(x) => vec![x.lambda()],
        Distribution::Linear(l) => vec![l.a(), l.b()],
        Distribution::Zigzag(z) => vec![z.a(), z.b(), z.c()],
        other => panic!("{other:?}"),
    }
}

#[test]
fn noisy_data_reach_a_least_squares_minimum() {
    // Perturbed normal data: the fit must beat the start guess and be a local minimum
    // (no small parameter change lowers the sum of squares).
    let points = vec![
        (1.0, 0.05),
        (3.0, 0.22),
        (4.0, 0.41),
        (5.0, 0.7),
        (6.5, 0.86),
        (8.0, 0.97),
    ];
    let fit = least_squares(Family::Normal, &points).unwrap();
    let Distribution::Normal(n) = fit.distribution else {
        panic!()
    };
    let best = sum_of_squares(&fit.distribution, &points);
    assert!((best - fit.sum_of_squares).abs() < 1e-18);
    for (de, ds) in [(1e-4, 0.0), (-1e-4, 0.0), (0.0, 1e-4), (0.0, -1e-4)] {
        let nearby: Distribution = Normal::new(n.e() + de, n.sigma() + ds).unwrap().into();
        assert!(sum_of_squares(&nearby, &points) >= best, "{de} {ds}");
    }
}

#[test]
fn data_that_cannot_determine_the_parameters() {
    assert!(matches!(
        least_squares(Family::Normal, &[(1.0, 0.5)]),
        Err(Error::TooFewPoints {
            needed: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        least_squares(Family::Normal, &[(2.0, 0.3), (2.0, 0.6), (2.0, 0.9)]),
        Err(Error::Underdetermined { .. })
    ));
    assert!(matches!(
        least_squares(Family::Normal, &[(1.0, 0.8), (2.0, 0.3)]),
        Err(Error::Underdetermined { .. })
    ));
    assert!(matches!(
        least_squares(Family::Linear, &[(1.0, 0.0), (2.0, 1.0), (3.0, 1.0)]),
        Err(Error::Underdetermined { .. })
    ));
    assert!(matches!(
        least_squares(Family::Exponential, &[(-1.0, 0.3)]),
        Err(Error::Underdetermined { .. })
    ));
    assert!(matches!(
        least_squares(Family::Zigzag, &[(1.0, 0.2), (2.0, 0.6), (2.0, 0.7)]),
        Err(Error::Underdetermined { .. })
    ));
    assert!(matches!(
        least_squares(Family::Normal, &[(f64::NAN, 0.5), (1.0, 0.2)]),
        Err(Error::InvalidPoint { index: 0, .. })
    ));
    assert!(matches!(
        least_squares(Family::Normal, &[(0.0, 1.5), (1.0, 0.2)]),
        Err(Error::InvalidPoint { index: 0, .. })
    ));
    let options = FitOptions {
        max_iterations: 0,
        ..FitOptions::default()
    };
    assert!(matches!(
        least_squares_with(Family::Normal, &[(0.0, 0.5), (1.0, 0.7)], &options),
        Err(Error::InvalidParameter { .. })
    ));
}

/// The same recovery with the data scaled to 1e300 and to 1e-300, and to 1e-6 (QA of
/// 2026-12-25: the regression's squares overflowed or underflowed, and the fits failed with
/// "fewer distinct x than parameters", "lambda = NaN" or "a = 1e-6 >= b = 1e-6", parameters
/// the user never gave): fitted in units of a power of two, the parameters scaled back, to
/// the same relative accuracy.
#[test]
fn recovers_every_family_at_any_scale() {
    for scale in [1e300, 1e-300, 1e-6, 3e15] {
        let cases: Vec<(Family, Distribution, Vec<f64>)> = vec![
            (
                Family::Normal,
                Normal::new(4.39 * scale, 1.23 * scale).unwrap().into(),
                vec![1.0, 3.0, 4.0, 5.5, 8.0],
            ),
            (
                Family::Exponential,
                Exponential::new(0.27 / scale).unwrap().into(),
                vec![0.5, 2.0, 5.0, 9.0],
            ),
            (
                Family::Linear,
                Linear::new(4.36 * scale, 7.59 * scale).unwrap().into(),
                vec![3.0, 4.5, 6.0, 7.0, 9.0],
            ),
            (
                Family::Zigzag,
                Zigzag::new(1.0 * scale, 2.0 * scale, 4.0 * scale)
                    .unwrap()
                    .into(),
                vec![0.5, 1.2, 1.8, 2.5, 3.0, 3.9, 5.0],
            ),
        ];
        for (family, truth, xs) in cases {
            let xs: Vec<f64> = xs.iter().map(|x| x * scale).collect();
            let points = exact_points(&truth, &xs);
            let fit = least_squares(family, &points)
                .unwrap_or_else(|e| panic!("{family:?} at {scale:e}: {e}"));
            assert!(
                fit.sum_of_squares < 1e-24,
                "{family:?} at {scale:e}: {}",
                fit.sum_of_squares
            );
            assert_eq!(
                fit.sum_of_squares,
                sum_of_squares(&fit.distribution, &points)
            );
            let (got, want) = (parameters(&fit.distribution), parameters(&truth));
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() < 1e-8 * w.abs(),
                    "{family:?} at {scale:e}: {got:?} vs {want:?}"
                );
            }
        }
    }
    // A normal centred at 0 with points to +-1e300 (the squares of the regression overflowed).
    let points = [(-1e300, 0.1), (0.0, 0.5), (1e300, 0.9)];
    let fit = least_squares(Family::Normal, &points).unwrap();
    assert!(fit.sum_of_squares < 1e-24, "{}", fit.sum_of_squares);
}
