//! libFuzzer target `document`: the checks live in `fuzz/src/checks.rs`, which
//! `tests/corpus.rs` also compiles, so `cargo test` replays the corpus on stable.
#![no_main]

#[path = "../src/checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::document(data));
