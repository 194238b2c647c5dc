#!/usr/bin/env bash
# Installs ubsrl as systemd services: the binaries, ubsrl-learner.service, the
# ubsrl-actor@.service template, /etc/ubsrl/ubsrl.env and a default experiment config.
# Idempotent: binaries and units are replaced (a running process keeps its old binary until
# it restarts); /etc/ubsrl/ubsrl.env and /etc/ubsrl/config.pbtxt are only written when absent,
# so local settings survive. Needs root (unless DESTDIR stages the files elsewhere).
#
#   sudo deploy/systemd/install.sh                # learner + actors on this host
#   sudo deploy/systemd/install.sh --actor-only   # actors for a learner on another host
#   DESTDIR=/tmp/stage deploy/systemd/install.sh  # stage into a tree (packaging); no systemctl
#
# Environment: UBSRL_BIN_DIR (the built binaries, default <repo>/build/bin); PREFIX (default
# /usr/local: binaries go to PREFIX/bin and the units run them from there); DESTDIR.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin_dir=${UBSRL_BIN_DIR:-$repo/build/bin}
prefix=${PREFIX:-/usr/local}
destdir=${DESTDIR:-}
actor_only=0

die() { echo "install.sh: error: $*" >&2; exit 1; }
say() { echo "install.sh: $*"; }

for arg in "$@"; do
  case "$arg" in
    --actor-only) actor_only=1 ;;
    -h|--help) sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$arg' (try --help)" ;;
  esac
