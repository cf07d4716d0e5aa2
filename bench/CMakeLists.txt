# SPDX-License-Identifier: MIT
# Google Benchmark programs, one per folder; built into build/bin as bench_<library>.
# bench/runner holds whole-process scripts (campaign figures, Monte Carlo), not a program.
foreach(folder calib scenarios cage sensors)
  add_subdirectory(${folder})
endforeach()
