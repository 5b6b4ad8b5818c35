# Strata, headless: the `strata` command with Mesa's lavapipe (software Vulkan) for nodes without
# a GPU. On GPU nodes the NVIDIA container runtime mounts its Vulkan ICD beside it (with
# NVIDIA_DRIVER_CAPABILITIES including graphics, set below), and wgpu prefers the GPU.
#
#   docker build -t strata:latest .        # or: cargo xtask docker
#   docker run --rm strata:latest strata render --width 64 --spp 16 -o /tmp/cornell.exr
#
# docs/batch/k8s-render-job.yaml and k8s-merge-job.yaml run it as Kubernetes Jobs.

FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p strata --bin strata

FROM debian:bookworm-slim
# Mesa 25.0 from bookworm-backports: its lavapipe takes 1.5x less time a sample than
# bookworm's own 22.3 (`cargo xtask driver --backport` installs the same on a host).
RUN echo "deb http://deb.debian.org/debian bookworm-backports main" > /etc/apt/sources.list.d/backports.list \
    && apt-get update \
    && apt-get install -y --no-install-recommends -t bookworm-backports mesa-vulkan-drivers \
    && apt-get install -y --no-install-recommends libvulkan1 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/target/release/strata /usr/local/bin/strata
COPY scenes /opt/strata/scenes
ENV XDG_RUNTIME_DIR=/tmp \
    NVIDIA_DRIVER_CAPABILITIES=compute,graphics,utility
WORKDIR /work
