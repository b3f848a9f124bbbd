#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds hullcap and runs `hullcap demo`:
# the simulated 16-camera studio end to end. Extra arguments go to `hullcap demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR=${HULLCAP_BUILD_DIR:-build}
exec "$BUILD_DIR/studio_app/hullcap" demo "$@"
