#!/usr/bin/env bash
# Instructions per sample through raw Fast DDS and through the Hubot runtime, counted by
# callgrind (repeatable on a noisy machine):
#  - one process: the publishing call, which includes the whole delivery to the callback;
#  - two processes: the subscriber process, from the transport's receive call on.
#   bash bench/instructions.sh [build-dir]
set -euo pipefail
build=${1:-build}
bench="$build/bin/hubot_latency_bench"
export HUBOT_COMPONENT_PATH="$build/bench/bench_components"
tmp=$(mktemp -d /tmp/hubot_callgrind.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
samples=2000
rounds=2
inclusive() {  # FILE PATTERN -> inclusive instructions of the first function matching
  grep -m1 "$2" <<<"$(callgrind_annotate --inclusive=yes "$1" 2>/dev/null)" | awk '{gsub(",","",$1); print $1}'
}

valgrind --tool=callgrind --callgrind-out-file="$tmp/one.out" \
  "$bench" --one-process --rounds $rounds --samples $samples >/dev/null 2>&1
n1=$(( rounds * (samples + 200) ))
raw1=$(inclusive "$tmp/one.out" 'raw_publish(')
hub1=$(inclusive "$tmp/one.out" 'CountingWriter::write(')

n2=$(( samples + 200 ))
valgrind --tool=callgrind --callgrind-out-file="$tmp/raw_sink.out" \
  "$bench" --role raw-sink --domain 77 --file "$tmp/raw.txt" --expect $n2 >/dev/null 2>&1 &
sleep 3
"$bench" --role raw-source --domain 77 --samples $samples >/dev/null 2>&1
wait
valgrind --tool=callgrind --callgrind-out-file="$tmp/hub_sink.out" \
  "$bench" --role runtime-sink --domain 78 --file "$tmp/hub.txt" --expect $n2 >/dev/null 2>&1 &
sleep 3
"$bench" --role runtime-source --domain 78 --samples $samples >/dev/null 2>&1
wait
raw2=$(inclusive "$tmp/raw_sink.out" 'ReceiverResource::OnDataReceived')
hub2=$(inclusive "$tmp/hub_sink.out" 'ReceiverResource::OnDataReceived')

awk -v r1="$raw1" -v h1="$hub1" -v n1="$n1" -v r2="$raw2" -v h2="$hub2" -v n2="$n2" 'BEGIN {
  printf "instructions per sample          raw Fast DDS   Hubot runtime   ratio\n";
  printf "one process (publish->callback)  %12.0f   %13.0f   %5.3f\n", r1/n1, h1/n1, h1/r1;
  printf "two processes (subscriber side)  %12.0f   %13.0f   %5.3f\n", r2/n2, h2/n2, h2/r2 }'
