#!/usr/bin/env bash
# Replay every committed fuzz input on the stable toolchain (nothing nightly-only is built):
# fuzz/corpus/<target>/* and tests/corpus/<target>/* go through the fuzz targets' own checks
# (fuzz/src/checks.rs, compiled into tests/corpus.rs). `cargo test` runs the same in CI.
# To fuzz (nightly): cargo +nightly fuzz run <table|serial|document> fuzz/corpus-grown/<target> fuzz/corpus/<target>
set -euo pipefail
cd "$(dirname "$0")/.."
exec cargo test --test corpus fuzz_corpus "$@"
