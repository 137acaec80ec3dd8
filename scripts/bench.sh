#!/usr/bin/env bash
# Runs every Google Benchmark program of the build with repetitions and prints the medians.
# Raw JSON goes to $BUILD/bench/<name>.json. Usage: scripts/bench.sh BUILD_DIR [FILTER]
set -euo pipefail
build=${1:?usage: scripts/bench.sh BUILD_DIR [FILTER]}
filter=${2:-.}
reps=${BENCH_REPETITIONS:-7}
out=$build/bench
mkdir -p "$out"
found=0
for exe in "$build"/tests/bench/bench_*; do
  [ -x "$exe" ] || continue
  found=1
  name=$(basename "$exe")
  echo "== $name (median of $reps repetitions)"
  (cd "$(dirname "$0")/.." && "$exe" --benchmark_filter="$filter" --benchmark_repetitions="$reps" \
      --benchmark_report_aggregates_only=true --benchmark_out="$out/$name.json" \
      --benchmark_out_format=json) | grep -E '_median|^Benchmark|^-' || true
done
# The recognizer socket with the real player: flood (10,000 malformed lines/s beside a good client) and latency.
if [ -x "$build/player/app/signcom-player" ] && [[ ipc_socket =~ $filter ]]; then for m in "flood" "latency" "latency --display none"; do python3 "$(dirname "$0")/../tests/bench/bench_ipc_socket.py" --build "$build" $m || echo "bench_ipc_socket $m: a check failed"; done; fi
if [ "$found" -eq 0 ]; then echo "bench.sh: no benchmark programs under $build/tests/bench" >&2; exit 1; fi
