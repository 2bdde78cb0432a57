# Multi-stage build of the coordinator and worker images from source, for hosts that can pull the Rust and distroless base images.
#
# Run from the repository root (the build context is the whole workspace):
#
#   docker build -f deploy/Dockerfile --target coordinator -t arlequin-coordinator:local .
#   docker build -f deploy/Dockerfile --target worker      -t arlequin-worker:local      .
#
# Stages: `chef` (the Rust image with cargo-chef), `planner` (the dependency recipe of the
# workspace), `builder` (dependencies cooked in their own cached layer, then the two binaries),
# and the two runtime targets on distroless/cc (glibc and libgcc, no shell, no package manager).
# The runtime targets have the same entrypoints, user (10001) and paths as
# deploy/Dockerfile.prebuilt, so either variant can run the cluster of deploy/docker-compose.yml
# and a store volume written by one is readable by the other.
#
# Both base images are arguments, e.g. --build-arg RUNTIME_IMAGE=debian:bookworm-slim (a slim
# Debian works too: the binaries need only glibc and libgcc_s).

ARG RUST_IMAGE=rust:1.95-slim-bookworm
ARG RUNTIME_IMAGE=gcr.io/distroless/cc-debian12:nonroot

# ---- chef: the toolchain with cargo-chef ----
FROM ${RUST_IMAGE} AS chef
RUN cargo install cargo-chef --locked --version 0.1.77
WORKDIR /src

# ---- planner: the recipe (manifests and lock file) that the dependency layer is keyed on ----
FROM chef AS planner
COPY . .
RUN cargo chef prepare --recipe-path recipe.json

# ---- builder: dependencies first (cached while Cargo.lock and the manifests do not change) ----
FROM chef AS builder
COPY --from=planner /src/recipe.json recipe.json
RUN cargo chef cook --release --locked -p coordinator -p worker --recipe-path recipe.json
COPY . .
RUN cargo build --release --locked -p coordinator -p worker \
 && mkdir -p /out/empty \
 && strip --strip-debug -o /out/arlequin target/release/arlequin \
 && strip --strip-debug -o /out/arlequin-worker target/release/arlequin-worker

# ---- coordinator: `arlequin serve` on 0.0.0.0:50051 with its store in the volume at /data ----
FROM ${RUNTIME_IMAGE} AS coordinator
# /data owned by the runtime user: an empty named volume mounted there copies this ownership.
COPY --from=builder --chown=10001:10001 /out/empty/ /data/
COPY --from=builder /out/arlequin /arlequin
USER 10001:10001
EXPOSE 50051
VOLUME ["/data"]
ENTRYPOINT ["/arlequin"]
CMD ["serve", "--listen", "0.0.0.0:50051", "--store", "/data/store"]

# ---- worker: `arlequin-worker`, stateless; give it --coordinator URL (or ARLEQUIN_COORDINATOR) ----
FROM ${RUNTIME_IMAGE} AS worker
COPY --from=builder /out/arlequin-worker /arlequin-worker
USER 10001:10001
ENTRYPOINT ["/arlequin-worker"]
