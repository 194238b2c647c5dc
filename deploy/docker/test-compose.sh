#!/usr/bin/env bash
# Acceptance test of deploy/docker, for real: the image is built with podman from
# deploy/docker/Dockerfile, docker-compose.yml runs a learner and two actors in it, and
# `ubsrl status` on this host watches them train, scale to three actors and back to two,
# stop with a checkpoint in the volume, and resume from it.
#
#   deploy/docker/test-compose.sh     # 1.5-3 min after the image build; the build takes
#                                     # seconds when cached, 15-26 min cold on 2 busy cores
#
# Needs: root, podman, docker-compose (Debian's 1.29), python3, and the host's own
# `ubsrl` binary (build/bin/ubsrl, or UBSRL_BIN_DIR) for the status checks from outside the
# containers. DOCKER_HOST must point at podman's Docker-compatible API socket; when it is not
# set, the test starts a private `podman system service` and stops it at the end. The learner
# listens on 127.0.0.1:$UBSRL_TEST_PORT (default 50651) of this host, which must be free.
# The compose project (containers, the volume) is removed at the end, also on failure
# (UBSRL_TEST_KEEP=1 keeps it for a look); the image stays.
#
# Environment: UBSRL_TEST_PORT, UBSRL_TEST_IMAGE (default localhost/ubsrl:test),
# UBSRL_TEST_PROJECT (default ubsrl-docker-test), UBSRL_BIN_DIR, UBSRL_TEST_KEEP,
# UBSRL_BUILD_JOBS (the image build's compile jobs; default: all cores),
# UBSRL_TEST_SKIP_BUILD=1 (use the existing UBSRL_TEST_IMAGE as it is: no build),
# UBSRL_BUILD_LOCK (a flock(1) lock file held while build/bin/ubsrl is copied; default
# /tmp/ubsrl-build.lock).
#
# Podman without systemd as PID 1 (a container, a CI box) cannot schedule health checks:
# they are systemd timers there, and the container stays "starting" for ever (podman's log:
# "unable to get systemd connection to add healthchecks"), which would hold the actors'
# `depends_on: condition: service_healthy`. The test then does that timer's job itself: it
# runs the compose file's own check (`podman healthcheck run`) every 2 s.
set -euo pipefail

start_time=$(date +%s)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
port=${UBSRL_TEST_PORT:-50651}
image=${UBSRL_TEST_IMAGE:-localhost/ubsrl:test}
project=${UBSRL_TEST_PROJECT:-ubsrl-docker-test}
bin_dir=${UBSRL_BIN_DIR:-$repo/build/bin}
lock=${UBSRL_BUILD_LOCK:-/tmp/ubsrl-build.lock}
addr=127.0.0.1:$port
volume=${project}_ubsrl-data
run_dir=/var/lib/ubsrl/run
passed=0
results=()
bg_pids=()

elapsed() { echo $(($(date +%s) - start_time)); }
log() { printf '[%4ss] %s\n' "$(elapsed)" "$*"; }
pass() { results+=("PASS  $*"); passed=$((passed + 1)); log "PASS: $*"; }
compose() { docker-compose --ansi never -p "$project" -f "$here/docker-compose.yml" -f "$ctx/test.yml" "$@"; }
fail() {
  log "FAIL: $*" >&2
  if [ -n "${ctx:-}" ] && [ -f "$ctx/test.yml" ]; then
    echo "--- docker-compose ps ---" >&2
    compose ps >&2 2>&1 || true
    echo "--- docker-compose logs (last 40 lines each) ---" >&2
    compose logs --tail 40 >&2 2>&1 || true
  fi
  printf '%s\n' "${results[@]}" >&2
  echo "test-compose: FAILED after $(elapsed) s ($passed check(s) passed before)" >&2
  exit 1
}
# wait_for SECONDS WHAT COMMAND...: until COMMAND succeeds, else fail naming WHAT.
wait_for() {
  local limit=$1 what=$2
  shift 2
  local deadline=$(($(date +%s) + limit))
  until "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$deadline" ] || fail "$what: not within $limit s"
    sleep 0.5
  done
}

