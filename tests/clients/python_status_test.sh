#!/usr/bin/env bash
# A client in another language, generated from proto/ alone by stock protoc, calls GetStatus
# on a real ubsrl-learner over loopback (issue: "any language can generate a client").
# Usage: python_status_test.sh SOURCE_DIR BIN_DIR WORK_DIR
set -euo pipefail
src=$1 bin=$2 work=$3
rm -rf "$work" && mkdir -p "$work/gen"
protoc -I "$src/proto" --python_out="$work/gen" --grpc_python_out="$work/gen" \
  --plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin \
  "$src"/proto/ubsrl/*.proto "$src"/proto/ubsrl/v1/*.proto
"$bin/ubsrl-learner" --scenario circle --algo td3 --steps 1000 --out "$work/run" \
  --address 127.0.0.1:0 --port-file "$work/port" 2> "$work/learner.log" &
pid=$!
trap 'kill -TERM $pid 2>/dev/null || true; wait $pid 2>/dev/null || true' EXIT
for _ in $(seq 200); do [ -s "$work/port" ] && break; sleep 0.05; done
out=$(/usr/bin/python3 "$src/tests/clients/python_status_client.py" "$work/gen" \
  "127.0.0.1:$(cat "$work/port")")
echo "$out"
case "$out" in
  "experiment circle-td3-s1-"*" state training env_steps 0 actors 0") echo "1 passed, 0 failed" ;;
  *) echo "unexpected answer"; exit 1 ;;
esac
