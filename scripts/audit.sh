#!/usr/bin/env bash
# Lighthouse against the page as scripts/serve.mjs serves it, mobile and desktop presets;
# writes docs/lighthouse.md (scores, metrics and the longest main-thread tasks) and keeps the raw
# JSON in target/lighthouse/runs/. Not run in CI: the figures move with the machine's load.
#
#   bash scripts/audit.sh [--runs N] [--out FILE] [--url URL]
#
#   --runs N    Lighthouse runs per preset (default 3); the table has each run and the median
#   --out FILE  the report (default docs/lighthouse.md)
#   --url URL   audit a page already served there instead of starting scripts/serve.mjs
#   --report-only  write the report again from the last runs (target/lighthouse/runs/)
#
# Lighthouse 12.2.3 (13 needs Node 22) is installed with npm into target/lighthouse/ the first
# time (not a project dependency). Chromium: CHROME_PATH, /usr/bin/chromium by default.
# Throttling is Lighthouse's default, simulated: mobile is a slow 4G network and 4x CPU
# slowdown of what this machine did; desktop is the desktop preset (no CPU slowdown).
# Besides Lighthouse's figures, the report has each run's longest main-thread task after the
# first paint, from its trace, by thread (CPU) time and by wall time: on a shared machine a
# task's wall time grows with the load, its thread time much less (see docs/lighthouse.md).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LH_VERSION=12.2.3
lh_dir="$root/target/lighthouse"
runs_dir="$lh_dir/runs"
runs=3
out="$root/docs/lighthouse.md"
url=""
report_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$(realpath -m "$2")"; shift 2 ;;
    --url) url="$2"; shift 2 ;;
    --report-only) report_only=1; shift ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "audit.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
case "$runs" in ''|*[!0-9]*|0) echo "audit.sh: --runs needs a positive integer" >&2; exit 2 ;; esac

if [ "$report_only" = 0 ]; then
export CHROME_PATH="${CHROME_PATH:-/usr/bin/chromium}"
[ -x "$CHROME_PATH" ] || { echo "audit.sh: no Chromium at $CHROME_PATH (set CHROME_PATH)" >&2; exit 1; }
lh="$lh_dir/node_modules/.bin/lighthouse"
have="$(node -p "require('$lh_dir/node_modules/lighthouse/package.json').version" 2>/dev/null || true)"
if [ "$have" != "$LH_VERSION" ]; then
  echo "installing lighthouse@$LH_VERSION into ${lh_dir#"$root"/}/ …"
  mkdir -p "$lh_dir"
  npm install --prefix "$lh_dir" --no-audit --no-fund --loglevel=error "lighthouse@$LH_VERSION" >/dev/null
fi

