#!/usr/bin/env bash
# The distributed server's end-to-end and concurrency tests, and `ubsrl compare --jobs` (runs
# trained on several threads), under ThreadSanitizer: a second build tree (build-tsan/) of
# only the learner, actor and tool targets and those tests, so it stays a few minutes on 2
# cores. Run after deploy/test.sh (which installs the packages).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${UBSRL_TSAN_BUILD_DIR:-$here/build-tsan}"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUBSRL_SANITIZE=thread \
    -DUBSRL_BUILD_BENCHMARKS=OFF >/dev/null
fi
targets=(ubsrl ubsrl-learner ubsrl-actor learner_e2e_test concurrency_bounded_mpsc_queue_test
         concurrency_snapshot_cell_test tool_compare_test)
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
# halt_on_error: a reported race fails the test.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$here/deploy/tsan.supp ${TSAN_OPTIONS:-}"
ctest --test-dir "$build" --output-on-failure --timeout 600 \
  -R '^(learner e2e|BoundedMpscQueue|SnapshotCell|compare --jobs)'
