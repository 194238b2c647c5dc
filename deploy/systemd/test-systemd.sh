#!/usr/bin/env bash
# Acceptance test of deploy/systemd, for real: a Debian 12 container with systemd as PID 1
# (podman), the repo's binaries installed in it by install.sh, then the units started,
# killed, stopped and resumed through systemctl while `ubsrl status` watches the learner.
#
#   deploy/systemd/test-systemd.sh          # ~2-3 min once the base image layer is cached
#
# Needs: root, podman (with a local or pullable debian:12 image), the built binaries in
# build/bin (or UBSRL_BIN_DIR). The image is built with `podman build --network host`
# (apt-get reaches Debian's archive); its package layer is cached, so later runs only copy
# the binaries. The container runs with host networking; the learner listens on
# 127.0.0.1:$UBSRL_TEST_PORT (default 50551), so that port must be free.
# The container is removed at the end (UBSRL_TEST_KEEP=1 keeps it for a look); the image
# stays (localhost/ubsrl-systemd-test).
#
# Environment: UBSRL_TEST_PORT, UBSRL_BIN_DIR, UBSRL_TEST_IMAGE, UBSRL_TEST_KEEP,
# UBSRL_BUILD_LOCK (a flock(1) lock file held while the binaries are copied, so that a build
# running at the same time cannot hand over a half-written binary; default
# /tmp/ubsrl-build.lock).
set -euo pipefail

start_time=$(date +%s)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
port=${UBSRL_TEST_PORT:-50551}
bin_dir=${UBSRL_BIN_DIR:-$repo/build/bin}
image=${UBSRL_TEST_IMAGE:-localhost/ubsrl-systemd-test}
lock=${UBSRL_BUILD_LOCK:-/tmp/ubsrl-build.lock}
name=ubsrl-systemd-test-$$
addr=127.0.0.1:$port
run_dir=/var/lib/ubsrl/run
passed=0
results=()

