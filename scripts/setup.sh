#!/usr/bin/env bash
# scripts/setup.sh -- idempotent installer for a fresh Debian 12 machine (root),
# and a quick no-op on one that already has everything.  Quiet on success;
# on failure it prints the failing step and the tail of its log.
#
# Installs what is missing of:
#   apt: chromium chromium-driver, and for the Debian wasm route (only when no
#        rustup wasm32-unknown-unknown target exists): rustc-web cargo-web
#        rust-web-src lld.  `apt-get update` runs once, only if something is
#        missing.  `rustup target add` is never called (it hangs here).
#   rustup components rustfmt, clippy (if missing)
#   wasm-bindgen-cli at exactly the Cargo.lock version of wasm-bindgen
#        (cargo install, only when `wasm-bindgen --version` differs)
#   npm's binaryen (pinned, scripts/wasm-env.sh) into $FLUXCAL_TOOLS for wasm-opt
#   npm ci / npm install, when a top-level package.json exists
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
export DEBIAN_FRONTEND=noninteractive
LOG="$(mktemp /tmp/fluxcal-setup.XXXXXX.log)"

step() { # step "what" cmd...   -- run quietly, loud on failure
  local what="$1"; shift
  if ! "$@" >>"$LOG" 2>&1; then
    echo "setup.sh: FAILED: $what" >&2
    echo "---- last 60 lines of $LOG ----" >&2
    tail -n 60 "$LOG" >&2
    exit 1
  fi
}
note() { [[ -n "${SETUP_VERBOSE:-}" ]] && echo "setup.sh: $*" || true; }

# --- apt -------------------------------------------------------------------
need_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed' || echo "$1"; }
has_rustup_wasm() {
  command -v rustup >/dev/null 2>&1 && rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown
}
want=(chromium chromium-driver)
has_rustup_wasm || want+=(rustc-web cargo-web rust-web-src lld)
missing=()
for p in "${want[@]}"; do m="$(need_pkg "$p")"; [[ -n "$m" ]] && missing+=("$m"); done
if ((${#missing[@]})); then
  command -v apt-get >/dev/null || { echo "setup.sh: need ${missing[*]} but there is no apt-get" >&2; exit 1; }
  SUDO=(); [[ "$(id -u)" == 0 ]] || SUDO=(sudo)
  note "apt-get install ${missing[*]}"
  step "apt-get update" "${SUDO[@]}" apt-get update
  step "apt-get install ${missing[*]}" "${SUDO[@]}" apt-get install -y "${missing[@]}"
fi

# --- rustup components -----------------------------------------------------
if command -v rustup >/dev/null 2>&1; then
  for c in rustfmt clippy; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^$c"; then
      step "rustup component add $c" rustup component add "$c"
    fi
  done
fi
command -v cargo >/dev/null || { echo "setup.sh: no cargo on PATH" >&2; exit 1; }

# --- wasm-bindgen-cli == Cargo.lock ----------------------------------------
# shellcheck source=scripts/wasm-env.sh
source "$ROOT/scripts/wasm-env.sh"
wb_want="$(wasm_bindgen_lock_version Cargo.lock)"
if [[ -n "$wb_want" ]]; then
  wb_have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)"
  if [[ "$wb_have" != "$wb_want" ]]; then
    note "cargo install wasm-bindgen-cli $wb_want (have: ${wb_have:-none})"
    # no --locked: the CLI's own lock file pins crates that no longer build
    step "cargo install wasm-bindgen-cli --version $wb_want" \
      cargo install --force wasm-bindgen-cli --version "$wb_want"
  fi
fi

# --- wasm-opt (npm binaryen, pinned) ---------------------------------------
if [[ "${FLUXCAL_WASM_OPT:-1}" != 0 ]] && command -v npm >/dev/null; then
  bdir="$FLUXCAL_TOOLS/binaryen-$FLUXCAL_BINARYEN_VERSION"
  if [[ ! -x "$bdir/node_modules/.bin/wasm-opt" ]]; then
    mkdir -p "$bdir"
    [[ -f "$bdir/package.json" ]] || echo '{"name":"fluxcal-tools","private":true}' > "$bdir/package.json"
    step "npm install binaryen@$FLUXCAL_BINARYEN_VERSION" \
      npm install --prefix "$bdir" --no-audit --no-fund --save-exact "binaryen@$FLUXCAL_BINARYEN_VERSION"
  fi
fi

# --- the repo's own npm packages --------------------------------------------
if [[ -f package.json ]]; then
  command -v npm >/dev/null || { echo "setup.sh: package.json exists but npm is missing" >&2; exit 1; }
  if [[ -f package-lock.json ]]; then
    step "npm ci" npm ci --no-audit --no-fund
  else
    step "npm install" npm install --no-audit --no-fund
  fi
fi

wasm_require
rm -f "$LOG"
