#!/usr/bin/env bash
# The test suite: set up (packages + build, idempotent), then every Catch2 test through
# ctest on all cores. Extra arguments go to ctest (e.g. -R sim_).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" --timeout 300 "$@"
