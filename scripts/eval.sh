#!/usr/bin/env bash
# make eval: the whole evaluation kit (docs/evaluation.md) on a build that has signcom-player and
# signcom-dbtool. Usage: scripts/eval.sh BUILD_DIR [OUT_DIR] [more signcom_eval flags]
set -euo pipefail
build=$(realpath "${1:?usage: scripts/eval.sh BUILD_DIR [OUT_DIR] [flags]}")
out=$(realpath -m "${2:-build/eval}")
shift $(( $# >= 2 ? 2 : 1 ))
cd "$(dirname "$0")/.."
bash scripts/eval-env.sh
cd tests/eval
# MediaPipe's C++ logging (TensorFlow Lite delegates, feedback manager) goes to stderr: kept in a file.
GLOG_minloglevel=2 exec ../../build/evalenv/bin/python -m signcom_eval --build "$build" --out "$out" "$@" \
  2> >(grep -v -E '^(W0000|I0000|INFO:|WARNING: All log messages)' >&2)
