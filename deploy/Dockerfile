# A headless safecell image for sweeps on a cluster (deploy/kubernetes).
# Build from the repository root:
#   docker build -f deploy/Dockerfile -t safecell:0.1.0 .
# Sweeps need no GPU and no display, so the viewer (winit) is left out.
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --no-default-features --bin safecell

FROM debian:bookworm-slim
COPY --from=build /src/target/release/safecell /usr/local/bin/safecell
COPY --from=build /src/scenarios /opt/safecell/scenarios
WORKDIR /opt/safecell
ENTRYPOINT ["safecell"]
CMD ["--help"]
