#!/usr/bin/env bash
# scripts/build-wasm.sh -- build the browser package pkg/ reproducibly.
#
#   bash scripts/build-wasm.sh                 build into pkg/
#   bash scripts/build-wasm.sh --check         rebuild into a temp dir, diff against pkg/
#   bash scripts/build-wasm.sh --verify-repro  build twice (here, and from a copy of
#                                              the tree at another path with another
#                                              SOURCE_DATE_EPOCH) and compare sha256
#
# Steps: cargo build (profile wasm-release: release with opt-level 3, +simd128, and the
# route's WASM_SIZE_RUSTFLAGS -- on the debian route panic=immediate-abort and no panic
# locations: 600,847 -> 582,895 bytes gzip -9, the fits within 5 % in wasm; wasm32, --lib
# --no-default-features --features wasm)
# by the route scripts/wasm-env.sh picks; wasm-bindgen --target web; the pinned
# wasm-opt -O3 if present (-Oz and -Os: within 0.2 % of -O3's size, so -O3);
# pkg/package.json from scripts/pkg-package.json.
#
# Reproducibility: every absolute path that can reach the binary (panic
# locations, debug strings) is remapped with --remap-path-prefix:
#   $CARGO_HOME            -> /cargo          (registry sources, git checkouts)
#   std sources            -> /rustc/<commit>  (Debian: /usr/src/rustc-*/library,
#                                              rustup: <sysroot>/lib/rustlib/src)
#   the checkout           -> /fluxcal
#   the target dir         -> /fluxcal/target  (when outside the checkout)
# Nothing in rustc, wasm-bindgen or wasm-opt reads SOURCE_DATE_EPOCH or the
# clock; --verify-repro proves it by building once with SOURCE_DATE_EPOCH=1.
# User RUSTFLAGS are ignored on purpose (CARGO_ENCODED_RUSTFLAGS wins).
# The same compiler (route), wasm-bindgen and wasm-opt version are required
# for byte-identical output; --check says so when it fails.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck source=scripts/wasm-env.sh
source "$ROOT/scripts/wasm-env.sh"
export LC_ALL=C TZ=UTC

MODE=build
case "${1:-}" in
  "") ;;
  --check) MODE=check ;;
  --verify-repro) MODE=repro ;;
  -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
  *) echo "error: unknown argument '$1' (try --help)" >&2; exit 2 ;;
esac

die() { echo "error: $*" >&2; exit 1; }

