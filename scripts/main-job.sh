#!/usr/bin/env bash
# The README's main-job command: install what is missing, build, and run the most complete end-to-end job
# the harness has. (Until the campaign runner lands: a synthetic magnetometer dataset, calibrated.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build >/dev/null
cmake --build build -j2 --target harness
out=out/main-job
mkdir -p "$out"
/usr/bin/python3 - "$out/samples.csv" <<'PY'
import sys
import numpy as np
rng = np.random.default_rng(2019)
d = rng.normal(size=(2000, 3)); d /= np.linalg.norm(d, axis=1)[:, None]
K, b = np.diag([1.1, 1.5, 0.8]), np.array([1.2, -0.9, 1.4])   # the seed slide's soft and hard iron
raw = (K @ (50.0 * d).T).T + b + rng.normal(scale=0.015, size=d.shape)
np.savetxt(sys.argv[1], raw, delimiter=",", header="x,y,z", comments="", fmt="%.6f")
PY
build/bin/harness calibrate "$out/samples.csv" --model auto --field-magnitude 50 --noise-sigma 0.015
build/bin/harness calibrate "$out/samples.csv" --model auto --field-magnitude 50 --noise-sigma 0.015 --json \
  > "$out/calibration.json"
echo "calibration written to $out/calibration.json"
