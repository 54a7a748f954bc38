//! Closed-form moments against tanh-sinh quadrature of the inverse distribution, for every
//! family, and hand-checked values.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use skyfront_uncertain::{
    Constant, Distribution, Empirical, Error, Exponential, Linear, Lognormal, Moment, Normal,
    UncertaintyDistribution, Zigzag,
};

const TOLERANCE: f64 = 1e-10;

fn relative_error(numeric: f64, exact: f64) -> f64 {
    if exact == 0.0 {
        numeric.abs()
    } else {
        ((numeric - exact) / exact).abs()
    }
}

fn check(distribution: &Distribution) -> (f64, f64) {
    let e = distribution.expected_value().unwrap();
    let v = distribution.variance().unwrap();
    let numeric_e = distribution.numeric_expected_value().unwrap();
    let numeric_v = distribution.numeric_variance().unwrap();
    let error_e = relative_error(numeric_e, e);
    let error_v = relative_error(numeric_v, v);
    assert!(
        error_e <= TOLERANCE,
        "{distribution:?}: E {e} vs numeric {numeric_e} (relative error {error_e:e})"
    );
    assert!(
        error_v <= TOLERANCE,
        "{distribution:?}: V {v} vs numeric {numeric_v} (relative error {error_v:e})"
    );
    (error_e, error_v)
}

fn families() -> Vec<Distribution> {
    let mut all: Vec<Distribution> = vec![
        Linear::new(4.36, 7.59).unwrap().into(),
        Linear::new(-3.0, 1e-3).unwrap().into(),
        Linear::new(6.86, 9.48).unwrap().into(),
        Zigzag::new(1.0, 2.0, 4.0).unwrap().into(),
        Zigzag::new(-5.0, 0.5, 0.75).unwrap().into(),
        Normal::new(4.39, 1.23).unwrap().into(),
        Normal::new(12.31, 2.17).unwrap().into(),
        Normal::new(-1.0, 1e-3).unwrap().into(),
        Normal::new(0.0, 50.0).unwrap().into(),
        Exponential::new(0.27).unwrap().into(),
        Exponential::new(15.0).unwrap().into(),
        Empirical::new(vec![(1.0, 0.1), (2.0, 0.5), (3.0, 0.5), (5.0, 0.95)])
            .unwrap()
            .into(),
        Empirical::new(vec![(-1.0, 0.0), (0.0, 0.2), (4.0, 1.0)])
            .unwrap()
            .into(),
        Constant::new(3.5).unwrap().into(),
    ];
    // Lognormal across the range where the variance exists (k = sqrt(3) sigma / pi < 1/2),
    // including the series branch (k pi < 0.1) of the variance.
    for (e, sigma) in [
        (0.0, 0.01),
        (1.0, 0.05),
        (0.5, 0.2),
        (1.5, 0.5),
        (-2.0, 0.7),
        (2.0, 0.85),
    ] {
        all.push(Lognormal::new(e, sigma).unwrap().into());
    }
    all
}

#[test]
fn closed_forms_match_quadrature_for_every_family() {
    let mut worst = (0.0f64, 0.0f64);
    for distribution in families() {
        let (e, v) = check(&distribution);
        worst = (worst.0.max(e), worst.1.max(v));
    }
    println!("worst relative error: E {:e}, V {:e}", worst.0, worst.1);
}

#[test]
fn lognormal_expected_value_where_the_variance_is_infinite() {
    // 1/2 <= k < 1: E exists, V does not.
    for sigma in [1.0, 1.3, 1.6] {
        let d = Lognormal::new(0.3, sigma).unwrap();
        let e = d.expected_value().unwrap();
        let numeric = d.numeric_expected_value().unwrap();
        assert!(
            relative_error(numeric, e) <= TOLERANCE,
            "sigma {sigma}: {e} vs {numeric}"
        );
        assert!(matches!(
            d.variance(),
            Err(Error::InfiniteMoment {
                moment: Moment::Variance,
                ..
            })
        ));
    }
}

#[test]
fn lognormal_moments_that_do_not_exist_are_typed_errors() {
    // The paper's Section 6 LOGN(12.31, 2.17): k = 1.196 > 1.
    let d = Lognormal::new(12.31, 2.17).unwrap();
    match d.expected_value() {
        Err(Error::InfiniteMoment {
            moment: Moment::ExpectedValue,
            limit,
            ..
        }) => assert!((limit - core::f64::consts::PI / 3f64.sqrt()).abs() < 1e-15),
        other => panic!("{other:?}"),
    }
    assert!(d.std_dev().is_err());
    // Quadrature does not silently return a number either.
    assert!(d.numeric_expected_value().is_err());
}

#[test]
fn normal_is_a_logistic_curve() {
    let d = Normal::new(0.0, 1.0).unwrap();
    // Phi(sigma) = 1 / (1 + exp(-pi / sqrt(3))) = 0.85982..., not the Gaussian 0.8413.
    let expected = 1.0 / (1.0 + (-core::f64::consts::PI / 3f64.sqrt()).exp());
    assert!((d.cdf(1.0) - expected).abs() < 1e-15);
    assert!((d.cdf(1.0) - 0.859_820).abs() < 1e-6);
}

