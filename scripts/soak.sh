#!/usr/bin/env bash
# `make soak`: the player under socket load for SECONDS (docs/reliability.md "Soak").
# Usage: scripts/soak.sh BUILD_DIR [SECONDS]   (SOAK_DISPLAY=none|headless, SOAK_TALKERS=K,
# SOAK_RSS_GROWTH_KIB=N, SOAK_FD_GROWTH=N). Builds nothing: BUILD_DIR must hold signcom-player and
# signcom-dbtool. The report goes to BUILD_DIR/soak/soak-report.json; exit 1 on a failed bound.
set -euo pipefail
build="${1:?usage: scripts/soak.sh BUILD_DIR [SECONDS]}"
seconds="${2:-600}"
here="$(cd "$(dirname "$0")" && pwd)"
for exe in player/app/signcom-player dbtool/tool/signcom-dbtool; do
  [[ -x "$build/$exe" ]] || { echo "soak: $build/$exe is missing (build it first)" >&2; exit 2; }
done
exec python3 "$here/soak_driver.py" --build "$build" --seconds "$seconds" \
  --display "${SOAK_DISPLAY:-none}" --talkers "${SOAK_TALKERS:-3}" \
  --rss-growth-kib "${SOAK_RSS_GROWTH_KIB:-4096}" --fd-growth "${SOAK_FD_GROWTH:-2}"
