#!/usr/bin/env bash
# The benchmark suite: native (criterion), wasm (headless Chromium) and scipy on the same files.
#
#   bash scripts/bench.sh [--quick]
#
# 1. builds the CLI (cargo build --release; pkg/ is committed), a Python venv in
#    target/bench/venv with benches/requirements.txt, and the datasets in target/bench/data/
#    (the paper's tables; `fluxcal simulate` attitudes and level turns, N = 10^3, 10^5, 10^6),
#    generated once (again only when the simulate arguments change);
# 2. native: cargo bench --bench fit (benches/fit.rs) over those files;
# 3. scipy: benches/scipy_fit.py, least_squares (trf and lm) on the same residuals;
# 4. wasm: node tests/page/bench.mjs (www/bench.html in headless Chromium, main thread);
# 5. native peak RSS of `fluxcal fit-ortho --model full` on the largest file (/usr/bin/time -v);
# 6. prints one table with the goals (PASS/FAIL) and writes it to target/bench/results.md and,
#    for a full run only, between the markers of docs/benchmarks.md.
# --quick: N <= 10^5 and shorter measurements (CI keeps it working; a few minutes).
# Exits 0 when every part ran, whatever the goals say; non-zero when something could not run.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

quick=0
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    -h | --help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench.sh: unknown argument $a (usage: bash scripts/bench.sh [--quick])" >&2; exit 2 ;;
  esac
done

out=target/bench
data=$out/data
mkdir -p "$data" "$out/raw"
if [ "$quick" = 1 ]; then sizes="1000 100000"; max_n=100000; else sizes="1000 100000 1000000"; max_n=1000000; fi
step() { printf '\n== %s\n' "$*" >&2; }

step "build: cargo build --release"
cargo build --release --quiet
bin=target/release/fluxcal
[ -f pkg/fluxcal_bg.wasm ] || { echo "bench.sh: pkg/ is missing; run bash scripts/build-wasm.sh" >&2; exit 1; }

step "python venv: $out/venv"
if [ ! -x "$out/venv/bin/python" ]; then python3 -m venv "$out/venv"; fi
if ! cmp -s benches/requirements.txt "$out/venv/requirements.txt"; then
  "$out/venv/bin/pip" install --quiet --disable-pip-version-check -r benches/requirements.txt
  cp benches/requirements.txt "$out/venv/requirements.txt"
fi
py="$out/venv/bin/python"

