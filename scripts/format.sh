#!/usr/bin/env bash
# The tree's C++ layout is .clang-format's, as clang-format 14 (Debian 12) lays it out; other
# versions lay out some constructs differently, so the check names the version.
# Usage: scripts/format.sh [--check]
#   --check  lists every tracked .cpp / .h file whose layout differs, with clang-format's diagnostics
#            for the first few, and exits 1 if there is one (CI's first stage, `make format-check`);
#   without it, formats every such file in place (`make format`).
# Files: what git tracks under player/ platform/ dbtool/ tests/ (tests/data excluded: inputs).
set -euo pipefail
cd "$(dirname "$0")/.."
cf=clang-format-14
command -v "$cf" >/dev/null || { echo "format.sh: $cf not found; run scripts/install-deps.sh format" >&2; exit 2; }
mapfile -t files < <(git ls-files -- 'player/*.cpp' 'player/*.h' 'platform/*.cpp' 'platform/*.h' \
  'dbtool/*.cpp' 'dbtool/*.h' 'tests/*.cpp' 'tests/*.h' | grep -v '^tests/data/')
if [[ "${1:-}" != "--check" ]]; then
  # Twice: a few array initialisers settle only on the second pass.
  "$cf" -i --style=file "${files[@]}"
  "$cf" -i --style=file "${files[@]}"
  echo "format.sh: ${#files[@]} files laid out by $("$cf" --version | sed 's/.*version //')"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  "$cf" --style=file --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]} == 0)); then
  echo "format.sh: ${#files[@]} files match .clang-format ($cf)"
  exit 0
fi
echo "format.sh: ${#bad[@]} of ${#files[@]} files differ from .clang-format's layout ($cf); run make format:" >&2
printf '  %s\n' "${bad[@]}" >&2
for f in "${bad[@]:0:3}"; do "$cf" --style=file --dry-run "$f" 2>&1 | head -12 >&2; done
exit 1
