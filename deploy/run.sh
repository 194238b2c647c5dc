#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then UBSRL
# training on the circle scenario with deploy/configs/circle_ubsrl.pbtxt (its 300,000 env
# steps; concurrent_tiers uses both cores: 21 to 28 minutes on this 2-core Zen 3 machine), with
# its logs, evaluations and checkpoints in runs/quickstart-<time>/. Measured with seed 1
# on Zen 3: final evaluation 32.9 / cost 0.0 with a lap in every episode (other seeds, and
# why the run is not shorter: README, learning results). The best safe evaluation is kept in
# best.pb (ubsrl eval --run DIR --best).
# Extra arguments go to `ubsrl train` (e.g. --seed 2, or --steps 100000 for a short run).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
out="$here/runs/quickstart-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$here/runs"
"$here/build/bin/ubsrl" train --local --config "$here/deploy/configs/circle_ubsrl.pbtxt" \
  --seed 1 --out "$out" "$@"
echo "logs: $out/episodes.csv, $out/eval.csv; checkpoint: $out/checkpoint.pb"
echo "watch the policy: build/bin/ubsrl eval --run $out --episodes 3 --render $out/eval.svg"
