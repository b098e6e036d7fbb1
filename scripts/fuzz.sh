#!/usr/bin/env bash
# Builds the libFuzzer targets and runs each for SECONDS (default 60), seeded with the examples,
# tests/regress/ (deep and aliased YAML among them) and fuzz/seeds/ (wide: a 150-entry flow mapping
# on one line and rows with every key; long: 40 stations, a 30 000-character title), at most 1 GB
# and 10 s per input (the reader's bounds, docs/format.md "Limits"). A finding is left in
# build/fuzz/findings/: reproduce it with `leverarm solve FILE`, fix it, and add it to
# tests/regress/ as YYYY-MM-DD-what.exitN.yaml (N: the exit code it must give).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake --preset fuzz > /dev/null && cmake --build --preset fuzz
mkdir -p build/fuzz/corpus/project build/fuzz/corpus/raw build/fuzz/findings
# Two thirds of the time to the project reader and the whole job, a third to the raw readers.
project_seconds=$(( seconds * 2 / 3 )); raw_seconds=$(( seconds - project_seconds ))
build/fuzz/fuzz/project_reader_fuzz -max_total_time="$project_seconds" -timeout=10 -rss_limit_mb=1024 \
  -max_len=65536 -print_final_stats=1 -dict=fuzz/project.dict -artifact_prefix=build/fuzz/findings/ \
  build/fuzz/corpus/project examples examples/simav2022 tests/regress fuzz/seeds
build/fuzz/fuzz/raw_import_fuzz -max_total_time="$raw_seconds" -timeout=10 -rss_limit_mb=1024 \
  -max_len=65536 -print_final_stats=1 -artifact_prefix=build/fuzz/findings/ \
  build/fuzz/corpus/raw examples/import examples/antennas tests/data/antex tests/data/raw
