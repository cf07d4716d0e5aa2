#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Every defect's test run against the code before its fix (issue 15, "a test that failed before its fix").
#
# For each row of the table (bench/safety/defects.tsv: id, defect, fix commit, test program, Catch case, revert
# patch, and optionally an address-space limit in KiB for a revert that would read until memory runs out) this takes a scratch git worktree of the current commit, copies in tests/ as they are in this checkout
# (so a strengthened test is tried before it is committed), applies only the fix's revert
# (bench/safety/reverts/ID.patch: the fix undone by hand in today's code, since the fix commits' parents
# cannot build today's tests), builds only the test program (and with it `harness` when it is a CLI program,
# test_<folder>_cli, which depends on the binary), runs only that case, and records its result; then the same
# case on the tree without the revert.
# A row passes when the case FAILS with the revert and PASSES without it.
#
# Usage: bench/safety/before_fix.sh [-k] [-o OUT] [ID...]
#   ID...   only these rows (default: every row)
#   -k      keep the scratch worktree (default: removed at the end; it is reused when it exists)
#   -o OUT  also write the results table to OUT (markdown rows)
# Environment: TABLE (default bench/safety/defects.tsv), WORKTREE (default /work/wt/demo-old-head), JOBS (2), CASE_TIMEOUT_S (600); TESTS_REV=COMMIT takes
# tests/ from that commit instead of this checkout (to show that a test before its strengthening could not fail).
# A case column starting with '[' is a Catch tag expression (the cases run in one process, as `test_x` alone
# runs them), otherwise one case's exact name. A program column `ctest:NAME` is a ctest test that is no Catch
# program (a Python script): its case column then lists the targets it needs built, and the row runs
# `ctest -R ^NAME$`, quoting the first line its output starts with FAIL.
# Exit status: 0 when every row failed before and passed after, 1 otherwise.
set -uo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
src="$(git -C "$here" rev-parse --show-toplevel)"
table="${TABLE:-$here/defects.tsv}"
worktree="${WORKTREE:-/work/wt/demo-old-head}"
jobs="${JOBS:-2}"
case_timeout="${CASE_TIMEOUT_S:-600}"
keep=0
out=""
while getopts "ko:" opt; do
  case "$opt" in
    k) keep=1 ;;
    o) out="$OPTARG" ;;
    *) sed -n '2,25p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
only=("$@")

export CCACHE_BASEDIR="${CCACHE_BASEDIR:-/work}"  # objects shared with the other checkouts

log() { printf '%s\n' "$*" >&2; }
esc() { printf '%s' "$1" | sed 's/|/\\|/g'; }  # a markdown table cell

# The scratch worktree at this checkout's commit, with this checkout's tests/.
if [[ ! -d "$worktree/.git" && ! -f "$worktree/.git" ]]; then
  git -C "$src" worktree add --detach "$worktree" HEAD >/dev/null || { log "cannot create $worktree"; exit 1; }
else
  git -C "$worktree" reset -q --hard && git -C "$worktree" checkout --detach -q "$(git -C "$src" rev-parse HEAD)" || exit 1
fi
cleanup() {
  if [[ $keep == 0 ]]; then git -C "$src" worktree remove --force "$worktree"; fi
}
trap cleanup EXIT

restore_tree() {
  git -C "$worktree" reset -q --hard && git -C "$worktree" clean -qfd -- . ':!build' >/dev/null
  if [[ -n ${TESTS_REV:-} ]]; then
    git -C "$worktree" checkout -q "$TESTS_REV" -- tests
  else
    # Only the files that differ, with a fresh time stamp: a copied file keeping an older one would not be rebuilt.
    (cd "$src/tests" && find . -type f) | while IFS= read -r f; do
      cmp -s "$src/tests/$f" "$worktree/tests/$f" || { mkdir -p "$(dirname "$worktree/tests/$f")" && cp "$src/tests/$f" "$worktree/tests/$f"; }
    done
  fi
}

build() {  # program... (a CLI program builds the harness first: tests/CMakeLists.txt)
  cmake --build "$worktree/build" -j"$jobs" --target "$@" >"$worktree/build/last_build.log" 2>&1
}

# The targets a row builds: its program, or for a ctest row the targets its case column lists.
targets_of() {  # program case
  # shellcheck disable=SC2086  # the case column's target names, split at blanks
  if [[ $1 == ctest:* ]]; then printf '%s\n' $2; else printf '%s\n' "$1"; fi
}

# Runs one ctest test; prints "PASS", or "FAIL <its first FAIL line>" on one line.
run_ctest() {  # name
  local output rc first
  output="$(timeout -s KILL "$case_timeout" ctest --test-dir "$worktree/build" -R "^$1\$" --output-on-failure 2>&1)"
  rc=$?
  if [[ $rc == 0 ]]; then
    if grep -q "No tests were found" <<<"$output"; then echo "FAIL no test $1"; else echo "PASS"; fi
    return
  fi
  first="$(grep -m1 -E '^FAIL' <<<"$output" | sed "s|$worktree/||g" | cut -c1-400)"
  echo "FAIL exit $rc: ${first:-$(grep -m1 -E 'Failed|Error' <<<"$output" | cut -c1-200)}"
}

