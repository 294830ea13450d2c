# Sky-GVINS service image: skygvins-server, the `skygvins` tool (sim, replay, ...) and skygvins-cli.
#
#   podman build --format docker -f deploy/Dockerfile -t skygvins:dev .      (or: docker build ...)
#
# Two stages. `build` has the compilers and -dev packages and builds the three programs; `runtime`
# starts again from the bare base image and receives only the programs, the dashboard (web/), the
# DDS profile and the exact shared libraries the programs load (their ldd closure, minus what the
# base image already has), with each library's Debian copyright file.
# BASE_IMAGE: any Debian 12 (bookworm) image; tests/deploy builds one locally with debootstrap.
ARG BASE_IMAGE=docker.io/library/debian:bookworm-slim

FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN dpkg-query -W -f '${Package}\n' | sort -u > /base-packages.txt
# Build dependencies in two layers: the heavy, stable core first (a cached layer that survives
# changes to the project's package lists), then whatever else scripts/deps/*.txt lists, less what
# only tests, benchmarks and the browser test use (usually nothing left to install).
RUN apt-get update \
 && apt-get install -y --no-install-recommends build-essential cmake ninja-build pkg-config ccache \
      libeigen3-dev libceres-dev libopencv-dev libfastrtps-dev fastddsgen default-jre-headless \
      nlohmann-json3-dev libcpp-httplib-dev libyaml-cpp-dev python3 \
 && rm -rf /var/lib/apt/lists/*
COPY scripts/deps/ /tmp/deps/
RUN grep -hv '^\s*#' /tmp/deps/*.txt | sed 's/#.*//; s/\s//g' | grep -v '^$' | sort -u \
      | grep -vxE 'clang|libclang-rt-.*|rtklib|chromium|nodejs|npm|git|libgtest-dev|libgmock-dev|libbenchmark-dev|wrk|nginx.*|podman|runc|debootstrap|docker-compose|imagemagick' \
      | while read -r p; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || echo "$p"; done \
      > /tmp/missing-packages.txt \
 && if [ -s /tmp/missing-packages.txt ]; then \
      apt-get update && xargs -a /tmp/missing-packages.txt apt-get install -y --no-install-recommends \
      && rm -rf /var/lib/apt/lists/*; fi
# Build arguments after the package layers, so changing them keeps those layers cached.
ARG JOBS=2
# Compiler cache. A ccache directory may be mounted at /ccache during the build
# (`podman build -v DIR:/ccache`); without it the cache is simply empty. tests/deploy/run.sh mounts
# the host's own ccache and passes the host's layout, so the image build hits what the host's
# `make test` compiled: ccache keys on the compiler (by default its mtime and size; dpkg installs
# Debian's gcc-12 with the package's file times, so the same package version matches), on the
# command line with paths under base_dir made relative, and (hash_dir) on the build directory.
# SRC_DIR = where the sources go (default /src; with base_dir = SRC_DIR, "auto", paths are relative
# to the build directory, so entries do not depend on the host checkout's path), BUILD_DIR = the
# host's build directory name, HOST_CCACHE_HASH_DIR/COMPILER_CHECK = the host's ccache settings.
ARG SRC_DIR=/src
ARG BUILD_DIR=build
ARG HOST_CCACHE_BASE_DIR=auto
ARG HOST_CCACHE_HASH_DIR=true
ARG HOST_CCACHE_COMPILER_CHECK=mtime
# ccache also hashes the locale variables LANG, LC_ALL, LC_CTYPE and LC_MESSAGES (they change the
# compiler's messages): the host's, as "LANG=C.UTF-8 ..."; empty = none set, as in a bare image.
ARG HOST_LOCALE=
ARG TARGETS="skygvins-server skygvins skygvins-cli"
# The project's default build type, the flags CI builds and tests with (-O2 -g; `install -s` strips
# the debug info below). Release (-O3) trips a GCC 12 false positive (-Werror=restrict in
# std::string operator+, GCC bug 105651) in code the tests never built that way.
ARG BUILD_TYPE=RelWithDebInfo
# podman 4.3 (buildah 1.28) reuses a cached `WORKDIR ${SRC_DIR}` layer built with another SRC_DIR
# value, and then the cached `COPY . .` of identical sources in that other directory: the build ran
# in an empty directory when the same commit had been built from another checkout path. A RUN step
# keys its cache on the build arguments, so this one ties the layers below to the path.
RUN mkdir -p "${SRC_DIR}"
WORKDIR ${SRC_DIR}
COPY . .
RUN export CCACHE_DIR=/ccache CCACHE_COMPILERCHECK="${HOST_CCACHE_COMPILER_CHECK}" \
      CCACHE_STATSLOG=/tmp/ccache-stats.log \
 && unset LANG LC_ALL LC_CTYPE LC_MESSAGES && for kv in ${HOST_LOCALE}; do export "$kv"; done \
 && if [ "${HOST_CCACHE_BASE_DIR}" = auto ]; then export CCACHE_BASEDIR="${SRC_DIR}"; \
    elif [ -n "${HOST_CCACHE_BASE_DIR}" ]; then export CCACHE_BASEDIR="${HOST_CCACHE_BASE_DIR}"; fi \
 && if [ "${HOST_CCACHE_HASH_DIR}" = false ]; then export CCACHE_NOHASHDIR=1; else export CCACHE_HASHDIR=1; fi \
 && dpkg-query -W -f '${Package}:${Architecture} ${Version}\n' | grep -E '^(g\+\+-12|gcc-12|cpp-12|ccache|[^ ]*-dev):' \
      | sed 's/^/build-package: /' \
 && cmake -S . -B "${BUILD_DIR}" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE}" \
      -DSKYGVINS_BUILD_TESTS=OFF -DSKYGVINS_BUILD_BENCH=OFF \
 && t0=$(date +%s) && cmake --build "${BUILD_DIR}" -j "${JOBS}" --target ${TARGETS} \
 && echo "compile: $(( $(date +%s) - t0 )) s" \
 && { ccache --show-log-stats 2>/dev/null | sed -n 's/^/ccache: /p' || true; } \
 && mkdir -p /opt/skygvins/bin /opt/skygvins/lib /opt/skygvins/share/skygvins \
 && for t in ${TARGETS}; do \
      f="$(find "${BUILD_DIR}" -type f -name "$t" -perm -u+x | head -1)"; \
      test -n "$f" || { echo "no binary for target $t" >&2; exit 1; }; \
      install -s "$f" /opt/skygvins/bin/; \
    done \
 && cp -r web /opt/skygvins/share/skygvins/web \
 && if [ -d proto ]; then mkdir -p /opt/skygvins/share/skygvins/proto \
      && find proto -maxdepth 2 \( -name '*.xml' -o -name '*.yaml' \) -exec cp {} /opt/skygvins/share/skygvins/proto/ \; ; fi \
 && rm -rf "${BUILD_DIR}" /tmp/ccache-stats.log
# The shared libraries the programs need that the base image lacks, found by ldd (the closure).
RUN set -e; cd /opt/skygvins; : > share/skygvins/runtime-packages.txt; \
    ldd bin/* | awk '/=> \//{print $3}' | sort -u | while read -r lib; do \
      real="$(readlink -f "$lib")"; \
      pkg="$(dpkg -S "$lib" 2>/dev/null || dpkg -S "$real" 2>/dev/null || dpkg -S "/usr$lib" 2>/dev/null || dpkg -S "${lib#/usr}" 2>/dev/null || true)"; \
      pkg="$(printf '%s' "$pkg" | head -1 | cut -d: -f1)"; \
      test -n "$pkg" || { echo "library $lib belongs to no package" >&2; exit 1; }; \
      if grep -qxF "$pkg" /base-packages.txt; then continue; fi; \
      cp -L "$lib" "lib/$(basename "$lib")"; \
      echo "$pkg" >> share/skygvins/runtime-packages.txt; \
    done; \
    sort -u -o share/skygvins/runtime-packages.txt share/skygvins/runtime-packages.txt; \
    mkdir -p share/doc; \
    for p in $(cat share/skygvins/runtime-packages.txt); do \
      mkdir -p "share/doc/$p"; cp "/usr/share/doc/$p/copyright" "share/doc/$p/" 2>/dev/null || true; \
    done; \
    find lib -type f -name '*.so*' -exec strip --strip-unneeded {} + ; \
    echo "runtime: $(wc -l < share/skygvins/runtime-packages.txt) packages, $(du -sh lib | cut -f1) of libraries"

FROM ${BASE_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# tini is PID 1: it forwards SIGTERM/SIGINT to the program and reaps zombies; the server stops
# gracefully on SIGTERM (within 2 s) and tini exits with the program's exit code.
RUN apt-get update && apt-get install -y --no-install-recommends tini \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/archives/*.deb /var/cache/apt/*.bin
COPY --from=build /opt/skygvins /opt/skygvins
RUN echo /opt/skygvins/lib > /etc/ld.so.conf.d/skygvins.conf && ldconfig \
 && for b in /opt/skygvins/bin/*; do ln -s "$b" /usr/local/bin/; done \
 && ! ldd /opt/skygvins/bin/* | grep 'not found' \
 && useradd --system --uid 10001 --user-group --home-dir /var/lib/skygvins --create-home --shell /usr/sbin/nologin skygvins \
 && mkdir -p /etc/skygvins /data && chown skygvins:skygvins /data
ENV SKYGVINS_WEB_DIR=/opt/skygvins/share/skygvins/web \
    SKYGVINS_PORT=8080
USER 10001:10001
WORKDIR /var/lib/skygvins
EXPOSE 8080
# /livez over bash's /dev/tcp: no HTTP client in the image. SKYGVINS_PORT is only the port this
# probes (the server takes its port from the config): set it when http.port is not 8080.
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD ["/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/${SKYGVINS_PORT:-8080} && printf 'GET /livez HTTP/1.0\\r\\nHost: localhost\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/bin/tini", "--"]
CMD ["skygvins-server", "--config", "/etc/skygvins/server.yaml"]
