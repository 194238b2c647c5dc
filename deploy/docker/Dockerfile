# The ubsrl image: ubsrl-learner, ubsrl-actor and the ubsrl tool on Debian 12, built from
# this repository's sources. Build from the repository root (the context is the repo; see
# /.dockerignore):
#
#   docker build -t ubsrl:latest -f deploy/docker/Dockerfile .
#   podman build --network host -t ubsrl:latest -f deploy/docker/Dockerfile .
#
# Two stages:
#   build    Debian 12 + the build packages of deploy/setup.sh; portable x86-64-v3 code
#            (UBSRL_NATIVE=OFF: the image runs on any AVX2+FMA host, not only the build
#            host's CPU), Release, no tests or benchmarks; only ubsrl, ubsrl-learner and
#            ubsrl-actor are built.
#   runtime  Debian 12 + the shared-library packages of those three binaries (nothing
#            else: no compiler, no -dev packages), user ubsrl (uid/gid 10001), binaries in
#            /usr/local/bin, the configs of deploy/configs/ in /etc/ubsrl/, the run folder's
#            volume /var/lib/ubsrl.
#
# Build arguments: JOBS (parallel compile jobs, default: all cores).
# How the containers are run (learner, actors, health check): docker-compose.yml beside this
# file, and README.md.

# The runtime stage's packages: what `ldd` of the three binaries resolves to, mapped to
# packages with `dpkg -S` in the build stage. The build stage recomputes this list after
# compiling and fails, naming the difference, when it no longer matches; update it then.
#   libabsl20220623 libgrpc++1.51 libgrpc29 libprotobuf32 libre2-9 libc-ares2 libssl3 zlib1g
#                  gRPC, protobuf and their dependencies (c-ares, RE2, OpenSSL, zlib)
#   libode8 libccd2  ODE 0.16 (the simulator) and its collision library
#   libdnnl2 libgomp1 ocl-icd-libopencl1
#                  oneDNN (bf16 matrix products), its OpenMP runtime and OpenCL loader
#   libc6 libgcc-s1 libstdc++6
#                  the C and C++ runtimes (already in the base image)
ARG RUNTIME_PACKAGES="libabsl20220623 libc-ares2 libc6 libccd2 libdnnl2 libgcc-s1 libgomp1 \
libfmt9 libgrpc++1.51 libgrpc29 libode8 libprotobuf32 libre2-9 libspdlog1.10 libssl3 libstdc++6 \
ocl-icd-libopencl1 zlib1g"

# ---- build ------------------------------------------------------------------------------
FROM debian:12 AS build
# The build packages are deploy/setup.sh's own list: its package step alone
# (UBSRL_SKIP_BUILD=1) installs them, so the image and a developer's machine stay in step.
# This layer is rebuilt only when setup.sh changes.
COPY deploy/setup.sh /src/deploy/setup.sh
RUN UBSRL_SKIP_BUILD=1 /src/deploy/setup.sh && rm -rf /var/lib/apt/lists/*
# Only what the three binaries are built from (no tests, docs or deploy files), so that a
# change elsewhere in the repository does not recompile the image.
COPY CMakeLists.txt /src/
COPY cmake /src/cmake
COPY proto /src/proto
COPY common /src/common
COPY sim /src/sim
COPY server /src/server
COPY actors /src/actors
ARG JOBS=
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DUBSRL_NATIVE=OFF \
      -DUBSRL_BUILD_TESTS=OFF -DUBSRL_BUILD_BENCHMARKS=OFF >/dev/null && \
    cmake --build /build -j "${JOBS:-$(nproc)}" --target ubsrl ubsrl-learner ubsrl-actor && \
    install -d /out/bin && \
    install -s -m 0755 /build/bin/ubsrl /build/bin/ubsrl-learner /build/bin/ubsrl-actor /out/bin/
# The runtime packages, found from the binaries, must equal RUNTIME_PACKAGES above.
ARG RUNTIME_PACKAGES
RUN set -eu; \
    if ldd /out/bin/* | grep 'not found'; then exit 1; fi; \
    for lib in $(ldd /out/bin/* | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u); do \
      real=$(readlink -f "$lib"); \
      dpkg -S "$lib" 2>/dev/null || dpkg -S "$real" 2>/dev/null || dpkg -S "/usr$real" 2>/dev/null || \
        dpkg -S "${real#/usr}" 2>/dev/null || { echo "no Debian package holds $lib" >&2; exit 1; }; \
    done | cut -d: -f1 | sort -u > /out/runtime-packages.txt; \
    echo "$RUNTIME_PACKAGES" | tr ' ' '\n' | sed '/^$/d' | sort -u > /tmp/listed.txt; \
    if ! diff /tmp/listed.txt /out/runtime-packages.txt; then \
      echo "Dockerfile: RUNTIME_PACKAGES (<) differs from the binaries' packages (>): update it" >&2; \
      exit 1; \
    fi

# ---- runtime ----------------------------------------------------------------------------
FROM debian:12 AS runtime
ARG RUNTIME_PACKAGES
RUN apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      $RUNTIME_PACKAGES >/dev/null && \
    apt-get clean && rm -rf /var/lib/apt/lists/*
# A fixed uid/gid, so that volume contents keep their owner across images and hosts.
RUN groupadd --gid 10001 ubsrl && \
    useradd --uid 10001 --gid 10001 --home-dir /var/lib/ubsrl --no-create-home \
      --shell /usr/sbin/nologin ubsrl && \
    install -d -o 10001 -g 10001 -m 0750 /var/lib/ubsrl
COPY deploy/configs/ /etc/ubsrl/
COPY deploy/docker/entrypoint.sh /usr/local/bin/ubsrl-entrypoint
COPY --from=build /out/bin/ /usr/local/bin/
# Every library resolves and the binaries start (an x86-64-v3 CPU is needed to run them).
RUN chmod 0644 /etc/ubsrl/* && chmod 0755 /usr/local/bin/ubsrl-entrypoint && \
    if ldd /usr/local/bin/ubsrl /usr/local/bin/ubsrl-learner /usr/local/bin/ubsrl-actor | \
       grep 'not found'; then exit 1; fi && \
    ubsrl --version && ubsrl-learner --version && ubsrl-actor --version

LABEL org.opencontainers.image.title="ubsrl" \
      org.opencontainers.image.description="ubsrl learner, actors and CLI (distributed safe RL training)"
USER 10001:10001
WORKDIR /var/lib/ubsrl
# The run folder (config.pbtxt, episodes.csv, eval.csv, checkpoint.pb, best.pb): the learner
# writes it to /var/lib/ubsrl/run. Mount a named volume here for the learner; a container that
# mounts nothing here gets an anonymous volume (docker-compose.yml gives the actors a tmpfs).
VOLUME /var/lib/ubsrl
# SIGTERM: the learner tells its actors, writes its checkpoint and exits 0 (a few seconds;
# give it a grace period of 30 s); an actor flushes and exits 0 within 2.5 s.
STOPSIGNAL SIGTERM
# The entrypoint runs the command as given; for `ubsrl-actor` without --id it adds a unique
# id (hostname-<container id>), see entrypoint.sh.
ENTRYPOINT ["/usr/local/bin/ubsrl-entrypoint"]
CMD ["ubsrl", "--help"]
