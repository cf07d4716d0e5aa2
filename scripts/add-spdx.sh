#!/usr/bin/env bash
# Puts "SPDX-License-Identifier: MIT" at the top of every source file of ours that lacks it (C++, CMake,
# Python, shell, JavaScript, templates), after a #! line when there is one. Data, docs and bundled figures
# are left alone. Safe to run again: a file that already names a licence is skipped.
#   scripts/add-spdx.sh          add the identifiers
#   scripts/add-spdx.sh --check  list the files that lack one, exit 1 if any (what CI runs)
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
[ "${1:-}" = "--check" ] && check=1

comment_for() {
  case "$1" in
    *.cpp | *.hpp | *.js | *.cpp.in) echo "//" ;;
    *CMakeLists.txt | *.cmake | *.py | *.sh | */run | *.cmake.in | *.bash) echo "#" ;;
    *) echo "" ;;
  esac
}

missing=()
while IFS= read -r -d '' f; do
  prefix=$(comment_for "$f")
  [ -n "$prefix" ] || continue
  head -n 3 "$f" | grep -q "SPDX-License-Identifier:" && continue
  missing+=("$f")
  [ $check -eq 1 ] && continue
  tmp=$(mktemp)
  if head -n 1 "$f" | grep -q '^#!'; then
    { head -n 1 "$f"; echo "$prefix SPDX-License-Identifier: MIT"; tail -n +2 "$f"; } >"$tmp"
  else
    { echo "$prefix SPDX-License-Identifier: MIT"; cat "$f"; } >"$tmp"
  fi
  chmod --reference="$f" "$tmp"
  mv "$tmp" "$f"
done < <(git ls-files -z -- '*.cpp' '*.hpp' '*.js' '*.in' '*.py' '*.sh' '*.cmake' '*.bash' 'CMakeLists.txt' \
           '*/CMakeLists.txt' '.ci/run')

if [ $check -eq 1 ]; then
  if [ ${#missing[@]} -gt 0 ]; then
    printf 'no SPDX-License-Identifier in %s\n' "${missing[@]}" >&2
    exit 1
  fi
  exit 0
fi
[ ${#missing[@]} -eq 0 ] || printf 'added SPDX-License-Identifier: MIT to %d files\n' "${#missing[@]}"
