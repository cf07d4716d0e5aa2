#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The campaign-figure table of docs/figures.md from a run's results.json: per sensor and model, the hold-out |B| RMS over
the simulated noise, the vector RMS over √3·noise, and the errors against the simulator's truth.

Usage: bench/runner/campaign_figures.py RUN_DIR/results.json"""
import json
import sys


def main():
    j = json.load(open(sys.argv[1]))
    print("| Sensor | model | \\|B\\| RMS / noise | vector RMS / (√3·noise) | scale error vs truth | offset error vs truth |")
    print("|---|---|---|---|---|---|")
    for sensor, o in j["sensors"].items():
        noise = o["sim_noise_uT"]
        for model in ("vector", "known_magnitude", "full", "diagonal"):
            sc, t = o["scores"][model], o["truth_errors"][model]
            print(f"| {sensor} | {model} | {sc['magnitude_rms_uT'] / noise:.3f} | "
                  f"{sc['vector_rms_uT'] / (3 ** 0.5 * noise):.3f} | {t['scale_error_ppm']:.0f} ppm | "
                  f"{t['offset_error_nT']:.1f} nT |")
        print(f"<!-- {sensor}: noise {noise:.5f} µT, cage {o['sim_cage_scale_error_ppm']:.0f} ppm / "
              f"{o['sim_cage_offset_error_nT']:.1f} nT -->")
    return 0


if __name__ == "__main__":
    sys.exit(main())
