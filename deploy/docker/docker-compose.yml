# ubsrl on one host: one learner and N actors, in containers of the ubsrl image (Dockerfile
# beside this file), on the host's network. For docker-compose 1.29 (compose file spec, no
# `version:`) and `docker compose` v2.
#
#   docker build -t ubsrl:latest -f deploy/docker/Dockerfile .      # from the repo root
#   cd deploy/docker
#   docker-compose -p ubsrl up -d --scale actor=2     # the learner, then 2 actors once it is healthy
#   docker-compose -p ubsrl up -d --scale actor=4 --no-recreate       # more actors (or fewer)
#   ubsrl status --learner 127.0.0.1:50651           # from the host (or: docker-compose exec learner ubsrl status ...)
#   docker-compose -p ubsrl logs -f learner          # a progress line every 10 s
#   docker-compose -p ubsrl down                     # actors stop, then the learner checkpoints
#   docker-compose -p ubsrl up -d --scale actor=2    # ... and resumes from the volume
#
# Settings (environment, or a .env file beside this file):
#   UBSRL_IMAGE   the image (default ubsrl:latest)
#   UBSRL_PORT    the learner's port on 127.0.0.1 (default 50651)
#   UBSRL_CONFIG  the experiment config, a file in /etc/ubsrl/ of the image (default
#                 circle_ubsrl.pbtxt; also formation_circle_ubsrl.pbtxt, circle_td3.pbtxt).
#                 Your own: mount it there (see README.md). A resumed run must keep its config.
#   UBSRL_ENVS    environments each actor steps together (default 1)
#
# The run folder is the named volume ubsrl-data (<project>_ubsrl-data), mounted at
# /var/lib/ubsrl; the learner writes /var/lib/ubsrl/run there and, started again, continues it
# (--resume-if-present). A run that has reached its step budget exits 0 ("nothing to do").
# A new run: docker-compose down -v (deletes the volume and the run in it!).
#
# network_mode: host: the learner listens on 127.0.0.1:UBSRL_PORT of the host, not reachable
# from other machines, and the actors and `ubsrl status` on this host reach it there. Actors on
# other hosts: README.md (non-loopback address, TLS, token) and docker-stack.yml.

x-ubsrl: &ubsrl
  image: ${UBSRL_IMAGE:-ubsrl:latest}
  network_mode: host
  # The image's files are read-only; the learner writes only to the volume.
  read_only: true
  tmpfs:
    - /tmp
  cap_drop:
    - ALL
  security_opt:
    - no-new-privileges:true
  # A shared bearer token (a learner on loopback needs none): both binaries read UBSRL_TOKEN
  # from the environment; the learner then refuses ubsrl.v1 calls without it, the actors send
  # it (the health check needs none), and so does `ubsrl status` given the same variable.
  # Put UBSRL_TOKEN=... in .env (mode 0600) and uncomment; an empty UBSRL_TOKEN is an error,
  # not "no token". Make one with `openssl rand -hex 32`.
  # environment:
  #   UBSRL_TOKEN: ${UBSRL_TOKEN:?set UBSRL_TOKEN in .env}

services:
  learner:
    <<: *ubsrl
    # `docker-compose build` (Docker only; with podman use `podman build`, README.md).
    build:
      context: ../..
      dockerfile: deploy/docker/Dockerfile
    command:
      - ubsrl-learner
      - --config
      - /etc/ubsrl/${UBSRL_CONFIG:-circle_ubsrl.pbtxt}
      - --address
      - 127.0.0.1:${UBSRL_PORT:-50651}
      - --out
      - /var/lib/ubsrl/run
      - --resume-if-present
    volumes:
      - ubsrl-data:/var/lib/ubsrl
    # Exit 0: stopped (checkpoint written) or the step budget reached; 1: training failed (a
    # restart resumes from the last checkpoint); 2: a bad flag, config or checkpoint (a
    # restart cannot fix it: hence at most 5 tries).
    restart: on-failure:5
    # SIGTERM: the learner tells the actors, finishes the update round in flight and writes
    # checkpoint.pb (megabytes, fsync'd): a few seconds; 30 s leaves room for a slow disk.
    # After that Docker kills it and the run resumes from the previous checkpoint.
    stop_signal: SIGTERM
    stop_grace_period: 30s
    # gRPC's standard health protocol (grpc.health.v1.Health/Check), which the learner serves
    # without a token: `ubsrl status --health` exits 0 only for SERVING (the learner is ready;
    # NOT_SERVING while it stops). Debian has no grpc_health_probe; this is the same check.
    healthcheck:
      test: ["CMD-SHELL", "ubsrl status --health --learner 127.0.0.1:${UBSRL_PORT:-50651} --timeout 2 >/dev/null"]
      interval: 5s
      timeout: 5s
      retries: 3
      # Loading a large checkpoint takes a while; failures in this time do not count.
      start_period: 60s

  actor:
    <<: *ubsrl
    # The entrypoint adds --id <hostname>-<container id> (unique per replica; see
    # entrypoint.sh): the default <hostname>-<pid> would be the same in every replica.
    command:
      - ubsrl-actor
      - --learner
      - 127.0.0.1:${UBSRL_PORT:-50651}
      - --envs
      - "${UBSRL_ENVS:-1}"
    depends_on:
      learner:
        condition: service_healthy
    # An actor exits 0 when the learner shuts down (stopped, or its run is done), 1 on a
    # failure, 2 for a refused experiment (another build, other sizes). An unreachable learner
    # is retried inside the process (backoff up to 5 s), not by restarts.
    restart: on-failure:5
    # Actors keep no state: a tmpfs over the image's VOLUME /var/lib/ubsrl, so that no
    # replica gets an anonymous volume (which `down` without -v and scaling down leave behind).
    tmpfs:
      - /tmp
      - /var/lib/ubsrl
    # SIGTERM: flush, wait up to 2.5 s for the acks, exit 0.
    stop_signal: SIGTERM
    stop_grace_period: 15s

volumes:
  ubsrl-data:
