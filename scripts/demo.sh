#!/usr/bin/env bash
# The main job: set up, build, then the simulated Hubot rig — learn a peg-transfer model from
# generated demonstrations, run trials fully manual and with Hubot (the same simulated surgeon,
# the same seeds), and print per trial the completion time, master and robot path lengths,
# operation efficiency and the mode timeline. Extra arguments go to every `hubot launch`
# (e.g. CLOCK=wall bash scripts/demo.sh for real time).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${HUBOT_DEMO_DIR:-build/demo}
seeds=${HUBOT_DEMO_SEEDS:-"100 101"}
# The work folder is replaced only when this script made it (its marker names the script), and
# never when it is /, a home folder, or the source tree or a folder holding it: checked before
# anything is set up or built.
marker="$work/.hubot-output"
source_tree=$(pwd -P)
if [ -d "$work" ] && [ -n "$(ls -A "$work")" ]; then
  real=$(realpath "$work")
  case "$source_tree/" in "$real"/*) holds_source=yes ;; *) holds_source=no ;; esac
  if [ "$real" = / ] || [ "$real" = "$(realpath ~)" ] || [ "$holds_source" = yes ] ||
    [ "$(cat "$marker" 2>/dev/null)" != scripts/demo.sh ]; then
    echo "demo: $work holds files this script did not make (no $marker naming scripts/demo.sh);" \
      "move them, or give HUBOT_DEMO_DIR a new folder" >&2
    exit 2
  fi
fi
bash scripts/setup.sh
bash scripts/build.sh
hubot=./build/bin/hubot
# One this script made (checked above); a removal that fails stops the demo (set -e).
if [ -f "$marker" ]; then rm -rf -- "$work" || { echo "demo: cannot remove $work" >&2; exit 2; }; fi
mkdir -p "$work"
echo scripts/demo.sh > "$marker"
echo "== learning: 6 generated demonstrations"
$hubot demo generate --count 6 --seed 1 -o "$work/demos" >/dev/null
$hubot learn "$work"/demos/*.csv -o "$work/task.yaml"
$hubot graph check launch_configs/sim_peg_transfer.yaml --arg model="$work/task.yaml" >/dev/null
reports=()
for seed in $seeds; do
  for mode in manual hubot; do
    on=false
    [ "$mode" = hubot ] && on=true
    echo "== trial: seed $seed, $mode"
    $hubot launch launch_configs/sim_peg_transfer.yaml --arg model="$work/task.yaml" --arg hubot=$on \
      --arg seed="$seed" --arg report="$work/$mode-$seed.yaml" --arg record="$work/$mode-$seed.mcap" "$@" \
      > "$work/$mode-$seed.log" 2>&1 || { tail -20 "$work/$mode-$seed.log"; exit 1; }
    grep -E "launch summary:" "$work/$mode-$seed.log"
    reports+=("$work/$mode-$seed.yaml")
  done
done
echo
$hubot trial compare "${reports[@]}"
