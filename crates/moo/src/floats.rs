//! Serde helpers for `f64` buffers that must survive a round trip bit for bit, infinities and
//! NaN included (JSON has no number for them: serde_json would write `null`).
//!
//! Finite values are written as numbers (serde_json's `float_roundtrip` reads them back
//! exactly, `-0.0` and subnormals included); `inf`, `-inf` and `NaN` are written as those
//! strings.

use std::fmt;

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeSeq;
use serde::{Deserializer, Serializer};

/// Serialises a slice of `f64` (use with `#[serde(with = "crate::floats")]`).
pub(crate) fn serialize<S: Serializer>(values: &[f64], serializer: S) -> Result<S::Ok, S::Error> {
    let mut seq = serializer.serialize_seq(Some(values.len()))?;
    for &value in values {
        seq.serialize_element(&Float(value))?;
    }
    seq.end()
}

/// Deserialises what [`serialize`] wrote.
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<f64>, D::Error> {
    deserializer.deserialize_seq(FloatsVisitor)
}

/// One `f64`, written as a number when finite and as a string otherwise.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Float(pub(crate) f64);

impl serde::Serialize for Float {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let value = self.0;
        if value.is_finite() {
            serializer.serialize_f64(value)
        } else if value.is_nan() {
            serializer.serialize_str("NaN")
        } else if value > 0.0 {
            serializer.serialize_str("inf")
        } else {
            serializer.serialize_str("-inf")
        }
    }
}

impl<'de> serde::Deserialize<'de> for Float {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(FloatVisitor).map(Float)
    }
}

struct FloatVisitor;

impl Visitor<'_> for FloatVisitor {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number or one of \"inf\", \"-inf\", \"NaN\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "NaN" => Ok(f64::NAN),
            other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
        }
    }
}

struct FloatsVisitor;

impl<'de> Visitor<'de> for FloatsVisitor {
    type Value = Vec<f64>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a sequence of numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
        let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
        while let Some(Float(value)) = seq.next_element()? {
            values.push(value);
        }
        Ok(values)
    }
}

/// The same for one `f64`.
pub(crate) mod scalar {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::Float;

    pub(crate) fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        Float(*value).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Float::deserialize(deserializer)?.0)
    }
}

/// The same for an `Option<f64>` (`null` for `None`).
pub(crate) mod option {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::Float;

    pub(crate) fn serialize<S: Serializer>(
        value: &Option<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        value.map(Float).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        Ok(Option::<Float>::deserialize(deserializer)?.map(|f| f.0))
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Wrapper(#[serde(with = "super")] Vec<f64>);

    #[test]
    fn every_bit_pattern_class_round_trips_through_json() {
        let values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -f64::from_bits(0x000f_ffff_ffff_ffff), // the largest subnormal, negated
            f64::MAX,
            f64::MIN,
            0.1 + 0.2,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e22,
            123_456_789.0,
        ];
        let json = serde_json::to_string(&Wrapper(values.clone())).unwrap();
        assert!(json.contains("\"inf\"") && json.contains("\"-inf\"") && json.contains("-0.0"));
        let back: Wrapper = serde_json::from_str(&json).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.0), bits(&values));
    }

    proptest::proptest! {
        /// Any non-NaN bit pattern (NaN cannot reach a state: evaluations reject it) survives
        /// JSON exactly.
        #[test]
        fn any_non_nan_f64_round_trips(bits in proptest::prelude::any::<u64>()) {
            let value = f64::from_bits(bits);
            proptest::prop_assume!(!value.is_nan());
            let json = serde_json::to_string(&Wrapper(vec![value])).unwrap();
            let back: Wrapper = serde_json::from_str(&json).unwrap();
            proptest::prop_assert_eq!(back.0[0].to_bits(), bits);
        }
    }

    #[test]
    fn an_unknown_string_is_refused() {
        assert!(serde_json::from_str::<Wrapper>(r#"["infinity"]"#).is_err());
    }
}
