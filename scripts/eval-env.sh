#!/usr/bin/env bash
# The evaluation kit's Python environment under build/evalenv (tests/eval/requirements.txt:
# mediapipe 0.10.14 with its Holistic models, pose-format). Made once; remade when the requirements
# change. Used by `make eval` and the eval_subset test; nothing here is used by the product.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=build/evalenv
stamp=$venv/.stamp-$(sha1sum tests/eval/requirements.txt | cut -c1-12)
if [ -f "$stamp" ]; then exit 0; fi
echo "eval-env: installing tests/eval/requirements.txt into $venv (mediapipe, pose-format; about a minute)"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check -r tests/eval/requirements.txt
touch "$stamp"
