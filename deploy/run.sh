#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then a short
# UBSRL training run on the circle scenario (100,000 env steps: 6 minutes on a Zen 5 core,
# 15 on a Zen 3 one) with its logs, evaluations and checkpoint in runs/quickstart-<time>/.
# Measured with seed 1: 28.2 / cost 0 on Zen 5 (40,000 steps: 40.5 / 211, unsafe), but
# 15.4 / 129.9, unsafe, on Zen 3: the CPU's kernels change the floating-point sums and so
# the run; 100k steps is short of where every seed is safe (README, learning results).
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
