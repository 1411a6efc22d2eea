//! A number in a JSON document that may be infinite or not a number: JSON has neither, and
//! `serde_json` writes both as `null`, which then does not read back as a number. Written
//! here as the strings `"inf"`, `"-inf"` and `"nan"` (finite values as numbers); read from a
//! number, one of those strings, or `null` (what older files hold: read as `+inf`, the only
//! value tau wrote as `null` in these fields, a test statistic that overflowed).
//!
//! Use with `#[serde(with = "tau_data::json_number")]` on an `f64` field, and
//! `#[serde(with = "tau_data::json_number::vec")]` on a `Vec<f64>`.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes `v`: finite as a number, otherwise `"inf"`, `"-inf"` or `"nan"`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("nan")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Written {
    Number(f64),
    Text(String),
    Null(()),
}

/// Reads a number, `"inf"`, `"-inf"`, `"nan"` or `null` (as `+inf`).
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    match Option::<Written>::deserialize(d)? {
        Some(Written::Number(v)) => Ok(v),
        Some(Written::Text(t)) => match t.as_str() {
            "inf" | "+inf" | "infinity" => Ok(f64::INFINITY),
            "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
            "nan" => Ok(f64::NAN),
            other => Err(serde::de::Error::custom(format!(
                "expected a number, \"inf\", \"-inf\" or \"nan\", found {other:?}"
            ))),
        },
        Some(Written::Null(())) | None => Ok(f64::INFINITY),
    }
}

/// The same for a `Vec<f64>`: each element as [`serialize`] writes it.
pub mod vec {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Number(#[serde(with = "super")] f64);

    /// Writes each element as [`super::serialize`] does.
    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| Number(*x)))
    }

    /// Reads each element as [`super::deserialize`] does.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Number>::deserialize(d)?
            .into_iter()
            .map(|n| n.0)
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize)]
    struct Holder {
        #[serde(with = "super")]
        v: f64,
    }

    #[derive(Debug, Serialize, Deserialize)]
    struct Many {
        #[serde(with = "super::vec")]
        v: Vec<f64>,
    }

    #[test]
    fn a_vector_with_infinities_reads_back() {
        let v = vec![1.0, f64::INFINITY, -2.5e-9, f64::NEG_INFINITY];
        let text = serde_json::to_string(&Many { v: v.clone() }).unwrap();
        assert_eq!(text, r#"{"v":[1.0,"inf",-2.5e-9,"-inf"]}"#);
        let back: Many = serde_json::from_str(&text).unwrap();
        assert_eq!(back.v, v);
        let old: Many = serde_json::from_str(r#"{"v":[3.0,null]}"#).unwrap();
        assert_eq!(old.v, vec![3.0, f64::INFINITY]);
    }

    #[test]
    fn every_value_reads_back_and_null_reads_as_infinity() {
        for v in [
            0.0,
            -1.5,
            1e300,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            let text = serde_json::to_string(&Holder { v }).unwrap();
            assert!(!text.contains("null"), "{text}");
            let back: Holder = serde_json::from_str(&text).unwrap();
            assert_eq!(back.v.to_bits(), v.to_bits(), "{text}");
        }
        let text = serde_json::to_string(&Holder { v: f64::NAN }).unwrap();
        assert_eq!(text, r#"{"v":"nan"}"#);
        assert!(serde_json::from_str::<Holder>(&text).unwrap().v.is_nan());
        assert_eq!(
            serde_json::from_str::<Holder>(r#"{"v":null}"#).unwrap().v,
            f64::INFINITY
        );
        let e = serde_json::from_str::<Holder>(r#"{"v":"big"}"#).unwrap_err();
        assert!(e.to_string().contains("\"big\""), "{e}");
    }
}
