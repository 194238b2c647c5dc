#!/usr/bin/env bash
# Benchmark: the paper's comparison tables on our scenarios, through `ubsrl compare`. Not a
# test: hours of training on 2 cores (docs/results/comparison.md gives the arithmetic).
#
#   deploy/bench/compare-tables.sh table2|table3|table3-extra
#
#   table2        circle, goal, button: ubsrl, simplified_ubsrl, td3_lag, sac_lag, ppo_lag, cpo
#                 (the paper's Table 2 compares UBSRL with Simplified-UBSRL on these tasks)
#   table3        formation_circle, coop_search, formation_nav: the above, cvpo and sac
#                 (the paper's Table 3: failure / risk / timeout rates against CPO and CVPO)
#   table3-extra  crowd_search and pursuit (the paper's Figs. 15-17), the same algorithms
#
# Configs: deploy/configs/SCENARIO_ALGO.pbtxt where one exists, else deploy/configs/SCENARIO.pbtxt
# (the multi-robot scenarios: one network size for every algorithm), else the built-in defaults.
# Budgets: each config's steps (the built-in 300,000 env steps where none is set); the
# on-policy ppo_lag and cpo get 10,000,000, OmniSafe's budget
# (they learn from each sample in one rollout's update only; at 2,000,000 PPO-Lag's multiplier
# had not caught up on circle). 3 seeds (UBSRL_BENCH_SEEDS=1 does seed 1 of every scenario
# first; the runs are the same either way), 50 held-out episodes from seed 1001. Two runs at
# a time (UBSRL_BENCH_JOBS, default 2: the off-policy baselines train on one thread, so two of
# them fill the two cores; a run's figures do not depend on it, its wall time does).
# Resumable: rerun the same command to continue (finished runs are not redone, an interrupted
# one resumes, with its replay stores: --checkpoint-replay, 0.3-0.7 GB of RUN/replay-*.bin per
# off-policy run at ~1-2 KB a row); Ctrl-C stops after a checkpoint. Runs go to
# runs/compare/TABLE; the small result files (results.md, results.csv, curves-*.svg) are copied to
# docs/results/TABLE/ after every invocation, finished or not, and so are the finished runs'
# own small files (config.pbtxt, eval.csv, episodes.csv, heldout.json, and the scripted
# evaluations) as docs/results/TABLE/runs.tar.xz: on a machine without runs/compare/TABLE (a
# new clone) they are unpacked first, and `ubsrl compare` counts those runs as done (archived,
# without their checkpoints), so a comparison carries on across machines. Runs that were
# still training when the machine went are lost and start again.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
ubsrl="$here/build/bin/ubsrl"
table="${1:-}"
base_algos="ubsrl,simplified_ubsrl,td3_lag,sac_lag,ppo_lag,cpo"
case "$table" in
  table2) scenarios="circle,goal,button"; algos="$base_algos" ;;
  table3) scenarios="formation_circle,coop_search,formation_nav"; algos="$base_algos,cvpo,sac" ;;
  table3-extra) scenarios="crowd_search,pursuit"; algos="$base_algos,cvpo,sac" ;;
  *) echo "usage: $0 table2|table3|table3-extra" >&2; exit 2 ;;
esac
[ -x "$ubsrl" ] || { echo "compare-tables: build first ($ubsrl is missing)" >&2; exit 2; }
# From the checkout's root with relative paths, so that the tables' "Reproduce" line is a
# command to run there.
cd "$here" || exit 1
out="${UBSRL_BENCH_RUNS:-runs/compare}/$table"
results="${UBSRL_BENCH_RESULTS:-docs/results}/$table"
mkdir -p "$out" "$results"
archive="$(cd "$results" && pwd)/runs.tar.xz"  # absolute: written from inside $out below
if [ ! -d "$out/runs" ] && [ -f "$archive" ]; then
  echo "compare-tables: restoring the finished runs of $archive into $out" >&2
  tar -xJf "$archive" -C "$out" || exit 1
fi
"$ubsrl" compare --scenarios "$scenarios" --algos "$algos" --seeds "${UBSRL_BENCH_SEEDS:-3}" \
  --jobs "${UBSRL_BENCH_JOBS:-2}" --budget ppo_lag=10000000 --budget cpo=10000000 \
  --config-dir deploy/configs --checkpoint-replay --out "$out" --eval-episodes 50 --eval-seed 1001
code=$?
for f in "$out"/results.md "$out"/results.csv "$out"/curves-*.svg; do
  [ -f "$f" ] && cp "$f" "$results/"
done
# The finished runs (those with a held-out evaluation): their small files, no checkpoints.
(
  cd "$out" || exit 1
  files=()
  for h in runs/*/*/*/heldout.json; do
    [ -f "$h" ] || continue
    d=$(dirname "$h")
    for f in config.pbtxt eval.csv episodes.csv heldout.json; do
      [ -f "$d/$f" ] && files+=("$d/$f")
    done
  done
  for f in scripted/*.json; do [ -f "$f" ] && files+=("$f"); done
  if [ ${#files[@]} -gt 0 ]; then
    tar -cJf "$archive.tmp" --sort=name --owner=0 --group=0 --mtime=@0 "${files[@]}" &&
      mv "$archive.tmp" "$archive"
  fi
)
echo "compare-tables: $table exited $code; tables in $results" >&2
exit $code
