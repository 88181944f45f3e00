# Multi-stage build of the `dim` binary.
# Build from the repository root:  docker build -f docker/Dockerfile -t dim .

FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin dim \
 && cp target/release/dim /usr/local/bin/dim

FROM debian:bookworm-slim
RUN useradd --system --home /data --create-home dim
COPY --from=build /usr/local/bin/dim /usr/local/bin/dim
USER dim
WORKDIR /data
VOLUME /data
EXPOSE 8080
ENTRYPOINT ["dim"]
CMD ["serve", "--addr", "0.0.0.0:8080", "--db", "/data/dim.db", "--workers", "0"]