elapsed() { echo $(($(date +%s) - start_time)); }
log() { printf '[%3ss] %s\n' "$(elapsed)" "$*"; }
pass() { results+=("PASS  $*"); passed=$((passed + 1)); log "PASS: $*"; }
in_ct() { podman exec "$name" "$@"; }
in_ct_stdin() { podman exec -i "$name" "$@"; }
fail() {
  log "FAIL: $*" >&2
  if podman container exists "$name" 2>/dev/null; then
    echo "--- systemctl status (in the container) ---" >&2
    in_ct systemctl --no-pager status ubsrl-learner 'ubsrl-actor@*' >&2 || true
    echo "--- journal (last 60 lines) ---" >&2
    in_ct journalctl --no-pager -n 60 -u ubsrl-learner -u 'ubsrl-actor@*' >&2 || true
  fi
  printf '%s\n' "${results[@]}" >&2
  echo "test-systemd: FAILED after $(elapsed) s ($passed check(s) passed before)" >&2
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
[ "$(id -u)" -eq 0 ] || { echo "test-systemd: needs root (podman with systemd as PID 1)" >&2; exit 1; }
command -v podman >/dev/null ||
  { echo "test-systemd: podman is missing (Debian: apt-get install podman runc)" >&2; exit 1; }
if command -v ss >/dev/null && [ -n "$(ss -Hltn "sport = :$port")" ]; then
  echo "test-systemd: port $port is in use on this host; set UBSRL_TEST_PORT" >&2
  exit 1
fi

ctx=$(mktemp -d)
cleanup() {
  local rc=$?
  if [ "${UBSRL_TEST_KEEP:-0}" = 1 ] && podman container exists "$name" 2>/dev/null; then
    echo "test-systemd: kept container $name (podman exec -it $name bash; podman rm -f $name)"
  else
    podman rm -f -t 5 "$name" >/dev/null 2>&1 || true
  fi
  rm -rf "$ctx"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- the binaries: copied first (under the build lock); from here on only the copies count.
staged=$ctx/src/build/bin
mkdir -p "$staged" "$ctx/src/deploy/configs"
flock "$lock" cp "$bin_dir/ubsrl" "$bin_dir/ubsrl-learner" "$bin_dir/ubsrl-actor" "$staged/" ||
  { echo "test-systemd: cannot copy the binaries from $bin_dir: build first" >&2; exit 1; }
"$staged/ubsrl-learner" --help | grep -q -- --resume-if-present ||
  { echo "test-systemd: $bin_dir/ubsrl-learner has no --resume-if-present (an older build)" >&2; exit 1; }

# --- image ----------------------------------------------------------------------------
# The Debian runtime packages of the binaries' shared libraries, found with ldd + dpkg -S.
runtime_packages() {
  local libs paths out l
  libs=$(for b in ubsrl ubsrl-learner ubsrl-actor; do ldd "$staged/$b"; done |
    awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u)
  # dpkg knows a library by one of its names (/lib or /usr/lib, link or target): ask for all.
  paths=$(for l in $libs; do echo "$l"; readlink -f "$l"; done | sort -u)
  # shellcheck disable=SC2086
  out=$(dpkg -S $paths 2>/dev/null || true)
  for l in $libs; do
    grep -q -F -e ": $l" -e ": $(readlink -f "$l")" <<<"$out" ||
      { echo "test-systemd: no Debian package holds $l" >&2; return 1; }
  done
  cut -d: -f1 <<<"$out" | sort -u | tr '\n' ' '
}
if command -v dpkg >/dev/null; then
  packages=$(runtime_packages) || exit 1
else  # what the Debian 12 build links against (measured with the function above)
  packages="libabsl20220623 libc-ares2 libc6 libccd2 libdnnl2 libgcc-s1 libgomp1 libgrpc++1.51
    libgrpc29 libode8 libprotobuf32 libre2-9 libssl3 libstdc++6 ocl-icd-libopencl1 zlib1g"
fi
log "runtime packages: $packages"

cp -r "$here" "$ctx/src/deploy/systemd"
cp "$repo/deploy/configs/circle_ubsrl.pbtxt" "$ctx/src/deploy/configs/"
cat > "$ctx/Containerfile" <<EOF
FROM debian:12
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \\
      --no-install-recommends systemd systemd-sysv procps $packages >/dev/null && \\
    apt-get clean && rm -rf /var/lib/apt/lists/*
COPY src /src
# systemd is not running during the build: install.sh must cope (no daemon-reload).
RUN /src/deploy/systemd/install.sh
EOF
old_image=$(podman image inspect --format '{{.Id}}' "$image" 2>/dev/null || true)
log "building $image (podman build --network host)"
podman build -q --network host -t "$image" "$ctx" >/dev/null || fail "podman build"
new_image=$(podman image inspect --format '{{.Id}}' "$image")
# The previous test image (now untagged) goes; the cached package layer stays.
if [ -n "$old_image" ] && [ "$old_image" != "$new_image" ]; then
  podman rmi "$old_image" >/dev/null 2>&1 || true
fi
pass "image built and install.sh ran in it without systemd ($(elapsed) s so far)"

# --- boot -------------------------------------------------------------------------------
# Host networking (the learner's port is on this host's loopback); podman's default
# capabilities: with PrivateUsers=yes systemd builds each service's sandbox inside a user
# namespace of its own, so no CAP_SYS_ADMIN is needed in the container.
podman run -d --name "$name" --hostname ubsrl-test --systemd=always --network host \
  "$image" /sbin/init >/dev/null || fail "podman run"
boot() { s=$(in_ct systemctl is-system-running 2>/dev/null || true); [ "$s" = running ] || [ "$s" = degraded ]; }
wait_for 60 "systemd boots in the container" boot
log "systemd is up in $name: $(in_ct systemctl is-system-running || true)"

# The test's own settings: the port, and a tiny config with a huge step budget, so that the
# run trains (and keeps training) from the first seconds, at the lowest CPU priority.
in_ct sed -i -e "s|^UBSRL_ADDRESS=.*|UBSRL_ADDRESS=$addr|" -e "s|^UBSRL_LEARNER=.*|UBSRL_LEARNER=$addr|" \
  -e "s|^UBSRL_CONFIG=.*|UBSRL_CONFIG=/etc/ubsrl/test.pbtxt|" /etc/ubsrl/ubsrl.env
in_ct_stdin sh -c 'cat > /etc/ubsrl/test.pbtxt && chmod 0644 /etc/ubsrl/test.pbtxt' <<'EOF'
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
for u in ubsrl-learner.service ubsrl-actor@.service; do
  in_ct mkdir -p "/etc/systemd/system/$u.d"
  printf '[Service]\nNice=19\n' | in_ct_stdin sh -c "cat > /etc/systemd/system/$u.d/90-test.conf"
done
in_ct systemctl daemon-reload

# --- 1. systemd-analyze verify ------------------------------------------------------------
for u in ubsrl-learner.service ubsrl-actor@1.service; do
  err=$(in_ct systemd-analyze verify "$u" 2>&1 >/dev/null) ||
    fail "systemd-analyze verify $u exits nonzero: $err"
  [ -z "$err" ] || fail "systemd-analyze verify $u printed: $err"
done
pass "systemd-analyze verify: no output for ubsrl-learner.service, ubsrl-actor@1.service"

# --- status helpers (ubsrl status --json inside the container) ------------------------
status_json() { in_ct ubsrl status --learner "$addr" --json --timeout 2; }
connected() { status_json | grep -c '"connected": true' || true; }
# The first "envSteps" of the JSON is the learner's own (the actors' come after).
env_steps() { status_json | sed -n 's/^ "envSteps": "\([0-9]*\)".*/\1/p' | head -1; }
two_connected() { [ "$(connected)" -eq 2 ]; }
main_pid() { in_ct systemctl show -P MainPID "$1"; }
show() { in_ct systemctl show -P "$2" "$1"; }

# --- 2. start; two actors, env steps rising -----------------------------------------------
# Enabled, as a real installation is (and so that systemd keeps the stopped units loaded:
# an inactive unit nothing refers to is unloaded, and with it its exit status).
in_ct systemctl -q enable ubsrl-learner ubsrl-actor@1 ubsrl-actor@2 || fail "systemctl enable"
t=$(date +%s)
in_ct systemctl start ubsrl-learner ubsrl-actor@1 ubsrl-actor@2 || fail "systemctl start"
wait_for 60 "ubsrl status shows 2 connected actors" two_connected
s1=$(env_steps)
sleep 3
s2=$(env_steps)
[ -n "$s1" ] && [ -n "$s2" ] && [ "$s2" -gt "$s1" ] || fail "env steps not rising: $s1 -> $s2"
ids=$(status_json | sed -n 's/.*"actorId": "\(.*\)".*/\1/p' | sort | xargs)
[ "$ids" = "ubsrl-test-1 ubsrl-test-2" ] || fail "actor ids are '$ids', expected ubsrl-test-1 ubsrl-test-2"
uid=$(in_ct ps -o uid= -p "$(main_pid ubsrl-learner)" | tr -d ' ')
[ -n "$uid" ] && [ "$uid" != 0 ] || fail "the learner runs as uid '$uid', not as its dynamic user"
pass "started in $(($(date +%s) - t)) s: 2 actors connected (ids $ids), env steps $s1 -> $s2 in 3 s, learner uid $uid (DynamicUser)"

# --- 3. SIGKILL an actor: Restart=on-failure brings it back --------------------------------
t=$(date +%s)
pid=$(main_pid ubsrl-actor@1)
in_ct systemctl kill -s KILL ubsrl-actor@1
restarted() { p=$(main_pid ubsrl-actor@1); [ "$p" != 0 ] && [ "$p" != "$pid" ] && [ "$(show ubsrl-actor@1 ActiveState)" = active ]; }
wait_for 30 "ubsrl-actor@1 restarted after SIGKILL" restarted
wait_for 30 "2 actors connected again after the restart" two_connected
pass "SIGKILL of ubsrl-actor@1 (pid $pid): restarted as pid $(main_pid ubsrl-actor@1) (NRestarts=$(show ubsrl-actor@1 NRestarts)), 2 actors connected again after $(($(date +%s) - t)) s"

# --- 4. stop: checkpoint, clean exits ------------------------------------------------------
t=$(date +%s)
in_ct systemctl stop ubsrl-actor@1 ubsrl-actor@2 ubsrl-learner || fail "systemctl stop"
stop_s=$(($(date +%s) - t))
for u in ubsrl-learner ubsrl-actor@1 ubsrl-actor@2; do
  r="$(show $u Result) $(show $u ExecMainCode) $(show $u ExecMainStatus)"
  # ExecMainCode 1 = CLD_EXITED: the process exited by itself (not killed by a signal).
  [ "$r" = "success 1 0" ] || fail "$u did not exit 0 on stop (Result ExecMainCode ExecMainStatus: $r)"
done
in_ct test -s "$run_dir/checkpoint.pb" || fail "no $run_dir/checkpoint.pb after the stop"
stopped_line=$(in_ct journalctl --no-pager -o cat -u ubsrl-learner | grep 'stopped at env step' | tail -1)
[ -n "$stopped_line" ] || fail "the learner's journal has no 'stopped at env step' line"
stopped_at=$(echo "$stopped_line" | sed -n 's/.*stopped at env step \([0-9]*\).*/\1/p')
pass "stopped in $stop_s s: all three exited 0 (Result=success), $run_dir/checkpoint.pb written ($(in_ct stat -c %s "$run_dir/checkpoint.pb") bytes); journal: '$stopped_line'"

# --- 5. start an actor alone: Wants= brings the learner up, which resumes ------------------
t=$(date +%s)
in_ct systemctl start ubsrl-actor@1 || fail "systemctl start ubsrl-actor@1"
[ "$(show ubsrl-learner ActiveState)" = active ] ||
  fail "starting ubsrl-actor@1 did not start ubsrl-learner (the local-learner drop-in's Wants=)"
one_connected() { [ "$(connected)" -eq 1 ]; }
wait_for 30 "the actor connects to the resumed learner" one_connected
resumed=$(status_json | sed -n 's/.*"resumedFrom": "\(.*\)".*/\1/p')
[ "$resumed" = "$run_dir/checkpoint.pb" ] || fail "status resumedFrom is '$resumed', expected $run_dir/checkpoint.pb"
in_ct journalctl --no-pager -o cat -u ubsrl-learner | grep -q ', resumed$' ||
  fail "the learner's journal does not say 'resumed'"
s=$(env_steps)
[ "$s" -ge "$stopped_at" ] || fail "resumed at env step $s, below the checkpoint's $stopped_at"
pass "start ubsrl-actor@1 alone started the learner; resumedFrom=$resumed, env steps $s >= $stopped_at, 1 actor connected after $(($(date +%s) - t)) s"

# --- 6. SIGKILL the learner: Restart=on-failure brings it back, resumed -----------------
t=$(date +%s)
pid=$(main_pid ubsrl-learner)
in_ct systemctl kill -s KILL ubsrl-learner
learner_back() { p=$(main_pid ubsrl-learner); [ "$p" != 0 ] && [ "$p" != "$pid" ] && [ "$(show ubsrl-learner ActiveState)" = active ]; }
wait_for 30 "ubsrl-learner restarted after SIGKILL (RestartSec=5s)" learner_back
wait_for 40 "the actor connects to the learner restarted after its crash" one_connected
resumed=$(status_json | sed -n 's/.*"resumedFrom": "\(.*\)".*/\1/p')
[ "$resumed" = "$run_dir/checkpoint.pb" ] || fail "after the crash, resumedFrom is '$resumed'"
pass "SIGKILL of ubsrl-learner (pid $pid): restarted as pid $(main_pid ubsrl-learner) (NRestarts=$(show ubsrl-learner NRestarts)), resumed from the checkpoint, actor connected again after $(($(date +%s) - t)) s"

# --- 7. restart / stop the learner: PartOf= takes the local actor along ------------------
t=$(date +%s)
pid=$(main_pid ubsrl-actor@1)
in_ct systemctl restart ubsrl-learner || fail "systemctl restart ubsrl-learner"
new_pid=$(main_pid ubsrl-actor@1)
[ "$new_pid" != 0 ] && [ "$new_pid" != "$pid" ] ||
  fail "restarting the learner did not restart ubsrl-actor@1 (PartOf=): pid $pid -> $new_pid"
wait_for 30 "the actor reconnects after the learner's restart" one_connected
in_ct systemctl stop ubsrl-learner || fail "systemctl stop ubsrl-learner"
a=$(show ubsrl-actor@1 ActiveState)
[ "$a" = inactive ] || fail "stopping the learner left ubsrl-actor@1 $a (PartOf=)"
for u in ubsrl-learner ubsrl-actor@1; do
  r="$(show $u Result) $(show $u ExecMainCode) $(show $u ExecMainStatus)"
  [ "$r" = "success 1 0" ] || fail "$u did not exit 0 on stop (Result ExecMainCode ExecMainStatus: $r)"
done
pass "restart ubsrl-learner restarted ubsrl-actor@1 (pid $pid -> $new_pid, reconnected); stop ubsrl-learner stopped it too; both exited 0 ($(($(date +%s) - t)) s)"

# --- 8. install.sh again, with systemd running: idempotent, settings kept ------------------
out=$(in_ct /src/deploy/systemd/install.sh 2>&1) || fail "install.sh (second run) failed: $out"
echo "$out" | grep -q 'daemon-reload done' || fail "install.sh did not daemon-reload: $out"
in_ct grep -q "^UBSRL_ADDRESS=$addr\$" /etc/ubsrl/ubsrl.env || fail "install.sh overwrote /etc/ubsrl/ubsrl.env"
mode=$(in_ct stat -c %a /etc/ubsrl/ubsrl.env)
[ "$mode" = 600 ] || fail "/etc/ubsrl/ubsrl.env has mode $mode, expected 600"
dropin=/etc/systemd/system/ubsrl-actor@.service.d/10-local-learner.conf
in_ct /src/deploy/systemd/install.sh --actor-only >/dev/null 2>&1 || fail "install.sh --actor-only failed"
! in_ct test -e "$dropin" || fail "install.sh --actor-only left $dropin"
! in_ct systemctl show -P Wants ubsrl-actor@1 | grep -q ubsrl-learner ||
  fail "after install.sh --actor-only, ubsrl-actor@1 still Wants= the learner"
in_ct /src/deploy/systemd/install.sh >/dev/null 2>&1 || fail "install.sh (third run) failed"
in_ct systemctl show -P Wants ubsrl-actor@1 | grep -q ubsrl-learner ||
  fail "after install.sh, ubsrl-actor@1 does not Want= the learner"
pass "install.sh re-run: daemon-reload, ubsrl.env kept (mode $mode); --actor-only drops the local-learner dependency, a full install restores it"

# --- 9. exposure ---------------------------------------------------------------------------
for u in ubsrl-learner.service ubsrl-actor@1.service; do
  e=$(in_ct systemd-analyze security --no-pager "$u" | tail -1)
  log "systemd-analyze security $u: $e"
  results+=("INFO  $u: $e")
done

echo
printf '%s\n' "${results[@]}"
echo "test-systemd: all $passed checks passed in $(elapsed) s"
