//! Invariants of every family (proptest) and validation of bad parameters.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use proptest::prelude::*;
use skyfront_uncertain::{
    Argument, BeliefLevel, Constant, Distribution, Empirical, Error, Exponential, Linear,
    Lognormal, MonotoneFunction, Normal, Transform, Transformed, UncertaintyDistribution, Zigzag,
};

fn finite() -> impl Strategy<Value = f64> {
    -1e3f64..1e3
}

fn positive() -> impl Strategy<Value = f64> {
    1e-3f64..1e2
}

/// Any valid distribution, with an x range covering its support.
fn any_distribution() -> impl Strategy<Value = Distribution> {
    prop_oneof![
        (finite(), positive()).prop_map(|(a, w)| Linear::new(a, a + w).unwrap().into()),
        (finite(), positive(), positive()).prop_map(|(a, w1, w2)| Zigzag::new(
            a,
            a + w1,
            a + w1 + w2
        )
        .unwrap()
        .into()),
        (finite(), positive()).prop_map(|(e, s)| Normal::new(e, s).unwrap().into()),
        (-5.0f64..5.0, 0.01f64..2.0).prop_map(|(e, s)| Lognormal::new(e, s).unwrap().into()),
        (0.01f64..10.0).prop_map(|l| Exponential::new(l).unwrap().into()),
        proptest::collection::vec((0.01f64..10.0, 0.0f64..1.0), 2..8).prop_map(|steps| {
            let mut x = 0.0;
            let mut alphas: Vec<f64> = steps.iter().map(|s| s.1).collect();
            alphas.sort_by(f64::total_cmp);
            let points = steps
                .iter()
                .zip(alphas)
                .map(|(s, alpha)| {
                    x += s.0;
                    (x, alpha)
                })
                .collect();
            Empirical::new(points).unwrap().into()
        }),
        finite().prop_map(|c| Constant::new(c).unwrap().into()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cdf_is_monotone_and_within_unit_interval(
        d in any_distribution(), x in -2e3f64..2e3, dx in 0.0f64..100.0,
    ) {
        let (p, q) = (d.cdf(x), d.cdf(x + dx));
        prop_assert!((0.0..=1.0).contains(&p) && (0.0..=1.0).contains(&q));
        prop_assert!(p <= q, "{p} > {q}");
        let left = d.chance_less_than(x);
        prop_assert!(left <= p && (0.0..=1.0).contains(&left));
        prop_assert!((d.chance_at_least(x) - (1.0 - left)).abs() == 0.0);
    }

    #[test]
    fn inverse_is_monotone(d in any_distribution(), a in 1e-9f64..1.0, b in 1e-9f64..1.0) {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        prop_assume!(hi < 1.0);
        prop_assert!(d.inverse(lo).unwrap() <= d.inverse(hi).unwrap());
    }

    #[test]
    fn inverse_of_cdf_is_identity_on_the_support(d in any_distribution(), alpha in 0.001f64..0.999) {
        // Pick x on the support as an inverse value, then come back.
        let x = d.inverse(alpha).unwrap();
        let level = d.cdf(x);
        let strictly_increasing = !matches!(d, Distribution::Constant(_) | Distribution::Empirical(_));
        if strictly_increasing {
            let back = d.inverse(level).unwrap();
            let scale = 1.0 + x.abs();
            prop_assert!((back - x).abs() <= 1e-9 * scale, "{x} -> {level} -> {back}");
            prop_assert!((level - alpha).abs() < 1e-9);
        } else {
            // Generalised inverse: Phi(Phi^-1(alpha)) >= alpha.
            prop_assert!(level >= alpha - 1e-12);
        }
    }

    #[test]
    fn empirical_inverse_of_cdf_inside_strict_segments(
        steps in proptest::collection::vec((0.01f64..10.0, 0.01f64..1.0), 2..8),
        t in 0.0f64..1.0,
    ) {
        let total: f64 = steps.iter().map(|s| s.1).sum();
        let mut x = 0.0;
        let mut alpha = 0.0;
        let points: Vec<(f64, f64)> = steps.iter().map(|s| {
            x += s.0;
            alpha += s.1 / (total * 1.01);
            (x, alpha)
        }).collect();
        let d = Empirical::new(points.clone()).unwrap();
        let x = points[0].0 + t * (points[points.len() - 1].0 - points[0].0);
        let back = d.inverse(d.cdf(x)).unwrap();
        prop_assert!((back - x).abs() < 1e-9 * (1.0 + x.abs()), "{x} {back}");
    }

    #[test]
    fn bad_parameters_are_errors_never_panics(a in any::<f64>(), b in any::<f64>(), c in any::<f64>()) {
        // Whatever the bits, construction returns Ok or Err and Ok values are valid.
        if let Ok(l) = Linear::new(a, b) { prop_assert!(a.is_finite() && b.is_finite() && a < b); let _ = l; }
        if Zigzag::new(a, b, c).is_ok() { prop_assert!(a < b && b < c && c.is_finite() && a.is_finite()); }
        if Normal::new(a, b).is_ok() { prop_assert!(a.is_finite() && b.is_finite() && b > 0.0); }
        if Lognormal::new(a, b).is_ok() { prop_assert!(a.is_finite() && b.is_finite() && b > 0.0); }
        if Exponential::new(a).is_ok() { prop_assert!(a.is_finite() && a > 0.0); }
        if Constant::new(a).is_ok() { prop_assert!(a.is_finite()); }
        let _ = Empirical::new(vec![(a, b.fract().abs()), (c, 0.5)]);
        let _ = Transformed::new(Normal::new(0.0, 1.0).unwrap(), Transform::ClampedPower { exponent: a });
        let _ = BeliefLevel::new(a);
    }

    #[test]
    fn decreasing_argument_reflects_the_level(e in finite(), s in positive(), alpha in 0.001f64..0.999) {
        // -xi for xi ~ N(e, s) has inverse -(e + s k t(1 - alpha)) = -e + s k t(alpha).
        let f = MonotoneFunction::new(
            vec![Argument::decreasing(Normal::new(e, s).unwrap())],
            |x: &[f64]| -x[0],
        ).unwrap();
        let expected = Normal::new(-e, s).unwrap().inverse(alpha).unwrap();
        let got = f.inverse(alpha).unwrap();
        prop_assert!((got - expected).abs() <= 1e-12 * (1.0 + expected.abs()));
    }
}

#[test]
fn each_bad_parameter_gives_its_error() {
    assert!(matches!(
        Linear::new(2.0, 2.0),
        Err(Error::UnorderedParameters { .. })
    ));
    assert!(matches!(
        Linear::new(3.0, 2.0),
        Err(Error::UnorderedParameters { .. })
    ));
    assert!(matches!(
        Linear::new(f64::NAN, 2.0),
        Err(Error::InvalidParameter { name: "a", .. })
    ));
    assert!(matches!(
        Linear::new(0.0, f64::INFINITY),
        Err(Error::InvalidParameter { name: "b", .. })
    ));
    assert!(matches!(
        Zigzag::new(0.0, 2.0, 1.0),
        Err(Error::UnorderedParameters {
            lower_name: "b",
            ..
        })
    ));
    assert!(matches!(
        Normal::new(0.0, 0.0),
        Err(Error::InvalidParameter { name: "sigma", .. })
    ));
    assert!(matches!(
        Normal::new(0.0, -1.0),
        Err(Error::InvalidParameter { name: "sigma", .. })
    ));
    assert!(matches!(
        Normal::new(f64::NEG_INFINITY, 1.0),
        Err(Error::InvalidParameter { name: "e", .. })
    ));
    assert!(matches!(
        Lognormal::new(0.0, f64::NAN),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Exponential::new(0.0),
        Err(Error::InvalidParameter { name: "lambda", .. })
    ));
    assert!(matches!(
        Constant::new(f64::NAN),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Empirical::new(vec![(1.0, 0.2)]),
        Err(Error::TooFewPoints {
            needed: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        Empirical::new(vec![(2.0, 0.2), (1.0, 0.5)]),
        Err(Error::InvalidPoint { index: 1, .. })
    ));
    assert!(matches!(
        Empirical::new(vec![(1.0, 0.6), (2.0, 0.5)]),
        Err(Error::InvalidPoint { index: 1, .. })
    ));
    assert!(matches!(
        Empirical::new(vec![(1.0, 0.6), (2.0, 1.5)]),
        Err(Error::InvalidPoint { index: 1, .. })
    ));
    assert!(matches!(
        Transformed::clamped_power(Normal::new(0.0, 1.0).unwrap(), 0.0),
        Err(Error::InvalidParameter {
            name: "exponent",
            ..
        })
    ));
    let n = Normal::new(0.0, 1.0).unwrap();
    for alpha in [0.0, 1.0, -1.0, f64::NAN] {
        assert!(matches!(
            n.inverse(alpha),
            Err(Error::LevelOutOfRange { .. })
        ));
        assert!(matches!(
            n.belief_level_inverse(alpha),
            Err(Error::LevelOutOfRange { .. })
        ));
    }
    assert!(matches!(
        MonotoneFunction::new(Vec::new(), |_: &[f64]| 0.0),
        Err(Error::NoVariables { .. })
    ));
}

#[test]
fn error_is_send_sync_static() {
    fn assert_traits<T: Send + Sync + 'static + std::error::Error>() {}
    assert_traits::<Error>();
    let message = Normal::new(0.0, -1.0).unwrap_err().to_string();
    assert_eq!(
        message,
        "invalid parameter sigma = -1 of normal: must be finite and > 0"
    );
}

#[test]
fn atoms_have_distinct_at_most_and_at_least() {
    let c = Constant::new(2.0).unwrap();
    assert_eq!(c.chance_at_most(2.0), 1.0);
    assert_eq!(c.chance_at_least(2.0), 1.0);
    assert_eq!(c.chance_at_least(2.5), 0.0);
    let e = Empirical::new(vec![(1.0, 0.3), (2.0, 0.8)]).unwrap();
    assert_eq!(e.cdf(1.0), 0.3);
    assert_eq!(e.chance_at_least(1.0), 1.0);
    assert_eq!(e.inverse(0.2).unwrap(), 1.0);
    assert_eq!(e.inverse(0.9).unwrap(), 2.0);
    // The clamped radius max(xi, 0)^4 has an atom at 0 of size Phi(0).
    let n = Normal::new(1.0, 1.0).unwrap();
    let clamped = Transformed::clamped_power(n, 4.0).unwrap();
    assert_eq!(clamped.cdf(0.0), n.cdf(0.0));
    assert_eq!(clamped.chance_at_least(0.0), 1.0);
    assert!((clamped.cdf(16.0) - n.cdf(2.0)).abs() < 1e-15);
}

#[test]
fn operational_law_distribution_by_root_finding() {
    // xi_1 + xi_2 for N(1, 1) and N(2, 3) is N(3, 4) (Theorem 1).
    let f = MonotoneFunction::new(
        vec![
            Argument::increasing(Normal::new(1.0, 1.0).unwrap()),
            Argument::increasing(Normal::new(2.0, 3.0).unwrap()),
        ],
        |x: &[f64]| x[0] + x[1],
    )
    .unwrap();
    let n = Normal::new(3.0, 4.0).unwrap();
    for x in [-10.0, 0.0, 3.0, 5.5, 20.0] {
        assert!((f.cdf(x).unwrap() - n.cdf(x)).abs() < 1e-14, "{x}");
        assert!((f.chance_at_least(x).unwrap() - (1.0 - n.cdf(x))).abs() < 1e-14);
    }
    assert!((f.variance().unwrap() - 16.0).abs() < 1e-10);
    assert!(matches!(f.cdf(f64::NAN), Err(Error::NonFiniteValue { .. })));
    // A function that gives NaN is a typed error.
    let bad = MonotoneFunction::new(
        vec![Argument::increasing(Normal::new(1.0, 1.0).unwrap())],
        |_: &[f64]| f64::NAN,
    )
    .unwrap();
    assert!(matches!(
        bad.expected_value(),
        Err(Error::NonFiniteValue { .. })
    ));
    assert!(matches!(
        bad.inverse(0.5),
        Err(Error::NonFiniteValue { .. })
    ));
    assert!(matches!(bad.cdf(0.5), Err(Error::NonFiniteValue { .. })));
}

#[test]
fn operational_law_product_of_positive_variables() {
    // xi * eta for LOGN(e1, s1), LOGN(e2, s2) is LOGN(e1 + e2, s1 + s2).
    let f = MonotoneFunction::new(
        vec![
            Argument::increasing(Lognormal::new(0.1, 0.2).unwrap()),
            Argument::increasing(Lognormal::new(0.3, 0.15).unwrap()),
        ],
        |x: &[f64]| x[0] * x[1],
    )
    .unwrap();
    let exact = Lognormal::new(0.4, 0.35).unwrap();
    let e = f.expected_value().unwrap();
    let v = f.variance().unwrap();
    assert!((e / exact.expected_value().unwrap() - 1.0).abs() < 1e-10);
    assert!((v / exact.variance().unwrap() - 1.0).abs() < 1e-10);
    // max(xi, eta) with a user breakpoint is fine too; here just check it is between.
    let max = MonotoneFunction::new(
        vec![
            Argument::increasing(Linear::new(0.0, 1.0).unwrap()),
            Argument::increasing(Linear::new(0.2, 0.8).unwrap()),
        ],
        |x: &[f64]| x[0].max(x[1]),
    )
    .unwrap()
    // The two inverses cross where alpha = 0.2 + 0.6 alpha, at 0.5.
    .with_breakpoints([0.5])
    .unwrap();
    // E = int_0^0.5 (0.2 + 0.6 a) + int_0.5^1 a = 0.175 + 0.375.
    assert!((max.expected_value().unwrap() - 0.55).abs() < 1e-14);
    assert!(max.clone().with_breakpoints([1.0]).is_err());
}
