#!/usr/bin/env bash
# Runs each libFuzzer target of tests/fuzz for SECONDS seconds (docs/reliability.md).
#   scripts/fuzz.sh [SECONDS] [TARGET...]      (default 60 s, every target)
# FUZZ_BUILD names the build folder (default build/fuzz, the `fuzz` preset's). Each target starts
# from its seeds (tests/data and tests/fuzz/seeds, copied into FUZZ_BUILD/seeds/<target>), keeps what
# it finds in FUZZ_BUILD/corpus/<target> (so a later run goes on from there), uses its dictionary from
# tests/fuzz/dict where the format has keywords, and writes crashing inputs to
# FUZZ_BUILD/artifacts/<target>/. A summary (target, seconds, executions, corpus size, crashes) is
# printed and written to FUZZ_BUILD/fuzz-summary.tsv. Exit status: 0 when no target crashed.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
shift || true
build="${FUZZ_BUILD:-build/fuzz}"
bin="$build/tests/fuzz"

all_targets=(fuzz_pack fuzz_fragment fuzz_bvh fuzz_c3d fuzz_eaf fuzz_pose fuzz_manifest fuzz_script fuzz_gloss_index
             fuzz_face_section fuzz_ipc_message fuzz_avatar)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=("${all_targets[@]}"); fi

# seeds TARGET: the seed files of a target (globs relative to the repository root).
seeds() {
  case "$1" in
    fuzz_pack) echo tests/data/pack/*.scpk ;;
    fuzz_fragment) echo tests/fuzz/seeds/fragment/* ;;
    fuzz_bvh) echo tests/data/bvh/*.bvh tests/data/corpus/*.bvh ;;
    fuzz_c3d) echo tests/data/c3d/*.c3d ;;
    fuzz_eaf) echo tests/data/eaf/*.eaf tests/data/corpus/*.eaf ;;
    fuzz_pose) echo tests/fuzz/seeds/pose/*.pose ;;
    fuzz_manifest) echo tests/data/corpus/corpus.toml assets/corpus/corpus.toml assets/synth/signs.toml ;;
    fuzz_script) echo tests/fuzz/seeds/script/* ;;
    fuzz_gloss_index) echo tests/fuzz/seeds/gloss_index/* ;;
    fuzz_face_section) echo tests/fuzz/seeds/face_section/* ;;
    fuzz_ipc_message) echo tests/fuzz/seeds/ipc/* ;;
    fuzz_avatar) echo tests/data/gltf/*.gltf tests/data/gltf/*.glb ;;
  esac
}
# dict TARGET: the dictionary of a target, if its format has keywords.
dict() {
  case "$1" in
    fuzz_bvh) echo tests/fuzz/dict/bvh.dict ;;
    fuzz_eaf) echo tests/fuzz/dict/eaf.dict ;;
    fuzz_manifest) echo tests/fuzz/dict/manifest.dict ;;
    fuzz_script) echo tests/fuzz/dict/script.dict ;;
    fuzz_ipc_message) echo tests/fuzz/dict/ipc.dict ;;
  esac
}
# extra TARGET: options a target needs beyond the common ones.
extra() {
  case "$1" in
    fuzz_ipc_message) echo -max_len=70000 ;;
    fuzz_c3d | fuzz_avatar) echo -max_len=524288 ;;
    *) echo -max_len=65536 ;;
  esac
}

# Symbolised reports when an llvm-symbolizer is installed (clang-16 alone ships none).
for s in llvm-symbolizer-16 llvm-symbolizer llvm-symbolizer-14; do
  if command -v "$s" >/dev/null; then export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$(command -v "$s")}"; break; fi
done
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:halt_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

summary="$build/fuzz-summary.tsv"
printf 'target\tseconds\texecutions\texec_per_s\tcorpus\tcrashes\n' >"$summary"
failed=0
for t in "${targets[@]}"; do
  if [ ! -x "$bin/$t" ]; then
    echo "fuzz: $t not built (skipped)"
    printf '%s\t0\t0\t0\t0\tnot built\n' "$t" >>"$summary"
    continue
  fi
  seed_dir="$build/seeds/$t" corpus="$build/corpus/$t" artifacts="$build/artifacts/$t"
  rm -rf "$seed_dir" "$artifacts"
  mkdir -p "$seed_dir" "$corpus" "$artifacts"
  for f in $(seeds "$t"); do [ -f "$f" ] && cp "$f" "$seed_dir/"; done
  opts=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$artifacts/" $(extra "$t"))
  d="$(dict "$t")"
  if [ -n "$d" ]; then opts+=(-dict="$d"); fi
  log="$build/$t.log"
  echo "fuzz: $t for ${seconds}s (seeds: $(ls "$seed_dir" | wc -l), dictionary: ${d:-none})"
  rc=0
  "$bin/$t" "${opts[@]}" "$corpus" "$seed_dir" >"$log" 2>&1 || rc=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
  crashes="$(find "$artifacts" -type f | wc -l)"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "$(ls "$corpus" | wc -l)" \
    "$crashes" >>"$summary"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    failed=1
    echo "fuzz: $t FAILED (exit $rc); log $log, inputs in $artifacts"
    grep -m 3 -E "ERROR: |runtime error|SUMMARY" "$log" || true
  fi
done
column -t -s $'\t' "$summary"
exit "$failed"