# --- preconditions --------------------------------------------------------------------
[ "$(id -u)" -eq 0 ] || { echo "test-compose: needs root (podman)" >&2; exit 1; }
for tool in podman docker-compose python3; do
  command -v "$tool" >/dev/null || { echo "test-compose: $tool is missing (Debian: apt-get install podman runc docker-compose python3)" >&2; exit 1; }
done
[ -x "$bin_dir/ubsrl" ] || { echo "test-compose: $bin_dir/ubsrl is missing: build first (or set UBSRL_BIN_DIR)" >&2; exit 1; }
if command -v ss >/dev/null && [ -n "$(ss -Hltn "sport = :$port")" ]; then
  echo "test-compose: port $port is in use on this host; set UBSRL_TEST_PORT" >&2
  exit 1
fi
if podman ps -a -q --filter "label=com.docker.compose.project=$project" | grep -q .; then
  echo "test-compose: containers of compose project $project exist already (another run?)" >&2
  exit 1
fi

ctx=$(mktemp -d)
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ "${UBSRL_TEST_KEEP:-0}" = 1 ] && [ "$rc" -ne 0 ]; then
    echo "test-compose: kept project $project (cd $here; docker-compose -p $project down -v)" >&2
  elif [ -f "$ctx/test.yml" ]; then
    compose down -v -t 10 >/dev/null 2>&1 || true
  fi
  for p in "${bg_pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$ctx"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# The host's status tool, copied while holding the build lock (a build running at the same
# time cannot hand over a half-written binary).
flock "$lock" cp "$bin_dir/ubsrl" "$ctx/ubsrl"

if [ -z "${DOCKER_HOST:-}" ]; then
  podman system service --time=0 "unix://$ctx/podman.sock" >"$ctx/podman-service.log" 2>&1 &
  bg_pids+=($!)
  export DOCKER_HOST="unix://$ctx/podman.sock"
  for _ in $(seq 100); do [ -S "$ctx/podman.sock" ] && break; sleep 0.1; done
  log "started a private podman API service (DOCKER_HOST=$DOCKER_HOST)"
fi

# The test's learner takes no token; one from the caller's environment would only confuse
# the status calls.
unset UBSRL_TOKEN

# --- 1. the files ---------------------------------------------------------------------
t=$(date +%s)
# The test's settings: its port and image, and a tiny config with a huge step budget, so
# that the run trains from the first seconds and keeps training; every process at nice 19.
export UBSRL_IMAGE=$image UBSRL_PORT=$port UBSRL_CONFIG=test.pbtxt UBSRL_ENVS=1
cat > "$ctx/test.pbtxt" <<'EOF'
scenario: "circle"
steps: 100000000
start_steps: 500
update_after: 500
eval_every: 100000000
checkpoint_every: 100000000
algorithm {
  batch_size: 32
  actor { hidden: 16 hidden: 16 }
  critic { hidden: 16 hidden: 16 }
  lyapunov { hidden: 16 hidden: 16 }
  safe_replay { capacity: 20000 }
  unsafe_replay { capacity: 20000 }
}
EOF
chmod 0644 "$ctx/test.pbtxt"
cat > "$ctx/test.yml" <<EOF
services:
  learner:
    entrypoint: ["nice", "-n", "19", "/usr/local/bin/ubsrl-entrypoint"]
    volumes:
      - $ctx/test.pbtxt:/etc/ubsrl/test.pbtxt:ro
  actor:
    entrypoint: ["nice", "-n", "19", "/usr/local/bin/ubsrl-entrypoint"]
EOF
compose config -q || fail "docker-compose config rejects docker-compose.yml (+ the test's override)"
docker-compose -f "$here/docker-stack.yml" config -q || fail "docker-compose config rejects docker-stack.yml"
checked="docker-compose config: docker-compose.yml and docker-stack.yml valid"
if command -v shellcheck >/dev/null; then
  shellcheck "$here/entrypoint.sh" "$here/test-compose.sh" || fail "shellcheck"
  checked+="; shellcheck clean"
