#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fails on a vocabulary word compared as a string outside vocabulary/: the words of every enum in vocabulary/
# (calibration models, sensor kinds, axes, severities, regulation and protection, check names, verdicts, roles,
# step kinds, run mode and status) travel as enums and are compared as enums (docs/architecture.md, "No strings
# between layers"); their text is parsed once, by vocabulary/'s parse_* functions. Also fails on a run_meta key
# spelled by hand where store/vocabulary.hpp's meta_key constant should be.
#   scripts/check-vocabulary.sh [--list] [ROOT]   ROOT: the source tree (default: this one); --list: every hit,
#                                                 and their count, exit 0
# A line whose word only looks like one (the parity "none" of a Modbus endpoint, the "sim" head of a connection
# spec) says so with a comment containing "not-vocabulary".
set -euo pipefail
list=0
if [[ ${1:-} == --list ]]; then
  list=1
  shift
fi
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"

# The words: every text of a WordTable in vocabulary/*.cpp ({Enum::value, "text"}); before vocabulary/ existed
# (a tree from before it), the texts of store/vocabulary.cpp's tables and the model names.
words=$( (grep -ohE '::[a-z_A-Z0-9]+, "[^"]+"\}' vocabulary/*.cpp store/vocabulary.cpp 2>/dev/null || true) | sed -E 's/.*"([^"]+)"\}/\1/')
if [[ ! -d vocabulary ]]; then  # the vocabularies that had no table yet
  words+=$'\n'$(printf '%s\n' auto rm3100 mmc5983 x y z info warning error unknown CV CC none OVP OCP OPP OTP SCP other \
    sim lab magnitude_rms_uT magnitude_p95_uT vector_rms_uT vector_p95_uT angle_rms_deg coverage_min drift_max_uT \
    orbit_rms_uT vector_U95_uT linearity_max_deviation_uT zero_field_offset_uT clean_fit_samples \
    clean_holdout_samples clean_share cage_consistency no_thresholds)
fi
alternation=$(printf '%s\n' "$words" | grep . | sort -u | paste -sd'|')
# run_meta keys: the constants of store/vocabulary.hpp.
keys=$(grep -ohE 'inline constexpr std::string_view [a-z_A-Z0-9]+ = "[^"]+"' store/vocabulary.hpp | sed -E 's/.*"([^"]+)"/\1/' | paste -sd'|')

folders=$(ls -d */ | tr -d / | grep -vxE 'vocabulary|tests|bench|fuzz|build.*|docs|data|packaging|scripts|cmake')
compare="(==|!=)[[:space:]]*\"($alternation)\"|\"($alternation)\"[[:space:]]*(==|!=)"
meta="(set_meta|meta|meta_value)\(\"($keys)\""
# shellcheck disable=SC2086
hits=$(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.in' "$compare|$meta" $folders | grep -v 'not-vocabulary' || true)
count=$(printf '%s' "$hits" | grep -c . || true)
if [[ $list == 1 ]]; then
  [[ -n $hits ]] && printf '%s\n' "$hits"
  echo "$count vocabulary words compared as strings or run_meta keys spelled by hand"
  exit 0
fi
if [[ -n $hits ]]; then
  printf '%s\n' "$hits" >&2
  echo "check-vocabulary: $count line(s) compare a vocabulary word as a string or spell a run_meta key by hand:" \
    "compare the enums of vocabulary/ (parse the text once, with its parse_*), name the key by its" \
    "store::meta_key constant" >&2
  exit 1
fi
echo "check-vocabulary: no vocabulary word compared as a string, no run_meta key spelled by hand"
