//! Setting any option by its name: `key=value` with a dotted camelCase path, as the CLI's
//! `--set` takes it (`--set maxCondition=1e7 --set lm.maxIterations=50`). The option structs
//! are the one source: their serde names and defaults are what JS and the CLI both use.

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;

/// Set `path` (dotted camelCase keys, e.g. `lm.maxIterations`) of `options` to `value`, read as
/// JSON (`1e7`, `true`, `[1,2]`, `"lm"`) or, when it is not JSON, as a string (`paper-cg`).
///
/// # Errors
/// A key the options do not have (naming the keys they have), or a value of the wrong type.
pub fn set_option<T: Serialize + DeserializeOwned>(
    options: &T,
    path: &str,
    value: &str,
) -> Result<T, String> {
    let mut tree = serde_json::to_value(options).map_err(|e| e.to_string())?;
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = &mut tree;
    for (i, key) in keys.iter().enumerate() {
        let Value::Object(map) = node else {
            return Err(format!(
                "option \"{}\" has no part \"{key}\"",
                keys[..i].join(".")
            ));
        };
        if !map.contains_key(*key) {
            let mut names: Vec<&String> = map.keys().collect();
            names.sort();
            let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
            let within = if i == 0 {
                String::new()
            } else {
                format!(" in \"{}\"", keys[..i].join("."))
            };
            return Err(format!(
                "there is no option \"{key}\"{within}; the options are: {}",
                names.join(", ")
            ));
        }
        node = map.get_mut(*key).expect("checked above");
    }
    let parsed: Value =
        serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.to_string()));
    *node = parsed;
    serde_json::from_value(tree).map_err(|e| format!("option \"{path}\" = {value}: {e}"))
}

/// Apply `key=value` settings in order.
///
/// # Errors
/// As [`set_option`], or a setting without `=`.
pub fn apply_settings<T: Serialize + DeserializeOwned>(
    options: T,
    settings: &[String],
) -> Result<T, String> {
    let mut options = options;
    for s in settings {
        let Some((key, value)) = s.split_once('=') else {
            return Err(format!("--set needs KEY=VALUE, got \"{s}\""));
        };
        options = set_option(&options, key.trim(), value.trim())?;
    }
    Ok(options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{OrthogonalityOptions, TiltOptions};

    #[test]
    fn every_option_is_reachable_by_its_name() {
        let o = set_option(&OrthogonalityOptions::default(), "maxCondition", "1e7").unwrap();
        assert_eq!(o.max_condition, 1e7);
        let o = set_option(&o, "lm.maxIterations", "7").unwrap();
        assert_eq!(o.lm.max_iterations, 7);
        let o = set_option(&o, "method", "paper-cg").unwrap();
        assert_eq!(o.method, crate::Method::PaperCg);
        let o = set_option(&o, "paperCg.step", "[1e-5, 2e-5, 3e-5]").unwrap();
        assert_eq!(o.paper_cg.step, Some(vec![1e-5, 2e-5, 3e-5]));
        let t = set_option(&TiltOptions::default(), "maxCorrelation", "0.99").unwrap();
        assert_eq!(t.max_correlation, 0.99);
        let e = set_option(&TiltOptions::default(), "maxConditon", "1").unwrap_err();
        assert!(
            e.starts_with("there is no option \"maxConditon\"; the options are: levelU_deg, lm, maxAzimuthGapDeg, maxComponentNt, maxCondition,"),
            "{e}"
        );
        let e = set_option(&TiltOptions::default(), "lm.tol", "1").unwrap_err();
        assert!(
            e.starts_with(
                "there is no option \"tol\" in \"lm\"; the options are: covarianceCutoff, ftol,"
            ),
            "{e}"
        );
        let e = set_option(&TiltOptions::default(), "maxCondition", "many").unwrap_err();
        assert_eq!(
            e,
            "option \"maxCondition\" = many: invalid type: string \"many\", expected f64"
        );
    }
}
