#!/usr/bin/env bash
# Instructions per sample (publish -> callback, one process) through raw Fast DDS and
# through the Hubot runtime, counted by callgrind: repeatable on a noisy machine.
#   bash bench/instructions.sh [build-dir]
set -euo pipefail
build=${1:-build}
out=$(mktemp /tmp/hubot_callgrind.XXXXXX)
samples=2000
rounds=2
valgrind --tool=callgrind --callgrind-out-file="$out" \
  "$build/bin/hubot_latency_bench" --one-process --rounds $rounds --samples $samples >/dev/null 2>&1
writes=$(( rounds * (samples + 200) ))
annotate=$(callgrind_annotate --inclusive=yes "$out" 2>/dev/null)
raw=$(grep -m1 'raw_publish(' <<<"$annotate" | awk '{gsub(",","",$1); print $1}')
hubot=$(grep -m1 'CountingWriter::write(' <<<"$annotate" | awk '{gsub(",","",$1); print $1}')
rm -f "$out"
awk -v r="$raw" -v h="$hubot" -v n="$writes" 'BEGIN {
  printf "instructions per sample, publish -> callback, one process (%d samples each)\n", n;
  printf "  raw Fast DDS   %8.0f\n  Hubot runtime  %8.0f\n  ratio          %8.3f\n", r/n, h/n, h/r }'
