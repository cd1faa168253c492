#!/usr/bin/env bash
# Regenerates docs/performance-figures.md: runs Google Benchmark suites of `fivebar bench` with
# JSON output and writes one table per suite, each stamped with its date, the git commit, nproc
# and the load average (docs/performance.md says what the figures mean).
#   tools/docs.sh [--no-build] [SUITE...] [-- BENCHMARK_FLAGS...]
# Default: every suite `fivebar bench list` names (about 10 minutes on 2 cores). Named suites
# replace their own tables and keep the others'. Flags after -- go to Google Benchmark, e.g.
# `tools/docs.sh mesh -- --benchmark_repetitions=3 --benchmark_report_aggregates_only=true`.
# Builds the CLI and the services the suites start (tools/build.sh) unless --no-build; binaries
# from ${FIVEBAR_BUILD_DIR:-build}. DDS on loopback only: CYCLONEDDS_URI, by default
# deploy/cyclonedds/loopback.xml. FIVEBAR_DOCS_OUT writes elsewhere than docs/performance-figures.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=1
suites=()
benchmark_flags=()
while [ $# -gt 0 ]; do
  case $1 in
    --no-build) build=0; shift ;;
    -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; benchmark_flags=("$@"); break ;;
    -*) echo "docs: unknown option '$1' (--no-build, --help, or -- before Google Benchmark flags)" >&2; exit 2 ;;
    *) suites+=("$1"); shift ;;
  esac
done

bin=${FIVEBAR_BUILD_DIR:-$root/build}/bin
if [ "$build" = 1 ]; then
  FIVEBAR_TARGETS="fivebar fivebar-envd fivebar-plannerd fivebar-execd fivebar-bridge" "$root/tools/build.sh"
fi
fivebar=$bin/fivebar
[ -x "$fivebar" ] || { echo "docs: no $fivebar (build first, or set FIVEBAR_BUILD_DIR)" >&2; exit 2; }
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds/loopback.xml}
out=${FIVEBAR_DOCS_OUT:-$root/docs/performance-figures.md}

# The Google Benchmark suites, in the order of `fivebar bench list` (the prefixes of its names).
mapfile -t known < <("$fivebar" bench list 2>/dev/null | sed -n 's|^\([a-z_]*\)/.*|\1|p' | uniq)
[ ${#known[@]} -gt 0 ] || { echo "docs: $fivebar bench list names no suite" >&2; exit 1; }
if [ ${#suites[@]} -eq 0 ]; then suites=("${known[@]}"); fi
for suite in "${suites[@]}"; do
  if ! printf '%s\n' "${known[@]}" | grep -qx "$suite"; then
    echo "docs: no Google Benchmark suite '$suite' (fivebar bench list: ${known[*]})" >&2
    exit 2
  fi
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
commit=$(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
if [ -n "$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null)" ]; then commit="$commit (with uncommitted changes)"; fi
version=$("$fivebar" --version)
for suite in "${suites[@]}"; do
  echo "docs: fivebar bench $suite" >&2
  started=$SECONDS
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  if ! "$fivebar" bench "$suite" --deploy "$root/deploy" -- --benchmark_out="$work/$suite.json" \
    --benchmark_out_format=json "${benchmark_flags[@]}" >"$work/$suite.txt"; then
    cat "$work/$suite.txt" >&2
    echo "docs: fivebar bench $suite failed; $out not written" >&2
    exit 1
  fi
  # One line of facts per suite for the stamp: date, seconds, load before, command.
  printf '%s\t%s\t%s\tfivebar bench %s -- %s\n' "$(date -u '+%Y-%m-%d %H:%M UTC')" "$((SECONDS - started))" \
    "$load" "$suite" "${benchmark_flags[*]:-}" >"$work/$suite.stamp"
done

python3 - "$out" "$work" "$commit" "$version" "$(nproc)" "${known[*]}" <<'PY'
import json, math, os, re, sys

out, work, commit, version, cores, known = sys.argv[1:]
known = known.split()
# Fields of a Google Benchmark result that are not user counters.
STANDARD = {"name", "family_index", "per_family_instance_index", "run_name", "run_type",
            "repetitions", "repetition_index", "threads", "iterations", "real_time", "cpu_time",
            "time_unit", "aggregate_name", "aggregate_unit", "label", "error_occurred",
            "error_message", "big_o", "rms", "complexity_n"}

def number(value):
    """A figure for people: 4 significant digits, thousands separated from 10,000 on."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if not math.isfinite(value):
        return "n/a"
    if abs(value) >= 1e4:
        return f"{value:,.0f}"
    return f"{value:.4g}"

def section(suite):
    with open(os.path.join(work, suite + ".json")) as f:
        report = json.load(f)
    with open(os.path.join(work, suite + ".stamp")) as f:
        date, seconds, load, command = f.read().rstrip("\n").split("\t")
    command = command.rstrip(" -")
    context = report["context"]
    lines = [f"## `{suite}`", "",
             f"`{command}`: {date}, {seconds} s; commit {commit}, {version}; nproc {cores}, "
             f"load average {load} before; Google Benchmark {context.get('library_build_type', '?')}"
             f" library, {context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz.",
             "", "| benchmark | real time | CPU time | iterations | counters |",
             "| --- | --- | --- | --- | --- |"]
    for run in report["benchmarks"]:
        unit = run.get("time_unit", "")
        if run.get("error_occurred"):
            timing = f"error: {run.get('error_message', '')} | | |"
        elif run.get("aggregate_unit") == "percentage":  # cv: a fraction of the mean
            timing = (f"{number(100 * run['real_time'])} % | {number(100 * run['cpu_time'])} % | "
                      f"{number(run['iterations'])} |")
        else:
            timing = (f"{number(run['real_time'])} {unit} | {number(run['cpu_time'])} {unit} | "
                      f"{number(run['iterations'])} |")
        counters = ", ".join(f"{key} {number(value)}" for key, value in run.items()
                             if key not in STANDARD)
        if run.get("label"):
            counters = (run["label"] + "; " + counters) if counters else run["label"]
        lines.append(f"| `{run['name']}` | {timing} {counters} |")
    return "\n".join(lines) + "\n"

# The tables of suites not run now stay as they were.
sections = {}
if os.path.exists(out):
    text = open(out).read()
    for match in re.finditer(r"^## `([a-z_]+)`\n.*?(?=^## `|\Z)", text, re.M | re.S):
        sections[match.group(1)] = match.group(0).rstrip("\n") + "\n"
for name in os.listdir(work):
    if name.endswith(".json"):
        sections[name[:-5]] = section(name[:-5])

order = [suite for suite in known if suite in sections] + sorted(set(sections) - set(known))
header = """# Performance figures (generated)

Written by `tools/docs.sh` (do not edit by hand): one table per Google Benchmark suite of
`fivebar bench`, each headed by its command, when it ran, the commit, the cores and the load
average. What the figures mean, and the longer measurements: [performance.md](performance.md).
Counters are the suites' own; their names say the unit (`_us` microseconds, `_s` seconds,
`_per_s` per second; the others are counts or ratios). Real time is the suite's manual time where
it measures its own.
"""
with open(out, "w") as f:
    f.write(header + "".join("\n" + sections[suite] for suite in order))
print(f"docs: wrote {out} ({', '.join(order)})", file=sys.stderr)
PY
