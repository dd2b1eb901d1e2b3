#!/usr/bin/env bash
# Does all set-up (packages, build) and runs every test suite.
# Usage: scripts/test.sh [ctest arguments...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${HXDEM_BUILD_DIR:-$here/build}
"$here/scripts/setup.sh" "$build"
cd "$build"
ctest --output-on-failure --timeout 600 -j 2 "$@"
