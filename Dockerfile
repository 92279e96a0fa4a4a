# graspmap: the HTTP/JSON grasp-planning service.
# Build: docker build -t graspmap .
# Run:   docker run -p 8080:8080 graspmap
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY crates ./crates
COPY examples ./examples
# Compiled into the binary: the map's font, the web page, the job store's migrations.
COPY assets ./assets
COPY web ./web
COPY migrations ./migrations
RUN cargo build --release --locked --bin graspmap

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin graspmap \
    && mkdir -p /var/lib/graspmap && chown 10001 /var/lib/graspmap
COPY --from=build /src/target/release/graspmap /usr/local/bin/graspmap
COPY examples /usr/share/graspmap/examples
USER 10001
WORKDIR /var/lib/graspmap
VOLUME ["/var/lib/graspmap"]
ENV GRASPMAP_ADDR=0.0.0.0:8080 \
    GRASPMAP_DB=/var/lib/graspmap/graspmap.db \
    GRASPMAP_LOG_FORMAT=json \
    RUST_LOG=info
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["graspmap", "healthcheck", "--addr", "127.0.0.1:8080"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["graspmap"]
CMD ["serve"]
