#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Real-time pacing benchmark: a 20-point campaign (realtime20.toml: 1 s settle + 1 s dwell each, 40 s asked
# for) against the simulator in wall-clock time, 3 runs. Prints, for each run, the campaign time (first command
# to last dwell's end, as harness run reports it) and the whole process's wall time (/usr/bin/time -v: start-up,
# the safe stop at the start and the ramp-down at the end included), each as a ratio to the 40 s asked for.
#   bench/runner/realtime.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for i in 1 2 3; do
  /usr/bin/time -v -o "$tmp/time$i" "$build/bin/harness" run "$here/realtime20.toml" --sim --realtime --quiet \
    --out "$tmp/run$i" > "$tmp/out$i"
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {split($2, t, ":"); print t[1] * 60 + t[2]}' "$tmp/time$i")
  campaign=$(sed -n 's/.*(\([0-9.]*\) s of campaign time for.*/\1/p' "$tmp/out$i")
  asked=$(sed -n 's/.* for \([0-9.]*\) s of settle + dwell asked for.*/\1/p' "$tmp/out$i")
  ratio() { awk -v w="$1" -v a="$asked" 'BEGIN { printf "%.4f", w / a }'; }
  echo "run $i: campaign $campaign s (ratio $(ratio "$campaign")), process $wall s (ratio $(ratio "$wall")) for $asked s asked"
done
