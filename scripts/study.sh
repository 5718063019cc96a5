#!/usr/bin/env bash
# The paper's user study, simulated (docs/study.md): set up, build, then `hubot study run` —
# 20 simulated subjects, the paper's protocol, the tables, the statistics, the figures and the
# report beside the paper's figures. Extra arguments go to `hubot study run` (e.g. --seed 2,
# --design between, --subjects 40).
#   bash scripts/study.sh               # -> build/study/report.md
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
out=${HUBOT_STUDY_DIR:-build/study}
./build/bin/hubot study run -o "$out" --overwrite "$@"
echo "the report: $out/report.md"
