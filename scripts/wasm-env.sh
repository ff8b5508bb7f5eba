# shellcheck shell=bash
# scripts/wasm-env.sh -- sourced (never executed) by build-wasm.sh, test.sh and
# setup.sh.  It decides HOW to compile for wasm32-unknown-unknown and exports:
#
#   WASM_ROUTE            "rustup" or "debian" (or "none" if neither is usable)
#   WASM_CARGO            bash array: the cargo command (with its env) to use
#   WASM_CARGO_ZFLAGS     bash array: extra flags placed after the subcommand
#   WASM_SIZE_RUSTFLAGS   bash array: rustc flags build-wasm.sh adds for the package's size
#                         (the debian route's nightly-only ones; empty on rustup)
#   wasm_cargo SUB ARGS   function: "${WASM_CARGO[@]}" SUB "${WASM_CARGO_ZFLAGS[@]}" ARGS
#   WASM_RUSTC            the rustc that wasm_cargo compiles with
#   WASM_STD_SRC          where the std sources live ("" on a rustup route
#                         without rust-src; std is then prebuilt and already
#                         remapped to /rustc/<hash> by the Rust project)
#   WASM_CARGO_HOME       $CARGO_HOME (default ~/.cargo)
#   wasm_require          function: fail loudly if WASM_ROUTE is "none"
#
# Decision (in this order):
#   1. rustup route -- `rustup target list --installed` lists
#      wasm32-unknown-unknown for the active toolchain.  Then the ordinary
#      `cargo` on PATH is used, with no nightly features.  This is what a
#      developer with a normal Rust setup gets.
#   2. debian route -- otherwise, when Debian's rustc-web/cargo-web/rust-web-src
#      and lld are installed (/usr/bin/rustc, /usr/bin/cargo, the std sources
#      under /usr/lib/rustlib/src/rust/library, /usr/bin/wasm-ld).  Debian
#      ships no prebuilt wasm32 std, so std is compiled from source with
#      `-Zbuild-std=std,panic_abort`; RUSTC_BOOTSTRAP=1 unlocks -Z on the
#      stable compiler, and lld's wasm-ld is the linker.  This is the CI route:
#      `rustup target add` cannot reach its download server here (it hangs),
#      and we never call it.
#   3. none -- wasm_require prints how to fix it (run scripts/setup.sh).
#
# We never mix the two compilers inside one target dir's wasm32 artifacts:
# cargo hashes the rustc version into every artifact name, so the native
# (rustup) builds in target/debug and the Debian-compiled host build-scripts
# and proc-macros coexist in target/ without rebuilding each other.
#
# The wasm-bindgen test runner is configured through env vars only:
#   CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
#   CHROMEDRIVER=<path>  (Debian's /usr/bin/chromedriver when present)
# test.sh additionally points WASM_BINDGEN_TEST_WEBDRIVER_JSON at a freshly
# generated capabilities file (fresh --user-data-dir per run).

WASM_TARGET=wasm32-unknown-unknown
WASM_CARGO_HOME="${CARGO_HOME:-$HOME/.cargo}"
export PATH="$WASM_CARGO_HOME/bin:$PATH"

_wasm_rustup_has_target() {
  command -v rustup >/dev/null 2>&1 || return 1
  # `rustup target list --installed` is local-only (no network) and fast.
  rustup target list --installed 2>/dev/null | grep -qx "$WASM_TARGET"
}

_wasm_debian_ok() {
  [[ -x /usr/bin/rustc && -x /usr/bin/cargo && -x /usr/bin/rustdoc ]] || return 1
  [[ -d /usr/lib/rustlib/src/rust/library/std ]] || return 1
  command -v wasm-ld >/dev/null 2>&1 || return 1
}

WASM_CARGO_ZFLAGS=()
WASM_SIZE_RUSTFLAGS=()
if [[ "${FLUXCAL_WASM_ROUTE:-}" != "debian" ]] && _wasm_rustup_has_target; then
  WASM_ROUTE=rustup
  WASM_CARGO=(cargo)
  WASM_RUSTC="$(command -v rustc)"
  _sysroot="$(rustc --print sysroot)"
  if [[ -d "$_sysroot/lib/rustlib/src/rust/library" ]]; then
    WASM_STD_SRC="$_sysroot/lib/rustlib/src/rust/library"
  else
    WASM_STD_SRC=""
  fi
  unset _sysroot