# Runs one Catch case; prints "PASS", or "FAIL <what it printed>" on one line.
run_case() {  # program case [address-space limit in KiB]
  local bin dir spec output rc first
  bin="$worktree/build/bin/$1"
  [[ -x $bin ]] || { echo "FAIL no program $1"; return; }
  dir="${1#test_}"
  dir="$worktree/build/tests/${dir%_cli}"  # where ctest runs it: test_calib and test_calib_cli in tests/calib
  [[ -d $dir ]] || dir="$worktree/build"
  # Catch's test-spec syntax: ',' separates names, '[' opens a tag, '*' and '\' are special. A case column
  # that starts with '[' is a tag expression, taken as it is (several cases in one process).
  spec="$2"
  [[ $spec == \[* ]] || spec="$(printf '%s' "$2" | sed 's/[],[*\\]/\\&/g')"
  output="$(cd "$dir" && { [[ -z ${3:-} ]] || ulimit -v "$3"; } && timeout -s KILL "$case_timeout" "$bin" -r compact "$spec" 2>&1)"
  rc=$?
  if [[ $rc == 0 ]]; then
    if grep -q "No test cases matched" <<<"$output"; then echo "FAIL no case matched"; else echo "PASS"; fi
    return
  fi
  first="$(grep -m1 -E ': failed: |FAILED|fatal error' <<<"$output" | sed "s|$worktree/||g; s|\(\.\./\)*tests/|tests/|g" |
    cut -c1-400)"
  # What the harness said, when the case ran it and printed its stderr.
  said="$(grep -m1 -oE "harness[a-z ]*: (error|internal error|hardware failure)[^']*" <<<"$output" | cut -c1-200)"
  [[ -n $said ]] && first="$first [harness: ${said#*: }]"
  if ((rc > 128)); then
    echo "FAIL killed by signal $((rc - 128))${first:+: $first}"
  else
    echo "FAIL exit $rc: ${first:-$(tail -1 <<<"$output" | cut -c1-200)}"
  fi
}

mkdir -p "$worktree/build"
restore_tree
if [[ ! -f "$worktree/build/CMakeCache.txt" ]]; then
  cmake -S "$worktree" -B "$worktree/build" >"$worktree/build/configure.log" 2>&1 || { log "configure failed"; exit 1; }
fi

status=0
rows=()
while IFS=$'\t' read -r id defect fix program case patch limit; do
  [[ -z $id || $id == \#* || $id == id ]] && continue
  if ((${#only[@]})); then
    match=0
    for o in "${only[@]}"; do [[ $o == "$id" ]] && match=1; done
    ((match)) || continue
  fi
  rows+=("$id"$'\t'"$defect"$'\t'"$fix"$'\t'"$program"$'\t'"$case"$'\t'"$patch"$'\t'"${limit:-}")
done <"$table"

results=()
for row in "${rows[@]}"; do
  IFS=$'\t' read -r id defect fix program case patch limit <<<"$row"
  log "== $id ($fix): $program \"$case\""
  # Before: the fix reverted.
  restore_tree
  if ! git -C "$worktree" apply "$here/reverts/$patch.patch"; then
    before="REVERT DOES NOT APPLY"
  elif ! mapfile -t targets < <(targets_of "$program" "$case") || ! build "${targets[@]}"; then
    before="BUILD FAILED: $(grep -m1 -E 'error' "$worktree/build/last_build.log" | cut -c1-200)"
  elif [[ $program == ctest:* ]]; then
    before="$(run_ctest "${program#ctest:}")"
  else
    before="$(run_case "$program" "$case" "$limit")"
  fi
  # After: today's code.
  restore_tree
  mapfile -t targets < <(targets_of "$program" "$case")
  if ! build "${targets[@]}"; then
    after="BUILD FAILED"
  elif [[ $program == ctest:* ]]; then
    after="$(run_ctest "${program#ctest:}")"
  else
    after="$(run_case "$program" "$case" "$limit")"
  fi
  log "   before: $before"
  log "   after:  $after"
  ok="yes"
  [[ $before == FAIL* && $before != "FAIL no "* && $after == PASS ]] || { ok="NO"; status=1; }
  results+=("| $(esc "$defect") | $fix | $program \"$(esc "$case")\" | $(esc "${before#FAIL }") | $after |")
  printf '%s\t%s\t%s\t%s\n' "$id" "$ok" "$before" "$after"
done
restore_tree
if [[ -n $out ]]; then printf '%s\n' "${results[@]}" >"$out"; fi
exit $status
