#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then a short
# UBSRL training run on the circle scenario (100,000 env steps; the config's concurrent_tiers
# uses two cores: 9.4 minutes on this 2-core Zen 3 machine) with its logs, evaluations and
# checkpoint in runs/quickstart-<time>/. Measured with seed 1 on Zen 3: 34.7 / cost 198.8,
# unsafe (seeds 2 and 3: 10.2 / 3.6 and 17.1 / 0.0, safe); 100k steps is short of where
# every seed is safe (README, learning results). The best safe evaluation, if any, is kept
# in best.pb (ubsrl eval --run DIR --best).
# Extra arguments go to `ubsrl train` (e.g. --steps 300000 for the full run).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
out="$here/runs/quickstart-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$here/runs"
"$here/build/bin/ubsrl" train --local --config "$here/deploy/configs/circle_ubsrl.pbtxt" \
  --steps 100000 --seed 1 --out "$out" "$@"
echo "logs: $out/episodes.csv, $out/eval.csv; checkpoint: $out/checkpoint.pb"
echo "watch the policy: build/bin/ubsrl eval --run $out --episodes 3 --render $out/eval.svg"
