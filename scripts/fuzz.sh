#!/usr/bin/env bash
# Fuzzing (docs/fuzzing.md): installs what it needs (clang + libFuzzer runtime from
# Debian, the test dependencies, atheris), builds the libFuzzer harnesses with
# -fsanitize=fuzzer,address,undefined in build/fuzz, runs every harness (C++ libFuzzer
# and Python atheris) for the given time, then merges the new inputs into the kept,
# minimised corpus tests/fuzz/corpus/<harness>/ (repro-* and seed-* files are always
# kept). Crash inputs land in build/fuzz/artifacts/; the command fails if there are any.
#   scripts/fuzz.sh [seconds]        seconds per harness, default 600
#   UF_FUZZ_ONLY="planner geojson"   run only these harnesses
#   UF_FUZZ_SKIP_SETUP=1             skip scripts/setup.sh --fuzz (the package is installed)
# Per-harness statistics: build/fuzz/summary.tsv (and the logs beside it).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-600}"
root="$PWD"

cpp_harnesses=(planner vehicle_allocator power)
py_harnesses=(waypoints geojson scenario)
only="${UF_FUZZ_ONLY:-}"
selected() { [ -z "$only" ] || [[ " $only " == *" $1 "* ]]; }

# ---- tools --------------------------------------------------------------------
need=()
command -v clang++ >/dev/null 2>&1 || need+=(clang)
ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1 ||
  need+=(libclang-rt-14-dev)
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "fuzz: installing Debian packages: ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
[ "${UF_FUZZ_SKIP_SETUP:-0}" = 1 ] || scripts/setup.sh --fuzz  # UF_FUZZ_SKIP_SETUP=1: tools already installed
export PATH="$root/.venv/bin:$PATH"
PY="$root/.venv/bin/python"

# ---- build --------------------------------------------------------------------
CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DURBANFLIGHT_BUILD_TESTS=OFF -DURBANFLIGHT_BUILD_FUZZERS=ON >/dev/null
nice -n 10 cmake --build build/fuzz -j 2

out="$root/build/fuzz"
mkdir -p "$out/artifacts" "$out/logs"
summary="$out/summary.tsv"
[ -f "$summary" ] || printf 'harness\tseconds\texecutions\tnew_inputs\tkept_corpus_files\tkept_corpus_bytes\tcrash_files\n' >"$summary"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

# run_one NAME MAX_LEN COMMAND...: fuzz into a scratch corpus, then merge into the kept one.
run_one() {
  local name="$1" max_len="$2"; shift 2
  local kept="$root/tests/fuzz/corpus/$name" work="$out/work/$name" merged="$out/merged/$name"
  local log="$out/logs/$name.log" dict="$root/tests/fuzz/dict/$name.dict"
  local extra=()
  [ -f "$dict" ] && extra+=("-dict=$dict")
  mkdir -p "$kept" "$work"
  rm -f "$out/artifacts/$name-"*
  echo "== fuzz $name for $secs s =="
  # -fork=0; one job; each input at most 10 s (a hang is a crash), 2 GB RSS.
  nice -n 10 "$@" "$work" "$kept" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$out/artifacts/$name-" \
    "${extra[@]}" >"$log" 2>&1 || true
  local execs new
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  new=$(find "$work" -type f | wc -l)
  # Minimise: keep the inputs of the old corpus + the new ones that add coverage.
  rm -rf "$merged"; mkdir -p "$merged"
  # -use_counters=0: edge coverage only (hit counts would keep ~4x the files).
  nice -n 10 "$@" -merge=1 -use_counters=0 -max_len="$max_len" "$merged" "$kept" "$work" >"$log.merge" 2>&1 || true
  if [ "$(find "$merged" -type f | wc -l)" -gt 0 ]; then
    find "$kept" -type f ! -name 'repro-*' ! -name 'seed-*' -delete
    cp -n "$merged"/* "$kept"/ 2>/dev/null || true
  fi
  local crashes files bytes
  crashes=$(find "$out/artifacts" -name "$name-*" -type f | wc -l)
  files=$(find "$kept" -type f | wc -l)
  bytes=$(du -sb "$kept" | cut -f1)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$secs" "${execs:-?}" "$new" "$files" "$bytes" \
    "$crashes" >>"$summary"
  echo "   executions ${execs:-?}, new inputs $new, kept corpus $files files ($bytes bytes), crashes $crashes"
  rm -rf "$work" "$merged"
}

for h in "${cpp_harnesses[@]}"; do
  selected "$h" && run_one "$h" 4096 "$out/tests/fuzz/fuzz_$h"
done
for h in "${py_harnesses[@]}"; do
  selected "$h" && run_one "$h" 8192 "$PY" "$root/tests/fuzz/python/fuzz_$h.py"
done

echo "== summary ($summary) =="
column -t -s $'\t' "$summary" 2>/dev/null || cat "$summary"
if [ -n "$(find "$out/artifacts" -type f)" ]; then
  echo "fuzz: crash inputs in $out/artifacts:" >&2
  ls "$out/artifacts" >&2
  exit 1
fi
