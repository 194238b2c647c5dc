#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then UBSRL
# training on the circle scenario with deploy/configs/circle_ubsrl.pbtxt (its 300,000 env
# steps) through the distributed path: `ubsrl train` starts a learner and cores-1 actor
# processes on loopback (one on 2 cores). Measured on the 2-core Zen 5 machine, seed 1, quiet:
# 9.5 min, final evaluation 42.4 / cost 0.0 (docs/distributed.md, "Figures"; the one-process
# `--local` runs of seeds 1-3 took 17-25 min there under load). Logs, evaluations and
# checkpoints go to runs/quickstart-<time>/; the best safe evaluation is kept in best.pb
# (ubsrl eval --run DIR --best). Ctrl-C stops it with a checkpoint (exit 3; add --resume).
# Extra arguments go to `ubsrl train` (e.g. --seed 2, --steps 100000 for a short run, or
# --local for the one-process trainer).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
out="$here/runs/quickstart-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$here/runs"
"$here/build/bin/ubsrl" train --config "$here/deploy/configs/circle_ubsrl.pbtxt" \
  --seed 1 --out "$out" "$@"
echo "logs: $out/episodes.csv, $out/eval.csv; checkpoint: $out/checkpoint.pb"
echo "watch the policy: build/bin/ubsrl eval --run $out --episodes 3 --render $out/eval.svg"
