# One image for every mimic daemon, built from this checkout (docs/DEPLOY.md):
#
#   docker build -f deploy/Dockerfile -t mimic:0.1.0 .
#
# No ENTRYPOINT: the container's command names the daemon (deploy/k8s runs
# `mimic-learner --config /etc/mimic/learner.toml`, `mimic-actor ...`, `mimic-evaluator ...`).
# The build stage compiles portably (-DMIMIC_PORTABLE=ON: AVX2 and FMA, AVX-512 chosen at run
# time) and makes the Debian package of cmake/Install.cmake; the runtime stage installs that
# package, which pulls in exactly the runtime libraries its binaries link (dpkg-shlibdeps).

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
# The project's package list (a line "a|b": the first of the alternatives).
COPY deploy/debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update \
 && sed -e 's/#.*//' -e 's/|.*//' -e '/^[[:space:]]*$/d' /tmp/debian-packages.txt \
      | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DMIMIC_PORTABLE=ON \
      -DMIMIC_BUILD_TESTS=OFF -DMIMIC_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j "$(nproc)" \
 && cd /build \
 && cpack -G DEB \
 && mkdir /out \
 && mv /build/mimic_*.deb /out/

FROM debian:bookworm-slim
ENV DEBIAN_FRONTEND=noninteractive
# The daemons' user, with the uid and gid deploy/k8s runs them as (runAsUser: 10001); the
# package's postinst finds it and leaves it as it is.
RUN groupadd --system --gid 10001 mimic \
 && useradd --system --uid 10001 --gid mimic --home-dir /var/lib/mimic --no-create-home \
      --shell /usr/sbin/nologin mimic
COPY --from=build /out/ /tmp/mimic-deb/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/mimic-deb/mimic_*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/mimic-deb \
 && install -d -o mimic -g mimic -m 0750 /var/lib/mimic /var/lib/mimic/learner \
      /var/lib/mimic/evaluator
USER 10001:10001
WORKDIR /var/lib/mimic
# Only a default: every deployment names its daemon and config.
CMD ["mimic-learner", "--help"]
