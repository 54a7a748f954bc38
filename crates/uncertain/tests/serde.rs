#![cfg(feature = "serde")]
//! Serde round trips (TOML and JSON) and validation on deserialisation.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use skyfront_uncertain::{
    Constant, Distribution, Empirical, Exponential, Linear, Lognormal, Normal, Transform,
    Transformed, Zigzag,
};

#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Scenario {
    radius: Distribution,
    fuel: Distribution,
    height: Distribution,
    side: Distribution,
    cost: Distribution,
    expert: Distribution,
    fixed: Distribution,
    radar: Transformed,
}

const SCENARIO: &str = r#"
radius = { type = "normal", e = 4.39, sigma = 1.23 }
fuel = { type = "linear", a = 4.36, b = 7.59 }
height = { type = "exponential", lambda = 0.27 }
side = { type = "zigzag", a = 1.0, b = 2.0, c = 4.0 }
cost = { type = "lognormal", e = 1.0, sigma = 0.5 }
expert = { type = "empirical", points = [[1.0, 0.1], [2.0, 0.5], [3.0, 0.9]] }
fixed = { type = "constant", value = 2.0 }
radar = { distribution = { type = "normal", e = 4.39, sigma = 1.23 }, transform = { type = "clamped_power", exponent = 4.0 } }
"#;

fn expected() -> Scenario {
    Scenario {
        radius: Normal::new(4.39, 1.23).unwrap().into(),
        fuel: Linear::new(4.36, 7.59).unwrap().into(),
        height: Exponential::new(0.27).unwrap().into(),
        side: Zigzag::new(1.0, 2.0, 4.0).unwrap().into(),
        cost: Lognormal::new(1.0, 0.5).unwrap().into(),
        expert: Empirical::new(vec![(1.0, 0.1), (2.0, 0.5), (3.0, 0.9)])
            .unwrap()
            .into(),
        fixed: Constant::new(2.0).unwrap().into(),
        radar: Transformed::clamped_power(Normal::new(4.39, 1.23).unwrap(), 4.0).unwrap(),
    }
}

#[test]
fn toml_scenario_parses_and_round_trips() {
    let parsed: Scenario = toml::from_str(SCENARIO).unwrap();
    assert_eq!(parsed, expected());
    let text = toml::to_string(&parsed).unwrap();
    let back: Scenario = toml::from_str(&text).unwrap();
    assert_eq!(back, parsed);
}

#[test]
fn json_round_trip() {
    let scenario = expected();
    let json = serde_json::to_string(&scenario).unwrap();
    assert!(
        json.contains(r#""radius":{"type":"normal","e":4.39,"sigma":1.23}"#),
        "{json}"
    );
    let back: Scenario = serde_json::from_str(&json).unwrap();
    assert_eq!(back, scenario);
}

#[test]
fn transform_defaults_to_identity() {
    let t: Transformed =
        serde_json::from_str(r#"{"distribution":{"type":"linear","a":0.0,"b":1.0}}"#).unwrap();
    assert_eq!(t.transform(), Transform::Identity);
}

#[test]
fn invalid_values_are_rejected_on_deserialisation() {
    for bad in [
        r#"{"type":"normal","e":4.39,"sigma":-1.0}"#,
        r#"{"type":"linear","a":7.0,"b":4.0}"#,
        r#"{"type":"zigzag","a":1.0,"b":0.5,"c":4.0}"#,
        r#"{"type":"exponential","lambda":0.0}"#,
        r#"{"type":"empirical","points":[[2.0,0.1],[1.0,0.5]]}"#,
        r#"{"type":"normal","e":4.39,"sigam":1.0}"#,
        r#"{"type":"gaussian","e":4.39,"sigma":1.0}"#,
    ] {
        let result: Result<Distribution, _> = serde_json::from_str(bad);
        assert!(result.is_err(), "{bad} parsed as {result:?}");
    }
    let error = serde_json::from_str::<Distribution>(r#"{"type":"normal","e":1.0,"sigma":0.0}"#)
        .unwrap_err()
        .to_string();
    assert!(error.contains("sigma"), "{error}");
    let bad_power: Result<Transformed, _> = serde_json::from_str(
        r#"{"distribution":{"type":"constant","value":1.0},"transform":{"type":"clamped_power","exponent":-2.0}}"#,
    );
    assert!(bad_power.is_err());
}
