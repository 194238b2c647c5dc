#!/usr/bin/env bash
# Benchmark: does the distributed path learn as the one-process trainer does? Trains the circle
# config (deploy/configs/circle_ubsrl.pbtxt, 300,000 env steps) with `ubsrl train --local` and
# with `ubsrl train --actors 1` (a learner and one actor process on loopback), for each seed,
# the two modes one after the other so that both see the same machine. Not a test: about
# 25 minutes per run on 2 cores.
#
#   deploy/bench/same-learning.sh [SEED ...]      (default: 1 2 3)
#
# A repeat of one mode: UBSRL_BENCH_MODES=distributed UBSRL_BENCH_TAG=-run2 (rows and run folders
# named distributed-run2; the distributed path is not reproducible from the seed, since acting
# and updating interleave by timing). The distributed-window rows were written with
# UBSRL_BENCH_MODES=distributed UBSRL_BENCH_TAG=-window after `ubsrl train` got its small
# actor-lead window; distributed-snap1 with UBSRL_BENCH_TAG=-snap1
# UBSRL_BENCH_ARGS="--snapshot-every 1"; distributed-lockstep with UBSRL_BENCH_TAG=-lockstep
# UBSRL_BENCH_ARGS="--lockstep" (a lockstep run cannot --resume: rerun it from the start).
#
# Resumable: a finished run is skipped; a run stopped part way (Ctrl-C, the end of a session)
# continues with --resume, and its wall time adds up over the pieces. Each finished run
# appends one row to docs/results/same-learning.csv: the final evaluation (return, cost,
# success, risk), the run's wall time, the mean 1-minute load average while it ran (another
# job on the machine shows there) and the CPU. Runs go to runs/same-learning/MODE-sSEED.
# docs/results/same-learning.md is rewritten from the CSV after each run, and the run's eval.csv
# is copied to docs/results/same-learning/MODE-sSEED.eval.csv.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
ubsrl="$here/build/bin/ubsrl"
# Another config for an experiment (with a UBSRL_BENCH_TAG to name its rows), e.g.
# docs/results/same-learning/circle_ubsrl_ckpt50k.pbtxt.
config="${UBSRL_BENCH_CONFIG:-$here/deploy/configs/circle_ubsrl.pbtxt}"
runs="${UBSRL_BENCH_RUNS:-$here/runs/same-learning}"
results="${UBSRL_BENCH_RESULTS:-$here/docs/results}"
csv="$results/same-learning.csv"
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3)
[ -x "$ubsrl" ] || { echo "same-learning: build first ($ubsrl is missing)" >&2; exit 2; }
mkdir -p "$runs" "$results"
# The model name, and the family, which tells Zen 3 (25) from Zen 5 (26) where the name does not.
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1 | tr ',' ' ') family $(sed -n 's/^cpu family[[:space:]]*: //p' /proc/cpuinfo | head -1)"
cores=$(nproc)
header="mode,seed,env_steps,final_return,final_cost,success_rate,risk_rate,wall_seconds,mean_load,cpu,cores"
[ -s "$csv" ] || echo "$header" > "$csv"

# The last row of eval.csv as "step return cost success risk".
final_eval() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
           { last = $col["step"] " " $col["mean_return"] " " $col["mean_cost"] " " \
                    $col["success_rate"] " " $col["risk_rate"] }
           END { print last }' "$1/eval.csv"
}

