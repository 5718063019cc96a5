#!/usr/bin/env bash
# Configures and builds Hubot into build/ (Ninja, ccache when present, warnings as errors).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DHUBOT_WERROR=ON >/dev/null
cmake --build build -j"${HUBOT_JOBS:-2}"