step "datasets: $data"
ortho="--alpha-deg 0.6 --beta-deg -0.8 --gamma-deg -0.1 --gains 1.003,0.996,1 --offsets-nt -330,-270,200 --noise-nt 2 --seed 1"
tilt="--theta-deg 0.31 --phi-deg -0.09"
stamp="$($bin --version 2>/dev/null || true) | $ortho | $tilt"
if [ "$(cat "$data/.stamp" 2>/dev/null)" != "$stamp" ]; then rm -f "$data"/*.csv; fi
cp data/paper_table1.csv data/paper_table2.csv "$data/"
for n in $sizes; do
  [ -s "$data/attitudes-$n.csv" ] || $bin simulate --run attitudes --samples "$n" $ortho -o "$data/attitudes-$n.csv"
  # shellcheck disable=SC2086
  [ -s "$data/level-turn-$n.csv" ] || $bin simulate --run level-turn --samples "$n" $tilt $ortho -o "$data/level-turn-$n.csv"
done
echo "$stamp" >"$data/.stamp"
ls -l "$data" >&2

# What else is running (the machine has few cores; the timings are medians).
{
  echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  ps -eo pcpu,pid,comm --sort=-pcpu | sed -n '2,6p'
} >"$out/raw/load-before.txt"

step "native: cargo bench --bench fit"
export CRITERION_HOME="$root/$out/criterion"
# Cargo builds the bench harness with panic = unwind whatever the profile says; the bin (also
# built for benches) would get the release profile's panic = abort, so the library would be
# built twice into the same file (a collision that can fail the link). Unwind for both.
export CARGO_PROFILE_BENCH_PANIC=unwind
rm -rf "$CRITERION_HOME"
FLUXCAL_BENCH_DATA="$root/$data" FLUXCAL_BENCH_MAX_N=$max_n FLUXCAL_BENCH_QUICK=$quick \
  cargo bench --quiet --bench fit >"$out/raw/native.log" 2>&1 || { tail -30 "$out/raw/native.log" >&2; echo "bench.sh: cargo bench failed" >&2; exit 1; }
grep '^fluxcal-bench ' "$out/raw/native.log" | sed 's/^fluxcal-bench //' >"$out/raw/native.jsonl"
grep -E '^[a-z_]+/[a-z0-9]+ +time:|^ +time:' "$out/raw/native.log" >&2 || true

step "scipy: benches/scipy_fit.py"
qarg=""; [ "$quick" = 1 ] && qarg="--quick"
# OpenBLAS on one thread. At load ≈ 1 scipy's fits take about the same time as with its default
# threads (10⁶ samples, 2026-12-20: full model lm 2561 against 2339 ms, tilt lm 219 against
# 242 ms). With three busy loops on the 2 cores (load ≈ 4) the full model took 9.1 s with its
# threads (3.9× its quiet time) and 6.0–6.7 s on one (2.5×), while the CLI took 1.7× its own: the
# threads waiting for a core made each ratio to scipy a measure of the machine's load.
# shellcheck disable=SC2086
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 \
  "$py" benches/scipy_fit.py "$data" --max-n $max_n $qarg >"$out/raw/scipy.jsonl"

step "wasm: node tests/page/bench.mjs (headless Chromium)"
wruns=""; [ "$quick" = 1 ] && wruns="--runs 5"
# shellcheck disable=SC2086
node tests/page/bench.mjs "$data" --max-n $max_n $wruns >"$out/raw/wasm.jsonl"

step "native peak RSS: fluxcal fit-ortho --model full (largest file)"
largest=$(for n in $sizes; do echo "$n"; done | tail -1)
/usr/bin/time -v "$bin" fit-ortho "$data/attitudes-$largest.csv" --model full >/dev/null 2>"$out/raw/rss.txt" \
  || { cat "$out/raw/rss.txt" >&2; echo "bench.sh: fit-ortho failed" >&2; exit 1; }
rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$out/raw/rss.txt")
echo "{\"n\": $largest, \"max_rss_kb\": $rss_kb}" >"$out/raw/rss.json"

step "native whole process: fluxcal fit-ortho --model full and fit-tilt (reading the CSV and fitting), best of 3"
wall_ms() { # wall_ms CMD...: the best of 3 wall times of a command, ms
  local best="" t0 t1 ms i
  for i in 1 2 3; do
    t0=$(date +%s%N); "$@" >/dev/null 2>&1 || return 1; t1=$(date +%s%N)
    ms=$(( (t1 - t0) / 1000000 ))
    if [ -z "$best" ] || [ "$ms" -lt "$best" ]; then best=$ms; fi
  done
  echo "$best"
}
"$bin" fit-ortho "$data/attitudes-$largest.csv" --model full --json >"$out/raw/ortho-doc.json"
whole_ortho=$(wall_ms "$bin" fit-ortho "$data/attitudes-$largest.csv" --model full --json) \
  || { echo "bench.sh: fit-ortho failed" >&2; exit 1; }
whole_tilt=$(wall_ms "$bin" fit-tilt "$data/level-turn-$largest.csv" --calibration "$out/raw/ortho-doc.json") \
  || { echo "bench.sh: fit-tilt failed" >&2; exit 1; }
# The same without robust fitting (fit-ortho --robust off, fit-tilt --set robust.enabled=false):
# least squares alone, the work scipy's fit does.
whole_ortho_plain=$(wall_ms "$bin" fit-ortho "$data/attitudes-$largest.csv" --model full --robust off --json) \
  || { echo "bench.sh: fit-ortho --robust off failed" >&2; exit 1; }
whole_tilt_plain=$(wall_ms "$bin" fit-tilt "$data/level-turn-$largest.csv" --calibration "$out/raw/ortho-doc.json" --set robust.enabled=false) \
  || { echo "bench.sh: fit-tilt --set robust.enabled=false failed" >&2; exit 1; }
# The defaults (robust) on one core (taskset to the first CPU this process may use; the second
# half's thread then shares it): what wasm, which has one thread in a page, could reach at best.
one_ortho=null; one_tilt=null; one_cpu=null
if command -v taskset >/dev/null; then
  one_cpu=$(taskset -pc $$ 2>/dev/null | sed 's/.*: //; s/[,-].*//') || one_cpu=""
  if [ -n "$one_cpu" ]; then
    one_ortho=$(wall_ms taskset -c "$one_cpu" "$bin" fit-ortho "$data/attitudes-$largest.csv" --model full --json) || one_ortho=null
    one_tilt=$(wall_ms taskset -c "$one_cpu" "$bin" fit-tilt "$data/level-turn-$largest.csv" --calibration "$out/raw/ortho-doc.json") || one_tilt=null
  fi
  [ -n "$one_cpu" ] || one_cpu=null
  if [ "$one_ortho" = null ] || [ "$one_tilt" = null ]; then
    echo "bench.sh: the one-core timings could not be made (taskset -c ${one_cpu}); the report leaves them out" >&2
  fi
