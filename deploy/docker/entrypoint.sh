#!/bin/sh
# Entrypoint of the ubsrl image: runs its arguments (`ubsrl-learner ...`, `ubsrl-actor ...`,
# `ubsrl status ...`) as they are, except that `ubsrl-actor` without --id gets one.
#
# Why: an actor's default id is <hostname>-<pid>. In a container the actor is PID 1, and with
# network_mode: host every replica also has the host's hostname, so all of them would be
# "<host>-1" and the learner, which keeps one record per id, would take them for one actor.
# The id given here is <hostname>-<first 12 hex digits of the container id>: unique per
# container, the same across restarts of that container (so a restarted actor continues as
# the same actor: same actor index, same exploration streams), and the short id that
# `docker ps` shows. UBSRL_ACTOR_ID_PREFIX replaces the hostname part. --id on the command
# line wins.
set -eu

# The container id: Docker and podman bind-mount /etc/hostname from a file under the
# container's own directory (.../containers/<id>/hostname, .../overlay-containers/<id>/userdata/
# hostname), whatever the network mode or cgroup version; else the cgroup path (cgroup v1,
# or v2 without a private cgroup namespace); else a random id.
container_id() {
  cid=$(sed -n 's|.*/\([0-9a-f]\{64\}\)/[^ ]* /etc/hostname .*|\1|p' /proc/self/mountinfo 2>/dev/null | head -n 1)
  [ -n "$cid" ] || cid=$(sed -n 's|.*[/-]\([0-9a-f]\{64\}\).*|\1|p' /proc/self/cgroup 2>/dev/null | head -n 1)
  [ -n "$cid" ] || cid=$(tr -d '-' < /proc/sys/kernel/random/uuid)
  printf '%s\n' "$cid" | cut -c 1-12
}

if [ "${1:-}" = ubsrl-actor ] || [ "${1:-}" = /usr/local/bin/ubsrl-actor ]; then
  has_id=0
  for arg in "$@"; do
    case $arg in --id | --id=*) has_id=1 ;; esac
  done
  if [ "$has_id" = 0 ]; then
    # Ids are 1-64 of [A-Za-z0-9._-] (ubsrl-actor --help): anything else in the prefix
    # becomes '-', and the prefix is cut to leave room for "-" and the 12 digits.
    prefix=$(printf '%s' "${UBSRL_ACTOR_ID_PREFIX:-$(uname -n)}" | tr -c 'A-Za-z0-9._-' '-' | cut -c 1-51)
    actor=$1
    shift
    set -- "$actor" --id "${prefix:+$prefix-}$(container_id)" "$@"
  fi
fi
exec "$@"
