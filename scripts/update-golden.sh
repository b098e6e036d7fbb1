#!/usr/bin/env bash
# Regenerates the golden files (tests/golden/): the text report and the JSON of every example, as
# `leverarm solve` writes them from the source folder. Review the diff before committing it:
# every change of output is a change of the program's contract with its users.
#   usage: scripts/update-golden.sh [LEVERARM]   (default: build/dev/apps/leverarm/leverarm)
set -euo pipefail
cd "$(dirname "$0")/.."
leverarm=${1:-build/dev/apps/leverarm/leverarm}
while read -r example; do
  name=$(echo "${example#examples/}" | sed 's|/|_|g; s|\.yaml$||')
  status=0
  "$leverarm" solve "$example" --json "tests/golden/$name.json" > "tests/golden/$name.txt" || status=$?
  echo "$status" > "tests/golden/$name.exit"
  echo "$example -> tests/golden/$name.{txt,json,exit} (exit $status)"
done < tests/golden/examples.txt
