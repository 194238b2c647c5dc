#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then a short
# UBSRL training run on the circle scenario (100,000 env steps, about six minutes on one
# core) with its logs, evaluations and checkpoint in runs/quickstart-<time>/. (40,000 steps
# of this config, measured with seed 1, ended unsafe: 40.5 / cost 211; 100,000: 28.2 / 0.)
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