fi
pass "$checked ($(($(date +%s) - t)) s)"

# --- 2. the image -----------------------------------------------------------------------
t=$(date +%s)
if [ "${UBSRL_TEST_SKIP_BUILD:-0}" = 1 ]; then
  podman image exists "$image" || fail "UBSRL_TEST_SKIP_BUILD=1 but there is no image $image"
  built="taken as it is (UBSRL_TEST_SKIP_BUILD=1, created $(podman image inspect --format '{{.Created}}' "$image" | cut -d. -f1))"
else
  old_image=$(podman image inspect --format '{{.Id}}' "$image" 2>/dev/null || true)
  log "building $image from deploy/docker/Dockerfile (podman build --network host, nice 10)"
  nice -n 10 podman build --network host ${UBSRL_BUILD_JOBS:+--build-arg JOBS=$UBSRL_BUILD_JOBS} \
    -t "$image" -f "$here/Dockerfile" "$repo" >"$ctx/build.log" 2>&1 ||
    { tail -40 "$ctx/build.log" >&2; fail "podman build"; }
  new_image=$(podman image inspect --format '{{.Id}}' "$image")
  # The previous test image (now untagged) goes; its cached layers stay while used.
  if [ -n "$old_image" ] && [ "$old_image" != "$new_image" ]; then
    podman rmi "$old_image" >/dev/null 2>&1 || true
  fi
  built="built in $(($(date +%s) - t)) s ($(grep -c 'Using cache' "$ctx/build.log" || true) steps cached)"
fi
size=$(podman image inspect --format '{{.Size}}' "$image")
user=$(podman image inspect --format '{{.Config.User}}' "$image")
[ "$user" = 10001:10001 ] || fail "the image's user is '$user', expected 10001:10001"
found=$(podman run --rm --entrypoint sh "$image" -c \
  'for t in gcc g++ cc c++ ld as cmake ninja make dpkg-buildpackage; do command -v "$t"; done; ls /usr/include' 2>/dev/null || true)
[ -z "$found" ] || fail "the runtime image has build tools or headers: $(echo "$found" | tr '\n' ' ')"
pass "image $image $built: $((size / 1000000)) MB, user $user, no compiler/cmake/ninja/make"

# --- status helpers (the host's ubsrl status, over 127.0.0.1) -------------------------
status_json() { "$ctx/ubsrl" status --learner "$addr" --json --timeout 2; }
# st EXPR: a Python expression over the status message s (protobuf JSON; zero values left out).
st() {
  status_json | python3 -c 'import json, sys; s = json.load(sys.stdin); a = s.get("actors", []); print(eval(sys.argv[1]))' "$1"
}
env_steps() { st 'int(s.get("envSteps", 0))'; }
connected() { st 'sum(1 for x in a if x.get("connected"))'; }
connected_ids() { st '" ".join(sorted(x["actorId"] for x in a if x.get("connected")))'; }
n_connected() { [ "$(connected)" -eq "$1" ]; }
service_ids() {  # the containers of a compose service, short ids
  podman ps -q --filter "label=com.docker.compose.project=$project" \
    --filter "label=com.docker.compose.service=$1" | cut -c 1-12 | sort
}
learner_ct() { service_ids learner | head -n 1; }
health() { podman inspect --format '{{.State.Health.Status}}' "$(learner_ct)" 2>/dev/null; }
healthy() { [ "$(health)" = healthy ]; }
# The ids the entrypoint gives the actor containers: <hostname>-<short container id>.
expected_ids() { service_ids actor | sed "s/^/$(uname -n)-/" | sort | tr '\n' ' ' | sed 's/ $//'; }

# Podman runs health checks from systemd timers; without systemd, do the timer's job.
if [ ! -d /run/systemd/system ]; then
  (
    while sleep 2; do
      for c in $(service_ids learner); do podman healthcheck run "$c" >/dev/null 2>&1 || true; done
    done
  ) &
  bg_pids+=($!)
  log "no systemd here: the test runs the learner's compose health check every 2 s (podman healthcheck run)"
