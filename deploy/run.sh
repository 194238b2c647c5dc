#!/usr/bin/env bash
# The main job on built-in defaults: set up (packages + build, idempotent), then run the
# simulation demo: 10 episodes of the 3-robot formation_circle scenario under the scripted
# controller and under random actions, with pictures in runs/.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
mkdir -p "$here/runs"
for policy in scripted random; do
  "$here/build/bin/ubsrl" sim --scenario formation_circle --policy "$policy" --episodes 10 \
    --seed 1 --render "$here/runs/formation_circle_$policy.svg" "$@"
done
