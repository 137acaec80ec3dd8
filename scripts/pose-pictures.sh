#!/usr/bin/env bash
# The pictures of docs/pose-import.md (docs/img/pose/): each real sign of assets/lexicon rendered by
# signcom-player from the lexicon pack, drawn under the source keypoints at the same instants
# (scripts/pose_pictures.py, pose-format's reader in the test environment).
# Usage: scripts/pose-pictures.sh BUILD_DIR [OUT_DIR]   (after `make test` or `make demo`)
set -euo pipefail
build=${1:?usage: scripts/pose-pictures.sh BUILD_DIR [OUT_DIR]}
out=${2:-docs/img/pose}
cd "$(dirname "$0")/.."
bash scripts/test-python-env.sh >/dev/null
python=build/pyenv/bin/python
work=build/pose-pictures
mkdir -p "$work" "$out"
pack=$work/lexicon.scpk
"$build/dbtool/tool/signcom-dbtool" pack assets/lexicon/lexicon.toml -o "$pack" >/dev/null
render() {  # render NAME "GLOSSES"
  LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1} "$build/player/app/signcom-player" --pack "$pack" --say "$2" \
    --display headless --size 480x480 --fps 25 --avatar assets/avatar/signer.glb --camera upper_body \
    --out "$work/$1.y4m" --plan-json "$work/$1.json" >/dev/null 2>&1
}
for sign in essen kinder kleine pizza; do
  gloss=${sign^^}
  render "$sign" "$gloss"
  "$python" scripts/pose_pictures.py "$out/$sign.png" --pose "assets/lexicon/sgg/$sign.pose" --gloss "$gloss" \
    --video "$work/$sign.y4m" --plan "$work/$sign.json"
done
# Letters: one column per letter at the middle of its sign.
letters=(B C L O V Y)
args=()
for l in "${letters[@]}"; do
  file=$(awk -F, -v l="$l" 'NR > 1 && $7 == l { print $1; exit }' assets/lexicon/fingerspelling/index.csv)
  args+=(--pose "assets/lexicon/fingerspelling/$file" --gloss "$l")
done
word=$(printf '%s' "${letters[@]}")
render letters "#$word"
"$python" scripts/pose_pictures.py "$out/letters.png" "${args[@]}" --video "$work/letters.y4m" --plan "$work/letters.json"
