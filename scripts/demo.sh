#!/usr/bin/env bash
# `make demo`: packs the bundled sample corpus into the default pack, shows what it holds, finds the
# glosses of the paper's stories in it and measures the compression error against the sources.
# Usage: scripts/demo.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: scripts/demo.sh BUILD_DIR}
cd "$(dirname "$0")/.."
dbtool=$build/dbtool/tool/signcom-dbtool
out=build/demo
mkdir -p "$out"
pack=$out/sample.scpk

echo "== signcom-dbtool pack assets/corpus/corpus.toml -o $pack"
"$dbtool" pack assets/corpus/corpus.toml -o "$pack"
echo
echo "== signcom-dbtool info $pack"
"$dbtool" info "$pack"
echo
echo "== signcom-dbtool query $pack --gloss COCKTAIL"
"$dbtool" query "$pack" --gloss COCKTAIL
echo
echo "== the glosses of both stories (assets/stories), each with its recorded instances"
for story in assets/stories/cocktail.txt assets/stories/dialogue.txt; do
  glosses=$(sed -e 's/#.*//' "$story" | tr -s ' \t' '\n' | sed -e 's/(.*//' | grep -E '^[A-Z][A-Z0-9-]*$' | sort -u)
  line=""
  for g in $glosses; do
    n=$("$dbtool" query "$pack" --gloss "$g" --json | grep -c '"motion_id"' || true)
    line="$line $g:$n"
  done
  echo "$(basename "$story"):$line"
done
echo
echo "== signcom-dbtool verify $pack --manifest assets/corpus/corpus.toml"
"$dbtool" verify "$pack" --manifest assets/corpus/corpus.toml
echo
echo "== signcom-dbtool export $pack --gloss COCKTAIL#1 -o $out/cocktail-1.bvh"
"$dbtool" export "$pack" --gloss COCKTAIL#1 -o "$out/cocktail-1.bvh"
echo
# The real signers' lexicon (assets/lexicon, docs/pose-import.md): MediaPipe keypoints solved onto
# the corpus skeleton, packed, and the solver's fit against the keypoints.
lexpack=$out/lexicon.scpk
echo "== signcom-dbtool pack assets/lexicon/lexicon.toml -o $lexpack"
"$dbtool" pack assets/lexicon/lexicon.toml -o "$lexpack"
echo
echo "== signcom-dbtool verify $lexpack --manifest assets/lexicon/lexicon.toml"
"$dbtool" verify "$lexpack" --manifest assets/lexicon/lexicon.toml
echo
# Story 1, first sentence, rendered headless with the default avatar (a VALID avatar,
# docs/avatar.md; Mesa llvmpipe unless a GPU driver is asked for): a y4m video, a contact-sheet
# strip and the frame-time figures; then the same with the generated signer, and both side by side.
player=$build/player/app/signcom-player
story1=$(sed -e 's/#.*//' assets/stories/cocktail.txt | grep -v '^[[:space:]]*$' | head -1)
echo "== signcom-player --display headless --say \"$story1\" --size 320x240 --fps 25 (the default avatar)"
if [ ! -x "$build/player/render/signcom-render-check" ]; then
  echo "(skipped: this build has no renderer, EGL / GLESv2 were not found)"
  exit 0
fi
LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1} "$player" --pack "$pack" --say "$story1" --display headless \
  --size 320x240 --fps 25 --camera upper_body \
  --out "$out/cocktail.y4m" --strip "$out/cocktail-strip.png" --strip-frames 8 \
  --stats-json "$out/cocktail-stats.json" --plan-json "$out/cocktail-plan.json"
echo "wrote $out/cocktail.y4m ($(du -h "$out/cocktail.y4m" | cut -f1)), $out/cocktail-strip.png"
echo "== the same with the generated signer (assets/avatar/signer.glb), then side by side"
LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1} "$player" --pack "$pack" --say "$story1" --display headless \
  --size 320x240 --fps 25 --avatar assets/avatar/signer.glb --camera upper_body \
  --out "$out/cocktail-signer.y4m" --strip "$out/cocktail-signer-strip.png" --strip-frames 8
"$player" side-by-side "$out/cocktail.y4m" "$out/cocktail-signer.y4m" "$out/cocktail-avatars.y4m"
echo "frame times ($out/cocktail-stats.json):"
grep -E '"(frames|rendered_frames|frame_ms_p50|frame_ms_p99|frame_ms_max|render_cpu_us_p50|render_cpu_us_p99|anim_us_p50|anim_us_p99|underruns|resident_bytes_max)"' \
  "$out/cocktail-stats.json" | sed -e 's/^ */  /' -e 's/,$//'
# The real signers: #BONJOUR spelt by the real hands (its N, whose LSF handshape the real alphabet
# lacks, is the synthetic corpus's LSF letter, docs/corpus.md), then the four DSGS signs.
real="#BONJOUR ESSEN KINDER KLEINE PIZZA"
echo "== signcom-player --pack $lexpack --say \"$real\" --display headless"
LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1} "$player" --pack "$lexpack" --say "$real" --display headless \
  --size 320x240 --fps 25 --camera upper_body \
  --out "$out/lexicon.y4m" --strip "$out/lexicon-strip.png" --strip-frames 10 \
  --stats-json "$out/lexicon-stats.json"
echo "wrote $out/lexicon.y4m ($(du -h "$out/lexicon.y4m" | cut -f1)), $out/lexicon-strip.png"
echo
# What the demo wrote and how to watch it. SIGNCOM_DEMO_T0: when `make demo` started (date +%s).
t0=${SIGNCOM_DEMO_T0:-$(( $(date +%s) - SECONDS ))}
size() { du -h "$1" | cut -f1; }
echo "== make demo wrote, in $(( $(date +%s) - t0 )) s (this script: ${SECONDS} s):"
echo "  $pack, $lexpack    the packs (sample corpus; the real signers' lexicon)"
echo "  $out/cocktail.y4m ($(size "$out/cocktail.y4m"))    video: the first sentence of the cocktail story, 320x240, 25 fps"
echo "  $out/cocktail-strip.png    its contact sheet, 8 frames"
echo "  $out/cocktail-avatars.y4m ($(size "$out/cocktail-avatars.y4m"))    the same sentence, the default avatar | the generated signer"
echo "  $out/cocktail-stats.json, $out/cocktail-plan.json    frame times; the plan (signs, takes, joins)"
echo "  $out/lexicon.y4m ($(size "$out/lexicon.y4m")), $out/lexicon-strip.png, $out/lexicon-stats.json    \"$real\""
echo "  $out/cocktail-1.bvh    one sign exported back to BVH"
echo
echo "Watch the video:    mpv --loop $out/cocktail-avatars.y4m    (or: ffplay -loop 0 $out/cocktail-avatars.y4m)"
echo "Sign in a window:   $player --say \"BONJOUR MOI\" --display x11 --realtime    (on a desktop)"
echo "                    from this checkout no --pack is needed: the player finds $pack"
