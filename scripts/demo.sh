#!/usr/bin/env bash
# One command for a new user: set up, build, and run the main job (the simulated graph).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/bin/hubot graph check launch_configs/demo_motion.yaml
./build/bin/hubot launch launch_configs/demo_motion.yaml "$@"
