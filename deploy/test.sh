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
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" --timeout 300 "$@"