#[test]
fn hand_values() {
    // L(4.36, 7.59): E = 5.975, V = 3.23^2 / 12.
    let l = Linear::new(4.36, 7.59).unwrap();
    assert!((l.expected_value().unwrap() - 5.975).abs() < 1e-14);
    assert!((l.variance().unwrap() - 3.23f64.powi(2) / 12.0).abs() < 1e-14);
    // Z(1, 2, 4): E = (1 + 4 + 4) / 4.
    let z = Zigzag::new(1.0, 2.0, 4.0).unwrap();
    assert!((z.expected_value().unwrap() - 2.25).abs() < 1e-15);
    // E(0.27): E = 1 / 0.27.
    let x = Exponential::new(0.27).unwrap();
    assert!((x.expected_value().unwrap() - 1.0 / 0.27).abs() < 1e-14);
    // LOGN(0, sigma) with k = 1/2 (sigma = pi / (2 sqrt(3))): E = (pi / 2) / sin(pi / 2).
    let sigma = core::f64::consts::PI / (2.0 * 3f64.sqrt());
    let ln = Lognormal::new(0.0, sigma).unwrap();
    assert!((ln.expected_value().unwrap() - core::f64::consts::FRAC_PI_2).abs() < 1e-14);
    // Empirical (0, 0), (1, 1) is L(0, 1).
    let emp = Empirical::new(vec![(0.0, 0.0), (1.0, 1.0)]).unwrap();
    assert!((emp.expected_value().unwrap() - 0.5).abs() < 1e-15);
    assert!((emp.variance().unwrap() - 1.0 / 12.0).abs() < 1e-15);
    // Constant.
    let c = Constant::new(-2.0).unwrap();
    assert_eq!(c.variance().unwrap(), 0.0);
    assert_eq!(c.inverse(0.3).unwrap(), -2.0);
}

#[test]
fn lognormal_variance_series_meets_the_direct_formula() {
    // Around k pi = 0.1 both branches must agree.
    let k_switch = 0.1 / core::f64::consts::PI;
    let sigma_switch = k_switch * core::f64::consts::PI / 3f64.sqrt();
    let below = Lognormal::new(0.0, sigma_switch * (1.0 - 1e-9)).unwrap();
    let above = Lognormal::new(0.0, sigma_switch * (1.0 + 1e-9)).unwrap();
    let (vb, va) = (below.variance().unwrap(), above.variance().unwrap());
    assert!(((va - vb) / vb).abs() < 1e-8, "{vb} {va}");
    // And to the delta-method limit exp(2e) sigma^2 for small sigma.
    let tiny = Lognormal::new(0.0, 1e-6).unwrap();
    assert!((tiny.variance().unwrap() / 1e-12 - 1.0).abs() < 1e-9);
}

/// Parameters whose difference or sum overflows are refused, not accepted with a `Phi` of 0
/// everywhere and an infinite variance (QA of 2026-12-25); wide ones that fit are accepted and
/// keep their closed forms.
#[test]
fn parameters_whose_width_overflows_are_refused() {
    for result in [
        Linear::new(-1e308, 1e308).map(|_| ()),
        Linear::new(1e308, 1.7e308).map(|_| ()),
        Zigzag::new(-1e308, 0.0, 1e308).map(|_| ()),
        Zigzag::new(-9e307, 0.0, 1.0).map(|_| ()),
    ] {
        assert!(
            matches!(result, Err(Error::InvalidParameter { .. })),
            "{result:?}"
        );
    }
    let wide = Linear::new(-4e307, 4e307).unwrap();
    assert_eq!(wide.cdf(0.0), 0.5);
    // Its variance, (8e307)^2 / 12, overflows: an error through `Distribution`.
    assert!(Distribution::from(wide).variance().is_err());
    let zigzag = Zigzag::new(-2e307, 0.0, 2e307).unwrap();
    assert_eq!(zigzag.cdf(0.0), 0.5);
}

/// A moment past the largest `f64` is an error of every family itself, not `Ok(inf)` (QA of
/// 2026-12-25: only `Distribution` refused it), and the error names the moment; moments that
/// fit stay their closed forms.
#[test]
fn every_family_refuses_a_moment_that_overflows() {
    let variance_overflows: Vec<(&str, Result<f64, Error>)> = vec![
        ("linear", Linear::new(-4e307, 4e307).unwrap().variance()),
        (
            "zigzag",
            Zigzag::new(-2e307, 0.0, 2e307).unwrap().variance(),
        ),
        ("normal", Normal::new(0.0, 1e200).unwrap().variance()),
        ("lognormal", Lognormal::new(400.0, 0.1).unwrap().variance()),
        ("exponential", Exponential::new(1e-200).unwrap().variance()),
        (
            "empirical",
            Empirical::new(vec![(-1e200, 0.0), (1e200, 1.0)])
                .unwrap()
                .variance(),
        ),
    ];
    for (family, result) in variance_overflows {
        assert!(
            matches!(
                result,
                Err(Error::NonFiniteValue {
                    context: "the variance",
                    ..
                })
            ),
            "{family}: {result:?}"
        );
    }
    let mean_overflows: Vec<(&str, Result<f64, Error>)> = vec![
        (
            "lognormal",
            Lognormal::new(800.0, 0.1).unwrap().expected_value(),
        ),
        (
            "exponential",
            Exponential::new(1e-310).unwrap().expected_value(),
        ),
    ];
    for (family, result) in mean_overflows {
        assert!(
            matches!(
                result,
                Err(Error::NonFiniteValue {
                    context: "the expected value",
                    ..
                })
            ),
            "{family}: {result:?}"
        );
    }
    // Just inside: N(0, 1e154) has the variance 1e308.
    assert_eq!(Normal::new(0.0, 1e154).unwrap().variance().unwrap(), 1e308);
    assert_eq!(
        Exponential::new(1e-150).unwrap().variance().unwrap(),
        1.0 / (1e-150 * 1e-150)
    );
}