toml_package_field() { # field -> value of [package].field in Cargo.toml
  awk -v k="$1" '
    /^\[/ { inpkg = ($0 == "[package]") ; next }
    inpkg && $1 == k && $2 == "=" { sub(/^[^=]*= *"/, ""); sub(/" *$/, ""); print; exit }
  ' "$2/Cargo.toml"
}
json_escape() { local s="$1"; s="${s//\\/\\\\}"; s="${s//\"/\\\"}"; printf '%s' "$s"; }

# build_pkg SRC_ROOT OUT_DIR TARGET_DIR
build_pkg() {
  local src="$1" out="$2" tdir="$3"
  wasm_require
  local want have
  want="$(wasm_bindgen_lock_version "$src/Cargo.lock")"
  [[ -n "$want" ]] || die "no wasm-bindgen in $src/Cargo.lock"
  have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" || true
  [[ "$have" == "$want" ]] || die "wasm-bindgen CLI is '${have:-missing}', Cargo.lock wants $want: run bash scripts/setup.sh"

  local commit
  commit="$("$WASM_RUSTC" -vV | awk '/^commit-hash:/{print $2}')"
  # simd128 (fixed-width SIMD, in every current browser): the hot loops vectorise.
  local -a flags=("-Ctarget-feature=+simd128" "${WASM_SIZE_RUSTFLAGS[@]}" "--remap-path-prefix=$WASM_CARGO_HOME=/cargo")
  local p
  for p in /usr/lib/rustlib/src/rust "$(readlink -f /usr/lib/rustlib/src/rust 2>/dev/null || true)" \
           "$(dirname "${WASM_STD_SRC:-/nonexistent/x}")"; do
    [[ -n "$p" && -d "$p" ]] && flags+=("--remap-path-prefix=$p=/rustc/$commit")
  done
  # Later --remap-path-prefix entries win, so the most specific go last.
  flags+=("--remap-path-prefix=$src=/fluxcal")
  case "$tdir/" in "$src"/*) ;; *) flags+=("--remap-path-prefix=$tdir=/fluxcal/target") ;; esac
  local enc; enc="$(printf '%s\x1f' "${flags[@]}")"; enc="${enc%$'\x1f'}"

  echo "build-wasm: route=$WASM_ROUTE rustc=$("$WASM_RUSTC" --version | awk '{print $2}') src=$src"
  ( cd "$src" && unset RUSTFLAGS && \
    CARGO_ENCODED_RUSTFLAGS="$enc" CARGO_TARGET_DIR="$tdir" \
    wasm_cargo build --locked --profile wasm-release --target "$WASM_TARGET" --lib \
      --no-default-features --features wasm )

  local wasm="$tdir/$WASM_TARGET/wasm-release/fluxcal.wasm"
  [[ -f "$wasm" ]] || die "cargo produced no $wasm"
  rm -rf "$out"; mkdir -p "$out"
  wasm-bindgen --target web --out-dir "$out" --out-name fluxcal "$wasm"
  rm -f "$out/.gitignore"

  local bg="$out/fluxcal_bg.wasm" opt
  RAW_SIZE=$(stat -c %s "$bg"); RAW_GZ=$(gzip -9c "$bg" | wc -c)
  opt="$(wasm_opt_find)"
  if [[ -n "$opt" ]]; then
    "$opt" -O3 "${WASM_OPT_FEATURES[@]}" "$bg" -o "$bg.opt"
    mv "$bg.opt" "$bg"
    WASM_OPT_USED="wasm-opt $FLUXCAL_BINARYEN_VERSION"
  else
    WASM_OPT_USED="none"
    echo "build-wasm: wasm-opt skipped: binaryen $FLUXCAL_BINARYEN_VERSION not installed (bash scripts/setup.sh installs it)"
  fi

  local version desc license files
  version="$(toml_package_field version "$src")"
  desc="$(toml_package_field description "$src")"
  license="$(toml_package_field license "$src")"
  files="$(cd "$out" && find . -mindepth 1 -maxdepth 1 ! -name package.json ! -name '.*' -printf '%f\n' | sort \
           | awk 'BEGIN{printf "["} {printf "%s\n    \"%s\"", (NR>1?",":""), $0} END{printf "\n  ]"}')"
  local tpl="$src/scripts/pkg-package.json"
  [[ -f "$tpl" ]] || tpl="$ROOT/scripts/pkg-package.json"
  VERSION="$version" DESC="$(json_escape "$desc")" LICENSE="$(json_escape "$license")" FILES="$files" \
    awk '{ gsub(/@VERSION@/, ENVIRON["VERSION"]); gsub(/@DESCRIPTION@/, ENVIRON["DESC"]);
           gsub(/@LICENSE@/, ENVIRON["LICENSE"]);
           if ($0 ~ /@FILES@/) { sub(/@FILES@/, ENVIRON["FILES"]) } print }' "$tpl" > "$out/package.json"
}

report_sizes() { # dir
  local bg="$1/fluxcal_bg.wasm"
  printf 'build-wasm: fluxcal_bg.wasm before wasm-opt: %s bytes raw, %s bytes gzip -9\n' "$RAW_SIZE" "$RAW_GZ"
  printf 'build-wasm: fluxcal_bg.wasm final (%s): %s bytes raw, %s bytes gzip -9\n' \
    "$WASM_OPT_USED" "$(stat -c %s "$bg")" "$(gzip -9c "$bg" | wc -c)"
}

sums() { (cd "$1" && find . -type f | sort | xargs sha256sum); }

case "$MODE" in
  build)
    tmp="$(mktemp -d /tmp/fluxcal-pkg.XXXXXX)"; trap 'rm -rf "$tmp"' EXIT
    build_pkg "$ROOT" "$tmp/pkg" "${CARGO_TARGET_DIR:-$ROOT/target}"
    rm -rf "$ROOT/pkg"; mv "$tmp/pkg" "$ROOT/pkg"
    report_sizes "$ROOT/pkg"
    sums "$ROOT/pkg"
    ;;
  check)
    [[ -d "$ROOT/pkg" ]] || die "no pkg/ to check against: run bash scripts/build-wasm.sh and commit pkg/"
    tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
    build_pkg "$ROOT" "$tmp/pkg" "${CARGO_TARGET_DIR:-$ROOT/target}"
    report_sizes "$tmp/pkg"
    if ! diff -rq "$ROOT/pkg" "$tmp/pkg" > "$tmp/diff.txt" 2>&1; then
      echo "error: pkg/ is stale or was built differently; these files differ from a fresh build:" >&2
      sed -e "s|$tmp/pkg|<fresh>|g" -e "s|$ROOT/||g" "$tmp/diff.txt" >&2
      echo "hint: rebuild with bash scripts/build-wasm.sh and commit pkg/ (fresh build used route=$WASM_ROUTE, $WASM_OPT_USED)" >&2
      exit 1
    fi
    echo "build-wasm: pkg/ matches a fresh build"
    ;;
  repro)
    tmp="$(mktemp -d /tmp/fluxcal-repro.XXXXXX)"; trap 'rm -rf "$tmp"' EXIT
    build_pkg "$ROOT" "$tmp/a" "${CARGO_TARGET_DIR:-$ROOT/target}"
    report_sizes "$tmp/a"
    mkdir -p "$tmp/elsewhere/fluxcal-copy"
    if git -C "$ROOT" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
      (cd "$ROOT" && git ls-files -z --cached --others --exclude-standard | grep -zv '^pkg/' \
        | xargs -0 cp --parents -t "$tmp/elsewhere/fluxcal-copy")
    else
      (cd "$ROOT" && tar --exclude=./target --exclude=./pkg --exclude=./node_modules -cf - .) \
        | tar -C "$tmp/elsewhere/fluxcal-copy" -xf -
    fi
    SOURCE_DATE_EPOCH=1 build_pkg "$tmp/elsewhere/fluxcal-copy" "$tmp/b" "$tmp/elsewhere/fluxcal-copy/target"
    sums "$tmp/a" > "$tmp/a.sum"; sums "$tmp/b" > "$tmp/b.sum"
    cat "$tmp/a.sum"
    if ! diff "$tmp/a.sum" "$tmp/b.sum"; then
      die "NOT reproducible: the builds at $ROOT and $tmp/elsewhere/fluxcal-copy differ (see above)"
    fi
    echo "build-wasm: reproducible: both builds byte-identical"
    ;;
esac
