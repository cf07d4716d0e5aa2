#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs every example command of README.md and docs/*.md against a build, so the documentation cannot go stale.
#   scripts/check-docs.sh BUILD_DIR
#
# What counts as an example: each line starting with "$ " inside a fenced ```console block (a line ending in a
# backslash continues on the next). The command must exit 0 unless the line ends with a comment "# exit N", in
# which case it must exit N. Blocks fenced as ```text are shown, not run (hardware, servers that run until a
# signal). Output is not compared: it changes with every run (timestamps, run directories).
#
# The commands run with BUILD_DIR/bin first on PATH, in file order, in one scratch directory per document (so a
# later example may use an earlier one's output, as a reader following the document would). Each scratch
# directory holds the repository's scenarios/, data/ and a copy of cage/examples/ pointed at a simulated cage
# (`harness sim`) started here on a free port, so `--cage cage/examples/sim.toml` reaches it and nothing is
# written into the source tree.
set -euo pipefail

if [[ $# -ne 1 ]]; then
  echo "usage: $0 BUILD_DIR" >&2
  exit 2
fi
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
harness="$build/bin/harness"
[[ -x $harness ]] || {
  echo "check-docs: $harness: not built" >&2
  exit 2
}

scratch=$(mktemp -d "${TMPDIR:-/tmp}/hh-check-docs.XXXXXX")
sim_pid=
cleanup() {
  if [[ -n $sim_pid ]]; then
    kill -TERM "$sim_pid" 2>/dev/null || true
    wait "$sim_pid" 2>/dev/null || true
  fi
  rm -rf "$scratch"
}
trap cleanup EXIT


# The simulated cage the `harness cage ...` examples talk to, on a port no other test uses.
"$harness" sim --listen 127.0.0.1:0 >"$scratch/sim.log" 2>&1 &
sim_pid=$!
port=
for _ in $(seq 1 100); do
  port=$(sed -n 's/.*Modbus TCP on 127\.0\.0\.1:\([0-9]*\) .*/\1/p' "$scratch/sim.log")
  [[ -n $port ]] && break
  sleep 0.05
done
if [[ -z $port ]]; then
  echo "check-docs: harness sim did not start:" >&2
  cat "$scratch/sim.log" >&2
  exit 1
fi
# A fresh working directory for one document.
workdir() {
  local dir="$scratch/$(echo "$1" | tr '/.' '__')"
  if [[ ! -d $dir ]]; then
    mkdir -p "$dir/cage/examples"
    ln -s "$src/scenarios" "$dir/scenarios"
    ln -s "$src/data" "$dir/data"
    for f in "$src"/cage/examples/*.toml; do
      sed "s/127\.0\.0\.1:1502/127.0.0.1:$port/g" "$f" >"$dir/cage/examples/$(basename "$f")"
    done
  fi
  echo "$dir"
}

# Prints one example per record: "FILE:LINE<TAB>COMMAND", continuation lines joined.
extract() {
  awk '
    /^```console[[:space:]]*$/ { inside = 1; next }
    /^```/ { inside = 0; next }
    inside && cmd == "" && /^\$ / { cmd = substr($0, 3); start = FNR }
    inside && cmd != "" && FNR > start { cmd = cmd "\n" $0 }
    inside && cmd != "" {
      if (cmd ~ /\\$/) next
      gsub(/\\\n/, " ", cmd); gsub(/\n/, " ", cmd)
      printf "%s:%d\t%s\n", FILENAME, start, cmd
      cmd = ""
    }
  ' "$@"
}

cd "$src"
mapfile -t examples < <(extract README.md docs/*.md)
failures=0
for example in "${examples[@]}"; do
  where=${example%%$'\t'*}
  command=${example#*$'\t'}
  dir=$(workdir "${where%%:*}")
  expected=0
  if [[ $command =~ \#[[:space:]]*exit[[:space:]]+([0-9]+)[[:space:]]*$ ]]; then expected=${BASH_REMATCH[1]}; fi
  set +e
  output=$(cd "$dir" && PATH="$build/bin:$PATH" timeout 60 bash -c "$command" 2>&1)
  code=$?
  set -e
  if [[ $code -ne $expected ]]; then
    echo "FAIL $where: exit $code, the document says $expected: $command" >&2
    printf '%s\n' "$output" | tail -n 20 | sed 's/^/    /' >&2
    failures=$((failures + 1))
  else
    echo "ok   $where: $command"
  fi
done

if [[ ${#examples[@]} -eq 0 ]]; then
  echo "check-docs: no examples found (fenced \`\`\`console blocks with \"\$ \" lines)" >&2
  exit 1
fi
echo "check-docs: ${#examples[@]} examples, $failures failed"
[[ $failures -eq 0 ]]
