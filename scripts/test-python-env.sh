#!/usr/bin/env bash
# Test-only Python virtual environment with independent readers used as oracles by the tests
# (c3d, pygltflib, pympi-ling, bvh). Made once under build/pyenv; tests find it through
# SIGNCOM_PYENV or that default path. Nothing here is used by the product.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=build/pyenv
stamp=$venv/.stamp-$(sha1sum tests/python/requirements.txt | cut -c1-12)
if [ -f "$stamp" ]; then exit 0; fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check -r tests/python/requirements.txt
touch "$stamp"