elif [[ "${FLUXCAL_WASM_ROUTE:-}" != "rustup" ]] && _wasm_debian_ok; then
  WASM_ROUTE=debian
  WASM_RUSTC=/usr/bin/rustc
  WASM_STD_SRC="$(readlink -f /usr/lib/rustlib/src/rust/library)"
  WASM_CARGO=(env
    RUSTC=/usr/bin/rustc
    RUSTDOC=/usr/bin/rustdoc
    RUSTC_BOOTSTRAP=1
    CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=wasm-ld
    /usr/bin/cargo)
  WASM_CARGO_ZFLAGS=(-Zbuild-std=std,panic_abort)
  # For pkg/'s size (build-wasm.sh): a panic is a bare trap (wasm `unreachable`), std
  # included, with no message, location or formatting machinery in the package (-18 KB gzip,
  # the fits within 5 % in wasm). What a user reads never came from a panic: every refusal
  # is an Err shown with Display, and a panic in wasm was already an opaque RuntimeError to
  # JS. So console_error_panic_hook (src/wasm/mod.rs) logs nothing in pkg/; it still does in
  # the wasm tests (test.sh) and in a rustup-route build, which take none of these flags.
  WASM_SIZE_RUSTFLAGS=(-Zunstable-options -Cpanic=immediate-abort -Zlocation-detail=none)
else
  WASM_ROUTE=none
  WASM_CARGO=(false)
  WASM_RUSTC=""
  WASM_STD_SRC=""
fi

export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
if [[ -z "${CHROMEDRIVER:-}" && -x /usr/bin/chromedriver ]]; then
  export CHROMEDRIVER=/usr/bin/chromedriver
fi

wasm_require() {
  if [[ "$WASM_ROUTE" == none ]]; then
    echo "error: no way to build for $WASM_TARGET: neither a rustup $WASM_TARGET target" >&2
    echo "       nor Debian's rustc-web cargo-web rust-web-src lld. Run: bash scripts/setup.sh" >&2
    return 1
  fi
}

wasm_cargo() {
  wasm_require || return 1
  local sub="$1"; shift
  "${WASM_CARGO[@]}" "$sub" "${WASM_CARGO_ZFLAGS[@]}" "$@"
}

# Lock-file version of wasm-bindgen (the CLI must match it exactly).
wasm_bindgen_lock_version() {
  local lock="${1:-Cargo.lock}"
  awk '/^\[\[package\]\]/{n=""} /^name = "wasm-bindgen"$/{n=1; next} n && /^version = /{gsub(/"/,"",$3); print $3; exit}' "$lock"
}

# ---------------------------------------------------------------------------
# wasm-opt (optional).  Its output is part of pkg/, so --check can only pass
# when every machine uses the SAME wasm-opt.  We therefore accept exactly one
# version, pinned here: npm's `binaryen` package (a JS/wasm build of binaryen,
# installed by scripts/setup.sh into $FLUXCAL_TOOLS; no native download).
# Debian 12's binaryen is version 108: it runs, but its -Oz output of a
# wasm-bindgen 0.2.130 module is broken (externref table -> "Table.set():
# Argument 1 is invalid"), so it is never used unless it reports the pinned
# version.  FLUXCAL_WASM_OPT=0 disables wasm-opt entirely.
FLUXCAL_BINARYEN_VERSION="${FLUXCAL_BINARYEN_VERSION:-132.0.0}"
FLUXCAL_TOOLS="${FLUXCAL_TOOLS:-${XDG_CACHE_HOME:-$HOME/.cache}/fluxcal-tools}"
WASM_OPT_FEATURES=(--enable-bulk-memory --enable-nontrapping-float-to-int
  --enable-sign-ext --enable-mutable-globals --enable-reference-types
  --enable-multivalue --enable-simd)

# Prints the path of the pinned wasm-opt, or nothing.
wasm_opt_find() {
  [[ "${FLUXCAL_WASM_OPT:-1}" == 0 ]] && return 0
  local want="${FLUXCAL_BINARYEN_VERSION%%.*}" c
  for c in "$FLUXCAL_TOOLS/binaryen-$FLUXCAL_BINARYEN_VERSION/node_modules/.bin/wasm-opt" \
           "$(command -v wasm-opt 2>/dev/null || true)"; do
    [[ -n "$c" && -x "$c" ]] || continue
    if "$c" --version 2>/dev/null | grep -q "version $want\b"; then
      echo "$c"; return 0
    fi
  done
}
