#!/usr/bin/env bash
# One command for a new user and for CI: set up, build, pass every test, then the sanitizer
# runs (ThreadSanitizer, AddressSanitizer + UndefinedBehaviorSanitizer: scripts/sanitize.sh).
# HUBOT_SANITIZERS=0 leaves the sanitizer runs out (and says so).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"${HUBOT_JOBS:-2}" --timeout 600
if [ "${HUBOT_SANITIZERS:-1}" = 0 ]; then
  echo "test: the sanitizer runs are left out (HUBOT_SANITIZERS=0)"
else
  bash scripts/sanitize.sh
fi