server_pid=""
cleanup() { if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi; }
trap cleanup EXIT
if [ -z "$url" ]; then
  log="$lh_dir/serve.log"
  mkdir -p "$lh_dir"
  node "$root/scripts/serve.mjs" --port 0 >"$log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do
    url="$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$log" || true)"
    [ -n "$url" ] && break
    kill -0 "$server_pid" 2>/dev/null || { cat "$log" >&2; exit 1; }
    sleep 0.1
  done
  [ -n "$url" ] || { echo "audit.sh: serve.mjs printed no URL" >&2; cat "$log" >&2; exit 1; }
  # serve.mjs compresses each file on its first request: do that before Lighthouse's first run
  node --input-type=module -e "
    import { assets } from '$root/scripts/sw-manifest.mjs';
    for (const [u] of await assets()) for (const ae of ['br', 'gzip'])
      await fetch(new URL(u.replace(/^\.\.\//, '').replace(/^\.\//, ''), '$url'), { headers: { 'Accept-Encoding': ae } }).then((r) => r.arrayBuffer());
  "
fi

rm -rf "$runs_dir"
mkdir -p "$runs_dir"
commit="$(git -C "$root" rev-parse --short HEAD)"
if [ -n "$(git -C "$root" status --porcelain -- www pkg scripts/serve.mjs)" ]; then commit="$commit + uncommitted changes to www/, pkg/ or serve.mjs"; fi
[ -n "$server_pid" ] || commit="$commit (page served from $url)"

chrome_flags="--headless=new --no-sandbox --disable-gpu"
loads=()
for preset in mobile desktop; do
  for i in $(seq "$runs"); do
    extra=()
    [ "$preset" = desktop ] && extra=(--preset=desktop)
    load="$(cut -d' ' -f1-3 /proc/loadavg)"
    loads+=("$preset $i $load")
    echo "lighthouse $preset run $i/$runs (load average $load) …"
    # (a second try when Chromium's tab crashes, which a busy machine makes happen now and then)
    for try in 1 2; do
      if "$lh" "$url" "${extra[@]}" --chrome-flags="$chrome_flags" \
        --only-categories=performance,accessibility,best-practices,seo \
        --output=json --output-path="$runs_dir/$preset-$i.json" --save-assets --quiet \
        2>"$runs_dir/$preset-$i.log"; then break; fi
      if [ "$try" = 2 ]; then echo "lighthouse failed twice; see $runs_dir/$preset-$i.log" >&2; exit 1; fi
      echo "lighthouse failed ($(grep -o 'LighthouseError: [A-Z_]*' "$runs_dir/$preset-$i.log" | head -1)); once more …"
    done
  done
done

# what the report says besides the runs' JSON, one item a line
{
  echo "$runs"; echo "$commit"; uname -srm; "$CHROME_PATH" --version 2>/dev/null | head -1; nproc
  printf '%s\n' "${loads[@]}"
} >"$runs_dir/report-args"
fi
[ -f "$runs_dir/report-args" ] || { echo "audit.sh: no runs in ${runs_dir#"$root"/}/ to report" >&2; exit 1; }
mapfile -t report_args <"$runs_dir/report-args"

node --input-type=module - "$runs_dir" "$out" "${report_args[@]}" <<'EOF'
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import path from 'node:path';
const [runsDir, out, runsArg, commit, uname, chrome, cores, ...loadLines] = process.argv.slice(2);
const runs = Number(runsArg);
const load = new Map(loadLines.map((l) => { const [p, i, ...a] = l.split(' '); return [`${p}-${i}`, a.join(' ')]; }));
const ms = (v) => `${Math.round(v).toLocaleString('en')} ms`;
const s = (v) => `${(v / 1000).toFixed(2)} s`;
/**
 * The page's longest main-thread task from the (observed) first contentful paint on, from the
 * trace: { cpu, wall } in ms (thread time and wall time of that task, the longest by thread time).
 */
function longestTask(traceFile) {
  const ev = JSON.parse(readFileSync(traceFile, 'utf8'));
  const events = ev.traceEvents || ev;
  const names = new Map();
  for (const e of events) if (e.name === 'thread_name') names.set(`${e.pid}:${e.tid}`, e.args.name);
  const count = new Map();
  for (const e of events) {
    const k = `${e.pid}:${e.tid}`;
    if (e.name === 'RunTask' && names.get(k) === 'CrRendererMain') count.set(k, (count.get(k) || 0) + 1);
  }
  const main = [...count].sort((a, b) => b[1] - a[1])[0]?.[0];
  const fcp = events.find((e) => e.name === 'firstContentfulPaint' && `${e.pid}:${e.tid}` === main);
  let best = { cpu: NaN, wall: NaN };
  if (!main || !fcp) return best;
  for (const e of events) {
    if (e.name !== 'RunTask' || e.ph !== 'X' || `${e.pid}:${e.tid}` !== main || e.ts < fcp.ts) continue;
    const cpu = (e.tdur ?? e.dur) / 1000;
    if (!(cpu <= best.cpu)) best = { cpu, wall: e.dur / 1000 };
  }
  return best;
}
const median = (xs) => { const a = [...xs].sort((x, y) => x - y); const m = a.length >> 1; return a.length % 2 ? a[m] : (a[m - 1] + a[m]) / 2; };
const metrics = [
  ['FCP', 'first-contentful-paint', s], ['LCP', 'largest-contentful-paint', s], ['TBT', 'total-blocking-time', ms],
  ['CLS', 'cumulative-layout-shift', (v) => v.toFixed(3)], ['SI', 'speed-index', s],
];
const cats = [['Perf.', 'performance'], ['A11y', 'accessibility'], ['Best pr.', 'best-practices'], ['SEO', 'seo']];
const rows = [];
const longest = [];
let version = '';
let fetched = '';
for (const preset of ['mobile', 'desktop']) {
  const reports = [];
  for (let i = 1; i <= runs; i++) {
    const r = JSON.parse(readFileSync(path.join(runsDir, `${preset}-${i}.json`), 'utf8'));
    if (r.runtimeError) throw new Error(`${preset} run ${i}: ${r.runtimeError.message}`);
    version = r.lighthouseVersion;
    fetched ||= r.fetchTime;
    r.longest = longestTask(path.join(runsDir, `${preset}-${i}-0.trace.json`));
    reports.push(r);
    const score = (c) => Math.round(r.categories[c].score * 100);
    rows.push(`| ${preset} | ${i} | ${cats.map(([, c]) => score(c)).join(' | ')} | ${metrics.map(([, a, f]) => f(r.audits[a].numericValue)).join(' | ')} | ${r.longest.cpu.toFixed(0)} (${r.longest.wall.toFixed(0)}) | ${Math.round(r.environment.benchmarkIndex)} | ${load.get(`${preset}-${i}`)} |`);
  }
  if (runs > 1) {
    const med = (f) => median(reports.map(f));
    rows.push(`| **${preset}** | **median** | ${cats.map(([, c]) => `**${Math.round(med((r) => r.categories[c].score) * 100)}**`).join(' | ')} | ${metrics.map(([, a, f]) => `**${f(med((r) => r.audits[a].numericValue))}**`).join(' | ')} | **${med((r) => r.longest.cpu).toFixed(0)} (${med((r) => r.longest.wall).toFixed(0)})** | ${Math.round(med((r) => r.environment.benchmarkIndex))} | |`);
  }
  // the longest tasks of the run whose TBT is the median (the lower middle one for an even count)
  const byTbt = reports.map((r, i) => [r.audits['total-blocking-time'].numericValue, i]).sort((a, b) => a[0] - b[0]);
  const [tbt, k] = byTbt[(byTbt.length - 1) >> 1];
  const r = reports[k];
  const tasks = ((r.audits['long-tasks'].details || {}).items || []).slice(0, 6);
  const boot = ((r.audits['bootup-time'].details || {}).items || []).slice(0, 4);
  const work = ((r.audits['mainthread-work-breakdown'].details || {}).items || []).slice(0, 4);
  const short = (u) => u.replace(/^https?:\/\/[^/]+/, '') || u;
  longest.push(`**${preset}**, run ${k + 1} (TBT ${ms(tbt)}): ${tasks.length ? tasks.map((t) => `${ms(t.duration)} at ${ms(t.startTime)} (${short(t.url)})`).join('; ') : 'no task over 50 ms'}.`,
    `Script time by file: ${boot.map((b) => `${short(b.url)} ${ms(b.total)} (${ms(b.scripting)} script)`).join(', ')}. Main thread by kind: ${work.map((w) => `${w.groupLabel || w.group} ${ms(w.duration)}`).join(', ')}.`, '');
}
const date = new Date(fetched).toISOString().replace(/\.\d+Z$/, 'Z').replace('T', ' ');
const text = `# Lighthouse

Written by \`bash scripts/audit.sh --runs ${runs}\` (not by hand, not in CI): Lighthouse ${version},
Lighthouse's default simulated throttling (mobile: slow 4G and a 4x CPU slowdown of what this
machine measured; desktop: the desktop preset), against \`node scripts/serve.mjs\`. The raw JSON is
in \`target/lighthouse/runs/\`. The figures move with the machine's load (the load average when
each run started is in the table, and Lighthouse's own CPU benchmark, higher is faster): compare
medians of runs made at the same load, not single runs. "Longest task" is not Lighthouse's: it is
the page's longest main-thread task from the first contentful paint on, in the run's trace (as
it ran here, not slowed down), by thread (CPU) time, with its wall time in brackets. A busy
machine stretches wall times (the page waits for a core) far more than thread times. Lighthouse's
TBT is simulated: on mobile each task counts for 4 times its wall time here, so a task of
12.5 ms or more already blocks, and only the tasks after the *simulated* first paint count.

- Date: ${date}
- Commit: ${commit}
- Machine: ${uname}, ${cores} cores; ${chrome}

| Preset | Run | Perf. | A11y | Best pr. | SEO | FCP | LCP | TBT | CLS | SI | Longest task, ms: CPU (wall) | CPU benchmark | Load average |
|---|---|---|---|---|---|---|---|---|---|---|---|---|---|
${rows.join('\n')}

## Longest main-thread tasks

Lighthouse's \`long-tasks\` audit (durations and start times as simulated: on mobile about 4x
what ran here), its \`bootup-time\` and \`mainthread-work-breakdown\`. A task it puts on
\`/engine.js\` is a message from a worker (the handler is in engine.js) with what the page runs
after it in the same task: the fit worker's 'ready' resumes app.js's set-up after
\`await engineReady\`, the capture's restore resumes setupSerial and setupGuided. A task on \`/\`
is the document's: parsing, style and layout, and the evaluation of the page's modules.
\`Unattributable\` is work no script is named for (style, layout, paint, garbage collection).

${longest.join('\n')}`;
mkdirSync(path.dirname(out), { recursive: true });
writeFileSync(out, text.trimEnd() + '\n');
console.log(`wrote ${path.relative(process.cwd(), out)}`);
console.log(rows.join('\n'));
EOF
