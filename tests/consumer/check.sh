#!/usr/bin/env bash
# check.sh BUILD_DIR SOURCE_DIR WORK_DIR: installs BUILD_DIR into WORK_DIR/prefix, builds the
# consumer project (tests/consumer) against that prefix alone, and runs it on the seed paper's
# corrected example: it must print the GNSS lever arm the installed tool prints, and exit 1 as the
# tool does (the global test fails).
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src/tests/consumer" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
example=$src/examples/simav2022/corrected.yaml
status=0
"$work/build/consumer" "$example" > "$work/consumer.txt" || status=$?
[ "$status" -eq 1 ] || { echo "consumer exited $status, expected 1"; cat "$work/consumer.txt"; exit 1; }
status=0
"$work/prefix/bin/leverarm" solve "$example" -q --json "$work/result.json" || status=$?
[ "$status" -eq 1 ] || { echo "installed leverarm exited $status, expected 1"; exit 1; }
# The tool's JSON lever arm, at the consumer's four decimals.
expected=$(/usr/bin/python3 -c '
import json, sys
for name, s in json.load(open(sys.argv[1]))["sensors"].items():
    print(name, " ".join(f"{v:.4f}" for v in s["lever_arm"]))' "$work/result.json")
if [ "$(cat "$work/consumer.txt")" != "$expected" ]; then
  echo "consumer printed:"; cat "$work/consumer.txt"; echo "the installed tool's JSON gives:"; echo "$expected"
  exit 1
fi
echo "consumer: $(cat "$work/consumer.txt")"
