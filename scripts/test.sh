#!/usr/bin/env bash
# One command for a new user and for CI: set up, build, and pass every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"${HUBOT_JOBS:-2}" --timeout 600
