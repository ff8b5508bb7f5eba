//! The TypeScript option interfaces (`src/wasm/wasm_types.d.ts`, shipped in `pkg/fluxcal.d.ts`) hold
//! exactly the keys of the core's option structs (their serde names), so that the two cannot
//! drift: a field added to a struct without its TypeScript key, or a key left behind, fails here.
#![cfg(not(target_arch = "wasm32"))]

use std::collections::BTreeSet;

use fluxcal::serial::{SerialOptions, SerialPushed};
use fluxcal::table::TableOptions;
use fluxcal::{
    CalibrateOptions, LmSettings, OrthogonalityOptions, PaperCgOptions, SimulationOptions,
    TiltOptions,
};
use serde::Serialize;

const TS: &str = include_str!("../src/wasm/wasm_types.d.ts");

/// The keys declared in `export interface NAME { … }` (one level, nested braces skipped).
fn ts_keys(name: &str) -> BTreeSet<String> {
    let start = TS
        .find(&format!("export interface {name} {{"))
        .unwrap_or_else(|| panic!("no interface {name} in src/wasm/wasm_types.d.ts"));
    let body = &TS[start..];
    let open = body.find('{').unwrap() + 1;
    let mut depth = 1;
    let mut keys = BTreeSet::new();
    let mut line = String::new();
    for c in body[open..].chars() {
        match c {
            '{' | '[' | '(' => depth += 1,
            '}' | ']' | ')' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            _ => {}
        }
        if depth == 1 && (c == '\n' || c == ';') {
            let t = line.trim();
            if !t.starts_with("/**") && !t.starts_with('*') && !t.starts_with("//") {
                if let Some((k, _)) = t.split_once(':') {
                    let k = k.trim().trim_end_matches('?');
                    if !k.is_empty() && k.chars().all(|c| c.is_alphanumeric() || c == '_') {
                        keys.insert(k.to_string());
                    }
                }
            }
            line.clear();
        } else if depth == 1 {
            line.push(c);
        }
    }
    keys
}

fn serde_keys<T: Serialize>(value: &T) -> BTreeSet<String> {
    match serde_json::to_value(value).unwrap() {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        other => panic!("not an object: {other}"),
    }
}

fn same<T: Serialize>(name: &str, value: &T) {
    let ts = ts_keys(name);
    let rust = serde_keys(value);
    let only_ts: Vec<_> = ts.difference(&rust).collect();
    let only_rust: Vec<_> = rust.difference(&ts).collect();
    assert!(
        only_ts.is_empty() && only_rust.is_empty(),
        "{name}: keys only in the TypeScript {only_ts:?}, only in the Rust struct {only_rust:?}"
    );
}

#[test]
fn typescript_option_interfaces_match_the_core_structs() {
    same("OrthogonalityOptions", &OrthogonalityOptions::default());
    same("TiltOptions", &TiltOptions::default());
    same("CalibrateOptions", &CalibrateOptions::default());
    same("LmSettings", &LmSettings::default());
    // (a result, not options: the keys of what SerialCapture.push returns)
    same("SerialPushed", &SerialPushed::default());
    same("PaperCgOptions", &PaperCgOptions::default());
    same("TableOptions", &TableOptions::default());
    same("SerialOptions", &SerialOptions::default());
    same("SimulateOptions", &SimulationOptions::default());
    same("RobustOptions", &fluxcal::RobustOptions::default());
    same("DeviationOptions", &fluxcal::DeviationOptions::default());
}

#[test]
fn the_parser_sees_what_an_interface_declares() {
    let keys = ts_keys("ShellOptions");
    assert_eq!(
        keys.into_iter().collect::<Vec<_>>(),
        ["chartColumns", "rejectedLines", "series"]
    );
}
