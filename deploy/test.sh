#!/usr/bin/env bash
# The test suite: set up (packages + build, idempotent), then every Catch2 test through
# ctest on all cores. Extra arguments go to ctest (e.g. -R sim_).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
# promtool (from Debian's prometheus package) checks the metrics endpoint in the tests. Only the
# binary is unpacked into build/tools: installing the package would start a Prometheus server.
if [ ! -x "$here/build/tools/usr/bin/promtool" ]; then
  tmp=$(mktemp -d)
  mkdir -p "$here/build/tools"
  (cd "$tmp" && { apt-get download -qq prometheus || { apt-get update -qq && apt-get download -qq prometheus; }; } &&
    dpkg-deb -x prometheus_*.deb "$here/build/tools")
  rm -rf "$tmp"
fi
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" --timeout 300 "$@" || exit
# Every Catch2 entry that passed ran exactly one test case: a name Catch reads otherwise (one
# starting with '-' is an option, and Catch prints its help and exits 0) would pass without
# running its case. The entries carry --warn NoTests (cmake/ubsrl_helpers.cmake).
log="$here/build/Testing/Temporary/LastTest.log"
unrun=$(awk '
  function check() { if (catch2 && passed && !one) print "  " name }
  /^[0-9]+\/[0-9]+ Testing: / { check(); name = substr($0, index($0, ": ") + 2)
                                  catch2 = 0; passed = 0; one = 0; next }
  /"--warn" "NoTests"/ { catch2 = 1 }
  /^Test Passed\./ { passed = 1 }
  / in 1 test case\)$/ { one = 1 }
  END { check() }' "$log")
if [ -n "$unrun" ]; then
  echo "test.sh: these ctest entries passed without running exactly one test case:" >&2
  echo "$unrun" >&2
  exit 1
fi