fi

# --- 3. up: learner healthy first, then two actors, training ------------------------------
t=$(date +%s)
compose up -d --scale actor=2 >"$ctx/up.log" 2>&1 &
up_pid=$!
bg_pids+=("$up_pid")
deadline=$(($(date +%s) + 180))
until healthy; do
  # Actors read before the health: an actor seen while the learner is not yet healthy was
  # started too early (condition: service_healthy not honoured).
  early=$(service_ids actor | wc -l)
  if [ "$early" -gt 0 ] && ! healthy; then fail "actor containers started before the learner was healthy"; fi
  [ "$(date +%s)" -lt "$deadline" ] || { cat "$ctx/up.log" >&2; fail "learner healthy: not within 180 s (health: $(health))"; }
  sleep 0.5
done
t_healthy=$(($(date +%s) - t))
wait "$up_pid" || { cat "$ctx/up.log" >&2; fail "docker-compose up -d --scale actor=2"; }
t_up=$(($(date +%s) - t))
wait_for 60 "ubsrl status shows 2 connected actors" n_connected 2
t_two=$(($(date +%s) - t))
s1=$(env_steps)
sleep 3
s2=$(env_steps)
[ "$s2" -gt "$s1" ] || fail "env steps not rising: $s1 -> $s2"
ids=$(connected_ids)
[ "$ids" = "$(expected_ids)" ] || fail "connected actor ids are '$ids', expected '$(expected_ids)' (hostname-container id)"
for c in $(service_ids actor); do
  vols=$(podman inspect --format '{{range .Mounts}}{{if eq .Type "volume"}}{{.Destination}} {{end}}{{end}}' "$c")
  [ -z "$vols" ] || fail "actor container $c has volume mounts: $vols (anonymous volumes would be left behind)"
done
pid=$(podman inspect --format '{{.State.Pid}}' "$(learner_ct)")
uid=$(stat -c %u "/proc/$pid")
[ "$uid" = 10001 ] || fail "the learner runs as uid $uid, expected 10001"
pass "up: learner healthy after $t_healthy s (actors created only then), up returned after $t_up s, 2 actors connected after $t_two s (ids $ids); env steps $s1 -> $s2 in 3 s; learner uid $uid; no volumes on the actors"

# --- 4. scale to three actors and back to two --------------------------------------------
t=$(date +%s)
compose up -d --no-recreate --scale actor=3 >"$ctx/up.log" 2>&1 || { cat "$ctx/up.log" >&2; fail "scale to 3"; }
wait_for 60 "ubsrl status shows 3 connected actors" n_connected 3
ids3=$(connected_ids)
[ "$ids3" = "$(expected_ids)" ] || fail "3 actors: ids are '$ids3', expected '$(expected_ids)'"
t3=$(($(date +%s) - t))
t=$(date +%s)
compose up -d --no-recreate --scale actor=2 >"$ctx/up.log" 2>&1 || { cat "$ctx/up.log" >&2; fail "scale to 2"; }
wait_for 60 "ubsrl status shows 2 connected actors again" n_connected 2
ids2=$(connected_ids)
[ "$ids2" = "$(expected_ids)" ] || fail "back to 2 actors: ids are '$ids2', expected '$(expected_ids)'"
left=$(st '" ".join(x["actorId"] for x in a if not x.get("connected"))')
s3=$(env_steps)
[ "$s3" -gt "$s2" ] || fail "env steps not rising after the scaling: $s2 -> $s3"
pass "scale: 3 actors connected after $t3 s ($ids3); back to 2 after $(($(date +%s) - t)) s ($ids2; disconnected: $left); env steps $s3"

