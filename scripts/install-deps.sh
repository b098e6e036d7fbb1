#!/usr/bin/env bash
# Installs the Debian packages leverarm needs, if any is missing. Safe to run again.
set -euo pipefail
packages=(cmake ninja-build g++ libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
          libboost-math-dev libgtest-dev libbenchmark-dev libopenblas-dev liblapacke-dev rapidjson-dev libyaml-dev libtinyxml2-dev libssl-dev
          python3 chromium
          clang libclang-rt-14-dev clang-tidy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