write_table() {
  {
    echo "# Same learning, one process and distributed"
    echo
    echo "Written by \`deploy/bench/same-learning.sh\` from [same-learning.csv](same-learning.csv):"
    echo "the circle config (\`deploy/configs/circle_ubsrl.pbtxt\`, 300,000 env steps) trained"
    echo "with \`ubsrl train --local\` and with \`ubsrl train --actors 1\`; the final"
    echo "deterministic evaluation (10 episodes) of each run. Load is the mean 1-minute load"
    echo "average while the run went (2.0 or more on 2 cores means another job shared them)."
    echo
    echo "Modes: \`local\` is \`ubsrl train --local\` (reproducible from the seed); \`distributed\`"
    echo "and its repeat \`distributed-run2\` ran before 2026-12-22 with the standalone binaries'"
    echo "actor-lead window (up to ~20,000 env steps ahead of the learner); \`distributed-window\`"
    echo "with the small window \`ubsrl train\` passes since then (about 290 env steps,"
    echo "[distributed.md](../distributed.md#the-learner-and-the-actors)); \`distributed-snap1\` that"
    echo "window and a parameter snapshot after every update round (\`--snapshot-every 1\`, not 20);"
    echo "\`distributed-lockstep\` \`ubsrl train --lockstep\`: the actor waits for the snapshot of every"
    echo "update, so the run is the \`--local\` one, update for update (its rows must equal the"
    echo "local rows of the same seed)."
    echo "A free-running distributed run (every mode but lockstep) is not reproducible from its seed:"
    echo "acting and updating interleave by timing."
    echo
    echo "| mode | seed | final return | final cost | success | wall time | mean load | CPU |"
    echo "|---|---:|---:|---:|---:|---:|---:|---|"
    awk -F, 'NR > 1 { printf "| %s | %s | %.1f | %.1f | %.1f | %.1f min | %.2f | %s (%s cores) |\n",
                      $1, $2, $4, $5, $6, $8 / 60, $9, $10, $11 }' "$csv"
  } > "$results/same-learning.md"
}

tag="${UBSRL_BENCH_TAG:-}"
for seed in "${seeds[@]}"; do
  for path in ${UBSRL_BENCH_MODES:-local distributed}; do
    mode="$path$tag"
    out="$runs/$mode-s$seed"
    if grep -q "^$mode,$seed," "$csv"; then
      echo "same-learning: $mode seed $seed is done (in $csv)"
      continue
    fi
    args=(train --config "$config" --seed "$seed" --out "$out")
    [ "$path" = local ] && args+=(--local) || args+=(--actors 1)
    [ -f "$out/checkpoint.pb" ] && args+=(--resume)
    # A shorter budget, for trying the script out (with UBSRL_BENCH_RUNS/RESULTS elsewhere).
    [ -n "${UBSRL_BENCH_STEPS:-}" ] && args+=(--steps "$UBSRL_BENCH_STEPS")
    # Extra flags of the distributed mode, e.g. UBSRL_BENCH_ARGS="--snapshot-every 1" (with a
    # UBSRL_BENCH_TAG to name its rows).
    if [ "$path" != local ] && [ -n "${UBSRL_BENCH_ARGS:-}" ]; then
      read -r -a extra <<< "$UBSRL_BENCH_ARGS"
      args+=("${extra[@]}")
    fi
    mkdir -p "$out"
    echo "same-learning: $mode seed $seed: ubsrl ${args[*]}"
    # The load average every 10 s while the run goes.
    ( while sleep 10; do cut -d' ' -f1 /proc/loadavg >> "$out/.bench-load"; done ) &
    sampler=$!
    start=$(date +%s)
    set +e
    "$ubsrl" "${args[@]}"
    code=$?
    set -e
    kill "$sampler" 2>/dev/null || true
    wait "$sampler" 2>/dev/null || true
    previous=$(cat "$out/.bench-seconds" 2>/dev/null || echo 0)
    echo $((previous + $(date +%s) - start)) > "$out/.bench-seconds"
    if [ "$code" -ne 0 ]; then
      echo "same-learning: $mode seed $seed stopped (exit $code); run again to continue" >&2
      exit "$code"
    fi
    read -r step ret cost success risk <<< "$(final_eval "$out")"
    load=$({ cat "$out/.bench-load" 2>/dev/null || true; } | awk '{ s += $1; n++ } END { printf "%.2f", n ? s / n : 0 }')
    # The run's evaluations (its learning curve), kept beside the table: runs/ stays on the machine.
    mkdir -p "$results/same-learning"
    cp "$out/eval.csv" "$results/same-learning/$mode-s$seed.eval.csv"
    printf '%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n' "$mode" "$seed" "$step" "$ret" "$cost" \
      "$success" "$risk" "$(cat "$out/.bench-seconds")" "$load" "$cpu" "$cores" >> "$csv"
    write_table
  done
done
write_table
echo "same-learning: $results/same-learning.md"