# --- 5. stop: actors, then the learner with its checkpoint; all exit 0 ----------------------
t=$(date +%s)
learner_id=$(learner_ct)
containers="$learner_id $(service_ids actor)"
compose stop >"$ctx/stop.log" 2>&1 || { cat "$ctx/stop.log" >&2; fail "docker-compose stop"; }
t_stop=$(($(date +%s) - t))
codes=""
for c in $containers; do
  code=$(podman inspect --format '{{.State.ExitCode}}' "$c")
  codes+="$c=$code "
  [ "$code" = 0 ] || fail "container $c exited $code on stop, expected 0 (exit codes: $codes)"
done
stopped_line=$(podman logs "$learner_id" 2>&1 | grep 'stopped at env step' | tail -n 1)
[ -n "$stopped_line" ] || fail "the learner's log has no 'stopped at env step' line"
stopped_at=$(echo "$stopped_line" | sed -n 's/.*stopped at env step \([0-9]*\).*/\1/p')
pass "stop in $t_stop s: learner and 2 actors exited 0 ($codes); learner: '$stopped_line'"

# --- 6. down (keeping the volume): checkpoint.pb is in it ----------------------------------
t=$(date +%s)
compose down >"$ctx/down.log" 2>&1 || { cat "$ctx/down.log" >&2; fail "docker-compose down"; }
left=$(podman ps -a -q --filter "label=com.docker.compose.project=$project" | wc -l)
[ "$left" = 0 ] || fail "docker-compose down left $left container(s)"
podman volume exists "$volume" || fail "docker-compose down removed the volume $volume"
mountpoint=$(podman volume inspect --format '{{.Mountpoint}}' "$volume")
listing=$(podman run --rm --name "$project-ls" -v "$volume:/var/lib/ubsrl:ro" --entrypoint ls "$image" -ln "$run_dir") ||
  fail "cannot list $run_dir in the volume"
printf '    %s\n' "${listing//$'\n'/$'\n'    }"
info=$(podman run --rm --name "$project-ls" -v "$volume:/var/lib/ubsrl:ro" --entrypoint stat "$image" -c '%s %u' "$run_dir/checkpoint.pb") ||
  fail "no $run_dir/checkpoint.pb in the volume $volume"
read -r bytes owner <<<"$info"
{ [ "$bytes" -gt 0 ] && [ "$owner" = 10001 ]; } || fail "checkpoint.pb: $bytes bytes, owner uid $owner (expected > 0 bytes, 10001)"
[ -s "$mountpoint/run/checkpoint.pb" ] || fail "no checkpoint.pb under the volume's mountpoint $mountpoint"
pass "down in $(($(date +%s) - t)) s: no containers left, volume $volume kept, run/checkpoint.pb $bytes bytes (uid $owner) at $mountpoint/run"

# --- 7. up again: the learner resumes the run from the volume ------------------------------
t=$(date +%s)
compose up -d --scale actor=1 >"$ctx/up.log" 2>&1 || { cat "$ctx/up.log" >&2; fail "docker-compose up (resume)"; }
wait_for 60 "1 actor connected to the resumed learner" n_connected 1
resumed=$(st 's.get("resumedFrom", "")')
[ "$resumed" = "$run_dir/checkpoint.pb" ] || fail "status resumedFrom is '$resumed', expected $run_dir/checkpoint.pb"
s=$(env_steps)
[ "$s" -ge "$stopped_at" ] || fail "resumed at env step $s, below the checkpoint's $stopped_at"
podman logs "$(learner_ct)" 2>&1 | grep -q ', resumed$' || fail "the learner's log does not say 'resumed'"
pass "resume: up again in $(($(date +%s) - t)) s, resumedFrom=$resumed, env steps $s >= $stopped_at"

# --- 8. down -v: everything gone --------------------------------------------------------------
t=$(date +%s)
compose down -v >"$ctx/down.log" 2>&1 || { cat "$ctx/down.log" >&2; fail "docker-compose down -v"; }
! podman volume exists "$volume" || fail "docker-compose down -v left the volume $volume"
pass "down -v in $(($(date +%s) - t)) s: containers and volume $volume removed"

echo
printf '%s\n' "${results[@]}"
echo "test-compose: $passed passed, 0 failed (total wall time $(elapsed) s)"