done
case "$prefix" in /*) ;; *) die "PREFIX must be an absolute path, got '$prefix'" ;; esac
if [ -z "$destdir" ] && [ "$(id -u)" -ne 0 ]; then
  die "needs root to write $prefix/bin, /etc/systemd/system and /etc/ubsrl: run 'sudo $0${*:+ $*}' (or set DESTDIR to stage the files)"
fi

binaries=(ubsrl ubsrl-actor)
[ "$actor_only" = 1 ] || binaries+=(ubsrl-learner)
for b in "${binaries[@]}"; do
  [ -x "$bin_dir/$b" ] || die "$bin_dir/$b is missing or not executable: build first (deploy/setup.sh), or set UBSRL_BIN_DIR to the directory holding ${binaries[*]}"
done
# The binaries are dynamically linked against Debian 12's libraries (deploy/setup.sh installs
# the -dev packages; a host that only runs them needs the runtime packages).
if command -v ldd >/dev/null; then
  for b in "${binaries[@]}"; do
    if missing=$(ldd "$bin_dir/$b" 2>/dev/null | grep 'not found'); then
      die "$bin_dir/$b cannot be run here, shared libraries are missing:
$missing
install the runtime packages (Debian 12): libgrpc++1.51 libprotobuf32 libabsl20220623 libode8 libdnnl2 libgomp1 ocl-icd-libopencl1 libre2-9 libc-ares2 libssl3 zlib1g"
    fi
  done
fi
config_src=$repo/deploy/configs/circle_ubsrl.pbtxt
units=(ubsrl-actor@.service)
[ "$actor_only" = 1 ] || units+=(ubsrl-learner.service)
for f in "${units[@]}" ubsrl.env ubsrl-actor@.service.d/10-local-learner.conf; do
  [ -f "$here/$f" ] || die "$here/$f is missing (a partial checkout?)"
done
[ "$actor_only" = 1 ] || [ -f "$config_src" ] || die "$config_src is missing (a partial checkout?)"

bin_dst=$destdir$prefix/bin
unit_dst=$destdir/etc/systemd/system
etc_dst=$destdir/etc/ubsrl
install -d -m 0755 "$bin_dst" "$unit_dst" "$etc_dst"

# Copy, then rename over the old file: a binary that is running is not written into
# ("Text file busy"), and a reader never sees half a file.
put() {  # mode source destination
  local tmp
  tmp=$(mktemp "$(dirname "$3")/.install.XXXXXX")
  install -m "$1" "$2" "$tmp"
  mv -f "$tmp" "$3"
}
changed_units=0
for b in "${binaries[@]}"; do
  put 0755 "$bin_dir/$b" "$bin_dst/$b"
  say "installed $bin_dst/$b"
done
for u in "${units[@]}"; do
  tmp=$(mktemp)
  sed "s|/usr/local/bin/|$prefix/bin/|g" "$here/$u" > "$tmp"
  cmp -s "$tmp" "$unit_dst/$u" || changed_units=1
  put 0644 "$tmp" "$unit_dst/$u"
  rm -f "$tmp"
  say "installed $unit_dst/$u"
done
dropin_dir=$unit_dst/ubsrl-actor@.service.d
dropin=$dropin_dir/10-local-learner.conf
if [ "$actor_only" = 1 ]; then
  if [ -e "$dropin" ]; then
    rm -f "$dropin"
    rmdir "$dropin_dir" 2>/dev/null || true
    changed_units=1
    say "removed $dropin (--actor-only: the actors do not depend on a local learner)"
  fi
else
  install -d -m 0755 "$dropin_dir"
  cmp -s "$here/ubsrl-actor@.service.d/10-local-learner.conf" "$dropin" || changed_units=1
  put 0644 "$here/ubsrl-actor@.service.d/10-local-learner.conf" "$dropin"
  say "installed $dropin"
fi

if [ -e "$etc_dst/ubsrl.env" ]; then
  say "kept $etc_dst/ubsrl.env (compare with $here/ubsrl.env for new settings)"
else
  # Created 0600 from the start: it may come to hold the token.
  (umask 077 && cp "$here/ubsrl.env" "$etc_dst/ubsrl.env")
  chmod 0600 "$etc_dst/ubsrl.env"
  say "created $etc_dst/ubsrl.env (mode 0600)"
fi
if [ "$actor_only" = 0 ]; then
  if [ -e "$etc_dst/config.pbtxt" ]; then
    say "kept $etc_dst/config.pbtxt"
  else
    put 0644 "$config_src" "$etc_dst/config.pbtxt"
    say "created $etc_dst/config.pbtxt (from deploy/configs/$(basename "$config_src"))"
  fi
fi

if [ -z "$destdir" ] && [ -d /run/systemd/system ] && command -v systemctl >/dev/null; then
  systemctl daemon-reload
  say "systemctl daemon-reload done"
  if [ "$changed_units" = 1 ] && systemctl -q is-active ubsrl-learner.service 'ubsrl-actor@*.service' 2>/dev/null; then
    say "units changed while ubsrl services run: 'systemctl restart ubsrl-learner' (and 'ubsrl-actor@*' on other hosts) applies them"
  fi
elif [ -z "$destdir" ]; then
  say "systemd is not running here: no daemon-reload (it reads the units when it starts)"
fi

status_address=127.0.0.1:50051
if [ -r "$etc_dst/ubsrl.env" ]; then
  a=$(sed -n 's/^UBSRL_ADDRESS=//p' "$etc_dst/ubsrl.env" | tail -1 | tr -d '"')
  [ -n "$a" ] && status_address=${a/#0.0.0.0:/127.0.0.1:}
fi
cat <<EOF

Next:
  1. Review $etc_dst/ubsrl.env (addresses, envs per actor, flags, token)$([ "$actor_only" = 1 ] || echo "
     and $etc_dst/config.pbtxt (the experiment)").
EOF
if [ "$actor_only" = 1 ]; then
  cat <<EOF
  2. Point UBSRL_LEARNER at the learner (host:port), then start N actors:
       systemctl enable --now ubsrl-actor@{1..N}
  3. Watch: journalctl -u 'ubsrl-actor@*' -f
EOF
else
  cat <<EOF
  2. Start the learner and N actors (the run goes to /var/lib/ubsrl/run):
       systemctl enable --now ubsrl-learner ubsrl-actor@{1..N}
  3. Watch: $prefix/bin/ubsrl status --learner $status_address
            journalctl -u ubsrl-learner -u 'ubsrl-actor@*' -f
EOF
fi
