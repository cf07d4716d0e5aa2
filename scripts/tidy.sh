#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# clang-tidy with the checks of .clang-tidy, CI's stage (.ci/run): the C++ files changed since the merge base
# with main (on main itself: those of the last commit, a merge's whole branch), or the files given, or with
# TIDY_ALL=1 every translation unit of the build. A changed header is checked through the source file of its
# name, else through one source file that includes it. Any finding fails (WarningsAsErrors in .clang-tidy).
#   scripts/tidy.sh [FILE...]
#   BUILD_DIR=DIR: the tree whose compile_commands.json is used (default build, scripts/test.sh's)
#   TIDY_BASE=REV: compare against REV instead of the merge base with main
#   TIDY_JOBS=N: files checked at a time (default 2, the CI machine's cores)
#   TIDY_CHECKS=GLOBS: checks added to .clang-tidy's (e.g. 'clang-diagnostic-*': clang's own warnings for the
#     project's flags, what the ASan tree's clang build would say)
# Prints the files checked, the findings, and the wall and CPU seconds it took.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
db="$build/compile_commands.json"
[ -f "$db" ] || { echo "tidy: no $db: configure a tree first (scripts/test.sh, or cmake --preset release)" >&2; exit 2; }
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy is not installed (scripts/deps.sh)" >&2; exit 2; }

# Every translation unit of the build, relative to the checkout (the generated sources of the build tree left out).
mapfile -t units < <(python3 -c '
import json, os, sys
root = os.getcwd()
seen = set()
for e in json.load(open(sys.argv[1])):
    f = os.path.relpath(os.path.join(e["directory"], e["file"]), root)
    if not f.startswith("..") and not f.startswith(sys.argv[2] + "/") and f not in seen:
        seen.add(f)
        print(f)
' "$db" "$build")

if [ $# -gt 0 ]; then
  changed=("$@")
elif [ -n "${TIDY_ALL:-}" ]; then
  changed=("${units[@]}")
else
  if [ -n "${TIDY_BASE:-}" ]; then
    base=$TIDY_BASE
  else
    base=""
    for main in main origin/main; do
      if git rev-parse -q --verify "$main^{commit}" >/dev/null; then base=$(git merge-base HEAD "$main"); break; fi
    done
    [ -n "$base" ] || { echo "tidy: no main to compare with: give TIDY_BASE=REV, files, or TIDY_ALL=1" >&2; exit 2; }
    [ "$base" != "$(git rev-parse HEAD)" ] || base="HEAD^"
  fi
  mapfile -t changed < <(git diff --name-only --diff-filter=ACMR "$base" -- '*.cpp' '*.hpp')
  echo "tidy: files changed since $(git rev-parse --short "$base"): ${#changed[@]}" >&2
fi

declare -A in_build=()
for u in "${units[@]}"; do in_build[$u]=1; done
declare -A chosen=()
for f in "${changed[@]}"; do
  f=${f#./}
  if [[ $f == *.cpp ]]; then
    if [ -n "${in_build[$f]:-}" ]; then chosen[$f]=1; else echo "tidy: $f is not compiled in $build (left out)" >&2; fi
    continue
  fi
  [ -f "$f" ] || continue
  # A header: the source file of its name, else the first one of the build that includes it.
  if [ -n "${in_build[${f%.hpp}.cpp]:-}" ]; then
    chosen[${f%.hpp}.cpp]=1
    continue
  fi
  including=""
  for u in "${units[@]}"; do
    if grep -qE "#include \"($f|$(basename "$f"))\"" "$u"; then including=$u; break; fi
  done
  if [ -n "$including" ]; then chosen[$including]=1; else echo "tidy: no source file of $build includes $f (left out)" >&2; fi
done

[ ${#chosen[@]} -gt 0 ] || { echo "tidy: nothing to check" >&2; exit 0; }
echo "tidy: checking ${#chosen[@]} files with $(clang-tidy --version | grep -o 'version [0-9.]*')" >&2
start=$SECONDS
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
status=0
# clang-tidy counts the warnings it suppressed in system headers ("N warnings generated."): noise, dropped.
one() {
  clang-tidy -p "$1" --quiet ${TIDY_CHECKS:+--checks="$TIDY_CHECKS"} "$2" 2>&1 | grep -v '^[0-9]* warnings\? generated\.$'
  return "${PIPESTATUS[0]}"
}
export -f one
export TIDY_CHECKS
printf '%s\n' "${!chosen[@]}" | sort | xargs -r -P "${TIDY_JOBS:-2}" -I{} bash -c 'one "$0" "$1"' "$build" {} ||
  status=$?
times >"$times_file"
cpu=$(awk 'END { split($1, u, /[ms]/); split($2, s, /[ms]/); printf "%d", u[1]*60 + u[2] + s[1]*60 + s[2] }' "$times_file")
echo "tidy: ${#chosen[@]} files in $((SECONDS - start)) s wall, ${cpu} s CPU" >&2
[ "$status" -eq 0 ] || { echo "tidy: findings above (fix them; a NOLINT needs a comment saying why)" >&2; exit 1; }
