#!/usr/bin/env bash
# The sanitizer runs of scripts/test.sh, each in a build folder of its own:
#   ThreadSanitizer over the runtime's tests, the real-time components' tests and the lock-free
#   hand-over (labels runtime, realtime, threads); AddressSanitizer + UndefinedBehaviorSanitizer
#   over the unit tests of the message types, the pure libraries, the executor's core and the
#   hand-over (labels unit, threads). A report fails the test that made it.
# Fast DDS itself is not built with the sanitizers (Debian's library); the only reports
# suppressed are the ones inside it, each named in scripts/sanitizers/tsan.supp.
# Usage: scripts/sanitize.sh [thread|address]   (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${HUBOT_JOBS:-2}
which=${1:-both}

tsan_tests=(mailbox_test triple_buffer_test realtime_guard_test executor_test graph_test loop_log_test plugin_test runtime_test harness_test local_bus_test dataflow_test mcap_test
            arbiter_component_test raven_bridge_component_test sim_raven_component_test haptic_renderer_component_test
            live_server_test haptic_renderer_openhaptics_test)
asan_tests=(mailbox_test triple_buffer_test realtime_guard_test output_folder_test rig_file_test executor_test idl_test cdr_test mcap_test guidance_test progress_test arbiter_progress_forward_test modes_test teleop_test arbiter_test arbiter_progress_test haptic_guide_test
            learning_test hmm_test task_model_test itp_test sim_test bridge_test vision_test keystore_test statistics_test operator_test
            live_protocol_test haptic_renderer_openhaptics_test haptic_renderer_sim_touch_test sim_touch_test crc32_test pedal_board_test process_alarms_test arbiter_events_test)

configure() {
  cmake -S . -B "$1" -G Ninja -DHUBOT_WERROR=ON -DHUBOT_BUILD_BENCHMARKS=OFF -DHUBOT_SANITIZE="$2" >/dev/null
}

# Under ThreadSanitizer everything runs 5 to 15 times slower. These tests assert wall-clock
# timing (a sample count per second, one link loss in a second, every keep-alive of the first
# 300 ms) that such a build cannot keep; they run in the normal build, and are left out here.
tsan_timing_bound='WallClock.TwoComponentsExchangeSamples|RavenLink.ABridgeAloneSendsKeepAlivesAtOneKilohertzAndHoldsStill|RavenLink.LinkLossTurnsTheStateInvalidWithinTheTimeoutAndARestartResumesCleanly'

if [ "$which" = both ] || [ "$which" = thread ]; then
  echo "== ThreadSanitizer: the runtime's and the real-time components' tests"
  configure build-tsan thread
  cmake --build build-tsan -j"$jobs" --target "${tsan_tests[@]}"
  TSAN_OPTIONS="suppressions=$PWD/scripts/sanitizers/tsan.supp halt_on_error=1 second_deadlock_stack=1 history_size=4" \
    ctest --test-dir build-tsan -L 'runtime|realtime|threads' -E "$tsan_timing_bound" --output-on-failure -j"$jobs" --timeout 900
fi

if [ "$which" = both ] || [ "$which" = address ]; then
  echo "== AddressSanitizer + UndefinedBehaviorSanitizer: the unit tests"
  configure build-asan address,undefined
  cmake --build build-asan -j"$jobs" --target "${asan_tests[@]}"
  ASAN_OPTIONS="detect_leaks=1 strict_string_checks=1 check_initialization_order=1" \
  UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1" \
    ctest --test-dir build-asan -L 'unit|threads' --output-on-failure -j"$jobs" --timeout 900
fi
