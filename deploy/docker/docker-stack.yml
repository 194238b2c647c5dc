# ubsrl on a Docker swarm: one learner on a chosen node, actors on any nodes, over an
# overlay network, with TLS and a shared token (README.md, "Actors on several hosts").
# Not tested on a swarm here (podman has none); `docker-compose -f docker-stack.yml config`
# validates it.
#
#   docker node update --label-add ubsrl.learner=true NODE      # where the run's volume lives
#   docker secret create ubsrl_learner_crt learner.crt          # see README.md for making them
#   docker secret create ubsrl_learner_key learner.key
#   docker secret create ubsrl_ca_crt ca.crt
#   openssl rand -hex 32 | docker secret create ubsrl_token -
#   docker stack deploy -c deploy/docker/docker-stack.yml ubsrl   # image: push it to a registry first
#   docker service scale ubsrl_actor=8
#
# Differences from docker-compose.yml: the learner listens on 0.0.0.0 inside its container
# (reachable on the overlay network as "learner", and from outside through the published
# port); it serves TLS (--tls-cert/--tls-key) and requires the token (--token-file); the
# actors verify the learner's certificate against the CA (--tls-ca; the certificate must name
# "learner", the host they dial) and send the token. Secrets appear as files in /run/secrets/.
# `depends_on` does not exist in a stack: the actors retry until the learner answers.
version: "3.8"

x-image: &image
  image: ${UBSRL_IMAGE:-registry.example.org/ubsrl:latest}

services:
  learner:
    <<: *image
    command:
      - ubsrl-learner
      - --config
      - /etc/ubsrl/${UBSRL_CONFIG:-circle_ubsrl.pbtxt}
      - --address
      - 0.0.0.0:50651
      - --out
      - /var/lib/ubsrl/run
      - --resume-if-present
      - --tls-cert
      - /run/secrets/ubsrl_learner_crt
      - --tls-key
      - /run/secrets/ubsrl_learner_key
      - --token-file
      - /run/secrets/ubsrl_token
    networks:
      - ubsrl
    # For `ubsrl status` (and actors) outside the swarm: the learner's node, port 50651.
    # Remove to keep the learner on the overlay network only.
    ports:
      - target: 50651
        published: 50651
        protocol: tcp
        mode: host
    volumes:
      - ubsrl-data:/var/lib/ubsrl
    secrets:
      - source: ubsrl_learner_crt
      - source: ubsrl_ca_crt     # for the health check's `ubsrl status`
      - source: ubsrl_learner_key
        uid: "10001"
        gid: "10001"
        mode: 0400
      - source: ubsrl_token
        uid: "10001"
        gid: "10001"
        mode: 0400
    read_only: true
    tmpfs:
      - /tmp
    stop_signal: SIGTERM
    stop_grace_period: 30s
    healthcheck:
      # grpc.health.v1 (no token needed), over the learner's TLS.
      test: ["CMD-SHELL", "ubsrl status --health --learner 127.0.0.1:50651 --tls-ca /run/secrets/ubsrl_ca_crt --tls-server-name learner --timeout 2 >/dev/null"]
      interval: 5s
      timeout: 5s
      retries: 3
      start_period: 60s
    deploy:
      replicas: 1
      placement:
        # The run folder is a local volume: keep the learner on the node that holds it.
        constraints:
          - node.labels.ubsrl.learner == true
      restart_policy:
        condition: on-failure
        max_attempts: 5
      update_config:
        # Never two learners on one run folder.
        order: stop-first

  actor:
    <<: *image
    command:
      - ubsrl-actor
      - --learner
      - learner:50651
      - --envs
      - "${UBSRL_ENVS:-1}"
      - --tls-ca
      - /run/secrets/ubsrl_ca_crt
      - --token-file
      - /run/secrets/ubsrl_token
    networks:
      - ubsrl
    secrets:
      - source: ubsrl_ca_crt
      - source: ubsrl_token
        uid: "10001"
        gid: "10001"
        mode: 0400
    read_only: true
    tmpfs:
      - /tmp
      - /var/lib/ubsrl     # no anonymous volume per actor task
    stop_signal: SIGTERM
    stop_grace_period: 15s
    deploy:
      replicas: ${UBSRL_ACTORS:-4}
      restart_policy:
        condition: on-failure
        max_attempts: 5

networks:
  ubsrl:
    driver: overlay

volumes:
  ubsrl-data:

secrets:
  ubsrl_learner_crt:
    external: true
  ubsrl_learner_key:
    external: true
  ubsrl_ca_crt:
    external: true
  ubsrl_token:
    external: true
