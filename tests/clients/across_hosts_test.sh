#!/usr/bin/env bash
# Across hosts, simulated: actors in two other network namespaces (each joined to this one
# by a veth pair) train through a learner bound to a host-side veth address, not loopback,
# with TLS (a CA and a server certificate made by openssl here, its subjectAltName the veth
# IP) and a shared token. An actor without the token is refused (UNAUTHENTICATED, exit 2),
# the secured learner prints no exposure warning while an open one on the same address does,
# and a SIGTERM stops the learner and, through it, the actors, all with exit 0.
# Needs root and `ip netns` (it fails, not skips, without them). Everything it starts is
# stopped by pid and everything it makes (namespaces, veth pairs, files) is removed on exit.
# Usage: across_hosts_test.sh BIN_DIR
set -euo pipefail
bin=$(cd "$1" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
start=$(date +%s%N)

elapsed() {
  local ds=$((($(date +%s%N) - start) / 100000000))
  echo "$((ds / 10)).$((ds % 10))"
}
step() { echo "[$(elapsed) s] $*"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# --- cleanup: the processes this script started (by pid), its namespaces, veths and files --
pids=()
namespaces=()
host_links=()
dir=
forget() {  # forget PID: it was waited for, so its pid is no longer ours to signal
  local keep=() p
  for p in "${pids[@]}"; do [ "$p" = "$1" ] || keep+=("$p"); done
  pids=("${keep[@]+"${keep[@]}"}")
}
cleanup() {
  local rc=$? p f i l n
  trap - EXIT INT TERM
  for p in "${pids[@]+"${pids[@]}"}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]+"${pids[@]}"}"; do
    for i in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  if [ "$rc" -ne 0 ] && [ -n "$dir" ] && [ -d "$dir" ]; then
    for f in "$dir"/*.log; do
      [ -f "$f" ] || continue
      echo "----- last lines of $(basename "$f") -----" >&2
      tail -n 25 "$f" >&2
    done
  fi
  # Deleting a veth end deletes its peer; deleting a namespace deletes the end inside it.
  for l in "${host_links[@]+"${host_links[@]}"}"; do ip link del "$l" 2>/dev/null || true; done
  for n in "${namespaces[@]+"${namespaces[@]}"}"; do ip netns del "$n" 2>/dev/null || true; done
  [ -n "$dir" ] && rm -rf "$dir"
  if [ "$rc" -eq 0 ]; then
    echo "across hosts: passed in $(elapsed) s"
  else
    echo "across hosts: FAILED (exit $rc) after $(elapsed) s" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# wait_exit PID SECONDS: waits (bounded) for a child to exit; its code in $code, or returns 1
# if it is still running.
code=
wait_exit() {
  local i
  for i in $(seq $(($2 * 10))); do
    kill -0 "$1" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$1" 2>/dev/null && return 1
  code=0
  wait "$1" || code=$?
  forget "$1"
}

# --- preconditions ---------------------------------------------------------------------
[ "$(id -u)" -eq 0 ] ||
  fail "this test needs root (network namespaces and veth pairs); run ctest as root"
command -v ip >/dev/null || fail "the 'ip' command (iproute2) is missing"
command -v openssl >/dev/null || fail "openssl is missing"
for b in ubsrl ubsrl-learner ubsrl-actor; do [ -x "$bin/$b" ] || fail "$bin/$b is not built"; done
ip netns list >/dev/null 2>&1 || fail "'ip netns' does not work here"

# --- 1. two namespaces, each with a veth pair to this one --------------------------------
step "1. network namespaces and veth pairs"
# A private /24 nothing here uses: no address in it and no route into it but the default.
subnet=
for i in $(seq 0 199); do
  x=$(((i + $$) % 200 + 20))
  if ! ip -o addr | grep -q "inet 10\.213\.$x\." &&
     [ -z "$(ip route show match "10.213.$x.0/24" | grep -v '^default')" ]; then
    subnet=10.213.$x
    break
  fi
done
[ -n "$subnet" ] || fail "no free 10.213.x.0/24 subnet for the veth pairs"
host_ip=$subnet.1  # the learner's address: host side of the first pair
for k in 1 2; do
  ns=ubsrl-a$$-$k host_if=ubh$$-$k ns_if=ubn$$-$k
  hip=$subnet.$((4 * k - 3)) nip=$subnet.$((4 * k - 2))  # /30s: .1/.2 and .5/.6
  ip netns add "$ns" || fail "ip netns add $ns failed"
  namespaces+=("$ns")
  ip link add "$host_if" type veth peer name "$ns_if" || fail "cannot make a veth pair"
  host_links+=("$host_if")
  ip link set "$ns_if" netns "$ns"
  ip addr add "$hip/30" dev "$host_if"
  ip link set "$host_if" up
  ip -n "$ns" addr add "$nip/30" dev "$ns_if"
  ip -n "$ns" link set "$ns_if" up
  ip -n "$ns" link set lo up
  # The second namespace reaches the learner's address (on the first pair) through its own.
  ip -n "$ns" route add default via "$hip"
  echo "    $ns: $nip on $ns_if <-> $hip on $host_if"
done
ns1=ubsrl-a$$-1 ns2=ubsrl-a$$-2

# --- 2. certificates, 3. token, tiny config ----------------------------------------------
step "2. a CA and a server certificate for $host_ip (openssl)"
dir=$(mktemp -d /tmp/ubsrl-across-hosts.XXXXXX)
(
  cd "$dir"
  ec='-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes'
  openssl req -x509 $ec -keyout ca.key -out ca.pem -days 2 -subj '/CN=ubsrl test CA'
  openssl req $ec -keyout server.key -out server.csr -subj '/CN=learner'
  printf 'subjectAltName=IP:%s\n' "$host_ip" > san.ext
  openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days 2 \
    -extfile san.ext -out server.pem
) > "$dir/openssl.log" 2>&1 || fail "openssl could not make the certificates"
openssl x509 -in "$dir/server.pem" -noout -text | grep -q "IP Address:$host_ip" ||
  fail "the server certificate does not hold IP:$host_ip"

step "3. a token file (mode 600)"
(umask 077 && od -An -N24 -tx1 /dev/urandom | tr -d ' \n' > "$dir/token" && echo >> "$dir/token")
chmod 600 "$dir/token"
token=$dir/token
ca=$dir/ca.pem

cat > "$dir/tiny.pbtxt" <<'EOF'
scenario: "formation_circle"
steps: 10000000
start_steps: 2000
update_after: 2000
eval_every: 10000
eval_episodes: 1
algorithm {
  algo: "ubsrl"
  batch_size: 64
  cost_limit: 1e9
  actor { hidden: 32 }
  critic { hidden: 32 }
  lyapunov { hidden: 32 }
  safe_replay { capacity: 20000 }
  unsafe_replay { capacity: 20000 }
}
EOF

# wait_port FILE PID: the port a learner wrote (bounded wait), in $port.
port=
wait_port() {
  local i
  for i in $(seq 200); do
    if [ -s "$1" ] && [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ]; then
      port=$(tr -d '\n' < "$1")
      return 0
    fi
    kill -0 "$2" 2>/dev/null || fail "the learner (pid $2) exited before it listened"
    sleep 0.1
  done
  fail "the learner (pid $2) wrote no port to $1 within 20 s"
}

# --- 4. the learner on the veth address, TLS + token -------------------------------------
step "4. learner on $host_ip:0 with TLS and the token"
"$bin/ubsrl-learner" --config "$dir/tiny.pbtxt" --out "$dir/run" --address "$host_ip:0" \
  --port-file "$dir/port" --tls-cert "$dir/server.pem" --tls-key "$dir/server.key" \
  --token-file "$token" > "$dir/learner.log" 2>&1 &
learner=$!
pids+=("$learner")
wait_port "$dir/port" "$learner"
addr=$host_ip:$port
echo "    learner pid $learner listening on $addr"
for ns in "$ns1" "$ns2"; do
  ip netns exec "$ns" timeout 5 bash -c "exec 3<>/dev/tcp/$host_ip/$port" 2>/dev/null ||
    fail "no TCP connection from namespace $ns to $addr"
done

# status: the learner's status as JSON (from this namespace, with the CA and the token).
status() {
  "$bin/ubsrl" status --learner "$addr" --tls-ca "$ca" --token-file "$token" --json --timeout 5
}
# query EXPR: a Python expression over the status JSON on stdin: `s` the status, `a(id)` the
# actor with that id (or {}), `steps(id)` its env steps.
query() {
  "$py" -c '
import json, sys
s = json.load(sys.stdin)
def a(i):
    return next((x for x in s.get("actors", []) if x.get("actorId") == i), {})
def steps(i):
    return int(a(i).get("envSteps", 0))
print(eval(sys.argv[1]))' "$1"
}
# poll SECONDS WHAT EXPR: polls status until EXPR prints True; the last status in $last.
last=
poll() {
  local end=$((SECONDS + $1))
  while :; do
    if last=$(status 2> "$dir/status.err") && [ "$(query "$3" <<< "$last")" = True ]; then
      return 0
    fi
    [ "$SECONDS" -lt "$end" ] || {
      [ -z "$last" ] || echo "last status: $(query 'json.dumps({k: s.get(k) for k in
        ("state", "envSteps", "actors", "ingest")})' <<< "$last")" >&2
      cat "$dir/status.err" >&2
      fail "$2: not within $1 s"
    }
    sleep 0.5
  done
}

# --- 5. one actor in each namespace --------------------------------------------------------
step "5. actors ns-1 in $ns1 and ns-2 in $ns2"
ip netns exec "$ns1" "$bin/ubsrl-actor" --learner "$addr" --id ns-1 --envs 1 --tls-ca "$ca" \
  --token-file "$token" > "$dir/actor-ns-1.log" 2>&1 &
actor1=$!
pids+=("$actor1")
ip netns exec "$ns2" "$bin/ubsrl-actor" --learner "$addr" --id ns-2 --envs 1 --tls-ca "$ca" \
  --token-file "$token" > "$dir/actor-ns-2.log" 2>&1 &
actor2=$!
pids+=("$actor2")

# --- 6. both connected, their env steps rising -------------------------------------------
step "6. ubsrl status: both actors connected and stepping"
both='all(a(i).get("connected") is True and steps(i) > 0 for i in ("ns-1", "ns-2"))'
poll 60 "both actors connected with env steps" "$both"
s1=$(query 'steps("ns-1")' <<< "$last") s2=$(query 'steps("ns-2")' <<< "$last")
echo "    connected: ns-1 $s1 env steps, ns-2 $s2"
hosts=$(query '" ".join(a(i).get("host", "?") for i in ("ns-1", "ns-2"))' <<< "$last")
echo "    their hosts as the learner saw them: $hosts"
poll 30 "the actors' env steps rising" \
  "steps(\"ns-1\") > $s1 + 200 and steps(\"ns-2\") > $s2 + 200 and \
all(a(i).get(\"connected\") is True for i in (\"ns-1\", \"ns-2\"))"
echo "    rising: ns-1 $(query 'steps("ns-1")' <<< "$last"), ns-2 $(query 'steps("ns-2")' <<< "$last")," \
  "learner total $(query 'int(s.get("envSteps", 0))' <<< "$last")"

# --- 7. an actor without the token -------------------------------------------------------
step "7. an actor in $ns2 without the token is refused"
ip netns exec "$ns2" "$bin/ubsrl-actor" --learner "$addr" --id intruder --envs 1 --tls-ca "$ca" \
  > "$dir/actor-intruder.log" 2>&1 &
intruder=$!
pids+=("$intruder")
wait_exit "$intruder" 30 || fail "the actor without the token still runs after 30 s"
[ "$code" -eq 2 ] || fail "the actor without the token exited $code, not 2"
grep -q UNAUTHENTICATED "$dir/actor-intruder.log" ||
  fail "the actor without the token did not say UNAUTHENTICATED"
echo "    exit 2: $(grep -m1 UNAUTHENTICATED "$dir/actor-intruder.log")"
last=$(status) || fail "ubsrl status failed"
[ "$(query 'a("intruder").get("connected") is True' <<< "$last")" = False ] ||
  fail "status lists the actor without the token as connected"
[ "$(query 'a("intruder") != {}' <<< "$last")" = False ] ||
  echo "    note: status lists 'intruder' (not connected)"
refused=$(query 'int(s.get("ingest", {}).get("unauthenticatedCalls", 0))' <<< "$last")
[ "$refused" -ge 1 ] || fail "ingest.unauthenticatedCalls is $refused, not >= 1"
echo "    ingest.unauthenticatedCalls = $refused"
"$bin/ubsrl" status --learner "$addr" --tls-ca "$ca" --timeout 5 > "$dir/status-no-token.log" 2>&1 &&
  fail "ubsrl status without the token was answered"

# --- 8. exposure warnings ----------------------------------------------------------------
step "8. no exposure warning from the secured learner; one from an open learner"
if grep -n "warning: listening on" "$dir/learner.log"; then
  fail "the learner with TLS and a token warned about its exposure"
fi
"$bin/ubsrl-learner" --config "$dir/tiny.pbtxt" --out "$dir/run-open" --address "$host_ip:0" \
  --port-file "$dir/port-open" > "$dir/open-learner.log" 2>&1 &
open=$!
pids+=("$open")
wait_port "$dir/port-open" "$open"
grep -q "warning: listening on $host_ip:0 without TLS or a token" "$dir/open-learner.log" ||
  fail "the open learner on $host_ip did not warn 'without TLS or a token'"
echo "    $(grep -m1 'without TLS or a token' "$dir/open-learner.log" | cut -c1-110)..."
kill -TERM "$open"
wait_exit "$open" 10 || fail "the open learner did not stop within 10 s of SIGTERM"
[ "$code" -eq 0 ] || fail "the open learner exited $code on SIGTERM, not 0"

# --- 9. SIGTERM: the learner stops, then the actors ----------------------------------------
step "9. SIGTERM to the learner"
kill -TERM "$learner"
wait_exit "$learner" 10 || fail "the learner did not exit within 10 s of SIGTERM"
[ "$code" -eq 0 ] || fail "the learner exited $code on SIGTERM, not 0"
echo "    learner exit 0"
for p in "$actor1" "$actor2"; do
  wait_exit "$p" 15 || fail "actor pid $p did not exit within 15 s of the learner's stop"
  [ "$code" -eq 0 ] || fail "actor pid $p exited $code after the learner's stop, not 0"
done
echo "    actors ns-1 and ns-2 exit 0"
[ -s "$dir/run/checkpoint.pb" ] || fail "$dir/run/checkpoint.pb is missing"
echo "    run/checkpoint.pb: $(stat -c %s "$dir/run/checkpoint.pb") bytes"
echo "1 passed, 0 failed"
