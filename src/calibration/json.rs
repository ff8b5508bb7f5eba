//! JSON text of the documents and results, through one serialiser.
//!
//! Every value becomes JSON text by way of a [`serde_json::Value`] (`preserve_order` keeps the
//! structs' field order, so the text is the one direct serialisation would write), and only the
//! `Value` is written as pretty or compact text. The wasm shell turns the same `Value` into JS
//! objects. So each type's `Serialize` code is compiled once, for the `Value` serialiser, not
//! once for it and once for each of the two text formatters: 3 copies of every document type's
//! code were ≈ 129 KB of the wasm module before.

use serde::Serialize;

/// `value` as pretty JSON text (two-space indents), empty if it cannot be serialised (plain
/// numbers, strings and vectors always can).
#[must_use]
pub fn pretty(value: &impl Serialize) -> String {
    serde_json::to_value(value)
        .and_then(|v| serde_json::to_string_pretty(&v))
        .unwrap_or_default()
}

/// `value` as compact JSON text (what the certificate's ID hashes), empty if it cannot be
/// serialised.
#[must_use]
pub fn compact(value: &impl Serialize) -> String {
    serde_json::to_value(value)
        .and_then(|v| serde_json::to_string(&v))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Inner {
        zeta: f64,
        alpha: Option<u32>,
        nan: f64,
    }

    #[derive(Serialize)]
    struct Outer {
        name: &'static str,
        inner: Inner,
        list: Vec<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        none: Option<u8>,
    }

    #[test]
    fn the_text_is_that_of_direct_serialisation() {
        let v = Outer {
            name: "a \"b\" µ",
            inner: Inner {
                zeta: 0.1 + 0.2,
                alpha: None,
                nan: f64::NAN,
            },
            list: vec![1e-300, -0.0, 123_456_789.123_456_79, 5e22],
            none: None,
        };
        assert_eq!(pretty(&v), serde_json::to_string_pretty(&v).unwrap());
        assert_eq!(compact(&v), serde_json::to_string(&v).unwrap());
        // the field order is the struct's, not sorted
        assert!(
            compact(&v).starts_with(r#"{"name":"a \"b\" µ","inner":{"zeta":0.30000000000000004"#)
        );
    }
}
