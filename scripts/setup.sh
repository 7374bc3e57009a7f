#!/usr/bin/env bash
# Installs every Debian 12 package that alignd's build, tests, benchmarks and demo need.
# Idempotent and non-interactive; runs `apt-get update` only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libnlopt-dev libnlopt-cxx-dev libspdlog-dev libfmt-dev libyaml-cpp-dev catch2
  nlohmann-json3-dev
  libca-dev libcom-dev
  libsqlite3-dev libpng-dev libtiff-dev zlib1g-dev
  clang libclang-rt-14-dev
  python3 python3-pyepics python3-sklearn python3-numpy
  systemd file dpkg-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages: ${missing[*]}; run this script as root" >&2
  exit 1
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
