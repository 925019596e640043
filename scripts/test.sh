#!/usr/bin/env bash
# Runs every test: set-up and build if needed, then ctest (GoogleTest on the pure law, pytest on YADE scenes).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
bash scripts/setup.sh
ctest --test-dir "$BUILD" --output-on-failure -V "$@" 2>&1 | grep -vE '^(UpdateCTestConfiguration|Parse Config|Constructing|Checking test|Updating test|Test project|test [0-9]+$)'
exit "${PIPESTATUS[0]}"