else
  echo "bench.sh: no taskset; the one-core timings are left out" >&2
fi
echo "{\"n\": $largest, \"ortho_full_ms\": $whole_ortho, \"tilt_ms\": $whole_tilt, \"ortho_full_plain_ms\": $whole_ortho_plain, \"tilt_plain_ms\": $whole_tilt_plain, \"ortho_full_one_core_ms\": $one_ortho, \"tilt_one_core_ms\": $one_tilt, \"one_cpu\": $one_cpu}" >"$out/raw/whole.json"

{
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
  ps -eo pcpu,pid,comm --sort=-pcpu | sed -n '2,6p'
} >"$out/raw/load-after.txt"

# The machine.
{
  echo "nproc=$(nproc)"
  echo "cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
  echo "rustc=$(rustc --version)"
  echo "chromium=$(sed -n 's/.*"version":"\([^"]*\)".*/\1/p' "$out/raw/wasm.jsonl" | head -1)"
  echo "python=$("$py" -c 'import sys; print(sys.version.split()[0])')"
  echo "scipy=$("$py" -c 'import scipy; print(scipy.__version__)')"
  echo "numpy=$("$py" -c 'import numpy; print(numpy.__version__)')"
  echo "node=$(node --version)"
  echo "date=$(date -u +%Y-%m-%dT%H:%MZ)"
} >"$out/raw/machine.txt"

step "report"
"$py" - "$out" "$quick" <<'PY'
import glob, json, math, os, re, sys

out, quick = sys.argv[1], sys.argv[2] == "1"
raw = os.path.join(out, "raw")

def jsonl(name):
    with open(os.path.join(raw, name)) as f:
        return [json.loads(l) for l in f if l.strip().startswith("{")]

def label_of(n, case):
    return "paper" if n in (20, 30) else str(n)

# native medians (criterion estimates, ns) and iterations/params
native = {}
for est in glob.glob(os.path.join(out, "criterion", "*", "*", "new", "estimates.json")):
    parts = est.split(os.sep)
    group, label = parts[-4], parts[-3]
    with open(est) as f:
        native[(group, label)] = json.load(f)["median"]["point_estimate"] / 1e6  # ms
nfit = {}
for r in jsonl("native.jsonl"):
    nfit[(r["case"], label_of(r["n"], r["case"]))] = r
wasm, memory, memory_columns = {}, None, None
for r in jsonl("wasm.jsonl"):
    if r["case"] == "memory":
        if r.get("route", "store") == "store":
            memory = r
        else:
            memory_columns = r
    elif r["case"] != "browser":
        wasm[(r["case"], r["label"])] = r
scipy = {}
for r in jsonl("scipy.jsonl"):
    scipy[(r["case"], r["method"], r["label"])] = r
with open(os.path.join(raw, "rss.json")) as f:
    rss = json.load(f)
with open(os.path.join(raw, "whole.json")) as f:
    whole = json.load(f)
machine = dict(l.strip().split("=", 1) for l in open(os.path.join(raw, "machine.txt")) if "=" in l)
load_before = open(os.path.join(raw, "load-before.txt")).read().strip()
load_after = open(os.path.join(raw, "load-after.txt")).read().strip()

labels = ["paper", "1000", "100000", "1000000"]
labels = [l for l in labels if any(k[1] == l for k in native)]
sizes_n = {"paper": "20/30", "1000": "10³", "100000": "10⁵", "1000000": "10⁶"}

def ms(v):
    if v is None:
        return "–"
    return f"{v:.3g}" if v < 100 else f"{v:.0f}"

def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b

def fr(v, digits=2):
    return "–" if v is None else (f"{v:.{digits}f}" if v < 10 else f"{v:.0f}")

def maxdiff(a, b, sl):
    return max(abs(x - y) for x, y in zip(a[sl], b[sl]))

# rows: (title, native group, wasm case, scipy case, paper-cg native group, paper-cg wasm case)
rows = [
    ("parse (CSV text → samples)", "parse", "parse", "parse", None, None),
    ("parse, the page's route (bytes in 4 MiB chunks into a store)", "parse_store", "parse_store", None, None, None),
    ("orthogonality, angles alone", "ortho_angles", None, "ortho_angles", "cg_angles", None),
    ("orthogonality, angles + full comparison (default; the JS API)", "ortho_angles_cmp", "ortho_angles_cmp", None, "cg_angles_cmp", "cg_angles_cmp"),
    ("orthogonality, full model (least squares, as scipy)", "ortho_full_plain", None, "ortho_full", None, None),
    ("orthogonality, full model, robust (the default)", "ortho_full", "ortho_full", None, None, None),
    ("orthogonality, full model + temperature terms", "ortho_full_temperature", None, None, None, None),
    ("orthogonality, full model's start alone (one pass of moments, algebraic ellipsoid)", "ortho_moments", None, None, None, None),
    ("tilt, closed form, least squares alone (as scipy)", "tilt_plain", None, "tilt", None, None),
    ("tilt, closed form, robust (the default; full orthogonality applied)", "tilt", "tilt", "tilt", "cg_tilt", "cg_tilt"),
    ("tilt by LM (the closed form's check)", "tilt_lm", None, "tilt", None, None),
    ("apply a calibration (full + tilt)", "apply", "apply", None, None, None),
]
head = ("| case | N | native ms | wasm ms | wasm/native | scipy ms trf / lm | scipy/native | "
        "paper-cg ms native / wasm | iterations lm / scipy nfev trf, lm / paper-cg | max Δ params vs scipy |")
lines = [head, "|" + "---|" * 10]
ratios_wasm, ratios_scipy = [], []
for title, g, wc, sc, cg, cgw in rows:
    for l in labels:
        nat = native.get((g, l))
        w = wasm.get((wc, l), {}).get("seconds") if wc else None
        w = None if w is None else w * 1e3
        st = scipy.get((sc, "trf" if sc != "parse" else "np.loadtxt", l)) if sc else None
        sl = scipy.get((sc, "lm", l)) if sc and sc != "parse" else None
        s_best = min([r["seconds"] * 1e3 for r in (st, sl) if r] or [None]) if sc else None
        s_txt = "–"
        if st and sl:
            s_txt = f"{ms(st['seconds']*1e3)} / {ms(sl['seconds']*1e3)}"
        elif st:
            s_txt = f"{ms(st['seconds']*1e3)} (np.loadtxt)"
        rw, rs = ratio(w, nat), ratio(s_best, nat)
        if rw is not None and l != "paper":
            ratios_wasm.append((g, l, rw))
        if rs is not None and sc and sc != "parse":
            ratios_scipy.append((g, l, rs))
        cgn = native.get((cg, l)) if cg else None
        cgw_ms = wasm.get((cgw, l), {}).get("seconds") if cgw else None
        cg_txt = "–" if cg is None else f"{ms(cgn)} / {ms(None if cgw_ms is None else cgw_ms*1e3)}"
        it = nfit.get((g, l), {}).get("iterations")
        its = "–" if it is None else str(it)
        if st and sl:
            its += f" / {st['nfev']}, {sl['nfev']}"
        if cg:
            its += f" / {nfit.get((cg, l), {}).get('iterations', '–')}"
        d = "–"
        nf = nfit.get((g, l))
        if nf and st and sl and sc != "parse":
            if sc == "ortho_full" and len(nf["params"]) >= 8:
                da = max(maxdiff(nf["params"], r["params"], slice(0, 3)) for r in (st, sl))
                dk = max(maxdiff(nf["params"], r["params"], slice(3, 5)) for r in (st, sl))
                do = max(maxdiff(nf["params"], r["params"], slice(5, 8)) for r in (st, sl))
                d = f"{da:.1e}°, k {dk:.1e}, o {do:.1e} nT"
            else:
                d = f"{max(maxdiff(nf['params'], r['params'], slice(0, None)) for r in (st, sl)):.1e}°"
        lines.append(f"| {title} | {sizes_n[l]} | {ms(nat)} | {ms(w)} | {fr(rw)} | {s_txt} | {fr(rs, 0) if rs and rs >= 10 else fr(rs)} | {cg_txt} | {its} | {d} |")

# goals
top = labels[-1]
goals = []
def goal(name, ok, detail):
    goals.append((name, "–" if ok is None else ("PASS" if ok else "FAIL"), detail))
# The goals of "Close to the limit" (issue 12), at the largest N.
nl = str(whole["n"])
def scipy_best(case):
    r = [scipy.get((case, m, nl)) for m in ("trf", "lm")]
    r = [x["seconds"] * 1e3 for x in r if x]
    return min(r) if r else None
for case, title, key, want in (("ortho_full", "full model", "ortho_full_ms", 50), ("tilt", "tilt", "tilt_ms", 10)):
    s_ms, w_ms = scipy_best(case), whole[key]
    r = ratio(s_ms, w_ms)
    p_ms = whole.get(key.replace("_ms", "_plain_ms"))
    plain = "" if r is None or p_ms is None else f"; without robust fitting, least squares alone as scipy: CLI {p_ms} ms, {ratio(s_ms, p_ms):.1f}×"
    one = whole.get(key.replace("_ms", "_one_core_ms"))
    plain += "" if one is None else f"; the default (robust) on one core (taskset -c {whole.get('one_cpu')}): CLI {one} ms"
    goal(f"whole process ≥ {want}× faster than scipy's fit alone, {title} (CLI reading the CSV and fitting, N = {sizes_n[nl]})",
         None if r is None else r >= want,
         "–" if r is None else f"{r:.1f}× (CLI {w_ms} ms, robust fitting on, the default, best of 3 wall times; scipy {s_ms:.0f} ms{plain})")
# The goals of "One engine in the worker" (issue 25): the wasm API by the page's route and the
# page itself against the CLI's whole process, one wasm download a load, the wasm's size.
for case, title, key in (("route_ortho_full", "full model", "ortho_full_ms"), ("route_tilt", "tilt", "tilt_ms")):
    w = wasm.get((case, nl), {}).get("seconds")
    r = ratio(None if w is None else w * 1e3, whole[key])
    goal(f"wasm API by the page's route ≤ 1.3× the native whole process, {title} (readTableFile of the file's Blob, calibrate on the store, N = {sizes_n[nl]})",
         None if r is None else r <= 1.3, "–" if r is None else f"{r:.2f}× (wasm {w*1e3:.0f} ms, median; CLI {whole[key]} ms)")
e2e = wasm.get(("page_e2e", nl))
r = ratio(None if e2e is None else e2e["seconds"] * 1e3, whole["ortho_full_ms"])
goal(f"the page, file chosen → result shown, full model, N = {sizes_n[nl]}: ≤ 2× the native CLI",
     None if r is None else r <= 2,
     "–" if r is None else f"{r:.2f}× (page {e2e['seconds']*1e3:.0f} ms: reading {e2e['readSeconds']*1e3:.0f} + the fit to its result shown {e2e['fitSeconds']*1e3:.0f}, of which the worker's calibrate {e2e.get('calibrateMs')} and the history's record {e2e.get('historyMs')}; median of {e2e['runs']} fresh pages; CLI {whole['ortho_full_ms']} ms)")
goal("the wasm fetched once per page load", None if e2e is None else e2e.get("wasmRequests") == 1,
     "–" if e2e is None else f"{e2e.get('wasmRequests')} request(s) for a .wasm from the page and its worker")
import gzip
with open("pkg/fluxcal_bg.wasm", "rb") as f:
    wasm_bytes = f.read()
gz = len(gzip.compress(wasm_bytes, 9))
goal("wasm ≤ 400 KiB gzip (pkg/fluxcal_bg.wasm, gzip -9)", gz <= 400 * 1024, f"{gz/1024:.0f} KiB gzip ({len(wasm_bytes)/1024:.0f} KiB raw)")
# Both fits on the same two bases: least squares alone (the work scipy's fit does) and with
# robust fitting (the default: outliers left out by trimmed refits).
for g, title, want in (("ortho_full_plain", "full model, least squares alone", 40),
                       ("ortho_full", "full model, robust (the default)", 40),
                       ("tilt_plain", "tilt, least squares alone", 10),
                       ("tilt", "tilt, robust (the default)", 10)):
    v = native.get((g, "1000000"))
    goal(f"10⁶-sample fit alone ≤ {want} ms native, {title}", None if v is None else v <= want,
         f"{v:.1f} ms" if v is not None else "not measured (--quick: N ≤ 10⁵)" if quick else "not measured (the case failed: see native.log)")
big = [r for r in ratios_wasm if r[1] == top]
goal(f"wasm within 1.3× of native (every case, N = {sizes_n[top]})", None if not big else all(r[2] <= 1.3 for r in big),
     "–" if not big else "; ".join(f"{g} {r:.2f}×" for g, _, r in big))
p6 = wasm.get(("parse", "1000000"))
goal("parsing a 10⁶-line CSV ≤ 1 s in wasm", None if p6 is None else p6["seconds"] <= 1.0,
     "not measured (--quick)" if p6 is None else f"{p6['seconds']*1e3:.0f} ms (in a fresh page: parseTable's first, cold call {memory_columns['parseSeconds']*1e3:.0f} ms; the file's stream in 4 MiB chunks into a SampleStore {memory['parseSeconds']*1e3:.0f} ms)" if memory and memory_columns and memory["n"] == 1000000 else f"{p6['seconds']*1e3:.0f} ms")
n_mem = rss["n"]
budget = 4 * 24 * n_mem / 1e6  # MB, 4× the raw samples (3 × f64 each)
goal(f"native peak RSS ≤ 4× raw samples (fit-ortho --model full, N = {sizes_n[str(n_mem)]}, budget {budget:.1f} MB)",
     rss["max_rss_kb"] * 1024 / 1e6 <= budget, f"{rss['max_rss_kb']*1024/1e6:.1f} MB (whole process: reading the file, parsing, fitting)")
if memory:
    heap = memory["jsHeapPeakBytes"] / 1e6
    wmem = memory["wasmMemoryBytes"] / 1e6
    grow = memory["rendererPeakRssGrowthBytes"] / 1e6
    budget_w = 2.5 * 24 * memory["n"] / 1e6
    cols = ""
    if memory_columns:
        ch, cw = memory_columns["jsHeapPeakBytes"] / 1e6, memory_columns["wasmMemoryBytes"] / 1e6
        cols = f"; the JS API on columns (parseTable of the text, fitOrthogonality): {ch:.1f} + {cw:.1f} = {ch + cw:.1f} MB"
    goal(f"page peak memory ≤ 2.5× raw samples (the page's route: the file's stream in chunks into a SampleStore, calibrate with the charts decimated in wasm, full model, N = {sizes_n[memory['label']]}, budget {budget_w:.1f} MB)",
         heap + wmem <= budget_w,
         f"JS heap {heap:.1f} MB + wasm memory {wmem:.1f} MB = {heap + wmem:.1f} MB; renderer peak RSS grew {grow:.1f} MB "
         f"(also counts the typed arrays outside the JS heap){cols}")

g_lines = ["| goal | result | measured |", "|---|---|---|"] + [f"| {a} | {b} | {c} |" for a, b, c in goals]
mach = (f"Machine: {machine.get('nproc')} cores ({machine.get('cpu')}); {machine.get('rustc')}; "
        f"Chromium {machine.get('chromium')}; Python {machine.get('python')}, scipy {machine.get('scipy')}, "
        f"numpy {machine.get('numpy')}; Node {machine.get('node')}; {machine.get('date')}"
        f"{' (--quick)' if quick else ''}.")
running = ("What was running: " + load_before.splitlines()[0] + "; " + load_after.splitlines()[0] +
           ". Top processes before the run (%CPU, pid, name): " +
           ", ".join(" ".join(l.split()) for l in load_before.splitlines()[1:4]) + ".")
prof = open("Cargo.toml").read().split("[profile.release]", 1)[-1].split("\n[", 1)[0]
opt = re.search(r"opt-level\s*=\s*(\S+)", prof)
notes = (f"Native: criterion medians (the bench profile = release: opt-level {opt.group(1) if opt else '?'}, LTO). wasm: medians of batches in "
         "headless Chromium, main thread, through the JS API with series: false (the fit alone, its result "
         "converted to JS; the angles fit always runs the full-model comparison, so it is set against the native "
         "default; apply returns four new Float64Arrays). scipy: least_squares with its default 2-point finite-difference Jacobian, vectorised numpy, "
         "median of k runs; nfev as scipy reports it (trf does not count the Jacobian's evaluations). "
         "Iterations: fluxcal's accepted LM steps. Δ params: the largest difference between fluxcal's and scipy's "
         "(trf and lm) estimates.")
md = "\n".join([mach, "", running, "", *lines, "", *g_lines, "", notes, ""])
print("\n" + md)
with open(os.path.join(out, "results.md"), "w") as f:
    f.write("# fluxcal benchmarks (scripts/bench.sh)\n\n" + md)
if not quick:
    doc = "docs/benchmarks.md"
    begin, end = "<!-- bench.sh: begin -->", "<!-- bench.sh: end -->"
    text = open(doc).read() if os.path.exists(doc) else f"# Benchmarks\n\n`bash scripts/bench.sh` writes the table below.\n\n{begin}\n{end}\n"
    if begin not in text:
        text += f"\n{begin}\n{end}\n"
    pre, rest = text.split(begin, 1)
    post = rest.split(end, 1)[1] if end in rest else ""
    with open(doc, "w") as f:
        f.write(pre + begin + "\n" + md + end + post)
    print(f"wrote {out}/results.md and {doc}")
else:
    print(f"wrote {out}/results.md (--quick leaves docs/benchmarks.md alone)")
PY
