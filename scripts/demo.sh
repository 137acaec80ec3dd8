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
