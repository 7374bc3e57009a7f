#!/usr/bin/env bash
# The README's first command: set up, build and run the demo alignment on the embedded twin.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export EPICS_CA_AUTO_ADDR_LIST=NO EPICS_CA_ADDR_LIST=127.0.0.1
exec "${BUILD_DIR:-build}/daemon/alignd" demo "$@"
